//! Limits on the joint reaction wrenches as constraint rows (the seed's
//! Fig. 2 "additional force limit"), from the projection
//! `w_j = alpha_j sdd + beta_j sd^2 + gamma_j` of [`crate::robot::reactions`].
//!
//! With `u = (sd^2)' = 2 sdd` a linear function `d · w_j` of the wrench is the
//! row `(d · alpha_j / 2) u + (d · beta_j) x + d · gamma_j` (as the torque rows
//! of eq. 13 with the seed's `A = a/2`). Components are taken in body `j`'s
//! frame with the order `[force xyz; moment xyz]`; "radial" and "bending"
//! use the basis `(e1, e2)` perpendicular to the joint axis given by
//! [`radial_basis`] (fixed in body `j`).
//!
//! - A bound on one component, or on the axial force `a · f`, is one exact
//!   row.
//! - A bound `|(p1, p2)| <= F` on the radial force or the bending moment (a
//!   disc, convex but not polygonal) is replaced by the `K` two-sided rows
//!   `|p · d_k| <= F cos(π / (2K))`, `d_k = (cos θ_k, sin θ_k)`,
//!   `θ_k = k π / K`, `k = 0..K-1`: a regular 2K-gon with inradius
//!   `r = F cos(π/(2K))` and circumradius `F`. So the admitted set contains
//!   the disc of radius `F cos(π/(2K))` and is contained in the disc of
//!   radius `F` (an inner, safe approximation): every motion the rows admit
//!   keeps the norm `<= F`, and at most the relative margin
//!   `1 - cos(π/(2K))` (about `π²/(8K²)`; 0.12 % for K = 16) is given away.

use super::constraints::{ConstraintSet, Limit, RowTag};
use super::rows::{append_rows, RowError};
use crate::robot::reactions::{radial_basis, ReactionCoefficients};
use crate::robot::Chain;
use nalgebra::Vector3;

/// Default number of two-sided rows K of a norm bound: the inner 32-gon
/// gives away at most `1 - cos(π/32) ≈ 0.48 %` of the bound, small beside
/// any bearing rating's uncertainty, for 16 rows per limit and point.
pub const DEFAULT_SIDES: usize = 16;

/// One limit on the reaction wrench of a joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReactionLimit {
    /// `lo <= w_j[component] <= hi`, `component` in `0..6` (fx, fy, fz, nx,
    /// ny, nz in body `j`'s frame); one exact row.
    Component {
        /// The joint.
        joint: usize,
        /// Index into the wrench.
        component: usize,
        /// Lower bound (N or N m, may be -inf).
        lo: f64,
        /// Upper bound (may be +inf).
        hi: f64,
    },
    /// `|a_j · f| <= max`: the axial (thrust) force; one exact row.
    AxialForce {
        /// The joint.
        joint: usize,
        /// N, >= 0.
        max: f64,
    },
    /// `|f - (a_j · f) a_j| <= max`: the radial (bearing) force; K rows.
    RadialForce {
        /// The joint.
        joint: usize,
        /// N, >= 0.
        max: f64,
    },
    /// `|n - (a_j · n) a_j| <= max`: the bending moment about the body's
    /// origin, perpendicular to the axis; K rows.
    BendingMoment {
        /// The joint.
        joint: usize,
        /// N m, >= 0.
        max: f64,
    },
}

impl ReactionLimit {
    /// The joint limited.
    pub fn joint(&self) -> usize {
        match *self {
            ReactionLimit::Component { joint, .. }
            | ReactionLimit::AxialForce { joint, .. }
            | ReactionLimit::RadialForce { joint, .. }
            | ReactionLimit::BendingMoment { joint, .. } => joint,
        }
    }

    /// A short name: `joint_force_component`, `joint_axial_force`,
    /// `joint_radial_force` or `joint_bending_moment`.
    pub fn name(&self) -> &'static str {
        match self {
            ReactionLimit::Component { .. } => "joint_force_component",
            ReactionLimit::AxialForce { .. } => "joint_axial_force",
            ReactionLimit::RadialForce { .. } => "joint_radial_force",
            ReactionLimit::BendingMoment { .. } => "joint_bending_moment",
        }
    }
}

/// The limits of per-joint bounds as the problem file gives them (one value
/// per joint each, `inf` for no bound): radial force, axial force and bending
/// moment. Infinite bounds give no limit (and no rows); a slice shorter than
/// the others simply bounds fewer joints.
pub fn limits_from_bounds(radial_force: &[f64], axial_force: &[f64], bending_moment: &[f64]) -> Vec<ReactionLimit> {
    let mut out = Vec::new();
    let n = radial_force.len().max(axial_force.len()).max(bending_moment.len());
    let get = |v: &[f64], j: usize| v.get(j).copied().filter(|x| !(x.is_infinite() && *x > 0.0));
    for joint in 0..n {
        if let Some(max) = get(radial_force, joint) {
            out.push(ReactionLimit::RadialForce { joint, max });
        }
        if let Some(max) = get(axial_force, joint) {
            out.push(ReactionLimit::AxialForce { joint, max });
        }
        if let Some(max) = get(bending_moment, joint) {
            out.push(ReactionLimit::BendingMoment { joint, max });
        }
    }
    out
}

