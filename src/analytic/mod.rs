//! The analytic solution, eq (14)-(29): the profile after n passes as a sum
//! of exponentials, from the residues of W(s) Z_0(s) e^{st}.
//!
//! With t = x / V (mean-speed time), eq (10) gives Z_n(s) = W(s) Z_0(s),
//! W(s) = prod_k A(s; a_k), and for t > 0
//!
//! ```text
//! z_n(t) = sum over the poles of W(s) Z_0(s) e^{st} of the residues
//! ```
//!
//! (W Z_0 is proper; for an impulse W tends to alpha^n, whose alpha^n A delta(x)
//! term is reported apart). Poles: s = w_i(-zeta_i +- sqrt(zeta_i^2 - 1)) / a_k
//! for every mode and pass, and the profile's (0 for a step, +-ib for a
//! sine, b = 2 pi V / L). Passes at equal speed give poles of order equal to
//! their count (exact, not split); nearly equal speeds give nearly
//! coincident poles, grouped (`poles.rs`) and summed as one confluent group
//! by a Laurent expansion (`residues.rs`). The derivation is in
//! docs/model.md, "Analytic solutions".
//!
//! Initial profiles and their Laplace transforms in t:
//!
//! | profile | z_0(x) | Z_0(s) |
//! |---|---|---|
//! | impulse | A delta(x), A in m^2 | A / V (delta(x) = delta(V t) = delta(t) / V), units m s |
//! | step | h for x >= 0 | h / s |
//! | sine | A sin(2 pi x / L) for x >= 0 | A b / (s^2 + b^2), b = 2 pi V / L |
//! | bump | h for x0 <= x < x0 + l | step(x0) - step(x0 + l), by linearity and time shift |
//!
//! Conditioning: the residue terms cancel more as n K_b grows. Every result
//! carries an error estimate (a running first-order round-off bound carried
//! with every series coefficient, plus the truncation of the
//! nearly-confluent expansions). Where double precision cannot give the requested relative
//! accuracy (default 1e-8 of max |z| over the requested x) the sums are
//! redone in double-double; where that cannot either, the result is refused
//! with [`Error::Accuracy`].

mod chunked;
mod dynamics;
mod poles;
mod precision;
pub mod request;
mod residues;
mod sections;

use std::sync::OnceLock;

use crate::numeric::par;

use crate::error::{Error, Result, require_finite, require_positive};
use crate::modal::ModalModel;
pub use chunked::CHUNK;
use dynamics::{ModeData, RootTable, Term};
use poles::UnitProfile;
pub use precision::Precision;
use precision::{DoubleDouble, Real};
use residues::{Consts, GroupPoly, Problem, build_group};
pub use sections::{FILTER_NOT_RATIONAL, SectionModel, require_rational_filter};

/// The initial rail profile z_0(x) (before the first pass), zero for x < 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialProfile {
    /// z_0 = area delta(x); `area` in m^2 (1 is the impulse-response scale).
    Impulse {
        /// Area under the impulse, m^2.
        area: f64,
    },
    /// z_0 = height for x >= 0.
    Step {
        /// Step height, m.
        height: f64,
    },
    /// z_0 = amplitude sin(2 pi x / wavelength) for x >= 0.
    Sine {
        /// Amplitude, m.
        amplitude: f64,
        /// Wavelength L, m.
        wavelength: f64,
    },
    /// A rectangular bump: z_0 = height for position <= x < position + length.
    Bump {
        /// Bump length l along the rail, m.
        length: f64,
        /// Bump height, m.
        height: f64,
        /// Start of the bump x0, m.
        position: f64,
    },
}

impl InitialProfile {
    /// The initial profile z_0(x) itself (the delta of an impulse is left
    /// out: 0 for every x).
    pub fn value_at(&self, x: f64) -> f64 {
        match *self {
            InitialProfile::Impulse { .. } => 0.0,
            InitialProfile::Step { height } => {
                if x >= 0.0 {
                    height
                } else {
                    0.0
                }
            }
            InitialProfile::Sine {
                amplitude,
                wavelength,
            } => {
                if x >= 0.0 {
                    amplitude * (std::f64::consts::TAU * x / wavelength).sin()
                } else {
                    0.0
                }
            }
            InitialProfile::Bump {
                length,
                height,
                position,
            } => {
                if x >= position && x < position + length {
                    height
                } else {
                    0.0
                }
            }
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            InitialProfile::Impulse { area } => require_finite("area", area),
            InitialProfile::Step { height } => require_finite("height", height),
            InitialProfile::Sine {
                amplitude,
                wavelength,
            } => {
                require_finite("amplitude", amplitude)?;
                require_positive("wavelength", wavelength)
            }
            InitialProfile::Bump {
                length,
                height,
                position,
            } => {
                require_positive("bump length", length)?;
                require_finite("height", height)?;
                require_finite("position", position)
            }
        }
    }
}

