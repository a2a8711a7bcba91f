//! `corrugation simulate`: the time-domain multi-pass simulation.
//!
//! ```text
//! corrugation simulate --model M.toml --profile-csv P.csv --speeds-file S.txt --out OUT.csv
//!     [--checkpoint C] [--snapshots 10,100] [--spectrum SPEC.csv]
//!     [--peak-band 250,350 [--peak-out PEAK.csv] [--peak-every K]] [--summary S.json]
//!     [--simd auto|avx512|avx2|scalar]
//! corrugation simulate --model M.toml --profile bump --length 6 --dx 2e-4
//!     --dist normal --std 0.05 --seed 1 --passes 50000 --acceleration 1000 --out OUT.csv
//! ```
//!
//! The simulation, its checkpoint ([`corrugation::multipass::Checkpoint`]),
//! the accelerated-wear error ([`corrugation::growth::accelerated_wear_error`])
//! and the checks of the passes, the speed sequence, the peak band, the
//! snapshots and the checkpoint cadence ([`corrugation::multipass::RunFlags`])
//! are the library's; the run's files (the inputs read, the outputs
//! declared, the checkpoint resumed or saved, what a stopped run commits)
//! are the I/O crate's ([`corrugation_io::simulation`]); the flags are
//! `simulate_args.rs`'s. This file maps the flags to the request and the
//! files, words the refusals in the flags' terms, checks the budget, and
//! keeps the terminal: the progress bar, Ctrl-C and the command that
//! resumes.

use std::io::IsTerminal;
use std::path::Path;

use anyhow::{Result, anyhow, bail};
use corrugation::ModalModel;
use corrugation::estimate::SimulationSize;
use corrugation::growth::AcceleratedWearError;
use corrugation::multipass::{
    CancelFlag, PassModel, PeakBand, PreparedSimulation, Simd, SimulationError, SimulationOptions,
    SimulationRequest,
};
use corrugation::profile::Grid;
use corrugation_io::pass_source;
use corrugation_io::simulation::{
    Named, Outcome, SimulationFiles, SimulationFront, Slots, default_checkpoint, grid_of,
    measured_profile, sibling, simd_choice,
};

use super::common::to_json;
use super::output::{self, Outputs};
use super::simulate_args::{Args, ContactArg, ProfileKind, SIMD_ENV, run_error};
use super::track_growth::FilterArg;

/// `model` with its contact filter overridden by `--contact-filter`
/// ([`pass_source::with_filter`]: `none` clears it, `hertz` keeps a Hertz
/// filter the model has).
pub(super) fn with_filter(model: ModalModel, filter: Option<FilterArg>) -> Result<ModalModel> {
    pass_source::with_filter(model, filter.map(FilterArg::kind), "--contact-filter")
}

/// The model's file, for messages.
fn model_source(args: &Args) -> String {
    let path = args.pass_file().map(|f| f.path().display().to_string());
    path.unwrap_or_else(|| String::from("the model"))
}

/// Checks the flags that need no file
/// ([`corrugation::multipass::RunFlags::check_cadence`], the
/// profile's flags) and gives the band whose peak is recorded.
fn check_scalars(args: &Args) -> Result<Option<PeakBand>> {
    let flags = args.run_flags();
    flags.check_cadence().map_err(run_error)?;
    args.check_profile()?;
    flags.peak_band().map_err(run_error)
}

/// Where the speed ratios of a run come from, for messages.
fn speeds_source(args: &Args) -> String {
    match (&args.speeds_file, args.speed_ratio, args.dist) {
        (Some(p), _, _) => p.display().to_string(),
        (None, Some(_), _) => "--speed-ratio".to_string(),
        (None, None, Some(_)) => "--dist".to_string(),
        _ => "the passes at the mean speed".to_string(),
    }
}

/// The library's refusal of a run with the file or flag named.
fn refusal(args: &Args, e: SimulationError) -> anyhow::Error {
    match e {
        SimulationError::FitBand(e) => {
            let hint = match args.profile {
                Some(ProfileKind::Sine) => "",
                _ => {
                    "; a profile with every wavelength from 2 dx to its length needs the grid's \
                     a_max V / (2 dx) and a_min V / length in the band (a coarser --dx, a \
                     shorter --length, a sine, or a model fitted over a wider band)"
                }
            };
            anyhow!("{}: {e}{hint}", model_source(args))
        }
        e @ SimulationError::UncomputablePass { .. } => anyhow!("{}: {e}", speeds_source(args)),
        e @ SimulationError::NonFinite { .. } => anyhow!(
            "{e}; nothing is written. The passes' speed ratios ({}) or the model give passes \
             the simulation cannot compute",
            speeds_source(args)
        ),
        SimulationError::NoBinInBand { low_hz, high_hz } => {
            anyhow!("--peak-band {low_hz},{high_hz}: no DFT bin of this grid lies in the band")
        }
        SimulationError::MovingBand(e) => anyhow!("--moving on {}: {e}", model_source(args)),
        SimulationError::Invalid(e) | SimulationError::Acceleration(e) => anyhow::Error::from(e),
    }
}

