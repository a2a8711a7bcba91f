//! Issue 24, section 3: no panic, no runaway, no damage outside the outputs.
//!
//! * Outputs are written to regular files only: a symbolic link is written
//!   through (the link stays, its target is replaced); a device, a FIFO, a
//!   folder is refused by name and kind before the work, without blocking;
//!   the same for the checkpoint and the lock files.
//! * Inputs are read from regular files only, within the size cap.
//! * A measured receptance used as a track runs at its own band by default,
//!   and agrees with the modelled track it was computed from.
//! * The LP refuses a band where the receptance is not finite, no panic.
//! * The memory estimate respects `ulimit -v`; sweeps on a track or a fitted
//!   model have an estimate.
//! * Two SIGINTs within milliseconds (`timeout -s INT` signals the process
//!   and its group) are one interrupt: the checkpoint is saved, exit 130.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

/// Runs `c` to its end, at most `limit` seconds: a run past it is killed
/// and the test fails (a FIFO that blocks, a runaway).
fn run_within(mut c: Command, limit: f64) -> Output {
    let mut child = c
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed().as_secs_f64() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{c:?} ran past {limit} s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The Table 1 modal model as a file in `dir`.
fn model(dir: &Path) -> PathBuf {
    let p = dir.join("m.toml");
    let o = bin()
        .args(["model", "--preset", "table1", "--format", "toml"])
        .output()
        .unwrap();
    assert!(o.status.success());
    std::fs::write(&p, &o.stdout).unwrap();
    p
}

/// A quick command writing `out`: G_r of the Table 1 model.
fn growth_to(model: &Path, out: &Path) -> Command {
    let mut c = bin();
    c.args(["growth", "--model"])
        .arg(model)
        .args(["--dist", "normal", "--std", "0.05", "--out"])
        .arg(out);
    c
}

fn mkfifo(path: &Path) {
    let s = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(s.success());
}

/// Refused with exit 2 within a few seconds, the message holding `parts`.
fn refused(c: Command, parts: &[&str]) {
    let o = run_within(c, 20.0);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for p in parts {
        assert!(e.contains(p), "{p:?} not in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn outputs_refuse_devices_fifos_and_folders_by_kind_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    refused(
        growth_to(&m, Path::new("/dev/null")),
        &["--out /dev/null", "a character device"],
    );
    refused(
        growth_to(&m, Path::new("/dev/full")),
        &["--out /dev/full", "a character device"],
    );
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    refused(growth_to(&m, &fifo), &["fifo", "a FIFO"]);
    refused(growth_to(&m, dir.path()), &["a folder"]);
    // A link to a FIFO is refused naming the FIFO.
    let to_fifo = dir.path().join("to-fifo.json");
    std::os::unix::fs::symlink(&fifo, &to_fifo).unwrap();
    refused(
        growth_to(&m, &to_fifo),
        &["to-fifo.json", "is a link to", "a FIFO"],
    );
    // Nothing was written beside them.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left.len(), 3, "{left:?}");
}

#[test]
fn an_output_link_is_kept_and_its_target_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let plain = dir.path().join("plain.json");
    let o = run_within(growth_to(&m, &plain), 60.0);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = std::fs::read(&plain).unwrap();
    // A relative link into a sub-folder.
    std::fs::create_dir(dir.path().join("data")).unwrap();
    let target = dir.path().join("data").join("real.json");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink("data/real.json", &link).unwrap();
    let o = run_within(growth_to(&m, &link), 60.0);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink(),
        "the link was replaced by a file"
    );
    assert_eq!(std::fs::read(&target).unwrap(), expected);
    // A dangling link: its target is created.
    let dangling = dir.path().join("dangling.json");
    let new = dir.path().join("data").join("new.json");
    std::os::unix::fs::symlink(&new, &dangling).unwrap();
    let o = run_within(growth_to(&m, &dangling), 60.0);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&new).unwrap(), expected);
    assert!(
        std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // No temporary or lock file is left anywhere.
    for d in [dir.path().to_path_buf(), dir.path().join("data")] {
        for e in std::fs::read_dir(&d).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.starts_with('.'), "left {name} in {}", d.display());
        }
    }
}

