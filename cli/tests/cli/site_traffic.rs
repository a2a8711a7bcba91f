//! `corrugation site` with a traffic of several train types (`[[traffic]]`,
//! issue 22 section 3): the example runs, its JSON has the traffic and its
//! per-day growth, consistent with the site's own keys, and the report its
//! traffic table.

use std::process::Command;

const EX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

/// examples/site/traffic.toml: exit 0; `traffic` with both types (their
/// passes, shares summing to 1), `traffic_growth` per day = N x per mix
/// pass = N ln(1 + observed.growth_rate), N the site's passes_per_day; the
/// forecast and the EN 13231-3 bands present; every band's linear limit
/// named by the type that sets it; report.md's traffic table.
#[test]
fn traffic_example_runs() {
    let dir = tempfile::tempdir().unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args([
            "site",
            "--site",
            &format!("{EX}/site/traffic.toml"),
            "--out-dir",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("site.json")).unwrap();
    let site: serde_json::Value = serde_json::from_str(&text).unwrap();
    let g = |v: &serde_json::Value| v.as_f64().unwrap();
    let types = site["traffic"].as_array().unwrap();
    assert_eq!(types.len(), 2);
    assert_eq!(types[0]["name"], "bogie");
    assert_eq!(types[1]["name"], "single-wheel trolley");
    assert_eq!(
        (types[0]["wheels"].clone(), types[1]["wheels"].clone()),
        (2.into(), 1.into())
    );
    assert_eq!(g(&site["passes_per_day"]), 200.0);
    let share: f64 = types.iter().map(|t| g(&t["share_of_peak_growth"])).sum();
    assert!((share - 1.0).abs() < 1e-12, "{share}");
    for key in [
        "passes_per_day",
        "share_of_passes",
        "mean_speed_kmh",
        "growth_rate",
        "peak_wavelength_m",
        "log_growth_per_day_at_peak",
    ] {
        assert!(types[0][key].is_number(), "{key}");
    }
    let tg = &site["traffic_growth"];
    let per_day = g(&tg["log_growth_per_day"]);
    assert!((per_day - 200.0 * g(&tg["log_growth_per_mix_pass"])).abs() <= 1e-12 * per_day);
    let from_site = 200.0 * g(&site["observed"]["growth_rate"]).ln_1p();
    assert!(
        (per_day / from_site - 1.0).abs() < 1e-9,
        "{per_day} vs {from_site}"
    );
    let parts: f64 = types
        .iter()
        .map(|t| g(&t["log_growth_per_day_at_peak"]))
        .sum();
    assert!((parts / per_day - 1.0).abs() < 1e-9, "{parts} vs {per_day}");
    assert!(
        site["forecast"]["bands"]
            .as_array()
            .unwrap()
            .iter()
            .all(|b| {
                b["linear_limit_traffic"].is_string()
                    && b["optimal_linear_limit_traffic"].is_string()
            })
    );
    assert_eq!(site["en13231_bands"].as_array().unwrap().len(), 4);
    assert!(site.get("wheels").is_none());
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("## Traffic"), "{md}");
    assert!(md.contains("| single-wheel trolley |"), "{md}");
}
