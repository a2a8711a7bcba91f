//! Track dynamics: the rail's vertical receptance on continuous and discrete
//! supports, and measured receptances (the track models of `docs/model.md`,
//! section "Track models").
//!
//! Conventions, everywhere in this module: SI units; the receptance is the
//! vertical rail-head displacement per unit vertical force, m/N, with the time
//! convention e^{i w t} (a static force gives a positive real part; damping a
//! negative imaginary part). Positions along a discretely supported rail are
//! measured in metres past a sleeper, `0 <= x < L`.
//!
//! | part | file |
//! |---|---|
//! | the types of a track (rail section, support, track) | `mod.rs` |
//! | measured receptances, interpolated in their band | [`measured`] |
//! | a track as the user gives it (modelled or measured, with its contact position) | [`spec`] |
//! | the characteristic frequencies found on a computed receptance | [`summary`] |
//! | named rail sections (60E1, 54E1, 136RE) with their sources | [`rail`] |
//! | the Timoshenko rail: wavenumbers, Green's function | [`timoshenko`] |
//! | continuous support: the closed form from the wavenumbers | `continuous.rs` |
//! | discrete supports: the exact periodic (Floquet) solution | `discrete.rs` |
//! | static stiffness, by a separate route (closed form; finite elements) | `statics.rs` |
//! | the time domain: a ring of beam elements on the supports, its modes | [`moving`] |
//!
//! # Example
//! The example track (60E1-like rail on 0.6 m bays, [`Track::example`]):
//! the midspan receptance peaks at the pinned-pinned frequency near 1.08 kHz,
//! where the rail above a sleeper is stiff.
//! ```
//! use corrugation::track::Track;
//! let track = Track::example();
//! let midspan = track.receptance(0.3, 0.0, 1080.0).norm();
//! let sleeper = track.receptance(0.0, 0.0, 1080.0).norm();
//! assert!(midspan > 5.0 * sleeper);
//! ```

use num_complex::Complex64;

use crate::error::{require_finite, require_positive};
use crate::{Error, Result};

mod continuous;
mod discrete;
mod figure;
pub mod measured;
pub mod moving;
pub mod rail;
pub mod spec;
mod statics;
pub mod summary;
pub mod timoshenko;

pub use figure::receptance_figures;
pub use rail::RAIL_SECTION_NAMES;
use timoshenko::Beam;

/// The smallest loss factor used at a frequency above zero (on E and G of
/// the rail, the pad and the ballast): an undamped infinite track has
/// unbounded resonances and waves that never decay, so a smaller (or zero)
/// loss factor is raised to this one (limiting absorption). It changes a
/// receptance away from those resonances by about 1e-6 relative at most;
/// at 0 Hz the loss factors are used as given.
pub const MIN_LOSS_FACTOR: f64 = 1e-6;

/// The rail as a Timoshenko beam (per unit length; the loss factor is the
/// track's [`Track::rail_loss_factor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailSection {
    /// Bending stiffness EI, N m^2.
    pub bending_stiffness: f64,
    /// Mass per unit length rho A, kg/m.
    pub mass_per_length: f64,
    /// Shear stiffness kappa G A, N.
    pub shear_stiffness: f64,
    /// Rotary inertia per unit length rho I, kg m.
    pub rotary_inertia: f64,
}

/// The support under one rail seat: pad, half a sleeper, ballast to rigid
/// ground. Values are per rail seat; a continuous support spreads them over
/// the sleeper spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Pad stiffness, N/m per rail seat.
    pub pad_stiffness: f64,
    /// Pad loss factor (hysteretic, on the pad stiffness).
    pub pad_loss_factor: f64,
    /// Sleeper mass, kg per rail seat (half a sleeper).
    pub sleeper_mass: f64,
    /// Ballast stiffness, N/m per rail seat.
    pub ballast_stiffness: f64,
    /// Ballast loss factor.
    pub ballast_loss_factor: f64,
}

/// How the rail is supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SupportKind {
    /// The seat values spread over the sleeper spacing (per metre = per seat / L).
    Continuous,
    /// Point supports every L along an infinite rail.
    Discrete,
}

