//! Bounded, deterministic fuzzing of the URDF reader (issue 7, item 1):
//! `robot::urdf::chain_from_urdf_str` on random URDF trees (random joint
//! types, missing attributes, loops, dangling links, bad inertias, bad
//! numbers, random `base`/`tip`) and on byte-level mutations of them.
//!
//! Properties: no call panics; every rejection names the source, an element
//! and a reason; every accepted chain has one body per joint and only finite
//! numbers (masses >= 0). Against the generator's own knowledge: a clean
//! serial chain is accepted with exactly its movable joints, in order from
//! the root, and a link with two parents (a loop) is rejected.
//!
//! proptest runs with a fixed seed and no failure persistence, so CI sees
//! the same cases every time; the case counts are explicit. The libFuzzer
//! version lives in `fuzz/` (target `urdf`).

use pathdyn_core::robot::urdf::{chain_from_urdf_str, UrdfError};
use pathdyn_core::robot::Chain;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use std::fmt::Write as _;

const SOURCE: &str = "fuzzed.urdf";

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x7572_6466_7a7a),
        max_shrink_iters: 2000,
        ..Config::default()
    }
}

// --------------------------------------------------------------- generator --

/// A number as an attribute text: ordinary, or one a reader must refuse
/// (NaN, inf, negative, zero, huge); with `bad`, also text that is no number
/// at all. A third of the cases are `bad` (syntax damage stops at the XML
/// reader; the rest reaches the loader's own checks).
fn num(bad: bool) -> BoxedStrategy<String> {
    let semantic = prop_oneof![
        12 => (-3.0f64..3.0).prop_map(|v| format!("{v}")),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => Just("-inf".to_string()),
        1 => Just("-1".to_string()),
        1 => Just("0".to_string()),
        1 => Just("1e400".to_string()),
        1 => Just("1e-320".to_string()),
    ];
    if bad {
        prop_oneof![8 => semantic, 1 => Just("abc".to_string()), 1 => Just(String::new())].boxed()
    } else {
        semantic.boxed()
    }
}

/// A vector attribute (`xyz`, `rpy`): three numbers; with `bad`, sometimes not.
fn vec3(bad: bool) -> BoxedStrategy<String> {
    let three = (num(bad), num(bad), num(bad)).prop_map(|(a, b, c)| format!("{a} {b} {c}"));
    if bad {
        prop_oneof![6 => three, 1 => Just("0 0 0".to_string()), 1 => Just("1 2".to_string()), 1 => Just("1 2 3 4".to_string())]
            .boxed()
    } else {
        prop_oneof![8 => three, 1 => Just("0 0 0".to_string())].boxed()
    }
}

#[derive(Clone, Debug)]
struct GenInertial {
    origin: Option<String>,
    mass: Option<String>,
    /// ixx ixy ixz iyy iyz izz; `None` drops that attribute.
    inertia: Option<Vec<Option<String>>>,
}

fn inertial(bad: bool) -> impl Strategy<Value = Option<GenInertial>> {
    let six = prop::collection::vec(prop::option::weighted(if bad { 0.9 } else { 0.999 }, num(bad)), 6);
    prop::option::weighted(
        0.8,
        (prop::option::of(vec3(bad)), prop::option::weighted(0.9, num(bad)), prop::option::weighted(0.9, six))
            .prop_map(|(origin, mass, inertia)| GenInertial { origin, mass, inertia }),
    )
}

#[derive(Clone, Debug)]
struct GenJoint {
    name: String,
    kind: Option<&'static str>,
    parent: Option<usize>,
    child: Option<usize>,
    origin: Option<(Option<String>, Option<String>)>,
    axis: Option<String>,
    /// lower upper effort velocity acceleration
    limit: Option<Vec<Option<String>>>,
    dynamics: Option<(Option<String>, Option<String>)>,
}

#[derive(Clone, Debug)]
struct GenUrdf {
    links: Vec<(String, Option<GenInertial>)>,
    joints: Vec<GenJoint>,
    base: Option<String>,
    tip: Option<String>,
}

const KINDS: &[&str] = &["revolute", "continuous", "prismatic", "fixed", "floating", "planar"];
/// Joint types no URDF has.
const BAD_KINDS: &[&str] = &["hinge", "", "Revolute"];

