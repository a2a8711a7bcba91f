//! Where the linear model ends: the corrugation amplitude at which the
//! linearised contact force touches zero (docs/model.md, "The linear
//! limit").
//!
//! A sinusoidal profile z = Z sin(w t) of angular frequency w at mean speed,
//! passed at speed ratio a, varies the contact force in steady state by
//!
//! ```text
//! dP = k_c (1 - D(i w; a)) Z e^{i w t},   D(s; a) = sum_i K_ci / D_i(s; a)
//! ```
//!
//! (the bracket of eq (4) in the frequency domain; D the dynamic term,
//! A = 1 + K_b (1 - D), eq 8). The force of the linear model is
//! P0 + dP; it reaches zero, and the wheel would leave the rail, once
//! k_c |1 - D| Z >= P0. Over the pass speeds of a distribution's central
//! 99 % (quantiles 0.005 and 0.995; the mean speed at constant speed) the
//! smallest such amplitude is
//!
//! ```text
//! Z_lim = min over a of P0 / (k_c |H(w) (1 - D(i a w; 1))|)
//! ```
//!
//! with H(w / V) the contact filter of the model (H = 1 without one; the
//! same at every a, since it depends on the wavenumber only) and D the
//! modes' sum or, for a fitted model, the sum of its sections (on a track,
//! [`linear_limit_on_track`], 1 - D = 1 / (1 + k_c G)). Beyond Z_lim the
//! linear model's forecast is no longer a prediction.

use serde::Serialize;

use crate::error::{Error, Result, require_positive};
use crate::modal::ModalModel;
use crate::numeric::maximize::maximize;
use crate::pass::{PassTransfer, ReceptanceTransfer};
use crate::speed::SpeedDistribution;

/// The probability left out below and above the speeds the linear limit
/// considers: the central 99 % of passes.
pub const LINEAR_LIMIT_TAIL: f64 = 0.005;

/// Grid step of the search over ln a, in units of the smallest damping
/// ratio: |1 - D| has resonance peaks of relative half-width zeta_i in a,
/// so a step of zeta_min / 4 puts at least 8 points across each.
const STEP_PER_ZETA: f64 = 0.25;

/// The largest grid step of the search in ln a, whatever the damping (a
/// model without resonances still gets a grid: 1/50, the fitted search's
/// [`super::fitted::MAX_STEP`]).
const MAX_STEP: f64 = 0.02;

/// The most grid points of the search (a range of ln a wider than
/// 2e5 zeta_min / 4 gets a coarser grid; the refinement then starts from the
/// best of these).
const MAX_POINTS: usize = 200_000;

/// The linear limit of one model at one frequency under one distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearLimit {
    /// Z_lim = P0 / (k_c max_a |1 - D|), m: the amplitude of a sinusoidal
    /// corrugation at which the linearised contact force first touches
    /// zero. `None` where the model has no wheel load (see `reason`).
    pub amplitude_m: Option<f64>,
    /// Why `amplitude_m` is `None`.
    pub reason: Option<String>,
    /// max_a |H (1 - D(i a w; 1))|: the dynamic contact compression per
    /// unit corrugation amplitude (dimensionless), the force fluctuation
    /// per unit amplitude divided by k_c (H the contact filter, 1 without).
    pub compression_gain: f64,
    /// The speed ratio a at which the maximum is reached.
    pub speed_ratio: f64,
    /// The speed ratios searched: the 0.005 and 0.995 quantiles.
    pub speed_range: (f64, f64),
    /// The angular frequency w at mean speed, rad/s.
    pub angular_frequency: f64,
}

/// The reason the linear limit is absent from a model without `wheel_load`.
pub const NO_WHEEL_LOAD: &str = "the model has no wheel_load (the static load P0, N): add \
     `wheel_load = ...` to the model TOML, or derive the model from physical parameters";

/// |1 - D(i a w; 1)| at angular frequency `omega` (rad/s) and speed ratio
/// `a`: the contact compression per unit corrugation amplitude.
pub fn compression_gain(tf: &PassTransfer, omega: f64, speed_ratio: f64) -> f64 {
    (1.0 - tf.modal_sum_at(omega, speed_ratio)).norm()
}

