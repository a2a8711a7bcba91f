//! The pass model of a simulation read from its files: the modal model of
//! a linear run ([`modal_model`]: a modal or fitted model, a physical
//! file's lumped modes, or a track's D(s) fitted as `model --physical`
//! fits it), its contact filter overridden ([`with_filter`]); the Hertz
//! pass of a physical file ([`HertzSource`]); and the wheels rolling over a
//! track's supports ([`MovingSource::read`], its model sized for the band
//! of the run, [`MovingSource::checked_model`]). Each piece of sized work
//! is checked against the front end's budget ([`WorkBudget`]) before it
//! runs, and each file's plausibility warnings are the front end's
//! ([`Warnings`]). The refusals that the front end words in its own terms
//! (a flag asked of a file that cannot take it) are typed
//! ([`MovingRefusal`], [`HertzSource::filter`]).
//!
//! # Example
//!
//! ```
//! use std::path::Path;
//! use corrugation::plausible::Plausibility;
//! use corrugation_io::checks::{Warnings, WorkBudget};
//! use corrugation_io::pass_source::{PassFile, modal_model};
//!
//! /// Strict, keeping no warning, with room for any work.
//! struct Strict;
//! impl Warnings for Strict {
//!     fn allows(&self) -> bool {
//!         false
//!     }
//!     fn keep(&self, _: &Path, _: &Plausibility) {}
//! }
//! impl WorkBudget for Strict {
//!     fn check_work(&self, _: &str, _: f64, _: f64) -> anyhow::Result<()> {
//!         Ok(())
//!     }
//! }
//! let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
//! let lumped = dir.join("table1-physical.toml");
//! let m = modal_model(PassFile::Physical(&lumped), &Strict, &Strict).unwrap();
//! // The lumped modes of Table 1, as `corrugation model --physical` derives them.
//! assert!(!m.is_fitted());
//! assert!(m.mean_speed() > 0.0);
//! ```

use std::path::Path;

use anyhow::{Result, anyhow};
use corrugation::ModalModel;
use corrugation::estimate::hertz_simulation;
use corrugation::growth::source::SourceKind;
use corrugation::modal::FilterKind;
use corrugation::multipass::MovingModel;
use corrugation::nonlinear::NonlinearPass;
use corrugation::pass::ContactFilter;
use corrugation::pass::moving::MovingContact;
use corrugation::pass::receptance::RailReceptance;
use corrugation::physical::track::TrackDerivation;
use corrugation::physical::train::derive_train;
use corrugation::physical::{Derivation, PhysicalParameters};
use corrugation::profile::Grid;
use corrugation::train::Train;

use crate::checks::{Warnings, WorkBudget};
use crate::fit::{FitRequest, fit_within};
use crate::simulation::{MovingModelError, MovingSource};
use crate::sources;
use crate::text::{file_name, load_any_model, read_text};

/// The file a run's pass model comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassFile<'a> {
    /// A modal or fitted model (TOML).
    Model(&'a Path),
    /// A physical file: `[rail]` layers or a `[track]` table.
    Physical(&'a Path),
}

impl PassFile<'_> {
    /// The file's path.
    pub fn path(&self) -> &Path {
        match self {
            PassFile::Model(p) | PassFile::Physical(p) => p,
        }
    }
}

/// The fitted model of the track `d` read from `path` with the default
/// band, samples and tolerance ([`FitRequest::default`], [`fit_within`]),
/// as `model --physical FILE` writes it.
fn default_fit(
    d: &TrackDerivation,
    path: &Path,
    budget: &dyn WorkBudget,
) -> Result<crate::fit::Fitted> {
    fit_within(d, path, FitRequest::default(), budget, "--")
}

