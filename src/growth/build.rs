//! One path from a parsed [`Source`] to its pass: every front end
//! (`growth`, `sweep`, Python's `growth`/`sweep` on a `Model` or a
//! `PhysicalModel`) states its request as [`PassOptions`] and a
//! distribution, and [`prepare`] chooses and prepares the implementation of
//! [`PassModel`] the source needs:
//!
//! * a modal or fitted model: every damping ratio times the damping scale
//!   (eq 8 with zeta_k -> k zeta_k), the model's mean speed replaced by an
//!   observed log's, a fitted model's band narrowed to a requested search
//!   band ([`narrowed_fitted`]) -> [`ModalPass`];
//! * a track: the mean speed of the transfer replaced by an observed log's,
//!   the search band [fmin, fmax] (mean-speed Hz; a measured receptance's
//!   band over the speed ratios by default) -> [`TrackPass`], or with a
//!   train, its wheels derived on that track -> [`TrainPass`].
//!
//! Every refusal is a [`PassError`] that says which input it is about
//! ([`PassInput`]); its [`Error`] names the request's fields by the
//! library's names (`damping_scale`, `independent_modes`, `fmin`, `fmax`),
//! which each front end writes as its own flag or keyword
//! ([`Error::render`]).

use crate::error::{Error, Field, Result};
use crate::message;
use crate::modal::{ModalModel, ModalModelParts};
use crate::physical::track::TrackDerivation;
use crate::physical::train::{TrainDerivation, derive_train};
use crate::speed::{Family, SpeedDistribution};
use crate::train::Train;

use super::SpreadMeasure;
use super::damping::{DampingScaleError, RequestModelError, scaled_for_request};
use super::fitted::search_band as fitted_search_band;
use super::receptance::{Band, speed_support};
use super::report::{GrowthReport, SweepReport, family_name, report_growth, report_sweep};
use super::request::{ChosenDistribution, DistName};
use super::source::{GrowthRequest, ModalPass, PassModel, Source, SourceKind, TrackPass};
use super::sweep::sweep_distributions;
use super::track_report::{search_band, support_of, train_search_band};
use super::train::TrainPass;

const DAMPING_SCALE: Field = Field::named("damping_scale");
const INDEPENDENT_MODES: Field = Field::named("independent_modes");
const FMIN: Field = Field::named("fmin");
const FMAX: Field = Field::named("fmax");

/// The input of a request a [`PassError`] is about, for a front end to name
/// it its way (the command line: the file's path, `--speeds-log`, the train
/// file; Python: `speeds`, `train`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassInput {
    /// The source itself (the model or the physical file): a fitted model
    /// that refuses the modal options, a fitted model's band, a track's
    /// receptance or an analysis refused on it.
    Source,
    /// The request's own fields (`damping_scale`, `independent_modes`,
    /// `fmin`, `fmax`), named in the error.
    Request,
    /// The requested distribution (a sweep: its spreads): an analysis of a
    /// modal or fitted model refused under it (a front end may name the
    /// spread, `std_max = 0.7`).
    Distribution,
    /// The observed speeds, whose mean replaces the source's mean speed.
    Observed,
    /// The train ([`PassOptions::train`]).
    Train,
    /// None of the inputs alone: the analysis of a modal or fitted model
    /// refused as a whole (a policy's limits infeasible on its atom grid, a
    /// speed precision too fine for its range,
    /// [`crate::optimize::request::PolicyRequest::run`]); a front end shows
    /// the library's text as it is.
    Analysis,
}

/// Why a request cannot be prepared or analysed ([`prepare`]).
#[derive(Debug, Clone, PartialEq)]
pub enum PassError {
    /// The damping scale is refused ([`DampingScaleError::message`] words
    /// it in the front end's name for it).
    DampingScale(DampingScaleError),
    /// A library error about `input`.
    At {
        /// The input the error is about.
        input: PassInput,
        /// The error, naming the fields by the library's names.
        error: Error,
    },
}

impl PassError {
    /// The error `error` about `input` (for `map_err`).
    pub fn at(input: PassInput) -> impl Fn(Error) -> PassError + Copy {
        move |error| PassError::At { input, error }
    }
}

impl std::fmt::Display for PassError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PassError::DampingScale(e) => f.write_str(&e.message("damping_scale", "model")),
            PassError::At { error, .. } => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for PassError {}

