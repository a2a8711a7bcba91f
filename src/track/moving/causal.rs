//! The ring of a causal track (`damping = "causal"`, eq (D2)): each part's
//! law fitted by relaxation terms over the ring's band (eq (MW11),
//! [`RelaxationLaw`]) and the kept modes of every Bloch wave coupled by
//! the parts' frequency-dependent stiffness (eq (MW12)):
//!
//!     (sum_e P_e F_e(s) + s^2) q = f,   P_e = U^H K_e U,
//!
//! U the wave's kept undamped modes (M-orthonormal), K_e the bay's
//! stiffness of part e (the rail, the pad, the ballast) and F_e its fitted
//! law (`docs/model.md`, "Damping in the time domain"). Unlike the modes
//! damped one by one (eq (MW4)), the loss couples the modes of a wave, as
//! the track's non-proportional loss does.

use num_complex::Complex64;

use super::relaxation::RelaxationLaw;
use super::{Ring, RingOptions, solve};
use crate::track::{DampingLaw, Track};
use crate::{Error, Result};

type C = Complex64;

/// The parts' weights in the bay's stiffness ([`Ring::stiffness`]): the
/// rail, the pad, the ballast, each alone.
pub(super) const PARTS: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The relative tolerance of each part's relaxation fit over the band.
pub const CAUSAL_FIT_TOLERANCE: f64 = 5e-3;

/// A causal ring's damping: each part's law fitted over the band.
#[derive(Debug, Clone, PartialEq)]
pub struct CausalDamping {
    /// The band the laws are fitted over, Hz.
    band_hz: [f64; 2],
    /// The rail's, the pad's and the ballast's.
    laws: [RelaxationLaw; 3],
}

impl CausalDamping {
    /// The band the laws follow (D2) over, Hz.
    pub fn band_hz(&self) -> [f64; 2] {
        self.band_hz
    }

    /// The fitted laws of the rail, the pad and the ballast.
    pub fn laws(&self) -> &[RelaxationLaw; 3] {
        &self.laws
    }
}

impl Ring {
    /// The ring of a causal `track` (`damping = "causal"`): [`Ring::new`]'s
    /// modes, and each part's law (D2) fitted by relaxation terms (eq
    /// (MW11)) to [`CAUSAL_FIT_TOLERANCE`] over `low_hz` to the cutoff.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::{DampingLaw, Track, moving::{Ring, RingOptions}};
    /// let t = Track { damping: DampingLaw::Causal { reference_hz: 100.0 }, ..Track::example() };
    /// let o = RingOptions { bays: 16, elements_per_bay: 6, cutoff_hz: 3000.0 };
    /// let ring = Ring::causal(&t, o, 50.0).unwrap();
    /// assert!(ring.causal_damping().unwrap().laws().iter().all(|l| l.error() <= 5e-3));
    /// ```
    pub fn causal(track: &Track, options: RingOptions, low_hz: f64) -> Result<Ring> {
        if track.damping == DampingLaw::Hysteretic {
            return Err(Error::invalid(
                "track.damping",
                track.damping.name(),
                "Ring::causal takes a causal track (the hysteretic law is not causal)",
            ));
        }
        if !(low_hz > 0.0 && low_hz < options.cutoff_hz) {
            return Err(Error::invalid(
                "band low (Hz)",
                low_hz,
                format!("must lie in (0, the cutoff {} Hz)", options.cutoff_hz),
            ));
        }
        track.validate()?;
        let tau = std::f64::consts::TAU;
        let band = [tau * low_hz, tau * options.cutoff_hz];
        let eta = Ring::floored_losses(track);
        let fit = |e: f64| RelaxationLaw::fit(track.damping, e, band, CAUSAL_FIT_TOLERANCE);
        let laws = [fit(eta[0])?, fit(eta[1])?, fit(eta[2])?];
        let damping = CausalDamping {
            band_hz: [low_hz, options.cutoff_hz],
            laws,
        };
        Ring::build(track, options, Some(damping))
    }

    /// A causal ring's damping; `None` for a hysteretic track.
    pub fn causal_damping(&self) -> Option<&CausalDamping> {
        self.causal.as_deref()
    }

    /// The driving-point receptance at `x` (m/N) of a causal ring's modal
    /// model at `frequency_hz` (eq (MW12)): per Bloch wave a^T (sum_e P_e
    /// F_e(i w) - w^2)^-1 conj(a), a the kept modes' values at x, with the
    /// fitted laws F_e, plus the residual flexibility. What the causal
    /// ring's time-domain model gives; refused for a hysteretic ring.
    pub fn causal_receptance(&self, x: f64, frequency_hz: f64) -> Result<C> {
        let Some(causal) = self.causal.as_deref() else {
            return Err(Error::invalid(
                "ring",
                "hysteretic",
                "has no causal model (built by Ring::new)",
            ));
        };
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let w = std::f64::consts::TAU * frequency_hz;
        let factors = causal.laws.each_ref().map(|l| l.factor(w));
        let mut g = C::new(self.residual_at(e, &n, xi), 0.0);
        for group in &self.groups {
            let c = group.count;
            let mut d = vec![vec![C::new(0.0, 0.0); c]; c];
            for (p, f) in group.parts.iter().zip(factors) {
                for (dr, pr) in d.iter_mut().zip(p) {
                    for (v, k) in dr.iter_mut().zip(pr) {
                        *v += k * f;
                    }
                }
            }
            for (r, row) in d.iter_mut().enumerate() {
                row[r] -= w * w;
            }
            let a: Vec<C> = (0..c)
                .map(|i| self.local_value(group.first + i, e, &n))
                .collect();
            let u = solve(d, a.iter().map(|v| v.conj()).collect());
            let weight = if self.modes[group.first].paired {
                2.0
            } else {
                1.0
            };
            g += weight * a.iter().zip(&u).map(|(p, q)| p * q).sum::<C>();
        }
        Ok(g)
    }
}
