//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::Path;

use anyhow::{Result, anyhow};
use corrugation::growth::receptance::Band;
use corrugation::pass::ContactFilter;
use corrugation::physical::track::{TrackDerivation, derive_track_with, named_files};

use super::common::read_text;

/// `--contact-filter`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// No filter (H = 1).
    None,
    /// The Hertz line load, H = 3 j1(k a) / (k a), applied twice.
    Hertz,
}

/// A physical file with a track, its CSVs read relative to its folder,
/// the filter overridden by `--contact-filter`.
pub fn load(path: &Path, filter: Option<FilterArg>) -> Result<TrackDerivation> {
    let text = read_text(path)?;
    let named = |e: corrugation::Error| anyhow!("{}: {e}", path.display());
    let files = named_files(&text).map_err(named)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let read = |p: &Option<String>| -> Result<Option<String>> {
        p.as_ref().map(|p| read_text(&dir.join(p))).transpose()
    };
    let track_csv = read(&files.track_measured)?;
    let wheel_csv = read(&files.wheel_receptance)?;
    let mut p = super::common::plausibility();
    let mut d = derive_track_with(&text, track_csv.as_deref(), wheel_csv.as_deref(), &mut p)
        .map_err(named)?;
    super::common::keep_warnings(path, &p);
    if let Some(f) = filter {
        let filter = match f {
            FilterArg::None => ContactFilter::None,
            FilterArg::Hertz => ContactFilter::Hertz {
                semi_axis: d.contact.semi_axis_rolling,
            },
        };
        d.transfer = d.transfer.clone().with_filter(filter);
    }
    Ok(d)
}

/// The band of `--fmin/--fmax` (defaults 20, 3000 Hz).
pub fn band(fmin: Option<f64>, fmax: Option<f64>) -> Result<Band> {
    let d = Band::default();
    let b = Band {
        fmin_hz: fmin.unwrap_or(d.fmin_hz),
        fmax_hz: fmax.unwrap_or(d.fmax_hz),
    };
    b.validate().map_err(|e| anyhow!("--{e}"))?;
    Ok(b)
}
