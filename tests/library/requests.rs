//! The requests the front ends state (`optimize::request::PolicyRequest`,
//! `growth::response::ResponseRequest`): the library chooses the analysis
//! of the source, gives the documents of the functions it chooses, and
//! refuses with the input and the fields typed.

use corrugation::ModalModel;
use corrugation::growth::build::{PassError, PassInput};
use corrugation::growth::receptance::Band;
use corrugation::growth::response::{ResponseRequest, response_report};
use corrugation::growth::source::{Source, SourceKind};
use corrugation::optimize::on_track::policy_on_track;
use corrugation::optimize::request::{PolicyDocument, PolicyRequest};
use corrugation::optimize::{PolicyFlags, estimate_work, settings_from};
use corrugation::physical::track::derive_track;
use corrugation::train::Train;

const TRACK: &str = include_str!("../../examples/track-60e1-physical.toml");

fn track() -> Source {
    Source::Track(Box::new(derive_track(TRACK, None, None).unwrap()))
}

/// The fields an error names and the input it is about.
fn refusal(e: PassError) -> (PassInput, Vec<String>) {
    let PassError::At { input, error } = e else {
        panic!("not an input's error: {e}")
    };
    let fields = error.fields().iter().map(|f| f.to_string()).collect();
    (input, fields)
}

/// Within 0.9-1.1 of the mean speed, 41 atoms.
fn flags(fmin: Option<f64>, fmax: Option<f64>) -> PolicyFlags {
    PolicyFlags {
        atoms: Some(41),
        fmin,
        fmax,
        ..PolicyFlags::within(0.9, 1.1)
    }
}

/// On a modal model the request is the assessment (its JSON and its plot),
/// its work the estimate of the same limits and settings.
#[test]
fn a_model_gets_the_assessment_and_its_estimate() {
    let model = ModalModel::example(2e-7);
    let f = flags(Some(250.0), Some(350.0));
    let r = PolicyRequest::new(Source::Model(model.clone()), &f).unwrap();
    assert_eq!(r.kind(), SourceKind::Modal);
    assert!(r.plots());
    let (limits, settings) = settings_from(&f).unwrap();
    let e = estimate_work(&model, &limits, &settings).unwrap();
    assert_eq!(r.estimate().unwrap(), Some(e));
    let mut solves = 0;
    let doc = r
        .run(None, &mut |p| {
            if matches!(p, corrugation::optimize::Progress::LpSolve { .. }) {
                solves += 1
            }
        })
        .unwrap();
    let PolicyDocument::Modal(a) = &doc else {
        panic!("a model's document is its assessment")
    };
    assert_eq!(solves, a.policy.iterations);
    assert_eq!(doc.plot_figures().unwrap().len(), 2);
    // The optimum is no worse than constant speed (eq 13 at x = 1 is one
    // of the LP's feasible policies).
    let rep = a.report();
    assert!(rep.growth_rate <= rep.baseline_growth_rate * (1.0 + 1e-6));
    assert_eq!(serde_json::to_value(&doc).unwrap(), a.to_value());
}

/// On a track the band may be given by one end: the other is the
/// documented default (3000 Hz for a modelled track), so the two requests
/// give one document; the policy grows no faster than constant speed, and
/// the track's document has no plot and no estimate.
#[test]
fn a_track_gets_the_band_document_with_the_default_end() {
    let one_end = PolicyRequest::new(track(), &flags(Some(200.0), None)).unwrap();
    let both = PolicyRequest::new(track(), &flags(Some(200.0), Some(3000.0))).unwrap();
    assert_eq!(one_end.kind(), SourceKind::Track);
    assert!(!one_end.plots());
    assert_eq!(one_end.estimate().unwrap(), None);
    let a = one_end.run(None, &mut |_| {}).unwrap();
    let b = both.run(None, &mut |_| {}).unwrap();
    assert_eq!(a, b);
    assert!(a.plot_figures().is_none());
    let PolicyDocument::Track(r) = &a else {
        panic!("a track's document is the band document")
    };
    assert!(r.growth_rate <= r.baseline_growth_rate * (1.0 + 1e-6));
    // The same as the track's policy called directly.
    let Source::Track(d) = track() else {
        unreachable!()
    };
    let (limits, settings) = settings_from(&flags(None, None)).unwrap();
    let direct = policy_on_track(
        &d,
        None,
        &limits,
        &settings,
        (Some(200.0), None),
        &mut |_, _| {},
    )
    .unwrap();
    assert_eq!(**r, direct);
}

/// The refusals say which input they are about and name the fields: the
/// limits and a model's one-ended band are the request's, a train on a
/// model is the train's.
#[test]
fn policy_refusals_are_typed() {
    let model = || Source::Model(ModalModel::example(2e-7));
    let e = PolicyRequest::new(model(), &PolicyFlags::within(0.9, 0.95)).unwrap_err();
    assert_eq!(
        refusal(e),
        (
            PassInput::Request,
            vec!["min_ratio".into(), "max_ratio".into()]
        )
    );
    let e = PolicyRequest::new(model(), &flags(Some(250.0), None)).unwrap_err();
    assert_eq!(refusal(e).0, PassInput::Request);
    let r = PolicyRequest::new(model(), &flags(None, None)).unwrap();
    let bogie = Train::at_offsets(&[0.0, 2.5]).unwrap();
    let e = r.run(Some(&bogie), &mut |_| {}).unwrap_err();
    assert_eq!(refusal(e).0, PassInput::Train);
}

