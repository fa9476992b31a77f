//! The whole method as one chain of plain functions, for the command line,
//! the benchmarks and the tests:
//!
//! problem -> robot + path -> joint path -> coefficients -> rows ->
//! polygons / MVC -> solution -> motion.
//!
//! Each stage is also public on its own; [`solve`] runs them in order and
//! times each one.

use crate::ik::{self, Derivatives, IkError, Task};
use crate::path::{CartesianPath, CartesianSamples, JointPath, JointSamples, PathError};
use crate::projection::{coefficients, Coefficients};
use crate::robot::builtin::VerticalArm;
use crate::robot::Chain;
use std::time::Instant;

/// The path a problem prescribes.
#[derive(Clone, Debug, PartialEq)]
pub enum PathInput {
    /// A spline through joint waypoints; s is the spline's parameter.
    Joint(JointPath),
    /// A Cartesian curve of the tip, s its arc length.
    Cartesian {
        /// The curve.
        path: CartesianPath,
        /// Picks the IK branch at s = 0.
        seed: Vec<f64>,
        /// The IK task (position, plus what the joint count asks for).
        task: Task,
        /// The two-link vertical arm, solved in closed form (eqs. 30-31).
        closed_form: Option<VerticalArm>,
        /// Analytic derivatives or the seed's central differences.
        derivatives: Derivatives,
    },
}

/// Why a problem cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PipelineError {
    /// The path is not well formed.
    #[error("path: {0}")]
    Path(#[from] PathError),
    /// The tip cannot follow the path.
    #[error("inverse kinematics: {0}")]
    Ik(#[from] IkError),
}

/// Wall time of each stage, in milliseconds, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// (stage, ms)
    pub stages: Vec<(&'static str, f64)>,
}

impl Timings {
    /// Total over all stages.
    pub fn total(&self) -> f64 {
        self.stages.iter().map(|s| s.1).sum()
    }

    /// Time `f` as stage `name`.
    pub fn time<T>(&mut self, name: &'static str, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let out = f();
        self.stages.push((name, t0.elapsed().as_secs_f64() * 1e3));
        out
    }
}

/// The joint path on an even grid of `points` (both ends included), and the
/// Cartesian samples it came from, for a Cartesian path.
pub fn joint_path(
    chain: &Chain,
    path: &PathInput,
    points: usize,
) -> Result<(JointSamples, Option<CartesianSamples>), PipelineError> {
    match path {
        PathInput::Joint(jp) => Ok((jp.sample(points)?, None)),
        PathInput::Cartesian { path, seed, task, closed_form, derivatives } => {
            let cart = path.sample(points)?;
            let joints = match closed_form {
                Some(arm) => {
                    let mut j = ik::vertical_arm_closed_form(arm, &cart, seed)?;
                    if *derivatives == Derivatives::CentralDifferences {
                        let JointSamples { s, q, dq, ddq } = &mut j;
                        ik::central_differences(s, q, dq, ddq);
                    }
                    j
                }
                None => ik::solve_path(chain, &cart, seed, task, *derivatives)?,
            };
            Ok((joints, Some(cart)))
        }
    }
}

/// Joint path and projected dynamics.
pub fn project(
    chain: &Chain,
    path: &PathInput,
    points: usize,
    timings: &mut Timings,
) -> Result<(Coefficients, Option<CartesianSamples>), PipelineError> {
    let (joints, cart) = timings.time("joint_path", || joint_path(chain, path, points))?;
    let coeffs = timings.time("coefficients", || coefficients(chain, joints));
    Ok((coeffs, cart))
}