#[test]
fn a_checkpoint_or_lock_that_is_not_a_regular_file_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let fifo = dir.path().join("ck");
    mkfifo(&fifo);
    let mut c = bin();
    c.args(["simulate", "--model"])
        .arg(&m)
        .args(["--profile", "bump", "--length", "1.2", "--passes", "10"])
        .arg("--out")
        .arg(dir.path().join("o.csv"))
        .arg("--checkpoint")
        .arg(&fifo);
    refused(c, &["--checkpoint", "a FIFO"]);
    // A FIFO where the lock file of an output goes: reading it to find its
    // owner would block.
    let out = dir.path().join("g.json");
    mkfifo(&dir.path().join(".g.json.lock"));
    refused(growth_to(&m, &out), &[".g.json.lock", "a FIFO"]);
    assert!(!out.exists());
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    mkfifo(&fifo);
    for (path, kind) in [
        (PathBuf::from("/dev/zero"), "a character device"),
        (fifo.clone(), "a FIFO"),
        (dir.path().to_path_buf(), "a folder"),
    ] {
        let mut c = bin();
        c.args(["growth", "--dist", "constant", "--model"])
            .arg(&path);
        refused(c, &[&format!("{}: cannot read file", path.display()), kind]);
    }
    // A measured receptance named /dev/zero in a track file (it used to be
    // read to 4 GB).
    let text = std::fs::read_to_string(format!("{EXAMPLES}/track-60e1-physical.toml")).unwrap();
    let head = &text[..text.find("[track]").unwrap()];
    let p = dir.path().join("zero.toml");
    std::fs::write(
        &p,
        format!("{head}[track]\nsupport = \"measured\"\nmeasured = \"/dev/zero\"\n"),
    )
    .unwrap();
    let mut c = bin();
    c.args(["growth", "--dist", "constant", "--physical"])
        .arg(&p);
    refused(c, &["/dev/zero: cannot read file", "a character device"]);
    // A file above the cap: refused on its size, the cap in the message.
    let big = dir.path().join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(corrugation_io::files::MAX_INPUT_BYTES + 1)
        .unwrap();
    let mut c = bin();
    c.args(["growth", "--dist", "constant", "--model"])
        .arg(&big);
    refused(c, &["big.csv: cannot read file", "256 MiB"]);
}

/// The example physical file with its track replaced by the measured
/// midspan receptance (computed from the same track: docs/formats.md).
fn measured_track(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(format!("{EXAMPLES}/track-60e1-physical.toml")).unwrap();
    let head = &text[..text.find("[track]").unwrap()];
    std::fs::copy(
        format!("{EXAMPLES}/track-measured-midspan.csv"),
        dir.join("mid.csv"),
    )
    .unwrap();
    let p = dir.join("measured.toml");
    std::fs::write(
        &p,
        format!("{head}[track]\nsupport = \"measured\"\nmeasured = \"mid.csv\"\n"),
    )
    .unwrap();
    p
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut v = v;
    for k in path {
        v = &v[*k];
    }
    v.as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {v}"))
}

#[test]
fn a_measured_track_grows_at_its_own_band_as_the_modelled_track() {
    let dir = tempfile::tempdir().unwrap();
    let measured = measured_track(dir.path());
    let modelled = format!("{EXAMPLES}/track-60e1-physical.toml");
    let mut c = bin();
    c.args(["growth", "--dist", "normal", "--std", "0.05", "--physical"])
        .arg(&measured);
    let m = json(&run_within(c, 120.0));
    // The default band: the measured 20-3000 Hz over the speed ratios the
    // normal's average spans, 1 -+ 8.5 std.
    let (lo, hi) = (20.0 / (1.0 - 8.5 * 0.05), 3000.0 / (1.0 + 8.5 * 0.05));
    assert!(
        (num(&m, &["model", "fmin_hz"]) / lo - 1.0).abs() < 1e-12,
        "{m}"
    );
    assert!(
        (num(&m, &["model", "fmax_hz"]) / hi - 1.0).abs() < 1e-12,
        "{m}"
    );
    let mut c = bin();
    c.args(["growth", "--dist", "normal", "--std", "0.05"])
        .args(["--fmin", &lo.to_string(), "--fmax", &hi.to_string()])
        .args(["--physical", &modelled]);
    let t = json(&run_within(c, 120.0));
    // The measured table is the modelled midspan receptance at 300
    // frequencies: the same growth to its interpolation error.
    let g = num(&m, &["growth_rate"]) / num(&t, &["growth_rate"]);
    assert!((g - 1.0).abs() < 0.01, "G_r ratio {g}");
    let f = num(&m, &["peak_frequency_hz"]) / num(&t, &["peak_frequency_hz"]);
    assert!((f - 1.0).abs() < 0.005, "peak ratio {f}");
}

