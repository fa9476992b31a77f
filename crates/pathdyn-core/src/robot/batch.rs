//! The path projection's coefficients (eq. 11) over a whole grid, with
//! [`LANES`] grid points per pass of the recursion.
//!
//! [`crate::robot::dynamics::path_coefficients`] runs the three-channel RNEA
//! for one point; here the same recursion (same formulas, in the same order,
//! see that function and the module docs of [`crate::robot::dynamics`]) runs
//! on lane arrays, one grid point per lane. The joint models and inertias are
//! the same for every point, so every branch (axis kind, origin rotation,
//! joint kind) is taken once per joint for all lanes, and the arithmetic
//! becomes vector instructions. On x86-64 with AVX2 a copy of the kernel
//! compiled for AVX2 is chosen at run time; elsewhere the portable build runs
//! (SSE2 on x86-64). No fused multiply-add is used, so both give the same
//! numbers.
//!
//! The sweep allocates its scratch once per call (a few hundred bytes per
//! joint), nothing per point.

use super::kinematics::{AxisKind, JointModel};
use super::lanes::{sin_cos, F, LANES, V3};
use super::{Chain, Inertia};

/// A motion per lane (angular `w`, linear `v`).
#[derive(Clone, Copy)]
struct M6 {
    w: V3,
    v: V3,
}

/// A force per lane (moment `n`, linear `f`).
#[derive(Clone, Copy)]
struct F6 {
    n: V3,
    f: V3,
}

impl F6 {
    #[inline(always)]
    fn zero() -> Self {
        F6 { n: V3::zero(), f: V3::zero() }
    }

    #[inline(always)]
    fn add(&self, o: &F6) -> F6 {
        F6 { n: self.n + o.n, f: self.f + o.f }
    }
}

/// Joint state per lane: `(cos q, sin q)` (revolute) or the shift `q`.
#[derive(Clone, Copy)]
struct St {
    c: F,
    s: F,
    d: F,
}

/// Per-joint results of the forward pass kept for the backward pass.
#[derive(Clone, Copy)]
struct Fwd {
    st: St,
    fa: F6,
    fb: F6,
    fc: F6,
}

#[inline(always)]
fn state(j: &JointModel, q: F) -> St {
    if j.prismatic {
        St { c: F::splat(1.0), s: F::zero(), d: q }
    } else {
        let (s, c) = sin_cos(q);
        St { c, s, d: F::zero() }
    }
}

/// `Rot(axis, q) x` with `(c, s)`; `s` negated for the transpose
/// (as `JointModel::rot`).
#[inline(always)]
fn rot(j: &JointModel, c: F, s: F, x: &V3) -> V3 {
    match j.axis_kind {
        AxisKind::Z => V3 { x: c * x.x - s * x.y, y: s * x.x + c * x.y, z: x.z },
        AxisKind::X => V3 { x: x.x, y: c * x.y - s * x.z, z: s * x.y + c * x.z },
        AxisKind::Y => V3 { x: c * x.x + s * x.z, y: x.y, z: c * x.z - s * x.x },
        AxisKind::General => {
            let a = &j.axis;
            x.scale(c) + V3::const_cross(a, x).scale(s) + V3::splat(a).scale((F::splat(1.0) - c) * x.dot_const(a))
        }
    }
}

#[inline(always)]
fn permute(p: &([usize; 3], [f64; 3]), x: &V3) -> V3 {
    let (p, s) = p;
    V3 { x: x.get(p[0]) * s[0], y: x.get(p[1]) * s[1], z: x.get(p[2]) * s[2] }
}

/// `R_oᵀ x`.
#[inline(always)]
fn origin_rot_t(j: &JointModel, x: &V3) -> V3 {
    if j.rot_o_identity {
        *x
    } else if let Some(p) = &j.rot_o_perm_t {
        permute(p, x)
    } else {
        V3::mat_tr_mul(&j.rot_o, x)
    }
}

/// `R_o x`.
#[inline(always)]
fn origin_rot(j: &JointModel, x: &V3) -> V3 {
    if j.rot_o_identity {
        *x
    } else if let Some(p) = &j.rot_o_perm {
        permute(p, x)
    } else {
        V3::mat_mul(&j.rot_o, x)
    }
}

