//! The time-optimal profile by extremals in the `(s, x = sd^2)` plane: the
//! seed's §5.2 construction (after Bobrow et al. 1985, Pfeiffer & Johanni
//! 1987, Slotine & Yang 1989) on a [`ConstraintSet`], under the discretisation
//! fixed in [`crate::solve`].
//!
//! # Discrete reading
//!
//! With `d_i = s_{i+1} - s_i` and `u_i = (x_{i+1} - x_i) / d_i`, the rows of
//! point `i` must hold at `(u_i, x_i)` (at the last point with
//! `(u_{N-2}, x_{N-1})`). At a point and a given `x` the rows leave an interval
//! `[u_min(x), u_max(x)]` of `u` (the polygon's horizontal cut); `u_min` is the
//! convex, `u_max` the concave piecewise-linear envelope of the rows' lines.
//!
//! - A *max-extremal* (forward) step is explicit:
//!   `x_{i+1} = x_i + d_i u_max_i(x_i)`, lowered to the maximum velocity curve
//!   (MVC) where it would pass it and where `u_min_i(x_i)` still allows that
//!   (a boundary arc along the MVC).
//! - A *min-extremal* (backward) step is implicit, eq. (23): the largest `x_i`
//!   with `((x_{i+1} - x_i) / d_i, x_i)` inside the rows of point `i`. Each row
//!   is linear in the one unknown `x_i`, so the set is an intersection of
//!   half-lines, computed exactly in one pass over the rows; at its top the
//!   row of `u_min` is active, whichever line of the envelope that is (the
//!   active line may change inside the step: nothing iterates, nothing
//!   chatters). This top is a concave piecewise-linear function of
//!   `x_{i+1}`; it is non-decreasing (the continuous reading's case) unless
//!   the active row has `d_i beta / alpha > 1` (see step 2 below).
//!
//! Optimality. Where every step is monotone, the construction gives the
//! pointwise largest admissible profile, the discrete time optimum. Where a
//! step is not, no profile is largest at every point: a larger `x_i` forces
//! a smaller `x_{i+1}`. The construction then gives the profile of the
//! controllable sets' tops with forward steps below them, which is also
//! what the reachability solver's greedy pass gives. The discrete optimum of
//! the time (a convex function of the x's) may be shorter there, by O(d) on
//! a fine grid: the plain eq. (23) curves, which this construction used
//! before, gave a feasible profile shorter by 1.5e-4 relative on one random
//! robot problem in 1000 (that problem's discrete optimum) and one longer by
//! 4.7e-3 on another (whose optimum is the profile given now), and profiles
//! shorter by up to 11 % on a synthetic grid on which every step falls (see
//! the tests).
//!
//! # Construction
//!
//! 1. The MVC `x_L(i)`: the largest `x` with a non-empty interval, an exact
//!    2-variable LP per point (Newton's method on the concave piecewise-linear
//!    `u_max - u_min`, which ends on the exact vertex in a few steps).
//! 2. The min-extremal from `(s_end, end_speed^2)` backward until it reaches
//!    the MVC. Where the plain step of eq. (23) is not monotone (the row
//!    that gives its top has `d_i beta / alpha > 1`, next to a zero of
//!    alpha, the seed's `A_i = 0` points: the largest `x_i` then *falls* as
//!    `x_{i+1}` grows, and taking the largest `x_i` at one point caps the
//!    point before it, so that the curve zig-zags below the optimum), the
//!    step takes instead the top of the backward controllable set: the
//!    largest `x_i` from which *some* `x_{i+1}` in `[lo_{i+1}, curve_{i+1}]`
//!    is reached, an exact 2-variable LP in `(x_i, x_{i+1})` over the rows of
//!    point i ([`crate::solve::lp2`]). `[lo_{i+1}, curve_{i+1}]` is a part of
//!    the set of points that lead on to the end known without an LP of its
//!    own: the step set of the `x_{i+2}` that the step at i+1 used. Where the
//!    plain step does not fall (everywhere on a fine grid away from those
//!    points) nothing changes, bit for bit; the LP is kept only where it
//!    gains more than [`CONTROLLABLE_GAIN_REL`]. Switching-point curves
//!    (step 3) are integrated the same way.
//! 3. The max-extremal from `(0, start_speed^2)` forward. Where it meets the
//!    backward curve from the end, the profile follows that curve; after a
//!    step that is a controllable-set top, whose next point may be out of
//!    reach, the profile takes forward steps `min(x_i + d_i u_max(x_i),
//!    curve_{i+1})` until it is back on the curve (every point up to the
//!    curve leads on, so this stays a motion; the same after a
//!    switching-point curve, which may then end below the MVC). Where it
//!    would leave the admissible region (even `u_min` would carry it over the
//!    MVC), the MVC ahead is searched for the next point at which the MVC is
//!    no longer a sink (§5.2: the switching point); from there a min-extremal
//!    runs backward until it meets the profile built so far, and a new
//!    max-extremal runs forward.
//!    Where a curve leaves the admissible region below instead (`x < x_lo`;
//!    next to zero-inertia points, where the discrete max-acceleration step
//!    is decreasing in x, even from the MVC), the sets of points from which
//!    the end can still be reached are computed once backward, and the
//!    max-extremal from the start is integrated again clipped to their top
//!    (see `clipped_curves`).
//! 4. The profile is the pointwise minimum of these curves and the MVC. A final
//!    check (and, where a junction of two curves is off by more than rounding,
//!    a documented repair that only lowers x) makes every grid point satisfy
//!    its rows under the discrete reading.
//!
//! A point of the MVC is a *sink* when even `u_min` at the MVC carries the
//! motion above the MVC at the next point; otherwise it is admissible (the MVC
//! itself can be followed: a boundary arc) or a *source* (the max-extremal
//! falls below it). The switching point is the first non-sink point after
//! the forward curve is stopped. Its kind is zero-inertia where a row that
//! bounds the MVC there has its `alpha` change sign (or vanish) (the seed's
//! `A_i = 0` saddle points), discontinuity where the MVC or its slope jumps,
//! tangent otherwise.
//!
//! Every step costs one pass over the rows of a point (and one LP where a
//! backward step falls): the solve is linear in N (the switching point search
//! only moves forward).

use crate::solve::profile::{Infeasible, Profile, SwitchKind, SwitchPoint};
use crate::space::constraints::{ConstraintSet, Rows, Side};

/// A row and the side of it that binds.
type RowSide = (usize, Side);

/// The extremal curves' output: the profile x(s) = sd^2 on the grid, the
/// extremals, the switching points.
type Curves = (Vec<f64>, Vec<Extremal>, Vec<SwitchPoint>);

/// Relative gap below which a curve's point counts as lying on the MVC. The
/// exact backward step and the MVC's Newton solve both end on the same vertex
/// up to a few ulps; a curve closer to the MVC than this is at it for every
/// purpose (the difference changes a duration by ~1e-12 relative).
pub const ON_MVC_REL: f64 = 1e-12;

/// A backward step whose top falls with `x_{i+1}` is replaced by the top of
/// the controllable set (step 2 of the construction) only where that lies
/// above the plain step's `x_i` by more than this (relative): the LP's vertex
/// and the step's half-line meet at the same point up to a few ulps where the
/// plain step is at the top already (two rows active at once), and a change
/// of ~1e-12 is no gain, only a different rounding.
pub const CONTROLLABLE_GAIN_REL: f64 = 1e-12;

/// Slack for two bounds on `x` that meet at one polygon vertex: a step landing
/// exactly on a corner gives a lower and an upper bound from two different rows
/// that are equal in exact arithmetic but can cross by rounding. Relative to
/// the size of `x`; far below any physical effect.
pub const VERTEX_SLACK_REL: f64 = 1e-12;

/// A grid point whose rows are violated by more than this (relative to the
/// row's scale, see [`row_excess`]) after the curves are assembled is
/// repaired by lowering `x`. Rounding alone gives ~1e-16 N (u is a difference
/// quotient of x); the discrete construction is exact otherwise, so only a
/// junction of two curves in the non-monotone neighbourhood of a
/// zero-inertia point (where `1 + d du/dx < 0`) can exceed it.
pub const REPAIR_REL: f64 = 1e-12;

/// Ulps of x by which `u_i = (x_{i+1} - x_i) / ds` is uncertain: the two
/// x's each carry a few ulps from the steps that made them, and their
/// difference loses nothing more. The check allows a row a slack of
/// `|alpha| * U_ROUND_ULPS * eps * (|x_i| + |x_{i+1}|) / ds` for it.
pub const U_ROUND_ULPS: f64 = 4.0;

/// How far below the exact set of step `i` a junction's `x_i` may lie and
/// still be lifted onto it in the final check: the intersection of two
/// integrated curves, each a sum of up to N rounded steps, is uncertain by
/// about N ulps (1e-10 relative at N = 10^6); 1e-8 leaves a margin and is
/// far below any physical effect.
pub const LIFT_REL: f64 = 1e-8;

/// A row counts as active at a grid point when its value is within this
/// (relative to the row's scale) of a bound. Rounding of the difference
/// quotient `u` is ~1e-16 N relative; 1e-9 is the check tolerance of the
/// result and far above that for any N up to 10^6.
pub const ACTIVE_REL: f64 = 1e-9;

/// A switching point is a discontinuity when the MVC's discrete slope changes
/// across it by more than this fraction of the sum of the two slopes' sizes.
/// On a smooth MVC the change is O(d) of the slope; a jump or a kink gives a
/// change of the slopes' own size (a ratio of order 1).
pub const KINK_RATIO: f64 = 0.5;

/// ... and by more than this fraction of the width of accelerations
/// `|u_min| + |u_max|` at the vertex: a smooth MVC near its extremum changes
/// slope by O(d x'') while a kink changes it by O(1) in u's units.
pub const KINK_U_FRACTION: f64 = 0.05;

/// To find the row that gives a positive lower bound `x_lo` of a point, the
/// u interval is cut this far (relative) below it, where it is empty: far
/// above the rounding of `x_lo` (a few ulps), far below the distance to the
/// next vertex of a polygon of a physical problem.
const LO_ROW_REL: f64 = 1e-6;

