//! Figures 15-17: the paper's study on a real track (docs/model.md,
//! "The paper's study on a real track"). Not figures of the paper: they ask
//! whether its conclusion, that a spread of pass speeds lengthens the grind
//! interval many times, holds when Table 1's lumped rail is replaced by a
//! 60E1 rail on a ballasted track.
//!
//! The model is the pass transfer on receptances
//! ([`ReceptanceTransfer`]), A(i w; a) = 1 + K_b H(k)^2 / (1 + k_c (G_w +
//! G_r)(i a w)), with Table 1's wheel, contact and wear (real passes) and
//! the track of the example file `examples/track-60e1-physical.toml`
//! (embedded: the library reads no files): 60E1 on discrete supports every
//! 0.6 m, the wheel at midspan (the file's `contact_position`), and the
//! same track with its seats spread into a continuous support.
//!
//! * **Fig 15**: the receptance |G_r| of the track on continuous support
//!   and on discrete supports above a sleeper and at midspan.
//! * **Fig 16a-d**: the growth spectrum ln g(w) = E[ln|A(i w; x)|] per
//!   pass against the frequency at mean speed (wavelength V / f), at
//!   normal speed spreads of 0, 2.5, 5 and 10 % (standard deviation of
//!   the speed ratio), on each track, with and without the contact filter.
//! * **Fig 17a-c**: G_r = max_w g(w) - 1, the grind-interval factor
//!   f = ln(1 + G_r(0)) / ln(1 + G_r(sigma)) and the wavelength of the
//!   fastest growth against the standard deviation, beside Table 1's model.

use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::growth::receptance::{Band, BandGrowth, expected_log_gain_on, growth_rate_on};
use crate::growth::sweep::{SpreadMeasure, sweep};
use crate::growth::{GrowthOptions, grind_interval_factor};
use crate::pass::ReceptanceTransfer;
use crate::pass::filter::ContactFilter;
use crate::physical::track::{TrackDerivation, derive_track};
use crate::speed::{Family, SpeedDistribution, Spread};
use crate::track::summary::frequency_grid;
use crate::track::{SupportKind, Track};

use super::PaperSettings;

/// The physical file of the study (Table 1's wheel, contact and wear on a
/// 60E1 rail on discrete supports, the wheel at midspan), embedded.
pub const TRACK_FILE: &str = include_str!("../../examples/track-60e1-physical.toml");

/// The speed spreads of fig 16: standard deviations of the speed ratio.
pub const SPECTRUM_STDS: [f64; 4] = [0.0, 0.025, 0.05, 0.1];

/// The largest standard deviation of fig 17.
pub const MAX_STD: f64 = 0.1;

/// The standard deviation of the claims (as Table 1's 15.6 times).
pub const CLAIM_STD: f64 = 0.05;

/// The frequency band of every figure, Hz at mean speed: the default band
/// of `growth --physical` (20 Hz to 3 kHz).
pub fn band() -> Band {
    Band::default()
}

/// One track of the study, its transfers tabulated over the band that the
/// widest spread needs (filter on and off).
#[derive(Debug, Clone)]
pub struct StudyTrack {
    /// "continuous" or "discrete, midspan" (the support and the position).
    pub label: String,
    /// "continuous" or "discrete".
    pub support: &'static str,
    /// The contact position the transfer uses ("midspan"; on a continuous
    /// support it has no effect).
    pub contact_position: String,
    /// The track model.
    pub track: Track,
    /// The derivation of the physical file (k_c, K_b, semi-axis).
    pub derivation: TrackDerivation,
    /// The transfer with the Hertz contact filter.
    pub filtered: ReceptanceTransfer,
    /// The same without the filter (H = 1).
    pub unfiltered: ReceptanceTransfer,
}

impl StudyTrack {
    /// The transfer with (`true`) or without the filter.
    pub fn transfer(&self, filter: bool) -> &ReceptanceTransfer {
        if filter {
            &self.filtered
        } else {
            &self.unfiltered
        }
    }
}

/// [`TRACK_FILE`] with its `[track] support` set to `support`.
fn file_with_support(support: &str) -> Result<String> {
    let mut table: toml::Table = TRACK_FILE
        .parse()
        .map_err(|e: toml::de::Error| Error::parse("track study file", e.to_string()))?;
    let track = table
        .get_mut("track")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| Error::parse("track study file", "no [track] table"))?;
    track.insert("support".into(), toml::Value::String(support.into()));
    toml::to_string(&table).map_err(|e| Error::parse("track study file", e.to_string()))
}

