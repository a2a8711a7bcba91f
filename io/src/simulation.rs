//! The files of a simulation (`simulate`): the inputs it reads (a measured
//! profile, a speeds file, a roughness spectrum), the outputs it declares
//! before the work (the final profile, the snapshots, the spectrum, the band
//! peaks, the summary, a moving run's forces and bay map, the checkpoint),
//! the checkpoint it starts from, and the run of a
//! [`PreparedSimulation`] against them: snapshots kept, checkpoints saved,
//! what a run stopped early commits, and the finished run's outputs.
//!
//! Every path comes with the label a front end names it by in messages
//! ([`Named`]: the command line passes `--out`, `--checkpoint`, ...), so the
//! messages are the front end's words; what the front end prints (a
//! progress bar, a note that a run resumes, a scaled profile) and how it
//! words a refusal of the library are its [`SimulationFront`].
//!
//! ```
//! use corrugation::multipass::SimulationRequest;
//! use corrugation::profile::{Grid, bump};
//! use corrugation_io::outputs::Outputs;
//! use corrugation_io::simulation::{Named, Outcome, SimulationFiles};
//!
//! let dir = tempfile::tempdir().unwrap();
//! let grid = Grid { dx: 2e-3, points: 400 };
//! let initial = bump(grid, 1e-6, 1e-3, 0.1).unwrap();
//! let model = corrugation::physical::table1_model();
//! let sim = SimulationRequest::new(model, grid.dx, initial, vec![1.0; 20])
//!     .prepare()
//!     .unwrap();
//! let files = SimulationFiles::new(Named::new("--out", dir.path().join("out.csv")));
//! let mut outputs = Outputs::new();
//! let slots = files.declare(&mut outputs).unwrap();
//! let outcome = files.run(&sim, None, slots, outputs, &mut ()).unwrap();
//! assert_eq!(outcome, Outcome::Finished);
//! let text = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
//! assert!(text.starts_with("x,z\n"));
//! assert_eq!(text.lines().count(), 401);
//! ```

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use corrugation::formats::{parse_profile, parse_third_octave_spectrum};
use corrugation::growth::AcceleratedWearError;
use corrugation::multipass::{
    BAY_BINS, Checkpoint, Ending, LastPass, MovingModel, PassModel, PreparedSimulation, Simd,
    SimulationError, SimulationObserver, SimulationRun, SimulationState, bay_map_wavelengths,
    check_finite, exact_true_profile, moving_band,
};
use corrugation::nonlinear::{ContactLaw, HertzSummary, NonlinearPass};
use corrugation::pass::ContactFilter;
use corrugation::pass::moving::{MovingContact, MovingWheel};
use corrugation::physical::train::TrainDerivation;
use corrugation::plausible::Plausibility;
use corrugation::profile::Grid;
use corrugation::track::Track;

use crate::checkpoint::CheckpointFile;
use crate::outputs::{Outputs, Slot};
use crate::text::read_text;

/// A path with the label a front end names it by in messages (`--out`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Named {
    /// The label, e.g. the flag that gave the path.
    pub label: String,
    /// The path.
    pub path: PathBuf,
}

impl Named {
    /// `path`, where given, named `label`.
    pub fn given(label: &str, path: &Option<PathBuf>) -> Option<Named> {
        path.as_ref().map(|p| Named::new(label, p))
    }

    /// `path` labelled `label`.
    pub fn new(label: impl Into<String>, path: impl Into<PathBuf>) -> Named {
        Named {
            label: label.into(),
            path: path.into(),
        }
    }
}

/// The files of one simulation: its inputs (which no output may
/// overwrite) and its outputs, each with its label.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationFiles {
    /// The input files, in the order they are declared.
    pub inputs: Vec<Named>,
    /// The final profile: CSV `x,z` (m), or `x,z_scaled` where it does not
    /// fit a double ([`profile_csv`]).
    pub out: Named,
    /// The amplitude spectrum of the final profile (CSV
    /// `frequency_hz,wavelength_m,amplitude`).
    pub spectrum: Option<Named>,
    /// The JSON summary of the run.
    pub summary: Option<Named>,
    /// The band peaks against pass number (CSV), where the run records a band.
    pub peaks: Option<Named>,
    /// The label of the snapshot files (each named `LABEL k`) and the
    /// passes k whose profile is kept, in `<out stem>.pass<k>.csv` beside
    /// [`SimulationFiles::out`].
    pub snapshots: (String, Vec<usize>),
    /// A moving run's forces of the last pass (CSV `x_m,wheel1_n,...`, N).
    pub force: Option<Named>,
    /// A moving run's bay map of the last pass.
    pub bay_map: Option<Named>,
    /// The one wavelength (m) of the bay map (a generated sine's); `None`:
    /// the library's one-third-octave centres ([`bay_map_wavelengths`]).
    pub bay_wavelength: Option<f64>,
    /// The checkpoint file, declared and locked for the run.
    pub checkpoint: Named,
    /// Whether the checkpoint is the run's own: resumed from, saved every
    /// [`corrugation::multipass::SimulationRequest::checkpoint_every`] (and
    /// at its `stop_after`, where that is set) and removed when the run
    /// finishes; else it is saved only when the run is
    /// cancelled ([`default_checkpoint`]).
    pub resumable: bool,
}

