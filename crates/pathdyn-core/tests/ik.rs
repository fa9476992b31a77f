//! Inverse kinematics along paths: forward kinematics of q(s) returns r(s),
//! the analytic q', q'' agree with finite differences (with the O(h^2)
//! convergence of central differences shown), the closed form of eqs. 30-31
//! and the general solver agree, and the failures name the s.

use nalgebra::Vector3;
use pathdyn_core::ik::{self, Derivatives, IkError, Task};
use pathdyn_core::path::{CartesianPath, JointSamples};
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::kinematics::tip_pose;
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::Chain;
use std::path::Path;

/// The seed for the default arm with the tip at r, elbow up (q2 > 0).
fn arm_seed(r: Vector3<f64>) -> Vec<f64> {
    let (l1, l2) = (0.5, 0.5);
    let rho = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let c2 = (rho * rho + r[2] * r[2] - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = c2.acos();
    let q1 = rho.atan2(r[2]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    vec![r[1].atan2(r[0]), q1, q2]
}

fn example_paths() -> Vec<(&'static str, CartesianPath)> {
    vec![
        ("vertical circle", CartesianPath::circle([0.55, 0.0, 0.45], 0.2, [0.0, 1.0, 0.0], 0.0, 1.0).unwrap()),
        ("horizontal circle", CartesianPath::circle([0.45, 0.1, 0.3], 0.25, [0.0, 0.0, 1.0], 0.3, 1.0).unwrap()),
        ("spiral", CartesianPath::spiral([0.35, -0.1], 0.65, 0.08, 3.0, 0.25).unwrap()),
        ("line", CartesianPath::line([0.3, -0.4, 0.6], [0.6, 0.4, 0.1]).unwrap()),
        (
            "points",
            CartesianPath::points(&[[0.4, -0.2, 0.3], [0.5, 0.0, 0.5], [0.6, 0.2, 0.3], [0.4, 0.3, 0.2]]).unwrap(),
        ),
    ]
}

fn fk_error(chain: &Chain, joints: &JointSamples, path: &CartesianPath) -> f64 {
    (0..joints.s.len())
        .map(|i| {
            let p = tip_pose(chain, joints.q.row(i)).translation.vector;
            (p - path.eval(joints.s[i]).r).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn forward_kinematics_of_the_joint_path_returns_the_path_for_the_arm() {
    let arm = VerticalArm::default();
    let chain = arm.chain();
    for (name, path) in example_paths() {
        let cart = path.sample(400).unwrap();
        let seed = arm_seed(path.eval(0.0).r);
        let closed = ik::vertical_arm_closed_form(&arm, &cart, &seed).unwrap();
        let general = ik::solve_path(&chain, &cart, &seed, &Task::Position, Derivatives::Analytic).unwrap();
        let (e1, e2) = (fk_error(&chain, &closed, &path), fk_error(&chain, &general, &path));
        assert!(e1 < 1e-10 && e2 < 1e-10, "{name}: closed form {e1:e}, general {e2:e}");
        // The two solvers agree on q, q', q'' (same branch from the same seed).
        for i in 0..cart.s.len() {
            for (a, b, what) in [
                (closed.q.row(i), general.q.row(i), "q"),
                (closed.dq.row(i), general.dq.row(i), "q'"),
                (closed.ddq.row(i), general.ddq.row(i), "q''"),
            ] {
                for k in 0..3 {
                    let scale = 1.0 + a[k].abs();
                    assert!((a[k] - b[k]).abs() < 1e-8 * scale, "{name}: {what}[{k}] at i={i}: {} vs {}", a[k], b[k]);
                }
            }
        }
    }
}

#[test]
fn analytic_derivatives_match_finite_differences_with_second_order_convergence() {
    let arm = VerticalArm::default();
    let chain = arm.chain();
    let path = CartesianPath::spiral([0.35, -0.1], 0.65, 0.08, 3.0, 0.25).unwrap();
    let seed = arm_seed(path.eval(0.0).r);
    let exact =
        ik::solve_path(&chain, &path.sample(201).unwrap(), &seed, &Task::Position, Derivatives::Analytic).unwrap();
    // Central differences on grids 1x, 2x, 4x finer: the error at the common
    // interior points must fall by about 4 each time (O(h^2)).
    let mut errors = Vec::new();
    for refine in [1usize, 2, 4] {
        let n = 200 * refine + 1;
        let fd =
            ik::solve_path(&chain, &path.sample(n).unwrap(), &seed, &Task::Position, Derivatives::CentralDifferences)
                .unwrap();
        let mut worst: f64 = 0.0;
        for i in 1..200 {
            let j = i * refine;
            for k in 0..3 {
                worst = worst.max((fd.dq.row(j)[k] - exact.dq.row(i)[k]).abs());
                worst = worst.max((fd.ddq.row(j)[k] - exact.ddq.row(i)[k]).abs() * 0.1);
            }
        }
        errors.push(worst);
    }
    let r1 = errors[0] / errors[1];
    let r2 = errors[1] / errors[2];
    assert!(errors[0] < 0.1, "central differences far off: {errors:?}");
    assert!((3.3..4.7).contains(&r1) && (3.3..4.7).contains(&r2), "not O(h^2): errors {errors:?}, ratios {r1} {r2}");
}

#[test]
fn the_four_joint_arm_keeps_its_last_link_inclination() {
    let arm = VerticalArm {
        base_inertia: 0.5,
        links: vec![
            Link { length: 0.4, com: 0.2, mass: 8.0, inertia: None },
            Link { length: 0.35, com: 0.17, mass: 5.0, inertia: None },
            Link { length: 0.2, com: 0.1, mass: 2.0, inertia: None },
        ],
    };
    let chain = arm.chain();
    let task = Task::for_chain(4, true).unwrap();
    // Seed: pick joint angles, put the path's start at the tip they give.
    let seed = vec![0.2, 0.5, 0.9, 0.6];
    let start = tip_pose(&chain, &seed).translation.vector;
    let path = CartesianPath::circle(start - Vector3::new(0.1, 0.0, 0.0), 0.1, [0.0, 0.0, 1.0], 0.0, 1.0).unwrap();
    let joints = ik::solve_path(&chain, &path.sample(300).unwrap(), &seed, &task, Derivatives::Analytic).unwrap();
    assert!(fk_error(&chain, &joints, &path) < 1e-10);
    for i in 0..300 {
        let q = joints.q.row(i);
        assert!((q[1] + q[2] + q[3] - 2.0).abs() < 1e-12, "inclination drifts at i={i}");
        let dq = joints.dq.row(i);
        assert!((dq[1] + dq[2] + dq[3]).abs() < 1e-10);
    }
}

fn ur5() -> Chain {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5.urdf");
    load_chain(&dir, None, Some("tool0")).unwrap()
}

#[test]
fn a_six_joint_arm_keeps_its_tip_orientation_along_a_line() {
    let chain = ur5();
    let seed = vec![0.3, -1.2, 1.5, -1.8, -1.5, 0.4];
    let start = tip_pose(&chain, &seed);
    let p0 = start.translation.vector;
    let path = CartesianPath::line(p0, p0 + Vector3::new(0.1, 0.15, -0.1)).unwrap();
    let joints =
        ik::solve_path(&chain, &path.sample(200).unwrap(), &seed, &Task::PositionAndOrientation, Derivatives::Analytic)
            .unwrap();
    let e = fk_error(&chain, &joints, &path);
    assert!(e < 1e-10, "fk error {e:e}");
    for i in 0..200 {
        let r = tip_pose(&chain, joints.q.row(i)).rotation;
        assert!(r.angle_to(&start.rotation) < 1e-10, "orientation drifts at i={i}");
    }
    // q' and q'' against central differences of the analytic q on a fine grid.
    let fine = ik::solve_path(
        &chain,
        &path.sample(2001).unwrap(),
        &seed,
        &Task::PositionAndOrientation,
        Derivatives::Analytic,
    )
    .unwrap();
    let h = fine.s[1] - fine.s[0];
    for i in [1usize, 500, 1000, 1999] {
        for k in 0..6 {
            let fd1 = (fine.q.row(i + 1)[k] - fine.q.row(i - 1)[k]) / (2.0 * h);
            let fd2 = (fine.q.row(i + 1)[k] - 2.0 * fine.q.row(i)[k] + fine.q.row(i - 1)[k]) / (h * h);
            assert!((fd1 - fine.dq.row(i)[k]).abs() < 1e-5, "q'[{k}] at {i}");
            assert!((fd2 - fine.ddq.row(i)[k]).abs() < 1e-3, "q''[{k}] at {i}");
        }
    }
}

#[test]
fn an_unreachable_point_names_its_s() {
    let arm = VerticalArm::default();
    let chain = arm.chain();
    // From inside the workspace out to 1.2 m, beyond the 1.0 m reach.
    let path = CartesianPath::line([0.5, 0.0, 0.3], [1.2, 0.0, 0.3]).unwrap();
    let cart = path.sample(101).unwrap();
    let seed = arm_seed(path.eval(0.0).r);
    for err in [
        ik::vertical_arm_closed_form(&arm, &cart, &seed).unwrap_err(),
        ik::solve_path(&chain, &cart, &seed, &Task::Position, Derivatives::Analytic).unwrap_err(),
    ] {
        // The reach ends at x = sqrt(1 - 0.09) = 0.954 m, s = 0.454 m; the
        // solvers stop at the first grid point beyond the reach or at the
        // stretched arm just before it.
        let s = match &err {
            IkError::Unreachable { s, .. } | IkError::Singular { s, .. } => *s,
            other => panic!("unexpected {other:?}"),
        };
        assert!((0.40..0.47).contains(&s), "{err}");
        assert!(err.to_string().contains("s = 0.4"), "{err}");
    }
}

#[test]
fn a_stretched_arm_is_singular() {
    let arm = VerticalArm::default();
    // A circle about the shoulder of radius exactly the reach: stretched.
    let path = CartesianPath::circle([0.0, 0.0, 0.0], 1.0, [0.0, 1.0, 0.0], 0.3, 0.1).unwrap();
    let cart = path.sample(50).unwrap();
    let err = ik::vertical_arm_closed_form(&arm, &cart, &[0.0, 1.0, 0.0]).unwrap_err();
    assert!(matches!(err, IkError::Singular { .. } | IkError::Unreachable { .. }), "{err}");
    assert!(err.to_string().contains("s = 0.000"), "{err}");
}

#[test]
fn crossing_a_joint_position_limit_is_an_error_with_the_joint_and_s() {
    let arm = VerticalArm::default();
    let mut chain = arm.chain();
    chain.joints[0].limits.lower = -0.5;
    chain.joints[0].limits.upper = 0.5;
    // The base turns from -0.3 rad past +0.5 rad along a horizontal arc.
    let path = CartesianPath::circle([0.0, 0.0, 0.3], 0.6, [0.0, 0.0, 1.0], -0.3, 0.2).unwrap();
    let cart = path.sample(200).unwrap();
    let seed = arm_seed(path.eval(0.0).r);
    let err = ik::solve_path(&chain, &cart, &seed, &Task::Position, Derivatives::Analytic).unwrap_err();
    match &err {
        IkError::JointLimit { joint, s, .. } => {
            assert_eq!(*joint, 0);
            // q0 = -0.3 + s / 0.6 reaches 0.5 at s = 0.48.
            assert!((s - 0.48).abs() < 0.01, "{err}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("joint0"));
}
