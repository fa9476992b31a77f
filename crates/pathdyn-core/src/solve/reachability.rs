//! Time-optimal motion by reachability analysis (TOPP-RA: H. Pham, Q.-C. Pham
//! 2018, "A new approach to time-optimal path parameterization based on
//! reachability analysis", IEEE T-RO 34(3)), on the rows of a
//! [`ConstraintSet`] and with the discretisation of [`crate::solve`]:
//! `x_i = sd^2` at the grid points, `u_i = (x_{i+1} - x_i) / delta_i` on
//! interval i (`delta_i = s_{i+1} - s_i`), the rows of point i at
//! `(u_i, x_i)` for `i < N-1` and the last point's rows at
//! `(u_{N-2}, x_{N-1})`. (toppra's own variable is `sdd = u / 2`.)
//!
//! 1. Backward pass: the controllable sets `K_i = [x_min_i, x_max_i]`, the
//!    speeds at point i from which the end `x_{N-1} = end_speed^2` can be
//!    reached within all limits (the paper's Definition 3 and eq. (14)).
//!    `K_{N-1} = {x_end}`; `K_i` is the projection on x of the polygon of
//!    `(u, x)` that satisfies the rows of point i, `x >= 0`, and
//!    `x + delta_i u` in `K_{i+1}`; for `i = N-2` also the rows of point N-1
//!    at `(u, x_end)` (a range of u, computed once). Its two ends are two LPs
//!    in two variables ([`super::lp2`]), warm-started from the constraints
//!    active at stage i+1. Rows in x alone (speed limits) become the box
//!    bounds of x, rows in neither variable a yes/no test. The LPs read the
//!    half-planes of the other rows in place from the constraint set (no
//!    list is built per stage).
//! 2. Forward pass (the paper's Algorithm 1, greedy): from `x_0 = start^2`,
//!    take at each stage the largest `u_i` such that the rows of point i hold
//!    at `(u_i, x_i)` and `x_i + delta_i u_i` lies in `K_{i+1}`; that is a
//!    minimum over the rows, O(m).
//!
//! Optimality. Time is decreasing in every `x_i`, so the greedy profile is
//! time-optimal when it is the pointwise largest feasible profile. That holds
//! when the largest reachable `x_{i+1}` does not decrease as `x_i` grows, i.e.
//! when every row with `alpha != 0` has `delta_i beta / alpha <= 1` (the row
//! written in `(x_i, x_{i+1})` has a non-negative slope). On a fine grid this
//! is true except right next to a zero of alpha (the seed's zero-inertia
//! points), where the greedy profile may lose O(delta) against the exact
//! discrete optimum; the continuous-time limit is unaffected.
//!
//! Infeasibility names one row (joint and [`RowTag::limit_name`]):
//! - an empty controllable set `K_i`: if the polygon of point i is empty by
//!   itself, a row of the LP's infeasible subset, preferring one that fails
//!   at rest (`u = 0, x = 0`, e.g. gravity beyond a torque limit), then one
//!   in u (a dynamic limit); otherwise the polygon cannot reach `K_{i+1}`,
//!   and the row that limits the largest (or smallest) `x_i + delta_i u_i`
//!   on it is named: the limit that cannot accelerate (or brake) enough;
//! - a start speed outside `K_0`: the speed limit of point 0 if that is what
//!   it exceeds, else the row active at the end of `K_0` it lies beyond
//!   (preferring rows in u); an end speed the last point's rows refuse: that
//!   row.
//!
//! [`RowTag::limit_name`]: crate::space::RowTag::limit_name

use super::lp2::{self, Constraint, HalfPlane, Outcome};
use super::profile::{Infeasible, Profile};
use crate::space::constraints::{ConstraintSet, Rows, Side};

/// Relative slack for the yes/no tests this module makes itself (a row in
/// neither variable, the start speed in `K_0`, a forward-pass range of u that
/// is empty by rounding). The forward pass rebuilds from the rows, by other
/// arithmetic, the same bounds the LPs met at a vertex, so it must accept
/// 100x the LPs' [`lp2::FEAS_REL`]; still 10x below the 1e-9 to which the
/// result is checked against every row.
pub const SLACK_REL: f64 = 1e-10;

/// A row counts as active in the chosen `u_i` (for
/// [`ReachabilitySolution::active`]) when it is tight to this relative
/// amount: the greedy choice puts `u_i` on a bound up to rounding, and a
/// looser match (1e-9) only ever adds rows that are tight to print precision.
pub const ACTIVE_REL: f64 = 1e-9;

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReachabilitySolution {
    /// The time-optimal profile `x_i = sd^2` on the constraint set's grid.
    pub profile: Profile,
    /// The controllable sets `(x_min_i, x_max_i)` (`x_max_i` may be `+inf`).
    pub controllable: Vec<(f64, f64)>,
    /// Per grid point, the row (index into `ConstraintSet::tags`, side) that
    /// is tight in the chosen `u_i` (the last point: in `u_{N-2}`), or `None`
    /// where only the controllable set ahead (e.g. a speed limit) fixes it.
    pub active: Vec<Option<(usize, Side)>>,
}

