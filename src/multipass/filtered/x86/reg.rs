//! The registers of the lagged bracket (`super::lagged`): four modes to an
//! AVX2 register, eight to an AVX-512 one. Every operation is lane by lane
//! (a product, a fused multiply-add, a compare, a blend) or moves whole
//! lanes (the rotation of the partial sums), so both give the bits of the
//! reference, whatever the width.
//!
//! Values of these types exist only inside `run_avx2` and `run_avx512`
//! (each compiled for its instruction set, which the caller checked), so
//! the operations' intrinsics are safe to reach from there.

use super::lagged::{self, Band, Carry, Input, Span};
use std::arch::x86_64::*;

/// An AVX-512 register of eight modes.
pub(in super::super) type Wide = __m512d;

/// A register of [`Reg::W`] modes' values, lane l for mode W g + l.
pub(in super::super) trait Reg: Copy {
    /// Lanes a register.
    const W: usize;
    /// Which lanes a choice takes.
    type Mask: Copy;
    /// +0 in every lane.
    fn zero() -> Self;
    /// Lane l = f(l).
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
    /// The lanes that are not 0.
    fn nonzero(x: Self) -> Self::Mask;
    /// The W doubles at `p`. Safety: they are within one allocation.
    unsafe fn load(p: *const f64) -> Self;
    /// *p in every lane. Safety: `p` is valid.
    unsafe fn broadcast(p: *const f64) -> Self;
    /// a b.
    fn mul(a: Self, b: Self) -> Self;
    /// a b + c, fused.
    fn fmadd(a: Self, b: Self, c: Self) -> Self;
    /// x in the lanes l with p - l >= 1, +0 in the others (the ramp:
    /// lane l of the group stands at point p - l).
    fn from_point(x: Self, p: f64) -> Self;
    /// b in the lanes of `m`, a in the others.
    fn blend(m: Self::Mask, a: Self, b: Self) -> Self;
    /// [first_{W-1}, a_0, ..., a_{W-2}]: lane l + 1 takes lane l's sum,
    /// lane 0 the one entering from `first`'s last lane.
    fn shift_in(a: Self, first: Self) -> Self;
    /// [`lagged::sweep_band`] compiled for this instruction set. Safety:
    /// the CPU has it.
    unsafe fn sweep_band(
        band: Band<'_, Self>,
        at: Span,
        inp: &Input<'_>,
        cin: &Carry<Self>,
        cout: &mut Carry<Self>,
    );
}

impl Reg for __m256d {
    const W: usize = 4;
    type Mask = __m256d;
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_setzero_pd() }
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_setr_pd(f(0), f(1), f(2), f(3)) }
    }
    #[inline(always)]
    fn nonzero(x: Self) -> Self::Mask {
        // SAFETY: module docs.
        unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(x, _mm256_setzero_pd()) }
    }
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        // SAFETY: the caller's, and module docs.
        unsafe { _mm256_loadu_pd(p) }
    }
    #[inline(always)]
    unsafe fn broadcast(p: *const f64) -> Self {
        // SAFETY: the caller's, and module docs.
        unsafe { _mm256_broadcast_sd(&*p) }
    }
    #[inline(always)]
    fn mul(a: Self, b: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_mul_pd(a, b) }
    }
    #[inline(always)]
    fn fmadd(a: Self, b: Self, c: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    fn from_point(x: Self, p: f64) -> Self {
        // SAFETY: module docs.
        unsafe {
            let ge1 =
                _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_set1_pd(p), _mm256_setr_pd(1.0, 2.0, 3.0, 4.0));
            _mm256_and_pd(x, ge1)
        }
    }
    #[inline(always)]
    fn blend(m: Self::Mask, a: Self, b: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_blendv_pd(a, b, m) }
    }
    #[inline(always)]
    fn shift_in(a: Self, first: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm256_permute4x64_pd::<0b10_01_00_11>(_mm256_blend_pd::<0b1000>(a, first)) }
    }
    #[target_feature(enable = "avx2,fma")]
    unsafe fn sweep_band(
        band: Band<'_, Self>,
        at: Span,
        inp: &Input<'_>,
        cin: &Carry<Self>,
        cout: &mut Carry<Self>,
    ) {
        lagged::sweep_band(band, at, inp, cin, cout)
    }
}

impl Reg for __m512d {
    const W: usize = 8;
    type Mask = __mmask8;
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: module docs.
        unsafe { _mm512_setzero_pd() }
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        // SAFETY: module docs.
        unsafe { _mm512_setr_pd(f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)) }
    }
    #[inline(always)]
    fn nonzero(x: Self) -> Self::Mask {
        // SAFETY: module docs.
        unsafe { _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(x, _mm512_setzero_pd()) }
    }
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        // SAFETY: the caller's, and module docs.
        unsafe { _mm512_loadu_pd(p) }
    }
    #[inline(always)]
    unsafe fn broadcast(p: *const f64) -> Self {
        // SAFETY: the caller's, and module docs.
        unsafe { _mm512_set1_pd(*p) }
    }
    #[inline(always)]
    fn mul(a: Self, b: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm512_mul_pd(a, b) }
    }
    #[inline(always)]
    fn fmadd(a: Self, b: Self, c: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm512_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    fn from_point(x: Self, p: f64) -> Self {
        // SAFETY: module docs.
        unsafe {
            let lanes = _mm512_setr_pd(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0);
            let ge1 = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(_mm512_set1_pd(p), lanes);
            _mm512_maskz_mov_pd(ge1, x)
        }
    }
    #[inline(always)]
    fn blend(m: Self::Mask, a: Self, b: Self) -> Self {
        // SAFETY: module docs.
        unsafe { _mm512_mask_blend_pd(m, a, b) }
    }
    #[inline(always)]
    fn shift_in(a: Self, first: Self) -> Self {
        // valignq (a, first, 7) = [first_7, a_0, ..., a_6].
        // SAFETY: module docs.
        unsafe {
            _mm512_castsi512_pd(_mm512_alignr_epi64::<7>(
                _mm512_castpd_si512(a),
                _mm512_castpd_si512(first),
            ))
        }
    }
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn sweep_band(
        band: Band<'_, Self>,
        at: Span,
        inp: &Input<'_>,
        cin: &Carry<Self>,
        cout: &mut Carry<Self>,
    ) {
        lagged::sweep_band(band, at, inp, cin, cout)
    }
}
