//! The extremal solver against closed forms: a point mass on a line.
//!
//! A mass m on a line of length L with |F| <= Fmax: tau = m sdd and
//! sdd = u / 2, so the row is alpha = m / 2, beta = gamma = 0, |.| <= Fmax.
//! Bang-bang time: T = 2 sqrt(L m / Fmax); with a speed limit v (row in x
//! only, beta = 1, hi = v^2) the trapezoid T = L / v + v m / Fmax.

mod support;

use pathdyn_core::solve::extremals::{solve, ExtremalSolution};
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use support::sets::{self, grid, max_excess};

const M: f64 = 2.0;
const FMAX: f64 = 3.0;
const L: f64 = 1.5;

fn point_mass(n: usize, vmax: Option<f64>) -> ConstraintSet {
    sets::point_mass(L, M, FMAX, n, vmax)
}

fn run(n: usize, vmax: Option<f64>, v0: f64, v1: f64) -> (ConstraintSet, ExtremalSolution) {
    let cs = point_mass(n, vmax);
    let sol = solve(&cs, v0, v1).expect("feasible");
    let e = max_excess(&cs, &sol.profile.x);
    assert!(e <= 1e-9, "rows violated by {e:e} relative");
    (cs, sol)
}

#[test]
fn triangle_profile_matches_the_closed_form_at_the_grid_points() {
    let a = FMAX / M; // sdd
    for n in [251, 1000, 1001] {
        let (cs, sol) = run(n, None, 0.0, 0.0);
        for (i, &s) in cs.s.iter().enumerate() {
            let exact = (2.0 * a * s).min(2.0 * a * (L - s));
            assert!((sol.profile.x[i] - exact).abs() <= 1e-12 * (1.0 + exact), "n={n} i={i}");
        }
        assert!(sol.switch_points.is_empty(), "a bang-bang triangle has no switching point on the MVC");
    }
}

fn conv_order(f: impl Fn(usize) -> f64, exact: f64) -> (Vec<f64>, f64) {
    let errs: Vec<f64> = [250usize, 1000, 4000].iter().map(|&n| (f(n) - exact).abs() / exact).collect();
    // The smaller of the two observed orders (N 250 -> 1000 and 1000 -> 4000).
    let order = ((errs[0] / errs[1]).ln() / 4f64.ln()).min((errs[1] / errs[2]).ln() / 4f64.ln());
    (errs, order)
}

#[test]
fn triangle_duration_converges_to_two_sqrt_l_m_over_f() {
    let exact = 2.0 * (L * M / FMAX).sqrt();
    let (errs, order) = conv_order(|n| run(n, None, 0.0, 0.0).1.profile.duration(), exact);
    eprintln!("triangle: relative errors at N = 250, 1000, 4000: {errs:?}, observed order {order:.2}");
    assert!(errs[1] < 2e-3, "within 0.2% at N = 1000");
    assert!(errs[0] > errs[1] && errs[1] > errs[2]);
    assert!(order > 1.8, "second order expected, got {order}");
}

#[test]
fn trapezoid_with_a_speed_limit_is_a_boundary_arc() {
    // v^2 / (2 a) = 0.27 falls between grid points for all three N.
    let v = 0.9;
    let exact = L / v + v * M / FMAX;
    let (errs, order) = conv_order(|n| run(n, Some(v), 0.0, 0.0).1.profile.duration(), exact);
    eprintln!("trapezoid: relative errors at N = 250, 1000, 4000: {errs:?}, observed order {order:.2}");
    assert!(errs[1] < 2e-3);
    assert!(order > 1.8, "second order expected, got {order}");
    // The cruise lies on the MVC, with the speed row active there.
    let (cs, sol) = run(1000, Some(v), 0.0, 0.0);
    let a = FMAX / M;
    for (i, &s) in cs.s.iter().enumerate() {
        let exact = (2.0 * a * s).min(2.0 * a * (L - s)).min(v * v);
        assert!((sol.profile.x[i] - exact).abs() <= 1e-12, "i={i}");
        if (s - L / 2.0).abs() < 0.3 {
            assert_eq!(sol.active[i], Some((1, pathdyn_core::space::constraints::Side::Upper)), "i={i}");
        }
    }
    assert!(sol.mvc_x.iter().all(|&m| (m - v * v).abs() < 1e-15));
}

#[test]
fn non_zero_start_and_end_speeds() {
    let (v0, v1) = (0.5, 0.8);
    let a = FMAX / M;
    let vp = ((v0 * v0 + v1 * v1) / 2.0 + a * L).sqrt();
    let exact = (2.0 * vp - v0 - v1) / a;
    let (errs, order) = conv_order(|n| run(n, None, v0, v1).1.profile.duration(), exact);
    eprintln!("speeds {v0}, {v1}: relative errors {errs:?}, order {order:.2}");
    assert!(errs[1] < 2e-3);
    let (_, sol) = run(1000, None, v0, v1);
    assert!((sol.profile.x[0] - v0 * v0).abs() < 1e-15);
    assert!((sol.profile.x[999] - v1 * v1).abs() < 1e-15);
}

#[test]
fn impossible_boundary_speeds_are_reported() {
    // Start too fast to brake to rest within L: sd0^2 > 2 a L.
    let cs = point_mass(200, None);
    let a = FMAX / M;
    let err = solve(&cs, (2.0 * a * L).sqrt() * 1.01, 0.0).unwrap_err();
    assert_eq!(err.limit, "x_min");
    assert!(err.reason.contains("start speed"), "{}", err.reason);
    // End speed out of reach from rest.
    let err = solve(&cs, 0.0, (2.0 * a * L).sqrt() * 1.01).unwrap_err();
    assert_eq!(err.index, 199);
    assert_eq!(err.limit, "torque_max");
    assert_eq!(err.joint, Some(0));
    // Start above a speed limit.
    let cs = point_mass(200, Some(1.0));
    let err = solve(&cs, 1.1, 0.0).unwrap_err();
    assert_eq!((err.index, err.limit.as_str()), (0, "velocity"));
}

#[test]
fn an_empty_mvc_names_the_point_and_the_row() {
    // A load that needs more force than the drive has, on [0.9, 1.1]: the
    // torque row asks u in [(-3 - 5), (3 - 5)] = [-8, -2], the acceleration
    // row |u| <= 1: no u at any x.
    let n = 300;
    let mut cs = ConstraintSet::new(grid(n, 2.0));
    let s = cs.s.clone();
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Torque }, |i| {
        let g = if (0.9..=1.1).contains(&s[i]) { 5.0 } else { 0.0 };
        (1.0, 0.0, g, -3.0, 3.0)
    });
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Acceleration }, |_| (1.0, 0.0, 0.0, -1.0, 1.0));
    let err = solve(&cs, 0.0, 0.0).unwrap_err();
    assert!((0.9..=1.1).contains(&err.s), "{err:?}");
    assert_eq!(cs.s[err.index], err.s);
    assert_eq!(err.joint, Some(1));
    assert_eq!(err.limit, "torque_max");
}
