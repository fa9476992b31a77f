//! Reachability (TOPP-RA) on random feasible constraint sets (alpha of both
//! signs, beta, gamma, finite and infinite bounds, a speed row in x alone):
//! every row holds; no single x_i can be raised (local optimality); and a
//! brute-force dynamic programme over lattices of x levels finds no faster
//! profile and no lattice state outside the controllable sets or above the
//! greedy profile (global optimality and pointwise maximality).

mod support;

use pathdyn_core::solve::reachability::solve;
use pathdyn_core::solve::Profile;
use pathdyn_core::space::{ConstraintSet, Limit, RowTag};
use support::rng::SplitMix64 as Rng;

const INF: f64 = f64::INFINITY;

/// A random set on [0, 1] with N points. (u, x) = (0, 0) satisfies every row
/// with margin, so standing still is feasible; |alpha| >= 0.5 and |beta| <= 3
/// with delta <= 1/19 keep `delta beta / alpha <= 1`, under which the greedy
/// profile is the pointwise largest (module docs of `reachability`).
fn random_set(rng: &mut Rng, n: usize) -> ConstraintSet {
    let s: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s);
    let rows = 3 + rng.below(4);
    for r in 0..rows {
        let sign = if rng.below(2) == 0 { 1.0 } else { -1.0 };
        let flips = rng.below(3) == 0;
        let mut vals = Vec::with_capacity(n);
        for _ in 0..n {
            let sg = if flips && rng.below(4) == 0 { -sign } else { sign };
            let lo = if rng.below(5) == 0 { -INF } else { rng.uniform(-3.0, -1.0) };
            let hi = if rng.below(5) == 0 { INF } else { rng.uniform(1.0, 3.0) };
            vals.push((sg * rng.uniform(0.5, 2.0), rng.uniform(-3.0, 3.0), rng.uniform(-0.5, 0.5), lo, hi));
        }
        cs.push_row(RowTag { joint: Some(r), limit: Limit::Torque }, |i| vals[i]);
    }
    let mut vals = Vec::with_capacity(n);
    for _ in 0..n {
        vals.push((0.0, rng.uniform(0.5, 2.0), rng.uniform(-0.2, 0.2), -INF, rng.uniform(1.0, 4.0)));
    }
    cs.push_row(RowTag { joint: None, limit: Limit::ToolSpeed }, |i| vals[i]);
    cs
}

/// Largest relative violation of any row, read as `crate::solve` says.
fn max_violation(cs: &ConstraintSet, x: &[f64]) -> f64 {
    let n = cs.points();
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let r = cs.rows(i);
        let j = i.min(n - 2);
        let ui = (x[j + 1] - x[j]) / (cs.s[j + 1] - cs.s[j]);
        for k in 0..r.len() {
            let v = r.value(k, ui, x[i]);
            let sc = (r.alpha[k] * ui).abs() + (r.beta[k] * x[i]).abs() + r.gamma[k].abs();
            for (bound, excess) in [(r.hi[k], v - r.hi[k]), (r.lo[k], r.lo[k] - v)] {
                if bound.is_finite() {
                    worst = worst.max(excess / (sc + bound.abs()));
                }
            }
        }
    }
    worst
}

