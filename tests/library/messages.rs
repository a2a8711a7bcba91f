//! Issue 24, sections 4 and 6: the README tour writes nothing into the
//! repository, and its input paths name files that exist.
//!
//! The tour's shell block is read as a shell would for what matters here:
//! continuation lines joined, `cd DIR` moving the working folder,
//! `NAME=value` defining a variable that later `$NAME` expands to, and the
//! paths after the output flags and after `>` resolved against the working
//! folder of their line.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

/// Flags whose value is a file or folder the command writes.
const OUTPUT_FLAGS: [&str; 8] = [
    "--out",
    "--plot",
    "--summary",
    "--spectrum",
    "--out-dir",
    "--force-out",
    "--checkpoint",
    ">",
];

/// Flags whose value is an input file.
const INPUT_FLAGS: [&str; 5] = [
    "--physical",
    "--track",
    "--site",
    "--model",
    "--speeds-file",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shell block under "## A short tour", one command a line
/// (continuations joined, comments dropped).
fn tour_lines(readme: &str) -> Vec<String> {
    let section = readme
        .split("## A short tour")
        .nth(1)
        .expect("README has a tour");
    let block = section
        .split("```sh")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("the tour has a sh block");
    let joined = block.replace("\\\n", " ");
    joined
        .lines()
        .map(|l| l.split(" #").next().unwrap_or("").trim().to_string())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect()
}

/// `path` with `.` and `..` taken out (no file system access).
fn normal(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// What the tour reads and writes: (outputs, inputs), each resolved to an
/// absolute path, with the line it comes from.
type Paths = Vec<(PathBuf, String)>;

fn tour_paths(readme: &str) -> (Paths, Paths) {
    let mut cwd = root();
    let mut vars: BTreeMap<String, String> = BTreeMap::new();
    let (mut outputs, mut inputs) = (Vec::new(), Vec::new());
    for line in tour_lines(readme) {
        let mut line = line.clone();
        for (k, v) in &vars {
            line = line.replace(&format!("${k}"), v);
        }
        for part in line.split("&&").map(str::trim) {
            let words: Vec<&str> = part.split_whitespace().collect();
            match words.as_slice() {
                ["cd", dir] => cwd = normal(&cwd.join(dir)),
                [one] if one.contains('=') && !one.starts_with('-') => {
                    let (k, v) = one.split_once('=').unwrap();
                    vars.insert(k.to_string(), v.to_string());
                }
                _ => {
                    for w in words.windows(2) {
                        let at = normal(&cwd.join(w[1]));
                        if OUTPUT_FLAGS.contains(&w[0]) {
                            outputs.push((at, part.to_string()));
                        } else if INPUT_FLAGS.contains(&w[0]) {
                            inputs.push((at, part.to_string()));
                        }
                    }
                }
            }
        }
    }
    (outputs, inputs)
}

#[test]
fn the_readme_tour_writes_only_into_its_scratch_folder() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let (outputs, _) = tour_paths(&readme);
    assert!(outputs.len() >= 10, "too few outputs found: {outputs:?}");
    let scratch = root().join("tour");
    for (path, line) in &outputs {
        assert!(
            path.starts_with(&scratch),
            "the tour writes {} outside tour/: {line}",
            path.display()
        );
    }
    for kept in ["docs", "assets", "examples", "src", "tests"] {
        assert!(
            outputs
                .iter()
                .all(|(p, _)| !p.starts_with(root().join(kept))),
            "the tour writes into {kept}/"
        );
    }
    assert!(
        std::fs::read_to_string(root().join(".gitignore"))
            .unwrap()
            .lines()
            .any(|l| l.trim() == "/tour"),
        "tour/ is not ignored by git"
    );
}

#[test]
fn the_readme_tour_reads_files_that_exist() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let (outputs, inputs) = tour_paths(&readme);
    assert!(inputs.len() >= 8, "too few inputs found: {inputs:?}");
    for (path, line) in &inputs {
        // A file the tour itself writes first (table1.toml, speeds.txt).
        let made = outputs.iter().any(|(o, _)| o == path);
        assert!(
            made || path.is_file(),
            "the tour reads {}, which is neither in the repository nor written before: {line}",
            path.display()
        );
    }
}

#[test]
fn a_tour_that_writes_into_docs_is_caught() {
    let readme = "## A short tour\n\n```sh\nB=target/release/corrugation\n\
                  $B receptance --track examples/t.toml --out r.csv \\\n   --plot docs/img/r.png\n```\n";
    let (outputs, _) = tour_paths(readme);
    assert_eq!(outputs.len(), 2);
    assert!(outputs[1].0.starts_with(root().join("docs")), "{outputs:?}");
    let moved = readme.replace("B=target", "mkdir -p tour && cd tour\nB=../target");
    let (outputs, _) = tour_paths(&moved);
    assert!(
        outputs
            .iter()
            .all(|(p, _)| p.starts_with(root().join("tour")))
    );
}
