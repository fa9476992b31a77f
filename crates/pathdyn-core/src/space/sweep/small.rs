//! The blocked kernels' finish for small chains: a block's points at once
//! (eight on AVX-512, four on AVX2), one per lane, written once over the
//! lanes of `lanes.rs`, for the points whose pruned chains hold one or two
//! lines each
//! (78 % of the synthetic benchmark's points, 57 % of the Panda path's: the
//! speed limits fold x into a short range, over which few lines bound u).
//!
//! The scalar finish (`finish` in `sweep.rs`) runs the row-by-row builder's
//! envelope (`lower_envelope`, `clip_envelope`), range (`range`,
//! `range_two_lines`) and vertex code (`assemble`) on each point. On chains
//! this short those are a dozen data-dependent branches per point, which
//! the CPU mispredicts as often as the shapes change from point to point.
//! Here every branch becomes a lane mask, and the steps are written out for
//! chains of one or two lines:
//!
//! - the envelope of two lines (eq. 15's bounds, their lower envelope): the
//!   envelope order (slope descending, then intercept, by `total_cmp`), the
//!   parallel test against `SLOPE_REL`, the breakpoint, and the clip to
//!   `[x_lo, x_hi]`;
//! - the x range of the polygon (`min U - max L >= 0`, eq. 14): the merged
//!   breakpoints padded to four (a missing one repeats `x_hi`, which leaves
//!   every choice of the scalar walk the same: the first strict maximum of
//!   `g`, and the intervals searched for its zeros), `g` at each, and the
//!   crossings at both ends;
//! - the vertices: the six candidates `assemble` can put (two at the
//!   bottom, one on each chain, two at the top), and the run of merges
//!   `same` makes, tracked in order.
//!
//! Every value is computed by the same IEEE operations as the scalar code,
//! in the same order (no fused multiply-add), so a lane finished here gives
//! the scalar finish's bits; the sweep tests compare both against the
//! row-by-row builder bit for bit. A lane whose polygon is degenerate
//! (`x_hi = x_lo`, a range of one point, an empty polygon), whose x range
//! is unbounded, or whose cycle would close over two vertices (`same` is
//! not transitive) is left to the scalar finish, which also names an empty
//! polygon's clash.

use super::lanes::{Avx2, Avx512, Lanes, GE, GT, LE, LT, NEQ};
use super::Block;
use crate::space::polygon::{SLOPE_REL, VERTEX_MERGE_REL};

/// Vertex candidates of one polygon (`assemble`): bottom-left, bottom-right,
/// the upper chain's breakpoint, top-right, top-left, the lower chain's
/// breakpoint.
pub(in crate::space) const SLOTS: usize = 6;

/// What the small finish gives, per lane (`L`: the kernel's lanes).
pub(in crate::space) struct Small<const L: usize> {
    /// Lanes finished here; the others take the scalar finish.
    pub(in crate::space) done: u8,
    /// The polygon's largest x (the MVC squared, eq. 14).
    pub(in crate::space) xb: [f64; L],
    /// Candidate vertices `[u, x]` by slot, then lane (`VERTS` only).
    pub(in crate::space) u: [[f64; L]; SLOTS],
    pub(in crate::space) x: [[f64; L]; SLOTS],
    /// The edge leaving each candidate, as a word: `LineTag`'s (`2 row`
    /// for a row's upper side, `2 row + 1` for its lower) or [`XMIN`]. For
    /// a candidate followed by a run of merges, the last one's edge.
    pub(in crate::space) word: [[i64; L]; SLOTS],
    /// Where each candidate goes in the polygon: its vertex index if it is
    /// one, else the last entry (written over, or past the end).
    pub(in crate::space) at: [[i64; L]; SLOTS],
    /// The polygon's number of vertices.
    pub(in crate::space) n: [i64; L],
    /// Lanes where equal candidates merged, and where the last vertex
    /// closed the cycle onto the first (for the tests).
    pub(in crate::space) merged: u8,
    pub(in crate::space) closed: u8,
    /// `l * m` in lane `l`: where each lane's point starts in the set.
    lane_m: [i64; L],
    /// Rows per point.
    m: usize,
}

/// The word of the x = 0 axis's edge ([`Small::word`]).
pub(in crate::space) const XMIN: i64 = -1;

