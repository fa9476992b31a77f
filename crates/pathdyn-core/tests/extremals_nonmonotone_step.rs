//! The extremal solver where the backward step of eq. (23) is not monotone
//! (see `solve::extremals`, step 2 of the construction): the one random
//! problem of `robust_random_robots` on which extremals used to be 0.47 %
//! slower than the optimum, compared with the reachability solver (an
//! independent algorithm: controllable sets by LPs, then a greedy forward
//! pass), and checked row by row.
//!
//! Also two `#[ignore]`d measuring aids (they assert nothing of their own):
//! `dump_random_cases` writes duration and switching points of the 1000
//! random cases to `$PATHDYN_DUMP` (for a before/after comparison), and
//! `panda_instr` solves the Panda problem of the pipeline bench `$PATHDYN_INSTR`
//! times for callgrind.

use pathdyn_core::path::JointPath;
use pathdyn_core::pipeline::{constraint_set, project, solve_profile, LimitSpec, Method, PathInput, Timings};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::solve::check::check;
use pathdyn_core::space::constraints::ConstraintSet;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;

mod support;
use support::robots::{random_arm, random_chain, random_limits, random_path, Rng};
use support::sets::{largest, max_excess};

/// The constraint set of one case of `robust_random_robots` (the same
/// construction from `(seed, n, vertical)`), or None where the projection or
/// the rows fail.
fn random_case(seed: u64, n: usize, vertical: bool) -> Option<ConstraintSet> {
    let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
    let chain = if vertical { random_arm(&mut rng, n) } else { random_chain(&mut rng, n) };
    let path = random_path(&mut rng, &chain);
    let points = 200 + (rng.next() * 301.0) as usize;
    let (coeffs, cart) = project(&chain, &PathInput::Joint(path), points, &mut Timings::default()).ok()?;
    let (limits, _, _) = random_limits(&mut rng, &coeffs);
    constraint_set(&chain, &coeffs, cart.as_ref(), &limits).ok()
}

/// The largest `x_i` whose step to `x_{i+1} = y` satisfies the rows of
/// point i (the plain backward step of eq. 23), by scan and bisection on the
/// rows themselves (support::sets), None if there is none.
fn plain_step_by_bisection(cs: &ConstraintSet, i: usize, y: f64, cap: f64) -> Option<f64> {
    let d = cs.s[i + 1] - cs.s[i];
    let r = cs.rows(i);
    let ok = |x: f64| {
        let u = (y - x) / d;
        (0..r.len()).all(|k| {
            let v = r.alpha[k] * u + r.beta[k] * x + r.gamma[k];
            let tol = 1e-12 * (r.alpha[k] * u).abs().max((r.beta[k] * x).abs()).max(r.gamma[k].abs()).max(1.0);
            v >= r.lo[k] - tol && v <= r.hi[k] + tol
        })
    };
    largest(ok, cap)
}

/// The two random problems of `robust_random_robots` (1000 cases) on which the
/// extremal solver's profile changed when the backward step got the
/// controllable-set top: 870707596494459065 (7-joint vertical arm, extremals
/// used to take 8.2808 s against reachability's 8.2420 s, 0.47 % slower) and
/// 1764759452278876476 (5-joint random chain, 3.82131 s against 3.82190 s).
/// Now both equal the reachability solver's duration to 0.05 % and are not
/// shorter than it by more than 1e-9 relative: where the step falls, the
/// extremal construction (controllable-set tops, forward steps below them)
/// makes the same choice as TOPP-RA's greedy forward pass (the largest `x_i`
/// first). Both profiles satisfy every row (the solvers' check and a row
/// excess written here).
///
/// This pins the construction, not optimality. The discrete optimum (the
/// time minimised over the x's of a window around the falling step, rows as
/// linear constraints, by scipy, once, not part of the test) is
/// reachability's profile in the first case (to 3e-13 s), but 5.9e-4 s
/// (1.5e-4 relative) shorter in the second, where the old extremals profile
/// was that optimum.
#[test]
fn random_problems_with_a_falling_backward_step_reach_reachabilitys_duration() {
    for (seed, n, vertical) in [(870707596494459065u64, 7usize, true), (1764759452278876476, 5, false)] {
        let cs = random_case(seed, n, vertical).expect("the case builds");
        let e = solve_profile(&cs, Method::Extremals, 0.0, 0.0).expect("extremals solves");
        let r = solve_profile(&cs, Method::Reachability, 0.0, 0.0).expect("reachability solves");
        let (te, tr) = (e.profile.duration(), r.profile.duration());
        assert!(((te - tr) / tr).abs() <= 5e-4, "seed {seed}: extremals {te} s vs reachability {tr} s");
        assert!(te >= tr * (1.0 - 1e-9), "seed {seed}: extremals {te} s shorter than reachability {tr} s");
        for (who, p) in [("extremals", &e.profile), ("reachability", &r.profile)] {
            assert!(check(&cs, p).feasible, "seed {seed}: {who} fails the check");
            let ex = max_excess(&cs, &p.x);
            assert!(ex <= 1e-9, "seed {seed}: {who} row excess {ex}");
        }
    }
}

