//! Lane arithmetic: [`LANES`] f64 values processed together, one per grid
//! point, so that a sweep over a path runs the same instructions on several
//! points at once (SIMD across points, not inside one small recursion).
//!
//! The types are plain arrays with element-wise operators written as loops
//! of fixed length; LLVM turns them into vector instructions (two lanes per
//! SSE2 instruction by default, four per AVX2 instruction where
//! [`crate::robot::batch`] dispatches to a kernel compiled for it). No
//! fused multiply-add is used, so every lane computes exactly what the same
//! sequence of scalar operations would, whichever instruction set runs it.
//!
//! [`sin_cos`] is written here because no maintained crate offers a sine and
//! cosine on lane arrays that vectorise on stable Rust without compiling the
//! whole program for a particular CPU; `f64::sin_cos` is a scalar libm call
//! that would take a sixth of the projection sweep.

// Lane loops index several arrays by the lane on purpose (they vectorise).
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// Lanes per batch: four f64 fill one AVX2 register.
pub const LANES: usize = 4;

/// One f64 per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F(pub [f64; LANES]);

impl F {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        F([x; LANES])
    }

    /// Every lane zero.
    #[inline(always)]
    pub fn zero() -> Self {
        F([0.0; LANES])
    }

    #[inline(always)]
    fn map2(self, o: F, f: impl Fn(f64, f64) -> f64) -> F {
        let mut r = [0.0; LANES];
        for k in 0..LANES {
            r[k] = f(self.0[k], o.0[k]);
        }
        F(r)
    }
}

impl Add for F {
    type Output = F;
    #[inline(always)]
    fn add(self, o: F) -> F {
        self.map2(o, |a, b| a + b)
    }
}

impl AddAssign for F {
    #[inline(always)]
    fn add_assign(&mut self, o: F) {
        *self = *self + o;
    }
}

impl Sub for F {
    type Output = F;
    #[inline(always)]
    fn sub(self, o: F) -> F {
        self.map2(o, |a, b| a - b)
    }
}

impl Mul for F {
    type Output = F;
    #[inline(always)]
    fn mul(self, o: F) -> F {
        self.map2(o, |a, b| a * b)
    }
}

impl Mul<f64> for F {
    type Output = F;
    #[inline(always)]
    fn mul(self, o: f64) -> F {
        self.map2(F::splat(o), |a, b| a * b)
    }
}

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        self.map2(F::zero(), |a, _| -a)
    }
}

/// A 3-vector per lane (structure of arrays).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3 {
    /// x of every lane.
    pub x: F,
    /// y of every lane.
    pub y: F,
    /// z of every lane.
    pub z: F,
}

impl V3 {
    /// The zero vector in every lane.
    #[inline(always)]
    pub fn zero() -> Self {
        V3 { x: F::zero(), y: F::zero(), z: F::zero() }
    }

    /// The same constant vector in every lane.
    #[inline(always)]
    pub fn splat(v: &nalgebra::Vector3<f64>) -> Self {
        V3 { x: F::splat(v.x), y: F::splat(v.y), z: F::splat(v.z) }
    }

