//! A train: the wheels that stand on one rail together, front first, each
//! at its offset behind the first (docs/formats.md, "Train file"). Leaf
//! data: the file's layout and the per-wheel overrides, validated; the
//! contact and wear of each wheel follow from its load in
//! [`crate::physical::train`], its pass in [`crate::pass::train`].
//!
//! Two forms of the file:
//!
//! ```toml
//! name = "two-axle bogie"
//! [[wheel]]
//! offset = 0.0        # m behind the first wheel: 0 for the first
//! [[wheel]]
//! offset = 2.5        # strictly increasing
//! load = 62000.0      # optional: P0 (N), default the physical file's wheel_load
//! mass = 480.0        # optional: m_w (kg), default the physical file's wheel_mass
//! [[wheel]]
//! offset = 15.7
//! wheel_receptance = "wheel-b.csv"  # optional: this wheel's measured receptance (not with mass)
//! ```
//!
//! or the short form of the usual layouts, every wheel at the physical
//! file's load and mass unless `load`/`mass` are given for all:
//!
//! ```toml
//! cars = 2              # default 1
//! car_length = 18.4     # m, first wheel to first wheel of the next car (cars > 1)
//! bogies = 2            # per car, default 1
//! bogie_centres = 12.6  # m between bogie centres (bogies > 1)
//! axles_per_bogie = 2   # default 2
//! bogie_wheelbase = 2.5 # m between the axles of a bogie (axles > 1)
//! ```
//!
//! A wheel's `wheel_receptance` (or, in the short form, one for every
//! wheel) names a measured-receptance CSV relative to the train file; the
//! library reads no file: [`Train::files_named`] lists them and
//! [`Train::with_wheel_receptances`] takes their texts.

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::formats::parse_receptance;
use crate::plausible::{Plausibility, WHEEL_LOAD, WHEEL_MASS, WHEEL_SPACING};
use crate::track::measured::MeasuredReceptance;

/// The most wheels a train may have: the coupled contact problem is a dense
/// N x N solve at every frequency and speed of an analysis (cost ~N^3);
/// wheels more than a few car lengths apart barely interact through the
/// rail (a longer train is its cars analysed apart).
pub const MAX_WHEELS: usize = 64;

/// One wheel of a [`Train`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrainWheel {
    offset: f64,
    load: Option<f64>,
    mass: Option<f64>,
    receptance: Option<WheelFile>,
}

/// A wheel's measured receptance: the file as the train names it and,
/// once given ([`Train::with_wheel_receptances`]), its table.
#[derive(Debug, Clone, PartialEq)]
struct WheelFile {
    path: String,
    measured: Option<MeasuredReceptance>,
}

impl TrainWheel {
    /// Metres behind the train's first wheel (0 for the first).
    pub fn offset(&self) -> f64 {
        self.offset
    }
    /// The static wheel load P0 (N), where the file overrides the physical
    /// file's `wheel_load`.
    pub fn load(&self) -> Option<f64> {
        self.load
    }
    /// The rigid wheel's mass (kg), where the file overrides the physical
    /// file's `wheel_mass`.
    pub fn mass(&self) -> Option<f64> {
        self.mass
    }
    /// The measured-receptance CSV the file names for this wheel
    /// (`wheel_receptance`, relative to the train file), if any.
    pub fn receptance_file(&self) -> Option<&str> {
        self.receptance.as_ref().map(|f| f.path.as_str())
    }
    /// This wheel's measured receptance, once its text was given
    /// ([`Train::with_wheel_receptances`]).
    pub fn measured_receptance(&self) -> Option<&MeasuredReceptance> {
        self.receptance.as_ref().and_then(|f| f.measured.as_ref())
    }
}

/// The wheels of a train on one rail, front first: offsets start at 0 and
/// increase strictly (a `Train` that exists is valid).
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    name: Option<String>,
    wheels: Vec<TrainWheel>,
    layout: Layout,
}

/// How the file gives the wheels: an entry each, or the short form's
/// layout (for messages in the file's terms).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// `[[wheel]]` entries (or offsets given in code).
    Wheels,
    /// The short form: axles per bogie, bogies per car.
    Short { axles: usize, bogies: usize },
}

