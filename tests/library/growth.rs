//! The paper's trends and the physical identities of the growth analysis,
//! on the issue-2 example model (Table-1-like: the 297.53 Hz wheel-on-contact
//! mode with zeta 0.0021 and a 5095.9 Hz rail mode), K_b = 2e-7 per pass.

use corrugation::growth::{
    GrowthOptions, ModeCoupling, SpreadMeasure, accelerated_wear_error, damping_study,
    grind_interval_factor, growth_rate, sweep, sweep_at,
};
use corrugation::pass::PassTransfer;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use corrugation::{ModalModel, ModalModelParts, Mode};
use proptest::prelude::*;
use std::f64::consts::TAU;

fn example(kb: f64) -> ModalModel {
    ModalModel::example(kb)
}

/// One physical mode (K_c / w^2 = 1: a free wheel mass on the contact spring).
fn one_mode(freq_hz: f64, zeta: f64, kb: f64) -> ModalModel {
    let w = TAU * freq_hz;
    let kc = 1.254e9;
    // K_c = (k_c / m)(1 - p)^2 = w^2 with p = 0.
    ModalModel::from_parts(ModalModelParts {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: kc,
        wheel_load: None,
        wear_gain: kb,
        wear_acceleration: 1.0,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
        modes: vec![Mode {
            frequency_hz: freq_hz,
            damping_ratio: zeta,
            modal_mass: kc / (w * w),
            wheel_participation: 0.0,
        }],
    })
    .unwrap()
}

fn g(model: &ModalModel, family: Family, spread: Spread) -> corrugation::growth::GrowthResult {
    let d = SpeedDistribution::symmetric(family, spread).unwrap();
    growth_rate(model, &d, &GrowthOptions::default()).unwrap()
}

#[test]
fn doubling_the_std_roughly_halves_the_growth_rate() {
    // The paper: 2 % -> 4 % (and 4 % -> 8 %) takes about twice the passes.
    // In the sigma >> zeta regime G_r ~ 1 / sigma (docs/model.md, "Results on the
    // Table-1-like example model"), so the
    // ratio tends to 2 from below as sigma / zeta grows; accept 1.6-2.4.
    let m = example(2e-7);
    let r2 = g(&m, Family::Normal, Spread::Std(0.02)).growth_rate;
    let r4 = g(&m, Family::Normal, Spread::Std(0.04)).growth_rate;
    let r8 = g(&m, Family::Normal, Spread::Std(0.08)).growth_rate;
    for (name, ratio) in [("2/4", r2 / r4), ("4/8", r4 / r8)] {
        assert!((1.6..=2.4).contains(&ratio), "G_r({name}) ratio {ratio}");
    }
    // And the number of passes (1 / ln(1 + G_r)) ratio is the same to 1e-5.
    let passes = |r: f64| 1.0 / r.ln_1p();
    assert!((passes(r4) / passes(r2) - r2 / r4).abs() < 1e-5);
}

#[test]
fn triangular_reduces_most_and_uniform_least_at_matched_variance_and_width() {
    let m = example(2e-7);
    for spread in [
        Spread::Std(0.02),
        Spread::Std(0.05),
        Spread::Width95(0.08),
        Spread::Width95(0.2),
    ] {
        let n = g(&m, Family::Normal, spread).growth_rate;
        let u = g(&m, Family::Uniform, spread).growth_rate;
        let t = g(&m, Family::Triangular, spread).growth_rate;
        assert!(
            t < n && n < u,
            "{spread:?}: tri {t:e} normal {n:e} uniform {u:e}"
        );
    }
}

