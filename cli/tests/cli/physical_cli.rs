//! `corrugation model` end to end: the contract keys, the TOML round trip
//! into `--model` of other commands, the shipped physical file reproducing the
//! preset, and errors (file, key, value, reason; exit code 2).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use corrugation::ModalModel;
use corrugation::physical::{self, PhysicalParameters};
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_corrugation");

fn example() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples/table1-physical.toml")
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("binary runs")
}

fn ok_stdout(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs, expects exit code 2 and returns stderr.
fn fails(args: &[&str]) -> String {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty());
    String::from_utf8(out.stderr).unwrap()
}

/// serde_json writes shortest round-trip floats, but its default parser (the
/// crate is built without `float_roundtrip`) may land 1 ulp off: compare to
/// 2 ulps. (The TOML round trip below is checked exactly.)
fn same(got: Option<f64>, want: f64) {
    let got = got.expect("a number");
    assert!(
        (got - want).abs() <= 2.0 * f64::EPSILON * want.abs(),
        "{got} vs {want}"
    );
}

#[test]
fn preset_json_has_the_contract_keys_and_the_library_numbers() {
    let text = ok_stdout(&["model", "--preset", "table1", "--format", "json"]);
    let v: Value = serde_json::from_str(&text).unwrap();
    let d = physical::derive(&PhysicalParameters::table1()).unwrap();
    same(v["mean_speed"].as_f64(), 22.22);
    same(v["contact_stiffness"].as_f64(), d.model.contact_stiffness());
    same(v["wear_gain"].as_f64(), d.model.wear_gain());
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for (j, m) in modes.iter().enumerate() {
        let want = d.model.modes()[j];
        same(m["frequency_hz"].as_f64(), want.frequency_hz);
        same(m["damping_ratio"].as_f64(), want.damping_ratio);
        same(m["modal_mass"].as_f64(), want.modal_mass);
        same(m["wheel_participation"].as_f64(), want.wheel_participation);
    }
    let c = &v["contact"];
    same(
        c["semi_axis_rolling_m"].as_f64(),
        d.contact.semi_axis_rolling,
    );
    same(
        c["semi_axis_lateral_m"].as_f64(),
        d.contact.semi_axis_lateral,
    );
    same(c["peak_pressure_pa"].as_f64(), d.contact.peak_pressure);
    same(c["approach_m"].as_f64(), d.contact.approach);
    same(v["creep_coefficient"].as_f64(), d.wear.creep_coefficient);
    same(
        v["steady_wear_per_pass_m"].as_f64(),
        d.wear.steady_wear_per_pass,
    );
    same(v["traction_ratio"].as_f64(), 0.1);
    let sff = v["static_force_fraction"].as_f64().unwrap();
    assert!((sff - 1.0).abs() < 1e-12);
}

#[test]
fn toml_output_loads_with_model_of_other_commands() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t1.toml");
    let p = path.to_str().unwrap();
    let out = run(&[
        "model", "--preset", "table1", "--format", "toml", "--out", p,
    ]);
    assert!(out.status.success());
    assert!(out.stdout.is_empty(), "--out writes the file, not stdout");
    let text = std::fs::read_to_string(&path).unwrap();
    // Intermediate quantities as comments, then the model.
    assert!(text.contains("# creep coefficient C_xi"));
    let loaded = ModalModel::from_toml_str(&text).unwrap();
    assert_eq!(loaded, physical::table1_model(), "TOML round trip is exact");
    // Another command takes it.
    let resp = ok_stdout(&[
        "response", "--model", p, "--fmin", "290", "--fmax", "300", "--points", "3",
    ]);
    let v: Value = serde_json::from_str(&resp).unwrap();
    assert_eq!(v["log_gain"].as_array().unwrap().len(), 3);
    // And `model --model` validates and echoes it.
    let echo = ok_stdout(&["model", "--model", p, "--format", "json"]);
    let e: Value = serde_json::from_str(&echo).unwrap();
    same(e["contact_stiffness"].as_f64(), loaded.contact_stiffness());
    assert_eq!(e["modes"].as_array().unwrap().len(), 2);
    assert!(
        e.get("contact").is_none(),
        "no derivation for a modal model"
    );
    let echo_toml = ok_stdout(&["model", "--model", p, "--format", "toml"]);
    assert_eq!(ModalModel::from_toml_str(&echo_toml).unwrap(), loaded);
}

