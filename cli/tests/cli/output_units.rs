//! Every key a command prints is documented, with its unit, in
//! docs/formats.md ("Outputs"): each command runs on small inputs, every key
//! of its JSON (recursively, as paths `a.b`, `a[].b`) and every column of its
//! CSV must be listed in the table of that command's section. A new key
//! without its line in the docs fails here.
//!
//! Not run: `paper` (its CSV columns are the figures' axis labels, which
//! carry their units; docs/formats.md "`paper` CSV" says so).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

const DOC: &str = include_str!("../../../docs/formats.md");
const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

/// The keys listed in the first column of the tables of section `### title`.
fn documented(title: &str) -> BTreeSet<String> {
    let heading = format!("### {title}");
    let mut lines = DOC.lines().skip_while(|l| l.trim() != heading);
    assert!(lines.next().is_some(), "docs/formats.md has no {heading:?}");
    let mut keys = BTreeSet::new();
    for line in lines.take_while(|l| !l.starts_with("## ") && !l.starts_with("### ")) {
        let Some(first) = line.strip_prefix('|').and_then(|r| r.split('|').next()) else {
            continue;
        };
        // Every `name` in the first cell.
        for (k, part) in first.split('`').enumerate() {
            if k % 2 == 1 {
                keys.insert(part.to_string());
            }
        }
    }
    assert!(!keys.is_empty(), "{heading:?} lists no keys");
    keys
}

