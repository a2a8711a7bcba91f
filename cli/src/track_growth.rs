//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::Path;

use anyhow::{Result, anyhow};
use corrugation::growth::source::Source;
use corrugation::modal::FilterKind;
use corrugation_io::sources;

use super::common::checked;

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

/// The train of `--train FILE` ([`sources::read_train`]), with the
/// plausible ranges (`--allow-implausible` keeps values with a warning).
pub fn read_train(path: &Path) -> Result<corrugation::train::Train> {
    checked(path, |p| sources::read_train(path, p))
}

/// What `--train` needs: a physical file with a `[track]` (the refusal
/// names what was given and what would work).
pub fn refuse_train_on(given: &str) -> anyhow::Error {
    anyhow!(
        "{}",
        corrugation::growth::source::refuse_train_on("--train", given)
    )
}