/// The modal model of a linear run: a model file as given, or derived
/// from a physical file: a lumped file's modes
/// ([`sources::derive_physical`]), or with a `[track]` the fitted model of
/// its D(s) with the default band and tolerance (so that a run on the
/// physical file equals a run on the model `model --physical` writes of
/// it). Errors name the file.
pub fn modal_model(
    file: PassFile<'_>,
    warnings: &dyn Warnings,
    budget: &dyn WorkBudget,
) -> Result<ModalModel> {
    match file {
        PassFile::Model(m) => load_any_model(m),
        PassFile::Physical(p) => {
            let text = read_text(p)?;
            if SourceKind::of_physical(&text) == SourceKind::Track {
                let d = sources::track(p, None, warnings)?;
                Ok(default_fit(&d, p, budget)?.model)
            } else {
                Ok(sources::derive_physical(p, &text, warnings)?.model)
            }
        }
    }
}

/// A model file, or a physical file with `[rail]` layers, as the `model`
/// command writes it: its modal model, the derivation of a physical file
/// ([`sources::derive_physical`]), and what it came from in words, by the
/// file's name alone ("physical parameters NAME", "modal model NAME
/// (validated)"). Errors name the file.
pub fn described_model(
    file: PassFile<'_>,
    warnings: &dyn Warnings,
) -> Result<(ModalModel, Option<Derivation>, String)> {
    match file {
        PassFile::Physical(path) => {
            let d = sources::derive_physical(path, &read_text(path)?, warnings)?;
            let source = format!("physical parameters {}", file_name(path));
            Ok((d.model.clone(), Some(d), source))
        }
        PassFile::Model(path) => {
            let source = format!("modal model {} (validated)", file_name(path));
            Ok((load_any_model(path)?, None, source))
        }
    }
}

/// The preset `name`'s parameters derived to its modal model
/// ([`corrugation::physical::preset`], [`corrugation::physical::derive`]),
/// as [`described_model`] gives a file's ("preset NAME"); `None` for a name
/// that is no preset ([`corrugation::physical::PRESET_NAMES`]).
pub fn described_preset(name: &str) -> Option<Result<(ModalModel, Option<Derivation>, String)>> {
    let params = corrugation::physical::preset(name)?;
    let derived = corrugation::physical::derive(&params).map_err(|e| anyhow!("preset {name}: {e}"));
    Some(derived.map(|d| (d.model.clone(), Some(d), format!("preset {name}"))))
}

/// `model` with its contact filter overridden by `filter`: `None` keeps
/// it, [`FilterKind::None`] clears it (H = 1), [`FilterKind::Hertz`] keeps
/// the Hertz filter the model has (a model without one is refused, the
/// override named `label`, e.g. `--contact-filter`).
pub fn with_filter(
    model: ModalModel,
    filter: Option<FilterKind>,
    label: &str,
) -> Result<ModalModel> {
    match filter {
        Some(FilterKind::None) => Ok(model.without_contact_filter()),
        Some(FilterKind::Hertz) if model.filter() == ContactFilter::None => Err(anyhow!(
            "{label} hertz: the model has no Hertz filter (contact_filter = \"hertz\" with \
             contact_semi_axis); fit it with the filter on"
        )),
        _ => Ok(model),
    }
}

/// What the Hertz pass of a physical file runs on.
#[derive(Debug, Clone)]
pub enum HertzSource {
    /// A lumped file's parameters (`[rail]` layers): the pass on its modes.
    Lumped(Box<PhysicalParameters>),
    /// A track (`[track]`), its contact filter overridden as asked: the pass
    /// on the fitted model of its D(s).
    Track(Box<TrackDerivation>),
}

impl HertzSource {
    /// The physical file `path` read ([`sources::physical_parameters`], or
    /// with a `[track]` [`sources::track`] with the filter override
    /// `filter`); errors name the file.
    pub fn read(
        path: &Path,
        filter: Option<FilterKind>,
        warnings: &dyn Warnings,
    ) -> Result<HertzSource> {
        if SourceKind::of_physical(&read_text(path)?) != SourceKind::Track {
            let params = sources::physical_parameters(path, warnings)?;
            return Ok(HertzSource::Lumped(Box::new(params)));
        }
        Ok(HertzSource::Track(Box::new(sources::track(
            path, filter, warnings,
        )?)))
    }

    /// The contact filter of a track (the Hertz pass has none, so a front
    /// end refuses one that is on); `None` for a lumped file.
    pub fn filter(&self) -> Option<ContactFilter> {
        match self {
            HertzSource::Lumped(_) => None,
            HertzSource::Track(d) => Some(d.transfer.filter()),
        }
    }

