//! Rational fits of frequency responses by relaxed vector fitting: the
//! fitted modal model of a pass transfer's dynamic part D(s) on a real
//! track, for the time domain (poles for the simulator and the residues).
//!
//! # The model
//!
//! A strictly proper rational function of s = i w (rad/s) with stable
//! poles, as real sections ([`RationalFit`]):
//!
//! ```text
//! F(s) = sum_j (b1_j s + b0_j) / (s^2 + a1_j s + a0_j) + sum_l r_l / (s + p_l)     (F1)
//! ```
//!
//! one second-order section per complex-conjugate pole pair, one
//! first-order section per real pole; a1, a0, p > 0 (stable). Strictly
//! proper: F(inf) = 0 (for the pass transfer, A(inf) = 1 + K_b).
//!
//! # The algorithm
//!
//! Relaxed vector fitting (Gustavsen & Semlyen, IEEE Trans. Power Delivery
//! 14(3), 1999; the relaxed non-triviality condition of Gustavsen, ibid.
//! 21(3), 2006), written for this crate in real arithmetic:
//!
//! 1. Frequencies are normalised, s' = s / w0 with w0 = 2 pi f_max.
//!    Starting poles: lightly damped pairs (-0.01 + i) beta spread
//!    logarithmically over the band.
//! 2. Each pole set {a_n} has a real basis (F2): 1/(s - a) for a real
//!    pole; 1/(s - a) + 1/(s - a*) and i/(s - a) - i/(s - a*) for a pair,
//!    so that a pair's residue c1 + i c2 has real unknowns c1, c2.
//! 3. Pole relocation (F3): with sigma(s) = sum c~_n phi_n(s) + d~, solve
//!    the linear least-squares problem
//!    sum c_n phi_n(s_k) - f_k (sum c~_n phi_n(s_k) + d~) ~ 0 (real and
//!    imaginary parts as rows) together with the relaxed non-triviality row
//!    Re sum_k sigma(s_k) = K (weighted by ||f||_2 / K). |d~| below 1e-8 is
//!    clamped to 1e-8.
//! 4. New poles (F4): the zeros of sigma, the eigenvalues of
//!    A - b c~^T / d~ (A block-diagonal: a, or [[Re a, Im a], [-Im a, Re a]]
//!    with b = [2, 0] for a pair). Unstable poles are flipped:
//!    a -> -|Re a| + i Im a. Real eigenvalues give real poles; complex ones
//!    come in exact conjugate pairs (real Schur form).
//! 5. Residues (F5): for the fixed poles, the linear least squares
//!    sum c_n phi_n(s_k) ~ f_k. With [`FitOptions::unit_dc`], subject to
//!    F(0) = 1 (F6): the constraint sum_n c_n phi_n(0) = 1 is linear in c,
//!    so one unknown (the one with the largest |phi_n(0)|) is eliminated
//!    and the reduced problem solved unconstrained (a constrained least
//!    squares: the fit is the best one among those with F(0) = 1). After
//!    the conversion to sections, the largest term's constant is corrected
//!    by the rounding left (at most a few units in the last place), so that
//!    [`RationalFit::dc_value`] is 1 to rounding.
//! 6. Steps 3-5 repeat until the error meets the tolerance, or stops
//!    improving (by 1 % in 3 iterations), or after
//!    [`FitOptions::max_iterations`].
//! 7. Where the best relocated poles miss the tolerance, they are tried
//!    again together with a fixed comb of [`FitOptions::comb_poles`] real
//!    poles spaced logarithmically from f_min / 10 to 10 f_max, the
//!    residues by Lawson's iteratively reweighted least squares
//!    ([`FitOptions::lawson_iterations`] passes; each multiplies the weight
//!    w_k^2 of sample k by its error, which drives the least-squares fit
//!    towards the minimax one; the best pass is kept). Why: data with a
//!    constant (hysteretic) loss factor, as the track models have, are
//!    not exactly causal; the flipped poles of step 4 cannot follow their
//!    non-causal part, and the stable fit levels off (at about 1.8e-3 of
//!    max |1 - D| for the example discrete track, order 20-40). The comb's
//!    real poles, inside and one decade beyond the band, are the relaxation
//!    mechanisms of a causal constant-Q material (a generalised Maxwell
//!    model) and take up that part: the example track then meets 1e-3
//!    (docs/model.md, "The fitted model").
//!
//! All least-squares problems use Householder QR with column pivoting on
//! unit-norm columns; the eigenvalues come from balancing, Hessenberg
//! reduction and Francis double-shift QR (all in `numeric/linalg.rs`).
//!
//! # The order
//!
//! Orders 2, 4, 6, 8, 10, then 14, 18, 22, ... (and `max_order` itself
//! where the step would pass it) are tried in turn; each starts from the
//! previous order's poles plus pairs (-0.01 + i) w_worst at the samples of
//! the largest error (one pair placed at a time). The comb of step 7 adds
//! its [`FitOptions::comb_poles`] to the order of the fit it is tried on,
//! and is tried only where the total stays within `max_order`. The first fit whose error meets
//! [`FitOptions::tolerance`] is returned; if none does up to
//! [`FitOptions::max_order`], the fit is refused ([`Error::Accuracy`]) with
//! the best error reached and its order.
//!
//! # The error
//!
//! max_k |F_fit(s_k) - f_k| / scale over the samples (complex: the phase
//! counts), the scale max_k |1 - f_k| by default (the issue's measure for
//! D(s) with D(0) = 1), or max_k |f_k| ([`ErrorScale`]).
//!
//! # Example
//! A two-mode function and a real pole, recovered from 200 samples (orders
//! 2, 4 and then `max_order` = 5 are tried):
//! ```
//! use corrugation::fit::{FitOptions, ErrorScale, vector_fit};
//! use num_complex::Complex64;
//! let f_hz: Vec<f64> = (0..200).map(|k| 10.0 * 100f64.powf(k as f64 / 199.0)).collect();
//! let w1 = std::f64::consts::TAU * 50.0;
//! let w2 = std::f64::consts::TAU * 400.0;
//! let exact = |s: Complex64| {
//!     w1 * w1 / (s * s + 0.1 * w1 * s + w1 * w1) + 0.5 * w2 * s / (s * s + 0.04 * w2 * s + w2 * w2)
//!         + 300.0 / (s + 2000.0)
//! };
//! let data: Vec<Complex64> = f_hz
//!     .iter()
//!     .map(|&f| exact(Complex64::new(0.0, std::f64::consts::TAU * f)))
//!     .collect();
//! let options = FitOptions {
//!     tolerance: 1e-10,
//!     max_order: 5,
//!     error_scale: ErrorScale::MaxData,
//!     ..FitOptions::default()
//! };
//! let fit = vector_fit(&f_hz, &data, &options).unwrap();
//! assert_eq!(fit.order(), 5);
//! assert!(fit.error < 1e-10);
//! assert!((fit.eval_hz(123.4) - exact(Complex64::new(0.0, std::f64::consts::TAU * 123.4))).norm() < 1e-9);
//! ```

