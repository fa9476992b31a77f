//! What this machine's units cost, against which the whole-set polygon sweep
//! (`space::sweep`) is measured: the throughput of a divide and of a gather,
//! and the latency of waking a parked thread. Not pathdyn code; it gives the
//! floors quoted in docs/benchmarks.md ("Polygons of a whole set: the
//! machine's floors").
//!
//! `cargo run --release --manifest-path bench/compare/Cargo.toml --bin machine`
//!
//! Each figure is the best of five runs of a loop of independent operations
//! (throughput, not latency), except the wake-ups, given as the minimum,
//! median and 90th percentile of 2000 round trips.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Grid points, rows per point and points per AVX-512 block of the `space`
/// bench's synthetic set (1000 points, 7 joints, torque + velocity +
/// acceleration rows).
const POINTS: usize = 1000;
const ROWS: usize = 21;
const BLOCK: usize = 8;
/// Arrays the AVX-512 kernel gathers per row (alpha, beta, gamma, lo, hi).
const ARRAYS: usize = 5;

/// Best time of five runs of `f`, per operation, in ns.
fn best_ns(ops: usize, f: impl Fn() -> f64) -> f64 {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64() * 1e9 / ops as f64
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(target_arch = "x86_64")]
mod units {
    use std::arch::x86_64::*;

    /// Eight independent chains of `vdivpd zmm` (or, with `MUL`, of
    /// `vmulpd zmm`), `n` steps each.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn chains512<const MUL: bool>(n: usize) -> f64 {
        let mut a = [_mm512_set1_pd(1.0); 8];
        let f = _mm512_set1_pd(std::hint::black_box(1.000_000_1));
        for _ in 0..n {
            for v in a.iter_mut() {
                *v = if MUL { _mm512_mul_pd(*v, f) } else { _mm512_div_pd(*v, f) };
            }
        }
        a.iter().map(|&v| _mm512_reduce_add_pd(v)).sum()
    }

    /// The same with `vdivpd ymm`.
    #[target_feature(enable = "avx2")]
    pub unsafe fn div256(n: usize) -> f64 {
        let mut a = [_mm256_set1_pd(1.0); 8];
        let f = _mm256_set1_pd(std::hint::black_box(1.000_000_1));
        for _ in 0..n {
            for v in a.iter_mut() {
                *v = _mm256_div_pd(*v, f);
            }
        }
        let mut s = [0.0; 4];
        a.iter()
            .map(|&v| {
                _mm256_storeu_pd(s.as_mut_ptr(), v);
                s.iter().sum::<f64>()
            })
            .sum()
    }

    /// `n` rounds of four independent gathers of eight f64 at the sweep's
    /// stride (one row of eight points, 21 entries apart), from L1.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn gather512(n: usize, data: &[f64]) -> f64 {
        assert!(data.len() >= 8192);
        let idx = _mm512_set_epi64(147, 126, 105, 84, 63, 42, 21, 0);
        let mut acc = [_mm512_setzero_pd(); 4];
        for i in 0..n {
            for (j, a) in acc.iter_mut().enumerate() {
                let v = _mm512_i64gather_pd::<8>(idx, data.as_ptr().add((i * 8 + j * 1024) % 4096));
                *a = _mm512_add_pd(*a, v);
            }
        }
        acc.iter().map(|&v| _mm512_reduce_add_pd(v)).sum()
    }
}

/// Round trips to a parked thread: unpark it, wait (spinning) until it has
/// answered; after `gap` of busy waiting between trips, so that its vCPU
/// may have gone idle. Minimum, median and 90th percentile in us.
fn wake_round_trips(gap: Duration) -> [f64; 3] {
    let flag = Arc::new(AtomicU64::new(0));
    let seen = flag.clone();
    let main = std::thread::current();
    let worker = std::thread::spawn(move || loop {
        std::thread::park();
        let v = seen.load(Ordering::Acquire);
        if v == u64::MAX {
            break;
        }
        if v != 0 && v >> 63 == 0 {
            seen.store(v | 1 << 63, Ordering::Release);
            main.unpark();
        }
    });
    let mut us: Vec<f64> = (1..=2000u64)
        .map(|i| {
            let t = Instant::now();
            while t.elapsed() < gap {
                std::hint::spin_loop();
            }
            let t = Instant::now();
            flag.store(i, Ordering::Release);
            worker.thread().unpark();
            while flag.load(Ordering::Acquire) != i | 1 << 63 {
                std::hint::spin_loop();
            }
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    flag.store(u64::MAX, Ordering::Release);
    worker.thread().unpark();
    worker.join().expect("worker thread");
    us.sort_by(f64::total_cmp);
    [us[0], us[us.len() / 2], us[us.len() * 9 / 10]]
}

fn main() {
    let blocks = POINTS.div_ceil(BLOCK);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx2") {
        // Opaque, so that no loop is folded away.
        let n = std::hint::black_box(1_000_000);
        let data = vec![1.0f64; 8192];
        // SAFETY: the features were detected just above.
        let (d512, d256, m512, g512) = unsafe {
            (
                best_ns(8 * n, || units::chains512::<false>(n)),
                best_ns(8 * n, || units::div256(n)),
                best_ns(8 * 10 * n, || units::chains512::<true>(10 * n)),
                best_ns(4 * 10 * n, || units::gather512(10 * n, &data)),
            )
        };
        println!("vdivpd zmm: {d512:.3} ns each, {:.3} ns per f64", d512 / 8.0);
        println!("vdivpd ymm: {d256:.3} ns each, {:.3} ns per f64", d256 / 4.0);
        println!("vmulpd zmm: {m512:.3} ns each");
        println!("vgatherqpd zmm (8 x f64, from L1): {g512:.3} ns each");
        let divs = (blocks * ROWS) as f64;
        let gathers = (blocks * ROWS * ARRAYS) as f64;
        println!(
            "floors of one sweep of {POINTS} points x {ROWS} rows on the AVX-512 kernel: \
             {:.1} us of divides ({divs} vdivpd zmm), {:.1} us of gathers ({gathers} vgatherqpd zmm)",
            divs * d512 * 1e-3,
            gathers * g512 * 1e-3
        );
    } else {
        println!("no AVX-512F here: the divide and gather figures are for the AVX-512 kernel only");
    }
    #[cfg(not(target_arch = "x86_64"))]
    println!("not x86-64: the divide and gather figures are for the AVX-512 kernel only");
    for gap_us in [0, 100, 1000] {
        let [lo, med, p90] = wake_round_trips(Duration::from_micros(gap_us));
        println!(
            "wake a parked thread and hear back, {gap_us} us after the last: \
             min {lo:.1} us, median {med:.1} us, p90 {p90:.1} us"
        );
    }
}
