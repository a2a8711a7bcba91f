//! The track in the time domain: the rail as a ring of Timoshenko beam
//! elements on the track's supports, reduced to its real modes
//! (`docs/model.md`, "The moving wheel", eq (MW1)-(MW6)).
//!
//! The ring is `bays` identical bays of one sleeper spacing L each
//! (length N L), `elements_per_bay` elements of the interdependent
//! interpolation Timoshenko element (`element.rs`) per bay. Discrete
//! supports: at node 0 of every bay (x = 0 above a sleeper) the pad
//! spring between the rail and the sleeper mass, the ballast spring under
//! it. Continuous support: the same layers spread uniformly (per metre, a
//! seat over L), the sleeper layer interpolated linearly between the
//! nodes (one unknown per node), the consistent foundation of eq (MW3).
//!
//! **Modes by Bloch waves.** The ring is periodic with period L, so its
//! modes are Bloch waves u e^{i kappa_j n} over the bays n, kappa_j = 2 pi
//! j / N: for each j a Hermitian problem of one bay (13 to 40 unknowns),
//! not one of the whole ring. j and N - j are complex conjugates; each
//! pair gives two real modes sqrt(2) Re and sqrt(2) Im of the Bloch wave
//! (one real mode for j = 0 and j = N / 2). Every mode is M-orthonormal.
//!
//! **Damping.** The track's loss factors are hysteretic (k (1 + i eta));
//! the time domain needs a causal law. Each mode gets the viscous damping
//! that equals the hysteretic loss at its own natural frequency: the
//! modal loss factor eta_n = phi_n^T K_I phi_n / w_n^2 (K_I = sum of each
//! part's eta times its stiffness), damping ratio zeta_n = eta_n / 2
//! (eq (MW4)). Neglected: the damping's coupling between modes of one
//! Bloch wavenumber (non-proportional damping) and the frequency
//! dependence of the loss away from each resonance; [`Ring::receptance`]
//! against [`Ring::element_receptance`] (the same elements solved with
//! the complex stiffness) measures what that costs.
//!
//! **Truncation.** Modes up to `cutoff_hz` are kept; those above it enter
//! by their static flexibility (the residual, eq (MW5)), so the ring's
//! static deflection is the finite-element one whatever the cutoff.

// Index loops mirror the matrix algebra.
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;

use super::{DampingLaw, MIN_LOSS_FACTOR, SupportKind, Track};
use crate::error::require_positive;
use crate::{Error, Result};

mod causal;
mod eigen;
mod element;
mod relaxation;
mod schur;

pub use causal::{CAUSAL_FIT_TOLERANCE, CausalDamping, WaveModes};
pub use relaxation::RelaxationLaw;

use element::Element;

type C = Complex64;

/// How the ring is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingOptions {
    /// N, the bays of the ring (its length is N L); at least 2.
    pub bays: usize,
    /// Elements per bay (at least 1; an even count puts midspan on a node).
    pub elements_per_bay: usize,
    /// The highest natural frequency kept as a mode, Hz; the modes above
    /// enter by their static flexibility.
    pub cutoff_hz: f64,
}

/// The round-trip decay the ring must give, dB (1 % of a wave's amplitude
/// comes back after going round: [`RingOptions::for_band`]).
pub const ROUND_TRIP_DECAY_DB: f64 = 40.0;

/// The cutoff over the band's top, [`RingOptions::for_band`]: modes to
/// twice the highest frequency of the band are kept.
pub const CUTOFF_MARGIN: f64 = 2.0;

/// Elements per bending wavelength at the cutoff ([`RingOptions::for_band`]).
pub const ELEMENTS_PER_WAVELENGTH: f64 = 10.0;

/// The most bays [`RingOptions::for_band`] will give (a ring of a track
/// whose waves barely decay would be refused rather than built huge).
pub const MAX_BAYS: usize = 4000;

