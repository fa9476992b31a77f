//! Inverse kinematics along a Cartesian path (§4.1 eqs. 29-31).
//!
//! Given the tip's path r(s) with r'(s), r''(s) at the grid points, find the
//! joint path q(s) that puts the tip there, followed continuously from an
//! `ik_seed`, and its derivatives
//!
//! `q' = J⁻¹ r'`, `q'' = J⁻¹ (r'' - J' q')`,
//!
//! where `J` is the task Jacobian and `J' q'` equals `Jdot(q, qd) qd` taken at
//! `qd = q'` (the chain rule: `d/ds J(q(s)) = Σ_k ∂J/∂q_k q'_k`).
//!
//! The task has as many equations as the chain has joints (the problem
//! format's rules):
//! - three joints: the tip position ([`Task::Position`]);
//! - the vertical arm with three links (four joints): also the inclination of
//!   the last link, the sum `q_1 + q_2 + q_3`, kept at its seed value
//!   ([`Task::PositionAndJointSum`]);
//! - six joints: also the tip orientation of the seed
//!   ([`Task::PositionAndOrientation`]).
//!
//! Two solvers: damped least squares Newton for any chain ([`solve_path`]),
//! and the closed form of eqs. (30)-(31) for the two-link vertical arm
//! ([`vertical_arm_closed_form`]), which also serves as an independent check.
//! The seed's central differences (eq. 29) are an option
//! ([`Derivatives::CentralDifferences`]) and a cross-check.

use crate::path::{CartesianSamples, JointSamples};
use crate::robot::builtin::VerticalArm;
use crate::robot::dynamics::{cholesky_in_place, cholesky_solve_in_place};
use crate::robot::kinematics::{tip_jacobian_dot_qd_with, tip_jacobian_with, tip_pose, tip_pose_with, KinematicModel};
use crate::robot::Chain;
use crate::JointSeries;
use nalgebra::{DMatrix, DVector, Dyn, Matrix2, Matrix6xX, UnitQuaternion, Vector2, Vector3, LU};

/// Tolerances of the inverse kinematics, each with its reason.
pub mod tol {
    /// Newton stops when the task residual is below this, in metres (and
    /// radians for orientation rows). Well below the 1e-10 m the forward
    /// kinematics check asks for, well above the rounding of a chain's
    /// forward kinematics (a few 1e-16 m per link).
    pub const RESIDUAL: f64 = 1e-13;
    /// A point counts as reached when Newton could not get below
    /// [`RESIDUAL`] but is within this: the accuracy the joint path promises
    /// (forward kinematics of q(s) returns r(s) to 1e-10 m).
    pub const ACCEPT_RESIDUAL: f64 = 1e-10;
    /// A task Jacobian whose smallest singular value is below this fraction
    /// of its largest is singular: q' = J⁻¹ r' would be amplified by more
    /// than 10⁸, meaning a stretched or folded arm, or a tip on an axis.
    pub const SINGULAR_RATIO: f64 = 1e-8;
    /// Slack on joint position limits: a path that touches a limit exactly
    /// is allowed, rounding included (radians or metres).
    pub const LIMIT_SLACK: f64 = 1e-12;
}

/// What the tip must do besides reaching the point.
#[derive(Clone, Debug, PartialEq)]
pub enum Task {
    /// The tip position only (three joints).
    Position,
    /// The position and the sum of the listed joint angles, kept at the seed's
    /// value (the vertical arm with three links: joints 1, 2, 3, the last
    /// link's inclination).
    PositionAndJointSum(Vec<usize>),
    /// The position and the seed's tip orientation (six joints).
    PositionAndOrientation,
}

impl Task {
    /// Number of task equations.
    pub fn equations(&self) -> usize {
        match self {
            Task::Position => 3,
            Task::PositionAndJointSum(_) => 4,
            Task::PositionAndOrientation => 6,
        }
    }

    /// The task the problem format prescribes for a chain of `dof` joints on
    /// a Cartesian path; `vertical_arm` says the chain is the built-in arm.
    pub fn for_chain(dof: usize, vertical_arm: bool) -> Option<Task> {
        match dof {
            3 => Some(Task::Position),
            4 if vertical_arm => Some(Task::PositionAndJointSum(vec![1, 2, 3])),
            6 => Some(Task::PositionAndOrientation),
            _ => None,
        }
    }
}

