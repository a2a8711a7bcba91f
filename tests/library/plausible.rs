//! The plausible ranges of issue 24, section 2 (src/plausible.rs): the table
//! walked row by row, the two paths of a physical file under one rule, the
//! example files inside every range, and the slips of the tester's cases
//! named.

use corrugation::fit::{FitOptions, vector_fit};
use corrugation::formats::{parse_receptance, parse_speed_ratios, parse_speed_ratios_with};
use corrugation::physical::track::{derive_track, derive_track_with};
use corrugation::physical::{PhysicalParameters, derive, derive_with};
use corrugation::plausible::{Plausibility, RANGES, shown};
use corrugation::track::measured::MeasuredReceptance;
use corrugation::track::spec::TrackSpec;
use num_complex::Complex64;
use proptest::prelude::*;

const LUMPED: &str = include_str!("../../examples/table1-physical.toml");
const TRACK: &str = include_str!("../../examples/track-60e1-physical.toml");
const MEASURED_CSV: &str = include_str!("../../examples/track-measured-midspan.csv");

/// Every row: its typical value inside, its ends inside, the slip value
/// (typical times the factor) outside and refused with the slip's hint; a
/// row without a slip refuses 1e3 times its top as far from any value.
#[test]
fn every_row_passes_its_typical_value_and_names_its_slip() {
    assert!(RANGES.len() >= 20);
    for r in &RANGES {
        let mut p = Plausibility::strict();
        assert!(r.low < r.high, "{}", r.quantity);
        for v in [r.low, r.typical, r.high] {
            assert!(
                p.check(r, r.quantity, v).is_ok(),
                "{}: {v} refused",
                r.quantity
            );
        }
        assert!(p.check(r, r.quantity, f64::NAN).is_err(), "{}", r.quantity);
        let (value, needle) = match r.slip {
            Some(s) => (r.typical * s.factor, s.hint.to_string()),
            None => (r.high * 1e3, format!("far from any {}", r.quantity)),
        };
        assert!(
            !r.contains(value),
            "{}: slip value {value} inside",
            r.quantity
        );
        let e = p.check(r, "field", value).unwrap_err().to_string();
        assert!(e.starts_with(&format!("field = {}: ", shown(value))), "{e}");
        assert!(e.contains(&needle), "{}: {e}", r.quantity);
        assert!(e.contains(&format!("{:e} to {:e}", r.low, r.high)), "{e}");
        assert!(e.contains("--allow-implausible"), "{e}");
        // Allowing: kept, one warning naming the value and the slip.
        let mut allow = Plausibility::allowing();
        assert!(allow.check(r, "field", value).is_ok());
        assert_eq!(allow.warnings().len(), 1);
        assert!(allow.warnings()[0].contains(&needle));
        assert!(p.warnings().is_empty());
    }
    let mut names: Vec<&str> = RANGES.iter().map(|r| r.quantity).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), RANGES.len(), "one row per quantity");
}

/// The keys of a physical file shared by the lumped and the track path,
/// with a slip value each (the tester's and the table's).
const SHARED_SLIPS: &[(&str, &str, &str)] = &[
    ("youngs_modulus", "2.1e11", "210.0"),
    ("rail_density", "7700.0", "7.7"),
    ("wheel_load", "66000.0", "66.0"),
    ("wheel_mass", "350.0", "0.35"),
    ("wheel_radius", "0.46", "4.6"),
    ("rail_crown_radius", "0.3", "300.0"),
    ("friction_coefficient", "0.4", "4.0"),
    ("mean_speed", "22.22", "150.0"),
    ("wear_coefficient", "1.0e-9", "1.0e-3"),
];

fn with_value(text: &str, key: &str, from: &str, to: &str) -> String {
    let old = format!("{key} = {from}");
    assert!(text.contains(&old), "{old}");
    text.replacen(&old, &format!("{key} = {to}"), 1)
}

