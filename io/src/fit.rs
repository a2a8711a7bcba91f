//! The fitted model of a real track as a file (docs/model.md, "The fitted
//! model"): D(s) = k_c G / (1 + k_c G) of a track file fitted by vector
//! fitting with D(0) = 1 over a band of frequencies, Hz ([`fit_track`],
//! the request's defaults those of [`corrugation::fit::FitOptions`]), and
//! the fitted model's TOML with the fit told in its header comments
//! ([`fitted_toml`]).
//!
//! # Example
//!
//! ```
//! use corrugation_io::fit::FitRequest;
//! let r = FitRequest { tolerance: Some(1e-4), ..FitRequest::default() };
//! let o = r.options();
//! assert_eq!((o.tolerance, o.max_order), (1e-4, 40));
//! ```

use std::path::Path;
use std::time::Instant;

use anyhow::{Result, anyhow};
use corrugation::ModalModel;
use corrugation::fit::{FitOptions, RationalFit, fit_pass_dynamics};
use corrugation::formats::push_f64;
use corrugation::growth::receptance::Band;
use corrugation::growth::track_report;
use corrugation::physical::track::TrackDerivation;

use crate::checks::WorkBudget;

/// What the fit of D(s) is asked for: the band (Hz) and samples (the
/// defaults of a track where `None`), the tolerance (max |D_fit - D| /
/// max |1 - D|) and the largest order (poles).
#[derive(Debug, Clone, Copy, Default)]
pub struct FitRequest {
    /// Lowest frequency of the fit, Hz.
    pub fmin: Option<f64>,
    /// Highest frequency of the fit, Hz.
    pub fmax: Option<f64>,
    /// Samples of D over the band.
    pub points: Option<usize>,
    /// The fit error to meet (default 1e-3).
    pub tolerance: Option<f64>,
    /// The largest order tried (default 40).
    pub max_order: Option<usize>,
}

impl FitRequest {
    /// The options of the fit: the tolerance and the largest order asked
    /// for, the rest [`FitOptions::default`].
    pub fn options(&self) -> FitOptions {
        let defaults = FitOptions::default();
        FitOptions {
            tolerance: self.tolerance.unwrap_or(defaults.tolerance),
            max_order: self.max_order.unwrap_or(defaults.max_order),
            ..defaults
        }
    }
}

/// A fit of D(s) and what came with it.
pub struct Fitted {
    /// The rational fit.
    pub fit: RationalFit,
    /// The fitted model (the section form).
    pub model: ModalModel,
    /// The samples fitted.
    pub points: usize,
    /// The fit's run time, s.
    pub seconds: f64,
}

/// The fitted model of the track `d` read from `path`: D(s) fitted on
/// `points` samples over `band` with `options` ([`fit_pass_dynamics`]),
/// and the model of the fit ([`TrackDerivation::fitted_model`]). Errors
/// name the file (and the band of a fit that fails).
pub fn fit_track(
    d: &TrackDerivation,
    path: &Path,
    band: Band,
    points: usize,
    options: &FitOptions,
) -> Result<Fitted> {
    let start = Instant::now();
    let fit = fit_pass_dynamics(&d.transfer, [band.fmin_hz, band.fmax_hz], points, options)
        .map_err(|e| {
            anyhow!(
                "{}: the fit of D(s) over {} to {} Hz: {e}",
                path.display(),
                band.fmin_hz,
                band.fmax_hz
            )
        })?;
    let seconds = start.elapsed().as_secs_f64();
    let model = d
        .fitted_model(fit.clone())
        .map_err(|e| anyhow!("{}: the fitted model: {e}", path.display()))?;
    Ok(Fitted {
        fit,
        model,
        points,
        seconds,
    })
}

/// The fitted model of the track `d` read from `path` as `request` asks:
/// its band (Hz) and samples, or the track's defaults
/// ([`track_report::fit_band`]; a refused band's field written as the
/// front end names it, `prefix` before the field's name: `--` for the
/// command line's `--fmin`), the fit's memory and time checked against
/// `budget` ([`corrugation::estimate::fit`]) before it runs, then
/// [`fit_track`]. Errors name the file.
pub fn fit_within(
    d: &TrackDerivation,
    path: &Path,
    request: FitRequest,
    budget: &dyn WorkBudget,
    prefix: &str,
) -> Result<Fitted> {
    let (band, points) = track_report::fit_band(d, request.fmin, request.fmax, request.points)
        .map_err(|e| match e {
            corrugation::Error::InvalidParameter { .. } => anyhow!("{prefix}{e}"),
            other => anyhow!("{other}"),
        })?;
    let options = request.options();
    let work = corrugation::estimate::fit(points, options.max_order);
    budget.check_work(
        &format!(
            "the fit of D(s) on {points} samples up to order {}",
            options.max_order
        ),
        work.bytes,
        work.seconds,
    )?;
    fit_track(d, path, band, points, &options)
}

