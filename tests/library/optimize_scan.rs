//! The modes' bounded scan of E[ln|A|] (`PassTransfer::mixture_scan`) and
//! the ranking of a verification grid by it (`scanned_maxima`): the scan
//! against the exact sum pass by pass (`SpeedMixture::expected_log_gain`)
//! within its stated bound, and the ranked maxima against those of the
//! exact scan (`refined_maxima`), bit for bit.

use corrugation::ModalModel;
use corrugation::modal::FilterKind;
use corrugation::optimize::mixture::{
    LocalMax, log_grid_with_seeds, refined_maxima, scanned_maxima,
};
use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits, SpeedMixture};
use corrugation::pass::PassTransfer;
use corrugation::pass::transfer::{SCAN_SERIES_ERROR, SCAN_SERIES_LIMIT};
use proptest::prelude::*;
use std::f64::consts::TAU;
use std::sync::atomic::{AtomicUsize, Ordering};

fn site_model() -> ModalModel {
    ModalModel::from_toml_str(include_str!("../../examples/site/model.toml")).unwrap()
}

/// The example two-mode model with wear gain `kb`, damping ratios scaled
/// by `damping`, the first mode's frequency by `shift` (its modal mass by
/// 1 / shift^2, which keeps its static force) and a Hertz filter of
/// semi-axis `semi_axis` (m) where given.
fn varied(kb: f64, damping: f64, shift: f64, semi_axis: Option<f64>) -> ModalModel {
    let mut p = ModalModel::example(kb).into_parts();
    for m in &mut p.modes {
        m.damping_ratio *= damping;
    }
    p.modes[0].frequency_hz *= shift;
    p.modes[0].modal_mass /= shift * shift;
    if let Some(a) = semi_axis {
        p.contact_filter = Some(FilterKind::Hertz);
        p.contact_semi_axis = Some(a);
    }
    ModalModel::from_parts(p).unwrap()
}

/// Checks every value of the scan against the exact sum in node order:
/// within its bound, and the bound no looser than 1e-12 of sum |v g| (the
/// series' 4 eps plus the rounding of n terms); returns how many values
/// took the series for some node (|u| <= the limit) and how many the
/// exact log1p for some node.
fn check_scan(tf: &PassTransfer, mix: &SpeedMixture, omegas: &[f64]) -> (usize, usize) {
    let scan = tf
        .mixture_scan(&mix.ratios, &mix.weights, omegas)
        .expect("a modal model has a scan");
    assert_eq!(scan.len(), omegas.len());
    let (mut series, mut exact) = (0, 0);
    for (&w, &(value, bound)) in omegas.iter().zip(&scan) {
        let want = mix.expected_log_gain(tf, w);
        let size: f64 = mix
            .ratios
            .iter()
            .zip(&mix.weights)
            .map(|(&x, &v)| (v * tf.log_gain(w, x)).abs())
            .sum();
        assert!(
            (value - want).abs() <= bound,
            "at {w} rad/s: scan {value:e}, exact {want:e}, bound {bound:e}"
        );
        let n = mix.ratios.len() as f64;
        let most = 1.02 * (SCAN_SERIES_ERROR + 2.0 * (n + 1.0) * f64::EPSILON) * size;
        assert!(bound <= most, "at {w}: bound {bound:e} vs {most:e}");
        let small = |x: f64| {
            let g = tf.log_gain(w, x);
            // u = expm1(2 g): |u| at the limit, up to rounding.
            (2.0 * g).exp_m1().abs() <= SCAN_SERIES_LIMIT
        };
        series += usize::from(mix.ratios.iter().any(|&x| small(x)));
        exact += usize::from(mix.ratios.iter().any(|&x| !small(x)));
    }
    (series, exact)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// On varied models (wear gains 1e-9 to 1e-3, so that both the series
    /// and the exact log1p are taken; damping, a shifted first mode, with
    /// and without a Hertz filter) and mixtures (1 to 40 nodes over 0.8 to
    /// 1.25, random masses), at frequencies spread over the band and near
    /// the nodes' resonances, the scan is within its bound of the exact sum.
    #[test]
    fn the_scan_is_within_its_bound_of_the_exact_sum(
        log_kb in -9.0f64..-3.0,
        damping in 0.3f64..3.0,
        shift in 0.8f64..1.25,
        filter in proptest::option::of(2e-3f64..8e-3),
        nodes in proptest::collection::vec((0.8f64..1.25, 0.0f64..1.0), 1..40),
        hz in proptest::collection::vec(20.0f64..6000.0, 1..40),
    ) {
        let m = varied(10f64.powf(log_kb), damping, shift, filter);
        let tf = PassTransfer::new(&m);
        let (ratios, mut weights): (Vec<f64>, Vec<f64>) = nodes.into_iter().unzip();
        weights[0] += 0.1;
        let mix = SpeedMixture::from_nodes(ratios, weights).unwrap();
        let mut omegas: Vec<f64> = hz.iter().map(|f| TAU * f).collect();
        let w1 = m.modes()[0].angular_frequency();
        omegas.extend(mix.ratios.iter().map(|x| w1 / x));
        check_scan(&tf, &mix, &omegas);
    }
}

