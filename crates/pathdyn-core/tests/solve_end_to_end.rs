//! The whole method on the arm: path -> IK -> coefficients -> rows -> both
//! solvers, checked against each other, against every limit, for the
//! bang-bang property, for convergence in N, and by forward simulation of
//! the computed torques.

use nalgebra::Vector3;
use pathdyn_core::ik::{Derivatives, Task};
use pathdyn_core::path::CartesianPath;
use pathdyn_core::pipeline::{constraint_set, project, solve_profile, LimitSpec, Method, PathInput, Timings};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::kinematics::tip_pose;
use pathdyn_core::sim::{simulate, SimOptions};
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::motion::motion;

fn seed(r: Vector3<f64>) -> Vec<f64> {
    let rho = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let q2 = ((rho * rho + r[2] * r[2] - 0.5) / 0.5).acos();
    vec![r[1].atan2(r[0]), rho.atan2(r[2]) - (0.5 * q2.sin()).atan2(0.5 + 0.5 * q2.cos()), q2]
}

fn cases() -> Vec<(&'static str, CartesianPath)> {
    vec![
        ("vertical circle", CartesianPath::circle([0.55, 0.0, 0.45], 0.2, [0.0, 1.0, 0.0], 0.0, 1.0).unwrap()),
        ("horizontal circle", CartesianPath::circle([0.5, 0.1, 0.3], 0.25, [0.0, 0.0, 1.0], 0.0, 1.0).unwrap()),
        ("spiral", CartesianPath::spiral([0.3, 0.0], 0.6, 0.15, 2.0, 0.15).unwrap()),
    ]
}

fn input(path: &CartesianPath) -> PathInput {
    let arm = VerticalArm::default();
    PathInput::Cartesian {
        path: path.clone(),
        seed: seed(path.eval(0.0).r),
        task: Task::Position,
        closed_form: Some(arm),
        derivatives: Derivatives::Analytic,
    }
}

fn limits() -> LimitSpec {
    LimitSpec { torque: Some((vec![-25.0, -120.0, -40.0], vec![25.0, 120.0, 40.0])), ..Default::default() }
}

#[test]
fn both_solvers_agree_satisfy_every_limit_and_converge_in_n() {
    let chain = VerticalArm::default().chain();
    for (name, path) in cases() {
        let mut durations = Vec::new();
        for points in [250usize, 1000, 4000] {
            let (coeffs, cart) = project(&chain, &input(&path), points, &mut Timings::default()).unwrap();
            let cs = constraint_set(&chain, &coeffs, cart.as_ref(), &limits()).unwrap();
            let ext = solve_profile(&cs, Method::Extremals, 0.0, 0.0).unwrap();
            let rea = solve_profile(&cs, Method::Reachability, 0.0, 0.0).unwrap();
            let (te, tr) = (ext.profile.duration(), rea.profile.duration());
            assert!((te - tr).abs() / tr < 2e-3, "{name} N={points}: extremals {te} vs reachability {tr}");
            for (who, p) in [("extremals", &ext.profile), ("reachability", &rea.profile)] {
                let report = check(&cs, p);
                assert!(report.feasible, "{name} N={points} {who}: {:?}", &report.violations[..1]);
                // The torques along the motion stay within 1e-6 relative.
                let m = motion(&coeffs, p, None);
                for row in m.torque.rows() {
                    for (k, lim) in [25.0, 120.0, 40.0].iter().enumerate() {
                        assert!(row[k].abs() <= lim * (1.0 + 1e-6), "{name} {who}: torque {k} = {}", row[k]);
                    }
                }
            }
            // Bang-bang: away from the ends, some torque is at its limit at
            // (almost) every point (the exceptions are the switching steps).
            let m = motion(&coeffs, &ext.profile, None);
            let idle = m
                .torque
                .rows()
                .filter(|r| r.iter().zip([25.0, 120.0, 40.0]).all(|(t, l)| (t.abs() - l).abs() > 1e-6 * l))
                .count();
            assert!(idle <= 2 * ext.switch_points.len() + 3, "{name} N={points}: {idle} points with no limit active");
            durations.push(te);
        }
        // Convergence: the differences shrink at least like O(1/N).
        let (d1, d2) = ((durations[0] - durations[1]).abs(), (durations[1] - durations[2]).abs());
        assert!(d2 < d1 / 2.0 + 1e-12, "{name}: durations {durations:?} do not converge");
        eprintln!("{name}: durations over N = 250, 1000, 4000: {durations:?}");
    }
}

#[test]
fn forward_simulation_of_the_computed_torques_follows_the_path() {
    let chain = VerticalArm::default().chain();
    for (name, path) in cases() {
        let (coeffs, cart) = project(&chain, &input(&path), 1000, &mut Timings::default()).unwrap();
        let cs = constraint_set(&chain, &coeffs, cart.as_ref(), &limits()).unwrap();
        let sol = solve_profile(&cs, Method::Extremals, 0.0, 0.0).unwrap();
        let m = motion(&coeffs, &sol.profile, None);
        let report = simulate(&chain, &m, &SimOptions::default()).unwrap();
        assert!(report.max_tip_deviation < 1e-3, "{name}: tip leaves the path by {} m", report.max_tip_deviation);
        let arrival = report.arrival_time.expect("the tip settles at the end point");
        assert!(
            (arrival - m.duration).abs() / m.duration < 0.01,
            "{name}: arrives at {arrival} s, predicted {}",
            m.duration
        );
        // The end point really is the path's end.
        let end = tip_pose(&chain, m.q.row(m.q.len() - 1)).translation.vector;
        assert!((end - path.eval(path.length()).r).norm() < 1e-10);
    }
}
