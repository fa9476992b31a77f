//! The extremals solver where the limits forbid slow motion: a row that makes
//! the admissible `x = sd^2` at a point start above 0 (`x >= x_lo > 0`, as
//! where gravity exceeds a torque limit at rest). Two kinds of check:
//!
//! - synthetic constraint sets whose rows bound `u` by constants and `x` by a
//!   band: the discrete problem is then a system of difference constraints
//!   (`x_{i+1} - x_i` in `[d u_lo, d u_hi]`, `x_i` in `[x_lo, x_hi]`), whose
//!   pointwise largest solution (the time-optimal profile) or infeasibility
//!   is given independently by Bellman-Ford shortest paths;
//! - random robots of `tests/robust_random_robots.rs` (same generator) on
//!   which the extremals solver used to report false infeasibility: now both
//!   solvers agree within 0.2 % and the profile passes the check.

use pathdyn_core::pipeline::{constraint_set, project, PathInput, Timings};
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::{extremals, reachability};
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};

mod support;
use support::robots::{random_arm, random_chain, random_limits, random_path, Rng};

/// One stretch of the synthetic problems: on `s in [a, b]` the u bounds are
/// `[ulo, uhi]` and `x >= xmin` (a row `xmin - x <= 0`).
struct Stretch {
    a: f64,
    b: f64,
    ulo: f64,
    uhi: f64,
    xmin: f64,
}

/// The synthetic set: N points on [0, len]; row 0 (joint 0, torque) `u` in
/// `[-1, 1]` or the stretch's bounds; row 1 (joint 1, velocity) `x <= xmax`;
/// row 2 (joint 0, torque) `0.5 - x <= 0`-like lower bound on the stretch.
fn synthetic(n: usize, len: f64, xmax: f64, st: &Stretch) -> ConstraintSet {
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    let inside: Vec<bool> = s.iter().map(|&v| v >= st.a && v <= st.b).collect();
    let mut cs = ConstraintSet::new(s);
    let t0 = RowTag { joint: Some(0), limit: Limit::Torque };
    cs.push_row(t0.clone(), |i| if inside[i] { (1.0, 0.0, 0.0, st.ulo, st.uhi) } else { (1.0, 0.0, 0.0, -1.0, 1.0) });
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, xmax));
    cs.push_row(t0, |i| {
        if inside[i] {
            (0.0, -1.0, st.xmin, f64::NEG_INFINITY, 0.0)
        } else {
            (0.0, -1.0, 0.0, f64::NEG_INFINITY, 0.0)
        }
    });
    cs
}

/// The pointwise largest solution of the difference constraints of
/// `synthetic` with `x_0 = x_{N-1} = 0` by Bellman-Ford from a virtual node
/// z (x_z = 0): `x_i <= x_z + ub_i`, `x_z <= x_i - lb_i`,
/// `x_{i+1} <= x_i + d uhi_i`, `x_i <= x_{i+1} - d ulo_i` (the rows of point
/// i hold at `u_i`; the last point's at `u_{N-2}`). None on a negative cycle
/// (infeasible).
fn bellman_ford(n: usize, len: f64, xmax: f64, st: &Stretch) -> Option<Vec<f64>> {
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    let inside = |i: usize| s[i] >= st.a && s[i] <= st.b;
    let ub = |i: usize| if i == 0 || i == n - 1 { 0.0 } else { xmax };
    let lb = |i: usize| if inside(i) { st.xmin } else { 0.0 };
    let ubound = |i: usize| if inside(i) { (st.ulo, st.uhi) } else { (-1.0, 1.0) };
    // Edges (from, to, weight): dist[to] <= dist[from] + w. Node n is z.
    let mut edges = Vec::new();
    for i in 0..n {
        edges.push((n, i, ub(i)));
        edges.push((i, n, -lb(i)));
    }
    for i in 0..n - 1 {
        let d = s[i + 1] - s[i];
        let (mut lo, mut hi) = ubound(i);
        if i + 2 == n {
            let (l2, h2) = ubound(n - 1);
            lo = lo.max(l2);
            hi = hi.min(h2);
        }
        edges.push((i, i + 1, d * hi));
        edges.push((i + 1, i, -d * lo));
    }
    let mut dist = vec![f64::INFINITY; n + 1];
    dist[n] = 0.0;
    for _ in 0..=n + 1 {
        let mut changed = false;
        for &(f, t, w) in &edges {
            if dist[f] + w < dist[t] - 1e-12 {
                dist[t] = dist[f] + w;
                changed = true;
            }
        }
        if !changed {
            return Some(dist[..n].iter().map(|v| v - dist[n]).collect());
        }
    }
    None
}

