//! The polygons (§3.1, eqs. 13-15) and the maximum velocity curve (eq. 14)
//! of a whole [`ConstraintSet`] in one sweep.
//!
//! The row-by-row builder ([`PolygonBuilder::build`]) reads each row, tests
//! its kind and turns it into bounds one at a time; that reading costs more
//! than the rest of the polygon. Here the rows are read four (AVX2) or
//! eight (AVX-512F and CD) at a time, with no branch per row; the kernel is
//! chosen at run time ([`SweepKernel`]), and other CPUs run the row-by-row
//! builder at each point, which gives the same result:
//!
//! - a row with `alpha != 0` becomes its two bounding lines of eq. (15),
//!   `u <= p_up + q x` and `-u <= p_low - q x` (a point at a time, the
//!   AVX2 kernel marks a missing side NaN, which no comparison selects; the
//!   kernels that take a block of points keep per row the lanes that have
//!   each side, so they neither blend NaN in nor test for it);
//! - a row in x only (eq. 13 right, eq. 14) becomes its bounds on x, folded
//!   into `[x_lo, x_hi]` on the way.
//!
//! Then every line is evaluated at both ends of `[x_lo, x_hi]` and the lines
//! that cannot bound the polygon there are dropped (as `prune_lines` in the
//! row-by-row builder: a line no lower than the lowest line at one end at
//! both ends stays above it over the whole interval), into a bit mask. Both
//! vector kernels turn the loop around for sets of up to 64 rows: they take
//! four (AVX2) or eight (AVX-512) points at once, one per lane, and run over
//! their rows, so that the fold and the prunes are running minima (no
//! reduction across a register); larger sets run the AVX2 kernel a point at
//! a time, its rows four per register. Where each chain keeps one or two
//! lines (most points), both blocked kernels compute the envelopes, the x
//! range and the vertices for the block's points at once too (`small.rs`,
//! one generic finish over the lanes of `lanes.rs`); the other points' few
//! lines go through the row-by-row builder's own envelope, range and
//! vertex code.
//!
//! The arithmetic of every bound, line and value is the row-by-row
//! builder's, operation for operation (no fused multiply-add), and the lines
//! left are the same ones in the same order, so both give the same polygons
//! bit for bit (tested). A point whose rows the sweep
//! does not read plainly (a coefficient not finite, a NaN bound, a bound
//! infinite on the wrong side, a row `lo <= gamma <= hi` in nothing that
//! fails, x bounds that clash) is built by the row-by-row builder, which
//! returns the error it names.
//!
//! Large sets are split into one run of points per thread of rayon's pool;
//! the points are independent, so the split changes nothing in the result.

use super::constraints::{ConstraintSet, Side};
use super::polygon::{EdgeTag, Line, LineTag, Polygon, PolygonBuilder, PolygonError};

#[cfg(target_arch = "x86_64")]
mod lanes;
#[cfg(target_arch = "x86_64")]
mod small;

/// Lanes of the vector passes (four f64 fill an AVX2 register).
const W: usize = 4;

/// One point's lines, entry `row` (the AVX2 kernel a point at a time; padded
/// to a multiple of [`W`]), or a block's, entry `row * lanes + lane` (the
/// blocked kernels: four lanes on AVX2, eight on AVX-512).
#[derive(Clone, Debug, Default)]
pub(super) struct SweepScratch {
    /// `p` of the upper line `u <= p + q x` of a row (a point at a time:
    /// NaN where the row has none; blocks: see `lines`).
    pu: Vec<f64>,
    /// Its slope `q`.
    qu: Vec<f64>,
    /// `p` of the lower line, stored negated: `-u <= p + q x` (NaN: none).
    pl: Vec<f64>,
    /// Its slope.
    ql: Vec<f64>,
    /// The blocked kernels' values of the lines at both ends of the x range
    /// (four entries per table entry).
    vals: Vec<f64>,
    /// The blocked kernels' lanes with an upper and with a lower line, per
    /// row (their tables hold other values where a lane has none).
    lines: Vec<[u8; 2]>,
}

impl SweepScratch {
    /// Tables of `len` entries, and where `blocks` (a blocked kernel) its
    /// values and line masks, for sets of `m` rows. Entries left from an
    /// earlier sweep are not refilled: every kernel writes an entry before it
    /// or `finish` reads it (a point at a time: every padded row; blocks:
    /// the masks of all rows, the lines and values of the rows with a line
    /// in some lane, the only ones read).
    fn resize(&mut self, len: usize, m: usize, blocks: bool) {
        let fit = |v: &mut Vec<f64>, n: usize| {
            v.truncate(n);
            v.resize(n, f64::NAN);
        };
        for v in [&mut self.pu, &mut self.qu, &mut self.pl, &mut self.ql] {
            fit(v, len);
        }
        fit(&mut self.vals, if blocks { 4 * len } else { 0 });
        let masks = if blocks { m } else { 0 };
        self.lines.truncate(masks);
        self.lines.resize(masks, [0; 2]);
    }
}

/// The x bounds of one point folded, and whether its rows read plainly.
#[derive(Clone, Copy, Debug)]
struct Fold {
    /// Smallest upper bound on x and its row (`usize::MAX`: none).
    xhi: f64,
    khi: usize,
    /// Largest lower bound on x and its row; `+inf` when a row does not
    /// read plainly.
    xb: f64,
    klo: usize,
}

impl Fold {
    /// Plain rows and x bounds that do not clash (or meet within rounding);
    /// anything else, NaN included, goes to the row-by-row builder.
    #[inline(always)]
    fn plain(&self) -> bool {
        self.xb < f64::INFINITY && self.xb.max(0.0) <= self.xhi
    }
}

/// The lines of one chain that can bound the polygon over `[x0, x1]`
/// (`prune`), row by row: into `out` in row order, the drawing box's line
/// where there are none. Lines are the rows with `p` not NaN.
fn chain_lines_portable(p: &[f64], q: &[f64], x0: f64, x1: f64, out: &mut Vec<Line>, tag: &dyn Fn(usize) -> LineTag) {
    out.clear();
    for k in (0..p.len()).filter(|&k| !p[k].is_nan()) {
        out.push(Line { p: p[k], q: q[k], tag: tag(k) });
    }
    if x1.is_finite() {
        super::polygon::prune_lines(out, &mut Vec::new(), x0, x1);
    }
}

