//! The built-in examples' geometry against the default arm, computed here
//! independently of the core: the forward kinematics of the problem format's
//! joint convention, r = sum_j l_j (sin Q_j cos q0, sin Q_j sin q0, cos Q_j)
//! with Q_j = q_1 + ... + q_j, and the path formulas of the format.
//!
//! Checks: `ik_seed` puts the tip exactly on the path's start point; the seed
//! is on the elbow-up branch (0 < q2 < pi) the files' comments name; along
//! the whole path the tip stays off the base axis and away from the stretched
//! (D = l1 + l2) and folded (D = 0) singularities.

use pathdyn_cli::problem::{PathSpec, Problem, RobotSource};
use std::f64::consts::PI;
use std::path::PathBuf;

/// Smallest distance of the tip from the base axis allowed along a path, m.
const MIN_RHO: f64 = 0.09;
/// Range of the shoulder-to-tip distance allowed along a path, m (the reach is 1 m).
const D_RANGE: (f64, f64) = (0.2, 0.95);

fn fk(lengths: &[f64], q: &[f64]) -> [f64; 3] {
    let mut r = [0.0; 3];
    let mut big_q = 0.0;
    for (j, l) in lengths.iter().enumerate() {
        big_q += q[j + 1];
        r[0] += l * big_q.sin() * q[0].cos();
        r[1] += l * big_q.sin() * q[0].sin();
        r[2] += l * big_q.cos();
    }
    r
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Points of the path at `n + 1` evenly spaced parameter values, start first.
fn samples(path: &PathSpec, n: usize) -> Vec<[f64; 3]> {
    match path {
        PathSpec::Circle { circle: c, .. } => {
            let nn = c.normal;
            let x = [1.0, 0.0, 0.0];
            let dot = nn[0];
            let mut u = [x[0] - dot * nn[0], x[1] - dot * nn[1], x[2] - dot * nn[2]];
            let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            if len < 1e-12 {
                u = [0.0, 1.0, 0.0];
            } else {
                u = [u[0] / len, u[1] / len, u[2] / len];
            }
            let v = cross(nn, u);
            (0..=n)
                .map(|k| {
                    let phi = c.start_angle + 2.0 * PI * c.turns * k as f64 / n as f64;
                    let (s, co) = phi.sin_cos();
                    [0, 1, 2].map(|i| c.center[i] + c.radius * (co * u[i] + s * v[i]))
                })
                .collect()
        }
        PathSpec::Spiral { spiral: s, .. } => (0..=n)
            .map(|k| {
                let phi = 2.0 * PI * s.turns * k as f64 / n as f64;
                [
                    s.start[0] + (s.end_x - s.start[0]) * phi / (2.0 * PI * s.turns) + s.radius * phi.cos(),
                    s.start[1] + s.radius * phi.sin(),
                    s.z,
                ]
            })
            .collect(),
        other => panic!("no samples for a {} path", other.type_name()),
    }
}

#[test]
fn seeds_put_the_tip_on_the_start_point_and_paths_stay_reachable() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut checked = 0;
    for e in pathdyn_cli::examples::EXAMPLES {
        let file = root.join(e.name).join("problem.toml");
        if e.needs_ur5 {
            continue; // a joint-space path of a URDF robot: nothing Cartesian to check
        }
        let p = Problem::load(&file).unwrap_or_else(|err| panic!("{err}"));
        let RobotSource::VerticalArm { arm, .. } = &p.robot else { panic!("{}: not the vertical arm", e.name) };
        let lengths: Vec<f64> = arm.links.iter().map(|l| l.length).collect();
        assert_eq!(lengths, vec![0.5, 0.5], "{}: the default arm", e.name);
        let seed = p.path.ik_seed().expect("a Cartesian path");
        assert!(seed[2] > 0.0 && seed[2] < PI, "{}: seed not elbow-up: {seed:?}", e.name);
        let pts = samples(&p.path, 4000);
        let tip = fk(&lengths, seed);
        let err = (0..3).map(|i| (tip[i] - pts[0][i]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "{}: tip {tip:?} vs start {:?}", e.name, pts[0]);
        for (k, r) in pts.iter().enumerate() {
            let rho = r[0].hypot(r[1]);
            let d = (rho * rho + r[2] * r[2]).sqrt();
            assert!(rho >= MIN_RHO, "{}: sample {k} at {r:?} is {rho} m from the base axis", e.name);
            assert!(d > D_RANGE.0 && d < D_RANGE.1, "{}: sample {k} at {r:?} is {d} m from the shoulder", e.name);
        }
        checked += 1;
    }
    assert_eq!(checked, 7);
}

#[test]
fn the_example_arm_is_the_default_and_limits_are_the_seed_values() {
    use pathdyn_cli::problem::{PerJoint, TorqueLimits};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for name in ["fig09-vertical-circle", "fig10-horizontal-circle", "fig12-spiral", "fig13-six-spirals"] {
        let p = Problem::load(&root.join(name).join("problem.toml")).unwrap();
        let RobotSource::VerticalArm { arm, .. } = &p.robot else { panic!() };
        assert_eq!(arm, &pathdyn_core::robot::builtin::VerticalArm::default(), "{name}");
        assert_eq!(
            p.limits.torque,
            Some(TorqueLimits::Symmetric(PerJoint::Values(
                pathdyn_core::robot::builtin::DEFAULT_TORQUE_LIMITS.to_vec()
            ))),
            "{name}"
        );
    }
    let PathSpec::Spiral { spiral, .. } = Problem::load(&root.join("fig13-six-spirals/problem.toml")).unwrap().path
    else {
        panic!()
    };
    assert_eq!(spiral.turns, 6.0);
}
