//! The reaction recursions allocate nothing once the workspace and outputs
//! exist, also after the chain's joints change (the cache refreshes in
//! place): a counting global allocator (per thread) sees no allocation.

mod support;

use nalgebra::{Isometry3, Translation3};
use pathdyn_core::robot::reactions::{joint_wrenches, path_reaction_coefficients, ReactionWorkspace};
use support::alloc::{allocs, Counting};
use support::dynamics::{random_chain, random_state, Rng};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn reaction_recursions_do_not_allocate() {
    let mut rng = Rng::new(43);
    let mut chain = random_chain(&mut rng, 7, 0.3);
    let n = chain.dof();
    let mut ws = ReactionWorkspace::new(&chain);
    let (q, qd, qdd) = random_state(&mut rng, &chain);
    let (mut w, mut a, mut b, mut c) = (vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n]);
    let before = allocs();
    for _ in 0..10 {
        joint_wrenches(&chain, &mut ws, &q, &qd, &qdd, &mut w);
        path_reaction_coefficients(&chain, &mut ws, &q, &qd, &qdd, &mut a, &mut b, &mut c);
    }
    assert_eq!(allocs() - before, 0, "the recursions allocated");
    // A changed joint origin refreshes the cache without allocating, and the
    // result follows the change.
    let w0 = w.clone();
    chain.joints[3].origin = Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.3), chain.joints[3].origin.rotation);
    let before = allocs();
    joint_wrenches(&chain, &mut ws, &q, &qd, &qdd, &mut w);
    assert_eq!(allocs() - before, 0, "the cache refresh allocated");
    assert_ne!(w, w0, "the workspace did not follow the chain's change");
    let mut fresh = ReactionWorkspace::new(&chain);
    let mut w2 = vec![[0.0; 6]; n];
    joint_wrenches(&chain, &mut fresh, &q, &qd, &qdd, &mut w2);
    assert_eq!(w, w2, "a refreshed workspace must equal a new one");
}
