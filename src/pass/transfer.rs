//! The pass transfer function, eq (7)-(11).
//!
//! With t = x / V ("mean-speed time") and Laplace variable s (1/s),
//!
//! ```text
//! Z_k(s) = A(s; a_k) Z_{k-1}(s)                                        eq (7)
//! A(s; a) = alpha - K_b sum_i K_ci / D_i(s; a)                          eq (8)
//! D_i(s; a) = a^2 s^2 + 2 zeta_i w_i a s + w_i^2
//! K_ci = (k_c / m_i)(1 - p_i)^2                                         eq (9)
//! alpha = 1 + K_b                                                       eq (5)
//! Z_n / Z_0 = prod_k A(s; a_k)                                          eq (10)
//! ```
//!
//! Because the wear gain K_b is 1e-7..1e-4, |A| - 1 is tiny; forming |A| and
//! subtracting 1 would lose most digits. Everything here works with the
//! increment w = A - 1 = K_b (1 - sum_i K_ci / D_i) and
//! ln|A| = ln|1 + w| = 0.5 log1p(2 Re w + |w|^2).

use num_complex::Complex64;

use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result};
use crate::modal::ModalModel;
/// A linear grid with exact ends, at its old path (the grids are `numeric`).
pub use crate::numeric::grid::linear_grid;
use crate::sections::Section;

/// Per-mode constants of eq (8), precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModeTerm {
    /// w_i, rad/s.
    omega: f64,
    /// 2 zeta_i w_i, rad/s.
    two_zeta_omega: f64,
    /// K_ci of eq (9), 1/s^2.
    force_gain: f64,
}

impl ModeTerm {
    /// K_ci / D_i(i omega'; 1) at omega' = `aw` (rad/s) where the direct
    /// form overflows (|D_i| above about 1e154: frequencies or speed ratios
    /// far above the modes): every factor is divided by the largest of w_i,
    /// 2 zeta_i w_i and omega' first. An infinite omega' gives 0 (the limit).
    fn scaled_term(&self, aw: f64) -> Complex64 {
        if !aw.is_finite() {
            return Complex64::new(0.0, 0.0);
        }
        let s = self.omega.max(self.two_zeta_omega).max(aw.abs());
        let (w, a, z) = (self.omega / s, aw / s, self.two_zeta_omega / s);
        let re = (w - a) * (w + a);
        let im = z * a;
        let scale = self.force_gain / s / s / (re * re + im * im);
        Complex64::new(re * scale, -im * scale)
    }
}

/// The pass transfer function A(s; a) of one modal model, ready to evaluate.
///
/// A fitted model (the section form, [`ModalModel::sections`]) is
/// evaluated from its sections, A(s; a) = 1 + K_b H(k)^2 (1 - D(a s)) with
/// D(s) = sum of the sections at s; the mode form by eq (8) as before. The
/// contact filter H(k), k = w / V, applies on the imaginary axis (the
/// `*_at` methods and [`PassTransfer::log_gain`]) where the model has one;
/// the complex-s methods ([`PassTransfer::eval`], [`PassTransfer::increment`],
/// [`PassTransfer::modal_sum`]) leave it out (it is not rational).
#[derive(Debug, Clone, PartialEq)]
pub struct PassTransfer {
    wear_gain: f64,
    modes: Vec<ModeTerm>,
    sections: Vec<Section>,
    filter: ContactFilter,
    mean_speed: f64,
    band_hz: Option<[f64; 2]>,
}

impl PassTransfer {
    /// Precomputes eq (8)'s constants from a (validated) model.
    pub fn new(model: &ModalModel) -> Self {
        let modes = model
            .modes
            .iter()
            .map(|m| {
                let omega = m.angular_frequency();
                ModeTerm {
                    omega,
                    two_zeta_omega: 2.0 * m.damping_ratio * omega,
                    force_gain: m.force_gain(model.contact_stiffness),
                }
            })
            .collect();
        PassTransfer {
            wear_gain: model.wear_gain,
            modes,
            sections: model.fit_sections.clone(),
            filter: model.filter(),
            mean_speed: model.mean_speed,
            band_hz: model.fit_band_hz(),
        }
    }

    /// The band (Hz, the wheel's temporal frequency) a fitted model holds
    /// on; `None` for a modal model.
    pub fn fit_band_hz(&self) -> Option<[f64; 2]> {
        self.band_hz
    }