/// A random tree over `n` links, then random damage: extra joints (loops,
/// self-loops, dangling links), missing attributes, odd names.
fn urdf() -> impl Strategy<Value = GenUrdf> {
    (1usize..7, prop::bool::weighted(0.3)).prop_flat_map(|(n, bad)| {
        let links = prop::collection::vec(inertial(bad), n);
        let parents: Vec<BoxedStrategy<usize>> = (1..n).map(|i| (0..i).boxed()).collect();
        let joint = move |_| {
            (
                prop::option::weighted(
                    if bad { 0.9 } else { 0.999 },
                    if bad {
                        prop::sample::select([KINDS, BAD_KINDS].concat()).boxed()
                    } else {
                        prop::sample::select(KINDS).boxed()
                    },
                ),
                prop::option::of((prop::option::of(vec3(bad)), prop::option::of(vec3(bad)))),
                prop::option::weighted(0.8, vec3(bad)),
                // A missing effort or velocity is damage urdf-rs itself refuses.
                prop::option::weighted(
                    0.9,
                    prop::collection::vec(prop::option::weighted(if bad { 0.85 } else { 0.97 }, num(bad)), 5),
                ),
                prop::option::weighted(0.2, (prop::option::of(num(bad)), prop::option::of(num(bad)))),
            )
        };
        let joints = prop::collection::vec(joint(0), n.saturating_sub(1));
        let extra = prop::collection::vec((0..n + 1, 0..n + 1, joint(0)), 0..2);
        let names = prop::collection::vec(prop::sample::select(&["", "l0", "j0", "x y", "<", "&amp;"][..]), 2);
        (
            links,
            parents,
            joints,
            extra,
            prop::option::weighted(0.3, 0..n + 1),
            prop::option::weighted(0.3, 0..n + 1),
            names,
            any::<u8>(),
        )
            .prop_map(move |(links, parents, joints, extra, base, tip, odd, damage)| {
                let link_name = |i: usize| if i < n { format!("l{i}") } else { "nowhere".to_string() };
                let mut gen = GenUrdf {
                    links: links.into_iter().enumerate().map(|(i, l)| (link_name(i), l)).collect(),
                    joints: Vec::new(),
                    base: base.map(link_name),
                    tip: tip.map(link_name),
                };
                let make = |name: String, parent, child, (kind, origin, axis, limit, dynamics)| GenJoint {
                    name,
                    kind,
                    parent: Some(parent),
                    child: Some(child),
                    origin,
                    axis,
                    limit,
                    dynamics,
                };
                for (i, (p, j)) in parents.into_iter().zip(joints).enumerate() {
                    gen.joints.push(make(format!("j{}", i + 1), p, i + 1, j));
                }
                for (k, (p, c, j)) in extra.into_iter().enumerate() {
                    gen.joints.push(make(format!("extra{k}"), p, c, j));
                }
                // Damage driven by one byte: drop a parent/child, odd names.
                if damage & 0x07 == 1 && !gen.joints.is_empty() {
                    let k = damage as usize % gen.joints.len();
                    gen.joints[k].parent = None;
                }
                if damage & 0x07 == 2 && !gen.joints.is_empty() {
                    let k = damage as usize % gen.joints.len();
                    gen.joints[k].child = None;
                }
                if damage & 0x0f == 3 {
                    gen.links[0].0 = odd[0].to_string();
                }
                if damage & 0x0f == 4 && !gen.joints.is_empty() {
                    gen.joints[0].name = odd[1].to_string();
                }
                gen
            })
    })
}

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;")
}

