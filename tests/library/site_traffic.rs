//! `site` with a traffic of several train types (`[[traffic]]`, issue 22
//! section 3): one entry against `train =`, two entries of one type
//! against one entry with their sum, the per-day growth of a two-type mix
//! against each type's own growth evaluated directly (untabulated rail, at
//! its own mean speed, averaged over its own log), and the policy's
//! objective against the weighted sum of the types' ln|A|.

use std::path::Path;
use std::sync::OnceLock;

use corrugation::formats::{SpeedUnit, parse_speed_log_rows};
use corrugation::growth::receptance::{Band, LogGain, expected_log_gain_on};
use corrugation::optimize::traffic::{TrafficMember, TrafficPolicyPass};
use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits, PolicyPass};
use corrugation::pass::train::TrainTransfer;
use corrugation::physical::{track::derive_track, train::derive_train};
use corrugation::site::{
    SiteAssessment, SiteDynamics, SiteFile, SiteInputs, SiteTrain, assess, estimate_train_work,
};
use corrugation::speed::SpeedDistribution;
use corrugation::train::Train;
use proptest::prelude::*;

const EX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
const TRACK: &str = include_str!("../../examples/track-60e1-physical.toml");

/// A site on the example track (no profile) with the TOML lines `body`;
/// `trolley.toml` is a one-wheel train.
fn inputs(body: &str) -> SiteInputs {
    let text = format!(
        "physical = \"{EX}/track-60e1-physical.toml\"\nspeeds_log = \"{EX}/site/speeds.csv\"\nspeed_unit = \"kmh\"\n{body}"
    );
    let f = SiteFile::from_toml_str(&text).unwrap();
    f.inputs(None, |p: &Path| {
        if p.ends_with("trolley.toml") {
            Ok("name = \"trolley\"\n[[wheel]]\noffset = 0.0\n".to_string())
        } else {
            std::fs::read_to_string(p)
        }
    })
    .unwrap()
}

fn entry(train: &str, passes: f64, log: Option<&str>) -> String {
    let log = log.map_or(String::new(), |l| {
        format!("speeds_log = \"{EX}/site/{l}\"\n")
    });
    format!("[[traffic]]\ntrain = \"{train}\"\npasses_per_day = {passes}\n{log}")
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b} (rel {rel})"
    );
}

/// The site with one `[[traffic]]` entry, the bogie at 120 passes a day
/// (assessed once for the two tests that read it).
fn one_bogie_entry() -> &'static SiteAssessment {
    static ONE: OnceLock<SiteAssessment> = OnceLock::new();
    ONE.get_or_init(|| {
        let bogie = format!("{EX}/train-bogie.toml");
        assess(&inputs(&entry(&bogie, 120.0, None))).unwrap()
    })
}

/// One `[[traffic]]` entry is `train =` with the same passes a day: the
/// same JSON, number for number, `traffic` (one entry, share 1) included.
#[test]
fn one_entry_is_the_train() {
    let bogie = format!("{EX}/train-bogie.toml");
    let one = one_bogie_entry();
    let train = assess(&inputs(&format!(
        "train = \"{bogie}\"\npasses_per_day = 120\n"
    )))
    .unwrap();
    assert_eq!(one.to_value(), train.to_value());
    let t = one.traffic.as_ref().unwrap();
    assert_eq!(t.len(), 1);
    assert_eq!(
        (t[0].share_of_passes, t[0].share_of_peak_growth),
        (1.0, 1.0)
    );
    assert_eq!(t[0].wheels, 2);
    let g = one.traffic_growth.as_ref().unwrap();
    close(
        g.log_growth_per_day,
        120.0 * one.observed.growth_rate.ln_1p(),
        1e-12,
        "per day",
    );
}

/// Two entries of one train type with n1 and n2 passes a day are one
/// entry with n1 + n2 (the mix pass's path against the train's): the
/// growth under the observed speeds, at constant speed and under the
/// policy, and the EN 13231-3 peaks, within 1e-6; each entry's share of
/// the peak growth is its share of the passes.
#[test]
fn two_entries_of_one_type_are_one_with_the_sum() {
    let bogie = format!("{EX}/train-bogie.toml");
    let two = assess(&inputs(
        &(entry(&bogie, 80.0, None) + &entry(&bogie, 40.0, None)),
    ))
    .unwrap();
    let one = one_bogie_entry();
    assert_eq!(two.passes_per_day, 120.0);
    let pairs = [
        (
            two.observed.growth_rate,
            one.observed.growth_rate,
            "observed",
        ),
        (
            two.observed.dominant_wavelength_m,
            one.observed.dominant_wavelength_m,
            "observed peak wavelength",
        ),
        (
            two.constant_speed.growth_rate,
            one.constant_speed.growth_rate,
            "constant speed",
        ),
        (two.optimal.growth_rate, one.optimal.growth_rate, "optimal"),
    ];
    for (a, b, what) in pairs {
        close(a, b, 1e-6, what);
    }
    for (a, b) in two.en13231_bands.iter().zip(&one.en13231_bands) {
        close(
            a.observed_peak_log_gain_per_pass,
            b.observed_peak_log_gain_per_pass,
            1e-6,
            "EN band peak",
        );
    }
    let t = two.traffic.as_ref().unwrap();
    close(t[0].share_of_peak_growth, 2.0 / 3.0, 1e-12, "share");
    close(t[1].share_of_peak_growth, 1.0 / 3.0, 1e-12, "share");
    let (g2, g1) = (
        two.traffic_growth.as_ref().unwrap(),
        one.traffic_growth.as_ref().unwrap(),
    );
    close(
        g2.log_growth_per_day,
        g1.log_growth_per_day,
        1e-6,
        "per day",
    );
}

