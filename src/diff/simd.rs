//! Four-lane f32 arithmetic for the diff's inner loops: SSE2 on x86-64, plain arrays
//! elsewhere. Each operation follows the SSE instruction's rule for NaN, so both give the
//! same bits (a test holds them to it).

#[cfg(not(target_arch = "x86_64"))]
pub use portable::{Counts, F32x4};
#[cfg(target_arch = "x86_64")]
pub use sse2::{Counts, F32x4};

// SAFETY (every `unsafe` block below): the intrinsics need SSE and SSE2, which every x86-64
// processor has and every x86-64 target enables; none of them touches memory.
#[cfg(target_arch = "x86_64")]
mod sse2 {
    use std::arch::x86_64::*;

    /// Four f32 lanes.
    #[derive(Clone, Copy)]
    pub struct F32x4(__m128);

    /// Four lane conditions: all bits set where true.
    #[derive(Clone, Copy)]
    pub struct Mask(__m128);

    /// Four u32 counters.
    #[derive(Clone, Copy)]
    pub struct Counts(__m128i);

    impl Counts {
        #[inline(always)]
        pub fn zero() -> Self {
            Counts(unsafe { _mm_setzero_si128() })
        }

        /// Adds 1 in the lanes where `mask` holds (its lanes are −1 as integers).
        #[inline(always)]
        pub fn count(self, mask: Mask) -> Self {
            Counts(unsafe { _mm_sub_epi32(self.0, _mm_castps_si128(mask.0)) })
        }

        #[inline(always)]
        pub fn to_array(self) -> [u32; 4] {
            bytemuck::cast(self.0)
        }
    }

    impl F32x4 {
        #[inline(always)]
        pub fn new(lanes: [f32; 4]) -> Self {
            F32x4(bytemuck::cast(lanes))
        }

        #[inline(always)]
        pub fn splat(value: f32) -> Self {
            F32x4(unsafe { _mm_set1_ps(value) })
        }

        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            bytemuck::cast(self.0)
        }

        /// Per lane, `if self > other { self } else { other }`: NaN gives `other`.
        #[inline(always)]
        pub fn max(self, other: Self) -> Self {
            F32x4(unsafe { _mm_max_ps(self.0, other.0) })
        }

        /// Per lane, `if self < other { self } else { other }`: NaN gives `other`.
        #[inline(always)]
        pub fn min(self, other: Self) -> Self {
            F32x4(unsafe { _mm_min_ps(self.0, other.0) })
        }

        #[inline(always)]
        pub fn add(self, other: Self) -> Self {
            F32x4(unsafe { _mm_add_ps(self.0, other.0) })
        }

        #[inline(always)]
        pub fn sub(self, other: Self) -> Self {
            F32x4(unsafe { _mm_sub_ps(self.0, other.0) })
        }

        #[inline(always)]
        pub fn mul(self, other: Self) -> Self {
            F32x4(unsafe { _mm_mul_ps(self.0, other.0) })
        }

        /// Clears the sign bits.
        #[inline(always)]
        pub fn abs(self) -> Self {
            F32x4(unsafe { _mm_and_ps(self.0, _mm_castsi128_ps(_mm_set1_epi32(i32::MAX))) })
        }

        #[inline(always)]
        pub fn sqrt(self) -> Self {
            F32x4(unsafe { _mm_sqrt_ps(self.0) })
        }

        /// Lanes where `self > other` (false for NaN).
        #[inline(always)]
        pub fn gt(self, other: Self) -> Mask {
            Mask(unsafe { _mm_cmpgt_ps(self.0, other.0) })
        }

        /// Lanes where `self >= other` (false for NaN).
        #[inline(always)]
        pub fn ge(self, other: Self) -> Mask {
            Mask(unsafe { _mm_cmpge_ps(self.0, other.0) })
        }

