//! Serial chains from URDF files.
//!
//! The values come from `urdf-rs`; a small scanner of our own reads the same
//! text once more to know what `urdf-rs` cannot tell: which attributes were
//! written at all (a bound not written is infinite), the non-standard
//! `acceleration` attribute of files older than URDF 1.2, and where in the
//! file a problem sits (`urdf-rs` errors name no element).
//!
//! Rules (problem-format.md, `[robot]`):
//! - `base` defaults to the root link, `tip` to the only leaf below `base`;
//! - the chain is the path `base -> tip`, which must run down the tree;
//! - fixed joints on the chain merge the body behind them into the body before
//!   (origins composed, inertias by the parallel-axis theorem,
//!   [`Inertia::transformed`], [`Inertia::merged`]);
//! - links that hang from the chain without being on it are merged rigidly into
//!   the chain link they hang from, every movable joint among them locked at
//!   zero;
//! - everything not below `base` is ignored, and so is the mass of the bodies
//!   fixed to `base`;
//! - the tip frame is the tip link's frame in the last moving body.
//!
//! Checks: every number must parse and every number used must be finite
//! (limits may be infinite); masses not negative, inertia tensors positive
//! semi-definite and obeying the triangle inequality (slack
//! [`crate::tol::INERTIA_REL`]); no link with two parents and no cycle; on
//! the chain only revolute, continuous, prismatic and fixed joints, none a
//! mimic. Off the chain any joint type is accepted (it is locked).
//!
//! Limits: a bound not written in `<limit>` is infinite, and so is every
//! bound of a joint without `<limit>` (urdfdom would reject a revolute joint
//! without `<limit>` and read a missing `lower`/`upper` as 0; we do not).
//! Continuous joints have infinite `lower`/`upper`. `<dynamics>` damping and
//! friction go to [`Joint::damping`] / [`Joint::friction`] (0 if absent).
//!
//! Frames follow [`super`]: joint `i`'s origin is its placement in the frame
//! of moving body `i - 1` (the base link for `i = 0`), body `i`'s frame is the
//! child link frame of joint `i`.

use super::{Chain, Inertia, Joint, JointKind, JointLimits, DEFAULT_GRAVITY};
use crate::tol::INERTIA_REL;
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Why a URDF could not become a chain. The message names the file, the
/// element and the reason.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {element}: {reason}")]
pub struct UrdfError {
    /// The file (or the source name given for a string).
    pub file: String,
    /// The element: `link "name"`, `joint "name"`, `robot`, ...
    pub element: String,
    /// What is wrong.
    pub reason: String,
}

/// The chain from `base` (default: the root link) to `tip` (default: the only
/// leaf) of the URDF text `xml`; `source` names it in errors.
pub fn chain_from_urdf_str(xml: &str, source: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
    let err = |element: String, reason: String| UrdfError { file: source.to_string(), element, reason };
    let robot = match urdf_rs::read_from_string(xml) {
        Ok(r) => r,
        Err(e) => {
            let (element, reason) = locate_urdf_rs_error(xml, &e.to_string());
            return Err(err(element, reason));
        }
    };
    // urdf-rs accepted the text, so it is well-formed XML; our scanner reads it
    // again for what urdf-rs does not keep.
    let doc = scan_xml(xml).map_err(|(line, why)| err(format!("XML (line {line})"), why))?;
    // urdf-rs drops tokens of a vector that are not numbers ("0 0 x 1" reads as
    // three numbers): check every number ourselves.
    if let Some((element, reason)) = find_bad_number(&doc) {
        return Err(err(element, reason));
    }
    build_chain(&robot, &doc, base, tip).map_err(|(element, reason)| err(element, reason))
}

/// [`chain_from_urdf_str`] on a file.
pub fn load_chain(path: &Path, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
    let file = path.display().to_string();
    let xml = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: file.clone(),
        element: "file".into(),
        reason: format!("cannot read it: {e}"),
    })?;
    chain_from_urdf_str(&xml, &file, base, tip)
}

