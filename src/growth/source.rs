//! The one seam between the growth analyses and the dynamics of a pass:
//! `growth` ([`super::report::report_growth`]), `sweep`
//! ([`super::report::report_sweep`]) and the linear limit at their peaks
//! are written once against [`PassModel`], and each kind of dynamics is one
//! implementation of it:
//!
//! * [`ModalPass`]: a modal model (modes, eq 8, whose search is seeded by
//!   its resonances) or a fitted one (rational sections, searched on the
//!   band the fit holds), with the options of the modal analysis;
//! * [`TrackPass`]: the pass transfer on receptances of a physical file with
//!   a `[track]` (searched on a stated band at the receptance's step), its
//!   receptance tabulated once for every distribution the analysis needs.
//!
//! A source file is parsed once into a [`Source`] (modal, fitted or track:
//! [`Source::kind`]); no front end inspects the TOML to choose a path. A new
//! kind of dynamics (a train of coupled wheels, a wheel moving over the
//! sleepers) is one more implementation of [`PassModel`], and the document
//! of every analysis keeps one schema whatever the source.

use serde::Serialize;

use super::fitted::{FittedModelReport, require_exact, search_band};
use super::limit::{LinearLimit, linear_limit_amplitude, linear_limit_on_track};
use super::receptance::{Band, BandGrowth, growth_rate_on};
use super::track_report::{TrackModelReport, TrainModelReport, tabulated, with_table_error};
use super::{GrowthOptions, GrowthResult, ModeCoupling, growth_rate};
use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::pass::ReceptanceTransfer;
use crate::pass::receptance::Tabulation;
use crate::physical::track::{
    NamedFiles, TrackDerivation, derive_track_with, has_track, named_files,
};
use crate::physical::{PhysicalParameters, derive_with};
use crate::plausible::Plausibility;
use crate::speed::SpeedDistribution;

/// The growth options of a front end: defaults, with the paper's
/// independent-mode form, eq (11)/(13), when `independent_modes`.
pub fn options_for(independent_modes: bool) -> GrowthOptions {
    GrowthOptions {
        coupling: if independent_modes {
            ModeCoupling::Independent
        } else {
            ModeCoupling::Exact
        },
        ..GrowthOptions::default()
    }
}

/// What a growth report records besides the model and the distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct GrowthRequest {
    /// Name of the distribution family as the user gave it (`normal`,
    /// `truncated-normal`, `empirical`, ...).
    pub dist_name: String,
    /// The factor every damping ratio was multiplied by (echoed).
    pub damping_scale: f64,
    /// The paper's independent-mode form, eq (11)/(13), instead of the
    /// exact multi-mode A of eq (8).
    pub independent_modes: bool,
    /// The model's mean speed before an observed log replaced it, m/s.
    pub model_mean_speed: Option<f64>,
    /// The number of observed speeds of an empirical distribution.
    pub speeds_count: Option<usize>,
}

impl GrowthRequest {
    /// A request for the distribution named `dist_name`, damping as the
    /// model has it, exact mode coupling, no observed log.
    pub fn named(dist_name: &str) -> Self {
        GrowthRequest {
            dist_name: dist_name.to_string(),
            damping_scale: 1.0,
            independent_modes: false,
            model_mean_speed: None,
            speeds_count: None,
        }
    }
}

/// The kind of dynamics a [`Source`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// A modal model in the mode form (eq 1-3).
    Modal,
    /// A fitted model: rational sections of D(s) on a band.
    Fitted,
    /// The pass transfer on the receptances of a track.
    Track,
}

impl SourceKind {
    /// `modal`, `fitted` or `track`.
    pub fn name(self) -> &'static str {
        match self {
            SourceKind::Modal => "modal",
            SourceKind::Fitted => "fitted",
            SourceKind::Track => "track",
        }
    }
}

/// The dynamics of a pass as a file gives them, parsed once: a modal or a
/// fitted model, or a track (a physical file with a `[track]`).
#[derive(Debug, Clone)]
pub enum Source {
    /// A modal model (the mode form) or a fitted one (sections).
    Model(ModalModel),
    /// A track's pass transfer on receptances, with what it was derived from.
    Track(Box<TrackDerivation>),
}

