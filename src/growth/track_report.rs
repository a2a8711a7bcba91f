//! The documents of `growth`, `sweep` and `response` on a physical model
//! with a `[track]` (docs/formats.md, "`growth --physical` with a track
//! JSON"), built in the library: G_r on the pass transfer on receptances
//! ([`super::receptance::growth_rate_on`]), the grind-interval factor, the
//! linear limit ([`super::limit::linear_limit_on_track`]) and what the
//! analysis used ([`TrackModelReport`]).
//!
//! The fields of every struct here are in alphabetical order, so that the
//! derived serialisation prints the keys sorted, exactly as the command
//! line's earlier `json!` documents did (serde_json without
//! `preserve_order` sorts an object's keys; a test checks the order).

use serde::Serialize;

use super::limit::{LinearLimitKeys, SweepLimitKeys, linear_limit_on_track};
use super::receptance::{
    Band, BandGrowth, LogGain, expected_log_gain_on, growth_rate_on, require_decided,
};
use super::report::GrowthRequest;
use super::{grind_interval_factor, grind_interval_factor_within};
use crate::error::{Error, Result};
use crate::pass::receptance::{ReceptanceTransfer, Tabulation};
use crate::physical::track::TrackDerivation;
use crate::speed::SpeedDistribution;
use crate::track::spec::RailDynamics;

/// What the contact spring's damping is on a track (`model.contact_damping`).
pub const CONTACT_DAMPING: &str =
    "none: the contact spring is undamped; the damping comes from the track's loss factors";

/// The track of [`TrackModelReport::track`]: a modelled track's parameters,
/// or a measured receptance's band.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TrackSummaryReport {
    /// A modelled track (continuous or discrete support).
    Modelled {
        /// Ballast loss factor.
        ballast_loss_factor: f64,
        /// Ballast stiffness per rail seat, N/m.
        ballast_stiffness_n_per_m: f64,
        /// Pad loss factor.
        pad_loss_factor: f64,
        /// Pad stiffness per rail seat, N/m.
        pad_stiffness_n_per_m: f64,
        /// The rail's pinned-pinned frequency of a bay, Hz.
        pinned_pinned_frequency_hz: f64,
        /// Rail loss factor.
        rail_loss_factor: f64,
        /// Sleeper mass per rail seat, kg.
        sleeper_mass_kg: f64,
        /// Sleeper spacing L, m.
        sleeper_spacing_m: f64,
        /// Static stiffness at the contact position, N/m.
        static_stiffness_n_per_m: f64,
        /// `continuous` or `discrete`.
        support: &'static str,
    },
    /// A measured receptance.
    Measured {
        /// Its band, Hz.
        band_hz: [f64; 2],
        /// `measured`.
        support: &'static str,
    },
}

/// What an analysis on a track used (the `model` of its JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackModelReport {
    /// [`CONTACT_DAMPING`].
    pub contact_damping: &'static str,
    /// `hertz` or `none`.
    pub contact_filter: &'static str,
    /// `sleeper`, `midspan`, metres past a sleeper, `average` or `measured`.
    pub contact_position: String,
    /// Hertz semi-axis along the rail a, m.
    pub contact_semi_axis_m: f64,
    /// k_c, N/m.
    pub contact_stiffness: f64,
    /// Highest searched mean-speed frequency, Hz.
    pub fmax_hz: f64,
    /// Lowest searched mean-speed frequency, Hz.
    pub fmin_hz: f64,
    /// `receptance`.
    pub kind: &'static str,
    /// V used, m/s.
    pub mean_speed: f64,
    /// Label.
    pub name: Option<String>,
    /// Grid step in ln f of the search and the table.
    pub receptance_grid_step: f64,
    /// Largest relative error of the table at checked midpoints.
    pub receptance_interpolation_error: Option<f64>,
    /// Nodes of the table of G_r (`None`: not tabulated).
    pub receptance_table_points: Option<usize>,
    /// The track.
    pub track: TrackSummaryReport,
    /// Keys given but not used.
    pub unused_keys: Vec<String>,
    /// F, real passes per model pass.
    pub wear_acceleration: f64,
    /// K_b per model pass.
    pub wear_gain: f64,
    /// `rigid` or `measured`.
    pub wheel: &'static str,
}

