//! Growth on a fitted model (the `[[section]]` form of the model TOML,
//! docs/formats.md): G_r = max_w g(w) - 1, ln g(w) = E[ln|A(i w; x)|]
//! (eq 12-13, 33-34), with A evaluated from the sections
//! ([`PassTransfer`]).
//!
//! A fitted model holds only on its band `fit_band_hz` = [f_lo, f_hi]
//! (the wheel's temporal frequency), and the speed average evaluates it at
//! x w for every speed ratio x of the quadrature's range [x_lo, x_hi]
//! ([`speed_support`]). The search rule, exact by construction:
//!
//! * the peak search covers the mean-speed frequencies
//!   [f_lo' / x_lo, f_hi / x_hi], f_lo' = max(f_lo, 1e-3 f_hi) (a band
//!   from 0 Hz is searched from a thousandth of its top): the widest range
//!   on which every evaluation stays inside the band; a distribution too
//!   wide for the band (f_lo' / x_lo >= f_hi / x_hi) is refused with the
//!   band in the message, before any work;
//! * the grid is uniform in ln w with step min(zeta_min / 3, 1/50),
//!   zeta_min = min over the fitted poles p whose natural frequency |p| / 2 pi
//!   lies in the band of -Re p / |p| (a real pole counts as zeta = 1): a
//!   third of the narrowest resonance the fit holds, as the modal search's
//!   grid fraction 1/3 (and, for a normal spread, at least
//!   sigma / 6, as on a track);
//! * the best grid point is refined by Brent's method on its bracketing
//!   interval ([`growth_rate_on`]); where it lies at an end of the range,
//!   the result is the value there with [`GrowthResult::peak_at_search_edge`]
//!   set (the supremum over the range, not a peak).
//!
//! The fit's sections are not the modes of a wheel, a contact spring and a
//! rail: the independent-mode form (eq 11) and a damping scale have no
//! meaning on them and are refused ([`require_exact`]).

use serde::Serialize;

use super::receptance::{Band, growth_rate_on, speed_support};
use super::{GrowthOptions, GrowthResult, ModeCoupling};
use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::pass::PassTransfer;
use crate::speed::SpeedDistribution;

/// The largest grid step of the search, in ln w.
pub const MAX_STEP: f64 = 0.02;

/// The fitted model's form as the growth, sweep and response documents
/// report it (the `model` of their JSON; keys sorted).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedModelReport {
    /// `hertz` or `none`.
    pub contact_filter: &'static str,
    /// Hertz semi-axis along the rail a, m (with the filter).
    pub contact_semi_axis_m: Option<f64>,
    /// The band the fit holds on, Hz (wheel frequency).
    pub fit_band_hz: [f64; 2],
    /// The fit error max |D_fit - D| / max |1 - D| over the band, as the
    /// model file records it.
    pub fit_error: Option<f64>,
    /// `fitted`.
    pub form: &'static str,
    /// Order of the fit: the number of poles.
    pub order: usize,
    /// Highest searched (or evaluated) mean-speed frequency, Hz.
    pub search_fmax_hz: f64,
    /// Lowest searched (or evaluated) mean-speed frequency, Hz.
    pub search_fmin_hz: f64,
}

impl FittedModelReport {
    /// The report of fitted `model` searched (or evaluated) over `band`;
    /// `None` for a model in the mode form.
    ///
    /// # Example
    /// A model written as its own two sections has order 4.
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::growth::fitted::FittedModelReport;
    /// use corrugation::growth::receptance::Band;
    /// let m = ModalModel::example_section_form(1e-5);
    /// let r = FittedModelReport::of(&m, &Band::default()).unwrap();
    /// assert_eq!((r.form, r.order, r.contact_filter), ("fitted", 4, "none"));
    /// assert!(FittedModelReport::of(&ModalModel::example(1e-5), &Band::default()).is_none());
    /// ```
    pub fn of(model: &ModalModel, band: &Band) -> Option<Self> {
        let fit_band_hz = model.fit_band_hz()?;
        let filter = model.filter();
        Some(FittedModelReport {
            contact_filter: filter.name(),
            contact_semi_axis_m: match filter {
                crate::pass::ContactFilter::Hertz { semi_axis } => Some(semi_axis),
                _ => None,
            },
            fit_band_hz,
            fit_error: model.fit_error,
            form: "fitted",
            order: model.fit_sections.iter().map(|s| s.poles().len()).sum(),
            search_fmax_hz: band.fmax_hz,
            search_fmin_hz: band.fmin_hz,
        })
    }
}

