//! `corrugation simulate --moving` (issue 23): the command line against the
//! library's `MovingPass` run pass after pass directly (the same bits), a
//! resumed run against an uninterrupted one (bit-identical), and the
//! checkpoint of another train refused. The refusals are catalogue cases
//! (`tests/bad_inputs/moving.toml`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use corrugation::multipass::{MovingModel, moving_band};
use corrugation::pass::ContactFilter;
use corrugation::pass::moving::{MovingContact, MovingPass, MovingWheel};
use corrugation::pass::receptance::RailReceptance;
use corrugation::physical::track::derive_track;
use corrugation::physical::train::derive_train;
use corrugation::track::moving::{Ring, RingOptions};
use corrugation::train::Train;

const PHYSICAL: &str = include_str!("../../../examples/track-60e1-physical.toml");
const SPEEDS: [f64; 3] = [1.0, 1.05, 0.95];
const DX: f64 = 1e-3;
const POINTS: usize = 900;
const WAVELENGTH: f64 = 0.05;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .arg("simulate")
        .args(args)
        .output()
        .unwrap()
}

fn column(text: &str, k: usize) -> Vec<f64> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

/// The moving run of the example file's wheel (or `train`) computed with
/// the library's pass directly: its ring sized by the same band rule, the
/// passes one after the other. The final profile and the last pass's forces.
fn library_run(train: &Train, z0: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
    library_run_with(train, z0, MovingContact::Linear, false)
}

/// [`library_run`] with the contact law `contact` (and the file's filter
/// where `filtered`).
fn library_run_with(
    train: &Train,
    z0: &[f64],
    contact: MovingContact,
    filtered: bool,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    library_run_of(PHYSICAL, train, z0, contact, filtered)
}

/// [`library_run`] of the physical file `text` with the contact law
/// `contact`; its ring by [`Ring::of_track`] with the law (a causal
/// track's) fitted from the band's bottom, as `MovingModel::new` does.
fn library_run_of(
    text: &str,
    train: &Train,
    z0: &[f64],
    contact: MovingContact,
    filtered: bool,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let d = derive_track(text, None, None).unwrap();
    let t = derive_train(&d, train).unwrap();
    let RailReceptance::Track { track, .. } = d.transfer.rail() else {
        panic!("the example has a [track]")
    };
    let wheels: Vec<(f64, MovingWheel)> = t
        .transfer
        .wheels()
        .iter()
        .zip(&t.contacts)
        .map(|(c, h)| (c.offset, MovingWheel::from_contact(c, h.load).unwrap()))
        .collect();
    let v = d.transfer.mean_speed();
    let band = moving_band(v, [WAVELENGTH, WAVELENGTH], &SPEEDS).unwrap();
    // The ring: the band's 40 dB round trip plus the train's length in bays.
    let mut options = RingOptions::for_band(track, band).unwrap();
    let train_length = wheels.last().unwrap().0;
    options.bays += (train_length / track.sleeper_spacing).ceil() as usize;
    let ring = Ring::of_track(track, options, band[0].min(band[1] / 2.0)).unwrap();
    // Each wheel's filter: the file's at the file's load, else its own
    // ellipse's (as the command line forms them).
    let filters: Vec<ContactFilter> = (t.contacts.iter())
        .map(|h| match (filtered, d.transfer.filter()) {
            (true, ContactFilter::Hertz { semi_axis }) => {
                if (h.semi_axis_rolling / semi_axis - 1.0).abs() <= 1e-12 {
                    ContactFilter::Hertz { semi_axis }
                } else {
                    ContactFilter::Hertz {
                        semi_axis: h.semi_axis_rolling,
                    }
                }
            }
            _ => ContactFilter::None,
        })
        .collect();
    let pass = MovingPass::with_wheels(ring, &wheels, DX)
        .unwrap()
        .with_contact(contact)
        .with_wheel_filters(&filters)
        .unwrap();
    let mut z = z0.to_vec();
    let mut forces = Vec::new();
    for a in SPEEDS {
        let r = pass.run_train(a * v, &z).unwrap();
        z = r.profile;
        forces = r.forces;
    }
    (z, forces)
}

