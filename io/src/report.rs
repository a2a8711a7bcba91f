//! The reports a front end prints beside the files it writes: the short
//! summary of a site assessment ([`site_summary`], the numbers as the
//! site's report.md writes them,
//! [`corrugation::site::markdown`](mod@corrugation::site::markdown)) and
//! the closing lines of the paper's reproduction ([`paper_summary`]), and
//! what a sized run is, for the budget's messages
//! ([`describe_policy_work`], [`site_train_work`]), and where it is, for a
//! progress display ([`policy_progress`], [`site_progress`]). Pure text of the
//! results and estimates.

use std::path::Path;

use corrugation::growth::AcceleratedWearError;
use corrugation::optimize::{Progress, WorkEstimate};
use corrugation::paper::PaperRun;
use corrugation::site::markdown::{limit_sentence, sig3, whole};
use corrugation::site::{
    CrossingReport, SiteAssessment, SiteDynamics, SiteInputs, SiteProgress, TrainWorkEstimate,
};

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

/// The closing lines of the paper's reproduction, each ending in a newline:
/// how many figures and the report were written to `out` in `seconds`, how
/// many of the claims hold, and every claim that does not (its figure,
/// what the paper says, what we find).
pub fn paper_summary(run: &PaperRun, out: &Path, seconds: f64) -> String {
    let failed: Vec<_> = run.claims.iter().filter(|c| !c.holds).collect();
    let mut s = format!(
        "wrote {} figures and report.md/report.html to {} in {seconds:.1} s; {} of {} claims hold\n",
        run.figures.len(),
        out.display(),
        run.claims.len() - failed.len(),
        run.claims.len()
    );
    for c in failed {
        s.push_str(&format!(
            "  claim not reproduced ({}): {} — we find {}\n",
            c.figure, c.paper_says, c.we_find
        ));
    }
    s
}

/// Where an optimisation is, for a progress display: the relative gap
/// (verified peak - LP bound) / |LP bound| after each LP solve, then the
/// comparison with the conventional distributions.
pub fn policy_progress(p: Progress) -> String {
    match p {
        Progress::LpSolve {
            iteration,
            relative_gap,
        } => format!("LP solve {iteration}: relative gap {relative_gap:.2e}"),
        Progress::Comparing => "comparing with the conventional distributions".into(),
    }
}

/// Where a site assessment is, for a progress display: its stages, the
/// optimal policy's as [`policy_progress`] says (its LP solves "optimal
/// policy, LP solve ...").
pub fn site_progress(p: SiteProgress) -> String {
    match p {
        SiteProgress::ObservedGrowth => "growth under the observed speeds".into(),
        SiteProgress::Policy(p @ Progress::LpSolve { .. }) => {
            format!("optimal policy, {}", policy_progress(p))
        }
        SiteProgress::Policy(p) => policy_progress(p),
        SiteProgress::Forecast => "forecasting the roughness spectrum".into(),
    }
}

/// The error of the accelerated-wear shortcut `e` (the real model's
/// wear gain read as the real per-pass K_b, at constant speed), as a front
/// end says it before the run: the factor F, the growth peak (Hz), the
/// exact error there in ln amplitude and in % (exp(error) - 1), and the
/// estimate of eq (36) in %.
pub fn acceleration_note(e: &AcceleratedWearError) -> String {
    format!(
        "accelerated wear F = {}: exact error of the shortcut at the growth peak \
         ({:.2} Hz) = {:.4e} in ln amplitude ({:.4e} %); eq (36) estimate {:.4e} %",
        e.factor,
        e.peak_frequency_hz,
        e.exact_log_error_at_real_peak,
        100.0 * e.exact_log_error_at_real_peak.exp_m1(),
        e.paper_estimate_percent
    )
}

/// What an optimisation is, for the budget's messages: its atoms, models,
/// LP rows, verification points and candidate nodes ([`WorkEstimate`]).
pub fn describe_policy_work(e: &WorkEstimate) -> String {
    format!(
        "the optimisation ({} atoms, {} model{}, about {} LP rows, {} verification points, {} candidate nodes)",
        e.atoms,
        e.models,
        if e.models == 1 { "" } else { "s" },
        e.lp_rows,
        e.grid_points,
        e.candidate_nodes
    )
}

