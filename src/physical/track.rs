//! A physical-parameter file with a `[track]` table (instead of `[rail]`
//! layers): the same contact and wear chain (Hertz k_c and semi-axes, the
//! wear gain K_b), and the rail's receptance from a track model, for the
//! pass transfer on receptances (docs/model.md, "Growth on a real track").
//!
//! Keys beside the track: those of a Table 1-style file
//! ([`super::PhysicalParameters`]) but `rail`; `contact_damping_ratio` is
//! optional and unused (the contact spring is undamped; the damping comes
//! from the track's loss factors), and reported in
//! [`TrackDerivation::unused_keys`]; `contact_filter = "none" | "hertz"`
//! (default "hertz"); `wheel_receptance` (optional: a measured wheel
//! receptance CSV, relative to the file, in the format of a measured rail
//! receptance; default a rigid wheel of `wheel_mass`). In `[track]`,
//! `contact_position` also takes "average" (the bay-averaged receptance).

use serde::Deserialize;

use super::{FrictionalWear, HertzContact, PhysicalParameters};
use crate::error::{Error, Result};
use crate::formats::parse_receptance;
use crate::pass::filter::ContactFilter;
use crate::pass::receptance::{BayPosition, RailReceptance, ReceptanceTransfer, WheelReceptance};
use crate::plausible::Plausibility;
use crate::toml_kind::TomlKind;
use crate::track::measured::MeasuredReceptance;
use crate::track::spec::{RailDynamics, TrackFile, TrackSpec};

/// The file as written (unknown keys refused).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackPhysicalFile {
    name: Option<String>,
    mean_speed: f64,
    wheel_mass: f64,
    wheel_radius: f64,
    rail_crown_radius: f64,
    wheel_load: f64,
    youngs_modulus: f64,
    poisson_ratio: f64,
    friction_coefficient: f64,
    rail_density: f64,
    contact_damping_ratio: Option<f64>,
    traction_ratio: f64,
    wear_coefficient: f64,
    wear_acceleration: Option<f64>,
    contact_filter: Option<String>,
    wheel_receptance: Option<String>,
    track: toml::Table,
}

/// The files a physical file with a track names, relative to its folder:
/// the track's measured receptance and the wheel's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NamedFiles {
    /// `[track] measured`.
    pub track_measured: Option<String>,
    /// `wheel_receptance`.
    pub wheel_receptance: Option<String>,
}

/// The receptance model of a physical file with a track, and what went in.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackDerivation {
    /// Optional label.
    pub name: Option<String>,
    /// The pass transfer on receptances (not yet tabulated).
    pub transfer: ReceptanceTransfer,
    /// The nominal Hertz contact at P0.
    pub contact: HertzContact,
    /// The wear chain per real pass.
    pub wear: FrictionalWear,
    /// Real passes per model pass, F (K_b of `transfer` is F times the real one).
    pub wear_acceleration: f64,
    /// The track as read.
    pub track: TrackSpec,
    /// "sleeper", "midspan", metres past a sleeper, "average", or
    /// "measured" (a measured receptance has its own point).
    pub contact_position: String,
    /// "rigid" or "measured".
    pub wheel: &'static str,
    /// Keys given but not used (`contact_damping_ratio`).
    pub unused_keys: Vec<String>,
    /// The file's wheel, contact and wear keys (SI; its `rail` a
    /// placeholder: the track replaces it), from which each wheel of a
    /// train derives its own contact ([`super::train`]).
    pub parameters: PhysicalParameters,
}