/// How the residue sums are evaluated at the requested positions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sums {
    /// e^{ct} of every group at every point ([`AnalyticSolution::profile_at`]).
    Direct,
    /// e^{ct} of a simple pole by chunks ([`AnalyticSolution::profile_at_uniform`]).
    Chunked,
}

/// Numerical settings of [`AnalyticSolution`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticOptions {
    /// Accuracy demanded of every result: error estimate <= this times
    /// max |z| over the requested x (default 1e-8).
    pub relative_tolerance: f64,
    /// Poles closer than this times their modulus are grouped and treated as
    /// one confluent pole (default 1e-6).
    pub group_tolerance: f64,
    /// Force one precision (no automatic switch); `None` (default) tries
    /// double, then double-double.
    pub precision: Option<Precision>,
}

impl Default for AnalyticOptions {
    fn default() -> Self {
        AnalyticOptions {
            relative_tolerance: 1e-8,
            group_tolerance: 1e-6,
            precision: None,
        }
    }
}

/// A profile after the passes, at the requested positions.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AnalyticProfile {
    /// Positions along the rail, m.
    pub x: Vec<f64>,
    /// z_n(x), m (the smooth part for an impulse).
    pub z: Vec<f64>,
    /// Error estimate at each x, m.
    pub point_error: Vec<f64>,
    /// The largest of `point_error`, m: an estimated bound on max |z - z_exact|.
    pub error_estimate: f64,
    /// For an impulse: the coefficient alpha^n A (m^2) of the delta(x) term
    /// left out of `z`. `None` for other profiles.
    pub delta_coefficient: Option<f64>,
    /// The arithmetic that produced the result.
    pub precision_used: Precision,
    /// The number of passes n.
    pub passes: usize,
}

/// The analytic solution for one model, one sequence of pass speeds and one
/// initial profile.
pub struct AnalyticSolution {
    problem: Problem,
    profile: InitialProfile,
    options: AnalyticOptions,
    mean_speed: f64,
    passes: usize,
    /// The pole grouping of [`poles::group`] and, where it differs, the one
    /// by the relative tolerance alone, tried where the first is not
    /// accurate enough (a group joined by the reach rule expands in powers
    /// of r t and can lose more than the separate residues at large t).
    groupings: Vec<Grouping>,
}

/// One partition of the poles into groups, with its residue polynomials in
/// each precision (built on first use).
struct Grouping {
    groups: Vec<poles::Group>,
    double: OnceLock<Result<Vec<GroupPoly<f64>>>>,
    double_double: OnceLock<Result<Vec<GroupPoly<DoubleDouble>>>>,
}

impl Grouping {
    fn new(groups: Vec<poles::Group>) -> Self {
        Grouping {
            groups,
            double: OnceLock::new(),
            double_double: OnceLock::new(),
        }
    }
}

/// Checks that the analytic solution of `profile` after the passes
/// `speed_ratios` evaluates a fitted model only inside its `fit_band_hz`
/// (nothing to check for a mode-form model): the pass at speed ratio a
/// evaluates D at a times the profile's frequencies V / wavelength. A sine
/// of wavelength L has the one frequency V / L, so a V / L must lie in the
/// band for every a (its switch-on at x = 0 is a transient that decays with
/// the model's poles); an impulse, a step or a bump has content at every
/// frequency (transforms 1, 1 / s, (1 - e^{-s l / V}) / s), outside any
/// band, and is refused on a fitted model. The band check itself is the
/// simulation's, [`crate::pass::transfer::check_fit_band`], on the sine's
/// one wavelength.
///
/// # Example
/// A 50 mm sine at V = 22.22 m/s is at 444.4 Hz: inside [20, 3000] Hz at
/// speed ratios 0.9 to 1.1, outside [500, 3000] Hz.
/// ```
/// use corrugation::ModalModel;
/// use corrugation::analytic::{InitialProfile, check_fit_band};
/// let f = ModalModel::example_section_form(1e-3);
/// let sine = InitialProfile::Sine { amplitude: 1e-6, wavelength: 0.05 };
/// assert!(check_fit_band(&f, &sine, &[0.9, 1.1]).is_ok());
/// let f = f.in_section_form([500.0, 3000.0]).unwrap();
/// let e = check_fit_band(&f, &sine, &[0.9, 1.1]).unwrap_err().to_string();
/// assert!(e.contains("[500, 3000] Hz"), "{e}");
/// ```
pub fn check_fit_band(
    model: &ModalModel,
    profile: &InitialProfile,
    speed_ratios: &[f64],
) -> Result<()> {
    let Some([lo, hi]) = model.fit_band_hz() else {
        return Ok(());
    };
    match *profile {
        InitialProfile::Sine { wavelength, .. } => {
            crate::pass::transfer::check_fit_band(model, [wavelength, wavelength], speed_ratios)
        }
        InitialProfile::Impulse { .. } => Err(broadband("impulse", lo, hi)),
        InitialProfile::Step { .. } => Err(broadband("step", lo, hi)),
        InitialProfile::Bump { .. } => Err(broadband("bump", lo, hi)),
    }
}

