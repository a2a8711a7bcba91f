//! The policy of any source: one path from a parsed [`Source`] to its
//! document for every front end (`optimize --model FILE`, `optimize
//! --physical FILE [--train T]`). [`PolicyRequest::new`] checks the policy
//! flags once and keeps the band the source needs (both ends or neither on
//! a modal or fitted model, either alone on a track); [`PolicyRequest::run`]
//! chooses the analysis:
//!
//! * a modal or fitted model: the minimax LP on its modes or sections
//!   with the conventional distributions compared
//!   ([`super::assess_with_progress`]), its work estimated beforehand
//!   ([`PolicyRequest::estimate`]) and its plot ([`PolicyDocument::plot_figures`]);
//! * a track, alone or under a train: the band document of the one
//!   cutting-plane loop on the pass transfer on receptances
//!   ([`super::on_track::policy_on_track`]).
//!
//! Refusals are [`PassError`]s saying which input they are about: the
//! flags [`PassInput::Request`] (naming `min_ratio`, `fmin`, ...), a
//! train [`PassInput::Train`], the analysis on a track
//! [`PassInput::Source`], that of a modal or fitted model as a whole
//! [`PassInput::Analysis`].

use serde::Serialize;

use super::assess::{Assessment, PolicyFlags, Progress, band_from, settings_from};
use super::estimate::{WorkEstimate, estimate_work};
use super::on_track::policy_on_track;
use super::track::TrackPolicyReport;
use super::{OptimizeSettings, PolicyLimits};
use crate::figures::Figure;
use crate::growth::build::{PassError, PassInput};
use crate::growth::source::{Source, SourceKind, refuse_train_on};
use crate::train::Train;

/// A policy request on a source, its flags checked ([`PolicyRequest::new`]).
#[derive(Debug, Clone)]
pub struct PolicyRequest {
    source: Source,
    limits: PolicyLimits,
    settings: OptimizeSettings,
    /// A track's searched band as given (either end may be missing; the
    /// library chooses the other); `None, None` on a model, whose band is
    /// in `settings`.
    band: (Option<f64>, Option<f64>),
}

/// The document of a policy: a modal or fitted model's assessment, or a
/// track's band document. It serialises as the JSON of `optimize`
/// (docs/formats.md): [`Assessment::to_value`], or the
/// [`TrackPolicyReport`] as it is.
#[derive(Debug, Clone, PartialEq)]
pub enum PolicyDocument {
    /// The optimum of a modal or fitted model with its comparisons.
    Modal(Box<Assessment>),
    /// The policy on a track's pass transfer (alone or under a train).
    Track(Box<TrackPolicyReport>),
}

impl PolicyDocument {
    /// The JSON document (an error only if serde_json refuses a value;
    /// never replaced by an empty document).
    pub fn to_value(&self) -> serde_json::Result<serde_json::Value> {
        match self {
            PolicyDocument::Modal(a) => Ok(a.to_value()),
            PolicyDocument::Track(r) => serde_json::to_value(r),
        }
    }

    /// The figures of the policy's plot ([`Assessment::plot_figures`]: the
    /// policy and its growth spectrum, left to right); `None` on a track,
    /// whose document has no spectrum of modes to draw.
    pub fn plot_figures(&self) -> Option<Vec<Figure>> {
        match self {
            PolicyDocument::Modal(a) => Some(a.plot_figures()),
            PolicyDocument::Track(_) => None,
        }
    }
}

impl Serialize for PolicyDocument {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PolicyDocument::Modal(a) => a.to_value().serialize(s),
            PolicyDocument::Track(r) => r.serialize(s),
        }
    }
}

