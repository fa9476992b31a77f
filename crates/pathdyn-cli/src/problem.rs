//! The problem file (`shared/spec/problem-format.md`, v1): TOML as read
//! ([`RawProblem`], every section `deny_unknown_fields`), then checked into a
//! [`Problem`] of plain data.
//!
//! Checking happens in two steps. [`Problem::load`] reads and checks
//! everything that can be checked from the file alone; for the built-in arm
//! the joint count is known (links + 1), so it also runs the second step.
//! For a URDF robot the joint count is known only once the chain is loaded:
//! the pipeline then calls [`Problem::check_joint_count`] and
//! [`Limits::resolve`] with what the URDF gave.
//!
//! Every error is a [`ProblemError`]: the problem file, the field as a dotted
//! path (`limits.torque[2]`) and the reason. The command exits with status 2
//! on it.

use crate::tables::{self, JointTable};
use pathdyn_core::robot::builtin::{Link, VerticalArm};
use pathdyn_core::robot::{JointLimits, DEFAULT_GRAVITY};
use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// The largest grid accepted. Far above any useful resolution (the seed's
/// figures need hundreds of points); it turns a typo with extra zeros into an
/// error naming `grid.points` instead of an allocation failure mid-run.
pub const MAX_GRID_POINTS: usize = 10_000_000;

/// The built-in robots, by the name `[robot] builtin` takes.
pub const BUILTINS: &[&str] = &["vertical-arm"];

/// The path types, by the name `[path] type` takes.
pub const PATH_TYPES: &[&str] = &["joint-waypoints", "line", "circle", "spiral", "points"];

/// The problem is invalid: which file, which field, why.
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemError {
    /// The problem file (or the file given on the command line).
    pub file: PathBuf,
    /// 1-based line in `file`, where known.
    pub line: Option<usize>,
    /// The field as a dotted path, e.g. `limits.torque[2]`; empty when the
    /// whole file is meant (a TOML syntax error).
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid problem {}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for ProblemError {}

/// Which solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The seed's extremals (§5.2), the default.
    #[default]
    Extremals,
    /// Backward reachable sets, then a forward pass.
    Reachability,
}

// ---------------------------------------------------------------- raw TOML --

/// The file as TOML gives it, before any check but the types.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProblem {
    /// `[robot]`
    pub robot: RawRobot,
    /// `[path]`
    pub path: RawPath,
    /// `[limits]` (required: at least one limit).
    pub limits: Option<RawLimits>,
    /// `[grid]`
    pub grid: RawGrid,
    /// `[boundary]`, default: start and end at rest.
    pub boundary: Option<RawBoundary>,
    /// `[solver]`, default: extremals.
    pub solver: Option<RawSolver>,
    /// `[constraint]`: a holonomic contact that holds the tip (optional).
    pub constraint: Option<RawConstraint>,
}

/// `[constraint]`: the tip is held along fixed world directions (the seed's
/// ground or process contact, §4.2 eq. 37, §5.4); the result then reports the
/// forces of that contact along the motion.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConstraint {
    /// One or more world directions, e.g. `[[0.0, 0.0, 1.0]]` for z = const.
    pub tip_normals: Vec<[f64; 3]>,
}

/// `[robot]`: either `urdf` (+ `base`, `tip`) or `builtin` (+ `base_inertia`, `links`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    /// URDF file, relative to the problem file.
    pub urdf: Option<String>,
    /// First link of the chain in the URDF.
    pub base: Option<String>,
    /// Last link of the chain in the URDF.
    pub tip: Option<String>,
    /// Gravity in the base frame, m/s^2.
    pub gravity: Option<[f64; 3]>,
    /// Name of a built-in robot.
    pub builtin: Option<String>,
    /// `vertical-arm`: inertia about z of what turns with joint 0.
    pub base_inertia: Option<f64>,
    /// `vertical-arm`: the links from the base up.
    pub links: Option<Vec<RawLink>>,
}

/// One link of `vertical-arm`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLink {
    /// m
    pub length: f64,
    /// m from the joint axis
    pub com: f64,
    /// kg
    pub mass: f64,
    /// kg m^2 about the centre of mass, transverse
    pub inertia: Option<f64>,
}

/// `[path]`: all fields of all types; which belong to which type is checked
/// after reading.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPath {
    /// `joint-waypoints`, `line`, `circle`, `spiral` or `points`.
    #[serde(rename = "type")]
    pub kind: String,
    /// CSV of `joint-waypoints` or `points`.
    pub file: Option<String>,
    /// `line`
    pub from: Option<[f64; 3]>,
    /// `line`
    pub to: Option<[f64; 3]>,
    /// `circle`
    pub center: Option<[f64; 3]>,
    /// `circle`, `spiral`
    pub radius: Option<f64>,
    /// `circle`
    pub normal: Option<[f64; 3]>,
    /// `circle`
    pub start_angle_deg: Option<f64>,
    /// `circle`, `spiral`
    pub turns: Option<f64>,
    /// `spiral`: `[xi0, eta0]`
    pub start: Option<[f64; 2]>,
    /// `spiral`
    pub end_x: Option<f64>,
    /// `spiral`
    pub z: Option<f64>,
    /// Cartesian paths: the joint vector at s = 0.
    pub ik_seed: Option<Vec<f64>>,
}

/// `[limits]`; `torque` and `velocity` are a list or the word `"urdf"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    /// list or `"urdf"`
    pub torque: Option<toml::Value>,
    /// list, with `torque_max`
    pub torque_min: Option<Vec<f64>>,
    /// list, with `torque_min`
    pub torque_max: Option<Vec<f64>>,
    /// list or `"urdf"`
    pub velocity: Option<toml::Value>,
    /// list
    pub acceleration: Option<Vec<f64>>,
    /// m/s
    pub tool_speed: Option<f64>,
    /// `"urdf"`
    pub friction: Option<String>,
    /// list of numbers (radial force, N) or tables `{ radial, axial }`
    pub joint_force: Option<toml::Value>,
    /// list of numbers (bending moment, N m)
    pub joint_moment: Option<toml::Value>,
}

/// `[grid]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGrid {
    /// Number of grid points, both ends included.
    pub points: i64,
}

/// `[boundary]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundary {
    /// sd at s = 0
    pub start_speed: Option<f64>,
    /// sd at the end
    pub end_speed: Option<f64>,
}

/// `[solver]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSolver {
    /// `extremals` or `reachability`
    pub method: Option<Method>,
}

// ------------------------------------------------------------ checked data --

/// Where the robot comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotSource {
    /// A URDF file; the chain from `base` to `tip`.
    Urdf {
        /// Absolute or relative to the working directory (already resolved
        /// against the problem file's folder).
        file: PathBuf,
        /// First link, default the root.
        base: Option<String>,
        /// Last link, default the only leaf.
        tip: Option<String>,
        /// Gravity in the base frame.
        gravity: [f64; 3],
    },
    /// The built-in vertical arm.
    VerticalArm {
        /// Its parameters.
        arm: VerticalArm,
        /// Gravity in the base frame.
        gravity: [f64; 3],
    },
}

