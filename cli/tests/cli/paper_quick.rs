//! End to end: `corrugation paper --quick` writes every figure, its data and
//! the report, and the data show the paper's trends.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// series label -> (x, y) points, from a figure's long-form CSV.
fn read_series(path: &Path) -> BTreeMap<String, Vec<(f64, f64)>> {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for rec in rd.records() {
        let rec = rec.unwrap();
        let x: f64 = rec[1].parse().unwrap();
        let y: f64 = rec[2].parse().unwrap();
        out.entry(rec[0].to_string()).or_default().push((x, y));
    }
    out
}

#[test]
fn quick_paper_run_reproduces_the_trends() {
    // The harness's one default quick run (shared with the two tests below).
    let out = &super::shared::quick_paper().dir;
    for f in ["report.md", "report.html"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let stems: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .map(|n| n.trim_end_matches(".png").to_string())
        // The log-axis companions (`<stem>_log`) are checked below.
        .filter(|n| !n.ends_with("_log"))
        .collect();
    for fig in [
        "fig02a", "fig02b", "fig02c", "fig03a", "fig03b", "fig03c", "fig04", "fig05", "fig06",
        "fig07", "fig08", "fig09", "fig10", "fig11", "fig12", "fig13", "fig14a", "fig14b", "fig15",
        "fig16a", "fig16b", "fig16c", "fig16d", "fig17a", "fig17b", "fig17c",
    ] {
        let stem = stems
            .iter()
            .find(|s| s.starts_with(fig))
            .unwrap_or_else(|| panic!("{fig} missing"));
        for ext in ["svg", "csv"] {
            assert!(out.join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
        }
    }
    let stem = |p: &str| stems.iter().find(|s| s.starts_with(p)).unwrap().clone();

    // Figs 9 and 11: triangular < normal < uniform at every non-zero spread.
    for fig in ["fig09", "fig11"] {
        let s = read_series(&out.join(format!("{}.csv", stem(fig))));
        let (t, n, u) = (&s["triangular"], &s["normal"], &s["uniform"]);
        for k in 1..t.len() {
            assert!(t[k].1 < n[k].1 && n[k].1 < u[k].1, "{fig} point {k}");
        }
        // Larger spread, lower growth.
        assert!(
            n.windows(2).all(|w| w[1].1 < w[0].1),
            "{fig} not decreasing"
        );
    }
    // Fig 13: the grind-interval factor at 5 % with 5x damping is about 3,
    // and more damping makes speed variation less effective.
    let s = read_series(&out.join(format!("{}.csv", stem("fig13"))));
    let at = |label: &str, x: f64| {
        let pts = &s[label];
        pts.iter()
            .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
            .unwrap()
            .1
    };
    let f5 = at("damping x5", 0.05);
    assert!((2.5..=4.0).contains(&f5), "factor {f5}");
    assert!(
        at("damping x1", 0.1) > at("damping x2", 0.1)
            && at("damping x2", 0.1) > at("damping x5", 0.1)
    );
    // Figs 4-6: the larger the spread, the lower the final ~300 Hz peak, and
    // numerical and analytic peak heights agree (grid error, a few per cent
    // at the quick grid).
    for fig in ["fig04", "fig05", "fig06"] {
        let s = read_series(&out.join(format!("{}.csv", stem(fig))));
        let last = |l: &str| s[l].last().unwrap().1;
        let num: Vec<f64> = ["2.5", "5.0", "10.0"]
            .iter()
            .map(|p| last(&format!("numerical, std {p} %")))
            .collect();
        assert!(num[0] > num[1] && num[1] > num[2], "{fig}: {num:?}");
        for p in ["2.5", "5.0", "10.0"] {
            let (n, a) = (
                last(&format!("numerical, std {p} %")),
                last(&format!("analytic, std {p} %")),
            );
            assert!(
                (n - a).abs() < 0.05 * a,
                "{fig} {p}: numerical {n} analytic {a}"
            );
        }
    }
    // Fig 7: Monte Carlo points lie near the theory line.
    let s = read_series(&out.join(format!("{}.csv", stem("fig07"))));
    let theory = &s["theory (exact A, eq 13/33)"];
    let mc = s
        .iter()
        .find(|(k, _)| k.starts_with("Monte Carlo"))
        .unwrap()
        .1;
    for &(x, y) in mc {
        let t = theory
            .iter()
            .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
            .unwrap()
            .1;
        assert!((y - t).abs() < 0.5 * t, "fig07 at {x}: MC {y} theory {t}");
    }
    check_difference_columns(out, &stems);
    check_log_companions(out, &stems);
    check_track_figures(out);
    // Every claim of the report holds.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        !report.contains("| **no** |"),
        "a claim does not hold:\n{report}"
    );
}

/// Figs 15-17 (the study on a real track) end to end: the discrete
/// track's G_r at constant speed and at 5 % and the grind-interval factor
/// in fig 17a-b's CSVs against `growth --physical` on the example file (to
/// 1e-4 relative: the two tabulate the receptance over different bands),
/// and fig 16c's constant-speed spectrum never above the searched G_r (to
/// 1e-4) and within 30 % of it on the quick grid (100 frequencies, 5 %
/// apart, against a pinned-pinned peak a few per cent wide; the fine check
/// is in `tests/paper_track.rs`).
fn check_track_figures(out: &Path) {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/track-60e1-physical.toml"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args([
            "growth",
            "--physical",
            file,
            "--dist",
            "normal",
            "--std",
            "0.05",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let num = |k: &str| v[k].as_f64().unwrap();
    let label = "discrete, midspan, filter on";
    let a = read_series(&out.join("fig17a_track_growth_vs_std.csv"));
    let b = read_series(&out.join("fig17b_track_grind_interval_factor.csv"));
    let at = |s: &[(f64, f64)], x: f64| s.iter().find(|p| (p.0 - x).abs() < 1e-12).unwrap().1;
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    let g0 = at(&a[label], 0.0);
    assert!(rel(g0, num("baseline_growth_rate")) < 1e-4, "{g0}");
    assert!(rel(at(&a[label], 0.05), num("growth_rate")) < 1e-4);
    assert!(rel(at(&b[label], 0.05), num("grind_interval_factor")) < 1e-4);
    let c = read_series(&out.join("fig16c_growth_spectrum_discrete.csv"));
    let top = c["constant speed"]
        .iter()
        .map(|p| p.1)
        .fold(f64::MIN, f64::max);
    let peak = g0.ln_1p();
    assert!(
        top <= peak * (1.0 + 1e-4) && top > 0.7 * peak,
        "{top} vs {peak}"
    );
}

/// A row of a figs 2-3 CSV: y, the difference and the relative difference.
type Row = (f64, f64, Option<f64>);

/// Figs 2-3: the difference columns at the end of each row equal analytic
/// minus numerical at the row's x (and, for the spectra, relative to the
/// numerical value), as read back from the CSV.
fn check_difference_columns(out: &Path, stems: &[String]) {
    for (fig, label, relative) in [
        ("fig02a", "analytic - numerical, nm", false),
        ("fig02b", "analytic - numerical, nm", false),
        ("fig02c", "analytic - numerical, nm", false),
        ("fig03a", "analytic - numerical, m", true),
        ("fig03b", "analytic - numerical, m", true),
        ("fig03c", "analytic - numerical, m", true),
    ] {
        let stem = stems.iter().find(|s| s.starts_with(fig)).unwrap();
        let path = out.join(format!("{stem}.csv"));
        let mut rd = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header[3], "yerr", "{fig}: the old columns come first");
        assert_eq!(header[4], label, "{fig}");
        assert_eq!(
            header.len(),
            if relative { 6 } else { 5 },
            "{fig}: {header:?}"
        );
        if relative {
            assert_eq!(header[5], "(analytic - numerical) / numerical");
        }
        // x (as written) -> series -> (y, difference, relative difference).
        let mut rows: BTreeMap<String, BTreeMap<String, Row>> = BTreeMap::new();
        for rec in rd.records() {
            let rec = rec.unwrap();
            let num = |k: usize| rec[k].parse::<f64>().unwrap();
            let rel = relative.then(|| num(5));
            rows.entry(rec[1].to_string())
                .or_default()
                .insert(rec[0].to_string(), (num(2), num(4), rel));
        }
        assert!(rows.len() > 100, "{fig}: {} abscissae", rows.len());
        let mut largest: f64 = 0.0;
        for (x, by_series) in &rows {
            let (n, dn, rn) = by_series["numerical"];
            let (a, da, ra) = by_series["analytic"];
            assert_eq!(dn, da, "{fig} at {x}: one difference per abscissa");
            assert_eq!(da, a - n, "{fig} at {x}: {da} != {a} - {n}");
            if relative {
                assert_eq!(rn, ra);
                assert_eq!(ra.unwrap(), (a - n) / n, "{fig} at {x}");
            }
            largest = largest.max((a - n).abs());
        }
        // The methods agree, but not to the last bit: the column is not blank.
        assert!(largest > 0.0, "{fig}: the difference is identically zero");
    }
}