    /// The Hertz pass on a grid of spacing `dx` (m) and the wheel load P0
    /// (N): on a lumped file's modes ([`NonlinearPass::new`]), or on a
    /// track the fitted model of its D(s) (as `model --physical` fits it,
    /// its work checked against `budget`; [`NonlinearPass::on_track`]).
    /// Errors name the file `path` the source was read from.
    pub fn pass(
        &self,
        path: &Path,
        dx: f64,
        budget: &dyn WorkBudget,
    ) -> Result<(NonlinearPass, f64)> {
        let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
        match self {
            HertzSource::Lumped(params) => Ok((
                NonlinearPass::new(params, dx).map_err(named)?,
                params.wheel_load,
            )),
            HertzSource::Track(d) => {
                let fitted = default_fit(d, path, budget)?;
                let pass = NonlinearPass::on_track(d, fitted.fit, dx).map_err(named)?;
                Ok((pass, d.contact.load))
            }
        }
    }
}

/// Checks the work of a Hertz run of `pass` over `points` grid points
/// and `passes` passes ([`hertz_simulation`]: its memory, and its time
/// from the model's terms and the kernel its velocity terms allow)
/// against `budget`.
pub fn check_hertz_work(
    pass: &NonlinearPass,
    points: usize,
    passes: usize,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let terms = pass.model().sections().len();
    let wavefront = !pass.has_velocity_terms();
    let work = hertz_simulation(points, passes, terms, wavefront);
    budget.check_work(
        &format!("the Hertz simulation ({points} points x {passes} passes)"),
        work.bytes,
        work.seconds,
    )
}

/// Why a moving run's source or model is refused, typed so that a front
/// end words it in its terms.
#[derive(Debug)]
pub enum MovingRefusal {
    /// The Hertz filter was asked of a file whose filter is off.
    NoHertzFilter,
    /// The file's track is a measured receptance, not a modelled track
    /// whose supports the wheels roll over.
    MeasuredTrack,
    /// A bay map was asked of a profile of `length_m` (m) that does not
    /// reach past its second bay, `two_bays_m` (m): the first bay, where
    /// the wheel starts at rest, is left out.
    ShortForBayMap {
        /// The profile's length, points x dx, m.
        length_m: f64,
        /// Twice the sleeper spacing, m.
        two_bays_m: f64,
    },
    /// The model of the run is refused ([`MovingSource::model`]).
    Model(MovingModelError),
    /// A file could not be read or derived, or the budget refused the work
    /// (the message names the file or the work).
    Other(anyhow::Error),
}

impl From<anyhow::Error> for MovingRefusal {
    fn from(e: anyhow::Error) -> MovingRefusal {
        MovingRefusal::Other(e)
    }
}

impl MovingSource {
    /// The moving source of the physical file `path` (a `[track]` with a
    /// modelled track, a rigid wheel): its contact filter the file's, or
    /// off with `filter` [`FilterKind::None`] (with [`FilterKind::Hertz`],
    /// the file's, which must be on); the wheels of the train of the file
    /// `train` ([`sources::train_on`]), else one wheel at the file's load
    /// and mass ([`Train::single`]). Errors name the file.
    pub fn read(
        path: &Path,
        filter: Option<FilterKind>,
        train: Option<&Path>,
        warnings: &dyn Warnings,
    ) -> std::result::Result<MovingSource, MovingRefusal> {
        let d = sources::track(path, None, warnings)?;
        let contact_filter = match filter {
            Some(FilterKind::None) => ContactFilter::None,
            _ => d.transfer.filter(),
        };
        if filter == Some(FilterKind::Hertz) && contact_filter == ContactFilter::None {
            return Err(MovingRefusal::NoHertzFilter);
        }
        let track = match d.transfer.rail() {
            RailReceptance::Track { track, .. } => *track,
            _ => return Err(MovingRefusal::MeasuredTrack),
        };
        let wheels = match train {
            Some(t) => sources::train_on(t, &d, warnings)?,
            None => derive_train(&d, &Train::single())
                .map_err(|e| anyhow!("{}: {e}", path.display()))?,
        };
        let source = train.unwrap_or(path);
        let mean_speed = d.transfer.mean_speed();
        Ok(MovingSource::new(
            track,
            contact_filter,
            &wheels,
            mean_speed,
            source,
        )?)
    }

