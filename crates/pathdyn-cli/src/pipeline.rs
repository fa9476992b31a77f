//! Every call into the core library happens here, one function per command.
//!
//! The core's algorithms (URDF loading, IK, projection, polygons, solvers)
//! are being written in parallel. Where a stage does not exist yet, its
//! function returns the error `not yet implemented: <stage>` (see
//! [`not_yet`]); nothing here fakes a result. Wire each stage where its
//! `not_yet` call stands.

use crate::cli::PlotKind;
use crate::output::{
    CheckJson, CoefficientsJson, EdgeJson, ExtremalJson, PolygonJson, ResultJson, SpaceJson, SurfaceJson,
    SwitchPointJson,
};
use crate::problem::Method;
use pathdyn_core::pipeline::{Method as CoreMethod, Solved};
use pathdyn_core::solve::extremals::ExtremalKind;
use pathdyn_core::solve::motion::{motion, Motion};
use pathdyn_core::space::mobility::max_velocity_curve;
use pathdyn_core::space::polygon::PolygonBuilder;
use std::collections::BTreeMap;
use crate::problem::{PathSpec, Problem, ProblemError, ResolvedLimits, RobotSource};
use crate::tables::SpeedProfile;
use anyhow::Result;
use nalgebra::Vector3;
use pathdyn_core::ik::{Derivatives, IkError, Task};
use pathdyn_core::path::{CartesianPath, CartesianSamples, JointPath, PathError};
use pathdyn_core::pipeline::{self as core_pipeline, LimitSpec, PathInput, PipelineError, Timings};
use pathdyn_core::projection::Coefficients;
use pathdyn_core::robot::{urdf, Chain};
use pathdyn_core::solve::Infeasible;
use pathdyn_core::space::mobility::{edge_name, MobilitySpace, SpaceError};
use pathdyn_core::space::polygon::EdgeTag;
use pathdyn_core::space::surface::{gamma_series, ruled_mesh};
use pathdyn_core::space::{ConstraintSet, Side};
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
        RobotSource::Urdf { file, base, tip, gravity } => {
            let mut chain = urdf::load_chain(file, base.as_deref(), tip.as_deref()).map_err(|e| ProblemError {
                file: problem.file.clone(),
                line: None,
                field: "robot.urdf".into(),
                reason: e.to_string(),
            })?;
            chain.gravity = Vector3::from(*gravity);
            chain
        }
    };
    // The second check, now that the joint count is known (a no-op repeat for
    // the built-in arm, whose count was known while reading).
    problem.check_joint_count(chain.dof())?;
    let joint_limits: Vec<_> = chain.joints.iter().map(|j| j.limits).collect();
    let limits = problem.limits.resolve(&problem.file, &joint_limits)?;
    Ok((chain, limits))
}

/// A problem error on a field of the problem file.
fn field_error(problem: &Problem, field: &str, reason: impl fmt::Display) -> anyhow::Error {
    ProblemError { file: problem.file.clone(), line: None, field: field.into(), reason: reason.to_string() }.into()
}

/// The path of the problem as the core's input.
pub fn path_input(problem: &Problem, chain: &Chain) -> Result<PathInput> {
    let field = |e: PathError| field_error(problem, "path", e);
    let cartesian = |path: CartesianPath, seed: &[f64]| -> Result<PathInput> {
        let arm = match &problem.robot {
            RobotSource::VerticalArm { arm, .. } => Some(arm),
            RobotSource::Urdf { .. } => None,
        };
        let task = Task::for_chain(chain.dof(), arm.is_some()).ok_or_else(|| {
            field_error(
                problem,
                "path.type",
                format!(
                    "a Cartesian path needs 3 or 6 joints (or the vertical arm with three links); this robot has {}",
                    chain.dof()
                ),
            )
        })?;
        let closed_form = arm.filter(|a| a.links.len() == 2 && chain.dof() == 3).cloned();
        Ok(PathInput::Cartesian { path, seed: seed.to_vec(), task, closed_form, derivatives: Derivatives::Analytic })
    };
    match &problem.path {
        PathSpec::JointWaypoints { table, .. } => {
            Ok(PathInput::Joint(JointPath::new(&table.s, &table.q).map_err(|e| field_error(problem, "path.file", e))?))
        }
        PathSpec::Line { from, to, ik_seed } => cartesian(CartesianPath::line(*from, *to).map_err(field)?, ik_seed),
        PathSpec::Circle { circle: c, ik_seed } => cartesian(
            CartesianPath::circle(c.center, c.radius, c.normal, c.start_angle, c.turns).map_err(field)?,
            ik_seed,
        ),
        PathSpec::Spiral { spiral: p, ik_seed } => {
            cartesian(CartesianPath::spiral(p.start, p.end_x, p.radius, p.turns, p.z).map_err(field)?, ik_seed)
        }
        PathSpec::Points { points, ik_seed, .. } => {
            cartesian(CartesianPath::points(points).map_err(|e| field_error(problem, "path.file", e))?, ik_seed)
        }
    }
}