// ---------------------------------------------------------------------------
// Building the chain.

type Fail = (String, String);

fn link_el(name: &str) -> String {
    format!("link \"{name}\"")
}

fn joint_el(name: &str) -> String {
    format!("joint \"{name}\"")
}

/// What the scanner saw of one top-level `<joint>`.
#[derive(Default)]
struct JointFacts {
    line: usize,
    /// Attributes of `<limit>`, if there is one.
    limit: Option<Vec<(String, String)>>,
}

impl JointFacts {
    fn limit_attr(&self, name: &str) -> Option<&str> {
        self.limit.as_ref()?.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
}

/// The element named with its line, when the scanner knows it.
fn with_line(element: String, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{element} (line {l})"),
        None => element,
    }
}

fn build_chain(robot: &urdf_rs::Robot, doc: &XmlElem, base: Option<&str>, tip: Option<&str>) -> Result<Chain, Fail> {
    // What the scanner saw: only the top-level <link> and <joint> count (a
    // <transmission> or <gazebo> element may hold <joint> elements of its own).
    let mut facts: HashMap<&str, JointFacts> = HashMap::new();
    let mut link_lines: HashMap<&str, usize> = HashMap::new();
    for el in &doc.children {
        match (el.name.as_str(), el.attr("name")) {
            ("joint", Some(n)) => {
                facts
                    .entry(n)
                    .or_insert(JointFacts { line: el.line, limit: el.child("limit").map(|l| l.attrs.clone()) });
            }
            ("link", Some(n)) => {
                link_lines.entry(n).or_insert(el.line);
            }
            _ => {}
        }
    }
    let lel = |name: &str| with_line(link_el(name), link_lines.get(name).copied());
    let jel = |name: &str| with_line(joint_el(name), facts.get(name).map(|f| f.line));

    // The tree.
    let n = robot.links.len();
    if n == 0 {
        return Err(("robot".into(), "has no links".into()));
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err((lel(&l.name), "this link name is defined twice".into()));
        }
    }
    let mut joint_names: HashSet<&str> = HashSet::new();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut jp = Vec::with_capacity(robot.joints.len());
    let mut jc = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.iter().enumerate() {
        if !joint_names.insert(joint.name.as_str()) {
            return Err((jel(&joint.name), "this joint name is defined twice".into()));
        }
        let find = |what: &str, name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| (jel(&joint.name), format!("its {what} link \"{name}\" is not defined")))
        };
        let p = find("parent", &joint.parent.link)?;
        let c = find("child", &joint.child.link)?;
        if p == c {
            return Err((jel(&joint.name), "joins a link to itself: a kinematic loop".into()));
        }
        if let Some(prev) = parent[c] {
            return Err((
                lel(&joint.child.link),
                format!(
                    "has two parent joints, \"{}\" and \"{}\": a kinematic loop, which a serial chain cannot have",
                    robot.joints[prev].name, joint.name
                ),
            ));
        }
        parent[c] = Some(j);
        children[p].push(j);
        jp.push(p);
        jc.push(c);
    }
    // A loop in which every link has one parent has no root: walking up from
    // one of its links never ends.
    for start in 0..n {
        let mut l = start;
        let mut steps = 0;
        while let Some(j) = parent[l] {
            l = jp[j];
            steps += 1;
            if steps > n {
                return Err((
                    lel(&robot.links[start].name),
                    "lies on a kinematic loop (following its parents leads back to it)".into(),
                ));
            }
        }
    }

    // Base and tip.
    let lookup = |name: &str, role: &str| {
        link_index.get(name).copied().ok_or_else(|| {
            (
                link_el(name),
                format!("no link of this name in the file (asked for as the {role}); links: {}", name_list(robot)),
            )
        })
    };
    let base_i = match base {
        Some(b) => lookup(b, "base")?,
        None => {
            let roots: Vec<&str> =
                (0..n).filter(|&l| parent[l].is_none()).map(|l| robot.links[l].name.as_str()).collect();
            if roots.len() != 1 {
                return Err(("robot".into(), format!("has several root links ({}): name the base", roots.join(", "))));
            }
            link_index[roots[0]]
        }
    };
    let base_name = robot.links[base_i].name.as_str();
    let tip_i = match tip {
        Some(t) => lookup(t, "tip")?,
        None => {
            let mut leaves = Vec::new();
            let mut stack = vec![base_i];
            while let Some(l) = stack.pop() {
                if children[l].is_empty() {
                    leaves.push(l);
                }
                stack.extend(children[l].iter().map(|&j| jc[j]));
            }
            if leaves.len() != 1 {
                let mut names: Vec<&str> = leaves.iter().map(|&l| robot.links[l].name.as_str()).collect();
                names.sort_unstable();
                return Err((
                    "robot".into(),
                    format!("several leaf links below \"{base_name}\" ({}): name the tip", names.join(", ")),
                ));
            }
            leaves[0]
        }
    };
    let tip_name = robot.links[tip_i].name.as_str();
    if tip_i == base_i {
        return Err((lel(tip_name), "is both base and tip: the chain has no joints".into()));
    }
    let mut path = Vec::new();
    let mut l = tip_i;
    while l != base_i {
        match parent[l] {
            Some(j) => {
                path.push(j);
                l = jp[j];
            }
            None => {
                return Err((
                    lel(tip_name),
                    format!("is not below the base link \"{base_name}\": no path runs down the tree from base to tip"),
                ))
            }
        }
    }
    path.reverse();
    let on_path: HashSet<usize> = path.iter().copied().collect();

    // Walk the path: each moving joint starts a new body; fixed joints compose
    // their origin into the placement of the next link in the current body.
    let mut joints = Vec::new();
    let mut chain_links: Vec<(usize, Isometry3<f64>, usize)> = vec![(base_i, Isometry3::identity(), 0)];
    let mut x = Isometry3::identity();
    for &j in &path {
        let jt = &robot.joints[j];
        let origin = pose(&jt.origin).map_err(|r| (jel(&jt.name), r))?;
        use urdf_rs::JointType as T;
        match jt.joint_type {
            T::Fixed => x *= origin,
            T::Revolute | T::Continuous | T::Prismatic => {
                if let Some(m) = &jt.mimic {
                    return Err((
                        jel(&jt.name),
                        format!(
                            "is a mimic joint (follows \"{}\") on the chain from base to tip: not supported, every chain joint must move freely",
                            m.joint
                        ),
                    ));
                }
                joints.push(make_joint(jt, x * origin, facts.get(jt.name.as_str())).map_err(|r| (jel(&jt.name), r))?);
                x = Isometry3::identity();
            }
            ref other => {
                return Err((
                    jel(&jt.name),
                    format!(
                        "is of type {} on the chain from base to tip: only revolute, continuous, prismatic and fixed joints are supported",
                        format!("{other:?}").to_lowercase()
                    ),
                ))
            }
        }
        chain_links.push((jc[j], x, joints.len()));
    }
    if joints.is_empty() {
        return Err((lel(tip_name), format!("no movable joint between \"{base_name}\" and \"{tip_name}\"")));
    }
    let tip_frame = chain_links.last().map_or(Isometry3::identity(), |c| c.1);

    // Every link of each body with its placement in the body frame: the chain
    // links and what hangs from them, movable joints there locked at zero.
    let mut parts: Vec<Vec<(usize, Isometry3<f64>)>> = vec![Vec::new(); joints.len() + 1];
    for &(link, x, body) in &chain_links {
        let mut stack = vec![(link, x)];
        while let Some((l, xl)) = stack.pop() {
            parts[body].push((l, xl));
            for &c in &children[l] {
                if on_path.contains(&c) {
                    continue;
                }
                let jt = &robot.joints[c];
                let origin = pose(&jt.origin).map_err(|r| (jel(&jt.name), r))?;
                stack.push((jc[c], xl * origin));
            }
        }
    }
    // Body 0 of `parts` is fixed to the base: its mass does not matter.
    let mut bodies = Vec::with_capacity(joints.len());
    for body in &parts[1..] {
        let mut total: Option<Inertia> = None;
        for &(l, xl) in body {
            let link = &robot.links[l];
            if let Some(ine) = link_inertia(link).map_err(|r| (lel(&link.name), r))? {
                let ine = ine.transformed(&xl);
                total = Some(match total {
                    None => ine,
                    Some(t) => t.merged(&ine),
                });
            }
        }
        bodies.push(total.unwrap_or_else(Inertia::zero));
    }
    Ok(Chain { joints, bodies, tip: tip_frame, gravity: Vector3::from(DEFAULT_GRAVITY) })
}

