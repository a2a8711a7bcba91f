//! Amplitude spectra of profiles (the paper's figs 3-6) and the growth-rate
//! fit of fig 7.
//!
//! A profile z(x_j), j = 0..N-1, on a grid of spacing dx has the DFT
//! Z_k = sum_j z_j e^{-2 pi i k j / N}. Its *amplitude spectrum* is the
//! single-sided amplitude 2 |Z_k| / N (|Z_k| / N at k = 0 and at k = N/2): a
//! sinusoid of amplitude A at a bin frequency shows as A. Bin k is the
//! wavelength N dx / k and the frequency at mean speed f_k = k V / (N dx).

use std::sync::Arc;

use corrugation_fft::RealToComplex;
use num_complex::Complex64;

use crate::error::{Error, Result, require_positive};

/// One bin of an amplitude spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumBin {
    /// Frequency at mean speed f_k = k V / (N dx), Hz.
    pub frequency_hz: f64,
    /// Wavelength N dx / k, m.
    pub wavelength_m: f64,
    /// Single-sided amplitude, in the profile's unit (m).
    pub amplitude: f64,
}

/// A reusable real FFT for profiles of one length (a clone shares the
/// plan and has buffers of its own, for another thread).
#[derive(Clone)]
pub struct SpectrumAnalyser {
    fft: Arc<dyn RealToComplex<f64>>,
    points: usize,
    dx: f64,
    mean_speed: f64,
    input: Vec<f64>,
    output: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for SpectrumAnalyser {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrumAnalyser")
            .field("points", &self.points)
            .field("dx", &self.dx)
            .field("mean_speed", &self.mean_speed)
            .finish()
    }
}

impl SpectrumAnalyser {
    /// Plans the FFT for `points` samples at spacing `dx` (m), frequencies at
    /// mean speed `mean_speed` (m/s).
    pub fn new(points: usize, dx: f64, mean_speed: f64) -> Result<Self> {
        require_positive("dx", dx)?;
        require_positive("mean_speed", mean_speed)?;
        if points < 2 {
            return Err(Error::invalid("points", points, "need at least 2 samples"));
        }
        let fft = corrugation_fft::real_forward(points);
        let input = fft.make_input_vec();
        let output = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        Ok(SpectrumAnalyser {
            fft,
            points,
            dx,
            mean_speed,
            input,
            output,
            scratch,
        })
    }

    /// Frequency of bin k, Hz.
    pub fn frequency_of_bin(&self, k: usize) -> f64 {
        k as f64 * self.mean_speed / (self.points as f64 * self.dx)
    }

    fn transform(&mut self, profile: &[f64]) -> Result<()> {
        if profile.len() != self.points {
            return Err(Error::invalid(
                "profile",
                profile.len(),
                format!("length differs from the planned {}", self.points),
            ));
        }
        self.input.copy_from_slice(profile);
        self.fft
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .map_err(|e| Error::invalid("profile", "fft", e.to_string()))
    }

