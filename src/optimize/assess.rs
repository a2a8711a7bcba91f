//! The optimum with its comparisons: what `corrugation optimize` reports
//! and `corrugation site` reuses. The policy of [`super::optimal_policy`],
//! the growth at constant speed (the baseline of the grind-interval factor,
//! fig 13), and each conventional distribution of the same limits
//! ([`super::candidates`]) by the growth analysis and, as a cross-check, by
//! this module's mixture quadrature.

use crate::error::{Error, Field, Result};
use crate::message;

/// The fields of [`PolicyFlags`] as messages name them (the front ends map
/// them to their flags and keywords).
pub mod fields {
    use crate::error::Field;

    /// [`super::PolicyFlags::min_ratio`].
    pub const MIN_RATIO: Field = Field::named("min_ratio");
    /// [`super::PolicyFlags::max_ratio`].
    pub const MAX_RATIO: Field = Field::named("max_ratio");
    /// [`super::PolicyFlags::max_std`].
    pub const MAX_STD: Field = Field::named("max_std");
    /// [`super::PolicyFlags::speed_precision`].
    pub const SPEED_PRECISION: Field = Field::named("speed_precision");
    /// [`super::PolicyFlags::robust_damping`].
    pub const ROBUST_DAMPING: Field = Field::named("robust_damping");
    /// [`super::PolicyFlags::robust_frequency`].
    pub const ROBUST_FREQUENCY: Field = Field::named("robust_frequency");
    /// [`super::PolicyFlags::tolerance`].
    pub const TOLERANCE: Field = Field::named("tolerance");
    /// [`super::PolicyFlags::atoms`].
    pub const ATOMS: Field = Field::named("atoms");
    /// [`super::PolicyFlags::fmin`].
    pub const FMIN: Field = Field::named("fmin");
    /// [`super::PolicyFlags::fmax`].
    pub const FMAX: Field = Field::named("fmax");
}
use crate::modal::ModalModel;
use crate::speed::SpeedDistribution;
use fields::*;

use super::{
    Candidate, MAX_ATOMS, MeanConstraint, OptimalPolicy, OptimizeSettings, PolicyLimits,
    RobustRange, Verified, WorstGrowth, candidates, optimal_policy_with_progress, verify_mixture,
    worst_growth,
};

/// Where [`assess_with_progress`] is (for a progress display).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// LP solve `iteration` of the cutting-plane loop is done; the verified
    /// peak exceeds the LP's bound by `relative_gap` of it.
    LpSolve {
        /// LP solves so far.
        iteration: usize,
        /// (verified peak - LP bound) / |LP bound|.
        relative_gap: f64,
    },
    /// The optimum is found; the conventional distributions are evaluated.
    Comparing,
}

/// One conventional distribution compared with the optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The distribution and its quadrature form.
    pub candidate: Candidate,
    /// Its worst peak log growth by the growth analysis
    /// ([`crate::growth::growth_rate`]), as driven.
    pub growth: WorstGrowth,
    /// The same by this module's mixture quadrature and fine grid
    /// ([`verify_mixture`]), a cross-check.
    pub cross_check: Verified,
}

/// The optimum, the constant-speed baseline and the comparisons, with the
/// limits and settings they were found under.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// The optimal policy.
    pub policy: OptimalPolicy,
    /// The limits of the policy.
    pub limits: PolicyLimits,
    /// The numerical settings.
    pub settings: OptimizeSettings,
    /// Worst growth at constant speed over the policy's models (the
    /// baseline of the grind-interval factor).
    pub baseline: WorstGrowth,
    /// The conventional distributions within the same limits.
    pub comparisons: Vec<Comparison>,
    /// The realised policy verified on the nominal model alone.
    pub nominal: Verified,
}

