//! Figure 18 and its claim: the study on a real track with trains instead
//! of single wheels (docs/model.md, "The pass of a train"). Not a figure of
//! the paper: the paper and figs 15-17 pass one wheel at a time; on a real
//! track the wheels of a bogie and of a car stand on one rail, coupled
//! through its transfer receptance, all at the train's speed.
//!
//! Trains: one wheel, a two-axle bogie (2.5 m) and a four-axle car (bogies
//! 12.6 m apart: wheels at 0, 2.5, 12.6 and 15.1 m), on the study's
//! continuous and discrete tracks (figs 15-17, filter on).
//!
//! * **Fig 18a-b**: the growth spectrum per wheel at constant speed,
//!   ln|A_train(i w; 1)| / N, against the frequency at mean speed, on each
//!   track (sampled on the spectrum's grid: the wheels' interference has
//!   structure finer than it, which the growth search resolves).
//! * **Fig 18c**: the grind-interval factor against the standard deviation
//!   of a normal spread of train speeds.

use crate::error::Result;
use crate::figures::{Curve, CurveStyle, Figure};
use crate::growth::grind_interval_factor;
use crate::growth::receptance::Band;
use crate::growth::source::{GrowthRequest, PassModel};
use crate::growth::train::TrainPass;
use crate::physical::track::TrackDerivation;
use crate::physical::train::{TrainDerivation, derive_train};
use crate::speed::SpeedDistribution;
use crate::track::summary::frequency_grid;
use crate::train::Train;

use super::track_figures::{StudyTrack, study_track};
use super::{Claim, PaperRun, PaperSettings};

/// The trains of the study: label and offsets (m).
pub const TRAINS: [(&str, &[f64]); 3] = [
    ("one wheel", &[0.0]),
    ("two-axle bogie, 2.5 m", &[0.0, 2.5]),
    ("four-axle car", &[0.0, 2.5, 12.6, 15.1]),
];

/// The spreads of fig 18c (standard deviations of the train speed ratio).
pub const STDS: [f64; 4] = [0.0, 0.025, 0.05, 0.1];

/// The band of the study, Hz at mean speed (the trains' peaks lie within
/// it on both tracks; 20 Hz to 2 kHz keeps the car's fine search short).
pub fn band() -> Band {
    Band {
        fmin_hz: 20.0,
        fmax_hz: 2000.0,
    }
}

/// One train on one track: the growth at each of [`STDS`].
#[derive(Debug, Clone)]
pub struct TrainSweep {
    /// "bogie on the continuous track" style label.
    pub label: String,
    /// Wheels N.
    pub wheels: usize,
    /// ln(1 + G_r) per train pass at each spread.
    pub log_gain_peak: Vec<f64>,
    /// The peak's wavelength at each spread, m.
    pub peak_wavelength_m: Vec<f64>,
}

impl TrainSweep {
    /// ln(1 + G_r(0)) / ln(1 + G_r) at spread index `j`.
    pub fn factor(&self, j: usize) -> Option<f64> {
        grind_interval_factor(self.log_gain_peak[0], self.log_gain_peak[j]).factor
    }
}

fn sweep_of(d: &TrackDerivation, t: &TrainDerivation, label: String) -> Result<TrainSweep> {
    use crate::numeric::par;
    let widest = SpeedDistribution::Normal { std: STDS[3] };
    let request = GrowthRequest::named("normal");
    let pass = TrainPass::new(d, t, &band(), &widest, &request)?;
    let peaks = par::try_map(STDS.len(), &|i| {
        let std = STDS[i];
        let d = if std == 0.0 {
            SpeedDistribution::Constant
        } else {
            SpeedDistribution::Normal { std }
        };
        pass.peak(&d)
    })?;
    Ok(TrainSweep {
        label,
        wheels: t.transfer.wheels().len(),
        log_gain_peak: peaks.iter().map(|p| p.log_gain_peak).collect(),
        peak_wavelength_m: peaks.iter().map(|p| p.peak_wavelength_m).collect(),
    })
}

/// Per train of [`TRAINS`]: its constant-speed spectrum per wheel and its
/// sweep.
pub type TrainRows = Vec<(Vec<f64>, TrainSweep)>;

/// The study: per track (continuous, discrete), per train, the sweep and
/// the constant-speed spectrum per wheel at `frequency_hz`.
pub struct TrainStudy {
    /// Fig 18a-b's abscissae, Hz.
    pub frequency_hz: Vec<f64>,
    /// Per track: its label and, per train, (spectrum per wheel, sweep).
    pub tracks: Vec<(String, TrainRows)>,
}

/// Computes the study at the spectrum resolution of `s`.
pub fn compute(s: &PaperSettings) -> Result<TrainStudy> {
    let points = if s.quick { 200 } else { 1000 };
    let frequency_hz = frequency_grid(band().fmin_hz, band().fmax_hz, points, true);
    let mut tracks = Vec::new();
    for support in ["continuous", "discrete"] {
        let st = study_track(support, STDS[3])?;
        let d = filtered_derivation(&st);
        let mut rows = Vec::new();
        for (name, offsets) in TRAINS {
            let t = derive_train(&d, &Train::at_offsets(offsets)?)?;
            let n = offsets.len() as f64;
            let spectrum = frequency_hz
                .iter()
                .map(|&f| t.transfer.log_gain(std::f64::consts::TAU * f, 1.0) / n)
                .collect();
            let sweep = sweep_of(&d, &t, format!("{name}, {}", st.label))?;
            rows.push((spectrum, sweep));
        }
        tracks.push((st.label.clone(), rows));
    }
    Ok(TrainStudy {
        frequency_hz,
        tracks,
    })
}

