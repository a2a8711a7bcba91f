//! The reports a front end prints beside the files it writes: the short
//! summary of a site assessment ([`site_summary`]). Pure text of the
//! results (the numbers as the site's report.md writes them,
//! [`corrugation::site::markdown`]).

use std::path::Path;

use corrugation::site::markdown::{limit_sentence, sig3, whole};
use corrugation::site::{CrossingReport, SiteAssessment};

/// The summary of a site assessment a front end prints once it has written
/// the assessment's files to `dir` (the command line's `site --out-dir`):
/// the passes kept (and the rows left out as outliers, the first ten), the
/// mean speed and passes a day, G_r per pass at constant speed, under the
/// observed speeds and under the optimal policy with its speed ratios, the
/// time to the limit where there is one, and the files written
/// (`site.json`, `report.md`, `site.png`).
pub fn site_summary(a: &SiteAssessment, dir: &Path) -> String {
    let o = &a.observed;
    let l = &o.limits_from;
    let mut s = format!(
        "site assessment: {} passes kept of {} rows",
        whole(Some(o.passes as f64)),
        whole(Some(o.log_rows as f64))
    );
    if !o.excluded_rows.is_empty() {
        let rows: Vec<String> = o
            .excluded_rows
            .iter()
            .take(10)
            .map(|e| e.row.to_string())
            .collect();
        s.push_str(&format!(
            " ({} left out as outliers: row{} {}{})",
            o.excluded_rows.len(),
            if o.excluded_rows.len() == 1 { "" } else { "s" },
            rows.join(", "),
            if o.excluded_rows.len() > 10 {
                ", ..."
            } else {
                ""
            }
        ));
    }
    s.push_str(&format!(
        ", mean {:.1} km/h, {} passes a day\n",
        o.mean_speed_kmh,
        whole(Some(a.passes_per_day))
    ));
    s.push_str(&format!(
        "growth rate G_r per pass: constant speed {}, observed {}, optimal policy {} (speed ratios {} to {})\n",
        sig3(Some(a.constant_speed.growth_rate)),
        sig3(Some(o.growth_rate)),
        sig3(Some(a.optimal.growth_rate)),
        sig3(Some(l.min_ratio)),
        sig3(Some(l.max_ratio))
    ));
    if let Some(t) = &a.time_to_limit {
        let when = |c: &CrossingReport| match (c.days, &c.note) {
            (Some(d), None) => format!("{} days ({} passes)", whole(Some(d)), whole(c.passes)),
            (_, Some(n)) => n.clone(),
            (None, None) => "n/a".into(),
        };
        s.push_str(&format!(
            "time to the limit ({}): observed speeds {}, optimal policy {}\n",
            limit_sentence(&t.limit),
            when(&t.observed),
            when(&t.optimal)
        ));
    }
    let f = |name: &str| dir.join(name).display().to_string();
    s.push_str(&format!(
        "written: {}, {}, {}\n",
        f("site.json"),
        f("report.md"),
        f("site.png")
    ));
    s
}
