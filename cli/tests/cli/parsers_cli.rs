//! Random bytes in every input file of the command line never make a command
//! panic: each file flag (the four data formats, the modal-model, physical
//! and site TOML files) is fed random contents, invalid UTF-8 included, and
//! must be refused with exit 2 and a message naming the file. The library's
//! parsers get the same treatment, many more cases, in tests/formats.rs.

use std::path::Path;
use std::process::Command;

use proptest::prelude::*;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

/// Each command with the file under test as `{f}`.
fn commands(model: &str) -> Vec<Vec<String>> {
    let site = format!("{EXAMPLES}/site");
    let log = format!("{site}/speeds.csv");
    let profile = format!("{site}/profile.csv");
    let base = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        base(&["model", "--model", "{f}", "--format", "json"]),
        base(&["model", "--physical", "{f}", "--format", "json"]),
        base(&["site", "--site", "{f}"]),
        base(&[
            "analytic",
            "--model",
            model,
            "--profile",
            "step",
            "--speeds-file",
            "{f}",
            "--x",
            "0.01",
        ]),
        base(&[
            "simulate",
            "--model",
            model,
            "--profile-csv",
            "{f}",
            "--speed-ratio",
            "1",
            "--passes",
            "2",
            "--out",
            "{dir}/o.csv",
        ]),
        base(&[
            "simulate",
            "--model",
            model,
            "--profile",
            "roughness",
            "--roughness-spectrum",
            "{f}",
            "--length",
            "0.5",
            "--speed-ratio",
            "1",
            "--passes",
            "2",
            "--out",
            "{dir}/o.csv",
        ]),
        base(&[
            "growth",
            "--model",
            model,
            "--dist",
            "empirical",
            "--speeds-log",
            "{f}",
            "--speed-unit",
            "kmh",
        ]),
        base(&[
            "site",
            "--model",
            model,
            "--passes-per-day",
            "10",
            "--speeds-log",
            &log,
            "--roughness",
            "{f}",
        ]),
        base(&[
            "site",
            "--model",
            model,
            "--passes-per-day",
            "10",
            "--speeds-log",
            &log,
            "--roughness",
            &profile,
            "--limit-spectrum",
            "{f}",
        ]),
    ]
}

fn run_all(dir: &Path, bytes: &[u8]) -> Result<(), TestCaseError> {
    let f = dir.join("input.dat");
    std::fs::write(&f, bytes).unwrap();
    let model = dir.join("model.toml");
    for args in commands(&model.display().to_string()) {
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                a.replace("{f}", &f.display().to_string())
                    .replace("{dir}", &dir.display().to_string())
            })
            .collect();
        let o = Command::new(env!("CARGO_BIN_EXE_corrugation"))
            .args(&args)
            .current_dir(dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        prop_assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        prop_assert_eq!(o.status.code(), Some(2), "{:?}: {}", args, stderr);
        prop_assert!(stderr.contains("input.dat"), "{:?}: {}", args, stderr);
        prop_assert!(!dir.join("o.csv").exists());
    }
    Ok(())
}

/// Bytes a file may hold: random, or text-like with numbers, separators and
/// line ends, or a valid header followed by random bytes.
fn contents() -> impl Strategy<Value = Vec<u8>> {
    let text = proptest::collection::vec(
        prop_oneof![
            Just(b"1e400".to_vec()),
            Just(b"nan".to_vec()),
            Just(b",".to_vec()),
            Just(b"\n".to_vec()),
            Just(b"=".to_vec()),
            Just(b"[[mode]]\n".to_vec()),
            Just(b"\xef\xbb\xbf".to_vec()),
            Just(b"\xff\xfe".to_vec()),
            any::<f64>().prop_map(|v| v.to_string().into_bytes()),
        ],
        0..40,
    )
    .prop_map(|t| t.concat());
    let header = (
        prop_oneof![
            Just(&b"x,z\n"[..]),
            Just(&b"speed_kmh\n"[..]),
            Just(&b"wavelength_mm,level_db\n"[..]),
            Just(&b"mean_speed = 22.22\n"[..]),
        ],
        proptest::collection::vec(any::<u8>(), 0..200),
    )
        .prop_map(|(h, b)| [h, &b[..]].concat());
    prop_oneof![proptest::collection::vec(any::<u8>(), 0..300), text, header]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    #[test]
    fn random_file_contents_are_refused_cleanly(bytes in contents()) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("model.toml"),
            corrugation::physical::table1_model().to_toml_string(),
        )
        .unwrap();
        run_all(dir.path(), &bytes)?;
    }
}