impl SimulationFiles {
    /// Only the final profile `out`, with the checkpoint a cancelled run
    /// saves beside it ([`default_checkpoint`], labelled "the checkpoint").
    pub fn new(out: Named) -> SimulationFiles {
        let checkpoint = Named::new("the checkpoint", default_checkpoint(&out.path));
        SimulationFiles {
            inputs: Vec::new(),
            out,
            spectrum: None,
            summary: None,
            peaks: None,
            snapshots: (String::from("the snapshot"), Vec::new()),
            force: None,
            bay_map: None,
            bay_wavelength: None,
            checkpoint,
            resumable: false,
        }
    }
}

/// The outputs of a simulation, declared ([`SimulationFiles::declare`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Slots {
    out: Slot,
    spectrum: Option<Slot>,
    summary: Option<Slot>,
    peaks: Option<Slot>,
    /// (pass, slot) of every snapshot.
    snapshots: Vec<(usize, Slot)>,
    force: Option<Slot>,
    bay_map: Option<Slot>,
}

/// What a front end hears of a simulation and how it words it. Every
/// method has a default (silent, the library's words); `()` is the front
/// end that prints nothing.
pub trait SimulationFront {
    /// Before the first pass: `total` passes, `from` of them done by the
    /// checkpoint resumed (0 for a fresh start).
    fn started(&mut self, _total: usize, _from: usize) {}
    /// After each observed pass: the passes done so far.
    fn progress(&mut self, _passes_done: usize) {}
    /// The passes ran without a refusal.
    fn finished(&mut self) {}
    /// The final profile did not fit a double and was written scaled: the
    /// true profile is z_scaled * exp(`log_scale`).
    fn scaled(&mut self, _log_scale: f64) {}
    /// A refusal of the library in the front end's words.
    fn refusal(&self, e: SimulationError) -> anyhow::Error {
        anyhow::Error::from(e)
    }
    /// The JSON text of the summary (pretty, with a final newline).
    fn json<T: serde::Serialize>(&self, value: &T) -> Result<String> {
        let mut s = serde_json::to_string_pretty(value)?;
        s.push('\n');
        Ok(s)
    }
}

impl SimulationFront for () {}

/// How a simulation that did not fail ended ([`SimulationFiles::run`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every pass ran; every output is written (and the run's own
    /// checkpoint removed).
    Finished,
    /// Stopped after the request's `stop_after` pass: the snapshots taken
    /// are written (and the run's own checkpoint saved).
    Stopped {
        /// Passes done.
        passes_done: usize,
    },
    /// Stopped by the cancellation flag: the checkpoint is saved and the
    /// snapshots taken are written.
    Cancelled {
        /// Passes done.
        passes_done: usize,
        /// Passes of the whole run.
        total: usize,
    },
}

/// The checkpoint a cancelled run saves beside `out` where no checkpoint
/// is given: `<out>.checkpoint`.
pub fn default_checkpoint(out: &Path) -> PathBuf {
    let mut name = out
        .file_name()
        .map_or_else(Default::default, |n| n.to_os_string());
    name.push(".checkpoint");
    out.with_file_name(name)
}

/// `<out stem><suffix>` beside `out` (`out.csv`, `.peak.csv` ->
/// `out.peak.csv`).
pub fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or_else(|| "out".to_string(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}{suffix}"))
}

/// The CSV x,z (m, x_j = j dx) of a profile `z` scaled by 2^`log2_scale`:
/// the true profile where it is exactly representable
/// ([`exact_true_profile`]), else x,z_scaled (and `true`).
pub fn profile_csv(dx: f64, z: &[f64], log2_scale: i64) -> (String, bool) {
    let exact = exact_true_profile(z, log2_scale);
    let column = if exact.is_some() { "z" } else { "z_scaled" };
    let s = corrugation::formats::write_profile_csv(dx, exact.as_deref().unwrap_or(z), column);
    (s, exact.is_none())
}

/// The measured profile of a CSV `x,z` (m, x uniform from 0): its spacing
/// dx (m) and its heights (m); errors name the file.
pub fn measured_profile(path: &Path) -> Result<(f64, Vec<f64>)> {
    let text = read_text(path)?;
    let profile = parse_profile(&text)
        .and_then(|p| p.from_origin())
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok((profile.spacing, profile.heights))
}

/// The grid of a profile of spacing `dx` (m) and heights `z` (m): its
/// spacing and its points.
pub fn grid_of((dx, z): &(f64, Vec<f64>)) -> Grid {
    Grid {
        dx: *dx,
        points: z.len(),
    }
}

