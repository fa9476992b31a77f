//! Joint reaction wrenches: everything a joint transmits, the drive torque
//! and the five constraint components its bearing carries, and their path
//! projection `w_j = alpha_j sdd + beta_j sd^2 + gamma_j` (the joint-level
//! counterpart of the seed's eq. 12, all joint constraints kept as in
//! eqs. 32-34).
//!
//! # What is computed
//!
//! The backward pass of the RNEA (see [`super::dynamics`]) accumulates, for
//! body `j`, the spatial force `f_j = I_j a_j + v_j ×* I_j v_j + Σ_{k>j}
//! jX*k f_k` that the rest of the chain needs to move body `j` and everything
//! beyond it. Since nothing else acts on that subtree (gravity enters as the
//! fictitious base acceleration), `f_j` is exactly the wrench body `j - 1`
//! (the base for `j = 0`) exerts on body `j` through joint `j`: the
//! reaction of joint `j`, gravity included.
//!
//! # Frame, point and order
//!
//! A wrench `w` of joint `j` is a `[f64; 6]`
//!
//! `w = [f_x, f_y, f_z, n_x, n_y, n_z]`
//!
//! - the force `f` (N) the parent (or the base) exerts on body `j`,
//! - the moment `n` (N m) of that action about the origin of body `j`'s frame,
//!
//! both in the coordinates of **body `j`'s frame** at the current `q`: the
//! joint frame ([`super::Joint::origin`] in the parent) moved by the joint.
//! For a revolute joint that frame turns with the child about the joint
//! axis and its origin is the joint origin; for a prismatic joint it is
//! shifted by `q_j` along the axis. The joint axis has the same coordinates
//! `a_j` ([`super::Joint::axis`]) in the joint frame and in body `j`'s frame.
//! This is Pinocchio's `data.f[j]` after `rnea` (its joint frame is the child
//! frame and it stores `[linear; angular]`), so the order above matches it
//! one to one.
//!
//! The driven component is `a_j · n` for a revolute joint and `a_j · f` for a
//! prismatic one, the joint torque (force) of [`super::dynamics::rnea`]; the
//! other five are carried by the joint's structure.
//!
//! # Path projection
//!
//! Along `q(s)` with `qd = q' sd`, `qdd = q' sdd + q'' sd^2`, the RNEA force of
//! every body is linear in `sdd` and `sd^2` (as the torques of eq. 11), so
//! `w_j = alpha_j sdd + beta_j sd^2 + gamma_j` with the three channels of
//! [`super::dynamics::path_coefficients`]: alpha from accelerations `S q'`
//! only, beta from `q''` plus the velocity products of `qd = q'`, gamma from
//! gravity alone. Note `alpha` multiplies `sdd`, not `u = (sd^2)' = 2 sdd`.

use super::batch::path_wrenches_grid;
use super::kinematics::{JointModel, JointState};
use super::spatial::{body_mul_motion, Force, Motion};
use super::{Chain, Inertia, JointKind};
use crate::path::JointSamples;
use nalgebra::{Isometry3, Unit, Vector3};

/// Index of the first force component in a wrench.
pub const FORCE: usize = 0;
/// Index of the first moment component in a wrench.
pub const MOMENT: usize = 3;

/// Bad input to the grid helpers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReactionError {
    /// The samples have another number of joints than the chain.
    #[error("the joint samples have {got} joints, the chain has {expected}")]
    Dof {
        /// The chain's joints.
        expected: usize,
        /// The samples' joints.
        got: usize,
    },
    /// The chain has fewer bodies than joints.
    #[error("the chain has {bodies} bodies for {joints} joints")]
    Bodies {
        /// Joints.
        joints: usize,
        /// Bodies.
        bodies: usize,
    },
    /// The samples' series do not have one row per grid point.
    #[error("the joint samples have {got} rows of {what} for {expected} grid points")]
    Rows {
        /// Which series.
        what: &'static str,
        /// Grid points.
        expected: usize,
        /// Rows found.
        got: usize,
    },
}

/// Scratch space for the reaction recursions (joint models and per-body
/// forces of three channels); allocate once, reuse: the recursions then
/// allocate nothing. It follows changes of the chain it is given (resizes
/// only when the number of joints changes).
#[derive(Clone, Debug)]
pub struct ReactionWorkspace {
    src: Vec<(Isometry3<f64>, Unit<Vector3<f64>>, JointKind)>,
    joints: Vec<JointModel>,
    js: Vec<JointState>,
    f: Vec<[Force; 3]>,
}