/// The response request: far above the modes ln|A| tends to ln(1 + K_b)
/// (eq 8 with the receptance gone), and the document is that of
/// `response_report` on the same grid.
#[test]
fn the_response_request_is_the_report_on_its_grid() {
    let m = corrugation::physical::table1_model();
    let kb = m.wear_gain();
    let s = Source::Model(m);
    let far = ResponseRequest {
        speed_ratio: 1.0,
        fmin: 1e6,
        fmax: 2e6,
        points: 3,
        independent_modes: false,
    };
    far.check().unwrap();
    let r = far.report(&s, None).unwrap();
    assert_eq!(r.frequency_hz, [1e6, 1.5e6, 2e6]);
    for g in &r.log_gain {
        assert!((g / kb.ln_1p() - 1.0).abs() < 1e-3, "{g}");
    }
    let band = Band {
        fmin_hz: 1e6,
        fmax_hz: 2e6,
    };
    let direct = response_report(&s, &r.frequency_hz, &band, 1.0, false).unwrap();
    assert_eq!(r, direct);
}

/// What the grid cannot mean and what a source cannot take, with the
/// fields named.
#[test]
fn response_refusals_name_the_fields() {
    let ok = ResponseRequest {
        speed_ratio: 1.0,
        fmin: 10.0,
        fmax: 2000.0,
        points: 400,
        independent_modes: false,
    };
    let fields = |r: ResponseRequest| -> Vec<String> {
        let e = r.check().unwrap_err();
        e.fields().iter().map(|f| f.to_string()).collect()
    };
    assert_eq!(
        fields(ResponseRequest {
            speed_ratio: 0.0,
            ..ok
        }),
        ["speed_ratio"]
    );
    assert_eq!(fields(ResponseRequest { fmin: -1.0, ..ok }), ["fmin"]);
    assert_eq!(
        fields(ResponseRequest { fmax: 5.0, ..ok }),
        ["fmax", "fmin"]
    );
    assert_eq!(fields(ResponseRequest { points: 0, ..ok }), ["points"]);
    let one = fields(ResponseRequest { points: 1, ..ok });
    assert_eq!(one[..3], ["points", "fmin", "fmax"]);
    let same = fields(ResponseRequest { fmax: 10.0, ..ok });
    assert_eq!(same[..3], ["fmin", "fmax", "points"]);
    let modes = ResponseRequest {
        independent_modes: true,
        ..ok
    };
    let e = modes.check_source(&track()).unwrap_err();
    assert_eq!(e.fields()[0].as_str(), "independent_modes");
    assert!(
        modes
            .check_source(&Source::Model(ModalModel::example(2e-7)))
            .is_ok()
    );
    let fitted = Source::Model(ModalModel::example_section_form(1e-5));
    let e = modes.check_source(&fitted).unwrap_err();
    assert_eq!(e.fields()[0].as_str(), "independent_modes");
    let e = ok.check_source(&fitted).unwrap_err();
    let named: Vec<String> = e.fields().iter().map(|f| f.to_string()).collect();
    assert_eq!(named[..3], ["fmin", "fmax", "speed_ratio"]);
}

/// The speeds of a run as the front ends ask for them
/// (`multipass::RunFlags`): N / F model passes; a drawn normal sequence
/// has the requested mean 1 and spread (to the sampling error of 20,000
/// draws: 4 standard errors); the refusals name the fields.
#[test]
fn run_flags_give_the_model_passes_and_the_drawn_spread() {
    use corrugation::multipass::{RunFlags, SpeedSequence};
    use corrugation::speed::Family;
    let f = RunFlags {
        passes: Some(20_000_000),
        acceleration: 1000.0,
        dist: Some(Family::Normal),
        std: Some(0.05),
        seed: Some(7),
        ..RunFlags::default()
    };
    f.check_cadence().unwrap();
    let n = f.model_passes().unwrap();
    assert_eq!(n, 20_000);
    let s = f.sequence(n).unwrap();
    assert_eq!(s.passes(), n);
    let r = s.ratios();
    let mean = r.iter().sum::<f64>() / n as f64;
    let var = r.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let se_mean = 0.05 / (n as f64).sqrt();
    assert!((mean - 1.0).abs() < 4.0 * se_mean, "{mean}");
    // The standard error of a sample std is about std / sqrt(2 n).
    let se_std = 0.05 / (2.0 * n as f64).sqrt();
    assert!((var.sqrt() - 0.05).abs() < 4.0 * se_std, "{}", var.sqrt());
    let constant = RunFlags {
        speed_ratio: Some(1.1),
        dist: None,
        ..f.clone()
    };
    assert_eq!(
        constant.sequence(3).unwrap(),
        SpeedSequence::Constant {
            ratio: 1.1,
            passes: 3
        }
    );
    let named = |e: corrugation::Error| -> Vec<String> {
        e.fields().iter().map(|f| f.to_string()).collect()
    };
    let odd = RunFlags {
        passes: Some(20_000_001),
        ..f.clone()
    };
    assert_eq!(
        named(odd.model_passes().unwrap_err()),
        ["passes", "acceleration"]
    );
    let none = RunFlags {
        passes: None,
        ..f.clone()
    };
    assert_eq!(
        named(none.model_passes().unwrap_err())[..2],
        ["speeds_file", "passes"]
    );
    let snap = RunFlags {
        snapshots: vec![0, 20_001],
        ..f.clone()
    };
    assert!(snap.check_snapshots(20_001).is_ok());
    assert_eq!(named(snap.check_snapshots(n).unwrap_err()), ["snapshots"]);
    let slow = RunFlags {
        checkpoint_seconds: Some(0.0),
        ..f
    };
    assert_eq!(
        named(slow.check_cadence().unwrap_err()),
        ["checkpoint_seconds"]
    );
}

