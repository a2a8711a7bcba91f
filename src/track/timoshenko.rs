//! The Timoshenko rail in the frequency domain: its dynamic stiffness in the
//! wavenumber k, the two wavenumbers of free waves, and the point-force
//! Green's function on a continuous (possibly zero) foundation
//! (`docs/model.md`, "Track models", eq (T1)-(T6)).
//!
//! Time convention e^{i w t}, waves e^{-i k x}: the physical wavenumbers have
//! Im k < 0 (waves that decay away from the load), or, without loss, Re k > 0
//! (waves that carry energy away).

use num_complex::Complex64;

use super::RailSection;

/// A Timoshenko beam with complex (hysteretic) stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Bending stiffness EI (1 + i eta), N m^2.
    pub bending_stiffness: Complex64,
    /// Shear stiffness kappa G A (1 + i eta), N.
    pub shear_stiffness: Complex64,
    /// Mass per length rho A, kg/m.
    pub mass_per_length: f64,
    /// Rotary inertia per length rho I, kg m.
    pub rotary_inertia: f64,
}

/// The coefficients of the dispersion relation k^4 + c2 k^2 + c3 = 0 and
/// of the numerator k^2 + c1 (eq (T3)), at one frequency and foundation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dispersion {
    /// c1 = (kappa G A - rho I w^2) / EI, 1/m^2.
    pub c1: Complex64,
    /// c2 = (s - m w^2) / (kappa G A) - rho I w^2 / EI, 1/m^2.
    pub c2: Complex64,
    /// c3 = (s - m w^2)(kappa G A - rho I w^2) / (kappa G A EI), 1/m^4.
    pub c3: Complex64,
}

impl Beam {
    /// The rail with loss factor `loss_factor` on E and G.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::{RailSection, timoshenko::Beam};
    /// let beam = Beam::new(&RailSection::named("60E1").unwrap(), 0.02);
    /// assert!((beam.bending_stiffness.im / beam.bending_stiffness.re - 0.02).abs() < 1e-15);
    /// ```
    pub fn new(rail: &RailSection, loss_factor: f64) -> Beam {
        Beam::with_factor(rail, Complex64::new(1.0, loss_factor))
    }

    /// The rail with E and G multiplied by the complex factor `loss` (a
    /// damping law's F(w), [`super::DampingLaw::factor`]).
    pub fn with_factor(rail: &RailSection, loss: Complex64) -> Beam {
        Beam {
            bending_stiffness: rail.bending_stiffness * loss,
            shear_stiffness: rail.shear_stiffness * loss,
            mass_per_length: rail.mass_per_length,
            rotary_inertia: rail.rotary_inertia,
        }
    }

    /// The coefficients of eq (T3) at angular frequency `omega` (rad/s) on
    /// a foundation of dynamic stiffness `foundation` per metre (N/m^2; zero
    /// for the free rail).
    ///
    /// # Example
    /// At 0 Hz, c1 = kGA / EI and c3 = s / EI.
    /// ```
    /// use corrugation::track::{Track, timoshenko::Beam};
    /// use num_complex::Complex64;
    /// let beam = Beam::new(&Track::example().rail, 0.0);
    /// let d = beam.dispersion(0.0, Complex64::new(1e8, 0.0));
    /// assert!((d.c1.re - 2.49e8 / 6.4e6).abs() < 1e-12 && (d.c3.re - 1e8 / 6.4e6).abs() < 1e-12);
    /// ```
    pub fn dispersion(&self, omega: f64, foundation: Complex64) -> Dispersion {
        let (ei, kga) = (self.bending_stiffness, self.shear_stiffness);
        let w2 = omega * omega;
        let net = foundation - self.mass_per_length * w2;
        let shear_net = kga - self.rotary_inertia * w2;
        Dispersion {
            c1: shear_net / ei,
            c2: net / kga - self.rotary_inertia * w2 / ei,
            c3: net * shear_net / (kga * ei),
        }
    }

    /// The beam's dynamic stiffness in the wavenumber k, N/m^2 (eq (T2)):
    /// K(k) = kappa G A (k^4 + c2 k^2 + c3) / (k^2 + c1), the force per
    /// length of a wave w e^{-i k x}; K(0) = s - m w^2.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::{Track, timoshenko::Beam};
    /// use num_complex::Complex64;
    /// let beam = Beam::new(&Track::example().rail, 0.0);
    /// let w = 100.0;
    /// let k0 = beam.wavenumber_stiffness(w, Complex64::new(1e8, 0.0), 0.0);
    /// assert!((k0.re - (1e8 - 60.0 * w * w)).abs() < 1e-6);
    /// ```
    pub fn wavenumber_stiffness(&self, omega: f64, foundation: Complex64, k: f64) -> Complex64 {
        let d = self.dispersion(omega, foundation);
        let k2 = k * k;
        self.shear_stiffness * (k2 * k2 + d.c2 * k2 + d.c3) / (k2 + d.c1)
    }