impl RingOptions {
    /// The ring that resolves `band_hz` = [f_lo, f_hi] (0 < f_lo < f_hi) on
    /// `track` (eq (MW6)): the cutoff [`CUTOFF_MARGIN`] f_hi; the element
    /// no longer than the free rail's bending wavelength at the cutoff over
    /// [`ELEMENTS_PER_WAVELENGTH`] (at least 4 per bay, an even count); the
    /// bays enough that the least decaying wave of the band (the track's
    /// decay rate, [`Track::decay_db_per_m`], on 64 log-spaced frequencies)
    /// loses [`ROUND_TRIP_DECAY_DB`] going once round, at least 8. Refused
    /// where that needs more than [`MAX_BAYS`].
    ///
    /// # Example
    /// ```
    /// use corrugation::track::{Track, moving::RingOptions};
    /// let o = RingOptions::for_band(&Track::example(), [100.0, 2000.0]).unwrap();
    /// assert_eq!(o.cutoff_hz, 4000.0);
    /// assert!(o.elements_per_bay >= 4 && o.elements_per_bay % 2 == 0);
    /// ```
    pub fn for_band(track: &Track, band_hz: [f64; 2]) -> Result<RingOptions> {
        let [lo, hi] = band_hz;
        require_positive("band low (Hz)", lo)?;
        require_positive("band high (Hz)", hi)?;
        if hi <= lo {
            return Err(Error::invalid(
                "band high (Hz)",
                hi,
                "must exceed the low end",
            ));
        }
        let cutoff = CUTOFF_MARGIN * hi;
        let rail = &track.rail;
        let w = std::f64::consts::TAU * cutoff;
        let beam = super::timoshenko::Beam::new(rail, 0.0);
        let k = beam
            .wavenumbers(w, Complex64::new(0.0, 0.0))
            .iter()
            .map(|k| k.re.abs())
            .fold(0.0f64, f64::max);
        let wavelength = std::f64::consts::TAU / k;
        let per_bay = (ELEMENTS_PER_WAVELENGTH * track.sleeper_spacing / wavelength).ceil();
        let per_bay = (per_bay as usize).max(4).div_ceil(2) * 2;
        let mut least = f64::INFINITY;
        for i in 0..64 {
            let f = lo * (hi / lo).powf(i as f64 / 63.0);
            least = least.min(track.decay_db_per_m(f));
        }
        let length = ROUND_TRIP_DECAY_DB / least;
        let bays = (length / track.sleeper_spacing).ceil();
        if bays.is_nan() || bays > MAX_BAYS as f64 {
            return Err(Error::invalid(
                "track",
                format!("{least:.3e} dB/m"),
                format!(
                    "its waves decay too slowly in the band for a ring of at most {MAX_BAYS} bays \
                     to lose {ROUND_TRIP_DECAY_DB} dB going round"
                ),
            ));
        }
        Ok(RingOptions {
            bays: (bays as usize).max(8),
            elements_per_bay: per_bay,
            cutoff_hz: cutoff,
        })
    }
}

/// One kept Bloch mode of the ring.
#[derive(Debug, Clone, PartialEq)]
pub struct RingMode {
    /// The natural frequency, Hz.
    pub frequency_hz: f64,
    /// The modal loss factor eta_n (eq (MW4)).
    pub loss_factor: f64,
    /// The Bloch index j (0 <= j <= N / 2).
    pub wave: usize,
    /// Whether it stands for two real modes (0 < j < N / 2).
    pub paired: bool,
    /// Per element of the bay, its rail DOFs (w, psi at each end) in the
    /// bay's own Bloch frame (the far end's phase e^{i kappa} applied),
    /// times 1 / sqrt(N).
    shape: Vec<[C; 4]>,
}

/// The ring (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    track: Track,
    options: RingOptions,
    element: Element,
    modes: Vec<RingMode>,
    /// Per Bloch wave j (0..=N/2) with kept modes: its modes' range in
    /// `modes` and U^H K_I U among them (the loss stiffness in modal
    /// coordinates, N/m per unit modal mass: eq (MW4)).
    groups: Vec<Group>,
    /// Per element of the bay, the static flexibility of the modes above
    /// the cutoff on its DOFs (m/N per unit shape).
    residual: Vec<[[f64; 4]; 4]>,
    /// A causal track's laws and modes (boxed: the ring stays small).
    causal: Option<Box<CausalDamping>>,
}

/// The kept modes of one Bloch wave and their damping coupling.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Group {
    /// The Bloch index j.
    pub wave: usize,
    /// The first kept mode's index in `Ring::modes`.
    pub first: usize,
    /// How many.
    pub count: usize,
    /// U^H K_I U (count x count, Hermitian), rad^2/s^2.
    pub loss: Vec<Vec<C>>,
    /// A causal ring's U^H K_e U of the rail, the pad and the ballast
    /// (each count x count, Hermitian), rad^2/s^2; empty otherwise.
    pub parts: Vec<Vec<Vec<C>>>,
}

/// A continuous foundation element's DOFs with their Bloch factors and
/// its pad and layer matrices per unit stiffness ([`Ring::foundation`]).
type Foundation = ([(usize, C); 6], [[f64; 6]; 6], [[f64; 6]; 6]);

/// The eigenvalues (rad^2/s^2) and M-orthonormal eigenvectors of one bay.
type Eigen = (Vec<f64>, Vec<Vec<C>>);

