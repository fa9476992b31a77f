//! Serial chains: the model, its kinematics and its dynamics.
//!
//! A [`Chain`] is a list of moving bodies, body `i` carried by joint `i`.
//! Frames: the world (base) frame is body "-1". Joint `i` sits in the frame of
//! body `i - 1` at the fixed placement [`Joint::origin`]; the frame of body `i`
//! is the joint frame moved by the joint: turned by `q_i` about
//! [`Joint::axis`] (revolute) or shifted by `q_i` along it (prismatic). So
//!
//! `X_world<-i = X_world<-(i-1) * origin_i * motion_i(q_i)`.
//!
//! Each body carries its [`Inertia`] in its own frame. Fixed joints never
//! appear: loaders merge the bodies behind them into their parent.
//!
//! Modules:
//! - [`builtin`]: the seed's vertical arm (§4, Fig. 6),
//! - [`urdf`]: chains from URDF files,
//! - [`spatial`]: 6D motion / force algebra (Featherstone ch. 2),
//! - [`kinematics`]: poses, tip Jacobian and its derivative,
//! - [`dynamics`]: RNEA, CRBA, gravity, Coriolis, forward dynamics,
//! - [`batch`]: the path projection over a whole grid, several points per
//!   pass ([`lanes`]: the lane arithmetic it runs on),
//! - [`paper`]: the seed's own formulation (eqs. 1-9, 24-28, 38-39) for the
//!   vertical arm, kept apart from RNEA as an independent check.

pub mod batch;
pub mod builtin;
pub mod dynamics;
pub mod kinematics;
pub mod lanes;
pub mod paper;
pub mod reactions;
pub mod spatial;
pub mod urdf;

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

/// How a joint moves its body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about the axis; `q` in radians, effort in N m.
    Revolute,
    /// Slides along the axis; `q` in metres, effort in N.
    Prismatic,
}

/// Limits carried with a joint, as a URDF `<limit>` gives them. A bound that
/// is not given is infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); `-inf` for a continuous joint.
    pub lower: f64,
    /// Highest position; `+inf` for a continuous joint.
    pub upper: f64,
    /// Largest |qd|.
    pub velocity: f64,
    /// Largest |qdd| (a non-standard URDF attribute some files carry).
    pub acceleration: f64,
    /// Largest |tau|.
    pub effort: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            acceleration: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// One moving joint of the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name (from the URDF, or `joint<i>` for built-ins).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Placement of the joint frame in the frame of the previous body
    /// (the world for joint 0), at `q = 0`.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position, speed, acceleration and effort limits.
    pub limits: JointLimits,
    /// Coulomb friction (N m or N), from URDF `<dynamics friction>`.
    pub friction: f64,
    /// Viscous damping (N m s/rad or N s/m), from URDF `<dynamics damping>`.
    pub damping: f64,
}

/// Mass properties of a rigid body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body axes, kg m^2.
    pub inertia_com: Matrix3<f64>,
}

impl Inertia {
    /// No mass at all.
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia_com: Matrix3::zeros() }
    }

    /// The same body seen from another frame: `x` places this body's frame in
    /// the new one (`p_new = x * p_old`).
    pub fn transformed(&self, x: &Isometry3<f64>) -> Self {
        let r = *x.rotation.to_rotation_matrix().matrix();
        Self {
            mass: self.mass,
            com: x.transform_point(&nalgebra::Point3::from(self.com)).coords,
            inertia_com: r * self.inertia_com * r.transpose(),
        }
    }

    /// The union of two bodies expressed in the same frame (parallel-axis
    /// theorem).
    pub fn merged(&self, other: &Inertia) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Self { mass: 0.0, com: Vector3::zeros(), inertia_com: self.inertia_com + other.inertia_com };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |body: &Inertia| {
            let d = body.com - c;
            body.inertia_com + body.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Self { mass: m, com: c, inertia_com: shift(self) + shift(other) }
    }
}

/// A serial chain of moving joints from a fixed base to a tip.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The moving joints, base to tip; joint `i` carries body `i`.
    pub joints: Vec<Joint>,
    /// Mass properties of body `i` in its own frame.
    pub bodies: Vec<Inertia>,
    /// Placement of the tip (the point that follows the path, with its
    /// orientation) in the frame of the last body.
    pub tip: Isometry3<f64>,
    /// Gravity in the world frame, m/s^2.
    pub gravity: Vector3<f64>,
}

/// The default gravity of the problem format: 9.81 m/s^2 down the world z.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

impl Chain {
    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint names in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }
}
