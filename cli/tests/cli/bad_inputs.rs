//! The bad-input catalogue (issue 15): every case in `tests/bad_inputs/*.toml`
//! runs the command line and checks the exit code, a fragment of the message,
//! and that no output file exists afterwards.
//!
//! A case file holds `[[case]]` tables:
//!
//! ```toml
//! [[case]]
//! name = "simulate: --out and --checkpoint on one file"
//! args = ["simulate", "--model", "{model}", "--out", "{dir}/o.csv", "--checkpoint", "{dir}/o.csv"]
//! exit = 2                         # default 2
//! stderr = "the same file"         # a fragment of stderr (case-sensitive)
//! absent = ["{dir}/o.csv"]         # paths that must not exist afterwards
//! files = { "p.csv" = "x,z\n0,0\n" }   # files written into {dir} first
//! ```
//!
//! Placeholders: `{dir}` a fresh temporary folder of the case, `{model}` the
//! table1 preset as a modal-model TOML in it, `{examples}` the repository's
//! examples folder. Every case runs with a timeout (`timeout_s`, default 60 s):
//! a case that runs away fails instead of hanging the suite.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    case: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    args: Vec<String>,
    #[serde(default = "two")]
    exit: i32,
    #[serde(default)]
    stderr: Option<String>,
    #[serde(default)]
    stdout: Option<String>,
    #[serde(default)]
    absent: Vec<String>,
    #[serde(default)]
    files: BTreeMap<String, String>,
    #[serde(default = "sixty")]
    timeout_s: u64,
}

fn two() -> i32 {
    2
}

fn sixty() -> u64 {
    60
}

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
const CASES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/bad_inputs");

fn expand(s: &str, dir: &Path) -> String {
    s.replace("{dir}", &dir.display().to_string())
        .replace("{model}", &dir.join("model.toml").display().to_string())
        .replace("{examples}", EXAMPLES)
}

/// Runs one case; `Err` says what went wrong.
fn run_case(case: &Case) -> Result<(), String> {
    let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
    let dir = tmp.path();
    std::fs::write(
        dir.join("model.toml"),
        corrugation::physical::table1_model().to_toml_string(),
    )
    .map_err(|e| e.to_string())?;
    for (name, text) in &case.files {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
        }
        std::fs::write(&p, expand(text, dir)).map_err(|e| e.to_string())?;
    }
    let args: Vec<String> = case.args.iter().map(|a| expand(a, dir)).collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(&args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if start.elapsed() > Duration::from_secs(case.timeout_s) {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("ran past its {} s timeout", case.timeout_s));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut problems = Vec::new();
    if status.code() != Some(case.exit) {
        problems.push(format!("exit {:?}, expected {}", status.code(), case.exit));
    }
    if let Some(f) = &case.stderr
        && !stderr.contains(&expand(f, dir))
    {
        problems.push(format!("stderr lacks {f:?}"));
    }
    if let Some(f) = &case.stdout
        && !stdout.contains(&expand(f, dir))
    {
        problems.push(format!("stdout lacks {f:?}"));
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        problems.push("panicked".into());
    }
    for a in &case.absent {
        let p = expand(a, dir);
        if Path::new(&p).exists() {
            problems.push(format!("{p} exists afterwards"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{}\n    args: {args:?}\n    stderr: {}",
            problems.join("; "),
            stderr.trim()
        ))
    }
}

fn load_cases() -> Vec<(String, Case)> {
    let mut files: Vec<_> = std::fs::read_dir(CASES)
        .expect("tests/bad_inputs exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut cases = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let parsed: CaseFile =
            toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
        cases.extend(parsed.case.into_iter().map(|c| (stem.clone(), c)));
    }
    cases
}

#[test]
fn every_bad_input_is_refused_cleanly() {
    let cases = load_cases();
    let mut names = std::collections::BTreeSet::new();
    for (file, c) in &cases {
        assert!(
            names.insert((file.clone(), c.name.clone())),
            "duplicate case {:?}",
            c.name
        );
    }
    // Two at a time: the machine has two cores.
    let failures: Vec<String> = std::thread::scope(|s| {
        let chunks: Vec<_> = cases.chunks(cases.len().div_ceil(2).max(1)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .filter_map(|(file, c)| {
                            run_case(c)
                                .err()
                                .map(|e| format!("{file}: {}: {e}", c.name))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    eprintln!(
        "bad-input catalogue: {} cases, {} failed",
        cases.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
