//! Physical parameters (the paper's Table 1 and the assumptions it lacks) to
//! the modal model of eq (1)-(9).
//!
//! * [`hertz`]: the elliptic Hertz contact of wheel and rail head: semi-axes,
//!   peak pressure, approach, k_c = 3 P / (2 delta);
//! * [`lumped`]: the wheel on the contact spring on a lumped rail chain; its
//!   modes scaled to unit rail displacement give m_i, p_i (eq 1-3);
//! * [`wear`]: Carter creepage at fixed traction, T gamma wear, the load
//!   sensitivity and the wear gain K_b of eq (6);
//! * [`elliptic`]: complete elliptic integrals K, E by the AGM.
//!
//! [`PhysicalParameters`] is the TOML form; [`derive()`] turns it into a
//! [`Derivation`]: the [`ModalModel`] plus every intermediate quantity.
//! [`PhysicalParameters::table1`] is the preset `table1` (Table 1 plus stated
//! assumptions, see docs/model.md) and [`table1_model`] its modal model.
//!
//! Modal damping (Table 1 gives ratios, not dampers): the wheel-dominated
//! mode (largest share of its kinetic energy in the wheel, the "wheel on the
//! contact spring") takes the contact damping ratio; every other mode takes
//! the rail damping ratio (or, if given, its own entry of
//! `rail.mode_damping_ratios`, in ascending frequency).

pub mod elliptic;
pub mod hertz;
pub mod lumped;
pub mod track;
pub mod train;
pub mod wear;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_finite, require_positive};
use crate::modal::{
    MAX_DAMPING_RATIO, MAX_MEAN_SPEED, MAX_WEAR_ACCELERATION, ModalModel, Mode, require_in_range,
};
use crate::plausible::Plausibility;
use crate::toml_kind::TomlKind;
pub use hertz::HertzContact;
pub use lumped::{Layer, LumpedMode};
pub use wear::FrictionalWear;

/// One lumped rail layer as written in TOML (`[[rail.layer]]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailLayer {
    /// Mass of the layer, kg (the first layer: the rail's effective mass at
    /// the contact).
    pub mass: f64,
    /// Stiffness of the spring beneath it, to the next layer or (last layer)
    /// to the ground, N/m.
    pub stiffness: f64,
}

/// The rail under the contact: a chain of lumped masses and springs, and the
/// damping of its modes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailParameters {
    /// Modal damping ratio of every mode but the contact mode (Table 1's
    /// "primary rail damping ratio"), > 0.
    pub damping_ratio: f64,
    /// Optional: one damping ratio per rail mode (all modes but the contact
    /// mode, ascending in frequency), overriding `damping_ratio`. Its length
    /// must equal the number of layers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode_damping_ratios: Option<Vec<f64>>,
    /// The layers from the contact down, at least one.
    #[serde(rename = "layer")]
    pub layers: Vec<RailLayer>,
}

/// Table 1-style physical parameters of one wheel/rail site. SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalParameters {
    /// Optional label, copied into the modal model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Mean pass speed V, m/s.
    pub mean_speed: f64,
    /// Wheel (unsprung) mass m_w, kg.
    pub wheel_mass: f64,
    /// Wheel rolling radius R, m (curvature along the rail).
    pub wheel_radius: f64,
    /// Transverse crown radius of the rail head, m (curvature across it).
    pub rail_crown_radius: f64,
    /// Static wheel load P0, N.
    pub wheel_load: f64,
    /// Young's modulus E of wheel and rail steel, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu of wheel and rail steel, in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Coefficient of friction mu.
    pub friction_coefficient: f64,
    /// Rail density rho, kg/m^3.
    pub rail_density: f64,
    /// Damping ratio of the contact (wheel-dominated) mode.
    pub contact_damping_ratio: f64,
    /// Traction ratio q = T / (mu P0), in (0, 1).
    pub traction_ratio: f64,
    /// T gamma wear coefficient k_w for real passes, kg/(N m) = kg/J.
    pub wear_coefficient: f64,
    /// Accelerated-wear factor F >= 1 of the modal model produced: its wear
    /// gain is F times the real one and each of its passes stands for F real
    /// passes (`ModalModel::wear_acceleration`). 1 (the default) for real
    /// passes.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub wear_acceleration: f64,
    /// The rail under the contact.
    pub rail: RailParameters,
}

