//! Rigid-body dynamics named as in Featherstone's book and Pinocchio:
//! inverse dynamics by RNEA, the joint-space mass matrix by CRBA, the gravity
//! and Coriolis vectors, forward dynamics. (API fixed; implementation in
//! progress.)
//!
//! Equation of motion: `tau = M(q) qdd + C(q, qd) qd + g(q)`.

use super::Chain;
use nalgebra::DMatrix;

/// Scratch space for the recursions, sized for one chain; allocate it once
/// and reuse it, the recursions then allocate nothing.
#[derive(Clone, Debug)]
pub struct Workspace {
    _private: (),
}

impl Workspace {
    /// Scratch space for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let _ = chain;
        Self { _private: () }
    }
}

/// Inverse dynamics by the recursive Newton-Euler algorithm, gravity included:
/// `tau = ID(q, qd, qdd)`.
pub fn rnea(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
    let _ = (chain, ws, q, qd, qdd, tau);
    todo!("rnea")
}

/// Joint-space mass matrix `M(q)` by the composite rigid-body algorithm
/// (`m` is `n x n`; both triangles are filled).
pub fn crba(chain: &Chain, ws: &mut Workspace, q: &[f64], m: &mut DMatrix<f64>) {
    let _ = (chain, ws, q, m);
    todo!("crba")
}

/// Gravity torques `g(q) = ID(q, 0, 0)`.
pub fn gravity_torques(chain: &Chain, ws: &mut Workspace, q: &[f64], g: &mut [f64]) {
    let _ = (chain, ws, q, g);
    todo!("gravity_torques")
}

/// Coriolis and centrifugal torques `C(q, qd) qd = ID(q, qd, 0) - g(q)`.
pub fn coriolis_torques(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], c: &mut [f64]) {
    let _ = (chain, ws, q, qd, c);
    todo!("coriolis_torques")
}

/// Forward dynamics `qdd = FD(q, qd, tau)`.
pub fn forward_dynamics(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) {
    let _ = (chain, ws, q, qd, tau, qdd);
    todo!("forward_dynamics")
}

/// a = M q', b = M q'' + C(q, q') q', c = g(q) in one sweep (stub).
#[allow(clippy::too_many_arguments)]
pub fn path_coefficients(
    chain: &Chain,
    ws: &mut Workspace,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
) {
    let _ = (chain, ws, q, dq, ddq, a, b, c);
    todo!("path_coefficients")
}
