//! Joint-space paths: one not-a-knot cubic spline per joint over the path
//! coordinate `s` (the `joint-waypoints` path of the problem format).

use super::spline::{check_knots, MultiSpline};
use super::{even_grid, PathError};
use crate::series::JointSeries;

/// `q(s)`: joint `j` is the not-a-knot cubic spline (as
/// `scipy.interpolate.CubicSpline`) through `(s_k, q_k[j])`. Defined on
/// `[s_first, s_last]`; beyond it the end polynomials continue.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPath {
    spline: MultiSpline,
}

/// A joint path sampled on a grid: `s[i]` and the rows `q`, `dq = q'(s)`,
/// `ddq = q''(s)` at it.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSamples {
    /// Grid of path coordinates.
    pub s: Vec<f64>,
    /// `q(s_i)`, one row per grid point.
    pub q: JointSeries,
    /// `q'(s_i) = dq/ds`.
    pub dq: JointSeries,
    /// `q''(s_i) = d^2q/ds^2`.
    pub ddq: JointSeries,
}

impl JointPath {
    /// From knots `s` and waypoints: `q[k]` is the joint vector at `s[k]` (one
    /// row per CSV line).
    ///
    /// Errors: fewer than 2 knots, rows of different lengths or a row count
    /// unlike `s.len()`, zero joints, non-finite numbers, `s` not strictly
    /// increasing.
    pub fn new(s: &[f64], q: &[Vec<f64>]) -> Result<Self, PathError> {
        if q.len() != s.len() {
            return Err(PathError::LengthMismatch { field: "q", expected: s.len(), got: q.len() });
        }
        check_knots(s, "s")?;
        let dof = q[0].len();
        if dof == 0 {
            return Err(PathError::NoJoints);
        }
        for (k, row) in q.iter().enumerate() {
            if row.len() != dof {
                return Err(PathError::LengthMismatch { field: "q row", expected: dof, got: row.len() });
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(PathError::NonFinite { field: "q", index: k * dof + j });
            }
        }
        let spline = MultiSpline::new(s, dof, |j, col| col.extend(q.iter().map(|r| r[j])), "s")?;
        Ok(Self { spline })
    }

    /// As [`new`](Self::new) with the waypoints as a [`JointSeries`] (row `k`
    /// at `s[k]`).
    pub fn from_series(s: &[f64], q: &JointSeries) -> Result<Self, PathError> {
        if q.len() != s.len() {
            return Err(PathError::LengthMismatch { field: "q", expected: s.len(), got: q.len() });
        }
        check_knots(s, "s")?;
        let dof = q.dof();
        if dof == 0 {
            return Err(PathError::NoJoints);
        }
        if let Some(i) = q.as_flat().iter().position(|v| !v.is_finite()) {
            return Err(PathError::NonFinite { field: "q", index: i });
        }
        let spline = MultiSpline::new(s, dof, |j, col| col.extend(q.rows().map(|r| r[j])), "s")?;
        Ok(Self { spline })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.spline.cols()
    }

    /// The knots `s_k`.
    pub fn knots(&self) -> &[f64] {
        self.spline.knots()
    }

    /// `(s_first, s_last)`, the range the path is defined on.
    pub fn s_range(&self) -> (f64, f64) {
        let k = self.spline.knots();
        (k[0], k[k.len() - 1])
    }

    /// Writes `q(s)`, `q'(s)`, `q''(s)` into the slices (no allocation).
    ///
    /// # Panics
    /// If a slice's length is not [`dof`](Self::dof) (a programming error,
    /// as with slice indexing).
    pub fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let mut hint = 0;
        self.eval_hinted(s, &mut hint, q, dq, ddq);
    }

    /// As [`eval`](Self::eval), trying the spline piece `*hint` first (O(1)
    /// per point in a monotone sweep); `*hint` is updated, any value is safe.
    ///
    /// # Panics
    /// If a slice's length is not [`dof`](Self::dof).
    pub fn eval_hinted(&self, s: f64, hint: &mut usize, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let n = self.dof();
        assert!(
            q.len() == n && dq.len() == n && ddq.len() == n,
            "JointPath::eval: output slices must have {n} entries"
        );
        let i = self.spline.interval(s, hint);
        for j in 0..n {
            let (v, d1, d2) = self.spline.eval_piece(i, j, s);
            q[j] = v;
            dq[j] = d1;
            ddq[j] = d2;
        }
    }

    /// Samples the path on `points` evenly spaced values of `s` from `s_first`
    /// to `s_last`, both included. Errors if `points < 2`.
    pub fn sample(&self, points: usize) -> Result<JointSamples, PathError> {
        let (a, b) = self.s_range();
        let s = even_grid(a, b, points)?;
        let n = self.dof();
        let (mut q, mut dq, mut ddq) =
            (JointSeries::zeros(points, n), JointSeries::zeros(points, n), JointSeries::zeros(points, n));
        let mut hint = 0;
        for (i, &si) in s.iter().enumerate() {
            self.eval_hinted(si, &mut hint, q.row_mut(i), dq.row_mut(i), ddq.row_mut(i));
        }
        Ok(JointSamples { s, q, dq, ddq })
    }
}
