//! `site` with a train and the EN 13231-3 bands (issue 22 section 3): a
//! one-wheel train on the example track against the track's own site
//! assessment; the band-limited depths of a pure sine against a direct
//! synthesis (a DFT written here, not the library's FFT); the peaks of the
//! forecast's line samples against the scan; the days to a band's limit
//! against the depth limit of the same band.

use std::path::Path;

use corrugation::ModalModel;
use corrugation::roughness::Profile;
use corrugation::site::{En13231Band, SiteAssessment, SiteFile, SiteInputs, assess};

const SITE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/site/track.toml");

/// The example track site, with `extra` TOML lines; a file named
/// `one.toml` is a one-wheel train.
fn inputs(extra: &str) -> SiteInputs {
    let text = std::fs::read_to_string(SITE).unwrap() + extra;
    let f = SiteFile::from_toml_str(&text)
        .unwrap()
        .relative_to(Path::new(SITE).parent().unwrap());
    f.inputs(Some(Path::new(SITE)), |p: &Path| {
        if p.ends_with("one.toml") {
            Ok("name = \"one wheel\"\n[[wheel]]\noffset = 0.0\n".to_string())
        } else {
            std::fs::read_to_string(p)
        }
    })
    .unwrap()
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b} (rel {rel})"
    );
}

fn keys(v: &serde_json::Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

/// A train of one wheel is the wheel: G_r under the observed speeds within
/// the two error estimates (the train's adds its rail table's), constant
/// speed, the policy and the forecast within 1e-4, the per-band linear
/// limits (the smallest wheel's, here the one) within 1e-9, the days to
/// the limit within 1e-3; the same JSON keys but the train's.
#[test]
fn one_wheel_train_is_the_track_site() {
    let track = assess(&inputs("")).unwrap();
    let train_inputs = inputs("train = \"one.toml\"\n");
    assert!(train_inputs.model.is_train());
    let train = assess(&train_inputs).unwrap();
    let (a, b) = (&track.observed, &train.observed);
    let (la, lb) = (a.growth_rate.ln_1p(), b.growth_rate.ln_1p());
    assert!(
        (la - lb).abs() <= a.error_estimate + b.error_estimate + 1e-6 * la.abs(),
        "{la} vs {lb}"
    );
    assert_eq!(b.growth_rate_per_wheel, Some(b.growth_rate));
    assert!(a.growth_rate_per_wheel.is_none());
    close(
        track.constant_speed.growth_rate,
        train.constant_speed.growth_rate,
        1e-6,
        "constant speed",
    );
    close(
        track.optimal.growth_rate,
        train.optimal.growth_rate,
        1e-4,
        "optimal policy",
    );
    let (fa, fb) = (
        track.forecast.as_ref().unwrap(),
        train.forecast.as_ref().unwrap(),
    );
    for (ra, rb) in fa.observed_db.iter().zip(&fb.observed_db) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).abs() < 1e-4, "{x} vs {y} dB");
        }
    }
    for (x, y) in fa.bands.iter().zip(&fb.bands) {
        close(
            x.linear_limit_amplitude_m.unwrap(),
            y.linear_limit_amplitude_m.unwrap(),
            1e-9,
            "linear limit",
        );
    }
    let days = |s: &SiteAssessment| s.time_to_limit.as_ref().unwrap().observed.days.unwrap();
    close(days(&track), days(&train), 1e-3, "days to the limit");
    assert_eq!(train.wheels, Some(1));
    let (va, vb) = (track.to_value(), train.to_value());
    let mut with_train = keys(&va);
    with_train
        .extend(["train", "train_file", "wheels", "traffic", "traffic_growth"].map(String::from));
    with_train.sort();
    assert_eq!(keys(&vb), with_train);
    let mut observed = keys(&va["observed"]);
    observed.push("growth_rate_per_wheel".into());
    observed.sort();
    assert_eq!(keys(&vb["observed"]), observed);
    assert_eq!(vb["train"]["offsets_m"], serde_json::json!([0.0]));
    assert!(train.notes.iter().any(|n| n.contains("train passes a day")));
}

/// `n` samples at `dx` of a cosine of `periods` periods and amplitude `amp`.
fn sine(n: usize, dx: f64, periods: f64, amp: f64) -> Profile {
    let x: Vec<f64> = (0..n).map(|j| j as f64 * dx).collect();
    let z: Vec<f64> = (0..n)
        .map(|j| amp * (std::f64::consts::TAU * periods * (j as f64 + 0.5) / n as f64).cos())
        .collect();
    Profile::from_samples(&x, &z).unwrap()
}

