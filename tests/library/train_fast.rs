//! The fast paths of a train's growth (docs/model.md, "The fast scan,
//! pruned, and the shared rail matrix") against the paths they replace:
//! the shared rail matrix against the one-pair receptance, the pruned scan's
//! peak against the full scan's.

use corrugation::growth::receptance::Band;
use corrugation::growth::report::GrowthRequest;
use corrugation::growth::train::TrainPass;
use corrugation::physical::track::{TrackDerivation, derive_track};
use corrugation::physical::train::derive_train;
use corrugation::speed::SpeedDistribution;
use corrugation::train::Train;
use std::f64::consts::TAU;

const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");

/// The example track with the support replaced (midspan).
fn track(support: &str) -> TrackDerivation {
    let text = EXAMPLE.replace(
        "support = \"discrete\"",
        &format!("support = \"{support}\""),
    );
    derive_track(&text, None, None).unwrap()
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// The shared evaluation of a train's rail matrix on discrete supports
    /// ([`corrugation::track::Track::receptance_pairs`]: one bay and its
    /// waves per frequency, the field matrices per distinct offset, one
    /// solve per load) gives every pair's receptance as the one-pair
    /// solution does, to 1e-10 relative (the two roundings, amplified in the
    /// far transfer receptances): wheels anywhere (over a sleeper,
    /// in one bay, up to 60 m apart, offsets repeating as a car's do) at
    /// 5 Hz to 5 kHz.
    #[test]
    fn shared_rail_receptances_match_the_single_pair(
        first in 0.0f64..0.6,
        gaps in proptest::collection::vec(0.0f64..15.0, 0..5),
        repeat in 0usize..3,
        ln_f in (5f64).ln()..(5000f64).ln(),
    ) {
        let t = corrugation::track::Track::example();
        let l = t.sleeper_spacing;
        let mut points = vec![first, 0.0, first - 2.0 * l];
        points.truncate(repeat + 1);
        let mut x = first;
        for g in gaps {
            x -= g;
            points.push(x);
        }
        let n = points.len();
        let pairs: Vec<(usize, usize)> =
            (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).collect();
        let f = ln_f.exp();
        let mut out = Vec::new();
        t.receptance_pairs(&points, &pairs, f, &mut out);
        proptest::prop_assert_eq!(out.len(), pairs.len());
        for (&(r, c), g) in pairs.iter().zip(&out) {
            let direct = t.receptance(points[c], points[r] - points[c], f);
            proptest::prop_assert!(
                (g - direct).norm() <= 1e-10 * direct.norm(),
                "{r} {c} at {f} Hz: {g} against {direct}"
            );
        }
    }
}

/// The peak of the fast scan found without forming every point
/// ([`corrugation::pass::train::TrainTransfer::fast_scan_top`]: only the
/// coarse intervals whose bounds can reach the best value, or the largest
/// error bound, found so far) is the full scan's: the same grid index (the
/// last of equal values) and bit for bit the same largest bound, for a
/// bogie and a four-axle car on both supports under constant, normal 5 %
/// and uniform speeds, on the search's own fine grid over 150-1600 Hz.
#[test]
fn the_pruned_scan_finds_the_full_scans_peak() {
    use corrugation::growth::receptance::{LogGain, scan_nodes};
    for support in ["discrete", "continuous"] {
        let d = track(support);
        for offsets in [&[0.0, 2.5][..], &[0.0, 2.5, 12.6, 15.1]] {
            let t = derive_train(&d, &Train::at_offsets(offsets).unwrap()).unwrap();
            for dist in [
                SpeedDistribution::Constant,
                SpeedDistribution::Normal { std: 0.05 },
                SpeedDistribution::Uniform {
                    lower: 0.93,
                    upper: 1.07,
                },
            ] {
                let band = Band {
                    fmin_hz: 150.0,
                    fmax_hz: 1600.0,
                };
                let request = GrowthRequest::named("x");
                let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
                let tf = pass.transfer();
                let (lo, hi) = ((TAU * 150.0).ln(), (TAU * 1600.0).ln());
                let step = tf.grid_step(TAU * 1600.0);
                let n = ((hi - lo) / step).ceil() as usize + 1;
                let grid: Vec<f64> = (0..n)
                    .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                    .collect();
                let nodes = scan_nodes(&dist);
                let smooth = match dist {
                    SpeedDistribution::Normal { std } => tf.receptance_step().max(std / 6.0),
                    _ => tf.receptance_step(),
                };
                let full = tf.fast_scan(&nodes, &grid, smooth).unwrap();
                let top = (0..n)
                    .max_by(|&a, &b| full[a].0.total_cmp(&full[b].0))
                    .unwrap();
                let bound = full.iter().map(|v| v.1).fold(0.0, f64::max);
                let pruned = LogGain::fast_scan_top(tf, &nodes, &grid, smooth)
                    .unwrap()
                    .unwrap()
                    .unwrap();
                let what = format!("{support} {offsets:?} {dist:?} ({n} points)");
                assert_eq!(pruned.0, top, "{what}");
                assert_eq!(pruned.1.to_bits(), bound.to_bits(), "{what}");
            }
        }
    }
}

