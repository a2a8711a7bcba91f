//! The site report in Markdown: the `report.md` of `corrugation site`,
//! from a [`SiteAssessment`] (the document `site.json` holds in full): the
//! speed log and its outliers, the growth rates G_r per pass under the
//! constant, observed and optimal speeds with the conventional
//! distributions, the time to the limit, and the forecast one-third-octave
//! levels (dB re 1 um) and peak-to-peak depth (mm). Pure: text from
//! numbers; the front end writes it.
//!
//! # Example
//! ```
//! use corrugation::site::markdown::{sig3, whole};
//! assert_eq!(whole(Some(1442593.4)), "1,442,593");
//! assert_eq!(whole(Some(-1234.0)), "-1,234");
//! assert_eq!(whole(None), "n/a");
//! assert_eq!(sig3(Some(1.9734e-6)), "1.97e-6");
//! assert_eq!(sig3(Some(12.345)), "12.3");
//! assert_eq!(sig3(Some(0.5)), "0.500");
//! assert_eq!(sig3(Some(f64::NAN)), "n/a");
//! ```

use super::{CrossingReport, Forecast, LimitReport, SiteAssessment};

/// A whole number with thousands separators for the report (1442593 ->
/// `1,442,593`, rounded); `n/a` where missing or not finite.
pub fn whole(v: Option<f64>) -> String {
    let Some(x) = v.filter(|x| x.is_finite()) else {
        return "n/a".into();
    };
    if x.abs() >= 1e15 {
        return format!("{x:.3e}");
    }
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if x.round() < 0.0 {
        out.insert(0, '-');
    }
    out
}

/// A number to 3 significant digits for the report: scientific below 1e-3
/// (`1.97e-6`), a whole number with separators from 1000; `n/a` where
/// missing or not finite (the JSON has the full precision).
pub fn sig3(v: Option<f64>) -> String {
    match v.filter(|x| x.is_finite()) {
        Some(0.0) => "0".into(),
        Some(x) if x.abs() < 1e-3 => format!("{x:.2e}"),
        Some(x) if x.abs() >= 999.5 => whole(Some(x)),
        Some(x) => {
            let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.decimals$}")
        }
        None => "n/a".into(),
    }
}

/// `x`, or NaN where the JSON has null (not finite).
fn finite_or_nan(x: f64) -> f64 {
    if x.is_finite() { x } else { f64::NAN }
}

/// A number as the JSON writes it.
fn json_number(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| "null".into())
}

/// The growth table and the comparisons.
fn growth_md(a: &SiteAssessment, s: &mut String) {
    s.push_str("## Growth rate\n\n| speeds | G_r per pass | dominant wavelength (mm) | frequency (Hz) |\n|---|---|---|---|\n");
    let (c, o, p) = (&a.constant_speed, &a.observed, &a.optimal);
    for (name, g, lam, f) in [
        (
            "constant (mean speed)",
            c.growth_rate,
            c.dominant_wavelength_m,
            c.dominant_frequency_hz,
        ),
        (
            "observed",
            o.growth_rate,
            o.dominant_wavelength_m,
            o.dominant_frequency_hz,
        ),
        (
            "optimal policy",
            p.growth_rate,
            p.dominant_wavelength_m,
            p.dominant_frequency_hz,
        ),
    ] {
        s.push_str(&format!(
            "| {name} | {} | {:.1} | {:.1} |\n",
            sig3(Some(g)),
            finite_or_nan(lam) * 1e3,
            finite_or_nan(f)
        ));
    }
    let policy = p.policy.summary();
    s.push_str(&format!(
        "\nThe optimal policy (speed ratios {} to {}, mean kept) has a growth peak {}x lower than the observed speeds. It minimises the peak of g(w) (minimax), which flattens g(w) across a band of wavelengths; the time to a limit depends also on where the measured roughness lies in that band, so it can improve by less than this ratio.\n\n",
        sig3(Some(policy.ratio_range.0)),
        sig3(Some(policy.ratio_range.1)),
        sig3(p.improvement_over_observed)
    ));
    s.push_str("Conventional distributions within the same limits:\n\n| distribution | G_r | grind-interval factor |\n|---|---|---|\n");
    s.push_str(&format!(
        "| optimum | {} | {} |\n",
        sig3(Some(policy.growth_rate)),
        sig3(policy.grind_interval_factor)
    ));
    for (name, feasible, growth_rate, factor) in &policy.comparisons {
        s.push_str(&format!(
            "| {}{} | {} | {} |\n",
            name,
            if *feasible {
                ""
            } else {
                " (outside the limits)"
            },
            sig3(Some(*growth_rate)),
            sig3(*factor)
        ));
    }
    s.push('\n');
}

