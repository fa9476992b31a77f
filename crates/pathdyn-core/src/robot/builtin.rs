//! The seed's robot (§4, Fig. 6): a vertical base axis carrying links that
//! turn about horizontal axes.
//!
//! Joint convention (the problem format's, equal joint for joint to the URDF
//! written by [`vertical_arm_urdf`]): joint 0 turns about the world z axis at
//! the origin; joint 1 about the y axis of the turned frame at the origin;
//! joint i > 1 about a parallel y axis at the end of link i-1. All angles zero:
//! every link points up (+z); a positive angle of joint i >= 1 tilts its link
//! towards +x when q0 = 0. The paper's absolute angles are
//! `q̄_i = π/2 - Σ_{j<=i} q_j` (eq. 24).

use super::{Chain, Inertia, Joint, JointKind, JointLimits, DEFAULT_GRAVITY};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

/// One link of the vertical arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Length l, m (joint axis to the next joint axis, or to the tip).
    pub length: f64,
    /// Distance d of the centre of mass from the link's joint axis, m.
    pub com: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Transverse moment of inertia about the centre of mass, kg m^2;
    /// `None` for the seed's bar value [`bar_inertia`].
    pub inertia: Option<f64>,
}

/// Parameters of the built-in `vertical-arm`.
#[derive(Clone, Debug, PartialEq)]
pub struct VerticalArm {
    /// Moment of inertia about z of what turns with joint 0, links excluded.
    pub base_inertia: f64,
    /// The links, from the base up.
    pub links: Vec<Link>,
}

impl Default for VerticalArm {
    /// The project's default arm (ERRATA.md): base 0.5 kg m^2, links of 0.5 m
    /// with the centre of mass at 0.25 m, masses 10 kg and 6 kg.
    fn default() -> Self {
        Self {
            base_inertia: 0.5,
            links: vec![
                Link { length: 0.5, com: 0.25, mass: 10.0, inertia: None },
                Link { length: 0.5, com: 0.25, mass: 6.0, inertia: None },
            ],
        }
    }
}

/// The seed's transverse inertia of a bar-like link about its centre of mass
/// (§4.3): `Θ_S = m l^2 (1 - 3 d/l + 3 (d/l)^2) / 3`.
pub fn bar_inertia(mass: f64, length: f64, com: f64) -> f64 {
    let r = com / length;
    mass * length * length * (1.0 - 3.0 * r + 3.0 * r * r) / 3.0
}

impl Link {
    /// The transverse inertia used: the given one or the bar value.
    pub fn transverse_inertia(&self) -> f64 {
        self.inertia.unwrap_or_else(|| bar_inertia(self.mass, self.length, self.com))
    }
}

/// The default torque limits of the project's arm, N m (ERRATA.md).
pub const DEFAULT_TORQUE_LIMITS: [f64; 3] = [25.0, 120.0, 40.0];

/// The base body turns about z only, so only its z moment acts; x and y are
/// set to half of it (a flat disc) so that the tensor is physical and the
/// URDF twin passes the same checks.
fn base_body(base_inertia: f64) -> Inertia {
    Inertia {
        mass: 0.0,
        com: Vector3::zeros(),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(base_inertia / 2.0, base_inertia / 2.0, base_inertia)),
    }
}

/// Link `i` as a body in its own frame: centre of mass on the z axis at d,
/// transverse inertia about x and y, zero axial inertia.
fn link_body(link: &Link) -> Inertia {
    let it = link.transverse_inertia();
    Inertia {
        mass: link.mass,
        com: Vector3::new(0.0, 0.0, link.com),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(it, it, 0.0)),
    }
}

