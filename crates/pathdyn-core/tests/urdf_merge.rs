//! Fixed joints and side branches: the loader merges them into the chain
//! bodies. Checked against the same robot written with the merged bodies by
//! hand, whose numbers are worked out here component by component, and the
//! parallel-axis sums against bodies made of point masses.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use pathdyn_core::robot::urdf::chain_from_urdf_str;
use pathdyn_core::robot::{Chain, Inertia};
use std::f64::consts::{FRAC_PI_2, PI};

fn inertial(xyz: [f64; 3], m: f64, d: [f64; 3]) -> String {
    format!(
        "<inertial><origin xyz=\"{:e} {:e} {:e}\"/><mass value=\"{m:e}\"/>\
         <inertia ixx=\"{:e}\" iyy=\"{:e}\" izz=\"{:e}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>",
        xyz[0], xyz[1], xyz[2], d[0], d[1], d[2]
    )
}

/// base -j1-> l1 =fixed(f)=> l1b -j2-> l2 =fixed=> flange (tip) =fixed=> gripper -prismatic-> finger,
/// and a sensor on a fixed joint hanging from l1.
fn branched() -> String {
    format!(
        r#"<robot name="branched">
  <link name="base"><inertial><mass value="100"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1">{l1}</link>
  <link name="l1b">{l1b}</link>
  <link name="sensor">{sensor}</link>
  <link name="l2">{l2}</link>
  <link name="flange"/>
  <link name="gripper">{gripper}</link>
  <link name="finger">{finger}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="30" velocity="3"/></joint>
  <joint name="f" type="fixed"><parent link="l1"/><child link="l1b"/><origin xyz="0 0 0.3" rpy="0 0 {half_pi}"/></joint>
  <joint name="s" type="fixed"><parent link="l1"/><child link="sensor"/><origin xyz="0.05 0 0"/></joint>
  <joint name="j2" type="revolute"><parent link="l1b"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="12" velocity="4"/></joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0 0 0.4"/></joint>
  <joint name="g" type="fixed"><parent link="flange"/><child link="gripper"/><origin xyz="0 0 0.02" rpy="{pi} 0 0"/></joint>
  <joint name="fing" type="prismatic"><parent link="gripper"/><child link="finger"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint>
</robot>"#,
        l1 = inertial([0.0, 0.0, 0.1], 2.0, [0.01, 0.02, 0.03]),
        l1b = inertial([0.1, 0.0, 0.0], 1.0, [0.004, 0.005, 0.006]),
        sensor = inertial([0.0, 0.0, 0.0], 0.5, [0.0, 0.0, 0.0]),
        l2 = inertial([0.0, 0.0, 0.2], 1.5, [0.02, 0.02, 0.001]),
        gripper = inertial([0.0, 0.0, 0.03], 0.8, [0.001, 0.001, 0.0005]),
        finger = inertial([0.0, 0.0, 0.0], 0.1, [0.0, 0.0, 0.0]),
        half_pi = FRAC_PI_2,
        pi = PI,
    )
}

/// The merged bodies worked out by hand, as (mass, com, tensor about com).
fn hand_bodies() -> [(f64, Vector3<f64>, Matrix3<f64>); 2] {
    // Body 1 = l1 + l1b + sensor, in the l1 frame.
    // l1: 2 kg at (0, 0, 0.1), diag(0.01, 0.02, 0.03).
    // l1b: 1 kg; its frame is turned 90 deg about z and lifted 0.3: its com
    //   (0.1, 0, 0) lands at (0, 0.1, 0.3) and its x and y moments swap:
    //   diag(0.005, 0.004, 0.006).
    // sensor: 0.5 kg point at (0.05, 0, 0).
    let m1 = 3.5;
    let c1 = Vector3::new(0.5 * 0.05 / m1, 0.1 / m1, (2.0 * 0.1 + 0.3) / m1);
    let pts =
        [(2.0, Vector3::new(0.0, 0.0, 0.1)), (1.0, Vector3::new(0.0, 0.1, 0.3)), (0.5, Vector3::new(0.05, 0.0, 0.0))];
    let mut i1 = Matrix3::from_diagonal(&Vector3::new(0.01 + 0.005, 0.02 + 0.004, 0.03 + 0.006));
    for (m, p) in pts {
        let (x, y, z) = (p.x - c1.x, p.y - c1.y, p.z - c1.z);
        i1 += m * Matrix3::new(
            y * y + z * z,
            -x * y,
            -x * z,
            -x * y,
            x * x + z * z,
            -y * z,
            -x * z,
            -y * z,
            x * x + y * y,
        );
    }
    // Body 2 = l2 + gripper + finger, in the l2 frame, all centres on z:
    // l2 1.5 kg at 0.2; gripper 0.8 kg at 0.4 + 0.02 - 0.03 (its frame is
    // flipped about x) = 0.39; finger 0.1 kg at 0.42 - 0.05 = 0.37 (locked).
    let zs = [(1.5, 0.2), (0.8, 0.39), (0.1, 0.37)];
    let m2: f64 = zs.iter().map(|p| p.0).sum();
    let cz = zs.iter().map(|p| p.0 * p.1).sum::<f64>() / m2;
    let steiner: f64 = zs.iter().map(|&(m, z)| m * (z - cz) * (z - cz)).sum();
    let i2 = Matrix3::from_diagonal(&Vector3::new(0.021 + steiner, 0.021 + steiner, 0.0015));
    [(m1, c1, i1), (m2, Vector3::new(0.0, 0.0, cz), i2)]
}

