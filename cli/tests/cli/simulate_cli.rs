//! `corrugation simulate` end to end: the contract form, bad input (exit 2
//! naming file, line and value) and checkpoint/resume giving identical bytes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use corrugation::ModalModel;
use corrugation::multipass::{Simd, SimulationOptions, simulate};

const MODEL: &str = r#"
mean_speed = 22.22
contact_stiffness = 1.254e9
wear_gain = 1.0e-4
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

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn profile_text(n: usize, dx: f64) -> (String, Vec<f64>) {
    let z: Vec<f64> = (0..n)
        .map(|j| if (500..505).contains(&j) { 1e-6 } else { 0.0 })
        .collect();
    let mut s = String::from("x,z\n");
    for (j, v) in z.iter().enumerate() {
        s.push_str(&format!("{:?},{:?}\n", j as f64 * dx, v));
    }
    (s, z)
}

fn run(args: &[&str]) -> Output {
    bin().arg("simulate").args(args).output().unwrap()
}

fn read_profile(p: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,z"));
    lines
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
        .collect()
}

#[test]
fn contract_form_matches_the_library_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let (ptext, z0) = profile_text(3000, 2e-4);
    let prof = write(dir.path(), "p.csv", &ptext);
    let speeds: Vec<f64> = (0..37).map(|k| 1.0 + 0.05 * (k as f64).sin()).collect();
    let stext: String = speeds.iter().map(|a| format!("{a:?}\n")).collect();
    let sp = write(dir.path(), "s.txt", &stext);
    let out = dir.path().join("out.csv");
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile-csv",
        prof.to_str().unwrap(),
        "--speeds-file",
        sp.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = read_profile(&out);
    let m = ModalModel::from_toml_str(MODEL).unwrap();
    let want = simulate(&m, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
    assert_eq!(want.log2_scale, 0);
    let gb: Vec<u64> = got.iter().map(|v| v.to_bits()).collect();
    let wb: Vec<u64> = want.profile.iter().map(|v| v.to_bits()).collect();
    assert_eq!(gb, wb);
}

#[test]
fn every_instruction_set_writes_the_same_bytes_and_the_flag_beats_the_environment() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let go = |simd: Option<&str>, env: Option<&str>, tag: &str| {
        let out = dir.path().join(format!("{tag}.csv"));
        let mut c = bin();
        c.args(["simulate", "--model", model.to_str().unwrap()]);
        c.args(["--profile", "bump", "--length", "0.6", "--passes", "40"]);
        c.args(["--dist", "normal", "--std", "0.05", "--seed", "3"]);
        c.arg("--out").arg(&out);
        if let Some(s) = simd {
            c.args(["--simd", s]);
        }
        match env {
            Some(e) => c.env("CORRUGATION_SIMD", e),
            None => c.env_remove("CORRUGATION_SIMD"),
        };
        let o = c.output().unwrap();
        (o, std::fs::read(&out).ok())
    };
    let (o, auto) = go(None, None, "auto");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let auto = auto.unwrap();
    let best = Simd::Auto.resolve().unwrap();
    for simd in Simd::ALL {
        let (o, bytes) = go(Some(simd.name()), None, simd.name());
        if simd.is_available() {
            assert!(o.status.success(), "{simd}");
            assert_eq!(bytes.as_ref(), Some(&auto), "{simd}");
        } else {
            assert_eq!(o.status.code(), Some(2), "{simd}");
            let e = String::from_utf8_lossy(&o.stderr);
            assert!(e.contains("--simd") && e.contains("lacks"), "{e}");
        }
        // The environment variable alone chooses the same way.
        let (o, bytes) = go(None, Some(simd.name()), &format!("env-{simd}"));
        assert_eq!(o.status.success(), simd.is_available(), "{simd}");
        if simd.is_available() {
            assert_eq!(bytes.as_ref(), Some(&auto), "{simd}");
        } else {
            assert!(String::from_utf8_lossy(&o.stderr).contains("CORRUGATION_SIMD"));
        }
    }
    // A bad value of the variable is refused, unless --simd overrides it.
    let (o, _) = go(None, Some("sse9"), "bad");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("CORRUGATION_SIMD") && e.contains("sse9"), "{e}");
    let (o, bytes) = go(Some(best.name()), Some("sse9"), "flag");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(bytes, Some(auto));
}

