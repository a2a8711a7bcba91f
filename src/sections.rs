//! The rational sections of a fitted function of s = i w (rad/s): the
//! terms (b1 s + b0) / (s^2 + a1 s + a0) and r / (s + p) of eq (F1) of
//! `fit` (docs/model.md, "The fitted model"), and their TOML form.
//!
//! A leaf of the library: the fitted modal model (`modal`), the pass
//! transfer and the time-domain pass (`pass`) read sections; the vector
//! fit (`fit`) makes them. The bounds a model file sets on a section
//! (`Section::within_model_bounds`) are the model's, in `modal`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::require_finite;
use crate::{Error, Result};

/// One real-valued term of a [`RationalFit`](crate::fit::RationalFit), in s (rad/s). Serialised as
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

    /// Checks the section: numerators finite, a1, a0, p finite and > 0
    /// (stable), naming the field `section[index].key` (0-based, as
    /// [`crate::fit::RationalFit::validate`] names it).
    pub(crate) fn validate(&self, index: usize) -> Result<()> {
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

/// The serialised shape of a section: `b1, b0, a1, a0` or `r, p`.
#[derive(Serialize, Deserialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSection {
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
    /// The section of these keys, or an error naming `section[index]`.
    pub(crate) fn into_section(self, index: usize) -> Result<Section> {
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
