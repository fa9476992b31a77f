//! One constraint abstraction for every limit (toppra's, in the paper's
//! variables): at grid point `i`, row `k` reads
//!
//! `lo[i,k] <= alpha[i,k] u + beta[i,k] x + gamma[i,k] <= hi[i,k]`
//!
//! with `u = (sd^2)'` and `x = sd^2 >= 0`. A torque limit of joint j is the
//! row `alpha = a_j / 2, beta = b_j, gamma = c_j` (eq. 13 with the seed's
//! `A = a/2`), a joint speed limit a row in x only (eq. 14), and so on. The
//! rows are the same at every grid point (same tags, same order); their
//! numbers change with s. A bound that does not exist is infinite.

/// What a row limits.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Limit {
    /// Driving torque (or force) of a joint, eq. (13), Coulomb friction
    /// included in gamma where asked for.
    Torque,
    /// Joint speed |qd| = |q'| sd, eq. (14).
    Velocity,
    /// Joint acceleration qdd = q' sdd + q'' sd^2.
    Acceleration,
    /// Tool speed |r'| sd, eq. (14).
    ToolSpeed,
    /// A component of the tip constraint force, eq. (12).
    ConstraintForce,
    /// A process force along a direction (Fig. 2).
    ProcessForce,
    /// A joint reaction force or moment component.
    JointReaction,
    /// A row a library user added, with its name.
    User(String),
}

/// Which bound of a row an edge of a polygon lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// `... = hi`
    Upper,
    /// `... = lo`
    Lower,
}

/// Who a row belongs to and what it limits.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RowTag {
    /// The joint, where the row belongs to one.
    pub joint: Option<usize>,
    /// What is limited.
    pub limit: Limit,
}

impl RowTag {
    /// The name of the limit formed by one side of this row, as the result
    /// format spells it: `torque_max`, `torque_min`, `velocity`,
    /// `acceleration_max`, `acceleration_min`, `tool_speed`, ...
    /// Rows in x only (speeds) name one limit for both sides.
    pub fn limit_name(&self, side: Side) -> String {
        let two = |base: &str| match side {
            Side::Upper => format!("{base}_max"),
            Side::Lower => format!("{base}_min"),
        };
        match &self.limit {
            Limit::Torque => two("torque"),
            Limit::Velocity => "velocity".into(),
            Limit::Acceleration => two("acceleration"),
            Limit::ToolSpeed => "tool_speed".into(),
            Limit::ConstraintForce => two("constraint_force"),
            Limit::ProcessForce => two("process_force"),
            Limit::JointReaction => two("joint_reaction"),
            Limit::User(name) => two(name),
        }
    }
}

/// All rows at all grid points, stored flat: row `k` at point `i` is entry
/// `i * m + k` of each array, so that one point's rows are contiguous.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintSet {
    /// Grid, strictly increasing, N points.
    pub s: Vec<f64>,
    /// The m row tags (the same at every point).
    pub tags: Vec<RowTag>,
    /// Coefficient of u, N*m.
    pub alpha: Vec<f64>,
    /// Coefficient of x, N*m.
    pub beta: Vec<f64>,
    /// Constant term, N*m.
    pub gamma: Vec<f64>,
    /// Lower bound (may be -inf), N*m.
    pub lo: Vec<f64>,
    /// Upper bound (may be +inf), N*m.
    pub hi: Vec<f64>,
}

/// The rows of one grid point, borrowed from a [`ConstraintSet`].
#[derive(Clone, Copy, Debug)]
pub struct Rows<'a> {
    /// Coefficients of u.
    pub alpha: &'a [f64],
    /// Coefficients of x.
    pub beta: &'a [f64],
    /// Constant terms.
    pub gamma: &'a [f64],
    /// Lower bounds.
    pub lo: &'a [f64],
    /// Upper bounds.
    pub hi: &'a [f64],
}

impl Rows<'_> {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.alpha.len()
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.alpha.is_empty()
    }

    /// The value `alpha u + beta x + gamma` of row k.
    pub fn value(&self, k: usize, u: f64, x: f64) -> f64 {
        self.alpha[k] * u + self.beta[k] * x + self.gamma[k]
    }
}

impl ConstraintSet {
    /// An empty set on a grid, ready for [`ConstraintSet::push_row`].
    pub fn new(s: Vec<f64>) -> Self {
        Self {
            s,
            tags: Vec::new(),
            alpha: Vec::new(),
            beta: Vec::new(),
            gamma: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        }
    }

    /// Number of grid points N.
    pub fn points(&self) -> usize {
        self.s.len()
    }

    /// Number of rows per point m.
    pub fn m(&self) -> usize {
        self.tags.len()
    }

    /// The rows at grid point i.
    pub fn rows(&self, i: usize) -> Rows<'_> {
        let m = self.m();
        let r = i * m..(i + 1) * m;
        Rows {
            alpha: &self.alpha[r.clone()],
            beta: &self.beta[r.clone()],
            gamma: &self.gamma[r.clone()],
            lo: &self.lo[r.clone()],
            hi: &self.hi[r],
        }
    }

    /// Add one row to every point; `f(i)` gives `(alpha, beta, gamma, lo, hi)`
    /// at point i. Rebuilds the flat arrays, so build a set once, then use it.
    pub fn push_row(&mut self, tag: RowTag, mut f: impl FnMut(usize) -> (f64, f64, f64, f64, f64)) {
        let n = self.points();
        let m = self.m();
        let grow = |v: &mut Vec<f64>| {
            let mut out = Vec::with_capacity(n * (m + 1));
            for i in 0..n {
                out.extend_from_slice(&v[i * m..(i + 1) * m]);
                out.push(0.0);
            }
            *v = out;
        };
        grow(&mut self.alpha);
        grow(&mut self.beta);
        grow(&mut self.gamma);
        grow(&mut self.lo);
        grow(&mut self.hi);
        let m1 = m + 1;
        for i in 0..n {
            let (a, b, c, lo, hi) = f(i);
            let k = i * m1 + m;
            self.alpha[k] = a;
            self.beta[k] = b;
            self.gamma[k] = c;
            self.lo[k] = lo;
            self.hi[k] = hi;
        }
        self.tags.push(tag);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_row_keeps_rows_of_a_point_together() {
        let mut cs = ConstraintSet::new(vec![0.0, 1.0, 2.0]);
        cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |i| (i as f64, 1.0, 0.0, -1.0, 1.0));
        cs.push_row(RowTag { joint: None, limit: Limit::ToolSpeed }, |i| {
            (0.0, 10.0 + i as f64, 0.0, f64::NEG_INFINITY, 4.0)
        });
        assert_eq!(cs.m(), 2);
        let r = cs.rows(2);
        assert_eq!(r.alpha, &[2.0, 0.0]);
        assert_eq!(r.beta, &[1.0, 12.0]);
        assert_eq!(r.value(1, 5.0, 2.0), 24.0);
        assert_eq!(cs.tags[0].limit_name(Side::Lower), "torque_min");
        assert_eq!(cs.tags[1].limit_name(Side::Upper), "tool_speed");
    }
}
