//! Helpers shared by the subcommands: the JSON with its warnings, `--allow-implausible`, and the tables of flags the
//! library's fields are named by. Loading inputs with the file named in
//! every error, and writing outputs atomically, are the I/O crate's
//! ([`corrugation_io::text`], re-exported here).

use std::path::Path;

use anyhow::{Result, anyhow};
use corrugation::plausible::Plausibility;
use corrugation_io::checks::Warnings;
use corrugation_io::fields;
pub use corrugation_io::text::{emit, load_any_model, read_text};

/// Serialises to pretty JSON with a trailing newline, with the key
/// `"warnings"` where values outside their plausible range were kept
/// (`--allow-implausible`; [`corrugation_io::text::to_json_with`]).
pub fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    let warnings = WARNINGS.lock().unwrap_or_else(|e| e.into_inner()).clone();
    corrugation_io::text::to_json_with(value, &warnings)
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
/// warnings kept naming `path` ([`keep_warnings`]) where it succeeds
/// ([`corrugation_io::checks::checked`]).
pub fn checked<T>(path: &Path, read: impl FnOnce(&mut Plausibility) -> Result<T>) -> Result<T> {
    corrugation_io::checks::checked(&Cli, path, read)
}

/// The command line's plausibility checks for the I/O crate's readers
/// ([`Warnings`]): `--allow-implausible`, the warnings shown and kept
/// ([`keep_warnings`]).
pub struct Cli;

/// The summary's JSON of a run as the command line writes it ([`to_json`]:
/// with the warnings of values kept by --allow-implausible).
impl corrugation_io::simulation::SimulationFront for Cli {
    fn json<T: serde::Serialize>(&self, value: &T) -> Result<String> {
        to_json(value)
    }
}

impl Warnings for Cli {
    fn allows(&self) -> bool {
        ALLOW_IMPLAUSIBLE.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn keep(&self, path: &Path, p: &Plausibility) {
        keep_warnings(path, p);
    }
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

/// The flag of the library's `field` in `table`
/// ([`corrugation_io::fields::name_of`]).
pub use corrugation_io::fields::name_of as flag_of;

/// The library's error `e` in the command line's words: each field it
/// names written as its flag in `table` ([`fields::render_error`]).
pub fn with_flags(e: &corrugation::Error, table: &[(&str, &str)]) -> anyhow::Error {
    anyhow!(fields::render_error(e, table))
}

/// A message of the library (a reason in an output) with each field it
/// names written as its flag in `table`.
pub use corrugation_io::fields::render_message as message_with_flags;
