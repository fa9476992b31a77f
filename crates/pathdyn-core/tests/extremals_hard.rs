//! Hard cases of the extremal solver on synthetic constraint sets, each
//! against a closed form derived here or against an independent greedy
//! reference (largest feasible x at every point, by bisection on brute-force
//! cuts: no code shared with the solver).

mod support;

use pathdyn_core::solve::extremals::{solve, ExtremalSolution};
use pathdyn_core::solve::{Profile, SwitchKind};
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag, Side};
use support::sets::{greedy_from_mvc, grid, max_excess, mvc_by_bisection};

fn tag(j: usize, l: Limit) -> RowTag {
    RowTag { joint: Some(j), limit: l }
}

/// The greedy reference: MVC by bisection, controllable upper bounds by a
/// backward pass, then the forward pass that takes the largest reachable x
/// below them; repeated to a fixed point.
pub fn greedy(cs: &ConstraintSet, x0: f64, x1: f64, cap: f64) -> Vec<f64> {
    let mvc = mvc_by_bisection(cs, cap).expect("MVC");
    greedy_from_mvc(cs, x0, x1, mvc, false).unwrap_or_else(|| panic!("controllable"))
}

fn duration(s: &[f64], x: &[f64]) -> f64 {
    Profile { s: s.to_vec(), x: x.to_vec() }.duration()
}

/// Bang-bang: at every point some row is active, or the point or the next
/// one lies on the MVC, or x = 0; junctions of two curves (at most two per
/// switching point and one for the end curve) and the last point excepted.
#[allow(clippy::needless_range_loop)]
fn assert_bang_bang(sol: &ExtremalSolution) {
    let x = &sol.profile.x;
    let n = x.len();
    let on = |i: usize| x[i] >= sol.mvc_x[i] * (1.0 - 1e-9);
    let mut free = 0;
    for i in 0..n - 1 {
        // The last step is bound by the rows of both of its points.
        let active = sol.active[i].is_some() || (i + 2 == n && sol.active[n - 1].is_some());
        if !active && !on(i) && !on(i + 1) && x[i] > 0.0 {
            free += 1;
        }
    }
    let allowed = 2 * sol.switch_points.len() + 1;
    assert!(free <= allowed, "{free} points with no active row (allowed {allowed})");
}

fn check(cs: &ConstraintSet, sol: &ExtremalSolution) {
    let e = max_excess(cs, &sol.profile.x);
    assert!(e <= 1e-9, "rows violated by {e:e}");
    assert_bang_bang(sol);
}

/// |alpha(s) u + b(s) x| <= 1 and |u| <= 1: the MVC is (1 + |alpha|) / b
/// with a minimum 1 / b where alpha = 0.
fn zero_inertia_set(n: usize, len: f64, alpha: impl Fn(f64) -> f64, b: impl Fn(f64) -> f64) -> ConstraintSet {
    let s = grid(n, len);
    let mut cs = ConstraintSet::new(s.clone());
    cs.push_row(tag(0, Limit::Torque), |i| (alpha(s[i]), b(s[i]), 0.0, -1.0, 1.0));
    cs.push_row(tag(0, Limit::Acceleration), |_| (1.0, 0.0, 0.0, -1.0, 1.0));
    cs
}

#[test]
fn a_zero_inertia_point_is_the_switching_point() {
    // alpha = 0.2 (s - 2) on [0, 4], b = 1. Before s* = 2 a speed above
    // x = 1 forces acceleration (alpha < 0), after it deceleration, and the
    // MVC there is 1: the profile must pass s* at x = 1, the switch from the
    // max to the min side happens there (kind zero-inertia). The time-optimal
    // motion: u = 1 (x = s) up to s = 1, the singular arc x = 1 (u = 0, the
    // torque row at its bound) to s = 3, u = -1 to rest: T = 2 + 2 + 2 = 6.
    for n in [1000, 1001] {
        let cs = zero_inertia_set(n, 4.0, |s| 0.2 * (s - 2.0), |_| 1.0);
        let sol = solve(&cs, 0.0, 0.0).unwrap();
        check(&cs, &sol);
        let d = 4.0 / (n - 1) as f64;
        assert_eq!(sol.switch_points.len(), 1, "{:?}", sol.switch_points);
        let sp = sol.switch_points[0];
        assert_eq!(sp.kind, SwitchKind::ZeroInertia);
        assert!((sp.s - 2.0).abs() <= 2.0 * d, "switch at {}", sp.s);
        let t = sol.profile.duration();
        assert!((t - 6.0).abs() / 6.0 < 2e-3, "T = {t}");
        // The singular arc.
        for (i, &s) in cs.s.iter().enumerate() {
            if (1.05..2.95).contains(&s) {
                assert!((sol.profile.x[i] - 1.0).abs() < 2.0 * d, "x({s}) = {}", sol.profile.x[i]);
            }
        }
        let reference = greedy(&cs, 0.0, 0.0, 10.0);
        let tr = duration(&cs.s, &reference);
        assert!((t - tr).abs() / tr < 1e-6, "extremals {t} vs greedy {tr}");
    }
}

