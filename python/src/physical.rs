//! `corrugation.PhysicalModel` and the analyses on it: a physical-parameter
//! file with a `[track]` table (Table 1's wheel, contact and wear on a real
//! track; docs/model.md, "Growth on a real track"), analysed on the pass
//! transfer on receptances, A(i w; a) = 1 + K_b H(k)^2 / (1 + k_c (G_w +
//! G_r)(i a w)), with no modes: `response`, `growth`, `sweep` and
//! `optimize` on it are the library functions the command line's
//! `--physical FILE` calls (`corrugation::growth::track_report`,
//! `corrugation::optimize::track`: the one cutting-plane loop on a
//! `TrackPolicyPass`), the file parsed once into a
//! `corrugation::growth::source::Source`, and `fit_model` is `corrugation model
//! --physical FILE`'s fit (`corrugation::fit::fit_pass_dynamics`), a
//! `Model` in the fitted `[[section]]` form.

use corrugation::physical::train::derive_train;
use corrugation::train::Train;
use std::path::{Path, PathBuf};

use corrugation::fit::{FitOptions, fit_pass_dynamics};
use corrugation::growth::receptance::Band;

use corrugation::growth::build::PassOptions;
use corrugation::growth::request::DistName;
use corrugation::growth::response::{log_gains, train_log_gains};
use corrugation::growth::source::Source;
use corrugation::optimize::PolicyFlags;
use corrugation::pass::ContactFilter;
use corrugation::physical::track::TrackDerivation;
use corrugation::plausible::Plausibility;
use corrugation::speed::Family;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{py_err, py_err_in, read_text, value_error, within_memory};
use crate::model::PyModel;
use crate::rates::{DistArgs, growth_of, sweep_of, sweep_range};
use crate::run::interruptible;

/// The texts a physical model was read from: the file and the CSVs it
/// names (the track's measured receptance, the wheel's).
type Texts = (String, Option<String>, Option<String>);

/// A physical model with a track: the contact and wear chain and the
/// track's receptance (`corrugation::physical::track::TrackDerivation`).
/// Immutable; pickles bit for bit (through the texts it was read from).
#[pyclass(module = "corrugation._corrugation", name = "PhysicalModel", frozen)]
pub struct PyPhysical {
    pub derivation: TrackDerivation,
    texts: Texts,
    /// Loaded with `allow_implausible=True` (kept for the pickle).
    allow: bool,
}

/// The model of the texts, parsed once ([`Source::from_physical`]); `at`
/// names the file in errors and `label` the file where it has no track.
/// With `allow`, values outside their plausible range are kept, each with a
/// Python `UserWarning` (docs/formats.md, "Plausible ranges").
fn build(
    texts: Texts,
    at: &dyn Fn(corrugation::Error) -> PyErr,
    label: &str,
    allow: bool,
) -> PyResult<PyPhysical> {
    let mut p = Plausibility::new(allow);
    let source = Source::from_physical(&texts.0, texts.1.as_deref(), texts.2.as_deref(), &mut p)
        .map_err(at)?;
    let Source::Track(derivation) = source else {
        return Err(value_error(format!(
            "{label}: no [track] table (a physical file with [rail] layers is a modal model: \
             Model.from_physical(path))"
        )));
    };
    crate::errors::warn_implausible(&p)?;
    Ok(PyPhysical {
        derivation: *derivation,
        texts,
        allow,
    })
}

/// The text of a physical file with a `[track]` and the CSVs it names
/// ([`Source::files_named`]), relative to `base`; `label` names the file in
/// errors.
fn read_with_files(text: String, base: &Path, label: &str, allow: bool) -> PyResult<PyPhysical> {
    let at = |e: corrugation::Error| py_err_in(label, e);
    let files = Source::files_named(&text).map_err(at)?;
    let read = |p: &Option<String>| p.as_ref().map(|p| read_text(&base.join(p))).transpose();
    let track_csv = read(&files.track_measured)?;
    let wheel_csv = read(&files.wheel_receptance)?;
    build((text, track_csv, wheel_csv), &at, label, allow)
}

#[pymethods]
impl PyPhysical {
    /// The model of a physical-parameter TOML file with a `[track]` table
    /// (docs/formats.md); the CSVs it names are relative to its folder.
    /// `allow_implausible=True` keeps values outside their plausible range
    /// with a `UserWarning` (docs/formats.md, "Plausible ranges").
    #[staticmethod]
    #[pyo3(signature = (path, allow_implausible = false))]
    fn load(path: PathBuf, allow_implausible: bool) -> PyResult<Self> {
        let text = read_text(&path)?;
        let base = path.parent().unwrap_or(Path::new(""));
        read_with_files(text, base, &path.display().to_string(), allow_implausible)
    }

    /// The model of the text of such a file; the CSVs it names are relative
    /// to `base_dir` (default: the working folder).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None, allow_implausible = false))]
    fn from_toml(
        text: String,
        base_dir: Option<PathBuf>,
        allow_implausible: bool,
    ) -> PyResult<Self> {
        read_with_files(
            text,
            &base_dir.unwrap_or_default(),
            "physical parameters",
            allow_implausible,
        )
    }