    /// The two wavenumbers k1, k2 (1/m) of eq (T4), each the root of
    /// k^4 + c2 k^2 + c3 = 0 with Im k < 0 (Re k > 0 where Im k = 0).
    /// k1 is the root of the larger |k^2|.
    ///
    /// # Example
    /// Both are roots of K(k) = 0 and decay (Im k < 0).
    /// ```
    /// use corrugation::track::{Track, timoshenko::Beam};
    /// use num_complex::Complex64;
    /// let beam = Beam::new(&Track::example().rail, 0.02);
    /// let (w, s) = (6283.0, Complex64::new(5e8, -1e8));
    /// for k in beam.wavenumbers(w, s) {
    ///     let d = beam.dispersion(w, s);
    ///     let p = k * k * k * k + d.c2 * k * k + d.c3;
    ///     assert!(k.im < 0.0 && p.norm() < 1e-12 * (k * k * k * k).norm());
    /// }
    /// ```
    pub fn wavenumbers(&self, omega: f64, foundation: Complex64) -> [Complex64; 2] {
        let d = self.dispersion(omega, foundation);
        let root = (d.c2 * d.c2 - 4.0 * d.c3).sqrt();
        // The stable quadratic formula: q has the larger modulus.
        let q = if (d.c2.conj() * root).re >= 0.0 {
            -(d.c2 + root) / 2.0
        } else {
            -(d.c2 - root) / 2.0
        };
        let other = if q == Complex64::new(0.0, 0.0) {
            q
        } else {
            d.c3 / q
        };
        [outgoing(q), outgoing(other)]
    }

    /// The displacement (m) at distance `x` (either sign) from a unit
    /// point force (N) on the beam on foundation `foundation` (N/m^2), at
    /// `omega` (rad/s): the Green's function of eq (T5),
    /// alpha(x) = sum_j -i (k_j^2 + c1) e^{-i k_j |x|} / (kappa G A (4 k_j^3 + 2 c2 k_j)),
    /// evaluated in the divided-difference form of eq (T6), which stays
    /// exact where the two wavenumbers meet.
    ///
    /// # Example
    /// The Euler-Bernoulli limit (a very stiff shear, no rotary inertia):
    /// alpha(0) = -(1 + i) / (4 EI k^3), k = ((m w^2 - s)/EI)^(1/4); at 0 Hz
    /// the static value beta / (2 s), beta = (s / (4 EI))^(1/4).
    /// ```
    /// use corrugation::track::timoshenko::Beam;
    /// use num_complex::Complex64;
    /// let beam = Beam {
    ///     bending_stiffness: Complex64::new(6.4e6, 0.0),
    ///     shear_stiffness: Complex64::new(1e18, 0.0),
    ///     mass_per_length: 60.0,
    ///     rotary_inertia: 0.0,
    /// };
    /// let s = 1e8;
    /// let a = beam.green(0.0, Complex64::new(s, 0.0), 0.0);
    /// let beta = (s / (4.0 * 6.4e6)).powf(0.25);
    /// assert!((a.re / (beta / (2.0 * s)) - 1.0).abs() < 1e-8 && a.im.abs() < 1e-20);
    /// ```
    pub fn green(&self, omega: f64, foundation: Complex64, x: f64) -> Complex64 {
        let d = self.dispersion(omega, foundation);
        let [k1, k2] = self.wavenumbers(omega, foundation);
        let u = Complex64::new(0.0, -x.abs());
        let e2 = (u * k2).exp();
        // D = (e^{u k1} - e^{u k2}) / (k1 - k2), without cancellation, and
        // from the less decayed exponential (so exprel's argument has
        // Re <= 0 and nothing overflows far from the load).
        let dd = if (u * k1).re >= (u * k2).re {
            (u * k1).exp() * u * exprel(u * (k2 - k1))
        } else {
            e2 * u * exprel(u * (k1 - k2))
        };
        let bracket = k1 * dd + e2 + d.c1 * (dd / k1 - e2 / (k1 * k2));
        Complex64::new(0.0, -1.0) * bracket / (2.0 * self.shear_stiffness * (k1 + k2))
    }
}

/// The root of k^2 = `r` with Im k < 0, or Re k >= 0 where Im k = 0.
fn outgoing(r: Complex64) -> Complex64 {
    let k = r.sqrt();
    if k.im > 0.0 { -k } else { k }
}

/// (e^z - 1) / z, 1 at z = 0, accurate for small |z|.
pub(crate) fn exprel(z: Complex64) -> Complex64 {
    if z == Complex64::new(0.0, 0.0) {
        return Complex64::new(1.0, 0.0);
    }
    expm1(z) / z
}

/// e^z - 1 without cancellation for small |z|:
/// Re = expm1(a) cos b - 2 sin^2(b/2), Im = e^a sin b.
fn expm1(z: Complex64) -> Complex64 {
    let (a, b) = (z.re, z.im);
    let half = (0.5 * b).sin();
    Complex64::new(a.exp_m1() * b.cos() - 2.0 * half * half, a.exp() * b.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm1_is_accurate_near_zero() {
        let z = Complex64::new(1e-9, -2e-9);
        let e = expm1(z);
        // Taylor: z + z^2/2, the second term 2.5e-18 below the first.
        let t = z + z * z / 2.0;
        assert!((e - t).norm() < 1e-24);
    }
}