/// How q' and q'' are obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Derivatives {
    /// From the Jacobian and its derivative (exact).
    #[default]
    Analytic,
    /// The seed's central differences of q over the grid (eq. 29), one-sided
    /// second-order formulas at the ends.
    CentralDifferences,
}

/// Why the path cannot be followed kinematically.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IkError {
    /// No joint configuration puts the tip there.
    #[error("the tip cannot reach the path at s = {s:.6} m (r = [{:.6}, {:.6}, {:.6}]): {reason}", r[0], r[1], r[2])]
    Unreachable {
        /// Where.
        s: f64,
        /// The point.
        r: [f64; 3],
        /// Why (residual left, or the geometry).
        reason: String,
    },
    /// The configuration on the path is singular.
    #[error("singular configuration at s = {s:.6} m ({what}): the joint speeds along the path are unbounded there")]
    Singular {
        /// Where.
        s: f64,
        /// Which singularity, in words.
        what: String,
    },
    /// A joint leaves its position limits.
    #[error(
        "joint {joint} ({name}) leaves its position limits at s = {s:.6}: q = {value:.6} not in [{lower}, {upper}]"
    )]
    JointLimit {
        /// Where.
        s: f64,
        /// Which joint.
        joint: usize,
        /// Its name.
        name: String,
        /// The position there.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The task does not fit the chain.
    #[error("{0}")]
    Task(String),
}

/// Solve the task residual `target - f(q)` at one point by damped least
/// squares (Levenberg-Marquardt) from `q`, in place. Returns the residual
/// norm left.
struct Solver<'a> {
    chain: &'a Chain,
    task: &'a Task,
    n: usize,
    /// The chain's joints, prepared once for the many kinematics calls.
    model: KinematicModel,
    jac6: Matrix6xX<f64>,
    jt: DMatrix<f64>,
    /// Scratch of the iteration (sized once: no allocation per point).
    jtj: DMatrix<f64>,
    grad: DVector<f64>,
    e: DVector<f64>,
    e_trial: DVector<f64>,
    trial: Vec<f64>,
    /// Orientation to keep (world from tip), for the orientation task.
    rot_target: UnitQuaternion<f64>,
    /// Joint-sum value to keep.
    sum_target: f64,
}

impl<'a> Solver<'a> {
    fn new(chain: &'a Chain, task: &'a Task, seed: &[f64]) -> Result<Self, IkError> {
        let n = chain.dof();
        if task.equations() != n {
            return Err(IkError::Task(format!(
                "the task has {} equations but the chain has {} joints",
                task.equations(),
                n
            )));
        }
        if seed.len() != n {
            return Err(IkError::Task(format!("ik_seed has {} values but the chain has {} joints", seed.len(), n)));
        }
        if let Task::PositionAndJointSum(js) = task {
            if let Some(&j) = js.iter().find(|&&j| j >= n) {
                return Err(IkError::Task(format!("joint {j} of the joint-sum task is not in the chain")));
            }
        }
        let pose = tip_pose(chain, seed);
        let sum_target = match task {
            Task::PositionAndJointSum(js) => js.iter().map(|&j| seed[j]).sum(),
            _ => 0.0,
        };
        Ok(Self {
            chain,
            task,
            n,
            model: KinematicModel::new(chain),
            jac6: Matrix6xX::zeros(n),
            jt: DMatrix::zeros(n, n),
            jtj: DMatrix::zeros(n, n),
            grad: DVector::zeros(n),
            e: DVector::zeros(n),
            e_trial: DVector::zeros(n),
            trial: vec![0.0; n],
            rot_target: pose.rotation,
            sum_target,
        })
    }

