//! The recursions allocate nothing once the workspace and outputs exist:
//! a counting global allocator (per thread) sees no allocation during them.

mod support;

use nalgebra::{DMatrix, Matrix6xX};
use pathdyn_core::robot::dynamics::*;
use pathdyn_core::robot::kinematics::{tip_jacobian, tip_jacobian_dot, tip_jacobian_dot_qd};
use support::alloc::{allocs, Counting};
use support::dynamics::*;

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn recursions_do_not_allocate() {
    let mut rng = Rng::new(41);
    let mut chain = random_chain(&mut rng, 7, 0.3);
    let n = chain.dof();
    let mut ws = Workspace::new(&chain);
    let (q, qd, qdd) = random_state(&mut rng, &chain);
    let (mut t, mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut m = DMatrix::zeros(n, n);
    let mut j = Matrix6xX::zeros(n);
    let mut jd = Matrix6xX::zeros(n);
    let mut run = |chain: &pathdyn_core::robot::Chain, ws: &mut Workspace| {
        rnea(chain, ws, &q, &qd, &qdd, &mut t);
        crba(chain, ws, &q, &mut m);
        gravity_torques(chain, ws, &q, &mut t);
        coriolis_torques(chain, ws, &q, &qd, &mut t);
        forward_dynamics(chain, ws, &q, &qd, &qdd, &mut t);
        path_coefficients(chain, ws, &q, &qd, &qdd, &mut a, &mut b, &mut c);
        tip_jacobian(chain, &q, &mut j);
        tip_jacobian_dot(chain, &q, &qd, &mut jd);
        std::hint::black_box(tip_jacobian_dot_qd(chain, &q, &qd));
    };
    let before = allocs();
    run(&chain, &mut ws);
    assert_eq!(allocs(), before, "allocation in a recursion");
    // A changed joint origin refreshes the cache in place, still no allocation.
    chain.joints[3].origin.translation.vector.x += 0.1;
    let before = allocs();
    run(&chain, &mut ws);
    assert_eq!(allocs(), before, "allocation when refreshing the cache");
    // The counter works: a Vec allocates.
    let before = allocs();
    std::hint::black_box(vec![1.0; 10]);
    assert!(allocs() > before);
}

/// The grid projection allocates its scratch once per call: as many
/// allocations for 1000 points as for 5, and nothing that grows with N.
#[test]
fn grid_projection_allocates_per_call_not_per_point() {
    use pathdyn_core::robot::batch::path_coefficients_grid;
    let mut rng = Rng::new(42);
    let chain = random_chain(&mut rng, 7, 0.3);
    let n = chain.dof();
    let count = |points: usize| {
        let v: Vec<f64> = (0..points * n).map(|k| (k as f64 * 0.37).sin()).collect();
        let (mut a, mut b, mut c) = (vec![0.0; v.len()], vec![0.0; v.len()], vec![0.0; v.len()]);
        let before = allocs();
        path_coefficients_grid(&chain, &v, &v, &v, &mut a, &mut b, &mut c);
        allocs() - before
    };
    let (few, many) = (count(5), count(1000));
    assert_eq!(few, many, "allocations grow with the number of points");
    assert!(many <= 8, "{many} allocations for one call");
}
