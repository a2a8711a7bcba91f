//! What the analyses on a physical model with a `[track]` add to the
//! documents of `growth`, `sweep` and `response` (docs/formats.md): what
//! the analysis used ([`TrackModelReport`], the `model` of the document),
//! the receptance table of the search ([`tabulated`]) and the share of the
//! error its interpolation leaves (`with_table_error`). The documents
//! themselves are the ones of every source ([`super::report`], through
//! [`super::source::TrackPass`]).
//!
//! The fields of every struct here are in alphabetical order, so that the
//! derived serialisation prints the keys sorted, as the command line's
//! earlier `json!` documents did.

use serde::Serialize;

use super::receptance::{
    Band, BandGrowth, LogGain, expected_log_gain_on, require_decided, speed_support,
};
use crate::error::{Error, Result};
use crate::pass::receptance::{RailReceptance, ReceptanceTransfer, Tabulation, WheelReceptance};
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;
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
    /// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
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
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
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
pub(crate) fn with_table_error(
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

/// The measured receptances of `d` (rail, wheel): their frequencies, Hz.
fn measured_frequencies(d: &TrackDerivation) -> Vec<&[f64]> {
    let mut out = Vec::new();
    if let RailReceptance::Measured(m) = d.transfer.rail() {
        out.push(m.frequencies());
    }
    if let WheelReceptance::Measured(m) = d.transfer.wheel() {
        out.push(m.frequencies());
    }
    out
}

/// The band where every measured receptance of `d` has values (the
/// intersection of their bands), Hz; `None` where none is measured.
pub fn measured_band(d: &TrackDerivation) -> Option<(f64, f64)> {
    shared_band(&measured_frequencies(d))
}

/// The band (Hz) every table of frequencies `all` covers (the
/// intersection of their bands); `None` where there is no table.
fn shared_band(all: &[&[f64]]) -> Option<(f64, f64)> {
    let lo = all.iter().map(|f| f[0]).reduce(f64::max)?;
    let hi = all.iter().map(|f| f[f.len() - 1]).reduce(f64::min)?;
    Some((lo, hi))
}

/// The speed ratios the analyses of `dists` integrate over together
/// (lowest, highest; 1 included).
pub fn support_of(dists: &[SpeedDistribution]) -> (f64, f64) {
    dists
        .iter()
        .map(speed_support)
        .fold((1.0, 1.0), |(a, b), (lo, hi)| (a.min(lo), b.max(hi)))
}

/// The band `fmin`, `fmax` (Hz), each defaulting to 20 and 3000 Hz.
pub fn band_or_default(fmin: Option<f64>, fmax: Option<f64>) -> Result<Band> {
    let d = Band::default();
    let b = Band {
        fmin_hz: fmin.unwrap_or(d.fmin_hz),
        fmax_hz: fmax.unwrap_or(d.fmax_hz),
    };
    b.validate()?;
    Ok(b)
}

/// The mean-speed band `fmin`, `fmax` of an analysis of `d` whose speed
/// ratios span `support` (lowest, highest): on a track with a measured
/// receptance the defaults are its band ([`measured_band`]) divided by the
/// speed ratios, f_min = f_lo / x_lo and f_max = f_hi / x_hi, so that every
/// wheel frequency x f the analysis needs was measured (docs/formats.md,
/// "Measured receptance"); elsewhere 20 and 3000 Hz. Refused where the
/// measured band leaves no such band, naming it.
pub fn search_band(
    d: &TrackDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    support: (f64, f64),
) -> Result<Band> {
    band_within(measured_band(d), fmin, fmax, support)
}

/// The band where every measured wheel receptance of the train `t` has
/// values (the intersection of their bands), Hz; `None` where every wheel
/// is rigid (a train's rail is always modelled).
pub fn train_measured_band(t: &TrainDerivation) -> Option<(f64, f64)> {
    let all: Vec<&[f64]> = t
        .transfer
        .wheels()
        .iter()
        .filter_map(|c| match &c.wheel {
            WheelReceptance::Measured(m) => Some(m.frequencies()),
            WheelReceptance::Rigid { .. } => None,
        })
        .collect();
    shared_band(&all)
}

/// [`search_band`] for the train `t`: the defaults and the refusal from
/// the band its wheels' measured receptances share
/// ([`train_measured_band`]).
pub fn train_search_band(
    t: &TrainDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    support: (f64, f64),
) -> Result<Band> {
    band_within(train_measured_band(t), fmin, fmax, support)
}

/// The band of [`search_band`] given the measured band `measured`.
fn band_within(
    measured: Option<(f64, f64)>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    support: (f64, f64),
) -> Result<Band> {
    let Some((lo, hi)) = measured else {
        return band_or_default(fmin, fmax);
    };
    let (xlo, xhi) = support;
    let b = Band {
        fmin_hz: fmin.unwrap_or(lo / xlo),
        fmax_hz: fmax.unwrap_or(hi / xhi),
    };
    if b.validate().is_err() && (fmin.is_none() || fmax.is_none()) {
        return Err(Error::Refused {
            message: format!(
                "the measured receptance's band {lo} to {hi} Hz is too narrow for speed ratios {xlo:.4} to \
                 {xhi:.4}: the analysis needs wheel frequencies x f from {lo} Hz to {hi} Hz for every \
                 mean-speed frequency f, which leaves no band (f from {:.4} to {:.4} Hz); measure a wider \
                 band or narrow the speeds",
                lo / xlo,
                hi / xhi
            )
            .into(),
        });
    }
    let (flo, fhi) = (lo / xlo, hi / xhi);
    let outside = |name: &str, v: f64, side: &str, end: f64| {
        Error::invalid(
            name,
            v,
            format!(
                "{side} the measured receptance's band: {lo} to {hi} Hz of wheel frequencies \
                 covers mean-speed frequencies {flo:.4} to {fhi:.4} Hz under speed ratios \
                 {xlo:.4} to {xhi:.4} (a measured receptance is not extrapolated); give at {} \
                 {end:.4} Hz or measure a wider band",
                if side == "below" { "least" } else { "most" }
            ),
        )
    };
    if b.fmin_hz < flo * (1.0 - 1e-12) {
        return Err(outside("fmin", b.fmin_hz, "below", flo));
    }
    if b.fmax_hz > fhi * (1.0 + 1e-12) {
        return Err(outside("fmax", b.fmax_hz, "above", fhi));
    }
    b.validate()?;
    Ok(b)
}

/// The band and the sample count of the fit of D(s) on a track: `fmin`,
/// `fmax`, `points` where given; on a track with a measured receptance the
/// defaults are its band ([`measured_band`]) and, where one receptance is
/// measured at frequencies spaced evenly in ln f, its own count of
/// frequencies over that band, so that the samples fall on the measured
/// frequencies (between them a measured receptance is interpolated, which
/// no rational function follows closely); elsewhere 20-3000 Hz and 400
/// samples.
pub fn fit_band(
    d: &TrackDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    points: Option<usize>,
) -> Result<(Band, usize)> {
    let default_points = 400;
    let Some((lo, hi)) = measured_band(d) else {
        return Ok((
            band_or_default(fmin, fmax)?,
            points.unwrap_or(default_points),
        ));
    };
    let b = Band {
        fmin_hz: fmin.unwrap_or(lo),
        fmax_hz: fmax.unwrap_or(hi),
    };
    b.validate()?;
    let on_nodes = match measured_frequencies(d).as_slice() {
        [f] if fmin.is_none() && fmax.is_none() && log_uniform(f) => Some(f.len()),
        _ => None,
    };
    Ok((b, points.or(on_nodes).unwrap_or(default_points)))
}

/// Whether the frequencies `f` are spaced evenly in ln f (to 1e-9 of a
/// step): the samples of [`fit_band`] then fall on them.
fn log_uniform(f: &[f64]) -> bool {
    let n = f.len();
    if n < 2 {
        return false;
    }
    let step = (f[n - 1] / f[0]).ln() / (n - 1) as f64;
    f.iter()
        .enumerate()
        .all(|(k, &x)| ((x / f[0]).ln() - k as f64 * step).abs() <= 1e-9 * step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::growth::report::track_growth_report;
    use crate::growth::source::{GrowthRequest, TrackPass};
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

    /// A track's growth and sweep documents have the keys of a modal
    /// model's (one schema whatever the source), with the track's
    /// `peak_at_edge` aliases beside them; the sweep's second point is the
    /// growth report's distribution, the same numbers. Filter on and off.
    #[test]
    fn track_documents_have_the_modal_keys_and_agree() {
        use crate::growth::SpreadMeasure;
        use crate::growth::report::{growth_report, report_sweep, sweep_report};
        use crate::speed::Family;
        let modal = crate::physical::table1_model();
        let dist = SpeedDistribution::Normal { std: 0.05 };
        let m = serde_json::to_value(
            growth_report(&modal, &dist, &GrowthRequest::named("normal")).unwrap(),
        )
        .unwrap();
        let ms = serde_json::to_value(
            sweep_report(
                &modal,
                Family::Normal,
                SpreadMeasure::Std,
                0.05,
                2,
                1.0,
                false,
            )
            .unwrap(),
        )
        .unwrap();
        let mut d = derive_track(EXAMPLE, None, None).unwrap();
        for filter in [true, false] {
            if !filter {
                d.transfer = d.transfer.clone().with_filter(ContactFilter::None);
            }
            let request = GrowthRequest::named("normal");
            let g = track_growth_report(&d, &dist, &request, &Band::default()).unwrap();
            let t = serde_json::to_value(&g).unwrap();
            for key in m.as_object().unwrap().keys() {
                assert!(t.get(key).is_some(), "track growth lacks {key}");
            }
            for key in [
                "peak_at_edge",
                "baseline_peak_at_edge",
                "search_points",
                "model",
            ] {
                assert!(t.get(key).is_some(), "track growth lacks {key}");
            }
            let pass = TrackPass::new(&d, &Band::default(), &dist, &request).unwrap();
            let s = report_sweep(&pass, Family::Normal, SpreadMeasure::Std, &[0.0, 0.05]).unwrap();
            let ts = serde_json::to_value(&s).unwrap();
            for key in ms.as_object().unwrap().keys() {
                assert!(ts.get(key).is_some(), "track sweep lacks {key}");
            }
            assert_eq!(s.growth_rate[1], g.growth_rate);
            assert_eq!(s.growth_rate[0], g.baseline_growth_rate);
            assert_eq!(
                s.linear_limit.linear_limit_amplitude_m[1],
                g.linear_limit.linear_limit_amplitude_m
            );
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

/// What an analysis of a train used (the `model` of its JSON): the track's
/// keys ([`TrackModelReport`], of the first wheel's contact) and `train`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainModelReport {
    /// The track, as for one wheel.
    #[serde(flatten)]
    pub track: TrackModelReport,
    /// The train.
    pub train: TrainReport,
}

/// The `model.train` of a train's document: its wheels, front first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainReport {
    /// k_c of each wheel, N/m.
    pub contact_stiffness: Vec<f64>,
    /// The Hertz semi-axis along the rail of each wheel, m.
    pub contact_semi_axis_m: Vec<f64>,
    /// Label of the train file.
    pub name: Option<String>,
    /// s_j, m behind the first wheel.
    pub offsets_m: Vec<f64>,
    /// Grid step in ln w of the search (the wheels' interference).
    pub phase_grid_step: f64,
    /// Distinct entries of the rail's transfer-receptance matrix.
    pub rail_entries: usize,
    /// K_b of each wheel per model pass.
    pub wear_gain: Vec<f64>,
    /// P0 of each wheel, N.
    pub wheel_load_n: Vec<f64>,
    /// The rigid mass of each wheel, kg (null: measured).
    pub wheel_mass_kg: Vec<Option<f64>>,
    /// The measured-receptance CSV of each wheel as the train file names
    /// it (null: the physical file's wheel, rigid or measured).
    pub wheel_receptance: Vec<Option<String>>,
    /// N, the wheels on the rail.
    pub wheels: usize,
}
