//! Rail roughness in one-third-octave wavelength bands, the convention of
//! EN 15610 (and ISO 3095): the level of a band is
//!
//! ```text
//! L = 10 log10( r_rms^2 / r0^2 )  dB re r0 = 1 um
//! ```
//!
//! with r_rms the root-mean-square roughness of the band. Band centres
//! follow the standard base-10 one-third-octave series, lambda_c =
//! 10^(k/10) m (nominal 1000, 800, 630, ..., 31.5, 25, 20, ... mm), and each
//! band holds wavelengths in [lambda_c 10^(-1/20), lambda_c 10^(1/20)).
//!
//! A profile is analysed by one FFT of the whole record: the chord between
//! its first and last samples is subtracted (so the periodic extension has
//! no step, which would leak power from long wavelengths into the short
//! bands as 1/k^2) and so is the mean; the one-sided power of each spectral
//! line is its contribution to the mean square (Parseval), and a band's
//! mean square is the sum over its lines. No window is applied.

use num_complex::Complex64;

use crate::error::{Error, Result};

/// Reference roughness r0 = 1 um, in metres.
pub const REFERENCE_ROUGHNESS: f64 = 1e-6;

/// Fewest spectral lines a band must hold to be reported.
pub const MIN_LINES_PER_BAND: usize = 3;

/// Fewest samples of a roughness profile.
pub const MIN_PROFILE_SAMPLES: usize = 64;

/// Fewest samples per wavelength at a band's short edge (above Nyquist's 2).
pub const MIN_SAMPLES_PER_WAVELENGTH: f64 = 4.0;

/// Relative tolerance of a uniform spacing: every step of a profile within
/// this fraction of the mean spacing (also `formats::SPACING_TOLERANCE`,
/// the profile parser's).
pub const SPACING_TOLERANCE: f64 = 1e-3;

/// A one-third-octave wavelength band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThirdOctaveBand {
    /// k in lambda_c = 10^(k/10) m (k = -15 is 31.6 mm, nominal 31.5).
    pub index: i32,
    /// Exact centre wavelength, m.
    pub centre_m: f64,
    /// Shorter edge, m.
    pub lower_m: f64,
    /// Longer edge, m.
    pub upper_m: f64,
    /// Nominal (preferred-number) centre, mm.
    pub nominal_mm: f64,
}

/// The R10 preferred numbers that name one-third-octave bands.
const PREFERRED: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];

impl ThirdOctaveBand {
    /// The band with centre 10^(k/10) m.
    pub fn new(index: i32) -> Self {
        let centre = 10f64.powf(index as f64 / 10.0);
        let edge = 10f64.powf(1.0 / 20.0);
        let mm = index + 30; // 10^(k/10) m = 10^((k+30)/10) mm
        let decade = mm.div_euclid(10);
        let nominal = PREFERRED[mm.rem_euclid(10) as usize] * 10f64.powi(decade);
        ThirdOctaveBand {
            index,
            centre_m: centre,
            lower_m: centre / edge,
            upper_m: centre * edge,
            nominal_mm: nominal,
        }
    }

    /// The band whose nominal or exact centre is within 3 % of
    /// `wavelength_m`, if any.
    pub fn nearest(wavelength_m: f64) -> Option<Self> {
        if !(wavelength_m.is_finite() && wavelength_m > 0.0) {
            return None;
        }
        let k = (10.0 * wavelength_m.log10()).round() as i32;
        let b = Self::new(k);
        let close = |c: f64| (wavelength_m / c - 1.0).abs() < 0.03;
        (close(b.centre_m) || close(b.nominal_mm * 1e-3)).then_some(b)
    }

    /// Whether `wavelength_m` lies in the band.
    pub fn contains(&self, wavelength_m: f64) -> bool {
        wavelength_m >= self.lower_m && wavelength_m < self.upper_m
    }
}

