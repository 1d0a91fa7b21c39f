//! What ARCHITECTURE.md promises about the code's shape, checked on the sources: the planner
//! package depends on neither burn nor the oracle, the libraries under `core/` on neither anyhow
//! nor clap and touch no files, sockets or terminal, the closed loop never names the oracle, the
//! arm drivers and the robot model on no physics (neither srem-sim nor rapier3d), no module
//! imports one that imports it, directly or around a loop, in any package, and in `app/` no
//! command imports another command and nothing below the commands imports one (or the command
//! line, or its `outln!`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The repository root (this package lives in `tests/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The dependencies the manifest at `manifest_path` (from the root) names, each with its section.
fn manifest_dependencies(manifest_path: &str) -> Vec<(String, String)> {
    dependencies_of(&std::fs::read_to_string(root().join(manifest_path)).expect("manifest"))
}

#[test]
fn the_planner_depends_on_neither_burn_nor_the_oracle() {
    let deps = manifest_dependencies("core/plan/Cargo.toml");
    assert!(
        deps.iter().any(|(n, _)| n == "serde"),
        "the manifest reader found no dependency: {deps:?}"
    );
    for (name, section) in deps {
        assert!(
            !["burn", "srem-train", "srem-eval"].contains(&name.as_str()),
            "srem-plan must not depend on {name} (in {section})"
        );
    }
}

#[test]
fn the_arm_and_the_robot_model_depend_on_no_physics() {
    for manifest in ["drivers/arm/Cargo.toml", "core/robot/Cargo.toml"] {
        let deps = manifest_dependencies(manifest);
        assert!(
            deps.iter().any(|(n, _)| n == "srem-plan"),
            "the manifest reader found no dependency in {manifest}: {deps:?}"
        );
        for (name, section) in deps {
            assert!(
                !["srem-sim", "rapier3d"].contains(&name.as_str()),
                "{manifest} must not depend on {name} (in {section})"
            );
        }
    }
}

/// The package names a manifest's text names in its `[dependencies]`-like sections (normal, dev,
/// build, per target), each with its section.
fn dependencies_of(manifest: &str) -> Vec<(String, String)> {
    let mut section = String::new();
    let mut out = Vec::new();
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line.to_string();
            continue;
        }
        if section.contains("dependencies") && !line.is_empty() && !line.starts_with('#') {
            let name = line.split(['.', '=', ' ']).next().unwrap_or("");
            out.push((name.to_string(), section.clone()));
        }
    }
    out
}

/// The library packages under `core/`: each folder's name and its `src/`.
fn core_packages() -> Vec<(String, PathBuf)> {
    let mut packages: Vec<(String, PathBuf)> = std::fs::read_dir(root().join("core"))
        .expect("core/")
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().to_string(), e.path().join("src")))
        .filter(|(_, src)| src.is_dir())
        .collect();
    packages.sort();
    packages
}

#[test]
fn the_libraries_leave_anyhow_and_clap_to_the_binary() {
    let drivers = ("../drivers/arm".to_string(), root().join("drivers/arm/src"));
    for (name, src) in core_packages().into_iter().chain([drivers]) {
        let manifest = std::fs::read_to_string(src.with_file_name("Cargo.toml")).expect("Cargo.toml");
        for (dependency, section) in dependencies_of(&manifest) {
            assert!(
                !["anyhow", "clap"].contains(&dependency.as_str()),
                "core/{name} must not depend on {dependency} (in {section}): thiserror, and `FromStr` for clap"
            );
        }
    }
}

/// What a library's source does that only the binary may: files, sockets, processes, the terminal.
fn io_in(code: &str) -> Vec<&'static str> {
    [
        "std::fs",
        "std::net",
        "std::process",
        "std::io::stdin",
        "std::io::stdout",
        "std::io::stderr",
        "println!",
        "eprintln!",
        "print!",
        "eprint!",
        "File::open",
        "File::create",
    ]
    .into_iter()
    .filter(|what| code.contains(what))
    .collect()
}

#[test]
fn the_libraries_touch_no_files_sockets_or_terminal() {
    let mut found = Vec::new();
    for (name, src) in core_packages() {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for file in files {
            // Test code may read fixtures and print.
            if module_of(&src, &file).iter().any(|m| m == "tests") {
                continue;
            }
            let code = code_of(&std::fs::read_to_string(&file).expect("source file"));
            for what in io_in(&code) {
                found.push(format!("core/{name}: {} uses {what}", file.display()));
            }
        }
    }
    assert!(found.is_empty(), "I/O in a library:\n{}", found.join("\n"));
    assert_eq!(
        io_in(&code_of(
            "fn f() { println!(\"x\"); let _ = std::fs::read(p); }\n// std::net\n"
        )),
        vec!["std::fs", "println!"],
        "the check sees I/O in code, not in comments"
    );
}

