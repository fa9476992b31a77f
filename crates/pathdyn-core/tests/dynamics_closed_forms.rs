//! RNEA, CRBA, FD and the tip kinematics against hand-derived closed forms:
//! a single pendulum about an arbitrary axis, the planar two-link arm, a
//! mass sliding vertically, and a cart-pole (prismatic + revolute).

mod support;

use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix6xX, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use pathdyn_core::robot::dynamics::*;
use pathdyn_core::robot::kinematics::{tip_jacobian, tip_jacobian_dot_qd, tip_pose};
use pathdyn_core::robot::{Chain, Inertia, Joint, JointKind, JointLimits};
use support::dynamics::*;

/// Closed forms and the recursions differ by rounding only.
const TOL: f64 = 1e-10;

fn joint(kind: JointKind, origin: Isometry3<f64>, axis: Vector3<f64>) -> Joint {
    Joint {
        name: "j".into(),
        kind,
        origin,
        axis: Unit::new_normalize(axis),
        limits: JointLimits::default(),
        friction: 0.0,
        damping: 0.0,
    }
}

fn all_dynamics(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> (Vec<f64>, DMatrix<f64>, Vec<f64>, Vec<f64>) {
    let n = chain.dof();
    let mut ws = Workspace::new(chain);
    let (mut tau, mut g, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut m = DMatrix::zeros(n, n);
    rnea(chain, &mut ws, q, qd, qdd, &mut tau);
    crba(chain, &mut ws, q, &mut m);
    gravity_torques(chain, &mut ws, q, &mut g);
    coriolis_torques(chain, &mut ws, q, qd, &mut c);
    // FD must give back qdd.
    let mut qdd2 = vec![0.0; n];
    forward_dynamics(chain, &mut ws, q, qd, &tau, &mut qdd2);
    assert!(max_diff(&qdd2, qdd) < 1e-9, "FD {qdd2:?} vs {qdd:?}");
    (tau, m, g, c)
}

/// Single rigid pendulum: joint frame at `p_o` turned by `R_o` in the world,
/// unit axis `n` (joint coordinates), body of mass `m`, centre of mass `c`,
/// inertia `I_c` (body coordinates). With `n_w = R_o n`,
/// `r(q) = R_o Rot(n, q) c` (pivot to centre of mass, world) and the moment
/// of inertia about the axis `J = nᵀ (I_c + m (|c|² 1 - c cᵀ)) n`:
///
/// `tau = J qdd - m n_w · (r(q) × g)`, independent of `qd`,
/// `M = [J]`, `g(q) = -m n_w · (r × g)`, `C qd = 0`.
#[test]
fn single_pendulum_about_any_axis() {
    let mut rng = Rng::new(21);
    for _ in 0..200 {
        let r_o = rng.rotation();
        let p_o = rng.vec3(1.0);
        let n = rng.unit_vec3();
        let body = random_inertia(&mut rng);
        let grav = rng.vec3(10.0);
        let chain = Chain {
            joints: vec![joint(JointKind::Revolute, Isometry3::from_parts(Translation3::from(p_o), r_o), n)],
            bodies: vec![body],
            tip: Isometry3::from_parts(Translation3::from(body.com), UnitQuaternion::identity()),
            gravity: grav,
        };
        let (q, qd, qdd) = (rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-5.0, 5.0));
        let c = body.com;
        let jax = n.dot(&((body.inertia_com + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * body.mass) * n));
        let n_w = r_o * n;
        let rot = Rotation3::from_axis_angle(&Unit::new_normalize(n), q);
        let r = r_o * (rot * c);
        let g_expect = -body.mass * n_w.dot(&r.cross(&grav));
        let tau_expect = jax * qdd + g_expect;
        let (tau, m, g, cq) = all_dynamics(&chain, &[q], &[qd], &[qdd]);
        let s = 1.0 + tau_expect.abs();
        assert!((tau[0] - tau_expect).abs() < TOL * s, "tau {} vs {tau_expect}", tau[0]);
        assert!((m[(0, 0)] - jax).abs() < TOL * (1.0 + jax), "M {} vs {jax}", m[(0, 0)]);
        assert!((g[0] - g_expect).abs() < TOL * s);
        assert!(cq[0].abs() < TOL * s, "C qd = {}", cq[0]);
        // The tip (at the centre of mass) is at p_o + r, moves with n_w × r.
        let p = tip_pose(&chain, &[q]).translation.vector;
        assert!((p - (p_o + r)).norm() < TOL);
        let mut j = Matrix6xX::zeros(1);
        tip_jacobian(&chain, &[q], &mut j);
        assert!((j.fixed_view::<3, 1>(0, 0) - n_w.cross(&r)).norm() < TOL);
        assert!((j.fixed_view::<3, 1>(3, 0) - n_w).norm() < TOL);
        // Centripetal acceleration n_w × (n_w × r) qd^2, no angular part.
        let acc = tip_jacobian_dot_qd(&chain, &[q], &[qd]);
        let expect = n_w.cross(&n_w.cross(&r)) * (qd * qd);
        assert!((acc.fixed_rows::<3>(0) - expect).norm() < TOL * (1.0 + expect.norm()));
        assert!(acc.fixed_rows::<3>(3).norm() < TOL);
    }
}

/// Planar two-link arm (Spong, Hutchinson, Vidyasagar §7.4): both joints about
/// z, link i along its x axis, length l_i, centre of mass at lc_i, mass m_i,
/// inertia I_i about z through the centre of mass, gravity g0 along -y.
///
/// ```text
/// M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2
/// M12 = m2 (lc2² + l1 lc2 cos q2) + I2,   M22 = m2 lc2² + I2
/// h = -m2 l1 lc2 sin q2
/// C qd = [h (2 qd1 qd2 + qd2²); -h qd1²]
/// g = [(m1 lc1 + m2 l1) g0 cos q1 + m2 lc2 g0 cos(q1 + q2); m2 lc2 g0 cos(q1 + q2)]
/// ```
///
/// Tip at (l2, 0, 0) of link 2: `p = (l1 c1 + l2 c12, l1 s1 + l2 s12)`, and
/// with `qdd = 0`: `p̈ = -(l1 c1 qd1² + l2 c12 w²,  l1 s1 qd1² + l2 s12 w²)`,
/// `w = qd1 + qd2`.
#[test]
fn planar_two_link_arm() {
    let mut rng = Rng::new(22);
    for _ in 0..200 {
        let (l1, l2) = (rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.5));
        let (lc1, lc2) = (rng.uniform(0.0, l1), rng.uniform(0.0, l2));
        let (m1, m2) = (rng.uniform(0.5, 10.0), rng.uniform(0.5, 10.0));
        let (i1, i2) = (rng.uniform(0.01, 1.0), rng.uniform(0.01, 1.0));
        let g0 = 9.81;
        let body = |m: f64, lc: f64, i: f64, rng: &mut Rng| Inertia {
            mass: m,
            com: Vector3::new(lc, 0.0, 0.0),
            // x and y moments do not enter the planar motion.
            inertia_com: Matrix3::from_diagonal(&Vector3::new(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), i)),
        };
        let chain = Chain {
            joints: vec![
                joint(JointKind::Revolute, Isometry3::identity(), Vector3::z()),
                joint(JointKind::Revolute, Isometry3::translation(l1, 0.0, 0.0), Vector3::z()),
            ],
            bodies: vec![body(m1, lc1, i1, &mut rng), body(m2, lc2, i2, &mut rng)],
            tip: Isometry3::translation(l2, 0.0, 0.0),
            gravity: Vector3::new(0.0, -g0, 0.0),
        };
        let (q, qd, qdd) = (rng.vec(2, 3.0), rng.vec(2, 3.0), rng.vec(2, 5.0));
        let (c1, s1) = (q[0].cos(), q[0].sin());
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let h = -m2 * l1 * lc2 * s2;
        let cq = [h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), -h * qd[0] * qd[0]];
        let gv = [(m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12, m2 * lc2 * g0 * c12];
        let tau_expect = [m11 * qdd[0] + m12 * qdd[1] + cq[0] + gv[0], m12 * qdd[0] + m22 * qdd[1] + cq[1] + gv[1]];
        let (tau, m, g, c) = all_dynamics(&chain, &q, &qd, &qdd);
        let s = 1.0 + max_abs(&tau_expect);
        assert!(max_diff(&tau, &tau_expect) < TOL * s, "tau {tau:?} vs {tau_expect:?}");
        let m_expect = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
        assert!((&m - &m_expect).amax() < TOL * (1.0 + m11), "M {m} vs {m_expect}");
        assert!(max_diff(&g, &gv) < TOL * s);
        assert!(max_diff(&c, &cq) < TOL * s);
        // Kinematics.
        let p = tip_pose(&chain, &q).translation.vector;
        assert!((p - Vector3::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0)).norm() < TOL);
        let mut j = Matrix6xX::zeros(2);
        tip_jacobian(&chain, &q, &mut j);
        #[rustfmt::skip]
        let j_expect = Matrix6xX::from_row_slice(&[
            -l1 * s1 - l2 * s12, -l2 * s12,
            l1 * c1 + l2 * c12, l2 * c12,
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
            1.0, 1.0,
        ]);
        assert!((&j - &j_expect).amax() < TOL, "J {j} vs {j_expect}");
        let w = qd[0] + qd[1];
        let acc = tip_jacobian_dot_qd(&chain, &q, &qd);
        let a_expect = Vector3::new(
            -(l1 * c1 * qd[0] * qd[0] + l2 * c12 * w * w),
            -(l1 * s1 * qd[0] * qd[0] + l2 * s12 * w * w),
            0.0,
        );
        assert!((acc.fixed_rows::<3>(0) - a_expect).norm() < TOL * (1.0 + a_expect.norm()));
        assert!(acc.fixed_rows::<3>(3).norm() < TOL);
    }
}

