//! Shared helpers of the `dynamics_*` tests: a seeded RNG, random chains and
//! random states, and the built-in vertical arms.
#![allow(dead_code)]

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::{Chain, Inertia, Joint, JointKind, JointLimits, DEFAULT_GRAVITY};

/// xorshift64* (Vigna): small, seeded, good enough for test states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub fn vec3(&mut self, r: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(-r, r), self.uniform(-r, r), self.uniform(-r, r))
    }
    pub fn unit_vec3(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vec3(1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
    pub fn rotation(&mut self) -> UnitQuaternion<f64> {
        let axis = Unit::new_unchecked(self.unit_vec3());
        UnitQuaternion::from_axis_angle(&axis, self.uniform(-3.1, 3.1))
    }
    pub fn vec(&mut self, n: usize, r: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-r, r)).collect()
    }
}

/// A random physical rigid body: principal moments obeying the triangle
/// inequality, random principal axes, random centre of mass.
pub fn random_inertia(rng: &mut Rng) -> Inertia {
    let mass = rng.uniform(0.3, 6.0);
    // Principal moments of a box with random sides.
    let (a, b, c) = (rng.uniform(0.02, 0.4), rng.uniform(0.02, 0.4), rng.uniform(0.02, 0.4));
    let d = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 12.0);
    let r = *rng.rotation().to_rotation_matrix().matrix();
    Inertia { mass, com: rng.vec3(0.3), inertia_com: r * Matrix3::from_diagonal(&d) * r.transpose() }
}

/// A random chain of `n` joints, a share `p_prismatic` of them prismatic.
pub fn random_chain(rng: &mut Rng, n: usize, p_prismatic: f64) -> Chain {
    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    for i in 0..n {
        let kind = if rng.unit() < p_prismatic { JointKind::Prismatic } else { JointKind::Revolute };
        // Origins cycle through a general rotation, exactly none, and one by
        // multiples of π/2 (a signed permutation up to rounding), to exercise
        // the fast paths too.
        let quarter = |rng: &mut Rng| (rng.next_u64() % 4) as f64 * std::f64::consts::FRAC_PI_2;
        let rot = match i % 3 {
            0 => rng.rotation(),
            1 => UnitQuaternion::identity(),
            _ => UnitQuaternion::from_euler_angles(quarter(rng), quarter(rng), quarter(rng)),
        };
        joints.push(Joint {
            name: format!("j{i}"),
            kind,
            origin: Isometry3::from_parts(Translation3::from(rng.vec3(0.5)), rot),
            // Half the axes are coordinate axes (the fast paths), half general.
            axis: match rng.next_u64() % 6 {
                0 => Vector3::x_axis(),
                1 => Vector3::y_axis(),
                2 => Vector3::z_axis(),
                _ => Unit::new_normalize(rng.unit_vec3()),
            },
            limits: JointLimits::default(),
            friction: 0.0,
            damping: 0.0,
        });
        bodies.push(random_inertia(rng));
    }
    Chain {
        joints,
        bodies,
        tip: Isometry3::from_parts(Translation3::from(rng.vec3(0.4)), rng.rotation()),
        gravity: Vector3::from(DEFAULT_GRAVITY) + rng.vec3(1.0),
    }
}

/// The vertical arm with `links` links (1, 2, 3 or 5): the default links
/// first, then shorter and lighter ones.
pub fn vertical_arm(links: usize) -> Chain {
    let mut arm = VerticalArm::default();
    arm.links.truncate(links);
    while arm.links.len() < links {
        let k = arm.links.len() as f64;
        arm.links.push(Link {
            length: 0.4 / k,
            com: 0.15 / k,
            mass: 4.0 / k,
            inertia: if k > 3.0 { Some(0.02) } else { None },
        });
    }
    arm.chain()
}

/// A random state `(q, qd, qdd)`.
pub fn random_state(rng: &mut Rng, chain: &Chain) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = chain.dof();
    let q = chain
        .joints
        .iter()
        .map(|j| match j.kind {
            JointKind::Revolute => rng.uniform(-3.1, 3.1),
            JointKind::Prismatic => rng.uniform(-0.5, 0.5),
        })
        .collect();
    (q, rng.vec(n, 2.0), rng.vec(n, 5.0))
}

/// The test chains: vertical arms with 1, 2, 3, 5 links and random chains
/// of 1 to 7 joints (about a quarter prismatic), `per_size` of each.
pub fn test_chains(rng: &mut Rng, per_size: usize) -> Vec<(String, Chain)> {
    let mut out: Vec<(String, Chain)> =
        [1, 2, 3, 5].iter().map(|&l| (format!("vertical arm, {l} links"), vertical_arm(l))).collect();
    for n in 1..=7 {
        for k in 0..per_size {
            out.push((format!("random chain {n} joints #{k}"), random_chain(rng, n, 0.25)));
        }
    }
    out
}

/// Largest absolute difference.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Largest absolute value.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}
