//! Constraint-set helpers written without the solvers' code: the uniform
//! grid, the point-mass set, the u interval of every row at a point and x,
//! the largest x satisfying a predicate by a scan and bisection, and the
//! largest row excess of a profile under the discrete reading.

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};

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

/// A point mass `m` on a line of length `l` with |F| <= `f` on `n` grid
/// points: row 0 is the force (alpha = m / 2: F = m sdd = m u / 2), row 1 the
/// speed limit x <= vmax^2 if any.
pub fn point_mass(l: f64, m: f64, f: f64, n: usize, vmax: Option<f64>) -> ConstraintSet {
    let mut cs = ConstraintSet::new(grid(n, l));
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |_| (m / 2.0, 0.0, 0.0, -f, f));
    if let Some(v) = vmax {
        cs.push_row(RowTag { joint: Some(0), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, v * v));
    }
    cs
}

/// Largest relative excess of any row at any grid point under the discrete
/// reading (written here independently of the solver's own check).
pub fn max_excess(cs: &ConstraintSet, x: &[f64]) -> f64 {
    let n = cs.points();
    let mut worst = 0.0f64;
    for i in 0..n {
        let j = if i + 1 < n { i } else { n - 2 };
        let u = (x[j + 1] - x[j]) / (cs.s[j + 1] - cs.s[j]);
        let r = cs.rows(i);
        for k in 0..r.len() {
            let terms = [r.alpha[k] * u, r.beta[k] * x[i], r.gamma[k]];
            let v: f64 = terms.iter().sum();
            let mut scale = terms.iter().fold(0.0f64, |a, t| a.max(t.abs()));
            for b in [r.lo[k], r.hi[k]] {
                if b.is_finite() {
                    scale = scale.max(b.abs());
                }
            }
            let e = (v - r.hi[k]).max(r.lo[k] - v).max(0.0);
            if e > 0.0 {
                worst = worst.max(e / scale.max(f64::MIN_POSITIVE));
            }
        }
        assert!(x[i] >= 0.0, "x < 0 at {i}");
    }
    worst
}

/// The maximum velocity curve by bisection on the cuts: at every point the
/// largest x in [0, cap] whose cut is non-empty (`None` if one has none).
pub fn mvc_by_bisection(cs: &ConstraintSet, cap: f64) -> Option<Vec<f64>> {
    (0..cs.points())
        .map(|i| {
            largest(
                |x| {
                    let (l, h) = cut(cs, i, x);
                    l <= h
                },
                cap,
            )
        })
        .collect()
}

/// The greedy "largest feasible x at every point" reference from the MVC
/// `mvc`: controllable upper bounds by a backward pass, then the forward pass
/// that takes the largest reachable x below them; repeated to a fixed point
/// (at most 5 rounds). `None` if a point is not controllable or, when
/// `reject_start_above` is set, if `x0` lies above the controllable bound at
/// the start.
pub fn greedy_from_mvc(
    cs: &ConstraintSet,
    x0: f64,
    x1: f64,
    mvc: Vec<f64>,
    reject_start_above: bool,
) -> Option<Vec<f64>> {
    let n = cs.points();
    let mut ub = mvc;
    for _round in 0..5 {
        let before = ub.clone();
        ub[n - 1] = x1;
        for i in (0..n - 1).rev() {
            let d = cs.s[i + 1] - cs.s[i];
            let y = ub[i + 1];
            let ok = |x: f64| {
                let (l, h) = cut(cs, i, x);
                if l > h {
                    return false;
                }
                if i + 2 == n {
                    let u = (x1 - x) / d;
                    let (l2, h2) = cut(cs, n - 1, x1);
                    return u >= l.max(l2) && u <= h.min(h2);
                }
                // Some x_{i+1} in [0, y] reachable.
                x + d * l <= y && x + d * h >= 0.0
            };
            ub[i] = largest(ok, ub[i])?;
        }
        let mut x = ub.clone();
        if reject_start_above && x0 > x[0] {
            return None;
        }
        x[0] = x0;
        for i in 0..n - 2 {
            let d = cs.s[i + 1] - cs.s[i];
            let (_, h) = cut(cs, i, x[i]);
            x[i + 1] = (x[i] + d * h).min(ub[i + 1]);
        }
        x[n - 1] = x1;
        ub = x;
        if ub == before {
            break;
        }
    }
    Some(ub)
}
