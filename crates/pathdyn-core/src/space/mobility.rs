//! All polygons along the path (§3.1, Fig. 10): the mobility space, its
//! maximum velocity curve (eq. 14), and errors that name the clashing limits.

use super::constraints::{ConstraintSet, Side};
use super::polygon::{EdgeTag, EmptyPolygon, Polygon, PolygonBuilder, PolygonError};

/// One side of a row that takes part in a clash.
#[derive(Clone, Debug, PartialEq)]
pub struct ClashingLimit {
    /// The joint, where the row belongs to one.
    pub joint: Option<usize>,
    /// The limit's name as the result format spells it (`torque_max`, ..., `x_min`).
    pub limit: String,
    /// The row index, `None` for `x >= 0`.
    pub row: Option<usize>,
    /// The side of the row.
    pub side: Option<Side>,
}

impl std::fmt::Display for ClashingLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.joint {
            Some(j) => write!(f, "{} of joint {}", self.limit, j),
            None => write!(f, "{}", self.limit),
        }
    }
}

fn list(c: &[ClashingLimit]) -> String {
    c.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", ")
}

/// Why a mobility space could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// No admissible (u, x) at a grid point.
    #[error("no admissible motion at s = {s} (grid point {index}): the limits {} clash", list(.clash))]
    Empty {
        /// Path coordinate.
        s: f64,
        /// Grid index.
        index: usize,
        /// The sd^2 where the limits come closest to agreeing.
        x: f64,
        /// The clashing row sides.
        clash: Vec<ClashingLimit>,
    },
    /// A coefficient is NaN or infinite.
    #[error("constraint row {row} ({limit}) is not finite at s = {s} (grid point {index})")]
    NotFinite {
        /// Path coordinate.
        s: f64,
        /// Grid index.
        index: usize,
        /// Row index.
        row: usize,
        /// The row's limit name.
        limit: String,
    },
    /// The arrays of the constraint set do not have N*m entries.
    #[error("constraint set arrays have {got} entries, expected N*m = {expected}")]
    Shape {
        /// N*m.
        expected: usize,
        /// Length found.
        got: usize,
    },
}

/// `(joint, name)` of an edge, as the result format names it: `x_min` for the
/// axis, `unbounded` for the drawing box of an unbounded polygon.
pub fn edge_name(cs: &ConstraintSet, tag: EdgeTag) -> (Option<usize>, String) {
    match tag {
        EdgeTag::Row { row, side } => match cs.tags.get(row) {
            Some(t) => (t.joint, t.limit_name(side)),
            None => (None, format!("row_{row}")),
        },
        EdgeTag::XMin => (None, "x_min".into()),
        EdgeTag::Clip => (None, "unbounded".into()),
    }
}

fn check_shape(cs: &ConstraintSet) -> Result<(), SpaceError> {
    let expected = cs.points() * cs.m();
    for v in [&cs.alpha, &cs.beta, &cs.gamma, &cs.lo, &cs.hi] {
        if v.len() != expected {
            return Err(SpaceError::Shape { expected, got: v.len() });
        }
    }
    Ok(())
}

fn to_space_error(cs: &ConstraintSet, index: usize, e: PolygonError) -> SpaceError {
    let s = cs.s[index];
    match e {
        PolygonError::NotFinite { row } => {
            SpaceError::NotFinite { s, index, row, limit: edge_name(cs, EdgeTag::Row { row, side: Side::Upper }).1 }
        }
        PolygonError::Empty(EmptyPolygon { x, clash }) => SpaceError::Empty {
            s,
            index,
            x,
            clash: clash
                .into_iter()
                .map(|t| {
                    let (joint, limit) = edge_name(cs, t);
                    let (row, side) = match t {
                        EdgeTag::Row { row, side } => (Some(row), Some(side)),
                        _ => (None, None),
                    };
                    ClashingLimit { joint, limit, row, side }
                })
                .collect(),
        },
    }
}

/// The mobility space: one polygon per grid point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MobilitySpace {
    /// Grid, N points.
    pub s: Vec<f64>,
    /// The polygon at each point.
    pub polygons: Vec<Polygon>,
    /// Largest x = sd^2 with a non-empty polygon (eq. 14), `+inf` where no
    /// limit bounds it.
    pub x_max: Vec<f64>,
}

impl MobilitySpace {
    /// All polygons of a constraint set; the first empty one is an error that
    /// names s, the grid index and the clashing limits.
    pub fn build(cs: &ConstraintSet) -> Result<Self, SpaceError> {
        Self::build_with(cs, &mut PolygonBuilder::new())
    }

    /// As [`MobilitySpace::build`], with a given builder (its box sizes).
    pub fn build_with(cs: &ConstraintSet, builder: &mut PolygonBuilder) -> Result<Self, SpaceError> {
        check_shape(cs)?;
        let n = cs.points();
        let mut polygons = vec![Polygon::default(); n];
        let mut x_max = vec![0.0; n];
        builder.build_set(cs, &mut polygons, &mut x_max).map_err(|(i, e)| to_space_error(cs, i, e))?;
        Ok(Self { s: cs.s.clone(), polygons, x_max })
    }
}

/// The maximum velocity curve squared `x_L(s_i)` (eq. 14: the largest x with
/// a non-empty polygon) at every point, into `out` (resized to N); no
/// allocation per point.
pub fn max_velocity_curve(
    cs: &ConstraintSet,
    builder: &mut PolygonBuilder,
    out: &mut Vec<f64>,
) -> Result<(), SpaceError> {
    check_shape(cs)?;
    out.clear();
    out.resize(cs.points(), 0.0);
    builder.max_x_set(cs, out).map_err(|(i, e)| {
        out.clear();
        to_space_error(cs, i, e)
    })
}
