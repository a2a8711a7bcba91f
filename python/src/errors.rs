//! The library's errors as Python exceptions: every refusal of an input
//! (`InvalidParameter`, `Parse`, `Line`, `Accuracy`) is a `ValueError`, a
//! missing file `FileNotFoundError`, another unreadable file `OSError`,
//! a cancelled run `KeyboardInterrupt`. Messages name the Python keywords:
//! a typed field of the library's error is written as its keyword by a
//! table lookup ([`keyword_of`], [`corrugation::Error::render`]), and a
//! command-line flag `--min-ratio` in a library message's text reads
//! `min_ratio`.

use std::path::Path;

use corrugation::Error;
use corrugation::error::Field;
use pyo3::PyErr;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError,
};

/// `text` with every flag `--some-flag` written as the keyword
/// `some_flag` (a `--` followed by a lower-case letter starts a flag).
pub fn keywords(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(k) = rest.find("--") {
        out.push_str(&rest[..k]);
        let after = &rest[k + 2..];
        if after.starts_with(|c: char| c.is_ascii_lowercase()) {
            let end = after
                .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
                .unwrap_or(after.len());
            out.push_str(&after[..end].replace('-', "_"));
            rest = &after[end..];
        } else {
            out.push_str("--");
            rest = after;
        }
    }
    out.push_str(rest);
    out
}

/// The Python keywords of the library's fields where they differ from the
/// field's name. None differs today: the keywords of `optimize`,
/// `track_summary`, `growth`'s distribution, `analytic`'s initial profile
/// (`profile`, `amplitude`, `wavelength`, `bump_length`, `position`),
/// `simulate`'s `acceleration` and `assess_site`'s file are the fields of
/// the library's requests; a keyword that is renamed goes here, never into
/// the message text.
const KEYWORDS: &[(&str, &str)] = &[];

/// The keyword of the library's `field` ([`KEYWORDS`]; `None`: its own
/// name).
pub fn keyword_of(field: &Field) -> Option<String> {
    KEYWORDS
        .iter()
        .find(|(name, _)| *field == *name)
        .map(|(_, keyword)| keyword.to_string())
}

/// The message of a library error in Python's words: its fields as their
/// keywords ([`keyword_of`]), flags in its text as keywords ([`keywords`]).
pub fn message_of(e: &Error) -> String {
    keywords(&e.render(&keyword_of))
}

/// The Python exception of a library error.
pub fn py_err(e: Error) -> PyErr {
    match e {
        Error::Cancelled { .. } => PyKeyboardInterrupt::new_err(e.to_string()),
        e => PyValueError::new_err(message_of(&e)),
    }
}

/// The Python exception of a library error about the input named `what`
/// (a file or a keyword), prefixed with it.
pub fn py_err_in(what: &str, e: Error) -> PyErr {
    match e {
        Error::Cancelled { .. } => py_err(e),
        e => PyValueError::new_err(format!("{what}: {}", message_of(&e))),
    }
}

/// Refuses `what`, estimated at `work` ([`corrugation::estimate`]), with a
/// `MemoryError` before any work where it would need more memory than is
/// available now ([`memory_refusal`]): an allocation past it would abort
/// the interpreter.
pub fn within_memory(what: &str, work: corrugation::estimate::WorkEstimate) -> pyo3::PyResult<()> {
    match memory_refusal(what, work.bytes, work.seconds) {
        Some(reason) => Err(pyo3::exceptions::PyMemoryError::new_err(reason)),
        None => Ok(()),
    }
}

/// Why `what` (`bytes` of memory, `seconds` of work) cannot run within
/// the memory available now
/// ([`corrugation::budget::Budget::available_now`]; no time limit: a
/// Python call has none, Ctrl-C ends it), or `None` where it can.
pub fn memory_refusal(what: &str, bytes: f64, seconds: f64) -> Option<String> {
    let memory = corrugation_io::machine::memory();
    (corrugation::budget::Budget::available_now().check(&memory, what, bytes, seconds))
        .err()
        .map(|e| e.to_string())
}

/// A `ValueError` with `message` (flags in it written as keywords).
pub fn value_error(message: impl AsRef<str>) -> PyErr {
    PyValueError::new_err(keywords(message.as_ref()))
}

/// A panic caught at the edge: a bug, never the user's input.
pub fn internal(message: &str) -> PyErr {
    PyRuntimeError::new_err(format!(
        "internal error (a bug in corrugation, please report it): {message}"
    ))
}

/// Reads a text file: `FileNotFoundError` naming it if it is missing,
/// `OSError` if it cannot be read (the command line's reader,
/// `corrugation_io::files::read_input`: regular files only, with a size cap).
pub fn read_text(path: &Path) -> Result<String, PyErr> {
    corrugation_io::files::read_input(path)
        .and_then(|b| {
            String::from_utf8(b)
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()))
        })
        .map_err(|e| {
            let msg = format!("{}: cannot read file: {e}", path.display());
            match e.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
                _ => PyOSError::new_err(msg),
            }
        })
}

/// Each warning of `p` (values kept outside their plausible range with
/// `allow_implausible=True`) as a Python `UserWarning`.
pub fn warn_implausible(p: &corrugation::plausible::Plausibility) -> Result<(), PyErr> {
    if p.warnings().is_empty() {
        return Ok(());
    }
    pyo3::Python::attach(|py| {
        for w in p.warnings() {
            let msg = std::ffi::CString::new(keywords(w)).unwrap_or_default();
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &msg,
                2,
            )?;
        }
        Ok(())
    })
}
