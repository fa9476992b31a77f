//! Our chains and dynamics against Pinocchio's (reference data written by
//! scripts/gen_pinocchio_reference.py, pinocchio version in each JSON file).
//!
//! Two layers:
//! - `loader_*`: the chains our URDF loader builds, run through a small
//!   forward kinematics, geometric Jacobian, Jacobian-sum mass matrix and
//!   centre-of-mass gravity written here from scratch, must give Pinocchio's
//!   tip pose, tip Jacobian, M and g. This checks the loader (frames, merged
//!   fixed joints and side branches, inertias) independently of the library's
//!   dynamics module.
//! - `dynamics_*`: the library's own rnea, crba, gravity and Coriolis
//!   torques, tip pose and tip Jacobian against the same data.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix6xX, Translation3, UnitQuaternion, Vector3};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::dynamics::{coriolis_torques, crba, gravity_torques, rnea, Workspace};
use pathdyn_core::robot::kinematics::{tip_jacobian, tip_pose};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::{Chain, JointKind};
use serde_json::Value;
use std::path::PathBuf;

/// Relative agreement asked of every quantity: the data carries 12
/// significant digits, the algorithms differ only by rounding.
const REL: f64 = 1e-9;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

struct Reference {
    doc: Value,
}

impl Reference {
    fn load(name: &str) -> Self {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pinocchio").join(format!("{name}.json"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Self { doc: serde_json::from_str(&text).unwrap() }
    }

    /// Our chain of the robot, from the URDF the reference used.
    fn chain(&self) -> Chain {
        let s = |k: &str| self.doc[k].as_str().unwrap().to_string();
        let chain = load_chain(&repo(&s("urdf")), Some(&s("base")), Some(&s("tip"))).unwrap();
        let names: Vec<&str> =
            self.doc["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(chain.joint_names(), names, "joint order must be Pinocchio's");
        assert_eq!(chain.gravity, Vector3::from_iterator(vector(&self.doc["gravity"])));
        chain
    }

    fn states(&self) -> &[Value] {
        self.doc["states"].as_array().unwrap()
    }
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(vector).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// `|a - b|_inf <= REL |b|_inf`.
fn assert_close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    let err = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(err <= REL * scale, "{what}: error {err:.3e} relative {:.3e}\n ours {a:?}\n pin  {b:?}", err / scale);
}

fn assert_close_m(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}");
    assert_close(a.as_slice(), b.as_slice(), what);
}

// ---------------------------------------------------------------------------
// Test-local kinematics and mass properties (robot/mod.rs frame convention:
// X_world<-i = X_world<-(i-1) * origin_i * motion_i(q_i)).

fn motion(kind: JointKind, axis: &nalgebra::Unit<Vector3<f64>>, q: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute => {
            Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(axis, q))
        }
        JointKind::Prismatic => {
            Isometry3::from_parts(Translation3::from(axis.into_inner() * q), UnitQuaternion::identity())
        }
    }
}

/// World poses of the joint frames (before the motion) and of the bodies.
fn frames(chain: &Chain, q: &[f64]) -> (Vec<Isometry3<f64>>, Vec<Isometry3<f64>>) {
    let mut x = Isometry3::identity();
    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    for (j, &qi) in chain.joints.iter().zip(q) {
        let xj = x * j.origin;
        joints.push(xj);
        x = xj * motion(j.kind, &j.axis, qi);
        bodies.push(x);
    }
    (joints, bodies)
}

/// Linear (point `p`) and angular Jacobian columns of the joints up to `upto`.
fn point_jacobian(chain: &Chain, joints: &[Isometry3<f64>], p: &Vector3<f64>, upto: usize) -> DMatrix<f64> {
    let n = chain.dof();
    let mut jac = DMatrix::zeros(6, n);
    for (i, (x, joint)) in joints.iter().zip(&chain.joints).take(upto + 1).enumerate() {
        let a = x.rotation * joint.axis.into_inner();
        let (v, w) = match joint.kind {
            JointKind::Revolute => (a.cross(&(p - x.translation.vector)), a),
            JointKind::Prismatic => (a, Vector3::zeros()),
        };
        jac.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        jac.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
    }
    jac
}

