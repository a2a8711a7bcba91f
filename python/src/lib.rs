//! Python bindings of the `corrugation` library: the module
//! `corrugation._corrugation`, wrapped by the package `corrugation`
//! (python/corrugation). Every function states the library's request the
//! command of the same name states (its rules and refusals the library's,
//! their typed fields the keywords) and calls the same library function,
//! the GIL released while it computes, and Ctrl-C honoured (see [`run`]).

mod compute;
mod convert;
mod errors;
mod model;
mod moving;
mod physical;
mod pyser;
mod rates;
mod run;
mod site;
mod track;
mod train;

use std::path::PathBuf;

use corrugation::optimize::PolicyFlags;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use convert::{array, slice, to_py};
use model::PyModel;
use physical::PyPhysical;

/// ln|A(i w; a)| of eq (8) at the frequencies `frequency_hz` (Hz at mean
/// speed, 1-D float64), for a pass at speed ratio `speed_ratio`.
#[pyfunction]
#[pyo3(signature = (model, frequency_hz, speed_ratio = 1.0, independent_modes = false))]
fn response<'py>(
    py: Python<'py>,
    model: &PyModel,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    speed_ratio: f64,
    independent_modes: bool,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let f = slice(&frequency_hz, "frequency_hz")?;
    let v = compute::response(py, model, f, speed_ratio, independent_modes)?;
    Ok(array(py, v))
}

/// G_r under a speed distribution (eq 33-34): the document of
/// `corrugation growth --format json`.
#[pyfunction]
#[pyo3(signature = (model, dist, std = None, width95 = None, lower = None, mode = None,
    upper = None, damping_scale = 1.0, independent_modes = false, speeds_log = None,
    speed_unit = None, speeds = None))]
#[allow(clippy::too_many_arguments)]
fn growth(
    py: Python<'_>,
    model: &PyModel,
    dist: String,
    std: Option<f64>,
    width95: Option<f64>,
    lower: Option<f64>,
    mode: Option<f64>,
    upper: Option<f64>,
    damping_scale: f64,
    independent_modes: bool,
    speeds_log: Option<PathBuf>,
    speed_unit: Option<String>,
    speeds: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<Py<PyAny>> {
    let speeds = speeds
        .as_ref()
        .map(|a| slice(a, "speeds").map(<[f64]>::to_vec))
        .transpose()?;
    let args = rates::DistArgs {
        dist,
        std,
        width95,
        lower,
        mode,
        upper,
        speeds_log,
        speed_unit,
        speeds,
    };
    rates::growth_dict(py, model, &args, damping_scale, independent_modes)
}

/// G_r against the spread of speeds (figs 9, 11-13): the document of
/// `corrugation sweep --format json`.
#[pyfunction]
#[pyo3(signature = (model, dist, std_max = None, variance_max = None, width95_max = None,
    points = 41, damping_scale = 1.0, independent_modes = false))]
#[allow(clippy::too_many_arguments)]
fn sweep(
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
    rates::sweep_dict(
        py,
        model,
        dist,
        std_max,
        variance_max,
        width95_max,
        points,
        damping_scale,
        independent_modes,
    )
}

/// The profile after the passes (time-domain simulation, eq 1 + eq 4 per
/// pass), m.
#[pyfunction]
#[pyo3(signature = (model, z0, dx, speed_ratios, acceleration = 1.0, threads = None))]
fn simulate<'py>(
    py: Python<'py>,
    model: &PyModel,
    z0: PyReadonlyArray1<'py, f64>,
    dx: f64,
    speed_ratios: PyReadonlyArray1<'py, f64>,
    acceleration: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let z = slice(&z0, "z0")?;
    let s = slice(&speed_ratios, "speed_ratios")?;
    let v = compute::simulate(py, model, z, dx, s, acceleration, threads)?;
    Ok(array(py, v))
}

/// The analytic profile after the passes (residues, eq 14-29) at `x`:
/// the keys of `corrugation analytic --format json` as a dict.
#[pyfunction]
#[pyo3(signature = (model, profile, speed_ratios, x, amplitude = None, wavelength = None,
    bump_length = None, position = None, tolerance = 1e-8, precision = "auto"))]