#[test]
fn bad_input_exits_2_naming_file_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let good_p = write(dir.path(), "good.csv", "x,z\n0,0\n0.001,1e-6\n0.002,0\n");
    let good_s = write(dir.path(), "good.txt", "1.0\n1.1\n");
    let out = dir.path().join("out.csv");
    let cases: Vec<(&str, &str, bool, &[&str])> = vec![
        (
            "text.csv",
            "x,z\n0,0\n0.001,abc\n0.002,0\n",
            true,
            &["line 3", "abc"],
        ),
        (
            "nan.csv",
            "x,z\n0,0\n0.001,NaN\n0.002,0\n",
            true,
            &["line 3", "NaN"],
        ),
        (
            "nonuni.csv",
            "x,z\n0,0\n0.001,0\n0.0025,0\n0.003,0\n",
            true,
            &["line 4", "0.0025", "uniform"],
        ),
        (
            "decr.csv",
            "x,z\n0,0\n0.002,0\n0.001,0\n",
            true,
            &["line 4", "0.001"],
        ),
        ("empty.csv", "", true, &["empty"]),
        ("nocol.csv", "x,h\n0,0\n0.001,0\n", true, &["\"z\""]),
        ("zero.txt", "1.0\n0\n", false, &["line 2", "0"]),
        ("neg.txt", "1.0\n1.0\n-0.5\n", false, &["line 3", "-0.5"]),
        ("nan.txt", "NaN\n", false, &["line 1", "NaN"]),
        ("word.txt", "1.0\nfast\n", false, &["line 2", "fast"]),
        ("empty.txt", "", false, &["empty"]),
    ];
    for (name, text, is_profile, needles) in cases {
        let bad = write(dir.path(), name, text);
        let (p, s) = if is_profile {
            (&bad, &good_s)
        } else {
            (&good_p, &bad)
        };
        let o = run(&[
            "--model",
            model.to_str().unwrap(),
            "--profile-csv",
            p.to_str().unwrap(),
            "--speeds-file",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name), "{name}: file not named: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: {n:?} missing in: {err}");
        }
        assert!(!out.exists(), "{name}: an output was written");
    }
}

fn outputs(dir: &Path, tag: &str) -> Vec<Vec<u8>> {
    [
        "out.csv",
        "out.peak.csv",
        "spec.csv",
        "sum.json",
        "out.pass30.csv",
    ]
    .iter()
    .map(|f| std::fs::read(dir.join(tag).join(f)).unwrap_or_else(|e| panic!("{tag}/{f}: {e}")))
    .collect()
}

fn random_run_args(dir: &Path, tag: &str, model: &Path) -> Vec<String> {
    let d = dir.join(tag);
    std::fs::create_dir_all(&d).unwrap();
    [
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "bump",
        "--length",
        "1.2",
        "--dist",
        "normal",
        "--std",
        "0.05",
        "--seed",
        "9",
        "--passes",
        "90",
        "--snapshots",
        "30",
        "--peak-band",
        "250,350",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        "--out".into(),
        d.join("out.csv").to_str().unwrap().into(),
        "--spectrum".into(),
        d.join("spec.csv").to_str().unwrap().into(),
        "--summary".into(),
        d.join("sum.json").to_str().unwrap().into(),
    ])
    .collect()
}

#[test]
fn resume_after_a_stop_writes_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let plain = random_run_args(dir.path(), "plain", &model);
    let o = bin().arg("simulate").args(&plain).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ck = dir.path().join("ck.json");
    let mut resumed = random_run_args(dir.path(), "resumed", &model);
    resumed.extend(["--checkpoint".into(), ck.to_str().unwrap().into()]);
    // Stop after 47 passes (past the snapshot at 30), then resume.
    let mut stopping = resumed.clone();
    stopping.extend(["--stop-after".into(), "47".into()]);
    let o = bin().arg("simulate").args(&stopping).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(ck.exists(), "no checkpoint");
    assert!(!dir.path().join("resumed/out.csv").exists());
    let o = bin().arg("simulate").args(&resumed).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming"));
    assert_eq!(outputs(dir.path(), "plain"), outputs(dir.path(), "resumed"));
    assert!(!ck.exists(), "the finished run leaves its checkpoint");
    // A checkpoint from other inputs is refused.
    let mut other = random_run_args(dir.path(), "other", &model);
    stopping = other.clone();
    stopping.extend([
        "--checkpoint".into(),
        ck.to_str().unwrap().into(),
        "--stop-after".into(),
        "5".into(),
    ]);
    bin().arg("simulate").args(&stopping).output().unwrap();
    other.extend(["--checkpoint".into(), ck.to_str().unwrap().into()]);
    let k = other.iter().position(|s| s == "--seed").unwrap();
    other[k + 1] = "10".into();
    let o = bin().arg("simulate").args(&other).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different run"));
}

