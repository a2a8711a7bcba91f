//! Library checks of the site forecast and the input parsers (issue 7).

use corrugation::formats::{
    SpeedUnit, parse_limit_spectrum, parse_roughness_profile as parse_profile, parse_speed_log,
};
use corrugation::roughness::{LineSpectrum, Profile, ThirdOctaveBand, level_db};
use corrugation::site::*;
use std::f64::consts::TAU;

fn sinusoid(n: usize, dx: f64, periods: usize, amp: f64) -> Profile {
    // Exactly periodic over N dx with the last sample at (N - 1) dx: the
    // chord z(0) -> z(end) is removed by the analysis, so use a cosine
    // shifted to make z(0) = z(end) (phase chosen so both are equal):
    // z_j = a cos(2 pi p (j + 1/2) / N) gives z_0 = z_{N-1}.
    let x: Vec<f64> = (0..n).map(|j| j as f64 * dx).collect();
    let z: Vec<f64> = (0..n)
        .map(|j| amp * (TAU * periods as f64 * (j as f64 + 0.5) / n as f64).cos())
        .collect();
    Profile::from_samples(&x, &z).unwrap()
}

#[test]
fn constant_rate_grows_levels_and_depth_exactly() {
    let (n, dx, periods, amp) = (4000, 1e-3, 57, 3e-6); // lambda = 70.18 mm
    let prof = sinusoid(n, dx, periods, amp);
    let spec = LineSpectrum::of(&prof);
    let r0 = 2.5e-6; // ln g per pass, the same at every frequency
    let g = LineGrowth::new(&spec, 0.005, 22.0, 1e-3, &|_| r0);
    let band = ThirdOctaveBand::nearest(0.063).unwrap();
    assert!(band.contains(4.0 / periods as f64));
    let l0 = g.band_level(&band, 0.0);
    // rms a / sqrt 2 exactly (z_0 = z_end, so the chord is flat): 1e-9 dB.
    assert!((l0 - level_db(amp * amp / 2.0)).abs() < 1e-9, "{l0}");
    for passes in [1e4, 3e5, 1e6] {
        // L(n) = L(0) + 20 log10(e) n r0: exact for a constant rate (the
        // power mean of a constant is the constant); 1e-9 dB of rounding.
        let expect = l0 + 20.0 * std::f64::consts::LOG10_E * passes * r0;
        assert!((g.band_level(&band, passes) - expect).abs() < 1e-9);
        // Depth of a single sinusoid: 2 a e^{n r0} (the sampled cosine
        // reaches +-a cos(pi p / N) at worst: 1 - 1e-3 relative here).
        let d = g.depth(0.01, 0.1, passes);
        let exact = 2.0 * amp * (passes * r0).exp();
        assert!((d / exact - 1.0).abs() < 1e-3, "{d} vs {exact}");
    }
    // Time to a depth limit of 5 times the present depth: n* = ln 5 / r0.
    let d0 = g.depth(0.01, 0.1, 0.0);
    let c = first_crossing(&|k| g.depth(0.01, 0.1, k), 5.0 * d0, 1e8);
    let nstar = (5f64).ln() / r0;
    match c {
        Crossing::After(k) => assert!((k - nstar.ceil()).abs() <= 1.0, "{k} vs {nstar}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        first_crossing(&|k| g.depth(0.01, 0.1, k), 0.5 * d0, 1e8),
        Crossing::Already
    );
    assert_eq!(
        first_crossing(&|k| g.depth(0.01, 0.1, k), 5.0 * d0, 1e5),
        Crossing::NotWithin(1e5)
    );
}

#[test]
fn power_mean_over_a_bin_matches_the_closed_form() {
    // ln g linear in wavenumber across a line's bin: r = a + b (kappa - kappa_k).
    // The mean of exp(2 n r) over the bin [kappa_k -+ h] is
    // e^{2 n a} sinh(c) / c, c = 2 n b h; the midpoint rule with m points
    // errs by ~ c^2 / (24 m^2) relative (c = 1 here, m >= 3 -> < 5e-3; with
    // the step 1e-4 m is ~ 60 at line 57 -> < 1.2e-5).
    let prof = sinusoid(4000, 1e-3, 57, 3e-6);
    let spec = LineSpectrum::of(&prof);
    let speed = 22.0;
    let kappa = TAU * 57.0 / spec.length();
    let h = 0.5 * TAU / spec.length();
    let (a, passes) = (1e-6, 4e5);
    let b = 1.0 / (2.0 * passes * h);
    let g = LineGrowth::new(&spec, 0.005, speed, 1e-4, &|w| a + b * (w / speed - kappa));
    let c = 2.0 * passes * b * h;
    let exact = 2.0 * passes * a + (c.sinh() / c).ln();
    let got = g.log_power_factor(57, passes);
    assert!((got - exact).abs() < 2e-5, "{got} vs {exact}");
}

#[test]
fn speed_logs_parse_with_units_and_refuse_bad_rows() {
    let v = parse_speed_log("# c\npass,speed_kmh\n1,72\n2,90\n", None).unwrap();
    assert_eq!(v, vec![20.0, 25.0]);
    let v = parse_speed_log("speed\n20\n25\n", Some(SpeedUnit::Ms)).unwrap();
    assert_eq!(v, vec![20.0, 25.0]);
    let e = parse_speed_log("speed_kmh\n72\n-3\n", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3"), "{e}");
    let e = parse_speed_log("speed_kmh\n72\nfast\n", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3") && e.contains("fast"), "{e}");
    let e = parse_speed_log("velocity\n72\n", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no column named speed"), "{e}");
    assert!(parse_speed_log("speed_kmh\n72\n", Some(SpeedUnit::Ms)).is_err());
    assert!(
        parse_speed_log("speed_kmh\n72\n", None).is_err(),
        "one speed is not a log"
    );
}

#[test]
fn limit_spectra_name_standard_bands() {
    let l = parse_limit_spectrum("wavelength_mm,level_db\n63,10\n31.5,5\n").unwrap();
    assert_eq!(l[0].0.index, -12);
    assert_eq!(l[1].0.index, -15);
    assert!(parse_limit_spectrum("wavelength_mm,level_db\n35,10\n").is_err());
    assert!(parse_limit_spectrum("wavelength_mm,level_db\n63,10\n63,11\n").is_err());
    let p = parse_profile("x_mm,z_um\n0,1\n1,2\n")
        .unwrap_err()
        .to_string();
    assert!(p.contains("64"), "{p}");
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

        /// A whole number of periods of any sinusoid lands in the band that
        /// contains its wavelength with level 20 log10(a / sqrt 2 / 1 um),
        /// to 1e-9 dB (no leakage: z_0 = z_end, see `sinusoid`).
        #[test]
        fn sinusoid_levels(periods in 20usize..600, amp_um in 0.01f64..100.0) {
            let prof = sinusoid(4096, 1e-3, periods, amp_um * 1e-6);
            let spec = LineSpectrum::of(&prof);
            let lambda = spec.length() / periods as f64;
            let band = (-30..=3).map(ThirdOctaveBand::new).find(|b| b.contains(lambda)).unwrap();
            let l = level_db(spec.band_mean_square(&band));
            let expect = 20.0 * (amp_um / 2f64.sqrt()).log10();
            prop_assert!((l - expect).abs() < 1e-9, "{} vs {}", l, expect);
        }

        /// The parsers never panic on arbitrary text; they return a value
        /// or an error.
        #[test]
        fn parsers_do_not_panic(text in "\\PC{0,200}") {
            let _ = parse_speed_log(&text, None);
            let _ = parse_profile(&text);
            let _ = parse_limit_spectrum(&text);
            let with_header = format!("speed_kmh,x_m,z_um,wavelength_mm,level_db\n{text}");
            let _ = parse_speed_log(&with_header, None);
            let _ = parse_profile(&with_header);
            let _ = parse_limit_spectrum(&with_header);
        }
    }
}

#[test]
fn site_inputs_are_checked_before_any_growth_is_computed() {
    // A limit needs a profile; a profile must resolve the depth band and a
    // limit spectrum's bands; equal speeds leave no range around the mean
    // ratio 1 for the optimal policy. Errors name the labelled file.
    let model = corrugation::ModalModel::example(2e-7);
    let speeds = vec![21.0, 22.0, 23.0];
    let mut inputs = SiteInputs::new(model.clone(), speeds.clone(), 1200.0);
    inputs.limit = Some(Limit::Depth(1e-4));
    let e = assess(&inputs).unwrap_err().to_string();
    assert!(e.contains("needs a measured profile"), "{e}");

    inputs.profile = Some(sinusoid(500, 2e-3, 14, 1e-6));
    inputs.depth_band_m = (1e-3, 0.1);
    let e = assess(&inputs).unwrap_err().to_string();
    assert!(e.starts_with("depth band = 1-100 mm: outside"), "{e}");

    inputs.depth_band_m = (0.01, 0.1);
    let far = ThirdOctaveBand::nearest(1.0).unwrap();
    inputs.limit = Some(Limit::Spectrum(vec![(far, 3.0)]));
    inputs.labels.limit_spectrum = "far.csv".into();
    let e = assess(&inputs).unwrap_err().to_string();
    assert_eq!(
        e,
        "far.csv: limit spectrum = 1 band: none of its bands is resolved by the profile"
    );

    let mut same = SiteInputs::new(model, vec![22.0, 22.0], 1200.0);
    same.labels.speeds_log = "same.csv".into();
    let e = assess(&same).unwrap_err().to_string();
    assert!(
        e.starts_with("optimal policy limits (from the observed speed range unless given): min_ratio = 1, max_ratio = 1: need min < 1 < max"),
        "{e}"
    );
    let bad = SiteInputs::new(corrugation::ModalModel::example(2e-7), speeds, 0.0);
    let e = assess(&bad).unwrap_err().to_string();
    assert_eq!(e, "passes_per_day = 0: must be > 0");
}
