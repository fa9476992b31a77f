//! The polygon of admissible `(u, x)` at one grid point (§3.1, eqs. 13-15),
//! the maximum velocity curve (eq. 14) and the admissible `u` interval at a
//! given `x`.
//!
//! Every row `lo <= alpha u + beta x + gamma <= hi` is a strip in the
//! `(u, x)` plane. A row with `alpha != 0` bounds `u` by a line
//! `u = p + q x` on each finite side (eq. 15 with the seed's `A = alpha`,
//! `B = beta`); a row with `alpha = 0` bounds `x` only (eq. 13, right, and
//! the speed limits of eq. 14). So the polygon is
//!
//! `{ (u, x) : x_lo <= x <= x_hi,  max_j L_j(x) <= u <= min_j U_j(x) }`
//!
//! where `x_lo >= 0` and `x_hi` come from folding all x-only rows, the `U_j`
//! are the upper bounds on u and the `L_j` the lower ones. `min U` is a
//! concave chain and `max L` a convex one: both are lower envelopes of lines
//! (the dual of a convex hull), found by sorting the lines by slope and one
//! stack pass, O(m log m). Their difference is concave, so the admissible x
//! form one interval, found by walking the merged breakpoints.

use super::constraints::{Rows, Side};

/// An `alpha` this small next to `beta` makes the row a bound on x alone.
/// Treating it as a line in u would divide by it and give lines of slope
/// ~1e12 whose evaluation loses all digits; the x-only reading is off by
/// `|alpha u / beta| <= 1e-12 |u|` in x, below any physical effect.
pub const X_ONLY_REL: f64 = 1e-12;

/// Relative slack before a polygon is declared empty: the u-interval width
/// at the best x may be this much below zero (relative to `1 + |u|`) and the
/// polygon is then one point. Rounding in the few products that form a line
/// is ~1e-15; a clash that a physical limit causes is far larger.
pub const EMPTY_REL: f64 = 1e-10;

/// Two vertices closer than this (relative to `1 + |coordinate|`) are one:
/// the edge between them has zero length and is dropped (e.g. where three
/// lines meet, or where the polygon pinches to a segment or a point).
pub const VERTEX_MERGE_REL: f64 = 1e-12;

/// Two slopes this close (relative) make two lines parallel: only the
/// lower one can bound. Lines built as multiples of each other (a joint's
/// torque and acceleration rows can be) differ in slope by rounding only,
/// and their crossing at x ~ 1e15 is an artefact; treating them as parallel
/// moves the envelope by at most `1e-12 |q| x`.
pub const SLOPE_REL: f64 = 1e-12;

/// Default half-width in u of the box that closes a polygon no limit bounds
/// in u, and default height of the box in x. Only drawing uses this part;
/// every solver reads `unbounded` and the real edges.
pub const DEFAULT_BOX: f64 = 1.0e3;

/// What an edge of a polygon lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EdgeTag {
    /// One side of a row of the [`super::ConstraintSet`].
    Row {
        /// Row index within the point's rows.
        row: usize,
        /// Which bound of the row.
        side: Side,
    },
    /// The axis `x = sd^2 = 0`.
    XMin,
    /// The drawing box of an unbounded polygon (no limit there).
    Clip,
}

/// A convex polygon in `(u, x)`: vertices counter-clockwise (u to the right,
/// x up), starting at the lowest-x, lowest-u vertex; edge k joins vertex k and
/// vertex k+1 (cyclic). A segment has two vertices and two edges (one per
/// side), a point one vertex and one edge.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Polygon {
    /// Vertices `[u, x]`.
    pub vertices: Vec<[f64; 2]>,
    /// Edge k runs from vertex k to vertex k+1.
    pub edges: Vec<EdgeTag>,
    /// True when some edge is [`EdgeTag::Clip`]: no limit bounds the polygon
    /// there, and the vertices are those of its part inside the box.
    pub unbounded: bool,
}

/// No `(u, x)` satisfies every row at this point.
#[derive(Clone, Debug, PartialEq)]
pub struct EmptyPolygon {
    /// The x where the rows come closest to agreeing.
    pub x: f64,
    /// The row sides that clash there (a set containing a minimal certificate).
    pub clash: Vec<EdgeTag>,
}

/// A row holds NaN or an infinite coefficient.
#[derive(Clone, Debug, PartialEq)]
pub enum PolygonError {
    /// No admissible point.
    Empty(EmptyPolygon),
    /// Row `row` has a coefficient that is not finite (or a NaN bound).
    NotFinite {
        /// The row.
        row: usize,
    },
}