/// Where rounding stalls Newton's method a few ulps outside the exact MVC
/// vertex (`f` a few ulps below 0 and the step rounding to nothing), it moves
/// on by this many ulps of x: a relative change of ~1e-15, well inside
/// [`ON_MVC_REL`].
const NEWTON_ULPS: f64 = 4.0;

/// Which side of the polygons an extremal runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExtremalKind {
    /// Maximum acceleration `u_max(x)`, integrated forward.
    Max,
    /// Minimum acceleration `u_min(x)`, integrated backward (eq. 23).
    Min,
}

/// One integrated curve of the field of extremals (the seed's Fig. 11), as a
/// polyline in increasing s. It includes its parts above the final profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Extremal {
    /// Max- or min-extremal.
    pub kind: ExtremalKind,
    /// Path coordinate of the vertices.
    pub s: Vec<f64>,
    /// `x = sd^2` at the vertices.
    pub x: Vec<f64>,
}

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremalSolution {
    /// The time-optimal profile on the constraint set's grid.
    pub profile: Profile,
    /// The maximum velocity curve squared, `x_L(i)` (may be infinite where no
    /// row bounds the speed).
    pub mvc_x: Vec<f64>,
    /// Switching points, in increasing s.
    pub switch_points: Vec<SwitchPoint>,
    /// All integrated curves (the field of extremals).
    pub extremals: Vec<Extremal>,
    /// Per grid point the row (index into `tags`, side) that is active at
    /// `(u_i, x_i)`, if any; `None` where the point is a junction of two curves,
    /// on the MVC with slack in u, or at `x = 0`.
    pub active: Vec<Option<(usize, Side)>>,
}

/// No row index.
const NONE: usize = usize::MAX;

/// One backward step of a curve ([`Work::back_curve_step`]).
#[derive(Clone, Copy, Debug)]
struct BackStep {
    /// `x_i` of the curve.
    x: f64,
    /// Every `x_i` in `[lo, x]` leads on to where the curve leads (the lower
    /// end of the step set of the `x_{i+1}` the step used).
    lo: f64,
    /// The step is the top of a controllable set: from `x`, the curve's own
    /// `x_{i+1}` may be out of reach (only a lower one is reached), so a
    /// motion along the curve is found by a forward step from here
    /// ([`follow`]).
    top: bool,
}

/// The interval of u at one point and x, with the rows that give its ends.
#[derive(Clone, Copy, Debug)]
struct Cut {
    umin: f64,
    umax: f64,
    /// Row of `umin` (NONE if no row bounds u from below).
    kmin: usize,
    /// Row of `umax`.
    kmax: usize,
}

/// One row of one point for the u-interval passes: its u bounds at x are
/// `(lo - (beta x + gamma)) / alpha` and `(hi - (beta x + gamma)) / alpha`,
/// the lower end the smaller of the two for either sign of alpha (no
/// branch on the sign).
#[derive(Clone, Copy, Debug)]
struct URow {
    /// `1 / alpha` (NaN for a row in x only).
    r: f64,
    /// `beta`.
    b: f64,
    /// `gamma`.
    g: f64,
    /// Lower bound of the row.
    lo: f64,
    /// Upper bound of the row.
    hi: f64,
}

impl URow {
    /// The row's u interval at x (rounded as `(bound - (beta x + gamma)) /
    /// alpha`); both ends NaN for a row in x only.
    #[inline(always)]
    fn at(&self, x: f64) -> (f64, f64) {
        let t = self.b * x + self.g;
        let (p, q) = ((self.lo - t) * self.r, (self.hi - t) * self.r);
        // Rounding is monotone, so `lo <= hi` keeps `p <= q` for alpha > 0
        // and `p >= q` for alpha < 0.
        if p < q {
            (p, q)
        } else {
            (q, p)
        }
    }

    /// Slope d(bound)/dx of both u bounds.
    #[inline(always)]
    fn slope(&self) -> f64 {
        -self.b * self.r
    }
}

/// Precomputed data of a solve.
struct Work<'a> {
    cs: &'a ConstraintSet,
    m: usize,
    n: usize,
    /// `1 / alpha` per row entry (with the constraint set's other arrays, a
    /// [`URow`]). A row in x only (`alpha = 0`) has a NaN `1 / alpha`: both
    /// its u bounds are NaN, fail every comparison and drop out of every
    /// minimum and maximum, with no branch; its band of x is in `xlo` /
    /// `xl` instead.
    ur: Vec<f64>,
    /// Smallest admissible x per point (0 unless the rows forbid slow motion).
    xlo: Vec<f64>,
    /// The MVC, largest admissible x per point.
    xl: Vec<f64>,
    /// `(u_min, u_max)` at `x = xl` per point, from the MVC's last Newton
    /// step ([`UNKNOWN_CUT`] where it ended elsewhere): a curve on the MVC
    /// (a boundary arc, the sink test) needs no pass of its own there.
    xl_cut: Vec<(f64, f64)>,
}

/// No cut known (`u_min` is never NaN otherwise).
const UNKNOWN_CUT: (f64, f64) = (f64::NAN, f64::NAN);

/// The u interval at one x, with the positions (`i m + k`) of the rows
/// giving its ends (NONE where no row bounds that end).
#[derive(Clone, Copy, Debug)]
struct UCut {
    umin: f64,
    umax: f64,
    jmin: usize,
    jmax: usize,
}

/// Side of the row (by its alpha) that gives the lower end of the u interval.
fn lower_side(alpha: f64) -> Side {
    if alpha > 0.0 {
        Side::Lower
    } else {
        Side::Upper
    }
}

/// Side of the row (by its alpha) that gives the upper end of the u interval.
fn upper_side(alpha: f64) -> Side {
    if alpha > 0.0 {
        Side::Upper
    } else {
        Side::Lower
    }
}

/// How far row `k` of point `i` is outside its bounds at `(u, x)`, relative to
/// the row's scale `max(|alpha u|, |beta x|, |gamma|, |bound|)` (0 inside).
/// Returns the excess and the violated side.
pub fn row_excess(cs: &ConstraintSet, i: usize, k: usize, u: f64, x: f64) -> (f64, Side) {
    let o = i * cs.m() + k;
    let (a, b, g) = (cs.alpha[o] * u, cs.beta[o] * x, cs.gamma[o]);
    let v = a + b + g;
    let scale = a.abs().max(b.abs()).max(g.abs());
    let rel = |e: f64, bound: f64| {
        let sc = scale.max(if bound.is_finite() { bound.abs() } else { 0.0 });
        if e <= 0.0 {
            0.0
        } else if sc > 0.0 {
            e / sc
        } else {
            f64::INFINITY
        }
    };
    let up = rel(v - cs.hi[o], cs.hi[o]);
    let dn = rel(cs.lo[o] - v, cs.lo[o]);
    if up >= dn {
        (up, Side::Upper)
    } else {
        (dn, Side::Lower)
    }
}

fn fail(cs: &ConstraintSet, i: usize, row: Option<(usize, Side)>, reason: String) -> Infeasible {
    let (joint, limit) = match row {
        Some((k, side)) if k < cs.m() => (cs.tags[k].joint, cs.tags[k].limit_name(side)),
        _ => (None, String::from("x_min")),
    };
    let s = cs.s.get(i).copied().unwrap_or(f64::NAN);
    Infeasible { s, index: i, joint, limit, reason }
}

fn bad_input(reason: String) -> Infeasible {
    Infeasible { s: f64::NAN, index: 0, joint: None, limit: String::from("input"), reason }
}

impl<'a> Work<'a> {
    fn new(cs: &'a ConstraintSet) -> Result<Self, Infeasible> {
        let n = cs.points();
        let m = cs.m();
        if n < 2 {
            return Err(bad_input(format!("the grid needs at least 2 points, has {n}")));
        }
        let len = n * m;
        if [&cs.alpha, &cs.beta, &cs.gamma, &cs.lo, &cs.hi].iter().any(|v| v.len() != len) {
            return Err(bad_input(format!("row arrays must have N*m = {len} entries")));
        }
        for i in 0..n {
            if !cs.s[i].is_finite() || (i > 0 && cs.s[i] <= cs.s[i - 1]) {
                return Err(bad_input(format!("grid not finite and strictly increasing at index {i}")));
            }
        }
        // Malformed rows anywhere are reported first (in storage order). A
        // cheap screen (a counting loop the compiler vectorises), exact where
        // it passes: `v - v` is 0 for finite v and NaN otherwise, and
        // `hi - lo >= 0` fails exactly for NaN bounds, `lo > hi`, `lo = +inf`
        // and `hi = -inf`; their sum is >= 0 exactly when all hold.
        let (al, be, ga, lo, hi) = (&cs.alpha[..len], &cs.beta[..len], &cs.gamma[..len], &cs.lo[..len], &cs.hi[..len]);
        // The same pass stores `1 / alpha` (NaN for a row in x only).
        let mut bad = 0u64;
        let ur: Vec<f64> = (0..len)
            .map(|o| {
                #[allow(clippy::eq_op)] // `v - v` on purpose: 0 when finite, NaN otherwise
                let q = (al[o] - al[o]) + (be[o] - be[o]) + (ga[o] - ga[o]) + (hi[o] - lo[o]);
                bad += u64::from(!(q >= 0.0));
                if al[o] == 0.0 {
                    f64::NAN
                } else {
                    1.0 / al[o]
                }
            })
            .collect();
        if bad > 0 {
            Self::first_malformed(cs)?;
        }
        // The band of x of the rows in x only, per point; the first row that
        // depends on neither u nor x and is violated (reported point by
        // point below, before that point's other errors).
        let mut xlo = vec![0.0; n];
        let mut xl = vec![f64::INFINITY; n];
        let mut constant_bad: Option<(usize, usize, Side)> = None;
        for i in 0..n {
            let r = i * m..(i + 1) * m;
            let (al, be, ga, lo_, hi_) =
                (&cs.alpha[r.clone()], &cs.beta[r.clone()], &cs.gamma[r.clone()], &cs.lo[r.clone()], &cs.hi[r]);
            let (mut xa, mut xb) = (0.0f64, f64::INFINITY);
            for k in 0..m {
                if al[k] != 0.0 {
                    continue;
                }
                let (b, g, lo, hi) = (be[k], ga[k], lo_[k], hi_[k]);
                if b != 0.0 {
                    // (An infinite bound, as the missing lower bound of a
                    // speed row, divides to an infinity of known sign: no
                    // division needed.)
                    let over = |v: f64| {
                        if v.is_infinite() {
                            if b > 0.0 {
                                v
                            } else {
                                -v
                            }
                        } else {
                            v / b
                        }
                    };
                    let (l, h) = if b > 0.0 { (over(lo - g), over(hi - g)) } else { (over(hi - g), over(lo - g)) };
                    if l > xa {
                        xa = l;
                    }
                    if h < xb {
                        xb = h;
                    }
                } else if (g < lo || g > hi) && constant_bad.is_none() {
                    constant_bad = Some((i, k, if g < lo { Side::Lower } else { Side::Upper }));
                }
            }
            xlo[i] = xa;
            xl[i] = xb;
        }
        let mut w = Work { cs, m, n, ur, xlo, xl, xl_cut: vec![UNKNOWN_CUT; n] };
        for i in 0..n {
            if let Some((p, k, side)) = constant_bad {
                if p == i {
                    return Err(fail(
                        cs,
                        i,
                        Some((k, side)),
                        "a row that does not depend on u or x is violated".into(),
                    ));
                }
            }
            let (lo, hi, at_hi) = w.mvc_point(i)?;
            w.xl_cut[i] = at_hi;
            w.xlo[i] = lo;
            w.xl[i] = hi;
        }
        Ok(w)
    }

