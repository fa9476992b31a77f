//! Forward kinematics: body poses, the tip pose, the tip Jacobian and its
//! time derivative.
//!
//! Frames as in [`super`]: `X_world<-i = X_world<-(i-1) * origin_i * motion_i(q_i)`.
//! The joint axis `a_i` is fixed in the joint frame and, because the motion
//! turns about (or slides along) it, has the same coordinates in body `i`'s
//! frame; its world direction is `z_i = R_i a_i` and the body origin `o_i` lies
//! on it (revolute). With the tip point `p_t`, the world-frame Jacobian
//! columns are those of the usual geometric Jacobian:
//!
//! - revolute: `[z_i × (p_t - o_i); z_i]`,
//! - prismatic: `[z_i; 0]`.
//!
//! Their time derivative along `qd` uses `ż_i = ω_i × z_i` (the axis is
//! carried by body `i - 1` and by body `i`, whose angular velocities differ by
//! a multiple of `z_i`).
//!
//! All functions panic if `q` or `qd` is shorter than `chain.dof()` (a
//! programming error, like an index out of bounds); they never allocate
//! except to resize an output matrix of the wrong width.

use super::spatial::{axis_rotation, Force, Motion, SpatialTransform};
use super::{Chain, Joint, JointKind};
use nalgebra::{Isometry3, Matrix3, Matrix6xX, Translation3, UnitQuaternion, Vector3, Vector6};

/// Which coordinate axis a joint axis is, if exactly one (then the joint
/// rotation is a plane rotation of two coordinates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisKind {
    /// `+x`.
    X,
    /// `+y`.
    Y,
    /// `+z`.
    Z,
    /// Any other unit vector.
    General,
}

/// The joint part of a placement at one `q`: `(c, s) = (cos q, sin q)` for a
/// revolute joint, the shift `d = q` for a prismatic one.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct JointState {
    pub c: f64,
    pub s: f64,
    pub d: f64,
}

/// A joint prepared for fast evaluation: the origin as a rotation matrix and
/// a translation, the axis as a plain vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointModel {
    /// Rotation of the joint frame in the parent body frame.
    pub rot_o: Matrix3<f64>,
    /// Whether `rot_o` is exactly the identity (skip the product).
    pub rot_o_identity: bool,
    /// `rot_o` as a signed permutation, if it is one: `(R_o x)_i = sign_i x_{perm_i}`.
    pub rot_o_perm: Option<([usize; 3], [f64; 3])>,
    /// The same for `R_oᵀ`.
    pub rot_o_perm_t: Option<([usize; 3], [f64; 3])>,
    /// Position of the joint frame in the parent body frame.
    pub p_o: Vector3<f64>,
    /// Unit axis (joint frame = body frame coordinates).
    pub axis: Vector3<f64>,
    /// The axis as a coordinate axis, if it is one.
    pub axis_kind: AxisKind,
    /// Prismatic (true) or revolute.
    pub prismatic: bool,
}

impl JointModel {
    pub(crate) fn new(j: &Joint) -> Self {
        let mut rot_o = *j.origin.rotation.to_rotation_matrix().matrix();
        let perm = signed_permutation(&rot_o);
        if let Some((p, sg)) = perm {
            rot_o = Matrix3::zeros();
            for i in 0..3 {
                rot_o[(i, p[i])] = sg[i];
            }
        }
        let perm_t = signed_permutation(&rot_o.transpose());
        let axis = j.axis.into_inner();
        let axis_kind = if axis == Vector3::x() {
            AxisKind::X
        } else if axis == Vector3::y() {
            AxisKind::Y
        } else if axis == Vector3::z() {
            AxisKind::Z
        } else {
            AxisKind::General
        };
        Self {
            rot_o,
            rot_o_identity: rot_o == Matrix3::identity(),
            rot_o_perm: perm,
            rot_o_perm_t: perm_t,
            p_o: j.origin.translation.vector,
            axis,
            axis_kind,
            prismatic: j.kind == JointKind::Prismatic,
        }
    }

    /// Placement of body `i` in body `i - 1` at `q`: `origin * motion(q)`.
    #[inline]
    pub(crate) fn placement(&self, q: f64) -> SpatialTransform {
        if self.prismatic {
            let d = self.axis * q;
            let d = if self.rot_o_identity { d } else { self.rot_o * d };
            SpatialTransform { rot: self.rot_o, trans: self.p_o + d }
        } else {
            let (s, c) = q.sin_cos();
            let r = axis_rotation(&self.axis, c, s);
            let rot = if self.rot_o_identity { r } else { self.rot_o * r };
            SpatialTransform { rot, trans: self.p_o }
        }
    }

