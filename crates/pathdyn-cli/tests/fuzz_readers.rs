//! Bounded, deterministic fuzzing of the CLI's readers (issue 7, item 1): the
//! problem TOML (`Problem::from_toml_str`, then `check_joint_count` and
//! `Limits::resolve`) and the CSV tables (`read_joint_waypoints`,
//! `read_points`, `read_profile`).
//!
//! Inputs come from grammar-aware generators (problem files built from the
//! fields of `shared/spec/problem-format.md` with values of random types,
//! NaN/inf/negative/huge numbers, missing and extra keys; CSVs with random
//! headers, separators, blank lines, bad numbers, non-increasing `s`) and
//! from byte-level mutation of the example and bad-problem files.
//!
//! Properties: no call panics (a panic fails the test); every rejection
//! names the file, a field (or a line/column) and a non-empty reason, and any
//! line it gives exists in the input; every accepted input satisfies what the
//! spec promises of a checked problem (finite numbers, positive bounds, list
//! lengths equal to the joint count, strictly increasing `s`), and a clean
//! generated CSV is read back to exactly the numbers that were written.
//!
//! The random source is a fixed-seed SplitMix64 (the cli crate has no
//! proptest dependency): the run is the same every time, the case counts are
//! explicit constants, and a failure prints the seed and the input. The
//! long-running libFuzzer version of the same lives in `fuzz/`.

mod support;

use pathdyn_cli::problem::{Limits, PathSpec, PerJoint, Problem, ProblemError, RobotSource, TorqueLimits};
use pathdyn_cli::tables::{read_joint_waypoints, read_points, read_profile, TableError};
use pathdyn_core::robot::JointLimits;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use support::manifest;

/// Generated problem files per run.
const TOML_CASES: u64 = 5000;
/// Mutated copies per seed file (examples and `tests/bad/*.toml`).
const MUTATIONS_PER_FILE: u64 = 100;
/// Generated CSV files per run (each read by all three readers).
const CSV_CASES: u64 = 2000;
/// One reader call on these bounded inputs takes microseconds; this bound
/// only catches a hang or a blow-up in the input size.
const SLOW_CALL: Duration = Duration::from_secs(2);

// ------------------------------------------------------------------ random --