        /// `self` where `mask` holds, +0 elsewhere.
        #[inline(always)]
        pub fn select(self, mask: Mask) -> Self {
            F32x4(unsafe { _mm_and_ps(self.0, mask.0) })
        }

        /// The lanes in f64: lanes 0 and 1, then lanes 2 and 3.
        #[inline(always)]
        pub fn widen(self) -> [[f64; 2]; 2] {
            let (low, high) = unsafe { (_mm_cvtps_pd(self.0), _mm_cvtps_pd(_mm_movehl_ps(self.0, self.0))) };
            [bytemuck::cast(low), bytemuck::cast(high)]
        }

        /// Per lane, a histogram index: 0 for ±0, else (bits >> SHIFT) + `offset` clamped to
        /// 1..=`top`, for `top` < 2^15 and |`offset`| < 2^14.
        #[inline(always)]
        pub fn buckets<const SHIFT: i32>(self, offset: i32, top: i32) -> [u32; 4] {
            unsafe {
                let bits = _mm_and_si128(_mm_castps_si128(self.0), _mm_set1_epi32(i32::MAX));
                let shifted = _mm_add_epi32(_mm_srli_epi32::<SHIFT>(bits), _mm_set1_epi32(offset));
                // Each 32-bit lane is now a small signed number, so its 16-bit halves clamp
                // alike: the high half is 0 or −1 and clamps to 0.
                let clamped = _mm_min_epi16(_mm_max_epi16(shifted, _mm_set1_epi32(1)), _mm_set1_epi32(top));
                let nonzero = _mm_castps_si128(_mm_cmpneq_ps(self.0, _mm_setzero_ps()));
                bytemuck::cast(_mm_and_si128(clamped, nonzero))
            }
        }

        /// Four pixels' channels as four lanes each: red, green, blue, alpha.
        #[inline(always)]
        pub fn transpose(pixels: &[[f32; 4]; 4]) -> [F32x4; 4] {
            let [a, b, c, d] = pixels.map(bytemuck::cast::<[f32; 4], __m128>);
            unsafe {
                let (ab_low, cd_low) = (_mm_unpacklo_ps(a, b), _mm_unpacklo_ps(c, d));
                let (ab_high, cd_high) = (_mm_unpackhi_ps(a, b), _mm_unpackhi_ps(c, d));
                [
                    F32x4(_mm_movelh_ps(ab_low, cd_low)),
                    F32x4(_mm_movehl_ps(cd_low, ab_low)),
                    F32x4(_mm_movelh_ps(ab_high, cd_high)),
                    F32x4(_mm_movehl_ps(cd_high, ab_high)),
                ]
            }
        }
    }

    impl Mask {
        #[inline(always)]
        pub fn or(self, other: Self) -> Self {
            Mask(unsafe { _mm_or_ps(self.0, other.0) })
        }

        #[inline(always)]
        pub fn and(self, other: Self) -> Self {
            Mask(unsafe { _mm_and_ps(self.0, other.0) })
        }

        /// Bit k set where lane k holds.
        #[inline(always)]
        pub fn bits(self) -> u32 {
            (unsafe { _mm_movemask_ps(self.0) }) as u32
        }
    }
}

/// The same operations on plain arrays, lane by lane.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
pub(crate) mod portable {
    #[derive(Clone, Copy)]
    pub struct F32x4([f32; 4]);

    #[derive(Clone, Copy)]
    pub struct Mask([bool; 4]);

    #[derive(Clone, Copy)]
    pub struct Counts([u32; 4]);

    impl Counts {
        pub fn zero() -> Self {
            Counts([0; 4])
        }

        pub fn count(self, mask: Mask) -> Self {
            Counts(std::array::from_fn(|k| self.0[k] + u32::from(mask.0[k])))
        }

        pub fn to_array(self) -> [u32; 4] {
            self.0
        }
    }