impl TrackModelReport {
    /// The report of `d` analysed with transfer `tf` (its mean speed and
    /// filter may differ from `d.transfer`'s), table `tab`, band `band`.
    ///
    /// # Example
    /// The example file: a discrete track at midspan, k_c 1.2543e9 N/m.
    /// ```
    /// use corrugation::growth::receptance::Band;
    /// use corrugation::growth::track_report::TrackModelReport;
    /// use corrugation::physical::track::derive_track;
    /// let d = derive_track(include_str!("../../examples/track-60e1-physical.toml"), None, None)?;
    /// let r = TrackModelReport::of(&d, &d.transfer, None, &Band::default());
    /// assert_eq!((r.kind, r.contact_position.as_str(), r.wheel), ("receptance", "midspan", "rigid"));
    /// assert!((r.contact_stiffness / 1.25432e9 - 1.0).abs() < 5e-6);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn of(
        d: &TrackDerivation,
        tf: &ReceptanceTransfer,
        tab: Option<&Tabulation>,
        band: &Band,
    ) -> Self {
        let track = match &d.track.dynamics {
            RailDynamics::Modelled(t) => TrackSummaryReport::Modelled {
                ballast_loss_factor: t.support.ballast_loss_factor,
                ballast_stiffness_n_per_m: t.support.ballast_stiffness,
                pad_loss_factor: t.support.pad_loss_factor,
                pad_stiffness_n_per_m: t.support.pad_stiffness,
                pinned_pinned_frequency_hz: t.rail.pinned_pinned_frequency_hz(t.sleeper_spacing),
                rail_loss_factor: t.rail_loss_factor,
                sleeper_mass_kg: t.support.sleeper_mass,
                sleeper_spacing_m: t.sleeper_spacing,
                static_stiffness_n_per_m: t
                    .static_stiffness(d.track.contact_position.metres(t.sleeper_spacing)),
                support: d.track.support_name(),
            },
            RailDynamics::Measured(m) => TrackSummaryReport::Measured {
                band_hz: [m.band().0, m.band().1],
                support: "measured",
            },
        };
        TrackModelReport {
            contact_damping: CONTACT_DAMPING,
            contact_filter: tf.filter().name(),
            contact_position: d.contact_position.clone(),
            contact_semi_axis_m: d.contact.semi_axis_rolling,
            contact_stiffness: tf.contact_stiffness(),
            fmax_hz: band.fmax_hz,
            fmin_hz: band.fmin_hz,
            kind: "receptance",
            mean_speed: tf.mean_speed(),
            name: d.name.clone(),
            receptance_grid_step: tf.grid_step(),
            receptance_interpolation_error: tab.map(|t| t.interpolation_error),
            receptance_table_points: tab.map(|t| t.points),
            track,
            unused_keys: d.unused_keys.clone(),
            wear_acceleration: d.wear_acceleration,
            wear_gain: tf.wear_gain(),
            wheel: d.wheel,
        }
    }
}

/// The document of `growth --physical` with a track (keys sorted).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackGrowthReport {
    /// G_r at constant speed.
    pub baseline_growth_rate: f64,
    /// ln g at constant speed.
    pub baseline_log_gain_peak: f64,
    /// As `peak_at_edge`, at constant speed.
    pub baseline_peak_at_edge: Option<&'static str>,
    /// Peak frequency at constant speed, Hz.
    pub baseline_peak_frequency_hz: f64,
    /// Distribution family as named by the user.
    pub dist: String,
    /// Error bound on ln g.
    pub error_estimate: f64,
    /// ln g(constant) / ln g; `None` where unbounded.
    pub grind_interval_factor: Option<f64>,
    /// Why the factor is `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grind_interval_factor_reason: Option<String>,
    /// G_r per model pass.
    pub growth_rate: f64,
    /// P0 / (k_c max_a |H (1 - D)|), m.
    pub linear_limit_amplitude_m: Option<f64>,
    /// max_a |H (1 - D)|.
    pub linear_limit_compression_gain: Option<f64>,
    /// Why the amplitude is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_reason: Option<String>,
    /// The speed ratio of the maximum.
    pub linear_limit_speed_ratio: Option<f64>,
    /// ln g at the peak, Np per model pass.
    pub log_gain_peak: f64,
    /// What the analysis used.
    pub model: TrackModelReport,
    /// The file's mean speed, where an observed log's mean replaced it, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_mean_speed: Option<f64>,
    /// `fmin`/`fmax` where the largest value lies at that edge.
    pub peak_at_edge: Option<&'static str>,
    /// Peak frequency at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Peak wavelength V / f, m.
    pub peak_wavelength_m: f64,
    /// Points of the search grid.
    pub search_points: usize,
    /// Observed speeds of an empirical distribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds_count: Option<usize>,
    /// Standard deviation of the speed ratio.
    pub std: f64,
    /// Variance of the speed ratio.
    pub variance: f64,
    /// Width of the central 95 % (0 at constant speed).
    pub width95: f64,
}