impl<const L: usize> Small<L> {
    /// Scratch for the blocks of a set of `m` rows.
    pub(in crate::space) fn new(m: usize) -> Small<L> {
        Small {
            done: 0,
            xb: [0.0; L],
            u: [[0.0; L]; SLOTS],
            x: [[0.0; L]; SLOTS],
            word: [[0; L]; SLOTS],
            at: [[0; L]; SLOTS],
            n: [0; L],
            merged: 0,
            closed: 0,
            lane_m: std::array::from_fn(|l| (l * m) as i64),
            m,
        }
    }
}

/// The line tables a block wrote (`k * L + lane`).
pub(in crate::space) struct Lines<'t> {
    pub(in crate::space) pu: &'t [f64],
    pub(in crate::space) qu: &'t [f64],
    pub(in crate::space) pl: &'t [f64],
    pub(in crate::space) ql: &'t [f64],
}

/// One chain after its envelope and clip: the first line, the second where
/// two remain (`two`), the breakpoint between them, and which of the
/// chain's kept lines (row order) each is (`*_second`).
struct Chain<S: Lanes<L>, const L: usize> {
    p0: S::F,
    q0: S::F,
    first_second: S::M,
    p1: S::F,
    q1: S::F,
    second_second: S::M,
    brk: S::F,
    two: S::M,
}

impl<S: Lanes<L>, const L: usize> Chain<S, L> {
    /// The segment active right of `x` (`seg(brk, x, true)`): the second
    /// line where the breakpoint is at or left of `x`.
    #[inline(always)]
    unsafe fn right_of(&self, x: S::F) -> S::M {
        self.two & S::cmp::<LE>(self.brk, x)
    }

    /// The segment active left of `x` (`seg(brk, x, false)`).
    #[inline(always)]
    unsafe fn left_of(&self, x: S::F) -> S::M {
        self.two & S::cmp::<LT>(self.brk, x)
    }

    /// `Line::at(x)` of the segment `second` names: `p + q x`.
    #[inline(always)]
    unsafe fn at(&self, second: S::M, x: S::F) -> S::F {
        let (p, q, _) = self.line(second);
        S::add(p, S::mul(q, x))
    }

    /// The line of the segment `second` names, and which kept line it is.
    #[inline(always)]
    unsafe fn line(&self, second: S::M) -> (S::F, S::F, S::M) {
        let p = S::blend(second, self.p0, self.p1);
        let q = S::blend(second, self.q0, self.q1);
        (p, q, (second & self.second_second) | (!second & self.first_second))
    }
}

/// `lower_envelope` and `clip_envelope` on one chain: lines `a1`, `a2` in
/// row order (`a2` where `two`).
#[inline(always)]
unsafe fn chain<S: Lanes<L>, const L: usize>(
    two: S::M,
    a1: (S::F, S::F),
    a2: (S::F, S::F),
    x0: S::F,
    x1: S::F,
) -> Chain<S, L> {
    let (kq1, kq2) = (S::key(a1.1), S::key(a2.1));
    let (kp1, kp2) = (S::key(a1.0), S::key(a2.0));
    // `envelope_order(a2, a1)` is less: a2's slope greater, or equal and its
    // intercept lower (the tags never decide: a1's row is the lower).
    let swap = two & (S::gt_i(kq2, kq1) | (S::eq_i(kq1, kq2) & S::gt_i(kp1, kp2)));
    let (ap, aq) = (S::blend(swap, a1.0, a2.0), S::blend(swap, a1.1, a2.1));
    let (bp, bq) = (S::blend(swap, a2.0, a1.0), S::blend(swap, a2.1, a1.1));
    let dq = S::sub(aq, bq);
    let tol = S::mul(S::splat(SLOPE_REL), S::add(S::abs(aq), S::abs(bq)));
    let par = two & S::cmp::<LE>(S::abs(dq), tol);
    // `cross(a, b)`.
    let brk = S::div(S::sub(bp, ap), dq);
    let crossing = two & !par;
    let left = crossing & S::cmp::<LE>(brk, x0);
    let inside = crossing & !left & S::cmp::<LT>(brk, x1);
    // The one line left: `b` of parallel lines when it is lower, `b` of
    // crossing lines when the breakpoint is left of x0, `a` otherwise.
    let take_b = (par & !S::cmp::<GE>(bp, ap)) | left;
    Chain {
        p0: S::blend(take_b, ap, bp),
        q0: S::blend(take_b, aq, bq),
        first_second: swap ^ take_b,
        p1: bp,
        q1: bq,
        second_second: two & !swap,
        brk,
        two: inside,
    }
}

