//! Brute-force cross-checks of the extremal solver on small random problems
//! (N = 30..60, a few smooth rows): against the greedy "largest feasible x at
//! every point" profile (a fixed point of backward/forward passes with
//! bisection on brute-force cuts) and against a dense dynamic programme over
//! x levels (an upper bound on the optimal time that tends to it).

mod support;

use pathdyn_core::solve::extremals::solve;
use pathdyn_core::solve::Profile;
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use support::sets::{greedy_from_mvc, mvc_by_bisection};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

/// Rows `lo <= alpha u + beta x + gamma <= hi` with smooth random
/// coefficients, |alpha| in [0.3, 1] (no zero inertia: the greedy reference
/// assumes the step sets are monotone), |gamma| < lo so rest is admissible,
/// and a speed row.
fn random_set(seed: &mut u64) -> ConstraintSet {
    let n = 30 + (lcg(seed) * 31.0) as usize;
    let len = 1.0 + lcg(seed);
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s.clone());
    let rows = 2 + (lcg(seed) * 3.0) as usize;
    for j in 0..rows {
        let mut r = [0.0; 10];
        for v in r.iter_mut() {
            *v = lcg(seed);
        }
        let sign = if r[0] < 0.5 { -1.0 } else { 1.0 };
        let (lo, hi) = (-(1.0 + r[8]), 1.0 + r[9]);
        let sv = s.clone();
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Torque }, move |i| {
            let x = sv[i];
            let a = sign * (0.3 + 0.7 * (0.5 + 0.5 * (3.0 * r[1] * x + 6.0 * r[2]).sin()));
            let b = 1.6 * (4.0 * r[3] * x + 6.0 * r[4]).sin();
            let g = 0.25 * (5.0 * r[5] * x + 6.0 * r[6]).sin();
            (a, b, g, lo, hi)
        });
    }
    let (p, w) = (lcg(seed) * 6.0, 1.0 + 4.0 * lcg(seed));
    let sv = s.clone();
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Velocity }, move |i| {
        (0.0, 1.0, 0.0, f64::NEG_INFINITY, 1.5 + (w * sv[i] + p).sin())
    });
    cs
}

/// Greedy largest-feasible profile (see extremals_hard.rs for the same idea).
fn greedy(cs: &ConstraintSet, x0: f64, x1: f64, cap: f64) -> Option<Vec<f64>> {
    let mvc = mvc_by_bisection(cs, cap)?;
    greedy_from_mvc(cs, x0, x1, mvc, true)
}

/// Whether the step i -> i+1 between levels satisfies the rows.
fn step_ok(cs: &ConstraintSet, i: usize, xa: f64, xb: f64) -> bool {
    let n = cs.points();
    let u = (xb - xa) / (cs.s[i + 1] - cs.s[i]);
    let inside = |p: usize, x: f64| {
        let r = cs.rows(p);
        (0..r.len()).all(|k| {
            let v = r.value(k, u, x);
            v >= r.lo[k] && v <= r.hi[k]
        })
    };
    inside(i, xa) && (i + 2 < n || inside(n - 1, xb))
}

/// Dense DP over K levels per point, x = cap_i (j / K)^2 (fine at low speed),
/// plus the boundary values.
fn dp(cs: &ConstraintSet, x0: f64, x1: f64, caps: &[f64], k: usize) -> f64 {
    let n = cs.points();
    let levels = |i: usize| -> Vec<f64> {
        if i == 0 {
            return vec![x0];
        }
        if i == n - 1 {
            return vec![x1];
        }
        (0..=k).map(|j| caps[i] * (j as f64 / k as f64).powi(2)).collect()
    };
    let mut prev_x = levels(0);
    let mut prev_t: Vec<f64> = vec![0.0];
    for i in 0..n - 1 {
        let next_x = levels(i + 1);
        let d = cs.s[i + 1] - cs.s[i];
        let mut next_t = vec![f64::INFINITY; next_x.len()];
        for (a, &xa) in prev_x.iter().enumerate() {
            if !prev_t[a].is_finite() {
                continue;
            }
            for (b, &xb) in next_x.iter().enumerate() {
                let v = xa.sqrt() + xb.sqrt();
                if v <= 0.0 || !step_ok(cs, i, xa, xb) {
                    continue;
                }
                let t = prev_t[a] + 2.0 * d / v;
                if t < next_t[b] {
                    next_t[b] = t;
                }
            }
        }
        prev_x = next_x;
        prev_t = next_t;
    }
    prev_t[0]
}

fn duration(s: &[f64], x: &[f64]) -> f64 {
    Profile { s: s.to_vec(), x: x.to_vec() }.duration()
}

#[test]
fn random_problems_match_the_greedy_fixed_point_and_a_dense_dp() {
    let mut seed = 20261212u64;
    let mut compared = 0;
    let mut with_dp = 0;
    for case in 0..40 {
        let cs = random_set(&mut seed);
        let (v0, v1) = if case % 4 == 3 { (0.3, 0.2) } else { (0.0, 0.0) };
        let reference = greedy(&cs, v0 * v0, v1 * v1, 4.0);
        let ours = solve(&cs, v0, v1);
        let (Some(reference), Ok(sol)) = (reference, ours.as_ref()) else {
            // Both must agree that the problem is infeasible.
            assert!(ours.is_err(), "case {case}: solver found a profile the reference could not");
            continue;
        };
        let t = sol.profile.duration();
        let tr = duration(&cs.s, &reference);
        assert!((t - tr).abs() / tr < 1e-7, "case {case}: extremals {t} vs greedy {tr}");
        for (i, (&a, &b)) in sol.profile.x.iter().zip(&reference).enumerate() {
            assert!((a - b).abs() <= 1e-7 * (1.0 + b), "case {case}, point {i}: {a} vs {b}");
        }
        compared += 1;
        if case % 5 == 0 {
            // The DP's levels are feasible points, so it can only be slower;
            // doubling the levels (a superset) brings it closer.
            let tdp = dp(&cs, v0 * v0, v1 * v1, &sol.mvc_x, 200);
            let tdp2 = dp(&cs, v0 * v0, v1 * v1, &sol.mvc_x, 400);
            eprintln!("case {case}: extremals {t:.6}, DP(200) {tdp:.6}, DP(400) {tdp2:.6}");
            assert!(tdp2 >= t * (1.0 - 1e-9), "case {case}: DP {tdp2} beats the optimum {t}");
            assert!(tdp2 <= tdp * (1.0 + 1e-12));
            assert!(tdp2 - t <= 0.7 * (tdp - t) + 1e-9 * t, "case {case}: DP not converging to {t}");
            assert!(tdp2 <= t * 1.03, "case {case}: DP {tdp2} vs {t}");
            with_dp += 1;
        }
    }
    assert!(compared >= 30, "only {compared} feasible cases");
    assert!(with_dp >= 4);
}
