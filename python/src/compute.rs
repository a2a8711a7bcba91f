//! `response`, `simulate`, `analytic` and `optimize`: the library's
//! requests and functions behind the commands of the same names
//! (`analytic::request::ProfileRequest`, `multipass::SimulationRequest`,
//! `optimize::request::PolicyRequest`, `growth::response::log_gains`); what
//! is left here is the refusal of an array element by its index.

use corrugation::analytic::request::{ProfileRequest, ProfileShape};
use corrugation::analytic::{AnalyticOptions, AnalyticSolution, Precision};
use corrugation::growth::response::log_gains;
use corrugation::growth::source::Source;
use corrugation::multipass::{
    self, CancelFlag, Ending, SimulationError, SimulationOptions, SimulationRequest, true_profile,
};
use corrugation::optimize::PolicyFlags;
use corrugation::optimize::request::PolicyRequest;
use corrugation::pass::PassTransfer;
use corrugation::train::Train;
use pyo3::prelude::*;

use crate::convert::report_to_py;
use crate::errors::{py_err, py_err_in, value_error};
use crate::model::PyModel;
use crate::rates::pass_err;
use crate::run::interruptible;

/// ln|A(i w; a)| of eq (8) at each frequency (Hz, at mean speed) for a
/// pass at speed ratio `a`: exact in all modes, or the paper's
/// independent-mode form, eq (11); the library's response of any source
/// ([`log_gains`], which refuses a value that is not finite).
pub fn response(
    py: Python<'_>,
    model: &PyModel,
    frequency_hz: &[f64],
    speed_ratio: f64,
    independent_modes: bool,
) -> PyResult<Vec<f64>> {
    check_response_inputs(frequency_hz, speed_ratio)?;
    let tf = PassTransfer::new(&model.inner);
    if let (Some(lo), Some(hi)) = (
        frequency_hz.iter().copied().reduce(f64::min),
        frequency_hz.iter().copied().reduce(f64::max),
    ) {
        // a fitted model holds on its band only
        tf.check_band([lo, hi], [speed_ratio, speed_ratio])
            .map_err(|e| py_err_in("frequency_hz", e))?;
    }
    let source = Source::Model(model.inner.clone());
    py.detach(|| log_gains(&source, frequency_hz, speed_ratio, independent_modes))
        .map_err(py_err)
}

/// Refuses a speed ratio or a frequency `response` cannot take.
pub fn check_response_inputs(frequency_hz: &[f64], speed_ratio: f64) -> PyResult<()> {
    if !(speed_ratio.is_finite() && speed_ratio > 0.0) {
        return Err(value_error(format!(
            "speed_ratio = {speed_ratio}: must be a finite number > 0"
        )));
    }
    if let Some((k, f)) = frequency_hz
        .iter()
        .enumerate()
        .find(|(_, f)| !(f.is_finite() && **f >= 0.0))
    {
        return Err(value_error(format!(
            "frequency_hz[{k}] = {f}: must be a finite number >= 0"
        )));
    }
    Ok(())
}

/// The profile (m) after one pass at each speed ratio of `speed_ratios`
/// over `z0` (z(x_j) at x_j = j dx), by the time-domain simulation (eq 1
/// and eq 4 per pass); with `acceleration` F > 1 the model's wear is
/// accelerated F times (each pass stands for F real passes).
pub fn simulate(
    py: Python<'_>,
    model: &PyModel,
    z0: &[f64],
    dx: f64,
    speed_ratios: &[f64],
    acceleration: f64,
    threads: Option<usize>,
) -> PyResult<Vec<f64>> {
    if threads == Some(0) {
        return Err(value_error("threads = 0: give None (all cores) or >= 1"));
    }
    check_run_inputs(z0, speed_ratios)?;
    // The request checks F (finite, >= 1) and that a fitted model is the
    // model inside its band: every wavelength the grid carries, [2 dx,
    // N dx], at every speed ratio must stay there.
    let cancel = CancelFlag::new();
    let request = SimulationRequest {
        acceleration,
        options: SimulationOptions {
            threads,
            cancel: Some(cancel.clone()),
            ..SimulationOptions::default()
        },
        ..SimulationRequest::new(model.inner.clone(), dx, z0.to_vec(), speed_ratios.to_vec())
    };
    run_to_end(py, request, cancel)
}

/// Runs `request` to its end, Ctrl-C setting its `cancel` flag: the
/// profile after the passes (its scale applied), or the refusal naming
/// the keyword (`model` for a fitted model's band, `acceleration`).
pub fn run_to_end(
    py: Python<'_>,
    request: SimulationRequest,
    cancel: CancelFlag,
) -> PyResult<Vec<f64>> {
    let done = interruptible(py, Some(cancel), move || multipass::run(request, &mut ()))?;
    let done = done.map_err(|e| match e {
        SimulationError::FitBand(e) => py_err_in("model", e),
        SimulationError::Acceleration(e) => py_err_in("acceleration", e),
        SimulationError::Invalid(e) => py_err(e),
        e => value_error(e.to_string()),
    })?;
    if done.ending != Ending::Finished {
        return Err(py_err(corrugation::Error::Cancelled {
            passes_done: done.state.passes_done,
        }));
    }
    Ok(true_profile(done.state.profile, done.state.log2_scale))
}

