//! Stage I of the paper's figure 1: the modal wheel/rail dynamics, eq (1)-(3).
//!
//! Each mode `i` obeys, in the wheel's own time tau = x / (a V),
//!
//! ```text
//! y_i'' + 2 zeta_i w_i y_i' + w_i^2 y_i = (k_c / m_i) (p_i - 1) z(x)        eq (1)
//! y_wheel = sum_i p_i y_i                                                  eq (2)
//! y_rail  = sum_i y_i                                                      eq (3)
//! ```
//!
//! Modes are normalised to unit rail displacement at the contact, so `p_i`
//! (the *wheel participation*) is the wheel displacement per unit rail
//! displacement in mode `i`, and `m_i` is the modal mass of that shape.
//! All quantities are SI: Hz for [`Mode::frequency_hz`], kg, N/m, m/s.

use serde::{Deserialize, Serialize};

use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result, require_finite, require_positive};
use crate::sections::Section;
use crate::toml_kind::TomlKind;
use num_complex::Complex64;

/// One vibration mode of the wheel/rail system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mode {
    /// Natural frequency w_i / 2 pi, Hz.
    pub frequency_hz: f64,
    /// Modal damping ratio zeta_i (dimensionless, > 0).
    pub damping_ratio: f64,
    /// Modal mass m_i, kg, for the mode scaled to unit rail displacement.
    pub modal_mass: f64,
    /// Wheel participation p_i: wheel displacement per unit rail displacement.
    pub wheel_participation: f64,
}

impl Mode {
    /// Natural angular frequency w_i, rad/s.
    pub fn angular_frequency(&self) -> f64 {
        std::f64::consts::TAU * self.frequency_hz
    }

    /// The mode's contact-force gain K_ci = (k_c / m_i)(1 - p_i)^2 of eq (9), 1/s^2.
    pub fn force_gain(&self, contact_stiffness: f64) -> f64 {
        let q = 1.0 - self.wheel_participation;
        contact_stiffness / self.modal_mass * q * q
    }
}

/// The parts of a [`ModalModel`] as plain data, every field public and
/// unchecked: what a model is built from ([`ModalModel::from_parts`], which
/// validates them) and what [`ModalModel::into_parts`] gives back to change.
/// It is also the model file's form (the keys of docs/formats.md): a model
/// read by serde goes through it and is validated.
///
/// # Example
/// ```
/// use corrugation::ModalModel;
/// let mut parts = ModalModel::example(1e-5).into_parts();
/// parts.mean_speed = 30.0;
/// let faster = ModalModel::from_parts(parts.clone()).unwrap();
/// assert_eq!(faster.mean_speed(), 30.0);
/// parts.mean_speed = -1.0;
/// assert!(ModalModel::from_parts(parts).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalModelParts {
    /// Optional label.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Mean pass speed V, m/s. Frequencies "at mean speed" are V / wavelength.
    pub mean_speed: f64,
    /// Linearised Hertz contact stiffness k_c, N/m.
    pub contact_stiffness: f64,
    /// Optional static wheel load P0, N: the load the contact was
    /// linearised at. Needed only for the linear limit (the corrugation
    /// amplitude at which the linearised dynamic contact force reaches P0,
    /// [`crate::growth::linear_limit_amplitude`]); written only when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_load: Option<f64>,
    /// Wear gain K_b per pass of this model (eq 6); alpha = 1 + K_b (eq 5).
    pub wear_gain: f64,
    /// How many real passes one pass of this model stands for (the paper's
    /// accelerated-wear factor F). 1 for a model of real passes.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub wear_acceleration: f64,
    /// The contact filter of the model (`contact_filter = "none" |
    /// "hertz"`); absent means none. See [`ModalModel::filter`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_filter: Option<FilterKind>,
    /// The Hertz semi-axis along the rail a, m; required with
    /// `contact_filter = "hertz"`, refused otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_semi_axis: Option<f64>,
    /// The band of the fit, Hz (temporal frequency of the wheel at speed
    /// ratio 1): required with sections, refused with modes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_band_hz: Option<[f64; 2]>,
    /// The fit error max |D_fit - D| / max |1 - D| over the band
    /// (optional, with sections only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_error: Option<f64>,
    /// The modes (the mode form): at least one, or none in the section form.
    #[serde(rename = "mode", default, skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<Mode>,
    /// The fitted sections of D(s) (the section form, [`crate::fit`] eq
    /// (F1)): D(s) in the wheel's time at speed ratio 1, s in rad/s; empty
    /// in the mode form.
    #[serde(rename = "section", default, skip_serializing_if = "Vec::is_empty")]
    pub fit_sections: Vec<Section>,
}

/// The complete modal model of the feedback loop: dynamics (eq 1-3), the
/// linearised contact stiffness and the wear gain of eq (4)-(6).
///
/// Its fields are private: a `ModalModel` that exists has passed
/// [`ModalModel::validate`] (built by [`ModalModel::from_parts`], read by
/// [`ModalModel::from_toml_str`] or serde, or derived from a valid one);
/// the getters read them, [`ModalModel::into_parts`] gives them back to
/// change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ModalModelParts", into = "ModalModelParts")]
pub struct ModalModel {
    /// Optional label.
    pub(crate) name: Option<String>,
    /// Mean pass speed V, m/s. Frequencies "at mean speed" are V / wavelength.
    pub(crate) mean_speed: f64,
    /// Linearised Hertz contact stiffness k_c, N/m.
    pub(crate) contact_stiffness: f64,
    /// Optional static wheel load P0, N: the load the contact was
    /// linearised at. Needed only for the linear limit (the corrugation
    /// amplitude at which the linearised dynamic contact force reaches P0,
    /// [`crate::growth::linear_limit_amplitude`]); written only when present.
    pub(crate) wheel_load: Option<f64>,
    /// Wear gain K_b per pass of this model (eq 6); alpha = 1 + K_b (eq 5).
    pub(crate) wear_gain: f64,
    /// How many real passes one pass of this model stands for (the paper's
    /// accelerated-wear factor F). 1 for a model of real passes.
    pub(crate) wear_acceleration: f64,
    /// The contact filter of the model (`contact_filter = "none" |
    /// "hertz"`); absent means none. See [`ModalModel::filter`].
    pub(crate) contact_filter: Option<FilterKind>,
    /// The Hertz semi-axis along the rail a, m; required with
    /// `contact_filter = "hertz"`, refused otherwise.
    pub(crate) contact_semi_axis: Option<f64>,
    /// The band of the fit, Hz (temporal frequency of the wheel at speed
    /// ratio 1): required with sections, refused with modes.
    pub(crate) fit_band_hz: Option<[f64; 2]>,
    /// The fit error max |D_fit - D| / max |1 - D| over the band
    /// (optional, with sections only).
    pub(crate) fit_error: Option<f64>,
    /// The modes (the mode form): at least one, or none in the section form.
    pub(crate) modes: Vec<Mode>,
    /// The fitted sections of D(s) (the section form, [`crate::fit`] eq
    /// (F1)): D(s) in the wheel's time at speed ratio 1, s in rad/s; empty
    /// in the mode form.
    pub(crate) fit_sections: Vec<Section>,
}

