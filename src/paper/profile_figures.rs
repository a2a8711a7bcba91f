//! Figures 2-6 (profiles and spectra after many passes, numerical and
//! analytic overlaid, and the growth of the ~300 Hz spectral peak for the
//! sine, step and impulse initial profiles) and figure 7 (growth rate
//! against standard deviation: theory and Monte Carlo).
//!
//! The paper runs 50,000 real passes. The analytic residue sums cannot be
//! evaluated over 50,000 distinct poles per mode in reasonable time, so both
//! methods use accelerated wear as the paper does for fig 7: K_b -> F K_b
//! with F = 1000, 50 passes standing for 50,000 (the shortcut's exact error
//! is reported beside eq (36)).

use std::ops::ControlFlow;

use crate::numeric::par;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::analytic::{AnalyticSolution, InitialProfile};
use crate::error::{Error, Result};
use crate::figures::{Curve, CurveStyle, Difference, Figure};
use crate::growth::sweep::{SpreadMeasure, Sweep, sweep_at};
use crate::growth::{GrowthOptions, growth_rate};
use crate::modal::ModalModel;
use crate::multipass::{
    MonteCarloSpec, SimulationOptions, SimulationState, monte_carlo, sequence_speeds,
    simulate_observed,
};
use crate::profile::{self, Grid};
use crate::spectrum::SpectrumAnalyser;
use crate::speed::{Family, SpeedDistribution, Spread};

use super::{Claim, PaperRun, PaperSettings};

/// The paper's wear acceleration factor.
pub const ACCELERATION: f64 = 1000.0;
/// Standard deviations of figs 2-6.
pub const STDS: [f64; 3] = [0.025, 0.05, 0.10];
/// Where the impulse (Table 1's 1 mm x 1 um bump) starts, m.
pub const BUMP_POSITION: f64 = 0.05;
/// The band searched for the ~300 Hz peak (Hz at mean speed).
pub const PEAK_BAND: (f64, f64) = (250.0, 350.0);

/// Grid and pass counts of a run.
#[derive(Debug, Clone, Copy)]
struct Plan {
    length: f64,
    dx: f64,
    passes: usize,
    analytic_every: usize,
}

fn plan(s: &PaperSettings) -> Plan {
    if s.quick {
        Plan {
            length: 1.5,
            dx: 2.5e-4,
            passes: 50,
            analytic_every: 25,
        }
    } else {
        // Table 1: a 6 m track; 0.2 mm grid (30,000 points).
        Plan {
            length: 6.0,
            dx: 2e-4,
            passes: 50,
            analytic_every: 5,
        }
    }
}

/// The three initial profiles of figs 4-6 with Table 1's sizes.
fn initial_profiles() -> [(&'static str, &'static str, InitialProfile); 3] {
    [
        (
            "fig04",
            "sine",
            InitialProfile::Sine {
                amplitude: 1e-9,
                wavelength: 0.025,
            },
        ),
        ("fig05", "step", InitialProfile::Step { height: 1e-7 }),
        // The paper's impulse is Table 1's bump: 1 mm long, 1 um high.
        // It starts at BUMP_POSITION, not at x = 0: a profile that jumps at
        // x = 0 makes the DFT (a rectangle rule) count the jump's first sample
        // whole where the transform counts half of it, which biases spectral
        // growth measured from a bump of few samples.
        (
            "fig06",
            "impulse (1 mm x 1 um bump)",
            InitialProfile::Bump {
                length: 1e-3,
                height: 1e-6,
                position: BUMP_POSITION,
            },
        ),
    ]
}

fn sampled(grid: Grid, p: &InitialProfile) -> Result<Vec<f64>> {
    match *p {
        InitialProfile::Sine {
            amplitude,
            wavelength,
        } => profile::sine(grid, amplitude, wavelength),
        InitialProfile::Step { height } => profile::step(grid, height, 0.0),
        InitialProfile::Bump {
            length,
            height,
            position,
        } => profile::bump(grid, height, length, position),
        InitialProfile::Impulse { .. } => Err(Error::invalid(
            "profile",
            "impulse",
            "sample a bump instead",
        )),
    }
}

