//! Spatial (6D) vector algebra after Featherstone, *Rigid Body Dynamics
//! Algorithms* (2008), ch. 2, with Pinocchio's names for the operations.
//!
//! All types are fixed-size (nalgebra `Vector3` / `Matrix3`) and `Copy`; no
//! operation allocates.
//!
//! Conventions:
//! - A motion vector (twist, spatial velocity or acceleration) is
//!   `m = [w; v]`: angular part `w`, linear part `v` of the body point at the
//!   frame origin (Featherstone's order; Pinocchio stores `[v; w]`).
//! - A force vector (wrench) is `f = [n; f]`: moment `n` about the frame
//!   origin, force `f`.
//! - A [`SpatialTransform`] is the placement `aMb` of a frame `b` in a frame
//!   `a`: `x_a = R x_b + p`. It maps coordinates of `b` into coordinates of
//!   `a` (Pinocchio's `act`); the inverse map is `act_inv`.
//! - A [`SpatialInertia`] is kept in Featherstone's compact form (eq. 2.63)
//!   `I = [Ī, h×; h×ᵀ, m 1]` with mass `m`, first moment `h = m c` and the
//!   rotational inertia `Ī = I_c - m c× c×` about the frame origin. It is
//!   linear in these three, so composite inertias are plain sums.
//!
//! `x×` is the 3x3 cross-product matrix of `x`.

use super::Inertia;
use nalgebra::{Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6};

/// A motion vector `[w; v]` (Featherstone eq. 2.3 ordering).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part.
    pub w: Vector3<f64>,
    /// Linear part: the velocity (or acceleration) of the body point at the
    /// frame origin.
    pub v: Vector3<f64>,
}

/// A force vector `[n; f]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin.
    pub n: Vector3<f64>,
    /// Linear force.
    pub f: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self { w: Vector3::zeros(), v: Vector3::zeros() }
    }

    /// From angular and linear parts.
    #[inline]
    pub fn new(w: Vector3<f64>, v: Vector3<f64>) -> Self {
        Self { w, v }
    }

    /// As a 6-vector `[w; v]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }

    /// Motion cross motion, `crm(self) m` (Featherstone eq. 2.31):
    /// `[w; v] × [w2; v2] = [w × w2; w × v2 + v × w2]`.
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion { w: self.w.cross(&m.w), v: self.w.cross(&m.v) + self.v.cross(&m.w) }
    }

    /// Motion cross force, `crf(self) f = -crm(self)ᵀ f` (eq. 2.32):
    /// `[w; v] ×* [n; f] = [w × n + v × f; w × f]`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { n: self.w.cross(&f.n) + self.v.cross(&f.f), f: self.w.cross(&f.f) }
    }

    /// The power pairing `m · f = w · n + v · f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    /// `crm(self)` as a 6x6 matrix `[w×, 0; v×, w×]`.
    pub fn crm_matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        let w = self.w.cross_matrix();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&self.v.cross_matrix());
        out
    }

    /// `crf(self) = -crm(self)ᵀ` as a 6x6 matrix `[w×, v×; 0, w×]`.
    pub fn crf_matrix(&self) -> Matrix6<f64> {
        -self.crm_matrix().transpose()
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
}

impl std::ops::Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion { w: self.w - o.w, v: self.v - o.v }
    }
}

impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion { w: self.w * s, v: self.v * s }
    }
}

impl Force {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self { n: Vector3::zeros(), f: Vector3::zeros() }
    }

    /// From moment and linear parts.
    #[inline]
    pub fn new(n: Vector3<f64>, f: Vector3<f64>) -> Self {
        Self { n, f }
    }

    /// As a 6-vector `[n; f]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z)
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force { n: self.n - o.n, f: self.f - o.f }
    }
}