#[test]
fn kill_9_then_rerun_writes_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let mk = |tag: &str| {
        let d = dir.path().join(tag);
        std::fs::create_dir_all(&d).unwrap();
        let v: Vec<String> = [
            "--model",
            model.to_str().unwrap(),
            "--profile",
            "bump",
            "--speed-ratio",
            "1.0",
            "--passes",
            "20000",
            "--peak-band",
            "250,350",
            "--peak-every",
            "500",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(["--out".into(), d.join("out.csv").to_str().unwrap().into()])
        .collect();
        v
    };
    let o = bin().arg("simulate").args(mk("plain")).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ck = dir.path().join("ck.json");
    let mut args = mk("killed");
    args.extend([
        "--checkpoint".into(),
        ck.to_str().unwrap().into(),
        "--checkpoint-seconds".into(),
        "0.05".into(),
    ]);
    let mut child = bin().arg("simulate").args(&args).spawn().unwrap();
    let t0 = std::time::Instant::now();
    while !ck.exists() && t0.elapsed().as_secs() < 60 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill(); // SIGKILL on Unix
    let _ = child.wait();
    let o = bin().arg("simulate").args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["out.csv", "out.peak.csv"] {
        assert_eq!(
            std::fs::read(dir.path().join("plain").join(f)).unwrap(),
            std::fs::read(dir.path().join("killed").join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn acceleration_reports_the_exact_error_and_refuses_a_large_factor() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", &MODEL.replace("1.0e-4", "1.0e-7"));
    let out = dir.path().join("out.csv");
    let sum = dir.path().join("sum.json");
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "bump",
        "--length",
        "0.6",
        "--speed-ratio",
        "1",
        "--passes",
        "50000",
        "--acceleration",
        "1000",
        "--out",
        out.to_str().unwrap(),
        "--summary",
        sum.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("eq (36)"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["model_passes"], 50);
    let a = &s["acceleration"];
    let (exact, eq36) = (
        a["exact_error_percent"].as_f64().unwrap(),
        a["eq36_estimate_percent"].as_f64().unwrap(),
    );
    // The notes: eq (36) overstates the exact error 17-60 times for this model.
    assert!(
        exact > 0.0 && eq36 > 10.0 * exact && eq36 < 100.0 * exact,
        "{exact} {eq36}"
    );
    // F K_b / (4 zeta_min) = 1e5 * 1e-7 / 0.0084 = 1.19 > 0.1: refused.
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "bump",
        "--length",
        "0.6",
        "--speed-ratio",
        "1",
        "--passes",
        "100000",
        "--acceleration",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("refused"));
}

#[test]
fn roughness_profile_from_a_third_octave_file() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let spec = write(
        dir.path(),
        "r.csv",
        "wavelength_m,level_db\n0.08,5\n0.063,3\n0.05,0\n",
    );
    let out = dir.path().join("out.csv");
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "roughness",
        "--length",
        "2",
        "--roughness-spectrum",
        spec.to_str().unwrap(),
        "--roughness-seed",
        "3",
        "--passes",
        "0",
        "--speed-ratio",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    // Zero passes is refused (not a positive multiple of F = 1).
    assert_eq!(o.status.code(), Some(2));
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "roughness",
        "--length",
        "2",
        "--roughness-spectrum",
        spec.to_str().unwrap(),
        "--roughness-seed",
        "3",
        "--passes",
        "1",
        "--speed-ratio",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // rms of the three bands together: sqrt(sum 10^(L/10)) um, and one pass
    // with K_b = 1e-4 changes it by far less than 1 %.
    let z = read_profile(&out);
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    let want = 1e-6 * (10f64.powf(0.5) + 10f64.powf(0.3) + 1.0).sqrt();
    assert!((rms / want - 1.0).abs() < 0.01, "{rms} {want}");
    let bad = write(dir.path(), "bad.csv", "wavelength_m,level_db\n0.08,loud\n");
    let o = run(&[
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "roughness",
        "--roughness-spectrum",
        bad.to_str().unwrap(),
        "--passes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad.csv") && e.contains("line 2") && e.contains("loud"),
        "{e}"
    );
}

/// The run that `ctrl_c_saves...` interrupts: 3e5 passes of a 0.6 m
/// profile (about 4.5 s of CPU in the test profile here), long enough to be
/// running when the signal comes (lock, 0.4 s, a refused second run) on a
/// machine several times faster, short enough that the uninterrupted
/// reference and the cut + resumed run stay a small part of the suite.
fn interrupt_run_args(dir: &Path, tag: &str, model: &Path) -> Vec<String> {
    let d = dir.join(tag);
    std::fs::create_dir_all(&d).unwrap();
    let p = |f: &str| d.join(f).to_str().unwrap().to_string();
    [
        "--model",
        model.to_str().unwrap(),
        "--profile",
        "bump",
        "--length",
        "0.6",
        "--dist",
        "normal",
        "--std",
        "0.05",
        "--seed",
        "4",
        "--passes",
        "3e5",
        "--snapshots",
        "50",
        "--peak-band",
        "250,350",
        "--peak-every",
        "1000",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        "--out".into(),
        p("out.csv"),
        "--spectrum".into(),
        p("spec.csv"),
        "--summary".into(),
        p("sum.json"),
    ])
    .collect()
}

