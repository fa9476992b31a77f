//! Property tests over random robots, random joint-waypoint paths and random
//! limits (issue 7, item 2): every run ends either in a profile that
//! satisfies every constraint row to 1e-6 relative, whose torques (computed
//! independently from the coefficients by `motion`) stay inside the torque
//! limits, and on which the extremal and the reachability solver agree on the
//! duration within 0.2 %; or in an `Infeasible` that names an s on the path,
//! a joint of the robot and one of the limits given. Never a panic.
//!
//! The robots are random serial chains built directly as `Chain` (random
//! origins, axes, revolute or prismatic joints, masses, centres of mass and
//! physically valid inertia tensors) and random `VerticalArm`s, 2 to 7
//! joints. Torque limits are a random multiple of the largest gravity torque
//! of each joint along the path (plus a floor), so most problems are
//! feasible and some are not.

use pathdyn_core::pipeline::{constraint_set, project, solve_profile, Method, PathInput, Timings};
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::motion::motion;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::sync::Mutex;

mod support;
use support::robots::{random_arm, random_chain, random_limits, random_path, Rng};

/// Rows may exceed their bounds by this fraction of max(1, |bound|) (the
/// issue's acceptance level; the solvers' own check is 1e-9).
const ROW_REL: f64 = 1e-6;
/// The two solvers' durations may differ by this fraction at N = 200..500.
const AGREE_REL: f64 = 2e-3;

/// Cases of the known extremals defects: (extremals infeasible while
/// reachability solves, extremals' infeasibility naming no joint,
/// extremals slower than reachability by more than 0.2 %).
static KNOWN: Mutex<(usize, usize, usize)> = Mutex::new((0, 0, 0));

/// Worst figures over the run (disagreement, row excess, solved, infeasible),
/// printed at the end (`--nocapture`).
static WORST: Mutex<(f64, f64, usize, usize)> = Mutex::new((0.0, 0.0, 0, 0));

fn one_case(seed: u64, n: usize, vertical: bool, strict: bool) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
    let chain = if vertical { random_arm(&mut rng, n) } else { random_chain(&mut rng, n) };
    let path = random_path(&mut rng, &chain);
    let s_end = path.s_range().1;
    let points = 200 + (rng.next() * 301.0) as usize;
    let (coeffs, cart) = project(&chain, &PathInput::Joint(path), points, &mut Timings::default())
        .map_err(|e| TestCaseError::fail(format!("projection failed: {e}")))?;

    let (limits, lo, hi) = random_limits(&mut rng, &coeffs);
    let cs = constraint_set(&chain, &coeffs, cart.as_ref(), &limits)
        .map_err(|e| TestCaseError::fail(format!("rows failed: {e}")))?;

    let ext = solve_profile(&cs, Method::Extremals, 0.0, 0.0);
    let rea = solve_profile(&cs, Method::Reachability, 0.0, 0.0);
    match (&ext, &rea) {
        (Ok(e), Ok(r)) => {
            let (te, tr) = (e.profile.duration(), r.profile.duration());
            prop_assert!(te.is_finite() && te > 0.0, "extremals duration {te}");
            let rel = (te - tr).abs() / tr;
            let defect = !strict && rel >= AGREE_REL && te > tr;
            if defect {
                // Known extremals defect: a slower (suboptimal) profile;
                // both are still checked against every row below.
                eprintln!(
                    "known defect, seed {seed} n {n} vertical {vertical}: extremals {te} s vs reachability {tr} s"
                );
                KNOWN.lock().unwrap().2 += 1;
            } else {
                prop_assert!(rel < AGREE_REL, "extremals {te} s vs reachability {tr} s (N = {points}, n = {n})");
            }
            for (who, p) in [("extremals", &e.profile), ("reachability", &r.profile)] {
                prop_assert!(p.x.iter().all(|x| x.is_finite() && *x >= 0.0), "{who}: x not finite or negative");
                let mut worst_row = 0.0f64;
                for v in check(&cs, p).violations {
                    let bound = match v.side {
                        pathdyn_core::space::Side::Upper => cs.rows(v.index).hi[v.row],
                        pathdyn_core::space::Side::Lower => cs.rows(v.index).lo[v.row],
                    };
                    worst_row = worst_row.max(v.excess / bound.abs().max(1.0));
                }
                prop_assert!(worst_row <= ROW_REL, "{who}: a row exceeds its bound by {worst_row} relative");
                // Independently of the rows: the torques along the motion.
                let m = motion(&coeffs, p, None);
                let mut worst_tau = 0.0f64;
                for row in m.torque.rows() {
                    for j in 0..n {
                        let over = (row[j] - hi[j]).max(lo[j] - row[j]) / hi[j].max(-lo[j]);
                        worst_tau = worst_tau.max(over);
                    }
                }
                prop_assert!(worst_tau <= ROW_REL, "{who}: torque exceeds its limit by {worst_tau} relative");
                let mut w = WORST.lock().unwrap();
                w.1 = w.1.max(worst_row.max(worst_tau));
            }
            let mut w = WORST.lock().unwrap();
            if !defect {
                w.0 = w.0.max(rel);
            }
            w.2 += 1;
        }
        (Err(a), Err(b)) => {
            if !strict && a.joint.is_none() {
                // Known extremals defect (see the strict test below).
                eprintln!("known defect, seed {seed} n {n} vertical {vertical}: extremals names no joint: {a:?}");
                KNOWN.lock().unwrap().1 += 1;
            }
            let named: &[(&str, &pathdyn_core::solve::Infeasible)] = if !strict && a.joint.is_none() {
                &[("reachability", b)]
            } else {
                &[("extremals", a), ("reachability", b)]
            };
            for &(who, e) in named {
                prop_assert!(e.s >= 0.0 && e.s <= s_end * (1.0 + 1e-12), "{who}: s = {} outside [0, {s_end}]", e.s);
                prop_assert!(e.index < points, "{who}: grid index {}", e.index);
                prop_assert!(matches!(e.joint, Some(j) if j < n), "{who}: names no joint of the robot: {e:?}");
                prop_assert!(
                    ["torque_max", "torque_min", "velocity", "acceleration_max", "acceleration_min"]
                        .contains(&e.limit.as_str()),
                    "{who}: names no limit given: {e:?}"
                );
                prop_assert!(e.to_string().contains("s = "), "{who}: message {e}");
            }
            WORST.lock().unwrap().3 += 1;
        }
        (Err(e), Ok(p)) if !strict && check(&cs, &p.profile).feasible => {
            // Known extremals defect: it reports infeasible where
            // reachability finds a motion that passes the check.
            eprintln!(
                "known defect, seed {seed} n {n} vertical {vertical}: extremals says {e}, reachability finds {} s",
                p.profile.duration()
            );
            KNOWN.lock().unwrap().0 += 1;
        }
        (Ok(p), Err(e)) | (Err(e), Ok(p)) => {
            let who = if ext.is_ok() { "extremals" } else { "reachability" };
            let report = check(&cs, &p.profile);
            return Err(TestCaseError::fail(format!(
                "solvers disagree on feasibility: {who} finds {} s (check: feasible = {}, {} violations), the other {e:?}",
                p.profile.duration(),
                report.feasible,
                report.violations.len()
            )));
        }
    }
    Ok(())
}