/// Rust's `f64::clamp` (`x < lo` gives lo, then `x > hi` gives hi).
#[inline(always)]
unsafe fn clamp<S: Lanes<L>, const L: usize>(x: S::F, lo: S::F, hi: S::F) -> S::F {
    let x = S::blend(S::cmp::<LT>(x, lo), x, lo);
    S::blend(S::cmp::<GT>(x, hi), x, hi)
}

/// Where `min U = max L` between `t0` and `t1` (`range`'s crossing): the
/// segments active at the interval's middle, their crossing, clamped into
/// the interval; `fallback` where the lines are parallel or the crossing
/// is not finite.
#[inline(always)]
unsafe fn zero_of_g<S: Lanes<L>, const L: usize>(
    up: &Chain<S, L>,
    low: &Chain<S, L>,
    t0: S::F,
    t1: S::F,
    fallback: S::F,
) -> S::F {
    let mid = S::mul(S::splat(0.5), S::add(t0, t1));
    let (ap, aq, _) = up.line(up.right_of(mid));
    let (bp, bq, _) = low.line(low.right_of(mid));
    let (blp, blq) = (S::neg(bp), S::neg(bq));
    let differ = S::cmp::<NEQ>(aq, blq);
    let x = S::mask_div(fallback, differ, S::sub(blp, ap), S::sub(aq, blq));
    let finite = S::cmp::<LT>(S::abs(x), S::splat(f64::INFINITY));
    S::blend(finite, fallback, clamp::<S, L>(x, t0, t1))
}

/// Two vertices within `VERTEX_MERGE_REL` (`same`).
#[inline(always)]
unsafe fn same<S: Lanes<L>, const L: usize>(au: S::F, ax: S::F, bu: S::F, bx: S::F) -> S::M {
    let one = S::splat(1.0);
    let rel = S::splat(VERTEX_MERGE_REL);
    let near_u = S::cmp::<LE>(S::abs(S::sub(au, bu)), S::mul(rel, S::add(one, S::abs(au))));
    near_u & S::cmp::<LE>(S::abs(S::sub(ax, bx)), S::mul(rel, S::add(one, S::abs(ax))))
}

/// The small finish of an AVX-512 block's lanes ([`finish`]; `verts`:
/// its `VERTS`).
///
/// # Safety
/// The CPU must have AVX-512F and CD; as [`finish`] otherwise.
#[target_feature(enable = "avx512f,avx512cd")]
pub(in crate::space) unsafe fn small_avx512(
    blk: &Block<8>,
    lines: &Lines<'_>,
    set: (&[f64], &[f64]),
    i0: usize,
    lanes: usize,
    verts: bool,
    out: &mut Small<8>,
) {
    if verts {
        finish::<Avx512, 8, true>(blk, lines, set, i0, lanes, out)
    } else {
        finish::<Avx512, 8, false>(blk, lines, set, i0, lanes, out)
    }
}

/// The small finish of an AVX2 block's lanes ([`finish`]; `verts`: its
/// `VERTS`).
///
/// # Safety
/// The CPU must have AVX2; as [`finish`] otherwise.
#[target_feature(enable = "avx2")]
pub(in crate::space) unsafe fn small_avx2(
    blk: &Block<4>,
    lines: &Lines<'_>,
    set: (&[f64], &[f64]),
    i0: usize,
    lanes: usize,
    verts: bool,
    out: &mut Small<4>,
) {
    if verts {
        finish::<Avx2, 4, true>(blk, lines, set, i0, lanes, out)
    } else {
        finish::<Avx2, 4, false>(blk, lines, set, i0, lanes, out)
    }
}

