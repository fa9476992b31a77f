//! Not-a-knot cubic splines (see [`CubicSpline`] for the formulas).

use super::PathError;

/// Checks the knots of a spline: at least 2, all finite, strictly increasing.
pub(crate) fn check_knots(x: &[f64], field: &'static str) -> Result<(), PathError> {
    if x.len() < 2 {
        return Err(PathError::TooFewPoints { field, got: x.len() });
    }
    for (i, &xi) in x.iter().enumerate() {
        if !xi.is_finite() {
            return Err(PathError::NonFinite { field, index: i });
        }
    }
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(PathError::NotIncreasing { field, index: i, prev: x[i - 1], next: x[i] });
        }
    }
    Ok(())
}

/// Solves a tridiagonal system in place by Gaussian elimination with partial
/// pivoting (row interchanges create one extra super-diagonal, `du2`).
///
/// `dl` (length n-1) is the sub-diagonal, `d` (n) the diagonal, `du` (n-1)
/// the super-diagonal; `b` (n) is overwritten by the solution. Returns `false`
/// if a pivot is exactly zero (singular matrix). All work is O(n).
fn solve_tridiagonal(dl: &mut [f64], d: &mut [f64], du: &mut [f64], b: &mut [f64]) -> bool {
    let n = d.len();
    debug_assert!(dl.len() + 1 == n && du.len() + 1 == n && b.len() == n);
    let mut du2 = vec![0.0; n.saturating_sub(2)];
    for i in 0..n.saturating_sub(1) {
        if d[i].abs() >= dl[i].abs() {
            // No interchange: row i+1 -= f * row i (row i spans columns i, i+1).
            if d[i] == 0.0 {
                return false;
            }
            let f = dl[i] / d[i];
            d[i + 1] -= f * du[i];
            b[i + 1] -= f * b[i];
            dl[i] = 0.0;
        } else {
            // Interchange rows i and i+1, then eliminate.
            let f = d[i] / dl[i];
            d[i] = dl[i];
            let old_d1 = d[i + 1];
            d[i + 1] = du[i] - f * old_d1;
            if i + 2 < n {
                du2[i] = du[i + 1];
                du[i + 1] *= -f;
            }
            du[i] = old_d1;
            let old_b = b[i];
            b[i] = b[i + 1];
            b[i + 1] = old_b - f * b[i + 1];
            dl[i] = 0.0;
        }
    }
    if d[n - 1] == 0.0 {
        return false;
    }
    b[n - 1] /= d[n - 1];
    if n >= 2 {
        b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        b[i] = (b[i] - du[i] * b[i + 1] - du2[i] * b[i + 2]) / d[i];
    }
    true
}

/// Knot slopes `m_i` of the not-a-knot spline through `(x_i, y_i)`, exactly
/// as scipy computes them (see [`CubicSpline`]). `x` must already be
/// checked; `y.len() == x.len()`.
fn not_a_knot_slopes(x: &[f64], y: &[f64]) -> Result<Vec<f64>, PathError> {
    let n = x.len();
    let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / dx[i]).collect();
    if n == 2 {
        // scipy: both ends become first-derivative conditions equal to the chord slope.
        return Ok(vec![slope[0], slope[0]]);
    }
    if n == 3 {
        // scipy: the single parabola through three points, from the 3x3 system
        // [1 1 0; dx1 2(dx0+dx1) dx0; 0 1 1] m = [2 d0; 3(dx0 d1 + dx1 d0); 2 d1].
        // Its solution in closed form: the parabola's slopes at the knots.
        let (h0, h1) = (dx[0], dx[1]);
        let second = 2.0 * (slope[1] - slope[0]) / (h0 + h1); // y'' of the parabola
        let m1 = slope[0] + 0.5 * second * h0;
        let m0 = 2.0 * slope[0] - m1;
        let m2 = 2.0 * slope[1] - m1;
        return Ok(vec![m0, m1, m2]);
    }
    let mut dl = vec![0.0; n - 1];
    let mut d = vec![0.0; n];
    let mut du = vec![0.0; n - 1];
    let mut b = vec![0.0; n];
    for i in 1..n - 1 {
        dl[i - 1] = dx[i];
        d[i] = 2.0 * (dx[i - 1] + dx[i]);
        du[i] = dx[i - 1];
        b[i] = 3.0 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i]);
    }
    let d0 = x[2] - x[0];
    d[0] = dx[1];
    du[0] = d0;
    b[0] = ((dx[0] + 2.0 * d0) * dx[1] * slope[0] + dx[0] * dx[0] * slope[1]) / d0;
    let d1 = x[n - 1] - x[n - 3];
    d[n - 1] = dx[n - 3];
    dl[n - 2] = d1;
    b[n - 1] = (dx[n - 2] * dx[n - 2] * slope[n - 3] + (2.0 * d1 + dx[n - 2]) * dx[n - 3] * slope[n - 2]) / d1;
    if !solve_tridiagonal(&mut dl, &mut d, &mut du, &mut b) {
        return Err(PathError::Singular);
    }
    Ok(b)
}