/// The limit as a sentence.
pub fn limit_sentence(limit: &LimitReport) -> String {
    match limit {
        LimitReport::Depth {
            peak_to_peak_mm,
            band_mm: [lo, hi],
        } => format!("peak-to-peak depth {peak_to_peak_mm} mm in the {lo}-{hi} mm band"),
        LimitReport::Spectrum { file, bands } => format!(
            "the one-third-octave spectrum in `{file}` ({} band{})",
            bands.len(),
            if bands.len() == 1 { "" } else { "s" }
        ),
    }
}

/// The time to the limit, if a limit was given.
fn limit_md(a: &SiteAssessment, s: &mut String) {
    let Some(t) = &a.time_to_limit else {
        return;
    };
    s.push_str("## Time to the limit\n\n");
    s.push_str(&format!(
        "Limit: {}.\n\n| speeds | passes | days | linear model ends (days) | note |\n|---|---|---|---|---|\n",
        limit_sentence(&t.limit)
    ));
    for (name, c) in [("observed", &t.observed), ("optimal", &t.optimal)] {
        let outside = c.status == "beyond_linear_limit";
        let cell = |v: Option<f64>| {
            if outside {
                "outside the model".to_string()
            } else {
                whole(v)
            }
        };
        let end = match (c.linear_model_days, c.linear_limit_band_mm) {
            (Some(d), Some(b)) => format!("{} ({b} mm band)", whole(Some(d))),
            _ if c.status == "linear_limit_unknown" => "unknown (no wheel_load)".into(),
            _ => "not within the horizon".into(),
        };
        s.push_str(&format!(
            "| {name} | {} | {} | {end} | {} |\n",
            cell(c.passes),
            cell(c.days),
            c.note.as_deref().unwrap_or("")
        ));
    }
    s.push('\n');
    if [&t.observed, &t.optimal]
        .iter()
        .any(|c| c.status == "beyond_linear_limit")
    {
        s.push_str("\"outside the model\": the forecast reaches a band's linear limit (its contact force touches zero) before the limit, so the linear model gives no time to the limit; the depth past that point (dashed in `site.png`) is an extrapolation.\n\n");
    }
}

/// The band levels over time, if a profile was given.
fn forecast_md(a: &SiteAssessment, s: &mut String) {
    let Some(f) = &a.forecast else {
        return;
    };
    s.push_str("## Roughness spectrum forecast (dB re 1 um, one-third octaves)\n\n");
    s.push_str("| band (mm) | now |");
    for d in f.times_days.iter().skip(1) {
        s.push_str(&format!(" observed {d:.0} d | optimal {d:.0} d |"));
    }
    let known = f.bands.iter().any(|b| b.linear_limit_db.is_some());
    if known {
        s.push_str(" linear limit |");
    }
    s.push_str(" contact filter? |\n|---|---|");
    for _ in f.times_days.iter().skip(1) {
        s.push_str("---|---|");
    }
    if known {
        s.push_str("---|");
    }
    s.push_str("---|\n");
    for (i, b) in f.bands.iter().enumerate() {
        let mark = |beyond: bool| if beyond { " (outside)" } else { "" };
        s.push_str(&format!(
            "| {} | {:.1}{} |",
            json_number(b.nominal_mm),
            finite_or_nan(b.initial_db),
            mark(f.observed_beyond_linear_limit[0][i])
        ));
        for t in 1..f.times_days.len() {
            s.push_str(&format!(
                " {:.1}{} | {:.1}{} |",
                finite_or_nan(f.observed_db[t][i]),
                mark(f.observed_beyond_linear_limit[t][i]),
                finite_or_nan(f.optimal_db[t][i]),
                mark(f.optimal_beyond_linear_limit[t][i])
            ));
        }
        if known {
            s.push_str(&match b.linear_limit_db {
                Some(l) => format!(" {l:.1} |"),
                None => " n/a |".into(),
            });
        }
        s.push_str(if b.contact_filter_warning {
            " shorter than twice the contact patch: overstated |\n"
        } else {
            " |\n"
        });
    }
    s.push('\n');
    depth_md(f, s);
    if known {
        s.push_str("\"linear limit\": the band level (dB re 1 um rms; a sine's amplitude is sqrt 2 times its rms) at which the linearised contact force of a sine at the band's centre touches zero at some speed of the observed central 99 %. Levels marked (outside) are at or beyond it: there the forecast is outside the linear model.\n\n");
    }
}

