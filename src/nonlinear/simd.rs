//! Packs of doubles for the Hertz wavefront ([`super::wavefront`]), one
//! type per instruction set: AVX-512F (one register of 8 lanes), AVX2 (one
//! register of 4) and a scalar fallback (an array of 4, one lane after
//! another). The wavefront is written once, generic over [`Pack`], and
//! compiled per instruction set inside a `#[target_feature]` function; its
//! [`LANES`] passes are [`LANES`] / [`Pack::WIDTH`] packs (groups).
//!
//! Every operation is an IEEE operation correctly rounded in every lane
//! (add, sub, mul, div, sqrt), a comparison, a select or a sign-bit mask,
//! never a fused multiply-add: each instruction set gives the bits of the
//! scalar pass. The packs of the SIMD types may be built only inside a
//! function compiled for their instruction set after the run-time check
//! (see `wavefront::run_block`); their methods are `#[inline(always)]` so
//! that they compile into that function.

#[cfg(test)]
use super::wavefront::LANES;

/// [`Pack::WIDTH`] doubles side by side, and the operations of the
/// wavefront. Lane masks as bits (lane l at bit l) where they cross packs.
pub(super) trait Pack: Copy {
    /// Lanes per pack (divides [`super::LANES`]).
    const WIDTH: usize;
    /// A mask of the lanes.
    type Mask: Copy;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane l from `a[l]` (`a` at least [`Pack::WIDTH`] long).
    fn load(a: &[f64]) -> Self;
    /// Lane l into `a[l]`.
    fn store(self, a: &mut [f64]);
    /// Lane by lane a + b.
    fn add(self, o: Self) -> Self;
    /// a - b.
    fn sub(self, o: Self) -> Self;
    /// a b.
    fn mul(self, o: Self) -> Self;
    /// a / b.
    fn div(self, o: Self) -> Self;
    /// sqrt(a).
    fn sqrt(self) -> Self;
    /// |a| (the sign bit cleared, as `f64::abs`).
    fn abs(self) -> Self;
    /// a where a > b, else b (`f64::max` where neither is NaN; b where a is).
    fn max(self, o: Self) -> Self;
    /// a <= b (false where either is NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// a >= b (false where either is NaN).
    fn ge(self, o: Self) -> Self::Mask;
    /// a where `m`, else b.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// m and k.
    fn and(m: Self::Mask, k: Self::Mask) -> Self::Mask;
    /// m or k.
    fn or(m: Self::Mask, k: Self::Mask) -> Self::Mask;
    /// not m.
    fn not(m: Self::Mask) -> Self::Mask;
    /// Whether every lane of `m` is set.
    fn all(m: Self::Mask) -> bool;
    /// The mask of the bits `b` (lane l at bit l).
    fn mask(b: u32) -> Self::Mask;
    /// The bits of `m` (lane l at bit l).
    fn bits(m: Self::Mask) -> u32;
    /// `first` in lane 0, lane l - 1 of `self` in lane l (the wavefront's
    /// hand-over from pass to pass).
    fn shift_in(self, first: f64) -> Self;
    /// Lane l.
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        let mut a = [0.0; 8];
        self.store(&mut a);
        a[l]
    }
}

/// The scalar fallback: four lanes one after another.
#[derive(Clone, Copy)]
pub(super) struct Scalar([f64; 4]);

impl Scalar {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Scalar(std::array::from_fn(|l| f(self.0[l], o.0[l])))
    }
}

