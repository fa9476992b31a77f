//! The mobility space (§3): at every grid point s_i a convex polygon in the
//! plane of `u = (sd^2)'` and `x = sd^2`; all polygons along s, bounded by
//! ruled surfaces.
//!
//! - [`constraints`]: every limit as rows `lo <= alpha u + beta x + gamma <= hi`.
//! - [`rows`]: builders of those rows from the projected dynamics (eqs. 13-14).
//! - [`polygon`]: the exact polygon at one point, the maximum velocity curve
//!   (eq. 14) and the admissible u at a given x (eq. 15).
//! - [`cuts`]: the seed's own polygon evaluation by vertical cuts (eq. 16),
//!   an independent check.
//! - `sweep`: the polygons of a whole constraint set at once
//!   ([`PolygonBuilder::build_set`], [`PolygonBuilder::max_x_set`]), the
//!   rows read for many points in one vectorised pass.
//! - [`mobility`]: all polygons along the path, with errors that name limits.
//! - [`surface`]: the ruled surfaces (eqs. 17-22) and a triangle mesh of them.

pub mod constraints;
pub mod cuts;
pub mod mobility;
pub mod polygon;
pub mod reaction_rows;
pub mod rows;
pub mod surface;
mod sweep;
pub use sweep::SweepKernel;

pub use constraints::{ConstraintSet, Limit, RowTag, Side};
pub use mobility::{ClashingLimit, MobilitySpace, SpaceError};
pub use polygon::{u_interval, EdgeTag, Polygon, PolygonBuilder, PolygonError, UInterval};