    /// The first bin k >= 1 whose frequency satisfies `pred`, false then
    /// true as k rises (the number of bins where it holds for none).
    fn first_bin(&self, pred: impl Fn(f64) -> bool) -> usize {
        let (mut lo, mut hi) = (1, self.output.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if pred(self.frequency_of_bin(mid)) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        lo
    }

    /// Whether bin k is the mean or the Nyquist bin (counted once).
    fn is_edge(&self, k: usize) -> bool {
        k == 0 || (self.points.is_multiple_of(2) && k == self.points / 2)
    }

    fn amplitude_of(&self, k: usize) -> f64 {
        let n = self.points as f64;
        let f = if self.is_edge(k) { 1.0 } else { 2.0 };
        f * self.output[k].norm() / n
    }

    /// The amplitude spectrum, bins k = 1..=N/2 (the mean, k = 0, left out).
    pub fn spectrum(&mut self, profile: &[f64]) -> Result<Vec<SpectrumBin>> {
        self.transform(profile)?;
        Ok((1..self.output.len())
            .map(|k| SpectrumBin {
                frequency_hz: self.frequency_of_bin(k),
                wavelength_m: self.points as f64 * self.dx / k as f64,
                amplitude: self.amplitude_of(k),
            })
            .collect())
    }

    /// The largest spectral peak in the band [f_low, f_high] (Hz at mean
    /// speed): the bin of largest amplitude among the bins in the band.
    /// `None` if no bin lies in the band.
    pub fn peak_in_band(
        &mut self,
        profile: &[f64],
        f_low: f64,
        f_high: f64,
    ) -> Result<Option<SpectrumBin>> {
        self.transform(profile)?;
        Ok(self.peak_of_transform(f_low, f_high))
    }

    /// [`SpectrumAnalyser::peak_in_band`] of one profile for each band
    /// (f_low, f_high) of `bands`, from one transform: the same bins.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::spectrum::SpectrumAnalyser;
    /// let z: Vec<f64> = (0..1000).map(|j| (0.3 * j as f64).sin() + 0.1 * (0.05 * j as f64).cos()).collect();
    /// let mut a = SpectrumAnalyser::new(z.len(), 1e-3, 20.0)?;
    /// let both = a.peaks_in_bands(&z, &[(0.0, 500.0), (20.0, f64::INFINITY)])?;
    /// assert_eq!(both[0], a.peak_in_band(&z, 0.0, 500.0)?);
    /// assert_eq!(both[1], a.peak_in_band(&z, 20.0, f64::INFINITY)?);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn peaks_in_bands(
        &mut self,
        profile: &[f64],
        bands: &[(f64, f64)],
    ) -> Result<Vec<Option<SpectrumBin>>> {
        self.transform(profile)?;
        Ok(bands
            .iter()
            .map(|&(lo, hi)| self.peak_of_transform(lo, hi))
            .collect())
    }

    /// The peak in [f_low, f_high] of the last transform: the first bin of
    /// largest amplitude among the bins whose f_k lies in the band.
    ///
    /// The same bin and bits as comparing every bin's
    /// [`SpectrumAnalyser::amplitude_of`] (hypot) in turn, faster: f_k rises
    /// with k (a product and a quotient by positive constants, each rounded
    /// monotonically), so the band is one range of bins, found by
    /// bisection; and a bin whose amplitude from sqrt(re^2 + im^2) (within a
    /// few units of round-off of the hypot) lies below the best so far by
    /// more than 1e-9 of it cannot win, so its hypot is not formed.
    fn peak_of_transform(&self, f_low: f64, f_high: f64) -> Option<SpectrumBin> {
        // Bins below the band, then those not above it (a NaN bound
        // excludes nothing, as the comparisons do).
        let lo = self.first_bin(|f| f >= f_low || f_low.is_nan());
        let hi = self.first_bin(|f| f > f_high);
        let n = self.points as f64;
        let mut best: Option<SpectrumBin> = None;
        for k in lo..hi.max(lo) {
            if let Some(b) = best {
                let z = self.output[k];
                let sq = z.re * z.re + z.im * z.im;
                let f = if self.is_edge(k) { 1.0 } else { 2.0 };
                if sq.is_normal() && f * sq.sqrt() / n * (1.0 + 1e-9) < b.amplitude {
                    continue;
                }
            }
            let a = self.amplitude_of(k);
            if best.is_none_or(|b| a > b.amplitude) {
                best = Some(SpectrumBin {
                    frequency_hz: self.frequency_of_bin(k),
                    wavelength_m: self.points as f64 * self.dx / k as f64,
                    amplitude: a,
                });
            }
        }
        best
    }
}

