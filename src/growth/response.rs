//! The one-pass frequency response ln|A(i w; a)| (eq 8) of any source
//! ([`Source`]: a modal or fitted model, or a track), as the document of
//! `response`: written once for every source, with the finiteness check
//! every front end applies.

use serde::Serialize;

use super::fitted::FittedModelReport;
use super::receptance::Band;
use super::source::{ModelReport, Source};
use super::track_report::{TrackModelReport, TrainModelReport};
use crate::error::{Error, Result};
use crate::pass::PassTransfer;
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;

/// The document of `response` (docs/formats.md, "`response` JSON").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseReport {
    /// The speed ratio a of the pass.
    pub speed_ratio: f64,
    /// `linear`: the frequencies are spaced evenly.
    pub spacing: &'static str,
    /// Whether the independent-mode form, eq (11), was used.
    pub independent_modes: bool,
    /// Frequencies at mean speed, Hz.
    pub frequency_hz: Vec<f64>,
    /// Their wavelengths V / f, m.
    pub wavelength_m: Vec<f64>,
    /// ln|A(i w; a)| at each, Np.
    pub log_gain: Vec<f64>,
    /// With a track: what the response used (no table: the receptances are
    /// evaluated directly); with a fitted model: its form and the evaluated
    /// band; absent for a model with modes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelReport>,
}

/// ln|A(i w; a)| (eq 8) of `source` at each of `frequency_hz` (mean-speed
/// Hz; w = 2 pi f) and speed ratio `speed_ratio`, in the independent-mode
/// form (eq 11) where `independent_modes` (a modal model only). Refuses a
/// value that is not finite, naming its frequency.
///
/// # Example
/// Far above the modes ln|A| tends to ln(1 + K_b).
/// ```
/// use corrugation::growth::response::log_gains;
/// use corrugation::growth::source::Source;
/// let m = corrugation::physical::table1_model();
/// let kb = m.wear_gain();
/// let g = log_gains(&Source::Model(m), &[1e6], 1.0, false)?;
/// assert!((g[0] / kb.ln_1p() - 1.0).abs() < 1e-3);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn log_gains(
    source: &Source,
    frequency_hz: &[f64],
    speed_ratio: f64,
    independent_modes: bool,
) -> Result<Vec<f64>> {
    use rayon::prelude::*;
    let omega = |f: f64| std::f64::consts::TAU * f;
    let out: Vec<f64> = match source {
        Source::Model(model) => {
            let tf = PassTransfer::new(model);
            frequency_hz
                .iter()
                .map(|&f| match independent_modes {
                    true => tf.log_gain_independent(omega(f), speed_ratio),
                    false => tf.log_gain(omega(f), speed_ratio),
                })
                .collect()
        }
        Source::Track(d) => frequency_hz
            .par_iter()
            .map(|&f| d.transfer.log_gain(omega(f), speed_ratio))
            .collect(),
    };
    finite(out, frequency_hz, speed_ratio)
}

/// `out` (ln|A| at `frequency_hz`), refused where a value is not finite.
fn finite(out: Vec<f64>, frequency_hz: &[f64], speed_ratio: f64) -> Result<Vec<f64>> {
    if let Some(k) = out.iter().position(|g| !g.is_finite()) {
        return Err(Error::Refused {
            message: format!(
                "ln|A| at {} Hz (speed ratio {speed_ratio}) is not a finite number; this is outside what the model evaluates",
                frequency_hz[k]
            )
            .into(),
        });
    }
    Ok(out)
}

/// The document of `response`: ln|A| of `source` at `frequency_hz` (the
/// linear grid from `band.fmin_hz` to `band.fmax_hz`) with the wavelengths
/// at the source's mean speed and what the response used.
///
/// # Example
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::response::response_report;
/// use corrugation::growth::source::Source;
/// let s = Source::Model(corrugation::physical::table1_model());
/// let band = Band { fmin_hz: 100.0, fmax_hz: 600.0 };
/// let r = response_report(&s, &[100.0, 600.0], &band, 1.0, false)?;
/// assert_eq!(r.log_gain.len(), 2);
/// assert!((r.wavelength_m[0] - 22.22 / 100.0).abs() < 1e-12);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn response_report(
    source: &Source,
    frequency_hz: &[f64],
    band: &Band,
    speed_ratio: f64,
    independent_modes: bool,
) -> Result<ResponseReport> {
    let log_gain = log_gains(source, frequency_hz, speed_ratio, independent_modes)?;
    let mean_speed = source.mean_speed();
    let model = match source {
        Source::Model(m) => FittedModelReport::of(m, band).map(ModelReport::Fitted),
        Source::Track(d) => Some(ModelReport::Track(Box::new(TrackModelReport::of(
            d,
            &d.transfer,
            None,
            band,
        )))),
    };
    Ok(ResponseReport {
        speed_ratio,
        spacing: "linear",
        independent_modes,
        frequency_hz: frequency_hz.to_vec(),
        wavelength_m: frequency_hz.iter().map(|&f| mean_speed / f).collect(),
        log_gain,
        model,
    })
}

/// The document of `response --train`: ln|A_train| of the train `t` on the
/// track of `d` at `frequency_hz` (mean-speed Hz) and `speed_ratio`, the
/// receptances evaluated directly, with the track's and the train's
/// `model`.
pub fn train_response_report(
    d: &TrackDerivation,
    t: &TrainDerivation,
    frequency_hz: &[f64],
    band: &Band,
    speed_ratio: f64,
) -> Result<ResponseReport> {
    use rayon::prelude::*;
    let tf = &t.transfer;
    let out: Vec<f64> = frequency_hz
        .par_iter()
        .map(|&f| tf.log_gain(std::f64::consts::TAU * f, speed_ratio))
        .collect();
    let log_gain = finite(out, frequency_hz, speed_ratio)?;
    let mut track = TrackModelReport::of(d, &d.transfer, None, band);
    track.mean_speed = tf.mean_speed();
    let train = super::train::train_report(t, tf, band);
    let mean_speed = tf.mean_speed();
    Ok(ResponseReport {
        speed_ratio,
        spacing: "linear",
        independent_modes: false,
        frequency_hz: frequency_hz.to_vec(),
        wavelength_m: frequency_hz.iter().map(|&f| mean_speed / f).collect(),
        log_gain,
        model: Some(ModelReport::Train(Box::new(TrainModelReport {
            track,
            train,
        }))),
    })
}
