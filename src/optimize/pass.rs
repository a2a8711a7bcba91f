//! The one seam between the speed-policy optimisation and the dynamics of a
//! pass: the minimax LP and its cutting-plane loop (module documentation of
//! [`super`]) are written once, against [`PolicyPass`], and each kind of
//! dynamics is one implementation of it:
//!
//! * [`super::ModalPolicyPass`]: a modal or fitted model and its robust
//!   variants (damping and mode-frequency levels), the grids seeded by its
//!   resonances (relative step zeta_min / 8);
//! * [`super::track::TrackPolicyPass`]: a track's pass transfer on
//!   receptances, tabulated once over every wheel frequency the policy
//!   needs, on a uniform grid in ln w at the receptance's step.
//!
//! A new kind of dynamics (a train of wheels coupled through the rail) gets
//! the optimisation by implementing [`PolicyPass`]: what it must give is an
//! object of ln|A(i w; x)| ([`LogGain`]) for each variant the policy must
//! hold on, the resolution of its features, the search band and the
//! frequencies that seed the LP's rows and verify its policies. The band
//! document of the optimum ([`super::track::policy_on_band`]) then needs
//! only the adaptive growth analysis, the linear limit and the `model` of
//! the document ([`BandPolicyPass`]).

use std::borrow::Cow;

use super::lp::WarmLp;
use super::mixture::{refined_maxima, refined_maxima_of, scanned_maxima};
use super::{
    Columns, LocalMax, MeanConstraint, OptimizeSettings, PolicyLimits, SpeedMixture, atom_count,
    check_settings, row_scale, solve_lp,
};
use crate::error::{Error, Result};
use crate::growth::limit::LinearLimit;
use crate::growth::receptance::LogGain;
use crate::growth::source::ModelReport;
use crate::speed::SpeedDistribution;

/// The scales on which ln|A(i w; x)| of a pass varies, which set the LP's
/// atoms and quadrature and the verification grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// The relative width zeta whose half sets the automatic spacing of the
    /// atoms (zeta / 2 in speed ratio, 41 to 401 atoms): the smallest
    /// damping ratio of a modal model.
    pub atom_zeta: f64,
    /// Width of a quadrature panel of the smeared columns and of the
    /// conventional candidates, per unit of the lowest speed ratio (the
    /// panel is `panel` x min_ratio, in speed ratio).
    pub panel: f64,
    /// Relative step of the verification grid (in w).
    pub relative_step: f64,
}

/// What the speed-policy optimisation needs of the dynamics of a pass,
/// prepared for one optimisation (its limits and settings): one
/// implementation per kind of dynamics (module documentation).
pub trait PolicyPass: Sync {
    /// The transfer whose ln|A(i w; x)| the LP's rows and the verification
    /// average over the speed ratios.
    type Gain: LogGain;
    /// The variants the policy must hold on: the nominal dynamics first,
    /// then (robust policies) the others; the growth figures are the worst
    /// over them.
    fn gains(&self) -> &[Self::Gain];
    /// The scales of the features of ln|A| ([`Resolution`]).
    fn resolution(&self) -> Resolution;
    /// The band the peak is sought in, Hz at mean speed.
    fn band_hz(&self) -> (f64, f64);
    /// The angular frequencies (rad/s at mean speed) of the first LP rows,
    /// on the nominal variant, for the LP's `atoms` (speed ratios).
    fn initial_frequencies(&self, atoms: &[f64]) -> Vec<f64>;
    /// The verification grid (rad/s at mean speed, ascending) of variant
    /// `k` for the speeds of `mixture`.
    fn verification_grid(&self, k: usize, mixture: &SpeedMixture) -> Cow<'_, [f64]>;
}

/// What the band document of an optimum ([`super::track::policy_on_band`])
/// needs besides the LP: the growth analysis of a distribution, the linear
/// limit, the mean speed and the `model` of the document.
pub trait BandPolicyPass: PolicyPass {
    /// The mean speed V, m/s.
    fn mean_speed(&self) -> f64;
    /// The peak of ln g under `dist` on the nominal variant by the adaptive
    /// growth analysis (eq 33-34) over [`PolicyPass::band_hz`].
    fn growth(&self, dist: &SpeedDistribution) -> Result<DistributionGrowth>;
    /// Where the linear model ends for speed ratios over `range` at angular
    /// frequency `omega` (rad/s at mean speed): docs/model.md, "The linear
    /// limit".
    fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit>;
    /// The `model` of the document: what the analysis used.
    fn model_report(&self) -> Option<ModelReport>;
}