/// The amplitude spectrum of `profile` (m) on a grid of spacing `dx` (m),
/// frequencies at mean speed `mean_speed` (m/s). See the module docs.
///
/// # Example
///
/// A 1 um sine of 74.5 mm over 5.96 m (80 whole wavelengths) is one line of
/// amplitude 1 um at 22.22 / 0.0745 = 298.26 Hz.
///
/// ```
/// use corrugation::spectrum::amplitude_spectrum;
/// let (dx, n) = (2e-4, 29_800);
/// let z: Vec<f64> = (0..n)
///     .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * dx / 0.0745).sin())
///     .collect();
/// let bins = amplitude_spectrum(&z, dx, 22.22).unwrap();
/// let peak = bins.iter().max_by(|a, b| a.amplitude.total_cmp(&b.amplitude)).unwrap();
/// assert!((peak.frequency_hz - 22.22 / 0.0745).abs() < 1e-9);
/// assert!((peak.amplitude - 1e-6).abs() < 1e-15);
/// ```
pub fn amplitude_spectrum(profile: &[f64], dx: f64, mean_speed: f64) -> Result<Vec<SpectrumBin>> {
    SpectrumAnalyser::new(profile.len(), dx, mean_speed)?.spectrum(profile)
}

/// The single-sided amplitude 2 |sum_j z_j e^{-i w x_j / V}| / N at one
/// frequency f (any frequency, not only a bin), with a precomputed table:
/// 2 N flops per profile, for per-pass growth tracking.
#[derive(Debug, Clone)]
pub struct SingleFrequency {
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl SingleFrequency {
    /// Table for `points` samples at spacing `dx` (m), frequency `frequency_hz`
    /// at mean speed `mean_speed` (m/s).
    pub fn new(points: usize, dx: f64, mean_speed: f64, frequency_hz: f64) -> Result<Self> {
        require_positive("dx", dx)?;
        require_positive("mean_speed", mean_speed)?;
        require_positive("frequency_hz", frequency_hz)?;
        if points < 2 {
            return Err(Error::invalid("points", points, "need at least 2 samples"));
        }
        let (sin, cos) = (0..points)
            .map(|j| {
                // Reduce the phase exactly in turns to keep accuracy for long tracks.
                let turns = (frequency_hz * dx / mean_speed * j as f64).fract();
                (std::f64::consts::TAU * turns).sin_cos()
            })
            .unzip();
        Ok(SingleFrequency { cos, sin })
    }

    /// 2 |sum_j z_j e^{-i w x_j / V}| / N.
    pub fn amplitude(&self, profile: &[f64]) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for ((z, c), s) in profile.iter().zip(&self.cos).zip(&self.sin) {
            re += z * c;
            im -= z * s;
        }
        2.0 * re.hypot(im) / self.cos.len() as f64
    }

    /// ln of [`SingleFrequency::amplitude`].
    pub fn log_amplitude(&self, profile: &[f64]) -> f64 {
        self.amplitude(profile).ln()
    }
}