    /// The first malformed row entry (non-finite coefficient, NaN bound, or
    /// lower bound above upper), in storage order.
    fn first_malformed(cs: &ConstraintSet) -> Result<(), Infeasible> {
        let m = cs.m();
        let all = cs.alpha.iter().zip(&cs.beta).zip(&cs.gamma).zip(&cs.lo).zip(&cs.hi).enumerate();
        for (o, ((((&a, &b), &g), &lo), &hi)) in all {
            let ok = (a * 0.0 + b * 0.0 + g * 0.0 == 0.0) & (lo < f64::INFINITY) & (hi > f64::NEG_INFINITY);
            if !ok {
                let (i, k) = (o / m, o % m);
                return Err(fail(cs, i, Some((k, Side::Upper)), "row coefficients must be finite".into()));
            }
            if lo > hi {
                let (i, k) = (o / m, o % m);
                return Err(fail(cs, i, Some((k, Side::Lower)), "row has lower bound above upper bound".into()));
            }
        }
        Ok(())
    }

    /// The rows in u of point i and the position of the first.
    #[inline(always)]
    fn urows_of(&self, i: usize) -> (impl Iterator<Item = URow> + '_, usize) {
        let (a, e) = (i * self.m, (i + 1) * self.m);
        let cs = self.cs;
        let rows = self.ur[a..e].iter().zip(&cs.beta[a..e]).zip(&cs.gamma[a..e]).zip(&cs.lo[a..e]).zip(&cs.hi[a..e]);
        (rows.map(|((((&r, &b), &g), &lo), &hi)| URow { r, b, g, lo, hi }), a)
    }

    /// The row in u at position j.
    #[inline(always)]
    fn urow(&self, j: usize) -> URow {
        let cs = self.cs;
        URow { r: self.ur[j], b: cs.beta[j], g: cs.gamma[j], lo: cs.lo[j], hi: cs.hi[j] }
    }

    /// The u interval at point i and x with the positions of its end rows:
    /// one pass over the rows.
    #[inline]
    fn ucut(&self, i: usize, x: f64) -> UCut {
        let (rows, base) = self.urows_of(i);
        let mut c = UCut { umin: f64::NEG_INFINITY, umax: f64::INFINITY, jmin: NONE, jmax: NONE };
        for (j, row) in rows.enumerate() {
            let (l, h) = row.at(x);
            if l > c.umin {
                c.umin = l;
                c.jmin = base + j;
            }
            if h < c.umax {
                c.umax = h;
                c.jmax = base + j;
            }
        }
        c
    }

    /// The row (index into `tags`) of a position `i m + k`.
    #[inline]
    fn key(&self, j: usize) -> usize {
        if j == NONE {
            NONE
        } else {
            j % self.m
        }
    }

    /// The u interval at point i and x, with the rows that give its ends.
    fn cut(&self, i: usize, x: f64) -> Cut {
        let c = self.ucut(i, x);
        Cut { umin: c.umin, umax: c.umax, kmin: self.key(c.jmin), kmax: self.key(c.jmax) }
    }

    /// [`Work::cut_values`], from [`Work::xl_cut`] where x is on the MVC.
    #[inline]
    fn cut_values_at(&self, i: usize, x: f64) -> (f64, f64) {
        let c = self.xl_cut[i];
        if x == self.xl[i] && !c.0.is_nan() {
            c
        } else {
            self.cut_values(i, x)
        }
    }

    /// `(u_min, u_max)` at point i and x without the rows: a branch-free
    /// pass over the rows (a NaN bound, from a row in x only at an infinite
    /// x, fails every comparison and drops out).
    #[inline]
    fn cut_values(&self, i: usize, x: f64) -> (f64, f64) {
        let (rows, _) = self.urows_of(i);
        let (mut umin, mut umax) = (f64::NEG_INFINITY, f64::INFINITY);
        for row in rows {
            let (l, h) = row.at(x);
            umin = if l > umin { l } else { umin };
            umax = if h < umax { h } else { umax };
        }
        (umin, umax)
    }

    /// The band `[xa, xb]` of the rows in x only at point i, with the rows
    /// giving its ends (for error messages; [`Work::new`] computes the band
    /// itself in its pass over the rows).
    fn x_band(&self, i: usize) -> (f64, f64, usize, Side, usize) {
        let cs = self.cs;
        let (mut xa, mut xb) = (0.0f64, f64::INFINITY);
        let (mut ka, mut kb, mut side_a) = (NONE, NONE, Side::Lower);
        let r = cs.rows(i);
        for k in 0..self.m {
            let (a, b, g, lo, hi) = (r.alpha[k], r.beta[k], r.gamma[k], r.lo[k], r.hi[k]);
            if a != 0.0 || b == 0.0 {
                continue;
            }
            let (l, h, ls) = if b > 0.0 {
                ((lo - g) / b, (hi - g) / b, Side::Lower)
            } else {
                ((hi - g) / b, (lo - g) / b, Side::Upper)
            };
            if l > xa {
                xa = l;
                ka = k;
                side_a = ls;
            }
            if h < xb {
                xb = h;
                kb = k;
            }
        }
        (xa, xb, ka, side_a, kb)
    }

    /// `[x_lo, x_L]` at point i: the admissible x (a non-empty u interval).
    /// Rows in x only give a band directly (computed in [`Work::new`]); for
    /// the others `f(x) = u_max(x) - u_min(x)` is concave piecewise linear
    /// and Newton's method from outside its root lands on the exact vertex
    /// (every line of a concave PL function lies above it, so each step
    /// stays outside the admissible set and picks a new line).
    fn mvc_point(&self, i: usize) -> Result<(f64, f64, (f64, f64)), Infeasible> {
        let cs = self.cs;
        let (xa, xb) = (self.xlo[i], self.xl[i]);
        if xa > xb {
            let (_, _, ka, side_a, kb) = self.x_band(i);
            let xb_side = |k: usize| -> Side {
                if cs.beta[i * self.m + k] > 0.0 {
                    Side::Upper
                } else {
                    Side::Lower
                }
            };
            let row = if kb != NONE { Some((kb, xb_side(kb))) } else { Some((ka, side_a)) };
            return Err(fail(cs, i, row, "no speed x >= 0 satisfies the speed rows".into()));
        }
        let (rows, base) = self.urows_of(i);
        let f = |x: f64| {
            let (umin, umax) = self.cut_values(i, x);
            umax - umin
        };
        let empty = |x: f64| -> Infeasible {
            let c = self.cut(i, x);
            let row = self.closing_of(i, x, &c);
            fail(cs, i, row, format!("no acceleration satisfies all limits at any speed (checked from sd^2 = {x:.6e})"))
        };
        // Upper end: Newton from the top of the band where it is bounded,
        // else from where the asymptotes of u_max and u_min cross.
        let mut x = xb;
        let (mut umin0, mut umax0) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut first = None;
        if x.is_finite() {
            // One pass: the cut at the top of the band (Newton's first step),
            // and whether every row holds at rest (`lo <= gamma <= hi`): then
            // each row's u interval at x = 0 contains 0 (`lo - gamma <= 0 <=
            // hi - gamma` exactly, and the product with 1 / alpha keeps the
            // signs), so f(0) >= 0 without a pass of its own.
            let mut c = UCut { umin: f64::NEG_INFINITY, umax: f64::INFINITY, jmin: NONE, jmax: NONE };
            let mut rest = true;
            for (j, row) in rows.enumerate() {
                let (l, h) = row.at(x);
                if l > c.umin {
                    c.umin = l;
                    c.jmin = base + j;
                }
                if h < c.umax {
                    c.umax = h;
                    c.jmax = base + j;
                }
                rest &= (row.lo <= row.g) & (row.g <= row.hi);
            }
            if rest {
                (umin0, umax0) = (0.0, 0.0);
            } else {
                (umin0, umax0) = self.cut_values(i, 0.0);
            }
            first = Some(c);
        } else {
            // Asymptotic lines of u_max (least slope, then least intercept) and u_min.
            let (mut su, mut pu, mut sl, mut pl) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
            for row in rows {
                let q = row.slope();
                let (pl_k, pu_k) = row.at(0.0);
                if pl_k > umin0 {
                    umin0 = pl_k;
                }
                if pu_k < umax0 {
                    umax0 = pu_k;
                }
                if pu_k.is_finite() && (q < su || (q == su && pu_k < pu)) {
                    su = q;
                    pu = pu_k;
                }
                if pl_k.is_finite() && (q > sl || (q == sl && pl_k > pl)) {
                    sl = q;
                    pl = pl_k;
                }
            }
            if !(su.is_finite() && sl.is_finite()) {
                // u is unbounded on one side: any x in the band.
                return Ok((xa, xb, UNKNOWN_CUT));
            }
            let sigma = su - sl;
            let d0 = pu - pl;
            if sigma > 0.0 || (sigma == 0.0 && d0 >= 0.0) {
                // f is non-decreasing and ends >= 0: the speed is unlimited.
                let fa = f(xa);
                let lo = if fa >= 0.0 {
                    xa
                } else {
                    self.newton(i, xa, f64::INFINITY, true, None).ok_or_else(|| empty(xa))?.0
                };
                return Ok((lo, f64::INFINITY, UNKNOWN_CUT));
            }
            if sigma >= 0.0 {
                return Err(empty(xa));
            }
            x = d0 / -sigma;
            if x < xa {
                return Err(empty(xa));
            }
        }
        let (hi, at_hi) = self.newton(i, x, xa, false, first).ok_or_else(|| empty(xa))?;
        let fa = if xa == 0.0 { umax0 - umin0 } else { f(xa) };
        let lo = if fa >= 0.0 { xa } else { self.newton(i, xa, hi, true, None).ok_or_else(|| empty(xa))?.0 };
        Ok((lo, hi, at_hi))
    }