/// [`assess_with_progress`] without a progress display.
///
/// # Example
///
/// The example model between ratios 0.95 and 1.05 (41 atoms, the search
/// band fixed around its 297.5 Hz mode to keep the example fast): against
/// constant speed (G_r = 2.337e-5, docs/model.md, "Results on the
/// Table-1-like example model") the optimum (G_r 2.66e-6) lengthens the
/// grind interval 8.79 times (fig 13's factor), and it is no worse than any
/// feasible conventional distribution.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits, assess};
/// let limits = PolicyLimits {
///     min_ratio: 0.95,
///     max_ratio: 1.05,
///     max_std: None,
///     mean: MeanConstraint::MeanSpeed,
/// };
/// let settings = OptimizeSettings {
///     atoms: Some(41),
///     band_hz: Some((250.0, 350.0)),
///     ..OptimizeSettings::default()
/// };
/// let a = assess(&ModalModel::example(2e-7), &limits, &settings).unwrap();
/// for c in a.comparisons.iter().filter(|c| c.candidate.feasible) {
///     assert!(a.policy.log_growth <= c.growth.log_growth * (1.0 + 1e-4));
/// }
/// let r = a.report();
/// assert!((r.baseline_growth_rate / 2.337e-5 - 1.0).abs() < 1e-3);
/// assert!((r.growth_rate / 2.66e-6 - 1.0).abs() < 1e-2);
/// assert!((r.grind_interval_factor.unwrap() / 8.79 - 1.0).abs() < 1e-2);
/// assert_eq!(r.limits.mean_constraint, "mean_speed");
/// ```
pub fn assess(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<Assessment> {
    assess_with_progress(model, limits, settings, &mut |_| {})
}

/// The optimal policy ([`optimal_policy_with_progress`]), the growth at
/// constant speed, and each conventional candidate ([`candidates`], on
/// quadrature panels of zeta_min min_ratio / 2) by the growth analysis and
/// cross-checked by [`verify_mixture`]; `progress` is told each LP solve
/// and the start of the comparisons.
///
/// # Example
///
/// Between ratios 0.97 and 1.03 (41 atoms, band 250-350 Hz) the optimum
/// of the example model has G_r 4.11e-6, a grind interval 5.69 times that
/// of constant speed; the report says so, and so does its JSON.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::{
///     MeanConstraint, OptimizeSettings, PolicyLimits, Progress, assess_with_progress,
/// };
/// let limits = PolicyLimits {
///     min_ratio: 0.97,
///     max_ratio: 1.03,
///     max_std: None,
///     mean: MeanConstraint::MeanSpeed,
/// };
/// let settings = OptimizeSettings {
///     atoms: Some(41),
///     band_hz: Some((250.0, 350.0)),
///     ..OptimizeSettings::default()
/// };
/// let (mut solves, mut comparing) = (0, false);
/// let a = assess_with_progress(&ModalModel::example(2e-7), &limits, &settings, &mut |p| {
///     match p {
///         Progress::LpSolve { .. } => solves += 1,
///         Progress::Comparing => comparing = true,
///     }
/// })
/// .unwrap();
/// assert_eq!(solves, a.policy.iterations);
/// assert!(comparing);
/// let r = a.report();
/// assert!((r.growth_rate / 4.11e-6 - 1.0).abs() < 1e-2);
/// assert!((r.grind_interval_factor.unwrap() / 5.69 - 1.0).abs() < 1e-2);
/// assert_eq!(a.to_value()["grind_interval_factor"], r.grind_interval_factor.unwrap());
/// ```
pub fn assess_with_progress(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Assessment> {
    let policy = optimal_policy_with_progress(model, limits, settings, &mut |i, gap| {
        progress(Progress::LpSolve {
            iteration: i,
            relative_gap: gap,
        })
    })?;
    progress(Progress::Comparing);
    let baseline = worst_growth(&policy.models, &SpeedDistribution::Constant)?;
    let zeta = super::min_damping(&policy.models);
    let panel = 0.5 * zeta * limits.min_ratio;
    let mut comparisons = Vec::new();
    for candidate in candidates(limits, panel)? {
        let cross_check = verify_mixture(
            &policy.models,
            &candidate.mixture,
            policy.band_hz,
            policy.relative_step,
        );
        let growth = worst_growth(&policy.models, &candidate.as_driven())?;
        comparisons.push(Comparison {
            candidate,
            growth,
            cross_check,
        });
    }
    let nominal = verify_mixture(
        &policy.models[..1],
        &policy.realised,
        policy.band_hz,
        policy.relative_step,
    );
    Ok(Assessment {
        policy,
        limits: *limits,
        settings: *settings,
        baseline,
        comparisons,
        nominal,
    })
}

/// The policy settings as the command line takes them (`corrugation
/// optimize`, and `corrugation site` with its defaults). [`settings_from`]
/// checks them; its errors name the command-line flags.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyFlags {
    /// `--min-ratio`: lowest speed ratio, in (0, 1).
    pub min_ratio: f64,
    /// `--max-ratio`: highest speed ratio, > 1.
    pub max_ratio: f64,
    /// `--max-std`: cap on the spread of the speed ratio, > 0.
    pub max_std: Option<f64>,
    /// `--timetable`: keep the mean running time instead of the mean speed.
    pub timetable: bool,
    /// `--speed-precision`: std of the speed ratio by which atoms are
    /// smeared, >= 0.
    pub speed_precision: f64,
    /// `--robust-damping LO,HI`: damping scale range, 0 < LO <= HI.
    pub robust_damping: Option<(f64, f64)>,
    /// `--robust-frequency LO,HI`: per-mode frequency scale range.
    pub robust_frequency: Option<(f64, f64)>,
    /// `--atoms`: atoms in the LP, 3 to 5000; `None` automatic (the flag's
    /// 0).
    pub atoms: Option<usize>,
    /// `--tolerance`: relative tolerance of the LP loop, in (0, 0.1).
    pub tolerance: f64,
    /// `--fmin`: lowest frequency of the search band, Hz (with `fmax`).
    pub fmin: Option<f64>,
    /// `--fmax`: highest frequency of the search band, Hz (with `fmin`).
    pub fmax: Option<f64>,
}

impl PolicyFlags {
    /// The flags of `corrugation site`'s optimal policy within
    /// [`min_ratio`, `max_ratio`]: mean speed kept, nominal model only,
    /// automatic atoms and band, tolerance 1e-4.
    pub fn within(min_ratio: f64, max_ratio: f64) -> Self {
        PolicyFlags {
            min_ratio,
            max_ratio,
            max_std: None,
            timetable: false,
            speed_precision: 0.0,
            robust_damping: None,
            robust_frequency: None,
            atoms: None,
            tolerance: 1e-4,
            fmin: None,
            fmax: None,
        }
    }
}

/// Lowest speed ratio a policy may use (pass speed / mean speed): the
/// model's parameters (contact stiffness, wear gain K_b taken as
/// independent of speed, modal damping) describe the traffic near its mean
/// speed, and a pass at a fifth of it is a train coming to a stop, not a
/// running speed. Below it the search band and the quadrature also grow as
/// 1 / min_ratio (docs/hardening-site.md, "Plausible speed ratios").
pub const MIN_PLAUSIBLE_RATIO: f64 = 0.2;

/// Highest speed ratio a policy may use: five times the mean speed (at a
/// mean of 40 km/h, 200 km/h), the span of mixed traffic on one line; more
/// is a typing slip or a log in the wrong unit.
pub const MAX_PLAUSIBLE_RATIO: f64 = 5.0;

/// Highest frequency of a search band, Hz: at 1 MHz the wavelength at
/// 300 m/s is 0.3 mm, far inside the contact patch, which filters it.
pub const MAX_BAND_HZ: f64 = 1e6;

fn check_ratios(min_ratio: f64, max_ratio: f64) -> Result<()> {
    for (flag, v) in [(MIN_RATIO, min_ratio), (MAX_RATIO, max_ratio)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(Error::invalid(flag, v, "must be a finite number > 0"));
        }
    }
    if min_ratio >= 1.0 || max_ratio <= 1.0 {
        return Err(Error::invalid_pair(
            MIN_RATIO,
            min_ratio,
            MAX_RATIO,
            max_ratio,
            "need min < 1 < max so that the mean ratio 1 can be kept",
        ));
    }
    if min_ratio < MIN_PLAUSIBLE_RATIO {
        return Err(Error::invalid(
            MIN_RATIO,
            min_ratio,
            format!(
                "below {MIN_PLAUSIBLE_RATIO}: a pass at less than a fifth of the mean speed is outside what the model describes (its parameters hold near the mean speed; docs/hardening-site.md); give a ratio in [{MIN_PLAUSIBLE_RATIO}, 1)"
            ),
        ));
    }
    if max_ratio > MAX_PLAUSIBLE_RATIO {
        return Err(Error::invalid(
            MAX_RATIO,
            max_ratio,
            format!(
                "above {MAX_PLAUSIBLE_RATIO}: a pass at more than five times the mean speed is outside what the model describes (its parameters hold near the mean speed; docs/hardening-site.md); give a ratio in (1, {MAX_PLAUSIBLE_RATIO}]"
            ),
        ));
    }
    Ok(())
}

