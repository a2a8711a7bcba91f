//! A track as the user gives it: the TOML table of a track file (on its own
//! for `corrugation receptance --track`, or the `[track]` table of a
//! physical-parameter file), read into a [`TrackFile`] and built into a
//! typed, validated [`TrackSpec`]: modelled dynamics (a Timoshenko rail on
//! continuous or discrete supports) or a measured receptance, with the
//! contact position in the bay.
//!
//! The library reads no files: [`TrackFile::measured_path`] names the
//! measured-receptance CSV (relative to the track file's folder) and the
//! caller supplies its text to [`TrackFile::into_spec`].
//!
//! Keys (docs/formats.md, "Track file"): `support` ("continuous",
//! "discrete" or "measured"); with a modelled support `sleeper_spacing` (m),
//! `pad_stiffness` (N/m per rail seat), `pad_loss_factor`, `sleeper_mass`
//! (kg per rail seat), `ballast_stiffness` (N/m per rail seat),
//! `ballast_loss_factor`, `rail_loss_factor`, `rail` (a section name or a
//! table of `bending_stiffness` N m^2, `mass_per_length` kg/m,
//! `shear_stiffness` N, `rotary_inertia` kg m) and `contact_position`
//! (optional: "sleeper", "midspan", the default, or metres past a sleeper,
//! 0 <= x < L; it has no effect on a continuous support); with
//! `support = "measured"` only `measured` (the CSV's path): every other key
//! is refused as unused, the contact position included, because a measured
//! receptance holds the dynamics of the track at the one point where it was
//! measured.

use std::str::FromStr;

use num_complex::Complex64;
use serde::Deserialize;

use super::measured::MeasuredReceptance;
use super::{
    DEFAULT_DAMPING_REFERENCE_HZ, DampingLaw, RAIL_SECTION_NAMES, RailSection, Support,
    SupportKind, Track,
};
use crate::error::{Error, Result};
use crate::formats::parse_receptance;
use crate::plausible::Plausibility;

/// The largest sleeper spacing accepted, m: sleepers lie 0.5 to 0.75 m
/// apart (discrete supports of slab tracks up to about 1 m), so a value
/// above this is a slip (a spacing in mm, 600, would otherwise be read as
/// 600 m).
pub const MAX_SLEEPER_SPACING: f64 = 5.0;

/// Where the wheel stands in a bay of a discretely supported rail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactPosition {
    /// Above a sleeper, x = 0.
    Sleeper,
    /// At midspan, x = L / 2.
    Midspan,
    /// x metres past a sleeper, 0 <= x < L.
    Offset(f64),
}

impl ContactPosition {
    /// The position in metres past a sleeper for a sleeper spacing
    /// `spacing` (m): 0, L / 2 or x.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::ContactPosition;
    ///
    /// assert_eq!(ContactPosition::Midspan.metres(0.6), 0.3);
    /// assert_eq!(ContactPosition::Offset(0.1).metres(0.6), 0.1);
    /// assert_eq!("sleeper".parse::<ContactPosition>().unwrap().metres(0.6), 0.0);
    /// ```
    pub fn metres(self, spacing: f64) -> f64 {
        match self {
            ContactPosition::Sleeper => 0.0,
            ContactPosition::Midspan => 0.5 * spacing,
            ContactPosition::Offset(x) => x,
        }
    }

    /// Checks that the position lies in the bay, 0 <= x < L (finite);
    /// `field` names it in the error (`contact_position`, `--position`).
    pub fn check(self, field: &str, spacing: f64) -> Result<()> {
        if let ContactPosition::Offset(x) = self
            && !(x.is_finite() && x >= 0.0 && x < spacing)
        {
            return Err(Error::invalid(
                field,
                x,
                format!(
                    "must be in the bay, 0 <= x < sleeper_spacing = {spacing} m (metres past a \
                     sleeper), or \"sleeper\" or \"midspan\""
                ),
            ));
        }
        Ok(())
    }

    /// The name as written: `sleeper`, `midspan` or the metres.
    pub fn name(self) -> String {
        match self {
            ContactPosition::Sleeper => "sleeper".into(),
            ContactPosition::Midspan => "midspan".into(),
            ContactPosition::Offset(x) => format!("{x}"),
        }
    }
}

impl FromStr for ContactPosition {
    type Err = Error;