#[test]
fn five_times_damping_and_5_percent_std_gives_grind_factor_about_3() {
    // The paper: "approximately three"; a one-mode toy calculation of eq (13)
    // gives 3.6-3.8 (docs/readings.md). Accept 2.5-4.
    let m = example(2e-7).with_damping_scale(5.0).unwrap();
    let base = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    let r = g(&m, Family::Normal, Spread::Std(0.05));
    let f = grind_interval_factor(base.log_gain_peak, r.log_gain_peak)
        .factor
        .unwrap();
    assert!((2.5..=4.0).contains(&f), "grind-interval factor {f}");
    // Nominal damping gives a much larger factor (fig 13: damping makes the
    // speed spread less effective).
    let m1 = example(2e-7);
    let b1 = growth_rate(&m1, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    let r1 = g(&m1, Family::Normal, Spread::Std(0.05));
    let f1 = b1.log_gain_peak / r1.log_gain_peak;
    assert!(f1 > 2.0 * f, "{f1} vs {f}");
}

#[test]
fn growth_peak_side_follows_the_sign_of_the_wear_gain() {
    // K_b > 0 (docs/model.md, "The sign of the wear gain": c < 0, creepage
    // falls with load): the peak
    // is above the 297.53 Hz resonance; K_b < 0 puts it below. For a 5 %
    // spread docs/model.md quotes 317.8 Hz and about 278 Hz.
    let res = 297.53;
    for (kb, above) in [(2e-7, true), (-2e-7, false)] {
        let m = example(kb);
        let c = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
        let n = g(&m, Family::Normal, Spread::Std(0.05));
        for (what, f) in [
            ("constant", c.peak_frequency_hz),
            ("5 %", n.peak_frequency_hz),
        ] {
            assert_eq!(f > res, above, "K_b {kb}, {what}: peak at {f} Hz");
        }
        let expect = if above { 318.0 } else { 278.0 };
        assert!(
            (n.peak_frequency_hz - expect).abs() < 5.0,
            "K_b {kb}: {}",
            n.peak_frequency_hz
        );
        // Both signs grow at nearly the same rate (docs/model.md, "The sign of
        // the wear gain"): within 15 %.
        let other = g(&example(-kb), Family::Normal, Spread::Std(0.05)).growth_rate;
        assert!((n.growth_rate / other - 1.0).abs() < 0.15);
    }
}

#[test]
fn constant_speed_growth_matches_the_one_mode_closed_form() {
    // G_r(0) ~ K_b (1 + K_c / (4 zeta w^2)) to first order in K_b and
    // leading order in zeta; the neglected terms are O(zeta) ~ 0.2-1 %
    // relative, so accept 1.5 %.
    for (f, zeta, kb) in [
        (300.0, 0.0021, 1e-7),
        (150.0, 0.005, -3e-6),
        (800.0, 0.01, 1e-5),
    ] {
        let m = one_mode(f, zeta, kb);
        let r = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
        let closed = kb + kb.abs() / (4.0 * zeta);
        assert!(
            (r.growth_rate / closed - 1.0).abs() < 1.5e-2,
            "{f} Hz zeta {zeta}: {} vs {closed}",
            r.growth_rate
        );
        // And against a direct 1e6-point scan of ln|A(i w; 1)| +- 5 % of f:
        // the scan's step is 1e-7 of f, far below the peak width zeta f.
        let tf = PassTransfer::new(&m);
        let best = (0..=1_000_000)
            .map(|k| tf.log_gain(TAU * f * (0.95 + 0.1 * k as f64 / 1e6), 1.0))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((r.log_gain_peak - best).abs() <= 1e-9 * best.abs());
        assert!(r.log_gain_peak >= best - 1e-15 * best.abs());
    }
}

#[test]
fn a_tiny_spread_is_nearly_constant_speed() {
    // For sigma << zeta the spread changes G_r by O((sigma / zeta)^2):
    // (1e-6 / 0.0021)^2 = 2.3e-7. Accept 1e-5.
    let m = example(2e-7);
    let c = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    for family in [Family::Normal, Family::Uniform, Family::Triangular] {
        let r = g(&m, family, Spread::Std(1e-6));
        assert!(r.growth_rate < c.growth_rate);
        assert!(
            (r.growth_rate / c.growth_rate - 1.0).abs() < 1e-5,
            "{family:?}"
        );
    }
}

#[test]
fn empirical_with_equal_speeds_equals_constant() {
    let m = example(2e-7);
    let observed = SpeedDistribution::empirical_from_speeds(&[80.0; 7]).unwrap();
    let (e, mean) = (observed.distribution(), observed.mean_speed);
    assert_eq!(mean, 80.0);
    let re = growth_rate(&m, &e, &GrowthOptions::default()).unwrap();
    let rc = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    // Same integrand at x = 1 exactly; the search grids differ only in the
    // special points (identical), so the results agree to rounding.
    assert!((re.log_gain_peak - rc.log_gain_peak).abs() <= 1e-14 * rc.log_gain_peak);
    assert!((re.peak_frequency_hz - rc.peak_frequency_hz).abs() < 1e-6);
}

#[test]
fn empirical_of_many_draws_approaches_the_parent_distribution() {
    // The empirical average over N draws of a normal converges to the
    // normal's expectation; with N = 20000 and sigma 4 % the Monte Carlo
    // error of ln g at the peak is ~ sd(ln|A|) / sqrt(N), a few percent of
    // G_r at most. Accept 5 %.
    use rand::SeedableRng;
    let m = example(2e-7);
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.04)).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let speeds: Vec<f64> = d
        .sample_n(&mut rng, 20_000)
        .iter()
        .map(|x| 22.22 * x)
        .collect();
    let e = SpeedDistribution::empirical_from_speeds(&speeds)
        .unwrap()
        .distribution();
    let re = growth_rate(&m, &e, &GrowthOptions::default()).unwrap();
    let rn = growth_rate(&m, &d, &GrowthOptions::default()).unwrap();
    assert!(
        (re.growth_rate / rn.growth_rate - 1.0).abs() < 0.05,
        "{} vs {}",
        re.growth_rate,
        rn.growth_rate
    );
}

