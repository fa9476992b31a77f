//! Builders of constraint rows (eqs. 13-14 and the usual extra limits) from
//! the projected dynamics `tau = a sdd + b sd^2 + c` and the path's `q'`,
//! `q''`. Each builder appends its rows to every grid point at once (the
//! flat arrays grow in place, once per call, not once per row); a
//! [`RowPlan`] writes several kinds in one pass.

use super::constraints::{ConstraintSet, Limit, RowTag};
use crate::JointSeries;

/// `|q'_j|` at or below this (rad or m per unit of s) counts as a joint at
/// rest along the path: Coulomb friction there holds instead of pushing.
/// Well above the rounding of a spline derivative (~1e-15), well below any
/// motion that matters.
pub const DQ_REST: f64 = 1e-12;

/// Bad input to a row builder.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RowError {
    /// An input has the wrong size.
    #[error("{what}: expected {expected} entries, got {got}")]
    Shape {
        /// Which input.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Size found.
        got: usize,
    },
    /// A limit's lower bound is above its upper bound, or has the wrong sign.
    #[error("{what} of joint {joint}: invalid bounds [{lo}, {hi}]")]
    Bounds {
        /// Which limit.
        what: &'static str,
        /// The joint.
        joint: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A parameter is not finite or out of range.
    #[error("{what}: {why}")]
    Param {
        /// Which parameter.
        what: &'static str,
        /// Why.
        why: String,
    },
}

/// Append `tags.len()` rows to every point; `fill(i, out)` writes the rows of
/// point i as `[alpha, beta, gamma, lo, hi]`. The flat arrays grow in place
/// (the old rows move up within them), so a set built by several calls
/// touches no fresh buffer beyond its final size.
pub fn append_rows(cs: &mut ConstraintSet, tags: Vec<RowTag>, mut fill: impl FnMut(usize, &mut [[f64; 5]])) {
    let k = tags.len();
    let mut scratch = vec![[0.0; 5]; k];
    grow_and_fill(cs, k, |i, mut out| {
        fill(i, &mut scratch);
        for (r, v) in scratch.iter().enumerate() {
            out.set(r, *v);
        }
    });
    cs.tags.extend(tags);
}

/// The new rows of one grid point, one slice per array of a
/// [`ConstraintSet`] (all of the same length).
struct RowsOut<'a> {
    alpha: &'a mut [f64],
    beta: &'a mut [f64],
    gamma: &'a mut [f64],
    lo: &'a mut [f64],
    hi: &'a mut [f64],
}

impl RowsOut<'_> {
    /// Row r := `[alpha, beta, gamma, lo, hi]`.
    #[inline(always)]
    fn set(&mut self, r: usize, v: [f64; 5]) {
        self.alpha[r] = v[0];
        self.beta[r] = v[1];
        self.gamma[r] = v[2];
        self.lo[r] = v[3];
        self.hi[r] = v[4];
    }

    /// The rows as `((((alpha, beta), gamma), lo), hi)`, for loops without
    /// bounds checks.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn iter(&mut self) -> impl Iterator<Item = ((((&mut f64, &mut f64), &mut f64), &mut f64), &mut f64)> + '_ {
        self.alpha
            .iter_mut()
            .zip(self.beta.iter_mut())
            .zip(self.gamma.iter_mut())
            .zip(self.lo.iter_mut())
            .zip(self.hi.iter_mut())
    }

    /// The rows `range` of these.
    #[inline(always)]
    fn sub(&mut self, range: std::ops::Range<usize>) -> RowsOut<'_> {
        RowsOut {
            alpha: &mut self.alpha[range.clone()],
            beta: &mut self.beta[range.clone()],
            gamma: &mut self.gamma[range.clone()],
            lo: &mut self.lo[range.clone()],
            hi: &mut self.hi[range],
        }
    }
}

