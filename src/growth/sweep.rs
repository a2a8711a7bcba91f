//! G_r against the spread of pass speeds: the paper's figs 9 (matched
//! variance), 11 (matched 95 % width), 12 (damping) and 13 (grind-interval
//! factor).
//!
//! Points are computed in parallel (rayon) but each one is an independent
//! pure function of its spread, collected in order, so the result does not
//! depend on the number of threads.

use crate::numeric::par;

use super::source::{ModalPass, PassModel, Peak};
use super::{GrowthOptions, grind_interval_factor};
use crate::error::{Error, Result, require_finite};
use crate::modal::ModalModel;
use crate::speed::{Family, SpeedDistribution, Spread};

/// Which measure of spread the sweep's abscissa is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpreadMeasure {
    /// Standard deviation of the speed ratio (figs 7, 12, 13).
    Std,
    /// Variance of the speed ratio, eq (37) (fig 9).
    Variance,
    /// Width holding 95 % of passes (fig 11).
    Width95,
}

/// One sweep: plain vectors, one entry per point, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Distribution family.
    pub family: Family,
    /// What `spread` measures.
    pub measure: SpreadMeasure,
    /// The abscissa values as requested.
    pub spread: Vec<f64>,
    /// Standard deviation of each point's distribution.
    pub std: Vec<f64>,
    /// Variance of each point's distribution.
    pub variance: Vec<f64>,
    /// 95 % width of each point's distribution.
    pub width95: Vec<f64>,
    /// G_r per model pass.
    pub growth_rate: Vec<f64>,
    /// ln(1 + G_r).
    pub log_gain_peak: Vec<f64>,
    /// Upper bound on the error of each G_r.
    pub error_estimate: Vec<f64>,
    /// Peak frequency at mean speed, Hz.
    pub peak_frequency_hz: Vec<f64>,
    /// Peak wavelength, m.
    pub peak_wavelength_m: Vec<f64>,
    /// Grind-interval factor against constant speed (same model and
    /// damping); `None` where unbounded (G_r <= 0).
    pub grind_interval_factor: Vec<Option<f64>>,
    /// On a band search, per point, the end of the band where the largest
    /// value lies (`None` inside); `None` for a modal search
    /// ([`Peak::band_edge`]).
    pub band_edge: Vec<Option<Option<&'static str>>>,
    /// The constant-speed baseline.
    pub baseline: Peak,
}

/// `points` values of `measure` evenly spaced from 0 to `max_spread`
/// (both included), then [`sweep_at`].
///
/// # Example
///
/// G_r of the example model (K_b = 2e-7) at constant speed and under a
/// normal spread of 5 % std: 2.337e-5 and 1.495e-6 at 317.8 Hz, a
/// grind-interval factor of 15.6 (docs/model.md, "Results on the
/// Table-1-like example model").
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::{GrowthOptions, SpreadMeasure, sweep};
/// use corrugation::speed::Family;
///
/// let model = ModalModel::example(2e-7);
/// let opts = GrowthOptions::default();
/// let s = sweep(&model, Family::Normal, SpreadMeasure::Std, 0.05, 2, &opts)?;
/// assert_eq!(s.spread, vec![0.0, 0.05]);
/// assert!((s.growth_rate[0] / 2.337e-5 - 1.0).abs() < 5e-4);
/// assert!((s.growth_rate[1] / 1.495e-6 - 1.0).abs() < 5e-4);
/// assert!((s.peak_frequency_hz[1] - 317.8).abs() < 0.05);
/// assert!((s.grind_interval_factor[1].unwrap() - 15.6).abs() < 0.05);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn sweep(
    model: &ModalModel,
    family: Family,
    measure: SpreadMeasure,
    max_spread: f64,
    points: usize,
    opts: &GrowthOptions,
) -> Result<Sweep> {
    sweep_at(
        model,
        family,
        measure,
        &spread_values(max_spread, points)?,
        opts,
    )
}

/// `points` spread values from 0 to `max_spread` in equal steps, refused
/// for a negative or non-finite end or no point.
pub fn spread_values(max_spread: f64, points: usize) -> Result<Vec<f64>> {
    require_finite("max_spread", max_spread)?;
    if max_spread < 0.0 {
        return Err(Error::invalid("max_spread", max_spread, "must be >= 0"));
    }
    if points == 0 {
        return Err(Error::invalid("points", 0, "at least one point is needed"));
    }
    Ok(crate::pass::transfer::linear_grid(0.0, max_spread, points))
}