/// The speed ratios of a speeds file (one per line, one line per pass),
/// their values checked against `plausibility`; errors name the file.
pub fn speed_ratios(path: &Path, plausibility: &mut Plausibility) -> Result<Vec<f64>> {
    let text = read_text(path)?;
    corrugation::formats::parse_speed_ratios_with(&text, plausibility)
        .map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// A random roughness profile (m) on `grid` from the one-third-octave
/// spectrum of `path` (CSV wavelength_m,level_db, dB re 1 um), its phases
/// drawn from `seed` ([`corrugation::profile::roughness`]); errors name the
/// file.
pub fn roughness_profile(path: &Path, grid: Grid, seed: u64) -> Result<Vec<f64>> {
    let bands = parse_third_octave_spectrum(&read_text(path)?)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    corrugation::profile::roughness(grid, &bands, seed)
        .map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The instruction set of the fast kernel: `flag` if given (labelled
/// `label` in messages, e.g. `--simd avx2`), else the environment variable
/// `env` if set (`auto`, `avx512`, `avx2`, `scalar` or `none`), else auto;
/// refused, naming where it came from, if this CPU lacks it
/// ([`Simd::resolve`]).
pub fn simd_choice(flag: Option<Simd>, label: &str, env: &str) -> Result<Simd> {
    let (simd, from) = match flag {
        Some(k) => (k, format!("{label} {k}")),
        None => match std::env::var(env) {
            Ok(v) if !v.trim().is_empty() => (
                (v.parse::<Simd>())
                    .map_err(|_| anyhow!("{env} = {v:?}: must be auto, avx512, avx2 or scalar"))?,
                format!("{env} = {v}"),
            ),
            _ => (Simd::Auto, "auto".to_string()),
        },
    };
    match simd.resolve() {
        Ok(_) => Ok(simd),
        Err(corrugation::Error::InvalidParameter { reason, .. }) => bail!("{from}: {reason}"),
        Err(e) => bail!("{from}: {e}"),
    }
}

/// The last pass of a moving run, which this run must have run itself
/// (`label` names the output that needs it).
fn last_pass(sim: &PreparedSimulation, label: &str) -> Result<LastPass> {
    let total = sim.request().speeds.len();
    sim.moving_last_pass()
        .filter(|p| p.pass == total)
        .ok_or_else(|| {
            anyhow!(
                "{label}: the last pass was not run by this command (the checkpoint holds every \
                 pass); remove the checkpoint to rerun it"
            )
        })
}

/// The CSV of each moving wheel's contact force over the last pass:
/// `x_m,wheel1_n,...` (N at every profile point x_j = j dx); `label` names
/// the output in the refusal of a run that did not run the last pass.
pub fn force_csv(sim: &PreparedSimulation, label: &str) -> Result<String> {
    let forces = last_pass(sim, label)?.forces;
    Ok(corrugation::tables::wheel_forces_csv(
        &forces,
        sim.request().dx,
    ))
}

/// The CSV of the bay map of a moving run's last pass, `after` its final
/// profile (m), at `wavelength` (m) or the library's one-third-octave
/// centres: `wavelength_m,frequency_hz,bay_position_m,growth_per_pass,
/// wear_re,wear_im,leakage,points` (docs/model.md, "The bay map").
pub fn bay_map_csv(
    sim: &PreparedSimulation,
    after: &[f64],
    wavelength: Option<f64>,
    label: &str,
) -> Result<String> {
    let last = last_pass(sim, label)?;
    let PassModel::Moving(model) = sim.model() else {
        bail!("{label}: the run has no moving wheels");
    };
    let dx = sim.request().dx;
    let wavelengths = match wavelength {
        Some(w) => vec![w],
        None => bay_map_wavelengths(dx, after.len() as f64 * dx),
    };
    let cells = (model.bay_map(
        &last.before,
        after,
        last.speed_ratio,
        &wavelengths,
        BAY_BINS,
    ))
    .map_err(|e| anyhow!("{label}: {e}"))?;
    Ok(corrugation::tables::bay_map_csv(&cells))
}

/// The observer of [`SimulationFiles::run`]: the snapshots' CSV (held until
/// the commit) and the checkpoints saved, the progress passed on.
struct Recorder<'a, F> {
    front: &'a mut F,
    dx: f64,
    /// Where the run's own checkpoint is saved (none: not saved on the way).
    checkpoint: Option<&'a Path>,
    /// Snapshots taken: (pass, CSV text).
    snapshots: Vec<(usize, String)>,
    /// A checkpoint that could not be saved.
    failure: Option<anyhow::Error>,
}

impl<F: SimulationFront> SimulationObserver for Recorder<'_, F> {
    fn progress(&mut self, passes_done: usize) {
        self.front.progress(passes_done);
    }

    fn snapshot(&mut self, st: &SimulationState) -> ControlFlow<()> {
        let (text, _) = profile_csv(self.dx, &st.profile, st.log2_scale);
        self.snapshots.push((st.passes_done, text));
        ControlFlow::Continue(())
    }

    fn checkpoint(&mut self, ck: &Checkpoint) -> ControlFlow<()> {
        let Some(c) = self.checkpoint else {
            return ControlFlow::Continue(());
        };
        match ck.save(c) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.failure = Some(anyhow!("{}: {e}", c.display()));
                ControlFlow::Break(())
            }
        }
    }
}