fn sine_args<'a>(dir: &'a str, out: &'a str) -> Vec<String> {
    let physical = examples().join("track-60e1-physical.toml");
    let speeds = format!("{dir}/speeds.txt");
    [
        "--physical",
        physical.to_str().unwrap(),
        "--moving",
        "--contact-filter",
        "none",
        "--profile",
        "sine",
        "--wavelength",
        "0.05",
        "--amplitude",
        "1e-6",
        "--length",
        "0.9",
        "--dx",
        "0.001",
        "--speeds-file",
        &speeds,
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn temp(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("corrugation-moving-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("speeds.txt"), "1.0\n1.05\n0.95\n").unwrap();
    dir
}

fn sine() -> Vec<f64> {
    (0..POINTS)
        .map(|j| 1e-6 * (std::f64::consts::TAU * (j as f64 * DX) / WAVELENGTH).sin())
        .collect()
}

/// A bogie (two wheels 2.5 m apart) through the command line gives the
/// bits of the library's pass run directly: the final profile and each
/// wheel's force over the last pass (`--force-out`), and the summary says
/// what ran.
#[test]
fn cli_is_the_library_pass() {
    let dir = temp("lib");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let force = format!("{d}/f.csv");
    let summary = format!("{d}/s.json");
    let bogie = examples().join("train-bogie.toml");
    let mut args = sine_args(d, &out);
    args.extend(["--train".into(), bogie.to_str().unwrap().into()]);
    args.extend([
        "--force-out".into(),
        force.clone(),
        "--summary".into(),
        summary.clone(),
    ]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (z, forces) = library_run(&Train::at_offsets(&[0.0, 2.5]).unwrap(), &sine());
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let f = std::fs::read_to_string(&force).unwrap();
    assert_eq!(f.lines().next(), Some("x_m,wheel1_n,wheel2_n"));
    assert_eq!(column(&f, 1), forces[0]);
    assert_eq!(column(&f, 2), forces[1]);
    // The wheels carry their load: the mean force is P0 to 1 %.
    let p0 = 66_000.0;
    let mean = forces[1].iter().sum::<f64>() / forces[1].len() as f64;
    assert!((mean / p0 - 1.0).abs() < 1e-2, "{mean}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["model_form"], "moving");
    assert_eq!(s["kernel"], "moving");
    assert_eq!(s["moving"]["wheels"], 2);
    assert_eq!(s["moving"]["support"], "discrete");
    assert_eq!(s["model_passes"], 3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A bogie on the example track with `damping = "causal"` through the
/// command line gives the bits of the library's pass on the causal ring
/// (its complex modes, docs/model.md eq (MW13)-(MW14)), which differ from
/// the hysteretic ring's; the summary says which law and how many complex
/// modes and relaxation terms ran.
#[test]
fn causal_cli_is_the_library_causal_pass() {
    let dir = temp("causal");
    let d = dir.to_str().unwrap();
    let text = PHYSICAL.replace("rail = \"60E1\"", "rail = \"60E1\"\ndamping = \"causal\"");
    assert_ne!(text, PHYSICAL);
    let physical = format!("{d}/causal.toml");
    std::fs::write(&physical, &text).unwrap();
    let (out, force, summary) = (
        format!("{d}/o.csv"),
        format!("{d}/f.csv"),
        format!("{d}/s.json"),
    );
    let mut args = sine_args(d, &out);
    args[1] = physical;
    let bogie = examples().join("train-bogie.toml");
    for extra in [
        "--train",
        bogie.to_str().unwrap(),
        "--force-out",
        &force,
        "--summary",
        &summary,
    ] {
        args.push(extra.into());
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bogie = Train::at_offsets(&[0.0, 2.5]).unwrap();
    let (z, forces) = library_run_of(&text, &bogie, &sine(), MovingContact::Linear, false);
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let f = std::fs::read_to_string(&force).unwrap();
    assert_eq!(column(&f, 1), forces[0]);
    assert_eq!(column(&f, 2), forces[1]);
    assert_ne!(z, library_run(&bogie, &sine()).0, "the hysteretic ring's");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["moving"]["damping"], "causal");
    assert!(
        s["moving"]["complex_modes"].as_u64().unwrap()
            > s["moving"]["real_modes"].as_u64().unwrap()
    );
    assert_eq!(s["moving"]["relaxation_terms"].as_array().unwrap().len(), 2);
    assert!(s["moving"]["relaxation_fit_error"].as_f64().unwrap() <= 5e-3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// One wheel with the Hertz contact (`--contact hertz`) through the
/// command line gives the bits of the library's Hertz pass run directly
/// (the final profile and the last pass's force), which differ from the
/// linear pass's.
#[test]
fn hertz_cli_is_the_library_hertz_pass() {
    let dir = temp("hertz");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let force = format!("{d}/f.csv");
    let mut args = sine_args(d, &out);
    args.extend([
        "--contact".into(),
        "hertz".into(),
        "--force-out".into(),
        force.clone(),
    ]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (z, forces) = library_run_with(&Train::single(), &sine(), MovingContact::Hertz, false);
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let f = std::fs::read_to_string(&force).unwrap();
    assert_eq!(column(&f, 1), forces[0]);
    let (_, linear) = library_run(&Train::single(), &sine());
    assert_ne!(linear[0], forces[0]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The file's Hertz contact filter (the default with a track: no
/// `--contact-filter none`) with the Hertz contact through the command
/// line gives the bits of the library's filtered pass, which differ from
/// the unfiltered one's; the summary names the filter.
#[test]
fn filtered_cli_is_the_library_filtered_pass() {
    let dir = temp("filter");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let summary = format!("{d}/s.json");
    let mut args = sine_args(d, &out);
    let at = args.iter().position(|a| a == "--contact-filter").unwrap();
    args.drain(at..at + 2);
    args.extend([
        "--contact".into(),
        "hertz".into(),
        "--summary".into(),
        summary.clone(),
    ]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (z, _) = library_run_with(&Train::single(), &sine(), MovingContact::Hertz, true);
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let (plain, _) = library_run_with(&Train::single(), &sine(), MovingContact::Hertz, false);
    assert_ne!(plain, z);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["contact_filter"], "hertz");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The file's contact filter with a bogie of equal wheels (one contact
/// ellipse) through the command line gives the bits of the library's
/// filtered train pass, which differ from the unfiltered one's.
#[test]
fn filtered_bogie_cli_is_the_library_filtered_pass() {
    let dir = temp("filter-bogie");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let bogie = examples().join("train-bogie.toml");
    let mut args = sine_args(d, &out);
    let at = args.iter().position(|a| a == "--contact-filter").unwrap();
    args.drain(at..at + 2);
    args.extend(["--train".into(), bogie.to_str().unwrap().into()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let train = Train::at_offsets(&[0.0, 2.5]).unwrap();
    let (z, _) = library_run_with(&train, &sine(), MovingContact::Linear, true);
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let (plain, _) = library_run_with(&train, &sine(), MovingContact::Linear, false);
    assert_ne!(plain, z);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The file's contact filter with a train whose wheels carry other loads
/// (66 kN and 50 kN: two contact ellipses): each wheel runs with its own
/// filter (the rear wheel's ellipse smaller), and the command line gives
/// the bits of the library's pass with each wheel's filter, which differ
/// from the unfiltered pass's (tests/library/moving.rs checks the physics
/// against the frequency-domain train).
#[test]
fn filtered_train_of_unequal_wheels_cli_is_the_library_pass() {
    let dir = temp("filter-unequal");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let text =
        "name = \"unequal\"\n[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2.5\nload = 50000.0\n";
    let file = format!("{d}/t.toml");
    std::fs::write(&file, text).unwrap();
    let mut args = sine_args(d, &out);
    let at = args.iter().position(|a| a == "--contact-filter").unwrap();
    args.drain(at..at + 2);
    args.extend(["--train".into(), file]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut p = corrugation::plausible::Plausibility::strict();
    let train = Train::from_toml_str(text, &mut p).unwrap();
    let (z, _) = library_run_with(&train, &sine(), MovingContact::Linear, true);
    let cli = std::fs::read_to_string(&out).unwrap();
    assert_eq!(column(&cli, 1), z, "the final profile");
    let (plain, _) = library_run_with(&train, &sine(), MovingContact::Linear, false);
    assert_ne!(plain, z);
    let _ = std::fs::remove_dir_all(&dir);
}

/// One wheel stopped after pass 1 with a checkpoint and resumed writes the
/// bytes of the uninterrupted run; the checkpoint of one wheel is refused
/// for a bogie and for the Hertz contact (the fingerprint holds the moving
/// model).
#[test]
fn resumed_moving_run_is_the_uninterrupted_one() {
    let dir = temp("resume");
    let d = dir.to_str().unwrap();
    let whole = format!("{d}/whole.csv");
    let args = sine_args(d, &whole);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (z, _) = library_run(&Train::single(), &sine());
    let whole_text = std::fs::read_to_string(&whole).unwrap();
    assert_eq!(column(&whole_text, 1), z);

    let parts = format!("{d}/parts.csv");
    let ck = format!("{d}/c.ck");
    let mut resumed = sine_args(d, &parts);
    resumed.extend(["--checkpoint".into(), ck.clone()]);
    let mut stopping = resumed.clone();
    stopping.extend(["--stop-after".into(), "1".into()]);
    let refs: Vec<&str> = stopping.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(Path::new(&ck).exists(), "no checkpoint");

    let bogie = examples().join("train-bogie.toml");
    let mut other = resumed.clone();
    other.extend(["--train".into(), bogie.to_str().unwrap().into()]);
    let refs: Vec<&str> = other.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("different run"), "{err}");
    // Nor for the Hertz contact: the fingerprint names the contact law.
    let mut hertz = resumed.clone();
    hertz.extend(["--contact".into(), "hertz".into()]);
    let refs: Vec<&str> = hertz.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("different run"), "{err}");

    let refs: Vec<&str> = resumed.iter().map(String::as_str).collect();
    let o = run(&refs);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("resuming from the checkpoint after pass 1"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&parts).unwrap(), whole_text);
    assert!(!Path::new(&ck).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--bay-map` over three bays: the library's `MovingModel::bay_map` of the
/// last pass (the same bits), 12 bins of 5 cm, the growth ln|1 + c| of
/// each row's own c.
#[test]
fn bay_map_is_the_library_map() {
    let dir = temp("bay");
    let d = dir.to_str().unwrap();
    let out = format!("{d}/o.csv");
    let map = format!("{d}/bay.csv");
    let mut args = sine_args(d, &out);
    let at = args.iter().position(|a| a == "0.9").unwrap();
    args[at] = "1.8".into();
    args.extend(["--bay-map".into(), map.clone()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&map).unwrap();
    assert_eq!(
        text.lines().next(),
        Some(
            "wavelength_m,frequency_hz,bay_position_m,growth_per_pass,wear_re,wear_im,leakage,points"
        )
    );
    let d = derive_track(PHYSICAL, None, None).unwrap();
    let t = derive_train(&d, &Train::single()).unwrap();
    let RailReceptance::Track { track, .. } = d.transfer.rail() else {
        panic!("the example has a [track]")
    };
    let c = &t.transfer.wheels()[0];
    let wheel = MovingWheel::from_contact(c, t.contacts[0].load).unwrap();
    let v = d.transfer.mean_speed();
    let band = moving_band(v, [WAVELENGTH, WAVELENGTH], &SPEEDS).unwrap();
    let model = MovingModel::new(track, &[(0.0, wheel)], v, DX, band).unwrap();
    let mut z: Vec<f64> = (0..2 * POINTS)
        .map(|j| 1e-6 * (std::f64::consts::TAU * (j as f64 * DX) / WAVELENGTH).sin())
        .collect();
    let mut before = z.clone();
    for a in SPEEDS {
        before = z.clone();
        z = model.pass().run_train(a * v, &z).unwrap().profile;
    }
    let cells = model
        .bay_map(&before, &z, SPEEDS[2], &[WAVELENGTH], 12)
        .unwrap();
    assert_eq!(
        column(&text, 3),
        cells.iter().map(|c| c.growth_per_pass).collect::<Vec<_>>()
    );
    assert_eq!(
        column(&text, 2),
        cells.iter().map(|c| c.bay_position_m).collect::<Vec<_>>()
    );
    for (g, (re, im)) in column(&text, 3)
        .iter()
        .zip(column(&text, 4).iter().zip(column(&text, 5)))
    {
        let own = 0.5 * (2.0 * re + re * re + im * im).ln_1p();
        assert!((g - own).abs() <= 1e-12 * own.abs(), "{g} {own}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
