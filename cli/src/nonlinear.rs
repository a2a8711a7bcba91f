//! `corrugation simulate --physical FILE --contact hertz`: passes with the
//! Hertz contact law and the wear of the instantaneous load
//! ([`corrugation::nonlinear`], its files written by
//! [`corrugation_io::simulation::HertzFiles`], its pass read by
//! [`corrugation_io::pass_source`]); and the model source of `simulate`
//! (`--model` or `--physical`).

use anyhow::{Result, anyhow, bail};
use corrugation::ModalModel;
use corrugation::nonlinear::NonlinearPass;
use corrugation::pass::ContactFilter;

use corrugation_io::pass_source::{self, HertzSource, check_hertz_work};
use corrugation_io::simulation::{HertzFiles, Named};

use super::common::Cli;
use super::output::Outputs;
use super::simulate_args::{Args, ContactArg};
use super::track_growth::FilterArg;

/// The model of `simulate`: `--model` as given, or derived from
/// `--physical` ([`pass_source::modal_model`]: a lumped file's modes, or a
/// track's D(s) fitted as `model --physical` fits it, so that `simulate
/// --physical` equals `simulate --model` on that file). Errors name the
/// file.
pub(super) fn source_model(args: &Args) -> Result<ModalModel> {
    let Some(file) = args.pass_file() else {
        bail!("give --model FILE or --physical FILE");
    };
    pass_source::modal_model(file, &Cli, &args.budget)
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

/// The Hertz pass of `--physical` and its wheel load P0 (N)
/// ([`HertzSource`]: a lumped file's modes, or a track's fitted D(s)); a
/// track whose contact filter is on is refused (the Hertz pass has none).
fn hertz_pass(args: &Args, path: &std::path::Path, dx: f64) -> Result<(NonlinearPass, f64)> {
    let filter = args.contact_filter.map(FilterArg::kind);
    let source = HertzSource::read(path, filter, &Cli)?;
    if source.filter().is_some_and(|f| f != ContactFilter::None) {
        bail!(
            "{}: --contact hertz on a track: the Hertz pass has no contact filter, and this \
             file has it on (contact_filter = \"hertz\", the default with a track): add \
             --contact-filter none, or set contact_filter = \"none\"",
            path.display()
        );
    }
    source.pass(path, dx, &args.budget)
}

/// The files of a Hertz run, each named by its flag.
fn files(args: &Args) -> HertzFiles {
    HertzFiles {
        inputs: args.input_files(false),
        out: Named::new("--out", &args.out),
        summary: Named::given("--summary", &args.summary),
        force: Named::given("--force-out", &args.force_out),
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
    check_hertz_work(&pass, initial.len(), passes.count(), &args.budget)?;
    let speeds = args.speeds(passes)?;
    // A fitted model (a track's D(s)) holds on its band only, as for the
    // linear pass; the harmonics the Hertz law adds are beyond this check
    // (docs/model.md, "The Hertz pass on a track").
    let wavelengths = args.wavelengths(dx, initial.len());
    corrugation::multipass::check_fit_band(pass.model(), wavelengths, &speeds)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    declared.run(&pass, &speeds, (dx, initial), wheel_load, &Cli)
}
