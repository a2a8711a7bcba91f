//! A damping scale (`--damping-scale`, Python's `damping_scale`): every
//! modal damping ratio times k, checked against the range the growth
//! quadrature is verified on and the range a model takes, with the one
//! refusal every front end words in its own name for the input.

use crate::modal::ModalModel;

use super::report::{MAX_DAMPING_RATIO, MIN_DAMPING_RATIO};

/// Why a damping scale is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum DampingScaleError {
    /// The scale is not a finite number > 0.
    NotPositive(f64),
    /// A scaled damping ratio is outside [[`MIN_DAMPING_RATIO`], `max`]
    /// (`max` the smaller of [`MAX_DAMPING_RATIO`] and the largest ratio a
    /// model takes, [`crate::modal::MAX_DAMPING_RATIO`]).
    OutOfRange {
        /// The mode, 0-based.
        mode: usize,
        /// Its damping ratio in the model.
        base_ratio: f64,
        /// The scale.
        scale: f64,
        /// The scaled ratio.
        ratio: f64,
        /// The smallest and the largest ratio taken.
        range: (f64, f64),
        /// The scales that keep every mode in range (lo, hi).
        scales: (f64, f64),
    },
}

impl DampingScaleError {
    /// The refusal in a person's terms: `name` the input as the front end
    /// spells it (`--damping-scale`, `damping_scale`), `model` the model's
    /// label (its file). At scale 1 the model's own key is named
    /// (`model: mode[1].damping_ratio = ...`), else the scale, the mode,
    /// the product and the scales that work (`--damping-scale 1e6 makes
    /// mode 1's damping ratio 2100 (0.0021 x 1e6), above 100 (...): use a
    /// scale in [...]`).
    pub fn message(&self, name: &str, model: &str) -> String {
        match *self {
            DampingScaleError::NotPositive(k) => {
                format!("{name} = {k:?}: must be a finite number > 0")
            }
            DampingScaleError::OutOfRange {
                mode,
                base_ratio,
                scale,
                ratio,
                range: (lo, hi),
                scales: (lo_k, hi_k),
            } => {
                let (side, bound, why) = if ratio < lo {
                    (
                        "below",
                        lo,
                        "the smallest the growth quadrature is verified on",
                    )
                } else {
                    (
                        "above",
                        hi,
                        "the largest a model takes: track modes have ratios below 1",
                    )
                };
                if scale == 1.0 {
                    return format!(
                        "{model}: mode[{}].damping_ratio = {ratio:?}: {side} the range [{}, {}] of damping ratios a model takes ({why})",
                        mode + 1,
                        sig(lo),
                        sig(hi)
                    );
                }
                format!(
                    "{name} {} makes mode {}'s damping ratio {} ({} x {}), {side} {} ({why}): use a scale in [{}, {}]",
                    sig(scale),
                    mode + 1,
                    sig(ratio),
                    sig(base_ratio),
                    sig(scale),
                    sig(bound),
                    sig(lo_k),
                    sig(hi_k)
                )
            }
        }
    }
}

