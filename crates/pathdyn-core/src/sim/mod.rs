//! Forward simulation of the robot under given torques, for verification.
//!
//! The robot's forward dynamics `qdd = FD(q, qd, tau)` is integrated by the
//! classical fourth-order Runge-Kutta method under the feed-forward torques
//! of a [`Motion`], optionally with a light computed-torque feedback
//!
//! `tau = tau_ff(t) + M(q) (Kp (q_ref(t) - q) + Kd (qd_ref(t) - qd))`,
//!
//! where the reference is the motion itself (see [`Reference`]) and the
//! feed-forward torque its inverse dynamics, which equals the motion's
//! torques at the grid points. After the motion's duration the reference
//! holds the final state.
//!
//! What is reported: the largest distance between the simulated tip and the
//! reference tip at the same time (an upper bound of the distance to the path
//! curve itself), and the arrival time: the time at which the simulated tip
//! enters (for good) the ball of `arrival_radius` around the path's end
//! point, shifted by the reference's own entry time, so that it reads as
//! "the predicted duration plus the lag" and does not depend on the radius.

use crate::robot::dynamics::{crba, forward_dynamics, rnea, Workspace};
use crate::robot::kinematics::tip_pose;
use crate::robot::Chain;
use crate::solve::motion::Motion;
use nalgebra::{DMatrix, DVector};

/// Settings of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Integration step, s.
    pub dt: f64,
    /// Proportional gain of the feedback, 1/s^2 (0 for pure feed-forward).
    pub kp: f64,
    /// Derivative gain of the feedback, 1/s.
    pub kd: f64,
    /// Simulated time after the motion's end, as a fraction of its duration.
    pub settle_fraction: f64,
    /// The tip counts as arrived within this distance of the end point, m.
    pub arrival_radius: f64,
}

impl Default for SimOptions {
    /// A light feedback (natural frequency 10 rad/s, critically damped), a
    /// step of 0.1 ms, 5 % extra time, arrival within 1 mm.
    fn default() -> Self {
        Self { dt: 1e-4, kp: 100.0, kd: 20.0, settle_fraction: 0.05, arrival_radius: 1e-3 }
    }
}

/// What the simulation found.
#[derive(Clone, Debug, PartialEq)]
pub struct SimReport {
    /// Largest tip distance from the reference tip over the motion, m.
    pub max_tip_deviation: f64,
    /// Tip distance from the end point at the end of the simulation, m.
    pub final_tip_error: f64,
    /// When the simulated robot arrives: the predicted duration plus the lag
    /// of the simulated tip behind the reference tip in entering the arrival
    /// ball around the end point; `None` if it never settles there.
    pub arrival_time: Option<f64>,
    /// The motion's predicted duration.
    pub predicted_duration: f64,
    /// Simulated time samples (every step) of the tip deviation, for plots.
    pub t: Vec<f64>,
    /// Tip deviation at those times.
    pub deviation: Vec<f64>,
}

/// Why a simulation could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The motion has no finite duration or too few points.
    #[error("the motion cannot be simulated: {0}")]
    BadMotion(String),
    /// The state blew up.
    #[error("the simulation diverged at t = {0:.6} s")]
    Diverged(f64),
}

/// The reference at time t: where the motion says the robot is.
///
/// On interval i the path acceleration is constant (the discretisation of
/// [`crate::solve`]), so `s(t) = s_i + sd_i τ + sdd_i τ² / 2` exactly; the
/// joint path between grid points is the quintic Hermite curve through q, q'
/// and q'' at both ends (error O(h^6) for a smooth path), and
/// `qd = q' sd`, `qdd = q' sdd + q'' sd^2` (eq. 10). The feed-forward torque
/// is the inverse dynamics of that reference: at the grid points it is the
/// motion's own torque.
struct Reference<'a> {
    m: &'a Motion,
    hint: usize,
}

/// Quintic Hermite basis on w in [0, 1] and its first two derivatives (in w):
/// weights of (p0, h p0', h^2 p0'', p1, h p1', h^2 p1'').
fn quintic(w: f64) -> [[f64; 6]; 3] {
    let (w2, w3, w4, w5) = (w * w, w * w * w, w * w * w * w, w * w * w * w * w);
    [
        [
            1.0 - 10.0 * w3 + 15.0 * w4 - 6.0 * w5,
            w - 6.0 * w3 + 8.0 * w4 - 3.0 * w5,
            0.5 * w2 - 1.5 * w3 + 1.5 * w4 - 0.5 * w5,
            10.0 * w3 - 15.0 * w4 + 6.0 * w5,
            -4.0 * w3 + 7.0 * w4 - 3.0 * w5,
            0.5 * w3 - w4 + 0.5 * w5,
        ],
        [
            -30.0 * w2 + 60.0 * w3 - 30.0 * w4,
            1.0 - 18.0 * w2 + 32.0 * w3 - 15.0 * w4,
            w - 4.5 * w2 + 6.0 * w3 - 2.5 * w4,
            30.0 * w2 - 60.0 * w3 + 30.0 * w4,
            -12.0 * w2 + 28.0 * w3 - 15.0 * w4,
            1.5 * w2 - 4.0 * w3 + 2.5 * w4,
        ],
        [
            -60.0 * w + 180.0 * w2 - 120.0 * w3,
            -36.0 * w + 96.0 * w2 - 60.0 * w3,
            1.0 - 9.0 * w + 18.0 * w2 - 10.0 * w3,
            60.0 * w - 180.0 * w2 + 120.0 * w3,
            -24.0 * w + 84.0 * w2 - 60.0 * w3,
            3.0 * w - 12.0 * w2 + 10.0 * w3,
        ],
    ]
}