/// The refusal of a profile with content at every frequency on a fitted model.
fn broadband(kind: &str, lo: f64, hi: f64) -> Error {
    Error::invalid(
        "profile",
        kind,
        format!(
            "its spectrum has content at every frequency, and the fitted model holds on \
             fit_band_hz = [{lo}, {hi}] Hz only; give a sine whose frequencies (speed ratio \
             times mean speed / wavelength) lie in the band, or a model of modes"
        ),
    )
}

impl std::fmt::Debug for AnalyticSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnalyticSolution")
            .field("profile", &self.profile)
            .field("passes", &self.passes)
            .field("pole_groups", &self.pole_groups())
            .finish()
    }
}

impl AnalyticSolution {
    /// Sets up the solution with default [`AnalyticOptions`].
    /// `speed_ratios` are the passes' a_k (pass speed / mean speed), in any
    /// order (W is a product); it may be empty (n = 0: the initial profile).
    ///
    /// # Example
    ///
    /// A step of height h after one pass at speed ratio a over one mode,
    /// against the closed form of docs/model.md, "Analytic solutions" 2.3:
    /// z_1(t) = h [alpha - K_b (K_c / w^2) (1 - e^{-zeta w t / a}
    /// (cos(w_d t / a) + zeta / sqrt(1 - zeta^2) sin(w_d t / a)))], t = x / V.
    ///
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::analytic::{AnalyticSolution, InitialProfile};
    ///
    /// let mut parts = ModalModel::example(2e-4).into_parts();
    /// parts.modes.truncate(1);
    /// let model = ModalModel::from_parts(parts)?;
    /// let (a, h) = (1.05, 1e-6);
    /// let x = [0.001, 0.01, 0.05, 0.2];
    /// let sol = AnalyticSolution::new(&model, &[a], InitialProfile::Step { height: h })?;
    /// let z = sol.profile_at(&x)?.z;
    ///
    /// let m = &model.modes()[0];
    /// let (w, zeta, kb) = (m.angular_frequency(), m.damping_ratio, model.wear_gain());
    /// let kc = m.force_gain(model.contact_stiffness());
    /// let wd = w * (1.0 - zeta * zeta).sqrt();
    /// for (xi, zi) in x.iter().zip(&z) {
    ///     let ta = xi / model.mean_speed() / a;
    ///     let ring = (-zeta * w * ta).exp()
    ///         * ((wd * ta).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * ta).sin());
    ///     let closed = h * (1.0 + kb - kb * kc / (w * w) * (1.0 - ring));
    ///     assert!((zi - closed).abs() < 1e-13 * h, "{zi} vs {closed}");
    /// }
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn new(model: &ModalModel, speed_ratios: &[f64], profile: InitialProfile) -> Result<Self> {
        Self::with_options(model, speed_ratios, profile, AnalyticOptions::default())
    }

