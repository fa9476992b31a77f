//! Joint reaction wrenches (robot::reactions) against independent references:
//! Pinocchio's `data.f` (scripts/gen_pinocchio_reference.py), statics written
//! here from body poses and masses, the RNEA torques, and the state-level
//! wrenches for the path projection.
#![allow(clippy::needless_range_loop)]

mod support;

use nalgebra::{Isometry3, Vector3};
use pathdyn_core::path::JointSamples;
use pathdyn_core::robot::dynamics::{rnea, Workspace};
use pathdyn_core::robot::kinematics::body_poses;
use pathdyn_core::robot::reactions::*;
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::Chain;
use pathdyn_core::JointSeries;
use serde_json::Value;
use std::path::PathBuf;
use support::dynamics::{random_chain, random_state, test_chains, vertical_arm, Rng};

/// Relative agreement with Pinocchio: the data has 12 significant digits,
/// the two RNEAs differ only by rounding.
const REL_PIN: f64 = 1e-9;
/// Relative agreement of two computations in this library that differ only
/// in the order of floating-point operations (a few hundred ulps at most).
const REL_SAME: f64 = 1e-11;

fn rel_err(a: &[[f64; 6]], b: &[[f64; 6]]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let err = a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    err / scale
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn pinocchio(name: &str) -> f64 {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(dir.join("tests/data/pinocchio").join(format!("{name}.json"))).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let s = |k: &str| doc[k].as_str().unwrap().to_string();
    let chain = load_chain(&dir.join("../..").join(s("urdf")), Some(&s("base")), Some(&s("tip"))).unwrap();
    let names: Vec<&str> = doc["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(chain.joint_names(), names, "joint order must be Pinocchio's");
    let n = chain.dof();
    let mut ws = ReactionWorkspace::new(&chain);
    let mut out = vec![[0.0; 6]; n];
    let mut worst = 0.0f64;
    let states = doc["states"].as_array().unwrap();
    assert!(states.len() >= 10);
    for (k, st) in states.iter().enumerate() {
        let (q, qd, qdd) = (vector(&st["q"]), vector(&st["qd"]), vector(&st["qdd"]));
        let reference: Vec<[f64; 6]> = st["joint_wrench"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let v = vector(r);
                std::array::from_fn(|i| v[i])
            })
            .collect();
        assert_eq!(reference.len(), n);
        joint_wrenches(&chain, &mut ws, &q, &qd, &qdd, &mut out);
        let e = rel_err(&out, &reference);
        assert!(e <= REL_PIN, "{name} state {k}: relative error {e:.3e}\n ours {out:?}\n pin  {reference:?}");
        worst = worst.max(e);
    }
    eprintln!("{name}: worst relative error against pinocchio data.f: {worst:.3e}");
    worst
}

#[test]
fn ur5_wrenches_match_pinocchio() {
    pinocchio("ur5");
}

#[test]
fn panda_wrenches_match_pinocchio() {
    pinocchio("panda");
}

#[test]
fn vertical_arm_wrenches_match_pinocchio() {
    pinocchio("vertical_arm");
}

/// World centre of mass of every body and the world pose of every body frame.
fn coms(chain: &Chain, q: &[f64]) -> (Vec<Isometry3<f64>>, Vec<Vector3<f64>>) {
    let mut poses = vec![Isometry3::identity(); chain.dof()];
    body_poses(chain, q, &mut poses);
    let c = poses.iter().zip(&chain.bodies).map(|(p, b)| p.transform_point(&b.com.into()).coords).collect();
    (poses, c)
}

#[test]
fn at_rest_each_joint_carries_the_weight_beyond_it() {
    let mut rng = Rng::new(91);
    let mut chains = test_chains(&mut rng, 3);
    chains.push(("prismatic-heavy chain".into(), random_chain(&mut rng, 6, 0.7)));
    let mut worst = 0.0f64;
    for (name, chain) in &chains {
        let n = chain.dof();
        let mut ws = ReactionWorkspace::new(chain);
        let mut out = vec![[0.0; 6]; n];
        for _ in 0..5 {
            let (q, _, _) = random_state(&mut rng, chain);
            let zero = vec![0.0; n];
            joint_wrenches(chain, &mut ws, &q, &zero, &zero, &mut out);
            let (poses, c) = coms(chain, &q);
            for j in 0..n {
                // Statics of the subtree beyond joint j: the parent holds up
                // its weight, F = -M g, and the moment about body j's origin
                // o_j balances the weights' moments, N = Σ (c_k - o_j) × (-m_k g).
                let o = poses[j].translation.vector;
                let mut f = Vector3::zeros();
                let mut m = Vector3::zeros();
                for k in j..n {
                    let w = -chain.gravity * chain.bodies[k].mass;
                    f += w;
                    m += (c[k] - o).cross(&w);
                }
                let rot = poses[j].rotation;
                let f_world = rot * Vector3::new(out[j][0], out[j][1], out[j][2]);
                let m_world = rot * Vector3::new(out[j][3], out[j][4], out[j][5]);
                let scale = f.norm().max(m.norm());
                let e = (f_world - f).norm().max((m_world - m).norm()) / scale;
                assert!(e < REL_SAME, "{name} joint {j}: relative error {e:.3e}: {f_world} vs {f}, {m_world} vs {m}");
                worst = worst.max(e);
            }
        }
    }
    eprintln!("static check: worst relative error {worst:.3e}");
}

#[test]
fn driven_component_is_the_rnea_torque() {
    let mut rng = Rng::new(92);
    let mut chains = test_chains(&mut rng, 3);
    chains.push(("prismatic-heavy chain".into(), random_chain(&mut rng, 6, 0.7)));
    let mut worst = 0.0f64;
    for (name, chain) in &chains {
        let n = chain.dof();
        let mut ws = ReactionWorkspace::new(chain);
        let mut dws = Workspace::new(chain);
        let mut out = vec![[0.0; 6]; n];
        let mut tau = vec![0.0; n];
        for _ in 0..10 {
            let (q, qd, qdd) = random_state(&mut rng, chain);
            joint_wrenches(chain, &mut ws, &q, &qd, &qdd, &mut out);
            rnea(chain, &mut dws, &q, &qd, &qdd, &mut tau);
            let scale = tau.iter().fold(1e-300f64, |m, t| m.max(t.abs()));
            for j in 0..n {
                let jt = &chain.joints[j];
                let d = driven_component(jt.kind, &jt.axis, &out[j]);
                let e = (d - tau[j]).abs() / scale;
                assert!(e < REL_SAME, "{name} joint {j}: driven {d} vs rnea {}", tau[j]);
                worst = worst.max(e);
                let l = BearingLoads::of(&jt.axis, &out[j]);
                let axial =
                    if jt.kind == pathdyn_core::robot::JointKind::Prismatic { l.axial_force } else { l.axial_moment };
                assert!(
                    (axial - d).abs() <= 1e-12 * scale,
                    "{name}: bearing split disagrees with the driven component"
                );
            }
        }
    }
    eprintln!("driven component vs rnea: worst relative error {worst:.3e}");
}

#[test]
fn path_projection_matches_wrenches_at_path_speeds() {
    let mut rng = Rng::new(93);
    let mut chains = test_chains(&mut rng, 2);
    chains.push(("prismatic-heavy chain".into(), random_chain(&mut rng, 6, 0.7)));
    let mut worst = 0.0f64;
    for (name, chain) in &chains {
        let n = chain.dof();
        let mut ws = ReactionWorkspace::new(chain);
        let (mut al, mut be, mut ga, mut w) =
            (vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n]);
        for _ in 0..8 {
            let (q, dq, ddq) = random_state(&mut rng, chain);
            path_reaction_coefficients(chain, &mut ws, &q, &dq, &ddq, &mut al, &mut be, &mut ga);
            let sd = rng.uniform(0.0, 3.0);
            let sdd = rng.uniform(-5.0, 5.0);
            let qd: Vec<f64> = dq.iter().map(|d| d * sd).collect();
            let qdd: Vec<f64> = (0..n).map(|k| dq[k] * sdd + ddq[k] * sd * sd).collect();
            joint_wrenches(chain, &mut ws, &q, &qd, &qdd, &mut w);
            let proj: Vec<[f64; 6]> =
                (0..n).map(|j| std::array::from_fn(|r| al[j][r] * sdd + be[j][r] * sd * sd + ga[j][r])).collect();
            let e = rel_err(&proj, &w);
            assert!(e < REL_SAME, "{name}: projection off by {e:.3e}");
            worst = worst.max(e);
            // gamma alone is the state at rest, alpha the pure acceleration part.
            let zero = vec![0.0; n];
            joint_wrenches(chain, &mut ws, &q, &zero, &zero, &mut w);
            assert!(rel_err(&ga, &w) < REL_SAME, "{name}: gamma is not the static wrench");
        }
    }
    eprintln!("path projection vs state wrenches: worst relative error {worst:.3e}");
}