/// The study's track on `support` ("continuous" or "discrete"), tabulated
/// for speed spreads up to `max_std`.
pub fn study_track(support: &str, max_std: f64) -> Result<StudyTrack> {
    let derivation = derive_track(&file_with_support(support)?, None, None)?;
    let crate::pass::receptance::RailReceptance::Track { track, .. } = derivation.transfer.rail()
    else {
        return Err(Error::refused("the track study needs a modelled track"));
    };
    let track = *track;
    let semi_axis = derivation.contact.semi_axis_rolling;
    let widest = SpeedDistribution::Normal { std: max_std };
    let (lo, hi) = band().wheel_band(&widest);
    // The filter is not in the rail's table: tabulate once, for both.
    let mut filtered = derivation
        .transfer
        .clone()
        .with_filter(ContactFilter::Hertz { semi_axis });
    let step = filtered.grid_step();
    filtered.tabulate(lo, hi, step)?;
    let unfiltered = filtered.clone().with_filter(ContactFilter::None);
    let (support_name, label) = match track.kind {
        SupportKind::Continuous => ("continuous", "continuous".to_string()),
        SupportKind::Discrete => (
            "discrete",
            format!("discrete, {}", derivation.contact_position),
        ),
    };
    Ok(StudyTrack {
        label,
        support: support_name,
        contact_position: derivation.contact_position.clone(),
        track,
        derivation,
        filtered,
        unfiltered,
    })
}

/// The receptances of fig 15 on a frequency grid, m/N (e^{i w t}).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackReceptances {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// On continuous support.
    pub continuous: Vec<Complex64>,
    /// On discrete supports, above a sleeper (x = 0).
    pub sleeper: Vec<Complex64>,
    /// On discrete supports, at midspan (x = L / 2).
    pub midspan: Vec<Complex64>,
    /// The pinned-pinned frequency of the bay, Hz (the closed form of
    /// [`crate::track::RailSection::pinned_pinned_frequency_hz`]).
    pub pinned_pinned_hz: f64,
    /// The pinned-pinned band: the frequencies around the pinned-pinned
    /// resonance where |G_midspan| > 2 |G_sleeper| (grid points), Hz.
    pub pinned_pinned_band_hz: Option<(f64, f64)>,
}

/// The receptances of `discrete` (a discrete track) and of the same track
/// on continuous support at `points` log-spaced frequencies over `band`.
///
/// # Example
/// The study's 60E1 track: at 1 kHz the midspan receptance is over twice
/// the one above a sleeper, inside the pinned-pinned band around 1067 Hz.
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::paper::track_figures::track_receptances;
/// use corrugation::track::{RailSection, Track};
/// // The example file's track: 60E1 on the example track's seats.
/// let track = Track { rail: RailSection::named("60E1").unwrap(), ..Track::example() };
/// let band = Band { fmin_hz: 1000.0, fmax_hz: 1100.0 };
/// let r = track_receptances(&track, &band, 3);
/// assert!(r.midspan[0].norm() > 2.0 * r.sleeper[0].norm());
/// assert!((r.pinned_pinned_hz - 1067.0).abs() < 1.0);
/// ```
pub fn track_receptances(discrete: &Track, band: &Band, points: usize) -> TrackReceptances {
    let f = frequency_grid(band.fmin_hz, band.fmax_hz, points, true);
    let cont = Track {
        kind: SupportKind::Continuous,
        ..*discrete
    };
    let half = 0.5 * discrete.sleeper_spacing;
    let sleeper = discrete.receptances(0.0, 0.0, &f);
    let midspan = discrete.receptances(half, 0.0, &f);
    let pp = discrete
        .rail
        .pinned_pinned_frequency_hz(discrete.sleeper_spacing);
    let above = |k: usize| midspan[k].norm() > 2.0 * sleeper[k].norm();
    let band = f
        .iter()
        .position(|&x| x >= pp)
        .filter(|&k| above(k))
        .map(|k0| {
            let lo = (0..=k0)
                .rev()
                .take_while(|&k| above(k))
                .last()
                .unwrap_or(k0);
            let hi = (k0..f.len()).take_while(|&k| above(k)).last().unwrap_or(k0);
            (f[lo], f[hi])
        });
    TrackReceptances {
        continuous: cont.receptances(0.0, 0.0, &f),
        frequency_hz: f,
        sleeper,
        midspan,
        pinned_pinned_hz: pp,
        pinned_pinned_band_hz: band,
    }
}