    /// Checks that every evaluation a * f with f in [f_lo, f_hi] (Hz, at
    /// mean speed) and a speed ratio in [a_lo, a_hi] stays inside the band
    /// of a fitted model (1e-9 relative slack for rounding); nothing to
    /// check for a modal model. The error names the band and the range.
    ///
    /// # Example
    /// ```
    /// use corrugation::{ModalModel, PassTransfer};
    /// let m = ModalModel::example_section_form(1e-5);
    /// let tf = PassTransfer::new(&m);
    /// assert!(tf.check_band([100.0, 2000.0], [0.9, 1.1]).is_ok());
    /// let e = tf.check_band([100.0, 3000.0], [0.9, 1.1]).unwrap_err().to_string();
    /// assert!(e.contains("[20, 3000] Hz"), "{e}");
    /// ```
    pub fn check_band(&self, frequency_hz: [f64; 2], speed_ratio: [f64; 2]) -> Result<()> {
        let Some([lo, hi]) = self.band_hz else {
            return Ok(());
        };
        let need = [
            frequency_hz[0] * speed_ratio[0],
            frequency_hz[1] * speed_ratio[1],
        ];
        let slack = 1e-9;
        if need[0] < lo * (1.0 - slack) || need[1] > hi * (1.0 + slack) || need[0].is_nan() {
            return Err(Error::invalid(
                "frequency range",
                format!(
                    "{} to {} Hz at speed ratios {} to {}",
                    frequency_hz[0], frequency_hz[1], speed_ratio[0], speed_ratio[1]
                ),
                crate::message![
                    format!(
                        "the fitted model holds on fit_band_hz = [{lo}, {hi}] Hz only, and this \
                         evaluates it at {} to {} Hz (speed ratio times frequency): at these speed \
                         ratios the band that works is ",
                        need[0], need[1],
                    ),
                    crate::numeric::grid::FMIN,
                    format!(" >= {} and ", lo / speed_ratio[0]),
                    crate::numeric::grid::FMAX,
                    format!(" <= {} Hz", hi / speed_ratio[1])
                ],
            ));
        }
        Ok(())
    }

    /// H(k)^2 at the mean-speed angular frequency `omega` (k = omega / V);
    /// exactly 1 without a filter.
    fn filter_squared(&self, omega: f64) -> f64 {
        match self.filter {
            ContactFilter::None => 1.0,
            f => f.gain(omega / self.mean_speed).powi(2),
        }
    }

    /// D(s) of the sections at s (rad/s).
    fn section_sum(&self, s: Complex64) -> Complex64 {
        self.sections.iter().map(|t| t.eval(s)).sum()
    }

    /// K_b, the wear gain per pass.
    pub fn wear_gain(&self) -> f64 {
        self.wear_gain
    }

    /// alpha = 1 + K_b = A(s -> infinity), eq (5).
    pub fn alpha(&self) -> f64 {
        1.0 + self.wear_gain
    }

    /// sum_i K_ci / D_i(s; a) for a complex Laplace variable s (1/s).
    pub fn modal_sum(&self, s: Complex64, speed_ratio: f64) -> Complex64 {
        let a = speed_ratio;
        if !self.sections.is_empty() {
            return self.section_sum(a * s);
        }
        self.modes
            .iter()
            .map(|m| {
                let d = a * a * s * s + m.two_zeta_omega * a * s + m.omega * m.omega;
                m.force_gain / d
            })
            .sum()
    }

    /// The increment w = A(s; a) - 1 = K_b (1 - sum_i K_ci / D_i), eq (8).
    pub fn increment(&self, s: Complex64, speed_ratio: f64) -> Complex64 {
        self.wear_gain * (Complex64::new(1.0, 0.0) - self.modal_sum(s, speed_ratio))
    }

    /// A(s; a) of eq (8) itself.
    pub fn eval(&self, s: Complex64, speed_ratio: f64) -> Complex64 {
        1.0 + self.increment(s, speed_ratio)
    }

    /// The increment on the imaginary axis, w(i omega; a), with the real part
    /// of each D_i formed as (w_i - a omega)(w_i + a omega) so that it keeps
    /// its relative accuracy at resonance. `omega` is the angular frequency
    /// at mean speed, rad/s.
    pub fn increment_at(&self, omega: f64, speed_ratio: f64) -> Complex64 {
        let w = self.wear_gain * (Complex64::new(1.0, 0.0) - self.modal_sum_at(omega, speed_ratio));
        match self.filter {
            ContactFilter::None => w,
            _ => w * self.filter_squared(omega),
        }
    }

