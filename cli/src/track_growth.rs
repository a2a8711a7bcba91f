//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::Path;

use anyhow::{Result, anyhow, bail};
use corrugation::growth::receptance::Band;
use corrugation::growth::source::Source;
use corrugation::growth::track_report;
use corrugation::pass::ContactFilter;
use corrugation::physical::track::TrackDerivation;

use super::common::read_text;

/// `--contact-filter`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// No filter (H = 1).
    None,
    /// The Hertz line load, H = 3 j1(k a) / (k a), applied twice.
    Hertz,
}

/// A physical file parsed once ([`Source::from_physical`]): its track, the
/// CSVs it names read relative to its folder and the filter overridden by
/// `--contact-filter`, or its derived modal model (`[rail]` layers, where the
/// filter does not apply). Errors and warnings name the file.
pub fn load_physical(path: &Path, filter: Option<FilterArg>) -> Result<Source> {
    let text = read_text(path)?;
    let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
    let files = Source::files_named(&text).map_err(named)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let read = |p: &Option<String>| -> Result<Option<String>> {
        p.as_ref().map(|p| read_text(&dir.join(p))).transpose()
    };
    let track_csv = read(&files.track_measured)?;
    let wheel_csv = read(&files.wheel_receptance)?;
    let mut p = super::common::plausibility();
    let source = Source::from_physical(&text, track_csv.as_deref(), wheel_csv.as_deref(), &mut p)
        .map_err(named)?;
    super::common::keep_warnings(path, &p);
    let (mut d, f) = match (source, filter) {
        (Source::Track(d), Some(f)) => (d, f),
        (source, _) => return Ok(source),
    };
    let filter = match f {
        FilterArg::None => ContactFilter::None,
        FilterArg::Hertz => ContactFilter::Hertz {
            semi_axis: d.contact.semi_axis_rolling,
        },
    };
    d.transfer = d.transfer.clone().with_filter(filter);
    Ok(Source::Track(d))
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

/// A library error in the command line's terms: a band's field named as
/// its flag (`--fmin = ...`).
fn flagged(e: corrugation::Error) -> anyhow::Error {
    match e {
        corrugation::Error::InvalidParameter { .. } => anyhow!("--{e}"),
        other => anyhow!("{other}"),
    }
}

/// The band and the sample count of the fit of D(s) (`model --physical`
/// on a track, [`track_report::fit_band`]).
pub fn fit_band(
    d: &TrackDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    points: Option<usize>,
) -> Result<(Band, usize)> {
    track_report::fit_band(d, fmin, fmax, points).map_err(flagged)
}

/// The train of `--train FILE`, parsed with the plausible ranges
/// (`--allow-implausible` keeps values with a warning) and its wheels'
/// measured receptances read relative to its folder; errors name the file,
/// the field, the value and the reason.
pub fn read_train(path: &Path) -> Result<corrugation::train::Train> {
    let text = read_text(path)?;
    let mut p = super::common::plausibility();
    let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
    let train = corrugation::train::Train::from_toml_str(&text, &mut p).map_err(named)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let texts = train
        .files_named()
        .into_iter()
        .map(|f| Ok((f.clone(), read_text(&dir.join(&f))?)))
        .collect::<Result<Vec<_>>>()?;
    let train = train
        .with_wheel_receptances(&texts, &mut p)
        .map_err(named)?;
    super::common::keep_warnings(path, &p);
    Ok(train)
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