/// The small finish of a block's lanes (see the module's doc); `VERTS`: the
/// vertex candidates too, else only the MVC.
///
/// # Safety
/// Inlined only into an entry point that enables `S`'s instruction set;
/// `lines` are the tables `blk` was computed with (`L m` entries each, `m`
/// rows), for points `i0 .. i0 + lanes` of the set whose `alpha` and `beta`
/// are given; `out` was made for `m` rows.
#[inline(always)]
unsafe fn finish<S: Lanes<L>, const L: usize, const VERTS: bool>(
    blk: &Block<L>,
    lines: &Lines<'_>,
    set: (&[f64], &[f64]),
    i0: usize,
    lanes: usize,
    out: &mut Small<L>,
) {
    let zero = S::splat(0.0);
    let live = S::first(lanes);
    let slow = S::from_bits(blk.slow);
    let xb = S::load(&blk.xb);
    let x1 = S::load(&blk.xhi);
    // `finish`'s x_lo: the folded lower bound where positive, else 0.
    let x0 = S::blend(S::cmp::<GT>(xb, zero), zero, xb);
    let mut ok = live & !slow & S::cmp::<GT>(x1, x0);
    ok = ok & S::cmp::<LT>(x1, S::splat(f64::INFINITY));
    // Each chain's kept rows: one or two, and their rows.
    let (short_u, two_u, ku1, ku2) = S::two_rows(&blk.up);
    let (short_l, two_l, kl1, kl2) = S::two_rows(&blk.low);
    let ok = ok & short_u & short_l;
    out.done = 0;
    if !S::any(ok) {
        return;
    }
    let (two_u, two_l) = (two_u & ok, two_l & ok);
    let a1 = (S::gather_table(ok, ku1, lines.pu), S::gather_table(ok, ku1, lines.qu));
    let a2 = (S::gather_table(two_u, ku2, lines.pu), S::gather_table(two_u, ku2, lines.qu));
    let up = chain::<S, L>(two_u, a1, a2, x0, x1);
    let b1 = (S::gather_table(ok, kl1, lines.pl), S::gather_table(ok, kl1, lines.ql));
    let b2 = (S::gather_table(two_l, kl2, lines.pl), S::gather_table(two_l, kl2, lines.ql));
    let low = chain::<S, L>(two_l, b1, b2, x0, x1);

    // `range`: breakpoints t0 = x_lo < t1 <= t2 <= t3 = x_hi, a missing one
    // (a chain of one line, or both breakpoints at the same x) repeating x_hi.
    let (vu, vl) = (up.two, low.two);
    let u_first = vu & (!vl | S::cmp::<LE>(up.brk, low.brk));
    let first = S::blend(u_first, S::blend(vl, x1, low.brk), up.brk);
    let other = S::blend(u_first, up.brk, low.brk);
    let has_other = vu & vl & S::cmp::<GT>(other, first);
    let ts = [x0, first, S::blend(has_other, x1, other), x1];
    let mut gs = [zero; 4];
    let (mut gbest, mut best) = (S::splat(f64::NEG_INFINITY), S::splat_i(0));
    for k in 0..4 {
        let t = ts[k];
        let g = S::sub(up.at(up.right_of(t), t), S::neg(low.at(low.right_of(t), t)));
        let better = S::cmp::<GT>(g, gbest);
        gbest = S::blend(better, gbest, g);
        best = S::blend_i(better, best, S::splat_i(k as i64));
        gs[k] = g;
    }
    // Lanes whose range is more than one point; the empty and the
    // one-point ranges go to the scalar finish.
    let ok = ok & S::cmp::<GE>(gbest, zero);
    // Macros, not closures: a closure here would not inherit the entry
    // point's target features, and its intrinsics would become calls.
    macro_rules! nonneg {
        ($k:expr) => {
            S::cmp::<GE>(gs[$k], zero)
        };
    }
    macro_rules! best_gt {
        ($k:expr) => {
            S::gt_i(best, S::splat_i($k))
        };
    }
    // Lower end: the first interval left of the best point where g turns
    // non-negative, where g(t0) < 0.
    let mut xa = x0;
    let need_a = ok & S::cmp::<LT>(gs[0], zero);
    if S::any(need_a) {
        let c0 = best_gt!(0) & nonneg!(1);
        let c1 = !c0 & best_gt!(1) & nonneg!(2);
        let c2 = !c0 & !c1 & best_gt!(2) & nonneg!(3);
        let t0 = S::blend(c0, S::blend(c1, ts[2], ts[1]), ts[0]);
        let t1 = S::blend(c0, S::blend(c1, ts[3], ts[2]), ts[1]);
        xa = S::blend(need_a & (c0 | c1 | c2), xa, zero_of_g(&up, &low, t0, t1, t1));
    }
    // Upper end: the last interval right of it where g is still
    // non-negative at its start, where g(t3) < 0.
    let mut xr = x1;
    let need_b = ok & S::cmp::<LT>(gs[3], zero);
    if S::any(need_b) {
        let d2 = !best_gt!(2) & nonneg!(2);
        let d1 = !d2 & !best_gt!(1) & nonneg!(1);
        let d0 = !d2 & !d1 & !best_gt!(0) & nonneg!(0);
        let t0 = S::blend(d2, S::blend(d1, ts[0], ts[1]), ts[2]);
        let t1 = S::blend(d2, S::blend(d1, ts[1], ts[2]), ts[3]);
        xr = S::blend(need_b & (d0 | d1 | d2), xr, zero_of_g(&up, &low, t0, t1, t0));
    }
    // `xb.max(xa)` is xb where the range is more than a point.
    let ok = ok & S::cmp::<GT>(xr, xa);
    out.done = S::bits(ok);
    S::store(&mut out.xb, xr);
    if !VERTS {
        return;
    }

    // The edges' words: a line's row and side as `finish` tags it (the
    // upper chain's line of row k lies on the row's upper side where
    // alpha > 0, the lower chain's where alpha <= 0), the x bounds' as
    // `finish` does (x_lo's on the lower side where beta > 0, x_hi's on
    // the upper).
    let (alpha, beta) = set;
    let first_row = (i0 * out.m) as i64;
    let base = S::add_i(S::splat_i(first_row), S::load_i(&out.lane_m));
    macro_rules! at_row {
        ($m:expr, $k:expr, $t:expr) => {
            S::gather_at($m, base, $k, $t)
        };
    }
    macro_rules! positive {
        ($v:expr) => {
            S::cmp::<GT>($v, zero)
        };
    }
    let wu1 = S::word(ku1, !positive!(at_row!(ok, ku1, alpha)));
    let wu2 = S::word(ku2, !positive!(at_row!(two_u, ku2, alpha)));
    let wl1 = S::word(kl1, positive!(at_row!(ok, kl1, alpha)));
    let wl2 = S::word(kl2, positive!(at_row!(two_l, kl2, alpha)));
    let (klo, khi) = (S::load_i(&blk.klo), S::load_i(&blk.khi));
    let above = ok & positive!(xb);
    let w_xlo = S::blend_i(above, S::splat_i(XMIN), S::word(klo, positive!(at_row!(above, klo, beta))));
    let w_xhi = S::word(khi, !positive!(at_row!(ok, khi, beta)));
    macro_rules! w_up {
        ($second:expr) => {
            S::blend_i($second, wu1, wu2)
        };
    }
    macro_rules! w_low {
        ($second:expr) => {
            S::blend_i($second, wl1, wl2)
        };
    }

    // `assemble`, slot by slot: (u, x, edge word, put at all).
    let half = S::splat(0.5);
    let none = S::none();
    let mut slots = [(zero, zero, S::splat_i(0), none); SLOTS];
    // Bottom.
    let ku = up.right_of(xa);
    let ul = S::neg(low.at(low.right_of(xa), xa));
    let uu = up.at(ku, xa);
    let (_, _, ku_id) = up.line(ku);
    let two_bottom = S::cmp::<LE>(xa, x0) & S::cmp::<GT>(uu, ul);
    let mid_u = S::mul(half, S::add(ul, uu));
    slots[0] = (S::blend(two_bottom, mid_u, ul), xa, S::blend_i(two_bottom, w_up!(ku_id), w_xlo), ok);
    slots[1] = (uu, xa, w_up!(ku_id), two_bottom);
    // The upper chain's breakpoint, going up the right side.
    let right = vu & !ku & S::cmp::<LT>(up.brk, xr) & S::cmp::<GT>(up.brk, xa);
    slots[2] = (up.at(S::all(), up.brk), up.brk, w_up!(up.second_second), right);
    // Top.
    let kl = low.left_of(xr);
    let ul = S::neg(low.at(kl, xr));
    let uu = up.at(up.left_of(xr), xr);
    let (_, _, kl_id) = low.line(kl);
    let two_top = S::cmp::<GE>(xr, x1) & S::cmp::<GT>(uu, ul);
    let mid_u = S::mul(half, S::add(ul, uu));
    slots[3] = (S::blend(two_top, mid_u, uu), xr, S::blend_i(two_top, w_low!(kl_id), w_xhi), ok);
    slots[4] = (ul, xr, w_low!(kl_id), two_top);
    // The lower chain's breakpoint, going down the left side.
    let left = kl & S::cmp::<GT>(low.brk, xa) & S::cmp::<LT>(low.brk, xr);
    slots[5] = (S::neg(low.at(none, low.brk)), low.brk, w_low!(low.first_second), left);

    // The runs of equal vertices: a candidate equal to the last vertex put
    // merges into it (`put`), which then leaves by the candidate's edge.
    let (mut lu, mut lx, mut pu, mut px) = (zero, zero, zero, zero);
    let (mut have, mut count) = (none, S::splat_i(0));
    let (mut keep, mut merge, mut at) = ([none; SLOTS], [none; SLOTS], [count; SLOTS]);
    for (j, &(u, x, _, valid)) in slots.iter().enumerate() {
        merge[j] = valid & have & same::<S, L>(lu, lx, u, x);
        keep[j] = valid & !merge[j];
        at[j] = count;
        count = S::inc(count, keep[j]);
        (pu, px) = (S::blend(keep[j], pu, lu), S::blend(keep[j], px, lx));
        (lu, lx) = (S::blend(keep[j], lu, u), S::blend(keep[j], lx, x));
        have = have | keep[j];
        S::store(&mut out.u[j], u);
        S::store(&mut out.x[j], x);
    }
    // Each vertex's edge: that of the last merge of its run (right to left,
    // the first merge met since the last vertex), else its own.
    let (mut pending, mut pending_w) = (none, S::splat_i(0));
    let last = S::splat_i(SLOTS as i64 - 1);
    for j in (0..SLOTS).rev() {
        let w = slots[j].2;
        let first = merge[j] & !pending;
        pending_w = S::blend_i(first, pending_w, w);
        pending = pending | first;
        S::store_i(&mut out.word[j], S::blend_i(keep[j] & pending, w, pending_w));
        pending = pending & !keep[j];
        S::store_i(&mut out.at[j], S::blend_i(keep[j], last, at[j]));
    }
    // The cycle closes: a last vertex equal to the first is dropped. Two
    // such (non-transitive `same`, at rounding level) are left to the
    // scalar finish.
    let (fu, fx) = (slots[0].0, slots[0].1);
    let drop = S::gt_i(count, S::splat_i(1)) & same::<S, L>(lu, lx, fu, fx);
    let done = ok & !(drop & S::gt_i(count, S::splat_i(2)) & same::<S, L>(pu, px, fu, fx));
    out.done = S::bits(done);
    let mut merged = none;
    for m in merge {
        merged = merged | m;
    }
    out.merged = S::bits(merged & done);
    out.closed = S::bits(drop & done);
    S::store_i(&mut out.n, S::dec(count, drop));
}

