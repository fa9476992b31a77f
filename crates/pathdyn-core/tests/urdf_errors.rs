//! Every way a URDF can fail to give a chain has a message that names the
//! file, the element and the reason.

use pathdyn_core::robot::urdf::{chain_from_urdf_str, load_chain, UrdfError};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf").join(name)
}

/// A link with a proper inertia.
fn link(name: &str) -> String {
    format!(
        "<link name=\"{name}\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\"1\"/>\
         <inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
         <origin xyz=\"0 0 0.2\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"5\" velocity=\"2\"/></joint>\n"
    )
}

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{body}</robot>\n")
}

/// base - a - b, revolute joints.
fn two_joints() -> String {
    robot(
        &(link("base")
            + &link("a")
            + &link("b")
            + &joint("ja", "revolute", "base", "a")
            + &joint("jb", "revolute", "a", "b")),
    )
}

fn fails(xml: &str, base: Option<&str>, tip: Option<&str>) -> UrdfError {
    match chain_from_urdf_str(xml, "test.urdf", base, tip) {
        Ok(c) => panic!("expected an error, got a chain of {} joints", c.dof()),
        Err(e) => e,
    }
}

/// The message names the file, contains `element` in the element and
/// `reason` in the reason.
fn assert_names(e: &UrdfError, element: &str, reason: &str) {
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{}: ", e.file)), "{msg}");
    assert!(e.element.contains(element), "element {:?} should name {element:?} ({msg})", e.element);
    assert!(e.reason.contains(reason), "reason {:?} should say {reason:?} ({msg})", e.reason);
}

#[test]
fn the_sound_file_loads() {
    let c = chain_from_urdf_str(&two_joints(), "test.urdf", None, None).unwrap();
    assert_eq!(c.joint_names(), ["ja", "jb"]);
}

#[test]
fn missing_file() {
    let e = load_chain(&data("no_such_file.urdf"), None, None).unwrap_err();
    assert!(e.file.ends_with("no_such_file.urdf"));
    assert_names(&e, "file", "cannot read");
}

#[test]
fn a_file_names_itself() {
    let e = load_chain(&data("two_link.urdf"), None, Some("l9")).unwrap_err();
    assert!(e.file.ends_with("two_link.urdf"), "{e}");
    assert_names(&e, "link \"l9\"", "tip");
}

#[test]
fn malformed_xml() {
    let xml = "<robot name=\"t\">\n  <link name=\"a\">\n</robot>\n";
    let e = fails(xml, None, None);
    assert_names(&e, "XML (line 3)", "malformed XML");
    let e = fails("<robot name=\"t\"><link name=\"a/></robot>", None, None);
    assert_names(&e, "XML", "malformed XML");
}

#[test]
fn unknown_base_and_tip() {
    let e = fails(&two_joints(), Some("nowhere"), None);
    assert_names(&e, "link \"nowhere\"", "base");
    let e = fails(&two_joints(), None, Some("nothing"));
    assert_names(&e, "link \"nothing\"", "tip");
}

#[test]
fn no_path_from_base_to_tip() {
    // tip above the base
    let e = fails(&two_joints(), Some("b"), Some("a"));
    assert_names(&e, "link \"a\"", "not below the base link \"b\"");
    // tip on a side branch
    let xml = robot(
        &(link("base")
            + &link("a")
            + &link("b")
            + &link("c")
            + &joint("ja", "revolute", "base", "a")
            + &joint("jb", "revolute", "a", "b")
            + &joint("jc", "revolute", "base", "c")),
    );
    let e = fails(&xml, Some("a"), Some("c"));
    assert_names(&e, "link \"c\"", "no path");
    // base and tip the same link
    let e = fails(&two_joints(), Some("a"), Some("a"));
    assert_names(&e, "link \"a\"", "no joints");
}

#[test]
fn several_leaves_and_no_tip() {
    let xml = robot(
        &(link("base")
            + &link("a")
            + &link("b")
            + &link("c")
            + &joint("ja", "revolute", "base", "a")
            + &joint("jb", "revolute", "a", "b")
            + &joint("jc", "fixed", "a", "c")),
    );
    let e = fails(&xml, None, None);
    assert_names(&e, "robot", "several leaf links below \"base\" (b, c): name the tip");
    // naming the tip resolves it; c then hangs from a and is merged into it
    let chain = chain_from_urdf_str(&xml, "test.urdf", None, Some("b")).unwrap();
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.bodies[0].mass, 2.0);
}

