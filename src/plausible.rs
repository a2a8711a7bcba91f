//! Plausible ranges of the physical inputs, and the unit slips a person
//! makes (issue 24, section 2).
//!
//! [`RANGES`] is the one table: for every physical quantity of a physical
//! file, a track file, a measured receptance, a speed file and a fit, its
//! SI unit, the plausible range `[low, high]` (both ends included), a
//! typical value, and the likely slip with its factor (the value as typed
//! is the SI value times the factor: Young's modulus in GPa, 210, is
//! 2.1e11 Pa times 1e-9). [`Plausibility::check`] checks a value against
//! its row: outside the range it is refused, naming the field, the value,
//! the range and, where the value divided by the factor falls inside the
//! range, the slip. With [`Plausibility::allowing`] (the command line's
//! `--allow-implausible`, Python's `allow_implausible=True`) the value is
//! kept and a warning is collected instead.
//!
//! The hard rules (finite, > 0, the bounds past which a model cannot be
//! built) stay with the validators and are never relaxed; the ranges here
//! are narrower: what a wheel, a rail and a track are. They are wide enough
//! for every example file, the data in `shared/`, every test and the
//! paper's Table 1 (docs/formats.md, "Plausible ranges", gives each row's
//! source).
//!
//! # Example
//!
//! ```
//! use corrugation::plausible::{Plausibility, YOUNGS_MODULUS};
//!
//! let mut strict = Plausibility::strict();
//! assert!(strict.check(&YOUNGS_MODULUS, "youngs_modulus", 2.1e11).is_ok());
//! let e = strict.check(&YOUNGS_MODULUS, "youngs_modulus", 210.0).unwrap_err();
//! assert!(e.to_string().contains("GPa typed for Pa?"), "{e}");
//! let mut allow = Plausibility::allowing();
//! assert!(allow.check(&YOUNGS_MODULUS, "youngs_modulus", 210.0).is_ok());
//! assert_eq!(allow.warnings().len(), 1);
//! ```

use crate::error::{Error, Result};

/// The likely slip behind a value outside its range: the value as typed is
/// the SI value times `factor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    /// The mistake in words, e.g. `GPa typed for Pa? 210 GPa = 2.1e11 Pa`.
    pub hint: &'static str,
    /// Typed value / SI value (1e-9 for GPa typed for Pa).
    pub factor: f64,
}

/// One row of [`RANGES`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The quantity's name as files write it (the key).
    pub quantity: &'static str,
    /// Its SI unit (`1` for a ratio).
    pub unit: &'static str,
    /// The lowest plausible value (included).
    pub low: f64,
    /// The highest plausible value (included).
    pub high: f64,
    /// A typical value, inside the range (the paper's Table 1 or the
    /// example track where they give one).
    pub typical: f64,
    /// The likely mistake, where one is known.
    pub slip: Option<Slip>,
    /// Where the range comes from (docs/formats.md, "Plausible ranges").
    pub source: &'static str,
}

impl Range {
    /// Whether `value` lies in `[low, high]` (false for NaN).
    pub fn contains(&self, value: f64) -> bool {
        value >= self.low && value <= self.high
    }

    /// The slip's hint when `value` divided by its factor falls in the
    /// range (the value is then most likely that slip).
    pub fn slip_for(&self, value: f64) -> Option<&'static str> {
        self.slip
            .filter(|s| self.contains(value / s.factor))
            .map(|s| s.hint)
    }

    /// The reason of a refusal of `value`: the range, the unit and the
    /// slip (or "far outside" where no slip explains it).
    pub fn reason(&self, value: f64) -> String {
        let unit = if self.unit == "1" {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let why = match self.slip_for(value) {
            Some(hint) => format!("likely {hint}"),
            None => format!("far from any {}", self.quantity),
        };
        format!(
            "outside the plausible range {:e} to {:e}{unit} of {} ({}); {why}",
            self.low, self.high, self.quantity, self.source
        )
    }
}

const fn row(
    quantity: &'static str,
    unit: &'static str,
    [low, high, typical]: [f64; 3],
    slip: Option<Slip>,
    source: &'static str,
) -> Range {
    Range {
        quantity,
        unit,
        low,
        high,
        typical,
        slip,
        source,
    }
}

const fn slip(hint: &'static str, factor: f64) -> Option<Slip> {
    Some(Slip { hint, factor })
}