/// `base` with every damping ratio times `k` ([`ModalModel::with_damping_scale`]),
/// refused where `k` is not a finite number > 0 or a scaled ratio leaves
/// [[`MIN_DAMPING_RATIO`], min([`MAX_DAMPING_RATIO`],
/// [`crate::modal::MAX_DAMPING_RATIO`])]. A fitted model has no modal
/// ratios: it is returned unchanged (its own check,
/// [`super::fitted::require_exact`], refuses a scale other than 1).
///
/// # Example
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::damping::damping_scaled;
/// let m = ModalModel::example(1e-4);
/// let z = m.modes()[0].damping_ratio;
/// let twice = damping_scaled(&m, 2.0).unwrap();
/// assert_eq!(twice.modes()[0].damping_ratio, 2.0 * z);
/// let e = damping_scaled(&m, 1e300).unwrap_err();
/// assert!(e.message("--damping-scale", "m.toml").starts_with("--damping-scale 1e300 makes mode 1's"));
/// assert!(damping_scaled(&m, 0.0).is_err());
/// ```
pub fn damping_scaled(base: &ModalModel, k: f64) -> Result<ModalModel, DampingScaleError> {
    if !(k.is_finite() && k > 0.0) {
        return Err(DampingScaleError::NotPositive(k));
    }
    if base.is_fitted() {
        return Ok(base.clone());
    }
    let mut model = base.clone();
    for m in &mut model.modes {
        m.damping_ratio *= k;
    }
    let (lo, hi) = (
        MIN_DAMPING_RATIO,
        MAX_DAMPING_RATIO.min(crate::modal::MAX_DAMPING_RATIO),
    );
    let bad = model
        .modes
        .iter()
        .map(|m| m.damping_ratio)
        .enumerate()
        .find(|(_, z)| !(lo..=hi).contains(z));
    let Some((mode, ratio)) = bad else {
        return Ok(model);
    };
    let zetas = base.modes.iter().map(|m| m.damping_ratio);
    Err(DampingScaleError::OutOfRange {
        mode,
        base_ratio: base.modes[mode].damping_ratio,
        scale: k,
        ratio,
        range: (lo, hi),
        scales: (
            lo / zetas.clone().fold(f64::INFINITY, f64::min),
            hi / zetas.fold(0.0, f64::max),
        ),
    })
}

/// Why the model of a growth request is refused ([`scaled_for_request`]).
#[derive(Debug, Clone, PartialEq)]
pub enum RequestModelError {
    /// The damping scale is refused ([`damping_scaled`]).
    Scale(DampingScaleError),
    /// A fitted model refuses the scale or the independent-mode form
    /// ([`super::fitted::require_exact`]; the error names the field,
    /// `damping_scale` or `independent_modes`).
    Fitted(crate::Error),
}

/// The model a growth request runs on, for every front end: `base` with
/// every damping ratio times `k` ([`damping_scaled`]), and a fitted
/// model's refusal of a scale other than 1 or of the independent-mode
/// form (eq 11; [`super::fitted::require_exact`]), checked before any
/// work.
///
/// # Example
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::damping::{RequestModelError, scaled_for_request};
///
/// let m = ModalModel::example(1e-4);
/// let twice = scaled_for_request(&m, 2.0, true).unwrap();
/// assert_eq!(twice.modes()[0].damping_ratio, 2.0 * m.modes()[0].damping_ratio);
/// let fitted = ModalModel::example_section_form(1e-4);
/// assert_eq!(scaled_for_request(&fitted, 1.0, false).unwrap(), fitted);
/// let Err(RequestModelError::Fitted(e)) = scaled_for_request(&fitted, 2.0, false) else { panic!() };
/// assert_eq!(e.fields(), ["damping_scale"]);
/// ```
pub fn scaled_for_request(
    base: &ModalModel,
    k: f64,
    independent_modes: bool,
) -> Result<ModalModel, RequestModelError> {
    let model = damping_scaled(base, k).map_err(RequestModelError::Scale)?;
    super::fitted::require_exact(base, k, independent_modes).map_err(RequestModelError::Fitted)?;
    Ok(model)
}

/// `x` to four significant digits, as a person writes it (`2100`,
/// `0.0021`, `1e6`, `4.762e-4`; whole numbers below 1e5 in full).
fn sig(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        let t = format!("{x:.3e}");
        let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let decimals = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).max(0) as usize
    };
    let t = format!("{x:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn four_significant_digits_as_written() {
        assert_eq!(super::sig(2100.0), "2100");
        assert_eq!(super::sig(0.0021), "0.0021");
        assert_eq!(super::sig(1e6), "1e6");
        assert_eq!(super::sig(2.0999999999999998e9), "2.1e9");
        assert_eq!(super::sig(47619.04), "47619");
        assert_eq!(super::sig(4.7619e-4), "4.762e-4");
        assert_eq!(super::sig(476.1904), "476.2");
        assert_eq!(super::sig(0.0), "0");
    }
}
