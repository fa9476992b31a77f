//! Every stage of the method and the whole pipeline (issue 8), on three
//! problems at N = 100, 1000 and 10 000 grid points (the whole pipeline also
//! at 100 000):
//!
//! - `arm-circle`: the default vertical arm (3 joints) on the seed's vertical
//!   circle (examples/fig09-vertical-circle), torque limits 25/120/40 N m;
//! - `ur5`: robots/ur5.urdf on the joint waypoints of
//!   examples/ur5-joint-waypoints, torque and velocity limits from the URDF,
//!   accelerations 15/15/15/25/25/25 rad/s^2 (the URDF has none; the
//!   example's values);
//! - `panda`: robots/panda.urdf on bench/compare/data/panda_waypoints.csv,
//!   torque, velocity and acceleration limits from the URDF.
//!
//! Stages: `spline` (sampling the joint path, or the Cartesian curve),
//! `ik-closed-form` / `ik-newton` (arm only), `coefficients` (a, b, c by the
//! fused inverse-dynamics sweep), `rows` (the constraint set), `polygons+mvc`
//! and `mvc`, `reachability`, `extremals`, and `pipeline`: everything from the
//! parsed path (a `JointPath` or a `CartesianPath`) and the loaded chain to
//! the duration, solved by reachability.
//!
//! Short by default (10 samples, 1 s warm-up, 2 s measurement per
//! benchmark): `cargo bench -p pathdyn-core --bench pipeline`; one group:
//! `cargo bench -p pathdyn-core --bench pipeline -- 'pipeline/panda'`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use pathdyn_core::ik::{self, Derivatives, Task};
use pathdyn_core::path::{CartesianPath, CartesianSamples, JointPath, JointSamples};
use pathdyn_core::projection::{coefficients, Coefficients};
use pathdyn_core::robot::builtin::{VerticalArm, DEFAULT_TORQUE_LIMITS};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::Chain;
use pathdyn_core::solve::{extremals, reachability};
use pathdyn_core::space::constraints::ConstraintSet;
use pathdyn_core::space::mobility::max_velocity_curve;
use pathdyn_core::space::polygon::{Polygon, PolygonBuilder};
use pathdyn_core::space::rows::RowPlan;

/// Grid sizes of the stage benchmarks.
const SIZES: [usize; 3] = [100, 1000, 10_000];
/// The whole pipeline also runs at this size (few samples).
const LARGE: usize = 100_000;

const UR5_WAYPOINTS: &str = include_str!("../../../examples/ur5-joint-waypoints/path.csv");
const PANDA_WAYPOINTS: &str = include_str!("../../../bench/compare/data/panda_waypoints.csv");
/// Accelerations for the UR5, whose URDF has none (the example's values).
const UR5_ACCELERATION: [f64; 6] = [15.0, 15.0, 15.0, 25.0, 25.0, 25.0];

/// Symmetric limits per joint; infinite where none is given.
struct Limits {
    torque: Vec<f64>,
    velocity: Option<Vec<f64>>,
    acceleration: Option<Vec<f64>>,
}

/// How the joint path comes about.
enum Input {
    Joint(JointPath),
    Circle { path: CartesianPath, arm: VerticalArm, seed: Vec<f64> },
}

struct Problem {
    name: &'static str,
    chain: Chain,
    input: Input,
    limits: Limits,
}

fn parse_csv(text: &str) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut s = Vec::new();
    let mut q = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().expect("number in waypoint CSV")).collect();
        s.push(v[0]);
        q.push(v[1..].to_vec());
    }
    (s, q)
}

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn urdf_problem(name: &'static str, urdf: &str, base: &str, tip: &str, csv: &str, acc: Option<Vec<f64>>) -> Problem {
    let chain = load_chain(&repo(urdf), Some(base), Some(tip)).expect("URDF loads");
    let (s, q) = parse_csv(csv);
    let jp = JointPath::new(&s, &q).expect("valid waypoints");
    let lim = |f: fn(&pathdyn_core::robot::JointLimits) -> f64| chain.joints.iter().map(|j| f(&j.limits)).collect();
    let acceleration = acc.or_else(|| Some(lim(|l| l.acceleration)));
    let limits = Limits { torque: lim(|l| l.effort), velocity: Some(lim(|l| l.velocity)), acceleration };
    Problem { name, chain, input: Input::Joint(jp), limits }
}

fn problems() -> Vec<Problem> {
    let arm = VerticalArm::default();
    // examples/fig09-vertical-circle: from (0.75, 0, 0.3) downwards, elbow up.
    let circle = CartesianPath::circle([0.5, 0.0, 0.3], 0.25, [0.0, 1.0, 0.0], 0.0, 1.0).expect("valid circle");
    let seed = vec![0.0, 0.559861000924206, 1.2608578975166513];
    vec![
        Problem {
            name: "arm-circle",
            chain: arm.chain(),
            input: Input::Circle { path: circle, arm, seed },
            limits: Limits { torque: DEFAULT_TORQUE_LIMITS.to_vec(), velocity: None, acceleration: None },
        },
        urdf_problem("ur5", "robots/ur5.urdf", "base_link", "tool0", UR5_WAYPOINTS, Some(UR5_ACCELERATION.to_vec())),
        urdf_problem("panda", "robots/panda.urdf", "panda_link0", "panda_hand_tcp", PANDA_WAYPOINTS, None),
    ]
}

