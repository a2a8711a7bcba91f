//! Stage II of figure 1, nominal state: the Hertz elliptic contact of the
//! wheel on the rail head (Johnson 1985, *Contact Mechanics*, §3.5 and §4.2).
//!
//! The gap between the undeformed surfaces near the contact is
//! h = A x^2 + B y^2 with x along the rail (rolling) and y across it. For a
//! wheel of rolling radius R_w (flat across, a conical tread) on a rail that
//! is straight along x with crown radius R_r across it,
//! A = 1 / (2 R_w) and B = 1 / (2 R_r). The pressure is elliptic,
//! p = p0 sqrt(1 - x^2/a_x^2 - y^2/a_y^2). With a >= b the longer and shorter
//! semi-axes (the longer one lies along the smaller of A, B), e^2 = 1 - b^2/a^2
//! and K(e), E(e) the complete elliptic integrals:
//!
//! ```text
//! B'/A' = [(a/b)^2 E(e) - K(e)] / [K(e) - E(e)]   (A' <= B' the two curvatures)
//! A'    = (p0 / E*) (b / a^2) [K(e) - E(e)] / e^2
//! B'    = (p0 / E*) (b / a^2) [(a/b)^2 E(e) - K(e)] / e^2
//! P     = (2/3) pi a b p0
//! delta = (p0 b / E*) K(e)                        (the approach)
//! ```
//!
//! so a^3 = 3 P (K - E) / (2 pi E* A' e^2), b = a sqrt(1 - e^2),
//! p0 = 3 P / (2 pi a b). Both surfaces are the same steel:
//! 1/E* = 2 (1 - nu^2) / E. At fixed geometry the eccentricity does not depend
//! on P and delta is proportional to P^(2/3), so the linearised contact
//! stiffness of eq (1) is k_c = dP/d delta = 3 P / (2 delta).

use std::f64::consts::PI;

use super::elliptic::{CompleteElliptic, complete_elliptic_from_complement};
use crate::error::{Error, Result, require_positive};

/// The solved Hertz contact at one normal load. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzContact {
    /// Normal load P, N.
    pub load: f64,
    /// Semi-axis along the rail (rolling direction), m (the paper's contact
    /// half-length that enters Carter's creep law).
    pub semi_axis_rolling: f64,
    /// Semi-axis across the rail, m (2 b is the worn band width).
    pub semi_axis_lateral: f64,
    /// Peak (central) pressure p0, Pa.
    pub peak_pressure: f64,
    /// Approach of distant points of wheel and rail, delta, m.
    pub approach: f64,
    /// Linearised contact stiffness k_c = 3 P / (2 delta), N/m.
    pub contact_stiffness: f64,
    /// Eccentricity e of the contact ellipse, e^2 = 1 - (b/a)^2 (shorter over
    /// longer semi-axis).
    pub eccentricity: f64,
    /// Contact modulus E*, Pa, with 1/E* = 2 (1 - nu^2) / E.
    pub effective_modulus: f64,
}

/// The contact modulus E* of two bodies of the same material:
/// 1/E* = (1 - nu^2)/E + (1 - nu^2)/E.
pub fn effective_modulus(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio))
}

/// Curvature ratio B'/A' >= 1 of an ellipse with complementary modulus
/// k' = b/a, formed without the 0/0 at k' = 1:
/// B'/A' = (K - (K-E)/m) / ((1 - m) (K-E)/m).
fn curvature_ratio(el: &CompleteElliptic, k_prime: f64) -> f64 {
    let d = el.k_minus_e_over_m;
    (el.k - d) / (k_prime * k_prime * d)
}

/// Smallest b/a searched for: the ratio of curvatures it stands for is about
/// 1e28, far beyond any wheel/rail geometry.
const MIN_ASPECT: f64 = 1e-15;

/// Solves the eccentricity: the k' = b/a in (0, 1] whose curvature ratio is
/// `ratio` >= 1. The ratio decreases monotonically in k', so bisection on
/// ln k' converges to the last bit.
fn solve_aspect(ratio: f64) -> Option<f64> {
    if ratio == 1.0 {
        return Some(1.0);
    }
    let f = |kp: f64| curvature_ratio(&complete_elliptic_from_complement(kp).unwrap(), kp);
    let mut lo = MIN_ASPECT.ln(); // ratio(lo) > target
    let mut hi = 0.0_f64; // ratio(hi) = 1 < target
    if f(MIN_ASPECT) < ratio {
        return None;
    }
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid.exp()) > ratio {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((0.5 * (lo + hi)).exp())
}