/// Where an LP constraint of a stage comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Origin {
    /// Row `k` of grid point `point`, on `side`.
    Row { point: usize, k: usize, side: Side },
    /// `x_i + delta_i u_i` within `K_{i+1}`.
    Next,
    /// `x >= 0`.
    NonNegative,
}

/// The rows of point N-1 at `x = x_end`: a range of `u_{N-2}` with the rows that bound it.
#[derive(Clone, Copy, Debug)]
struct LastRange {
    lo: f64,
    hi: f64,
    lo_org: Option<Origin>,
    hi_org: Option<Origin>,
}

/// What one backward stage keeps besides the rows (which the LPs read in
/// place, see [`StagePlanes`]), reused for every stage.
struct Stage {
    /// The two half-planes of `x + delta_i u` in `K_{i+1}` (above: `+inf`
    /// on the right where `K_{i+1}` is unbounded, so it never binds).
    next: [HalfPlane; 2],
    /// Every row holds exactly at rest, `(u, x) = (0, 0)`.
    rest_ok: bool,
    /// Box of x from rows in x alone and `x >= 0`.
    xlo: f64,
    xhi: f64,
    xlo_org: Origin,
    xhi_org: Option<Origin>,
}

fn input_error(cs: &ConstraintSet, index: usize, limit: &str, reason: String) -> Infeasible {
    Infeasible { s: cs.s.get(index).copied().unwrap_or(f64::NAN), index, joint: None, limit: limit.into(), reason }
}

/// The Infeasible for a named row (or a fallback name).
fn closed(cs: &ConstraintSet, index: usize, row: Option<(usize, Side)>, fallback: &str, what: &str) -> Infeasible {
    let s = cs.s[index];
    match row {
        Some((k, side)) => {
            let tag = &cs.tags[k];
            let limit = tag.limit_name(side);
            let owner = match tag.joint {
                Some(j) => format!("{limit} of joint {j}"),
                None => limit.clone(),
            };
            Infeasible {
                s,
                index,
                joint: tag.joint,
                limit,
                reason: format!("{what}; the limit that closes it: {owner}"),
            }
        }
        None => Infeasible { s, index, joint: None, limit: fallback.into(), reason: what.into() },
    }
}

/// Row k of no row: `x >= 0` below, nothing above (see [`Stage::build`]).
const NONE_ROW: usize = usize::MAX;

/// The rows of point i, as [`ConstraintSet::rows`], inlined into the hot loops.
#[inline(always)]
fn point_rows(cs: &ConstraintSet, i: usize) -> Rows<'_> {
    let m = cs.tags.len();
    let r = i * m..(i + 1) * m;
    Rows {
        alpha: &cs.alpha[r.clone()],
        beta: &cs.beta[r.clone()],
        gamma: &cs.gamma[r.clone()],
        lo: &cs.lo[r.clone()],
        hi: &cs.hi[r],
    }
}

/// True when row `k`'s `side` fails at rest (`u = 0, x = 0`) at its point.
fn fails_at_rest(cs: &ConstraintSet, point: usize, k: usize, side: Side) -> bool {
    let r = cs.rows(point);
    match side {
        Side::Upper => r.gamma[k] > r.hi[k],
        Side::Lower => r.gamma[k] < r.lo[k],
    }
}

/// Pick the row to name among LP constraints' origins: rows only; with
/// `rest_first`, first one that fails at rest; then one with alpha != 0; then any.
fn pick(cs: &ConstraintSet, cands: &[Option<Origin>], rest_first: bool) -> Option<(usize, Side)> {
    let rows = || {
        cands.iter().filter_map(|c| match c {
            Some(Origin::Row { point, k, side }) => Some((*point, *k, *side)),
            _ => None,
        })
    };
    if rest_first {
        if let Some((_, k, side)) = rows().find(|&(p, k, side)| fails_at_rest(cs, p, k, side)) {
            return Some((k, side));
        }
    }
    if let Some((_, k, side)) = rows().find(|&(p, k, _)| cs.rows(p).alpha[k] != 0.0) {
        return Some((k, side));
    }
    rows().next().map(|(_, k, side)| (k, side))
}