#[test]
fn several_zero_inertia_points_in_a_row() {
    // alpha = 0.2 sin(pi s) on [0, 6]: zeros at s = 1..5; b varies so that the
    // MVC minima differ.
    let n = 1500;
    let cs = zero_inertia_set(n, 6.0, |s| 0.2 * (std::f64::consts::PI * s).sin(), |s| 1.0 + 0.3 * (0.7 * s).sin());
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    check(&cs, &sol);
    let d = 6.0 / (n - 1) as f64;
    assert!(sol.switch_points.len() >= 2, "{:?}", sol.switch_points);
    for sp in &sol.switch_points {
        assert_eq!(sp.kind, SwitchKind::ZeroInertia, "{sp:?}");
        assert!((sp.s - sp.s.round()).abs() <= 2.0 * d, "{sp:?} not at a zero of alpha");
    }
    let t = sol.profile.duration();
    let reference = greedy(&cs, 0.0, 0.0, 10.0);
    let tr = duration(&cs.s, &reference);
    assert!((t - tr).abs() / tr < 1e-6, "extremals {t} vs greedy {tr}");
}

/// Point mass (u in [-3, 3]) with a speed row x <= c |s - 1| on [0, 2].
fn touching_zero(n: usize, c: f64) -> ConstraintSet {
    let s = grid(n, 2.0);
    let mut cs = ConstraintSet::new(s.clone());
    cs.push_row(tag(0, Limit::Torque), |_| (1.0, 0.0, 0.0, -3.0, 3.0));
    cs.push_row(tag(0, Limit::Velocity), |i| (0.0, 1.0, 0.0, f64::NEG_INFINITY, c * (s[i] - 1.0).abs()));
    cs
}

#[test]
fn the_mvc_touching_zero_stops_the_motion_there() {
    // c = 6 > 3: the MVC falls faster than braking allows, the profile must
    // stop at s = 1 (two triangles with u = +-3 on [0, 1] and [1, 2]):
    // T = 2 * 2 sqrt(1 / 1.5) (sdd = 1.5).
    let n = 1001;
    let cs = touching_zero(n, 6.0);
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    check(&cs, &sol);
    assert_eq!(sol.profile.x[500], 0.0);
    let t = sol.profile.duration();
    let exact = 4.0 * (1.0f64 / 1.5).sqrt();
    assert!(t.is_finite() && (t - exact).abs() / exact < 2e-3, "T = {t} vs {exact}");
    assert_eq!(sol.switch_points.len(), 1);
    assert!((sol.switch_points[0].s - 1.0).abs() < 1e-12);
    assert_eq!(sol.switch_points[0].kind, SwitchKind::Discontinuity);

    // c = 2 < 3: the MVC itself can be followed (a boundary arc down to rest
    // and up again). x = 3 s meets 2 (1 - s) at s = 0.4;
    // T = 2 (2 sqrt(0.4 / 3) + sqrt(2 * 0.6)).
    let cs = touching_zero(n, 2.0);
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    check(&cs, &sol);
    assert_eq!(sol.profile.x[500], 0.0);
    let exact = 2.0 * (2.0 * (0.4f64 / 3.0).sqrt() + 1.2f64.sqrt());
    let t = sol.profile.duration();
    assert!((t - exact).abs() / exact < 2e-3, "T = {t} vs {exact}");
    assert!(sol.switch_points.is_empty(), "{:?}", sol.switch_points);
}

