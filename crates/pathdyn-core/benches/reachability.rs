//! Reachability (TOPP-RA) solver stage at the size of a real problem:
//! N = 1000 grid points, 30 rows per point (7 joints: torque, velocity,
//! acceleration; 9 further two-sided rows such as constraint-force
//! components), smooth random coefficients with sign changes of alpha
//! (zero-inertia points), gravity-like gamma well inside the torque limits.
//!
//! `cargo bench -p pathdyn-core --bench reachability -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, Criterion};
use pathdyn_core::solve::reachability::solve;
use pathdyn_core::space::{ConstraintSet, Limit, RowTag};
use std::hint::black_box;

/// A smooth random function of s in [0, 1]: three sines.
struct Smooth([(f64, f64, f64); 3], f64);

impl Smooth {
    fn eval(&self, s: f64) -> f64 {
        self.1 + self.0.iter().map(|(a, f, p)| a * (std::f64::consts::TAU * f * s + p).sin()).sum::<f64>()
    }
    fn deriv(&self, s: f64) -> f64 {
        let w = std::f64::consts::TAU;
        self.0.iter().map(|(a, f, p)| a * w * f * (w * f * s + p).cos()).sum()
    }
}

struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f()
    }
    fn smooth(&mut self, amp: f64, offset: f64) -> Smooth {
        let mut t = [(0.0, 0.0, 0.0); 3];
        for (k, e) in t.iter_mut().enumerate() {
            *e = (
                amp * self.range(0.3, 1.0) / (k + 1) as f64,
                self.range(0.3, 1.5) * (k + 1) as f64,
                self.range(0.0, 6.3),
            );
        }
        Smooth(t, offset)
    }
}

fn plausible_set(n: usize) -> ConstraintSet {
    let mut rng = Rng(2026);
    let s: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s.clone());
    let inf = f64::INFINITY;
    for j in 0..7 {
        let tau = rng.range(20.0, 150.0);
        let a = rng.smooth(tau * 0.02, 0.0);
        let b = rng.smooth(tau * 0.01, 0.0);
        let c = rng.smooth(tau * 0.3, 0.0);
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Torque }, |i| {
            (a.eval(s[i]) / 2.0, b.eval(s[i]), c.eval(s[i]), -tau, tau)
        });
    }
    let dq: Vec<Smooth> = (0..7).map(|_| rng.smooth(1.5, 0.2)).collect();
    for (j, q) in dq.iter().enumerate() {
        let v = rng.range(2.0, 3.5);
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Velocity }, |i| {
            (0.0, q.eval(s[i]).powi(2), 0.0, -inf, v * v)
        });
    }
    for (j, q) in dq.iter().enumerate() {
        let amax = rng.range(8.0, 15.0);
        cs.push_row(RowTag { joint: Some(j), limit: Limit::Acceleration }, |i| {
            (q.eval(s[i]) / 2.0, q.deriv(s[i]), 0.0, -amax, amax)
        });
    }
    for _ in 0..9 {
        let lim = rng.range(50.0, 200.0);
        let a = rng.smooth(lim * 0.02, 0.0);
        let b = rng.smooth(lim * 0.02, 0.0);
        let c = rng.smooth(lim * 0.2, 0.0);
        cs.push_row(RowTag { joint: None, limit: Limit::ConstraintForce }, |i| {
            (a.eval(s[i]) / 2.0, b.eval(s[i]), c.eval(s[i]), -lim, lim)
        });
    }
    cs
}

/// CPU time (user + system) of this thread in seconds, from
/// /proc/thread-self/stat (clock ticks of 10 ms): wall time on a shared,
/// loaded machine says little, CPU time says what the solver costs.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn bench(c: &mut Criterion) {
    let cs = plausible_set(1000);
    assert_eq!(cs.m(), 30);
    let sol = solve(&cs, 0.0, 0.0).expect("the bench problem is feasible");
    eprintln!("duration of the bench profile: {:.4} s", sol.profile.duration());
    if let Some(t0) = thread_cpu_seconds() {
        let wall = std::time::Instant::now();
        let reps = 2000;
        for _ in 0..reps {
            black_box(solve(black_box(&cs), 0.0, 0.0).ok());
        }
        if let Some(t1) = thread_cpu_seconds() {
            eprintln!(
                "CPU time per solve: {:.1} us (wall {:.1} us), {reps} solves",
                (t1 - t0) / reps as f64 * 1e6,
                wall.elapsed().as_secs_f64() / reps as f64 * 1e6
            );
        }
    }
    c.bench_function("reachability N=1000 m=30", |b| b.iter(|| solve(black_box(&cs), 0.0, 0.0)));
}

/// One solve, in a function of its own for instruction counting.
#[inline(never)]
fn run_solve(cs: &ConstraintSet) {
    black_box(solve(black_box(cs), 0.0, 0.0).ok());
}

criterion_group!(benches, bench);

/// With `PATHDYN_INSTR=reps`: `reps` solves and exit, for
/// `valgrind --tool=callgrind --toggle-collect='*run_solve*'`.
fn main() {
    if let Some(reps) = std::env::var("PATHDYN_INSTR").ok().and_then(|v| v.parse::<usize>().ok()) {
        let cs = plausible_set(1000);
        for _ in 0..reps {
            run_solve(&cs);
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