    /// The joint state at `q` (one `sin_cos` for a revolute joint).
    #[inline(always)]
    pub(crate) fn state(&self, q: f64) -> JointState {
        if self.prismatic {
            JointState { c: 1.0, s: 0.0, d: q }
        } else {
            let (s, c) = q.sin_cos();
            JointState { c, s, d: 0.0 }
        }
    }

    /// `Rot(axis, q) x` (joint rotation, body to joint coordinates); `s` is
    /// passed negated for the transpose. Rodrigues in general,
    /// `c x + s (a × x) + (1 - c) (a · x) a`; a plane rotation for a
    /// coordinate axis.
    #[inline(always)]
    fn rot(&self, c: f64, s: f64, x: &Vector3<f64>) -> Vector3<f64> {
        match self.axis_kind {
            AxisKind::Z => Vector3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z),
            AxisKind::X => Vector3::new(x.x, c * x.y - s * x.z, s * x.y + c * x.z),
            AxisKind::Y => Vector3::new(c * x.x + s * x.z, x.y, c * x.z - s * x.x),
            AxisKind::General => {
                let a = &self.axis;
                x * c + a.cross(x) * s + a * ((1.0 - c) * a.dot(x))
            }
        }
    }

    /// Parent to joint coordinates of a free vector: `R_oᵀ x`.
    #[inline(always)]
    fn origin_rot_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        if self.rot_o_identity {
            *x
        } else if let Some((p, s)) = &self.rot_o_perm_t {
            Vector3::new(s[0] * x[p[0]], s[1] * x[p[1]], s[2] * x[p[2]])
        } else {
            self.rot_o.tr_mul(x)
        }
    }

    /// Joint to parent coordinates of a free vector: `R_o x`.
    #[inline(always)]
    fn origin_rot(&self, x: &Vector3<f64>) -> Vector3<f64> {
        if self.rot_o_identity {
            *x
        } else if let Some((p, s)) = &self.rot_o_perm {
            Vector3::new(s[0] * x[p[0]], s[1] * x[p[1]], s[2] * x[p[2]])
        } else {
            self.rot_o * x
        }
    }

    /// A free vector (gravity, an angular velocity) from body `i - 1` to body
    /// `i` coordinates: `Rot(a, q)ᵀ R_oᵀ x`.
    #[inline(always)]
    pub(crate) fn vector_in(&self, js: &JointState, x: &Vector3<f64>) -> Vector3<f64> {
        let y = self.origin_rot_t(x);
        if self.prismatic {
            y
        } else {
            self.rot(js.c, -js.s, &y)
        }
    }

    /// A motion from body `i - 1` to body `i` coordinates (Featherstone's
    /// `iX(i-1) m`), in two steps: to the joint frame
    /// (`w_j = R_oᵀ w`, `v_j = R_oᵀ (v - p_o × w)`), then through the joint:
    /// revolute `Rot(a, q)ᵀ` on both parts, prismatic `v_b = v_j - (a q) × w_j`.
    #[inline(always)]
    pub(crate) fn motion_in(&self, js: &JointState, m: &Motion) -> Motion {
        let w = self.origin_rot_t(&m.w);
        let v = self.origin_rot_t(&(m.v - self.p_o.cross(&m.w)));
        if self.prismatic {
            Motion { w, v: v - (self.axis * js.d).cross(&w) }
        } else {
            Motion { w: self.rot(js.c, -js.s, &w), v: self.rot(js.c, -js.s, &v) }
        }
    }

    /// A force from body `i` to body `i - 1` coordinates (`(i-1)X*i f`): through
    /// the joint (revolute `Rot(a, q)` on both parts, prismatic
    /// `n_j = n + (a q) × f`), then `f_p = R_o f_j`, `n_p = R_o n_j + p_o × f_p`.
    #[inline(always)]
    pub(crate) fn force_out(&self, js: &JointState, f: &Force) -> Force {
        let (n, fl) = if self.prismatic {
            (f.n + (self.axis * js.d).cross(&f.f), f.f)
        } else {
            (self.rot(js.c, js.s, &f.n), self.rot(js.c, js.s, &f.f))
        };
        let fp = self.origin_rot(&fl);
        Force { n: self.origin_rot(&n) + self.p_o.cross(&fp), f: fp }
    }
}

/// Entries of a joint-origin rotation within this of 0 or ±1 are taken as
/// exact, so that the rotation becomes a signed permutation and the
/// transforms skip their products. Rotations by multiples of π/2 (URDF `rpy`,
/// DH twists) miss exact 0 and ±1 only by rounding (~1e-16); snapping them
/// changes results by at most this relative amount.
pub(crate) const PERMUTATION_SNAP: f64 = 1e-12;

