//! A pass transfer whose dynamic part is a sum of fitted sections, as the
//! analytic solution takes it (docs/model.md, "Analytic solutions" 2.4):
//!
//! ```text
//! A(s; a) = 1 + K_b (1 - D(a s)),
//! D(sigma) = sum_j (b1_j sigma + b0_j) / (sigma^2 + a1_j sigma + a0_j) + sum_l r_l / (sigma + p_l),
//! ```
//!
//! sigma in rad/s of the wheel's time at speed ratio 1 (mean speed V).

use num_complex::Complex64;

use crate::error::{Error, Result, require_finite};
use crate::modal::{MAX_MEAN_SPEED, require_in_range, require_wear_gain};
use crate::pass::ContactFilter;
use crate::sections::Section;

/// Why the residues refuse a contact filter: the message of
/// [`require_rational_filter`].
pub const FILTER_NOT_RATIONAL: &str =
    "the contact filter H(k)^2 is not rational; --contact-filter none gives the exact residues";

/// Refuses a contact filter that is on: the filter H(k)^2 (a function of
/// the wavenumber k = w / V, not of s) is not a rational function of s, so
/// the profile after the passes is no longer a finite sum of residues.
/// Returns [`Error::InvalidParameter`] on `contact_filter` with the reason
/// [`FILTER_NOT_RATIONAL`]; `Ok` for [`ContactFilter::None`]. For a caller
/// (the command line) to check before it builds anything.
///
/// # Example
///
/// ```
/// use corrugation::analytic::require_rational_filter;
/// use corrugation::pass::ContactFilter;
///
/// assert!(require_rational_filter(&ContactFilter::None).is_ok());
/// let e = require_rational_filter(&ContactFilter::Hertz { semi_axis: 6e-3 }).unwrap_err();
/// assert_eq!(
///     e.to_string(),
///     "contact_filter = hertz: the contact filter H(k)^2 is not rational; \
///      --contact-filter none gives the exact residues"
/// );
/// ```
pub fn require_rational_filter(filter: &ContactFilter) -> Result<()> {
    match filter {
        ContactFilter::None => Ok(()),
        ContactFilter::Hertz { .. } => Err(Error::invalid(
            "contact_filter",
            filter.name(),
            FILTER_NOT_RATIONAL,
        )),
    }
}

/// The model [`super::AnalyticSolution::from_sections`] solves: the dynamic
/// part D as fitted sections ([`Section`], in rad/s of the wheel's time at
/// speed ratio 1, every pole stable), the wear gain K_b, the mean speed V
/// (m/s: t = x / V) and the contact filter (which must be off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionModel<'a> {
    /// The terms of D(s).
    pub sections: &'a [Section],
    /// K_b (dimensionless, |K_b| < 1).
    pub wear_gain: f64,
    /// V, m/s.
    pub mean_speed: f64,
    /// The contact filter of the model; the residues need
    /// [`ContactFilter::None`].
    pub contact_filter: ContactFilter,
}