    /// D(i omega; a) = sum_i K_ci / D_i(i omega; a) on the imaginary axis,
    /// each D_i's real part formed as (w_i - a omega)(w_i + a omega) (see
    /// [`PassTransfer::increment_at`]). 1 - D is the contact-force
    /// variation per unit profile height and k_c: dP = k_c (1 - D) Z.
    pub fn modal_sum_at(&self, omega: f64, speed_ratio: f64) -> Complex64 {
        let aw = speed_ratio * omega;
        if !self.sections.is_empty() {
            return self.section_sum(Complex64::new(0.0, aw));
        }
        let mut sum = Complex64::new(0.0, 0.0);
        for m in &self.modes {
            let re = (m.omega - aw) * (m.omega + aw);
            let im = m.two_zeta_omega * aw;
            let norm = re * re + im * im;
            if norm.is_finite() {
                let scale = m.force_gain / norm;
                sum += Complex64::new(re * scale, -im * scale);
            } else {
                sum += m.scaled_term(aw);
            }
        }
        sum
    }

    /// ln|A(i omega; a)| for one pass, exact in all modes (eq 8 on the
    /// imaginary axis), accurate to a few ulps of its own magnitude.
    ///
    /// # Example
    ///
    /// Eq (8) by hand, A(i w; a) = 1 + K_b (1 - sum_i K_ci / D_i(i w; a))
    /// with D_i = a^2 s^2 + 2 zeta_i w_i a s + w_i^2, at 298.15 Hz, where
    /// the example model (K_b = 2e-7) grows fastest at constant speed:
    /// ln|A| = 2.337e-5 (docs/model.md, "Results on the Table-1-like
    /// example model").
    ///
    /// ```
    /// use corrugation::{ModalModel, PassTransfer};
    /// use num_complex::Complex64;
    ///
    /// let model = ModalModel::example(2e-7);
    /// let tf = PassTransfer::new(&model);
    /// let (omega, a) = (std::f64::consts::TAU * 298.15, 1.0);
    /// let s = Complex64::new(0.0, omega);
    /// let sum: Complex64 = model
    ///     .modes()
    ///     .iter()
    ///     .map(|m| {
    ///         let w = m.angular_frequency();
    ///         let d = a * a * s * s + 2.0 * m.damping_ratio * w * a * s + w * w;
    ///         m.force_gain(model.contact_stiffness()) / d
    ///     })
    ///     .sum();
    /// let by_hand = (1.0 + model.wear_gain() * (1.0 - sum)).norm().ln();
    /// let ln_a = tf.log_gain(omega, a);
    /// assert!((ln_a - by_hand).abs() < 1e-9 * ln_a);
    /// assert!((ln_a / 2.337e-5 - 1.0).abs() < 5e-4);
    /// ```
    pub fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        log_abs_one_plus(self.increment_at(omega, speed_ratio))
    }

    /// ln|Z_n / Z_0 (i omega)| for a sequence of passes, eq (10):
    /// the sum of the one-pass log gains.
    pub fn log_gain_of_passes(&self, omega: f64, speed_ratios: &[f64]) -> f64 {
        speed_ratios.iter().map(|&a| self.log_gain(omega, a)).sum()
    }

    /// The paper's independent-mode form, eq (11) per pass: each mode taken
    /// on its own, A ~ alpha prod_i (1 - K_b K_ci / (alpha D_i)). It agrees
    /// with [`PassTransfer::log_gain`] to first order in K_b and exactly for
    /// one mode; offered for comparison only.
    pub fn log_gain_independent(&self, omega: f64, speed_ratio: f64) -> f64 {
        let alpha = self.alpha();
        let aw = speed_ratio * omega;
        if !self.sections.is_empty() || self.filter != ContactFilter::None {
            let h2 = self.filter_squared(omega);
            let kb = self.wear_gain * h2;
            let s = Complex64::new(0.0, aw);
            let alpha = 1.0 + kb;
            let terms: Vec<Complex64> = if self.sections.is_empty() {
                self.modes.iter().map(|m| m.scaled_term(aw)).collect()
            } else {
                self.sections.iter().map(|t| t.eval(s)).collect()
            };
            return kb.ln_1p()
                + terms
                    .iter()
                    .map(|d| log_abs_one_plus(-d * (kb / alpha)))
                    .sum::<f64>();
        }
        let mut total = self.wear_gain.ln_1p();
        for m in &self.modes {
            let re = (m.omega - aw) * (m.omega + aw);
            let im = m.two_zeta_omega * aw;
            let norm = re * re + im * im;
            // u = K_b K_ci / (alpha D_i); ln|1 - u|
            let u = if norm.is_finite() {
                let scale = self.wear_gain * m.force_gain / (alpha * norm);
                Complex64::new(re * scale, -im * scale)
            } else {
                m.scaled_term(aw) * (self.wear_gain / alpha)
            };
            total += log_abs_one_plus(-u);
        }
        total
    }

    /// The poles of A(s; a) in s (1/s): s = w_i (-zeta_i +- sqrt(zeta_i^2 - 1)) / a,
    /// two per mode, in mode order (the `-` root first); for a fitted model
    /// the sections' poles divided by a, in section order.
    pub fn poles(&self, speed_ratio: f64) -> Vec<Complex64> {
        if !self.sections.is_empty() {
            return self
                .sections
                .iter()
                .flat_map(Section::poles)
                .map(|p| p / speed_ratio)
                .collect();
        }
        let mut out = Vec::with_capacity(2 * self.modes.len());
        for m in &self.modes {
            let zeta = m.two_zeta_omega / (2.0 * m.omega);
            let disc = Complex64::new(zeta * zeta - 1.0, 0.0).sqrt();
            for sign in [-1.0, 1.0] {
                out.push(m.omega * (Complex64::new(-zeta, 0.0) + sign * disc) / speed_ratio);
            }
        }
        out
    }

    /// The number of modes.
    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }

    /// E[ln|A(i w; x)|] = sum_k v_k ln|A(i w; x_k)| over the speed-ratio
    /// nodes `ratios` (x_k) with masses `weights` (v_k >= 0) at every
    /// mean-speed angular frequency of `omegas` (rad/s), each value with a
    /// bound on its distance (Np per pass) from the same sum formed pass by
    /// pass with [`PassTransfer::log_gain`] in node order
    /// (`SpeedMixture::expected_log_gain`): a fast scan that ranks a
    /// verification grid (`optimize::mixture::scanned_maxima`). `None` for
    /// a fitted model (sections) or `ratios` and `weights` of unequal
    /// length.
    ///
    /// The modes' sum D(i w; x) and u = 2 Re z + |z|^2 with
    /// z = K_b H^2 (1 - D) are formed as [`PassTransfer::log_gain`] forms
    /// them, bit for bit, for a block of frequencies at a time (loops that
    /// vectorise; AVX2 where the CPU has it, the same bits). Only
    /// ln|1 + z| = 0.5 log1p(u) differs: for |u| <= [`SCAN_SERIES_LIMIT`] it
    /// is the series u (1 - u/2 + u^2/3 - u^3/4 + u^4/5 - u^5/6), whose
    /// truncation is below u^7/7 < 1e-3 eps |u| there, and whose rounding
    /// with that of `ln_1p` itself (1 ulp) is below [`SCAN_SERIES_ERROR`]
    /// (4 eps) of the value; elsewhere (and where a mode's |D_i|^2
    /// overflows) the exact `log_gain`. The bound of a value adds, to
    /// sum_k v_k |delta_k| (delta_k the series' bound), the rounding of two
    /// sums of n terms in the same order, 2 (n + 1) eps (sum_k |v_k g_k| +
    /// sum_k v_k |delta_k|) (g_k the scan's ln|A|), times 1.01.
    ///
    /// # Example
    /// ```
    /// use corrugation::{ModalModel, PassTransfer};
    /// let tf = PassTransfer::new(&ModalModel::example(2e-7));
    /// let (ratios, weights) = ([0.95, 1.0, 1.04], [0.25, 0.5, 0.25]);
    /// let omegas = [1800.0, 1870.0, 1900.0];
    /// let scan = tf.mixture_scan(&ratios, &weights, &omegas).unwrap();
    /// for (&w, &(value, bound)) in omegas.iter().zip(&scan) {
    ///     let exact: f64 = ratios.iter().zip(&weights).map(|(&x, &v)| v * tf.log_gain(w, x)).sum();
    ///     assert!((value - exact).abs() <= bound && bound < 1e-12 * exact.abs());
    /// }
    /// ```
    pub fn mixture_scan(
        &self,
        ratios: &[f64],
        weights: &[f64],
        omegas: &[f64],
    ) -> Option<Vec<(f64, f64)>> {
        use crate::numeric::par;
        if !self.sections.is_empty() || ratios.len() != weights.len() {
            return None;
        }
        let mut out = vec![(0.0, 0.0); omegas.len()];
        par::for_each_chunk_mut(&mut out, SCAN_BLOCK, &|k, out| {
            let omegas = &omegas[k * SCAN_BLOCK..k * SCAN_BLOCK + out.len()];
            scan_block_dispatch(self, ratios, weights, omegas, out)
        });
        Some(out)
    }

    /// One block of [`PassTransfer::mixture_scan`] (at most [`SCAN_BLOCK`]
    /// frequencies): the nodes in order, each over the whole block.
    // Index loops over the block's parallel arrays: the form LLVM vectorises.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn scan_block(&self, ratios: &[f64], weights: &[f64], omegas: &[f64], out: &mut [(f64, f64)]) {
        let n = omegas.len().min(SCAN_BLOCK);
        let (omegas, out) = (&omegas[..n], &mut out[..n]);
        let mut h2 = [1.0; SCAN_BLOCK];
        for (h, &w) in h2.iter_mut().zip(omegas) {
            *h = self.filter_squared(w);
        }
        let filtered = self.filter != ContactFilter::None;
        // The neutral element of f64's `Sum`, as `expected_log_gain` starts.
        let zero: f64 = std::iter::empty::<f64>().sum();
        let mut sum = [zero; SCAN_BLOCK];
        let mut magnitude = [0.0; SCAN_BLOCK];
        let mut deviation = [0.0; SCAN_BLOCK];
        let mut size = [0.0; SCAN_BLOCK];
        let mut g = [0.0; SCAN_BLOCK];
        for (&x, &v) in ratios.iter().zip(weights) {
            self.scan_node(x, omegas, &h2[..n], filtered, &mut size[..n], &mut g[..n]);
            for j in 0..n {
                let series = size[j] <= SCAN_SERIES_LIMIT;
                if !series {
                    g[j] = self.log_gain(omegas[j], x);
                }
                let term = v * g[j];
                sum[j] += term;
                magnitude[j] += term.abs();
                if series {
                    deviation[j] += SCAN_SERIES_ERROR * term.abs();
                }
            }
        }
        let rounding = 2.0 * (ratios.len() as f64 + 1.0) * f64::EPSILON;
        for j in 0..n {
            let bound = deviation[j] + rounding * (magnitude[j] + deviation[j]);
            out[j] = (sum[j], 1.01 * bound);
        }
    }

    /// |u|, u = 2 Re z + |z|^2 (z = K_b H^2 (1 - D(i w; x)), as
    /// [`PassTransfer::increment_at`] forms it), into `size` and the series
    /// of 0.5 log1p(u) into `g`, at speed ratio `x` over the block `omegas`
    /// (rad/s); `size` is NaN where a mode's |D_i|^2 is not finite (the
    /// exact path's rescaled term, [`ModeTerm::scaled_term`], is then
    /// taken).
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn scan_node(
        &self,
        x: f64,
        omegas: &[f64],
        h2: &[f64],
        filtered: bool,
        size: &mut [f64],
        g: &mut [f64],
    ) {
        let n = omegas.len();
        let mut aw = [0.0; SCAN_BLOCK];
        let mut re_sum = [0.0; SCAN_BLOCK];
        let mut im_sum = [0.0; SCAN_BLOCK];
        let mut finite = [0.0; SCAN_BLOCK];
        for j in 0..n {
            aw[j] = x * omegas[j];
        }
        for m in &self.modes {
            for j in 0..n {
                let re = (m.omega - aw[j]) * (m.omega + aw[j]);
                let im = m.two_zeta_omega * aw[j];
                let norm = re * re + im * im;
                let scale = m.force_gain / norm;
                re_sum[j] += re * scale;
                im_sum[j] += -im * scale;
                finite[j] += if norm.is_finite() { 0.0 } else { f64::NAN };
            }
        }
        let kb = self.wear_gain;
        for j in 0..n {
            let (mut zr, mut zi) = (kb * (1.0 - re_sum[j]), kb * (0.0 - im_sum[j]));
            if filtered {
                zr *= h2[j];
                zi *= h2[j];
            }
            let uj = 2.0 * zr + (zr * zr + zi * zi);
            size[j] = uj.abs() + finite[j];
            let p = -1.0 / 6.0;
            let p = 0.2 + uj * p;
            let p = -0.25 + uj * p;
            let p = 1.0 / 3.0 + uj * p;
            let p = -0.5 + uj * p;
            let p = 1.0 + uj * p;
            g[j] = 0.5 * (uj * p);
        }
    }
}

