//! `corrugation simulate --physical FILE --contact hertz`: passes with the
//! Hertz contact law and the wear of the instantaneous load
//! ([`corrugation::nonlinear`]); and the model source of `simulate`
//! (`--model` or `--physical`).

use anyhow::{Result, anyhow, bail};
use corrugation::ModalModel;
use corrugation::estimate::hertz_simulation;
use corrugation::growth::source::SourceKind;
use corrugation::nonlinear::{ContactLaw, HertzSummary, NonlinearPass};
use corrugation::physical::{self, PhysicalParameters};

use super::common::{fmt_f64, load_any_model, read_text, to_json};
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
/// `--physical` (errors name the file).
pub(super) fn source_model(args: &Args) -> Result<ModalModel> {
    match (&args.model, &args.physical) {
        (Some(m), _) => load_any_model(m),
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

/// Refuses a physical file with a `[track]` table, with the reason.
fn refuse_track(path: &std::path::Path, text: &str) -> Result<()> {
    if SourceKind::of_physical(text) == SourceKind::Track {
        bail!(
            "{}: --contact hertz needs lumped [[rail.layer]]s, and this file has a [track] table: \
             a Hertz pass on a track needs the open-loop receptance G_w + G_r of wheel and rail \
             as passive sections (the wheel's rigid-body double pole included), which this tool \
             does not fit; the closed-loop fit of the dynamic term D used for growth on a track \
             already contains the linear contact spring k_c and is not that object. Use a \
             physical file with [rail] layers, or --contact linear",
            path.display()
        );
    }
    Ok(())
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
    refuse_track(path, &read_text(path)?)?;
    let params = read_physical(path)?;
    let passes = Passes::of(args)?;
    let (dx, initial) = initial_profile(args)?;
    let pass = NonlinearPass::new(&params, dx).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let work = hertz_simulation(initial.len(), passes.count(), pass.model().modes().len());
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
        let summary = HertzSummary::of(&pass, &last, &speeds, dx, params.wheel_load);
        outputs.set(slot, to_json(&summary)?);
    }
    outputs.commit()
}
