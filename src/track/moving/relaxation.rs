//! The causal law (D2) of a track's loss, k (1 + i eta) (w / w_ref)^beta,
//! as a sum of relaxation (Maxwell) terms over a band, eq (MW15):
//!
//! ```text
//! F(s) ~ a_0 + sum_j a_j s / (s + p_j),   a_j >= 0, p_j > 0,
//! ```
//!
//! which a time-domain model carries as one internal variable per term
//! (`docs/model.md`, "Damping in the time domain"). Every a_j >= 0 makes
//! each term a spring in series with a dashpot (a Maxwell element) beside
//! the static spring a_0: a passive, causal law whose loss Im F(i w) =
//! sum_j a_j p_j w / (p_j^2 + w^2) is positive at every frequency. (D2)
//! itself is the Stieltjes integral sqrt(1 + eta^2) (sin(pi beta) / pi)
//! int_0^inf t^(beta - 1) s / (s + t) dt / w_ref^beta: a continuous
//! spectrum of such terms, which the fit samples.
//!
//! The poles are log-spaced from a [`POLE_MARGIN`]-th of the band's bottom
//! to [`POLE_MARGIN`] times its top; the weights are the non-negative least
//! squares (Lawson & Hanson, 1974) of the relative error at
//! [`FIT_POINTS`] log-spaced frequencies of the band; the pole count grows
//! from 1 until the largest relative error over a denser check grid
//! ([`CHECK_POINTS`]) is within the asked tolerance.

use num_complex::Complex64;

use crate::numeric::linalg::{Matrix, least_squares};
use crate::track::DampingLaw;
use crate::{Error, Result};

/// How far the poles reach past the band, each way (a factor).
pub const POLE_MARGIN: f64 = 8.0;

/// The frequencies the weights are fitted at.
pub const FIT_POINTS: usize = 120;

/// The frequencies the fit's error is measured at (log-spaced over the
/// band, its ends included).
pub const CHECK_POINTS: usize = 600;

/// The most relaxation terms a fit may take before it is refused.
pub const MAX_TERMS: usize = 24;

/// A fitted relaxation law F(s) = a_0 + sum_j a_j s / (s + p_j) (eq (MW15)).
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxationLaw {
    static_factor: f64,
    /// (p_j rad/s, a_j), a_j > 0 (terms fitted to 0 dropped).
    terms: Vec<(f64, f64)>,
    /// The largest |F_fit - F| / |F| over the check grid of the band.
    error: f64,
}