impl Reference<'_> {
    /// q, qd, qdd of the reference at time t (held at the end state after
    /// the motion's end).
    fn eval(&mut self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let m = self.m;
        let last = m.t.len() - 1;
        if t >= m.t[last] {
            q.copy_from_slice(m.q.row(last));
            qd.copy_from_slice(m.qd.row(last));
            qdd.iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        while self.hint + 1 < last && m.t[self.hint + 1] <= t {
            self.hint += 1;
        }
        while self.hint > 0 && m.t[self.hint] > t {
            self.hint -= 1;
        }
        let i = self.hint;
        let tau = t - m.t[i];
        let sdd = m.sdd[i];
        let h = m.s[i + 1] - m.s[i];
        let s = (m.s[i] + m.sd[i] * tau + 0.5 * sdd * tau * tau).clamp(m.s[i], m.s[i + 1]);
        let sd = (m.sd[i] + sdd * tau).max(0.0);
        let b = quintic((s - m.s[i]) / h);
        let ends = [
            (m.q.row(i), 1.0),
            (m.dq.row(i), h),
            (m.ddq.row(i), h * h),
            (m.q.row(i + 1), 1.0),
            (m.dq.row(i + 1), h),
            (m.ddq.row(i + 1), h * h),
        ];
        for k in 0..q.len() {
            let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
            for (j, (row, scale)) in ends.iter().enumerate() {
                let v = row[k] * scale;
                p += b[0][j] * v;
                dp += b[1][j] * v;
                ddp += b[2][j] * v;
            }
            let (dq, ddq) = (dp / h, ddp / (h * h));
            q[k] = p;
            qd[k] = dq * sd;
            qdd[k] = dq * sdd + ddq * sd * sd;
        }
    }
}

