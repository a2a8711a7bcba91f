//! Causal damping (issue 24, section 5; docs/model.md, "Causal damping"):
//! the constant-Q law `damping = "causal"` of a track file.
//!
//! * (a) its receptance equals the hysteretic one at the reference
//!   frequency, and it obeys Kramers-Kronig: the impulse response of the
//!   receptance (windowed by a causal band-pass) is zero for t < 0, where
//!   the hysteretic track's is not;
//! * (b) with it the fit of D(s) over 10 Hz to 60 kHz reaches 1e-4, checked
//!   between the fit's samples too, where the hysteretic track's cannot;
//! * (c) the time domain on that fitted model grows a sine in one pass as the
//!   frequency domain of the track itself does (the pass transfer on
//!   receptances), to the fit's error plus the grid's;
//! * a fit to 120 kHz keeps its poles within the loader's bound (1 MHz): the
//!   model written is one the loader takes.

use std::process::Command;
use std::sync::OnceLock;

use corrugation::ModalModel;
use corrugation::fit::{FitOptions, RationalFit, fit_pass_dynamics};
use corrugation::multipass::{SimulationOptions, SimulationState, Simulator};
use corrugation::pass::PassTransfer;
use corrugation::physical::track::{TrackDerivation, derive_track};
use corrugation::track::{DampingLaw, SupportKind, Track};
use num_complex::Complex64;

const BIN: &str = env!("CARGO_BIN_EXE_corrugation");
const PHYSICAL: &str = include_str!("../../../examples/track-60e1-physical.toml");

/// The example physical file with `damping = "causal"` in its `[track]`.
fn causal_text() -> String {
    let text = PHYSICAL.replace("rail = \"60E1\"", "rail = \"60E1\"\ndamping = \"causal\"");
    assert_ne!(text, PHYSICAL);
    text
}

fn causal(track: Track) -> Track {
    Track {
        damping: DampingLaw::Causal {
            reference_hz: 100.0,
        },
        ..track
    }
}

#[test]
fn the_causal_law_is_the_hysteretic_one_at_the_reference_frequency() {
    for kind in [SupportKind::Discrete, SupportKind::Continuous] {
        let h = Track {
            kind,
            ..Track::example()
        };
        let c = causal(h);
        for x in [0.0, 0.1, 0.3] {
            let (a, b) = (h.receptance(x, 0.0, 100.0), c.receptance(x, 0.0, 100.0));
            assert!((a - b).norm() <= 1e-12 * a.norm(), "{kind:?} {x}: {a} {b}");
            // Elsewhere they differ: the causal supports are softer below
            // f_ref and stiffer above it (ballast beta = 0.5, pad 0.156).
            let (a, b) = (h.receptance(x, 0.0, 20.0), c.receptance(x, 0.0, 20.0));
            assert!(b.norm() > 1.2 * a.norm(), "{kind:?} {x}: {a} {b}");
        }
    }
    // The reference frequency moves the point of agreement.
    let c = Track {
        damping: DampingLaw::Causal {
            reference_hz: 1000.0,
        },
        ..Track::example()
    };
    let h = Track::example();
    let (a, b) = (
        h.receptance(0.3, 0.0, 1000.0),
        c.receptance(0.3, 0.0, 1000.0),
    );
    assert!((a - b).norm() <= 1e-12 * a.norm(), "{a} {b}");
    // No static stiffness: unbounded at 0 Hz.
    assert!(c.creeps() && c.receptance(0.3, 0.0, 0.0).re.is_infinite());
    assert!(!h.creeps() && h.receptance(0.3, 0.0, 0.0).re.is_finite());
}

/// max_{t<0} |h(t)| / max_{t>0} |h(t)| of the impulse response of the
/// continuous `track`'s receptance times the causal band-pass
/// W(s) = (s / (s + w_l))^2 (w_c / (s + w_c))^4 (w_l = 2 pi 20 Hz, w_c = 2 pi
/// 5 kHz: finite at 0 Hz, decaying fast past 5 kHz), by the trapezoidal
/// rule h(t) = (1 / pi) int_0^inf Re(H(w) e^{i w t}) dw on df = 1 Hz to
/// 150 kHz (the period 1 s is far longer than the response).
fn acausal_ratio(track: &Track) -> f64 {
    let (wl, wc) = (std::f64::consts::TAU * 20.0, std::f64::consts::TAU * 5000.0);
    let df = 1.0;
    let h: Vec<(f64, Complex64)> = (1..150_000)
        .map(|k| {
            let f = k as f64 * df;
            let s = Complex64::new(0.0, std::f64::consts::TAU * f);
            let w = (s / (s + wl)).powi(2) * (wc / (s + wc)).powi(4);
            (s.im, track.receptance(0.0, 0.0, f) * w)
        })
        .collect();
    let dw = std::f64::consts::TAU * df;
    let at = |t: f64| -> f64 {
        h.iter()
            .map(|(w, v)| (v * Complex64::new(0.0, w * t).exp()).re)
            .sum::<f64>()
            * dw
            / std::f64::consts::PI
    };
    let times: Vec<f64> = (1..=120).map(|j| j as f64 * 2.5e-4).collect();
    let before = times.iter().map(|&t| at(-t).abs()).fold(0.0, f64::max);
    let after = times.iter().map(|&t| at(t).abs()).fold(0.0, f64::max);
    before / after
}