/// A mass m on a vertical prismatic joint: `tau = m (qdd + 9.81)` whatever q
/// and qd, also when the vertical axis is the joint's y axis turned up by
/// the origin (rotation of +90° about x maps y to z).
#[test]
fn prismatic_mass_lifted_against_gravity() {
    let mut rng = Rng::new(23);
    let origins = [
        (Isometry3::translation(0.3, -0.2, 1.0), Vector3::z()),
        (
            Isometry3::from_parts(
                Translation3::new(0.0, 0.5, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
            Vector3::y(),
        ),
    ];
    for (origin, axis) in origins {
        for _ in 0..50 {
            let body = random_inertia(&mut rng);
            let chain = Chain {
                joints: vec![joint(JointKind::Prismatic, origin, axis)],
                bodies: vec![body],
                tip: Isometry3::identity(),
                gravity: Vector3::new(0.0, 0.0, -9.81),
            };
            let (q, qd, qdd) = (rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0), rng.uniform(-5.0, 5.0));
            let (tau, m, g, c) = all_dynamics(&chain, &[q], &[qd], &[qdd]);
            let expect = body.mass * (qdd + 9.81);
            assert!((tau[0] - expect).abs() < TOL * (1.0 + expect.abs()), "{} vs {expect}", tau[0]);
            assert!((m[(0, 0)] - body.mass).abs() < TOL);
            assert!((g[0] - body.mass * 9.81).abs() < TOL * 100.0);
            assert!(c[0].abs() < TOL);
            // The tip (body origin) rises with q.
            let z0 = origin.translation.z;
            assert!((tip_pose(&chain, &[q]).translation.z - (z0 + q)).abs() < TOL);
        }
    }
}

/// Cart-pole: a cart of mass M on a prismatic joint along x, carrying a pole
/// turning about z (angle θ from the x axis), centre of mass at l on the
/// pole, mass m, inertia I about z through the centre of mass, gravity g0
/// along -y. From the Lagrangian
/// `T = M ẋ²/2 + m ((ẋ - l sθ θ̇)² + (l cθ θ̇)²)/2 + I θ̇²/2`, `V = m g0 l sθ`:
///
/// ```text
/// F   = (M + m) ẍ - m l sθ θ̈ - m l cθ θ̇²
/// tau = -m l sθ ẍ + (m l² + I) θ̈ + m g0 l cθ
/// ```
#[test]
fn cart_pole_mixes_prismatic_and_revolute() {
    let mut rng = Rng::new(24);
    for _ in 0..200 {
        let (mc, m, l, i, g0) =
            (rng.uniform(0.5, 5.0), rng.uniform(0.1, 3.0), rng.uniform(0.1, 1.0), rng.uniform(0.0, 0.2), 9.81);
        let chain = Chain {
            joints: vec![
                joint(JointKind::Prismatic, Isometry3::identity(), Vector3::x()),
                joint(JointKind::Revolute, Isometry3::identity(), Vector3::z()),
            ],
            bodies: vec![
                Inertia { mass: mc, com: Vector3::zeros(), inertia_com: Matrix3::identity() * 0.1 },
                Inertia {
                    mass: m,
                    com: Vector3::new(l, 0.0, 0.0),
                    inertia_com: Matrix3::from_diagonal(&Vector3::new(0.0, i, i)),
                },
            ],
            tip: Isometry3::translation(2.0 * l, 0.0, 0.0),
            gravity: Vector3::new(0.0, -g0, 0.0),
        };
        let (q, qd, qdd) = (rng.vec(2, 2.0), rng.vec(2, 3.0), rng.vec(2, 5.0));
        let (st, ct) = q[1].sin_cos();
        let f = (mc + m) * qdd[0] - m * l * st * qdd[1] - m * l * ct * qd[1] * qd[1];
        let t = -m * l * st * qdd[0] + (m * l * l + i) * qdd[1] + m * g0 * l * ct;
        let (tau, mm, _, _) = all_dynamics(&chain, &q, &qd, &qdd);
        let s = 1.0 + f.abs() + t.abs();
        assert!(max_diff(&tau, &[f, t]) < TOL * s, "{tau:?} vs [{f}, {t}]");
        let m_expect = DMatrix::from_row_slice(2, 2, &[mc + m, -m * l * st, -m * l * st, m * l * l + i]);
        assert!((&mm - &m_expect).amax() < TOL * s);
    }
}
