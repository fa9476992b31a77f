//! Time-optimal motion along the path (eq. 23, §5), two independent solvers
//! on the same [`ConstraintSet`](crate::space::ConstraintSet):
//!
//! - `extremals`: the seed's method (max/min-acceleration curves joined at
//!   switching points),
//! - `reachability`: controllable sets and a greedy forward pass (TOPP-RA).
//!
//! Discretisation shared by both (the problem format's "check" reading):
//! `x = sd^2` is given at the grid points and linear in s between them, so
//! `u_i = (x_{i+1} - x_i) / (s_{i+1} - s_i)` is constant on interval i; the
//! rows of point i must hold at `(u_i, x_i)` for `i < N-1`, and at the last
//! point with `(u_{N-2}, x_{N-1})`.
//!
//! Around the solvers: [`motion`] turns a profile into times, joint motion
//! and torques; [`check`] checks any profile against the limits.

pub mod check;
pub mod extremals;
pub mod lp2;
pub mod motion;
pub mod profile;
pub mod reachability;

pub use profile::{Infeasible, Profile, SwitchKind, SwitchPoint};