/// The level in dB re 1 um of a mean-square roughness (m^2).
///
/// # Example
///
/// An rms roughness of 1 um is 0 dB; 10 um is 20 dB.
///
/// ```
/// use corrugation::roughness::{level_db, mean_square_of_level};
/// assert_eq!(level_db(1e-12), 0.0);
/// assert!((level_db(1e-10) - 20.0).abs() < 1e-12);
/// assert!((mean_square_of_level(20.0) / 1e-10 - 1.0).abs() < 1e-12);
/// ```
pub fn level_db(mean_square: f64) -> f64 {
    10.0 * (mean_square / (REFERENCE_ROUGHNESS * REFERENCE_ROUGHNESS)).log10()
}

/// The mean-square roughness (m^2) of a level in dB re 1 um.
pub fn mean_square_of_level(level_db: f64) -> f64 {
    REFERENCE_ROUGHNESS * REFERENCE_ROUGHNESS * 10f64.powf(level_db / 10.0)
}

/// A uniformly sampled roughness profile z(x), SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Sample spacing dx, m.
    pub spacing: f64,
    /// Heights z, m.
    pub heights: Vec<f64>,
}

impl Profile {
    /// A profile from positions (m) and heights (m); the positions must be
    /// increasing and uniformly spaced to 0.1 % of the mean spacing, and
    /// there must be at least 64 of them.
    pub fn from_samples(x: &[f64], z: &[f64]) -> Result<Self> {
        if x.len() != z.len() {
            return Err(Error::invalid("z", z.len(), "need one height per position"));
        }
        if x.len() < MIN_PROFILE_SAMPLES {
            return Err(Error::invalid(
                "x",
                x.len(),
                format!("a roughness profile needs at least {MIN_PROFILE_SAMPLES} samples"),
            ));
        }
        for (k, (&a, &b)) in x.iter().zip(z).enumerate() {
            if !(a.is_finite() && b.is_finite()) {
                return Err(Error::invalid(
                    format!("sample[{}]", k + 1),
                    format!("{a}, {b}"),
                    "positions and heights must be finite",
                ));
            }
        }
        let dx = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
        if dx.is_nan() || dx <= 0.0 {
            return Err(Error::invalid("x", dx, "positions must increase"));
        }
        for k in 1..x.len() {
            let step = x[k] - x[k - 1];
            if (step - dx).abs() > SPACING_TOLERANCE * dx {
                return Err(Error::invalid(
                    format!("x[{}]", k + 1),
                    x[k],
                    format!(
                        "samples must be uniformly spaced (mean spacing {dx} m, this step {step} m); resample the profile"
                    ),
                ));
            }
        }
        Ok(Profile {
            spacing: dx,
            heights: z.to_vec(),
        })
    }

    /// Record length N dx, m (the period of the FFT's extension).
    pub fn length(&self) -> f64 {
        self.spacing * self.heights.len() as f64
    }
}

/// The line spectrum of a profile (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct LineSpectrum {
    /// Sample spacing, m.
    pub spacing: f64,
    /// Number of samples N.
    pub samples: usize,
    /// FFT coefficients X_k, k = 0 ..= N/2, of the end-matched, zero-mean
    /// profile (unnormalised: x_j = (1/N) sum_k X_k e^{2 pi i jk/N}).
    pub coefficients: Vec<Complex64>,
}

impl LineSpectrum {
    /// The spectrum of `profile`.
    pub fn of(profile: &Profile) -> Self {
        let n = profile.heights.len();
        let z = &profile.heights;
        let (z0, z1) = (z[0], z[n - 1]);
        let mut v: Vec<f64> = (0..n)
            .map(|j| z[j] - (z0 + (z1 - z0) * j as f64 / (n - 1) as f64))
            .collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        for x in &mut v {
            *x -= mean;
        }
        let r2c = corrugation_fft::real_forward(n);
        let mut out = r2c.make_output_vec();
        r2c.process(&mut v, &mut out)
            .expect("buffer sizes come from the plan");
        LineSpectrum {
            spacing: profile.spacing,
            samples: n,
            coefficients: out,
        }
    }

