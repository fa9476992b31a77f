//! The projection tau = a sdd + b sd^2 + c against inverse dynamics at the
//! path's speeds and accelerations, against the seed's own formulation
//! (eqs. 9-11), and the tip-constraint forces (eq. 12) against the Lagrange
//! multiplier of the constrained equations (eqs. 5-7) solved independently.

use nalgebra::Vector3;
use pathdyn_core::ik;
use pathdyn_core::path::{CartesianPath, JointPath};
use pathdyn_core::projection::coefficients;
use pathdyn_core::projection::constraint::constraint_forces;
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::dynamics::{rnea, Workspace};
use pathdyn_core::robot::paper::{
    paper_constraint_coefficients, paper_constraint_multiplier, paper_constraint_projector, paper_inverse_dynamics,
    paper_path_coefficients, paper_tip_constraint,
};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::Chain;
use std::path::Path;

/// A small deterministic generator (xorshift64*), so that the test needs no
/// extra crate and always draws the same numbers.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random joint path: a spline through 6 random waypoints.
fn random_joint_path(rng: &mut Rng, n: usize) -> JointPath {
    let s: Vec<f64> = (0..6).map(|k| k as f64 * 0.2).collect();
    let q: Vec<Vec<f64>> = s.iter().map(|_| (0..n).map(|_| rng.range(-1.5, 1.5)).collect()).collect();
    JointPath::new(&s, &q).unwrap()
}

fn robots() -> Vec<(String, Chain)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut out = vec![
        ("ur5".to_string(), load_chain(&dir.join("ur5.urdf"), None, Some("tool0")).unwrap()),
        ("panda".to_string(), load_chain(&dir.join("panda.urdf"), None, Some("panda_hand_tcp")).unwrap()),
    ];
    for links in [1usize, 2, 3, 5] {
        out.push((format!("arm{links}"), arm(links).chain()));
    }
    out
}

fn arm(links: usize) -> VerticalArm {
    VerticalArm {
        base_inertia: 0.5,
        links: (0..links)
            .map(|k| Link { length: 0.5 - 0.05 * k as f64, com: 0.2, mass: 10.0 - k as f64, inertia: None })
            .collect(),
    }
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1.0)
}

#[test]
fn tau_from_a_b_c_equals_inverse_dynamics_at_path_speeds() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (name, chain) in robots() {
        let n = chain.dof();
        let path = random_joint_path(&mut rng, n);
        let coeffs = coefficients(&chain, path.sample(60).unwrap());
        let mut ws = Workspace::new(&chain);
        let (mut tau_id, mut tau_abc) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for i in 0..coeffs.points() {
            let (sd, sdd) = (rng.range(0.0, 3.0), rng.range(-5.0, 5.0));
            let j = &coeffs.joints;
            let qd: Vec<f64> = j.dq.row(i).iter().map(|d| d * sd).collect();
            let qdd: Vec<f64> = (0..n).map(|k| j.ddq.row(i)[k] * sd * sd + j.dq.row(i)[k] * sdd).collect();
            rnea(&chain, &mut ws, j.q.row(i), &qd, &qdd, &mut tau_id);
            coeffs.torque(i, sdd, sd * sd, &mut tau_abc);
            let scale = tau_id.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            for k in 0..n {
                worst = worst.max(rel(tau_abc[k], tau_id[k], scale));
            }
        }
        assert!(worst < 1e-10, "{name}: worst relative difference {worst:e}");
    }
}

#[test]
fn a_b_c_equal_the_seeds_formulation() {
    let mut rng = Rng(42);
    for links in [1usize, 2, 3, 5] {
        let arm = arm(links);
        let chain = arm.chain();
        let path = random_joint_path(&mut rng, links + 1);
        let coeffs = coefficients(&chain, path.sample(40).unwrap());
        for i in 0..coeffs.points() {
            let j = &coeffs.joints;
            let (pa, pb, pc) = paper_path_coefficients(&arm, j.q.row(i), j.dq.row(i), j.ddq.row(i)).unwrap();
            let scale = pb.amax().max(pc.amax()).max(2.0 * pa.amax());
            for k in 0..=links {
                // The seed's A is a/2 (ERRATA.md).
                assert!(rel(coeffs.a.row(i)[k], 2.0 * pa[k], scale) < 1e-10, "{links} links, a[{k}] at {i}");
                assert!(rel(coeffs.b.row(i)[k], pb[k], scale) < 1e-10, "{links} links, b[{k}] at {i}");
                assert!(rel(coeffs.c.row(i)[k], pc[k], scale) < 1e-10, "{links} links, c[{k}] at {i}");
            }
        }
    }
}

