//! Site assessment: growth under the observed pass speeds, the forecast of
//! the roughness spectrum, and the time until a limit is reached.
//!
//! * Observed speeds enter as their empirical distribution: ln|A| averaged
//!   over the observed speed ratios themselves (docs/model.md, "Growth
//!   under speed distributions": a kernel density would add its bandwidth
//!   to the variance and flatter the result); their mean is the mean speed V, which sets the wavelength of
//!   a frequency, lambda = 2 pi V / w.
//! * Forecast: after n passes every Fourier line of the measured profile has
//!   its mean-square multiplied by exp(2 n ln g(w)), with
//!   ln g(w) = E[ln|A(i w; x)|] per real pass (eq 13 with the factor n).
//!   Because ln g has resonant peaks narrower (relative width ~ zeta) than a
//!   line's bin 2 pi / L, each line's factor is the power mean over its bin,
//!   mean_bin exp(2 n ln g) (the line's power taken flat across its bin),
//!   sampled at a relative step of zeta_min / 8. A band's level after n
//!   passes is 10 log10 of the sum over its lines; this is the band level
//!   plus 20 log10(e) n ln g where ln g is constant over the band, and the
//!   right average where it is not.
//! * Phases: the forecast grows each line's amplitude and keeps its phase
//!   (the mean phase drift of A is not applied); peak-to-peak depth is that
//!   of the band-limited profile so rebuilt.
//! * A modal model without a contact filter: A -> alpha = 1 + K_b at short
//!   wavelengths, so wavelengths shorter than the contact patch grow at
//!   K_b per pass in this forecast (the real contact attenuates them), and
//!   bands shorter than twice the contact length are flagged
//!   `contact_filter_warning`. Where the model applies the Hertz filter
//!   H(k) (a track by default, a model that asks for it) the averaging is
//!   in the forecast and no band is flagged.
//! * On a track ([`SiteDynamics::Track`], a physical file with `[track]`)
//!   the same forecast runs on the pass transfer on receptances,
//!   A = 1 + K_b H(k)^2 / (1 + k_c (G_w + G_r)), through the one seam
//!   [`crate::growth::receptance::LogGain`]; the policy is
//!   [`crate::optimize::track::optimal_track_policy`], the per-band linear
//!   limit P0 / (k_c |H(k) / (1 + k_c G)|) at the band centre.
//!
//! # Measured data
//!
//! A measured log can hold rows that are not passes at running speed (a
//! speed in the wrong unit, a train that stopped, a glitch). Before any
//! growth is computed the log is screened:
//!
//! * rows farther than [`OUTLIER_IQR_MULTIPLE`] (5) interquartile ranges
//!   from the median speed are left out of every result and listed by row
//!   (`observed.excluded_rows`, with the rule in `observed.outlier_rule`);
//! * unless given, the optimal policy's limits are the 0.5 % and 99.5 %
//!   quantiles of the kept speeds over their mean ([`LIMIT_TAIL`];
//!   `observed.limits_from`), not the extreme rows;
//! * a roughness profile whose heights span more than 5 mm or less than
//!   1 nm peak to peak (after end-matching) is refused as a unit mistake
//!   before it is reported "already beyond the limit".

use crate::roughness::{LineSpectrum, ThirdOctaveBand, level_db, peak_to_peak};

/// The growth of each spectral line of a measured profile.
#[derive(Debug, Clone)]
pub struct LineGrowth {
    spectrum: LineSpectrum,
    /// For lines 1 ..= max_line: samples of ln g per real pass over the
    /// line's bin (uniform in wavenumber).
    rates: Vec<Vec<f64>>,
}

impl LineGrowth {
    /// Samples `log_gain_per_pass(omega)` (ln g per real pass at angular
    /// frequency omega at mean speed) over the bin of every line with
    /// wavelength >= `shortest_m`, at a relative step of at most
    /// `relative_step`; `mean_speed` (m/s) maps wavenumber to frequency.
    pub fn new(
        spectrum: &LineSpectrum,
        shortest_m: f64,
        mean_speed: f64,
        relative_step: f64,
        log_gain_per_pass: &(dyn Fn(f64) -> f64 + Sync),
    ) -> Self {
        Self::with_step_at(
            spectrum,
            shortest_m,
            mean_speed,
            &|_| relative_step,
            log_gain_per_pass,
        )
    }