/// `n x key`, or `key` where n is 1.
fn times(n: usize, key: &str) -> String {
    if n == 1 {
        key.to_string()
    } else {
        format!("{n} x {key}")
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelEntry {
    offset: f64,
    load: Option<f64>,
    mass: Option<f64>,
    wheel_receptance: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrainFile {
    name: Option<String>,
    wheel: Option<Vec<WheelEntry>>,
    cars: Option<i64>,
    car_length: Option<f64>,
    bogies: Option<i64>,
    bogie_centres: Option<f64>,
    axles_per_bogie: Option<i64>,
    bogie_wheelbase: Option<f64>,
    load: Option<f64>,
    mass: Option<f64>,
    wheel_receptance: Option<String>,
}

/// The wheel file of a path as written (not yet read).
fn wheel_file(path: Option<String>) -> Option<WheelFile> {
    path.map(|path| WheelFile {
        path,
        measured: None,
    })
}

impl Train {
    /// One wheel at the physical file's load and mass: today's pass.
    pub fn single() -> Train {
        Train {
            name: None,
            wheels: vec![TrainWheel {
                offset: 0.0,
                load: None,
                mass: None,
                receptance: None,
            }],
            layout: Layout::Wheels,
        }
    }

    /// A train of wheels at `offsets` (m behind the first), each at the
    /// physical file's load and mass; validated as a file's.
    ///
    /// # Example
    /// ```
    /// use corrugation::train::Train;
    /// let bogie = Train::at_offsets(&[0.0, 2.5])?;
    /// assert_eq!(bogie.len(), 2);
    /// assert!(Train::at_offsets(&[0.0, 0.0]).is_err());
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn at_offsets(offsets: &[f64]) -> Result<Train> {
        let wheels = offsets
            .iter()
            .map(|&offset| TrainWheel {
                offset,
                load: None,
                mass: None,
                receptance: None,
            })
            .collect();
        let t = Train {
            name: None,
            wheels,
            layout: Layout::Wheels,
        };
        t.validate(&mut Plausibility::strict())?;
        Ok(t)
    }

    /// Parses a train file (module documentation), refusing unknown keys,
    /// an empty train, offsets that do not start at 0 or do not increase,
    /// two wheels at one place, non-finite or negative values, and values
    /// outside their plausible ranges (`p`: refused or kept with a warning).
    /// Errors name the field (`wheel[2].offset`), the value and the reason.
    ///
    /// # Example
    /// A two-bogie car: wheels at 0, 2.5, 12.6 and 15.1 m.
    /// ```
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::train::Train;
    /// let text = "bogies = 2\nbogie_centres = 12.6\nbogie_wheelbase = 2.5\n";
    /// let t = Train::from_toml_str(text, &mut Plausibility::strict())?;
    /// let offsets: Vec<f64> = t.wheels().iter().map(|w| w.offset()).collect();
    /// assert_eq!(offsets, [0.0, 2.5, 12.6, 15.1]);
    /// let e = Train::from_toml_str("[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2500.0\n",
    ///     &mut Plausibility::strict()).unwrap_err().to_string();
    /// assert!(e.contains("wheel[2].offset - wheel[1].offset") && e.contains("mm typed for m"), "{e}");
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn from_toml_str(text: &str, p: &mut Plausibility) -> Result<Train> {
        if text.trim().is_empty() {
            return Err(Error::parse("train", "the file is empty"));
        }
        let mut file: TrainFile = toml::from_str(text).map_err(|e| {
            crate::toml_kind::explain(
                text,
                &[crate::toml_kind::TomlKind::Train],
                Error::parse("train TOML", e.to_string()),
            )
        })?;
        let short = file.cars.is_some()
            || file.car_length.is_some()
            || file.bogies.is_some()
            || file.bogie_centres.is_some()
            || file.axles_per_bogie.is_some()
            || file.bogie_wheelbase.is_some();
        let train = match (file.wheel.take(), short) {
            (Some(_), true) => {
                return Err(Error::refused(
                    "train: give either [[wheel]] entries or the short form (cars, bogies, \
                     axles_per_bogie, ...), not both",
                ));
            }
            (Some(entries), false) => {
                if file.load.is_some() || file.mass.is_some() || file.wheel_receptance.is_some() {
                    return Err(Error::refused(
                        "train: `load`, `mass` and `wheel_receptance` at the top apply to the \
                         short form; with [[wheel]] entries give them per wheel",
                    ));
                }
                let wheels = entries
                    .into_iter()
                    .map(|w| TrainWheel {
                        offset: w.offset,
                        load: w.load,
                        mass: w.mass,
                        receptance: wheel_file(w.wheel_receptance),
                    })
                    .collect();
                Train {
                    name: file.name,
                    wheels,
                    layout: Layout::Wheels,
                }
            }
            (None, true) => short_form(&file)?,
            (None, false) => {
                return Err(Error::refused(
                    "train: no wheel: give [[wheel]] entries (offset, and optionally load and \
                     mass) or the short form (bogies, axles_per_bogie, bogie_wheelbase, ...)",
                ));
            }
        };
        train.validate(p)?;
        Ok(train)
    }

    /// The label, if the file gives one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The wheels, front first.
    pub fn wheels(&self) -> &[TrainWheel] {
        &self.wheels
    }

    /// The number of wheels N.
    pub fn len(&self) -> usize {
        self.wheels.len()
    }

    /// Never true (a train has a wheel).
    pub fn is_empty(&self) -> bool {
        self.wheels.is_empty()
    }

    /// The offsets s_j, m.
    pub fn offsets(&self) -> Vec<f64> {
        self.wheels.iter().map(|w| w.offset).collect()
    }

    /// The file's name of `key` for wheel `j` (0-based): `wheel[3].load`,
    /// or in the short form the top-level key (`load`), which sets every
    /// wheel.
    pub fn field(&self, j: usize, key: &str) -> String {
        match self.layout {
            Layout::Wheels => format!("wheel[{}].{key}", j + 1),
            Layout::Short { .. } => key.to_string(),
        }
    }

    /// The file's name of the spacing of wheel `j` (0-based, >= 1) behind
    /// the wheel before it: `wheel[3].offset - wheel[2].offset (the
    /// spacing)`, or in the
    /// short form the keys that set it (`bogie_wheelbase`, `bogie_centres -
    /// bogie_wheelbase` between the bogies' facing axles, `car_length -
    /// bogie_centres - bogie_wheelbase` between the cars').
    ///
    /// # Example
    /// ```
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::train::Train;
    /// let t = Train::from_toml_str("bogies = 2\nbogie_centres = 12.6\nbogie_wheelbase = 2.5\n",
    ///     &mut Plausibility::strict())?;
    /// assert_eq!(t.spacing_field(1), "bogie_wheelbase");
    /// assert!(t.spacing_field(2).starts_with("bogie_centres - bogie_wheelbase"));
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn spacing_field(&self, j: usize) -> String {
        let Layout::Short { axles, bogies } = self.layout else {
            return format!("wheel[{}].offset - wheel[{j}].offset (the spacing)", j + 1);
        };
        let mut keys = Vec::new();
        let per_car = axles * bogies;
        let what = if j.is_multiple_of(per_car) {
            keys.push("car_length".to_string());
            if bogies > 1 {
                keys.push(times(bogies - 1, "bogie_centres"));
            }
            "the gap between the cars' facing axles"
        } else if j.is_multiple_of(axles) {
            keys.push("bogie_centres".to_string());
            "the gap between the bogies' facing axles"
        } else {
            return "bogie_wheelbase".to_string();
        };
        if axles > 1 {
            keys.push(times(axles - 1, "bogie_wheelbase"));
        }
        format!("{} ({what})", keys.join(" - "))
    }

    /// The spacing of wheel `j` (0-based, >= 1) behind the one before it,
    /// m, rounded to 1e-9 m (the short form sums its lengths: 2.8 - 2.5
    /// is 0.3, not 0.2999999999999998).
    pub fn spacing(&self, j: usize) -> f64 {
        let gap = self.wheels[j].offset - self.wheels[j - 1].offset;
        (gap * 1e9).round() / 1e9
    }

    /// The refusal of the place of wheel `j` (0-based, >= 1) behind the
    /// one before it, for the reason `why`, in the file's terms: its
    /// `wheel[k].offset` and value, or in the short form the keys that set
    /// the spacing ([`Train::spacing_field`]) and the spacing.
    pub fn spacing_refusal(&self, j: usize, why: impl Into<String>) -> Error {
        let w = self.wheels[j].offset;
        match self.layout {
            Layout::Wheels => Error::invalid(self.field(j, "offset"), w, why.into()),
            Layout::Short { .. } => {
                Error::invalid(self.spacing_field(j), self.spacing(j), why.into())
            }
        }
    }

    /// The measured-receptance files the wheels name (`wheel_receptance`,
    /// relative to the train file), each once, in the order of the wheels.
    pub fn files_named(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for f in self.wheels.iter().filter_map(|w| w.receptance.as_ref()) {
            if !out.contains(&f.path) {
                out.push(f.path.clone());
            }
        }
        out
    }

    /// The train with each wheel's measured receptance parsed from the
    /// text of the file it names (`texts`: (path as named, CSV text), see
    /// [`Train::files_named`]), in the measured-receptance format
    /// (docs/formats.md, "Measured receptance") with its checks (`p`:
    /// refused or kept with a warning). Errors name the wheel
    /// (`wheel[2].wheel_receptance "b.csv": ...`); a file named and not
    /// given is refused.
    ///
    /// # Example
    /// ```
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::train::Train;
    /// let text = "[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 2.5\nwheel_receptance = \"w.csv\"\n";
    /// let t = Train::from_toml_str(text, &mut Plausibility::strict())?;
    /// assert_eq!(t.files_named(), ["w.csv"]);
    /// // a rigid wheel of 500 kg, -1 / (m w^2), from 10 Hz to 5 kHz
    /// let mut csv = String::from("frequency_hz,real,imag\n");
    /// for k in 0..=60 {
    ///     let f = 10.0 * 500f64.powf(k as f64 / 60.0);
    ///     let w = std::f64::consts::TAU * f;
    ///     csv += &format!("{f},{},0\n", -1.0 / (500.0 * w * w));
    /// }
    /// let t = t.with_wheel_receptances(&[("w.csv".into(), csv)], &mut Plausibility::strict())?;
    /// assert!(t.wheels()[1].measured_receptance().is_some());
    /// assert!(t.wheels()[0].measured_receptance().is_none());
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn with_wheel_receptances(
        mut self,
        texts: &[(String, String)],
        p: &mut Plausibility,
    ) -> Result<Train> {
        for (j, w) in self.wheels.iter_mut().enumerate() {
            let Some(f) = w.receptance.as_mut() else {
                continue;
            };
            let field = format!("wheel[{}].wheel_receptance {:?}", j + 1, f.path);
            let Some((_, text)) = texts.iter().find(|(path, _)| *path == f.path) else {
                return Err(Error::refused(format!(
                    "{field}: the text of the measured wheel receptance was not supplied"
                )));
            };
            let measured = parse_receptance(text)
                .and_then(|table| MeasuredReceptance::from_table_with(table, p))
                .map_err(|e| Error::refused(format!("{field}: {e}")))?;
            f.measured = Some(measured);
        }
        Ok(self)
    }

    fn validate(&self, p: &mut Plausibility) -> Result<()> {
        if self.wheels.is_empty() {
            return Err(Error::refused("train: the train has no wheel"));
        }
        if self.wheels.len() > MAX_WHEELS {
            return Err(Error::invalid(
                "wheel",
                format!("{} wheels", self.wheels.len()),
                format!(
                    "at most {MAX_WHEELS} wheels on one rail (the coupled solve grows as N^3; \
                     wheels several car lengths apart barely interact: analyse the cars apart)"
                ),
            ));
        }
        for j in 0..self.wheels.len() {
            self.check_wheel(j, p)?;
        }
        Ok(())
    }
}

impl Train {
    /// The checks of wheel `j` (0-based) after the one before it, named in
    /// the file's terms ([`Train::field`], [`Train::spacing_field`]).
    fn check_wheel(&self, j: usize, p: &mut Plausibility) -> Result<()> {
        let w = &self.wheels[j];
        let field = |k: &str| self.field(j, k);
        if !w.offset.is_finite() || w.offset < 0.0 {
            return Err(Error::invalid(
                field("offset"),
                w.offset,
                "must be finite and >= 0",
            ));
        }
        if let Some(q) = j.checked_sub(1).map(|i| &self.wheels[i]) {
            let gap = self.spacing(j);
            if gap <= 0.0 {
                let why = if gap == 0.0 {
                    format!(
                        "two wheels at one place (wheel[{j}] is at {} m too)",
                        q.offset
                    )
                } else {
                    format!(
                        "offsets must increase strictly, front first (wheel[{j}] is at {} m)",
                        q.offset
                    )
                };
                return Err(self.spacing_refusal(j, why));
            }
            p.check(&WHEEL_SPACING, &self.spacing_field(j), gap)?;
        } else if w.offset != 0.0 {
            return Err(Error::invalid(
                field("offset"),
                w.offset,
                "the first wheel's offset is 0 (offsets are metres behind the first wheel)",
            ));
        }
        if let (Some(m), Some(f)) = (w.mass, &w.receptance) {
            return Err(Error::invalid(
                field("mass"),
                m,
                format!(
                    "applies to a rigid wheel; this wheel is measured (wheel_receptance = {:?}): \
                     give one of them",
                    f.path
                ),
            ));
        }
        for (key, value, range) in [("load", w.load, &WHEEL_LOAD), ("mass", w.mass, &WHEEL_MASS)] {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::invalid(field(key), v, "must be finite and > 0"));
                }
                p.check(range, &field(key), v)?;
            }
        }
        Ok(())
    }
}