/// Speeds (m/s) of an example speed log in km/h.
fn speeds(file: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(format!("{EX}/site/{file}")).unwrap();
    (parse_speed_log_rows(&text, Some(SpeedUnit::Kmh)).unwrap())
        .into_iter()
        .map(|(_, v)| v)
        .collect()
}

/// ln g of a train of `offsets` on the example track under the speed log
/// `file` at wavelength `lambda` (m), per train pass: E[ln|A(i 2 pi V /
/// lambda; a)|] over the log's own ratios at its own mean V, the rail
/// evaluated directly (no table).
fn own_growth(offsets: &[f64], file: &str, lambda: f64) -> f64 {
    let d = derive_track(TRACK, None, None).unwrap();
    let t = derive_train(&d, &Train::at_offsets(offsets).unwrap()).unwrap();
    let e = SpeedDistribution::empirical_from_speeds(&speeds(file)).unwrap();
    let tf = t.transfer.clone().with_mean_speed(e.mean_speed).unwrap();
    let w = std::f64::consts::TAU * e.mean_speed / lambda;
    expected_log_gain_on(&tf, &e.distribution(), w, false)
        .unwrap()
        .value
}

/// The per-day growth of the bogie (150 a day, the site's log, ~80 km/h)
/// and a one-wheel trolley (50 a day, its own log, ~60 km/h) at a few
/// wavelengths (at the traffic's reference speed) is 150 ln g_bogie + 50
/// ln g_trolley, each evaluated directly at its own speeds: within 1e-4 of
/// the largest term (the rail tables' error; the averages over the logs are
/// exact sums). The traffic's peak lies in its own growth curve.
#[test]
fn mix_per_day_is_the_sum_of_the_types() {
    let a = assess(&inputs(
        &(entry(&format!("{EX}/train-bogie.toml"), 150.0, None)
            + &entry("trolley.toml", 50.0, Some("speeds-trolley.csv"))),
    ))
    .unwrap();
    let t = a.traffic.as_ref().unwrap();
    assert_eq!((t[0].excluded_rows, t[1].excluded_rows), (0, 0));
    assert_eq!(a.passes_per_day, 200.0);
    let np_per_db = 1.0 / (1000.0 * 20.0 * std::f64::consts::LOG10_E);
    for lambda in [0.012, 0.0195, 0.035, 0.06, 0.11] {
        let mix = a.growth_db_per_1000_passes(&[lambda]).observed_db[0] * np_per_db;
        let per_day = a.passes_per_day * mix;
        let b = 150.0 * own_growth(&[0.0, 2.5], "speeds.csv", lambda);
        let w = 50.0 * own_growth(&[0.0], "speeds-trolley.csv", lambda);
        let scale = b.abs().max(w.abs());
        assert!(
            (per_day - (b + w)).abs() <= 1e-4 * scale,
            "{lambda} m: {per_day} vs {b} + {w}"
        );
    }
    let g = a.traffic_growth.as_ref().unwrap();
    close(
        g.log_growth_per_day,
        200.0 * a.observed.growth_rate.ln_1p(),
        1e-12,
        "per day vs per mix pass",
    );
    let shares: f64 = t.iter().map(|x| x.share_of_peak_growth).sum();
    close(shares, 1.0, 1e-12, "shares of the peak growth");
    assert!(g.optimal_log_growth_per_day <= g.log_growth_per_day * (1.0 + 1e-3));
    close(
        g.reference_speed_ms,
        0.75 * t[0].mean_speed_ms + 0.25 * t[1].mean_speed_ms,
        1e-12,
        "reference speed",
    );
    close(
        a.observed.mean_speed_ms,
        g.reference_speed_ms,
        1e-12,
        "mean speed",
    );
    let v = a.to_value();
    assert_eq!(v["traffic"][1]["name"], "trolley");
    assert!(v.get("wheels").is_none() && v.get("train").is_none());
    assert!(a.notes.iter().any(|n| n.contains("mix pass")));
}

