//! The site TOML (docs/formats.md, "Site file"): its typed form, and the
//! [`SiteInputs`] it names, read by one set of rules for every front end.
//!
//! The library reads no files: [`SiteFile::inputs`] is given a reader
//! `FnMut(&Path) -> Result<String, E>` that returns the text of a file the
//! site names (the model or physical parameters, the speed log, the
//! roughness profile, the limit spectrum), and passes the reader's own
//! error `E` through ([`SiteError::Read`]), so a front end keeps its kind of
//! "file not found". Messages name the site TOML's keys
//! (`passes_per_day`, `limit_depth_mm`, ...); the command line maps them to
//! its flags.
//!
//! Units at this edge are the file's: millimetres for depths, lengths and
//! the depth band (converted to metres in [`SiteInputs`]), passes a day,
//! years.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::dynamics::{SiteTraffic, SiteTrain, TrafficType};
use super::inputs::check_en13231_limits;
use super::{
    Limit, MAX_HORIZON_YEARS, MAX_PASSES_PER_DAY, SiteDynamics, SiteInputs, SiteLabels, SitePolicy,
};
use crate::error::Message;
use crate::formats::{
    SpeedUnit, parse_limit_spectrum, parse_roughness_profile, parse_speed_log_rows,
};
use crate::growth::source::{PhysicalSource, Source, refuse_train_on};
use crate::physical::track::TrackDerivation;
use crate::physical::train::{TrainDerivation, derive_train};
use crate::plausible::Plausibility;
use crate::train::Train;
use crate::{Error, ModalModel, message};

/// Default depth band of the peak-to-peak depth, mm.
pub const DEFAULT_DEPTH_BAND_MM: [f64; 2] = [10.0, 100.0];
/// Default contact patch length, mm (twice Table 1's Hertz semi-axis of
/// 6.24 mm, rounded), used when neither the site nor physical parameters
/// give one.
pub const DEFAULT_CONTACT_LENGTH_MM: f64 = 12.5;
/// Default forecast horizon, years.
pub const DEFAULT_HORIZON_YEARS: f64 = 50.0;

/// The site TOML: every key optional here; [`SiteFile::inputs`] says which
/// are required. Paths are as written until [`SiteFile::relative_to`]
/// resolves them against the file's folder.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteFile {
    /// Modal model TOML (one of `model` and `physical`).
    pub model: Option<PathBuf>,
    /// Physical parameters TOML, derived to the modal model; also sets the
    /// contact length to twice the Hertz semi-axis along the rail.
    pub physical: Option<PathBuf>,
    /// Speed log CSV (required).
    pub speeds_log: Option<PathBuf>,
    /// Unit of a column `speed` or of bare numbers in the speed log.
    pub speed_unit: Option<SpeedUnit>,
    /// Measured roughness profile CSV.
    pub roughness: Option<PathBuf>,
    /// Wheel passes a day over the site (required), in (0, 1e6].
    pub passes_per_day: Option<f64>,
    /// Limit: peak-to-peak depth in the depth band, mm.
    pub limit_depth_mm: Option<f64>,
    /// Limit: one-third-octave spectrum CSV.
    pub limit_spectrum: Option<PathBuf>,
    /// Wavelength band of the peak-to-peak depth, mm, [LO, HI] (default
    /// [`DEFAULT_DEPTH_BAND_MM`]).
    pub depth_band_mm: Option<[f64; 2]>,
    /// Contact patch length, mm.
    pub contact_length_mm: Option<f64>,
    /// Forecast horizon, years (default [`DEFAULT_HORIZON_YEARS`]).
    pub horizon_years: Option<f64>,
    /// Optimal policy: lowest speed ratio.
    pub min_ratio: Option<f64>,
    /// Optimal policy: highest speed ratio.
    pub max_ratio: Option<f64>,
    /// Optimal policy: cap on the std of the speed ratio.
    pub max_std: Option<f64>,
    /// Optimal policy: speed-holding precision (std of the speed ratio).
    pub speed_precision: Option<f64>,
    /// Train TOML (docs/formats.md, "Train file"): the site's passes are of
    /// this train on the `physical` file's `[track]`; `passes_per_day` is
    /// then train passes a day.
    pub train: Option<PathBuf>,
    /// Peak-to-peak depth limits (mm) of the EN 13231-3 bands 10-30,
    /// 30-100, 100-300, 300-1000 mm (each in 0.001-1 mm; needs a profile):
    /// the report gains the days to each; none defaulted.
    pub en13231_limits_mm: Option<[f64; 4]>,
    /// Traffic as train types (`[[traffic]]`, docs/formats.md, "Traffic of
    /// several train types"): each a train file with its passes a day (or
    /// its share of `passes_per_day`) and optionally its own speed log; not
    /// together with `train`.
    pub traffic: Option<Vec<TrafficEntry>>,
}