/// Mean pass speed V, m/s.
pub const MEAN_SPEED: Range = row(
    "mean_speed",
    "m/s",
    [1.0, 100.0, 30.0],
    slip("km/h typed for m/s? 108 km/h = 30 m/s", 3.6),
    "trams at 4 km/h to high-speed lines at 360 km/h",
);
/// Unsprung wheel mass m_w, kg.
pub const WHEEL_MASS: Range = row(
    "wheel_mass",
    "kg",
    [50.0, 5000.0, 350.0],
    slip("t typed for kg? 0.35 t = 350 kg", 1e-3),
    "light-rail to freight wheelsets, 300 to 3000 kg",
);
/// Wheel rolling radius R, m.
pub const WHEEL_RADIUS: Range = row(
    "wheel_radius",
    "m",
    [0.02, 1.5, 0.46],
    slip("mm typed for m? 460 mm = 0.46 m", 1e3),
    "wheel radii 0.3 to 0.6 m; twin-disc rigs down to 0.02 m",
);
/// Transverse crown radius of the rail head, m.
pub const RAIL_CROWN_RADIUS: Range = row(
    "rail_crown_radius",
    "m",
    [0.02, 10.0, 0.3],
    slip("mm typed for m? 300 mm = 0.3 m", 1e3),
    "crown radii 0.2 to 0.6 m; twin-disc rigs down to 0.02 m, a worn flat head up to 10 m",
);
/// Static wheel load P0, N.
pub const WHEEL_LOAD: Range = row(
    "wheel_load",
    "N",
    [1e3, 5e5, 66e3],
    slip("kN typed for N? 66 kN = 66000 N", 1e-3),
    "light-rail 20 kN to heavy-haul 200 kN wheel loads",
);
/// Young's modulus E of wheel and rail, Pa.
pub const YOUNGS_MODULUS: Range = row(
    "youngs_modulus",
    "Pa",
    [1e10, 1e12, 2.1e11],
    slip("GPa typed for Pa? 210 GPa = 2.1e11 Pa", 1e-9),
    "steel 2.1e11 Pa; the range holds every metal",
);
/// Poisson's ratio nu.
pub const POISSON_RATIO: Range = row(
    "poisson_ratio",
    "1",
    [-0.5, 0.5, 0.3],
    None,
    "steel 0.3; the elastic bound (-1, 0.5) narrowed to -0.5 (no rail material is strongly auxetic)",
);
/// Coefficient of friction mu.
pub const FRICTION_COEFFICIENT: Range = row(
    "friction_coefficient",
    "1",
    [0.01, 1.0, 0.4],
    slip("percent typed for a fraction? 40 % = 0.4", 100.0),
    "lubricated 0.05 to dry 0.6 steel on steel",
);
/// Rail density rho, kg/m^3.
pub const RAIL_DENSITY: Range = row(
    "rail_density",
    "kg/m^3",
    [5e3, 1e4, 7700.0],
    slip("g/cm^3 typed for kg/m^3? 7.7 g/cm^3 = 7700 kg/m^3", 1e-3),
    "steel 7700 to 7850 kg/m^3",
);
/// A modal damping ratio (contact, rail modes).
pub const DAMPING_RATIO: Range = row(
    "damping ratio",
    "1",
    [1e-6, 1.0, 0.02],
    slip("percent typed for a fraction? 2 % = 0.02", 100.0),
    "track modes have ratios 1e-3 to 0.5",
);
/// T gamma wear coefficient k_w, kg/(N m).
pub const WEAR_COEFFICIENT: Range = row(
    "wear_coefficient",
    "kg/(N m)",
    [1e-14, 1e-4, 1e-9],
    None,
    "measured 1e-10 to 1e-8; Table 1's accelerated 1e-6",
);
/// Sleeper spacing L, m.
pub const SLEEPER_SPACING: Range = row(
    "sleeper_spacing",
    "m",
    [0.3, 1.5, 0.6],
    slip("mm typed for m? 600 mm = 0.6 m", 1e3),
    "sleepers 0.5 to 0.75 m apart; slab-track supports up to 1.5 m",
);
/// Rail pad stiffness per rail seat, N/m.
pub const PAD_STIFFNESS: Range = row(
    "pad_stiffness",
    "N/m",
    [5e6, 1e10, 3.5e8],
    slip("MN/m typed for N/m? 300 MN/m = 3e8 N/m", 1e-6),
    "soft pads 2e7 to stiff pads 2e9 N/m",
);
/// Ballast (or substructure) stiffness per rail seat, N/m.
pub const BALLAST_STIFFNESS: Range = row(
    "ballast_stiffness",
    "N/m",
    [1e6, 1e10, 5e7],
    slip("MN/m typed for N/m? 50 MN/m = 5e7 N/m", 1e-6),
    "ballast 2e7 to 2e8 N/m per rail seat; slab up to 1e10",
);
/// Sleeper mass per rail seat, kg.
pub const SLEEPER_MASS: Range = row(
    "sleeper_mass",
    "kg",
    [20.0, 600.0, 140.0],
    slip("t typed for kg? 0.14 t = 140 kg", 1e-3),
    "half a sleeper: timber 40 kg to concrete 160 kg; slab blocks up to 600 kg",
);
/// A loss factor (pad, ballast, rail).
pub const LOSS_FACTOR: Range = row(
    "loss factor",
    "1",
    [0.0, 2.0, 0.25],
    slip("percent typed for a fraction? 25 % = 0.25", 100.0),
    "rail 0.01 to 0.02, pads 0.1 to 0.5, ballast about 1",
);
/// Rail bending stiffness EI, N m^2.
pub const BENDING_STIFFNESS: Range = row(
    "rail.bending_stiffness",
    "N m^2",
    [1e5, 5e7, 6.4e6],
    slip("kN m^2 typed for N m^2? 6400 kN m^2 = 6.4e6 N m^2", 1e-3),
    "rails 30 kg/m (1.3e6) to 75 kg/m (1e7)",
);
/// Rail mass per length rho A, kg/m.
pub const MASS_PER_LENGTH: Range = row(
    "rail.mass_per_length",
    "kg/m",
    [5.0, 200.0, 60.0],
    slip("g/m typed for kg/m? 60000 g/m = 60 kg/m", 1e3),
    "rails 30 to 75 kg/m",
);
/// Rail shear stiffness kappa G A, N.
pub const SHEAR_STIFFNESS: Range = row(
    "rail.shear_stiffness",
    "N",
    [1e7, 1e10, 2.49e8],
    slip("MN typed for N? 249 MN = 2.49e8 N", 1e-6),
    "kappa G A of 30 to 75 kg/m rails, 1e8 to 4e8 N",
);
/// Rail rotary inertia rho I, kg m.
pub const ROTARY_INERTIA: Range = row(
    "rail.rotary_inertia",
    "kg m",
    [1e-3, 5.0, 0.24],
    None,
    "rho I of 30 to 75 kg/m rails, 0.1 to 0.4 kg m",
);
/// |G| of one row of a measured receptance (rail or wheel), m/N.
pub const RECEPTANCE: Range = row(
    "receptance magnitude",
    "m/N",
    [1e-14, 1e-5, 1e-9],
    slip("nm/N typed for m/N? 1 nm/N = 1e-9 m/N", 1e9),
    "rail receptances 1e-10 to 1e-7 m/N; a wheel's at 1 Hz up to 1e-5",
);
/// A pass speed ratio a = V_pass / V.
pub const SPEED_RATIO: Range = row(
    "speed ratio",
    "1",
    [0.05, 5.0, 1.0],
    slip(
        "km/h typed as ratios? a speed ratio is pass speed / mean speed, about 0.1 to 3",
        80.0,
    ),
    "pass speeds from a crawl to several times the mean",
);
/// The observed mean speed of a speed log over the model's mean speed.
pub const OBSERVED_MEAN_RATIO: Range = row(
    "observed mean speed / model mean_speed",
    "1",
    [0.5, 2.0, 1.0],
    slip(
        "m/s under a speed_kmh header? the log's mean is 1/3.6 of the model's speed",
        1.0 / 3.6,
    ),
    "a site's traffic runs near its line speed",
);
/// The length of a generated profile (the track of a simulation), m.
pub const PROFILE_LENGTH: Range = row(
    "profile length",
    "m",
    [0.01, 1e7, 6.0],
    None,
    "the paper's 6 m; the longest line, 9289 km",
);
/// The relative tolerance of a rational fit.
pub const FIT_TOLERANCE: Range = row(
    "fit tolerance",
    "1",
    [1e-12, 0.5, 0.01],
    slip("percent typed for a fraction? 10 % = 0.1", 100.0),
    "below 1e-12 rounding of the data dominates; above 0.5 the fit is no model",
);