impl RobotSource {
    /// The joint count when it is known without loading anything.
    pub fn known_joint_count(&self) -> Option<usize> {
        match self {
            RobotSource::Urdf { .. } => None,
            RobotSource::VerticalArm { arm, .. } => Some(arm.links.len() + 1),
        }
    }
}

/// A circle (problem format: `type = "circle"`), angles in radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    /// m
    pub center: [f64; 3],
    /// m, > 0
    pub radius: f64,
    /// Unit normal.
    pub normal: [f64; 3],
    /// rad
    pub start_angle: f64,
    /// > 0
    pub turns: f64,
}

/// The seed's spiral, eq. (35) with `sin` for y (ERRATA.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Spiral {
    /// `[xi0, eta0]`, m
    pub start: [f64; 2],
    /// xiE, m
    pub end_x: f64,
    /// m, > 0
    pub radius: f64,
    /// > 0
    pub turns: f64,
    /// m
    pub z: f64,
}

/// The path, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum PathSpec {
    /// Joint-space waypoints, one cubic spline per joint.
    JointWaypoints {
        /// The CSV, resolved.
        file: PathBuf,
        /// Its contents.
        table: JointTable,
    },
    /// A straight line of the tip.
    Line {
        /// m
        from: [f64; 3],
        /// m
        to: [f64; 3],
        /// joint vector at s = 0
        ik_seed: Vec<f64>,
    },
    /// A circle of the tip.
    Circle {
        /// geometry
        circle: Circle,
        /// joint vector at s = 0
        ik_seed: Vec<f64>,
    },
    /// The seed's spiral.
    Spiral {
        /// geometry
        spiral: Spiral,
        /// joint vector at s = 0
        ik_seed: Vec<f64>,
    },
    /// Tip points, one cubic spline per coordinate over chord length.
    Points {
        /// The CSV, resolved.
        file: PathBuf,
        /// Its points, m.
        points: Vec<[f64; 3]>,
        /// joint vector at s = 0
        ik_seed: Vec<f64>,
    },
}

impl PathSpec {
    /// The IK seed of a Cartesian path; `None` for joint waypoints.
    pub fn ik_seed(&self) -> Option<&[f64]> {
        match self {
            PathSpec::JointWaypoints { .. } => None,
            PathSpec::Line { ik_seed, .. }
            | PathSpec::Circle { ik_seed, .. }
            | PathSpec::Spiral { ik_seed, .. }
            | PathSpec::Points { ik_seed, .. } => Some(ik_seed),
        }
    }

    /// The type name of the format.
    pub fn type_name(&self) -> &'static str {
        match self {
            PathSpec::JointWaypoints { .. } => "joint-waypoints",
            PathSpec::Line { .. } => "line",
            PathSpec::Circle { .. } => "circle",
            PathSpec::Spiral { .. } => "spiral",
            PathSpec::Points { .. } => "points",
        }
    }
}

/// Per-joint values given in the file, or "take them from the URDF".
#[derive(Clone, Debug, PartialEq)]
pub enum PerJoint {
    /// One value per joint.
    Values(Vec<f64>),
    /// `"urdf"`
    Urdf,
}

/// Torque limits as given.
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueLimits {
    /// `|tau_i| <= torque[i]`, or the URDF effort.
    Symmetric(PerJoint),
    /// `torque_min[i] <= tau_i <= torque_max[i]`.
    Range {
        /// N m
        min: Vec<f64>,
        /// N m
        max: Vec<f64>,
    },
}

/// `[limits]`, checked (all numbers finite; bounds >= 0; at least one given).
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Driving torques.
    pub torque: Option<TorqueLimits>,
    /// Joint speeds.
    pub velocity: Option<PerJoint>,
    /// Joint accelerations (symmetric).
    pub acceleration: Option<Vec<f64>>,
    /// Tip speed, m/s.
    pub tool_speed: Option<f64>,
    /// Coulomb friction and damping from the URDF `<dynamics>`.
    pub friction_from_urdf: bool,
    /// Bearing-force limits per joint (`[limits] joint_force`).
    pub joint_force: Option<Vec<JointForceLimit>>,
    /// Largest bending moment per joint, N m (`[limits] joint_moment`;
    /// `inf` where none).
    pub joint_moment: Option<Vec<f64>>,
}

/// The force limits of one joint's bearing, N (`None`: no bound). Forces
/// are those the joint transmits to its child body, split along the joint
/// axis (see `pathdyn_core::robot::reactions::BearingLoads`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointForceLimit {
    /// Largest norm of the force perpendicular to the axis.
    pub radial: Option<f64>,
    /// Largest |force along the axis|.
    pub axial: Option<f64>,
}

/// Limits per joint with the URDF's values filled in; `inf` where no bound.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedLimits {
    /// Lower torque bound per joint (`-inf` where none).
    pub torque_min: Vec<f64>,
    /// Upper torque bound per joint (`+inf` where none).
    pub torque_max: Vec<f64>,
    /// |qd_i| bound (`inf` where none).
    pub velocity: Vec<f64>,
    /// |qdd_i| bound (`inf` where none).
    pub acceleration: Vec<f64>,
    /// Tip speed bound (`inf` where none).
    pub tool_speed: f64,
    /// Whether friction and damping of the chain count.
    pub friction: bool,
    /// Largest radial (bearing) force per joint, N (`inf` where none).
    pub joint_radial_force: Vec<f64>,
    /// Largest |axial force| per joint, N (`inf` where none).
    pub joint_axial_force: Vec<f64>,
    /// Largest bending moment per joint, N m (`inf` where none).
    pub joint_bending_moment: Vec<f64>,
}

/// `[boundary]`, checked: finite, >= 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// sd at s = 0
    pub start_speed: f64,
    /// sd at the end
    pub end_speed: f64,
}

/// A checked problem: plain data for the pipeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The problem file as given.
    pub file: PathBuf,
    /// The robot.
    pub robot: RobotSource,
    /// The path.
    pub path: PathSpec,
    /// The limits.
    pub limits: Limits,
    /// Number of grid points (>= 2).
    pub grid_points: usize,
    /// Start and end speeds.
    pub boundary: Boundary,
    /// The solver.
    pub method: Method,
    /// World directions along which a contact holds the tip (`[constraint]
    /// tip_normals`), unit length; empty when there is none.
    pub tip_normals: Vec<[f64; 3]>,
}

// ------------------------------------------------------------------ checks --