/// The same two steps in AVX2, four rows per instruction. Every value is
/// computed by the same IEEE operations as in the portable code (no fused
/// multiply-add), so both give the same bits.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Fold, SweepScratch, W};
    use crate::space::polygon::{EMPTY_REL, X_ONLY_REL};
    use std::arch::x86_64::*;

    /// `read_point_portable` for `m` rows (`t` padded to a multiple of 4).
    ///
    /// # Safety
    /// The CPU must have AVX2; the five row slices hold `m` entries and the
    /// tables at least `m` rounded up to 4.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn read_point(rows: [&[f64]; 5], t: &mut SweepScratch) -> Fold {
        let m = rows[0].len();
        let zero = _mm256_setzero_pd();
        let ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        let sign = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
        let inf = _mm256_set1_pd(f64::INFINITY);
        let ninf = _mm256_set1_pd(f64::NEG_INFINITY);
        let nan = _mm256_set1_pd(f64::NAN);
        let one = _mm256_set1_pd(1.0);
        let xrel = _mm256_set1_pd(X_ONLY_REL);
        let erel = _mm256_set1_pd(EMPTY_REL);
        let (mut bt, mut it) = (inf, _mm256_set1_pd(-1.0));
        let (mut bb, mut ib) = (ninf, _mm256_set1_pd(-1.0));
        let mut kv = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
        let four = _mm256_set1_pd(4.0);
        let chunks = m.div_ceil(W);
        for ch in 0..chunks {
            let k = ch * W;
            let load = |s: &[f64]| {
                if k + W <= m {
                    _mm256_loadu_pd(s.as_ptr().add(k))
                } else {
                    // Rows past the end read as 0 <= 0 <= 0: x only, no bound.
                    let r = (m - k) as i64;
                    let mask = _mm256_set_epi64x(
                        if r > 3 { -1 } else { 0 },
                        if r > 2 { -1 } else { 0 },
                        if r > 1 { -1 } else { 0 },
                        -1,
                    );
                    _mm256_maskload_pd(s.as_ptr().add(k), mask)
                }
            };
            let (a, b, c, lo, hi) = (load(rows[0]), load(rows[1]), load(rows[2]), load(rows[3]), load(rows[4]));
            let sum =
                _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a, zero), _mm256_mul_pd(b, zero)), _mm256_mul_pd(c, zero));
            let finite = _mm256_cmp_pd::<_CMP_EQ_OQ>(sum, zero);
            let nan_bound = _mm256_cmp_pd::<_CMP_UNORD_Q>(lo, hi);
            let x_only = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(a, zero),
                _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_and_pd(a, abs), _mm256_mul_pd(xrel, _mm256_and_pd(b, abs))),
            );
            let d = _mm256_blendv_pd(a, b, x_only);
            let inv = _mm256_div_pd(one, d);
            let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(d, zero);
            let ub = _mm256_blendv_pd(lo, hi, pos);
            let lb = _mm256_blendv_pd(hi, lo, pos);
            let q = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(b, sign), inv), zero);
            let up = _mm256_mul_pd(_mm256_sub_pd(ub, c), inv);
            let lp = _mm256_mul_pd(_mm256_sub_pd(c, lb), inv);
            let b_zero = _mm256_cmp_pd::<_CMP_EQ_OQ>(b, zero);
            let constant = _mm256_and_pd(x_only, b_zero);
            // Rows `lo <= gamma <= hi` (the padding among them) are rare
            // but for the padding: test them only where there are some.
            let bad_x = if _mm256_movemask_pd(constant) == 0 {
                zero
            } else {
                let slack = _mm256_mul_pd(erel, _mm256_add_pd(one, _mm256_and_pd(c, abs)));
                let violated = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(c, _mm256_add_pd(hi, slack)),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(c, _mm256_sub_pd(lo, slack)),
                );
                _mm256_and_pd(constant, violated)
            };
            let wrong = _mm256_or_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(up, ninf), _mm256_cmp_pd::<_CMP_EQ_OQ>(lp, ninf));
            let bad_line = _mm256_andnot_pd(x_only, wrong);
            let not_plain =
                _mm256_or_pd(_mm256_or_pd(_mm256_andnot_pd(finite, ones), nan_bound), _mm256_or_pd(bad_x, bad_line));
            let line = _mm256_andnot_pd(x_only, ones);
            let pu = _mm256_blendv_pd(nan, up, _mm256_and_pd(line, _mm256_cmp_pd::<_CMP_LT_OQ>(up, inf)));
            let pl = _mm256_blendv_pd(nan, lp, _mm256_and_pd(line, _mm256_cmp_pd::<_CMP_LT_OQ>(lp, inf)));
            let qu = _mm256_and_pd(q, line);
            let ql = _mm256_and_pd(_mm256_add_pd(_mm256_xor_pd(q, sign), zero), line);
            let x_bound = _mm256_andnot_pd(b_zero, x_only);
            let xt = _mm256_blendv_pd(inf, up, x_bound);
            let xb = _mm256_blendv_pd(_mm256_blendv_pd(ninf, _mm256_xor_pd(lp, sign), x_bound), inf, not_plain);
            _mm256_storeu_pd(t.pu.as_mut_ptr().add(k), pu);
            _mm256_storeu_pd(t.qu.as_mut_ptr().add(k), qu);
            _mm256_storeu_pd(t.pl.as_mut_ptr().add(k), pl);
            _mm256_storeu_pd(t.ql.as_mut_ptr().add(k), ql);
            // First strict minimum / maximum per lane.
            let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(xt, bt);
            bt = _mm256_blendv_pd(bt, xt, lt);
            it = _mm256_blendv_pd(it, kv, lt);
            let gt = _mm256_cmp_pd::<_CMP_GT_OQ>(xb, bb);
            bb = _mm256_blendv_pd(bb, xb, gt);
            ib = _mm256_blendv_pd(ib, kv, gt);
            kv = _mm256_add_pd(kv, four);
        }
        let (mut vt, mut vit, mut vb, mut vib) = ([0.0; W], [0.0; W], [0.0; W], [0.0; W]);
        _mm256_storeu_pd(vt.as_mut_ptr(), bt);
        _mm256_storeu_pd(vit.as_mut_ptr(), it);
        _mm256_storeu_pd(vb.as_mut_ptr(), bb);
        _mm256_storeu_pd(vib.as_mut_ptr(), ib);
        let mut f = Fold { xhi: f64::INFINITY, khi: usize::MAX, xb: f64::NEG_INFINITY, klo: usize::MAX };
        for l in 0..W {
            if vit[l] >= 0.0 {
                let k = vit[l] as usize;
                if vt[l] < f.xhi || (vt[l] == f.xhi && k < f.khi) {
                    (f.xhi, f.khi) = (vt[l], k);
                }
            }
            if vib[l] >= 0.0 {
                let k = vib[l] as usize;
                if vb[l] > f.xb || (vb[l] == f.xb && k < f.klo) {
                    (f.xb, f.klo) = (vb[l], k);
                }
            }
        }
        f
    }

    /// Points per block of [`block`]: the lanes of a register of f64.
    pub(super) const L: usize = W;
    /// Rows a set may have for [`block`] (a point's kept rows are a `u64`).
    pub(super) const MAX_ROWS: usize = 64;

    /// One block's result, per lane (four points).
    pub(super) type Block = super::Block<L>;

    /// All lanes set / none, per lane of a 4-bit mask (to blend by a mask
    /// that `_mm256_movemask_pd` gave).
    const LANE_MASKS: [[i64; L]; 16] = {
        let mut t = [[0; L]; 16];
        let mut b = 0;
        while b < 16 {
            let mut l = 0;
            while l < L {
                t[b][l] = if b & (1 << l) != 0 { -1 } else { 0 };
                l += 1;
            }
            b += 1;
        }
        t
    };

    #[inline(always)]
    unsafe fn lane_mask(bits: u8) -> __m256d {
        _mm256_loadu_pd(LANE_MASKS.get_unchecked(bits as usize).as_ptr() as *const f64)
    }

    /// Row `k` in every lane (as i64 bits), one load.
    const ROW_INDEX: [[i64; L]; MAX_ROWS] = {
        let mut t = [[0i64; L]; MAX_ROWS];
        let mut k = 0;
        while k < MAX_ROWS {
            t[k] = [k as i64; L];
            k += 1;
        }
        t
    };

    #[inline(always)]
    unsafe fn row_index(k: usize) -> __m256d {
        _mm256_loadu_pd(ROW_INDEX.get_unchecked(k).as_ptr() as *const f64)
    }

    #[inline(always)]
    unsafe fn bits(v: __m256d) -> u8 {
        _mm256_movemask_pd(v) as u8
    }

    /// A running lexicographic minimum of `(v, w)` over rows, first row at
    /// the minimum kept (strict comparisons), rows outside `ok` skipped.
    #[derive(Clone, Copy)]
    struct Lexi {
        v: __m256d,
        w: __m256d,
        /// Rows as i64 bits.
        row: __m256d,
    }

    impl Lexi {
        #[inline(always)]
        unsafe fn new() -> Lexi {
            let inf = _mm256_set1_pd(f64::INFINITY);
            Lexi { v: inf, w: inf, row: _mm256_castsi256_pd(_mm256_set1_epi64x(-1)) }
        }

        #[inline(always)]
        unsafe fn push(&mut self, ok: __m256d, v: __m256d, w: __m256d, k: __m256d) {
            let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(v, self.v);
            let eq = _mm256_cmp_pd::<_CMP_EQ_OQ>(v, self.v);
            let take = _mm256_and_pd(ok, _mm256_or_pd(lt, _mm256_and_pd(eq, _mm256_cmp_pd::<_CMP_LT_OQ>(w, self.w))));
            self.v = _mm256_blendv_pd(self.v, v, take);
            self.w = _mm256_blendv_pd(self.w, w, take);
            self.row = _mm256_blendv_pd(self.row, k, take);
        }
    }

    /// Points `i0 .. i0 + lanes` (`lanes <= 4`) of a set of `m` rows, one
    /// per lane: lines into the tables (entry `k * 4 + lane`), fold, prunes;
    /// the AVX-512 kernel's steps (see there) in four lanes. The rows of the
    /// four points are loaded four at a time from each point and transposed,
    /// so that row `k` of the four points fills one register (a gather per
    /// row and array, as in the AVX-512 kernel, was slower on an AMD Zen 3:
    /// docs/benchmarks.md).
    ///
    /// # Safety
    /// The CPU must have AVX2; the five row slices hold the whole set
    /// (`(i0 + lanes) * m` entries at least), `m <= MAX_ROWS`, and the
    /// tables `4 m` entries (`vals`: `16 m`; `lines`: `m`).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn block(rows: [&[f64]; 5], m: usize, i0: usize, lanes: usize, t: &mut SweepScratch) -> Block {
        debug_assert!((1..=L).contains(&lanes) && m <= MAX_ROWS);
        debug_assert!(rows.iter().all(|r| r.len() >= (i0 + lanes) * m));
        debug_assert!(t.pu.len() >= L * m && t.vals.len() >= 4 * L * m && t.lines.len() >= m);
        let zero = _mm256_setzero_pd();
        let ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        let sign = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
        let inf = _mm256_set1_pd(f64::INFINITY);
        let ninf = _mm256_set1_pd(f64::NEG_INFINITY);
        let one = _mm256_set1_pd(1.0);
        let xrel = _mm256_set1_pd(X_ONLY_REL);
        let erel = _mm256_set1_pd(EMPTY_REL);
        let live: u8 = ((1u32 << lanes) - 1) as u8;
        let len = rows.iter().map(|r| r.len()).min().unwrap_or(0);
        let (mut xhi, mut khi) = (inf, ones);
        let (mut xb, mut klo) = (ninf, ones);
        let mut not_plain = zero;
        let (mut any_u, mut any_l) = (0u8, 0u8);
        let (pu, qu, pl, ql) = (t.pu.as_mut_ptr(), t.qu.as_mut_ptr(), t.pl.as_mut_ptr(), t.ql.as_mut_ptr());
        // The rows with a line in some lane, in row order: the prunes run
        // over these only.
        let mut with_lines = [0u8; MAX_ROWS];
        let mut n_lines = 0;
        let mut k0 = 0;
        while k0 < m {
            let r = (m - k0).min(L);
            // Four rows of each point (fewer at the end of a point's rows,
            // by a masked load that reads nothing past them; dead lanes
            // read nothing), transposed into one register per row.
            let tail = _mm256_castpd_si256(lane_mask(((1u32 << r) - 1) as u8));
            // Where four points are live and four entries from row k0 of
            // the last one are inside the set, four plain loads (past a
            // point's last row they read the next point's first rows,
            // which no step uses): one test per chunk, not two per load.
            let plain_loads = lanes == L && (i0 + L - 1) * m + k0 + L <= len;
            let cols = |s: &[f64]| {
                let load = |l: usize| {
                    if plain_loads {
                        _mm256_loadu_pd(s.as_ptr().add((i0 + l) * m + k0))
                    } else if l >= lanes {
                        zero
                    } else if r == L {
                        _mm256_loadu_pd(s.as_ptr().add((i0 + l) * m + k0))
                    } else {
                        _mm256_maskload_pd(s.as_ptr().add((i0 + l) * m + k0), tail)
                    }
                };
                let (r0, r1, r2, r3) = (load(0), load(1), load(2), load(3));
                let (t0, t1) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (t2, t3) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                [
                    _mm256_permute2f128_pd::<0x20>(t0, t2),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                ]
            };
            let (ca, cb, cc, clo, chi) = (cols(rows[0]), cols(rows[1]), cols(rows[2]), cols(rows[3]), cols(rows[4]));
            for j in 0..r {
                let k = k0 + j;
                let (a, b, c, lo, hi) = (ca[j], cb[j], cc[j], clo[j], chi[j]);
                let finite =
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(_mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(a, b), c), zero), zero);
                let nan_bound = _mm256_cmp_pd::<_CMP_UNORD_Q>(lo, hi);
                let x_only =
                    _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_and_pd(a, abs), _mm256_mul_pd(xrel, _mm256_and_pd(b, abs)));
                let d = _mm256_blendv_pd(a, b, x_only);
                let inv = _mm256_div_pd(one, d);
                let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(d, zero);
                let ub = _mm256_blendv_pd(lo, hi, pos);
                let lb = _mm256_blendv_pd(hi, lo, pos);
                let up = _mm256_mul_pd(_mm256_sub_pd(ub, c), inv);
                let lp = _mm256_mul_pd(_mm256_sub_pd(c, lb), inv);
                let b_zero = _mm256_cmp_pd::<_CMP_EQ_OQ>(b, zero);
                let constant = _mm256_and_pd(x_only, b_zero);
                not_plain = _mm256_or_pd(not_plain, _mm256_or_pd(_mm256_andnot_pd(finite, ones), nan_bound));
                if bits(constant) != 0 {
                    let slack = _mm256_mul_pd(erel, _mm256_add_pd(one, _mm256_and_pd(c, abs)));
                    let violated = _mm256_or_pd(
                        _mm256_cmp_pd::<_CMP_GT_OQ>(c, _mm256_add_pd(hi, slack)),
                        _mm256_cmp_pd::<_CMP_LT_OQ>(c, _mm256_sub_pd(lo, slack)),
                    );
                    not_plain = _mm256_or_pd(not_plain, _mm256_and_pd(constant, violated));
                }
                let line = _mm256_andnot_pd(x_only, ones);
                let (mut ku, mut kl) = (0, 0);
                if bits(line) != 0 {
                    let wrong =
                        _mm256_or_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(up, ninf), _mm256_cmp_pd::<_CMP_EQ_OQ>(lp, ninf));
                    not_plain = _mm256_or_pd(not_plain, _mm256_and_pd(line, wrong));
                    ku = bits(_mm256_and_pd(line, _mm256_cmp_pd::<_CMP_LT_OQ>(up, inf)));
                    kl = bits(_mm256_and_pd(line, _mm256_cmp_pd::<_CMP_LT_OQ>(lp, inf)));
                    let q = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(b, sign), inv), zero);
                    let at = k * L;
                    _mm256_storeu_pd(pu.add(at), up);
                    _mm256_storeu_pd(pl.add(at), lp);
                    _mm256_storeu_pd(qu.add(at), q);
                    _mm256_storeu_pd(ql.add(at), _mm256_add_pd(_mm256_xor_pd(q, sign), zero));
                }
                *t.lines.get_unchecked_mut(k) = [ku, kl];
                *with_lines.get_unchecked_mut(n_lines) = k as u8;
                n_lines += (ku | kl != 0) as usize;
                any_u |= ku;
                any_l |= kl;
                let x_bound = _mm256_andnot_pd(b_zero, x_only);
                if bits(x_bound) != 0 {
                    let row = _mm256_castsi256_pd(_mm256_set1_epi64x(k as i64));
                    let lt = _mm256_and_pd(x_bound, _mm256_cmp_pd::<_CMP_LT_OQ>(up, xhi));
                    xhi = _mm256_blendv_pd(xhi, up, lt);
                    khi = _mm256_blendv_pd(khi, row, lt);
                    let nl = _mm256_xor_pd(lp, sign);
                    let gt = _mm256_and_pd(x_bound, _mm256_cmp_pd::<_CMP_GT_OQ>(nl, xb));
                    xb = _mm256_blendv_pd(xb, nl, gt);
                    klo = _mm256_blendv_pd(klo, row, gt);
                }
            }
            k0 += L;
        }
        let plain = live
            & !bits(not_plain)
            & bits(_mm256_cmp_pd::<_CMP_LT_OQ>(xb, inf))
            & bits(_mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_max_pd(xb, zero), xhi));
        let prune = plain & bits(_mm256_cmp_pd::<_CMP_LT_OQ>(xhi, inf));
        let mut slow = !plain & live;
        let (mut up, mut low) = ([0u64; L], [0u64; L]);
        if prune != 0 {
            let x0 = _mm256_blendv_pd(zero, xb, _mm256_cmp_pd::<_CMP_GT_OQ>(xb, zero));
            let x1 = xhi;
            let vals = t.vals.as_mut_ptr();
            let with_lines = &with_lines[..n_lines];
            // One side at a time (its running minima, the two ends and the
            // row's values fit AVX2's sixteen registers; both sides at once
            // spilled): `side` 0 the upper lines, 1 the lower ones.
            let minima = |side: usize, p: *const f64, q: *const f64| {
                let (mut b0, mut b1) = (Lexi::new(), Lexi::new());
                for &k in with_lines {
                    let k = k as usize;
                    let ok = *t.lines.get_unchecked(k).get_unchecked(side) & prune;
                    let at = k * L;
                    let (p, q) = (_mm256_loadu_pd(p.add(at)), _mm256_loadu_pd(q.add(at)));
                    let (v0, v1) = (_mm256_add_pd(p, _mm256_mul_pd(q, x0)), _mm256_add_pd(p, _mm256_mul_pd(q, x1)));
                    let (mask, row) = (lane_mask(ok), row_index(k));
                    b0.push(mask, v0, v1, row);
                    b1.push(mask, v1, v0, row);
                    let at = 4 * at + 2 * side * L;
                    _mm256_storeu_pd(vals.add(at), v0);
                    _mm256_storeu_pd(vals.add(at + L), v1);
                }
                (b0, b1)
            };
            let (u0, u1) = minima(0, pu, qu);
            let (l0, l1) = minima(1, pl, ql);
            // Every line below both best lines at the other end, and the
            // best lines themselves (a shift by the row -1 gives 0).
            let one_bit = _mm256_set1_epi64x(1);
            let shl = |r: __m256d| _mm256_sllv_epi64(one_bit, _mm256_castpd_si256(r));
            let mut keep_u = _mm256_or_si256(shl(u0.row), shl(u1.row));
            let mut keep_l = _mm256_or_si256(shl(l0.row), shl(l1.row));
            for &k in with_lines {
                let k = k as usize;
                let [lu, ll] = *t.lines.get_unchecked(k);
                let at = 4 * k * L;
                let (v0, v1) = (_mm256_loadu_pd(vals.add(at)), _mm256_loadu_pd(vals.add(at + L)));
                let (w0, w1) = (_mm256_loadu_pd(vals.add(at + 2 * L)), _mm256_loadu_pd(vals.add(at + 3 * L)));
                let bit = _mm256_castsi256_pd(shl(row_index(k)));
                let bu = _mm256_and_pd(
                    lane_mask(lu & prune),
                    _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(v1, u0.w), _mm256_cmp_pd::<_CMP_LT_OQ>(v0, u1.w)),
                );
                let bl = _mm256_and_pd(
                    lane_mask(ll & prune),
                    _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(w1, l0.w), _mm256_cmp_pd::<_CMP_LT_OQ>(w0, l1.w)),
                );
                keep_u = _mm256_or_si256(keep_u, _mm256_castpd_si256(_mm256_and_pd(bu, bit)));
                keep_l = _mm256_or_si256(keep_l, _mm256_castpd_si256(_mm256_and_pd(bl, bit)));
            }
            _mm256_storeu_si256(up.as_mut_ptr() as *mut __m256i, keep_u);
            _mm256_storeu_si256(low.as_mut_ptr() as *mut __m256i, keep_l);
            // A side with lines but no first minimum: all at +inf at both ends.
            let none = |r: __m256d| {
                bits(_mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_castpd_si256(r), _mm256_castpd_si256(ones))))
            };
            slow |= prune & ((any_u & none(u0.row)) | (any_l & none(l0.row)));
        }
        let (mut vhi, mut vkhi, mut vb, mut vklo) = ([0.0; L], [0i64; L], [0.0; L], [0i64; L]);
        _mm256_storeu_pd(vhi.as_mut_ptr(), xhi);
        _mm256_storeu_pd(vkhi.as_mut_ptr() as *mut f64, khi);
        _mm256_storeu_pd(vb.as_mut_ptr(), xb);
        _mm256_storeu_pd(vklo.as_mut_ptr() as *mut f64, klo);
        // Where x_hi is infinite every line is kept (no prune).
        super::keep_all(&t.lines[..m], plain & !prune, &mut up, &mut low);
        Block { xhi: vhi, xb: vb, khi: vkhi, klo: vklo, up, low, slow }
    }
}