fn one() -> f64 {
    1.0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// Names of the built-in physical presets.
pub const PRESET_NAMES: &[&str] = &["table1"];

/// A built-in preset by name (see [`PRESET_NAMES`]).
pub fn preset(name: &str) -> Option<PhysicalParameters> {
    match name {
        "table1" => Some(PhysicalParameters::table1()),
        _ => None,
    }
}

impl PhysicalParameters {
    /// The preset `table1`: the paper's Table 1 plus the assumptions it lacks
    /// (each stated with its reason in docs/model.md):
    ///
    /// * Table 1: V = 22.22 m/s, m_w = 350 kg, R = 0.46 m, rail crown radius
    ///   0.3 m, P0 = 66 kN, E = 2.1e11 Pa, nu = 0.3, mu = 0.4,
    ///   rho = 7700 kg/m^3, contact damping 0.0021, rail damping 0.01.
    /// * Assumed: Table 1's wear coefficient 1e-6 kg/(N m) is accelerated by
    ///   F = 1000, so the real k_w = 1e-9 and this model is for real passes
    ///   (F = 1); traction ratio q = 0.1; rail effective mass 50 kg on a
    ///   support stiffness 5.0e10 N/m.
    pub fn table1() -> Self {
        PhysicalParameters {
            name: Some("table1".into()),
            mean_speed: 22.22,
            wheel_mass: 350.0,
            wheel_radius: 0.46,
            rail_crown_radius: 0.3,
            wheel_load: 66.0e3,
            youngs_modulus: 2.1e11,
            poisson_ratio: 0.3,
            friction_coefficient: 0.4,
            rail_density: 7700.0,
            contact_damping_ratio: 0.0021,
            traction_ratio: 0.1,
            wear_coefficient: 1.0e-9,
            wear_acceleration: 1.0,
            rail: RailParameters {
                damping_ratio: 0.01,
                mode_damping_ratios: None,
                layers: vec![RailLayer {
                    mass: 50.0,
                    stiffness: 5.0e10,
                }],
            },
        }
    }

    /// Checks every rule; the first violation is returned with its field path
    /// (`rail.layer[1].mass`, 1-based like the TOML file), value and reason.
    /// Every value finite; the bounds of [`PhysicalParameters::validate_ranges`]
    /// (docs/formats.md, "Configuration files").
    pub fn validate(&self) -> Result<()> {
        self.validate_with(&mut Plausibility::strict())
    }

    /// [`PhysicalParameters::validate`], then every quantity against its
    /// plausible range ([`crate::plausible::RANGES`]): refused by
    /// `plausibility` if strict, else kept with a warning collected there.
    pub fn validate_with(&self, plausibility: &mut Plausibility) -> Result<()> {
        self.validate_hard()?;
        self.check_plausible(plausibility)
    }

    /// The plausible ranges of every scalar and of the rail's damping.
    fn check_plausible(&self, p: &mut Plausibility) -> Result<()> {
        use crate::plausible as r;
        let rows = [
            (&r::MEAN_SPEED, "mean_speed", self.mean_speed),
            (&r::WHEEL_MASS, "wheel_mass", self.wheel_mass),
            (&r::WHEEL_RADIUS, "wheel_radius", self.wheel_radius),
            (
                &r::RAIL_CROWN_RADIUS,
                "rail_crown_radius",
                self.rail_crown_radius,
            ),
            (&r::WHEEL_LOAD, "wheel_load", self.wheel_load),
            (&r::YOUNGS_MODULUS, "youngs_modulus", self.youngs_modulus),
            (&r::POISSON_RATIO, "poisson_ratio", self.poisson_ratio),
            (
                &r::FRICTION_COEFFICIENT,
                "friction_coefficient",
                self.friction_coefficient,
            ),
            (&r::RAIL_DENSITY, "rail_density", self.rail_density),
            (
                &r::DAMPING_RATIO,
                "contact_damping_ratio",
                self.contact_damping_ratio,
            ),
            (
                &r::WEAR_COEFFICIENT,
                "wear_coefficient",
                self.wear_coefficient,
            ),
            (
                &r::DAMPING_RATIO,
                "rail.damping_ratio",
                self.rail.damping_ratio,
            ),
        ];
        for (range, field, value) in rows {
            p.check(range, field, value)?;
        }
        for (j, &z) in self.rail.mode_damping_ratios.iter().flatten().enumerate() {
            p.check(
                &r::DAMPING_RATIO,
                &format!("rail.mode_damping_ratios[{}]", j + 1),
                z,
            )?;
        }
        Ok(())
    }

    /// The hard rules, never relaxed.
    fn validate_hard(&self) -> Result<()> {
        self.validate_ranges()?;
        require_finite("poisson_ratio", self.poisson_ratio)?;
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(Error::invalid(
                "poisson_ratio",
                self.poisson_ratio,
                "must be in (-1, 0.5) for an elastic solid",
            ));
        }
        require_finite("traction_ratio", self.traction_ratio)?;
        if !(self.traction_ratio > 0.0 && self.traction_ratio < 1.0) {
            return Err(Error::invalid(
                "traction_ratio",
                self.traction_ratio,
                "must be in (0, 1): q = T / (mu P0); q = 0 does no frictional work and \
                 q >= 1 is full slip, where Carter's law does not hold",
            ));
        }
        require_positive("wear_coefficient", self.wear_coefficient)?;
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
        self.validate_rail()
    }

    /// The scalar quantities: each finite, > 0 and at most a bound far
    /// beyond any wheel and rail, so that a typo (a missing exponent sign,
    /// a unit slip) is refused by name instead of deriving nonsense.
    ///
    /// | key | at most |
    /// |---|---|
    /// | `mean_speed` | 300 m/s ([`MAX_MEAN_SPEED`]) |
    /// | `wheel_mass` | 1e5 kg |
    /// | `wheel_radius` | 10 m |
    /// | `rail_crown_radius` | 1e3 m (a flat head is a large radius) |
    /// | `wheel_load` | 1e7 N |
    /// | `youngs_modulus` | 1e13 Pa |
    /// | `friction_coefficient` | 10 |
    /// | `rail_density` | 1e5 kg/m^3 |
    /// | `contact_damping_ratio` | 100 ([`MAX_DAMPING_RATIO`]) |
    pub fn validate_ranges(&self) -> Result<()> {
        let checks: [(&str, f64, f64, &str); 9] = [
            (
                "mean_speed",
                self.mean_speed,
                MAX_MEAN_SPEED,
                "m/s, faster than any wheel on a rail",
            ),
            (
                "wheel_mass",
                self.wheel_mass,
                1e5,
                "kg; unsprung wheel masses are 300 to 3000 kg",
            ),
            (
                "wheel_radius",
                self.wheel_radius,
                10.0,
                "m; wheel radii are 0.3 to 0.6 m",
            ),
            (
                "rail_crown_radius",
                self.rail_crown_radius,
                1e3,
                "m; crown radii are 0.2 to 0.6 m",
            ),
            (
                "wheel_load",
                self.wheel_load,
                1e7,
                "N; the heaviest wheel loads are about 2e5 N",
            ),
            (
                "youngs_modulus",
                self.youngs_modulus,
                1e13,
                "Pa; steel is 2.1e11 Pa",
            ),
            (
                "friction_coefficient",
                self.friction_coefficient,
                10.0,
                "dry steel on steel is about 0.6",
            ),
            (
                "rail_density",
                self.rail_density,
                1e5,
                "kg/m^3; steel is 7800 kg/m^3",
            ),
            (
                "contact_damping_ratio",
                self.contact_damping_ratio,
                MAX_DAMPING_RATIO,
                "track modes have ratios below 1",
            ),
        ];
        for (field, value, max, why) in checks {
            require_in_range(field, value, max, why)?;
        }
        Ok(())
    }

    /// The rail: damping ratios, layers, the per-mode list.
    fn validate_rail(&self) -> Result<()> {
        let zeta_why = "track modes have ratios below 1";
        require_in_range(
            "rail.damping_ratio",
            self.rail.damping_ratio,
            MAX_DAMPING_RATIO,
            zeta_why,
        )?;
        if self.rail.layers.is_empty() {
            return Err(Error::invalid(
                "rail.layer",
                "[]",
                "at least one [[rail.layer]] (the rail at the contact) is required",
            ));
        }
        for (j, l) in self.rail.layers.iter().enumerate() {
            require_positive(&format!("rail.layer[{}].mass", j + 1), l.mass)?;
            require_positive(&format!("rail.layer[{}].stiffness", j + 1), l.stiffness)?;
        }
        if let Some(list) = &self.rail.mode_damping_ratios {
            if list.len() != self.rail.layers.len() {
                return Err(Error::invalid(
                    "rail.mode_damping_ratios",
                    format!("{list:?}"),
                    format!(
                        "must have one entry per rail mode: {} (the number of layers)",
                        self.rail.layers.len()
                    ),
                ));
            }
            for (j, &z) in list.iter().enumerate() {
                require_in_range(
                    &format!("rail.mode_damping_ratios[{}]", j + 1),
                    z,
                    MAX_DAMPING_RATIO,
                    zeta_why,
                )?;
            }
        }
        Ok(())
    }

    /// Parses and validates the TOML form.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        Self::from_toml_str_with(text, &mut Plausibility::strict())
    }

    /// [`PhysicalParameters::from_toml_str`] with the plausible ranges
    /// checked by `plausibility` ([`PhysicalParameters::validate_with`]).
    pub fn from_toml_str_with(text: &str, plausibility: &mut Plausibility) -> Result<Self> {
        if text.trim().is_empty() {
            return Err(Error::parse("physical parameters", "the file is empty"));
        }
        let p: PhysicalParameters = toml::from_str(text).map_err(|e| {
            crate::toml_kind::explain(
                text,
                &[TomlKind::LumpedPhysical, TomlKind::TrackPhysical],
                Error::parse("physical parameters TOML", e.to_string()),
            )
        })?;
        p.validate_with(plausibility)?;
        Ok(p)
    }

    /// The TOML form, loadable by [`PhysicalParameters::from_toml_str`].
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("physical parameters always serialise")
    }

    /// The contact modulus E* = E / (2 (1 - nu^2)), Pa.
    pub fn effective_modulus(&self) -> f64 {
        hertz::effective_modulus(self.youngs_modulus, self.poisson_ratio)
    }

    /// The Hertz contact at a load `load` (N), this site's geometry.
    pub fn contact_at(&self, load: f64) -> Result<HertzContact> {
        HertzContact::solve(
            load,
            self.wheel_radius,
            self.rail_crown_radius,
            self.effective_modulus(),
        )
    }

    /// Steady wear depth per real pass (m) at a load `load` (N) and a fixed
    /// traction force `traction_force` (N): Hertz at that load, q = T/(mu P),
    /// Carter creepage, T gamma wear. Its log-derivative in the load at
    /// P0 is [`FrictionalWear::load_sensitivity`].
    pub fn steady_wear_at(&self, load: f64, traction_force: f64) -> Result<f64> {
        let c = self.contact_at(load)?;
        let q = traction_force / (self.friction_coefficient * load);
        if !(q > 0.0 && q < 1.0) {
            return Err(Error::invalid(
                "traction_ratio",
                q,
                "must be in (0, 1) at this load",
            ));
        }
        let xi = wear::carter_creepage(
            self.friction_coefficient,
            c.semi_axis_rolling,
            self.wheel_radius,
            q,
        );
        Ok(wear::steady_wear_depth(
            self.wear_coefficient,
            traction_force,
            xi,
            self.rail_density,
            c.semi_axis_lateral,
        ))
    }

    fn layers(&self) -> Vec<Layer> {
        self.rail
            .layers
            .iter()
            .map(|l| Layer {
                mass: l.mass,
                stiffness: l.stiffness,
            })
            .collect()
    }
}

