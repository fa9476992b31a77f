//! The motion along a solved (or given) profile: time, joint positions,
//! speeds, accelerations and the driving torques by reverse dynamics (§5.3:
//! the prescribed kinematics put into eq. 11, solved for the torques).

use super::Profile;
use crate::projection::Coefficients;
use crate::JointSeries;

/// A motion along the path at the grid points.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Grid, N points.
    pub s: Vec<f64>,
    /// Path speed sd.
    pub sd: Vec<f64>,
    /// Path acceleration sdd = u/2, constant on each interval; the value at
    /// point i is that of interval i, the last repeats the one before it.
    pub sdd: Vec<f64>,
    /// Time at each point.
    pub t: Vec<f64>,
    /// Total time.
    pub duration: f64,
    /// q(s_i).
    pub q: JointSeries,
    /// q'(s_i), the path tangent in joint space.
    pub dq: JointSeries,
    /// q''(s_i).
    pub ddq: JointSeries,
    /// qd = q' sd.
    pub qd: JointSeries,
    /// qdd = q' sdd + q'' sd^2.
    pub qdd: JointSeries,
    /// Driving torques a sdd + b sd^2 + c (+ Coulomb friction fs sign(q')
    /// where given).
    pub torque: JointSeries,
}

/// sdd at the grid points under the discretisation of [`crate::solve`].
pub fn path_acceleration(profile: &Profile) -> Vec<f64> {
    let u = profile.u();
    let n = profile.s.len();
    let mut sdd: Vec<f64> = u.iter().map(|u| 0.5 * u).collect();
    if n >= 2 {
        sdd.push(sdd[n - 2]);
    } else {
        sdd.resize(n, 0.0);
    }
    sdd
}

/// The motion of a profile on the coefficients' grid (same points).
/// `coulomb[j]` adds `fs_j sign(q'_j)` to the torque of joint j (sd > 0).
pub fn motion(coeffs: &Coefficients, profile: &Profile, coulomb: Option<&[f64]>) -> Motion {
    let points = coeffs.points();
    let n = coeffs.dof();
    assert_eq!(profile.x.len(), points, "profile and coefficients must share the grid");
    let sd = profile.sd();
    let sdd = path_acceleration(profile);
    let t = profile.times();
    let mut m = Motion {
        s: coeffs.s().to_vec(),
        duration: *t.last().unwrap_or(&0.0),
        q: coeffs.joints.q.clone(),
        dq: coeffs.joints.dq.clone(),
        ddq: coeffs.joints.ddq.clone(),
        qd: JointSeries::zeros(points, n),
        qdd: JointSeries::zeros(points, n),
        torque: JointSeries::zeros(points, n),
        sd,
        sdd,
        t,
    };
    for i in 0..points {
        let x = profile.x[i].max(0.0);
        let (dq, ddq) = (coeffs.joints.dq.row(i), coeffs.joints.ddq.row(i));
        for k in 0..n {
            m.qd.row_mut(i)[k] = dq[k] * m.sd[i];
            m.qdd.row_mut(i)[k] = dq[k] * m.sdd[i] + ddq[k] * x;
        }
        coeffs.torque(i, m.sdd[i], x, m.torque.row_mut(i));
        if let Some(fs) = coulomb {
            for k in 0..n {
                m.torque.row_mut(i)[k] += fs[k] * dq[k].signum() * if dq[k] == 0.0 { 0.0 } else { 1.0 };
            }
        }
    }
    m
}