/// The linear limit Z_lim = min_a P0 / (k_c |1 - D(i a w; 1)|) at angular
/// frequency `omega` (rad/s at mean speed; normally the growth peak's) over
/// the speed ratios a of the central 99 % of `dist` (module docs).
///
/// The maximum of |1 - D| over ln a is found on a grid of step
/// zeta_min / 4 (at most 0.02) plus the ends and each resonance a = w_i / w
/// inside the range (the modes', or a fitted model's sections':
/// [`ModalModel::resonances`]), and the best three local maxima are refined
/// by Brent's method to 1e-12 in ln a; the contact filter's H multiplies
/// it. A fitted model is evaluated inside its `fit_band_hz` only (refused
/// where some a w falls outside). A model without `wheel_load` gets
/// `amplitude_m = None` with the reason.
///
/// # Example
///
/// The preset Table 1 model at constant speed, at its growth peak
/// (298.196 Hz, a damping ratio above the contact resonance): the dynamic
/// compression is 164.8 times the amplitude and the contact force touches
/// zero at a corrugation amplitude of 0.319 um; a speed spread that holds
/// the resonance itself brings it down to 0.227 um (docs/model.md, "The
/// linear limit").
///
/// ```
/// use corrugation::growth::linear_limit_amplitude;
/// use corrugation::speed::SpeedDistribution;
///
/// let model = corrugation::physical::table1_model();
/// let omega = std::f64::consts::TAU * 298.196;
/// let lim = linear_limit_amplitude(&model, &SpeedDistribution::Constant, omega)?;
/// assert_eq!(lim.speed_ratio, 1.0);
/// assert!((lim.compression_gain - 164.8).abs() < 0.1, "{}", lim.compression_gain);
/// let z = lim.amplitude_m.unwrap();
/// assert!((z / 0.319e-6 - 1.0).abs() < 2e-3, "{z}");
/// let spread = SpeedDistribution::Normal { std: 0.02 };
/// let z = linear_limit_amplitude(&model, &spread, omega)?.amplitude_m.unwrap();
/// assert!((z / 0.227e-6 - 1.0).abs() < 3e-3, "{z}");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn linear_limit_amplitude(
    model: &ModalModel,
    dist: &SpeedDistribution,
    omega: f64,
) -> Result<LinearLimit> {
    let (lo, hi) = speed_range(dist)?;
    linear_limit_over(model, (lo, hi), omega)
}

/// [`linear_limit_amplitude`] over the speed ratios [lo, hi] given
/// directly (for a distribution that is not a [`SpeedDistribution`], such
/// as a speed policy's atoms: see [`central_range`]).
pub fn linear_limit_over(
    model: &ModalModel,
    (lo, hi): (f64, f64),
    omega: f64,
) -> Result<LinearLimit> {
    model.validate()?;
    require_positive("omega", omega)?;
    require_positive("lower speed ratio", lo)?;
    require_positive("upper speed ratio", hi)?;
    if hi < lo {
        return Err(Error::invalid(
            "speed ratio range",
            format!("[{lo}, {hi}]"),
            "the upper end must not be below the lower",
        ));
    }
    let tf = PassTransfer::new(model);
    // A fitted model holds on its band only: every a w must stay inside.
    let f = omega / std::f64::consts::TAU;
    tf.check_band([f, f], [lo, hi])?;
    let (speed_ratio, gain) = max_compression_gain(&tf, model, omega, lo, hi);
    // The contact filter's gain H(w / V), the same at every speed ratio (1
    // without a filter): the profile the contact sees is H Z.
    let gain = gain * model.filter().gain(omega / model.mean_speed).abs();
    if !(gain.is_finite() && gain > 0.0) {
        return Err(Error::Accuracy {
            reason: format!(
                "the contact compression per unit amplitude |1 - D| = {gain} at {omega} rad/s is \
                 not a finite positive number"
            ),
        });
    }
    let (amplitude_m, reason) = match model.wheel_load {
        Some(p0) => (Some(p0 / (model.contact_stiffness * gain)), None),
        None => (None, Some(NO_WHEEL_LOAD.to_string())),
    };
    Ok(LinearLimit {
        amplitude_m,
        reason,
        compression_gain: gain,
        speed_ratio,
        speed_range: (lo, hi),
        angular_frequency: omega,
    })
}