    /// `sleeper`, `midspan` (any case) or a finite number of metres >= 0
    /// (checked against the bay by [`ContactPosition::check`]).
    fn from_str(text: &str) -> Result<Self> {
        let t = text.trim();
        match t.to_ascii_lowercase().as_str() {
            "sleeper" => return Ok(ContactPosition::Sleeper),
            "midspan" => return Ok(ContactPosition::Midspan),
            _ => {}
        }
        let x: f64 = t.parse().map_err(|_| {
            Error::invalid(
                "position",
                format!("{text:?}"),
                "must be \"sleeper\", \"midspan\" or metres past a sleeper (0 <= x < L)",
            )
        })?;
        if !(x.is_finite() && x >= 0.0) {
            return Err(Error::invalid(
                "position",
                text,
                "metres past a sleeper must be a finite number >= 0",
            ));
        }
        Ok(ContactPosition::Offset(x))
    }
}

/// The rail's dynamics: modelled, or a measured receptance.
#[derive(Debug, Clone, PartialEq)]
pub enum RailDynamics {
    /// A Timoshenko rail on continuous or discrete supports.
    Modelled(Track),
    /// A measured receptance, used as it is.
    Measured(MeasuredReceptance),
}

/// A validated track: its dynamics and the contact position (used by a
/// discrete track; a continuous one is the same everywhere; unused by a
/// measured receptance, where it is [`ContactPosition::Midspan`] and cannot
/// be set).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSpec {
    /// Modelled or measured.
    pub dynamics: RailDynamics,
    /// Where the wheel stands in the bay.
    pub contact_position: ContactPosition,
}

/// The rail's properties as a table (`[rail]`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailTable {
    /// EI, N m^2.
    pub bending_stiffness: f64,
    /// rho A, kg/m.
    pub mass_per_length: f64,
    /// kappa G A, N.
    pub shear_stiffness: f64,
    /// rho I, kg m.
    pub rotary_inertia: f64,
}

/// A track file as written: every key optional here, checked by
/// [`TrackFile::into_spec`]. Unknown keys are refused when reading.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackFile {
    /// "continuous", "discrete" or "measured".
    pub support: String,
    /// L, m.
    pub sleeper_spacing: Option<f64>,
    /// N/m per rail seat.
    pub pad_stiffness: Option<f64>,
    /// Pad loss factor.
    pub pad_loss_factor: Option<f64>,
    /// kg per rail seat.
    pub sleeper_mass: Option<f64>,
    /// N/m per rail seat.
    pub ballast_stiffness: Option<f64>,
    /// Ballast loss factor.
    pub ballast_loss_factor: Option<f64>,
    /// Loss factor on E and G of the rail.
    pub rail_loss_factor: Option<f64>,
    /// "sleeper", "midspan" or metres past a sleeper.
    pub contact_position: Option<toml::Value>,
    /// A section name, or a table of the rail's properties.
    pub rail: Option<toml::Value>,
    /// With support = "measured": the CSV's path, relative to the track file.
    pub measured: Option<String>,
    /// "hysteretic" (the default) or "causal" (docs/model.md, "Causal damping").
    pub damping: Option<String>,
    /// With damping = "causal": the reference frequency, Hz (default 100).
    pub damping_reference_hz: Option<f64>,
}

/// The modelled support kinds and "measured", as the key takes them.
const SUPPORTS: [&str; 3] = ["continuous", "discrete", "measured"];

/// The keys of a modelled track that a measured one refuses as unused.
const MODEL_KEYS: [&str; 11] = [
    "sleeper_spacing",
    "pad_stiffness",
    "pad_loss_factor",
    "sleeper_mass",
    "ballast_stiffness",
    "ballast_loss_factor",
    "rail_loss_factor",
    "rail",
    "contact_position",
    "damping",
    "damping_reference_hz",
];

/// A number that must be finite and > 0; `unit` for the message.
fn positive(key: &str, v: Option<f64>, unit: &str, support: &str) -> Result<f64> {
    let v = v.ok_or_else(|| missing(key, unit, support))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(
            key,
            v,
            format!("must be a finite number > 0 ({unit})"),
        ));
    }
    Ok(v)
}

/// A loss factor: finite and >= 0.
fn loss_factor(key: &str, v: Option<f64>, support: &str) -> Result<f64> {
    let v = v.ok_or_else(|| missing(key, "loss factor, 1", support))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(Error::invalid(
            key,
            v,
            "a loss factor must be a finite number >= 0",
        ));
    }
    Ok(v)
}

fn missing(key: &str, unit: &str, support: &str) -> Error {
    Error::invalid(
        key,
        "(missing)",
        format!("needed with support = \"{support}\" ({unit})"),
    )
}