/// The peak-to-peak depth of the depth band at the forecast times, marked
/// where it is outside the linear model.
fn depth_md(f: &Forecast, s: &mut String) {
    let [lo, hi] = f.profile.depth_band_mm;
    let mark = |outside: bool| if outside { " (outside)" } else { "" };
    s.push_str(&format!("Peak-to-peak depth of the {lo}-{hi} mm band, mm:"));
    for (t, d) in f.times_days.iter().enumerate() {
        s.push_str(&format!(
            " {d:.0} d: observed {}{}, optimal {}{};",
            sig3(Some(f.observed_peak_to_peak_mm[t])),
            mark(f.observed_depth_outside_linear_model[t]),
            sig3(Some(f.optimal_peak_to_peak_mm[t])),
            mark(f.optimal_depth_outside_linear_model[t])
        ));
    }
    s.pop();
    s.push_str(".\n\n");
}

/// The EN 13231-3 bands: peak growth per pass and its wavelength, and
/// with a profile the depth now and at the last forecast time, with the
/// days to each band's limit where limits are given.
/// The traffic table of a site with several train types (`[[traffic]]`,
/// two or more entries; one entry is reported as its train): each type's
/// passes, mean speed, own peak and share of the per-day peak growth.
fn traffic_md(a: &SiteAssessment, s: &mut String) {
    let (Some(types), Some(g)) = (&a.traffic, &a.traffic_growth) else {
        return;
    };
    if types.len() < 2 {
        return;
    }
    let db = 20.0 / std::f64::consts::LN_10;
    s.push_str(&format!(
        "## Traffic

{} train types, {} train passes a day: every pass is a mix pass (the types weighted by their shares of the passes), every growth rate per mix pass, frequencies at the reference speed {:.1} km/h. Peak growth {} dB a day at {} mm (optimal policy: {} dB a day).

| type | train | passes a day | mean speed (km/h) | own peak: G_r per train pass | at wavelength (mm) | share of the peak growth a day |
|---|---|---|---|---|---|---|
",
        types.len(),
        whole(Some(g.passes_per_day)),
        g.reference_speed_ms * 3.6,
        sig3(Some(db * g.log_growth_per_day)),
        sig3(Some(g.peak_wavelength_m * 1e3)),
        sig3(Some(db * g.optimal_log_growth_per_day)),
    ));
    for t in types {
        s.push_str(&format!(
            "| {} | `{}` ({} wheel{}) | {} | {:.1} | {} | {} | {:.1} % |\n",
            t.name,
            t.train,
            t.wheels,
            if t.wheels == 1 { "" } else { "s" },
            sig3(Some(t.passes_per_day)),
            t.mean_speed_kmh,
            sig3(Some(t.growth_rate)),
            sig3(Some(t.peak_wavelength_m * 1e3)),
            100.0 * t.share_of_peak_growth
        ));
    }
    s.push('\n');
}

fn en13231_md(a: &SiteAssessment, s: &mut String) {
    let per = if a.wheels.is_some() {
        "train passes"
    } else {
        "passes"
    };
    s.push_str(&format!("## EN 13231-3 wavelength bands\n\n| band (mm) | peak growth, dB per 1000 {per} (observed / optimal) | at wavelength (mm, observed) | depth now (mm) | depth at the last forecast time (observed / optimal, mm) | limit (mm) | days to the limit (observed / optimal) |\n|---|---|---|---|---|---|---|\n"));
    let db = 20.0 / std::f64::consts::LN_10 * 1000.0;
    let days = |c: &Option<CrossingReport>| match c {
        Some(c) => match (c.days, &c.note) {
            (Some(d), _) => whole(Some(d)),
            (None, Some(n)) => n.clone(),
            (None, None) => "n/a".into(),
        },
        None => "-".into(),
    };
    for b in &a.en13231_bands {
        let (now, last) = match (&b.observed_peak_to_peak_mm, &b.optimal_peak_to_peak_mm) {
            (Some(o), Some(p)) => (
                sig3(o.first().copied()),
                format!("{} / {}", sig3(o.last().copied()), sig3(p.last().copied())),
            ),
            _ => {
                let why = b.note.clone().unwrap_or_default();
                (why.clone(), why)
            }
        };
        s.push_str(&format!(
            "| {}-{} | {} / {} | {} | {} | {} | {} | {} / {} |\n",
            b.band_mm[0],
            b.band_mm[1],
            sig3(Some(db * b.observed_peak_log_gain_per_pass)),
            sig3(Some(db * b.optimal_peak_log_gain_per_pass)),
            sig3(Some(b.observed_peak_wavelength_m * 1e3)),
            now,
            last,
            b.limit_mm.map_or("-".into(), |l| sig3(Some(l))),
            days(&b.observed_limit),
            days(&b.optimal_limit)
        ));
    }
    s.push_str("\nThe standard's numeric limits are not defaulted: give `en13231_limits_mm` in the site TOML for the days to each band's limit.\n\n");
}

