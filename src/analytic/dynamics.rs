//! The dynamic part D of the pass transfer as the residue sums see it:
//! A(s; a) = alpha - K_b D(a s), D(sigma) = sum_i N_i(sigma) / P_i(sigma),
//! a list of *terms*, each with its own roots (the poles of D at speed
//! ratio 1) and a numerator of degree < the number of its roots
//! (docs/model.md, "Analytic solutions" 2.4):
//!
//! | term | N_i(sigma) | P_i(sigma) | roots |
//! |---|---|---|---|
//! | mode of a modal model | K_ci | sigma^2 + 2 zeta_i w_i sigma + w_i^2 | w_i(-zeta_i -+ sqrt(zeta_i^2 - 1)) |
//! | second-order section | b1 sigma + b0 | sigma^2 + a1 sigma + a0 | a complex pair, or two real roots |
//! | first-order section | r | sigma + p | -p |
//!
//! A mode keeps its own constants (frequency, damping ratio, modal mass,
//! participation), from which its roots and K_ci are formed in the working
//! precision exactly as before sections existed, so the modal path's results
//! are bit for bit those of the modal-only code.

use num_complex::Complex64;

use super::precision::{Cx, Real};
use crate::sections::Section;

/// The modal constants of one mode, as given (double precision).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ModeData {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// m_i, kg.
    pub modal_mass: f64,
    /// p_i.
    pub wheel_participation: f64,
    /// K_ci in double precision (1/s^2), for the grouping only.
    pub force_gain: f64,
}

/// One term of D.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Term {
    /// A mode: K_ci / (sigma^2 + 2 zeta w sigma + w^2).
    Mode(ModeData),
    /// A fitted section (`Second` or `First`).
    Section(Section),
}

/// Whether a second-order section's roots are a complex pair: the
/// discriminant (a1 / 2)^2 - a0 < 0 in double precision (the decision every
/// precision follows).
fn complex_pair(a1: f64, a0: f64) -> bool {
    let half = 0.5 * a1;
    half * half - a0 < 0.0
}

impl Term {
    /// Its roots in precision T, in the order the grouping numbers them: a
    /// complex pair lower (negative imaginary part) first, two real roots
    /// the one farther from 0 first.
    pub fn roots<T: Real>(&self) -> Vec<Cx<T>> {
        let one = T::of(1.0);
        match *self {
            Term::Mode(m) => {
                let w = T::tau() * T::of(m.frequency_hz);
                let z = T::of(m.damping_ratio);
                if m.damping_ratio < 1.0 {
                    let s = (one - z * z).sqrt();
                    vec![Cx::new(-(z * w), -(s * w)), Cx::new(-(z * w), s * w)]
                } else {
                    let s = (z * z - one).sqrt();
                    vec![Cx::real(-((z + s) * w)), Cx::real(-((z - s) * w))]
                }
            }
            Term::Section(Section::Second { a1, a0, .. }) => {
                let half = T::of(0.5) * T::of(a1);
                let a0t = T::of(a0);
                if complex_pair(a1, a0) {
                    let im = (a0t - half * half).sqrt();
                    vec![Cx::new(-half, -im), Cx::new(-half, im)]
                } else {
                    // Without cancellation: the farther root, then a0 / it
                    // (the product of the roots is a0).
                    let d = half * half - a0t;
                    let d = if d < T::of(0.0) { T::of(0.0) } else { d };
                    let far = -(half + d.sqrt());
                    vec![Cx::real(far), Cx::real(a0t / far)]
                }
            }
            Term::Section(Section::First { p, .. }) => vec![Cx::real(-T::of(p))],
        }
    }

    /// Whether its roots are a complex-conjugate pair.
    fn is_complex_pair(&self) -> bool {
        match *self {
            Term::Mode(m) => m.damping_ratio < 1.0,
            Term::Section(Section::Second { a1, a0, .. }) => complex_pair(a1, a0),
            Term::Section(Section::First { .. }) => false,
        }
    }

    /// K_b N_i(sigma) = g0 + g1 sigma in precision T: (K_b K_ci, 0) for a
    /// mode (K_ci = k_c (1 - p_i)^2 / m_i formed as before sections
    /// existed), (K_b b0, K_b b1) for a second-order section, (K_b r, 0) for
    /// a first-order one.
    pub fn numerator<T: Real>(&self, wear_gain: f64, contact_stiffness: f64) -> (T, T) {
        let kb = T::of(wear_gain);
        let zero = T::of(0.0);
        match *self {
            Term::Mode(m) => {
                let q = T::of(1.0) - T::of(m.wheel_participation);
                let g0 = kb * (T::of(contact_stiffness) / T::of(m.modal_mass)) * q * q;
                (g0, zero)
            }
            Term::Section(Section::Second { b1, b0, .. }) => (kb * T::of(b0), kb * T::of(b1)),
            Term::Section(Section::First { r, .. }) => (kb * T::of(r), zero),
        }
    }