/// The peak-to-peak (m) of `p` band-limited to wavelengths [lo, hi] (m),
/// directly: end-matched, mean removed, each line's DFT coefficient by its
/// sum, the band's lines summed back.
fn band_limited_depth(p: &Profile, lo: f64, hi: f64) -> f64 {
    let z = &p.heights;
    let n = z.len();
    let l = n as f64 * p.spacing;
    let slope = (z[n - 1] - z[0]) / (n - 1) as f64;
    let e: Vec<f64> = (0..n).map(|j| z[j] - z[0] - slope * j as f64).collect();
    let mean = e.iter().sum::<f64>() / n as f64;
    let (k0, k1) = ((l / hi).ceil() as usize, (l / lo).floor() as usize);
    let tau = std::f64::consts::TAU;
    let lines: Vec<(f64, f64)> = (k0.max(1)..=k1)
        .map(|k| {
            let (mut c, mut s) = (0.0, 0.0);
            for (j, v) in e.iter().enumerate() {
                let t = tau * (k * j) as f64 / n as f64;
                c += (v - mean) * t.cos();
                s += (v - mean) * t.sin();
            }
            (c, s)
        })
        .collect();
    let y: Vec<f64> = (0..n)
        .map(|j| {
            lines
                .iter()
                .enumerate()
                .map(|(i, (c, s))| {
                    let t = tau * ((k0.max(1) + i) * j) as f64 / n as f64;
                    2.0 / n as f64 * (c * t.cos() + s * t.sin())
                })
                .sum()
        })
        .collect();
    let max = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = y.iter().copied().fold(f64::INFINITY, f64::min);
    max - min
}

fn modal_site(profile: Option<Profile>) -> SiteAssessment {
    let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0]
        .iter()
        .map(|v| v / 3.6)
        .collect();
    let mut inputs = SiteInputs::new(ModalModel::example(2e-7), speeds, 1200.0);
    inputs.profile = profile;
    assess(&inputs).unwrap()
}

/// A 10 um cosine of 50 mm wavelength on a 2 m profile (1 mm spacing): its
/// depth now in the 30-100 mm band is that of the sine itself (2 x 10 um
/// to its sampling), ~0 in the 10-30 and 100-300 mm bands, all equal to the
/// direct band-limited synthesis; the 300-1000 mm band is longer than a
/// third of the profile and reported not resolved, its depths null.
#[test]
fn en13231_depths_of_a_sine() {
    let (amp, p) = (10e-6, sine(2000, 1e-3, 40.0, 10e-6));
    let a = modal_site(Some(p.clone()));
    let bands: &[En13231Band] = &a.en13231_bands;
    assert_eq!(bands.len(), 4);
    for b in &bands[..3] {
        let (lo, hi) = (b.band_mm[0] * 1e-3, b.band_mm[1] * 1e-3);
        let direct = band_limited_depth(&p, lo, hi) * 1e3;
        let now = b.observed_peak_to_peak_mm.as_ref().unwrap()[0];
        assert_eq!(b.resolved, Some(true));
        assert!(
            (now - direct).abs() < 1e-9 * amp * 1e3,
            "{:?}: {now} vs {direct}",
            b.band_mm
        );
        assert_eq!(now, b.optimal_peak_to_peak_mm.as_ref().unwrap()[0]);
        let inside = b.band_mm == [30.0, 100.0];
        if inside {
            let samples = p.heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - p.heights.iter().copied().fold(f64::INFINITY, f64::min);
            close(now, samples * 1e3, 1e-9, "sine's depth");
            assert!((now / (2.0 * amp * 1e3) - 1.0).abs() < 2e-3);
        } else {
            assert!(now < 1e-9 * amp * 1e3, "{:?}: {now}", b.band_mm);
        }
    }
    let last = &bands[3];
    assert_eq!(last.resolved, Some(false));
    assert!(last.observed_peak_to_peak_mm.is_none());
    assert!(
        last.note
            .as_ref()
            .unwrap()
            .contains("not resolved by the profile")
    );
    // Without a profile: no depth, but the peaks.
    let none = modal_site(None);
    assert!(none.en13231_bands.iter().all(|b| b.resolved.is_none()
        && b.observed_peak_to_peak_mm.is_none()
        && b.scan_points.is_some()));
}