#[test]
fn the_active_row_changes_inside_a_backward_step() {
    // u >= -1 - x (row 0) and u >= -3 + x (row 1) cross at x = 1; u <= 2,
    // x <= 3. Braking from x = 3 to rest passes x = 1 between grid points.
    let n = 400;
    let mut cs = ConstraintSet::new(grid(n, 4.0));
    cs.push_row(tag(0, Limit::Torque), |_| (1.0, 1.0, 0.0, -1.0, f64::INFINITY));
    cs.push_row(tag(1, Limit::Torque), |_| (1.0, -1.0, 0.0, -3.0, f64::INFINITY));
    cs.push_row(tag(2, Limit::Acceleration), |_| (1.0, 0.0, 0.0, f64::NEG_INFINITY, 2.0));
    cs.push_row(tag(0, Limit::Velocity), |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, 3.0));
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    check(&cs, &sol);
    let x = &sol.profile.x;
    let mut changed = 0;
    for i in 0..n - 1 {
        let braking = x[i + 1] < x[i] && x[i] < 3.0 * (1.0 - 1e-9);
        if !braking {
            continue;
        }
        let want = if x[i] < 1.0 { 0 } else { 1 };
        // (The last step is bound by the rows of the last point instead.)
        if (x[i] - 1.0).abs() > 1e-9 && i + 2 < n {
            assert_eq!(sol.active[i], Some((want, Side::Lower)), "i = {i}, x = {}", x[i]);
        }
        if x[i] > 1.0 && x[i + 1] < 1.0 {
            changed += 1;
        }
    }
    assert_eq!(changed, 1, "one braking step crosses x = 1");
    let tr = duration(&cs.s, &greedy(&cs, 0.0, 0.0, 10.0));
    let t = sol.profile.duration();
    assert!((t - tr).abs() / tr < 1e-6, "{t} vs {tr}");
}

#[test]
fn very_fine_grids_take_linear_time() {
    let make =
        |n| zero_inertia_set(n, 6.0, |s| 0.2 * (std::f64::consts::PI * s).sin(), |s| 1.0 + 0.3 * (0.7 * s).sin());
    let small = make(10_000);
    let big = make(100_000);
    let sol = solve(&big, 0.0, 0.0).unwrap();
    check(&big, &sol);
    let t_small = solve(&small, 0.0, 0.0).unwrap().profile.duration();
    let t_big = sol.profile.duration();
    assert!((t_small - t_big).abs() / t_big < 1e-3, "{t_small} vs {t_big}");
    // The work is linear: all integrated curves together visit each grid
    // point about once.
    let visits: usize = sol.extremals.iter().map(|e| e.s.len()).sum();
    assert!(visits < 2 * big.points(), "{visits} curve points for N = {}", big.points());
    // Wall time is measured by the criterion bench `extremals` (N = 1e3, 1e5),
    // not here: a timed test fails on a loaded machine.
}

#[test]
fn tangent_switching_points_where_the_mvc_slope_returns_to_the_vertex_acceleration() {
    // Rows |u + beta(s) x| <= 1 and |u| <= A: the MVC is (1 + A) / beta, at
    // its vertex u = -A. With (1 + A) / beta = 1.2 + 0.5 cos(2 s) the slope
    // -sin(2 s) is below -A (a sink) while sin(2 s) > A and comes back to -A
    // at s_k = (pi - asin(A)) / 2 + k pi: the tangent switching points.
    let a_max = 0.3;
    let n = 3000;
    let len = 8.0;
    let s = grid(n, len);
    let mvc = |s: f64| 1.2 + 0.5 * (2.0 * s).cos();
    let mut cs = ConstraintSet::new(s.clone());
    cs.push_row(tag(0, Limit::Torque), |i| (1.0, (1.0 + a_max) / mvc(s[i]), 0.0, -1.0, 1.0));
    cs.push_row(tag(0, Limit::Acceleration), |_| (1.0, 0.0, 0.0, -a_max, a_max));
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    check(&cs, &sol);
    for (i, &si) in s.iter().enumerate() {
        assert!((sol.mvc_x[i] - mvc(si)).abs() < 1e-12 * mvc(si), "MVC at {si}");
    }
    let d = len / (n - 1) as f64;
    let predicted: Vec<f64> =
        (0..3).map(|k| (std::f64::consts::PI - a_max.asin()) / 2.0 + k as f64 * std::f64::consts::PI).collect();
    eprintln!("tangent case: {:?}, predicted {predicted:?}", sol.switch_points);
    assert!(!sol.switch_points.is_empty());
    for p in &sol.switch_points {
        assert_eq!(p.kind, SwitchKind::Tangent, "{p:?}");
        assert!(predicted.iter().any(|&q| (p.s - q).abs() <= 3.0 * d), "{p:?} vs {predicted:?}");
    }
    let tr = duration(&cs.s, &greedy(&cs, 0.0, 0.0, 10.0));
    let t = sol.profile.duration();
    assert!((t - tr).abs() / tr < 1e-6, "{t} vs {tr}");
}