/// The placement `aMb` of frame `b` in frame `a`: `x_a = rot x_b + trans`
/// (rotation matrix `R` whose columns are `b`'s axes in `a`, origin of `b`
/// at `p` in `a`).
///
/// As a Plücker transform it is Featherstone's `aXb = [R, 0; p× R, R]` for
/// motions and `aXb* = [R, p× R; 0, R]` for forces (eqs. 2.24-2.28 with
/// `E = Rᵀ`, `r = p`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialTransform {
    /// `R`: coordinates of `b` to coordinates of `a`.
    pub rot: Matrix3<f64>,
    /// `p`: origin of `b` in `a`.
    pub trans: Vector3<f64>,
}

impl Default for SpatialTransform {
    fn default() -> Self {
        Self::identity()
    }
}

impl SpatialTransform {
    /// The identity placement.
    #[inline]
    pub fn identity() -> Self {
        Self { rot: Matrix3::identity(), trans: Vector3::zeros() }
    }

    /// From an isometry (the same placement).
    #[inline]
    pub fn from_isometry(x: &Isometry3<f64>) -> Self {
        Self { rot: *x.rotation.to_rotation_matrix().matrix(), trans: x.translation.vector }
    }

    /// As an isometry (the rotation re-orthonormalised into a quaternion).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let r = Rotation3::from_matrix_unchecked(self.rot);
        Isometry3::from_parts(Translation3::from(self.trans), UnitQuaternion::from_rotation_matrix(&r))
    }

    /// Composition `aMc = aMb * bMc`: `R = R1 R2`, `p = p1 + R1 p2`.
    #[inline]
    pub fn compose(&self, other: &SpatialTransform) -> SpatialTransform {
        SpatialTransform { rot: self.rot * other.rot, trans: self.trans + self.rot * other.trans }
    }

    /// The inverse `bMa`: `Rᵀ`, `-Rᵀ p`.
    #[inline]
    pub fn inverse(&self) -> SpatialTransform {
        let rt = self.rot.transpose();
        SpatialTransform { rot: rt, trans: -(rt * self.trans) }
    }

    /// A point of `b` in `a`: `R x + p`.
    #[inline]
    pub fn transform_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rot * x + self.trans
    }

    /// A motion given in `b`, in `a` coordinates (`aXb m`):
    /// `w_a = R w`, `v_a = R v + p × w_a`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rot * m.w;
        Motion { w, v: self.rot * m.v + self.trans.cross(&w) }
    }

    /// A motion given in `a`, in `b` coordinates (`bXa m`):
    /// `w_b = Rᵀ w`, `v_b = Rᵀ (v - p × w)`.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion { w: self.rot.tr_mul(&m.w), v: self.rot.tr_mul(&(m.v - self.trans.cross(&m.w))) }
    }

    /// A force given in `b`, in `a` coordinates (`aXb* f`):
    /// `f_a = R f`, `n_a = R n + p × f_a`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let fa = self.rot * f.f;
        Force { n: self.rot * f.n + self.trans.cross(&fa), f: fa }
    }

    /// A force given in `a`, in `b` coordinates (`bXa* f`):
    /// `f_b = Rᵀ f`, `n_b = Rᵀ (n - p × f)`.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force { n: self.rot.tr_mul(&(f.n - self.trans.cross(&f.f))), f: self.rot.tr_mul(&f.f) }
    }

    /// A spatial inertia given in `b`, in `a` coordinates
    /// (`aXb* I bXa`, Featherstone eq. 2.66 in compact form):
    /// `h_r = R h`, `Ī_r = R Ī Rᵀ`, then the shift of origin by `p`:
    /// `h_a = h_r + m p`,
    /// `Ī_a = Ī_r + 2 (h_r · p) 1 - h_r pᵀ - p h_rᵀ + m (|p|² 1 - p pᵀ)`.
    #[inline]
    pub fn act_inertia(&self, i: &SpatialInertia) -> SpatialInertia {
        let hr = self.rot * i.h;
        let ir = self.rot * i.i_o * self.rot.transpose();
        let p = &self.trans;
        let hp = hr * p.transpose();
        let diag = 2.0 * hr.dot(p) + i.mass * p.dot(p);
        let mut ia = ir - hp - hp.transpose() - (p * p.transpose()) * i.mass;
        ia[(0, 0)] += diag;
        ia[(1, 1)] += diag;
        ia[(2, 2)] += diag;
        SpatialInertia { mass: i.mass, h: hr + p * i.mass, i_o: ia }
    }

    /// `aXb` as a 6x6 motion transform `[R, 0; p× R, R]`.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(self.trans.cross_matrix() * self.rot));
        out
    }
}

