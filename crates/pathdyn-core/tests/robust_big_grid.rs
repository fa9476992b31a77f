//! A grid of 10^5 (always) and 10^6 (`--ignored`) points on a joint-waypoint
//! path of a six-joint arm: the whole library pipeline (joint path,
//! coefficients, rows, both solvers, motion) must run in memory O(N n); the
//! reachability profile must pass the check (the extremal one too, where the
//! extremal solver does not fail with its known false infeasibility).
//!
//! The peak resident set (VmHWM of /proc/self/status) is compared with a
//! budget of a fixed number of f64 per grid point and joint; this file holds
//! one test at a time per process (the other is ignored by default), so the
//! figure is this test's own.

use pathdyn_core::path::JointPath;
use pathdyn_core::pipeline::{constraint_set, project, solve_profile, LimitSpec, Method, PathInput, Timings};
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::solve::check::check;
use pathdyn_core::solve::motion::motion;
use std::time::Instant;

/// Peak resident set size of this process, bytes (None off Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// f64 per grid point and joint the pipeline may hold at once: q, q', q''
/// (3), a, b, c (3), six rows per joint of five numbers each (torque,
/// speed, acceleration: 30), the motion's seven series (7) and slack for
/// the solvers' per-point work (about 40 more) -> 83, rounded up.
const F64_PER_POINT_JOINT: u64 = 100;

fn big_grid(points: usize) {
    let arm = VerticalArm {
        base_inertia: 0.5,
        links: (0..5).map(|i| Link { length: 0.3, com: 0.15, mass: 8.0 - i as f64, inertia: None }).collect(),
    };
    let chain = arm.chain();
    let n = chain.dof();
    let s = [0.0, 0.5, 1.0, 1.5];
    let q: Vec<Vec<f64>> = s.iter().map(|&t| (0..n).map(|j| 0.4 * (t * (1.0 + j as f64)).sin()).collect()).collect();
    let path = PathInput::Joint(JointPath::new(&s, &q).unwrap());
    let before = peak_rss();
    let t0 = Instant::now();
    let (coeffs, _) = project(&chain, &path, points, &mut Timings::default()).unwrap();
    let gravity: Vec<f64> = (0..n).map(|j| coeffs.c.rows().map(|r| r[j].abs()).fold(0.0, f64::max)).collect();
    let hi: Vec<f64> = gravity.iter().map(|g| 2.0 * g + 5.0).collect();
    let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
    let limits = LimitSpec {
        torque: Some((lo, hi)),
        velocity: Some(vec![2.0; n]),
        acceleration: Some(vec![20.0; n]),
        ..Default::default()
    };
    let cs = constraint_set(&chain, &coeffs, None, &limits).unwrap();
    let rea = solve_profile(&cs, Method::Reachability, 0.0, 0.0).unwrap();
    let ext = solve_profile(&cs, Method::Extremals, 0.0, 0.0);
    let m = motion(&coeffs, &rea.profile, None);
    let secs = t0.elapsed().as_secs_f64();
    let tr = rea.profile.duration();
    assert!(tr.is_finite() && tr > 0.0);
    assert!(check(&cs, &rea.profile).feasible);
    match ext {
        Ok(ext) => {
            let te = ext.profile.duration();
            assert!((te - tr).abs() / tr < 2e-3, "extremals {te} s vs reachability {tr} s");
            assert!(check(&cs, &ext.profile).feasible);
        }
        // The extremal solver's known false infeasibility (see
        // robust_random_robots.rs): reported, not failed, here.
        Err(e) => eprintln!("known extremals defect at N = {points}: {e:?} (reachability: {tr} s, checked)"),
    }
    assert_eq!(m.torque.len(), points);
    let budget = F64_PER_POINT_JOINT * 8 * (points * n) as u64;
    if let (Some(b), Some(a)) = (before, peak_rss()) {
        eprintln!(
            "N = {points}, n = {n}: peak RSS {} MiB (before the pipeline {} MiB, budget {} MiB), {secs:.1} s, duration {tr:.4} s",
            a >> 20,
            b >> 20,
            budget >> 20
        );
        assert!(a < 2 << 30, "peak RSS {a} bytes over 2 GiB");
        assert!(a - b.min(a) < budget, "the pipeline grew the peak RSS by {} MiB", (a - b) >> 20);
    }
}

#[test]
fn a_grid_of_ten_to_the_five_points_runs_in_memory_linear_in_n() {
    big_grid(100_000);
}

#[test]
#[ignore = "10^6 grid points: 7 s but a peak RSS of about 1.4 GiB; run alone with --ignored"]
fn a_grid_of_ten_to_the_six_points_runs_in_memory_linear_in_n() {
    big_grid(1_000_000);
}