/// Simulate the robot under a motion's torques.
pub fn simulate(chain: &Chain, motion: &Motion, opts: &SimOptions) -> Result<SimReport, SimError> {
    let n = chain.dof();
    let points = motion.t.len();
    if points < 2 || !motion.duration.is_finite() || motion.duration <= 0.0 {
        return Err(SimError::BadMotion(format!("{} points, duration {}", points, motion.duration)));
    }
    let mut ws = Workspace::new(chain);
    let mut reference = Reference { m: motion, hint: 0 };
    let end_tip = tip_pose(chain, motion.q.row(points - 1)).translation.vector;

    let mut q = motion.q.row(0).to_vec();
    let mut qd = motion.qd.row(0).to_vec();
    let t_end = motion.duration * (1.0 + opts.settle_fraction);
    let steps = (t_end / opts.dt).ceil() as usize;
    let dt = t_end / steps as f64;

    let mut mass = DMatrix::zeros(n, n);
    let mut q_ref = vec![0.0; n];
    let mut qd_ref = vec![0.0; n];
    let mut qdd_ref = vec![0.0; n];
    let mut tau = vec![0.0; n];
    // The right-hand side of the state equation at (t, q, qd).
    let mut rhs = |t: f64, q: &[f64], qd: &[f64], out_qdd: &mut [f64], ws: &mut Workspace| {
        reference.eval(t, &mut q_ref, &mut qd_ref, &mut qdd_ref);
        rnea(chain, ws, &q_ref, &qd_ref, &qdd_ref, &mut tau);
        if opts.kp != 0.0 || opts.kd != 0.0 {
            crba(chain, ws, q, &mut mass);
            let e =
                DVector::from_iterator(n, (0..n).map(|k| opts.kp * (q_ref[k] - q[k]) + opts.kd * (qd_ref[k] - qd[k])));
            let fb = &mass * e;
            for k in 0..n {
                tau[k] += fb[k];
            }
        }
        forward_dynamics(chain, ws, q, qd, &tau, out_qdd);
    };

    let mut report = SimReport {
        max_tip_deviation: 0.0,
        final_tip_error: 0.0,
        arrival_time: None,
        predicted_duration: motion.duration,
        t: Vec::with_capacity(steps + 1),
        deviation: Vec::with_capacity(steps + 1),
    };
    let mut ref_probe = Reference { m: motion, hint: 0 };
    let mut probe_q = vec![0.0; n];
    let mut probe_qd = vec![0.0; n];
    let mut probe_qdd = vec![0.0; n];
    let mut ref_entry: Option<f64> = None;
    let mut sim_entry: Option<f64> = None;
    let mut record = |t: f64, q: &[f64], report: &mut SimReport| {
        ref_probe.eval(t, &mut probe_q, &mut probe_qd, &mut probe_qdd);
        let tip = tip_pose(chain, q).translation.vector;
        let ref_tip = tip_pose(chain, &probe_q).translation.vector;
        let dev = (tip - ref_tip).norm();
        if (ref_tip - end_tip).norm() <= opts.arrival_radius {
            ref_entry.get_or_insert(t);
        } else {
            ref_entry = None;
        }
        report.t.push(t);
        report.deviation.push(dev);
        if t <= motion.duration {
            report.max_tip_deviation = report.max_tip_deviation.max(dev);
        }
        let to_end = (tip - end_tip).norm();
        if to_end <= opts.arrival_radius {
            sim_entry.get_or_insert(t);
        } else {
            sim_entry = None;
        }
        report.arrival_time = match (sim_entry, ref_entry) {
            (Some(ts), Some(tr)) => Some(motion.duration + (ts - tr)),
            _ => None,
        };
        report.final_tip_error = to_end;
    };
    record(0.0, &q, &mut report);

    let (mut k1q, mut k1v) = (vec![0.0; n], vec![0.0; n]);
    let (mut k2q, mut k2v) = (vec![0.0; n], vec![0.0; n]);
    let (mut k3q, mut k3v) = (vec![0.0; n], vec![0.0; n]);
    let (mut k4q, mut k4v) = (vec![0.0; n], vec![0.0; n]);
    let (mut qs, mut vs) = (vec![0.0; n], vec![0.0; n]);
    for step in 0..steps {
        let t = step as f64 * dt;
        k1q.copy_from_slice(&qd);
        rhs(t, &q, &qd, &mut k1v, &mut ws);
        for k in 0..n {
            qs[k] = q[k] + 0.5 * dt * k1q[k];
            vs[k] = qd[k] + 0.5 * dt * k1v[k];
        }
        k2q.copy_from_slice(&vs);
        rhs(t + 0.5 * dt, &qs, &vs, &mut k2v, &mut ws);
        for k in 0..n {
            qs[k] = q[k] + 0.5 * dt * k2q[k];
            vs[k] = qd[k] + 0.5 * dt * k2v[k];
        }
        k3q.copy_from_slice(&vs);
        rhs(t + 0.5 * dt, &qs, &vs, &mut k3v, &mut ws);
        for k in 0..n {
            qs[k] = q[k] + dt * k3q[k];
            vs[k] = qd[k] + dt * k3v[k];
        }
        k4q.copy_from_slice(&vs);
        rhs(t + dt, &qs, &vs, &mut k4v, &mut ws);
        for k in 0..n {
            q[k] += dt / 6.0 * (k1q[k] + 2.0 * k2q[k] + 2.0 * k3q[k] + k4q[k]);
            qd[k] += dt / 6.0 * (k1v[k] + 2.0 * k2v[k] + 2.0 * k3v[k] + k4v[k]);
        }
        if !q.iter().chain(qd.iter()).all(|v| v.is_finite()) {
            return Err(SimError::Diverged(t + dt));
        }
        record(t + dt, &q, &mut report);
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::quintic;

    #[test]
    fn quintic_hermite_reproduces_a_quintic_with_its_derivatives() {
        let c = [0.3, -1.2, 0.7, 2.1, -0.4, 0.9];
        let p = |x: f64| c.iter().rev().fold(0.0, |acc, &ck| acc * x + ck);
        let dp = |x: f64| (1..6).map(|k| k as f64 * c[k] * x.powi(k as i32 - 1)).sum::<f64>();
        let ddp = |x: f64| (2..6).map(|k| (k * (k - 1)) as f64 * c[k] * x.powi(k as i32 - 2)).sum::<f64>();
        let (x0, h) = (0.4, 0.7);
        let ends = [p(x0), h * dp(x0), h * h * ddp(x0), p(x0 + h), h * dp(x0 + h), h * h * ddp(x0 + h)];
        for &w in &[0.0, 0.13, 0.5, 0.77, 1.0] {
            let b = quintic(w);
            let v: [f64; 3] = std::array::from_fn(|d| (0..6).map(|j| b[d][j] * ends[j]).sum());
            let x = x0 + w * h;
            assert!((v[0] - p(x)).abs() < 1e-13, "value at w={w}");
            assert!((v[1] / h - dp(x)).abs() < 1e-12, "slope at w={w}");
            assert!((v[2] / (h * h) - ddp(x)).abs() < 1e-11, "curvature at w={w}");
        }
    }
}