impl From<ModalModel> for ModalModelParts {
    fn from(m: ModalModel) -> ModalModelParts {
        ModalModelParts {
            name: m.name,
            mean_speed: m.mean_speed,
            contact_stiffness: m.contact_stiffness,
            wheel_load: m.wheel_load,
            wear_gain: m.wear_gain,
            wear_acceleration: m.wear_acceleration,
            contact_filter: m.contact_filter,
            contact_semi_axis: m.contact_semi_axis,
            fit_band_hz: m.fit_band_hz,
            fit_error: m.fit_error,
            modes: m.modes,
            fit_sections: m.fit_sections,
        }
    }
}

impl TryFrom<ModalModelParts> for ModalModel {
    type Error = Error;

    /// [`ModalModel::from_parts`].
    fn try_from(p: ModalModelParts) -> Result<ModalModel> {
        ModalModel::from_parts(p)
    }
}

impl ModalModel {
    /// The model of `parts`, validated ([`ModalModel::validate`]).
    pub fn from_parts(parts: ModalModelParts) -> Result<ModalModel> {
        let m = ModalModel::from_parts_unchecked(parts);
        m.validate()?;
        Ok(m)
    }

    /// The model of `parts` as they are, for the crate's own derivations
    /// that validate afterwards.
    pub(crate) fn from_parts_unchecked(p: ModalModelParts) -> ModalModel {
        ModalModel {
            name: p.name,
            mean_speed: p.mean_speed,
            contact_stiffness: p.contact_stiffness,
            wheel_load: p.wheel_load,
            wear_gain: p.wear_gain,
            wear_acceleration: p.wear_acceleration,
            contact_filter: p.contact_filter,
            contact_semi_axis: p.contact_semi_axis,
            fit_band_hz: p.fit_band_hz,
            fit_error: p.fit_error,
            modes: p.modes,
            fit_sections: p.fit_sections,
        }
    }

    /// The same model at mean speed `mean_speed` (m/s), validated.
    pub fn with_mean_speed(&self, mean_speed: f64) -> Result<ModalModel> {
        let mut p = self.clone().into_parts();
        p.mean_speed = mean_speed;
        ModalModel::from_parts(p)
    }

    /// The same model with the static wheel load `wheel_load` (N; `None`
    /// removes it), validated.
    pub fn with_wheel_load(&self, wheel_load: Option<f64>) -> Result<ModalModel> {
        let mut p = self.clone().into_parts();
        p.wheel_load = wheel_load;
        ModalModel::from_parts(p)
    }

    /// The same model without its contact filter (nor its semi-axis).
    pub fn without_contact_filter(&self) -> ModalModel {
        let mut m = self.clone();
        (m.contact_filter, m.contact_semi_axis) = (None, None);
        m
    }

    /// The same model written as its own sections ([`ModalModel::sections`],
    /// the section form: no modes) holding on `band_hz` (Hz, at speed ratio
    /// 1), validated.
    ///
    /// ```
    /// use corrugation::ModalModel;
    /// // A fitted model holds D(0) = 1: the example's static share is 1 + 2.7e-5.
    /// let m = ModalModel::example(1e-5);
    /// assert!(m.in_section_form([20.0, 3000.0]).is_err());
    /// let f = ModalModel::example_section_form(1e-5);
    /// assert!(f.is_fitted() && f.modes().is_empty() && f.sections().len() == 2);
    /// ```
    pub fn in_section_form(&self, band_hz: [f64; 2]) -> Result<ModalModel> {
        let mut p = self.clone().into_parts();
        p.fit_sections = self.sections();
        p.modes.clear();
        p.fit_band_hz = Some(band_hz);
        ModalModel::from_parts(p)
    }

    /// The example model ([`ModalModel::example`]) as a fitted model: its
    /// modal masses scaled so that D(0) = 1 (A(0) = 1, what a fitted model
    /// must hold), written as its own four-pole sections on [20, 3000] Hz
    /// ([`ModalModel::in_section_form`]). For examples and tests.
    pub fn example_section_form(wear_gain: f64) -> ModalModel {
        let example = ModalModel::example(wear_gain);
        let d0 = example.static_force_fraction();
        let mut m = example;
        m.modes.iter_mut().for_each(|mode| mode.modal_mass *= d0);
        m.in_section_form([20.0, 3000.0])
            .expect("the scaled example holds D(0) = 1")
    }

    /// The parts, to change and build again with [`ModalModel::from_parts`].
    pub fn into_parts(self) -> ModalModelParts {
        ModalModelParts::from(self)
    }

    /// The optional label.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The mean pass speed V, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The linearised Hertz contact stiffness k_c, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.contact_stiffness
    }

    /// The static wheel load P0 the contact was linearised at, N, if given.
    pub fn wheel_load(&self) -> Option<f64> {
        self.wheel_load
    }

    /// The wear gain K_b per pass of this model (eq 6).
    pub fn wear_gain(&self) -> f64 {
        self.wear_gain
    }

    /// How many real passes one pass of this model stands for (F).
    pub fn wear_acceleration(&self) -> f64 {
        self.wear_acceleration
    }

    /// The contact filter named in the file (`contact_filter`), if any; the
    /// filter itself is [`ModalModel::filter`].
    pub fn contact_filter_kind(&self) -> Option<FilterKind> {
        self.contact_filter
    }

    /// The Hertz semi-axis along the rail a, m, if given.
    pub fn contact_semi_axis(&self) -> Option<f64> {
        self.contact_semi_axis
    }

    /// The fit error of a fitted model, if given.
    pub fn fit_error(&self) -> Option<f64> {
        self.fit_error
    }

    /// The modes (the mode form; empty in the section form).
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// The fitted sections of D(s) (the section form; empty in the mode
    /// form). [`ModalModel::sections`] gives the sections of either form.
    pub fn fit_sections(&self) -> &[Section] {
        &self.fit_sections
    }
}