fn compare_synthetic(n: usize, len: f64, xmax: f64, st: &Stretch) -> bool {
    let cs = synthetic(n, len, xmax, st);
    let reference = bellman_ford(n, len, xmax, st);
    match (extremals::solve(&cs, 0.0, 0.0), reference) {
        (Ok(sol), Some(r)) => {
            assert!(check(&cs, &sol.profile).feasible, "profile fails the check");
            for i in 0..n {
                assert!(
                    (sol.profile.x[i] - r[i]).abs() <= 1e-9 * (1.0 + r[i].abs()),
                    "point {i}: extremals x = {} vs Bellman-Ford {}",
                    sol.profile.x[i],
                    r[i]
                );
            }
            true
        }
        (Err(e), None) => {
            assert_eq!(e.joint, Some(0), "the torque rows of joint 0 close the way: {e:?}");
            assert!(e.limit.starts_with("torque"), "{e:?}");
            false
        }
        (Ok(_), None) => panic!("extremals finds a profile where none exists"),
        (Err(e), Some(r)) => panic!("extremals says {e} where the reference finds x = {r:?}"),
    }
}

#[test]
fn forced_braking_over_a_stretch_that_forbids_slow_motion() {
    // On [1, 2]: u in [-1, -0.3] (the limits force braking) and x >= 0.5.
    // By hand (ds = 0.1; the rows of point i hold on interval i, so the
    // braking of the stretch's last point s = 2 lasts until s = 2.1):
    // accelerate at u = 1 to x = 1 at s = 1, brake at u = -0.3 to 0.67 at
    // s = 2.1, then the larger of accelerating again and braking at u = -1
    // to 0 at s = 3, i.e. min(0.67 + (s - 2.1), 3 - s).
    let st = Stretch { a: 1.0, b: 2.0, ulo: -1.0, uhi: -0.3, xmin: 0.5 };
    assert!(compare_synthetic(31, 3.0, 4.0, &st));
    let sol = extremals::solve(&synthetic(31, 3.0, 4.0, &st), 0.0, 0.0).unwrap();
    let by_hand = |s: f64| {
        if s <= 1.0 {
            s
        } else if s <= 2.1 + 1e-12 {
            1.0 - 0.3 * (s - 1.0)
        } else {
            (0.67 + (s - 2.1)).min(3.0 - s)
        }
    };
    for (s, x) in sol.profile.s.iter().zip(&sol.profile.x) {
        assert!((x - by_hand(*s)).abs() < 1e-9, "s = {s}: {x} vs {}", by_hand(*s));
    }
    // Braking at 0.6 leaves x = 0.4 < 0.5 at s = 2: infeasible, and the
    // reason names joint 0's torque.
    let st = Stretch { a: 1.0, b: 2.0, ulo: -1.0, uhi: -0.6, xmin: 0.5 };
    assert!(!compare_synthetic(31, 3.0, 4.0, &st));
}