/// The damping law of a track's loss factors (on the pad, the ballast and
/// E and G of the rail; `docs/model.md`, "Causal damping").
///
/// A loss factor eta turns a stiffness k into a complex one, k* = k F(w):
///
/// * hysteretic (the default): F = 1 + i eta at every w > 0, the
///   classical constant loss factor. It is not causal (Kramers-Kronig:
///   no stable linear system has a constant phase with a constant
///   modulus), so a stable rational fit of a response built on it levels
///   off (eq (D1));
/// * causal: the constant-Q (fractional-derivative) law of Kjartansson
///   (J. Geophys. Res. 84(B9), 1979),
///   F = (1 + i eta) (w / w_ref)^beta, beta = 2 atan(eta) / pi (eq (D2)),
///   which is sqrt(1 + eta^2) (i w / w_ref)^beta: the transform of a
///   causal fractional derivative of order beta, with the phase atan(eta)
///   at every frequency and F(w_ref) = 1 + i eta (the hysteretic value) at
///   the reference frequency f_ref = w_ref / (2 pi). Its static stiffness
///   is zero (F(0) = 0: the material creeps), so a causal track has no
///   receptance at 0 Hz.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DampingLaw {
    /// F = 1 + i eta (eq (D1)).
    #[default]
    Hysteretic,
    /// F = (1 + i eta) (f / f_ref)^(2 atan(eta) / pi) (eq (D2)).
    Causal {
        /// The reference frequency f_ref, Hz (finite, > 0), at which the
        /// causal law equals the hysteretic one.
        reference_hz: f64,
    },
}

/// The default reference frequency of the causal law, Hz
/// ([`DampingLaw::Causal`]; `docs/model.md`, "Causal damping").
pub const DEFAULT_DAMPING_REFERENCE_HZ: f64 = 100.0;

impl DampingLaw {
    /// The factor F(w) of a stiffness with loss factor `loss_factor` at
    /// `omega` (rad/s, >= 0): eq (D1) or (D2). The causal factor is 0 at
    /// 0 Hz (for a loss factor above 0).
    ///
    /// # Example
    /// At f_ref the two laws agree; a decade above it the causal one is
    /// stiffer by 10^beta with the same phase.
    /// ```
    /// use corrugation::track::DampingLaw;
    /// let w_ref = std::f64::consts::TAU * 100.0;
    /// let causal = DampingLaw::Causal { reference_hz: 100.0 };
    /// let h = DampingLaw::Hysteretic.factor(0.25, w_ref);
    /// assert!((causal.factor(0.25, w_ref) - h).norm() < 1e-15);
    /// let beta = 2.0 * 0.25f64.atan() / std::f64::consts::PI;
    /// let up = causal.factor(0.25, 10.0 * w_ref);
    /// assert!((up.norm() / h.norm() - 10f64.powf(beta)).abs() < 1e-12);
    /// assert!((up.arg() - 0.25f64.atan()).abs() < 1e-14);
    /// ```
    pub fn factor(&self, loss_factor: f64, omega: f64) -> Complex64 {
        let hysteretic = Complex64::new(1.0, loss_factor);
        match *self {
            DampingLaw::Hysteretic => hysteretic,
            DampingLaw::Causal { reference_hz } => {
                let beta = std::f64::consts::FRAC_2_PI * loss_factor.atan();
                let ratio = omega / (std::f64::consts::TAU * reference_hz);
                hysteretic * ratio.powf(beta)
            }
        }
    }

    /// "hysteretic" or "causal", as the track file's `damping` key.
    pub fn name(&self) -> &'static str {
        match self {
            DampingLaw::Hysteretic => "hysteretic",
            DampingLaw::Causal { .. } => "causal",
        }
    }

    /// The reference frequency of the causal law, Hz; `None` for the
    /// hysteretic one.
    pub fn reference_hz(&self) -> Option<f64> {
        match *self {
            DampingLaw::Hysteretic => None,
            DampingLaw::Causal { reference_hz } => Some(reference_hz),
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            DampingLaw::Hysteretic => Ok(()),
            DampingLaw::Causal { reference_hz } => {
                require_positive("damping_reference_hz", reference_hz)
            }
        }
    }
}

/// A modelled track: a Timoshenko rail on continuous or discrete supports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Continuous or discrete supports.
    pub kind: SupportKind,
    /// Sleeper spacing L, m.
    pub sleeper_spacing: f64,
    /// The support under each rail seat.
    pub support: Support,
    /// The rail.
    pub rail: RailSection,
    /// Loss factor on E and G of the rail.
    pub rail_loss_factor: f64,
    /// How the loss factors act (hysteretic, the default, or causal).
    pub damping: DampingLaw,
}