/// The speed ratios of the central 99 % of `dist`: its 0.005 and 0.995
/// quantiles (1 and 1 at constant speed).
pub fn speed_range(dist: &SpeedDistribution) -> Result<(f64, f64)> {
    dist.validate()?;
    let lo = dist.quantile(LINEAR_LIMIT_TAIL);
    let hi = dist.quantile(1.0 - LINEAR_LIMIT_TAIL);
    if !(lo.is_finite() && lo > 0.0 && hi >= lo && hi.is_finite()) {
        return Err(Error::invalid(
            "speed distribution",
            format!("[{lo}, {hi}]"),
            "its central 99 % must be finite speed ratios > 0",
        ));
    }
    Ok((lo, hi))
}

/// The central 99 % of a discrete distribution of speed ratios `ratios`
/// (ascending) with probabilities `weights` (summing to 1): the smallest
/// ratios whose cumulative probability reaches 0.005 and 0.995.
///
/// # Example
///
/// ```
/// use corrugation::growth::limit::central_range;
/// let (lo, hi) = central_range(&[0.9, 1.0, 1.1, 1.2], &[0.004, 0.5, 0.492, 0.004]);
/// assert_eq!((lo, hi), (1.0, 1.1));
/// ```
pub fn central_range(ratios: &[f64], weights: &[f64]) -> (f64, f64) {
    let at = |p: f64| {
        let mut cum = 0.0;
        for (&x, &w) in ratios.iter().zip(weights) {
            cum += w;
            if cum >= p {
                return x;
            }
        }
        ratios[ratios.len() - 1]
    };
    (at(LINEAR_LIMIT_TAIL), at(1.0 - LINEAR_LIMIT_TAIL))
}

/// The output keys of a linear limit (`growth`, `optimize` and their
/// library reports; docs/formats.md): `linear_limit_amplitude_m` is null
/// with `linear_limit_reason` where the model has no wheel load or the
/// limit could not be computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearLimitKeys {
    /// P0 / (k_c max_a |1 - D|), m.
    pub linear_limit_amplitude_m: Option<f64>,
    /// Why the amplitude is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_reason: Option<String>,
    /// The speed ratio a of the maximum of |1 - D|.
    pub linear_limit_speed_ratio: Option<f64>,
    /// max_a |1 - D(i a w; 1)|: the dynamic contact compression per unit
    /// corrugation amplitude.
    pub linear_limit_compression_gain: Option<f64>,
}

impl LinearLimitKeys {
    /// The keys of a computed limit, or of an error (all null, the error as
    /// the reason).
    pub fn of(limit: Result<LinearLimit>) -> Self {
        match limit {
            Ok(l) => LinearLimitKeys {
                linear_limit_amplitude_m: l.amplitude_m,
                linear_limit_reason: l.reason,
                linear_limit_speed_ratio: Some(l.speed_ratio),
                linear_limit_compression_gain: Some(l.compression_gain),
            },
            Err(e) => LinearLimitKeys {
                linear_limit_amplitude_m: None,
                linear_limit_reason: Some(format!("the linear limit is not computed: {e}")),
                linear_limit_speed_ratio: None,
                linear_limit_compression_gain: None,
            },
        }
    }
}

/// The maximum of |1 - D(i a w; 1)| over a in [lo, hi]: (a, value).
///
/// The seeds and the grid come from the model's resonances
/// ([`ModalModel::resonances`]): the modes in the mode form, the `Second`
/// sections inside `fit_band_hz` in the fitted form (whose `modes` are
/// empty: a search seeded by the modes alone would see no resonance and
/// sample only one end of the range). Each resonance w_i puts a seed at
/// ln a = ln(w_i / w), and the grid step is zeta_min / 4 over them (at most
/// [`MAX_STEP`]).
fn max_compression_gain(
    tf: &PassTransfer,
    model: &ModalModel,
    omega: f64,
    lo: f64,
    hi: f64,
) -> (f64, f64) {
    let resonances = model.resonances();
    let seeds: Vec<f64> = resonances
        .iter()
        .map(|&(f, _)| (std::f64::consts::TAU * f / omega).ln())
        .collect();
    let zeta_min = resonances
        .iter()
        .map(|&(_, z)| z.clamp(1e-9, 1.0))
        .fold(1.0, f64::min);
    max_over_ratios(
        |a| compression_gain(tf, omega, a),
        (lo, hi),
        STEP_PER_ZETA * zeta_min,
        &seeds,
    )
}