/// A free vector from body `i - 1` to body `i`.
#[inline(always)]
fn vector_in(j: &JointModel, st: &St, x: &V3) -> V3 {
    let y = origin_rot_t(j, x);
    if j.prismatic {
        y
    } else {
        rot(j, st.c, -st.s, &y)
    }
}

/// `iX(i-1) m`.
#[inline(always)]
fn motion_in(j: &JointModel, st: &St, m: &M6) -> M6 {
    let w = origin_rot_t(j, &m.w);
    let v = origin_rot_t(j, &(m.v - V3::const_cross(&j.p_o, &m.w)));
    if j.prismatic {
        M6 { w, v: v - V3::splat(&j.axis).scale(st.d).cross(&w) }
    } else {
        let ns = -st.s;
        M6 { w: rot(j, st.c, ns, &w), v: rot(j, st.c, ns, &v) }
    }
}

/// `(i-1)X*i f`.
#[inline(always)]
fn force_out(j: &JointModel, st: &St, f: &F6) -> F6 {
    let (n, fl) = if j.prismatic {
        (f.n + V3::splat(&j.axis).scale(st.d).cross(&f.f), f.f)
    } else {
        (rot(j, st.c, st.s, &f.n), rot(j, st.c, st.s, &f.f))
    };
    let fp = origin_rot(j, &fl);
    F6 { n: origin_rot(j, &n) + V3::const_cross(&j.p_o, &fp), f: fp }
}

/// `a x` for the joint axis `a`.
#[inline(always)]
fn axis_times(j: &JointModel, x: F) -> V3 {
    match j.axis_kind {
        AxisKind::X => V3 { x, y: F::zero(), z: F::zero() },
        AxisKind::Y => V3 { x: F::zero(), y: x, z: F::zero() },
        AxisKind::Z => V3 { x: F::zero(), y: F::zero(), z: x },
        AxisKind::General => V3::splat(&j.axis).scale(x),
    }
}

/// `m + S x`.
#[inline(always)]
fn plus_s(j: &JointModel, m: &M6, x: F) -> M6 {
    let k = axis_times(j, x);
    if j.prismatic {
        M6 { w: m.w, v: m.v + k }
    } else {
        M6 { w: m.w + k, v: m.v }
    }
}

/// `u × (a x)`.
#[inline(always)]
fn cross_axis(j: &JointModel, u: &V3, x: F) -> V3 {
    match j.axis_kind {
        AxisKind::X => V3 { x: F::zero(), y: u.z * x, z: -(u.y * x) },
        AxisKind::Y => V3 { x: -(u.z * x), y: F::zero(), z: u.x * x },
        AxisKind::Z => V3 { x: u.y * x, y: -(u.x * x), z: F::zero() },
        AxisKind::General => u.cross(&V3::splat(&j.axis).scale(x)),
    }
}

/// `m + v × S qd`.
#[inline(always)]
fn plus_v_cross_s(j: &JointModel, m: &M6, v: &M6, qd: F) -> M6 {
    if j.prismatic {
        M6 { w: m.w, v: m.v + cross_axis(j, &v.w, qd) }
    } else {
        M6 { w: m.w + cross_axis(j, &v.w, qd), v: m.v + cross_axis(j, &v.v, qd) }
    }
}

/// `Sᵀ f`.
#[inline(always)]
fn s_dot(j: &JointModel, f: &F6) -> F {
    let u = if j.prismatic { &f.f } else { &f.n };
    match j.axis_kind {
        AxisKind::X => u.x,
        AxisKind::Y => u.y,
        AxisKind::Z => u.z,
        AxisKind::General => u.dot_const(&j.axis),
    }
}

/// `I m` for the body `b` (as `spatial::body_mul_motion`).
#[inline(always)]
fn body_mul(b: &Inertia, m: &M6) -> F6 {
    let f = (m.v - V3::const_cross(&b.com, &m.w)).scale_const(b.mass);
    F6 { n: V3::mat_mul(&b.inertia_com, &m.w) + V3::const_cross(&b.com, &f), f }
}

