//! The best speed policy: the distribution of pass-speed ratios, within
//! operating limits, that least lets corrugation grow.
//!
//! The log growth per pass at angular frequency w is
//! E[ln|A(i w; x)|] (eq 13 with the factor n restored; docs/model.md,
//! "Growth under speed distributions"), which is **linear in the
//! distribution of x**. On a grid of speed ratios x_j
//! (the *atoms*) with probabilities q_j it is sum_j q_j L(w, x_j),
//! L = ln|A| of eq (8). Minimising the growth peak max_w of it (eq 33-34:
//! G_r = max_w g(w) - 1, g = exp E[ln|A|]) is the minimax linear program
//!
//! ```text
//! minimise t   subject to   sum_j q_j L(w_m, x_j) <= t     for every w_m (and model)
//!                           sum_j q_j = 1,  q_j >= 0
//!                           sum_j q_j x_j = 1              (mean speed ratio 1), or
//!                           sum_j q_j / x_j = 1            (timetable: fixed running time)
//!                           sum_j q_j (x_j - 1)^2 <= S^2   (optional spread cap)
//! ```
//!
//! solved with `good_lp` + `microlp` by cutting planes: solve on a coarse
//! frequency set, verify the optimum on a fine grid (relative step
//! zeta_min / 8, plus every atom's resonance w_i / x_j, each local maximum
//! refined by golden-section search), add the frequencies where the verified
//! value exceeds t, and solve again until the verified peak is within the
//! tolerance of t. t is a lower bound of the optimum over the atom grid and
//! the verified peak of the returned policy is what it really achieves, so
//! the remaining gap is a certificate of near-optimality.
//!
//! * `speed_precision` P > 0 smears each atom into N(x_j, P^2) cut at
//!   x_j -+ 6 P and truncated to [min_ratio, max_ratio] (a train control
//!   that never leaves the limits; the speed limit is not exceeded): a
//!   policy a driver or train control can follow, whose realised speeds
//!   stay within the limits, so it competes with the candidates on equal
//!   terms. The smeared L is computed by composite Gauss-Legendre quadrature
//!   on a shared node grid over [min_ratio, max_ratio] whose panels are
//!   narrower than both P and the resonance width, and is still linear in
//!   q; the constraints use the smeared atoms' (quadrature) moments, which
//!   include the truncation's shift of the mean.
//! * A robust policy minimises the worst growth over a grid of models: every
//!   damping ratio scaled by levels across a range, each mode's frequency
//!   scaled by levels across a range (its modal mass divided by the square
//!   of the scale, which keeps K_ci / w_i^2 and so the static force of eq 8
//!   unchanged). Every model is just more rows; models, too, enter by
//!   cutting planes.
//!
//! The loop is written once ([`cutting_planes`]) against the dynamics of a
//! pass ([`PolicyPass`], module [`pass`]): a modal or fitted model is a
//! [`ModalPolicyPass`] (the grids above), a track a
//! [`track::TrackPolicyPass`] (module [`track`]); a new kind of dynamics
//! implements the trait.

mod assess;
/// The fields of a policy request as messages name them.
pub use assess::fields as policy_fields;
mod estimate;
mod lp;
pub mod mixture;
pub mod on_track;
pub mod pass;
mod plot;
mod report;
pub mod request;
pub mod track;
pub mod traffic;
pub mod train;

use std::borrow::Cow;

use good_lp::{Expression, ProblemVariables, Solution, SolverModel, Variable, microlp, variable};

use crate::error::{Error, Result, require_finite, require_positive};
use crate::growth::limit::LinearLimit;
use crate::growth::source::ModelReport;
use crate::modal::ModalModel;
use crate::pass::PassTransfer;
use crate::speed::SpeedDistribution;
pub use assess::{
    Assessment, Comparison, MAX_BAND_HZ, MAX_PLAUSIBLE_RATIO, MIN_PLAUSIBLE_RATIO, PolicyFlags,
    Progress, assess, assess_with_progress, band_from, settings_from,
};
pub(crate) use estimate::grid_points;
pub use estimate::{ASSUMED_LP_SOLVES, WorkEstimate, estimate_work};
pub use mixture::{LocalMax, SpeedMixture};
use mixture::{log_grid_with_seeds, push_composite_gl, refined_maxima, scanned_maxima};
pub use pass::{
    BandPolicyPass, DistributionGrowth, LpPath, PolicyOutcome, PolicyPass, Resolution,
    cutting_planes, cutting_planes_with,
};
pub use report::{
    ComparisonReport, DistributionReport, LimitsReport, PolicyReport, RealisedReport, RobustReport,
};

/// Which average speed the policy must keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeanConstraint {
    /// E(x) = 1: the mean pass speed is the model's mean speed.
    MeanSpeed,
    /// E[1/x] = 1: the mean running time is that at the model's speed (the
    /// timetable's form; the model's `mean_speed` is then the speed that
    /// keeps time, the harmonic mean of the pass speeds).
    RunningTime,
}

/// Operating limits of a speed policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyLimits {
    /// Lowest speed ratio allowed (> 0, < 1).
    pub min_ratio: f64,
    /// Highest speed ratio allowed (> 1).
    pub max_ratio: f64,
    /// Optional cap S on sqrt(E[(x - 1)^2]) (the standard deviation when
    /// E(x) = 1).
    pub max_std: Option<f64>,
    /// The mean constraint.
    pub mean: MeanConstraint,
}

impl PolicyLimits {
    /// Checks the limits: 0 < min_ratio < 1 < max_ratio, max_std > 0.
    pub fn validate(&self) -> Result<()> {
        require_positive("min_ratio", self.min_ratio)?;
        require_finite("max_ratio", self.max_ratio)?;
        if self.min_ratio >= 1.0 {
            return Err(Error::invalid(
                "min_ratio",
                self.min_ratio,
                "must be < 1 (the policy must be able to keep the mean speed ratio 1)",
            ));
        }
        if self.max_ratio <= 1.0 {
            return Err(Error::invalid(
                "max_ratio",
                self.max_ratio,
                "must be > 1 (the policy must be able to keep the mean speed ratio 1)",
            ));
        }
        if let Some(s) = self.max_std {
            require_positive("max_std", s)?;
        }
        Ok(())
    }
}