/// Distance between consecutive wheels of a train on one rail, m.
pub const WHEEL_SPACING: Range = row(
    "wheel spacing",
    "m",
    [0.8, 40.0, 2.5],
    slip("mm typed for m? 2500 mm = 2.5 m", 1e3),
    "bogie wheelbases 1.8 to 3 m; between the bogies of a car up to about 20 m, of a long coach 30 m",
);

/// Every row, in the order docs/formats.md lists them.
pub const RANGES: [Range; 26] = [
    MEAN_SPEED,
    WHEEL_MASS,
    WHEEL_RADIUS,
    RAIL_CROWN_RADIUS,
    WHEEL_LOAD,
    YOUNGS_MODULUS,
    POISSON_RATIO,
    FRICTION_COEFFICIENT,
    RAIL_DENSITY,
    DAMPING_RATIO,
    WEAR_COEFFICIENT,
    SLEEPER_SPACING,
    PAD_STIFFNESS,
    BALLAST_STIFFNESS,
    SLEEPER_MASS,
    LOSS_FACTOR,
    BENDING_STIFFNESS,
    MASS_PER_LENGTH,
    SHEAR_STIFFNESS,
    ROTARY_INERTIA,
    RECEPTANCE,
    SPEED_RATIO,
    OBSERVED_MEAN_RATIO,
    PROFILE_LENGTH,
    FIT_TOLERANCE,
    WHEEL_SPACING,
];