#[test]
fn a_link_with_two_parents_is_a_loop() {
    let xml = robot(
        &(link("base")
            + &link("a")
            + &link("b")
            + &joint("ja", "revolute", "base", "a")
            + &joint("jb", "revolute", "a", "b")
            + &joint("jloop", "revolute", "base", "b")),
    );
    let e = fails(&xml, None, Some("b"));
    assert_names(&e, "link \"b\"", "two parent joints, \"jb\" and \"jloop\": a kinematic loop");
}

#[test]
fn a_cycle_without_root_is_a_loop() {
    let xml =
        robot(&(link("a") + &link("b") + &joint("j1", "revolute", "a", "b") + &joint("j2", "revolute", "b", "a")));
    let e = fails(&xml, Some("a"), Some("b"));
    assert_names(&e, "link", "kinematic loop");
}

#[test]
fn mimic_floating_planar_on_the_chain() {
    let mimic =
        two_joints().replace("<parent link=\"a\"/>", "<parent link=\"a\"/><mimic joint=\"ja\" multiplier=\"2\"/>");
    let e = fails(&mimic, None, None);
    assert_names(&e, "joint \"jb\"", "mimic joint (follows \"ja\")");
    for kind in ["floating", "planar"] {
        let xml = two_joints().replacen("type=\"revolute\"", &format!("type=\"{kind}\""), 1);
        let e = fails(&xml, None, None);
        assert_names(&e, "joint \"ja\"", &format!("of type {kind} on the chain"));
    }
    // off the chain they are locked and harmless
    let xml = robot(
        &(link("base")
            + &link("a")
            + &link("b")
            + &link("c")
            + &joint("ja", "revolute", "base", "a")
            + &joint("jb", "revolute", "a", "b")
            + &joint("jc", "floating", "a", "c")),
    );
    assert_eq!(chain_from_urdf_str(&xml, "t", None, Some("b")).unwrap().dof(), 2);
}

fn with_inertia(m: &str, ixx: &str, iyy: &str, izz: &str, ixy: &str) -> String {
    two_joints().replacen(
        "<mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\"",
        &format!("<mass value=\"{m}\"/><inertia ixx=\"{ixx}\" iyy=\"{iyy}\" izz=\"{izz}\" ixy=\"{ixy}\""),
        2, // the base link's and link a's: a is on the chain
    )
}

#[test]
fn physically_impossible_inertias() {
    let e = fails(&with_inertia("-1", "0.01", "0.01", "0.01", "0"), None, None);
    assert_names(&e, "link \"a\"", "negative");
    let e = fails(&with_inertia("1", "0.01", "0.01", "0.01", "0.02"), None, None);
    assert_names(&e, "link \"a\"", "not positive semi-definite");
    let e = fails(&with_inertia("1", "0.01", "0.01", "0.03", "0"), None, None);
    assert_names(&e, "link \"a\"", "triangle inequality");
    // on the edge, within the named slack: a thin rod or a flat plate is fine
    let plate = 0.01 + 0.01 * (1.0 + 0.1 * pathdyn_core::tol::INERTIA_REL);
    let xml = with_inertia("1", "0.01", "0.01", &format!("{plate:e}"), "0");
    assert!(chain_from_urdf_str(&xml, "t", None, None).is_ok());
    let xml = with_inertia("1", "0.01", "0.01", "0", "0");
    assert!(chain_from_urdf_str(&xml, "t", None, None).is_ok());
    // the bad inertia of the fixed base's link does not matter: it is not used
    let xml = two_joints().replacen("<mass value=\"1\"/>", "<mass value=\"-1\"/>", 1);
    assert!(chain_from_urdf_str(&xml, "t", None, None).is_ok());
}

#[test]
fn non_finite_numbers() {
    let xml = two_joints().replacen("<origin xyz=\"0 0 0.2\"/>", "<origin xyz=\"0 nan 0.2\"/>", 1);
    let e = fails(&xml, None, None);
    assert_names(&e, "joint \"ja\"", "<origin> holds a non-finite number");
    let jb = joint("jb", "revolute", "a", "b").replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 inf 1\"/>");
    let xml = robot(&(link("base") + &link("a") + &link("b") + &joint("ja", "revolute", "base", "a") + &jb));
    let e = fails(&xml, None, None);
    assert_names(&e, "joint \"jb\"", "<axis> holds a non-finite number");
    let xml = two_joints().replacen("<origin xyz=\"0 0 0.1\"/>", "<origin xyz=\"0 0 0.1\" rpy=\"0 -inf 0\"/>", 2);
    let e = fails(&xml, None, None);
    assert_names(&e, "link \"a\"", "<inertial> <origin> holds a non-finite number");
    let e = fails(&with_inertia("1", "NaN", "0.01", "0.01", "0"), None, None);
    assert_names(&e, "link \"a\"", "non-finite");
    let e = fails(&with_inertia("inf", "0.01", "0.01", "0.01", "0"), None, None);
    assert_names(&e, "link \"a\"", "non-finite");
    let xml = two_joints().replacen("effort=\"5\"", "effort=\"nan\"", 1);
    let e = fails(&xml, None, None);
    assert_names(&e, "joint \"ja\"", "effort> is not a number");
    let xml = two_joints().replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 1\"/><dynamics damping=\"inf\"/>", 1);
    let e = fails(&xml, None, None);
    assert_names(&e, "joint \"ja\"", "damping> is not a finite number");
}