/// `r` as a signed permutation `(r x)_i = sign_i x_{perm_i}`, if every entry is
/// within [`PERMUTATION_SNAP`] of 0 or ±1 with one ±1 per row and column.
fn signed_permutation(r: &Matrix3<f64>) -> Option<([usize; 3], [f64; 3])> {
    let mut perm = [0usize; 3];
    let mut sign = [0.0; 3];
    let mut used = [false; 3];
    for i in 0..3 {
        let mut found = false;
        for k in 0..3 {
            let e = r[(i, k)];
            if (e.abs() - 1.0).abs() <= PERMUTATION_SNAP {
                if found || used[k] {
                    return None;
                }
                found = true;
                used[k] = true;
                perm[i] = k;
                sign[i] = e.signum();
            } else if e.abs() > PERMUTATION_SNAP {
                return None;
            }
        }
        if !found {
            return None;
        }
    }
    Some((perm, sign))
}

fn check_len(chain: &Chain, v: &[f64], what: &str) {
    assert!(v.len() >= chain.dof(), "{what} has {} entries, the chain has {} joints", v.len(), chain.dof());
}

/// World pose of every body frame at `q` (`out.len() == chain.dof()`).
///
/// Panics if `q` or `out` is shorter than `chain.dof()`.
pub fn body_poses(chain: &Chain, q: &[f64], out: &mut [Isometry3<f64>]) {
    check_len(chain, q, "q");
    assert!(out.len() >= chain.dof(), "out has {} entries, the chain has {} joints", out.len(), chain.dof());
    let mut x = Isometry3::identity();
    for (i, j) in chain.joints.iter().enumerate() {
        let motion = match j.kind {
            JointKind::Revolute => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&j.axis, q[i]))
            }
            JointKind::Prismatic => {
                Isometry3::from_parts(Translation3::from(j.axis.into_inner() * q[i]), UnitQuaternion::identity())
            }
        };
        x = x * j.origin * motion;
        out[i] = x;
    }
}

/// The joint models of a chain, prepared once: what the kinematics below
/// would otherwise rebuild from each joint's quaternion at every call (a
/// solver that evaluates them many times keeps one of these).
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicModel {
    joints: Vec<JointModel>,
}

impl KinematicModel {
    /// The prepared joints of `chain`.
    pub fn new(chain: &Chain) -> Self {
        Self { joints: chain.joints.iter().map(JointModel::new).collect() }
    }

    /// Whether this was prepared for a chain with `chain`'s joint count
    /// (the functions below panic otherwise).
    fn check(&self, chain: &Chain) {
        assert_eq!(self.joints.len(), chain.dof(), "KinematicModel made for another chain");
    }
}

/// Joint models on demand: from a prepared [`KinematicModel`], or built from
/// the chain's joints on the fly (no allocation).
#[derive(Clone, Copy)]
enum Models<'a> {
    Prepared(&'a [JointModel]),
    OnTheFly(&'a Chain),
}

impl Models<'_> {
    #[inline(always)]
    fn get(&self, i: usize) -> JointModel {
        match self {
            Models::Prepared(m) => m[i],
            Models::OnTheFly(c) => JointModel::new(&c.joints[i]),
        }
    }
}

/// World placement of the last body (identity for an empty chain), by
/// rotation matrices.
fn last_body(chain: &Chain, models: Models, q: &[f64]) -> SpatialTransform {
    let mut x = SpatialTransform::identity();
    for i in 0..chain.dof() {
        x = x.compose(&models.get(i).placement(q[i]));
    }
    x
}

/// World pose of the tip frame at `q`.
///
/// Panics if `q` is shorter than `chain.dof()`.
pub fn tip_pose(chain: &Chain, q: &[f64]) -> Isometry3<f64> {
    tip_pose_impl(chain, Models::OnTheFly(chain), q)
}

/// As [`tip_pose`], with the joints prepared in `model` (made for `chain`).
pub fn tip_pose_with(chain: &Chain, model: &KinematicModel, q: &[f64]) -> Isometry3<f64> {
    model.check(chain);
    tip_pose_impl(chain, Models::Prepared(&model.joints), q)
}

fn tip_pose_impl(chain: &Chain, models: Models, q: &[f64]) -> Isometry3<f64> {
    check_len(chain, q, "q");
    let x = last_body(chain, models, q).compose(&SpatialTransform::from_isometry(&chain.tip));
    x.to_isometry()
}

