//! The whole method as one chain of plain functions, for the command line,
//! the benchmarks and the tests:
//!
//! problem -> robot + path -> joint path -> coefficients -> rows ->
//! polygons / MVC -> solution -> motion.
//!
//! Each stage is also public on its own; a caller runs them in order and
//! times each one with [`Timings`].

use crate::ik::{self, Derivatives, IkError, Task};
use crate::path::{CartesianPath, CartesianSamples, JointPath, JointSamples, PathError};
use crate::projection::{coefficients, Coefficients};
use crate::robot::builtin::VerticalArm;
use crate::robot::kinematics::tip_jacobian;
use crate::robot::Chain;
use crate::solve::extremals::Extremal;
use crate::solve::{Infeasible, Profile, SwitchPoint};
use crate::space::rows::{Friction, RowError, RowPlan};
use crate::space::{ConstraintSet, Side};
use nalgebra::{DVector, Matrix6xX, Vector3};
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
#[derive(Clone, Debug, Default)]
pub struct Timings {
    /// (stage, ms)
    pub stages: Vec<(&'static str, f64)>,
    /// Called with the name of each stage as it starts (a progress display).
    pub on_stage: Option<fn(&'static str)>,
}

impl Timings {
    /// Total over all stages.
    pub fn total(&self) -> f64 {
        self.stages.iter().map(|s| s.1).sum()
    }

    /// Time `f` as stage `name`.
    pub fn time<T>(&mut self, name: &'static str, f: impl FnOnce() -> T) -> T {
        if let Some(hook) = self.on_stage {
            hook(name);
        }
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

/// The limits of a problem, per joint, in SI units; `None` where not given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LimitSpec {
    /// Lower and upper driving torque per joint.
    pub torque: Option<(Vec<f64>, Vec<f64>)>,
    /// |qd_j| bound per joint.
    pub velocity: Option<Vec<f64>>,
    /// |qdd_j| bound per joint.
    pub acceleration: Option<Vec<f64>>,
    /// |d r_tip / dt| bound, m/s (Cartesian paths only).
    pub tool_speed: Option<f64>,
    /// Coulomb friction per joint, added to the torque rows.
    pub coulomb: Option<Vec<f64>>,
    /// Viscous damping per joint (inner approximation, see
    /// [`crate::space::rows::torque_rows`]).
    pub viscous: Option<Vec<f64>>,
}

/// Chords of the viscous-friction approximation: its error is at most
/// `|d q'| sd_max / (4 K)` (see [`crate::space::rows::torque_rows`]); 16
/// chords keep it under 1.6 % of the viscous torque at the top speed.
pub const VISCOUS_CHORDS: usize = 16;

/// The constraint rows of all limits on the grid of the coefficients, in
/// this order: torque, velocity, acceleration, tool speed. All kinds are
/// checked first, then every point's rows are written in one pass
/// ([`RowPlan`]).
pub fn constraint_set(
    chain: &Chain,
    coeffs: &Coefficients,
    cartesian: Option<&CartesianSamples>,
    limits: &LimitSpec,
) -> Result<ConstraintSet, RowError> {
    let n = coeffs.dof();
    let j = &coeffs.joints;
    let zeros = vec![0.0; n];
    let neg = |v: &[f64]| -> Vec<f64> { v.iter().map(|v| -v).collect() };
    let vmin = limits.velocity.as_deref().map(neg);
    let amin = limits.acceleration.as_deref().map(neg);
    let mut plan = RowPlan::new(coeffs.points());
    let friction;
    if let Some((lo, hi)) = &limits.torque {
        let coulomb = limits.coulomb.as_deref().unwrap_or(&zeros);
        let viscous = limits.viscous.as_deref().unwrap_or(&zeros);
        let with_friction = limits.coulomb.is_some() || limits.viscous.is_some();
        // The viscous approximation is fitted on [0, X] with X the largest
        // sd^2 the speed limits allow anywhere (or a generous 100 where none);
        // only rows with viscous friction use it.
        let x_range = if viscous.iter().any(|&d| d > 0.0) {
            limits
                .velocity
                .as_ref()
                .map(|v| {
                    (0..coeffs.points())
                        .map(|i| (0..n).map(|k| (v[k] / j.dq.row(i)[k].abs()).powi(2)).fold(f64::INFINITY, f64::min))
                        .fold(0.0, f64::max)
                })
                .filter(|x| x.is_finite() && *x > 0.0)
                .unwrap_or(100.0)
        } else {
            100.0
        };
        friction = Friction { coulomb, viscous, chords: VISCOUS_CHORDS, x_range };
        plan.torque(
            &coeffs.a,
            &coeffs.b,
            &coeffs.c,
            lo,
            hi,
            with_friction.then_some(&j.dq),
            with_friction.then_some(&friction),
        )?;
    }
    if let (Some(v), Some(vmin)) = (&limits.velocity, &vmin) {
        plan.velocity(&j.dq, vmin, v)?;
    }
    if let (Some(acc), Some(amin)) = (&limits.acceleration, &amin) {
        plan.acceleration(&j.dq, &j.ddq, amin, acc)?;
    }
    let norms: Vec<f64>;
    if let Some(v) = limits.tool_speed {
        // |r'(s)|: 1 on a Cartesian path by arc length (from the samples, so
        // that any parameterisation works); |J_v q'| on a joint path.
        norms = match cartesian {
            Some(cart) => cart.dr.rows().map(|d| Vector3::from_row_slice(d).norm()).collect(),
            None => {
                let mut jac = Matrix6xX::zeros(n);
                (0..coeffs.points())
                    .map(|i| {
                        tip_jacobian(chain, j.q.row(i), &mut jac);
                        (jac.fixed_rows::<3>(0) * DVector::from_row_slice(j.dq.row(i))).norm()
                    })
                    .collect()
            }
        };
        plan.tool_speed(&norms, v)?;
    }
    plan.build(coeffs.s().to_vec())
}

/// Which time-optimal solver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// The seed's extremals and switching points (§5.2).
    #[default]
    Extremals,
    /// Reachability analysis (TOPP-RA).
    Reachability,
}

/// What a solver returns, in one shape for both.
#[derive(Clone, Debug, PartialEq)]
pub struct Solved {
    /// The time-optimal profile x = sd^2 on the grid.
    pub profile: Profile,
    /// Switching points (extremals only; empty for reachability).
    pub switch_points: Vec<SwitchPoint>,
    /// The field of extremals (extremals only).
    pub extremals: Vec<Extremal>,
    /// Per grid point, the row and side that is active, if any.
    pub active: Vec<Option<(usize, Side)>>,
    /// The maximum velocity curve squared `x_L(s_i)` (eq. 14), `+inf` where
    /// no row bounds the speed, where the solver computes it on its way
    /// (extremals: `ExtremalSolution::mvc_x`); `None` for reachability, which
    /// needs none. A caller that wants the curve takes this one instead of
    /// computing it a second time.
    pub mvc_x: Option<Vec<f64>>,
}

/// The time-optimal profile by the chosen method.
pub fn solve_profile(
    cs: &ConstraintSet,
    method: Method,
    start_speed: f64,
    end_speed: f64,
) -> Result<Solved, Infeasible> {
    match method {
        Method::Extremals => {
            let s = crate::solve::extremals::solve(cs, start_speed, end_speed)?;
            Ok(Solved {
                profile: s.profile,
                switch_points: s.switch_points,
                extremals: s.extremals,
                active: s.active,
                mvc_x: Some(s.mvc_x),
            })
        }
        Method::Reachability => {
            let s = crate::solve::reachability::solve(cs, start_speed, end_speed)?;
            Ok(Solved {
                profile: s.profile,
                switch_points: Vec::new(),
                extremals: Vec::new(),
                active: s.active,
                mvc_x: None,
            })
        }
    }
}