/// Make room for `k` more rows per point (tags are the caller's) and call
/// `fill(i, out)` once per point, in order, with the `k` new rows of point i.
///
/// An empty set gets each array allocated once at its final size; a
/// non-empty one grows its arrays in place, moving each point's old rows up
/// from the last point down (the destination never overlaps a row not yet
/// moved), then writes the new rows where they belong.
fn grow_and_fill(cs: &mut ConstraintSet, k: usize, mut fill: impl FnMut(usize, RowsOut<'_>)) {
    let n = cs.points();
    let m = cs.m();
    let m1 = m + k;
    for v in [&mut cs.alpha, &mut cs.beta, &mut cs.gamma, &mut cs.lo, &mut cs.hi] {
        if m == 0 {
            // One allocation at the final size (zeroed by the allocator: one
            // memset, no per-point copies).
            *v = vec![0.0; n * k];
        } else {
            v.resize(n * m1, 0.0);
            for i in (1..n).rev() {
                v.copy_within(i * m..(i + 1) * m, i * m1);
            }
        }
    }
    if m1 == 0 {
        return;
    }
    let it = cs
        .alpha
        .chunks_exact_mut(m1)
        .zip(cs.beta.chunks_exact_mut(m1))
        .zip(cs.gamma.chunks_exact_mut(m1))
        .zip(cs.lo.chunks_exact_mut(m1))
        .zip(cs.hi.chunks_exact_mut(m1));
    for (i, ((((a, b), g), lo), hi)) in it.enumerate() {
        fill(
            i,
            RowsOut { alpha: &mut a[m..], beta: &mut b[m..], gamma: &mut g[m..], lo: &mut lo[m..], hi: &mut hi[m..] },
        );
    }
}

/// Several kinds of rows (torque, velocity, ...) written into a
/// [`ConstraintSet`] in one pass: each kind is checked when it is added,
/// then [`RowPlan::build`] (or [`RowPlan::append_to`]) fills every point's
/// rows of all kinds at once, in the order the kinds were added. The rows
/// are exactly those of the one-kind functions ([`torque_rows`],
/// [`velocity_rows`], ...) called in the same order; those functions are
/// this plan with one kind.
pub struct RowPlan<'a> {
    points: usize,
    kinds: Vec<Kind<'a>>,
    tags: Vec<RowTag>,
}

