//! Packs of [`LANES`] doubles for the Hertz wavefront
//! ([`super::wavefront`]), one type per instruction set: AVX-512F (two
//! 8-lane registers), AVX2 (four 4-lane registers) and a scalar fallback
//! (arrays, one lane after another). The wavefront is written once,
//! generic over [`Pack`], and compiled per instruction set inside a
//! `#[target_feature]` function.
//!
//! Every operation is an IEEE operation correctly rounded in every lane
//! (add, sub, mul, div, sqrt), a comparison, a select or a sign-bit mask,
//! never a fused multiply-add: each instruction set gives the bits of the
//! scalar pass. The packs of the SIMD types may be built only inside a
//! function compiled for their instruction set after the run-time check
//! (see `wavefront::run_block`); their methods are `#[inline(always)]` so
//! that they compile into that function.

/// Passes side by side in one wavefront (lanes).
pub const LANES: usize = 16;
pub(super) type Lanes = [f64; LANES];

/// The lane masks of a pack: `true` where a comparison held.
pub(super) type Bools = [bool; LANES];

/// [`LANES`] doubles side by side, and the operations of the wavefront.
pub(super) trait Pack: Copy {
    /// A mask of the lanes.
    type Mask: Copy;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane p from `a[p]`.
    fn load(a: &Lanes) -> Self;
    /// The lanes as an array.
    fn to_array(self) -> Lanes;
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
    /// The mask of `b`.
    fn mask(b: &Bools) -> Self::Mask;
    /// The lanes of `m`.
    fn bools(m: Self::Mask) -> Bools;
    /// `first` in lane 0, lane p - 1 of `self` in lane p (the wavefront's
    /// hand-over from pass to pass).
    fn shift_in(self, first: f64) -> Self;
    /// Lane p.
    #[inline(always)]
    fn lane(self, p: usize) -> f64 {
        self.to_array()[p]
    }
}

/// The scalar fallback: one lane after another.
#[derive(Clone, Copy)]
pub(super) struct Scalar(Lanes);

impl Scalar {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Scalar(std::array::from_fn(|p| f(self.0[p], o.0[p])))
    }
}