/// A policy pass and its types evaluated directly: (transfer, V_i / V_ref,
/// w_i).
type Prepared = (TrafficPolicyPass, Vec<(TrainTransfer, f64, f64)>);

/// The bogie at 22 m/s and a one-wheel train at 17 m/s, 3 : 1, on the
/// example track, prepared for a policy within 0.85-1.15 (once).
fn policy_pass() -> &'static Prepared {
    static PASS: OnceLock<Prepared> = OnceLock::new();
    PASS.get_or_init(prepare)
}

fn prepare() -> Prepared {
    let d = derive_track(TRACK, None, None).unwrap();
    let v_ref = 0.75 * 22.0 + 0.25 * 17.0;
    let mut members = Vec::new();
    let mut direct = Vec::new();
    for (offsets, v, w) in [(&[0.0, 2.5][..], 22.0, 0.75), (&[0.0][..], 17.0, 0.25)] {
        let t = derive_train(&d, &Train::at_offsets(offsets).unwrap()).unwrap();
        let tf = t.transfer.clone().with_mean_speed(v).unwrap();
        direct.push((tf.clone(), v / v_ref, w));
        members.push(TrafficMember::new(
            "type",
            tf,
            t.contacts.clone(),
            v / v_ref,
            w,
        ));
    }
    let limits = PolicyLimits {
        min_ratio: 0.85,
        max_ratio: 1.15,
        max_std: None,
        mean: MeanConstraint::MeanSpeed,
    };
    let band = Band {
        fmin_hz: 100.0,
        fmax_hz: 2000.0,
    };
    let pass = TrafficPolicyPass::new(members, v_ref, &limits, &OptimizeSettings::default(), &band)
        .unwrap();
    (pass, direct)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// The mix policy's objective as the policy pass evaluates it (its
    /// rails tabulated) is sum_i w_i ln|A_i(i w V_i / V_ref; a)| of the
    /// types evaluated directly, at sample points over the band and the
    /// policy's ratios: within 1e-5 of the largest term or of sum_i |w_i
    /// K_b,i|, whichever is larger (the tables' error: ln|A_i| is K_b,i
    /// times a number of order one, and the tables' relative error moves it
    /// by that much of K_b,i even where a term crosses zero; proptest
    /// found f = 988.89 Hz, a = 1.0132, every term near 0 and a difference
    /// of 5.4e-13).
    #[test]
    fn policy_objective_is_the_weighted_sum(f in 100.0f64..2000.0, a in 0.85f64..1.15) {
        policy_objective_matches(f, a);
    }
}

/// The check of `policy_objective_is_the_weighted_sum` at one f (Hz) and
/// speed ratio a.
fn policy_objective_matches(f: f64, a: f64) {
    let (pass, direct) = policy_pass();
    let w = std::f64::consts::TAU * f;
    let got = pass.gains()[0].log_gain(w, a);
    let terms: Vec<f64> = direct
        .iter()
        .map(|(tf, scale, weight)| weight * tf.log_gain(w * scale, a))
        .collect();
    let want: f64 = terms.iter().sum();
    let kb: f64 = direct
        .iter()
        .map(|(tf, _, weight)| (weight * tf.wear_gain()).abs())
        .sum();
    let scale = terms.iter().fold(kb, |m, t| m.max(t.abs()));
    assert!((got - want).abs() <= 1e-5 * scale, "{got} vs {want}");
}

/// A case proptest found (f = 988.89 Hz, a = 1.0132), where every term is near 0.
#[test]
fn policy_objective_where_the_terms_cross_zero() {
    policy_objective_matches(988.89, 1.0132);
}

/// The work of a traffic is the sum of its types' works, each estimated as
/// the site of its own train (`train =` with its speeds and passes a day).
#[test]
fn traffic_work_is_the_sum_of_the_types() {
    let mix = inputs(
        &(entry(&format!("{EX}/train-bogie.toml"), 150.0, None)
            + &entry("trolley.toml", 50.0, Some("speeds-trolley.csv"))),
    );
    let total = estimate_train_work(&mix).unwrap();
    let SiteDynamics::Traffic(t) = &mix.model else {
        panic!("a traffic")
    };
    let (mut seconds, mut samples, mut nodes) = (0.0, 0, 0);
    for ty in &t.types {
        let one = SiteInputs::new(
            SiteDynamics::Train(Box::new(SiteTrain {
                track: t.track.clone(),
                train: ty.train.clone(),
                file: String::new(),
            })),
            ty.speeds.clone(),
            ty.passes_per_day,
        );
        let e = estimate_train_work(&one).unwrap();
        seconds += e.seconds_one_thread;
        samples += e.line_samples;
        nodes += e.observed_nodes;
    }
    close(total.seconds_one_thread, seconds, 1e-12, "seconds");
    assert_eq!((total.line_samples, total.observed_nodes), (samples, nodes));
    assert_eq!(total.wheels, 2);
}
