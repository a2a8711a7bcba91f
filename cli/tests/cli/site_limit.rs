//! The site forecast past the linear model (issue 24, section 7): the time
//! to a limit that the forecast reaches only past a band's linear limit is
//! outside the model (no number of days, in the JSON, the report and the
//! plot); a forecast that stays below keeps the number of the linear
//! computation; the depth is drawn on a log10 axis that shows the limit and
//! the linear limit.

use std::path::Path;

use corrugation::figures::{CurveStyle, Scale};
use corrugation::roughness::Profile;
use corrugation::site::{Limit, SiteAssessment, SiteDynamics, SiteFile, SiteInputs, assess};
use corrugation::{ModalModel, Result};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/site");

/// The inputs of the example site file `name` in examples/site.
fn site_inputs(name: &str) -> SiteInputs {
    let site = Path::new(DIR).join(name);
    let text = std::fs::read_to_string(&site).unwrap();
    let f = SiteFile::from_toml_str(&text)
        .unwrap()
        .relative_to(Path::new(DIR));
    f.inputs(Some(&site), |p: &Path| std::fs::read_to_string(p))
        .unwrap()
}

/// `inputs` with the modal model's wheel load removed: the linear
/// computation unchecked against the linear limit (as before issue 24).
fn without_wheel_load(inputs: &SiteInputs) -> SiteInputs {
    let mut plain = inputs.clone();
    match &mut plain.model {
        SiteDynamics::Modal(m) => *m = m.with_wheel_load(None).unwrap(),
        _ => panic!("a modal model"),
    }
    plain
}

/// The first day on which some band's level reached its linear limit, and
/// the band, from the bands' own days (independent of
/// `linear_model_passes`).
fn first_band_end(a: &SiteAssessment, optimal: bool) -> Option<(f64, f64)> {
    let f = a.forecast.as_ref().unwrap();
    f.bands
        .iter()
        .filter_map(|b| {
            let d = if optimal {
                b.optimal_linear_limit_days
            } else {
                b.observed_linear_limit_days
            };
            d.map(|d| (d, b.nominal_mm))
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))
}