fn check_range(flag: Field, range: Option<(f64, f64)>) -> Result<()> {
    match range {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) => Err(
            Error::invalid(flag, format!("{lo},{hi}"), "need 0 < LO <= HI, both finite"),
        ),
        _ => Ok(()),
    }
}

/// The end of the message of a band given by one end only.
const BOTH_ENDS: &str =
    ": give both ends of the search band (Hz), or neither for the automatic band";

/// The search band of `fmin`/`fmax` (Hz) as [`settings_from`] checks it:
/// both or neither (the automatic band), 0 < fmin < fmax <=
/// [`MAX_BAND_HZ`]; errors name the fields `fmin` and `fmax`. A front end
/// that takes the band apart from the other flags (the band of a track may
/// give one end alone) checks it here for a modal model.
///
/// # Example
/// ```
/// use corrugation::optimize::band_from;
/// assert_eq!(band_from(None, None).unwrap(), None);
/// assert_eq!(band_from(Some(20.0), Some(3000.0)).unwrap(), Some((20.0, 3000.0)));
/// assert!(band_from(Some(20.0), None).unwrap_err().to_string().starts_with("fmin = 20"));
/// ```
pub fn band_from(fmin: Option<f64>, fmax: Option<f64>) -> Result<Option<(f64, f64)>> {
    search_band(fmin, fmax)
}