/// The peak ln g of a band two ways: the largest of the forecast's line
/// samples in the band (with a profile) and a scan at the same step
/// (without): within 1e-3 of the band's largest |ln g|, at wavelengths
/// within 2 % of each other where the peak is interior.
#[test]
fn en13231_peaks_from_lines_and_scan_agree() {
    let with = modal_site(Some(sine(4000, 1e-3, 80.0, 10e-6)));
    let without = modal_site(None);
    for (b, c) in with.en13231_bands.iter().zip(&without.en13231_bands) {
        if b.resolved != Some(true) {
            continue;
        }
        assert!(b.scan_points.is_none() && c.scan_points.is_some());
        for (x, y) in [
            (
                b.observed_peak_log_gain_per_pass,
                c.observed_peak_log_gain_per_pass,
            ),
            (
                b.optimal_peak_log_gain_per_pass,
                c.optimal_peak_log_gain_per_pass,
            ),
        ] {
            assert!(
                (x - y).abs() <= 1e-3 * x.abs().max(y.abs()),
                "{:?}: {x} vs {y}",
                b.band_mm
            );
        }
        close(
            b.observed_peak_wavelength_m,
            c.observed_peak_wavelength_m,
            2e-2,
            "wavelength",
        );
    }
}

/// The days to the 30-100 mm band's EN limit are those of a depth limit
/// on the same band (the site's own time to the limit).
#[test]
fn en13231_limit_days_are_the_depth_limit_of_the_band() {
    let a = assess(&inputs("en13231_limits_mm = [0.02, 0.05, 0.1, 0.15]\n")).unwrap();
    let b = &a.en13231_bands[1];
    assert_eq!(b.limit_mm, Some(0.05));
    let t = a.time_to_limit.as_ref().unwrap();
    // track.toml's limit: 0.05 mm in 10-100 mm; the band here is 30-100.
    let mut same = inputs("");
    same.depth_band_m = (0.03, 0.1);
    let d = assess(&same).unwrap();
    let td = d.time_to_limit.as_ref().unwrap();
    assert_eq!(
        b.observed_limit.as_ref().unwrap().passes,
        td.observed.passes
    );
    assert_eq!(b.optimal_limit.as_ref().unwrap().passes, td.optimal.passes);
    assert!(td.observed.passes.is_some() && t.observed.passes.is_some());
}

mod properties {
    use std::path::Path;

    use corrugation::site::{EN13231_LIMIT_RANGE_MM, SiteFile};
    use proptest::prelude::*;

    /// The site TOML of the example track site with `limits`, read up to
    /// its inputs (the model and logs from the repository).
    fn read(limits: [f64; 4]) -> Result<(), String> {
        let site = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/site/track.toml");
        let mut f = SiteFile::from_toml_str(&std::fs::read_to_string(site).unwrap())
            .unwrap()
            .relative_to(Path::new(site).parent().unwrap());
        f.en13231_limits_mm = Some(limits);
        f.inputs(None, |p: &Path| std::fs::read_to_string(p))
            .map(|i| assert_eq!(i.en13231_limits_m, Some(limits.map(|x| x * 1e-3))))
            .map_err(|e| e.to_string())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

        /// Limits within 0.001-1 mm are taken (to metres); one outside, at
        /// any index, is refused naming that index and its band.
        #[test]
        fn limits_in_range_are_taken_and_others_refused_by_index(
            ok in proptest::array::uniform4(-3.0f64..0.0),
            i in 0usize..4,
            bad in prop_oneof![1.0f64..4.0, -8.0f64..-3.0],
        ) {
            let (lo, hi) = EN13231_LIMIT_RANGE_MM;
            let limits = ok.map(|e| (10f64.powf(e)).clamp(lo, hi));
            prop_assert!(read(limits).is_ok());
            let mut wrong = limits;
            wrong[i] = 10f64.powf(bad);
            let e = read(wrong).unwrap_err();
            let band = corrugation::site::EN13231_BANDS_MM[i];
            let named = format!("en13231_limits_mm[{i}] ({}-{} mm band)", band[0], band[1]);
            prop_assert!(e.contains(&named), "{}", e);
            let slip = if wrong[i] > hi { "micrometres" } else { "metres written" };
            prop_assert!(e.contains(slip), "{}", e);
        }
    }
}