/// Several not-a-knot cubic splines over the same knots (one per column),
/// sharing the interval search. Coefficients are stored interval-major:
/// `coef[i * cols + j]` is `[c0, c1, c2, c3]` of column `j` on interval `i`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MultiSpline {
    x: Vec<f64>,
    cols: usize,
    coef: Vec<[f64; 4]>,
}

impl MultiSpline {
    /// `column(j)` gives the values of column `j` at the knots.
    pub(crate) fn new(
        x: &[f64],
        cols: usize,
        mut column: impl FnMut(usize, &mut Vec<f64>),
        field_x: &'static str,
    ) -> Result<Self, PathError> {
        check_knots(x, field_x)?;
        let n = x.len();
        let mut coef = vec![[0.0; 4]; (n - 1) * cols];
        let mut y = Vec::with_capacity(n);
        for j in 0..cols {
            y.clear();
            column(j, &mut y);
            debug_assert_eq!(y.len(), n);
            let m = not_a_knot_slopes(x, &y)?;
            for i in 0..n - 1 {
                let h = x[i + 1] - x[i];
                let d = (y[i + 1] - y[i]) / h;
                let t = (m[i] + m[i + 1] - 2.0 * d) / h;
                coef[i * cols + j] = [t / h, (d - m[i]) / h - t, m[i], y[i]];
            }
        }
        Ok(Self { x: x.to_vec(), cols, coef })
    }

    pub(crate) fn knots(&self) -> &[f64] {
        &self.x
    }

    pub(crate) fn cols(&self) -> usize {
        self.cols
    }

    /// Index of the polynomial piece used at `x`: `i` with `x_i <= x < x_{i+1}`,
    /// the last piece at and beyond `x_{n-1}`, the first below `x_0` (scipy's
    /// rule). `hint` is tried first (and its neighbour), then a binary search;
    /// it is updated to the result. NaN gives some valid index.
    #[inline]
    pub(crate) fn interval(&self, x: f64, hint: &mut usize) -> usize {
        let k = &self.x;
        let last = k.len() - 2;
        let mut i = (*hint).min(last);
        let inside = |i: usize| (i == 0 || x >= k[i]) && (i == last || x < k[i + 1]);
        if !inside(i) {
            if i < last && inside(i + 1) {
                i += 1;
            } else {
                // Number of inner knots k[1..=last] that are <= x.
                i = k[1..=last].partition_point(|&kn| kn <= x);
            }
        }
        *hint = i;
        i
    }

    /// Value, first and second derivative of column `j` on piece `i` at `x`.
    #[inline]
    pub(crate) fn eval_piece(&self, i: usize, j: usize, x: f64) -> (f64, f64, f64) {
        let [c0, c1, c2, c3] = self.coef[i * self.cols + j];
        let h = x - self.x[i];
        (((c0 * h + c1) * h + c2) * h + c3, (3.0 * c0 * h + 2.0 * c1) * h + c2, 6.0 * c0 * h + 2.0 * c1)
    }
}