/// Frequencies per block of [`PassTransfer::mixture_scan`].
const SCAN_BLOCK: usize = 128;

/// The largest |u| at which [`PassTransfer::mixture_scan`] takes the series
/// of log1p(u) (2^-10): six terms leave a truncation error below
/// |u|^7 / 7 <= 2^-60 / 7 |u|, a thousandth of an ulp of the value.
pub const SCAN_SERIES_LIMIT: f64 = 1.0 / 1024.0;

/// The bound, relative to |0.5 log1p(u)|, on the series' distance from
/// `ln_1p` in [`PassTransfer::mixture_scan`]: 4 eps, twice the sum of
/// the Horner evaluation's rounding (about 1.01 eps for |u| <= 2^-10, the
/// product by u included), `ln_1p`'s own error (1 ulp) and the truncation
/// (1e-3 eps).
pub const SCAN_SERIES_ERROR: f64 = 4.0 * f64::EPSILON;

/// [`PassTransfer::scan_block`] compiled for AVX2 where the CPU has it (the
/// same operations in the same order, so the same bits), else as built.
fn scan_block_dispatch(
    tf: &PassTransfer,
    ratios: &[f64],
    weights: &[f64],
    omegas: &[f64],
    out: &mut [(f64, f64)],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        unsafe { scan_block_avx2(tf, ratios, weights, omegas, out) };
        return;
    }
    tf.scan_block(ratios, weights, omegas, out);
}

