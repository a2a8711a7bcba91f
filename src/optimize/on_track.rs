//! The policy on a track, alone or under a train: one path from a track's
//! derivation to its band document for every front end (`optimize
//! --physical FILE [--train T]`, Python's `optimize` on a `PhysicalModel`).
//! [`policy_on_track`] chooses the band the policy needs (a measured
//! receptance's over the speed ratios by default), derives the train's
//! wheels on the track, and prepares the [`TrackPolicyPass`] or the
//! [`TrainPolicyPass`] for the one cutting-plane loop
//! ([`policy_on_band`]); its refusals say which input they are about
//! ([`PassError`]).

use super::track::{TrackPolicyPass, TrackPolicyReport, policy_on_band, policy_support};
use super::train::TrainPolicyPass;
use super::{OptimizeSettings, PolicyLimits};
use crate::growth::build::{PassError, PassInput};
use crate::growth::track_report::{search_band, train_search_band};
use crate::physical::track::TrackDerivation;
use crate::physical::train::derive_train;
use crate::train::Train;

/// The band document of the best speed policy within `limits` on the track
/// of `d`, or on `train` on it: the searched band [fmin, fmax] (mean-speed
/// Hz; defaults 20 and 3000 Hz, or a measured receptance's band over the
/// speed ratios the policy and its candidates need, [`policy_support`]),
/// then [`policy_on_band`] on the pass. `progress` is told `(solve,
/// relative gap)` after every LP solve. Refusals: the limits, settings and
/// band are [`PassInput::Request`] (naming `min_ratio`, `fmin`, ...), the
/// train's derivation [`PassInput::Train`], the analysis on the track
/// [`PassInput::Source`].
///
/// # Example
/// The example track within 0.9-1.1 of the mean speed, searched on
/// 100-1500 Hz: the policy grows no faster than constant speed.
/// ```
/// use corrugation::optimize::on_track::policy_on_track;
/// use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits};
/// use corrugation::physical::track::derive_track;
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let limits = PolicyLimits { min_ratio: 0.9, max_ratio: 1.1, max_std: None, mean: MeanConstraint::MeanSpeed };
/// let band = (Some(100.0), Some(1500.0));
/// let p = policy_on_track(&d, None, &limits, &OptimizeSettings::default(), band, &mut |_, _| {})?;
/// assert!(p.growth_rate <= p.baseline_growth_rate * (1.0 + 1e-6));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn policy_on_track(
    d: &TrackDerivation,
    train: Option<&Train>,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    (fmin, fmax): (Option<f64>, Option<f64>),
    progress: &mut dyn FnMut(usize, f64),
) -> Result<TrackPolicyReport, PassError> {
    let request = PassError::at(PassInput::Request);
    let source = PassError::at(PassInput::Source);
    let support = policy_support(d, limits, settings).map_err(request)?;
    let Some(train) = train else {
        let band = search_band(d, fmin, fmax, support).map_err(request)?;
        return TrackPolicyPass::new(d, limits, settings, &band)
            .and_then(|pass| policy_on_band(&pass, limits, settings, progress))
            .map_err(source);
    };
    let t = derive_train(d, train).map_err(PassError::at(PassInput::Train))?;
    let band = train_search_band(&t, fmin, fmax, support).map_err(request)?;
    TrainPolicyPass::new(d, &t, limits, settings, &band)
        .and_then(|pass| policy_on_band(&pass, limits, settings, progress))
        .map_err(source)
}