impl ReactionWorkspace {
    /// Scratch space for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let mut ws = Self { src: Vec::new(), joints: Vec::new(), js: Vec::new(), f: Vec::new() };
        ws.sync(chain);
        ws
    }

    fn sync(&mut self, chain: &Chain) {
        let n = chain.dof();
        assert!(chain.bodies.len() >= n, "the chain has {} bodies for {n} joints", chain.bodies.len());
        if self.joints.len() != n {
            self.src = chain.joints.iter().map(|j| (j.origin, j.axis, j.kind)).collect();
            self.joints = chain.joints.iter().map(JointModel::new).collect();
            self.js = vec![JointState::default(); n];
            self.f = vec![[Force::zero(); 3]; n];
            return;
        }
        for (i, j) in chain.joints.iter().enumerate() {
            let cached = &mut self.src[i];
            if cached.0 != j.origin || cached.1 != j.axis || cached.2 != j.kind {
                *cached = (j.origin, j.axis, j.kind);
                self.joints[i] = JointModel::new(j);
            }
        }
    }
}

fn check_len(n: usize, len: usize, what: &str) {
    assert!(len >= n, "{what} has {len} entries, the chain has {n} joints");
}

/// `S x`: `[a x; 0]` (revolute) or `[0; a x]` (prismatic).
#[inline(always)]
fn s_times(j: &JointModel, x: f64) -> Motion {
    let k = j.axis * x;
    if j.prismatic {
        Motion { w: Vector3::zeros(), v: k }
    } else {
        Motion { w: k, v: Vector3::zeros() }
    }
}

/// `I a` for a purely linear acceleration `a = [0; g]`.
#[inline(always)]
fn inertia_times_linear(b: &Inertia, g: &Vector3<f64>) -> Force {
    let f = g * b.mass;
    Force { n: b.com.cross(&f), f }
}

#[inline(always)]
fn to_wrench(f: &Force) -> [f64; 6] {
    [f.f.x, f.f.y, f.f.z, f.n.x, f.n.y, f.n.z]
}

/// The reaction wrench of every joint at the state `(q, qd, qdd)`, gravity
/// included, in the order and frames of the module docs:
/// `out[j] = [force; moment about body j's origin]` in body `j`'s frame.
///
/// Panics if a slice is shorter than `chain.dof()` (a programming error).
pub fn joint_wrenches(
    chain: &Chain,
    ws: &mut ReactionWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    out: &mut [[f64; 6]],
) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q.len(), "q");
    check_len(n, qd.len(), "qd");
    check_len(n, qdd.len(), "qdd");
    check_len(n, out.len(), "out");
    let mut v = Motion::zero();
    let mut a = Motion { w: Vector3::zeros(), v: -chain.gravity };
    for i in 0..n {
        let j = &ws.joints[i];
        let js = j.state(q[i]);
        let sq = s_times(j, qd[i]);
        v = j.motion_in(&js, &v) + sq;
        a = j.motion_in(&js, &a) + s_times(j, qdd[i]) + v.cross(&sq);
        let b = &chain.bodies[i];
        ws.f[i][0] = body_mul_motion(b, &a) + v.cross_force(&body_mul_motion(b, &v));
        ws.js[i] = js;
    }
    let mut fc = Force::zero();
    for i in (0..n).rev() {
        let fi = ws.f[i][0] + fc;
        out[i] = to_wrench(&fi);
        fc = ws.joints[i].force_out(&ws.js[i], &fi);
    }
}

/// The path projection of the reaction wrenches at one path point:
/// `w_j = alpha[j] sdd + beta[j] sd^2 + gamma[j]` for the path tangent
/// `dq = q'(s)` and `ddq = q''(s)` at `q = q(s)` (eq. 12 carried to every
/// joint). One forward and one backward sweep with three channels, as
/// [`super::dynamics::path_coefficients`]:
///
/// - alpha: `acc_i = iX(i-1) acc_{i-1} + S_i q'_i`, no velocity, no gravity;
/// - beta: `v_i = iX(i-1) v_{i-1} + S_i q'_i`,
///   `acc_i = iX(i-1) acc_{i-1} + S_i q''_i + v_i × S_i q'_i`, body force
///   `I acc + v ×* I v`, no gravity;
/// - gamma: `acc_{-1} = [0; -g]` carried out, nothing else.
///
/// Panics if a slice is shorter than `chain.dof()` (a programming error).
#[allow(clippy::too_many_arguments)]
pub fn path_reaction_coefficients(
    chain: &Chain,
    ws: &mut ReactionWorkspace,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    alpha: &mut [[f64; 6]],
    beta: &mut [[f64; 6]],
    gamma: &mut [[f64; 6]],
) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q.len(), "q");
    check_len(n, dq.len(), "dq");
    check_len(n, ddq.len(), "ddq");
    check_len(n, alpha.len(), "alpha");
    check_len(n, beta.len(), "beta");
    check_len(n, gamma.len(), "gamma");
    let mut acc_a = Motion::zero();
    let mut v = Motion::zero();
    let mut acc_b = Motion::zero();
    let mut acc_c = -chain.gravity;
    for i in 0..n {
        let j = &ws.joints[i];
        let js = j.state(q[i]);
        let s1 = s_times(j, dq[i]);
        acc_a = j.motion_in(&js, &acc_a) + s1;
        v = j.motion_in(&js, &v) + s1;
        acc_b = j.motion_in(&js, &acc_b) + s_times(j, ddq[i]) + v.cross(&s1);
        acc_c = j.vector_in(&js, &acc_c);
        let b = &chain.bodies[i];
        ws.f[i] = [
            body_mul_motion(b, &acc_a),
            body_mul_motion(b, &acc_b) + v.cross_force(&body_mul_motion(b, &v)),
            inertia_times_linear(b, &acc_c),
        ];
        ws.js[i] = js;
    }
    let (mut fa, mut fb, mut fc) = (Force::zero(), Force::zero(), Force::zero());
    for i in (0..n).rev() {
        let (j, js) = (&ws.joints[i], &ws.js[i]);
        let [f1, f2, f3] = ws.f[i];
        let (f1, f2, f3) = (f1 + fa, f2 + fb, f3 + fc);
        alpha[i] = to_wrench(&f1);
        beta[i] = to_wrench(&f2);
        gamma[i] = to_wrench(&f3);
        fa = j.force_out(js, &f1);
        fb = j.force_out(js, &f2);
        fc = j.force_out(js, &f3);
    }
}