fn by_hand() -> String {
    let b = hand_bodies();
    let body = |(m, c, i): (f64, Vector3<f64>, Matrix3<f64>)| {
        format!(
            "<inertial><origin xyz=\"{:e} {:e} {:e}\"/><mass value=\"{m:e}\"/><inertia ixx=\"{:e}\" iyy=\"{:e}\" izz=\"{:e}\" ixy=\"{:e}\" ixz=\"{:e}\" iyz=\"{:e}\"/></inertial>",
            c.x, c.y, c.z, i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]
        )
    };
    // joint 2 moved into l1: (0, 0, 0.3) + Rz(90 deg) (0.2, 0, 0) = (0, 0.2, 0.3), turned 90 deg about z.
    format!(
        r#"<robot name="merged">
  <link name="base"/>
  <link name="L1">{b1}</link>
  <link name="L2">{b2}</link>
  <link name="flange"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="L1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="30" velocity="3"/></joint>
  <joint name="j2" type="revolute"><parent link="L1"/><child link="L2"/>
    <origin xyz="0 0.2 0.3" rpy="0 0 {half_pi}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="12" velocity="4"/></joint>
  <joint name="t" type="fixed"><parent link="L2"/><child link="flange"/><origin xyz="0 0 0.4"/></joint>
</robot>"#,
        b1 = body(b[0]),
        b2 = body(b[1]),
        half_pi = FRAC_PI_2
    )
}

fn assert_iso(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) {
    assert!((a.translation.vector - b.translation.vector).norm() < tol, "{a} vs {b}");
    assert!(a.rotation.angle_to(&b.rotation) < tol, "{a} vs {b}");
}

fn assert_chains_equal(a: &Chain, b: &Chain, tol: f64) {
    assert_eq!(a.dof(), b.dof());
    for (ja, jb) in a.joints.iter().zip(&b.joints) {
        assert_eq!(ja.name, jb.name);
        assert_eq!(ja.kind, jb.kind);
        assert_eq!(ja.limits, jb.limits);
        assert_iso(&ja.origin, &jb.origin, tol);
        assert!((ja.axis.into_inner() - jb.axis.into_inner()).norm() < tol);
    }
    for (ba, bb) in a.bodies.iter().zip(&b.bodies) {
        assert!((ba.mass - bb.mass).abs() < tol * ba.mass.max(1.0), "{ba:?} vs {bb:?}");
        assert!((ba.com - bb.com).norm() < tol, "{ba:?} vs {bb:?}");
        assert!((ba.inertia_com - bb.inertia_com).norm() < tol, "{ba:?} vs {bb:?}");
    }
    assert_iso(&a.tip, &b.tip, tol);
}

