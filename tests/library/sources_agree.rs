//! One quantity, every route (issue 24): the sources of one track give the
//! same linear limit, G_r and growth peak within the error that separates
//! them.
//!
//! * A physical file with a `[track]` (`growth --physical`: the pass
//!   transfer on receptances) against the fitted model of it (`model
//!   --physical ... --format toml`, then `growth --model`: the sections of a
//!   rational fit of D(s) = k_c G / (1 + k_c G)), on variations of the
//!   example track (pad stiffness, rail loss factor) under a normal spread.
//! * A modal model (the Table 1 preset with its damping scaled) against the
//!   same model written as its own sections (the fitted form, no modes:
//!   the route whose linear limit was once taken at the top speed only).
//!
//! The modal preset of an equivalent lumped model is not a route here: a
//! track's damping is loss factors on its springs and a modal preset's is
//! modal damping ratios, and no lumped chain of the physical format
//! reproduces the one with the other (the undamped equivalence of the two
//! forms is `pass::receptance`'s own test).
//!
//! Tolerances (derived, not tuned):
//!
//! * the fit error e = max |D_fit - D| / M over the fit's samples, M =
//!   max |1 - D| there, bounds |dD| <= 2 e M over the band (twice: between
//!   the samples; the same allowance as the loader's passivity check);
//! * the limit's gain max_a |H (1 - D)| then moves by at most H 2 e M (a
//!   maximum moves by at most the largest change of its function), at the
//!   same frequency for both routes;
//! * ln|A| = ln|1 + K_b H^2 (1 - D)| moves by at most K_b H^2 2 e M / (1 -
//!   K_b H^2 |1 - D|) <= 1.001 K_b 2 e M (H <= 1), so ln g = E[ln|A|] and its
//!   maximum by as much, plus each search's own error estimate;
//! * the peak frequency: near the peak ln g = L - c (ln f - ln f0)^2 / 2
//!   with c >= L / w^2, w the peak's width in ln f (at most 0.5: the
//!   contact resonance on the track is damped by the pads, eta = 0.25, and
//!   smoothed by the spread); values within tol move the maximiser by at
//!   most 2 w sqrt(tol / L), plus 1e-4 for Brent's stop.

use corrugation::fit::{FitOptions, fit_pass_dynamics, pass_dynamics_samples};
use corrugation::growth::fitted::search_band;
use corrugation::growth::limit::linear_limit_on_track;
use corrugation::growth::receptance::Band;
use corrugation::growth::receptance::growth_rate_on;
use corrugation::growth::track_report::tabulated;
use corrugation::growth::{GrowthOptions, growth_rate, linear_limit_amplitude};
use corrugation::pass::PassTransfer;
use corrugation::physical::track::derive_track;
use corrugation::speed::SpeedDistribution;
use proptest::prelude::*;

const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");
const TAU: f64 = std::f64::consts::TAU;
const FIT_BAND: [f64; 2] = [20.0, 3000.0];

/// The example track with another pad stiffness (N/m) and rail loss factor.
fn track_text(pad_stiffness: f64, rail_loss: f64) -> String {
    let t = EXAMPLE
        .replace(
            "pad_stiffness = 3.5e8",
            &format!("pad_stiffness = {pad_stiffness:e}"),
        )
        .replace(
            "rail_loss_factor = 0.02",
            &format!("rail_loss_factor = {rail_loss}"),
        );
    assert_ne!(t, EXAMPLE);
    t
}