/// The 7-joint arm's case has what the fix is about, found here without the
/// solvers' code: at some point i the plain step of eq. (23) falls as
/// `x_{i+1}` grows (a larger next speed forces a smaller speed here), and
/// the plain backward curve from the end, integrated by bisection, lies
/// far below the optimum there (what the extremal solver used to follow).
#[test]
fn the_seven_joint_case_has_a_falling_plain_step_near_the_end() {
    let cs = random_case(870707596494459065, 7, true).expect("the case builds");
    let r = solve_profile(&cs, Method::Reachability, 0.0, 0.0).expect("reachability solves");
    let e = solve_profile(&cs, Method::Extremals, 0.0, 0.0).expect("extremals solves");
    let mvc = e.mvc_x.expect("extremals gives the MVC");
    let npts = cs.points();
    // The plain backward curve from x_end = 0 over the last 8 points.
    let mut plain = vec![f64::NAN; npts];
    plain[npts - 1] = 0.0;
    for i in (npts - 8..npts - 1).rev() {
        plain[i] = plain_step_by_bisection(&cs, i, plain[i + 1], mvc[i]).expect("plain step exists");
    }
    let mut falling = None;
    for i in npts - 8..npts - 2 {
        let y1 = r.profile.x[i + 1];
        let (Some(a), Some(b)) =
            (plain_step_by_bisection(&cs, i, y1, mvc[i]), plain_step_by_bisection(&cs, i, 1.25 * y1, mvc[i]))
        else {
            continue;
        };
        if b < 0.9 * a {
            falling = Some((i, a, b));
        }
    }
    let (i, a, b) = falling.expect("a falling plain step near the end");
    eprintln!("falling plain step at i = {i}: largest x_i {a:.6} for y = x_(i+1), {b:.6} for 1.25 y");
    let low = (npts - 8..npts - 1).any(|k| plain[k] < 0.7 * r.profile.x[k]);
    assert!(low, "the plain backward curve stays near the optimum: {:?}", &plain[npts - 8..]);
    // The extremal profile is not that curve where it is low.
    for k in npts - 8..npts - 1 {
        assert!(e.profile.x[k] >= 0.999 * r.profile.x[k], "extremals at {k}: {} vs {}", e.profile.x[k], r.profile.x[k]);
    }
}

/// The cases and order of `robust_random_robots` (same strategy and seed).
fn random_runner() -> TestRunner {
    TestRunner::new(Config {
        cases: 1000,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(7),
        max_shrink_iters: 64,
        ..Config::default()
    })
}

/// One line per random case: seed, n, vertical, then the extremal solver's
/// duration and switching points (or its error's index and limit) and
/// reachability's duration.
#[test]
#[ignore = "measuring aid: writes $PATHDYN_DUMP"]
fn dump_random_cases() {
    let Ok(out) = std::env::var("PATHDYN_DUMP") else { return };
    let text = std::sync::Mutex::new(String::new());
    let strategy = (any::<u64>(), 2usize..=7, any::<bool>());
    random_runner()
        .run(&strategy, |(seed, n, vertical)| {
            let mut line = format!("{seed} {n} {vertical}");
            if let Some(cs) = random_case(seed, n, vertical) {
                match solve_profile(&cs, Method::Extremals, 0.0, 0.0) {
                    Ok(e) => {
                        write!(line, " ok {:.17e} sw", e.profile.duration()).unwrap();
                        for p in &e.switch_points {
                            write!(line, " {:.17e}:{}", p.s, p.kind.name()).unwrap();
                        }
                    }
                    Err(e) => write!(line, " err {} {}", e.index, e.limit).unwrap(),
                }
                match solve_profile(&cs, Method::Reachability, 0.0, 0.0) {
                    Ok(r) => write!(line, " rea {:.17e}", r.profile.duration()).unwrap(),
                    Err(_) => line += " rea err",
                }
            }
            let mut t = text.lock().unwrap();
            t.push_str(&line);
            t.push('\n');
            Ok(())
        })
        .unwrap();
    std::fs::write(out, text.into_inner().unwrap()).unwrap();
}

/// The Panda problem of the pipeline bench at N = 1000 (robots/panda.urdf on
/// bench/compare/data/panda_waypoints.csv, torque, velocity and acceleration
/// limits from the URDF).
fn panda(n: usize) -> ConstraintSet {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let chain = load_chain(&root.join("robots/panda.urdf"), Some("panda_link0"), Some("panda_hand_tcp")).unwrap();
    let csv = std::fs::read_to_string(root.join("bench/compare/data/panda_waypoints.csv")).unwrap();
    let (mut s, mut q) = (Vec::new(), Vec::new());
    for line in csv.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
        s.push(v[0]);
        q.push(v[1..].to_vec());
    }
    let path = JointPath::new(&s, &q).unwrap();
    let effort: Vec<f64> = chain.joints.iter().map(|j| j.limits.effort).collect();
    let limits = LimitSpec {
        torque: Some((effort.iter().map(|t| -t).collect(), effort.clone())),
        velocity: Some(chain.joints.iter().map(|j| j.limits.velocity).collect()),
        acceleration: Some(chain.joints.iter().map(|j| j.limits.acceleration).collect()),
        ..Default::default()
    };
    let (coeffs, cart) = project(&chain, &PathInput::Joint(path), n, &mut Timings::default()).unwrap();
    constraint_set(&chain, &coeffs, cart.as_ref(), &limits).unwrap()
}

#[inline(never)]
fn run_solve(cs: &ConstraintSet) {
    black_box(pathdyn_core::solve::extremals::solve(black_box(cs), 0.0, 0.0).ok());
}

/// `PATHDYN_INSTR=reps`: that many extremal solves of the Panda problem, for
/// `valgrind --tool=callgrind --toggle-collect='*run_solve*'`.
#[test]
#[ignore = "measuring aid for callgrind"]
fn panda_instr() {
    let cs = panda(1000);
    let reps = std::env::var("PATHDYN_INSTR").ok().and_then(|v| v.parse::<usize>().ok()).unwrap_or(1);
    let e = pathdyn_core::solve::extremals::solve(&cs, 0.0, 0.0).unwrap();
    eprintln!("panda N = 1000: m = {}, extremals {:.9} s", cs.m(), e.profile.duration());
    for _ in 0..reps {
        run_solve(&cs);
    }
}