/// Largest admissible |sum_i K_ci / w_i^2 - 1| of a derived model (the
/// identity holds exactly in exact arithmetic; see [`derive()`]).
pub const STATIC_IDENTITY_TOLERANCE: f64 = 1e-10;

/// The modal model and every intermediate quantity of its derivation.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The modal model (eq 1-9) for passes of `model.wear_acceleration` real
    /// passes each.
    pub model: ModalModel,
    /// The nominal Hertz contact at P0.
    pub contact: HertzContact,
    /// Creepage, T gamma wear and the wear gain per *real* pass.
    pub wear: FrictionalWear,
    /// The undamped lumped modes, ascending (the same order as
    /// `model.modes`), with their shapes.
    pub modes: Vec<LumpedMode>,
    /// Index (0-based) of the contact mode, the wheel on the contact spring.
    pub contact_mode: usize,
}

/// Derives the modal model from physical parameters: Hertz contact, lumped
/// modes, wear gain. Errors name the field; a derived model that breaks a
/// modal-model rule (e.g. |F K_b| >= 1) is refused with that rule, and one
/// whose modes miss the static identity sum_i K_ci / w_i^2 = 1 by more than
/// [`STATIC_IDENTITY_TOLERANCE`] is refused as inaccurate.
///
/// # Example
///
/// The preset Table 1 (docs/model.md, "The preset `table1`"): Hertz
/// semi-axis along the rail 6.2354 mm, contact stiffness 1.25432e9 N/m,
/// wear gain 1.9850e-7 per real pass, contact mode at 297.572 Hz.
///
/// ```
/// use corrugation::physical::{PhysicalParameters, derive};
///
/// let d = derive(&PhysicalParameters::table1())?;
/// assert!((d.contact.semi_axis_rolling * 1e3 - 6.2354).abs() < 5e-5);
/// assert!((d.model.contact_stiffness() / 1.25432e9 - 1.0).abs() < 5e-6);
/// assert!((d.wear.wear_gain / 1.9850e-7 - 1.0).abs() < 5e-5);
/// let mode = &d.model.modes()[d.contact_mode];
/// assert!((mode.frequency_hz - 297.572).abs() < 5e-4);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn derive(params: &PhysicalParameters) -> Result<Derivation> {
    derive_with(params, &mut Plausibility::strict())
}