/// Checks the physical and the fitted route of one track agree (module
/// documentation), returning the three relative differences.
fn physical_and_fitted_agree(text: &str, std: f64) -> (f64, f64, f64) {
    let d = derive_track(text, None, None).unwrap();
    let fit = fit_pass_dynamics(&d.transfer, FIT_BAND, 400, &FitOptions::default()).unwrap();
    let e = fit.error;
    let model = d.fitted_model(fit).unwrap();
    let (_, samples) = pass_dynamics_samples(&d.transfer, FIT_BAND, 400).unwrap();
    let m = samples.iter().map(|v| (1.0 - v).norm()).fold(0.0, f64::max);
    let dd = 2.0 * e * m;

    let dist = SpeedDistribution::Normal { std };
    // The same search band for both: the widest the fitted model allows.
    let band = search_band(&model, &dist).unwrap().unwrap();
    let (tf, _) = tabulated(&d.transfer, &band, &dist).unwrap();
    let phys = growth_rate_on(&tf, tf.mean_speed(), &dist, &band, tf.grid_step()).unwrap();
    let fitted = growth_rate(&model, &dist, &GrowthOptions::default()).unwrap();
    assert!(phys.peak_at_edge.is_none() && !fitted.peak_at_search_edge);

    let kb = model.wear_gain().abs();
    let tol = 1.001 * kb * dd + phys.error_estimate + fitted.error_estimate;
    let dg = fitted.log_gain_peak - phys.log_gain_peak;
    assert!(dg.abs() <= tol, "ln g: {dg:e} vs {tol:e}");
    let lg = phys.log_gain_peak;
    let ftol = 2.0 * 0.5 * (tol / lg).sqrt() + 1e-4;
    let df = (fitted.peak_frequency_hz / phys.peak_frequency_hz).ln();
    if df.abs() > ftol {
        // Two separate maxima within tol of each other: which one is the
        // larger is not decided by the fit, so each route's maximiser must
        // be a near-maximiser (within tol) of the other route.
        let fitted_tf = PassTransfer::new(&model);
        let near = |f: f64| Band {
            fmin_hz: f * (-ftol).exp(),
            fmax_hz: f * ftol.exp(),
        };
        let step = tf.grid_step();
        let phys_near = growth_rate_on(
            &tf,
            tf.mean_speed(),
            &dist,
            &near(fitted.peak_frequency_hz),
            step,
        );
        let fit_near = growth_rate_on(
            &fitted_tf,
            model.mean_speed(),
            &dist,
            &near(phys.peak_frequency_hz),
            step,
        );
        let a = phys.log_gain_peak - phys_near.unwrap().log_gain_peak;
        let b = fitted.log_gain_peak - fit_near.unwrap().log_gain_peak;
        assert!(
            a <= tol && b <= tol,
            "peaks {} and {} Hz (df {df:e} > {ftol:e}) are no tie: {a:e}, {b:e} vs {tol:e}",
            phys.peak_frequency_hz,
            fitted.peak_frequency_hz
        );
    }

    // The linear limit at the physical route's peak, on both routes.
    let omega = TAU * phys.peak_frequency_hz;
    let p0 = d.contact.load;
    let a = linear_limit_on_track(&tf, p0, &dist, omega, tf.grid_step()).unwrap();
    let b = linear_limit_amplitude(&model, &dist, omega).unwrap();
    let h = model.filter().gain(omega / model.mean_speed()).abs();
    let dgain = b.compression_gain - a.compression_gain;
    assert!(
        dgain.abs() <= h * dd + 1e-9 * a.compression_gain,
        "gain {} vs {}: {dgain:e} vs {:e}",
        b.compression_gain,
        a.compression_gain,
        h * dd
    );
    let (za, zb) = (a.amplitude_m.unwrap(), b.amplitude_m.unwrap());
    let rel = (zb / za - 1.0).abs();
    assert!(
        rel <= 1.01 * h * dd / a.compression_gain + 1e-9,
        "{za} vs {zb}"
    );
    (dg.abs() / lg, df.abs(), rel)
}

/// The README's track (examples/track-60e1-physical.toml) under its 5 %
/// spread: the case of the issue, where the fitted model's limit was 1.85
/// times the physical one (1.23e-4 m at the top speed 1.129 against
/// 6.67e-5 m at 0.887).
#[test]
fn the_readme_track_agrees_on_every_route() {
    let (g, f, z) = physical_and_fitted_agree(EXAMPLE, 0.05);
    eprintln!("relative differences: ln g {g:e}, peak {f:e}, limit {z:e}");
    assert!(z < 0.01, "{z}");
}

