//! Random vertical arms for the paper tests, drawn from [`SplitMix64`] in one
//! fixed order (link by link: length, inertia choice, inertia, centre of
//! mass, mass; then the base inertia), so every test sees the arms it did.

use super::rng::SplitMix64;
use pathdyn_core::robot::builtin::{Link, VerticalArm};

/// A random arm of `n` links.
pub fn random_arm(rng: &mut SplitMix64, n: usize) -> VerticalArm {
    let links = (0..n)
        .map(|_| {
            let length = rng.uniform(0.2, 1.0);
            let inertia = if rng.uniform(0.0, 1.0) < 0.5 { None } else { Some(rng.uniform(0.01, 0.5)) };
            Link { length, com: rng.uniform(0.1, 0.9) * length, mass: rng.uniform(0.5, 12.0), inertia }
        })
        .collect();
    VerticalArm { base_inertia: rng.uniform(0.1, 2.0), links }
}

/// The default arm, then `per` random arms for each link count of `counts`,
/// in that order.
pub fn arms_with(rng: &mut SplitMix64, counts: &[usize], per: usize) -> Vec<VerticalArm> {
    let mut v = vec![VerticalArm::default()];
    for &n in counts {
        for _ in 0..per {
            v.push(random_arm(rng, n));
        }
    }
    v
}