/// A normal spread of standard deviation `std` (constant speed at 0).
fn normal(std: f64) -> Result<SpeedDistribution> {
    SpeedDistribution::symmetric(Family::Normal, Spread::Std(std))
}

/// The growth spectrum ln g(w) = E[ln|A(i w; x)|] per pass (eq 12-13) of
/// `tf` at each frequency of `frequency_hz` (at mean speed, Hz) under a
/// normal spread of `std`, by the adaptive quadrature of
/// [`expected_log_gain_on`] (absolute error 1e-8 |K_b|).
///
/// # Example
/// At constant speed g is |A| itself: on the study's discrete track at
/// 1 kHz, ln g = ln|A(i w; 1)|.
/// ```
/// use corrugation::paper::track_figures::{growth_spectrum, study_track};
/// let t = study_track("discrete", 0.1)?;
/// let tf = t.transfer(true);
/// let g = growth_spectrum(tf, 0.0, &[1000.0])?;
/// let w = std::f64::consts::TAU * 1000.0;
/// assert_eq!(g[0], tf.log_gain(w, 1.0));
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn growth_spectrum(
    tf: &ReceptanceTransfer,
    std: f64,
    frequency_hz: &[f64],
) -> Result<Vec<f64>> {
    use crate::numeric::par;
    let dist = normal(std)?;
    par::try_map(frequency_hz.len(), &|i| {
        let omega = std::f64::consts::TAU * frequency_hz[i];
        expected_log_gain_on(tf, &dist, omega, false).map(|e| e.value)
    })
}

/// G_r against the standard deviation on one transfer (fig 17).
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadSweep {
    /// Legend label.
    pub label: String,
    /// Standard deviations of the speed ratio.
    pub std: Vec<f64>,
    /// G_r per real pass.
    pub growth_rate: Vec<f64>,
    /// ln(1 + G_r), Np per pass.
    pub log_gain_peak: Vec<f64>,
    /// Frequency of the fastest growth at mean speed, Hz.
    pub peak_frequency_hz: Vec<f64>,
    /// Its wavelength V / f, m.
    pub peak_wavelength_m: Vec<f64>,
    /// Whether the supremum lay at an edge of the band (`Some("fmin")`...).
    pub peak_at_edge: Vec<Option<&'static str>>,
    /// f = ln(1 + G_r(0)) / ln(1 + G_r); `None` where unbounded.
    pub grind_interval_factor: Vec<Option<f64>>,
}

impl SpreadSweep {
    fn from_points(label: String, std: Vec<f64>, g: &[BandGrowth]) -> Self {
        let base = g[0].log_gain_peak;
        SpreadSweep {
            label,
            growth_rate: g.iter().map(|r| r.growth_rate).collect(),
            log_gain_peak: g.iter().map(|r| r.log_gain_peak).collect(),
            peak_frequency_hz: g.iter().map(|r| r.peak_frequency_hz).collect(),
            peak_wavelength_m: g.iter().map(|r| r.peak_wavelength_m).collect(),
            peak_at_edge: g.iter().map(|r| r.peak_at_edge).collect(),
            grind_interval_factor: g
                .iter()
                .map(|r| grind_interval_factor(base, r.log_gain_peak).factor)
                .collect(),
            std,
        }
    }

    /// The index of the point nearest to standard deviation `std`.
    pub fn nearest(&self, std: f64) -> usize {
        (0..self.std.len())
            .min_by(|&a, &b| {
                (self.std[a] - std)
                    .abs()
                    .total_cmp(&(self.std[b] - std).abs())
            })
            .unwrap_or(0)
    }
}

