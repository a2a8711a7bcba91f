//! `growth` and `sweep`: G_r = max_w exp(E[ln|A(i w; x)|]) - 1 under a
//! speed distribution (eq 12-13, 33-34) and against the spread of speeds
//! (figs 9, 11-13). The keyword arguments are the command line's flags and
//! are checked by the same rules; the documents are the library's
//! (`corrugation::growth::report`), so the keys and the numbers are those
//! of `corrugation growth --format json` and `corrugation sweep`.

use std::path::PathBuf;

use corrugation::formats::{SpeedUnit, parse_speed_log};
use corrugation::growth::SpreadMeasure;
use corrugation::growth::build::{PassError, PassInput, PassOptions, prepare};
use corrugation::growth::report::sweep_values;
use corrugation::growth::request::{
    ChosenDistribution, DistName, DistributionError, DistributionRequest, MEAN_SPEED_WARNING,
    SweepRange,
};
use corrugation::growth::source::{Source, SourceKind};
use corrugation::speed::Family;
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;

use crate::convert::report_to_py;
use crate::errors::{py_err, py_err_in, read_text, value_error, within_memory};
use crate::model::PyModel;
use crate::run::{interruptible, released};

/// Time of one growth rate under a spread of speeds given by its family
/// (not an observed log), seconds per mode, rounded up: a normal spread
/// takes 0.16 ms with 2 modes, uniform 0.09 ms (release build, 2-core
/// development machine; the command line's sweep budget uses the same).
const GROWTH_SECONDS_PER_MODE: f64 = 1e-4;

/// Work estimated to take at most this long runs on the calling thread
/// ([`released`]): a Ctrl-C then waits at most this long for the call to
/// return; longer work goes to a pool thread that the caller watches
/// ([`interruptible`]).
const SHORT_CALL_SECONDS: f64 = 0.02;

/// A refusal of the library's pass builder ([`prepare`]) as a Python
/// exception: the fields as keywords, the input it is about named where a
/// keyword names it (`speeds`, `train`; `spread` in front of a refusal
/// under the distribution, where a sweep names its maximum).
pub fn pass_err(e: PassError, spread: Option<&str>) -> PyErr {
    let (input, error) = match e {
        PassError::DampingScale(e) => return value_error(e.message("damping_scale", "model")),
        PassError::At { input, error } => (input, error),
    };
    match (input, spread) {
        (PassInput::Observed, _) => py_err_in("speeds", error),
        (PassInput::Train, _) => py_err_in("train", error),
        (PassInput::Distribution, Some(r)) => py_err_in(r, error),
        (
            PassInput::Request | PassInput::Distribution | PassInput::Source | PassInput::Analysis,
            _,
        ) => py_err(error),
    }
}

/// The keyword arguments that choose the distribution of `growth`.
pub struct DistArgs {
    pub dist: String,
    pub std: Option<f64>,
    pub width95: Option<f64>,
    pub lower: Option<f64>,
    pub mode: Option<f64>,
    pub upper: Option<f64>,
    pub speeds_log: Option<PathBuf>,
    pub speed_unit: Option<String>,
    pub speeds: Option<Vec<f64>>,
}

fn family_of(name: &str) -> Option<Family> {
    name.parse::<DistName>().ok().and_then(DistName::family)
}

/// The Python exception of a refused distribution request (the library's
/// messages name the fields, which are the keywords).
fn dist_err(e: DistributionError) -> PyErr {
    value_error(e.to_string())
}

impl DistArgs {
    fn canonical(&self) -> PyResult<DistName> {
        let d = self.dist.trim().to_ascii_lowercase().replace('_', "-");
        d.parse::<DistName>().map_err(|_| {
            let names: Vec<&str> = DistName::ALL.iter().map(|d| d.name()).collect();
            value_error(format!(
                "dist = {:?}: must be one of {}",
                self.dist,
                names.join(", ")
            ))
        })
    }