/// SplitMix64: small, fixed-seed, reproducible; `bad` is the chance that a
/// generated value is damaged (set per case, so that some cases are clean
/// throughout and reach the deep checks, others are damaged in many places).
struct Rng(u64, f64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed, 0.1)
    }
    /// Start a case: a third clean, the rest damaged at a random rate.
    fn new_case(&mut self) {
        self.1 = if self.chance(0.35) { 0.0 } else { self.uniform(0.02, 0.3) };
    }
    /// Damage this value?
    fn bad(&mut self) -> bool {
        let p = self.1;
        self.chance(p)
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// True with probability `p`.
    fn chance(&mut self, p: f64) -> bool {
        ((self.next() >> 11) as f64 / (1u64 << 53) as f64) < p
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    /// A plain number in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

// -------------------------------------------------------------- properties --

fn text_lines(text: &str) -> usize {
    // Any of \n, \r\n, \r ends a line for one reader or another: count the
    // most generous way so that a line number is only wrong when it is past
    // every possible end.
    text.bytes().filter(|&b| b == b'\n' || b == b'\r').count() + 1
}

fn check_problem_error(e: &ProblemError, file: &Path, text: &str, what: &str) {
    let msg = e.to_string();
    let name = file.file_name().unwrap().to_string_lossy();
    assert_eq!(e.file, file, "{what}: error names another file: {msg}\n--- input ---\n{text}");
    assert!(msg.contains(name.as_ref()), "{what}: message does not name the file: {msg}\n--- input ---\n{text}");
    assert!(!e.reason.trim().is_empty(), "{what}: empty reason: {e:?}\n--- input ---\n{text}");
    // A field is named, except for a TOML syntax error and for an unknown
    // top-level key written quoted with `,` `=` `}` inside or empty (`"" = 1`,
    // `",x" = 1`): the field scanner cuts such a key short, to nothing at the
    // top level (found by the fuzz target; fuzz/artifacts-found/README.md).
    // The reason then still quotes the whole key.
    if !e.reason.starts_with("not valid TOML") && !e.reason.starts_with("unknown field `") {
        assert!(!e.field.trim().is_empty(), "{what}: no field named: {e:?}\n--- input ---\n{text}");
    }
    if let Some(line) = e.line {
        assert!(
            line >= 1 && line <= text_lines(text),
            "{what}: line {line} is not in the {}-line input: {e:?}\n--- input ---\n{text}",
            text_lines(text)
        );
    }
}

fn check_table_error(e: &TableError, file: &Path, text: &str, header_len: usize, what: &str) {
    let msg = e.to_string();
    let name = file.file_name().unwrap().to_string_lossy();
    assert_eq!(e.file, file, "{what}: {msg}");
    assert!(msg.contains(name.as_ref()), "{what}: message does not name the file: {msg}\n--- input ---\n{text:?}");
    assert!(!e.reason.trim().is_empty(), "{what}: empty reason: {e:?}\n--- input ---\n{text:?}");
    if let Some(line) = e.line {
        assert!(
            line >= 1 && line as usize <= text_lines(text),
            "{what}: line {line} is not in the input: {e:?}\n--- input ---\n{text:?}"
        );
    }
    if let Some((c, _)) = &e.column {
        // The header is split by commas; a column past it cannot exist.
        assert!(*c >= 1 && *c <= header_len.max(1), "{what}: column {c} of {header_len}: {e:?}\n{text:?}");
    }
}

fn finite_all(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Limits are finite and >= 0 (a zero limit is a valid problem; whether the
/// path can then be followed is the solver's answer, exit 3).
fn non_negative_all(v: &[f64]) -> bool {
    !v.is_empty() && v.iter().all(|x| x.is_finite() && *x >= 0.0)
}

/// What the spec promises of a problem that passed the first check.
fn check_accepted(p: &Problem, text: &str) {
    let ctx = || format!("accepted problem breaks an invariant: {p:?}\n--- input ---\n{text}");
    assert!(p.grid_points >= 2 && p.grid_points <= pathdyn_cli::problem::MAX_GRID_POINTS, "{}", ctx());
    let b = p.boundary;
    assert!(b.start_speed.is_finite() && b.start_speed >= 0.0, "{}", ctx());
    assert!(b.end_speed.is_finite() && b.end_speed >= 0.0, "{}", ctx());
    match &p.robot {
        RobotSource::Urdf { file, gravity, .. } => {
            assert!(file.is_file() && finite_all(gravity), "{}", ctx());
        }
        RobotSource::VerticalArm { arm, gravity } => {
            assert!(finite_all(gravity) && !arm.links.is_empty(), "{}", ctx());
            assert!(arm.base_inertia.is_finite() && arm.base_inertia >= 0.0, "{}", ctx());
            for l in &arm.links {
                assert!(l.length.is_finite() && l.length > 0.0 && l.com.is_finite(), "{}", ctx());
                assert!(l.mass.is_finite() && l.mass >= 0.0, "{}", ctx());
                assert!(l.inertia.is_none_or(|i| i.is_finite() && i >= 0.0), "{}", ctx());
            }
        }
    }
    let l = &p.limits;
    assert!(
        l.torque.is_some() || l.velocity.is_some() || l.acceleration.is_some() || l.tool_speed.is_some(),
        "{}",
        ctx()
    );
    match &l.torque {
        Some(TorqueLimits::Symmetric(PerJoint::Values(v))) => assert!(non_negative_all(v), "{}", ctx()),
        Some(TorqueLimits::Range { min, max }) => {
            assert!(min.len() == max.len() && !min.is_empty(), "{}", ctx());
            assert!(min.iter().zip(max).all(|(a, b)| a.is_finite() && b.is_finite() && a < b), "{}", ctx());
        }
        _ => {}
    }
    if let Some(PerJoint::Values(v)) = &l.velocity {
        assert!(non_negative_all(v), "{}", ctx());
    }
    if let Some(a) = &l.acceleration {
        assert!(non_negative_all(a), "{}", ctx());
    }
    assert!(l.tool_speed.is_none_or(|t| t.is_finite() && t >= 0.0), "{}", ctx());
    match &p.path {
        PathSpec::JointWaypoints { table, .. } => {
            assert!(table.s.len() >= 2 && table.s.windows(2).all(|w| w[0] < w[1]), "{}", ctx());
            assert!(table.q.iter().all(|r| r.len() == table.dof() && finite_all(r)), "{}", ctx());
        }
        PathSpec::Line { from, to, .. } => assert!(finite_all(from) && finite_all(to) && from != to, "{}", ctx()),
        PathSpec::Circle { circle, .. } => {
            let n = circle.normal;
            let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!(circle.radius > 0.0 && circle.turns > 0.0 && (norm - 1.0).abs() < 1e-12, "{}", ctx());
            assert!(finite_all(&circle.center) && circle.start_angle.is_finite(), "{}", ctx());
        }
        PathSpec::Spiral { spiral, .. } => {
            assert!(spiral.radius > 0.0 && spiral.turns > 0.0, "{}", ctx());
            assert!(finite_all(&spiral.start) && spiral.end_x.is_finite() && spiral.z.is_finite(), "{}", ctx());
        }
        PathSpec::Points { points, .. } => {
            assert!(points.len() >= 2 && points.iter().all(|p| finite_all(p)), "{}", ctx());
        }
    }
    if let Some(seed) = p.path.ik_seed() {
        assert!(!seed.is_empty() && finite_all(seed), "{}", ctx());
    }
}

/// The lengths `check_joint_count(n)` must have compared with `n`.
fn lists_of(p: &Problem) -> Vec<usize> {
    let l = &p.limits;
    let mut out = Vec::new();
    match &l.torque {
        Some(TorqueLimits::Symmetric(PerJoint::Values(v))) => out.push(v.len()),
        Some(TorqueLimits::Range { min, max }) => out.extend([min.len(), max.len()]),
        _ => {}
    }
    if let Some(PerJoint::Values(v)) = &l.velocity {
        out.push(v.len());
    }
    if let Some(a) = &l.acceleration {
        out.push(a.len());
    }
    match &p.path {
        PathSpec::JointWaypoints { table, .. } => out.push(table.dof()),
        other => out.push(other.ik_seed().map_or(0, <[f64]>::len)),
    }
    out
}

/// The whole reader on one text: first step, then the second step for every
/// joint count 0..=8 and `Limits::resolve` with random URDF limits.
fn run_problem(text: &str, file: &Path, rng: &mut Rng, what: &str) -> bool {
    let t0 = Instant::now();
    let result = Problem::from_toml_str(text, file);
    assert!(t0.elapsed() < SLOW_CALL, "{what}: took {:?}\n--- input ---\n{text}", t0.elapsed());
    let p = match result {
        Err(e) => {
            check_problem_error(&e, file, text, what);
            return false;
        }
        Ok(p) => p,
    };
    check_accepted(&p, text);
    if let Some(n) = p.robot.known_joint_count() {
        assert!(p.check_joint_count(n).is_ok(), "{what}: the first step ran the second and passed");
    }
    let lists = lists_of(&p);
    for n in 0..=8 {
        match p.check_joint_count(n) {
            Ok(()) => {
                assert!(lists.iter().all(|&k| k == n), "{what}: n = {n} accepted lists of {lists:?}\n{text}");
                let is_cartesian = !matches!(p.path, PathSpec::JointWaypoints { .. });
                if is_cartesian {
                    assert!(n == 3 || n == 6 || n == 4, "{what}: Cartesian path on {n} joints\n{text}");
                }
                check_resolve(&p.limits, file, n, rng, what, text);
            }
            Err(e) => check_problem_error(&e, file, text, what),
        }
    }
    true
}

fn random_joint_limits(rng: &mut Rng) -> JointLimits {
    let mut v = || match rng.below(6) {
        0 => f64::INFINITY,
        1 => f64::NAN,
        2 => 0.0,
        3 => -1.0,
        _ => rng.uniform(0.1, 300.0),
    };
    JointLimits { lower: -1.0, upper: 1.0, velocity: v(), acceleration: v(), effort: v() }
}

fn check_resolve(l: &Limits, file: &Path, n: usize, rng: &mut Rng, what: &str, text: &str) {
    let urdf: Vec<JointLimits> = (0..n).map(|_| random_joint_limits(rng)).collect();
    match l.resolve(file, &urdf) {
        Ok(r) => {
            for v in [&r.torque_min, &r.torque_max, &r.velocity, &r.acceleration] {
                assert_eq!(v.len(), n, "{what}: resolved list of the wrong length\n{text}");
            }
            for i in 0..n {
                // A zero limit is allowed (|tau| <= 0 is a range of one point).
                assert!(r.torque_min[i] <= r.torque_max[i], "{what}: resolved torque range empty\n{text}");
                assert!(r.velocity[i] >= 0.0 && r.acceleration[i] >= 0.0, "{what}: resolved bound < 0\n{text}");
                assert!(!r.velocity[i].is_nan() && !r.torque_max[i].is_nan(), "{what}: NaN resolved\n{text}");
            }
        }
        Err(e) => check_problem_error(&e, file, text, what),
    }
}

// ------------------------------------------------------- problem generator --

/// A TOML float literal: ordinary, or one of the values a reader must refuse.
fn float_lit(rng: &mut Rng) -> String {
    if !rng.bad() {
        return format!("{:?}", rng.uniform(0.01, 5.0));
    }
    match rng.below(14) {
        0 => "nan".into(),
        1 => "inf".into(),
        2 => "-inf".into(),
        3 => "-1.0".into(),
        4 => "0.0".into(),
        5 => "-0.0".into(),
        6 => "1e308".into(),
        7 => "1.7976931348623157e308".into(),
        8 => "5e-324".into(),
        9 => format!("{}", rng.uniform(-1e6, 1e6)),
        10 => format!("{}", rng.below(2000) as i64 - 1000), // an integer where a float goes
        _ => format!("{:?}", rng.uniform(0.01, 5.0)),
    }
}

fn int_lit(rng: &mut Rng) -> String {
    if !rng.bad() {
        return format!("{}", 2 + rng.below(400));
    }
    match rng.below(9) {
        0 => "-1".into(),
        1 => "0".into(),
        2 => "1".into(),
        3 => "9223372036854775807".into(),
        4 => "-9223372036854775808".into(),
        5 => "10000001".into(),
        6 => "2.5".into(),
        7 => "1e3".into(),
        _ => format!("{}", 2 + rng.below(400)),
    }
}

fn string_lit(rng: &mut Rng) -> String {
    let words = [
        "vertical-arm",
        "urdf",
        "extremals",
        "reachability",
        "joint-waypoints",
        "line",
        "circle",
        "spiral",
        "points",
        "",
        " ",
        "data/good.csv",
        "data/two-joints.csv",
        "data/nan.csv",
        "data/not-increasing.csv",
        "data/points.csv",
        "data/gen.csv",
        "data",
        "/nonexistent/x.urdf",
        "robot.urdf",
        "base_link",
        "tool0",
        "é\u{0}\u{7f}",
        "..",
    ];
    let w = rng.pick(&words);
    // TOML basic-string escapes (not Rust's `\u{..}`).
    let escaped: String = w
        .chars()
        .map(|c| match c {
            '"' => "\\\"".to_string(),
            '\\' => "\\\\".to_string(),
            c if c.is_control() => format!("\\u{:04X}", c as u32),
            c => c.to_string(),
        })
        .collect();
    match rng.below(8) {
        0 => format!("'{}'", w.replace('\'', "")), // a literal string
        _ => format!("\"{escaped}\""),
    }
}

/// A value of a random TOML type (nested at most `depth` levels).
fn any_value(rng: &mut Rng, depth: u32) -> String {
    let k = if depth == 0 { rng.below(6) } else { rng.below(9) };
    match k {
        0 => float_lit(rng),
        1 => int_lit(rng),
        2 => string_lit(rng),
        3 => rng.pick(&["true", "false"]).to_string(),
        4 => "1979-05-27T07:32:00Z".into(),
        5 => "[]".into(),
        6 | 7 => {
            let n = rng.below(8);
            let items: Vec<String> = (0..n).map(|_| any_value(rng, depth - 1)).collect();
            format!("[{}]", items.join(", "))
        }
        _ => format!("{{ x = {} }}", any_value(rng, depth - 1)),
    }
}

/// The expected shape of a field's value.
#[derive(Clone, Copy)]
enum Shape {
    Float,
    Int,
    Str,
    /// A list of exactly this many floats (0: any length 0..8).
    Floats(usize),
    /// A float list or "urdf".
    PerJoint,
    Links,
}

fn value_of(shape: Shape, rng: &mut Rng) -> String {
    if rng.bad() && rng.chance(0.3) {
        return any_value(rng, 2); // a value of a random type
    }
    match shape {
        Shape::Float => float_lit(rng),
        Shape::Int => int_lit(rng),
        Shape::Str => string_lit(rng),
        Shape::Floats(n) => {
            let n = if n == 0 || rng.chance(0.1) { rng.pick(&[0, 1, 2, 3, 3, 3, 4, 6, 7]).to_owned() } else { n };
            let good = !rng.bad();
            let items: Vec<String> =
                (0..n).map(|_| if good { format!("{:?}", rng.uniform(0.05, 3.0)) } else { float_lit(rng) }).collect();
            format!("[{}]", items.join(", "))
        }
        Shape::PerJoint => {
            if rng.chance(0.15) {
                "\"urdf\"".into()
            } else {
                value_of(Shape::Floats(3), rng)
            }
        }
        Shape::Links => {
            let n = rng.pick(&[0, 1, 2, 2, 3, 5]).to_owned();
            let links: Vec<String> = (0..n)
                .map(|_| {
                    let mut fields = Vec::new();
                    for (key, shape) in [("length", Shape::Float), ("com", Shape::Float), ("mass", Shape::Float)] {
                        if !rng.chance(0.05) {
                            fields.push(format!("{key} = {}", value_of(shape, rng)));
                        }
                    }
                    if rng.chance(0.4) {
                        fields.push(format!("inertia = {}", value_of(Shape::Float, rng)));
                    }
                    if rng.chance(0.04) {
                        fields.push("lenght = 0.5".into());
                    }
                    format!("{{ {} }}", fields.join(", "))
                })
                .collect();
            format!("[{}]", links.join(", "))
        }
    }
}

/// A field of a section: key, shape of its value, chance to be written.
type Field = (&'static str, Shape, f64);

/// A problem file: the sections and fields of the spec, each present with
/// some probability, plus misspelt keys and unknown sections.
fn gen_problem(rng: &mut Rng) -> String {
    use Shape::*;
    rng.new_case();
    let path_type = if rng.bad() && rng.chance(0.1) {
        "helix"
    } else {
        *rng.pick(&["circle", "circle", "line", "spiral", "joint-waypoints", "points"])
    };
    let urdf = rng.chance(0.15);
    let mut sections: Vec<(&str, Vec<Field>)> = vec![
        (
            "robot",
            if urdf {
                vec![("urdf", Str, 1.0), ("base", Str, 0.4), ("tip", Str, 0.4), ("gravity", Floats(3), 0.3)]
            } else {
                vec![
                    ("builtin", Str, 1.0),
                    ("base_inertia", Float, 0.3),
                    ("links", Links, 0.4),
                    ("gravity", Floats(3), 0.2),
                ]
            },
        ),
        ("path", {
            let mut f = vec![("type", Str, 1.0)];
            let fields: &[(&str, Shape)] = match path_type {
                "circle" => &[
                    ("center", Floats(3)),
                    ("radius", Float),
                    ("normal", Floats(3)),
                    ("start_angle_deg", Float),
                    ("turns", Float),
                    ("ik_seed", Floats(3)),
                ],
                "line" => &[("from", Floats(3)), ("to", Floats(3)), ("ik_seed", Floats(3))],
                "spiral" => &[
                    ("start", Floats(2)),
                    ("end_x", Float),
                    ("radius", Float),
                    ("turns", Float),
                    ("z", Float),
                    ("ik_seed", Floats(3)),
                ],
                "points" => &[("file", Str), ("ik_seed", Floats(3))],
                _ => &[("file", Str)],
            };
            f.extend(fields.iter().map(|&(k, s)| (k, s, 0.9)));
            f.push(("radius", Float, 0.05)); // a field of another path type
            f
        }),
        (
            "limits",
            vec![
                ("torque", PerJoint, 0.6),
                ("torque_min", Floats(3), 0.1),
                ("torque_max", Floats(3), 0.1),
                ("velocity", PerJoint, 0.4),
                ("acceleration", Floats(3), 0.3),
                ("tool_speed", Float, 0.2),
                ("friction", Str, 0.05),
            ],
        ),
        ("grid", vec![("points", Int, 0.97)]),
        ("boundary", vec![("start_speed", Float, 0.5), ("end_speed", Float, 0.5)]),
        ("solver", vec![("method", Str, 0.7)]),
    ];
    if rng.bad() && rng.chance(0.2) {
        sections.push(("solvr", vec![("method", Str, 1.0)]));
    }
    // Shuffle the order of the sections now and then: TOML allows any order.
    if rng.chance(0.2) {
        let (a, b) = (rng.below(sections.len()), rng.below(sections.len()));
        sections.swap(a, b);
    }
    let mut out = String::new();
    for (name, fields) in &sections {
        let optional = matches!(*name, "boundary" | "solver");
        if (optional && rng.chance(0.3)) || (rng.bad() && rng.chance(0.1)) {
            continue; // a missing section
        }
        writeln!(out, "[{name}]").unwrap();
        for &(key, shape, p) in fields {
            let present = if p >= 0.9 {
                !(rng.bad() && rng.chance(0.3))
            } else if p <= 0.05 {
                rng.bad() && rng.chance(0.3)
            } else {
                rng.chance(p)
            };
            if !present {
                continue;
            }
            let v = if key == "urdf" && !rng.bad() {
                // Any existing file passes the first step (the URDF is read later).
                "\"data/good.csv\"".into()
            } else if key == "type" && !rng.bad() {
                format!("\"{path_type}\"")
            } else if key == "builtin" && !rng.bad() {
                "\"vertical-arm\"".into()
            } else if key == "file" && !rng.bad() {
                let names: &[&str] = if path_type == "points" {
                    &["data/points.csv", "data/gen.csv", "data/bad-points.csv"]
                } else {
                    &["data/good.csv", "data/two-joints.csv", "data/gen.csv", "data/nan.csv"]
                };
                format!("\"{}\"", rng.pick(names))
            } else if key == "method" && !rng.bad() {
                rng.pick(&["\"extremals\"", "\"reachability\""]).to_string()
            } else {
                value_of(shape, rng)
            };
            let comment = if rng.chance(0.05) { " # a comment, with = and [" } else { "" };
            // A quoted key is the same key to TOML: "clean" either way.
            let key = if rng.chance(0.1) { format!("\"{key}\"") } else { key.to_string() };
            writeln!(out, "{key} = {v}{comment}").unwrap();
        }
        if rng.bad() && rng.chance(0.1) {
            writeln!(out, "{} = 1", rng.pick(&["torqe", "radius_m", "extra", "type", "\"x,y\"", "\"\"", "'a=b'"]))
                .unwrap();
        }
    }
    out
}

// ---------------------------------------------------------------- mutation --

const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-",
    "1e400",
    "-1e400",
    "0",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "'",
    "=",
    "\n",
    "#",
    ",",
    ".",
    "'''",
    "\"\"\"",
    "\\",
    "\u{0}",
    "é",
    "\u{feff}",
    "[[robot.links]]\n",
    "[robot]\n",
    "[path]\n",
    "x = 1\n",
    "9e999",
    "\r\n",
    " ",
    "\t",
    "true",
    "1979-05-27",
    "0x7fffffffffffffff",
    "+",
    "_",
];

/// One to four random edits of `text`: replace, insert or delete bytes,
/// insert a token, duplicate or drop a line. May leave invalid UTF-8, which
/// is read lossily (the reader takes `&str`).
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut b = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = if b.is_empty() { 0 } else { rng.below(b.len() + 1) };
        match rng.below(7) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] = rng.next() as u8;
            }
            1 => b.insert(at, rng.next() as u8),
            2 if !b.is_empty() => {
                let i = rng.below(b.len());
                let n = (1 + rng.below(16)).min(b.len() - i);
                b.drain(i..i + n);
            }
            3 | 4 => {
                let t = rng.pick(TOKENS).as_bytes();
                b.splice(at..at, t.iter().copied());
            }
            5 => {
                // duplicate a line
                let s = String::from_utf8_lossy(&b).into_owned();
                let lines: Vec<&str> = s.split_inclusive('\n').collect();
                if !lines.is_empty() {
                    let k = rng.below(lines.len());
                    let mut v = lines.clone();
                    v.insert(rng.below(lines.len() + 1), lines[k]);
                    b = v.concat().into_bytes();
                }
            }
            _ => {
                // drop a line
                let s = String::from_utf8_lossy(&b).into_owned();
                let mut lines: Vec<&str> = s.split_inclusive('\n').collect();
                if !lines.is_empty() {
                    lines.remove(rng.below(lines.len()));
                    b = lines.concat().into_bytes();
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

// -------------------------------------------------------------- CSV tables --

/// A random CSV and, when it is clean (comma-separated `s,...` with finite,
/// strictly increasing values and no oddities), the numbers it holds.
struct GenCsv {
    text: String,
    header_len: usize,
    clean: Option<(Vec<String>, Vec<Vec<f64>>)>,
}

fn csv_number(rng: &mut Rng) -> (String, Option<f64>) {
    match rng.below(16) {
        0 => ("nan".into(), None),
        1 => ("NaN".into(), None),
        2 => ("inf".into(), None),
        3 => ("-inf".into(), None),
        4 => ("1e999".into(), None),
        5 => ("".into(), None),
        6 => ("abc".into(), None),
        7 => ("0x10".into(), None),
        8 => ("\"1.5\"".into(), None), // quoted: the csv reader unquotes it, but not "clean"
        9 => ("1,5".into(), None),
        10 => ("-0".into(), None),
        _ => {
            let v = rng.uniform(-10.0, 10.0);
            (format!("{v:?}"), Some(v))
        }
    }
}

fn gen_csv(rng: &mut Rng) -> GenCsv {
    rng.new_case();
    let header: Vec<String> = match rng.below(6) {
        0 => vec!["s".into(), "sd".into()],
        1 => vec!["x".into(), "y".into(), "z".into()],
        _ => {
            let n = rng.below(8);
            let mut h = vec!["s".to_string()];
            for i in 0..n {
                h.push(match rng.below(14) {
                    0 => String::new(),
                    1 => "q0".into(),
                    2 => "1.5".into(),
                    3 => " padded ".into(),
                    4 => "\"quoted,name\"".into(),
                    5 => "é".into(),
                    _ => format!("q{i}"),
                });
            }
            if rng.chance(0.05) {
                h[0] = rng.pick(&["S", "", "t", "0.0"]).to_string();
            }
            h
        }
    };
    let sep = if rng.chance(0.85) { "," } else { *rng.pick(&[";", "\t", " ", ", "]) };
    let eol = if rng.chance(0.85) { "\n" } else { *rng.pick(&["\r\n", "\r", "\n\n"]) };
    let rows = rng.pick(&[0, 1, 2, 2, 3, 4, 5, 8, 12]).to_owned();
    let increasing = rng.chance(0.75);
    let mut clean = sep == "," && eol == "\n" && !header.iter().any(|h| h.is_empty() || h.contains(['"', ' ']));
    let mut text = String::new();
    if rng.chance(0.03) {
        text.push('\u{feff}');
        clean = false;
    }
    text.push_str(&header.join(sep));
    text.push_str(eol);
    let mut s = rng.uniform(-5.0, 5.0);
    let mut values = Vec::new();
    for _ in 0..rows {
        if rng.chance(0.05) {
            text.push_str(eol); // a blank line
            clean = false;
        }
        let width = if rng.bad() && rng.chance(0.2) { rng.below(header.len() + 2) } else { header.len() };
        if width != header.len() {
            clean = false;
        }
        let mut fields = Vec::new();
        let mut row = Vec::new();
        s += if increasing { rng.uniform(0.001, 1.0) } else { rng.uniform(-1.0, 1.0) };
        for c in 0..width {
            let (f, v) = if c == 0 && !rng.bad() {
                (format!("{s:?}"), Some(s))
            } else if !rng.bad() {
                let v = rng.uniform(-3.0, 3.0);
                (format!("{v:?}"), Some(v))
            } else {
                csv_number(rng)
            };
            match v {
                Some(v) => row.push(v),
                None => clean = false,
            }
            fields.push(f);
        }
        values.push(row);
        text.push_str(&fields.join(sep));
        text.push_str(eol);
    }
    if rng.chance(0.1) {
        text.truncate(rng.below(text.len() + 1));
        while !text.is_char_boundary(text.len()) {
            text.pop();
        }
        clean = false;
    }
    let clean = clean.then_some((header.clone(), values));
    GenCsv { text, header_len: header.len(), clean }
}

fn strictly_increasing(s: &[f64]) -> bool {
    s.windows(2).all(|w| w[0] < w[1])
}

/// Read one CSV file with all three readers; check the properties.
fn run_tables(file: &Path, text: &str, header_len: usize, clean: Option<&(Vec<String>, Vec<Vec<f64>>)>, what: &str) {
    let t0 = Instant::now();
    let w = read_joint_waypoints(file);
    let p = read_points(file);
    let r = read_profile(file);
    assert!(t0.elapsed() < SLOW_CALL, "{what}: took {:?}\n{text:?}", t0.elapsed());
    match &w {
        Ok(t) => {
            assert!(t.s.len() >= 2 && strictly_increasing(&t.s), "{what}: accepted waypoints {t:?}\n{text:?}");
            assert!(t.q.iter().all(|r| r.len() == t.dof() && finite_all(r)) && t.dof() >= 1, "{what}: {t:?}");
        }
        Err(e) => check_table_error(e, file, text, header_len, what),
    }
    match &p {
        Ok(pts) => {
            assert!(pts.len() >= 2 && pts.iter().all(|q| finite_all(q)), "{what}: {pts:?}\n{text:?}");
            assert!(pts.windows(2).all(|w| w[0] != w[1]), "{what}: repeated point {pts:?}\n{text:?}");
        }
        Err(e) => check_table_error(e, file, text, header_len, what),
    }
    match &r {
        Ok(pr) => {
            assert!(pr.s.len() >= 2 && pr.s.len() == pr.sd.len() && strictly_increasing(&pr.s), "{what}: {pr:?}");
            assert!(pr.sd.iter().all(|v| v.is_finite() && *v >= 0.0), "{what}: {pr:?}\n{text:?}");
        }
        Err(e) => check_table_error(e, file, text, header_len, what),
    }
    // A clean file is read back exactly, by the reader its header asks for.
    if let Some((header, rows)) = clean {
        let distinct = header.iter().enumerate().all(|(i, h)| !header[..i].contains(h));
        let numeric = header.iter().skip(1).any(|h| h.parse::<f64>().is_ok());
        let s: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let good = rows.len() >= 2 && distinct && !numeric && strictly_increasing(&s);
        if header[0] == "s" && header.len() >= 2 {
            if good {
                let t = w.as_ref().unwrap_or_else(|e| panic!("{what}: clean waypoints rejected: {e}\n{text}"));
                assert_eq!(t.names, header[1..], "{what}");
                assert_eq!(t.s, s, "{what}");
                assert!(t.q.iter().zip(rows).all(|(q, r)| q[..] == r[1..]), "{what}");
            } else {
                assert!(
                    w.is_err(),
                    "{what}: waypoints accepted though {}\n{text}",
                    if distinct { "s does not increase or < 2 rows" } else { "names repeat" }
                );
            }
        }
        if *header == ["s", "sd"] {
            let sd_ok = rows.iter().all(|r| r[1] >= 0.0);
            assert_eq!(r.is_ok(), good && sd_ok, "{what}: profile verdict {r:?}\n{text}");
            if let Ok(pr) = &r {
                assert!(pr.sd.iter().zip(rows).all(|(a, r)| *a == r[1]), "{what}");
            }
        }
        if *header == ["x", "y", "z"] && rows.len() >= 2 {
            let repeats = rows.windows(2).any(|w| w[0] == w[1]);
            let pts = p.as_ref().map_err(|e| e.to_string());
            assert_eq!(pts.is_ok(), !repeats, "{what}: points verdict {pts:?}\n{text}");
            if let Ok(pts) = pts {
                assert!(pts.iter().zip(rows).all(|(a, r)| a[..] == r[..]), "{what}");
            }
        }
    }
}

// ------------------------------------------------------------------- tests --

/// A folder with the bad-problem corpus's CSVs under `data/`, a good points
/// file, and a slot `data/gen.csv` for generated tables.
fn data_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    for e in std::fs::read_dir(manifest().join("tests/bad/data")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), data.join(e.file_name())).unwrap();
    }
    std::fs::write(data.join("points.csv"), "x,y,z\n0.5,0,0.3\n0.6,0.1,0.3\n0.7,0,0.3\n").unwrap();
    std::fs::write(data.join("gen.csv"), "s,q0,q1,q2\n0,0,0,0\n1,1,1,1\n").unwrap();
    dir
}

#[test]
fn generated_problem_files_are_checked_or_rejected_with_file_field_and_reason() {
    let dir = data_dir();
    let file = dir.path().join("problem.toml");
    let mut rng = Rng::new(0x7061_7468_6479_6e31);
    let (mut accepted, mut urdf_rejected) = (0, 0);
    for case in 0..TOML_CASES {
        if case % 50 == 0 {
            // Vary the CSV that `data/gen.csv` names.
            std::fs::write(dir.path().join("data/gen.csv"), gen_csv(&mut rng).text).unwrap();
        }
        let text = gen_problem(&mut rng);
        if run_problem(&text, &file, &mut rng, &format!("generated case {case}")) {
            accepted += 1;
        } else if text.contains("urdf =") {
            urdf_rejected += 1;
        }
    }
    eprintln!("{accepted} of {TOML_CASES} generated problems accepted");
    // The generator must reach past the syntax and type checks, yet not make
    // only valid files.
    assert!(accepted >= TOML_CASES / 20, "only {accepted} of {TOML_CASES} generated problems were accepted");
    assert!(accepted <= TOML_CASES * 3 / 4, "{accepted} of {TOML_CASES} accepted: the generator is too tame");
    assert!(urdf_rejected > 0, "no URDF robot was tried");
}

#[test]
fn mutated_examples_and_bad_files_never_panic_and_errors_name_file_and_field() {
    let dir = data_dir();
    let file = dir.path().join("problem.toml");
    let mut seeds: Vec<String> = pathdyn_cli::examples::EXAMPLES.iter().map(|e| e.problem.to_string()).collect();
    let mut bad: Vec<PathBuf> = std::fs::read_dir(manifest().join("tests/bad"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    bad.sort();
    seeds.extend(bad.iter().map(|p| std::fs::read_to_string(p).unwrap()));
    assert!(seeds.len() > 30, "the seed corpus is smaller than expected: {}", seeds.len());
    let mut rng = Rng::new(0x6d75_7461_7465_2121);
    let mut rejected = 0;
    for (i, seed) in seeds.iter().enumerate() {
        for k in 0..MUTATIONS_PER_FILE {
            let text = mutate(seed, &mut rng);
            if !run_problem(&text, &file, &mut rng, &format!("seed {i} mutation {k}")) {
                rejected += 1;
            }
        }
    }
    assert!(rejected > seeds.len() as u64 * MUTATIONS_PER_FILE / 4, "only {rejected} mutants rejected");
}

#[test]
fn generated_csv_tables_are_read_exactly_or_rejected_with_file_line_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("table.csv");
    let mut rng = Rng::new(0x6373_7673_6565_6421);
    let (mut clean, mut read_ok) = (0, 0);
    for case in 0..CSV_CASES {
        let g = gen_csv(&mut rng);
        // Half the time, damage the generated text at the byte level too.
        let text = if g.clean.is_none() && rng.chance(0.3) { mutate(&g.text, &mut rng) } else { g.text.clone() };
        let clean_data = if text == g.text { g.clean.as_ref() } else { None };
        std::fs::write(&file, &text).unwrap();
        run_tables(
            &file,
            &text,
            g.header_len.max(text.lines().next().map_or(0, |l| l.split(',').count())),
            clean_data,
            &format!("csv case {case}"),
        );
        clean += usize::from(clean_data.is_some());
        read_ok += usize::from(read_joint_waypoints(&file).is_ok());
    }
    eprintln!("{clean} clean tables, {read_ok} read as waypoints, of {CSV_CASES}");
    assert!(clean >= CSV_CASES as usize / 10, "only {clean} clean tables generated");
    assert!(read_ok >= CSV_CASES as usize / 10, "only {read_ok} tables read");
}

#[test]
fn raw_bytes_as_csv_never_panic() {
    // Bytes that are not UTF-8 at all: the readers work on files.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bytes.csv");
    let mut rng = Rng::new(0x6279_7465_7321_2121);
    for case in 0..200 {
        let n = rng.below(64);
        let mut bytes: Vec<u8> = b"s,sd\n".to_vec();
        bytes.extend((0..n).map(|_| *rng.pick(b"0123456789.,-e\n\r\"s \xff\xfe\x00")));
        std::fs::write(&file, &bytes).unwrap();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        run_tables(&file, &text, 64, None, &format!("bytes case {case}"));
    }
}

#[test]
fn inputs_the_fuzz_targets_found_are_handled() {
    // Every input kept in fuzz/artifacts-found/ (named after its target) goes
    // through the same properties: none may panic again.
    let found = manifest().join("../../fuzz/artifacts-found");
    let dir = data_dir();
    let problem = dir.path().join("problem.toml");
    let table = dir.path().join("found.csv");
    let mut rng = Rng::new(1);
    let mut n = 0;
    for e in std::fs::read_dir(&found).unwrap() {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        if name.starts_with("problem_toml-") {
            run_problem(&text, &problem, &mut rng, &name);
            n += 1;
        } else if name.starts_with("tables_csv-") {
            std::fs::write(&table, &bytes).unwrap();
            run_tables(&table, &text, 64, None, &name);
            n += 1;
        }
    }
    assert!(n >= 1, "no inputs found in {}", found.display());
}

/// The same problem written differently: every bare `key = value` line with
/// its key quoted and a comment after the value, and blank lines between.
/// TOML reads both the same, so the reader must give the same answer.
fn rewritten(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let bare = line
            .split_once(" = ")
            .filter(|(k, _)| !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        match bare {
            Some((k, v)) if !v.contains('#') => writeln!(out, "\"{k}\" = {v}   # rewritten\n").unwrap(),
            _ => writeln!(out, "{line}").unwrap(),
        }
    }
    out
}

#[test]
fn quoting_keys_and_adding_comments_changes_no_verdict() {
    let dir = data_dir();
    let file = dir.path().join("problem.toml");
    let mut rng = Rng::new(0x7175_6f74_6564_2121);
    let mut compared = 0;
    for case in 0..TOML_CASES / 5 {
        let text = gen_problem(&mut rng);
        let other = rewritten(&text);
        if other == text {
            continue;
        }
        compared += 1;
        match (Problem::from_toml_str(&text, &file), Problem::from_toml_str(&other, &file)) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "case {case}\n{text}\n---\n{other}"),
            (Err(a), Err(b)) => {
                assert_eq!((&a.field, &a.reason), (&b.field, &b.reason), "case {case}\n{text}\n---\n{other}")
            }
            (a, b) => panic!("case {case}: verdicts differ: {a:?} vs {b:?}\n{text}\n---\n{other}"),
        }
    }
    assert!(compared >= TOML_CASES / 10, "only {compared} rewritten files compared");
}