    /// |K_b N_i(q)| at its root q (double precision, for the grouping's
    /// reach): |K_b| K_ci for a mode (the same for both roots).
    fn strength(&self, wear_gain: f64, q: Complex64) -> f64 {
        let kb = wear_gain.abs();
        match *self {
            Term::Mode(m) => kb * m.force_gain,
            Term::Section(Section::Second { b1, b0, .. }) => kb * (q * b1 + b0).norm(),
            Term::Section(Section::First { r, .. }) => kb * r.abs(),
        }
    }
}

/// Every term's roots in double precision, numbered in order (term 0's
/// roots first), with what the grouping needs of each.
#[derive(Debug, Clone)]
pub(crate) struct RootTable {
    /// The root q_k at speed ratio 1, 1/s.
    pub value: Vec<Complex64>,
    /// The index of q_k's complex conjugate (k itself for a real root).
    pub conj: Vec<usize>,
    /// The other root of q_k's term, if it has two.
    pub partner: Vec<Option<usize>>,
    /// |K_b N(q_k)| (see [`Term`]), for the reach.
    pub strength: Vec<f64>,
}

impl RootTable {
    pub fn new(terms: &[Term], wear_gain: f64) -> Self {
        let mut t = RootTable {
            value: Vec::new(),
            conj: Vec::new(),
            partner: Vec::new(),
            strength: Vec::new(),
        };
        for term in terms {
            let first = t.value.len();
            let roots: Vec<Complex64> = term.roots::<f64>().iter().map(|q| q.to_c64()).collect();
            let pair = roots.len() == 2;
            for (j, &q) in roots.iter().enumerate() {
                t.value.push(q);
                let other = first + (j ^ 1);
                t.conj.push(if term.is_complex_pair() {
                    other
                } else {
                    first + j
                });
                t.partner.push(pair.then_some(other));
                t.strength.push(term.strength(wear_gain, q));
            }
        }
        t
    }

    /// The reach of root k at speed ratio u (docs/model.md, "Analytic
    /// solutions" 2.2): |K_b| |N(q)| / (u^2 gap), gap = |q - q'| / u (at
    /// least 1e-3 |q / u|) the distance to its term's other pole q' / u,
    /// that is |K_b| times the modulus of the pass's residue at q / u; for
    /// a term with one root, |K_b r| / u.
    pub fn reach(&self, k: usize, u: f64) -> f64 {
        let q = self.value[k];
        match self.partner[k] {
            Some(o) => {
                let gap = ((q - self.value[o]) / u).norm().max(1e-3 * (q / u).norm());
                self.strength[k] / (u * u * gap)
            }
            None => self.strength[k] / u,
        }
    }

    /// The number of roots.
    pub fn len(&self) -> usize {
        self.value.len()
    }
}

/// The terms in precision T: every root, the term each belongs to, each
/// term's roots, and K_b N_i as (g0, g1).
pub(crate) struct TermConsts<T> {
    /// q_k, numbered as in [`RootTable`].
    pub roots: Vec<Cx<T>>,
    /// The term of each root.
    pub term_of: Vec<usize>,
    /// The roots of each term.
    pub term_roots: Vec<Vec<usize>>,
    /// K_b N_i(sigma) = g0 + g1 sigma, per term.
    pub numerator: Vec<(T, T)>,
}

impl<T: Real> TermConsts<T> {
    pub fn new(terms: &[Term], wear_gain: f64, contact_stiffness: f64) -> Self {
        let mut c = TermConsts {
            roots: Vec::new(),
            term_of: Vec::new(),
            term_roots: Vec::new(),
            numerator: Vec::new(),
        };
        for (i, term) in terms.iter().enumerate() {
            let mut own = Vec::new();
            for q in term.roots::<T>() {
                own.push(c.roots.len());
                c.roots.push(q);
                c.term_of.push(i);
            }
            c.term_roots.push(own);
            c.numerator
                .push(term.numerator(wear_gain, contact_stiffness));
        }
        c
    }
}