/// `v ×* f`.
#[inline(always)]
fn cross_force(v: &M6, f: &F6) -> F6 {
    F6 { n: v.w.cross(&f.n) + v.v.cross(&f.f), f: v.w.cross(&f.f) }
}

/// `I [0; g]`.
#[inline(always)]
fn inertia_times_linear(b: &Inertia, g: &V3) -> F6 {
    let f = g.scale_const(b.mass);
    F6 { n: V3::const_cross(&b.com, &f), f }
}

/// One batch: `q`, `dq`, `ddq` hold joint `j` of lane `k` at `[j][k]`.
/// The torques of the three channels go to `out`; with `WRENCH`, the
/// joints' spatial forces of the three channels (before `Sᵀ`) also go to
/// `wr`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn batch<const WRENCH: bool>(
    chain: &Chain,
    joints: &[JointModel],
    fwd: &mut [Fwd],
    q: &[F],
    dq: &[F],
    ddq: &[F],
    out: &mut [[F; 3]],
    wr: &mut [[F6; 3]],
) {
    let n = joints.len();
    let zero = M6 { w: V3::zero(), v: V3::zero() };
    let (mut acc_a, mut v, mut acc_b) = (zero, zero, zero);
    let mut acc_c = V3::splat(&(-chain.gravity));
    for i in 0..n {
        let j = &joints[i];
        let st = state(j, q[i]);
        acc_a = plus_s(j, &motion_in(j, &st, &acc_a), dq[i]);
        v = plus_s(j, &motion_in(j, &st, &v), dq[i]);
        acc_b = plus_v_cross_s(j, &plus_s(j, &motion_in(j, &st, &acc_b), ddq[i]), &v, dq[i]);
        acc_c = vector_in(j, &st, &acc_c);
        let b = &chain.bodies[i];
        fwd[i] = Fwd {
            st,
            fa: body_mul(b, &acc_a),
            fb: body_mul(b, &acc_b).add(&cross_force(&v, &body_mul(b, &v))),
            fc: inertia_times_linear(b, &acc_c),
        };
    }
    let (mut fa, mut fb, mut fc) = (F6::zero(), F6::zero(), F6::zero());
    for i in (0..n).rev() {
        let j = &joints[i];
        let w = &fwd[i];
        let f1 = w.fa.add(&fa);
        let f2 = w.fb.add(&fb);
        let f3 = w.fc.add(&fc);
        out[i] = [s_dot(j, &f1), s_dot(j, &f2), s_dot(j, &f3)];
        if WRENCH {
            wr[i] = [f1, f2, f3];
        }
        fa = force_out(j, &w.st, &f1);
        fb = force_out(j, &w.st, &f2);
        fc = force_out(j, &w.st, &f3);
    }
}

/// Lane buffers for one batch.
struct Scratch {
    fwd: Vec<Fwd>,
    q: Vec<F>,
    dq: Vec<F>,
    ddq: Vec<F>,
    out: Vec<[F; 3]>,
    wr: Vec<[F6; 3]>,
}

/// Where a sweep writes: the torques' coefficients (row-major
/// `points x n`), and optionally the joints' wrenches (`points x n`).
struct Outputs<'a> {
    torque: Option<[&'a mut [f64]; 3]>,
    wrench: Option<[&'a mut [[f64; 6]]; 3]>,
    /// The wrenches `alpha sdd + beta sd^2 + gamma` along a motion.
    along: Option<Along<'a>>,
}

/// `(sdd, sd^2, w)`: one `sdd` and `sd^2` per point, the wrenches out.
type Along<'a> = (&'a [f64], &'a [f64], &'a mut [[f64; 6]]);

/// `[force; moment]` as [`crate::robot::reactions`] orders a wrench.
#[inline(always)]
fn wrench_lane(f: &F6, k: usize) -> [f64; 6] {
    [f.f.x.0[k], f.f.y.0[k], f.f.z.0[k], f.n.x.0[k], f.n.y.0[k], f.n.z.0[k]]
}

#[inline(always)]
fn sweep_impl(chain: &Chain, joints: &[JointModel], input: [&[f64]; 3], output: Outputs) {
    if output.wrench.is_some() || output.along.is_some() {
        sweep_generic::<true>(chain, joints, input, output)
    } else {
        sweep_generic::<false>(chain, joints, input, output)
    }
}