    /// Sets up the solution with explicit options, for a model of either
    /// form. A fitted model ([`ModalModel::is_fitted`]) is solved through its
    /// sections ([`AnalyticSolution::from_sections`]) after
    /// [`check_fit_band`]: only a sine whose pass frequencies a V / L all lie
    /// inside the model's `fit_band_hz` is accepted. A model whose contact
    /// filter is on is refused with the reason of [`require_rational_filter`]
    /// (clear `contact_filter` to solve without it).
    ///
    /// # Example
    /// A fitted model whose sections are the example model's modes gives the
    /// modal solution to rounding; a step on it is refused (its spectrum
    /// leaves every band).
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::analytic::{AnalyticOptions, AnalyticSolution, InitialProfile};
    /// let example = ModalModel::example(1e-3);
    /// // A fitted model has D(0) = 1 (A(0) = 1): scale the example's modal
    /// // masses so that its static share sum K_ci / w_i^2 is 1.
    /// let d0 = example.static_force_fraction();
    /// let mut parts = example.into_parts();
    /// parts.modes.iter_mut().for_each(|mode| mode.modal_mass *= d0);
    /// let m = ModalModel::from_parts(parts).unwrap();
    /// let f = m.in_section_form([20.0, 3000.0]).unwrap();
    /// let sine = InitialProfile::Sine { amplitude: 1e-6, wavelength: 0.05 }; // 444 Hz
    /// let speeds = [1.0, 1.05, 0.95];
    /// let x = [0.1, 0.37];
    /// let opts = AnalyticOptions::default;
    /// let a = AnalyticSolution::with_options(&m, &speeds, sine, opts())?.profile_at(&x)?.z;
    /// let b = AnalyticSolution::with_options(&f, &speeds, sine, opts())?.profile_at(&x)?.z;
    /// assert!(a.iter().zip(&b).all(|(p, q)| (p - q).abs() < 1e-12 * 1e-6));
    /// let step = InitialProfile::Step { height: 1e-6 };
    /// assert!(AnalyticSolution::with_options(&f, &speeds, step, opts()).is_err());
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn with_options(
        model: &ModalModel,
        speed_ratios: &[f64],
        profile: InitialProfile,
        options: AnalyticOptions,
    ) -> Result<Self> {
        model.validate()?;
        require_rational_filter(&model.filter())?;
        if model.is_fitted() {
            check_fit_band(model, &profile, speed_ratios)?;
            let sections = model.sections();
            let sm = SectionModel {
                sections: &sections,
                wear_gain: model.wear_gain,
                mean_speed: model.mean_speed,
                contact_filter: model.filter(),
            };
            return Self::from_sections(&sm, speed_ratios, profile, options);
        }
        let terms: Vec<Term> = model
            .modes
            .iter()
            .map(|m| {
                Term::Mode(ModeData {
                    frequency_hz: m.frequency_hz,
                    damping_ratio: m.damping_ratio,
                    modal_mass: m.modal_mass,
                    wheel_participation: m.wheel_participation,
                    force_gain: m.force_gain(model.contact_stiffness),
                })
            })
            .collect();
        let dynamics = Dynamics {
            terms,
            wear_gain: model.wear_gain,
            contact_stiffness: model.contact_stiffness,
            mean_speed: model.mean_speed,
        };
        Self::setup(dynamics, speed_ratios, profile, options)
    }

