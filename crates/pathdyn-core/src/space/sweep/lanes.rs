//! The lane-wise operations the vector finish (`small.rs`) is written in,
//! for the two blocked kernels: AVX-512 (eight points, masks in k
//! registers, `u8`) and AVX2 (four points, masks as vectors of all-ones /
//! all-zeros lanes, [`M4`]). The finish is one generic function over
//! [`Lanes`], so both kernels run the same steps; only these primitives
//! differ, one or two instructions each.
//!
//! Every method is `#[inline(always)]` and carries no target feature of its
//! own: it is inlined into the finish's entry point, which enables the
//! kernel's features (the pattern of the kernels' own helpers). Calling
//! them anywhere else is unsound on a CPU without the features, hence the
//! `unsafe` on each.

use std::arch::x86_64::*;
use std::ops::{BitAnd, BitOr, BitXor, Not};

/// Comparison predicates (those of `_mm256_cmp_pd` / `_mm512_cmp_pd_mask`).
pub(super) const LT: i32 = _CMP_LT_OQ;
pub(super) const LE: i32 = _CMP_LE_OQ;
pub(super) const GT: i32 = _CMP_GT_OQ;
pub(super) const GE: i32 = _CMP_GE_OQ;
pub(super) const NEQ: i32 = _CMP_NEQ_UQ;

/// `L` lanes of f64 (`F`), of i64 (`I`) and of masks (`M`); the AVX-512
/// names (`mask_mov`, `blend`) keep their meaning: `blend(m, a, b)` is `b`
/// where `m`, else `a`.
///
/// # Safety
/// Implementations may only be used on a CPU with their instruction set.
pub(super) unsafe trait Lanes<const L: usize> {
    type F: Copy;
    type I: Copy;
    type M: Copy + BitAnd<Output = Self::M> + BitOr<Output = Self::M> + BitXor<Output = Self::M> + Not<Output = Self::M>;

    unsafe fn none() -> Self::M;
    unsafe fn all() -> Self::M;
    /// Lanes `0 .. n`.
    unsafe fn first(n: usize) -> Self::M;
    unsafe fn any(m: Self::M) -> bool;
    unsafe fn bits(m: Self::M) -> u8;
    /// The mask whose lane `l` is bit `l` of `b`.
    unsafe fn from_bits(b: u8) -> Self::M;