/// The peak of ln g(w) = E[ln|A(i w; x)|] of one distribution (eq 33-34)
/// by the adaptive growth analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributionGrowth {
    /// G_r = expm1(ln g) per model pass.
    pub growth_rate: f64,
    /// ln g at the peak, Np per model pass.
    pub log_gain_peak: f64,
    /// Frequency of the peak at mean speed, Hz.
    pub peak_frequency_hz: f64,
}

/// The optimum of the cutting-plane loop ([`cutting_planes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyOutcome {
    /// Every atom of the LP (speed ratios, ascending; the ratio 1 among
    /// them).
    pub atoms: Vec<f64>,
    /// The LP's probability of each atom.
    pub probability: Vec<f64>,
    /// The speeds as driven (the atoms smeared by the speed precision).
    pub realised: SpeedMixture,
    /// The LP's bound t, ln g (a lower bound of the optimum over the
    /// atoms).
    pub lp_log_growth: f64,
    /// The verified peak of the realised policy: its angular frequency
    /// (rad/s at mean speed) and max_w E[ln|A|] (worst variant).
    pub top: LocalMax,
    /// Index into [`PolicyPass::gains`] of the variant with the peak.
    pub peak_model: usize,
    /// Frequencies evaluated by the last verification (of the last
    /// variant).
    pub grid_points: usize,
    /// LP solves.
    pub iterations: usize,
    /// Frequency rows of the final LP.
    pub lp_rows: usize,
}

impl PolicyOutcome {
    /// The atoms x_j (speed ratio) with q_j > 0 and their probabilities.
    pub fn support(&self) -> (Vec<f64>, Vec<f64>) {
        self.atoms
            .iter()
            .zip(&self.probability)
            .filter(|&(_, &p)| p > 0.0)
            .map(|(&x, &p)| (x, p))
            .unzip()
    }
}

/// What [`verify`] finds: the worst verified peak (variant and peak, none
/// where no variant has a local maximum), the grid points of the last
/// variant, and the cuts.
type Verification = (Option<(usize, LocalMax)>, usize, Vec<Vec<f64>>);

/// The policy's realised mixture verified on every variant of `pass`
/// against the LP's bound `t`, each local maximum within 2 % of it refined;
/// the cuts are rows of `cols` at up to 40 local maxima per variant above
/// `threshold`. The grid is ranked by the transfer's bounded scan where it
/// has one ([`LogGain::mixture_scan`], [`scanned_maxima`]: the maxima of
/// the exact scan, bit for bit), else by its fast scan ([`fast_values`]),
/// else by the exact E[ln|A|] at every point.
fn verify<P: PolicyPass + ?Sized>(
    pass: &P,
    cols: &Columns,
    realised: &SpeedMixture,
    t: f64,
    threshold: f64,
) -> Result<Verification> {
    let mut worst: Option<(usize, LocalMax)> = None;
    let mut points = 0;
    let mut cuts = Vec::new();
    for (k, tf) in pass.gains().iter().enumerate() {
        let grid = pass.verification_grid(k, realised);
        let f = |w: f64| realised.expected_log_gain(tf, w);
        // Refine down to 2 % below t: at a relative step of an eighth of a
        // feature's width a sampled peak falls short of its top by ~0.4 %.
        let above = t - 0.02 * t.abs();
        // The fast scan is formed only where there is no bounded scan.
        let (maxima, n) = match tf.mixture_scan(&realised.ratios, &realised.weights, &grid) {
            Some(scan) => scanned_maxima(&scan, &f, &grid, above, 1),
            None => match fast_values(tf, realised, &grid, pass.resolution()) {
                Some(values) => refined_maxima_of(values?, &f, &grid, above, 1),
                None => refined_maxima(&f, &grid, above, 1),
            },
        };
        points = n;
        if let Some(top) = maxima.first()
            && worst.is_none_or(|(_, w)| top.value > w.value)
        {
            worst = Some((k, *top));
        }
        for m in maxima.iter().filter(|m| m.value > threshold).take(40) {
            cuts.push(cols.row(tf, m.omega)?);
        }
    }
    Ok((worst, points, cuts))
}