/// [`derive()`] with the plausible ranges checked by `plausibility`
/// ([`PhysicalParameters::validate_with`]).
pub fn derive_with(
    params: &PhysicalParameters,
    plausibility: &mut Plausibility,
) -> Result<Derivation> {
    params.validate_with(plausibility)?;
    let contact = params.contact_at(params.wheel_load)?;
    let k_c = contact.contact_stiffness;
    let modes = lumped::chain_modes(params.wheel_mass, k_c, &params.layers())?;
    let contact_mode = contact_mode_index(&modes);
    let wear = FrictionalWear::compute(
        params.wheel_load,
        params.friction_coefficient,
        params.traction_ratio,
        params.wheel_radius,
        contact.semi_axis_rolling,
        contact.semi_axis_lateral,
        k_c,
        params.wear_coefficient,
        params.rail_density,
    )?;
    let model = ModalModel {
        name: params.name.clone(),
        mean_speed: params.mean_speed,
        contact_stiffness: k_c,
        wheel_load: Some(params.wheel_load),
        wear_gain: wear.wear_gain * params.wear_acceleration,
        wear_acceleration: params.wear_acceleration,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
        modes: model_modes(params, &modes, contact_mode),
    };
    check_derived(&model)?;
    Ok(Derivation {
        model,
        contact,
        wear,
        modes,
        contact_mode,
    })
}