fn config(cases: u32) -> Config {
    Config { cases, failure_persistence: None, rng_seed: RngSeed::Fixed(7), max_shrink_iters: 64, ..Config::default() }
}

fn strategy() -> impl Strategy<Value = (u64, usize, bool)> {
    (any::<u64>(), 2usize..=7, any::<bool>())
}

/// Everything the issue asks for, with the known defects of the extremal
/// solver counted and printed instead of failing (the strict test below fails
/// on any). Three defects found by this test are fixed and must stay fixed:
/// extremals reporting `Infeasible` where reachability finds a motion (128
/// of 1000 before the fix), infeasibility naming no joint (28), and a profile
/// slower than reachability's by more than 0.2 % (1 case: 0.47 %, where the
/// backward step of eq. (23) falls with the next point's speed; see
/// tests/extremals_nonmonotone_step.rs).
#[test]
fn random_robots_paths_and_limits_solve_consistently_or_fail_properly() {
    let mut runner = TestRunner::new(config(1000));
    let result = runner.run(&strategy(), |(seed, n, vertical)| one_case(seed, n, vertical, false));
    let w = WORST.lock().unwrap();
    let k = KNOWN.lock().unwrap();
    eprintln!(
        "random robots: worst solver disagreement (known defects aside) {:.3e}, worst row or torque excess {:.3e} (relative), {} solved by both, \
         {} infeasible for both; known extremals defects: {} false infeasible, {} naming no joint, {} slower by > 0.2 %",
        w.0, w.1, w.2, w.3, k.0, k.1, k.2
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // Both outcomes occur, so both branches are exercised.
    assert!(w.2 >= 300 && w.3 >= 20, "{} solved, {} infeasible", w.2, w.3);
    // The fixed defects stay fixed.
    assert_eq!((k.0, k.1), (0, 0), "extremals: false infeasible / no joint named");
    assert_eq!(k.2, 0, "extremals slower than reachability by > 0.2 % in {} cases", k.2);
}

/// The same property with no exception. It used to fail on seed
/// 870707596494459065 (7-joint arm: extremals 8.2808 s against
/// reachability's 8.2420 s, both feasible); both now give 8.2420 s.
#[test]
fn random_robots_strict_both_solvers_agree_on_feasibility() {
    let mut runner = TestRunner::new(config(1000));
    if let Err(e) = runner.run(&strategy(), |(seed, n, vertical)| one_case(seed, n, vertical, true)) {
        panic!("{e}");
    }
}
