//! `growth`, `response` and `optimize` on a physical model with a `[track]`
//! through the command line (issue 12 section 3): every speed distribution
//! `growth` takes on a modal model, checked against an identity between
//! two of them; `response` against the growth's constant-speed peak;
//! `optimize` against its own candidates.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

const PHYSICAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/track-60e1-physical.toml"
);

/// The paper's Table 1 as a physical file with [rail] layers: its modal
/// model.
const TABLE1: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/table1-physical.toml"
);

fn run(dir: &Path, args: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn growth(dir: &Path, extra: &[&str]) -> Value {
    run(
        dir,
        &[&["growth", "--physical", PHYSICAL][..], extra].concat(),
    )
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key}: {v}"))
}

/// Pairs of requests that name the same distribution two ways give the
/// same G_r: a uniform by its std and by its bounds (equal to rounding,
/// 1e-12); a normal and a normal truncated far outside its quadrature
/// support (8 std: the truncation's mass 1e-15 is below the quadrature's
/// tolerance, 1e-8 of K_b relative to G_r ~ K_b: 1e-6); a log of equal
/// speeds at the file's mean speed (79.992 km/h = 22.22 m/s) and constant
/// speed (both evaluate ln|A| at a = 1 only: 1e-12). A general triangle
/// on bounds runs and reports its closed-form std,
/// sqrt((a^2 + b^2 + c^2 - ab - ac - bc) / 18), and a linear limit.
#[test]
fn every_distribution_runs_on_a_track_and_equal_requests_agree() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let u_std = growth(d, &["--dist", "uniform", "--std", "0.0288675134594813"]);
    let u_bounds = growth(
        d,
        &["--dist", "uniform", "--lower", "0.95", "--upper", "1.05"],
    );
    let rel = num(&u_std, "growth_rate") / num(&u_bounds, "growth_rate") - 1.0;
    assert!(rel.abs() < 1e-12, "{rel:e}");
    let normal = growth(d, &["--dist", "normal", "--std", "0.03"]);
    let truncated = growth(
        d,
        &[
            "--dist",
            "truncated-normal",
            "--std",
            "0.03",
            "--lower",
            "0.7",
            "--upper",
            "1.3",
        ],
    );
    let rel = num(&normal, "growth_rate") / num(&truncated, "growth_rate") - 1.0;
    assert!(rel.abs() < 1e-6, "{rel:e}");
    std::fs::write(d.join("s.csv"), "speed_kmh\n79.992\n79.992\n79.992\n").unwrap();
    let empirical = growth(d, &["--dist", "empirical", "--speeds-log", "s.csv"]);
    assert_eq!(num(&empirical, "speeds_count"), 3.0);
    assert!((num(&empirical["model"], "mean_speed") / 22.22 - 1.0).abs() < 1e-12);
    let rel = num(&empirical, "growth_rate") / num(&empirical, "baseline_growth_rate") - 1.0;
    assert!(rel.abs() < 1e-12, "{rel:e}");
    let tri = growth(
        d,
        &[
            "--dist",
            "triangular",
            "--lower",
            "0.94",
            "--mode",
            "1.02",
            "--upper",
            "1.04",
        ],
    );
    let (a, c, b) = (0.94f64, 1.02f64, 1.04f64);
    let std = ((a * a + b * b + c * c - a * b - a * c - b * c) / 18.0).sqrt();
    assert!((num(&tri, "std") / std - 1.0).abs() < 1e-12);
    assert!(num(&tri, "linear_limit_amplitude_m") > 0.0);
}