impl RelaxationLaw {
    /// The law of a part with `loss_factor` eta under `law` fitted over
    /// `band` = [w_lo, w_hi] (rad/s, 0 < w_lo < w_hi) to the relative
    /// `tolerance`: the fewest log-spaced poles whose non-negative weights
    /// bring the largest relative error over the band within it. Refused
    /// where 24 terms (`MAX_TERMS`) do not.
    ///
    /// # Example
    /// The ballast's loss factor of 1 under the causal law, 60 Hz - 3 kHz,
    /// to 1 %:
    /// ```
    /// use corrugation::track::DampingLaw;
    /// use corrugation::track::moving::RelaxationLaw;
    /// let law = DampingLaw::Causal { reference_hz: 100.0 };
    /// let tau = std::f64::consts::TAU;
    /// let fit = RelaxationLaw::fit(law, 1.0, [tau * 60.0, tau * 3000.0], 0.01).unwrap();
    /// assert!(fit.error() <= 0.01);
    /// let w = tau * 500.0;
    /// assert!((fit.factor(w) - law.factor(1.0, w)).norm() < 0.01 * law.factor(1.0, w).norm());
    /// ```
    pub fn fit(law: DampingLaw, loss_factor: f64, band: [f64; 2], tolerance: f64) -> Result<Self> {
        let [lo, hi] = band;
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(Error::invalid(
                "relaxation band (rad/s)",
                format!("[{lo}, {hi}]"),
                "must be 0 < low < high, finite",
            ));
        }
        if !(loss_factor.is_finite() && loss_factor >= 0.0) {
            return Err(Error::invalid(
                "loss factor",
                loss_factor,
                "must be finite and >= 0",
            ));
        }
        let mut last = f64::INFINITY;
        for count in 1..=MAX_TERMS {
            let fit = Self::fit_with(law, loss_factor, band, count);
            if fit.error <= tolerance {
                return Ok(fit);
            }
            last = fit.error;
        }
        Err(Error::invalid(
            "relaxation fit",
            format!("{last:.3e}"),
            format!(
                "{MAX_TERMS} relaxation terms do not follow the {} law of loss factor \
                 {loss_factor} over {:.1}-{:.1} Hz within {tolerance:e}",
                law.name(),
                lo / std::f64::consts::TAU,
                hi / std::f64::consts::TAU
            ),
        ))
    }

    /// The fit on `count` poles, its error measured.
    fn fit_with(law: DampingLaw, loss_factor: f64, [lo, hi]: [f64; 2], count: usize) -> Self {
        let (p_lo, p_hi) = (lo / POLE_MARGIN, hi * POLE_MARGIN);
        let poles: Vec<f64> = (0..count)
            .map(|j| match count {
                1 => (p_lo * p_hi).sqrt(),
                _ => p_lo * (p_hi / p_lo).powf(j as f64 / (count - 1) as f64),
            })
            .collect();
        let target = |w: f64| law.factor(loss_factor, w);
        let omegas = log_points(lo, hi, FIT_POINTS);
        let mut a = Matrix::zeros(2 * omegas.len(), count + 1);
        let mut b = vec![0.0; 2 * omegas.len()];
        for (i, &w) in omegas.iter().enumerate() {
            let f = target(w);
            let scale = 1.0 / f.norm();
            let s = Complex64::new(0.0, w);
            for c in 0..=count {
                let basis = if c == 0 {
                    Complex64::new(1.0, 0.0)
                } else {
                    s / (s + poles[c - 1])
                };
                a.data[c * a.rows + 2 * i] = scale * basis.re;
                a.data[c * a.rows + 2 * i + 1] = scale * basis.im;
            }
            b[2 * i] = scale * f.re;
            b[2 * i + 1] = scale * f.im;
        }
        let x = nonnegative_least_squares(&a, &b);
        let mut fit = RelaxationLaw {
            static_factor: x[0],
            terms: (poles.iter().zip(&x[1..]))
                .filter(|(_, a)| **a > 0.0)
                .map(|(&p, &a)| (p, a))
                .collect(),
            error: 0.0,
        };
        fit.error = log_points(lo, hi, CHECK_POINTS)
            .into_iter()
            .map(|w| (fit.factor(w) - target(w)).norm() / target(w).norm())
            .fold(0.0, f64::max);
        fit
    }

    /// F(i w) (eq (MW15)) at `omega` rad/s.
    pub fn factor(&self, omega: f64) -> Complex64 {
        let s = Complex64::new(0.0, omega);
        let mut f = Complex64::new(self.static_factor, 0.0);
        for &(p, a) in &self.terms {
            f += a * s / (s + p);
        }
        f
    }

    /// a_0 = F(0), the static factor.
    pub fn static_factor(&self) -> f64 {
        self.static_factor
    }

    /// The terms (p_j rad/s, a_j), every a_j > 0.
    pub fn terms(&self) -> &[(f64, f64)] {
        &self.terms
    }

    /// The largest relative error of the fit over the band.
    pub fn error(&self) -> f64 {
        self.error
    }
}

