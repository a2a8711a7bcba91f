//! A fitted model (`corrugation model --physical ... --format toml`, the
//! section form) in the time domain and in the analytic solution (issue 12,
//! section 4): `Simulator::new` and `AnalyticSolution::with_options` on the
//! fitted model of the example discrete track (examples/track-60e1-physical.toml,
//! fitted over 20 to 3000 Hz).
//!
//! * simulate against analytic, filter off, under the conditions and with
//!   the tolerance of tests/analytic_vs_simulator.rs (50 passes at 5 % std,
//!   accelerated wear F = 1000, the 25 mm sine on a 0.2 mm grid: 1e-5 of
//!   max |z|, the grid's dx^2 error);
//! * simulate with the Hertz filter on against the frequency-domain
//!   increment K_b H(k)^2 (1 - D(i a w)) of one pass of a sine, to 1e-3;
//! * the checkpoint fingerprint tells fitted models apart (sections, filter);
//! * `Simulator::new` on the fitted model gives the bits of
//!   `Simulator::from_sections` on its sections and filter;
//! * the command line runs both commands on the model file, with the same
//!   numbers as the library.

use std::process::Command;

use corrugation::analytic::{AnalyticOptions, AnalyticSolution, InitialProfile};
use corrugation::fit::Section;
use corrugation::multipass::{
    Checkpoint, Fingerprint, SimulationOptions, SimulationState, Simulator, sequence_speeds,
    simulate,
};
use corrugation::pass::{ContactFilter, PassTransfer};
use corrugation::profile::{self, Grid};
use corrugation::speed::{Family, SpeedDistribution, Spread};
use corrugation::{ModalModel, ModalModelParts};

const BIN: &str = env!("CARGO_BIN_EXE_corrugation");
const PHYSICAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/track-60e1-physical.toml"
);

/// The fitted model of the example discrete track (filter as in the file:
/// Hertz), through the command line.
fn fitted() -> ModalModel {
    let out = Command::new(BIN)
        .args([
            "model",
            "--physical",
            PHYSICAL,
            "--fmin",
            "20",
            "--fmax",
            "3000",
        ])
        .args(["--format", "toml"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m = ModalModel::from_toml_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
    assert!(m.is_fitted() && m.filter() != ContactFilter::None);
    m
}

fn without_filter(m: &ModalModel) -> ModalModel {
    m.without_contact_filter()
}

fn speeds() -> Vec<f64> {
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
    sequence_speeds(&dist, 42, 0, 50)
}

#[test]
fn simulate_equals_analytic_on_the_fitted_track_within_the_grid_error() {
    let model = without_filter(&fitted()).accelerated(1000.0).unwrap();
    let speeds = speeds();
    let (dx, wavelength, amp) = (2e-4, 0.025, 1e-9);
    let grid = Grid::from_length(2.0, dx).unwrap();
    let sampled = profile::sine(grid, amp, wavelength).unwrap();
    let sim = simulate(&model, dx, &sampled, &speeds, &SimulationOptions::default()).unwrap();
    let scale = sim.log_scale.exp();
    let x: Vec<f64> = (0..grid.points).map(|j| grid.x(j)).collect();
    let init = InitialProfile::Sine {
        amplitude: amp,
        wavelength,
    };
    let an = AnalyticSolution::with_options(&model, &speeds, init, AnalyticOptions::default())
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let zmax = an.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    let worst = x
        .iter()
        .enumerate()
        .skip(2)
        .map(|(j, _)| (sim.profile[j] * scale - an.z[j]).abs())
        .fold(0.0f64, f64::max);
    // As tests/analytic_vs_simulator.rs holds Table 1: ~1e-6 expected from
    // dx^2, allow 1e-5 of max |z|.
    assert!(worst / zmax < 1e-5, "fitted sine: {:e}", worst / zmax);
    // The passes changed the profile well beyond that (the comparison is
    // not of two copies of the initial sine).
    let moved = sampled
        .iter()
        .zip(&an.z)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    assert!(moved / zmax > 1e-3, "{moved:e}");
}

#[test]
fn the_filtered_pass_grows_a_sine_as_the_frequency_domain_does() {
    let model = fitted().accelerated(1000.0).unwrap();
    let (dx, wavelength, a) = (2e-4, 0.05, 1.05);
    let n = 17_500; // 3.5 m: the window [2, 3] m is 20 periods, far from both ends
    let k = std::f64::consts::TAU / wavelength;
    let z0: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).cos()).collect();
    let sim = Simulator::new(&model, dx, SimulationOptions::default()).unwrap();
    assert!(
        ["reference", "filtered-avx2", "filtered-avx512"].contains(&sim.kernel_name().as_str())
    );
    let mut st = SimulationState::initial(&z0);
    sim.advance(&mut st, &[a]).unwrap();
    // z1 - z0 = Re(w e^{ikx}) = Re(w) cos kx - Im(w) sin kx on the window.
    let (j0, j1) = (10_000, 15_000);
    let (mut re, mut im) = (0.0, 0.0);
    for (j, (z1, z0)) in st.profile.iter().zip(&z0).enumerate().take(j1).skip(j0) {
        let (s, c) = (k * j as f64 * dx).sin_cos();
        let d = z1 - z0;
        re += d * c;
        im -= d * s;
    }
    let norm = 2.0 / (j1 - j0) as f64;
    let measured = num_complex::Complex64::new(re * norm, im * norm);
    let tf = PassTransfer::new(&model);
    let omega = k * model.mean_speed();
    let expected = tf.increment_at(omega, a);
    let err = (measured - expected).norm() / expected.norm();
    assert!(err < 1e-3, "{measured} vs {expected}: {err:e}");
    // The filter matters here: H(k)^2 at u = k a_c is measurably below 1.
    let h = model.filter().gain(k);
    assert!(h * h < 0.99 && h * h > 0.5, "{h}");
}

