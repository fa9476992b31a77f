//! Edge cases of issue 7 (item 3) through the `pathdyn` binary, each compared
//! with what must happen: a closed form where there is one, otherwise the exit
//! status and the parts of the message the spec asks for (file, field and
//! reason for exit 2; s, joint and limit for exit 3), and that a failed run
//! writes nothing (item 4).

mod support;

use serde_json::Value;
use std::fs;
use std::process::{Command, Output};
use support::{files_in as listing, run, stderr};

/// Write `problem` (and its side files) into a fresh folder and run `solve`
/// on it; returns the folder, the output and the result (on success).
fn solve_text(problem: &str, side: &[(&str, &str)]) -> (tempfile::TempDir, Output, Option<Value>) {
    let tmp = tempfile::tempdir().unwrap();
    for (name, text) in side {
        fs::write(tmp.path().join(name), text).unwrap();
    }
    let file = tmp.path().join("problem.toml");
    fs::write(&file, problem).unwrap();
    let out = tmp.path().join("result.json");
    let o = run(&["solve", file.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let result = o.status.success().then(|| serde_json::from_slice(&fs::read(&out).unwrap()).unwrap());
    if !o.status.success() {
        assert!(!out.exists(), "a failed run left {}", out.display());
    }
    (tmp, o, result)
}

fn no_panic(o: &Output) {
    let msg = stderr(o);
    assert!(!msg.contains("panicked") && !msg.contains("internal error"), "{msg}");
    assert_ne!(o.status.code(), Some(101), "{msg}");
}

/// Exit 3 with a message naming s (returned), the given limit and, where
/// given, the joint.
fn infeasible(o: &Output, limit: &str, joint: Option<usize>) -> f64 {
    no_panic(o);
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(3), "{msg}");
    assert!(msg.starts_with("error: "), "{msg}");
    assert!(msg.contains(limit), "message lacks `{limit}`: {msg}");
    if let Some(j) = joint {
        assert!(msg.contains(&format!("joint {j}")), "message lacks joint {j}: {msg}");
    }
    let at = msg.find("s = ").unwrap_or_else(|| panic!("message names no s: {msg}"));
    let num: String = msg[at + 4..].chars().take_while(|c| c.is_ascii_digit() || ".-+eE".contains(*c)).collect();
    num.parse().unwrap_or_else(|_| panic!("cannot read s from {msg}"))
}

/// Exit 2 with a message naming the problem file and the field.
fn invalid(o: &Output, field: &str) {
    no_panic(o);
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.starts_with("error: ") && msg.contains("problem.toml"), "{msg}");
    assert!(msg.contains(&format!("`{field}`")), "message does not name `{field}`: {msg}");
}

fn duration(r: &Value) -> f64 {
    r["duration"].as_f64().unwrap()
}

