//! One path from a parsed source to its pass (`growth::build`): the one
//! builder gives every kind of source the document of one schema, the same
//! numbers as the pass built by hand, and the refusals of the front ends
//! with the input and the fields typed.

use std::collections::BTreeSet;

use corrugation::ModalModel;
use corrugation::error::Field;
use corrugation::growth::build::{PassError, PassInput, PassOptions, prepare};
use corrugation::growth::receptance::Band;
use corrugation::growth::report::{GrowthRequest, report_growth};
use corrugation::growth::request::{ChosenDistribution, DistName};
use corrugation::growth::source::{ModalPass, Source, SourceKind, TrackPass};
use corrugation::physical::track::derive_track;
use corrugation::plausible::Plausibility;
use corrugation::speed::SpeedDistribution;

const TRACK: &str = include_str!("../../examples/track-60e1-physical.toml");
const LUMPED: &str = include_str!("../../examples/table1-physical.toml");

/// A distribution given by its family, no observed log.
fn chosen(dist: SpeedDistribution) -> ChosenDistribution {
    ChosenDistribution {
        dist,
        observed_mean_speed: None,
        speeds_count: None,
    }
}

/// The keys of the `growth` document of `source` under a 5 % normal spread.
fn growth_keys(source: Source) -> BTreeSet<String> {
    let c = chosen(SpeedDistribution::Normal { std: 0.05 });
    let p = prepare(source, PassOptions::default())
        .and_then(|b| b.growth(DistName::Normal, &c))
        .unwrap();
    let r = p.growth_report(&c.dist).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    v.as_object().unwrap().keys().cloned().collect()
}

/// The three kinds of file a front end reads: a modal model (its TOML), a
/// physical file with `[rail]` layers and one with a `[track]`.
fn sources() -> [Source; 3] {
    let toml = corrugation::physical::table1_model().to_toml_string();
    let modal = Source::Model(ModalModel::from_toml_str(&toml).unwrap());
    let parse =
        |t: &str| Source::from_physical(t, None, None, &mut Plausibility::strict()).unwrap();
    [modal, parse(LUMPED), parse(TRACK)]
}

/// "One schema whatever the source" (issue 21): a modal model, a lumped
/// physical file and a track give the same keys, but for what a search on
/// a band adds (the band's ends it peaks at, its grid and the track's
/// summary), documented in docs/formats.md; every key of the modal
/// document is in the track's.
#[test]
fn one_schema_whatever_the_source() {
    let [modal, lumped, track] = sources();
    assert_eq!(modal.kind(), SourceKind::Modal);
    assert_eq!(lumped.kind(), SourceKind::Modal);
    assert_eq!(track.kind(), SourceKind::Track);
    let (m, l, t) = (growth_keys(modal), growth_keys(lumped), growth_keys(track));
    assert_eq!(m, l, "a modal file and a lumped physical file");
    let band_only: BTreeSet<String> = [
        "model",
        "peak_at_edge",
        "baseline_peak_at_edge",
        "search_points",
    ]
    .map(String::from)
    .into();
    let extra: BTreeSet<String> = t.difference(&m).cloned().collect();
    assert_eq!(extra, band_only, "the track's keys beyond the modal ones");
    assert!(m.is_subset(&t));
    for k in [
        "mean_speed",
        "damping_scale",
        "independent_modes",
        "linear_limit_amplitude_m",
    ] {
        assert!(t.contains(k), "{k} missing from the track's document");
    }
}

/// The builder's pass is the pass built by hand: Table 1 with every damping
/// ratio doubled (the modes edited directly, not through the library's
/// scale), and the track on the default band under the distribution; the
/// documents are equal to the bit.
#[test]
fn the_builder_builds_the_pass_a_front_end_built_by_hand() {
    let dist = SpeedDistribution::Uniform {
        lower: 0.95,
        upper: 1.05,
    };
    let c = chosen(dist.clone());
    let base = corrugation::physical::table1_model();
    let mut parts = base.clone().into_parts();
    for m in &mut parts.modes {
        m.damping_ratio *= 2.0;
    }
    let doubled = ModalModel::from_parts(parts).unwrap();
    let request = GrowthRequest {
        damping_scale: 2.0,
        ..GrowthRequest::named("uniform")
    };
    let by_hand = report_growth(
        &ModalPass::new(&doubled, &request).unwrap(),
        &dist,
        &request,
    );
    let options = PassOptions {
        damping_scale: 2.0,
        ..PassOptions::default()
    };
    let built = prepare(Source::Model(base), options)
        .and_then(|b| b.growth(DistName::Uniform, &c))
        .unwrap();
    assert_eq!(built.growth_report(&dist).unwrap(), by_hand.unwrap());

    let d = derive_track(TRACK, None, None).unwrap();
    let request = GrowthRequest::named("uniform");
    let pass = TrackPass::new(&d, &Band::default(), &dist, &request).unwrap();
    let by_hand = report_growth(&pass, &dist, &request).unwrap();
    let built = prepare(Source::Track(Box::new(d)), PassOptions::default())
        .and_then(|b| b.growth(DistName::Uniform, &c))
        .unwrap();
    assert_eq!(built.growth_report(&dist).unwrap(), by_hand);
}

