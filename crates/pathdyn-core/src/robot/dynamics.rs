//! Rigid-body dynamics named as in Featherstone's *Rigid Body Dynamics
//! Algorithms* (2008) and Pinocchio: inverse dynamics by RNEA, the joint-space
//! mass matrix by CRBA, the gravity and Coriolis vectors, forward dynamics,
//! and the fused path projection [`path_coefficients`].
//!
//! Equation of motion: `tau = M(q) qdd + C(q, qd) qd + g(q)` (the seed's
//! eq. 9 in joint coordinates).
//!
//! # Structure (Featherstone Table 5.1, serial chain, parent of `i` is `i-1`)
//!
//! Everything is computed in body coordinates. For body `i`, `X_i` is the
//! placement of body `i` in body `i-1` at `q_i` (joint origin times joint
//! motion), `S_i` the joint's motion subspace in body `i` — the unit axis
//! `[a_i; 0]` (revolute) or `[0; a_i]` (prismatic), constant in body `i` —
//! and `I_i` the body's spatial inertia.
//!
//! Forward pass, base to tip (velocities and accelerations), with
//! `v_{-1} = 0` and `a_{-1} = [0; -g]` (the fictitious upward acceleration
//! that puts gravity in):
//!
//! ```text
//! v_i = iX(i-1) v_{i-1} + S_i qd_i
//! a_i = iX(i-1) a_{i-1} + S_i qdd_i + v_i × S_i qd_i
//! f_i = I_i a_i + v_i ×* I_i v_i
//! ```
//!
//! Backward pass, tip to base (forces):
//!
//! ```text
//! tau_i = S_iᵀ f_i
//! f_{i-1} += (i-1)X*i f_i
//! ```
//!
//! CRBA (Table 6.2) uses the same transforms: composite inertias
//! `Ic_{i-1} += (i-1)X*i Ic_i (i)X(i-1)` tip to base, then
//! `M_ii = S_iᵀ Ic_i S_i` and, carrying `F = Ic_i S_i` down to the base,
//! `M_ji = M_ij = S_jᵀ F` for `j < i`.
//!
//! # Workspace
//!
//! [`Workspace`] holds every buffer the recursions need, plus the chain's
//! joint origins as rotation matrices. Each call compares the cached origins
//! and axes with the chain it is given (a few float comparisons per joint)
//! and refreshes what changed, so a workspace can be
//! reused with a modified chain; it resizes (allocates) only when the number
//! of joints changes.
//!
//! All functions panic if a slice argument is shorter than `chain.dof()` or
//! the chain has fewer bodies than joints (programming errors, like an index
//! out of bounds).

use super::kinematics::{AxisKind, JointModel, JointState};
use super::spatial::{body_mul_motion, Force, Motion, SpatialInertia, SpatialTransform};
use super::{Chain, Inertia, Joint, JointKind};
use nalgebra::{DMatrix, Isometry3, Unit, Vector3};

/// Scratch space for the recursions, sized for one chain; allocate it once
/// and reuse it, the recursions then allocate nothing.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Origins, axes and kinds of the joints the cache below was built from.
    src_joints: Vec<(Isometry3<f64>, Unit<Vector3<f64>>, JointKind)>,
    /// Joint origins as matrices.
    joints: Vec<JointModel>,
    /// Placement of body `i` in body `i - 1` at the current `q` (CRBA).
    x: Vec<SpatialTransform>,
    /// Joint states at the current `q` (RNEA and friends).
    js: Vec<JointState>,
    /// Per-body forces (three channels for `path_coefficients`).
    f: Vec<Force>,
    f2: Vec<Force>,
    f3: Vec<Force>,
    /// Composite inertias.
    ic: Vec<SpatialInertia>,
    /// Mass matrix and its Cholesky factor for forward dynamics.
    m: DMatrix<f64>,
    /// Bias torques for forward dynamics.
    bias: Vec<f64>,
}

