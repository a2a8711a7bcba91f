//! End-to-end checks of `corrugation site` on the shipped SYNTHETIC example
//! site (examples/site), against independent evaluations.

use std::path::Path;
use std::process::Command;

use corrugation::ModalModel;
use corrugation::optimize::{SpeedMixture, verify_mixture};

use crate::shared::SITE;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/site");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

/// The example's speeds read with a hand-written parser (m/s).
fn example_speeds() -> Vec<f64> {
    std::fs::read_to_string(Path::new(DIR).join("speeds.csv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("pass"))
        .map(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap() / 3.6)
        .collect()
}

#[test]
fn example_site_end_to_end() {
    let shared = crate::shared::example_site();
    let (out, run) = (&shared.dir, &shared.output);
    for f in ["report.md", "site.json", "site.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("site.json")).unwrap()).unwrap();
    // With --out-dir stdout carries a short summary (issue 15: not the
    // 41 KB JSON): the files written and the time to the limit. The
    // example's model has Table 1's wheel load, and its profile is already
    // beyond the linear limit (issue 24): the time to the limit is outside
    // the model, no number of days (tests/site_limit.rs checks the numbers).
    let summary = String::from_utf8_lossy(&run.stdout);
    assert!(summary.len() < 2000, "{summary}");
    assert!(
        summary.contains("site.json") && summary.contains("report.md"),
        "{summary}"
    );
    assert!(v["time_to_limit"]["observed"]["days"].is_null());
    assert!(summary.contains("outside the linear model"), "{summary}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("| observed | outside the model | outside the model |"),
        "{report}"
    );
    // Without --out-dir, stdout carries the same JSON as site.json.
    let json_run = bin().args(["site", "--site", SITE]).output().unwrap();
    assert!(json_run.status.success());
    let stdout: serde_json::Value = serde_json::from_slice(&json_run.stdout).unwrap();
    assert_eq!(stdout, v);

    // The observed mean speed is the log's mean (sum of 400 values: 1e-12).
    let speeds = example_speeds();
    assert_eq!(speeds.len(), 400);
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    let o = &v["observed"];
    assert!((o["mean_speed_ms"].as_f64().unwrap() - mean).abs() < 1e-12 * mean);
    // G_r under the observed speeds, recomputed here with the optimizer's
    // own mixture quadrature (an independent code path from growth::
    // growth_rate that the command uses): both claim ~1e-8; allow 1e-6.
    let model = ModalModel::from_toml_str(
        &std::fs::read_to_string(Path::new(DIR).join("model.toml")).unwrap(),
    )
    .unwrap()
    .with_mean_speed(mean)
    .unwrap();
    let ratios: Vec<f64> = speeds.iter().map(|s| s / mean).collect();
    let mix = SpeedMixture::from_nodes(ratios.clone(), vec![1.0; ratios.len()]).unwrap();
    let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ratios.iter().copied().fold(0.0, f64::max);
    let band = corrugation::optimize::default_band(std::slice::from_ref(&model), lo, hi);
    let check = verify_mixture(std::slice::from_ref(&model), &mix, band, 0.0021 / 8.0);
    let g_obs = o["growth_rate"].as_f64().unwrap();
    assert!(
        (check.log_growth.exp_m1() - g_obs).abs() < 1e-6 * g_obs,
        "{check:?} vs {g_obs}"
    );
    // Dominant wavelength = V / f_peak, near the 297.5 Hz contact mode seen
    // through the spread (within 10 %).
    let lam = o["dominant_wavelength_m"].as_f64().unwrap();
    let f = o["dominant_frequency_hz"].as_f64().unwrap();
    assert!((lam - mean / f).abs() < 1e-12);
    assert!((f / 297.53 - 1.0).abs() < 0.1, "{f}");

    // The optimal policy within the observed range is no worse than the
    // observed speeds (which are themselves a feasible policy there, up to
    // the atom grid), and no worse than each feasible candidate.
    let p = &v["optimal"];
    let g_opt = p["growth_rate"].as_f64().unwrap();
    assert!(g_opt <= g_obs, "{g_opt} > {g_obs}");
    for c in p["policy"]["comparisons"].as_array().unwrap() {
        if c["feasible"].as_bool().unwrap() {
            assert!(
                g_opt <= c["growth_rate"].as_f64().unwrap() * (1.0 + 1e-4),
                "{c}"
            );
        }
    }
    // The policy's limits are the 0.5 % and 99.5 % quantiles of the kept
    // speeds (issue 15; they were the observed minimum and maximum): in a
    // log of 400 rows, none an outlier, the 2nd smallest and 2nd largest.
    assert_eq!(o["excluded_rows"].as_array().unwrap().len(), 0);
    assert_eq!(o["log_rows"], 400);
    let mut sorted = ratios.clone();
    sorted.sort_by(f64::total_cmp);
    assert!(sorted[0] == lo && sorted[399] == hi);
    let lim = p["policy"]["limits"].clone();
    assert!((lim["min_ratio"].as_f64().unwrap() - sorted[1]).abs() < 1e-15);
    assert!((lim["max_ratio"].as_f64().unwrap() - sorted[398]).abs() < 1e-15);
    let from = &o["limits_from"];
    assert_eq!(from["min_from"], "0.5 % quantile of the kept speeds");
    assert_eq!(from["max_from"], "99.5 % quantile of the kept speeds");
    assert_eq!(
        (from["passes_below"].as_u64(), from["passes_above"].as_u64()),
        (Some(1), Some(1))
    );

    // Spectrum: initial band levels from the profile; the 63 mm band holds
    // the synthetic 70.2 mm, 2 um rms corrugation (6.0 dB) over a background
    // of about -3 dB: between 6.0 and 8 dB.
    let bands = v["forecast"]["bands"].as_array().unwrap();
    let b63 = bands.iter().find(|b| b["nominal_mm"] == 63.0).unwrap();
    let l63 = b63["initial_db"].as_f64().unwrap();
    assert!((6.0..8.0).contains(&l63), "{l63}");
    // Short bands carry the contact-filter warning; long ones do not.
    let b10 = bands.iter().find(|b| b["nominal_mm"] == 10.0).unwrap();
    assert_eq!(b10["contact_filter_warning"], true);
    assert_eq!(b63["contact_filter_warning"], false);
    assert!(
        std::fs::read_to_string(out.join("report.md"))
            .unwrap()
            .contains("no contact filter")
    );
    // The levels at time 0 equal the initial levels; levels are finite.
    let times = v["forecast"]["times_days"].as_array().unwrap();
    assert_eq!(times[0], 0.0);
    for (i, b) in bands.iter().enumerate() {
        let l0 = v["forecast"]["observed_db"][0][i].as_f64().unwrap();
        assert!((l0 - b["initial_db"].as_f64().unwrap()).abs() < 1e-9);
    }
    // Far above every resonance (the 8 mm band, 2.8 kHz) ln g is nearly flat
    // across the band, so its level rises by ~ 20 log10(e) n ln g(centre):
    // the band's peak and centre rates bound it.
    let i8 = bands.iter().position(|b| b["nominal_mm"] == 8.0).unwrap();
    let last = times.len() - 1;
    let n = times[last].as_f64().unwrap() * v["passes_per_day"].as_f64().unwrap();
    let rise = v["forecast"]["observed_db"][last][i8].as_f64().unwrap()
        - v["forecast"]["observed_db"][0][i8].as_f64().unwrap();
    let r_peak = bands[i8]["observed_db_per_1000_passes_peak"]
        .as_f64()
        .unwrap()
        * n
        / 1000.0;
    assert!(
        rise <= r_peak + 1e-9 && rise > 0.5 * r_peak,
        "{rise} vs {r_peak}"
    );

    // Time to the 0.05 mm depth limit: outside the model under both (the
    // 63 and 80 mm bands are beyond their linear limits now); the linear
    // computation's days are checked in tests/site_limit.rs.
    let t = &v["time_to_limit"];
    for speeds in ["observed", "optimal"] {
        assert_eq!(t[speeds]["status"], "beyond_linear_limit");
        assert_eq!(t[speeds]["linear_model_passes"], 0.0);
    }
    let png = std::fs::read(out.join("site.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn limit_spectrum_and_flags_override_the_site_file() {
    let run = bin()
        .args(["site", "--site", SITE, "--limit-depth-mm", "0.1"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["time_to_limit"]["limit"]["peak_to_peak_mm"], 0.1);
    // A limit spectrum by flag replaces the file's depth limit.
    let run = &crate::shared::example_site_with_limit_spectrum().output;
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["time_to_limit"]["limit"]["kind"], "spectrum");
    // Everything by flags (no site file), with the synthetic limit spectrum
    // and the policy limits given: the observed minimum and maximum ratio
    // (the default before issue 15, now the 0.5 % and 99.5 % quantiles;
    // within those narrower limits the minimax policy reaches this
    // spectrum's 63 mm limit sooner than the observed speeds, 687 against
    // 720 days: it minimises the growth peak, not the time to a band).
    let s = example_speeds();
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let lo = s.iter().copied().fold(f64::INFINITY, f64::min) / mean;
    let hi = s.iter().copied().fold(0.0, f64::max) / mean;
    let limit = Path::new(DIR).join("limit.csv");
    // The linear forecast's numbers: the example model without its wheel
    // load (the linear limit unknown, as before issue 24; with it the
    // profile is beyond the linear limit and no time is given).
    let tmp = tempfile::tempdir().unwrap();
    let model = tmp.path().join("model.toml");
    let text = std::fs::read_to_string(Path::new(DIR).join("model.toml")).unwrap();
    let without: String = text
        .lines()
        .filter(|l| !l.starts_with("wheel_load"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(without, text);
    std::fs::write(&model, without).unwrap();
    let run = bin()
        .args(["site", "--model"])
        .arg(&model)
        .arg("--speeds-log")
        .arg(Path::new(DIR).join("speeds.csv"))
        .arg("--roughness")
        .arg(Path::new(DIR).join("profile.csv"))
        .args(["--passes-per-day", "1200", "--limit-spectrum"])
        .arg(&limit)
        .args([
            "--min-ratio",
            &lo.to_string(),
            "--max-ratio",
            &hi.to_string(),
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let t = &v["time_to_limit"];
    assert_eq!(t["limit"]["kind"], "spectrum");
    assert_eq!(t["observed"]["status"], "linear_limit_unknown");
    // The first band to exceed its limit under the observed speeds is one
    // with growth (the 63 mm band holds the initial corrugation).
    let first = t["first_band"]["observed_nominal_mm"].as_f64().unwrap();
    assert!([63.0, 80.0].contains(&first), "{first}");
    assert!(t["optimal"]["days"].as_f64().unwrap() >= t["observed"]["days"].as_f64().unwrap());
    let from = &v["observed"]["limits_from"];
    assert_eq!(
        (from["min_from"].as_str(), from["max_from"].as_str()),
        (Some("given"), Some("given"))
    );
    assert_eq!(from["min_ratio"].as_f64(), Some(lo));
}

fn expect_exit_2(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn bad_site_inputs_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str, text: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        f.display().to_string()
    };
    let model = format!("{DIR}/model.toml");
    let bad_speeds = p("bad.csv", "speed_kmh\n80\n-5\n");
    expect_exit_2(
        &[
            "site",
            "--model",
            &model,
            "--speeds-log",
            &bad_speeds,
            "--passes-per-day",
            "10",
        ],
        "bad.csv: speed log line 3",
    );
    let no_col = p("nocol.csv", "v\n80\n");
    expect_exit_2(
        &[
            "site",
            "--model",
            &model,
            "--speeds-log",
            &no_col,
            "--passes-per-day",
            "10",
        ],
        "no column named speed",
    );
    let speeds = format!("{DIR}/speeds.csv");
    expect_exit_2(
        &["site", "--model", &model, "--speeds-log", &speeds],
        "--passes-per-day",
    );
    expect_exit_2(
        &[
            "site",
            "--model",
            &model,
            "--speeds-log",
            &speeds,
            "--passes-per-day",
            "10",
            "--limit-depth-mm",
            "0.1",
        ],
        "needs a measured profile",
    );
    let bad_site = p("site.toml", "model = \"m.toml\"\nspeeds = \"s.csv\"\n");
    expect_exit_2(&["site", "--site", &bad_site], "site.toml");
    let uneven = p("uneven.csv", &{
        let mut s = String::from("x_m,z_um\n");
        for j in 0..100 {
            let x = j as f64 * 1e-3 + if j == 50 { 4e-4 } else { 0.0 };
            s.push_str(&format!("{x},0.0\n"));
        }
        s
    });
    expect_exit_2(
        &[
            "site",
            "--model",
            &model,
            "--speeds-log",
            &speeds,
            "--passes-per-day",
            "10",
            "--roughness",
            &uneven,
        ],
        "uniformly spaced",
    );
    let same = p("same.csv", "speed_ms\n20\n20\n");
    expect_exit_2(
        &[
            "site",
            "--model",
            &model,
            "--speeds-log",
            &same,
            "--passes-per-day",
            "10",
        ],
        "need min < 1 < max",
    );
}

#[test]
fn physical_parameters_give_the_table1_model() {
    // --physical derives the model (physical::derive); its G_r under the
    // example speeds must equal that of physical::table1_model() recomputed
    // here through the optimizer's own mixture quadrature (1e-6 relative,
    // as in example_site_end_to_end).
    let phys = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/table1-physical.toml"
    );
    let speeds = format!("{DIR}/speeds.csv");
    let run = bin()
        .args([
            "site",
            "--physical",
            phys,
            "--speeds-log",
            &speeds,
            "--passes-per-day",
            "1200",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let s = example_speeds();
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let model = corrugation::physical::table1_model()
        .with_mean_speed(mean)
        .unwrap();
    let ratios: Vec<f64> = s.iter().map(|x| x / mean).collect();
    let mix = SpeedMixture::from_nodes(ratios, vec![1.0; s.len()]).unwrap();
    let (lo, hi) = mix.range();
    let zeta = model.min_damping_ratio().min(1.0);
    let band = corrugation::optimize::default_band(std::slice::from_ref(&model), lo, hi);
    let check = verify_mixture(std::slice::from_ref(&model), &mix, band, zeta / 8.0);
    let g = v["observed"]["growth_rate"].as_f64().unwrap();
    assert!(
        (check.log_growth.exp_m1() - g).abs() < 1e-6 * g,
        "{check:?} vs {g}"
    );
    // No profile: no forecast, and the report says why.
    assert!(v["forecast"].is_null());
    let notes = v["notes"].to_string();
    assert!(notes.contains("no roughness profile"), "{notes}");
}

#[test]
fn the_library_assessment_is_what_the_command_prints() {
    // corrugation::site::assess on the example's files, read here with the
    // library's parsers, gives exactly (every key, every bit) the JSON that
    // `corrugation site` prints for the same inputs given by flags.
    let path = |f: &str| Path::new(DIR).join(f).display().to_string();
    let run = bin()
        .args(["site", "--model", &path("model.toml")])
        .args(["--speeds-log", &path("speeds.csv")])
        .args(["--roughness", &path("profile.csv")])
        .args(["--passes-per-day", "1200", "--limit-depth-mm", "0.05"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let read = |f: &str| std::fs::read_to_string(path(f)).unwrap();
    let model = ModalModel::from_toml_str(&read("model.toml")).unwrap();
    let speeds = corrugation::formats::parse_speed_log(&read("speeds.csv"), None).unwrap();
    let mut inputs = corrugation::site::SiteInputs::new(model, speeds, 1200.0);
    inputs.profile =
        Some(corrugation::formats::parse_roughness_profile(&read("profile.csv")).unwrap());
    inputs.limit = Some(corrugation::site::Limit::Depth(0.05 * 1e-3));
    inputs.labels = corrugation::site::SiteLabels {
        site: None,
        model: path("model.toml"),
        speeds_log: path("speeds.csv"),
        roughness: path("profile.csv"),
        limit_spectrum: String::new(),
    };
    let a = corrugation::site::assess(&inputs).unwrap();
    assert_eq!(a.to_value(), printed);
    // The typed fields are the printed ones.
    let t = a.time_to_limit.as_ref().unwrap();
    assert_eq!(
        printed["time_to_limit"]["observed"]["days"].as_f64(),
        t.observed.days
    );
    assert_eq!(
        printed["optimal"]["policy"]["iterations"].as_u64(),
        Some(a.optimal.policy.iterations() as u64)
    );
}

/// The example log with its rows `rows` (passes, from 1) replaced by
/// `speeds` (km/h), or removed where the speed is `None`.
fn edited_log(dir: &Path, name: &str, edits: &[(usize, Option<f64>)]) -> String {
    let text = std::fs::read_to_string(Path::new(DIR).join("speeds.csv")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let pass = line.split(',').next().and_then(|p| p.parse::<usize>().ok());
        match pass.and_then(|p| edits.iter().find(|e| e.0 == p)) {
            Some((_, None)) => continue,
            Some((p, Some(v))) => out.push_str(&format!("{p},00:00,{v}\n")),
            None => out.push_str(&format!("{line}\n")),
        }
    }
    let f = dir.join(name);
    std::fs::write(&f, out).unwrap();
    f.display().to_string()
}

#[test]
fn outlier_rows_are_left_out_of_every_result_and_named() {
    // Issue 15: one bad row (8.1 km/h, 800 km/h) in a log of 400 moved the
    // forecast and the policy limits (and the 8 km/h row made the policy
    // run away). Rows farther than 5 interquartile ranges from the median
    // are now left out: the results equal those of the log without them,
    // and the rows are named (by line of the file) in the JSON, the report
    // and the summary.
    let dir = tempfile::tempdir().unwrap();
    let bad = edited_log(
        dir.path(),
        "bad.csv",
        &[(57, Some(8.1)), (300, Some(800.0))],
    );
    let clean = edited_log(dir.path(), "clean.csv", &[(57, None), (300, None)]);
    let model = format!("{DIR}/model.toml");
    let run = |log: &str, out: Option<&Path>| {
        let mut c = bin();
        c.args(["site", "--model", &model, "--speeds-log", log])
            .args(["--passes-per-day", "1200"]);
        if let Some(o) = out {
            c.arg("--out-dir").arg(o);
        }
        let r = c.output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        r
    };
    let out = dir.path().join("report");
    let summary = String::from_utf8(run(&bad, Some(&out)).stdout).unwrap();
    assert!(
        summary.contains("2 left out as outliers: rows 59, 302"),
        "{summary}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("site.json")).unwrap()).unwrap();
    let c: serde_json::Value = serde_json::from_slice(&run(&clean, None).stdout).unwrap();
    let rows: Vec<(u64, f64)> = v["observed"]["excluded_rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["row"].as_u64().unwrap(), e["speed_kmh"].as_f64().unwrap()))
        .collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].0, 59);
    assert!((rows[0].1 - 8.1).abs() < 1e-9);
    assert_eq!(rows[1].0, 302);
    assert_eq!(
        (
            v["observed"]["passes"].as_u64(),
            v["observed"]["log_rows"].as_u64()
        ),
        (Some(398), Some(400))
    );
    for key in ["observed", "optimal", "constant_speed"] {
        assert_eq!(v[key]["growth_rate"], c[key]["growth_rate"], "{key}");
    }
    assert_eq!(v["optimal"]["policy"], c["optimal"]["policy"]);
    assert_eq!(v["observed"]["limits_from"], c["observed"]["limits_from"]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("| 59 | 8.10 |") && report.contains("| 302 | 800 |"),
        "{report}"
    );
    let notes = v["notes"].to_string();
    assert!(notes.contains("row 59 (8.1 km/h)"), "{notes}");
}
