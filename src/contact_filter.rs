//! The contact filter H(k) of an elliptical Hertz patch (docs/model.md,
//! "The contact filter").
//!
//! The Hertz pressure integrated across the patch's width is a line load
//! q(x) proportional to (1 - x^2 / a^2) on |x| < a (a the semi-axis along
//! the rail). Its normalised Fourier transform is
//!
//! ```text
//! H(k) = 3 j1(u) / u = 3 (sin u - u cos u) / u^3,   u = k a,   H(0) = 1,
//! ```
//!
//! j1 the spherical Bessel function of order 1. The pass sees the profile
//! averaged over the patch (one factor H) and lays its wear spread over it,
//! weighted by the pressure (a second factor H): A carries H(k)^2. The
//! filter is spatial: k = w / V is the profile's wavenumber (rad/m), not the
//! wheel's frequency, so it does not change with the pass speed.
//!
//! A leaf of the library (the modal model names its filter, the pass
//! applies it); [`crate::pass::filter`] is the same module at its old path.

/// Below this |u| the series is used (the closed form loses digits to
/// cancellation: sin u - u cos u ~ u^3 / 3).
pub const SERIES_BELOW: f64 = 1.0;

/// The first zero of H, the smallest u > 0 with tan u = u (4.4934...).
pub const FIRST_ZERO: f64 = 4.493_409_457_909_064;

/// H(u) = 3 (sin u - u cos u) / u^3 for u = k a (dimensionless), even in u.
///
/// For |u| < [`SERIES_BELOW`] the Taylor series
/// H = 3 sum_{n>=1} (-1)^(n+1) 2n u^(2n-2) / (2n+1)!, that is
/// 1 - u^2/10 + u^4/280 - u^6/15120 + ..., summed until a term no longer
/// changes the sum; the closed form elsewhere.
///
/// # Example
/// H(0) = 1; H at the first zero vanishes; the series and the closed form
/// meet at u = 1 (H(1) = 3 (sin 1 - cos 1) = 0.903506...).
/// ```
/// use corrugation::pass::filter::{FIRST_ZERO, hertz_line_filter};
/// assert_eq!(hertz_line_filter(0.0), 1.0);
/// assert!(hertz_line_filter(FIRST_ZERO).abs() < 1e-15);
/// let closed = 3.0 * (1f64.sin() - 1f64.cos());
/// assert!((hertz_line_filter(1.0 - 1e-12) - closed).abs() < 1e-12);
/// assert!((hertz_line_filter(1.0) - 0.903506).abs() < 1e-6);
/// ```
pub fn hertz_line_filter(u: f64) -> f64 {
    let u = u.abs();
    if u < SERIES_BELOW {
        let u2 = u * u;
        let mut sum = 1.0;
        // term_n = 3 (-1)^(n+1) 2n u^(2n-2) / (2n+1)!, term_1 = 1.
        let mut term = 1.0;
        let mut n = 1.0;
        loop {
            // term_{n+1} / term_n = -(n+1) u^2 / (n (2n+2)(2n+3)).
            term *= -(n + 1.0) * u2 / (n * (2.0 * n + 2.0) * (2.0 * n + 3.0));
            let next = sum + term;
            if next == sum {
                return sum;
            }
            sum = next;
            n += 1.0;
        }
    }
    if !u.is_finite() {
        return 0.0;
    }
    3.0 * (u.sin() - u * u.cos()) / (u * u * u)
}

/// Whether and how the contact patch filters the profile (`contact_filter`
/// in a physical file: "none" or "hertz").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactFilter {
    /// H = 1 at every wavelength (the paper's model).
    None,
    /// The Hertz line load of semi-axis `semi_axis` (m) along the rail.
    Hertz {
        /// a, the Hertz semi-axis along the rail, m.
        semi_axis: f64,
    },
}

impl ContactFilter {
    /// H(k) at wavenumber `k` (rad/m): 1 without a filter,
    /// [`hertz_line_filter`]`(k a)` with one.
    pub fn gain(&self, wavenumber: f64) -> f64 {
        match self {
            ContactFilter::None => 1.0,
            ContactFilter::Hertz { semi_axis } => hertz_line_filter(wavenumber * semi_axis),
        }
    }

    /// "none" or "hertz".
    pub fn name(&self) -> &'static str {
        match self {
            ContactFilter::None => "none",
            ContactFilter::Hertz { .. } => "hertz",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// For u in
    /// [0.05, 1) the closed form loses about log10(10 / u^2) digits; at
    /// u >= 0.05 that is at most 4 of 16, so it agrees with the series to
    /// 1e-11.
    #[test]
    fn series_agrees_with_the_closed_form_where_both_are_good() {
        let mut u: f64 = 0.05;
        while u < 1.0 {
            let closed = 3.0 * (u.sin() - u * u.cos()) / (u * u * u);
            assert!((hertz_line_filter(u) - closed).abs() < 1e-11, "{u}");
            u += 0.01;
        }
        // The first terms by hand at a tiny u: 1 - u^2/10 to rounding.
        let u = 1e-4;
        assert_eq!(hertz_line_filter(u), 1.0 - u * u / 10.0 + u.powi(4) / 280.0);
    }

    #[test]
    fn first_zero_is_tan_u_equals_u() {
        assert!((FIRST_ZERO.tan() - FIRST_ZERO).abs() < 1e-9);
        assert!(hertz_line_filter(FIRST_ZERO - 1e-3) > 0.0);
        assert!(hertz_line_filter(FIRST_ZERO + 1e-3) < 0.0);
        assert!((FIRST_ZERO - 4.4934).abs() < 1e-4);
    }

    proptest! {
        /// |H| <= 1 and H even; H is the normalised transform of a
        /// positive load, so it is largest at k = 0.
        #[test]
        fn bounded_and_even(u in -200.0f64..200.0) {
            let h = hertz_line_filter(u);
            prop_assert!(h.abs() <= 1.0);
            prop_assert_eq!(h, hertz_line_filter(-u));
        }

        /// H is the transform of q(x) = (3 / 4a)(1 - x^2/a^2): a midpoint
        /// rule of 4000 points on [-a, a] agrees to 1e-6.
        #[test]
        fn transform_of_the_line_load(u in 0.0f64..20.0) {
            let n = 4000;
            let mut s = 0.0;
            for j in 0..n {
                let x = -1.0 + (j as f64 + 0.5) * 2.0 / n as f64;
                s += 0.75 * (1.0 - x * x) * (u * x).cos() * 2.0 / n as f64;
            }
            prop_assert!((s - hertz_line_filter(u)).abs() < 1e-6);
        }
    }
}
