//! `site` on a physical file with a `[track]` (issue 12 section 3, issue 14
//! section 1): the example site examples/site/track.toml on the example
//! discrete 60E1 track, checked against the growth analysis and the linear
//! limit on receptances computed directly (no table, no site code), and
//! the contact-filter flag on and off.

use std::path::Path;

use corrugation::growth::limit::{central_range, linear_limit_on_track_over};
use corrugation::growth::receptance::{Band, expected_log_gain_on};
use corrugation::growth::report::GrowthRequest;
use corrugation::growth::report::track_growth_report;
use corrugation::pass::ContactFilter;
use corrugation::physical::track::{TrackDerivation, derive_track};
use corrugation::site::{SiteAssessment, SiteDynamics, SiteFile, SiteInputs, assess};
use corrugation::speed::SpeedDistribution;

const SITE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/site/track.toml");
const TRACK: &str = include_str!("../../examples/track-60e1-physical.toml");
/// 20 log10(e): dB per neper.
const DB_PER_NP: f64 = 20.0 / std::f64::consts::LN_10;

fn inputs() -> SiteInputs {
    let text = std::fs::read_to_string(SITE).unwrap();
    let f = SiteFile::from_toml_str(&text)
        .unwrap()
        .relative_to(Path::new(SITE).parent().unwrap());
    f.inputs(Some(Path::new(SITE)), |p: &Path| std::fs::read_to_string(p))
        .unwrap()
}

/// The track at the observed mean speed, not tabulated.
fn track_at(v: f64, filter: Option<ContactFilter>) -> TrackDerivation {
    let mut d = derive_track(TRACK, None, None).unwrap();
    d.transfer = d.transfer.clone().with_mean_speed(v).unwrap();
    if let Some(f) = filter {
        d.transfer = d.transfer.clone().with_filter(f);
    }
    d
}

fn observed_dist(inputs: &SiteInputs) -> (f64, SpeedDistribution, Vec<f64>) {
    let e = SpeedDistribution::empirical_from_speeds(&inputs.speeds).unwrap();
    // Sorted: the central 99 % is read off the cumulative weights.
    let mut ratios = e.ratios.clone();
    ratios.sort_by(f64::total_cmp);
    (e.mean_speed, e.distribution(), ratios)
}

/// Per band: the growth at the centre and the linear limit against the
/// direct computation on the untabulated transfer; the observed G_r
/// against `growth --physical`'s report.
fn check_against_direct(a: &SiteAssessment, inputs: &SiteInputs, d: &TrackDerivation) {
    let (v, dist, ratios) = observed_dist(inputs);
    assert_eq!(a.observed.passes, inputs.speeds.len(), "no row left out");
    assert!((a.observed.mean_speed_ms / v - 1.0).abs() < 1e-12);
    let tf = &d.transfer;
    // G_r: the site's tabulated search vs the growth report (its own
    // table over the default band): within 1e-3 (tables' interpolation
    // error < 1e-4 of G, the peak's refinement).
    let r = track_growth_report(
        d,
        &dist,
        &GrowthRequest::named("empirical"),
        &Band::default(),
    )
    .unwrap();
    assert!(
        (a.observed.growth_rate / r.growth_rate - 1.0).abs() < 1e-3,
        "{} vs {}",
        a.observed.growth_rate,
        r.growth_rate
    );
    let kb_db = DB_PER_NP * 1000.0 * tf.wear_gain() / d.wear_acceleration;
    let weights = vec![1.0 / ratios.len() as f64; ratios.len()];
    let range = central_range(&ratios, &weights);
    let f = a.forecast.as_ref().unwrap();
    for b in &f.bands {
        let w = std::f64::consts::TAU * v / b.centre_m;
        let direct = expected_log_gain_on(tf, &dist, w, false).unwrap().value;
        let direct_db = DB_PER_NP * 1000.0 * direct / d.wear_acceleration;
        // Tolerance 1e-3 K_b in dB per 1000 passes: the table's
        // interpolation error (< 1e-4 of G) times |d ln|A| / d ln G| <= ~K_b.
        assert!(
            (b.observed_db_per_1000_passes_at_centre - direct_db).abs() <= 1e-3 * kb_db,
            "{} mm: {} vs {direct_db}",
            b.nominal_mm,
            b.observed_db_per_1000_passes_at_centre
        );
        let lim = linear_limit_on_track_over(tf, d.contact.load, range, w, tf.grid_step())
            .unwrap()
            .amplitude_m
            .unwrap();
        let site = b.linear_limit_amplitude_m.unwrap();
        assert!(
            (site / lim - 1.0).abs() < 1e-3,
            "{} mm: {site} vs {lim}",
            b.nominal_mm
        );
        let level = 20.0 * (site / (2f64.sqrt() * 1e-6)).log10();
        assert!((b.linear_limit_db.unwrap() - level).abs() < 1e-9);
    }
}

