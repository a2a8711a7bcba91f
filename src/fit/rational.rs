//! The fitted rational function as real-valued sections, and its TOML form.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::require_finite;
use crate::sections::{RawSection, Section};
use crate::{Error, Result};

/// A strictly proper rational function of s = i w as a sum of real
/// sections (eq (F1) of [`crate::fit`]),
///
/// ```text
/// F(s) = sum_j (b1_j s + b0_j) / (s^2 + a1_j s + a0_j) + sum_l r_l / (s + p_l)
/// ```
///
/// with the band it was fitted on and its fit error.
///
/// # TOML form
///
/// The form the model file will carry (keys in SI: Hz for the band, rad/s
/// powers for the coefficients); one `[[section]]` table per term, with the
/// keys `b1, b0, a1, a0` for a second-order section or `r, p` for a
/// first-order one (no other keys; every pole stable: a1, a0, p > 0):
///
/// ```toml
/// fit_band_hz = [20.0, 3000.0]   # the band of the fit, Hz (fmin, fmax)
/// fit_error = 4.2e-4             # max |F_fit - F| / (the scale of FitOptions)
///
/// [[section]]                    # (b1 s + b0) / (s^2 + a1 s + a0)
/// b1 = 120.0
/// b0 = 3.1e6
/// a1 = 40.0
/// a0 = 3.5e6
///
/// [[section]]                    # r / (s + p)
/// r = 15.0
/// p = 900.0
/// ```
///
/// # Example
/// A damped mode at 100 Hz and a real pole at 50 Hz, written and read back:
/// ```
/// use corrugation::fit::{RationalFit, Section};
/// let w = std::f64::consts::TAU * 100.0;
/// let fit = RationalFit {
///     band_hz: [1.0, 1000.0],
///     error: 0.0,
///     sections: vec![
///         Section::Second { b1: 0.0, b0: w * w, a1: 0.1 * w, a0: w * w },
///         Section::First { r: 10.0, p: 0.5 * w },
///     ],
/// };
/// // F(0) = 1 + 10 / (0.5 w) = 1.0318.
/// assert!((fit.eval(num_complex::Complex64::new(0.0, 0.0)).re - 1.031831).abs() < 1e-6);
/// let text = fit.to_toml_string();
/// assert!(text.contains("[[section]]"));
/// assert_eq!(RationalFit::from_toml_str(&text).unwrap(), fit);
/// assert_eq!(fit.order(), 3);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawFit", into = "RawFit")]
pub struct RationalFit {
    /// The band of frequencies the fit was made on, Hz: [lowest, highest]
    /// sample. The fit is an approximation only inside it.
    pub band_hz: [f64; 2],
    /// The fit error: max over the samples of |F_fit - F| divided by the
    /// scale chosen in [`crate::fit::FitOptions::error_scale`]
    /// (by default max |1 - F|).
    pub error: f64,
    /// The terms of eq (F1), second-order sections first.
    pub sections: Vec<Section>,
}

impl RationalFit {
    /// F(s) of eq (F1) at the complex frequency `s`, rad/s.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.sections.iter().map(|t| t.eval(s)).sum()
    }

    /// F(i 2 pi f) at the frequency `frequency_hz`, Hz.
    pub fn eval_hz(&self, frequency_hz: f64) -> Complex64 {
        self.eval(Complex64::new(0.0, std::f64::consts::TAU * frequency_hz))
    }

    /// F(0) = sum b0 / a0 + sum r / p, in real arithmetic.
    pub fn dc_value(&self) -> f64 {
        self.sections.iter().map(Section::dc).sum()
    }

    /// The number of poles (two per second-order section, one per
    /// first-order one).
    pub fn order(&self) -> usize {
        self.sections
            .iter()
            .map(|t| match t {
                Section::Second { .. } => 2,
                Section::First { .. } => 1,
            })
            .sum()
    }

    /// All poles, rad/s (each pair as two conjugates).
    pub fn poles(&self) -> Vec<Complex64> {
        self.sections.iter().flat_map(Section::poles).collect()
    }

    /// Checks the band (0 <= fmin < fmax, finite), the error (finite, >= 0),
    /// at least one section and every section (finite, stable), naming the
    /// field as the TOML key (`section[2].a0`).
    pub fn validate(&self) -> Result<()> {
        let [lo, hi] = self.band_hz;
        require_finite("fit_band_hz", lo)?;
        require_finite("fit_band_hz", hi)?;
        if !(lo >= 0.0 && hi > lo) {
            return Err(Error::invalid(
                "fit_band_hz",
                format!("[{lo}, {hi}]"),
                "must be [fmin, fmax] with 0 <= fmin < fmax",
            ));
        }
        require_finite("fit_error", self.error)?;
        if self.error < 0.0 {
            return Err(Error::invalid("fit_error", self.error, "must be >= 0"));
        }
        if self.sections.is_empty() {
            return Err(Error::invalid(
                "section",
                "[]",
                "needs at least one section",
            ));
        }
        for (i, t) in self.sections.iter().enumerate() {
            t.validate(i)?;
        }
        Ok(())
    }

    /// Parses and validates the TOML form (see the type's documentation).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::parse("rational fit TOML", e.to_string()))
    }

    /// The TOML form; numbers read back to the same doubles.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a rational fit always serialises")
    }
}

/// The serialised shape: scalars first, then the `[[section]]` tables.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFit {
    fit_band_hz: [f64; 2],
    fit_error: f64,
    section: Vec<RawSection>,
}

impl TryFrom<RawFit> for RationalFit {
    type Error = Error;

    fn try_from(raw: RawFit) -> Result<Self> {
        let sections = raw
            .section
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.into_section(i))
            .collect::<Result<Vec<_>>>()?;
        let fit = RationalFit {
            band_hz: raw.fit_band_hz,
            error: raw.fit_error,
            sections,
        };
        fit.validate()?;
        Ok(fit)
    }
}

impl From<RationalFit> for RawFit {
    fn from(fit: RationalFit) -> RawFit {
        let section = fit.sections.iter().map(|&t| RawSection::from(t)).collect();
        RawFit {
            fit_band_hz: fit.band_hz,
            fit_error: fit.error,
            section,
        }
    }
}
