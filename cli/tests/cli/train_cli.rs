//! `--train` end to end (docs/formats.md, "Train file"): a one-wheel train
//! gives the one-wheel growth and response (the same quantity by the
//! coupled solve); a bogie reports per train pass and per wheel, its CSV
//! the JSON's numbers.

use serde_json::Value;
use std::process::Command;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

fn run(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&run(args)).unwrap()
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"))
}

/// One wheel as a train: growth within the two error estimates, the same
/// peak, the same keys but `model.train`; the response to 1e-12.
#[test]
fn a_one_wheel_train_is_the_wheel() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.toml");
    std::fs::write(&one, "[[wheel]]\noffset = 0.0\n").unwrap();
    let one = one.to_str().unwrap();
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    let base = [
        "--physical",
        physical.as_str(),
        "--fmin",
        "200",
        "--fmax",
        "400",
    ];
    let growth = [&["growth", "--dist", "normal", "--std", "0.03"][..], &base].concat();
    let wheel = json(&growth);
    let train = json(&[&growth[..], &["--train", one]].concat());
    let tol = 2.0 * (f(&wheel, "error_estimate") + f(&train, "error_estimate"));
    assert!((f(&wheel, "log_gain_peak") - f(&train, "log_gain_peak")).abs() <= tol);
    assert!((f(&wheel, "peak_frequency_hz") / f(&train, "peak_frequency_hz") - 1.0).abs() < 1e-3);
    assert_eq!(train["wheels"], 1);
    assert_eq!(train["growth_rate_per_wheel"], train["growth_rate"]);
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&wheel), keys(&train));
    let mut model = train["model"].as_object().unwrap().clone();
    assert!(model.remove("train").is_some());
    assert_eq!(
        model.keys().collect::<Vec<_>>(),
        wheel["model"]
            .as_object()
            .unwrap()
            .keys()
            .collect::<Vec<_>>()
    );
    let response = [
        &["response", "--points", "7", "--speed-ratio", "1.1"][..],
        &base,
    ]
    .concat();
    let a = json(&response);
    let b = json(&[&response[..], &["--train", one]].concat());
    for (x, y) in a["log_gain"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["log_gain"].as_array().unwrap())
    {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x / y - 1.0).abs() < 1e-12, "{x} vs {y}");
    }
}

/// A bogie: two wheels, G_r per train pass with the per-wheel rate
/// expm1(ln(1 + G_r) / 2); the CSV of `growth` gives the JSON's numbers.
#[test]
fn a_bogie_reports_per_train_and_per_wheel() {
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    let train = format!("{EXAMPLES}/train-bogie.toml");
    let args = [
        "growth",
        "--physical",
        &physical,
        "--train",
        &train,
        "--dist",
        "constant",
        "--fmin",
        "800",
        "--fmax",
        "1400",
    ];
    let g = json(&args);
    assert_eq!(g["wheels"], 2);
    assert_eq!(
        g["model"]["train"]["offsets_m"],
        serde_json::json!([0.0, 2.5])
    );
    let per = (f(&g, "log_gain_peak") / 2.0).exp_m1();
    assert!((f(&g, "growth_rate_per_wheel") / per - 1.0).abs() < 1e-14);
    let csv = run(&[&args[..], &["--format", "csv"]].concat());
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[3].parse::<f64>().unwrap(), f(&g, "growth_rate"));
}

/// A wheel's own measured receptance (`wheel_receptance` in the train
/// file, read relative to the train file's folder): the table of a rigid
/// 350 kg wheel (the physical file's wheel_mass) over 5 Hz - 10 kHz gives
/// the rigid bogie's growth (G_r to 1e-8 relative: the table is exact on
/// the power law f^-2 up to rounding), and `model.train.wheel_receptance`
/// names the file for that wheel alone.
#[test]
fn a_wheel_with_its_own_measured_receptance() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("trains");
    std::fs::create_dir(&sub).unwrap();
    let mut csv = String::from("frequency_hz,real,imag\n");
    for j in 0..40 {
        let fr = 5.0 * 2000f64.powf(j as f64 / 39.0);
        let w = std::f64::consts::TAU * fr;
        csv.push_str(&format!("{fr:e},{:e},0\n", -1.0 / (350.0 * w * w)));
    }
    std::fs::write(sub.join("w.csv"), csv).unwrap();
    let measured = sub.join("m.toml");
    std::fs::write(
        &measured,
        "[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2.5\nwheel_receptance = \"w.csv\"\n",
    )
    .unwrap();
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    let args = |train: &str| {
        json(&[
            "growth",
            "--dist",
            "constant",
            "--physical",
            &physical,
            "--fmin",
            "20",
            "--fmax",
            "3000",
            "--train",
            train,
        ])
    };
    let rigid = args(&format!("{EXAMPLES}/train-bogie.toml"));
    let table = args(measured.to_str().unwrap());
    let rel = f(&table, "growth_rate") / f(&rigid, "growth_rate") - 1.0;
    assert!(rel.abs() < 1e-8, "{rel:e}");
    assert_eq!(
        table["model"]["train"]["wheel_receptance"],
        serde_json::json!([null, "w.csv"])
    );
    assert_eq!(
        rigid["model"]["train"]["wheel_receptance"],
        serde_json::json!([null, null])
    );
    assert_eq!(
        table["model"]["train"]["wheel_mass_kg"],
        serde_json::json!([350.0, null])
    );
}