impl From<PassError> for Error {
    fn from(e: PassError) -> Self {
        match e {
            PassError::At { error, .. } => error,
            e @ PassError::DampingScale(_) => Error::refused(e.to_string()),
        }
    }
}

/// The options of a request besides its distribution, as a front end
/// gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct PassOptions {
    /// The factor every modal damping ratio is multiplied by (1: as the
    /// model has them); a fitted model and a track refuse another.
    pub damping_scale: f64,
    /// The paper's independent-mode form, eq (11)/(13), instead of the
    /// exact multi-mode A of eq (8); a fitted model and a track refuse it.
    pub independent_modes: bool,
    /// Lowest mean-speed frequency searched, Hz (a track; a fitted model's
    /// growth, inside the band its fit allows).
    pub fmin: Option<f64>,
    /// Highest mean-speed frequency searched, Hz (as `fmin`).
    pub fmax: Option<f64>,
    /// A train on the track: its wheels coupled through the rail's transfer
    /// receptance (a track only).
    pub train: Option<Train>,
}

impl Default for PassOptions {
    fn default() -> Self {
        PassOptions {
            damping_scale: 1.0,
            independent_modes: false,
            fmin: None,
            fmax: None,
            train: None,
        }
    }
}

/// The dynamics of a source with the modal options of its request applied
/// ([`prepare`]), waiting for the distribution.
#[derive(Debug, Clone)]
pub struct PassBuilder {
    source: Source,
    options: PassOptions,
}

/// The refusal of the modal options on a track (its damping is its loss
/// factors).
fn refuse_modal_options(options: &PassOptions) -> std::result::Result<(), PassError> {
    if options.damping_scale != 1.0 || options.independent_modes {
        return Err(PassError::At {
            input: PassInput::Request,
            error: Error::refused(message![
                DAMPING_SCALE,
                " and ",
                INDEPENDENT_MODES,
                " apply to modal models; a track's damping is its loss factors (edit them in \
                 the [track] table)"
            ]),
        });
    }
    Ok(())
}

/// The source of a request with its modal options checked and applied: a
/// modal model's damping ratios times `options.damping_scale`
/// ([`scaled_for_request`]: refused out of range, and a fitted model's
/// refusal of a scale or of the independent-mode form); a track's refusal
/// of both, and a train refused without a track.
///
/// # Example
/// Table 1 with its damping doubled under a 5 % normal spread, and the
/// example track under the same spread: one call each, one document.
/// ```
/// use corrugation::growth::build::{PassOptions, prepare};
/// use corrugation::growth::request::{ChosenDistribution, DistName};
/// use corrugation::growth::source::Source;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::SpeedDistribution;
/// let chosen = ChosenDistribution {
///     dist: SpeedDistribution::Normal { std: 0.05 },
///     observed_mean_speed: None,
///     speeds_count: None,
/// };
/// let modal = Source::Model(corrugation::physical::table1_model());
/// let options = PassOptions { damping_scale: 2.0, ..PassOptions::default() };
/// let p = prepare(modal, options)?.growth(DistName::Normal, &chosen)?;
/// let r = p.growth_report(&chosen.dist)?;
/// assert_eq!(r.damping_scale, 2.0);
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let track = Source::Track(Box::new(d));
/// let p = prepare(track, PassOptions::default())?.growth(DistName::Normal, &chosen)?;
/// assert!((p.growth_report(&chosen.dist)?.growth_rate / 8.8708e-8 - 1.0).abs() < 1e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn prepare(
    source: Source,
    options: PassOptions,
) -> std::result::Result<PassBuilder, PassError> {
    let source = match source {
        Source::Model(base) => {
            if options.train.is_some() {
                let e = super::source::refuse_train_on("train", "a modal model");
                return Err(PassError::at(PassInput::Train)(e));
            }
            let scaled =
                scaled_for_request(&base, options.damping_scale, options.independent_modes)
                    .map_err(|e| match e {
                        RequestModelError::Scale(e) => PassError::DampingScale(e),
                        RequestModelError::Fitted(e) => PassError::at(PassInput::Source)(e),
                    })?;
            Source::Model(scaled)
        }
        Source::Track(d) => {
            refuse_modal_options(&options)?;
            Source::Track(d)
        }
    };
    Ok(PassBuilder { source, options })
}