#[test]
fn fixed_joints_and_a_gripper_merge_like_the_hand_written_robot() {
    let a = chain_from_urdf_str(&branched(), "branched", None, Some("flange")).unwrap();
    let b = chain_from_urdf_str(&by_hand(), "by hand", None, None).unwrap();
    assert_chains_equal(&a, &b, 1e-12);
    // and directly against the hand numbers
    let hand = hand_bodies();
    for (body, (m, c, i)) in a.bodies.iter().zip(hand) {
        assert!((body.mass - m).abs() < 1e-14);
        assert!((body.com - c).norm() < 1e-14, "{} vs {c}", body.com);
        assert!((body.inertia_com - i).norm() < 1e-14, "{} vs {i}", body.inertia_com);
    }
    // the base's 100 kg is fixed and never shows
    assert!((a.bodies[0].mass - 3.5).abs() < 1e-14);
    let expect_j2 =
        Isometry3::from_parts(Translation3::new(0.0, 0.2, 0.3), UnitQuaternion::from_euler_angles(0.0, 0.0, FRAC_PI_2));
    assert_iso(&a.joints[1].origin, &expect_j2, 1e-15);
    assert_iso(&a.tip, &Isometry3::translation(0.0, 0.0, 0.4), 1e-15);
}

#[test]
fn the_tip_below_the_gripper_carries_the_composed_origins() {
    // tip = finger: the prismatic finger joint is on the chain now, a third dof
    let a = chain_from_urdf_str(&branched(), "branched", None, Some("finger")).unwrap();
    assert_eq!(a.joint_names(), ["j1", "j2", "fing"]);
    // finger joint in l2: lifted 0.42, flipped about x, then 0.05 along the flipped z
    let expect =
        Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.37), UnitQuaternion::from_euler_angles(PI, 0.0, 0.0));
    assert_iso(&a.joints[2].origin, &expect, 1e-15);
    assert_eq!(a.bodies[2].mass, 0.1);
    assert!((a.bodies[1].mass - 2.3).abs() < 1e-15);
    assert_eq!(a.tip, Isometry3::identity());
}

#[test]
fn a_base_inside_the_tree_ignores_what_is_above_it() {
    // base = l1b: j1, l1 and the sensor are above or beside it
    let a = chain_from_urdf_str(&branched(), "branched", Some("l1b"), Some("flange")).unwrap();
    assert_eq!(a.joint_names(), ["j2"]);
    assert_iso(&a.joints[0].origin, &Isometry3::translation(0.2, 0.0, 0.0), 1e-15);
    assert!((a.bodies[0].mass - 2.4).abs() < 1e-14);
}

/// Inertia of point masses about their centre of mass, summed directly.
fn points_inertia(pts: &[(f64, Vector3<f64>)]) -> Inertia {
    let m: f64 = pts.iter().map(|p| p.0).sum();
    let c = pts.iter().map(|p| p.0 * p.1).sum::<Vector3<f64>>() / m;
    let mut i = Matrix3::zeros();
    for (mi, p) in pts {
        let r = p - c;
        i += *mi * (Matrix3::identity() * r.norm_squared() - r * r.transpose());
    }
    Inertia { mass: m, com: c, inertia_com: i }
}

#[test]
fn merged_and_transformed_agree_with_point_masses() {
    let cloud = |seed: f64, n: usize| -> Vec<(f64, Vector3<f64>)> {
        (0..n)
            .map(|k| {
                let t = seed + k as f64;
                (0.3 + (t * 1.7).sin().abs(), Vector3::new((t * 2.3).sin(), (t * 0.7).cos(), (t * 3.1).sin() * 0.5))
            })
            .collect()
    };
    let a = cloud(0.1, 5);
    let b = cloud(7.3, 4);
    let x = Isometry3::from_parts(Translation3::new(0.3, -0.2, 0.9), UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0));
    // transform the points of b, and the body of b
    let b_moved: Vec<_> = b.iter().map(|(m, p)| (*m, x.transform_point(&(*p).into()).coords)).collect();
    let direct = points_inertia(&[a.clone(), b_moved.clone()].concat());
    let merged = points_inertia(&a).merged(&points_inertia(&b).transformed(&x));
    assert!((direct.mass - merged.mass).abs() < 1e-12);
    assert!((direct.com - merged.com).norm() < 1e-12);
    assert!(
        (direct.inertia_com - merged.inertia_com).norm() < 1e-12,
        "{} vs {}",
        direct.inertia_com,
        merged.inertia_com
    );
    let moved = points_inertia(&b_moved);
    let t = points_inertia(&b).transformed(&x);
    assert!((moved.inertia_com - t.inertia_com).norm() < 1e-12);
    assert!((moved.com - t.com).norm() < 1e-12);
}