#[test]
fn rows_hold_and_no_single_speed_can_be_raised() {
    let mut rng = Rng(5);
    for case in 0..200 {
        let n = 20 + rng.below(60);
        let cs = random_set(&mut rng, n);
        let (v0, v1) = if rng.below(3) == 0 { (rng.uniform(0.0, 0.1), rng.uniform(0.0, 0.1)) } else { (0.0, 0.0) };
        let sol = solve(&cs, v0, v1).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let x = &sol.profile.x;
        let viol = max_violation(&cs, x);
        assert!(viol <= 1e-9, "case {case}: violation {viol}");
        assert!(x.iter().all(|&v| v >= 0.0));
        for (i, (&xi, &(lo, hi))) in x.iter().zip(&sol.controllable).enumerate() {
            assert!(lo <= hi, "case {case}: K_{i} = [{lo}, {hi}]");
            assert!(xi >= lo - 1e-12 * (1.0 + lo) && xi <= hi + 1e-12 * (1.0 + hi), "case {case}: x_{i}");
        }
        assert!(sol.profile.duration().is_finite());
        // K_0 is exact at its top: starting there works (and the rows hold,
        // checked independently), starting a little faster does not.
        let top = sol.controllable[0].1.sqrt();
        let from_top = solve(&cs, top, v1).unwrap_or_else(|e| panic!("case {case}: from the top of K_0: {e}"));
        assert!(max_violation(&cs, &from_top.profile.x) <= 1e-9, "case {case}");
        let e = solve(&cs, top * (1.0 + 1e-6), v1).unwrap_err();
        assert_eq!((e.index, e.limit == "start_speed"), (0, false), "case {case}: {e:?}");
        // Raise one x_i (not the fixed ends): some row of the intervals it
        // touches must break, by far more than the solver's slack.
        for i in 1..n - 1 {
            let mut y = x.clone();
            y[i] += 1e-7 * (1.0 + y[i]);
            let v = max_violation(&cs, &y);
            assert!(v > 1e-10, "case {case}: x_{i} could be raised (violation {v})");
        }
    }
}

/// Forward/backward DP over the lattice x = k h, k = 0..=levels (h =
/// xmax / levels): minimum time, and which lattice states lie on some
/// feasible lattice profile from x = 0 to x = 0.
struct Dp {
    time: f64,
    /// Per point, the largest lattice x on a feasible lattice profile.
    top: Vec<f64>,
    /// Per point, the largest lattice x from which the end can be reached.
    top_back: Vec<f64>,
}

fn row_ok(cs: &ConstraintSet, i: usize, u: f64, x: f64) -> bool {
    let r = cs.rows(i);
    (0..r.len()).all(|k| {
        let v = r.value(k, u, x);
        let sc = (r.alpha[k] * u).abs() + (r.beta[k] * x).abs() + r.gamma[k].abs() + 1.0;
        v <= r.hi[k] + 1e-12 * sc && v >= r.lo[k] - 1e-12 * sc
    })
}

fn lattice_dp(cs: &ConstraintSet, levels: usize) -> Dp {
    let n = cs.points();
    // Independent cap on x: the speed row (the last) at every point.
    let xmax = (0..n)
        .map(|i| {
            let r = cs.rows(i);
            let k = r.len() - 1;
            (r.hi[k] - r.gamma[k]) / r.beta[k]
        })
        .fold(0.0, f64::max);
    let h = xmax / levels as f64;
    let lv = |k: usize| k as f64 * h;
    let ok = |i: usize, a: usize, b: usize| {
        let d = cs.s[i + 1] - cs.s[i];
        let u = (lv(b) - lv(a)) / d;
        row_ok(cs, i, u, lv(a)) && (i + 1 < n - 1 || (b == 0 && row_ok(cs, n - 1, u, lv(b))))
    };
    let m = levels + 1;
    // forward: minimum time to each state; reach flags
    let mut t = vec![vec![INF; m]; n];
    let mut fwd = vec![vec![false; m]; n];
    t[0][0] = 0.0;
    fwd[0][0] = true;
    for i in 0..n - 1 {
        let d = cs.s[i + 1] - cs.s[i];
        for a in 0..m {
            if !fwd[i][a] {
                continue;
            }
            for b in 0..m {
                if ok(i, a, b) {
                    fwd[i + 1][b] = true;
                    let v = lv(a).sqrt() + lv(b).sqrt();
                    let dt = if v > 0.0 { 2.0 * d / v } else { INF };
                    t[i + 1][b] = t[i + 1][b].min(t[i][a] + dt);
                }
            }
        }
    }
    let mut back = vec![vec![false; m]; n];
    back[n - 1][0] = true;
    for i in (0..n - 1).rev() {
        for a in 0..m {
            back[i][a] = (0..m).any(|b| back[i + 1][b] && ok(i, a, b));
        }
    }
    let top = (0..n).map(|i| (0..m).filter(|&k| fwd[i][k] && back[i][k]).map(lv).fold(-1.0, f64::max)).collect();
    let top_back = (0..n).map(|i| (0..m).filter(|&k| back[i][k]).map(lv).fold(-1.0, f64::max)).collect();
    Dp { time: t[n - 1][0], top, top_back }
}

