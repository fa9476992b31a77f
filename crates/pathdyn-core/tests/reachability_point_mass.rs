//! Reachability (TOPP-RA) on a point mass m moving a straight line of length
//! L with |F| <= Fmax (row alpha = m/2: F = m sdd = m u / 2), optionally a
//! speed limit (row in x alone, x <= v^2): closed-form bang-bang times, the
//! convergence order of the discrete duration, exact rows, infeasible cases.

mod support;

use pathdyn_core::solve::reachability::{solve, ReachabilitySolution};
use pathdyn_core::solve::Profile;
use pathdyn_core::space::{ConstraintSet, Limit, RowTag, Side};
use support::sets::{grid, point_mass};

const INF: f64 = f64::INFINITY;

/// Closed form: accelerate at A = F/m from v0, cruise at vmax if reached,
/// brake at A to v1 (requires |v1^2 - v0^2| <= 2 A L).
fn bang_bang_time(l: f64, a: f64, v0: f64, v1: f64, vmax: f64) -> f64 {
    let vp2 = 0.5 * (v0 * v0 + v1 * v1) + a * l;
    if vp2 <= vmax * vmax {
        let vp = vp2.sqrt();
        (vp - v0) / a + (vp - v1) / a
    } else {
        let s_up = (vmax * vmax - v0 * v0) / (2.0 * a);
        let s_down = (vmax * vmax - v1 * v1) / (2.0 * a);
        (vmax - v0) / a + (vmax - v1) / a + (l - s_up - s_down) / vmax
    }
}

/// Largest relative violation of any row, read as `crate::solve` says:
/// point i at (u_i, x_i) for i < N-1, the last at (u_{N-2}, x_{N-1}).
fn max_violation(cs: &ConstraintSet, p: &Profile) -> f64 {
    let n = cs.points();
    let u = p.u();
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let r = cs.rows(i);
        let ui = u[i.min(n - 2)];
        let xi = p.x[i];
        assert!(xi >= 0.0, "x[{i}] = {xi}");
        for k in 0..r.len() {
            let v = r.value(k, ui, xi);
            let sc = (r.alpha[k] * ui).abs() + (r.beta[k] * xi).abs() + r.gamma[k].abs();
            for (bound, excess) in [(r.hi[k], v - r.hi[k]), (r.lo[k], r.lo[k] - v)] {
                if bound.is_finite() {
                    worst = worst.max(excess / (sc + bound.abs()).max(f64::MIN_POSITIVE));
                }
            }
        }
    }
    worst
}

fn run(cs: &ConstraintSet, v0: f64, v1: f64) -> ReachabilitySolution {
    let sol = solve(cs, v0, v1).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sol.profile.s, cs.s);
    assert_eq!(sol.controllable.len(), cs.points());
    assert_eq!(sol.active.len(), cs.points());
    assert!(max_violation(cs, &sol.profile) <= 1e-9, "violation {}", max_violation(cs, &sol.profile));
    assert!((sol.profile.x[0] - v0 * v0).abs() <= 1e-15 * (1.0 + v0 * v0));
    assert_eq!(*sol.profile.x.last().unwrap(), v1 * v1);
    for (i, (&x, &(lo, hi))) in sol.profile.x.iter().zip(&sol.controllable).enumerate() {
        assert!(lo <= x * (1.0 + 1e-12) + 1e-300 && x <= hi * (1.0 + 1e-12), "x[{i}] = {x} outside K = [{lo}, {hi}]");
    }
    sol
}

#[test]
fn triangle_converges_at_second_order() {
    let (l, m, f): (f64, f64, f64) = (2.0, 3.0, 6.0);
    let exact = 2.0 * (l * m / f).sqrt();
    assert!((bang_bang_time(l, f / m, 0.0, 0.0, INF) - exact).abs() < 1e-14);
    let mut err = Vec::new();
    for n in [250, 1000, 4000] {
        let sol = run(&point_mass(l, m, f, n, None), 0.0, 0.0);
        let t = sol.profile.duration();
        err.push((t - exact) / exact);
        // Bang-bang: the force row is tight on every interval.
        for i in 0..n - 1 {
            let side = if cs_mid(l, n, i) { Side::Upper } else { Side::Lower };
            if let Some(a) = sol.active[i] {
                assert_eq!(a.0, 0);
                if !near_peak(l, n, i) {
                    assert_eq!(a.1, side, "N {n} i {i}");
                }
            } else {
                assert!(near_peak(l, n, i), "N {n}: interval {i} has no active row");
            }
        }
    }
    eprintln!("triangle relative errors {err:?}");
    // The discrete optimum is the sampled triangle except on the interval
    // holding the peak (N even: the peak is mid-interval), where it is flat:
    // a time error O(delta^2), always positive (slower).
    assert!(err.iter().all(|&e| e > 0.0));
    assert!(err[1] < 2e-3, "N = 1000: {}", err[1]);
    for w in err.windows(2) {
        let order = (w[0] / w[1]).ln() / 4f64.ln();
        assert!((order - 2.0).abs() < 0.1, "observed order {order}");
    }
}