    /// Period of the analysis, N dx, m.
    pub fn length(&self) -> f64 {
        self.spacing * self.samples as f64
    }

    /// Wavelength of line k (k >= 1), m.
    pub fn wavelength(&self, k: usize) -> f64 {
        self.length() / k as f64
    }

    /// The mean-square contribution of line k (one-sided), m^2.
    pub fn line_power(&self, k: usize) -> f64 {
        let n = self.samples as f64;
        let p = self.coefficients[k].norm_sqr() / (n * n);
        if k == 0 || (self.samples.is_multiple_of(2) && k == self.samples / 2) {
            p
        } else {
            2.0 * p
        }
    }

    /// Lines (k >= 1) whose wavelength lies in `band`.
    pub fn lines_in(&self, band: &ThirdOctaveBand) -> std::ops::Range<usize> {
        // lambda = L / k in [lower, upper)  <=>  k in (L / upper, L / lower].
        let l = self.length();
        let kmax = self.coefficients.len() - 1;
        let first = ((l / band.upper_m).floor() as usize + 1).max(1);
        let last = ((l / band.lower_m).floor() as usize).min(kmax);
        // Guard the rounding at the edges with the exact test.
        let first = (first.saturating_sub(1)..=first + 1)
            .find(|&k| k >= 1 && band.contains(self.wavelength(k)))
            .unwrap_or(first);
        let last = (last.saturating_sub(1)..=(last + 1).min(kmax))
            .rev()
            .find(|&k| k >= 1 && band.contains(self.wavelength(k)))
            .unwrap_or(last);
        if last < first {
            first..first
        } else {
            first..last + 1
        }
    }

    /// Mean-square roughness of `band`, m^2.
    pub fn band_mean_square(&self, band: &ThirdOctaveBand) -> f64 {
        self.lines_in(band).map(|k| self.line_power(k)).sum()
    }

    /// The bands this record resolves: at least [`MIN_LINES_PER_BAND`]
    /// lines, and [`MIN_SAMPLES_PER_WAVELENGTH`] samples at the short edge;
    /// ordered from long to short wavelength.
    pub fn resolvable_bands(&self) -> Vec<ThirdOctaveBand> {
        let mut out = Vec::new();
        for k in (-30..=3).rev() {
            let b = ThirdOctaveBand::new(k);
            if b.lower_m < MIN_SAMPLES_PER_WAVELENGTH * self.spacing {
                continue;
            }
            if self.lines_in(&b).len() >= MIN_LINES_PER_BAND {
                out.push(b);
            }
        }
        out
    }

    /// The profile rebuilt from lines k in `lines` only, each scaled by
    /// `gain(k)` (a real amplitude factor), m.
    pub fn synthesize(
        &self,
        lines: std::ops::Range<usize>,
        gain: &dyn Fn(usize) -> f64,
    ) -> Vec<f64> {
        let n = self.samples;
        let mut spec = vec![Complex64::new(0.0, 0.0); self.coefficients.len()];
        for k in lines {
            if k >= 1 && k < spec.len() {
                spec[k] = self.coefficients[k] * gain(k);
            }
        }
        if n.is_multiple_of(2) {
            let last = spec.len() - 1;
            spec[last].im = 0.0;
        }
        let c2r = corrugation_fft::real_inverse(n);
        let mut out = c2r.make_output_vec();
        c2r.process(&mut spec, &mut out)
            .expect("buffer sizes come from the plan");
        for v in &mut out {
            *v /= n as f64;
        }
        out
    }
}