/// Every key path of a JSON value: `a`, `a.b`, `a[].b`.
fn paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                paths(x, &p, out);
            }
        }
        Value::Array(items) => {
            for x in items {
                paths(x, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// The keys of `found` not documented in section `title`; keys under
/// `nested` prefixes are looked up in the section named with them.
fn undocumented(title: &str, found: &BTreeSet<String>, nested: &[(&str, &str)]) -> Vec<String> {
    let own = documented(title);
    found
        .iter()
        .filter(|k| {
            for (prefix, other) in nested {
                if let Some(rest) = k.strip_prefix(prefix) {
                    return !documented(other).contains(rest);
                }
            }
            !own.contains(k.as_str())
        })
        .map(|k| format!("{title}: {k}"))
        .collect()
}

fn assert_documented(title: &str, found: &BTreeSet<String>, nested: &[(&str, &str)]) {
    let missing = undocumented(title, found, nested);
    assert!(
        missing.is_empty(),
        "keys printed but not documented in docs/formats.md:\n{}",
        missing.join("\n")
    );
}

fn json_keys(text: &str) -> BTreeSet<String> {
    let v: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"));
    let mut out = BTreeSet::new();
    paths(&v, "", &mut out);
    out
}

fn csv_keys(text: &str) -> BTreeSet<String> {
    let header = text.lines().next().expect("a header line");
    header.split(',').map(|s| s.trim().to_string()).collect()
}

/// Runs the command in `dir`; its stdout, or a panic with its stderr.
fn run(dir: &Path, args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A folder with `m.toml` (the table1 model), `acc.toml` (the same with
/// F = 1000), `s.txt` (speed ratios), `log.csv` (a speed log).
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let m = corrugation::physical::table1_model();
    std::fs::write(dir.path().join("m.toml"), m.to_toml_string()).unwrap();
    let acc = m.accelerated(1000.0).unwrap();
    std::fs::write(dir.path().join("acc.toml"), acc.to_toml_string()).unwrap();
    std::fs::write(dir.path().join("s.txt"), "1.0\n1.05\n0.97\n").unwrap();
    std::fs::write(
        dir.path().join("log.csv"),
        "pass,speed_kmh\n1,80\n2,76\n3,84\n4,79\n5,81\n",
    )
    .unwrap();
    dir
}

#[test]
fn model_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    for args in [
        &["model", "--preset", "table1", "--format", "json"][..],
        &["model", "--model", "m.toml", "--format", "json"],
        &[
            "model",
            "--physical",
            &format!("{EXAMPLES}/table1-physical.toml"),
            "--format",
            "json",
        ],
        &[
            "model",
            "--physical",
            &format!("{EXAMPLES}/track-60e1-physical.toml"),
            "--format",
            "json",
        ],
    ] {
        assert_documented("`model` JSON", &json_keys(&run(d, args)), &[]);
    }
}

#[test]
fn response_growth_and_sweep_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let resp = ["response", "--model", "m.toml", "--speed-ratio", "1"];
    let grid = ["--fmin", "100", "--fmax", "600", "--points", "5"];
    let r = |fmt: &str| run(d, &[&resp[..], &grid, &["--format", fmt]].concat());
    assert_documented("`response` JSON", &json_keys(&r("json")), &[]);
    assert_documented("`response` CSV", &csv_keys(&r("csv")), &[]);
    for extra in [
        &["--model", "m.toml", "--dist", "normal", "--std", "0.05"][..],
        &["--model", "acc.toml", "--dist", "uniform", "--std", "0.05"],
        &[
            "--model",
            "m.toml",
            "--dist",
            "truncated-normal",
            "--std",
            "0.05",
            "--lower",
            "0.9",
            "--upper",
            "1.1",
        ],
        &[
            "--model",
            "m.toml",
            "--dist",
            "empirical",
            "--speeds-log",
            "log.csv",
        ],
    ] {
        let json = run(d, &[&["growth"][..], extra, &["--format", "json"]].concat());
        assert_documented("`growth` JSON", &json_keys(&json), &[]);
        let csv = run(d, &[&["growth"][..], extra, &["--format", "csv"]].concat());
        assert_documented("`growth` CSV", &csv_keys(&csv), &[]);
    }
    let sweep = [
        "sweep",
        "--model",
        "m.toml",
        "--dist",
        "uniform",
        "--std-max",
        "0.1",
        "--points",
        "3",
    ];
    let s = |fmt: &str| run(d, &[&sweep[..], &["--format", fmt]].concat());
    assert_documented("`sweep` JSON", &json_keys(&s("json")), &[]);
    assert_documented("`sweep` CSV", &csv_keys(&s("csv")), &[]);
}

#[test]
fn simulate_and_analytic_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let base = [
        "simulate",
        "--model",
        "m.toml",
        "--profile",
        "bump",
        "--length",
        "0.5",
        "--dist",
        "normal",
        "--std",
        "0.05",
        "--seed",
        "1",
    ];
    run(
        d,
        &[
            &base[..],
            &[
                "--passes",
                "2000",
                "--acceleration",
                "1000",
                "--peak-band",
                "250,350",
                "--out",
                "p.csv",
                "--spectrum",
                "sp.csv",
                "--snapshots",
                "1",
                "--summary",
                "a.json",
            ],
        ]
        .concat(),
    );
    run(
        d,
        &[
            &base[..],
            &["--passes", "2", "--out", "q.csv", "--summary", "b.json"],
        ]
        .concat(),
    );
    for f in ["a.json", "b.json"] {
        assert_documented("`simulate --summary` JSON", &json_keys(&read(d, f)), &[]);
    }
    for f in ["p.csv", "sp.csv", "p.peak.csv", "p.pass1.csv", "q.csv"] {
        assert_documented("`simulate` CSV", &csv_keys(&read(d, f)), &[]);
    }
    let an = ["analytic", "--model", "m.toml", "--speeds-file", "s.txt"];
    for profile in ["step", "impulse"] {
        let args = [&an[..], &["--profile", profile, "--x", "0.01,0.05"]].concat();
        let json = run(d, &[&args[..], &["--format", "json"]].concat());
        assert_documented("`analytic` JSON", &json_keys(&json), &[]);
        let csv = run(d, &[&args[..], &["--format", "csv"]].concat());
        assert_documented("`analytic` CSV", &csv_keys(&csv), &[]);
    }
}

#[test]
fn optimize_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let json = run(
        d,
        &[
            "optimize",
            "--model",
            "m.toml",
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
            "--max-std",
            "0.08",
            "--speed-precision",
            "0.01",
            "--format",
            "json",
        ],
    );
    assert_documented("`optimize` JSON", &json_keys(&json), &[]);
}

#[test]
fn site_keys_are_documented() {
    // The example site with its depth limit (site.json of --out-dir) and
    // with the example limit spectrum (the same JSON on stdout).
    let depth = read(&crate::shared::example_site().dir, "site.json");
    let spectrum = &crate::shared::example_site_with_limit_spectrum().output;
    let spectrum = String::from_utf8(spectrum.stdout.clone()).unwrap();
    for json in [depth, spectrum] {
        assert_documented(
            "`site` JSON",
            &json_keys(&json),
            &[("optimal.policy.", "`optimize` JSON")],
        );
    }
}

