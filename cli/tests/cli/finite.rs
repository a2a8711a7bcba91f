//! Issue 24, section 1 (helper finite): the pinned-pinned frequency of
//! `receptance --summary` against the Timoshenko formula, and checkpoints
//! that carry a checksum and resume only with values a run reaches. The
//! command-line refusals (edited checkpoints, a speed ratio of 1e308) are in
//! `tests/bad_inputs/finite.toml`.

use std::path::Path;
use std::process::Command;

use corrugation::multipass::{Checkpoint, CheckpointError, Fingerprint, SimulationState};
use corrugation::track::spec::{ContactPosition, RailDynamics, TrackFile, TrackSpec};
use corrugation::track::summary::{TrackSummary, frequency_grid, summarise};
use corrugation::track::{RailSection, SupportKind, Track};
use corrugation_io::checkpoint::CheckpointFile;
use proptest::prelude::*;

/// How close the pinned-pinned peak found on the receptance lies to the
/// Timoshenko formula of the free bay (eq (T15)): 0.5 %. Measured on the
/// tracks below: 0.13 % at most (the supports sit at the mode's nodes).
const FORMULA_TOLERANCE: f64 = 5e-3;

/// The summary of `track` on the command line's usual grid (400 log-spaced
/// frequencies from 20 Hz to 3 kHz), loaded at midspan.
fn summary_of(track: Track, fmax: f64, points: usize) -> TrackSummary {
    let spec = TrackSpec {
        dynamics: RailDynamics::Modelled(track),
        contact_position: ContactPosition::Midspan,
    };
    summarise(
        &spec,
        None,
        0.0,
        &frequency_grid(20.0, fmax, points, true),
        false,
    )
    .unwrap()
}

/// The loss factors of the lightly damped example of issue 24.
fn lightly_damped(mut t: Track) -> Track {
    t.support.pad_loss_factor = 0.02;
    t.support.ballast_loss_factor = 0.05;
    t.rail_loss_factor = 0.002;
    t
}

#[test]
fn the_pinned_pinned_peak_of_the_lightly_damped_example_file_is_at_the_formula() {
    // examples/track-60e1-discrete.toml with its loss factors lowered: the
    // summary found 534 Hz (the rail on its pads, midspan / sleeper 1.4),
    // led there by the sleeper's dip near 270 Hz.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/track-60e1-discrete.toml"
    ))
    .unwrap()
    .replace("pad_loss_factor = 0.25", "pad_loss_factor = 0.02")
    .replace("ballast_loss_factor = 1.0", "ballast_loss_factor = 0.05")
    .replace("rail_loss_factor = 0.02", "rail_loss_factor = 0.002");
    let spec = TrackFile::from_toml_str(&text)
        .unwrap()
        .into_spec(None)
        .unwrap();
    let RailDynamics::Modelled(track) = spec.dynamics else {
        panic!("a modelled track")
    };
    assert_eq!(track.support.pad_loss_factor, 0.02);
    let grid = frequency_grid(20.0, 3000.0, 400, true);
    let s = summarise(&spec, None, 0.0, &grid, false).unwrap();
    let formula = RailSection::named("60E1")
        .unwrap()
        .pinned_pinned_frequency_hz(0.6);
    let found = s.pinned_pinned_hz.expect("found");
    assert!(
        (found / formula - 1.0).abs() < FORMULA_TOLERANCE,
        "{found} vs {formula}"
    );
    assert_eq!(s.pinned_pinned_formula_hz, Some(formula));
    assert!(s.pinned_pinned_reason.is_none());
    // At the peak the midspan receptance stands far above the one over a
    // sleeper (the bay resonance), and the magnitude is the midspan's.
    let mid = track.receptance(0.3, 0.0, found).norm();
    let sleeper = track.receptance(0.0, 0.0, found).norm();
    assert!(mid > 10.0 * sleeper, "{mid} vs {sleeper}");
    assert!((s.pinned_pinned_magnitude.unwrap() / mid - 1.0).abs() < 1e-12);
}