/// The range of model uncertainty a robust policy must cover.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobustRange {
    /// Every damping ratio scaled by a factor in [lo, hi].
    pub damping_scale: Option<(f64, f64)>,
    /// Each mode's frequency scaled by a factor in [lo, hi], independently.
    pub frequency_scale: Option<(f64, f64)>,
}

/// Numerical settings of [`optimal_policy`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizeSettings {
    /// Number of atoms on [min_ratio, max_ratio] (3 to 5000); `None` picks
    /// a spacing of zeta_min / 2 (between 41 and 401 atoms). The ratio 1 is
    /// always added.
    pub atoms: Option<usize>,
    /// Speed-holding precision P (standard deviation in speed ratio) by which
    /// each atom is smeared; 0 for exact speeds.
    pub speed_precision: f64,
    /// Model uncertainty to be robust against.
    pub robust: RobustRange,
    /// Frequency band (Hz at mean speed) over which the peak is sought;
    /// `None` covers every resonance seen at any ratio (see [`default_band`]).
    pub band_hz: Option<(f64, f64)>,
    /// Relative tolerance of the cutting-plane loop: stop when the verified
    /// peak log growth exceeds the LP's t by at most this fraction of t.
    pub tolerance: f64,
    /// Most LP solves before the loop gives up (refuses).
    pub max_iterations: usize,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            atoms: None,
            speed_precision: 0.0,
            robust: RobustRange::default(),
            band_hz: None,
            tolerance: 1e-4,
            max_iterations: 60,
        }
    }
}

/// The optimum found by [`optimal_policy`].
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalPolicy {
    /// Atom speed ratios with positive probability (the policy's targets).
    pub speed_ratio: Vec<f64>,
    /// Their probabilities, summing to 1.
    pub probability: Vec<f64>,
    /// The speeds as driven: the atoms smeared by the speed precision (the
    /// atoms themselves when it is 0). All growth figures refer to this.
    pub realised: SpeedMixture,
    /// Verified peak log growth per pass, max_w E[ln|A|] (worst model when
    /// robust), from the fine grid.
    pub log_growth: f64,
    /// G_r = expm1(log_growth), eq (34), verified.
    pub growth_rate: f64,
    /// Frequency (Hz at mean speed) of the verified peak.
    pub peak_frequency_hz: f64,
    /// Index into [`OptimalPolicy::models`] of the model with the peak.
    pub peak_model: usize,
    /// The LP's optimal t (a lower bound of the optimum over the atom grid).
    pub lp_log_growth: f64,
    /// LP solves.
    pub iterations: usize,
    /// Frequencies evaluated in the final verification, per model.
    pub verified_grid_points: usize,
    /// Frequency rows in the final LP.
    pub lp_rows: usize,
    /// The models the growth was verified on (the nominal one first).
    pub models: Vec<ModalModel>,
    /// The frequency band searched, Hz.
    pub band_hz: (f64, f64),
    /// Relative step of the verification grid.
    pub relative_step: f64,
    /// Number of atoms in the LP.
    pub atoms: usize,
}

/// Verified growth figures of one mixture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verified {
    /// max_w E[ln|A|] (worst model).
    pub log_growth: f64,
    /// Its frequency, Hz at mean speed.
    pub peak_frequency_hz: f64,
    /// Index of the worst model.
    pub peak_model: usize,
    /// Frequencies evaluated per model.
    pub grid_points: usize,
}

/// The default search band for models `models` and speed ratios within
/// [lo, hi]: from a quarter of the lowest resonance seen at the highest
/// ratio to four times the highest seen at the lowest, in Hz (resonances
/// of either form, [`ModalModel::resonances`]). On a fitted model the band
/// is then clipped to [f_lo' / lo, f_hi / hi], f_lo' = max(f_lo, 1e-3 f_hi),
/// where every evaluation x f stays inside `fit_band_hz` = [f_lo, f_hi]
/// (the whole of it when the fit has no resonance in its band).
pub fn default_band(models: &[ModalModel], lo: f64, hi: f64) -> (f64, f64) {
    let fmin = models
        .iter()
        .flat_map(|m| m.resonances().into_iter().map(|x| x.0))
        .fold(f64::INFINITY, f64::min);
    let fmax = models
        .iter()
        .flat_map(|m| m.resonances().into_iter().map(|x| x.0))
        .fold(0.0, f64::max);
    let (mut a, mut b) = (0.25 * fmin / hi, 4.0 * fmax / lo);
    for [flo, fhi] in models.iter().filter_map(ModalModel::fit_band_hz) {
        let (clo, chi) = (flo.max(1e-3 * fhi) / lo, fhi / hi);
        if a.is_finite() && b > 0.0 {
            (a, b) = (a.max(clo), b.min(chi));
        } else {
            (a, b) = (clo, chi);
        }
    }
    (a, b)
}

/// The smallest damping ratio of the resonances of `models`
/// ([`ModalModel::resonances`]); a fitted model's real poles count as
/// zeta = 1, so a fitted model gives at most 1. For the mode form this is
/// [`ModalModel::min_damping_ratio_of`].
pub(crate) fn min_damping(models: &[ModalModel]) -> f64 {
    models
        .iter()
        .map(|m| {
            let z = m
                .resonances()
                .into_iter()
                .map(|r| r.1)
                .fold(f64::INFINITY, f64::min);
            if m.is_fitted() { z.min(1.0) } else { z }
        })
        .fold(f64::INFINITY, f64::min)
}