#[test]
fn tip_constraint_forces_equal_the_lagrange_multiplier_of_the_constrained_equations() {
    let arm = VerticalArm::default();
    let chain = arm.chain();
    // A horizontal circle at z = 0.3: the tip is held at constant height.
    let path = CartesianPath::circle([0.5, 0.1, 0.3], 0.2, [0.0, 0.0, 1.0], 0.0, 1.0).unwrap();
    let cart = path.sample(120).unwrap();
    let r0 = path.eval(0.0).r;
    let rho = (r0[0] * r0[0] + r0[1] * r0[1]).sqrt();
    let c2 = (rho * rho + r0[2] * r0[2] - 0.5) / 0.5;
    let q2 = c2.acos();
    let seed = [r0[1].atan2(r0[0]), rho.atan2(r0[2]) - (0.5 * q2.sin()).atan2(0.5 + 0.5 * q2.cos()), q2];
    let joints = ik::vertical_arm_closed_form(&arm, &cart, &seed).unwrap();
    let coeffs = coefficients(&chain, joints);
    let cf = constraint_forces(&chain, &coeffs, &[Vector3::z()]).unwrap();
    let mut rng = Rng(7);
    for i in 0..coeffs.points() {
        let j = &coeffs.joints;
        let (q, dq, ddq) = (j.q.row(i), j.dq.row(i), j.ddq.row(i));
        // Against the seed's eq. (12) coefficients.
        let (beta, gamma) = paper_constraint_coefficients(&arm, q, dq, ddq).unwrap();
        let scale = beta.amax().max(gamma.amax());
        for k in 0..3 {
            assert!(rel(cf.beta.row(i)[k], beta[k], scale) < 1e-8, "beta[{k}] at {i}");
            assert!(rel(cf.gamma.row(i)[k], gamma[k], scale) < 1e-8, "gamma[{k}] at {i}");
        }
        // Against the KKT system of eqs. (5)-(7): the drives supply the part
        // (I - P) tau_needed; the constraint's torques -W lambda must then
        // be beta sd^2 + gamma, and the joints must move along the path.
        let (sd, sdd) = (rng.range(0.1, 2.0), rng.range(-3.0, 3.0));
        let qd: Vec<f64> = dq.iter().map(|d| d * sd).collect();
        let qdd: Vec<f64> = (0..3).map(|k| ddq[k] * sd * sd + dq[k] * sdd).collect();
        let needed = paper_inverse_dynamics(&arm, q, &qd, &qdd).unwrap();
        let p = paper_constraint_projector(&arm, q).unwrap();
        let drive = &needed - &p * &needed;
        let (qdd_kkt, lambda) = paper_constraint_multiplier(&arm, q, &qd, drive.as_slice()).unwrap();
        let (w, _) = paper_tip_constraint(&arm, q, &qd).unwrap();
        for k in 0..3 {
            let ours = cf.beta.row(i)[k] * sd * sd + cf.gamma.row(i)[k];
            let fc_kkt = -w[k] * lambda;
            let scale = needed.amax();
            assert!(rel(ours, fc_kkt, scale) < 1e-8, "f^c[{k}] at {i}: {ours} vs {fc_kkt}");
            assert!(rel(qdd_kkt[k], qdd[k], qdd.iter().fold(0.0f64, |m, v| m.max(v.abs()))) < 1e-8, "qdd[{k}] at {i}");
        }
        // The tip force: our lambda is the force the constraint exerts on the
        // tip along +z, the seed's lambda has the opposite sign (f^c = -W lambda).
        let ours = cf.lambda_beta.row(i)[0] * sd * sd + cf.lambda_gamma.row(i)[0];
        assert!(rel(ours, -lambda, lambda.abs()) < 1e-8, "lambda at {i}: {ours} vs {}", -lambda);
    }
}