#[test]
fn independent_and_exact_agree_to_first_order_in_the_wear_gain() {
    // The independent-mode form differs from the exact one by cross terms
    // K_b^2 K_c1 K_c2 / (D1 D2): the G_r difference must scale as K_b^2.
    // Doubling K_b must multiply the difference by 4 (accept 3.6-4.4: the
    // O(K_b^3) terms are ~K_b Q ~ 1e-3 of it).
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.03)).unwrap();
    let ind = GrowthOptions {
        coupling: ModeCoupling::Independent,
        ..GrowthOptions::default()
    };
    let diff = |kb: f64| {
        let m = example(kb);
        let e = growth_rate(&m, &d, &GrowthOptions::default()).unwrap();
        let i = growth_rate(&m, &d, &ind).unwrap();
        (e.log_gain_peak - i.log_gain_peak, e.log_gain_peak)
    };
    let (d1, g1) = diff(1e-5);
    let (d2, _) = diff(2e-5);
    assert!(d1.abs() < 1e-3 * g1, "first-order agreement: {d1} vs {g1}");
    let ratio = d2 / d1;
    assert!((3.6..=4.4).contains(&ratio), "second-order scaling {ratio}");
    // For one mode the two forms are the same function: identical G_r.
    let m = one_mode(300.0, 0.0021, 1e-5);
    let e = growth_rate(&m, &d, &GrowthOptions::default()).unwrap();
    let i = growth_rate(&m, &d, &ind).unwrap();
    assert!((e.log_gain_peak - i.log_gain_peak).abs() < 1e-12 * e.log_gain_peak);
}

#[test]
fn grind_factor_is_null_where_nothing_grows() {
    // K_b < 0, an overdamped non-physical mode (K_c / w^2 = 1/2): every
    // one-pass gain K_b (1 - Re K_c / D) < K_b / 2 < 0, so G_r < 0.
    let mut m = one_mode(300.0, 1.0, -1e-6).into_parts();
    m.modes[0].modal_mass *= 2.0;
    let m = ModalModel::from_parts(m).unwrap();
    let r = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    assert!(r.growth_rate < 0.0, "{}", r.growth_rate);
    assert!(r.peak_at_search_edge);
    // The supremum is the w -> infinity limit ln(1 + K_b) or the static
    // ln|A(0)| = ln(1 + K_b / 2) here; K_b < 0 makes the static one larger.
    assert!((r.log_gain_peak - (-0.5e-6f64).ln_1p()).abs() < 1e-15);
    let f = grind_interval_factor(1e-5, r.log_gain_peak);
    assert_eq!(f.factor, None);
    assert!(f.reason.unwrap().contains("unbounded"));
    let f = grind_interval_factor(r.log_gain_peak, 1e-5);
    assert_eq!(f.factor, None);
    assert!(f.reason.unwrap().contains("constant speed"));
    assert_eq!(grind_interval_factor(2e-5, 1e-5).factor, Some(2.0));
}

