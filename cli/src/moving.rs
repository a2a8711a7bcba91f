//! `corrugation simulate --physical FILE --moving [--train TRAIN.toml]`:
//! the wheels rolling over the track's supports, pass after pass, on the
//! library's executor ([`corrugation::multipass::MovingModel`], the same
//! request, checkpoint and observers as every `simulate`). This file reads
//! the physical file and the train and refuses what the moving pass does
//! not take, and words the refusals of its source and model
//! ([`corrugation_io::pass_source`]) in the flags' terms; the contact force
//! of the last pass (`--force-out`) and the bay map are written by the I/O
//! crate ([`corrugation_io::simulation`]).

use anyhow::{Result, anyhow, bail};
use corrugation::multipass::{MOVING_MAX_HZ, MovingModel};
use corrugation::pass::moving::MovingContact;
use corrugation::profile::Grid;

use corrugation_io::pass_source::{MovingRefusal, check_moving_memory};
use corrugation_io::simulation::MovingModelError;
pub(super) use corrugation_io::simulation::MovingSource;

use super::common::Cli;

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
/// (`--train`, else one wheel at the file's load and mass;
/// [`MovingSource::read`]).
pub(super) fn load(args: &Args) -> Result<MovingSource> {
    let path = args
        .physical
        .as_deref()
        .ok_or_else(|| anyhow!("--moving needs --physical FILE"))?;
    let filter = args.contact_filter.map(FilterArg::kind);
    MovingSource::read(path, filter, args.train.as_deref(), &Cli).map_err(|e| refusal(path, e))
}

/// The memory of a moving run of `points` x `passes`, checked before the
/// speeds are drawn ([`check_moving_memory`]).
pub(super) fn check_memory(args: &Args, grid: Grid, passes: usize) -> Result<()> {
    check_moving_memory(grid, args.snapshots.len(), passes, &args.budget)
}

/// The moving model of the run: the ring sized for the band the profile
/// holds at the pass speeds, its time checked against the budget
/// ([`MovingSource::checked_model`]).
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
    let contact = match args.contact {
        ContactArg::Hertz => MovingContact::Hertz,
        ContactArg::Linear => MovingContact::Linear,
    };
    let bay_map = args.bay_map.is_some();
    (source.checked_model(grid, wavelengths, speeds, contact, bay_map, &args.budget))
        .map_err(|e| refusal(path, e))
}

/// A refusal of the moving source or model of `path` in the flags' words.
fn refusal(path: &std::path::Path, e: MovingRefusal) -> anyhow::Error {
    let path = path.display();
    match e {
        MovingRefusal::NoHertzFilter => anyhow!(
            "{path}: --contact-filter hertz: the file has no Hertz contact filter \
             (contact_filter = \"none\")"
        ),
        MovingRefusal::MeasuredTrack => anyhow!(
            "{path}: --moving needs the track's parameters in [track] (a modelled continuous or \
             discrete track), not a measured receptance"
        ),
        MovingRefusal::ShortForBayMap {
            length_m,
            two_bays_m,
        } => anyhow!(
            "--bay-map: the profile ({length_m} m) must reach past its second bay ({two_bays_m} \
             m; the first, where the wheel starts at rest, is left out)"
        ),
        MovingRefusal::Model(MovingModelError::Band(e)) => anyhow!(
            "--moving on {path}: {e}; a coarser --dx, a sine profile (--profile sine) of a longer \
             --wavelength, or slower passes (the ring resolves up to {MOVING_MAX_HZ} Hz)"
        ),
        MovingRefusal::Model(MovingModelError::Model(e)) => anyhow!("--moving on {path}: {e}"),
        MovingRefusal::Other(e) => e,
    }
}