/// Refuses a speed ratio that is not a finite number > 0 and a profile
/// value that is not finite, by index.
pub fn check_run_inputs(z0: &[f64], speed_ratios: &[f64]) -> PyResult<()> {
    if let Some((k, a)) = speed_ratios
        .iter()
        .enumerate()
        .find(|(_, a)| !(a.is_finite() && **a > 0.0))
    {
        return Err(value_error(format!(
            "speed_ratios[{k}] = {a}: must be a finite number > 0"
        )));
    }
    if let Some((k, z)) = z0.iter().enumerate().find(|(_, z)| !z.is_finite()) {
        return Err(value_error(format!(
            "z0[{k}] = {z}: must be a finite number"
        )));
    }
    Ok(())
}

/// The initial profile of `analytic`'s keywords, as a library request
/// ([`ProfileRequest`]: the defaults, the rules and the refusals are the
/// library's, its fields the keywords): `profile` names the shape (any
/// case, spaces around it ignored).
pub fn profile_request(
    profile: &str,
    amplitude: Option<f64>,
    wavelength: Option<f64>,
    bump_length: Option<f64>,
    position: Option<f64>,
) -> PyResult<ProfileRequest> {
    let shapes = [
        ProfileShape::Impulse,
        ProfileShape::Step,
        ProfileShape::Sine,
        ProfileShape::Bump,
    ];
    let name = profile.trim().to_ascii_lowercase();
    let Some(shape) = shapes.into_iter().find(|s| s.name() == name) else {
        return Err(value_error(format!(
            "profile = {profile:?}: must be one of {}",
            shapes.map(ProfileShape::name).join(", ")
        )));
    };
    Ok(ProfileRequest {
        shape,
        amplitude,
        wavelength,
        bump_length,
        position,
    })
}

/// The analytic solution at `x`: z, the point errors, the error estimate,
/// the precision used and the delta coefficient (the keys of `analytic
/// --format json`).
pub struct Analytic {
    pub passes: usize,
    pub precision: &'static str,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub error_estimate: f64,
    pub point_error: Vec<f64>,
    pub delta_coefficient: Option<f64>,
}

/// The profile after the passes at `speed_ratios`, by the residues of
/// W(s) Z_0(s) (eq 14-29), at the positions `x` (m).
pub fn analytic(
    py: Python<'_>,
    model: &PyModel,
    profile: &ProfileRequest,
    speed_ratios: &[f64],
    x: &[f64],
    tolerance: f64,
    precision: &str,
) -> PyResult<Analytic> {
    profile.check_flags().map_err(py_err)?;
    let initial = profile.initial_profile().map_err(py_err)?;
    let precision = match precision
        .trim()
        .to_ascii_lowercase()
        .replace('_', "-")
        .as_str()
    {
        "auto" => None,
        "double" => Some(Precision::Double),
        "double-double" => Some(Precision::DoubleDouble),
        _ => {
            return Err(value_error(format!(
                "precision = {precision:?}: must be auto, double or double-double"
            )));
        }
    };
    let work = corrugation::estimate::analytic(
        model.inner.sections().len(),
        speed_ratios,
        x.len(),
        precision,
    );
    let what = format!(
        "the analytic solution ({} passes, {} positions)",
        speed_ratios.len(),
        x.len()
    );
    crate::errors::within_memory(&what, work)?;
    let options = AnalyticOptions {
        relative_tolerance: tolerance,
        precision,
        ..AnalyticOptions::default()
    };
    let (m, speeds, xs) = (model.inner.clone(), speed_ratios.to_vec(), x.to_vec());
    let r = interruptible(py, None, move || {
        AnalyticSolution::with_options(&m, &speeds, initial, options)?.profile_at(&xs)
    })?
    .map_err(py_err)?;
    Ok(Analytic {
        passes: r.passes,
        precision: r.precision_used.name(),
        x: r.x,
        z: r.z,
        error_estimate: r.error_estimate,
        point_error: r.point_error,
        delta_coefficient: r.delta_coefficient,
    })
}

/// The speed policy with the least peak growth within the limits of
/// `flags` on `source`, alone or under `train` (a track only): the one
/// path of every front end ([`PolicyRequest`]: a modal or fitted model's
/// minimax linear program, verified on a fine grid and compared with the
/// conventional distributions; a track's cutting-plane loop on its pass
/// transfer), the document of `optimize --format json` with its keys in
/// the command line's order.
pub fn optimize<'py>(
    py: Python<'py>,
    source: Source,
    flags: &PolicyFlags,
    train: Option<Train>,
) -> PyResult<Bound<'py, PyAny>> {
    let request = PolicyRequest::new(source, flags).map_err(|e| pass_err(e, None))?;
    let doc = interruptible(py, None, move || request.run(train.as_ref(), &mut |_| {}))?
        .map_err(|e| pass_err(e, None))?;
    report_to_py(py, &doc)
}