/// The driven component of a wrench of a joint of `kind` with unit `axis`:
/// `a · n` (revolute, N m) or `a · f` (prismatic, N).
pub fn driven_component(kind: JointKind, axis: &Vector3<f64>, w: &[f64; 6]) -> f64 {
    let k = if kind == JointKind::Prismatic { FORCE } else { MOMENT };
    axis.x * w[k] + axis.y * w[k + 1] + axis.z * w[k + 2]
}

/// Two unit vectors `(e1, e2)` that make `(e1, e2, a)` a right-handed
/// orthonormal basis, a fixed function of the unit axis `a`: the radial
/// (bearing) directions of a joint, fixed in body `j`'s frame.
pub fn radial_basis(a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // The coordinate axis least aligned with a, projected off a.
    let abs = a.abs();
    let pick = if abs.x <= abs.y && abs.x <= abs.z {
        Vector3::x()
    } else if abs.y <= abs.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let e1 = (pick - a * a.dot(&pick)).normalize();
    let e2 = a.cross(&e1);
    (e1, e2)
}

/// A wrench split along a joint axis `a` (unit) with the basis of
/// [`radial_basis`]: the bearing loads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BearingLoads {
    /// Force along the axis, N.
    pub axial_force: f64,
    /// Force perpendicular to the axis `(f · e1, f · e2)`, N.
    pub radial_force: [f64; 2],
    /// Moment about the axis, N m (the drive torque of a revolute joint).
    pub axial_moment: f64,
    /// Moment perpendicular to the axis (bending), `(n · e1, n · e2)`, N m.
    pub bending_moment: [f64; 2],
}

impl BearingLoads {
    /// Splits the wrench `w` (module order) along the unit `axis`.
    pub fn of(axis: &Vector3<f64>, w: &[f64; 6]) -> Self {
        let (e1, e2) = radial_basis(axis);
        let f = Vector3::new(w[0], w[1], w[2]);
        let n = Vector3::new(w[3], w[4], w[5]);
        Self {
            axial_force: axis.dot(&f),
            radial_force: [e1.dot(&f), e2.dot(&f)],
            axial_moment: axis.dot(&n),
            bending_moment: [e1.dot(&n), e2.dot(&n)],
        }
    }

    /// `|radial force|`, N.
    pub fn radial_norm(&self) -> f64 {
        self.radial_force[0].hypot(self.radial_force[1])
    }

    /// `|bending moment|`, N m.
    pub fn bending_norm(&self) -> f64 {
        self.bending_moment[0].hypot(self.bending_moment[1])
    }
}

/// The reaction coefficients on a whole grid, stored flat: the wrench
/// coefficients of joint `j` at grid point `i` are entry `i * dof + j`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReactionCoefficients {
    /// Grid, N points.
    pub s: Vec<f64>,
    /// Number of joints n.
    pub dof: usize,
    /// Coefficient of sdd, N x n wrenches.
    pub alpha: Vec<[f64; 6]>,
    /// Coefficient of sd^2, N x n wrenches.
    pub beta: Vec<[f64; 6]>,
    /// Constant (gravity) term, N x n wrenches.
    pub gamma: Vec<[f64; 6]>,
}

impl ReactionCoefficients {
    /// Number of grid points N.
    pub fn points(&self) -> usize {
        self.s.len()
    }