/// The row side a [`Line`] comes from, in one word: `2 row` for the upper
/// side, `2 row + 1` for the lower, `u64::MAX` for the drawing box
/// ([`EdgeTag::Clip`]). Its integer order is the order of the envelope's
/// tie-break (lower row first, upper side first, the box last), and it
/// keeps a line at three words: the envelope code sorts and copies lines,
/// and only the polygon's edges need an [`EdgeTag`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct LineTag(u64);

impl LineTag {
    /// The drawing box's line.
    pub(super) const CLIP: LineTag = LineTag(u64::MAX);

    /// Row `row`'s upper side (`upper`) or lower side.
    #[inline]
    pub(super) fn row(row: usize, upper: bool) -> LineTag {
        LineTag(((row as u64) << 1) | u64::from(!upper))
    }

    /// The edge this line makes.
    #[inline]
    fn edge(self) -> EdgeTag {
        if self == LineTag::CLIP {
            EdgeTag::Clip
        } else {
            EdgeTag::Row { row: (self.0 >> 1) as usize, side: if self.0 & 1 == 0 { Side::Upper } else { Side::Lower } }
        }
    }
}

/// A line `u = p + q x` bounding u.
#[derive(Clone, Copy, Debug)]
pub(super) struct Line {
    pub(super) p: f64,
    pub(super) q: f64,
    pub(super) tag: LineTag,
}

impl Line {
    #[inline]
    fn at(&self, x: f64) -> f64 {
        self.p + self.q * x
    }
}

/// x of the crossing of two lines of different slopes.
#[inline]
fn cross(a: &Line, b: &Line) -> f64 {
    (b.p - a.p) / (a.q - b.q)
}

/// The order of the envelope's stack pass: slope descending; among equal
/// slopes the lowest line first; ties on both keep the lower row index. A
/// chain holds one line per row side, so no two lines compare equal and every
/// sort gives the same order.
#[inline]
fn envelope_order(a: &Line, b: &Line) -> std::cmp::Ordering {
    b.q.total_cmp(&a.q).then(a.p.total_cmp(&b.p)).then(a.tag.cmp(&b.tag))
}

/// Lower envelope (pointwise minimum) of `lines` over all x, in place:
/// `lines` becomes the envelope (slopes strictly decreasing) and `brk`
/// its breakpoints (`brk[k]` = where `lines[k]` hands over to
/// `lines[k+1]`). In place because after pruning most chains hold one or
/// two lines: the common envelope is the input itself, with no copy.
#[inline(always)]
fn lower_envelope(lines: &mut Vec<Line>, brk: &mut Vec<f64>) {
    brk.clear();
    let n = lines.len();
    if n <= 1 {
        // The common case after pruning: one line is the envelope.
        return;
    }
    if n == 2 {
        // The stack pass below on two lines, written out (the most common
        // case after pruning but one): the same steps and operations.
        let (mut a, mut b) = (lines[0], lines[1]);
        if envelope_order(&b, &a).is_lt() {
            (a, b) = (b, a);
        }
        if (a.q - b.q).abs() <= SLOPE_REL * (a.q.abs() + b.q.abs()) {
            lines[0] = if b.p >= a.p { a } else { b };
            lines.truncate(1);
        } else {
            brk.push(cross(&a, &b));
            (lines[0], lines[1]) = (a, b);
        }
        return;
    }
    lines.sort_unstable_by(envelope_order);
    // Stack pass: the envelope so far is `lines[..h]`, `h <= k`, so
    // writing `lines[h]` never overwrites a line still to be read.
    let mut h = 1;
    for k in 1..n {
        let l = lines[k];
        let last = lines[h - 1];
        if (last.q - l.q).abs() <= SLOPE_REL * (last.q.abs() + l.q.abs()) {
            if l.p >= last.p {
                continue; // parallel and not lower: never on the envelope
            }
            h -= 1;
            brk.pop();
        }
        while h >= 2 {
            let x_prev = brk[h - 2];
            let x_new = cross(&lines[h - 2], &l);
            if x_new <= x_prev {
                h -= 1;
                brk.pop();
            } else {
                break;
            }
        }
        if h >= 1 {
            brk.push(cross(&lines[h - 1], &l));
        }
        lines[h] = l;
        h += 1;
    }
    lines.truncate(h);
}