    unsafe fn splat(v: f64) -> Self::F;
    unsafe fn load(p: &[f64; L]) -> Self::F;
    unsafe fn store(p: &mut [f64; L], v: Self::F);
    unsafe fn add(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn sub(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn mul(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn div(a: Self::F, b: Self::F) -> Self::F;
    /// `a / b` where `m`, else `src`.
    unsafe fn mask_div(src: Self::F, m: Self::M, a: Self::F, b: Self::F) -> Self::F;
    unsafe fn abs(a: Self::F) -> Self::F;
    /// `-a`, by the sign bit.
    unsafe fn neg(a: Self::F) -> Self::F;
    unsafe fn cmp<const P: i32>(a: Self::F, b: Self::F) -> Self::M;
    unsafe fn blend(m: Self::M, a: Self::F, b: Self::F) -> Self::F;

    unsafe fn splat_i(v: i64) -> Self::I;
    unsafe fn load_i(p: &[i64; L]) -> Self::I;
    unsafe fn store_i(p: &mut [i64; L], v: Self::I);
    unsafe fn add_i(a: Self::I, b: Self::I) -> Self::I;
    /// `2 a`, and `2 a + 1` where `m` (an edge word from a row).
    unsafe fn word(a: Self::I, m: Self::M) -> Self::I;
    /// `a + 1` where `m`, and `a - 1` where `m`.
    unsafe fn inc(a: Self::I, m: Self::M) -> Self::I;
    unsafe fn dec(a: Self::I, m: Self::M) -> Self::I;
    unsafe fn gt_i(a: Self::I, b: Self::I) -> Self::M;
    unsafe fn eq_i(a: Self::I, b: Self::I) -> Self::M;
    unsafe fn blend_i(m: Self::M, a: Self::I, b: Self::I) -> Self::I;
    /// `f64::total_cmp`'s key: the bits as a signed integer, all but the
    /// sign flipped where negative.
    unsafe fn key(v: Self::F) -> Self::I;

    /// `t[idx[l] * L + l]` in lane `l` where `m`, else 0: row `idx` of a
    /// table stored row by row (`k * L + lane`).
    unsafe fn gather_table(m: Self::M, idx: Self::I, t: &[f64]) -> Self::F;
    /// `t[base[l] + idx[l]]` where `m`, else 0.
    unsafe fn gather_at(m: Self::M, base: Self::I, idx: Self::I, t: &[f64]) -> Self::F;
    /// Of each lane's kept rows (a `u64` mask): whether they are one or
    /// two, whether two, and the rows of the first and the second (any
    /// value where there is none).
    unsafe fn two_rows(masks: &[u64; L]) -> (Self::M, Self::M, Self::I, Self::I);
}

/// The AVX-512F and CD lanes.
pub(super) struct Avx512;

unsafe impl Lanes<8> for Avx512 {
    type F = __m512d;
    type I = __m512i;
    type M = __mmask8;

    #[inline(always)]
    unsafe fn none() -> u8 {
        0
    }
    #[inline(always)]
    unsafe fn all() -> u8 {
        0xff
    }
    #[inline(always)]
    unsafe fn first(n: usize) -> u8 {
        ((1u32 << n) - 1) as u8
    }
    #[inline(always)]
    unsafe fn any(m: u8) -> bool {
        m != 0
    }
    #[inline(always)]
    unsafe fn bits(m: u8) -> u8 {
        m
    }
    #[inline(always)]
    unsafe fn from_bits(b: u8) -> u8 {
        b
    }
    #[inline(always)]
    unsafe fn splat(v: f64) -> __m512d {
        _mm512_set1_pd(v)
    }
    #[inline(always)]
    unsafe fn load(p: &[f64; 8]) -> __m512d {
        _mm512_loadu_pd(p.as_ptr())
    }
    #[inline(always)]
    unsafe fn store(p: &mut [f64; 8], v: __m512d) {
        _mm512_storeu_pd(p.as_mut_ptr(), v)
    }
    #[inline(always)]
    unsafe fn add(a: __m512d, b: __m512d) -> __m512d {
        _mm512_add_pd(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m512d, b: __m512d) -> __m512d {
        _mm512_sub_pd(a, b)
    }
    #[inline(always)]
    unsafe fn mul(a: __m512d, b: __m512d) -> __m512d {
        _mm512_mul_pd(a, b)
    }
    #[inline(always)]
    unsafe fn div(a: __m512d, b: __m512d) -> __m512d {
        _mm512_div_pd(a, b)
    }
    #[inline(always)]
    unsafe fn mask_div(src: __m512d, m: u8, a: __m512d, b: __m512d) -> __m512d {
        _mm512_mask_div_pd(src, m, a, b)
    }
    #[inline(always)]
    unsafe fn abs(a: __m512d) -> __m512d {
        _mm512_abs_pd(a)
    }
    #[inline(always)]
    unsafe fn neg(a: __m512d) -> __m512d {
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(i64::MIN)))
    }
    #[inline(always)]
    unsafe fn cmp<const P: i32>(a: __m512d, b: __m512d) -> u8 {
        _mm512_cmp_pd_mask::<P>(a, b)
    }
    #[inline(always)]
    unsafe fn blend(m: u8, a: __m512d, b: __m512d) -> __m512d {
        _mm512_mask_blend_pd(m, a, b)
    }
    #[inline(always)]
    unsafe fn splat_i(v: i64) -> __m512i {
        _mm512_set1_epi64(v)
    }
    #[inline(always)]
    unsafe fn load_i(p: &[i64; 8]) -> __m512i {
        _mm512_loadu_epi64(p.as_ptr())
    }
    #[inline(always)]
    unsafe fn store_i(p: &mut [i64; 8], v: __m512i) {
        _mm512_storeu_epi64(p.as_mut_ptr(), v)
    }
    #[inline(always)]
    unsafe fn add_i(a: __m512i, b: __m512i) -> __m512i {
        _mm512_add_epi64(a, b)
    }
    #[inline(always)]
    unsafe fn word(a: __m512i, m: u8) -> __m512i {
        let w = _mm512_slli_epi64::<1>(a);
        _mm512_mask_or_epi64(w, m, w, _mm512_set1_epi64(1))
    }
    #[inline(always)]
    unsafe fn inc(a: __m512i, m: u8) -> __m512i {
        _mm512_mask_add_epi64(a, m, a, _mm512_set1_epi64(1))
    }
    #[inline(always)]
    unsafe fn dec(a: __m512i, m: u8) -> __m512i {
        _mm512_mask_sub_epi64(a, m, a, _mm512_set1_epi64(1))
    }
    #[inline(always)]
    unsafe fn gt_i(a: __m512i, b: __m512i) -> u8 {
        _mm512_cmpgt_epi64_mask(a, b)
    }
    #[inline(always)]
    unsafe fn eq_i(a: __m512i, b: __m512i) -> u8 {
        _mm512_cmpeq_epi64_mask(a, b)
    }
    #[inline(always)]
    unsafe fn blend_i(m: u8, a: __m512i, b: __m512i) -> __m512i {
        _mm512_mask_blend_epi64(m, a, b)
    }
    #[inline(always)]
    unsafe fn key(v: __m512d) -> __m512i {
        let b = _mm512_castpd_si512(v);
        _mm512_xor_si512(b, _mm512_srli_epi64::<1>(_mm512_srai_epi64::<63>(b)))
    }
    #[inline(always)]
    unsafe fn gather_table(m: u8, idx: __m512i, t: &[f64]) -> __m512d {
        let at = _mm512_add_epi64(_mm512_slli_epi64::<3>(idx), _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0));
        _mm512_mask_i64gather_pd::<8>(_mm512_setzero_pd(), m, at, t.as_ptr())
    }
    #[inline(always)]
    unsafe fn gather_at(m: u8, base: __m512i, idx: __m512i, t: &[f64]) -> __m512d {
        _mm512_mask_i64gather_pd::<8>(_mm512_setzero_pd(), m, _mm512_add_epi64(base, idx), t.as_ptr())
    }
    #[inline(always)]
    unsafe fn two_rows(masks: &[u64; 8]) -> (u8, u8, __m512i, __m512i) {
        // The mask without its lowest bit has at most one; the indices by
        // trailing zeros (63 - the leading zeros of the lowest bit).
        let one = _mm512_set1_epi64(1);
        let m = _mm512_loadu_epi64(masks.as_ptr() as *const i64);
        let rest = _mm512_and_si512(m, _mm512_sub_epi64(m, one));
        let short = _mm512_test_epi64_mask(m, m) & !_mm512_test_epi64_mask(rest, _mm512_sub_epi64(rest, one));
        let tz = |v: __m512i| {
            let low = _mm512_and_si512(v, _mm512_sub_epi64(_mm512_setzero_si512(), v));
            _mm512_sub_epi64(_mm512_set1_epi64(63), _mm512_lzcnt_epi64(low))
        };
        (short, _mm512_test_epi64_mask(rest, rest), tz(m), tz(rest))
    }
}

/// An AVX2 lane mask: each lane all ones or all zeros.
#[derive(Clone, Copy)]
pub(super) struct M4(__m256i);

// The operators run only where an `M4` exists, which only the AVX2 lanes'
// own (unsafe) methods make.
impl BitAnd for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitand(self, o: M4) -> M4 {
        unsafe { M4(_mm256_and_si256(self.0, o.0)) }
    }
}
impl BitOr for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitor(self, o: M4) -> M4 {
        unsafe { M4(_mm256_or_si256(self.0, o.0)) }
    }
}
impl BitXor for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitxor(self, o: M4) -> M4 {
        unsafe { M4(_mm256_xor_si256(self.0, o.0)) }
    }
}
impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        unsafe { M4(_mm256_xor_si256(self.0, _mm256_set1_epi64x(-1))) }
    }
}

