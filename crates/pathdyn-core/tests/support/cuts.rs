//! Brute-force helpers on constraint sets, written without the solvers' code:
//! the uniform grid, the u interval of every row at a point and x, and the
//! largest x satisfying a predicate by a scan and bisection.

use pathdyn_core::space::constraints::ConstraintSet;

/// `n` uniform grid points on [0, len].
pub fn grid(n: usize, len: f64) -> Vec<f64> {
    (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect()
}

/// The u interval at point i and x, row by row (empty: lo > hi).
pub fn cut(cs: &ConstraintSet, i: usize, x: f64) -> (f64, f64) {
    let r = cs.rows(i);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..r.len() {
        let t = r.beta[k] * x + r.gamma[k];
        if r.alpha[k] == 0.0 {
            if t < r.lo[k] || t > r.hi[k] {
                return (1.0, -1.0);
            }
            continue;
        }
        let (a, b) = ((r.lo[k] - t) / r.alpha[k], (r.hi[k] - t) / r.alpha[k]);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    (lo, hi)
}

/// Largest x in [0, cap] with `ok(x)`, given that the ok set is an interval:
/// a scan finds one ok point, bisection its upper end.
pub fn largest(ok: impl Fn(f64) -> bool, cap: f64) -> Option<f64> {
    if ok(cap) {
        return Some(cap);
    }
    let samples = 4000;
    let mut good = None;
    for j in (0..samples).rev() {
        let x = cap * j as f64 / samples as f64;
        if ok(x) {
            good = Some(x);
            break;
        }
    }
    let mut a = good?;
    let mut b = (a + cap / samples as f64).min(cap);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if ok(m) {
            a = m
        } else {
            b = m
        }
    }
    Some(a)
}