/// Verifies max_w E[ln|A(i w; x)|] of `mixture` over `models` on a
/// logarithmic grid across `band_hz`: relative step `relative_step` around
/// every mode's resonance as seen at the mixture's speed ratios (w_i / x
/// for x in its range, widened by 0.8 .. 1.25), 1 % elsewhere; seeded with
/// every node's resonances w_i / x_k (for up to 400 nodes); each local
/// maximum within 2 % of the largest refined by golden-section search.
pub fn verify_mixture(
    models: &[ModalModel],
    mixture: &SpeedMixture,
    band_hz: (f64, f64),
    relative_step: f64,
) -> Verified {
    let mut best = Verified {
        log_growth: f64::NEG_INFINITY,
        peak_frequency_hz: f64::NAN,
        peak_model: 0,
        grid_points: 0,
    };
    for (k, m) in models.iter().enumerate() {
        let tf = PassTransfer::new(m);
        let grid = model_grid(m, mixture, band_hz, relative_step);
        let f = |w: f64| mixture.expected_log_gain(&tf, w);
        // The grid ranked by the modes' bounded scan where there is one
        // (the exact scan's maxima, bit for bit; `scanned_maxima`).
        let scan = tf.mixture_scan(&mixture.ratios, &mixture.weights, &grid);
        let maxima = |above: f64| match &scan {
            Some(scan) => scanned_maxima(scan, &f, &grid, above, 1),
            None => refined_maxima(&f, &grid, above, 1),
        };
        // Refine every local maximum whose grid value is within 2 % of the
        // largest: at a relative step of zeta / 8 a sampled resonance peak
        // falls short of its top by at most ~(1/16)^2 = 0.4 %.
        let (max, n) = maxima(f64::INFINITY);
        let top = max.first().map_or(f64::INFINITY, |m| m.value);
        let (max, n) = if top.is_finite() {
            maxima(top - 0.02 * top.abs())
        } else {
            (max, n)
        };
        best.grid_points = n;
        if let Some(top) = max.first()
            && top.value > best.log_growth
        {
            best.log_growth = top.value;
            best.peak_frequency_hz = top.omega / std::f64::consts::TAU;
            best.peak_model = k;
        }
    }
    best
}

fn model_grid(
    m: &ModalModel,
    mixture: &SpeedMixture,
    band_hz: (f64, f64),
    relative_step: f64,
) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut seeds = Vec::new();
    let resonances = m.resonances();
    if mixture.ratios.len() <= 400 {
        for &(f, _) in &resonances {
            for &x in &mixture.ratios {
                seeds.push(tau * f / x);
            }
        }
    }
    // Fine step only where resonances can be seen: around w_i / x for x in
    // the mixture's range, with a margin of 0.8 .. 1.25; a 1 % step
    // elsewhere, where E[ln|A|] varies on the scale of the distance to the
    // nearest resonance (>= 20 %).
    let (lo, hi) = (tau * band_hz.0, tau * band_hz.1);
    let (xlo, xhi) = mixture.range();
    for &(f, _) in &resonances {
        let a = (0.8 * tau * f / xhi).max(lo);
        let b = (1.25 * tau * f / xlo).min(hi);
        if b > a {
            seeds.extend(log_grid_with_seeds(a, b, relative_step, &[]));
        }
    }
    log_grid_with_seeds(lo, hi, relative_step.max(0.01), &seeds)
}

/// The set of models a robust policy is verified on: the nominal model
/// first, then the product of damping levels (5 geometric levels across the
/// range) and per-mode frequency levels (LO, 1, HI when the range holds 1,
/// else 3 geometric levels; 2 levels for more than 3 modes). At most 8 modes with a frequency range.
pub fn robust_models(model: &ModalModel, robust: &RobustRange) -> Result<Vec<ModalModel>> {
    let levels = |field: &str, r: Option<(f64, f64)>, n: usize| -> Result<Vec<f64>> {
        match r {
            None => Ok(vec![1.0]),
            Some((lo, hi)) => {
                require_positive(field, lo)?;
                require_positive(field, hi)?;
                if hi < lo {
                    return Err(Error::invalid(field, format!("{lo},{hi}"), "need LO <= HI"));
                }
                if hi == lo {
                    return Ok(vec![lo]);
                }
                if n == 3 && lo < 1.0 && hi > 1.0 {
                    return Ok(vec![lo, 1.0, hi]);
                }
                Ok((0..n)
                    .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
                    .collect())
            }
        }
    };
    if model.is_fitted() {
        let given = match (robust.damping_scale, robust.frequency_scale) {
            (Some(r), _) => Some(("robust_damping", r)),
            (None, Some(r)) => Some(("robust_frequency", r)),
            (None, None) => None,
        };
        if let Some((field, (lo, hi))) = given {
            return Err(Error::invalid(
                field,
                format!("{lo},{hi}"),
                "a fitted model's sections are not modes: robust ranges scale each mode's \
                 damping ratio and frequency, which a fit does not hold (give the model in the \
                 [[mode]] form, or drop the robust range)",
            ));
        }
        return Ok(vec![model.clone()]);
    }
    let nm = model.modes.len();
    let damping = levels("robust_damping", robust.damping_scale, 5)?;
    let freq = levels(
        "robust_frequency",
        robust.frequency_scale,
        if nm <= 3 { 3 } else { 2 },
    )?;
    if freq.len() > 1 && nm > 8 {
        return Err(Error::invalid(
            "robust_frequency",
            nm,
            "a robust frequency range supports at most 8 modes",
        ));
    }
    let mut out = vec![model.clone()];
    let combos = freq.len().pow(nm as u32);
    for &d in &damping {
        for c in 0..combos {
            let mut m = model.with_damping_scale(d)?;
            let mut code = c;
            for mode in &mut m.modes {
                let s = freq[code % freq.len()];
                code /= freq.len();
                mode.frequency_hz *= s;
                mode.modal_mass /= s * s;
            }
            m.validate()?;
            if !out.contains(&m) {
                out.push(m);
            }
        }
    }
    Ok(out)
}

/// The quadrature nodes of the LP's columns on [lo, hi] for a speed
/// precision P > 0: 4 per panel, panels no wider than min(resolution, P / 2)
/// (see [`Columns`]); 0 for exact speeds.
pub(crate) fn column_node_count(lo: f64, hi: f64, precision: f64, resolution: f64) -> f64 {
    if precision == 0.0 {
        return 0.0;
    }
    let panel = resolution.min(0.5 * precision);
    4.0 * ((hi - lo) / panel).ceil().max(1.0)
}

