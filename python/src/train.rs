//! `corrugation.Train`: the wheels of a train on one rail (docs/formats.md,
//! "Train file"), for the `train=` keyword of `response`, `growth`, `sweep`
//! and `optimize` on a `PhysicalModel` with a track. The library's rules
//! (`corrugation::train`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use corrugation::plausible::Plausibility;
use corrugation::train::Train;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyTuple};

use crate::errors::{py_err, py_err_in, read_text};

/// A train: its wheels' offsets behind the first (m) and their loads and
/// masses where given. Immutable; pickles through its text.
#[pyclass(module = "corrugation._corrugation", name = "Train", frozen)]
pub struct PyTrain {
    pub train: Train,
    text: String,
    allow: bool,
    /// The wheels' measured-receptance CSVs (path as named, text).
    csvs: Vec<(String, String)>,
}

/// The train of `text`, each wheel's `wheel_receptance` CSV read relative
/// to `dir` (the file's folder; the working directory for a text) or taken
/// from `csvs` (path as named, text) where given there.
fn build(
    text: String,
    label: Option<&str>,
    allow: bool,
    dir: &Path,
    mut csvs: Vec<(String, String)>,
) -> PyResult<PyTrain> {
    let mut p = Plausibility::new(allow);
    let at = |e| match label {
        Some(l) => py_err_in(l, e),
        None => py_err(e),
    };
    let train = Train::from_toml_str(&text, &mut p).map_err(at)?;
    for f in train.files_named() {
        if !csvs.iter().any(|(path, _)| *path == f) {
            let csv = read_text(&dir.join(&f))?;
            csvs.push((f, csv));
        }
    }
    let train = train.with_wheel_receptances(&csvs, &mut p).map_err(at)?;
    crate::errors::warn_implausible(&p)?;
    Ok(PyTrain {
        train,
        text,
        allow,
        csvs,
    })
}

#[pymethods]
impl PyTrain {
    /// The train of a train TOML file. `allow_implausible=True` keeps
    /// values outside their plausible range with a `UserWarning`.
    #[staticmethod]
    #[pyo3(signature = (path, allow_implausible = false))]
    fn load(path: PathBuf, allow_implausible: bool) -> PyResult<Self> {
        let text = read_text(&path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let label = path.display().to_string();
        build(text, Some(&label), allow_implausible, dir, Vec::new())
    }

    /// The train of the text of a train TOML; a wheel's `wheel_receptance`
    /// is taken from `wheel_receptances` (a dict: the path as the TOML
    /// names it -> the CSV's text) or read relative to `base_dir` (default
    /// the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, allow_implausible = false, base_dir = None, wheel_receptances = None))]
    fn from_toml(
        text: String,
        allow_implausible: bool,
        base_dir: Option<PathBuf>,
        wheel_receptances: Option<BTreeMap<String, String>>,
    ) -> PyResult<Self> {
        let csvs = wheel_receptances.unwrap_or_default().into_iter().collect();
        let dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
        build(text, None, allow_implausible, &dir, csvs)
    }

    /// The offsets s_j of the wheels behind the first, m.
    #[getter]
    fn offsets(&self) -> Vec<f64> {
        self.train.offsets()
    }

    /// The label, if the file gives one.
    #[getter]
    fn name(&self) -> Option<String> {
        self.train.name().map(str::to_string)
    }

    fn __len__(&self) -> usize {
        self.train.len()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.train == other.train
    }

    fn __repr__(&self) -> String {
        format!("Train(offsets={:?})", self.train.offsets())
    }

    /// Pickles as the text it was read from.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let t = slf.get();
        let rebuild = py
            .import("corrugation._corrugation")?
            .getattr("Train")?
            .getattr("from_toml")?;
        let args = PyTuple::new(
            py,
            [
                t.text.clone().into_pyobject(py)?.into_any(),
                PyBool::new(py, t.allow).to_owned().into_any(),
                py.None().into_bound(py),
                t.csvs
                    .iter()
                    .cloned()
                    .collect::<BTreeMap<String, String>>()
                    .into_pyobject(py)?
                    .into_any(),
            ],
        )?;
        PyTuple::new(py, [rebuild, args.into_any()])
    }
}