    /// Sets up the solution for a pass transfer A(s; a) = 1 + K_b (1 -
    /// D(a s)) whose dynamic part D is a sum of fitted sections (numerators
    /// b1 s + b0, complex pairs, overdamped pairs and real poles;
    /// docs/model.md, "Analytic solutions" 2.4). Refused with
    /// [`Error::InvalidParameter`] on `contact_filter` where the model's
    /// contact filter is on (H(k)^2 is not rational: see
    /// [`require_rational_filter`]).
    ///
    /// # Example
    ///
    /// One first-order section D(s) = r / (s + p) and a step of height h
    /// after one pass at speed ratio a: Z_1 = (h / s)(alpha - K_b r / (a s + p)),
    /// so z_1(t) = h [alpha - K_b (r / p)(1 - e^{-p t / a})], t = x / V.
    ///
    /// ```
    /// use corrugation::analytic::{AnalyticOptions, AnalyticSolution, InitialProfile, SectionModel};
    /// use corrugation::fit::Section;
    /// use corrugation::pass::ContactFilter;
    ///
    /// let (r, p) = (900.0, 1000.0); // D(0) = 0.9
    /// let sections = [Section::First { r, p }];
    /// let model = SectionModel {
    ///     sections: &sections,
    ///     wear_gain: 0.01,
    ///     mean_speed: 30.0,
    ///     contact_filter: ContactFilter::None,
    /// };
    /// let (a, h) = (1.1, 1e-6);
    /// let sol = AnalyticSolution::from_sections(
    ///     &model,
    ///     &[a],
    ///     InitialProfile::Step { height: h },
    ///     AnalyticOptions::default(),
    /// )?;
    /// // At x = 0.03 m (t = 1 ms): h [1.01 - 0.01 0.9 (1 - e^{-1/1.1})] = 1.004626e-6.
    /// let z = sol.profile_at(&[0.03])?.z[0];
    /// let closed = h * (1.01 - 0.01 * 0.9 * (1.0 - (-1.0f64 / 1.1).exp()));
    /// assert!((z - closed).abs() < 1e-15 * h);
    /// assert!((z - 1.004626e-6).abs() < 1e-12);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn from_sections(
        model: &SectionModel<'_>,
        speed_ratios: &[f64],
        profile: InitialProfile,
        options: AnalyticOptions,
    ) -> Result<Self> {
        model.validate()?;
        let dynamics = Dynamics {
            terms: model.sections.iter().map(|&s| Term::Section(s)).collect(),
            wear_gain: model.wear_gain,
            contact_stiffness: 0.0,
            mean_speed: model.mean_speed,
        };
        Self::setup(dynamics, speed_ratios, profile, options)
    }

    /// The common set-up of [`AnalyticSolution::with_options`] and
    /// [`AnalyticSolution::from_sections`]: checks, poles, grouping.
    fn setup(
        dynamics: Dynamics,
        speed_ratios: &[f64],
        profile: InitialProfile,
        options: AnalyticOptions,
    ) -> Result<Self> {
        profile.validate()?;
        if !(options.relative_tolerance > 0.0 && options.relative_tolerance < 1.0) {
            return Err(Error::invalid(
                "relative_tolerance",
                options.relative_tolerance,
                "must be in (0, 1)",
            ));
        }
        if !(options.group_tolerance >= 0.0 && options.group_tolerance < 0.5) {
            return Err(Error::invalid(
                "group_tolerance",
                options.group_tolerance,
                "must be in [0, 0.5)",
            ));
        }
        let speeds = distinct_speeds(speed_ratios)?;
        let Dynamics {
            terms,
            wear_gain,
            contact_stiffness,
            mean_speed,
        } = dynamics;
        let unit = match profile {
            InitialProfile::Impulse { .. } => UnitProfile::Impulse,
            InitialProfile::Step { .. } | InitialProfile::Bump { .. } => UnitProfile::Step,
            InitialProfile::Sine { wavelength, .. } => UnitProfile::Sine {
                wavelength,
                mean_speed,
            },
        };
        // With K_b = 0 every pass is the identity (A = 1): no poles.
        let pass_speeds: &[(f64, usize)] = if wear_gain == 0.0 { &[] } else { &speeds };
        let roots = RootTable::new(&terms, wear_gain);
        let atoms = poles::atoms(&roots, pass_speeds, unit);
        let conj = poles::conjugates(&atoms, &roots);
        let groups = poles::group(&atoms, options.group_tolerance, &conj);
        let narrow = poles::group_by_tolerance(&atoms, options.group_tolerance, &conj);
        // The same partition (in any order of the groups)?
        let same = |a: &[poles::Group], b: &[poles::Group]| {
            let key = |v: &[poles::Group]| {
                let mut k: Vec<Vec<usize>> = v.iter().map(|g| g.atoms.clone()).collect();
                k.sort();
                k
            };
            a.len() == b.len() && key(a) == key(b)
        };
        refuse_hopeless(&atoms, &[&groups, &narrow], pass_speeds.len())?;
        let mut groupings = vec![];
        let alternative = !same(&groups, &narrow);
        groupings.push(Grouping::new(groups));
        if alternative {
            groupings.push(Grouping::new(narrow));
        }
        Ok(AnalyticSolution {
            problem: Problem {
                contact_stiffness,
                wear_gain,
                terms,
                speeds: pass_speeds.to_vec(),
                unit,
                atoms,
            },
            profile,
            options,
            mean_speed,
            passes: speed_ratios.len(),
            groupings,
        })
    }

    /// The number of passes n.
    pub fn passes(&self) -> usize {
        self.passes
    }

    /// The number of pole groups evaluated (after conjugate symmetry).
    pub fn pole_groups(&self) -> usize {
        self.groupings[0].groups.len()
    }

    /// alpha^n = (1 + K_b)^n, the limit of W(s) as s -> infinity.
    ///
    /// # Example
    ///
    /// An impulse keeps a delta(x) term of weight alpha^n A
    /// (`delta_coefficient`): after 1000 passes at K_b = 2e-4,
    /// alpha^n = 1.0002^1000 = 1.22138.
    ///
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::analytic::{AnalyticSolution, InitialProfile};
    ///
    /// let model = ModalModel::example(2e-4);
    /// let impulse = InitialProfile::Impulse { area: 1e-9 };
    /// let sol = AnalyticSolution::new(&model, &[1.0; 1000], impulse)?;
    /// assert!((sol.alpha_power() - 1.22138).abs() < 1e-5);
    /// let p = sol.profile_at(&[0.1])?;
    /// assert_eq!(p.delta_coefficient, Some(1e-9 * sol.alpha_power()));
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn alpha_power(&self) -> f64 {
        (self.passes as f64 * self.problem.wear_gain.ln_1p()).exp()
    }

    /// z_n at positions `x` (m). Positions before the profile starts
    /// (x < 0) give 0; x = 0 gives the limit from x > 0.
    ///
    /// Tries double precision, then double-double, each with the default
    /// pole grouping and (where it differs) the grouping by the relative
    /// tolerance alone; in double-double the grouping whose double-precision
    /// estimate was smaller goes first. The first result whose error
    /// estimate meets the tolerance is returned, otherwise
    /// [`Error::Accuracy`] with every estimate.
    pub fn profile_at(&self, x: &[f64]) -> Result<AnalyticProfile> {
        self.profile_with(x, Sums::Direct)
    }

    /// [`AnalyticSolution::profile_at`] for positions spaced (nearly)
    /// uniformly, as a grid's are, faster: e^{ct} of each simple pole from
    /// one exponential per [`CHUNK`] points times a table of e^{c m h}
    /// (docs/model.md, "The residue sums on a grid"), with the error
    /// estimate of those products. Not the bits of `profile_at` (another
    /// order of operations); the same within the two error estimates
    /// (tested). Points not uniform within their chunk are summed as
    /// `profile_at` sums them.
    ///
    /// # Example
    ///
    /// The step response after 20 passes on a 0.2 mm grid: both sums agree
    /// within their error estimates, both far below 1e-8 of max |z|.
    ///
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::analytic::{AnalyticSolution, InitialProfile};
    /// let model = ModalModel::example(2e-4);
    /// let speeds: Vec<f64> = (0..20).map(|k| 1.0 + 0.01 * (k as f64).sin()).collect();
    /// let sol = AnalyticSolution::new(&model, &speeds, InitialProfile::Step { height: 1e-6 })?;
    /// let x: Vec<f64> = (0..5000).map(|j| j as f64 * 2e-4).collect();
    /// let (a, b) = (sol.profile_at(&x)?, sol.profile_at_uniform(&x)?);
    /// let zmax = a.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    /// for j in 0..x.len() {
    ///     assert!((a.z[j] - b.z[j]).abs() <= a.point_error[j] + b.point_error[j]);
    /// }
    /// assert!(b.error_estimate < 1e-8 * zmax);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn profile_at_uniform(&self, x: &[f64]) -> Result<AnalyticProfile> {
        self.profile_with(x, Sums::Chunked)
    }

    /// [`AnalyticSolution::profile_at`] with the sums `sums`.
    fn profile_with(&self, x: &[f64], sums: Sums) -> Result<AnalyticProfile> {
        for (k, &xi) in x.iter().enumerate() {
            require_finite(&format!("x[{}]", k + 1), xi)?;
        }
        let tol = self.options.relative_tolerance;
        let try_double = matches!(self.options.precision, None | Some(Precision::Double));
        let try_dd = matches!(self.options.precision, None | Some(Precision::DoubleDouble));
        let n_g = self.groupings.len();
        // Per grouping: the description of each failed try, and the double
        // estimate relative to max |z| (infinite where none).
        let mut notes: Vec<Vec<String>> = vec![Vec::new(); n_g];
        let mut double_ratio = vec![f64::INFINITY; n_g];
        if try_double {
            for (g, grouping) in self.groupings.iter().enumerate() {
                match self.attempt::<f64>(grouping, &grouping.double, x, sums) {
                    Ok(out) => {
                        if acceptable(&out, tol) {
                            return Ok(out);
                        }
                        double_ratio[g] = out.error_estimate / max_abs(&out.z);
                        notes[g].push(format!("double: {}", describe(&out)));
                    }
                    Err(e) => notes[g].push(format!("double: {e}")),
                }
            }
        }
        if try_dd {
            let mut order: Vec<usize> = (0..n_g).collect();
            order.sort_by(|&a, &b| double_ratio[a].total_cmp(&double_ratio[b]).then(a.cmp(&b)));
            for g in order {
                let grouping = &self.groupings[g];
                match self.attempt::<DoubleDouble>(grouping, &grouping.double_double, x, sums) {
                    Ok(out) => {
                        if acceptable(&out, tol) {
                            return Ok(out);
                        }
                        notes[g].push(format!("double-double: {}", describe(&out)));
                    }
                    Err(e) => notes[g].push(format!("double-double: {e}")),
                }
            }
        }
        let mut reason = format!(
            "the residue sum cancels too much for {tol:e} relative accuracy: {}",
            notes[0].join("; ")
        );
        if n_g > 1 {
            reason.push_str(&format!(
                " (with the poles grouped by the relative tolerance alone: {})",
                notes[1].join("; ")
            ));
        }
        Err(Error::Accuracy { reason })
    }

    /// Builds (once) the polynomials of one grouping in precision T and
    /// evaluates them at x, without the accuracy check.
    fn attempt<T: Real>(
        &self,
        grouping: &Grouping,
        cache: &OnceLock<Result<Vec<GroupPoly<T>>>>,
        x: &[f64],
        sums: Sums,
    ) -> Result<AnalyticProfile> {
        let polys = cache
            .get_or_init(|| self.build::<T>(&grouping.groups))
            .as_ref()
            .map_err(Clone::clone)?;
        Ok(self.assemble(polys, x, T::PRECISION, sums))
    }

    /// z_n at positions `x` in the given precision (with the default pole
    /// grouping), with its error estimate but *without* the accuracy check:
    /// the caller must compare `error_estimate` with max |z| itself. For
    /// studies of the method.
    pub fn evaluate_unchecked(&self, x: &[f64], precision: Precision) -> Result<AnalyticProfile> {
        for (k, &xi) in x.iter().enumerate() {
            require_finite(&format!("x[{}]", k + 1), xi)?;
        }
        let g = &self.groupings[0];
        match precision {
            Precision::Double => self.attempt::<f64>(g, &g.double, x, Sums::Direct),
            Precision::DoubleDouble => {
                self.attempt::<DoubleDouble>(g, &g.double_double, x, Sums::Direct)
            }
        }
    }

    /// z_n on the grid x = 0, dx, 2 dx, ... <= length (m).
    pub fn profile_on_grid(&self, length: f64, dx: f64) -> Result<AnalyticProfile> {
        require_positive("length", length)?;
        require_positive("dx", dx)?;
        let n = (length / dx * (1.0 + 1e-12)).floor() as usize + 1;
        if n > 50_000_000 {
            return Err(Error::invalid("dx", dx, "gives more than 5e7 grid points"));
        }
        let x: Vec<f64> = (0..n).map(|k| k as f64 * dx).collect();
        self.profile_at(&x)
    }

    fn build<T: Real>(&self, groups: &[poles::Group]) -> Result<Vec<GroupPoly<T>>> {
        let k = Consts::<T>::new(&self.problem);
        par::try_map(groups.len(), &|i| {
            build_group(&self.problem, &k, &groups[i])
        })
    }

    /// scale z_unit(t) at t = (x - shift) / V, t and the scaling formed in
    /// the working precision, with error bounds; 0 for t < 0. z_unit is the
    /// response to Z_0 = 1, 1/s or b/(s^2+b^2).
    fn unit_response<T: Real>(
        polys: &[GroupPoly<T>],
        x: &[f64],
        shift: f64,
        scale: T,
        speed: f64,
    ) -> Vec<(f64, f64)> {
        let v = T::of(speed);
        par::map_min(x.len(), 16, &|i| {
            point_response(polys, x[i], shift, scale, v)
        })
    }

    fn assemble<T: Real>(
        &self,
        polys: &[GroupPoly<T>],
        x: &[f64],
        precision: Precision,
        sums: Sums,
    ) -> AnalyticProfile {
        let v = self.mean_speed;
        let response = |shift: f64, scale: T| match sums {
            Sums::Direct => Self::unit_response(polys, x, shift, scale, v),
            Sums::Chunked => chunked::unit_response(polys, x, shift, scale, v),
        };
        let (z, err): (Vec<f64>, Vec<f64>) = match self.profile {
            InitialProfile::Bump {
                length,
                height,
                position,
            } => {
                let h = T::of(height);
                let a = response(position, h);
                // x0 + l rounded once: the bump's end is that double.
                let b = response(position + length, h);
                a.iter()
                    .zip(&b)
                    .map(|(p, q)| {
                        let z = p.0 - q.0;
                        (z, p.1 + q.1 + f64::EPSILON / 2.0 * z.abs())
                    })
                    .unzip()
            }
            _ => {
                let scale = match self.profile {
                    InitialProfile::Impulse { area } => T::of(area) / T::of(v),
                    InitialProfile::Step { height } => T::of(height),
                    InitialProfile::Sine { amplitude, .. } => T::of(amplitude),
                    InitialProfile::Bump { .. } => unreachable!(),
                };
                response(0.0, scale).into_iter().unzip()
            }
        };
        let error_estimate = err.iter().fold(0.0f64, |a, &b| {
            if b.is_nan() || a.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        });
        AnalyticProfile {
            x: x.to_vec(),
            z,
            point_error: err,
            error_estimate,
            delta_coefficient: match self.profile {
                InitialProfile::Impulse { area } => Some(area * self.alpha_power()),
                _ => None,
            },
            precision_used: precision,
            passes: self.passes,
        }
    }
}