#[test]
fn the_pinned_pinned_peak_lies_at_the_timoshenko_formula_on_many_tracks() {
    let mut worst: f64 = 0.0;
    for rail in ["60E1", "54E1", "136RE"] {
        for spacing in [0.5, 0.6, 0.65, 0.75] {
            for pad in [1e8, 3.5e8, 1e9] {
                for light in [false, true] {
                    let mut t = Track::example();
                    t.rail = RailSection::named(rail).unwrap();
                    t.sleeper_spacing = spacing;
                    t.support.pad_stiffness = pad;
                    if light {
                        t = lightly_damped(t);
                    }
                    let s = summary_of(t, 3000.0, 400);
                    let formula = t.rail.pinned_pinned_frequency_hz(spacing);
                    let case = format!("{rail}, L {spacing} m, pad {pad:e} N/m, light {light}");
                    let found = s
                        .pinned_pinned_hz
                        .unwrap_or_else(|| panic!("{case}: none ({:?})", s.pinned_pinned_reason));
                    let off = (found / formula - 1.0).abs();
                    assert!(off < FORMULA_TOLERANCE, "{case}: {found} vs {formula}");
                    worst = worst.max(off);
                }
            }
        }
    }
    eprintln!(
        "pinned-pinned: the worst of 72 tracks {:.3} % off",
        100.0 * worst
    );
}

