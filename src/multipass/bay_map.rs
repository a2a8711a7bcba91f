//! The bay map of a moving pass (docs/model.md, "The bay map"): the growth
//! per pass of each wavelength against the position in the bay, the
//! bay-periodic modulation of the corrugation that a fixed-position model
//! cannot give.
//!
//! With z the profile before a pass, z' after it and w0 the wear the same
//! pass lays on a smooth rail (the sleeper-passing pattern, independent of
//! z), the wear the profile causes is d_j = z'_j - z_j - w0_j (linear in
//! z). For a wavelength l (k = 2 pi / l) and the bin b of B equal bins of
//! the bay [0, L) (x_j mod L in [b L / B, (b + 1) L / B)), over the set S_b
//! of such grid points from the second bay on (x_j >= L: the wheel's start
//! at rest above the first sleeper left out):
//!
//! ```text
//! c(l, b) = sum_{S_b} e^{-i k x_j} d_j / sum_{S_b} e^{-i k x_j} z_j     (BM1)
//! g(l, b) = ln |1 + c(l, b)|                                           (BM2)
//! ```
//!
//! c is the wear per unit profile at that wavelength and place (K_b times
//! the contact's compression; for a stationary contact at x it is
//! A(x) - 1), g the growth per pass in Np. For a sine of wavelength l the
//! image term e^{+ikx} of the real profile leaks into (BM1) by at most
//! 2 |c| q / (1 - q), q = |sum_{S_b} e^{-2 i k x_j}| / |S_b| (the cell's
//! `leakage`; 0 where each bay's part of the bin holds whole half
//! wavelengths).

use num_complex::Complex64;

use super::MovingModel;
use crate::error::{Error, Result};

/// Bins per bay of the bay map (`simulate --bay-map`): 12, 5 cm on a
/// 0.6 m bay.
pub const BAY_BINS: usize = 12;

/// The bay map's wavelengths for a profile that is not one sine: the
/// one-third-octave centres 10^(n/10) m from 4 dx (m, the grid) to an
/// eighth of the profile's `length` (m).
///
/// ```
/// use corrugation::multipass::bay_map_wavelengths;
/// let w = bay_map_wavelengths(1e-3, 3.0);
/// // From 4 mm up: 10^(-2.3) = 5.01 mm; to 0.375 m down: 10^(-0.5) = 0.316 m.
/// assert_eq!(w.len(), 19);
/// assert_eq!((w[0], w[18]), (10f64.powf(-2.3), 10f64.powf(-0.5)));
/// ```
pub fn bay_map_wavelengths(dx: f64, length: f64) -> Vec<f64> {
    let (lo, hi) = ((4.0 * dx).log10() * 10.0, (length / 8.0).log10() * 10.0);
    (lo.ceil() as i64..=hi.floor() as i64)
        .map(|n| 10f64.powf(n as f64 / 10.0))
        .collect()
}

/// One cell of the bay map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BayCell {
    /// The wavelength l, m.
    pub wavelength_m: f64,
    /// Its frequency at the mean speed, V / l, Hz.
    pub frequency_hz: f64,
    /// The bin's centre, m past a sleeper.
    pub bay_position_m: f64,
    /// c of eq (BM1): the wear per unit profile (1).
    pub wear_per_profile: Complex64,
    /// g of eq (BM2), Np per pass.
    pub growth_per_pass: f64,
    /// q: the image term's weight (1; see the module docs).
    pub leakage: f64,
    /// Grid points in the bin.
    pub points: usize,
}

impl MovingModel {
    /// The bay map (eq (BM1)-(BM2)) of the pass at speed ratio
    /// `speed_ratio` that took the profile `before` (m) to `after` (m), at
    /// the wavelengths `wavelengths` (m), `bins` bins per bay: the pass is
    /// run once more on a smooth rail for w0. Refused unless the profile
    /// reaches past its second bay, and for wavelengths that are not
    /// finite and > 0.
    pub fn bay_map(
        &self,
        before: &[f64],
        after: &[f64],
        speed_ratio: f64,
        wavelengths: &[f64],
        bins: usize,
    ) -> Result<Vec<BayCell>> {
        let (pass, n) = (self.pass(), before.len());
        let bay = pass.ring().track().sleeper_spacing;
        let dx = pass.dx();
        if after.len() != n {
            return Err(Error::invalid("after", after.len(), "must match `before`"));
        }
        if (n as f64) * dx < 2.0 * bay || bins == 0 {
            return Err(Error::invalid(
                "bay map",
                format!("{} m", n as f64 * dx),
                format!(
                    "the profile must reach past its second bay ({} m; the first is left out) \
                     and the map have a bin",
                    2.0 * bay
                ),
            ));
        }
        let smooth = pass.run_train(speed_ratio * self.mean_speed(), &vec![0.0; n])?;
        let wear: Vec<f64> = (0..n)
            .map(|j| after[j] - before[j] - smooth.profile[j])
            .collect();
        let first = (bay / dx).ceil() as usize;
        let mut cells = Vec::with_capacity(wavelengths.len() * bins);
        for (i, &l) in wavelengths.iter().enumerate() {
            crate::error::require_positive(&format!("wavelength[{}]", i + 1), l)?;
            let k = std::f64::consts::TAU / l;
            let mut sums = vec![[Complex64::new(0.0, 0.0); 3]; bins];
            let mut counts = vec![0usize; bins];
            for j in first..n {
                let x = j as f64 * dx;
                let b = (((x.rem_euclid(bay)) / bay * bins as f64) as usize).min(bins - 1);
                let e = Complex64::from_polar(1.0, -k * x);
                sums[b][0] += e * wear[j];
                sums[b][1] += e * before[j];
                sums[b][2] += e * e;
                counts[b] += 1;
            }
            for b in 0..bins {
                let c = sums[b][0] / sums[b][1];
                if !(c.re.is_finite() && c.im.is_finite()) {
                    return Err(Error::invalid(
                        format!("wavelength[{}]", i + 1),
                        l,
                        format!(
                            "the profile has no component at this wavelength in the bay's bin \
                             {} (of {bins}): the wear per unit profile is undefined there",
                            b + 1
                        ),
                    ));
                }
                cells.push(BayCell {
                    wavelength_m: l,
                    frequency_hz: self.mean_speed() / l,
                    bay_position_m: (b as f64 + 0.5) * bay / bins as f64,
                    wear_per_profile: c,
                    // ln|1 + c| = ln(1 + 2 Re c + |c|^2) / 2, accurate for small c.
                    growth_per_pass: 0.5 * (2.0 * c.re + c.norm_sqr()).ln_1p(),
                    leakage: sums[b][2].norm() / counts[b].max(1) as f64,
                    points: counts[b],
                });
            }
        }
        Ok(cells)
    }
}
