//! Projection of the equations of motion onto the path coordinate s
//! (eqs. 10-12).
//!
//! With `q = q(s)`, `qd = q' sd`, `qdd = q' sdd + q'' sd^2` (eq. 10), the
//! equations of motion `tau = M qdd + C(q, qd) qd + g` become, for every joint,
//!
//! `tau = a(s) sdd + b(s) sd^2 + c(s)`, with
//! `a = M q'`, `b = M q'' + C(q, q') q'`, `c = g(q)`
//!
//! (eq. 11; the seed writes `A (sd^2)' + B sd^2 + C` with `A = a / 2` since
//! `sdd = (sd^2)'/2`). The three come from one fused inverse-dynamics sweep
//! per grid point ([`crate::robot::dynamics::path_coefficients`]), several
//! grid points per pass ([`crate::robot::batch`]).
//!
//! [`constraint`] adds the forces of a holonomic tip constraint (eq. 12).

pub mod constraint;

use crate::path::JointSamples;
use crate::robot::batch::path_coefficients_grid;
use crate::robot::Chain;
use crate::JointSeries;

/// The projected dynamics on a grid: `tau_i(s) = a_i sdd + b_i sd^2 + c_i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coefficients {
    /// The grid s and q(s), q'(s), q''(s) on it.
    pub joints: JointSamples,
    /// `a = M(q) q'`, N x n.
    pub a: JointSeries,
    /// `b = M(q) q'' + C(q, q') q'`, N x n.
    pub b: JointSeries,
    /// `c = g(q)`, N x n.
    pub c: JointSeries,
}

impl Coefficients {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.a.dof()
    }

    /// Number of grid points.
    pub fn points(&self) -> usize {
        self.joints.s.len()
    }

    /// The grid.
    pub fn s(&self) -> &[f64] {
        &self.joints.s
    }

    /// The torques `a sdd + b sd^2 + c` at grid point i.
    pub fn torque(&self, i: usize, sdd: f64, sd2: f64, out: &mut [f64]) {
        let (a, b, c) = (self.a.row(i), self.b.row(i), self.c.row(i));
        for k in 0..out.len() {
            out[k] = a[k] * sdd + b[k] * sd2 + c[k];
        }
    }
}

/// a, b, c at every grid point of a joint path, several points per pass of
/// the recursion ([`path_coefficients_grid`]); no heap allocation per point.
pub fn coefficients(chain: &Chain, joints: JointSamples) -> Coefficients {
    let n = chain.dof();
    let points = joints.s.len();
    let (mut a, mut b, mut c) = (vec![0.0; points * n], vec![0.0; points * n], vec![0.0; points * n]);
    path_coefficients_grid(
        chain,
        joints.q.as_flat(),
        joints.dq.as_flat(),
        joints.ddq.as_flat(),
        &mut a,
        &mut b,
        &mut c,
    );
    let js = |v| JointSeries::from_flat(n, v);
    Coefficients { joints, a: js(a), b: js(b), c: js(c) }
}