impl Pack for Scalar {
    type Mask = Bools;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Scalar([x; LANES])
    }
    #[inline(always)]
    fn load(a: &Lanes) -> Self {
        Scalar(*a)
    }
    #[inline(always)]
    fn to_array(self) -> Lanes {
        self.0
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
    fn le(self, o: Self) -> Bools {
        std::array::from_fn(|p| self.0[p] <= o.0[p])
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Bools {
        std::array::from_fn(|p| self.0[p] >= o.0[p])
    }
    #[inline(always)]
    fn select(m: Bools, a: Self, b: Self) -> Self {
        Scalar(std::array::from_fn(|p| if m[p] { a.0[p] } else { b.0[p] }))
    }
    #[inline(always)]
    fn and(m: Bools, k: Bools) -> Bools {
        std::array::from_fn(|p| m[p] & k[p])
    }
    #[inline(always)]
    fn or(m: Bools, k: Bools) -> Bools {
        std::array::from_fn(|p| m[p] | k[p])
    }
    #[inline(always)]
    fn not(m: Bools) -> Bools {
        m.map(|b| !b)
    }
    #[inline(always)]
    fn all(m: Bools) -> bool {
        m.iter().all(|&b| b)
    }
    #[inline(always)]
    fn mask(b: &Bools) -> Bools {
        *b
    }
    #[inline(always)]
    fn bools(m: Bools) -> Bools {
        m
    }
    #[inline(always)]
    fn shift_in(self, first: f64) -> Self {
        Scalar(std::array::from_fn(|p| {
            if p == 0 { first } else { self.0[p - 1] }
        }))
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
    //! methods are `#[inline(always)]` into that function.

    use super::{Bools, LANES, Lanes, Pack};
    use std::arch::x86_64::*;

    /// 4-lane registers per pack.
    const G4: usize = LANES / 4;
    /// 8-lane registers per pack.
    const G8: usize = LANES / 8;

    /// AVX2: [`LANES`] / 4 registers of 4 doubles.
    #[derive(Clone, Copy)]
    pub(in crate::nonlinear) struct Avx2([__m256d; G4]);

    macro_rules! lanes4 {
        ($f:ident($($x:expr),*)) => {{
            let mut r = [unsafe { _mm256_setzero_pd() }; G4];
            for g in 0..G4 {
                r[g] = unsafe { $f($($x[g]),*) };
            }
            r
        }};
    }

    impl Pack for Avx2 {
        type Mask = [__m256d; G4];
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Avx2([unsafe { _mm256_set1_pd(x) }; G4])
        }
        #[inline(always)]
        fn load(a: &Lanes) -> Self {
            let mut r = [unsafe { _mm256_setzero_pd() }; G4];
            for (g, v) in r.iter_mut().enumerate() {
                *v = unsafe { _mm256_loadu_pd(a.as_ptr().add(4 * g)) };
            }
            Avx2(r)
        }
        #[inline(always)]
        fn to_array(self) -> Lanes {
            let mut a = [0.0; LANES];
            for g in 0..G4 {
                unsafe { _mm256_storeu_pd(a.as_mut_ptr().add(4 * g), self.0[g]) };
            }
            a
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx2(lanes4!(_mm256_add_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx2(lanes4!(_mm256_sub_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx2(lanes4!(_mm256_mul_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Avx2(lanes4!(_mm256_div_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Avx2(lanes4!(_mm256_sqrt_pd(self.0)))
        }
        #[inline(always)]
        fn abs(self) -> Self {
            let sign = [unsafe { _mm256_set1_pd(-0.0) }; G4];
            Avx2(lanes4!(_mm256_andnot_pd(sign, self.0)))
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // maxpd: the first operand where it is greater, else the second.
            Avx2(lanes4!(_mm256_max_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn le(self, o: Self) -> Self::Mask {
            lanes4!(cmp_le(self.0, o.0))
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Self::Mask {
            lanes4!(cmp_ge(self.0, o.0))
        }
        #[inline(always)]
        fn select(m: Self::Mask, a: Self, b: Self) -> Self {
            Avx2(lanes4!(_mm256_blendv_pd(b.0, a.0, m)))
        }
        #[inline(always)]
        fn and(m: Self::Mask, k: Self::Mask) -> Self::Mask {
            lanes4!(_mm256_and_pd(m, k))
        }
        #[inline(always)]
        fn or(m: Self::Mask, k: Self::Mask) -> Self::Mask {
            lanes4!(_mm256_or_pd(m, k))
        }
        #[inline(always)]
        fn not(m: Self::Mask) -> Self::Mask {
            let ones = [unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-1)) }; G4];
            lanes4!(_mm256_xor_pd(m, ones))
        }
        #[inline(always)]
        fn all(m: Self::Mask) -> bool {
            let mut all = 0xF;
            for v in m {
                all &= unsafe { _mm256_movemask_pd(v) };
            }
            all == 0xF
        }
        #[inline(always)]
        fn mask(b: &Bools) -> Self::Mask {
            let a: Lanes = b.map(|x| if x { 1.0 } else { 0.0 });
            let zero = Avx2::splat(0.0);
            let m = Avx2::load(&a).le(zero);
            Avx2::not(m)
        }
        #[inline(always)]
        fn bools(m: Self::Mask) -> Bools {
            let mut b = [false; LANES];
            for (g, v) in m.iter().enumerate() {
                let bits = unsafe { _mm256_movemask_pd(*v) };
                for i in 0..4 {
                    b[4 * g + i] = bits >> i & 1 == 1;
                }
            }
            b
        }
        #[inline(always)]
        fn shift_in(self, first: f64) -> Self {
            // [x3, x0, x1, x2] per register; lane 0 from the register
            // before (its x3), or `first`.
            let rot = lanes4!(rotate_up(self.0));
            let mut r = rot;
            r[0] = unsafe { _mm256_blend_pd::<0b0001>(rot[0], _mm256_set1_pd(first)) };
            for g in 1..G4 {
                r[g] = unsafe { _mm256_blend_pd::<0b0001>(rot[g], rot[g - 1]) };
            }
            Avx2(r)
        }
    }

    #[inline(always)]
    unsafe fn cmp_le(a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(a, b) }
    }

    #[inline(always)]
    unsafe fn cmp_ge(a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(a, b) }
    }

    #[inline(always)]
    unsafe fn rotate_up(a: __m256d) -> __m256d {
        unsafe { _mm256_permute4x64_pd::<0b10_01_00_11>(a) }
    }

    /// AVX-512F: [`LANES`] / 8 registers of 8 doubles.
    #[derive(Clone, Copy)]
    pub(in crate::nonlinear) struct Avx512([__m512d; G8]);

    macro_rules! lanes8 {
        ($f:ident($($x:expr),*)) => {{
            let mut r = [unsafe { _mm512_setzero_pd() }; G8];
            for g in 0..G8 {
                r[g] = unsafe { $f($($x[g]),*) };
            }
            r
        }};
    }

    impl Pack for Avx512 {
        type Mask = [__mmask8; G8];
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Avx512([unsafe { _mm512_set1_pd(x) }; G8])
        }
        #[inline(always)]
        fn load(a: &Lanes) -> Self {
            let mut r = [unsafe { _mm512_setzero_pd() }; G8];
            for (g, v) in r.iter_mut().enumerate() {
                *v = unsafe { _mm512_loadu_pd(a.as_ptr().add(8 * g)) };
            }
            Avx512(r)
        }
        #[inline(always)]
        fn to_array(self) -> Lanes {
            let mut a = [0.0; LANES];
            for g in 0..G8 {
                unsafe { _mm512_storeu_pd(a.as_mut_ptr().add(8 * g), self.0[g]) };
            }
            a
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx512(lanes8!(_mm512_add_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx512(lanes8!(_mm512_sub_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx512(lanes8!(_mm512_mul_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Avx512(lanes8!(_mm512_div_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Avx512(lanes8!(_mm512_sqrt_pd(self.0)))
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Avx512(lanes8!(_mm512_abs_pd(self.0)))
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Avx512(lanes8!(_mm512_max_pd(self.0, o.0)))
        }
        #[inline(always)]
        fn le(self, o: Self) -> Self::Mask {
            let mut m = [0; G8];
            for (g, k) in m.iter_mut().enumerate() {
                *k = unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0[g], o.0[g]) };
            }
            m
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Self::Mask {
            let mut m = [0; G8];
            for (g, k) in m.iter_mut().enumerate() {
                *k = unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0[g], o.0[g]) };
            }
            m
        }
        #[inline(always)]
        fn select(m: Self::Mask, a: Self, b: Self) -> Self {
            let mut r = b.0;
            for g in 0..G8 {
                r[g] = unsafe { _mm512_mask_blend_pd(m[g], b.0[g], a.0[g]) };
            }
            Avx512(r)
        }
        #[inline(always)]
        fn and(m: Self::Mask, k: Self::Mask) -> Self::Mask {
            std::array::from_fn(|g| m[g] & k[g])
        }
        #[inline(always)]
        fn or(m: Self::Mask, k: Self::Mask) -> Self::Mask {
            std::array::from_fn(|g| m[g] | k[g])
        }
        #[inline(always)]
        fn not(m: Self::Mask) -> Self::Mask {
            m.map(|k| !k)
        }
        #[inline(always)]
        fn all(m: Self::Mask) -> bool {
            // In the mask registers (kunpck, kortest): a form on the mask
            // bytes went through a store and a wider load (a failed store
            // forwarding) and a byte shuffle on the Newton step's path.
            const { assert!(G8 == 2) };
            unsafe { _mm512_kortestc(_mm512_kunpackb(m[1].into(), m[0].into()), 0) == 1 }
        }
        #[inline(always)]
        fn mask(b: &Bools) -> Self::Mask {
            std::array::from_fn(|g| (0..8).fold(0u8, |k, i| k | (u8::from(b[8 * g + i]) << i)))
        }
        #[inline(always)]
        fn bools(m: Self::Mask) -> Bools {
            std::array::from_fn(|p| m[p / 8] >> (p % 8) & 1 == 1)
        }
        #[inline(always)]
        fn shift_in(self, first: f64) -> Self {
            // valignq (a, b, 7) = [b7, a0, ..., a6].
            let mut r = self.0;
            let mut below = unsafe { _mm512_set1_pd(first) };
            for (r, &x) in r.iter_mut().zip(&self.0) {
                *r = unsafe {
                    _mm512_castsi512_pd(_mm512_alignr_epi64::<7>(
                        _mm512_castpd_si512(x),
                        _mm512_castpd_si512(below),
                    ))
                };
                below = x;
            }
            Avx512(r)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pack's operations against the scalar lanes, on values with
    /// ties, zeros of both signs, NaN and infinities.
    fn agrees<P: Pack>() {
        let a: Lanes = std::array::from_fn(|p| {
            [1.5, -0.0, 0.0, -2.0, f64::NAN, 3.0, 1e300, -1.0][p % 8] * (1.0 + p as f64)
        });
        let b: Lanes = std::array::from_fn(|p| {
            [1.5, 0.0, -0.0, 7.0, 1.0, f64::INFINITY, 2.0, -1.0][(p + 3) % 8]
        });
        let (x, y) = (P::load(&a), P::load(&b));
        let bits = |v: Lanes| v.map(f64::to_bits);
        let (sa, sb) = (Scalar(a), Scalar(b));
        assert_eq!(bits(x.add(y).to_array()), bits(sa.add(sb).0));
        assert_eq!(bits(x.sub(y).to_array()), bits(sa.sub(sb).0));
        assert_eq!(bits(x.mul(y).to_array()), bits(sa.mul(sb).0));
        assert_eq!(bits(x.div(y).to_array()), bits(sa.div(sb).0));
        assert_eq!(bits(x.sqrt().to_array()), bits(sa.sqrt().0));
        assert_eq!(bits(x.abs().to_array()), bits(sa.abs().0));
        assert_eq!(bits(x.max(y).to_array()), bits(sa.max(sb).0));
        assert_eq!(P::bools(x.le(y)), sa.le(sb));
        assert_eq!(P::bools(x.ge(y)), sa.ge(sb));
        let m = x.le(y);
        let sel = P::select(m, x, y).to_array();
        assert_eq!(bits(sel), bits(Scalar::select(sa.le(sb), sa, sb).0));
        let k = x.ge(y);
        assert_eq!(P::bools(P::and(m, k)), Scalar::and(sa.le(sb), sa.ge(sb)));
        assert_eq!(P::bools(P::or(m, k)), Scalar::or(sa.le(sb), sa.ge(sb)));
        assert_eq!(P::bools(P::not(m)), Scalar::not(sa.le(sb)));
        assert!(P::all(P::mask(&[true; LANES])));
        let mut one_off = [true; LANES];
        one_off[LANES - 1] = false;
        assert!(!P::all(P::mask(&one_off)));
        assert_eq!(P::bools(P::mask(&one_off)), one_off);
        assert_eq!(bits(x.shift_in(9.0).to_array()), bits(sa.shift_in(9.0).0));
        assert_eq!(P::splat(4.0).lane(LANES - 1), 4.0);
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
