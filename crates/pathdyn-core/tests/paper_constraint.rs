//! The tip-height constraint (eqs. 5-7, 12, 37) along a horizontal circle of
//! the default arm: the direct KKT solve against the projected coefficients
//! of eq. (12).

mod support;

use nalgebra::{DMatrix, DVector, Vector3};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::paper::*;
use support::rng::SplitMix64 as Rng;

const CENTER: [f64; 3] = [0.55, 0.1, 0.3];
const RADIUS: f64 = 0.2;

/// The horizontal circle by arc length.
fn circle(s: f64) -> Vector3<f64> {
    let phi = s / RADIUS;
    Vector3::new(CENTER[0] + RADIUS * phi.cos(), CENTER[1] + RADIUS * phi.sin(), CENTER[2])
}

/// Closed-form IK of the base + two-link arm (elbow q2 > 0). With
/// `ρ = sqrt(x² + y²)`: ρ = l1 sin q1 + l2 sin(q1+q2), z = l1 cos q1 + l2 cos(q1+q2),
/// the planar two-link arm with angles measured from the vertical.
fn ik(arm: &VerticalArm, p: Vector3<f64>) -> [f64; 3] {
    let (l1, l2) = (arm.links[0].length, arm.links[1].length);
    let q0 = p.y.atan2(p.x);
    let rho = p.x.hypot(p.y);
    let c2 = (rho * rho + p.z * p.z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = c2.acos();
    let q1 = rho.atan2(p.z) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    [q0, q1, q2]
}

/// q, q', q'' at s; derivatives by eighth-order central differences.
fn joint_path(arm: &VerticalArm, s: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let h = 3e-3;
    let c1 = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    let c2 = [8.0 / 5.0, -1.0 / 5.0, 8.0 / 315.0, -1.0 / 560.0];
    let q = ik(arm, circle(s));
    let mut dq = [0.0; 3];
    let mut ddq = [0.0; 3];
    for i in 0..3 {
        ddq[i] = -205.0 / 72.0 * q[i] / (h * h);
    }
    for k in 0..4 {
        let t = (k + 1) as f64 * h;
        let (qp, qm) = (ik(arm, circle(s + t)), ik(arm, circle(s - t)));
        for i in 0..3 {
            dq[i] += c1[k] * (qp[i] - qm[i]) / h;
            ddq[i] += c2[k] * (qp[i] + qm[i]) / (h * h);
        }
    }
    (q, dq, ddq)
}

#[test]
fn ik_reaches_the_circle_at_constant_height() {
    let arm = VerticalArm::default();
    for k in 0..50 {
        let s = k as f64 * 2.0 * std::f64::consts::PI * RADIUS / 50.0;
        let (q, dq, ddq) = joint_path(&arm, s);
        let tip = paper_tip_position(&arm, &q).unwrap();
        assert!((tip - circle(s)).norm() < 1e-14);
        // the path keeps Φ = 0: Wᵀ q' = 0 and Wᵀ q'' + ŵ(q') = 0
        let (w, what) = paper_tip_constraint(&arm, &q, &dq).unwrap();
        let dqv = DVector::from_column_slice(&dq);
        assert!(w.dot(&dqv).abs() < 1e-10, "W^T q' = {}", w.dot(&dqv));
        assert!((w.dot(&DVector::from_column_slice(&ddq)) + what).abs() < 1e-8);
        // unit speed along the arc
        let j = paper_tip_position(&arm, &ik(&arm, circle(s + 1e-6))).unwrap()
            - paper_tip_position(&arm, &ik(&arm, circle(s - 1e-6))).unwrap();
        assert!((j.norm() / 2e-6 - 1.0).abs() < 1e-6);
    }
}

#[test]
fn kkt_constraint_force_equals_eq12_coefficients() {
    let arm = VerticalArm::default();
    let mut rng = Rng(42);
    let n = 3;
    for k in 0..40 {
        let s = k as f64 * 2.0 * std::f64::consts::PI * RADIUS / 40.0 + 0.01;
        let (q, dq, ddq) = joint_path(&arm, s);
        let (beta, gamma) = paper_constraint_coefficients(&arm, &q, &dq, &ddq).unwrap();
        let p = paper_constraint_projector(&arm, &q).unwrap();
        let (a2, b, c) = paper_path_coefficients(&arm, &q, &dq, &ddq).unwrap();
        let a = &a2 * 2.0;
        // P is a projector and P a = 0 on the constraint (Wᵀ q' = 0)
        assert!((&p * &p - &p).amax() < 1e-12);
        assert!((&p * &a).amax() <= 1e-9 * (1.0 + a.amax()), "P a = {}", &p * &a);
        // β = P b, γ = P c (b holds q'' where β holds -ŵ: Wᵀ q'' = -ŵ on the path)
        assert!((&p * &b - &beta).amax() <= 1e-8 * (1.0 + b.amax()));
        assert!((&p * &c - &gamma).amax() <= 1e-12 * (1.0 + c.amax()));
        for _ in 0..5 {
            let sd = rng.uniform(0.0, 2.0);
            let sdd = rng.uniform(-5.0, 5.0);
            let qd: Vec<f64> = dq.iter().map(|v| v * sd).collect();
            let qdd: Vec<f64> = (0..n).map(|i| dq[i] * sdd + ddq[i] * sd * sd).collect();
            let needed = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            let drive = (DMatrix::identity(n, n) - &p) * &needed;
            let (qdd_kkt, lambda) = paper_constraint_multiplier(&arm, &q, &qd, drive.as_slice()).unwrap();
            let scale = 1.0 + needed.amax();
            let qdd_path = DVector::from_column_slice(&qdd);
            assert!(
                (&qdd_kkt - &qdd_path).amax() <= 1e-8 * (1.0 + qdd_path.amax()),
                "s = {s}: KKT qdd {qdd_kkt} vs path {qdd_path}"
            );
            // f^c = -W λ (eq. 5) equals β ṡ² + γ (eq. 12, as read in robot::paper)
            let (w, _) = paper_tip_constraint(&arm, &q, &qd).unwrap();
            let fc = -(&w * lambda);
            let fc12 = &beta * (sd * sd) + &gamma;
            assert!((&fc - &fc12).amax() <= 1e-8 * scale, "s = {s}: f^c {fc} vs eq. 12 {fc12}");
            // and it is P τ_needed, the part the drives do not give
            assert!((&fc - &p * &needed).amax() <= 1e-8 * scale);
            // drives giving all of τ_needed leave the constraint idle
            let (qdd_full, lambda_full) = paper_constraint_multiplier(&arm, &q, &qd, needed.as_slice()).unwrap();
            assert!((&qdd_full - &qdd_path).amax() <= 1e-8 * (1.0 + qdd_path.amax()));
            assert!((&w * lambda_full).amax() <= 1e-8 * scale);
        }
    }
}

#[test]
fn kkt_solution_satisfies_the_constrained_equations() {
    // any torques: M q̈ + h + g - τ = -W λ = f^c and Wᵀ q̈ + ŵ = 0
    let arm = VerticalArm::default();
    let mut rng = Rng(7);
    for _ in 0..100 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5)];
        let qd = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        let tau = [rng.uniform(-25.0, 25.0), rng.uniform(-120.0, 120.0), rng.uniform(-40.0, 40.0)];
        let (w, what) = paper_tip_constraint(&arm, &q, &qd).unwrap();
        if w.norm() < 0.05 {
            continue; // near the degenerate straight poses
        }
        let (qdd, lambda) = paper_constraint_multiplier(&arm, &q, &qd, &tau).unwrap();
        let free = paper_inverse_dynamics(&arm, &q, &qd, qdd.as_slice()).unwrap();
        let res = free - DVector::from_column_slice(&tau) + &w * lambda;
        assert!(res.amax() < 1e-9 * 120.0, "{res}");
        assert!((w.dot(&qdd) + what).abs() < 1e-9 * (1.0 + qdd.amax()));
    }
}

#[test]
fn off_constraint_path_is_rejected() {
    let arm = VerticalArm::default();
    let (q, dq, ddq) = joint_path(&arm, 0.3);
    // a joint direction that changes the tip height
    let bad_dq = [dq[0], dq[1] + 0.5, dq[2]];
    assert!(matches!(
        paper_constraint_coefficients(&arm, &q, &bad_dq, &ddq),
        Err(PaperError::PathOffConstraint { .. })
    ));
    let bad_ddq = [ddq[0], ddq[1] + 1.0, ddq[2]];
    assert!(matches!(
        paper_constraint_coefficients(&arm, &q, &dq, &bad_ddq),
        Err(PaperError::PathOffConstraint { .. })
    ));
}