use num_complex::Complex64;

use crate::error::require_positive;
use crate::{Error, Result};

mod rational;
mod vf;

pub use crate::sections::Section;
pub use rational::RationalFit;
use vf::Pole;

/// What the fit error is divided by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorScale {
    /// max |1 - f| over the samples: the issue's measure for D(s), D(0) = 1.
    #[default]
    DistanceFromOne,
    /// max |f| over the samples: a relative error for any function.
    MaxData,
}

/// Options of [`vector_fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The error to meet (see [`ErrorScale`]); default 1e-3.
    pub tolerance: f64,
    /// The largest order (number of poles) tried; default 40.
    pub max_order: usize,
    /// Constrain the fit to F(0) = 1 exactly (eq (F6)); default off.
    pub unit_dc: bool,
    /// Pole relocations per order at most; default 30.
    pub max_iterations: usize,
    /// What the error is divided by; default max |1 - f|.
    pub error_scale: ErrorScale,
    /// Real poles of the fixed comb (step 7 of the module documentation)
    /// tried beside the relocated poles where these alone miss the
    /// tolerance; default 8; 0 turns the step off. They count in the order.
    pub comb_poles: usize,
    /// Reweighting passes of the comb's residue solve (Lawson's iteration
    /// towards the minimax error); default 8.
    pub lawson_iterations: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            tolerance: 1e-3,
            max_order: 40,
            unit_dc: false,
            max_iterations: 30,
            error_scale: ErrorScale::DistanceFromOne,
            comb_poles: 8,
            lawson_iterations: 8,
        }
    }
}

