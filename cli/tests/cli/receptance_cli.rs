//! `corrugation receptance`: the command line on a measured-receptance track
//! (checked against the data file itself), its outputs and their documented
//! keys, and on modelled tracks (checked against the example track's reference receptances).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data");
const DOC: &str = include_str!("../../../docs/formats.md");

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .arg("receptance")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let o = run(dir, args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn measured_track() -> String {
    format!("{EXAMPLES}/track-measured.toml")
}

/// The reference data: frequencies and the (real, imag) pairs of `column`.
fn reference(column: &str) -> Vec<(f64, f64, f64)> {
    let text = std::fs::read_to_string(format!("{DATA}/track-receptance-example.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let re = header
        .iter()
        .position(|h| *h == format!("{column}_real"))
        .unwrap();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[re], v[re + 1])
        })
        .collect()
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn measured_points_come_back_exactly_in_json_and_csv() {
    let d = tempfile::tempdir().unwrap();
    let want = reference("midspan");
    // The data's own frequencies: 20 Hz to 3 kHz, 300 log-spaced points,
    // which the log grid reproduces to rounding.
    let text = ok(
        d.path(),
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "300",
            "--log",
            "--format",
            "json",
        ],
    );
    let v = json(&text);
    assert_eq!(v["support"], "measured");
    assert_eq!(v["spacing"], "log");
    assert!(v["position_m"].is_null());
    let (f, re, im) = (
        numbers(&v["frequency_hz"]),
        numbers(&v["real"]),
        numbers(&v["imag"]),
    );
    assert_eq!(f.len(), 300);
    for k in 0..300 {
        assert!((f[k] / want[k].0 - 1.0).abs() < 1e-12, "{k}");
        // Within a rounding of the frequency the interpolant is the point
        // (relative 1e-9: |d ln G / d ln f| < 50 at the sharpest feature).
        let mag = want[k].1.hypot(want[k].2);
        assert!((re[k] - want[k].1).abs() < 1e-9 * mag, "{k}");
        assert!((im[k] - want[k].2).abs() < 1e-9 * mag, "{k}");
    }
    // The same numbers as CSV, columns frequency_hz,real,imag.
    let csv = ok(
        d.path(),
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "300",
            "--log",
            "--format",
            "csv",
        ],
    );
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("frequency_hz,real,imag"));
    for (k, l) in lines.enumerate() {
        let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!((c[0], c[1], c[2]), (f[k], re[k], im[k]));
    }
}

#[test]
fn a_linear_grid_holds_both_ends_and_interpolates_between_points() {
    let d = tempfile::tempdir().unwrap();
    let text = ok(
        d.path(),
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "100",
            "--fmax",
            "200",
            "--points",
            "11",
        ],
    );
    let v = json(&text);
    assert_eq!(v["spacing"], "linear");
    let f = numbers(&v["frequency_hz"]);
    assert_eq!((f[0], f[10], f.len()), (100.0, 200.0, 11));
    assert!((f[5] - 150.0).abs() < 1e-12);
    // Between two data points the value lies between theirs in magnitude
    // (log-log interpolation is monotone between points).
    let want = reference("midspan");
    let (re, im) = (numbers(&v["real"]), numbers(&v["imag"]));
    for k in 0..11 {
        let j = want.partition_point(|w| w.0 < f[k]);
        let (lo, hi) = (want[j - 1], want[j.min(want.len() - 1)]);
        let (a, b) = (lo.1.hypot(lo.2), hi.1.hypot(hi.2));
        let m = re[k].hypot(im[k]);
        assert!(
            m >= a.min(b) * (1.0 - 1e-12) && m <= a.max(b) * (1.0 + 1e-12),
            "{k}"
        );
    }
}

