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

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::plausible::{Plausibility, WHEEL_LOAD, WHEEL_MASS, WHEEL_SPACING};

/// The most wheels a train may have: the coupled contact problem is a dense
/// N x N solve at every frequency and speed of an analysis (cost ~N^3);
/// wheels more than a few car lengths apart barely interact through the
/// rail (a longer train is its cars analysed apart).
pub const MAX_WHEELS: usize = 64;

/// One wheel of a [`Train`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainWheel {
    offset: f64,
    load: Option<f64>,
    mass: Option<f64>,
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
}

/// The wheels of a train on one rail, front first: offsets start at 0 and
/// increase strictly (a `Train` that exists is valid).
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    name: Option<String>,
    wheels: Vec<TrainWheel>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelEntry {
    offset: f64,
    load: Option<f64>,
    mass: Option<f64>,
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
            }],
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
            })
            .collect();
        let t = Train { name: None, wheels };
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
        let mut file: TrainFile =
            toml::from_str(text).map_err(|e| Error::parse("train TOML", e.to_string()))?;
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
                if file.load.is_some() || file.mass.is_some() {
                    return Err(Error::refused(
                        "train: `load` and `mass` at the top apply to the short form; with \
                         [[wheel]] entries give them per wheel",
                    ));
                }
                let wheels = entries
                    .into_iter()
                    .map(|w| TrainWheel {
                        offset: w.offset,
                        load: w.load,
                        mass: w.mass,
                    })
                    .collect();
                Train {
                    name: file.name,
                    wheels,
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
        for (j, w) in self.wheels.iter().enumerate() {
            check_wheel(j, w, self.wheels.get(j.wrapping_sub(1)), p)?;
        }
        Ok(())
    }
}

/// The checks of wheel `j` (0-based) after `prev`.
fn check_wheel(
    j: usize,
    w: &TrainWheel,
    prev: Option<&TrainWheel>,
    p: &mut Plausibility,
) -> Result<()> {
    let field = |k: &str| format!("wheel[{}].{k}", j + 1);
    if !w.offset.is_finite() || w.offset < 0.0 {
        return Err(Error::invalid(
            field("offset"),
            w.offset,
            "must be finite and >= 0",
        ));
    }
    match prev {
        None if w.offset != 0.0 => {
            return Err(Error::invalid(
                field("offset"),
                w.offset,
                "the first wheel's offset is 0 (offsets are metres behind the first wheel)",
            ));
        }
        Some(q) if w.offset <= q.offset => {
            let why = if w.offset == q.offset {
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
            return Err(Error::invalid(field("offset"), w.offset, why));
        }
        Some(q) => {
            let spacing = format!("wheel[{}].offset - wheel[{j}].offset (the spacing)", j + 1);
            p.check(&WHEEL_SPACING, &spacing, w.offset - q.offset)?
        }
        None => {}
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
                });
            }
        }
    }
    Ok(Train {
        name: file.name.clone(),
        wheels,
    })
}