/// The growth rate as the least-squares slope of ln amplitude `log_amplitude`
/// against pass number `passes` (fig 7): ln amplitude per pass. Refuses fewer
/// than two points, non-finite values and a constant pass number.
pub fn fit_growth_rate(passes: &[f64], log_amplitude: &[f64]) -> Result<f64> {
    if passes.len() != log_amplitude.len() || passes.len() < 2 {
        return Err(Error::invalid(
            "passes",
            passes.len(),
            "need at least two (pass, ln amplitude) points of equal count",
        ));
    }
    if let Some(bad) = log_amplitude.iter().find(|v| !v.is_finite()) {
        return Err(Error::Accuracy {
            reason: format!("ln amplitude {bad} is not finite (a zero or overflowing spectrum)"),
        });
    }
    let n = passes.len() as f64;
    let mx = passes.iter().sum::<f64>() / n;
    let my = log_amplitude.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in passes.iter().zip(log_amplitude) {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
    }
    if sxx == 0.0 {
        return Err(Error::invalid("passes", mx, "all pass numbers are equal"));
    }
    Ok(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn sine_at_a_bin_shows_its_amplitude() {
        let (n, dx, v) = (1000, 1e-3, 20.0);
        // Bin 37: wavelength n dx / 37.
        let lam = n as f64 * dx / 37.0;
        let z: Vec<f64> = (0..n)
            .map(|j| 3e-6 * (TAU * j as f64 * dx / lam + 0.4).sin())
            .collect();
        let s = amplitude_spectrum(&z, dx, v).unwrap();
        let b = s[36];
        assert!((b.wavelength_m - lam).abs() < 1e-15);
        assert!((b.frequency_hz - v / lam).abs() < 1e-9);
        // FFT rounding ~ 1e-15 relative.
        assert!((b.amplitude - 3e-6).abs() < 1e-18, "{}", b.amplitude);
        let mut an = SpectrumAnalyser::new(n, dx, v).unwrap();
        let p = an.peak_in_band(&z, 100.0, 2000.0).unwrap().unwrap();
        assert!((p.frequency_hz - v / lam).abs() < 1e-9);
        let single = SingleFrequency::new(n, dx, v, v / lam).unwrap();
        assert!((single.amplitude(&z) - 3e-6).abs() < 1e-17);
    }

    #[test]
    fn growth_fit_recovers_a_line() {
        let x: Vec<f64> = (0..10).map(|k| k as f64).collect();
        let y: Vec<f64> = x.iter().map(|k| 0.25 * k - 3.0).collect();
        assert!((fit_growth_rate(&x, &y).unwrap() - 0.25).abs() < 1e-14);
        assert!(fit_growth_rate(&x[..1], &y[..1]).is_err());
    }

    /// The peak of a band as every bin's hypot compared in turn finds it
    /// (the method `peak_of_transform` replaced).
    fn peak_by_every_bin(a: &SpectrumAnalyser, f_low: f64, f_high: f64) -> Option<SpectrumBin> {
        let mut best: Option<SpectrumBin> = None;
        for k in 1..a.output.len() {
            let f = a.frequency_of_bin(k);
            if f < f_low || f > f_high {
                continue;
            }
            let amp = a.amplitude_of(k);
            if best.is_none_or(|b| amp > b.amplitude) {
                best = Some(SpectrumBin {
                    frequency_hz: f,
                    wavelength_m: a.points as f64 * a.dx / k as f64,
                    amplitude: amp,
                });
            }
        }
        best
    }

    proptest::proptest! {
        /// The bisected band and the skipped hypots give the bin and bits
        /// of every bin compared in turn, on profiles with equal lines
        /// (ties), a dominant line and noise, on bands of every kind.
        #[test]
        fn the_band_peak_is_every_bins_peak(
            n in 2usize..600,
            lines in proptest::collection::vec((1usize..300, -1e-6f64..1e-6), 0..4),
            noise in proptest::collection::vec(-1e-9f64..1e-9, 600),
            band in (0.0f64..12_000.0, 0.0f64..12_000.0),
            special in 0usize..4,
        ) {
            let z: Vec<f64> = (0..n)
                .map(|j| {
                    noise[j] + lines.iter().map(|&(k, a)| a * (TAU * (k * j) as f64 / n as f64).cos()).sum::<f64>()
                })
                .collect();
            let mut a = SpectrumAnalyser::new(n, 2e-4, 22.22).unwrap();
            let (lo, hi) = match special {
                0 => band,
                1 => (band.0, f64::INFINITY),
                2 => (f64::NAN, band.1),
                _ => (band.0, f64::NAN),
            };
            let ours = a.peak_in_band(&z, lo, hi).unwrap();
            let every = peak_by_every_bin(&a, lo, hi);
            proptest::prop_assert_eq!(
                ours.map(|b| (b.frequency_hz.to_bits(), b.wavelength_m.to_bits(), b.amplitude.to_bits())),
                every.map(|b| (b.frequency_hz.to_bits(), b.wavelength_m.to_bits(), b.amplitude.to_bits()))
            );
        }
    }
}
