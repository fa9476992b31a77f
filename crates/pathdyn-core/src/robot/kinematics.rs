//! Forward kinematics: body poses, the tip pose, the tip Jacobian and its
//! time derivative. (API fixed; implementation in progress.)

use super::Chain;
use nalgebra::{Isometry3, Matrix6xX, Vector6};

/// World pose of every body frame at `q` (`out.len() == chain.dof()`).
pub fn body_poses(chain: &Chain, q: &[f64], out: &mut [Isometry3<f64>]) {
    let _ = (chain, q, out);
    todo!("body_poses")
}

/// World pose of the tip frame at `q`.
pub fn tip_pose(chain: &Chain, q: &[f64]) -> Isometry3<f64> {
    let _ = (chain, q);
    todo!("tip_pose")
}

/// Tip Jacobian in the world frame, `6 x n`: rows 0-2 the linear velocity of
/// the tip point, rows 3-5 the angular velocity, `[v; w] = J(q) qd`.
pub fn tip_jacobian(chain: &Chain, q: &[f64], j: &mut Matrix6xX<f64>) {
    let _ = (chain, q, j);
    todo!("tip_jacobian")
}

/// `Jdot(q, qd) qd`: the tip's acceleration (linear: of the tip point; angular)
/// when `qdd = 0`, world frame, so that `[a; alpha] = J qdd + Jdot qd`.
pub fn tip_jacobian_dot_qd(chain: &Chain, q: &[f64], qd: &[f64]) -> Vector6<f64> {
    let _ = (chain, q, qd);
    todo!("tip_jacobian_dot_qd")
}