/// A rigid body's spatial inertia about a frame origin in compact form
/// (Featherstone eq. 2.63): `I = [Ī, h×; h×ᵀ, m 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    /// Mass `m`, kg.
    pub mass: f64,
    /// First moment of mass `h = m c` about the origin, kg m.
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin,
    /// `Ī = I_c + m (|c|² 1 - c cᵀ)`, kg m^2.
    pub i_o: Matrix3<f64>,
}

impl Default for SpatialInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl From<&Inertia> for SpatialInertia {
    fn from(b: &Inertia) -> Self {
        SpatialInertia::from_inertia(b)
    }
}

impl SpatialInertia {
    /// No mass.
    #[inline]
    pub fn zero() -> Self {
        Self { mass: 0.0, h: Vector3::zeros(), i_o: Matrix3::zeros() }
    }

    /// From mass, centre of mass and inertia about the centre of mass
    /// (parallel-axis theorem, eq. 2.63).
    #[inline]
    pub fn from_inertia(b: &Inertia) -> Self {
        let c = &b.com;
        let mut i_o = b.inertia_com - (c * c.transpose()) * b.mass;
        let d = b.mass * c.dot(c);
        i_o[(0, 0)] += d;
        i_o[(1, 1)] += d;
        i_o[(2, 2)] += d;
        Self { mass: b.mass, h: c * b.mass, i_o }
    }

    /// `I m`, the momentum of a body moving with `m` (eq. 2.63 applied):
    /// `n = Ī w + h × v`, `f = m v - h × w`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force { n: self.i_o * m.w + self.h.cross(&m.v), f: m.v * self.mass - self.h.cross(&m.w) }
    }

    /// The sum of two inertias about the same origin (composite body).
    #[inline]
    pub fn add(&self, o: &SpatialInertia) -> SpatialInertia {
        SpatialInertia { mass: self.mass + o.mass, h: self.h + o.h, i_o: self.i_o + o.i_o }
    }

    /// As a 6x6 matrix `[Ī, h×; h×ᵀ, m 1]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        let hx = self.h.cross_matrix();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.i_o);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        out
    }
}

/// `I m` for a body given by mass `m`, centre of mass `c` and inertia `I_c`
/// about it (Pinocchio's form, no conversion to [`SpatialInertia`]):
/// `f = m (v - c × w)` (linear momentum), `n = I_c w + c × f`.
#[inline]
pub fn body_mul_motion(b: &Inertia, m: &Motion) -> Force {
    let f = (m.v - b.com.cross(&m.w)) * b.mass;
    Force { n: b.inertia_com * m.w + b.com.cross(&f), f }
}