fn cs_mid(l: f64, n: usize, i: usize) -> bool {
    let s = l * (i as f64 + 0.5) / (n - 1) as f64;
    s < 0.5 * l
}

fn near_peak(l: f64, n: usize, i: usize) -> bool {
    let d = l / (n - 1) as f64;
    (l * i as f64 / (n - 1) as f64 - 0.5 * l).abs() <= 1.01 * d
}

#[test]
fn trapezoid_with_speed_limit() {
    let (l, m, f, v) = (2.0, 3.0, 6.0, 1.2);
    let exact = l / v + v * m / f;
    assert!((bang_bang_time(l, f / m, 0.0, 0.0, v) - exact).abs() < 1e-14);
    let mut err = Vec::new();
    for n in [250, 1000, 4000] {
        let sol = run(&point_mass(l, m, f, n, Some(v)), 0.0, 0.0);
        err.push((sol.profile.duration() - exact) / exact);
        // Cruising: the speed limit holds x, no row is tight in u.
        let mid = n / 2;
        assert!((sol.profile.x[mid] - v * v).abs() < 1e-12);
        assert_eq!(sol.active[mid], None);
    }
    eprintln!("trapezoid relative errors {err:?}");
    assert!(err.iter().all(|&e| e >= 0.0));
    assert!(err[1] < 2e-3, "N = 1000: {}", err[1]);
    // O(delta^2), with a constant that depends on where the corners fall in
    // their intervals: bound each error by C / N^2 with one C.
    let c = err[0] * 249.0 * 249.0;
    assert!(err[1] <= 1.5 * c / (999.0 * 999.0) && err[2] <= 1.5 * c / (3999.0 * 3999.0), "{err:?}");
    assert!(err[2] < err[1] && err[1] < err[0]);
}

#[test]
fn nonzero_start_and_end_speeds() {
    let (l, m, f) = (2.0, 3.0, 6.0);
    let a = f / m;
    for (v0, v1, vmax) in [(0.5, 1.0, INF), (0.5, 1.0, 1.5), (2.0, 0.3, INF), (1.5, 1.5, 1.5), (0.0, 2.8, INF)] {
        let exact = bang_bang_time(l, a, v0, v1, vmax);
        let lim = if vmax.is_finite() { Some(vmax) } else { None };
        let mut last = INF;
        for n in [250, 1000, 4000] {
            let sol = run(&point_mass(l, m, f, n, lim), v0, v1);
            let e = (sol.profile.duration() - exact) / exact;
            assert!(e > -1e-12, "({v0}, {v1}, {vmax}) N {n}: faster than the optimum: {e}");
            if n == 1000 {
                assert!(e < 2e-3, "({v0}, {v1}, {vmax}): {e}");
            }
            assert!(e <= last + 1e-12, "({v0}, {v1}, {vmax}): error grew to {e} at N = {n}");
            last = e;
        }
    }
}

#[test]
fn controllable_sets_are_the_braking_curve() {
    // K_i = [max(0, v1^2 - 2 A (L - s_i)), v1^2 + 2 A (L - s_i)] exactly on the grid.
    let (l, m, f, n) = (1.5, 2.0, 5.0, 301);
    let a = f / m;
    let v1 = 0.7;
    let sol = run(&point_mass(l, m, f, n, None), 0.2, v1);
    for (i, &(lo, hi)) in sol.controllable.iter().enumerate() {
        let rest = l - sol.profile.s[i];
        let (elo, ehi) = ((v1 * v1 - 2.0 * a * rest).max(0.0), v1 * v1 + 2.0 * a * rest);
        assert!((lo - elo).abs() < 1e-12 && (hi - ehi).abs() < 1e-12, "{i}: [{lo}, {hi}] vs [{elo}, {ehi}]");
    }
}