#[test]
fn the_causal_receptance_has_no_response_before_the_force() {
    let h = Track {
        kind: SupportKind::Continuous,
        ..Track::example()
    };
    let (hysteretic, causal) = (acausal_ratio(&h), acausal_ratio(&causal(h)));
    eprintln!("max |h(t < 0)| / max |h(t > 0)|: hysteretic {hysteretic:.2e}, causal {causal:.2e}");
    assert!(causal < 1e-4, "causal: {causal:e}");
    assert!(hysteretic > 100.0 * causal, "{hysteretic:e} vs {causal:e}");
}

/// The causal example track, its fit over 10 Hz to 60 kHz (400 samples,
/// tolerance 1e-4, orders up to 80) and the fitted model (shared: the fit
/// takes seconds).
fn fitted() -> &'static (TrackDerivation, RationalFit, ModalModel) {
    static FIT: OnceLock<(TrackDerivation, RationalFit, ModalModel)> = OnceLock::new();
    FIT.get_or_init(|| {
        let d = derive_track(&causal_text(), None, None).unwrap();
        let options = FitOptions {
            tolerance: 1e-4,
            max_order: 80,
            ..FitOptions::default()
        };
        let fit = fit_pass_dynamics(&d.transfer, [10.0, 60_000.0], 400, &options).unwrap();
        let model = d.fitted_model(fit.clone()).unwrap();
        (d, fit, model)
    })
}

/// D(i 2 pi f) of the track (1 - compression).
fn track_d(d: &TrackDerivation, f: f64) -> Complex64 {
    1.0 - d.transfer.compression(std::f64::consts::TAU * f)
}

#[test]
fn the_causal_track_is_fitted_to_1e_4_over_10_hz_to_60_khz() {
    let (d, fit, model) = fitted();
    assert!(fit.error <= 1e-4, "{}", fit.error);
    // Independently of the fit's own samples: halfway between them (in
    // ln f), against the track's D, on the fit's scale max |1 - D|.
    let n = 400;
    let f: Vec<f64> = (0..2 * n - 1)
        .map(|k| 10.0 * 6000f64.powf(k as f64 / (2 * n - 2) as f64))
        .collect();
    let scale = f
        .iter()
        .map(|&f| (1.0 - track_d(d, f)).norm())
        .fold(0.0, f64::max);
    let worst = f
        .iter()
        .map(|&f| (fit.eval_hz(f) - track_d(d, f)).norm() / scale)
        .fold(0.0, f64::max);
    assert!(worst <= 1.5e-4, "between the samples: {worst:e}");
    eprintln!(
        "causal fit: order {}, error {:.3e} at the samples, {worst:.3e} between",
        fit.order(),
        fit.error
    );
    assert!(model.is_fitted() && (model.static_force_fraction() - 1.0).abs() < 1e-9);
    // The hysteretic track, the same fit: the tolerance is out of reach.
    let h = derive_track(PHYSICAL, None, None).unwrap();
    let options = FitOptions {
        tolerance: 1e-4,
        max_order: 80,
        ..FitOptions::default()
    };
    let e = fit_pass_dynamics(&h.transfer, [10.0, 60_000.0], 400, &options).unwrap_err();
    assert!(e.to_string().contains("misses the tolerance"), "{e}");
}

