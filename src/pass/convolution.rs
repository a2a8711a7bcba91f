//! The contact filter's convolution along the rail: out_j = sum_m c_m
//! z_{j-m} (m = -M..=M, the profile zero outside the grid [0, N)), with the
//! weights c_m of [`super::time_domain::hertz_weights`]. Two algorithms,
//! chosen by their cost as rustfft's planner chooses its algorithm:
//!
//! * direct: weight by weight over contiguous ranges (it vectorises),
//!   [`convolution_terms`] multiply-adds; plain multiplies and adds, so it
//!   rounds the same with and without FMA, every out_j summing its terms
//!   in weight order;
//! * by FFT: the linear convolution as a circular one of length L >= N +
//!   min(M, N - 1) (no wrapped term reaches [0, N)), two real FFTs of L per
//!   profile after one for the weights. Its rounding error is that of the
//!   FFT, a few 1e-16 times log2 L times max |z| sum |c_m|, beside the
//!   window's truncation error of 1e-5 in H(k) (see `hertz_weights`). The
//!   real FFTs are realfft's (a complex FFT of L / 2 by rustfft and a pass
//!   of twiddles over the bins), done here with realfft's own operations
//!   so that the pass after the forward FFT, the product with the weights'
//!   spectrum and the pass before the inverse are one pass over the bins
//!   (two pairs of bins to an AVX register): realfft's bits, tested
//!   against realfft itself.
//!
//! The direct sum wins only for short windows on short grids (the
//! contact patch spans few points); a coarse grid, where the weights'
//! sinc tails make the window long (thousands of weights at dx near a),
//! costs N^2 direct and N log N by FFT.

use std::sync::Arc;

use corrugation_fft::Fft;
use num_complex::Complex64;

/// The multiply-adds of one direct convolution of `weights` (odd, centred)
/// weights over `points` grid points, the profile zero outside: weight m
/// (|m| <= h) meets max(0, N - |m|) points, so N (2 h + 1) - h (h + 1) when
/// h < N and N^2 when the window outreaches the grid.
///
/// # Example
/// ```
/// use corrugation::pass::convolution::convolution_terms;
/// assert_eq!(convolution_terms(5, 3), 13.0); // 5 + 4 + 4
/// assert_eq!(convolution_terms(3, 9), 9.0); // the window outreaches the grid
/// ```
pub fn convolution_terms(points: usize, weights: usize) -> f64 {
    let (n, h) = (points as f64, (weights / 2) as f64);
    if weights == 0 {
        0.0
    } else if h < n {
        n * (2.0 * h + 1.0) - h * (h + 1.0)
    } else {
        n * n
    }
}

/// Multiply-add equivalents of one real FFT of length L per L log2 L
/// (measured on the filter case of `cargo bench --bench simulate`: a real
/// FFT of 31,104 points takes about 0.12 ms, as long as 4.9e5 direct
/// multiply-adds at the direct sum's 4.1e9 per second; L log2 L = 4.6e5).
const FFT_COST_PER_L_LOG2_L: f64 = 1.0;

/// The FFT length for `points` grid points and a window of `weights`:
/// the smallest even 2^a 3^b >= N + min(h, N - 1).
fn fft_length(points: usize, weights: usize) -> usize {
    let h = (weights / 2).min(points.saturating_sub(1));
    let need = (points + h).max(2);
    let mut best = usize::MAX;
    let mut p3 = 1usize;
    while p3 < 2 * need {
        let mut len = 2 * p3;
        while len < need {
            len *= 2;
        }
        best = best.min(len);
        p3 *= 3;
    }
    best
}

/// The cost, in multiply-add equivalents, of one convolution of `weights`
/// weights over `points` grid points by FFT: two real FFTs of L and L / 2
/// complex products, plus half the weights' FFT (one per pass, shared by
/// the pass's two convolutions).
pub fn fft_convolution_cost(points: usize, weights: usize) -> f64 {
    let l = fft_length(points, weights) as f64;
    2.5 * FFT_COST_PER_L_LOG2_L * l * l.log2() + 2.0 * l
}