/// The maximum of `gain(a)` over a in [lo, hi]: a grid in ln a of step
/// `step` (coarsened to at most [`MAX_POINTS`]) plus the `seeds` (values of
/// ln a) inside the range, the best three local maxima refined by Brent's
/// method to 1e-12 in ln a. Returns (a, value).
pub(crate) fn max_over_ratios(
    gain: impl Fn(f64) -> f64,
    (lo, hi): (f64, f64),
    step: f64,
    seeds: &[f64],
) -> (f64, f64) {
    let f = |u: f64| gain(u.exp());
    let (ulo, uhi) = (lo.ln(), hi.ln());
    if uhi <= ulo {
        return (lo, gain(lo));
    }
    let step = step.min(MAX_STEP).max((uhi - ulo) / MAX_POINTS as f64);
    let n = (((uhi - ulo) / step).ceil() as usize).max(1);
    let mut points: Vec<f64> = (0..=n)
        .map(|k| (ulo + (uhi - ulo) * k as f64 / n as f64).min(uhi))
        .collect();
    points.extend(seeds.iter().copied().filter(|&u| u > ulo && u < uhi));
    points.sort_by(f64::total_cmp);
    let values: Vec<f64> = points.iter().map(|&u| f(u)).collect();
    let mut best = (points[0], values[0]);
    for (k, &v) in values.iter().enumerate() {
        if v > best.1 {
            best = (points[k], v);
        }
    }
    // The local maxima of the grid, best first; refine three.
    let mut peaks: Vec<usize> = (0..points.len())
        .filter(|&k| {
            (k == 0 || values[k] >= values[k - 1])
                && (k + 1 == points.len() || values[k] >= values[k + 1])
        })
        .collect();
    peaks.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    for &k in peaks.iter().take(3) {
        let a = points[k.saturating_sub(1)];
        let b = points[(k + 1).min(points.len() - 1)];
        if b > a {
            let m = maximize(f, a, b, 1e-12);
            if m.value > best.1 {
                best = (m.x, m.value);
            }
        }
    }
    (best.0.exp().clamp(lo, hi), best.1)
}

/// |H(w / V) (1 - D(i a w))| on a track: the contact filter's gain (once:
/// the profile seen) times the contact compression per unit profile height
/// 1 - D = 1 / (1 + k_c (G_w + G_r)(i a w)) ([`ReceptanceTransfer::compression`]),
/// `omega` at mean speed (rad/s). NaN where a measured receptance has no
/// value.
///
/// # Example
/// A rigid 350 kg wheel on a rigid rail, no filter: |1 - D| =
/// w^2 / |w^2 - k_c / m_w|, 4/3 at twice the contact resonance.
/// ```
/// use corrugation::growth::limit::track_compression_gain;
/// use corrugation::pass::filter::ContactFilter;
/// use corrugation::pass::receptance::{RailReceptance, ReceptanceTransfer, WheelReceptance};
/// use corrugation::physical::Layer;
/// let stiff = RailReceptance::Lumped(vec![Layer { mass: 1e-9, stiffness: 1e30 }]);
/// let tf = ReceptanceTransfer::new(1e-7, 1.25e9, 22.0, ContactFilter::None,
///     WheelReceptance::Rigid { mass: 350.0 }, stiff).unwrap();
/// let w0 = (1.25e9f64 / 350.0).sqrt();
/// assert!((track_compression_gain(&tf, 2.0 * w0, 1.0) - 4.0 / 3.0).abs() < 1e-12);
/// assert!((track_compression_gain(&tf, w0, 2.0) - 4.0 / 3.0).abs() < 1e-12);
/// ```
pub fn track_compression_gain(tf: &ReceptanceTransfer, omega: f64, speed_ratio: f64) -> f64 {
    let h = tf.filter().gain(omega / tf.mean_speed());
    (h * tf.compression(speed_ratio * omega)).norm()
}