impl Workspace {
    /// Scratch space for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let mut ws = Self {
            src_joints: Vec::new(),
            joints: Vec::new(),
            x: Vec::new(),
            js: Vec::new(),
            f: Vec::new(),
            f2: Vec::new(),
            f3: Vec::new(),
            ic: Vec::new(),
            m: DMatrix::zeros(0, 0),
            bias: Vec::new(),
        };
        ws.sync(chain);
        ws
    }

    /// Makes the cached joint models those of `chain` (and checks that the
    /// chain has a body per joint).
    #[inline]
    fn sync(&mut self, chain: &Chain) {
        let n = chain.dof();
        assert!(chain.bodies.len() >= n, "the chain has {} bodies for {n} joints", chain.bodies.len());
        if self.joints.len() != n {
            self.resize(chain);
            return;
        }
        for i in 0..n {
            let (a, b) = (&chain.joints[i], &mut self.src_joints[i]);
            if !same_joint(a, b) {
                *b = (a.origin, a.axis, a.kind);
                self.joints[i] = JointModel::new(a);
            }
        }
    }

    #[cold]
    fn resize(&mut self, chain: &Chain) {
        let n = chain.dof();
        self.src_joints = chain.joints.iter().map(|j| (j.origin, j.axis, j.kind)).collect();
        self.joints = chain.joints.iter().map(JointModel::new).collect();
        self.x = vec![SpatialTransform::identity(); n];
        self.js = vec![JointState::default(); n];
        self.f = vec![Force::zero(); n];
        self.f2 = vec![Force::zero(); n];
        self.f3 = vec![Force::zero(); n];
        self.ic = vec![SpatialInertia::zero(); n];
        self.m = DMatrix::zeros(n, n);
        self.bias = vec![0.0; n];
    }
}

/// Whether `a` has the cached origin, axis and kind (bitwise, branch-free;
/// nalgebra's `==` iterates and is several times slower).
#[inline(always)]
fn same_joint(a: &Joint, b: &(Isometry3<f64>, Unit<Vector3<f64>>, JointKind)) -> bool {
    let (q1, q2) = (&a.origin.rotation.coords, &b.0.rotation.coords);
    let (t1, t2) = (&a.origin.translation.vector, &b.0.translation.vector);
    let (x1, x2) = (a.axis.as_ref(), b.1.as_ref());
    let d = |u: f64, v: f64| u.to_bits() ^ v.to_bits();
    let diff = d(q1.x, q2.x)
        | d(q1.y, q2.y)
        | d(q1.z, q2.z)
        | d(q1.w, q2.w)
        | d(t1.x, t2.x)
        | d(t1.y, t2.y)
        | d(t1.z, t2.z)
        | d(x1.x, x2.x)
        | d(x1.y, x2.y)
        | d(x1.z, x2.z);
    diff == 0 && a.kind == b.2
}

fn check_len(n: usize, v: &[f64], what: &str) {
    assert!(v.len() >= n, "{what} has {} entries, the chain has {n} joints", v.len());
}

/// `a x`, with no products for a coordinate axis.
#[inline(always)]
fn axis_times(j: &JointModel, x: f64) -> Vector3<f64> {
    match j.axis_kind {
        AxisKind::X => Vector3::new(x, 0.0, 0.0),
        AxisKind::Y => Vector3::new(0.0, x, 0.0),
        AxisKind::Z => Vector3::new(0.0, 0.0, x),
        AxisKind::General => j.axis * x,
    }
}

/// `u × (a x)`, cheaper for a coordinate axis (`u × e_z x = x (u_y, -u_x, 0)`).
#[inline(always)]
fn cross_axis(j: &JointModel, u: &Vector3<f64>, x: f64) -> Vector3<f64> {
    match j.axis_kind {
        AxisKind::X => Vector3::new(0.0, u.z * x, -u.y * x),
        AxisKind::Y => Vector3::new(-u.z * x, 0.0, u.x * x),
        AxisKind::Z => Vector3::new(u.y * x, -u.x * x, 0.0),
        AxisKind::General => u.cross(&(j.axis * x)),
    }
}

/// `a · u`.
#[inline(always)]
fn axis_dot(j: &JointModel, u: &Vector3<f64>) -> f64 {
    match j.axis_kind {
        AxisKind::X => u.x,
        AxisKind::Y => u.y,
        AxisKind::Z => u.z,
        AxisKind::General => j.axis.dot(u),
    }
}

/// `S q` for a unit-axis joint: `[a q; 0]` (revolute) or `[0; a q]`.
#[inline(always)]
fn s_times(j: &JointModel, x: f64) -> Motion {
    let k = axis_times(j, x);
    if j.prismatic {
        Motion { w: Vector3::zeros(), v: k }
    } else {
        Motion { w: k, v: Vector3::zeros() }
    }
}

/// `v × S qd` with `S qd = [k; 0]` or `[0; k]`, exploiting the zero half.
#[inline(always)]
fn v_cross_s(j: &JointModel, v: &Motion, qd: f64) -> Motion {
    if j.prismatic {
        Motion { w: Vector3::zeros(), v: cross_axis(j, &v.w, qd) }
    } else {
        Motion { w: cross_axis(j, &v.w, qd), v: cross_axis(j, &v.v, qd) }
    }
}

/// `Sᵀ f`.
#[inline(always)]
fn s_dot(j: &JointModel, f: &Force) -> f64 {
    if j.prismatic {
        axis_dot(j, &f.f)
    } else {
        axis_dot(j, &f.n)
    }
}