#[test]
fn outputs_summary_and_plot_of_a_measured_track() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    ok(
        p,
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "400",
            "--log",
            "--format",
            "csv",
            "--out",
            "r.csv",
            "--plot",
            "r.svg",
            "--summary",
            "s.json",
        ],
    );
    let csv = std::fs::read_to_string(p.join("r.csv")).unwrap();
    assert_eq!(csv.lines().count(), 401);
    let svg = std::fs::read_to_string(p.join("r.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("dB re 1 m/N") && svg.contains("phase"));
    let s = json(&std::fs::read_to_string(p.join("s.json")).unwrap());
    // The largest |G| of the data below 300 Hz: the track resonance.
    let want = reference("midspan");
    let (f_raw, _) = want
        .iter()
        .filter(|w| w.0 < 300.0)
        .map(|w| (w.0, w.1.hypot(w.2)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let tr = s["track_resonance_hz"].as_f64().unwrap();
    assert!((tr / f_raw - 1.0).abs() < 0.02, "{tr} vs {f_raw}");
    assert!(s["pinned_pinned_hz"].is_null());
    assert!(
        s["pinned_pinned_reason"]
            .as_str()
            .unwrap()
            .contains("measured")
    );
    assert!(s.get("decay").is_none());
    // PNG too.
    ok(
        p,
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "50",
            "--log",
            "--plot",
            "r.png",
        ],
    );
    assert_eq!(&std::fs::read(p.join("r.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn a_measured_file_is_found_beside_its_track_file() {
    // Run from another folder: the CSV path is relative to the track file.
    let d = tempfile::tempdir().unwrap();
    let sub = d.path().join("site");
    std::fs::create_dir(&sub).unwrap();
    let want = reference("sleeper");
    let mut csv = String::from("# above a sleeper\nFrequency_Hz,Real,Imag\n");
    for w in &want {
        csv.push_str(&format!("{:?},{:?},{:?}\n", w.0, w.1, w.2));
    }
    std::fs::write(sub.join("r.csv"), csv).unwrap();
    std::fs::write(
        sub.join("t.toml"),
        "support = \"measured\"\nmeasured = \"r.csv\"\n",
    )
    .unwrap();
    let v = json(&ok(
        d.path(),
        &[
            "--track",
            "site/t.toml",
            "--fmin",
            "1000",
            "--fmax",
            "1000",
            "--points",
            "1",
        ],
    ));
    let j = want.partition_point(|w| w.0 < 1000.0);
    let m = numbers(&v["real"])[0].hypot(numbers(&v["imag"])[0]);
    let (a, b) = (
        want[j - 1].1.hypot(want[j - 1].2),
        want[j].1.hypot(want[j].2),
    );
    assert!(m >= a.min(b) && m <= a.max(b));
}

/// The keys listed in the first column of the tables of section `### title`.
fn documented(title: &str) -> BTreeSet<String> {
    let heading = format!("### {title}");
    let mut lines = DOC.lines().skip_while(|l| l.trim() != heading);
    assert!(lines.next().is_some(), "docs/formats.md has no {heading:?}");
    let mut keys = BTreeSet::new();
    for line in lines.take_while(|l| !l.starts_with("## ") && !l.starts_with("### ")) {
        let Some(first) = line.strip_prefix('|').and_then(|r| r.split('|').next()) else {
            continue;
        };
        for (k, part) in first.split('`').enumerate() {
            if k % 2 == 1 {
                keys.insert(part.to_string());
            }
        }
    }
    keys
}

fn key_paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    if let Value::Object(map) = v {
        for (k, x) in map {
            let p = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            out.insert(p.clone());
            key_paths(x, &p, out);
        }
    }
}

fn assert_documented(title: &str, v: &Value) {
    let mut keys = BTreeSet::new();
    key_paths(v, "", &mut keys);
    let doc = documented(title);
    let missing: Vec<_> = keys.iter().filter(|k| !doc.contains(*k)).collect();
    assert!(missing.is_empty(), "{title}: undocumented {missing:?}");
}

#[test]
fn every_key_is_documented() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let v = json(&ok(
        p,
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "20",
            "--log",
            "--summary",
            "s.json",
        ],
    ));
    assert_documented("`receptance` JSON", &v);
    assert_documented(
        "`receptance --summary` JSON",
        &json(&std::fs::read_to_string(p.join("s.json")).unwrap()),
    );
    let csv = ok(
        p,
        &[
            "--track",
            &measured_track(),
            "--fmin",
            "20",
            "--fmax",
            "30",
            "--points",
            "2",
            "--format",
            "csv",
        ],
    );
    let doc = documented("`receptance` CSV");
    for c in csv.lines().next().unwrap().split(',') {
        assert!(doc.contains(c), "`receptance` CSV: undocumented {c}");
    }
}

// ---------------------------------------------------------------------------
// Modelled tracks: need the track physics (branch trackphys).

/// `tests/data/track-example.toml` with `edit` applied, written into `dir`.
fn example_track(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(format!("{DATA}/track-example.toml")).unwrap();
    let p = dir.join("track.toml");
    std::fs::write(&p, text.replace(from, to)).unwrap();
    p
}

/// The command's JSON receptance on the reference data's frequencies,
/// against `column` of the reference data: the largest relative error.
fn against_reference(dir: &Path, track: &Path, position: &str, column: &str) -> f64 {
    let v = json(&ok(
        dir,
        &[
            "--track",
            track.to_str().unwrap(),
            "--position",
            position,
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "300",
            "--log",
        ],
    ));
    let want = reference(column);
    let (re, im) = (numbers(&v["real"]), numbers(&v["imag"]));
    (0..300)
        .map(|k| {
            let w = (want[k].1, want[k].2);
            (re[k] - w.0).hypot(im[k] - w.1) / w.0.hypot(w.1)
        })
        .fold(0.0, f64::max)
}

#[test]

fn the_example_track_reproduces_the_reference_receptances() {
    // The reference data are converged to ~1e-10 and agree with a second
    // implementation to 5e-14; the frequencies of the log grid match the
    // data's to rounding (1e-13 relative), so 1e-6 leaves room for the
    // physics' own convergence criterion only.
    let d = tempfile::tempdir().unwrap();
    let t = example_track(d.path(), "", "");
    assert!(against_reference(d.path(), &t, "sleeper", "sleeper") < 1e-6);
    assert!(against_reference(d.path(), &t, "midspan", "midspan") < 1e-6);
    let c = example_track(
        d.path(),
        "support = \"discrete\"",
        "support = \"continuous\"",
    );
    assert!(against_reference(d.path(), &c, "midspan", "continuous") < 1e-6);
}

#[test]

fn the_summary_of_the_60e1_discrete_track_finds_both_resonances_and_decay() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let track = format!("{EXAMPLES}/track-60e1-discrete.toml");
    ok(
        p,
        &[
            "--track",
            &track,
            "--position",
            "midspan",
            "--compare",
            "sleeper",
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "400",
            "--log",
            "--format",
            "csv",
            "--out",
            "r.csv",
            "--plot",
            "r.png",
            "--summary",
            "s.json",
            "--decay",
        ],
    );
    let s = json(&std::fs::read_to_string(p.join("s.json")).unwrap());
    assert_eq!(s["support"], "discrete");
    assert_eq!(s["position_m"], 0.3);
    // docs: the track resonance of a ballasted track lies near 50-150 Hz and
    // the pinned-pinned resonance near 1 kHz for a 0.6 m spacing.
    let tr = s["track_resonance_hz"].as_f64().unwrap();
    assert!((50.0..150.0).contains(&tr), "{tr}");
    let pp = s["pinned_pinned_hz"].as_f64().unwrap();
    assert!((900.0..1300.0).contains(&pp), "{pp}");
    assert!(s["pinned_pinned_reason"].is_null());
    let decay = &s["decay"];
    let rates = numbers(&decay["decay_db_per_m"]);
    assert_eq!(rates.len(), 400);
    assert!(rates.iter().all(|r| r.is_finite() && *r >= 0.0));
    assert!(decay["method"].as_str().unwrap().contains("Floquet"));
    assert_documented("`receptance --summary` JSON", &s);
    assert_eq!(&std::fs::read(p.join("r.png")).unwrap()[1..4], b"PNG");
}

#[test]

fn positions_and_distances_on_the_example_track() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let t = example_track(p, "", "");
    let t = t.to_str().unwrap();
    let at = |args: &[&str]| {
        let mut all = vec![
            "--track", t, "--fmin", "1000", "--fmax", "1000", "--points", "1",
        ];
        all.extend_from_slice(args);
        let v = json(&ok(p, &all));
        (numbers(&v["real"])[0], numbers(&v["imag"])[0])
    };
    // The file's contact_position is midspan; 0.3 m is the same point.
    assert_eq!(at(&[]), at(&["--position", "midspan"]));
    assert_eq!(at(&["--position", "0.3"]), at(&["--position", "midspan"]));
    assert_eq!(at(&["--position", "0"]), at(&["--position", "sleeper"]));
    // Reciprocity: a force at 0.1 m, the response 0.25 m further, equals a
    // force at 0.35 m and the response 0.25 m back (relative 1e-8).
    let a = at(&["--position", "0.1", "--distance", "0.25"]);
    let b = at(&["--position", "0.35", "--distance", "-0.25"]);
    assert!(
        (a.0 - b.0).hypot(a.1 - b.1) < 1e-8 * a.0.hypot(a.1),
        "{a:?} {b:?}"
    );
    // The static limit: no damping, 0 Hz: a real, positive receptance.
    let t0 = example_track(p, "rail_loss_factor = 0.02", "rail_loss_factor = 0.0");
    let text = std::fs::read_to_string(&t0)
        .unwrap()
        .replace("pad_loss_factor = 0.25", "pad_loss_factor = 0.0")
        .replace("ballast_loss_factor = 1.0", "ballast_loss_factor = 0.0");
    std::fs::write(&t0, text).unwrap();
    let v = json(&ok(
        p,
        &[
            "--track",
            t0.to_str().unwrap(),
            "--fmin",
            "0",
            "--fmax",
            "0",
            "--points",
            "1",
        ],
    ));
    assert!(numbers(&v["real"])[0] > 0.0 && numbers(&v["imag"])[0] == 0.0);
}

#[test]

fn a_named_60e1_rail_is_accepted() {
    let d = tempfile::tempdir().unwrap();
    let v = json(&ok(
        d.path(),
        &[
            "--track",
            &format!("{EXAMPLES}/track-60e1-discrete.toml"),
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--points",
            "50",
            "--log",
        ],
    ));
    assert_eq!(v["support"], "discrete");
    assert_documented("`receptance` JSON", &v);
    // Near the example track, whose rail is 60E1-like (EI 6.4e6 N m^2, 60
    // kg/m): the same static order of magnitude at 20 Hz (within 30 %).
    let g = numbers(&v["real"])[0].hypot(numbers(&v["imag"])[0]);
    let w = reference("midspan")[0];
    assert!((g / w.1.hypot(w.2) - 1.0).abs() < 0.3, "{g}");
}
