//! The common result of both solvers: x = sd^2 at the grid points.

/// A motion along the path: `x_i = sd(s_i)^2` at the grid points, read as
/// described in [`crate::solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Grid, N points.
    pub s: Vec<f64>,
    /// sd^2 at the grid points.
    pub x: Vec<f64>,
}

impl Profile {
    /// `u_i = (sd^2)'` on interval i (N-1 values).
    pub fn u(&self) -> Vec<f64> {
        self.s.windows(2).zip(self.x.windows(2)).map(|(s, x)| (x[1] - x[0]) / (s[1] - s[0])).collect()
    }

    /// Path speed sd at the grid points.
    pub fn sd(&self) -> Vec<f64> {
        self.x.iter().map(|x| x.max(0.0).sqrt()).collect()
    }

    /// Time at the grid points. With sdd constant on each interval,
    /// `dt = 2 ds / (sd_i + sd_{i+1})`; an interval with both speeds zero
    /// cannot be crossed and gives infinity.
    pub fn times(&self) -> Vec<f64> {
        let sd = self.sd();
        let mut t = Vec::with_capacity(self.s.len());
        let mut acc = 0.0;
        t.push(0.0);
        for i in 1..self.s.len() {
            let v = sd[i - 1] + sd[i];
            acc += if v > 0.0 { 2.0 * (self.s[i] - self.s[i - 1]) / v } else { f64::INFINITY };
            t.push(acc);
        }
        t
    }

    /// Total time.
    pub fn duration(&self) -> f64 {
        *self.times().last().unwrap_or(&0.0)
    }
}

/// What kind of point on the maximum velocity curve a switch is (§5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwitchKind {
    /// Some `a_i = 0` (the seed's saddle / minimum points).
    ZeroInertia,
    /// The extremal touches the MVC tangentially.
    Tangent,
    /// The MVC jumps.
    Discontinuity,
}

impl SwitchKind {
    /// The result format's name.
    pub fn name(self) -> &'static str {
        match self {
            SwitchKind::ZeroInertia => "zero-inertia",
            SwitchKind::Tangent => "tangent",
            SwitchKind::Discontinuity => "discontinuity",
        }
    }
}

/// A switching point of the time-optimal profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchPoint {
    /// Where, m (or the path's unit).
    pub s: f64,
    /// Which kind.
    pub kind: SwitchKind,
}

/// The path cannot be followed within the limits: where, and what closes it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("infeasible at s = {s}: {reason}")]
pub struct Infeasible {
    /// Where the way closes.
    pub s: f64,
    /// Grid index of that point.
    pub index: usize,
    /// The joint whose limit closes it, where one does.
    pub joint: Option<usize>,
    /// The limit's name as the result format spells it (`torque_max`, ...).
    pub limit: String,
    /// A sentence for the user.
    pub reason: String,
}
