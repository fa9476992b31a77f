//! Paths: joint-space splines and Cartesian curves parameterised by arc length.
//!
//! - [`CubicSpline`]: a cubic spline with not-a-knot ends, equal to
//!   `scipy.interpolate.CubicSpline` (its default), with value, first and
//!   second derivative.
//! - [`JointPath`]: `q(s)`, one such spline per joint (`joint-waypoints`).
//! - [`CartesianPath`]: the tip's path `r(s)` with `s` its arc length in metres
//!   ([`Line`], [`Circle`], the seed's [`Spiral`] of eqs. (35)-(36), and a
//!   spline through points, [`PointsPath`]), each giving `r`, the unit tangent
//!   `r'` and `r''` ([`PathPoint`]).
//!
//! Both kinds sample onto the solver's even grid ([`JointPath::sample`],
//! [`CartesianPath::sample`], [`even_grid`]).
//!
//! # Arc length
//!
//! Line and circle are parameterised by arc length in closed form. The spiral
//! and the points path are curves `p(t)` in another parameter `t` (the
//! spiral's angle, the points spline's chord length). For them
//! `S(t) = integral_{t_0}^{t} |p'|` is tabulated at breakpoints by composite
//! 16-point Gauss-Legendre quadrature, each interval (initially a quarter turn,
//! or a knot interval) halved until the rule on it agrees with the rule on its
//! halves to [`ARC_QUAD_REL`]; between breakpoints `S` is the 16-point rule
//! from the left breakpoint. `t(s)` solves `S(t) = s` by Newton's method
//! (`S' = |p'|`) from a cubic Hermite first guess, safeguarded by bisection
//! within the interval. Then, with `v = |p'(t)|` and `T = p'/v`,
//!
//! ```text
//! r'(s)  = p' / v
//! r''(s) = (p'' - (p'' . T) T) / v^2
//! ```
//!
//! (from `d/ds = (1/v) d/dt` and `dv/dt = p'' . T`). `s` outside
//! `[0, length]` is clamped to it.

mod arclength;
mod cartesian;
mod joint;
mod spline;

pub use arclength::ARC_QUAD_REL;
pub use cartesian::{
    CartesianPath, CartesianSamples, Circle, Line, PathPoint, PointsPath, Spiral, CIRCLE_NORMAL_ALONG_X, CUSP_REL,
    POINT_REPEAT_REL,
};
pub use joint::{JointPath, JointSamples};
pub use spline::CubicSpline;

/// What is wrong with the data a path is built from.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PathError {
    /// A spline or a grid needs at least two points.
    #[error("`{field}` needs at least 2 points, got {got}")]
    TooFewPoints {
        /// Which input.
        field: &'static str,
        /// How many there were.
        got: usize,
    },
    /// Spline knots must strictly increase.
    #[error("`{field}` must be strictly increasing: entry {index} ({next}) does not exceed the one before ({prev})")]
    NotIncreasing {
        /// Which input.
        field: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// The entry before it.
        prev: f64,
        /// The offending entry.
        next: f64,
    },
    /// NaN or infinity in the input.
    #[error("`{field}` has a non-finite value at (flat) index {index}")]
    NonFinite {
        /// Which input.
        field: &'static str,
        /// Flat index of the value (row-major for tables).
        index: usize,
    },
    /// Two inputs that must match in length do not.
    #[error("`{field}` has {got} entries, expected {expected}")]
    LengthMismatch {
        /// Which input.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A joint path without joints.
    #[error("joint path has no joint columns")]
    NoJoints,
    /// A quantity that must be positive is not.
    #[error("`{field}` must be positive, got {value}")]
    NotPositive {
        /// Which input.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A line from a point to itself.
    #[error("line has zero length (`from` equals `to`)")]
    ZeroLength,
    /// A circle's normal vector is zero.
    #[error("circle `normal` is the zero vector")]
    ZeroNormal,
    /// Point `index` of a points path repeats point `index - 1`.
    #[error("points {} and {index} coincide", index - 1)]
    RepeatedPoint {
        /// Index of the repeated point.
        index: usize,
    },
    /// A geometric degeneracy (a cusp) that leaves the tangent undefined.
    #[error("degenerate path: {0}")]
    Degenerate(String),
    /// The spline's linear system was singular (cannot happen for strictly
    /// increasing finite knots; reported rather than divided by zero).
    #[error("spline system is singular")]
    Singular,
}

/// `points` evenly spaced values from `a` to `b`, both ends included exactly:
/// `a + (b - a) i / (points - 1)`. Errors if `points < 2`.
pub fn even_grid(a: f64, b: f64, points: usize) -> Result<Vec<f64>, PathError> {
    if points < 2 {
        return Err(PathError::TooFewPoints { field: "grid points", got: points });
    }
    let last = (points - 1) as f64;
    let mut s: Vec<f64> = (0..points).map(|i| a + (b - a) * (i as f64 / last)).collect();
    s[points - 1] = b;
    Ok(s)
}