/// The integration tests' generator (tests/support/rng.rs), shared.
#[cfg(test)]
#[allow(dead_code)]
#[path = "../../../tests/support/rng.rs"]
mod test_rng;

#[cfg(test)]
mod tests {
    //! The small finish on sets built to make its rare steps happen: lines
    //! of small dyadic coefficients, so that slopes tie, lines are parallel
    //! or the same, breakpoints fall exactly on the x bounds and on each
    //! other, and polygons pinch to segments and points. Every point's
    //! polygon and MVC from the whole-set sweep must be the row-by-row
    //! builder's, bit for bit; and the finish itself must have been taken,
    //! with merged vertices and closed cycles among its points.

    use super::super::{avx2, avx512, SweepKernel, SweepScratch};
    use super::{small_avx2, small_avx512, Lines, Small};
    use crate::space::constraints::{ConstraintSet, Limit, RowTag};
    use crate::space::polygon::{Polygon, PolygonBuilder};

    use super::test_rng::SplitMix64 as Rng;

    /// One of `from`, uniformly.
    fn pick(rng: &mut Rng, from: &[f64]) -> f64 {
        from[rng.below(from.len())]
    }

    /// A row: alpha, beta, gamma, lo, hi.
    type Row = (f64, f64, f64, f64, f64);

