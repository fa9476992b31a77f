//! Forces of a holonomic tip constraint along the path (eq. 12, §4.2
//! eq. 37, §5.4).
//!
//! The tip is held by a constraint `Phi(r) = 0` whose gradient rows are fixed
//! world directions `n_1..n_k` (the seed's example: the tip stays at
//! `z = const`, one row `n = e_z`; a polishing surface, a ground contact).
//! In joint space the constraint's Jacobian is `W = J_p^T N^T` (n x k, `J_p`
//! the tip's linear Jacobian, `N` the k x 3 matrix of the rows).
//!
//! Let the drives supply only the part of the needed torques that moves the
//! robot along the constraint, and the constraint take the rest. With the
//! dynamically consistent projector `P = W (W^T M^-1 W)^-1 W^T M^-1`,
//!
//! `tau_needed = a sdd + b sd^2 + c = (I - P) tau_needed + P tau_needed`,
//!
//! the constraint torques are `f^c = P tau_needed = W lambda`, where
//! `lambda = (W^T M^-1 W)^-1 W^T M^-1 tau_needed` is the force the
//! constraint exerts on the tip along its rows. Along a path that satisfies
//! the constraint, `W^T q' = 0`, so `W^T M^-1 a = W^T q' = 0` and `P a = 0`:
//! the constraint forces do not depend on sdd (the seed's remark in §5.4),
//!
//! `f^c = beta sd^2 + gamma`, `beta = P b`, `gamma = P c`.
//!
//! This is eq. (12): the seed's `beta` carries
//! `W^T M^-1 (velocity terms) - ŵ`, and `W^T M^-1 b = W^T q'' + W^T M^-1 C q'` with `W^T q'' = -ŵ / sd^2`
//! from differentiating `Phi(r(s)) = 0` twice; its `gamma` is `P c` with
//! `c = -J^T f^e`; and its `tau(s)` is the projection `P` of the drive
//! torques, which the split above sets to zero.

use super::Coefficients;
use crate::robot::dynamics::{crba, Workspace};
use crate::robot::kinematics::tip_jacobian;
use crate::robot::Chain;
use crate::JointSeries;
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};

/// The constraint force coefficients on a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintForces {
    /// The world directions the tip is held along (k rows).
    pub normals: Vec<Vector3<f64>>,
    /// Joint-space constraint torques `f^c = beta sd^2 + gamma`: beta, N x n.
    pub beta: JointSeries,
    /// gamma, N x n.
    pub gamma: JointSeries,
    /// The tip force along each normal, `lambda = lambda_beta sd^2 +
    /// lambda_gamma`: lambda_beta, N x k.
    pub lambda_beta: JointSeries,
    /// lambda_gamma, N x k.
    pub lambda_gamma: JointSeries,
}

/// Why the constraint forces cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConstraintError {
    /// The constraint rows are not independent at the tip, in joint space.
    #[error("the tip constraint is degenerate at s = {s:.6} (its rows are dependent in joint space)")]
    Degenerate {
        /// Where.
        s: f64,
    },
    /// No rows given, or a zero row.
    #[error("a tip constraint needs at least one non-zero direction")]
    NoRows,
}

/// The coefficients of the constraint forces along the path.
pub fn constraint_forces(
    chain: &Chain,
    coeffs: &Coefficients,
    normals: &[Vector3<f64>],
) -> Result<ConstraintForces, ConstraintError> {
    if normals.is_empty() || normals.iter().any(|v| v.norm() == 0.0 || !v.iter().all(|x| x.is_finite())) {
        return Err(ConstraintError::NoRows);
    }
    let n = chain.dof();
    let k = normals.len();
    let points = coeffs.points();
    let mut ws = Workspace::new(chain);
    let mut mass = DMatrix::zeros(n, n);
    let mut jac = Matrix6xX::zeros(n);
    let mut w = DMatrix::zeros(n, k);
    let mut out = ConstraintForces {
        normals: normals.to_vec(),
        beta: JointSeries::zeros(points, n),
        gamma: JointSeries::zeros(points, n),
        lambda_beta: JointSeries::zeros(points, k),
        lambda_gamma: JointSeries::zeros(points, k),
    };
    for i in 0..points {
        let q = coeffs.joints.q.row(i);
        crba(chain, &mut ws, q, &mut mass);
        tip_jacobian(chain, q, &mut jac);
        for (r, nr) in normals.iter().enumerate() {
            for j in 0..n {
                w[(j, r)] = nr[0] * jac[(0, j)] + nr[1] * jac[(1, j)] + nr[2] * jac[(2, j)];
            }
        }
        let Some(chol) = mass.clone().cholesky() else { return Err(ConstraintError::Degenerate { s: coeffs.s()[i] }) };
        let minv_w = chol.solve(&w); // M^-1 W, n x k
        let schur = w.transpose() * &minv_w; // W^T M^-1 W, k x k
        let Some(schur) = schur.cholesky() else { return Err(ConstraintError::Degenerate { s: coeffs.s()[i] }) };
        for (src, lam_out, f_out) in [
            (coeffs.b.row(i), &mut out.lambda_beta, &mut out.beta),
            (coeffs.c.row(i), &mut out.lambda_gamma, &mut out.gamma),
        ] {
            // lambda = (W^T M^-1 W)^-1 (M^-1 W)^T v
            let v = DVector::from_column_slice(src);
            let lam = schur.solve(&(minv_w.transpose() * v));
            let f = &w * &lam;
            lam_out.row_mut(i).copy_from_slice(lam.as_slice());
            f_out.row_mut(i).copy_from_slice(f.as_slice());
        }
    }
    Ok(out)
}