/// `response` at the constant-speed growth peak's frequency gives that
/// peak's ln g (one pass at a = 1 is the whole average at constant speed):
/// equal to the table's interpolation error (3.4e-5 relative, reported),
/// since `response` evaluates the receptance directly.
#[test]
fn response_at_the_peak_is_the_constant_speed_growth() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let g = growth(d, &["--dist", "constant"]);
    let f = num(&g, "peak_frequency_hz");
    let fs = format!("{f:?}");
    let r = run(
        d,
        &[
            "response",
            "--physical",
            PHYSICAL,
            "--fmin",
            &fs,
            "--fmax",
            &fs,
            "--points",
            "1",
        ],
    );
    let lg = r["log_gain"][0].as_f64().unwrap();
    let tol = num(&g["model"], "receptance_interpolation_error").max(1e-9);
    let rel = lg / num(&g, "log_gain_peak") - 1.0;
    assert!(rel.abs() < 10.0 * tol, "{rel:e} vs {tol:e}");
    assert_eq!(r["model"]["contact_filter"], "hertz");
}

/// `optimize` on the track: the verified policy's peak is within the
/// tolerance (1e-4) of the LP bound, its mean speed ratio is 1, and no
/// feasible candidate grows more slowly (to 1e-3: the candidates' G_r come
/// from the adaptive quadrature, the policy's from the verification grid).
#[test]
fn optimize_on_a_track_beats_its_candidates() {
    let dir = tempfile::tempdir().unwrap();
    let p = run(
        dir.path(),
        &[
            "optimize",
            "--physical",
            PHYSICAL,
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--contact-filter",
            "none",
        ],
    );
    assert_eq!(p["model"]["contact_filter"], "none");
    let (lg, t) = (num(&p, "log_growth"), num(&p, "lp_log_growth"));
    assert!(
        lg >= t * (1.0 - 1e-12) && lg <= t * (1.0 + 1e-4),
        "{lg} {t}"
    );
    assert!((num(&p, "mean_speed_ratio") - 1.0).abs() < 1e-9);
    for c in p["comparisons"].as_array().unwrap() {
        if c["feasible"].as_bool().unwrap() {
            assert!(
                num(&p, "growth_rate") <= num(c, "growth_rate") * (1.0 + 1e-3),
                "{c}"
            );
        }
    }
}

/// One schema whatever the source (issue 21): `growth` and `sweep` on a
/// track print every key the modal Table 1 model prints, in the same
/// order, with the track's aliases after them; `--format csv` on a track
/// gives the JSON's numbers (the CSV writes the shortest round-trip
/// form, so equal to the bit).
#[test]
fn a_track_prints_the_modal_schema_and_its_csv_matches_its_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let modal = run(
        d,
        &[
            "growth",
            "--physical",
            TABLE1,
            "--dist",
            "normal",
            "--std",
            "0.05",
        ],
    );
    let track = growth(d, &["--dist", "normal", "--std", "0.05"]);
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    let (mk, tk) = (keys(&modal), keys(&track));
    let common: Vec<&String> = tk.iter().filter(|k| mk.contains(k)).collect();
    assert_eq!(common.len(), mk.len(), "missing: {mk:?} vs {tk:?}");
    for key in [
        "peak_at_edge",
        "baseline_peak_at_edge",
        "search_points",
        "model",
    ] {
        assert!(tk.contains(&key.to_string()), "{key}");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["growth", "--physical", PHYSICAL, "--dist", "normal"])
        .args(["--std", "0.05", "--format", "csv"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    for key in [
        "growth_rate",
        "peak_frequency_hz",
        "log_gain_peak",
        "baseline_growth_rate",
    ] {
        let k = header.iter().position(|h| *h == key).unwrap();
        assert_eq!(row[k].parse::<f64>().unwrap(), num(&track, key), "{key}");
    }
    let sweep_modal = run(
        d,
        &[
            "sweep",
            "--physical",
            TABLE1,
            "--dist",
            "normal",
            "--std-max",
            "0.05",
            "--points",
            "2",
        ],
    );
    let sweep_track = run(
        d,
        &[
            "sweep",
            "--physical",
            PHYSICAL,
            "--dist",
            "normal",
            "--std-max",
            "0.05",
            "--points",
            "2",
        ],
    );
    for key in keys(&sweep_modal) {
        assert!(
            sweep_track.get(&key).is_some(),
            "sweep on a track lacks {key}"
        );
    }
    assert_eq!(
        sweep_track["growth_rate"][1].as_f64(),
        track["growth_rate"].as_f64()
    );
}
