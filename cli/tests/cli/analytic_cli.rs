//! The `corrugation analytic` command-line contract.

use std::process::Command;

const MODEL: &str = r#"
mean_speed = 22.22
contact_stiffness = 1.254e9
wear_gain = 2.0e-4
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

fn setup(speeds: &str) -> (tempfile::TempDir, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("model.toml");
    let s = dir.path().join("speeds.txt");
    std::fs::write(&m, MODEL).unwrap();
    std::fs::write(&s, speeds).unwrap();
    (
        dir,
        m.to_string_lossy().into_owned(),
        s.to_string_lossy().into_owned(),
    )
}

#[test]
fn json_has_the_contract_keys_and_matches_the_library() {
    let (_d, m, s) = setup("1.0\n# a comment\n0.98\n1.03\n");
    for (prof, extra) in [
        ("impulse", vec![]),
        ("step", vec!["--amplitude", "2e-7"]),
        ("sine", vec!["--wavelength", "0.05"]),
        ("bump", vec!["--bump-length", "0.002", "--position", "0.01"]),
    ] {
        let out = bin()
            .args([
                "analytic",
                "--model",
                &m,
                "--profile",
                prof,
                "--speeds-file",
                &s,
            ])
            .args(["--x", "0.005,0.02,0.3", "--format", "json"])
            .args(&extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in ["x", "z", "error_estimate", "passes", "precision"] {
            assert!(v.get(key).is_some(), "{prof}: no {key}");
        }
        assert_eq!(v["passes"], 3);
        assert_eq!(v["z"].as_array().unwrap().len(), 3);
        assert_eq!(v.get("delta_coefficient").is_some(), prof == "impulse");
    }
    // The step values equal the library's (same doubles: printed round-trip).
    let out = bin()
        .args([
            "analytic",
            "--model",
            &m,
            "--profile",
            "step",
            "--speeds-file",
            &s,
        ])
        .args(["--x", "0.1,0.2"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let model = corrugation::ModalModel::from_toml_str(MODEL).unwrap();
    let lib = corrugation::analytic::AnalyticSolution::new(
        &model,
        &[1.0, 0.98, 1.03],
        corrugation::analytic::InitialProfile::Step { height: 1e-7 },
    )
    .unwrap()
    .profile_at(&[0.1, 0.2])
    .unwrap();
    let z: Vec<f64> = v["z"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap())
        .collect();
    assert_eq!(z, lib.z);
}

#[test]
fn grid_form_and_csv() {
    let (d, m, s) = setup("1.0\n1.0\n");
    let out_path = d.path().join("out.csv");
    let st = bin()
        .args([
            "analytic",
            "--model",
            &m,
            "--profile",
            "sine",
            "--speeds-file",
            &s,
        ])
        .args([
            "--length", "0.1", "--dx", "0.01", "--format", "csv", "--out",
        ])
        .arg(&out_path)
        .status()
        .unwrap();
    assert!(st.success());
    let text = std::fs::read_to_string(&out_path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "x_m,z_m,error_m");
    assert_eq!(lines.len(), 1 + 11, "{text}");
    assert!(lines[1].starts_with("0.0,"));
}

#[test]
fn bad_speeds_files_are_refused_with_file_line_and_value() {
    for (content, line, what) in [
        ("1.0\nfast\n", ":2", "fast"),
        ("1.0\n0\n", ":2", "0"),
        ("nan\n", ":1", "nan"),
        ("1.0\n\n1.0\n", ":2", "empty"),
        ("", "", "no speed ratios"),
        ("-1.5\n", ":1", "-1.5"),
    ] {
        let (_d, m, s) = setup(content);
        let out = bin()
            .args([
                "analytic",
                "--model",
                &m,
                "--profile",
                "step",
                "--speeds-file",
                &s,
            ])
            .args(["--x", "0.1"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{content:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("speeds.txt{line}")), "{err}");
        assert!(err.contains(what), "{err}");
    }
}

#[test]
fn bad_arguments_exit_2() {
    let (_d, m, s) = setup("1.0\n");
    for extra in [
        vec!["--x", "0.1", "--profile", "sine", "--wavelength", "-1"],
        vec!["--x", "0.1,abc", "--profile", "step"],
        vec!["--profile", "step"],
        vec!["--length", "1", "--dx", "0", "--profile", "step"],
    ] {
        let out = bin()
            .args(["analytic", "--model", &m, "--speeds-file", &s])
            .args(&extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
    }
}