#[test]
fn the_closed_loop_never_sees_the_oracle() {
    // srem-execute depends on srem-eval for the benchmark's `Executor` and `Perceiver` traits
    // only: the loop judges by the concepts' energies, never by the oracle's truth tests.
    let src = root().join("core/execute/src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 1, "core/execute/src has its modules");
    for file in files {
        let module = module_of(&src, &file);
        let code = code_of(&std::fs::read_to_string(&file).expect("source file"));
        if module == ["benchmark"] {
            assert!(
                code.contains("srem_eval::"),
                "benchmark.rs is where the benchmark's traits are"
            );
            continue;
        }
        assert!(
            !code.contains("srem_eval"),
            "{} names srem_eval: only benchmark.rs may",
            file.display()
        );
    }
}

/// A module's path inside its crate, from its file: `src/a/b.rs` and `src/a/b/mod.rs` are `a::b`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("file under src");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("lib" | "main" | "mod")) {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The source without comments, string literals and `#[cfg(test)] mod tests { … }` blocks.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut in_string = false;
        for c in line.chars() {
            if c == '"' {
                in_string = !in_string;
            } else if !in_string {
                out.push(c);
            }
        }
        out.push('\n');
    }
    out
}

/// Every path a source names: `crate::a::b`, `super::a`, `self::a`, `a::b` and the items of
/// `use x::{a, b::c}` groups, each as its words.
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let chars: Vec<char> = code.chars().collect();
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        if word(chars[i]) && (i == 0 || !(word(chars[i - 1]) || chars[i - 1] == ':')) {
            let mut path = Vec::new();
            let mut j = i;
            loop {
                let start = j;
                while j < chars.len() && word(chars[j]) {
                    j += 1;
                }
                path.push(chars[start..j].iter().collect::<String>());
                if j + 2 < chars.len() && chars[j] == ':' && chars[j + 1] == ':' {
                    j += 2;
                    if chars[j] == '{' {
                        let close = chars[j..].iter().position(|&c| c == '}').map_or(chars.len(), |k| j + k);
                        let group: String = chars[j + 1..close].iter().collect();
                        for item in group.split(',') {
                            let mut full = path.clone();
                            full.extend(
                                item.split("::")
                                    .map(|w| w.trim().split(' ').next().unwrap_or("").to_string())
                                    .filter(|w| !w.is_empty() && w.chars().all(word)),
                            );
                            paths.push(full);
                        }
                        path.clear();
                        j = close;
                        break;
                    }
                    if j < chars.len() && word(chars[j]) {
                        continue;
                    }
                }
                break;
            }
            if path.len() > 1 {
                paths.push(path);
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    paths
}

/// The import graph of one crate: an edge from a module to each module of the crate it names.
fn import_graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files.iter().map(|f| (module_of(src, f), f.clone())).collect();
    let mut graph = BTreeMap::new();
    for (module, file) in &modules {
        // Test code (a `tests` module and everything below it) is not part of the architecture.
        if module.iter().any(|m| m == "tests") {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(file).expect("source file"));
        let parent: Vec<String> = module[..module.len().saturating_sub(1)].to_vec();
        let mut edges = BTreeSet::new();
        for path in paths_in(&code) {
            let full: Vec<String> = match path[0].as_str() {
                "crate" => path[1..].to_vec(),
                "super" => parent.iter().cloned().chain(path[1..].iter().cloned()).collect(),
                "self" => module.iter().cloned().chain(path[1..].iter().cloned()).collect(),
                _ => module.iter().cloned().chain(path.iter().cloned()).collect(),
            };
            // The longest prefix that is a module of this crate is what the path imports.
            let target = (1..=full.len())
                .rev()
                .map(|n| full[..n].to_vec())
                .find(|prefix| modules.contains_key(prefix));
            let target = match (target, path[0].as_str()) {
                (Some(t), _) => t,
                (None, "crate") => Vec::new(),
                (None, "super") => parent.clone(),
                _ => continue,
            };
            if &target != module && modules.contains_key(&target) {
                edges.insert(target);
            }
        }
        graph.insert(module.clone(), edges);
    }
    graph
}

/// A cycle through `start`, if the graph has one.
fn cycle_through(
    graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
    start: &Vec<String>,
) -> Option<Vec<Vec<String>>> {
    let mut stack = vec![(start.clone(), vec![start.clone()])];
    let mut seen = BTreeSet::new();
    while let Some((node, path)) = stack.pop() {
        for next in graph.get(&node).into_iter().flatten() {
            if next == start {
                return Some(path);
            }
            if seen.insert(next.clone()) {
                let mut longer = path.clone();
                longer.push(next.clone());
                stack.push((next.clone(), longer));
            }
        }
    }
    None
}