/// Waits until `path` exists (or the child ends), at most 60 s.
fn wait_for_file(child: &mut std::process::Child, path: &Path) {
    let t0 = std::time::Instant::now();
    while !path.exists() && t0.elapsed().as_secs() < 60 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

#[test]
fn ctrl_c_saves_a_checkpoint_says_how_to_resume_and_the_resumed_run_is_identical() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", MODEL);
    let o = bin()
        .arg("simulate")
        .args(interrupt_run_args(dir.path(), "plain", &model))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let args = interrupt_run_args(dir.path(), "cut", &model);
    let cut = dir.path().join("cut");
    let mut child = bin()
        .arg("simulate")
        .args(&args)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The run holds the lock on its outputs: a second run on the same
    // checkpoint is refused, naming the file and the process.
    let ck = cut.join("out.csv.checkpoint");
    wait_for_file(&mut child, &cut.join(".out.csv.lock"));
    std::thread::sleep(std::time::Duration::from_millis(400));
    let mut other = interrupt_run_args(dir.path(), "other", &model);
    other.extend(["--checkpoint".into(), ck.to_str().unwrap().into()]);
    let o = bin().arg("simulate").args(&other).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("out.csv.checkpoint") && e.contains(&format!("process {}", child.id())),
        "{e}"
    );
    let sent = std::time::Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stopped_in = sent.elapsed().as_secs_f64();
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{e}");
    assert!(stopped_in < 3.0, "took {stopped_in} s to stop");
    assert!(ck.exists(), "no checkpoint: {e}");
    assert!(
        e.contains("resume with") && e.contains("--checkpoint"),
        "{e}"
    );
    assert!(
        !cut.join("out.csv").exists(),
        "an interrupted run wrote --out"
    );
    assert!(!cut.join(".out.csv.lock").exists(), "the lock is left");
    // Resume with the printed command's extra flag.
    let mut resumed = args.clone();
    resumed.extend(["--checkpoint".into(), ck.to_str().unwrap().into()]);
    let o = bin().arg("simulate").args(&resumed).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("resuming"), "{e}");
    let files = [
        "out.csv",
        "out.peak.csv",
        "spec.csv",
        "sum.json",
        "out.pass50.csv",
    ];
    for f in files {
        assert_eq!(
            std::fs::read(dir.path().join("plain").join(f)).unwrap(),
            std::fs::read(cut.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(!ck.exists(), "the finished run leaves its checkpoint");
}
