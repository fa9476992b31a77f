//! Builders of constraint rows (eqs. 13-14 and the usual extra limits) from
//! the projected dynamics `tau = a sdd + b sd^2 + c` and the path's `q'`,
//! `q''`. Each builder appends its rows to every grid point at once (one
//! rebuild of the flat arrays per call, not one per row).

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
/// point i as `[alpha, beta, gamma, lo, hi]`.
pub fn append_rows(cs: &mut ConstraintSet, tags: Vec<RowTag>, mut fill: impl FnMut(usize, &mut [[f64; 5]])) {
    let n = cs.points();
    let m = cs.m();
    let k = tags.len();
    let m1 = m + k;
    let mut scratch = vec![[0.0; 5]; k];
    let mut new: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(n * m1));
    for i in 0..n {
        fill(i, &mut scratch);
        for (c, old) in [&cs.alpha, &cs.beta, &cs.gamma, &cs.lo, &cs.hi].into_iter().enumerate() {
            new[c].extend_from_slice(&old[i * m..(i + 1) * m]);
            new[c].extend(scratch.iter().map(|r| r[c]));
        }
    }
    let [a, b, g, lo, hi] = new;
    cs.alpha = a;
    cs.beta = b;
    cs.gamma = g;
    cs.lo = lo;
    cs.hi = hi;
    cs.tags.extend(tags);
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
    let (np, n) = (cs.points(), a.dof());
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
    let zeros = vec![0.0; n];
    let (fs, fd, kc, xr) = match friction {
        Some(f) => {
            check_len("coulomb friction", f.coulomb, n)?;
            check_len("viscous friction", f.viscous, n)?;
            if f.coulomb.iter().chain(f.viscous).any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(RowError::Param { what: "friction", why: "coefficients must be finite and >= 0".into() });
            }
            if f.viscous.iter().any(|&d| d > 0.0) && (f.chords == 0 || !(f.x_range.is_finite() && f.x_range > 0.0)) {
                return Err(RowError::Param {
                    what: "viscous friction",
                    why: format!("needs chords >= 1 and a finite x_range > 0 (got {}, {})", f.chords, f.x_range),
                });
            }
            (f.coulomb, f.viscous, f.chords, f.x_range)
        }
        None => (&zeros[..], &zeros[..], 1, 1.0),
    };
    let need_dq = fs.iter().chain(fd).any(|&v| v > 0.0);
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
    append_rows(cs, tags, |i, out| {
        let (ai, bi, ci) = (a.row(i), b.row(i), c.row(i));
        for j in 0..n {
            let qd = dq.map_or(0.0, |d| d.row(i)[j]);
            let rest = qd.abs() <= DQ_REST;
            let (g, lo, hi) = if rest {
                (ci[j], tau_min[j] - fs[j], tau_max[j] + fs[j])
            } else {
                (ci[j] + fs[j] * qd.signum(), tau_min[j], tau_max[j])
            };
            let (al, be) = (0.5 * ai[j], bi[j]);
            let f = first[j];
            if fd[j] <= 0.0 {
                out[f] = [al, be, g, lo, hi];
                continue;
            }
            let rows = &mut out[f..f + 2 * (kc + 1)];
            rows.fill(INACTIVE);
            let w = if rest { 0.0 } else { fd[j] * qd };
            let (up, low) = rows.split_at_mut(kc + 1);
            if w == 0.0 {
                up[0] = [al, be, g, f64::NEG_INFINITY, hi];
                low[0] = [al, be, g, lo, f64::INFINITY];
                continue;
            }
            let (chord_side, tangent_side, chord_is_upper) = if w > 0.0 { (low, up, false) } else { (up, low, true) };
            for (r, &(sl, ic)) in chord_side.iter_mut().zip(&chords) {
                *r = [al, be + w * sl, g + w * ic, f64::NEG_INFINITY, f64::INFINITY];
                if chord_is_upper {
                    r[4] = hi;
                } else {
                    r[3] = lo;
                }
            }
            let mut t = [al, be + w * tangent.0, g + w * tangent.1, f64::NEG_INFINITY, f64::INFINITY];
            if chord_is_upper {
                t[3] = lo;
            } else {
                t[4] = hi;
            }
            tangent_side[0] = t;
        }
    });
    Ok(())
}