/// Multiplies the first coefficient of section `i` by 1 + 1e-15.
fn nudged(m: &ModalModel, i: usize) -> ModalModel {
    let mut p = m.clone().into_parts();
    match &mut p.fit_sections[i] {
        Section::Second { b0, .. } => *b0 *= 1.0 + 1e-15,
        Section::First { r, .. } => *r *= 1.0 + 1e-15,
    }
    ModalModel::from_parts(p).unwrap()
}

#[test]
fn a_checkpoint_of_one_fitted_model_is_not_resumed_with_another() {
    let m = fitted();
    let z0 = vec![0.0, 1e-6, 0.0];
    let speeds = [1.0, 1.02];
    let fp = |m: &ModalModel| Fingerprint::of_simulation(m, 2e-4, &z0, &speeds);
    let ck = Checkpoint::start(fp(&m), &z0);
    ck.check(fp(&m)).unwrap();
    let others = [
        nudged(&m, 0),
        nudged(&m, m.fit_sections().len() - 1),
        without_filter(&m),
        ModalModel::from_parts(ModalModelParts {
            contact_semi_axis: m.contact_semi_axis().map(|a| a * 1.01),
            ..m.clone().into_parts()
        })
        .unwrap(),
        ModalModel::from_parts(ModalModelParts {
            fit_band_hz: Some([20.0, 2999.0]),
            ..m.clone().into_parts()
        })
        .unwrap(),
    ];
    for other in &others {
        other.validate().unwrap();
        let e = ck.check(fp(other)).unwrap_err().to_string();
        assert!(e.contains("different run"), "{e}");
    }
    // The mode form and its section form are different models as well (the
    // example's modal masses scaled to D(0) = 1, as a fitted model holds).
    let example = ModalModel::example(1e-4);
    let d0 = example.static_force_fraction();
    let mut parts = example.into_parts();
    parts.modes.iter_mut().for_each(|m| m.modal_mass *= d0);
    let ex = ModalModel::from_parts(parts).unwrap();
    let sec = ex.in_section_form([20.0, 3000.0]).unwrap();
    assert_ne!(fp(&ex), fp(&sec));
}