/// The contact filter named in a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    /// No filter (H = 1).
    None,
    /// The Hertz line-load filter with `contact_semi_axis`.
    Hertz,
}

/// Largest contact semi-axis a, m: contact patches of steel wheels on
/// rails are about 6 mm long; 1 m refuses unit slips (mm for m).
pub const MAX_CONTACT_SEMI_AXIS: f64 = 1.0;

/// How far the fitted D(0) may be from 1 (A(0) = 1).
pub const DC_TOLERANCE: f64 = 1e-9;

/// Largest mean speed V, m/s (1080 km/h): beyond any wheel on a rail (the
/// rail speed record is 160 m/s).
pub const MAX_MEAN_SPEED: f64 = 300.0;

/// Largest contact stiffness k_c, N/m: 500 times the Hertz stiffness of a
/// steel wheel on a steel rail under the heaviest axle loads (about 2e9 N/m).
pub const MAX_CONTACT_STIFFNESS: f64 = 1e12;

/// Largest static wheel load P0, N: the heaviest wheel loads are about
/// 2e5 N (the same bound as the physical parameters' `wheel_load`).
pub const MAX_WHEEL_LOAD: f64 = 1e7;

/// Largest wear acceleration F: a rail carries of order 1e8 wheel passes
/// in its life, so one model pass can stand for at most about that many.
pub const MAX_WEAR_ACCELERATION: f64 = 1e9;

/// Largest mode frequency, Hz: at 1 MHz the wavelength at 300 m/s is
/// 0.3 mm, shorter than the contact patch filters by far.
pub const MAX_FREQUENCY_HZ: f64 = 1e6;

/// Largest damping ratio: modes of rail pads and ballast have ratios
/// below 1; 100 keeps overdamped modes (handled exactly) and refuses typos.
pub const MAX_DAMPING_RATIO: f64 = 100.0;

/// The rules of section `k` (from 0; named 1-based as `section[k+1].key`):
/// numerators finite; a1, a0, p > 0 (stable); the natural frequency
/// sqrt(a0) / 2 pi and p / 2 pi at most [`MAX_FREQUENCY_HZ`]; the damping
/// ratio a1 / (2 sqrt(a0)) at most [`MAX_DAMPING_RATIO`].
fn validate_section(k: usize, t: &Section) -> Result<()> {
    let f = |name: &str| format!("section[{}].{name}", k + 1);
    let w_max = std::f64::consts::TAU * MAX_FREQUENCY_HZ;
    match *t {
        Section::Second { b1, b0, a1, a0 } => {
            require_finite(&f("b1"), b1)?;
            require_finite(&f("b0"), b0)?;
            require_in_range(
                &f("a0"),
                a0,
                w_max * w_max,
                "1/s^2 (w_n^2: a natural frequency above 1 MHz, a wavelength far shorter than \
                 the contact patch; > 0 for a stable pair)",
            )?;
            require_positive(&f("a1"), a1)?;
            let zeta = a1 / (2.0 * a0.sqrt());
            if zeta > MAX_DAMPING_RATIO {
                return Err(Error::invalid(
                    f("a1"),
                    a1,
                    format!(
                        "the damping ratio a1 / (2 sqrt(a0)) = {zeta} must be at most \
                         {MAX_DAMPING_RATIO}"
                    ),
                ));
            }
            Ok(())
        }
        Section::First { r, p } => {
            require_finite(&f("r"), r)?;
            require_in_range(
                &f("p"),
                p,
                w_max,
                "1/s (a real pole above 1 MHz; > 0 for a stable pole)",
            )
        }
    }
}

/// The model's bounds on a fitted section (the sections themselves are a
/// leaf, `crate::sections`; the bounds are the model file's).
impl Section {
    /// Whether the section keeps within the bounds a model file's loader
    /// sets on it ([`ModalModel::validate`]): its natural
    /// frequency sqrt(a0) / 2 pi, or p / 2 pi, at most
    /// [`MAX_FREQUENCY_HZ`], and a pair's damping ratio
    /// a1 / (2 sqrt(a0)) at most [`MAX_DAMPING_RATIO`].
    pub fn within_model_bounds(&self) -> bool {
        let w_max = std::f64::consts::TAU * MAX_FREQUENCY_HZ;
        match *self {
            Section::Second { a1, a0, .. } => {
                a0 <= w_max * w_max && a1 <= 2.0 * MAX_DAMPING_RATIO * a0.sqrt()
            }
            Section::First { p, .. } => p <= w_max,
        }
    }
}

/// Checks that `value` is finite, > 0 and at most `max`; `why` says why the
/// bound holds.
pub(crate) fn require_in_range(field: &str, value: f64, max: f64, why: &str) -> Result<()> {
    require_positive(field, value)?;
    if value > max {
        return Err(Error::invalid(
            field,
            value,
            format!("must be at most {max}: {why}"),
        ));
    }
    Ok(())
}

/// Checks the wear gain K_b per pass (dimensionless): finite, |K_b| < 1.
pub(crate) fn require_wear_gain(wear_gain: f64) -> Result<()> {
    require_finite("wear_gain", wear_gain)?;
    if wear_gain.abs() >= 1.0 {
        return Err(Error::invalid(
            "wear_gain",
            wear_gain,
            "|wear_gain| must be < 1 (the wear per pass must be small against the profile)",
        ));
    }
    Ok(())
}