    /// Component `i` (0, 1, 2).
    #[inline(always)]
    pub fn get(&self, i: usize) -> F {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    /// `self × o`.
    #[inline(always)]
    pub fn cross(&self, o: &V3) -> V3 {
        V3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }

    /// `c × self` for a constant `c`.
    #[inline(always)]
    pub fn const_cross(c: &nalgebra::Vector3<f64>, o: &V3) -> V3 {
        V3 { x: o.z * c.y - o.y * c.z, y: o.x * c.z - o.z * c.x, z: o.y * c.x - o.x * c.y }
    }

    /// `self · o`.
    #[inline(always)]
    pub fn dot(&self, o: &V3) -> F {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `self · c` for a constant `c`.
    #[inline(always)]
    pub fn dot_const(&self, c: &nalgebra::Vector3<f64>) -> F {
        self.x * c.x + self.y * c.y + self.z * c.z
    }

    /// Every lane times its own scalar.
    #[inline(always)]
    pub fn scale(&self, s: F) -> V3 {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }

    /// Every lane times a constant.
    #[inline(always)]
    pub fn scale_const(&self, s: f64) -> V3 {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }

    /// The constant matrix `m` times every lane.
    #[inline(always)]
    pub fn mat_mul(m: &nalgebra::Matrix3<f64>, v: &V3) -> V3 {
        V3 {
            x: v.x * m[(0, 0)] + v.y * m[(0, 1)] + v.z * m[(0, 2)],
            y: v.x * m[(1, 0)] + v.y * m[(1, 1)] + v.z * m[(1, 2)],
            z: v.x * m[(2, 0)] + v.y * m[(2, 1)] + v.z * m[(2, 2)],
        }
    }

    /// `mᵀ v` for a constant `m`.
    #[inline(always)]
    pub fn mat_tr_mul(m: &nalgebra::Matrix3<f64>, v: &V3) -> V3 {
        V3 {
            x: v.x * m[(0, 0)] + v.y * m[(1, 0)] + v.z * m[(2, 0)],
            y: v.x * m[(0, 1)] + v.y * m[(1, 1)] + v.z * m[(2, 1)],
            z: v.x * m[(0, 2)] + v.y * m[(1, 2)] + v.z * m[(2, 2)],
        }
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

/// Largest |x| [`sin_cos`] reduces itself; beyond it (or for a non-finite
/// lane) the whole batch falls back to `f64::sin_cos`. Below it the
/// quotient n = round(x 2/π) stays under 2^20, so that n times the 33-bit
/// leading parts of π/2 below is exact (the Cody-Waite condition).
pub const SIN_COS_RANGE: f64 = 1e5;

/// `(sin x, cos x)` in every lane, within about one ulp of the correctly
/// rounded values (the tests compare with libm over the whole range).
///
/// Cody-Waite reduction `x = n π/2 + r` with π/2 split in three parts (as
/// fdlibm's `__ieee754_rem_pio2` for medium arguments), then fdlibm's
/// minimax polynomials `__kernel_sin` and `__kernel_cos` on
/// `|r| <= π/4`, and the quadrant `n mod 4` choosing and signing the two.
/// The quadrant is read from the bits of the rounded quotient, so every step
/// is lane-wise arithmetic or bit logic: no branch per lane.
// The constants are fdlibm's, digits as printed there.
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub fn sin_cos(x: F) -> (F, F) {
    let mut in_range = true;
    for k in 0..LANES {
        in_range &= x.0[k].abs() <= SIN_COS_RANGE;
    }
    if !in_range {
        return sin_cos_scalar(x);
    }
    // fdlibm e_rem_pio2.c: 2/π and π/2 = PIO2_1 + PIO2_2 + PIO2_2T.
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
    // Adding 1.5 * 2^52 rounds to the nearest integer (ties to even) and
    // leaves it, two's complement, in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let t = x * INV_PIO2 + F::splat(ROUND);
    let n = t - F::splat(ROUND);
    let r = (x - n * PIO2_1) - n * PIO2_2;
    let r = r - n * PIO2_2T;
    // fdlibm k_sin.c / k_cos.c coefficients.
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = r * r;
    let w = z * z;
    let ps = F::splat(S2) + z * (F::splat(S3) + z * F::splat(S4)) + z * w * (F::splat(S5) + z * F::splat(S6));
    let sin_r = r + z * r * (F::splat(S1) + z * ps);
    let pc = z * (F::splat(C1) + z * (F::splat(C2) + z * F::splat(C3)))
        + w * w * (F::splat(C4) + z * (F::splat(C5) + z * F::splat(C6)));
    let hz = z * 0.5;
    let one_minus = F::splat(1.0) - hz;
    let cos_r = one_minus + (((F::splat(1.0) - one_minus) - hz) + z * pc);
    let (mut sin, mut cos) = ([0.0; LANES], [0.0; LANES]);
    for k in 0..LANES {
        let q = t.0[k].to_bits();
        // Odd quadrants swap sine and cosine; bit 1 of q (of q + 1 for the
        // cosine) gives the sign.
        let swap = 0u64.wrapping_sub(q & 1);
        let (sb, cb) = (sin_r.0[k].to_bits(), cos_r.0[k].to_bits());
        let s = (cb & swap) | (sb & !swap);
        let c = (sb & swap) | (cb & !swap);
        sin[k] = f64::from_bits(s ^ ((q >> 1 & 1) << 63));
        cos[k] = f64::from_bits(c ^ ((q.wrapping_add(1) >> 1 & 1) << 63));
    }
    (F(sin), F(cos))
}

#[cold]
fn sin_cos_scalar(x: F) -> (F, F) {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    for k in 0..LANES {
        (s[k], c[k]) = x.0[k].sin_cos();
    }
    (F(s), F(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    fn check(xs: &[f64]) -> (f64, f64) {
        let (mut abs, mut rel) = (0.0f64, 0.0f64);
        for ch in xs.chunks(LANES) {
            let mut v = [0.0; LANES];
            v[..ch.len()].copy_from_slice(ch);
            let (s, c) = sin_cos(F(v));
            for k in 0..ch.len() {
                let (s0, c0) = ch[k].sin_cos();
                abs = abs.max((s.0[k] - s0).abs()).max((c.0[k] - c0).abs());
                if s0.abs() > 1e-3 {
                    rel = rel.max(ulps(s.0[k], s0));
                }
                if c0.abs() > 1e-3 {
                    rel = rel.max(ulps(c.0[k], c0));
                }
            }
        }
        (abs, rel)
    }

    #[test]
    fn sin_cos_matches_libm_over_its_range() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut xs = Vec::new();
        for scale in [1e-300, 1e-8, 1e-3, 0.5, 1.0, 4.0, 10.0, 100.0, 1e3, 1e4, SIN_COS_RANGE] {
            for _ in 0..4000 {
                xs.push(scale * (2.0 * next() - 1.0));
            }
        }
        // Near the quadrant boundaries and the multiples of π/2 (where the
        // reduced argument cancels).
        for k in -200i32..=200 {
            let m = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                xs.push(m + d);
                xs.push(m + std::f64::consts::FRAC_PI_4 + d);
            }
        }
        xs.extend([0.0, -0.0, SIN_COS_RANGE, -SIN_COS_RANGE]);
        let (abs, rel) = check(&xs);
        // One ulp of 1 is 2.2e-16; a result off by one ulp in its own size
        // counts 1 in `rel`.
        assert!(abs <= 2.3e-16, "largest absolute difference from libm {abs:e}");
        assert!(rel <= 2.0, "largest difference from libm {rel} ulp");
    }

    #[test]
    fn sin_cos_falls_back_outside_its_range() {
        let xs = [1e6, -3e7, f64::NAN, 0.3];
        let (s, c) = sin_cos(F(xs));
        for k in 0..LANES {
            let (s0, c0) = xs[k].sin_cos();
            assert!(s.0[k] == s0 || (s0.is_nan() && s.0[k].is_nan()));
            assert!(c.0[k] == c0 || (c0.is_nan() && c.0[k].is_nan()));
        }
    }

    #[test]
    fn sin_cos_of_zero_keeps_the_sign_of_sine() {
        let (s, c) = sin_cos(F([0.0, -0.0, 0.0, 0.0]));
        assert_eq!(s.0[0].to_bits(), 0.0f64.to_bits());
        assert_eq!(c.0[0], 1.0);
        assert_eq!(c.0[1], 1.0);
    }
}