/// Checks the memory and the time of the run against the budget flags.
fn check_budget(args: &Args, model: &ModalModel, grid: Grid, passes: usize) -> Result<Simd> {
    // A snapshot beyond the passes of the run is refused.
    args.run_flags()
        .check_snapshots(passes)
        .map_err(run_error)?;
    let peak_rows = args.run_flags().peak_rows(passes);
    let simd = simd_choice(args.simd.map(Simd::from), "--simd", SIMD_ENV)?;
    let size = SimulationSize {
        points: grid.points,
        passes,
        snapshots: args.snapshots.len(),
        peak_rows,
        threads: args.threads,
    };
    corrugation_io::work::simulation(model, grid.dx, simd, &size, &args.budget)?;
    Ok(simd)
}

/// The checked run: the library's prepared simulation and the
/// accelerated-wear error (F > 1). Reads and checks every input, and the
/// memory and time of the run, before anything large is allocated or any
/// pass runs.
fn prepare(args: &Args) -> Result<(PreparedSimulation, Option<AcceleratedWearError>)> {
    let band = check_scalars(args)?;
    let moving = args.moving.then(|| super::moving::load(args)).transpose()?;
    let modal = match moving {
        Some(_) => None,
        None => Some(with_filter(
            super::nonlinear::source_model(args)?,
            args.contact_filter,
        )?),
    };
    let measured = args
        .profile_csv
        .as_deref()
        .map(measured_profile)
        .transpose()?;
    // The initial grid: the measured profile's, or --length / --dx.
    let grid = measured
        .as_ref()
        .map_or_else(|| args.grid(), |m| Ok(grid_of(m)))?;
    let passes = args.passes()?;
    let (simd, model, speeds) = match (modal, &moving) {
        (Some(m), _) => {
            let simd = check_budget(args, &m, grid, passes.count())?;
            (simd, PassModel::Modal(m), args.speeds(passes)?)
        }
        (None, Some(source)) => {
            (args.run_flags().check_snapshots(passes.count())).map_err(run_error)?;
            super::moving::check_memory(args, grid, passes.count())?;
            let speeds = args.speeds(passes)?;
            let wavelengths = args.wavelengths(grid.dx, grid.points);
            let m = super::moving::model(args, source, grid, wavelengths, &speeds)?;
            (Simd::Auto, PassModel::Moving(Box::new(m)), speeds)
        }
        (None, None) => bail!("give --model FILE or --physical FILE"),
    };
    let (dx, initial) = match measured {
        Some(m) => m,
        None => (grid.dx, args.generated(grid)?),
    };
    let request = SimulationRequest {
        wavelength_m: Some(args.wavelengths(dx, initial.len())),
        speeds,
        acceleration: args.acceleration,
        peak_band: band,
        snapshots: args.snapshots.clone(),
        checkpoint_every: (args.checkpoint.as_ref()).map(|_| args.run_flags().checkpoint_every()),
        stop_after: args.stop_after,
        options: SimulationOptions {
            threads: (args.threads > 0).then_some(args.threads),
            simd,
            cancel: Some(CancelFlag::from_static(output::interrupt())),
            ..SimulationOptions::default()
        },
        ..SimulationRequest::new(model, dx, initial, Vec::new())
    };
    let sim = request.prepare().map_err(|e| refusal(args, e))?;
    let acceleration = sim.acceleration_error()?;
    // The error of the accelerated-wear shortcut, on stderr.
    if let Some(e) = &acceleration {
        eprintln!("{}", corrugation_io::report::acceleration_note(e));
    }
    Ok((sim, acceleration))
}

/// The command that resumes this run: the same arguments, with
/// `--checkpoint PATH` added where it was not given.
fn resume_command(checkpoint: &Path) -> String {
    let mut words: Vec<String> = std::env::args().collect();
    if let Some(k) = words.iter().position(|w| w == "--stop-after") {
        words.drain(k..(k + 2).min(words.len()));
    }
    if !words
        .iter()
        .any(|w| w == "--checkpoint" || w.starts_with("--checkpoint="))
    {
        words.push("--checkpoint".into());
        words.push(checkpoint.display().to_string());
    }
    let quote = |w: &String| {
        let plain = !w.is_empty()
            && w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
        if plain {
            w.clone()
        } else {
            format!("'{}'", w.replace('\'', "'\\''"))
        }
    };
    words.iter().map(quote).collect::<Vec<_>>().join(" ")
}

/// The command line's side of a run ([`SimulationFront`]): the progress
/// bar on a terminal, the notes on stderr, the refusals in its words.
struct Front<'a> {
    args: &'a Args,
    bar: indicatif::ProgressBar,
}

