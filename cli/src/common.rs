//! Helpers shared by the subcommands: the output formats, the JSON with
//! its warnings, `--allow-implausible`, and the tables of flags the
//! library's fields are named by. Loading inputs with the file named in
//! every error, and writing outputs atomically, are the I/O crate's
//! ([`corrugation_io::text`], re-exported here).

use std::path::Path;

use anyhow::{Result, anyhow};
use corrugation::error::{Field, Message};
use corrugation::physical::{Derivation, PhysicalParameters};
use corrugation::plausible::Plausibility;
pub use corrugation_io::text::{emit, load_any_model, read_text};

/// Output formats a subcommand may offer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// JSON on stdout (or in the output file).
    Json,
    /// CSV with a header row.
    Csv,
    /// TOML (models only).
    Toml,
}

/// Formats a float so that it reads back to the same double (Rust's `{}`
/// for f64 is the shortest round-tripping form): the bytes of
/// `format!("{x:?}")`, faster ([`corrugation::formats::push_f64`]).
pub fn fmt_f64(x: f64) -> String {
    let mut s = String::with_capacity(24);
    corrugation::formats::push_f64(&mut s, x);
    s
}

/// Serialises to pretty JSON with a trailing newline. Where values outside
/// their plausible range were kept (`--allow-implausible`), an object gets
/// the key `"warnings"` (a list of strings), additive.
pub fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    let warnings = implausible_warnings();
    let mut s = if warnings.is_empty() {
        serde_json::to_string_pretty(value)?
    } else {
        let mut v = serde_json::to_value(value)?;
        if let Some(map) = v.as_object_mut() {
            map.insert("warnings".into(), serde_json::json!(warnings));
        }
        serde_json::to_string_pretty(&v)?
    };
    s.push('\n');
    Ok(s)
}

/// `--allow-implausible`: one flag, global to every command (a value
/// outside its plausible range, docs/formats.md "Plausible ranges", is kept
/// with a warning instead of refused).
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct PlausibleArgs {
    /// Keep a physical value outside its plausible range (docs/formats.md,
    /// "Plausible ranges": a likely unit slip) with a warning on stderr and
    /// in the JSON's "warnings", instead of refusing it.
    #[arg(long, global = true)]
    pub allow_implausible: bool,
}

static ALLOW_IMPLAUSIBLE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
static WARNINGS: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Records `--allow-implausible` for the loaders (once, from `main`).
pub fn set_allow_implausible(args: PlausibleArgs) {
    ALLOW_IMPLAUSIBLE.store(args.allow_implausible, std::sync::atomic::Ordering::Relaxed);
}

/// A fresh plausibility check as `--allow-implausible` asks.
pub fn plausibility() -> Plausibility {
    Plausibility::new(ALLOW_IMPLAUSIBLE.load(std::sync::atomic::Ordering::Relaxed))
}

/// `read` run with a fresh plausibility check ([`plausibility`]), its
/// warnings kept naming `path` ([`keep_warnings`]) where it succeeds.
pub fn checked<T>(path: &Path, read: impl FnOnce(&mut Plausibility) -> Result<T>) -> Result<T> {
    let mut p = plausibility();
    let value = read(&mut p)?;
    keep_warnings(path, &p);
    Ok(value)
}

/// Prints the warnings of `p` on stderr, naming `path`, and keeps them for
/// the JSON output ([`to_json`]).
pub fn keep_warnings(path: &Path, p: &Plausibility) {
    let mut all = WARNINGS.lock().unwrap_or_else(|e| e.into_inner());
    for w in p.warnings() {
        let w = format!("{}: {w}", path.display());
        eprintln!("warning: {w}");
        if !all.contains(&w) {
            all.push(w);
        }
    }
}

/// The warnings kept so far.
pub fn implausible_warnings() -> Vec<String> {
    WARNINGS.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Reads a physical file with `[rail]` layers and derives its modal model,
/// its values checked against their plausible ranges (errors and warnings
/// name the file).
pub fn derive_physical(path: &Path, text: &str) -> Result<Derivation> {
    let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
    let mut p = plausibility();
    let params = PhysicalParameters::from_toml_str_with(text, &mut p).map_err(named)?;
    keep_warnings(path, &p);
    corrugation::physical::derive_with(&params, &mut plausibility()).map_err(named)
}

/// The command line's flags for the fields of
/// [`corrugation::optimize::PolicyFlags`], which the library's messages name.
pub const POLICY_FLAGS: &[(&str, &str)] = &[
    ("min_ratio", "--min-ratio"),
    ("max_ratio", "--max-ratio"),
    ("max_std", "--max-std"),
    ("speed_precision", "--speed-precision"),
    ("robust_damping", "--robust-damping"),
    ("robust_frequency", "--robust-frequency"),
    ("tolerance", "--tolerance"),
    ("atoms", "--atoms"),
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
];

/// The flag of the library's `field` in `table` (a lookup on the typed
/// field's whole path; `None` where the table has no flag for it).
pub fn flag_of(table: &[(&str, &str)], field: &Field) -> Option<String> {
    table
        .iter()
        .find(|(name, _)| *field == *name)
        .map(|(_, flag)| flag.to_string())
}

/// The library's error `e` in the command line's words: each field it
/// names written as its flag in `table` ([`flag_of`],
/// [`corrugation::Error::render`]), the rest of its text as it is.
pub fn with_flags(e: &corrugation::Error, table: &[(&str, &str)]) -> anyhow::Error {
    anyhow!(e.render(&|f| flag_of(table, f)))
}

/// A message of the library (a reason in an output) with each field it
/// names written as its flag in `table`.
pub fn message_with_flags(m: &Message, table: &[(&str, &str)]) -> String {
    m.render(&|f| flag_of(table, f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::message;

    #[test]
    fn typed_fields_become_flags_by_the_table() {
        let e = corrugation::Error::refused(message![
            Field::named("min_ratio"),
            " = 0.9, ",
            Field::named("max_ratio"),
            " = 0.95: need min < 1 < max; given without ",
            Field::named("fmax"),
            " (fmax_hz)"
        ]);
        assert_eq!(
            with_flags(&e, POLICY_FLAGS).to_string(),
            "--min-ratio = 0.9, --max-ratio = 0.95: need min < 1 < max; given without --fmax (fmax_hz)"
        );
        // The library's text names the fields by their library names, and
        // a field the table lacks keeps its name.
        assert_eq!(
            e.to_string(),
            "min_ratio = 0.9, max_ratio = 0.95: need min < 1 < max; given without fmax (fmax_hz)"
        );
        let fitted = [("damping_scale", "--damping-scale")];
        assert_eq!(with_flags(&e, &fitted).to_string(), e.to_string());
        let one = corrugation::Error::invalid("tolerance", 2, "must be < 1 (tolerance of the LP)");
        assert_eq!(
            with_flags(&one, POLICY_FLAGS).to_string(),
            "--tolerance = 2: must be < 1 (tolerance of the LP)"
        );
        assert_eq!(flag_of(POLICY_FLAGS, &Field::named("policy.atoms")), None);
    }
}
