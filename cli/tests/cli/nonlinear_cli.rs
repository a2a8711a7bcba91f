//! Issue 14 end to end: the linear limit in `growth`, and
//! `simulate --physical FILE --contact hertz|linear` against the library.

use std::path::{Path, PathBuf};
use std::process::Command;

use corrugation::nonlinear::{ContactLaw, NonlinearPass};
use corrugation::physical::PhysicalParameters;
use corrugation::profile::{Grid, sine};
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_corrugation");

fn example() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples/table1-physical.toml")
}

fn ok(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).output().expect("binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `growth` on the derived Table 1 model: the linear limit at constant
/// speed is P0 / (k_c |1 - D|) = 0.3194 um at the peak (docs/model.md,
/// "The linear limit"); on a model without `wheel_load` it is null with
/// the reason.
#[test]
fn growth_reports_the_linear_limit() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("t1.toml");
    let phys = example();
    ok(&[
        "model",
        "--physical",
        s(&phys),
        "--format",
        "toml",
        "--out",
        s(&model),
    ]);
    let v: Value =
        serde_json::from_str(&ok(&["growth", "--model", s(&model), "--dist", "constant"])).unwrap();
    let z = v["linear_limit_amplitude_m"].as_f64().unwrap();
    assert!((z / 0.3194e-6 - 1.0).abs() < 1e-3, "{z}");
    assert_eq!(v["linear_limit_speed_ratio"].as_f64(), Some(1.0));
    assert!(v.get("linear_limit_reason").is_none());
    let text = std::fs::read_to_string(&model).unwrap();
    let bare: String = text
        .lines()
        .filter(|l| !l.starts_with("wheel_load"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&model, bare).unwrap();
    let v: Value =
        serde_json::from_str(&ok(&["growth", "--model", s(&model), "--dist", "constant"])).unwrap();
    assert!(v["linear_limit_amplitude_m"].is_null());
    assert!(
        v["linear_limit_reason"]
            .as_str()
            .unwrap()
            .contains("wheel_load")
    );
}

/// The Hertz run of the command line is the library's passes, bit for bit
/// (the profile's and the force's text), with the summary's keys.
#[test]
fn simulate_hertz_is_the_library() {
    let dir = tempfile::tempdir().unwrap();
    let (out, force, sum) = (
        dir.path().join("o.csv"),
        dir.path().join("f.csv"),
        dir.path().join("s.json"),
    );
    let phys = example();
    ok(&[
        "simulate",
        "--physical",
        s(&phys),
        "--contact",
        "hertz",
        "--profile",
        "sine",
        "--amplitude",
        "3e-6",
        "--wavelength",
        "0.0745",
        "--length",
        "1.5",
        "--passes",
        "2",
        "--speed-ratio",
        "0.98",
        "--out",
        s(&out),
        "--force-out",
        s(&force),
        "--summary",
        s(&sum),
    ]);
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4).unwrap();
    let grid = Grid::from_length(1.5, 2e-4).unwrap();
    let z0 = sine(grid, 3e-6, 0.0745).unwrap();
    let n = z0.len();
    let p1 = pass.run_pass(0.98, &z0, ContactLaw::Hertz).unwrap();
    let p2 = pass.run_pass(0.98, &p1.profile, ContactLaw::Hertz).unwrap();
    let rows = |path: &Path| -> Vec<f64> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect()
    };
    let (z, f) = (rows(&out), rows(&force));
    assert_eq!(z.len(), n);
    // Round-trip text: the same bits.
    assert_eq!(z, p2.profile);
    assert_eq!(f, p2.force);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(v["contact"], "hertz");
    assert_eq!(
        v["contact_loss_fraction"].as_f64(),
        Some(p2.contact_loss_fraction)
    );
    assert!(p2.contact_loss_fraction > 0.0);
    assert_eq!(v["max_force_ratio"].as_f64(), Some(p2.max_force_ratio));
    assert_eq!(v["steady_wear_m"].as_f64(), Some(2.0 * p2.steady_wear));
}

