//! The extremals solver on fine grids: the UR5 joint-waypoint example
//! (velocity, acceleration and torque limits, zero-inertia switching points
//! where joint 2's acceleration row has `alpha = q'_2 / 2 = 0`) against the
//! reachability solver on the same constraint set, and the profile checked
//! against every row.

use std::path::{Path, PathBuf};

use pathdyn_core::path::JointPath;
use pathdyn_core::pipeline::{constraint_set, project, LimitSpec, PathInput, Timings};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::{extremals, reachability};
use pathdyn_core::space::ConstraintSet;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The example's joint waypoints: header `s,q1..q6`, then one row per knot.
fn waypoints() -> (Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(repo().join("examples/ur5-joint-waypoints/path.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().unwrap();
    assert_eq!(header.split(',').count(), 7, "header s,q1..q6: {header}");
    let (mut s, mut q) = (Vec::new(), Vec::new());
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|t| t.trim().parse().unwrap()).collect();
        assert_eq!(v.len(), 7, "row {line}");
        s.push(v[0]);
        q.push(v[1..].to_vec());
    }
    (s, q)
}

/// The acceleration limits of examples/ur5-joint-waypoints/problem.toml
/// (`acceleration = [...]` under `[limits]`), read from the file.
fn example_acceleration() -> Vec<f64> {
    let text = std::fs::read_to_string(repo().join("examples/ur5-joint-waypoints/problem.toml")).unwrap();
    let line = text.lines().find(|l| l.trim_start().starts_with("acceleration")).unwrap();
    let list = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
    list.split(',').map(|t| t.trim().parse().unwrap()).collect()
}

/// The UR5 example's constraint set on `points` grid points.
fn ur5_set(points: usize) -> ConstraintSet {
    let chain = load_chain(&repo().join("robots/ur5.urdf"), Some("base_link"), Some("tool0")).unwrap();
    let (s, q) = waypoints();
    let path = PathInput::Joint(JointPath::new(&s, &q).unwrap());
    let (coeffs, cart) = project(&chain, &path, points, &mut Timings::default()).unwrap();
    let effort: Vec<f64> = chain.joints.iter().map(|j| j.limits.effort).collect();
    let limits = LimitSpec {
        torque: Some((effort.iter().map(|e| -e).collect(), effort)),
        velocity: Some(chain.joints.iter().map(|j| j.limits.velocity).collect()),
        acceleration: Some(example_acceleration()),
        ..Default::default()
    };
    constraint_set(&chain, &coeffs, cart.as_ref(), &limits).unwrap()
}

/// Both solvers on `cs`: the durations agree within `rel` and both profiles
/// satisfy every row. Returns the extremals' duration.
fn agree(cs: &ConstraintSet, rel: f64, what: &str) -> f64 {
    let ext = extremals::solve(cs, 0.0, 0.0).unwrap_or_else(|e| panic!("{what}: extremals failed: {e:?}"));
    let rea = reachability::solve(cs, 0.0, 0.0).unwrap_or_else(|e| panic!("{what}: reachability failed: {e:?}"));
    let (te, tr) = (ext.profile.duration(), rea.profile.duration());
    assert!((te - tr).abs() <= rel * tr, "{what}: extremals {te} vs reachability {tr}");
    for (who, p) in [("extremals", &ext.profile), ("reachability", &rea.profile)] {
        let report = check(cs, p);
        assert!(report.feasible, "{what} {who}: {:?}", &report.violations[..report.violations.len().min(3)]);
    }
    te
}

#[test]
fn ur5_example_solves_on_a_fine_grid_as_reachability_does() {
    let points: usize = std::env::var("PATHDYN_FINE_POINTS").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let cs = ur5_set(points);
    let te = agree(&cs, 1e-6, &format!("UR5 N={points}"));
    // The same motion as on the example's own grid, to the discretisation's
    // O(1/N) (the coarse grid's duration differs by far less than 1 %).
    let coarse = agree(&ur5_set(1000), 1e-6, "UR5 N=1000");
    assert!((te - coarse).abs() < 1e-2 * coarse, "N={points}: {te} vs N=1000: {coarse}");
}