/// The modal preset and its own sections (the fitted form): the same D to
/// rounding, so the limit agrees to 1e-9 and G_r within the two searches'
/// error estimates, for any damping scale and spread.
///
/// Below a damping scale of 0.75 (zeta 0.0016 and less) the band search of
/// the fitted form may refuse instead: its error estimate (twice the gap
/// between the scan's Gauss value and the adaptive one at the refined
/// point) reaches the value itself where the panels do not resolve the
/// resonance (scale 0.5, std 0.0321: 1.5 times the value; on a grid of
/// scales and spreads the largest ratio answered is 0.91 at scale 0.5,
/// 0.52 at 0.75, 0.15 at 1). A refusal naming the undecided sign is allowed
/// there, a wrong number never; above it the fitted form must answer.
fn modal_and_sections_agree(scale: f64, std: f64) {
    let model = corrugation::physical::table1_model()
        .with_damping_scale(scale)
        .unwrap();
    let fitted = model.in_section_form([1.0, 20000.0]).unwrap();
    let dist = SpeedDistribution::Normal { std };
    let opts = GrowthOptions::default();
    let a = growth_rate(&model, &dist, &opts).unwrap();
    let b = match growth_rate(&fitted, &dist, &opts) {
        Ok(b) => b,
        Err(corrugation::Error::Accuracy { reason }) if scale < 0.75 => {
            assert!(reason.contains("not decided"), "{scale} {std}: {reason}");
            return;
        }
        Err(e) => panic!("{scale} {std}: {e}"),
    };
    let tol = a.error_estimate + b.error_estimate + 1e-9 * a.growth_rate.abs();
    assert!((b.growth_rate - a.growth_rate).abs() <= tol);
    let omega = a.peak_angular_frequency;
    let la = linear_limit_amplitude(&model, &dist, omega).unwrap();
    let lb = linear_limit_amplitude(&fitted, &dist, omega).unwrap();
    let rel = lb.compression_gain / la.compression_gain - 1.0;
    assert!(rel.abs() < 1e-9, "{scale} {std}: {la:?} vs {lb:?}");
}

/// A case proptest found: damping scale 1.90, spread 4.76 %. The scan's
/// fixed Gauss rule put its maximum 1.3e-3 in ln w from the average's, and
/// the refinement on that rule reported a peak 4.3e-10 below the modal one
/// with an error estimate of 2.7e-10; the refinement on the average itself
/// finds the modal peak (to 1e-15 relative).
#[test]
fn the_fitted_peak_is_the_average_s_not_the_scan_rule_s() {
    modal_and_sections_agree(1.8991521037348804, 0.047558528601953726);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3))]

    /// Variations of the example track: pad stiffness 2e8-6e8 N/m, rail
    /// loss factor 0.01-0.04, spread 2-6 %.
    #[test]
    fn a_track_and_its_fit_agree(
        pad in 2.0e8f64..6.0e8,
        rail_loss in 0.01f64..0.04,
        std in 0.02f64..0.06,
    ) {
        physical_and_fitted_agree(&track_text(pad, rail_loss), std);
    }

    /// The modal preset and its sections, damping scaled 0.5-4, spread
    /// 0.5-5 %.
    #[test]
    fn a_modal_model_and_its_sections_agree(scale in 0.5f64..4.0, std in 0.005f64..0.05) {
        modal_and_sections_agree(scale, std);
    }
}

/// A case proptest found in CI: pad 3.14e8 N/m, rail loss 0.0303, spread
/// 5.75 %. ln g has two maxima, at 277 Hz (the physical route's, 7.92360e-8)
/// and 1285 Hz (the fitted route's, 7.92913e-8): 5.5e-11 apart against a
/// tolerance of 1.3e-9 from the fit error, so the fit cannot decide which
/// is the larger; each must be within the tolerance of the other's.
#[test]
fn two_peaks_within_the_fit_error_are_a_tie() {
    let text = track_text(314140086.6957764, 0.03032621253476398);
    physical_and_fitted_agree(&text, 0.0575189840878599);
}