/// Builds errors about one file.
struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, field: impl Into<String>, reason: impl Into<String>) -> ProblemError {
        ProblemError { file: self.file.to_path_buf(), line: None, field: field.into(), reason: reason.into() }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, ProblemError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be a finite number, not {v}")))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ProblemError> {
        self.finite(field, v)?;
        if v < 0.0 {
            return Err(self.err(field, format!("must be >= 0, not {v}")));
        }
        Ok(v)
    }

    fn positive(&self, field: &str, v: f64) -> Result<f64, ProblemError> {
        self.finite(field, v)?;
        if v <= 0.0 {
            return Err(self.err(field, format!("must be > 0, not {v}")));
        }
        Ok(v)
    }

    fn finite_all(&self, field: &str, v: &[f64]) -> Result<(), ProblemError> {
        for (i, &x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), x)?;
        }
        Ok(())
    }

    /// Every value finite and >= 0. A bound of 0 is allowed:
    /// `|tau_i| <= 0` or `|qd_i| <= 0` is a limit like any other (the
    /// spec's rows), and whether the path can be followed within it is the
    /// solver's answer (exit 3 when the joint needs it), not an invalid file.
    fn non_negative_all(&self, field: &str, v: &[f64]) -> Result<(), ProblemError> {
        if v.is_empty() {
            return Err(self.err(field, "must list one value per joint, not an empty list"));
        }
        for (i, &x) in v.iter().enumerate() {
            self.non_negative(&format!("{field}[{i}]"), x)?;
        }
        Ok(())
    }

    fn length(&self, field: &str, v: &[f64], n: usize, what: &str) -> Result<(), ProblemError> {
        if v.len() != n {
            return Err(self.err(field, format!("has {} values, but {what} has {n} joints", v.len())));
        }
        Ok(())
    }
}

/// Which line (1-based) a byte offset of `text` is on.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// A table header line `[name]` (the format has no arrays of tables).
fn header_name(line: &str) -> Option<String> {
    let t = line.split('#').next().unwrap_or("").trim();
    let inner = t.strip_prefix('[')?.strip_suffix(']')?;
    let ok = !inner.is_empty() && inner.chars().all(|c| c.is_ascii_alphanumeric() || "_-. \"".contains(c));
    ok.then(|| inner.trim().to_string())
}

/// One level of nesting while scanning a section.
enum Frame {
    /// A table (the section, or an inline `{...}`): its current key and where
    /// the text of the next key starts.
    Table { key: Option<String>, key_start: usize },
    /// An array and the index of its current element.
    Array { index: usize },
}

