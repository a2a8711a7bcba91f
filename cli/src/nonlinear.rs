//! `corrugation simulate --physical FILE --contact hertz`: passes with the
//! Hertz contact law and the wear of the instantaneous load
//! ([`corrugation::nonlinear`], its files written by
//! [`corrugation_io::simulation::HertzFiles`]); and the model source of
//! `simulate` (`--model` or `--physical`).

use anyhow::{Result, anyhow, bail};
use corrugation::ModalModel;
use corrugation::estimate::hertz_simulation;
use corrugation::growth::source::SourceKind;
use corrugation::nonlinear::NonlinearPass;
use corrugation::pass::ContactFilter;
use corrugation::physical::PhysicalParameters;

use corrugation_io::simulation::{HertzFiles, Named, SimulationFront};

use super::common::{load_any_model, read_text, to_json};
use super::model::{FitRequest, fit_track};
use super::output::Outputs;
use super::simulate_args::{Args, ContactArg};

/// Reads the physical parameters of `--physical`.
fn read_physical(path: &std::path::Path) -> Result<PhysicalParameters> {
    let mut p = super::common::plausibility();
    let params = PhysicalParameters::from_toml_str_with(&read_text(path)?, &mut p)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    super::common::keep_warnings(path, &p);
    Ok(params)
}

/// The model of `simulate`: `--model` as given, or derived from
/// `--physical`: a lumped file's modes, or with a `[track]` the fitted
/// model of its D(s) as `model --physical` writes it with its default band
/// and tolerance (so `simulate --physical` equals `simulate --model` on
/// that file). Errors name the file.
pub(super) fn source_model(args: &Args) -> Result<ModalModel> {
    match (&args.model, &args.physical) {
        (Some(m), _) => load_any_model(m),
        (None, Some(p)) if SourceKind::of_physical(&read_text(p)?) == SourceKind::Track => {
            let d = super::track_growth::load(p, None)?;
            Ok(fit_track(&d, p, FitRequest::default(), &args.budget)?.model)
        }
        (None, Some(p)) => Ok(super::common::derive_physical(p, &read_text(p)?)?.model),
        (None, None) => bail!("give --model FILE or --physical FILE"),
    }
}

/// Refuses what the Hertz path does not take, naming the flag.
fn check_flags(args: &Args) -> Result<()> {
    if args.contact != ContactArg::Hertz {
        bail!("--force-out needs --contact hertz (the contact force of the Hertz pass)");
    }
    if args.physical.is_none() {
        bail!(
            "--contact hertz needs --physical FILE: the Hertz law needs the static approach and \
             the wear chain of the physical parameters, which a modal model (--model) lacks"
        );
    }
    let unsupported = [
        ("--checkpoint", args.checkpoint.is_some()),
        ("--snapshots", !args.snapshots.is_empty()),
        ("--spectrum", args.spectrum.is_some()),
        ("--peak-band", args.peak_band.is_some()),
        ("--simd", args.simd.is_some()),
        ("--threads", args.threads != 0),
        ("--stop-after", args.stop_after.is_some()),
        ("--acceleration", args.acceleration != 1.0),
    ];
    if let Some((flag, _)) = unsupported.iter().find(|(_, given)| *given) {
        bail!(
            "{flag} does not apply to --contact hertz (the nonlinear pass runs one pass at a \
             time; set the wear acceleration in the physical file's wear_acceleration)"
        );
    }
    args.check_profile()
}

/// The Hertz pass of `--physical`: on a lumped file's modes, or on a
/// track the fitted model of its D(s) (as `model --physical` fits it; the
/// contact filter off: the Hertz pass has none), with the file's wheel
/// load P0 (N).
fn hertz_pass(args: &Args, path: &std::path::Path, dx: f64) -> Result<(NonlinearPass, f64)> {
    let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
    if SourceKind::of_physical(&read_text(path)?) != SourceKind::Track {
        let params = read_physical(path)?;
        return Ok((
            NonlinearPass::new(&params, dx).map_err(named)?,
            params.wheel_load,
        ));
    }
    let d = super::track_growth::load(path, args.contact_filter)?;
    if d.transfer.filter() != ContactFilter::None {
        bail!(
            "{}: --contact hertz on a track: the Hertz pass has no contact filter, and this \
             file has it on (contact_filter = \"hertz\", the default with a track): add \
             --contact-filter none, or set contact_filter = \"none\"",
            path.display()
        );
    }
    let fitted = fit_track(&d, path, FitRequest::default(), &args.budget)?;
    let pass = NonlinearPass::on_track(&d, fitted.fit, dx).map_err(named)?;
    Ok((pass, d.contact.load))
}

/// The files of a Hertz run, each named by its flag.
fn files(args: &Args) -> HertzFiles {
    use super::simulate_args::named;
    HertzFiles {
        inputs: args.input_files(false),
        out: Named::new("--out", &args.out),
        summary: named("--summary", &args.summary),
        force: named("--force-out", &args.force_out),
    }
}

/// Runs `simulate --contact hertz`.
pub fn run(args: &Args) -> Result<()> {
    check_flags(args)?;
    let declared = files(args).declare(Outputs::new())?;
    let path = args.physical.as_ref().expect("checked");
    let passes = args.passes()?;
    let (dx, initial) = args.initial_profile()?;
    let (pass, wheel_load) = hertz_pass(args, path, dx)?;
    let terms = pass.model().sections().len();
    let wavefront = !pass.has_velocity_terms();
    let work = hertz_simulation(initial.len(), passes.count(), terms, wavefront);
    args.budget.check(
        &format!(
            "the Hertz simulation ({} points x {} passes)",
            initial.len(),
            passes.count()
        ),
        work.bytes,
        work.seconds,
    )?;
    let speeds = args.speeds(passes)?;
    // A fitted model (a track's D(s)) holds on its band only, as for the
    // linear pass; the harmonics the Hertz law adds are beyond this check
    // (docs/model.md, "The Hertz pass on a track").
    let wavelengths = args.wavelengths(dx, initial.len());
    corrugation::multipass::check_fit_band(pass.model(), wavelengths, &speeds)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    declared.run(&pass, &speeds, (dx, initial), wheel_load, &Json)
}

/// The summary's JSON as the command line writes it ([`to_json`]: with
/// the warnings of values kept by --allow-implausible).
struct Json;

impl SimulationFront for Json {
    fn json<T: serde::Serialize>(&self, value: &T) -> Result<String> {
        to_json(value)
    }
}