/// One kind of rows of a [`RowPlan`], checked, with what its fill needs.
enum Kind<'a> {
    Torque(TorqueKind<'a>),
    Velocity { dq: &'a JointSeries, vmin: &'a [f64], vmax: &'a [f64] },
    Acceleration { dq: &'a JointSeries, ddq: &'a JointSeries, amin: &'a [f64], amax: &'a [f64] },
    ToolSpeed { dr_norm: &'a [f64], v: f64 },
    User { alpha: &'a [f64], beta: &'a [f64], gamma: &'a [f64], lo: &'a [f64], hi: &'a [f64] },
}

/// Torque rows, checked: see [`torque_rows`].
struct TorqueKind<'a> {
    a: &'a JointSeries,
    b: &'a JointSeries,
    c: &'a JointSeries,
    tau_min: &'a [f64],
    tau_max: &'a [f64],
    dq: Option<&'a JointSeries>,
    /// Coulomb and viscous coefficients per joint (zeros without friction).
    fs: Vec<f64>,
    fd: Vec<f64>,
    /// Chords K of the viscous approximation.
    kc: usize,
    /// First row of each joint within the kind's rows.
    first: Vec<usize>,
    /// (slope, intercept) of the K chords of sqrt, then the constant sqrt(X).
    chords: Vec<(f64, f64)>,
    /// (slope, intercept) of the tangent of sqrt at X/4.
    tangent: (f64, f64),
    /// No friction at all: one plain row per joint.
    plain: bool,
}

impl Kind<'_> {
    /// Write the kind's rows of point i.
    #[inline]
    fn fill(&self, i: usize, out: &mut RowsOut<'_>) {
        match self {
            Kind::Torque(t) => t.fill(i, out),
            // Zipped slices: one loop over the rows, no bounds checks.
            Kind::Velocity { dq, vmin, vmax } => {
                let it = out.iter().zip(dq.row(i).iter().zip(vmin.iter().zip(vmax.iter())));
                for (((((a, b), g), lo), hi), (&d, (&vn, &vx))) in it {
                    let v = if d >= 0.0 { vx } else { -vn };
                    (*a, *b, *g, *lo, *hi) = (0.0, d * d, 0.0, f64::NEG_INFINITY, v * v);
                }
            }
            Kind::Acceleration { dq, ddq, amin, amax } => {
                let it = out.iter().zip(dq.row(i).iter().zip(ddq.row(i)).zip(amin.iter().zip(amax.iter())));
                for (((((a, b), g), lo), hi), ((&d, &dd), (&an, &ax))) in it {
                    (*a, *b, *g, *lo, *hi) = (0.5 * d, dd, 0.0, an, ax);
                }
            }
            Kind::ToolSpeed { dr_norm, v } => {
                out.set(0, [0.0, dr_norm[i] * dr_norm[i], 0.0, f64::NEG_INFINITY, v * v]);
            }
            Kind::User { alpha, beta, gamma, lo, hi } => {
                out.set(0, [alpha[i], beta[i], gamma[i], lo[i], hi[i]]);
            }
        }
    }
}

impl TorqueKind<'_> {
    #[inline]
    fn fill(&self, i: usize, out: &mut RowsOut<'_>) {
        let (ai, bi, ci) = (self.a.row(i), self.b.row(i), self.c.row(i));
        if self.plain {
            let it = out.iter().zip(ai.iter().zip(bi).zip(ci)).zip(self.tau_min.iter().zip(self.tau_max));
            for ((((((a, b), g), lo), hi), ((&aj, &bj), &cj)), (&tn, &tx)) in it {
                (*a, *b, *g, *lo, *hi) = (0.5 * aj, bj, cj, tn, tx);
            }
            return;
        }
        let (fs, fd, kc) = (&self.fs, &self.fd, self.kc);
        let (tau_min, tau_max) = (self.tau_min, self.tau_max);
        for j in 0..ai.len() {
            let qd = self.dq.map_or(0.0, |d| d.row(i)[j]);
            let rest = qd.abs() <= DQ_REST;
            let (g, lo, hi) = if rest {
                (ci[j], tau_min[j] - fs[j], tau_max[j] + fs[j])
            } else {
                (ci[j] + fs[j] * qd.signum(), tau_min[j], tau_max[j])
            };
            let (al, be) = (0.5 * ai[j], bi[j]);
            let f = self.first[j];
            if fd[j] <= 0.0 {
                out.set(f, [al, be, g, lo, hi]);
                continue;
            }
            let mut rows = out.sub(f..f + 2 * (kc + 1));
            for r in 0..2 * (kc + 1) {
                rows.set(r, INACTIVE);
            }
            let w = if rest { 0.0 } else { fd[j] * qd };
            // Rows 0..=K: the upper side's set, K+1..: the lower side's.
            let (up, low) = (0, kc + 1);
            if w == 0.0 {
                rows.set(up, [al, be, g, f64::NEG_INFINITY, hi]);
                rows.set(low, [al, be, g, lo, f64::INFINITY]);
                continue;
            }
            let (chord_side, tangent_side, chord_is_upper) = if w > 0.0 { (low, up, false) } else { (up, low, true) };
            for (r, &(sl, ic)) in self.chords.iter().enumerate() {
                let mut v = [al, be + w * sl, g + w * ic, f64::NEG_INFINITY, f64::INFINITY];
                if chord_is_upper {
                    v[4] = hi;
                } else {
                    v[3] = lo;
                }
                rows.set(chord_side + r, v);
            }
            let mut t = [al, be + w * self.tangent.0, g + w * self.tangent.1, f64::NEG_INFINITY, f64::INFINITY];
            if chord_is_upper {
                t[3] = lo;
            } else {
                t[4] = hi;
            }
            rows.set(tangent_side, t);
        }
    }
}