    /// Optional label.
    #[getter]
    fn name(&self) -> Option<String> {
        self.derivation.name.clone()
    }

    /// Mean pass speed V, m/s.
    #[getter]
    fn mean_speed(&self) -> f64 {
        self.derivation.transfer.mean_speed()
    }

    /// Linearised Hertz contact stiffness k_c, N/m.
    #[getter]
    fn contact_stiffness(&self) -> f64 {
        self.derivation.transfer.contact_stiffness()
    }

    /// Wear gain K_b per model pass.
    #[getter]
    fn wear_gain(&self) -> f64 {
        self.derivation.transfer.wear_gain()
    }

    /// Real passes per model pass F.
    #[getter]
    fn wear_acceleration(&self) -> f64 {
        self.derivation.wear_acceleration
    }

    /// The file's contact filter: "hertz" or "none".
    #[getter]
    fn contact_filter(&self) -> &'static str {
        self.derivation.transfer.filter().name()
    }

    /// The Hertz semi-axis along the rail a, m.
    #[getter]
    fn contact_semi_axis(&self) -> f64 {
        self.derivation.contact.semi_axis_rolling
    }

    /// "sleeper", "midspan", metres past a sleeper, "average" or
    /// "measured".
    #[getter]
    fn contact_position(&self) -> String {
        self.derivation.contact_position.clone()
    }

    /// "continuous", "discrete" or "measured".
    #[getter]
    fn support(&self) -> &'static str {
        self.derivation.track.support_name()
    }

    /// Keys given but not used (`contact_damping_ratio`).
    #[getter]
    fn unused_keys(&self) -> Vec<String> {
        self.derivation.unused_keys.clone()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.derivation == other.derivation
    }

    fn __repr__(&self) -> String {
        let d = &self.derivation;
        format!(
            "PhysicalModel({}support={:?}, contact_position={:?}, contact_filter={:?}, mean_speed={} m/s)",
            d.name
                .as_deref()
                .map(|n| format!("{n:?}, "))
                .unwrap_or_default(),
            d.track.support_name(),
            d.contact_position,
            d.transfer.filter().name(),
            d.transfer.mean_speed()
        )
    }

    /// Pickles as the texts it was read from.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let t = &slf.get().texts;
        let rebuild = py
            .import("corrugation._corrugation")?
            .getattr("_physical_from_texts")?;
        let allow = slf.get().allow;
        let args = (t.0.clone(), t.1.clone(), t.2.clone(), allow).into_pyobject(py)?;
        PyTuple::new(py, [rebuild, args.into_any()])
    }
}

/// Rebuilds a pickled physical model from its texts.
#[pyfunction]
#[pyo3(signature = (text, track_csv, wheel_csv, allow_implausible = false))]
pub fn _physical_from_texts(
    text: String,
    track_csv: Option<String>,
    wheel_csv: Option<String>,
    allow_implausible: bool,
) -> PyResult<PyPhysical> {
    let label = "the pickled physical model";
    build(
        (text, track_csv, wheel_csv),
        &py_err,
        label,
        allow_implausible,
    )
}

/// `d` with the filter of `contact_filter` (None: the file's), as
/// `--contact-filter` overrides it.
pub(crate) fn with_filter(
    d: &TrackDerivation,
    contact_filter: Option<&str>,
) -> PyResult<TrackDerivation> {
    let mut d = d.clone();
    let filter = match contact_filter {
        None => return Ok(d),
        Some("none") => ContactFilter::None,
        Some("hertz") => ContactFilter::Hertz {
            semi_axis: d.contact.semi_axis_rolling,
        },
        Some(other) => {
            return Err(value_error(format!(
                "contact_filter = {other:?}: must be None (the file's), \"none\" or \"hertz\""
            )));
        }
    };
    d.transfer = d.transfer.clone().with_filter(filter);
    Ok(d)
}

/// The searched band of `fmin`, `fmax` (mean-speed Hz; defaults 20, 3000).
pub fn band(fmin: Option<f64>, fmax: Option<f64>) -> PyResult<Band> {
    let d = Band::default();
    let b = Band {
        fmin_hz: fmin.unwrap_or(d.fmin_hz),
        fmax_hz: fmax.unwrap_or(d.fmax_hz),
    };
    b.validate().map_err(py_err)?;
    Ok(b)
}

/// ln|A(i w; a)| on the receptances at each frequency (Hz at mean speed),
/// as `response --physical` computes it: the library's response of the
/// track ([`log_gains`]) or of the train on it ([`train_log_gains`]).
pub fn response(
    py: Python<'_>,
    pm: &PyPhysical,
    frequency_hz: &[f64],
    speed_ratio: f64,
    contact_filter: Option<&str>,
    train: Option<&Train>,
) -> PyResult<Vec<f64>> {
    crate::compute::check_response_inputs(frequency_hz, speed_ratio)?;
    let d = with_filter(&pm.derivation, contact_filter)?;
    let t = train
        .map(|t| derive_train(&d, t))
        .transpose()
        .map_err(|e| py_err_in("train", e))?;
    let out = py.detach(|| match t {
        Some(t) => train_log_gains(&t, frequency_hz, speed_ratio),
        None => log_gains(
            &Source::Track(Box::new(d)),
            frequency_hz,
            speed_ratio,
            false,
        ),
    });
    out.map_err(py_err)
}

