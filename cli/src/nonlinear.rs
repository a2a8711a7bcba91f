//! `corrugation simulate --physical FILE --contact hertz`: passes with the
//! Hertz contact law and the wear of the instantaneous load
//! ([`corrugation::nonlinear`]); and the model source of `simulate`
//! (`--model` or `--physical`).

use anyhow::{Result, anyhow, bail};
use corrugation::ModalModel;
use corrugation::estimate::hertz_simulation;
use corrugation::growth::source::SourceKind;
use corrugation::nonlinear::{ContactLaw, HertzSummary, NonlinearPass};
use corrugation::pass::ContactFilter;
use corrugation::physical::{self, PhysicalParameters};

use super::common::{fmt_f64, load_any_model, read_text, to_json};
use super::model::{FitRequest, fit_track};
use super::output::Outputs;
use super::simulate::{
    Args, Passes, check_profile_flags, generated_grid, generated_profile, measured_profile,
    profile_csv,
};

/// The contact law of `simulate --contact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactArg {
    /// The linearised contact spring and wear (the modal model).
    Linear,
    /// The Hertz law, contact loss and the wear of the instantaneous load
    /// (needs --physical).
    Hertz,
}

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
        (None, Some(p)) => Ok(physical::derive_with(
            &read_physical(p)?,
            &mut super::common::plausibility(),
        )
        .map_err(|e| anyhow!("{}: {e}", p.display()))?
        .model),
        (None, None) => bail!("give --model FILE or --physical FILE"),
    }
}

/// Declares the model's input file.
pub(super) fn declare_source(args: &Args, outputs: &mut Outputs) {
    if let Some(m) = &args.model {
        outputs.input("--model", m);
    }
    if let Some(p) = &args.physical {
        outputs.input("--physical", p);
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
    check_profile_flags(args)
}

/// The initial profile and its spacing.
fn initial_profile(args: &Args) -> Result<(f64, Vec<f64>)> {
    if let Some(p) = &args.profile_csv {
        return measured_profile(p);
    }
    let grid = generated_grid(args)?;
    let kind = args
        .profile
        .ok_or_else(|| anyhow!("give an initial profile: --profile-csv FILE or --profile KIND"))?;
    Ok((grid.dx, generated_profile(args, kind, grid)?))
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

/// Runs `simulate --contact hertz`.
pub fn run(args: &Args) -> Result<()> {
    check_flags(args)?;
    let mut outputs = Outputs::new();
    declare_source(args, &mut outputs);
    if let Some(p) = &args.profile_csv {
        outputs.input("--profile-csv", p);
    }
    if let Some(p) = &args.speeds_file {
        outputs.input("--speeds-file", p);
    }
    let out = outputs.file("--out", &args.out)?;
    let summary_slot = outputs.optional("--summary", args.summary.as_deref())?;
    let force_slot = outputs.optional("--force-out", args.force_out.as_deref())?;
    let path = args.physical.as_ref().expect("checked");
    let passes = Passes::of(args)?;
    let (dx, initial) = initial_profile(args)?;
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
    let speeds = passes.speeds(args)?;
    // A fitted model (a track's D(s)) holds on its band only, as for the
    // linear pass; the harmonics the Hertz law adds are beyond this check
    // (docs/model.md, "The Hertz pass on a track").
    let wavelengths = super::simulate::profile_wavelengths(args, dx, initial.len());
    corrugation::multipass::check_fit_band(pass.model(), wavelengths, &speeds)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let last = pass.run_sequence(&speeds, initial, ContactLaw::Hertz)?;
    outputs.set(out, profile_csv(dx, &last.pass.profile, 0).0);
    if let Some(slot) = force_slot {
        let mut s = String::from("x,force_n\n");
        for (j, f) in last.pass.force.iter().enumerate() {
            s.push_str(&format!("{},{}\n", fmt_f64(j as f64 * dx), fmt_f64(*f)));
        }
        outputs.set(slot, s);
    }
    if let Some(slot) = summary_slot {
        let summary = HertzSummary::of(&pass, &last, &speeds, dx, wheel_load);
        outputs.set(slot, to_json(&summary)?);
    }
    outputs.commit()
}
