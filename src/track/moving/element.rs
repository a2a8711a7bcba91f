//! The Timoshenko beam element of the ring: the interdependent
//! interpolation element (the shape functions that solve the static
//! Timoshenko equations exactly, so its stiffness is the exact static one
//! of `statics.rs`, eq (T14)), with its consistent mass and rotary inertia
//! (`docs/model.md`, "The moving wheel", eq (MW1)-(MW2)).
//!
//! Degrees of freedom (w1, psi1, w2, psi2): the displacement (m, positive
//! down, along the force) and the rotation of the section (rad) at each
//! end; xi = x / l in [0, 1], Phi = 12 EI / (kGA l^2).

use super::super::RailSection;

/// The 4-point Gauss-Legendre rule on [0, 1]: exact for the degree-6
/// products of the cubic shape functions.
pub(super) const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// One element: its length and shear parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Element {
    /// Length l, m.
    pub length: f64,
    /// Phi = 12 EI / (kGA l^2).
    pub phi: f64,
}

impl Element {
    pub fn new(rail: &RailSection, length: f64) -> Element {
        Element {
            length,
            phi: 12.0 * rail.bending_stiffness / (rail.shear_stiffness * length * length),
        }
    }

    /// The displacement shape functions N_w(xi) (eq (MW1)): w(x) = N_w . d.
    pub fn displacement(&self, xi: f64) -> [f64; 4] {
        let (p, l) = (self.phi, self.length);
        let d = 1.0 / (1.0 + p);
        let (x2, x3) = (xi * xi, xi * xi * xi);
        [
            d * (2.0 * x3 - 3.0 * x2 - p * xi + 1.0 + p),
            d * l * (x3 - (2.0 + 0.5 * p) * x2 + (1.0 + 0.5 * p) * xi),
            d * (-2.0 * x3 + 3.0 * x2 + p * xi),
            d * l * (x3 - (1.0 - 0.5 * p) * x2 - 0.5 * p * xi),
        ]
    }

    /// The static flexibility (m/N) of the element clamped at both ends
    /// under a unit force at xi, at the force (eq (MW5b)): what the nodal
    /// shape functions cannot carry (the kink under a force inside an
    /// element). The element split at the force into two exact static
    /// elements, its inner node solved: [K_left,22 + K_right,11]^-1 (w, w).
    /// 0 at the nodes; for a slender element l xi (1 - xi) / kGA +
    /// l^3 xi^3 (1 - xi)^3 / (3 EI).
    pub fn internal_flexibility(&self, rail: &RailSection, xi: f64) -> f64 {
        let l = self.length;
        let (a, b) = (xi * l, (1.0 - xi) * l);
        if !(a > 1e-12 * l && b > 1e-12 * l) {
            return 0.0;
        }
        // The end blocks [[12, +-6 s], [+-6 s, (4 + Phi) s^2]] EI / ((1 + Phi) s^3).
        let block = |s: f64, sign: f64| -> [f64; 3] {
            let phi = 12.0 * rail.bending_stiffness / (rail.shear_stiffness * s * s);
            let f = rail.bending_stiffness / ((1.0 + phi) * s * s * s);
            [12.0 * f, sign * 6.0 * s * f, (4.0 + phi) * s * s * f]
        };
        let (p, q) = (block(a, -1.0), block(b, 1.0));
        let (kww, kwp, kpp) = (p[0] + q[0], p[1] + q[1], p[2] + q[2]);
        kpp / (kww * kpp - kwp * kwp)
    }

    /// The rotation shape functions N_psi(xi): psi(x) = N_psi . d.
    fn rotation(&self, xi: f64) -> [f64; 4] {
        let (p, l) = (self.phi, self.length);
        let d = 1.0 / (1.0 + p);
        let x2 = xi * xi;
        [
            d * 6.0 * (x2 - xi) / l,
            d * (3.0 * x2 - (4.0 + p) * xi + 1.0 + p),
            -d * 6.0 * (x2 - xi) / l,
            d * (3.0 * x2 - (2.0 - p) * xi),
        ]
    }

    /// d psi / dx (1/m per unit d).
    fn curvature(&self, xi: f64) -> [f64; 4] {
        let (p, l) = (self.phi, self.length);
        let d = 1.0 / ((1.0 + p) * l);
        [
            d * 6.0 * (2.0 * xi - 1.0) / l,
            d * (6.0 * xi - (4.0 + p)),
            -d * 6.0 * (2.0 * xi - 1.0) / l,
            d * (6.0 * xi - (2.0 - p)),
        ]
    }