#[inline(always)]
fn sweep_generic<const WRENCH: bool>(chain: &Chain, joints: &[JointModel], input: [&[f64]; 3], output: Outputs) {
    let n = joints.len();
    let points = input[0].len() / n;
    let zero = F6::zero();
    let st = St { c: F::zero(), s: F::zero(), d: F::zero() };
    let mut w = Scratch {
        fwd: vec![Fwd { st, fa: zero, fb: zero, fc: zero }; n],
        q: vec![F::zero(); n],
        dq: vec![F::zero(); n],
        ddq: vec![F::zero(); n],
        out: vec![[F::zero(); 3]; n],
        wr: vec![[zero; 3]; if WRENCH { n } else { 0 }],
    };
    let Outputs { mut torque, mut wrench, mut along } = output;
    let mut p0 = 0;
    while p0 < points {
        let lanes = LANES.min(points - p0);
        // Gather joint j of the batch's points; a short last batch repeats
        // its last point in the unused lanes.
        for j in 0..n {
            for k in 0..LANES {
                let p = p0 + k.min(lanes - 1);
                w.q[j].0[k] = input[0][p * n + j];
                w.dq[j].0[k] = input[1][p * n + j];
                w.ddq[j].0[k] = input[2][p * n + j];
            }
        }
        batch::<WRENCH>(chain, joints, &mut w.fwd, &w.q, &w.dq, &w.ddq, &mut w.out, &mut w.wr);
        for j in 0..n {
            for k in 0..lanes {
                let p = (p0 + k) * n + j;
                if let Some([a, b, c]) = torque.as_mut() {
                    a[p] = w.out[j][0].0[k];
                    b[p] = w.out[j][1].0[k];
                    c[p] = w.out[j][2].0[k];
                }
                if WRENCH {
                    if let Some([wa, wb, wc]) = wrench.as_mut() {
                        wa[p] = wrench_lane(&w.wr[j][0], k);
                        wb[p] = wrench_lane(&w.wr[j][1], k);
                        wc[p] = wrench_lane(&w.wr[j][2], k);
                    }
                    if let Some((sdd, sd2, out)) = along.as_mut() {
                        // As `ReactionCoefficients::wrench`, same operations.
                        let (a, b, c) =
                            (wrench_lane(&w.wr[j][0], k), wrench_lane(&w.wr[j][1], k), wrench_lane(&w.wr[j][2], k));
                        let (u, x) = (sdd[p0 + k], sd2[p0 + k]);
                        out[p] = std::array::from_fn(|r| a[r] * u + b[r] * x + c[r]);
                    }
                }
            }
        }
        p0 += LANES;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
// `unsafe fn` (not a safe target-feature fn) for the workspace's
// rust-version 1.85. Safety: call it only where the CPU has AVX2.
unsafe fn sweep_avx2(chain: &Chain, joints: &[JointModel], input: [&[f64]; 3], output: Outputs) {
    sweep_impl(chain, joints, input, output)
}

fn sweep_portable(chain: &Chain, joints: &[JointModel], input: [&[f64]; 3], output: Outputs) {
    sweep_impl(chain, joints, input, output)
}

/// Checks the shapes and runs the kernel this CPU has.
fn sweep(chain: &Chain, input: [&[f64]; 3], output: Outputs) {
    let n = chain.dof();
    assert!(chain.bodies.len() >= n, "the chain has {} bodies for {n} joints", chain.bodies.len());
    let len = input[0].len();
    let same = input.iter().all(|x| x.len() == len)
        && output.torque.as_ref().is_none_or(|t| t.iter().all(|x| x.len() == len))
        && output.wrench.as_ref().is_none_or(|w| w.iter().all(|x| x.len() == len))
        && output.along.as_ref().is_none_or(|(u, x, w)| w.len() == len && u.len() * n == len && x.len() * n == len);
    assert!(same, "path_coefficients_grid: the inputs and outputs must have the same shape");
    if n == 0 || len == 0 {
        return;
    }
    assert!(len.is_multiple_of(n), "path_coefficients_grid: {len} values are not whole rows of {n} joints");
    let joints: Vec<JointModel> = chain.joints.iter().map(JointModel::new).collect();
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        unsafe { sweep_avx2(chain, &joints, input, output) };
        return;
    }
    sweep_portable(chain, &joints, input, output);
}

/// Which kernel [`path_coefficients_grid`] runs on this machine.
pub fn kernel_name() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return "avx2";
    }
    "portable"
}