/// Rotation matrix about the unit axis `a` by the angle with cosine `c` and
/// sine `s` (Rodrigues): `R = c 1 + s a× + (1 - c) a aᵀ`.
#[inline]
pub fn axis_rotation(a: &Vector3<f64>, c: f64, s: f64) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    Matrix3::new(
        tx * x + c,
        tx * y - sz,
        tx * z + sy,
        tx * y + sz,
        ty * y + c,
        ty * z - sx,
        tx * z - sy,
        ty * z + sx,
        tz * z + c,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tf() -> SpatialTransform {
        let r = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
        SpatialTransform { rot: *r.matrix(), trans: Vector3::new(0.4, -0.7, 1.3) }
    }

    fn body() -> Inertia {
        Inertia {
            mass: 2.5,
            com: Vector3::new(0.1, -0.2, 0.35),
            inertia_com: Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
        }
    }

    #[test]
    fn transforms_match_their_6x6_matrices_and_duality() {
        let x = tf();
        let m = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.5, 0.2, 0.9));
        let f = Force::new(Vector3::new(1.0, 0.4, -0.3), Vector3::new(2.0, -3.0, 0.5));
        let xm = x.motion_matrix();
        assert!((x.act_motion(&m).to_vector() - xm * m.to_vector()).norm() < 1e-12);
        assert!((x.act_inv_motion(&x.act_motion(&m)).to_vector() - m.to_vector()).norm() < 1e-12);
        // aXb* = aXb^-T, so the power is invariant: (aXb m)·(aXb* f) = m·f.
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-12);
        let xf = xm.try_inverse().unwrap().transpose();
        assert!((x.act_force(&f).to_vector() - xf * f.to_vector()).norm() < 1e-12);
        assert!((x.act_inv_force(&x.act_force(&f)).to_vector() - f.to_vector()).norm() < 1e-12);
        let xi = x.inverse();
        assert!((xi.act_motion(&m).to_vector() - x.act_inv_motion(&m).to_vector()).norm() < 1e-12);
        let c = x.compose(&xi);
        assert!((c.rot - Matrix3::identity()).norm() < 1e-12 && c.trans.norm() < 1e-12);
    }

    #[test]
    fn cross_products_match_matrices_and_crf_is_minus_crm_transpose() {
        let a = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.5, 0.2, 0.9));
        let b = Motion::new(Vector3::new(1.3, 0.1, -0.2), Vector3::new(0.4, 0.8, -1.9));
        let f = Force::new(Vector3::new(1.0, 0.4, -0.3), Vector3::new(2.0, -3.0, 0.5));
        assert!((a.cross(&b).to_vector() - a.crm_matrix() * b.to_vector()).norm() < 1e-12);
        assert!((a.cross_force(&f).to_vector() - a.crf_matrix() * f.to_vector()).norm() < 1e-12);
        // (a × b)·f = -b·(a ×* f)
        assert!((a.cross(&b).dot(&f) + b.dot(&a.cross_force(&f))).abs() < 1e-12);
    }

    #[test]
    fn inertia_transform_matches_congruence_and_merged() {
        let x = tf();
        let b = body();
        let i = SpatialInertia::from_inertia(&b);
        let ia = x.act_inertia(&i);
        let xm = x.motion_matrix();
        let xinv = xm.try_inverse().unwrap();
        // aXb* I bXa = aXb^-T I aXb^-1
        let expect = xinv.transpose() * i.matrix() * xinv;
        assert!((ia.matrix() - expect).norm() < 1e-12);
        // The same as moving the body with Inertia::transformed.
        let moved = SpatialInertia::from_inertia(&b.transformed(&x.to_isometry()));
        assert!((moved.matrix() - ia.matrix()).norm() < 1e-12);
        // Sum of two bodies equals Inertia::merged.
        let b2 = Inertia { mass: 1.2, com: Vector3::new(-0.3, 0.5, 0.0), inertia_com: Matrix3::identity() * 0.05 };
        let sum = i.add(&SpatialInertia::from_inertia(&b2));
        assert!((sum.matrix() - SpatialInertia::from_inertia(&b.merged(&b2)).matrix()).norm() < 1e-12);
        let m = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.5, 0.2, 0.9));
        assert!((i.mul_motion(&m).to_vector() - i.matrix() * m.to_vector()).norm() < 1e-12);
        assert!((body_mul_motion(&b, &m).to_vector() - i.matrix() * m.to_vector()).norm() < 1e-12);
    }

    #[test]
    fn axis_rotation_matches_nalgebra() {
        let a = Vector3::new(0.2, -0.5, 0.8).normalize();
        let (s, c) = 0.77f64.sin_cos();
        let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(a), 0.77);
        assert!((axis_rotation(&a, c, s) - r.matrix()).norm() < 1e-14);
    }
}
