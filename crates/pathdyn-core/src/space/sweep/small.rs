//! The AVX-512 kernel's finish for small chains: eight points at once, one
//! per lane, for the points whose pruned chains hold one or two lines each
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

use super::avx512::{neg, Block, L};
use crate::space::polygon::{SLOPE_REL, VERTEX_MERGE_REL};
use std::arch::x86_64::*;

/// Vertex candidates of one polygon (`assemble`): bottom-left, bottom-right,
/// the upper chain's breakpoint, top-right, top-left, the lower chain's
/// breakpoint.
pub(in crate::space) const SLOTS: usize = 6;

/// What the small finish gives, per lane.
pub(in crate::space) struct Small {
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

impl Small {
    /// Scratch for the blocks of a set of `m` rows.
    pub(in crate::space) fn new(m: usize) -> Small {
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

/// The line tables a block wrote (`k * 8 + lane`).
pub(in crate::space) struct Lines<'t> {
    pub(in crate::space) pu: &'t [f64],
    pub(in crate::space) qu: &'t [f64],
    pub(in crate::space) pl: &'t [f64],
    pub(in crate::space) ql: &'t [f64],
}

/// One chain after its envelope and clip: the first line, the second where
/// two remain (`two`), the breakpoint between them, and which of the
/// chain's kept lines (row order) each is (`*_second`).
#[derive(Clone, Copy)]
struct Chain {
    p0: __m512d,
    q0: __m512d,
    first_second: __mmask8,
    p1: __m512d,
    q1: __m512d,
    second_second: __mmask8,
    brk: __m512d,
    two: __mmask8,
}

impl Chain {
    /// The segment active right of `x` (`seg(brk, x, true)`): the second
    /// line where the breakpoint is at or left of `x`.
    #[inline(always)]
    unsafe fn right_of(&self, x: __m512d) -> __mmask8 {
        _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(self.two, self.brk, x)
    }

    /// The segment active left of `x` (`seg(brk, x, false)`).
    #[inline(always)]
    unsafe fn left_of(&self, x: __m512d) -> __mmask8 {
        _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(self.two, self.brk, x)
    }

    /// `Line::at(x)` of the segment `second` names: `p + q x`.
    #[inline(always)]
    unsafe fn at(&self, second: __mmask8, x: __m512d) -> __m512d {
        let (p, q, _) = self.line(second);
        _mm512_add_pd(p, _mm512_mul_pd(q, x))
    }