/// True when `a > b` by more than [`SLACK_REL`] relative to `|a| + |b| + extra`.
#[inline]
fn exceeds(a: f64, b: f64, extra: f64) -> bool {
    a > b && (b == f64::NEG_INFINITY || a == f64::INFINITY || a - b > SLACK_REL * (a.abs() + b.abs() + extra))
}

/// Row `k` of `rows` on `side` is tight at `(u, x)` to [`ACTIVE_REL`].
fn tight(rows: &Rows, k: usize, side: Side, u: f64, x: f64) -> bool {
    let bound = match side {
        Side::Upper => rows.hi[k],
        Side::Lower => rows.lo[k],
    };
    if !bound.is_finite() {
        return false;
    }
    let v = rows.value(k, u, x);
    let sc = (rows.alpha[k] * u).abs() + (rows.beta[k] * x).abs() + rows.gamma[k].abs() + bound.abs();
    (v - bound).abs() <= ACTIVE_REL * sc
}

/// Bounds of u from row k at x (row with alpha != 0): `(upper, lower, side of upper, side of lower)`.
#[inline]
fn u_bounds(rows: &Rows, k: usize, x: f64) -> (f64, f64, Side, Side) {
    let a = rows.alpha[k];
    let r = rows.beta[k] * x + rows.gamma[k];
    if a > 0.0 {
        ((rows.hi[k] - r) / a, (rows.lo[k] - r) / a, Side::Upper, Side::Lower)
    } else {
        ((rows.lo[k] - r) / a, (rows.hi[k] - r) / a, Side::Lower, Side::Upper)
    }
}

/// The scale of a u bound from row k at x, for slack tests: `(|bound| + |beta x| + |gamma|) / |alpha|`.
#[inline]
fn u_scale(rows: &Rows, k: usize, side: Side, x: f64) -> f64 {
    let bound = match side {
        Side::Upper => rows.hi[k],
        Side::Lower => rows.lo[k],
    };
    (bound.abs() + (rows.beta[k] * x).abs() + rows.gamma[k].abs()) / rows.alpha[k].abs()
}

/// Check the grid, the sizes and the speeds (the rows' numbers are checked
/// where they are first read, so that the data is swept once).
fn validate(cs: &ConstraintSet, start_speed: f64, end_speed: f64) -> Result<(), Infeasible> {
    let n = cs.points();
    let m = cs.m();
    if n < 2 {
        return Err(input_error(cs, 0, "grid", format!("the grid has {n} point(s); at least 2 are needed")));
    }
    for i in 0..n - 1 {
        let d = cs.s[i + 1] - cs.s[i];
        if !(d > 0.0 && d.is_finite()) {
            return Err(input_error(cs, i, "grid", format!("the grid is not strictly increasing at index {i}")));
        }
    }
    for (name, v) in [("alpha", &cs.alpha), ("beta", &cs.beta), ("gamma", &cs.gamma), ("lo", &cs.lo), ("hi", &cs.hi)] {
        if v.len() != n * m {
            return Err(input_error(
                cs,
                0,
                "constraint_set",
                format!("{name} has {} entries, the grid and tags need {}", v.len(), n * m),
            ));
        }
    }
    for (name, v) in [("start_speed", start_speed), ("end_speed", end_speed)] {
        if !(v >= 0.0 && v.is_finite()) {
            let index = if name == "start_speed" { 0 } else { n - 1 };
            return Err(input_error(cs, index, name, format!("{name} must be finite and >= 0, got {v}")));
        }
    }
    Ok(())
}

/// A row whose numbers are unusable: NaN anywhere, or an infinite coefficient.
#[inline]
fn bad_row(rows: &Rows, k: usize) -> bool {
    !(rows.alpha[k].is_finite() && rows.beta[k].is_finite() && rows.gamma[k].is_finite())
        || rows.lo[k].is_nan()
        || rows.hi[k].is_nan()
}

fn bad_row_error(cs: &ConstraintSet, i: usize, k: usize) -> Infeasible {
    let r = cs.rows(i);
    input_error(
        cs,
        i,
        "constraint_set",
        format!(
            "row {k} at point {i} has unusable numbers: alpha {}, beta {}, gamma {}, lo {}, hi {}",
            r.alpha[k], r.beta[k], r.gamma[k], r.lo[k], r.hi[k]
        ),
    )
}