/// G_r of `tf` over [`band`] at each standard deviation of `stds` (the
/// first must be 0: the baseline of the grind-interval factor), by
/// [`growth_rate_on`] on the transfer's grid step.
///
/// # Example
/// The study's discrete track at midspan with the filter: 1.562e-7 per
/// pass at constant speed, a grind interval 1.76 times longer at 5 %.
/// ```
/// use corrugation::paper::track_figures::{spread_sweep, study_track};
/// let t = study_track("discrete", 0.1)?;
/// let s = spread_sweep("discrete", t.transfer(true), &[0.0, 0.05])?;
/// assert!((s.growth_rate[0] / 1.562e-7 - 1.0).abs() < 1e-3);
/// assert!((s.grind_interval_factor[1].unwrap() - 1.76).abs() < 0.005);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn spread_sweep(label: &str, tf: &ReceptanceTransfer, stds: &[f64]) -> Result<SpreadSweep> {
    use crate::numeric::par;
    if stds.first() != Some(&0.0) {
        return Err(Error::invalid(
            "stds",
            format!("{stds:?}"),
            "the first standard deviation must be 0 (the constant-speed baseline)",
        ));
    }
    let step = tf.grid_step();
    let v = tf.mean_speed();
    let g: Vec<BandGrowth> = par::try_map(stds.len(), &|i| {
        growth_rate_on(tf, v, &normal(stds[i])?, &band(), step)
    })?;
    Ok(SpreadSweep::from_points(label.into(), stds.to_vec(), &g))
}

/// Table 1's model (the `table1` preset, real passes) on the same
/// standard deviations (its own mode-seeded search, as fig 12).
pub fn table1_sweep(points: usize) -> Result<SpreadSweep> {
    let model = super::paper_model();
    let s = sweep(
        &model,
        Family::Normal,
        SpreadMeasure::Std,
        MAX_STD,
        points,
        &GrowthOptions::default(),
    )?;
    Ok(SpreadSweep {
        label: "Table 1 (lumped rail, no filter)".into(),
        peak_at_edge: vec![None; s.std.len()],
        std: s.std,
        growth_rate: s.growth_rate,
        log_gain_peak: s.log_gain_peak,
        peak_frequency_hz: s.peak_frequency_hz,
        peak_wavelength_m: s.peak_wavelength_m,
        grind_interval_factor: s.grind_interval_factor,
    })
}

/// Everything the stage computes.
#[derive(Debug, Clone)]
pub struct TrackStudy {
    /// Continuous, then discrete.
    pub tracks: Vec<StudyTrack>,
    /// Fig 15.
    pub receptances: TrackReceptances,
    /// Fig 16's abscissae, Hz.
    pub spectrum_hz: Vec<f64>,
    /// Fig 16: per track (as `tracks`), per filter (on, off), per
    /// standard deviation of [`SPECTRUM_STDS`], ln g at `spectrum_hz`.
    pub spectra: Vec<[Vec<Vec<f64>>; 2]>,
    /// Fig 17: Table 1's model, then per track filter on and off.
    pub sweeps: Vec<SpreadSweep>,
}

/// Grid sizes of a run: (receptance points, spectrum points, sweep points).
pub fn resolution(s: &PaperSettings) -> (usize, usize, usize) {
    if s.quick {
        (120, 100, 5)
    } else {
        (600, 500, 21)
    }
}

/// Computes the study (module docs) at the resolution of `s`.
pub fn compute(s: &PaperSettings) -> Result<TrackStudy> {
    let (nr, ns, nw) = resolution(s);
    let tracks = vec![
        study_track("continuous", MAX_STD)?,
        study_track("discrete", MAX_STD)?,
    ];
    let receptances = track_receptances(&tracks[1].track, &band(), nr);
    let spectrum_hz = frequency_grid(band().fmin_hz, band().fmax_hz, ns, true);
    let mut spectra = Vec::new();
    for t in &tracks {
        let per = |filter: bool| -> Result<Vec<Vec<f64>>> {
            SPECTRUM_STDS
                .iter()
                .map(|&sd| growth_spectrum(t.transfer(filter), sd, &spectrum_hz))
                .collect()
        };
        spectra.push([per(true)?, per(false)?]);
    }
    let stds = crate::pass::transfer::linear_grid(0.0, MAX_STD, nw);
    let mut sweeps = vec![table1_sweep(nw)?];
    for t in &tracks {
        for filter in [true, false] {
            let label = format!("{}, filter {}", t.label, if filter { "on" } else { "off" });
            sweeps.push(spread_sweep(&label, t.transfer(filter), &stds)?);
        }
    }
    Ok(TrackStudy {
        tracks,
        receptances,
        spectrum_hz,
        spectra,
        sweeps,
    })
}
