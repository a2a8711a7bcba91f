//! `corrugation site --train` (issue 22 section 3): the example track site
//! under the two-axle bogie against an independent call of `growth
//! --train` on the same speed log, the per-wheel figures, the EN 13231-3
//! bands in the JSON and the report, and the refusal of a train on a modal
//! model with `growth --train`'s own message.

use std::process::Command;

const EX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The site's growth under the observed speeds is `growth --train
/// --dist empirical` on the same log (its own search band, 20-3000 Hz,
/// holds the peak): G_r within 1e-3; per wheel expm1(ln(1 + G_r) / 2); the
/// train's offsets as the file gives them; four EN bands with depths.
#[test]
fn bogie_site_is_the_growth_of_the_train() {
    let dir = tempfile::tempdir().unwrap();
    let run = bin()
        .args(["site", "--site", &format!("{EX}/site/track.toml")])
        .args(["--train", &format!("{EX}/train-bogie.toml"), "--out-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("site.json")).unwrap();
    let site: serde_json::Value = serde_json::from_str(&text).unwrap();
    let growth = json(
        &bin()
            .args([
                "growth",
                "--physical",
                &format!("{EX}/track-60e1-physical.toml"),
            ])
            .args([
                "--train",
                &format!("{EX}/train-bogie.toml"),
                "--dist",
                "empirical",
            ])
            .args(["--speeds-log", &format!("{EX}/site/speeds.csv")])
            .args(["--format", "json"])
            .output()
            .unwrap(),
    );
    let g = |v: &serde_json::Value| v.as_f64().unwrap();
    let (gs, gg) = (
        g(&site["observed"]["growth_rate"]),
        g(&growth["growth_rate"]),
    );
    assert!((gs / gg - 1.0).abs() < 1e-3, "site {gs} vs growth {gg}");
    assert_eq!(site["wheels"], 2);
    let per_wheel = g(&site["observed"]["growth_rate_per_wheel"]);
    assert!((per_wheel - (gs.ln_1p() / 2.0).exp_m1()).abs() <= 1e-12 * per_wheel);
    assert!((per_wheel / g(&growth["growth_rate_per_wheel"]) - 1.0).abs() < 1e-3);
    assert_eq!(site["train"]["offsets_m"], serde_json::json!([0.0, 2.5]));
    for key in [
        "offsets_m",
        "wheel_load_n",
        "contact_stiffness",
        "wear_gain",
        "wheels",
    ] {
        assert_eq!(site["train"][key], growth["model"]["train"][key], "{key}");
    }
    let bands = site["en13231_bands"].as_array().unwrap();
    assert_eq!(bands.len(), 4);
    assert!(bands.iter().all(|b| b["resolved"] == true));
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## EN 13231-3 wavelength bands"));
    assert!(report.contains("dB per 1000 train passes"));
    assert!(report.contains("train passes a day"));
}

/// A train on a modal model: `site` refuses it with `growth --train`'s
/// message, word for word.
#[test]
fn train_on_a_modal_model_is_refused_as_growth_refuses_it() {
    let model = format!("{EX}/site/model.toml");
    let train = format!("{EX}/train-bogie.toml");
    let site = bin()
        .args(["site", "--model", &model, "--train", &train])
        .args([
            "--speeds-log",
            &format!("{EX}/site/speeds.csv"),
            "--passes-per-day",
            "10",
        ])
        .output()
        .unwrap();
    let growth = bin()
        .args([
            "growth", "--model", &model, "--train", &train, "--dist", "constant",
        ])
        .output()
        .unwrap();
    assert_eq!(site.status.code(), Some(2));
    assert_eq!(growth.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&growth.stderr).to_string();
    assert!(
        msg.contains("--train needs the rail's transfer receptance"),
        "{msg}"
    );
    assert_eq!(String::from_utf8_lossy(&site.stderr), msg);
}
