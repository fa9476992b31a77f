//! The built-in vertical arm and its URDF twin (`vertical_arm_urdf`) give the
//! same chain.

use pathdyn_core::robot::builtin::{vertical_arm_urdf, Link, VerticalArm};
use pathdyn_core::robot::urdf::chain_from_urdf_str;

fn arm(n: usize) -> VerticalArm {
    VerticalArm {
        base_inertia: 0.37,
        links: (0..n)
            .map(|i| {
                let length = 0.3 + 0.11 * i as f64;
                Link {
                    length,
                    com: length * (0.35 + 0.07 * i as f64),
                    mass: 7.0 - 1.3 * i as f64,
                    inertia: if i % 2 == 1 { Some(0.013 * (i + 1) as f64) } else { None },
                }
            })
            .collect(),
    }
}

#[test]
fn urdf_twin_equals_builtin_chain() {
    const TOL: f64 = 1e-12;
    for n in [1, 2, 3, 5] {
        let arm = arm(n);
        let built = arm.chain();
        let loaded = chain_from_urdf_str(&vertical_arm_urdf(&arm), "vertical_arm.urdf", None, None)
            .unwrap_or_else(|e| panic!("{n} links: {e}"));
        assert_eq!(loaded.dof(), n + 1);
        assert_eq!(loaded.joint_names(), built.joint_names());
        for (a, b) in loaded.joints.iter().zip(&built.joints) {
            assert_eq!(a.kind, b.kind);
            assert_eq!(a.limits, b.limits, "{}", a.name);
            assert_eq!((a.friction, a.damping), (b.friction, b.damping));
            assert!((a.origin.translation.vector - b.origin.translation.vector).norm() < TOL, "{n}: {}", a.name);
            assert!(a.origin.rotation.angle_to(&b.origin.rotation) < TOL);
            assert!((a.axis.into_inner() - b.axis.into_inner()).norm() < TOL);
        }
        for (i, (a, b)) in loaded.bodies.iter().zip(&built.bodies).enumerate() {
            assert!((a.mass - b.mass).abs() < TOL, "{n} links, body {i}: {a:?} vs {b:?}");
            assert!((a.com - b.com).norm() < TOL, "{n} links, body {i}: {a:?} vs {b:?}");
            assert!((a.inertia_com - b.inertia_com).norm() < TOL, "{n} links, body {i}: {a:?} vs {b:?}");
        }
        assert!((loaded.tip.translation.vector - built.tip.translation.vector).norm() < TOL);
        assert!(loaded.tip.rotation.angle_to(&built.tip.rotation) < TOL);
        assert_eq!(loaded.gravity, built.gravity);
    }
}

#[test]
fn default_arm_twin() {
    let arm = VerticalArm::default();
    let loaded = chain_from_urdf_str(&vertical_arm_urdf(&arm), "vertical_arm.urdf", None, None).unwrap();
    assert_eq!(loaded, arm.chain());
}