impl TrackDerivation {
    /// The fitted modal model of this pass (the `[[section]]` form of the
    /// model file, docs/model.md "The fitted model"): the track's mean
    /// speed, k_c, P0, K_b, F and contact filter with the sections, band
    /// and error of `fit`, a rational fit of D(s) = k_c G / (1 + k_c G)
    /// ([`crate::fit::fit_pass_dynamics`]); validated.
    ///
    /// # Example
    /// ```
    /// use corrugation::fit::{FitOptions, fit_pass_dynamics};
    /// use corrugation::physical::track::derive_track;
    /// let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml"));
    /// let d = derive_track(text, None, None).unwrap();
    /// let options = FitOptions { tolerance: 2.5e-3, ..FitOptions::default() };
    /// let fit = fit_pass_dynamics(&d.transfer, [20.0, 3000.0], 400, &options).unwrap();
    /// let model = d.fitted_model(fit).unwrap();
    /// assert!(model.is_fitted() && model.fit_error().unwrap() <= 2.5e-3);
    /// // D(0) = 1: the static force of the pass is the wheel load's.
    /// assert!((model.static_force_fraction() - 1.0).abs() < 1e-9);
    /// ```
    pub fn fitted_model(&self, fit: crate::fit::RationalFit) -> Result<crate::modal::ModalModel> {
        use crate::modal::FilterKind;
        let (kind, semi_axis) = match self.transfer.filter() {
            ContactFilter::None => (FilterKind::None, None),
            ContactFilter::Hertz { semi_axis } => (FilterKind::Hertz, Some(semi_axis)),
        };
        let model = crate::modal::ModalModel {
            name: self.name.clone(),
            mean_speed: self.transfer.mean_speed(),
            contact_stiffness: self.transfer.contact_stiffness(),
            wheel_load: Some(self.contact.load),
            wear_gain: self.transfer.wear_gain(),
            wear_acceleration: self.wear_acceleration,
            contact_filter: Some(kind),
            contact_semi_axis: semi_axis,
            fit_band_hz: Some(fit.band_hz),
            fit_error: Some(fit.error),
            modes: Vec::new(),
            fit_sections: fit.sections,
        };
        model.validate()?;
        Ok(model)
    }
}

/// Whether a parsed physical file has a `[track]` table.
pub fn has_track(text: &str) -> bool {
    text.parse::<toml::Table>()
        .map(|t| t.contains_key("track"))
        .unwrap_or(false)
}

/// The parsed file and the files it names (to be read by the caller and
/// passed to [`derive_track`]).
pub fn named_files(text: &str) -> Result<NamedFiles> {
    let file = parse(text)?;
    let track = TrackFile::from_table(without_average(file.track.clone()).0)?;
    Ok(NamedFiles {
        track_measured: track.measured_path().map(str::to_string),
        wheel_receptance: file.wheel_receptance,
    })
}

fn parse(text: &str) -> Result<TrackPhysicalFile> {
    if text.trim().is_empty() {
        return Err(Error::parse("physical parameters", "the file is empty"));
    }
    toml::from_str(text).map_err(|e| {
        crate::toml_kind::explain(
            text,
            &[TomlKind::TrackPhysical, TomlKind::LumpedPhysical],
            Error::parse("physical parameters TOML", e.to_string()),
        )
    })
}

/// `contact_position = "average"` taken out of the track table (the track
/// file itself knows fixed positions only).
fn without_average(mut table: toml::Table) -> (toml::Table, bool) {
    let avg =
        matches!(table.get("contact_position"), Some(toml::Value::String(s)) if s == "average");
    if avg {
        table.remove("contact_position");
    }
    (table, avg)
}

/// Builds the receptance model of a physical file with a `[track]` table.
/// `files` holds the texts of the CSVs [`named_files`] names (in that
/// order: the track's measured receptance, the wheel's). Errors name the
/// key, the value and the reason.
///
/// # Example
/// The example file (60E1 on discrete supports, Table 1's wheel and
/// contact): k_c = 1.25432e9 N/m and the Hertz semi-axis 6.2354 mm as for
/// `table1`, the filter on by default, the position midspan.
/// ```
/// use corrugation::physical::track::derive_track;
/// let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml"));
/// let d = derive_track(text, None, None)?;
/// assert!((d.transfer.contact_stiffness() / 1.25432e9 - 1.0).abs() < 5e-6);
/// assert!((d.contact.semi_axis_rolling * 1e3 - 6.2354).abs() < 5e-5);
/// assert_eq!(d.transfer.filter().name(), "hertz");
/// assert_eq!(d.contact_position, "midspan");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn derive_track(
    text: &str,
    track_csv: Option<&str>,
    wheel_csv: Option<&str>,
) -> Result<TrackDerivation> {
    derive_track_with(text, track_csv, wheel_csv, &mut Plausibility::strict())
}