/// The dotted field at a byte offset of a TOML text, e.g. `robot.links[1].mass`:
/// the `[section]` header above it, then the keys and array indices of the
/// values the offset lies in (a small scanner; strings and comments skipped).
fn field_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    // The section: the last header line that starts at or before the offset.
    let mut section = String::new();
    let mut body = 0;
    let mut pos = 0;
    for line in text.split_inclusive('\n') {
        if pos > offset {
            break;
        }
        if let Some(name) = header_name(line) {
            if pos + line.len() > offset {
                return name; // the offset is on the header itself
            }
            section = name;
            body = pos + line.len();
        }
        pos += line.len();
    }
    let b = text.as_bytes();
    let mut stack = vec![Frame::Table { key: None, key_start: body }];
    let mut i = body;
    while i < offset {
        match b[i] {
            b'#' => {
                while i < offset && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            q @ (b'"' | b'\'') => {
                i += 1;
                while i < offset && b[i] != q {
                    if q == b'"' && b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'=' => {
                if let Some(Frame::Table { key, key_start }) = stack.last_mut() {
                    *key = Some(text[*key_start..i].trim().trim_matches('"').to_string());
                }
            }
            b'[' => stack.push(Frame::Array { index: 0 }),
            b'{' => stack.push(Frame::Table { key: None, key_start: i + 1 }),
            b']' | b'}' if stack.len() > 1 => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array { index }) => *index += 1,
                Some(Frame::Table { key, key_start }) => {
                    *key = None;
                    *key_start = i + 1;
                }
                None => {}
            },
            b'\n' if stack.len() == 1 => {
                if let Some(Frame::Table { key, key_start }) = stack.last_mut() {
                    *key = None;
                    *key_start = i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    // At a key (before its `=`): that key is meant.
    if let Some(Frame::Table { key: key @ None, key_start }) = stack.last_mut() {
        let rest = text[*key_start..].trim_start();
        // A quoted key runs to its closing quote, whatever it contains
        // (`"a=b" = 1` is the key `a=b`); a bare key stops at `=`, `,`, `}`.
        let k = match rest.chars().next() {
            Some(q @ ('"' | '\'')) => rest[1..].find(q).map_or(&rest[1..], |e| &rest[1..1 + e]),
            _ => {
                let end = rest.find(['=', '\n', ',', '}']).unwrap_or(rest.len());
                rest[..end].trim()
            }
        };
        if !k.is_empty() {
            *key = Some(k.to_string());
        }
    }
    let mut out = section;
    for f in &stack {
        match f {
            Frame::Table { key: Some(k), .. } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Frame::Table { key: None, .. } => {}
            Frame::Array { index } => out.push_str(&format!("[{index}]")),
        }
    }
    out
}

/// The line (1-based) where the key of a dotted `field` (`section.key...`)
/// is written, when it is written as `key = ...` under `[section]`; the
/// section's header line for a field that is a whole section.
fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let (section, rest) = field.split_once('.').unwrap_or((field, ""));
    let key = rest.split(['.', '[']).next().unwrap_or("");
    if section.is_empty() {
        return None;
    }
    let mut in_section = false;
    for (i, line) in text.lines().enumerate() {
        if let Some(name) = header_name(line) {
            in_section = name == section;
            if in_section && key.is_empty() {
                return Some(i + 1);
            }
            continue;
        }
        if in_section && !key.is_empty() {
            if let Some((k, _)) = line.split_once('=') {
                if k.trim().trim_matches('"') == key {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

/// The TOML reader's error, with line and field where its span tells them.
fn toml_error(file: &Path, text: &str, e: &toml::de::Error) -> ProblemError {
    let (line, field) = match e.span() {
        Some(span) => (Some(line_of(text, span.start)), field_at(text, span.start)),
        None => (None, String::new()),
    };
    let reason = e.message().trim().to_string();
    if let Some(name) = reason.strip_prefix("missing field `").and_then(|r| r.split('`').next()) {
        // The reader does not say in which table the field is missing; the
        // sections have names no field has, so a missing section is known by
        // its name and by the absence of its header.
        const SECTIONS: &[&str] = &["robot", "path", "limits", "grid", "boundary", "solver"];
        let header = format!("[{name}]");
        if SECTIONS.contains(&name) && !text.lines().any(|l| l.trim_start().starts_with(&header)) {
            let reason = format!("the section [{name}] is missing");
            return ProblemError { file: file.to_path_buf(), line: None, field: name.to_string(), reason };
        }
        let field = if field.is_empty() { name.to_string() } else { format!("{field}.{name}") };
        return ProblemError { file: file.to_path_buf(), line, field, reason: "is missing".into() };
    }
    ProblemError { file: file.to_path_buf(), line, field, reason }
}

/// `name` relative to the problem file's folder (absolute names stay).
pub fn resolve_relative(problem_file: &Path, name: &str) -> PathBuf {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    match problem_file.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(p),
        _ => p.to_path_buf(),
    }
}

fn existing_file(ctx: &Ctx, field: &str, name: &str) -> Result<PathBuf, ProblemError> {
    if name.trim().is_empty() {
        return Err(ctx.err(field, "is empty; give a file name"));
    }
    let path = resolve_relative(ctx.file, name);
    if !path.is_file() {
        return Err(ctx.err(
            field,
            format!("file {} not found (relative names are relative to the problem file)", path.display()),
        ));
    }
    Ok(path)
}

fn check_robot(ctx: &Ctx, r: RawRobot) -> Result<RobotSource, ProblemError> {
    let gravity = match r.gravity {
        Some(g) => {
            ctx.finite_all("robot.gravity", &g)?;
            g
        }
        None => DEFAULT_GRAVITY,
    };
    match (r.urdf, r.builtin) {
        (Some(_), Some(_)) => Err(ctx.err("robot", "give either `urdf` or `builtin`, not both")),
        (None, None) => Err(ctx.err("robot", "give either `urdf = \"file.urdf\"` or `builtin = \"vertical-arm\"`")),
        (Some(urdf), None) => {
            if r.base_inertia.is_some() {
                return Err(
                    ctx.err("robot.base_inertia", "belongs to `builtin = \"vertical-arm\"`, not to a URDF robot")
                );
            }
            if r.links.is_some() {
                return Err(ctx.err("robot.links", "belongs to `builtin = \"vertical-arm\"`, not to a URDF robot"));
            }
            let file = existing_file(ctx, "robot.urdf", &urdf)?;
            Ok(RobotSource::Urdf { file, base: r.base, tip: r.tip, gravity })
        }
        (None, Some(name)) => {
            if name != "vertical-arm" {
                return Err(ctx.err(
                    "robot.builtin",
                    format!("unknown built-in robot `{name}`; the built-in robots are: {}", BUILTINS.join(", ")),
                ));
            }
            if r.base.is_some() {
                return Err(ctx.err("robot.base", "belongs to a URDF robot, not to a built-in one"));
            }
            if r.tip.is_some() {
                return Err(ctx.err("robot.tip", "belongs to a URDF robot, not to a built-in one"));
            }
            let mut arm = VerticalArm::default();
            if let Some(b) = r.base_inertia {
                arm.base_inertia = ctx.non_negative("robot.base_inertia", b)?;
            }
            if let Some(links) = r.links {
                if links.is_empty() {
                    return Err(ctx.err("robot.links", "needs at least one link"));
                }
                arm.links = Vec::with_capacity(links.len());
                for (i, l) in links.iter().enumerate() {
                    let f = |k: &str| format!("robot.links[{i}].{k}");
                    let length = ctx.positive(&f("length"), l.length)?;
                    let com = ctx.finite(&f("com"), l.com)?;
                    let mass = ctx.non_negative(&f("mass"), l.mass)?;
                    let inertia = match l.inertia {
                        Some(v) => Some(ctx.non_negative(&f("inertia"), v)?),
                        None => None,
                    };
                    arm.links.push(Link { length, com, mass, inertia });
                }
            }
            Ok(RobotSource::VerticalArm { arm, gravity })
        }
    }
}

fn check_path(ctx: &Ctx, p: RawPath) -> Result<PathSpec, ProblemError> {
    // Fields each type may carry; anything else set is an error naming it.
    let allowed: &[&str] = match p.kind.as_str() {
        "joint-waypoints" => &["file"],
        "points" => &["file", "ik_seed"],
        "line" => &["from", "to", "ik_seed"],
        "circle" => &["center", "radius", "normal", "start_angle_deg", "turns", "ik_seed"],
        "spiral" => &["start", "end_x", "radius", "turns", "z", "ik_seed"],
        other => {
            return Err(
                ctx.err("path.type", format!("unknown path type `{other}`; the types are: {}", PATH_TYPES.join(", ")))
            )
        }
    };
    let present = [
        ("file", p.file.is_some()),
        ("from", p.from.is_some()),
        ("to", p.to.is_some()),
        ("center", p.center.is_some()),
        ("radius", p.radius.is_some()),
        ("normal", p.normal.is_some()),
        ("start_angle_deg", p.start_angle_deg.is_some()),
        ("turns", p.turns.is_some()),
        ("start", p.start.is_some()),
        ("end_x", p.end_x.is_some()),
        ("z", p.z.is_some()),
        ("ik_seed", p.ik_seed.is_some()),
    ];
    for (name, is) in present {
        if is && !allowed.contains(&name) {
            let why = if name == "ik_seed" {
                "a joint-waypoint path is already in joint space: an IK seed has no meaning there; remove it"
                    .to_string()
            } else {
                format!("is not a field of a `{}` path (its fields: type, {})", p.kind, allowed.join(", "))
            };
            return Err(ctx.err(format!("path.{name}"), why));
        }
    }
    fn need<T>(ctx: &Ctx, v: Option<T>, field: &str, kind: &str) -> Result<T, ProblemError> {
        v.ok_or_else(|| ctx.err(field, format!("is required for a `{kind}` path")))
    }
    let seed = |ctx: &Ctx| -> Result<Vec<f64>, ProblemError> {
        let s = p.ik_seed.clone().ok_or_else(|| {
            ctx.err(
                "path.ik_seed",
                format!(
                    "is required for a `{}` path: the joint vector that puts the tip on the path's start point",
                    p.kind
                ),
            )
        })?;
        if s.is_empty() {
            return Err(ctx.err("path.ik_seed", "is empty; give one angle per joint"));
        }
        ctx.finite_all("path.ik_seed", &s)?;
        Ok(s)
    };
    let kind = p.kind.as_str();
    match kind {
        "joint-waypoints" => {
            let name = need(ctx, p.file.clone(), "path.file", kind)?;
            let file = existing_file(ctx, "path.file", &name)?;
            let table = tables::read_joint_waypoints(&file).map_err(|e| ctx.err("path.file", e.to_string()))?;
            Ok(PathSpec::JointWaypoints { file, table })
        }
        "points" => {
            let name = need(ctx, p.file.clone(), "path.file", kind)?;
            let file = existing_file(ctx, "path.file", &name)?;
            let points = tables::read_points(&file).map_err(|e| ctx.err("path.file", e.to_string()))?;
            Ok(PathSpec::Points { file, points, ik_seed: seed(ctx)? })
        }
        "line" => {
            let from = need(ctx, p.from, "path.from", kind)?;
            let to = need(ctx, p.to, "path.to", kind)?;
            ctx.finite_all("path.from", &from)?;
            ctx.finite_all("path.to", &to)?;
            let len = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2) + (to[2] - from[2]).powi(2)).sqrt();
            if len == 0.0 {
                return Err(ctx.err("path.to", "equals `path.from`: a line needs two distinct points"));
            }
            Ok(PathSpec::Line { from, to, ik_seed: seed(ctx)? })
        }
        "circle" => {
            let center = need(ctx, p.center, "path.center", kind)?;
            ctx.finite_all("path.center", &center)?;
            let radius = ctx.positive("path.radius", need(ctx, p.radius, "path.radius", kind)?)?;
            let n = p.normal.unwrap_or([0.0, 0.0, 1.0]);
            ctx.finite_all("path.normal", &n)?;
            let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if norm == 0.0 || !norm.is_finite() {
                return Err(ctx.err("path.normal", "must be a non-zero vector"));
            }
            let normal = [n[0] / norm, n[1] / norm, n[2] / norm];
            let start_deg = ctx.finite("path.start_angle_deg", p.start_angle_deg.unwrap_or(0.0))?;
            let turns = ctx.positive("path.turns", p.turns.unwrap_or(1.0))?;
            let circle = Circle { center, radius, normal, start_angle: start_deg.to_radians(), turns };
            Ok(PathSpec::Circle { circle, ik_seed: seed(ctx)? })
        }
        "spiral" => {
            let start = need(ctx, p.start, "path.start", kind)?;
            ctx.finite_all("path.start", &start)?;
            let end_x = ctx.finite("path.end_x", need(ctx, p.end_x, "path.end_x", kind)?)?;
            let radius = ctx.positive("path.radius", need(ctx, p.radius, "path.radius", kind)?)?;
            let turns = ctx.positive("path.turns", need(ctx, p.turns, "path.turns", kind)?)?;
            let z = ctx.finite("path.z", need(ctx, p.z, "path.z", kind)?)?;
            let spiral = Spiral { start, end_x, radius, turns, z };
            Ok(PathSpec::Spiral { spiral, ik_seed: seed(ctx)? })
        }
        other => Err(ctx.err("path.type", format!("unknown path type `{other}`"))),
    }
}

fn per_joint(ctx: &Ctx, field: &str, v: toml::Value) -> Result<PerJoint, ProblemError> {
    match v {
        toml::Value::String(s) if s == "urdf" => Ok(PerJoint::Urdf),
        toml::Value::String(s) => Err(ctx.err(field, format!("must be a list of numbers or \"urdf\", not \"{s}\""))),
        toml::Value::Array(items) => {
            let mut out = Vec::with_capacity(items.len());
            for (i, item) in items.iter().enumerate() {
                let x = match item {
                    toml::Value::Float(f) => *f,
                    toml::Value::Integer(k) => *k as f64,
                    other => {
                        return Err(
                            ctx.err(format!("{field}[{i}]"), format!("must be a number, not {}", other.type_str()))
                        )
                    }
                };
                out.push(x);
            }
            ctx.non_negative_all(field, &out)?;
            Ok(PerJoint::Values(out))
        }
        other => Err(ctx.err(field, format!("must be a list of numbers or \"urdf\", not {}", other.type_str()))),
    }
}

/// A reaction bound: a number > 0 (`inf` for none), named by `field`.
fn reaction_bound(ctx: &Ctx, field: &str, v: &toml::Value) -> Result<f64, ProblemError> {
    let x = match v {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(k) => *k as f64,
        other => return Err(ctx.err(field, format!("must be a number, not {}", other.type_str()))),
    };
    if x.is_nan() || x <= 0.0 {
        return Err(ctx.err(field, format!("must be > 0 (or inf for no bound), not {x}")));
    }
    Ok(x)
}

/// `[limits] joint_moment`: a non-empty list of bounds.
fn joint_moment(ctx: &Ctx, v: toml::Value) -> Result<Vec<f64>, ProblemError> {
    const FIELD: &str = "limits.joint_moment";
    let toml::Value::Array(items) = v else {
        return Err(ctx.err(FIELD, format!("must be a list of numbers (N m), not {}", v.type_str())));
    };
    if items.is_empty() {
        return Err(ctx.err(FIELD, "must list one value per joint, not an empty list"));
    }
    items.iter().enumerate().map(|(i, x)| reaction_bound(ctx, &format!("{FIELD}[{i}]"), x)).collect()
}

/// `[limits] joint_force`: a non-empty list whose entries are a number (the
/// radial bound) or a table with `radial` and/or `axial`.
fn joint_force(ctx: &Ctx, v: toml::Value) -> Result<Vec<JointForceLimit>, ProblemError> {
    const FIELD: &str = "limits.joint_force";
    let toml::Value::Array(items) = v else {
        return Err(ctx.err(FIELD, format!("must be a list (one entry per joint), not {}", v.type_str())));
    };
    if items.is_empty() {
        return Err(ctx.err(FIELD, "must list one value per joint, not an empty list"));
    }
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let field = format!("{FIELD}[{i}]");
        let limit = match item {
            toml::Value::Table(t) => {
                let mut l = JointForceLimit::default();
                for (k, x) in t {
                    let f = format!("{field}.{k}");
                    match k.as_str() {
                        "radial" => l.radial = Some(reaction_bound(ctx, &f, x)?),
                        "axial" => l.axial = Some(reaction_bound(ctx, &f, x)?),
                        _ => return Err(ctx.err(f, format!("unknown field `{k}`, expected `radial` or `axial`"))),
                    }
                }
                l
            }
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                JointForceLimit { radial: Some(reaction_bound(ctx, &field, item)?), axial: None }
            }
            other => {
                return Err(ctx.err(
                    field,
                    format!(
                        "must be a number (radial force, N) or a table {{ radial, axial }}, not {}",
                        other.type_str()
                    ),
                ))
            }
        };
        out.push(limit);
    }
    Ok(out)
}

fn check_limits(ctx: &Ctx, l: Option<RawLimits>, urdf_robot: bool) -> Result<Limits, ProblemError> {
    const NONE: &str =
        "at least one limit is required: torque, torque_min/torque_max, velocity, acceleration or tool_speed";
    let l = l.ok_or_else(|| ctx.err("limits", format!("section [limits] is missing; {NONE}")))?;
    let torque = match (l.torque, l.torque_min, l.torque_max) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(ctx.err("limits.torque", "give either `torque` or `torque_min` with `torque_max`, not both"))
        }
        (Some(t), None, None) => Some(TorqueLimits::Symmetric(per_joint(ctx, "limits.torque", t)?)),
        (None, Some(_), None) => return Err(ctx.err("limits.torque_max", "is required with `torque_min`")),
        (None, None, Some(_)) => return Err(ctx.err("limits.torque_min", "is required with `torque_max`")),
        (None, Some(min), Some(max)) => {
            ctx.finite_all("limits.torque_min", &min)?;
            ctx.finite_all("limits.torque_max", &max)?;
            if min.len() != max.len() {
                return Err(ctx
                    .err("limits.torque_max", format!("has {} values but `torque_min` has {}", max.len(), min.len())));
            }
            if min.is_empty() {
                return Err(ctx.err("limits.torque_min", "must list one value per joint, not an empty list"));
            }
            for i in 0..min.len() {
                if min[i] >= max[i] {
                    return Err(ctx.err(
                        format!("limits.torque_max[{i}]"),
                        format!("must be greater than torque_min[{i}] = {}, not {}", min[i], max[i]),
                    ));
                }
            }
            Some(TorqueLimits::Range { min, max })
        }
        (None, None, None) => None,
    };
    let velocity = l.velocity.map(|v| per_joint(ctx, "limits.velocity", v)).transpose()?;
    if let Some(a) = &l.acceleration {
        ctx.non_negative_all("limits.acceleration", a)?;
    }
    let tool_speed = l.tool_speed.map(|v| ctx.non_negative("limits.tool_speed", v)).transpose()?;
    let joint_force = l.joint_force.map(|v| joint_force(ctx, v)).transpose()?;
    let joint_moment = l.joint_moment.map(|v| joint_moment(ctx, v)).transpose()?;
    let friction_from_urdf = match l.friction.as_deref() {
        None => false,
        Some("urdf") => true,
        Some(other) => return Err(ctx.err("limits.friction", format!("must be \"urdf\", not \"{other}\""))),
    };
    if !urdf_robot {
        if matches!(torque, Some(TorqueLimits::Symmetric(PerJoint::Urdf))) {
            return Err(ctx.err("limits.torque", "\"urdf\" needs a URDF robot (`[robot] urdf = ...`)"));
        }
        if matches!(velocity, Some(PerJoint::Urdf)) {
            return Err(ctx.err("limits.velocity", "\"urdf\" needs a URDF robot (`[robot] urdf = ...`)"));
        }
        if friction_from_urdf {
            return Err(ctx.err("limits.friction", "\"urdf\" needs a URDF robot (`[robot] urdf = ...`)"));
        }
    }
    if torque.is_none() && velocity.is_none() && l.acceleration.is_none() && tool_speed.is_none() {
        return Err(ctx.err("limits", NONE));
    }
    Ok(Limits {
        torque,
        velocity,
        acceleration: l.acceleration,
        tool_speed,
        friction_from_urdf,
        joint_force,
        joint_moment,
    })
}

impl Problem {
    /// Read and check a problem file (both steps for the built-in arm, the
    /// first step for a URDF robot).
    pub fn load(file: &Path) -> Result<Problem, ProblemError> {
        let text = std::fs::read_to_string(file).map_err(|e| ProblemError {
            file: file.to_path_buf(),
            line: None,
            field: String::new(),
            reason: format!("cannot read the problem file: {e}"),
        })?;
        Self::from_toml_str(&text, file)
    }

    /// Check problem text; `file` names it in errors and anchors relative
    /// file names.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Problem, ProblemError> {
        // Syntax first, so that a syntax error is not blamed on a field.
        if let Err(e) = text.parse::<toml::Table>() {
            let line = e.span().map(|s| line_of(text, s.start));
            let reason = format!("not valid TOML: {}", e.message().trim());
            return Err(ProblemError { file: file.to_path_buf(), line, field: String::new(), reason });
        }
        let raw: RawProblem = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        Self::check(raw, file).map_err(|mut e| {
            if e.line.is_none() {
                e.line = line_of_field(text, &e.field);
            }
            e
        })
    }

    /// The first check of a read file.
    pub fn check(raw: RawProblem, file: &Path) -> Result<Problem, ProblemError> {
        let ctx = Ctx { file };
        let robot = check_robot(&ctx, raw.robot)?;
        let urdf_robot = matches!(robot, RobotSource::Urdf { .. });
        let path = check_path(&ctx, raw.path)?;
        let limits = check_limits(&ctx, raw.limits, urdf_robot)?;
        let points = raw.grid.points;
        if points < 2 {
            return Err(ctx.err("grid.points", format!("must be at least 2 (both ends of the path), not {points}")));
        }
        if points as u64 > MAX_GRID_POINTS as u64 {
            return Err(ctx.err("grid.points", format!("must be at most {MAX_GRID_POINTS}, not {points}")));
        }
        let (start, end) = raw.boundary.map_or((None, None), |b| (b.start_speed, b.end_speed));
        let boundary = Boundary {
            start_speed: ctx.non_negative("boundary.start_speed", start.unwrap_or(0.0))?,
            end_speed: ctx.non_negative("boundary.end_speed", end.unwrap_or(0.0))?,
        };
        let method = raw.solver.and_then(|s| s.method).unwrap_or_default();
        let mut tip_normals = Vec::new();
        if let Some(c) = raw.constraint {
            if c.tip_normals.is_empty() {
                return Err(ctx.err("constraint.tip_normals", "needs at least one direction"));
            }
            for (k, v) in c.tip_normals.iter().enumerate() {
                let field = format!("constraint.tip_normals[{k}]");
                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if !v.iter().all(|x| x.is_finite()) || norm == 0.0 {
                    return Err(ctx.err(field, "must be a finite, non-zero direction"));
                }
                tip_normals.push([v[0] / norm, v[1] / norm, v[2] / norm]);
            }
            if tip_normals.len() > 3 {
                return Err(ctx.err("constraint.tip_normals", "at most three directions"));
            }
        }
        let problem = Problem {
            file: file.to_path_buf(),
            robot,
            path,
            limits,
            grid_points: points as usize,
            boundary,
            method,
            tip_normals,
        };
        if let Some(n) = problem.robot.known_joint_count() {
            problem.check_joint_count(n)?;
        }
        Ok(problem)
    }

    /// The second check, once the chain's joint count `n` is known: lengths
    /// of limits, IK seed and waypoint columns, and the joint counts a
    /// Cartesian path allows (3; 4 for a `vertical-arm` with three links; 6).
    pub fn check_joint_count(&self, n: usize) -> Result<(), ProblemError> {
        let ctx = Ctx { file: &self.file };
        let what = match &self.robot {
            RobotSource::Urdf { file, .. } => format!("the chain of {}", file.display()),
            RobotSource::VerticalArm { .. } => "the vertical arm".to_string(),
        };
        let l = &self.limits;
        match &l.torque {
            Some(TorqueLimits::Symmetric(PerJoint::Values(v))) => ctx.length("limits.torque", v, n, &what)?,
            Some(TorqueLimits::Range { min, max }) => {
                ctx.length("limits.torque_min", min, n, &what)?;
                ctx.length("limits.torque_max", max, n, &what)?;
            }
            _ => {}
        }
        if let Some(PerJoint::Values(v)) = &l.velocity {
            ctx.length("limits.velocity", v, n, &what)?;
        }
        if let Some(a) = &l.acceleration {
            ctx.length("limits.acceleration", a, n, &what)?;
        }
        if let Some(f) = &l.joint_force {
            if f.len() != n {
                return Err(ctx.err("limits.joint_force", format!("has {} values, but {what} has {n} joints", f.len())));
            }
        }
        if let Some(m) = &l.joint_moment {
            ctx.length("limits.joint_moment", m, n, &what)?;
        }
        match &self.path {
            PathSpec::JointWaypoints { file, table } => {
                if table.dof() != n {
                    return Err(ctx.err(
                        "path.file",
                        format!(
                            "{}: has {} joint columns after `s`, but {what} has {n} joints",
                            file.display(),
                            table.dof()
                        ),
                    ));
                }
            }
            other => {
                let seed = other.ik_seed().unwrap_or(&[]);
                ctx.length("path.ik_seed", seed, n, &what)?;
                let vertical_three = matches!(&self.robot, RobotSource::VerticalArm { .. }) && n == 4;
                if !(n == 3 || n == 6 || vertical_three) {
                    return Err(ctx.err(
                        "path.type",
                        format!(
                            "a Cartesian path (`{}`) needs a chain of 3 or 6 joints (or a vertical-arm with three \
                             links); {what} has {n}",
                            other.type_name()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Limits {
    /// Per-joint bounds with `"urdf"` taken from the chain's joint limits
    /// (`urdf[i]`, one per joint; call after [`Problem::check_joint_count`]).
    pub fn resolve(&self, problem_file: &Path, urdf: &[JointLimits]) -> Result<ResolvedLimits, ProblemError> {
        let ctx = Ctx { file: problem_file };
        let n = urdf.len();
        let from_urdf = |field: &str, pick: fn(&JointLimits) -> f64, name: &str| -> Result<Vec<f64>, ProblemError> {
            urdf.iter()
                .enumerate()
                .map(|(i, j)| {
                    let v = pick(j);
                    if v.is_finite() && v > 0.0 {
                        Ok(v)
                    } else {
                        Err(ctx.err(
                            format!("{field}[{i}]"),
                            format!("is \"urdf\", but the URDF gives joint {i} no positive finite {name} limit"),
                        ))
                    }
                })
                .collect()
        };
        let inf = vec![f64::INFINITY; n];
        let (torque_min, torque_max) = match &self.torque {
            None => (vec![f64::NEG_INFINITY; n], inf.clone()),
            Some(TorqueLimits::Symmetric(PerJoint::Values(v))) => (v.iter().map(|x| -x).collect(), v.clone()),
            Some(TorqueLimits::Symmetric(PerJoint::Urdf)) => {
                let v = from_urdf("limits.torque", |j| j.effort, "effort")?;
                (v.iter().map(|x| -x).collect(), v)
            }
            Some(TorqueLimits::Range { min, max }) => (min.clone(), max.clone()),
        };
        let velocity = match &self.velocity {
            None => inf.clone(),
            Some(PerJoint::Values(v)) => v.clone(),
            Some(PerJoint::Urdf) => from_urdf("limits.velocity", |j| j.velocity, "velocity")?,
        };
        let acceleration = self.acceleration.clone().unwrap_or_else(|| inf.clone());
        let force = |pick: fn(&JointForceLimit) -> Option<f64>| -> Vec<f64> {
            match &self.joint_force {
                None => inf.clone(),
                Some(v) => v.iter().map(|l| pick(l).unwrap_or(f64::INFINITY)).collect(),
            }
        };
        let joint_radial_force = force(|l| l.radial);
        let joint_axial_force = force(|l| l.axial);
        let joint_bending_moment = self.joint_moment.clone().unwrap_or(inf);
        for (field, v) in [
            ("limits.torque", &torque_max),
            ("limits.velocity", &velocity),
            ("limits.acceleration", &acceleration),
            ("limits.joint_force", &joint_radial_force),
            ("limits.joint_moment", &joint_bending_moment),
        ] {
            if v.len() != n {
                return Err(ctx.err(field, format!("has {} values, but the chain has {n} joints", v.len())));
            }
        }
        Ok(ResolvedLimits {
            torque_min,
            torque_max,
            velocity,
            acceleration,
            tool_speed: self.tool_speed.unwrap_or(f64::INFINITY),
            friction: self.friction_from_urdf,
            joint_radial_force,
            joint_axial_force,
            joint_bending_moment,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Problem, ProblemError> {
        Problem::from_toml_str(text, Path::new("/nonexistent/p.toml"))
    }

    const ARM: &str = "[robot]\nbuiltin = \"vertical-arm\"\n";
    const CIRCLE: &str =
        "[path]\ntype = \"circle\"\ncenter = [0.5, 0.0, 0.3]\nradius = 0.3\nstart_angle_deg = 90\nik_seed = [0.0, 0.5, 1.0]\n";

    #[test]
    fn a_minimal_circle_problem_checks_and_converts_degrees() {
        let p = parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, 120, 40]\n[grid]\npoints = 10\n")).unwrap();
        let PathSpec::Circle { circle, .. } = &p.path else { panic!("not a circle") };
        assert!((circle.start_angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(circle.normal, [0.0, 0.0, 1.0]);
        assert_eq!(circle.turns, 1.0);
        assert_eq!(p.grid_points, 10);
        assert_eq!(p.method, Method::Extremals);
        assert_eq!(p.boundary, Boundary { start_speed: 0.0, end_speed: 0.0 });
        let RobotSource::VerticalArm { arm, gravity } = &p.robot else { panic!("not the arm") };
        assert_eq!(arm, &VerticalArm::default());
        assert_eq!(gravity, &[0.0, 0.0, -9.81]);
    }

    #[test]
    fn unknown_key_is_named_with_its_section_and_line() {
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\ntorqe = [25, 120, 40]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!(e.field, "limits.torqe");
        assert_eq!(e.line, Some(10));
        assert!(e.reason.contains("unknown field `torqe`"), "{}", e.reason);
    }

    #[test]
    fn wrong_length_names_the_list() {
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, 120]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!(e.field, "limits.torque");
        assert!(e.reason.contains("has 2 values") && e.reason.contains("3 joints"), "{}", e.reason);
    }

    #[test]
    fn nan_and_negative_entries_are_named_by_index() {
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, nan, 40]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!(e.field, "limits.torque[1]");
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\nvelocity = [1, 2, -3]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!(e.field, "limits.velocity[2]");
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\ntool_speed = inf\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!(e.field, "limits.tool_speed");
    }

    #[test]
    fn checked_errors_carry_the_line_of_their_key() {
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, 120, -40]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!((e.field.as_str(), e.line), ("limits.torque[2]", Some(10)));
        let e = parse(&format!("{ARM}{CIRCLE}[limits]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!((e.field.as_str(), e.line), ("limits", Some(9)));
    }

    #[test]
    fn resolve_takes_urdf_values_and_rejects_missing_ones() {
        let limits = Limits {
            torque: Some(TorqueLimits::Symmetric(PerJoint::Urdf)),
            velocity: Some(PerJoint::Values(vec![1.0, 2.0])),
            acceleration: None,
            tool_speed: None,
            friction_from_urdf: false,
            joint_force: None,
            joint_moment: None,
        };
        let mut j = [JointLimits::default(); 2];
        j[0].effort = 10.0;
        let e = limits.resolve(Path::new("p.toml"), &j).unwrap_err();
        assert_eq!(e.field, "limits.torque[1]");
        j[1].effort = 20.0;
        let r = limits.resolve(Path::new("p.toml"), &j).unwrap();
        assert_eq!(r.torque_max, vec![10.0, 20.0]);
        assert_eq!(r.torque_min, vec![-10.0, -20.0]);
        assert_eq!(r.velocity, vec![1.0, 2.0]);
        assert!(r.acceleration.iter().all(|a| a.is_infinite()));
    }

    #[test]
    fn missing_sections_and_fields_are_named() {
        let e = parse(&format!("{ARM}[limits]\ntorque = [1, 2, 3]\n[grid]\npoints = 10\n")).unwrap_err();
        assert_eq!((e.field.as_str(), e.reason.as_str()), ("path", "the section [path] is missing"), "{e:?}");
        let e = parse(&format!("{ARM}[path]\nradius = 1\n[limits]\ntorque = [1, 2, 3]\n[grid]\npoints = 10\n"))
            .unwrap_err();
        assert_eq!(e.field, "path.type", "{e:?}");
        let e = parse("[robot]\nbuiltin = \"vertical-arm\"\n[path]\ntype = \"line\"\nfrom = [0, 0").unwrap_err();
        assert!(e.field.is_empty() && e.reason.starts_with("not valid TOML"), "{e:?}");
    }

    #[test]
    fn joint_reaction_limits_take_numbers_or_tables() {
        let lim = "[limits]\ntorque = [25, 120, 40]\njoint_force = [300, { radial = 500.0, axial = 800 }, {}]\n\
                   joint_moment = [90.0, inf, 40]\n[grid]\npoints = 10\n";
        let p = parse(&format!("{ARM}{CIRCLE}{lim}")).unwrap();
        let f = p.limits.joint_force.clone().unwrap();
        assert_eq!(f[0], JointForceLimit { radial: Some(300.0), axial: None });
        assert_eq!(f[1], JointForceLimit { radial: Some(500.0), axial: Some(800.0) });
        assert_eq!(f[2], JointForceLimit::default());
        assert_eq!(p.limits.joint_moment, Some(vec![90.0, f64::INFINITY, 40.0]));
        let r = p.limits.resolve(Path::new("p.toml"), &[JointLimits::default(); 3]).unwrap();
        assert_eq!(r.joint_radial_force, vec![300.0, 500.0, f64::INFINITY]);
        assert_eq!(r.joint_axial_force, vec![f64::INFINITY, 800.0, f64::INFINITY]);
        assert_eq!(r.joint_bending_moment, vec![90.0, f64::INFINITY, 40.0]);
        // without them: no bound anywhere
        let p = parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, 120, 40]\n[grid]\npoints = 10\n")).unwrap();
        let r = p.limits.resolve(Path::new("p.toml"), &[JointLimits::default(); 3]).unwrap();
        assert!(r.joint_radial_force.iter().chain(&r.joint_bending_moment).all(|v| v.is_infinite()));
    }

    #[test]
    fn bad_joint_reaction_limits_are_named() {
        let case = |lim: &str| {
            parse(&format!("{ARM}{CIRCLE}[limits]\ntorque = [25, 120, 40]\n{lim}\n[grid]\npoints = 10\n")).unwrap_err()
        };
        let e = case("joint_force = [300, -1, 2]");
        assert_eq!((e.field.as_str(), e.line), ("limits.joint_force[1]", Some(11)), "{e:?}");
        let e = case("joint_force = [300, { radial = 5, thrust = 2 }, 2]");
        assert_eq!(e.field, "limits.joint_force[1].thrust", "{e:?}");
        assert!(e.reason.contains("unknown field"), "{}", e.reason);
        let e = case("joint_force = [300, { axial = nan }, 2]");
        assert_eq!(e.field, "limits.joint_force[1].axial", "{e:?}");
        let e = case("joint_force = [300, \"big\", 2]");
        assert_eq!(e.field, "limits.joint_force[1]", "{e:?}");
        let e = case("joint_force = 300");
        assert_eq!(e.field, "limits.joint_force", "{e:?}");
        let e = case("joint_force = []");
        assert!(e.reason.contains("empty"), "{e:?}");
        let e = case("joint_force = [1, 2]");
        assert_eq!(e.field, "limits.joint_force", "{e:?}");
        assert!(e.reason.contains("has 2 values") && e.reason.contains("3 joints"), "{}", e.reason);
        let e = case("joint_moment = [1, 0, 2]");
        assert_eq!(e.field, "limits.joint_moment[1]", "{e:?}");
        let e = case("joint_moment = [1, 2, 3, 4]");
        assert_eq!(e.field, "limits.joint_moment", "{e:?}");
        let e = case("joint_moment = \"urdf\"");
        assert_eq!(e.field, "limits.joint_moment", "{e:?}");
    }

    #[test]
    fn field_at_finds_section_and_key() {
        let t = "[a]\nx = 1\n[b]\n  yy = [1,\n 2]\n";
        assert_eq!(field_at(t, t.find("yy").unwrap()), "b.yy");
        assert_eq!(field_at(t, t.find("x").unwrap() + 4), "a.x");
        assert_eq!(field_at(t, 1), "a");
        assert_eq!(field_at(t, t.find(" 2]").unwrap() + 1), "b.yy[1]");
        let t = "[robot]\nlinks = [ { length = 0.5 }, # a, b\n  { lenght = 0.5, mass = \"x,\" } ]\n";
        assert_eq!(field_at(t, t.find("lenght").unwrap()), "robot.links[1].lenght");
        assert_eq!(field_at(t, t.find("\"x").unwrap()), "robot.links[1].mass");
        // Quoted keys run to their closing quote (found by fuzzing).
        let t = "[robot]\n\"x,y\" = 1\n";
        assert_eq!(field_at(t, t.find('"').unwrap()), "robot.x,y");
        let t = "\"a=b\" = 1\n";
        assert_eq!(field_at(t, 0), "a=b");
    }
}
