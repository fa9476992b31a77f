//! Tip kinematics against finite differences of the tip pose, on the
//! vertical arms and on random chains with prismatic joints.

mod support;

use nalgebra::{Isometry3, Matrix6xX, Vector3, Vector6};
use pathdyn_core::robot::kinematics::*;
use pathdyn_core::robot::Chain;
use support::dynamics::*;

/// Finite-difference step and the agreement expected of a central
/// difference (truncation ~ H^2, rounding ~ 1e-16 / H).
const H: f64 = 1e-5;
const FD_TOL: f64 = 1e-7;

fn axpy(q: &[f64], h: f64, d: &[f64]) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

fn jac(chain: &Chain, q: &[f64]) -> Matrix6xX<f64> {
    let mut j = Matrix6xX::zeros(0);
    tip_jacobian(chain, q, &mut j);
    j
}

/// `[v; w]` of the tip along `q + t qd` by central differences of the pose:
/// `v = (p(+h) - p(-h)) / 2h`, `w = log(R(+h) R(-h)ᵀ) / 2h`.
fn fd_twist(chain: &Chain, q: &[f64], qd: &[f64]) -> Vector6<f64> {
    let xp = tip_pose(chain, &axpy(q, H, qd));
    let xm = tip_pose(chain, &axpy(q, -H, qd));
    let v = (xp.translation.vector - xm.translation.vector) / (2.0 * H);
    let w = (xp.rotation * xm.rotation.inverse()).scaled_axis() / (2.0 * H);
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

#[test]
fn jacobian_and_its_derivative_match_finite_differences() {
    let mut rng = Rng::new(31);
    let mut count = 0;
    for (name, chain) in test_chains(&mut rng, 4) {
        let n = chain.dof();
        for _ in 0..20 {
            let (q, qd, _) = random_state(&mut rng, &chain);
            let qdv = nalgebra::DVector::from_column_slice(&qd);
            let j = jac(&chain, &q);
            let twist = &j * &qdv;
            let fd = fd_twist(&chain, &q, &qd);
            assert!((twist - fd).amax() < FD_TOL * (1.0 + fd.amax()), "{name}: J qd {twist} vs {fd}");
            // Jdot qd against d/dt (J(q + t qd) qd).
            let jdqd = tip_jacobian_dot_qd(&chain, &q, &qd);
            let fd_jd = (jac(&chain, &axpy(&q, H, &qd)) - jac(&chain, &axpy(&q, -H, &qd))) / (2.0 * H);
            let fd_jdqd = &fd_jd * &qdv;
            assert!((fd_jdqd - jdqd).amax() < FD_TOL * (1.0 + jdqd.amax()), "{name}: Jdot qd {jdqd} vs {fd_jdqd}");
            // The full Jdot matrix, and Jdot qd from it.
            let mut jd = Matrix6xX::zeros(0);
            tip_jacobian_dot(&chain, &q, &qd, &mut jd);
            assert_eq!(jd.ncols(), n);
            assert!((&jd - &fd_jd).amax() < FD_TOL * (1.0 + fd_jd.amax()), "{name}: Jdot {jd} vs {fd_jd}");
            assert!((&jd * &qdv - jdqd).amax() < 1e-12 * (1.0 + jdqd.amax()));
            count += 1;
        }
    }
    assert!(count >= 600);
}

/// The second derivative of the tip position along `q(t) = q + qd t + qdd t²/2`
/// is `J qdd + Jdot qd` (linear rows).
#[test]
fn tip_acceleration_is_j_qdd_plus_jdot_qd() {
    let mut rng = Rng::new(32);
    let h = 1e-4;
    for (name, chain) in test_chains(&mut rng, 3) {
        for _ in 0..10 {
            let (q, qd, qdd) = random_state(&mut rng, &chain);
            let p = |t: f64| {
                let qt: Vec<f64> = (0..q.len()).map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t).collect();
                tip_pose(&chain, &qt).translation.vector
            };
            let fd: Vector3<f64> = (p(h) - 2.0 * p(0.0) + p(-h)) / (h * h);
            let a = jac(&chain, &q) * nalgebra::DVector::from_column_slice(&qdd) + tip_jacobian_dot_qd(&chain, &q, &qd);
            let lin = Vector3::new(a[0], a[1], a[2]);
            assert!((lin - fd).norm() < 1e-4 * (1.0 + fd.norm()), "{name}: {lin} vs {fd}");
        }
    }
}

#[test]
fn body_poses_end_at_the_tip_pose() {
    let mut rng = Rng::new(33);
    for (name, chain) in test_chains(&mut rng, 3) {
        let mut poses = vec![Isometry3::identity(); chain.dof()];
        for _ in 0..10 {
            let (q, _, _) = random_state(&mut rng, &chain);
            body_poses(&chain, &q, &mut poses);
            let tip = poses[chain.dof() - 1] * chain.tip;
            let t2 = tip_pose(&chain, &q);
            assert!((tip.translation.vector - t2.translation.vector).norm() < 1e-12, "{name}");
            assert!(tip.rotation.angle_to(&t2.rotation) < 1e-12, "{name}");
        }
    }
}

/// The vertical arm's tip (problem-format convention, builtin.rs): at
/// `q = 0` straight up at the summed link lengths; with `q0 = 0` and joint 1
/// at +θ the first link tilts towards +x.
#[test]
fn vertical_arm_tip_positions() {
    let chain = vertical_arm(2);
    let p = tip_pose(&chain, &[0.0, 0.0, 0.0]).translation.vector;
    assert!((p - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-14);
    let t: f64 = 0.4;
    let p = tip_pose(&chain, &[0.0, t, -t]).translation.vector;
    assert!((p - Vector3::new(0.5 * t.sin(), 0.0, 0.5 * t.cos() + 0.5)).norm() < 1e-14, "{p}");
    let p = tip_pose(&chain, &[std::f64::consts::FRAC_PI_2, t, 0.0]).translation.vector;
    assert!((p - Vector3::new(0.0, t.sin(), t.cos())).norm() < 1e-14, "{p}");
}

/// The kinematics with prepared joint models give bit for bit what the
/// plain functions give.
#[test]
fn prepared_joint_models_change_nothing() {
    let mut rng = Rng::new(44);
    for (name, chain) in test_chains(&mut Rng::new(45), 2) {
        let model = KinematicModel::new(&chain);
        for _ in 0..10 {
            let (q, qd, _) = random_state(&mut rng, &chain);
            assert_eq!(tip_pose(&chain, &q), tip_pose_with(&chain, &model, &q), "{name}");
            let (mut j1, mut j2) = (Matrix6xX::zeros(0), Matrix6xX::zeros(0));
            tip_jacobian(&chain, &q, &mut j1);
            tip_jacobian_with(&chain, &model, &q, &mut j2);
            assert_eq!(j1, j2, "{name}");
            assert_eq!(
                tip_jacobian_dot_qd(&chain, &q, &qd),
                tip_jacobian_dot_qd_with(&chain, &model, &q, &qd),
                "{name}"
            );
        }
    }
}