/// [`derive_track`] with the plausible ranges of the wheel, contact, track
/// and measured receptances checked by `plausibility` (the same rows as
/// the lumped path, [`PhysicalParameters::validate_with`]).
pub fn derive_track_with(
    text: &str,
    track_csv: Option<&str>,
    wheel_csv: Option<&str>,
    plausibility: &mut Plausibility,
) -> Result<TrackDerivation> {
    let file = parse(text)?;
    let mut unused_keys = Vec::new();
    if file.contact_damping_ratio.is_some() {
        unused_keys.push("contact_damping_ratio".to_string());
    }
    let params = scalar_parameters(&file);
    params.validate_with(plausibility)?;
    let filter_on = contact_filter_on(file.contact_filter.as_deref())?;
    let (table, average) = without_average(file.track);
    let track = TrackFile::from_table(table)?
        .into_spec_with(track_csv, plausibility)
        .map_err(|e| prefixed(e, "track."))?;
    let (rail, contact_position) = rail_receptance(&track, average)?;
    let (wheel, wheel_name) = wheel_receptance(
        file.wheel_receptance.as_deref(),
        wheel_csv,
        params.wheel_mass,
        plausibility,
    )?;
    let (contact, wear) = contact_and_wear(&params, params.wheel_load)?;
    let filter = if filter_on {
        ContactFilter::Hertz {
            semi_axis: contact.semi_axis_rolling,
        }
    } else {
        ContactFilter::None
    };
    let transfer = ReceptanceTransfer::new(
        wear.wear_gain * params.wear_acceleration,
        contact.contact_stiffness,
        params.mean_speed,
        filter,
        wheel,
        rail,
    )
    .map_err(|e| prefixed(e, "derived "))?;
    Ok(TrackDerivation {
        name: file.name,
        transfer,
        contact,
        wear,
        wear_acceleration: params.wear_acceleration,
        track,
        contact_position,
        wheel: wheel_name,
        unused_keys,
        parameters: params,
    })
}

/// The Hertz contact and the wear chain per real pass of a wheel of
/// `params` at the static load `load` (N): eq (4)-(6).
pub(crate) fn contact_and_wear(
    params: &PhysicalParameters,
    load: f64,
) -> Result<(HertzContact, FrictionalWear)> {
    let contact = params.contact_at(load)?;
    let wear = FrictionalWear::compute(
        load,
        params.friction_coefficient,
        params.traction_ratio,
        params.wheel_radius,
        contact.semi_axis_rolling,
        contact.semi_axis_lateral,
        contact.contact_stiffness,
        params.wear_coefficient,
        params.rail_density,
    )?;
    Ok((contact, wear))
}

/// The scalar parameters of a Table 1-style file (SI: m/s, kg, m, N, Pa,
/// kg/m^3), to be checked by the same rules, with a placeholder rail (the
/// rail's rules do not apply: the track replaces it); an absent
/// `contact_damping_ratio` reads 0.01, an absent `wear_acceleration` 1.
fn scalar_parameters(file: &TrackPhysicalFile) -> PhysicalParameters {
    PhysicalParameters {
        name: file.name.clone(),
        mean_speed: file.mean_speed,
        wheel_mass: file.wheel_mass,
        wheel_radius: file.wheel_radius,
        rail_crown_radius: file.rail_crown_radius,
        wheel_load: file.wheel_load,
        youngs_modulus: file.youngs_modulus,
        poisson_ratio: file.poisson_ratio,
        friction_coefficient: file.friction_coefficient,
        rail_density: file.rail_density,
        contact_damping_ratio: file.contact_damping_ratio.unwrap_or(0.01),
        traction_ratio: file.traction_ratio,
        wear_coefficient: file.wear_coefficient,
        wear_acceleration: file.wear_acceleration.unwrap_or(1.0),
        rail: PhysicalParameters::table1().rail,
    }
}

/// `contact_filter`: whether the Hertz contact filter is on ("hertz", the
/// default) or off ("none"); any other name is refused.
fn contact_filter_on(name: Option<&str>) -> Result<bool> {
    match name {
        None | Some("hertz") => Ok(true),
        Some("none") => Ok(false),
        Some(other) => Err(Error::invalid(
            "contact_filter",
            format!("{other:?}"),
            "must be \"none\" or \"hertz\"",
        )),
    }
}