#[test]
fn no_module_imports_one_that_imports_it() {
    let root = root();
    let mut crates = vec![root.join("app/src"), root.join("tests/it")];
    let mut packages: Vec<PathBuf> = ["core", "drivers"]
        .iter()
        .flat_map(|folder| {
            std::fs::read_dir(root.join(folder))
                .expect("a folder of packages")
                .flatten()
        })
        .map(|e| e.path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    packages.sort();
    crates.extend(packages);
    let mut cycles = Vec::new();
    for src in &crates {
        let graph = import_graph(src);
        for module in graph.keys() {
            if let Some(cycle) = cycle_through(&graph, module) {
                let names: Vec<String> = cycle
                    .iter()
                    .map(|m| {
                        if m.is_empty() {
                            "crate".to_string()
                        } else {
                            m.join("::")
                        }
                    })
                    .collect();
                cycles.push(format!("{}: {}", src.display(), names.join(" → ")));
                break;
            }
        }
    }
    assert!(cycles.is_empty(), "import circles:\n{}", cycles.join("\n"));
}

#[test]
fn the_import_check_sees_a_circle() {
    let dir = std::env::temp_dir().join(format!("srem-cycle-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("a")).expect("temp dir");
    std::fs::write(dir.join("lib.rs"), "mod a;\nmod b;\n").expect("write");
    std::fs::write(dir.join("a/mod.rs"), "mod c;\npub use c::X;\npub struct Y;\n").expect("write");
    std::fs::write(dir.join("a/c.rs"), "use super::Y;\npub struct X;\n").expect("write");
    std::fs::write(dir.join("b.rs"), "use crate::a::X;\n").expect("write");
    let graph = import_graph(&dir);
    let a = vec!["a".to_string()];
    assert!(cycle_through(&graph, &a).is_some(), "a ⇄ a::c is a circle: {graph:?}");
    assert!(cycle_through(&graph, &vec!["b".to_string()]).is_none());
    std::fs::remove_dir_all(&dir).ok();
}

/// Whether an `app/src` module is a command (one `srem` command or bench, called only by the CLI).
fn is_command(module: &[String]) -> bool {
    let names: Vec<&str> = module.iter().map(String::as_str).collect();
    matches!(
        names.as_slice(),
        [name] if name.ends_with("_cmd") || *name == "teach_bench"
    ) || matches!(names.as_slice(), ["serve", "bench" | "stress" | "arm_chaos"])
}

/// What a crate's modules break of the command rules: a command importing another command (or
/// the CLI), and a module below the commands importing a command, the CLI or its `outln!`.
fn command_rule_breaks(src: &Path) -> Vec<String> {
    let graph = import_graph(src);
    let cli = vec!["cli".to_string()];
    let mut breaks = Vec::new();
    for (module, edges) in &graph {
        if module.is_empty() || *module == cli {
            continue; // The crate root declares the modules; the CLI dispatches to every command.
        }
        let name = module.join("::");
        for target in edges {
            if is_command(target) || *target == cli {
                let what = if is_command(module) {
                    "command"
                } else {
                    "library module"
                };
                breaks.push(format!("{what} {name} imports {}", target.join("::")));
            }
        }
        if !is_command(module) {
            let mut files = Vec::new();
            rust_files(src, &mut files);
            for file in files.iter().filter(|f| module_of(src, f) == *module) {
                let code = code_of(&std::fs::read_to_string(file).expect("source file"));
                if code.contains("outln!") {
                    breaks.push(format!("library module {name} prints with the CLI's outln!"));
                }
            }
        }
    }
    breaks
}

#[test]
fn no_command_imports_another_and_nothing_imports_back_up() {
    let breaks = command_rule_breaks(&root().join("app/src"));
    assert!(breaks.is_empty(), "command imports:\n{}", breaks.join("\n"));
}

#[test]
fn the_command_check_sees_cross_and_upward_imports() {
    let dir = std::env::temp_dir().join(format!("srem-commands-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::write(
        dir.join("lib.rs"),
        "mod cli;\nmod a_cmd;\nmod b_cmd;\nmod shared;\nmod low;\n",
    )
    .expect("write");
    std::fs::write(dir.join("cli.rs"), "use crate::a_cmd::run;\nuse crate::b_cmd::run;\n").expect("write");
    std::fs::write(
        dir.join("a_cmd.rs"),
        "use crate::shared::X;\nuse crate::b_cmd::helper;\n",
    )
    .expect("write");
    std::fs::write(dir.join("b_cmd.rs"), "use crate::shared::X;\npub fn helper() {}\n").expect("write");
    std::fs::write(
        dir.join("shared.rs"),
        "pub struct X;\nfn f() { crate::a_cmd::run(); }\n",
    )
    .expect("write");
    std::fs::write(
        dir.join("low.rs"),
        "fn f() -> std::io::Result<()> { crate::outln!(\"hi\"); Ok(()) }\n",
    )
    .expect("write");
    let breaks = command_rule_breaks(&dir);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(
        breaks,
        vec![
            "command a_cmd imports b_cmd".to_string(),
            "library module low prints with the CLI's outln!".to_string(),
            "library module shared imports a_cmd".to_string(),
        ],
        "{breaks:?}"
    );
}