/// Largest minus smallest value.
pub fn peak_to_peak(values: &[f64]) -> f64 {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    hi - lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn standard_series_and_edges() {
        let nominal: Vec<f64> = (-18..=-10)
            .map(|k| ThirdOctaveBand::new(k).nominal_mm)
            .collect();
        assert_eq!(
            nominal,
            vec![16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0]
        );
        let b = ThirdOctaveBand::new(-15);
        assert!((b.centre_m - 0.031_622_776_601_683_79).abs() < 1e-15);
        // Adjacent bands share edges; a band spans a third of an octave
        // (ratio 10^(1/10) = 1.2589 ~ 2^(1/3) = 1.2599).
        let c = ThirdOctaveBand::new(-14);
        assert!((b.upper_m - c.lower_m).abs() < 1e-15);
        assert!((b.upper_m / b.lower_m - 10f64.powf(0.1)).abs() < 1e-12);
        assert_eq!(ThirdOctaveBand::nearest(0.0315).unwrap().index, -15);
        assert_eq!(ThirdOctaveBand::nearest(0.063).unwrap().index, -12);
        assert!(ThirdOctaveBand::nearest(0.035).is_none());
    }

    #[test]
    fn a_sinusoid_lands_in_its_band_with_its_rms() {
        // 4096 samples at 1 mm; 65 periods of lambda = 4.096 / 65 = 63.0 mm
        // (exactly periodic, so the chord is zero and no power leaks).
        let n = 4096;
        let dx = 1e-3;
        let amp = 5e-6;
        let lambda = n as f64 * dx / 65.0;
        let x: Vec<f64> = (0..n).map(|j| j as f64 * dx).collect();
        let z: Vec<f64> = x.iter().map(|&x| amp * (TAU * x / lambda).sin()).collect();
        let p = Profile::from_samples(&x, &z).unwrap();
        let s = LineSpectrum::of(&p);
        let band = ThirdOctaveBand::nearest(0.063).unwrap();
        // rms = a / sqrt(2): L = 20 log10(5 / sqrt 2) = 10.969 dB. The last
        // sample is one step short of the period, z(end) = -a sin(2 pi 65/N)
        // = -0.0996 a, so the chord removed is a ramp of 0.1 a whose power
        // (a sawtooth, falling as 1/k^2) puts ~1e-4 of a^2 into the band:
        // allow 0.05 dB.
        let l = level_db(s.band_mean_square(&band));
        let expect = 20.0 * (amp / 2f64.sqrt() / 1e-6).log10();
        assert!((l - expect).abs() < 0.05, "{l} vs {expect}");
        // Parseval: the sum over all lines is the variance of the end-matched
        // profile.
        let total: f64 = (1..s.coefficients.len()).map(|k| s.line_power(k)).sum();
        let (z0, z1) = (z[0], z[n - 1]);
        let v: Vec<f64> = (0..n)
            .map(|j| z[j] - (z0 + (z1 - z0) * j as f64 / (n - 1) as f64))
            .collect();
        let m = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n as f64;
        assert!((total - var).abs() < 1e-12 * var);
        // Synthesis of all lines with unit gain returns the end-matched profile.
        let back = s.synthesize(1..s.coefficients.len(), &|_| 1.0);
        let err = back
            .iter()
            .zip(&v)
            .map(|(a, b)| (a - (b - m)).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-18 + 1e-12 * amp, "{err}");
        assert!((peak_to_peak(&back) - peak_to_peak(&v)).abs() < 1e-15);
    }

    #[test]
    fn bad_profiles_are_refused() {
        let x: Vec<f64> = (0..100).map(|j| j as f64 * 1e-3).collect();
        let z = vec![0.0; 100];
        assert!(Profile::from_samples(&x[..10], &z[..10]).is_err());
        let mut bad = x.clone();
        bad[50] += 5e-4;
        assert!(Profile::from_samples(&bad, &z).is_err());
        let mut nan = z.clone();
        nan[3] = f64::NAN;
        assert!(Profile::from_samples(&x, &nan).is_err());
    }
}