/// The cost of one convolution (multiply-add equivalents) by the cheaper
/// algorithm, the one the filtered pass takes.
pub fn convolution_cost(points: usize, weights: usize) -> f64 {
    convolution_terms(points, weights).min(fft_convolution_cost(points, weights))
}

/// A convolution planned for one grid length: the algorithm of the lower
/// [`convolution_cost`], with its FFT plans and the weights' spectrum.
pub(crate) enum Convolver<'a> {
    /// The weights, the input and the output buffers (reused from pass to
    /// pass; the input of the planned length).
    Direct(&'a [f64], Vec<f64>, Vec<f64>),
    Fft(Box<FftConvolver>),
}

impl<'a> Convolver<'a> {
    /// Plans the convolution of `weights` (odd length, centred) over
    /// `points` grid points.
    pub(crate) fn new(weights: &'a [f64], points: usize) -> Convolver<'a> {
        let direct = convolution_terms(points, weights.len());
        if points < 2 || direct <= fft_convolution_cost(points, weights.len()) {
            return Convolver::Direct(weights, vec![0.0; points], Vec::new());
        }
        Convolver::Fft(Box::new(FftConvolver::new(weights, points)))
    }

    /// out = c * z (`z` of the planned length).
    pub(crate) fn apply(&mut self, z: &[f64]) -> Vec<f64> {
        self.apply_with(z, <[f64]>::to_vec)
    }

    /// `sink(c * z)` (`z` of the planned length), c * z lent from the
    /// plan's own buffer: no allocation past the first call, the bits of
    /// [`Convolver::apply`].
    #[inline]
    pub(crate) fn apply_with<R>(&mut self, z: &[f64], sink: impl FnOnce(&[f64]) -> R) -> R {
        self.apply_filled(|input| input.copy_from_slice(z), sink)
    }

    /// `sink(c * z)` where `fill` writes z into the plan's own input
    /// buffer (the planned length; `fill` must set every element: the
    /// buffer holds the last convolution's leftovers), so that z needs no
    /// buffer of its own; the bits of [`Convolver::apply`] of that z.
    /// Inlined, so that the spectra's products compile for the caller's
    /// instruction set (plain multiplies and adds, the same bits in any).
    #[inline]
    pub(crate) fn apply_filled<R>(
        &mut self,
        fill: impl FnOnce(&mut [f64]),
        sink: impl FnOnce(&[f64]) -> R,
    ) -> R {
        match self {
            Convolver::Direct(w, input, out) => {
                fill(input);
                convolve_direct_into(w, input, out);
                sink(out)
            }
            Convolver::Fft(f) => sink(f.convolve(fill)),
        }
    }
}

/// The convolution by FFT: the linear convolution as a circular one of
/// length L (even), each real FFT of L done as realfft 3.5 does it (a
/// complex FFT of L / 2 with rustfft's plan, then realfft's twiddles), with
/// the same operations in the same order, so the same bits (tested against
/// realfft itself); between the forward and the inverse FFT one pass over
/// the spectrum does realfft's post-processing, the product with the
/// weights' spectrum and realfft's pre-processing of the inverse, pair of
/// bins by pair of bins (see `FftConvolver::fused_spectrum`).
pub(crate) struct FftConvolver {
    points: usize,
    /// The complex FFTs of L / 2 (the plans realfft makes inside).
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// realfft's twiddles of the forward transform, e^(-2 pi i k / L) / 2,
    /// k = 1, 2, ..., and of the inverse, e^(2 pi i k / L).
    twiddles: Vec<Complex64>,
    inverse_twiddles: Vec<Complex64>,
    /// The weights' spectrum, divided by L (the inverse FFT's scale).
    kernel: Vec<Complex64>,
    buffer: Vec<f64>,
    spectrum: Vec<Complex64>,
    scratch: Vec<Complex64>,
    /// Two pairs of bins at a time with AVX (the same bits one at a time).
    simd: bool,
}

/// realfft's twiddle k of a real FFT of `len` points: e^(-2 pi i k / L),
/// its cosine and sine of the same angle, rounded the same way.
fn realfft_twiddle(k: usize, len: usize) -> Complex64 {
    let constant = -2f64 * std::f64::consts::PI / len as f64;
    let angle = constant * k as f64;
    Complex64::new(angle.cos(), angle.sin())
}

impl FftConvolver {
    fn new(weights: &[f64], points: usize) -> FftConvolver {
        let l = fft_length(points, weights.len());
        let (forward, inverse) = corrugation_fft::complex_pair(l / 2);
        // realfft's count: L / 4 - 1 pairs of bins (k, L / 2 - k) when 4 | L,
        // else (L - 2) / 4.
        let count = if l.is_multiple_of(4) {
            l / 4
        } else {
            l / 4 + 1
        };
        let twiddles = (1..count).map(|k| realfft_twiddle(k, l) * 0.5).collect();
        let inverse_twiddles = (1..count).map(|k| realfft_twiddle(k, l).conj()).collect();
        let zero = Complex64::new(0.0, 0.0);
        let scratch_len = forward
            .get_outofplace_scratch_len()
            .max(inverse.get_outofplace_scratch_len());
        let mut conv = FftConvolver {
            points,
            forward,
            inverse,
            twiddles,
            inverse_twiddles,
            kernel: Vec::new(),
            buffer: vec![0.0; l],
            spectrum: vec![zero; l / 2 + 1],
            scratch: vec![zero; scratch_len],
            simd: simd_available(),
        };
        let half = weights.len() / 2;
        let reach = half.min(points - 1);
        // c_m at index m mod L for |m| <= min(h, N - 1): farther weights
        // meet no grid point.
        for m in -(reach as isize)..=(reach as isize) {
            conv.buffer[m.rem_euclid(l as isize) as usize] = weights[(half as isize + m) as usize];
        }
        conv.forward_real();
        let scale = 1.0 / l as f64;
        conv.kernel = conv.spectrum.iter().map(|&k| k * scale).collect();
        conv
    }