/// One pass of cos(k x) at speed ratio `a` on `model`, dx = 0.2 mm: the
/// increment w = (z1 - z0) measured on a window of 20 periods far from the
/// ends, as tests/fitted_time_domain.rs does.
fn simulated_increment(model: &ModalModel, wavelength: f64, a: f64) -> Complex64 {
    let dx = 2e-4;
    let k = std::f64::consts::TAU / wavelength;
    let period = (wavelength / dx).round() as usize;
    let (j0, j1) = (10_000, 10_000 + 20 * period);
    let n = j1 + 2_500;
    let z0: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).cos()).collect();
    let sim = Simulator::new(model, dx, SimulationOptions::default()).unwrap();
    let mut st = SimulationState::initial(&z0);
    sim.advance(&mut st, &[a]).unwrap();
    let (mut re, mut im) = (0.0, 0.0);
    for (j, (z1, z0)) in st.profile.iter().zip(&z0).enumerate().take(j1).skip(j0) {
        let (s, c) = (k * j as f64 * dx).sin_cos();
        re += (z1 - z0) * c;
        im -= (z1 - z0) * s;
    }
    let norm = 2.0 / (j1 - j0) as f64;
    Complex64::new(re * norm, im * norm)
}

#[test]
fn the_fitted_causal_track_grows_a_sine_as_the_track_does() {
    let (d, fit, model) = fitted();
    let model = model.accelerated(1000.0).unwrap();
    let kb = model.wear_gain();
    let gain = kb / d.transfer.wear_gain();
    let tf = PassTransfer::new(&model);
    let v = model.mean_speed();
    let scale = fit_scale(d);
    // 100 mm to 10 mm at speed ratios 0.95 and 1.05: wheel frequencies
    // 211 Hz to 2.3 kHz, inside the fit band (at 5 mm, 25 points a
    // wavelength, the grid's own error reaches 1.0e-3).
    for wavelength in [0.1, 0.04, 0.025, 0.01] {
        for a in [0.95, 1.05] {
            let omega = std::f64::consts::TAU / wavelength * v;
            let sim = simulated_increment(&model, wavelength, a);
            let of_fit = tf.increment_at(omega, a);
            let of_track = d.transfer.increment_at(omega, a) * gain;
            // The grid: the simulator against its own model's frequency
            // domain (as tests/fitted_time_domain.rs, 1e-3).
            let grid = (sim - of_fit).norm() / of_fit.norm();
            assert!(grid < 1e-3, "{wavelength} m, {a}: grid {grid:e}");
            // The fit: |w_fit - w_track| = K_b H^2 |D_fit - D| <= K_b H^2
            // fit_error max|1 - D| (at the fit's samples; 1.5 x between).
            let h2 = model.filter().gain(omega / v).powi(2);
            let fit_bound = 1.5 * kb * h2 * fit.error * scale;
            let allowed = fit_bound + 1e-3 * of_fit.norm();
            let total = (sim - of_track).norm();
            assert!(
                total <= allowed,
                "{wavelength} m, {a}: {sim} vs the track's {of_track} ({total:e} > {allowed:e})"
            );
            // ln|A| per pass, ln|1 + w|, as `response` reports it: it moves
            // by at most |dw| / (1 - |w|) with w.
            let (ln_sim, ln_track) = ((1.0 + sim).norm().ln(), (1.0 + of_track).norm().ln());
            let d_ln = (ln_sim - ln_track).abs();
            assert!(
                d_ln <= allowed / (1.0 - sim.norm().max(of_track.norm())),
                "{wavelength} m, {a}: ln|A| {ln_sim:e} vs {ln_track:e}"
            );
            eprintln!(
                "{wavelength} m, a = {a}: grid {grid:.2e}, |w_sim - w_track| / |w_track| {:.2e}, \
                 ln|A| {ln_sim:.6e} vs {ln_track:.6e}",
                total / of_track.norm()
            );
        }
    }
}

/// max |1 - D| over the fit's 400 samples (the fit error's scale).
fn fit_scale(d: &TrackDerivation) -> f64 {
    (0..400)
        .map(|k| 10.0 * 6000f64.powf(k as f64 / 399.0))
        .map(|f| (1.0 - track_d(d, f)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_fit_to_120_khz_writes_a_model_its_loader_takes() {
    let out = Command::new(BIN)
        .args(["model", "--physical"])
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/track-60e1-physical.toml"
        ))
        .args(["--fmax", "120000", "--max-order", "80", "--format", "toml"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m = ModalModel::from_toml_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
    let fastest = m
        .fit_sections()
        .iter()
        .flat_map(|s| s.poles())
        .map(|p| p.norm() / std::f64::consts::TAU)
        .fold(0.0, f64::max);
    assert!(fastest <= corrugation::modal::MAX_FREQUENCY_HZ, "{fastest}");
    assert!(m.fit_error().unwrap() <= 1e-3);
}