impl TrackFile {
    /// Reads the TOML of a track file (unknown keys refused); the values are
    /// checked by [`TrackFile::into_spec`].
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::TrackFile;
    ///
    /// let f = TrackFile::from_toml_str("support = \"measured\"\nmeasured = \"r.csv\"\n").unwrap();
    /// assert_eq!(f.measured_path(), Some("r.csv"));
    /// assert!(TrackFile::from_toml_str("support = \"measured\"\nmesured = 1\n").is_err());
    /// ```
    pub fn from_toml_str(text: &str) -> Result<TrackFile> {
        if text
            .lines()
            .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
        {
            return Err(Error::parse(
                "track",
                "the file is empty or holds only comments (need at least support = \"continuous\", \"discrete\" or \"measured\")",
            ));
        }
        toml::from_str(text).map_err(|e| {
            crate::toml_kind::explain(
                text,
                &[crate::toml_kind::TomlKind::Track],
                Error::parse("track TOML", e.to_string()),
            )
        })
    }

    /// Reads a track from a parsed TOML table (the `[track]` table of a
    /// physical-parameter file).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::TrackFile;
    ///
    /// let t: toml::Table = "support = \"continuous\"\nsleeper_spacing = 0.6\n".parse().unwrap();
    /// assert_eq!(TrackFile::from_table(t).unwrap().sleeper_spacing, Some(0.6));
    /// ```
    pub fn from_table(table: toml::Table) -> Result<TrackFile> {
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| {
                crate::toml_kind::suggest(Error::parse("track table", e.to_string()))
            })
    }

    /// The measured-receptance CSV's path as written (relative to the track
    /// file's folder), with `support = "measured"`.
    pub fn measured_path(&self) -> Option<&str> {
        self.measured.as_deref()
    }

    /// Builds the validated track. `measured_csv` is the text of the file
    /// [`TrackFile::measured_path`] names (needed with
    /// `support = "measured"`, ignored otherwise). Errors name the key, the
    /// value and the reason.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::{ContactPosition, RailDynamics, TrackFile};
    ///
    /// let f = TrackFile::from_toml_str("support = \"measured\"\nmeasured = \"r.csv\"\n").unwrap();
    /// let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";
    /// let spec = f.into_spec(Some(csv)).unwrap();
    /// assert!(matches!(spec.dynamics, RailDynamics::Measured(_)));
    /// assert_eq!(spec.receptance(None, 0.0, 100.0).unwrap().im, -1e-9);
    /// ```
    pub fn into_spec(self, measured_csv: Option<&str>) -> Result<TrackSpec> {
        self.into_spec_with(measured_csv, &mut Plausibility::strict())
    }

    /// [`TrackFile::into_spec`] with every value checked against its
    /// plausible range ([`crate::plausible::RANGES`]) by `plausibility`:
    /// refused if strict, else kept with a warning collected there.
    pub fn into_spec_with(
        self,
        measured_csv: Option<&str>,
        plausibility: &mut Plausibility,
    ) -> Result<TrackSpec> {
        let support = self.support.as_str();
        match support {
            "continuous" | "discrete" => self.modelled(plausibility),
            "measured" => self.measured_spec(measured_csv, plausibility),
            other => Err(Error::invalid(
                "support",
                format!("{other:?}"),
                format!("must be one of {}", quoted(&SUPPORTS)),
            )),
        }
    }

    fn measured_spec(
        self,
        measured_csv: Option<&str>,
        plausibility: &mut Plausibility,
    ) -> Result<TrackSpec> {
        let present = [
            self.sleeper_spacing.is_some(),
            self.pad_stiffness.is_some(),
            self.pad_loss_factor.is_some(),
            self.sleeper_mass.is_some(),
            self.ballast_stiffness.is_some(),
            self.ballast_loss_factor.is_some(),
            self.rail_loss_factor.is_some(),
            self.rail.is_some(),
            self.contact_position.is_some(),
            self.damping.is_some(),
            self.damping_reference_hz.is_some(),
        ];
        let unused: Vec<&str> = MODEL_KEYS
            .iter()
            .zip(present)
            .filter(|(_, p)| *p)
            .map(|(k, _)| *k)
            .collect();
        if !unused.is_empty() {
            return Err(Error::invalid(
                unused.join(", "),
                "(given)",
                "unused with support = \"measured\": the measured receptance holds the track's \
                 dynamics at the point where it was measured; remove these keys",
            ));
        }
        let Some(path) = self.measured else {
            return Err(missing(
                "measured",
                "the measured receptance's CSV, relative to this file",
                "measured",
            ));
        };
        let text = measured_csv.ok_or_else(|| {
            Error::invalid(
                "measured",
                &path,
                "the text of the measured receptance was not supplied",
            )
        })?;
        let table = parse_receptance(text)?;
        Ok(TrackSpec {
            dynamics: RailDynamics::Measured(MeasuredReceptance::from_table_with(
                table,
                plausibility,
            )?),
            contact_position: ContactPosition::Midspan,
        })
    }

    fn modelled(self, plausibility: &mut Plausibility) -> Result<TrackSpec> {
        let s = self.support.as_str();
        if let Some(p) = &self.measured {
            return Err(Error::invalid(
                "measured",
                format!("{p:?}"),
                format!("only with support = \"measured\" (support is \"{s}\")"),
            ));
        }
        let kind = if s == "discrete" {
            SupportKind::Discrete
        } else {
            SupportKind::Continuous
        };
        let spacing = positive("sleeper_spacing", self.sleeper_spacing, "m", s)?;
        if spacing > MAX_SLEEPER_SPACING {
            return Err(Error::invalid(
                "sleeper_spacing",
                spacing,
                format!(
                    "at most {MAX_SLEEPER_SPACING} m (sleepers lie 0.5 to 0.75 m apart; the \
                     spacing is in metres, not mm)"
                ),
            ));
        }
        let support = Support {
            pad_stiffness: positive("pad_stiffness", self.pad_stiffness, "N/m per rail seat", s)?,
            pad_loss_factor: loss_factor("pad_loss_factor", self.pad_loss_factor, s)?,
            sleeper_mass: positive("sleeper_mass", self.sleeper_mass, "kg per rail seat", s)?,
            ballast_stiffness: positive(
                "ballast_stiffness",
                self.ballast_stiffness,
                "N/m per rail seat",
                s,
            )?,
            ballast_loss_factor: loss_factor("ballast_loss_factor", self.ballast_loss_factor, s)?,
        };
        let rail_loss_factor = loss_factor("rail_loss_factor", self.rail_loss_factor, s)?;
        let rail = rail_section(self.rail, s)?;
        check_plausible(spacing, &support, rail_loss_factor, &rail, plausibility)?;
        let contact_position = match self.contact_position {
            None => ContactPosition::Midspan,
            Some(v) => contact_position(v)?,
        };
        contact_position.check("contact_position", spacing)?;
        let damping = damping_law(self.damping.as_deref(), self.damping_reference_hz)?;
        let track = Track {
            kind,
            sleeper_spacing: spacing,
            support,
            rail,
            rail_loss_factor,
            damping,
        };
        // The keys were read with their units above; the library's own
        // rules of a track (`Track::validate`) are the last word.
        track.validate()?;
        Ok(TrackSpec {
            dynamics: RailDynamics::Modelled(track),
            contact_position,
        })
    }
}