/// The AVX-512 kernel: eight grid points at once, one per lane, for sets of
/// at most [`avx512::MAX_ROWS`] rows. Row `k` of the eight points is
/// gathered into one register, so every step is elementwise over points:
/// the lines of eq. (15), the x bounds of eqs. (13-14) folded as running
/// minima / maxima over the rows, and the prunes as running lexicographic
/// minima; no step reduces across a register, so a point's chain of
/// dependent steps is as short as its rows are many, and eight such chains
/// run side by side. The lines' tables are stored row by row (`k * 8 +
/// lane`) for the envelope code; the kept rows come back as one `u64` mask
/// per point.
///
/// The arithmetic is the AVX2 kernel's, operation for operation; a running
/// minimum by strict comparison keeps the first row at the minimum, which is
/// the other kernels' rule; so all kernels give the same bits (tested). The
/// one selection a running minimum cannot make from its `+inf` start (every
/// line of a point at `+inf` at both ends) sends that point to the
/// row-by-row builder.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use crate::space::polygon::{EMPTY_REL, X_ONLY_REL};
    use std::arch::x86_64::*;

    /// Lanes of a register: points per block.
    pub(super) const L: usize = super::BLOCK;
    /// Rows a set may have for this kernel (a point's kept rows are a `u64`).
    pub(super) const MAX_ROWS: usize = 64;

    /// One block's result, per lane (eight points).
    pub(super) type Block = super::Block<L>;

    /// The tables a block writes, each of `8 m` entries (`k * 8 + lane`):
    /// the lines (as `SweepScratch`) and their values at both ends.
    pub(super) struct Tables<'t> {
        pub(super) pu: &'t mut [f64],
        pub(super) qu: &'t mut [f64],
        pub(super) pl: &'t mut [f64],
        pub(super) ql: &'t mut [f64],
        /// Values of the upper / lower lines at `x0` and `x1` (the prune's).
        pub(super) vals: &'t mut [f64],
        /// Lanes where row `k` has an upper and a lower line; the other
        /// lanes' entries in the line and value tables are not lines.
        pub(super) lines: &'t mut [[u8; 2]],
    }

    /// `-v`, by the sign bit (also the small finish's, `small.rs`).
    #[inline(always)]
    pub(super) unsafe fn neg(v: __m512d) -> __m512d {
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(v), _mm512_set1_epi64(i64::MIN)))
    }

    /// A running lexicographic minimum of `(v, w)` over rows, first row at
    /// the minimum kept (strict comparisons), rows outside `ok` skipped.
    #[derive(Clone, Copy)]
    struct Lexi {
        v: __m512d,
        w: __m512d,
        row: __m512i,
    }

    impl Lexi {
        #[inline(always)]
        unsafe fn new() -> Lexi {
            let inf = _mm512_set1_pd(f64::INFINITY);
            Lexi { v: inf, w: inf, row: _mm512_set1_epi64(-1) }
        }

        #[inline(always)]
        unsafe fn push(&mut self, ok: __mmask8, v: __m512d, w: __m512d, k: __m512i) {
            let lt = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(ok, v, self.v);
            let eq = _mm512_mask_cmp_pd_mask::<_CMP_EQ_OQ>(ok, v, self.v);
            let take = lt | _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(eq, w, self.w);
            self.v = _mm512_mask_mov_pd(self.v, take, v);
            self.w = _mm512_mask_mov_pd(self.w, take, w);
            self.row = _mm512_mask_mov_epi64(self.row, take, k);
        }
    }

    /// Points `i0 .. i0 + lanes` (`lanes <= 8`) of a set of `m` rows:
    /// lines into the tables, fold, prunes.
    ///
    /// # Safety
    /// The CPU must have AVX-512F; the five row slices hold the whole set
    /// (`(i0 + lanes) * m` entries at least), `m <= MAX_ROWS`, and the
    /// tables `8 m` entries (`vals`: `32 m`; `lines`: `m`).
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn block(rows: [&[f64]; 5], m: usize, i0: usize, lanes: usize, t: Tables<'_>) -> Block {
        debug_assert!((1..=L).contains(&lanes) && m <= MAX_ROWS);
        debug_assert!(rows.iter().all(|r| r.len() >= (i0 + lanes) * m));
        debug_assert!(t.pu.len() >= L * m && t.vals.len() >= 4 * L * m && t.lines.len() >= m);
        let zero = _mm512_setzero_pd();
        let inf = _mm512_set1_pd(f64::INFINITY);
        let ninf = _mm512_set1_pd(f64::NEG_INFINITY);
        let one = _mm512_set1_pd(1.0);
        let xrel = _mm512_set1_pd(X_ONLY_REL);
        let erel = _mm512_set1_pd(EMPTY_REL);
        let live: __mmask8 = ((1u32 << lanes) - 1) as u8;
        let step: [i64; L] = std::array::from_fn(|l| (l * m) as i64);
        let offsets = _mm512_loadu_epi64(step.as_ptr());
        let base = i0 * m;
        // Running fold: smallest upper bound on x / largest lower bound,
        // with their rows (-1: none).
        let (mut xhi, mut khi) = (inf, _mm512_set1_epi64(-1));
        let (mut xb, mut klo) = (ninf, _mm512_set1_epi64(-1));
        let mut not_plain: __mmask8 = 0;
        // Lanes with an upper / a lower line in some row.
        let (mut any_u, mut any_l): (__mmask8, __mmask8) = (0, 0);
        for k in 0..m {
            // Dead lanes read as 0 <= 0 <= 0: x only, no bound.
            let gather = |s: &[f64]| _mm512_mask_i64gather_pd::<8>(zero, live, offsets, s.as_ptr().add(base + k));
            let (a, b, cc, lo, hi) =
                (gather(rows[0]), gather(rows[1]), gather(rows[2]), gather(rows[3]), gather(rows[4]));
            // Conservative tests, where a point that fails them goes to the
            // row-by-row builder (which gives the same result): a sum of
            // finite coefficients that overflows counts as not finite, and
            // a NaN `beta` beside `alpha = 0` (not finite) as a line.
            let finite =
                _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(_mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(a, b), cc), zero), zero);
            let nan_bound = _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(lo, hi);
            let x_only = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(_mm512_abs_pd(a), _mm512_mul_pd(xrel, _mm512_abs_pd(b)));
            let d = _mm512_mask_blend_pd(x_only, a, b);
            let inv = _mm512_div_pd(one, d);
            let pos = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(d, zero);
            let ub = _mm512_mask_blend_pd(pos, lo, hi);
            let lb = _mm512_mask_blend_pd(pos, hi, lo);
            let up = _mm512_mul_pd(_mm512_sub_pd(ub, cc), inv);
            let lp = _mm512_mul_pd(_mm512_sub_pd(cc, lb), inv);
            let b_zero = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(b, zero);
            let constant = x_only & b_zero;
            not_plain |= !finite | nan_bound;
            // Rows `lo <= gamma <= hi` (a joint that does not move makes
            // some): tested only where a lane has one.
            if constant != 0 {
                let slack = _mm512_mul_pd(erel, _mm512_add_pd(one, _mm512_abs_pd(cc)));
                let violated = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(cc, _mm512_add_pd(hi, slack))
                    | _mm512_cmp_pd_mask::<_CMP_LT_OQ>(cc, _mm512_sub_pd(lo, slack));
                not_plain |= constant & violated;
            }
            // The lines, where a lane has one (a row of a kind is mostly
            // a line at every point or at none, so the branches are
            // predicted); rows with none are not written, and not read.
            let line = !x_only;
            let (mut ku, mut kl) = (0, 0);
            if line != 0 {
                let wrong = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(up, ninf) | _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(lp, ninf);
                not_plain |= line & wrong;
                ku = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(line, up, inf);
                kl = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(line, lp, inf);
                let q = _mm512_add_pd(_mm512_mul_pd(neg(b), inv), zero);
                let at = k * L;
                // Stored in every lane; read only where `lines` has one.
                _mm512_storeu_pd(t.pu.as_mut_ptr().add(at), up);
                _mm512_storeu_pd(t.pl.as_mut_ptr().add(at), lp);
                _mm512_storeu_pd(t.qu.as_mut_ptr().add(at), q);
                _mm512_storeu_pd(t.ql.as_mut_ptr().add(at), _mm512_add_pd(neg(q), zero));
            }
            *t.lines.get_unchecked_mut(k) = [ku, kl];
            any_u |= ku;
            any_l |= kl;
            // Bounds on x. Starting from +inf / -inf, a strict comparison
            // admits only bounds below +inf / above -inf, never NaN (0 * inf
            // from a huge reciprocal), and keeps the first row at the extreme.
            let x_bound = x_only & !b_zero;
            if x_bound != 0 {
                let row = _mm512_set1_epi64(k as i64);
                let lt = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(x_bound, up, xhi);
                xhi = _mm512_mask_mov_pd(xhi, lt, up);
                khi = _mm512_mask_mov_epi64(khi, lt, row);
                let nl = neg(lp);
                let gt = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(x_bound, nl, xb);
                xb = _mm512_mask_mov_pd(xb, gt, nl);
                klo = _mm512_mask_mov_epi64(klo, gt, row);
            }
        }
        // `Fold::plain`, lane by lane.
        let plain = live
            & !not_plain
            & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(xb, inf)
            & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(_mm512_max_pd(xb, zero), xhi);
        // The prunes (`prune_lines`) where x_hi is finite, over
        // [max(x_lo, 0), x_hi].
        let prune = plain & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(xhi, inf);
        let mut slow = !plain & live;
        let (mut up, mut low) = ([0u64; L], [0u64; L]);
        if prune != 0 {
            let x0 = _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(xb, zero), zero, xb);
            let x1 = xhi;
            // Per side: the first lexicographic minimum of (value at x0,
            // value at x1) and that of (value at x1, value at x0).
            let (mut u0, mut u1, mut l0, mut l1) = (Lexi::new(), Lexi::new(), Lexi::new(), Lexi::new());
            let vals = t.vals.as_mut_ptr();
            for k in 0..m {
                let [lu, ll] = *t.lines.get_unchecked(k);
                let (ok_u, ok_l) = (lu & prune, ll & prune);
                if ok_u | ok_l == 0 {
                    continue;
                }
                let at = k * L;
                let row = _mm512_set1_epi64(k as i64);
                let (pu, qu) = (_mm512_loadu_pd(t.pu.as_ptr().add(at)), _mm512_loadu_pd(t.qu.as_ptr().add(at)));
                let (pl, ql) = (_mm512_loadu_pd(t.pl.as_ptr().add(at)), _mm512_loadu_pd(t.ql.as_ptr().add(at)));
                let (v0, v1) = (_mm512_add_pd(pu, _mm512_mul_pd(qu, x0)), _mm512_add_pd(pu, _mm512_mul_pd(qu, x1)));
                let (w0, w1) = (_mm512_add_pd(pl, _mm512_mul_pd(ql, x0)), _mm512_add_pd(pl, _mm512_mul_pd(ql, x1)));
                u0.push(ok_u, v0, v1, row);
                u1.push(ok_u, v1, v0, row);
                l0.push(ok_l, w0, w1, row);
                l1.push(ok_l, w1, w0, row);
                let at = 4 * at;
                _mm512_storeu_pd(vals.add(at), v0);
                _mm512_storeu_pd(vals.add(at + L), v1);
                _mm512_storeu_pd(vals.add(at + 2 * L), w0);
                _mm512_storeu_pd(vals.add(at + 3 * L), w1);
            }
            // Every line below both best lines at the other end, and the
            // best lines themselves (a shift by the row -1 gives 0).
            let none = _mm512_set1_epi64(-1);
            let ones = _mm512_set1_epi64(1);
            let mut keep_u = _mm512_or_si512(_mm512_sllv_epi64(ones, u0.row), _mm512_sllv_epi64(ones, u1.row));
            let mut keep_l = _mm512_or_si512(_mm512_sllv_epi64(ones, l0.row), _mm512_sllv_epi64(ones, l1.row));
            for k in 0..m {
                let [lu, ll] = *t.lines.get_unchecked(k);
                let (ok_u, ok_l) = (lu & prune, ll & prune);
                if ok_u | ok_l == 0 {
                    continue;
                }
                let at = 4 * k * L;
                let (v0, v1) = (_mm512_loadu_pd(vals.add(at)), _mm512_loadu_pd(vals.add(at + L)));
                let (w0, w1) = (_mm512_loadu_pd(vals.add(at + 2 * L)), _mm512_loadu_pd(vals.add(at + 3 * L)));
                let bit = _mm512_set1_epi64(1i64 << k);
                let bu = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(
                    _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(ok_u, v1, u0.w),
                    v0,
                    u1.w,
                );
                let bl = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(
                    _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(ok_l, w1, l0.w),
                    w0,
                    l1.w,
                );
                keep_u = _mm512_mask_or_epi64(keep_u, bu, keep_u, bit);
                keep_l = _mm512_mask_or_epi64(keep_l, bl, keep_l, bit);
            }
            _mm512_storeu_epi64(up.as_mut_ptr() as *mut i64, keep_u);
            _mm512_storeu_epi64(low.as_mut_ptr() as *mut i64, keep_l);
            // A side with lines but no first minimum: all at +inf at both ends.
            slow |= prune
                & ((any_u & _mm512_cmpeq_epi64_mask(u0.row, none)) | (any_l & _mm512_cmpeq_epi64_mask(l0.row, none)));
        }
        let (mut vhi, mut vkhi, mut vb, mut vklo) = ([0.0; L], [0i64; L], [0.0; L], [0i64; L]);
        _mm512_storeu_pd(vhi.as_mut_ptr(), xhi);
        _mm512_storeu_epi64(vkhi.as_mut_ptr(), khi);
        _mm512_storeu_pd(vb.as_mut_ptr(), xb);
        _mm512_storeu_epi64(vklo.as_mut_ptr(), klo);
        // Where x_hi is infinite every line is kept (no prune).
        super::keep_all(&t.lines[..m], plain & !prune, &mut up, &mut low);
        Block { xhi: vhi, xb: vb, khi: vkhi, klo: vklo, up, low, slow }
    }
}