/// The fastest pole a fit places, Hz: just below the bound of a model
/// file's loader, [`crate::modal::MAX_FREQUENCY_HZ`] (by 1e-6 of it, so
/// that the rounding of the sections' coefficients stays inside).
pub const POLE_LIMIT_HZ: f64 = crate::modal::MAX_FREQUENCY_HZ * (1.0 - 1e-6);

/// The largest `max_order` accepted.
pub const MAX_ORDER: usize = 200;

/// Fits `values` (F(i 2 pi f_k) at `frequencies_hz`, Hz, strictly
/// increasing, >= 0) with the strictly proper rational function (F1) of
/// the lowest order that meets `options.tolerance`, by relaxed vector
/// fitting (see the module documentation for the algorithm, the order
/// search and the error).
///
/// Refuses bad input ([`Error::InvalidParameter`]: lengths, order, samples,
/// tolerance) and a fit that misses the tolerance at every order up to
/// `max_order` ([`Error::Accuracy`], with the best error reached and its
/// order).
///
/// # Example
/// D(s) = w^2 / (s^2 + 2 zeta w s + w^2) has D(0) = 1; fitted with the
/// constraint, the fit is 1 at s = 0 to rounding.
/// ```
/// use corrugation::fit::{FitOptions, vector_fit};
/// use num_complex::Complex64;
/// let w = std::f64::consts::TAU * 100.0;
/// let f_hz: Vec<f64> = (1..=100).map(|k| 5.0 * k as f64).collect();
/// let d: Vec<Complex64> = f_hz
///     .iter()
///     .map(|&f| {
///         let s = Complex64::new(0.0, std::f64::consts::TAU * f);
///         w * w / (s * s + 0.1 * w * s + w * w)
///     })
///     .collect();
/// let options = FitOptions { unit_dc: true, ..FitOptions::default() };
/// let fit = vector_fit(&f_hz, &d, &options).unwrap();
/// assert_eq!(fit.order(), 2);
/// assert!(fit.error < 1e-12);
/// assert!((fit.dc_value() - 1.0).abs() <= 4.0 * f64::EPSILON);
/// assert_eq!(fit.band_hz, [5.0, 500.0]);
/// ```
pub fn vector_fit(
    frequencies_hz: &[f64],
    values: &[Complex64],
    options: &FitOptions,
) -> Result<RationalFit> {
    let scale = validate(frequencies_hz, values, options)?;
    let w0 = std::f64::consts::TAU * frequencies_hz[frequencies_hz.len() - 1];
    let s: Vec<Complex64> = frequencies_hz
        .iter()
        .map(|&f| Complex64::new(0.0, std::f64::consts::TAU * f / w0))
        .collect();
    let band = [frequencies_hz[0], frequencies_hz[frequencies_hz.len() - 1]];
    let problem = Problem {
        s: &s,
        f: values,
        scale,
        w0,
        band,
        options,
        out_of_bounds: std::cell::Cell::new(false),
    };
    let mut order = options.max_order.min(2);
    let mut poles = vf::starting_poles(order, s[0].im, 1.0);
    let mut best: Option<(f64, usize)> = None;
    loop {
        let fitted = problem.iterate(poles)?;
        if let Some(fit) = problem.accept(&fitted)? {
            return Ok(fit);
        }
        // The best error among the fits refused for missing the tolerance
        // (one that met it was refused for its bounds, told apart below).
        let missed = |e: f64| e > options.tolerance || e.is_nan();
        if missed(fitted.error) && best.is_none_or(|(e, _)| fitted.error < e) {
            best = Some((fitted.error, order));
        }
        if let Some(combed) = problem.with_comb(&fitted) {
            if let Some(fit) = problem.accept(&combed)? {
                return Ok(fit);
            }
            if missed(combed.error) && best.is_none_or(|(e, _)| combed.error < e) {
                best = Some((combed.error, vf::columns(&combed.poles)));
            }
        }
        if order >= options.max_order {
            break;
        }
        let step = if order < 10 { 2 } else { 4 };
        let next = (order + step).min(options.max_order);
        poles = problem.grow(&fitted, next - order);
        order = next;
    }
    let (error, at) = best.unwrap_or((f64::INFINITY, order));
    let bounds = if problem.out_of_bounds.get() {
        format!(
            "; fits that met it had a pole above {} Hz or a damping ratio above {}, which a \
             model file refuses (a lower fmax keeps the poles lower)",
            crate::modal::MAX_FREQUENCY_HZ,
            crate::modal::MAX_DAMPING_RATIO
        )
    } else {
        String::new()
    };
    Err(Error::Accuracy {
        reason: format!(
            "vector fit: error {error:.3e} (best, at order {at}) misses the tolerance {:e} \
             at every order up to max_order = {} with every pole within a model file's \
             bounds{bounds}",
            options.tolerance, options.max_order
        ),
    })
}