    /// Residual (target - current) and task Jacobian at q.
    fn residual_and_jacobian(&mut self, q: &[f64], r: &Vector3<f64>, e: &mut DVector<f64>) {
        let pose = tip_pose_with(self.chain, &self.model, q);
        tip_jacobian_with(self.chain, &self.model, q, &mut self.jac6);
        let p = pose.translation.vector;
        for k in 0..3 {
            e[k] = r[k] - p[k];
            for j in 0..self.n {
                self.jt[(k, j)] = self.jac6[(k, j)];
            }
        }
        match self.task {
            Task::Position => {}
            Task::PositionAndJointSum(js) => {
                e[3] = self.sum_target - js.iter().map(|&j| q[j]).sum::<f64>();
                for j in 0..self.n {
                    self.jt[(3, j)] = 0.0;
                }
                for &j in js {
                    self.jt[(3, j)] = 1.0;
                }
            }
            Task::PositionAndOrientation => {
                // Rotation that takes the current orientation to the target,
                // as a world-frame rotation vector: small, so that
                // δθ ≈ J_ω δq holds.
                // (As a unit quaternion: its logarithm is robust near the
                // identity, where the rotation matrix's acos of the trace
                // can leave [-1, 1] by rounding.)
                let err = self.rot_target * pose.rotation.inverse();
                let w = err.scaled_axis();
                for k in 0..3 {
                    e[3 + k] = w[k];
                    for j in 0..self.n {
                        self.jt[(3 + k, j)] = self.jac6[(3 + k, j)];
                    }
                }
            }
        }
    }

    /// Levenberg-Marquardt from q to the task's solution at r.
    fn solve_point(&mut self, q: &mut [f64], r: &Vector3<f64>) -> f64 {
        const MAX_ITER: usize = 200;
        let n = self.n;
        let mut e = std::mem::take(&mut self.e);
        let mut e_trial = std::mem::take(&mut self.e_trial);
        let mut trial = std::mem::take(&mut self.trial);
        self.residual_and_jacobian(q, r, &mut e);
        let mut err = e.norm();
        let mut mu = 1e-6;
        for _ in 0..MAX_ITER {
            if err < tol::RESIDUAL {
                break;
            }
            // (JᵀJ + mu scale 1) dq = Jᵀ e, in the preallocated buffers.
            self.jt.tr_mul_to(&self.jt, &mut self.jtj);
            self.jt.tr_mul_to(&e, &mut self.grad);
            let scale = (0..n).map(|k| self.jtj[(k, k)]).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
            for k in 0..n {
                self.jtj[(k, k)] += mu * scale;
            }
            if !cholesky_solve(&mut self.jtj, self.grad.as_mut_slice()) {
                mu *= 10.0;
                continue;
            }
            for k in 0..n {
                trial[k] = q[k] + self.grad[k];
            }
            self.residual_and_jacobian(&trial, r, &mut e_trial);
            let err_trial = e_trial.norm();
            if err_trial < err {
                q.copy_from_slice(&trial);
                std::mem::swap(&mut e, &mut e_trial);
                err = err_trial;
                mu = (mu * 0.1).max(1e-15);
            } else {
                // Restore the Jacobian of the accepted point.
                self.residual_and_jacobian(q, r, &mut e);
                mu *= 10.0;
                if mu > 1e6 {
                    break;
                }
            }
        }
        self.e = e;
        self.e_trial = e_trial;
        self.trial = trial;
        err
    }

    /// The singular-value ratio `sigma_min / sigma_max` of the task Jacobian
    /// at the last evaluated point if it may be below
    /// [`tol::SINGULAR_RATIO`], `None` when it certainly is not.
    ///
    /// The SVD is needed only near a singularity: `sigma_min / sigma_max >=
    /// |det J| / |J|_F^n` (all other singular values are at most `sigma_max
    /// <= |J|_F`), and `det J` comes with the LU the derivatives need anyway.
    /// The factor 2 covers the rounding of `det J`.
    fn near_singular(&self, lu: &LU<f64, Dyn, Dyn>) -> Option<f64> {
        if ratio_lower_bound(&self.jt, lu) >= 2.0 * tol::SINGULAR_RATIO {
            return None;
        }
        Some(singular_value_ratio(&self.jt))
    }

    /// q' and q'' at a solved point, from the LU of its task Jacobian.
    #[allow(clippy::too_many_arguments)]
    fn derivatives(
        &mut self,
        lu: &LU<f64, Dyn, Dyn>,
        q: &[f64],
        dr: &[f64],
        ddr: &[f64],
        dq: &mut [f64],
        ddq: &mut [f64],
    ) -> bool {
        let rhs = &mut self.grad;
        rhs.fill(0.0);
        for k in 0..3 {
            rhs[k] = dr[k];
        }
        if !lu.solve_mut(rhs) {
            return false;
        }
        dq.copy_from_slice(rhs.as_slice());
        let bias = tip_jacobian_dot_qd_with(self.chain, &self.model, q, dq);
        for k in 0..3 {
            rhs[k] = ddr[k] - bias[k];
        }
        match self.task {
            Task::Position => {}
            Task::PositionAndJointSum(_) => rhs[3] = 0.0,
            Task::PositionAndOrientation => {
                for k in 0..3 {
                    rhs[3 + k] = -bias[3 + k];
                }
            }
        }
        if !lu.solve_mut(rhs) {
            return false;
        }
        ddq.copy_from_slice(rhs.as_slice());
        true
    }
}

