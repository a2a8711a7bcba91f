//! The fitted model (docs/model.md, "The fitted model"): the example
//! discrete track's D(s) fitted to the default tolerance, the pass transfer
//! of the fitted model against the pass transfer on the receptances
//! directly, and the section form of the model TOML.

use corrugation::fit::{FitOptions, Section, fit_pass_dynamics, pass_dynamics_samples};
use corrugation::modal::{FilterKind, ModalModelParts};
use corrugation::pass::ContactFilter;
use corrugation::physical::track::derive_track;
use corrugation::{ModalModel, PassTransfer};

const TAU: f64 = std::f64::consts::TAU;
const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");

/// The fitted model of the example file, assembled as `model --physical`
/// does.
fn fitted() -> (ModalModel, corrugation::physical::track::TrackDerivation) {
    let d = derive_track(EXAMPLE, None, None).unwrap();
    let fit = fit_pass_dynamics(&d.transfer, [20.0, 3000.0], 400, &FitOptions::default()).unwrap();
    let ContactFilter::Hertz { semi_axis } = d.transfer.filter() else {
        panic!("the example has the filter on");
    };
    let model = ModalModel::from_parts(ModalModelParts {
        name: d.name.clone(),
        mean_speed: d.transfer.mean_speed(),
        contact_stiffness: d.transfer.contact_stiffness(),
        wheel_load: Some(d.contact.load),
        wear_gain: d.transfer.wear_gain(),
        wear_acceleration: d.wear_acceleration,
        contact_filter: Some(FilterKind::Hertz),
        contact_semi_axis: Some(semi_axis),
        fit_band_hz: Some(fit.band_hz),
        fit_error: Some(fit.error),
        modes: Vec::new(),
        fit_sections: fit.sections,
    })
    .unwrap();
    model.validate().unwrap();
    (model, d)
}

/// A(i w; a) of the fitted model against A on the receptances (the filter
/// on in both), at 3,000 frequencies across the band that are not the
/// fitted samples, at speed ratios 0.9, 1 and 1.1 (kept in the band):
/// |A_fit - A| = K_b H^2 |D_fit - D| <= K_b max |1 - D| * 1.5 fit_error
/// (1.5: the fit between its samples, as in tests/fit.rs), and ln|A| to
/// the same bound. The fit meets the default 1e-3.
#[test]
fn the_fitted_transfer_is_within_its_error_of_the_direct_one() {
    let (model, d) = fitted();
    let error = model.fit_error().unwrap();
    assert!(error <= 1e-3, "{error}");
    let (_, samples) = pass_dynamics_samples(&d.transfer, [20.0, 3000.0], 400).unwrap();
    let scale = samples.iter().map(|v| (1.0 - v).norm()).fold(0.0, f64::max);
    let bound = model.wear_gain() * scale * 1.5 * error;
    let tf = PassTransfer::new(&model);
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let f = 25.0 * (2700.0f64 / 25.0).powf((k as f64 + 0.37) / 3000.0);
        for a in [0.9, 1.0, 1.1] {
            let w = TAU * f;
            let fit = tf.increment_at(w, a);
            let direct = d.transfer.increment_at(w, a);
            worst = worst.max((fit - direct).norm());
            let dl = (tf.log_gain(w, a) - d.transfer.log_gain(w, a)).abs();
            assert!(dl <= 1.01 * bound, "{f} Hz, a = {a}: {dl:e} vs {bound:e}");
        }
    }
    println!("max |A_fit - A| = {worst:.3e}, bound {bound:.3e} (fit error {error:.3e})");
    assert!(worst <= bound, "{worst:e} vs {bound:e}");
    assert!(tf.check_band([25.0, 2700.0], [0.9, 1.1]).is_ok());
    assert!(tf.check_band([25.0, 3000.0], [0.9, 1.1]).is_err());
}

/// The section form reads back to the same model (every coefficient the
/// same double), and the mode form keeps exactly its old keys.
#[test]
fn the_section_form_round_trips_and_the_mode_form_is_unchanged() {
    let (model, _) = fitted();
    let text = model.to_toml_string();
    assert!(text.contains("[[section]]") && !text.contains("[[mode]]"));
    let back = ModalModel::from_toml_str(&text).unwrap();
    assert_eq!(back, model);
    assert_eq!(back.sections(), model.fit_sections());
    // D(0) = 1 to rounding.
    let dc: f64 = model.sections().iter().map(Section::dc).sum();
    assert!((dc - 1.0).abs() < 1e-12, "{dc}");
    let modal = corrugation::physical::table1_model().to_toml_string();
    let keys: Vec<&str> = modal
        .lines()
        .filter_map(|l| l.split(" = ").next())
        .filter(|k| !k.is_empty() && !k.starts_with('['))
        .collect();
    for k in &keys {
        assert!(
            [
                "name",
                "mean_speed",
                "contact_stiffness",
                "wheel_load",
                "wear_gain",
                "frequency_hz",
                "damping_ratio",
                "modal_mass",
                "wheel_participation"
            ]
            .contains(k),
            "{k}"
        );
    }
    assert!(modal.contains("[[mode]]") && !modal.contains("section"));
}
