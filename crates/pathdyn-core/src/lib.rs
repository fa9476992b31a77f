//! # pathdyn-core
//!
//! Robot path dynamics after *Projecting robot dynamics onto trajectories*
//! (the seed paper, `shared/seed/`). The data flows one way, and each module is
//! one stage of it:
//!
//! | stage | module | paper |
//! |---|---|---|
//! | serial chains, kinematics, inverse / forward dynamics | [`robot`] | §2 eqs. (1)-(9), §4 eqs. (24)-(28), (38)-(39) |
//! | curves, splines, arc length | [`path`] | §4.2 eqs. (35)-(36) |
//! | joint path q(s) from a Cartesian path | [`ik`] | §4.1 eqs. (29)-(31) |
//! | tau = a(s) sdd + b(s) sd^2 + c(s), constraint forces | [`projection`] | eqs. (10)-(12), (37) |
//! | polygons, maximum velocity curve, ruled surfaces | [`space`] | §3 eqs. (13)-(22) |
//! | extremals, reachability, checking a motion | [`solve`] | eq. (23), §5 |
//! | forward simulation for verification | [`sim`] | |
//!
//! Every stage is a plain function of plain data. Tolerances live in [`tol`],
//! each with the reason for its value.
//!
//! Conventions: f64 SI units; angles in radians; `u = (sd^2)'` and `x = sd^2`
//! as in the paper's figures; the seed's `A(s)` is `a(s) / 2` here.

pub mod ik;
pub mod path;
pub mod pipeline;
pub mod projection;
pub mod robot;
pub mod series;
pub mod sim;
pub mod solve;
pub mod space;
pub mod tol;

pub use series::JointSeries;