/// scale z_unit(t) at one position `xi` (m), t = (xi - shift) / v: the sum
/// of every group's value at t, with its error bound; 0 for t < 0.
#[inline]
fn point_response<T: Real>(
    polys: &[GroupPoly<T>],
    xi: f64,
    shift: f64,
    scale: T,
    v: T,
) -> (f64, f64) {
    let t = (T::of(xi) - T::of(shift)) / v;
    if t < T::of(0.0) {
        return (0.0, 0.0);
    }
    let mut sum = T::of(0.0);
    let mut e = 0.0;
    let mut mag = 0.0;
    for g in polys {
        let (gv, ge) = g.eval(t);
        sum = sum + gv;
        mag += gv.to_f64().abs();
        e += ge;
    }
    finish_point(sum, mag, e, polys.len(), scale)
}

/// The scaled sum of one point and its error bound from the sum over the
/// groups `sum`, the sum of their moduli `mag` and of their bounds `e`.
#[inline]
fn finish_point<T: Real>(sum: T, mag: f64, e: f64, groups: usize, scale: T) -> (f64, f64) {
    let scale_abs = scale.abs().to_f64();
    // The sum over groups adds a few round-offs of its terms; the
    // scaled result is then rounded to a double.
    let sum_err = T::UNIT_ROUNDOFF * ((groups as f64).sqrt() * 2.0 + 2.0) * mag;
    let z = (sum * scale).to_f64();
    (z, scale_abs * (e + sum_err) + f64::EPSILON / 2.0 * z.abs())
}