impl SimulationFiles {
    /// Declares the inputs and the outputs except the snapshots (whose
    /// number a front end checks against its budget first,
    /// [`SimulationFiles::declare_snapshots`]): each checked writable, the
    /// same file twice refused, locked for the run.
    pub fn declare(&self, outputs: &mut Outputs) -> Result<Slots> {
        for input in &self.inputs {
            outputs.input(&input.label, &input.path);
        }
        let optional = |outputs: &mut Outputs, n: &Option<Named>| {
            (n.as_ref())
                .map(|n| outputs.file(&n.label, &n.path))
                .transpose()
        };
        let out = outputs.file(&self.out.label, &self.out.path)?;
        let spectrum = optional(outputs, &self.spectrum)?;
        let summary = optional(outputs, &self.summary)?;
        let force = optional(outputs, &self.force)?;
        let bay_map = optional(outputs, &self.bay_map)?;
        let peaks = optional(outputs, &self.peaks)?;
        outputs.file(&self.checkpoint.label, &self.checkpoint.path)?;
        Ok(Slots {
            out,
            spectrum,
            summary,
            peaks,
            snapshots: Vec::new(),
            force,
            bay_map,
        })
    }

    /// Declares the snapshot files `<out stem>.pass<k>.csv`, each labelled
    /// `LABEL k`.
    pub fn declare_snapshots(&self, outputs: &mut Outputs, slots: &mut Slots) -> Result<()> {
        let (label, passes) = &self.snapshots;
        let mut passes = passes.clone();
        passes.sort_unstable();
        passes.dedup();
        for k in passes {
            let path = sibling(&self.out.path, &format!(".pass{k}.csv"));
            let slot = outputs.file(&format!("{label} {k}"), &path)?;
            slots.snapshots.push((k, slot));
        }
        Ok(())
    }

    /// The checkpoint the run starts from: the run's own checkpoint file if
    /// it holds this run ([`CheckpointFile::resume_or_start`]), else the
    /// start.
    pub fn first_checkpoint(&self, sim: &PreparedSimulation) -> Result<Checkpoint> {
        if !self.resumable {
            return Ok(sim.start());
        }
        let c = &self.checkpoint.path;
        Checkpoint::resume_or_start(c, sim.fingerprint(), &sim.request().initial)
            .map_err(|e| anyhow!("{}: {e}", c.display()))
    }

    /// Runs `sim` against the files: from the first checkpoint
    /// ([`SimulationFiles::first_checkpoint`]) to the end, keeping the
    /// snapshots and saving the checkpoints on the way, then commits what
    /// the ending leaves ([`Outcome`]). `acceleration` is the error of the
    /// accelerated-wear shortcut the summary reports
    /// ([`PreparedSimulation::acceleration_error`]). A run that fails
    /// writes nothing.
    pub fn run<F: SimulationFront>(
        &self,
        sim: &PreparedSimulation,
        acceleration: Option<&AcceleratedWearError>,
        slots: Slots,
        mut outputs: Outputs,
        front: &mut F,
    ) -> Result<Outcome> {
        let ck = self.first_checkpoint(sim)?;
        let total = sim.request().speeds.len();
        front.started(total, ck.state.passes_done);
        let mut rec = Recorder {
            front: &mut *front,
            dx: sim.request().dx,
            checkpoint: self.resumable.then_some(self.checkpoint.path.as_path()),
            snapshots: Vec::new(),
            failure: None,
        };
        let result = sim.run(ck, &mut rec);
        if result.is_ok() {
            rec.front.finished();
        }
        if let Some(e) = rec.failure.take() {
            return Err(e);
        }
        let snapshots = std::mem::take(&mut rec.snapshots);
        let done = result.map_err(|e| front.refusal(e))?;
        for (k, text) in snapshots {
            if let Some((_, slot)) = slots.snapshots.iter().find(|(p, _)| *p == k) {
                outputs.set(*slot, text);
            }
        }
        self.commit(sim, acceleration, &done, &slots, outputs, front)
    }

    /// Commits what the run `done` leaves: a finished run's outputs, a
    /// stopped run's snapshots, a cancelled run's snapshots and checkpoint.
    fn commit<F: SimulationFront>(
        &self,
        sim: &PreparedSimulation,
        acceleration: Option<&AcceleratedWearError>,
        done: &SimulationRun,
        slots: &Slots,
        mut outputs: Outputs,
        front: &mut F,
    ) -> Result<Outcome> {
        let passes_done = done.state.passes_done;
        let total = sim.request().speeds.len();
        match done.ending {
            Ending::Finished => {
                self.set_outputs(sim, acceleration, done, slots, &mut outputs, front)?;
                outputs.commit()?;
                if self.resumable {
                    let c = &self.checkpoint.path;
                    Checkpoint::remove(c).map_err(|e| anyhow!("{}: {e}", c.display()))?;
                }
                Ok(Outcome::Finished)
            }
            Ending::Stopped => {
                outputs.commit()?;
                Ok(Outcome::Stopped { passes_done })
            }
            Ending::Cancelled => {
                let c = &self.checkpoint.path;
                (sim.checkpoint(done).save(c)).map_err(|e| anyhow!("{}: {e}", c.display()))?;
                outputs.commit()?;
                Ok(Outcome::Cancelled { passes_done, total })
            }
            Ending::Aborted => bail!("the run stopped after pass {passes_done}"),
        }
    }