/// `a = M q'`, `b = M q'' + C(q, q') q'`, `c = g(q)` (eq. 11) at every point
/// of a grid, from row-major `points x n` arrays `q`, `dq = q'`, `ddq = q''`
/// into row-major `a`, `b`, `c` of the same shape; [`LANES`] points per pass
/// of the three-channel recursion of
/// [`crate::robot::dynamics::path_coefficients`], which it equals to
/// rounding (tested to 1e-13 relative).
///
/// # Panics
/// If the slices do not all have the same length, a multiple of
/// `chain.dof()`, or the chain has fewer bodies than joints (programming
/// errors, as with slice indexing).
pub fn path_coefficients_grid(
    chain: &Chain,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
) {
    sweep(chain, [q, dq, ddq], Outputs { torque: Some([a, b, c]), wrench: None, along: None });
}

/// The joints' reaction wrenches' coefficients `w = alpha sdd + beta sd^2 + gamma` (row-major `points x n`
/// wrenches, as [`crate::robot::reactions::path_reaction_coefficients`]
/// defines and orders them): the spatial forces the same sweep carries
/// through each joint before [`path_coefficients_grid`] projects them on
/// the joint axes, at every grid point, [`LANES`] points per pass.
///
/// # Panics
/// As [`path_coefficients_grid`]; the wrench slices have one entry per
/// joint and point.
pub fn path_wrenches_grid(chain: &Chain, q: &[f64], dq: &[f64], ddq: &[f64], wrench: [&mut [[f64; 6]]; 3]) {
    sweep(chain, [q, dq, ddq], Outputs { torque: None, wrench: Some(wrench), along: None });
}

/// The joints' reaction wrenches along a motion,
/// `w = alpha sdd + beta sd^2 + gamma` with one `sdd[i]`, `sd2[i] = sd^2`
/// per grid point, into `out`
/// (row-major `points x n`): what [`path_wrenches_grid`] followed by
/// `ReactionCoefficients::along` gives, bit for bit, without storing the
/// three coefficient tables.
///
/// # Panics
/// As [`path_coefficients_grid`]; `sdd` and `sd2` have one entry per point.
pub fn path_wrenches_along_grid(
    chain: &Chain,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    sdd: &[f64],
    sd2: &[f64],
    out: &mut [[f64; 6]],
) {
    sweep(chain, [q, dq, ddq], Outputs { torque: None, wrench: None, along: Some((sdd, sd2, out)) });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The portable kernel on a machine with AVX2 as well, against the
    /// dispatched one: the two builds must agree bit for bit (no FMA).
    #[test]
    fn portable_and_dispatched_kernels_agree_bitwise() {
        let chain = crate::robot::builtin::VerticalArm::default().chain();
        let n = chain.dof();
        let points = 11;
        let val = |k: usize, scale: f64| (k as f64 * 0.7311).sin() * scale;
        let q: Vec<f64> = (0..points * n).map(|k| val(k, 3.0)).collect();
        let dq: Vec<f64> = (0..points * n).map(|k| val(k + 5, 1.0)).collect();
        let ddq: Vec<f64> = (0..points * n).map(|k| val(k + 9, 2.0)).collect();
        let mut o1 = vec![vec![0.0; points * n]; 3];
        let mut o2 = o1.clone();
        let joints: Vec<JointModel> = chain.joints.iter().map(JointModel::new).collect();
        let [a, b, c] = &mut o1[..] else { unreachable!() };
        sweep_portable(
            &chain,
            &joints,
            [&q, &dq, &ddq],
            Outputs { torque: Some([a, b, c]), wrench: None, along: None },
        );
        let [a, b, c] = &mut o2[..] else { unreachable!() };
        path_coefficients_grid(&chain, &q, &dq, &ddq, a, b, c);
        assert_eq!(o1, o2, "kernel {}", kernel_name());
    }
}