/// Strict (refuse values outside their range) or allowing (keep them and
/// collect a warning for each), passed where files are validated.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plausibility {
    allow: bool,
    warnings: Vec<String>,
}

impl Plausibility {
    /// Refuses every value outside its range (the default).
    pub fn strict() -> Self {
        Plausibility::default()
    }

    /// Keeps values outside their range, each with a warning.
    pub fn allowing() -> Self {
        Plausibility {
            allow: true,
            warnings: Vec::new(),
        }
    }

    /// [`Plausibility::allowing`] if `allow`, else strict.
    pub fn new(allow: bool) -> Self {
        Plausibility {
            allow,
            warnings: Vec::new(),
        }
    }

    /// Whether values outside their range are kept.
    pub fn allows(&self) -> bool {
        self.allow
    }

    /// The warnings collected so far (`field = value: reason`).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Checks `value` of `field` against `range`: inside, `Ok`; outside,
    /// strict: [`Error::InvalidParameter`] naming the field, the value, the
    /// range and the slip; allowing: `Ok` with a warning. A NaN is outside
    /// every range.
    pub fn check(&mut self, range: &Range, field: &str, value: f64) -> Result<()> {
        if range.contains(value) {
            return Ok(());
        }
        self.refuse(Error::invalid(field, shown(value), range.reason(value)))
    }

    /// `e` as the refusal (strict) or as a warning (allowing).
    pub fn refuse(&mut self, e: Error) -> Result<()> {
        if self.allow {
            self.warnings.push(format!("implausible value kept: {e}"));
            return Ok(());
        }
        let allow = |reason: String| format!("{reason} (if meant: --allow-implausible)");
        Err(match e {
            Error::InvalidParameter {
                field,
                value,
                reason,
            } => Error::invalid(
                field,
                value,
                reason.appended(" (if meant: --allow-implausible)"),
            ),
            Error::Line {
                what,
                line,
                column,
                reason,
            } => Error::at_line(what, line, column, allow(reason)),
            other => other,
        })
    }
}

/// `value` as messages show it: as written for moderate magnitudes, in
/// exponent form (`1e300`, `1e-9`) for very large and very small ones.
pub fn shown(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e7).contains(&a) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// The observed mean speed `observed` (m/s) of a speed log against the
/// model's `model_mean` (m/s), by [`OBSERVED_MEAN_RATIO`]: a log in m/s
/// under a `speed_kmh` header has a mean 1/3.6 of the model's; one in km/h
/// under a `speed_ms` header, 3.6 times.
///
/// # Example
///
/// ```
/// use corrugation::plausible::{Plausibility, check_observed_mean};
///
/// let mut p = Plausibility::strict();
/// assert!(check_observed_mean(&mut p, 21.0, 22.22).is_ok());
/// let e = check_observed_mean(&mut p, 22.0 / 3.6, 22.22).unwrap_err().to_string();
/// assert!(e.contains("speed_kmh header"), "{e}");
/// let e = check_observed_mean(&mut p, 22.0 * 3.6, 22.22).unwrap_err().to_string();
/// assert!(e.contains("speed_ms"), "{e}");
/// ```
pub fn check_observed_mean(p: &mut Plausibility, observed: f64, model_mean: f64) -> Result<()> {
    let ratio = observed / model_mean;
    let r = &OBSERVED_MEAN_RATIO;
    if r.contains(ratio) {
        return Ok(());
    }
    let why = if r.contains(ratio * 3.6) {
        "likely m/s under a speed_kmh header: the log's mean is about 1/3.6 of the model's speed"
    } else if r.contains(ratio / 3.6) {
        "likely km/h under a speed_ms header: the log's mean is about 3.6 times the model's speed"
    } else {
        "the log is not of this site's traffic"
    };
    p.refuse(Error::invalid(
        "observed mean speed",
        format!("{observed:.4} m/s"),
        format!(
            "{ratio:.3} times the model's mean_speed {model_mean} m/s, outside {} to {}: {why}",
            r.low, r.high
        ),
    ))
}
