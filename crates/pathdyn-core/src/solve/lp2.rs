//! Exact linear programs in two variables: maximise `c . p` over
//! `p = (p0, p1)` subject to half-planes `a . p <= b` and box bounds
//! `lower <= p <= upper`.
//!
//! Every stage of the reachability solver ([`super::reachability`]) solves two
//! of these with a few dozen half-planes. A general LP crate (simplex or
//! interior point) would spend more time setting up one problem than this
//! solver needs for the whole stage, and it would allocate; here one call is a
//! few dozen dot products and allocates nothing: the caller owns the
//! half-planes, as a slice or as any [`Planes`] that computes them on demand
//! (the reachability solver reads them from its constraint rows in place).
//!
//! # Method
//!
//! Seidel's incremental algorithm (R. Seidel 1991, "Small-dimensional linear
//! programming and convex hulls made easy"; de Berg et al., *Computational
//! Geometry*, §4.4). Start at the box's best corner; add the half-planes one
//! by one; while the current optimum satisfies a half-plane it stays optimal;
//! when it violates one, the new optimum lies on that half-plane's boundary
//! line and is found by a one-variable LP over the constraints added so far.
//! In a random order the expected work is O(m) (O(m^2) at worst); the
//! caller chooses the order and may name a few half-planes to take first (a
//! warm start: the ones active at a neighbouring stage, which usually fix the
//! optimum at once, so that every other half-plane costs one dot product).
//! The reachability solver passes rows in their given order with such a warm
//! start. On its benchmark problem (N = 1000, 30 rows) a fixed-seed shuffle
//! of the rows was measured at about one line LP per LP, the warm start doing
//! the work; the given order was 15% faster overall (sequential reads), so
//! the shuffle was dropped.
//!
//! Infinite box bounds are replaced by an artificial box at [`LP_BIG`]. A final
//! optimum that rests on an artificial side means the LP is unbounded. Ties
//! (the objective orthogonal to a boundary line) are broken towards the point
//! of the line nearest the origin, so that a bounded LP never rests on the
//! artificial box.
//!
//! Degenerate input is handled: zero rows `0 . p <= b`, parallel and
//! coincident boundary lines (a zero-width strip `b' <= a . p <= b` is an
//! equality), infinite right-hand sides (`b = +inf` never binds, `b = -inf`
//! is infeasible). NaN input is not checked (callers validate their data).

/// Relative feasibility slack: a constraint counts as violated when
/// `a . p - b > FEAS_REL * (|a0 p0| + |a1 p1| + |b|)`, i.e. by more than the
/// rounding error of evaluating it at a vertex that was itself computed from
/// two other constraints (a few hundred ulps of the terms involved, with room
/// for a condition number of a few hundred). Far below any tolerance a caller
/// checks results with (the reachability tests ask for 1e-9).
pub const FEAS_REL: f64 = 1e-12;

/// Two directions count as orthogonal when `|g . d|` is below this multiple
/// of `|g0 d0| + |g1 d1|`: that is the rounding error of a two-term dot
/// product (2 ulps per term, doubled for safety). Used for parallel boundary
/// lines (which then give no bound along a line, only a yes/no test) and for
/// an objective orthogonal to a line (a tie). Without it, two coincident
/// lines given with different scalings would cut a line at a random point.
pub const PARALLEL_REL: f64 = 8.0 * f64::EPSILON;

/// Half-width of the artificial box that stands in for infinite bounds.
/// Bounds at or beyond it count as infinite, and so does a vertex beyond it.
/// Large enough for any physical (u, x), small enough that products with
/// coefficients up to 1e100 stay finite.
pub const LP_BIG: f64 = 1e100;

/// The half-plane `a[0] p0 + a[1] p1 <= b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane {
    /// Coefficients.
    pub a: [f64; 2],
    /// Right-hand side; `+inf` never binds.
    pub b: f64,
}