impl VerticalArm {
    /// The chain: joint 0 (base, about z) and one joint per link (about y).
    pub fn chain(&self) -> Chain {
        let mut joints = Vec::with_capacity(self.links.len() + 1);
        let mut bodies = Vec::with_capacity(self.links.len() + 1);
        joints.push(Joint {
            name: "joint0".into(),
            kind: JointKind::Revolute,
            origin: Isometry3::identity(),
            axis: Vector3::z_axis(),
            limits: JointLimits::default(),
            friction: 0.0,
            damping: 0.0,
        });
        bodies.push(base_body(self.base_inertia));
        for (i, link) in self.links.iter().enumerate() {
            let offset = if i == 0 { 0.0 } else { self.links[i - 1].length };
            joints.push(Joint {
                name: format!("joint{}", i + 1),
                kind: JointKind::Revolute,
                origin: Isometry3::from_parts(Translation3::new(0.0, 0.0, offset), UnitQuaternion::identity()),
                axis: Vector3::y_axis(),
                limits: JointLimits::default(),
                friction: 0.0,
                damping: 0.0,
            });
            bodies.push(link_body(link));
        }
        let last = self.links.last().map_or(0.0, |l| l.length);
        Chain {
            joints,
            bodies,
            tip: Isometry3::from_parts(Translation3::new(0.0, 0.0, last), UnitQuaternion::identity()),
            gravity: Vector3::from(DEFAULT_GRAVITY),
        }
    }
}

/// The same arm written as URDF (links `base`, `turret`, `link1`..`linkn`,
/// `tip`), for tests and for users who want to start from a file.
pub fn vertical_arm_urdf(arm: &VerticalArm) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"vertical_arm\">\n  <link name=\"base\"/>\n");
    let b = arm.base_inertia;
    s += &format!(
        "  <link name=\"turret\">\n    <inertial><origin xyz=\"0 0 0\"/><mass value=\"0\"/>\n      <inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n  </link>\n",
        b / 2.0,
        b / 2.0,
        b
    );
    s += "  <joint name=\"joint0\" type=\"continuous\">\n    <parent link=\"base\"/><child link=\"turret\"/>\n    <origin xyz=\"0 0 0\"/><axis xyz=\"0 0 1\"/>\n  </joint>\n";
    for (i, link) in arm.links.iter().enumerate() {
        let it = link.transverse_inertia();
        s += &format!(
            "  <link name=\"link{n}\">\n    <inertial><origin xyz=\"0 0 {d:e}\"/><mass value=\"{m:e}\"/>\n      <inertia ixx=\"{it:e}\" iyy=\"{it:e}\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n  </link>\n",
            n = i + 1,
            d = link.com,
            m = link.mass,
        );
        let parent = if i == 0 { "turret".to_string() } else { format!("link{i}") };
        let offset = if i == 0 { 0.0 } else { arm.links[i - 1].length };
        s += &format!(
            "  <joint name=\"joint{n}\" type=\"continuous\">\n    <parent link=\"{parent}\"/><child link=\"link{n}\"/>\n    <origin xyz=\"0 0 {offset:e}\"/><axis xyz=\"0 1 0\"/>\n  </joint>\n",
            n = i + 1
        );
    }
    let n = arm.links.len();
    let last = arm.links.last().map_or(0.0, |l| l.length);
    s += &format!(
        "  <link name=\"tip\"/>\n  <joint name=\"tip_joint\" type=\"fixed\">\n    <parent link=\"link{n}\"/><child link=\"tip\"/>\n    <origin xyz=\"0 0 {last:e}\"/>\n  </joint>\n</robot>\n"
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_arm_has_three_joints_and_bar_inertias() {
        let chain = VerticalArm::default().chain();
        assert_eq!(chain.dof(), 3);
        // bar about its centre: m l^2 / 12 when d = l/2
        let expect = 10.0 * 0.25 / 12.0;
        assert!((chain.bodies[1].inertia_com[(0, 0)] - expect).abs() < 1e-15);
        assert_eq!(chain.bodies[2].com, Vector3::new(0.0, 0.0, 0.25));
        assert_eq!(chain.joints[2].origin.translation.vector, Vector3::new(0.0, 0.0, 0.5));
    }

    #[test]
    fn bar_inertia_at_mid_point_plus_steiner_is_end_inertia() {
        // d = l/2 gives m l^2/12; Steiner's m (l/2)^2 on top is the inertia of
        // a uniform bar about its end, m l^2/3.
        let m = 2.0;
        let l = 1.3;
        let about_com = bar_inertia(m, l, l / 2.0);
        assert!((about_com + m * (l / 2.0) * (l / 2.0) - m * l * l / 3.0).abs() < 1e-14);
    }
}