impl Pack for Scalar {
    const WIDTH: usize = 4;
    type Mask = [bool; 4];
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Scalar([x; 4])
    }
    #[inline(always)]
    fn load(a: &[f64]) -> Self {
        Scalar([a[0], a[1], a[2], a[3]])
    }
    #[inline(always)]
    fn store(self, a: &mut [f64]) {
        a[..4].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.map2(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.map2(o, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.map2(o, |a, b| a * b)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.map2(o, |a, b| a / b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Scalar(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Scalar(self.0.map(f64::abs))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.map2(o, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    fn le(self, o: Self) -> [bool; 4] {
        std::array::from_fn(|l| self.0[l] <= o.0[l])
    }
    #[inline(always)]
    fn ge(self, o: Self) -> [bool; 4] {
        std::array::from_fn(|l| self.0[l] >= o.0[l])
    }
    #[inline(always)]
    fn select(m: [bool; 4], a: Self, b: Self) -> Self {
        Scalar(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
    }
    #[inline(always)]
    fn and(m: [bool; 4], k: [bool; 4]) -> [bool; 4] {
        std::array::from_fn(|l| m[l] & k[l])
    }
    #[inline(always)]
    fn or(m: [bool; 4], k: [bool; 4]) -> [bool; 4] {
        std::array::from_fn(|l| m[l] | k[l])
    }
    #[inline(always)]
    fn not(m: [bool; 4]) -> [bool; 4] {
        m.map(|b| !b)
    }
    #[inline(always)]
    fn all(m: [bool; 4]) -> bool {
        m.iter().all(|&b| b)
    }
    #[inline(always)]
    fn mask(b: u32) -> [bool; 4] {
        std::array::from_fn(|l| b >> l & 1 == 1)
    }
    #[inline(always)]
    fn bits(m: [bool; 4]) -> u32 {
        (0..4).fold(0, |b, l| b | u32::from(m[l]) << l)
    }
    #[inline(always)]
    fn shift_in(self, first: f64) -> Self {
        Scalar([first, self.0[0], self.0[1], self.0[2]])
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use x86::{Avx2, Avx512};

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The x86_64 packs. SAFETY (every `unsafe` block of this module): a
    //! pack of these types exists only inside a function compiled with
    //! its target feature (avx2, resp. avx512f) and entered after the
    //! run-time check that the CPU has it (`wavefront::run_block`); the
    //! methods are `#[inline(always)]` into that function, and a load or
    //! store reads or writes `WIDTH` doubles of a slice checked that long.

    use super::Pack;
    use std::arch::x86_64::*;

    /// AVX2: one register of 4 doubles.
    #[derive(Clone, Copy)]
    pub(in crate::nonlinear) struct Avx2(__m256d);

    impl Pack for Avx2 {
        const WIDTH: usize = 4;
        type Mask = __m256d;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Avx2(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn load(a: &[f64]) -> Self {
            assert!(a.len() >= 4);
            Avx2(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, a: &mut [f64]) {
            assert!(a.len() >= 4);
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_div_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Avx2(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Avx2(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // maxpd: the first operand where it is greater, else the second.
            Avx2(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ge(self, o: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __m256d, a: Self, b: Self) -> Self {
            Avx2(unsafe { _mm256_blendv_pd(b.0, a.0, m) })
        }
        #[inline(always)]
        fn and(m: __m256d, k: __m256d) -> __m256d {
            unsafe { _mm256_and_pd(m, k) }
        }
        #[inline(always)]
        fn or(m: __m256d, k: __m256d) -> __m256d {
            unsafe { _mm256_or_pd(m, k) }
        }
        #[inline(always)]
        fn not(m: __m256d) -> __m256d {
            unsafe { _mm256_xor_pd(m, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) }
        }
        #[inline(always)]
        fn all(m: __m256d) -> bool {
            unsafe { _mm256_movemask_pd(m) == 0xF }
        }
        #[inline(always)]
        fn mask(b: u32) -> __m256d {
            let bit = |l: u32| if b >> l & 1 == 1 { -1 } else { 0 };
            unsafe { _mm256_castsi256_pd(_mm256_setr_epi64x(bit(0), bit(1), bit(2), bit(3))) }
        }
        #[inline(always)]
        fn bits(m: __m256d) -> u32 {
            unsafe { _mm256_movemask_pd(m) as u32 }
        }
        #[inline(always)]
        fn shift_in(self, first: f64) -> Self {
            // [x3, x0, x1, x2], then `first` into lane 0.
            unsafe {
                let rot = _mm256_permute4x64_pd::<0b10_01_00_11>(self.0);
                Avx2(_mm256_blend_pd::<0b0001>(rot, _mm256_set1_pd(first)))
            }
        }
    }

    /// AVX-512F: one register of 8 doubles.
    #[derive(Clone, Copy)]
    pub(in crate::nonlinear) struct Avx512(__m512d);

    impl Pack for Avx512 {
        const WIDTH: usize = 8;
        type Mask = __mmask8;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Avx512(unsafe { _mm512_set1_pd(x) })
        }
        #[inline(always)]
        fn load(a: &[f64]) -> Self {
            assert!(a.len() >= 8);
            Avx512(unsafe { _mm512_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, a: &mut [f64]) {
            assert!(a.len() >= 8);
            unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_div_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Avx512(unsafe { _mm512_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Avx512(unsafe { _mm512_abs_pd(self.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ge(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            Avx512(unsafe { _mm512_mask_blend_pd(m, b.0, a.0) })
        }
        #[inline(always)]
        fn and(m: __mmask8, k: __mmask8) -> __mmask8 {
            m & k
        }
        #[inline(always)]
        fn or(m: __mmask8, k: __mmask8) -> __mmask8 {
            m | k
        }
        #[inline(always)]
        fn not(m: __mmask8) -> __mmask8 {
            !m
        }
        #[inline(always)]
        fn all(m: __mmask8) -> bool {
            m == 0xFF
        }
        #[inline(always)]
        fn mask(b: u32) -> __mmask8 {
            (b & 0xFF) as u8
        }
        #[inline(always)]
        fn bits(m: __mmask8) -> u32 {
            u32::from(m)
        }
        #[inline(always)]
        fn shift_in(self, first: f64) -> Self {
            // valignq (a, b, 7) = [b7, a0, ..., a6].
            unsafe {
                Avx512(_mm512_castsi512_pd(_mm512_alignr_epi64::<7>(
                    _mm512_castpd_si512(self.0),
                    _mm512_castpd_si512(_mm512_set1_pd(first)),
                )))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pack's operations against the scalar lanes, on values with
    /// ties, zeros of both signs, NaN and infinities.
    fn agrees<P: Pack>() {
        let w = P::WIDTH;
        assert!(LANES.is_multiple_of(w));
        let a = [1.5, -0.0, 0.0, -2.0, f64::NAN, 3.0, 1e300, -1.0];
        let b = [1.5, 0.0, -0.0, 7.0, 1.0, f64::INFINITY, 2.0, -1.0];
        for shift in 0..8 {
            let a: Vec<f64> = (0..w)
                .map(|l| a[(l + shift) % 8] * (1.0 + l as f64))
                .collect();
            let b: Vec<f64> = (0..w).map(|l| b[(l + 3 * shift) % 8]).collect();
            let (x, y) = (P::load(&a), P::load(&b));
            let lanes = |v: P| (0..w).map(|l| v.lane(l).to_bits()).collect::<Vec<_>>();
            let each = |f: fn(f64, f64) -> f64| {
                (0..w).map(|l| f(a[l], b[l]).to_bits()).collect::<Vec<_>>()
            };
            assert_eq!(lanes(x.add(y)), each(|p, q| p + q));
            assert_eq!(lanes(x.sub(y)), each(|p, q| p - q));
            assert_eq!(lanes(x.mul(y)), each(|p, q| p * q));
            assert_eq!(lanes(x.div(y)), each(|p, q| p / q));
            assert_eq!(lanes(x.sqrt()), each(|p, _| p.sqrt()));
            assert_eq!(lanes(x.abs()), each(|p, _| p.abs()));
            assert_eq!(lanes(x.max(y)), each(|p, q| if p > q { p } else { q }));
            let bits = |f: fn(f64, f64) -> bool| {
                (0..w).fold(0u32, |m, l| m | u32::from(f(a[l], b[l])) << l)
            };
            let (le, ge) = (bits(|p, q| p <= q), bits(|p, q| p >= q));
            assert_eq!(P::bits(x.le(y)), le);
            assert_eq!(P::bits(x.ge(y)), ge);
            assert_eq!(P::bits(P::and(x.le(y), x.ge(y))), le & ge);
            assert_eq!(P::bits(P::or(x.le(y), x.ge(y))), le | ge);
            let full = (1u32 << w) - 1;
            assert_eq!(P::bits(P::not(x.le(y))), !le & full);
            assert_eq!(
                lanes(P::select(x.le(y), x, y)),
                each(|p, q| if p <= q { p } else { q })
            );
            assert_eq!(P::bits(P::mask(le)), le);
            assert_eq!(P::all(P::mask(le)), le == full);
            let shifted: Vec<u64> = (0..w)
                .map(|l| if l == 0 { 9.0f64 } else { a[l - 1] }.to_bits())
                .collect();
            assert_eq!(lanes(x.shift_in(9.0)), shifted);
            let mut out = vec![0.0; w];
            x.store(&mut out);
            assert_eq!(
                out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                a.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
        assert!(P::all(P::mask(u32::MAX)));
        assert!(!P::all(P::mask(0b10)));
    }

    #[test]
    fn packs_agree_with_the_scalar_lanes() {
        agrees::<Scalar>();
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has avx2 (checked just above).
                unsafe { agrees_avx2() };
            }
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has avx512f (checked just above).
                unsafe { agrees_avx512() };
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn agrees_avx2() {
        agrees::<Avx2>();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2")]
    fn agrees_avx512() {
        agrees::<Avx512>();
    }
}