/// A failure of the kinematic stages: an unreachable or singular point or a
/// joint leaving its range means the path cannot be followed (exit 3).
fn kinematic_error(e: PipelineError) -> anyhow::Error {
    match e {
        PipelineError::Ik(IkError::Task(reason)) => anyhow::anyhow!("inverse kinematics: {reason}"),
        PipelineError::Ik(ik) => {
            let (s, joint, limit) = match &ik {
                IkError::Unreachable { s, .. } => (*s, None, "workspace"),
                IkError::Singular { s, .. } => (*s, None, "singularity"),
                IkError::JointLimit { s, joint, .. } => (*s, Some(*joint), "position"),
                IkError::Task(_) => unreachable!("handled above"),
            };
            InfeasibleError(Infeasible { s, index: 0, joint, limit: limit.into(), reason: ik.to_string() }).into()
        }
        other => anyhow::anyhow!("{other}"),
    }
}

/// Robot, path, joint path and coefficients, timed.
pub struct Projected {
    /// The chain.
    pub chain: Chain,
    /// Its limits.
    pub limits: ResolvedLimits,
    /// The projected dynamics on the grid.
    pub coeffs: Coefficients,
    /// The tip's path samples (Cartesian paths).
    pub cartesian: Option<CartesianSamples>,
    /// Stage timings.
    pub timings: Timings,
}

/// The stages up to the coefficients.
pub fn project(problem: &Problem) -> Result<Projected> {
    let (chain, limits) = robot(problem)?;
    let input = path_input(problem, &chain)?;
    let mut timings = Timings::default();
    let (coeffs, cartesian) =
        core_pipeline::project(&chain, &input, problem.grid_points, &mut timings).map_err(kinematic_error)?;
    Ok(Projected { chain, limits, coeffs, cartesian, timings })
}

/// `pathdyn coefficients`: the projected dynamics.
pub fn coefficients(problem: &Problem) -> Result<CoefficientsJson> {
    let p = project(problem)?;
    let c = &p.coeffs;
    Ok(CoefficientsJson {
        s: c.s().to_vec(),
        q: c.joints.q.to_nested(),
        dq: c.joints.dq.to_nested(),
        ddq: c.joints.ddq.to_nested(),
        a: c.a.to_nested(),
        b: c.b.to_nested(),
        c: c.c.to_nested(),
    })
}

/// Everything `pathdyn solve` computes, for the JSON result and the plots.
pub struct Solution {
    /// Robot, coefficients, timings.
    pub projected: Projected,
    /// The constraint rows.
    pub constraints: ConstraintSet,
    /// The maximum velocity curve squared (polygons' MVC), `inf` where unbounded.
    pub x_max: Vec<f64>,
    /// The solver's output.
    pub solved: Solved,
    /// The motion along it.
    pub motion: Motion,
}

fn method(problem: &Problem) -> CoreMethod {
    match problem.method {
        Method::Extremals => CoreMethod::Extremals,
        Method::Reachability => CoreMethod::Reachability,
    }
}

/// All stages of `pathdyn solve`.
pub fn solution(problem: &Problem) -> Result<Solution> {
    let mut projected = project(problem)?;
    let cs = constraints(&mut projected)?;
    let mut x_max = Vec::new();
    projected
        .timings
        .time("mvc", || max_velocity_curve(&cs, &mut PolygonBuilder::new(), &mut x_max))
        .map_err(space_error)?;
    let b = problem.boundary;
    let solved = projected
        .timings
        .time("solve", || core_pipeline::solve_profile(&cs, method(problem), b.start_speed, b.end_speed))
        .map_err(InfeasibleError)?;
    let coulomb = limit_spec(&projected).coulomb;
    let motion = projected.timings.time("motion", || motion(&projected.coeffs, &solved.profile, coulomb.as_deref()));
    Ok(Solution { projected, constraints: cs, x_max, solved, motion })
}

/// `pathdyn solve`: the time-optimal motion.
pub fn solve(problem: &Problem) -> Result<ResultJson> {
    let clock = Stopwatch::start();
    let sol = solution(problem)?;
    let total = clock.total_ms();
    Ok(result_json(&sol, total))
}

/// The result file of a solution.
pub fn result_json(sol: &Solution, total_ms: f64) -> ResultJson {
    let m = &sol.motion;
    let cs = &sol.constraints;
    let name = |a: &Option<(usize, Side)>| {
        a.map(|(row, side)| EdgeJson { joint: cs.tags[row].joint, limit: cs.tags[row].limit_name(side) })
    };
    let mut stages: BTreeMap<String, f64> =
        sol.projected.timings.stages.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    stages.retain(|_, v| v.is_finite());
    ResultJson {
        duration: m.duration,
        s: m.s.clone(),
        sd: m.sd.clone(),
        sdd: m.sdd.clone(),
        t: m.t.clone(),
        q: m.q.to_nested(),
        qd: m.qd.to_nested(),
        qdd: m.qdd.to_nested(),
        torque: m.torque.to_nested(),
        mvc: sol.x_max.iter().map(|x| finite_or_none(x.sqrt())).collect(),
        switch_points: sol
            .solved
            .switch_points
            .iter()
            .map(|p| SwitchPointJson { s: p.s, kind: p.kind.name().to_string() })
            .collect(),
        active: sol.solved.active.iter().map(name).collect(),
        extremals: sol
            .solved
            .extremals
            .iter()
            .map(|e| ExtremalJson {
                kind: match e.kind {
                    ExtremalKind::Max => "max".into(),
                    ExtremalKind::Min => "min".into(),
                },
                s: e.s.clone(),
                sd2: e.x.clone(),
            })
            .collect(),
        timings_ms: crate::output::Timings { total: total_ms, stages },
    }
}