fn search_band(fmin: Option<f64>, fmax: Option<f64>) -> Result<Option<(f64, f64)>> {
    let (a, b) = match (fmin, fmax) {
        (None, None) => return Ok(None),
        (Some(a), Some(b)) => (a, b),
        (Some(a), None) => {
            return Err(Error::invalid(
                FMIN,
                a,
                message!["given without ", FMAX, BOTH_ENDS],
            ));
        }
        (None, Some(b)) => {
            return Err(Error::invalid(
                FMAX,
                b,
                message!["given without ", FMIN, BOTH_ENDS],
            ));
        }
    };
    if !(a.is_finite() && a > 0.0) {
        return Err(Error::invalid(FMIN, a, "must be a finite number of Hz > 0"));
    }
    if !(b.is_finite() && b > a) {
        return Err(Error::invalid_pair(
            FMIN,
            a,
            FMAX,
            b,
            "need 0 < low end < high end (both finite, Hz)",
        ));
    }
    if b > MAX_BAND_HZ {
        return Err(Error::invalid(
            FMAX,
            b,
            format!(
                "above {MAX_BAND_HZ} Hz: shorter than any wavelength the contact patch lets through (0.3 mm at 300 m/s)"
            ),
        ));
    }
    Ok(Some((a, b)))
}

/// Checks the flags and builds the limits and settings (60 LP solves at
/// most). Errors name the fields of [`PolicyFlags`] (`min_ratio = value:
/// reason`); each front end names them as its user wrote them (the command
/// line: `--min-ratio`).
///
/// # Example
///
/// ```
/// use corrugation::optimize::{MeanConstraint, PolicyFlags, settings_from};
/// let (limits, settings) = settings_from(&PolicyFlags::within(0.9, 1.1)).unwrap();
/// assert_eq!(limits.mean, MeanConstraint::MeanSpeed);
/// assert_eq!(settings.atoms, None);
/// assert_eq!(settings.max_iterations, 60);
/// let bad = settings_from(&PolicyFlags::within(0.9, 0.95)).unwrap_err();
/// assert_eq!(
///     bad.to_string(),
///     "min_ratio = 0.9, max_ratio = 0.95: need min < 1 < max so that the mean ratio 1 can be kept"
/// );
/// ```
pub fn settings_from(flags: &PolicyFlags) -> Result<(PolicyLimits, OptimizeSettings)> {
    let f = *flags;
    check_ratios(f.min_ratio, f.max_ratio)?;
    if let Some(s) = f.max_std
        && !(s.is_finite() && s > 0.0)
    {
        return Err(Error::invalid(MAX_STD, s, "must be a finite number > 0"));
    }
    if !(f.speed_precision.is_finite() && f.speed_precision >= 0.0) {
        return Err(Error::invalid(
            SPEED_PRECISION,
            f.speed_precision,
            "must be a finite number >= 0",
        ));
    }
    if !(f.tolerance.is_finite() && f.tolerance > 0.0 && f.tolerance < 0.1) {
        return Err(Error::invalid(
            TOLERANCE,
            f.tolerance,
            "must be in (0, 0.1)",
        ));
    }
    if let Some(n) = f.atoms
        && !(3..=MAX_ATOMS).contains(&n)
    {
        return Err(Error::invalid(
            ATOMS,
            n,
            format!("must be 0 (automatic) or between 3 and {MAX_ATOMS}"),
        ));
    }
    check_range(ROBUST_DAMPING, f.robust_damping)?;
    check_range(ROBUST_FREQUENCY, f.robust_frequency)?;
    let band_hz = search_band(f.fmin, f.fmax)?;
    let limits = PolicyLimits {
        min_ratio: f.min_ratio,
        max_ratio: f.max_ratio,
        max_std: f.max_std,
        mean: if f.timetable {
            MeanConstraint::RunningTime
        } else {
            MeanConstraint::MeanSpeed
        },
    };
    let settings = OptimizeSettings {
        atoms: f.atoms,
        speed_precision: f.speed_precision,
        robust: RobustRange {
            damping_scale: f.robust_damping,
            frequency_scale: f.robust_frequency,
        },
        band_hz,
        tolerance: f.tolerance,
        max_iterations: 60,
    };
    Ok((limits, settings))
}