    /// A set of `n` points, `m` rows: lines of small coefficients, dyadic
    /// (`decimal` false: ties are exact) or multiples of 0.1 (rounding
    /// turns ties into near-ties, vertices within `VERTEX_MERGE_REL`), and x
    /// bounds from a few values (a lower bound above 0 at some points).
    fn small_set(rng: &mut Rng, n: usize, m: usize, decimal: bool) -> ConstraintSet {
        let mut cs = ConstraintSet::new((0..n).map(|i| i as f64).collect());
        let x_rows = 1 + rng.below(2);
        let inf = f64::INFINITY;
        let [alphas, betas, gammas, widths, xs]: [&[f64]; 5] = if decimal {
            [
                &[1.0, -1.0, 0.3, -0.7, 3.0],
                &[-0.3, -0.1, 0.0, 0.1, 0.2, 0.3, 0.6],
                &[-0.1, 0.0, 0.1, 0.3],
                &[0.0, 0.1, 0.2, 0.3, 0.6, inf],
                &[0.1, 0.3, 0.6, 0.9],
            ]
        } else {
            [
                &[1.0, -1.0, 2.0, -0.5],
                &[-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0],
                &[-1.0, -0.5, 0.0, 0.5, 1.0],
                &[0.0, 0.5, 1.0, 2.0, inf],
                &[0.0, 0.5, 1.0, 2.0, 4.0],
            ]
        };
        let rows: Vec<Vec<Row>> = (0..m)
            .map(|k| {
                (0..n)
                    .map(|_| {
                        if k < x_rows {
                            // lo <= beta x <= hi.
                            let b = pick(rng, &[1.0, 2.0, 0.5]);
                            let lo = pick(rng, &[f64::NEG_INFINITY, 0.0, xs[0], xs[1]]);
                            (0.0, b, 0.0, lo, lo.max(0.0) + pick(rng, xs))
                        } else {
                            let c = pick(rng, gammas);
                            (pick(rng, alphas), pick(rng, betas), c, c - pick(rng, widths), c + pick(rng, widths))
                        }
                    })
                    .collect()
            })
            .collect();
        for (k, r) in rows.iter().enumerate() {
            cs.push_row(RowTag { joint: Some(k), limit: Limit::Torque }, |i| r[i]);
        }
        cs
    }