/// The study track's derivation with the Hertz filter on (the study's
/// filtered transfer).
fn filtered_derivation(st: &StudyTrack) -> TrackDerivation {
    TrackDerivation {
        transfer: st.filtered.clone(),
        ..st.derivation.clone()
    }
}

fn fig18_spectrum(study: &TrainStudy, k: usize, letter: char) -> Figure {
    let (label, rows) = &study.tracks[k];
    let support = if k == 0 { "continuous" } else { "discrete" };
    let mut fig = Figure::new(
        format!("fig18{letter}_train_growth_spectrum_{support}"),
        format!(
            "Fig 18{letter}: growth spectrum per wheel of a train on the {label} track, constant speed"
        ),
        "frequency at mean speed f = V / wavelength, Hz",
        "ln|A_train| / N, Np per wheel pass",
    );
    for (j, ((name, _), (spectrum, _))) in TRAINS.iter().zip(rows).enumerate() {
        let style = if j == 1 {
            CurveStyle::Dashed
        } else {
            CurveStyle::Line
        };
        fig.curves.push(Curve::new(
            *name,
            study.frequency_hz.clone(),
            spectrum.clone(),
            style,
            j,
        ));
    }
    fig.note = Some(format!(
        "Table 1's wheel, contact and wear, Hertz filter on; wheels coupled through the rail's transfer receptance, one speed per train; {} log-spaced frequencies (the wheels' interference, period V / (s_j - s_l) in f, is finer than this grid for the car)",
        study.frequency_hz.len()
    ));
    fig
}

fn fig18_factor(study: &TrainStudy) -> Figure {
    let mut fig = Figure::new(
        "fig18c_train_grind_interval_factor",
        "Fig 18c: grind-interval factor of a spread of train speeds, one wheel, a bogie and a car",
        "standard deviation of the train speed ratio",
        "grind-interval factor ln(1 + G_r(0)) / ln(1 + G_r)",
    );
    let mut c = 0;
    for (k, (_, rows)) in study.tracks.iter().enumerate() {
        for (_, sweep) in rows {
            let y = (0..STDS.len())
                .map(|j| sweep.factor(j).unwrap_or(f64::NAN))
                .collect();
            let style = if k == 0 {
                CurveStyle::Line
            } else {
                CurveStyle::Dashed
            };
            fig.curves
                .push(Curve::new(sweep.label.clone(), STDS.to_vec(), y, style, c));
            c += 1;
        }
    }
    fig.note = Some(format!(
        "normal spreads of the train speed; G_r per train pass searched over {:.0}-{:.0} Hz at mean speed",
        band().fmin_hz,
        band().fmax_hz
    ));
    fig
}

/// The claim: where a bogie puts the fastest growth and what a spread
/// does, against the independent reference (a bogie moves the
/// fastest-growing wavelength on a continuous ballasted track from about
/// 80 mm to about 20 mm).
fn claim(study: &TrainStudy) -> Claim {
    let j = STDS.iter().position(|&s| s == 0.05).unwrap_or(2);
    let rows: Vec<String> = study
        .tracks
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|(_, s)| s))
        .map(|s| {
            format!(
                "{}: {:.1} mm at constant speed, factor {} at 5 %",
                s.label,
                1e3 * s.peak_wavelength_m[0],
                s.factor(j)
                    .map_or("unbounded".into(), |f| format!("{f:.2}"))
            )
        })
        .collect();
    let cont = &study.tracks[0].1;
    let (one, bogie) = (&cont[0].1, &cont[1].1);
    let moved = (0.06..=0.1).contains(&one.peak_wavelength_m[0])
        && (0.015..=0.03).contains(&bogie.peak_wavelength_m[0]);
    Claim {
        figure: "fig18c_train_grind_interval_factor".into(),
        paper_says: "(not in the paper) a train's wheels stand on one rail together: on a continuous ballasted track a two-axle bogie moves the fastest-growing corrugation from about 80 mm (one wheel, near the contact resonance) to about 20 mm, and changes how much a speed spread helps".into(),
        we_find: format!(
            "{}; per wheel the bogie grows {:.2} times as fast as one wheel at constant speed on the continuous track",
            rows.join("; "),
            (bogie.log_gain_peak[0] / 2.0) / one.log_gain_peak[0]
        ),
        holds: moved,
    }
}

/// The stage: fig 18 with its claim.
pub fn stage(s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let study = compute(s)?;
    run.claims.push(claim(&study));
    run.figures.push(fig18_spectrum(&study, 0, 'a'));
    run.figures.push(fig18_spectrum(&study, 1, 'b'));
    run.figures.push(fig18_factor(&study));
    run.settings.push((
        "train study (fig 18)".into(),
        "the study's tracks (figs 15-17, filter on) with one wheel, a two-axle bogie (0, 2.5 m) and a four-axle car (0, 2.5, 12.6, 15.1 m), every wheel at Table 1's load; the wheels coupled through the rail's transfer receptance, one speed per train, first order in K_b within a train (docs/model.md, \"The pass of a train\")".into(),
    ));
    Ok(())
}
