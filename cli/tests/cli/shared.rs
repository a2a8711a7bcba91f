//! Runs of the program that several modules check, each made once per run
//! of this harness (the example site takes about 6 s of CPU; four modules
//! read the same outputs). The outputs live under the harness's
//! `CARGO_TARGET_TMPDIR`, one directory per process, and are only read.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The shipped example site file (examples/site/site.toml).
pub const SITE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/site/site.toml");

/// A finished run: its output directory (if any) and what it printed.
pub struct Run {
    /// The `--out-dir` given, if any.
    pub dir: PathBuf,
    /// Exit status, stdout and stderr.
    pub output: Output,
}

/// A fresh directory for the run `tag` of this process; those of earlier
/// runs of the harness (their process gone) are removed first.
fn run_dir(tag: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
    for e in std::fs::read_dir(root).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix("cli-shared-")
            .and_then(|p| p.parse::<u32>().ok());
        if pid
            .is_some_and(|p| p != std::process::id() && !Path::new(&format!("/proc/{p}")).exists())
        {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
    let d = root
        .join(format!("cli-shared-{}", std::process::id()))
        .join(tag);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `corrugation ARGS` once, asserting success.
fn run_once(args: &[&str], dir: PathBuf) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    Run { dir, output }
}

/// The README's site command: `site --site examples/site/site.toml
/// --out-dir DIR` (site.json, report.md, site.png in `dir`; the summary on
/// stdout).
pub fn example_site() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = run_dir("example-site");
        let d = dir.to_str().unwrap().to_string();
        run_once(&["site", "--site", SITE, "--out-dir", &d], dir)
    })
}

/// The example site with the example limit spectrum by flag:
/// `site --site examples/site/site.toml --limit-spectrum
/// examples/site/limit.csv` (the JSON on stdout).
pub fn example_site_with_limit_spectrum() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let limit = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/site/limit.csv");
        run_once(
            &["site", "--site", SITE, "--limit-spectrum", limit],
            run_dir("example-site-spectrum"),
        )
    })
}

/// The README's paper command on the quick grids, default seed: `paper
/// --quick --out DIR` (every figure's CSV, PNG and SVG and the report in
/// `dir`).
pub fn quick_paper() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = run_dir("quick-paper");
        let d = dir.join("paper");
        let out = d.to_str().unwrap().to_string();
        run_once(&["paper", "--quick", "--out", &out], d)
    })
}