    /// The buffer as L / 2 complex numbers (realfft's view of a real
    /// sequence: z_2j + i z_2j+1).
    fn buffer_complex(buffer: &mut [f64]) -> &mut [Complex64] {
        // SAFETY: Complex64 is repr(C) {re, im} of two f64 (alignment that of
        // f64); the buffer's length is even (L), so L / 2 complex numbers
        // cover it exactly, and the borrow is the buffer's.
        unsafe { std::slice::from_raw_parts_mut(buffer.as_mut_ptr().cast(), buffer.len() / 2) }
    }

    /// The spectrum (L / 2 + 1 bins) of the buffer, as realfft's
    /// `RealToComplexEven::process_with_scratch` forms it (the buffer
    /// overwritten).
    fn forward_real(&mut self) {
        let h = self.spectrum.len() - 1;
        let input = Self::buffer_complex(&mut self.buffer);
        self.forward.process_outofplace_with_scratch(
            input,
            &mut self.spectrum[..h],
            &mut self.scratch,
        );
        let s = &mut self.spectrum;
        let first = s[0];
        s[0] = Complex64::new(first.re + first.im, 0.0);
        s[h] = Complex64::new(first.re - first.im, 0.0);
        for (k, tw) in self.twiddles.iter().enumerate() {
            let (a, b) = forward_pair(s[k + 1], s[h - k - 1], *tw);
            s[k + 1] = a;
            s[h - k - 1] = b;
        }
        if s.len() % 2 == 1 {
            let c = s.len() / 2;
            s[c].im = -s[c].im;
        }
    }

    #[cfg(test)]
    fn apply(&mut self, z: &[f64]) -> Vec<f64> {
        self.convolve(|input| input.copy_from_slice(z)).to_vec()
    }

    /// c * z in the first N doubles of the buffer (the rest scratch), z
    /// written there by `fill`: realfft's forward FFT, the product with
    /// the weights' spectrum (num-complex's `*=`), the DC and Nyquist bins
    /// made real, realfft's inverse FFT, the bins' passes fused.
    #[inline]
    fn convolve(&mut self, fill: impl FnOnce(&mut [f64])) -> &[f64] {
        let n = self.points;
        fill(&mut self.buffer[..n]);
        self.buffer[n..].fill(0.0);
        let h = self.spectrum.len() - 1;
        let input = Self::buffer_complex(&mut self.buffer);
        self.forward.process_outofplace_with_scratch(
            input,
            &mut self.spectrum[..h],
            &mut self.scratch,
        );
        self.fused_spectrum();
        let output = Self::buffer_complex(&mut self.buffer);
        self.inverse.process_outofplace_with_scratch(
            &mut self.spectrum[..h],
            output,
            &mut self.scratch,
        );
        &self.buffer[..n]
    }