/// One case of figs 2-6: a profile, a standard deviation, its speeds, and
/// what both methods give.
struct Case {
    std: f64,
    /// Peak height in the band after each model pass 1..=n (numerical), m.
    numeric_peaks: Vec<f64>,
    /// (model pass, peak height) at the analytic checkpoints, m.
    analytic_peaks: Vec<(usize, f64)>,
    /// Final profiles, m.
    numeric_final: Vec<f64>,
    analytic_final: Vec<f64>,
    /// max |numeric - analytic| / max |analytic| of the final profiles.
    profile_disagreement: f64,
    /// Worst relative difference of the peak heights at the checkpoints.
    peak_disagreement: f64,
    /// Analytic error estimate relative to max |z|.
    analytic_error: f64,
}

fn run_case(
    model: &ModalModel,
    p: Plan,
    init: &InitialProfile,
    std: f64,
    seed: u64,
    stream: u64,
) -> Result<Case> {
    let grid = Grid::from_length(p.length, p.dx)?;
    let z0 = sampled(grid, init)?;
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(std))?;
    let speeds = sequence_speeds(&dist, seed, stream, p.passes);
    let mut analyser = SpectrumAnalyser::new(z0.len(), p.dx, model.mean_speed)?;
    let (numeric_peaks, numeric_final) = numeric_run(model, p, &z0, &speeds, &mut analyser)?;
    let x: Vec<f64> = (0..z0.len()).map(|j| grid.x(j)).collect();
    let analytic = analytic_checkpoints(model, p, init, std, &speeds, &x)?;
    let mut analytic_peaks = Vec::new();
    let mut peak_disagreement: f64 = 0.0;
    let mut analytic_error: f64 = 0.0;
    for (k, z, err) in &analytic {
        let b = analyser
            .peak_in_band(z, PEAK_BAND.0, PEAK_BAND.1)?
            .ok_or_else(|| {
                Error::invalid("peak band", "250-350 Hz", "no spectral bin in the band")
            })?;
        analytic_peaks.push((*k, b.amplitude));
        peak_disagreement =
            peak_disagreement.max((numeric_peaks[k - 1] - b.amplitude).abs() / b.amplitude);
        analytic_error = analytic_error.max(*err);
    }
    let analytic_final = analytic.last().map(|a| a.1.clone()).unwrap_or_default();
    let amax = analytic_final.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    let dmax = numeric_final
        .iter()
        .zip(&analytic_final)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    Ok(Case {
        std,
        numeric_peaks,
        analytic_peaks,
        numeric_final,
        analytic_final,
        profile_disagreement: dmax / amax,
        peak_disagreement,
        analytic_error,
    })
}

/// The numerical side of a case: the passes at `speeds` (ratios) simulated
/// from `z0` (m), with the height (m) of the spectral peak in
/// [`PEAK_BAND`] after each pass 1..=n, and the final profile (m).
fn numeric_run(
    model: &ModalModel,
    p: Plan,
    z0: &[f64],
    speeds: &[f64],
    analyser: &mut SpectrumAnalyser,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut numeric_peaks = Vec::with_capacity(p.passes);
    let mut state = SimulationState::initial(z0);
    let observe: Vec<usize> = (1..=p.passes).collect();
    let mut failure = None;
    simulate_observed(
        model,
        p.dx,
        &mut state,
        speeds,
        &SimulationOptions::default(),
        &observe,
        |st| {
            match analyser.peak_in_band(&st.profile, PEAK_BAND.0, PEAK_BAND.1) {
                Ok(Some(b)) => numeric_peaks.push(b.amplitude * st.log_scale().exp()),
                Ok(None) => {
                    failure = Some(Error::invalid(
                        "peak band",
                        "250-350 Hz",
                        "no spectral bin in the band",
                    ))
                }
                Err(e) => failure = Some(e),
            }
            ControlFlow::Continue(())
        },
    )?;
    if let Some(e) = failure {
        return Err(e);
    }
    Ok((numeric_peaks, state.true_profile()))
}

/// The analytic side of a case at its checkpoints (every
/// `analytic_every` passes and the last), in parallel: (pass k, the profile
/// z(x) after k passes at `speeds`, m; its error estimate relative to
/// max |z|).
fn analytic_checkpoints(
    model: &ModalModel,
    p: Plan,
    init: &InitialProfile,
    std: f64,
    speeds: &[f64],
    x: &[f64],
) -> Result<Vec<(usize, Vec<f64>, f64)>> {
    let checkpoints: Vec<usize> = (1..=p.passes)
        .filter(|k| k % p.analytic_every == 0 || *k == p.passes)
        .collect();
    par::try_map(checkpoints.len(), &|i| {
        let k = checkpoints[i];
        let context = |e: Error| Error::Accuracy {
            reason: format!("analytic solution for {init:?}, std {std}, {k} passes: {e}"),
        };
        let sol = AnalyticSolution::new(model, &speeds[..k], *init).map_err(context)?;
        let prof = sol.profile_at_uniform(x).map_err(context)?;
        let zmax = prof.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        Ok((k, prof.z, prof.error_estimate / zmax))
    })
}