/// [`PassTransfer::scan_block`] with AVX2 enabled (no FMA: the products
/// and sums stay rounded one by one, as in the exact path).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn scan_block_avx2(
    tf: &PassTransfer,
    ratios: &[f64],
    weights: &[f64],
    omegas: &[f64],
    out: &mut [(f64, f64)],
) {
    tf.scan_block(ratios, weights, omegas, out);
}

/// Checks that a simulation of `model` evaluates a fitted model only inside
/// its `fit_band_hz` (nothing to check for a mode-form model); also
/// `multipass::check_fit_band`, and the check `analytic::check_fit_band`
/// makes of a sine. A pass at
/// speed ratio a sees a wavelength L of the profile at the wheel's frequency
/// f = a V / L (Hz, V the mean speed), so a profile whose wavelengths span
/// `wavelength_m` = [L_min, L_max] (m) through the passes `speed_ratios`
/// needs [a_min V / L_max, a_max V / L_min] inside the band. The front end
/// names the wavelengths: one L for a sine; for a profile with content at
/// every wavelength the grid's [2 dx, length] (the grid is its low-pass: it
/// carries nothing shorter than 2 dx, so the rule is a_max V / (2 dx) <= the
/// band's top, and length <= a_min V / the band's bottom). The error names
/// the band, the frequencies and the speed ratios.
///
/// # Example
/// On a grid of 5 mm at V = 22.22 m/s, speed ratios 0.9 to 1.1, the Nyquist
/// wavelength 10 mm is at 2444 Hz: inside [20, 3000] Hz; a 2 mm grid (6111
/// Hz) is refused.
/// ```
/// use corrugation::ModalModel;
/// use corrugation::pass::transfer::check_fit_band;
/// let f = ModalModel::example_section_form(1e-3);
/// let speeds = [0.9, 1.0, 1.1];
/// assert!(check_fit_band(&f, [2.0 * 5e-3, 0.9], &speeds).is_ok());
/// let e = check_fit_band(&f, [2.0 * 2e-3, 0.9], &speeds).unwrap_err().to_string();
/// assert!(e.contains("fit_band_hz = [20, 3000] Hz"), "{e}");
/// assert!(check_fit_band(&ModalModel::example(1e-3), [4e-3, 9.0], &speeds).is_ok());
/// ```
pub fn check_fit_band(
    model: &ModalModel,
    wavelength_m: [f64; 2],
    speed_ratios: &[f64],
) -> Result<()> {
    if model.fit_band_hz().is_none() || speed_ratios.is_empty() {
        return Ok(());
    }
    let [short, long] = wavelength_m;
    if !(short > 0.0 && long >= short && long.is_finite()) {
        return Err(Error::invalid(
            "wavelength_m",
            format!("[{short}, {long}]"),
            "need 0 < shortest <= longest, finite",
        ));
    }
    let (a_lo, a_hi) = speed_ratios
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &a| {
            (lo.min(a), hi.max(a))
        });
    let v = model.mean_speed;
    PassTransfer::new(model).check_band([v / long, v / short], [a_lo, a_hi])
}