/// The document of `sweep --physical` with a track: columns, one entry
/// per point (the first at constant speed), keys sorted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSweepReport {
    /// Error bound on each ln g.
    pub error_estimate: Vec<f64>,
    /// Grind-interval factor against the first point.
    pub grind_interval_factor: Vec<Option<f64>>,
    /// G_r per model pass.
    pub growth_rate: Vec<f64>,
    /// Per point, P0 / (k_c max_a |H (1 - D)|), m.
    pub linear_limit_amplitude_m: Vec<Option<f64>>,
    /// Per point, max_a |H (1 - D)|.
    pub linear_limit_compression_gain: Vec<Option<f64>>,
    /// The first reason of a null amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_reason: Option<String>,
    /// Per point, the speed ratio of the maximum.
    pub linear_limit_speed_ratio: Vec<Option<f64>>,
    /// ln g at each peak.
    pub log_gain_peak: Vec<f64>,
    /// What the analysis used.
    pub model: TrackModelReport,
    /// Per point, `fmin`/`fmax` or null.
    pub peak_at_edge: Vec<Option<&'static str>>,
    /// Peak frequencies, Hz.
    pub peak_frequency_hz: Vec<f64>,
    /// Peak wavelengths, m.
    pub peak_wavelength_m: Vec<f64>,
    /// Standard deviation of each point.
    pub std: Vec<f64>,
}

/// `d`'s transfer tabulated for `band` and the widest distribution
/// `widest` (the wheel frequencies the analysis needs), at the
/// receptance's grid step.
///
/// # Example
/// The example track over 20-3000 Hz at constant speed: 1/800 in ln f,
/// interpolated to better than 1e-4.
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::track_report::tabulated;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::SpeedDistribution;
/// let d = derive_track(include_str!("../../examples/track-60e1-physical.toml"), None, None)?;
/// let (_, tab) = tabulated(&d.transfer, &Band::default(), &SpeedDistribution::Constant)?;
/// let tab = tab.unwrap();
/// assert!((tab.step - 1.0 / 800.0).abs() < 1e-15);
/// assert!(tab.interpolation_error < 1e-4);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn tabulated(
    transfer: &ReceptanceTransfer,
    band: &Band,
    widest: &SpeedDistribution,
) -> Result<(ReceptanceTransfer, Option<Tabulation>)> {
    band.validate()?;
    let mut tf = transfer.clone();
    let (lo, hi) = band.wheel_band(widest);
    let step = tf.grid_step();
    let tab = tf.tabulate(lo, hi, step)?;
    Ok((tf, tab))
}

/// The error a receptance table's interpolation leaves in ln|A|
/// (per pass, at one frequency), as a [`LogGain`] to be averaged over the
/// speeds: with 1 - D = 1 / (1 + k_c G) and ln|A| = ln|1 + K_b H^2 (1 - D)|,
/// an error dG_r in the rail's receptance moves 1 - D by
/// -k_c dG_r (1 - D)^2, so ln|A| by at most
/// K_b H^2 k_c |dG_r| |1 - D|^2, and |dG_r| = eps |G_r| with eps the
/// table's measured relative error ([`Tabulation::interpolation_error`]).
struct TableError<'a> {
    tf: &'a ReceptanceTransfer,
    eps: f64,
}

