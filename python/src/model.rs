//! `corrugation.Model`: the modal model of eq (1)-(9) (modes, contact
//! stiffness k_c, wear gain K_b), from a preset, a modal-model TOML or
//! physical parameters (Hertz contact, lumped modes, frictional-work wear).

use std::path::PathBuf;

use corrugation::ModalModel;
use corrugation::model_document::{ModelDocument, fitted_document, sections_value};
use corrugation::physical::{self, PhysicalParameters};
use corrugation::plausible::Plausibility;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::report_to_py;
use crate::errors::{py_err, py_err_in, read_text, value_error};

/// The modal model of the feedback loop: wheel/rail modes (eq 1-3), the
/// linearised Hertz contact stiffness k_c (N/m) and the wear gain K_b per
/// pass (eq 4-6), with the mean speed V (m/s) that maps frequency to
/// wavelength. Immutable; pickles bit for bit (through its TOML, whose
/// numbers read back to the same doubles).
#[pyclass(module = "corrugation._corrugation", name = "Model", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyModel {
    pub inner: ModalModel,
}

impl PyModel {
    pub fn new(inner: ModalModel) -> Self {
        PyModel { inner }
    }
}

#[pymethods]
impl PyModel {
    /// A built-in physical preset derived to the modal model: `table1`,
    /// the paper's Table 1 with the assumptions of docs/model.md (contact
    /// mode 297.57 Hz, damping ratio 0.0021, K_b = 1.985e-7 per pass).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let params = physical::preset(name).ok_or_else(|| {
            value_error(format!(
                "preset {name:?}: unknown preset (known: {})",
                physical::PRESET_NAMES.join(", ")
            ))
        })?;
        let d = physical::derive(&params).map_err(|e| py_err_in(&format!("preset {name}"), e))?;
        Ok(PyModel::new(d.model))
    }

    /// The model from the text of a modal-model TOML (the form every
    /// `--model` option of the command line reads; docs/formats.md).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        ModalModel::from_toml_str(text)
            .map(PyModel::new)
            .map_err(py_err)
    }

    /// The model from a modal-model TOML file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = read_text(&path)?;
        ModalModel::from_toml_str(&text)
            .map(PyModel::new)
            .map_err(|e| py_err_in(&path.display().to_string(), e))
    }

    /// The model derived from a physical-parameter TOML file (Table 1-style:
    /// Hertz contact, lumped wheel/rail chain, frictional-work wear gain;
    /// see examples/table1-physical.toml).
    /// `allow_implausible=True` keeps values outside their plausible range
    /// with a `UserWarning` (docs/formats.md, "Plausible ranges").
    #[staticmethod]
    #[pyo3(signature = (path, allow_implausible = false))]
    fn from_physical(path: PathBuf, allow_implausible: bool) -> PyResult<Self> {
        let text = read_text(&path)?;
        let at = |e| py_err_in(&path.display().to_string(), e);
        let mut p = Plausibility::new(allow_implausible);
        let params = PhysicalParameters::from_toml_str_with(&text, &mut p).map_err(at)?;
        crate::errors::warn_implausible(&p)?;
        let d = physical::derive_with(&params, &mut Plausibility::new(allow_implausible))
            .map_err(at)?;
        Ok(PyModel::new(d.model))
    }

    /// The modal-model TOML (numbers that read back to the same doubles).
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// The model as the keys of `corrugation model --model FILE --format
    /// json`: `name` (if any), `mean_speed` (m/s), `contact_stiffness`
    /// (N/m), `wear_gain`, `wear_acceleration`, `modes` (dicts with
    /// `frequency_hz`, `damping_ratio`, `modal_mass` in kg and
    /// `wheel_participation`) and `static_force_fraction`,
    /// sum_i K_ci / w_i^2 (1 for a physical model: A(0) = 1).
    ///
    /// A fitted model gives the keys of `corrugation model --physical
    /// TRACK.toml --format json` but `fit_seconds`: `contact_filter`,
    /// `contact_semi_axis`, `fit_band_hz`, `fit_error`, `order`, `sections`
    /// (dicts of `b1`, `b0`, `a1`, `a0`, or `r`, `p`), `wheel_load`, ...
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = &self.inner;
        if m.is_fitted() {
            return crate::convert::to_py(py, &fitted_document(m, None));
        }
        report_to_py(py, &ModelDocument::new(m, None))
    }

    /// Whether the model is in the fitted `[[section]]` form
    /// (`fit_model`).
    #[getter]
    fn is_fitted(&self) -> bool {
        self.inner.is_fitted()
    }

    /// The band a fitted model holds on, (fmin, fmax) in Hz (the wheel's
    /// temporal frequency at speed ratio 1); None for the mode form.
    #[getter]
    fn fit_band_hz(&self) -> Option<(f64, f64)> {
        self.inner.fit_band_hz().map(|[lo, hi]| (lo, hi))
    }

    /// The fit error max |D_fit - D| / max |1 - D| over the band; None for
    /// the mode form.
    #[getter]
    fn fit_error(&self) -> Option<f64> {
        self.inner.fit_error().filter(|_| self.inner.is_fitted())
    }

    /// D(s)'s sections (s in rad/s, the wheel's time at speed ratio 1) as
    /// dicts: `{"b1", "b0", "a1", "a0"}` for (b1 s + b0) / (s^2 + a1 s +
    /// a0), `{"r", "p"}` for r / (s + p); a mode-form model's modes as
    /// sections (b1 = 0, b0 = K_ci, a1 = 2 zeta_i w_i, a0 = w_i^2).
    #[getter]
    fn sections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::to_py(py, &sections_value(&self.inner.sections()))
    }

    /// The contact filter: "hertz" or "none".
    #[getter]
    fn contact_filter(&self) -> &'static str {
        self.inner.filter().name()
    }

    /// The Hertz semi-axis along the rail a (m) of a model with the
    /// filter; else None.
    #[getter]
    fn contact_semi_axis(&self) -> Option<f64> {
        self.inner.contact_semi_axis()
    }

    /// The static wheel load P0 (N) the contact was linearised at, if the
    /// model names it.
    #[getter]
    fn wheel_load(&self) -> Option<f64> {
        self.inner.wheel_load()
    }

    /// The model accelerated by F (eq 36's shortcut): K_b -> F K_b, one
    /// model pass standing for F real passes.
    fn accelerated(&self, factor: f64) -> PyResult<Self> {
        self.inner
            .accelerated(factor)
            .map(PyModel::new)
            .map_err(|e| py_err_in("factor", e))
    }

    /// The model with every damping ratio multiplied by `factor` (fig 12).
    fn with_damping_scale(&self, factor: f64) -> PyResult<Self> {
        self.inner
            .with_damping_scale(factor)
            .map(PyModel::new)
            .map_err(|e| py_err_in("factor", e))
    }

    /// Optional label.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name().map(str::to_string)
    }

    /// Mean pass speed V, m/s.
    #[getter]
    fn mean_speed(&self) -> f64 {
        self.inner.mean_speed()
    }

    /// Linearised Hertz contact stiffness k_c, N/m.
    #[getter]
    fn contact_stiffness(&self) -> f64 {
        self.inner.contact_stiffness()
    }

    /// Wear gain K_b per pass of this model (eq 6).
    #[getter]
    fn wear_gain(&self) -> f64 {
        self.inner.wear_gain()
    }

    /// Real passes per model pass F.
    #[getter]
    fn wear_acceleration(&self) -> f64 {
        self.inner.wear_acceleration()
    }

    /// The modes as dicts (`frequency_hz`, `damping_ratio`, `modal_mass`,
    /// `wheel_participation`).
    #[getter]
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        report_to_py(py, &self.inner.modes())
    }

    /// Corrugation wavelength V / f (m) of a frequency f (Hz) at mean speed.
    fn wavelength_of(&self, frequency_hz: f64) -> f64 {
        self.inner.wavelength_of(frequency_hz)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let from_toml = py.get_type::<PyModel>().getattr("from_toml")?;
        let text = slf.get().inner.to_toml_string();
        PyTuple::new(py, [from_toml, PyTuple::new(py, [text])?.into_any()])
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        if let (true, Some([lo, hi])) = (m.is_fitted(), m.fit_band_hz()) {
            return format!(
                "Model({}fitted, sections={}, fit_band_hz=({lo}, {hi}), fit_error={:e}, contact_filter={:?})",
                m.name().map(|n| format!("{n:?}, ")).unwrap_or_default(),
                m.fit_sections().len(),
                m.fit_error().unwrap_or(f64::NAN),
                m.filter().name()
            );
        }
        let modes: Vec<String> = m
            .modes()
            .iter()
            .map(|x| format!("{:.2} Hz", x.frequency_hz))
            .collect();
        format!(
            "Model({}mean_speed={} m/s, wear_gain={:e}, wear_acceleration={}, modes=[{}])",
            m.name().map(|n| format!("{n:?}, ")).unwrap_or_default(),
            m.mean_speed(),
            m.wear_gain(),
            m.wear_acceleration(),
            modes.join(", ")
        )
    }
}