#[test]
fn accelerated_wear_error_exact_and_paper_estimate() {
    // Real model K_b = 2e-7, F = 1000, n = 100,000 real passes (fig 7).
    let m = example(2e-7);
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.02)).unwrap();
    let opts = GrowthOptions::default();
    let e = accelerated_wear_error(&m, &d, 1000.0, 1e5, &opts).unwrap();
    // Independent recomputation of the exact error from two growth rates.
    let g1 = growth_rate(&m, &d, &opts).unwrap();
    let gf = growth_rate(&m.accelerated(1000.0).unwrap(), &d, &opts).unwrap();
    let exact = 1e5 * (g1.log_gain_peak - gf.log_gain_peak / 1000.0);
    assert!((e.exact_log_error - exact).abs() <= 1e-9 * exact.abs());
    // Eq (36) from its formula.
    let paper = 100.0 * (1e5 / 2.0) * 999.0 * g1.growth_rate.powi(2);
    assert!((e.paper_estimate_percent - paper).abs() <= 1e-12 * paper);
    // The per-pass peak gains are accurate to ~1e-12 relative (see the
    // reference tests), so the exact error is resolved: it is far below the
    // paper's estimate here (docs/model.md, "What is computed": eq (36)
    // overstates it 7.5-50x).
    println!(
        "eq36 {:.4} %, exact {:.5} % (ratio {:.1})",
        e.paper_estimate_percent,
        e.exact_percent,
        e.paper_estimate_percent / e.exact_percent.abs()
    );
    assert!(e.exact_percent.abs() < e.paper_estimate_percent / 5.0);
    // Per real pass: the accelerated model's G_r per real pass is close to
    // the real model's (that is the point of the shortcut).
    assert!((gf.growth_rate_per_real_pass / g1.growth_rate - 1.0).abs() < 1e-2);
    // A factor that makes F K_b comparable to the resonance sharpness is refused.
    assert!(accelerated_wear_error(&m, &d, 1e4, 1e5, &opts).is_err());
}

#[test]
fn sweep_is_monotone_deterministic_and_starts_at_the_baseline() {
    let m = example(2e-7);
    let opts = GrowthOptions::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| sweep(&m, Family::Normal, SpreadMeasure::Std, 0.1, 21, &opts).unwrap());
    let many = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| sweep(&m, Family::Normal, SpreadMeasure::Std, 0.1, 21, &opts).unwrap());
    assert_eq!(one, many, "thread count changed the sweep");
    let s = one;
    assert_eq!(s.std.len(), 21);
    assert_eq!(s.std[0], 0.0);
    assert_eq!(s.std[20], 0.1);
    assert_eq!(s.growth_rate[0], s.baseline.growth_rate);
    assert_eq!(s.grind_interval_factor[0], Some(1.0));
    for k in 1..21 {
        assert!(
            s.growth_rate[k] < s.growth_rate[k - 1],
            "not decreasing at {k}"
        );
    }
    // Against variance and 95 % width: the abscissa is exact and the std
    // follows from the table of speed.rs.
    let v = sweep(
        &m,
        Family::Uniform,
        SpreadMeasure::Variance,
        0.0025,
        3,
        &opts,
    )
    .unwrap();
    assert!((v.std[2] - 0.05).abs() < 1e-15);
    let w = sweep_at(
        &m,
        Family::Triangular,
        SpreadMeasure::Width95,
        &[0.19],
        &opts,
    )
    .unwrap();
    assert!((w.std[0] - 0.19 / 3.804).abs() < 1e-3 * 0.05);
}

#[test]
fn damping_study_raises_growth_at_zero_spread_order() {
    // More damping: lower constant-speed growth (fig 12) and smaller grind
    // factor at a given spread (fig 13).
    let m = example(2e-7);
    let s = damping_study(
        &m,
        Family::Normal,
        SpreadMeasure::Std,
        &[1.0, 2.0, 5.0],
        0.08,
        3,
        &GrowthOptions::default(),
    )
    .unwrap();
    assert!(s[0].baseline.growth_rate > s[1].baseline.growth_rate);
    assert!(s[1].baseline.growth_rate > s[2].baseline.growth_rate);
    let f = |k: usize| s[k].grind_interval_factor[2].unwrap();
    assert!(f(0) > f(1) && f(1) > f(2), "{} {} {}", f(0), f(1), f(2));
}