/// What one appended row is (rows are appended in the order of the limits
/// given, K consecutive rows for a norm bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactionRow {
    /// The limit it comes from (index into the slice given).
    pub limit: usize,
    /// Its direction index `k` (0 for a one-row limit).
    pub direction: usize,
    /// The wrench weights `d` of the row: the row's value is `d · w_j`.
    pub weights: [f64; 6],
}

/// Appends the rows of `limits` to `cs`, tagged
/// `RowTag { joint: Some(j), limit: Limit::JointReaction }` (so their limit
/// names are `joint_reaction_max` / `joint_reaction_min`), and returns what
/// each row is, in order. `sides` is K of the norm bounds (>= 2; see the
/// module docs for the error). `rc` must be on the grid of `cs`; `chain`
/// gives the joint axes.
pub fn reaction_rows(
    cs: &mut ConstraintSet,
    chain: &Chain,
    rc: &ReactionCoefficients,
    limits: &[ReactionLimit],
    sides: usize,
) -> Result<Vec<ReactionRow>, RowError> {
    let n = chain.dof();
    if rc.points() != cs.points() {
        return Err(RowError::Shape {
            what: "reaction coefficients (grid points)",
            expected: cs.points(),
            got: rc.points(),
        });
    }
    if rc.dof != n {
        return Err(RowError::Shape { what: "reaction coefficients (joints)", expected: n, got: rc.dof });
    }
    if sides < 2 {
        return Err(RowError::Param { what: "reaction limit sides", why: format!("must be >= 2, got {sides}") });
    }
    let r = (std::f64::consts::PI / (2.0 * sides as f64)).cos();
    let mut rows: Vec<(usize, ReactionRow, f64, f64)> = Vec::new(); // joint, row, lo, hi
    for (li, l) in limits.iter().enumerate() {
        let j = l.joint();
        if j >= n {
            return Err(RowError::Param { what: l.name(), why: format!("joint {j} does not exist ({n} joints)") });
        }
        let a: Vector3<f64> = chain.joints[j].axis.into_inner();
        let bound = |max: f64| -> Result<f64, RowError> {
            if max.is_nan() || max < 0.0 {
                Err(RowError::Bounds { what: l.name(), joint: j, lo: -max, hi: max })
            } else {
                Ok(max)
            }
        };
        let mut push = |direction: usize, weights: [f64; 6], lo: f64, hi: f64| {
            rows.push((j, ReactionRow { limit: li, direction, weights }, lo, hi));
        };
        match *l {
            ReactionLimit::Component { component, lo, hi, .. } => {
                if component >= 6 {
                    return Err(RowError::Param {
                        what: l.name(),
                        why: format!("component {component} is not in 0..6"),
                    });
                }
                if lo.is_nan() || hi.is_nan() || lo > hi {
                    return Err(RowError::Bounds { what: l.name(), joint: j, lo, hi });
                }
                let mut w = [0.0; 6];
                w[component] = 1.0;
                push(0, w, lo, hi);
            }
            ReactionLimit::AxialForce { max, .. } => {
                let m = bound(max)?;
                push(0, [a.x, a.y, a.z, 0.0, 0.0, 0.0], -m, m);
            }
            ReactionLimit::RadialForce { max, .. } | ReactionLimit::BendingMoment { max, .. } => {
                let m = bound(max)? * r;
                let off = if matches!(l, ReactionLimit::RadialForce { .. }) { 0 } else { 3 };
                let (e1, e2) = radial_basis(&a);
                for k in 0..sides {
                    let th = k as f64 * std::f64::consts::PI / sides as f64;
                    let d = e1 * th.cos() + e2 * th.sin();
                    let mut w = [0.0; 6];
                    w[off..off + 3].copy_from_slice(d.as_slice());
                    push(k, w, -m, m);
                }
            }
        }
    }
    let tags = rows.iter().map(|&(j, ..)| RowTag { joint: Some(j), limit: Limit::JointReaction }).collect();
    append_rows(cs, tags, |i, out| {
        for (o, (j, row, lo, hi)) in out.iter_mut().zip(&rows) {
            let k = i * n + j;
            let dot = |v: &[f64; 6]| row.weights.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            *o = [0.5 * dot(&rc.alpha[k]), dot(&rc.beta[k]), dot(&rc.gamma[k]), *lo, *hi];
        }
    });
    Ok(rows.into_iter().map(|(_, r, ..)| r).collect())
}