    /// Between the two complex FFTs: realfft's post-processing of the
    /// forward transform, the product with the weights' spectrum, the
    /// imaginary parts of the DC and Nyquist bins set to +0, realfft's
    /// pre-processing of the inverse, in one pass over the bins (two pairs
    /// of bins at a time on AVX, the same operations: plain multiplies,
    /// adds and subtractions, no fused multiply-add).
    fn fused_spectrum(&mut self) {
        let s = &mut self.spectrum;
        let h = s.len() - 1;
        let k = &self.kernel;
        // The DC and Nyquist bins, from bin 0 of the complex FFT.
        let first = s[0];
        let mut dc = Complex64::new(first.re + first.im, 0.0);
        let mut ny = Complex64::new(first.re - first.im, 0.0);
        dc *= k[0];
        ny *= k[h];
        dc.im = 0.0;
        ny.im = 0.0;
        let (sum, diff) = (dc + ny, dc - ny);
        s[0] = Complex64::new(sum.re - sum.im, diff.re - diff.im);
        s[h] = ny;
        let done = match self.simd {
            true => fused_pairs_simd(s, k, &self.twiddles, &self.inverse_twiddles),
            false => 0,
        };
        for j in done..self.twiddles.len() {
            let (a, b) = forward_pair(s[j + 1], s[h - j - 1], self.twiddles[j]);
            let (a, b) = (times(a, k[j + 1]), times(b, k[h - j - 1]));
            let (a, b) = inverse_pair(a, b, self.inverse_twiddles[j]);
            s[j + 1] = a;
            s[h - j - 1] = b;
        }
        if s.len() % 2 == 1 {
            let c = s.len() / 2;
            let mut x = Complex64::new(s[c].re, -s[c].im);
            x *= k[c];
            s[c] = (x + x).conj();
        }
    }
}

/// num-complex's `a *= b`: (a.re b.re - a.im b.im, a.im b.re + a.re b.im).
#[inline(always)]
fn times(mut a: Complex64, b: Complex64) -> Complex64 {
    a *= b;
    a
}

/// realfft's post-processing of the bins k and L / 2 - k (`a`, `b`) of
/// the forward transform with its twiddle `tw` (halved).
#[inline(always)]
fn forward_pair(a: Complex64, b: Complex64, tw: Complex64) -> (Complex64, Complex64) {
    let sum = a + b;
    let diff = a - b;
    let half = 0.5;
    let twiddled_re_sum = sum * tw.re;
    let twiddled_im_sum = sum * tw.im;
    let twiddled_re_diff = diff * tw.re;
    let twiddled_im_diff = diff * tw.im;
    let half_sum_re = half * sum.re;
    let half_diff_im = half * diff.im;
    let output_twiddled_real = twiddled_re_sum.im + twiddled_im_diff.re;
    let output_twiddled_im = twiddled_im_sum.im - twiddled_re_diff.re;
    (
        Complex64::new(
            half_sum_re + output_twiddled_real,
            half_diff_im + output_twiddled_im,
        ),
        Complex64::new(
            half_sum_re - output_twiddled_real,
            output_twiddled_im - half_diff_im,
        ),
    )
}

/// realfft's pre-processing of the bins k and L / 2 - k (`a`, `b`) for the
/// inverse transform with its twiddle `tw`.
#[inline(always)]
fn inverse_pair(a: Complex64, b: Complex64, tw: Complex64) -> (Complex64, Complex64) {
    let sum = a + b;
    let diff = a - b;
    let twiddled_re_sum = sum * tw.re;
    let twiddled_im_sum = sum * tw.im;
    let twiddled_re_diff = diff * tw.re;
    let twiddled_im_diff = diff * tw.im;
    let output_twiddled_real = twiddled_re_sum.im + twiddled_im_diff.re;
    let output_twiddled_im = twiddled_im_sum.im - twiddled_re_diff.re;
    (
        Complex64::new(sum.re - output_twiddled_real, diff.im - output_twiddled_im),
        Complex64::new(sum.re + output_twiddled_real, -output_twiddled_im - diff.im),
    )
}

/// Whether the CPU runs [`fused_pairs_simd`] two pairs at a time (AVX).
fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The pairs of bins (j + 1, L / 2 - j - 1) for j = 0, 2, 4, ... fused
/// (forward post-processing, product, inverse pre-processing) two pairs
/// at a time where the CPU has AVX; returns the first j left undone (the
/// caller does the rest one pair at a time).
fn fused_pairs_simd(
    s: &mut [Complex64],
    k: &[Complex64],
    tw: &[Complex64],
    itw: &[Complex64],
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if simd_available() {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { x86::fused_pairs_avx(s, k, tw, itw) };
    }
    let _ = (s, k, tw, itw);
    0
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use num_complex::Complex64;
    use std::arch::x86_64::*;

    /// Two complex numbers (re, im, re, im) from `p`.
    #[target_feature(enable = "avx")]
    #[inline]
    unsafe fn load(p: *const Complex64) -> __m256d {
        // SAFETY: the caller's: p points at two complex numbers.
        unsafe { _mm256_loadu_pd(p.cast()) }
    }

    /// The two complex numbers of `x` swapped.
    #[target_feature(enable = "avx")]
    #[inline]
    fn swap(x: __m256d) -> __m256d {
        _mm256_permute2f128_pd::<0x01>(x, x)
    }

    /// [`super::forward_pair`] and [`super::inverse_pair`] of lanes (re,
    /// im) per half: (x.im * t.re + y.re * t.im, x.im * t.im - y.re *
    /// t.re), from `t` and `tn` = (-t.im, -t.re) (a negated factor
    /// negates the product exactly, and x - (-p) = x + p, x + (-p) = x - p).
    #[target_feature(enable = "avx")]
    #[inline]
    fn twiddled(sum: __m256d, diff: __m256d, t: __m256d, tn: __m256d) -> __m256d {
        let p1 = _mm256_mul_pd(_mm256_permute_pd::<0b1111>(sum), t);
        let p2 = _mm256_mul_pd(_mm256_movedup_pd(diff), tn);
        _mm256_addsub_pd(p1, p2)
    }

    /// num-complex's a *= b per half.
    #[target_feature(enable = "avx")]
    #[inline]
    fn times(a: __m256d, b: __m256d) -> __m256d {
        let m1 = _mm256_mul_pd(a, _mm256_movedup_pd(b));
        let m2 = _mm256_mul_pd(
            _mm256_permute_pd::<0b0101>(a),
            _mm256_permute_pd::<0b1111>(b),
        );
        _mm256_addsub_pd(m1, m2)
    }

    /// [`super::fused_pairs_simd`] on AVX: pairs j and j + 1 in one
    /// register each side, the bins of the right side loaded from
    /// L / 2 - j - 2 and swapped.
    #[target_feature(enable = "avx")]
    pub(super) fn fused_pairs_avx(
        s: &mut [Complex64],
        k: &[Complex64],
        tw: &[Complex64],
        itw: &[Complex64],
    ) -> usize {
        let h = s.len() - 1;
        let pairs = tw.len();
        assert!(itw.len() == pairs && k.len() == s.len() && 2 * pairs < h);
        let sign = _mm256_set1_pd(-0.0);
        let im_sign = _mm256_setr_pd(0.0, -0.0, 0.0, -0.0);
        let mut j = 0;
        let sp = s.as_mut_ptr();
        while j + 2 <= pairs {
            // SAFETY: j + 1 <= pairs and h - j - 2 >= h - pairs > pairs: the
            // loads and stores are within s, k, tw and itw (asserted above).
            unsafe {
                let a = load(sp.add(j + 1));
                let b = swap(load(sp.add(h - j - 2)));
                let t = load(tw.as_ptr().add(j));
                let tn = _mm256_xor_pd(_mm256_permute_pd::<0b0101>(t), sign);
                // Forward post-processing.
                let (sum, diff) = (_mm256_add_pd(a, b), _mm256_sub_pd(a, b));
                let o = twiddled(sum, diff, t, tn);
                let half = _mm256_mul_pd(_mm256_set1_pd(0.5), _mm256_blend_pd::<0b1010>(sum, diff));
                let fa = _mm256_add_pd(half, o);
                let fb = _mm256_sub_pd(
                    _mm256_blend_pd::<0b1010>(half, o),
                    _mm256_blend_pd::<0b1010>(o, half),
                );
                // The product with the weights' spectrum.
                let pa = times(fa, load(k.as_ptr().add(j + 1)));
                let pb = times(fb, swap(load(k.as_ptr().add(h - j - 2))));
                // The inverse's pre-processing.
                let t = load(itw.as_ptr().add(j));
                let tn = _mm256_xor_pd(_mm256_permute_pd::<0b0101>(t), sign);
                let (sum, diff) = (_mm256_add_pd(pa, pb), _mm256_sub_pd(pa, pb));
                let o = twiddled(sum, diff, t, tn);
                let x = _mm256_blend_pd::<0b1010>(sum, diff);
                let ia = _mm256_sub_pd(x, o);
                // (sum.re + otr, -oti - diff.im) = (z0 - (-x0), z1 + (-x1)).
                let ib = _mm256_addsub_pd(_mm256_xor_pd(o, im_sign), _mm256_xor_pd(x, sign));
                _mm256_storeu_pd(sp.add(j + 1).cast(), ia);
                _mm256_storeu_pd(sp.add(h - j - 2).cast(), swap(ib));
            }
            j += 2;
        }
        j
    }
}

/// The direct convolution (see the module docs).
#[cfg(test)]
fn convolve_direct(weights: &[f64], z: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    convolve_direct_into(weights, z, &mut out);
    out
}

/// [`convolve_direct`] into `out` (resized to the length of `z`): out
/// zeroed, then each weight's terms added in weight order.
#[inline(always)]
fn convolve_direct_into(weights: &[f64], z: &[f64], out: &mut Vec<f64>) {
    let half = weights.len() / 2;
    let n = z.len();
    out.clear();
    out.resize(n, 0.0);
    for (idx, &c) in weights.iter().enumerate() {
        // m = idx - half: out[j] += c z[j - m] for 0 <= j, j - m < n.
        if idx >= half {
            let m = idx - half;
            if m < n {
                for (o, zv) in out[m..].iter_mut().zip(&z[..n - m]) {
                    *o += c * zv;
                }
            }
        } else {
            let m = half - idx;
            if m < n {
                for (o, zv) in out[..n - m].iter_mut().zip(&z[m..]) {
                    *o += c * zv;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::time_domain::hertz_weights;

    /// The closed form against the count of the terms the convolution
    /// adds (weight m meets the points j with 0 <= j - m < N).
    #[test]
    fn convolution_terms_count_the_overlaps() {
        for n in 0..40usize {
            for weights in [0usize, 1, 3, 7, 21, 79, 81, 201] {
                let h = (weights / 2) as isize;
                let brute: usize = if weights == 0 {
                    0
                } else {
                    (-h..=h)
                        .map(|m| {
                            (0..n as isize)
                                .filter(|j| (0..n as isize).contains(&(j - m)))
                                .count()
                        })
                        .sum()
                };
                assert_eq!(
                    convolution_terms(n, weights),
                    brute as f64,
                    "n {n}, w {weights}"
                );
            }
        }
    }

    /// The FFT convolution equals the direct one to its rounding (1e-14
    /// of max |z| sum |c|), on short and long windows, windows that
    /// outreach the grid, odd and even grid lengths.
    #[test]
    fn fft_equals_direct() {
        for (a, dx, n) in [
            (6e-3, 2e-4, 3001),
            (6e-3, 5e-3, 1200),
            (6e-3, 4e-3, 37),
            (6e-3, 1e-3, 2),
            (3e-3, 5e-3, 501),
        ] {
            let w = hertz_weights(a, dx);
            let z: Vec<f64> = (0..n)
                .map(|j| ((j * 7919 % 1009) as f64 / 1009.0 - 0.5) * 1e-6)
                .collect();
            let direct = convolve_direct(&w, &z);
            let fft = FftConvolver::new(&w, n).apply(&z);
            let scale = 1e-6 * w.iter().map(|c| c.abs()).sum::<f64>();
            for (j, (d, f)) in direct.iter().zip(&fft).enumerate() {
                assert!(
                    (d - f).abs() <= 1e-14 * scale,
                    "a {a} dx {dx} n {n} j {j}: {d} vs {f}"
                );
            }
        }
    }

    /// The convolution by FFT as it was done with realfft's real FFTs
    /// (the plans, the weights' spectrum, the product and the DC and
    /// Nyquist bins as `FftConvolver` made them before its passes over the
    /// bins were fused): the reference the fused one must equal bit for bit.
    fn realfft_convolve(weights: &[f64], z: &[f64]) -> Vec<f64> {
        let (points, l) = (z.len(), fft_length(z.len(), weights.len()));
        let (forward, inverse) = corrugation_fft::real_pair(l);
        let (half, reach) = (weights.len() / 2, (weights.len() / 2).min(points - 1));
        let mut buffer = forward.make_input_vec();
        for m in -(reach as isize)..=(reach as isize) {
            buffer[m.rem_euclid(l as isize) as usize] = weights[(half as isize + m) as usize];
        }
        let mut kernel = forward.make_output_vec();
        let mut scratch = forward.make_scratch_vec();
        scratch.resize(
            scratch.len().max(inverse.get_scratch_len()),
            Complex64::new(0.0, 0.0),
        );
        forward
            .process_with_scratch(&mut buffer, &mut kernel, &mut scratch)
            .unwrap();
        let scale = 1.0 / l as f64;
        for k in &mut kernel {
            *k *= scale;
        }
        let mut buffer = forward.make_input_vec();
        buffer[..points].copy_from_slice(z);
        let mut spectrum = forward.make_output_vec();
        forward
            .process_with_scratch(&mut buffer, &mut spectrum, &mut scratch)
            .unwrap();
        for (s, k) in spectrum.iter_mut().zip(&kernel) {
            *s *= k;
        }
        let last = spectrum.len() - 1;
        spectrum[0].im = 0.0;
        spectrum[last].im = 0.0;
        inverse
            .process_with_scratch(&mut spectrum, &mut buffer, &mut scratch)
            .unwrap();
        buffer.truncate(points);
        buffer
    }

    /// The fused passes over the bins (realfft's post-processing, the
    /// product, realfft's pre-processing, two pairs of bins at a time with
    /// AVX and one at a time without) give realfft's bits, sign of zero
    /// included: FFT lengths 4 k and 4 k + 2 (a centre bin or none, an odd
    /// number of pairs or an even one), from 2 points to the paper's
    /// 31,104; profiles with exact zeros, negative zeros and a wide range
    /// of magnitudes; a plan reused.
    #[test]
    fn fused_bins_give_the_bits_of_realfft() {
        let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut residues = [0usize; 4];
        let mut centre = [false; 2];
        for (nw, n) in [
            (3, 2),
            (3, 3),
            (5, 4),
            (5, 5),
            (7, 9),
            (9, 16),
            (13, 12),
            (21, 40),
            (41, 101),
            (101, 100),
            (161, 400),
            (101, 500),
            (301, 1000),
            (107, 30_000),
        ] {
            let h = nw / 2;
            let w: Vec<f64> = (0..nw)
                .map(|i| 1.0 / (1.0 + (i as f64 - h as f64).powi(2)))
                .collect();
            let l = fft_length(n, nw);
            residues[l % 4] += 1;
            centre[usize::from(l.is_multiple_of(4))] = true;
            let profile = |seed: usize| -> Vec<f64> {
                (0..n)
                    .map(|j| match (j * 7919 + seed) % 1009 {
                        r if r % 11 == 0 => 0.0,
                        r if r % 13 == 0 => -0.0,
                        r => (r as f64 / 1009.0 - 0.5) * 10f64.powi((r % 9) as i32 - 6),
                    })
                    .collect()
            };
            for simd in [true, false] {
                let mut conv = FftConvolver::new(&w, n);
                conv.simd = simd && conv.simd;
                for seed in [1, 500] {
                    let z = profile(seed);
                    let want = realfft_convolve(&w, &z);
                    assert_eq!(
                        bits(&conv.apply(&z)),
                        bits(&want),
                        "{nw} weights, {n} points, L {l}, simd {simd}"
                    );
                }
            }
        }
        assert!(residues[0] > 2 && residues[2] > 2, "{residues:?}");
        assert_eq!(centre, [true, true]);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// Any grid, any window, any profile (zeros and negative zeros
        /// among the values): the fused passes over the bins give
        /// realfft's bits, with AVX and without.
        #[test]
        fn fused_bins_give_the_bits_of_realfft_on_any_input(
            n in 2usize..700,
            h in 0usize..200,
            seed in 0u64..u64::MAX,
        ) {
            let mut state = seed | 1;
            let mut next = move || {
                // xorshift64*: values in [-1, 1), every 17th an exact
                // zero of either sign.
                state ^= state >> 12;
                state ^= state << 25;
                state ^= state >> 27;
                let r = state.wrapping_mul(0x2545_f491_4f6c_dd1d);
                match r % 17 {
                    0 => if r & 64 == 0 { 0.0 } else { -0.0 },
                    _ => (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0,
                }
            };
            let w: Vec<f64> = (0..2 * h + 1).map(|_| next()).collect();
            let z: Vec<f64> = (0..n).map(|_| next() * 1e-6).collect();
            let want = realfft_convolve(&w, &z);
            let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            for simd in [true, false] {
                let mut conv = FftConvolver::new(&w, n);
                conv.simd = simd && conv.simd;
                proptest::prop_assert_eq!(bits(&conv.apply(&z)), bits(&want));
            }
        }
    }

    /// A plan applied again gives the bits of a fresh plan (its buffers,
    /// reused, keep nothing of the last profile: the FFT's padding is
    /// zeroed again), by either algorithm; `apply_with` lends what `apply`
    /// returns.
    #[test]
    fn reused_plans_give_the_bits_of_fresh_ones() {
        let mut algorithms = (false, false);
        for (a, dx, n) in [(6e-3, 2e-4, 3001), (6e-3, 4e-3, 37), (1e-3, 2e-4, 500)] {
            let w = hertz_weights(a, dx);
            let profile = |seed: usize| -> Vec<f64> {
                (0..n)
                    .map(|j| ((j * 7919 + seed) % 1009) as f64 / 1009.0 - 0.5)
                    .collect()
            };
            let (z1, z2) = (profile(1), profile(500));
            let mut reused = Convolver::new(&w, n);
            match reused {
                Convolver::Direct(..) => algorithms.0 = true,
                Convolver::Fft(_) => algorithms.1 = true,
            }
            let first = reused.apply(&z1);
            let again = reused.apply_with(&z2, |c| c.to_vec());
            let fresh = Convolver::new(&w, n).apply(&z2);
            let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&again), bits(&fresh), "a {a} dx {dx} n {n}");
            assert_ne!(bits(&first), bits(&fresh));
            assert_eq!(bits(&reused.apply(&z1)), bits(&first));
        }
        assert_eq!(algorithms, (true, true), "both algorithms tried");
    }

    /// The planner takes the direct sum for short windows on short grids
    /// and the FFT for long ones; the FFT length fits the linear
    /// convolution and is a 2^a 3^b.
    #[test]
    fn planner_and_lengths() {
        assert!(matches!(
            Convolver::new(&[0.25, 0.5, 0.25], 100),
            Convolver::Direct(..)
        ));
        let w = hertz_weights(6e-3, 5e-3);
        assert!(w.len() > 8000);
        assert!(matches!(Convolver::new(&w, 1200), Convolver::Fft(_)));
        for (n, nw) in [(2, 3), (1200, 8197), (30_000, 107), (1000, 1)] {
            let l = fft_length(n, nw);
            assert!(
                l >= n + (nw / 2).min(n - 1) && l.is_multiple_of(2),
                "{n} {nw} {l}"
            );
            let mut r = l;
            while r.is_multiple_of(2) {
                r /= 2;
            }
            while r.is_multiple_of(3) {
                r /= 3;
            }
            assert_eq!(r, 1, "{l}");
        }
    }
}