/// A transfer's fast scan of the realised mixture on the verification
/// grid (rad/s), where it has one ([`LogGain::fast_scan`]): the values
/// that rank the local maxima (each refined maximum is then evaluated
/// exactly), their bound taken into the ranking's margin of 2 %.
fn fast_values<T: LogGain>(
    tf: &T,
    realised: &SpeedMixture,
    grid: &[f64],
    res: Resolution,
) -> Option<Result<Vec<f64>>> {
    let nodes: Vec<(f64, f64)> = realised
        .ratios
        .iter()
        .copied()
        .zip(realised.weights.iter().copied())
        .collect();
    let ln_grid: Vec<f64> = grid.iter().map(|w| w.ln()).collect();
    // The step that resolves what moves with the wheel frequency: half a
    // quadrature panel (the receptance's step on a track or a train).
    let smooth = 0.5 * res.panel;
    let fast = tf.fast_scan(&nodes, &ln_grid, smooth)?;
    Some(fast.map(|v| v.into_iter().map(|(value, _)| value).collect()))
}

/// How the cutting-plane loop solves its LP after the first solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LpPath {
    /// One solver kept across the loop on a working set of the rows, the
    /// rows its optimum violates added one by one, each by the dual
    /// simplex from the last basis; rebuilt on the rows near binding when
    /// they are under half of those it holds (`optimize::lp`).
    #[default]
    Warm,
    /// The whole LP built and solved from scratch at every solve (the
    /// reference the warm path is checked against).
    FromScratch,
}

/// The LP of the loop: its rows (unscaled) and, on the warm path, the
/// solver of the last solve, which saw the first `seen` of them.
struct LoopLp<'a> {
    path: LpPath,
    rows: Vec<Vec<f64>>,
    scale: f64,
    mean_coef: &'a [f64],
    spread: Option<(&'a [f64], f64)>,
    warm: Option<WarmLp>,
    seen: usize,
}

impl LoopLp<'_> {
    /// The optimum (t, q) of the LP on every row so far.
    fn solve(&mut self) -> Result<(f64, Vec<f64>)> {
        match self.path {
            LpPath::FromScratch => solve_lp(&self.rows, self.scale, self.mean_coef, self.spread),
            LpPath::Warm => {
                let lp = WarmLp::solve(
                    &self.rows,
                    self.seen,
                    self.warm.take(),
                    self.scale,
                    self.mean_coef,
                    self.spread,
                )?;
                self.seen = self.rows.len();
                let o = lp.optimum();
                self.warm = Some(lp);
                Ok(o)
            }
        }
    }
}