/// One `[[traffic]]` entry of the site TOML: a train type.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrafficEntry {
    /// Its label (default: the train file's `name`, else its path).
    pub name: Option<String>,
    /// Train TOML (docs/formats.md, "Train file"), relative to the site
    /// file (required).
    pub train: Option<PathBuf>,
    /// This type's train passes a day (every entry, or none, gives it).
    pub passes_per_day: Option<f64>,
    /// Its share of the site's `passes_per_day` (every entry, or none,
    /// gives it: > 0, summing to 1).
    pub share: Option<f64>,
    /// Its own speed log CSV (default: the site's `speeds_log`).
    pub speeds_log: Option<PathBuf>,
    /// Unit of its speed log (default: the site's `speed_unit`).
    pub speed_unit: Option<SpeedUnit>,
}

/// An input the site needs and was not given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SiteKey {
    /// `model` or `physical`.
    Model,
    /// `speeds_log`.
    SpeedsLog,
    /// `passes_per_day`.
    PassesPerDay,
}

impl SiteKey {
    /// What is required, as a message names it.
    pub fn requirement(self) -> &'static str {
        match self {
            SiteKey::Model => "a modal model TOML or physical parameters are required",
            SiteKey::SpeedsLog => "a speed log CSV is required",
            SiteKey::PassesPerDay => "the traffic is required",
        }
    }
}

/// Why the site's inputs are refused; `E` is the reader's error.
#[derive(Debug)]
pub enum SiteError<E> {
    /// The reader could not give the text of a file the site names.
    Read(E),
    /// The text of the file at `path` is refused.
    File {
        /// The file, as the site names it (resolved).
        path: PathBuf,
        /// Why its text is refused.
        error: Error,
    },
    /// A required input is missing.
    Missing(SiteKey),
    /// A value (or a combination of them) is refused; the message names
    /// the site TOML's keys.
    Input(Error),
}

impl<E: std::fmt::Display> std::fmt::Display for SiteError<E> {
    /// The message with the site TOML's keys:
    /// `passes_per_day: the traffic is required (`passes_per_day` in the
    /// site TOML)`, `path: reason`, or the reader's or the value's message.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SiteError::Read(e) => write!(f, "{e}"),
            SiteError::File { path, error } => write!(f, "{}: {error}", path.display()),
            SiteError::Missing(k) => {
                let key = match k {
                    SiteKey::Model => "model or physical",
                    SiteKey::SpeedsLog => "speeds_log",
                    SiteKey::PassesPerDay => "passes_per_day",
                };
                let keys = key.replace(" or ", "` / `");
                write!(f, "{key}: {} (`{keys}` in the site TOML)", k.requirement())
            }
            SiteError::Input(e) => write!(f, "{e}"),
        }
    }
}

impl<E: std::fmt::Debug + std::fmt::Display> std::error::Error for SiteError<E> {}

/// The model a site names, read and (from physical parameters) derived.
#[derive(Debug, Clone)]
pub struct SiteModel {
    /// The file it came from.
    pub path: PathBuf,
    /// True where it came from physical parameters.
    pub physical: bool,
    /// The model: modal, or a track (a physical file with `[track]`).
    pub model: SiteDynamics,
    /// From physical parameters: the contact length, m, twice the Hertz
    /// semi-axis along the rail.
    pub hertz_contact_m: Option<f64>,
}

fn positive(name: &str, v: f64) -> crate::Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(name, v, "must be a finite number > 0"))
    }
}