    /// The `n` wrenches of alpha at grid point `i`.
    pub fn alpha_at(&self, i: usize) -> &[[f64; 6]] {
        &self.alpha[i * self.dof..(i + 1) * self.dof]
    }

    /// The `n` wrenches of beta at grid point `i`.
    pub fn beta_at(&self, i: usize) -> &[[f64; 6]] {
        &self.beta[i * self.dof..(i + 1) * self.dof]
    }

    /// The `n` wrenches of gamma at grid point `i`.
    pub fn gamma_at(&self, i: usize) -> &[[f64; 6]] {
        &self.gamma[i * self.dof..(i + 1) * self.dof]
    }

    /// The wrench of joint `j` at grid point `i` moving with `sdd` and
    /// `sd2 = sd^2`.
    pub fn wrench(&self, i: usize, j: usize, sdd: f64, sd2: f64) -> [f64; 6] {
        let k = i * self.dof + j;
        let (a, b, c) = (&self.alpha[k], &self.beta[k], &self.gamma[k]);
        std::array::from_fn(|r| a[r] * sdd + b[r] * sd2 + c[r])
    }

    /// The wrenches along a motion: `sdd[i]` and `sd2[i] = sd^2` at every
    /// grid point (e.g. `solve::motion::Motion::sdd` and `Profile::x`); flat
    /// N x n as the coefficients. `None` if a slice is not N long.
    pub fn along(&self, sdd: &[f64], sd2: &[f64]) -> Option<Vec<[f64; 6]>> {
        let np = self.points();
        if sdd.len() != np || sd2.len() != np {
            return None;
        }
        let mut out = Vec::with_capacity(np * self.dof);
        for i in 0..np {
            for j in 0..self.dof {
                out.push(self.wrench(i, j, sdd[i], sd2[i]));
            }
        }
        Some(out)
    }
}

/// [`path_reaction_coefficients`] at every grid point of `samples`, several
/// points per pass of the same recursion
/// ([`super::batch::path_wrenches_grid`]; no allocation per point).
pub fn reaction_coefficients(chain: &Chain, samples: &JointSamples) -> Result<ReactionCoefficients, ReactionError> {
    let n = chain.dof();
    if chain.bodies.len() < n {
        return Err(ReactionError::Bodies { joints: n, bodies: chain.bodies.len() });
    }
    let np = samples.s.len();
    for (what, series) in [("q", &samples.q), ("dq", &samples.dq), ("ddq", &samples.ddq)] {
        if series.len() != np {
            return Err(ReactionError::Rows { what, expected: np, got: series.len() });
        }
        if series.dof() != n && np > 0 {
            return Err(ReactionError::Dof { expected: n, got: series.dof() });
        }
    }
    let zero = [0.0; 6];
    let mut out = ReactionCoefficients {
        s: samples.s.clone(),
        dof: n,
        alpha: vec![zero; np * n],
        beta: vec![zero; np * n],
        gamma: vec![zero; np * n],
    };
    let (q, dq, ddq) = (samples.q.as_flat(), samples.dq.as_flat(), samples.ddq.as_flat());
    path_wrenches_grid(chain, q, dq, ddq, [&mut out.alpha, &mut out.beta, &mut out.gamma]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radial_basis_is_orthonormal_and_right_handed() {
        for a in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(0.3, -0.5, 0.8).normalize(), -Vector3::z()] {
            let (e1, e2) = radial_basis(&a);
            assert!((e1.norm() - 1.0).abs() < 1e-15 && (e2.norm() - 1.0).abs() < 1e-15);
            assert!(e1.dot(&a).abs() < 1e-15 && e2.dot(&a).abs() < 1e-15 && e1.dot(&e2).abs() < 1e-15);
            assert!((e1.cross(&e2) - a).norm() < 1e-15);
        }
    }

    #[test]
    fn bearing_loads_recompose_the_wrench() {
        let a = Vector3::new(0.2, 0.9, -0.4).normalize();
        let w = [1.0, -2.0, 3.5, 0.4, 7.0, -1.25];
        let l = BearingLoads::of(&a, &w);
        let (e1, e2) = radial_basis(&a);
        let f = a * l.axial_force + e1 * l.radial_force[0] + e2 * l.radial_force[1];
        let n = a * l.axial_moment + e1 * l.bending_moment[0] + e2 * l.bending_moment[1];
        assert!((f - Vector3::new(w[0], w[1], w[2])).norm() < 1e-14);
        assert!((n - Vector3::new(w[3], w[4], w[5])).norm() < 1e-14);
        assert!((driven_component(JointKind::Revolute, &a, &w) - l.axial_moment).abs() < 1e-14);
        assert!((driven_component(JointKind::Prismatic, &a, &w) - l.axial_force).abs() < 1e-14);
    }
}