/// Both paths of the scan are taken and hold their bound: a small wear
/// gain (every |u| below the limit), a large one (2e-4: above it near the
/// resonance), and frequencies where a mode's |D_i|^2 overflows (the exact
/// path's rescaled terms, 1e160 rad/s); a fitted model has no scan.
#[test]
fn both_paths_of_the_scan_hold_their_bound() {
    let mix = SpeedMixture::from_distribution(
        &corrugation::speed::SpeedDistribution::Uniform {
            lower: 0.9,
            upper: 1.1,
        },
        1e-3,
    )
    .unwrap();
    let omegas = log_grid_with_seeds(TAU * 100.0, TAU * 2000.0, 2e-3, &[]);
    let (series, _) = check_scan(
        &PassTransfer::new(&varied(2e-7, 1.0, 1.0, None)),
        &mix,
        &omegas,
    );
    assert_eq!(series, omegas.len());
    let (series, exact) = check_scan(
        &PassTransfer::new(&varied(2e-4, 1.0, 1.0, None)),
        &mix,
        &omegas,
    );
    assert!(series > 0 && exact > 0, "{series} {exact}");
    let far = [1e160, 1e200, 1e300];
    check_scan(
        &PassTransfer::new(&varied(1e-5, 1.0, 1.0, None)),
        &mix,
        &far,
    );
    let fitted = PassTransfer::new(&ModalModel::example_section_form(1e-5));
    assert!(
        fitted
            .mixture_scan(&mix.ratios, &mix.weights, &omegas)
            .is_none()
    );
}

/// f counted: the exact E[ln|A|] of `mix` at each call.
fn counted<'a>(
    tf: &'a PassTransfer,
    mix: &'a SpeedMixture,
    calls: &'a AtomicUsize,
) -> impl Fn(f64) -> f64 + Sync + 'a {
    move |w| {
        calls.fetch_add(1, Ordering::Relaxed);
        mix.expected_log_gain(tf, w)
    }
}

/// The grid of a verification: relative step zeta / 8 over 100-700 Hz,
/// seeded with every node's resonances w_i / x_k.
fn verification_grid(m: &ModalModel, mix: &SpeedMixture) -> Vec<f64> {
    let zeta = m.min_damping_ratio();
    let seeds: Vec<f64> = m
        .modes()
        .iter()
        .flat_map(|md| mix.ratios.iter().map(move |x| md.angular_frequency() / x))
        .collect();
    log_grid_with_seeds(TAU * 100.0, TAU * 700.0, zeta / 8.0, &seeds)
}

