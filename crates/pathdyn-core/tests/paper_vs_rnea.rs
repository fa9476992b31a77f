//! The paper's inertial-frame formulation (robot::paper) against the
//! recursive algorithms (robot::dynamics, robot::kinematics) on random states
//! of random vertical arms with 1, 2, 3 and 5 links. The two share no code:
//! paper.rs builds everything from the arm's parameters, the recursions from
//! the `Chain` that `VerticalArm::chain` makes.

mod support;

use nalgebra::{DMatrix, DVector, Matrix6xX, Point3};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::dynamics::{coriolis_torques, crba, forward_dynamics, gravity_torques, rnea, Workspace};
use pathdyn_core::robot::kinematics::{body_poses, tip_jacobian, tip_pose};
use pathdyn_core::robot::paper::*;
use support::paper::arms_with;
use support::rng::SplitMix64 as Rng;

/// Relative agreement asked of two exact formulations in f64.
const REL: f64 = 1e-10;

/// The arms: the default one, then 5 random ones per link count.
fn arms() -> Vec<VerticalArm> {
    arms_with(&mut Rng(2024), &[1, 2, 3, 5], 5)
}

/// Random states per arm (so several hundred states in all).
const STATES: usize = 40;

fn close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().chain(a).fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= REL * scale, "{what}[{i}]: paper {x} vs recursive {y} (scale {scale})");
    }
}

#[test]
fn inverse_dynamics_agrees_with_rnea() {
    let mut rng = Rng(1);
    for arm in arms() {
        let chain = arm.chain();
        let n = chain.dof();
        assert_eq!(n, arm.links.len() + 1);
        let mut ws = Workspace::new(&chain);
        let mut tau = vec![0.0; n];
        for _ in 0..STATES {
            let q = rng.vec(n, -3.2, 3.2);
            let qd = rng.vec(n, -3.0, 3.0);
            let qdd = rng.vec(n, -6.0, 6.0);
            rnea(&chain, &mut ws, &q, &qd, &qdd, &mut tau);
            let paper = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            close(paper.as_slice(), &tau, "tau");
        }
    }
}

#[test]
fn mass_matrix_agrees_with_crba() {
    let mut rng = Rng(2);
    for arm in arms() {
        let chain = arm.chain();
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let mut m = DMatrix::zeros(n, n);
        for _ in 0..STATES {
            let q = rng.vec(n, -3.2, 3.2);
            crba(&chain, &mut ws, &q, &mut m);
            let paper = paper_mass_matrix(&arm, &q).unwrap();
            close(paper.as_slice(), m.as_slice(), "M");
        }
    }
}

#[test]
fn gravity_coriolis_and_forward_dynamics_agree() {
    let mut rng = Rng(3);
    for arm in arms() {
        let chain = arm.chain();
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let (mut g, mut c, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for _ in 0..STATES {
            let q = rng.vec(n, -3.2, 3.2);
            let qd = rng.vec(n, -3.0, 3.0);
            gravity_torques(&chain, &mut ws, &q, &mut g);
            close(paper_gravity(&arm, &q).unwrap().as_slice(), &g, "g");
            coriolis_torques(&chain, &mut ws, &q, &qd, &mut c);
            close(paper_bias(&arm, &q, &qd).unwrap().as_slice(), &c, "C qd");
            // forward dynamics: M_q⁻¹ (τ - h - g) from the paper's terms
            let tau = rng.vec(n, -50.0, 50.0);
            forward_dynamics(&chain, &mut ws, &q, &qd, &tau, &mut qdd);
            let mq = paper_mass_matrix(&arm, &q).unwrap();
            let rhs = DVector::from_column_slice(&tau)
                - paper_bias(&arm, &q, &qd).unwrap()
                - paper_gravity(&arm, &q).unwrap();
            let paper_qdd = mq.cholesky().expect("M_q is positive definite").solve(&rhs);
            close(paper_qdd.as_slice(), &qdd, "qdd");
        }
    }
}

#[test]
fn kinematics_agree_with_body_poses_and_tip_jacobian() {
    let mut rng = Rng(4);
    for arm in arms() {
        let chain = arm.chain();
        let n = chain.dof();
        let mut poses = vec![nalgebra::Isometry3::identity(); n];
        let mut jt = Matrix6xX::zeros(n);
        for _ in 0..STATES {
            let q = rng.vec(n, -3.2, 3.2);
            let qd = rng.vec(n, -3.0, 3.0);
            body_poses(&chain, &q, &mut poses);
            let rot = paper_rotations(&arm, &q).unwrap();
            let com = paper_com_positions(&arm, &q).unwrap();
            for b in 0..n {
                let r = poses[b].rotation.to_rotation_matrix();
                close(rot[b].as_slice(), r.matrix().as_slice(), "A_IB");
                let c = poses[b].transform_point(&Point3::from(chain.bodies[b].com));
                close(com[b].as_slice(), c.coords.as_slice(), "r_C");
            }
            let tip = tip_pose(&chain, &q);
            let ptip = paper_tip_position(&arm, &q).unwrap();
            close(ptip.as_slice(), tip.translation.vector.as_slice(), "tip");
            // tip twist from the last body's twist: v_tip = v_Cn + ω_n × (r_tip - r_Cn)
            tip_jacobian(&chain, &q, &mut jt);
            let z = paper_twists(&arm, &q, &qd).unwrap();
            let last = n - 1;
            let v = z.fixed_rows::<3>(6 * last).into_owned();
            let w = z.fixed_rows::<3>(6 * last + 3).into_owned();
            let v_tip = v + w.cross(&(ptip - com[last]));
            let rec = &jt * DVector::from_column_slice(&qd);
            close(v_tip.as_slice(), rec.fixed_rows::<3>(0).into_owned().as_slice(), "v_tip");
            close(w.as_slice(), rec.fixed_rows::<3>(3).into_owned().as_slice(), "w_tip");
        }
    }
}