/// The half-planes of an LP, read by index: a slice, or planes a caller
/// computes on the fly from its own data (the reachability solver reads
/// them straight from the constraint rows, without building a list per
/// stage). A plane with `b = +inf` never binds, so a source may stand one in
/// for a constraint that does not exist.
pub trait Planes {
    /// Number of half-planes.
    fn count(&self) -> usize;

    /// Half-plane k (`k < count()`).
    fn plane(&self, k: usize) -> HalfPlane;

    /// The first index `>= from` whose residual `a . p - b` is not `<= 0`
    /// (positive or NaN), `count()` if none. It must evaluate exactly
    /// `a[0] * p[0] + a[1] * p[1] - b` of [`Planes::plane`] (the rounding of
    /// the solver's own test), so that every plane it skips is one the
    /// solver accepts.
    fn first_positive(&self, from: usize, p: [f64; 2]) -> usize {
        (from..self.count())
            .find(|&k| {
                let h = self.plane(k);
                !(h.a[0] * p[0] + h.a[1] * p[1] - h.b <= 0.0)
            })
            .unwrap_or(self.count())
    }
}

impl Planes for [HalfPlane] {
    #[inline]
    fn count(&self) -> usize {
        self.len()
    }

    #[inline]
    fn plane(&self, k: usize) -> HalfPlane {
        self[k]
    }

    #[inline]
    fn first_positive(&self, from: usize, p: [f64; 2]) -> usize {
        from + first_positive(&self[from..], p)
    }
}

/// One constraint of an LP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constraint {
    /// The half-plane with this index in the slice given to the solver.
    Plane(usize),
    /// `p[j] >= lower[j]`.
    Lower(usize),
    /// `p[j] <= upper[j]`.
    Upper(usize),
}

/// What an LP gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// An optimal point and the (up to two) constraints that fix it; `None`
    /// where fewer constraints are tight (a tie broken towards the origin, or
    /// a zero objective component).
    Optimal {
        /// The optimal point.
        p: [f64; 2],
        /// Constraints tight at `p` that define it.
        active: [Option<Constraint>; 2],
    },
    /// The objective grows without bound on the feasible set.
    Unbounded,
    /// No point satisfies all constraints; `conflict` is a subset of at most
    /// three constraints that is already infeasible by itself (a box side
    /// that is infinite shows as `None`).
    Infeasible {
        /// An infeasible subset.
        conflict: [Option<Constraint>; 3],
    },
}

/// Internal constraint id: genuine constraints, or a side of the artificial box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Id {
    Real(Constraint),
    Artificial,
}

impl Id {
    fn public(self) -> Option<Constraint> {
        match self {
            Id::Real(c) => Some(c),
            Id::Artificial => None,
        }
    }
}

/// `|a0 p0| + |a1 p1| + |b|`: the scale against which a constraint's residual is judged.
#[inline]
fn scale(a: [f64; 2], p: [f64; 2], b: f64) -> f64 {
    (a[0] * p[0]).abs() + (a[1] * p[1]).abs() + b.abs()
}

/// The current point `p`, also kept as `p0 + t d` (a corner of the box has
/// `d = 0`) when it rests on the artificial box (`far`). A point far out on
/// a line is not representable to the precision its line's neighbours need:
/// evaluating a constraint parallel to that line at the rounded point would
/// cancel catastrophically. In the `p0 + t d` form the parallel part
/// `t (a . d)` is exactly zero. Points off the artificial box are evaluated
/// directly.
#[derive(Clone, Copy, Debug)]
struct Pt {
    p: [f64; 2],
    p0: [f64; 2],
    d: [f64; 2],
    t: f64,
    far: bool,
}

impl Pt {
    fn corner(p: [f64; 2], far: bool) -> Self {
        Pt { p, p0: p, d: [0.0, 0.0], t: 0.0, far }
    }

    fn on_line(p0: [f64; 2], d: [f64; 2], t: f64, far: bool) -> Self {
        Pt { p: [p0[0] + t * d[0], p0[1] + t * d[1]], p0, d, t, far }
    }
}

