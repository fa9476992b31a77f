//! Polygons and the maximum velocity curve at 1000 grid points, 7 joints,
//! torque + velocity + acceleration limits (21 rows per point), random but
//! physically plausible coefficients: a = M q' with M symmetric positive
//! definite, gravity below the torque limits so that rest is admissible.
//!
//! The whole-set sweep is timed on the best kernel this CPU has and again on
//! each lower one (`SweepKernel`), in the same binary: a same-time A/B.
//!
//! Run briefly: `cargo bench -p pathdyn-core --bench space -- --warm-up-time 1 --measurement-time 2`;
//! minimum and median per sweep on each kernel, without criterion:
//! `PATHDYN_MEDIAN=300 cargo bench -p pathdyn-core --bench space`; where a
//! split across threads pays: `PATHDYN_SPLIT=3 cargo bench ...`.

use criterion::{criterion_group, Criterion};
use pathdyn_core::space::constraints::ConstraintSet;
use pathdyn_core::space::mobility::max_velocity_curve;
use pathdyn_core::space::polygon::{Polygon, PolygonBuilder};
use pathdyn_core::space::rows::{acceleration_rows, torque_rows, velocity_rows};
use pathdyn_core::space::SweepKernel;
use pathdyn_core::JointSeries;
use std::hint::black_box;

