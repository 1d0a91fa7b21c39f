//! `srem-fuzz`: what the fuzz targets in `fuzz/targets` check, one function per target, so that
//! the ordinary test suite (on stable, in CI) runs the same checks on the seed files, on every
//! input a fuzzer ever found (`fuzz/regressions/`) and on property-test inputs.
//!
//! Each check takes the fuzzer's bytes and panics when an invariant breaks: not only "no
//! panic", but what must hold of the answer (see each module).

pub mod camera;
pub mod client;
pub mod files;
pub mod instruction;
pub mod pieces;
pub mod ros;
pub mod seeds;
pub mod ur;

/// A fuzz target: its name (the file in `fuzz/targets/fuzz_targets/`, the folder of its seeds
/// and regressions) and its check.
pub struct Target {
    /// The target's name.
    pub name: &'static str,
    /// Panics when an invariant breaks for this input.
    pub check: fn(&[u8]),
}

/// Every fuzz target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "instruction",
        check: instruction::check,
    },
    Target {
        name: "scene_file",
        check: files::scene_file,
    },
    Target {
        name: "example_file",
        check: files::example_file,
    },
    Target {
        name: "concept_files",
        check: files::concept_files,
    },
    Target {
        name: "client_message",
        check: client::check,
    },
    Target {
        name: "ur_replies",
        check: ur::check,
    },
    Target {
        name: "rosbridge",
        check: ros::check,
    },
    Target {
        name: "camera_files",
        check: camera::check,
    },
];
