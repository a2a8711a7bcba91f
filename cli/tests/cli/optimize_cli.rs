//! End-to-end checks of `corrugation optimize` (issue 7's CLI contract).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/site/model.toml");

#[test]
fn contract_keys_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("opt.png");
    let out = dir.path().join("opt.json");
    let st = bin()
        .args([
            "optimize",
            "--model",
            MODEL,
            "--min-ratio",
            "0.92",
            "--max-ratio",
            "1.08",
        ])
        .args(["--max-std", "0.03", "--format", "json"])
        .arg("--out")
        .arg(&out)
        .arg("--plot")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for k in [
        "growth_rate",
        "speed_ratio",
        "probability",
        "grind_interval_factor",
        "baseline_growth_rate",
        "comparisons",
        "verified_grid_points",
        "iterations",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let x = v["speed_ratio"].as_array().unwrap();
    let q = v["probability"].as_array().unwrap();
    assert_eq!(x.len(), q.len());
    let sum: f64 = q.iter().map(|p| p.as_f64().unwrap()).sum();
    assert!((sum - 1.0).abs() < 1e-12);
    let mean: f64 = x
        .iter()
        .zip(q)
        .map(|(a, b)| a.as_f64().unwrap() * b.as_f64().unwrap())
        .sum();
    assert!((mean - 1.0).abs() < 1e-9);
    let var: f64 = x
        .iter()
        .zip(q)
        .map(|(a, b)| (a.as_f64().unwrap() - 1.0).powi(2) * b.as_f64().unwrap())
        .sum();
    assert!(var.sqrt() <= 0.03 * (1.0 + 1e-8));
    let g = v["growth_rate"].as_f64().unwrap();
    let base = v["baseline_growth_rate"].as_f64().unwrap();
    let f = v["grind_interval_factor"].as_f64().unwrap();
    // f = ln(1 + G_r(0)) / ln(1 + G_r): check the identity on the output.
    assert!((f - base.ln_1p() / g.ln_1p()).abs() < 1e-9 * f);
    for c in v["comparisons"].as_array().unwrap() {
        if c["feasible"].as_bool().unwrap() {
            assert!(c["optimum_no_worse"].as_bool().unwrap(), "{c}");
            let cg = c["growth_rate"].as_f64().unwrap();
            assert!(g <= cg * (1.0 + 1e-4));
        }
    }
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

fn expect_exit_2(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn bad_inputs_exit_2_with_a_clear_message() {
    let base = ["optimize", "--model", MODEL];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    expect_exit_2(
        &with(&["--min-ratio", "1.0", "--max-ratio", "1.1"]),
        "--min-ratio",
    );
    expect_exit_2(
        &with(&["--min-ratio", "0.9", "--max-ratio", "0.95"]),
        "need min < 1 < max",
    );
    expect_exit_2(
        &with(&["--min-ratio", "0.9", "--max-ratio", "1.1", "--max-std=-1"]),
        "--max-std",
    );
    expect_exit_2(
        &with(&[
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--robust-damping",
            "0.5",
        ]),
        "--robust-damping",
    );
    expect_exit_2(
        &with(&[
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--robust-frequency",
            "1.1,0.9",
        ]),
        "LO <= HI",
    );
    expect_exit_2(
        &with(&[
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--speed-precision",
            "nan",
        ]),
        "--speed-precision",
    );
    expect_exit_2(
        &[
            "optimize",
            "--model",
            "/nonexistent/m.toml",
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
        ],
        "/nonexistent/m.toml",
    );
    expect_exit_2(
        &with(&[
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--format",
            "csv",
        ]),
        "json only",
    );
}

#[test]
fn timetable_precision_and_robust_flags() {
    let out = bin()
        .args([
            "optimize",
            "--model",
            MODEL,
            "--min-ratio",
            "0.92",
            "--max-ratio",
            "1.08",
        ])
        .args([
            "--timetable",
            "--speed-precision",
            "0.01",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Timetable: E[1/x] = 1 for the realised (smeared) policy, to the LP's
    // feasibility tolerance; the smeared speeds stay inside the limits.
    let r = &v["realised"];
    assert!((r["mean_inverse"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!(r["min_ratio"].as_f64().unwrap() >= 0.92);
    assert!(r["max_ratio"].as_f64().unwrap() <= 1.08);
    assert_eq!(v["limits"]["mean_constraint"], "running_time");
    assert_eq!(v["speed_precision"], 0.01);

    let out = bin()
        .args([
            "optimize",
            "--model",
            MODEL,
            "--min-ratio",
            "0.92",
            "--max-ratio",
            "1.08",
        ])
        .args(["--robust-frequency", "0.97,1.03", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["robust"]["models"], 9);
    // The worst case over the models is at least the nominal model's growth.
    let worst = v["growth_rate"].as_f64().unwrap();
    let nominal = v["robust"]["nominal_growth_rate"].as_f64().unwrap();
    assert!(worst >= nominal * (1.0 - 1e-12));
}

#[test]
fn the_library_report_is_what_the_command_prints() {
    // corrugation::optimize::assess with the settings of the flags gives
    // exactly the JSON `corrugation optimize` prints; `--atoms 0` is the
    // automatic count (`atoms: None`).
    let out = bin()
        .args(["optimize", "--model", MODEL, "--min-ratio", "0.95"])
        .args(["--max-ratio", "1.05", "--atoms", "0", "--max-std", "0.03"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let model =
        corrugation::ModalModel::from_toml_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let flags = corrugation::optimize::PolicyFlags {
        max_std: Some(0.03),
        ..corrugation::optimize::PolicyFlags::within(0.95, 1.05)
    };
    let (limits, settings) = corrugation::optimize::settings_from(&flags).unwrap();
    assert_eq!(settings.atoms, None);
    let a = corrugation::optimize::assess(&model, &limits, &settings).unwrap();
    assert_eq!(a.to_value(), printed);
    assert_eq!(printed["atoms"].as_u64(), Some(a.policy.atoms as u64));
}

#[test]
fn the_plot_extension_picks_the_format_and_outputs_are_written_together() {
    // Issue 15: `--plot p.svg` wrote PNG bytes. The extension picks the
    // format (png or svg); an unknown one is refused before the work and
    // nothing is written (see also tests/bad_inputs/sitepol.toml).
    let dir = tempfile::tempdir().unwrap();
    let (svg, out) = (dir.path().join("p.svg"), dir.path().join("o.json"));
    let base = [
        "optimize",
        "--model",
        MODEL,
        "--min-ratio",
        "0.95",
        "--max-ratio",
        "1.05",
    ];
    let st = bin()
        .args(base)
        .args(["--atoms", "41", "--fmin", "250", "--fmax", "350", "--plot"])
        .arg(&svg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.contains("optimal policy"),
        "{}",
        &text[..100]
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["atoms"], 41);
    assert!(st.stdout.is_empty(), "the JSON went to --out");
    // An unknown extension: refused at once, and --out is not written.
    let (jpg, out2) = (dir.path().join("p.jpg"), dir.path().join("o2.json"));
    let st = bin()
        .args(base)
        .arg("--plot")
        .arg(&jpg)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains(".png or .svg"), "{err}");
    assert!(!jpg.exists() && !out2.exists());
}
