//! Named numerical tolerances, each with its reason.
//!
//! No algorithm in this crate buries a magic constant: where a comparison
//! needs slack it names one of these, so that a reader can see why it is there
//! and a test can see what it is.

/// Relative size below which a quantity counts as zero next to the scale it is
/// compared with. A few hundred ulps of f64: larger than the rounding error of
/// the short sums (a handful of products) that form our coefficients, far
/// smaller than any physical effect.
pub const REL_ZERO: f64 = 1e-13;

/// A physically meaningful inertia tensor may be off positive semi-definite or
/// the triangle inequality by rounding in the file (URDF numbers printed to a
/// few digits). Relative to the largest principal moment.
pub const INERTIA_REL: f64 = 1e-9;