    /// The distribution (the library's rules,
    /// [`corrugation::growth::request::DistributionRequest`]); an
    /// empirical one reads `speeds_log` or takes `speeds`, and warns
    /// where the observed mean is far from the model's `mean_speed` (m/s).
    pub fn choose(
        &self,
        py: Python<'_>,
        mean_speed: f64,
    ) -> PyResult<(DistName, ChosenDistribution)> {
        let name = self.canonical()?;
        let request = DistributionRequest {
            dist: name,
            std: self.std,
            width95: self.width95,
            lower: self.lower,
            mode: self.mode,
            upper: self.upper,
            observed: self.speeds_log.is_some()
                || self.speeds.is_some()
                || self.speed_unit.is_some(),
        };
        if name != DistName::Empirical {
            let dist = request.distribution().map_err(dist_err)?;
            let chosen = ChosenDistribution {
                dist,
                observed_mean_speed: None,
                speeds_count: None,
            };
            return Ok((name, chosen));
        }
        request.check().map_err(dist_err)?;
        let (speeds, source) = self.observed_speeds()?;
        let chosen = request
            .empirical(&speeds)
            .map_err(|e| value_error(format!("{source}: {e}")))?;
        let rel = chosen
            .observed_mean_speed
            .map(|mean| (mean / mean_speed - 1.0, mean));
        if let Some((rel, mean)) = rel.filter(|(r, _)| r.abs() > MEAN_SPEED_WARNING) {
            let msg = format!(
                "{source}: mean observed speed {mean:.3} m/s differs by {:+.1} % from the model's mean_speed {:.3} m/s; using the observed mean",
                100.0 * rel,
                mean_speed
            );
            PyErr::warn(
                py,
                &py.get_type::<PyUserWarning>(),
                &std::ffi::CString::new(msg).unwrap_or_default(),
                2,
            )?;
        }
        Ok((name, chosen))
    }

    /// The observed speeds (m/s) of `speeds_log` or `speeds`, and their
    /// name for messages.
    fn observed_speeds(&self) -> PyResult<(Vec<f64>, String)> {
        match (&self.speeds_log, &self.speeds) {
            (Some(log), None) => {
                let unit = self
                    .speed_unit
                    .as_deref()
                    .map(|u| {
                        u.parse::<SpeedUnit>()
                            .map_err(|e| py_err_in("speed_unit", e))
                    })
                    .transpose()?;
                let at = log.display().to_string();
                let v = parse_speed_log(&read_text(log)?, unit).map_err(|e| py_err_in(&at, e))?;
                Ok((v, at))
            }
            (None, Some(v)) => {
                if self.speed_unit.is_some() {
                    return Err(value_error(
                        "speed_unit applies to speeds_log; speeds are in m/s",
                    ));
                }
                Ok((v.clone(), "speeds".to_string()))
            }
            (Some(_), Some(_)) => Err(value_error("give one of speeds_log and speeds, not both")),
            (None, None) => Err(value_error(
                "dist='empirical' needs speeds_log=PATH or speeds=ARRAY (m/s)",
            )),
        }
    }
}

/// The growth document of `source` under the distribution of `args` with
/// the options of the request, prepared by the library ([`prepare`]): the
/// one path of `growth` on a `Model` and on a `PhysicalModel`.
pub fn growth_of(
    py: Python<'_>,
    source: Source,
    args: &DistArgs,
    options: PassOptions,
) -> PyResult<Py<PyAny>> {
    let builder = prepare(source, options).map_err(|e| pass_err(e, None))?;
    let (name, chosen) = args.choose(py, builder.mean_speed())?;
    let prepared = builder
        .growth(name, &chosen)
        .map_err(|e| pass_err(e, None))?;
    let modes = prepared.model().map(|m| m.modes().len());
    let short = name != DistName::Empirical
        && modes.is_some_and(|n| GROWTH_SECONDS_PER_MODE * n as f64 <= SHORT_CALL_SECONDS);
    let work = move || prepared.growth_report(&chosen.dist);
    let report = if short {
        released(py, work)
    } else {
        interruptible(py, None, work)
    }?
    .map_err(|e| pass_err(e, None))?;
    Ok(report_to_py(py, &report)?.unbind())
}