/// Checks the input; returns the error scale.
fn validate(frequencies_hz: &[f64], values: &[Complex64], options: &FitOptions) -> Result<f64> {
    require_positive("tolerance", options.tolerance)?;
    // A tolerance of 10 accepts any fit: refused, whatever the front end
    // allows (crate::plausible::FIT_TOLERANCE, 1e-12 to 0.1).
    let range = &crate::plausible::FIT_TOLERANCE;
    if !range.contains(options.tolerance) {
        return Err(Error::invalid(
            "tolerance",
            options.tolerance,
            range.reason(options.tolerance),
        ));
    }
    if options.max_order == 0 || options.max_order > MAX_ORDER {
        return Err(Error::invalid(
            "max_order",
            options.max_order,
            format!("must be 1 to {MAX_ORDER}"),
        ));
    }
    if options.max_iterations == 0 {
        return Err(Error::invalid("max_iterations", 0, "must be >= 1"));
    }
    if frequencies_hz.len() != values.len() {
        return Err(Error::invalid(
            "values",
            values.len(),
            format!("needs one value per frequency ({})", frequencies_hz.len()),
        ));
    }
    if frequencies_hz.len() <= options.max_order {
        return Err(Error::invalid(
            "max_order",
            options.max_order,
            format!(
                "needs more samples than poles ({} samples)",
                frequencies_hz.len()
            ),
        ));
    }
    for (k, &f) in frequencies_hz.iter().enumerate() {
        let field = format!("frequencies_hz[{k}]");
        crate::error::require_finite(&field, f)?;
        if f < 0.0 || (k > 0 && f <= frequencies_hz[k - 1]) {
            return Err(Error::invalid(
                field,
                f,
                "must be >= 0 and strictly increasing",
            ));
        }
    }
    for (k, v) in values.iter().enumerate() {
        if !(v.re.is_finite() && v.im.is_finite()) {
            return Err(Error::invalid(format!("values[{k}]"), v, "must be finite"));
        }
    }
    let scale = match options.error_scale {
        ErrorScale::DistanceFromOne => values.iter().map(|v| (1.0 - v).norm()).fold(0.0, f64::max),
        ErrorScale::MaxData => values.iter().map(|v| v.norm()).fold(0.0, f64::max),
    };
    if scale == 0.0 {
        return Err(Error::invalid("values", "(all)", "the error scale is zero"));
    }
    Ok(scale)
}

/// The normalised data and what the fit needs from the options.
struct Problem<'a> {
    s: &'a [Complex64],
    f: &'a [Complex64],
    scale: f64,
    w0: f64,
    band: [f64; 2],
    options: &'a FitOptions,
    /// Set where a fit met the tolerance with a section outside the
    /// bounds of a model file ([`Section::within_model_bounds`]).
    out_of_bounds: std::cell::Cell<bool>,
}

