//! The `growth` and `sweep` subcommands: the JSON/CSV contract, the speeds
//! log, and exit code 2 with file, line, value and reason on bad input.

use std::path::Path;
use std::process::{Command, Output};

const MODEL: &str = r#"
name = "example"
mean_speed = 22.22
contact_stiffness = 1.254e9
wear_gain = 2.0e-7
[[mode]]
frequency_hz = 297.53
damping_ratio = 0.0021
modal_mass = 580763.7
wheel_participation = 40.733
[[mode]]
frequency_hz = 5095.9
damping_ratio = 0.01
modal_mass = 50.004
wheel_participation = -0.003507
"#;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn growth_json_has_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    let v = json(&run(&[
        "growth", "--model", &m, "--dist", "normal", "--std", "0.05", "--format", "json",
    ]));
    for key in [
        "growth_rate",
        "peak_frequency_hz",
        "peak_wavelength_m",
        "grind_interval_factor",
        "log_gain_peak",
        "error_estimate",
        "std",
        "width95",
        "baseline_growth_rate",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    let gr = v["growth_rate"].as_f64().unwrap();
    let f = v["grind_interval_factor"].as_f64().unwrap();
    let base = v["baseline_growth_rate"].as_f64().unwrap();
    // f = ln(1 + G0) / ln(1 + G).
    assert!((f - base.ln_1p() / gr.ln_1p()).abs() < 1e-9 * f);
    assert!(
        (v["peak_wavelength_m"].as_f64().unwrap() * v["peak_frequency_hz"].as_f64().unwrap()
            - 22.22)
            .abs()
            < 1e-9
    );
    // --width95 gives the same normal as the matching --std.
    let w = json(&run(&[
        "growth",
        "--model",
        &m,
        "--dist",
        "normal",
        "--width95",
        &format!("{}", 0.05 * 2.0 * 1.959_963_984_540_054),
    ]));
    assert!((w["growth_rate"].as_f64().unwrap() / gr - 1.0).abs() < 1e-9);
    // Constant speed: factor 1.
    let c = json(&run(&["growth", "--model", &m, "--dist", "constant"]));
    assert_eq!(c["grind_interval_factor"].as_f64(), Some(1.0));
    // Damping and independent modes are accepted and change the numbers.
    let d = json(&run(&[
        "growth",
        "--model",
        &m,
        "--dist",
        "normal",
        "--std",
        "0.05",
        "--damping-scale",
        "5",
        "--independent-modes",
    ]));
    let fd = d["grind_interval_factor"].as_f64().unwrap();
    assert!((2.5..4.0).contains(&fd), "{fd}");
}