    /// The moving model of a run on `grid` whose profile holds the
    /// wavelengths `wavelengths` (m) at the speed ratios `speeds`, with the
    /// contact law `contact` ([`MovingSource::model`]); with `bay_map`, the
    /// profile must reach past its second bay (2 x the sleeper spacing,
    /// m). Its time ([`corrugation::estimate::moving_time`]: the ring's
    /// modes, a causal ring's complex modes at their cost, the passes, the
    /// wheels) is checked against `budget`.
    pub fn checked_model(
        &self,
        grid: Grid,
        wavelengths: [f64; 2],
        speeds: &[f64],
        contact: MovingContact,
        bay_map: bool,
        budget: &dyn WorkBudget,
    ) -> std::result::Result<MovingModel, MovingRefusal> {
        let bay = self.track.sleeper_spacing;
        if bay_map && (grid.points as f64) * grid.dx < 2.0 * bay {
            return Err(MovingRefusal::ShortForBayMap {
                length_m: grid.points as f64 * grid.dx,
                two_bays_m: 2.0 * bay,
            });
        }
        let model =
            (self.model(grid.dx, wavelengths, speeds, contact)).map_err(MovingRefusal::Model)?;
        let modes = model.pass().step_work();
        let e =
            corrugation::estimate::moving_time(grid.points, speeds.len(), modes, self.wheels.len());
        let what = match model.pass().complex_mode_count() {
            0 => format!(
                "the moving simulation ({modes} modes x {} passes)",
                speeds.len()
            ),
            n => format!(
                "the moving simulation ({n} complex modes x {} passes)",
                speeds.len()
            ),
        };
        budget.check_work(&what, 0.0, e.seconds)?;
        Ok(model)
    }
}

