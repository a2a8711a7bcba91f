//! The size of a site assessment, known before it runs (see
//! [`crate::optimize::estimate_work`] for the optimal policy, which is
//! most of it): the growth under the kept speeds, the policy, and with a
//! profile the growth of each spectral line and the search for the time to
//! the limit.

use crate::error::Result;
use crate::optimize::{self, WorkEstimate};

use super::assess::{policy_settings, screened_speeds};
use super::inputs::SiteInputs;

/// Evaluations of the time-to-limit search per sample of a line's bin or
/// per FFT point: about 700 metric evaluations (the geometric scan of
/// passes and the bisection, under both speeds).
const CROSSING_EVALUATIONS: f64 = 700.0;

/// The size of a site assessment (see [`estimate_work`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteWorkEstimate {
    /// The optimal policy and its comparisons.
    pub policy: WorkEstimate,
    /// Distinct kept speeds (the nodes of the observed distribution).
    pub observed_nodes: usize,
    /// Samples of ln g over the bins of the profile's lines (0 without a
    /// profile).
    pub line_samples: usize,
    /// Evaluations of ln|A(i w; x)| and equivalent work in all, about.
    pub log_gain_evaluations: f64,
    /// Simplex work of the policy's LP.
    pub simplex_work: f64,
    /// Memory, bytes, about.
    pub bytes: f64,
}

/// Samples of ln g over the bins of lines 1 ..= N/2 of an N-sample profile
/// at a relative step zeta / 8 (at least 3 per line, as
/// [`super::LineGrowth::new`] takes them).
fn line_samples(samples: usize, zeta: f64) -> f64 {
    let step = zeta / 8.0;
    (1..=samples / 2)
        .map(|k| ((1.0 / k as f64) / step).ceil().max(3.0))
        .sum()
}

/// Estimates the work of [`super::assess`] on `inputs` without doing it;
/// the errors of the inputs (their checks, the speeds, the policy limits)
/// as the assessment gives them; refused on a track (no modes to size the
/// grids by).
///
/// # Example
///
/// Five speeds 78 to 82 km/h, no profile: a run of well under 1e9
/// evaluations, most of it the optimal policy.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::site::{SiteInputs, estimate_work};
/// let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0].iter().map(|v| v / 3.6).collect();
/// let e = estimate_work(&SiteInputs::new(ModalModel::example(2e-7), speeds, 1200.0)).unwrap();
/// assert_eq!((e.observed_nodes, e.line_samples), (5, 0));
/// assert!(e.log_gain_evaluations < 1e9);
/// assert!(e.policy.log_gain_evaluations > 0.5 * e.log_gain_evaluations);
/// ```
pub fn estimate_work(inputs: &SiteInputs) -> Result<SiteWorkEstimate> {
    inputs.validate()?;
    let screened = screened_speeds(inputs)?;
    let mean = screened.kept.iter().sum::<f64>() / screened.kept.len() as f64;
    let super::SiteDynamics::Modal(m) = &inputs.model else {
        return Err(crate::Error::Refused {
            message: "the work estimate is a modal model's (its modes set the grids); a track's assessment is not estimated".to_string(),
        });
    };
    let mut model = m.clone();
    model.mean_speed = mean;
    model.validate()?;
    let (limits, settings) = policy_settings(&inputs.policy, &screened, mean)?;
    let policy = optimize::estimate_work(&model, &limits, &settings)?;
    let mut distinct = screened.kept.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let nodes = distinct.len() as f64;
    let (xlo, xhi) = (distinct[0] / mean, distinct[distinct.len() - 1] / mean);
    let zeta = model.min_damping_ratio();
    let band = optimize::default_band(std::slice::from_ref(&model), xlo, xhi);
    // The growth analysis of the observed distribution: about twice a
    // verification of it.
    let observed = 2.0 * nodes * optimize::grid_points(&model, (xlo, xhi), band, zeta / 8.0);
    let (samples, lines) = match &inputs.profile {
        Some(pr) => {
            let n = pr.heights.len();
            (n as f64, line_samples(n, zeta))
        }
        None => (0.0, 0.0),
    };
    let fft = 5.0 * samples * samples.max(2.0).log2();
    let forecast = lines * (nodes + 50.0) + CROSSING_EVALUATIONS * (lines + fft);
    Ok(SiteWorkEstimate {
        policy,
        observed_nodes: distinct.len(),
        line_samples: lines as usize,
        log_gain_evaluations: policy.log_gain_evaluations + observed + forecast,
        simplex_work: policy.simplex_work,
        bytes: policy.bytes + 16.0 * (lines + 4.0 * samples) + 16.0 * nodes,
    })
}