/// `|det J| / |J|_F^n`, a lower bound of `sigma_min / sigma_max` of the
/// square `J` (`lu` its LU).
fn ratio_lower_bound(j: &DMatrix<f64>, lu: &LU<f64, Dyn, Dyn>) -> f64 {
    lu.determinant().abs() / j.norm().powi(j.nrows() as i32)
}

/// `sigma_min / sigma_max` of `j` by SVD (0 for the zero matrix).
fn singular_value_ratio(j: &DMatrix<f64>) -> f64 {
    let sv = j.clone().singular_values();
    let max = sv.max();
    if max > 0.0 {
        sv.min() / max
    } else {
        0.0
    }
}

/// Solves the symmetric positive definite `m x = b` in place (`m` is
/// overwritten by its factor, `b` by `x`); false if `m` is not positive
/// definite.
fn cholesky_solve(m: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    if !cholesky_in_place(m) {
        return false;
    }
    cholesky_solve_in_place(m, b);
    true
}

fn check_limits(chain: &Chain, s: f64, q: &[f64]) -> Result<(), IkError> {
    for (j, joint) in chain.joints.iter().enumerate() {
        let l = &joint.limits;
        if q[j] < l.lower - tol::LIMIT_SLACK || q[j] > l.upper + tol::LIMIT_SLACK {
            return Err(IkError::JointLimit {
                s,
                joint: j,
                name: joint.name.clone(),
                value: q[j],
                lower: l.lower,
                upper: l.upper,
            });
        }
    }
    Ok(())
}

/// The joint path along a Cartesian path by damped least squares Newton,
/// followed continuously from `seed` (the first point is solved from the
/// seed, each next one from the previous point plus its Taylor step).
pub fn solve_path(
    chain: &Chain,
    path: &CartesianSamples,
    seed: &[f64],
    task: &Task,
    derivatives: Derivatives,
) -> Result<JointSamples, IkError> {
    let n = chain.dof();
    let s = &path.s;
    let points = s.len();
    let mut solver = Solver::new(chain, task, seed)?;
    let mut out = JointSamples {
        s: s.clone(),
        q: JointSeries::zeros(points, n),
        dq: JointSeries::zeros(points, n),
        ddq: JointSeries::zeros(points, n),
    };
    let mut q = seed.to_vec();
    let mut dq = vec![0.0; n];
    let mut ddq = vec![0.0; n];
    for i in 0..points {
        if i > 0 {
            let h = s[i] - s[i - 1];
            for k in 0..n {
                q[k] += dq[k] * h + 0.5 * ddq[k] * h * h;
            }
        }
        let r = Vector3::from_row_slice(path.r.row(i));
        let err = solver.solve_point(&mut q, &r);
        // `!(err <= ..)` so that a NaN residual is a failure too.
        if !(err <= tol::ACCEPT_RESIDUAL) {
            return Err(IkError::Unreachable {
                s: s[i],
                r: [r[0], r[1], r[2]],
                reason: format!("the closest configuration found leaves {err:.3e} m"),
            });
        }
        let lu = solver.jt.clone().lu();
        if let Some(cond) = solver.near_singular(&lu).filter(|&c| c < tol::SINGULAR_RATIO) {
            return Err(IkError::Singular {
                s: s[i],
                what: format!("task Jacobian singular-value ratio {cond:.2e}, e.g. a stretched or folded arm"),
            });
        }
        check_limits(chain, s[i], &q)?;
        if !solver.derivatives(&lu, &q, path.dr.row(i), path.ddr.row(i), &mut dq, &mut ddq) {
            return Err(IkError::Singular { s: s[i], what: "the task Jacobian cannot be inverted".into() });
        }
        out.q.row_mut(i).copy_from_slice(&q);
        out.dq.row_mut(i).copy_from_slice(&dq);
        out.ddq.row_mut(i).copy_from_slice(&ddq);
    }
    if derivatives == Derivatives::CentralDifferences {
        central_differences(&out.s, &out.q, &mut out.dq, &mut out.ddq);
    }
    Ok(out)
}