/// Drop the lines that cannot be on the lower envelope over `[x0, x1]`: a
/// line no lower than the lowest line at x0 at both ends (or than the lowest
/// at x1) stays above it on the whole interval (both are linear). O(m), and
/// with the speed limits folded into `[x0, x1]` it usually leaves one to
/// three lines for the sort.
pub(super) fn prune_lines(lines: &mut Vec<Line>, vals: &mut Vec<[f64; 2]>, x0: f64, x1: f64) {
    if lines.len() <= 1 {
        return;
    }
    vals.clear();
    vals.extend(lines.iter().map(|l| [l.at(x0), l.at(x1)]));
    let (mut k0, mut k1) = (0, 0);
    for (k, v) in vals.iter().enumerate().skip(1) {
        let (a, b) = (vals[k0], vals[k1]);
        if v[0] < a[0] || (v[0] == a[0] && v[1] < a[1]) {
            k0 = k;
        }
        if v[1] < b[1] || (v[1] == b[1] && v[0] < b[0]) {
            k1 = k;
        }
    }
    let (a, b) = (vals[k0], vals[k1]);
    let mut w = 0;
    for k in 0..lines.len() {
        let v = vals[k];
        let dominated = (v[0] >= a[0] && v[1] >= a[1]) || (v[0] >= b[0] && v[1] >= b[1]);
        if k == k0 || k == k1 || !dominated {
            lines[w] = lines[k];
            w += 1;
        }
    }
    lines.truncate(w);
}

/// Keep only the part of an envelope over `[x0, x1]`: the lines from the
/// first whose segment ends after x0 to the last whose segment starts before
/// x1 (shifted down by hand: the chains are short, and a `drain` calls
/// `memmove`).
#[inline(always)]
fn clip_envelope(hull: &mut Vec<Line>, brk: &mut Vec<f64>, x0: f64, x1: f64) {
    match brk[..] {
        [] => return,
        // Two lines (the common chain but one): the steps below written out.
        [b] => {
            if b <= x0 {
                hull[0] = hull[1];
            } else if b < x1 {
                return;
            }
            hull.truncate(1);
            brk.clear();
            return;
        }
        _ => {}
    }
    let first = brk.iter().take_while(|&&b| b <= x0).count();
    let keep = brk[first..].iter().take_while(|&&b| b < x1).count();
    if first > 0 {
        for k in 0..keep {
            hull[k] = hull[first + k];
            brk[k] = brk[first + k];
        }
        hull[keep] = hull[first + keep];
    }
    hull.truncate(keep + 1);
    brk.truncate(keep);
}

/// Piecewise-linear envelope evaluation: the segment index active just
/// right of x (`right = true`) or just left of x.
#[inline]
fn seg(brk: &[f64], x: f64, right: bool) -> usize {
    if right {
        brk.iter().take_while(|&&b| b <= x).count()
    } else {
        brk.iter().take_while(|&&b| b < x).count()
    }
}

/// `(k, (alpha, beta, gamma, lo, hi))` of every row, over zipped slices (no
/// bounds checks in the row loops).
#[inline]
fn point_rows<'r>(rows: &Rows<'r>) -> impl Iterator<Item = (usize, (f64, f64, f64, f64, f64))> + 'r {
    let it = rows.alpha.iter().zip(rows.beta).zip(rows.gamma).zip(rows.lo).zip(rows.hi);
    it.map(|((((&a, &b), &c), &lo), &hi)| (a, b, c, lo, hi)).enumerate()
}

/// The folded x bounds and the two envelopes of one point.
pub(super) struct Prepared {
    pub(super) xlo: f64,
    pub(super) xlo_tag: EdgeTag,
    pub(super) xhi: f64,
    pub(super) xhi_tag: EdgeTag,
}

impl Prepared {
    /// The maximum velocity curve squared (eq. 14) for a polygon whose top
    /// is at `xb`: `+inf` where that top is the drawing box, not a limit.
    pub(super) fn mvc(&self, xb: f64) -> f64 {
        if xb >= self.xhi && self.xhi_tag == EdgeTag::Clip {
            f64::INFINITY
        } else {
            xb
        }
    }
}

/// Scratch space for building polygons; reuse one across all grid points so
/// that the hot loop does not allocate.
#[derive(Clone, Debug)]
pub struct PolygonBuilder {
    /// The lines bounding u from above, then (`envelopes`) their lower
    /// envelope over `[x_lo, x_hi]`: the concave chain `min U`.
    pub(super) up: Vec<Line>,
    /// The same for the lower bounds, stored negated: `-max L = min(-L)`.
    pub(super) low: Vec<Line>,
    /// Breakpoints of the chains: `brk_u[k]` is where `up[k]` hands over to
    /// `up[k+1]`.
    brk_u: Vec<f64>,
    brk_l: Vec<f64>,
    ts: Vec<f64>,
    gs: Vec<f64>,
    vals: Vec<[f64; 2]>,
    /// Row tables of the whole-set sweep (`sweep.rs`).
    pub(super) sweep: super::sweep::SweepScratch,
    /// The highest kernel whole-set sweeps may run.
    pub(super) sweep_limit: super::sweep::SweepKernel,
    /// Large sweeps may use rayon's threads.
    pub(super) parallel_sweep: bool,
    /// Row entries (points times rows) from which a sweep is split.
    pub(super) parallel_min_entries: usize,
    /// Half-width in u of the box closing a polygon that no limit bounds in u.
    pub u_box: f64,
    /// Height of the box closing a polygon that no limit bounds in x.
    pub x_box: f64,
}

