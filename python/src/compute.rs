//! `response`, `simulate`, `analytic` and `optimize`: the library's
//! functions behind the commands of the same names, with the command
//! line's rules on their keywords.

use corrugation::analytic::{AnalyticOptions, AnalyticSolution, InitialProfile, Precision};
use corrugation::multipass::{
    self, CancelFlag, Ending, SimulationError, SimulationOptions, SimulationRequest, true_profile,
};
use corrugation::optimize::{PolicyFlags, assess, settings_from};
use corrugation::pass::PassTransfer;
use pyo3::prelude::*;

use crate::errors::{py_err, py_err_in, value_error};
use crate::model::PyModel;
use crate::run::interruptible;

/// ln|A(i w; a)| of eq (8) at each frequency (Hz, at mean speed) for a
/// pass at speed ratio `a`: exact in all modes, or the paper's
/// independent-mode form, eq (11).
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
    let out: Vec<f64> = py.detach(|| {
        frequency_hz
            .iter()
            .map(|&f| {
                let w = std::f64::consts::TAU * f;
                if independent_modes {
                    tf.log_gain_independent(w, speed_ratio)
                } else {
                    tf.log_gain(w, speed_ratio)
                }
            })
            .collect()
    });
    check_finite_response(&out, frequency_hz, speed_ratio)?;
    Ok(out)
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

/// Refuses a response with a value that is not finite.
pub fn check_finite_response(out: &[f64], frequency_hz: &[f64], speed_ratio: f64) -> PyResult<()> {
    if let Some(k) = out.iter().position(|g| !g.is_finite()) {
        return Err(value_error(format!(
            "ln|A| at {} Hz (speed ratio {speed_ratio}) is not a finite number; this is outside what the model evaluates",
            frequency_hz[k]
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
    if !(acceleration.is_finite() && acceleration >= 1.0) {
        return Err(value_error(format!(
            "acceleration = {acceleration}: must be a finite number >= 1"
        )));
    }
    if threads == Some(0) {
        return Err(value_error("threads = 0: give None (all cores) or >= 1"));
    }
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
    // A fitted model is the model only inside its band: every wavelength
    // the grid carries, [2 dx, N dx], at every speed ratio must stay there
    // (the request's check).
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

/// The keywords of `analytic`'s initial profile.
pub struct ProfileArgs {
    pub kind: String,
    pub amplitude: Option<f64>,
    pub wavelength: Option<f64>,
    pub bump_length: Option<f64>,
    pub position: Option<f64>,
}

impl ProfileArgs {
    /// The initial profile, with the command line's defaults and rules.
    pub fn profile(&self) -> PyResult<InitialProfile> {
        let kind = self.kind.trim().to_ascii_lowercase();
        let kinds = ["impulse", "step", "sine", "bump"];
        if !kinds.contains(&kind.as_str()) {
            return Err(value_error(format!(
                "profile = {:?}: must be one of {}",
                self.kind,
                kinds.join(", ")
            )));
        }
        for (key, given, only) in [
            ("wavelength", self.wavelength.is_some(), "sine"),
            ("bump_length", self.bump_length.is_some(), "bump"),
            ("position", self.position.is_some(), "bump"),
        ] {
            if given && kind != only {
                return Err(value_error(format!(
                    "{key} applies to profile={only:?} only, not to profile={kind:?}"
                )));
            }
        }
        let amp = self.amplitude;
        if let Some(a) = amp
            && !a.is_finite()
        {
            return Err(value_error(format!(
                "amplitude = {a}: must be a finite number"
            )));
        }
        let wavelength = self.wavelength.unwrap_or(0.025);
        if !(wavelength.is_finite() && wavelength > 0.0) {
            return Err(value_error(format!(
                "wavelength = {wavelength}: must be a finite number of metres > 0"
            )));
        }
        let length = self.bump_length.unwrap_or(1e-3);
        if !(length.is_finite() && length > 0.0) {
            return Err(value_error(format!(
                "bump_length = {length}: must be a finite number of metres > 0"
            )));
        }
        let position = self.position.unwrap_or(0.0);
        if !position.is_finite() {
            return Err(value_error(format!(
                "position = {position}: must be a finite number of metres"
            )));
        }
        Ok(match kind.as_str() {
            "impulse" => InitialProfile::Impulse {
                area: amp.unwrap_or(1.0),
            },
            "step" => InitialProfile::Step {
                height: amp.unwrap_or(1e-7),
            },
            "sine" => InitialProfile::Sine {
                amplitude: amp.unwrap_or(1e-9),
                wavelength,
            },
            _ => InitialProfile::Bump {
                length,
                height: amp.unwrap_or(1e-6),
                position,
            },
        })
    }

    /// The profile's name as the document gives it.
    pub fn name(&self) -> String {
        self.kind.trim().to_ascii_lowercase()
    }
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
    profile: &ProfileArgs,
    speed_ratios: &[f64],
    x: &[f64],
    tolerance: f64,
    precision: &str,
) -> PyResult<Analytic> {
    let initial = profile.profile()?;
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

/// The speed policy with the least peak growth within the limits (a
/// minimax linear program, verified on a fine grid), compared with the
/// conventional distributions: the document of `optimize --format json`.
pub fn optimize(
    py: Python<'_>,
    model: &PyModel,
    flags: PolicyFlags,
) -> PyResult<serde_json::Value> {
    let (limits, settings) = settings_from(&flags).map_err(py_err)?;
    let m = model.inner.clone();
    let a = interruptible(py, None, move || assess(&m, &limits, &settings))?.map_err(py_err)?;
    Ok(a.to_value())
}