/// The rows left out and where the policy limits come from.
fn speed_log_md(a: &SiteAssessment, s: &mut String) {
    let o = &a.observed;
    let r = &o.outlier_rule;
    s.push_str(
        "## Speed log

",
    );
    if o.excluded_rows.is_empty() {
        s.push_str(&format!(
            "{} rows, none left out: every speed lies within {} interquartile ranges ({:.2} km/h) of the median {:.1} km/h.\n\n",
            whole(Some(o.log_rows as f64)),
            r.iqr_multiple,
            r.iqr_kmh,
            r.median_kmh
        ));
    } else {
        s.push_str(&format!(
            "{} rows; {} left out of every result as outliers, farther than {} interquartile ranges ({:.2} km/h) from the median {:.1} km/h (kept: {:.1} to {:.1} km/h):\n\n| row (line of the file) | speed (km/h) | interquartile ranges from the median |\n|---|---|---|\n",
            whole(Some(o.log_rows as f64)),
            whole(Some(o.excluded_rows.len() as f64)),
            r.iqr_multiple,
            r.iqr_kmh,
            r.median_kmh,
            r.kept_range_kmh[0],
            r.kept_range_kmh[1]
        ));
        for e in o.excluded_rows.iter().take(50) {
            s.push_str(&format!(
                "| {} | {} | {:.1} |\n",
                e.row,
                sig3(Some(e.speed_kmh)),
                e.iqr_from_median
            ));
        }
        if o.excluded_rows.len() > 50 {
            s.push_str(&format!(
                "\n... and {} more rows (all in `site.json`, `observed.excluded_rows`).\n",
                o.excluded_rows.len() - 50
            ));
        }
        s.push('\n');
    }
    let l = &o.limits_from;
    s.push_str(&format!(
        "Optimal policy limits: speed ratio {} ({}) to {} ({}), {:.1} to {:.1} km/h; kept passes slower: {}, faster: {}.\n\n",
        sig3(Some(l.min_ratio)),
        l.min_from,
        sig3(Some(l.max_ratio)),
        l.max_from,
        l.speed_range_kmh[0],
        l.speed_range_kmh[1],
        whole(Some(l.passes_below as f64)),
        whole(Some(l.passes_above as f64))
    ));
}

/// The short Markdown report of an assessment (the `report.md` of
/// `corrugation site --out-dir`): numbers rounded for reading (passes and
/// days whole, rates to 3 significant digits); `site.json` has them all.
pub fn markdown(a: &SiteAssessment) -> String {
    let o = &a.observed;
    let mut s = String::new();
    s.push_str("# Corrugation site assessment\n\n");
    s.push_str(&format!(
        "Model `{}`, speed log `{}` ({} passes kept, mean {:.1} km/h), {} passes per day.\n\n",
        a.model,
        a.speeds_log,
        whole(Some(o.passes as f64)),
        o.mean_speed_kmh,
        whole(Some(a.passes_per_day))
    ));
    if let (Some(n), Some(file)) = (a.wheels, &a.train_file) {
        s.push_str(&format!(
            "Train `{file}` ({n} wheel{}): every pass is a train pass, every growth rate per train pass, and the passes per day count trains.\n\n",
            if n == 1 { "" } else { "s" }
        ));
    }
    traffic_md(a, &mut s);
    speed_log_md(a, &mut s);
    growth_md(a, &mut s);
    limit_md(a, &mut s);
    forecast_md(a, &mut s);
    en13231_md(a, &mut s);
    s.push_str("## Notes\n\n");
    for n in &a.notes {
        s.push_str(&format!("* {n}\n"));
    }
    s.push_str("\nFiles: `site.json` (all numbers, full precision), `site.png` (growth per pass, spectrum, depth over time).\n");
    s
}