impl LogGain for TableError<'_> {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        let tf = self.tf;
        let w = speed_ratio * omega;
        let g_r = tf
            .rail()
            .at(w / std::f64::consts::TAU)
            .map(|g| g.norm())
            .unwrap_or(f64::NAN);
        let h = tf.filter().gain(omega / tf.mean_speed());
        let c = tf.compression(w).norm();
        tf.wear_gain().abs() * h * h * tf.contact_stiffness() * g_r * c * c * self.eps
    }
    fn wear_gain(&self) -> f64 {
        self.tf.wear_gain()
    }
}

/// The peak `g` with the table's share of the error added (its Gauss scan
/// over the speeds, [`TableError`]; nothing without a table), refused where
/// the sum is not below |ln g| ([`require_decided`]).
fn with_table_error(
    tf: &ReceptanceTransfer,
    tab: Option<&Tabulation>,
    dist: &SpeedDistribution,
    mut g: BandGrowth,
) -> Result<BandGrowth> {
    if let Some(t) = tab {
        let term = TableError {
            tf,
            eps: t.interpolation_error,
        };
        let omega = std::f64::consts::TAU * g.peak_frequency_hz;
        let e = expected_log_gain_on(&term, dist, omega, true)?.value;
        g.error_estimate += if e.is_finite() { e.abs() } else { f64::NAN };
    }
    require_decided(g.log_gain_peak, g.error_estimate, g.peak_frequency_hz)?;
    Ok(g)
}

/// The linear limit at a growth result's peak (or edge) frequency.
fn limit_at(
    tf: &ReceptanceTransfer,
    p0: f64,
    dist: &SpeedDistribution,
    g: &BandGrowth,
) -> LinearLimitKeys {
    let omega = std::f64::consts::TAU * g.peak_frequency_hz;
    LinearLimitKeys::of(linear_limit_on_track(tf, p0, dist, omega, tf.grid_step()))
}

/// G_r of the track model `d` under `dist` and at constant speed over
/// `band`, the grind-interval factor and the linear limit at the peak, as
/// the document of `growth --physical` (eq 33-34 on the pass transfer on
/// receptances). `request` names the distribution and, for an observed log,
/// the file's mean speed (`d`'s transfer is then already at the log's mean)
/// and the count; its modal options must be the defaults.
///
/// # Example
/// The example track (60E1, discrete, midspan, filter on) under a 5 %
/// normal spread: G_r = 8.871e-8 at 281.7 Hz, 1.76 times the constant-speed
/// grind interval, and the contact force touches zero above a few um.
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::report::GrowthRequest;
/// use corrugation::growth::track_report::track_growth_report;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::SpeedDistribution;
/// let d = derive_track(include_str!("../../examples/track-60e1-physical.toml"), None, None)?;
/// let dist = SpeedDistribution::Normal { std: 0.05 };
/// let r = track_growth_report(&d, &dist, &GrowthRequest::named("normal"), &Band::default())?;
/// assert!((r.growth_rate / 8.8708e-8 - 1.0).abs() < 1e-4);
/// assert!((r.peak_frequency_hz - 281.71).abs() < 0.01);
/// assert!((r.grind_interval_factor.unwrap() - 1.7612).abs() < 1e-4);
/// assert!(r.linear_limit_amplitude_m.unwrap() > 1e-7);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn track_growth_report(
    d: &TrackDerivation,
    dist: &SpeedDistribution,
    request: &GrowthRequest,
    band: &Band,
) -> Result<TrackGrowthReport> {
    if request.damping_scale != 1.0 || request.independent_modes {
        return Err(Error::invalid(
            "damping_scale, independent_modes",
            format!("{}, {}", request.damping_scale, request.independent_modes),
            "apply to modal models; a track's damping is its loss factors",
        ));
    }
    let (tf, tab) = tabulated(&d.transfer, band, dist)?;
    let step = tf.grid_step();
    let v = tf.mean_speed();
    let constant = SpeedDistribution::Constant;
    let g = with_table_error(
        &tf,
        tab.as_ref(),
        dist,
        growth_rate_on(&tf, v, dist, band, step)?,
    )?;
    let c = growth_rate_on(&tf, v, &constant, band, step)?;
    let c = with_table_error(&tf, tab.as_ref(), &constant, c)?;
    let f = grind_interval_factor_within(
        c.log_gain_peak,
        c.error_estimate,
        g.log_gain_peak,
        g.error_estimate,
    );
    let lim = limit_at(&tf, d.contact.load, dist, &g);
    Ok(TrackGrowthReport {
        baseline_growth_rate: c.growth_rate,
        baseline_log_gain_peak: c.log_gain_peak,
        baseline_peak_at_edge: c.peak_at_edge,
        baseline_peak_frequency_hz: c.peak_frequency_hz,
        dist: request.dist_name.clone(),
        error_estimate: g.error_estimate,
        grind_interval_factor: f.factor,
        grind_interval_factor_reason: f.reason,
        growth_rate: g.growth_rate,
        linear_limit_amplitude_m: lim.linear_limit_amplitude_m,
        linear_limit_compression_gain: lim.linear_limit_compression_gain,
        linear_limit_reason: lim.linear_limit_reason,
        linear_limit_speed_ratio: lim.linear_limit_speed_ratio,
        log_gain_peak: g.log_gain_peak,
        model: TrackModelReport::of(d, &tf, tab.as_ref(), band),
        model_mean_speed: request.model_mean_speed,
        peak_at_edge: g.peak_at_edge,
        peak_frequency_hz: g.peak_frequency_hz,
        peak_wavelength_m: g.peak_wavelength_m,
        search_points: g.search_points,
        speeds_count: request.speeds_count,
        std: dist.std(),
        variance: dist.variance(),
        width95: dist.width95(),
    })
}

