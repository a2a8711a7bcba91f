//! `corrugation.Track`, `receptance` and `track_summary`: the rail's
//! vertical receptance G (m/N, e^{i w t}) of a track file (a Timoshenko
//! rail on continuous or discrete supports, or a measured receptance;
//! docs/formats.md, "Track file"), and the track's characteristic
//! frequencies found on it (the document of `corrugation receptance
//! --summary`). The library's rules and numbers
//! (`corrugation::track::spec`, `corrugation::track::summary`).

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use corrugation::Error;
use corrugation::plausible::Plausibility;
use corrugation::track::spec::{ContactPosition, RailDynamics, TrackFile, TrackSpec};
use corrugation::track::summary::{check_grid, frequency_grid, summarise};
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString, PyTuple};

use crate::convert::report_to_py;
use crate::errors::{py_err, py_err_in, read_text, value_error, within_memory};

/// A track: its dynamics (modelled or measured) and the contact position
/// in the bay. Immutable; pickles bit for bit (through the texts it was
/// read from).
#[pyclass(module = "corrugation._corrugation", name = "Track", frozen)]
pub struct PyTrack {
    pub spec: TrackSpec,
    /// The track TOML and the measured CSV it names, as read.
    texts: (String, Option<String>),
    /// Loaded with `allow_implausible=True` (kept for the pickle).
    allow: bool,
}

/// The track of the TOML `text` whose measured CSV (if any) is relative
/// to `base`; `label` names the TOML in errors.
/// With `allow`, values outside their plausible range are kept, each with
/// a `UserWarning` (docs/formats.md, "Plausible ranges").
fn build(text: String, base: &Path, label: Option<&str>, allow: bool) -> PyResult<PyTrack> {
    let at = |e: Error| match label {
        Some(l) => py_err_in(l, e),
        None => py_err(e),
    };
    let file = TrackFile::from_toml_str(&text).map_err(at)?;
    let csv_path = match (file.support.as_str(), file.measured_path()) {
        ("measured", Some(p)) => Some(base.join(p)),
        _ => None,
    };
    let csv = csv_path.as_deref().map(read_text).transpose()?;
    let mut plausibility = Plausibility::new(allow);
    let spec = file
        .into_spec_with(csv.as_deref(), &mut plausibility)
        .map_err(|e| match &csv_path {
            Some(p) if matches!(e, Error::Line { .. } | Error::Parse { .. }) => {
                py_err_in(&p.display().to_string(), e)
            }
            _ => at(e),
        })?;
    crate::errors::warn_implausible(&plausibility)?;
    Ok(PyTrack {
        spec,
        texts: (text, csv),
        allow,
    })
}

#[pymethods]
impl PyTrack {
    /// The track from a track TOML file (docs/formats.md, "Track file");
    /// `measured = "file.csv"` is relative to the file's folder.
    /// `allow_implausible=True` keeps values outside their plausible range
    /// with a `UserWarning`.
    #[staticmethod]
    #[pyo3(signature = (path, allow_implausible = false))]
    fn load(path: PathBuf, allow_implausible: bool) -> PyResult<Self> {
        let text = read_text(&path)?;
        let base = path.parent().unwrap_or(Path::new(""));
        build(
            text,
            base,
            Some(&path.display().to_string()),
            allow_implausible,
        )
    }

    /// The track from the text of a track TOML; `measured = "file.csv"` is
    /// relative to `base_dir` (default: the working folder).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None, allow_implausible = false))]
    fn from_toml(
        text: String,
        base_dir: Option<PathBuf>,
        allow_implausible: bool,
    ) -> PyResult<Self> {
        build(text, &base_dir.unwrap_or_default(), None, allow_implausible)
    }