/// `v` checked finite, > 0 and at most `max` (`why` says why).
fn bounded(name: &str, v: f64, max: f64, why: &str) -> crate::Result<f64> {
    let v = positive(name, v)?;
    if v > max {
        return Err(Error::invalid(
            name,
            v,
            format!("must be at most {max}: {why}"),
        ));
    }
    Ok(v)
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

/// The text of `path` from `read`, parsed by `parse`.
fn parse_file<T, E>(
    read: &mut impl FnMut(&Path) -> Result<String, E>,
    path: &Path,
    parse: impl FnOnce(&str) -> crate::Result<T>,
) -> Result<T, SiteError<E>> {
    let text = read(path).map_err(SiteError::Read)?;
    parse(&text).map_err(|error| SiteError::File {
        path: path.to_path_buf(),
        error,
    })
}

fn refused<E>(message: &str) -> SiteError<E> {
    SiteError::Input(Error::refused(message))
}

/// A refusal whose message names the site's keys as fields ([`keys`]).
fn refused_naming<E>(message: Message) -> SiteError<E> {
    SiteError::Input(Error::refused(message))
}

/// The site file's keys that messages name in their text (a front end
/// names them its way: the command line by its flags).
pub mod keys {
    use crate::error::Field;

    /// The depth limit, mm.
    pub const LIMIT_DEPTH_MM: Field = Field::named("limit_depth_mm");
    /// The spectrum limit's file.
    pub const LIMIT_SPECTRUM: Field = Field::named("limit_spectrum");
    /// The measured roughness profile's file.
    pub const ROUGHNESS: Field = Field::named("roughness");
}

impl SiteFile {
    /// Parses the site TOML; an unknown key or a value of the wrong type
    /// is refused with the parser's message ([`Error::Refused`]).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::site::SiteFile;
    ///
    /// let f = SiteFile::from_toml_str("model = \"m.toml\"\npasses_per_day = 1200\n").unwrap();
    /// assert_eq!(f.passes_per_day, Some(1200.0));
    /// let e = SiteFile::from_toml_str("colour = 3\n").unwrap_err();
    /// assert!(e.to_string().contains("colour"));
    /// ```
    pub fn from_toml_str(text: &str) -> crate::Result<SiteFile> {
        toml::from_str(text).map_err(|e| {
            crate::toml_kind::explain(
                text,
                &[crate::toml_kind::TomlKind::Site],
                Error::refused(e.to_string()),
            )
        })
    }

    /// The site with its relative paths joined to `base` (the site TOML's
    /// folder); absolute paths are kept.
    pub fn relative_to(self, base: &Path) -> SiteFile {
        let rel = |p: Option<PathBuf>| p.map(|p| if p.is_absolute() { p } else { base.join(p) });
        SiteFile {
            model: rel(self.model),
            physical: rel(self.physical),
            speeds_log: rel(self.speeds_log),
            roughness: rel(self.roughness),
            limit_spectrum: rel(self.limit_spectrum),
            train: rel(self.train),
            traffic: self.traffic.map(|t| {
                t.into_iter()
                    .map(|e| TrafficEntry {
                        train: rel(e.train),
                        speeds_log: rel(e.speeds_log),
                        ..e
                    })
                    .collect()
            }),
            ..self
        }
    }

    /// Every input of `self`, the rest from `other` (flags over a site
    /// file): a model source in `self` (`model` or `physical`) replaces
    /// both of `other`'s, and so does a limit (`limit_depth_mm` or
    /// `limit_spectrum`).
    pub fn or(self, other: SiteFile) -> SiteFile {
        let own_model = self.model.is_some() || self.physical.is_some();
        let own_limit = self.limit_depth_mm.is_some() || self.limit_spectrum.is_some();
        let (model, physical) = if own_model {
            (self.model, self.physical)
        } else {
            (other.model, other.physical)
        };
        let (limit_depth_mm, limit_spectrum) = if own_limit {
            (self.limit_depth_mm, self.limit_spectrum)
        } else {
            (other.limit_depth_mm, other.limit_spectrum)
        };
        SiteFile {
            model,
            physical,
            speeds_log: self.speeds_log.or(other.speeds_log),
            speed_unit: self.speed_unit.or(other.speed_unit),
            roughness: self.roughness.or(other.roughness),
            passes_per_day: self.passes_per_day.or(other.passes_per_day),
            limit_depth_mm,
            limit_spectrum,
            depth_band_mm: self.depth_band_mm.or(other.depth_band_mm),
            contact_length_mm: self.contact_length_mm.or(other.contact_length_mm),
            horizon_years: self.horizon_years.or(other.horizon_years),
            min_ratio: self.min_ratio.or(other.min_ratio),
            max_ratio: self.max_ratio.or(other.max_ratio),
            max_std: self.max_std.or(other.max_std),
            speed_precision: self.speed_precision.or(other.speed_precision),
            train: self.train.or(other.train),
            en13231_limits_mm: self.en13231_limits_mm.or(other.en13231_limits_mm),
            traffic: self.traffic.or(other.traffic),
        }
    }

    /// The model the site names: `model` (a modal model TOML) or
    /// `physical` (physical parameters, derived), exactly one of them.
    pub fn load_model<E>(
        &self,
        read: &mut impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<SiteModel, SiteError<E>> {
        let (path, physical) = match (&self.model, &self.physical) {
            (Some(_), Some(_)) => {
                return Err(refused(
                    "model and physical: give one model source, not both",
                ));
            }
            (Some(p), None) => (p.clone(), false),
            (None, Some(p)) => (p.clone(), true),
            (None, None) => return Err(SiteError::Missing(SiteKey::Model)),
        };
        let text = read(&path).map_err(SiteError::Read)?;
        let at = |error| SiteError::File {
            path: path.clone(),
            error,
        };
        if !physical {
            let model = ModalModel::from_toml_str(&text).map_err(at)?;
            return Ok(SiteModel {
                path,
                physical,
                model: SiteDynamics::Modal(model),
                hertz_contact_m: None,
            });
        }
        let parsed = load_physical(&text, &path, read)?;
        let hertz_contact_m = Some(2.0 * parsed.contact().semi_axis_rolling);
        let model = match parsed.into_source() {
            Source::Track(d) => SiteDynamics::from(*d),
            Source::Model(m) => SiteDynamics::Modal(m),
        };
        Ok(SiteModel {
            path,
            physical,
            model,
            hertz_contact_m,
        })
    }

    /// The inputs of the assessment ([`crate::site::assess`]): the model
    /// ([`SiteFile::load_model`]) and the rest ([`SiteFile::inputs_with`]).
    /// `site` labels the report (the site TOML's path).
    ///
    /// # Example
    ///
    /// ```
    /// use std::path::Path;
    /// use corrugation::site::SiteFile;
    ///
    /// let model = corrugation::physical::table1_model().to_toml_string();
    /// let read = |p: &Path| -> Result<String, String> {
    ///     match p.to_str() {
    ///         Some("site/m.toml") => Ok(model.clone()),
    ///         Some("site/s.csv") => Ok("speed_kmh\n72\n79.2\n64.8\n".into()),
    ///         _ => Err(format!("{}: no such file", p.display())),
    ///     }
    /// };
    /// let f = SiteFile::from_toml_str(
    ///     "model = \"m.toml\"\nspeeds_log = \"s.csv\"\npasses_per_day = 1200\n",
    /// )
    /// .unwrap()
    /// .relative_to(Path::new("site"));
    /// let inputs = f.inputs(None, read).unwrap();
    /// // 72, 79.2, 64.8 km/h are 20, 22, 18 m/s (to rounding)
    /// assert!((inputs.speeds[1] - 22.0).abs() < 1e-12);
    /// assert_eq!(inputs.contact_length_m, 12.5e-3);
    /// let f = SiteFile { passes_per_day: Some(0.0), ..f };
    /// let e = f.inputs(None, read).unwrap_err();
    /// assert_eq!(e.to_string(), "passes_per_day = 0: must be a finite number > 0");
    /// ```
    pub fn inputs<E>(
        &self,
        site: Option<&Path>,
        mut read: impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<SiteInputs, SiteError<E>> {
        let model = self.load_model(&mut read)?;
        self.inputs_with(model, site, read)
    }

    /// The inputs of the assessment given the site's model: the values
    /// checked (`passes_per_day` in (0, [`MAX_PASSES_PER_DAY`]],
    /// `horizon_years` in (0, [`MAX_HORIZON_YEARS`]], lengths > 0, the depth
    /// band 0 < LO < HI, at most one limit and a profile under it), the speed
    /// log, the profile and the limit spectrum read and parsed.
    pub fn inputs_with<E>(
        &self,
        model: SiteModel,
        site: Option<&Path>,
        mut read: impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<SiteInputs, SiteError<E>> {
        let model = self.with_trains(model, &mut read)?;
        let speeds_path = match (&self.speeds_log, model.model.is_traffic()) {
            (Some(p), _) => Some(p.clone()),
            (None, true) => None,
            (None, false) => return Err(SiteError::Missing(SiteKey::SpeedsLog)),
        };
        let passes_per_day = match &model.model {
            SiteDynamics::Traffic(t) => t.passes_per_day(),
            _ => self.checked_passes_per_day()?,
        };
        let [band_lo, band_hi] = self.checked_depth_band_mm().map_err(SiteError::Input)?;
        let contact_length_m = self
            .contact_length_m(model.hertz_contact_m)
            .map_err(SiteError::Input)?;
        let horizon_years = bounded(
            "horizon_years",
            self.horizon_years.unwrap_or(DEFAULT_HORIZON_YEARS),
            MAX_HORIZON_YEARS,
            "a rail is ground or renewed within decades; the linear forecast means nothing past that",
        )
        .map_err(SiteError::Input)?;
        let limit = self.limit(&mut read)?;
        let (speeds, speed_rows) = match &speeds_path {
            Some(p) => read_speeds(&mut read, p, self.speed_unit)?,
            None => (Vec::new(), Vec::new()),
        };
        let profile = match &self.roughness {
            Some(rp) => Some(parse_file(&mut read, rp, parse_roughness_profile)?),
            None => None,
        };
        self.check_limits_have_a_profile(limit.is_some(), profile.is_some())?;
        let speeds_label = match (&speeds_path, &model.model) {
            (Some(p), _) => p.clone(),
            (None, SiteDynamics::Traffic(t)) => PathBuf::from(&t.types[0].speeds_log),
            (None, _) => PathBuf::new(),
        };
        let labels = self.labels(site, &model.path, &speeds_label);
        Ok(SiteInputs {
            model: model.model,
            speeds,
            speed_rows,
            profile,
            limit,
            passes_per_day,
            depth_band_m: (band_lo * 1e-3, band_hi * 1e-3),
            contact_length_m,
            horizon_years,
            policy: SitePolicy {
                min_ratio: self.min_ratio,
                max_ratio: self.max_ratio,
                max_std: self.max_std,
                speed_precision: self.speed_precision.unwrap_or(0.0),
            },
            labels,
            en13231_limits_m: self.en13231_limits_mm.map(|l| l.map(|x| x * 1e-3)),
        })
    }

    /// A limit (`limit_depth_mm`, `limit_spectrum`) and the EN 13231-3
    /// band limits need a measured profile to start from; the band limits
    /// are checked.
    fn check_limits_have_a_profile<E>(
        &self,
        limit: bool,
        profile: bool,
    ) -> Result<(), SiteError<E>> {
        if limit && !profile {
            return Err(refused_naming(message![
                "a limit (",
                keys::LIMIT_DEPTH_MM,
                " or ",
                keys::LIMIT_SPECTRUM,
                ") needs a measured profile (",
                keys::ROUGHNESS,
                ") to start from"
            ]));
        }
        if let Some(l) = &self.en13231_limits_mm {
            check_en13231_limits(l, 1.0, "en13231_limits_mm").map_err(SiteError::Input)?;
            if !profile {
                return Err(refused_naming(message![
                    "en13231_limits_mm: the EN 13231-3 band limits need a measured profile (",
                    keys::ROUGHNESS,
                    ") to start from"
                ]));
            }
        }
        Ok(())
    }

    /// The site's model with its train (`train`) or its traffic
    /// (`[[traffic]]`) on it, if any; both refused.
    fn with_trains<E>(
        &self,
        model: SiteModel,
        read: &mut impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<SiteModel, SiteError<E>> {
        match (&self.train, &self.traffic) {
            (Some(_), Some(_)) => Err(refused(
                "train and [[traffic]]: give the train as one [[traffic]] entry or as train =, not both",
            )),
            (Some(path), None) => with_train(model, path, read),
            (None, Some(entries)) => self.with_traffic(model, entries, read),
            (None, None) => Ok(model),
        }
    }

    /// `passes_per_day` given and within (0, [`MAX_PASSES_PER_DAY`]].
    fn checked_passes_per_day<E>(&self) -> Result<f64, SiteError<E>> {
        bounded(
            "passes_per_day",
            self.passes_per_day
                .ok_or(SiteError::Missing(SiteKey::PassesPerDay))?,
            MAX_PASSES_PER_DAY,
            "wheel passes over one rail position a day (trains a day x axles); more than one every 0.1 s is a slip",
        )
        .map_err(SiteError::Input)
    }

    /// Each `[[traffic]]` entry's train passes a day n_i: its own
    /// `passes_per_day` (each in (0, [`MAX_PASSES_PER_DAY`]], the site's
    /// `passes_per_day` then absent) or its `share` of the site's (each in
    /// (0, 1], summing to 1 within 1e-9); a mix of the two, both in one
    /// entry, or neither, refused naming the entry.
    fn traffic_counts<E>(&self, entries: &[TrafficEntry]) -> Result<Vec<f64>, SiteError<E>> {
        let input =
            |field: String, v: f64, why: String| SiteError::Input(Error::invalid(field, v, why));
        let by_count = entries[0].passes_per_day.is_some();
        for (i, e) in entries.iter().enumerate() {
            match (e.passes_per_day, e.share) {
                (Some(_), Some(s)) => return Err(input(format!("traffic[{i}].share"), s, "give passes_per_day or share, not both".into())),
                (None, None) => return Err(refused(&format!("traffic[{i}]: give passes_per_day (its train passes a day) or share (its share of the site's passes_per_day)"))),
                (Some(n), None) if !by_count => return Err(input(format!("traffic[{i}].passes_per_day"), n, "traffic[0] gives a share: every entry gives passes_per_day or every entry gives share, not a mix".into())),
                (None, Some(s)) if by_count => return Err(input(format!("traffic[{i}].share"), s, "traffic[0] gives passes_per_day: every entry gives passes_per_day or every entry gives share, not a mix".into())),
                _ => {}
            }
        }
        if by_count {
            if let Some(n) = self.passes_per_day {
                return Err(input("passes_per_day".into(), n, "the site's passes_per_day (or --passes-per-day) is given, and the [[traffic]] entries give their own: the total is their sum, so give the counts in one place (or give each entry a share of the site's)".into()));
            }
            let why = "train passes a day of this type over one rail position; more than one every 0.1 s is a slip";
            let n = entries
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    let key = format!("traffic[{i}].passes_per_day");
                    bounded(
                        &key,
                        e.passes_per_day.unwrap_or(0.0),
                        MAX_PASSES_PER_DAY,
                        why,
                    )
                })
                .collect::<crate::Result<Vec<f64>>>()
                .map_err(SiteError::Input)?;
            let total: f64 = n.iter().sum();
            if total > MAX_PASSES_PER_DAY {
                return Err(input(
                    "traffic[].passes_per_day (the sum)".into(),
                    total,
                    format!(
                        "must be at most {MAX_PASSES_PER_DAY}: more than a train every 0.1 s is a slip"
                    ),
                ));
            }
            return Ok(n);
        }
        let total = self.passes_per_day.ok_or_else(|| refused("traffic[0].share: shares need the site's passes_per_day (its train passes a day in all)"))?;
        let total = self.checked_passes_per_day().map(|_| total)?;
        let mut shares = Vec::new();
        for (i, e) in entries.iter().enumerate() {
            let s = e.share.unwrap_or(0.0);
            if !(s.is_finite() && s > 0.0 && s <= 1.0) {
                return Err(input(
                    format!("traffic[{i}].share"),
                    s,
                    "must be a share of the passes in (0, 1]".into(),
                ));
            }
            shares.push(s);
        }
        let sum: f64 = shares.iter().sum();
        if (sum - 1.0).abs() > 1e-9 {
            return Err(input(
                "traffic[].share (the sum)".into(),
                sum,
                "the shares of the passes must sum to 1 (within 1e-9)".into(),
            ));
        }
        Ok(shares.iter().map(|s| s * total).collect())
    }

    /// The site's track with the traffic of `entries` on it: each entry's
    /// train read as `train =` reads one ([`read_train`]), its passes a day
    /// ([`SiteFile::traffic_counts`]) and its speed log (its own, else the
    /// site's; its `speed_unit`, else the site's), all checked before any
    /// work; a modal model refused as `train =` refuses it.
    fn with_traffic<E>(
        &self,
        model: SiteModel,
        entries: &[TrafficEntry],
        read: &mut impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<SiteModel, SiteError<E>> {
        if entries.is_empty() {
            return Err(refused(
                "traffic: give at least one [[traffic]] entry (a train file and its passes a day)",
            ));
        }
        let track = track_for_train(&model, "traffic[0].train")?;
        let counts = self.traffic_counts(entries)?;
        let mut types = Vec::new();
        for (i, (e, n)) in entries.iter().zip(counts).enumerate() {
            let path = e.train.as_ref().ok_or_else(|| {
                refused(&format!(
                    "traffic[{i}].train: a train file is required (the type's train TOML)"
                ))
            })?;
            let log = e.speeds_log.as_ref().or(self.speeds_log.as_ref()).ok_or_else(|| {
                refused(&format!("traffic[{i}].speeds_log: a speed log CSV is required (this entry's speeds_log or the site's)"))
            })?;
            let train = read_train(&track, path, read)?;
            let (speeds, speed_rows) = read_speeds(read, log, e.speed_unit.or(self.speed_unit))?;
            let name = match (&e.name, train.train.name()) {
                (Some(n), _) => n.clone(),
                (None, Some(n)) => n.to_string(),
                (None, None) => display(path),
            };
            types.push(TrafficType {
                name,
                file: display(path),
                train,
                passes_per_day: n,
                speeds,
                speed_rows,
                speeds_log: display(log),
            });
        }
        Ok(SiteModel {
            model: SiteDynamics::Traffic(Box::new(SiteTraffic { track, types })),
            ..model
        })
    }

    /// `depth_band_mm` [LO, HI] (mm), checked 0 < LO < HI < inf; absent,
    /// [`DEFAULT_DEPTH_BAND_MM`].
    fn checked_depth_band_mm(&self) -> crate::Result<[f64; 2]> {
        match self.depth_band_mm {
            Some([a, b]) if !(a > 0.0 && b > a && b.is_finite()) => Err(Error::invalid(
                "depth_band_mm",
                format!("[{a}, {b}]"),
                "need 0 < LO < HI",
            )),
            Some(band) => Ok(band),
            None => Ok(DEFAULT_DEPTH_BAND_MM),
        }
    }

    /// The contact length (m): `contact_length_mm` (checked > 0) x 1e-3 when
    /// given, else the model's Hertz contact length 2a (`hertz_m`, m), else
    /// [`DEFAULT_CONTACT_LENGTH_MM`] x 1e-3.
    fn contact_length_m(&self, hertz_m: Option<f64>) -> crate::Result<f64> {
        Ok(match (self.contact_length_mm, hertz_m) {
            (Some(mm), _) => positive("contact_length_mm", mm)? * 1e-3,
            (None, Some(m)) => m,
            (None, None) => DEFAULT_CONTACT_LENGTH_MM * 1e-3,
        })
    }

    /// The limit, if any: `limit_depth_mm` (checked > 0, to m) or the
    /// `limit_spectrum` file read and parsed; both at once refused.
    fn limit<E>(
        &self,
        read: &mut impl FnMut(&Path) -> Result<String, E>,
    ) -> Result<Option<Limit>, SiteError<E>> {
        Ok(match (self.limit_depth_mm, &self.limit_spectrum) {
            (Some(_), Some(_)) => {
                return Err(refused_naming(message![
                    keys::LIMIT_DEPTH_MM,
                    " and ",
                    keys::LIMIT_SPECTRUM,
                    ": give one limit, not both"
                ]));
            }
            (Some(d), None) => Some(Limit::Depth(
                positive("limit_depth_mm", d).map_err(SiteError::Input)? * 1e-3,
            )),
            (None, Some(p)) => Some(Limit::Spectrum(parse_file(read, p, parse_limit_spectrum)?)),
            (None, None) => None,
        })
    }

    /// The report's labels: the site's, the model's and the speed log's
    /// paths as given, the profile's and the limit spectrum's (empty when
    /// absent).
    fn labels(&self, site: Option<&Path>, model: &Path, speeds_log: &Path) -> SiteLabels {
        SiteLabels {
            site: site.map(display),
            model: display(model),
            speeds_log: display(speeds_log),
            roughness: self.roughness.as_deref().map(display).unwrap_or_default(),
            limit_spectrum: self
                .limit_spectrum
                .as_deref()
                .map(display)
                .unwrap_or_default(),
        }
    }
}

/// The speeds (m/s) and rows of the speed log at `path` (its unit `unit`).
fn read_speeds<E>(
    read: &mut impl FnMut(&Path) -> Result<String, E>,
    path: &Path,
    unit: Option<SpeedUnit>,
) -> Result<(Vec<f64>, Vec<usize>), SiteError<E>> {
    let rows = parse_file(read, path, |t| parse_speed_log_rows(t, unit))?;
    Ok(rows.into_iter().map(|(line, v)| (v, line)).unzip())
}

/// The track of the site's model for a train (`key` names the train's
/// key): a physical file with a `[track]` only; a modal model or `[rail]`
/// layers refused as `growth --train` refuses them ([`refuse_train_on`]).
fn track_for_train<E>(model: &SiteModel, key: &str) -> Result<TrackDerivation, SiteError<E>> {
    match &model.model {
        SiteDynamics::Track(d) => Ok((**d).clone()),
        SiteDynamics::Modal(_) => {
            let given = if model.physical {
                format!("physical = {} (with [rail] layers)", model.path.display())
            } else {
                format!("model = {}", model.path.display())
            };
            Err(SiteError::Input(refuse_train_on(key, &given)))
        }
        _ => Err(refused(&format!("{key}: the model already holds a train"))),
    }
}

/// The train of the TOML at `path` on the track `d` (read by `read` with
/// its wheels' `wheel_receptance` CSVs, relative to its folder; its values
/// strictly within their plausible ranges, each wheel's contact derived,
/// [`derive_train`]).
fn read_train<E>(
    d: &TrackDerivation,
    path: &Path,
    read: &mut impl FnMut(&Path) -> Result<String, E>,
) -> Result<TrainDerivation, SiteError<E>> {
    let at = |error| SiteError::File {
        path: path.to_path_buf(),
        error,
    };
    let text = read(path).map_err(SiteError::Read)?;
    let mut strict = Plausibility::strict();
    let train = Train::from_toml_str(&text, &mut strict).map_err(at)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut texts = Vec::new();
    for f in train.files_named() {
        let csv = read(&dir.join(&f)).map_err(SiteError::Read)?;
        texts.push((f, csv));
    }
    let train = train
        .with_wheel_receptances(&texts, &mut strict)
        .map_err(at)?;
    derive_train(d, &train).map_err(at)
}

/// The site's model with the train of the TOML at `path` on it
/// ([`read_train`]): a physical file with a `[track]` only
/// ([`track_for_train`]).
fn with_train<E>(
    model: SiteModel,
    path: &Path,
    read: &mut impl FnMut(&Path) -> Result<String, E>,
) -> Result<SiteModel, SiteError<E>> {
    let track = track_for_train(&model, "train")?;
    let train = read_train(&track, path, read)?;
    Ok(SiteModel {
        model: SiteDynamics::Train(Box::new(SiteTrain {
            track,
            train,
            file: display(path),
        })),
        ..model
    })
}

/// A physical file parsed once ([`PhysicalSource::parse`], its values
/// strictly within their plausible ranges): the CSVs a track names
/// ([`Source::files_named`]) read by `read` relative to the file's folder
/// `path`'s parent.
fn load_physical<E>(
    text: &str,
    path: &Path,
    read: &mut impl FnMut(&Path) -> Result<String, E>,
) -> Result<PhysicalSource, SiteError<E>> {
    let at = |error| SiteError::File {
        path: path.to_path_buf(),
        error,
    };
    let files = Source::files_named(text).map_err(at)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut csv = |p: &Option<String>| -> Result<Option<String>, SiteError<E>> {
        p.as_ref()
            .map(|p| read(&dir.join(p)).map_err(SiteError::Read))
            .transpose()
    };
    let track_csv = csv(&files.track_measured)?;
    let wheel_csv = csv(&files.wheel_receptance)?;
    let mut strict = Plausibility::strict();
    PhysicalSource::parse(
        text,
        track_csv.as_deref(),
        wheel_csv.as_deref(),
        &mut strict,
    )
    .map_err(at)
}