#[test]
fn the_example_site_on_the_track_agrees_with_the_direct_path_and_drops_the_flag() {
    let inputs = inputs();
    assert!(inputs.model.is_track());
    assert_eq!(inputs.model.filter().name(), "hertz");
    let a = assess(&inputs).unwrap();
    let (v, _, _) = observed_dist(&inputs);
    check_against_direct(&a, &inputs, &track_at(v, None));
    let f = a.forecast.as_ref().unwrap();
    assert_eq!(f.contact_filter, Some("hertz"));
    assert!(f.bands.iter().all(|b| !b.contact_filter_warning));
    // The contact length defaults to twice the Hertz semi-axis (6.2354 mm).
    assert!((inputs.contact_length_m * 1e3 - 2.0 * 6.2354).abs() < 1e-3);
    let json = a.to_value();
    assert_eq!(json["forecast"]["contact_filter"], "hertz");
    assert_eq!(json["track"]["contact_position"], "midspan");
    assert!(json["optimal"]["policy"]["model"]["kind"] == "receptance");
    // The spread lowers the growth, and the policy lowers it further.
    assert!(a.observed.growth_rate < a.constant_speed.growth_rate);
    assert!(a.optimal.growth_rate <= a.observed.growth_rate * (1.0 + 1e-3));
    assert!(a.time_to_limit.unwrap().observed.passes.is_some());
}

#[test]
fn without_the_filter_the_short_bands_are_flagged_and_grow_faster() {
    let mut inputs = inputs();
    inputs.limit = None;
    let SiteDynamics::Track(d) = &inputs.model else {
        panic!("a track")
    };
    let off = TrackDerivation {
        transfer: d.transfer.clone().with_filter(ContactFilter::None),
        ..(**d).clone()
    };
    let filtered = assess(&inputs).unwrap();
    inputs.model = SiteDynamics::from(off);
    let a = assess(&inputs).unwrap();
    let f = a.forecast.as_ref().unwrap();
    assert_eq!(f.contact_filter, None);
    assert!(a.to_value()["forecast"].get("contact_filter").is_none());
    let contact = inputs.contact_length_m;
    for (b, bf) in f
        .bands
        .iter()
        .zip(&filtered.forecast.as_ref().unwrap().bands)
    {
        assert_eq!(b.contact_filter_warning, b.centre_m < 2.0 * contact);
        assert!(!bf.contact_filter_warning);
    }
    assert!(f.bands.iter().any(|b| b.contact_filter_warning));
    // H(k)^2 <= 1 attenuates the short wavelengths: at the shortest band
    // (5 mm, k a = 7.8) the filtered growth at the centre is below the
    // unfiltered one, which tends to K_b (1 - D -> 1).
    let (short, short_f) = (
        f.bands.last().unwrap(),
        filtered.forecast.as_ref().unwrap().bands.last().unwrap(),
    );
    assert!(
        short_f.observed_db_per_1000_passes_at_centre.abs()
            < short.observed_db_per_1000_passes_at_centre.abs()
    );
    let (v, _, _) = observed_dist(&inputs);
    check_against_direct(&a, &inputs, &track_at(v, Some(ContactFilter::None)));
}
