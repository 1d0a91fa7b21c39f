//! The page's files: embedded in the binary through one explicit table, or served from a folder
//! on disk (`--web-dir`) while editing them.

/// Every file of `web/` the page needs (tests excluded): URL path, content type, content.
pub const ASSETS: &[(&str, &str, &str)] = &[
    (
        "/index.html",
        "text/html; charset=utf-8",
        include_str!("../../../web/index.html"),
    ),
    (
        "/favicon.svg",
        "image/svg+xml",
        include_str!("../../../web/favicon.svg"),
    ),
    (
        "/style.css",
        "text/css; charset=utf-8",
        include_str!("../../../web/style.css"),
    ),
    (
        "/main.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/main.js"),
    ),
    (
        "/client.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/client.js"),
    ),
    (
        "/view.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/view.js"),
    ),
    (
        "/edit.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/edit.js"),
    ),
    (
        "/history.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/history.js"),
    ),
    (
        "/replay.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/replay.js"),
    ),
    (
        "/colors.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/colors.js"),
    ),
    (
        "/tree.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/tree.js"),
    ),
    (
        "/teach.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/teach.js"),
    ),
    (
        "/teach-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/teach-panel.js"),
    ),
    (
        "/random-layout.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/random-layout.js"),
    ),
    (
        "/plot.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/plot.js"),
    ),
    (
        "/landscape.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/landscape.js"),
    ),
    (
        "/execution.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/execution.js"),
    ),
    (
        "/view3d.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/view3d.js"),
    ),
    (
        "/arm-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/arm-panel.js"),
    ),
    (
        "/camera-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/camera-panel.js"),
    ),
    (
        "/perceived.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/perceived.js"),
    ),
    (
        "/plan-warning.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/plan-warning.js"),
    ),
    (
        "/dom.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/dom.js"),
    ),
    (
        "/status-bar.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/status-bar.js"),
    ),
    (
        "/keys.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/keys.js"),
    ),
    (
        "/table.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/table.js"),
    ),
    (
        "/table-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/table-panel.js"),
    ),
    (
        "/scene-editor.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/scene-editor.js"),
    ),
    (
        "/scene-files.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/scene-files.js"),
    ),
    (
        "/instruction-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/instruction-panel.js"),
    ),
    (
        "/plan.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/plan.js"),
    ),
    (
        "/plan-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/plan-panel.js"),
    ),
    (
        "/landscape-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/landscape-panel.js"),
    ),
    (
        "/execution-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/execution-panel.js"),
    ),
    (
        "/view3d-panel.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/view3d-panel.js"),
    ),
    (
        "/record.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/record.js"),
    ),
    // three.js from npm, loaded by the 3D view when it first opens (web/vendor/three/README.md).
    (
        "/vendor/three/three.module.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/vendor/three/three.module.js"),
    ),
    (
        "/vendor/three/three.core.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/vendor/three/three.core.js"),
    ),
    (
        "/vendor/three/OrbitControls.js",
        "text/javascript; charset=utf-8",
        include_str!("../../../web/vendor/three/OrbitControls.js"),
    ),
];

/// The embedded file at URL `path` (`/` is `/index.html`; `/favicon.ico`, which browsers and
/// tools ask for unprompted, is the page's icon): content type and content.
pub fn embedded(path: &str) -> Option<(&'static str, &'static str)> {
    let path = match path {
        "/" => "/index.html",
        "/favicon.ico" => "/favicon.svg",
        other => other,
    };
    ASSETS
        .iter()
        .find(|(p, _, _)| *p == path)
        .map(|&(_, mime, body)| (mime, body))
}