/// The rows of point N-1 at `x_end` as a range of `u_{N-2}`.
fn last_range(cs: &ConstraintSet, x_end: f64) -> Result<LastRange, Infeasible> {
    let n = cs.points();
    let p = n - 1;
    let rows = cs.rows(p);
    let mut r = LastRange { lo: f64::NEG_INFINITY, hi: f64::INFINITY, lo_org: None, hi_org: None };
    let what = |sd: f64| format!("the end speed {sd} is above what the limits at the end of the path allow");
    for k in 0..rows.len() {
        if bad_row(&rows, k) {
            return Err(bad_row_error(cs, p, k));
        }
        if rows.alpha[k] == 0.0 {
            let v = rows.beta[k] * x_end + rows.gamma[k];
            let extra = (rows.beta[k] * x_end).abs();
            if exceeds(v, rows.hi[k], extra) {
                return Err(closed(cs, p, Some((k, Side::Upper)), "", &what(x_end.sqrt())));
            }
            if exceeds(rows.lo[k], v, extra) {
                return Err(closed(cs, p, Some((k, Side::Lower)), "", &what(x_end.sqrt())));
            }
            continue;
        }
        let (ub, lb, su, sl) = u_bounds(&rows, k, x_end);
        if ub < r.hi {
            r.hi = ub;
            r.hi_org = Some(Origin::Row { point: p, k, side: su });
        }
        if lb > r.lo {
            r.lo = lb;
            r.lo_org = Some(Origin::Row { point: p, k, side: sl });
        }
    }
    if r.lo > r.hi {
        let sc = |o: Option<Origin>| match o {
            Some(Origin::Row { k, side, .. }) => u_scale(&rows, k, side, x_end),
            _ => 0.0,
        };
        if r.lo - r.hi > SLACK_REL * (sc(r.lo_org) + sc(r.hi_org)) {
            let who = pick(cs, &[r.hi_org, r.lo_org], true);
            return Err(closed(cs, p, who, "end_speed", &what(x_end.sqrt())));
        }
        let mid = 0.5 * (r.lo + r.hi);
        (r.lo, r.hi) = (mid, mid);
    }
    Ok(r)
}

/// A half-plane that never binds: stands in for a row side that is no
/// half-plane of the stage (a row in x alone or in neither variable, an
/// infinite bound) and for an unbounded `K_{i+1}` above.
const NEVER: HalfPlane = HalfPlane { a: [0.0, 0.0], b: f64::INFINITY };

/// The half-planes of stage i in (u, x), read straight from the rows of
/// point i (no list is built per stage): plane `2k` is row k's upper side
/// `alpha u + beta x <= hi - gamma`, plane `2k + 1` its lower side
/// `-alpha u - beta x <= gamma - lo`, both [`NEVER`] where alpha = 0 (rows
/// in x alone are the box of x); planes `2m` and `2m + 1` keep
/// `x + delta u` in `K_{i+1}` from above and below. The index of a plane is
/// thus also its code (row and side), the same at every stage, which the
/// warm start uses.
struct StagePlanes<'a> {
    rows: Rows<'a>,
    next: [HalfPlane; 2],
}

impl lp2::Planes for StagePlanes<'_> {
    #[inline]
    fn count(&self) -> usize {
        2 * self.rows.len() + 2
    }

    #[inline(always)]
    fn plane(&self, p: usize) -> HalfPlane {
        let m = self.rows.len();
        if p >= 2 * m {
            return self.next[p - 2 * m];
        }
        let (r, k) = (&self.rows, p / 2);
        let (a, b, g) = (r.alpha[k], r.beta[k], r.gamma[k]);
        if a == 0.0 {
            NEVER
        } else if p.is_multiple_of(2) {
            HalfPlane { a: [a, b], b: r.hi[k] - g }
        } else {
            HalfPlane { a: [-a, -b], b: g - r.lo[k] }
        }
    }

    /// Row by row, both sides from one read of the row; the residuals are
    /// those of [`StagePlanes::plane`] term by term (same rounding).
    #[inline]
    fn first_positive(&self, from: usize, p: [f64; 2]) -> usize {
        let m = self.rows.len();
        let resid = |h: HalfPlane| h.a[0] * p[0] + h.a[1] * p[1] - h.b;
        let mut q = from;
        if q < 2 * m && q % 2 == 1 {
            if !(resid(self.plane(q)) <= 0.0) {
                return q;
            }
            q += 1;
        }
        if q < 2 * m {
            let r = &self.rows;
            let k0 = q / 2;
            let it = r.alpha[k0..].iter().zip(&r.beta[k0..]).zip(&r.gamma[k0..]).zip(&r.lo[k0..]).zip(&r.hi[k0..]);
            for (k, ((((&a, &b), &g), &l), &h)) in (k0..).zip(it) {
                if a == 0.0 {
                    continue;
                }
                if !(a * p[0] + b * p[1] - (h - g) <= 0.0) {
                    return 2 * k;
                }
                if !(-a * p[0] + -b * p[1] - (g - l) <= 0.0) {
                    return 2 * k + 1;
                }
            }
            q = 2 * m;
        }
        while q < 2 * m + 2 {
            if !(resid(self.next[q - 2 * m]) <= 0.0) {
                return q;
            }
            q += 1;
        }
        q
    }
}