impl RailSection {
    /// The named section (one of [`RAIL_SECTION_NAMES`]: "60E1" or its
    /// alias "UIC60", "54E1" or "UIC54", "136RE"), with the values and
    /// sources of [`rail`]; `None` for an unknown name.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::RailSection;
    /// let rail = RailSection::named("60E1").unwrap();
    /// assert!((rail.bending_stiffness / 6.3804e6 - 1.0).abs() < 1e-4);
    /// assert_eq!(RailSection::named("UIC60"), Some(rail));
    /// assert_eq!(RailSection::named("61E1"), None);
    /// ```
    pub fn named(name: &str) -> Option<RailSection> {
        rail::named(name)
    }

    /// The pinned-pinned frequency of a bay of length `span` (m), Hz: the
    /// first bending mode of the undamped Timoshenko beam pinned at both
    /// ends, k = pi / span in the free-beam dispersion relation,
    /// (m rho I) w^4 - (kGA rho I k^2 + m EI k^2 + m kGA) w^2 + EI kGA k^4 = 0,
    /// the smaller root (eq (T15)). The Euler-Bernoulli value
    /// (pi / (2 span^2)) sqrt(EI / m) is its limit for a stiff shear.
    ///
    /// # Example
    /// 60E1 on 0.6 m bays: 1067 Hz (Euler-Bernoulli: 1421 Hz).
    /// ```
    /// use corrugation::track::RailSection;
    /// let f = RailSection::named("60E1").unwrap().pinned_pinned_frequency_hz(0.6);
    /// assert!((f - 1067.0).abs() < 1.0, "{f}");
    /// ```
    pub fn pinned_pinned_frequency_hz(&self, span: f64) -> f64 {
        let (ei, kga) = (self.bending_stiffness, self.shear_stiffness);
        let (m, ri) = (self.mass_per_length, self.rotary_inertia);
        let k2 = (std::f64::consts::PI / span).powi(2);
        let a = m * ri;
        let b = kga * ri * k2 + m * ei * k2 + m * kga;
        let c = ei * kga * k2 * k2;
        // The smaller root of a w^4 - b w^2 + c = 0, without cancellation.
        let w2 = 2.0 * c / (b + (b * b - 4.0 * a * c).sqrt());
        w2.sqrt() / std::f64::consts::TAU
    }

    fn validate(&self) -> Result<()> {
        require_positive("rail.bending_stiffness", self.bending_stiffness)?;
        require_positive("rail.mass_per_length", self.mass_per_length)?;
        require_positive("rail.shear_stiffness", self.shear_stiffness)?;
        require_positive("rail.rotary_inertia", self.rotary_inertia)
    }
}

impl Support {
    /// The seat's dynamic stiffness, N/m (eq (T1)): the pad in series with
    /// the sleeper mass on the ballast,
    /// Z = k_p (k_b - m_s w^2) / (k_p + k_b - m_s w^2), k_p = pad (1 + i eta_p),
    /// k_b = ballast (1 + i eta_b), at `omega` (rad/s). Infinite at the
    /// undamped sleeper resonance (`Track` keeps the loss factors above
    /// [`MIN_LOSS_FACTOR`]).
    ///
    /// # Example
    /// At 0 Hz the two springs in series: 3.5e8 and 5e7 N/m give 4.375e7 N/m.
    /// ```
    /// use corrugation::track::{Support, Track};
    /// let seat = Support { pad_loss_factor: 0.0, ballast_loss_factor: 0.0, ..Track::example().support };
    /// let z = seat.dynamic_stiffness(0.0);
    /// assert!((z.re / 4.375e7 - 1.0).abs() < 1e-12 && z.im == 0.0);
    /// assert_eq!(seat.static_stiffness(), 4.375e7);
    /// ```
    pub fn dynamic_stiffness(&self, omega: f64) -> Complex64 {
        self.stiffness_with_losses(omega, self.pad_loss_factor, self.ballast_loss_factor)
    }

    fn stiffness_with_losses(&self, omega: f64, pad_loss: f64, ballast_loss: f64) -> Complex64 {
        self.stiffness_with_factors(
            omega,
            Complex64::new(1.0, pad_loss),
            Complex64::new(1.0, ballast_loss),
        )
    }