fn render(g: &GenUrdf) -> String {
    let mut x = String::from("<?xml version=\"1.0\"?>\n<robot name=\"fuzzed\">\n");
    for (name, inertial) in &g.links {
        write!(x, "  <link name=\"{}\">", xml_attr(name)).unwrap();
        if let Some(i) = inertial {
            x.push_str("<inertial>");
            if let Some(o) = &i.origin {
                write!(x, "<origin xyz=\"{o}\"/>").unwrap();
            }
            if let Some(m) = &i.mass {
                write!(x, "<mass value=\"{m}\"/>").unwrap();
            }
            if let Some(six) = &i.inertia {
                x.push_str("<inertia");
                for (k, v) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().zip(six) {
                    if let Some(v) = v {
                        write!(x, " {k}=\"{v}\"").unwrap();
                    }
                }
                x.push_str("/>");
            }
            x.push_str("</inertial>");
        }
        x.push_str("</link>\n");
    }
    let link = |i: usize| g.links.get(i).map_or("nowhere".to_string(), |l| xml_attr(&l.0));
    for j in &g.joints {
        write!(x, "  <joint name=\"{}\"", xml_attr(&j.name)).unwrap();
        if let Some(k) = j.kind {
            write!(x, " type=\"{k}\"").unwrap();
        }
        x.push('>');
        if let Some(p) = j.parent {
            write!(x, "<parent link=\"{}\"/>", link(p)).unwrap();
        }
        if let Some(c) = j.child {
            write!(x, "<child link=\"{}\"/>", link(c)).unwrap();
        }
        if let Some((xyz, rpy)) = &j.origin {
            x.push_str("<origin");
            if let Some(v) = xyz {
                write!(x, " xyz=\"{v}\"").unwrap();
            }
            if let Some(v) = rpy {
                write!(x, " rpy=\"{v}\"").unwrap();
            }
            x.push_str("/>");
        }
        if let Some(a) = &j.axis {
            write!(x, "<axis xyz=\"{a}\"/>").unwrap();
        }
        if let Some(l) = &j.limit {
            x.push_str("<limit");
            for (k, v) in ["lower", "upper", "effort", "velocity", "acceleration"].iter().zip(l) {
                if let Some(v) = v {
                    write!(x, " {k}=\"{v}\"").unwrap();
                }
            }
            x.push_str("/>");
        }
        if let Some((d, f)) = &j.dynamics {
            x.push_str("<dynamics");
            if let Some(d) = d {
                write!(x, " damping=\"{d}\"").unwrap();
            }
            if let Some(f) = f {
                write!(x, " friction=\"{f}\"").unwrap();
            }
            x.push_str("/>");
        }
        x.push_str("</joint>\n");
    }
    x.push_str("</robot>\n");
    x
}

/// A clean serial chain: links `l0..l{n-1}`, joint `j{i}` from `l{i-1}` to
/// `l{i}`, each movable or fixed, all numbers ordinary. Returns the text and
/// the names of the movable joints from the root.
fn clean_chain() -> impl Strategy<Value = (String, Vec<String>)> {
    let kind = prop::sample::select(&["revolute", "continuous", "prismatic", "fixed"][..]);
    let pos = || 0.1f64..2.0;
    let joint = (
        kind,
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
    );
    let link = (pos(), prop::array::uniform3(-0.5f64..0.5), prop::array::uniform3(0.01f64..1.0));
    (prop::collection::vec(joint, 1..7), prop::collection::vec(link, 7)).prop_filter_map(
        "a chain needs a movable joint",
        |(joints, links)| {
            let mut x = String::from("<robot name=\"clean\">\n");
            for (i, (m, c, d)) in links.iter().take(joints.len() + 1).enumerate() {
                // A diagonal inertia (positive principal moments) about the COM.
                writeln!(
                    x,
                    "<link name=\"l{i}\"><inertial><origin xyz=\"{} {} {}\"/><mass value=\"{m}\"/>\
                     <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial></link>",
                    c[0],
                    c[1],
                    c[2],
                    d[0] + d[1],
                    d[1] + d[2],
                    d[0] + d[2]
                )
                .unwrap();
            }
            let mut movable = Vec::new();
            for (i, (kind, xyz, rpy, axis)) in joints.iter().enumerate() {
                let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                let axis = if norm < 0.1 { [0.0, 0.0, 1.0] } else { *axis };
                writeln!(
                    x,
                    "<joint name=\"j{}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
                     <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
                     <limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"3\"/></joint>",
                    i + 1,
                    i + 1,
                    xyz[0],
                    xyz[1],
                    xyz[2],
                    rpy[0],
                    rpy[1],
                    rpy[2],
                    axis[0],
                    axis[1],
                    axis[2]
                )
                .unwrap();
                if *kind != "fixed" {
                    movable.push(format!("j{}", i + 1));
                }
            }
            x.push_str("</robot>\n");
            (!movable.is_empty()).then_some((x, movable))
        },
    )
}

/// One to four byte edits: replace, insert, delete, or insert an XML token.
fn mutations() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), 0u8..4, any::<u8>()), 1..5)
}

