//! The residue sums on a grid ([`AnalyticSolution::profile_at_uniform`]:
//! e^{ct} of a simple pole from one exponential per chunk and a table)
//! against the direct sums in double-double (an independent evaluation at
//! about 1e-30): within the error estimates at every point, on the paper's
//! accelerated Table 1 model and its profiles; off a grid the direct sums'
//! bits.

use corrugation::analytic::{
    AnalyticOptions, AnalyticProfile, AnalyticSolution, CHUNK, InitialProfile, Precision,
};
use corrugation::paper::paper_model;

/// The paper's model with its wear acceleration F = 1000 (figs 2-7).
fn accelerated() -> corrugation::ModalModel {
    paper_model().accelerated(1000.0).unwrap()
}

/// `n` speed ratios spread by about `std` (deterministic).
fn speeds(n: usize, std: f64) -> Vec<f64> {
    (0..n)
        .map(|k| 1.0 + std * (1.7 * k as f64 + 0.3).sin())
        .collect()
}

/// x_j = x0 + j dx as a grid forms them (rounded).
fn grid(x0: f64, dx: f64, n: usize) -> Vec<f64> {
    (0..n).map(|j| x0 + j as f64 * dx).collect()
}

/// The paper's three initial profiles (figs 2-6).
fn profiles() -> [InitialProfile; 3] {
    [
        InitialProfile::Sine {
            amplitude: 1e-9,
            wavelength: 0.025,
        },
        InitialProfile::Step { height: 1e-7 },
        InitialProfile::Bump {
            length: 1e-3,
            height: 1e-6,
            position: 0.05,
        },
    ]
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

/// |a - b| within the two estimates at every point.
fn within(a: &AnalyticProfile, b: &AnalyticProfile, what: &str) {
    for j in 0..a.z.len() {
        let d = (a.z[j] - b.z[j]).abs();
        assert!(
            d <= a.point_error[j] + b.point_error[j],
            "{what}: x = {}: |{} - {}| = {d:e} > {:e} + {:e}",
            a.x[j],
            a.z[j],
            b.z[j],
            a.point_error[j],
            b.point_error[j]
        );
    }
}

/// The paper's cases (20 passes, three spreads, three profiles, a grid of
/// 0.2 mm from x = 0 over the bump's start, where t < 0 in the first
/// chunks): the chunked double sums are within their estimate of the
/// double-double direct sums, and their estimate is that of the direct
/// double sums to within 10 % (the products' few round-offs beside the
/// 4 u |c| t of the exponentials).
#[test]
fn chunked_sums_are_the_double_double_sums_within_their_estimate() {
    let model = accelerated();
    let x = grid(0.0, 2e-4, 1500);
    for std in [0.0, 0.025, 0.1] {
        for prof in profiles() {
            let sol = AnalyticSolution::new(&model, &speeds(20, std), prof).unwrap();
            let fast = sol.profile_at_uniform(&x).unwrap();
            let direct = sol.profile_at(&x).unwrap();
            let exact = sol.evaluate_unchecked(&x, Precision::DoubleDouble).unwrap();
            let what = format!("{prof:?}, std {std}");
            assert_eq!(fast.precision_used, Precision::Double, "{what}");
            within(&fast, &exact, &what);
            within(&fast, &direct, &what);
            assert!(
                fast.error_estimate <= 1.1 * direct.error_estimate,
                "{what}: {:e} against {:e}",
                fast.error_estimate,
                direct.error_estimate
            );
            assert!(fast.error_estimate < 1e-8 * max_abs(&fast.z), "{what}");
            // Not the same method: the sums differ in the last bits.
            assert_eq!(fast.z.len(), x.len());
        }
    }
}

/// Equal speeds make confluent groups (poles of higher order), summed by
/// their expansion at every point between the simple poles' tables; and
/// the chunked sums in double-double agree with the direct ones there.
#[test]
fn chunked_sums_keep_confluent_groups_and_double_double() {
    let model = accelerated();
    let mut sp = vec![1.0; 6];
    sp.extend([1.03; 3]);
    sp.extend(speeds(5, 0.05));
    let x = grid(0.01, 3e-4, 700);
    for prof in profiles() {
        let sol = AnalyticSolution::new(&model, &sp, prof).unwrap();
        let exact = sol.evaluate_unchecked(&x, Precision::DoubleDouble).unwrap();
        within(&sol.profile_at_uniform(&x).unwrap(), &exact, "double");
        let dd = AnalyticSolution::with_options(
            &model,
            &sp,
            prof,
            AnalyticOptions {
                precision: Some(Precision::DoubleDouble),
                ..AnalyticOptions::default()
            },
        )
        .unwrap()
        .profile_at_uniform(&x)
        .unwrap();
        assert_eq!(dd.precision_used, Precision::DoubleDouble);
        within(&dd, &exact, "double-double");
        // Both end in the rounding to a double, u |z|.
        assert!(
            dd.error_estimate <= 1.1 * exact.error_estimate,
            "{:e} against {:e}",
            dd.error_estimate,
            exact.error_estimate
        );
    }
}

/// Positions not uniform within a chunk are summed directly: the bits of
/// `profile_at`; so are one position, a constant one, and a grid that
/// turns back.
#[test]
fn off_a_grid_the_direct_sums_bits() {
    let model = accelerated();
    let sol = AnalyticSolution::new(&model, &speeds(8, 0.05), profiles()[1]).unwrap();
    let squares: Vec<f64> = (0..200).map(|j| 1e-5 * (j * j) as f64).collect();
    let mut back = grid(0.0, 1e-3, 3 * CHUNK);
    back.extend(grid(0.0, 1e-3, 3 * CHUNK).iter().rev());
    for x in [squares, vec![0.3], vec![0.2; 40], back] {
        let a = sol.profile_at_uniform(&x).unwrap();
        let b = sol.profile_at(&x).unwrap();
        if x.len() > 1 && x[1] == x[0] + 1e-3 {
            // The grid's chunks are tabled, the turning chunk is not.
            within(&a, &b, "turning grid");
        } else {
            assert_eq!(a, b);
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
    /// Any grid (start before or after the profile's, any spacing and
    /// length) and any short speed sequence: within the estimates of the
    /// double-double direct sums.
    #[test]
    fn chunked_sums_hold_on_any_grid(
        x0 in -0.02f64..0.1,
        dx in 5e-5f64..2e-3,
        n in 1usize..400,
        passes in 1usize..8,
        std in 0.0f64..0.15,
        which in 0usize..3,
    ) {
        let model = accelerated();
        let sol = AnalyticSolution::new(&model, &speeds(passes, std), profiles()[which]).unwrap();
        let x = grid(x0, dx, n);
        let fast = sol.profile_at_uniform(&x).unwrap();
        let exact = sol.evaluate_unchecked(&x, Precision::DoubleDouble).unwrap();
        within(&fast, &exact, "grid");
    }
}