#[test]
fn a_measured_track_is_optimised_and_fitted_at_its_own_band() {
    let dir = tempfile::tempdir().unwrap();
    let measured = measured_track(dir.path());
    let modelled = format!("{EXAMPLES}/track-60e1-physical.toml");
    let limits = ["--min-ratio", "0.8", "--max-ratio", "1.2"];
    let mut c = bin();
    c.arg("optimize")
        .args(limits)
        .arg("--physical")
        .arg(&measured);
    let m = json(&run_within(c, 300.0));
    let (lo, hi) = (
        num(&m, &["model", "fmin_hz"]),
        num(&m, &["model", "fmax_hz"]),
    );
    assert!(
        lo >= 20.0 / 0.8 && hi <= 3000.0 / 1.2 && lo < hi,
        "{lo}-{hi}"
    );
    let mut c = bin();
    c.arg("optimize")
        .args(limits)
        .args(["--fmin", &lo.to_string(), "--fmax", &hi.to_string()])
        .args(["--physical", &modelled]);
    let t = json(&run_within(c, 300.0));
    for key in ["growth_rate", "baseline_growth_rate"] {
        let r = num(&m, &[key]) / num(&t, &[key]);
        assert!((r - 1.0).abs() < 0.02, "{key} ratio {r}");
    }
    // The fit of D(s) over the measured band, sampled at its frequencies,
    // meets the default tolerance.
    let mut c = bin();
    c.args(["model", "--format", "toml", "--physical"])
        .arg(&measured);
    let o = run_within(c, 300.0);
    assert!(o.status.success(), "{}", stderr(&o));
    let fitted: toml::Value = toml::from_str(&String::from_utf8_lossy(&o.stdout)).unwrap();
    let band = fitted["fit_band_hz"].as_array().unwrap();
    assert_eq!(band[0].as_float(), Some(20.0));
    assert_eq!(band[1].as_float(), Some(3000.0));
    let e = fitted["fit_error"].as_float().unwrap();
    assert!(e > 0.0 && e <= 1e-3, "fit error {e}");
}

#[test]
fn the_lp_refuses_a_band_where_the_receptance_is_not_finite() {
    let mut c = bin();
    c.args(["optimize", "--min-ratio", "0.8", "--max-ratio", "1.2"])
        .args(["--fmax", "1e7"])
        .args([
            "--physical",
            &format!("{EXAMPLES}/track-60e1-physical.toml"),
        ]);
    refused(c, &["not a finite number", "Hz", "--fmin/--fmax"]);
}

#[test]
fn memory_estimates_respect_the_address_space_limit() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    // 1e8 frequencies need ~11 GB: refused under a 4 GB address space,
    // whatever memory the machine has.
    let script = format!(
        "ulimit -v 4000000 && exec {} response --model {} --fmin 1 --fmax 3000 --points 1e8",
        env!("CARGO_BIN_EXE_corrugation"),
        m.display()
    );
    let mut c = Command::new("sh");
    c.args(["-c", &script]);
    refused(c, &["would need about 11", "ulimit -v"]);
}

#[test]
fn sweeps_on_a_track_and_on_a_fitted_model_have_an_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let modelled = format!("{EXAMPLES}/track-60e1-physical.toml");
    let mut c = bin();
    c.args(["sweep", "--dist", "normal", "--std-max", "0.1"])
        .args(["--points", "10000000", "--physical", &modelled]);
    refused(c, &["10000000 points on the track", "--allow-long"]);
    let fitted = dir.path().join("fit.toml");
    let mut c = bin();
    c.args([
        "model",
        "--format",
        "toml",
        "--physical",
        &modelled,
        "--out",
    ])
    .arg(&fitted);
    assert!(run_within(c, 300.0).status.success());
    let mut c = bin();
    c.args(["sweep", "--dist", "normal", "--std-max", "0.1"])
        .args(["--points", "10000000", "--model"])
        .arg(&fitted);
    refused(c, &["10000000 points", "--allow-long"]);
    let mut c = bin();
    c.args(["model", "--format", "toml", "--physical", &modelled])
        .args(["--points", "100000000", "--max-memory", "1"]);
    refused(c, &["the fit of D(s) on 100000000 samples", "--max-memory"]);
}

/// Waits until `path` exists (or the child ends), at most 60 s.
fn wait_for(child: &mut Child, path: &Path) {
    let t0 = Instant::now();
    while !path.exists() && t0.elapsed().as_secs() < 60 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(path.exists(), "{} never appeared", path.display());
}

fn sigint(pid: u32) {
    let s = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(s.success());
}

#[test]
fn two_sigints_within_milliseconds_are_one_interrupt_and_save_the_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let ck = dir.path().join("run.ckpt");
    let out = dir.path().join("out.csv");
    let mut child = bin()
        .args(["simulate", "--model"])
        .arg(&m)
        .args(["--profile", "bump", "--length", "1.2", "--dist", "normal"])
        .args(["--std", "0.05", "--seed", "4", "--passes", "6e5"])
        .args(["--peak-band", "250,350", "--peak-every", "1000"])
        .arg("--out")
        .arg(&out)
        .arg("--checkpoint")
        .arg(&ck)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, &dir.path().join(".out.csv.lock"));
    std::thread::sleep(Duration::from_millis(400));
    assert!(!ck.exists(), "a checkpoint was saved before the interrupt");
    // As `timeout -s INT` on a process group: the signal twice, ms apart.
    sigint(child.id());
    std::thread::sleep(Duration::from_millis(3));
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(ck.exists(), "no checkpoint: {e}");
    assert!(e.contains("resume with"), "{e}");
    assert!(!e.contains("without saving"), "{e}");
    assert!(!out.exists(), "an interrupted run wrote --out");
}
