//! Random robots and joint-waypoint paths of the robustness tests (an LCG
//! driven by a proptest seed): serial chains with revolute and prismatic
//! joints and physically valid inertias, vertical arms, random waypoints.

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use pathdyn_core::path::JointPath;
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::{Chain, Inertia, Joint, JointKind, JointLimits};

/// A small deterministic generator (64-bit LCG) driven by the proptest seed.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    pub fn unit(&mut self) -> Unit<Vector3<f64>> {
        loop {
            let v = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            if v.norm() > 0.2 && v.norm() <= 1.0 {
                return Unit::new_normalize(v);
            }
        }
    }
    pub fn rotation(&mut self) -> UnitQuaternion<f64> {
        let axis = self.unit();
        UnitQuaternion::from_axis_angle(&axis, self.range(-std::f64::consts::PI, std::f64::consts::PI))
    }
}

/// A rigid body with a physically valid inertia: the principal moments are
/// those of a mass distribution with second moments (sx, sy, sz) >= 0, so
/// they are positive and satisfy the triangle inequalities; then rotated.
pub fn random_body(rng: &mut Rng) -> Inertia {
    let mass = rng.range(0.3, 12.0);
    let (sx, sy, sz) = (rng.range(0.0, 0.02), rng.range(0.0, 0.02), rng.range(0.001, 0.03));
    let principal = Matrix3::from_diagonal(&Vector3::new(mass * (sy + sz), mass * (sx + sz), mass * (sx + sy)));
    let r = rng.rotation().to_rotation_matrix().into_inner();
    Inertia {
        mass,
        com: Vector3::new(rng.range(-0.15, 0.15), rng.range(-0.15, 0.15), rng.range(0.0, 0.3)),
        inertia_com: r * principal * r.transpose(),
    }
}

pub fn random_chain(rng: &mut Rng, n: usize) -> Chain {
    let mut joints = Vec::with_capacity(n);
    let mut bodies = Vec::with_capacity(n);
    for i in 0..n {
        let kind = if rng.next() < 0.15 { JointKind::Prismatic } else { JointKind::Revolute };
        let t = if i == 0 {
            Translation3::new(0.0, 0.0, rng.range(0.0, 0.2))
        } else {
            Translation3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(0.05, 0.45))
        };
        joints.push(Joint {
            name: format!("j{i}"),
            kind,
            origin: Isometry3::from_parts(t, rng.rotation()),
            axis: rng.unit(),
            limits: JointLimits::default(),
            friction: 0.0,
            damping: 0.0,
        });
        bodies.push(random_body(rng));
    }
    Chain {
        joints,
        bodies,
        tip: Isometry3::from_parts(Translation3::new(0.0, 0.0, rng.range(0.05, 0.3)), UnitQuaternion::identity()),
        gravity: Vector3::new(0.0, 0.0, -9.81),
    }
}

pub fn random_arm(rng: &mut Rng, n: usize) -> Chain {
    let links = (1..n)
        .map(|_| {
            let length = rng.range(0.15, 0.8);
            Link {
                length,
                com: length * rng.range(0.1, 0.9),
                mass: rng.range(0.5, 15.0),
                inertia: if rng.next() < 0.5 { None } else { Some(rng.range(0.001, 0.3)) },
            }
        })
        .collect();
    VerticalArm { base_inertia: rng.range(0.05, 2.0), links }.chain()
}

/// Waypoints at random increasing knots; prismatic joints move less.
pub fn random_path(rng: &mut Rng, chain: &Chain) -> JointPath {
    let k = 2 + (rng.next() * 5.0) as usize;
    let mut s = vec![0.0];
    for _ in 1..k {
        let last = *s.last().unwrap();
        s.push(last + rng.range(0.2, 1.0));
    }
    let q: Vec<Vec<f64>> = (0..k)
        .map(|_| {
            chain
                .joints
                .iter()
                .map(|j| match j.kind {
                    JointKind::Revolute => rng.range(-1.5, 1.5),
                    JointKind::Prismatic => rng.range(-0.3, 0.3),
                })
                .collect()
        })
        .collect();
    JointPath::new(&s, &q).expect("valid waypoints")
}

/// Random limits for a projected path, as the robustness tests draw them:
/// torque limits from the gravity torques `c_j(s)` (the torque at rest),
/// tight (below them) one time in five, asymmetric; joint speed limits six
/// times in ten and acceleration limits half the time. Returns the limits
/// and the torque bounds `(lo, hi)`.
pub fn random_limits(
    rng: &mut Rng,
    coeffs: &pathdyn_core::projection::Coefficients,
) -> (pathdyn_core::pipeline::LimitSpec, Vec<f64>, Vec<f64>) {
    let n = coeffs.c.rows().next().map_or(0, |r| r.len());
    let gravity: Vec<f64> = (0..n).map(|j| coeffs.c.rows().map(|r| r[j].abs()).fold(0.0, f64::max)).collect();
    let floor = 0.1 * gravity.iter().cloned().fold(0.0, f64::max) + 0.5;
    let tight = rng.next() < 0.2;
    let hi: Vec<f64> =
        gravity.iter().map(|g| g * if tight { rng.range(0.5, 1.0) } else { rng.range(1.05, 3.0) } + floor).collect();
    let lo: Vec<f64> = hi.iter().map(|h| -h * rng.range(0.8, 1.2)).collect();
    let velocity = (rng.next() < 0.6).then(|| (0..n).map(|_| rng.range(0.5, 3.0)).collect::<Vec<_>>());
    let acceleration = (rng.next() < 0.5).then(|| (0..n).map(|_| rng.range(1.0, 10.0)).collect::<Vec<_>>());
    let limits = pathdyn_core::pipeline::LimitSpec {
        torque: Some((lo.clone(), hi.clone())),
        velocity,
        acceleration,
        ..Default::default()
    };
    (limits, lo, hi)
}