#[test]
fn grid_helper_matches_pointwise_and_checks_shapes() {
    let chain = vertical_arm(3);
    let n = chain.dof();
    let np = 7;
    let mut rng = Rng::new(94);
    let (mut q, mut dq, mut ddq) = (JointSeries::zeros(np, n), JointSeries::zeros(np, n), JointSeries::zeros(np, n));
    for i in 0..np {
        let (a, b, c) = random_state(&mut rng, &chain);
        q.row_mut(i).copy_from_slice(&a);
        dq.row_mut(i).copy_from_slice(&b);
        ddq.row_mut(i).copy_from_slice(&c);
    }
    let samples = JointSamples { s: (0..np).map(|i| i as f64).collect(), q, dq, ddq };
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    assert_eq!((rc.points(), rc.dof, rc.alpha.len()), (np, n, np * n));
    let mut ws = ReactionWorkspace::new(&chain);
    let mut w = vec![[0.0; 6]; n];
    let (sdd, sd2): (Vec<f64>, Vec<f64>) = (0..np).map(|_| (rng.uniform(-2.0, 2.0), rng.uniform(0.0, 4.0))).unzip();
    let along = rc.along(&sdd, &sd2).unwrap();
    for i in 0..np {
        let sd = sd2[i].sqrt();
        let (dqi, ddqi) = (samples.dq.row(i), samples.ddq.row(i));
        let qd: Vec<f64> = dqi.iter().map(|d| d * sd).collect();
        let qdd: Vec<f64> = (0..n).map(|k| dqi[k] * sdd[i] + ddqi[k] * sd2[i]).collect();
        joint_wrenches(&chain, &mut ws, samples.q.row(i), &qd, &qdd, &mut w);
        assert!(rel_err(&along[i * n..(i + 1) * n], &w) < REL_SAME);
    }
    assert!(rc.along(&sdd[1..], &sd2).is_none());
    let bad = JointSamples {
        s: samples.s.clone(),
        q: JointSeries::zeros(np, 2),
        dq: JointSeries::zeros(np, 2),
        ddq: JointSeries::zeros(np, 2),
    };
    assert_eq!(reaction_coefficients(&chain, &bad), Err(ReactionError::Dof { expected: n, got: 2 }));
}