#[test]
fn the_fitted_model_runs_its_sections_bit_for_bit() {
    let m = fitted();
    let (dx, n) = (2e-4, 3000);
    let z0: Vec<f64> = (0..n).map(|j| 1e-6 * (0.11 * j as f64).sin()).collect();
    let speeds = [1.0, 1.04, 0.97, 1.01];
    for model in [m.clone(), without_filter(&m)] {
        let opts = SimulationOptions::default();
        let a = Simulator::new(&model, dx, opts.clone()).unwrap();
        let b = Simulator::from_sections(
            &model.sections(),
            model.wear_gain(),
            model.mean_speed(),
            dx,
            model.filter(),
            opts,
        )
        .unwrap();
        let (mut sa, mut sb) = (SimulationState::initial(&z0), SimulationState::initial(&z0));
        a.advance(&mut sa, &speeds).unwrap();
        b.advance(&mut sb, &speeds).unwrap();
        assert_eq!(sa, sb);
        assert_ne!(sa.profile, z0);
        assert_eq!(a.pass().mode_count(), m.fit_sections().len());
    }
}

#[test]
fn the_command_line_runs_the_fitted_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = |f: &str| dir.path().join(f).to_str().unwrap().to_string();
    let m = fitted();
    std::fs::write(path("fit.toml"), m.to_toml_string()).unwrap();
    std::fs::write(path("s.txt"), "1.0\n1.05\n0.95\n").unwrap();
    let run = |args: &[&str]| {
        let out = Command::new(BIN).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let (fit, sp, o, s) = (
        path("fit.toml"),
        path("s.txt"),
        path("o.csv"),
        path("o.json"),
    );
    run(&[
        "simulate",
        "--model",
        &fit,
        "--profile",
        "sine",
        "--wavelength",
        "0.05",
        "--length",
        "0.6",
        "--dx",
        "2e-4",
        "--speeds-file",
        &sp,
        "--out",
        &o,
        "--summary",
        &s,
    ]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    assert_eq!(summary["model_form"], "sections");
    assert_eq!(summary["contact_filter"], "hertz");
    // The fast filtered pass where the CPU has AVX2 and FMA (the
    // reference's bits), else the reference.
    let kernel = summary["kernel"].as_str().unwrap();
    assert!(
        ["reference", "filtered-avx2", "filtered-avx512"].contains(&kernel),
        "{kernel}"
    );
    assert_eq!(summary["model_terms"], m.fit_sections().len());
    // The CSV holds the library's profile (round-trip formatting).
    let grid = Grid::from_length(0.6, 2e-4).unwrap();
    let z0 = profile::sine(grid, 1e-6, 0.05).unwrap();
    let lib = simulate(
        &m,
        2e-4,
        &z0,
        &[1.0, 1.05, 0.95],
        &SimulationOptions::default(),
    )
    .unwrap();
    let csv = std::fs::read_to_string(&o).unwrap();
    let z: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(z, lib.profile);
    let out = run(&[
        "analytic",
        "--model",
        &fit,
        "--contact-filter",
        "none",
        "--profile",
        "sine",
        "--wavelength",
        "0.05",
        "--amplitude",
        "1e-6",
        "--speeds-file",
        &sp,
        "--x",
        "0.3,0.45",
    ]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["model_form"], "sections");
    assert_eq!(json["contact_filter"], "none");
    let init = InitialProfile::Sine {
        amplitude: 1e-6,
        wavelength: 0.05,
    };
    let lib = AnalyticSolution::with_options(
        &without_filter(&m),
        &[1.0, 1.05, 0.95],
        init,
        AnalyticOptions::default(),
    )
    .unwrap()
    .profile_at(&[0.3, 0.45])
    .unwrap();
    let z: Vec<f64> = json["z"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(z, lib.z);
}
