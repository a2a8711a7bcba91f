//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::Path;

use anyhow::{Result, anyhow, bail};
use corrugation::growth::source::Source;
use corrugation::modal::FilterKind;
use corrugation::physical::track::TrackDerivation;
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
    fn kind(self) -> FilterKind {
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

/// A physical file with a track ([`load_physical`]); a file with `[rail]`
/// layers is refused.
pub fn load(path: &Path, filter: Option<FilterArg>) -> Result<TrackDerivation> {
    match load_physical(path, filter)? {
        Source::Track(d) => Ok(*d),
        Source::Model(_) => bail!(
            "{}: no [track] table (a physical file with [rail] layers is a modal model)",
            path.display()
        ),
    }
}

/// The train of `--train FILE` ([`sources::read_train`]), with the
/// plausible ranges (`--allow-implausible` keeps values with a warning).
pub fn read_train(path: &Path) -> Result<corrugation::train::Train> {
    checked(path, |p| sources::read_train(path, p))
}

/// The train of `--train FILE` ([`read_train`]) on the track of `d` (its
/// mean speed and filter as `d.transfer` has them now), each wheel's
/// contact derived; errors name the file.
pub fn load_train(
    path: &Path,
    d: &TrackDerivation,
) -> Result<corrugation::physical::train::TrainDerivation> {
    let train = read_train(path)?;
    corrugation::physical::train::derive_train(d, &train)
        .map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// What `--train` needs: a physical file with a `[track]` (the refusal
/// names what was given and what would work).
pub fn refuse_train_on(given: &str) -> anyhow::Error {
    anyhow!(
        "{}",
        corrugation::growth::source::refuse_train_on("--train", given)
    )
}