/// A fit at one order in normalised form.
struct Fitted {
    poles: Vec<Pole>,
    coefficients: Vec<f64>,
    error: f64,
    worst: usize,
}

impl Problem<'_> {
    /// Residues and error for fixed poles.
    fn residues(&self, poles: Vec<Pole>) -> Fitted {
        let table = vf::basis_table(&poles, self.s);
        self.residues_on(poles, &table)
    }

    /// [`Problem::residues`] given the poles' basis at the samples
    /// (`vf::basis_table`).
    fn residues_on(&self, poles: Vec<Pole>, table: &[Complex64]) -> Fitted {
        let c = vf::residues(&poles, table, self.f, self.options.unit_dc, None);
        let (mut error, mut worst) = (0.0, 0);
        let rows = table.chunks_exact(vf::columns(&poles).max(1));
        for (k, (phi, &f)) in rows.zip(self.f).enumerate() {
            let e = (vf::evaluate_basis(phi, &c) - f).norm();
            if e > error || e.is_nan() {
                (error, worst) = (e, k);
            }
        }
        Fitted {
            poles,
            coefficients: c,
            error: error / self.scale,
            worst,
        }
    }

    /// Pole relocation to convergence (steps 3-6 of the module docs): the
    /// best iterate.
    fn iterate(&self, mut poles: Vec<Pole>) -> Result<Fitted> {
        let mut best: Option<Fitted> = None;
        let mut stalled = 0;
        // The basis of the current poles, relocated from and then fitted on.
        let mut table = vf::basis_table(&poles, self.s);
        for _ in 0..self.options.max_iterations {
            poles = vf::relocate(&poles, &table, self.f)?
                .into_iter()
                .map(|p| self.bounded(p))
                .collect();
            table = vf::basis_table(&poles, self.s);
            let fitted = self.residues_on(poles.clone(), &table);
            let done = fitted.error <= self.options.tolerance;
            match &best {
                Some(b) if fitted.error.is_nan() || fitted.error >= 0.99 * b.error => {
                    stalled += 1;
                    if fitted.error < b.error {
                        best = Some(fitted);
                    }
                }
                _ => {
                    stalled = 0;
                    best = Some(fitted);
                }
            }
            if done || stalled >= 3 {
                break;
            }
        }
        best.ok_or_else(|| Error::invalid("max_iterations", 0, "must be >= 1"))
    }

    /// A relocated pole held to the loader's bound of a model file,
    /// |a| <= 2 pi [`POLE_LIMIT_HZ`] (normalised by w0): a
    /// faster pole is moved onto that radius (a pair keeps its damping
    /// ratio), as an unstable one is flipped, and the next relocation goes
    /// on from there.
    fn bounded(&self, pole: Pole) -> Pole {
        let cap = std::f64::consts::TAU * POLE_LIMIT_HZ / self.w0;
        match pole {
            Pole::Real(a) => Pole::Real(a.max(-cap)),
            Pole::Pair(a) if a.norm() > cap => Pole::Pair(a * (cap / a.norm())),
            other => other,
        }
    }

    /// The fit in sections if it meets the tolerance (error recomputed on
    /// the sections, after the F(0) = 1 correction).
    fn accept(&self, fitted: &Fitted) -> Result<Option<RationalFit>> {
        if fitted.error.is_nan() || fitted.error > self.options.tolerance {
            return Ok(None);
        }
        let mut sections = vf::to_sections(&fitted.poles, &fitted.coefficients, self.w0);
        if self.options.unit_dc {
            correct_dc(&mut sections);
        }
        let mut fit = RationalFit {
            band_hz: self.band,
            error: 0.0,
            sections,
        };
        let w0 = self.w0;
        let error = self
            .s
            .iter()
            .zip(self.f)
            .map(|(s, f)| (fit.eval(s * w0) - f).norm())
            .fold(0.0, f64::max)
            / self.scale;
        fit.error = error;
        if error.is_nan() || error > self.options.tolerance || fit.validate().is_err() {
            return Ok(None);
        }
        if !fit.sections.iter().all(Section::within_model_bounds) {
            self.out_of_bounds.set(true);
            return Ok(None);
        }
        Ok(Some(fit))
    }

    /// The next order's starting poles: these poles plus `more / 2` pairs
    /// (and a real pole where `more` is odd) at the samples of the largest
    /// errors, each placed and the residues refitted in turn.
    fn grow(&self, fitted: &Fitted, more: usize) -> Vec<Pole> {
        let mut poles = fitted.poles.clone();
        let mut worst = fitted.worst;
        for added in 0..more.div_ceil(2) {
            let beta = self.s[worst].im.max(1e-3);
            if 2 * added + 2 <= more {
                poles.push(Pole::Pair(Complex64::new(-0.01 * beta, beta)));
            } else {
                poles.push(Pole::Real(-beta));
            }
            if 2 * added + 2 < more {
                worst = self.residues(poles.clone()).worst;
            }
        }
        poles
    }

    /// Step 7 of the module documentation: the relocated poles plus the
    /// fixed comb of real poles, residues by Lawson-reweighted least
    /// squares (the weights w_k^2 multiplied by the error at sample k each
    /// pass), the best pass kept; `None` where the comb is off or would
    /// exceed `max_order`.
    fn with_comb(&self, fitted: &Fitted) -> Option<Fitted> {
        let comb = self.options.comb_poles;
        let n = vf::columns(&fitted.poles);
        if comb == 0 || n + comb > self.options.max_order || self.s.len() <= n + comb {
            return None;
        }
        let mut poles = fitted.poles.clone();
        // The comb's top, 10 f_max, held to the loader's bound on a pole.
        let top = (POLE_LIMIT_HZ / self.band[1]).min(10.0);
        poles.extend(vf::real_comb(comb, self.s[0].im, 0.1 * top));
        let mut weights = vec![1.0; self.s.len()];
        let mut best: Option<Fitted> = None;
        let table = vf::basis_table(&poles, self.s);
        for _ in 0..=self.options.lawson_iterations {
            let c = vf::residues(&poles, &table, self.f, self.options.unit_dc, Some(&weights));
            let errors = self.errors(&table, vf::columns(&poles), &c);
            let (worst, error) =
                errors
                    .iter()
                    .copied()
                    .enumerate()
                    .fold(
                        (0, 0.0),
                        |(k, e), (j, x)| if x > e || x.is_nan() { (j, x) } else { (k, e) },
                    );
            if error.is_nan() {
                break;
            }
            let exact = error == 0.0;
            if best.as_ref().is_none_or(|b| error < b.error) {
                best = Some(Fitted {
                    poles: poles.clone(),
                    coefficients: c,
                    error,
                    worst,
                });
            }
            if exact {
                break;
            }
            for (w, e) in weights.iter_mut().zip(&errors) {
                *w *= (e / error).sqrt();
            }
            let rms = (weights.iter().map(|w| w * w).sum::<f64>() / weights.len() as f64).sqrt();
            weights.iter_mut().for_each(|w| *w = (*w / rms).max(1e-6));
        }
        best
    }

    /// |F_fit(s_k) - f_k| / scale at every sample, from the basis `table`
    /// of `columns` functions per sample (`vf::basis_table`).
    fn errors(&self, table: &[Complex64], columns: usize, c: &[f64]) -> Vec<f64> {
        table
            .chunks_exact(columns.max(1))
            .zip(self.f)
            .map(|(phi, &f)| (vf::evaluate_basis(phi, c) - f).norm() / self.scale)
            .collect()
    }
}

