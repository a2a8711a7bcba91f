//! `corrugation simulate --physical FILE --moving [--train TRAIN.toml]`:
//! the wheels rolling over the track's supports, pass after pass, on the
//! library's executor ([`corrugation::multipass::MovingModel`], the same
//! request, checkpoint and observers as every `simulate`). This file reads
//! the physical file and the train and refuses what the moving pass does
//! not take; the contact force of the last pass (`--force-out`) and the bay
//! map are written by the I/O crate ([`corrugation_io::simulation`]).

use anyhow::{Result, anyhow, bail};
use corrugation::multipass::{MOVING_MAX_HZ, MovingModel};
use corrugation::pass::ContactFilter;
use corrugation::pass::moving::MovingContact;
use corrugation::pass::receptance::RailReceptance;
use corrugation::physical::train::{TrainDerivation, derive_train};
use corrugation::profile::Grid;
use corrugation::train::Train;

use corrugation_io::simulation::MovingModelError;
pub(super) use corrugation_io::simulation::MovingSource;

use super::simulate_args::{Args, ContactArg};
use super::track_growth::FilterArg;

/// Refuses the flags the moving pass does not take, before any file is
/// read: each with the reason.
pub(super) fn check_flags(args: &Args) -> Result<()> {
    if !args.moving {
        if args.train.is_some() {
            bail!("--train applies to --moving here (the wheels rolling over the track)");
        }
        if args.bay_map.is_some() {
            bail!("--bay-map needs --moving (the position in the bay of a moving wheel)");
        }
        return Ok(());
    }
    if args.model.is_some() || args.physical.is_none() {
        bail!(
            "--moving needs --physical FILE with a [track] table: the wheels roll over the \
             track's supports, which a modal model (--model) does not have"
        );
    }
    if args.acceleration != 1.0 {
        bail!(
            "--acceleration = {} with --moving: the moving pass runs real passes only (the \
             error of the accelerated-wear shortcut is estimated on the fixed-contact pass)",
            args.acceleration
        );
    }
    let ignored = [
        ("--simd", args.simd.is_some()),
        ("--threads", args.threads != 0),
    ];
    if let Some((flag, _)) = ignored.iter().find(|(_, given)| *given) {
        bail!("{flag} is for the fixed-contact kernels; the moving pass runs on one thread");
    }
    Ok(())
}

/// Reads the physical file (a `[track]`, a rigid wheel) and the train
/// (`--train`, else one wheel at the file's load and mass).
pub(super) fn load(args: &Args) -> Result<MovingSource> {
    let path = args
        .physical
        .as_deref()
        .ok_or_else(|| anyhow!("--moving needs --physical FILE"))?;
    let d = super::track_growth::load(path, None)?;
    let filter = match args.contact_filter {
        Some(FilterArg::None) => ContactFilter::None,
        _ => d.transfer.filter(),
    };
    if args.contact_filter == Some(FilterArg::Hertz) && filter == ContactFilter::None {
        bail!(
            "{}: --contact-filter hertz: the file has no Hertz contact filter \
             (contact_filter = \"none\")",
            path.display()
        );
    }
    let track = match d.transfer.rail() {
        RailReceptance::Track { track, .. } => *track,
        _ => bail!(
            "{}: --moving needs the track's parameters in [track] (a modelled continuous or \
             discrete track), not a measured receptance",
            path.display()
        ),
    };
    let train: TrainDerivation = match &args.train {
        Some(t) => super::track_growth::load_train(t, &d)?,
        None => {
            derive_train(&d, &Train::single()).map_err(|e| anyhow!("{}: {e}", path.display()))?
        }
    };
    let source = args.train.as_deref().unwrap_or(path);
    MovingSource::new(track, filter, &train, d.transfer.mean_speed(), source)
}

/// The memory of a moving run of `points` x `passes` (the profile, the
/// speeds, each wheel's forces and the snapshots), checked before the
/// speeds are drawn.
pub(super) fn check_memory(args: &Args, grid: Grid, passes: usize) -> Result<()> {
    let e = corrugation::estimate::moving_memory(grid.points, args.snapshots.len(), passes);
    args.budget.check(
        &format!(
            "the moving simulation ({} points x {passes} passes)",
            grid.points
        ),
        e.bytes,
        0.0,
    )
}

/// The moving model of the run: the ring sized for the band the profile
/// holds at the pass speeds ([`MovingSource::model`]), its time checked against
/// the budget.
pub(super) fn model(
    args: &Args,
    source: &MovingSource,
    grid: Grid,
    wavelengths: [f64; 2],
    speeds: &[f64],
) -> Result<MovingModel> {
    let path = args
        .physical
        .as_deref()
        .unwrap_or(std::path::Path::new("--physical"));
    let bay = source.track.sleeper_spacing;
    if args.bay_map.is_some() && (grid.points as f64) * grid.dx < 2.0 * bay {
        bail!(
            "--bay-map: the profile ({} m) must reach past its second bay ({} m; the first, \
             where the wheel starts at rest, is left out)",
            grid.points as f64 * grid.dx,
            2.0 * bay
        );
    }
    let contact = match args.contact {
        ContactArg::Hertz => MovingContact::Hertz,
        ContactArg::Linear => MovingContact::Linear,
    };
    let model = (source.model(grid.dx, wavelengths, speeds, contact)).map_err(|e| match e {
        MovingModelError::Band(e) => anyhow!(
            "--moving on {}: {e}; a coarser --dx, a sine profile (--profile sine) of a longer \
             --wavelength, or slower passes (the ring resolves up to {MOVING_MAX_HZ} Hz)",
            path.display()
        ),
        MovingModelError::Model(e) => anyhow!("--moving on {}: {e}", path.display()),
    })?;
    let modes = model.pass().mode_count();
    let e =
        corrugation::estimate::moving_time(grid.points, speeds.len(), modes, source.wheels.len());
    args.budget.check(
        &format!(
            "the moving simulation ({} modes x {} passes)",
            model.pass().mode_count(),
            speeds.len()
        ),
        0.0,
        e.seconds,
    )?;
    Ok(model)
}
