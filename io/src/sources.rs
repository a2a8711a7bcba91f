//! The sources of an analysis read from their files, with the files they
//! name read relative to their folder, and the file named in every error:
//! a physical file ([`load_physical`]: its `[track]` with a measured
//! receptance's CSV and a wheel's, or its `[rail]` layers derived to a
//! modal model; its track alone, [`track`], or its derived model,
//! [`derive_physical`]; its parameters, [`physical_parameters`]), a train
//! ([`read_train`], and on a track [`train_on`]), a track file
//! with its measured receptance ([`load_track`]), a site file
//! ([`read_site_file`]), a speeds log
//! ([`read_speeds_log`], m/s, and its distribution, [`empirical`]) and a
//! speed-ratio file ([`read_speed_ratios`]).
//!
//! Each reader checks the values against their plausible ranges with the
//! [`Plausibility`] given; the front end shows and keeps its warnings.
//!
//! # Example
//!
//! ```
//! use corrugation::plausible::{Plausibility, check_observed_mean};
//! use corrugation_io::sources::load_physical;
//! let dir = env!("CARGO_MANIFEST_DIR");
//! let path = std::path::Path::new(dir).join("../examples/track-60e1-physical.toml");
//! let source = load_physical(&path, None, &mut Plausibility::strict()).unwrap();
//! assert!(matches!(source, corrugation::growth::source::Source::Track(_)));
//! ```

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};
use corrugation::Error;
use corrugation::formats::{SpeedUnit, parse_speed_log, parse_speed_ratios_with};
use corrugation::growth::request::{ChosenDistribution, DistributionRequest, MEAN_SPEED_WARNING};
use corrugation::growth::source::Source;
use corrugation::modal::FilterKind;
use corrugation::pass::ContactFilter;
use corrugation::physical::track::TrackDerivation;
use corrugation::physical::train::{TrainDerivation, derive_train};
use corrugation::physical::{Derivation, PhysicalParameters};
use corrugation::plausible::{Plausibility, check_observed_mean};
use corrugation::site::{SiteFile, SiteInputs};
use corrugation::track::spec::{TrackFile, TrackSpec};
use corrugation::train::Train;

use crate::checks::{Warnings, checked};
use crate::outputs::Outputs;
use crate::text::read_text;

/// The folder of `path`, against which the files it names are read.
fn folder(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new("."))
}

/// A physical file parsed once ([`Source::from_physical`]): its track, the
/// CSVs it names read relative to its folder and the contact filter
/// overridden by `filter` (`Hertz`: the Hertz line load of the contact's
/// semi-axis along the rail, m; `None`: H = 1), or its derived modal model
/// (`[rail]` layers, where the filter does not apply). Errors name the
/// file.
pub fn load_physical(
    path: &Path,
    filter: Option<FilterKind>,
    plausibility: &mut Plausibility,
) -> Result<Source> {
    let text = read_text(path)?;
    let named = |e: Error| anyhow!("{}: {e}", path.display());
    let files = Source::files_named(&text).map_err(named)?;
    let read = |p: &Option<String>| -> Result<Option<String>> {
        p.as_ref()
            .map(|p| read_text(&folder(path).join(p)))
            .transpose()
    };
    let track_csv = read(&files.track_measured)?;
    let wheel_csv = read(&files.wheel_receptance)?;
    let source = Source::from_physical(
        &text,
        track_csv.as_deref(),
        wheel_csv.as_deref(),
        plausibility,
    )
    .map_err(named)?;
    let (mut d, kind) = match (source, filter) {
        (Source::Track(d), Some(kind)) => (d, kind),
        (source, _) => return Ok(source),
    };
    let filter = match kind {
        FilterKind::None => ContactFilter::None,
        FilterKind::Hertz => ContactFilter::Hertz {
            semi_axis: d.contact.semi_axis_rolling,
        },
    };
    d.transfer = d.transfer.clone().with_filter(filter);
    Ok(Source::Track(d))
}

/// The physical parameters of the file `path`
/// ([`PhysicalParameters::from_toml_str_with`]), checked against their
/// plausible ranges as `warnings` allows, its warnings kept naming the
/// file; errors name the file.
pub fn physical_parameters(path: &Path, warnings: &dyn Warnings) -> Result<PhysicalParameters> {
    let text = read_text(path)?;
    checked(warnings, path, |p| {
        PhysicalParameters::from_toml_str_with(&text, p)
            .map_err(|e| anyhow!("{}: {e}", path.display()))
    })
}

