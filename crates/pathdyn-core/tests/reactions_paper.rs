//! Joint reactions two ways on the vertical arm with 2 and 3 links: the RNEA
//! backward pass (robot::reactions) against the paper's route (robot::paper:
//! all bodies free in z space, every joint constraint kept, the KKT system
//! of eqs. 5-7 solved for the multipliers, f^c = -W lambda).
//!
//! The paper's reaction of joint j is, in world axes, the constraint force on
//! the child at the joint point and the constraint couple (perpendicular to
//! the axis); the drive torque tau_j along the axis comes on top. Ours is the
//! whole wrench in body j's frame about body j's origin (the joint point), so
//! it is rotated to world axes with the body pose, and the couple plus
//! tau_j z_j is compared with our moment.
#![allow(clippy::needless_range_loop)]

mod support;

use nalgebra::{Isometry3, Vector3};
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::dynamics::{rnea, Workspace};
use pathdyn_core::robot::kinematics::body_poses;
use pathdyn_core::robot::paper::paper_joint_reactions;
use pathdyn_core::robot::reactions::{joint_wrenches, BearingLoads, ReactionWorkspace};
use support::rng::SplitMix64 as Rng;

/// Agreement asked by the issue: the KKT solve by LU and the recursion differ
/// by rounding only, amplified by the KKT matrix's conditioning.
const REL: f64 = 1e-9;

fn arms() -> Vec<VerticalArm> {
    let mut three = VerticalArm::default();
    three.links.push(Link { length: 0.35, com: 0.12, mass: 3.0, inertia: Some(0.04) });
    let other = VerticalArm {
        base_inertia: 1.3,
        links: vec![
            Link { length: 0.7, com: 0.4, mass: 8.0, inertia: Some(0.3) },
            Link { length: 0.45, com: 0.3, mass: 2.5, inertia: None },
        ],
    };
    vec![VerticalArm::default(), other, three]
}

#[test]
fn rnea_reactions_equal_the_paper_multipliers_on_2_and_3_link_arms() {
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for arm in arms() {
        let chain = arm.chain();
        let n = chain.dof();
        assert!(n == 3 || n == 4);
        let mut ws = ReactionWorkspace::new(&chain);
        let mut dws = Workspace::new(&chain);
        let mut w = vec![[0.0; 6]; n];
        let mut tau = vec![0.0; n];
        let mut poses = vec![Isometry3::identity(); n];
        for k in 0..30 {
            // Include rest (statics) and pure speed states.
            let q = rng.vec(n, -3.0, 3.0);
            let qd = if k % 5 == 0 { vec![0.0; n] } else { rng.vec(n, -2.0, 2.0) };
            let qdd = if k % 7 == 0 { vec![0.0; n] } else { rng.vec(n, -5.0, 5.0) };
            joint_wrenches(&chain, &mut ws, &q, &qd, &qdd, &mut w);
            rnea(&chain, &mut dws, &q, &qd, &qdd, &mut tau);
            let paper = paper_joint_reactions(&arm, &q, &qd, &tau).unwrap();
            assert_eq!(paper.joints.len(), n);
            body_poses(&chain, &q, &mut poses);
            let scale = w.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for j in 0..n {
                let rot = poses[j].rotation;
                let f = rot * Vector3::new(w[j][0], w[j][1], w[j][2]);
                let m = rot * Vector3::new(w[j][3], w[j][4], w[j][5]);
                let z = rot * chain.joints[j].axis.into_inner();
                let pj = &paper.joints[j];
                let m_paper = pj.torque + z * tau[j];
                let e = (f - pj.force).amax().max((m - m_paper).amax()) / scale;
                assert!(
                    e <= REL,
                    "{n} joints, state {k}, joint {j}: relative error {e:.3e}\n force {f} vs {}\n moment {m} vs {m_paper}",
                    pj.force
                );
                worst = worst.max(e);
                // The paper's couple is the bending moment of the bearing.
                let b = BearingLoads::of(&chain.joints[j].axis, &w[j]);
                assert!((b.bending_norm() - pj.torque.norm()).abs() <= REL * scale);
            }
        }
    }
    eprintln!("RNEA reactions vs paper KKT multipliers: worst relative error {worst:.3e}");
}