/// The analytic solution's initial profile as the front ends ask for it:
/// z_0(x) of the defaults is the closed form of each shape (a sine of
/// 1e-9 m and 25 mm, a bump of 1e-6 m over [0, 1 mm)).
#[test]
fn the_profile_request_applies_the_documented_defaults() {
    use corrugation::analytic::request::{ProfileRequest, ProfileShape, position_count};
    let sine = ProfileRequest {
        shape: ProfileShape::Sine,
        amplitude: None,
        wavelength: None,
        bump_length: None,
        position: None,
    };
    let z0 = sine.initial_profile().unwrap();
    for x in [0.003, 0.01, 0.02] {
        let want = 1e-9 * (std::f64::consts::TAU * x / 0.025).sin();
        assert!((z0.value_at(x) - want).abs() < 1e-24, "{x}");
    }
    let bump = ProfileRequest {
        shape: ProfileShape::Bump,
        ..sine
    }
    .initial_profile()
    .unwrap();
    assert_eq!(bump.value_at(5e-4), 1e-6);
    assert_eq!(bump.value_at(2e-3), 0.0);
    // 0, dx, ..., <= length: floor(length / dx) + 1 positions.
    assert_eq!(position_count(None, Some(0.1), Some(0.003)).unwrap(), 34);
    let e = position_count(None, Some(1e3), Some(1e-6)).unwrap_err();
    let named: Vec<String> = e.fields().iter().map(|f| f.to_string()).collect();
    assert_eq!(named, ["length", "dx"]);
}

/// A generated profile takes its own parameters only (the table of
/// `simulate --help`: amplitude and wavelength a sine's, height and
/// position a step's and a bump's, the length a bump's, the spectrum and
/// seed a roughness's), each refusal naming the parameter; a measured
/// profile takes none and needs no kind.
#[test]
fn profile_flags_take_each_kinds_own_parameters() {
    use corrugation::profile::{ProfileFlags, ProfileKind};
    let kinds = [
        ProfileKind::Sine,
        ProfileKind::Step,
        ProfileKind::Bump,
        ProfileKind::Roughness,
    ];
    let own: [(&str, &[&str]); 4] = [
        ("sine", &["amplitude", "wavelength"]),
        ("step", &["height", "position"]),
        ("bump", &["height", "position", "bump_length"]),
        ("roughness", &["roughness_spectrum", "roughness_seed"]),
    ];
    let with = |kind: ProfileKind, p: &str| {
        let mut f = ProfileFlags {
            kind: Some(kind),
            ..ProfileFlags::default()
        };
        match p {
            "amplitude" => f.amplitude = Some(1e-6),
            "wavelength" => f.wavelength = Some(0.05),
            "height" => f.height = Some(1e-6),
            "position" => f.position = Some(0.1),
            "bump_length" => f.bump_length = Some(1e-3),
            "roughness_spectrum" => f.roughness_spectrum = true,
            _ => f.roughness_seed = Some(3),
        }
        f
    };
    let all = [
        "amplitude",
        "wavelength",
        "height",
        "position",
        "bump_length",
        "roughness_spectrum",
        "roughness_seed",
    ];
    for (kind, (name, params)) in kinds.into_iter().zip(own) {
        assert_eq!(kind.name(), name);
        for p in all {
            let r = with(kind, p).check();
            if params.contains(&p) {
                assert!(r.is_ok(), "{name} {p}");
            } else {
                let e = r.unwrap_err();
                assert_eq!(e.fields()[0].as_str(), p, "{name}");
            }
        }
    }
    let measured = ProfileFlags {
        measured: true,
        ..ProfileFlags::default()
    };
    assert!(measured.check().is_ok());
    let none = ProfileFlags::default().check().unwrap_err();
    assert_eq!(none.fields()[0].as_str(), "profile_csv");
}