/// `a . d`, or zero when it is below rounding (see [`PARALLEL_REL`]).
#[inline]
fn along(a: [f64; 2], d: [f64; 2]) -> f64 {
    let ad = a[0] * d[0] + a[1] * d[1];
    if ad.abs() <= PARALLEL_REL * ((a[0] * d[0]).abs() + (a[1] * d[1]).abs()) {
        0.0
    } else {
        ad
    }
}

/// True when `a . p <= b` fails by more than [`FEAS_REL`] relative.
#[inline]
fn violates(h: &HalfPlane, p: &Pt) -> bool {
    if !p.far {
        let r = h.a[0] * p.p[0] + h.a[1] * p.p[1] - h.b;
        if r <= 0.0 {
            return false;
        }
        return h.b == f64::NEG_INFINITY || r > FEAS_REL * scale(h.a, p.p, h.b);
    }
    let base = h.a[0] * p.p0[0] + h.a[1] * p.p0[1];
    let moved = if p.t == 0.0 { 0.0 } else { p.t * along(h.a, p.d) };
    let r = base + moved - h.b;
    if r <= 0.0 {
        return false;
    }
    if h.b == f64::NEG_INFINITY {
        return true;
    }
    r > FEAS_REL * (scale(h.a, p.p0, h.b) + moved.abs())
}

/// Box violation of `p[j]` against a bound `q` in direction `sign`
/// (`+1` upper, `-1` lower), relative.
#[inline]
fn box_violates(pj: f64, q: f64, sign: f64) -> bool {
    let r = sign * (pj - q);
    r > 0.0 && r > FEAS_REL * (pj.abs() + q.abs())
}

/// The order in which half-planes are added: `first` (valid indices only),
/// then every other index in slice order.
#[inline]
fn order(first: &[usize], n: usize) -> impl Iterator<Item = usize> + '_ {
    first.iter().copied().filter(move |&k| k < n).chain((0..n).filter(move |k| !first.contains(k)))
}

/// Index of the first half-plane whose residual `a . p - b` at a point off
/// the artificial box is not `<= 0` (positive or NaN; the same expression as
/// [`violates`], so the same rounding: every plane skipped is one that
/// `violates` accepts at once), `planes.len()` if none. Four at a time, one
/// branch per four, since at a warm-started optimum nearly all hold.
#[inline]
fn first_positive(planes: &[HalfPlane], p: [f64; 2]) -> usize {
    let r = |h: &HalfPlane| h.a[0] * p[0] + h.a[1] * p[1] - h.b;
    let mut chunks = planes.chunks_exact(4);
    let mut base = 0;
    for ch in &mut chunks {
        let (r0, r1, r2, r3) = (r(&ch[0]), r(&ch[1]), r(&ch[2]), r(&ch[3]));
        if !((r0 <= 0.0) & (r1 <= 0.0) & (r2 <= 0.0) & (r3 <= 0.0)) {
            return base + [r0, r1, r2, r3].iter().position(|&x| !(x <= 0.0)).unwrap_or(0);
        }
        base += 4;
    }
    let rest = chunks.remainder();
    base + rest.iter().position(|h| !(r(h) <= 0.0)).unwrap_or(rest.len())
}

/// Maximise `c . p` subject to `planes` and `lower <= p <= upper`
/// (`-inf` / `+inf` for a missing bound). The half-planes with the indices in
/// `first` are taken first (a warm start; invalid indices are ignored), the
/// rest in slice order. No allocation.
pub fn maximise(c: [f64; 2], planes: &[HalfPlane], lower: [f64; 2], upper: [f64; 2], first: &[usize]) -> Outcome {
    maximise_in(c, planes, lower, upper, first)
}