fn pct(std: f64) -> String {
    format!("{:.1} %", 100.0 * std)
}

/// Figures 2-6 and their claims.
pub fn stage_profiles(model: &ModalModel, s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let p = plan(s);
    let acc = model.accelerated(ACCELERATION)?;
    let grid = Grid::from_length(p.length, p.dx)?;
    let note = format!(
        "accelerated wear F = {ACCELERATION} ({} model passes = {} real passes); track {} m, grid {} mm ({} points); normal speeds, seed {}",
        p.passes,
        p.passes as f64 * ACCELERATION,
        p.length,
        1e3 * p.dx,
        grid.points,
        s.seed
    );
    let mut agreement = Vec::new();
    // The nine cases are independent: all in parallel, in order. The same
    // speed sequence for a given std across profiles (stream = std index).
    let profiles = initial_profiles();
    let mut all: Vec<Case> = par::try_map(profiles.len() * STDS.len(), &|c| {
        let (pi, k) = (c / STDS.len(), c % STDS.len());
        run_case(&acc, p, &profiles[pi].2, STDS[k], s.seed, k as u64)
    })?;
    for (pi, (fig, name, _)) in profiles.iter().enumerate() {
        let cases: Vec<Case> = all.drain(..STDS.len()).collect();
        peak_growth_figure(p, pi, fig, name, &cases, &note, run);
        for c in &cases {
            agreement.push(Agreement {
                profile: name,
                std: c.std,
                profile_disagreement: c.profile_disagreement,
                peak_disagreement: c.peak_disagreement,
                analytic_error: c.analytic_error,
            });
        }
        if pi == 2 {
            impulse_figures(model, p, &grid, &cases, &note, run)?;
        }
    }
    agreement_claim(p, &agreement, run);
    Ok(())
}

/// Real passes standing for `k` accelerated ones.
fn real(k: usize) -> f64 {
    k as f64 * ACCELERATION
}