/// Joint speed limits (eq. 14): `vmin_j <= q'_j sd <= vmax_j` with
/// `vmin_j <= 0 <= vmax_j`. Since sd >= 0 only the bound on the side of
/// `sign(q'_j)` can bind: row `q'_j^2 x <= v^2` (alpha = gamma = 0,
/// beta = q'^2), `v = vmax` where q' > 0, `|vmin|` where q' < 0.
pub fn velocity_rows(cs: &mut ConstraintSet, dq: &JointSeries, vmin: &[f64], vmax: &[f64]) -> Result<(), RowError> {
    let n = dq.dof();
    check_series("dq", dq, cs.points(), n)?;
    check_len("vmin", vmin, n)?;
    check_len("vmax", vmax, n)?;
    for j in 0..n {
        if !(vmin[j] <= 0.0 && vmax[j] >= 0.0) {
            return Err(RowError::Bounds { what: "velocity", joint: j, lo: vmin[j], hi: vmax[j] });
        }
    }
    let tags = (0..n).map(|j| RowTag { joint: Some(j), limit: Limit::Velocity }).collect();
    append_rows(cs, tags, |i, out| {
        for (j, (r, &d)) in out.iter_mut().zip(dq.row(i)).enumerate() {
            let v = if d >= 0.0 { vmax[j] } else { -vmin[j] };
            *r = [0.0, d * d, 0.0, f64::NEG_INFINITY, v * v];
        }
    });
    Ok(())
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
    let n = dq.dof();
    check_series("dq", dq, cs.points(), n)?;
    check_series("ddq", ddq, cs.points(), n)?;
    check_len("amin", amin, n)?;
    check_len("amax", amax, n)?;
    for j in 0..n {
        if amin[j].is_nan() || amax[j].is_nan() || amin[j] > amax[j] {
            return Err(RowError::Bounds { what: "acceleration", joint: j, lo: amin[j], hi: amax[j] });
        }
    }
    let tags = (0..n).map(|j| RowTag { joint: Some(j), limit: Limit::Acceleration }).collect();
    append_rows(cs, tags, |i, out| {
        for (j, r) in out.iter_mut().enumerate() {
            *r = [0.5 * dq.row(i)[j], ddq.row(i)[j], 0.0, amin[j], amax[j]];
        }
    });
    Ok(())
}

/// Tool speed (eq. 14): `|r'| sd <= v`, row `|r'|^2 x <= v^2`; `dr_norm[i]`
/// is `|r'(s_i)|`.
pub fn tool_speed_row(cs: &mut ConstraintSet, dr_norm: &[f64], v: f64) -> Result<(), RowError> {
    check_len("dr_norm", dr_norm, cs.points())?;
    if v.is_nan() || v < 0.0 {
        return Err(RowError::Param { what: "tool_speed", why: format!("must be >= 0, got {v}") });
    }
    append_rows(cs, vec![RowTag { joint: None, limit: Limit::ToolSpeed }], |i, out| {
        out[0] = [0.0, dr_norm[i] * dr_norm[i], 0.0, f64::NEG_INFINITY, v * v];
    });
    Ok(())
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
    let np = cs.points();
    for (w, v) in [("alpha", alpha), ("beta", beta), ("gamma", gamma), ("lo", lo), ("hi", hi)] {
        check_len(w, v, np)?;
    }
    append_rows(cs, vec![RowTag { joint, limit: Limit::User(name.to_string()) }], |i, out| {
        out[0] = [alpha[i], beta[i], gamma[i], lo[i], hi[i]];
    });
    Ok(())
}