/// The `damping` and `damping_reference_hz` keys: the hysteretic law (the
/// default; a reference frequency is refused with it, as unused) or the
/// causal one with its reference frequency (finite, > 0 Hz; default
/// [`DEFAULT_DAMPING_REFERENCE_HZ`]).
fn damping_law(name: Option<&str>, reference_hz: Option<f64>) -> Result<DampingLaw> {
    match name.unwrap_or("hysteretic") {
        "hysteretic" => match reference_hz {
            None => Ok(DampingLaw::Hysteretic),
            Some(f) => Err(Error::invalid(
                "damping_reference_hz",
                f,
                "only with damping = \"causal\" (the hysteretic law has no reference frequency)",
            )),
        },
        "causal" => {
            let f = reference_hz.unwrap_or(DEFAULT_DAMPING_REFERENCE_HZ);
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::invalid(
                    "damping_reference_hz",
                    f,
                    "must be a finite frequency > 0 Hz (where the causal law equals the \
                     hysteretic one)",
                ));
            }
            Ok(DampingLaw::Causal { reference_hz: f })
        }
        other => Err(Error::invalid(
            "damping",
            format!("{other:?}"),
            "must be \"hysteretic\" (a constant loss factor, the default) or \"causal\" (the \
             constant-Q law, docs/model.md \"Causal damping\")",
        )),
    }
}

/// The plausible ranges of a modelled track's keys.
fn check_plausible(
    spacing: f64,
    support: &Support,
    rail_loss_factor: f64,
    rail: &RailSection,
    p: &mut Plausibility,
) -> Result<()> {
    use crate::plausible as r;
    let rows = [
        (&r::SLEEPER_SPACING, "sleeper_spacing", spacing),
        (&r::PAD_STIFFNESS, "pad_stiffness", support.pad_stiffness),
        (&r::LOSS_FACTOR, "pad_loss_factor", support.pad_loss_factor),
        (&r::SLEEPER_MASS, "sleeper_mass", support.sleeper_mass),
        (
            &r::BALLAST_STIFFNESS,
            "ballast_stiffness",
            support.ballast_stiffness,
        ),
        (
            &r::LOSS_FACTOR,
            "ballast_loss_factor",
            support.ballast_loss_factor,
        ),
        (&r::LOSS_FACTOR, "rail_loss_factor", rail_loss_factor),
        (
            &r::BENDING_STIFFNESS,
            "rail.bending_stiffness",
            rail.bending_stiffness,
        ),
        (
            &r::MASS_PER_LENGTH,
            "rail.mass_per_length",
            rail.mass_per_length,
        ),
        (
            &r::SHEAR_STIFFNESS,
            "rail.shear_stiffness",
            rail.shear_stiffness,
        ),
        (
            &r::ROTARY_INERTIA,
            "rail.rotary_inertia",
            rail.rotary_inertia,
        ),
    ];
    for (range, field, value) in rows {
        p.check(range, field, value)?;
    }
    Ok(())
}