/// One cubic spline `y(x)` with not-a-knot ends, built exactly as
/// `scipy.interpolate.CubicSpline(x, y)` (its default `bc_type='not-a-knot'`).
///
/// The spline is stored in Hermite form turned into local power form: on the
/// interval `[x_i, x_{i+1}]`, with `h = x - x_i`,
///
/// ```text
/// y(x) = c0 h^3 + c1 h^2 + c2 h + c3
/// ```
///
/// where, with the knot slopes `m_i = y'(x_i)`, `dx_i = x_{i+1} - x_i` and
/// `d_i = (y_{i+1} - y_i) / dx_i`,
///
/// ```text
/// t  = (m_i + m_{i+1} - 2 d_i) / dx_i
/// c0 = t / dx_i,   c1 = (d_i - m_i) / dx_i - t,   c2 = m_i,   c3 = y_i.
/// ```
///
/// The slopes solve the tridiagonal system (continuity of `y''` at the inner
/// knots)
///
/// ```text
/// dx_i m_{i-1} + 2 (dx_{i-1} + dx_i) m_i + dx_{i-1} m_{i+1}
///     = 3 (dx_i d_{i-1} + dx_{i-1} d_i),            i = 1 .. n-2,
/// ```
///
/// closed by the not-a-knot rows (continuity of `y'''` at `x_1` and at
/// `x_{n-2}`), in scipy's form, with `D0 = x_2 - x_0`, `D1 = x_{n-1} - x_{n-3}`:
///
/// ```text
/// dx_1 m_0 + D0 m_1 = ((dx_0 + 2 D0) dx_1 d_0 + dx_0^2 d_1) / D0
/// D1 m_{n-2} + dx_{n-3} m_{n-1} = (dx_{n-2}^2 d_{n-3} + (2 D1 + dx_{n-2}) dx_{n-3} d_{n-2}) / D1
/// ```
///
/// and solved in O(n) by Gaussian elimination with partial pivoting on the
/// band (LAPACK `gtsv`'s scheme), because the not-a-knot rows are not
/// diagonally dominant. scipy's special cases are kept: with 2 knots both
/// slopes equal the chord slope (a straight line); with 3 knots the spline is
/// the single parabola through the three points.
///
/// Outside `[x_0, x_{n-1}]` the end polynomials are continued (scipy's
/// `extrapolate=True`).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    inner: MultiSpline,
}

impl CubicSpline {
    /// The not-a-knot spline through `(x[i], y[i])`.
    ///
    /// Errors: fewer than 2 points, `x` and `y` of different lengths, a
    /// non-finite number, `x` not strictly increasing.
    pub fn new(x: &[f64], y: &[f64]) -> Result<Self, PathError> {
        if y.len() != x.len() {
            return Err(PathError::LengthMismatch { field: "y", expected: x.len(), got: y.len() });
        }
        check_knots(x, "x")?;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(PathError::NonFinite { field: "y", index: i });
        }
        let inner = MultiSpline::new(x, 1, |_, col| col.extend_from_slice(y), "x")?;
        Ok(Self { inner })
    }

    /// The knots `x`.
    pub fn knots(&self) -> &[f64] {
        self.inner.knots()
    }

    /// `(y, y', y'')` at `x`; outside the knots the end polynomial is continued.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let mut hint = 0;
        self.eval_hinted(x, &mut hint)
    }

    /// As [`eval`](Self::eval), trying the piece `*hint` first (a sweep in
    /// increasing `x` then costs O(1) per point); `*hint` is updated. Any
    /// value of `hint` is safe.
    pub fn eval_hinted(&self, x: f64, hint: &mut usize) -> (f64, f64, f64) {
        let i = self.inner.interval(x, hint);
        self.inner.eval_piece(i, 0, x)
    }

    /// The value `y(x)`.
    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_with_pivoting_solves_a_non_dominant_system() {
        // Matrix [[1, 4, 0, 0], [3, 1, 2, 0], [0, 5, 1, 1], [0, 0, 2, 7]] x = b with x = [1, -2, 3, 0.5].
        let xs = [1.0, -2.0, 3.0, 0.5];
        let (dl0, d0, du0) = ([3.0, 5.0, 2.0], [1.0, 1.0, 1.0, 7.0], [4.0, 2.0, 1.0]);
        let mut b = [0.0; 4];
        for i in 0..4 {
            b[i] = d0[i] * xs[i];
            if i > 0 {
                b[i] += dl0[i - 1] * xs[i - 1];
            }
            if i < 3 {
                b[i] += du0[i] * xs[i + 1];
            }
        }
        let (mut dl, mut d, mut du) = (dl0, d0, du0);
        assert!(solve_tridiagonal(&mut dl, &mut d, &mut du, &mut b));
        for i in 0..4 {
            assert!((b[i] - xs[i]).abs() < 1e-14, "{i}: {} vs {}", b[i], xs[i]);
        }
    }

    #[test]
    fn interval_search_follows_scipy_rule() {
        let s = MultiSpline::new(&[0.0, 1.0, 2.0, 3.0], 1, |_, c| c.extend([0.0, 1.0, 0.0, 1.0]), "x").unwrap();
        let mut h = 0;
        for (x, want) in [(-1.0, 0), (0.0, 0), (0.5, 0), (1.0, 1), (2.5, 2), (3.0, 2), (9.0, 2), (1.5, 1)] {
            assert_eq!(s.interval(x, &mut h), want, "x = {x}");
            let mut cold = 7;
            assert_eq!(s.interval(x, &mut cold), want, "x = {x} (cold)");
        }
    }
}