/// The modal model of a physical file with `[rail]` layers (`text`, read
/// from `path`): its parameters ([`physical_parameters`]' checks) derived
/// by [`corrugation::physical::derive_with`] (the Hertz contact, the
/// lumped modes, the wear gain), whose own range checks follow
/// `warnings` but keep no warning (the parameters' warnings are the
/// file's). Errors name the file.
pub fn derive_physical(path: &Path, text: &str, warnings: &dyn Warnings) -> Result<Derivation> {
    let named = |e: Error| anyhow!("{}: {e}", path.display());
    let params = checked(warnings, path, |p| {
        PhysicalParameters::from_toml_str_with(text, p).map_err(named)
    })?;
    corrugation::physical::derive_with(&params, &mut Plausibility::new(warnings.allows()))
        .map_err(named)
}

/// The track of a physical file with a `[track]` table ([`load_physical`],
/// the contact filter overridden by `filter`, its warnings kept as
/// `warnings` says); a file with `[rail]` layers is refused, naming it.
pub fn track(
    path: &Path,
    filter: Option<FilterKind>,
    warnings: &dyn Warnings,
) -> Result<TrackDerivation> {
    match checked(warnings, path, |p| load_physical(path, filter, p))? {
        Source::Track(d) => Ok(*d),
        Source::Model(_) => Err(anyhow!(
            "{}: no [track] table (a physical file with [rail] layers is a modal model)",
            path.display()
        )),
    }
}