/// One rule for both paths: the lumped file (`model --physical`) and the
/// track file (`growth --physical`) with the same slip are refused with
/// the same message; both pass with the value allowed (or fail past the
/// plausibility check, not at it).
#[test]
fn the_track_path_and_the_lumped_path_refuse_the_same_file() {
    for &(key, from, to) in SHARED_SLIPS {
        let lumped = with_value(LUMPED, key, from, to);
        let track = with_value(TRACK, key, from, to);
        let a = PhysicalParameters::from_toml_str(&lumped)
            .and_then(|p| derive(&p).map(|_| ()))
            .unwrap_err()
            .to_string();
        let b = derive_track(&track, None, None).unwrap_err().to_string();
        assert_eq!(a, b, "{key}");
        assert!(a.starts_with(&format!("{key} = ")), "{a}");
        assert!(a.contains("plausible range"), "{a}");
        // Allowed, the same warning on both paths.
        let mut pa = Plausibility::allowing();
        let mut pb = Plausibility::allowing();
        let _ = PhysicalParameters::from_toml_str_with(&lumped, &mut pa);
        let _ = derive_track_with(&track, None, None, &mut pb);
        assert_eq!(pa.warnings(), pb.warnings(), "{key}");
        assert_eq!(pa.warnings().len(), 1, "{key}: {:?}", pa.warnings());
    }
    // The tester's case: E in GPa gave a 6.2 m contact patch on the track
    // path; allowed, it still does (1e9^(1/3) = 1000 times 6.2 mm), so the
    // refusal is what protects the user.
    let track = with_value(TRACK, "youngs_modulus", "2.1e11", "210");
    let mut allow = Plausibility::allowing();
    let d = derive_track_with(&track, None, None, &mut allow).unwrap();
    assert!((d.contact.semi_axis_rolling / 6.2354 - 1.0).abs() < 1e-4);
    assert!(
        derive_track(&track, None, None)
            .unwrap_err()
            .to_string()
            .contains("GPa typed for Pa?")
    );
}

/// The examples, the shared data and the paper's Table 1 are inside every
/// range (strict).
#[test]
fn examples_and_table1_are_plausible() {
    let mut p = Plausibility::strict();
    derive_with(&PhysicalParameters::table1(), &mut p).unwrap();
    let lumped = PhysicalParameters::from_toml_str_with(LUMPED, &mut p).unwrap();
    assert_eq!(lumped, PhysicalParameters::table1());
    derive_track_with(TRACK, None, None, &mut p).unwrap();
    let read = |_: &str| Ok(MEASURED_CSV.to_string());
    for text in [
        include_str!("../../examples/track-60e1-discrete.toml"),
        include_str!("../../examples/track-measured.toml"),
    ] {
        TrackSpec::from_toml_str_with(text, read, &mut p).unwrap();
    }
    let shared =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shared/data/track-example.toml");
    if let Ok(text) = std::fs::read_to_string(shared) {
        TrackSpec::from_toml_str_with(&text, read, &mut p).unwrap();
    }
    assert!(p.warnings().is_empty());
}

/// A track file's keys: the tester's slips, each named.
#[test]
fn track_keys_name_their_slips() {
    let base = include_str!("../../examples/track-60e1-discrete.toml");
    for (key, from, to, needle) in [
        ("pad_stiffness", "3.5e8", "300", "MN/m typed for N/m?"),
        (
            "pad_loss_factor",
            "0.25",
            "25",
            "percent typed for a fraction?",
        ),
        (
            "ballast_loss_factor",
            "1.0",
            "1e10",
            "far from any loss factor",
        ),
        (
            "sleeper_spacing",
            "0.6",
            "1e-9",
            "far from any sleeper_spacing",
        ),
        ("sleeper_mass", "140.0", "1e30", "far from any sleeper_mass"),
        ("ballast_stiffness", "5.0e7", "50", "MN/m typed for N/m?"),
    ] {
        let text = with_value(base, key, from, to);
        let e = TrackSpec::from_toml_str(&text, |_| unreachable!())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&format!("{key} = ")), "{e}");
        assert!(e.contains(needle), "{key}: {e}");
        let mut allow = Plausibility::allowing();
        TrackSpec::from_toml_str_with(&text, |_| unreachable!(), &mut allow).unwrap();
        assert_eq!(allow.warnings().len(), 1);
    }
}