#[test]
fn accelerated_model_reports_per_real_pass() {
    let m = example(2e-7).accelerated(1000.0).unwrap();
    let r = growth_rate(&m, &SpeedDistribution::Constant, &GrowthOptions::default()).unwrap();
    assert_eq!(r.wear_acceleration, 1000.0);
    assert!((r.growth_rate_per_real_pass - (r.log_gain_peak / 1000.0).exp_m1()).abs() < 1e-20);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// G_r decreases with the std of a normal spread, for random one- and
    /// two-mode physical models.
    #[test]
    fn growth_decreases_with_std(
        f1 in 100.0f64..1000.0,
        zeta in 0.001f64..0.05,
        kb in prop_oneof![1e-8f64..1e-5, -1e-5f64..-1e-8],
        s in 0.005f64..0.1,
        second in proptest::bool::ANY,
    ) {
        let mut m = one_mode(f1, zeta, kb).into_parts();
        if second {
            // A stiff second mode far above, taking 1 % of the static force.
            m.modes[0].modal_mass /= 0.99;
            let w2 = TAU * 12.0 * f1;
            m.modes.push(Mode {
                frequency_hz: 12.0 * f1,
                damping_ratio: 0.02,
                modal_mass: m.contact_stiffness / (0.01 * w2 * w2),
                wheel_participation: 0.0,
            });
        }
        let m = ModalModel::from_parts(m).unwrap();
        let opts = GrowthOptions::default();
        let c = growth_rate(&m, &SpeedDistribution::Constant, &opts).unwrap();
        let a = growth_rate(&m, &SpeedDistribution::Normal { std: s }, &opts).unwrap();
        let b = growth_rate(&m, &SpeedDistribution::Normal { std: 1.5 * s }, &opts).unwrap();
        prop_assert!(c.growth_rate > a.growth_rate);
        prop_assert!(a.growth_rate > b.growth_rate);
    }

    /// Scaling every natural frequency by c (and the modal masses by 1/c^2,
    /// so K_ci / w_i^2 is fixed) scales the peak frequency by c and leaves
    /// G_r unchanged: the search has no absolute frequency scale. Changing
    /// the mean speed only scales the wavelength.
    #[test]
    fn frequency_scale_invariance(c in 0.2f64..5.0, v in 5.0f64..80.0, s in 0.0f64..0.08) {
        let m = example(2e-7);
        let mut scaled = m.clone().into_parts();
        scaled.mean_speed = v;
        for mode in &mut scaled.modes {
            mode.frequency_hz *= c;
            mode.modal_mass /= c * c;
        }
        let scaled = ModalModel::from_parts(scaled).unwrap();
        let d = SpeedDistribution::symmetric(Family::Triangular, Spread::Std(s)).unwrap();
        let opts = GrowthOptions::default();
        let a = growth_rate(&m, &d, &opts).unwrap();
        let b = growth_rate(&scaled, &d, &opts).unwrap();
        // Tolerances: ln g at the peak is flat to second order in the peak
        // location, and each is good to ~1e-10 relative.
        prop_assert!((a.log_gain_peak / b.log_gain_peak - 1.0).abs() < 1e-8);
        prop_assert!((b.peak_frequency_hz / (c * a.peak_frequency_hz) - 1.0).abs() < 1e-5);
        prop_assert!((b.peak_wavelength_m - v / b.peak_frequency_hz).abs() < 1e-12);
    }
}

#[test]
fn paper_trends_on_the_table1_preset() {
    // The issue asks for the trends on the `table1` preset (the physical
    // derivation of Table 1, real passes). Same bands as above.
    let m = corrugation::physical::table1_model();
    let opts = GrowthOptions::default();
    let base = growth_rate(&m, &SpeedDistribution::Constant, &opts).unwrap();
    // The dominant peak is near 300 Hz, about 74 mm at 22.22 m/s.
    assert!(
        (280.0..320.0).contains(&base.peak_frequency_hz),
        "{}",
        base.peak_frequency_hz
    );
    let r = |s: f64| g(&m, Family::Normal, Spread::Std(s)).growth_rate;
    let (r2, r4, r8) = (r(0.02), r(0.04), r(0.08));
    assert!((1.6..=2.4).contains(&(r2 / r4)), "{}", r2 / r4);
    assert!((1.6..=2.4).contains(&(r4 / r8)), "{}", r4 / r8);
    for spread in [Spread::Std(0.05), Spread::Width95(0.2)] {
        let n = g(&m, Family::Normal, spread).growth_rate;
        let u = g(&m, Family::Uniform, spread).growth_rate;
        let t = g(&m, Family::Triangular, spread).growth_rate;
        assert!(t < n && n < u, "{spread:?}: {t:e} {n:e} {u:e}");
    }
    let m5 = m.with_damping_scale(5.0).unwrap();
    let b5 = growth_rate(&m5, &SpeedDistribution::Constant, &opts).unwrap();
    let r5 = g(&m5, Family::Normal, Spread::Std(0.05));
    let f = b5.log_gain_peak / r5.log_gain_peak;
    println!(
        "table1: G_r(0) {:e} at {} Hz; 2/4 {} 4/8 {}; f(5x, 5 %) {f}",
        base.growth_rate,
        base.peak_frequency_hz,
        r2 / r4,
        r4 / r8
    );
    assert!((2.5..=4.0).contains(&f), "{f}");
}
