//! The mobility space (§3): at every grid point s_i a convex polygon in the
//! plane of `u = (sd^2)'` and `x = sd^2`; all polygons along s, bounded by
//! ruled surfaces.
//!
//! - [`constraints`]: every limit as rows `lo <= alpha u + beta x + gamma <= hi`.

pub mod constraints;

pub use constraints::{ConstraintSet, Limit, RowTag, Side};