impl Stage {
    fn new() -> Self {
        Stage {
            next: [NEVER; 2],
            rest_ok: true,
            xlo: 0.0,
            xhi: f64::INFINITY,
            xlo_org: Origin::NonNegative,
            xhi_org: None,
        }
    }

    /// The half-planes of the current stage (built for point i).
    fn planes<'a>(&self, cs: &'a ConstraintSet, i: usize) -> StagePlanes<'a> {
        StagePlanes { rows: point_rows(cs, i), next: self.next }
    }

    /// Prepare stage i: check the rows of point i, the box of x from the
    /// rows in x alone, whether rest satisfies every row, and the planes of
    /// `K_{i+1}` (the rows with alpha != 0 are read in place by the LPs,
    /// [`StagePlanes`]). Kept out of line, with its running bounds in locals,
    /// so that the row loop has registers of its own.
    ///
    /// The row loop assumes valid numbers and only accumulates, without a
    /// branch, whether they were (a NaN or infinite coefficient makes
    /// `a 0 + b 0 + g 0` NaN, a NaN bound fails `l == l`); a row in neither
    /// variable that fails is also only noted. Either case is rare, and then
    /// [`Stage::build_checked`] runs the same loop row by row and reports the
    /// first unusable row or the violated one, exactly as if every row had
    /// been checked on the way.
    #[inline(never)]
    fn build(&mut self, cs: &ConstraintSet, i: usize, next: (f64, f64)) -> Result<(), Infeasible> {
        let rows = point_rows(cs, i);
        let (mut xlo, mut xhi) = (0.0, f64::INFINITY);
        // Row and side of the x bounds (NONE_ROW: x >= 0 below, nothing above).
        let (mut xlo_k, mut xlo_side, mut xhi_k, mut xhi_side) = (NONE_ROW, Side::Lower, NONE_ROW, Side::Upper);
        let mut rest_ok = true;
        let mut finite = 0.0;
        let mut bounds_ok = true;
        let mut zero_rows_ok = true;
        let it = rows.alpha.iter().zip(rows.beta).zip(rows.gamma).zip(rows.lo).zip(rows.hi).enumerate();
        for (k, ((((&a, &b), &g), &l), &h)) in it {
            finite += a * 0.0 + b * 0.0 + g * 0.0;
            bounds_ok &= !l.is_nan() & !h.is_nan();
            rest_ok &= (l <= g) & (g <= h);
            if a != 0.0 {
                // A half-plane pair of the LPs, read in place (StagePlanes).
            } else if b != 0.0 {
                let (xu, xl, su, sl) = if b > 0.0 {
                    ((h - g) / b, (l - g) / b, Side::Upper, Side::Lower)
                } else {
                    ((l - g) / b, (h - g) / b, Side::Lower, Side::Upper)
                };
                if xu < xhi {
                    (xhi, xhi_k, xhi_side) = (xu, k, su);
                }
                if xl > xlo {
                    (xlo, xlo_k, xlo_side) = (xl, k, sl);
                }
            } else {
                zero_rows_ok &= !exceeds(g, h, 0.0) & !exceeds(l, g, 0.0);
            }
        }
        if !(finite == 0.0 && bounds_ok && zero_rows_ok) {
            return Err(self.build_checked(cs, i));
        }
        self.xlo = xlo;
        self.xhi = xhi;
        self.xlo_org =
            if xlo_k == NONE_ROW { Origin::NonNegative } else { Origin::Row { point: i, k: xlo_k, side: xlo_side } };
        self.xhi_org = (xhi_k != NONE_ROW).then_some(Origin::Row { point: i, k: xhi_k, side: xhi_side });
        self.rest_ok = rest_ok;
        let delta = cs.s[i + 1] - cs.s[i];
        self.next[0] = if next.1 < f64::INFINITY { HalfPlane { a: [delta, 1.0], b: next.1 } } else { NEVER };
        self.next[1] = HalfPlane { a: [-delta, -1.0], b: -next.0 };
        Ok(())
    }

    /// The error of a point whose rows [`Stage::build`] found unusable or
    /// violated: the rows in order, the first that is unusable (NaN, an
    /// infinite coefficient) or, in neither variable, violated.
    #[cold]
    #[inline(never)]
    fn build_checked(&mut self, cs: &ConstraintSet, i: usize) -> Infeasible {
        let rows = cs.rows(i);
        let what = "this limit does not depend on the motion and is violated here";
        for k in 0..rows.len() {
            if bad_row(&rows, k) {
                return bad_row_error(cs, i, k);
            }
            let (a, b, g, l, h) = (rows.alpha[k], rows.beta[k], rows.gamma[k], rows.lo[k], rows.hi[k]);
            if a == 0.0 && b == 0.0 {
                if exceeds(g, h, 0.0) {
                    return closed(cs, i, Some((k, Side::Upper)), "", what);
                }
                if exceeds(l, g, 0.0) {
                    return closed(cs, i, Some((k, Side::Lower)), "", what);
                }
            }
        }
        // Not reached: build found a row that fails one of the tests above.
        input_error(cs, i, "constraint_set", format!("unusable rows at point {i}"))
    }

    /// The plane of a code at the current stage, if it is one there (not a
    /// stand-in that never binds).
    fn index_of(planes: &StagePlanes, code: usize) -> Option<usize> {
        use lp2::Planes as _;
        (code < planes.count() && planes.plane(code).b < f64::INFINITY).then_some(code)
    }

    /// Origin of an LP constraint at stage i.
    fn origin(&self, i: usize, m: usize, c: Option<Constraint>, last: Option<&LastRange>) -> Option<Origin> {
        match c? {
            Constraint::Plane(code) => {
                if code >= 2 * m {
                    Some(Origin::Next)
                } else {
                    let side = if code % 2 == 0 { Side::Upper } else { Side::Lower };
                    Some(Origin::Row { point: i, k: code / 2, side })
                }
            }
            Constraint::Lower(0) => last.and_then(|l| l.lo_org),
            Constraint::Upper(0) => last.and_then(|l| l.hi_org),
            Constraint::Lower(_) => Some(self.xlo_org),
            Constraint::Upper(_) => self.xhi_org,
        }
    }
}