impl<'a> RowPlan<'a> {
    /// An empty plan for a grid of `points` points.
    pub fn new(points: usize) -> Self {
        Self { points, kinds: Vec::new(), tags: Vec::new() }
    }

    /// Number of grid points.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The tags of the rows planned so far, in order.
    pub fn tags(&self) -> &[RowTag] {
        &self.tags
    }

    fn add(&mut self, kind: Kind<'a>, tags: impl IntoIterator<Item = RowTag>) {
        self.kinds.push(kind);
        self.tags.extend(tags);
    }

    /// Plan the rows of [`torque_rows`] (same arguments, same checks).
    #[allow(clippy::too_many_arguments)]
    pub fn torque(
        &mut self,
        a: &'a JointSeries,
        b: &'a JointSeries,
        c: &'a JointSeries,
        tau_min: &'a [f64],
        tau_max: &'a [f64],
        dq: Option<&'a JointSeries>,
        friction: Option<&Friction<'_>>,
    ) -> Result<&mut Self, RowError> {
        let (np, n) = (self.points, a.dof());
        check_series("a", a, np, n)?;
        check_series("b", b, np, n)?;
        check_series("c", c, np, n)?;
        check_len("tau_min", tau_min, n)?;
        check_len("tau_max", tau_max, n)?;
        for j in 0..n {
            if tau_min[j].is_nan() || tau_max[j].is_nan() || tau_min[j] > tau_max[j] {
                return Err(RowError::Bounds { what: "torque", joint: j, lo: tau_min[j], hi: tau_max[j] });
            }
        }
        let (fs, fd, kc, xr) = match friction {
            Some(f) => {
                check_len("coulomb friction", f.coulomb, n)?;
                check_len("viscous friction", f.viscous, n)?;
                if f.coulomb.iter().chain(f.viscous).any(|v| !(v.is_finite() && *v >= 0.0)) {
                    return Err(RowError::Param {
                        what: "friction",
                        why: "coefficients must be finite and >= 0".into(),
                    });
                }
                if f.viscous.iter().any(|&d| d > 0.0) && (f.chords == 0 || !(f.x_range.is_finite() && f.x_range > 0.0))
                {
                    return Err(RowError::Param {
                        what: "viscous friction",
                        why: format!("needs chords >= 1 and a finite x_range > 0 (got {}, {})", f.chords, f.x_range),
                    });
                }
                (f.coulomb.to_vec(), f.viscous.to_vec(), f.chords, f.x_range)
            }
            None => (vec![0.0; n], vec![0.0; n], 1, 1.0),
        };
        let need_dq = fs.iter().chain(&fd).any(|&v| v > 0.0);
        let dq = match dq {
            Some(d) => {
                check_series("dq", d, np, n)?;
                Some(d)
            }
            None if need_dq => {
                return Err(RowError::Param { what: "dq", why: "friction needs q' along the path".into() });
            }
            None => None,
        };
        // Row layout: per joint 1 row, or 2(K+1) with viscous friction.
        let mut tags = Vec::new();
        let mut first = Vec::with_capacity(n);
        for (j, &d) in fd.iter().enumerate() {
            first.push(tags.len());
            let count = if d > 0.0 { 2 * (kc + 1) } else { 1 };
            tags.extend((0..count).map(|_| RowTag { joint: Some(j), limit: Limit::Torque }));
        }
        // sqrt approximations on [0, X]: chords (slope, intercept) and the tangent.
        let mut chords: Vec<(f64, f64)> = (0..kc)
            .map(|k| {
                let (r0, r1) = (xr.sqrt() * k as f64 / kc as f64, xr.sqrt() * (k + 1) as f64 / kc as f64);
                let slope = 1.0 / (r0 + r1);
                (slope, r0 - slope * r0 * r0)
            })
            .collect();
        chords.push((0.0, xr.sqrt()));
        let x0 = xr / 4.0;
        let tangent = (0.5 / x0.sqrt(), 0.5 * x0.sqrt());
        // Without any friction every row is `[a/2, b, c, tau_min, tau_max]`
        // (the general branch gives the same numbers: fs = 0 adds 0 to c).
        let plain = !need_dq;
        let kind = TorqueKind { a, b, c, tau_min, tau_max, dq, fs, fd, kc, first, chords, tangent, plain };
        self.add(Kind::Torque(kind), tags);
        Ok(self)
    }

