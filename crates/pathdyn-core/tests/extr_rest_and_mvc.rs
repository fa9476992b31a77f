//! The extremals solver's per-point admissible band `[x_lo, x_L]` where rows
//! do not hold at rest (`gamma` outside `[lo, hi]`, so slow motion may be
//! forbidden and the u interval at x = 0 must be evaluated) and where they
//! do (the solver then skips that evaluation). Checked against a brute
//! force independent of the solver: the u interval of every row separately
//! and bisection on its emptiness, and against the reachability solver's
//! duration on the same sets.

mod support;

use support::sets::cut;

use pathdyn_core::solve::check::check;
use pathdyn_core::solve::{extremals, reachability};
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn admissible(cs: &ConstraintSet, i: usize, x: f64) -> bool {
    let (l, h) = cut(cs, i, x);
    l <= h
}

/// `[x_lo, x_L]` at point i by scanning and bisection (the set is an
/// interval: the projection of a convex polygon); None if empty below `top`.
fn brute_band(cs: &ConstraintSet, i: usize, top: f64) -> Option<(f64, f64)> {
    let steps = 4000;
    let inside = (0..=steps).map(|j| top * j as f64 / steps as f64).find(|&x| admissible(cs, i, x))?;
    let bisect = |mut a: f64, mut b: f64| {
        // a outside, b inside (or the reverse): 200 halvings.
        let a_in = admissible(cs, i, a);
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if admissible(cs, i, mid) == a_in {
                a = mid
            } else {
                b = mid
            }
        }
        0.5 * (a + b)
    };
    let lo = if admissible(cs, i, 0.0) { 0.0 } else { bisect(0.0, inside) };
    let mut hi_out = inside;
    while admissible(cs, i, hi_out) {
        hi_out = 2.0 * hi_out + 1.0;
    }
    Some((lo, bisect(inside, hi_out)))
}

/// Random rows on a grid: torque-like rows `u a + x b + g` with `g` drawn so
/// that at some points a row fails at rest (|g| above its bound), rows with
/// `alpha = 0` at some points, and a speed cap `x <= 4`.
fn random_set(seed: &mut u64, n: usize, rows: usize, rest_fails: bool) -> ConstraintSet {
    let mut cs = ConstraintSet::new((0..n).map(|i| i as f64 / (n - 1) as f64).collect());
    for j in 0..rows {
        let mut vals = Vec::new();
        for _ in 0..n {
            let a = if lcg(seed) < 0.1 { 0.0 } else { 2.0 * lcg(seed) - 1.0 };
            let b = 2.0 * lcg(seed) - 1.0;
            let bound = 1.0 + lcg(seed);
            let g = if rest_fails { 3.0 * (2.0 * lcg(seed) - 1.0) } else { 0.4 * lcg(seed) - 0.2 };
            vals.push((a, b, g, -bound, bound));
        }
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Torque }, |i| vals[i]);
    }
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, 4.0));
    cs
}

#[test]
fn the_mvc_is_the_top_of_each_band_with_or_without_rows_failing_at_rest() {
    let mut seed = 20261212u64;
    let mut compared = 0;
    for case in 0..40 {
        let rest_fails = case % 2 == 1;
        let cs = random_set(&mut seed, 30, 3, rest_fails);
        let Ok(sol) = extremals::solve(&cs, 0.0, 0.0) else { continue };
        for i in 0..cs.points() {
            let (_, hi) = brute_band(&cs, i, 4.0).expect("a solved set has a non-empty band everywhere");
            let xl = sol.mvc_x[i];
            assert!((xl - hi).abs() <= 1e-9 * (1.0 + hi), "case {case} point {i}: MVC {xl} vs brute force {hi}");
            compared += 1;
        }
    }
    assert!(compared >= 300, "only {compared} points compared");
}

#[test]
fn a_start_below_the_lowest_admissible_speed_names_that_speed() {
    // Rows failing at rest at every point: u + x... with u <= 2 x - 3 and
    // u >= -1 forbid x < 1 (and random perturbations of that).
    let mut seed = 99u64;
    for case in 0..20 {
        let n = 12;
        let mut cs = ConstraintSet::new((0..n).map(|i| i as f64 / (n - 1) as f64).collect());
        let c: Vec<(f64, f64, f64)> =
            (0..n).map(|_| (0.5 + lcg(&mut seed), 1.0 + lcg(&mut seed), 2.0 + 2.0 * lcg(&mut seed))).collect();
        // alpha u - beta x + gamma <= 0 (fails at rest: gamma > 0).
        cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |i| {
            (c[i].0, -c[i].1, c[i].2, f64::NEG_INFINITY, 0.0)
        });
        cs.push_row(RowTag { joint: Some(1), limit: Limit::Acceleration }, |_| (1.0, 0.0, 0.0, -1.0, 1.0));
        cs.push_row(RowTag { joint: Some(1), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, 50.0));
        let (lo, _) = brute_band(&cs, 0, 50.0).expect("band at the start");
        assert!(lo > 0.1, "case {case}: the construction forbids slow motion ({lo})");
        let err = extremals::solve(&cs, 0.0, 0.0).expect_err("start at rest is below x_lo");
        assert_eq!((err.index, err.joint, err.limit.as_str()), (0, Some(0), "torque_max"), "case {case}: {err:?}");
        let bound: f64 = err
            .reason
            .split("vs bound ")
            .nth(1)
            .and_then(|r| r.split(',').next())
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("case {case}: no bound in {:?}", err.reason));
        assert!((bound - lo).abs() <= 1e-6 * lo, "case {case}: x_lo {bound} vs brute force {lo}");
        // Started at the admissible lowest speed, both solvers agree.
        let v0 = (lo * (1.0 + 1e-6)).sqrt();
        let v1 = v0 * 1.2;
        match (extremals::solve(&cs, v0, v1), reachability::solve(&cs, v0, v1)) {
            (Ok(e), Ok(r)) => {
                assert!(check(&cs, &e.profile).feasible, "case {case}: extremals profile fails the check");
                let (te, tr) = (e.profile.duration(), r.profile.duration());
                assert!((te - tr).abs() <= 2e-3 * tr, "case {case}: extremals {te} s vs reachability {tr} s");
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("case {case}: solvers disagree: {:?} vs {:?}", a.err(), b.err()),
        }
    }
}

#[test]
fn random_sets_with_rows_failing_at_rest_agree_with_reachability() {
    let mut seed = 4242u64;
    let mut both = 0;
    for case in 0..60 {
        let cs = random_set(&mut seed, 40, 3, case % 3 != 0);
        match (extremals::solve(&cs, 0.0, 0.0), reachability::solve(&cs, 0.0, 0.0)) {
            (Ok(e), Ok(r)) => {
                assert!(check(&cs, &e.profile).feasible, "case {case}: extremals profile fails the check");
                let (te, tr) = (e.profile.duration(), r.profile.duration());
                assert!((te - tr).abs() <= 2e-3 * tr, "case {case}: extremals {te} s vs reachability {tr} s");
                both += 1;
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("case {case}: solvers disagree: {:?} vs {:?}", a.err(), b.err()),
        }
    }
    assert!(both >= 10, "only {both} cases solved by both");
}