    /// The shear strain dw/dx - psi, constant along the element.
    fn shear(&self) -> [f64; 4] {
        let (p, l) = (self.phi, self.length);
        let d = -p / (1.0 + p);
        [d / l, 0.5 * d, -d / l, 0.5 * d]
    }

    /// The stiffness EI int N_psi'^T N_psi' dx + kGA int gamma^T gamma dx
    /// (eq (MW2)), N/m per unit d.
    pub fn stiffness(&self, rail: &RailSection) -> [[f64; 4]; 4] {
        let l = self.length;
        let g = self.shear();
        let mut k = [[0.0; 4]; 4];
        for &(xi, w) in &GAUSS4 {
            let c = self.curvature(xi);
            for a in 0..4 {
                for b in 0..4 {
                    k[a][b] += w * l * rail.bending_stiffness * c[a] * c[b];
                }
            }
        }
        for a in 0..4 {
            for b in 0..4 {
                k[a][b] += l * rail.shear_stiffness * g[a] * g[b];
            }
        }
        k
    }

    /// The consistent mass rho A int N_w^T N_w dx + rho I int N_psi^T
    /// N_psi dx (eq (MW2)), kg per unit d.
    pub fn mass(&self, rail: &RailSection) -> [[f64; 4]; 4] {
        let l = self.length;
        let mut m = [[0.0; 4]; 4];
        for &(xi, w) in &GAUSS4 {
            let nw = self.displacement(xi);
            let np = self.rotation(xi);
            for a in 0..4 {
                for b in 0..4 {
                    m[a][b] += w
                        * l
                        * (rail.mass_per_length * nw[a] * nw[b]
                            + rail.rotary_inertia * np[a] * np[b]);
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Track;

    #[test]
    fn stiffness_is_the_exact_static_element() {
        let rail = Track::example().rail;
        for l in [0.05, 0.1, 0.3] {
            let e = Element::new(&rail, l);
            let k = e.stiffness(&rail);
            let f = rail.bending_stiffness / ((1.0 + e.phi) * l * l * l);
            let exact = [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [
                    6.0 * l,
                    (4.0 + e.phi) * l * l,
                    -6.0 * l,
                    (2.0 - e.phi) * l * l,
                ],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [
                    6.0 * l,
                    (2.0 - e.phi) * l * l,
                    -6.0 * l,
                    (4.0 + e.phi) * l * l,
                ],
            ];
            for a in 0..4 {
                for b in 0..4 {
                    let want = exact[a][b] * f;
                    assert!((k[a][b] - want).abs() < 1e-9 * (12.0 * f), "{a}{b}");
                }
            }
        }
    }

    #[test]
    fn internal_flexibility_has_its_two_limits() {
        // Bending only (a very stiff shear): the clamped Euler-Bernoulli
        // beam, l^3 xi^3 (1 - xi)^3 / (3 EI); shear only (a very stiff
        // bending): l xi (1 - xi) / kGA.
        let base = Track::example().rail;
        let l: f64 = 0.05;
        for xi in [0.1f64, 0.3, 0.5] {
            let bending = RailSection {
                shear_stiffness: 1e20,
                ..base
            };
            let e = Element::new(&bending, l);
            let want = l.powi(3) * (xi * (1.0 - xi)).powi(3) / (3.0 * base.bending_stiffness);
            let got = e.internal_flexibility(&bending, xi);
            assert!((got / want - 1.0).abs() < 1e-6, "{got} {want}");
            let shear = RailSection {
                bending_stiffness: 1e20,
                ..base
            };
            let e = Element::new(&shear, l);
            let want = l * xi * (1.0 - xi) / base.shear_stiffness;
            let got = e.internal_flexibility(&shear, xi);
            assert!((got / want - 1.0).abs() < 1e-6, "{got} {want}");
        }
        assert_eq!(Element::new(&base, l).internal_flexibility(&base, 0.0), 0.0);
    }

    #[test]
    fn mass_carries_the_element_mass() {
        let rail = Track::example().rail;
        let e = Element::new(&rail, 0.1);
        let m = e.mass(&rail);
        // A rigid translation (1, 0, 1, 0): the element's mass rho A l.
        let total = m[0][0] + m[0][2] + m[2][0] + m[2][2];
        assert!((total / (rail.mass_per_length * 0.1) - 1.0).abs() < 1e-12);
        // The shape functions interpolate: N_w(0) = (1, 0, 0, 0).
        let n = e.displacement(0.0);
        assert!((n[0] - 1.0).abs() < 1e-15 && n[1..].iter().all(|v| v.abs() < 1e-15));
    }
}