    /// [`LineGrowth::new`] with a relative step that depends on the
    /// frequency: line k's bin is sampled at `relative_step_at(omega)` at
    /// the top of its bin (a train's step resolves the wheels' phases,
    /// finer at higher frequency), at least 3 samples a line.
    pub fn with_step_at(
        spectrum: &LineSpectrum,
        shortest_m: f64,
        mean_speed: f64,
        relative_step_at: &(dyn Fn(f64) -> f64 + Sync),
        log_gain_per_pass: &(dyn Fn(f64) -> f64 + Sync),
    ) -> Self {
        use crate::numeric::par;
        let l = spectrum.length();
        let kmax = line_count(spectrum, shortest_m);
        let rates: Vec<Vec<f64>> = par::map(kmax, &|i| {
            let k = i + 1;
            let kappa = std::f64::consts::TAU * k as f64 / l;
            let dk = std::f64::consts::TAU / l;
            let m = bin_samples(k, relative_step_at(mean_speed * (kappa + 0.5 * dk)));
            (0..m)
                .map(|j| {
                    let kk = kappa + dk * ((j as f64 + 0.5) / m as f64 - 0.5);
                    log_gain_per_pass(mean_speed * kk)
                })
                .collect()
        });
        LineGrowth {
            spectrum: spectrum.clone(),
            rates,
        }
    }

    /// The largest sampled ln g per pass at wavelengths in [`lo_m`,
    /// `hi_m`] and its wavelength (m): over the samples of every line's bin
    /// whose wavenumber lies in the band; `None` where no sample does.
    pub fn peak_in_wavelengths(&self, lo_m: f64, hi_m: f64) -> Option<(f64, f64)> {
        let tau = std::f64::consts::TAU;
        let dk = tau / self.spectrum.length();
        let (k_lo, k_hi) = (tau / hi_m, tau / lo_m);
        let mut best: Option<(f64, f64)> = None;
        for (i, r) in self.rates.iter().enumerate() {
            let kappa = dk * (i + 1) as f64;
            let m = r.len() as f64;
            for (j, &v) in r.iter().enumerate() {
                let kk = kappa + dk * ((j as f64 + 0.5) / m - 0.5);
                if kk >= k_lo && kk <= k_hi && best.is_none_or(|b| v > b.0) {
                    best = Some((v, tau / kk));
                }
            }
        }
        best
    }

    /// The lines grown, 1 ..= N.
    pub fn lines(&self) -> usize {
        self.rates.len()
    }

    /// The spectrum analysed.
    pub fn spectrum(&self) -> &LineSpectrum {
        &self.spectrum
    }

    /// ln of line k's mean-square factor after `passes` passes:
    /// ln mean_bin exp(2 n ln g), formed without overflow.
    pub fn log_power_factor(&self, k: usize, passes: f64) -> f64 {
        let r = &self.rates[k - 1];
        let top = r
            .iter()
            .map(|&v| 2.0 * passes * v)
            .fold(f64::NEG_INFINITY, f64::max);
        let s: f64 = r.iter().map(|&v| (2.0 * passes * v - top).exp()).sum();
        top + (s / r.len() as f64).ln()
    }

    /// The largest sampled ln g per pass over a band's lines.
    pub fn peak_rate_in(&self, band: &ThirdOctaveBand) -> f64 {
        self.spectrum
            .lines_in(band)
            .filter(|&k| k <= self.rates.len())
            .flat_map(|k| self.rates[k - 1].iter().copied())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Band level (dB re 1 um) after `passes` passes.
    pub fn band_level(&self, band: &ThirdOctaveBand, passes: f64) -> f64 {
        let lines: Vec<usize> = self
            .spectrum
            .lines_in(band)
            .filter(|&k| k <= self.rates.len())
            .collect();
        // log-sum-exp over the lines of ln(P_k) + ln factor_k.
        let terms: Vec<f64> = lines
            .iter()
            .map(|&k| self.spectrum.line_power(k).ln() + self.log_power_factor(k, passes))
            .collect();
        let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !top.is_finite() {
            return f64::NEG_INFINITY;
        }
        let ms_ln = top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln();
        level_db(1.0) + ms_ln * 10.0 / std::f64::consts::LN_10
    }

    /// Peak-to-peak depth (m) of the profile band-limited to wavelengths in
    /// [`lo_m`, `hi_m`] after `passes` passes.
    pub fn depth(&self, lo_m: f64, hi_m: f64, passes: f64) -> f64 {
        let l = self.spectrum.length();
        let first = ((l / hi_m).ceil() as usize).max(1);
        let last = ((l / lo_m).floor() as usize).min(self.rates.len());
        if last < first {
            return 0.0;
        }
        let z = self.spectrum.synthesize(first..last + 1, &|k| {
            (0.5 * self.log_power_factor(k, passes)).exp()
        });
        peak_to_peak(&z)
    }
}

/// The lines 1 ..= N grown of `spectrum`: those of wavelength >=
/// `shortest_m`.
pub(crate) fn line_count(spectrum: &LineSpectrum, shortest_m: f64) -> usize {
    ((spectrum.length() / shortest_m).floor() as usize).min(spectrum.coefficients.len() - 1)
}

/// Samples over line k's bin (relative width 1 / k) at relative step
/// `step`: ceil((1 / k) / step), at least 3.
pub(crate) fn bin_samples(k: usize, step: f64) -> usize {
    let rel = 1.0 / k as f64; // bin width / centre wavenumber
    ((rel / step).ceil() as usize).max(3)
}

/// When a growing quantity first reaches a limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// Already at or beyond the limit now.
    Already,
    /// First reached after this many passes (integer, rounded up).
    After(f64),
    /// Not reached within the horizon (passes).
    NotWithin(f64),
}