#[test]
fn a_pinned_pinned_peak_that_cannot_be_found_is_said_why() {
    let light = lightly_damped(Track::example());
    // The band ends below the window around f_pp (1071 Hz).
    let f_pp = light.rail.pinned_pinned_frequency_hz(0.6);
    let (lo, hi) = (f_pp / 1.15, f_pp * 1.15);
    let s = summary_of(light, 800.0, 400);
    assert_eq!(s.pinned_pinned_hz, None);
    let why = s.pinned_pinned_reason.unwrap();
    assert!(
        why.contains(&format!("does not cover {lo:.0} to {hi:.0} Hz"))
            && why.contains(&format!("fmin <= {lo:.0} and fmax >= {hi:.0}")),
        "{why}"
    );
    // A grid too coarse to hold the peak: 12 frequencies from 20 Hz to
    // 3 kHz, one of them in the window.
    let s = summary_of(light, 3000.0, 12);
    assert_eq!(s.pinned_pinned_hz, None);
    let why = s.pinned_pinned_reason.unwrap();
    assert!(
        why.contains("no bay resonance found") && why.contains("1 of its frequencies there"),
        "{why}"
    );
    // No bays.
    let mut continuous = light;
    continuous.kind = SupportKind::Continuous;
    let s = summary_of(continuous, 3000.0, 400);
    assert_eq!(
        (s.pinned_pinned_hz, s.pinned_pinned_formula_hz),
        (None, None)
    );
    assert!(
        s.pinned_pinned_reason
            .unwrap()
            .contains("continuous support")
    );
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

/// Runs `simulate` on the table1 model from a bump over 50 points, for 3
/// passes, with the checkpoint `ck` and `extra` flags; the exit code and
/// stderr.
fn simulate(dir: &Path, out: &str, extra: &[&str]) -> (i32, String) {
    let model = dir.join("model.toml");
    if !model.exists() {
        std::fs::write(
            &model,
            corrugation::physical::table1_model().to_toml_string(),
        )
        .unwrap();
    }
    let o = bin()
        .args(["simulate", "--model"])
        .arg(&model)
        .args([
            "--profile",
            "bump",
            "--length",
            "0.01",
            "--position",
            "0.002",
        ])
        .args(["--passes", "3", "--out"])
        .arg(dir.join(out))
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_checkpoint_resumes_to_the_same_bits_in_both_formats_and_edits_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ck = d.join("ck.json");
    let ck_arg = ck.to_str().unwrap();
    assert_eq!(simulate(d, "whole.csv", &[]).0, 0);
    let whole = std::fs::read_to_string(d.join("whole.csv")).unwrap();
    let (code, err) = simulate(d, "o.csv", &["--checkpoint", ck_arg, "--stop-after", "1"]);
    assert_eq!(code, 2, "{err}");
    let saved = std::fs::read_to_string(&ck).unwrap();
    let wire: serde_json::Value = serde_json::from_str(&saved).unwrap();
    assert_eq!(wire["version"], 3);
    assert_eq!(wire["checksum"].as_str().unwrap().len(), 16);
    // The version-2 form (no checksum) of the same state resumes to the
    // same bits as the uninterrupted run, and so does version 3.
    let mut v2 = wire.clone();
    v2["version"] = 2.into();
    v2.as_object_mut().unwrap().remove("checksum");
    for text in [v2.to_string(), saved.clone()] {
        std::fs::write(&ck, &text).unwrap();
        let (code, err) = simulate(d, "o.csv", &["--checkpoint", ck_arg]);
        assert_eq!(code, 0, "{err}");
        assert!(
            err.contains("resuming from the checkpoint after pass 1"),
            "{err}"
        );
        assert_eq!(std::fs::read_to_string(d.join("o.csv")).unwrap(), whole);
        std::fs::remove_file(d.join("o.csv")).unwrap();
    }
    // One bit of one value changed: the checksum no longer matches.
    let mut edited = wire.clone();
    let bits = edited["profile_bits"][12].as_u64().unwrap();
    edited["profile_bits"][12] = (bits ^ 1).into();
    std::fs::write(&ck, edited.to_string()).unwrap();
    let (code, err) = simulate(d, "o.csv", &["--checkpoint", ck_arg]);
    assert_eq!(code, 2);
    assert!(
        err.contains("ck.json: the checkpoint is damaged or was edited: checksum"),
        "{err}"
    );
    assert!(!d.join("o.csv").exists());
}

/// A checkpoint of `profile` after 7 passes, with one band peak.
fn sample(profile: Vec<f64>) -> Checkpoint {
    Checkpoint {
        fingerprint: Fingerprint::of_simulation(
            &corrugation::ModalModel::example(1e-4),
            2e-4,
            &[0.0],
            &[1.0],
        ),
        state: SimulationState {
            passes_done: 7,
            profile,
            log2_scale: -3,
        },
        band_peaks: vec![corrugation::multipass::BandPeak {
            pass: 5,
            frequency_hz: 300.0,
            wavelength_m: 0.074,
            ln_amplitude: -14.0,
        }],
    }
}

#[test]
fn values_no_run_reaches_are_refused_on_save_and_on_load() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let limit = Checkpoint::MAX_STATE_MAGNITUDE;
    for (z, what) in [
        (f64::NAN, "is not a finite number"),
        (f64::INFINITY, "is not a finite number"),
        (1e300, "is above 4.562440617622195e192"),
        (-limit * 1.000001, "is above"),
    ] {
        let ck = sample(vec![1e-6, z]);
        let e = ck.save(&path).unwrap_err();
        assert!(matches!(e, CheckpointError::Unusable { .. }), "{e}");
        assert!(
            e.to_string()
                .contains(&format!("profile value 2 = {z:e} {what}")),
            "{e}"
        );
        assert!(!path.exists(), "nothing written");
        // Written by another program, with a matching checksum: refused
        // on load as well.
        let e = Checkpoint::from_bytes(&ck.to_bytes()).unwrap_err();
        assert!(e.to_string().contains("no run reaches"), "{e}");
    }
    // The largest magnitude allowed, and -inf ln amplitude (a zero
    // amplitude), round-trip.
    let mut ck = sample(vec![limit, -limit, 0.0]);
    ck.band_peaks[0].ln_amplitude = f64::NEG_INFINITY;
    assert_eq!(Checkpoint::from_bytes(&ck.to_bytes()).unwrap(), ck);
    // A scale exponent no renormalisation reaches, band peaks out of order.
    let mut ck = sample(vec![1e-6]);
    ck.state.log2_scale = 1075 * 7 + 1;
    assert!(
        ck.check_values()
            .unwrap_err()
            .to_string()
            .contains("log2_scale")
    );
    let mut ck = sample(vec![1e-6]);
    ck.band_peaks[0].pass = 8;
    assert!(
        ck.check_values()
            .unwrap_err()
            .to_string()
            .contains("beyond the passes done")
    );
    let mut ck = sample(vec![1e-6]);
    ck.band_peaks[0].frequency_hz = f64::NAN;
    assert!(
        ck.check_values()
            .unwrap_err()
            .to_string()
            .contains("finite numbers > 0")
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    /// Any change of any one stored number (a profile value's bits, the
    /// pass count, the scale, a band peak) is caught by the checksum.
    #[test]
    fn any_edit_of_a_stored_number_is_caught(
        profile in proptest::collection::vec(-1e-3f64..1e-3, 1..40),
        pick in 0usize..1000,
        flip in 0u32..64,
    ) {
        let ck = sample(profile);
        let mut wire: serde_json::Value = serde_json::from_slice(&ck.to_bytes()).unwrap();
        let n = ck.state.profile.len();
        let field = match pick % (n + 3) {
            k if k < n => &mut wire["profile_bits"][k],
            k if k == n => &mut wire["passes_done"],
            k if k == n + 1 => &mut wire["band_peaks"][0][1],
            _ => &mut wire["band_peaks"][0][3],
        };
        let v = field.as_u64().unwrap();
        let edited = if pick % (n + 3) == n { v + 1 } else { v ^ (1u64 << flip) };
        *field = edited.into();
        let e = Checkpoint::from_bytes(wire.to_string().as_bytes()).unwrap_err();
        prop_assert!(matches!(e, CheckpointError::Damaged { .. }), "{}", e);
        prop_assert!(e.to_string().contains("does not match its content"), "{}", e);
    }
}
