//! Figures 9, 11, 12 and 13 (expected growth rate against the spread of pass
//! speeds, eq 13 and 33-34 with the exact multi-mode A) and the paper's
//! quantitative claims about them.

use crate::error::Result;
use crate::figures::{Curve, CurveStyle, Figure};
use crate::growth::sweep::{SpreadMeasure, Sweep, damping_study, sweep};
use crate::growth::{GrowthOptions, accelerated_wear_error, growth_rate};
use crate::modal::ModalModel;
use crate::speed::{Family, SpeedDistribution, Spread};

use super::distributions::FAMILIES;
use super::{Claim, PaperRun, PaperSettings};

/// The damping scale factors of figs 12-13.
pub const DAMPING_SCALES: [f64; 3] = [1.0, 2.0, 5.0];

fn points(s: &PaperSettings, full: usize, quick: usize) -> usize {
    if s.quick { quick } else { full }
}

fn growth_curve(sw: &Sweep, x: Vec<f64>, label: &str, color: usize) -> Curve {
    Curve::new(label, x, sw.growth_rate.clone(), CurveStyle::Line, color)
}

/// True when `lower` < `higher` at every point but the first (zero spread).
fn ordered_below(lower: &Sweep, higher: &Sweep) -> bool {
    lower
        .growth_rate
        .iter()
        .zip(&higher.growth_rate)
        .skip(1)
        .all(|(a, b)| a < b)
}

/// Figures 9 and 11 with the ordering claims.
fn family_figures(model: &ModalModel, s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let opts = GrowthOptions::default();
    let n = points(s, 21, 9);
    for (measure, max, stem, title, xl) in [
        (
            SpreadMeasure::Variance,
            0.1f64 * 0.1,
            "fig09_growth_vs_variance",
            "Fig 9: growth rate against variance of the speed ratio",
            "variance of the speed ratio sigma^2",
        ),
        (
            SpreadMeasure::Width95,
            0.4,
            "fig11_growth_vs_width95",
            "Fig 11: growth rate against the width holding 95 % of passes",
            "95 % width of the speed ratio",
        ),
    ] {
        let mut fig = Figure::new(stem, title, xl, "growth rate G_r per pass");
        let mut sweeps = Vec::new();
        for (k, (family, name)) in FAMILIES.iter().enumerate() {
            let sw = sweep(model, *family, measure, max, n, &opts)?;
            fig.curves
                .push(growth_curve(&sw, sw.spread.clone(), name, k));
            sweeps.push(sw);
        }
        fig.note = Some(format!(
            "table1 model, real passes (K_b = {:.3e}); exact multi-mode A; {n} points",
            model.wear_gain
        ));
        fig.y_from_zero = true;
        fig.log_companion = Some("G_r".into());
        let (uni, tri, nor) = (&sweeps[0], &sweeps[1], &sweeps[2]);
        let holds = ordered_below(tri, nor) && ordered_below(nor, uni);
        let mid = n / 2;
        let what = if measure == SpreadMeasure::Variance {
            "variance"
        } else {
            "95 % width"
        };
        run.claims.push(Claim {
            figure: stem.into(),
            paper_says: format!(
                "at matched {what}, the triangular distribution reduces growth most and the uniform least"
            ),
            we_find: format!(
                "at {what} {:.4}: G_r triangular {:.3e} < normal {:.3e} < uniform {:.3e}; the order {} at all {} non-zero points",
                uni.spread[mid],
                tri.growth_rate[mid],
                nor.growth_rate[mid],
                uni.growth_rate[mid],
                if holds { "holds" } else { "does NOT hold" },
                n - 1
            ),
            holds,
        });
        run.figures.push(fig);
    }
    Ok(())
}

/// Figures 12 and 13: the damping study, with the 5 %, 5x claim.
fn damping_figures(model: &ModalModel, s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let opts = GrowthOptions::default();
    let n = points(s, 21, 11);
    let studies = damping_study(
        model,
        Family::Normal,
        SpreadMeasure::Std,
        &DAMPING_SCALES,
        0.1,
        n,
        &opts,
    )?;
    let (f12, f13) = damping_figure_pair(&studies);
    damping_claims(model, &studies, &opts, run)?;
    run.figures.push(f12);
    run.figures.push(f13);
    Ok(())
}