    /// Sets the outputs of a finished run (its state checked finite).
    fn set_outputs<F: SimulationFront>(
        &self,
        sim: &PreparedSimulation,
        acceleration: Option<&AcceleratedWearError>,
        done: &SimulationRun,
        slots: &Slots,
        outputs: &mut Outputs,
        front: &mut F,
    ) -> Result<()> {
        check_finite(&done.state).map_err(|e| front.refusal(e))?;
        let state = &done.state;
        let (text, scaled) = profile_csv(sim.request().dx, &state.profile, state.log2_scale);
        if scaled {
            front.scaled(state.log_scale());
        }
        if let Some(slot) = slots.spectrum {
            outputs.set(
                slot,
                corrugation::tables::spectrum_csv(&sim.spectrum(state)?),
            );
        }
        outputs.set(slots.out, text);
        if let Some(slot) = slots.peaks {
            outputs.set(slot, corrugation::tables::band_peaks_csv(&done.band_peaks));
        }
        if let (Some(slot), Some(n)) = (slots.force, &self.force) {
            outputs.set(slot, force_csv(sim, &n.label)?);
        }
        if let (Some(slot), Some(n)) = (slots.bay_map, &self.bay_map) {
            let map = bay_map_csv(sim, &state.profile, self.bay_wavelength, &n.label)?;
            outputs.set(slot, map);
        }
        if let Some(slot) = slots.summary {
            let s = sim.summary(done, acceleration, scaled);
            outputs.set(slot, front.json(&s)?);
        }
        Ok(())
    }
}

/// The files of a run of Hertz passes (`simulate --contact hertz`): its
/// inputs, the final profile, the summary and the contact force of the
/// last pass, each with its label.
#[derive(Debug, Clone, PartialEq)]
pub struct HertzFiles {
    /// The input files, in the order they are declared.
    pub inputs: Vec<Named>,
    /// The final profile: CSV `x,z` (m).
    pub out: Named,
    /// The JSON summary ([`HertzSummary`]).
    pub summary: Option<Named>,
    /// The contact force of the last pass: CSV `x,force_n` ([`hertz_force_csv`]).
    pub force: Option<Named>,
}

/// The outputs of a Hertz run, declared ([`HertzFiles::declare`]).
#[derive(Debug)]
pub struct HertzOutputs {
    outputs: Outputs,
    out: Slot,
    summary: Option<Slot>,
    force: Option<Slot>,
}

/// The CSV `x,force_n` of a contact force `force` (N) at x_j = j `dx` (m),
/// each number in its shortest round-tripping form.
pub fn hertz_force_csv(dx: f64, force: &[f64]) -> String {
    let mut s = String::from("x,force_n\n");
    for (j, f) in force.iter().enumerate() {
        corrugation::formats::push_f64(&mut s, j as f64 * dx);
        s.push(',');
        corrugation::formats::push_f64(&mut s, *f);
        s.push('\n');
    }
    s
}

impl HertzFiles {
    /// Declares the inputs and the outputs in `outputs` (checked writable,
    /// the same file twice refused, locked for the run).
    pub fn declare(&self, mut outputs: Outputs) -> Result<HertzOutputs> {
        for input in &self.inputs {
            outputs.input(&input.label, &input.path);
        }
        let out = outputs.file(&self.out.label, &self.out.path)?;
        let mut optional = |n: &Option<Named>| {
            (n.as_ref())
                .map(|n| outputs.file(&n.label, &n.path))
                .transpose()
        };
        let summary = optional(&self.summary)?;
        let force = optional(&self.force)?;
        Ok(HertzOutputs {
            outputs,
            out,
            summary,
            force,
        })
    }
}

impl HertzOutputs {
    /// Runs the Hertz passes of `pass` at the speed ratios `speeds` from
    /// the profile `initial` (m, spacing `dx` m) under the static wheel
    /// load `wheel_load` (N) ([`NonlinearPass::run_sequence`]), and writes
    /// the final profile, the force of the last pass and the summary
    /// ([`HertzSummary::of`], as `front` writes JSON). A refused run writes
    /// nothing.
    pub fn run<F: SimulationFront>(
        mut self,
        pass: &NonlinearPass,
        speeds: &[f64],
        (dx, initial): (f64, Vec<f64>),
        wheel_load: f64,
        front: &F,
    ) -> Result<()> {
        let last = pass.run_sequence(speeds, initial, ContactLaw::Hertz)?;
        let profile = profile_csv(dx, &last.pass.profile, 0).0;
        self.outputs.set(self.out, profile);
        if let Some(slot) = self.force {
            self.outputs
                .set(slot, hertz_force_csv(dx, &last.pass.force));
        }
        if let Some(slot) = self.summary {
            let summary = HertzSummary::of(pass, &last, speeds, dx, wheel_load);
            self.outputs.set(slot, front.json(&summary)?);
        }
        self.outputs.commit()
    }
}