    /// Newton on `f = u_max - u_min` at point i from `x` towards `stop`
    /// (leftwards if `rising` is false): the first x with `f >= 0`, or None
    /// if there is none before `stop`, with `(u_min, u_max)` there where
    /// known. `first` is the cut at `x` where the caller has it already.
    fn newton(
        &self,
        i: usize,
        mut x: f64,
        stop: f64,
        rising: bool,
        mut first: Option<UCut>,
    ) -> Option<(f64, (f64, f64))> {
        // A concave PL function with p lines has at most p vertices; each step
        // passes at least one of them.
        let max_iter = 2 * self.m + 8;
        for _ in 0..max_iter {
            let c = first.take().unwrap_or_else(|| self.ucut(i, x));
            let fx = c.umax - c.umin;
            if fx >= 0.0 || c.jmin == NONE || c.jmax == NONE {
                return Some((x, (c.umin, c.umax)));
            }
            let sigma = self.urow(c.jmax).slope() - self.urow(c.jmin).slope();
            if (rising && sigma <= 0.0) || (!rising && sigma >= 0.0) {
                return None;
            }
            let mut x1 = x - fx / sigma;
            // Rounding can leave f a few ulps below 0 at the exact vertex:
            // step on by a few ulps (the vertex is then within ON_MVC_REL).
            let ulp = NEWTON_ULPS * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE);
            if !rising && x1 >= x {
                x1 = x - ulp;
            }
            if rising && x1 <= x {
                x1 = x + ulp;
            }
            if (!rising && x1 < stop) || (rising && x1 > stop) {
                // The line through the active pieces lies above f: no root in range.
                let (umin, umax) = self.cut_values(i, stop);
                return if umax - umin >= 0.0 { Some((stop, (umin, umax))) } else { None };
            }
            x = x1;
        }
        Some((x, UNKNOWN_CUT))
    }

    /// The row that closes the way at point i and x for the interval `c`:
    /// an x-only row violated at x, else the one of the two rows at the ends
    /// of the (empty) interval that the state pushes harder (larger
    /// `|beta x + gamma|`).
    fn closing_of(&self, i: usize, x: f64, c: &Cut) -> Option<(usize, Side)> {
        let cs = self.cs;
        let o = i * self.m;
        for k in 0..self.m {
            if cs.alpha[o + k] == 0.0 {
                let v = cs.beta[o + k] * x + cs.gamma[o + k];
                if v > cs.hi[o + k] {
                    return Some((k, Side::Upper));
                }
                if v < cs.lo[o + k] {
                    return Some((k, Side::Lower));
                }
            }
        }
        let push = |k: usize| (cs.beta[o + k] * x + cs.gamma[o + k]).abs();
        match (c.kmin, c.kmax) {
            (NONE, NONE) => None,
            (k, NONE) => Some((k, lower_side(cs.alpha[o + k]))),
            (NONE, k) => Some((k, upper_side(cs.alpha[o + k]))),
            (a, b) => {
                if push(b) >= push(a) {
                    Some((b, upper_side(cs.alpha[o + b])))
                } else {
                    Some((a, lower_side(cs.alpha[o + a])))
                }
            }
        }
    }

    /// The set of `x_i` from which the step to `x_{i+1} = y` satisfies the
    /// rows of point i at `((y - x_i) / d_i, x_i)`, and, for the last interval,
    /// the rows of point N-1 at `((y - x_i) / d_i, y)`: an interval, exact,
    /// one pass (each row is linear in x_i). Also bounded by `[x_lo, x_L]` of
    /// point i. Returns `(lo, hi)`, possibly empty (`lo > hi`), and the rows
    /// giving the two ends.
    fn step_set(&self, i: usize, y: f64) -> (f64, f64, (usize, Side), (usize, Side)) {
        let cs = self.cs;
        let d = cs.s[i + 1] - cs.s[i];
        let invd = 1.0 / d;
        let mut xa = self.xlo[i];
        let mut xb = self.xl[i];
        let (mut ra, mut rb) = ((NONE, Side::Lower), (NONE, Side::Upper));
        let mut apply = |c1: f64, c0: f64, lo: f64, hi: f64, k: usize| {
            // lo <= c1 x + c0 <= hi
            if c1 > 0.0 {
                let ic = 1.0 / c1;
                let (l, h) = ((lo - c0) * ic, (hi - c0) * ic);
                if l > xa {
                    xa = l;
                    ra = (k, Side::Lower);
                }
                if h < xb {
                    xb = h;
                    rb = (k, Side::Upper);
                }
            } else if c1 < 0.0 {
                let ic = 1.0 / c1;
                let (l, h) = ((hi - c0) * ic, (lo - c0) * ic);
                if l > xa {
                    xa = l;
                    ra = (k, Side::Upper);
                }
                if h < xb {
                    xb = h;
                    rb = (k, Side::Lower);
                }
            } else if c0 < lo || c0 > hi {
                xa = f64::INFINITY;
                ra = (k, if c0 < lo { Side::Lower } else { Side::Upper });
            }
        };
        let rows = |p: usize| {
            let r = p * self.m..(p + 1) * self.m;
            let (a, b, g) = (&cs.alpha[r.clone()], &cs.beta[r.clone()], &cs.gamma[r.clone()]);
            a.iter().zip(b).zip(g).zip(&cs.lo[r.clone()]).zip(&cs.hi[r]).enumerate()
        };
        for (k, ((((&a, &b), &g), &lo), &hi)) in rows(i) {
            let c1 = b - a * invd;
            let c0 = a * y * invd + g;
            apply(c1, c0, lo, hi, k);
        }
        if i + 2 == self.n {
            for (k, ((((&a, &b), &g), &lo), &hi)) in rows(i + 1) {
                let c1 = -a * invd;
                let c0 = a * y * invd + b * y + g;
                apply(c1, c0, lo, hi, k);
            }
        }
        (xa, xb, ra, rb)
    }

    /// The min-extremal step backward from `x_{i+1} = y` (eq. 23): the largest
    /// admissible `x_i`, or None (with the closing row) if no `x_i` reaches y.
    #[cfg(test)]
    fn back_step(&self, i: usize, y: f64) -> Result<f64, (usize, Side)> {
        self.plain_step(i, y).map(|(_, xb, _)| xb)
    }

    /// [`Work::back_step`] with the whole step set: `(x_a, x_b, row of x_b)`,
    /// `x_a <= x_b`.
    #[inline]
    fn plain_step(&self, i: usize, y: f64) -> Result<(f64, f64, RowSide), RowSide> {
        let (xa, xb, ra, rb) = self.step_set(i, y);
        if xa <= xb {
            Ok((xa, xb, rb))
        } else if xa - xb <= VERTEX_SLACK_REL * xb.abs().max(y.abs()) {
            let xb = xb.max(0.0);
            Ok((xa.min(xb), xb, rb))
        } else if ra.0 == NONE {
            // The step set's lower end is x_lo of point i (no row of the step
            // itself): name the row that forbids slower motion there.
            Err(self.lo_row(i).unwrap_or(ra))
        } else {
            Err(ra)
        }
    }

    /// Whether the top of the step set of point i falls as `y = x_{i+1}`
    /// grows, where row `rb` gives it (see [`Work::step_set`]). Row k bounds
    /// `x_i` by `(bound - alpha y / d - gamma) / (beta - alpha / d)`, of slope
    /// `-(alpha / d) / (beta - alpha / d)` in y: negative exactly when
    /// `alpha (beta - alpha / d) > 0`, i.e. `d beta / alpha > 1` (the
    /// condition of the reachability module's optimality note, next to a zero
    /// of alpha). The MVC (`rb` NONE) and rows in x only do not fall. Never
    /// for the last interval, whose `y` is the end point's x itself.
    #[inline]
    fn top_falls(&self, i: usize, rb: (usize, Side)) -> bool {
        if rb.0 == NONE || i + 2 >= self.n {
            return false;
        }
        let cs = self.cs;
        let o = i * self.m + rb.0;
        let a = cs.alpha[o] / (cs.s[i + 1] - cs.s[i]);
        a * (cs.beta[o] - a) > 0.0
    }

    /// The backward step of a curve at point i from `y = x_{i+1}` (step 2 of
    /// the construction): the plain step of eq. (23) where its top does not
    /// fall with y; where it does ([`Work::top_falls`]), the top of the set of
    /// `x_i` from which some `x_{i+1}` in `[y_lo, y]` is reached, a
    /// 2-variable LP over the rows of point i in `(x_i, x_{i+1})`
    /// ([`Work::step_top`]), kept where it is higher by more than
    /// [`CONTROLLABLE_GAIN_REL`]. Every `x_{i+1}` in `[y_lo, y]` must lead on
    /// to where the curve leads. Returns the step and the row closing the way
    /// where no `x_i` reaches y.
    #[inline]
    fn back_curve_step(
        &self,
        i: usize,
        y: f64,
        y_lo: f64,
        planes: &mut Vec<crate::solve::lp2::HalfPlane>,
    ) -> Result<BackStep, (usize, Side)> {
        let (xa, xb, rb) = self.plain_step(i, y)?;
        if y_lo < y && self.top_falls(i, rb) {
            if let Some((xt, yt)) = self.step_top(i, y_lo, y, planes) {
                if xt > xb + CONTROLLABLE_GAIN_REL * xb.abs().max(y.abs()) {
                    // Every x_i of the step set of yt reaches yt, inside [y_lo, y].
                    let lo = match self.plain_step(i, yt) {
                        Ok((la, _, _)) => la.min(xt),
                        Err(_) => xt,
                    };
                    return Ok(BackStep { x: xt, lo, top: true });
                }
            }
        }
        Ok(BackStep { x: xb, lo: xa, top: false })
    }

    /// The largest `x_i` in `[x_lo, x_L]` of point i with some `x_{i+1}` in
    /// `[y_lo, y_hi]` such that the rows of point i hold at
    /// `((x_{i+1} - x_i) / d_i, x_i)`, and such an `x_{i+1}`: an exact
    /// 2-variable LP ([`crate::solve::lp2`]). None if there is none (or it is
    /// unbounded).
    fn step_top(
        &self,
        i: usize,
        y_lo: f64,
        y_hi: f64,
        planes: &mut Vec<crate::solve::lp2::HalfPlane>,
    ) -> Option<(f64, f64)> {
        use crate::solve::lp2::{self, HalfPlane, Outcome};
        let cs = self.cs;
        let d = cs.s[i + 1] - cs.s[i];
        let o = i * self.m;
        planes.clear();
        // lo <= (beta - alpha / d) x + (alpha / d) y + gamma <= hi.
        for k in 0..self.m {
            let a = cs.alpha[o + k] / d;
            let (c, g) = ([cs.beta[o + k] - a, a], cs.gamma[o + k]);
            planes.push(HalfPlane { a: c, b: cs.hi[o + k] - g });
            planes.push(HalfPlane { a: [-c[0], -c[1]], b: g - cs.lo[o + k] });
        }
        match lp2::maximise([1.0, 0.0], planes, [self.xlo[i], y_lo], [self.xl[i], y_hi], &[]) {
            Outcome::Optimal { p, .. } => Some((p[0], p[1])),
            _ => None,
        }
    }

    /// The row that gives the lower bound `x_lo` of point i where the limits
    /// forbid slow motion there (`x_lo > 0`): the one that closes the u
    /// interval just below it. None where `x_lo = 0`.
    fn lo_row(&self, i: usize) -> Option<(usize, Side)> {
        let xlo = *self.xlo.get(i)?;
        if xlo <= 0.0 {
            return None;
        }
        let below = xlo * (1.0 - LO_ROW_REL);
        let c = self.cut(i, below);
        self.closing_of(i, below, &c)
    }

    /// Whether the MVC at point k is a sink: even `u_min` at the MVC carries
    /// the motion above the MVC at k+1.
    fn sink(&self, k: usize) -> bool {
        let d = self.cs.s[k + 1] - self.cs.s[k];
        let (umin, _) = self.cut_values_at(k, self.xl[k]);
        self.xl[k] + d * umin > self.xl[k + 1]
    }

    /// The kind of the switching point at grid index k (see the module docs).
    fn classify(&self, k: usize) -> SwitchKind {
        let cs = self.cs;
        let n = self.n;
        let m = self.m;
        let xk = self.xl[k];
        let c = self.cut(k, xk);
        // Rows bounding the MVC at k: the rows at the ends of the cut and
        // the rows in x only that are tight there.
        let mut bounding = [NONE; 2];
        bounding[0] = c.kmin;
        bounding[1] = c.kmax;
        let a = |i: usize, r: usize| cs.alpha[i * m + r];
        let changes = |r: usize| {
            let lo = k.saturating_sub(1);
            let hi = (k + 1).min(n - 1);
            let mut any_nonzero = false;
            let mut sign = 0.0f64;
            let mut zero = false;
            for i in lo..=hi {
                let v = a(i, r);
                if v == 0.0 {
                    zero = true;
                    continue;
                }
                any_nonzero = true;
                if sign != 0.0 && v.signum() != sign {
                    return true;
                }
                sign = v.signum();
            }
            zero && any_nonzero
        };
        for &r in bounding.iter().filter(|&&r| r != NONE) {
            if changes(r) {
                return SwitchKind::ZeroInertia;
            }
        }
        let o = k * m;
        for r in 0..m {
            if cs.alpha[o + r] == 0.0 {
                let o = k * m + r;
                let v = cs.beta[o] * xk + cs.gamma[o];
                let tight = (cs.hi[o] - v).min(v - cs.lo[o]) <= ACTIVE_REL * v.abs().max(cs.gamma[o].abs());
                if tight && changes(r) {
                    return SwitchKind::ZeroInertia;
                }
            }
        }
        if k >= 1 && k + 1 < n && xk.is_finite() {
            let s1 = (xk - self.xl[k - 1]) / (cs.s[k] - cs.s[k - 1]);
            let s2 = (self.xl[k + 1] - xk) / (cs.s[k + 1] - cs.s[k]);
            if s1.is_finite() && s2.is_finite() {
                let jump = (s2 - s1).abs();
                let uw = [c.umin, c.umax].iter().filter(|v| v.is_finite()).map(|v| v.abs()).sum::<f64>();
                if jump > KINK_RATIO * (s1.abs() + s2.abs()) && jump > KINK_U_FRACTION * uw {
                    return SwitchKind::Discontinuity;
                }
            }
        }
        SwitchKind::Tangent
    }
}

