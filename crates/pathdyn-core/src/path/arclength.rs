//! Arc length of a parametric curve `p(t)` and its inverse.
//!
//! `S(t) = integral from t_0 to t of |p'(tau)| dtau` is tabulated at
//! breakpoints by composite 16-point Gauss-Legendre quadrature, each interval
//! halved until the 16-point rule on it agrees with the rule on its halves to
//! [`ARC_QUAD_REL`]. Between breakpoints `S` is the 16-point rule from the
//! left breakpoint, so `S(t)` is smooth inside each interval and continuous
//! across breakpoints. `t(s)` is found by Newton's method on `S(t) - s = 0`
//! (`S' = |p'|`) inside the interval's bracket, with bisection whenever a
//! Newton step leaves the bracket, starting from the cubic Hermite
//! interpolant of `t(s)` on the interval (so one or two steps suffice).

use super::PathError;

/// Positive nodes of the 16-point Gauss-Legendre rule on [-1, 1] (the others
/// are their negatives), from `numpy.polynomial.legendre.leggauss(16)`.
const GL_X: [f64; 8] = [
    0.09501250983763744,
    0.2816035507792589,
    0.45801677765722737,
    0.6178762444026438,
    0.755404408355003,
    0.8656312023878318,
    0.9445750230732326,
    0.9894009349916499,
];
/// Weights belonging to [`GL_X`].
const GL_W: [f64; 8] = [
    0.18945061045506864,
    0.18260341504492364,
    0.16915651939500265,
    0.1495959888165767,
    0.12462897125553407,
    0.0951585116824926,
    0.062253523938647456,
    0.027152459411754176,
];

/// Relative agreement of the 16-point rule on an interval with the rule on its
/// two halves at which the interval is accepted. The rule converges
/// geometrically for the analytic speeds here, so the halves are then far more
/// accurate than this; 1e-13 leaves a margin of a few hundred ulps above
/// rounding of the 16-term sums, so the subdivision terminates.
pub const ARC_QUAD_REL: f64 = 1e-13;

/// Deepest halving of one initial interval (2^-40 of it): reached only near a
/// cusp, where the speed vanishes and the inverse is ill-defined anyway.
const MAX_DEPTH: u32 = 40;

/// Newton iterations before giving up with the bracket's midpoint estimate
/// (each iteration at least halves the bracket, so 80 exhaust f64).
const MAX_NEWTON: usize = 80;

/// 16-point Gauss-Legendre integral of `f` over `[a, b]`.
#[inline]
pub(crate) fn gauss16(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut sum = 0.0;
    for k in 0..8 {
        let dx = h * GL_X[k];
        sum += GL_W[k] * (f(c - dx) + f(c + dx));
    }
    sum * h
}

/// Breakpoints `t_k` with `S(t_k)` for one curve.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ArcTable {
    t: Vec<f64>,
    s: Vec<f64>,
    /// Speed `|p'|` at the breakpoints (slopes of the first guess).
    v: Vec<f64>,
    /// Smallest speed seen at any quadrature node (for cusp detection).
    pub(crate) min_speed: f64,
}

impl ArcTable {
    /// Tabulates `S` for `speed(t) = |p'(t)|` starting from the (increasing)
    /// initial breakpoints `breaks`, subdivided adaptively.
    pub(crate) fn new(speed: &impl Fn(f64) -> f64, breaks: &[f64]) -> Result<Self, PathError> {
        let mut t = vec![breaks[0]];
        let mut s = vec![0.0];
        let mut min_speed = f64::INFINITY;
        // Explicit stack of (a, b, depth, integral over [a, b]); right halves pushed first.
        let mut stack: Vec<(f64, f64, u32, f64)> = Vec::new();
        for w in breaks.windows(2) {
            stack.clear();
            stack.push((w[0], w[1], 0, gauss16(speed, w[0], w[1])));
            while let Some((a, b, depth, whole)) = stack.pop() {
                let m = 0.5 * (a + b);
                let left = gauss16(speed, a, m);
                let right = gauss16(speed, m, b);
                let halves = left + right;
                if !halves.is_finite() {
                    return Err(PathError::Degenerate("the curve's speed is not finite".into()));
                }
                if (whole - halves).abs() <= ARC_QUAD_REL * halves.abs() || depth >= MAX_DEPTH {
                    // Accept [a, m] and [m, b] with their own 16-point values.
                    let last = *s.last().unwrap_or(&0.0);
                    t.push(m);
                    s.push(last + left);
                    t.push(b);
                    s.push(last + left + right);
                } else {
                    stack.push((m, b, depth + 1, right));
                    stack.push((a, m, depth + 1, left));
                }
            }
        }
        for k in 0..t.len() - 1 {
            let (a, b) = (t[k], t[k + 1]);
            let c = 0.5 * (a + b);
            let h = 0.5 * (b - a);
            for x in GL_X {
                min_speed = min_speed.min(speed(c - h * x)).min(speed(c + h * x));
            }
        }
        let v = t.iter().map(|&x| speed(x)).collect();
        Ok(Self { t, s, v, min_speed })
    }

    /// Total arc length.
    pub(crate) fn length(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// `S(t)` for `t` inside the tabulated range.
    pub(crate) fn arc_at(&self, speed: &impl Fn(f64) -> f64, t: f64) -> f64 {
        let last = self.t.len() - 2;
        let k = self.t[1..=last].partition_point(|&b| b <= t);
        self.s[k] + gauss16(speed, self.t[k], t)
    }

    /// The parameter `t` with `S(t) = s`, for `s` in `[0, length]` (clamped).
    pub(crate) fn invert(&self, speed: &impl Fn(f64) -> f64, s: f64) -> f64 {
        if s.is_nan() {
            return s;
        }
        let s = s.clamp(0.0, self.length());
        let last = self.t.len() - 2;
        let k = self.s[1..=last].partition_point(|&b| b <= s);
        let (mut lo, mut hi) = (self.t[k], self.t[k + 1]);
        let (s0, s1) = (self.s[k], self.s[k + 1]);
        let base = self.t[k];
        if s <= s0 {
            return lo;
        }
        if s >= s1 {
            return hi;
        }
        // First guess: the cubic Hermite interpolant of t(s) on the interval
        // (dt/ds = 1/|p'| at its ends), error O(h^4); linear if that fails.
        let (h, u) = (s1 - s0, (s - s0) / (s1 - s0));
        let (m0, m1) = (h / self.v[k], h / self.v[k + 1]);
        let (u2, u3) = (u * u, u * u * u);
        let mut t =
            (2.0 * u3 - 3.0 * u2 + 1.0) * lo + (u3 - 2.0 * u2 + u) * m0 + (-2.0 * u3 + 3.0 * u2) * hi + (u3 - u2) * m1;
        if !(t > lo && t < hi) {
            t = lo + (hi - lo) * u;
        }
        // |S(t) - s| at this level is rounding: t is as accurate as f64 allows.
        let s_tol = 2.0 * f64::EPSILON * s1;
        // Convergence level in t: a few ulps of the parameter.
        let t_tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(hi - lo);
        for _ in 0..MAX_NEWTON {
            let g = s0 + gauss16(speed, base, t) - s;
            if g.abs() <= s_tol {
                return t;
            }
            if g < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let v = speed(t);
            let mut next = t - g / v;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() <= t_tol || hi - lo <= t_tol {
                return next;
            }
            t = next;
        }
        t
    }
}
