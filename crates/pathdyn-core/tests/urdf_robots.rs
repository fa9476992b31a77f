//! The industrial arms in robots/ load with the project's loader.

use pathdyn_core::robot::urdf::{chain_from_urdf_str, load_chain};
use std::path::PathBuf;

fn robots(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(name)
}

#[test]
fn ur5_from_world_to_tool0() {
    let path = robots("ur5.urdf");
    // three leaves (base, ee_link, tool0): the tip must be named
    let e = load_chain(&path, None, None).unwrap_err();
    assert!(e.reason.contains("several leaf links below \"world\" (base, ee_link, tool0)"), "{e}");
    let c = load_chain(&path, None, Some("tool0")).unwrap();
    assert_eq!(
        c.joint_names(),
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    let masses: Vec<f64> = c.bodies.iter().map(|b| b.mass).collect();
    assert_eq!(masses, [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]);
    let effort: Vec<f64> = c.joints.iter().map(|j| j.limits.effort).collect();
    assert_eq!(effort, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    // the file writes pi to 12 digits
    assert_eq!(c.joints[2].limits.upper, "3.14159265359".parse::<f64>().unwrap());
    assert_eq!(c.joints[5].limits.velocity, 3.2);
    assert!(c.joints.iter().all(|j| j.limits.acceleration.is_infinite()));
    // tool0 is 0.0823 along the wrist-3 y axis, z turned onto that y
    assert!((c.tip.translation.vector - nalgebra::Vector3::new(0.0, 0.0823, 0.0)).norm() < 1e-15);
    assert!((c.tip * nalgebra::Vector3::z() - nalgebra::Vector3::y()).norm() < 1e-11);
}

#[test]
fn panda_from_link0_to_the_hand_tcp() {
    let path = robots("panda.urdf");
    let c = load_chain(&path, None, Some("panda_hand_tcp")).unwrap();
    let names: Vec<String> = (1..=7).map(|i| format!("panda_joint{i}")).collect();
    assert_eq!(c.joint_names(), names);
    // the hand and both fingers (locked at zero) ride on link 7
    assert!((c.bodies[6].mass - (0.735522 + 0.73 + 2.0 * 0.015)).abs() < 1e-12);
    let acc: Vec<f64> = c.joints.iter().map(|j| j.limits.acceleration).collect();
    assert_eq!(acc, [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]);
    assert_eq!(c.joints[3].limits.lower, -3.0718);
    assert_eq!(c.joints[3].limits.upper, -0.0698);
    assert_eq!(c.joints[0].damping, 0.003);
    // flange 0.107 along z of link 7, TCP 0.1034 further, hand turned -45 deg about z
    assert!((c.tip.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.2104)).norm() < 1e-15);
    assert!((c.tip.rotation.angle() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    // the flange as tip: same bodies, the hand hangs below it
    let f = load_chain(&path, None, Some("panda_link8")).unwrap();
    assert_eq!(f.bodies, c.bodies);
}

#[test]
fn acceleration_is_read_from_files_older_than_urdf_1_2() {
    // urdf-rs keeps `acceleration` only from version 1.2 on; the loader reads
    // it from the text for older files too.
    let xml = std::fs::read_to_string(robots("panda.urdf")).unwrap().replace(" version=\"1.2\"", "");
    let c = chain_from_urdf_str(&xml, "panda-1.0", None, Some("panda_hand_tcp")).unwrap();
    assert_eq!(c.joints[1].limits.acceleration, 7.5);
    assert_eq!(c.joints[1].limits.velocity, 2.175);
}