/// Figures 12 (G_r per pass against the standard deviation of the speed
/// ratio) and 13 (the grind-interval factor f = ln(1 + G_r(0)) /
/// ln(1 + G_r), where bounded) of the damping study, one curve per scale
/// of [`DAMPING_SCALES`].
fn damping_figure_pair(studies: &[Sweep]) -> (Figure, Figure) {
    let mut f12 = Figure::new(
        "fig12_growth_vs_std_damping",
        "Fig 12: growth rate against standard deviation for three dampings",
        "standard deviation of the speed ratio",
        "growth rate G_r per pass",
    );
    let mut f13 = Figure::new(
        "fig13_grind_interval_factor",
        "Fig 13: factor of increase in grind interval against standard deviation",
        "standard deviation of the speed ratio",
        "grind-interval factor f = ln(1 + G_r(0)) / ln(1 + G_r)",
    );
    for (k, (sw, scale)) in studies.iter().zip(DAMPING_SCALES).enumerate() {
        let label = format!("damping x{scale}");
        f12.curves.push(growth_curve(sw, sw.std.clone(), &label, k));
        let (x, y): (Vec<f64>, Vec<f64>) = sw
            .std
            .iter()
            .zip(&sw.grind_interval_factor)
            .filter_map(|(&x, f)| f.map(|f| (x, f)))
            .unzip();
        f13.curves
            .push(Curve::new(label, x, y, CurveStyle::Line, k));
    }
    let note = "normal distribution; table1 model, real passes; every mode's damping ratio scaled"
        .to_string();
    f12.note = Some(note.clone());
    f13.note = Some(note);
    f12.y_from_zero = true;
    f13.y_from_zero = true;
    f12.log_companion = Some("G_r".into());
    f13.log_companion = Some("f".into());
    (f12, f13)
}

/// The claims of figs 12-13: with 5x damping a 5 % standard deviation
/// still gives a grind-interval factor f = ln|A|_peak(0) / ln|A|_peak(5 %)
/// of about 3; G_r falls with the spread for every damping, and f at 10 %
/// falls as the damping rises.
fn damping_claims(
    model: &ModalModel,
    studies: &[Sweep],
    opts: &GrowthOptions,
    run: &mut PaperRun,
) -> Result<()> {
    // The claim: with 5x damping, a 5 % standard deviation still gives f ~ 3.
    let m5 = model.with_damping_scale(5.0)?;
    let base = growth_rate(&m5, &SpeedDistribution::Constant, opts)?;
    let at5 = growth_rate(
        &m5,
        &SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05))?,
        opts,
    )?;
    let f = base.log_gain_peak / at5.log_gain_peak;
    run.claims.push(Claim {
        figure: "fig13_grind_interval_factor".into(),
        paper_says: "with damping raised five times, a 5 % standard deviation still raises the grind interval by a factor of about 3".into(),
        we_find: format!("factor {f:.2} (G_r {:.3e} at constant speed, {:.3e} at 5 %)", base.growth_rate, at5.growth_rate),
        holds: (2.5..=4.0).contains(&f),
    });
    let monotone = studies
        .iter()
        .all(|sw| sw.growth_rate.windows(2).all(|w| w[1] < w[0]));
    run.claims.push(Claim {
        figure: "fig12_growth_vs_std_damping".into(),
        paper_says: "speed variation lowers growth for every damping, and becomes less effective as damping is increased".into(),
        we_find: format!(
            "G_r falls with the standard deviation for every damping ({}); grind-interval factor at 10 %: {}",
            if monotone { "strictly, at every point" } else { "NOT at every point" },
            studies
                .iter()
                .zip(DAMPING_SCALES)
                .map(|(sw, k)| format!("x{k}: {}", sw.grind_interval_factor.last().copied().flatten().map_or("unbounded".into(), |f| format!("{f:.1}"))))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        holds: monotone && {
            let last: Vec<f64> = studies.iter().filter_map(|sw| sw.grind_interval_factor.last().copied().flatten()).collect();
            last.len() == 3 && last[0] > last[1] && last[1] > last[2]
        },
    });
    Ok(())
}