#[test]
fn no_lattice_profile_beats_the_greedy_one() {
    let mut rng = Rng(11);
    let mut gaps = Vec::new();
    for case in 0..10 {
        let n = 8;
        let cs = random_set(&mut rng, n);
        let sol = solve(&cs, 0.0, 0.0).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let t_ra = sol.profile.duration();
        let mut gap = Vec::new();
        for levels in [150, 600] {
            let dp = lattice_dp(&cs, levels);
            assert!(dp.time.is_finite(), "case {case}: the lattice has no profile");
            // Lattice profiles are feasible profiles: none is faster ...
            assert!(t_ra <= dp.time * (1.0 + 1e-12), "case {case}: lattice {} < greedy {t_ra}", dp.time);
            for i in 0..n {
                // ... none lies above the greedy profile anywhere ...
                assert!(dp.top[i] <= sol.profile.x[i] * (1.0 + 1e-9) + 1e-12, "case {case} point {i}");
                // ... and every state that can reach the end lies in K_i.
                let (lo, hi) = sol.controllable[i];
                assert!(dp.top_back[i] <= hi * (1.0 + 1e-9) + 1e-12, "case {case} point {i}: K too small");
                assert!(lo == 0.0, "end at rest: K_{i} starts at 0");
            }
            gap.push((dp.time - t_ra) / t_ra);
        }
        eprintln!("case {case}: greedy {t_ra}, lattice gaps {gap:?}");
        gaps.push(gap);
    }
    // The lattice optimum converges to the greedy time from above as the
    // lattice is refined (first order in the level spacing).
    let coarse: f64 = gaps.iter().map(|g| g[0]).sum();
    let fine: f64 = gaps.iter().map(|g| g[1]).sum();
    assert!(fine < 0.5 * coarse, "coarse {coarse}, fine {fine}");
    assert!(gaps.iter().all(|g| g[1] < 0.05), "{gaps:?}");
}

#[test]
fn profile_reads_back_through_profile_helpers() {
    // The Profile the solver returns is the one `Profile::u` and
    // `Profile::duration` interpret: rebuild it and compare.
    let mut rng = Rng(3);
    let cs = random_set(&mut rng, 50);
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    let p = Profile { s: cs.s.clone(), x: sol.profile.x.clone() };
    assert_eq!(p.duration(), sol.profile.duration());
    assert_eq!(p.u().len(), 49);
}

#[test]
fn greedy_is_not_time_optimal_when_delta_beta_over_alpha_exceeds_one() {
    // The documented limit of the method, pinned down: s = 0, 1, 2, 3,
    // u in [-3, 1.5] everywhere, and at point 1 the row u + 2 x <= 2
    // (delta beta / alpha = 2 > 1: a larger x_1 lowers the largest x_2).
    let mut cs = ConstraintSet::new(vec![0.0, 1.0, 2.0, 3.0]);
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Acceleration }, |_| (1.0, 0.0, 0.0, -3.0, 1.5));
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Torque }, |i| {
        if i == 1 {
            (1.0, 2.0, 0.0, -INF, 2.0)
        } else {
            (1.0, 0.0, 0.0, -INF, INF)
        }
    });
    let sol = solve(&cs, 0.0, 0.0).unwrap();
    let x = &sol.profile.x;
    // Greedy: x_1 = 1.5 (largest acceleration), then u_1 = 2 - 2 x_1 = -1.
    assert!((x[1] - 1.5).abs() < 1e-15 && (x[2] - 0.5).abs() < 1e-15, "{x:?}");
    let t_greedy = 2.0 / 1.5f64.sqrt() + 2.0 / (1.5f64.sqrt() + 0.5f64.sqrt()) + 2.0 / 0.5f64.sqrt();
    assert!((sol.profile.duration() - t_greedy).abs() < 1e-12);
    // x = (0, 1, 1, 0) is feasible and faster (T = 5).
    let other = [0.0, 1.0, 1.0, 0.0];
    assert!(max_violation(&cs, &other) <= 0.0);
    let t_other = Profile { s: cs.s.clone(), x: other.to_vec() }.duration();
    assert!((t_other - 5.0).abs() < 1e-12 && t_other < t_greedy);
    assert_eq!(sol.controllable[1], (0.0, 2.0));
}
