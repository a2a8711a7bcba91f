//! The site report in Markdown ([`corrugation::site::markdown`]) against
//! the assessment it reports: every section of the example site, the
//! growth rates, passes and speeds of the document (rounded as the report
//! says) in their rows, and nothing but what the document holds.

use std::path::Path;

use corrugation::site::markdown::{sig3, whole};
use corrugation::site::{SiteFile, assess, markdown};

const SITE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/site/site.toml");

#[test]
fn the_report_of_the_example_site_gives_the_document_s_numbers() {
    let text = std::fs::read_to_string(SITE).unwrap();
    let f = SiteFile::from_toml_str(&text)
        .unwrap()
        .relative_to(Path::new(SITE).parent().unwrap());
    let inputs = f
        .inputs(Some(Path::new(SITE)), |p: &Path| std::fs::read_to_string(p))
        .unwrap();
    let a = assess(&inputs).unwrap();
    let md = markdown(&a);
    assert!(md.starts_with("# Corrugation site assessment\n\n"));
    for heading in ["## Speed log", "## Growth rate", "## Notes"] {
        assert_eq!(md.matches(heading).count(), 1, "{heading}");
    }
    assert_eq!(
        md.contains("## Time to the limit"),
        a.time_to_limit.is_some()
    );
    assert_eq!(
        md.contains("## Roughness spectrum forecast"),
        a.forecast.is_some()
    );
    let kept = format!("({} passes kept", whole(Some(a.observed.passes as f64)));
    assert!(md.contains(&kept), "{kept}");
    let observed = format!("| observed | {} |", sig3(Some(a.observed.growth_rate)));
    let constant = format!(
        "| constant (mean speed) | {} |",
        sig3(Some(a.constant_speed.growth_rate))
    );
    assert!(md.contains(&observed) && md.contains(&constant), "{md}");
    for n in &a.notes {
        assert!(md.contains(&format!("* {n}\n")));
    }
    // Rounded for reading: a rate of the document to 3 significant digits.
    let g = a.observed.growth_rate;
    let shown: f64 = sig3(Some(g)).replace(',', "").parse().unwrap();
    assert!((shown / g - 1.0).abs() < 5e-3, "{shown} vs {g}");
}