fn one() -> f64 {
    1.0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl ModalModel {
    /// Checks every rule of the model; the first violation is returned with
    /// its field path (`mode[2].modal_mass`, 1-based like the TOML file).
    ///
    /// Every value finite; mean speed, contact stiffness, frequencies,
    /// damping ratios and modal masses > 0; each at most its bound
    /// ([`MAX_MEAN_SPEED`], [`MAX_CONTACT_STIFFNESS`], [`MAX_FREQUENCY_HZ`],
    /// [`MAX_DAMPING_RATIO`]); the optional wheel load > 0 and at most
    /// [`MAX_WHEEL_LOAD`]; |wear_gain| < 1; 1 <= wear_acceleration
    /// <= [`MAX_WEAR_ACCELERATION`]; each mode's force gain K_ci and static
    /// share K_ci / w_i^2 finite.
    ///
    /// Damping ratios >= 1 (overdamped modes) are accepted: the transfer
    /// function, the growth analysis and the time-domain simulator handle
    /// them exactly; the analytic residue sums treat zeta = 1 as a
    /// confluent (double) pole.
    pub fn validate(&self) -> Result<()> {
        require_in_range(
            "mean_speed",
            self.mean_speed,
            MAX_MEAN_SPEED,
            "m/s, faster than any wheel on a rail",
        )?;
        require_in_range(
            "contact_stiffness",
            self.contact_stiffness,
            MAX_CONTACT_STIFFNESS,
            "N/m, far stiffer than a steel wheel on a steel rail",
        )?;
        if let Some(load) = self.wheel_load {
            require_in_range(
                "wheel_load",
                load,
                MAX_WHEEL_LOAD,
                "N, far above the heaviest wheel loads (about 2e5 N)",
            )?;
        }
        require_wear_gain(self.wear_gain)?;
        require_finite("wear_acceleration", self.wear_acceleration)?;
        if !(1.0..=MAX_WEAR_ACCELERATION).contains(&self.wear_acceleration) {
            return Err(Error::invalid(
                "wear_acceleration",
                self.wear_acceleration,
                format!(
                    "must be in [1, {MAX_WEAR_ACCELERATION}] (real passes per model pass; a rail \
                     carries of order 1e8 in its life)"
                ),
            ));
        }
        self.validate_filter()?;
        match (self.modes.is_empty(), self.fit_sections.is_empty()) {
            (true, true) => Err(Error::invalid(
                "mode",
                "[]",
                "at least one [[mode]] (or, for a fitted model, [[section]]) is required",
            )),
            (false, false) => Err(Error::invalid(
                "section",
                format!("{} sections", self.fit_sections.len()),
                "a model has either [[mode]] tables or [[section]] tables (a fitted model), \
                 not both",
            )),
            (false, true) => {
                for (key, given) in [
                    ("fit_band_hz", self.fit_band_hz.is_some()),
                    ("fit_error", self.fit_error.is_some()),
                ] {
                    if given {
                        return Err(Error::invalid(
                            key,
                            "(given)",
                            "belongs to a fitted model ([[section]] tables), not to [[mode]] \
                             tables",
                        ));
                    }
                }
                for (k, m) in self.modes.iter().enumerate() {
                    self.validate_mode(k, m)?;
                }
                Ok(())
            }
            (true, false) => self.validate_fit(),
        }
    }

    /// The rules of the contact filter keys.
    fn validate_filter(&self) -> Result<()> {
        match (self.contact_filter, self.contact_semi_axis) {
            (Some(FilterKind::Hertz), Some(a)) => require_in_range(
                "contact_semi_axis",
                a,
                MAX_CONTACT_SEMI_AXIS,
                "m, far longer than a wheel/rail contact patch (about 6 mm)",
            ),
            (Some(FilterKind::Hertz), None) => Err(Error::invalid(
                "contact_semi_axis",
                "(missing)",
                "is required with contact_filter = \"hertz\" (the Hertz semi-axis along the \
                 rail, m)",
            )),
            (_, Some(a)) => Err(Error::invalid(
                "contact_semi_axis",
                a,
                "is used only with contact_filter = \"hertz\"",
            )),
            (_, None) => Ok(()),
        }
    }

    /// The rules of the section form: the band, the error, every section
    /// (finite, stable, bounded; `section[k].key`, 1-based) and D(0) = 1.
    fn validate_fit(&self) -> Result<()> {
        let Some([lo, hi]) = self.fit_band_hz else {
            return Err(Error::invalid(
                "fit_band_hz",
                "(missing)",
                "is required with [[section]] tables: the band the fit holds on, [fmin, fmax] Hz",
            ));
        };
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo && hi <= MAX_FREQUENCY_HZ) {
            return Err(Error::invalid(
                "fit_band_hz",
                format!("[{lo}, {hi}]"),
                format!("must be [fmin, fmax] Hz with 0 <= fmin < fmax <= {MAX_FREQUENCY_HZ}"),
            ));
        }
        if let Some(e) = self.fit_error {
            require_finite("fit_error", e)?;
            if e < 0.0 {
                return Err(Error::invalid("fit_error", e, "must be >= 0"));
            }
        }
        for (k, t) in self.fit_sections.iter().enumerate() {
            validate_section(k, t)?;
        }
        let dc: f64 = self.fit_sections.iter().map(Section::dc).sum();
        if (dc - 1.0).abs() > DC_TOLERANCE || dc.is_nan() {
            return Err(Error::invalid(
                "section",
                format!("D(0) = {dc}"),
                format!(
                    "D(0) = sum b0 / a0 + sum r / p must be 1 within {DC_TOLERANCE:e} (A(0) = 1: \
                     a free wheel feels no static force change)"
                ),
            ));
        }
        self.validate_passive([lo, hi])
    }

    /// The passivity of the fitted D over the band (docs/model.md, "The
    /// fitted model is passive"): with D = k_c G / (1 + k_c G), G = G_w + G_r
    /// the receptance of wheel and rail, a passive wheel and track absorb
    /// power at every w > 0, Im G(i w) <= 0, and since
    /// Im D = -Im(1 / (1 + k_c G)) = k_c Im G / |1 + k_c G|^2 that is
    ///
    /// ```text
    /// Im D(i w) <= 0   for w > 0   (each mode: Im K_ci / D_i(i w) <= 0)
    /// ```
    ///
    /// checked on a grid uniform in ln f over the band (from a thousandth
    /// of its top where it starts at 0 Hz) of step zeta_min / 4 (at most
    /// 1/200) plus every resonance inside, to within the fit's own error:
    /// Im D <= 2 e M + 1e-9 M, with e = `fit_error` (0 where absent) and
    /// M = max |1 - D| on the grid (the fit error's scale; twice, for the
    /// error between the fit's samples). A violation names the section of
    /// the largest positive Im there and the frequency.
    fn validate_passive(&self, [lo, hi]: [f64; 2]) -> Result<()> {
        let resonances = self.resonances();
        let zeta = resonances
            .iter()
            .map(|&(_, z)| z.clamp(1e-7, 1.0))
            .fold(1.0, f64::min);
        let (ulo, uhi) = (lo.max(1e-3 * hi).ln(), hi.ln());
        let step = (zeta / 4.0).min(5e-3).max((uhi - ulo) / 200_000.0);
        let n = ((uhi - ulo) / step).ceil().max(1.0) as usize;
        let mut freqs: Vec<f64> = (0..=n)
            .map(|k| (ulo + (uhi - ulo) * k as f64 / n as f64).exp().min(hi))
            .collect();
        freqs.extend(resonances.iter().map(|&(f, _)| f).filter(|&f| f > 0.0));
        let d_at = |f: f64| -> Complex64 {
            let s = Complex64::new(0.0, std::f64::consts::TAU * f);
            self.fit_sections.iter().map(|t| t.eval(s)).sum()
        };
        let values: Vec<Complex64> = freqs.iter().map(|&f| d_at(f)).collect();
        let scale = values.iter().map(|d| (1.0 - d).norm()).fold(0.0, f64::max);
        let slack = (2.0 * self.fit_error.unwrap_or(0.0) + 1e-9) * scale;
        let Some(k) = (0..freqs.len()).max_by(|&a, &b| values[a].im.total_cmp(&values[b].im))
        else {
            return Ok(());
        };
        if values[k].im <= slack {
            return Ok(());
        }
        let f = freqs[k];
        let s = Complex64::new(0.0, std::f64::consts::TAU * f);
        let worst = (0..self.fit_sections.len())
            .max_by(|&a, &b| {
                let ia = self.fit_sections[a].eval(s).im;
                ia.total_cmp(&self.fit_sections[b].eval(s).im)
            })
            .unwrap_or(0);
        Err(Error::invalid(
            format!("section[{}]", worst + 1),
            format!("Im D = {:e} at {f:.6} Hz", values[k].im),
            format!(
                "the sections describe an active contact, not a wheel and a track: a passive one \
                 has Im D(i w) <= 0 at every frequency of fit_band_hz (D = k_c G / (1 + k_c G) \
                 with Im G <= 0), here above the fit's own error {slack:e} (2 fit_error \
                 max |1 - D|); this section has the largest Im there. Were its numbers edited? \
                 Fit the model again (corrugation model --physical ...)"
            ),
        ))
    }

    /// The rules of mode `k` (from 0).
    fn validate_mode(&self, k: usize, m: &Mode) -> Result<()> {
        let f = |name: &str| format!("mode[{}].{name}", k + 1);
        require_in_range(
            &f("frequency_hz"),
            m.frequency_hz,
            MAX_FREQUENCY_HZ,
            "Hz, a wavelength far shorter than the contact patch",
        )?;
        require_in_range(
            &f("damping_ratio"),
            m.damping_ratio,
            MAX_DAMPING_RATIO,
            "track modes have ratios below 1",
        )?;
        // No upper bound on the modal mass and the participation: scaled to
        // unit rail displacement, both grow without bound as the rail's
        // share of the mode shrinks (derived chains reach 1e32 kg); the
        // force gain and the static share must be finite instead.
        require_positive(&f("modal_mass"), m.modal_mass)?;
        require_finite(&f("wheel_participation"), m.wheel_participation)?;
        let gain = m.force_gain(self.contact_stiffness);
        let share = gain / m.angular_frequency().powi(2);
        if gain.is_finite() && !share.is_finite() {
            return Err(Error::invalid(
                f("frequency_hz"),
                m.frequency_hz,
                format!(
                    "the mode's static share K_ci / w_i^2 = {share} is not finite (the frequency \
                     is too small for its force gain {gain} 1/s^2)"
                ),
            ));
        }
        if !gain.is_finite() {
            let q = 1.0 - m.wheel_participation;
            let (key, value) = if (q * q).is_finite() {
                ("modal_mass", m.modal_mass)
            } else {
                ("wheel_participation", m.wheel_participation)
            };
            return Err(Error::invalid(
                f(key),
                value,
                format!(
                    "the force gain k_c (1 - p)^2 / m = {gain} 1/s^2 is not finite (with \
                     wheel_participation = {})",
                    m.wheel_participation
                ),
            ));
        }
        Ok(())
    }

    /// Parses and validates the TOML form of the model.
    ///
    /// # Example
    ///
    /// The contact mode of the preset `table1` on its own (297.57 Hz): 300 Hz
    /// at 22.22 m/s is a wavelength of 74.07 mm; an unknown key is refused
    /// with its name.
    ///
    /// ```
    /// use corrugation::ModalModel;
    /// let text = r#"
    /// name = "one mode"
    /// mean_speed = 22.22
    /// contact_stiffness = 1.2543e9
    /// wear_gain = 2e-7
    ///
    /// [[mode]]
    /// frequency_hz = 297.572
    /// damping_ratio = 0.0021
    /// modal_mass = 580470.8
    /// wheel_participation = 40.7228
    /// "#;
    /// let m = ModalModel::from_toml_str(text).unwrap();
    /// assert_eq!(m.modes().len(), 1);
    /// assert!((m.wavelength_of(300.0) - 0.074067).abs() < 1e-6);
    /// let err = ModalModel::from_toml_str(&text.replace("wear_gain", "wear_gian")).unwrap_err();
    /// assert!(err.to_string().contains("wear_gian"), "{err}");
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Self> {
        if text.trim().is_empty() {
            return Err(Error::parse("model", "the file is empty"));
        }
        let parts: ModalModelParts = toml::from_str(text).map_err(|e| {
            crate::toml_kind::explain(
                text,
                &[TomlKind::Model, TomlKind::FittedModel],
                Error::parse("model TOML", e.to_string()),
            )
        })?;
        ModalModel::from_parts(parts)
    }

    /// The TOML form, loadable by [`ModalModel::from_toml_str`]; numbers are
    /// printed so that they read back to the same doubles.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a validated model always serialises")
    }

    /// sum_i K_ci / w_i^2 (D(0) = sum b0 / a0 + sum r / p for a fitted
    /// model): the static contact-force change per unit profile
    /// height is 1 minus this. A free wheel (no primary suspension) feels no
    /// static force change, so a physical model has this equal to 1, i.e.
    /// A(0) = 1.
    pub fn static_force_fraction(&self) -> f64 {
        if self.is_fitted() {
            return self.fit_sections.iter().map(Section::dc).sum();
        }
        self.modes
            .iter()
            .map(|m| m.force_gain(self.contact_stiffness) / m.angular_frequency().powi(2))
            .sum()
    }

    /// Whether the model is in the section form (a fitted model).
    pub fn is_fitted(&self) -> bool {
        !self.fit_sections.is_empty()
    }

    /// D(s)'s sections in the wheel's time at speed ratio 1 (s in rad/s),
    /// for both forms: the fitted sections as they are; mode i as
    /// (0 s + K_ci) / (s^2 + 2 zeta_i w_i s + w_i^2), i.e.
    /// `Second { b1: 0, b0: K_ci, a1: 2 zeta_i w_i, a0: w_i^2 }` (eq 8-9).
    /// A(s; a) = 1 + K_b H(k)^2 (1 - D(a s)).
    ///
    /// # Example
    /// The example model's contact mode: a0 = (2 pi 297.53)^2 = 3.4948e6
    /// 1/s^2, and D(0) = sum b0 / a0 = the static force fraction.
    /// ```
    /// use corrugation::{ModalModel, fit::Section};
    /// let m = ModalModel::example(1e-5);
    /// let sections = m.sections();
    /// let Section::Second { b1, a0, .. } = sections[0] else { panic!() };
    /// assert_eq!(b1, 0.0);
    /// assert!((a0 / 3.4948e6 - 1.0).abs() < 1e-4);
    /// let dc: f64 = sections.iter().map(Section::dc).sum();
    /// assert!((dc - m.static_force_fraction()).abs() < 1e-12);
    /// ```
    pub fn sections(&self) -> Vec<Section> {
        if self.is_fitted() {
            return self.fit_sections.clone();
        }
        self.modes
            .iter()
            .map(|m| {
                let w = m.angular_frequency();
                Section::Second {
                    b1: 0.0,
                    b0: m.force_gain(self.contact_stiffness),
                    a1: 2.0 * m.damping_ratio * w,
                    a0: w * w,
                }
            })
            .collect()
    }

    /// The band (Hz, temporal frequency at speed ratio 1) the fitted
    /// sections hold on; `None` for the mode form (exact at every frequency).
    pub fn fit_band_hz(&self) -> Option<[f64; 2]> {
        if self.is_fitted() {
            self.fit_band_hz
        } else {
            None
        }
    }

    /// The contact filter of the model: none unless the file names
    /// `contact_filter = "hertz"` with `contact_semi_axis`.
    ///
    /// # Example
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::modal::FilterKind;
    /// let example = ModalModel::example(1e-5);
    /// assert_eq!(example.filter().name(), "none");
    /// let mut parts = example.into_parts();
    /// parts.contact_filter = Some(FilterKind::Hertz);
    /// parts.contact_semi_axis = Some(6.2e-3);
    /// let m = ModalModel::from_parts(parts).unwrap();
    /// // H(k) = 3 j1(u) / u, u = k a: 1 - u^2 / 10 at long wavelengths, and
    /// // its first zero at u = 4.4934.
    /// assert!((m.filter().gain(1.0) - (1.0 - (6.2e-3f64).powi(2) / 10.0)).abs() < 1e-10);
    /// assert!(m.filter().gain(4.493409457909064 / 6.2e-3).abs() < 1e-12);
    /// ```
    pub fn filter(&self) -> ContactFilter {
        match (self.contact_filter, self.contact_semi_axis) {
            (Some(FilterKind::Hertz), Some(semi_axis)) => ContactFilter::Hertz { semi_axis },
            _ => ContactFilter::None,
        }
    }

    /// The same model with every damping ratio multiplied by `factor` (fig 12).
    /// Refused for a fitted model (its sections have no modal damping
    /// ratios) unless `factor` is 1, the model itself.
    pub fn with_damping_scale(&self, factor: f64) -> Result<Self> {
        require_positive("damping_scale", factor)?;
        if self.is_fitted() && factor != 1.0 {
            return Err(Error::invalid(
                "damping_scale",
                factor,
                "a fitted model ([[section]] tables) has no modal damping ratios to scale",
            ));
        }
        let mut m = self.clone();
        for mode in &mut m.modes {
            mode.damping_ratio *= factor;
        }
        Ok(m)
    }

    /// The accelerated-wear model: K_b -> F K_b, each pass standing for F
    /// times as many real passes.
    pub fn accelerated(&self, factor: f64) -> Result<Self> {
        require_finite("acceleration", factor)?;
        if factor < 1.0 {
            return Err(Error::invalid("acceleration", factor, "must be >= 1"));
        }
        let mut m = self.clone();
        m.wear_gain *= factor;
        m.wear_acceleration *= factor;
        m.validate()?;
        Ok(m)
    }

    /// The two-mode example model of the documentation (the issue's example,
    /// close to the `table1` preset with k_c rounded to 1.254e9 N/m): the
    /// wheel on the contact spring at 297.53 Hz (zeta 0.0021) and a rail mode
    /// at 5095.9 Hz (zeta 0.01), mean speed 22.22 m/s, with the given wear
    /// gain K_b per pass. For examples, tests and benchmarks.
    pub fn example(wear_gain: f64) -> ModalModel {
        ModalModel {
            name: None,
            mean_speed: 22.22,
            contact_stiffness: 1.254e9,
            wheel_load: None,
            wear_gain,
            wear_acceleration: 1.0,
            contact_filter: None,
            contact_semi_axis: None,
            fit_band_hz: None,
            fit_error: None,
            fit_sections: Vec::new(),
            modes: vec![
                Mode {
                    frequency_hz: 297.53,
                    damping_ratio: 0.0021,
                    modal_mass: 580763.7,
                    wheel_participation: 40.733,
                },
                Mode {
                    frequency_hz: 5095.9,
                    damping_ratio: 0.01,
                    modal_mass: 50.004,
                    wheel_participation: -0.003507,
                },
            ],
        }
    }

    /// Converts a frequency at mean speed (Hz) to a wavelength (m).
    pub fn wavelength_of(&self, frequency_hz: f64) -> f64 {
        self.mean_speed / frequency_hz
    }

    /// The smallest damping ratio zeta_min of the modes (the sharpest
    /// resonance); infinity for a model without modes.
    pub fn min_damping_ratio(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min)
    }

    /// The resonances of the model, (natural frequency Hz, damping ratio):
    /// each mode's (f_i, zeta_i) in the mode form; in the fitted form each
    /// `Second` section (b1 s + b0) / (s^2 + a1 s + a0) as a mode,
    /// f_n = sqrt(a0) / 2 pi and zeta = a1 / (2 sqrt(a0)), those with f_n
    /// inside `fit_band_hz` only (a `First` section has no resonance).
    ///
    /// # Example
    /// The example model's first mode is 297.53 Hz at zeta = 0.0021, and
    /// its own sections, as a fitted model, give the same resonance.
    /// ```
    /// use corrugation::ModalModel;
    /// let m = ModalModel::example(1e-5);
    /// assert_eq!(m.resonances()[0], (297.53, 0.0021));
    /// let f = ModalModel::example_section_form(1e-5);
    /// let (fr, z) = f.resonances()[0];
    /// assert!((fr / 297.53 - 1.0).abs() < 1e-12 && (z / 0.0021 - 1.0).abs() < 1e-12);
    /// ```
    pub fn resonances(&self) -> Vec<(f64, f64)> {
        if !self.is_fitted() {
            return self
                .modes
                .iter()
                .map(|m| (m.frequency_hz, m.damping_ratio))
                .collect();
        }
        let [lo, hi] = self.fit_band_hz.unwrap_or([0.0, f64::INFINITY]);
        self.fit_sections
            .iter()
            .filter_map(|s| match *s {
                Section::Second { a1, a0, .. } => {
                    let w = a0.sqrt();
                    Some((w / std::f64::consts::TAU, a1 / (2.0 * w)))
                }
                Section::First { .. } => None,
            })
            .filter(|&(f, _)| f >= lo && f <= hi)
            .collect()
    }

    /// The smallest damping ratio over several models (see
    /// [`ModalModel::min_damping_ratio`]).
    pub fn min_damping_ratio_of(models: &[ModalModel]) -> f64 {
        models
            .iter()
            .map(ModalModel::min_damping_ratio)
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Passivity of a fitted D (Im D(i w) <= 0 over the band): the Table 1
    /// model's own sections (exactly passive: each mode's
    /// Im K_ci / D_i(i w) = -2 zeta_i w_i w K_ci / |D_i|^2 < 0) load; the
    /// same with the contact resonance's b1 (0 for a mode) set to
    /// 10 b0 / w_1 (D(0) unchanged, so the D(0) = 1 check passes; near the
    /// resonance the b1 term's Im, up to b1 / (2 a1), exceeds the mode's
    /// b0 / (a1 w_1) five times) is refused, naming section[1] and a
    /// frequency below the 298 Hz resonance (where b1 w (a0 - w^2) > 0).
    #[test]
    fn an_active_fitted_model_is_refused_naming_the_section() {
        let model = crate::physical::table1_model();
        let mut fitted = model.clone();
        fitted.fit_sections = model.sections();
        fitted.modes.clear();
        fitted.fit_band_hz = Some([20.0, 3000.0]);
        fitted.validate().unwrap();
        match &mut fitted.fit_sections[0] {
            Section::Second { b1, b0, a0, .. } => {
                assert_eq!(*b1, 0.0);
                *b1 = 10.0 * *b0 / a0.sqrt();
            }
            s => panic!("{s:?}"),
        }
        let e = fitted.validate().unwrap_err().to_string();
        assert!(e.starts_with("section[1] = Im D = "), "{e}");
        let f: f64 = e
            .split(" at ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((20.0..298.0).contains(&f), "{e}");
        assert!(e.contains("passive"), "{e}");
    }

    pub(crate) const EXAMPLE: &str = r#"
name = "example"
mean_speed = 22.22
contact_stiffness = 1.254e9
wear_gain = 1.0e-5
[[mode]]
frequency_hz = 297.53
damping_ratio = 0.0021
modal_mass = 580763.7
wheel_participation = 40.733
[[mode]]
frequency_hz = 5095.9
damping_ratio = 0.01
modal_mass = 50.004
wheel_participation = -0.003507
"#;

    fn expect_field(text: &str, field: &str) {
        match ModalModel::from_toml_str(text) {
            Err(Error::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected an error on {field}, got {other:?}"),
        }
    }

    #[test]
    fn example_parses_and_round_trips() {
        let m = ModalModel::from_toml_str(EXAMPLE).unwrap();
        assert_eq!(m.modes.len(), 2);
        let back = ModalModel::from_toml_str(&m.to_toml_string()).unwrap();
        assert_eq!(m, back);
        // The example is close to a physical model: static fraction near 1.
        assert!((m.static_force_fraction() - 1.0).abs() < 1e-3);
    }

    #[test]
    fn each_rule_is_enforced() {
        expect_field(
            &EXAMPLE.replace("modal_mass = 50.004", "modal_mass = -50.0"),
            "mode[2].modal_mass",
        );
        expect_field(
            &EXAMPLE.replace("mean_speed = 22.22", "mean_speed = 0.0"),
            "mean_speed",
        );
        expect_field(
            &EXAMPLE.replace("mean_speed = 22.22", "mean_speed = nan"),
            "mean_speed",
        );
        expect_field(
            &EXAMPLE.replace("contact_stiffness = 1.254e9", "contact_stiffness = -1.0"),
            "contact_stiffness",
        );
        expect_field(
            &EXAMPLE.replace("wear_gain = 1.0e-5", "wear_gain = 1.5"),
            "wear_gain",
        );
        expect_field(
            &EXAMPLE.replace("wear_gain = 1.0e-5", "wear_gain = inf"),
            "wear_gain",
        );
        expect_field(
            &EXAMPLE.replace("damping_ratio = 0.0021", "damping_ratio = 0.0"),
            "mode[1].damping_ratio",
        );
        expect_field(
            &EXAMPLE.replace("frequency_hz = 5095.9", "frequency_hz = -3"),
            "mode[2].frequency_hz",
        );
        expect_field(
            &EXAMPLE.replace("wheel_participation = 40.733", "wheel_participation = nan"),
            "mode[1].wheel_participation",
        );
        // Overdamped modes are accepted.
        let over = EXAMPLE.replace("damping_ratio = 0.01", "damping_ratio = 1.5");
        assert!(ModalModel::from_toml_str(&over).is_ok());
        let no_modes: String =
            EXAMPLE.lines().take(5).collect::<Vec<_>>().join("\n") + "\nmode = []\n";
        expect_field(&no_modes, "mode");
    }

    /// Absurd values, each named by its key path.
    #[test]
    fn absurd_values_are_named_by_their_key_path() {
        for (from, to, field) in [
            ("mean_speed = 22.22", "mean_speed = 1e9", "mean_speed"),
            (
                "contact_stiffness = 1.254e9",
                "contact_stiffness = 1e300",
                "contact_stiffness",
            ),
            (
                "modal_mass = 50.004",
                "modal_mass = 1e-300",
                "mode[2].modal_mass",
            ),
            (
                "damping_ratio = 0.01",
                "damping_ratio = 1e3",
                "mode[2].damping_ratio",
            ),
            (
                "frequency_hz = 297.53",
                "frequency_hz = 3e9",
                "mode[1].frequency_hz",
            ),
            (
                "wheel_participation = 40.733",
                "wheel_participation = -1e200",
                "mode[1].wheel_participation",
            ),
            (
                "wear_gain = 1.0e-5",
                "wear_gain = 1.0e-5\nwear_acceleration = 1e12",
                "wear_acceleration",
            ),
            ("wear_gain = 1.0e-5", "wear_gain = nan", "wear_gain"),
        ] {
            assert!(EXAMPLE.contains(from), "{from}");
            expect_field(&EXAMPLE.replacen(from, to, 1), field);
        }
    }

    const FITTED: &str = r#"
mean_speed = 22.22
contact_stiffness = 1.254e9
wear_gain = 1.0e-5
fit_band_hz = [20.0, 3000.0]
fit_error = 5e-4
[[section]]
b1 = 10.0
b0 = 3.0e6
a1 = 40.0
a0 = 4.0e6
[[section]]
r = 250.0
p = 1000.0
"#;

    /// The section form: D(0) = 3e6 / 4e6 + 250 / 1000 = 1; every rule
    /// named by its key path (1-based), the mode form's keys refused beside
    /// it.
    #[test]
    fn the_section_form_and_its_rules() {
        let m = ModalModel::from_toml_str(FITTED).unwrap();
        assert!(m.is_fitted() && m.modes.is_empty());
        assert_eq!(m.fit_band_hz(), Some([20.0, 3000.0]));
        assert_eq!(m.sections().len(), 2);
        assert!((m.static_force_fraction() - 1.0).abs() < 1e-15);
        assert_eq!(ModalModel::from_toml_str(&m.to_toml_string()).unwrap(), m);
        for (from, to, field) in [
            ("a0 = 4.0e6", "a0 = -4.0e6", "section[1].a0"),
            ("a1 = 40.0", "a1 = 0.0", "section[1].a1"),
            ("p = 1000.0", "p = nan", "section[2].p"),
            ("r = 250.0", "r = 260.0", "section"),
            ("b1 = 10.0", "b1 = inf", "section[1].b1"),
            ("fit_band_hz = [20.0, 3000.0]", "", "fit_band_hz"),
            ("[20.0, 3000.0]", "[3000.0, 20.0]", "fit_band_hz"),
            ("fit_error = 5e-4", "fit_error = -1.0", "fit_error"),
            ("a1 = 40.0", "a1 = 1e6", "section[1].a1"),
            (
                "wear_gain = 1.0e-5",
                "wear_gain = 1.0e-5\ncontact_filter = \"hertz\"",
                "contact_semi_axis",
            ),
            (
                "wear_gain = 1.0e-5",
                "wear_gain = 1.0e-5\ncontact_semi_axis = 0.006",
                "contact_semi_axis",
            ),
        ] {
            assert!(FITTED.contains(from), "{from}");
            expect_field(&FITTED.replacen(from, to, 1), field);
        }
        let both = format!("{FITTED}{}", &EXAMPLE[EXAMPLE.find("[[mode]]").unwrap()..]);
        expect_field(&both, "section");
        let band_with_modes =
            EXAMPLE.replace("wear_gain = 1.0e-5", "wear_gain = 1.0e-5\nfit_error = 1e-3");
        expect_field(&band_with_modes, "fit_error");
        assert!(m.with_damping_scale(2.0).is_err());
        let hertz = FITTED.replace(
            "wear_gain = 1.0e-5",
            "wear_gain = 1.0e-5\ncontact_filter = \"hertz\"\ncontact_semi_axis = 0.006",
        );
        let h = ModalModel::from_toml_str(&hertz).unwrap();
        assert_eq!(h.filter(), ContactFilter::Hertz { semi_axis: 0.006 });
    }

    #[test]
    fn unknown_keys_empty_and_garbage_are_refused() {
        let typo = EXAMPLE.replace("damping_ratio = 0.01", "damping_ration = 0.01");
        let e = ModalModel::from_toml_str(&typo).unwrap_err().to_string();
        assert!(e.contains("damping_ration"), "{e}");
        assert!(matches!(
            ModalModel::from_toml_str("  \n"),
            Err(Error::Parse { .. })
        ));
        assert!(matches!(
            ModalModel::from_toml_str("this is [not toml"),
            Err(Error::Parse { .. })
        ));
        let missing = EXAMPLE.replace("mean_speed = 22.22", "");
        let e = ModalModel::from_toml_str(&missing).unwrap_err().to_string();
        assert!(e.contains("mean_speed"), "{e}");
    }
}
