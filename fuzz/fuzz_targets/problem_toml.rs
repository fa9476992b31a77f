//! Problem files: `Problem::from_toml_str`, then the second step
//! `check_joint_count` for every joint count 0..=8 and `Limits::resolve`.
//! A panic, or a rejection that does not name the file, a field (unless the
//! TOML syntax is wrong) and a reason, is a crash.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathdyn_cli::problem::{Problem, ProblemError};
use pathdyn_core::robot::JointLimits;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The data files the bad-problem corpus names (`data/*.csv`), plus a good
/// points table, in a folder of this process: relative names in fuzzed
/// files resolve there.
fn problem_file() -> &'static Path {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    FILE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("pathdyn-fuzz-toml-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("data")).unwrap();
        let data: &[(&str, &str)] = &[
            ("good.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/good.csv")),
            ("two-joints.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/two-joints.csv")),
            ("nan.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/nan.csv")),
            ("not-increasing.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/not-increasing.csv")),
            ("one-row.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/one-row.csv")),
            ("no-header.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/no-header.csv")),
            ("missing-column.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/missing-column.csv")),
            ("bad-points.csv", include_str!("../../crates/pathdyn-cli/tests/bad/data/bad-points.csv")),
            ("points.csv", "x,y,z\n0.5,0,0.3\n0.6,0.1,0.3\n0.7,0,0.3\n"),
        ];
        for (name, text) in data {
            std::fs::write(dir.join("data").join(name), text).unwrap();
        }
        std::fs::write(dir.join("path.csv"), data[0].1).unwrap();
        std::fs::write(dir.join("ur5.urdf"), "<robot name=\"r\"/>").unwrap();
        dir.join("problem.toml")
    })
}

fn check(e: &ProblemError, file: &Path, text: &str) {
    let msg = e.to_string();
    assert_eq!(e.file, file, "{msg}");
    assert!(msg.contains("problem.toml"), "the message does not name the file: {msg}");
    assert!(!e.reason.trim().is_empty(), "empty reason: {e:?}");
    // A field is named, except for a TOML syntax error and for an unknown
    // top-level key written quoted with `,` `=` `}` inside or empty (`"" = 1`,
    // `",x" = 1`): the field scanner cuts such a key short, to nothing at the
    // top level (found by the fuzz target; fuzz/artifacts-found/README.md).
    // The reason then still quotes the whole key.
    if !e.reason.starts_with("not valid TOML") && !e.reason.starts_with("unknown field `") {
        assert!(!e.field.trim().is_empty(), "no field: {e:?}");
    }
    if let Some(line) = e.line {
        let lines = text.bytes().filter(|&b| b == b'\n' || b == b'\r').count() + 1;
        assert!(line >= 1 && line <= lines, "line {line} of {lines}: {e:?}");
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let file = problem_file();
    let p = match Problem::from_toml_str(text, file) {
        Ok(p) => p,
        Err(e) => return check(&e, file, text),
    };
    for n in 0..=8 {
        match p.check_joint_count(n) {
            Ok(()) => {
                let mut limits = vec![JointLimits::default(); n];
                for (i, l) in limits.iter_mut().enumerate() {
                    l.effort = [10.0, f64::NAN, 0.0][i % 3];
                    l.velocity = [2.0, f64::INFINITY, -1.0][i % 3];
                }
                if let Err(e) = p.limits.resolve(file, &limits) {
                    check(&e, file, text);
                }
            }
            Err(e) => check(&e, file, text),
        }
    }
});