/// The search grid of `tf` over 150-1600 Hz (ln w) and the smooth step of
/// a normal spread `std`.
fn spread_grid(tf: &corrugation::pass::train::TrainTransfer, std: f64) -> (Vec<f64>, f64) {
    let (lo, hi) = ((TAU * 150.0).ln(), (TAU * 1600.0).ln());
    let step = tf.grid_step(TAU * 1600.0);
    let n = ((hi - lo) / step).ceil() as usize + 1;
    let grid = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    (grid, tf.receptance_step().max(std / 6.0))
}

/// The scan under a normal spread with its speed average as one
/// convolution on the rail table's grid
/// ([`corrugation::pass::train::TrainTransfer::fast_scan_spread`]: the
/// trapezoid rule in ln x) against the generic scan of ln|A_train| pass by
/// pass at the Gauss rule's nodes, an independent rule on independent
/// frequencies: within its stated bound at every one of 97 frequencies,
/// the bound below 1e-3 of K_b, for a bogie and a four-axle car on both
/// supports at spreads of 2, 5 and 10 %. The two fast scans (the
/// convolution and the Gauss nodes) then agree within the sum of their
/// bounds.
#[test]
fn the_spread_scan_is_within_its_bound_of_the_scan() {
    use corrugation::growth::receptance::{
        LogGain, expected_log_gain_on, scan_nodes, speed_support,
    };
    for support in ["discrete", "continuous"] {
        let d = track(support);
        for offsets in [&[0.0, 2.5][..], &[0.0, 2.5, 12.6, 15.1]] {
            let t = derive_train(&d, &Train::at_offsets(offsets).unwrap()).unwrap();
            for std in [0.02, 0.05, 0.1] {
                let dist = SpeedDistribution::Normal { std };
                let band = Band {
                    fmin_hz: 150.0,
                    fmax_hz: 1600.0,
                };
                let request = GrowthRequest::named("x");
                let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
                let tf = pass.transfer();
                let nodes = scan_nodes(&dist);
                let range = speed_support(&dist);
                let (_, smooth) = spread_grid(tf, std);
                let grid: Vec<f64> = (0..97)
                    .map(|i| (TAU * 150.0).ln() + (1600.0f64 / 150.0).ln() * i as f64 / 96.0)
                    .collect();
                let fast = tf
                    .fast_scan_spread(std, range, &nodes, &grid, smooth)
                    .unwrap();
                let gauss = LogGain::fast_scan(tf, &nodes, &grid, smooth)
                    .unwrap()
                    .unwrap();
                let kb = tf.wear_gain();
                let mut worst: f64 = 0.0;
                for ((nu, (v, b)), (g, gb)) in grid.iter().zip(&fast).zip(&gauss) {
                    let scan = expected_log_gain_on(tf, &dist, nu.exp(), true)
                        .unwrap()
                        .value;
                    let what = format!("{support} {offsets:?} {std} at {} Hz", nu.exp() / TAU);
                    assert!((v - scan).abs() <= *b, "{what}: {v} vs {scan} (bound {b})");
                    assert!(*b < 1e-3 * kb, "{what}: bound {b} (K_b {kb})");
                    assert!((v - g).abs() <= b + gb, "{what}: {v} vs {g}");
                    worst = worst.max((v - scan).abs() / kb);
                }
                eprintln!("spread scan {support} {offsets:?} {std}: worst |gap| / K_b {worst:.1e}");
            }
        }
    }
}

/// The pruned scan under a normal spread finds the full scan's peak, as
/// [`the_pruned_scan_finds_the_full_scans_peak`] for the Gauss nodes: the
/// same grid index and bit for bit the same largest bound, the coarse
/// averages by the convolution, for a bogie and a four-axle car on both
/// supports at 5 % and 10 %, on the search's own fine grid.
#[test]
fn the_pruned_spread_scan_finds_the_full_scans_peak() {
    use corrugation::growth::receptance::{scan_nodes, speed_support};
    for support in ["discrete", "continuous"] {
        let d = track(support);
        for offsets in [&[0.0, 2.5][..], &[0.0, 2.5, 12.6, 15.1]] {
            let t = derive_train(&d, &Train::at_offsets(offsets).unwrap()).unwrap();
            for std in [0.05, 0.1] {
                let dist = SpeedDistribution::Normal { std };
                let band = Band {
                    fmin_hz: 150.0,
                    fmax_hz: 1600.0,
                };
                let request = GrowthRequest::named("x");
                let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
                let tf = pass.transfer();
                let (grid, smooth) = spread_grid(tf, std);
                let (nodes, range) = (scan_nodes(&dist), speed_support(&dist));
                let full = tf
                    .fast_scan_spread(std, range, &nodes, &grid, smooth)
                    .unwrap();
                let top = (0..grid.len())
                    .max_by(|&a, &b| full[a].0.total_cmp(&full[b].0))
                    .unwrap();
                let bound = full.iter().map(|v| v.1).fold(0.0, f64::max);
                let pruned = tf
                    .fast_scan_top_spread(std, range, &nodes, &grid, smooth)
                    .unwrap()
                    .unwrap();
                let what = format!("{support} {offsets:?} {std}");
                assert_eq!(pruned.0, top, "{what}");
                assert_eq!(pruned.1.to_bits(), bound.to_bits(), "{what}");
            }
        }
    }
}