/// The linear limit on a track (docs/model.md, "The linear limit"):
/// Z_lim = min_a P0 / (k_c |H(k) (1 - D(i a w))|) with
/// 1 - D = 1 / (1 + k_c G) the compression of the pass transfer on
/// receptances and H the contact filter, over the speed ratios a of the
/// central 99 % of `dist` ([`speed_range`]); P0 = `wheel_load` (N), `omega`
/// the angular frequency at mean speed (rad/s, normally the growth peak's).
///
/// Without modes the maximum over ln a is sought on a grid of the
/// receptance's resolution (the step `step` in ln f of
/// [`ReceptanceTransfer::grid_step`]: a ratio a scales the wheel's
/// frequency, so a step in ln a is the same step in ln f), the best three
/// local maxima refined by Brent's method.
///
/// # Example
/// A rigid 350 kg wheel on a rigid rail (a stiff one-layer chain), no
/// filter, at constant speed: 1 - D = w^2 / (w^2 - k_c / m_w), so at twice
/// the contact resonance |1 - D| = 4/3 and Z_lim = 3 P0 / (4 k_c).
/// ```
/// use corrugation::growth::limit::linear_limit_on_track;
/// use corrugation::pass::filter::ContactFilter;
/// use corrugation::pass::receptance::{RailReceptance, ReceptanceTransfer, WheelReceptance};
/// use corrugation::physical::Layer;
/// use corrugation::speed::SpeedDistribution;
/// let (kc, m, p0) = (1.25e9, 350.0, 66e3);
/// let stiff = RailReceptance::Lumped(vec![Layer { mass: 1e-9, stiffness: 1e30 }]);
/// let tf = ReceptanceTransfer::new(1e-7, kc, 22.0, ContactFilter::None,
///     WheelReceptance::Rigid { mass: m }, stiff)?;
/// let w = 2.0 * (kc / m).sqrt();
/// let lim = linear_limit_on_track(&tf, p0, &SpeedDistribution::Constant, w, 1e-3)?;
/// assert!((lim.compression_gain / (4.0 / 3.0) - 1.0).abs() < 1e-9);
/// assert!((lim.amplitude_m.unwrap() / (0.75 * p0 / kc) - 1.0).abs() < 1e-9);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn linear_limit_on_track(
    tf: &ReceptanceTransfer,
    wheel_load: f64,
    dist: &SpeedDistribution,
    omega: f64,
    step: f64,
) -> Result<LinearLimit> {
    linear_limit_on_track_over(tf, wheel_load, speed_range(dist)?, omega, step)
}