#[test]
fn bad_limits() {
    let xml = two_joints().replacen("velocity=\"2\"", "velocity=\"-2\"", 1);
    assert_names(&fails(&xml, None, None), "joint \"ja\"", "velocity=\"-2\"> is negative");
    let xml = two_joints().replacen("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"", 1);
    assert_names(&fails(&xml, None, None), "joint \"ja\"", "upper -1 below lower 1");
}

#[test]
fn limit_without_velocity_names_the_joint_and_line() {
    let xml = two_joints().replacen(" velocity=\"2\"", "", 2);
    let e = fails(&xml, None, None);
    // the first joint in the file lacking it: ja is written on line 6
    assert_names(&e, "joint \"ja\" <limit> (line 6)", "`velocity` is missing");
}

#[test]
fn unknown_link_of_a_joint() {
    let xml = robot(&(link("base") + &link("a") + &joint("ja", "revolute", "base", "ghost")));
    let e = fails(&xml, None, None);
    assert_names(&e, "joint \"ja\"", "child link \"ghost\" is not defined");
}

#[test]
fn several_roots_without_base() {
    let xml = robot(&(link("base") + &link("a") + &link("lonely") + &joint("ja", "revolute", "base", "a")));
    let e = fails(&xml, None, None);
    assert_names(&e, "robot", "several root links");
    assert_eq!(chain_from_urdf_str(&xml, "t", Some("base"), None).unwrap().dof(), 1);
}

#[test]
fn numbers_that_are_not_numbers() {
    let file = std::fs::read_to_string(data("two_link.urdf")).unwrap();
    // urdf-rs fails without saying where: the loader finds the attribute
    let e = fails(&file.replace("<mass value=\"2\"/>", "<mass value=\"abc\"/>"), None, None);
    assert_names(&e, "link \"l1\" <mass> (line 6)", "`value=\"abc\"` is not a number");
    // urdf-rs would silently read three of these four tokens
    let e = fails(&file.replace("xyz=\"0 0 0.3\"", "xyz=\"0 0 zz 0.3\""), None, None);
    assert_names(&e, "joint \"j2\" <origin> (line 21)", "is not 3 numbers");
}

#[test]
fn missing_elements_and_unknown_joint_types() {
    let file = std::fs::read_to_string(data("two_link.urdf")).unwrap();
    let xml = file.replace("<inertia ixx=\"0.01\" iyy=\"0.02\" izz=\"0.03\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>", "");
    assert_names(&fails(&xml, None, None), "link \"l1\" <inertial> (line 6)", "`inertia` is missing");
    let xml = file.replace("type=\"revolute\"", "type=\"screw\"");
    assert_names(&fails(&xml, None, None), "joint \"j1\" (line 13)", "unknown variant `screw`");
}

#[test]
fn urdf_1_2_limit_errors_of_urdf_rs_name_the_joint() {
    let file = std::fs::read_to_string(data("two_link.urdf")).unwrap();
    let xml = file
        .replace("<robot name=\"two_link\">", "<robot name=\"two_link\" version=\"1.2\">")
        .replace("effort=\"12\"", "effort=\"-12\"");
    assert_names(&fails(&xml, None, None), "joint \"j2\" (line 19)", "effort value (-12) is negative");
}

#[test]
fn two_link_file_values() {
    // the values that do load: limits, dynamics, axis normalised, continuous unbounded
    let c = load_chain(&data("two_link.urdf"), None, None).unwrap();
    let (j1, j2) = (&c.joints[0], &c.joints[1]);
    assert_eq!((j1.limits.lower, j1.limits.upper, j1.limits.effort, j1.limits.velocity), (-2.0, 2.0, 30.0, 3.0));
    assert_eq!((j1.damping, j1.friction), (0.5, 1.25));
    assert!(j1.limits.acceleration.is_infinite());
    assert_eq!((j2.limits.lower, j2.limits.upper), (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!((j2.limits.effort, j2.limits.velocity), (12.0, 4.0));
    assert_eq!(j2.axis.into_inner(), nalgebra::Vector3::y());
    assert_eq!((j2.damping, j2.friction), (0.0, 0.0));
    assert_eq!(c.tip, nalgebra::Isometry3::identity());
}