/// The bay's matrices at one Bloch wavenumber: stiffness, its loss part
/// (sum of eta times stiffness) and mass, Hermitian.
struct BayMatrices {
    k: Vec<Vec<C>>,
    k_loss: Vec<Vec<C>>,
    m: Vec<Vec<C>>,
    /// A causal ring's stiffness of each part (rail, pad, ballast); empty
    /// otherwise.
    parts: Vec<Vec<Vec<C>>>,
}

impl Ring {
    /// Builds the ring of `track` (validated; the hysteretic damping law:
    /// the causal law has no static stiffness and is refused) and its
    /// modes.
    ///
    /// # Example
    /// The static deflection of the ring above a sleeper is the track's
    /// ([`Track::static_stiffness`]) to 1e-4.
    /// ```
    /// use corrugation::track::{Track, moving::{Ring, RingOptions}};
    /// let t = Track::example();
    /// let ring = Ring::new(&t, RingOptions { bays: 16, elements_per_bay: 6, cutoff_hz: 3000.0 }).unwrap();
    /// let k = 1.0 / ring.receptance(0.0, 0.0).re;
    /// assert!((k / t.static_stiffness(0.0) - 1.0).abs() < 1e-4, "{k}");
    /// ```
    pub fn new(track: &Track, options: RingOptions) -> Result<Ring> {
        if track.damping != DampingLaw::Hysteretic {
            return Err(Error::invalid(
                "track.damping",
                track.damping.name(),
                "a causal track's ring is built with Ring::causal (its law fitted by relaxation \
                 terms over a band: the causal law has no static stiffness)",
            ));
        }
        Ring::build(track, options, None)
    }

    /// [`Ring::new`] with a causal track's damping, `causal`, or none.
    fn build(track: &Track, options: RingOptions, causal: Option<CausalDamping>) -> Result<Ring> {
        track.validate()?;
        if options.bays < 2 {
            return Err(Error::invalid("bays", options.bays, "must be at least 2"));
        }
        if options.elements_per_bay == 0 {
            return Err(Error::invalid("elements_per_bay", 0, "must be at least 1"));
        }
        require_positive("cutoff_hz", options.cutoff_hz)?;
        let h = track.sleeper_spacing / options.elements_per_bay as f64;
        let mut ring = Ring {
            track: *track,
            options,
            element: Element::new(&track.rail, h),
            modes: Vec::new(),
            groups: Vec::new(),
            residual: vec![[[0.0; 4]; 4]; options.elements_per_bay],
            causal: causal.map(Box::new),
        };
        // The waves' eigenproblems are independent: solved in parallel,
        // added in order (the same modes and residual as one by one).
        use crate::numeric::par;
        let solved: Vec<(BayMatrices, Eigen)> =
            par::try_map(options.bays / 2 + 1, &|j| ring.solve_wave(j))?;
        for (j, (bay, eigen)) in solved.into_iter().enumerate() {
            ring.add_wave(j, &bay, eigen);
        }
        Ok(ring)
    }

    /// The bay's matrices of Bloch wave j and its eigenpairs (eq (MW3)).
    fn solve_wave(&self, j: usize) -> Result<(BayMatrices, Eigen)> {
        let n = self.options.bays;
        let paired = 2 * j != n && j != 0;
        let mut bay = self.bay_matrices(j);
        if self.causal.is_some() {
            bay.parts = causal::PARTS.map(|w| self.stiffness(j, w)).to_vec();
        }
        let eigen = if paired {
            eigen::hermitian(&bay.k, &bay.m)?
        } else {
            // kappa = 0 or pi: a real problem, real modes.
            let re = |a: &[Vec<C>]| -> Vec<Vec<f64>> {
                a.iter().map(|r| r.iter().map(|v| v.re).collect()).collect()
            };
            let (vals, vecs) = eigen::generalized(&re(&bay.k), &re(&bay.m))?;
            let vecs = vecs
                .into_iter()
                .map(|v| v.into_iter().map(|x| C::new(x, 0.0)).collect())
                .collect();
            (vals, vecs)
        };
        Ok((bay, eigen))
    }