/// What a moving run takes from its files: the track, each wheel's contact
/// filter, each wheel with its offset behind the first (m), and the mean
/// speed V (m/s).
#[derive(Debug, Clone)]
pub struct MovingSource {
    /// The track the wheels roll over (its sleeper spacing is the bay, m).
    pub track: Track,
    /// Each wheel's contact filter ([`wheel_filters`]).
    pub filters: Vec<ContactFilter>,
    /// Each wheel with its offset behind the first, m.
    pub wheels: Vec<(f64, MovingWheel)>,
    /// The mean speed V, m/s.
    pub mean_speed: f64,
}

/// Why the moving model of a run could not be built
/// ([`MovingSource::model`]).
#[derive(Debug)]
pub enum MovingModelError {
    /// The band the profile holds at the pass speeds is beyond the ring
    /// ([`moving_band`]).
    Band(corrugation::Error),
    /// The ring or the wheels on it are refused ([`MovingModel::new`]).
    Model(corrugation::Error),
}

/// Each wheel's contact filter: the file's `filter` (none, or the Hertz
/// filter of the file's load) at each wheel's own contact ellipse, whose
/// semi-axis grows with the load as P^(1/3); a wheel at the file's load
/// (to 1e-12) keeps the file's filter exactly, so that equal loads run the
/// one filter of the pass (docs/model.md, "The contact filter of the
/// moving pass").
pub fn wheel_filters(filter: ContactFilter, train: &TrainDerivation) -> Vec<ContactFilter> {
    let ContactFilter::Hertz { semi_axis } = filter else {
        return vec![filter; train.contacts.len()];
    };
    (train.contacts.iter())
        .map(|c| {
            let own = c.semi_axis_rolling;
            if (own / semi_axis - 1.0).abs() <= 1e-12 {
                filter
            } else {
                ContactFilter::Hertz { semi_axis: own }
            }
        })
        .collect()
}

