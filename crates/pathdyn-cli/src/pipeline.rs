//! Every call into the core library happens here, one function per command:
//! the checked problem becomes the core's plain inputs, the stages run in
//! order (timed by the core's `pipeline::Timings`), and their outputs become
//! the result structs of `output.rs`. Failures are mapped to the exit status
//! of the problem format: a problem error (2), the path cannot be followed
//! (3, [`InfeasibleError`]).

use crate::cli::PlotKind;
use crate::output::render_atomic;
use crate::output::{
    CheckJson, CoefficientsJson, EdgeJson, ExtremalJson, PolygonJson, ResultJson, SimulationJson, SpaceJson,
    SurfaceJson, SwitchPointJson, ViolationJson,
};
use crate::problem::Method;
use crate::problem::{PathSpec, Problem, ProblemError, ResolvedLimits, RobotSource};
use crate::tables::SpeedProfile;
use anyhow::Result;
use nalgebra::Vector3;
use pathdyn_core::ik::{Derivatives, IkError, Task};
use pathdyn_core::path::{CartesianPath, CartesianSamples, JointPath, PathError};
use pathdyn_core::pipeline::{self as core_pipeline, LimitSpec, PathInput, PipelineError, Timings};
use pathdyn_core::pipeline::{Method as CoreMethod, Solved};
use pathdyn_core::projection::constraint::{constraint_forces, ConstraintForces};
use pathdyn_core::projection::Coefficients;
use pathdyn_core::robot::batch::path_wrenches_along_grid;
use pathdyn_core::robot::kinematics::{body_poses, tip_pose};
use pathdyn_core::robot::reactions::{reaction_coefficients, BearingLoads, ReactionCoefficients};
use pathdyn_core::robot::{urdf, Chain};
use pathdyn_core::sim::{simulate, SimOptions};
use pathdyn_core::solve::check::{check as check_profile, resample_speed};
use pathdyn_core::solve::extremals::ExtremalKind;
use pathdyn_core::solve::motion::{motion, Motion};
use pathdyn_core::solve::Infeasible;
use pathdyn_core::solve::Profile;
use pathdyn_core::space::mobility::max_velocity_curve;
use pathdyn_core::space::mobility::{edge_name, MobilitySpace, SpaceError};
use pathdyn_core::space::polygon::EdgeTag;
use pathdyn_core::space::polygon::PolygonBuilder;
use pathdyn_core::space::reaction_rows::{limits_from_bounds, reaction_rows, DEFAULT_SIDES};
use pathdyn_core::space::surface::{gamma_series, ruled_mesh};
use pathdyn_core::space::{ConstraintSet, Side};
use pathdyn_core::JointSeries;
use pathdyn_plot::{self as plot, Curve, CurveKind, JointCurve, PolygonView, Units};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::path::PathBuf;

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
/// `grid_index(s)` finds the grid point of an s the IK names.
fn kinematic_error(e: PipelineError, grid_index: impl Fn(f64) -> usize) -> anyhow::Error {
    match e {
        PipelineError::Ik(IkError::Task(reason)) => anyhow::anyhow!("inverse kinematics: {reason}"),
        PipelineError::Ik(ik) => {
            let (s, joint, limit) = match &ik {
                IkError::Unreachable { s, .. } => (*s, None, "workspace"),
                IkError::Singular { s, .. } => (*s, None, "singularity"),
                IkError::JointLimit { s, joint, .. } => (*s, Some(*joint), "position"),
                IkError::Task(_) => unreachable!("handled above"),
            };
            InfeasibleError(Infeasible { s, index: grid_index(s), joint, limit: limit.into(), reason: ik.to_string() })
                .into()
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
    /// Joint reaction coefficients, once computed.
    pub reactions: Option<ReactionCoefficients>,
}

/// A joint path may reach past a URDF position limit by this much (rad or
/// m) before it counts as crossing it: a waypoint placed exactly on the
/// limit comes back from the spline with a rounding error of a few ulps.
pub const POSITION_LIMIT_SLACK: f64 = 1e-9;

/// A joint-waypoint path must stay within the joints' position limits (the
/// URDF's `lower`/`upper`, carried with the chain): the first grid point
/// where a joint is outside is where the path cannot be followed (exit 3).
/// Cartesian paths get the same check from the inverse kinematics.
fn check_position_limits(chain: &Chain, coeffs: &Coefficients) -> Result<()> {
    let s = coeffs.s();
    for (i, q) in coeffs.joints.q.rows().enumerate() {
        for (j, (&qj, joint)) in q.iter().zip(&chain.joints).enumerate() {
            let l = &joint.limits;
            let (side, bound) = if qj < l.lower - POSITION_LIMIT_SLACK {
                ("below its lower", l.lower)
            } else if qj > l.upper + POSITION_LIMIT_SLACK {
                ("above its upper", l.upper)
            } else {
                continue;
            };
            let reason = format!("joint {j} (`{}`) is at q = {qj}, {side} position limit {bound}", joint.name);
            return Err(InfeasibleError(Infeasible {
                s: s[i],
                index: i,
                joint: Some(j),
                limit: "position".into(),
                reason,
            })
            .into());
        }
    }
    Ok(())
}

/// The stages up to the coefficients.
pub fn project(problem: &Problem) -> Result<Projected> {
    let (chain, limits) = robot(problem)?;
    crate::progress::start(problem.grid_points);
    let mut timings = Timings { on_stage: Some(crate::progress::stage), ..Timings::default() };
    let input = timings.time("path", || path_input(problem, &chain))?;
    let (coeffs, cartesian) =
        core_pipeline::project(&chain, &input, problem.grid_points, &mut timings).map_err(|e| {
            // The IK runs on the even grid over the path's length.
            let length = match &input {
                PathInput::Cartesian { path, .. } => path.length(),
                PathInput::Joint(j) => j.s_range().1 - j.s_range().0,
            };
            let last = problem.grid_points.saturating_sub(1);
            kinematic_error(e, |s| ((s / length) * last as f64).round().clamp(0.0, last as f64) as usize)
        })?;
    if matches!(input, PathInput::Joint(_)) {
        check_position_limits(&chain, &coeffs)?;
    }
    Ok(Projected { chain, limits, coeffs, cartesian, timings, reactions: None })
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
    /// The forces of the tip contact (`[constraint]`), when there is one.
    pub contact: Option<ConstraintForces>,
    /// The reaction wrench of every joint at every grid point.
    pub joint_wrenches: Vec<Vec<[f64; 6]>>,
    /// Set when the requested solver failed and the other one's verified
    /// profile is reported.
    pub solver_note: Option<String>,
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
    // The maximum velocity curve by the polygons (eq. 14), for the result's
    // `mvc`, timed as its own stage; an empty polygon is an error that names
    // the clashing limits.
    let polygon_mvc = |timings: &mut Timings| -> Result<Vec<f64>> {
        let mut x_max = Vec::new();
        timings.time("mvc", || max_velocity_curve(&cs, &mut PolygonBuilder::new(), &mut x_max)).map_err(space_error)?;
        Ok(x_max)
    };
    let b = problem.boundary;
    let requested = method(problem);
    let first =
        projected.timings.time("solve", || core_pipeline::solve_profile(&cs, requested, b.start_speed, b.end_speed));
    // The two solvers are independent: when the requested one finds no way,
    // the other is asked too. Where it finds a profile that passes the check
    // against every limit, that verified profile is the answer, and the
    // result says which solver failed where (`solver_note`); otherwise the
    // requested solver's diagnosis stands (exit 3). An empty polygon is
    // reported as such first, before either solver's diagnosis.
    let (mut solved, solver_note, x_max) = match first {
        Ok(s) => (s, None, None),
        Err(why) => {
            let x_max = polygon_mvc(&mut projected.timings)?;
            let other = match requested {
                CoreMethod::Extremals => CoreMethod::Reachability,
                CoreMethod::Reachability => CoreMethod::Extremals,
            };
            let second = projected
                .timings
                .time("solve_second", || core_pipeline::solve_profile(&cs, other, b.start_speed, b.end_speed));
            match second {
                Ok(s) if check_profile(&cs, &s.profile).feasible => {
                    let note = format!(
                        "the {requested:?} solver found no way ({}); the {other:?} solver's profile, checked against every limit, is reported",
                        InfeasibleError(why)
                    )
                    .to_lowercase();
                    eprintln!("warning: {note}");
                    (s, Some(note), Some(x_max))
                }
                _ => return Err(InfeasibleError(why).into()),
            }
        }
    };
    // The extremals solver computes the same curve on its way (its own
    // implementation, eq. 14): taken from it rather than computed twice.
    let x_max = match x_max.or_else(|| solved.mvc_x.take()) {
        Some(x) => x,
        None => polygon_mvc(&mut projected.timings)?,
    };
    stalled(problem, &cs, &solved.profile)?;
    let coulomb = limit_spec(&projected).coulomb;
    let motion = projected.timings.time("motion", || motion(&projected.coeffs, &solved.profile, coulomb.as_deref()));
    let contact = if problem.tip_normals.is_empty() {
        None
    } else {
        let normals: Vec<Vector3<f64>> = problem.tip_normals.iter().map(|n| Vector3::from(*n)).collect();
        let forces = projected
            .timings
            .time("constraint_forces", || constraint_forces(&projected.chain, &projected.coeffs, &normals))
            .map_err(|e| field_error(problem, "constraint.tip_normals", e))?;
        Some(forces)
    };
    let joint_wrenches = wrenches_along(&mut projected, &motion);
    Ok(Solution { projected, constraints: cs, x_max, solved, motion, contact, joint_wrenches, solver_note })
}

/// A profile that rests (x = 0) on a whole grid step never gets past it:
/// its duration is infinite. The solvers return such a profile when a limit
/// holds sd at 0 (a zero speed limit on a joint the path moves) or when the
/// grid is too coarse to leave a boundary at rest (two points, both speeds
/// 0). The first is infeasible (exit 3, naming the row that allows no
/// x > 0 there), the second an invalid grid (exit 2).
fn stalled(problem: &Problem, cs: &ConstraintSet, profile: &Profile) -> Result<()> {
    let x = &profile.x;
    let Some(i) = (0..x.len().saturating_sub(1)).find(|&i| x[i] <= 0.0 && x[i + 1] <= 0.0) else {
        return Ok(());
    };
    // A row that no x > 0 satisfies at either end of the step (u = 0).
    let tiny = f64::MIN_POSITIVE.sqrt();
    for k in [i, i + 1] {
        let rows = cs.rows(k);
        for r in 0..rows.len() {
            let v = rows.value(r, 0.0, tiny);
            let side = if v > rows.hi[r] {
                Side::Upper
            } else if v < rows.lo[r] {
                Side::Lower
            } else {
                continue;
            };
            let tag = &cs.tags[r];
            let reason = "no speed sd > 0 is allowed here, so the motion cannot pass".to_string();
            return Err(InfeasibleError(Infeasible {
                s: cs.s[k],
                index: k,
                joint: tag.joint,
                limit: tag.limit_name(side),
                reason,
            })
            .into());
        }
    }
    Err(field_error(
        problem,
        "grid.points",
        format!(
            "is too coarse: the motion rests (sd = 0) on the whole grid step from s = {} to s = {} and never \
             passes it; use more points (or a boundary speed > 0)",
            cs.s[i],
            cs.s[i + 1]
        ),
    ))
}

/// `pathdyn solve`: the time-optimal motion. `timings_ms.total` is the sum
/// of the stages: all the work from the parsed problem (robot and path files
/// read) to the solution.
pub fn solve(problem: &Problem) -> Result<ResultJson> {
    let sol = solution(problem)?;
    Ok(result_json(&sol, sol.projected.timings.total()))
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
        constraint_torque: sol.contact.as_ref().map(|c| along(&c.beta, &c.gamma, &m.sd)).unwrap_or_default(),
        constraint_force: sol
            .contact
            .as_ref()
            .map(|c| along(&c.lambda_beta, &c.lambda_gamma, &m.sd))
            .unwrap_or_default(),
        reactions: sol.joint_wrenches.clone(),
        solver_note: sol.solver_note.clone(),
        simulation: None,
        timings_ms: crate::output::Timings { total: total_ms, stages },
    }
}

/// Forward simulation of a solution's torques with the default settings.
pub fn simulation(sol: &Solution) -> Result<SimulationJson> {
    let opts = SimOptions::default();
    let r = simulate(&sol.projected.chain, &sol.motion, &opts).map_err(|e| anyhow::anyhow!("simulation: {e}"))?;
    Ok(SimulationJson {
        max_tip_deviation: r.max_tip_deviation,
        arrival_time: r.arrival_time,
        predicted_duration: r.predicted_duration,
        dt: opts.dt,
        kp: opts.kp,
        kd: opts.kd,
    })
}

/// `beta sd^2 + gamma` at every grid point (eq. 12 along a motion).
fn along(beta: &JointSeries, gamma: &JointSeries, sd: &[f64]) -> Vec<Vec<f64>> {
    (0..sd.len()).map(|i| beta.row(i).iter().zip(gamma.row(i)).map(|(b, g)| b * sd[i] * sd[i] + g).collect()).collect()
}

/// A triangle mesh of the mobility space's surface, in (s, x, u).
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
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

/// The constraint rows of a projected problem, joint-load limits included.
pub fn constraints(p: &mut Projected) -> Result<ConstraintSet> {
    let spec = limit_spec(p);
    let mut cs = p
        .timings
        .time("constraints", || core_pipeline::constraint_set(&p.chain, &p.coeffs, p.cartesian.as_ref(), &spec))
        .map_err(|e| anyhow::anyhow!("constraint rows: {e}"))?;
    let l = &p.limits;
    let loads = limits_from_bounds(&l.joint_radial_force, &l.joint_axial_force, &l.joint_bending_moment);
    if !loads.is_empty() {
        ensure_reactions(p)?;
        let rc = p.reactions.as_ref().expect("just computed");
        p.timings
            .time("reaction_rows", || reaction_rows(&mut cs, &p.chain, rc, &loads, DEFAULT_SIDES))
            .map_err(|e| anyhow::anyhow!("joint-load rows: {e}"))?;
    }
    Ok(cs)
}

/// The joint reaction coefficients on the grid, computed once into
/// `p.reactions` (kept, not copied: a megabyte at 1000 points of a 7-joint
/// robot).
pub fn ensure_reactions(p: &mut Projected) -> Result<()> {
    if p.reactions.is_none() {
        let rc = p
            .timings
            .time("reactions", || reaction_coefficients(&p.chain, &p.coeffs.joints))
            .map_err(|e| anyhow::anyhow!("joint reactions: {e}"))?;
        p.reactions = Some(rc);
    }
    Ok(())
}

/// The reaction wrenches along a motion, [N][n][6] (force xyz, moment xyz
/// about the origin of body j's frame, in body j's frame): from the
/// reaction coefficients where the joint-load rows needed them anyway, else
/// in one sweep that stores no coefficient tables (the same numbers, bit for
/// bit). Empty if the motion is not on the grid.
fn wrenches_along(p: &mut Projected, m: &Motion) -> Vec<Vec<[f64; 6]>> {
    let n = p.chain.dof();
    let j = &p.coeffs.joints;
    if m.sdd.len() != j.s.len() || m.sd.len() != j.s.len() || n == 0 {
        return Vec::new();
    }
    let sd2: Vec<f64> = m.sd.iter().map(|v| v * v).collect();
    let flat = match &p.reactions {
        Some(rc) => p.timings.time("reactions_along", || rc.along(&m.sdd, &sd2)).unwrap_or_default(),
        None => {
            let mut out = vec![[0.0; 6]; j.s.len() * n];
            p.timings.time("reactions", || {
                path_wrenches_along_grid(
                    &p.chain,
                    j.q.as_flat(),
                    j.dq.as_flat(),
                    j.ddq.as_flat(),
                    &m.sdd,
                    &sd2,
                    &mut out,
                )
            });
            out
        }
    };
    flat.chunks(n).map(|c| c.to_vec()).collect()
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
///
/// The profile's sd is read linearly in s onto the problem's grid; the check
/// and the torques follow the discretisation of the problem format.
pub fn check(problem: &Problem, profile: &SpeedProfile) -> Result<CheckJson> {
    let mut p = project(problem)?;
    let cs = constraints(&mut p)?;
    let x = resample_speed(&profile.s, &profile.sd, cs.s.as_slice());
    let given = Profile { s: cs.s.clone(), x };
    let report = check_profile(&cs, &given);
    let coulomb = limit_spec(&p).coulomb;
    let m = motion(&p.coeffs, &given, coulomb.as_deref());
    Ok(CheckJson {
        reactions: wrenches_along(&mut p, &m),
        feasible: report.feasible,
        violations: report
            .violations
            .iter()
            .map(|v| ViolationJson {
                s: v.s,
                joint: cs.tags[v.row].joint,
                limit: cs.tags[v.row].limit_name(v.side),
                excess: v.excess,
            })
            .collect(),
        torque: m.torque.to_nested(),
    })
}

/// What a plot is drawn from.
pub enum PlotInput<'a> {
    /// Computed from a problem.
    Problem(&'a Problem),
    /// A result of `pathdyn solve`.
    Result(&'a ResultJson),
}

/// Unit of the path coordinate: metres on a Cartesian path, none on joint
/// waypoints (s is the spline's parameter).
fn s_unit(problem: &Problem) -> Units {
    Units { s: if matches!(problem.path, PathSpec::JointWaypoints { .. }) { "1".into() } else { "m".into() } }
}

fn polygon_views(space: &MobilitySpace, cs: &ConstraintSet, picks: &[usize]) -> Vec<PolygonView> {
    picks
        .iter()
        .map(|&i| {
            let p = &space.polygons[i];
            PolygonView {
                s: space.s[i],
                vertices: p.vertices.clone(),
                edge_labels: p
                    .edges
                    .iter()
                    .map(|t| match edge_name(cs, *t) {
                        (Some(j), l) => format!("joint {j} {l}"),
                        (None, l) => l,
                    })
                    .collect(),
            }
        })
        .collect()
}

/// `count` indices spread evenly over `0..n` (both ends included).
fn spread(n: usize, count: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let count = count.clamp(1, n);
    let mut v: Vec<usize> = (0..count).map(|k| if count == 1 { 0 } else { k * (n - 1) / (count - 1) }).collect();
    v.dedup();
    v
}

/// The phase plot's series, x = sd^2: the MVC `(s, x)`, the extremals, the
/// switching points `(s, x, kind)` and the time-optimal profile `(s, x)`.
type PhaseData = (Vec<(f64, f64)>, Vec<Curve>, Vec<(f64, f64, String)>, Vec<(f64, f64)>);

fn phase_data(r: &ResultJson) -> PhaseData {
    let mvc: Vec<(f64, f64)> = r.s.iter().zip(&r.mvc).filter_map(|(s, v)| v.map(|v| (*s, v * v))).collect();
    let curves = r
        .extremals
        .iter()
        .map(|e| Curve {
            kind: if e.kind == "max" { CurveKind::Max } else { CurveKind::Min },
            points: e.s.iter().copied().zip(e.sd2.iter().copied()).collect(),
        })
        .collect();
    let profile: Vec<(f64, f64)> = r.s.iter().zip(&r.sd).map(|(s, v)| (*s, v * v)).collect();
    let switches = r
        .switch_points
        .iter()
        .map(|p| {
            let i = r.s.partition_point(|s| *s < p.s).min(r.s.len().saturating_sub(1));
            (p.s, r.sd[i] * r.sd[i], p.kind.clone())
        })
        .collect();
    (mvc, curves, switches, profile)
}

fn torque_curves(r: &ResultJson, limits: Option<&ResolvedLimits>, names: &[String]) -> Vec<JointCurve> {
    let n = r.torque.first().map_or(0, Vec::len);
    (0..n)
        .map(|j| JointCurve {
            name: format!("T{j} ({})", names.get(j).map_or("", String::as_str)),
            values: r.torque.iter().map(|row| row[j]).collect(),
            limits: limits.map(|l| (l.torque_min[j], l.torque_max[j])),
        })
        .collect()
}

/// Draw one plot into `output` (atomically).
pub fn plot(kind: PlotKind, input: PlotInput, output: &Path) -> Result<()> {
    let problem = match input {
        PlotInput::Problem(p) => p,
        PlotInput::Result(r) => {
            let draw = |f: &Path| -> Result<()> {
                match kind {
                    PlotKind::Torques => {
                        plot::torques(f, "Driving torques", "t [s]", "torque [N m]", &r.t, &torque_curves(r, None, &[]))?
                    }
                    PlotKind::Extremals => {
                        let (mvc, curves, switches, profile) = phase_data(r);
                        plot::phase_plane(f, "Extremals", &mvc, &curves, &switches, &profile, &Units { s: "s".into() })?
                    }
                    other => anyhow::bail!(
                        "a {other:?} plot needs the problem (the robot and the mobility space): give the problem file instead of the result"
                    ),
                }
                Ok(())
            };
            return render_atomic(output, draw);
        }
    };
    let sol = solution(problem)?;
    let r = result_json(&sol, 0.0);
    draw_kind(kind, problem, &sol, &r, output)
}

fn draw_kind(kind: PlotKind, problem: &Problem, sol: &Solution, r: &ResultJson, output: &Path) -> Result<()> {
    let units = s_unit(problem);
    let cs = &sol.constraints;
    let names: Vec<String> = sol.projected.chain.joints.iter().map(|j| j.name.clone()).collect();
    let needs_space = matches!(kind, PlotKind::Polygons | PlotKind::Space3d | PlotKind::PolygonStack);
    let space = if needs_space { Some(MobilitySpace::build(cs).map_err(space_error)?) } else { None };
    render_atomic(output, |f| {
        match kind {
            PlotKind::Polygons => {
                let sp = space.as_ref().expect("built above");
                let views = polygon_views(sp, cs, &spread(sp.s.len(), 6));
                plot::polygons(f, "Polygons of possible motion at six points", &views, &units)?
            }
            PlotKind::PolygonStack => {
                let sp = space.as_ref().expect("built above");
                let views = polygon_views(sp, cs, &spread(sp.s.len(), 80));
                plot::polygon_stack(f, "All polygons along the path", &views, &units)?
            }
            PlotKind::Space3d => {
                let sp = space.as_ref().expect("built above");
                let views = polygon_views(sp, cs, &spread(sp.s.len(), 80));
                plot::space3d(f, "Mobility space", &views, &units)?
            }
            PlotKind::Extremals => {
                let (mvc, curves, switches, profile) = phase_data(r);
                plot::phase_plane(
                    f,
                    "Field of extremals and the time-optimal profile",
                    &mvc,
                    &curves,
                    &switches,
                    &profile,
                    &units,
                )?
            }
            PlotKind::Torques => plot::torques(
                f,
                "Driving torques along the time-optimal motion",
                "t [s]",
                "torque [N m]",
                &r.t,
                &torque_curves(r, Some(&sol.projected.limits), &names),
            )?,
            PlotKind::JointLoads => {
                let chain = &sol.projected.chain;
                let l = &sol.projected.limits;
                let mut curves = Vec::new();
                for (j, joint) in chain.joints.iter().enumerate() {
                    let loads: Vec<BearingLoads> =
                        sol.joint_wrenches.iter().map(|w| BearingLoads::of(&joint.axis, &w[j])).collect();
                    let lim = |v: f64| v.is_finite().then_some((f64::NEG_INFINITY, v));
                    curves.push(JointCurve {
                        name: format!("radial force {j} ({})", names[j]),
                        values: loads.iter().map(|b| b.radial_norm()).collect(),
                        limits: l.joint_radial_force.get(j).copied().and_then(lim),
                    });
                }
                plot::torques(
                    f,
                    "Radial bearing force of every joint along the motion",
                    "t [s]",
                    "force [N]",
                    &r.t,
                    &curves,
                )?
            }
            PlotKind::ConstraintTorques => {
                if r.constraint_torque.is_empty() {
                    anyhow::bail!(
                        "the problem has no [constraint] tip_normals: there are no constraint torques to draw"
                    );
                }
                let n = r.constraint_torque[0].len();
                let curves: Vec<JointCurve> = (0..n)
                    .map(|j| JointCurve {
                        name: format!("constraint torque {j} ({})", names[j]),
                        values: r.constraint_torque.iter().map(|row| row[j]).collect(),
                        limits: None,
                    })
                    .collect();
                plot::torques(
                    f,
                    "Constraint torques that hold the tip on its contact",
                    "t [s]",
                    "torque [N m]",
                    &r.t,
                    &curves,
                )?
            }
            PlotKind::Path3d => {
                let chain = &sol.projected.chain;
                let q = &sol.motion.q;
                let tip: Vec<[f64; 3]> = q.rows().map(|qi| tip_pose(chain, qi).translation.vector.into()).collect();
                let mut frames = vec![nalgebra::Isometry3::identity(); chain.dof()];
                let poses = spread(q.len(), 6)
                    .into_iter()
                    .map(|i| {
                        body_poses(chain, q.row(i), &mut frames);
                        let mut pts: Vec<[f64; 3]> = vec![[0.0; 3]];
                        pts.extend(frames.iter().map(|f| -> [f64; 3] { f.translation.vector.into() }));
                        pts.push(tip[i]);
                        pts.dedup();
                        pts
                    })
                    .collect::<Vec<_>>();
                plot::path3d(f, "The path and the robot at six poses", &tip, &poses)?
            }
        }
        Ok(())
    })
}

/// The standard plots of a solved problem into a folder: file names.
pub fn standard_plots(problem: &Problem, sol: &Solution, dir: &Path) -> Result<Vec<PathBuf>> {
    let r = result_json(sol, 0.0);
    let mut out = Vec::new();
    for (kind, name) in [
        (PlotKind::Polygons, "polygons"),
        (PlotKind::PolygonStack, "polygon-stack"),
        (PlotKind::Space3d, "space3d"),
        (PlotKind::Extremals, "extremals"),
        (PlotKind::Torques, "torques"),
        (PlotKind::Path3d, "path3d"),
        (PlotKind::JointLoads, "joint-loads"),
        (PlotKind::ConstraintTorques, "constraint-torques"),
    ] {
        if kind == PlotKind::ConstraintTorques && sol.contact.is_none() {
            continue;
        }
        for ext in ["svg", "png"] {
            let f = dir.join(format!("{name}.{ext}"));
            draw_kind(kind, problem, sol, &r, &f)?;
            out.push(f);
        }
    }
    Ok(out)
}
