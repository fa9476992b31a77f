//! CSV tables: `read_joint_waypoints`, `read_points` and `read_profile` on
//! the same bytes. The readers take a path only, so each input is written to
//! one file of this process first. A panic, or a rejection that does not name
//! the file and a reason, or gives a line past the end, is a crash.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathdyn_cli::tables::{read_joint_waypoints, read_points, read_profile, TableError};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn table_file() -> &'static Path {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    // A RAM disk where there is one: on a disk-backed /tmp the write and the
    // three reads cap the run at ~300 inputs/s.
    let shm = Path::new("/dev/shm");
    let dir = if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() };
    FILE.get_or_init(|| dir.join(format!("pathdyn-fuzz-table-{}.csv", std::process::id())))
}

fn check(e: &TableError, file: &Path, data: &[u8]) {
    let msg = e.to_string();
    assert_eq!(e.file, file, "{msg}");
    assert!(msg.contains("pathdyn-fuzz-table-"), "the message does not name the file: {msg}");
    assert!(!e.reason.trim().is_empty(), "empty reason: {e:?}");
    if let Some(line) = e.line {
        let lines = data.iter().filter(|&&b| b == b'\n' || b == b'\r').count() + 1;
        assert!(line >= 1 && line as usize <= lines, "line {line} of {lines}: {e:?}");
    }
    if let Some((c, _)) = &e.column {
        assert!(*c >= 1, "column {c}: {e:?}");
    }
}

fuzz_target!(|data: &[u8]| {
    let file = table_file();
    std::fs::write(file, data).unwrap();
    match read_joint_waypoints(file) {
        Ok(t) => {
            assert!(t.s.len() >= 2 && t.s.windows(2).all(|w| w[0] < w[1]), "{t:?}");
            assert!(t.q.iter().all(|r| r.len() == t.dof() && r.iter().all(|x| x.is_finite())), "{t:?}");
        }
        Err(e) => check(&e, file, data),
    }
    match read_points(file) {
        Ok(p) => assert!(p.len() >= 2 && p.windows(2).all(|w| w[0] != w[1]), "{p:?}"),
        Err(e) => check(&e, file, data),
    }
    match read_profile(file) {
        Ok(r) => assert!(r.s.windows(2).all(|w| w[0] < w[1]) && r.sd.iter().all(|v| *v >= 0.0), "{r:?}"),
        Err(e) => check(&e, file, data),
    }
});