/// The growth document of `model` under the distribution of `args`.
pub fn growth_dict(
    py: Python<'_>,
    model: &PyModel,
    args: &DistArgs,
    damping_scale: f64,
    independent_modes: bool,
) -> PyResult<Py<PyAny>> {
    let options = PassOptions {
        damping_scale,
        independent_modes,
        ..PassOptions::default()
    };
    growth_of(py, Source::Model(model.inner.clone()), args, options)
}

/// The abscissa of a sweep from its keywords ([`SweepRange`]: what the
/// points cannot show, and a first or last point the family refuses, are
/// refused naming the keywords): its measure, maximum and keyword.
pub fn sweep_range(
    family: Family,
    std_max: Option<f64>,
    variance_max: Option<f64>,
    width95_max: Option<f64>,
    points: usize,
) -> PyResult<(SpreadMeasure, f64, &'static str)> {
    let range = SweepRange::new(std_max, variance_max, width95_max, points).map_err(py_err)?;
    range.check_ends(family).map_err(py_err)?;
    let key = match range.measure() {
        SpreadMeasure::Std => "std_max",
        SpreadMeasure::Variance => "variance_max",
        SpreadMeasure::Width95 => "width95_max",
    };
    Ok((range.measure(), range.max(), key))
}

/// The sweep of `family` on `source` with the options of the request,
/// prepared by the library for the widest spread ([`prepare`]): the one
/// path of `sweep` on a `Model` and on a `PhysicalModel`.
pub fn sweep_of(
    py: Python<'_>,
    source: Source,
    family: Family,
    (measure, max, key): (SpreadMeasure, f64, &'static str),
    points: usize,
    options: PassOptions,
) -> PyResult<Py<PyAny>> {
    let at_max = format!("{key} = {max:?}");
    // The spreads' checks before the memory check, their values after it.
    sweep_values(family, max, 2).map_err(|e| py_err_in(&at_max, e))?;
    let named = move |e| pass_err(e, Some(&format!("{key} = {max:?}")));
    let prepared = prepare(source, options)
        .and_then(|b| b.sweep(family, measure, max))
        .map_err(named)?;
    // One thread: the memory does not depend on it (only the memory is checked).
    let work = corrugation::estimate::sweep_of(&prepared, points, 1);
    let on = if prepared.kind() == SourceKind::Track {
        " on the track"
    } else {
        ""
    };
    within_memory(&format!("the sweep of {points} points{on}"), work)?;
    let values = sweep_values(family, max, points).map_err(|e| py_err_in(&at_max, e))?;
    let report = interruptible(py, None, move || {
        let pass = prepared.pass()?;
        prepared.report_sweep(pass.as_ref(), family, measure, &values)
    })?
    .map_err(named)?;
    Ok(report_to_py(py, &report)?.unbind())
}

/// The sweep document of `model`.
#[allow(clippy::too_many_arguments)]
pub fn sweep_dict(
    py: Python<'_>,
    model: &PyModel,
    dist: &str,
    std_max: Option<f64>,
    variance_max: Option<f64>,
    width95_max: Option<f64>,
    points: usize,
    damping_scale: f64,
    independent_modes: bool,
) -> PyResult<Py<PyAny>> {
    let family = match family_of(&dist.trim().to_ascii_lowercase()) {
        Some(f) if f != Family::Constant => f,
        _ => {
            return Err(value_error(format!(
                "dist = {dist:?}: must be one of normal, uniform, triangular"
            )));
        }
    };
    let range = sweep_range(family, std_max, variance_max, width95_max, points)?;
    let options = PassOptions {
        damping_scale,
        independent_modes,
        ..PassOptions::default()
    };
    sweep_of(
        py,
        Source::Model(model.inner.clone()),
        family,
        range,
        points,
        options,
    )
}