/// The joint path on `n` points (sampling, plus IK for the circle).
fn joint_samples(p: &Problem, n: usize) -> (JointSamples, Option<CartesianSamples>) {
    match &p.input {
        Input::Joint(jp) => (jp.sample(n).expect("points >= 2"), None),
        Input::Circle { path, arm, seed } => {
            let cart = path.sample(n).expect("points >= 2");
            (ik::vertical_arm_closed_form(arm, &cart, seed).expect("circle reachable"), Some(cart))
        }
    }
}

/// The constraint set of a problem from its coefficients, every kind of row
/// in one pass ([`RowPlan`], as `pipeline::constraint_set` builds it).
fn rows(p: &Problem, co: &Coefficients) -> ConstraintSet {
    let n = co.dof();
    let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<f64>>();
    let l = &p.limits;
    let tmin = neg(&l.torque);
    let vmin = l.velocity.as_deref().map(neg);
    let amin = l.acceleration.as_deref().map(neg);
    let mut plan = RowPlan::new(co.points());
    plan.torque(&co.a, &co.b, &co.c, &tmin, &l.torque, None, None).expect("torque rows");
    if let (Some(v), Some(vmin)) = (&l.velocity, &vmin) {
        plan.velocity(&co.joints.dq, vmin, v).expect("velocity rows");
    }
    if let (Some(a), Some(amin)) = (&l.acceleration, &amin) {
        plan.acceleration(&co.joints.dq, &co.joints.ddq, amin, a).expect("acceleration rows");
    }
    let cs = plan.build(co.s().to_vec()).expect("rows");
    debug_assert_eq!(cs.m(), n * (1 + l.velocity.is_some() as usize + l.acceleration.is_some() as usize));
    cs
}

/// Everything from the parsed path to the duration, reachability solver.
fn pipeline(p: &Problem, n: usize) -> f64 {
    let (joints, _) = joint_samples(p, n);
    let co = coefficients(&p.chain, joints);
    let cs = rows(p, &co);
    reachability::solve(&cs, 0.0, 0.0).expect("feasible problem").profile.duration()
}

fn configure(c: &mut Criterion) -> criterion::BenchmarkGroup<'_, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group("stages");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(2));
    g
}

fn stages(c: &mut Criterion) {
    let probs = problems();
    // Sanity: the two solvers agree on every problem, and the profiles are
    // sensible, before anything is timed.
    for p in &probs {
        let (joints, _) = joint_samples(p, 1000);
        let cs = rows(p, &coefficients(&p.chain, joints));
        let tr = reachability::solve(&cs, 0.0, 0.0).expect("feasible").profile.duration();
        let te = extremals::solve(&cs, 0.0, 0.0).expect("feasible").profile.duration();
        assert!(tr.is_finite() && tr > 0.0 && ((tr - te) / tr).abs() < 1e-3, "{}: {tr} vs {te}", p.name);
        eprintln!(
            "pipeline bench: {} N = 1000: {} rows per point, duration {tr:.6} s (extremals {te:.6} s)",
            p.name,
            cs.m()
        );
    }
    let mut g = configure(c);
    for p in &probs {
        for &n in &SIZES {
            let id = |stage: &str| BenchmarkId::new(format!("{stage}/{}", p.name), n);
            match &p.input {
                Input::Joint(jp) => {
                    g.bench_function(id("spline"), |b| b.iter(|| black_box(jp.sample(n).unwrap())));
                }
                Input::Circle { path, arm, seed } => {
                    g.bench_function(id("spline"), |b| b.iter(|| black_box(path.sample(n).unwrap())));
                    let cart = path.sample(n).unwrap();
                    g.bench_function(id("ik-closed-form"), |b| {
                        b.iter(|| black_box(ik::vertical_arm_closed_form(arm, &cart, seed).unwrap()))
                    });
                    g.bench_function(id("ik-newton"), |b| {
                        b.iter(|| {
                            black_box(
                                ik::solve_path(&p.chain, &cart, seed, &Task::Position, Derivatives::Analytic).unwrap(),
                            )
                        })
                    });
                }
            }
            let (joints, _) = joint_samples(p, n);
            g.bench_function(id("coefficients"), |b| {
                b.iter_batched(|| joints.clone(), |j| black_box(coefficients(&p.chain, j)), BatchSize::LargeInput)
            });
            let co = coefficients(&p.chain, joints);
            g.bench_function(id("rows"), |b| b.iter(|| black_box(rows(p, &co))));
            let cs = rows(p, &co);
            let mut builder = PolygonBuilder::new();
            let mut polys = vec![Polygon::default(); cs.points()];
            let mut xmax = vec![0.0; cs.points()];
            g.bench_function(id("polygons+mvc"), |b| {
                b.iter(|| {
                    builder.build_set(&cs, &mut polys, &mut xmax).unwrap();
                    black_box(&xmax);
                })
            });
            let mut mvc = Vec::with_capacity(cs.points());
            g.bench_function(id("mvc"), |b| {
                b.iter(|| {
                    max_velocity_curve(&cs, &mut builder, &mut mvc).unwrap();
                    black_box(&mvc);
                })
            });
            g.bench_function(id("reachability"), |b| b.iter(|| black_box(reachability::solve(&cs, 0.0, 0.0).unwrap())));
            g.bench_function(id("extremals"), |b| b.iter(|| black_box(extremals::solve(&cs, 0.0, 0.0).unwrap())));
            g.bench_function(id("pipeline"), |b| b.iter(|| black_box(pipeline(p, n))));
        }
        g.bench_function(BenchmarkId::new(format!("pipeline/{}", p.name), LARGE), |b| {
            b.iter(|| black_box(pipeline(p, LARGE)))
        });
    }
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