    /// The modes of Bloch wave j (eq (MW3)-(MW5)) from its eigenpairs:
    /// those up to the cutoff kept with their loss factors and the wave's
    /// loss coupling, those above added to the residual flexibility.
    fn add_wave(&mut self, j: usize, bay: &BayMatrices, (values, vectors): Eigen) {
        let n = self.options.bays;
        let scale = 1.0 / (n as f64).sqrt();
        let paired = 2 * j != n && j != 0;
        let first = self.modes.len();
        let mut kept_u: Vec<Vec<C>> = Vec::new();
        for (lambda, u) in values.into_iter().zip(vectors) {
            let omega = lambda.max(0.0).sqrt();
            let loss = eigen::m_dot(&bay.k_loss, &u, &u).re / lambda.max(1e-300);
            let shape = self.element_shapes(j, &u, scale);
            let f = omega / std::f64::consts::TAU;
            if f <= self.options.cutoff_hz {
                kept_u.push(u);
                self.modes.push(RingMode {
                    frequency_hz: f,
                    loss_factor: loss,
                    wave: j,
                    paired,
                    shape,
                });
            } else {
                let weight = if paired { 2.0 } else { 1.0 } / lambda;
                for (r, s) in self.residual.iter_mut().zip(&shape) {
                    for a in 0..4 {
                        for b in 0..4 {
                            r[a][b] += weight * (s[a] * s[b].conj()).re;
                        }
                    }
                }
            }
        }
        if !kept_u.is_empty() {
            let loss = kept_u
                .iter()
                .map(|a| {
                    kept_u
                        .iter()
                        .map(|b| eigen::m_dot(&bay.k_loss, a, b))
                        .collect()
                })
                .collect();
            let parts = (bay.parts.iter())
                .map(|k| {
                    let row = |a: &Vec<C>| kept_u.iter().map(|b| eigen::m_dot(k, a, b)).collect();
                    kept_u.iter().map(row).collect()
                })
                .collect();
            self.groups.push(Group {
                wave: j,
                first,
                count: kept_u.len(),
                loss,
                parts,
            });
        }
    }

    /// The options it was built with.
    pub fn options(&self) -> RingOptions {
        self.options
    }

    /// The track.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The ring's length N L, m.
    pub fn length(&self) -> f64 {
        self.options.bays as f64 * self.track.sleeper_spacing
    }

    /// The kept Bloch modes.
    pub fn modes(&self) -> &[RingMode] {
        &self.modes
    }

    /// The number of real modes kept (two per paired Bloch mode).
    pub fn real_mode_count(&self) -> usize {
        self.modes.iter().map(|m| 1 + m.paired as usize).sum()
    }

    /// Where `x` (m along the ring, any real) lies: (bay index in 0..N,
    /// element index in the bay, xi in [0, 1]).
    ///
    /// x mod the ring's length is `f64::rem_euclid`'s value, taken without
    /// its remainder call on the first two turns either side of x = 0
    /// (where it is x or x + length, exactly), and a cell's index is the
    /// quotient's truncation (its floor wherever it is not negative, and
    /// the same saturated index where it is: `as usize` takes a negative
    /// value to 0).
    #[inline]
    pub(crate) fn locate(&self, x: f64) -> (usize, usize, f64) {
        let spacing = self.track.sleeper_spacing;
        let length = self.length();
        let x = if (0.0..length).contains(&x) {
            x
        } else if x < 0.0 && x > -length {
            x + length
        } else {
            x.rem_euclid(length)
        };
        let bay = ((x / spacing) as usize).min(self.options.bays - 1);
        let local = x - bay as f64 * spacing;
        let e = self.options.elements_per_bay;
        let h = self.element.length;
        let element = ((local / h) as usize).min(e - 1);
        let xi = ((local - element as f64 * h) / h).clamp(0.0, 1.0);
        (bay, element, xi)
    }

    /// The displacement shape functions at xi (eq (MW1)).
    pub(crate) fn shape_functions(&self, xi: f64) -> [f64; 4] {
        self.element.displacement(xi)
    }

    /// The Bloch value of kept mode `m` at (element, shape functions) in
    /// bay 0: N_w . shape (times 1 / sqrt(N)); the mode at bay n is this
    /// times e^{i kappa_j n}.
    pub(crate) fn local_value(&self, m: usize, element: usize, n: &[f64; 4]) -> C {
        let s = &self.modes[m].shape[element];
        s[0] * n[0] + s[1] * n[1] + s[2] * n[2] + s[3] * n[3]
    }

    /// Kept mode `m`'s rail DOFs on element `element` of the bay (in the
    /// Bloch frame, times 1 / sqrt(N)).
    pub(crate) fn element_shape(&self, m: usize, element: usize) -> [C; 4] {
        self.modes[m].shape[element]
    }

    /// kappa_j = 2 pi j / N, the Bloch phase per bay.
    pub(crate) fn wave_phase(&self, j: usize) -> f64 {
        std::f64::consts::TAU * j as f64 / self.options.bays as f64
    }

    /// The static flexibility of the modes above the cutoff at `x`
    /// (m/N): N_w^T R_e N_w (eq (MW5)), plus the element's own under a
    /// force inside it (eq (MW5b)).
    pub fn residual(&self, x: f64) -> f64 {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        self.residual_at(e, &n, xi)
    }

    pub(crate) fn residual_at(&self, element: usize, n: &[f64; 4], xi: f64) -> f64 {
        let r = &self.residual[element];
        let mut s = self.element.internal_flexibility(&self.track.rail, xi);
        for a in 0..4 {
            for b in 0..4 {
                s += n[a] * r[a][b] * n[b];
            }
        }
        s
    }

