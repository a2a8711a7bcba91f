//! Complete elliptic integrals K and E by the arithmetic-geometric mean.
//!
//! With the parameter m = e^2 (e the modulus; the eccentricity of a Hertz
//! ellipse) and the complementary modulus k' = sqrt(1 - m):
//!
//! ```text
//! K(m) = int_0^{pi/2} (1 - m sin^2 t)^(-1/2) dt = pi / (2 AGM(1, k'))
//! E(m) = int_0^{pi/2} (1 - m sin^2 t)^(+1/2) dt = K(m) (1 - sum_n 2^(n-1) c_n^2)
//! ```
//!
//! where a_0 = 1, b_0 = k', c_0 = e, a_{n+1} = (a_n + b_n)/2,
//! b_{n+1} = sqrt(a_n b_n), c_{n+1} = (a_n - b_n)/2 = c_n^2 / (4 a_{n+1})
//! (Abramowitz & Stegun 17.6; Johnson 1985 uses the same K(e), E(e)).
//! The last form of c_{n+1} has no cancellation, and every c_n^2 carries the
//! factor m, so (K - E)/m is formed without the 0/0 that the Hertz
//! eccentricity equation has at m -> 0 (the circular contact). The AGM
//! converges quadratically: five or six steps reach the last bit.

use std::f64::consts::FRAC_PI_2;

/// K(m), E(m) and the cancellation-free (K - E)/m of one parameter m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompleteElliptic {
    /// K(m), the complete elliptic integral of the first kind.
    pub k: f64,
    /// E(m), the complete elliptic integral of the second kind.
    pub e: f64,
    /// (K(m) - E(m)) / m, finite at m = 0 (pi / 4 there).
    pub k_minus_e_over_m: f64,
    /// The parameter m = e^2 = 1 - k'^2.
    pub parameter: f64,
}

/// K, E and (K - E)/m from the complementary modulus k' = sqrt(1 - m),
/// 0 < k' <= 1. Passing k' rather than m keeps full relative accuracy
/// in 1 - m for very elongated ellipses (k' = b/a small). Returns `None`
/// for k' outside (0, 1] or not finite.
pub fn complete_elliptic_from_complement(k_prime: f64) -> Option<CompleteElliptic> {
    if !(k_prime.is_finite() && k_prime > 0.0 && k_prime <= 1.0) {
        return None;
    }
    // m = 1 - k'^2 = (1 - k')(1 + k'), exact factors for k' near 1.
    let m = (1.0 - k_prime) * (1.0 + k_prime);
    let mut a = 1.0_f64;
    let mut b = k_prime;
    // t_n = c_n^2 / m, t_0 = 1; the sum S/m = sum_n 2^(n-1) t_n.
    let mut t = 1.0_f64;
    let mut c2 = m; // c_n^2
    let mut weight = 0.5_f64; // 2^(n-1)
    let mut s_over_m = weight * t;
    for _ in 0..64 {
        let a_next = 0.5 * (a + b);
        let b_next = (a * b).sqrt();
        // c_{n+1}^2 = c_n^4 / (16 a_{n+1}^2), so t_{n+1} = t_n c_n^2 / (16 a_{n+1}^2).
        let factor = c2 / (16.0 * a_next * a_next);
        t *= factor;
        c2 *= factor;
        weight *= 2.0;
        s_over_m += weight * t;
        let done = (a_next - b_next).abs() <= 2.0 * f64::EPSILON * a_next;
        a = a_next;
        b = b_next;
        if done && weight * t <= f64::EPSILON * s_over_m {
            break;
        }
    }
    let k = FRAC_PI_2 / a;
    let k_minus_e_over_m = k * s_over_m;
    let e = k - m * k_minus_e_over_m;
    Some(CompleteElliptic {
        k,
        e,
        k_minus_e_over_m,
        parameter: m,
    })
}

/// K(m) and E(m) for a parameter 0 <= m < 1. Returns `None` outside.
pub fn complete_elliptic(m: f64) -> Option<CompleteElliptic> {
    if !(m.is_finite() && (0.0..1.0).contains(&m)) {
        return None;
    }
    complete_elliptic_from_complement((1.0 - m).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Reference values: Abramowitz & Stegun table 17.1 / DLMF 19.6, to 16-17
    /// significant digits (checked with mpmath at 30 digits).
    #[test]
    fn known_values() {
        let cases = [
            // m, K(m), E(m)
            (0.0, FRAC_PI_2, FRAC_PI_2),
            (0.5, 1.854_074_677_301_371_9, 1.350_643_881_047_675_5),
            (0.9, 2.578_092_113_348_173_3, 1.104_774_732_704_073_3),
            (0.1, 1.612_441_348_720_219_4, 1.530_757_636_897_763_2),
        ];
        for (m, k, e) in cases {
            let r = complete_elliptic(m).unwrap();
            // 4 ulps of the value: the AGM's rounding error is a few ulps.
            assert!(
                (r.k - k).abs() <= 4.0 * f64::EPSILON * k,
                "K({m}) = {}",
                r.k
            );
            assert!(
                (r.e - e).abs() <= 4.0 * f64::EPSILON * e,
                "E({m}) = {}",
                r.e
            );
        }
    }

    /// Legendre's relation E K' + E' K - K K' = pi/2 (DLMF 19.7.1), an
    /// identity independent of the algorithm, over the whole range.
    #[test]
    fn legendre_relation() {
        for j in 1..200 {
            let m = j as f64 / 200.0;
            let a = complete_elliptic(m).unwrap();
            let b = complete_elliptic(1.0 - m).unwrap();
            let lhs = a.e * b.k + b.e * a.k - a.k * b.k;
            // Each product is O(K K') <= ~10 at the ends; allow 1e-15 relative
            // to the largest term (a few ulps of cancellation).
            let scale = a.k * b.k;
            assert!(
                (lhs - FRAC_PI_2).abs() < 1e-15 * scale.max(1.0) * 4.0,
                "m = {m}: {lhs}"
            );
        }
    }

    /// Small-m series (DLMF 19.5.1-2): (K - E)/m = pi/4 (1 + 3m/8 + 15 m^2/64 + ...)
    /// Truncation error O(m^3) ~ 1e-18 at m = 1e-6; the AGM must agree to 1e-15
    /// relative with no loss from the 0/0.
    #[test]
    fn small_parameter_has_no_cancellation() {
        for &m in &[0.0, 1e-16, 1e-12, 1e-8, 1e-6] {
            let r = complete_elliptic(m).unwrap();
            let series = PI / 4.0 * (1.0 + 3.0 * m / 8.0 + 15.0 * m * m / 64.0);
            assert!(
                (r.k_minus_e_over_m - series).abs() < 1e-15 * series,
                "m = {m}: {} vs {series}",
                r.k_minus_e_over_m
            );
        }
    }

    /// Near m -> 1: K ~ ln(4 / k') (DLMF 19.12.1), error O(k'^2 ln k').
    #[test]
    fn logarithmic_limit() {
        let kp = 1e-9;
        let r = complete_elliptic_from_complement(kp).unwrap();
        let asym = (4.0 / kp).ln();
        assert!((r.k - asym).abs() < 1e-12, "{} vs {asym}", r.k);
        assert!((r.e - 1.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_out_of_range() {
        assert!(complete_elliptic(1.0).is_none());
        assert!(complete_elliptic(-0.1).is_none());
        assert!(complete_elliptic(f64::NAN).is_none());
        assert!(complete_elliptic_from_complement(0.0).is_none());
    }
}