/// The best speed policy within `limits` on `pass` by cutting planes
/// (module documentation of [`super`]): the first rows at
/// [`PolicyPass::initial_frequencies`], each LP's policy verified on every
/// variant ([`PolicyPass::verification_grid`], local maxima within 2 % of
/// the bound refined), cuts at up to 40 verified maxima per variant above
/// t (1 + tolerance); done when none is left or the relative gap
/// (peak - t) / |t| is within `settings.tolerance`. `progress` is told
/// `(solve, relative gap)` after every solve. The LP is kept warm across
/// the loop ([`LpPath::Warm`]; [`cutting_planes_with`] chooses).
///
/// Errors: invalid limits or settings; `Error::Accuracy` where no
/// verification finds a maximum, or after `settings.max_iterations` solves
/// without closing the gap.
pub fn cutting_planes<P: PolicyPass + ?Sized>(
    pass: &P,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<PolicyOutcome> {
    cutting_planes_with(pass, limits, settings, LpPath::Warm, progress)
}

/// [`cutting_planes`] with the LP solved on `path`: the optimum is the
/// same LP's on either, so the policies agree to the loop's tolerance
/// (the simplex's path, and so the last bits and maybe the number of
/// solves, differ).
///
/// # Example
///
/// The example model between ratios 0.9 and 1.1 (41 atoms, the band fixed
/// to 200-400 Hz to keep the example fast) on both paths: each verified
/// peak is within the tolerance of its LP bound, and the two peaks agree
/// within the tolerance of the bound.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::{
///     LpPath, MeanConstraint, ModalPolicyPass, OptimizeSettings, PolicyLimits,
///     cutting_planes_with,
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
/// let pass = ModalPolicyPass::new(&model, &limits, &settings)?;
/// let mut run = |path| cutting_planes_with(&pass, &limits, &settings, path, &mut |_, _| {});
/// let (warm, scratch) = (run(LpPath::Warm)?, run(LpPath::FromScratch)?);
/// let tol = settings.tolerance;
/// for o in [&warm, &scratch] {
///     assert!(o.top.value - o.lp_log_growth <= tol * o.lp_log_growth.abs());
/// }
/// assert!((warm.top.value - scratch.top.value).abs() <= tol * warm.lp_log_growth.abs());
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn cutting_planes_with<P: PolicyPass + ?Sized>(
    pass: &P,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    path: LpPath,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<PolicyOutcome> {
    limits.validate()?;
    check_settings(settings)?;
    let res = pass.resolution();
    let (lo, hi) = (limits.min_ratio, limits.max_ratio);
    let atoms = atom_count(settings, res.atom_zeta, lo, hi)?;
    let cols = Columns::build(lo, hi, atoms, settings.speed_precision, res.panel * lo)?;
    let mean_coef = match limits.mean {
        MeanConstraint::MeanSpeed => cols.moments(|x| x),
        MeanConstraint::RunningTime => cols.moments(|x| 1.0 / x),
    };
    let second = cols.moments(|x| (x - 1.0) * (x - 1.0));
    let nominal = pass.gains().first().ok_or_else(|| Error::Accuracy {
        reason: "the pass gives no dynamics to optimise on".to_string(),
    })?;
    let rows: Vec<Vec<f64>> = pass
        .initial_frequencies(&cols.atoms)
        .iter()
        .map(|&w| cols.row(nominal, w))
        .collect::<Result<_>>()?;
    let mut lp = LoopLp {
        path,
        scale: row_scale(&rows)?,
        rows,
        mean_coef: &mean_coef,
        spread: limits.max_std.map(|s| (second.as_slice(), s * s)),
        warm: None,
        seen: 0,
    };
    let mut iterations = 0;
    loop {
        iterations += 1;
        let (t, q) = lp.solve()?;
        let realised = cols.realised(&q)?;
        let threshold = t + settings.tolerance * t.abs();
        let (worst, points, cuts) = verify(pass, &cols, &realised, t, threshold)?;
        let (peak_model, top) = worst.ok_or_else(|| Error::Accuracy {
            reason: "the verification found no maximum".to_string(),
        })?;
        let new_rows = cuts.len();
        lp.rows.extend(cuts);
        let gap = (top.value - t) / t.abs();
        progress(iterations, gap);
        if new_rows == 0 || gap <= settings.tolerance {
            return Ok(PolicyOutcome {
                atoms: cols.atoms,
                probability: q,
                realised,
                lp_log_growth: t,
                top,
                peak_model,
                grid_points: points,
                iterations,
                lp_rows: lp.rows.len(),
            });
        }
        if iterations >= settings.max_iterations {
            return Err(Error::Accuracy {
                reason: format!(
                    "the cutting-plane loop did not converge in {iterations} LP solves: verified peak {} vs LP bound {t} (relative gap {gap:.3e} > tolerance {})",
                    top.value, settings.tolerance
                ),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::ModalModel;
    use crate::optimize::mixture::log_grid_with_seeds;
    use crate::optimize::{ModalPolicyPass, min_damping, optimal_policy};
    use crate::pass::PassTransfer;

    /// A third kind of dynamics, as a new one (a train) would be added: the
    /// example model's ln|A| with no resonances to seed anything, verified
    /// on a plain uniform grid in ln w (relative step zeta_min / 16 over
    /// the whole band).
    struct Unseeded {
        tf: PassTransfer,
        zeta: f64,
        band_hz: (f64, f64),
        grid: Vec<f64>,
    }

    impl PolicyPass for Unseeded {
        type Gain = PassTransfer;
        fn gains(&self) -> &[PassTransfer] {
            std::slice::from_ref(&self.tf)
        }
        fn resolution(&self) -> Resolution {
            Resolution {
                atom_zeta: self.zeta,
                panel: 0.5 * self.zeta,
                relative_step: self.zeta / 16.0,
            }
        }
        fn band_hz(&self) -> (f64, f64) {
            self.band_hz
        }
        fn initial_frequencies(&self, _atoms: &[f64]) -> Vec<f64> {
            let tau = std::f64::consts::TAU;
            log_grid_with_seeds(tau * self.band_hz.0, tau * self.band_hz.1, 0.05, &[])
        }
        fn verification_grid(&self, _k: usize, _m: &SpeedMixture) -> Cow<'_, [f64]> {
            Cow::Borrowed(&self.grid)
        }
    }

    /// The loop written once gives the same optimum on two implementations
    /// of the same dynamics whose grids share nothing: the modal one (rows
    /// and verification seeded by every atom's resonance, relative step
    /// zeta / 8) and an unseeded uniform grid twice as fine. Their verified
    /// peaks agree within the loop's tolerance (1e-4) plus what a grid
    /// misses of a peak (~0.4 % at zeta / 8, before refinement), the LP
    /// bound is below each verified peak, and the policies keep E x = 1.
    #[test]
    fn two_implementations_of_one_pass_give_one_optimum() {
        let model = ModalModel::example(2e-7);
        let limits = PolicyLimits {
            min_ratio: 0.9,
            max_ratio: 1.1,
            max_std: None,
            mean: MeanConstraint::MeanSpeed,
        };
        let settings = OptimizeSettings {
            atoms: Some(41),
            band_hz: Some((200.0, 400.0)),
            ..OptimizeSettings::default()
        };
        let modal = optimal_policy(&model, &limits, &settings).unwrap();
        let zeta = min_damping(std::slice::from_ref(&model));
        let tau = std::f64::consts::TAU;
        let band_hz = (200.0, 400.0);
        let pass = Unseeded {
            tf: PassTransfer::new(&model),
            zeta,
            band_hz,
            grid: log_grid_with_seeds(tau * band_hz.0, tau * band_hz.1, zeta / 16.0, &[]),
        };
        let o = cutting_planes(&pass, &limits, &settings, &mut |_, _| {}).unwrap();
        let rel = (o.top.value / modal.log_growth - 1.0).abs();
        assert!(rel < 5e-3, "{} vs {}", o.top.value, modal.log_growth);
        assert!(o.lp_log_growth <= o.top.value * (1.0 + 1e-12));
        assert!(modal.lp_log_growth <= modal.log_growth * (1.0 + 1e-12));
        let mean: f64 = o.atoms.iter().zip(&o.probability).map(|(x, q)| x * q).sum();
        assert!((mean - 1.0).abs() < 1e-9, "{mean}");
        // The seeded modal pass, through the same trait, is the policy of
        // optimal_policy bit for bit.
        let again = ModalPolicyPass::new(&model, &limits, &settings).unwrap();
        let o = cutting_planes(&again, &limits, &settings, &mut |_, _| {}).unwrap();
        assert_eq!(o.top.value, modal.log_growth);
        assert_eq!(o.support().0, modal.speed_ratio);
    }

    /// A pass with no dynamics is refused, not optimised on nothing.
    #[test]
    fn a_pass_without_variants_is_refused() {
        struct Empty;
        impl PolicyPass for Empty {
            type Gain = PassTransfer;
            fn gains(&self) -> &[PassTransfer] {
                &[]
            }
            fn resolution(&self) -> Resolution {
                Resolution {
                    atom_zeta: 0.01,
                    panel: 0.005,
                    relative_step: 0.001,
                }
            }
            fn band_hz(&self) -> (f64, f64) {
                (200.0, 400.0)
            }
            fn initial_frequencies(&self, _atoms: &[f64]) -> Vec<f64> {
                vec![1500.0]
            }
            fn verification_grid(&self, _k: usize, _m: &SpeedMixture) -> Cow<'_, [f64]> {
                Cow::Owned(vec![1500.0])
            }
        }
        let limits = PolicyLimits {
            min_ratio: 0.9,
            max_ratio: 1.1,
            max_std: None,
            mean: MeanConstraint::MeanSpeed,
        };
        let e = cutting_planes(
            &Empty,
            &limits,
            &OptimizeSettings::default(),
            &mut |_, _| {},
        );
        assert!(matches!(e, Err(Error::Accuracy { .. })));
    }
}