/// One block's result, per lane, from either blocked kernel (`L` lanes).
#[cfg(target_arch = "x86_64")]
pub(super) struct Block<const L: usize> {
    /// The fold's bounds, lane by lane (stored from a register, to be
    /// loaded as one by the small finish).
    xhi: [f64; L],
    xb: [f64; L],
    /// Their rows (-1: none).
    khi: [i64; L],
    klo: [i64; L],
    /// The rows whose upper / lower lines are kept (`prune`, or every line
    /// where `x_hi` is infinite).
    up: [u64; L],
    low: [u64; L],
    /// Lanes for the row-by-row builder: rows not read plainly, x bounds
    /// that clash, or a prune a running minimum cannot decide.
    slow: u8,
}

/// A blocked kernel's kept rows where every line is kept (the lanes of
/// `lanes`): the rows whose entry in `lines` (per row, the lanes with an
/// upper and with a lower line) has the lane.
#[cfg(target_arch = "x86_64")]
fn keep_all(lines: &[[u8; 2]], lanes: u8, up: &mut [u64], low: &mut [u64]) {
    let mut all = lanes;
    while all != 0 {
        let l = all.trailing_zeros() as usize;
        all &= all - 1;
        for (k, &[lu, ll]) in lines.iter().enumerate() {
            up[l] |= u64::from((lu >> l) & 1) << k;
            low[l] |= u64::from((ll >> l) & 1) << k;
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl<const L: usize> Block<L> {
    /// Lane `l`'s fold, from its bounds and their rows (-1: none).
    fn fold(&self, l: usize) -> Fold {
        let row = |k: i64| if k < 0 { usize::MAX } else { k as usize };
        Fold { xhi: self.xhi[l], khi: row(self.khi[l]), xb: self.xb[l], klo: row(self.klo[l]) }
    }
}

/// What to produce at each point.
enum Out<'o> {
    Polygons { polygons: &'o mut [Polygon], x_max: &'o mut [f64] },
    MaxX(&'o mut [f64]),
}

/// The instruction set of a whole-set sweep's kernel (all give the same
/// bits; tested). Ordered: a limit of `Avx2` allows `Portable` and `Avx2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SweepKernel {
    /// The row-by-row builder at each point ([`PolygonBuilder::build`]).
    Portable,
    /// x86-64 AVX2: four points at once, one per lane, fold and prunes as
    /// running minima over the rows, and for the points whose chains keep
    /// at most two lines each, the envelopes, range and vertices too (sets
    /// of up to 64 rows; larger sets a point at a time, four rows per
    /// instruction).
    Avx2,
    /// x86-64 AVX-512F and CD: eight points at once, one per lane, fold and
    /// prunes as running minima over the rows, and for the points whose
    /// chains keep at most two lines each, the envelopes, range and
    /// vertices too; sets of more than 64 rows run the AVX2 kernel.
    Avx512,
}

impl SweepKernel {
    /// Whether this CPU runs `self`.
    fn runs_here(self) -> bool {
        match self {
            SweepKernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            SweepKernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            SweepKernel::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512cd")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The kernels this CPU runs, `Portable` first.
    pub fn available() -> Vec<SweepKernel> {
        [SweepKernel::Portable, SweepKernel::Avx2, SweepKernel::Avx512].into_iter().filter(|k| k.runs_here()).collect()
    }

    /// The best kernel this CPU runs no higher than `limit`, for sets of
    /// `m` rows.
    fn choose(limit: SweepKernel, m: usize) -> SweepKernel {
        let best = [SweepKernel::Avx512, SweepKernel::Avx2]
            .into_iter()
            .find(|&k| k <= limit && k.runs_here())
            .unwrap_or(SweepKernel::Portable);
        #[cfg(target_arch = "x86_64")]
        if best == SweepKernel::Avx512 && m > avx512::MAX_ROWS {
            return SweepKernel::Avx2;
        }
        let _ = m;
        best
    }
}

/// Points per block of the AVX-512 kernel (the lanes of a register of f64).
const BLOCK: usize = 8;

/// Row entries (points times rows) below which a sweep stays on one
/// thread, by default ([`PolygonBuilder::parallel_sweep_above`]). Handing
/// tasks to rayon's pool and waking its threads was measured at 50-120 us
/// per sweep on an Intel benchmark machine, which made 1000-point sets
/// (21 000 entries) no faster on two threads. On a two-core AMD EPYC VM
/// (`PATHDYN_SPLIT=3 cargo bench -p pathdyn-core --bench space`), a split
/// halved the fastest sweep from 200 points on, but the median ratio moved
/// within 0.6x-1.6x from run to run and size to size (1.0x twice at 1000
/// points):
/// the second core is shared with other guests. So the split stays for
/// sets where even a slow handover is small beside the work.
pub(super) const PARALLEL_MIN_ENTRIES: usize = 65536;

/// The sweep: points split into one contiguous run per thread of rayon's
/// pool where the set is large enough, each run with a builder of its own
/// (the points are independent, so the result does not depend on the
/// split). The error is that of the first point in grid order.
fn sweep(b: &mut PolygonBuilder, cs: &ConstraintSet, out: Out<'_>) -> Result<(), (usize, PolygonError)> {
    let kernel = SweepKernel::choose(b.sweep_limit, cs.m());
    let n = cs.points();
    let threads = if b.parallel_sweep { rayon::current_num_threads() } else { 1 };
    if threads < 2 || n < 2 || n * cs.m() < b.parallel_min_entries {
        return run(b, cs, kernel, out, 0..n);
    }
    use rayon::prelude::*;
    let chunk = n.div_ceil(threads);
    let fresh = || {
        let mut c = PolygonBuilder::new();
        (c.u_box, c.x_box, c.sweep_limit, c.parallel_sweep) = (b.u_box, b.x_box, b.sweep_limit, false);
        c
    };
    let results: Vec<Result<(), (usize, PolygonError)>> = match out {
        Out::Polygons { polygons, x_max } => polygons
            .par_chunks_mut(chunk)
            .zip(x_max.par_chunks_mut(chunk))
            .enumerate()
            .map(|(c, (polygons, x_max))| {
                let (i0, len) = (c * chunk, polygons.len());
                run(&mut fresh(), cs, kernel, Out::Polygons { polygons, x_max }, i0..i0 + len)
            })
            .collect(),
        Out::MaxX(x_max) => x_max
            .par_chunks_mut(chunk)
            .enumerate()
            .map(|(c, x)| {
                let i0 = c * chunk;
                let len = x.len();
                run(&mut fresh(), cs, kernel, Out::MaxX(x), i0..i0 + len)
            })
            .collect(),
    };
    // Runs are in grid order: the first error is the first point's.
    results.into_iter().find(|r| r.is_err()).unwrap_or(Ok(()))
}

/// Points `range` of the sweep, outputs indexed from the range's start.
fn run(
    b: &mut PolygonBuilder,
    cs: &ConstraintSet,
    kernel: SweepKernel,
    mut out: Out<'_>,
    range: std::ops::Range<usize>,
) -> Result<(), (usize, PolygonError)> {
    let mut t = std::mem::take(&mut b.sweep);
    let m = cs.m();
    // Points per block of a blocked kernel (1: a point at a time).
    let lanes_per_block = match kernel {
        SweepKernel::Avx512 => BLOCK,
        #[cfg(target_arch = "x86_64")]
        SweepKernel::Avx2 if m <= avx2::MAX_ROWS => avx2::L,
        _ => 1,
    };
    let blocks = lanes_per_block > 1;
    t.resize(if blocks { m * lanes_per_block } else { m.div_ceil(W) * W }, m, blocks);
    let i0 = range.start;
    let mut result = Ok(());
    match kernel {
        #[cfg(target_arch = "x86_64")]
        SweepKernel::Avx512 => {
            let mut sm = small::Small::<BLOCK>::new(m);
            let mut i = range.start;
            'blocks: while i < range.end {
                let lanes = (range.end - i).min(BLOCK);
                let rows = [&cs.alpha[..], &cs.beta, &cs.gamma, &cs.lo, &cs.hi];
                let tables = avx512::Tables {
                    pu: &mut t.pu,
                    qu: &mut t.qu,
                    pl: &mut t.pl,
                    ql: &mut t.ql,
                    vals: &mut t.vals,
                    lines: &mut t.lines,
                };
                // SAFETY: AVX-512F was detected and m <= 64 (`SweepKernel::choose`);
                // the row slices hold the whole set (`check`), the tables were
                // sized for blocks of this set just above.
                let blk = unsafe { avx512::block(rows, m, i, lanes, tables) };
                let (lines, set, verts) = small_args(&t, cs, &out);
                // SAFETY: AVX-512F and CD were detected; `lines` are the
                // tables the block was just computed with, for these points.
                unsafe { small::small_avx512(&blk, &lines, set, i, lanes, verts, &mut sm) };
                if let Err(e) = put_block(b, cs, &t, &blk, &sm, &mut out, i, lanes, i0) {
                    result = Err(e);
                    break 'blocks;
                }
                i += lanes;
            }
        }
        #[cfg(target_arch = "x86_64")]
        SweepKernel::Avx2 if blocks => {
            let mut sm = small::Small::<{ avx2::L }>::new(m);
            let mut i = range.start;
            'blocks4: while i < range.end {
                let lanes = (range.end - i).min(avx2::L);
                let rows = [&cs.alpha[..], &cs.beta, &cs.gamma, &cs.lo, &cs.hi];
                // SAFETY: AVX2 was detected and m <= 64 (`lanes_per_block`);
                // the row slices hold the whole set (`check`), the tables
                // were sized for blocks of four points of this set above.
                let blk = unsafe { avx2::block(rows, m, i, lanes, &mut t) };
                let (lines, set, verts) = small_args(&t, cs, &out);
                // SAFETY: AVX2 was detected; `lines` are the tables the block
                // was just computed with, for these points.
                unsafe { small::small_avx2(&blk, &lines, set, i, lanes, verts, &mut sm) };
                if let Err(e) = put_block(b, cs, &t, &blk, &sm, &mut out, i, lanes, i0) {
                    result = Err(e);
                    break 'blocks4;
                }
                i += lanes;
            }
        }
        _ => {
            for i in range {
                if let Err(e) = point(b, cs, &mut t, kernel, &mut out, i, i - i0) {
                    result = Err((i, e));
                    break;
                }
            }
        }
    }
    b.sweep = t;
    result
}

/// What the small finish reads besides the block: the line tables, the
/// set's `alpha` and `beta`, and whether to make vertices (polygons) or
/// only the MVC.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn small_args<'a>(
    t: &'a SweepScratch,
    cs: &'a ConstraintSet,
    out: &Out<'_>,
) -> (small::Lines<'a>, (&'a [f64], &'a [f64]), bool) {
    let lines = small::Lines { pu: &t.pu, qu: &t.qu, pl: &t.pl, ql: &t.ql };
    (lines, (&cs.alpha, &cs.beta), matches!(out, Out::Polygons { .. }))
}

/// The outputs of a blocked kernel's points `i .. i + lanes` (outputs
/// indexed from `i0`): the small finish's where it took a point, else the
/// row-by-row builder's for a slow lane, else the scalar finish's. The
/// first error stops the block.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn put_block<const L: usize>(
    b: &mut PolygonBuilder,
    cs: &ConstraintSet,
    t: &SweepScratch,
    blk: &Block<L>,
    sm: &small::Small<L>,
    out: &mut Out<'_>,
    i: usize,
    lanes: usize,
    i0: usize,
) -> Result<(), (usize, PolygonError)> {
    for l in 0..lanes {
        let r = if sm.done & (1 << l) != 0 {
            put_small(sm, l, out, i + l - i0);
            Ok(())
        } else if blk.slow & (1 << l) != 0 {
            row_by_row(b, cs, out, i + l, i + l - i0)
        } else {
            let kept = Kept::Mask([blk.up[l], blk.low[l]]);
            finish(b, cs, t, View { stride: L, lane: l }, blk.fold(l), kept, out, i + l, i + l - i0)
        };
        r.map_err(|e| (i + l, e))?;
    }
    Ok(())
}