impl MovingSource {
    /// The wheels of `train` (each at its load, its filter the file's
    /// `filter` at its own ellipse, [`wheel_filters`]) rolling over `track`
    /// at the mean speed `mean_speed` (m/s); errors name `source`, the file
    /// the train came from.
    pub fn new(
        track: Track,
        filter: ContactFilter,
        train: &TrainDerivation,
        mean_speed: f64,
        source: &Path,
    ) -> Result<MovingSource> {
        let wheels = (train.transfer.wheels().iter())
            .zip(&train.contacts)
            .map(|(c, h)| {
                MovingWheel::from_contact(c, h.load)
                    .map(|w| (c.offset, w))
                    .map_err(|e| anyhow!("{}: {e}", source.display()))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(MovingSource {
            track,
            filters: wheel_filters(filter, train),
            wheels,
            mean_speed,
        })
    }

    /// The moving model of a run on a grid of spacing `dx` (m) whose
    /// profile holds the wavelengths `wavelengths` (m) at the speed ratios
    /// `speeds`: the ring sized for that band ([`moving_band`], Hz), the
    /// wheels on it with their filters and the contact law `contact`.
    pub fn model(
        &self,
        dx: f64,
        wavelengths: [f64; 2],
        speeds: &[f64],
        contact: MovingContact,
    ) -> std::result::Result<MovingModel, MovingModelError> {
        let band =
            moving_band(self.mean_speed, wavelengths, speeds).map_err(MovingModelError::Band)?;
        MovingModel::new(&self.track, &self.wheels, self.mean_speed, dx, band)
            .map(|m| m.with_contact(contact))
            .and_then(|m| m.with_wheel_filters(&self.filters))
            .map_err(MovingModelError::Model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::multipass::{CancelFlag, SimulationOptions, SimulationRequest};
    use corrugation::profile::bump;

    /// A small run of the paper's model: a bump on 300 points, 30 passes at
    /// speed ratios around 1, with snapshots after passes 0 and 10.
    fn request() -> SimulationRequest {
        let grid = Grid {
            dx: 2e-3,
            points: 300,
        };
        let initial = bump(grid, 1e-6, 4e-3, 0.1).unwrap();
        let speeds = (0..30)
            .map(|k| 1.0 + 0.01 * ((k % 5) as f64 - 2.0))
            .collect();
        let model = corrugation::physical::table1_model();
        SimulationRequest {
            snapshots: vec![0, 10],
            ..SimulationRequest::new(model, grid.dx, initial, speeds)
        }
    }

    /// The files of `request()` in `dir`, the checkpoint the run's own
    /// where `resumable`.
    fn files(dir: &Path, resumable: bool) -> SimulationFiles {
        let mut files = SimulationFiles::new(Named::new("--out", dir.join("out.csv")));
        files.summary = Some(Named::new("--summary", dir.join("s.json")));
        files.spectrum = Some(Named::new("--spectrum", dir.join("spec.csv")));
        files.snapshots = ("--snapshots".into(), vec![10, 0, 10]);
        if resumable {
            files.checkpoint = Named::new("--checkpoint", dir.join("run.ck"));
            files.resumable = true;
        }
        files
    }

    /// Declares and runs `sim` against `files`.
    fn run(files: &SimulationFiles, sim: &PreparedSimulation) -> Result<Outcome> {
        let mut outputs = Outputs::new();
        let mut slots = files.declare(&mut outputs)?;
        files.declare_snapshots(&mut outputs, &mut slots)?;
        files.run(sim, None, slots, outputs, &mut ())
    }

    fn read(p: PathBuf) -> String {
        std::fs::read_to_string(p).unwrap()
    }

    #[test]
    fn a_resumed_run_writes_the_bytes_of_an_uninterrupted_one() {
        let whole = tempfile::tempdir().unwrap();
        let sim = request().prepare().unwrap();
        assert_eq!(
            run(&files(whole.path(), false), &sim).unwrap(),
            Outcome::Finished
        );
        // The snapshot of pass 0 is the initial profile (the library's CSV
        // of it, written independently here).
        let r = request();
        let initial = corrugation::formats::write_profile_csv(r.dx, &r.initial, "z");
        assert_eq!(read(whole.path().join("out.pass0.csv")), initial);
        let parts = tempfile::tempdir().unwrap();
        let files = files(parts.path(), true);
        // Saved at the stop pass (and every hour of work, never here).
        let stopped = SimulationRequest {
            stop_after: Some(12),
            checkpoint_every: Some(std::time::Duration::from_secs(3600)),
            ..request()
        };
        let first = run(&files, &stopped.prepare().unwrap()).unwrap();
        assert_eq!(first, Outcome::Stopped { passes_done: 12 });
        // Stopped: the snapshots taken are written, the final outputs not.
        assert_eq!(
            read(parts.path().join("out.pass10.csv")),
            read(whole.path().join("out.pass10.csv"))
        );
        assert!(!parts.path().join("out.csv").exists());
        let ck = Checkpoint::load(&parts.path().join("run.ck"))
            .unwrap()
            .unwrap();
        assert_eq!(ck.state.passes_done, 12);
        assert_eq!(run(&files, &sim).unwrap(), Outcome::Finished);
        for name in [
            "out.csv",
            "s.json",
            "spec.csv",
            "out.pass0.csv",
            "out.pass10.csv",
        ] {
            assert_eq!(
                read(parts.path().join(name)),
                read(whole.path().join(name)),
                "{name}"
            );
        }
        // A finished run removes its own checkpoint.
        assert!(!parts.path().join("run.ck").exists());
    }

    #[test]
    fn a_cancelled_run_saves_a_checkpoint_that_resumes_to_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let flag = CancelFlag::new();
        flag.cancel();
        let cancelled = SimulationRequest {
            options: SimulationOptions {
                cancel: Some(flag),
                ..SimulationOptions::default()
            },
            ..request()
        };
        let files = files(dir.path(), false);
        let outcome = run(&files, &cancelled.prepare().unwrap()).unwrap();
        let Outcome::Cancelled { passes_done, total } = outcome else {
            panic!("{outcome:?}");
        };
        assert_eq!(total, 30);
        assert!(passes_done < 30);
        // Saved beside --out, as `<out>.checkpoint`; the final profile not written.
        let saved = dir.path().join("out.csv.checkpoint");
        assert_eq!(files.checkpoint.path, saved);
        assert!(!dir.path().join("out.csv").exists());
        let resumed = SimulationFiles {
            checkpoint: Named::new("--checkpoint", &saved),
            resumable: true,
            ..files.clone()
        };
        let sim = request().prepare().unwrap();
        assert_eq!(
            resumed.first_checkpoint(&sim).unwrap().state.passes_done,
            passes_done
        );
        assert_eq!(run(&resumed, &sim).unwrap(), Outcome::Finished);
        let whole = tempfile::tempdir().unwrap();
        run(&self::files(whole.path(), false), &sim).unwrap();
        assert_eq!(
            read(dir.path().join("out.csv")),
            read(whole.path().join("out.csv"))
        );
    }

    #[test]
    fn an_output_named_twice_or_over_an_input_is_refused_by_its_labels() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = files(dir.path(), false);
        files.summary = Some(Named::new("--summary", dir.path().join("out.csv")));
        let e = files.declare(&mut Outputs::new()).unwrap_err().to_string();
        assert!(
            e.starts_with("--summary ") && e.contains("and --out "),
            "{e}"
        );
        assert!(e.contains("the same file"), "{e}");
        let mut files = self::files(dir.path(), false);
        files.inputs = vec![Named::new("--speeds-file", dir.path().join("spec.csv"))];
        let e = files.declare(&mut Outputs::new()).unwrap_err().to_string();
        assert!(e.contains("is the input --speeds-file"), "{e}");
        // Nothing was written by the refused declarations.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn file_names_beside_the_output() {
        let out = Path::new("/a/b/run.csv");
        assert_eq!(
            default_checkpoint(out),
            Path::new("/a/b/run.csv.checkpoint")
        );
        assert_eq!(sibling(out, ".pass7.csv"), Path::new("/a/b/run.pass7.csv"));
        assert_eq!(
            sibling(Path::new("/"), ".peak.csv"),
            Path::new("/out.peak.csv")
        );
    }

    #[test]
    fn a_profile_out_of_double_range_is_written_scaled() {
        let z = [1.0, -0.5, 0.25];
        let csv = |column: &str, v: &[f64]| {
            let rows: String = (v.iter().enumerate())
                .map(|(j, z)| format!("{:?},{z:?}\n", j as f64 * 0.5))
                .collect();
            format!("x,{column}\n{rows}")
        };
        // 2^3 z: exact in a double.
        let (exact, scaled) = profile_csv(0.5, &z, 3);
        assert!(!scaled);
        assert_eq!(exact, csv("z", &[8.0, -4.0, 2.0]));
        // 2^5000 z: beyond a double, written as held, scaled.
        let (text, scaled) = profile_csv(0.5, &z, 5000);
        assert!(scaled);
        assert_eq!(text, csv("z_scaled", &z));
    }

    #[test]
    fn the_hertz_force_csv_holds_each_double_exactly() {
        let f = [1.0e5, 0.1 + 0.2, 0.0];
        let s = hertz_force_csv(1e-3, &f);
        let expect: String = (f.iter().enumerate())
            .map(|(j, f)| format!("{:?},{f:?}\n", j as f64 * 1e-3))
            .collect();
        assert_eq!(s, format!("x,force_n\n{expect}"));
    }

    #[test]
    fn the_instruction_set_names_where_it_came_from() {
        assert_eq!(
            simd_choice(Some(Simd::Scalar), "--simd", "UNSET_X").unwrap(),
            Simd::Scalar
        );
        let env = "CORRUGATION_IO_TEST_SIMD";
        // SAFETY: this variable is read by this test only.
        unsafe { std::env::set_var(env, "sse9") };
        let e = simd_choice(None, "--simd", env).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("{env} = \"sse9\": must be auto, avx512, avx2 or scalar")
        );
        unsafe { std::env::set_var(env, "none") };
        assert_eq!(simd_choice(None, "--simd", env).unwrap(), Simd::Scalar);
        unsafe { std::env::remove_var(env) };
        assert_eq!(simd_choice(None, "--simd", env).unwrap(), Simd::Auto);
    }

    /// The example track file's derivation, values outside the plausible
    /// ranges allowed (a heavy test wheel).
    fn track() -> corrugation::physical::track::TrackDerivation {
        let text = include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/track-60e1-physical.toml"
        ));
        let mut p = Plausibility::new(true);
        match corrugation::growth::source::Source::from_physical(text, None, None, &mut p) {
            Ok(corrugation::growth::source::Source::Track(d)) => *d,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn each_wheel_filters_at_its_own_ellipse() {
        let d = track();
        let filter = d.transfer.filter();
        let ContactFilter::Hertz { semi_axis } = filter else {
            panic!("{filter:?}");
        };
        // The second wheel at 1.331 P0: Hertz's a grows as P^(1/3), by 1.1.
        let text = format!(
            "name = \"t\"\n[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2.5\nload = {}\n",
            1.331 * d.contact.load
        );
        let train =
            corrugation::train::Train::from_toml_str(&text, &mut Plausibility::new(true)).unwrap();
        let t = corrugation::physical::train::derive_train(&d, &train).unwrap();
        let filters = wheel_filters(filter, &t);
        assert_eq!(
            filters[0], filter,
            "the file's load keeps the file's filter exactly"
        );
        let ContactFilter::Hertz { semi_axis: own } = filters[1] else {
            panic!("{:?}", filters[1]);
        };
        assert!((own / semi_axis - 1.1).abs() < 1e-9, "{own} / {semi_axis}");
        let none = wheel_filters(ContactFilter::None, &t);
        assert_eq!(none, vec![ContactFilter::None; 2]);
        // The source: both wheels, 2.5 m apart, at the file's mean speed.
        let corrugation::pass::receptance::RailReceptance::Track { track, .. } = d.transfer.rail()
        else {
            panic!("not a modelled track");
        };
        let v = d.transfer.mean_speed();
        let source = MovingSource::new(*track, filter, &t, v, Path::new("t.toml")).unwrap();
        let offsets: Vec<f64> = source.wheels.iter().map(|w| w.0).collect();
        assert_eq!(offsets, [0.0, 2.5]);
        assert_eq!(source.filters, filters);
        // A wavelength of 0.2 mm at V is far above the ring's band.
        let band = source.model(1e-4, [2e-4, 1.0], &[1.0], MovingContact::Linear);
        assert!(matches!(band, Err(MovingModelError::Band(_))), "{band:?}");
    }
}
