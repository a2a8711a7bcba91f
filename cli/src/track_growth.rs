//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use corrugation::growth::source::{Source, SourceKind};
use corrugation::modal::FilterKind;
use corrugation_io::sources;

use super::common::{checked, load_any_model};

/// `--contact-filter`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// No filter (H = 1).
    None,
    /// The Hertz line load, H = 3 j1(k a) / (k a), applied twice.
    Hertz,
}

impl FilterArg {
    /// The library's name of the filter.
    pub fn kind(self) -> FilterKind {
        match self {
            FilterArg::None => FilterKind::None,
            FilterArg::Hertz => FilterKind::Hertz,
        }
    }
}

/// A physical file parsed once ([`sources::load_physical`]): its track
/// (the filter overridden by `--contact-filter`) or its derived modal
/// model; errors and warnings name the file.
pub fn load_physical(path: &Path, filter: Option<FilterArg>) -> Result<Source> {
    checked(path, |p| {
        sources::load_physical(path, filter.map(FilterArg::kind), p)
    })
}

/// The source of `--model` or `--physical`, parsed once, with the flag
/// and the file it came from: a modal or fitted model, or a physical
/// file's track or derived modal model ([`load_physical`], the filter
/// overridden by `--contact-filter`). `--train` (where `train`) and
/// `--contact-filter` are refused without a track.
pub fn source_of(
    model: Option<&Path>,
    physical: Option<&Path>,
    filter: Option<FilterArg>,
    train: bool,
) -> Result<(&'static str, PathBuf, Source)> {
    match (model, physical) {
        (Some(m), None) => {
            if train {
                return Err(refuse_train_on("--model", m, false));
            }
            if filter.is_some() {
                bail!(
                    "--contact-filter applies to --physical FILE with a [track] table, not to --model (a modal model has no contact filter)"
                );
            }
            Ok((
                "--model",
                m.to_path_buf(),
                Source::Model(load_any_model(m)?),
            ))
        }
        (None, Some(p)) => {
            let source = load_physical(p, filter)?;
            if train && source.kind() != SourceKind::Track {
                return Err(refuse_train_on("--physical", p, true));
            }
            if filter.is_some() && source.kind() != SourceKind::Track {
                bail!(
                    "{}: --contact-filter needs a [track] table in the physical file (this one has [rail] layers: its modal model is analysed, without a filter)",
                    p.display()
                );
            }
            Ok(("--physical", p.to_path_buf(), source))
        }
        _ => bail!("give exactly one of --model FILE and --physical FILE"),
    }
}

/// The train of `--train FILE` ([`sources::read_train`]), with the
/// plausible ranges (`--allow-implausible` keeps values with a warning).
pub fn read_train(path: &Path) -> Result<corrugation::train::Train> {
    checked(path, |p| sources::read_train(path, p))
}

/// What `--train` needs: a physical file with a `[track]` (the refusal
/// names what was given and what would work).
/// The source is the file `path` of the flag `flag`, with `[rail]` layers
/// where `rail`.
pub fn refuse_train_on(flag: &str, path: &Path, rail: bool) -> anyhow::Error {
    let layers = if rail { " (with [rail] layers)" } else { "" };
    let given = format!("{flag} {}{layers}", path.display());
    anyhow!(
        "{}",
        corrugation::growth::source::refuse_train_on("--train", &given)
    )
}