/// How the kernel gave the lines each envelope keeps.
enum Kept {
    /// As bit masks of rows, upper then lower.
    Mask([u64; 2]),
    /// Not at all: every line in the tables goes through `prune_lines`.
    Prune,
}

/// Where row `k` of the point being finished sits in the tables.
#[derive(Clone, Copy)]
struct View {
    stride: usize,
    lane: usize,
}

impl View {
    #[inline(always)]
    fn at(self, k: usize) -> usize {
        k * self.stride + self.lane
    }
}

/// One point on the AVX2 kernel (or the row-by-row builder): fold, lines,
/// then `finish`.
#[inline(always)]
// Without x86_64 every point takes the row-by-row builder's early return.
#[cfg_attr(not(target_arch = "x86_64"), allow(unreachable_code, unused_variables))]
fn point(
    b: &mut PolygonBuilder,
    cs: &ConstraintSet,
    t: &mut SweepScratch,
    kernel: SweepKernel,
    out: &mut Out<'_>,
    i: usize,
    slot: usize,
) -> Result<(), PolygonError> {
    let m = cs.m();
    let g = i * m..(i + 1) * m;
    let rows = [&cs.alpha[g.clone()], &cs.beta[g.clone()], &cs.gamma[g.clone()], &cs.lo[g.clone()], &cs.hi[g]];
    let f = match kernel {
        // SAFETY: AVX2 was detected; the rows hold m entries, the tables m
        // rounded up to 4 (`run`).
        #[cfg(target_arch = "x86_64")]
        SweepKernel::Avx2 => unsafe { avx2::read_point(rows, t) },
        // The row-by-row builder is the portable build of these steps (and
        // the only kernel `choose` gives off x86-64).
        _ => return row_by_row(b, cs, out, i, slot),
    };
    if !f.plain() {
        return row_by_row(b, cs, out, i, slot);
    }
    finish(b, cs, t, View { stride: 1, lane: 0 }, f, Kept::Prune, out, i, slot)
}