/// Local maxima with the grid's size, as `refined_maxima` gives them.
type Maxima = (Vec<LocalMax>, usize);

/// The maxima of the exact scan and of the ranked one, with the exact
/// evaluations of each.
fn both(m: &ModalModel, mix: &SpeedMixture, above: f64) -> (Maxima, Maxima, usize, usize) {
    let tf = PassTransfer::new(m);
    let grid = verification_grid(m, mix);
    let (plain, ranked) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let exact = refined_maxima(&counted(&tf, mix, &plain), &grid, above, 1);
    let scan = tf.mixture_scan(&mix.ratios, &mix.weights, &grid).unwrap();
    let fast = scanned_maxima(&scan, &counted(&tf, mix, &ranked), &grid, above, 1);
    (exact, fast, plain.into_inner(), ranked.into_inner())
}

/// On the optimal policy of the example site's model (its realised
/// mixture, limits 0.9..1.1, the site's default settings) the ranked verification gives the exact scan's maxima bit
/// for bit, at the verification's 2 % below the peak, with every maximum
/// refined (no threshold) and with the largest alone (threshold +inf); it
/// evaluates E[ln|A|] exactly only at the maxima it refines (their starts
/// and Brent's steps), far fewer times than the exact scan.
#[test]
fn the_ranked_verification_gives_the_exact_maxima_on_the_site_policy() {
    let m = site_model();
    let limits = PolicyLimits {
        min_ratio: 0.9,
        max_ratio: 1.1,
        max_std: None,
        mean: MeanConstraint::MeanSpeed,
    };
    let settings = OptimizeSettings::default();
    let policy = corrugation::optimize::optimal_policy(&m, &limits, &settings).unwrap();
    let mix = &policy.realised;
    let top = policy.log_growth;
    for above in [top - 0.02 * top.abs(), f64::NEG_INFINITY, f64::INFINITY] {
        let (exact, fast, plain, ranked) = both(&m, mix, above);
        assert_eq!(exact, fast, "above {above}");
        assert!(!fast.0.is_empty());
        let grid = exact.1;
        assert!(
            plain >= grid && ranked < plain - grid + grid / 10,
            "{plain} {ranked} {grid}"
        );
    }
    // The verified peak of the policy is the ranked verification's top.
    let (_, fast, _, _) = both(&m, mix, top - 0.02 * top.abs());
    assert!(
        fast.0[0].value >= top * (1.0 - 1e-6),
        "{:?} {top}",
        fast.0[0]
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The ranking alone, on values built to tie: f quantised to steps of
    /// 1/8 (plateaus of equal values, equal local maxima), a scan off f by
    /// a random share of a random bound (some bounds 0), thresholds among
    /// the values: the maxima of the exact scan, bit for bit.
    #[test]
    fn ranking_by_a_bounded_scan_keeps_the_exact_maxima_at_ties(
        a in 1.0f64..6.0,
        b in 0.0f64..3.0,
        level in -1.5f64..1.5,
        always in 0usize..2,
        noise in proptest::collection::vec((0.0f64..0.3, -0.9f64..0.9), 200),
    ) {
        let f = move |w: f64| (((a * w).sin() + 0.5 * (b * w).cos()) * 8.0).round() / 8.0;
        let grid = log_grid_with_seeds(1.0, 20.0, 0.015, &[]);
        let scan: Vec<(f64, f64)> = grid
            .iter()
            .enumerate()
            .map(|(i, &w)| {
                let (bound, share) = noise[i % noise.len()];
                let bound = if i % 7 == 0 { 0.0 } else { bound };
                (f(w) + share * bound, bound)
            })
            .collect();
        for above in [level, f64::INFINITY, f64::NEG_INFINITY] {
            prop_assert_eq!(
                scanned_maxima(&scan, &f, &grid, above, always),
                refined_maxima(&f, &grid, above, always)
            );
        }
    }
}