    /// The driving-point receptance of the modal model at `x` (m along the
    /// ring), m/N, at `frequency_hz` >= 0 (eq (MW5)): the kept modes with
    /// their viscous damping, sum phi_n(x)^2 / (w_n^2 - w^2 + i eta_n w_n w),
    /// plus the residual flexibility. It is what the moving pass
    /// integrates in time.
    pub fn receptance(&self, x: f64, frequency_hz: f64) -> C {
        self.modal_sum(x, frequency_hz, |wn, w| wn * w)
    }

    /// The driving-point receptance at `x` of the kept modes, each with
    /// the hysteretic loss of its own strain energy at every frequency,
    /// sum phi_n(x)^2 / (w_n^2 - w^2 + i eta_n w_n^2), plus the residual
    /// (m/N). Not causal, and not a model of the pass: a check that
    /// separates the two neglects of eq (MW4). Against
    /// [`Ring::element_receptance`] it keeps the modes' damping
    /// uncoupled but drops the viscous law's frequency dependence; against
    /// [`Ring::coupled_receptance`] with `hysteretic` it drops only the
    /// coupling (docs/model.md, "Damping in the time domain").
    pub fn uncoupled_hysteretic_receptance(&self, x: f64, frequency_hz: f64) -> C {
        self.modal_sum(x, frequency_hz, |wn, _| wn * wn)
    }

    /// sum phi_n(x)^2 / (w_n^2 - w^2 + i eta_n d(w_n, w)) over the kept
    /// modes, plus the residual flexibility at `x` (m/N).
    fn modal_sum(&self, x: f64, frequency_hz: f64, d: impl Fn(f64, f64) -> f64) -> C {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let w = std::f64::consts::TAU * frequency_hz;
        let mut g = C::new(self.residual_at(e, &n, xi), 0.0);
        for (i, mode) in self.modes.iter().enumerate() {
            let wn = std::f64::consts::TAU * mode.frequency_hz;
            let a = self.local_value(i, e, &n).norm_sqr() * if mode.paired { 2.0 } else { 1.0 };
            g += a / C::new(wn * wn - w * w, mode.loss_factor * d(wn, w));
        }
        g
    }

    /// The transfer receptance of the modal model (m/N): the displacement
    /// at `x` per unit force at `load` (m along the ring) at
    /// `frequency_hz`, sum_n phi_n(x) phi_n(load) / (w_n^2 - w^2 + i eta_n
    /// w_n w) over the kept modes (a paired Bloch mode's two real modes:
    /// 2 Re(Psi(x) conj(Psi(load))), Psi with its bay's phase), plus the
    /// residual where the two points are one (the dropped modes' static
    /// transfer between distinct points is left out, as in the moving
    /// pass: between wheels a metre and more apart it is negligible).
    pub fn transfer_receptance(&self, x: f64, load: f64, frequency_hz: f64) -> C {
        let value = |p: f64| {
            let (bay, e, xi) = self.locate(p);
            (bay, e, xi, self.shape_functions(xi))
        };
        let (bx, ex, xix, nx) = value(x);
        let (bl, el, _, nl) = value(load);
        let w = std::f64::consts::TAU * frequency_hz;
        let mut g = C::new(0.0, 0.0);
        if (bx, ex) == (bl, el) && (x - load).abs() < 1e-12 * self.length() {
            g += self.residual_at(ex, &nx, xix);
        }
        for (i, mode) in self.modes.iter().enumerate() {
            let kappa = self.wave_phase(mode.wave);
            let a = self.local_value(i, ex, &nx) * C::from_polar(1.0, kappa * bx as f64);
            let b = self.local_value(i, el, &nl) * C::from_polar(1.0, kappa * bl as f64);
            let share = if mode.paired {
                2.0 * (a * b.conj()).re
            } else {
                a.re * b.re
            };
            let wn = std::f64::consts::TAU * mode.frequency_hz;
            g += share / C::new(wn * wn - w * w, mode.loss_factor * wn * w);
        }
        g
    }