/// `"a", "b", "c"`.
fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("{n:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The `rail` key: a known section name or the table of properties.
fn rail_section(value: Option<toml::Value>, support: &str) -> Result<RailSection> {
    let names = quoted(RAIL_SECTION_NAMES);
    let value = value.ok_or_else(|| {
        missing(
            "rail",
            &format!("a section name, one of {names}, or a [rail] table"),
            support,
        )
    })?;
    match value {
        toml::Value::String(name) => {
            let Some(known) = RAIL_SECTION_NAMES
                .iter()
                .find(|n| n.eq_ignore_ascii_case(name.trim()))
            else {
                return Err(Error::invalid(
                    "rail",
                    format!("{name:?}"),
                    format!(
                        "unknown rail section; known sections: {names} (or give a [rail] table \
                         of bending_stiffness, mass_per_length, shear_stiffness, rotary_inertia)"
                    ),
                ));
            };
            RailSection::named(known).ok_or_else(|| {
                Error::invalid(
                    "rail",
                    format!("{known:?}"),
                    "no properties for this section",
                )
            })
        }
        toml::Value::Table(t) => {
            let r: RailTable = toml::Value::Table(t)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    crate::toml_kind::suggest(Error::parse("track [rail]", e.to_string()))
                })?;
            for (key, v, unit) in [
                ("rail.bending_stiffness", r.bending_stiffness, "EI, N m^2"),
                ("rail.mass_per_length", r.mass_per_length, "kg/m"),
                ("rail.shear_stiffness", r.shear_stiffness, "kappa G A, N"),
                ("rail.rotary_inertia", r.rotary_inertia, "rho I, kg m"),
            ] {
                positive(key, Some(v), unit, support)?;
            }
            Ok(RailSection {
                bending_stiffness: r.bending_stiffness,
                mass_per_length: r.mass_per_length,
                shear_stiffness: r.shear_stiffness,
                rotary_inertia: r.rotary_inertia,
            })
        }
        other => Err(Error::invalid(
            "rail",
            other.to_string(),
            format!("must be a section name ({names}) or a [rail] table"),
        )),
    }
}

/// The `contact_position` key: "sleeper", "midspan" or a number of metres.
fn contact_position(value: toml::Value) -> Result<ContactPosition> {
    let reason = "must be \"sleeper\", \"midspan\" or metres past a sleeper (a number, 0 <= x < L)";
    match value {
        toml::Value::String(s) => match s.as_str() {
            "sleeper" => Ok(ContactPosition::Sleeper),
            "midspan" => Ok(ContactPosition::Midspan),
            _ => Err(Error::invalid("contact_position", format!("{s:?}"), reason)),
        },
        toml::Value::Float(x) => Ok(ContactPosition::Offset(x)),
        toml::Value::Integer(x) => Ok(ContactPosition::Offset(x as f64)),
        other => Err(Error::invalid(
            "contact_position",
            other.to_string(),
            reason,
        )),
    }
}

impl TrackSpec {
    /// Reads a track file's TOML and builds the track; `read_measured` is
    /// called with the measured CSV's path as written (with
    /// `support = "measured"` only) and returns its text.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::TrackSpec;
    ///
    /// let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";
    /// let spec = TrackSpec::from_toml_str("support = \"measured\"\nmeasured = \"r.csv\"\n", |p| {
    ///     assert_eq!(p, "r.csv");
    ///     Ok(csv.to_string())
    /// })
    /// .unwrap();
    /// assert_eq!(spec.support_name(), "measured");
    /// ```
    pub fn from_toml_str(
        text: &str,
        read_measured: impl FnOnce(&str) -> Result<String>,
    ) -> Result<TrackSpec> {
        Self::from_toml_str_with(text, read_measured, &mut Plausibility::strict())
    }

