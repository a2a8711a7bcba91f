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
    use crate::numeric::par;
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
        Source::Track(d) => par::map(frequency_hz.len(), &|i| {
            d.transfer.log_gain(omega(frequency_hz[i]), speed_ratio)
        }),
    };
    finite(out, frequency_hz, speed_ratio)
}

/// ln|A_train(i w; a)| (eq 8 for the wheels of a train: the log of the
/// profile's gain through one pass of all of them,
/// [`crate::pass::train::TrainTransfer::log_gain`]) of the train `t` on
/// its track at each of `frequency_hz` (mean-speed Hz; w = 2 pi f) and
/// speed ratio `speed_ratio`, the receptances evaluated directly. Refuses
/// a value that is not finite, naming its frequency (as [`log_gains`]).
///
/// # Example
/// A train of one wheel is the wheel alone on the track ([`log_gains`] of
/// the track), to rounding.
/// ```
/// use corrugation::growth::response::{log_gains, train_log_gains};
/// use corrugation::growth::source::Source;
/// use corrugation::physical::track::derive_track;
/// use corrugation::physical::train::derive_train;
/// use corrugation::train::Train;
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let f = [100.0, 400.0, 1000.0, 2500.0];
/// let one = train_log_gains(&derive_train(&d, &Train::at_offsets(&[0.0])?)?, &f, 1.02)?;
/// let alone = log_gains(&Source::Track(Box::new(d)), &f, 1.02, false)?;
/// for (a, b) in one.iter().zip(&alone) {
///     assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-12), "{a} {b}");
/// }
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn train_log_gains(
    t: &TrainDerivation,
    frequency_hz: &[f64],
    speed_ratio: f64,
) -> Result<Vec<f64>> {
    use crate::numeric::par;
    let tf = &t.transfer;
    let out: Vec<f64> = par::map(frequency_hz.len(), &|i| {
        tf.log_gain(std::f64::consts::TAU * frequency_hz[i], speed_ratio)
    });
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
    let tf = &t.transfer;
    let log_gain = train_log_gains(t, frequency_hz, speed_ratio)?;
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

/// The fields of a [`ResponseRequest`] as messages name them (the front
/// ends map them to their flags and keywords).
pub mod fields {
    use crate::error::Field;

    /// [`super::ResponseRequest::speed_ratio`].
    pub const SPEED_RATIO: Field = Field::named("speed_ratio");
    /// [`super::ResponseRequest::fmin`].
    pub const FMIN: Field = crate::numeric::grid::FMIN;
    /// [`super::ResponseRequest::fmax`].
    pub const FMAX: Field = crate::numeric::grid::FMAX;
    /// [`super::ResponseRequest::points`].
    pub const POINTS: Field = crate::numeric::grid::POINTS;
    /// [`super::ResponseRequest::independent_modes`].
    pub const INDEPENDENT_MODES: Field = Field::named("independent_modes");
}

use fields::{FMAX, FMIN, INDEPENDENT_MODES, POINTS, SPEED_RATIO};

/// What `response` is asked for: ln|A(i w; a)| at `points` linearly spaced
/// mean-speed frequencies from `fmin` to `fmax` (Hz, both included), speed
/// ratio a = `speed_ratio`, in the independent-mode form (eq 11) where
/// `independent_modes`. [`ResponseRequest::check`] refuses what the grid
/// cannot mean, [`ResponseRequest::check_source`] what the source cannot
/// take, and [`ResponseRequest::report`] is the document of any source,
/// alone or with a train.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseRequest {
    /// The speed ratio a of the pass (pass speed / mean speed), > 0.
    pub speed_ratio: f64,
    /// Lowest frequency at mean speed, Hz, >= 0.
    pub fmin: f64,
    /// Highest frequency at mean speed, Hz, >= `fmin`.
    pub fmax: f64,
    /// Number of frequencies, >= 1 (1 needs `fmin` = `fmax`).
    pub points: usize,
    /// The paper's independent-mode form, eq (11), instead of eq (8).
    pub independent_modes: bool,
}

impl ResponseRequest {
    /// Refuses a speed ratio that is not a finite number > 0, a band that
    /// is not 0 <= `fmin` <= `fmax` (finite), no points, one point of two
    /// different frequencies, or many copies of one. Errors name the
    /// fields (`speed_ratio`, `fmin`, `fmax`, `points`).
    ///
    /// # Example
    /// ```
    /// use corrugation::growth::response::ResponseRequest;
    /// let r = ResponseRequest { speed_ratio: 1.0, fmin: 10.0, fmax: 2000.0, points: 400, independent_modes: false };
    /// assert!(r.check().is_ok());
    /// let one = ResponseRequest { points: 1, ..r };
    /// assert!(one.check().unwrap_err().to_string().starts_with("points 1 with fmin 10 and fmax 2000"));
    /// let bad = ResponseRequest { fmax: 5.0, ..r };
    /// assert_eq!(bad.check().unwrap_err().to_string(), "fmax = 5: must be finite and >= fmin (10)");
    /// ```
    pub fn check(&self) -> Result<()> {
        let (a, lo, hi, n) = (self.speed_ratio, self.fmin, self.fmax, self.points);
        if !(a.is_finite() && a > 0.0) {
            return Err(Error::invalid(
                SPEED_RATIO,
                a,
                "must be a finite number > 0",
            ));
        }
        if !(lo.is_finite() && lo >= 0.0) {
            return Err(Error::invalid(FMIN, lo, "must be a finite number >= 0"));
        }
        if !(hi.is_finite() && hi >= lo) {
            let reason = crate::message!["must be finite and >= ", FMIN, format!(" ({lo})")];
            return Err(Error::invalid(FMAX, hi, reason));
        }
        if n == 0 {
            return Err(Error::invalid(
                POINTS,
                n,
                "at least one frequency is needed",
            ));
        }
        if n == 1 && hi != lo {
            return Err(Error::refused(crate::message![
                POINTS,
                " 1 with ",
                FMIN,
                format!(" {lo} and "),
                FMAX,
                format!(" {hi}: one point is "),
                FMIN,
                " only and ",
                FMAX,
                " would be ignored; give ",
                POINTS,
                " >= 2, or ",
                FMAX,
                " equal to ",
                FMIN
            ]));
        }
        if n > 1 && hi == lo {
            return Err(Error::refused(crate::message![
                FMIN,
                " = ",
                FMAX,
                format!(" = {lo} with "),
                POINTS,
                format!(" {n}: the same frequency {n} times; give "),
                POINTS,
                " 1, or ",
                FMAX,
                " > ",
                FMIN
            ]));
        }
        Ok(())
    }