/// A count of the short form: 1 to `MAX_WHEELS`.
fn count(key: &str, value: Option<i64>, default: i64) -> Result<usize> {
    let v = value.unwrap_or(default);
    if !(1..=MAX_WHEELS as i64).contains(&v) {
        return Err(Error::invalid(
            key,
            v,
            format!("must be a whole number from 1 to {MAX_WHEELS}"),
        ));
    }
    Ok(v as usize)
}

/// A length of the short form, required where `needed`.
fn length(key: &str, value: Option<f64>, needed: bool, why: &str) -> Result<f64> {
    match (value, needed) {
        (Some(v), true) if v.is_finite() && v > 0.0 => Ok(v),
        (Some(v), true) => Err(Error::invalid(key, v, "must be finite and > 0 (m)")),
        (None, true) => Err(Error::refused(format!("train: `{key}` is needed {why}"))),
        (Some(v), false) => Err(Error::invalid(key, v, format!("applies only {why}"))),
        (None, false) => Ok(0.0),
    }
}

/// The wheels of the short form: car c, bogie b, axle a at
/// c car_length + b bogie_centres + a bogie_wheelbase.
fn short_form(file: &TrainFile) -> Result<Train> {
    let cars = count("cars", file.cars, 1)?;
    let bogies = count("bogies", file.bogies, 1)?;
    let axles = count("axles_per_bogie", file.axles_per_bogie, 2)?;
    let car = length("car_length", file.car_length, cars > 1, "with cars > 1")?;
    let centres = length(
        "bogie_centres",
        file.bogie_centres,
        bogies > 1,
        "with bogies > 1",
    )?;
    let base = length(
        "bogie_wheelbase",
        file.bogie_wheelbase,
        axles > 1,
        "with axles_per_bogie > 1",
    )?;
    if cars * bogies * axles > MAX_WHEELS {
        return Err(Error::invalid(
            "cars x bogies x axles_per_bogie",
            cars * bogies * axles,
            format!("at most {MAX_WHEELS} wheels on one rail"),
        ));
    }
    let mut wheels = Vec::with_capacity(cars * bogies * axles);
    for c in 0..cars {
        for b in 0..bogies {
            for a in 0..axles {
                wheels.push(TrainWheel {
                    offset: c as f64 * car + b as f64 * centres + a as f64 * base,
                    load: file.load,
                    mass: file.mass,
                    receptance: wheel_file(file.wheel_receptance.clone()),
                });
            }
        }
    }
    Ok(Train {
        name: file.name.clone(),
        wheels,
        layout: Layout::Short { axles, bogies },
    })
}