/// The fitted model's TOML (the form every `--model` loads) under comments
/// that say what it is: D(s) of the physical parameters `file` with the
/// track at `d`'s contact position, the order and the fit error on the
/// samples.
pub fn fitted_toml(file: &str, d: &TrackDerivation, fitted: &Fitted) -> String {
    let mut error = String::new();
    push_f64(&mut error, fitted.fit.error);
    format!(
        "# Fitted model of D(s) = k_c G / (1 + k_c G) (docs/model.md, \"The fitted model\")\n\
         # from physical parameters {file} (track at {}), by vector fitting with D(0) = 1:\n\
         # order {}, fit error max |D_fit - D| / max |1 - D| = {error} on {} samples over \n\
         # fit_band_hz. A(s; a) = 1 + K_b H(k)^2 (1 - D(a s)).\n{}",
        d.contact_position,
        fitted.fit.order(),
        fitted.points,
        fitted.model.to_toml_string()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::growth::source::Source;
    use corrugation::plausible::Plausibility;

    #[test]
    fn the_fitted_toml_loads_back_to_the_fitted_model() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/track-60e1-physical.toml");
        let d = match crate::sources::load_physical(&path, None, &mut Plausibility::strict()) {
            Ok(Source::Track(d)) => *d,
            _ => panic!("a track file"),
        };
        let band = Band {
            fmin_hz: 50.0,
            fmax_hz: 2000.0,
        };
        let request = FitRequest {
            tolerance: Some(1e-2),
            ..FitRequest::default()
        };
        let fitted = fit_track(&d, &path, band, 120, &request.options()).unwrap();
        assert!(fitted.fit.error <= 1e-2, "{}", fitted.fit.error);
        let text = fitted_toml("t.toml", &d, &fitted);
        assert!(text.starts_with("# Fitted model of D(s)"), "{text}");
        assert!(text.contains(&format!("order {},", fitted.fit.order())));
        // The comments are comments: the TOML is the model's.
        assert_eq!(ModalModel::from_toml_str(&text).unwrap(), fitted.model);
        // The band is named where the fit cannot be made.
        let bad = Band {
            fmin_hz: 50.0,
            fmax_hz: 2000.0,
        };
        let e = fit_track(&d, &path, bad, 1, &request.options());
        let e = e.err().expect("one sample is too few").to_string();
        assert!(e.contains("the fit of D(s) over 50 to 2000 Hz"), "{e}");
    }

    #[test]
    fn a_fit_within_the_budget_is_the_fit_of_its_band_and_a_refused_one_runs_none() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/track-60e1-physical.toml");
        let front = crate::checks::tests::Recording::new(false);
        let d = crate::sources::track(&path, None, &front).unwrap();
        let request = FitRequest {
            fmin: Some(50.0),
            fmax: Some(2000.0),
            points: Some(120),
            tolerance: Some(1e-2),
            max_order: None,
        };
        let fitted = fit_within(&d, &path, request, &front, "--").unwrap();
        let band = Band {
            fmin_hz: 50.0,
            fmax_hz: 2000.0,
        };
        let direct = fit_track(&d, &path, band, 120, &request.options()).unwrap();
        assert_eq!(fitted.model, direct.model);
        assert_eq!(
            front.work.borrow().as_slice(),
            ["the fit of D(s) on 120 samples up to order 40"]
        );
        // A budget that refuses: the refusal is the error.
        let tight = crate::checks::tests::Recording {
            max_seconds: 0.0,
            ..crate::checks::tests::Recording::new(false)
        };
        let e = fit_within(&d, &path, request, &tight, "--").err().unwrap();
        assert!(e.to_string().ends_with(": too long"), "{e}");
        // A refused band names the field with the front end's prefix.
        let inverted = FitRequest {
            fmin: Some(3000.0),
            fmax: Some(100.0),
            ..request
        };
        let e = fit_within(&d, &path, inverted, &front, "--").err().unwrap();
        assert!(e.to_string().starts_with("--fm"), "{e}");
    }
}