    impl F32x4 {
        #[inline(always)]
        fn zip(self, other: Self, f: impl Fn(f32, f32) -> f32) -> Self {
            F32x4(std::array::from_fn(|k| f(self.0[k], other.0[k])))
        }

        #[inline(always)]
        fn test(self, other: Self, f: impl Fn(f32, f32) -> bool) -> Mask {
            Mask(std::array::from_fn(|k| f(self.0[k], other.0[k])))
        }

        pub fn new(lanes: [f32; 4]) -> Self {
            F32x4(lanes)
        }

        pub fn splat(value: f32) -> Self {
            F32x4([value; 4])
        }

        pub fn to_array(self) -> [f32; 4] {
            self.0
        }

        pub fn max(self, other: Self) -> Self {
            self.zip(other, |a, b| if a > b { a } else { b })
        }

        pub fn min(self, other: Self) -> Self {
            self.zip(other, |a, b| if a < b { a } else { b })
        }

        pub fn add(self, other: Self) -> Self {
            self.zip(other, |a, b| a + b)
        }

        pub fn sub(self, other: Self) -> Self {
            self.zip(other, |a, b| a - b)
        }

        pub fn mul(self, other: Self) -> Self {
            self.zip(other, |a, b| a * b)
        }

        pub fn abs(self) -> Self {
            F32x4(self.0.map(f32::abs))
        }

        pub fn sqrt(self) -> Self {
            F32x4(self.0.map(f32::sqrt))
        }

        pub fn gt(self, other: Self) -> Mask {
            self.test(other, |a, b| a > b)
        }

        pub fn ge(self, other: Self) -> Mask {
            self.test(other, |a, b| a >= b)
        }

        pub fn select(self, mask: Mask) -> Self {
            F32x4(std::array::from_fn(|k| if mask.0[k] { self.0[k] } else { 0.0 }))
        }

        pub fn widen(self) -> [[f64; 2]; 2] {
            let v = self.0.map(f64::from);
            [[v[0], v[1]], [v[2], v[3]]]
        }

        pub fn buckets<const SHIFT: i32>(self, offset: i32, top: i32) -> [u32; 4] {
            self.0.map(|v| {
                if v == 0.0 {
                    0
                } else {
                    (((v.to_bits() & 0x7fff_ffff) >> SHIFT) as i32 + offset).clamp(1, top) as u32
                }
            })
        }

        pub fn transpose(pixels: &[[f32; 4]; 4]) -> [F32x4; 4] {
            std::array::from_fn(|c| F32x4(std::array::from_fn(|p| pixels[p][c])))
        }
    }

    impl Mask {
        pub fn or(self, other: Self) -> Self {
            Mask(std::array::from_fn(|k| self.0[k] | other.0[k]))
        }

        pub fn and(self, other: Self) -> Self {
            Mask(std::array::from_fn(|k| self.0[k] & other.0[k]))
        }