    /// Eq (T1) with the pad's and the ballast's factors F(w) given
    /// (k_p = pad F_p, k_b = ballast F_b).
    fn stiffness_with_factors(&self, omega: f64, pad: Complex64, ballast: Complex64) -> Complex64 {
        let kp = self.pad_stiffness * pad;
        let kb = self.ballast_stiffness * ballast;
        let inertia = self.sleeper_mass * omega * omega;
        kp * (kb - inertia) / (kp + kb - inertia)
    }

    /// The static stiffness of a seat, N/m: pad and ballast in series.
    pub fn static_stiffness(&self) -> f64 {
        self.pad_stiffness * self.ballast_stiffness / (self.pad_stiffness + self.ballast_stiffness)
    }

    fn validate(&self) -> Result<()> {
        require_positive("pad_stiffness", self.pad_stiffness)?;
        require_loss("pad_loss_factor", self.pad_loss_factor)?;
        require_positive("sleeper_mass", self.sleeper_mass)?;
        require_positive("ballast_stiffness", self.ballast_stiffness)?;
        require_loss("ballast_loss_factor", self.ballast_loss_factor)
    }
}

/// A loss factor: finite and >= 0.
fn require_loss(field: &str, value: f64) -> Result<()> {
    require_finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "must be >= 0"))
    }
}

impl Track {
    /// The example track (the reference data in `tests/data/`): a
    /// 60E1-like rail (EI 6.4e6 N m^2, 60 kg/m, kGA 2.49e8 N, rho I
    /// 0.24 kg m, loss factor 0.02) on discrete supports every 0.6 m; per
    /// seat a pad of 3.5e8 N/m (loss factor 0.25), a sleeper mass of 140 kg
    /// and ballast of 5e7 N/m (loss factor 1.0).
    ///
    /// # Example
    /// The reference midspan receptance at 1009.39 Hz (`tests/data/`),
    /// (-3.491181e-10, -1.543211e-9) m/N, to 1e-6.
    /// ```
    /// use corrugation::track::Track;
    /// let a = Track::example().receptance(0.3, 0.0, 1009.3875355507682);
    /// let reference = num_complex::Complex64::new(-3.491181e-10, -1.543211e-9);
    /// assert!((a - reference).norm() < 1e-6 * reference.norm(), "{a}");
    /// ```
    pub fn example() -> Track {
        Track {
            kind: SupportKind::Discrete,
            sleeper_spacing: 0.6,
            support: Support {
                pad_stiffness: 3.5e8,
                pad_loss_factor: 0.25,
                sleeper_mass: 140.0,
                ballast_stiffness: 5.0e7,
                ballast_loss_factor: 1.0,
            },
            rail: RailSection {
                bending_stiffness: 6.4e6,
                mass_per_length: 60.0,
                shear_stiffness: 2.49e8,
                rotary_inertia: 0.24,
            },
            rail_loss_factor: 0.02,
            damping: DampingLaw::Hysteretic,
        }
    }

    /// Checks every value (positive stiffnesses and masses, loss factors at
    /// least zero, all finite), naming the field as the track file's key
    /// (`pad_stiffness`, `rail.bending_stiffness`, ...).
    ///
    /// # Example
    /// ```
    /// use corrugation::track::Track;
    /// let mut track = Track::example();
    /// assert!(track.validate().is_ok());
    /// track.support.pad_loss_factor = -0.1;
    /// let message = track.validate().unwrap_err().to_string();
    /// assert_eq!(message, "pad_loss_factor = -0.1: must be >= 0");
    /// ```
    pub fn validate(&self) -> Result<()> {
        require_positive("sleeper_spacing", self.sleeper_spacing)?;
        self.support.validate()?;
        require_loss("rail_loss_factor", self.rail_loss_factor)?;
        self.damping.validate()?;
        self.rail.validate()
    }