/// Refuses the options that need modes on a fitted model: the
/// independent-mode form (eq 11) and a damping scale other than 1.
///
/// # Example
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::fitted::require_exact;
/// let m = ModalModel::example_section_form(1e-5);
/// assert!(require_exact(&m, 1.0, false).is_ok());
/// assert!(require_exact(&m, 2.0, false).unwrap_err().to_string().contains("damping_scale"));
/// assert!(require_exact(&ModalModel::example(1e-5), 2.0, true).is_ok());
/// ```
pub fn require_exact(
    model: &ModalModel,
    damping_scale: f64,
    independent_modes: bool,
) -> Result<()> {
    if !model.is_fitted() {
        return Ok(());
    }
    if damping_scale != 1.0 {
        return Err(Error::invalid(
            "damping_scale",
            damping_scale,
            "a fitted model has no modal damping ratios to scale: its poles are fitted to the \
             pass dynamics (scale the loss factors of the physical file and fit again)",
        ));
    }
    if independent_modes {
        return Err(Error::invalid(
            "independent_modes",
            true,
            "a fitted model's sections are not the modes of eq (11): the independent-mode form \
             has no meaning on them",
        ));
    }
    Ok(())
}

/// The search band of mean-speed frequencies of fitted `model` under
/// `dist` (module documentation): [f_lo' / x_lo, f_hi / x_hi], refused
/// with the band in the message where empty. `None` for the mode form.
///
/// # Example
/// A band of 20-3000 Hz under a uniform spread of -+10 %: 22.2-2727 Hz.
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::fitted::search_band;
/// use corrugation::speed::SpeedDistribution;
/// let m = ModalModel::example_section_form(1e-5);
/// let dist = SpeedDistribution::Uniform { lower: 0.9, upper: 1.1 };
/// let b = search_band(&m, &dist)?.unwrap();
/// assert!((b.fmin_hz - 20.0 / 0.9).abs() < 1e-12 && (b.fmax_hz - 3000.0 / 1.1).abs() < 1e-9);
/// let wide = SpeedDistribution::Uniform { lower: 0.01, upper: 1.99 };
/// let e = search_band(&m, &wide).unwrap_err().to_string();
/// assert!(e.contains("[20, 3000] Hz"), "{e}");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn search_band(model: &ModalModel, dist: &SpeedDistribution) -> Result<Option<Band>> {
    let Some([lo, hi]) = model.fit_band_hz() else {
        return Ok(None);
    };
    dist.validate()?;
    let (x_lo, x_hi) = speed_support(dist);
    let band = Band {
        fmin_hz: lo.max(1e-3 * hi) / x_lo,
        fmax_hz: hi / x_hi,
    };
    if band.fmin_hz.is_finite() && band.fmax_hz > band.fmin_hz {
        // Inside by construction; the check states it in one place.
        PassTransfer::new(model).check_band([band.fmin_hz, band.fmax_hz], [x_lo, x_hi])?;
        return Ok(Some(band));
    }
    Err(Error::invalid(
        "speed distribution",
        format!("speed ratios {x_lo} to {x_hi}"),
        format!(
            "the fitted model holds on fit_band_hz = [{lo}, {hi}] Hz only, and no mean-speed \
             frequency keeps every speed ratio of this distribution inside it (the speed average \
             evaluates the fit at speed ratio times frequency); fit a wider band or narrow the \
             spread"
        ),
    ))
}

/// The grid step in ln w of the search on fitted `tf` (module
/// documentation): min(zeta_min / 3, [`MAX_STEP`]) over the poles in the band.
fn search_step(tf: &PassTransfer) -> f64 {
    let [lo, hi] = tf.fit_band_hz().unwrap_or([0.0, f64::INFINITY]);
    let zeta_min = tf
        .poles(1.0)
        .into_iter()
        .filter(|p| {
            let f = p.norm() / std::f64::consts::TAU;
            (lo..=hi).contains(&f)
        })
        .map(|p| (-p.re / p.norm()).clamp(1e-6, 1.0))
        .fold(1.0, f64::min);
    (super::peak::GRID_FRACTION * zeta_min).min(MAX_STEP)
}