/// The seed's eq. (29) on a grid: central differences inside,
/// second-order one-sided differences at the ends (needs 3 points or more;
/// with 2 points the first derivative is the chord and the second zero).
pub fn central_differences(s: &[f64], q: &JointSeries, dq: &mut JointSeries, ddq: &mut JointSeries) {
    let points = s.len();
    let n = q.dof();
    if points < 2 {
        return;
    }
    if points == 2 {
        for k in 0..n {
            let d = (q.row(1)[k] - q.row(0)[k]) / (s[1] - s[0]);
            dq.row_mut(0)[k] = d;
            dq.row_mut(1)[k] = d;
            ddq.row_mut(0)[k] = 0.0;
            ddq.row_mut(1)[k] = 0.0;
        }
        return;
    }
    // Three-point formulas on a possibly uneven grid: the derivatives of
    // the parabola through (s_{i-1}, s_i, s_{i+1}); on an even grid they are
    // exactly eq. (29).
    let parabola = |i0: usize, at: f64, k: usize| -> (f64, f64) {
        let (x0, x1, x2) = (s[i0], s[i0 + 1], s[i0 + 2]);
        let (y0, y1, y2) = (q.row(i0)[k], q.row(i0 + 1)[k], q.row(i0 + 2)[k]);
        let d01 = (y1 - y0) / (x1 - x0);
        let d12 = (y2 - y1) / (x2 - x1);
        let c2 = (d12 - d01) / (x2 - x0);
        // p(x) = y0 + d01 (x - x0) + c2 (x - x0)(x - x1)
        let d1 = d01 + c2 * ((at - x0) + (at - x1));
        (d1, 2.0 * c2)
    };
    for i in 0..points {
        let i0 = i.saturating_sub(1).min(points - 3);
        for k in 0..n {
            let (d1, d2) = parabola(i0, s[i], k);
            dq.row_mut(i)[k] = d1;
            ddq.row_mut(i)[k] = d2;
        }
    }
}