/// Tip Jacobian in the world frame, `6 x n`: rows 0-2 the linear velocity of
/// the tip point, rows 3-5 the angular velocity, `[v; w] = J(q) qd`.
///
/// `j` is resized if it does not have `n` columns. Panics if `q` is shorter
/// than `chain.dof()`.
pub fn tip_jacobian(chain: &Chain, q: &[f64], j: &mut Matrix6xX<f64>) {
    tip_jacobian_impl(chain, Models::OnTheFly(chain), q, j)
}

/// As [`tip_jacobian`], with the joints prepared in `model` (made for `chain`).
pub fn tip_jacobian_with(chain: &Chain, model: &KinematicModel, q: &[f64], j: &mut Matrix6xX<f64>) {
    model.check(chain);
    tip_jacobian_impl(chain, Models::Prepared(&model.joints), q, j)
}

fn tip_jacobian_impl(chain: &Chain, models: Models, q: &[f64], j: &mut Matrix6xX<f64>) {
    check_len(chain, q, "q");
    let n = chain.dof();
    if j.ncols() != n {
        *j = Matrix6xX::zeros(n);
    }
    // First pass: world axes z_i (rows 3-5) and origins o_i (rows 0-2).
    let mut x = SpatialTransform::identity();
    for i in 0..n {
        let jm = models.get(i);
        x = x.compose(&jm.placement(q[i]));
        let z = x.rot * jm.axis;
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&x.trans);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    let pt = x.transform_point(&chain.tip.translation.vector);
    // Second pass: the columns.
    for (i, jt) in chain.joints.iter().enumerate() {
        let o: Vector3<f64> = j.fixed_view::<3, 1>(0, i).into_owned();
        let z: Vector3<f64> = j.fixed_view::<3, 1>(3, i).into_owned();
        match jt.kind {
            JointKind::Revolute => {
                j.fixed_view_mut::<3, 1>(0, i).copy_from(&z.cross(&(pt - o)));
            }
            JointKind::Prismatic => {
                j.fixed_view_mut::<3, 1>(0, i).copy_from(&z);
                j.fixed_view_mut::<3, 1>(3, i).fill(0.0);
            }
        }
    }
}

/// State of one body in the world frame for the velocity recursions.
struct BodyVel {
    /// Origin of the body frame.
    o: Vector3<f64>,
    /// Joint axis, world.
    z: Vector3<f64>,
    /// Angular velocity of the body.
    w: Vector3<f64>,
    /// Velocity of the body origin.
    vo: Vector3<f64>,
}

/// Runs the world-frame velocity recursion, calling `f(i, body_i)` for each
/// body; returns the last body's placement and state (identity / zero for an
/// empty chain).
///
/// `ω_i = ω_{i-1} + z_i qd_i` (revolute), `ȯ_i = ȯ_{i-1} + ω_{i-1} × (o_i - o_{i-1})`
/// `(+ z_i qd_i` prismatic`)`.
fn velocity_pass(
    chain: &Chain,
    q: &[f64],
    qd: &[f64],
    mut f: impl FnMut(usize, &BodyVel),
) -> (SpatialTransform, Vector3<f64>, Vector3<f64>) {
    let mut x = SpatialTransform::identity();
    let mut w = Vector3::zeros();
    let mut vo = Vector3::zeros();
    for (i, jt) in chain.joints.iter().enumerate() {
        let jm = JointModel::new(jt);
        let o_prev = x.trans;
        x = x.compose(&jm.placement(q[i]));
        let z = x.rot * jm.axis;
        vo += w.cross(&(x.trans - o_prev));
        if jm.prismatic {
            vo += z * qd[i];
        } else {
            w += z * qd[i];
        }
        f(i, &BodyVel { o: x.trans, z, w, vo });
    }
    (x, w, vo)
}

/// `Jdot(q, qd)`: the time derivative of the tip Jacobian along `qd`, world
/// frame, same layout as [`tip_jacobian`]. Column `i`, with `ż_i = ω_i × z_i`,
/// tip velocity `ṗ_t` and body-origin velocity `ȯ_i`:
///
/// - revolute: `[ż_i × (p_t - o_i) + z_i × (ṗ_t - ȯ_i); ż_i]`,
/// - prismatic: `[ż_i; 0]`.
///
/// `jd` is resized if it does not have `n` columns. Panics if `q` or `qd` is
/// shorter than `chain.dof()`.
pub fn tip_jacobian_dot(chain: &Chain, q: &[f64], qd: &[f64], jd: &mut Matrix6xX<f64>) {
    check_len(chain, q, "q");
    check_len(chain, qd, "qd");
    let n = chain.dof();
    if jd.ncols() != n {
        *jd = Matrix6xX::zeros(n);
    }
    let (x, w, vo) = velocity_pass(chain, q, qd, |_, _| {});
    let r = x.rot * chain.tip.translation.vector;
    let pt = x.trans + r;
    let vt = vo + w.cross(&r);
    velocity_pass(chain, q, qd, |i, b| {
        let zd = b.w.cross(&b.z);
        if chain.joints[i].kind == JointKind::Prismatic {
            jd.fixed_view_mut::<3, 1>(0, i).copy_from(&zd);
            jd.fixed_view_mut::<3, 1>(3, i).fill(0.0);
        } else {
            let lin = zd.cross(&(pt - b.o)) + b.z.cross(&(vt - b.vo));
            jd.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jd.fixed_view_mut::<3, 1>(3, i).copy_from(&zd);
        }
    });
}