/// Refuses smeared columns on [lo, hi] that need more than
/// [`MAX_COLUMN_NODES`] quadrature nodes (see [`column_node_count`]).
pub(crate) fn check_column_nodes(lo: f64, hi: f64, precision: f64, resolution: f64) -> Result<()> {
    let count = column_node_count(lo, hi, precision, resolution);
    if count > MAX_COLUMN_NODES as f64 {
        let coarsest = column_node_count(lo, hi, f64::INFINITY, resolution);
        let advice = if coarsest > MAX_COLUMN_NODES as f64 {
            "give 0 (exact speeds) or a narrower range: the resonance width alone needs more"
                .to_string()
        } else {
            format!(
                "give 0 (exact speeds) or a precision of at least {:.2e}",
                8.0 * (hi - lo) / MAX_COLUMN_NODES as f64
            )
        };
        return Err(Error::invalid(
            "speed_precision",
            precision,
            format!(
                "too fine against the range [{lo}, {hi}]: {count:.3e} quadrature nodes, more than {MAX_COLUMN_NODES}; {advice}"
            ),
        ));
    }
    Ok(())
}

/// The LP's columns: atoms x_j, each a (possibly smeared) mixture on a
/// shared node grid.
struct Columns {
    atoms: Vec<f64>,
    nodes: Vec<f64>,
    /// For each atom: first node index and the masses from there.
    weights: Vec<(usize, Vec<f64>)>,
}

impl Columns {
    fn build(lo: f64, hi: f64, count: usize, precision: f64, resolution: f64) -> Result<Self> {
        let mut atoms = crate::pass::transfer::linear_grid(lo, hi, count);
        if !atoms.contains(&1.0) {
            atoms.push(1.0);
            atoms.sort_by(f64::total_cmp);
        }
        if precision == 0.0 {
            let weights = (0..atoms.len()).map(|j| (j, vec![1.0])).collect();
            return Ok(Columns {
                nodes: atoms.clone(),
                atoms,
                weights,
            });
        }
        let cut = 6.0 * precision;
        let panel = resolution.min(0.5 * precision);
        // Counted before any allocation: a precision of 1e-9 would ask for
        // billions of nodes.
        check_column_nodes(lo, hi, precision, resolution)?;
        let mut nodes = Vec::new();
        let mut gl = Vec::new();
        push_composite_gl(lo, hi, panel, &|_| 1.0, &mut nodes, &mut gl);
        let mut weights = Vec::with_capacity(atoms.len());
        for &x in &atoms {
            let start = nodes.partition_point(|&n| n < x - cut);
            let end = nodes.partition_point(|&n| n <= x + cut);
            let mut w: Vec<f64> = (start..end)
                .map(|k| {
                    let z = (nodes[k] - x) / precision;
                    gl[k] * (-0.5 * z * z).exp()
                })
                .collect();
            let total: f64 = w.iter().sum();
            for v in &mut w {
                *v /= total;
            }
            weights.push((start, w));
        }
        Ok(Columns {
            atoms,
            nodes,
            weights,
        })
    }

    /// E_j[f] for each column.
    fn moments(&self, f: impl Fn(f64) -> f64) -> Vec<f64> {
        self.weights
            .iter()
            .map(|(s, w)| {
                w.iter()
                    .enumerate()
                    .map(|(i, v)| v * f(self.nodes[s + i]))
                    .sum()
            })
            .collect()
    }

    /// Row of the LP: E_j[ln|A(i omega; x)|] for each column (omega the
    /// mean-speed angular frequency, rad/s). Refused where a coefficient is
    /// not finite (a receptance that overflows or is not defined at a wheel
    /// frequency omega x), naming the frequency and the speed ratio: the LP
    /// solver needs finite rows.
    fn row<T: crate::growth::receptance::LogGain>(&self, tf: &T, omega: f64) -> Result<Vec<f64>> {
        let l: Vec<f64> = self.nodes.iter().map(|&x| tf.log_gain(omega, x)).collect();
        if let Some(k) = l.iter().position(|v| !v.is_finite()) {
            return Err(not_finite_row(omega, self.nodes[k], l[k]));
        }
        let row: Vec<f64> = self
            .weights
            .iter()
            .map(|(s, w)| w.iter().enumerate().map(|(i, v)| v * l[s + i]).sum())
            .collect();
        match row.iter().position(|v| !v.is_finite()) {
            Some(j) => Err(not_finite_row(omega, self.atoms[j], row[j])),
            None => Ok(row),
        }
    }

    /// The realised mixture of probabilities `q` over the columns.
    fn realised(&self, q: &[f64]) -> Result<SpeedMixture> {
        let mut v = vec![0.0; self.nodes.len()];
        for (j, (s, w)) in self.weights.iter().enumerate() {
            if q[j] > 0.0 {
                for (i, x) in w.iter().enumerate() {
                    v[s + i] += q[j] * x;
                }
            }
        }
        SpeedMixture::from_nodes(self.nodes.clone(), v)
    }
}

/// The refusal of an LP row whose coefficient at the mean-speed angular
/// frequency `omega` (rad/s) and speed ratio `x` is `value`, not finite.
fn not_finite_row(omega: f64, x: f64, value: f64) -> Error {
    let f = omega / std::f64::consts::TAU;
    Error::invalid(
        "band",
        format!("{f} Hz"),
        format!(
            "ln|A| at the mean-speed frequency {f} Hz and speed ratio {x} (wheel frequency {} Hz) \
             is {value}, not a finite number: the receptance is not usable there; narrow the band \
             (--fmin/--fmax) to where it is finite",
            f * x
        ),
    )
}