/// The rail's receptance of the track and the name of the contact position:
/// a modelled track at its fixed position (metres past a sleeper) or
/// bay-averaged (`average`); a measured receptance at its own point (where
/// `average` is refused).
fn rail_receptance(track: &TrackSpec, average: bool) -> Result<(RailReceptance, String)> {
    match &track.dynamics {
        RailDynamics::Modelled(t) => {
            let position = if average {
                BayPosition::Average
            } else {
                BayPosition::At(track.contact_position.metres(t.sleeper_spacing))
            };
            let name = if average {
                "average".to_string()
            } else {
                track.contact_position.name()
            };
            Ok((
                RailReceptance::Track {
                    track: *t,
                    position,
                },
                name,
            ))
        }
        RailDynamics::Measured(m) => {
            if average {
                return Err(Error::invalid(
                    "track.contact_position",
                    "\"average\"",
                    "a measured receptance holds the one point where it was measured",
                ));
            }
            Ok((RailReceptance::Measured(m.clone()), "measured".to_string()))
        }
    }
}

/// The wheel's receptance and its name: a rigid wheel of `mass` (kg) when
/// the file names no `wheel_receptance` (`path`), else the measured one of
/// `csv` (the text of the file it names, required then).
fn wheel_receptance(
    path: Option<&str>,
    csv: Option<&str>,
    mass: f64,
    plausibility: &mut Plausibility,
) -> Result<(WheelReceptance, &'static str)> {
    match (path, csv) {
        (None, _) => Ok((WheelReceptance::Rigid { mass }, "rigid")),
        (Some(_), Some(text)) => {
            let table = parse_receptance(text)?;
            let m = MeasuredReceptance::from_table_with(table, plausibility)
                .map_err(|e| prefixed(e, "wheel_receptance "))?;
            Ok((WheelReceptance::Measured(m), "measured"))
        }
        (Some(p), None) => Err(Error::invalid(
            "wheel_receptance",
            format!("{p:?}"),
            "the text of the measured wheel receptance was not supplied",
        )),
    }
}

/// The error with its field prefixed (`track.pad_stiffness`).
fn prefixed(e: Error, prefix: &str) -> Error {
    match e {
        Error::InvalidParameter {
            field,
            value,
            reason,
        } => Error::invalid(format!("{prefix}{field}"), value, reason),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");

    /// The contact and the wear gain are those of Table 1's chain (same
    /// wheel, contact and wear keys): k_c and K_b equal to rounding.
    #[test]
    fn contact_and_wear_gain_as_for_table1() {
        let d = derive_track(EXAMPLE, None, None).unwrap();
        let t = super::super::derive(&PhysicalParameters::table1()).unwrap();
        assert_eq!(d.contact, t.contact);
        assert_eq!(d.transfer.wear_gain(), t.model.wear_gain);
        assert!(d.unused_keys.is_empty());
        let with = EXAMPLE.replace(
            "wear_acceleration",
            "contact_damping_ratio = 0.0021\nwear_acceleration",
        );
        let d = derive_track(&with, None, None).unwrap();
        assert_eq!(d.unused_keys, vec!["contact_damping_ratio".to_string()]);
        let avg = EXAMPLE.replace(
            "contact_position = \"midspan\"",
            "contact_position = \"average\"",
        );
        let d = derive_track(&avg, None, None).unwrap();
        assert_eq!(d.contact_position, "average");
        assert!(matches!(
            d.transfer.rail(),
            RailReceptance::Track {
                position: BayPosition::Average,
                ..
            }
        ));
    }

    #[test]
    fn bad_keys_are_named() {
        for (from, to, needle) in [
            (
                "contact_filter = \"hertz\"",
                "contact_filter = \"gauss\"",
                "contact_filter = \"gauss\"",
            ),
            (
                "pad_stiffness = 3.5e8",
                "pad_stiffness = -1",
                "track.pad_stiffness = -1",
            ),
            (
                "wheel_mass = 350.0",
                "wheel_mass = -350.0",
                "wheel_mass = -350",
            ),
            (
                "contact_position = \"midspan\"",
                "contact_position = 0.7",
                "track.contact_position = 0.7",
            ),
        ] {
            let text = EXAMPLE.replace(from, to);
            assert_ne!(text, EXAMPLE, "{from}");
            let e = derive_track(&text, None, None).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