struct Rng(u64);
impl Rng {
    fn unif(&mut self, a: f64, b: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        a + (b - a) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The benchmark's constraint set (also used by its sanity check).
fn problem(points: usize, n: usize) -> ConstraintSet {
    let mut rng = Rng(2024);
    let s: Vec<f64> = (0..points).map(|i| i as f64 / (points - 1) as f64).collect();
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    let (mut dq, mut ddq) = (Vec::new(), Vec::new());
    for _ in 0..points {
        // M = L L^T + I: SPD, entries ~ 1 kg m^2.
        let l: Vec<f64> = (0..n * n).map(|_| rng.unif(-1.0, 1.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.unif(-2.0, 2.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.unif(-3.0, 3.0)).collect();
        for r in 0..n {
            let mut ar = 0.0;
            let mut br = 0.0;
            for col in 0..n {
                let mut m = if r == col { 1.0 } else { 0.0 };
                for k in 0..n {
                    m += l[r * n + k] * l[col * n + k];
                }
                ar += m * qd[col];
                br += m * qdd[col] + 0.3 * m * qd[col] * qd[(col + 1) % n];
            }
            a.push(ar);
            b.push(br);
            c.push(rng.unif(-30.0, 30.0));
        }
        dq.extend_from_slice(&qd);
        ddq.extend_from_slice(&qdd);
    }
    let js = |v: Vec<f64>| JointSeries::from_flat(n, v);
    let (a, b, c, dq, ddq) = (js(a), js(b), js(c), js(dq), js(ddq));
    let mut cs = ConstraintSet::new(s);
    let tmax: Vec<f64> = (0..n).map(|j| 60.0 + 10.0 * j as f64).collect();
    let tmin: Vec<f64> = tmax.iter().map(|t| -t).collect();
    torque_rows(&mut cs, &a, &b, &c, &tmin, &tmax, None, None).unwrap();
    velocity_rows(&mut cs, &dq, &vec![-2.5; n], &vec![2.5; n]).unwrap();
    acceleration_rows(&mut cs, &dq, &ddq, &vec![-15.0; n], &vec![15.0; n]).unwrap();
    cs
}

fn bench(cr: &mut Criterion) {
    let cs = problem(1000, 7);
    let mut builder = PolygonBuilder::new();
    let mut polys = vec![Polygon::default(); cs.points()];
    let mut xmax = vec![0.0; cs.points()];
    // Warm the buffers, check the problem is feasible everywhere.
    for i in 0..cs.points() {
        xmax[i] = builder.build(&cs.rows(i), &mut polys[i]).expect("feasible benchmark problem");
    }
    let mean_v = polys.iter().map(|p| p.vertices.len()).sum::<usize>() as f64 / polys.len() as f64;
    eprintln!("space bench: {} points, {} rows each, {mean_v:.1} vertices per polygon on average", cs.points(), cs.m());
    cr.bench_function("polygons+mvc 1000 points 7 joints", |bch| {
        bch.iter(|| {
            builder.build_set(&cs, &mut polys, &mut xmax).unwrap();
            black_box(&xmax);
        })
    });
    // The same sweep on each lower kernel this CPU has (a same-time A/B).
    let kernels = SweepKernel::available();
    eprintln!("space bench: sweep kernel {:?} (available: {kernels:?})", builder.sweep_kernel(cs.m()));
    for &k in kernels.iter().rev().skip(1) {
        builder.limit_sweep_kernel(k);
        cr.bench_function(&format!("polygons+mvc {k:?} kernel 1000 points 7 joints"), |bch| {
            bch.iter(|| {
                builder.build_set(&cs, &mut polys, &mut xmax).unwrap();
                black_box(&xmax);
            })
        });
    }
    builder.limit_sweep_kernel(SweepKernel::Avx512);
    cr.bench_function("polygons+mvc row by row 1000 points 7 joints", |bch| {
        bch.iter(|| {
            for i in 0..cs.points() {
                xmax[i] = builder.build(&cs.rows(i), &mut polys[i]).unwrap();
            }
            black_box(&xmax);
        })
    });
    let mut out = Vec::with_capacity(cs.points());
    cr.bench_function("mvc only 1000 points 7 joints", |bch| {
        bch.iter(|| {
            max_velocity_curve(&cs, &mut builder, &mut out).unwrap();
            black_box(&out);
        })
    });
    // A set large enough for the sweep to split it across rayon's threads.
    let big = problem(10_000, 7);
    let mut polys = vec![Polygon::default(); big.points()];
    let mut xmax = vec![0.0; big.points()];
    for parallel in [true, false] {
        builder.parallel_sweep(parallel);
        let name = if parallel {
            "polygons+mvc 10000 points 7 joints"
        } else {
            "polygons+mvc one thread 10000 points 7 joints"
        };
        cr.bench_function(name, |bch| {
            bch.iter(|| {
                builder.build_set(&big, &mut polys, &mut xmax).unwrap();
                black_box(&xmax);
            })
        });
    }
}

/// One sweep of polygons (with the MVC each returns) over all points.
#[inline(never)]
fn run_polygons(cs: &ConstraintSet, builder: &mut PolygonBuilder, polys: &mut [Polygon], xmax: &mut [f64]) {
    builder.build_set(cs, polys, xmax).unwrap();
}

/// One sweep of the MVC alone.
#[inline(never)]
fn run_mvc(cs: &ConstraintSet, builder: &mut PolygonBuilder, out: &mut Vec<f64>) {
    max_velocity_curve(cs, builder, out).unwrap();
}

/// Instruction counting: with `PATHDYN_INSTR=reps` the bench runs each stage
/// `reps` times in a function of its own and exits, for
/// `valgrind --tool=callgrind --toggle-collect='*run_polygons*'` (CPU
/// instructions are what a loaded machine cannot distort).
fn instr(reps: usize) {
    let cs = problem(1000, 7);
    let mut builder = PolygonBuilder::new();
    let mut polys = vec![Polygon::default(); cs.points()];
    let mut xmax = vec![0.0; cs.points()];
    let mut out = Vec::with_capacity(cs.points());
    // Warm the buffers outside the counted functions.
    for i in 0..cs.points() {
        xmax[i] = builder.build(&cs.rows(i), &mut polys[i]).unwrap();
    }
    max_velocity_curve(&cs, &mut builder, &mut out).unwrap();
    for _ in 0..reps {
        run_polygons(&cs, &mut builder, &mut polys, &mut xmax);
        run_mvc(&cs, &mut builder, &mut out);
    }
    black_box((&xmax, &out));
}

/// A quick same-time A/B without criterion: with `PATHDYN_MEDIAN=batches`
/// the bench times that many batches of 10 sweeps (polygons + MVC) on each
/// kernel this CPU has, in turn, and prints the minimum and the median time
/// per sweep (the minimum is the figure a loaded machine distorts least).
fn medians(batches: usize) {
    let cs = problem(1000, 7);
    let mut builder = PolygonBuilder::new();
    let mut polys = vec![Polygon::default(); cs.points()];
    let mut xmax = vec![0.0; cs.points()];
    for k in SweepKernel::available().into_iter().rev() {
        builder.limit_sweep_kernel(k);
        let mut per_sweep: Vec<f64> = (0..batches.max(1))
            .map(|_| {
                let t = std::time::Instant::now();
                for _ in 0..10 {
                    builder.build_set(&cs, &mut polys, &mut xmax).unwrap();
                }
                black_box(&xmax);
                t.elapsed().as_secs_f64() / 10.0 * 1e6
            })
            .collect();
        per_sweep.sort_by(f64::total_cmp);
        let n = per_sweep.len();
        println!(
            "polygons+mvc 1000 points, {k:?} kernel: min {:.1} us, median {:.1} us",
            per_sweep[0],
            per_sweep[n / 2]
        );
    }
}

/// Where splitting a sweep across rayon's threads pays: with
/// `PATHDYN_SPLIT=rounds` the bench times sweeps of growing sets on one
/// thread and split across the pool (`parallel_sweep_above(0)`), in turn,
/// `rounds` times 100 batches each, and prints both minima and medians per
/// sweep (the default threshold, `parallel_sweep_above`, is read off this).
fn split(rounds: usize) {
    println!("space bench: rayon pool of {} threads", rayon::current_num_threads());
    for n in [100usize, 200, 300, 500, 700, 1000, 2000, 4000] {
        let cs = problem(n, 7);
        let mut polys = vec![Polygon::default(); n];
        let mut xmax = vec![0.0; n];
        let reps = (20000 / n).max(2);
        let mut times = [Vec::new(), Vec::new()];
        for _ in 0..rounds.max(1) {
            for (w, pool) in [false, true].into_iter().enumerate() {
                let mut b = PolygonBuilder::new();
                b.parallel_sweep(pool);
                b.parallel_sweep_above(0);
                for _ in 0..100 {
                    let t = std::time::Instant::now();
                    for _ in 0..reps {
                        b.build_set(&cs, &mut polys, &mut xmax).unwrap();
                    }
                    black_box(&xmax);
                    times[w].push(t.elapsed().as_secs_f64() / reps as f64 * 1e6);
                }
            }
        }
        let [one, pool] = times.map(|mut t| {
            t.sort_by(f64::total_cmp);
            (t[0], t[t.len() / 2])
        });
        println!(
            "N = {n:4} ({:5} entries): one thread min {:7.1} / median {:7.1} us, pool {:7.1} / {:7.1} us, medians {:.2}x",
            n * cs.m(),
            one.0,
            one.1,
            pool.0,
            pool.1,
            pool.1 / one.1
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    if let Some(reps) = std::env::var("PATHDYN_INSTR").ok().and_then(|v| v.parse().ok()) {
        instr(reps);
        return;
    }
    if let Some(rounds) = std::env::var("PATHDYN_SPLIT").ok().and_then(|v| v.parse().ok()) {
        split(rounds);
        return;
    }
    if let Some(batches) = std::env::var("PATHDYN_MEDIAN").ok().and_then(|v| v.parse().ok()) {
        medians(batches);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