#[test]
fn sweep_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    let v = json(&run(&[
        "sweep",
        "--model",
        &m,
        "--dist",
        "uniform",
        "--std-max",
        "0.08",
        "--points",
        "5",
        "--format",
        "json",
    ]));
    let std: Vec<f64> = v["std"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(std, vec![0.0, 0.02, 0.04, 0.06, 0.08]);
    assert_eq!(v["growth_rate"].as_array().unwrap().len(), 5);
    assert_eq!(v["grind_interval_factor"][0].as_f64(), Some(1.0));
    let out = run(&[
        "sweep",
        "--model",
        &m,
        "--dist",
        "triangular",
        "--std-max",
        "0.1",
        "--points",
        "3",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("std,variance,width95,growth_rate,grind_interval_factor"));
    // A file output is written atomically and equals stdout.
    let o = dir.path().join("s.csv");
    let out2 = run(&[
        "sweep",
        "--model",
        &m,
        "--dist",
        "triangular",
        "--std-max",
        "0.1",
        "--points",
        "3",
        "--format",
        "csv",
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(out2.status.success());
    assert_eq!(std::fs::read_to_string(&o).unwrap(), text);
}

#[test]
fn empirical_speeds_log_in_both_forms() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    // 80 km/h = 22.22 m/s; the same speeds as a CSV in km/h and bare m/s.
    let kmh = [76.0, 80.0, 84.0, 79.0, 81.0];
    let csv = format!(
        "train,speed_kmh\n{}",
        kmh.iter()
            .enumerate()
            .map(|(k, v)| format!("t{k},{v}\n"))
            .collect::<String>()
    );
    let bare: String = kmh.iter().map(|v| format!("{}\n", v / 3.6)).collect();
    let a = json(&run(&[
        "growth",
        "--model",
        &m,
        "--dist",
        "empirical",
        "--speeds-log",
        &write(dir.path(), "a.csv", &csv),
    ]));
    let b = json(&run(&[
        "growth",
        "--model",
        &m,
        "--dist",
        "empirical",
        "--speeds-log",
        &write(dir.path(), "b.txt", &format!("# m/s\n{bare}")),
        "--speed-unit",
        "ms",
    ]));
    assert!(
        (a["growth_rate"].as_f64().unwrap() / b["growth_rate"].as_f64().unwrap() - 1.0).abs()
            < 1e-9
    );
    let mean = kmh.iter().sum::<f64>() / 5.0 / 3.6;
    assert!((a["mean_speed"].as_f64().unwrap() - mean).abs() < 1e-12);
    assert_eq!(a["speeds_count"].as_u64(), Some(5));
    // A log whose mean is far from the model's warns and uses the log's.
    let out = run(&[
        "growth",
        "--model",
        &m,
        "--dist",
        "empirical",
        "--speeds-log",
        &write(dir.path(), "c.csv", "speed_kmh\n120\n125\n"),
    ]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning"));
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

#[test]
fn bad_input_exits_2_naming_file_line_value_reason() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    let bad = write(dir.path(), "bad.csv", "speed_kmh\n80\n-3\n");
    fails_with(
        &[
            "growth",
            "--model",
            &m,
            "--dist",
            "empirical",
            "--speeds-log",
            &bad,
        ],
        &["bad.csv", "line 3", "-3", "> 0"],
    );
    let txt = write(dir.path(), "bad.txt", "80\n81\nfast\n");
    fails_with(
        &[
            "growth",
            "--model",
            &m,
            "--dist",
            "empirical",
            "--speeds-log",
            &txt,
            "--speed-unit",
            "kmh",
        ],
        &["bad.txt", "line 3", "fast", "not a number"],
    );
    fails_with(
        &[
            "growth",
            "--model",
            &m,
            "--dist",
            "empirical",
            "--speeds-log",
            &txt,
        ],
        &["bad.txt", "--speed-unit"],
    );
    let nocol = write(dir.path(), "nocol.csv", "velocity\n80\n");
    fails_with(
        &[
            "growth",
            "--model",
            &m,
            "--dist",
            "empirical",
            "--speeds-log",
            &nocol,
        ],
        &["nocol.csv", "speed_kmh"],
    );
    fails_with(
        &["growth", "--model", &m, "--dist", "normal", "--std", "-0.1"],
        &["std", "-0.1", ">= 0"],
    );
    fails_with(&["growth", "--model", &m, "--dist", "normal"], &["--std"]);
    fails_with(
        &[
            "growth",
            "--model",
            &m,
            "--dist",
            "normal",
            "--std",
            "0.02",
            "--damping-scale",
            "0",
        ],
        &["--damping-scale", "0"],
    );
    let badmodel = write(dir.path(), "bm.toml", &MODEL.replace("0.0021", "-1.0"));
    fails_with(
        &["growth", "--model", &badmodel, "--dist", "constant"],
        &["bm.toml", "mode[1].damping_ratio", "-1"],
    );
    fails_with(
        &[
            "sweep",
            "--model",
            &m,
            "--dist",
            "constant",
            "--std-max",
            "0.1",
        ],
        &["constant"],
    );
    fails_with(
        &[
            "sweep",
            "--model",
            &m,
            "--dist",
            "normal",
            "--std-max",
            "0.1",
            "--points",
            "0",
        ],
        &["--points"],
    );
    fails_with(
        &[
            "sweep",
            "--model",
            &m,
            "--dist",
            "normal",
            "--std-max",
            "0.5",
        ],
        &["std", "0.5"],
    );
}

#[test]
fn null_factor_with_reason_and_per_real_pass() {
    let dir = tempfile::tempdir().unwrap();
    // K_b < 0 and one overdamped mode with K_c / w^2 = 1/2: nothing grows.
    let w = std::f64::consts::TAU * 300.0;
    let dead = format!(
        "mean_speed = 22.22\ncontact_stiffness = 1.254e9\nwear_gain = -1e-6\n[[mode]]\nfrequency_hz = 300.0\ndamping_ratio = 1.0\nmodal_mass = {}\nwheel_participation = 0.0\n",
        2.0 * 1.254e9 / (w * w)
    );
    let m = write(dir.path(), "dead.toml", &dead);
    let v = json(&run(&[
        "growth", "--model", &m, "--dist", "normal", "--std", "0.05",
    ]));
    assert!(v["growth_rate"].as_f64().unwrap() < 0.0);
    assert!(v["grind_interval_factor"].is_null());
    assert!(v["grind_interval_factor_reason"].as_str().is_some());
    assert_eq!(v["peak_at_search_edge"].as_bool(), Some(true));
    // An accelerated model (F = 1000) also reports G_r per real pass.
    let acc = write(
        dir.path(),
        "acc.toml",
        &MODEL.replace(
            "wear_gain = 2.0e-7",
            "wear_gain = 2.0e-4\nwear_acceleration = 1000.0",
        ),
    );
    let v = json(&run(&[
        "growth", "--model", &acc, "--dist", "normal", "--std", "0.05",
    ]));
    let per_model = v["log_gain_peak"].as_f64().unwrap();
    let per_real = v["growth_rate_per_real_pass"].as_f64().unwrap();
    assert!((per_real - (per_model / 1000.0).exp_m1()).abs() < 1e-20);
}

#[test]
fn distributions_given_by_bounds_match_their_symmetric_forms() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    let g = |args: &[&str]| {
        let mut a = vec!["growth", "--model", &m, "--format", "json", "--dist"];
        a.extend_from_slice(args);
        json(&run(&a))["growth_rate"].as_f64().unwrap()
    };
    // A uniform on [1 - sqrt(3) s, 1 + sqrt(3) s] has standard deviation s;
    // a triangle on [1 - sqrt(6) s, 1 + sqrt(6) s] with mode 1 too. The two
    // paths build the same distribution up to the rounding of the bounds,
    // so G_r agrees to 1e-9 relative.
    let s: f64 = 0.05;
    let (hu, ht) = (3f64.sqrt() * s, 6f64.sqrt() * s);
    let (ul, uu) = (format!("{}", 1.0 - hu), format!("{}", 1.0 + hu));
    let a = g(&["uniform", "--lower", &ul, "--upper", &uu]);
    let b = g(&["uniform", "--std", "0.05"]);
    assert!((a - b).abs() <= 1e-9 * b, "{a} {b}");
    let (tl, tu) = (format!("{}", 1.0 - ht), format!("{}", 1.0 + ht));
    let a = g(&["triangular", "--lower", &tl, "--mode", "1", "--upper", &tu]);
    let b = g(&["triangular", "--std", "0.05"]);
    assert!((a - b).abs() <= 1e-9 * b, "{a} {b}");
    // A normal truncated far out (+-8 sigma) is the normal.
    let a = g(&[
        "truncated-normal",
        "--std",
        "0.02",
        "--lower",
        "0.84",
        "--upper",
        "1.16",
    ]);
    let b = g(&["normal", "--std", "0.02"]);
    assert!((a - b).abs() <= 1e-6 * b, "{a} {b}");
    // Truncating a normal to +-1 sigma narrows it: more growth.
    let c = g(&[
        "truncated-normal",
        "--std",
        "0.05",
        "--lower",
        "0.95",
        "--upper",
        "1.05",
    ]);
    assert!(c > g(&["normal", "--std", "0.05"]));
}

#[test]
fn bounds_misuse_is_refused_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", MODEL);
    for (args, needle) in [
        (vec!["uniform", "--lower", "1.1", "--upper", "0.9"], "upper"),
        (
            vec!["normal", "--lower", "0.9", "--upper", "1.1"],
            "not normal",
        ),
        (
            vec!["triangular", "--lower", "0.9", "--upper", "1.1"],
            "--mode",
        ),
        (vec!["truncated-normal", "--std", "0.05"], "--lower"),
        (
            vec!["uniform", "--lower", "-0.1", "--upper", "1.1"],
            "lower",
        ),
    ] {
        let mut a = vec!["growth", "--model", &m, "--format", "json", "--dist"];
        a.extend_from_slice(&args);
        let out = run(&a);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