/// [`maximise`] over any [`Planes`] (the same algorithm, the same order).
pub fn maximise_in<P: Planes + ?Sized>(
    c: [f64; 2],
    planes: &P,
    lower: [f64; 2],
    upper: [f64; 2],
    first: &[usize],
) -> Outcome {
    let mut lo = [0.0; 2];
    let mut hi = [0.0; 2];
    let mut lo_id = [Id::Artificial; 2];
    let mut hi_id = [Id::Artificial; 2];
    for j in 0..2 {
        if lower[j] > -LP_BIG {
            lo[j] = lower[j];
            lo_id[j] = Id::Real(Constraint::Lower(j));
        } else {
            lo[j] = -LP_BIG;
        }
        if upper[j] < LP_BIG {
            hi[j] = upper[j];
            hi_id[j] = Id::Real(Constraint::Upper(j));
        } else {
            hi[j] = LP_BIG;
        }
        if box_violates(lo[j], hi[j], 1.0) {
            return Outcome::Infeasible { conflict: [lo_id[j].public(), hi_id[j].public(), None] };
        }
    }

    // The box's best corner; a zero objective component takes the bound
    // nearest zero (the tie rule).
    let mut corner = [0.0; 2];
    let mut active = [None::<Id>; 2];
    for j in 0..2 {
        if c[j] > 0.0 {
            corner[j] = hi[j];
            active[j] = Some(hi_id[j]);
        } else if c[j] < 0.0 {
            corner[j] = lo[j];
            active[j] = Some(lo_id[j]);
        } else if lo[j] > hi[j] {
            // Empty within the slack: the midpoint, both sides tight.
            corner[j] = 0.5 * (lo[j] + hi[j]);
            active[j] = Some(lo_id[j]);
        } else if 0.0 < lo[j] {
            corner[j] = lo[j];
            active[j] = Some(lo_id[j]);
        } else if 0.0 > hi[j] {
            corner[j] = hi[j];
            active[j] = Some(hi_id[j]);
        }
    }
    if active[0].is_none() {
        active.swap(0, 1);
    }
    let far = active.contains(&Some(Id::Artificial));
    let mut v = Pt::corner(corner, far);

    let n = planes.count();
    // The order: `first`, then the rest in slice order. The check is inline;
    // only a violated half-plane calls the (rarer, longer) line LP. `pos` is
    // the number of half-planes taken before the one visited.
    macro_rules! visit {
        ($k:expr, $pos:expr) => {{
            let k = $k;
            if violates(&planes.plane(k), &v) {
                match on_line(c, planes, k, order(first, n).take($pos), &lo, &hi, &lo_id, &hi_id) {
                    Ok((p, g)) => {
                        v = p;
                        active = [Some(Id::Real(Constraint::Plane(k))), g];
                    }
                    Err(conflict) => return Outcome::Infeasible { conflict },
                }
            }
        }};
    }
    let mut first_visits = 0;
    for &k in first {
        if k < n {
            visit!(k, first_visits);
            first_visits += 1;
        }
    }
    let mut k = 0;
    while k < n {
        if !v.far {
            // A half-plane that holds exactly at the point cannot be violated
            // (see `violates`): jump to the next one that may be.
            k = planes.first_positive(k, v.p);
            if k >= n {
                break;
            }
        }
        if !first.contains(&k) {
            // Taken before k: all of `first`, and the others below k.
            let below = first.iter().enumerate().filter(|&(t, &f)| f < k && !first[..t].contains(&f)).count();
            visit!(k, first_visits + k - below);
        }
        k += 1;
    }

    let p = v.p;
    if active.contains(&Some(Id::Artificial)) || !(p[0].is_finite() && p[1].is_finite()) {
        return Outcome::Unbounded;
    }
    Outcome::Optimal { p, active: [active[0].and_then(Id::public), active[1].and_then(Id::public)] }
}

/// Minimise `c . p`: [`maximise`] with `-c`.
pub fn minimise(c: [f64; 2], planes: &[HalfPlane], lower: [f64; 2], upper: [f64; 2], first: &[usize]) -> Outcome {
    maximise([-c[0], -c[1]], planes, lower, upper, first)
}

/// [`minimise`] over any [`Planes`].
pub fn minimise_in<P: Planes + ?Sized>(
    c: [f64; 2],
    planes: &P,
    lower: [f64; 2],
    upper: [f64; 2],
    first: &[usize],
) -> Outcome {
    maximise_in([-c[0], -c[1]], planes, lower, upper, first)
}