fn row_name(cs: &ConstraintSet, r: Option<(usize, Side)>) -> String {
    match r {
        Some((k, side)) if k < cs.m() => {
            let t = &cs.tags[k];
            match t.joint {
                Some(j) => format!("{} of joint {j}", t.limit_name(side)),
                None => t.limit_name(side),
            }
        }
        _ => String::from("x >= 0"),
    }
}

/// The time-optimal profile on `cs` from path speed `start_speed` at `s_0` to
/// `end_speed` at `s_end`, by extremals (see the module docs); `Infeasible`
/// names where and which row closes the way (also for malformed input, with
/// `limit = "input"`).
pub fn solve(cs: &ConstraintSet, start_speed: f64, end_speed: f64) -> Result<ExtremalSolution, Infeasible> {
    if !(start_speed.is_finite() && start_speed >= 0.0 && end_speed.is_finite() && end_speed >= 0.0) {
        return Err(bad_input(format!("start and end speed must be finite and >= 0 (got {start_speed}, {end_speed})")));
    }
    let w = Work::new(cs)?;
    let n = w.n;
    let s = &cs.s;
    let x0 = start_speed * start_speed;
    let x1 = end_speed * end_speed;
    for (i, xv, what) in [(0, x0, "start"), (n - 1, x1, "end")] {
        if xv > w.xl[i] || xv < w.xlo[i] {
            let c = w.cut(i, xv);
            let row = w.closing_of(i, xv, &c);
            let bound = if xv > w.xl[i] { w.xl[i] } else { w.xlo[i] };
            return Err(fail(
                cs,
                i,
                row,
                format!(
                    "the {what} speed {:.6} is outside the admissible range (sd^2 = {xv:.6e} vs bound {bound:.6e}, {})",
                    xv.sqrt(),
                    row_name(cs, row)
                ),
            ));
        }
    }
    let (mut x, extremals, mut switch_points) = match extremal_curves(&w, x0, x1, start_speed, end_speed) {
        Ok(c) => c,
        // The construction above gives up where a curve leaves the admissible
        // region below (x < x_lo, e.g. a max-extremal from a switching point
        // next to a zero-inertia point) or cannot brake onto a switching
        // point over it; the clipped construction decides such problems
        // exactly. Its error is reported where the first names no joint.
        Err(e) => match clipped_curves(&w, x0, x1) {
            Ok(c) => c,
            Err(f) => return Err(if e.joint.is_some() || f.joint.is_none() { e } else { f }),
        },
    };
    // 4. Check every step under the discrete reading; repair by lowering x
    //    (backward, so that a lowered x_i is checked again in step i-1).
    let mut active = vec![None; n];
    let mut near = vec![0.0; cs.m()];
    let u_of = |x: &[f64], i: usize| (x[i + 1] - x[i]) / (s[i + 1] - s[i]);
    // The rounding error of u_i = (x_{i+1} - x_i) / ds: a few ulps of the
    // x's, divided by ds. On fine grids (ds ~ 1e-5) it is far above
    // REPAIR_REL relative to the rows, and must not count as a violation.
    let u_err = |x: &[f64], i: usize| U_ROUND_ULPS * f64::EPSILON * (x[i].abs() + x[i + 1].abs()) / (s[i + 1] - s[i]);
    let last = scan(cs, n - 1, u_of(&x, n - 2), u_err(&x, n - 2), x[n - 1], &mut near);
    active[n - 1] = last.active;
    for i in (0..n - 1).rev() {
        let mut sc = scan(cs, i, u_of(&x, i), u_err(&x, i), x[i], &mut near);
        let mut excess = sc.excess;
        if i + 2 == n {
            excess = excess.max(last.excess);
        }
        if excess > REPAIR_REL {
            let (xa, xb, ra, _) = w.step_set(i, x[i + 1]);
            let ok = xa <= xb + VERTEX_SLACK_REL * xb.abs().max(x[i + 1].abs());
            // x_i below the step set cannot be mended by lowering it; when it
            // is below by no more than the rounding that curves integrated
            // over many fine steps carry (LIFT_REL), it is lifted onto the set
            // (the step before is checked next and mended in turn).
            let slack = LIFT_REL * xa.abs().max(x[i + 1].abs());
            if i == 0 || !ok || x[i] < xa - slack {
                let ra = if ra.0 == NONE { w.lo_row(i).unwrap_or(ra) } else { ra };
                let row = sc.worst.or(last.worst.filter(|_| i + 2 == n)).or(Some(ra));
                return Err(fail(
                    cs,
                    i,
                    row,
                    format!("the curves cannot be joined here within the limits ({})", row_name(cs, row)),
                ));
            }
            x[i] = xb.min(x[i]).max(xa);
            sc = scan(cs, i, u_of(&x, i), u_err(&x, i), x[i], &mut near);
        }
        active[i] = sc.active;
    }
    switch_points.sort_by(|a, b| a.s.total_cmp(&b.s));
    Ok(ExtremalSolution { profile: Profile { s: s.clone(), x }, mvc_x: w.xl, switch_points, extremals, active })
}