/// G_r of fitted `model` under `dist` (module documentation), as the
/// modal [`super::growth_rate`] reports it (which calls this for a fitted
/// model). `opts.coupling` must be exact; the tolerance of E[ln|A|] is that
/// of the search on receptances ([`super::receptance::TOLERANCE`]).
pub(crate) fn growth_rate_fitted(
    model: &ModalModel,
    dist: &SpeedDistribution,
    opts: &GrowthOptions,
) -> Result<GrowthResult> {
    opts.validate()?;
    require_exact(model, 1.0, opts.coupling == ModeCoupling::Independent)?;
    let band = search_band(model, dist)?.expect("a fitted model");
    let tf = PassTransfer::new(model);
    let g = growth_rate_on(&tf, model.mean_speed, dist, &band, search_step(&tf))?;
    let lg = g.log_gain_peak;
    let f = model.wear_acceleration;
    Ok(GrowthResult {
        growth_rate: g.growth_rate,
        log_gain_peak: lg,
        peak_angular_frequency: std::f64::consts::TAU * g.peak_frequency_hz,
        peak_frequency_hz: g.peak_frequency_hz,
        peak_wavelength_m: model.wavelength_of(g.peak_frequency_hz),
        error_estimate: g.error_estimate * lg.exp(),
        wear_acceleration: f,
        growth_rate_per_real_pass: (lg / f).exp_m1(),
        std: dist.std(),
        variance: dist.variance(),
        width95: dist.width95(),
        coupling: opts.coupling,
        search_points: g.search_points,
        evaluations: g.evaluations,
        peak_at_search_edge: g.peak_at_edge.is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::growth::growth_rate;

    /// The Table 1 model written as its own sections (exact: the same A,
    /// to rounding) gives the mode-seeded search's G_r and peak: G_r within
    /// the sum of the two searches' error bounds (the band search's holds
    /// twice the error of its cheap scan at the refined point, which
    /// dominates where a resonance is narrower than its panels of 0.02 in
    /// x), the peak to what that bound allows a flat maximum (below), at
    /// constant speed and under a 5 % spread.
    #[test]
    fn sections_of_a_modal_model_give_its_growth() {
        let model = crate::physical::table1_model();
        let fitted = model.in_section_form([1.0, 20000.0]).unwrap();
        for dist in [
            SpeedDistribution::Constant,
            SpeedDistribution::Normal { std: 0.05 },
        ] {
            let opts = GrowthOptions::default();
            let a = growth_rate(&model, &dist, &opts).unwrap();
            let b = growth_rate(&fitted, &dist, &opts).unwrap();
            assert!(!b.peak_at_search_edge);
            // Each search's own error bound (the band search's includes
            // twice its scan's error at the refined point).
            let tol = a.error_estimate + b.error_estimate + 1e-9 * a.growth_rate;
            let d = b.growth_rate - a.growth_rate;
            assert!(d.abs() <= tol, "{dist:?}: {d:e} vs {tol:e}");
            // Near the peak ln g = L - c (ln f - ln f0)^2 / 2 with c >= L / w^2,
            // w the peak's width in ln f (at most the largest damping ratio,
            // 0.01, plus the spread): values within tol move the maximiser
            // by at most 2 w sqrt(tol / L) in ln f (plus 1e-4 for Brent's stop).
            let w = 0.01 + dist.std();
            let ftol = 2.0 * w * (tol / a.log_gain_peak).sqrt() + 1e-4;
            let df = (b.peak_frequency_hz / a.peak_frequency_hz).ln();
            assert!(df.abs() <= ftol, "{dist:?}: {df:e} vs {ftol:e} ({tol:e})");
        }
        let indep = GrowthOptions {
            coupling: ModeCoupling::Independent,
            ..GrowthOptions::default()
        };
        let e = growth_rate(&fitted, &SpeedDistribution::Constant, &indep).unwrap_err();
        assert!(e.to_string().contains("independent_modes"), "{e}");
    }
}
