//! `assess_site`: a site assessment from the site TOML of `corrugation
//! site --site FILE` (paths in it relative to its folder): growth under
//! the observed speeds, constant and optimal speeds, the one-third-octave
//! forecast and the time to the limit (the document of `site`'s JSON),
//! and with it the Markdown report (`site`'s report.md).
//!
//! The site TOML is read by the library's rules
//! ([`corrugation::site::SiteFile`], the same as the command line's when
//! no flag overrides it): the same keys, defaults and refusals; messages
//! name the site TOML's keys.

use std::path::{Path, PathBuf};

use corrugation::estimate::WorkEstimate;
use corrugation::site::{
    SiteError, SiteFile, SiteInputs, assess, estimate_train_work, estimate_work, markdown,
};
use pyo3::prelude::*;

use crate::errors::{py_err, py_err_in, read_text, value_error, within_memory};
use crate::run::interruptible;

/// The Python exception of a refused site at `site`.
fn site_err(site: &str, e: SiteError<PyErr>) -> PyErr {
    match e {
        SiteError::Read(e) => e,
        SiteError::File { path, error } => py_err_in(&path.display().to_string(), error),
        e @ SiteError::Missing(_) => value_error(format!("{site}: {e}")),
        SiteError::Input(e) => py_err(e),
    }
}

/// The inputs of the assessment from the site TOML at `path`.
fn inputs(path: &Path) -> PyResult<SiteInputs> {
    let site = path.display().to_string();
    let file = SiteFile::from_toml_str(&read_text(path)?)
        .map_err(|e| value_error(format!("{site}: {e}")))?
        .relative_to(path.parent().unwrap_or(Path::new("")));
    file.inputs(Some(path), |p: &Path| read_text(p))
        .map_err(|e| site_err(&site, e))
}

/// The site document of the site TOML at `path`.
pub fn assess_site(py: Python<'_>, path: PathBuf) -> PyResult<serde_json::Value> {
    let inputs = inputs(&path)?;
    within_budget(&inputs)?;
    let a = interruptible(py, None, move || assess(&inputs))?.map_err(py_err)?;
    Ok(a.to_value())
}

/// The site's work against the memory available now (the command line's
/// estimates, [`estimate_work`] and [`estimate_train_work`]; a track's
/// assessment is not sized, as on the command line).
fn within_budget(inputs: &SiteInputs) -> PyResult<()> {
    let memory = |bytes| WorkEstimate {
        bytes,
        seconds: 0.0,
    };
    if !inputs.model.is_track() {
        let e = estimate_work(inputs).map_err(py_err)?;
        within_memory("the site assessment", memory(e.bytes))?;
    }
    if inputs.model.is_train() || inputs.model.is_traffic() {
        let e = estimate_train_work(inputs).map_err(py_err)?;
        within_memory("the site assessment of the train", memory(e.bytes))?;
    }
    Ok(())
}

/// The site document of the site TOML at `path` and its Markdown report
/// (the `site.json` and `report.md` of `corrugation site --out-dir`).
pub fn assess_site_report(py: Python<'_>, path: PathBuf) -> PyResult<(serde_json::Value, String)> {
    let inputs = inputs(&path)?;
    within_budget(&inputs)?;
    let a = interruptible(py, None, move || assess(&inputs))?.map_err(py_err)?;
    Ok((a.to_value(), markdown(&a)))
}