/// Makes sum of the sections' F(0) equal 1 to rounding: the remainder
/// 1 - F(0) is added to the largest term's constant (b0 += e a0, or
/// r += e p), twice (the second pass takes the rounding of the first).
fn correct_dc(sections: &mut [Section]) {
    for _ in 0..2 {
        let dc: f64 = sections.iter().map(Section::dc).sum();
        let e = 1.0 - dc;
        let Some(big) = sections
            .iter_mut()
            .max_by(|x, y| x.dc().abs().total_cmp(&y.dc().abs()))
        else {
            return;
        };
        match big {
            Section::Second { b0, a0, .. } => *b0 += e * *a0,
            Section::First { r, p } => *r += e * *p,
        }
    }
}

/// The pass transfer's dynamic part D(i 2 pi f) = 1 - 1 / (1 + k_c G(i 2 pi f))
/// = k_c G / (1 + k_c G) (G = G_w + G_r, the filter left out: it is
/// spatial) of a transfer on receptances at `points` frequencies spaced
/// logarithmically over `band_hz` (Hz, 0 < lo < hi, points >= 2): the
/// samples [`fit_pass_dynamics`] fits. Returns (frequencies, D).
pub fn pass_dynamics_samples(
    transfer: &crate::pass::receptance::ReceptanceTransfer,
    band_hz: [f64; 2],
    points: usize,
) -> Result<(Vec<f64>, Vec<Complex64>)> {
    let [lo, hi] = band_hz;
    require_positive("fmin", lo)?;
    if !(hi > lo && hi.is_finite()) {
        return Err(Error::invalid(
            "fmax",
            hi,
            format!("must be finite and above fmin = {lo} Hz"),
        ));
    }
    if points < 2 {
        return Err(Error::invalid("points", points, "must be >= 2"));
    }
    let f: Vec<f64> = (0..points)
        .map(|k| {
            if k + 1 == points {
                hi
            } else {
                lo * (hi / lo).powf(k as f64 / (points - 1) as f64)
            }
        })
        .collect();
    let d = f
        .iter()
        .map(|&fk| 1.0 - transfer.compression(std::f64::consts::TAU * fk))
        .collect();
    Ok((f, d))
}

