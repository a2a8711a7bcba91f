//! The run of `corrugation simulate --contact hertz`, for any front end:
//! a sequence of Hertz passes (eq (1) with the Hertz law P = P0 (dz / dz0)^{3/2},
//! contact loss at dz <= 0, and the wear of the instantaneous load), all
//! but the last on the wavefront over passes (the bits of one pass after
//! another), the last with its step-doubling error estimate; and the
//! summary of such a run.

use super::{ContactLaw, EstimatedPass, NonlinearPass};
use crate::error::{Error, Result};

impl NonlinearPass {
    /// The passes at the speed ratios `speeds` (one per pass, in order) over
    /// the profile `initial` (m) with the contact `law`: every pass but the
    /// last through [`NonlinearPass::run_passes`], the last through
    /// [`NonlinearPass::run_pass_with_error`]. Refuses an empty sequence.
    pub fn run_sequence(
        &self,
        speeds: &[f64],
        initial: Vec<f64>,
        law: ContactLaw,
    ) -> Result<EstimatedPass> {
        let (last, rest) = speeds
            .split_last()
            .ok_or_else(|| Error::refused("no passes to run"))?;
        let z = if rest.is_empty() {
            initial
        } else {
            self.run_passes(rest, &initial, law)?.profile
        };
        self.run_pass_with_error(*last, &z, law)
    }
}

/// The summary of a Hertz run (the keys of `simulate --contact hertz
/// --summary`, in order).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HertzSummary {
    /// `hertz`.
    pub contact: &'static str,
    /// Model passes run.
    pub model_passes: usize,
    /// The real passes they stand for (x the physical file's wear acceleration).
    pub real_passes: f64,
    /// Grid points.
    pub points: usize,
    /// Grid spacing, m.
    pub dx: f64,
    /// points x dx, m.
    pub track_length: f64,
    /// V, m/s.
    pub mean_speed: f64,
    /// The static wheel load P0, N.
    pub wheel_load_n: f64,
    /// Mean of the speed ratios.
    pub speed_ratio_mean: f64,
    /// Share of the last pass's grid points with contact lost.
    pub contact_loss_fraction: f64,
    /// max P / P0 of the last pass.
    pub max_force_ratio: f64,
    /// The steady wear of a pass, m (left out of the profile).
    pub steady_wear_per_pass_m: f64,
    /// The steady wear of the run, m.
    pub steady_wear_m: f64,
    /// The last pass's estimated profile error, m.
    pub error_estimate_m: f64,
    /// Its estimated force error, N.
    pub force_error_estimate_n: f64,
}

impl HertzSummary {
    /// The summary of the run `last` of `pass` through `speeds` (non-empty)
    /// on `points` points of spacing `dx` (m) under the wheel load
    /// `wheel_load_n` (N).
    pub fn of(
        pass: &NonlinearPass,
        last: &EstimatedPass,
        speeds: &[f64],
        dx: f64,
        wheel_load_n: f64,
    ) -> HertzSummary {
        let (m, o, n) = (pass.model(), &last.pass, speeds.len());
        let points = o.profile.len();
        HertzSummary {
            contact: "hertz",
            model_passes: n,
            real_passes: n as f64 * m.wear_acceleration,
            points,
            dx,
            track_length: points as f64 * dx,
            mean_speed: m.mean_speed,
            wheel_load_n,
            speed_ratio_mean: speeds.iter().sum::<f64>() / n as f64,
            contact_loss_fraction: o.contact_loss_fraction,
            max_force_ratio: o.max_force_ratio,
            steady_wear_per_pass_m: o.steady_wear,
            steady_wear_m: o.steady_wear * n as f64,
            error_estimate_m: last.profile_error,
            force_error_estimate_n: last.force_error,
        }
    }
}