        pub fn bits(self) -> u32 {
            (0..4).map(|k| u32::from(self.0[k]) << k).sum()
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::{portable, sse2};

    /// Values where the rules differ if they differ at all: signed zeros, NaN, infinities,
    /// subnormals, the clamp bounds and ordinary errors.
    const SPECIAL: [f32; 16] = [
        0.0,
        -0.0,
        f32::NAN,
        -f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e-40,
        1e-20,
        1e-15,
        0.5,
        1.0,
        1.5,
        2.0,
        1e30,
        -0.25,
        0.003921569,
    ];

    fn quads() -> Vec<[f32; 4]> {
        let mut quads = Vec::new();
        for &a in &SPECIAL {
            for &b in &SPECIAL {
                quads.push([a, b, -a, 0.5 * b]);
            }
        }
        quads
    }

    fn bits(lanes: [f32; 4]) -> [u32; 4] {
        lanes.map(f32::to_bits)
    }

    #[test]
    fn sse2_and_plain_lanes_give_the_same_bits() {
        use portable::F32x4 as P;
        use sse2::F32x4 as S;
        let quads = quads();
        for (&a, &b) in quads.iter().zip(quads.iter().rev()) {
            let (pa, pb, sa, sb) = (P::new(a), P::new(b), S::new(a), S::new(b));
            let pairs = [
                (pa.max(pb).to_array(), sa.max(sb).to_array()),
                (pa.min(pb).to_array(), sa.min(sb).to_array()),
                (pa.add(pb).to_array(), sa.add(sb).to_array()),
                (pa.sub(pb).to_array(), sa.sub(sb).to_array()),
                (pa.mul(pb).to_array(), sa.mul(sb).to_array()),
                (pa.abs().to_array(), sa.abs().to_array()),
                (pa.select(pa.gt(pb)).to_array(), sa.select(sa.gt(sb)).to_array()),
            ];
            for (plain, simd) in pairs {
                // Any NaN result must be NaN in both; other results bit for bit.
                for (p, s) in plain.iter().zip(&simd) {
                    assert!(
                        p.to_bits() == s.to_bits() || (p.is_nan() && s.is_nan()),
                        "{a:?} {b:?}: {plain:?} vs {simd:?}"
                    );
                }
            }
            let sqrt = (pa.abs().sqrt().to_array(), sa.abs().sqrt().to_array());
            assert!(sqrt.0.iter().zip(&sqrt.1).all(|(p, s)| p.to_bits() == s.to_bits() || (p.is_nan() && s.is_nan())));
            assert_eq!(pa.gt(pb).bits(), sa.gt(sb).bits(), "{a:?} > {b:?}");
            assert_eq!(pa.ge(pb).bits(), sa.ge(sb).bits(), "{a:?} >= {b:?}");
            assert_eq!(pa.gt(pb).or(pa.ge(pb)).bits(), sa.gt(sb).or(sa.ge(sb)).bits());
            assert_eq!(pa.gt(pb).and(pb.ge(pa)).bits(), sa.gt(sb).and(sb.ge(sa)).bits());
            let counts = (
                portable::Counts::zero().count(pa.gt(pb)).count(pa.ge(pb)),
                sse2::Counts::zero().count(sa.gt(sb)).count(sa.ge(sb)),
            );
            assert_eq!(counts.0.to_array(), counts.1.to_array());
            let (pw, sw) = (pa.abs().widen(), sa.abs().widen());
            assert!(pw
                .iter()
                .flatten()
                .zip(sw.iter().flatten())
                .all(|(p, s)| p.to_bits() == s.to_bits() || (p.is_nan() && s.is_nan())));
            let finite = a.map(|v| if v.is_finite() { v.abs() } else { 0.0 });
            assert_eq!(P::new(finite).buckets::<20>(-600, 500), S::new(finite).buckets::<20>(-600, 500), "{finite:?}");
        }
        let pixels: [[f32; 4]; 4] = std::array::from_fn(|p| std::array::from_fn(|c| (4 * p + c) as f32));
        for (plain, simd) in P::transpose(&pixels).iter().zip(S::transpose(&pixels)) {
            assert_eq!(bits(plain.to_array()), bits(simd.to_array()));
        }
        assert_eq!(S::transpose(&pixels)[2].to_array(), [2.0, 6.0, 10.0, 14.0]);
    }

    #[test]
    fn buckets_follow_the_exponent_and_clamp() {
        use sse2::F32x4 as S;
        // 1.0 is 0x3F80_0000: bits >> 20 = 0x3F8 = 1016; 0.5 is 1008 (one octave, 8 buckets lower).
        assert_eq!(S::new([0.0, 1.0, 0.5, 1.5]).buckets::<20>(-1000, 20), [0, 16, 8, 20]);
        // Below the offset clamps to 1, not 0: 0 is kept for exact zeros.
        assert_eq!(S::new([1e-30, -0.0, 4.0, 1.0]).buckets::<20>(-1000, 30), [1, 0, 30, 16]);
    }
}