/// G_r of the track model `d` at each of `dists` (the first the
/// reference of the grind-interval factor, normally constant speed; the
/// last the widest, which sets the table), with the linear limit at each
/// point's peak, as the document of `sweep --physical`.
///
/// # Example
/// The example track at constant speed and under a 5 % normal spread: the
/// factor is 1, then 1.761 (as [`track_growth_report`]).
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::track_report::track_sweep_report;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::SpeedDistribution;
/// let d = derive_track(include_str!("../../examples/track-60e1-physical.toml"), None, None)?;
/// let dists = [SpeedDistribution::Constant, SpeedDistribution::Normal { std: 0.05 }];
/// let s = track_sweep_report(&d, &dists, &Band::default())?;
/// assert_eq!(s.grind_interval_factor[0], Some(1.0));
/// assert!((s.grind_interval_factor[1].unwrap() - 1.7612).abs() < 1e-4);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn track_sweep_report(
    d: &TrackDerivation,
    dists: &[SpeedDistribution],
    band: &Band,
) -> Result<TrackSweepReport> {
    let Some(widest) = dists.last() else {
        return Err(Error::invalid(
            "points",
            0,
            "a sweep needs at least one point",
        ));
    };
    let (tf, tab) = tabulated(&d.transfer, band, widest)?;
    let step = tf.grid_step();
    let v = tf.mean_speed();
    let results: Vec<BandGrowth> = dists
        .iter()
        .map(|dist| {
            with_table_error(
                &tf,
                tab.as_ref(),
                dist,
                growth_rate_on(&tf, v, dist, band, step)?,
            )
        })
        .collect::<Result<_>>()?;
    let limits = SweepLimitKeys::collect(
        dists
            .iter()
            .zip(&results)
            .map(|(dist, g)| limit_at(&tf, d.contact.load, dist, g))
            .collect(),
    );
    let base = results[0].log_gain_peak;
    let col = |f: fn(&BandGrowth) -> f64| results.iter().map(f).collect::<Vec<_>>();
    Ok(TrackSweepReport {
        error_estimate: col(|g| g.error_estimate),
        grind_interval_factor: results
            .iter()
            .map(|g| grind_interval_factor(base, g.log_gain_peak).factor)
            .collect(),
        growth_rate: col(|g| g.growth_rate),
        linear_limit_amplitude_m: limits.linear_limit_amplitude_m,
        linear_limit_compression_gain: limits.linear_limit_compression_gain,
        linear_limit_reason: limits.linear_limit_reason,
        linear_limit_speed_ratio: limits.linear_limit_speed_ratio,
        log_gain_peak: col(|g| g.log_gain_peak),
        model: TrackModelReport::of(d, &tf, tab.as_ref(), band),
        peak_at_edge: results.iter().map(|g| g.peak_at_edge).collect(),
        peak_frequency_hz: col(|g| g.peak_frequency_hz),
        peak_wavelength_m: col(|g| g.peak_wavelength_m),
        std: dists.iter().map(|d| d.std()).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::ContactFilter;
    use crate::physical::track::derive_track;

    const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");

    /// An undamped track (every loss factor 0, allowed by the track file):
    /// its resonances are poles on the frequency axis, where ln|A| is
    /// unbounded at constant speed and log-singular under a spread. The
    /// report is refused with the reason (naming damping), not answered
    /// with a sign or a grind interval decided inside the error estimate
    /// (before: growth -1.7e-8 with an estimate of 4.8e-4 under a 5 %
    /// spread, "no growth, the grind interval is unbounded"; 1.8 % per
    /// pass at constant speed with an estimate of 8e-18). The band is cut
    /// to 200-300 Hz around the contact resonance (242 Hz) to keep the
    /// table small; the damped example on the same band is answered, its
    /// estimate far below its value.
    #[test]
    fn an_undamped_track_is_refused_not_decided_inside_the_estimate() {
        let undamped = EXAMPLE
            .replace("pad_loss_factor = 0.25", "pad_loss_factor = 0.0")
            .replace("ballast_loss_factor = 1.0", "ballast_loss_factor = 0.0")
            .replace("rail_loss_factor = 0.02", "rail_loss_factor = 0.0");
        assert_eq!(undamped.matches("loss_factor = 0.0").count(), 3);
        let band = Band {
            fmin_hz: 200.0,
            fmax_hz: 300.0,
        };
        let d = derive_track(&undamped, None, None).unwrap();
        for (dist, name) in [
            (SpeedDistribution::Constant, "constant"),
            (SpeedDistribution::Normal { std: 0.05 }, "normal"),
        ] {
            let e = track_growth_report(&d, &dist, &GrowthRequest::named(name), &band)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("not decided") && e.contains("Add damping"),
                "{e}"
            );
        }
        let d = derive_track(EXAMPLE, None, None).unwrap();
        let dist = SpeedDistribution::Normal { std: 0.05 };
        let r = track_growth_report(&d, &dist, &GrowthRequest::named("normal"), &band).unwrap();
        assert!(r.error_estimate < 1e-3 * r.log_gain_peak, "{r:?}");
        assert!(r.grind_interval_factor.is_some());
    }

    /// The derived serialisation prints the keys sorted (the fields are in
    /// alphabetical order), the same text as through a `serde_json::Value`
    /// (whose objects sort their keys), for growth and sweep, filter on and
    /// off, a measured-free modelled track.
    #[test]
    fn documents_print_their_keys_sorted() {
        let mut d = derive_track(EXAMPLE, None, None).unwrap();
        for filter in [true, false] {
            if !filter {
                d.transfer = d.transfer.clone().with_filter(ContactFilter::None);
            }
            let dist = SpeedDistribution::Uniform {
                lower: 0.95,
                upper: 1.05,
            };
            let g = track_growth_report(
                &d,
                &dist,
                &GrowthRequest::named("uniform"),
                &Band::default(),
            )
            .unwrap();
            let direct = serde_json::to_string_pretty(&g).unwrap();
            let sorted = serde_json::to_string_pretty(&serde_json::to_value(&g).unwrap()).unwrap();
            assert_eq!(direct, sorted);
            let s = track_sweep_report(&d, &[SpeedDistribution::Constant, dist], &Band::default())
                .unwrap();
            let direct = serde_json::to_string_pretty(&s).unwrap();
            let sorted = serde_json::to_string_pretty(&serde_json::to_value(&s).unwrap()).unwrap();
            assert_eq!(direct, sorted);
            // The sweep's second point is the growth report's distribution.
            assert_eq!(s.growth_rate[1], g.growth_rate);
            assert_eq!(s.linear_limit_amplitude_m[1], g.linear_limit_amplitude_m);
        }
    }

    #[test]
    fn modal_options_are_refused() {
        let d = derive_track(EXAMPLE, None, None).unwrap();
        let mut r = GrowthRequest::named("constant");
        r.independent_modes = true;
        let e = track_growth_report(&d, &SpeedDistribution::Constant, &r, &Band::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("independent_modes"), "{e}");
    }
}