    /// "continuous", "discrete" or "measured".
    #[getter]
    fn support(&self) -> &'static str {
        self.spec.support_name()
    }

    /// The contact position past a sleeper, m (None for a measured
    /// receptance).
    #[getter]
    fn position_m(&self) -> PyResult<Option<f64>> {
        self.spec.load_position(None).map_err(py_err)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.spec == other.spec
    }

    fn __repr__(&self) -> String {
        format!("Track(support={:?})", self.spec.support_name())
    }

    /// Pickles as the texts it was read from.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let t = slf.get();
        let rebuild = py
            .import("corrugation._corrugation")?
            .getattr("_track_from_texts")?;
        PyTuple::new(
            py,
            [
                rebuild,
                PyTuple::new(
                    py,
                    [
                        t.texts.0.clone().into_pyobject(py)?.into_any(),
                        t.texts.1.clone().into_pyobject(py)?.into_any(),
                        PyBool::new(py, t.allow).to_owned().into_any(),
                    ],
                )?
                .into_any(),
            ],
        )
    }
}

/// Rebuilds a pickled track from its texts.
#[pyfunction]
#[pyo3(signature = (text, csv, allow_implausible = false))]
pub fn _track_from_texts(
    text: String,
    csv: Option<String>,
    allow_implausible: bool,
) -> PyResult<PyTrack> {
    let given = RefCell::new(csv);
    let read = |_: &str| {
        given
            .borrow_mut()
            .take()
            .ok_or_else(|| Error::refused("measured: the pickled track lacks its CSV"))
    };
    let mut p = Plausibility::new(allow_implausible);
    let spec = TrackSpec::from_toml_str_with(&text, read, &mut p).map_err(py_err)?;
    let csv = given.into_inner();
    Ok(PyTrack {
        spec,
        texts: (text, csv),
        allow: allow_implausible,
    })
}

/// `position`: None (the track's contact position), "sleeper",
/// "midspan", or metres past a sleeper.
fn position_of(position: Option<&Bound<'_, PyAny>>) -> PyResult<Option<ContactPosition>> {
    let Some(p) = position else {
        return Ok(None);
    };
    let text = if p.is_instance_of::<PyString>() {
        p.extract::<String>()?
    } else if !p.is_instance_of::<PyBool>()
        && (p.is_instance_of::<PyFloat>() || p.is_instance_of::<PyInt>())
    {
        // the shortest text that reads back to the same double
        format!("{:?}", p.extract::<f64>()?)
    } else {
        return Err(value_error(format!(
            "position = {}: must be \"sleeper\", \"midspan\" or metres past a sleeper",
            p.repr()?
        )));
    };
    text.parse::<ContactPosition>().map(Some).map_err(py_err)
}

/// The receptance at each frequency (Hz), m/N.
pub fn receptance<'py>(
    py: Python<'py>,
    track: &PyTrack,
    frequency_hz: &[f64],
    position: Option<&Bound<'py, PyAny>>,
    distance: f64,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let position = position_of(position)?;
    if let Some((k, f)) = frequency_hz
        .iter()
        .enumerate()
        .find(|(_, f)| !(f.is_finite() && **f >= 0.0))
    {
        return Err(value_error(format!(
            "frequency_hz[{k}] = {f}: must be a finite number >= 0"
        )));
    }
    let spec = &track.spec;
    let g = py
        .detach(|| spec.receptances(position, distance, frequency_hz))
        .map_err(py_err)?;
    Ok(PyArray1::from_vec(py, g))
}

/// The summary document of `corrugation receptance --summary` on the
/// frequency grid of `fmin`, `fmax`, `points`, `log`.
#[allow(clippy::too_many_arguments)]
pub fn track_summary<'py>(
    py: Python<'py>,
    track: &PyTrack,
    fmin: f64,
    fmax: f64,
    points: usize,
    log: bool,
    decay: bool,
    position: Option<&Bound<'py, PyAny>>,
    distance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let position = position_of(position)?;
    check_grid(fmin, fmax, points, log).map_err(py_err)?;
    let spec = &track.spec;
    let modelled = matches!(spec.dynamics, RailDynamics::Modelled(_));
    let work = corrugation::estimate::receptance(points, 3 + usize::from(decay), modelled);
    within_memory(&format!("track_summary at {points} frequencies"), work)?;
    let s = py
        .detach(|| {
            let freqs = frequency_grid(fmin, fmax, points, log);
            // the band, position and distance checked as the receptance checks them
            spec.receptances(position, distance, &freqs[..1])?;
            spec.receptances(position, distance, &freqs[freqs.len() - 1..])?;
            summarise(spec, position, distance, &freqs, decay)
        })
        .map_err(py_err)?;
    report_to_py(py, &s)
}