fn name_list(robot: &urdf_rs::Robot) -> String {
    const SHOWN: usize = 12;
    let mut s: Vec<&str> = robot.links.iter().take(SHOWN).map(|l| l.name.as_str()).collect();
    if robot.links.len() > SHOWN {
        s.push("...");
    }
    s.join(", ")
}

/// A URDF `<origin>`: translation `xyz`, then fixed-axis roll, pitch, yaw
/// (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
fn pose(p: &urdf_rs::Pose) -> Result<Isometry3<f64>, String> {
    let [x, y, z] = p.xyz.0;
    let [roll, pitch, yaw] = p.rpy.0;
    if !p.xyz.0.iter().chain(p.rpy.0.iter()).all(|v| v.is_finite()) {
        return Err(format!("<origin> holds a non-finite number (xyz {:?}, rpy {:?})", p.xyz.0, p.rpy.0));
    }
    Ok(Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, pitch, yaw)))
}

/// A moving joint of the chain; `origin` is already in the previous body.
fn make_joint(jt: &urdf_rs::Joint, origin: Isometry3<f64>, facts: Option<&JointFacts>) -> Result<Joint, String> {
    let kind = match jt.joint_type {
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let a = Vector3::from(jt.axis.xyz.0);
    if !a.iter().all(|v| v.is_finite()) {
        return Err(format!("<axis> holds a non-finite number ({:?})", jt.axis.xyz.0));
    }
    if a.norm() == 0.0 {
        return Err("<axis> is the zero vector".into());
    }
    let axis = Unit::new_normalize(a);

    // A bound not written in <limit> is infinite (urdf-rs fills in 0 for files
    // older than URDF 1.2; the scanner tells which ones were written).
    let written = |name: &str| facts.and_then(|f| f.limit_attr(name)).is_some();
    let l = &jt.limit;
    let continuous = jt.joint_type == urdf_rs::JointType::Continuous;
    let pick = |name: &str, value: f64, absent: f64| if written(name) { value } else { absent };
    let mut limits = JointLimits {
        lower: if continuous { f64::NEG_INFINITY } else { pick("lower", l.lower, f64::NEG_INFINITY) },
        upper: if continuous { f64::INFINITY } else { pick("upper", l.upper, f64::INFINITY) },
        velocity: pick("velocity", l.velocity, f64::INFINITY),
        effort: pick("effort", l.effort, f64::INFINITY),
        acceleration: if written("acceleration") { l.acceleration } else { f64::INFINITY },
    };
    // urdf-rs reads `acceleration` only from URDF 1.2 on; older files that
    // carry it (it is non-standard there) get it from the scanner.
    if limits.acceleration.is_infinite() {
        if let Some(v) = facts.and_then(|f| f.limit_attr("acceleration")) {
            limits.acceleration =
                v.trim().parse().map_err(|_| format!("<limit acceleration=\"{v}\"> is not a number"))?;
        }
    }
    for (name, v) in [
        ("lower", limits.lower),
        ("upper", limits.upper),
        ("velocity", limits.velocity),
        ("effort", limits.effort),
        ("acceleration", limits.acceleration),
    ] {
        if v.is_nan() {
            return Err(format!("<limit {name}> is not a number"));
        }
        if name != "lower" && name != "upper" && v < 0.0 {
            return Err(format!("<limit {name}=\"{v}\"> is negative"));
        }
    }
    if limits.upper < limits.lower {
        return Err(format!("<limit> has upper {} below lower {}", limits.upper, limits.lower));
    }
    let (damping, friction) = jt.dynamics.as_ref().map_or((0.0, 0.0), |d| (d.damping, d.friction));
    for (name, v) in [("damping", damping), ("friction", friction)] {
        if !v.is_finite() {
            return Err(format!("<dynamics {name}> is not a finite number ({v})"));
        }
        if v < 0.0 {
            return Err(format!("<dynamics {name}=\"{v}\"> is negative"));
        }
    }
    Ok(Joint { name: jt.name.clone(), kind, origin, axis, limits, friction, damping })
}

/// A link's mass properties in the link frame, checked; `None` when it has
/// none at all.
fn link_inertia(link: &urdf_rs::Link) -> Result<Option<Inertia>, String> {
    let ine = &link.inertial;
    let t = &ine.inertia;
    let m = ine.mass.value;
    let tensor = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    if !m.is_finite() || !tensor.iter().all(|v| v.is_finite()) {
        return Err(format!(
            "<inertial> holds a non-finite number (mass {m}, inertia ixx {} ixy {} ixz {} iyy {} iyz {} izz {})",
            t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz
        ));
    }
    check_inertia(m, &tensor)?;
    if m == 0.0 && tensor == Matrix3::zeros() {
        return Ok(None);
    }
    let origin = pose(&ine.origin).map_err(|r| format!("<inertial> {r}"))?;
    Ok(Some(Inertia { mass: m, com: Vector3::zeros(), inertia_com: tensor }.transformed(&origin)))
}

/// Is `(mass, tensor about the centre of mass)` a physical body? Mass not
/// negative, principal moments not negative and each at most the sum of the
/// other two, all with the slack [`INERTIA_REL`] of the largest moment.
pub(crate) fn check_inertia(mass: f64, tensor: &Matrix3<f64>) -> Result<(), String> {
    if mass < 0.0 {
        return Err(format!("<mass> is negative ({mass} kg)"));
    }
    let mut p: Vec<f64> = tensor.symmetric_eigenvalues().iter().copied().collect();
    p.sort_by(f64::total_cmp);
    let scale = p.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let slack = INERTIA_REL * scale;
    if p[0] < -slack {
        return Err(format!(
            "<inertia> is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e} kg m^2)",
            p[0], p[1], p[2]
        ));
    }
    if p[0] + p[1] < p[2] - slack {
        return Err(format!(
            "<inertia> breaks the triangle inequality: principal moments {:.6e} + {:.6e} < {:.6e} kg m^2",
            p[0], p[1], p[2]
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Errors of urdf-rs, located.

/// Element and reason for an error of `urdf-rs`, found by reading the text
/// ourselves (urdf-rs says what is wrong but not where).
fn locate_urdf_rs_error(xml: &str, msg: &str) -> (String, String) {
    let doc = match scan_xml(xml) {
        Ok(d) => d,
        Err((line, why)) => return (format!("XML (line {line})"), format!("malformed XML: {why} (urdf-rs: {msg})")),
    };
    if doc.name != "robot" {
        return (format!("<{}> (line {})", doc.name, doc.line), "the root element must be <robot>".into());
    }
    let msg = msg.strip_prefix("custom: ").unwrap_or(msg);
    if msg.contains("float") || msg.contains("vector element count") {
        if let Some(found) = find_bad_number(&doc) {
            return found;
        }
    }
    if let Some(value) = between(msg, "unknown variant `", "`") {
        if let Some(el) = find_value(&doc, value) {
            return (el, msg.to_string());
        }
    }
    if let Some(field) = between(msg, "missing field `", "`") {
        if let Some(el) = find_missing(&doc, field) {
            return (el, format!("the required `{field}` is missing (urdf-rs: {msg})"));
        }
    }
    if let Some(name) = between(msg, "joint [", "]") {
        let line = doc.children.iter().find(|e| e.name == "joint" && e.attr("name") == Some(name)).map(|e| e.line);
        return (with_line(joint_el(name), line), msg.to_string());
    }
    ("robot".into(), msg.to_string())
}

fn between<'a>(s: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let i = s.find(start)? + start.len();
    let j = s[i..].find(end)? + i;
    Some(&s[i..j])
}

/// Numeric attributes: name and how many numbers (0: one, a scalar).
const NUMERIC: &[(&str, usize)] = &[
    ("xyz", 3),
    ("rpy", 3),
    ("quat_xyzw", 4),
    ("size", 3),
    ("scale", 3),
    ("rgba", 4),
    ("value", 0),
    ("ixx", 0),
    ("ixy", 0),
    ("ixz", 0),
    ("iyy", 0),
    ("iyz", 0),
    ("izz", 0),
    ("lower", 0),
    ("upper", 0),
    ("effort", 0),
    ("velocity", 0),
    ("acceleration", 0),
    ("deceleration", 0),
    ("jerk", 0),
    ("damping", 0),
    ("friction", 0),
    ("radius", 0),
    ("length", 0),
    ("multiplier", 0),
    ("offset", 0),
    ("rising", 0),
    ("falling", 0),
    ("soft_lower_limit", 0),
    ("soft_upper_limit", 0),
    ("k_position", 0),
    ("k_velocity", 0),
];

/// Depth-first over the descendants of the top-level `<link>`s and
/// `<joint>`s: the first `(element description, inner element)` for which
/// `hit` says something.
fn find_in_links_joints(doc: &XmlElem, hit: &dyn Fn(&XmlElem) -> Option<String>) -> Option<(String, String)> {
    fn walk(e: &XmlElem, hit: &dyn Fn(&XmlElem) -> Option<String>) -> Option<(String, usize, String)> {
        if let Some(why) = hit(e) {
            return Some((e.name.clone(), e.line, why));
        }
        e.children.iter().find_map(|c| walk(c, hit))
    }
    doc.children.iter().filter(|e| e.name == "link" || e.name == "joint").find_map(|top| {
        let (inner, line, why) = walk(top, hit)?;
        let head = format!("{} \"{}\"", top.name, top.attr("name").unwrap_or("?"));
        let el =
            if inner == top.name { format!("{head} (line {line})") } else { format!("{head} <{inner}> (line {line})") };
        Some((el, why))
    })
}

/// A numeric attribute that does not hold the right count of numbers.
fn find_bad_number(doc: &XmlElem) -> Option<(String, String)> {
    find_in_links_joints(doc, &|e| {
        e.attrs.iter().find_map(|(k, v)| {
            let &(_, count) = NUMERIC.iter().find(|(n, _)| n == k)?;
            let tokens: Vec<&str> = v.split_whitespace().collect();
            let numbers = tokens.iter().all(|t| t.parse::<f64>().is_ok());
            let want = count.max(1);
            if numbers && tokens.len() == want {
                return None;
            }
            Some(if want == 1 {
                format!("`{k}=\"{v}\"` is not a number")
            } else {
                format!("`{k}=\"{v}\"` is not {want} numbers")
            })
        })
    })
}

/// The first element with an attribute of value `value`.
fn find_value(doc: &XmlElem, value: &str) -> Option<String> {
    find_in_links_joints(doc, &|e| e.attrs.iter().any(|(_, v)| v == value).then(String::new)).map(|(el, _)| el)
}

/// Attributes or child elements urdf-rs requires, by element.
const REQUIRED: &[(&str, &str)] = &[
    ("link", "name"),
    ("joint", "name"),
    ("joint", "type"),
    ("joint", "parent"),
    ("joint", "child"),
    ("parent", "link"),
    ("child", "link"),
    ("limit", "velocity"),
    ("inertial", "mass"),
    ("inertial", "inertia"),
    ("mass", "value"),
    ("inertia", "ixx"),
    ("inertia", "ixy"),
    ("inertia", "ixz"),
    ("inertia", "iyy"),
    ("inertia", "iyz"),
    ("inertia", "izz"),
    ("axis", "xyz"),
    ("mimic", "joint"),
    ("visual", "geometry"),
    ("collision", "geometry"),
    ("mesh", "filename"),
    ("box", "size"),
    ("sphere", "radius"),
    ("cylinder", "radius"),
    ("cylinder", "length"),
];

/// The first top-level `<link>`/`<joint>` lacking `field` somewhere inside.
fn find_missing(doc: &XmlElem, field: &str) -> Option<String> {
    find_in_links_joints(doc, &|e| {
        let required = REQUIRED.iter().any(|&(el, f)| el == e.name && f == field);
        (required && e.attr(field).is_none() && e.child(field).is_none()).then(String::new)
    })
    .map(|(el, _)| el)
}

// ---------------------------------------------------------------------------
// A small XML scanner: elements, attributes and line numbers, nothing else
// (text, comments, processing instructions and CDATA are skipped).

#[derive(Debug, Default)]
struct XmlElem {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<XmlElem>,
    line: usize,
}

impl XmlElem {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str())
    }

    fn child(&self, n: &str) -> Option<&XmlElem> {
        self.children.iter().find(|c| c.name == n)
    }
}

/// Line numbers for increasing byte positions.
struct Lines<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl Lines<'_> {
    fn at(&mut self, pos: usize) -> usize {
        if pos < self.pos {
            self.pos = 0;
            self.line = 1;
        }
        self.line += self.text[self.pos..pos].iter().filter(|&&c| c == b'\n').count();
        self.pos = pos;
        self.line
    }
}

fn decode_entities(v: &str) -> String {
    v.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&apos;", "'").replace("&amp;", "&")
}

fn scan_xml(text: &str) -> Result<XmlElem, (usize, String)> {
    let b = text.as_bytes();
    let mut lines = Lines { text: b, pos: 0, line: 1 };
    let mut stack: Vec<XmlElem> = Vec::new();
    let mut root: Option<XmlElem> = None;
    let mut i = 0;
    let is_ws = |c: u8| c.is_ascii_whitespace();
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &text[i..];
        let skip_to = |end: &str, what: &str, lines: &mut Lines| {
            rest.find(end).map(|k| i + k + end.len()).ok_or_else(|| (lines.at(i), format!("unterminated {what}")))
        };
        if rest.starts_with("<!--") {
            i = skip_to("-->", "comment", &mut lines)?;
            continue;
        }
        if rest.starts_with("<?") {
            i = skip_to("?>", "processing instruction", &mut lines)?;
            continue;
        }
        if rest.starts_with("<![CDATA[") {
            i = skip_to("]]>", "CDATA section", &mut lines)?;
            continue;
        }
        if rest.starts_with("<!") {
            i = skip_to(">", "declaration", &mut lines)?;
            continue;
        }
        let line = lines.at(i);
        if let Some(close) = rest.strip_prefix("</") {
            let end = close.find('>').ok_or((line, "unterminated closing tag".to_string()))?;
            let name = close[..end].trim();
            let el = stack.pop().ok_or((line, format!("closing tag </{name}> without an opening tag")))?;
            if el.name != name {
                return Err((line, format!("closing tag </{name}> does not match <{}> of line {}", el.name, el.line)));
            }
            match stack.last_mut() {
                Some(top) => top.children.push(el),
                None => root = root.or(Some(el)),
            }
            i += 2 + end + 1;
            continue;
        }
        // A start tag.
        let mut k = i + 1;
        while k < b.len() && !is_ws(b[k]) && b[k] != b'>' && b[k] != b'/' {
            k += 1;
        }
        let name = text[i + 1..k].to_string();
        if name.is_empty() {
            return Err((line, "a tag without a name".into()));
        }
        let mut attrs = Vec::new();
        let self_closing;
        loop {
            while k < b.len() && is_ws(b[k]) {
                k += 1;
            }
            if k >= b.len() {
                return Err((line, format!("unterminated tag <{name}>")));
            }
            if b[k] == b'>' {
                k += 1;
                self_closing = false;
                break;
            }
            if b[k] == b'/' {
                if b.get(k + 1) == Some(&b'>') {
                    k += 2;
                    self_closing = true;
                    break;
                }
                return Err((lines.at(k), format!("stray '/' in tag <{name}>")));
            }
            let a0 = k;
            while k < b.len() && !is_ws(b[k]) && b[k] != b'=' && b[k] != b'>' && b[k] != b'/' {
                k += 1;
            }
            let key = text[a0..k].to_string();
            while k < b.len() && is_ws(b[k]) {
                k += 1;
            }
            if b.get(k) != Some(&b'=') {
                return Err((lines.at(a0), format!("attribute `{key}` of <{name}> has no value")));
            }
            k += 1;
            while k < b.len() && is_ws(b[k]) {
                k += 1;
            }
            let q = match b.get(k) {
                Some(&c) if c == b'"' || c == b'\'' => c,
                _ => return Err((lines.at(a0), format!("attribute `{key}` of <{name}> is not quoted"))),
            };
            let v0 = k + 1;
            let v1 = b[v0..]
                .iter()
                .position(|&c| c == q)
                .map(|p| v0 + p)
                .ok_or_else(|| (lines.at(a0), format!("attribute `{key}` of <{name}> is not closed")))?;
            attrs.push((key, decode_entities(&text[v0..v1])));
            k = v1 + 1;
        }
        let el = XmlElem { name, attrs, children: Vec::new(), line };
        if self_closing {
            match stack.last_mut() {
                Some(top) => top.children.push(el),
                None => root = root.or(Some(el)),
            }
        } else {
            stack.push(el);
        }
        i = k;
    }
    if let Some(open) = stack.last() {
        return Err((open.line, format!("<{}> is never closed", open.name)));
    }
    root.ok_or((1, "no element at all".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_is_fixed_axis_roll_pitch_yaw() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let o = pose(&urdf_rs::Pose { xyz: urdf_rs::Vec3([0.0; 3]), rpy: urdf_rs::Vec3([r, p, y]) }).unwrap();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
        let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
        let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
        let expect = rz * ry * rx;
        assert!((o.rotation.to_rotation_matrix().matrix() - expect).norm() < 1e-15);
    }

    #[test]
    fn scanner_reads_nesting_attributes_and_lines() {
        let doc = scan_xml("<?xml version=\"1.0\"?>\n<!-- c <x> -->\n<robot name='r &amp; s'>\n  <link name=\"a\"/>\n  <joint name=\"j\"><limit velocity=\"1\" /></joint>\n</robot>").unwrap();
        assert_eq!(doc.name, "robot");
        assert_eq!(doc.attr("name"), Some("r & s"));
        assert_eq!(doc.children.len(), 2);
        assert_eq!(doc.children[1].line, 5);
        assert_eq!(doc.children[1].child("limit").unwrap().attr("velocity"), Some("1"));
        assert!(scan_xml("<robot><link></robot>").is_err());
    }
}