impl SectionModel<'_> {
    /// A(s; a) = 1 + K_b (1 - D(a s)) at the complex frequency `s` (rad/s of
    /// mean-speed time) and speed ratio `speed_ratio` (the filter left out).
    ///
    /// # Example
    ///
    /// A(0; a) = 1 + K_b (1 - D(0)) and A(s) -> 1 + K_b as s -> infinity:
    ///
    /// ```
    /// use corrugation::analytic::SectionModel;
    /// use corrugation::fit::Section;
    /// use corrugation::pass::ContactFilter;
    /// use num_complex::Complex64;
    ///
    /// let sections = [
    ///     Section::Second { b1: 100.0, b0: 4e6, a1: 300.0, a0: 5e6 },
    ///     Section::First { r: 200.0, p: 1000.0 },
    /// ];
    /// let m = SectionModel {
    ///     sections: &sections,
    ///     wear_gain: 0.01,
    ///     mean_speed: 30.0,
    ///     contact_filter: ContactFilter::None,
    /// };
    /// // D(0) = 4e6 / 5e6 + 200 / 1000 = 1: A(0) = 1.
    /// assert!((m.pass_transfer(Complex64::new(0.0, 0.0), 1.1).re - 1.0).abs() < 1e-15);
    /// let far = m.pass_transfer(Complex64::new(0.0, 1e9), 0.9);
    /// assert!((far - 1.01).norm() < 1e-8);
    /// ```
    pub fn pass_transfer(&self, s: Complex64, speed_ratio: f64) -> Complex64 {
        let sigma = s * speed_ratio;
        let d: Complex64 = self.sections.iter().map(|t| t.eval(sigma)).sum();
        1.0 + self.wear_gain * (1.0 - d)
    }

    /// Checks the model: the filter off ([`require_rational_filter`]), V in
    /// (0, 300] m/s, K_b finite with |K_b| < 1, at least one section, every
    /// coefficient finite and every pole stable (a1, a0, p > 0), naming the
    /// field as `section[k].a0` (k from 1).
    pub fn validate(&self) -> Result<()> {
        require_rational_filter(&self.contact_filter)?;
        require_in_range(
            "mean_speed",
            self.mean_speed,
            MAX_MEAN_SPEED,
            "m/s, faster than any wheel on a rail",
        )?;
        require_wear_gain(self.wear_gain)?;
        if self.sections.is_empty() {
            return Err(Error::invalid(
                "section",
                "[]",
                "at least one section is needed (D(s) = 0 has no dynamics)",
            ));
        }
        for (k, s) in self.sections.iter().enumerate() {
            validate_section(k + 1, s)?;
        }
        Ok(())
    }
}

/// Section `index` (from 1): finite coefficients, stable poles.
fn validate_section(index: usize, s: &Section) -> Result<()> {
    let field = |key: &str| format!("section[{index}].{key}");
    let positive = |key: &str, v: f64| -> Result<()> {
        require_finite(&field(key), v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(field(key), v, "must be > 0 (a stable pole)"))
        }
    };
    match *s {
        Section::Second { b1, b0, a1, a0 } => {
            require_finite(&field("b1"), b1)?;
            require_finite(&field("b0"), b0)?;
            positive("a1", a1)?;
            positive("a0", a0)
        }
        Section::First { r, p } => {
            require_finite(&field("r"), r)?;
            positive("p", p)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(sections: &[Section], filter: ContactFilter) -> SectionModel<'_> {
        SectionModel {
            sections,
            wear_gain: 0.01,
            mean_speed: 30.0,
            contact_filter: filter,
        }
    }

    #[test]
    fn bad_models_are_refused_naming_the_field() {
        let good = [Section::First { r: 1.0, p: 2.0 }];
        assert!(model(&good, ContactFilter::None).validate().is_ok());
        let filter = ContactFilter::Hertz { semi_axis: 6e-3 };
        let e = model(&good, filter).validate().unwrap_err().to_string();
        assert!(
            e.contains("contact_filter") && e.contains("not rational"),
            "{e}"
        );
        let cases: [(&[Section], &str); 4] = [
            (&[], "section"),
            (&[Section::First { r: 1.0, p: 0.0 }], "section[1].p"),
            (
                &[
                    Section::First { r: 1.0, p: 1.0 },
                    Section::Second {
                        b1: 0.0,
                        b0: 1.0,
                        a1: -1.0,
                        a0: 1.0,
                    },
                ],
                "section[2].a1",
            ),
            (
                &[Section::Second {
                    b1: f64::NAN,
                    b0: 1.0,
                    a1: 1.0,
                    a0: 1.0,
                }],
                "section[1].b1",
            ),
        ];
        for (s, field) in cases {
            let e = model(s, ContactFilter::None)
                .validate()
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(field), "{e}");
        }
        let mut m = model(&good, ContactFilter::None);
        m.wear_gain = 1.0;
        assert!(
            m.validate()
                .unwrap_err()
                .to_string()
                .starts_with("wear_gain")
        );
        m.wear_gain = 0.01;
        m.mean_speed = 0.0;
        assert!(
            m.validate()
                .unwrap_err()
                .to_string()
                .starts_with("mean_speed")
        );
    }
}
