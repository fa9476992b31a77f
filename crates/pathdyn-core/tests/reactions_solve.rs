//! A time-optimal motion with a bearing-force limit (space::reaction_rows)
//! is slower than without it, and the reactions along it, recomputed from
//! the motion's states by robot::reactions::joint_wrenches (not from the
//! rows), stay within the limit at every grid point.
//!
//! The solver: `time_optimal` below, a small TOPP-RA (backward controllable
//! sets by bisection in x, greedy forward pass) on the discretisation of
//! `pathdyn_core::solve` (rows of point i at (u_i, x_i), the last point's at
//! (u_{N-2}, x_{N-1})). Every profile it returns is verified with
//! `solve::check::check`. When `solve::reachability::solve(cs, start, end)`
//! is in the tree, `time_optimal` can be replaced by it (same arguments,
//! `.profile` of the result).
#![allow(clippy::needless_range_loop)]

use pathdyn_core::path::JointPath;
use pathdyn_core::projection::coefficients;
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::reactions::{joint_wrenches, reaction_coefficients, BearingLoads, ReactionWorkspace};
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::motion::path_acceleration;
use pathdyn_core::solve::Profile;
use pathdyn_core::space::reaction_rows::{reaction_rows, ReactionLimit, DEFAULT_SIDES};
use pathdyn_core::space::rows::{torque_rows, velocity_rows};
use pathdyn_core::space::ConstraintSet;

/// The time-optimal profile by the reachability solver.
fn time_optimal(cs: &ConstraintSet, start_speed: f64, end_speed: f64) -> Profile {
    pathdyn_core::solve::reachability::solve(cs, start_speed, end_speed).expect("feasible").profile
}

#[test]
fn bearing_force_limit_slows_the_motion_and_holds_along_it() {
    let arm = VerticalArm::default();
    let chain = arm.chain();
    let n = chain.dof();
    let path =
        JointPath::new(&[0.0, 0.5, 1.0], &[vec![-1.0, -0.6, 0.9], vec![0.2, 0.4, 0.3], vec![1.2, 0.9, -0.8]]).unwrap();
    let samples = path.sample(151).unwrap();
    let co = coefficients(&chain, samples.clone());
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    let mut base = ConstraintSet::new(samples.s.clone());
    torque_rows(&mut base, &co.a, &co.b, &co.c, &[-60.0, -160.0, -45.0], &[60.0, 160.0, 45.0], None, None).unwrap();
    velocity_rows(&mut base, &samples.dq, &[-2.5; 3], &[2.5; 3]).unwrap();

    let free = time_optimal(&base, 0.0, 0.0);
    let report = check(&base, &free);
    assert!(report.feasible, "unlimited profile violates its rows: {:?}", &report.violations[..1]);

    // Radial force of the shoulder joint (1) along the unlimited motion and at rest.
    let radial_along = |p: &Profile| -> Vec<f64> {
        let sdd = path_acceleration(p);
        let mut ws = ReactionWorkspace::new(&chain);
        let mut w = vec![[0.0; 6]; n];
        (0..p.s.len())
            .map(|i| {
                let (dq, ddq) = (samples.dq.row(i), samples.ddq.row(i));
                let x = p.x[i].max(0.0);
                let sd = x.sqrt();
                let qd: Vec<f64> = dq.iter().map(|d| d * sd).collect();
                let qdd: Vec<f64> = (0..n).map(|k| dq[k] * sdd[i] + ddq[k] * x).collect();
                joint_wrenches(&chain, &mut ws, samples.q.row(i), &qd, &qdd, &mut w);
                BearingLoads::of(&chain.joints[1].axis, &w[1]).radial_norm()
            })
            .collect()
    };
    let peak = radial_along(&free).into_iter().fold(0.0, f64::max);
    let rest = radial_along(&Profile { s: samples.s.clone(), x: vec![0.0; samples.s.len()] });
    let rest_max = rest.into_iter().fold(0.0, f64::max);
    let limit = rest_max + 0.4 * (peak - rest_max);
    let cos = (std::f64::consts::PI / (2.0 * DEFAULT_SIDES as f64)).cos();
    assert!(peak > 1.2 * rest_max, "the motion should load the bearing beyond its weight: {peak} vs {rest_max}");
    assert!(limit * cos > rest_max, "the limit must let the arm rest on the path");

    let mut cs = base.clone();
    reaction_rows(&mut cs, &chain, &rc, &[ReactionLimit::RadialForce { joint: 1, max: limit }], DEFAULT_SIDES).unwrap();
    let limited = time_optimal(&cs, 0.0, 0.0);
    let report = check(&cs, &limited);
    assert!(report.feasible, "limited profile violates its rows: {:?}", &report.violations[..1]);
    let (t_free, t_lim) = (free.duration(), limited.duration());
    assert!(t_free.is_finite() && t_lim.is_finite());
    assert!(t_lim > t_free * 1.01, "the limit should slow the motion: {t_lim} vs {t_free}");

    let along = radial_along(&limited);
    let worst = along.iter().cloned().fold(0.0, f64::max);
    for (i, f) in along.iter().enumerate() {
        assert!(*f <= limit * (1.0 + 1e-9), "point {i}: radial force {f} over the limit {limit}");
    }
    // The limit is what shapes the motion: it is reached within the polygon's margin.
    assert!(worst >= limit * cos * (1.0 - 1e-6), "the limit never binds: {worst} vs {limit}");
    eprintln!(
        "durations: free {t_free:.4} s, with |F_radial,1| <= {limit:.1} N: {t_lim:.4} s; \
         peak radial force {peak:.1} N -> {worst:.1} N"
    );
}