    /// Plan the rows of [`velocity_rows`].
    pub fn velocity(&mut self, dq: &'a JointSeries, vmin: &'a [f64], vmax: &'a [f64]) -> Result<&mut Self, RowError> {
        let n = dq.dof();
        check_series("dq", dq, self.points, n)?;
        check_len("vmin", vmin, n)?;
        check_len("vmax", vmax, n)?;
        for j in 0..n {
            if !(vmin[j] <= 0.0 && vmax[j] >= 0.0) {
                return Err(RowError::Bounds { what: "velocity", joint: j, lo: vmin[j], hi: vmax[j] });
            }
        }
        self.add(Kind::Velocity { dq, vmin, vmax }, (0..n).map(|j| RowTag { joint: Some(j), limit: Limit::Velocity }));
        Ok(self)
    }

    /// Plan the rows of [`acceleration_rows`].
    pub fn acceleration(
        &mut self,
        dq: &'a JointSeries,
        ddq: &'a JointSeries,
        amin: &'a [f64],
        amax: &'a [f64],
    ) -> Result<&mut Self, RowError> {
        let n = dq.dof();
        check_series("dq", dq, self.points, n)?;
        check_series("ddq", ddq, self.points, n)?;
        check_len("amin", amin, n)?;
        check_len("amax", amax, n)?;
        for j in 0..n {
            if amin[j].is_nan() || amax[j].is_nan() || amin[j] > amax[j] {
                return Err(RowError::Bounds { what: "acceleration", joint: j, lo: amin[j], hi: amax[j] });
            }
        }
        let tags = (0..n).map(|j| RowTag { joint: Some(j), limit: Limit::Acceleration });
        self.add(Kind::Acceleration { dq, ddq, amin, amax }, tags);
        Ok(self)
    }

    /// Plan the row of [`tool_speed_row`].
    pub fn tool_speed(&mut self, dr_norm: &'a [f64], v: f64) -> Result<&mut Self, RowError> {
        check_len("dr_norm", dr_norm, self.points)?;
        if v.is_nan() || v < 0.0 {
            return Err(RowError::Param { what: "tool_speed", why: format!("must be >= 0, got {v}") });
        }
        self.add(Kind::ToolSpeed { dr_norm, v }, [RowTag { joint: None, limit: Limit::ToolSpeed }]);
        Ok(self)
    }

    /// Plan the row of [`user_row`].
    #[allow(clippy::too_many_arguments)]
    pub fn user(
        &mut self,
        name: &str,
        joint: Option<usize>,
        alpha: &'a [f64],
        beta: &'a [f64],
        gamma: &'a [f64],
        lo: &'a [f64],
        hi: &'a [f64],
    ) -> Result<&mut Self, RowError> {
        for (w, v) in [("alpha", alpha), ("beta", beta), ("gamma", gamma), ("lo", lo), ("hi", hi)] {
            check_len(w, v, self.points)?;
        }
        self.add(Kind::User { alpha, beta, gamma, lo, hi }, [RowTag { joint, limit: Limit::User(name.to_string()) }]);
        Ok(self)
    }