/// One of figs 4-6 (the ~300 Hz peak against passes, numerical lines and
/// analytic points, for the three standard deviations) and its claim.
fn peak_growth_figure(
    p: Plan,
    pi: usize,
    fig: &str,
    name: &str,
    cases: &[Case],
    note: &str,
    run: &mut PaperRun,
) {
    let mut f = Figure::new(
        format!("{fig}_peak_growth_{}", ["sine", "step", "impulse"][pi]),
        format!(
            "Fig {}: peak of the frequency spectrum (250-350 Hz), {name} initial profile",
            4 + pi
        ),
        "real passes",
        "height of the largest spectral peak near 300 Hz, m",
    );
    for (k, c) in cases.iter().enumerate() {
        let xs: Vec<f64> = (1..=p.passes).map(real).collect();
        f.curves.push(Curve::new(
            format!("numerical, std {}", pct(c.std)),
            xs,
            c.numeric_peaks.clone(),
            CurveStyle::Line,
            k,
        ));
        let (ax, ay): (Vec<f64>, Vec<f64>) =
            c.analytic_peaks.iter().map(|&(k, a)| (real(k), a)).unzip();
        f.curves.push(Curve::new(
            format!("analytic, std {}", pct(c.std)),
            ax,
            ay,
            CurveStyle::Points,
            k,
        ));
    }
    f.note = Some(note.to_string());
    let stem = f.stem.clone();
    run.figures.push(f);
    let finals: Vec<f64> = cases
        .iter()
        .map(|c| *c.numeric_peaks.last().unwrap_or(&f64::NAN))
        .collect();
    let ordered = finals.windows(2).all(|w| w[1] < w[0]);
    run.claims.push(Claim {
        figure: stem,
        paper_says: format!(
            "for the {name} initial profile, the larger the standard deviation the lower the growth"
        ),
        we_find: format!(
            "peak height after {} real passes: {}",
            real(p.passes),
            cases
                .iter()
                .zip(&finals)
                .map(|(c, h)| format!("{:.3e} m at {}", h, pct(c.std)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        holds: ordered,
    });
}

/// How closely the two methods agree in one case of figs 2-6.
struct Agreement {
    profile: &'static str,
    std: f64,
    profile_disagreement: f64,
    peak_disagreement: f64,
    analytic_error: f64,
}

/// The claim that the methods agree (figs 2-6), and one settings line per case.
fn agreement_claim(p: Plan, agreement: &[Agreement], run: &mut PaperRun) {
    let worst = |f: fn(&Agreement) -> f64| agreement.iter().map(f).fold(0.0f64, f64::max);
    let worst_profile = worst(|a| a.profile_disagreement);
    let worst_peak = worst(|a| a.peak_disagreement);
    let worst_err = worst(|a| a.analytic_error);
    run.claims.push(Claim {
        figure: "fig02_profiles".into(),
        paper_says: "analytic and numerical solutions agree closely (figs 2-6)".into(),
        we_find: format!(
            "over the 9 cases, final profiles differ by at most {:.2e} of max |z| and the 250-350 Hz peak heights by at most {:.2e} (relative); the analytic error estimate is at most {:.1e} of max |z|: the difference is the numerical grid's (dx = {} mm)",
            worst_profile,
            worst_peak,
            worst_err,
            1e3 * p.dx
        ),
        holds: worst_profile < 0.05 && worst_peak < 0.05,
    });
    for a in agreement {
        run.settings.push((
            format!("agreement: {}, std {}", a.profile, pct(a.std)),
            format!(
                "profile {:.2e}, peak {:.2e} (relative), analytic error estimate {:.1e}",
                a.profile_disagreement, a.peak_disagreement, a.analytic_error
            ),
        ));
    }
}

/// Figures 2 and 3 from the impulse cases: numerical and analytic overlaid,
/// their difference in a panel under them (and as CSV columns).
fn impulse_figures(
    model: &ModalModel,
    p: Plan,
    grid: &Grid,
    cases: &[Case],
    note: &str,
    run: &mut PaperRun,
) -> Result<()> {
    let x: Vec<f64> = (0..grid.points).map(|j| grid.x(j)).collect();
    let z0 = sampled(*grid, &initial_profiles()[2].2)?;
    let mut analyser = SpectrumAnalyser::new(grid.points, p.dx, model.mean_speed)?;
    for (k, c) in cases.iter().enumerate() {
        let letter = ["a", "b", "c"][k];
        let mut f2 = profile_figure(p, letter, c, &x, &z0);
        f2.note = Some(note.to_string());
        run.figures.push(f2);
        let mut f3 = spectrum_figure(p, letter, c, &mut analyser)?;
        f3.note = Some(note.to_string());
        run.figures.push(f3);
    }
    Ok(())
}

/// The two methods in figs 2-3: numerical solid, analytic dashed over it.
const METHODS: [(&str, CurveStyle, usize); 2] = [
    ("numerical", CurveStyle::Line, 0),
    ("analytic", CurveStyle::Dashed, 1),
];

/// Fig 2(letter): the worn-in profile z_n - z_0 of case `c`, nm.
fn profile_figure(p: Plan, letter: &str, c: &Case, x: &[f64], z0: &[f64]) -> Figure {
    let mut f = Figure::new(
        format!(
            "fig02{letter}_profile_std{}",
            (1000.0 * c.std).round() as i64
        ),
        format!(
            "Fig 2({letter}): rail profile after {} real passes, impulse, std {}",
            real(p.passes),
            pct(c.std)
        ),
        "distance along the rail x, m",
        "worn-in profile z_n - z_0, nm (the 1 um bump itself left out)",
    );
    // z_n - z_0: the bump itself (1 um) would hide the worn-in
    // corrugation (about 1 nm).
    let nm = |v: &[f64]| {
        v.iter()
            .zip(z0)
            .map(|(z, a)| 1e9 * (z - a))
            .collect::<Vec<f64>>()
    };
    for ((label, style, color), z) in METHODS
        .into_iter()
        .zip([&c.numeric_final, &c.analytic_final])
    {
        f.curves
            .push(Curve::new(label, x.to_vec(), nm(z), style, color));
    }
    f.difference = Some(Difference::new(
        "analytic",
        "numerical",
        "analytic - numerical, nm",
        false,
    ));
    f
}

/// Fig 3(letter): the amplitude spectra (to 2 kHz) of case `c`'s final
/// profiles, m; the panel under it draws their relative difference.
fn spectrum_figure(
    p: Plan,
    letter: &str,
    c: &Case,
    analyser: &mut SpectrumAnalyser,
) -> Result<Figure> {
    let mut f = Figure::new(
        format!(
            "fig03{letter}_spectrum_std{}",
            (1000.0 * c.std).round() as i64
        ),
        format!(
            "Fig 3({letter}): amplitude spectrum after {} real passes, impulse, std {}",
            real(p.passes),
            pct(c.std)
        ),
        "frequency at mean speed, Hz",
        "amplitude, m",
    );
    for ((label, style, color), z) in METHODS
        .into_iter()
        .zip([&c.numeric_final, &c.analytic_final])
    {
        let sp: Vec<_> = analyser
            .spectrum(z)?
            .into_iter()
            .filter(|b| b.frequency_hz <= 2000.0)
            .collect();
        f.curves.push(Curve::new(
            label,
            sp.iter().map(|b| b.frequency_hz).collect(),
            sp.iter().map(|b| b.amplitude).collect(),
            style,
            color,
        ));
    }
    f.difference = Some(Difference::new(
        "analytic",
        "numerical",
        "analytic - numerical, m",
        true,
    ));
    Ok(f)
}

/// Track, grid, sequences and standard deviations of the fig-7 Monte Carlo.
#[derive(Debug, Clone)]
struct McPlan {
    length: f64,
    dx: f64,
    sequences: usize,
    stds: Vec<f64>,
    passes: usize,
    fit_from: usize,
    theory_points: usize,
}

fn mc_plan(s: &PaperSettings) -> McPlan {
    let (length, dx, sequences, stds, theory_points) = if s.quick {
        (30.0, 1e-3, 4, vec![0.02, 0.05, 0.1], 11)
    } else {
        (
            60.0,
            1e-3,
            12,
            (1..=10).map(|k| 0.01 * k as f64).collect(),
            41,
        )
    };
    McPlan {
        length,
        dx,
        sequences,
        stds,
        passes: 100,
        fit_from: 20,
        theory_points,
    }
}

/// The three families of fig 7: (family, name, stem, letter of the title).
const MC_FAMILIES: [(Family, &str, &str, &str); 3] = [
    (Family::Normal, "normal", "fig07_growth_vs_std", ""),
    (
        Family::Uniform,
        "uniform",
        "fig07b_growth_vs_std_uniform",
        "(b)",
    ),
    (
        Family::Triangular,
        "triangular",
        "fig07c_growth_vs_std_triangular",
        "(c)",
    ),
];

/// Figure 7: growth rate against standard deviation, theory (eq 13, 33-34
/// with the exact A) and the Monte Carlo of accelerated passes.
pub fn stage_monte_carlo(model: &ModalModel, s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let plan = mc_plan(s);
    let acc = model.accelerated(ACCELERATION)?;
    let grid = Grid::from_length(plan.length, plan.dx)?;
    // The track is long so that the DFT's resolution V / L is fine against
    // the width of the growth peak (about std x 300 Hz): a short record
    // mixes in neighbouring frequencies of lower growth and biases the
    // fitted slope low (at constant speed, 60 m at 1 mm reproduces
    // n ln|A| at the peak to 1e-3).
    let z0 = profile::bump(grid, 1e-6, 1e-3, BUMP_POSITION)?;
    // The paper shows the normal distribution and says similar plots were
    // obtained for the triangular and uniform ones: all three are run.
    for (fi, (family, name, stem, letter)) in MC_FAMILIES.into_iter().enumerate() {
        let seed = s.seed.wrapping_add(1000 + 100 * fi as u64);
        // The standard deviations are independent: in parallel (the theory
        // of one beside the Monte Carlo of another), collected in order.
        let points = par::try_map(plan.stds.len(), &|k| {
            let std = plan.stds[k];
            mc_point(
                model,
                &acc,
                &plan,
                &z0,
                family,
                std,
                seed.wrapping_add(k as u64),
            )
        })?;
        let theory_x = crate::pass::transfer::linear_grid(0.0, 0.1, plan.theory_points);
        let theory = sweep_at(
            model,
            family,
            SpreadMeasure::Std,
            &theory_x,
            &GrowthOptions::default(),
        )?;
        run.figures
            .push(mc_figure(&plan, stem, name, letter, &theory, &points));
        run.claims.push(mc_claim(stem, name, fi, &points));
    }
    Ok(())
}

/// One standard deviation of fig 7: the Monte Carlo sample against theory.
struct McPoint {
    /// Mean of the sample of G_r per real pass.
    mean: f64,
    /// Its standard deviation.
    sd: f64,
    /// |mean - theory| in standard errors of the mean.
    z: f64,
    /// The two-sided 99.9 % Student t quantile for the sample size.
    t_crit: f64,
}

/// The Monte Carlo of `plan.sequences` sequences at one standard deviation,
/// fitted at the theory's peak frequency and compared with the theory.
fn mc_point(
    model: &ModalModel,
    acc: &ModalModel,
    plan: &McPlan,
    z0: &[f64],
    family: Family,
    std: f64,
    seed: u64,
) -> Result<McPoint> {
    let dist = SpeedDistribution::symmetric(family, Spread::Std(std))?;
    let th = growth_rate(model, &dist, &GrowthOptions::default())?;
    let spec = MonteCarloSpec {
        passes: plan.passes,
        sequences: plan.sequences,
        seed,
        frequency_hz: th.peak_frequency_hz,
        fit_from_pass: plan.fit_from,
        observe_every: 8,
    };
    let samples = monte_carlo(acc, plan.dx, z0, &dist, &spec)?;
    let g: Vec<f64> = samples
        .iter()
        .map(|x| x.log_growth_per_real_pass.exp_m1())
        .collect();
    let n = g.len() as f64;
    let mean = g.iter().sum::<f64>() / n;
    let sd = (g.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // Criterion: a two-sided Student t test at the 0.1 % level
    // (n - 1 degrees of freedom) of the theory against the sample mean,
    // so that 30 such checks pass by chance failure with < 3 % odds.
    let t_crit = StudentsT::new(0.0, 1.0, n - 1.0)
        .map_err(|e| Error::invalid("sequences", plan.sequences, e.to_string()))?
        .inverse_cdf(0.9995);
    Ok(McPoint {
        mean,
        sd,
        z: (mean - th.growth_rate).abs() / (sd / n.sqrt()),
        t_crit,
    })
}

/// Fig 7 (or 7b, 7c): the theory line and the Monte Carlo means with
/// +- 1 sd bars; also drawn on a log axis of G_r.
fn mc_figure(
    plan: &McPlan,
    stem: &str,
    name: &str,
    letter: &str,
    theory: &Sweep,
    points: &[McPoint],
) -> Figure {
    let mut f = Figure::new(
        stem,
        format!("Fig 7{letter}: growth rate against standard deviation ({name} speeds)"),
        "standard deviation of the speed ratio",
        "growth rate G_r per real pass",
    );
    f.curves.push(Curve::new(
        "theory (exact A, eq 13/33)",
        theory.std.clone(),
        theory.growth_rate.clone(),
        CurveStyle::Line,
        0,
    ));
    let mut mc = Curve::new(
        format!("Monte Carlo mean +- 1 sd ({} sequences)", plan.sequences),
        plan.stds.clone(),
        points.iter().map(|p| p.mean).collect(),
        CurveStyle::ErrorBars,
        1,
    );
    mc.yerr = Some(points.iter().map(|p| p.sd).collect());
    f.curves.push(mc);
    f.note = Some(format!(
        "{} accelerated passes (F = {ACCELERATION}, = {} real) per sequence, bump initial profile, track {} m at {} mm; slope of ln|Z(f_peak)| fitted over passes {}-{}",
        plan.passes,
        real(plan.passes),
        plan.length,
        1e3 * plan.dx,
        plan.fit_from,
        plan.passes
    ));
    f.y_from_zero = true;
    f.log_companion = Some("G_r".into());
    f
}

/// The claim of fig 7 (family index `fi`): theory within the Student t
/// interval of the Monte Carlo mean at every standard deviation.
fn mc_claim(stem: &str, name: &str, fi: usize, points: &[McPoint]) -> Claim {
    let within = points.iter().filter(|p| p.z <= p.t_crit).count();
    let worst = points.iter().map(|p| p.z).fold(0.0f64, f64::max);
    let crit = points.last().map_or(0.0, |p| p.t_crit);
    Claim {
        figure: stem.into(),
        paper_says: format!(
            "the Monte Carlo growth rate of accelerated simulations follows the theoretical curve ({name} speeds{})",
            if fi == 0 {
                ""
            } else {
                "; the paper: similar plots were obtained for triangular and uniform"
            }
        ),
        we_find: format!(
            "theory within the 99.9 % Student t interval of the Monte Carlo mean ({crit:.1} standard errors) at {within} of {} standard deviations (worst {worst:.1} standard errors)",
            points.len()
        ),
        holds: within == points.len(),
    }
}