/// The train of the file `path` ([`read_train`], its warnings kept as
/// `warnings` says) on the track of `d` (its mean speed and filter as
/// `d.transfer` has them now), each wheel's contact derived
/// ([`derive_train`]); errors name the file.
pub fn train_on(
    path: &Path,
    d: &TrackDerivation,
    warnings: &dyn Warnings,
) -> Result<TrainDerivation> {
    let train = checked(warnings, path, |p| read_train(path, p))?;
    derive_train(d, &train).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The train of the file `path` ([`Train::from_toml_str`]), its wheels'
/// measured receptances read relative to its folder; errors name the file,
/// the field, the value and the reason.
pub fn read_train(path: &Path, plausibility: &mut Plausibility) -> Result<Train> {
    let text = read_text(path)?;
    let named = |e: Error| anyhow!("{}: {e}", path.display());
    let train = Train::from_toml_str(&text, plausibility).map_err(named)?;
    let texts = train
        .files_named()
        .into_iter()
        .map(|f| Ok((f.clone(), read_text(&folder(path).join(&f))?)))
        .collect::<Result<Vec<_>>>()?;
    train
        .with_wheel_receptances(&texts, plausibility)
        .map_err(named)
}

/// A track file (docs/formats.md, "Track file") and the measured CSV it
/// names (relative to its folder; declared to `outputs` as the input
/// `measured`, so that no output overwrites it): the track and the CSV's
/// path. Errors name the file they are about (a bad line or number of the
/// CSV names the CSV).
pub fn load_track(
    path: &Path,
    outputs: &mut Outputs,
    plausibility: &mut Plausibility,
) -> Result<(TrackSpec, Option<PathBuf>)> {
    let text = read_text(path)?;
    let file = TrackFile::from_toml_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let csv_path = match (file.support.as_str(), file.measured_path()) {
        ("measured", Some(p)) => Some(path.parent().unwrap_or(Path::new("")).join(p)),
        _ => None,
    };
    let csv = match &csv_path {
        Some(p) => {
            outputs.input("measured", p);
            let raw = file.measured_path().unwrap_or_default();
            let text = read_text(p)
                .map_err(|e| anyhow!("{}: measured = {raw:?}: {e:#}", path.display()))?;
            Some(text)
        }
        None => None,
    };
    let spec = file
        .into_spec_with(csv.as_deref(), plausibility)
        .map_err(|e| match &csv_path {
            Some(p) if matches!(e, Error::Line { .. } | Error::Parse { .. }) => {
                anyhow!("{}: {e}", p.display())
            }
            _ => anyhow!("{}: {e}", path.display()),
        })?;
    Ok((spec, csv_path))
}

/// A site TOML (docs/formats.md, "Site file"), the paths it names made
/// relative to its folder ([`SiteFile::relative_to`]); errors name the
/// file.
pub fn read_site_file(path: &Path) -> Result<SiteFile> {
    let f = SiteFile::from_toml_str(&read_text(path)?)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(f.relative_to(path.parent().unwrap_or(Path::new(""))))
}

/// Observed pass speeds, m/s, from a speeds log ([`parse_speed_log`]: a
/// CSV column `speed_kmh`, `speed_ms` or `speed` in `unit`, or one number
/// a line); errors name the file, the line, the value and the reason.
pub fn read_speeds_log(path: &Path, unit: Option<SpeedUnit>) -> Result<Vec<f64>> {
    parse_speed_log(&read_text(path)?, unit).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The empirical distribution of the observed speeds of the log `log`
/// ([`read_speeds_log`], [`DistributionRequest::empirical`]), its mean
/// speed (m/s) checked against the model's `model_mean_speed`
/// ([`check_observed_mean`]: a log in the wrong unit); errors name the log.
pub fn empirical(
    request: &DistributionRequest,
    log: &Path,
    unit: Option<SpeedUnit>,
    model_mean_speed: f64,
    plausibility: &mut Plausibility,
) -> Result<ChosenDistribution> {
    let named = |e: Error| anyhow!("{}: {e}", log.display());
    let speeds = read_speeds_log(log, unit)?;
    let chosen = request
        .empirical(&speeds)
        .map_err(|e| anyhow!("{}: {e}", log.display()))?;
    if let Some(mean) = chosen.observed_mean_speed {
        check_observed_mean(plausibility, mean, model_mean_speed).map_err(named)?;
    }
    Ok(chosen)
}

/// [`empirical`] under a plausibility check as `warnings` allows (its
/// warnings kept naming the log), with [`mean_speed_warning`]: the
/// distribution and the warning to show, if any.
pub fn observed(
    request: &DistributionRequest,
    log: &Path,
    unit: Option<SpeedUnit>,
    model_mean_speed: f64,
    warnings: &dyn Warnings,
) -> Result<(ChosenDistribution, Option<String>)> {
    let chosen = checked(warnings, log, |p| {
        empirical(request, log, unit, model_mean_speed, p)
    })?;
    let warning = mean_speed_warning(log, &chosen, model_mean_speed);
    Ok((chosen, warning))
}

/// The warning where the mean observed speed of `chosen` (from the log
/// `log`) differs from the model's `model_mean_speed` (m/s) by more than
/// [`MEAN_SPEED_WARNING`] (relative): the log's mean is used.
pub fn mean_speed_warning(
    log: &Path,
    chosen: &ChosenDistribution,
    model_mean_speed: f64,
) -> Option<String> {
    let mean = chosen.observed_mean_speed?;
    let rel = mean / model_mean_speed - 1.0;
    (rel.abs() > MEAN_SPEED_WARNING).then(|| {
        format!(
            "{}: mean observed speed {:.3} m/s differs by {:+.1} % from the model's mean_speed {:.3} m/s; using the log's mean",
            log.display(),
            mean,
            100.0 * rel,
            model_mean_speed
        )
    })
}

/// Each speed log's mean speed (m/s) against its model's mean speed
/// ([`SiteInputs::observed_means`], [`check_observed_mean`]: a log in
/// m/s under a `speed_kmh` header is 1/3.6 of it), each under its own
/// plausibility check as `warnings` allows; a refusal names the log.
pub fn check_observed_means(inputs: &SiteInputs, warnings: &dyn Warnings) -> Result<()> {
    for (log, mean, model_mean) in inputs.observed_means() {
        checked(warnings, Path::new(&log), |p| {
            check_observed_mean(p, mean, model_mean).map_err(|e| anyhow!("{log}: {e}"))
        })?;
    }
    Ok(())
}

/// Pass speed ratios (pass speed / mean speed) from a text file of one a
/// line ([`parse_speed_ratios_with`]); a refused line is reported as
/// `path:line: reason`.
pub fn read_speed_ratios(path: &Path, plausibility: &mut Plausibility) -> Result<Vec<f64>> {
    parse_speed_ratios_with(&read_text(path)?, plausibility).map_err(|e| match e {
        Error::Line { line, reason, .. } => anyhow!("{}:{line}: {reason}", path.display()),
        e => anyhow!("{}: {e}", path.display()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples")
            .join(name)
    }

    #[test]
    fn a_filter_override_is_the_hertz_line_load_or_none() {
        let path = example("track-60e1-physical.toml");
        let strict = &mut Plausibility::strict();
        let mut track = |f| match load_physical(&path, f, strict).unwrap() {
            Source::Track(d) => *d,
            Source::Model(_) => panic!("a track file"),
        };
        let none = track(Some(FilterKind::None));
        assert_eq!(none.transfer.filter(), ContactFilter::None);
        let hertz = track(Some(FilterKind::Hertz));
        assert_eq!(
            hertz.transfer.filter(),
            ContactFilter::Hertz {
                semi_axis: hertz.contact.semi_axis_rolling
            }
        );
        // A [rail] layers file is its modal model, whatever the filter.
        let layers = example("table1-physical.toml");
        let m = load_physical(&layers, Some(FilterKind::None), strict).unwrap();
        assert!(matches!(m, Source::Model(_)));
    }

    #[test]
    fn a_trains_wheels_stand_on_the_track_and_a_rail_file_has_no_track() {
        let front = crate::checks::tests::Recording::new(false);
        let d = track(&example("track-60e1-physical.toml"), None, &front).unwrap();
        let t = train_on(&example("train-bogie.toml"), &d, &front).unwrap();
        // The bogie's two wheels, each with its contact on this track.
        assert_eq!((t.contacts.len(), t.transfer.wheels().len()), (2, 2));
        let e = track(&example("table1-physical.toml"), None, &front).unwrap_err();
        assert!(
            e.to_string().ends_with(
                "no [track] table (a physical file with [rail] layers is a modal model)"
            )
        );
        // A [rail] file's parameters derive to the paper's Table 1 model.
        let rail = example("table1-physical.toml");
        let derived = derive_physical(&rail, &read_text(&rail).unwrap(), &front).unwrap();
        let params = physical_parameters(&rail, &front).unwrap();
        assert_eq!(
            derived.model,
            corrugation::physical::derive(&params).unwrap().model
        );
    }

    #[test]
    fn logs_and_ratio_files_name_the_line_they_refuse() {
        let d = tempfile::tempdir().unwrap();
        let log = d.path().join("log.csv");
        std::fs::write(&log, "speed_kmh\n36\n72\n").unwrap();
        // km/h to m/s: 36 km/h = 10 m/s exactly.
        assert_eq!(read_speeds_log(&log, None).unwrap(), [10.0, 20.0]);
        let request = DistributionRequest {
            dist: corrugation::growth::request::DistName::Empirical,
            std: None,
            width95: None,
            lower: None,
            mode: None,
            upper: None,
            observed: true,
        };
        let chosen = empirical(&request, &log, None, 15.0, &mut Plausibility::strict()).unwrap();
        assert_eq!(chosen.observed_mean_speed, Some(15.0));
        assert_eq!(mean_speed_warning(&log, &chosen, 15.0), None);
        // 15 m/s against 12.5: +20 %, beyond the 10 % of the warning.
        let w = mean_speed_warning(&log, &chosen, 12.5).unwrap();
        assert!(w.contains("differs by +20.0 %"), "{w}");
        // The same under a front end's checks, with the warning to show.
        let front = crate::checks::tests::Recording::new(false);
        let (again, warning) = observed(&request, &log, None, 12.5, &front).unwrap();
        assert_eq!((again.observed_mean_speed, warning), (Some(15.0), Some(w)));
        let ratios = d.path().join("r.txt");
        std::fs::write(&ratios, "1.0\n0.9\nfast\n").unwrap();
        let e = read_speed_ratios(&ratios, &mut Plausibility::strict()).unwrap_err();
        assert!(
            e.to_string()
                .starts_with(&format!("{}:3: ", ratios.display())),
            "{e}"
        );
        let e = read_train(&d.path().join("none.toml"), &mut Plausibility::strict());
        assert!(e.unwrap_err().to_string().contains("none.toml"));
    }
}