/// G_r at each spread value of `measure` for a symmetric distribution of
/// `family` about 1 (a zero spread is constant speed).
///
/// # Example
///
/// A uniform spread of variance 4e-4 (std 2 %): G_r = 4.948e-6 at
/// 308.2 Hz for the example model (docs/model.md, "Results on the
/// Table-1-like example model").
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::{GrowthOptions, SpreadMeasure, sweep_at};
/// use corrugation::speed::Family;
///
/// let model = ModalModel::example(2e-7);
/// let opts = GrowthOptions::default();
/// let s = sweep_at(&model, Family::Uniform, SpreadMeasure::Variance, &[4e-4], &opts)?;
/// assert!((s.std[0] - 0.02).abs() < 1e-15);
/// assert!((s.growth_rate[0] / 4.948e-6 - 1.0).abs() < 5e-4);
/// assert!((s.peak_frequency_hz[0] - 308.2).abs() < 0.05);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn sweep_at(
    model: &ModalModel,
    family: Family,
    measure: SpreadMeasure,
    values: &[f64],
    opts: &GrowthOptions,
) -> Result<Sweep> {
    model.validate()?;
    sweep_on(
        &ModalPass::with_options(model, opts),
        family,
        measure,
        values,
    )
}

/// The distributions of a sweep: a symmetric `family` about 1 at each
/// spread value of `measure` (a zero spread is constant speed).
pub fn sweep_distributions(
    family: Family,
    measure: SpreadMeasure,
    values: &[f64],
) -> Result<Vec<SpeedDistribution>> {
    values
        .iter()
        .map(|&v| {
            let spread = match measure {
                SpreadMeasure::Std => Spread::Std(v),
                SpreadMeasure::Variance => {
                    require_finite("variance", v)?;
                    if v < 0.0 {
                        return Err(Error::invalid("variance", v, "must be >= 0"));
                    }
                    Spread::Std(v.sqrt())
                }
                SpreadMeasure::Width95 => Spread::Width95(v),
            };
            SpeedDistribution::symmetric(family, spread)
        })
        .collect()
}

/// [`sweep_at`] on any dynamics of a pass ([`PassModel`]): the one sweep
/// of every source. Each distribution is checked before any work; the
/// points are computed in parallel, in order.
pub fn sweep_on(
    pass: &dyn PassModel,
    family: Family,
    measure: SpreadMeasure,
    values: &[f64],
) -> Result<Sweep> {
    let dists = sweep_distributions(family, measure, values)?;
    for d in &dists {
        pass.check(d)?;
    }
    let baseline = pass.constant_peak()?;
    let results: Vec<Peak> = par::try_map(dists.len(), &|i| {
        if matches!(dists[i], SpeedDistribution::Constant) {
            Ok(baseline.clone())
        } else {
            pass.peak(&dists[i])
        }
    })?;
    let exact = |m: SpreadMeasure, computed: Vec<f64>| {
        if m == measure {
            values.to_vec()
        } else {
            computed
        }
    };
    let moment = |f: fn(&SpeedDistribution) -> f64| dists.iter().map(f).collect::<Vec<f64>>();
    let col = |f: fn(&Peak) -> f64| results.iter().map(f).collect::<Vec<f64>>();
    Ok(Sweep {
        family,
        measure,
        spread: values.to_vec(),
        // The requested abscissa exactly; the other measures as computed.
        std: exact(SpreadMeasure::Std, moment(SpeedDistribution::std)),
        variance: exact(SpreadMeasure::Variance, moment(SpeedDistribution::variance)),
        width95: exact(SpreadMeasure::Width95, moment(SpeedDistribution::width95)),
        growth_rate: col(|r| r.growth_rate),
        log_gain_peak: col(|r| r.log_gain_peak),
        error_estimate: col(|r| r.error_estimate),
        peak_frequency_hz: col(|r| r.peak_frequency_hz),
        peak_wavelength_m: col(|r| r.peak_wavelength_m),
        grind_interval_factor: results
            .iter()
            .map(|r| grind_interval_factor(baseline.log_gain_peak, r.log_gain_peak).factor)
            .collect(),
        band_edge: results.iter().map(|r| r.band_edge).collect(),
        baseline,
    })
}

/// The damping study of fig 12-13: one [`sweep`] per damping scale factor
/// (every mode's damping ratio multiplied by it), each against its own
/// constant-speed baseline.
///
/// # Example
///
/// Five times the damping: G_r(0) = 4.792e-6 for the example model, and a
/// normal spread of 5 % std makes the grind interval 3.63 times longer
/// (the paper: about 3; docs/model.md, "Results on the Table-1-like
/// example model").
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::{GrowthOptions, SpreadMeasure, damping_study};
/// use corrugation::speed::Family;
///
/// let model = ModalModel::example(2e-7);
/// let opts = GrowthOptions::default();
/// let study = damping_study(&model, Family::Normal, SpreadMeasure::Std, &[5.0], 0.05, 2, &opts)?;
/// assert!((study[0].baseline.growth_rate / 4.792e-6 - 1.0).abs() < 5e-4);
/// assert!((study[0].grind_interval_factor[1].unwrap() - 3.63).abs() < 0.005);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn damping_study(
    model: &ModalModel,
    family: Family,
    measure: SpreadMeasure,
    damping_scales: &[f64],
    max_spread: f64,
    points: usize,
    opts: &GrowthOptions,
) -> Result<Vec<Sweep>> {
    damping_scales
        .iter()
        .map(|&k| {
            let m = model.with_damping_scale(k)?;
            sweep(&m, family, measure, max_spread, points, opts)
        })
        .collect()
}