impl Source {
    /// Modal, fitted or track.
    ///
    /// # Example
    /// ```
    /// use corrugation::growth::source::{Source, SourceKind};
    /// let s = Source::Model(corrugation::physical::table1_model());
    /// assert_eq!(s.kind(), SourceKind::Modal);
    /// ```
    pub fn kind(&self) -> SourceKind {
        match self {
            Source::Model(m) if m.is_fitted() => SourceKind::Fitted,
            Source::Model(_) => SourceKind::Modal,
            Source::Track(_) => SourceKind::Track,
        }
    }

    /// The files a physical file names (relative to its folder), for the
    /// caller to read and pass to [`Source::from_physical`]: a track's
    /// measured receptance and a measured wheel; none for a file with
    /// `[rail]` layers.
    pub fn files_named(text: &str) -> Result<NamedFiles> {
        if !has_track(text) {
            return Ok(NamedFiles::default());
        }
        named_files(text)
    }

    /// A physical file parsed once: with a `[track]` table, the pass
    /// transfer on the track's receptances (the CSVs it names given as
    /// `track_csv` and `wheel_csv`, see [`Source::files_named`]); with
    /// `[rail]` layers, its derived modal model (Table 1's chain, eq 4-6).
    /// Values outside their plausible ranges are refused or kept with a
    /// warning in `p` (the derived model's own checks are strict where `p`
    /// is, their warnings not repeated).
    ///
    /// # Example
    /// ```
    /// use corrugation::growth::source::{Source, SourceKind};
    /// use corrugation::plausible::Plausibility;
    /// let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml"));
    /// let s = Source::from_physical(text, None, None, &mut Plausibility::strict())?;
    /// assert_eq!(s.kind(), SourceKind::Track);
    /// let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/table1-physical.toml"));
    /// let s = Source::from_physical(text, None, None, &mut Plausibility::strict())?;
    /// assert_eq!(s.kind(), SourceKind::Modal);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn from_physical(
        text: &str,
        track_csv: Option<&str>,
        wheel_csv: Option<&str>,
        p: &mut Plausibility,
    ) -> Result<Source> {
        if has_track(text) {
            let d = derive_track_with(text, track_csv, wheel_csv, p)?;
            return Ok(Source::Track(Box::new(d)));
        }
        let params = PhysicalParameters::from_toml_str_with(text, p)?;
        let d = derive_with(&params, &mut Plausibility::new(p.allows()))?;
        Ok(Source::Model(d.model))
    }

    /// The mean speed V of the source, m/s.
    pub fn mean_speed(&self) -> f64 {
        match self {
            Source::Model(m) => m.mean_speed,
            Source::Track(d) => d.transfer.mean_speed(),
        }
    }
}

/// The peak of ln g(w) = E[ln|A(i w; x)|] under one distribution (eq 33-34),
/// whichever search found it: the fields every document reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// G_r = expm1(ln g) per model pass.
    pub growth_rate: f64,
    /// ln g at the peak, Np per model pass.
    pub log_gain_peak: f64,
    /// Angular frequency of the peak at mean speed, rad/s.
    pub peak_angular_frequency: f64,
    /// Frequency of the peak at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Wavelength V / f, m.
    pub peak_wavelength_m: f64,
    /// The error estimate the search gives (of G_r for a modal search, of
    /// ln g on a band).
    pub error_estimate: f64,
    /// G_r per real pass, expm1(ln g / F).
    pub growth_rate_per_real_pass: f64,
    /// True where the largest value lies at an end of the search (no
    /// interior peak).
    pub peak_at_search_edge: bool,
    /// On a band search: `Some("fmin")`/`Some("fmax")` for the end where the
    /// largest value lies, `None` inside; `None` of a modal search (which
    /// says only [`Peak::peak_at_search_edge`]).
    pub band_edge: Option<Option<&'static str>>,
    /// Points of the search grid, on a band search.
    pub search_points: Option<usize>,
}

impl Peak {
    fn of_modal(g: GrowthResult) -> Self {
        Peak {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_angular_frequency: g.peak_angular_frequency,
            peak_frequency_hz: g.peak_frequency_hz,
            peak_wavelength_m: g.peak_wavelength_m,
            error_estimate: g.error_estimate,
            growth_rate_per_real_pass: g.growth_rate_per_real_pass,
            peak_at_search_edge: g.peak_at_search_edge,
            band_edge: None,
            search_points: None,
        }
    }

