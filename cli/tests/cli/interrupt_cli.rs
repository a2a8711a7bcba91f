//! Ctrl-C on a command that keeps nothing worth saving (its outputs are
//! written only when it completes) stops it at once with exit status 130,
//! writes nothing and leaves no lock; and an output into a folder that does
//! not exist yet is locked all the same. (`simulate` and `paper`, which
//! save and resume, are tested in `simulate_cli.rs` and `paper_quick.rs`.)

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

/// The Table 1 model file and 8,000 distinct speed ratios evenly spread over
/// 0.6-1.4: an analytic solution that takes several seconds to build.
fn inputs(dir: &Path) -> (PathBuf, PathBuf) {
    let model = dir.join("m.toml");
    let o = bin()
        .args(["model", "--preset", "table1", "--format", "toml"])
        .output()
        .unwrap();
    assert!(o.status.success());
    std::fs::write(&model, &o.stdout).unwrap();
    let speeds = dir.join("speeds.txt");
    let n = 8000;
    let text: String = (0..n)
        .map(|i| format!("{:.9}\n", 0.6 + 0.8 * i as f64 / (n - 1) as f64))
        .collect();
    std::fs::write(&speeds, text).unwrap();
    (model, speeds)
}

fn analytic(model: &Path, speeds: &Path, out: &Path) -> Command {
    let mut c = bin();
    c.args(["analytic", "--model"])
        .arg(model)
        .args(["--profile", "step", "--x", "0.1", "--speeds-file"])
        .arg(speeds)
        .arg("--out")
        .arg(out);
    c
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

fn interrupt(child: Child) -> (Option<i32>, String, f64) {
    let sent = Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        sent.elapsed().as_secs_f64(),
    )
}

#[test]
fn ctrl_c_stops_a_command_without_checkpoints_at_once_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (model, speeds) = inputs(dir.path());
    let out = dir.path().join("a.json");
    let mut child = analytic(&model, &speeds, &out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lock = dir.path().join(".a.json.lock");
    wait_for(&mut child, &lock);
    std::thread::sleep(Duration::from_millis(300));
    let (code, e, took) = interrupt(child);
    assert_eq!(code, Some(130), "{e}");
    assert!(took < 3.0, "took {took} s to stop: {e}");
    assert!(e.contains("nothing was written"), "{e}");
    assert!(!out.exists(), "an interrupted run wrote its output");
    assert!(!lock.exists(), "the lock is left");
}

#[test]
fn an_output_into_a_new_folder_is_locked_against_a_second_run() {
    let dir = tempfile::tempdir().unwrap();
    let (model, speeds) = inputs(dir.path());
    let out = dir.path().join("new").join("sub").join("a.json");
    let mut child = analytic(&model, &speeds, &out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lock = dir.path().join(".new%sub%a.json.lock");
    wait_for(&mut child, &lock);
    let o = analytic(&model, &speeds, &out).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("a.json") && e.contains(&format!("process {}", child.id())),
        "{e}"
    );
    let (code, e, _) = interrupt(child);
    assert_eq!(code, Some(130), "{e}");
    assert!(!lock.exists(), "the lock is left");
    assert!(!dir.path().join("new").exists(), "the run left a folder");
}