#[test]
fn shipped_physical_file_reproduces_the_preset() {
    let ex = example();
    let ex = ex.to_str().unwrap();
    let a = ok_stdout(&["model", "--preset", "table1", "--format", "json"]);
    let b = ok_stdout(&["model", "--physical", ex, "--format", "json"]);
    assert_eq!(a, b, "json identical byte for byte");
    let a = ok_stdout(&["model", "--preset", "table1", "--format", "toml"]);
    let b = ok_stdout(&["model", "--physical", ex, "--format", "toml"]);
    // Only the first comment line (the source) differs.
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&a), body(&b));
    assert_eq!(
        ModalModel::from_toml_str(&a).unwrap(),
        ModalModel::from_toml_str(&b).unwrap()
    );
}

/// Writes the shipped physical file with one substitution and returns the
/// stderr of `model --physical` on it (which must exit with 2).
fn physical_error(dir: &Path, from: &str, to: &str) -> (String, String) {
    let text = std::fs::read_to_string(example()).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join("bad.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    let p = path.to_str().unwrap().to_string();
    (fails(&["model", "--physical", &p, "--format", "json"]), p)
}

#[test]
fn physical_file_errors_name_file_key_value_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    // Negative rail mass.
    let (e, p) = physical_error(dir.path(), "mass = 50.0", "mass = -50.0");
    assert!(e.contains(&p), "{e}");
    assert!(e.contains("rail.layer[1].mass = -50"), "{e}");
    assert!(e.contains("must be > 0"), "{e}");
    // Unknown key (a typo must not be ignored).
    let (e, p) = physical_error(dir.path(), "wheel_mass = ", "wheel_mas = ");
    assert!(e.contains(&p) && e.contains("wheel_mas"), "{e}");
    assert!(e.contains("unknown field"), "{e}");
    // Poisson's ratio out of range.
    let (e, _) = physical_error(dir.path(), "poisson_ratio = 0.3", "poisson_ratio = 0.7");
    assert!(
        e.contains("poisson_ratio = 0.7") && e.contains("(-1, 0.5)"),
        "{e}"
    );
    // Traction ratio at full slip.
    let (e, _) = physical_error(dir.path(), "traction_ratio = 0.1", "traction_ratio = 1.0");
    assert!(
        e.contains("traction_ratio = 1") && e.contains("(0, 1)"),
        "{e}"
    );
    // Not finite.
    let (e, _) = physical_error(dir.path(), "wheel_load = 66000.0", "wheel_load = nan");
    assert!(
        e.contains("wheel_load = NaN") && e.contains("finite"),
        "{e}"
    );
    // Wrong type.
    let (e, _) = physical_error(dir.path(), "wheel_radius = 0.46", "wheel_radius = \"big\"");
    assert!(e.contains("wheel_radius"), "{e}");
    // Not TOML, empty, missing.
    let bad = dir.path().join("garbage.toml");
    std::fs::write(&bad, "this is [not toml").unwrap();
    let e = fails(&["model", "--physical", bad.to_str().unwrap()]);
    assert!(e.contains("garbage.toml"), "{e}");
    std::fs::write(&bad, "\n").unwrap();
    let e = fails(&["model", "--physical", bad.to_str().unwrap()]);
    assert!(e.contains("empty"), "{e}");
    let e = fails(&["model", "--physical", "/nonexistent/x.toml"]);
    assert!(e.contains("/nonexistent/x.toml"), "{e}");
}

#[test]
fn usage_errors_exit_with_2() {
    let e = fails(&["model", "--preset", "table2"]);
    assert!(e.contains("table2") && e.contains("table1"), "{e}");
    fails(&["model"]);
    let ex = example();
    fails(&[
        "model",
        "--preset",
        "table1",
        "--physical",
        ex.to_str().unwrap(),
    ]);
    let e = fails(&["model", "--preset", "table1", "--format", "csv"]);
    assert!(e.contains("csv"), "{e}");
}