/// [`linear_limit_on_track`] over the speed ratios [lo, hi] given directly
/// (a speed policy's central 99 %: see [`central_range`]).
///
/// # Example
/// A rigid 350 kg wheel on a rigid rail, no filter, speed ratios 1.5 to 3
/// at the contact resonance w0: |1 - D| = a^2 / (a^2 - 1) falls with a, so
/// the maximum is at a = 1.5, 1.8, and Z_lim = P0 / (1.8 k_c).
/// ```
/// use corrugation::growth::limit::linear_limit_on_track_over;
/// use corrugation::pass::filter::ContactFilter;
/// use corrugation::pass::receptance::{RailReceptance, ReceptanceTransfer, WheelReceptance};
/// use corrugation::physical::Layer;
/// let (kc, p0) = (1.25e9, 66e3);
/// let stiff = RailReceptance::Lumped(vec![Layer { mass: 1e-9, stiffness: 1e30 }]);
/// let tf = ReceptanceTransfer::new(1e-7, kc, 22.0, ContactFilter::None,
///     WheelReceptance::Rigid { mass: 350.0 }, stiff)?;
/// let w0 = (kc / 350.0).sqrt();
/// let lim = linear_limit_on_track_over(&tf, p0, (1.5, 3.0), w0, 1e-3)?;
/// assert!((lim.speed_ratio - 1.5).abs() < 1e-9);
/// assert!((lim.compression_gain / 1.8 - 1.0).abs() < 1e-9);
/// assert!((lim.amplitude_m.unwrap() * 1.8 * kc / p0 - 1.0).abs() < 1e-9);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn linear_limit_on_track_over(
    tf: &ReceptanceTransfer,
    wheel_load: f64,
    range: (f64, f64),
    omega: f64,
    step: f64,
) -> Result<LinearLimit> {
    require_positive("wheel_load", wheel_load)?;
    require_positive("omega", omega)?;
    require_positive("step", step)?;
    require_positive("lower speed ratio", range.0)?;
    if !(range.1 >= range.0 && range.1.is_finite()) {
        return Err(Error::invalid(
            "speed ratio range",
            format!("[{}, {}]", range.0, range.1),
            "the upper end must be finite and not below the lower",
        ));
    }
    let (speed_ratio, gain) =
        max_over_ratios(|a| track_compression_gain(tf, omega, a), range, step, &[]);
    if !(gain.is_finite() && gain > 0.0) {
        return Err(Error::Accuracy {
            reason: format!(
                "the contact compression per unit amplitude |H (1 - D)| = {gain} at {:.6} Hz is \
                 not a finite positive number: {}",
                omega / std::f64::consts::TAU,
                crate::growth::receptance::receptance_gap(tf)
            ),
        });
    }
    Ok(LinearLimit {
        amplitude_m: Some(wheel_load / (tf.contact_stiffness() * gain)),
        reason: None,
        compression_gain: gain,
        speed_ratio,
        speed_range: range,
        angular_frequency: omega,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::time_domain::TimeDomainPass;
    use crate::physical::table1_model;

    /// The direct computation: a sine of the limit's amplitude passed at the
    /// limit's speed in the time domain (exact first-order hold); once the
    /// start-up transient has decayed, the smallest contact force
    /// P0 + k_c [z + sum (1 - p_i) y_i] touches zero. Tolerance 1e-4 of P0:
    /// the transient left after 12 e-folds (6e-6), the grid's sampling of
    /// the minimum (1 - cos(pi / 745) = 9e-6) and the hold's (w h)^2 / 12
    /// (4e-7) are all below it.
    #[test]
    fn force_minimum_touches_zero_at_the_limit() {
        let model = table1_model();
        let p0 = model.wheel_load.unwrap();
        let omega = std::f64::consts::TAU * 298.196;
        let dist = SpeedDistribution::Uniform {
            lower: 0.99,
            upper: 1.01,
        };
        for dist in [SpeedDistribution::Constant, dist] {
            let lim = linear_limit_amplitude(&model, &dist, omega).unwrap();
            let amp = lim.amplitude_m.unwrap();
            let dx = 1e-4;
            let decay = model.min_damping_ratio() * model.modes[0].angular_frequency()
                / (lim.speed_ratio * model.mean_speed);
            let n = (14.0 / decay / dx) as usize;
            let wavenumber = omega / model.mean_speed;
            let z: Vec<f64> = (0..n)
                .map(|j| amp * (wavenumber * j as f64 * dx).sin())
                .collect();
            let pass = TimeDomainPass::new(&model, dx).unwrap();
            let y = pass.mode_responses(lim.speed_ratio, &z).unwrap();
            let weights = pass.output_weights();
            let start = (12.0 / decay / dx) as usize;
            let min_force = (start..n)
                .map(|j| {
                    let bracket = z[j] + (0..y.len()).map(|i| weights[i] * y[i][j]).sum::<f64>();
                    p0 + model.contact_stiffness * bracket
                })
                .fold(f64::INFINITY, f64::min);
            assert!(min_force.abs() < 1e-4 * p0, "{dist:?}: {}", min_force / p0);
        }
    }

    /// The search against a brute-force scan of 2e5 speed ratios over a
    /// range holding the contact resonance: the maximum agrees to 1e-6
    /// (the scan's own resolution error, (step / zeta)^2 / 8 = 3e-7), and the
    /// grid of zeta / 4 alone would miss it by more.
    #[test]
    fn search_finds_the_resonance_inside_the_range() {
        let model = table1_model();
        let omega = std::f64::consts::TAU * 290.0;
        let dist = SpeedDistribution::Uniform {
            lower: 0.97,
            upper: 1.03,
        };
        let lim = linear_limit_amplitude(&model, &dist, omega).unwrap();
        let tf = PassTransfer::new(&model);
        let (lo, hi) = lim.speed_range;
        let brute = (0..=200_000)
            .map(|k| compression_gain(&tf, omega, lo + (hi - lo) * k as f64 / 2e5))
            .fold(0.0, f64::max);
        assert!(lim.compression_gain >= brute * (1.0 - 1e-12));
        assert!(lim.compression_gain / brute - 1.0 < 1e-6);
        // At resonance |1 - D| ~ (K_c1 / w_1^2) / (2 zeta): 0.97536 / 0.0042 = 232.
        assert!(
            (lim.compression_gain / 232.2 - 1.0).abs() < 2e-3,
            "{}",
            lim.compression_gain
        );
        let resonance = model.modes[0].angular_frequency() / omega;
        assert!((lim.speed_ratio / resonance - 1.0).abs() < 1e-4);
    }

    /// On the example track (60E1, discrete, midspan, filter on) under a
    /// 5 % normal spread, at the growth peak's 281.7 Hz: the search over the
    /// receptance's grid and Brent's refinement against a brute-force scan
    /// of 2e5 speed ratios over the same central 99 % agree to 1e-6 (the
    /// scan's step 1.3e-6 in a against features of relative width
    /// eta / 2 >= 0.01 gives a sampling error ~(1.3e-4)^2 / 8 = 2e-9), and
    /// the amplitude is P0 / (k_c gain) with P0 = 66 kN.
    #[test]
    fn track_search_matches_a_brute_force_scan_of_speeds() {
        use crate::growth::receptance::Band;
        let text = include_str!("../../examples/track-60e1-physical.toml");
        let d = crate::physical::track::derive_track(text, None, None).unwrap();
        let mut tf = d.transfer;
        let dist = SpeedDistribution::Normal { std: 0.05 };
        let (flo, fhi) = Band::default().wheel_band(&dist);
        tf.tabulate(flo, fhi, tf.grid_step()).unwrap();
        for f in [281.706, 1067.0, 60.0] {
            let omega = std::f64::consts::TAU * f;
            let lim = linear_limit_on_track(&tf, 66e3, &dist, omega, tf.grid_step()).unwrap();
            let (lo, hi) = lim.speed_range;
            assert!((lo - (1.0 - 2.5758 * 0.05)).abs() < 1e-4, "{lo}");
            let brute = (0..=200_000)
                .map(|k| track_compression_gain(&tf, omega, lo + (hi - lo) * k as f64 / 2e5))
                .fold(0.0, f64::max);
            let rel = lim.compression_gain / brute - 1.0;
            assert!(
                rel.abs() < 1e-6,
                "{f} Hz: {} vs {brute}",
                lim.compression_gain
            );
            let z = lim.amplitude_m.unwrap();
            assert!((z * tf.contact_stiffness() * lim.compression_gain / 66e3 - 1.0).abs() < 1e-12);
            let at = track_compression_gain(&tf, omega, lim.speed_ratio);
            assert!((at / lim.compression_gain - 1.0).abs() < 1e-12);
        }
    }

    /// A fitted model (the section form, no modes) gets the same search
    /// as the mode form: the Table 1 model written as its own sections,
    /// with a Hertz filter, under a 2 % normal spread (the range 0.948 to
    /// 1.052 holds the contact resonance at 298.2 Hz / 290 Hz = 1.028, and
    /// the mean at 1 lies away from it). The maximum of |H (1 - D)| agrees
    /// with a brute-force scan of 2e5 speed ratios to 1e-6 (the scan's
    /// resolution, as in `search_finds_the_resonance_inside_the_range`),
    /// and with the mode form's to 1e-9 (the same D to rounding); a search
    /// that saw no resonance (the fault this guards: the fitted form has
    /// no modes, so zeta_min was infinite and only one end was sampled)
    /// would report a value far below the maximum.
    #[test]
    fn a_fitted_model_finds_the_largest_compression() {
        let mut model = table1_model();
        model.contact_filter = Some(crate::modal::FilterKind::Hertz);
        model.contact_semi_axis = Some(6.2e-3);
        let fitted = model.in_section_form([1.0, 20000.0]).unwrap();
        let omega = std::f64::consts::TAU * 290.0;
        let dist = SpeedDistribution::Normal { std: 0.02 };
        let modal = linear_limit_amplitude(&model, &dist, omega).unwrap();
        let lim = linear_limit_amplitude(&fitted, &dist, omega).unwrap();
        let h = fitted.filter().gain(omega / fitted.mean_speed);
        assert!(h < 1.0 && h > 0.9, "{h}");
        let tf = PassTransfer::new(&fitted);
        let (lo, hi) = lim.speed_range;
        let brute = (0..=200_000)
            .map(|k| h * compression_gain(&tf, omega, lo + (hi - lo) * k as f64 / 2e5))
            .fold(0.0, f64::max);
        assert!(lim.compression_gain >= brute * (1.0 - 1e-12));
        assert!(
            lim.compression_gain / brute - 1.0 < 1e-6,
            "{lim:?} vs {brute}"
        );
        assert!((lim.compression_gain / modal.compression_gain - 1.0).abs() < 1e-9);
        assert!((lim.speed_ratio / modal.speed_ratio - 1.0).abs() < 1e-6);
        let ends = h * compression_gain(&tf, omega, lo).max(compression_gain(&tf, omega, hi));
        assert!(
            lim.compression_gain > 10.0 * ends,
            "{} vs {ends}",
            lim.compression_gain
        );
        // Outside the fit's band: refused, not extrapolated.
        let narrow = model.in_section_form([1.0, 295.0]).unwrap();
        let e = linear_limit_amplitude(&narrow, &dist, omega).unwrap_err();
        assert!(e.to_string().contains("fit_band_hz"), "{e}");
    }

    #[test]
    fn a_model_without_wheel_load_has_no_limit_and_says_why() {
        let model = ModalModel::example(2e-7);
        let omega = std::f64::consts::TAU * 298.15;
        let lim = linear_limit_amplitude(&model, &SpeedDistribution::Constant, omega).unwrap();
        assert_eq!(lim.amplitude_m, None);
        assert!(lim.reason.unwrap().contains("wheel_load"));
        assert!(lim.compression_gain > 100.0);
        let err = linear_limit_amplitude(&model, &SpeedDistribution::Constant, -1.0).unwrap_err();
        assert!(err.to_string().contains("omega"), "{err}");
    }
}

/// The keys of a sweep: one amplitude, speed ratio and gain per point, and
/// one reason for the null amplitudes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepLimitKeys {
    /// Per point, as [`LinearLimitKeys::linear_limit_amplitude_m`].
    pub linear_limit_amplitude_m: Vec<Option<f64>>,
    /// The first reason of a null amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_reason: Option<String>,
    /// Per point, as [`LinearLimitKeys::linear_limit_speed_ratio`].
    pub linear_limit_speed_ratio: Vec<Option<f64>>,
    /// Per point, as [`LinearLimitKeys::linear_limit_compression_gain`].
    pub linear_limit_compression_gain: Vec<Option<f64>>,
}

impl SweepLimitKeys {
    /// Collects the limits of the points.
    pub fn collect(points: Vec<LinearLimitKeys>) -> Self {
        let reason = points.iter().find_map(|p| p.linear_limit_reason.clone());
        SweepLimitKeys {
            linear_limit_amplitude_m: points.iter().map(|p| p.linear_limit_amplitude_m).collect(),
            linear_limit_reason: reason,
            linear_limit_speed_ratio: points.iter().map(|p| p.linear_limit_speed_ratio).collect(),
            linear_limit_compression_gain: points
                .iter()
                .map(|p| p.linear_limit_compression_gain)
                .collect(),
        }
    }
}