/// The one-variable LP on the boundary line of `planes[k]`: the best point
/// of that line that satisfies the box and the half-planes `prior`, with the
/// constraint that bounds it (if any).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn on_line<P: Planes + ?Sized>(
    c: [f64; 2],
    planes: &P,
    k: usize,
    prior: impl Iterator<Item = usize>,
    lo: &[f64; 2],
    hi: &[f64; 2],
    lo_id: &[Id; 2],
    hi_id: &[Id; 2],
) -> Result<(Pt, Option<Id>), [Option<Constraint>; 3]> {
    let h = &planes.plane(k);
    let this = Some(Constraint::Plane(k));
    let a = h.a;
    let nn = a[0] * a[0] + a[1] * a[1];
    if nn == 0.0 || h.b == f64::NEG_INFINITY {
        // `0 . p <= b` with b < 0 (it was found violated), or b = -inf.
        return Err([this, None, None]);
    }
    // Line: p(t) = p0 + t d, p0 the point of the line nearest the origin.
    let d = [-a[1], a[0]];
    let p0 = [a[0] * h.b / nn, a[1] * h.b / nn];
    let at = |t: f64, far: bool| Pt::on_line(p0, d, t, far);
    let mut tlo = f64::NEG_INFINITY;
    let mut thi = f64::INFINITY;
    let mut tlo_id = Id::Artificial;
    let mut thi_id = Id::Artificial;

    for j in 0..2 {
        if d[j] > 0.0 {
            let (t0, t1) = ((lo[j] - p0[j]) / d[j], (hi[j] - p0[j]) / d[j]);
            if t0 > tlo {
                (tlo, tlo_id) = (t0, lo_id[j]);
            }
            if t1 < thi {
                (thi, thi_id) = (t1, hi_id[j]);
            }
        } else if d[j] < 0.0 {
            let (t0, t1) = ((hi[j] - p0[j]) / d[j], (lo[j] - p0[j]) / d[j]);
            if t0 > tlo {
                (tlo, tlo_id) = (t0, hi_id[j]);
            }
            if t1 < thi {
                (thi, thi_id) = (t1, lo_id[j]);
            }
        } else {
            // The line runs along axis 1 - j: p[j] = p0[j] everywhere.
            if box_violates(p0[j], lo[j], -1.0) {
                return Err([this, lo_id[j].public(), None]);
            }
            if box_violates(p0[j], hi[j], 1.0) {
                return Err([this, hi_id[j].public(), None]);
            }
        }
    }

    for gi in prior {
        let g = &planes.plane(gi);
        let gd = along(g.a, d);
        let slack = g.b - (g.a[0] * p0[0] + g.a[1] * p0[1]);
        if gd == 0.0 {
            // Parallel: g holds along the whole line or nowhere on it.
            if slack < 0.0 && (g.b == f64::NEG_INFINITY || -slack > FEAS_REL * scale(g.a, p0, g.b)) {
                return Err([this, Some(Constraint::Plane(gi)), None]);
            }
        } else if gd > 0.0 {
            let t = slack / gd;
            if t < thi {
                (thi, thi_id) = (t, Id::Real(Constraint::Plane(gi)));
            }
        } else {
            let t = slack / gd;
            if t > tlo {
                (tlo, tlo_id) = (t, Id::Real(Constraint::Plane(gi)));
            }
        }
    }

    if tlo > thi {
        // Empty, or empty only by rounding: judge at the midpoint, in the
        // scale of the two constraints that cross.
        let t = 0.5 * (tlo + thi);
        let pt = at(t, false);
        let p = pt.p;
        let bad = |id: Id| match id {
            Id::Artificial => true,
            Id::Real(Constraint::Plane(gi)) => violates(&planes.plane(gi), &pt),
            Id::Real(Constraint::Lower(j)) => box_violates(p[j], lo[j], -1.0),
            Id::Real(Constraint::Upper(j)) => box_violates(p[j], hi[j], 1.0),
        };
        if bad(tlo_id) || bad(thi_id) || !t.is_finite() {
            return Err([this, tlo_id.public(), thi_id.public()]);
        }
        return Ok((pt, Some(tlo_id)));
    }

    let cd = along(c, d);
    let tie = cd == 0.0;
    let (t, id) = if tie {
        if tlo > 0.0 {
            (tlo, Some(tlo_id))
        } else if thi < 0.0 {
            (thi, Some(thi_id))
        } else {
            (0.0, None)
        }
    } else if cd > 0.0 {
        (thi, Some(thi_id))
    } else {
        (tlo, Some(tlo_id))
    };
    Ok((at(t, id == Some(Id::Artificial)), id))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hp(a0: f64, a1: f64, b: f64) -> HalfPlane {
        HalfPlane { a: [a0, a1], b }
    }

    const INF: f64 = f64::INFINITY;

    #[test]
    fn triangle_vertex() {
        // x + y <= 1, x >= 0, y >= 0; maximise 2x + y: (1, 0).
        let planes = [hp(1.0, 1.0, 1.0)];
        match maximise([2.0, 1.0], &planes, [0.0, 0.0], [INF, INF], &[]) {
            Outcome::Optimal { p, active } => {
                assert!((p[0] - 1.0).abs() < 1e-15 && p[1].abs() < 1e-15, "{p:?}");
                assert!(active.contains(&Some(Constraint::Plane(0))));
                assert!(active.contains(&Some(Constraint::Lower(1))));
            }
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn unbounded_and_tie_on_a_ray() {
        let planes = [hp(0.0, 1.0, 3.0)];
        // maximise u over {x <= 3}: unbounded.
        assert_eq!(maximise([1.0, 0.0], &planes, [-INF, -INF], [INF, INF], &[]), Outcome::Unbounded);
        // maximise x over the same strip: 3 (u free, tie broken at u = 0).
        match maximise([0.0, 1.0], &planes, [-INF, -INF], [INF, INF], &[]) {
            Outcome::Optimal { p, .. } => assert_eq!(p, [0.0, 3.0]),
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn equality_strip_and_zero_rows() {
        // 1 <= u + x <= 1, 0 <= x <= 5, u <= 0.25: max x = 1 - u at u = ... x max 5 needs u = -4.
        let planes = [hp(1.0, 1.0, 1.0), hp(-1.0, -1.0, -1.0), hp(0.0, 0.0, 2.0), hp(1.0, 0.0, 0.25)];
        match maximise([0.0, 1.0], &planes, [-INF, 0.0], [INF, 5.0], &[]) {
            Outcome::Optimal { p, .. } => assert!((p[0] + 4.0).abs() < 1e-14 && (p[1] - 5.0).abs() < 1e-14),
            o => panic!("{o:?}"),
        }
        match minimise([0.0, 1.0], &planes, [-INF, 0.0], [INF, 5.0], &[]) {
            Outcome::Optimal { p, .. } => assert!((p[0] - 0.25).abs() < 1e-14 && (p[1] - 0.75).abs() < 1e-14),
            o => panic!("{o:?}"),
        }
        // a violated zero row
        let bad = [hp(0.0, 0.0, -1.0)];
        assert_eq!(
            maximise([1.0, 1.0], &bad, [0.0, 0.0], [1.0, 1.0], &[]),
            Outcome::Infeasible { conflict: [Some(Constraint::Plane(0)), None, None] }
        );
    }

    #[test]
    fn parallel_infeasible_strip() {
        // u + x <= 1 and u + x >= 2, given with different scalings.
        let planes = [hp(3.0, 3.0, 3.0), hp(-1.0, -1.0, -2.0)];
        match maximise([1.0, 0.0], &planes, [-INF, -INF], [INF, INF], &[]) {
            Outcome::Infeasible { conflict } => {
                assert!(conflict.contains(&Some(Constraint::Plane(0))));
                assert!(conflict.contains(&Some(Constraint::Plane(1))));
            }
            o => panic!("{o:?}"),
        }
    }
}