#[test]
fn infeasible_boundary_speeds_name_the_limit() {
    let (l, m, f, n) = (1.0, 3.0, 6.0, 200);
    let a = f / m;
    // End speed above the speed limit: the last point.
    let e = solve(&point_mass(l, m, f, n, Some(1.0)), 0.0, 1.1).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (n - 1, Some(0), "velocity"));
    assert_eq!(e.s, l);
    // Start speed above the speed limit.
    let e = solve(&point_mass(l, m, f, n, Some(1.0)), 1.1, 0.0).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (0, Some(0), "velocity"));
    // Too fast to stop within L: braking force.
    let v0 = (2.0 * a * l).sqrt() * 1.01;
    let e = solve(&point_mass(l, m, f, n, None), v0, 0.0).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (0, Some(0), "torque_min"));
    // Just slow enough to stop: feasible.
    assert!(solve(&point_mass(l, m, f, n, None), v0 / 1.02, 0.0).is_ok());
    // End speed out of reach from rest: driving force.
    let e = solve(&point_mass(l, m, f, n, None), 0.0, v0).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (0, Some(0), "torque_max"));
    assert!(e.reason.contains("torque_max of joint 0"), "{}", e.reason);
}

#[test]
fn infeasible_inside_the_path_gives_the_point() {
    let (l, m, f, n) = (1.0, 3.0, 6.0, 101);
    let a = f / m;
    let j = 40;
    // A limit that no motion satisfies at point j (alpha = beta = 0).
    let mut cs = point_mass(l, m, f, n, None);
    cs.push_row(RowTag { joint: None, limit: Limit::User("blocker".into()) }, |i| {
        (0.0, 0.0, if i == j { 1.0 } else { 0.0 }, -INF, 0.5)
    });
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (j, None, "blocker_max"));
    // A row at point j that demands u <= -10 A against the force limit
    // u >= -2 A: the polygon of point j is empty; the row that fails at rest is named.
    let mut cs = point_mass(l, m, f, n, None);
    cs.push_row(RowTag { joint: Some(3), limit: Limit::Acceleration }, |i| {
        (1.0, 0.0, if i == j { 10.0 * a } else { 0.0 }, -INF, 0.0)
    });
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    // (elsewhere that row demands u <= 0: no acceleration, so sd stays 0;
    // only point j is impossible)
    assert_eq!((e.index, e.joint, e.limit.as_str()), (j, Some(3), "acceleration_max"));
    // A minimum speed at point j that cannot be braked from in time: x_j >=
    // 2 A L while stopping at L needs x_j <= 2 A (L - s_j).
    let mut cs = point_mass(l, m, f, n, None);
    cs.push_row(RowTag { joint: None, limit: Limit::User("min_speed".into()) }, |i| {
        (0.0, 1.0, 0.0, if i == j { 2.0 * a * l } else { -INF }, INF)
    });
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    assert_eq!((e.index, e.joint, e.limit.as_str()), (j, Some(0), "torque_min"));
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let cs = point_mass(1.0, 1.0, 1.0, 1, None);
    assert_eq!(solve(&cs, 0.0, 0.0).unwrap_err().limit, "grid");
    let cs = point_mass(1.0, 1.0, 1.0, 10, None);
    assert_eq!(solve(&cs, -1.0, 0.0).unwrap_err().limit, "start_speed");
    assert_eq!(solve(&cs, 0.0, f64::NAN).unwrap_err().limit, "end_speed");
    let mut bad = cs.clone();
    bad.gamma[7] = f64::NAN;
    assert_eq!(solve(&bad, 0.0, 0.0).unwrap_err().limit, "constraint_set");
    let mut bad = cs.clone();
    bad.alpha.pop();
    assert_eq!(solve(&bad, 0.0, 0.0).unwrap_err().limit, "constraint_set");
    let mut bad = cs;
    bad.s[3] = bad.s[2];
    assert_eq!(solve(&bad, 0.0, 0.0).unwrap_err().limit, "grid");
    // No limit at all: the motion is unbounded.
    let free = ConstraintSet::new(grid(5, 1.0));
    assert_eq!(solve(&free, 0.0, 0.0).unwrap_err().limit, "unbounded");
}
