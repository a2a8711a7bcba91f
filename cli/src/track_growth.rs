//! `growth --physical FILE` and `sweep --physical FILE` where the file has a
//! `[track]` table: the pass transfer on receptances, no modes
//! (docs/model.md, "Growth on a real track"); also the model of `response
//! --physical`. The documents are the library's
//! ([`corrugation::growth::track_report`]).

use std::path::Path;

use anyhow::{Result, anyhow, bail};
use corrugation::growth::receptance::Band;
use corrugation::growth::source::Source;
use corrugation::pass::ContactFilter;
use corrugation::pass::receptance::{RailReceptance, WheelReceptance};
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
/// `--contact-filter`, or its derived modal model ([rail] layers, where the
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
    let (Source::Track(mut d), Some(f)) = (source.clone(), filter) else {
        return Ok(source);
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

/// The measured receptances of `d` (rail, wheel): their frequencies, Hz.
fn measured_frequencies(d: &TrackDerivation) -> Vec<&[f64]> {
    let mut out = Vec::new();
    if let RailReceptance::Measured(m) = d.transfer.rail() {
        out.push(m.frequencies());
    }
    if let WheelReceptance::Measured(m) = d.transfer.wheel() {
        out.push(m.frequencies());
    }
    out
}

/// The band where every measured receptance of `d` has values (the
/// intersection of their bands), Hz; `None` where none is measured.
pub fn measured_band(d: &TrackDerivation) -> Option<(f64, f64)> {
    let all = measured_frequencies(d);
    let lo = all.iter().map(|f| f[0]).reduce(f64::max)?;
    let hi = all.iter().map(|f| f[f.len() - 1]).reduce(f64::min)?;
    Some((lo, hi))
}

/// The mean-speed band of `--fmin/--fmax` for an analysis of `d` whose
/// speed ratios span `support` (lowest, highest): on a track with a
/// measured receptance the defaults are its band (see [`measured_band`])
/// divided by the speed ratios, f_min = f_lo / x_lo and f_max = f_hi / x_hi,
/// so that every wheel frequency x f the analysis needs was measured
/// (docs/formats.md, "Measured receptance"); elsewhere 20 and 3000 Hz.
pub fn band_for(
    d: &TrackDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    support: (f64, f64),
) -> Result<Band> {
    let Some((lo, hi)) = measured_band(d) else {
        return band(fmin, fmax);
    };
    let (xlo, xhi) = support;
    let b = Band {
        fmin_hz: fmin.unwrap_or(lo / xlo),
        fmax_hz: fmax.unwrap_or(hi / xhi),
    };
    if b.validate().is_err() && (fmin.is_none() || fmax.is_none()) {
        bail!(
            "the measured receptance's band {lo} to {hi} Hz is too narrow for speed ratios {xlo:.4} to \
             {xhi:.4}: the analysis needs wheel frequencies x f from {lo} Hz to {hi} Hz for every \
             mean-speed frequency f, which leaves no band (f from {:.4} to {:.4} Hz); measure a wider \
             band or narrow the speeds",
            lo / xlo,
            hi / xhi
        );
    }
    b.validate().map_err(|e| anyhow!("--{e}"))?;
    Ok(b)
}

/// The speed ratios the analyses of `dists` integrate over together.
pub fn support_of(dists: &[corrugation::speed::SpeedDistribution]) -> (f64, f64) {
    dists
        .iter()
        .map(corrugation::growth::receptance::speed_support)
        .fold((1.0, 1.0), |(a, b), (lo, hi)| (a.min(lo), b.max(hi)))
}

/// The band and the sample count of the fit of D(s) (`model --physical`
/// on a track): `--fmin/--fmax/--points` where given; on a track with a
/// measured receptance the defaults are its band ([`measured_band`]) and,
/// where one receptance is measured at frequencies spaced evenly in ln f,
/// its own count of frequencies over that band, so that the samples fall
/// on the measured frequencies (between them a measured receptance is
/// interpolated, which no rational function follows closely); elsewhere
/// 20-3000 Hz and 400 samples.
pub fn fit_band(
    d: &TrackDerivation,
    fmin: Option<f64>,
    fmax: Option<f64>,
    points: Option<usize>,
) -> Result<(Band, usize)> {
    let default_points = 400;
    let Some((lo, hi)) = measured_band(d) else {
        return Ok((band(fmin, fmax)?, points.unwrap_or(default_points)));
    };
    let b = Band {
        fmin_hz: fmin.unwrap_or(lo),
        fmax_hz: fmax.unwrap_or(hi),
    };
    b.validate().map_err(|e| anyhow!("--{e}"))?;
    let on_nodes = match measured_frequencies(d).as_slice() {
        [f] if fmin.is_none() && fmax.is_none() && log_uniform(f) => Some(f.len()),
        _ => None,
    };
    Ok((b, points.or(on_nodes).unwrap_or(default_points)))
}

/// Whether the frequencies `f` are spaced evenly in ln f (to 1e-9 of a
/// step): the samples of [`fit_band`] then fall on them.
fn log_uniform(f: &[f64]) -> bool {
    let n = f.len();
    if n < 2 {
        return false;
    }
    let step = (f[n - 1] / f[0]).ln() / (n - 1) as f64;
    f.iter()
        .enumerate()
        .all(|(k, &x)| ((x / f[0]).ln() - k as f64 * step).abs() <= 1e-9 * step)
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