#[allow(clippy::too_many_arguments)]
fn analytic<'py>(
    py: Python<'py>,
    model: &PyModel,
    profile: String,
    speed_ratios: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
    amplitude: Option<f64>,
    wavelength: Option<f64>,
    bump_length: Option<f64>,
    position: Option<f64>,
    tolerance: f64,
    precision: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = slice(&speed_ratios, "speed_ratios")?;
    let xs = slice(&x, "x")?;
    let request = compute::profile_request(&profile, amplitude, wavelength, bump_length, position)?;
    let r = compute::analytic(py, model, &request, s, xs, tolerance, precision)?;
    let d = PyDict::new(py);
    d.set_item("profile", request.shape.name())?;
    d.set_item("passes", r.passes)?;
    d.set_item("precision", r.precision)?;
    d.set_item("x", array(py, r.x))?;
    d.set_item("z", array(py, r.z))?;
    d.set_item("error_estimate", r.error_estimate)?;
    d.set_item("point_error", array(py, r.point_error))?;
    if let Some(c) = r.delta_coefficient {
        d.set_item("delta_coefficient", c)?;
    }
    // The model's form and filter, as `corrugation analytic` reports them.
    let form = if model.inner.is_fitted() {
        "sections"
    } else {
        "modes"
    };
    d.set_item("model_form", form)?;
    d.set_item("contact_filter", model.inner.filter().name())?;
    Ok(d)
}

/// The speed policy with the least growth (minimax LP): the document of
/// `corrugation optimize --format json`.
#[pyfunction]
#[pyo3(signature = (model, min_ratio, max_ratio, max_std = None, timetable = false,
    speed_precision = 0.0, robust_damping = None, robust_frequency = None, atoms = None,
    fmin = None, fmax = None, tolerance = 1e-4))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    model: &PyModel,
    min_ratio: f64,
    max_ratio: f64,
    max_std: Option<f64>,
    timetable: bool,
    speed_precision: f64,
    robust_damping: Option<(f64, f64)>,
    robust_frequency: Option<(f64, f64)>,
    atoms: Option<usize>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let flags = PolicyFlags {
        min_ratio,
        max_ratio,
        max_std,
        timetable,
        speed_precision,
        robust_damping,
        robust_frequency,
        atoms: atoms.filter(|&n| n != 0),
        tolerance,
        fmin,
        fmax,
    };
    let source = corrugation::growth::source::Source::Model(model.inner.clone());
    compute::optimize(py, source, &flags, None)
}

/// The site assessment of a site TOML: the document of `corrugation site
/// --site PATH`.
#[pyfunction]
fn assess_site(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let v = site::assess_site(py, path)?;
    to_py(py, &v)
}

/// The site assessment of a site TOML and its Markdown report: the
/// site.json and report.md of `corrugation site --site PATH --out-dir`.
#[pyfunction]
fn assess_site_report(py: Python<'_>, path: PathBuf) -> PyResult<(Bound<'_, PyAny>, String)> {
    let (v, md) = site::assess_site_report(py, path)?;
    Ok((to_py(py, &v)?, md))
}

/// `n` calls of the growth document of `model` under a normal spread of
/// `std`, in Rust: the baseline of the per-call overhead benchmark.
/// Returns the seconds per call.
#[pyfunction]
#[pyo3(signature = (track, frequency_hz, position = None, distance = 0.0))]
fn receptance<'py>(
    py: Python<'py>,
    track: &track::PyTrack,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    position: Option<Bound<'py, PyAny>>,
    distance: f64,
) -> PyResult<Bound<'py, PyArray1<numpy::Complex64>>> {
    let f = slice(&frequency_hz, "frequency_hz")?;
    track::receptance(py, track, f, position.as_ref(), distance)
}

#[pyfunction]
#[pyo3(signature = (track, fmin, fmax, points = 400, log = true, decay = false,
    position = None, distance = 0.0))]
#[allow(clippy::too_many_arguments)]
fn track_summary<'py>(
    py: Python<'py>,
    track: &track::PyTrack,
    fmin: f64,
    fmax: f64,
    points: usize,
    log: bool,
    decay: bool,
    position: Option<Bound<'py, PyAny>>,
    distance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    track::track_summary(
        py,
        track,
        fmin,
        fmax,
        points,
        log,
        decay,
        position.as_ref(),
        distance,
    )
}

#[pyfunction]
fn _bench_growth_rust(py: Python<'_>, model: &PyModel, std: f64, n: usize) -> PyResult<f64> {
    use corrugation::growth::report::{GrowthRequest, growth_report};
    use corrugation::speed::SpeedDistribution;
    let m = model.inner.clone();
    let dist = SpeedDistribution::Normal { std };
    let req = GrowthRequest::named("normal");
    let r = py.detach(move || {
        let t = std::time::Instant::now();
        for _ in 0..n {
            growth_report(&m, &dist, &req)?;
        }
        Ok::<f64, corrugation::Error>(t.elapsed().as_secs_f64() / n.max(1) as f64)
    });
    r.map_err(errors::py_err)
}

