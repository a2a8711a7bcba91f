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
//!   window's truncation error of 1e-5 in H(k) (see `hertz_weights`).
//!
//! The direct sum wins only for short windows on short grids (the
//! contact patch spans few points); a coarse grid, where the weights'
//! sinc tails make the window long (thousands of weights at dx near a),
//! costs N^2 direct and N log N by FFT.

use std::sync::Arc;

use num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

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

pub(crate) struct FftConvolver {
    points: usize,
    forward: Arc<dyn RealToComplex<f64>>,
    inverse: Arc<dyn ComplexToReal<f64>>,
    /// The weights' spectrum, divided by L (the inverse FFT's scale).
    kernel: Vec<Complex64>,
    buffer: Vec<f64>,
    spectrum: Vec<Complex64>,
    scratch: Vec<Complex64>,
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

impl FftConvolver {
    fn new(weights: &[f64], points: usize) -> FftConvolver {
        let l = fft_length(points, weights.len());
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(l);
        let inverse = planner.plan_fft_inverse(l);
        let half = weights.len() / 2;
        let reach = half.min(points - 1);
        // c_m at index m mod L for |m| <= min(h, N - 1): farther weights
        // meet no grid point.
        let mut buffer = forward.make_input_vec();
        for m in -(reach as isize)..=(reach as isize) {
            buffer[m.rem_euclid(l as isize) as usize] = weights[(half as isize + m) as usize];
        }
        let mut kernel = forward.make_output_vec();
        let mut scratch = forward.make_scratch_vec();
        if scratch.len() < inverse.get_scratch_len() {
            scratch.resize(inverse.get_scratch_len(), Complex64::new(0.0, 0.0));
        }
        // The lengths are the plan's own, so the transform cannot fail.
        let _ = forward.process_with_scratch(&mut buffer, &mut kernel, &mut scratch);
        let scale = 1.0 / l as f64;
        for k in &mut kernel {
            *k *= scale;
        }
        let spectrum = forward.make_output_vec();
        FftConvolver {
            points,
            forward,
            inverse,
            kernel,
            buffer,
            spectrum,
            scratch,
        }
    }

    #[cfg(test)]
    fn apply(&mut self, z: &[f64]) -> Vec<f64> {
        self.convolve(|input| input.copy_from_slice(z)).to_vec()
    }

    /// c * z in the first N doubles of the buffer (the rest scratch), z
    /// written there by `fill`.
    #[inline]
    fn convolve(&mut self, fill: impl FnOnce(&mut [f64])) -> &[f64] {
        let n = self.points;
        fill(&mut self.buffer[..n]);
        self.buffer[n..].fill(0.0);
        let _ = self.forward.process_with_scratch(
            &mut self.buffer,
            &mut self.spectrum,
            &mut self.scratch,
        );
        for (s, k) in self.spectrum.iter_mut().zip(&self.kernel) {
            *s *= k;
        }
        // The spectrum of a real sequence: its DC and Nyquist bins are real
        // (the inverse ignores, and reports, any imaginary part there).
        let last = self.spectrum.len() - 1;
        self.spectrum[0].im = 0.0;
        self.spectrum[last].im = 0.0;
        let _ = self.inverse.process_with_scratch(
            &mut self.spectrum,
            &mut self.buffer,
            &mut self.scratch,
        );
        &self.buffer[..n]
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