fn column(r: &Value, key: &str, j: usize) -> Vec<f64> {
    r[key].as_array().unwrap().iter().map(|row| row[j].as_f64().unwrap()).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The default arm's IK seed for a tip point (elbow-up branch, eqs. 30-31).
fn arm_seed(r: [f64; 3]) -> String {
    let rho = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let q2 = ((rho * rho + r[2] * r[2] - 0.5) / 0.5).acos();
    let q1 = rho.atan2(r[2]) - (0.5 * q2.sin()).atan2(0.5 + 0.5 * q2.cos());
    format!("[{:?}, {q1:?}, {q2:?}]", r[1].atan2(r[0]))
}

const ARM: &str = "[robot]\nbuiltin = \"vertical-arm\"\n";

/// The horizontal circle of fig10 with torque limits (feasible at rest).
fn circle(boundary: &str, extra_limits: &str) -> String {
    format!(
        "{ARM}[path]\ntype = \"circle\"\ncenter = [0.5, 0.0, 0.3]\nradius = 0.3\n\
         ik_seed = [0.0, 0.6656250923863524, 1.092801128275944]\n\
         [limits]\ntorque = [25.0, 120.0, 40.0]\n{extra_limits}\n[grid]\npoints = 300\n[boundary]\n{boundary}\n"
    )
}

// --------------------------------------------------------------- singularity

#[test]
fn a_line_through_the_stretched_arm_is_infeasible_at_the_singular_s() {
    // x = 0.8, z from 0.4 to 0.8: |r| = 1 = l1 + l2 at z = 0.6, s = 0.2.
    let p = format!(
        "{ARM}[path]\ntype = \"line\"\nfrom = [0.8, 0.0, 0.4]\nto = [0.8, 0.0, 0.8]\nik_seed = {}\n\
         [limits]\ntorque = [25.0, 120.0, 40.0]\n[grid]\npoints = 201\n",
        arm_seed([0.8, 0.0, 0.4])
    );
    let (_t, o, _) = solve_text(&p, &[]);
    let msg = stderr(&o);
    let s = infeasible(&o, "s = ", None);
    assert!((s - 0.2).abs() <= 0.0021, "s = {s}, expected the stretched point 0.2: {msg}");
    assert!(msg.contains("singular") || msg.contains("workspace") || msg.contains("reach"), "{msg}");
}

// -------------------------------------------------------------- zero length

#[test]
fn a_line_of_zero_length_is_invalid_naming_the_field() {
    let p = format!(
        "{ARM}[path]\ntype = \"line\"\nfrom = [0.8, 0.0, 0.4]\nto = [0.8, 0.0, 0.4]\nik_seed = {}\n\
         [limits]\ntorque = [25.0, 120.0, 40.0]\n[grid]\npoints = 50\n",
        arm_seed([0.8, 0.0, 0.4])
    );
    let (_t, o, _) = solve_text(&p, &[]);
    invalid(&o, "path.to");
}

// ------------------------------------------- one joint; a grid of two points

/// A pendulum: one revolute joint about y, link of mass 2 kg with its centre
/// of mass 0.3 m out and 0.01 kg m^2 about it: I = 0.01 + 2 * 0.3^2 = 0.19.
const PENDULUM: &str = r#"<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 0.3"/><mass value="2"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="4"/>
  </joint>
</robot>
"#;

fn pendulum(points: usize, limits: &str, boundary: &str, path: &str) -> (tempfile::TempDir, Output, Option<Value>) {
    let p = format!(
        "[robot]\nurdf = \"pendulum.urdf\"\ngravity = [0.0, 0.0, 0.0]\n[path]\ntype = \"joint-waypoints\"\n\
         file = \"path.csv\"\n[limits]\n{limits}\n[grid]\npoints = {points}\n[boundary]\n{boundary}\n"
    );
    solve_text(&p, &[("pendulum.urdf", PENDULUM), ("path.csv", path)])
}

#[test]
fn a_single_joint_matches_the_bang_bang_and_trapezoid_closed_forms() {
    let path = "s,swing\n0,0\n1,1\n2,2\n"; // q = s, 2 rad
    let inertia: f64 = 0.01 + 2.0 * 0.3 * 0.3;
    let (tau, v): (f64, f64) = (1.0, 1.5);
    let alpha = tau / inertia;
    // Torque only: t = 2 sqrt(theta / alpha).
    let (_t, o, r) = pendulum(2001, "torque = [1.0]", "", path);
    no_panic(&o);
    let r = r.unwrap_or_else(|| panic!("{}", stderr(&o)));
    let exact = 2.0 * (2.0 / alpha).sqrt();
    assert!((duration(&r) - exact).abs() / exact < 2e-3, "{} vs {exact}", duration(&r));
    assert!(max_abs(&column(&r, "torque", 0)) <= tau * (1.0 + 1e-6));
    // Torque and speed: the trapezoid t = theta / v + v / alpha.
    let (_t, o, r) = pendulum(2001, "torque = [1.0]\nvelocity = [1.5]", "", path);
    let r = r.unwrap_or_else(|| panic!("{}", stderr(&o)));
    let exact = 2.0 / v + v / alpha;
    assert!((duration(&r) - exact).abs() / exact < 2e-3, "{} vs {exact}", duration(&r));
    assert!(max_abs(&column(&r, "qd", 0)) <= v * (1.0 + 1e-6));
}

#[test]
fn a_grid_of_two_points_works_where_the_profile_is_linear_in_x_and_fails_cleanly_otherwise() {
    let path = "s,swing\n0,0\n2,2\n";
    // Cruising at sd = 1 from end to end: x is constant, exact on one step.
    let (_t, o, r) = pendulum(2, "torque = [1.0]\nvelocity = [1.5]", "start_speed = 1.0\nend_speed = 1.0", path);
    let r = r.unwrap_or_else(|| panic!("{}", stderr(&o)));
    assert!((duration(&r) - 2.0).abs() < 1e-9, "{}", duration(&r));
    assert_eq!(r["s"].as_array().unwrap().len(), 2);
    // From rest to rest a single step cannot move (x = 0 at both of its
    // ends, so the time is infinite): the grid is too coarse, exit 2.
    let (_t, o, _) = pendulum(2, "torque = [1.0]", "", path);
    invalid(&o, "grid.points");
    assert!(stderr(&o).contains("too coarse"), "{}", stderr(&o));
    // Three points are enough.
    let (_t, o, r) = pendulum(3, "torque = [1.0]", "", path);
    assert!(duration(&r.unwrap_or_else(|| panic!("{}", stderr(&o)))).is_finite());
}

// ------------------------------------------------------------ limit of zero

#[test]
fn a_zero_torque_limit_on_a_joint_that_needs_torque_is_infeasible() {
    // Joint 1 holds the arm against gravity.
    let p = circle("", "").replace("torque = [25.0, 120.0, 40.0]", "torque = [25.0, 0.0, 40.0]");
    let (_t, o, _) = solve_text(&p, &[]);
    let s = infeasible(&o, "torque", Some(1));
    assert!((0.0..=0.3 * std::f64::consts::TAU + 1e-9).contains(&s), "s = {s}");
}

#[test]
fn a_zero_speed_limit_stops_the_joint_it_bounds() {
    // The circle moves joint 0: it cannot be followed with |qd_0| <= 0.
    let p = circle("", "velocity = [0.0, 2.0, 2.0]");
    let (_t, o, _) = solve_text(&p, &[]);
    let _ = infeasible(&o, "velocity", Some(0));
    // A joint that does not move along the path may have a zero speed limit.
    // The lift's spin stays at 0: the same time as without the limit.
    let path = "s,lift,spin\n0,0,0\n1,0.5,0\n";
    let (_t, o, r) = lift(path, "torque = [150.0, 8.0]\nvelocity = [0.4, 0.0]");
    let stopped = duration(&r.unwrap_or_else(|| panic!("{}", stderr(&o))));
    let (_t, o, r) = lift(path, "torque = [150.0, 8.0]\nvelocity = [0.4, 5.0]");
    let free = duration(&r.unwrap_or_else(|| panic!("{}", stderr(&o))));
    assert!((stopped - free).abs() <= 1e-12 * free, "{stopped} vs {free}");
}

// ------------------------------------------------ boundary speeds above MVC

#[test]
fn a_start_or_end_speed_above_the_maximum_velocity_curve_is_infeasible_at_that_end() {
    let len = 0.3 * std::f64::consts::TAU;
    let (_t, o, _) = solve_text(&circle("start_speed = 50.0", ""), &[]);
    let s = infeasible(&o, "s = ", None);
    assert!(s.abs() < 1e-9, "start: s = {s}: {}", stderr(&o));
    let (_t, o, _) = solve_text(&circle("end_speed = 50.0", ""), &[]);
    let s = infeasible(&o, "s = ", None);
    assert!((s - len).abs() < 1e-6, "end: s = {s}: {}", stderr(&o));
    // With a speed limit as well: still at s = 0, naming a joint's limit.
    let (_t, o, _) = solve_text(&circle("start_speed = 20.0", "velocity = [0.5, 0.5, 0.5]"), &[]);
    let s = infeasible(&o, "limit of joint", None);
    assert!(s.abs() < 1e-9, "s = {s}");
}

// ------------------------------------------------------- NaN and infinity

/// A problem with every numeric field of the format present once.
fn full_problem(path: &str) -> String {
    format!(
        "[robot]\nbuiltin = \"vertical-arm\"\nbase_inertia = 0.5\ngravity = [0.0, 0.0, -9.81]\n\
         links = [ {{ length = 0.5, com = 0.25, mass = 10.0, inertia = 0.2 }}, {{ length = 0.5, com = 0.25, mass = 6.0 }} ]\n\
         {path}\n[limits]\ntorque = [25.0, 120.0, 40.0]\nvelocity = [2.0, 2.0, 3.0]\n\
         acceleration = [10.0, 10.0, 10.0]\ntool_speed = 0.5\n[grid]\npoints = 100\n\
         [boundary]\nstart_speed = 0.0\nend_speed = 0.0\n"
    )
}

const CIRCLE_PATH: &str =
    "[path]\ntype = \"circle\"\ncenter = [0.5, 0.0, 0.3]\nradius = 0.3\nnormal = [0.0, 0.0, 1.0]\n\
     start_angle_deg = 0.0\nturns = 1.0\nik_seed = [0.0, 0.6656250923863524, 1.092801128275944]";
const LINE_PATH: &str =
    "[path]\ntype = \"line\"\nfrom = [0.8, 0.0, 0.4]\nto = [0.6, 0.0, 0.4]\nik_seed = [0.0, 0.6435, 0.9273]";
const SPIRAL_PATH: &str = "[path]\ntype = \"spiral\"\nstart = [0.3, 0.0]\nend_x = 0.6\nradius = 0.15\nturns = 2.0\n\
     z = 0.15\nik_seed = [0.0, 0.6, 1.0]";

/// Replace `old` (first occurrence) on the line starting with `key`.
fn replace_on(text: &str, key: &str, old: &str, new: &str) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.starts_with(key) && l.contains(old) {
                done = true;
                l.replacen(old, new, 1)
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no line `{key}` with `{old}`");
    out.join("\n") + "\n"
}

#[test]
fn nan_or_infinity_in_any_number_is_invalid_naming_the_field() {
    let circle = full_problem(CIRCLE_PATH);
    let line = full_problem(LINE_PATH);
    let spiral = full_problem(SPIRAL_PATH);
    let minmax = replace_on(
        &circle,
        "torque =",
        "torque = [25.0, 120.0, 40.0]",
        "torque_min = [-25.0, -120.0, -40.0]\ntorque_max = [25.0, 120.0, 40.0]",
    );
    let contact = circle.clone() + "[constraint]\ntip_normals = [[0.0, 0.0, 1.0]]\n";
    #[rustfmt::skip]
    let cases: Vec<(&String, &str, &str, &str)> = vec![
        (&circle, "base_inertia", "0.5", "robot.base_inertia"),
        (&circle, "gravity", "-9.81", "robot.gravity[2]"),
        (&circle, "links", "length = 0.5", "robot.links[0].length"),
        (&circle, "links", "com = 0.25", "robot.links[0].com"),
        (&circle, "links", "mass = 10.0", "robot.links[0].mass"),
        (&circle, "links", "inertia = 0.2", "robot.links[0].inertia"),
        (&circle, "links", "mass = 6.0", "robot.links[1].mass"),
        (&circle, "center", "0.3]", "path.center[2]"),
        (&circle, "radius", "0.3", "path.radius"),
        (&circle, "normal", "1.0", "path.normal[2]"),
        (&circle, "start_angle_deg", "0.0", "path.start_angle_deg"),
        (&circle, "turns", "1.0", "path.turns"),
        (&circle, "ik_seed", "0.0", "path.ik_seed[0]"),
        (&line, "from", "0.8", "path.from[0]"),
        (&line, "to", "0.4", "path.to[2]"),
        (&spiral, "start", "0.3", "path.start[0]"),
        (&spiral, "end_x", "0.6", "path.end_x"),
        (&spiral, "radius", "0.15", "path.radius"),
        (&spiral, "turns", "2.0", "path.turns"),
        (&spiral, "z ", "0.15", "path.z"),
        (&circle, "torque", "120.0", "limits.torque[1]"),
        (&minmax, "torque_min", "-120.0", "limits.torque_min[1]"),
        (&minmax, "torque_max", "40.0", "limits.torque_max[2]"),
        (&circle, "velocity", "3.0", "limits.velocity[2]"),
        (&circle, "acceleration", "10.0", "limits.acceleration[0]"),
        (&circle, "tool_speed", "0.5", "limits.tool_speed"),
        (&circle, "start_speed", "0.0", "boundary.start_speed"),
        (&circle, "end_speed", "0.0", "boundary.end_speed"),
        (&contact, "tip_normals", "1.0", "constraint.tip_normals[0]"),
        (&circle, "points", "100", "grid.points"),
    ];
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("problem.toml");
    // The unchanged problems are valid, so each rejection is the literal's.
    for base in [&circle, &line, &spiral, &minmax, &contact] {
        fs::write(&file, base).unwrap();
        let o = run(&["validate", file.to_str().unwrap()]);
        assert!(o.status.success(), "{base}\n{}", stderr(&o));
    }
    let mut failures = Vec::new();
    for (base, key, old, field) in &cases {
        let suffix: String =
            old.chars().rev().take_while(|c| !c.is_ascii_digit()).collect::<Vec<_>>().into_iter().rev().collect();
        let new_value =
            |lit: &str| old.rsplit_once(' ').map_or(format!("{lit}{suffix}"), |(k, _)| format!("{k} {lit}{suffix}"));
        for lit in ["nan", "inf", "-inf", "+nan"] {
            let text = replace_on(base, key, old, &new_value(lit));
            fs::write(&file, &text).unwrap();
            for cmd in ["validate", "solve"] {
                let out = tmp.path().join("r.json");
                let o = if cmd == "solve" {
                    run(&["solve", file.to_str().unwrap(), "-o", out.to_str().unwrap()])
                } else {
                    run(&["validate", file.to_str().unwrap()])
                };
                let msg = stderr(&o);
                let field_named = msg.contains(&format!("`{field}")) || msg.contains(&format!("{field}`"));
                if o.status.code() != Some(2) || !field_named || !msg.contains("problem.toml") || out.exists() {
                    failures.push(format!("{field} = {lit} ({cmd}): exit {:?}: {msg}", o.status.code()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn nan_or_infinity_in_a_urdf_or_a_points_file_is_invalid_naming_the_file() {
    let path = "s,swing\n0,0\n1,1\n";
    for (old, new) in [
        ("mass value=\"2\"", "mass value=\"nan\""),
        ("xyz=\"0 0 0.3\"", "xyz=\"0 inf 0.3\""),
        ("ixx=\"0.01\"", "ixx=\"-inf\""),
    ] {
        let urdf = PENDULUM.replace(old, new);
        assert_ne!(urdf, PENDULUM);
        let p = "[robot]\nurdf = \"pendulum.urdf\"\n[path]\ntype = \"joint-waypoints\"\nfile = \"path.csv\"\n\
                 [limits]\ntorque = [5.0]\n[grid]\npoints = 50\n";
        let (_t, o, _) = solve_text(p, &[("pendulum.urdf", &urdf), ("path.csv", path)]);
        no_panic(&o);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{new}: {msg}");
        assert!(msg.contains("pendulum.urdf") || msg.contains("robot.urdf"), "{new}: {msg}");
    }
    let p = format!("{ARM}[path]\ntype = \"points\"\nfile = \"points.csv\"\nik_seed = [0.0, 0.6, 1.0]\n[limits]\ntorque = [25.0, 120.0, 40.0]\n[grid]\npoints = 50\n");
    let (_t, o, _) = solve_text(&p, &[("points.csv", "x,y,z\n0.8,0,0.4\n0.7,inf,0.4\n0.6,0,0.4\n")]);
    no_panic(&o);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("points.csv") && msg.contains("line 3"), "{msg}");
}

// ------------------------------------------------------ joint position limits

/// A lift with a spinning disc: fixed joints inside the chain, a prismatic
/// and a continuous joint.
///
/// base -fixed-> stand -lift (prismatic z)-> carriage (2 kg) -fixed-> payload
/// (3 kg, centre off the axis) -spin (continuous z)-> disc (1 kg on the axis,
/// 0.02 kg m^2 about z) -fixed-> flange (the tip). The lift carries
/// M = 6 kg; the spin turns the disc only.
const LIFT: &str = r#"<robot name="lift">
  <link name="base"/>
  <link name="stand">
    <inertial><origin xyz="0 0 0.1"/><mass value="5"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="base_to_stand" type="fixed"><parent link="base"/><child link="stand"/><origin xyz="0 0 0.2"/></joint>
  <link name="carriage">
    <inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="stand"/><child link="carriage"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="1.0" effort="200" velocity="2"/>
  </joint>
  <link name="payload">
    <inertial><origin xyz="0.05 0 0.05"/><mass value="3"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="carriage_to_payload" type="fixed">
    <parent link="carriage"/><child link="payload"/><origin xyz="0 0 0.1" rpy="0 0 0.3"/>
  </joint>
  <link name="disc">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="payload"/><child link="disc"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
  </joint>
  <link name="flange"/>
  <joint name="disc_to_flange" type="fixed"><parent link="disc"/><child link="flange"/><origin xyz="0 0 0.02"/></joint>
</robot>
"#;

fn lift(path: &str, limits: &str) -> (tempfile::TempDir, Output, Option<Value>) {
    let p = format!(
        "[robot]\nurdf = \"lift.urdf\"\n[path]\ntype = \"joint-waypoints\"\nfile = \"path.csv\"\n\
         [limits]\n{limits}\n[grid]\npoints = 2001\n"
    );
    solve_text(&p, &[("lift.urdf", LIFT), ("path.csv", path)])
}

#[test]
fn prismatic_continuous_and_fixed_joints_in_a_urdf_match_the_closed_form() {
    // q_lift = 0.5 s, q_spin = 10 s (more than a turn: the joint is
    // continuous), s in [0, 1]. tau_lift = M (0.5 sdd + g), tau_spin =
    // 0.2 sdd: the fastest motion accelerates at `up` and brakes at `dn`.
    let path = "s,lift,spin\n0,0,0\n0.5,0.25,5\n1,0.5,10\n";
    let (m, g, f, t): (f64, f64, f64, f64) = (6.0, 9.81, 150.0, 8.0);
    let up = f64::min((f - m * g) / (0.5 * m), t / 0.2);
    let dn = f64::min((f + m * g) / (0.5 * m), t / 0.2);
    let v = (2.0 / (1.0 / up + 1.0 / dn)).sqrt();
    let exact = v / up + v / dn;
    let (_t, o, r) = lift(path, "torque = [150.0, 8.0]");
    let r = r.unwrap_or_else(|| panic!("{}", stderr(&o)));
    assert!((duration(&r) - exact).abs() / exact < 2e-3, "{} vs closed form {exact}", duration(&r));
    // Gravity on the lift only: at rest (both ends) it carries M g.
    let lift_tau = column(&r, "torque", 0);
    assert!(max_abs(&lift_tau) <= f * (1.0 + 1e-6) && max_abs(&column(&r, "torque", 1)) <= t * (1.0 + 1e-6));
    let q_spin = column(&r, "q", 1);
    assert!((q_spin.last().unwrap() - 10.0).abs() < 1e-9);
    // The same with the URDF's limits ("urdf"): effort 200 N on the lift;
    // the continuous joint has no effort limit, so it gets an explicit one.
    let (_t, o, _) = lift(path, "torque = \"urdf\"");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(2), "the continuous joint has no effort: {}", stderr(&o));
}

#[test]
fn joint_waypoints_outside_the_urdf_position_limits_are_infeasible_naming_the_joint() {
    // The lift's upper limit is 1.0 m; the path goes to 1.4 m at s = 1.
    let (_t, o, _) = lift("s,lift,spin\n0,0,0\n1,0.7,1\n2,1.4,2\n", "torque = [150.0, 8.0]");
    let s = infeasible(&o, "position", Some(0));
    let msg = stderr(&o);
    // It crosses 1.0 at s = 1/0.7 = 1.4286 (the path is a line).
    assert!((1.4285..=1.44).contains(&s), "s = {s}: {msg}");
    // Below the lower limit (-0.1) likewise.
    let (_t, o, _) = lift("s,lift,spin\n0,0,0\n1,-0.5,1\n", "torque = [150.0, 8.0]");
    let s = infeasible(&o, "position", Some(0));
    assert!((0.2..=0.21).contains(&s), "s = {s}");
    // Within the limits (up to exactly the upper one) it is fine.
    let (_t, o, r) = lift("s,lift,spin\n0,0,0\n1,1.0,-20\n", "torque = [150.0, 8.0]");
    assert!(r.is_some(), "{}", stderr(&o));
}

// ----------------------------------------------------- a grid of 10^6 points

/// Peak resident memory (kB) of a child, from `/usr/bin/time -v`.
fn run_measured(args: &[&str]) -> Option<(Output, u64)> {
    let o = Command::new("/usr/bin/time").arg("-v").arg(env!("CARGO_BIN_EXE_pathdyn")).args(args).output().ok()?;
    let err = stderr(&o);
    let kb =
        err.lines().find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes): "))?.trim().parse().ok()?;
    Some((o, kb))
}

fn big_grid(points: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let urdf = tmp.path().join("lift.urdf");
    fs::write(&urdf, LIFT).unwrap();
    fs::write(tmp.path().join("path.csv"), "s,lift,spin\n0,0,0\n0.5,0.3,4\n1,0.5,10\n").unwrap();
    let file = tmp.path().join("problem.toml");
    fs::write(
        &file,
        format!(
            "[robot]\nurdf = \"lift.urdf\"\n[path]\ntype = \"joint-waypoints\"\nfile = \"path.csv\"\n\
             [limits]\ntorque = [150.0, 8.0]\nvelocity = [1.0, 20.0]\n[grid]\npoints = {points}\n\
             [solver]\nmethod = \"reachability\"\n"
        ),
    )
    .unwrap();
    let out = tmp.path().join("result.json");
    let args = ["solve", file.to_str().unwrap(), "-o", out.to_str().unwrap()];
    let t0 = std::time::Instant::now();
    let (o, kb) = match run_measured(&args) {
        Some(m) => m,
        None => (run(&args), 0),
    };
    let secs = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", stderr(&o));
    let size = fs::metadata(&out).unwrap().len();
    eprintln!("grid of {points} points: peak RSS {} MiB, {secs:.1} s, result {} MiB", kb / 1024, size >> 20);
    if kb > 0 {
        assert!(kb < 2 * 1024 * 1024, "peak RSS {kb} kB");
    }
    let r: Value = serde_json::from_slice(&fs::read(&out).unwrap()).unwrap();
    assert_eq!(r["s"].as_array().unwrap().len(), points);
    assert!(duration(&r).is_finite() && duration(&r) > 0.0);
}

#[test]
fn a_grid_of_ten_to_the_five_points_solves_in_bounded_memory() {
    big_grid(100_000);
}

#[test]
#[ignore = "10^6 grid points: 17 s but a peak RSS of about 1.8 GiB (a 364 MiB result); run alone with --ignored"]
fn a_grid_of_ten_to_the_six_points_solves_in_bounded_memory() {
    big_grid(1_000_000);
}

// ------------------------------------------------------ atomic result files

#[test]
fn a_failed_run_leaves_no_result_or_temporary_file_and_keeps_an_older_result() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    let old = b"{\"from\": \"an earlier run\"}";
    for f in ["result.json", "result.csv", "space.json", "coeffs.json", "mesh.ply"] {
        fs::write(out.join(f), old).unwrap();
    }
    let before = listing(&out);
    let infeasible_problem = circle("", "").replace("torque = [25.0, 120.0, 40.0]", "torque = [1.0, 5.0, 2.0]");
    let invalid_problem = circle("", "").replace("radius = 0.3", "radius = nan");
    let singular_problem = format!(
        "{ARM}[path]\ntype = \"line\"\nfrom = [0.8, 0.0, 0.4]\nto = [0.8, 0.0, 0.8]\nik_seed = {}\n\
         [limits]\ntorque = [25.0, 120.0, 40.0]\n[grid]\npoints = 201\n",
        arm_seed([0.8, 0.0, 0.4])
    );
    let o = |f: &str| out.join(f).to_str().unwrap().to_string();
    for (name, text, status) in
        [("infeasible", &infeasible_problem, 3), ("invalid", &invalid_problem, 2), ("singular", &singular_problem, 3)]
    {
        let file = tmp.path().join(format!("{name}.toml"));
        fs::write(&file, text).unwrap();
        let f = file.to_str().unwrap();
        let runs: Vec<Vec<String>> = vec![
            vec![
                "solve".into(),
                f.into(),
                "-o".into(),
                o("result.json"),
                "--csv".into(),
                o("result.csv"),
                "--plots".into(),
                o("plots"),
            ],
            vec!["space".into(), f.into(), "-o".into(), o("space.json"), "--mesh".into(), o("mesh.ply")],
            vec!["coefficients".into(), f.into(), "-o".into(), o("coeffs.json")],
        ];
        for args in runs {
            let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
            let r = run(&a);
            no_panic(&r);
            // `coefficients` of the infeasible problem succeeds: the torque
            // limits do not matter to it.
            let expect_fail = !(name == "infeasible" && a[0] == "coefficients");
            if expect_fail {
                assert_eq!(r.status.code(), Some(status), "{name} {}: {}", a[0], stderr(&r));
                assert_eq!(listing(&out), before, "{name} {} left files behind", a[0]);
            } else {
                assert!(r.status.success(), "{name} {}: {}", a[0], stderr(&r));
            }
        }
    }
    for f in ["result.json", "result.csv"] {
        assert_eq!(fs::read(out.join(f)).unwrap(), old, "{f} was touched");
    }
    // A run that fails while writing its second output (the CSV's folder
    // does not exist) leaves no result either.
    let good = tmp.path().join("good.toml");
    fs::write(&good, circle("", "")).unwrap();
    let missing = tmp.path().join("no-such-folder/result.csv");
    let r = run(&["solve", good.to_str().unwrap(), "-o", &o("result.json"), "--csv", missing.to_str().unwrap()]);
    no_panic(&r);
    assert!(!r.status.success());
    assert_eq!(fs::read(out.join("result.json")).unwrap(), old, "result.json was replaced by a failed run");
    assert_eq!(listing(&out), before);
    // And a successful run replaces the old result whole, leaving no
    // temporary file.
    let r = run(&["solve", good.to_str().unwrap(), "-o", &o("result.json")]);
    assert!(r.status.success(), "{}", stderr(&r));
    let v: Value = serde_json::from_slice(&fs::read(out.join("result.json")).unwrap()).unwrap();
    assert!(duration(&v) > 0.0);
    assert_eq!(listing(&out), before);
}
