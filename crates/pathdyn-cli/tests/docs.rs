//! The examples in docs/problem-format.md are valid problem parts: every
//! Cartesian `[path]` block, completed with the default arm, limits and a
//! grid, passes the checks; its `ik_seed` puts the tip on the path's start
//! (forward kinematics of the default arm, written out here).

use pathdyn_cli::problem::{PathSpec, Problem};
use std::path::{Path, PathBuf};

fn blocks(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```toml") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => out.push(current.take().unwrap()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    out
}

fn tip(q: &[f64]) -> [f64; 3] {
    let (a, b) = (q[1], q[1] + q[2]);
    let rho = 0.5 * a.sin() + 0.5 * b.sin();
    [rho * q[0].cos(), rho * q[0].sin(), 0.5 * a.cos() + 0.5 * b.cos()]
}

#[test]
fn cartesian_path_blocks_of_the_docs_are_valid_and_seeded_on_their_start() {
    let doc = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/problem-format.md");
    let text = std::fs::read_to_string(doc).unwrap();
    let mut checked = Vec::new();
    for b in blocks(&text) {
        if !b.contains("[path]") || b.contains("joint-waypoints") || b.contains("\"points\"") {
            continue;
        }
        let full = format!(
            "[robot]\nbuiltin = \"vertical-arm\"\n{b}[limits]\ntorque = [25.0, 120.0, 40.0]\n[grid]\npoints = 100\n"
        );
        let p = Problem::from_toml_str(&full, Path::new("docs.toml")).unwrap_or_else(|e| panic!("{e}\n{full}"));
        let start = match &p.path {
            PathSpec::Line { from, .. } => *from,
            PathSpec::Circle { circle: c, .. } => {
                // normal along z in the docs: u = x, v = y
                assert_eq!(c.normal, [0.0, 0.0, 1.0]);
                let (s, co) = c.start_angle.sin_cos();
                [c.center[0] + c.radius * co, c.center[1] + c.radius * s, c.center[2]]
            }
            PathSpec::Spiral { spiral: s, .. } => [s.start[0] + s.radius, s.start[1], s.z],
            other => panic!("unexpected {}", other.type_name()),
        };
        let t = tip(p.path.ik_seed().unwrap());
        for i in 0..3 {
            assert!((t[i] - start[i]).abs() < 1e-12, "{}: tip {t:?}, start {start:?}", p.path.type_name());
        }
        checked.push(p.path.type_name());
    }
    assert_eq!(checked, vec!["line", "circle", "spiral"]);
}