/// `I a` for a purely linear acceleration `a = [0; g]`: `[c × m g; m g]`.
#[inline(always)]
fn inertia_times_linear(b: &Inertia, g: &Vector3<f64>) -> Force {
    let f = g * b.mass;
    Force { n: b.com.cross(&f), f }
}

/// RNEA core: `qd`, `qdd` absent mean zero; `grav` true adds gravity.
fn rnea_impl(
    chain: &Chain,
    ws: &mut Workspace,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    grav: bool,
    tau: &mut [f64],
) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q, "q");
    check_len(n, tau, "tau");
    if let Some(s) = qd {
        check_len(n, s, "qd");
    }
    if let Some(s) = qdd {
        check_len(n, s, "qdd");
    }
    let g0 = if grav { -chain.gravity } else { Vector3::zeros() };
    let mut v = Motion::zero();
    let mut a = Motion { w: Vector3::zeros(), v: g0 };
    for i in 0..n {
        let j = &ws.joints[i];
        let js = j.state(q[i]);
        let qdi = qd.map_or(0.0, |s| s[i]);
        let qddi = qdd.map_or(0.0, |s| s[i]);
        v = j.motion_in(&js, &v) + s_times(j, qdi);
        a = j.motion_in(&js, &a) + s_times(j, qddi) + v_cross_s(j, &v, qdi);
        let inertia = &chain.bodies[i];
        ws.f[i] = body_mul_motion(inertia, &a) + v.cross_force(&body_mul_motion(inertia, &v));
        ws.js[i] = js;
    }
    let mut fc = Force::zero();
    for i in (0..n).rev() {
        let fi = ws.f[i] + fc;
        let j = &ws.joints[i];
        tau[i] = s_dot(j, &fi);
        fc = j.force_out(&ws.js[i], &fi);
    }
}

/// Inverse dynamics by the recursive Newton-Euler algorithm, gravity included:
/// `tau = ID(q, qd, qdd)` (Featherstone Table 5.1).
pub fn rnea(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
    rnea_impl(chain, ws, q, Some(qd), Some(qdd), true, tau);
}

/// Joint-space mass matrix `M(q)` by the composite rigid-body algorithm
/// (Featherstone Table 6.2; `m` is `n x n`, resized if it is not; both
/// triangles are filled).
#[allow(clippy::needless_range_loop)] // several parallel arrays
pub fn crba(chain: &Chain, ws: &mut Workspace, q: &[f64], m: &mut DMatrix<f64>) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q, "q");
    if m.nrows() != n || m.ncols() != n {
        *m = DMatrix::zeros(n, n);
    }
    for i in 0..n {
        ws.x[i] = ws.joints[i].placement(q[i]);
        ws.js[i] = ws.joints[i].state(q[i]);
    }
    // Composite inertias, tip to base.
    let mut acc = SpatialInertia::zero();
    for i in (0..n).rev() {
        let ici = SpatialInertia::from_inertia(&chain.bodies[i]).add(&acc);
        ws.ic[i] = ici;
        acc = ws.x[i].act_inertia(&ici);
    }
    for i in 0..n {
        let ji = &ws.joints[i];
        let ici = &ws.ic[i];
        // F = Ic_i S_i
        let k = ji.axis;
        let mut f = if ji.prismatic {
            Force { n: ici.h.cross(&k), f: k * ici.mass }
        } else {
            Force { n: ici.i_o * k, f: k.cross(&ici.h) }
        };
        m[(i, i)] = s_dot(ji, &f);
        for jj in (0..i).rev() {
            f = ws.joints[jj + 1].force_out(&ws.js[jj + 1], &f);
            let mij = s_dot(&ws.joints[jj], &f);
            m[(i, jj)] = mij;
            m[(jj, i)] = mij;
        }
    }
}

/// Gravity torques `g(q) = ID(q, 0, 0)`.
///
/// With no motion every body's acceleration is the rotated `-g`, purely
/// linear, so each body force is `[c × m a; m a]`.
#[allow(clippy::needless_range_loop)] // several parallel arrays
pub fn gravity_torques(chain: &Chain, ws: &mut Workspace, q: &[f64], g: &mut [f64]) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q, "q");
    check_len(n, g, "g");
    let mut a = -chain.gravity;
    for i in 0..n {
        let j = &ws.joints[i];
        let js = j.state(q[i]);
        a = j.vector_in(&js, &a);
        ws.f[i] = inertia_times_linear(&chain.bodies[i], &a);
        ws.js[i] = js;
    }
    let mut fc = Force::zero();
    for i in (0..n).rev() {
        let fi = ws.f[i] + fc;
        let j = &ws.joints[i];
        g[i] = s_dot(j, &fi);
        fc = j.force_out(&ws.js[i], &fi);
    }
}