/// Checks the memory of a moving run on `grid` of `passes` passes with
/// `snapshots` snapshots (the profile, the speeds, each wheel's forces and
/// the snapshots; [`corrugation::estimate::moving_memory`]) against
/// `budget`, before the speeds are drawn.
pub fn check_moving_memory(
    grid: Grid,
    snapshots: usize,
    passes: usize,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let e = corrugation::estimate::moving_memory(grid.points, snapshots, passes);
    let what = format!(
        "the moving simulation ({} points x {passes} passes)",
        grid.points
    );
    budget.check_work(&what, e.bytes, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks::tests::Recording;

    fn example(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples")
            .join(name)
    }

    #[test]
    fn a_track_files_model_is_its_default_fit_and_a_lumped_files_its_derivation() {
        let front = Recording::new(false);
        let track = example("track-60e1-physical.toml");
        let m = modal_model(PassFile::Physical(&track), &front, &front).unwrap();
        let d = sources::track(&track, None, &front).unwrap();
        let fitted = crate::fit::fit_within(&d, &track, FitRequest::default(), &front, "").unwrap();
        assert!(m.is_fitted());
        assert_eq!(m, fitted.model);
        // The fit's work was checked, once per fit.
        assert_eq!(front.work.borrow().len(), 2);
        let lumped = example("table1-physical.toml");
        let m = modal_model(PassFile::Physical(&lumped), &front, &front).unwrap();
        let text = read_text(&lumped).unwrap();
        let params = PhysicalParameters::from_toml_str(&text).unwrap();
        assert_eq!(m, corrugation::physical::derive(&params).unwrap().model);
    }

    #[test]
    fn a_described_model_names_its_file_alone_and_keeps_a_derivation() {
        let front = Recording::new(false);
        let lumped = example("table1-physical.toml");
        let (m, d, source) = described_model(PassFile::Physical(&lumped), &front).unwrap();
        assert_eq!(source, "physical parameters table1-physical.toml");
        assert_eq!(Some(m), d.map(|d| d.model));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.toml");
        let table1 = corrugation::physical::table1_model();
        std::fs::write(&path, table1.to_toml_string()).unwrap();
        let (m, d, source) = described_model(PassFile::Model(&path), &front).unwrap();
        assert_eq!((&m, d.is_none()), (&table1, true));
        assert_eq!(source, "modal model m.toml (validated)");
        // Table 1's preset is the paper's model.
        let (m, d, source) = described_preset("table1").unwrap().unwrap();
        assert_eq!((m, source), (table1, "preset table1".to_string()));
        assert!(d.is_some());
        assert!(described_preset("no-such-preset").is_none());
    }

    #[test]
    fn a_filter_override_clears_or_keeps_and_refuses_a_missing_hertz_filter() {
        let m = corrugation::physical::table1_model();
        assert_eq!(m.filter(), ContactFilter::None);
        let e = with_filter(m.clone(), Some(FilterKind::Hertz), "--contact-filter");
        let e = e.unwrap_err().to_string();
        assert!(
            e.starts_with("--contact-filter hertz: the model has no"),
            "{e}"
        );
        assert_eq!(with_filter(m.clone(), None, "x").unwrap(), m);
        let front = Recording::new(false);
        let track = example("track-60e1-physical.toml");
        let fitted = modal_model(PassFile::Physical(&track), &front, &front).unwrap();
        assert_ne!(fitted.filter(), ContactFilter::None);
        let off = with_filter(fitted.clone(), Some(FilterKind::None), "x").unwrap();
        assert_eq!(off.filter(), ContactFilter::None);
        let kept = with_filter(fitted.clone(), Some(FilterKind::Hertz), "x").unwrap();
        assert_eq!(kept, fitted);
    }

    #[test]
    fn the_hertz_source_of_a_lumped_file_carries_its_wheel_load() {
        let front = Recording::new(false);
        let lumped = example("table1-physical.toml");
        let s = HertzSource::read(&lumped, None, &front).unwrap();
        assert_eq!(s.filter(), None);
        let (_, load) = s.pass(&lumped, 1e-3, &front).unwrap();
        let params = PhysicalParameters::from_toml_str(&read_text(&lumped).unwrap()).unwrap();
        assert_eq!(load, params.wheel_load);
        // A track's filter is on by default, off when overridden.
        let track = example("track-60e1-physical.toml");
        let on = HertzSource::read(&track, None, &front).unwrap();
        assert!(matches!(on.filter(), Some(ContactFilter::Hertz { .. })));
        let off = HertzSource::read(&track, Some(FilterKind::None), &front).unwrap();
        assert_eq!(off.filter(), Some(ContactFilter::None));
    }

    #[test]
    fn a_single_wheel_rolls_at_the_files_load_and_a_short_profile_has_no_bay_map() {
        let front = Recording::new(false);
        let track = example("track-60e1-physical.toml");
        let s = MovingSource::read(&track, Some(FilterKind::None), None, &front).unwrap();
        assert_eq!(s.wheels.len(), 1);
        assert_eq!(s.filters, [ContactFilter::None]);
        let d = sources::track(&track, None, &front).unwrap();
        assert_eq!(s.mean_speed, d.transfer.mean_speed());
        let bay = s.track.sleeper_spacing;
        // A profile one bay long cannot map the second bay.
        let points = 100;
        let grid = Grid {
            dx: bay / points as f64,
            points,
        };
        let e = s.checked_model(
            grid,
            [0.05, 0.5],
            &[1.0],
            MovingContact::Linear,
            true,
            &front,
        );
        match e {
            Err(MovingRefusal::ShortForBayMap {
                length_m,
                two_bays_m,
            }) => {
                assert!((length_m - bay).abs() < 1e-12 * bay);
                assert_eq!(two_bays_m, 2.0 * bay);
            }
            other => panic!("{other:?}"),
        }
        // The memory check is asked of the budget, and its refusal returned.
        let tight = Recording {
            max_seconds: -1.0,
            ..Recording::new(false)
        };
        assert!(check_moving_memory(grid, 0, 10, &tight).is_err());
        assert_eq!(
            tight.work.borrow().as_slice(),
            ["the moving simulation (100 points x 10 passes)"]
        );
    }
}