/// A point whose rows read plainly, from its fold and its lines in the
/// tables: the kept lines, then the row-by-row builder's envelope, range and
/// vertex code.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn finish(
    b: &mut PolygonBuilder,
    cs: &ConstraintSet,
    t: &SweepScratch,
    view: View,
    f: Fold,
    kept: Kept,
    out: &mut Out<'_>,
    i: usize,
    slot: usize,
) -> Result<(), PolygonError> {
    let m = cs.m();
    let Fold { xhi, khi, xb, klo } = f;
    let (alpha, beta) = (&cs.alpha[i * m..(i + 1) * m], &cs.beta[i * m..(i + 1) * m]);
    let (xlo, xlo_tag) = if xb > 0.0 {
        (xb, EdgeTag::Row { row: klo, side: if beta[klo] > 0.0 { Side::Lower } else { Side::Upper } })
    } else {
        (0.0, EdgeTag::XMin)
    };
    let xhi_tag = if khi == usize::MAX {
        EdgeTag::Clip
    } else {
        EdgeTag::Row { row: khi, side: if beta[khi] > 0.0 { Side::Upper } else { Side::Lower } }
    };
    let side = |k: usize, up: bool| LineTag::row(k, (alpha[k] > 0.0) == up);
    let u_box = b.u_box;
    for (c, (p, q, lines, is_up)) in
        [(&t.pu, &t.qu, &mut b.up, true), (&t.pl, &t.ql, &mut b.low, false)].into_iter().enumerate()
    {
        lines.clear();
        match kept {
            Kept::Mask(bits) => {
                let mut bits = bits[c];
                while bits != 0 {
                    let k = bits.trailing_zeros() as usize;
                    lines.push(Line { p: p[view.at(k)], q: q[view.at(k)], tag: side(k, is_up) });
                    bits &= bits - 1;
                }
            }
            Kept::Prune => {
                debug_assert!(view.stride == 1);
                chain_lines_portable(&p[..m], &q[..m], xlo, xhi, lines, &|k| side(k, is_up))
            }
        }
        if lines.is_empty() {
            lines.push(Line { p: u_box, q: 0.0, tag: LineTag::CLIP });
        }
    }
    let pr = b.envelopes(super::polygon::Prepared { xlo, xlo_tag, xhi, xhi_tag });
    let r = b.range(&pr)?;
    match out {
        Out::Polygons { polygons, x_max } => {
            x_max[slot] = b.assemble(&pr, r, &mut polygons[slot]);
        }
        Out::MaxX(x) => {
            x[slot] = pr.mvc(r.xb);
        }
    }
    Ok(())
}