/// The prepared dynamics of a [`PreparedPass`].
#[derive(Debug, Clone)]
enum Dynamics {
    Modal {
        model: ModalModel,
        /// The band the model was fitted on, where its band was narrowed.
        reported_fit_band: Option<[f64; 2]>,
    },
    Track {
        track: Box<TrackDerivation>,
        band: Band,
    },
    Train {
        track: Box<TrackDerivation>,
        train: Box<TrainDerivation>,
        band: Band,
    },
}

impl PassBuilder {
    /// The mean speed V of the source, m/s (the reference of an observed
    /// log's mean).
    pub fn mean_speed(&self) -> f64 {
        self.source.mean_speed()
    }

    /// Modal, fitted or track.
    pub fn kind(&self) -> SourceKind {
        self.source.kind()
    }

    /// The pass of `growth` under `chosen` (named `dist`): an observed
    /// log's mean speed replaces the source's; a fitted model's band is
    /// narrowed to `fmin`/`fmax` where given ([`narrowed_fitted`]); a
    /// track's search band is chosen for the distribution.
    pub fn growth(
        self,
        dist: DistName,
        chosen: &ChosenDistribution,
    ) -> std::result::Result<PreparedPass, PassError> {
        let request = GrowthRequest {
            damping_scale: self.options.damping_scale,
            independent_modes: self.options.independent_modes,
            speeds_count: chosen.speeds_count,
            ..GrowthRequest::named(dist.name())
        };
        let dists = std::slice::from_ref(&chosen.dist);
        self.finish(request, dists, chosen.observed_mean_speed, true)
    }

    /// The pass of `sweep` of `family` at the spreads from 0 to
    /// `max_spread` of `measure` ([`super::report::sweep_values`]): a
    /// track's band and table for the widest, `max_spread` (the support of
    /// a symmetric distribution grows with its spread, so the widest holds
    /// every other's). Only the maximum is needed, so the work of a sweep
    /// can be estimated before its values are made. A band is not offered
    /// for a fitted model's sweep (its search band follows each spread).
    pub fn sweep(
        self,
        family: Family,
        measure: SpreadMeasure,
        max_spread: f64,
    ) -> std::result::Result<PreparedPass, PassError> {
        let request = GrowthRequest {
            damping_scale: self.options.damping_scale,
            independent_modes: self.options.independent_modes,
            ..GrowthRequest::named(family_name(family))
        };
        // A modal pass needs no table: each spread is checked by its
        // analysis; a track's table and band are for the widest.
        let dists = match self.source {
            Source::Model(_) => Vec::new(),
            Source::Track(_) => sweep_distributions(family, measure, &[max_spread])
                .map_err(PassError::at(PassInput::Distribution))?,
        };
        self.finish(request, &dists, None, false)
    }

    /// The prepared pass for the distributions `dists` (the widest last),
    /// the source's mean speed replaced by `observed_mean` where given.
    fn finish(
        self,
        mut request: GrowthRequest,
        dists: &[SpeedDistribution],
        observed_mean: Option<f64>,
        narrow: bool,
    ) -> std::result::Result<PreparedPass, PassError> {
        let widest = dists.last().cloned().unwrap_or(SpeedDistribution::Constant);
        if observed_mean.is_some() {
            request.model_mean_speed = Some(self.source.mean_speed());
        }
        let observed = PassError::at(PassInput::Observed);
        let PassOptions {
            fmin, fmax, train, ..
        } = self.options;
        let dynamics = match self.source {
            Source::Model(mut model) => {
                if let Some(mean) = observed_mean {
                    model = model.with_mean_speed(mean).map_err(observed)?;
                }
                modal_dynamics(model, &widest, (fmin, fmax), narrow)?
            }
            Source::Track(mut track) => {
                if let Some(mean) = observed_mean {
                    track.transfer = track
                        .transfer
                        .clone()
                        .with_mean_speed(mean)
                        .map_err(observed)?;
                }
                track_dynamics(track, train, support_of(dists), (fmin, fmax))?
            }
        };
        Ok(PreparedPass {
            dynamics,
            request,
            widest,
        })
    }
}