/// The options of a request on the model: its band and its train (the
/// modal options do not apply to a track).
fn track_options((fmin, fmax): (Option<f64>, Option<f64>), train: Option<Train>) -> PassOptions {
    PassOptions {
        fmin,
        fmax,
        train,
        ..PassOptions::default()
    }
}

/// The growth document of `growth --physical` on the model (the one
/// growth path, [`growth_of`]).
pub fn growth_dict(
    py: Python<'_>,
    pm: &PyPhysical,
    args: &DistArgs,
    contact_filter: Option<&str>,
    band: (Option<f64>, Option<f64>),
    train: Option<Train>,
) -> PyResult<Py<PyAny>> {
    let d = with_filter(&pm.derivation, contact_filter)?;
    growth_of(
        py,
        Source::Track(Box::new(d)),
        args,
        track_options(band, train),
    )
}

/// The spread of `sweep`: one of its three maxima and the points.
pub struct SweepSpread {
    pub std_max: Option<f64>,
    pub variance_max: Option<f64>,
    pub width95_max: Option<f64>,
    pub points: usize,
}

/// The sweep document of `sweep --physical` on the model (the one sweep
/// path, [`sweep_of`]).
pub fn sweep_dict(
    py: Python<'_>,
    pm: &PyPhysical,
    family: Family,
    spread: SweepSpread,
    contact_filter: Option<&str>,
    band: (Option<f64>, Option<f64>),
    train: Option<Train>,
) -> PyResult<Py<PyAny>> {
    let SweepSpread {
        std_max,
        variance_max,
        width95_max,
        points,
    } = spread;
    let range = sweep_range(family, std_max, variance_max, width95_max, points)?;
    let d = with_filter(&pm.derivation, contact_filter)?;
    let source = Source::Track(Box::new(d));
    sweep_of(
        py,
        source,
        family,
        range,
        points,
        track_options(band, train),
    )
}

/// The policy document of `optimize --physical` on the model with the
/// file's contact filter or `contact_filter` ([`crate::compute::optimize`]):
/// `flags`' `fmin`/`fmax` are the searched band (defaults 20, 3000 Hz, or
/// a measured receptance's band over the policy's speed ratios).
pub fn optimize<'py>(
    py: Python<'py>,
    pm: &PyPhysical,
    flags: PolicyFlags,
    contact_filter: Option<&str>,
    train: Option<Train>,
) -> PyResult<Bound<'py, PyAny>> {
    let d = with_filter(&pm.derivation, contact_filter)?;
    crate::compute::optimize(py, Source::Track(Box::new(d)), &flags, train)
}

/// The keywords of `fit_model`.
pub struct FitArgs {
    pub fmin: f64,
    pub fmax: f64,
    pub max_order: usize,
    pub tolerance: f64,
    pub points: usize,
}

/// The fitted model of D(s) = k_c G / (1 + k_c G) on the model, as
/// `corrugation model --physical FILE` builds it: vector fitting with
/// D(0) = 1 over [fmin, fmax] (the wheel's frequency, Hz) from `points`
/// log-spaced samples, the lowest order up to `max_order` that meets
/// `tolerance`; the model's filter kept apart from the fit.
pub fn fit_model(
    py: Python<'_>,
    pm: &PyPhysical,
    args: &FitArgs,
    contact_filter: Option<&str>,
) -> PyResult<PyModel> {
    let d = with_filter(&pm.derivation, contact_filter)?;
    let band = band(Some(args.fmin), Some(args.fmax))?;
    let options = FitOptions {
        tolerance: args.tolerance,
        max_order: args.max_order,
        ..FitOptions::default()
    };
    let points = args.points;
    let work = corrugation::estimate::fit(points, options.max_order);
    let what = format!(
        "the fit of D(s) on {points} samples up to order {}",
        options.max_order
    );
    within_memory(&what, work)?;
    let tf = d.transfer.clone();
    let fit = interruptible(py, None, move || {
        fit_pass_dynamics(&tf, [band.fmin_hz, band.fmax_hz], points, &options)
    })?
    .map_err(|e| {
        py_err_in(
            &format!(
                "fit_model: the fit of D(s) over {} to {} Hz",
                band.fmin_hz, band.fmax_hz
            ),
            e,
        )
    })?;
    let model = d
        .fitted_model(fit)
        .map_err(|e| py_err_in("fit_model: the fitted model", e))?;
    Ok(PyModel::new(model))
}

/// The sweep family of `dist` (normal, uniform, triangular).
pub fn sweep_family(dist: &str) -> PyResult<Family> {
    match dist
        .trim()
        .to_ascii_lowercase()
        .parse::<DistName>()
        .ok()
        .and_then(DistName::family)
    {
        Some(f) if f != Family::Constant => Ok(f),
        _ => Err(value_error(format!(
            "dist = {dist:?}: must be one of normal, uniform, triangular"
        ))),
    }
}
