//! Timing of the extremal solver on a synthetic 7-joint problem: torque,
//! speed and acceleration rows per joint plus a tool speed and a process-force
//! row (23 rows per point), smooth coefficients shaped like a projected arm
//! (zero crossings of q'_j give zero-inertia points of the acceleration rows).
//!
//! Run briefly: `cargo bench -p pathdyn-core --bench extremals -- --warm-up-time 1 --measurement-time 2`

use criterion::{criterion_group, BenchmarkId, Criterion};
use pathdyn_core::solve::extremals::solve;
use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use std::hint::black_box;

/// A 7-joint path of length 2 m with N points and 23 rows per point.
pub fn problem(n: usize) -> ConstraintSet {
    let len = 2.0;
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s.clone());
    let joints = 7;
    // q_j(s) = A_j sin(w_j s + p_j): q', q''.
    let amp = [0.8, 0.6, 0.7, 0.9, 0.5, 0.4, 0.3];
    let w = [1.3, 2.1, 1.7, 2.9, 3.3, 2.4, 3.9];
    let p = [0.3, 1.1, 2.0, 0.7, 1.9, 2.8, 0.1];
    let tmax = [150.0, 150.0, 80.0, 80.0, 30.0, 20.0, 10.0];
    let inertia = [4.0, 3.5, 1.5, 1.0, 0.3, 0.2, 0.1];
    let grav = [0.0, 60.0, 30.0, 10.0, 3.0, 1.0, 0.2];
    let dq = |j: usize, x: f64| amp[j] * w[j] * (w[j] * x + p[j]).cos();
    let ddq = |j: usize, x: f64| -amp[j] * w[j] * w[j] * (w[j] * x + p[j]).sin();
    for j in 0..joints {
        let sv = s.clone();
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Torque }, move |i| {
            let x = sv[i];
            // a = M q' (with a coupling term), b = M q'' + Coriolis-like.
            let a = inertia[j] * dq(j, x) + 0.2 * inertia[j] * dq((j + 1) % 7, x);
            let b = inertia[j] * ddq(j, x) + 0.1 * inertia[j] * dq(j, x) * dq((j + 2) % 7, x);
            let c = grav[j] * (x + p[j]).cos();
            (a / 2.0, b, c, -tmax[j], tmax[j])
        });
    }
    for j in 0..joints {
        let sv = s.clone();
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Velocity }, move |i| {
            let q1 = dq(j, sv[i]);
            (0.0, q1 * q1, 0.0, f64::NEG_INFINITY, 3.0 * 3.0)
        });
    }
    for j in 0..joints {
        let sv = s.clone();
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Acceleration }, move |i| {
            (dq(j, sv[i]) / 2.0, ddq(j, sv[i]), 0.0, -15.0, 15.0)
        });
    }
    let sv = s.clone();
    cs.push_row(RowTag { joint: None, limit: Limit::ToolSpeed }, move |i| {
        let r1 = 1.0 + 0.2 * (3.0 * sv[i]).sin();
        (0.0, r1 * r1, 0.0, f64::NEG_INFINITY, 1.5 * 1.5)
    });
    let sv = s.clone();
    cs.push_row(RowTag { joint: None, limit: Limit::ProcessForce }, move |i| {
        let x = sv[i];
        (0.3 * (2.0 * x).cos(), 2.0 + (x).sin(), 5.0, -40.0, 40.0)
    });
    cs
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("extremals");
    for n in [1000usize, 100_000] {
        let cs = problem(n);
        let sol = solve(&cs, 0.0, 0.0).expect("feasible bench problem");
        eprintln!(
            "N = {n}: m = {}, duration {:.6} s, {} switching points, {} extremals",
            cs.m(),
            sol.profile.duration(),
            sol.switch_points.len(),
            sol.extremals.len()
        );
        if n > 10_000 {
            g.sample_size(10);
        }
        g.bench_with_input(BenchmarkId::new("solve", n), &cs, |b, cs| b.iter(|| solve(black_box(cs), 0.0, 0.0)));
    }
    g.finish();
}

/// One solve, in a function of its own for instruction counting.
#[inline(never)]
fn run_solve(cs: &ConstraintSet) {
    black_box(solve(black_box(cs), 0.0, 0.0).ok());
}

criterion_group!(benches, bench);

/// With `PATHDYN_INSTR=reps`: `reps` solves at N = 1000 and exit, for
/// `valgrind --tool=callgrind --toggle-collect='*run_solve*'`.
fn main() {
    if let Some(reps) = std::env::var("PATHDYN_INSTR").ok().and_then(|v| v.parse::<usize>().ok()) {
        let cs = problem(1000);
        for _ in 0..reps {
            run_solve(&cs);
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