/// The index of the contact mode: the mode with the largest share of its
/// kinetic energy in the wheel (the wheel on the contact spring).
fn contact_mode_index(modes: &[LumpedMode]) -> usize {
    modes
        .iter()
        .enumerate()
        .max_by(|a, b| {
            a.1.wheel_energy_fraction
                .total_cmp(&b.1.wheel_energy_fraction)
        })
        .map(|(i, _)| i)
        .expect("at least two modes")
}

/// The modes of eq (1) from the lumped ones: f_i = w_i / 2 pi (Hz), the
/// modal mass and wheel participation as derived, and the damping ratio
/// `contact_damping_ratio` for the contact mode, the rail's (one for all,
/// or `mode_damping_ratios` in order) for the others.
fn model_modes(
    params: &PhysicalParameters,
    modes: &[LumpedMode],
    contact_mode: usize,
) -> Vec<Mode> {
    let mut rail_index = 0;
    modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let damping_ratio = if i == contact_mode {
                params.contact_damping_ratio
            } else {
                let z = match &params.rail.mode_damping_ratios {
                    Some(list) => list[rail_index],
                    None => params.rail.damping_ratio,
                };
                rail_index += 1;
                z
            };
            Mode {
                frequency_hz: m.angular_frequency / std::f64::consts::TAU,
                damping_ratio,
                modal_mass: m.modal_mass,
                wheel_participation: m.wheel_participation,
            }
        })
        .collect()
}

/// The derived model's checks: the modal-model rules (a broken one named
/// `derived <field>`, with the inputs to check), and the static identity
/// sum_i K_ci / w_i^2 = 1 to [`STATIC_IDENTITY_TOLERANCE`].
fn check_derived(model: &ModalModel) -> Result<()> {
    model.validate().map_err(|e| match e {
        Error::InvalidParameter {
            field,
            value,
            reason,
        } => Error::invalid(
            format!("derived {field}"),
            value,
            format!("{reason} (check wear_coefficient, wear_acceleration, traction_ratio)"),
        ),
        other => other,
    })?;
    // A-posteriori accuracy check: the identity sum K_ci / w_i^2 = 1 is exact
    // algebra (docs/model.md), so its residual measures the eigen-solution's
    // error where it matters (the static and low-frequency response). Well
    // conditioned chains give 1e-15; refuse rather than return a model whose
    // modes are visibly wrong.
    let residual = model.static_force_fraction() - 1.0;
    if residual.is_nan() || residual.abs() > STATIC_IDENTITY_TOLERANCE {
        return Err(Error::Accuracy {
            reason: format!(
                "the lumped modes violate sum_i K_ci / w_i^2 = 1 by {residual:e} (tolerance \
                 {STATIC_IDENTITY_TOLERANCE:e}): the masses and stiffnesses of wheel, contact and \
                 rail layers are too disparate for double precision"
            ),
        });
    }
    Ok(())
}