/// `Jdot(q, qd) qd`: the tip's acceleration (linear: of the tip point; angular)
/// when `qdd = 0`, world frame, so that `[a; alpha] = J qdd + Jdot qd`.
///
/// One pass of the classical-acceleration recursion with `qdd = 0`
/// (`d_i = o_i - o_{i-1}`):
/// - revolute: `α_i = α_{i-1} + ω_{i-1} × z_i qd_i`,
///   `a_i = a_{i-1} + α_{i-1} × d_i + ω_{i-1} × (ω_{i-1} × d_i)`;
/// - prismatic: `α_i = α_{i-1}`, and `a_i` gains the Coriolis term
///   `2 ω_{i-1} × z_i qd_i`;
/// - tip at `r = p_t - o_n`: `a_t = a_n + α_n × r + ω_n × (ω_n × r)`.
///
/// Panics if `q` or `qd` is shorter than `chain.dof()`.
pub fn tip_jacobian_dot_qd(chain: &Chain, q: &[f64], qd: &[f64]) -> Vector6<f64> {
    tip_jacobian_dot_qd_impl(chain, Models::OnTheFly(chain), q, qd)
}

/// As [`tip_jacobian_dot_qd`], with the joints prepared in `model` (made for
/// `chain`).
pub fn tip_jacobian_dot_qd_with(chain: &Chain, model: &KinematicModel, q: &[f64], qd: &[f64]) -> Vector6<f64> {
    model.check(chain);
    tip_jacobian_dot_qd_impl(chain, Models::Prepared(&model.joints), q, qd)
}

fn tip_jacobian_dot_qd_impl(chain: &Chain, models: Models, q: &[f64], qd: &[f64]) -> Vector6<f64> {
    check_len(chain, q, "q");
    check_len(chain, qd, "qd");
    let mut x = SpatialTransform::identity();
    let mut w = Vector3::zeros();
    let mut alpha = Vector3::zeros();
    let mut acc = Vector3::zeros();
    for i in 0..chain.dof() {
        let jm = models.get(i);
        let o_prev = x.trans;
        x = x.compose(&jm.placement(q[i]));
        let z = x.rot * jm.axis;
        let d = x.trans - o_prev;
        acc += alpha.cross(&d) + w.cross(&w.cross(&d));
        if jm.prismatic {
            acc += w.cross(&z) * (2.0 * qd[i]);
        } else {
            let zq = z * qd[i];
            alpha += w.cross(&zq);
            w += zq;
        }
    }
    let r = x.rot * chain.tip.translation.vector;
    let at = acc + alpha.cross(&r) + w.cross(&w.cross(&r));
    Vector6::new(at.x, at.y, at.z, alpha.x, alpha.y, alpha.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn quarter_turns_are_signed_permutations_and_others_are_not() {
        let h = std::f64::consts::FRAC_PI_2;
        for (r, p, y) in [(h, 0.0, 0.0), (0.0, -h, 2.0 * h), (h, h, -h), (0.0, 0.0, 0.0)] {
            let m = *Rotation3::from_euler_angles(r, p, y).matrix();
            let (perm, sign) = signed_permutation(&m).expect("a quarter-turn rotation");
            let x = Vector3::new(0.3, -1.7, 2.9);
            let y = Vector3::new(sign[0] * x[perm[0]], sign[1] * x[perm[1]], sign[2] * x[perm[2]]);
            assert!((y - m * x).norm() < 1e-15);
        }
        let m = *Rotation3::from_euler_angles(0.1, 0.0, 0.0).matrix();
        assert!(signed_permutation(&m).is_none());
        assert!(signed_permutation(&Matrix3::from_diagonal_element(1.0 + 1e-9)).is_none());
        assert!(signed_permutation(&Matrix3::from_element(1.0)).is_none());
    }
}
