//! Joint reactions by the paper's route (all bodies free, all joint
//! constraints kept, eqs. 5-8 and 39) against the joint-space equations and
//! against Newton-Euler balances of the outboard bodies written here.
// Body and joint indices are the mathematics here; keep them explicit.
#![allow(clippy::needless_range_loop)]

mod support;

use nalgebra::{DVector, Matrix3, Vector3};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::paper::*;
use support::paper::arms_with;
use support::rng::SplitMix64 as Rng;

const G: f64 = 9.81;

fn arms(rng: &mut Rng) -> Vec<VerticalArm> {
    arms_with(rng, &[1, 2, 3, 5], 3)
}

fn v3(z: &DVector<f64>, at: usize) -> Vector3<f64> {
    z.fixed_rows::<3>(at).into_owned()
}

#[test]
fn joint_constraints_annihilate_the_joint_motions() {
    // eq. (8): Wᵀ J = 0; and Φ̈ = Wᵀ (J q̈ + J̇ q̇) + ŵ = 0 for every q̈.
    let mut rng = Rng(1);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..10 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let qdd = rng.vec(n, -5.0, 5.0);
            let (w, what) = paper_joint_constraints(&arm, &q, &qd).unwrap();
            assert_eq!(w.shape(), (6 * n, CONSTRAINTS_PER_JOINT * n));
            let j = paper_twist_jacobian(&arm, &q).unwrap();
            assert!((w.transpose() * &j).amax() < 1e-13);
            let zdd = &j * DVector::from_column_slice(&qdd) + paper_twist_velocity_product(&arm, &q, &qd).unwrap();
            let phidd = w.transpose() * zdd + &what;
            assert!(phidd.amax() < 1e-12 * (1.0 + what.amax()), "{phidd}");
            // independent constraints: W has full column rank
            let sv = w.svd(false, false).singular_values;
            assert!(sv.min() > 1e-3 * sv.max());
        }
    }
}

#[test]
fn body_accelerations_match_joint_space_forward_dynamics() {
    let mut rng = Rng(2);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..10 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let tau = rng.vec(n, -50.0, 50.0);
            let r = paper_joint_reactions(&arm, &q, &qd, &tau).unwrap();
            let mq = paper_mass_matrix(&arm, &q).unwrap();
            let rhs = DVector::from_column_slice(&tau)
                - paper_bias(&arm, &q, &qd).unwrap()
                - paper_gravity(&arm, &q).unwrap();
            let qdd = mq.cholesky().unwrap().solve(&rhs);
            let zdd =
                paper_twist_jacobian(&arm, &q).unwrap() * &qdd + paper_twist_velocity_product(&arm, &q, &qd).unwrap();
            assert!((&r.zdd - &zdd).amax() <= 1e-9 * (1.0 + zdd.amax()), "{} vs {}", r.zdd, zdd);
        }
    }
}

#[test]
fn reactions_balance_the_outboard_bodies() {
    // Outboard of joint j (bodies b >= j), with a_Cb, α_b the body
    // accelerations:  F_j = Σ m_b (a_Cb - g),
    //   N_j + τ_j a_j = Σ [Θ_b α_b + ω_b × Θ_b ω_b + (r_Cb - r_Jj) × m_b (a_Cb - g)],
    // a_0 = ẑ, a_j = ŷ' = (-sin q0, cos q0, 0); the couple N_j ⊥ a_j.
    let mut rng = Rng(3);
    let g = Vector3::new(0.0, 0.0, -G);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..10 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let tau = rng.vec(n, -50.0, 50.0);
            let r = paper_joint_reactions(&arm, &q, &qd, &tau).unwrap();
            let z = paper_twists(&arm, &q, &qd).unwrap();
            let com = paper_com_positions(&arm, &q).unwrap();
            let mb = paper_body_mass_matrix(&arm, &q).unwrap();
            let mass = |b: usize| if b == 0 { 0.0 } else { arm.links[b - 1].mass };
            let theta = |b: usize| -> Matrix3<f64> { mb.fixed_view::<3, 3>(6 * b + 3, 6 * b + 3).into_owned() };
            let y = Vector3::new(-q[0].sin(), q[0].cos(), 0.0);
            for j in 0..n {
                let joint = if j == 0 { Vector3::zeros() } else { joint_of(&arm, &q, j) };
                let mut f = Vector3::zeros();
                let mut m = Vector3::zeros();
                for b in j..n {
                    let lin = mass(b) * (v3(&r.zdd, 6 * b) - g);
                    let w = v3(&z, 6 * b + 3);
                    f += lin;
                    m += theta(b) * v3(&r.zdd, 6 * b + 3) + w.cross(&(theta(b) * w)) + (com[b] - joint).cross(&lin);
                }
                let axis = if j == 0 { Vector3::z() } else { y };
                let scale = 1.0 + f.amax() + m.amax();
                let rj = r.joints[j];
                assert!((rj.force - f).amax() <= 1e-9 * scale, "joint {j}: F {} vs {}", rj.force, f);
                assert!((rj.torque + tau[j] * axis - m).amax() <= 1e-9 * scale, "joint {j}: N {} vs {}", rj.torque, m);
                assert!(rj.torque.dot(&axis).abs() <= 1e-9 * scale);
            }
        }
    }
}

/// Joint point j (j >= 1) from the tip-position function of an arm cut
/// after link j-1: r_Jj = Σ_{k<j} l_k e_k.
fn joint_of(arm: &VerticalArm, q: &[f64], j: usize) -> Vector3<f64> {
    let cut = VerticalArm { base_inertia: arm.base_inertia, links: arm.links[..j - 1].to_vec() };
    paper_tip_position(&cut, &q[..j]).unwrap()
}

#[test]
fn holding_the_stretched_arm_by_hand() {
    // Default arm stretched along +x at rest, drives holding it (τ = g(q)):
    // bearings carry the weights; the turret bearing carries the tipping
    // moment Σ m g x_C = 10 g 0.25 + 6 g 0.75 about -ŷ.
    let arm = VerticalArm::default();
    let q = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
    let tau = paper_gravity(&arm, &q).unwrap();
    let moment = G * (10.0 * 0.25 + 6.0 * 0.75);
    assert!((tau[1] + moment).abs() < 1e-12);
    let r = paper_joint_reactions(&arm, &q, &[0.0; 3], tau.as_slice()).unwrap();
    assert!(r.zdd.amax() < 1e-12);
    let up = |m: f64| Vector3::new(0.0, 0.0, m * G);
    assert!((r.joints[0].force - up(16.0)).amax() < 1e-11);
    assert!((r.joints[1].force - up(16.0)).amax() < 1e-11);
    assert!((r.joints[2].force - up(6.0)).amax() < 1e-11);
    assert!((r.joints[0].torque - Vector3::new(0.0, -moment, 0.0)).amax() < 1e-11, "{}", r.joints[0].torque);
    assert!(r.joints[1].torque.amax() < 1e-11);
    assert!(r.joints[2].torque.amax() < 1e-11);
}