/// Fits D(s) = k_c G / (1 + k_c G) of a transfer on receptances over
/// `band_hz` (Hz, the wheel's temporal frequency) from `points`
/// logarithmically spaced samples ([`pass_dynamics_samples`]) by
/// [`vector_fit`] with D(0) = 1 (`options.unit_dc` is set): the sections of
/// a fitted model (docs/model.md, "The fitted model"). Refused
/// ([`Error::Accuracy`]) where the tolerance is missed at every order up to
/// `options.max_order`, with the best error and its order.
///
/// # Example
/// A rigid 350 kg wheel on a stiff one-layer chain (50 kg on 5e10 N/m) on
/// k_c = 1.25e9 N/m: D has two poles, fitted at order 4 at most.
/// ```
/// use corrugation::fit::{FitOptions, fit_pass_dynamics};
/// use corrugation::pass::filter::ContactFilter;
/// use corrugation::pass::receptance::*;
/// use corrugation::physical::Layer;
/// let rail = RailReceptance::Lumped(vec![Layer { mass: 50.0, stiffness: 5e10 }]);
/// let tf = ReceptanceTransfer::new(1e-7, 1.25e9, 22.0, ContactFilter::None,
///     WheelReceptance::Rigid { mass: 350.0 }, rail).unwrap();
/// let fit = fit_pass_dynamics(&tf, [20.0, 3000.0], 200, &FitOptions::default()).unwrap();
/// assert!(fit.order() <= 4 && fit.error <= 1e-3);
/// assert!((fit.dc_value() - 1.0).abs() < 1e-15);
/// ```
pub fn fit_pass_dynamics(
    transfer: &crate::pass::receptance::ReceptanceTransfer,
    band_hz: [f64; 2],
    points: usize,
    options: &FitOptions,
) -> Result<RationalFit> {
    let (f, d) = pass_dynamics_samples(transfer, band_hz, points)?;
    if let Some(k) = d
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(Error::invalid(
            "fmin/fmax",
            f[k],
            "the receptance has no value at this frequency (outside a measured band?)",
        ));
    }
    vector_fit(
        &f,
        &d,
        &FitOptions {
            unit_dc: true,
            ..*options
        },
    )
}