/// The problem's limits in the core's terms.
pub fn limit_spec(p: &Projected) -> LimitSpec {
    let l = &p.limits;
    let any = |v: &[f64]| v.iter().any(|x| x.is_finite());
    let friction = l.friction.then(|| {
        (
            p.chain.joints.iter().map(|j| j.friction).collect::<Vec<_>>(),
            p.chain.joints.iter().map(|j| j.damping).collect::<Vec<_>>(),
        )
    });
    LimitSpec {
        torque: (any(&l.torque_min) || any(&l.torque_max)).then(|| (l.torque_min.clone(), l.torque_max.clone())),
        velocity: any(&l.velocity).then(|| l.velocity.clone()),
        acceleration: any(&l.acceleration).then(|| l.acceleration.clone()),
        tool_speed: l.tool_speed.is_finite().then_some(l.tool_speed),
        coulomb: friction.as_ref().map(|f| f.0.clone()),
        viscous: friction.map(|f| f.1),
    }
}

/// The constraint rows of a projected problem.
pub fn constraints(p: &mut Projected) -> Result<ConstraintSet> {
    let spec = limit_spec(p);
    let cs = p
        .timings
        .time("constraints", || core_pipeline::constraint_set(&p.chain, &p.coeffs, p.cartesian.as_ref(), &spec))
        .map_err(|e| anyhow::anyhow!("constraint rows: {e}"))?;
    Ok(cs)
}

/// An empty polygon means the path cannot be followed (exit 3).
fn space_error(e: SpaceError) -> anyhow::Error {
    match &e {
        SpaceError::Empty { s, index, clash, .. } => {
            let first = clash.iter().find(|c| c.limit != "x_min").or(clash.first());
            InfeasibleError(Infeasible {
                s: *s,
                index: *index,
                joint: first.and_then(|c| c.joint),
                limit: first.map_or("unknown".into(), |c| c.limit.clone()),
                reason: e.to_string(),
            })
            .into()
        }
        _ => anyhow::anyhow!("mobility space: {e}"),
    }
}

/// JSON has no infinity: an unbounded x_max is written as null.
fn finite_or_none(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// `pathdyn space`: the mobility space, and its mesh when asked for.
pub fn space(problem: &Problem, want_mesh: bool) -> Result<(SpaceJson, Option<Mesh>)> {
    let mut p = project(problem)?;
    let cs = constraints(&mut p)?;
    let space = p.timings.time("polygons", || MobilitySpace::build(&cs)).map_err(space_error)?;
    let polygons = space
        .polygons
        .iter()
        .map(|poly| PolygonJson {
            vertices: poly.vertices.clone(),
            edges: poly
                .edges
                .iter()
                .map(|t| {
                    let (joint, limit) = edge_name(&cs, *t);
                    EdgeJson { joint, limit }
                })
                .collect(),
            unbounded: poly.unbounded,
        })
        .collect();
    // Ruled-surface geometry (§3.3) of every row that bounds some polygon
    // and has alpha != 0 somewhere: gamma and its derivatives along s.
    let mut used = vec![false; cs.m()];
    for poly in &space.polygons {
        for t in &poly.edges {
            if let EdgeTag::Row { row, .. } = t {
                used[*row] = true;
            }
        }
    }
    let surfaces = (0..cs.m())
        .filter(|&r| used[r])
        .filter_map(|r| {
            let g = gamma_series(&cs, r);
            g.iter().any(|v| v[0].is_finite()).then(|| SurfaceJson {
                joint: cs.tags[r].joint,
                limit: cs.tags[r].limit_name(Side::Upper).trim_end_matches("_max").to_string(),
                gamma: g.iter().map(|v| finite_or_none(v[0])).collect(),
                gamma_d: g.iter().map(|v| finite_or_none(v[1])).collect(),
                gamma_dd: g.iter().map(|v| finite_or_none(v[2])).collect(),
            })
        })
        .collect();
    let mesh = want_mesh.then(|| {
        let m = ruled_mesh(&space, 2);
        Mesh { vertices: m.vertices, triangles: m.triangles }
    });
    let json = SpaceJson {
        s: space.s.clone(),
        x_max: space.x_max.iter().map(|&x| finite_or_none(x)).collect(),
        polygons,
        surfaces,
    };
    Ok((json, mesh))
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