/// What [`AnalyticSolution::setup`] needs of a model: the terms of D, K_b,
/// k_c (for the modal terms) and the mean speed V (m/s).
struct Dynamics {
    terms: Vec<Term>,
    wear_gain: f64,
    contact_stiffness: f64,
    mean_speed: f64,
}

/// The distinct speed ratios, ascending, with their multiplicities; each
/// ratio must be finite and > 0.
fn distinct_speeds(speed_ratios: &[f64]) -> Result<Vec<(f64, usize)>> {
    for (k, &a) in speed_ratios.iter().enumerate() {
        if !(a.is_finite() && a > 0.0) {
            return Err(Error::invalid(
                format!("speed_ratio[{}]", k + 1),
                a,
                "must be a finite number > 0",
            ));
        }
    }
    let mut sorted = speed_ratios.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut speeds: Vec<(f64, usize)> = Vec::new();
    for a in sorted {
        match speeds.last_mut() {
            Some((u, m)) if *u == a => *m += 1,
            _ => speeds.push((a, 1)),
        }
    }
    Ok(speeds)
}

/// Refuses at once (before any residue is built) a problem every one of
/// whose pole groupings holds a group that the nearly-confluent expansion
/// cannot sum in any precision ([`poles::infeasible_group`]): many
/// distinct but nearly equal speeds (`distinct` of them) chain their poles
/// into one wide group. Without this check the refusal came after the
/// whole build, in both precisions (minutes for 10,000 speeds).
fn refuse_hopeless(
    atoms: &[poles::Atom],
    groupings: &[&[poles::Group]],
    distinct: usize,
) -> Result<()> {
    let mut first = None;
    for g in groupings {
        match poles::infeasible_group(atoms, g, residues::MAX_EXTRA_TERMS) {
            Some(found) => first = first.or(Some(found)),
            None => return Ok(()),
        }
    }
    let Some((m, c, spread)) = first else {
        return Ok(());
    };
    Err(Error::Accuracy {
        reason: format!(
            "{distinct} distinct speeds put {m} nearly coincident poles near s = {:.6e}{:+.6e}i \
             (spread {spread:.3e} 1/s): too many and too far apart for the confluent expansion \
             in any precision, so the residue sum cannot be formed (refused before the work); \
             the time-domain simulation or the expected growth rate handle such sequences, \
             as would fewer distinct speeds (speeds rounded to fewer digits group exactly)",
            c.re, c.im
        ),
    })
}

fn max_abs(z: &[f64]) -> f64 {
    z.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

fn acceptable(p: &AnalyticProfile, tol: f64) -> bool {
    let e = p.error_estimate;
    let zmax = max_abs(&p.z);
    e.is_finite()
        && zmax.is_finite()
        && p.z.iter().all(|v| v.is_finite())
        && e <= tol * (zmax - e).max(0.0)
        || (e == 0.0 && zmax == 0.0)
}

fn describe(p: &AnalyticProfile) -> String {
    format!(
        "error estimate {:.3e} against max |z| {:.3e}",
        p.error_estimate,
        max_abs(&p.z)
    )
}