/// Codes of the planes active at an LP optimum (for the next stage's warm start).
fn warm_codes(active: &[Option<Constraint>; 2]) -> [usize; 2] {
    let mut w = [usize::MAX; 2];
    for (slot, a) in w.iter_mut().zip(active) {
        if let Some(Constraint::Plane(code)) = a {
            *slot = *code;
        }
    }
    w
}

/// Why `K_i` is empty, as an [`Infeasible`].
fn diagnose(
    cs: &ConstraintSet,
    i: usize,
    stage: &Stage,
    bounds: ([f64; 2], [f64; 2]),
    next: (f64, f64),
    conflict: &[Option<Constraint>; 3],
    last: Option<&LastRange>,
) -> Infeasible {
    let m = cs.m();
    let (lower, upper) = bounds;
    let own = &StagePlanes { rows: point_rows(cs, i), next: [NEVER; 2] };
    let origins = |cs3: &[Option<Constraint>]| -> [Option<Origin>; 3] {
        let mut o = [None; 3];
        for (dst, c) in o.iter_mut().zip(cs3) {
            *dst = stage.origin(i, m, *c, last);
        }
        o
    };
    match lp2::maximise_in([0.0, 1.0], own, lower, upper, &[]) {
        Outcome::Infeasible { conflict } => {
            let who = pick(cs, &origins(&conflict), true);
            return closed(cs, i, who, "polygon", "no motion satisfies all limits at this point");
        }
        Outcome::Optimal { .. } | Outcome::Unbounded => {}
    }
    let delta = cs.s[i + 1] - cs.s[i];
    let c = [delta, 1.0];
    if let Outcome::Optimal { p, active } = lp2::maximise_in(c, own, lower, upper, &[]) {
        let reach = p[1] + delta * p[0];
        if reach < next.0 {
            let who = pick(cs, &origins(&active), false);
            let what = format!(
                "the speed cannot grow enough here to reach sd = {} at the next point, the least from which the end can be reached",
                next.0.sqrt()
            );
            return closed(cs, i, who, "controllable_set", &what);
        }
    }
    if let Outcome::Optimal { p, active } = lp2::minimise_in(c, own, lower, upper, &[]) {
        let reach = p[1] + delta * p[0];
        if reach > next.1 {
            let who = pick(cs, &origins(&active), false);
            let what = format!(
                "the speed cannot drop enough here to reach sd = {} at the next point, the most from which the end can be reached",
                next.1.sqrt()
            );
            return closed(cs, i, who, "controllable_set", &what);
        }
    }
    let who = pick(cs, &origins(conflict), true);
    closed(cs, i, who, "controllable_set", "no speed at this point leads to the end of the path within the limits")
}