/// A point the small finish did (`small.rs`): its MVC, and its vertices and
/// edges from the candidates, as `assemble` puts them (runs of equal
/// vertices merged, the cycle closed).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn put_small<const L: usize>(sm: &small::Small<L>, l: usize, out: &mut Out<'_>, slot: usize) {
    let poly = match out {
        Out::MaxX(x) => {
            x[slot] = sm.xb[l];
            return;
        }
        Out::Polygons { polygons, x_max } => {
            x_max[slot] = sm.xb[l];
            &mut polygons[slot]
        }
    };
    let edge = |w: i64| {
        if w == small::XMIN {
            EdgeTag::XMin
        } else {
            EdgeTag::Row { row: (w >> 1) as usize, side: if w & 1 == 0 { Side::Upper } else { Side::Lower } }
        }
    };
    poly.vertices.clear();
    poly.edges.clear();
    poly.vertices.reserve(small::SLOTS);
    poly.edges.reserve(small::SLOTS);
    let vs = &mut poly.vertices.spare_capacity_mut()[..small::SLOTS];
    let es = &mut poly.edges.spare_capacity_mut()[..small::SLOTS];
    // Without a branch per candidate: each goes to its place, a candidate
    // that is no vertex to the last entry, before any vertex there.
    for j in 0..small::SLOTS {
        let at = sm.at[j][l] as usize;
        vs[at].write([sm.u[j][l], sm.x[j][l]]);
        es[at].write(edge(sm.word[j][l]));
    }
    // SAFETY: both were empty; the n vertices went to entries 0..n, each
    // with its edge, within the reserved capacity.
    unsafe {
        poly.vertices.set_len(sm.n[l] as usize);
        poly.edges.set_len(sm.n[l] as usize);
    }
    poly.unbounded = false;
}