    /// [`TrackSpec::from_toml_str`] with the plausible ranges checked by
    /// `plausibility` ([`TrackFile::into_spec_with`]).
    pub fn from_toml_str_with(
        text: &str,
        read_measured: impl FnOnce(&str) -> Result<String>,
        plausibility: &mut Plausibility,
    ) -> Result<TrackSpec> {
        let file = TrackFile::from_toml_str(text)?;
        let csv = match (file.support.as_str(), file.measured_path()) {
            ("measured", Some(p)) => Some(read_measured(p)?),
            _ => None,
        };
        file.into_spec_with(csv.as_deref(), plausibility)
    }

    /// "continuous", "discrete" or "measured".
    pub fn support_name(&self) -> &'static str {
        match &self.dynamics {
            RailDynamics::Modelled(t) if t.kind == SupportKind::Discrete => "discrete",
            RailDynamics::Modelled(_) => "continuous",
            RailDynamics::Measured(_) => "measured",
        }
    }

    /// The load position in metres past a sleeper: `position` (checked
    /// against the bay, named `--position`) or the track's contact
    /// position; `None` for a measured receptance, which refuses a position.
    pub fn load_position(&self, position: Option<ContactPosition>) -> Result<Option<f64>> {
        match &self.dynamics {
            RailDynamics::Modelled(t) => {
                let p = match position {
                    Some(p) => {
                        p.check("position", t.sleeper_spacing)?;
                        p
                    }
                    None => self.contact_position,
                };
                Ok(Some(p.metres(t.sleeper_spacing)))
            }
            RailDynamics::Measured(_) => match position {
                Some(p) => Err(Error::invalid(
                    "position",
                    p.name(),
                    "a measured receptance holds the one point where it was measured; it cannot \
                     be moved (give no position)",
                )),
                None => Ok(None),
            },
        }
    }

    /// The receptance, m/N (e^{i w t}), at `distance` (m, either sign)
    /// along the rail from a unit force at `position` (default: the
    /// contact position), at `frequency_hz` (finite, >= 0). A measured
    /// receptance refuses a position, a distance other than 0 (it is a
    /// driving-point receptance) and a frequency outside its band.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::spec::TrackSpec;
    ///
    /// let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";
    /// let spec = TrackSpec::from_toml_str("support = \"measured\"\nmeasured = \"r.csv\"\n", |_| Ok(csv.into())).unwrap();
    /// assert_eq!(spec.receptance(None, 0.0, 10.0).unwrap().re, 1e-8);
    /// assert!(spec.receptance(None, 0.6, 10.0).unwrap_err().to_string().contains("driving-point"));
    /// assert!(spec.receptance(None, 0.0, 5.0).unwrap_err().to_string().contains("10 to 1000 Hz"));
    /// ```
    pub fn receptance(
        &self,
        position: Option<ContactPosition>,
        distance: f64,
        frequency_hz: f64,
    ) -> Result<Complex64> {
        Ok(self.receptances(position, distance, &[frequency_hz])?[0])
    }

    /// [`TrackSpec::receptance`] at many frequencies (the modelled track's
    /// fast path).
    pub fn receptances(
        &self,
        position: Option<ContactPosition>,
        distance: f64,
        frequencies_hz: &[f64],
    ) -> Result<Vec<Complex64>> {
        if !distance.is_finite() {
            return Err(Error::invalid(
                "distance",
                distance,
                "must be a finite number of metres",
            ));
        }
        if let Some(&f) = frequencies_hz
            .iter()
            .find(|f| !(f.is_finite() && **f >= 0.0))
        {
            return Err(Error::invalid(
                "frequency_hz",
                f,
                "must be a finite number >= 0",
            ));
        }
        if let RailDynamics::Modelled(t) = &self.dynamics
            && t.creeps()
            && frequencies_hz.contains(&0.0)
        {
            return Err(Error::invalid(
                "frequency_hz",
                0.0,
                "the causal damping law (damping = \"causal\") has no static stiffness (the \
                 support creeps): its receptance is unbounded at 0 Hz; give frequencies > 0",
            ));
        }
        let x = self.load_position(position)?;
        match (&self.dynamics, x) {
            (RailDynamics::Modelled(t), Some(x)) => Ok(t.receptances(x, distance, frequencies_hz)),
            (RailDynamics::Measured(m), _) => {
                if distance != 0.0 {
                    return Err(Error::invalid(
                        "distance",
                        distance,
                        "a measured receptance is a driving-point receptance (distance 0); a \
                         transfer receptance needs a modelled track",
                    ));
                }
                frequencies_hz.iter().map(|&f| m.at(f)).collect()
            }
            (RailDynamics::Modelled(_), None) => unreachable!("a modelled track has a position"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";

    const DISCRETE: &str = "support = \"discrete\"\nsleeper_spacing = 0.6\npad_stiffness = 3.5e8\n\
        pad_loss_factor = 0.25\nsleeper_mass = 140\nballast_stiffness = 5.0e7\n\
        ballast_loss_factor = 1.0\nrail_loss_factor = 0.02\ncontact_position = 0.1\n\
        [rail]\nbending_stiffness = 6.4e6\nmass_per_length = 60.0\nshear_stiffness = 2.49e8\n\
        rotary_inertia = 0.24\n";

    fn spec(text: &str) -> Result<TrackSpec> {
        TrackSpec::from_toml_str(text, |_| Ok(CSV.to_string()))
    }

    #[test]
    fn a_discrete_track_with_an_explicit_rail_is_read_in_si() {
        let s = spec(DISCRETE).unwrap();
        let RailDynamics::Modelled(t) = s.dynamics else {
            panic!("modelled")
        };
        assert_eq!(t.kind, SupportKind::Discrete);
        assert_eq!(t.sleeper_spacing, 0.6);
        assert_eq!(t.support.sleeper_mass, 140.0);
        assert_eq!(t.support.ballast_loss_factor, 1.0);
        assert_eq!(t.rail.shear_stiffness, 2.49e8);
        assert_eq!(t.rail_loss_factor, 0.02);
        assert_eq!(s.contact_position, ContactPosition::Offset(0.1));
        // The default position is midspan; a continuous track takes the same keys.
        let text = DISCRETE
            .replace("contact_position = 0.1\n", "")
            .replace("\"discrete\"", "\"continuous\"");
        let s = spec(&text).unwrap();
        assert_eq!(s.contact_position, ContactPosition::Midspan);
        assert_eq!(s.support_name(), "continuous");
        assert_eq!(s.load_position(None).unwrap(), Some(0.3));
        assert_eq!(
            s.load_position(Some(ContactPosition::Sleeper)).unwrap(),
            Some(0.0)
        );
    }

    #[test]
    fn from_a_table_as_from_a_file() {
        let t: toml::Table = DISCRETE.parse().unwrap();
        let a = TrackFile::from_table(t).unwrap();
        assert_eq!(a, TrackFile::from_toml_str(DISCRETE).unwrap());
    }

    /// Each edit of `DISCRETE` is refused with a message containing its needle.
    fn assert_each_names_its_key(cases: &[((&str, &str), &str)]) {
        for (edit, needle) in cases {
            let text = DISCRETE.replace(edit.0, edit.1);
            assert_ne!(text, DISCRETE, "{edit:?}");
            let e = spec(&text).unwrap_err().to_string();
            assert!(e.contains(needle), "{edit:?}: {e}");
        }
    }

    #[test]
    fn the_support_and_spacing_rules_name_their_keys() {
        assert_each_names_its_key(&[
            (
                ("support = \"discrete\"", "support = \"slab\""),
                "support = \"slab\": must be one of",
            ),
            (
                ("sleeper_spacing = 0.6", "sleeper_spacing = 600"),
                "sleeper_spacing = 600: at most 5 m",
            ),
            (
                ("sleeper_spacing = 0.6", "sleeper_spacing = -0.6"),
                "sleeper_spacing = -0.6: must be a finite number > 0",
            ),
            (
                ("sleeper_spacing = 0.6\n", ""),
                "sleeper_spacing = (missing)",
            ),
        ]);
    }

    #[test]
    fn the_pad_sleeper_ballast_and_loss_rules_name_their_keys() {
        assert_each_names_its_key(&[
            (
                ("pad_stiffness = 3.5e8", "pad_stiffness = 0"),
                "pad_stiffness = 0",
            ),
            (
                ("pad_loss_factor = 0.25", "pad_loss_factor = -0.1"),
                "pad_loss_factor = -0.1: a loss factor",
            ),
            (
                ("sleeper_mass = 140", "sleeper_mass = nan"),
                "sleeper_mass = NaN",
            ),
            (
                ("ballast_stiffness = 5.0e7", "ballast_stiffness = inf"),
                "ballast_stiffness = inf",
            ),
            (
                ("ballast_loss_factor = 1.0\n", ""),
                "ballast_loss_factor = (missing)",
            ),
            (
                ("rail_loss_factor = 0.02", "rail_loss_factor = -inf"),
                "rail_loss_factor = -inf",
            ),
        ]);
    }

    #[test]
    fn the_contact_position_rules_name_their_key() {
        assert_each_names_its_key(&[
            (
                ("contact_position = 0.1", "contact_position = 0.6"),
                "contact_position = 0.6: must be in the bay",
            ),
            (
                ("contact_position = 0.1", "contact_position = -0.1"),
                "contact_position = -0.1",
            ),
            (
                ("contact_position = 0.1", "contact_position = \"center\""),
                "contact_position = \"center\"",
            ),
            (
                ("contact_position = 0.1", "contact_position = true"),
                "contact_position = true",
            ),
        ]);
    }

    #[test]
    fn the_rail_table_and_stray_key_rules_name_their_keys() {
        assert_each_names_its_key(&[
            (
                ("bending_stiffness = 6.4e6", "bending_stiffness = -6.4e6"),
                "rail.bending_stiffness = -6400000",
            ),
            (
                (
                    "rotary_inertia = 0.24",
                    "rotary_inertia = 0.24\nheight = 0.172",
                ),
                "unknown field `height`",
            ),
            (
                ("rotary_inertia = 0.24\n", ""),
                "missing field `rotary_inertia`",
            ),
            (
                (
                    "contact_position = 0.1",
                    "contact_position = 0.1\nmeasured = \"r.csv\"",
                ),
                "measured = \"r.csv\": only with support = \"measured\"",
            ),
            (
                (
                    "contact_position = 0.1",
                    "contact_position = 0.1\nsleepers = 3",
                ),
                "unknown field `sleepers`",
            ),
        ]);
    }

    #[test]
    fn rail_names_are_checked_against_the_list() {
        let base = DISCRETE.split("[rail]").next().unwrap();
        let e = spec(&format!("{base}rail = \"UIC61\"\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "rail = \"UIC61\": unknown rail section; known sections: \"60E1\", \"UIC60\", \"54E1\", \"UIC54\", \"136RE\""
            ),
            "{e}"
        );
        let e = spec(&format!("{base}rail = 60\n")).unwrap_err().to_string();
        assert!(e.contains("rail = 60: must be a section name"), "{e}");
        let e = spec(&format!(
            "{base}rail = \"60E1\"\n{}",
            &DISCRETE[base.len()..]
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("duplicate key") || e.contains("rail"), "{e}");
        let e = spec(base).unwrap_err().to_string();
        assert!(
            e.contains("rail = (missing)") && e.contains("\"54E1\""),
            "{e}"
        );
    }

    #[test]
    fn a_measured_track_refuses_every_model_key() {
        let m = "support = \"measured\"\nmeasured = \"r.csv\"\n";
        let s = spec(m).unwrap();
        assert_eq!(s.support_name(), "measured");
        assert_eq!(s.receptance(None, 0.0, 1000.0).unwrap().re, -1e-11);
        for extra in [
            "sleeper_spacing = 0.6",
            "contact_position = \"sleeper\"",
            "rail = \"60E1\"",
            "pad_stiffness = 1e8",
        ] {
            let key = extra.split(' ').next().unwrap();
            let e = spec(&format!("{m}{extra}\n")).unwrap_err().to_string();
            assert!(
                e.contains(&format!(
                    "{key} = (given): unused with support = \"measured\""
                )),
                "{e}"
            );
        }
        let e = spec("support = \"measured\"\n").unwrap_err().to_string();
        assert!(e.contains("measured = (missing)"), "{e}");
        let e = spec(m)
            .unwrap()
            .receptance(Some(ContactPosition::Sleeper), 0.0, 100.0);
        assert!(e.unwrap_err().to_string().contains("position = sleeper"));
        let f = TrackFile::from_toml_str(m).unwrap();
        assert!(
            f.into_spec(None)
                .unwrap_err()
                .to_string()
                .contains("not supplied")
        );
        let bad = TrackSpec::from_toml_str(m, |_| Ok("frequency_hz,real,imag\n10,1,0\n".into()));
        assert!(bad.unwrap_err().to_string().contains("1 row(s)"));
    }

    #[test]
    fn positions_parse_and_check() {
        assert_eq!(
            "Midspan".parse::<ContactPosition>().unwrap(),
            ContactPosition::Midspan
        );
        assert_eq!(
            " 0.25 ".parse::<ContactPosition>().unwrap(),
            ContactPosition::Offset(0.25)
        );
        assert!(
            "-0.1"
                .parse::<ContactPosition>()
                .unwrap_err()
                .to_string()
                .contains(">= 0")
        );
        assert!("nan".parse::<ContactPosition>().is_err());
        assert!(
            "mid"
                .parse::<ContactPosition>()
                .unwrap_err()
                .to_string()
                .contains("\"sleeper\"")
        );
        assert!(
            ContactPosition::Offset(0.6)
                .check("--position", 0.6)
                .is_err()
        );
        assert!(
            ContactPosition::Offset(0.0)
                .check("--position", 0.6)
                .is_ok()
        );
        assert_eq!(ContactPosition::Offset(0.25).name(), "0.25");
    }
}