    pub(crate) fn of_band(g: BandGrowth, wear_acceleration: f64) -> Self {
        Peak {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_angular_frequency: std::f64::consts::TAU * g.peak_frequency_hz,
            peak_frequency_hz: g.peak_frequency_hz,
            peak_wavelength_m: g.peak_wavelength_m,
            error_estimate: g.error_estimate,
            growth_rate_per_real_pass: (g.log_gain_peak / wear_acceleration).exp_m1(),
            peak_at_search_edge: g.peak_at_edge.is_some(),
            band_edge: Some(g.peak_at_edge),
            search_points: Some(g.search_points),
        }
    }
}

/// What an analysis used, as the `model` of its document: a fitted model's
/// form and band, or a track's summary (absent for the mode form).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModelReport {
    /// A fitted model (keys of [`FittedModelReport`]).
    Fitted(FittedModelReport),
    /// A track (keys of [`TrackModelReport`]).
    Track(Box<TrackModelReport>),
    /// A train on a track (keys of [`TrainModelReport`]).
    Train(Box<TrainModelReport>),
}

/// What every growth analysis needs of the dynamics of a pass: one
/// implementation per kind of dynamics (module documentation).
pub trait PassModel: Sync {
    /// The mean speed V, m/s.
    fn mean_speed(&self) -> f64;
    /// Real passes per model pass, F.
    fn wear_acceleration(&self) -> f64;
    /// Refuses, before any work, a distribution this dynamics cannot be
    /// searched under (a fitted model's band too narrow for its speeds).
    fn check(&self, dist: &SpeedDistribution) -> Result<()>;
    /// The peak of ln g under `dist` (eq 33-34), by the search this
    /// dynamics' features seed.
    fn peak(&self, dist: &SpeedDistribution) -> Result<Peak>;
    /// The peak at constant speed (the baseline of the grind-interval
    /// factor), when `peak` under a distribution is already known for it.
    fn constant_peak(&self) -> Result<Peak> {
        self.peak(&SpeedDistribution::Constant)
    }
    /// Where the linear model ends under `dist` at angular frequency
    /// `omega` (rad/s at mean speed): the amplitude at which the contact
    /// force of the peak's wave touches zero (docs/model.md, "The linear
    /// limit").
    fn linear_limit(&self, dist: &SpeedDistribution, omega: f64) -> Result<LinearLimit>;
    /// The `model` of the document for an analysis whose widest
    /// distribution is `widest`.
    fn model_report(&self, widest: &SpeedDistribution) -> Result<Option<ModelReport>>;
    /// The factor every damping ratio was multiplied by and whether the
    /// independent-mode form is used (echoed by the documents).
    fn modal_options(&self) -> (f64, bool) {
        (1.0, false)
    }
    /// The wheels N one pass stands for (a train's; 1 for one wheel): the
    /// growth per wheel is expm1(ln(1 + G_r) / N).
    fn wheels(&self) -> usize {
        1
    }
}

/// A modal or fitted model with the options of its analysis.
#[derive(Debug, Clone)]
pub struct ModalPass<'a> {
    model: &'a ModalModel,
    opts: GrowthOptions,
    damping_scale: f64,
    reported_fit_band: Option<[f64; 2]>,
}

impl<'a> ModalPass<'a> {
    /// `model` (damping already scaled by `request.damping_scale`, echoed)
    /// analysed with the mode coupling `request` names; a fitted model
    /// refuses a damping scale and the independent-mode form
    /// ([`require_exact`]).
    pub fn new(model: &'a ModalModel, request: &GrowthRequest) -> Result<Self> {
        require_exact(model, request.damping_scale, request.independent_modes)?;
        Ok(ModalPass {
            model,
            opts: options_for(request.independent_modes),
            damping_scale: request.damping_scale,
            reported_fit_band: None,
        })
    }

    /// `model` analysed with `opts` as given (no damping scale to echo).
    pub fn with_options(model: &'a ModalModel, opts: &GrowthOptions) -> Self {
        ModalPass {
            model,
            opts: *opts,
            damping_scale: 1.0,
            reported_fit_band: None,
        }
    }

    /// The same analysis, its document naming `fit_band_hz` as the band the
    /// model was fitted on (where `model` is a fitted model whose band was
    /// narrowed to a requested search band).
    pub fn reporting_fit_band(mut self, fit_band_hz: [f64; 2]) -> Self {
        self.reported_fit_band = Some(fit_band_hz);
        self
    }