const TOKENS: &[&str] = &["<", ">", "/>", "\"", "</link>", "<link name=\"l0\"/>", "nan", "-", "&", "\u{0}", "é"];

fn mutate(text: &str, edits: &[(usize, u8, u8)]) -> String {
    let mut b = text.as_bytes().to_vec();
    for &(at, kind, byte) in edits {
        let i = at % (b.len() + 1);
        match kind {
            0 if i < b.len() => b[i] = byte,
            1 => b.insert(i, byte),
            2 if i < b.len() => {
                let n = (byte as usize % 16 + 1).min(b.len() - i);
                b.drain(i..i + n);
            }
            _ => {
                let t = TOKENS[byte as usize % TOKENS.len()].as_bytes();
                b.splice(i..i, t.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

// -------------------------------------------------------------- properties --

fn check_error(e: &UrdfError, xml: &str) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(msg.contains(SOURCE), "the message does not name the source: {msg}\n{xml}");
    prop_assert_eq!(&e.file, SOURCE);
    prop_assert!(!e.element.trim().is_empty(), "no element named: {msg}\n{xml}");
    prop_assert!(!e.reason.trim().is_empty(), "no reason: {msg}\n{xml}");
    Ok(())
}

fn check_chain(c: &Chain, xml: &str) -> Result<(), TestCaseError> {
    prop_assert_eq!(c.joints.len(), c.bodies.len(), "{}", xml);
    prop_assert_eq!(c.dof(), c.joints.len());
    for (j, b) in c.joints.iter().zip(&c.bodies) {
        prop_assert!(j.axis.iter().all(|v| v.is_finite()), "axis of {}: {:?}\n{}", j.name, j.axis, xml);
        prop_assert!(((j.axis.norm()) - 1.0).abs() < 1e-9, "axis of {} not unit\n{}", j.name, xml);
        prop_assert!(j.origin.translation.vector.iter().all(|v| v.is_finite()), "origin of {}\n{}", j.name, xml);
        prop_assert!(j.origin.rotation.coords.iter().all(|v| v.is_finite()), "rotation of {}\n{}", j.name, xml);
        prop_assert!(b.mass.is_finite() && b.mass >= 0.0, "mass behind {}: {}\n{}", j.name, b.mass, xml);
        prop_assert!(b.com.iter().all(|v| v.is_finite()), "com behind {}\n{}", j.name, xml);
        prop_assert!(b.inertia_com.iter().all(|v| v.is_finite()), "inertia behind {}\n{}", j.name, xml);
        prop_assert!(!j.limits.velocity.is_nan() && !j.limits.effort.is_nan(), "NaN limit of {}\n{}", j.name, xml);
    }
    prop_assert!(c.tip.translation.vector.iter().all(|v| v.is_finite()), "tip\n{}", xml);
    Ok(())
}

fn run(xml: &str, base: Option<&str>, tip: Option<&str>) -> Result<Option<Chain>, TestCaseError> {
    let t0 = std::time::Instant::now();
    let r = chain_from_urdf_str(xml, SOURCE, base, tip);
    prop_assert!(t0.elapsed().as_secs_f64() < 2.0, "took {:?}\n{}", t0.elapsed(), xml);
    match r {
        Ok(c) => {
            check_chain(&c, xml)?;
            Ok(Some(c))
        }
        Err(e) => {
            check_error(&e, xml)?;
            Ok(None)
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn random_urdf_trees_give_a_finite_chain_or_an_error_naming_source_element_reason(g in urdf()) {
        let xml = render(&g);
        if let Some(c) = run(&xml, g.base.as_deref(), g.tip.as_deref())? {
            let movable = g.joints.iter().filter(|j| j.kind.is_some_and(|k| k != "fixed")).count();
            prop_assert!(c.dof() <= movable, "{} joints from {} movable ones\n{}", c.dof(), movable, xml);
        }
        // A link with two parents is no tree: whatever base and tip, refuse it.
        let mut parents = vec![0usize; g.links.len() + 1];
        for j in &g.joints {
            if let (Some(_), Some(c)) = (j.parent, j.child) {
                parents[c.min(g.links.len())] += 1;
            }
        }
        if parents[..g.links.len()].iter().any(|&p| p > 1) {
            prop_assert!(chain_from_urdf_str(&xml, SOURCE, None, None).is_err(), "a loop was accepted\n{}", xml);
        }
    }

    #[test]
    fn clean_serial_chains_are_read_with_their_movable_joints_in_order((xml, movable) in clean_chain()) {
        let c = chain_from_urdf_str(&xml, SOURCE, None, None)
            .map_err(|e| TestCaseError::fail(format!("a clean chain was rejected: {e}\n{xml}")))?;
        check_chain(&c, &xml)?;
        let names: Vec<&str> = c.joint_names();
        prop_assert_eq!(names, movable.iter().map(String::as_str).collect::<Vec<_>>(), "{}", xml);
        // Naming the ends explicitly changes nothing.
        let n = movable.len();
        let last = xml.matches("<link ").count() - 1;
        let again = chain_from_urdf_str(&xml, SOURCE, Some("l0"), Some(&format!("l{last}")))
            .map_err(|e| TestCaseError::fail(format!("explicit base/tip rejected: {e}\n{xml}")))?;
        prop_assert_eq!(again.dof(), n);
        // A tip that is no link is refused with a reason.
        let e = chain_from_urdf_str(&xml, SOURCE, None, Some("no_such_link"));
        prop_assert!(e.is_err(), "an unknown tip was accepted\n{}", xml);
        check_error(&e.unwrap_err(), &xml)?;
    }

    #[test]
    fn the_clean_generator_writes_urdf_that_urdf_rs_reads((xml, movable) in clean_chain()) {
        // Checks the generator, not the loader: the clean chains are valid
        // URDF to an independent reader, with the joints that were written.
        let robot = urdf_rs::read_from_string(&xml)
            .map_err(|e| TestCaseError::fail(format!("urdf-rs rejects a clean chain: {e}\n{xml}")))?;
        let fixed = robot.joints.iter().filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed)).count();
        prop_assert_eq!(robot.joints.len() - fixed, movable.len());
        prop_assert_eq!(robot.links.len(), robot.joints.len() + 1);
    }

    #[test]
    fn mutated_urdf_text_never_panics((xml, _) in clean_chain(), edits in mutations(), g in urdf()) {
        run(&mutate(&xml, &edits), None, None)?;
        run(&mutate(&render(&g), &edits), g.base.as_deref(), g.tip.as_deref())?;
    }
}

#[test]
fn seed_and_robot_urdfs_and_their_mutations_never_panic() {
    // The fuzz target's seeds, and the repository's robots/*.urdf once they
    // exist, each as is and with 100 random byte edits (fixed seed).
    use proptest::strategy::ValueTree;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    for dir in ["fuzz/seeds/urdf", "robots"] {
        if let Ok(entries) = std::fs::read_dir(root.join(dir)) {
            files.extend(entries.map(|e| e.unwrap().path()));
        }
    }
    files.retain(|p| p.is_file() && p.extension().is_some_and(|x| x == "urdf" || x == "bin"));
    files.sort();
    assert!(files.len() >= 5, "only {} seed URDFs", files.len());
    let mut runner = proptest::test_runner::TestRunner::new(config(256));
    let edits = mutations();
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let mut parts = text.splitn(3, '\0');
        let xml = parts.next().unwrap();
        let (base, tip) = (parts.next().filter(|s| !s.is_empty()), parts.next().filter(|s| !s.is_empty()));
        let r = run(xml, base, tip);
        assert!(r.is_ok(), "{}: {r:?}", path.display());
        for _ in 0..100 {
            let e = edits.new_tree(&mut runner).unwrap().current();
            let m = mutate(xml, &e);
            let r = run(&m, base, tip);
            assert!(r.is_ok(), "{} mutated by {e:?}: {r:?}", path.display());
        }
    }
}

#[test]
fn the_random_generator_reaches_past_the_xml_reader() {
    // Checks the generator: a fair share of the random trees are URDF that
    // an independent reader (urdf-rs) takes, so the loader's own checks are
    // reached, and a fair share are not.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::new(config(256));
    let strategy = urdf();
    let cases = 300;
    let read = (0..cases)
        .filter(|_| urdf_rs::read_from_string(&render(&strategy.new_tree(&mut runner).unwrap().current())).is_ok())
        .count();
    eprintln!("urdf-rs reads {read} of {cases} generated trees");
    assert!(read >= cases / 10 && read <= cases * 9 / 10, "urdf-rs reads {read} of {cases} generated trees");
}