/// The first coefficient of the LP that is not finite, as (what, value):
/// checked before the solver, which requires finite coefficients.
fn first_non_finite(
    rows: &[Vec<f64>],
    scale: f64,
    mean_coef: &[f64],
    spread: Option<(&[f64], f64)>,
) -> Option<(String, f64)> {
    let bad = |v: &f64| !v.is_finite();
    for (i, r) in rows.iter().enumerate() {
        if let Some(v) = r.iter().map(|c| c / scale).find(bad) {
            return Some((format!("growth row {i}"), v));
        }
    }
    if let Some(&v) = mean_coef.iter().find(|v| bad(v)) {
        return Some(("the mean constraint".into(), v));
    }
    if let Some((m2, cap2)) = spread
        && let Some(v) = m2.iter().map(|m| m / cap2).find(bad)
    {
        return Some(("the spread cap".into(), v));
    }
    None
}

/// Solves the minimax LP on the given rows; returns (t, q) in unscaled units.
/// Every coefficient is checked finite first ([`first_non_finite`]).
fn solve_lp(
    rows: &[Vec<f64>],
    scale: f64,
    mean_coef: &[f64],
    spread: Option<(&[f64], f64)>,
) -> Result<(f64, Vec<f64>)> {
    check_finite(rows, scale, mean_coef, spread)?;
    let n = mean_coef.len();
    let mut vars = ProblemVariables::new();
    let q: Vec<Variable> = (0..n)
        .map(|_| vars.add(variable().min(0.0).max(1.0)))
        .collect();
    let t = vars.add(variable());
    let mut problem = vars.minimise(t).using(microlp);
    for r in rows {
        let mut e = Expression::with_capacity(n + 1);
        for (j, &c) in r.iter().enumerate() {
            e.add_mul(c / scale, q[j]);
        }
        e.add_mul(-1.0, t);
        problem.add_constraint(e.leq(0.0));
    }
    let mut sum = Expression::with_capacity(n);
    let mut mean = Expression::with_capacity(n);
    let dev_scale = mean_row_scale(mean_coef);
    for j in 0..n {
        sum.add_mul(1.0, q[j]);
        mean.add_mul((mean_coef[j] - 1.0) / dev_scale, q[j]);
    }
    problem.add_constraint(sum.eq(1.0));
    problem.add_constraint(mean.eq(0.0));
    if let Some((m2, cap2)) = spread {
        let mut e = Expression::with_capacity(n);
        for j in 0..n {
            e.add_mul(m2[j] / cap2, q[j]);
        }
        problem.add_constraint(e.leq(1.0));
    }
    let sol = problem.solve().map_err(|e| match e {
        good_lp::ResolutionError::Infeasible => infeasible_limits(),
        other => lp_failed(other),
    })?;
    let qv = normalised(q.iter().map(|&v| sol.value(v)));
    Ok((sol.value(t) * scale, qv))
}

/// Every coefficient of the LP finite, or the refusal naming the first
/// that is not ([`first_non_finite`]).
fn check_finite(
    rows: &[Vec<f64>],
    scale: f64,
    mean_coef: &[f64],
    spread: Option<(&[f64], f64)>,
) -> Result<()> {
    match first_non_finite(rows, scale, mean_coef, spread) {
        Some((what, v)) => Err(Error::Accuracy {
            reason: format!(
                "a coefficient of the LP ({what}) is {v}, not finite; the solver is not run"
            ),
        }),
        None => Ok(()),
    }
}

/// The scale d of the mean constraint's row sum_j q_j (m_j - 1) / d = 0:
/// the largest |m_j - 1| of the atoms' moments.
fn mean_row_scale(mean_coef: &[f64]) -> f64 {
    mean_coef
        .iter()
        .fold(0.0f64, |a, &c| a.max((c - 1.0).abs()))
}

/// The refusal of an infeasible LP: no distribution meets the limits.
fn infeasible_limits() -> Error {
    Error::invalid(
        "limits",
        "infeasible",
        "no speed distribution on the atom grid meets the limits (mean, range and spread cap together)",
    )
}

/// The refusal of an LP the solver failed on for another reason.
fn lp_failed(e: impl std::fmt::Display) -> Error {
    Error::Accuracy {
        reason: format!("the LP solver failed: {e}"),
    }
}

/// The LP's probabilities clipped at 0 and normalised to sum 1.
fn normalised(q: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut qv: Vec<f64> = q.map(|v| v.max(0.0)).collect();
    let total: f64 = qv.iter().sum();
    for v in &mut qv {
        *v /= total;
    }
    qv
}

