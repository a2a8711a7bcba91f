//! The fitted rational function as real-valued sections, and its TOML form.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::require_finite;
use crate::{Error, Result};

/// One real-valued term of a [`RationalFit`], in s (rad/s). Serialised as
/// a `[[section]]` table with the keys `b1, b0, a1, a0` or `r, p`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSection", into = "RawSection")]
pub enum Section {
    /// (b1 s + b0) / (s^2 + a1 s + a0): a complex-conjugate pole pair
    /// (or any stable pair: a1 > 0, a0 > 0). b1 in 1/s, b0 and a0 in
    /// 1/s^2, a1 in 1/s (for a dimensionless fitted function).
    Second {
        /// Numerator coefficient of s.
        b1: f64,
        /// Numerator constant.
        b0: f64,
        /// Denominator coefficient of s (2 zeta w_n > 0).
        a1: f64,
        /// Denominator constant (w_n^2 > 0).
        a0: f64,
    },
    /// r / (s + p): a real pole at s = -p, p > 0; r and p in 1/s.
    First {
        /// The residue.
        r: f64,
        /// Minus the pole, > 0.
        p: f64,
    },
}

impl Section {
    /// The section's value at the complex frequency `s` (rad/s).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        match *self {
            Section::Second { b1, b0, a1, a0 } => (s * b1 + b0) / (s * (s + a1) + a0),
            Section::First { r, p } => r / (s + p),
        }
    }

    /// The section's value at s = 0 (real; exact division, b0 / a0 or r / p).
    pub fn dc(&self) -> f64 {
        match *self {
            Section::Second { b0, a0, .. } => b0 / a0,
            Section::First { r, p } => r / p,
        }
    }

    /// The section's poles (rad/s): the roots of s^2 + a1 s + a0, or -p.
    pub fn poles(&self) -> Vec<Complex64> {
        match *self {
            Section::Second { a1, a0, .. } => {
                let disc = Complex64::new(0.25 * a1 * a1 - a0, 0.0).sqrt();
                vec![-0.5 * a1 + disc, -0.5 * a1 - disc]
            }
            Section::First { p, .. } => vec![Complex64::new(-p, 0.0)],
        }
    }

    /// Whether the section keeps within the bounds a model file's loader
    /// sets on it ([`crate::modal::ModalModel::validate`]): its natural
    /// frequency sqrt(a0) / 2 pi, or p / 2 pi, at most
    /// [`crate::modal::MAX_FREQUENCY_HZ`], and a pair's damping ratio
    /// a1 / (2 sqrt(a0)) at most [`crate::modal::MAX_DAMPING_RATIO`].
    pub fn within_model_bounds(&self) -> bool {
        let w_max = std::f64::consts::TAU * crate::modal::MAX_FREQUENCY_HZ;
        match *self {
            Section::Second { a1, a0, .. } => {
                a0 <= w_max * w_max && a1 <= 2.0 * crate::modal::MAX_DAMPING_RATIO * a0.sqrt()
            }
            Section::First { p, .. } => p <= w_max,
        }
    }

    fn validate(&self, index: usize) -> Result<()> {
        let field = |key: &str| format!("section[{index}].{key}");
        match *self {
            Section::Second { b1, b0, a1, a0 } => {
                require_finite(&field("b1"), b1)?;
                require_finite(&field("b0"), b0)?;
                stable(&field("a1"), a1)?;
                stable(&field("a0"), a0)
            }
            Section::First { r, p } => {
                require_finite(&field("r"), r)?;
                stable(&field("p"), p)
            }
        }
    }
}

fn stable(field: &str, value: f64) -> Result<()> {
    require_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "must be > 0 (a stable pole)"))
    }
}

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

#[derive(Serialize, Deserialize, Default, Clone)]
#[serde(deny_unknown_fields)]
struct RawSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    b1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    b0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    r: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    p: Option<f64>,
}

impl RawSection {
    fn into_section(self, index: usize) -> Result<Section> {
        match self {
            RawSection {
                b1: Some(b1),
                b0: Some(b0),
                a1: Some(a1),
                a0: Some(a0),
                r: None,
                p: None,
            } => Ok(Section::Second { b1, b0, a1, a0 }),
            RawSection {
                b1: None,
                b0: None,
                a1: None,
                a0: None,
                r: Some(r),
                p: Some(p),
            } => Ok(Section::First { r, p }),
            _ => Err(Error::invalid(
                format!("section[{index}]"),
                "(keys)",
                "needs exactly the keys b1, b0, a1, a0 (second order) or r, p (first order)",
            )),
        }
    }
}

impl TryFrom<RawSection> for Section {
    type Error = String;

    fn try_from(raw: RawSection) -> std::result::Result<Self, String> {
        match raw {
            RawSection {
                b1: Some(b1),
                b0: Some(b0),
                a1: Some(a1),
                a0: Some(a0),
                r: None,
                p: None,
            } => Ok(Section::Second { b1, b0, a1, a0 }),
            RawSection {
                b1: None,
                b0: None,
                a1: None,
                a0: None,
                r: Some(r),
                p: Some(p),
            } => Ok(Section::First { r, p }),
            _ => Err(
                "a [[section]] needs exactly the keys b1, b0, a1, a0 (second order) or \
                      r, p (first order)"
                    .into(),
            ),
        }
    }
}

impl From<Section> for RawSection {
    fn from(t: Section) -> RawSection {
        match t {
            Section::Second { b1, b0, a1, a0 } => RawSection {
                b1: Some(b1),
                b0: Some(b0),
                a1: Some(a1),
                a0: Some(a0),
                ..RawSection::default()
            },
            Section::First { r, p } => RawSection {
                r: Some(r),
                p: Some(p),
                ..RawSection::default()
            },
        }
    }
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