impl Default for PolygonBuilder {
    fn default() -> Self {
        Self::new()
    }
}

/// Feasible x-range result.
pub(super) struct Range {
    pub(super) xa: f64,
    pub(super) xb: f64,
}

impl PolygonBuilder {
    /// A builder with the default box [`DEFAULT_BOX`].
    pub fn new() -> Self {
        Self {
            up: Vec::new(),
            low: Vec::new(),
            brk_u: Vec::new(),
            brk_l: Vec::new(),
            ts: Vec::new(),
            gs: Vec::new(),
            vals: Vec::new(),
            sweep: Default::default(),
            sweep_limit: super::sweep::SweepKernel::Avx512,
            parallel_sweep: true,
            parallel_min_entries: super::sweep::PARALLEL_MIN_ENTRIES,
            u_box: DEFAULT_BOX,
            x_box: DEFAULT_BOX,
        }
    }

    /// Fold x-only rows into `[x_lo, x_hi]`, split the others into bounding
    /// lines, build both envelopes over `[x_lo, x_hi]`.
    fn prepare(&mut self, rows: &Rows<'_>) -> Result<Prepared, PolygonError> {
        self.up.clear();
        self.low.clear();
        let mut xlo = 0.0;
        let mut xlo_tag = EdgeTag::XMin;
        let mut xhi = f64::INFINITY;
        let mut xhi_tag = EdgeTag::Clip;
        // Pass 1: x-only rows fold into [x_lo, x_hi] (eq. 13 right, eq. 14).
        for (k, (a, b, c, lo, hi)) in point_rows(rows) {
            // a, b, c all finite exactly when this sum of zeros is 0 (an
            // infinite or NaN term makes it NaN): one test instead of three.
            if !(a * 0.0 + b * 0.0 + c * 0.0 == 0.0) | lo.is_nan() | hi.is_nan() {
                return Err(PolygonError::NotFinite { row: k });
            }
            if !(a == 0.0 || a.abs() <= X_ONLY_REL * b.abs()) {
                continue;
            }
            let upper = EdgeTag::Row { row: k, side: Side::Upper };
            let lower = EdgeTag::Row { row: k, side: Side::Lower };
            if b == 0.0 {
                let slack = EMPTY_REL * (1.0 + c.abs());
                if c > hi + slack {
                    return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![upper] }));
                }
                if c < lo - slack {
                    return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![lower] }));
                }
                continue;
            }
            // One reciprocal, as the whole-set sweep computes it (`sweep.rs`).
            let inv = 1.0 / b;
            let (top, top_tag, bot, bot_tag) = if b > 0.0 {
                ((hi - c) * inv, upper, (lo - c) * inv, lower)
            } else {
                ((lo - c) * inv, lower, (hi - c) * inv, upper)
            };
            // x <= -inf (hi = -inf, or lo = +inf with beta < 0) or
            // x >= +inf: nothing satisfies this row, as a line's bound on
            // the wrong side (also where a huge bound overflows). Without
            // this, x_lo = x_hi = +inf passed for a polygon at infinity.
            if top == f64::NEG_INFINITY {
                return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![top_tag] }));
            }
            if bot == f64::INFINITY {
                return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![bot_tag] }));
            }
            if top < xhi {
                xhi = top;
                xhi_tag = top_tag;
            }
            if bot > xlo {
                xlo = bot;
                xlo_tag = bot_tag;
            }
        }
        if xlo > xhi {
            if xlo - xhi <= EMPTY_REL * (1.0 + xhi.abs()) {
                xhi = xlo;
            } else {
                return Err(PolygonError::Empty(EmptyPolygon { x: xhi.max(0.0), clash: vec![xlo_tag, xhi_tag] }));
            }
        }
        // Pass 2: the other rows bound u by lines (eq. 15).
        for (k, (a, b, c, lo, hi)) in point_rows(rows) {
            if a == 0.0 || a.abs() <= X_ONLY_REL * b.abs() {
                continue;
            }
            let upper = EdgeTag::Row { row: k, side: Side::Upper };
            let lower = EdgeTag::Row { row: k, side: Side::Lower };
            // u = (bound - gamma - beta x) / alpha. `+ 0.0` turns -0 into +0,
            // so that sorting by slope groups all parallel lines together.
            let inv = 1.0 / a;
            let q = -b * inv + 0.0;
            let pos = a > 0.0;
            let (ub, ub_tag, lb, lb_tag) = if pos { (hi, upper, lo, lower) } else { (lo, lower, hi, upper) };
            // A finite bound gives a finite p. An infinite one gives p = +inf
            // (no bound on this side) or p = -inf (hi = -inf or lo = +inf:
            // nothing satisfies this side); so does a bound so large that
            // p overflows, with the same meaning.
            let pu = (ub - c) * inv;
            if pu == f64::NEG_INFINITY {
                return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![ub_tag] }));
            }
            if pu < f64::INFINITY {
                self.up.push(Line { p: pu, q, tag: LineTag::row(k, pos) });
            }
            // Stored negated: max L = -min(-L).
            let pl = (c - lb) * inv;
            if pl == f64::NEG_INFINITY {
                return Err(PolygonError::Empty(EmptyPolygon { x: 0.0, clash: vec![lb_tag] }));
            }
            if pl < f64::INFINITY {
                self.low.push(Line { p: pl, q: -q + 0.0, tag: LineTag::row(k, !pos) });
            }
        }
        if self.up.is_empty() {
            self.up.push(Line { p: self.u_box, q: 0.0, tag: LineTag::CLIP });
        }
        if self.low.is_empty() {
            self.low.push(Line { p: self.u_box, q: 0.0, tag: LineTag::CLIP });
        }
        if xhi.is_finite() {
            prune_lines(&mut self.up, &mut self.vals, xlo, xhi);
            prune_lines(&mut self.low, &mut self.vals, xlo, xhi);
        }
        Ok(self.envelopes(Prepared { xlo, xlo_tag, xhi, xhi_tag }))
    }

    /// From the pruned lines in `up` / `low` and the folded x range: both
    /// envelopes over `[x_lo, x_hi]`, and the drawing box's top where no row
    /// bounds x.
    #[inline(always)]
    pub(super) fn envelopes(&mut self, pr: Prepared) -> Prepared {
        let Prepared { xlo, xlo_tag, mut xhi, xhi_tag } = pr;
        lower_envelope(&mut self.up, &mut self.brk_u);
        lower_envelope(&mut self.low, &mut self.brk_l);
        if !xhi.is_finite() {
            // No row bounds x from above: every vertex lies below the highest
            // breakpoint or the crossing of the two last lines; close the
            // polygon well above all of them (and at least at x_box).
            let mut top = self.x_box.max(xlo);
            for &b in self.brk_u.iter().chain(self.brk_l.iter()) {
                top = top.max(b);
            }
            let (lu, ll) = (self.up[self.up.len() - 1], self.low[self.low.len() - 1]);
            let lln = Line { p: -ll.p, q: -ll.q, tag: ll.tag };
            if (lu.q - lln.q).abs() > SLOPE_REL * (lu.q.abs() + lln.q.abs()) {
                let xc = cross(&lu, &lln);
                if xc.is_finite() {
                    top = top.max(xc);
                }
            }
            xhi = if top > self.x_box { 2.0 * top + 1.0 } else { top };
        }
        clip_envelope(&mut self.up, &mut self.brk_u, xlo, xhi);
        clip_envelope(&mut self.low, &mut self.brk_l, xlo, xhi);
        Prepared { xlo, xlo_tag, xhi, xhi_tag }
    }

    #[inline]
    fn u_up(&self, x: f64, right: bool) -> (f64, usize) {
        let k = seg(&self.brk_u, x, right);
        (self.up[k].at(x), k)
    }

    #[inline]
    fn u_low(&self, x: f64, right: bool) -> (f64, usize) {
        let k = seg(&self.brk_l, x, right);
        (-self.low[k].at(x), k)
    }

    /// `range` where each envelope is one line over `[x_lo, x_hi]` (the
    /// common case): the same steps and operations on the two breakpoints
    /// `x_lo`, `x_hi`, without the merge.
    #[inline(always)]
    fn range_two_lines(&self, pr: &Prepared) -> Result<Range, PolygonError> {
        let (a, b) = (self.up[0], self.low[0]);
        let g = |x: f64| a.at(x) - -b.at(x);
        let ts = [pr.xlo, pr.xhi];
        let len = if pr.xhi > pr.xlo { 2 } else { 1 };
        let (mut best, mut gbest) = (0, f64::NEG_INFINITY);
        for (k, &t) in ts[..len].iter().enumerate() {
            let gt = g(t);
            if gt > gbest {
                gbest = gt;
                best = k;
            }
        }
        let xs = ts[best];
        let scale = 1.0 + a.at(xs).abs() + (-b.at(xs)).abs();
        if gbest < -EMPTY_REL * scale || gbest.is_nan() {
            return Err(PolygonError::Empty(self.clash_at(pr, xs)));
        }
        if gbest < 0.0 {
            return Ok(Range { xa: xs, xb: xs });
        }
        let bl = Line { p: -b.p, q: -b.q, tag: b.tag };
        let crossing = |fallback: f64| if a.q != bl.q { cross(&a, &bl) } else { fallback };
        let mut xa = ts[0];
        if best == 1 && g(xa) < 0.0 && g(ts[1]) >= 0.0 {
            let x = crossing(ts[1]);
            xa = if x.is_finite() { x.clamp(ts[0], ts[1]) } else { ts[1] };
        }
        let mut xb = ts[len - 1];
        if len == 2 && best == 0 && g(xb) < 0.0 && g(ts[0]) >= 0.0 {
            let x = crossing(ts[0]);
            xb = if x.is_finite() { x.clamp(ts[0], ts[1]) } else { ts[0] };
        }
        Ok(Range { xa, xb: xb.max(xa) })
    }

    /// The x-interval where `min U >= max L` (concave difference).
    #[inline(always)]
    pub(super) fn range(&mut self, pr: &Prepared) -> Result<Range, PolygonError> {
        if self.brk_u.is_empty() && self.brk_l.is_empty() {
            return self.range_two_lines(pr);
        }
        // Merged breakpoints t_0 = xlo < ... < t_K = xhi, at most both
        // chains' and the two ends: written into scratch that only ever
        // grows, by index (no push per breakpoint).
        let (bu, bl) = (&self.brk_u[..], &self.brk_l[..]);
        let cap = 2 + bu.len() + bl.len();
        if self.ts.len() < cap {
            self.ts.resize(cap, 0.0);
            self.gs.resize(cap, 0.0);
        }
        let (ts, gs) = (&mut self.ts[..cap], &mut self.gs[..cap]);
        ts[0] = pr.xlo;
        let mut n = 1;
        let (mut i, mut j) = (0, 0);
        while i < bu.len() || j < bl.len() {
            let t = if j >= bl.len() || (i < bu.len() && bu[i] <= bl[j]) {
                i += 1;
                bu[i - 1]
            } else {
                j += 1;
                bl[j - 1]
            };
            if t > ts[n - 1] && t < pr.xhi {
                ts[n] = t;
                n += 1;
            }
        }
        if pr.xhi > pr.xlo {
            ts[n] = pr.xhi;
            n += 1;
        }
        let (ts, gs) = (&ts[..n], &mut gs[..n]);
        // g = min U - max L at every breakpoint, the segments active right of
        // it followed along, and the argmax of the concave g over them. The
        // t strictly ascend and every breakpoint before `iu` is at or left
        // of an earlier t, so of this one: `iu` is `seg(bu, t, true)` however
        // the chain's breakpoints lie (rounding may unsort them), and the
        // bounds kept at the argmax are those `u_up` / `u_low` give there.
        let (hu, hl) = (&self.up[..], &self.low[..]);
        let (mut iu, mut il) = (0, 0);
        let (mut best, mut gbest, mut at_best) = (0, f64::NEG_INFINITY, (0.0, 0.0));
        for (k, (&t, g)) in ts.iter().zip(gs.iter_mut()).enumerate() {
            while iu < bu.len() && bu[iu] <= t {
                iu += 1;
            }
            while il < bl.len() && bl[il] <= t {
                il += 1;
            }
            let (uu, ul) = (hu[iu].at(t), -hl[il].at(t));
            *g = uu - ul;
            let better = *g > gbest;
            if better || k == 0 {
                at_best = (uu, ul);
            }
            if better {
                gbest = *g;
                best = k;
            }
        }
        let (ts, gs) = (&self.ts[..n], &self.gs[..n]);
        let xs = ts[best];
        let scale = 1.0 + at_best.0.abs() + at_best.1.abs();
        if gbest < -EMPTY_REL * scale || gbest.is_nan() {
            return Err(PolygonError::Empty(self.clash_at(pr, xs)));
        }
        if gbest < 0.0 {
            return Ok(Range { xa: xs, xb: xs });
        }
        // Lower end: first breakpoint interval where g turns non-negative.
        let mut xa = ts[0];
        if gs[0] < 0.0 {
            for k in 0..best {
                let (t0, t1) = (ts[k], ts[k + 1]);
                if gs[k + 1] >= 0.0 {
                    let mid = 0.5 * (t0 + t1);
                    let a = self.up[seg(bu, mid, true)];
                    let b = self.low[seg(bl, mid, true)];
                    let bl = Line { p: -b.p, q: -b.q, tag: b.tag };
                    let x = if a.q != bl.q { cross(&a, &bl) } else { t1 };
                    xa = if x.is_finite() { x.clamp(t0, t1) } else { t1 };
                    break;
                }
            }
        }
        let last = n - 1;
        let mut xb = ts[last];
        if gs[last] < 0.0 {
            for k in (best..last).rev() {
                let (t0, t1) = (ts[k], ts[k + 1]);
                if gs[k] >= 0.0 {
                    let mid = 0.5 * (t0 + t1);
                    let a = self.up[seg(bu, mid, true)];
                    let b = self.low[seg(bl, mid, true)];
                    let bl = Line { p: -b.p, q: -b.q, tag: b.tag };
                    let x = if a.q != bl.q { cross(&a, &bl) } else { t0 };
                    xb = if x.is_finite() { x.clamp(t0, t1) } else { t0 };
                    break;
                }
            }
        }
        Ok(Range { xa, xb: xb.max(xa) })
    }

    fn clash_at(&self, pr: &Prepared, x: f64) -> EmptyPolygon {
        let mut clash = Vec::with_capacity(6);
        let mut add = |t: EdgeTag| {
            if !clash.contains(&t) {
                clash.push(t);
            }
        };
        for right in [false, true] {
            add(self.up[self.u_up(x, right).1].tag.edge());
            add(self.low[self.u_low(x, right).1].tag.edge());
        }
        if x <= pr.xlo {
            add(pr.xlo_tag);
        }
        if x >= pr.xhi {
            add(pr.xhi_tag);
        }
        EmptyPolygon { x, clash }
    }

    /// The polygon of `rows` (§3.1, eqs. 13-15) into `out` (its vectors are
    /// reused). Returns the polygon's largest x, the maximum velocity curve
    /// squared (eq. 14), `+inf` when no limit bounds x.
    pub fn build(&mut self, rows: &Rows<'_>, out: &mut Polygon) -> Result<f64, PolygonError> {
        out.vertices.clear();
        out.edges.clear();
        out.unbounded = false;
        let pr = self.prepare(rows)?;
        let r = self.range(&pr)?;
        Ok(self.assemble(&pr, r, out))
    }

    /// The polygon's vertices and edges from the envelopes and its x range
    /// into `out` (cleared here, its vectors reused); returns the MVC as `build` does.
    #[inline(always)]
    pub(super) fn assemble(&self, pr: &Prepared, r: Range, out: &mut Polygon) -> f64 {
        let Range { xa, xb } = r;
        // At most two vertices at each end and one per breakpoint: written
        // into reserved space, the length set once (a push per vertex
        // stores and reloads the length and tests the capacity each time).
        let cap = 4 + self.brk_u.len() + self.brk_l.len();
        out.vertices.clear();
        out.edges.clear();
        out.vertices.reserve(cap);
        out.edges.reserve(cap);
        let (vs, es) = (&mut out.vertices.spare_capacity_mut()[..cap], &mut out.edges.spare_capacity_mut()[..cap]);
        let (mut n, mut last, mut clip) = (0, [f64::NAN; 2], false);
        // Each vertex with its outgoing edge, counter-clockwise; of a run of
        // equal vertices the first is kept with the last one's edge.
        let mut put = |p: [f64; 2], t: EdgeTag| {
            clip |= matches!(t, EdgeTag::Clip);
            if n > 0 && same(last, p) {
                es[n - 1].write(t);
            } else {
                vs[n].write(p);
                es[n].write(t);
                last = p;
                n += 1;
            }
        };
        // Bottom.
        let (ul, _) = self.u_low(xa, true);
        let (uu, ku) = self.u_up(xa, true);
        if xa <= pr.xlo && uu > ul {
            put([ul, xa], pr.xlo_tag);
            put([uu, xa], self.up[ku].tag.edge());
        } else {
            put([0.5 * (ul + uu), xa], self.up[ku].tag.edge());
        }
        // Right chain, upwards.
        for k in ku..self.brk_u.len() {
            let b = self.brk_u[k];
            if b >= xb {
                break;
            }
            if b > xa {
                put([self.up[k + 1].at(b), b], self.up[k + 1].tag.edge());
            }
        }
        // Top.
        let (ul, kl) = self.u_low(xb, false);
        let (uu, _) = self.u_up(xb, false);
        if xb >= pr.xhi && uu > ul {
            put([uu, xb], pr.xhi_tag);
            put([ul, xb], self.low[kl].tag.edge());
        } else {
            put([0.5 * (ul + uu), xb], self.low[kl].tag.edge());
        }
        // Left chain, downwards.
        for k in (0..kl).rev() {
            let b = self.brk_l[k];
            if b <= xa {
                break;
            }
            if b < xb {
                put([-self.low[k].at(b), b], self.low[k].tag.edge());
            }
        }
        // SAFETY: both were empty, and `put` wrote their entries 0..n (in
        // order, each before `n` passed it) within the reserved capacity.
        unsafe {
            out.vertices.set_len(n);
            out.edges.set_len(n);
        }
        let (v, e) = (&mut out.vertices, &mut out.edges);
        // The last vertices may equal the first (the cycle closes there).
        while v.len() > 1 && same(v[v.len() - 1], v[0]) {
            v.pop();
            e.pop();
        }
        // (An edge dropped above may have been the only one on the box.)
        out.unbounded = clip && e.iter().any(|e| matches!(e, EdgeTag::Clip));
        pr.mvc(xb)
    }

    /// The largest admissible x at this point (eq. 14, the maximum velocity
    /// curve squared), `+inf` when no limit bounds x.
    pub fn max_x(&mut self, rows: &Rows<'_>) -> Result<f64, PolygonError> {
        let pr = self.prepare(rows)?;
        let r = self.range(&pr)?;
        Ok(pr.mvc(r.xb))
    }
}