/// Coriolis and centrifugal torques `C(q, qd) qd = ID(q, qd, 0) - g(q)`
/// (RNEA with `qdd = 0` and no gravity).
pub fn coriolis_torques(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], c: &mut [f64]) {
    rnea_impl(chain, ws, q, Some(qd), None, false, c);
}

/// Forward dynamics `qdd = FD(q, qd, tau)`: solves
/// `M(q) qdd = tau - C(q, qd) qd - g(q)` with `M` from [`crba`] and the bias
/// from [`rnea`] at `qdd = 0`, by an in-place Cholesky factorisation in the
/// workspace (no allocation).
///
/// If `M` is not positive definite (a chain with a massless end that a joint
/// cannot accelerate), `qdd` is filled with NaN.
pub fn forward_dynamics(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) {
    let n = chain.dof();
    check_len(n, tau, "tau");
    check_len(n, qdd, "qdd");
    let mut bias = std::mem::take(&mut ws.bias);
    let mut m = std::mem::take(&mut ws.m);
    rnea_impl(chain, ws, q, Some(qd), None, true, &mut bias);
    crba(chain, ws, q, &mut m);
    for i in 0..n {
        qdd[i] = tau[i] - bias[i];
    }
    if cholesky_in_place(&mut m) {
        cholesky_solve_in_place(&m, &mut qdd[..n]);
    } else {
        qdd[..n].fill(f64::NAN);
    }
    ws.bias = bias;
    ws.m = m;
}

/// Overwrites the lower triangle of the symmetric `m` with its Cholesky
/// factor `L` (`m = L Lᵀ`); false if a pivot is not positive.
pub(crate) fn cholesky_in_place(m: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        let positive = d.is_finite() && d > 0.0;
        if !positive {
            return false;
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in j + 1..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place, `L` in the lower triangle of `l`.
pub(crate) fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// The path projection's coefficients at one path point, in one sweep.
///
/// Along a joint path `q(s)` with `dq = q'(s)` and `ddq = q''(s)`, the joint
/// torques are `tau = a sdd + b sd^2 + c` (the seed's eq. 11 with its
/// `A = a / 2` because `sdd = (sd^2)' / 2`, eq. 10), where
///
/// - `a = M(q) q'`,
/// - `b = M(q) q'' + C(q, q') q' = ID(q, q', q'') - g(q)`,
/// - `c = g(q)`.
///
/// The kinematics (`X_i`) are computed once and three channels of the RNEA
/// (see the module docs) run through the same forward and backward passes:
///
/// - `a`: `v = 0`, `acc_i = iX(i-1) acc_{i-1} + S_i q'_i`, no gravity;
/// - `b`: `v_i = iX(i-1) v_{i-1} + S_i q'_i`,
///   `acc_i = iX(i-1) acc_{i-1} + S_i q''_i + v_i × S_i q'_i`, no gravity;
/// - `c`: `acc_i = iX(i-1) acc_{i-1}` from `acc_{-1} = [0; -g]`, `v = 0`.
#[allow(clippy::too_many_arguments)]
pub fn path_coefficients(
    chain: &Chain,
    ws: &mut Workspace,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
) {
    ws.sync(chain);
    let n = chain.dof();
    check_len(n, q, "q");
    check_len(n, dq, "dq");
    check_len(n, ddq, "ddq");
    check_len(n, a, "a");
    check_len(n, b, "b");
    check_len(n, c, "c");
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
        acc_b = j.motion_in(&js, &acc_b) + s_times(j, ddq[i]) + v_cross_s(j, &v, dq[i]);
        acc_c = j.vector_in(&js, &acc_c);
        let inertia = &chain.bodies[i];
        ws.f[i] = body_mul_motion(inertia, &acc_a);
        ws.f2[i] = body_mul_motion(inertia, &acc_b) + v.cross_force(&body_mul_motion(inertia, &v));
        ws.f3[i] = inertia_times_linear(inertia, &acc_c);
        ws.js[i] = js;
    }
    let (mut fa, mut fb, mut fc) = (Force::zero(), Force::zero(), Force::zero());
    for i in (0..n).rev() {
        let j = &ws.joints[i];
        let js = &ws.js[i];
        let f1 = ws.f[i] + fa;
        let f2 = ws.f2[i] + fb;
        let f3 = ws.f3[i] + fc;
        a[i] = s_dot(j, &f1);
        b[i] = s_dot(j, &f2);
        c[i] = s_dot(j, &f3);
        fa = j.force_out(js, &f1);
        fb = j.force_out(js, &f2);
        fc = j.force_out(js, &f3);
    }
}