    /// The options of the analysis.
    pub fn options(&self) -> &GrowthOptions {
        &self.opts
    }
}

impl PassModel for ModalPass<'_> {
    fn mean_speed(&self) -> f64 {
        self.model.mean_speed
    }
    fn wear_acceleration(&self) -> f64 {
        self.model.wear_acceleration
    }
    fn check(&self, dist: &SpeedDistribution) -> Result<()> {
        search_band(self.model, dist).map(|_| ())
    }
    fn peak(&self, dist: &SpeedDistribution) -> Result<Peak> {
        growth_rate(self.model, dist, &self.opts).map(Peak::of_modal)
    }
    fn linear_limit(&self, dist: &SpeedDistribution, omega: f64) -> Result<LinearLimit> {
        linear_limit_amplitude(self.model, dist, omega)
    }
    fn model_report(&self, widest: &SpeedDistribution) -> Result<Option<ModelReport>> {
        let Some(band) = search_band(self.model, widest)? else {
            return Ok(None);
        };
        Ok(FittedModelReport::of(self.model, &band).map(|mut r| {
            if let Some(b) = self.reported_fit_band {
                r.fit_band_hz = b;
            }
            ModelReport::Fitted(r)
        }))
    }
    fn modal_options(&self) -> (f64, bool) {
        (
            self.damping_scale,
            self.opts.coupling == super::ModeCoupling::Independent,
        )
    }
}

/// Refuses the modal options of `request` (a damping scale, the
/// independent-mode form) on dynamics without modes: a track's damping is
/// its loss factors.
pub fn require_track_options(request: &GrowthRequest) -> Result<()> {
    if request.damping_scale != 1.0 || request.independent_modes {
        return Err(Error::invalid(
            "damping_scale, independent_modes",
            format!("{}, {}", request.damping_scale, request.independent_modes),
            "apply to modal models; a track's damping is its loss factors",
        ));
    }
    Ok(())
}

/// The refusal of a train (`what`: the flag or key that names it, `--train`)
/// on a model without the rail's transfer receptance: `given` names the
/// model (a modal model, a physical file with `[rail]` layers). One message
/// for every front end (`growth --train`, `site --train`, a site TOML's
/// `train`).
pub fn refuse_train_on(what: &str, given: &str) -> Error {
    Error::refused(format!(
        "{what} needs the rail's transfer receptance between the wheels: give --physical FILE \
         with a [track] table (a continuous or discrete track); {given} has none (its lumped \
         modes or [rail] layers act at one point: they have no transfer receptance)"
    ))
}

/// A track's pass transfer on receptances searched over a band, its rail
/// receptance tabulated once for the widest distribution of the analysis.
#[derive(Debug, Clone)]
pub struct TrackPass<'a> {
    derivation: &'a TrackDerivation,
    transfer: ReceptanceTransfer,
    table: Option<Tabulation>,
    band: Band,
}

impl<'a> TrackPass<'a> {
    /// The track of `d` searched over `band` (mean-speed Hz) under
    /// distributions no wider than `widest` (which sets the table); the
    /// modal options of `request` must be the defaults (a track's damping
    /// is its loss factors).
    pub fn new(
        d: &'a TrackDerivation,
        band: &Band,
        widest: &SpeedDistribution,
        request: &GrowthRequest,
    ) -> Result<Self> {
        require_track_options(request)?;
        let (transfer, table) = tabulated(&d.transfer, band, widest)?;
        Ok(TrackPass {
            derivation: d,
            transfer,
            table,
            band: *band,
        })
    }

    /// The tabulated transfer the analysis evaluates.
    pub fn transfer(&self) -> &ReceptanceTransfer {
        &self.transfer
    }
}

impl PassModel for TrackPass<'_> {
    fn mean_speed(&self) -> f64 {
        self.transfer.mean_speed()
    }
    fn wear_acceleration(&self) -> f64 {
        self.derivation.wear_acceleration
    }
    fn check(&self, dist: &SpeedDistribution) -> Result<()> {
        dist.validate()
    }
    fn peak(&self, dist: &SpeedDistribution) -> Result<Peak> {
        let tf = &self.transfer;
        let g = growth_rate_on(tf, tf.mean_speed(), dist, &self.band, tf.grid_step())?;
        let g = with_table_error(tf, self.table.as_ref(), dist, g)?;
        Ok(Peak::of_band(g, self.wear_acceleration()))
    }
    fn linear_limit(&self, dist: &SpeedDistribution, omega: f64) -> Result<LinearLimit> {
        let tf = &self.transfer;
        linear_limit_on_track(
            tf,
            self.derivation.contact.load,
            dist,
            omega,
            tf.grid_step(),
        )
    }
    fn model_report(&self, _widest: &SpeedDistribution) -> Result<Option<ModelReport>> {
        Ok(Some(ModelReport::Track(Box::new(TrackModelReport::of(
            self.derivation,
            &self.transfer,
            self.table.as_ref(),
            &self.band,
        )))))
    }
}