#[test]
fn random_stretches_agree_with_bellman_ford() {
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let (mut ok, mut bad) = (0, 0);
    for _ in 0..300 {
        let n = 8 + (next() * 40.0) as usize;
        let len = 1.0 + 3.0 * next();
        let a = len * (0.1 + 0.5 * next());
        let b = a + (len - a) * (0.1 + 0.7 * next());
        let ulo = -1.0 + 0.5 * next();
        let uhi = ulo + (1.5 - (ulo + 1.0)) * next();
        let st = Stretch { a, b, ulo, uhi, xmin: 0.05 + 1.0 * next() };
        let xmax = st.xmin + 3.0 * next();
        if compare_synthetic(n, len, xmax, &st) {
            ok += 1;
        } else {
            bad += 1;
        }
    }
    assert!(ok >= 30 && bad >= 30, "{ok} feasible, {bad} infeasible");
}

/// The constraint set of `one_case(seed, n, vertical, _)` of the robust test.
fn case(seed: u64, n: usize, vertical: bool) -> ConstraintSet {
    let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
    let chain = if vertical { random_arm(&mut rng, n) } else { random_chain(&mut rng, n) };
    let path = random_path(&mut rng, &chain);
    let points = 200 + (rng.next() * 301.0) as usize;
    let (coeffs, cart) = project(&chain, &PathInput::Joint(path), points, &mut Timings::default()).expect("projection");

    let (limits, _, _) = random_limits(&mut rng, &coeffs);
    let cs = constraint_set(&chain, &coeffs, cart.as_ref(), &limits).expect("rows");
    cs
}

/// Seeds the robust test reported as "extremals says infeasible ...,
/// reachability finds ... s" (and the strict test's first counterexample).
const REPORTED: &[(u64, usize, bool)] = &[
    (7024077147304608284, 2, false),
    (2794820998858908300, 2, true),
    (11234783710438238833, 2, false),
    (7780461193435206514, 4, false),
    (14438495241260367271, 4, true),
    (4945018600855588729, 2, false),
    (7512355066168520500, 4, false),
    (4232912858858877095, 5, true),
];

#[test]
fn reported_random_robots_are_solved_by_both() {
    for &(seed, n, vertical) in REPORTED {
        let cs = case(seed, n, vertical);
        let r = reachability::solve(&cs, 0.0, 0.0).unwrap_or_else(|e| panic!("seed {seed}: reachability {e}"));
        let e = extremals::solve(&cs, 0.0, 0.0).unwrap_or_else(|e| panic!("seed {seed}: extremals {e}"));
        let report = check(&cs, &e.profile);
        assert!(report.feasible, "seed {seed}: extremals' profile fails the check: {:?}", report.violations);
        let (te, tr) = (e.profile.duration(), r.profile.duration());
        assert!((te - tr).abs() <= 2e-3 * tr, "seed {seed}: extremals {te} s vs reachability {tr} s");
    }
}

/// Seeds on which both solvers are infeasible and extremals used to name
/// no joint (limit `x_min`: "cannot brake to the switching point", "the end
/// speed cannot be reached in the last step"): the message now names a
/// joint of the robot and one of the limits given.
const NO_JOINT: &[(u64, usize, bool)] = &[
    (15363652901268714290, 4, false),
    (10654851730388485316, 5, false),
    (10554990068508557385, 2, false),
    (9909963470841166295, 4, true),
    (7633077484260699484, 7, false),
];

#[test]
fn infeasible_random_robots_name_a_joint() {
    for &(seed, n, vertical) in NO_JOINT {
        let cs = case(seed, n, vertical);
        assert!(reachability::solve(&cs, 0.0, 0.0).is_err(), "seed {seed}: reachability finds a profile");
        let e = extremals::solve(&cs, 0.0, 0.0).err().unwrap_or_else(|| panic!("seed {seed}: extremals solves"));
        assert!(matches!(e.joint, Some(j) if j < n), "seed {seed}: names no joint: {e:?}");
        assert!(
            ["torque_max", "torque_min", "velocity", "acceleration_max", "acceleration_min"]
                .contains(&e.limit.as_str()),
            "seed {seed}: names no limit given: {e:?}"
        );
        assert!(e.s >= cs.s[0] && e.s <= cs.s[cs.points() - 1], "seed {seed}: s = {}", e.s);
    }
}