#[cold]
#[inline(never)]
fn row_by_row(
    b: &mut PolygonBuilder,
    cs: &ConstraintSet,
    out: &mut Out<'_>,
    i: usize,
    slot: usize,
) -> Result<(), PolygonError> {
    match out {
        Out::Polygons { polygons, x_max } => {
            x_max[slot] = b.build(&cs.rows(i), &mut polygons[slot])?;
        }
        Out::MaxX(x) => x[slot] = b.max_x(&cs.rows(i))?,
    }
    Ok(())
}

impl PolygonBuilder {
    /// The kernel whole-set sweeps of `m` rows run here: the best this CPU
    /// has within the limit ([`PolygonBuilder::limit_sweep_kernel`]).
    pub fn sweep_kernel(&self, m: usize) -> SweepKernel {
        SweepKernel::choose(self.sweep_limit, m)
    }

    /// Run whole-set sweeps on no kernel above `limit` (default: the
    /// best; for tests and benchmarks, as all give the same bits).
    pub fn limit_sweep_kernel(&mut self, limit: SweepKernel) {
        self.sweep_limit = limit;
    }

    /// Let large whole-set sweeps use rayon's threads (the default) or keep
    /// them on the calling thread (for callers that run many sets in
    /// parallel themselves).
    pub fn parallel_sweep(&mut self, yes: bool) {
        self.parallel_sweep = yes;
    }

    /// Split sweeps across threads only from `entries` row entries (points
    /// times rows) on. The default, 65 536, keeps sets whose work is small
    /// beside a slow handover to the pool on one thread; where the split
    /// pays depends on the machine and its load: `PATHDYN_SPLIT=3 cargo
    /// bench -p pathdyn-core --bench space` measures it (docs/benchmarks.md).
    /// 0 splits every set of two points or more (tests use that).
    pub fn parallel_sweep_above(&mut self, entries: usize) {
        self.parallel_min_entries = entries;
    }

    /// The polygon and its largest x (the maximum velocity curve squared,
    /// eq. 14) at every grid point of `cs`, into `polygons[i]` and
    /// `x_max[i]` (both of length N; the polygons' vectors are reused): the
    /// same result as [`PolygonBuilder::build`] at each point, bit for bit.
    /// The first point without a polygon stops the sweep: `Err((i, why))`.
    ///
    /// # Panics
    /// If the arrays of `cs` do not hold N*m entries or the outputs N.
    pub fn build_set(
        &mut self,
        cs: &ConstraintSet,
        polygons: &mut [Polygon],
        x_max: &mut [f64],
    ) -> Result<(), (usize, PolygonError)> {
        assert!(polygons.len() == x_max.len(), "build_set: {} polygons for {} x_max", polygons.len(), x_max.len());
        check(cs, x_max.len());
        sweep(self, cs, Out::Polygons { polygons, x_max })
    }

    /// The largest admissible x (eq. 14) at every grid point of `cs` into
    /// `x_max` (length N): [`PolygonBuilder::max_x`] at each point, bit for
    /// bit. The first point without a polygon stops the sweep.
    ///
    /// # Panics
    /// As [`PolygonBuilder::build_set`].
    pub fn max_x_set(&mut self, cs: &ConstraintSet, x_max: &mut [f64]) -> Result<(), (usize, PolygonError)> {
        check(cs, x_max.len());
        sweep(self, cs, Out::MaxX(x_max))
    }
}

fn check(cs: &ConstraintSet, outputs: usize) {
    let len = cs.points() * cs.m();
    let shaped = [&cs.alpha, &cs.beta, &cs.gamma, &cs.lo, &cs.hi].iter().all(|v| v.len() == len);
    assert!(shaped, "constraint set arrays must hold N*m = {len} entries");
    assert!(outputs == cs.points(), "{outputs} outputs for {} grid points", cs.points());
}