    /// Refuses what `source` cannot take: the independent-mode form on a
    /// track (no modes) or on a fitted model (its sections are not modes),
    /// and a fitted model evaluated outside its band (every frequency
    /// times the speed ratio must lie in `fit_band_hz`; the message states
    /// the band and the ratio, and the band that works).
    ///
    /// # Example
    /// The example fitted model holds on [20, 3000] Hz: 10 Hz is below it.
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::growth::response::ResponseRequest;
    /// use corrugation::growth::source::Source;
    /// let fitted = Source::Model(ModalModel::example_section_form(1e-5));
    /// let r = ResponseRequest { speed_ratio: 1.0, fmin: 100.0, fmax: 2000.0, points: 400, independent_modes: false };
    /// assert!(r.check_source(&fitted).is_ok());
    /// let low = ResponseRequest { fmin: 10.0, ..r };
    /// let e = low.check_source(&fitted).unwrap_err().to_string();
    /// assert!(e.starts_with("fmin 10 to fmax 2000 Hz at speed_ratio 1: the fitted model holds on"), "{e}");
    /// ```
    pub fn check_source(&self, source: &Source) -> Result<()> {
        let model = match source {
            Source::Track(_) if self.independent_modes => {
                return Err(Error::refused(crate::message![
                    INDEPENDENT_MODES,
                    " applies to modal models; a track has no modes"
                ]));
            }
            Source::Track(_) => return Ok(()),
            Source::Model(m) => m,
        };
        super::fitted::require_exact(model, 1.0, self.independent_modes)?;
        let band =
            PassTransfer::new(model).check_band([self.fmin, self.fmax], [self.speed_ratio; 2]);
        band.map_err(|e| {
            let reason = match e {
                Error::InvalidParameter { reason, .. } => reason,
                Error::Refused { message } => message,
                other => other.to_string().into(),
            };
            let pieces = crate::message![
                FMIN,
                format!(" {} to ", self.fmin),
                FMAX,
                format!(" {} Hz at ", self.fmax),
                SPEED_RATIO,
                format!(" {}: ", self.speed_ratio)
            ];
            let mut all = pieces.pieces().to_vec();
            all.extend(reason.pieces().iter().cloned());
            Error::refused(crate::error::Message::from_pieces(all))
        })
    }

    /// The frequencies of the request, Hz (linearly spaced, both ends
    /// included).
    pub fn frequencies(&self) -> Vec<f64> {
        crate::numeric::grid::linear_grid(self.fmin, self.fmax, self.points)
    }

    /// The document of `response` on `source`, alone or with the train `t`
    /// derived on its track: [`train_response_report`] with a train, else
    /// [`response_report`] (the library chooses; a train on a model is
    /// refused).
    ///
    /// # Example
    /// The example track at 50-500 Hz: the one document of its source.
    /// ```
    /// use corrugation::growth::receptance::Band;
    /// use corrugation::growth::response::{ResponseRequest, response_report};
    /// use corrugation::growth::source::Source;
    /// use corrugation::physical::track::derive_track;
    /// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
    /// let s = Source::Track(Box::new(d));
    /// let r = ResponseRequest { speed_ratio: 1.0, fmin: 50.0, fmax: 500.0, points: 10, independent_modes: false };
    /// let band = Band { fmin_hz: 50.0, fmax_hz: 500.0 };
    /// assert_eq!(r.report(&s, None)?, response_report(&s, &r.frequencies(), &band, 1.0, false)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn report(
        &self,
        source: &Source,
        train: Option<&TrainDerivation>,
    ) -> Result<ResponseReport> {
        let freqs = self.frequencies();
        let band = Band {
            fmin_hz: self.fmin,
            fmax_hz: self.fmax,
        };
        match (source, train) {
            (Source::Track(d), Some(t)) => {
                train_response_report(d, t, &freqs, &band, self.speed_ratio)
            }
            (Source::Model(_), Some(_)) => {
                Err(super::source::refuse_train_on("train", "a modal model"))
            }
            (_, None) => response_report(
                source,
                &freqs,
                &band,
                self.speed_ratio,
                self.independent_modes,
            ),
        }
    }
}