    /// The constraint set of the planned rows on the grid `s` (which must
    /// have the plan's number of points): every array allocated once at its
    /// final size, every point's rows written once.
    pub fn build(self, s: Vec<f64>) -> Result<ConstraintSet, RowError> {
        if s.len() != self.points {
            return Err(RowError::Shape { what: "grid", expected: self.points, got: s.len() });
        }
        let mut cs = ConstraintSet::new(s);
        self.append_to(&mut cs)?;
        Ok(cs)
    }

    /// Append the planned rows to every point of `cs` (after its own rows),
    /// in one pass.
    pub fn append_to(self, cs: &mut ConstraintSet) -> Result<(), RowError> {
        if cs.points() != self.points {
            return Err(RowError::Shape { what: "constraint set points", expected: self.points, got: cs.points() });
        }
        let RowPlan { kinds, tags, .. } = self;
        // Offsets of each kind's rows within a point's new rows.
        let mut bounds = Vec::with_capacity(kinds.len());
        let mut start = 0;
        for kind in &kinds {
            let count = match kind {
                Kind::Torque(t) => t.first.len() + t.fd.iter().filter(|&&d| d > 0.0).count() * (2 * t.kc + 1),
                Kind::Velocity { dq, .. } | Kind::Acceleration { dq, .. } => dq.dof(),
                Kind::ToolSpeed { .. } | Kind::User { .. } => 1,
            };
            bounds.push(start..start + count);
            start += count;
        }
        debug_assert_eq!(start, tags.len());
        grow_and_fill(cs, tags.len(), |i, mut out| {
            for (kind, range) in kinds.iter().zip(&bounds) {
                kind.fill(i, &mut out.sub(range.clone()));
            }
        });
        cs.tags.extend(tags);
        Ok(())
    }
}

fn check_series(what: &'static str, s: &JointSeries, points: usize, n: usize) -> Result<(), RowError> {
    if s.len() != points {
        return Err(RowError::Shape { what, expected: points, got: s.len() });
    }
    if s.dof() != n {
        return Err(RowError::Shape { what, expected: n, got: s.dof() });
    }
    Ok(())
}

fn check_len(what: &'static str, v: &[f64], n: usize) -> Result<(), RowError> {
    if v.len() != n {
        return Err(RowError::Shape { what, expected: n, got: v.len() });
    }
    Ok(())
}

/// A row that never binds: `0 <= 0 <= 0` read as `-inf <= 0 <= inf`.
const INACTIVE: [f64; 5] = [0.0, 0.0, 0.0, f64::NEG_INFINITY, f64::INFINITY];

/// Joint friction for [`torque_rows`].
#[derive(Clone, Copy, Debug)]
pub struct Friction<'a> {
    /// Coulomb friction `fs_j >= 0` per joint: enters gamma as
    /// `fs_j sign(q'_j)`; where `q'_j = 0` it holds with any value in
    /// `[-fs_j, fs_j]`, so the row's bounds widen by `fs_j` there.
    pub coulomb: &'a [f64],
    /// Viscous coefficient `d_j >= 0` per joint: torque `d_j qd_j =
    /// d_j q'_j sqrt(x)`, approximated as described at [`torque_rows`].
    pub viscous: &'a [f64],
    /// Number of chords K >= 1 of the viscous approximation.
    pub chords: usize,
    /// The x range `[0, X]` where the viscous approximation is fitted (take
    /// the largest sd^2 of interest, e.g. from the speed limits).
    pub x_range: f64,
}