/// Two vertices within [`VERTEX_MERGE_REL`] of each other in both
/// coordinates.
fn same(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() <= VERTEX_MERGE_REL * (1.0 + a[0].abs())
        && (a[1] - b[1]).abs() <= VERTEX_MERGE_REL * (1.0 + a[1].abs())
}

/// The admissible `u` at a given `x` and which row sides bound it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UInterval {
    /// Smallest admissible u (`-inf` if none bounds it).
    pub lo: f64,
    /// Largest admissible u (`+inf` if none bounds it).
    pub hi: f64,
    /// Who sets `lo` (`None` when unbounded).
    pub lo_by: Option<EdgeTag>,
    /// Who sets `hi` (`None` when unbounded).
    pub hi_by: Option<EdgeTag>,
}

impl UInterval {
    /// True when some u is admissible (`lo <= hi`).
    pub fn is_feasible(&self) -> bool {
        self.lo <= self.hi
    }
}

/// `[u_min(x), u_max(x)]` at point rows `rows` (the horizontal cut of the
/// polygon at x, eq. 15 evaluated at x), O(m), no allocation. Where x itself
/// is inadmissible (x < 0 or an x-only row violated), the interval is
/// `lo = +inf, hi = -inf` and both `*_by` name the offending side. A row whose
/// two sides cross (lo > hi) gives an empty interval naming both.
pub fn u_interval(rows: &Rows<'_>, x: f64) -> UInterval {
    let bad = |t: EdgeTag| UInterval { lo: f64::INFINITY, hi: f64::NEG_INFINITY, lo_by: Some(t), hi_by: Some(t) };
    if x < 0.0 {
        return bad(EdgeTag::XMin);
    }
    let mut r = UInterval { lo: f64::NEG_INFINITY, hi: f64::INFINITY, lo_by: None, hi_by: None };
    for (k, (a, b, c, lo, hi)) in point_rows(rows) {
        let upper = EdgeTag::Row { row: k, side: Side::Upper };
        let lower = EdgeTag::Row { row: k, side: Side::Lower };
        let rest = b * x + c;
        if a == 0.0 || a.abs() <= X_ONLY_REL * b.abs() {
            let slack = EMPTY_REL * (1.0 + rest.abs());
            if rest > hi + slack {
                return bad(upper);
            }
            if rest < lo - slack {
                return bad(lower);
            }
            continue;
        }
        let (ub, ub_tag, lb, lb_tag) = if a > 0.0 { (hi, upper, lo, lower) } else { (lo, lower, hi, upper) };
        let u_hi = (ub - rest) / a;
        let u_lo = (lb - rest) / a;
        if u_hi < r.hi {
            r.hi = u_hi;
            r.hi_by = Some(ub_tag);
        }
        if u_lo > r.lo {
            r.lo = u_lo;
            r.lo_by = Some(lb_tag);
        }
    }
    r
}