/// The AVX2 lanes.
pub(super) struct Avx2;

impl Avx2 {
    #[inline(always)]
    unsafe fn pd(m: M4) -> __m256d {
        _mm256_castsi256_pd(m.0)
    }
    #[inline(always)]
    unsafe fn m(v: __m256d) -> M4 {
        M4(_mm256_castpd_si256(v))
    }
}

unsafe impl Lanes<4> for Avx2 {
    type F = __m256d;
    type I = __m256i;
    type M = M4;

    #[inline(always)]
    unsafe fn none() -> M4 {
        M4(_mm256_setzero_si256())
    }
    #[inline(always)]
    unsafe fn all() -> M4 {
        M4(_mm256_set1_epi64x(-1))
    }
    #[inline(always)]
    unsafe fn first(n: usize) -> M4 {
        let n = n as i64;
        M4(_mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_set_epi64x(3, 2, 1, 0)))
    }
    #[inline(always)]
    unsafe fn any(m: M4) -> bool {
        _mm256_testz_si256(m.0, m.0) == 0
    }
    #[inline(always)]
    unsafe fn bits(m: M4) -> u8 {
        _mm256_movemask_pd(Self::pd(m)) as u8
    }
    #[inline(always)]
    unsafe fn from_bits(b: u8) -> M4 {
        let lane_bit = _mm256_set_epi64x(8, 4, 2, 1);
        M4(_mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(i64::from(b)), lane_bit), lane_bit))
    }
    #[inline(always)]
    unsafe fn splat(v: f64) -> __m256d {
        _mm256_set1_pd(v)
    }
    #[inline(always)]
    unsafe fn load(p: &[f64; 4]) -> __m256d {
        _mm256_loadu_pd(p.as_ptr())
    }
    #[inline(always)]
    unsafe fn store(p: &mut [f64; 4], v: __m256d) {
        _mm256_storeu_pd(p.as_mut_ptr(), v)
    }
    #[inline(always)]
    unsafe fn add(a: __m256d, b: __m256d) -> __m256d {
        _mm256_add_pd(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m256d, b: __m256d) -> __m256d {
        _mm256_sub_pd(a, b)
    }
    #[inline(always)]
    unsafe fn mul(a: __m256d, b: __m256d) -> __m256d {
        _mm256_mul_pd(a, b)
    }
    #[inline(always)]
    unsafe fn div(a: __m256d, b: __m256d) -> __m256d {
        _mm256_div_pd(a, b)
    }
    #[inline(always)]
    unsafe fn mask_div(src: __m256d, m: M4, a: __m256d, b: __m256d) -> __m256d {
        // The other lanes' quotients (any value, no trap) are dropped.
        _mm256_blendv_pd(src, _mm256_div_pd(a, b), Self::pd(m))
    }
    #[inline(always)]
    unsafe fn abs(a: __m256d) -> __m256d {
        _mm256_and_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)))
    }
    #[inline(always)]
    unsafe fn neg(a: __m256d) -> __m256d {
        _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN)))
    }
    #[inline(always)]
    unsafe fn cmp<const P: i32>(a: __m256d, b: __m256d) -> M4 {
        Self::m(_mm256_cmp_pd::<P>(a, b))
    }
    #[inline(always)]
    unsafe fn blend(m: M4, a: __m256d, b: __m256d) -> __m256d {
        _mm256_blendv_pd(a, b, Self::pd(m))
    }
    #[inline(always)]
    unsafe fn splat_i(v: i64) -> __m256i {
        _mm256_set1_epi64x(v)
    }
    #[inline(always)]
    unsafe fn load_i(p: &[i64; 4]) -> __m256i {
        _mm256_loadu_si256(p.as_ptr() as *const __m256i)
    }
    #[inline(always)]
    unsafe fn store_i(p: &mut [i64; 4], v: __m256i) {
        _mm256_storeu_si256(p.as_mut_ptr() as *mut __m256i, v)
    }
    #[inline(always)]
    unsafe fn add_i(a: __m256i, b: __m256i) -> __m256i {
        _mm256_add_epi64(a, b)
    }
    #[inline(always)]
    unsafe fn word(a: __m256i, m: M4) -> __m256i {
        // The mask is -1 where set: 2a - (-1).
        _mm256_sub_epi64(_mm256_slli_epi64::<1>(a), m.0)
    }
    #[inline(always)]
    unsafe fn inc(a: __m256i, m: M4) -> __m256i {
        _mm256_sub_epi64(a, m.0)
    }
    #[inline(always)]
    unsafe fn dec(a: __m256i, m: M4) -> __m256i {
        _mm256_add_epi64(a, m.0)
    }
    #[inline(always)]
    unsafe fn gt_i(a: __m256i, b: __m256i) -> M4 {
        M4(_mm256_cmpgt_epi64(a, b))
    }
    #[inline(always)]
    unsafe fn eq_i(a: __m256i, b: __m256i) -> M4 {
        M4(_mm256_cmpeq_epi64(a, b))
    }
    #[inline(always)]
    unsafe fn blend_i(m: M4, a: __m256i, b: __m256i) -> __m256i {
        _mm256_castpd_si256(_mm256_blendv_pd(_mm256_castsi256_pd(a), _mm256_castsi256_pd(b), Self::pd(m)))
    }
    #[inline(always)]
    unsafe fn key(v: __m256d) -> __m256i {
        // No 64-bit arithmetic shift in AVX2: the sign spread by a compare.
        let b = _mm256_castpd_si256(v);
        let negative = _mm256_cmpgt_epi64(_mm256_setzero_si256(), b);
        _mm256_xor_si256(b, _mm256_srli_epi64::<1>(negative))
    }
    #[inline(always)]
    unsafe fn gather_table(m: M4, idx: __m256i, t: &[f64]) -> __m256d {
        let at = _mm256_add_epi64(_mm256_slli_epi64::<2>(idx), _mm256_set_epi64x(3, 2, 1, 0));
        _mm256_mask_i64gather_pd::<8>(_mm256_setzero_pd(), t.as_ptr(), at, Self::pd(m))
    }
    #[inline(always)]
    unsafe fn gather_at(m: M4, base: __m256i, idx: __m256i, t: &[f64]) -> __m256d {
        // (Four scalar loads were slower on a Zen 3: docs/benchmarks.md.)
        _mm256_mask_i64gather_pd::<8>(_mm256_setzero_pd(), t.as_ptr(), _mm256_add_epi64(base, idx), Self::pd(m))
    }
    #[inline(always)]
    unsafe fn two_rows(masks: &[u64; 4]) -> (M4, M4, __m256i, __m256i) {
        // No vector leading-zero count in AVX2: four scalar ones.
        let rest: [u64; 4] = std::array::from_fn(|l| masks[l] & masks[l].wrapping_sub(1));
        let flag = |b: bool| -(b as i64);
        let short: [i64; 4] = std::array::from_fn(|l| flag(masks[l] != 0 && rest[l] & rest[l].wrapping_sub(1) == 0));
        let two: [i64; 4] = std::array::from_fn(|l| flag(rest[l] != 0));
        let k1: [i64; 4] = std::array::from_fn(|l| masks[l].trailing_zeros() as i64);
        let k2: [i64; 4] = std::array::from_fn(|l| rest[l].trailing_zeros() as i64);
        (M4(Self::load_i(&short)), M4(Self::load_i(&two)), Self::load_i(&k1), Self::load_i(&k2))
    }
}