/// Torque limits (eq. 13): row `tau_min_j <= (a_j/2) u + b_j x + c_j <=
/// tau_max_j` for each joint (the seed's `A = a/2`, `B = b`, `C = c`).
///
/// With friction, `dq` (q' along the path) gives the direction of motion:
/// Coulomb friction adds `fs_j sign(q'_j)` to gamma, and widens the bounds by
/// `fs_j` where the joint is at rest (`|q'_j| <= DQ_REST`).
///
/// Viscous friction `w sqrt(x)`, `w = d_j q'_j`, is not linear in x. All rows
/// must hold together, so a side `<= hi` needs a row set whose maximum over
/// rows is >= `w sqrt(x)`, a side `>= lo` one whose minimum is <= it: then
/// every point the rows admit is truly admissible (an inner, safe
/// approximation). Of `sqrt` on `[0, X]`:
/// - `min` of the K chords through `x_k = X (k/K)^2` and of the constant
///   `sqrt(X)` is <= sqrt(x) for all x >= 0 (concavity; the constant takes
///   over beyond X) and off by at most `sqrt(X) / (4K)` on `[0, X]`;
/// - a convex function above sqrt is above a tangent, so the best row set
///   for the other need is one tangent; at `x0 = X/4` it is off by at most
///   `sqrt(X) / 4` on `[0, X]` (at both ends).
///
/// So the side where `w sqrt(x)` must be bounded from below times sign
/// (`>= lo` with w > 0, `<= hi` with w < 0) gets the K+1 chord rows, error
/// `|w| sqrt(X) / (4K)`; the other side gets the tangent, error
/// `|w| sqrt(X) / 4`. A joint with viscous friction thus has `2(K+1)`
/// one-sided rows (unused ones never bind); other joints have one row.
#[allow(clippy::too_many_arguments)]
pub fn torque_rows(
    cs: &mut ConstraintSet,
    a: &JointSeries,
    b: &JointSeries,
    c: &JointSeries,
    tau_min: &[f64],
    tau_max: &[f64],
    dq: Option<&JointSeries>,
    friction: Option<&Friction<'_>>,
) -> Result<(), RowError> {
    let mut plan = RowPlan::new(cs.points());
    plan.torque(a, b, c, tau_min, tau_max, dq, friction)?;
    plan.append_to(cs)
}

/// Joint speed limits (eq. 14): `vmin_j <= q'_j sd <= vmax_j` with
/// `vmin_j <= 0 <= vmax_j`. Since sd >= 0 only the bound on the side of
/// `sign(q'_j)` can bind: row `q'_j^2 x <= v^2` (alpha = gamma = 0,
/// beta = q'^2), `v = vmax` where q' > 0, `|vmin|` where q' < 0.
pub fn velocity_rows(cs: &mut ConstraintSet, dq: &JointSeries, vmin: &[f64], vmax: &[f64]) -> Result<(), RowError> {
    let mut plan = RowPlan::new(cs.points());
    plan.velocity(dq, vmin, vmax)?;
    plan.append_to(cs)
}

/// Joint acceleration limits: `qdd_j = q'_j sdd + q''_j sd^2 = (q'_j/2) u +
/// q''_j x` within `[amin_j, amax_j]`.
pub fn acceleration_rows(
    cs: &mut ConstraintSet,
    dq: &JointSeries,
    ddq: &JointSeries,
    amin: &[f64],
    amax: &[f64],
) -> Result<(), RowError> {
    let mut plan = RowPlan::new(cs.points());
    plan.acceleration(dq, ddq, amin, amax)?;
    plan.append_to(cs)
}

/// Tool speed (eq. 14): `|r'| sd <= v`, row `|r'|^2 x <= v^2`; `dr_norm[i]`
/// is `|r'(s_i)|`.
pub fn tool_speed_row(cs: &mut ConstraintSet, dr_norm: &[f64], v: f64) -> Result<(), RowError> {
    let mut plan = RowPlan::new(cs.points());
    plan.tool_speed(dr_norm, v)?;
    plan.append_to(cs)
}

/// A row of the user's: `lo <= alpha u + beta x + gamma <= hi` with per-point
/// values, tagged `Limit::User(name)`.
#[allow(clippy::too_many_arguments)]
pub fn user_row(
    cs: &mut ConstraintSet,
    name: &str,
    joint: Option<usize>,
    alpha: &[f64],
    beta: &[f64],
    gamma: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Result<(), RowError> {
    let mut plan = RowPlan::new(cs.points());
    plan.user(name, joint, alpha, beta, gamma, lo, hi)?;
    plan.append_to(cs)
}