/// The peak near 300 Hz, the 2 % -> 4 % -> 8 % halving, and eq (36).
fn headline_claims(model: &ModalModel, run: &mut PaperRun) -> Result<()> {
    let opts = GrowthOptions::default();
    let g = |std: f64| -> Result<crate::growth::GrowthResult> {
        let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(std))?;
        growth_rate(model, &d, &opts)
    };
    let c = g(0.0)?;
    run.claims.push(Claim {
        figure: "fig03_spectra".into(),
        paper_says: "the largest growth peak is near 300 Hz (about 74 mm at 22.22 m/s)".into(),
        we_find: format!(
            "constant-speed growth peak at {:.1} Hz, wavelength {:.1} mm (mode 1 at {:.1} Hz)",
            c.peak_frequency_hz,
            1e3 * c.peak_wavelength_m,
            model.modes[0].frequency_hz
        ),
        holds: (280.0..=320.0).contains(&c.peak_frequency_hz),
    });
    let (g2, g4, g8) = (g(0.02)?, g(0.04)?, g(0.08)?);
    let r24 = g2.log_gain_peak / g4.log_gain_peak;
    let r48 = g4.log_gain_peak / g8.log_gain_peak;
    run.claims.push(Claim {
        figure: "fig07_growth_vs_std".into(),
        paper_says: "doubling the standard deviation from 2 % to 4 % (and 4 % to 8 %) roughly doubles the passes needed to reach the same amplitude".into(),
        we_find: format!(
            "passes ratio ln(1+G_r(2 %))/ln(1+G_r(4 %)) = {r24:.2}, 4 % -> 8 %: {r48:.2} (G_r {:.3e}, {:.3e}, {:.3e})",
            g2.growth_rate, g4.growth_rate, g8.growth_rate
        ),
        holds: (1.6..=2.4).contains(&r24) && (1.6..=2.4).contains(&r48),
    });
    // Eq (36): the paper's figure-7 case, 100 accelerated passes = 1e5 real, F = 1000.
    let e = accelerated_wear_error(model, &SpeedDistribution::Constant, 1000.0, 1e5, &opts)?;
    let e5 = accelerated_wear_error(
        model,
        &SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05))?,
        1000.0,
        1e5,
        &opts,
    )?;
    run.claims.push(Claim {
        figure: "fig07_growth_vs_std".into(),
        paper_says: "accelerated wear (F = 1000, 100 passes = 100,000 real) introduces an error of roughly 0.5 % at most, eq (36)".into(),
        we_find: format!(
            "eq (36) gives {:.2} % at constant speed and {:.3} % at 5 %; the exact error of the shortcut is {:.3} % and {:.4} %: eq (36) overstates it, the shortcut's error is negligible",
            e.paper_estimate_percent, e5.paper_estimate_percent, e.exact_percent, e5.exact_percent
        ),
        holds: e.exact_percent.abs() <= 0.5,
    });
    // The paper's named limitation: eq (13) treats the modes as independent.
    let mut diffs = Vec::new();
    for std in [0.0, 0.02, 0.05, 0.1] {
        let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(std))?;
        let exact = growth_rate(model, &d, &opts)?;
        let indep = growth_rate(
            model,
            &d,
            &GrowthOptions {
                coupling: crate::growth::ModeCoupling::Independent,
                ..opts
            },
        )?;
        diffs.push(format!(
            "{:.0} %: {:+.2e} relative",
            100.0 * std,
            (indep.growth_rate - exact.growth_rate) / exact.growth_rate
        ));
    }
    run.notes.push(format!(
        "The paper's eq (13) assumes independent modes; we use the exact multi-mode A. For the table1 model the independent-mode G_r differs from the exact one by {} (std of the speed ratio). The two forms differ only at second order in K_b, so at real-pass wear gains the paper's approximation is excellent even for modes close in frequency (two modes 5 % apart: about 1e-6 relative); at accelerated gains (K_b ~ 1e-4) it reaches about 1e-3 relative at constant speed.",
        diffs.join(", ")
    ));
    Ok(())
}

/// The growth-analysis stage: figures 9, 11, 12, 13 and the headline claims.
pub fn stage(model: &ModalModel, s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    headline_claims(model, run)?;
    family_figures(model, s, run)?;
    damping_figures(model, s, run)?;
    Ok(())
}