/// A physical file parsed once, everything it derives kept: a track, or the
/// whole derivation of the modal model of `[rail]` layers (the lumped modes,
/// the wear chain). [`PhysicalSource::into_source`] is
/// [`Source::from_physical`]; a front end that reports more than the
/// dynamics (`model --physical`'s derivation, a site's contact length)
/// reads it here.
#[derive(Debug, Clone)]
pub enum PhysicalSource {
    /// A file with a `[track]` table.
    Track(Box<TrackDerivation>),
    /// A file with `[rail]` layers, derived (Table 1's chain, eq 4-6).
    Layers(Box<crate::physical::Derivation>),
}

impl PhysicalSource {
    /// The file `text` parsed as [`Source::from_physical`] parses it (the
    /// CSVs a track names given as `track_csv` and `wheel_csv`; values
    /// outside their plausible ranges refused or kept with a warning in
    /// `p`).
    ///
    /// # Example
    /// Table 1's physical file derives the paper's contact, semi-axis
    /// along the rail 6.24 mm.
    /// ```
    /// use corrugation::growth::source::{PhysicalSource, SourceKind};
    /// use corrugation::plausible::Plausibility;
    /// let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/table1-physical.toml"));
    /// let s = PhysicalSource::parse(text, None, None, &mut Plausibility::strict())?;
    /// assert_eq!(s.kind(), SourceKind::Modal);
    /// assert!((s.contact().semi_axis_rolling / 6.24e-3 - 1.0).abs() < 1e-2);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn parse(
        text: &str,
        track_csv: Option<&str>,
        wheel_csv: Option<&str>,
        p: &mut Plausibility,
    ) -> Result<Self> {
        if has_track(text) {
            let d = derive_track_with(text, track_csv, wheel_csv, p)?;
            return Ok(PhysicalSource::Track(Box::new(d)));
        }
        let params = PhysicalParameters::from_toml_str_with(text, p)?;
        let d = derive_with(&params, &mut Plausibility::new(p.allows()))?;
        Ok(PhysicalSource::Layers(Box::new(d)))
    }

    /// Track or modal.
    pub fn kind(&self) -> SourceKind {
        match self {
            PhysicalSource::Track(_) => SourceKind::Track,
            PhysicalSource::Layers(_) => SourceKind::Modal,
        }
    }

    /// The nominal Hertz contact at P0 of the file's wheel on its rail.
    pub fn contact(&self) -> crate::physical::HertzContact {
        match self {
            PhysicalSource::Track(d) => d.contact,
            PhysicalSource::Layers(d) => d.contact,
        }
    }

    /// The dynamics alone: what [`Source::from_physical`] gives.
    pub fn into_source(self) -> Source {
        match self {
            PhysicalSource::Track(d) => Source::Track(d),
            PhysicalSource::Layers(d) => Source::Model(d.model),
        }
    }
}

impl SourceKind {
    /// The kind of dynamics a physical file holds, from its tables alone
    /// (a `[track]` table: a track; `[rail]` layers: a modal model), for a
    /// front end that refuses a kind before it derives anything (the Hertz
    /// pass of `simulate` needs the layers themselves). [`Source::kind`] of
    /// [`Source::from_physical`] on the same text, without the derivation.
    ///
    /// # Example
    /// ```
    /// use corrugation::growth::source::SourceKind;
    /// let track = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml"));
    /// assert_eq!(SourceKind::of_physical(track), SourceKind::Track);
    /// let layers = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/table1-physical.toml"));
    /// assert_eq!(SourceKind::of_physical(layers), SourceKind::Modal);
    /// ```
    pub fn of_physical(text: &str) -> SourceKind {
        if has_track(text) {
            SourceKind::Track
        } else {
            SourceKind::Modal
        }
    }
}