/// `--physical` with the default `--contact linear` is today's simulation
/// of the derived model: byte-identical to `--model` of its TOML, for a
/// lumped file (its modes) and for a track (the fitted model of its D(s),
/// the contact filter on, as `model --physical` writes it).
#[test]
fn simulate_physical_linear_is_the_modal_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("t1.toml");
    let track = example().with_file_name("track-60e1-physical.toml");
    // The fitted model holds on 20-3000 Hz: a sine of 25 mm at 22 m/s.
    let sine: &[&str] = &["--profile", "sine", "--wavelength", "0.025"];
    for (phys, profile) in [(example(), &["--profile", "bump"][..]), (track, sine)] {
        ok(&[
            "model",
            "--physical",
            s(&phys),
            "--format",
            "toml",
            "--out",
            s(&model),
        ]);
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
        let mut common = profile.to_vec();
        common.extend(["--length", "0.5", "--passes", "20"]);
        let mut args = vec!["simulate", "--physical", s(&phys), "--out", s(&a)];
        args.extend(&common);
        ok(&args);
        let mut args = vec!["simulate", "--model", s(&model), "--out", s(&b)];
        args.extend(&common);
        ok(&args);
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    }
}

/// The Hertz pass on a track (docs/model.md, "The Hertz pass on a
/// track"): `simulate --physical TRACK --contact hertz --contact-filter
/// none` is the library's pass on the fitted D(s) of the file
/// (`NonlinearPass::on_track`, the default band and tolerance of `model
/// --physical`), pass after pass, bit for bit; the file with
/// `contact_filter = "none"` gives the same bytes.
#[test]
fn simulate_hertz_on_a_track_is_the_library() {
    use corrugation::fit::{FitOptions, fit_pass_dynamics};
    use corrugation::growth::track_report::fit_band;
    use corrugation::physical::track::derive_track;
    let dir = tempfile::tempdir().unwrap();
    let track = example().with_file_name("track-60e1-physical.toml");
    let text = std::fs::read_to_string(&track)
        .unwrap()
        .replace("contact_filter = \"hertz\"", "contact_filter = \"none\"");
    let off = dir.path().join("off.toml");
    std::fs::write(&off, &text).unwrap();
    let run = |file: &Path, extra: &[&str], out: &Path| {
        let mut args = vec!["simulate", "--physical", s(file), "--contact", "hertz"];
        args.extend(extra);
        args.extend([
            "--profile",
            "sine",
            "--amplitude",
            "6e-5",
            "--wavelength",
            "0.025",
        ]);
        args.extend(["--length", "0.6", "--passes", "3", "--out", s(out)]);
        ok(&args);
        std::fs::read_to_string(out).unwrap()
    };
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let flagged = run(&track, &["--contact-filter", "none"], &a);
    assert_eq!(flagged, run(&off, &[], &b));
    let d = derive_track(&text, None, None).unwrap();
    let (band, points) = fit_band(&d, None, None, None).unwrap();
    let fit = fit_pass_dynamics(
        &d.transfer,
        [band.fmin_hz, band.fmax_hz],
        points,
        &FitOptions::default(),
    )
    .unwrap();
    let pass = NonlinearPass::on_track(&d, fit, 2e-4).unwrap();
    assert!(pass.has_velocity_terms());
    let mut z = sine(Grid::from_length(0.6, 2e-4).unwrap(), 6e-5, 0.025).unwrap();
    let mut last = None;
    for _ in 0..3 {
        let o = pass.run_pass(1.0, &z, ContactLaw::Hertz).unwrap();
        z = o.profile.clone();
        last = Some(o);
    }
    let got: Vec<f64> = (flagged.lines().skip(1))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(got, z);
    // The 60 um sine at 25 mm loads the wheel well beyond the linear range.
    assert!(last.unwrap().max_force_ratio > 1.3);
}

/// Eleven passes: the command line runs the first ten in the wavefront
/// over passes (a block of eight and one of two), and gives the bits of
/// the library's passes one after another.
#[test]
fn simulate_hertz_many_passes_is_pass_after_pass() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let phys = example();
    ok(&[
        "simulate",
        "--physical",
        s(&phys),
        "--contact",
        "hertz",
        "--profile",
        "sine",
        "--amplitude",
        "3e-6",
        "--wavelength",
        "0.0745",
        "--length",
        "0.6",
        "--passes",
        "11",
        "--out",
        s(&out),
    ]);
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4).unwrap();
    let mut z = sine(Grid::from_length(0.6, 2e-4).unwrap(), 3e-6, 0.0745).unwrap();
    for _ in 0..11 {
        z = pass.run_pass(1.0, &z, ContactLaw::Hertz).unwrap().profile;
    }
    let got: Vec<f64> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(got, z);
}