/// Finds the speed policy with the least verified growth peak within
/// `limits` (see the module documentation for the LP and the loop).
///
/// Errors: invalid limits or settings; `Error::Accuracy` when the loop does
/// not close the gap between the LP bound and the verified peak within
/// `settings.max_iterations` solves.
pub fn optimal_policy(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<OptimalPolicy> {
    optimal_policy_with_progress(model, limits, settings, &mut |_, _| {})
}

/// [`optimal_policy`] with a callback `(iteration, relative gap)` after
/// every LP solve (for a progress display).
///
/// # Example
///
/// The example model between ratios 0.9 and 1.1 (the search band fixed
/// to keep the example fast): the optimum's verified G_r is 1.506e-6
/// (15.5 times below constant speed's 2.337e-5), its peak log growth is
/// within the tolerance of the LP's lower bound, the mean ratio is 1, and
/// every solve was reported.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::{
///     MeanConstraint, OptimizeSettings, PolicyLimits, optimal_policy_with_progress,
/// };
/// let model = ModalModel::example(2e-7);
/// let limits = PolicyLimits {
///     min_ratio: 0.9,
///     max_ratio: 1.1,
///     max_std: None,
///     mean: MeanConstraint::MeanSpeed,
/// };
/// let settings = OptimizeSettings {
///     atoms: Some(41),
///     band_hz: Some((200.0, 400.0)),
///     ..OptimizeSettings::default()
/// };
/// let mut solves = 0;
/// let p = optimal_policy_with_progress(&model, &limits, &settings, &mut |_, _| solves += 1)
///     .unwrap();
/// assert_eq!(solves, p.iterations);
/// assert!((p.growth_rate / 1.506e-6 - 1.0).abs() < 1e-2);
/// assert!(p.log_growth - p.lp_log_growth <= 1e-4 * p.lp_log_growth.abs());
/// // The mean speed ratio is kept: E(x) = 1.
/// let mean: f64 = p.speed_ratio.iter().zip(&p.probability).map(|(x, q)| x * q).sum();
/// assert!((mean - 1.0).abs() < 1e-9);
/// ```
pub fn optimal_policy_with_progress(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<OptimalPolicy> {
    let pass = ModalPolicyPass::new(model, limits, settings)?;
    let outcome = cutting_planes(&pass, limits, settings, progress)?;
    Ok(pass.into_policy(outcome))
}

/// Checks the numerical settings that need no model: speed precision >= 0,
/// tolerance > 0.
fn check_settings(settings: &OptimizeSettings) -> Result<()> {
    require_finite("speed_precision", settings.speed_precision)?;
    if settings.speed_precision < 0.0 {
        return Err(Error::invalid(
            "speed_precision",
            settings.speed_precision,
            "must be >= 0",
        ));
    }
    require_positive("tolerance", settings.tolerance)
}

/// The number of atoms: `settings.atoms`, or a spacing of zeta_min / 2
/// across [lo, hi] (41 to 401 atoms); between 3 and 5000.
fn atom_count(settings: &OptimizeSettings, zeta: f64, lo: f64, hi: f64) -> Result<usize> {
    let atoms = settings
        .atoms
        .unwrap_or_else(|| (((hi - lo) / (0.5 * zeta)).ceil() as usize + 1).clamp(41, 401));
    if !(3..=MAX_ATOMS).contains(&atoms) {
        return Err(Error::invalid(
            "atoms",
            atoms,
            format!("must be between 3 and {MAX_ATOMS}"),
        ));
    }
    Ok(atoms)
}

/// Most atoms of the LP ([`OptimizeSettings::atoms`]).
pub const MAX_ATOMS: usize = 5000;

/// Most quadrature nodes of the LP's smeared columns (a speed precision
/// much finer than the resonance width against a wide range).
pub const MAX_COLUMN_NODES: usize = 200_000;

/// The search band, Hz: `settings.band_hz` checked, or [`default_band`].
fn search_band(
    settings: &OptimizeSettings,
    models: &[ModalModel],
    lo: f64,
    hi: f64,
) -> Result<(f64, f64)> {
    match settings.band_hz {
        Some((a, b)) => {
            require_positive("fmin", a)?;
            require_finite("fmax", b)?;
            if b <= a {
                return Err(Error::invalid(
                    assess::fields::FMAX,
                    b,
                    crate::message!["must be > ", assess::fields::FMIN],
                ));
            }
            for m in models.iter().filter(|m| m.is_fitted()) {
                PassTransfer::new(m).check_band([a, b], [lo, hi])?;
            }
            Ok((a, b))
        }
        None => {
            let (a, b) = default_band(models, lo, hi);
            if let Some([flo, fhi]) = models.iter().find_map(ModalModel::fit_band_hz)
                && b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater)
            {
                return Err(Error::invalid(
                    "speed ratios",
                    format!("{lo} to {hi}"),
                    format!(
                        "the fitted model holds on fit_band_hz = [{flo}, {fhi}] Hz only, too \
                         narrow for this speed range (no frequency f keeps x f inside it for \
                         every ratio x)"
                    ),
                ));
            }
            Ok((a, b))
        }
    }
}

/// The largest |entry| of the rows, by which the LP is scaled; refused
/// when it is not finite and > 0.
fn row_scale(rows: &[Vec<f64>]) -> Result<f64> {
    let scale = rows
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |a, &v| a.max(v.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(Error::Accuracy {
            reason: format!("the growth rows have no finite non-zero scale ({scale})"),
        });
    }
    Ok(scale)
}

/// A modal or fitted model prepared for one optimisation: its robust
/// variants ([`robust_models`], the nominal model first), the search band
/// ([`OptimizeSettings::band_hz`] checked, or [`default_band`]) and the
/// smallest damping ratio zeta_min of the variants, which sets the atoms'
/// spacing (zeta_min / 2), the quadrature panels (zeta_min min_ratio / 2)
/// and the verification step (zeta_min / 8). The grids are seeded by the
/// resonances of each variant seen at the speed ratios.
#[derive(Debug, Clone)]
pub struct ModalPolicyPass {
    models: Vec<ModalModel>,
    tfs: Vec<PassTransfer>,
    zeta: f64,
    /// The limits' [min_ratio, max_ratio].
    range: (f64, f64),
    band_hz: (f64, f64),
}

impl ModalPolicyPass {
    /// `model` prepared for a policy within `limits` under `settings`
    /// (the model, the limits and the settings checked; robust ranges
    /// expanded to their models; the band chosen).
    pub fn new(
        model: &ModalModel,
        limits: &PolicyLimits,
        settings: &OptimizeSettings,
    ) -> Result<Self> {
        model.validate()?;
        limits.validate()?;
        check_settings(settings)?;
        let models = robust_models(model, &settings.robust)?;
        let zeta = min_damping(&models);
        let (lo, hi) = (limits.min_ratio, limits.max_ratio);
        let band_hz = search_band(settings, &models, lo, hi)?;
        let tfs = models.iter().map(PassTransfer::new).collect();
        Ok(ModalPolicyPass {
            models,
            tfs,
            zeta,
            range: (lo, hi),
            band_hz,
        })
    }

    /// The models the policy is verified on (the nominal one first).
    pub fn models(&self) -> &[ModalModel] {
        &self.models
    }

    /// The policy of the loop's `outcome` on these models.
    fn into_policy(self, outcome: PolicyOutcome) -> OptimalPolicy {
        let (speed_ratio, probability) = outcome.support();
        let relative_step = self.resolution().relative_step;
        OptimalPolicy {
            speed_ratio,
            probability,
            realised: outcome.realised,
            log_growth: outcome.top.value,
            growth_rate: outcome.top.value.exp_m1(),
            peak_frequency_hz: outcome.top.omega / std::f64::consts::TAU,
            peak_model: outcome.peak_model,
            lp_log_growth: outcome.lp_log_growth,
            iterations: outcome.iterations,
            verified_grid_points: outcome.grid_points,
            lp_rows: outcome.lp_rows,
            atoms: outcome.atoms.len(),
            models: self.models,
            band_hz: self.band_hz,
            relative_step,
        }
    }
}

impl PolicyPass for ModalPolicyPass {
    type Gain = PassTransfer;
    fn gains(&self) -> &[PassTransfer] {
        &self.tfs
    }
    fn resolution(&self) -> Resolution {
        Resolution {
            atom_zeta: self.zeta,
            panel: 0.5 * self.zeta,
            relative_step: self.zeta / 8.0,
        }
    }
    fn band_hz(&self) -> (f64, f64) {
        self.band_hz
    }
    /// The nominal model on a coarse grid (relative step 4 zeta of the mode
    /// around each resonance zone w_i / x, 5 % elsewhere) plus each mode's
    /// resonance seen at every 8th atom.
    fn initial_frequencies(&self, atoms: &[f64]) -> Vec<f64> {
        let tau = std::f64::consts::TAU;
        let (lo, hi) = self.range;
        let mut seeds = Vec::new();
        let resonances = self.models[0].resonances();
        for &(f, _) in &resonances {
            for x in atoms.iter().step_by(8) {
                seeds.push(tau * f / x);
            }
        }
        let (wlo, whi) = (tau * self.band_hz.0, tau * self.band_hz.1);
        for &(f, zeta) in &resonances {
            let a = (0.8 * tau * f / hi).max(wlo);
            let b = (1.25 * tau * f / lo).min(whi);
            if b > a {
                seeds.extend(log_grid_with_seeds(a, b, 4.0 * zeta, &[]));
            }
        }
        log_grid_with_seeds(wlo, whi, 0.05, &seeds)
    }
    fn verification_grid(&self, k: usize, mixture: &SpeedMixture) -> Cow<'_, [f64]> {
        let step = self.resolution().relative_step;
        Cow::Owned(model_grid(&self.models[k], mixture, self.band_hz, step))
    }
}