/// A modal or fitted `model`'s dynamics under `widest`: a fitted model's
/// band narrowed to `fmin`/`fmax` where `narrow` allows them (refused
/// elsewhere).
fn modal_dynamics(
    model: ModalModel,
    widest: &SpeedDistribution,
    (fmin, fmax): (Option<f64>, Option<f64>),
    narrow: bool,
) -> std::result::Result<Dynamics, PassError> {
    if fmin.is_none() && fmax.is_none() {
        return Ok(Dynamics::Modal {
            model,
            reported_fit_band: None,
        });
    }
    if !(narrow && model.is_fitted()) {
        return Err(PassError::at(PassInput::Request)(Error::refused(message![
            FMIN,
            " and ",
            FMAX,
            " apply to a track, or to the growth of a fitted model (inside its band); a modal \
             model's search is seeded by its modes"
        ])));
    }
    let narrowed =
        narrowed_fitted(&model, widest, fmin, fmax).map_err(PassError::at(PassInput::Source))?;
    Ok(Dynamics::Modal {
        model: narrowed,
        reported_fit_band: model.fit_band_hz(),
    })
}

/// A track's dynamics, alone or under `train`, searched on the band of
/// `fmin`/`fmax` for the speed ratios `support`.
fn track_dynamics(
    track: Box<TrackDerivation>,
    train: Option<Train>,
    support: (f64, f64),
    (fmin, fmax): (Option<f64>, Option<f64>),
) -> std::result::Result<Dynamics, PassError> {
    let request = PassError::at(PassInput::Request);
    let Some(train) = train else {
        let band = search_band(&track, fmin, fmax, support).map_err(request)?;
        return Ok(Dynamics::Track { track, band });
    };
    let train = derive_train(&track, &train).map_err(PassError::at(PassInput::Train))?;
    let band = train_search_band(&train, fmin, fmax, support).map_err(request)?;
    Ok(Dynamics::Train {
        track,
        train: Box::new(train),
        band,
    })
}

/// A source prepared for its analyses ([`PassBuilder::growth`],
/// [`PassBuilder::sweep`]): the dynamics of its pass and the request its
/// documents echo.
#[derive(Debug, Clone)]
pub struct PreparedPass {
    dynamics: Dynamics,
    request: GrowthRequest,
    widest: SpeedDistribution,
}

impl PreparedPass {
    /// What the documents record besides the model and the distribution.
    pub fn request(&self) -> &GrowthRequest {
        &self.request
    }

    /// Modal, fitted or track (a train is on a track).
    pub fn kind(&self) -> SourceKind {
        match &self.dynamics {
            Dynamics::Modal { model, .. } if model.is_fitted() => SourceKind::Fitted,
            Dynamics::Modal { .. } => SourceKind::Modal,
            Dynamics::Track { .. } | Dynamics::Train { .. } => SourceKind::Track,
        }
    }

    /// The modal or fitted model analysed (damping scaled, mean speed and
    /// band as prepared); `None` on a track.
    pub fn model(&self) -> Option<&ModalModel> {
        match &self.dynamics {
            Dynamics::Modal { model, .. } => Some(model),
            _ => None,
        }
    }

    /// The train and its searched band; `None` without a train.
    pub fn train(&self) -> Option<(&TrainDerivation, &Band)> {
        match &self.dynamics {
            Dynamics::Train { train, band, .. } => Some((train, band)),
            _ => None,
        }
    }

    /// The pass: [`ModalPass`], [`TrackPass`] or [`TrainPass`], a track's
    /// receptance tabulated for the widest distribution of the request.
    pub fn pass(&self) -> std::result::Result<Box<dyn PassModel + '_>, PassError> {
        let source = PassError::at(PassInput::Source);
        let r = &self.request;
        Ok(match &self.dynamics {
            Dynamics::Modal {
                model,
                reported_fit_band,
            } => {
                let mut pass = ModalPass::new(model, r).map_err(source)?;
                if let Some(band) = *reported_fit_band {
                    pass = pass.reporting_fit_band(band);
                }
                Box::new(pass)
            }
            Dynamics::Track { track, band } => {
                Box::new(TrackPass::new(track, band, &self.widest, r).map_err(source)?)
            }
            Dynamics::Train { track, train, band } => {
                Box::new(TrainPass::new(track, train, band, &self.widest, r).map_err(source)?)
            }
        })
    }

    /// The input an analysis's refusal is about: the distribution on a
    /// modal or fitted model, the source (its receptance) on a track.
    fn analysis(&self) -> impl Fn(Error) -> PassError {
        PassError::at(match self.kind() {
            SourceKind::Track => PassInput::Source,
            _ => PassInput::Distribution,
        })
    }

    /// [`report_growth`] of `pass` (this request's, [`PreparedPass::pass`])
    /// under `dist`.
    pub fn report_growth(
        &self,
        pass: &dyn PassModel,
        dist: &SpeedDistribution,
    ) -> std::result::Result<GrowthReport, PassError> {
        report_growth(pass, dist, &self.request).map_err(self.analysis())
    }

    /// The pass and its growth document under `dist`.
    pub fn growth_report(
        &self,
        dist: &SpeedDistribution,
    ) -> std::result::Result<GrowthReport, PassError> {
        self.report_growth(self.pass()?.as_ref(), dist)
    }

    /// [`report_sweep`] of `pass` (this request's, [`PreparedPass::pass`]).
    pub fn report_sweep(
        &self,
        pass: &dyn PassModel,
        family: Family,
        measure: SpreadMeasure,
        values: &[f64],
    ) -> std::result::Result<SweepReport, PassError> {
        report_sweep(pass, family, measure, values).map_err(self.analysis())
    }
}