/// One curve of the field: an optional first vertex, the vertices `(s, x)`,
/// an optional last one (each vector allocated once, at its size).
fn curve(kind: ExtremalKind, head: Option<(f64, f64)>, s: &[f64], x: &[f64], tail: Option<(f64, f64)>) -> Extremal {
    let len = s.len() + usize::from(head.is_some()) + usize::from(tail.is_some());
    let (mut cs, mut cx) = (Vec::with_capacity(len), Vec::with_capacity(len));
    if let Some((a, b)) = head {
        cs.push(a);
        cx.push(b);
    }
    cs.extend_from_slice(s);
    cx.extend_from_slice(x);
    if let Some((a, b)) = tail {
        cs.push(a);
        cx.push(b);
    }
    Extremal { kind, s: cs, x: cx }
}

/// Steps 2 and 3 of the construction (see the module docs): the profile
/// (before the final check), the curves and the switching points.
fn extremal_curves(w: &Work, x0: f64, x1: f64, start_speed: f64, end_speed: f64) -> Result<Curves, Infeasible> {
    let cs = w.cs;
    let n = w.n;
    let s = &cs.s;
    let mut x = w.xl.clone();
    let mut extremals: Vec<Extremal> = Vec::new();
    let mut switch_points: Vec<SwitchPoint> = Vec::new();

    // 2. Min-extremal from the end, backward until it reaches the MVC.
    x[n - 1] = x1;
    let mut bend_from = 0usize;
    // The end curve is x[first..] once it is integrated.
    let mut first = n - 1;
    // Per point, whether the step of the backward curve stored there is the
    // top of a controllable set (BackStep::top); scratch of those LPs.
    let mut top = vec![false; n];
    let mut any_top = false;
    let mut planes = Vec::new();
    {
        let mut k = n - 1;
        // Every x in [y_lo, x[k]] leads on to the end.
        let mut y_lo = x1;
        while k > 0 {
            let i = k - 1;
            match w.back_curve_step(i, x[k], y_lo, &mut planes) {
                Err(row) => {
                    if k == n - 1 {
                        return Err(fail(
                            cs,
                            n - 1,
                            Some(row),
                            format!("the end speed cannot be reached in the last step ({})", row_name(cs, Some(row))),
                        ));
                    }
                    bend_from = k;
                    break;
                }
                Ok(st) => {
                    let xi = st.x;
                    x[i] = xi;
                    top[i] = st.top;
                    any_top |= st.top;
                    y_lo = st.lo;
                    first = i;
                    if xi >= w.xl[i] * (1.0 - ON_MVC_REL) {
                        bend_from = i;
                        break;
                    }
                }
            }
            k -= 1;
        }
    }
    extremals.push(curve(ExtremalKind::Min, None, &s[first..], &x[first..], None));

    // 3. Max-extremals forward, switching points, min-extremals backward.
    if bend_from == 0 && x0 > x[0] * (1.0 + ON_MVC_REL) {
        return Err(fail(
            cs,
            0,
            None,
            format!(
                "the start speed {:.6} is too high to brake to the end speed in time (at most {:.6})",
                start_speed,
                x[0].sqrt()
            ),
        ));
    }
    x[0] = x0;
    let mut i0 = 0usize;
    // Where the max-extremal meets the end curve.
    let meet;
    'outer: loop {
        // The max-extremal is x[i0..=j] as it is integrated (and the point
        // where it meets the end curve).
        let mut j = i0;
        let blocked;
        loop {
            let xj = x[j];
            let (umin, umax) = w.cut_values_at(j, xj);
            let d = s[j + 1] - s[j];
            let mut xn = xj + d * umax;
            if j + 1 >= bend_from && xn >= x[j + 1] {
                let at = (s[j + 1], xn.min(w.xl[j + 1]));
                extremals.push(curve(ExtremalKind::Max, None, &s[i0..=j], &x[i0..=j], Some(at)));
                meet = j + 1;
                break 'outer;
            }
            if xn > w.xl[j + 1] {
                if xj + d * umin > w.xl[j + 1] {
                    blocked = j;
                    break;
                }
                xn = w.xl[j + 1];
            }
            if !xn.is_finite() {
                return Err(fail(
                    cs,
                    j + 1,
                    None,
                    "no row bounds the acceleration or the speed here: the profile is unbounded".into(),
                ));
            }
            if xn < w.xlo[j + 1] {
                let c = w.cut(j, xj);
                let row = if c.kmax == NONE { None } else { Some((c.kmax, upper_side(cs.alpha[j * w.m + c.kmax]))) };
                return Err(fail(
                    cs,
                    j + 1,
                    row,
                    format!("even the largest acceleration cannot keep the motion going ({})", row_name(cs, row)),
                ));
            }
            j += 1;
            x[j] = xn;
            if j == n - 1 {
                // The end curve was not met: the end speed is out of reach.
                let c = w.cut(j - 1, x[j - 1]);
                let row =
                    if c.kmax == NONE { None } else { Some((c.kmax, upper_side(cs.alpha[(j - 1) * w.m + c.kmax]))) };
                return Err(fail(
                    cs,
                    n - 1,
                    row,
                    format!(
                        "the end speed {:.6} cannot be reached (at most {:.6}; {})",
                        end_speed,
                        xn.max(0.0).sqrt(),
                        row_name(cs, row)
                    ),
                ));
            }
        }
        extremals.push(curve(ExtremalKind::Max, None, &s[i0..=blocked], &x[i0..=blocked], None));
        // Search the MVC ahead for the first point that is not a sink.
        let mut sw = NONE;
        let mut k = blocked + 1;
        while k + 1 < n {
            if !w.sink(k) {
                sw = k;
                break;
            }
            k += 1;
        }
        if sw == NONE {
            return Err(fail(
                cs,
                blocked + 1,
                None,
                "the motion cannot stay below the maximum velocity curve: no switching point ahead".into(),
            ));
        }
        switch_points.push(SwitchPoint { s: s[sw], kind: w.classify(sw) });
        // Min-extremal backward from the switching point until it meets the profile.
        // The min-extremal is its meeting point with the profile, then
        // x[i + 1..=sw] as it is integrated.
        x[sw] = w.xl[sw];
        let mut k = sw;
        let mut y_lo = x[sw];
        loop {
            if k == 0 {
                return Err(fail(
                    cs,
                    0,
                    None,
                    format!(
                        "the start speed {:.6} is too high to brake for s = {:.6} (at most {:.6})",
                        start_speed,
                        s[sw],
                        x[0].sqrt()
                    ),
                ));
            }
            let i = k - 1;
            match w.back_curve_step(i, x[k], y_lo, &mut planes) {
                Err(row) => {
                    return Err(fail(
                        cs,
                        i,
                        Some(row),
                        format!(
                            "cannot brake to the switching point at s = {:.6} ({})",
                            s[sw],
                            row_name(cs, Some(row))
                        ),
                    ));
                }
                Ok(st) => {
                    let xi = st.x;
                    top[i] = st.top;
                    any_top |= st.top;
                    if xi >= x[i] {
                        extremals.push(curve(
                            ExtremalKind::Min,
                            Some((s[i], xi)),
                            &s[i + 1..=sw],
                            &x[i + 1..=sw],
                            None,
                        ));
                        if any_top {
                            follow(w, &mut x, &top, i, sw);
                        }
                        break;
                    }
                    x[i] = xi;
                    y_lo = st.lo;
                    k = i;
                }
            }
        }
        i0 = sw;
    }
    if any_top {
        follow(w, &mut x, &top, meet, n - 1);
    }

    Ok((x, extremals, switch_points))
}

/// The motion along a backward curve stored in `x[from + 1..=to]`, from the
/// profile's `x[from]`: the curve itself except after a step that is the top
/// of a controllable set (`top`, see [`Work::back_curve_step`]), from where
/// the curve's next point may be out of reach. From there on, forward, the
/// largest reachable point not above the curve, `min(x_i + d_i u_max(x_i),
/// curve_{i+1})` (every point of the curve's sets at or below it leads on,
/// so this stays on a motion), until it is back on the curve. The end point
/// (`to = N-1`) is never lowered. Where no step is a top, x is unchanged.
fn follow(w: &Work, x: &mut [f64], top: &[bool], from: usize, to: usize) {
    let s = &w.cs.s;
    let mut below = false;
    for i in from..to {
        if !(top[i] || below) {
            continue;
        }
        let (_, umax) = w.cut_values(i, x[i]);
        let f = x[i] + (s[i + 1] - s[i]) * umax;
        below = f < x[i + 1] && i + 1 < w.n - 1;
        if below {
            x[i + 1] = f;
        }
    }
}