    /// The driving-point receptance at `x` of the modal model with the
    /// damping coupled within each Bloch wave (eq (MW4c)): in modal
    /// coordinates (Lambda - w^2 + i w C) per wave, C_mn = K_I,mn /
    /// sqrt(w_m w_n) (viscous, equal to the hysteretic K_I where w is the
    /// geometric mean of the two modes' frequencies), plus the residual.
    /// With `hysteretic` the loss i K_I itself (not causal: a check).
    pub fn coupled_receptance(&self, x: f64, frequency_hz: f64, hysteretic: bool) -> C {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let w = std::f64::consts::TAU * frequency_hz;
        let mut g = C::new(self.residual_at(e, &n, xi), 0.0);
        for group in &self.groups {
            let c = group.count;
            let idx = |i: usize| group.first + i;
            let omega = |i: usize| std::f64::consts::TAU * self.modes[idx(i)].frequency_hz;
            let mut d = vec![vec![C::new(0.0, 0.0); c]; c];
            for r in 0..c {
                for q in 0..c {
                    let scale = if hysteretic {
                        1.0
                    } else {
                        w / (omega(r) * omega(q)).sqrt()
                    };
                    d[r][q] = C::i() * scale * group.loss[r][q];
                }
                d[r][r] += omega(r) * omega(r) - w * w;
            }
            // The modes' values at x: the force's projection t = conj(a),
            // the response a^T.
            let a: Vec<C> = (0..c).map(|i| self.local_value(idx(i), e, &n)).collect();
            let t: Vec<C> = a.iter().map(|v| v.conj()).collect();
            let u = solve(d, t);
            let weight = if self.modes[group.first].paired {
                2.0
            } else {
                1.0
            };
            let value: C = a.iter().zip(&u).map(|(p, q)| p * q).sum();
            // A paired wave stands for j and N - j: twice the real part of
            // its own share (the conjugate wave's share is the conjugate
            // of the response to a conjugate load only without damping;
            // with it, the j and N - j problems give the same value).
            g += weight * value;
        }
        g
    }

    /// The driving-point receptance at `x` of the same finite elements
    /// solved in the frequency domain with the track's own damping law on
    /// every part, K_e F_e(w) ([`DampingLaw::factor`]: k (1 + i eta), or
    /// the causal (D2)), with no modes and no truncation, m/N:
    /// (1/N) sum_j t_j^H (sum_e K_e,j F_e - w^2 M_j)^-1 t_j over all N
    /// Bloch waves, plus the element's own flexibility under the force (eq
    /// (MW5b)). Loss factors below [`MIN_LOSS_FACTOR`] are raised to it.
    /// The reference of the modal models ([`Ring::receptance`],
    /// [`Ring::coupled_receptance`], [`Ring::causal_receptance`]).
    pub fn element_receptance(&self, x: f64, frequency_hz: f64) -> C {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let w = std::f64::consts::TAU * frequency_hz;
        let law = self.track.damping;
        let factors = self.losses().map(|eta| law.factor(eta, w));
        let bays = self.options.bays;
        let mut g = C::new(0.0, 0.0);
        for j in 0..bays {
            let mut d = self.mass(j);
            for row in d.iter_mut() {
                for v in row.iter_mut() {
                    *v *= -w * w;
                }
            }
            for (part, f) in causal::PARTS.iter().zip(factors) {
                for (dr, kr) in d.iter_mut().zip(self.stiffness(j, *part)) {
                    for (v, k) in dr.iter_mut().zip(kr) {
                        *v += k * f;
                    }
                }
            }
            let t = self.load_vector(j, e, &n);
            let u = solve(d, t.clone());
            g += t.iter().zip(&u).map(|(a, b)| a.conj() * b).sum::<C>();
        }
        g / bays as f64 + self.element.internal_flexibility(&self.track.rail, xi)
    }

    /// t = T^H N_w: a unit force at (element `e`, shape values `n`) on the
    /// bay's DOFs at Bloch wave j.
    fn load_vector(&self, j: usize, e: usize, n: &[f64; 4]) -> Vec<C> {
        let mut t = vec![C::new(0.0, 0.0); self.bay_size()];
        for (a, (dof, f)) in self.element_dofs(j, e).into_iter().enumerate() {
            t[dof] += f.conj() * n[a];
        }
        t
    }

    /// The unknowns of one bay: 2 per rail node, and the sleepers (one per
    /// bay on discrete supports, one per node on a continuous one).
    fn bay_size(&self) -> usize {
        let e = self.options.elements_per_bay;
        match self.track.kind {
            SupportKind::Discrete => 2 * e + 1,
            SupportKind::Continuous => 3 * e,
        }
    }

    /// The bay DOF and Bloch factor of each of element `e`'s four DOFs
    /// (the far node of the last element is node 0 of the next bay:
    /// factor e^{i kappa_j}).
    fn element_dofs(&self, j: usize, e: usize) -> [(usize, C); 4] {
        let count = self.options.elements_per_bay;
        let one = C::new(1.0, 0.0);
        let far = if e + 1 == count {
            (0, C::from_polar(1.0, self.wave_phase(j)))
        } else {
            (e + 1, one)
        };
        [
            (2 * e, one),
            (2 * e + 1, one),
            (2 * far.0, far.1),
            (2 * far.0 + 1, far.1),
        ]
    }