/// The growth-rate figures (y = G_r or the grind-interval factor) also
/// come on a log10 axis: `<stem>_log.png` and `.svg`, non-empty; the
/// report shows them and the difference panels.
fn check_log_companions(out: &Path, stems: &[String]) {
    for fig in [
        "fig07_", "fig07b", "fig07c", "fig09", "fig11", "fig12", "fig13", "fig17b",
    ] {
        let stem = stems.iter().find(|s| s.starts_with(fig)).unwrap();
        let png = std::fs::read(out.join(format!("{stem}_log.png"))).unwrap();
        assert!(png.len() > 1000 && &png[1..4] == b"PNG", "{stem}_log.png");
        let svg = std::fs::read_to_string(out.join(format!("{stem}_log.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}_log.svg");
        assert!(
            svg.contains("points with") && svg.contains("omitted"),
            "{stem}_log.svg does not say what is left out"
        );
        assert!(!out.join(format!("{stem}_log.csv")).exists());
    }
    for fig in [
        "fig02", "fig03", "fig04", "fig05", "fig06", "fig08", "fig10", "fig15", "fig16a", "fig16b",
        "fig16c", "fig16d", "fig17a", "fig17c",
    ] {
        let stem = stems.iter().find(|s| s.starts_with(fig)).unwrap();
        assert!(!out.join(format!("{stem}_log.png")).exists(), "{stem}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(
        md.matches("_log.png)").count(),
        8,
        "log figures in report.md"
    );
    assert_eq!(
        md.matches("* Lower panel: ").count(),
        6,
        "difference panels in report.md"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<details><summary>On a log axis").count(), 8);
}

#[test]
fn quick_paper_run_is_deterministic() {
    // Two runs with one seed: the harness's default run and one with the
    // default seed (2007) given by flag.
    let dir = tempfile::tempdir().unwrap();
    let a = super::shared::quick_paper().dir.clone();
    let b = dir.path().join("b");
    let status = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["paper", "--quick", "--seed", "2007", "--out"])
        .arg(&b)
        .status()
        .unwrap();
    assert!(status.success());
    let mut compared = 0;
    for e in std::fs::read_dir(&a).unwrap() {
        let name = e.unwrap().file_name();
        let n = name.to_string_lossy();
        // The report carries the run's timings; every figure file must match.
        if n.starts_with("fig") {
            let (x, y) = (
                std::fs::read(a.join(&name)).unwrap(),
                std::fs::read(b.join(&name)).unwrap(),
            );
            assert!(x == y, "{n} differs between two runs with the same seed");
            compared += 1;
        }
    }
    assert!(compared >= 16 * 3, "only {compared} files compared");
}

#[test]
fn interrupted_paper_run_resumes_finished_stages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let first = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["paper", "--quick", "--out"])
        .arg(&out)
        .env("CORRUGATION_PAPER_STOP_AFTER", "3")
        .output()
        .unwrap();
    assert_eq!(first.status.code(), Some(2));
    assert!(
        !out.join("report.md").exists(),
        "no report from an interrupted run"
    );
    let second = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["paper", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(second.status.success());
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(err.matches("(resumed from").count(), 3, "{err}");
    assert!(out.join("report.md").is_file());
    assert!(
        !out.join(".partial").exists(),
        "the resume cache is removed at the end"
    );
    // The resumed run's figures equal a straight run's (the harness's).
    let straight = &super::shared::quick_paper().dir;
    for e in std::fs::read_dir(straight).unwrap() {
        let name = e.unwrap().file_name();
        if name.to_string_lossy().starts_with("fig") {
            assert!(
                std::fs::read(out.join(&name)).unwrap()
                    == std::fs::read(straight.join(&name)).unwrap()
            );
        }
    }
}
