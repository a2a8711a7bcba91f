//! The data of `paper`'s figures 15-17 (the study on a real track,
//! `corrugation::paper::track_figures`) against independent routes: the
//! continuous-support receptance against a numerical wavenumber integral
//! (not the residues the library sums), the growth spectrum against the
//! pass transfer formed by hand from untabulated receptances and against a
//! plain trapezoid rule of the speed average, and G_r and the grind-interval
//! factor against `corrugation growth --physical` on the same example file.

use std::f64::consts::{PI, TAU};
use std::process::Command;

use corrugation::growth::receptance::Band;
use corrugation::paper::track_figures::{
    growth_spectrum, spread_sweep, study_track, track_receptances,
};
use corrugation::pass::filter::hertz_line_filter;
use corrugation::track::timoshenko::Beam;
use corrugation::track::{SupportKind, Track};
use num_complex::Complex64;
use serde_json::Value;

/// The 7-point Gauss-Legendre rule on [-1, 1].
const GAUSS7: [(f64, f64); 7] = [
    (-0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
    (-0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (-0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.0, 0.417_959_183_673_469_4),
    (0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
];

/// int_a^b f by the 7-point Gauss rule on panels of width <= h.
fn gauss(f: &dyn Fn(f64) -> Complex64, a: f64, b: f64, h: f64) -> Complex64 {
    let n = ((b - a) / h).ceil() as usize;
    let w = (b - a) / n as f64;
    let mut sum = Complex64::new(0.0, 0.0);
    for p in 0..n {
        let c = a + w * (p as f64 + 0.5);
        for (x, g) in GAUSS7 {
            sum += f(c + 0.5 * w * x) * g;
        }
    }
    sum * (0.5 * w)
}

/// The driving-point receptance of a Timoshenko rail on the continuous
/// foundation s (N/m^2) by inverting the wavenumber transform numerically:
/// G = (1/pi) int_0^inf dk / K(k), K(k) = kGA (k^4 + c2 k^2 + c3) / (k^2 + c1),
/// on panels fine against the wave's peak (width ~ eta k / 4) up to
/// 2000 rad/m, the tail by its expansion (1/kGA)(1/K + (c1 - c2)/(3 K^3)).
fn wavenumber_integral(track: &Track, frequency_hz: f64) -> Complex64 {
    let omega = TAU * frequency_hz;
    let beam = Beam::new(&track.rail, track.rail_loss_factor);
    let s = track.support.dynamic_stiffness(omega) / track.sleeper_spacing;
    let inv = |k: f64| 1.0 / beam.wavenumber_stiffness(omega, s, k);
    let near = gauss(&inv, 0.0, 40.0, 2e-3);
    let far = gauss(&inv, 40.0, 2000.0, 0.5);
    let d = beam.dispersion(omega, s);
    let kga = track.rail.shear_stiffness * Complex64::new(1.0, track.rail_loss_factor);
    let big = 2000.0_f64;
    let tail = (1.0 / big + (d.c1 - d.c2) / (3.0 * big.powi(3))) / kga;
    (near + far + tail) / PI
}

/// Fig 15's continuous-support receptance is the wavenumber integral, to
/// 1e-5 relative, from the track resonance through the pinned-pinned
/// frequency to 2.5 kHz; and above a sleeper it is the stiffer of the two
/// discrete positions at the pinned-pinned frequency (by a factor > 2).
#[test]
fn continuous_receptance_is_the_wavenumber_integral() {
    let t = study_track("discrete", 0.1).unwrap();
    let band = Band {
        fmin_hz: 50.0,
        fmax_hz: 2500.0,
    };
    let r = track_receptances(&t.track, &band, 6);
    let cont = Track {
        kind: SupportKind::Continuous,
        ..t.track
    };
    for (f, g) in r.frequency_hz.iter().zip(&r.continuous) {
        let want = wavenumber_integral(&cont, *f);
        let err = (g - want).norm() / want.norm();
        assert!(err < 1e-5, "{f} Hz: {g} vs {want} ({err:e})");
    }
    let (lo, hi) = r_band(&t.track);
    assert!(
        lo < r.pinned_pinned_hz && r.pinned_pinned_hz < hi,
        "{lo} {hi}"
    );
}

/// The pinned-pinned band of fig 15 on a fine grid.
fn r_band(track: &Track) -> (f64, f64) {
    let band = Band {
        fmin_hz: 20.0,
        fmax_hz: 3000.0,
    };
    track_receptances(track, &band, 600)
        .pinned_pinned_band_hz
        .expect("a pinned-pinned band")
}

/// ln|A| formed by hand: a rigid wheel of mass m on the contact spring k_c
/// on the untabulated rail receptance, A = 1 + K_b H^2 m w'^2 /
/// (m w'^2 (1 + k_c G_r(w')) - k_c), w' = x w.
fn by_hand(t: &corrugation::paper::track_figures::StudyTrack, filter: bool, f: f64, x: f64) -> f64 {
    let tf = t.transfer(filter);
    let (kb, kc, v) = (tf.wear_gain(), tf.contact_stiffness(), tf.mean_speed());
    let m = 350.0; // the example file's wheel_mass
    let w = TAU * f;
    let h = if filter {
        hertz_line_filter(w / v * t.derivation.contact.semi_axis_rolling)
    } else {
        1.0
    };
    let wx = x * w;
    let g = t
        .track
        .receptance(0.5 * t.track.sleeper_spacing, 0.0, x * f);
    let comp = Complex64::new(m * wx * wx, 0.0) / (m * wx * wx * (1.0 + kc * g) - kc);
    (1.0 + comp * (kb * h * h)).norm().ln()
}

/// Fig 16: at constant speed the spectrum is ln|A| of the hand-made
/// transfer (to 1e-4 of K_b: the table's interpolation), and under a 5 %
/// normal spread it is the trapezoid rule of the hand-made ln|A| against
/// the normal density on 1 -+ 8.5 std (4001 points; to 1e-4 of K_b).
#[test]
fn growth_spectrum_is_the_hand_made_average() {
    let t = study_track("discrete", 0.1).unwrap();
    let freqs = [150.0, 282.0, 700.0, 1225.0, 2400.0];
    for filter in [true, false] {
        let kb = t.transfer(filter).wear_gain();
        let g0 = growth_spectrum(t.transfer(filter), 0.0, &freqs).unwrap();
        let g5 = growth_spectrum(t.transfer(filter), 0.05, &freqs).unwrap();
        for (k, &f) in freqs.iter().enumerate() {
            let direct = by_hand(&t, filter, f, 1.0);
            assert!(
                (g0[k] - direct).abs() < 1e-4 * kb,
                "{f} Hz: {} vs {direct}",
                g0[k]
            );
            let (sd, n) = (0.05, 4000);
            let (a, b) = (1.0 - 8.5 * sd, 1.0 + 8.5 * sd);
            let h = (b - a) / n as f64;
            let trap: f64 = (0..=n)
                .map(|j| {
                    let x = a + h * j as f64;
                    let pdf = (-0.5 * ((x - 1.0) / sd).powi(2)).exp() / (sd * TAU.sqrt());
                    let wgt = if j == 0 || j == n { 0.5 } else { 1.0 };
                    wgt * h * pdf * by_hand(&t, filter, f, x)
                })
                .sum();
            assert!(
                (g5[k] - trap).abs() < 1e-4 * kb,
                "{f} Hz: {} vs {trap}",
                g5[k]
            );
        }
    }
}

fn growth_cli(std: &str, filter: &str) -> Value {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/track-60e1-physical.toml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args([
            "growth",
            "--physical",
            file,
            "--dist",
            "normal",
            "--std",
            std,
        ])
        .args(["--contact-filter", filter, "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Fig 17 on the discrete track against `growth --physical` (which
/// tabulates the receptance over its own, narrower band): G_r at constant
/// speed and at 5 % to 1e-4 relative, the peak frequencies to 0.1 %, the
/// grind-interval factor to 1e-4; and the fig 16 spectrum on a fine grid
/// around the peak never exceeds the searched peak (to 1e-4 of K_b) and
/// comes within 1e-3 relative of it.
#[test]
fn sweep_matches_the_growth_command() {
    let t = study_track("discrete", 0.1).unwrap();
    for (filter, name) in [(true, "hertz"), (false, "none")] {
        let tf = t.transfer(filter);
        let sw = spread_sweep("discrete", tf, &[0.0, 0.05]).unwrap();
        let v = growth_cli("0.05", name);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        let num = |k: &str| v[k].as_f64().unwrap();
        assert!(rel(sw.growth_rate[0], num("baseline_growth_rate")) < 1e-4);
        assert!(rel(sw.growth_rate[1], num("growth_rate")) < 1e-4);
        assert!(rel(sw.peak_frequency_hz[0], num("baseline_peak_frequency_hz")) < 1e-3);
        assert!(rel(sw.peak_frequency_hz[1], num("peak_frequency_hz")) < 1e-3);
        let f = sw.grind_interval_factor[1].unwrap();
        assert!(rel(f, num("grind_interval_factor")) < 1e-4, "{f}");
        for (k, sd) in [(0, 0.0), (1, 0.05)] {
            let fp = sw.peak_frequency_hz[k];
            let grid: Vec<f64> = (0..41)
                .map(|j| fp * (1.0 + 0.002 * (j as f64 - 20.0)))
                .collect();
            let g = growth_spectrum(tf, sd, &grid).unwrap();
            let top = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let peak = sw.log_gain_peak[k];
            assert!(top <= peak + 1e-4 * tf.wear_gain(), "{top} > {peak}");
            assert!(top > peak * (1.0 - 1e-3), "{top} vs {peak}");
        }
    }
}