impl HertzContact {
    /// Solves the contact of a load `load` (N) between surfaces with relative
    /// radii of curvature `rolling_radius` along the rail and
    /// `lateral_radius` across it (m), contact modulus `effective_modulus`
    /// (Pa). Errors name the argument that is out of range.
    pub fn solve(
        load: f64,
        rolling_radius: f64,
        lateral_radius: f64,
        effective_modulus: f64,
    ) -> Result<Self> {
        require_positive("wheel_load", load)?;
        require_positive("wheel_radius", rolling_radius)?;
        require_positive("rail_crown_radius", lateral_radius)?;
        require_positive("effective_modulus", effective_modulus)?;
        let curv_x = 0.5 / rolling_radius;
        let curv_y = 0.5 / lateral_radius;
        let (small, large) = if curv_x <= curv_y {
            (curv_x, curv_y)
        } else {
            (curv_y, curv_x)
        };
        let ratio = large / small;
        if !(small.is_finite() && large.is_finite() && small > 0.0 && ratio.is_finite()) {
            return Err(Error::invalid(
                "rail_crown_radius",
                lateral_radius,
                format!(
                    "with wheel_radius = {rolling_radius} the surface curvatures are out of \
                     the range of double precision"
                ),
            ));
        }
        let k_prime = solve_aspect(ratio).ok_or_else(|| {
            Error::invalid(
                "rail_crown_radius",
                lateral_radius,
                format!(
                    "the curvature ratio {ratio:e} of wheel and rail is too extreme for an \
                     elliptic Hertz contact"
                ),
            )
        })?;
        let el = complete_elliptic_from_complement(k_prime).expect("k' in (0, 1]");
        // a^3 = 3 P (K - E) / (2 pi E* A' e^2), with (K - E)/e^2 formed directly.
        let long =
            (3.0 * load * el.k_minus_e_over_m / (2.0 * PI * effective_modulus * small)).cbrt();
        let short = k_prime * long;
        let peak_pressure = 3.0 * load / (2.0 * PI * long * short);
        let approach = peak_pressure * short * el.k / effective_modulus;
        let contact_stiffness = 1.5 * load / approach;
        for (what, v) in [
            ("semi-axis", long),
            ("semi-axis", short),
            ("peak pressure", peak_pressure),
            ("approach", approach),
            ("contact stiffness", contact_stiffness),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    "wheel_load",
                    load,
                    format!(
                        "the Hertz {what} ({v:e}) is out of the range of double precision for \
                         this load, geometry and modulus"
                    ),
                ));
            }
        }
        let (semi_axis_rolling, semi_axis_lateral) = if curv_x <= curv_y {
            (long, short)
        } else {
            (short, long)
        };
        Ok(HertzContact {
            load,
            semi_axis_rolling,
            semi_axis_lateral,
            peak_pressure,
            approach,
            contact_stiffness,
            eccentricity: el.parameter.sqrt(),
            effective_modulus,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physical::elliptic::complete_elliptic;

    fn table1() -> HertzContact {
        HertzContact::solve(66e3, 0.46, 0.3, effective_modulus(2.1e11, 0.3)).unwrap()
    }

    /// Table 1 numbers as reported (docs/readings.md, "Reading Table 1": computed
    /// independently with SciPy's ellipk/ellipe and brentq):
    /// each is checked to half a unit of its last quoted digit.
    #[test]
    fn table1_numbers() {
        let c = table1();
        assert!(
            (c.semi_axis_rolling - 6.235e-3).abs() < 0.5e-6,
            "{}",
            c.semi_axis_rolling
        );
        assert!(
            (c.semi_axis_lateral - 4.690e-3).abs() < 0.5e-6,
            "{}",
            c.semi_axis_lateral
        );
        assert!(
            (c.peak_pressure - 1077e6).abs() < 0.5e6,
            "{}",
            c.peak_pressure
        );
        assert!((c.approach - 78.9e-6).abs() < 0.05e-6, "{}", c.approach);
        assert!(
            (c.contact_stiffness - 1.254e9).abs() < 0.0005e9,
            "{}",
            c.contact_stiffness
        );
        let f = (c.contact_stiffness / 350.0).sqrt() / std::f64::consts::TAU;
        assert!((f - 301.3).abs() < 0.05, "{f}");
        // e^2 = 0.434 (b/a = 0.752), to half a unit of the third digit.
        assert!((c.eccentricity.powi(2) - 0.434).abs() < 0.0005);
    }

    /// The solution satisfies the three Hertz equations it was not solved
    /// from directly: both curvature equations (A' and B' separately, with K
    /// and E evaluated afresh from e) and P = (2/3) pi a b p0. Only rounding
    /// separates them: 1e-13 relative.
    #[test]
    fn satisfies_all_hertz_equations() {
        for &(rw, rr) in &[(0.46, 0.3), (0.3, 0.46), (0.5, 0.05), (0.46, 0.4599)] {
            let c = HertzContact::solve(66e3, rw, rr, effective_modulus(2.1e11, 0.3)).unwrap();
            let (a, b) = (
                c.semi_axis_rolling.max(c.semi_axis_lateral),
                c.semi_axis_rolling.min(c.semi_axis_lateral),
            );
            let m = 1.0 - (b / a).powi(2);
            let el = complete_elliptic(m).unwrap();
            let es = c.effective_modulus;
            let small = 0.5 / rw.max(rr);
            let large = 0.5 / rw.min(rr);
            let a_curv = c.peak_pressure / es * b / (a * a) * el.k_minus_e_over_m;
            let b_curv = c.peak_pressure / es * b / (a * a) * ((a / b).powi(2) * el.e - el.k) / m;
            assert!(
                (a_curv - small).abs() < 1e-12 * small,
                "{rw} {rr}: A {a_curv} vs {small}"
            );
            // B' involves (a/b)^2 E - K, which cancels as e -> 0: relax to
            // 1e-8 for the nearly circular case.
            let tol = if m < 1e-3 { 1e-8 } else { 1e-12 };
            assert!(
                (b_curv - large).abs() < tol * large,
                "{rw} {rr}: B {b_curv} vs {large}"
            );
            let p = 2.0 / 3.0 * PI * a * b * c.peak_pressure;
            assert!((p - 66e3).abs() < 1e-12 * 66e3);
            assert!((c.approach - c.peak_pressure * b * el.k / es).abs() < 1e-12 * c.approach);
        }
    }

    /// B/A -> 1: the circular Hertz contact a^3 = 3 P R / (4 E*),
    /// delta = a^2 / R, p0 = 3 P / (2 pi a^2) (Johnson eq 4.22-4.23). Exactly
    /// circular must match to rounding (1e-14); a ratio 1 + 1e-9 must be
    /// within O(1e-9) of it (the solution is smooth in B/A).
    #[test]
    fn circular_limit() {
        let es = effective_modulus(2.1e11, 0.3);
        let (p, r) = (66e3, 0.3);
        let a = (3.0 * p * r / (4.0 * es)).cbrt();
        let delta = a * a / r;
        let p0 = 3.0 * p / (2.0 * PI * a * a);
        for &(rr, tol) in &[(r, 1e-14), (r * (1.0 + 1e-9), 2e-9)] {
            let c = HertzContact::solve(p, r, rr, es).unwrap();
            assert!((c.semi_axis_rolling - a).abs() < tol * a);
            assert!((c.semi_axis_lateral - a).abs() < tol * a);
            assert!((c.approach - delta).abs() < tol * delta);
            assert!((c.peak_pressure - p0).abs() < tol * p0);
        }
    }

    /// k_c = 3P/(2 delta) is the tangent dP/d delta: check against a central
    /// difference of delta(P). Step 1e-4 relative: truncation ~1e-8,
    /// rounding ~1e-12; tolerance 1e-7.
    #[test]
    fn stiffness_is_the_tangent() {
        let es = effective_modulus(2.1e11, 0.3);
        let c = table1();
        let h = 1e-4 * c.load;
        let up = HertzContact::solve(c.load + h, 0.46, 0.3, es).unwrap();
        let dn = HertzContact::solve(c.load - h, 0.46, 0.3, es).unwrap();
        let tangent = 2.0 * h / (up.approach - dn.approach);
        assert!((tangent - c.contact_stiffness).abs() < 1e-7 * c.contact_stiffness);
    }

    /// Swapping the radii swaps the semi-axes and leaves p0, delta unchanged.
    #[test]
    fn orientation_symmetry() {
        let es = effective_modulus(2.1e11, 0.3);
        let a = HertzContact::solve(66e3, 0.46, 0.3, es).unwrap();
        let b = HertzContact::solve(66e3, 0.3, 0.46, es).unwrap();
        assert_eq!(a.semi_axis_rolling, b.semi_axis_lateral);
        assert_eq!(a.semi_axis_lateral, b.semi_axis_rolling);
        assert_eq!(a.approach, b.approach);
    }

    #[test]
    fn refuses_bad_input() {
        let es = effective_modulus(2.1e11, 0.3);
        assert!(HertzContact::solve(-1.0, 0.46, 0.3, es).is_err());
        assert!(HertzContact::solve(66e3, f64::NAN, 0.3, es).is_err());
        assert!(HertzContact::solve(66e3, 0.46, 1e-40, es).is_err());
    }
}