/// The first n in [0, horizon] with `metric(n) >= limit`: a scan on a
/// geometric grid of passes (factor 1.05) and a bisection to one pass in
/// the first bracket that crosses. A quantity that rises past the limit
/// and falls back between two grid points (within 5 % of n) is missed;
/// the growth here is exponential in n, so it does not.
pub fn first_crossing(metric: &dyn Fn(f64) -> f64, limit: f64, horizon: f64) -> Crossing {
    if metric(0.0) >= limit {
        return Crossing::Already;
    }
    let horizon = horizon.ceil();
    let mut prev: f64 = 0.0;
    let mut n: f64 = 1.0;
    while prev < horizon {
        let m = n.min(horizon);
        if metric(m) >= limit {
            // Integers a < b with metric(a) < limit <= metric(b).
            let (mut a, mut b) = (prev, m);
            while b - a > 1.0 {
                let mid = (0.5 * (a + b)).floor();
                if metric(mid) >= limit {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            return Crossing::After(b.ceil());
        }
        prev = m;
        n = (n * 1.05).ceil().max(n + 1.0);
    }
    Crossing::NotWithin(horizon)
}

mod assess;
mod dynamics;
mod en13231;
mod estimate;
mod figure;
mod file;
/// The site file's keys as messages name them.
pub use file::keys as file_keys;
mod forecast;
mod inputs;
pub mod markdown;
mod observed;
mod plot;
mod report;
mod screen;
mod traffic;

pub use assess::{assess, assess_with_progress};
pub use dynamics::{SiteDynamics, SiteTraffic, SiteTrain, TrafficType};
pub use observed::{MAX_MEDIAN_SPEED, SiteProgress};

pub use estimate::{
    SiteWorkEstimate, TRAIN_EVALUATION_SECONDS, TrainWorkEstimate, estimate_train_work,
    estimate_work,
};
pub use file::{
    DEFAULT_CONTACT_LENGTH_MM, DEFAULT_DEPTH_BAND_MM, DEFAULT_HORIZON_YEARS, SiteError, SiteFile,
    SiteKey, SiteModel, TrafficEntry,
};
pub use forecast::{MAX_ROUGHNESS_RANGE_M, MIN_ROUGHNESS_RANGE_M};
pub use inputs::{
    EN13231_BANDS_MM, EN13231_LIMIT_RANGE_MM, Limit, MAX_HORIZON_YEARS, MAX_PASSES_PER_DAY,
    SiteInputs, SiteLabels, SitePolicy,
};
pub use markdown::markdown;
pub use report::{
    BandForecast, ConstantSpeedGrowth, CrossingReport, DepthCurve, En13231Band, FirstBand,
    Forecast, GrowthCurve, LimitBand, LimitReport, LimitsFrom, ObservedGrowth, OptimalGrowth,
    ProfileSummary, SiteAssessment, SitePolicyReport, TimeToLimit, TrafficGrowth, TrafficReport,
};
pub use screen::{ExcludedRow, LIMIT_TAIL, MIN_IQR_FRACTION, OUTLIER_IQR_MULTIPLE, OutlierRule};
