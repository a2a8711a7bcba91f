//! `simulate_moving`: the wheels rolling over the track's supports, pass
//! after pass (docs/model.md, "The moving wheel"; `corrugation simulate
//! --physical FILE --moving`): the command line's source and model
//! (`corrugation_io::simulation::MovingSource`, its ring sized for the
//! band the profile holds and its time estimated) on the library's
//! request and executor (`corrugation::multipass::SimulationRequest` with
//! `PassModel::Moving`).

use corrugation::multipass::{CancelFlag, PassModel, SimulationOptions, SimulationRequest};
use corrugation::pass::moving::MovingContact;
use corrugation::pass::receptance::RailReceptance;
use corrugation::physical::train::derive_train;
use corrugation::profile::Grid;
use corrugation::train::Train;
use corrugation_io::checks::WorkBudget;
use corrugation_io::pass_source::{MovingRefusal, check_moving_memory};
use corrugation_io::simulation::{MovingModelError, MovingSource};
use pyo3::prelude::*;

use crate::errors::{py_err, py_err_in, value_error};
use crate::physical::PyPhysical;

/// The memory available now, no time limit, as every sized computation
/// of the package ([`crate::errors::memory_refusal`]).
struct Available;

/// A refusal of [`Available`]: Python's `MemoryError`.
#[derive(Debug)]
struct MemoryRefused(String);

impl std::fmt::Display for MemoryRefused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for MemoryRefused {}

impl WorkBudget for Available {
    fn check_work(&self, what: &str, bytes: f64, seconds: f64) -> anyhow::Result<()> {
        match crate::errors::memory_refusal(what, bytes, seconds) {
            Some(reason) => Err(anyhow::Error::new(MemoryRefused(reason))),
            None => Ok(()),
        }
    }
}

/// What a moving run takes besides the model and the profile.
pub struct MovingArgs<'a> {
    pub train: Option<&'a Train>,
    pub contact: &'a str,
    pub contact_filter: Option<&'a str>,
    pub wavelengths: Option<(f64, f64)>,
}

/// The profile (m) after one pass of the wheels at each speed ratio of
/// `speed_ratios` over `z0` (z(x_j) at x_j = j dx), rolling over the
/// track's supports.
pub fn simulate_moving(
    py: Python<'_>,
    pm: &PyPhysical,
    z0: &[f64],
    dx: f64,
    speed_ratios: &[f64],
    args: &MovingArgs,
) -> PyResult<Vec<f64>> {
    crate::compute::check_run_inputs(z0, speed_ratios)?;
    let grid = Grid {
        dx,
        points: z0.len(),
    };
    let wavelengths = match args.wavelengths {
        None => [2.0 * dx, z0.len() as f64 * dx],
        Some((lo, hi)) if lo.is_finite() && lo > 0.0 && hi.is_finite() && hi >= lo => [lo, hi],
        Some((lo, hi)) => {
            return Err(value_error(format!(
                "wavelengths = ({lo}, {hi}): give (shortest, longest), finite, > 0, in m"
            )));
        }
    };
    let contact = match args.contact {
        "linear" => MovingContact::Linear,
        "hertz" => MovingContact::Hertz,
        other => {
            return Err(value_error(format!(
                "contact = {other:?}: must be \"linear\" or \"hertz\""
            )));
        }
    };
    let source = source(pm, args)?;
    check_moving_memory(grid, 0, speed_ratios.len(), &Available)
        .map_err(|e| refusal(MovingRefusal::Other(e)))?;
    let model = (source.checked_model(grid, wavelengths, speed_ratios, contact, false, &Available))
        .map_err(refusal)?;
    run(py, model, dx, z0, speed_ratios, wavelengths)
}

/// The wheels of `args.train` (one wheel at the file's load and mass
/// without one) on the model's track, its contact filter the file's or
/// `args.contact_filter`'s.
fn source(pm: &PyPhysical, args: &MovingArgs) -> PyResult<MovingSource> {
    let d = crate::physical::with_filter(&pm.derivation, args.contact_filter)?;
    let RailReceptance::Track { track, .. } = d.transfer.rail() else {
        return Err(refusal(MovingRefusal::MeasuredTrack));
    };
    let wheels = derive_train(&d, args.train.unwrap_or(&Train::single()))
        .map_err(|e| py_err_in("train", e))?;
    let origin = std::path::Path::new("train");
    MovingSource::new(
        *track,
        d.transfer.filter(),
        &wheels,
        d.transfer.mean_speed(),
        origin,
    )
    .map_err(|e| value_error(e.to_string()))
}

/// The passes of `model` from `z0` through `speeds`, Ctrl-C stopping them.
fn run(
    py: Python<'_>,
    model: corrugation::multipass::MovingModel,
    dx: f64,
    z0: &[f64],
    speeds: &[f64],
    wavelengths: [f64; 2],
) -> PyResult<Vec<f64>> {
    let cancel = CancelFlag::new();
    let request = SimulationRequest {
        wavelength_m: Some(wavelengths),
        options: SimulationOptions {
            cancel: Some(cancel.clone()),
            ..SimulationOptions::default()
        },
        ..SimulationRequest::new(
            PassModel::Moving(Box::new(model)),
            dx,
            z0.to_vec(),
            speeds.to_vec(),
        )
    };
    crate::compute::run_to_end(py, request, cancel)
}

/// A refusal of the moving source or model in the keywords' words.
fn refusal(e: MovingRefusal) -> PyErr {
    match e {
        MovingRefusal::NoHertzFilter => {
            value_error("contact_filter = \"hertz\": the model has no Hertz contact filter")
        }
        MovingRefusal::MeasuredTrack => value_error(
            "simulate_moving needs the track's parameters in [track] (a modelled continuous or \
             discrete track), not a measured receptance",
        ),
        MovingRefusal::ShortForBayMap { .. } => internal_refusal(),
        MovingRefusal::Model(MovingModelError::Band(e)) => value_error(format!(
            "{e}; a coarser dx, a narrower band of wavelengths (wavelengths=(shortest, \
             longest)), or slower passes (the ring resolves up to {} Hz)",
            corrugation::multipass::MOVING_MAX_HZ
        )),
        MovingRefusal::Model(MovingModelError::Model(e)) => py_err(e),
        MovingRefusal::Other(e) => match e.downcast_ref::<MemoryRefused>() {
            Some(m) => pyo3::exceptions::PyMemoryError::new_err(m.0.clone()),
            None => value_error(e.to_string()),
        },
    }
}

/// No bay map is asked here.
fn internal_refusal() -> PyErr {
    crate::errors::internal("a bay map refusal without a bay map")
}
