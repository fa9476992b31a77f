//! Helpers shared by the `pathdyn` binary's integration tests: running the
//! binary, reading its stderr, and listing folders. Each test file pulls this
//! in with `mod support;` and uses only part of it.
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `pathdyn` binary with OS-string arguments.
pub fn pathdyn(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathdyn")).args(args).output().expect("the binary runs")
}

/// Run the `pathdyn` binary with string arguments.
pub fn run(args: &[&str]) -> Output {
    let a: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    pathdyn(&a)
}

/// The run's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Assert the run succeeded; `what` and the stderr go into the message.
pub fn ok(o: &Output, what: &str) {
    assert!(o.status.success(), "{what}: exit {:?}\n{}", o.status.code(), String::from_utf8_lossy(&o.stderr));
}

/// The CLI crate's folder.
pub fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The sorted names of the entries of `dir`.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    v.sort();
    v
}

/// The built-in examples that solve, in the order `pathdyn examples` lists
/// them (the listing ends with the one infeasible example).
pub const FEASIBLE_EXAMPLES: [&str; 7] = [
    "fig09-vertical-circle",
    "fig10-horizontal-circle",
    "fig11-extremals",
    "fig12-spiral",
    "fig13-six-spirals",
    "fig14-constraint-z",
    "ur5-joint-waypoints",
];