    /// The receptance, m/N (e^{i w t}), at `load_position + distance` for a
    /// unit force at `load_position` (metres past a sleeper; ignored on a
    /// continuous support), at `frequency_hz` >= 0.
    ///
    /// Continuous support: the closed form of eq (T5)-(T6) on the
    /// foundation Z(w) / L. Discrete supports: the exact periodic solution
    /// of eq (T8)-(T11) on an infinite rail; `load_position` is taken
    /// modulo L (the track is periodic) and `distance` may be of either
    /// sign and span any number of bays. Loss factors below
    /// [`MIN_LOSS_FACTOR`] are raised to it above 0 Hz. A negative
    /// frequency gives the complex conjugate of the value at |f| (a real
    /// response in time). With [`DampingLaw::Causal`] and a loss factor
    /// above 0 the static stiffness is zero (the support or the rail
    /// creeps): the receptance grows without bound as f -> 0, and is
    /// infinite (re = +inf, im = 0) at 0 Hz ([`Track::creeps`]).
    ///
    /// # Example
    /// The example track at 1009.39 Hz above a sleeper: the reference value
    /// of `tests/data/`, (-3.541847e-10, -3.420605e-10) m/N, to 1e-6.
    /// ```
    /// use corrugation::track::Track;
    /// let a = Track::example().receptance(0.0, 0.0, 1009.3875355507682);
    /// let reference = num_complex::Complex64::new(-3.541847e-10, -3.420605e-10);
    /// assert!((a - reference).norm() < 1e-6 * reference.norm(), "{a}");
    /// ```
    pub fn receptance(&self, load_position: f64, distance: f64, frequency_hz: f64) -> Complex64 {
        if frequency_hz < 0.0 {
            return self
                .receptance(load_position, distance, -frequency_hz)
                .conj();
        }
        if frequency_hz == 0.0 && self.creeps() {
            return Complex64::new(f64::INFINITY, 0.0);
        }
        let omega = std::f64::consts::TAU * frequency_hz;
        let (beam, seat) = self.dynamics(omega);
        let spacing = self.sleeper_spacing;
        match self.kind {
            SupportKind::Continuous => {
                continuous::receptance(&beam, seat / spacing, omega, distance)
            }
            SupportKind::Discrete => {
                let load = load_position.rem_euclid(spacing);
                let load = if load >= spacing { 0.0 } else { load };
                discrete::receptance(&beam, seat, spacing, omega, load, distance)
            }
        }
    }

    /// The receptances (m/N) at `points[r]` for a unit force at `points[l]`
    /// (absolute positions along the rail, m; on discrete supports measured
    /// from a sleeper) for every index pair (r, l) of `pairs`, at
    /// `frequency_hz`, written to `out`: [`Track::receptance`] at
    /// (`points[l]`, `points[r] - points[l]`) for each pair, the frequency's
    /// work shared between the pairs (on discrete supports one bay and its
    /// Floquet waves, the field matrices once per distinct offset in the
    /// bay, offsets within 1e-12 L taken as one, one solve per load
    /// offset), so equal to it to rounding.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::Track;
    /// let t = Track::example();
    /// let points = [0.3, -2.2, -12.3];
    /// let pairs = [(0, 0), (0, 1), (1, 2), (2, 0)];
    /// let mut out = Vec::new();
    /// t.receptance_pairs(&points, &pairs, 1133.2, &mut out);
    /// for (&(r, l), g) in pairs.iter().zip(&out) {
    ///     let direct = t.receptance(points[l], points[r] - points[l], 1133.2);
    ///     assert!((g - direct).norm() < 1e-12 * direct.norm(), "{g} {direct}");
    /// }
    /// ```
    pub fn receptance_pairs(
        &self,
        points: &[f64],
        pairs: &[(usize, usize)],
        frequency_hz: f64,
        out: &mut Vec<Complex64>,
    ) {
        let discrete = self.kind == SupportKind::Discrete;
        if !(discrete && frequency_hz > 0.0 && frequency_hz.is_finite()) {
            out.clear();
            out.extend(
                pairs
                    .iter()
                    .map(|&(r, l)| self.receptance(points[l], points[r] - points[l], frequency_hz)),
            );
            return;
        }
        let omega = std::f64::consts::TAU * frequency_hz;
        let (beam, seat) = self.dynamics(omega);
        discrete::receptance_pairs(&beam, seat, self.sleeper_spacing, omega, points, pairs, out);
    }

    /// [`Track::receptance`] at many frequencies (the fast path).
    ///
    /// # Example
    /// ```
    /// use corrugation::track::Track;
    /// let t = Track::example();
    /// let a = t.receptances(0.3, 0.0, &[0.0, 1009.3875355507682]);
    /// assert_eq!(a[1], t.receptance(0.3, 0.0, 1009.3875355507682));
    /// assert!(a[0].re > 0.0 && a[0].im < 0.0);
    /// ```
    pub fn receptances(
        &self,
        load_position: f64,
        distance: f64,
        frequencies_hz: &[f64],
    ) -> Vec<Complex64> {
        frequencies_hz
            .iter()
            .map(|&f| self.receptance(load_position, distance, f))
            .collect()
    }