#[test]
fn the_readme_example_gives_no_days_past_the_linear_limit() {
    // The README's command, on the shipped example (its model has Table 1's
    // 66 kN wheel load).
    let shared = crate::shared::example_site();
    let (out, run) = (&shared.dir, &shared.output);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("site.json")).unwrap()).unwrap();
    // The 80 mm band (which holds the 70 mm corrugation's line, 2 um rms)
    // is beyond its linear limit now: a sine of 0.227 um amplitude at
    // 80 mm touches zero contact force at a speed of the observed 99 %.
    let bands = v["forecast"]["bands"].as_array().unwrap();
    let b80 = bands.iter().find(|b| b["nominal_mm"] == 80.0).unwrap();
    let (l0, lim) = (
        b80["initial_db"].as_f64().unwrap(),
        b80["linear_limit_db"].as_f64().unwrap(),
    );
    assert!(l0 > lim, "{l0} <= {lim}");
    let z = b80["linear_limit_amplitude_m"].as_f64().unwrap();
    assert!((lim - 20.0 * (z / (2f64.sqrt() * 1e-6)).log10()).abs() < 1e-9);
    for speeds in ["observed", "optimal"] {
        let c = &v["time_to_limit"][speeds];
        assert_eq!(c["status"], "beyond_linear_limit", "{c}");
        assert!(c["passes"].is_null() && c["days"].is_null(), "{c}");
        assert_eq!(c["linear_model_passes"], 0.0);
        assert!(
            c["note"]
                .as_str()
                .unwrap()
                .contains("outside the linear model")
        );
    }
    assert_eq!(v["time_to_limit"]["observed"]["linear_limit_band_mm"], 80.0);
    // Every forecast depth is flagged outside the linear model.
    let flags = v["forecast"]["observed_depth_outside_linear_model"]
        .as_array()
        .unwrap();
    assert!(!flags.is_empty() && flags.iter().all(|f| f == true));
    // The report's table says so in the days column, and no number of days
    // stands in a row of the time to the limit; so does the summary.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = report.split("## Time to the limit").nth(1).unwrap();
    let table = section.split("\n\n").nth(1).unwrap();
    for row in table.lines().skip(2) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[2], "outside the model", "{row}");
        assert_eq!(cells[3], "outside the model", "{row}");
    }
    let summary = String::from_utf8_lossy(&run.stdout);
    assert!(!summary.contains(" days ("), "{summary}");
    assert!(summary.contains("outside the linear model"), "{summary}");
    let png = std::fs::read(out.join("site.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// The doc example of `site::assess_with_progress`, with Table 1's wheel
/// load: 1 m at 2 mm holding a sine of `amplitude` (m) at 71.4 mm, and a
/// depth limit of `limit` (m).
fn sine_site(amplitude: f64, limit: f64, wheel_load: Option<f64>) -> Result<SiteAssessment> {
    let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0]
        .iter()
        .map(|v| v / 3.6)
        .collect();
    let (n, dx, periods) = (500, 2e-3, 14.0);
    let x: Vec<f64> = (0..n).map(|j| j as f64 * dx).collect();
    let z: Vec<f64> = (0..n)
        .map(|j| amplitude * (std::f64::consts::TAU * periods * (j as f64 + 0.5) / n as f64).cos())
        .collect();
    let model = ModalModel::example(2e-7).with_wheel_load(wheel_load)?;
    let mut inputs = SiteInputs::new(model, speeds, 1200.0);
    inputs.profile = Some(Profile::from_samples(&x, &z)?);
    inputs.limit = Some(Limit::Depth(limit));
    assess(&inputs)
}

#[test]
fn a_forecast_below_the_linear_limit_keeps_its_number() {
    // A 10 nm sine under depth limits from 0.3 um to 30 um peak to peak: the
    // linear computation (no wheel load) gives its crossing; with the wheel
    // load the crossing keeps exactly that number where it comes before the
    // first band's linear limit, and is outside the model (null) where not.
    let (mut within, mut beyond) = (0, 0);
    for limit_um in [0.3, 3.0, 10.0, 30.0] {
        let plain = sine_site(1e-8, limit_um * 1e-6, None).unwrap();
        let checked = sine_site(1e-8, limit_um * 1e-6, Some(66e3)).unwrap();
        let (p, c) = (
            plain.time_to_limit.unwrap().observed,
            checked.time_to_limit.as_ref().unwrap().observed.clone(),
        );
        assert_eq!(p.status, "linear_limit_unknown");
        let n = p.passes.unwrap();
        let (day, band) = first_band_end(&checked, false).unwrap();
        assert_eq!(c.linear_model_days, Some(day));
        assert_eq!(c.linear_limit_band_mm, Some(band));
        let m = c.linear_model_passes.unwrap();
        assert!((m / 1200.0 - day).abs() <= 1e-12 * day, "{m} {day}");
        if n < m {
            within += 1;
            assert_eq!(c.status, "within_linear_model");
            assert_eq!((c.passes, c.days), (p.passes, p.days));
        } else {
            beyond += 1;
            assert_eq!(c.status, "beyond_linear_limit");
            assert_eq!((c.passes, c.days), (None, None));
        }
    }
    // The linear limit here (of the 80 mm band, at its centre 79.4 mm, off
    // the resonance of these narrow speeds) is a sine of 4.14 um amplitude:
    // 8.3 um peak to peak, between the limits.
    assert!(
        within >= 1 && beyond >= 1,
        "{within} within, {beyond} beyond"
    );
}

#[test]
fn the_track_example_stays_below_its_linear_limit_and_keeps_its_days() {
    // examples/site/track.toml: the 60E1 track, filter on; no band reaches
    // its linear limit within the 50-year horizon, so the time to the
    // 0.05 mm limit is the linear computation's: the depth of the profile
    // rebuilt with grown lines brackets 0.05 mm at the pass before and at
    // the crossing (the previous computation, by another route).
    let a = assess(&site_inputs("track.toml")).unwrap();
    let t = a.time_to_limit.as_ref().unwrap();
    assert_eq!(first_band_end(&a, false), None);
    for (c, optimal) in [(&t.observed, false), (&t.optimal, true)] {
        assert_eq!(c.status, "within_linear_model");
        assert_eq!(c.linear_model_passes, None);
        let n = c.passes.unwrap();
        let ppd = a.passes_per_day;
        let d = a.depth_mm(&[(n - 1.0) / ppd, n / ppd]).unwrap();
        let d = if optimal { d.optimal_mm } else { d.observed_mm };
        assert!(d[0] < 0.05 && d[1] >= 0.05, "{d:?}");
        assert_eq!(c.days, Some(n / ppd));
    }
    // Its depth figure: solid curves only (no extrapolation), the limit
    // line and the linear limit line (its critical band's 2 Z_lim, above
    // the depth curves) on a log axis holding both.
    let fig = a.depth_figure().unwrap();
    assert!(fig.curves.iter().all(|c| !c.label.contains("outside")));
    let Scale::Log10(axis) = fig.y_scale else {
        panic!("a log axis");
    };
    let (bottom, top) = (10f64.powi(axis.lo), 10f64.powi(axis.hi));
    let lin = fig
        .curves
        .iter()
        .find(|c| c.label.starts_with("linear limit"))
        .unwrap();
    assert!(
        bottom <= 0.05 && 0.05 < lin.y[0] && lin.y[0] <= top,
        "{lin:?}"
    );
    let observed = fig.curve("observed speeds").unwrap();
    assert!(observed.y.iter().all(|&d| d < lin.y[0]));
}

#[test]
fn the_depth_figure_shows_the_limit_and_the_linear_limit_on_a_log_axis() {
    let a = assess(&site_inputs("site.toml")).unwrap();
    let fig = a.depth_figure().unwrap();
    let Scale::Log10(axis) = fig.y_scale else {
        panic!("the depth is drawn on a log10 axis");
    };
    let (bottom, top) = (10f64.powi(axis.lo), 10f64.powi(axis.hi));
    let limit = fig.curve("limit 0.05 mm").unwrap();
    assert!(bottom < 0.05 && 0.05 < top);
    assert_eq!(limit.y, vec![0.05, 0.05]);
    // The linear limit as a depth: twice the linear-limit amplitude of the
    // band of the 10-100 mm depth band furthest past its linear limit at
    // the last forecast time (the 80 mm band, 0.227 um), in mm, visible on
    // the axis, two decades below the limit.
    let f = a.forecast.as_ref().unwrap();
    let last = f.observed_db.last().unwrap();
    let (_, least, band) = f
        .bands
        .iter()
        .zip(last)
        .filter(|(b, _)| (0.01..=0.1).contains(&b.centre_m))
        .map(|(b, l)| {
            let excess = l - b.linear_limit_db.unwrap();
            (excess, b.linear_limit_amplitude_m.unwrap(), b.nominal_mm)
        })
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .unwrap();
    assert_eq!(band, 80.0);
    let lin = fig
        .curves
        .iter()
        .find(|c| c.label.starts_with("linear limit"))
        .unwrap();
    assert!((lin.y[0] - 2e3 * least).abs() < 1e-15, "{lin:?}");
    assert!(bottom <= lin.y[0] && lin.y[0] < 0.05 / 100.0);
    // The profile is beyond the linear limit now: both depth curves are
    // dashed extrapolations from now on, labelled outside the model, and
    // start at the measured depth.
    let depth: Vec<_> = fig
        .curves
        .iter()
        .filter(|c| c.label.contains("speeds") || c.label.contains("policy"))
        .collect();
    assert_eq!(depth.len(), 2);
    for c in depth {
        assert_eq!(c.style, CurveStyle::Dashed, "{}", c.label);
        assert!(c.label.contains("outside the model"), "{}", c.label);
        assert_eq!(c.x[0], 0.0);
        assert!((c.y[0] - f.profile.peak_to_peak_mm_now).abs() < 1e-15);
    }
    // Without the wheel load the same forecast is solid (unchecked), and
    // the figure has no linear-limit line.
    let plain = assess(&without_wheel_load(&site_inputs("site.toml"))).unwrap();
    let fig = plain.depth_figure().unwrap();
    assert!(fig.curves.iter().all(|c| c.style == CurveStyle::Line));
    assert!(fig.note.unwrap().contains("no wheel_load"));
}