/// `n` runs of the simulation in Rust (the baseline of the simulate
/// benchmark); returns the seconds per run.
#[pyfunction]
#[pyo3(signature = (model, z0, dx, speed_ratios, acceleration, n))]
fn _bench_simulate_rust(
    py: Python<'_>,
    model: &PyModel,
    z0: PyReadonlyArray1<'_, f64>,
    dx: f64,
    speed_ratios: PyReadonlyArray1<'_, f64>,
    acceleration: f64,
    n: usize,
) -> PyResult<f64> {
    use corrugation::multipass::{SimulationOptions, simulate};
    let m = if acceleration > 1.0 {
        model
            .inner
            .accelerated(acceleration)
            .map_err(errors::py_err)?
    } else {
        model.inner.clone()
    };
    let z = slice(&z0, "z0")?;
    let s = slice(&speed_ratios, "speed_ratios")?;
    let r = py.detach(|| {
        let t = std::time::Instant::now();
        for _ in 0..n {
            simulate(&m, dx, z, s, &SimulationOptions::default())?;
        }
        Ok::<f64, corrugation::Error>(t.elapsed().as_secs_f64() / n.max(1) as f64)
    });
    r.map_err(errors::py_err)
}

/// ln|A(i w; a)| on a physical model with a track (`response --physical`).
#[pyfunction]
#[pyo3(signature = (model, frequency_hz, speed_ratio = 1.0, contact_filter = None, train = None))]
fn _track_response<'py>(
    py: Python<'py>,
    model: &PyPhysical,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    speed_ratio: f64,
    contact_filter: Option<&str>,
    train: Option<PyRef<'py, train::PyTrain>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let f = slice(&frequency_hz, "frequency_hz")?;
    let train = train.map(|t| t.train.clone());
    let v = physical::response(py, model, f, speed_ratio, contact_filter, train.as_ref())?;
    Ok(array(py, v))
}

/// The profile after the passes of the wheels rolling over the track's
/// supports (`simulate --physical FILE --moving`), m.
#[pyfunction]
#[pyo3(signature = (model, z0, dx, speed_ratios, train = None, contact = "linear",
    contact_filter = None, wavelengths = None))]
#[allow(clippy::too_many_arguments)]
fn _simulate_moving<'py>(
    py: Python<'py>,
    model: &PyPhysical,
    z0: PyReadonlyArray1<'py, f64>,
    dx: f64,
    speed_ratios: PyReadonlyArray1<'py, f64>,
    train: Option<PyRef<'py, train::PyTrain>>,
    contact: &str,
    contact_filter: Option<&str>,
    wavelengths: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let z = slice(&z0, "z0")?;
    let s = slice(&speed_ratios, "speed_ratios")?;
    let train = train.map(|t| t.train.clone());
    let args = moving::MovingArgs {
        train: train.as_ref(),
        contact,
        contact_filter,
        wavelengths,
    };
    let v = moving::simulate_moving(py, model, z, dx, s, &args)?;
    Ok(array(py, v))
}

/// The document of `growth --physical TRACK.toml --format json`.
#[pyfunction]
#[pyo3(signature = (model, dist, std = None, width95 = None, lower = None, mode = None,
    upper = None, speeds_log = None, speed_unit = None, speeds = None, contact_filter = None,
    fmin = None, fmax = None, train = None))]
#[allow(clippy::too_many_arguments)]
fn _track_growth(
    py: Python<'_>,
    model: &PyPhysical,
    dist: String,
    std: Option<f64>,
    width95: Option<f64>,
    lower: Option<f64>,
    mode: Option<f64>,
    upper: Option<f64>,
    speeds_log: Option<PathBuf>,
    speed_unit: Option<String>,
    speeds: Option<PyReadonlyArray1<'_, f64>>,
    contact_filter: Option<&str>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    train: Option<PyRef<'_, train::PyTrain>>,
) -> PyResult<Py<PyAny>> {
    let train = train.map(|t| t.train.clone());
    let speeds = speeds
        .as_ref()
        .map(|a| slice(a, "speeds").map(<[f64]>::to_vec))
        .transpose()?;
    let args = rates::DistArgs {
        dist,
        std,
        width95,
        lower,
        mode,
        upper,
        speeds_log,
        speed_unit,
        speeds,
    };
    physical::growth_dict(py, model, &args, contact_filter, (fmin, fmax), train)
}