/// ln|1 + w| = 0.5 log1p(2 Re w + |w|^2), accurate when |w| is tiny.
pub fn log_abs_one_plus(w: Complex64) -> f64 {
    0.5 * (2.0 * w.re + w.norm_sqr()).ln_1p()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::TAU;
    use twofloat::TwoFloat;

    fn two_mode(wear_gain: f64) -> ModalModel {
        ModalModel::example(wear_gain)
    }

    /// Double-double evaluation of ln|A(i w; a)| as an independent reference.
    fn log_gain_dd(model: &ModalModel, omega: f64, a: f64) -> f64 {
        let kb = TwoFloat::from(model.wear_gain);
        let aw = TwoFloat::from(a) * TwoFloat::from(omega);
        let mut sre = TwoFloat::from(0.0);
        let mut sim = TwoFloat::from(0.0);
        for m in &model.modes {
            let w = TwoFloat::from(m.frequency_hz) * TwoFloat::from(TAU);
            let q = TwoFloat::from(1.0) - TwoFloat::from(m.wheel_participation);
            let k = TwoFloat::from(model.contact_stiffness) / TwoFloat::from(m.modal_mass) * q * q;
            let re = w * w - aw * aw;
            let im = TwoFloat::from(2.0) * TwoFloat::from(m.damping_ratio) * w * aw;
            let den = re * re + im * im;
            sre += k * re / den;
            sim -= k * im / den;
        }
        let wre = kb * (TwoFloat::from(1.0) - sre);
        let wim = -kb * sim;
        let arg = TwoFloat::from(2.0) * wre + wre * wre + wim * wim;
        // log1p in double-double via one Newton step on exp is overkill: arg is
        // exact to ~1e-32 relative, so f64 log1p of its rounded value suffices
        // to 1 ulp, and the rounding of arg adds at most 1 ulp.
        0.5 * f64::from(arg).ln_1p()
    }

    #[test]
    fn far_above_the_modes_the_gain_is_finite_and_tends_to_ln_alpha() {
        let m = two_mode(2e-7);
        let tf = PassTransfer::new(&m);
        let limit = tf.wear_gain().ln_1p();
        for (f, a) in [(1e300, 1.0), (10.0, 1e300), (f64::MAX, 1.0), (1e160, 1.0)] {
            let w = TAU * f;
            let g = tf.log_gain(w, a);
            let gi = tf.log_gain_independent(w, a);
            assert!(
                (g - limit).abs() <= 1e-12 * limit,
                "{f} {a}: {g} vs {limit}"
            );
            assert!((gi - limit).abs() <= 1e-12 * limit, "{f} {a}: {gi}");
        }
        // Just below the overflow the direct form and the scaled one agree.
        let m0 = tf.modes[0];
        let aw = 1e70;
        let direct = {
            let re = (m0.omega - aw) * (m0.omega + aw);
            let im = m0.two_zeta_omega * aw;
            let scale = m0.force_gain / (re * re + im * im);
            Complex64::new(re * scale, -im * scale)
        };
        let scaled = m0.scaled_term(aw);
        assert!((scaled - direct).norm() <= 1e-12 * direct.norm());
    }

    #[test]
    fn log_gain_matches_double_double_to_1e_12_of_max() {
        // |A| - 1 about 1e-8 at the peak: K_b = 1e-10.
        for kb in [1e-10, 1e-7, 1e-5] {
            let model = two_mode(kb);
            let tf = PassTransfer::new(&model);
            let freqs = linear_grid(1.0, 8000.0, 4001);
            let mut max_ref: f64 = 0.0;
            let mut max_err: f64 = 0.0;
            for &f in &freqs {
                for a in [0.9, 1.0, 1.07] {
                    let r = log_gain_dd(&model, TAU * f, a);
                    let v = tf.log_gain(TAU * f, a);
                    max_ref = max_ref.max(r.abs());
                    max_err = max_err.max((r - v).abs());
                }
            }
            assert!(
                max_err <= 1e-12 * max_ref,
                "kb={kb}: err {max_err:e} vs max {max_ref:e}"
            );
        }
    }

    #[test]
    fn static_and_high_frequency_limits() {
        let model = two_mode(1e-5);
        let tf = PassTransfer::new(&model);
        let frac = model.static_force_fraction();
        // A(0) = 1 - K_b (frac - 1); the example model is physical to ~1e-5.
        let a0 = tf.eval(Complex64::new(0.0, 0.0), 1.0);
        assert!((a0.re - (1.0 + 1e-5 * (1.0 - frac))).abs() < 1e-15);
        let big = tf.eval(Complex64::new(0.0, 1e9), 1.0);
        assert!((big - Complex64::new(tf.alpha(), 0.0)).norm() < 1e-12);
    }

    #[test]
    fn independent_form_equals_exact_for_one_mode() {
        let mut model = two_mode(1e-4);
        model.modes.truncate(1);
        let tf = PassTransfer::new(&model);
        for f in linear_grid(100.0, 600.0, 501) {
            let e = tf.log_gain(TAU * f, 1.0);
            let i = tf.log_gain_independent(TAU * f, 1.0);
            assert!((e - i).abs() < 1e-15 + 1e-12 * e.abs(), "{f}: {e} {i}");
        }
    }

    #[test]
    fn poles_are_zeros_of_the_denominator() {
        let model = two_mode(1e-5);
        let tf = PassTransfer::new(&model);
        for a in [0.8, 1.0, 1.3] {
            for (k, p) in tf.poles(a).into_iter().enumerate() {
                let m = &model.modes[k / 2];
                let w = m.angular_frequency();
                let d = a * a * p * p + 2.0 * m.damping_ratio * w * a * p + w * w;
                assert!(d.norm() < 1e-9 * w * w, "{d}");
            }
        }
    }

    /// The example model written as its own sections (b1 = 0, b0 = K_ci,
    /// a1 = 2 zeta w, a0 = w^2) gives the same ln|A| as eq (8) on the
    /// modes, to 1e-9 of the largest |ln A| over 1-8000 Hz and three speed
    /// ratios (the section form is evaluated without the resonance-careful
    /// real part), the same poles, and a band refusal outside its band.
    #[test]
    fn the_section_form_of_a_modal_model_gives_the_same_transfer() {
        let model = two_mode(1e-5);
        let mut fitted = model.clone();
        fitted.fit_sections = model.sections();
        fitted.modes.clear();
        // (Not validated: the example model's D(0) is 1 + 2.7e-5 only.)
        fitted.fit_band_hz = Some([1.0, 9000.0]);
        let (a, b) = (PassTransfer::new(&model), PassTransfer::new(&fitted));
        let mut max: f64 = 0.0;
        let mut err: f64 = 0.0;
        for f in linear_grid(1.0, 8000.0, 4001) {
            for r in [0.9, 1.0, 1.07] {
                let x = a.log_gain(TAU * f, r);
                max = max.max(x.abs());
                err = err.max((x - b.log_gain(TAU * f, r)).abs());
                let (ia, ib) = (
                    a.log_gain_independent(TAU * f, r),
                    b.log_gain_independent(TAU * f, r),
                );
                err = err.max((ia - ib).abs());
            }
        }
        assert!(err <= 1e-9 * max, "{err:e} vs {max:e}");
        let bp = b.poles(1.1);
        assert_eq!(bp.len(), a.poles(1.1).len());
        for p in a.poles(1.1) {
            let near = bp
                .iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(near <= 1e-9 * p.norm(), "{p}");
        }
        assert!(b.check_band([2.0, 8000.0], [0.9, 1.1]).is_ok());
        assert!(b.check_band([2.0, 8500.0], [0.9, 1.1]).is_err());
        assert!(b.check_band([1.05, 8000.0], [0.9, 1.1]).is_err());
        assert!(a.check_band([0.0, 1e9], [0.1, 10.0]).is_ok());
    }

    /// With a Hertz filter, ln|A| = ln|1 + H(k)^2 w| (w the unfiltered
    /// increment), H(k) = 3 (sin u - u cos u) / u^3, u = k a, by hand.
    #[test]
    fn the_models_filter_multiplies_the_increment_by_h_squared() {
        let model = two_mode(1e-5);
        let mut filtered = model.clone();
        filtered.contact_filter = Some(crate::modal::FilterKind::Hertz);
        filtered.contact_semi_axis = Some(6e-3);
        filtered.validate().unwrap();
        let (a, b) = (PassTransfer::new(&model), PassTransfer::new(&filtered));
        for f in [50.0, 298.0, 1000.0, 3000.0] {
            let w = TAU * f;
            let u = w / model.mean_speed * 6e-3;
            let h = 3.0 * (u.sin() - u * u.cos()) / (u * u * u);
            let want = log_abs_one_plus(a.increment_at(w, 1.0) * (h * h));
            let got = b.log_gain(w, 1.0);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{f}: {got} {want}"
            );
        }
    }

    proptest! {
        /// Speed scaling A(i w; a) = A(i a w; 1) and the pass product, eq (10).
        #[test]
        fn speed_scaling_and_product(f in 10.0f64..3000.0, a in 0.5f64..1.5, b in 0.5f64..1.5) {
            let tf = PassTransfer::new(&two_mode(3e-5));
            let w = TAU * f;
            let lhs = tf.log_gain(w, a);
            let rhs = tf.log_gain(a * w, 1.0);
            prop_assert!((lhs - rhs).abs() <= 1e-13 * lhs.abs().max(1e-9));
            let s = Complex64::new(0.0, w);
            let prod = tf.eval(s, a) * tf.eval(s, b);
            let logprod = prod.norm().ln();
            let sum = tf.log_gain_of_passes(w, &[a, b]);
            prop_assert!((logprod - sum).abs() < 1e-12);
        }
    }
}