/// Closed-form inverse kinematics of the two-link vertical arm (three
/// joints), eqs. (30)-(31): `q0 = atan2(y, x)` with its derivatives from
/// eq. (30), and the planar two-link solution in the plane of the arm, the
/// elbow branch taken from the sign of `seed[2]`.
pub fn vertical_arm_closed_form(
    arm: &VerticalArm,
    path: &CartesianSamples,
    seed: &[f64],
) -> Result<JointSamples, IkError> {
    let s = &path.s;
    if arm.links.len() != 2 || seed.len() != 3 {
        return Err(IkError::Task("the closed form is for the vertical arm with two links (three joints)".into()));
    }
    let (l1, l2) = (arm.links[0].length, arm.links[1].length);
    let elbow = if seed[2] >= 0.0 { 1.0 } else { -1.0 };
    let points = s.len();
    let mut out = JointSamples {
        s: s.clone(),
        q: JointSeries::zeros(points, 3),
        dq: JointSeries::zeros(points, 3),
        ddq: JointSeries::zeros(points, 3),
    };
    let mut q0_prev = seed[0];
    // Which side of the base axis the arm works on: sigma = +1 when the arm
    // leans towards the tip (q0 = atan2(y, x)), -1 when it reaches over the
    // top (q0 turned by π, the link angles negative). Taken from the seed.
    let sigma = match path.r.rows().next() {
        Some(r0) => {
            let d = r0[1].atan2(r0[0]) - seed[0];
            if d.sin().atan2(d.cos()).abs() <= std::f64::consts::FRAC_PI_2 {
                1.0
            } else {
                -1.0
            }
        }
        None => 1.0,
    };
    let turn = if sigma > 0.0 { 0.0 } else { std::f64::consts::PI };
    for i in 0..points {
        let (r, dr, ddr) = (path.r.row(i), path.dr.row(i), path.ddr.row(i));
        let (x, y, z) = (r[0], r[1], r[2]);
        let (dx, dy, dz) = (dr[0], dr[1], dr[2]);
        let (ddx, ddy, ddz) = (ddr[0], ddr[1], ddr[2]);
        let rho2 = x * x + y * y;
        let rho = rho2.sqrt();
        if rho <= tol::SINGULAR_RATIO * (l1 + l2) {
            return Err(IkError::Singular {
                s: s[i],
                what: "the tip is on the base axis, where q0 is undefined".into(),
            });
        }
        // eq. (30), q0 continued from the previous point (no 2π jumps).
        let mut q0 = y.atan2(x) + turn;
        q0 += (2.0 * std::f64::consts::PI) * ((q0_prev - q0) / (2.0 * std::f64::consts::PI)).round();
        q0_prev = q0;
        let dq0 = (dy * x - y * dx) / rho2;
        let ddq0 = (ddy * x - y * ddx) / rho2
            + 2.0 * (dx * dy * (y * y - x * x) - x * y * (dy * dy - dx * dx)) / (rho2 * rho2);
        // The arm's plane: horizontal distance rho and height z.
        let drho_abs = (x * dx + y * dy) / rho;
        let ddrho = sigma * (dx * dx + dy * dy + x * ddx + y * ddy - drho_abs * drho_abs) / rho;
        let drho = sigma * drho_abs;
        let rho = sigma * rho;
        let c2 = (rho2 + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c2.abs() > 1.0 {
            return Err(IkError::Unreachable {
                s: s[i],
                r: [x, y, z],
                reason: format!(
                    "distance {:.6} m from the shoulder is outside [{}, {}]",
                    (rho2 + z * z).sqrt(),
                    (l1 - l2).abs(),
                    l1 + l2
                ),
            });
        }
        let q2 = elbow * c2.acos();
        let q1 = rho.atan2(z) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        let (a1, a12) = (q1, q1 + q2);
        // (z, rho) = l1 (cos a1, sin a1) + l2 (cos a12, sin a12)
        let jac = Matrix2::new(
            -l1 * a1.sin() - l2 * a12.sin(),
            -l2 * a12.sin(),
            l1 * a1.cos() + l2 * a12.cos(),
            l2 * a12.cos(),
        );
        let det = jac.determinant();
        if det.abs() <= tol::SINGULAR_RATIO * l1 * l2 {
            return Err(IkError::Singular { s: s[i], what: "the arm is stretched or folded (sin q2 = 0)".into() });
        }
        let inv = jac.try_inverse().expect("determinant checked");
        let d = inv * Vector2::new(dz, drho);
        let (w1, w12) = (d[0], d[0] + d[1]);
        let bias = Vector2::new(
            -(l1 * a1.cos() * w1 * w1 + l2 * a12.cos() * w12 * w12),
            -(l1 * a1.sin() * w1 * w1 + l2 * a12.sin() * w12 * w12),
        );
        let dd = inv * (Vector2::new(ddz, ddrho) - bias);
        out.q.row_mut(i).copy_from_slice(&[q0, q1, q2]);
        out.dq.row_mut(i).copy_from_slice(&[dq0, d[0], d[1]]);
        out.ddq.row_mut(i).copy_from_slice(&[ddq0, dd[0], dd[1]]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound that lets the path solver skip the SVD never exceeds the
    /// true singular-value ratio, from well-conditioned to rank-deficient
    /// matrices (random orthogonal factors times chosen singular values).
    #[test]
    fn ratio_bound_is_below_the_singular_value_ratio() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut unif = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut skipped = 0;
        for trial in 0..3000 {
            let n = 3 + trial % 5;
            let rand = |u: &mut dyn FnMut() -> f64| DMatrix::from_fn(n, n, |_, _| u());
            let u = rand(&mut unif).qr().q();
            let v = rand(&mut unif).qr().q();
            let smallest = 10f64.powf(-14.0 * (unif() + 1.0) / 2.0);
            let sv = DVector::from_fn(n, |k, _| if k == 0 { smallest } else { 0.1 + (unif() + 1.0) * 2.0 });
            let j = &u * DMatrix::from_diagonal(&sv) * v.transpose();
            let lu = j.clone().lu();
            let (bound, ratio) = (ratio_lower_bound(&j, &lu), singular_value_ratio(&j));
            assert!(bound <= ratio * (1.0 + 1e-9) + 1e-300, "n = {n}: bound {bound:e} above ratio {ratio:e}");
            if bound >= 2.0 * tol::SINGULAR_RATIO {
                skipped += 1;
                assert!(ratio >= tol::SINGULAR_RATIO);
            }
        }
        // The bound is useful: it decides most well-conditioned cases alone.
        assert!(skipped > 1000, "the bound decided only {skipped} of 3000");
    }
}
