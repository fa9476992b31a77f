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

/// Bisection steps for the largest controllable x (relative resolution
/// 2^-60 of the bracket, far below the check's 1e-9).
const BISECT: usize = 60;
/// Slack when comparing an interval's ends in the forward pass: rounding of
/// the bisection result, relative to the values compared.
const SLACK: f64 = 1e-9;

/// The admissible u at point i for a given x, or None.
fn u_interval(cs: &ConstraintSet, i: usize, x: f64) -> Option<(f64, f64)> {
    let r = cs.rows(i);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..r.len() {
        let rest = r.beta[k] * x + r.gamma[k];
        let a = r.alpha[k];
        if a == 0.0 {
            if rest < r.lo[k] || rest > r.hi[k] {
                return None;
            }
        } else {
            let (l, h) = ((r.lo[k] - rest) / a, (r.hi[k] - rest) / a);
            let (l, h) = if a > 0.0 { (l, h) } else { (h, l) };
            lo = lo.max(l);
            hi = hi.min(h);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

fn intersect(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let ((l1, h1), (l2, h2)) = (a?, b?);
    let (l, h) = (l1.max(l2), h1.min(h2));
    (l <= h).then_some((l, h))
}

/// The admissible u at point i (and, for the last interval, at the end
/// point with x_end) that take x into [t_lo, t_hi] at point i+1.
fn step(cs: &ConstraintSet, i: usize, x: f64, t: (f64, f64), x_end: f64) -> Option<(f64, f64)> {
    let n = cs.points();
    let ds = cs.s[i + 1] - cs.s[i];
    let mut iv = u_interval(cs, i, x);
    if i + 2 == n {
        iv = intersect(iv, u_interval(cs, n - 1, x_end));
    }
    intersect(iv, Some(((t.0 - x) / ds, (t.1 - x) / ds)))
}

fn time_optimal(cs: &ConstraintSet, start_speed: f64, end_speed: f64) -> Profile {
    let n = cs.points();
    let x_end = end_speed * end_speed;
    let target = |i: usize, top: f64| if i + 1 == n - 1 { (x_end, x_end) } else { (0.0, top) };
    // Backward: the largest controllable x at every point (the set is an
    // interval containing 0 here: the arm can rest anywhere on the path).
    let mut xb = vec![0.0; n];
    xb[n - 1] = x_end;
    for i in (0..n - 1).rev() {
        let t = target(i, xb[i + 1]);
        let ok = |x: f64| step(cs, i, x, t, x_end).is_some();
        assert!(ok(0.0), "rest is not controllable at point {i}");
        let mut hi = 1.0;
        while ok(hi) {
            hi *= 2.0;
            assert!(hi < 1e9, "unbounded speed at point {i}");
        }
        let mut lo = 0.0;
        for _ in 0..BISECT {
            let mid = 0.5 * (lo + hi);
            if ok(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        xb[i] = lo;
    }
    // Forward: the largest u that stays controllable.
    let mut x = vec![0.0; n];
    x[0] = (start_speed * start_speed).min(xb[0]);
    for i in 0..n - 1 {
        let ds = cs.s[i + 1] - cs.s[i];
        let t = target(i, xb[i + 1]);
        let (_, uhi) = step(cs, i, x[i], t, x_end)
            .or_else(|| step(cs, i, x[i] * (1.0 - SLACK), t, x_end))
            .unwrap_or_else(|| panic!("forward pass stuck at point {i}"));
        x[i + 1] = if i + 2 == n { x_end } else { (x[i] + uhi * ds).clamp(0.0, xb[i + 1]) };
    }
    Profile { s: cs.s.clone(), x }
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