/// The check itself: an undocumented key is found, nested sections are
/// followed.
#[test]
fn the_check_finds_undocumented_keys() {
    let found = json_keys(r#"{"growth_rate": 1, "comparisons": [{"name": "x", "bogus": 2}]}"#);
    assert_eq!(
        undocumented("`optimize` JSON", &found, &[]),
        vec!["`optimize` JSON: comparisons[].bogus".to_string()]
    );
    let site = json_keys(r#"{"optimal": {"policy": {"atoms": 3, "nope": 1}}}"#);
    assert_eq!(
        undocumented(
            "`site` JSON",
            &site,
            &[("optimal.policy.", "`optimize` JSON")]
        ),
        vec!["`site` JSON: optimal.policy.nope".to_string()]
    );
}

#[test]
fn growth_and_sweep_on_a_track_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    for cmd in [
        &["growth", "--dist", "normal", "--std", "0.05"][..],
        &[
            "sweep",
            "--dist",
            "normal",
            "--std-max",
            "0.05",
            "--points",
            "2",
        ][..],
    ] {
        let base = if cmd[0] == "growth" {
            "`growth` JSON"
        } else {
            "`sweep` JSON"
        };
        for filter in ["hertz", "none"] {
            let args = [
                cmd,
                &["--physical", &physical, "--contact-filter", filter],
                &["--format", "json"],
            ]
            .concat();
            assert_documented_on_a_track(base, &json_keys(&run(d, &args)));
        }
    }
}

/// The keys of a track's `growth` or `sweep` document (one schema with the
/// modal one): each documented in the modal section `base` or in the track
/// section, which adds the track's keys and `model.*`.
fn assert_documented_on_a_track(base: &str, found: &BTreeSet<String>) {
    let track = "`growth --physical` with a track JSON";
    let (mut own, mut rest) = (BTreeSet::new(), BTreeSet::new());
    for k in found {
        if documented(base).contains(k.as_str()) {
            continue;
        }
        if k.starts_with("model.") || documented(track).contains(k.as_str()) {
            own.insert(k.clone());
        } else {
            rest.insert(k.clone());
        }
    }
    assert_documented(track, &own, &[]);
    assert_documented(base, &rest, &[]);
}

/// The keys of `found` under `model.` checked against the track growth
/// section (full paths), the others against `title`.
fn assert_documented_with_track_model(title: &str, found: &BTreeSet<String>) {
    let (model, own): (BTreeSet<String>, BTreeSet<String>) =
        found.iter().cloned().partition(|k| k.starts_with("model."));
    assert_documented(title, &own, &[]);
    assert_documented("`growth --physical` with a track JSON", &model, &[]);
}

#[test]
fn response_optimize_and_empirical_growth_on_a_track_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    let response = run(
        d,
        &[
            "response",
            "--physical",
            &physical,
            "--fmin",
            "100",
            "--fmax",
            "1500",
            "--points",
            "5",
        ],
    );
    let keys = json_keys(&response);
    assert!(keys.contains("model.track.support"), "{keys:?}");
    assert_documented_with_track_model("`response` JSON", &keys);
    let optimize = run(
        d,
        &[
            "optimize",
            "--physical",
            &physical,
            "--min-ratio",
            "0.9",
            "--max-ratio",
            "1.1",
        ],
    );
    let keys = json_keys(&optimize);
    assert!(keys.contains("comparisons[].policy_advantage"), "{keys:?}");
    assert_documented_with_track_model("`optimize --physical` with a track JSON", &keys);
    std::fs::write(
        d.join("speeds.csv"),
        "speed_kmh\n76\n80\n82\n78\n84\n79\n81\n",
    )
    .unwrap();
    let growth = run(
        d,
        &[
            "growth",
            "--physical",
            &physical,
            "--dist",
            "empirical",
            "--speeds-log",
            "speeds.csv",
        ],
    );
    let keys = json_keys(&growth);
    assert!(keys.contains("speeds_count") && keys.contains("model_mean_speed"));
    assert_documented_on_a_track("`growth` JSON", &keys);
}

/// `growth`, `sweep` and `response` with `--train`: every key documented
/// (the train's under `model.train`).
#[test]
fn train_keys_are_documented() {
    let dir = setup();
    let d = dir.path();
    let physical = format!("{EXAMPLES}/track-60e1-physical.toml");
    let train = format!("{EXAMPLES}/train-bogie.toml");
    let source = ["--physical", &physical, "--train", &train];
    let band = ["--fmin", "250", "--fmax", "400"];
    let growth = [
        &["growth", "--dist", "normal", "--std", "0.02"][..],
        &source,
        &band,
    ]
    .concat();
    assert_documented_on_a_track("`growth` JSON", &json_keys(&run(d, &growth)));
    let sweep = [
        &[
            "sweep",
            "--dist",
            "uniform",
            "--std-max",
            "0.02",
            "--points",
            "2",
        ][..],
        &source,
        &band,
    ]
    .concat();
    assert_documented_on_a_track("`sweep` JSON", &json_keys(&run(d, &sweep)));
    let response = [&["response", "--points", "5"][..], &source, &band].concat();
    assert_documented_with_track_model("`response` JSON", &json_keys(&run(d, &response)));
}