/// An observed log's mean speed replaces the track's: the document's
/// `mean_speed` is the log's, `model_mean_speed` the file's, and the peak
/// wavelength V / f at the new speed.
#[test]
fn an_observed_mean_replaces_the_tracks() {
    let d = derive_track(TRACK, None, None).unwrap();
    let file_speed = d.transfer.mean_speed();
    let ratios = vec![0.97, 1.0, 1.03];
    let c = ChosenDistribution {
        dist: SpeedDistribution::Empirical { ratios },
        observed_mean_speed: Some(20.0),
        speeds_count: Some(3),
    };
    let p = prepare(Source::Track(Box::new(d)), PassOptions::default())
        .and_then(|b| b.growth(DistName::Empirical, &c))
        .unwrap();
    let r = p.growth_report(&c.dist).unwrap();
    assert_eq!(r.mean_speed, 20.0);
    assert_eq!(r.model_mean_speed, Some(file_speed));
    assert_eq!(r.speeds_count, Some(3));
    assert!((r.peak_wavelength_m * r.peak_frequency_hz / 20.0 - 1.0).abs() < 1e-12);
}

/// The flag of a field, as the command line's table gives it.
fn flag(f: &Field) -> Option<String> {
    Some(format!("--{}", f.as_str().replace('_', "-")))
}

/// The refusals say which input they are about, and name the request's
/// fields typed (each front end writes them as its flags or keywords).
#[test]
fn refusals_name_their_input_and_fields() {
    let at = |e: PassError| match e {
        PassError::At { input, error } => (input, error),
        other => panic!("{other:?}"),
    };
    // A track refuses the modal options, both named.
    let d = derive_track(TRACK, None, None).unwrap();
    let options = PassOptions {
        damping_scale: 2.0,
        ..PassOptions::default()
    };
    let (input, e) = at(prepare(Source::Track(Box::new(d)), options).unwrap_err());
    assert_eq!(input, PassInput::Request);
    assert_eq!(e.fields(), ["damping_scale", "independent_modes"]);
    assert!(
        e.render(&flag)
            .starts_with("--damping-scale and --independent-modes apply")
    );
    // A damping scale out of range is worded by the front end.
    let base = corrugation::physical::table1_model();
    let options = PassOptions {
        damping_scale: 1e9,
        ..PassOptions::default()
    };
    let Err(PassError::DampingScale(e)) = prepare(Source::Model(base.clone()), options) else {
        panic!("a scale of 1e9 accepted");
    };
    assert!(
        e.message("--damping-scale", "m.toml")
            .starts_with("--damping-scale 1e9 makes")
    );
    // A band on a fitted model outside the band its fit allows is about
    // the model, and names the band's fields.
    let fitted = ModalModel::example_section_form(1e-5);
    let options = PassOptions {
        fmin: Some(1.0),
        ..PassOptions::default()
    };
    let c = chosen(SpeedDistribution::Normal { std: 0.05 });
    let (input, e) = at(prepare(Source::Model(fitted.clone()), options)
        .and_then(|b| b.growth(DistName::Normal, &c))
        .unwrap_err());
    assert_eq!(input, PassInput::Source);
    assert_eq!(e.fields()[..3], ["fmin", "fmin", "fmax"]);
    // Inside it, the fitted model is searched on [fmin, fmax] exactly and
    // its document names the band it was fitted on.
    let options = PassOptions {
        fmin: Some(100.0),
        fmax: Some(1500.0),
        ..PassOptions::default()
    };
    let p = prepare(Source::Model(fitted.clone()), options)
        .and_then(|b| b.growth(DistName::Normal, &c))
        .unwrap();
    assert_eq!(p.kind(), SourceKind::Fitted);
    let r = p.growth_report(&c.dist).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    let band = [
        v["model"]["search_fmin_hz"].as_f64(),
        v["model"]["search_fmax_hz"].as_f64(),
    ];
    assert!((band[0].unwrap() / 100.0 - 1.0).abs() < 1e-12, "{band:?}");
    assert!((band[1].unwrap() / 1500.0 - 1.0).abs() < 1e-12, "{band:?}");
    assert_eq!(
        v["model"]["fit_band_hz"],
        serde_json::json!(fitted.fit_band_hz().unwrap())
    );
    // A train on a modal model is about the train.
    let options = PassOptions {
        train: Some(corrugation::train::Train::at_offsets(&[0.0, 2.5]).unwrap()),
        ..PassOptions::default()
    };
    let (input, _) = at(prepare(Source::Model(base), options).unwrap_err());
    assert_eq!(input, PassInput::Train);
}