    /// Counts of one kernel's small finish over a set: points finished,
    /// with merged vertices, closing onto the first vertex.
    type Counts = [u32; 3];

    /// A kernel and the function that counts its small finish.
    type Counter = (SweepKernel, fn(&ConstraintSet) -> Counts);

    /// The AVX2 kernel's blocks and small finish over `cs`, counted.
    fn count_avx2(cs: &ConstraintSet) -> Counts {
        let (n, m) = (cs.points(), cs.m());
        let mut t = SweepScratch::default();
        t.resize(avx2::L * m, m, true);
        let mut sm = Small::<{ avx2::L }>::new(m);
        let mut c = [0; 3];
        for i0 in (0..n).step_by(avx2::L) {
            let lanes = (n - i0).min(avx2::L);
            let rows = [&cs.alpha[..], &cs.beta, &cs.gamma, &cs.lo, &cs.hi];
            // SAFETY: the caller detected AVX2; the tables were sized for
            // blocks of this set, the rows are the whole set.
            unsafe {
                let blk = avx2::block(rows, m, i0, lanes, &mut t);
                let l = Lines { pu: &t.pu, qu: &t.qu, pl: &t.pl, ql: &t.ql };
                small_avx2(&blk, &l, (&cs.alpha, &cs.beta), i0, lanes, true, &mut sm);
            }
            c = [c[0] + sm.done.count_ones(), c[1] + sm.merged.count_ones(), c[2] + sm.closed.count_ones()];
        }
        c
    }