/// The fitted `model` searched on the mean-speed band [fmin, fmax] (each
/// defaulting to the end of the band the fit allows under `dist`,
/// [`super::fitted::search_band`]), which must lie inside that band: the
/// model with its fit band narrowed to [fmin x_lo, fmax x_hi] (x_lo, x_hi
/// the speed ratios of the quadrature), inside the band it was fitted on,
/// so that its search band is [fmin, fmax] exactly. Refused, naming the
/// band that works (fields `fmin`, `fmax`), outside it.
///
/// # Example
/// A section-form model fitted on 20-3000 Hz, searched on 100-1500 Hz
/// under a uniform spread of -+10 %: fit band 90-1650 Hz.
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::build::narrowed_fitted;
/// use corrugation::growth::fitted::search_band;
/// use corrugation::speed::SpeedDistribution;
/// let m = ModalModel::example_section_form(1e-5);
/// let dist = SpeedDistribution::Uniform { lower: 0.9, upper: 1.1 };
/// let n = narrowed_fitted(&m, &dist, Some(100.0), Some(1500.0))?;
/// let [lo, hi] = n.fit_band_hz().unwrap();
/// assert!((lo - 90.0).abs() < 1e-9 && (hi - 1650.0).abs() < 1e-9);
/// let b = search_band(&n, &dist)?.unwrap();
/// assert!((b.fmin_hz - 100.0).abs() < 1e-9 && (b.fmax_hz - 1500.0).abs() < 1e-9);
/// let e = narrowed_fitted(&m, &dist, Some(1.0), None).unwrap_err();
/// assert_eq!(e.fields()[0], "fmin");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn narrowed_fitted(
    model: &ModalModel,
    dist: &SpeedDistribution,
    fmin: Option<f64>,
    fmax: Option<f64>,
) -> Result<ModalModel> {
    let allowed = fitted_search_band(model, dist)?.ok_or_else(|| {
        Error::refused(message![
            FMIN,
            " and ",
            FMAX,
            " narrow a fitted model's band: this model has modes"
        ])
    })?;
    let (lo, hi) = (
        fmin.unwrap_or(allowed.fmin_hz),
        fmax.unwrap_or(allowed.fmax_hz),
    );
    for (field, v) in [(FMIN, lo), (FMAX, hi)] {
        if !(v.is_finite() && v >= allowed.fmin_hz && v <= allowed.fmax_hz) {
            return Err(Error::refused(message![
                field,
                format!(
                    " = {v:?}: a fitted model holds on fit_band_hz = {:?} Hz only; under this \
                     speed distribution its search band (mean-speed frequencies) is [{}, {}] Hz: \
                     give ",
                    model.fit_band_hz().unwrap_or_default(),
                    allowed.fmin_hz,
                    allowed.fmax_hz
                ),
                FMIN,
                " and ",
                FMAX,
                " inside it"
            ]));
        }
    }
    if lo >= hi {
        return Err(Error::refused(message![
            FMIN,
            format!(" = {lo:?} and "),
            FMAX,
            format!(" = {hi:?}: "),
            FMIN,
            " must be below ",
            FMAX
        ]));
    }
    let (x_lo, x_hi) = speed_support(dist);
    let [f_lo, f_hi] = model.fit_band_hz().unwrap_or_default();
    ModalModel::from_parts(ModalModelParts {
        fit_band_hz: Some([(lo * x_lo).max(f_lo), (hi * x_hi).min(f_hi)]),
        ..model.clone().into_parts()
    })
}