/// What the site assessment of a train (or a traffic of train types) of
/// `inputs` is, for the budget's messages: its wheels, distinct speeds,
/// search points and samples over the profile's lines
/// ([`TrainWorkEstimate`]).
pub fn site_train_work(inputs: &SiteInputs, e: &TrainWorkEstimate) -> String {
    let of = match &inputs.model {
        SiteDynamics::Traffic(t) => format!(
            "a traffic of {} train types (the longest of {} wheels)",
            t.types.len(),
            e.wheels
        ),
        _ => format!("a train of {} wheels", e.wheels),
    };
    format!(
        "the site assessment of {of} ({} distinct speeds, {} search points, {} samples over the profile's lines)",
        e.observed_nodes, e.search_points, e.line_samples
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::paper::Claim;

    #[test]
    fn the_acceleration_note_gives_the_error_in_ln_amplitude_and_in_percent() {
        let model = corrugation::physical::table1_model();
        let dist = corrugation::speed::SpeedDistribution::Constant;
        let opts = corrugation::growth::GrowthOptions::default();
        let e =
            corrugation::growth::accelerated_wear_error(&model, &dist, 100.0, 1e4, &opts).unwrap();
        let note = acceleration_note(&e);
        assert!(note.starts_with("accelerated wear F = 100: "), "{note}");
        // The two forms of the error agree: % = 100 (exp(ln error) - 1).
        let number_before = |tail: &str| -> f64 {
            let end = note.find(tail).unwrap();
            let start = note[..end].rfind(' ').unwrap() + 1;
            note[start..end].trim_start_matches('(').parse().unwrap()
        };
        let log_error = number_before(" in ln amplitude");
        let percent = number_before(" %);");
        let expected = 100.0 * log_error.exp_m1();
        assert!(
            (percent - expected).abs() <= 1e-3 * expected.abs().max(1e-300),
            "{note}"
        );
        assert!(note.contains(&format!("({:.2} Hz)", e.peak_frequency_hz)));
    }

    #[test]
    fn a_policy_work_counts_its_models() {
        let mut e = WorkEstimate {
            models: 1,
            atoms: 41,
            column_nodes: 0,
            lp_rows: 900,
            grid_points: 2000,
            candidate_nodes: 12,
            log_gain_evaluations: 0.0,
            simplex_work: 0.0,
            bytes: 0.0,
        };
        assert_eq!(
            describe_policy_work(&e),
            "the optimisation (41 atoms, 1 model, about 900 LP rows, 2000 verification points, 12 candidate nodes)"
        );
        e.models = 9;
        assert!(describe_policy_work(&e).contains("9 models"));
    }

    #[test]
    fn a_site_tells_its_policy_solves_as_the_policy_does() {
        let solve = Progress::LpSolve {
            iteration: 3,
            relative_gap: 1.25e-3,
        };
        assert_eq!(policy_progress(solve), "LP solve 3: relative gap 1.25e-3");
        assert_eq!(
            site_progress(SiteProgress::Policy(solve)),
            format!("optimal policy, {}", policy_progress(solve))
        );
        assert_eq!(
            site_progress(SiteProgress::Policy(Progress::Comparing)),
            policy_progress(Progress::Comparing)
        );
    }

    #[test]
    fn the_paper_summary_names_every_claim_that_does_not_hold() {
        let claim = |figure: &str, holds| Claim {
            figure: figure.into(),
            paper_says: format!("{figure} peaks at 300 Hz"),
            we_find: "297.6 Hz".into(),
            holds,
        };
        let run = PaperRun {
            claims: vec![claim("fig 3", true), claim("fig 9", false)],
            ..PaperRun::default()
        };
        assert_eq!(
            paper_summary(&run, Path::new("out/paper"), 12.345),
            "wrote 0 figures and report.md/report.html to out/paper in 12.3 s; 1 of 2 claims hold\n  \
             claim not reproduced (fig 9): fig 9 peaks at 300 Hz — we find 297.6 Hz\n"
        );
    }
}