/// The document of `sweep --physical TRACK.toml --format json`.
#[pyfunction]
#[pyo3(signature = (model, dist, std_max = None, variance_max = None, width95_max = None,
    points = 41, contact_filter = None, fmin = None, fmax = None, train = None))]
#[allow(clippy::too_many_arguments)]
fn _track_sweep(
    py: Python<'_>,
    model: &PyPhysical,
    dist: &str,
    std_max: Option<f64>,
    variance_max: Option<f64>,
    width95_max: Option<f64>,
    points: usize,
    contact_filter: Option<&str>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    train: Option<PyRef<'_, train::PyTrain>>,
) -> PyResult<Py<PyAny>> {
    let family = physical::sweep_family(dist)?;
    let spread = physical::SweepSpread {
        std_max,
        variance_max,
        width95_max,
        points,
    };
    let train = train.map(|t| t.train.clone());
    physical::sweep_dict(
        py,
        model,
        family,
        spread,
        contact_filter,
        (fmin, fmax),
        train,
    )
}

/// The document of `optimize --physical TRACK.toml --format json`.
#[pyfunction]
#[pyo3(signature = (model, min_ratio, max_ratio, max_std = None, timetable = false,
    speed_precision = 0.0, robust_damping = None, robust_frequency = None, atoms = None,
    fmin = None, fmax = None, tolerance = 1e-4, contact_filter = None, train = None))]
#[allow(clippy::too_many_arguments)]
fn _track_optimize<'py>(
    py: Python<'py>,
    model: &PyPhysical,
    min_ratio: f64,
    max_ratio: f64,
    max_std: Option<f64>,
    timetable: bool,
    speed_precision: f64,
    robust_damping: Option<(f64, f64)>,
    robust_frequency: Option<(f64, f64)>,
    atoms: Option<usize>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    tolerance: f64,
    contact_filter: Option<&str>,
    train: Option<PyRef<'py, train::PyTrain>>,
) -> PyResult<Bound<'py, PyAny>> {
    let train = train.map(|t| t.train.clone());
    let flags = PolicyFlags {
        min_ratio,
        max_ratio,
        max_std,
        timetable,
        speed_precision,
        robust_damping,
        robust_frequency,
        atoms: atoms.filter(|&n| n != 0),
        tolerance,
        fmin,
        fmax,
    };
    physical::optimize(py, model, flags, contact_filter, train)
}

/// The fitted model of a physical model with a track (`corrugation model
/// --physical TRACK.toml`).
#[pyfunction]
#[pyo3(signature = (model, fmin = 20.0, fmax = 3000.0, max_order = 40, tolerance = 1e-3,
    points = 400, contact_filter = None))]
#[allow(clippy::too_many_arguments)]
fn fit_model(
    py: Python<'_>,
    model: &PyPhysical,
    fmin: f64,
    fmax: f64,
    max_order: usize,
    tolerance: f64,
    points: usize,
    contact_filter: Option<&str>,
) -> PyResult<PyModel> {
    let args = physical::FitArgs {
        fmin,
        fmax,
        max_order,
        tolerance,
        points,
    };
    physical::fit_model(py, model, &args, contact_filter)
}

#[pymodule]
fn _corrugation(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<track::PyTrack>()?;
    m.add_class::<PyPhysical>()?;
    m.add_class::<train::PyTrain>()?;
    m.add_function(wrap_pyfunction!(physical::_physical_from_texts, m)?)?;
    m.add_function(wrap_pyfunction!(_track_response, m)?)?;
    m.add_function(wrap_pyfunction!(_simulate_moving, m)?)?;
    m.add_function(wrap_pyfunction!(_track_growth, m)?)?;
    m.add_function(wrap_pyfunction!(_track_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(_track_optimize, m)?)?;
    m.add_function(wrap_pyfunction!(fit_model, m)?)?;
    m.add_function(wrap_pyfunction!(receptance, m)?)?;
    m.add_function(wrap_pyfunction!(track_summary, m)?)?;
    m.add_function(wrap_pyfunction!(track::_track_from_texts, m)?)?;
    m.add_function(wrap_pyfunction!(response, m)?)?;
    m.add_function(wrap_pyfunction!(growth, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(analytic, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(assess_site, m)?)?;
    m.add_function(wrap_pyfunction!(assess_site_report, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_growth_rust, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_simulate_rust, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