impl BandPolicyPass for ModalPolicyPass {
    fn mean_speed(&self) -> f64 {
        self.models[0].mean_speed
    }
    fn growth(&self, dist: &SpeedDistribution) -> Result<DistributionGrowth> {
        let g = crate::growth::growth_rate(
            &self.models[0],
            dist,
            &crate::growth::GrowthOptions::default(),
        )?;
        Ok(DistributionGrowth {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_frequency_hz: g.peak_frequency_hz,
        })
    }
    fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
        crate::growth::limit::linear_limit_over(&self.models[0], range, omega)
    }
    fn model_report(&self) -> Option<ModelReport> {
        let (fmin_hz, fmax_hz) = self.band_hz;
        let band = crate::growth::receptance::Band { fmin_hz, fmax_hz };
        crate::growth::fitted::FittedModelReport::of(&self.models[0], &band)
            .map(ModelReport::Fitted)
    }
}

/// A conventional distribution within the same limits, for comparison with
/// the optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// `uniform`, `triangular`, `truncated_normal` or `normal`.
    pub name: &'static str,
    /// The distribution before the timetable's rescaling.
    pub distribution: SpeedDistribution,
    /// Factor c applied to every ratio (1, or the factor that makes
    /// E[1/x] = 1 in the timetable form).
    pub scale: f64,
    /// Its quadrature form (after scaling).
    pub mixture: SpeedMixture,
    /// Whether it meets every limit (the normal's unbounded support does not).
    pub feasible: bool,
}

impl Candidate {
    /// The distribution as driven, after the timetable's rescaling by
    /// [`Candidate::scale`] (a normal becomes a normal truncated at
    /// [`crate::growth::NORMAL_TAIL_SIGMAS`], which leaves out 2e-17).
    pub fn as_driven(&self) -> SpeedDistribution {
        let c = self.scale;
        match &self.distribution {
            SpeedDistribution::Uniform { lower, upper } => SpeedDistribution::Uniform {
                lower: c * lower,
                upper: c * upper,
            },
            SpeedDistribution::Triangular { lower, mode, upper } => SpeedDistribution::Triangular {
                lower: c * lower,
                mode: c * mode,
                upper: c * upper,
            },
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => SpeedDistribution::TruncatedNormal {
                center: c * center,
                std: c * std,
                lower: c * lower,
                upper: c * upper,
            },
            SpeedDistribution::Normal { std } if c != 1.0 => {
                let h = crate::growth::NORMAL_TAIL_SIGMAS * std;
                SpeedDistribution::TruncatedNormal {
                    center: c,
                    std: c * std,
                    lower: c * (1.0 - h),
                    upper: c * (1.0 + h),
                }
            }
            other => other.clone(),
        }
    }
}

/// The worst growth of a speed distribution over a set of models (see
/// [`worst_growth`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstGrowth {
    /// Peak log growth per pass, max_w E[ln|A|] = ln(1 + G_r) (eq 33-34),
    /// of the worst model.
    pub log_growth: f64,
    /// Frequency of that peak, Hz at mean speed.
    pub peak_frequency_hz: f64,
    /// Index of the worst model in the slice given.
    pub worst_model: usize,
}