    /// The line of the segment `second` names, and which kept line it is.
    #[inline(always)]
    unsafe fn line(&self, second: __mmask8) -> (__m512d, __m512d, __mmask8) {
        let p = _mm512_mask_blend_pd(second, self.p0, self.p1);
        let q = _mm512_mask_blend_pd(second, self.q0, self.q1);
        (p, q, (second & self.second_second) | (!second & self.first_second))
    }
}

/// `f64::total_cmp`'s key: the bits as a signed integer, all but the sign
/// flipped where negative.
#[inline(always)]
unsafe fn key(v: __m512d) -> __m512i {
    let b = _mm512_castpd_si512(v);
    _mm512_xor_si512(b, _mm512_srli_epi64::<1>(_mm512_srai_epi64::<63>(b)))
}

/// `lower_envelope` and `clip_envelope` on one chain: lines `a1`, `a2` in
/// row order (`a2` where `two`).
#[inline(always)]
unsafe fn chain(two: __mmask8, a1: (__m512d, __m512d), a2: (__m512d, __m512d), x0: __m512d, x1: __m512d) -> Chain {
    let (kq1, kq2) = (key(a1.1), key(a2.1));
    let (kp1, kp2) = (key(a1.0), key(a2.0));
    // `envelope_order(a2, a1)` is less: a2's slope greater, or equal and its
    // intercept lower (the tags never decide: a1's row is the lower).
    let swap = two
        & (_mm512_cmplt_epi64_mask(kq1, kq2) | (_mm512_cmpeq_epi64_mask(kq1, kq2) & _mm512_cmplt_epi64_mask(kp2, kp1)));
    let (ap, aq) = (_mm512_mask_blend_pd(swap, a1.0, a2.0), _mm512_mask_blend_pd(swap, a1.1, a2.1));
    let (bp, bq) = (_mm512_mask_blend_pd(swap, a2.0, a1.0), _mm512_mask_blend_pd(swap, a2.1, a1.1));
    let dq = _mm512_sub_pd(aq, bq);
    let tol = _mm512_mul_pd(_mm512_set1_pd(SLOPE_REL), _mm512_add_pd(_mm512_abs_pd(aq), _mm512_abs_pd(bq)));
    let par = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(two, _mm512_abs_pd(dq), tol);
    // `cross(a, b)`.
    let brk = _mm512_div_pd(_mm512_sub_pd(bp, ap), dq);
    let crossing = two & !par;
    let left = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(crossing, brk, x0);
    let inside = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(crossing & !left, brk, x1);
    // The one line left: `b` of parallel lines when it is lower, `b` of
    // crossing lines when the breakpoint is left of x0, `a` otherwise.
    let take_b = (par & !_mm512_cmp_pd_mask::<_CMP_GE_OQ>(bp, ap)) | left;
    Chain {
        p0: _mm512_mask_blend_pd(take_b, ap, bp),
        q0: _mm512_mask_blend_pd(take_b, aq, bq),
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
unsafe fn clamp(x: __m512d, lo: __m512d, hi: __m512d) -> __m512d {
    let x = _mm512_mask_mov_pd(x, _mm512_cmp_pd_mask::<_CMP_LT_OQ>(x, lo), lo);
    _mm512_mask_mov_pd(x, _mm512_cmp_pd_mask::<_CMP_GT_OQ>(x, hi), hi)
}

/// Where `min U = max L` between `t0` and `t1` (`range`'s crossing): the
/// segments active at the interval's middle, their crossing, clamped into
/// the interval; `fallback` where the lines are parallel or the crossing
/// is not finite.
#[inline(always)]
unsafe fn zero_of_g(up: &Chain, low: &Chain, t0: __m512d, t1: __m512d, fallback: __m512d) -> __m512d {
    let mid = _mm512_mul_pd(_mm512_set1_pd(0.5), _mm512_add_pd(t0, t1));
    let (ap, aq, _) = up.line(up.right_of(mid));
    let (bp, bq, _) = low.line(low.right_of(mid));
    let (blp, blq) = (neg(bp), neg(bq));
    let differ = _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(aq, blq);
    let x = _mm512_mask_div_pd(fallback, differ, _mm512_sub_pd(blp, ap), _mm512_sub_pd(aq, blq));
    let finite = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(x), _mm512_set1_pd(f64::INFINITY));
    _mm512_mask_blend_pd(finite, fallback, clamp(x, t0, t1))
}

/// Two vertices within `VERTEX_MERGE_REL` (`same`).
#[inline(always)]
unsafe fn same(au: __m512d, ax: __m512d, bu: __m512d, bx: __m512d) -> __mmask8 {
    let one = _mm512_set1_pd(1.0);
    let rel = _mm512_set1_pd(VERTEX_MERGE_REL);
    let near = |a: __m512d, b: __m512d| {
        _mm512_cmp_pd_mask::<_CMP_LE_OQ>(
            _mm512_abs_pd(_mm512_sub_pd(a, b)),
            _mm512_mul_pd(rel, _mm512_add_pd(one, _mm512_abs_pd(a))),
        )
    };
    near(au, bu) & near(ax, bx)
}

/// The small finish of a block's lanes (see the module's doc); `VERTS`: the
/// vertex candidates too, else only the MVC.
///
/// # Safety
/// The CPU must have AVX-512F and CD; `lines` are the tables `blk` was computed
/// with (`8 m` entries each, `m` rows), for points `i0 .. i0 + lanes` of
/// the set whose `alpha` and `beta` are given; `out` was made for `m` rows.
#[target_feature(enable = "avx512f,avx512cd")]
pub(in crate::space) unsafe fn small<const VERTS: bool>(
    blk: &Block,
    lines: &Lines<'_>,
    set: (&[f64], &[f64]),
    i0: usize,
    lanes: usize,
    out: &mut Small,
) {
    let zero = _mm512_setzero_pd();
    let live: __mmask8 = ((1u32 << lanes) - 1) as u8;
    let xb = _mm512_loadu_pd(blk.xb.as_ptr());
    let x1 = _mm512_loadu_pd(blk.xhi.as_ptr());
    // `finish`'s x_lo: the folded lower bound where positive, else 0.
    let x0 = _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(xb, zero), zero, xb);
    let mut ok = live & !blk.slow & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(x1, x0);
    ok &= _mm512_cmp_pd_mask::<_CMP_LT_OQ>(x1, _mm512_set1_pd(f64::INFINITY));
    // Each chain's kept rows: one or two (the mask without its lowest bit
    // has at most one), their indices by trailing zeros (63 - the leading
    // zeros of the lowest bit), and their entries in the tables.
    let one = _mm512_set1_epi64(1);
    let lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    let rows_of = |mask: *const u64| {
        let m = _mm512_loadu_epi64(mask as *const i64);
        let rest = _mm512_and_si512(m, _mm512_sub_epi64(m, one));
        let short = _mm512_test_epi64_mask(m, m) & !_mm512_test_epi64_mask(rest, _mm512_sub_epi64(rest, one));
        let tz = |v: __m512i| {
            let low = _mm512_and_si512(v, _mm512_sub_epi64(_mm512_setzero_si512(), v));
            _mm512_sub_epi64(_mm512_set1_epi64(63), _mm512_lzcnt_epi64(low))
        };
        let (k1, k2) = (tz(m), tz(rest));
        let at = |k: __m512i| _mm512_add_epi64(_mm512_slli_epi64::<3>(k), lane);
        (short, _mm512_test_epi64_mask(rest, rest), k1, k2, at(k1), at(k2))
    };
    let (short_u, two_u, ku1, ku2, iu1, iu2) = rows_of(blk.up.as_ptr());
    let (short_l, two_l, kl1, kl2, il1, il2) = rows_of(blk.low.as_ptr());
    let ok = ok & short_u & short_l;
    out.done = 0;
    if ok == 0 {
        return;
    }
    let idx = [iu1, iu2, il1, il2];
    let gather = |m: __mmask8, k: usize, t: &[f64]| _mm512_mask_i64gather_pd::<8>(zero, m, idx[k], t.as_ptr());
    let (two_u, two_l) = (two_u & ok, two_l & ok);
    let a1 = (gather(ok, 0, lines.pu), gather(ok, 0, lines.qu));
    let a2 = (gather(two_u, 1, lines.pu), gather(two_u, 1, lines.qu));
    let up = chain(two_u, a1, a2, x0, x1);
    let b1 = (gather(ok, 2, lines.pl), gather(ok, 2, lines.ql));
    let b2 = (gather(two_l, 3, lines.pl), gather(two_l, 3, lines.ql));
    let low = chain(two_l, b1, b2, x0, x1);

    // `range`: breakpoints t0 = x_lo < t1 <= t2 <= t3 = x_hi, a missing one
    // (a chain of one line, or both breakpoints at the same x) repeating x_hi.
    let (vu, vl) = (up.two, low.two);
    let u_first = vu & (!vl | _mm512_cmp_pd_mask::<_CMP_LE_OQ>(up.brk, low.brk));
    let first = _mm512_mask_blend_pd(u_first, _mm512_mask_blend_pd(vl, x1, low.brk), up.brk);
    let other = _mm512_mask_blend_pd(u_first, up.brk, low.brk);
    let has_other = vu & vl & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(other, first);
    let ts = [x0, first, _mm512_mask_blend_pd(has_other, x1, other), x1];
    let mut gs = [zero; 4];
    let (mut gbest, mut best) = (_mm512_set1_pd(f64::NEG_INFINITY), _mm512_setzero_si512());
    for k in 0..4 {
        let t = ts[k];
        let g = _mm512_sub_pd(up.at(up.right_of(t), t), neg(low.at(low.right_of(t), t)));
        let better = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(g, gbest);
        gbest = _mm512_mask_mov_pd(gbest, better, g);
        best = _mm512_mask_mov_epi64(best, better, _mm512_set1_epi64(k as i64));
        gs[k] = g;
    }
    // Lanes whose range is more than one point; the empty and the
    // one-point ranges go to the scalar finish.
    let ok = ok & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(gbest, zero);
    let nonneg = |k: usize| _mm512_cmp_pd_mask::<_CMP_GE_OQ>(gs[k], zero);
    let best_gt = |k: i64| _mm512_cmpgt_epi64_mask(best, _mm512_set1_epi64(k));
    // Lower end: the first interval left of the best point where g turns
    // non-negative, where g(t0) < 0.
    let mut xa = x0;
    let need_a = ok & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(gs[0], zero);
    if need_a != 0 {
        let c0 = best_gt(0) & nonneg(1);
        let c1 = !c0 & best_gt(1) & nonneg(2);
        let c2 = !c0 & !c1 & best_gt(2) & nonneg(3);
        let t0 = _mm512_mask_blend_pd(c0, _mm512_mask_blend_pd(c1, ts[2], ts[1]), ts[0]);
        let t1 = _mm512_mask_blend_pd(c0, _mm512_mask_blend_pd(c1, ts[3], ts[2]), ts[1]);
        xa = _mm512_mask_mov_pd(xa, need_a & (c0 | c1 | c2), zero_of_g(&up, &low, t0, t1, t1));
    }
    // Upper end: the last interval right of it where g is still
    // non-negative at its start, where g(t3) < 0.
    let mut xr = x1;
    let need_b = ok & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(gs[3], zero);
    if need_b != 0 {
        let d2 = !best_gt(2) & nonneg(2);
        let d1 = !d2 & !best_gt(1) & nonneg(1);
        let d0 = !d2 & !d1 & !best_gt(0) & nonneg(0);
        let t0 = _mm512_mask_blend_pd(d2, _mm512_mask_blend_pd(d1, ts[0], ts[1]), ts[2]);
        let t1 = _mm512_mask_blend_pd(d2, _mm512_mask_blend_pd(d1, ts[1], ts[2]), ts[3]);
        xr = _mm512_mask_mov_pd(xr, need_b & (d0 | d1 | d2), zero_of_g(&up, &low, t0, t1, t0));
    }
    // `xb.max(xa)` is xb where the range is more than a point.
    let ok = ok & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(xr, xa);
    out.done = ok;
    _mm512_storeu_pd(out.xb.as_mut_ptr(), xr);
    if !VERTS {
        return;
    }

    // The edges' words: a line's row and side as `finish` tags it (the
    // upper chain's line of row k lies on the row's upper side where
    // alpha > 0, the lower chain's where alpha <= 0), the x bounds' as
    // `finish` does (x_lo's on the lower side where beta > 0, x_hi's on
    // the upper).
    let (alpha, beta) = set;
    let one = _mm512_set1_epi64(1);
    let first_row = (i0 * out.m) as i64;
    let base = _mm512_add_epi64(_mm512_set1_epi64(first_row), _mm512_loadu_epi64(out.lane_m.as_ptr()));
    let at_row = |m: __mmask8, k: __m512i, t: &[f64]| {
        _mm512_mask_i64gather_pd::<8>(zero, m, _mm512_add_epi64(base, k), t.as_ptr())
    };
    let positive = |v: __m512d| _mm512_cmp_pd_mask::<_CMP_GT_OQ>(v, zero);
    let word = |k: __m512i, lower: __mmask8| {
        let w = _mm512_slli_epi64::<1>(k);
        _mm512_mask_or_epi64(w, lower, w, one)
    };
    let wu1 = word(ku1, !positive(at_row(ok, ku1, alpha)));
    let wu2 = word(ku2, !positive(at_row(two_u, ku2, alpha)));
    let wl1 = word(kl1, positive(at_row(ok, kl1, alpha)));
    let wl2 = word(kl2, positive(at_row(two_l, kl2, alpha)));
    let (klo, khi) = (_mm512_loadu_epi64(blk.klo.as_ptr()), _mm512_loadu_epi64(blk.khi.as_ptr()));
    let above = ok & positive(xb);
    let w_xlo = _mm512_mask_mov_epi64(_mm512_set1_epi64(XMIN), above, word(klo, positive(at_row(above, klo, beta))));
    let w_xhi = word(khi, !positive(at_row(ok, khi, beta)));
    let w_up = |second: __mmask8| _mm512_mask_blend_epi64(second, wu1, wu2);
    let w_low = |second: __mmask8| _mm512_mask_blend_epi64(second, wl1, wl2);

    // `assemble`, slot by slot: (u, x, edge word, put at all).
    let half = _mm512_set1_pd(0.5);
    let mut slots = [(zero, zero, _mm512_setzero_si512(), 0 as __mmask8); SLOTS];
    // Bottom.
    let ku = up.right_of(xa);
    let ul = neg(low.at(low.right_of(xa), xa));
    let uu = up.at(ku, xa);
    let (_, _, ku_id) = up.line(ku);
    let two_bottom = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(xa, x0) & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(uu, ul);
    let mid_u = _mm512_mul_pd(half, _mm512_add_pd(ul, uu));
    slots[0] =
        (_mm512_mask_blend_pd(two_bottom, mid_u, ul), xa, _mm512_mask_blend_epi64(two_bottom, w_up(ku_id), w_xlo), ok);
    slots[1] = (uu, xa, w_up(ku_id), two_bottom);
    // The upper chain's breakpoint, going up the right side.
    let right = vu & !ku & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(up.brk, xr) & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(up.brk, xa);
    slots[2] = (up.at(0xff, up.brk), up.brk, w_up(up.second_second), right);
    // Top.
    let kl = low.left_of(xr);
    let ul = neg(low.at(kl, xr));
    let uu = up.at(up.left_of(xr), xr);
    let (_, _, kl_id) = low.line(kl);
    let two_top = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(xr, x1) & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(uu, ul);
    let mid_u = _mm512_mul_pd(half, _mm512_add_pd(ul, uu));
    slots[3] =
        (_mm512_mask_blend_pd(two_top, mid_u, uu), xr, _mm512_mask_blend_epi64(two_top, w_low(kl_id), w_xhi), ok);
    slots[4] = (ul, xr, w_low(kl_id), two_top);
    // The lower chain's breakpoint, going down the left side.
    let left = kl & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(low.brk, xa) & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(low.brk, xr);
    slots[5] = (neg(low.at(0, low.brk)), low.brk, w_low(low.first_second), left);

    // The runs of equal vertices: a candidate equal to the last vertex put
    // merges into it (`put`), which then leaves by the candidate's edge.
    let (mut lu, mut lx, mut pu, mut px) = (zero, zero, zero, zero);
    let (mut have, mut count) = (0 as __mmask8, _mm512_setzero_si512());
    let (mut keep, mut merge, mut at) = ([0 as __mmask8; SLOTS], [0 as __mmask8; SLOTS], [count; SLOTS]);
    for (j, &(u, x, _, valid)) in slots.iter().enumerate() {
        merge[j] = valid & have & same(lu, lx, u, x);
        keep[j] = valid & !merge[j];
        at[j] = count;
        count = _mm512_mask_add_epi64(count, keep[j], count, one);
        (pu, px) = (_mm512_mask_mov_pd(pu, keep[j], lu), _mm512_mask_mov_pd(px, keep[j], lx));
        (lu, lx) = (_mm512_mask_mov_pd(lu, keep[j], u), _mm512_mask_mov_pd(lx, keep[j], x));
        have |= keep[j];
        _mm512_storeu_pd(out.u[j].as_mut_ptr(), u);
        _mm512_storeu_pd(out.x[j].as_mut_ptr(), x);
    }
    // Each vertex's edge: that of the last merge of its run (right to left,
    // the first merge met since the last vertex), else its own.
    let (mut pending, mut pending_w) = (0 as __mmask8, _mm512_setzero_si512());
    let last = _mm512_set1_epi64(SLOTS as i64 - 1);
    for j in (0..SLOTS).rev() {
        let w = slots[j].2;
        let first = merge[j] & !pending;
        pending_w = _mm512_mask_mov_epi64(pending_w, first, w);
        pending |= first;
        _mm512_storeu_epi64(out.word[j].as_mut_ptr(), _mm512_mask_blend_epi64(keep[j] & pending, w, pending_w));
        pending &= !keep[j];
        _mm512_storeu_epi64(out.at[j].as_mut_ptr(), _mm512_mask_blend_epi64(keep[j], last, at[j]));
    }
    // The cycle closes: a last vertex equal to the first is dropped. Two
    // such (non-transitive `same`, at rounding level) are left to the
    // scalar finish.
    let (fu, fx) = (slots[0].0, slots[0].1);
    let more = |k: i64| _mm512_cmpgt_epi64_mask(count, _mm512_set1_epi64(k));
    let drop = more(1) & same(lu, lx, fu, fx);
    out.done = ok & !(drop & more(2) & same(pu, px, fu, fx));
    out.merged = merge.iter().fold(0, |a, &m| a | m) & out.done;
    out.closed = drop & out.done;
    _mm512_storeu_epi64(out.n.as_mut_ptr(), _mm512_mask_sub_epi64(count, drop, count, one));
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

    use super::super::avx512::{block, Tables, L};
    use super::super::SweepKernel;
    use super::{small, Lines, Small};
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

    #[test]
    fn small_finish_gives_the_row_by_row_polygons_where_lines_tie_and_polygons_pinch() {
        // The sweep on every kernel this CPU has (the blocked AVX2 kernel's
        // prunes meet the same ties); the small finish's own counts where
        // it runs.
        let avx512 = is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512cd");
        if !avx512 {
            eprintln!("no AVX-512F/CD here: the sweep's other kernels are checked, the small finish does not run");
        }
        let mut rng = Rng(7);
        let (mut done, mut points, mut merged, mut closed, mut pinched) = (0, 0, 0, 0, 0);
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
            if !avx512 {
                continue;
            }
            // The finish itself, block by block: how often it ran, merged
            // a run of equal vertices, dropped a vertex closing the cycle.
            let (mut pu, mut qu, mut pl, mut ql) =
                (vec![0.0; L * m], vec![0.0; L * m], vec![0.0; L * m], vec![0.0; L * m]);
            let (mut vals, mut lines) = (vec![0.0; 4 * L * m], vec![[0u8; 2]; m]);
            let mut sm = Small::new(m);
            for i0 in (0..n).step_by(L) {
                let lanes = (n - i0).min(L);
                let t =
                    Tables { pu: &mut pu, qu: &mut qu, pl: &mut pl, ql: &mut ql, vals: &mut vals, lines: &mut lines };
                let rows = [&cs.alpha[..], &cs.beta, &cs.gamma, &cs.lo, &cs.hi];
                // SAFETY: AVX-512F/CD detected above; the tables hold 8 m
                // entries (32 m, m), the rows the whole set.
                unsafe {
                    let blk = block(rows, m, i0, lanes, t);
                    let l = Lines { pu: &pu, qu: &qu, pl: &pl, ql: &ql };
                    small::<true>(&blk, &l, (&cs.alpha, &cs.beta), i0, lanes, &mut sm);
                }
                done += sm.done.count_ones();
                merged += sm.merged.count_ones();
                closed += sm.closed.count_ones();
            }
        }
        eprintln!(
            "{points} points: {done} by the small finish, {merged} with merged vertices, {closed} closing \
             onto the first, {pinched} polygons of one or two vertices"
        );
        assert!(pinched > 100, "{pinched} pinched");
        if avx512 {
            assert!(done * 3 > points as u32, "{done} of {points} points took the small finish");
            assert!(merged > 100 && closed > 10, "{merged} merged, {closed} closed");
        }
    }
}