/// The time-optimal profile through the rows of `cs`, from path speed
/// `start_speed` at the first grid point to `end_speed` at the last (both
/// sd, >= 0). See the module documentation for the method; the error names
/// where and by which row the way closes (invalid input is reported the
/// same way, with `limit` `grid`, `constraint_set`, `start_speed` or
/// `end_speed`).
pub fn solve(cs: &ConstraintSet, start_speed: f64, end_speed: f64) -> Result<ReachabilitySolution, Infeasible> {
    validate(cs, start_speed, end_speed)?;
    let n = cs.points();
    let m = cs.m();
    let x_start = start_speed * start_speed;
    let x_end = end_speed * end_speed;
    let last = last_range(cs, x_end)?;

    // Backward pass.
    let mut kset = vec![(0.0, 0.0); n];
    kset[n - 1] = (x_end, x_end);
    let mut stage = Stage::new();
    let mut warm_max = [usize::MAX; 2];
    let mut warm_min = [usize::MAX; 2];
    let mut first_active = ([None; 2], [None; 2]);
    for i in (0..n - 1).rev() {
        let next = kset[i + 1];
        stage.build(cs, i, next)?;
        let planes = stage.planes(cs, i);
        let last_here = (i == n - 2).then_some(&last);
        let (ulo, uhi) = last_here.map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.lo, l.hi));
        let bounds = ([ulo, stage.xlo], [uhi, stage.xhi]);
        let mut warm = [usize::MAX; 2];
        let mut nw = 0;
        for &c in &warm_max {
            if let Some(idx) = Stage::index_of(&planes, c) {
                warm[nw] = idx;
                nw += 1;
            }
        }
        let hi = match lp2::maximise_in([0.0, 1.0], &planes, bounds.0, bounds.1, &warm[..nw]) {
            Outcome::Optimal { p, active } => {
                warm_max = warm_codes(&active);
                if i == 0 {
                    first_active.0 = active;
                }
                p[1]
            }
            Outcome::Unbounded => {
                warm_max = [usize::MAX; 2];
                f64::INFINITY
            }
            Outcome::Infeasible { conflict } => {
                return Err(diagnose(cs, i, &stage, bounds, next, &conflict, last_here));
            }
        };
        // Shortcut of the second LP: if standing still satisfies every row
        // exactly and K_{i+1} reaches down to 0, then (u, x) = (0, 0) is
        // feasible and x_min_i = 0.
        let rest_feasible = stage.rest_ok && next.0 == 0.0 && ulo <= 0.0 && uhi >= 0.0;
        if rest_feasible {
            kset[i] = (0.0, hi);
            continue;
        }
        nw = 0;
        for &c in &warm_min {
            if let Some(idx) = Stage::index_of(&planes, c) {
                warm[nw] = idx;
                nw += 1;
            }
        }
        let lo = match lp2::minimise_in([0.0, 1.0], &planes, bounds.0, bounds.1, &warm[..nw]) {
            Outcome::Optimal { p, active } => {
                warm_min = warm_codes(&active);
                if i == 0 {
                    first_active.1 = active;
                }
                p[1]
            }
            // x >= 0 bounds it below; kept for completeness.
            Outcome::Unbounded => stage.xlo,
            Outcome::Infeasible { conflict } => {
                return Err(diagnose(cs, i, &stage, bounds, next, &conflict, last_here));
            }
        };
        kset[i] = if lo <= hi { (lo, hi) } else { (0.5 * (lo + hi), 0.5 * (lo + hi)) };
    }

    // The start speed must lie in K_0 (stage 0 is still in `stage`).
    let last0 = (n == 2).then_some(&last);
    let (k0lo, k0hi) = kset[0];
    if exceeds(x_start, k0hi, 0.0) {
        let who = if exceeds(x_start, stage.xhi, 0.0) {
            pick(cs, &[stage.xhi_org], false)
        } else {
            let a = first_active.0;
            pick(cs, &[stage.origin(0, m, a[0], last0), stage.origin(0, m, a[1], last0)], false)
        };
        let what = format!(
            "the start speed {start_speed} is above {}, the most from which the path can be followed",
            k0hi.sqrt()
        );
        return Err(closed(cs, 0, who, "start_speed", &what));
    }
    if exceeds(k0lo, x_start, 0.0) {
        let who = if exceeds(stage.xlo, x_start, 0.0) {
            pick(cs, &[Some(stage.xlo_org)], false)
        } else {
            let a = first_active.1;
            pick(cs, &[stage.origin(0, m, a[0], last0), stage.origin(0, m, a[1], last0)], false)
        };
        let what = format!(
            "the start speed {start_speed} is below {}, the least from which the end speed can be reached",
            k0lo.sqrt()
        );
        return Err(closed(cs, 0, who, "start_speed", &what));
    }

    // Forward pass.
    let mut x = vec![0.0; n];
    let mut active = vec![None; n];
    x[0] = x_start;
    for i in 0..n - 1 {
        let rows = point_rows(cs, i);
        let delta = cs.s[i + 1] - cs.s[i];
        let xi = x[i];
        let (klo, khi) = kset[i + 1];
        // The rows of point i first (kept apart for `active`), then K_{i+1}
        // and, at the last interval, the rows of point N-1.
        // Sources: None = K_{i+1}, Some((true, k, side)) = row of point i, Some((false, ..)) = row of point N-1.
        // Each bound is a fraction num / den with den = |alpha| > 0; they
        // are compared cross-multiplied, so that the loop divides nowhere.
        let (mut hn, mut hd, mut hk) = (f64::INFINITY, 1.0, None::<(usize, Side)>);
        let (mut ln, mut ld, mut lk) = (f64::NEG_INFINITY, 1.0, None::<(usize, Side)>);
        let it = rows.alpha.iter().zip(rows.beta).zip(rows.gamma).zip(rows.lo).zip(rows.hi).enumerate();
        for (k, ((((&a, &b), &g), &lo), &hi)) in it {
            if a == 0.0 {
                continue;
            }
            let r = b * xi + g;
            let (un, lnum, den, su, sl) = if a > 0.0 {
                (hi - r, lo - r, a, Side::Upper, Side::Lower)
            } else {
                (r - lo, r - hi, -a, Side::Lower, Side::Upper)
            };
            if un * hd < hn * den {
                (hn, hd, hk) = (un, den, Some((k, su)));
            }
            if lnum * ld > ln * den {
                (ln, ld, lk) = (lnum, den, Some((k, sl)));
            }
        }
        let row_hi = (hn / hd, hk);
        let row_lo = (ln / ld, lk);
        let mut uh = row_hi.0;
        let mut ul = row_lo.0;
        let mut uh_src = row_hi.1.map(|(k, s)| (true, k, s));
        let mut ul_src = row_lo.1.map(|(k, s)| (true, k, s));
        let (kuh, kul) = ((khi - xi) / delta, (klo - xi) / delta);
        if kuh < uh {
            (uh, uh_src) = (kuh, None);
        }
        if kul > ul {
            (ul, ul_src) = (kul, None);
        }
        if i == n - 2 {
            let org = |o: Option<Origin>| match o {
                Some(Origin::Row { k, side, .. }) => Some((false, k, side)),
                _ => None,
            };
            if last.hi < uh {
                (uh, uh_src) = (last.hi, org(last.hi_org));
            }
            if last.lo > ul {
                (ul, ul_src) = (last.lo, org(last.lo_org));
            }
        }
        if uh == f64::INFINITY {
            return Err(closed(
                cs,
                i,
                None,
                "unbounded",
                "no limit bounds the path speed or acceleration here: the motion could be arbitrarily fast",
            ));
        }
        let u = if ul <= uh {
            uh
        } else {
            let last_rows = cs.rows(n - 1);
            // The scale of a bound: its row's terms, or those of `x_i + delta u` against K_{i+1}.
            let sc = |src: Option<(bool, usize, Side)>, kb: f64| match src {
                Some((true, k, side)) => u_scale(&rows, k, side, xi),
                Some((false, k, side)) => u_scale(&last_rows, k, side, x_end),
                None => (kb.abs() + xi.abs()) / delta,
            };
            if ul - uh > SLACK_REL * (sc(ul_src, klo) + sc(uh_src, khi)) {
                let who = [ul_src, uh_src].into_iter().flatten().next().map(|(_, k, side)| (k, side));
                return Err(closed(
                    cs,
                    i,
                    who,
                    "controllable_set",
                    "rounding left the forward pass without an admissible acceleration (numerically degenerate limits)",
                ));
            }
            0.5 * (ul + uh)
        };
        x[i + 1] = (xi + delta * u).clamp(klo, khi);
        let u_eff = (x[i + 1] - xi) / delta;
        // The row that fixes u_i: the greedy maximum if a row of point i
        // gives it, else a row of point i that is tight all the same (on a
        // braking arc the lower bound meets the controllable set's).
        active[i] = match uh_src {
            Some((true, k, side)) => Some((k, side)),
            _ => [row_lo.1, row_hi.1].into_iter().flatten().find(|&(k, side)| tight(&rows, k, side, u_eff, xi)),
        };
        if i == n - 2 {
            let lr = cs.rows(n - 1);
            active[n - 1] = [last.hi_org, last.lo_org].into_iter().flatten().find_map(|o| match o {
                Origin::Row { k, side, .. } if tight(&lr, k, side, u_eff, x[n - 1]) => Some((k, side)),
                _ => None,
            });
        }
    }

    Ok(ReachabilitySolution { profile: Profile { s: cs.s.clone(), x }, controllable: kset, active })
}