/// `n` log-spaced points from `lo` to `hi`, both included.
fn log_points(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// min ||A x - b||_2 subject to x >= 0 (Lawson & Hanson's active set
/// method, ch. 23): columns enter the passive set by the largest gradient
/// and leave where the unconstrained step would turn them negative. The
/// tolerance on the gradient is relative to ||A^T b||; at most 3 n outer
/// iterations (then the last feasible x).
fn nonnegative_least_squares(a: &Matrix, b: &[f64]) -> Vec<f64> {
    let n = a.cols;
    let mut x = vec![0.0; n];
    let mut passive = vec![false; n];
    let gradient = |x: &[f64]| -> Vec<f64> {
        let mut r = b.to_vec();
        for (c, &xc) in x.iter().enumerate() {
            for (ri, ai) in r.iter_mut().zip(a.col(c)) {
                *ri -= ai * xc;
            }
        }
        (0..n)
            .map(|c| a.col(c).iter().zip(&r).map(|(p, q)| p * q).sum())
            .collect()
    };
    let tolerance = 1e-12 * gradient(&x).iter().fold(0.0f64, |m, g| m.max(g.abs()));
    for _ in 0..3 * n {
        let w = gradient(&x);
        let entering = (0..n)
            .filter(|&c| !passive[c] && w[c] > tolerance)
            .max_by(|&p, &q| w[p].total_cmp(&w[q]));
        let Some(c) = entering else { break };
        passive[c] = true;
        loop {
            let z = passive_solution(a, b, &passive);
            if (0..n).all(|c| !passive[c] || z[c] > 0.0) {
                x = z;
                break;
            }
            // Step from x toward z as far as every passive unknown stays >= 0.
            let alpha = (0..n)
                .filter(|&c| passive[c] && z[c] <= 0.0)
                .map(|c| x[c] / (x[c] - z[c]))
                .fold(1.0f64, f64::min);
            for c in 0..n {
                x[c] += alpha * (z[c] - x[c]);
                if passive[c] && x[c] <= 1e-300 {
                    passive[c] = false;
                    x[c] = 0.0;
                }
            }
        }
    }
    x
}

/// The unconstrained least squares on the passive columns (0 elsewhere).
fn passive_solution(a: &Matrix, b: &[f64], passive: &[bool]) -> Vec<f64> {
    let cols: Vec<usize> = (0..a.cols).filter(|&c| passive[c]).collect();
    let mut sub = Matrix::zeros(a.rows, cols.len());
    for (k, &c) in cols.iter().enumerate() {
        sub.col_mut(k).copy_from_slice(a.col(c));
    }
    let y = least_squares(sub, b.to_vec());
    let mut z = vec![0.0; a.cols];
    for (k, &c) in cols.iter().enumerate() {
        z[c] = y[k];
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    const TAU: f64 = std::f64::consts::TAU;

    /// The example track's three loss factors over the study's band: each
    /// fit within its tolerance on a grid ten times denser than the one it
    /// was measured on, every weight positive, and the loss positive at
    /// every frequency (passivity), far outside the band too.
    #[test]
    fn fits_follow_the_causal_law_and_are_passive() {
        let law = DampingLaw::Causal {
            reference_hz: 100.0,
        };
        let band = [TAU * 67.5, TAU * 3256.0];
        for (eta, tol) in [(0.02, 1e-3), (0.25, 5e-3), (1.0, 5e-3)] {
            let fit = RelaxationLaw::fit(law, eta, band, tol).unwrap();
            let dense = log_points(band[0], band[1], 6000);
            let worst = dense
                .iter()
                .map(|&w| (fit.factor(w) - law.factor(eta, w)).norm() / law.factor(eta, w).norm())
                .fold(0.0, f64::max);
            println!(
                "eta {eta}: {} terms, a0 {:.4}, error {:.2e} (dense {worst:.2e})",
                fit.terms().len(),
                fit.static_factor(),
                fit.error()
            );
            assert!(worst <= 1.05 * tol, "eta {eta}: {worst}");
            assert!(fit.terms().iter().all(|&(p, a)| p > 0.0 && a > 0.0));
            assert!(fit.static_factor() >= 0.0);
            for w in log_points(1e-3, 1e9, 200) {
                assert!(fit.factor(w).im > 0.0, "eta {eta} w {w}");
            }
        }
    }

    /// The hysteretic law is not causal: its constant modulus with a
    /// constant phase has no relaxation fit over three decades, not even
    /// to 10 % (refused, naming the law and the best error; measured 0.67
    /// with 24 terms for a loss factor of 1), where the causal law of the
    /// same loss factor is followed to 1e-3.
    #[test]
    fn the_hysteretic_law_has_no_close_fit() {
        let band = [TAU * 10.0, TAU * 10000.0];
        let err = RelaxationLaw::fit(DampingLaw::Hysteretic, 1.0, band, 0.1).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("hysteretic"), "{text}");
        let best: f64 = text
            .split(" = ")
            .nth(1)
            .unwrap()
            .split(':')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        println!("the hysteretic law's best fit: {best:.3}");
        assert!(best > 0.1, "{text}");
        let causal = DampingLaw::Causal {
            reference_hz: 100.0,
        };
        assert!(RelaxationLaw::fit(causal, 1.0, band, 1e-3).is_ok());
    }

    /// Non-negative least squares against brute force on a small problem:
    /// every subset of active constraints solved, the best feasible one.
    #[test]
    fn nonnegative_least_squares_is_the_best_feasible_subset() {
        let mut a = Matrix::zeros(6, 3);
        let vals = [
            1.0, 0.2, -0.4, 0.7, 0.1, 0.3, 0.5, -1.0, 0.8, 0.2, 0.9, -0.3, 0.3, 0.3, 1.1, -0.6,
            0.4, 0.2,
        ];
        a.data.copy_from_slice(&vals);
        let b = [1.0, -2.0, 0.5, 0.3, -0.7, 1.2];
        let x = nonnegative_least_squares(&a, &b);
        let residual = |x: &[f64]| -> f64 {
            (0..6)
                .map(|r| {
                    let v: f64 = (0..3).map(|c| a.data[c * 6 + r] * x[c]).sum();
                    (v - b[r]).powi(2)
                })
                .sum()
        };
        let mut best = f64::INFINITY;
        for mask in 0..8usize {
            let passive: Vec<bool> = (0..3).map(|c| mask >> c & 1 == 1).collect();
            let z = passive_solution(&a, &b, &passive);
            if z.iter().all(|v| *v >= 0.0) {
                best = best.min(residual(&z));
            }
        }
        assert!(x.iter().all(|v| *v >= 0.0));
        assert!(
            (residual(&x) - best).abs() <= 1e-12 * best.max(1.0),
            "{x:?}"
        );
    }
}