/// M = sum over bodies of m Jv^T Jv + Jw^T I Jw, and g = -sum m Jv^T gravity.
fn mass_matrix_and_gravity(chain: &Chain, q: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let n = chain.dof();
    let (joints, bodies) = frames(chain, q);
    let mut m = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    for (b, (x, ine)) in bodies.iter().zip(&chain.bodies).enumerate() {
        let c = x.transform_point(&ine.com.into()).coords;
        let r = x.rotation.to_rotation_matrix();
        let iw: Matrix3<f64> = r.matrix() * ine.inertia_com * r.matrix().transpose();
        let jac = point_jacobian(chain, &joints, &c, b);
        let jv = jac.rows(0, 3);
        let jw = jac.rows(3, 3);
        m += ine.mass * jv.transpose() * jv + jw.transpose() * iw * jw;
        g -= ine.mass * jv.transpose() * chain.gravity;
    }
    (m, g)
}

fn check_loader(name: &str, chain: &Chain) {
    let reference = Reference::load(name);
    for (k, s) in reference.states().iter().enumerate() {
        let q = vector(&s["q"]);
        let (joints, bodies) = frames(chain, &q);
        let tip = bodies.last().unwrap() * chain.tip;
        assert_close(
            tip.translation.vector.as_slice(),
            &vector(&s["tip_position"]),
            &format!("{name} {k} tip position"),
        );
        let rot = matrix(&s["tip_rotation"]);
        let ours = DMatrix::from_fn(3, 3, |i, j| tip.rotation.to_rotation_matrix()[(i, j)]);
        assert_close_m(&ours, &rot, &format!("{name} {k} tip rotation"));
        let jac = point_jacobian(chain, &joints, &tip.translation.vector, chain.dof() - 1);
        assert_close_m(&jac, &matrix(&s["tip_jacobian"]), &format!("{name} {k} tip Jacobian"));
        let (m, g) = mass_matrix_and_gravity(chain, &q);
        assert_close_m(&m, &matrix(&s["M"]), &format!("{name} {k} M"));
        assert_close(g.as_slice(), &vector(&s["g"]), &format!("{name} {k} g"));
    }
}

#[test]
fn loader_ur5_matches_pinocchio() {
    check_loader("ur5", &Reference::load("ur5").chain());
}

#[test]
fn loader_panda_matches_pinocchio() {
    check_loader("panda", &Reference::load("panda").chain());
}

#[test]
fn loader_vertical_arm_matches_pinocchio() {
    let loaded = Reference::load("vertical_arm").chain();
    let builtin = VerticalArm::default().chain();
    assert_eq!(loaded, builtin, "the script's URDF is the default arm");
    check_loader("vertical_arm", &loaded);
}

// ---------------------------------------------------------------------------
// The library's dynamics and kinematics.

fn check_dynamics(name: &str, chain: &Chain) {
    let reference = Reference::load(name);
    let n = chain.dof();
    let mut ws = Workspace::new(chain);
    let mut out = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    let mut jac = Matrix6xX::zeros(n);
    for (k, s) in reference.states().iter().enumerate() {
        let (q, qd, qdd) = (vector(&s["q"]), vector(&s["qd"]), vector(&s["qdd"]));
        rnea(chain, &mut ws, &q, &qd, &qdd, &mut out);
        assert_close(&out, &vector(&s["tau"]), &format!("{name} {k} rnea"));
        crba(chain, &mut ws, &q, &mut m);
        assert_close_m(&m, &matrix(&s["M"]), &format!("{name} {k} crba"));
        gravity_torques(chain, &mut ws, &q, &mut out);
        assert_close(&out, &vector(&s["g"]), &format!("{name} {k} gravity"));
        coriolis_torques(chain, &mut ws, &q, &qd, &mut out);
        assert_close(&out, &vector(&s["c"]), &format!("{name} {k} Coriolis"));
        let tip = tip_pose(chain, &q);
        assert_close(tip.translation.vector.as_slice(), &vector(&s["tip_position"]), &format!("{name} {k} tip_pose"));
        let ours = DMatrix::from_fn(3, 3, |i, j| tip.rotation.to_rotation_matrix()[(i, j)]);
        assert_close_m(&ours, &matrix(&s["tip_rotation"]), &format!("{name} {k} tip_pose rotation"));
        tip_jacobian(chain, &q, &mut jac);
        let jac_d = DMatrix::from_fn(6, n, |i, j| jac[(i, j)]);
        assert_close_m(&jac_d, &matrix(&s["tip_jacobian"]), &format!("{name} {k} tip_jacobian"));
    }
}

#[test]
fn dynamics_ur5_matches_pinocchio() {
    check_dynamics("ur5", &Reference::load("ur5").chain());
}

#[test]
fn dynamics_panda_matches_pinocchio() {
    check_dynamics("panda", &Reference::load("panda").chain());
}

#[test]
fn dynamics_vertical_arm_matches_pinocchio() {
    check_dynamics("vertical_arm", &VerticalArm::default().chain());
    check_dynamics("vertical_arm", &Reference::load("vertical_arm").chain());
}