/// The worst G_r over `models` of a speed distribution, by the growth
/// analysis ([`crate::growth::growth_rate`], adaptive quadrature with an
/// error bound).
///
/// # Example
///
/// At constant speed the worst of the example model and its copy with
/// twice the damping is the example model itself (index 0): G_r = 2.337e-5
/// at 298.15 Hz (docs/model.md, "Results on the Table-1-like example
/// model"; twice the damping gives 1.176e-5).
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::worst_growth;
/// use corrugation::speed::SpeedDistribution;
/// let m = ModalModel::example(2e-7);
/// let damped = m.with_damping_scale(2.0).unwrap();
/// let w = worst_growth(&[m, damped], &SpeedDistribution::Constant).unwrap();
/// assert_eq!(w.worst_model, 0);
/// assert!((w.peak_frequency_hz - 298.15).abs() < 0.01);
/// assert!((w.log_growth.exp_m1() / 2.337e-5 - 1.0).abs() < 1e-3);
/// ```
pub fn worst_growth(models: &[ModalModel], dist: &SpeedDistribution) -> Result<WorstGrowth> {
    let mut best = WorstGrowth {
        log_growth: f64::NEG_INFINITY,
        peak_frequency_hz: f64::NAN,
        worst_model: 0,
    };
    for (k, m) in models.iter().enumerate() {
        let g = crate::growth::growth_rate(m, dist, &crate::growth::GrowthOptions::default())?;
        if g.log_gain_peak > best.log_growth {
            best = WorstGrowth {
                log_growth: g.log_gain_peak,
                peak_frequency_hz: g.peak_frequency_hz,
                worst_model: k,
            };
        }
    }
    Ok(best)
}

/// The conventional candidates within `limits`: a symmetric uniform, a
/// symmetric triangle, and a normal truncated at +-2 std, each on
/// [1 - h, 1 + h] with the largest h that keeps them inside the range and
/// under the spread cap (after the timetable's rescaling, if any); plus the
/// untruncated normal of the truncated one's std (infeasible: unbounded
/// support). `panel` is the quadrature panel width in speed ratio.
pub fn candidates(limits: &PolicyLimits, panel: f64) -> Result<Vec<Candidate>> {
    limits.validate()?;
    let build = |name: &'static str, h: f64| -> Result<(SpeedDistribution, f64, SpeedMixture)> {
        let d = candidate_shape(name, h);
        let (c, m) = mean_scaled_mixture(&d, limits, panel)?;
        Ok((d, c, m))
    };
    let fits = |name: &'static str, h: f64| -> Result<bool> {
        let (_, c, m) = build(name, h)?;
        let inside =
            c * (1.0 - h) >= limits.min_ratio - 1e-12 && c * (1.0 + h) <= limits.max_ratio + 1e-12;
        let spread_ok = limits
            .max_std
            .is_none_or(|s| m.rms_deviation_from_one() <= s * (1.0 + 1e-12));
        Ok(inside && spread_ok)
    };
    let h0 = (1.0 - limits.min_ratio).min(limits.max_ratio - 1.0);
    let mut out = Vec::new();
    for name in ["uniform", "triangular", "truncated_normal"] {
        let h = largest_half_width(|h| fits(name, h), h0)?;
        if h <= 0.0 {
            continue;
        }
        let (distribution, scale, mixture) = build(name, h)?;
        out.push(Candidate {
            name,
            distribution,
            scale,
            mixture,
            feasible: true,
        });
        if name == "truncated_normal" {
            let std = 0.5 * h;
            let d = SpeedDistribution::Normal { std };
            if d.validate().is_ok() {
                let (c, m) = mean_scaled_mixture(&d, limits, panel)?;
                out.push(Candidate {
                    name: "normal",
                    distribution: d,
                    scale: c,
                    mixture: m,
                    feasible: false,
                });
            }
        }
    }
    Ok(out)
}

/// The candidate shape `name` on [1 - h, 1 + h] (speed ratio): uniform,
/// symmetric triangle, or a normal of std h / 2 truncated at +-2 std.
fn candidate_shape(name: &str, h: f64) -> SpeedDistribution {
    match name {
        "uniform" => SpeedDistribution::Uniform {
            lower: 1.0 - h,
            upper: 1.0 + h,
        },
        "triangular" => SpeedDistribution::Triangular {
            lower: 1.0 - h,
            mode: 1.0,
            upper: 1.0 + h,
        },
        _ => SpeedDistribution::TruncatedNormal {
            center: 1.0,
            std: 0.5 * h,
            lower: 1.0 - h,
            upper: 1.0 + h,
        },
    }
}

/// The mixture of `d` (panel width `panel` in speed ratio) and the scale c
/// the mean constraint applies to it: c = 1 at a fixed mean speed,
/// c = E[1/x] at a fixed running time; returns (c, the mixture scaled by c).
fn mean_scaled_mixture(
    d: &SpeedDistribution,
    limits: &PolicyLimits,
    panel: f64,
) -> Result<(f64, SpeedMixture)> {
    let m = SpeedMixture::from_distribution(d, panel)?;
    let c = match limits.mean {
        MeanConstraint::MeanSpeed => 1.0,
        MeanConstraint::RunningTime => m.mean_inverse(),
    };
    Ok((c, m.scaled(c)))
}

/// The largest half-width h in [0, h0] with `fits(h)`: h0 itself if it
/// fits, else 60 bisection steps (the constraints tighten monotonically
/// with h), returning the last fitting end (0 if none).
fn largest_half_width(fits: impl Fn(f64) -> Result<bool>, h0: f64) -> Result<f64> {
    if fits(h0)? {
        return Ok(h0);
    }
    let (mut a, mut b) = (0.0, h0);
    for _ in 0..60 {
        let mid = 0.5 * (a + b);
        if mid > 0.0 && fits(mid)? {
            a = mid;
        } else {
            b = mid;
        }
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_checked() {
        let ok = PolicyLimits {
            min_ratio: 0.9,
            max_ratio: 1.1,
            max_std: None,
            mean: MeanConstraint::MeanSpeed,
        };
        assert!(ok.validate().is_ok());
        assert!(
            PolicyLimits {
                min_ratio: 1.0,
                ..ok
            }
            .validate()
            .is_err()
        );
        assert!(
            PolicyLimits {
                max_ratio: 0.99,
                ..ok
            }
            .validate()
            .is_err()
        );
        assert!(
            PolicyLimits {
                max_std: Some(0.0),
                ..ok
            }
            .validate()
            .is_err()
        );
        assert!(
            PolicyLimits {
                min_ratio: f64::NAN,
                ..ok
            }
            .validate()
            .is_err()
        );
    }
}