impl PolicyRequest {
    /// The request of `flags` on `source`: the limits and settings checked
    /// ([`settings_from`]); the search band `flags.fmin`/`flags.fmax` both
    /// or neither on a modal or fitted model ([`band_from`]), either alone
    /// on a track (the other end chosen with the analysis). Errors are
    /// [`PassInput::Request`], naming the fields of [`PolicyFlags`].
    ///
    /// # Example
    /// The example model between ratios 0.97 and 1.03 on 250-350 Hz (41
    /// atoms): the request's document is [`super::assess`]'s, and a
    /// one-ended band is refused on a model, naming the field.
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::growth::build::PassInput;
    /// use corrugation::growth::source::Source;
    /// use corrugation::optimize::request::PolicyRequest;
    /// use corrugation::optimize::{PolicyFlags, assess, settings_from};
    /// let model = ModalModel::example(2e-7);
    /// let flags = PolicyFlags {
    ///     atoms: Some(41),
    ///     fmin: Some(250.0),
    ///     fmax: Some(350.0),
    ///     ..PolicyFlags::within(0.97, 1.03)
    /// };
    /// let request = PolicyRequest::new(Source::Model(model.clone()), &flags)?;
    /// let doc = request.run(None, &mut |_| {})?;
    /// let (limits, settings) = settings_from(&flags)?;
    /// assert_eq!(doc.to_value()?, assess(&model, &limits, &settings)?.to_value());
    /// let one_end = PolicyFlags { fmax: None, ..flags };
    /// let e = PolicyRequest::new(Source::Model(model), &one_end).unwrap_err();
    /// let corrugation::growth::build::PassError::At { input, error } = e else { panic!() };
    /// assert_eq!(input, PassInput::Request);
    /// assert_eq!(error.fields()[0].as_str(), "fmin");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(source: Source, flags: &PolicyFlags) -> Result<Self, PassError> {
        let request = PassError::at(PassInput::Request);
        let mut flags = *flags;
        let band = (flags.fmin.take(), flags.fmax.take());
        let (limits, mut settings) = settings_from(&flags).map_err(request)?;
        let band = match source {
            Source::Model(_) => {
                settings.band_hz = band_from(band.0, band.1).map_err(request)?;
                (None, None)
            }
            Source::Track(_) => band,
        };
        Ok(PolicyRequest {
            source,
            limits,
            settings,
            band,
        })
    }

    /// Modal, fitted or track.
    pub fn kind(&self) -> SourceKind {
        self.source.kind()
    }

    /// Whether the document has a plot ([`PolicyDocument::plot_figures`]):
    /// a modal or fitted model's, not a track's.
    pub fn plots(&self) -> bool {
        matches!(self.source, Source::Model(_))
    }

    /// The work of a modal or fitted model's optimisation
    /// ([`estimate_work`]: atoms, models, LP rows, verification points);
    /// `None` on a track, whose loop is not estimated. Errors are
    /// [`PassInput::Analysis`].
    pub fn estimate(&self) -> Result<Option<WorkEstimate>, PassError> {
        match &self.source {
            Source::Model(m) => estimate_work(m, &self.limits, &self.settings)
                .map(Some)
                .map_err(PassError::at(PassInput::Analysis)),
            Source::Track(_) => Ok(None),
        }
    }

    /// The document of the request, alone or under `train` (a track only):
    /// a modal or fitted model's [`super::assess_with_progress`], a track's
    /// [`policy_on_track`] (its LP solves told to `progress` as
    /// [`Progress::LpSolve`]). A train on a model is refused
    /// ([`PassInput::Train`]).
    pub fn run(
        &self,
        train: Option<&Train>,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<PolicyDocument, PassError> {
        match &self.source {
            Source::Model(m) => {
                if train.is_some() {
                    let e = refuse_train_on("train", "a modal model");
                    return Err(PassError::at(PassInput::Train)(e));
                }
                super::assess_with_progress(m, &self.limits, &self.settings, progress)
                    .map(|a| PolicyDocument::Modal(Box::new(a)))
                    .map_err(PassError::at(PassInput::Analysis))
            }
            Source::Track(d) => {
                let tell = &mut |iteration, relative_gap| {
                    progress(Progress::LpSolve {
                        iteration,
                        relative_gap,
                    })
                };
                let r = policy_on_track(d, train, &self.limits, &self.settings, self.band, tell)?;
                Ok(PolicyDocument::Track(Box::new(r)))
            }
        }
    }
}