impl SimulationFront for Front<'_> {
    fn started(&mut self, total: usize, from: usize) {
        if from > 0 {
            eprintln!("resuming from the checkpoint after pass {from}");
        }
        if std::io::stderr().is_terminal() {
            self.bar = indicatif::ProgressBar::new(total as u64);
        }
        self.bar.set_position(from as u64);
    }

    fn progress(&mut self, passes_done: usize) {
        self.bar.set_position(passes_done as u64);
    }

    fn finished(&mut self) {
        self.bar.finish_and_clear();
    }

    fn scaled(&mut self, log_scale: f64) {
        eprintln!(
            "the final profile does not fit a double: {} holds z_scaled, the true profile is \
             z_scaled * exp({log_scale:?}) (see --summary)",
            self.args.out.display()
        );
    }

    fn refusal(&self, e: SimulationError) -> anyhow::Error {
        refusal(self.args, e)
    }

    fn json<T: serde::Serialize>(&self, value: &T) -> Result<String> {
        to_json(value)
    }
}

/// The files of the run, each named by its flag: the inputs, the outputs
/// and the checkpoint (--checkpoint, or `<out>.checkpoint` for Ctrl-C).
fn files(args: &Args) -> SimulationFiles {
    let peak_out = (args.peak_band.as_ref())
        .map(|_| (args.peak_out.clone()).unwrap_or_else(|| sibling(&args.out, ".peak.csv")));
    let checkpoint = match &args.checkpoint {
        Some(c) => Named::new("--checkpoint", c),
        None => Named::new(
            "the Ctrl-C checkpoint (beside --out)",
            default_checkpoint(&args.out),
        ),
    };
    let bay_wavelength = (args.profile == Some(ProfileKind::Sine))
        .then(|| (args.wavelength).unwrap_or(corrugation::profile::DEFAULT_SINE_WAVELENGTH));
    SimulationFiles {
        inputs: args.input_files(true),
        out: Named::new("--out", &args.out),
        spectrum: Named::given("--spectrum", &args.spectrum),
        summary: Named::given("--summary", &args.summary),
        peaks: Named::given("--peak-out", &peak_out),
        snapshots: ("--snapshots".to_string(), args.snapshots.clone()),
        force: Named::given("--force-out", &args.force_out).filter(|_| args.moving),
        bay_map: Named::given("--bay-map", &args.bay_map).filter(|_| args.moving),
        bay_wavelength,
        checkpoint,
        resumable: args.checkpoint.is_some(),
    }
}

/// Declares the files of the run ([`files`]); notes a Ctrl-C checkpoint
/// left by an interrupted run, which this run does not resume.
fn declare(args: &Args, outputs: &mut Outputs) -> Result<(SimulationFiles, Slots)> {
    let files = files(args);
    let slots = files.declare(outputs)?;
    let c = &files.checkpoint.path;
    if !files.resumable && c.exists() {
        eprintln!(
            "note: {} exists (an interrupted run?); this run starts afresh: add \
             --checkpoint {} to resume from it",
            c.display(),
            c.display()
        );
    }
    Ok((files, slots))
}

/// What a run that did not finish says: a stop asked by --stop-after, or
/// Ctrl-C with the checkpoint saved and the command that resumes.
fn stopped_early(args: &Args, files: &SimulationFiles, outcome: Outcome) -> Result<()> {
    match outcome {
        Outcome::Finished => Ok(()),
        Outcome::Stopped { passes_done } => {
            let saved = match args.checkpoint {
                Some(_) => " (checkpoint saved)",
                None => "",
            };
            bail!("stopped after pass {passes_done} as asked by --stop-after{saved}");
        }
        Outcome::Cancelled { passes_done, total } => {
            let c = &files.checkpoint.path;
            Err(output::Interrupted(format!(
                "saved the checkpoint after pass {passes_done} of {total} to {}; resume with:\n  {}",
                c.display(),
                resume_command(c)
            ))
            .into())
        }
    }
}

/// Runs the subcommand: declares the outputs, checks the inputs and the
/// budget, runs the passes (resuming from the checkpoint), and commits
/// every output at the end. Ctrl-C saves the checkpoint and the snapshots
/// taken, prints the command that resumes, and exits 130.
pub fn run(args: Args) -> Result<()> {
    super::moving::check_flags(&args)?;
    if !args.moving && (args.contact == ContactArg::Hertz || args.force_out.is_some()) {
        if args.contact_filter == Some(FilterArg::Hertz) {
            bail!(
                "--contact-filter hertz is for --contact linear (the Hertz pass has no contact \
                 filter; --contact-filter none turns a track file's filter off)"
            );
        }
        return super::nonlinear::run(&args);
    }
    // Its passes poll Ctrl-C and save the checkpoint.
    output::poll_interrupts();
    let mut outputs = Outputs::new();
    let (files, mut slots) = declare(&args, &mut outputs)?;
    let (sim, acceleration) = prepare(&args)?;
    files.declare_snapshots(&mut outputs, &mut slots)?;
    let mut front = Front {
        args: &args,
        bar: indicatif::ProgressBar::hidden(),
    };
    let outcome = files.run(&sim, acceleration.as_ref(), slots, outputs, &mut front)?;
    stopped_early(&args, &files, outcome)
}
