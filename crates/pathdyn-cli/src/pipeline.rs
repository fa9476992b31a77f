//! Every call into the core library happens here, one function per command.
//!
//! The core's algorithms (URDF loading, IK, projection, polygons, solvers)
//! are being written in parallel. Where a stage does not exist yet, its
//! function returns the error `not yet implemented: <stage>` (see
//! [`not_yet`]); nothing here fakes a result. Wire each stage where its
//! `not_yet` call stands.

use crate::cli::PlotKind;
use crate::output::{CheckJson, CoefficientsJson, ResultJson, SpaceJson};
use crate::problem::{Problem, ResolvedLimits, RobotSource};
use crate::tables::SpeedProfile;
use anyhow::Result;
use nalgebra::Vector3;
use pathdyn_core::robot::Chain;
use pathdyn_core::solve::Infeasible;
use std::fmt;
use std::path::Path;
use std::time::Instant;

/// A stage of the core that is not there yet.
pub fn not_yet(stage: &str) -> anyhow::Error {
    anyhow::anyhow!("not yet implemented: {stage}")
}

/// The path cannot be followed within the limits (exit status 3).
#[derive(Debug)]
pub struct InfeasibleError(pub Infeasible);

impl fmt::Display for InfeasibleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let i = &self.0;
        let whose = match i.joint {
            Some(j) => format!("the {} limit of joint {j}", i.limit),
            None => format!("the {} limit", i.limit),
        };
        write!(
            f,
            "the path cannot be followed within the limits: at s = {} (grid point {}), {whose} closes the way",
            i.s, i.index
        )?;
        if !i.reason.is_empty() {
            write!(f, ": {}", i.reason)?;
        }
        Ok(())
    }
}

impl std::error::Error for InfeasibleError {}

/// Wall time per stage, for `timings_ms`.
pub struct Stopwatch {
    start: Instant,
    last: Instant,
    /// Stage name and milliseconds.
    pub stages: Vec<(String, f64)>,
}

impl Stopwatch {
    /// Start now.
    pub fn start() -> Self {
        let now = Instant::now();
        Self { start: now, last: now, stages: Vec::new() }
    }

    /// Close the stage `name` (time since the previous stage ended).
    pub fn lap(&mut self, name: &str) {
        let now = Instant::now();
        self.stages.push((name.to_string(), (now - self.last).as_secs_f64() * 1e3));
        self.last = now;
    }

    /// Milliseconds since start.
    pub fn total_ms(&self) -> f64 {
        self.start.elapsed().as_secs_f64() * 1e3
    }
}

/// The robot as a chain, and the problem's limits per joint.
pub fn robot(problem: &Problem) -> Result<(Chain, ResolvedLimits)> {
    let chain = match &problem.robot {
        RobotSource::VerticalArm { arm, gravity } => {
            let mut chain = arm.chain();
            chain.gravity = Vector3::from(*gravity);
            chain
        }
        RobotSource::Urdf { .. } => {
            // Wire: pathdyn_core::robot::urdf::load_chain(file, base.as_deref(), tip.as_deref()),
            // its UrdfError mapped to a ProblemError on field `robot.urdf` (exit 2), then set gravity.
            return Err(not_yet("URDF loading (robot::urdf::load_chain)"));
        }
    };
    // The second check, now that the joint count is known (a no-op repeat for
    // the built-in arm, whose count was known while reading).
    problem.check_joint_count(chain.dof())?;
    let joint_limits: Vec<_> = chain.joints.iter().map(|j| j.limits).collect();
    let limits = problem.limits.resolve(&problem.file, &joint_limits)?;
    Ok((chain, limits))
}

/// `pathdyn solve`: the time-optimal motion.
pub fn solve(problem: &Problem) -> Result<ResultJson> {
    let mut clock = Stopwatch::start();
    let (_chain, _limits) = robot(problem)?;
    clock.lap("robot");
    // Wire, in order: path (path::), joint path q(s) (ik::), projection a, b, c
    // (projection::), constraint rows (space::constraints), MVC and the solver
    // chosen by problem.method (solve::), an Infeasible mapped to
    // InfeasibleError (exit 3); then fill ResultJson with timings from `clock`.
    Err(not_yet("solve (path, IK, projection, mobility space, time-optimal solver)"))
}

/// `pathdyn coefficients`: the projected dynamics.
pub fn coefficients(problem: &Problem) -> Result<CoefficientsJson> {
    let (_chain, _limits) = robot(problem)?;
    Err(not_yet("coefficients (path, IK, projection)"))
}

/// A triangle mesh of the mobility space's surface, in (u, x, s).
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// `pathdyn space`: the mobility space, and its mesh when asked for.
pub fn space(problem: &Problem, want_mesh: bool) -> Result<(SpaceJson, Option<Mesh>)> {
    let (_chain, _limits) = robot(problem)?;
    let _ = want_mesh;
    Err(not_yet("mobility space (path, IK, projection, polygons)"))
}

/// `pathdyn check`: a given motion against the mobility space.
pub fn check(problem: &Problem, profile: &SpeedProfile) -> Result<CheckJson> {
    let (_chain, _limits) = robot(problem)?;
    let _ = profile;
    Err(not_yet("check (path, IK, projection, mobility space, profile check)"))
}

/// What a plot is drawn from.
pub enum PlotInput<'a> {
    /// Computed from a problem.
    Problem(&'a Problem),
    /// A result of `pathdyn solve`.
    Result(&'a ResultJson),
}

/// One plot as the bytes of its file (format by `output`'s extension).
pub fn plot(kind: PlotKind, input: PlotInput, output: &Path) -> Result<Vec<u8>> {
    let _ = (input, output);
    Err(not_yet(&format!("plot {kind:?} (pathdyn-plot)").to_lowercase()))
}

/// The standard plots of a solved problem: file name and bytes.
pub fn standard_plots(problem: &Problem, result: &ResultJson) -> Result<Vec<(String, Vec<u8>)>> {
    let _ = (problem, result);
    Err(not_yet("plots (pathdyn-plot)"))
}