    /// Whether the track has no static stiffness: the causal damping law
    /// with a loss factor above 0 (eq (D2) is 0 at 0 Hz).
    pub fn creeps(&self) -> bool {
        matches!(self.damping, DampingLaw::Causal { .. })
            && (self.rail_loss_factor > 0.0
                || self.support.pad_loss_factor > 0.0
                || self.support.ballast_loss_factor > 0.0)
    }

    /// The decay rate of rail waves at `frequency_hz`, dB/m (from the complex
    /// wavenumbers; on a discrete track per bay by the Floquet multiplier,
    /// divided by L).
    ///
    /// Continuous: 20 log10(e) |Im k| = 8.686 |Im k| of the less decaying
    /// of the two waves (eq (T7)). Discrete: -20 log10 |mu| / L of the less
    /// decaying of the two Floquet waves, mu the multiplier of one bay
    /// (eq (T12)).
    ///
    /// # Example
    /// The example track on continuous support decays by about 1 dB/m at
    /// 1.5 kHz, far more slowly than at 500 Hz, below the rail-on-pad
    /// resonance.
    /// ```
    /// use corrugation::track::{SupportKind, Track};
    /// let track = Track { kind: SupportKind::Continuous, ..Track::example() };
    /// let (low, high) = (track.decay_db_per_m(500.0), track.decay_db_per_m(1500.0));
    /// assert!(high > 0.5 && high < 2.0 && low > 4.0 * high, "{low} {high}");
    /// ```
    pub fn decay_db_per_m(&self, frequency_hz: f64) -> f64 {
        let omega = std::f64::consts::TAU * frequency_hz.abs();
        let (beam, seat) = self.dynamics(omega);
        let spacing = self.sleeper_spacing;
        match self.kind {
            SupportKind::Continuous => continuous::decay_db_per_m(&beam, seat / spacing, omega),
            SupportKind::Discrete => discrete::decay_db_per_m(&beam, seat, spacing, omega),
        }
    }

    /// The static stiffness at `load_position` (m past a sleeper; ignored on
    /// a continuous support), N/m, with every loss factor ignored (so, with
    /// the causal law, the nominal one of the given stiffnesses), computed
    /// apart from [`Track::receptance`]: the closed-form static wavenumber
    /// integral (continuous, eq (T13)) or a finite-element model of a long
    /// rail on springs (discrete, eq (T14)). With all loss factors zero,
    /// `receptance(x, 0, 0)` = 1 / `static_stiffness(x)`.
    ///
    /// # Example
    /// The example track is stiffest above a sleeper: 1.0712e8 N/m there,
    /// 1.0324e8 N/m at midspan.
    /// ```
    /// use corrugation::track::Track;
    /// let track = Track::example();
    /// let (sleeper, midspan) = (track.static_stiffness(0.0), track.static_stiffness(0.3));
    /// assert!((sleeper / 1.0712e8 - 1.0).abs() < 1e-4, "{sleeper}");
    /// assert!((midspan / 1.0324e8 - 1.0).abs() < 1e-4, "{midspan}");
    /// ```
    pub fn static_stiffness(&self, load_position: f64) -> f64 {
        let seat = self.support.static_stiffness();
        let spacing = self.sleeper_spacing;
        match self.kind {
            SupportKind::Continuous => statics::continuous(&self.rail, seat / spacing),
            SupportKind::Discrete => {
                let load = load_position.rem_euclid(spacing);
                let load = if load >= spacing { 0.0 } else { load };
                statics::discrete(&self.rail, seat, spacing, load)
            }
        }
    }

    /// The rail (complex stiffnesses) and the seat's dynamic stiffness at
    /// `omega`, with the loss factors raised to [`MIN_LOSS_FACTOR`] above
    /// 0 Hz and applied by the track's [`DampingLaw`].
    fn dynamics(&self, omega: f64) -> (Beam, Complex64) {
        let factor = |eta: f64| {
            let eta = if omega > 0.0 {
                eta.max(MIN_LOSS_FACTOR)
            } else {
                eta
            };
            self.damping.factor(eta, omega)
        };
        let beam = Beam::with_factor(&self.rail, factor(self.rail_loss_factor));
        let seat = self.support.stiffness_with_factors(
            omega,
            factor(self.support.pad_loss_factor),
            factor(self.support.ballast_loss_factor),
        );
        (beam, seat)
    }
}