/// Step 3 where the curves of [`extremal_curves`] leave the admissible
/// region below (`x < x_lo`, with `x_lo = 0` unless the limits forbid slow
/// motion) or cannot brake onto a switching point over it. On the random
/// robots of the robust test this happens at switching points next to a
/// zero-inertia point: there the row of `u_max` has a tiny `alpha`, `u_max`
/// falls steeply with x, and the discrete step `x -> x + d u_max(x)` is
/// decreasing (`1 + d du_max/dx` of -3 to -17 measured): a max-extremal
/// started on the MVC lands below 0 while a lower start would go on, so the
/// switching point is not on the profile and no max/min-extremal pair
/// through the MVC is. A trajectory that reaches the lower boundary from
/// above dies there, so the profile must stay among the points from which the
/// end can still be reached. Once, backward: the set `K_i = [k_lo_i, k_hi_i]`
/// of such `x_i` (exact under the discrete reading: the rows of step i are
/// linear in `(x_i, x_{i+1})`, so `K_i` is the projection of a convex polygon,
/// one exact 2-variable LP per end). Where the step is monotone its top is
/// the field's upper envelope (the min-extremals of eq. 23 from the end and
/// from the switching points, and the MVC). Then forward: the max-extremal
/// from the start, clipped to `k_hi` (where it is clipped, the profile
/// follows the top of the sets; where it leaves the clip on the MVC, that
/// point is reported as a switching point). Every step is admissible because
/// `x_i` in `K_i` leaves some `x_{i+1}` in `K_{i+1}`, the largest being
/// `min(x_i + d u_max(x_i), k_hi_{i+1})`.
fn clipped_curves(w: &Work, x0: f64, x1: f64) -> Result<Curves, Infeasible> {
    use crate::solve::lp2::{self, Constraint, HalfPlane, Outcome};
    let cs = w.cs;
    let (n, m) = (w.n, w.m);
    let s = &cs.s;
    let mut khi = vec![x1; n];
    let mut klo = vec![x1; n];
    let mut planes: Vec<HalfPlane> = Vec::with_capacity(4 * m);
    // The row of half-plane `q` of the list below and its side.
    let row_of = |q: usize| -> (usize, Side) {
        let k = (q / 2) % m;
        (k, if q.is_multiple_of(2) { Side::Upper } else { Side::Lower })
    };
    for i in (0..n - 1).rev() {
        let d = s[i + 1] - s[i];
        planes.clear();
        // Rows of point i at ((y - x) / d, x), p = (x, y).
        let o = i * m;
        for k in 0..m {
            let a = cs.alpha[o + k] / d;
            let (c, g) = ([cs.beta[o + k] - a, a], cs.gamma[o + k]);
            planes.push(HalfPlane { a: c, b: cs.hi[o + k] - g });
            planes.push(HalfPlane { a: [-c[0], -c[1]], b: g - cs.lo[o + k] });
        }
        if i + 2 == n {
            // Rows of the last point at ((y - x) / d, y).
            let o = (i + 1) * m;
            for k in 0..m {
                let a = cs.alpha[o + k] / d;
                let (c, g) = ([-a, a + cs.beta[o + k]], cs.gamma[o + k]);
                planes.push(HalfPlane { a: c, b: cs.hi[o + k] - g });
                planes.push(HalfPlane { a: [-c[0], -c[1]], b: g - cs.lo[o + k] });
            }
        }
        let (lower, upper) = ([w.xlo[i], klo[i + 1]], [w.xl[i], khi[i + 1]]);
        let closed = |conflict: [Option<Constraint>; 3]| -> Infeasible {
            let row = conflict
                .iter()
                .find_map(|c| match c {
                    Some(Constraint::Plane(q)) => Some(row_of(*q)),
                    _ => None,
                })
                .or_else(|| w.lo_row(i))
                .or_else(|| w.lo_row(i + 1));
            let at =
                if conflict.iter().any(|c| matches!(c, Some(Constraint::Plane(q)) if *q >= 2 * m)) { i + 1 } else { i };
            fail(
                cs,
                at,
                row,
                format!(
                    "no admissible speed here leads on to the end: too slow to stay within the limits or too fast to \
                     brake ({})",
                    row_name(cs, row)
                ),
            )
        };
        match lp2::maximise([1.0, 0.0], &planes, lower, upper, &[]) {
            Outcome::Optimal { p, .. } => khi[i] = p[0],
            Outcome::Unbounded => khi[i] = f64::INFINITY,
            Outcome::Infeasible { conflict } => return Err(closed(conflict)),
        }
        match lp2::minimise([1.0, 0.0], &planes, lower, upper, &[]) {
            Outcome::Optimal { p, .. } => klo[i] = p[0].min(khi[i]),
            Outcome::Unbounded => klo[i] = w.xlo[i],
            Outcome::Infeasible { conflict } => return Err(closed(conflict)),
        }
    }
    let slack = LIFT_REL * khi[0].abs().max(x0);
    if x0 > khi[0] + slack || x0 < klo[0] - slack {
        let row = if x0 < klo[0] { w.lo_row(0) } else { None };
        return Err(fail(
            cs,
            0,
            row,
            format!(
                "the start speed {:.6} leads to the end by no motion within the limits (admissible from {:.6} to \
                 {:.6}; {})",
                x0.sqrt(),
                klo[0].max(0.0).sqrt(),
                khi[0].max(0.0).sqrt(),
                row_name(cs, row)
            ),
        ));
    }
    let mut x = vec![0.0; n];
    x[0] = x0.clamp(klo[0], khi[0]);
    let mut extremals: Vec<Extremal> = Vec::new();
    let mut switch_points: Vec<SwitchPoint> = Vec::new();
    let mut cur = Extremal { kind: ExtremalKind::Max, s: vec![s[0]], x: vec![x[0]] };
    for j in 0..n - 1 {
        let (_, umax) = w.cut_values(j, x[j]);
        let free = x[j] + (s[j + 1] - s[j]) * umax;
        let clipped = !(free < khi[j + 1]);
        let kind = if clipped { ExtremalKind::Min } else { ExtremalKind::Max };
        if kind != cur.kind {
            if kind == ExtremalKind::Max && j > 0 && x[j] >= w.xl[j] * (1.0 - ON_MVC_REL) {
                switch_points.push(SwitchPoint { s: s[j], kind: w.classify(j) });
            }
            let done = std::mem::replace(&mut cur, Extremal { kind, s: vec![s[j]], x: vec![x[j]] });
            if done.s.len() > 1 {
                extremals.push(done);
            }
        }
        x[j + 1] = if clipped { khi[j + 1] } else { free }.max(klo[j + 1]);
        if !x[j + 1].is_finite() {
            return Err(fail(
                cs,
                j + 1,
                None,
                "no row bounds the acceleration or the speed here: the profile is unbounded".into(),
            ));
        }
        cur.s.push(s[j + 1]);
        cur.x.push(x[j + 1]);
    }
    extremals.push(cur);
    Ok((x, extremals, switch_points))
}

/// What one pass over the rows of a point at `(u, x)` finds.
struct Scan {
    /// Largest relative excess over a bound (0 inside), see [`row_excess`].
    excess: f64,
    /// The most violated row, if any.
    worst: Option<(usize, Side)>,
    /// The row nearest to a bound, if within [`ACTIVE_REL`].
    active: Option<(usize, Side)>,
}

/// Check and find the active row of point p at `(u, x)`. Bounds are compared
/// exactly; the relative measures (a division) are formed only for the few
/// rows at or over a bound.
///
/// `near` is scratch of m entries. A first, branch-free pass marks the rows
/// that the exact test ([`scan_row`]) may keep (`near <= 0` or NaN: a
/// superset, see the bound below), so that it runs for those only.
fn scan(cs: &ConstraintSet, p: usize, u: f64, u_err: f64, x: f64, near: &mut [f64]) -> Scan {
    let m = cs.m();
    let rows = cs.rows(p);
    let (a, b, g, lo, hi) = (rows.alpha, rows.beta, rows.gamma, rows.lo, rows.hi);
    let near = &mut near[..m];
    for k in 0..m {
        let (ta, tb, tg) = (a[k] * u, b[k] * x, g[k]);
        let v = ta + tb + tg;
        let (du, dl) = (hi[k] - v, v - lo[k]);
        let gap = if du < dl { du } else { dl };
        // The exact test's tolerance uses the nearer bound, `|bound| <= |v|
        // + gap <= T + gap` (T the sum of the terms' sizes) up to a few ulps;
        // `3 T + 2 gap` exceeds `T + |bound|` with room for all rounding, so
        // a row skipped here (`gap > tol`) is skipped there. A negative gap
        // is always marked; an infinite one gives NaN and is marked (the
        // exact test then skips it). `gap - tol > 0` exactly when `gap > tol`.
        let sum = ta.abs() + tb.abs() + tg.abs();
        near[k] = gap - (ACTIVE_REL * (3.0 * sum + 2.0 * gap) + a[k].abs() * u_err);
    }
    let mut out = Scan { excess: 0.0, worst: None, active: None };
    let mut best = f64::INFINITY;
    for (k, &d) in near.iter().enumerate() {
        if d > 0.0 {
            continue;
        }
        scan_row(&rows, k, u, u_err, x, &mut out, &mut best);
    }
    out
}