/// A measured receptance in nm/N (every row 1e9 too large) is named as
/// such with its first line; a row of 1e308 is absurd whatever is allowed.
#[test]
fn measured_receptance_magnitudes() {
    let scaled: String = MEASURED_CSV
        .lines()
        .map(|l| match l.split(',').collect::<Vec<_>>()[..] {
            [f, re, im] if f.starts_with(|c: char| c.is_ascii_digit()) => {
                let x = |s: &str| s.parse::<f64>().unwrap() * 1e9;
                format!("{f},{:e},{:e}\n", x(re), x(im))
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let table = parse_receptance(&scaled).unwrap();
    let first = table.lines[0];
    let e = MeasuredReceptance::from_table(table.clone()).unwrap_err();
    assert_eq!(e.line(), Some(first));
    let text = e.to_string();
    assert!(text.contains("nm/N typed for m/N?"), "{text}");
    let rows = table.receptance.len();
    assert!(
        text.contains(&format!("({rows} of {rows} rows outside)")),
        "{text}"
    );
    let mut allow = Plausibility::allowing();
    assert!(MeasuredReceptance::from_table_with(table, &mut allow).is_ok());
    // Back in m/N the table is inside: the original passes.
    MeasuredReceptance::from_table(parse_receptance(MEASURED_CSV).unwrap()).unwrap();
    // A row of 1e308 (it gave 5.8e150 m/N before): refused by its line.
    let mut lines: Vec<String> = MEASURED_CSV.lines().map(str::to_string).collect();
    let k = lines
        .iter()
        .position(|l| l.starts_with("frequency_hz"))
        .unwrap()
        + 4;
    let f = lines[k].split(',').next().unwrap().to_string();
    lines[k] = format!("{f},1e308,-1e-9");
    let e = parse_receptance(&lines.join("\n")).unwrap_err();
    assert_eq!(e.line(), Some(k + 1));
    assert!(e.to_string().contains("absurd"), "{e}");
    lines[k] = format!("{f},1.7e308,1.7e308");
    let e = parse_receptance(&lines.join("\n")).unwrap_err();
    assert!(e.to_string().contains("|G| = inf m/N"), "{e}");
}

/// Speed ratios: km/h typed as ratios is named with its line; the fit's
/// tolerance of 10 is refused as percent.
#[test]
fn speed_ratios_and_the_fit_tolerance() {
    let e = parse_speed_ratios("# km/h\n80\n85\n1.0\n").unwrap_err();
    assert_eq!(e.line(), Some(2));
    let e = e.to_string();
    assert!(
        e.contains("km/h typed as ratios?") && e.contains("(2 of 3 ratios outside)"),
        "{e}"
    );
    let mut allow = Plausibility::allowing();
    assert_eq!(
        parse_speed_ratios_with("80\n85\n", &mut allow).unwrap(),
        vec![80.0, 85.0]
    );
    assert_eq!(allow.warnings().len(), 1);
    let f: Vec<f64> = (1..=20).map(|k| 10.0 * k as f64).collect();
    let data: Vec<Complex64> = f
        .iter()
        .map(|&f| Complex64::new(1.0, 0.0) / Complex64::new(1.0, f / 50.0))
        .collect();
    let options = FitOptions {
        tolerance: 10.0,
        ..FitOptions::default()
    };
    let e = vector_fit(&f, &data, &options).unwrap_err().to_string();
    assert!(
        e.contains("tolerance = 10") && e.contains("10 % = 0.1"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any speed ratio in [0.1, 3] is read back exactly; a file of km/h
    /// (20 to 300, the slip) is refused at its first line.
    #[test]
    fn ratios_inside_pass_and_kmh_are_refused(
        ratios in prop::collection::vec(0.1..3.0f64, 1..20),
        kmh in prop::collection::vec(20.0..300.0f64, 1..20),
    ) {
        let text: String = ratios.iter().map(|a| format!("{a:?}\n")).collect();
        prop_assert_eq!(parse_speed_ratios(&text).unwrap(), ratios);
        let text: String = kmh.iter().map(|a| format!("{a:?}\n")).collect();
        let e = parse_speed_ratios(&text).unwrap_err();
        prop_assert_eq!(e.line(), Some(1));
    }

    /// Every row: a value drawn log-uniformly inside the range passes, one
    /// above or below by a factor 1.5 to 1e6 is refused (strict) and kept
    /// with one warning (allowing).
    #[test]
    fn inside_passes_outside_is_refused(row in 0..RANGES.len(), t in 0.0..1.0f64, k in 1.5..1e6f64, up in any::<bool>()) {
        let r = &RANGES[row];
        let lo = if r.low > 0.0 { r.low } else { r.high * 1e-6 };
        let inside = (lo.ln() + t * (r.high.ln() - lo.ln())).exp().clamp(r.low, r.high);
        let mut p = Plausibility::strict();
        prop_assert!(p.check(r, "x", inside).is_ok());
        let outside = if up || r.low <= 0.0 { r.high * k } else { r.low / k };
        prop_assert!(p.check(r, "x", outside).is_err());
        let mut allow = Plausibility::allowing();
        prop_assert!(allow.check(r, "x", outside).is_ok());
        prop_assert_eq!(allow.warnings().len(), 1);
    }
}