    /// The loss factors of the rail, the pad and the ballast, floored at
    /// [`MIN_LOSS_FACTOR`] (as [`Track::receptance`] does above 0 Hz).
    fn losses(&self) -> [f64; 3] {
        Ring::floored_losses(&self.track)
    }

    /// [`Ring::losses`] of `track`.
    fn floored_losses(t: &Track) -> [f64; 3] {
        [
            t.rail_loss_factor.max(MIN_LOSS_FACTOR),
            t.support.pad_loss_factor.max(MIN_LOSS_FACTOR),
            t.support.ballast_loss_factor.max(MIN_LOSS_FACTOR),
        ]
    }

    /// The bay's K, K_I and M at Bloch wave j (eq (MW3)).
    fn bay_matrices(&self, j: usize) -> BayMatrices {
        BayMatrices {
            k: self.stiffness(j, [1.0; 3]),
            k_loss: self.stiffness(j, self.losses()),
            m: self.mass(j),
            parts: Vec::new(),
        }
    }

    /// The bay's stiffness at Bloch wave j with each part weighted:
    /// `weights` [rail, pad, ballast] times each part's stiffness (eq
    /// (MW3); [1, 1, 1] is K, the loss factors K_I, a unit vector one part).
    fn stiffness(&self, j: usize, weights: [f64; 3]) -> Vec<Vec<C>> {
        let size = self.bay_size();
        let mut k = vec![vec![C::new(0.0, 0.0); size]; size];
        let ke = self.element.stiffness(&self.track.rail);
        for e in 0..self.options.elements_per_bay {
            let dofs = self.element_dofs(j, e);
            for (a, &(p, fa)) in dofs.iter().enumerate() {
                for (b, &(q, fb)) in dofs.iter().enumerate() {
                    k[p][q] += fa.conj() * fb * (weights[0] * ke[a][b]);
                }
            }
        }
        match self.track.kind {
            SupportKind::Discrete => self.add_seat(&mut k, weights),
            SupportKind::Continuous => {
                for e in 0..self.options.elements_per_bay {
                    self.add_foundation(&mut k, j, e, weights);
                }
            }
        }
        k
    }

    /// The bay's mass at Bloch wave j: the rail's elements and the
    /// sleepers (eq (MW3)).
    fn mass(&self, j: usize) -> Vec<Vec<C>> {
        let size = self.bay_size();
        let mut m = vec![vec![C::new(0.0, 0.0); size]; size];
        let me = self.element.mass(&self.track.rail);
        let count = self.options.elements_per_bay;
        for e in 0..count {
            let dofs = self.element_dofs(j, e);
            for (a, &(p, fa)) in dofs.iter().enumerate() {
                for (b, &(q, fb)) in dofs.iter().enumerate() {
                    m[p][q] += fa.conj() * fb * me[a][b];
                }
            }
        }
        let s = self.track.support;
        match self.track.kind {
            SupportKind::Discrete => m[2 * count][2 * count] += s.sleeper_mass,
            SupportKind::Continuous => {
                for e in 0..count {
                    let (dofs, _, layer) = self.foundation(j, e);
                    let ms = s.sleeper_mass / self.track.sleeper_spacing;
                    for (a, &(p, fa)) in dofs.iter().enumerate() {
                        for (b, &(q, fb)) in dofs.iter().enumerate() {
                            m[p][q] += fa.conj() * fb * (ms * layer[a][b]);
                        }
                    }
                }
            }
        }
        m
    }

    /// The seat at node 0 (discrete supports): the pad between the rail
    /// and the sleeper, the ballast under it, each times its weight.
    fn add_seat(&self, k: &mut [Vec<C>], [_, w_pad, w_ballast]: [f64; 3]) {
        let s = self.track.support;
        let (rail, sleeper) = (0, 2 * self.options.elements_per_bay);
        let kp = s.pad_stiffness;
        for (p, q, v) in [
            (rail, rail, kp),
            (rail, sleeper, -kp),
            (sleeper, rail, -kp),
            (sleeper, sleeper, kp),
        ] {
            k[p][q] += w_pad * v;
        }
        k[sleeper][sleeper] += w_ballast * s.ballast_stiffness;
    }

    /// The continuous foundation's stiffness over element `e` (eq (MW3)),
    /// the pad's and the ballast's times their weights.
    fn add_foundation(&self, k: &mut [Vec<C>], j: usize, e: usize, weights: [f64; 3]) {
        let s = self.track.support;
        let spacing = self.track.sleeper_spacing;
        let (kp, kb) = (s.pad_stiffness / spacing, s.ballast_stiffness / spacing);
        let (dofs, pad, layer) = self.foundation(j, e);
        for (a, &(p, fa)) in dofs.iter().enumerate() {
            for (b, &(q, fb)) in dofs.iter().enumerate() {
                let v = weights[1] * kp * pad[a][b] + weights[2] * kb * layer[a][b];
                k[p][q] += fa.conj() * fb * v;
            }
        }
    }