/// The modal model of the preset `table1` (real passes, F = 1).
pub fn table1_model() -> ModalModel {
    derive(&PhysicalParameters::table1())
        .expect("the table1 preset derives (checked by a test)")
        .model
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../examples/table1-physical.toml");

    /// The shipped physical file is the preset, field for field.
    #[test]
    fn example_file_is_the_preset() {
        let p = PhysicalParameters::from_toml_str(EXAMPLE).unwrap();
        assert_eq!(p, PhysicalParameters::table1());
        let back = PhysicalParameters::from_toml_str(&p.to_toml_string()).unwrap();
        assert_eq!(back, p);
    }

    /// The issue's example modal model (issue 2 §2) is this rail chain with
    /// k_c rounded to 1.254e9: with that k_c the chain reproduces every quoted
    /// digit (checked to half a unit of the last one).
    #[test]
    fn issue_example_is_the_chain_with_rounded_stiffness() {
        let layer = [Layer {
            mass: 50.0,
            stiffness: 5.0e10,
        }];
        let m = lumped::chain_modes(350.0, 1.254e9, &layer).unwrap();
        let f = |i: usize| m[i].angular_frequency / std::f64::consts::TAU;
        assert!((f(0) - 297.53).abs() < 0.005, "{}", f(0));
        assert!(
            (m[0].modal_mass - 580763.7).abs() < 0.05,
            "{}",
            m[0].modal_mass
        );
        assert!((m[0].wheel_participation - 40.733).abs() < 0.0005);
        assert!((f(1) - 5095.9).abs() < 0.05, "{}", f(1));
        assert!((m[1].modal_mass - 50.004).abs() < 0.0005);
        assert!((m[1].wheel_participation + 0.003507).abs() < 0.0000005);
    }

    /// The preset itself, with the exact Hertz k_c = 1.25432e9 (2.6e-4 above
    /// the issue's rounded value): the dominant mode near 300 Hz with the
    /// contact damping 0.0021, the rail mode with 0.01. The issue's numbers
    /// move by O(2.6e-4) relative (f by 1.3e-4): tolerances 1e-3 relative.
    #[test]
    fn table1_preset_resembles_the_issue_example() {
        let d = derive(&PhysicalParameters::table1()).unwrap();
        let m = &d.model;
        assert_eq!(m.modes.len(), 2);
        assert_eq!(d.contact_mode, 0);
        let (c, r) = (m.modes[0], m.modes[1]);
        let close = |x: f64, want: f64| (x - want).abs() < 1e-3 * want.abs();
        assert!(close(c.frequency_hz, 297.53), "{}", c.frequency_hz);
        assert_eq!(c.damping_ratio, 0.0021);
        assert!(close(c.modal_mass, 580763.7), "{}", c.modal_mass);
        assert!(
            close(c.wheel_participation, 40.733),
            "{}",
            c.wheel_participation
        );
        assert!(d.modes[0].wheel_energy_fraction > 0.999);
        assert!(close(r.frequency_hz, 5095.9), "{}", r.frequency_hz);
        assert_eq!(r.damping_ratio, 0.01);
        assert!(close(r.modal_mass, 50.004), "{}", r.modal_mass);
        assert!(
            close(r.wheel_participation, -0.003507),
            "{}",
            r.wheel_participation
        );
        assert!((m.contact_stiffness - 1.254e9).abs() < 0.0005e9);
        // The contact mode sits just below the rigid-rail value
        // sqrt(k_c / m_w) / 2 pi = 301.3 Hz (the rail's support softens it).
        let rigid = (m.contact_stiffness / 350.0).sqrt() / std::f64::consts::TAU;
        assert!(c.frequency_hz < rigid && c.frequency_hz > 0.98 * rigid);
        // wear gain about 2e-7 per real pass (docs/model.md, "The preset
        // `table1`": G_r ~ 1e-5).
        assert!(
            m.wear_gain > 1.9e-7 && m.wear_gain < 2.1e-7,
            "{}",
            m.wear_gain
        );
        assert_eq!(m.wear_acceleration, 1.0);
        // The identity A(0) = 1.
        assert!((m.static_force_fraction() - 1.0).abs() < 1e-12);
    }

    /// c = d ln dz0 / d ln P at fixed T, analytic (wear.rs) against a central
    /// difference of the full chain dz0(P) = Hertz(P) -> Carter -> T gamma.
    /// Step 1e-4 relative in P: truncation ~1e-8 relative, rounding (Hertz
    /// bisection to the last bit) ~1e-16 / 1e-4 = 1e-12; tolerance 1e-6.
    #[test]
    fn load_sensitivity_matches_the_full_chain() {
        for q in [0.05, 0.1, 0.5, 0.8] {
            let mut p = PhysicalParameters::table1();
            p.traction_ratio = q;
            let d = derive(&p).unwrap();
            let t = d.wear.traction_force;
            let p0 = p.wheel_load;
            let h = 1e-4;
            let up = p.steady_wear_at(p0 * (1.0 + h), t).unwrap();
            let dn = p.steady_wear_at(p0 * (1.0 - h), t).unwrap();
            let fd = (up.ln() - dn.ln()) / ((1.0 + h).ln() - (1.0 - h).ln());
            assert!(
                (fd - d.wear.load_sensitivity).abs() < 1e-6,
                "q {q}: fd {fd} vs {}",
                d.wear.load_sensitivity
            );
            let at = p.steady_wear_at(p0, t).unwrap();
            assert!((at - d.wear.steady_wear_per_pass).abs() < 1e-14 * at);
            assert!(d.wear.load_sensitivity < 0.0 && d.model.wear_gain > 0.0);
        }
    }

    /// The accelerated form multiplies K_b by F and records F; Table 1's own
    /// coefficient (1e-6) with F = 1 gives the same K_b as 1e-9 with F = 1000.
    #[test]
    fn acceleration_scales_the_wear_gain() {
        let real = table1_model();
        let mut p = PhysicalParameters::table1();
        p.wear_acceleration = 1000.0;
        let acc = derive(&p).unwrap().model;
        assert_eq!(acc.wear_acceleration, 1000.0);
        assert!((acc.wear_gain - 1000.0 * real.wear_gain).abs() < 1e-15 * acc.wear_gain);
        let mut q = PhysicalParameters::table1();
        q.wear_coefficient = 1e-6;
        let as_real = derive(&q).unwrap().model;
        assert!((as_real.wear_gain - acc.wear_gain).abs() < 1e-13 * acc.wear_gain);
    }

    /// Per-mode rail damping ratios go to the rail modes in ascending order;
    /// the contact mode keeps the contact ratio.
    #[test]
    fn rail_mode_damping_list() {
        let mut p = PhysicalParameters::table1();
        p.rail.layers.push(RailLayer {
            mass: 150.0,
            stiffness: 1.0e8,
        });
        p.rail.mode_damping_ratios = Some(vec![0.2, 0.03]);
        let d = derive(&p).unwrap();
        let zetas: Vec<f64> = d.model.modes.iter().map(|m| m.damping_ratio).collect();
        let cm = d.contact_mode;
        assert_eq!(zetas[cm], 0.0021);
        let rail: Vec<f64> = (0..3).filter(|&i| i != cm).map(|i| zetas[i]).collect();
        assert_eq!(rail, vec![0.2, 0.03]);
        assert!((d.model.static_force_fraction() - 1.0).abs() < 1e-12);
    }

    fn expect_field(p: &PhysicalParameters, field: &str) {
        match p.validate() {
            Err(Error::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected an error on {field}, got {other:?}"),
        }
    }

    /// One check per validation rule.
    #[test]
    fn each_rule_is_enforced() {
        let base = PhysicalParameters::table1();
        type Edit = fn(&mut PhysicalParameters);
        let cases: &[(Edit, &str)] = &[
            (|p| p.mean_speed = 0.0, "mean_speed"),
            (|p| p.wheel_mass = -1.0, "wheel_mass"),
            (|p| p.wheel_radius = f64::NAN, "wheel_radius"),
            (|p| p.rail_crown_radius = 0.0, "rail_crown_radius"),
            (|p| p.wheel_load = f64::INFINITY, "wheel_load"),
            (|p| p.youngs_modulus = -2.0, "youngs_modulus"),
            (|p| p.poisson_ratio = 0.5, "poisson_ratio"),
            (|p| p.poisson_ratio = -1.0, "poisson_ratio"),
            (|p| p.poisson_ratio = f64::NAN, "poisson_ratio"),
            (|p| p.friction_coefficient = 0.0, "friction_coefficient"),
            (|p| p.rail_density = -7700.0, "rail_density"),
            (|p| p.contact_damping_ratio = 0.0, "contact_damping_ratio"),
            (|p| p.traction_ratio = 0.0, "traction_ratio"),
            (|p| p.traction_ratio = 1.0, "traction_ratio"),
            (|p| p.wear_coefficient = 0.0, "wear_coefficient"),
            (|p| p.wear_acceleration = 0.5, "wear_acceleration"),
            (|p| p.rail.damping_ratio = -0.01, "rail.damping_ratio"),
            (|p| p.rail.layers.clear(), "rail.layer"),
            (|p| p.rail.layers[0].mass = -50.0, "rail.layer[1].mass"),
            (
                |p| p.rail.layers[0].stiffness = 0.0,
                "rail.layer[1].stiffness",
            ),
            (
                |p| p.rail.mode_damping_ratios = Some(vec![0.01, 0.02]),
                "rail.mode_damping_ratios",
            ),
            (
                |p| p.rail.mode_damping_ratios = Some(vec![0.0]),
                "rail.mode_damping_ratios[1]",
            ),
            (|p| p.mean_speed = 1e9, "mean_speed"),
            (|p| p.wheel_mass = 1e300, "wheel_mass"),
            (|p| p.wheel_radius = 460.0, "wheel_radius"),
            (|p| p.rail_crown_radius = 1e9, "rail_crown_radius"),
            (|p| p.wheel_load = 66e9, "wheel_load"),
            (|p| p.youngs_modulus = 2.1e21, "youngs_modulus"),
            (|p| p.friction_coefficient = 40.0, "friction_coefficient"),
            (|p| p.rail_density = 7.7e9, "rail_density"),
            (|p| p.contact_damping_ratio = 1e3, "contact_damping_ratio"),
            (|p| p.rail.damping_ratio = f64::NAN, "rail.damping_ratio"),
            (|p| p.wear_acceleration = 1e12, "wear_acceleration"),
            (
                |p| p.rail.mode_damping_ratios = Some(vec![1e6]),
                "rail.mode_damping_ratios[1]",
            ),
        ];
        for (edit, field) in cases {
            let mut p = base.clone();
            edit(&mut p);
            expect_field(&p, field);
            assert!(derive(&p).is_err());
        }
    }

    /// A wear gain too large for the modal model is refused, naming it.
    #[test]
    fn derived_wear_gain_is_checked() {
        let mut p = PhysicalParameters::table1();
        p.wear_coefficient = 1e-2;
        assert!(
            derive(&p)
                .unwrap_err()
                .to_string()
                .contains("wear_coefficient")
        );
        match derive_with(&p, &mut Plausibility::allowing()) {
            Err(Error::InvalidParameter { field, .. }) => assert_eq!(field, "derived wear_gain"),
            other => panic!("{other:?}"),
        }
    }

    /// A chain too disparate for double precision (a 1e-6 kg layer on 1e20
    /// N/m above a 1e6 kg layer on 1e3 N/m: eigenvalues from ~1e-3 to 1e26
    /// s^-2) is refused as inaccurate, not returned.
    #[test]
    fn ill_conditioned_chain_is_refused() {
        let mut p = PhysicalParameters::table1();
        p.rail.layers = vec![
            RailLayer {
                mass: 1e-6,
                stiffness: 1e20,
            },
            RailLayer {
                mass: 1e6,
                stiffness: 1e3,
            },
        ];
        assert!(
            matches!(derive(&p), Err(Error::Accuracy { .. })),
            "{:?}",
            derive(&p)
        );
    }

    #[test]
    fn unknown_keys_empty_and_garbage_are_refused() {
        let typo = EXAMPLE.replace("wheel_mass", "wheel_mas");
        let e = PhysicalParameters::from_toml_str(&typo)
            .unwrap_err()
            .to_string();
        assert!(e.contains("wheel_mas"), "{e}");
        let typo = EXAMPLE.replace("stiffness", "stifness");
        let e = PhysicalParameters::from_toml_str(&typo)
            .unwrap_err()
            .to_string();
        assert!(e.contains("stifness"), "{e}");
        assert!(matches!(
            PhysicalParameters::from_toml_str(" \n"),
            Err(Error::Parse { .. })
        ));
        assert!(matches!(
            PhysicalParameters::from_toml_str("[rail"),
            Err(Error::Parse { .. })
        ));
        let wrong_type = EXAMPLE.replace("wheel_mass = 350.0", "wheel_mass = \"heavy\"");
        assert!(PhysicalParameters::from_toml_str(&wrong_type).is_err());
    }

    #[test]
    fn presets_by_name() {
        for name in PRESET_NAMES {
            assert!(derive(&preset(name).unwrap()).is_ok());
        }
        assert!(preset("nope").is_none());
    }
}