/// The exact test of [`scan`] for row k (`best` is the smallest relative
/// gap of an active row so far). Out of line: it runs for a few rows per
/// point, and the loop over the others stays short.
#[inline(never)]
fn scan_row(r: &Rows, k: usize, u: f64, u_err: f64, x: f64, out: &mut Scan, best: &mut f64) {
    let (ak, bk, gk, lk, hk) = (r.alpha[k], r.beta[k], r.gamma[k], r.lo[k], r.hi[k]);
    let (ta, tb, tg) = (ak * u, bk * x, gk);
    let v = ta + tb + tg;
    let (du, dl) = (hk - v, v - lk);
    let (gap, side, bound) = if du <= dl { (du, Side::Upper, hk) } else { (dl, Side::Lower, lk) };
    // Most rows are well inside. The rounded sum of the terms' sizes is
    // at least their maximum `sc` below, so a gap above ACTIVE_REL times
    // the sum passes neither test below: skip the exact scale (NaN-aware
    // maxima) for those rows. A NaN or infinite term fails this test and
    // goes the exact way.
    if gap > ACTIVE_REL * (ta.abs() + tb.abs() + tg.abs() + bound.abs()) + ak.abs() * u_err {
        return;
    }
    if !bound.is_finite() {
        return;
    }
    // What the rounding of u can move the row by is slack in the row's
    // own units, not part of its scale: |alpha| u_err is ~1e-10 at
    // ds = 1e-5, far above REPAIR_REL of the scale, and an exact
    // max-extremal step flagged by it would be "repaired" by a lift that
    // the step before must follow, and so on back along the curve.
    let scale = ta.abs().max(tb.abs()).max(tg.abs());
    let sc = scale.max(bound.abs());
    let slack = ak.abs() * u_err;
    let over = -gap - slack;
    if over > 0.0 {
        let e = if sc > 0.0 { over / sc } else { f64::INFINITY };
        if e > out.excess {
            out.excess = e;
            out.worst = Some((k, side));
        }
    }
    if gap <= ACTIVE_REL * sc + slack {
        let rel = if sc > 0.0 { (gap - slack).max(0.0) / sc } else { 0.0 };
        if rel < *best {
            *best = rel;
            out.active = Some((k, side));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::constraints::{Limit, RowTag};

    fn tag(j: usize, l: Limit) -> RowTag {
        RowTag { joint: Some(j), limit: l }
    }

    /// Brute force: the u interval at x from every row separately.
    fn brute_cut(cs: &ConstraintSet, i: usize, x: f64) -> (f64, f64) {
        let r = cs.rows(i);
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..r.len() {
            let t = r.beta[k] * x + r.gamma[k];
            if r.alpha[k] == 0.0 {
                if t < r.lo[k] || t > r.hi[k] {
                    return (1.0, -1.0);
                }
                continue;
            }
            let (a, b) = ((r.lo[k] - t) / r.alpha[k], (r.hi[k] - t) / r.alpha[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
        (lo, hi)
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
    }

    fn random_set(seed: &mut u64, n: usize, rows: usize) -> ConstraintSet {
        let mut cs = ConstraintSet::new((0..n).map(|i| i as f64 / (n - 1) as f64).collect());
        for j in 0..rows {
            let mut vals = Vec::new();
            for _ in 0..n {
                let a = 2.0 * lcg(seed) - 1.0;
                let b = 2.0 * lcg(seed) - 1.0;
                let g = 0.4 * lcg(seed) - 0.2;
                vals.push((a, b, g, -1.0 - lcg(seed), 1.0 + lcg(seed)));
            }
            cs.push_row(tag(j, Limit::Torque), |i| vals[i]);
        }
        cs.push_row(tag(0, Limit::Velocity), |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, 4.0));
        cs
    }

    #[test]
    fn mvc_is_the_top_of_the_polygon() {
        let mut seed = 7u64;
        let cs = random_set(&mut seed, 40, 4);
        let w = Work::new(&cs).unwrap();
        for i in 0..cs.points() {
            let xl = w.xl[i];
            let (l, h) = brute_cut(&cs, i, xl);
            assert!(l <= h + 1e-9 * (l.abs() + h.abs() + 1.0), "cut empty at the MVC, point {i}");
            let above = xl * (1.0 + 1e-9) + 1e-12;
            let (l, h) = brute_cut(&cs, i, above);
            assert!(l > h, "cut not empty above the MVC at point {i}: {l} {h}");
        }
    }

    #[test]
    fn backward_step_is_exact_and_changes_line_inside_the_step() {
        // Two lower-bound lines of u that cross at x = 1: u >= -1 - x (row A)
        // and u >= -3 + x (row B). A fixed-point iteration started on row A's
        // line would jump between the lines; the exact step lands on row B.
        let mut cs = ConstraintSet::new(vec![0.0, 0.5, 1.0]);
        cs.push_row(tag(0, Limit::Torque), |_| (1.0, 1.0, 0.0, -1.0, 10.0));
        cs.push_row(tag(1, Limit::Torque), |_| (1.0, -1.0, 0.0, -3.0, 10.0));
        let w = Work::new(&cs).unwrap();
        let y = 0.3;
        let xi = w.back_step(0, y).unwrap();
        let c = w.cut(0, xi);
        let d = 0.5;
        assert!((xi + d * c.umin - y).abs() < 1e-14, "implicit equation x + d u_min(x) = y");
        assert_eq!(c.kmin, 1);
        // A bisection on the PL function agrees.
        let g = |x: f64| x + d * brute_cut(&cs, 0, x).0 - y;
        let (mut a, mut b) = (0.0, 5.0);
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if g(mid) > 0.0 {
                b = mid
            } else {
                a = mid
            }
        }
        assert!((a - xi).abs() < 1e-12, "{a} vs {xi}");
    }

    /// Rows of the falling-step tests on the grid 0, 0.1, 0.2, 0.3: row A
    /// `-10 <= 0.05 u + beta_a x <= 1` (a small alpha, as next to a zero of
    /// it) and row B `-1 <= u <= 10`.
    fn falling_set(beta_a: f64) -> ConstraintSet {
        let mut cs = ConstraintSet::new(vec![0.0, 0.1, 0.2, 0.3]);
        cs.push_row(tag(0, Limit::Torque), |_| (0.05, beta_a, 0.0, -10.0, 1.0));
        cs.push_row(tag(1, Limit::Torque), |_| (1.0, 0.0, 0.0, -1.0, 10.0));
        cs
    }

    #[test]
    fn falling_backward_step_takes_the_top_of_the_controllable_set() {
        // With d = 0.1 and beta_a = 1 the step from x_0 to y needs
        // x_0 <= 2 - y (row A, falling in y: d beta / alpha = 2 > 1) and
        // x_0 <= y + 0.1 (row B's braking limit); the MVC is 1.05 (where
        // both meet, at y = 0.95). The largest x_0 reaching some y' in
        // [y_lo, y] is min(2 - y', y' + 0.1) at y' = clamp(0.95, y_lo, y).
        let cs = falling_set(1.0);
        let w = Work::new(&cs).unwrap();
        assert!((w.xl[0] - 1.05).abs() < 1e-12, "MVC {}", w.xl[0]);
        let mut planes = Vec::new();
        for (y, y_lo) in [(1.5, 1.2), (1.5, 0.0), (1.0, 0.5), (1.3, 1.3), (0.5, 0.0)] {
            let plain = w.back_step(0, y).unwrap();
            assert!((plain - (2.0f64 - y).min(y + 0.1).min(1.05)).abs() < 1e-12, "plain step {plain} at y = {y}");
            let st = w.back_curve_step(0, y, y_lo, &mut planes).unwrap();
            let ys = 0.95f64.clamp(y_lo, y);
            let want = (2.0 - ys).min(ys + 0.1);
            assert!((st.x - want).abs() < 1e-12, "y {y} y_lo {y_lo}: {} vs {want}", st.x);
            // A top only where it is above the plain step.
            assert_eq!(st.top, want > plain + 1e-9, "y {y} y_lo {y_lo}");
            // Every x_0 in [lo, x] reaches some y' in [y_lo, y]: y' = ys
            // works for x in [ys - 1, min(2 - ys, ys + 0.1)] (row B's upper
            // end gives x >= y' - 1).
            assert!(st.lo >= (ys - 1.0).max(0.0) - 1e-12 && st.lo <= st.x, "lo {} at y {y}", st.lo);
        }
    }

    #[test]
    fn rising_backward_step_is_the_plain_step() {
        // beta_a = 0.2: d beta / alpha = 0.4 < 1, the top of the step set
        // rises with y everywhere, and the step is eq. (23)'s, bit for bit.
        let cs = falling_set(0.2);
        let w = Work::new(&cs).unwrap();
        let mut planes = Vec::new();
        for y in [0.1, 0.5, 1.0, 2.0] {
            let plain = w.back_step(0, y).unwrap();
            let st = w.back_curve_step(0, y, 0.0, &mut planes).unwrap();
            assert!(!st.top);
            assert_eq!(st.x.to_bits(), plain.to_bits(), "y {y}");
        }
    }

    #[test]
    fn falling_field_gives_reachabilitys_profile() {
        // Row A as above at every point, with alpha varying along the path:
        // for beta_a >= 1 the plain step falls with y wherever row A gives
        // it (d beta / alpha from 1.5 to 14), for 0.6 at most points; the
        // field is the non-monotone case throughout. The construction (controllable-set tops, forward
        // steps below them) must give the profile of the reachability solver
        // (independent code: LP controllable sets, greedy forward pass). The
        // plain eq. (23) curves gave other profiles here (from 11 % shorter
        // to 3 % longer, measured): neither greedy choice is the discrete
        // optimum of such a field (see the module docs).
        for n in [5usize, 8, 12, 30, 100] {
            for beta_a in [0.6, 1.0, 2.0, 5.0] {
                let mut cs = ConstraintSet::new((0..n).map(|i| 0.1 * i as f64).collect());
                let alpha = |i: usize| 0.05 * (1.0 + 0.3 * (i as f64).sin());
                cs.push_row(tag(0, Limit::Torque), |i| (alpha(i), beta_a, 0.0, -10.0, 1.0));
                cs.push_row(tag(1, Limit::Torque), |_| (1.0, 0.0, 0.0, -1.0, 10.0));
                let e = solve(&cs, 0.0, 0.0).unwrap();
                let r = crate::solve::reachability::solve(&cs, 0.0, 0.0).unwrap();
                let (te, tr) = (e.profile.duration(), r.profile.duration());
                assert!((te - tr).abs() <= 1e-12 * tr, "n {n} beta_a {beta_a}: extremals {te} vs reachability {tr}");
                for (a, b) in e.profile.x.iter().zip(&r.profile.x) {
                    assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-3), "n {n} beta_a {beta_a}: x {a} vs {b}");
                }
                assert!(crate::solve::check::check(&cs, &e.profile).feasible);
            }
        }
    }
}