    /// The same on the AVX-512 kernel.
    fn count_avx512(cs: &ConstraintSet) -> Counts {
        let (n, m, l8) = (cs.points(), cs.m(), avx512::L);
        let (mut pu, mut qu, mut pl, mut ql) =
            (vec![0.0; l8 * m], vec![0.0; l8 * m], vec![0.0; l8 * m], vec![0.0; l8 * m]);
        let (mut vals, mut lines) = (vec![0.0; 4 * l8 * m], vec![[0u8; 2]; m]);
        let mut sm = Small::<{ avx512::L }>::new(m);
        let mut c = [0; 3];
        for i0 in (0..n).step_by(l8) {
            let lanes = (n - i0).min(l8);
            let t = avx512::Tables {
                pu: &mut pu,
                qu: &mut qu,
                pl: &mut pl,
                ql: &mut ql,
                vals: &mut vals,
                lines: &mut lines,
            };
            let rows = [&cs.alpha[..], &cs.beta, &cs.gamma, &cs.lo, &cs.hi];
            // SAFETY: the caller detected AVX-512F/CD; the tables hold 8 m
            // entries (32 m, m), the rows the whole set.
            unsafe {
                let blk = avx512::block(rows, m, i0, lanes, t);
                let l = Lines { pu: &pu, qu: &qu, pl: &pl, ql: &ql };
                small_avx512(&blk, &l, (&cs.alpha, &cs.beta), i0, lanes, true, &mut sm);
            }
            c = [c[0] + sm.done.count_ones(), c[1] + sm.merged.count_ones(), c[2] + sm.closed.count_ones()];
        }
        c
    }

    #[test]
    fn small_finish_gives_the_row_by_row_polygons_where_lines_tie_and_polygons_pinch() {
        // The sweep on every kernel this CPU has against the row-by-row
        // builder; then the small finish's own counts on each blocked
        // kernel this CPU has.
        let mut counters: Vec<Counter> = Vec::new();
        if is_x86_feature_detected!("avx2") {
            counters.push((SweepKernel::Avx2, count_avx2));
        }
        if is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512cd") {
            counters.push((SweepKernel::Avx512, count_avx512));
        } else {
            eprintln!("no AVX-512F/CD here: its kernel and small finish are not run");
        }
        let mut rng = Rng(7);
        let (mut points, mut pinched) = (0, 0);
        let mut counts = vec![[0u32; 3]; counters.len()];
        for case in 0..3000 {
            let (n, m) = (1 + rng.below(40), 2 + case % 5);
            let cs = small_set(&mut rng, n, m, case % 2 == 1);
            // The sweep against the row-by-row builder, up to the first
            // failing point.
            let mut want = Polygon::default();
            let mut wants = Vec::new();
            let mut first_err = None;
            let mut b = PolygonBuilder::new();
            for i in 0..n {
                match b.build(&cs.rows(i), &mut want) {
                    Ok(x) => {
                        pinched += usize::from(want.vertices.len() <= 2);
                        wants.push((want.clone(), x));
                    }
                    Err(e) => {
                        first_err = Some((i, e));
                        break;
                    }
                }
            }
            for kernel in SweepKernel::available() {
                b.limit_sweep_kernel(kernel);
                let (mut polys, mut xs, mut mvc) = (vec![Polygon::default(); n], vec![f64::NAN; n], vec![f64::NAN; n]);
                let got = (b.build_set(&cs, &mut polys, &mut xs), b.max_x_set(&cs, &mut mvc));
                for (i, (want, x)) in wants.iter().enumerate() {
                    assert_eq!(&polys[i], want, "case {case}, point {i}, {kernel:?}");
                    assert_eq!(xs[i].to_bits(), x.to_bits(), "case {case}, point {i}, {kernel:?}");
                    assert_eq!(mvc[i].to_bits(), x.to_bits(), "case {case}, point {i}, {kernel:?}");
                }
                match &first_err {
                    None => assert_eq!(got, (Ok(()), Ok(())), "case {case}, {kernel:?}"),
                    Some(e) => assert_eq!(got, (Err(e.clone()), Err(e.clone())), "case {case}, {kernel:?}"),
                }
            }
            points += n;
            // The finish itself, block by block: how often it ran, merged
            // a run of equal vertices, dropped a vertex closing the cycle.
            for (c, (_, count)) in counts.iter_mut().zip(&counters) {
                let d = count(&cs);
                *c = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
            }
        }
        assert!(pinched > 100, "{pinched} pinched");
        for ([done, merged, closed], (kernel, _)) in counts.into_iter().zip(&counters) {
            eprintln!(
                "{kernel:?}: {points} points, {done} by the small finish, {merged} with merged vertices, \
                 {closed} closing onto the first, {pinched} polygons of one or two vertices"
            );
            assert!(done * 3 > points as u32, "{kernel:?}: {done} of {points} points took the small finish");
            assert!(merged > 100 && closed > 10, "{kernel:?}: {merged} merged, {closed} closed");
        }
    }
}