    /// The continuous foundation over element `e` (eq (MW3)): its six DOFs
    /// (the rail's four, the sleeper layer s(x) linear between the nodes)
    /// with their Bloch factors, and per unit stiffness the pad's energy
    /// int (w - s)^2 dx and the layer's int s^2 dx, by the 4-point Gauss
    /// rule (exact for these polynomials).
    fn foundation(&self, j: usize, e: usize) -> Foundation {
        let count = self.options.elements_per_bay;
        let rail = self.element_dofs(j, e);
        let one = C::new(1.0, 0.0);
        let far = if e + 1 == count {
            (2 * count, C::from_polar(1.0, self.wave_phase(j)))
        } else {
            (2 * count + e + 1, one)
        };
        let dofs = [
            rail[0],
            rail[1],
            rail[2],
            rail[3],
            (2 * count + e, one),
            far,
        ];
        let l = self.element.length;
        let mut pad = [[0.0; 6]; 6];
        let mut layer = [[0.0; 6]; 6];
        for &(xi, w) in &element::GAUSS4 {
            let n = self.element.displacement(xi);
            let diff = [n[0], n[1], n[2], n[3], -(1.0 - xi), -xi];
            let lin = [0.0, 0.0, 0.0, 0.0, 1.0 - xi, xi];
            for a in 0..6 {
                for b in 0..6 {
                    pad[a][b] += w * l * diff[a] * diff[b];
                    layer[a][b] += w * l * lin[a] * lin[b];
                }
            }
        }
        (dofs, pad, layer)
    }

    /// Per element, the mode's rail DOFs in the Bloch frame, times `scale`.
    fn element_shapes(&self, j: usize, u: &[C], scale: f64) -> Vec<[C; 4]> {
        (0..self.options.elements_per_bay)
            .map(|e| {
                let dofs = self.element_dofs(j, e);
                std::array::from_fn(|a| u[dofs[a].0] * dofs[a].1 * scale)
            })
            .collect()
    }
}

/// Solves the complex system d u = t by Gaussian elimination with partial
/// pivoting (the bay's dynamic stiffness, 13 to 40 unknowns).
pub(super) fn solve(mut d: Vec<Vec<C>>, mut t: Vec<C>) -> Vec<C> {
    let n = t.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&a, &b| d[a][k].norm().total_cmp(&d[b][k].norm()))
            .unwrap_or(k);
        d.swap(k, p);
        t.swap(k, p);
        let pivot = d[k][k];
        for i in k + 1..n {
            let f = d[i][k] / pivot;
            if f == C::new(0.0, 0.0) {
                continue;
            }
            for c in k..n {
                let v = d[k][c];
                d[i][c] -= f * v;
            }
            let v = t[k];
            t[i] -= f * v;
        }
    }
    let mut u = vec![C::new(0.0, 0.0); n];
    for k in (0..n).rev() {
        let s: C = (k + 1..n).map(|c| d[k][c] * u[c]).sum();
        u[k] = (t[k] - s) / d[k][k];
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `locate` without the remainder call and the floors: the cell and
    /// xi of the formula it replaced (`rem_euclid`, then `floor`), bit for
    /// bit, on both sides of x = 0, at the ring's ends and far off it.
    #[test]
    fn locate_is_the_remainder_and_floor_formula() {
        let track = Track::example();
        let ring = Ring::new(
            &track,
            RingOptions::for_band(&track, [100.0, 1500.0]).unwrap(),
        )
        .unwrap();
        let (spacing, length, h) = (track.sleeper_spacing, ring.length(), ring.element.length);
        let (bays, e) = (ring.options.bays, ring.options.elements_per_bay);
        let old = |x: f64| {
            let x = x.rem_euclid(length);
            let bay = ((x / spacing).floor() as usize).min(bays - 1);
            let local = x - bay as f64 * spacing;
            let element = ((local / h).floor() as usize).min(e - 1);
            let xi = ((local - element as f64 * h) / h).clamp(0.0, 1.0);
            (bay, element, xi.to_bits())
        };
        let dx = 2e-4;
        let mut xs: Vec<f64> = (-300_000..300_000).map(|j| j as f64 * dx).collect();
        for x in [
            0.0,
            -0.0,
            length,
            -length,
            2.0 * length,
            -2.5 * length,
            1e-300,
            -1e-300,
        ] {
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        xs.extend((0..1000).map(|k| k as f64 * spacing));
        for x in xs {
            let (b, el, xi) = ring.locate(x);
            assert_eq!((b, el, xi.to_bits()), old(x), "x = {x:e}");
        }
    }
}
