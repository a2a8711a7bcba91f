//! The speed distribution a growth request names: a family and its
//! spread (`std` or `width95`, eq 30-32), its bounds (`lower`, `mode`,
//! `upper`: a uniform on [lower, upper], a general triangle, a normal
//! truncated to [lower, upper]), or the observed speeds (`speeds_log`,
//! the empirical distribution), checked by one set of rules for every
//! front end.
//!
//! Messages name the request's fields (`std`, `width95`, `lower`, `mode`,
//! `upper`, `dist`, `speeds_log`, `speed_unit`) as typed fields
//! ([`crate::error::Field`], the constants below); the command line maps
//! them to its flags. Speed ratios are pass speed / mean speed (mean 1).

use crate::error::{Field, Message};
use crate::speed::{EmpiricalSpeeds, Family, SpeedDistribution, Spread};
use crate::{Error, ModalModel, message};

/// The request's field of the family ([`DistributionRequest::dist`]).
pub const DIST: Field = Field::named("dist");
/// The field of the standard deviation ([`DistributionRequest::std`]).
pub const STD: Field = Field::named("std");
/// The field of the 95 % width ([`DistributionRequest::width95`]).
pub const WIDTH95: Field = Field::named("width95");
/// The field of the lower bound ([`DistributionRequest::lower`]).
pub const LOWER: Field = Field::named("lower");
/// The field of a triangle's mode ([`DistributionRequest::mode`]).
pub const MODE: Field = Field::named("mode");
/// The field of the upper bound ([`DistributionRequest::upper`]).
pub const UPPER: Field = Field::named("upper");
/// The field of the observed speeds' log.
pub const SPEEDS_LOG: Field = Field::named("speeds_log");
/// The field of the observed speeds' unit.
pub const SPEED_UNIT: Field = Field::named("speed_unit");

use super::SpreadMeasure;
use super::report::GrowthRequest;

/// An observed mean speed farther than this (relative) from the model's
/// mean speed is worth a warning: the model was set up for another speed.
pub const MEAN_SPEED_WARNING: f64 = 0.1;

/// The distribution families a growth request names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DistName {
    /// Every pass at the mean speed (the baseline).
    Constant,
    /// Normal about the mean speed (eq 32).
    Normal,
    /// Uniform about the mean speed (eq 30), or on [lower, upper].
    Uniform,
    /// Symmetric triangle (eq 31), or general on (lower, mode, upper).
    Triangular,
    /// Normal of std `std` about 1 truncated to [lower, upper].
    TruncatedNormal,
    /// The observed speeds themselves.
    Empirical,
}

impl DistName {
    /// Every family, in the order messages list them.
    pub const ALL: [DistName; 6] = [
        DistName::Constant,
        DistName::Normal,
        DistName::Uniform,
        DistName::Triangular,
        DistName::TruncatedNormal,
        DistName::Empirical,
    ];

    /// The name as the command line and the reports write it.
    pub fn name(self) -> &'static str {
        match self {
            DistName::Constant => "constant",
            DistName::Normal => "normal",
            DistName::Uniform => "uniform",
            DistName::Triangular => "triangular",
            DistName::TruncatedNormal => "truncated-normal",
            DistName::Empirical => "empirical",
        }
    }

    /// The symmetric family of the name, if it has one.
    pub fn family(self) -> Option<Family> {
        match self {
            DistName::Constant => Some(Family::Constant),
            DistName::Normal => Some(Family::Normal),
            DistName::Uniform => Some(Family::Uniform),
            DistName::Triangular => Some(Family::Triangular),
            DistName::TruncatedNormal | DistName::Empirical => None,
        }
    }
}

impl std::str::FromStr for DistName {
    type Err = Error;

    /// The family named `s` (as [`DistName::name`] writes it).
    fn from_str(s: &str) -> crate::Result<Self> {
        DistName::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = DistName::ALL.iter().map(|d| d.name()).collect();
                Error::invalid(
                    DIST,
                    format!("{s:?}"),
                    format!("must be one of {}", names.join(", ")),
                )
            })
    }
}

/// A distribution request: the family and the fields given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributionRequest {
    /// The family.
    pub dist: DistName,
    /// Standard deviation of the speed ratio.
    pub std: Option<f64>,
    /// Width of the central interval holding 95 % of passes (speed ratio).
    pub width95: Option<f64>,
    /// Lower bound of the speed ratio.
    pub lower: Option<f64>,
    /// Mode of a general triangle (speed ratio).
    pub mode: Option<f64>,
    /// Upper bound of the speed ratio.
    pub upper: Option<f64>,
    /// Observed speeds (a speed log, its unit, or the speeds themselves)
    /// are given: only `dist = empirical` takes them.
    pub observed: bool,
}

/// Why a request is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum DistributionError {
    /// The fields given do not make a distribution of the family
    /// ([`Error::Refused`]: the message names the fields).
    Request(Error),
    /// A value is refused by the distribution itself (`std = 0.6: ...`,
    /// `lower = -0.1: ...`: the field is the request's).
    Value(Error),
    /// Bounds whose distribution does not have mean speed ratio 1.
    Mean {
        /// The family.
        dist: DistName,
        /// The fields given, in the order std, lower, mode, upper.
        given: Vec<(&'static str, f64)>,
        /// The refusal ([`SpeedDistribution::check_unit_mean`]).
        error: Error,
    },
}

impl std::fmt::Display for DistributionError {
    /// The message with the request's field names (`dist uniform, lower =
    /// 0.8, upper = 1.1: ...` for the mean).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DistributionError::Request(e) | DistributionError::Value(e) => write!(f, "{e}"),
            DistributionError::Mean { dist, given, error } => {
                write!(f, "dist {}", dist.name())?;
                for (k, v) in given {
                    write!(f, ", {k} = {v}")?;
                }
                write!(f, ": {error}")
            }
        }
    }
}

impl std::error::Error for DistributionError {}

impl From<DistributionError> for Error {
    fn from(e: DistributionError) -> Error {
        match e {
            DistributionError::Request(e) | DistributionError::Value(e) => e,
            m @ DistributionError::Mean { .. } => Error::refused(m.to_string()),
        }
    }
}

fn refuse(message: Message) -> DistributionError {
    DistributionError::Request(Error::refused(message))
}

/// The distribution a request names, with what it changes in the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ChosenDistribution {
    /// The distribution of speed ratios.
    pub dist: SpeedDistribution,
    /// The observed mean speed, m/s (empirical only): it replaces the
    /// model's mean speed.
    pub observed_mean_speed: Option<f64>,
    /// The number of observed speeds (empirical only).
    pub speeds_count: Option<usize>,
}

impl ChosenDistribution {
    /// The observed mean's relative difference from `model`'s mean speed,
    /// where it exceeds [`MEAN_SPEED_WARNING`] (worth a warning).
    pub fn mean_speed_warning(&self, model: &ModalModel) -> Option<f64> {
        let rel = self.observed_mean_speed? / model.mean_speed - 1.0;
        (rel.abs() > MEAN_SPEED_WARNING).then_some(rel)
    }

    /// The growth request of this distribution for `model` (named `dist`),
    /// and the model's mean speed replaced by the observed mean (validated:
    /// an observed mean the model cannot take is refused, `mean_speed`).
    pub fn apply(
        &self,
        dist: DistName,
        model: &mut ModalModel,
        damping_scale: f64,
        independent_modes: bool,
    ) -> crate::Result<GrowthRequest> {
        let request = GrowthRequest {
            dist_name: dist.name().to_string(),
            damping_scale,
            independent_modes,
            model_mean_speed: self.observed_mean_speed.map(|_| model.mean_speed),
            speeds_count: self.speeds_count,
        };
        if let Some(mean) = self.observed_mean_speed {
            *model = model.with_mean_speed(mean)?;
        }
        Ok(request)
    }
}

impl DistributionRequest {
    /// A request for `dist` with no field given.
    pub fn new(dist: DistName) -> Self {
        DistributionRequest {
            dist,
            std: None,
            width95: None,
            lower: None,
            mode: None,
            upper: None,
            observed: false,
        }
    }

    fn bounded(&self) -> bool {
        self.lower.is_some() || self.upper.is_some() || self.mode.is_some()
    }

    /// The checks that need no speeds, made before any speed log is read:
    /// observed speeds only with `empirical`, and `empirical` without a
    /// spread or bounds.
    pub fn check(&self) -> Result<(), DistributionError> {
        let name = self.dist.name();
        if self.dist != DistName::Empirical && self.observed {
            return Err(refuse(message![
                SPEEDS_LOG,
                " / ",
                SPEED_UNIT,
                " apply to ",
                DIST,
                " empirical only, not ",
                DIST,
                format!(" {name}")
            ]));
        }
        if self.dist == DistName::Empirical {
            if self.std.is_some() || self.width95.is_some() {
                return Err(refuse(message![
                    DIST,
                    " empirical takes its spread from ",
                    SPEEDS_LOG,
                    "; drop ",
                    STD,
                    " / ",
                    WIDTH95
                ]));
            }
            if self.bounded() {
                return Err(refuse(message![
                    DIST,
                    " empirical takes its speeds from ",
                    SPEEDS_LOG,
                    "; drop ",
                    LOWER,
                    " / ",
                    MODE,
                    " / ",
                    UPPER
                ]));
            }
        }
        Ok(())
    }

    /// The distribution of a family other than `empirical` (see
    /// [`DistributionRequest::empirical`]).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::growth::request::{DistName, DistributionRequest};
    ///
    /// let r = DistributionRequest { lower: Some(0.9), upper: Some(1.1), ..DistributionRequest::new(DistName::Uniform) };
    /// let d = r.distribution().unwrap();
    /// // a uniform on [0.9, 1.1] has std 0.2 / sqrt 12 (eq 30)
    /// assert!((d.std() - 0.2 / 12f64.sqrt()).abs() < 1e-15);
    /// let r = DistributionRequest { std: Some(0.1), ..r };
    /// assert_eq!(r.distribution().unwrap_err().to_string(), "dist uniform with bounds takes only lower and upper");
    /// ```
    pub fn distribution(&self) -> Result<SpeedDistribution, DistributionError> {
        self.check()?;
        match self.dist {
            DistName::Empirical => Err(refuse(message![
                DIST,
                " empirical needs the observed speeds (",
                SPEEDS_LOG,
                ")"
            ])),
            d if self.bounded() => self.bounded_distribution(d),
            DistName::TruncatedNormal => Err(refuse(message![
                DIST,
                " truncated-normal needs ",
                STD,
                ", ",
                LOWER,
                " and ",
                UPPER
            ])),
            d => self.symmetric(d),
        }
    }

    /// The empirical distribution of the observed `speeds` (m/s, each
    /// above 0): ratios to their mean, which replaces the model's mean
    /// speed. A refused speed is [`DistributionError::Value`]
    /// (`speeds[2] = -3: must be > 0`); the front end names the log.
    pub fn empirical(&self, speeds: &[f64]) -> Result<ChosenDistribution, DistributionError> {
        self.check()?;
        let observed: EmpiricalSpeeds =
            SpeedDistribution::empirical_from_speeds(speeds).map_err(DistributionError::Value)?;
        Ok(ChosenDistribution {
            dist: observed.distribution(),
            observed_mean_speed: Some(observed.mean_speed),
            speeds_count: Some(speeds.len()),
        })
    }

    /// A symmetric distribution about 1 from `std` or `width95`.
    fn symmetric(&self, d: DistName) -> Result<SpeedDistribution, DistributionError> {
        let name = d.name();
        let Some(family) = d.family() else {
            return Err(refuse(message![
                DIST,
                format!(" {name}: not a symmetric family")
            ]));
        };
        let spread = match (self.std, self.width95) {
            (Some(s), None) => Spread::Std(s),
            (None, Some(w)) => Spread::Width95(w),
            (None, None) if d == DistName::Constant => Spread::Std(0.0),
            (None, None) => {
                return Err(refuse(message![
                    DIST,
                    format!(" {name}: give "),
                    STD,
                    " S or ",
                    WIDTH95,
                    " W"
                ]));
            }
            (Some(_), Some(_)) => {
                return Err(refuse(message!["give one of ", STD, " and ", WIDTH95]));
            }
        };
        if d == DistName::Constant && !matches!(spread, Spread::Std(0.0) | Spread::Width95(0.0)) {
            return Err(refuse(message![
                DIST,
                " constant has no spread; drop ",
                STD,
                " / ",
                WIDTH95
            ]));
        }
        SpeedDistribution::symmetric(family, spread).map_err(DistributionError::Value)
    }

    /// A distribution given by its bounds: uniform [lower, upper], general
    /// triangle (lower, mode, upper), or a normal of std `std` about 1
    /// truncated to [lower, upper]; its mean must be 1
    /// ([`SpeedDistribution::check_unit_mean`]).
    fn bounded_distribution(&self, d: DistName) -> Result<SpeedDistribution, DistributionError> {
        let name = d.name();
        let need = |v: Option<f64>, key: Field| {
            v.ok_or_else(|| refuse(message![DIST, format!(" {name} with bounds needs "), key]))
        };
        let spread = self.std.is_some() || self.width95.is_some();
        let dist = match d {
            DistName::Uniform => {
                if self.mode.is_some() || spread {
                    return Err(refuse(message![
                        DIST,
                        " uniform with bounds takes only ",
                        LOWER,
                        " and ",
                        UPPER
                    ]));
                }
                SpeedDistribution::Uniform {
                    lower: need(self.lower, LOWER)?,
                    upper: need(self.upper, UPPER)?,
                }
            }
            DistName::Triangular => {
                if spread {
                    return Err(refuse(message![
                        DIST,
                        " triangular with bounds takes ",
                        LOWER,
                        ", ",
                        MODE,
                        " and ",
                        UPPER,
                        ", not a spread"
                    ]));
                }
                SpeedDistribution::Triangular {
                    lower: need(self.lower, LOWER)?,
                    mode: need(self.mode, MODE)?,
                    upper: need(self.upper, UPPER)?,
                }
            }
            DistName::TruncatedNormal => {
                if self.mode.is_some() || self.width95.is_some() {
                    return Err(refuse(message![
                        DIST,
                        " truncated-normal takes ",
                        STD,
                        ", ",
                        LOWER,
                        " and ",
                        UPPER
                    ]));
                }
                SpeedDistribution::TruncatedNormal {
                    center: 1.0,
                    std: need(self.std, STD)?,
                    lower: need(self.lower, LOWER)?,
                    upper: need(self.upper, UPPER)?,
                }
            }
            _ => {
                return Err(refuse(message![
                    LOWER,
                    " / ",
                    MODE,
                    " / ",
                    UPPER,
                    " apply to ",
                    DIST,
                    format!(" uniform, triangular or truncated-normal, not {name}")
                ]));
            }
        };
        self.checked_bounded(d, dist)
    }

    /// A bounded distribution `dist` (named `d`) once its values are valid
    /// and its mean is 1.
    fn checked_bounded(
        &self,
        d: DistName,
        dist: SpeedDistribution,
    ) -> Result<SpeedDistribution, DistributionError> {
        dist.validate().map_err(DistributionError::Value)?;
        dist.check_unit_mean()
            .map_err(|error| DistributionError::Mean {
                dist: d,
                given: self.given_bounds(),
                error,
            })?;
        Ok(dist)
    }

    /// The bound fields given (std, lower, mode, upper), for messages.
    fn given_bounds(&self) -> Vec<(&'static str, f64)> {
        [
            ("std", self.std),
            ("lower", self.lower),
            ("mode", self.mode),
            ("upper", self.upper),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }
}

/// The largest standard deviation of a sweep (the command line's `--std-max`).
pub const STD_MAX: Field = Field::named("std_max");
/// The largest variance of a sweep.
pub const VARIANCE_MAX: Field = Field::named("variance_max");
/// The largest 95 % width of a sweep.
pub const WIDTH95_MAX: Field = Field::named("width95_max");
/// The number of points of a sweep (both ends included).
pub const POINTS: Field = Field::named("points");

/// The abscissa of a sweep as a front end asks for it: one of
/// [`STD_MAX`], [`VARIANCE_MAX`] and [`WIDTH95_MAX`], and the [`POINTS`]
/// from 0 to it; what the points cannot show is refused naming the fields
/// (the one checker of the command line's `sweep` and Python's `sweep`).
///
/// # Example
///
/// ```
/// use corrugation::growth::request::SweepRange;
/// use corrugation::speed::Family;
/// let r = SweepRange::new(Some(0.1), None, None, 41).unwrap();
/// assert_eq!((r.field().as_str(), r.max(), r.points()), ("std_max", 0.1, 41));
/// r.check_ends(Family::Normal).unwrap();
/// let e = SweepRange::new(Some(0.1), None, None, 1).unwrap_err().to_string();
/// assert!(e.starts_with("points 1 with std_max 0.1: one point is the spread 0"), "{e}");
/// let e = SweepRange::new(Some(1e-6), None, None, 1001).unwrap();
/// let e = e.check_ends(Family::Normal).unwrap_err().to_string();
/// assert!(e.contains("the first point above 0 (9.999999999999999e-10) is refused"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRange {
    measure: SpreadMeasure,
    max: f64,
    points: usize,
    field: Field,
}

impl SweepRange {
    /// The range of the one maximum given, over `points` points; refuses
    /// none or several maxima, a maximum that is not finite and >= 0, 0 or
    /// 1 point, and a maximum of 0 (every point would be constant speed).
    pub fn new(
        std_max: Option<f64>,
        variance_max: Option<f64>,
        width95_max: Option<f64>,
        points: usize,
    ) -> crate::Result<SweepRange> {
        let (measure, max, field) = match (std_max, variance_max, width95_max) {
            (Some(s), None, None) => (SpreadMeasure::Std, s, STD_MAX),
            (None, Some(v), None) => (SpreadMeasure::Variance, v, VARIANCE_MAX),
            (None, None, Some(w)) => (SpreadMeasure::Width95, w, WIDTH95_MAX),
            _ => {
                return Err(Error::refused(crate::message![
                    "give exactly one of ",
                    STD_MAX,
                    ", ",
                    VARIANCE_MAX,
                    ", ",
                    WIDTH95_MAX
                ]));
            }
        };
        if !(max.is_finite() && max >= 0.0) {
            return Err(Error::invalid(field, max, "must be a finite number >= 0"));
        }
        let baseline = crate::message![" (the growth with ", DIST, " constant is the baseline)"];
        let refused = |m: crate::error::Message| {
            let mut pieces = m.pieces().to_vec();
            pieces.extend(baseline.pieces().iter().cloned());
            Err(Error::refused(crate::error::Message::from_pieces(pieces)))
        };
        match points {
            0 => return Err(Error::invalid(POINTS, 0, "at least one point is needed")),
            1 => {
                return refused(crate::message![
                    POINTS,
                    " 1 with ",
                    field.clone(),
                    format!(" {max}: one point is the spread 0 (constant speed) only and "),
                    field.clone(),
                    " would be ignored; give ",
                    POINTS,
                    " >= 2"
                ]);
            }
            _ => {}
        }
        if max == 0.0 {
            return refused(crate::message![
                field.clone(),
                " = 0 with ",
                POINTS,
                format!(" {points}: every point is the spread 0 (constant speed); give "),
                field.clone(),
                " > 0"
            ]);
        }
        Ok(SweepRange {
            measure,
            max,
            points,
            field,
        })
    }

    /// Refuses the range where `family` refuses its last point or its first
    /// point above 0 (too wide for the family, or a first step too small to
    /// resolve), before the work.
    pub fn check_ends(&self, family: Family) -> crate::Result<()> {
        let step = self.max / (self.points - 1) as f64;
        for (which, v) in [("last point", self.max), ("first point above 0", step)] {
            if let Err(e) = super::sweep::sweep_distributions(family, self.measure, &[v]) {
                return Err(Error::refused(crate::message![
                    self.field.clone(),
                    format!(" = {:?} with ", self.max),
                    POINTS,
                    format!(" {}: the {which} ({v:?}) is refused: {e}", self.points)
                ]));
            }
        }
        Ok(())
    }

    /// The measure of the abscissa.
    pub fn measure(&self) -> SpreadMeasure {
        self.measure
    }

    /// The largest value, in the measure's unit.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// The number of points, both ends included (at least 2).
    pub fn points(&self) -> usize {
        self.points
    }

    /// The field that gave the maximum.
    pub fn field(&self) -> &Field {
        &self.field
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(dist: DistName) -> DistributionRequest {
        DistributionRequest::new(dist)
    }

    #[test]
    fn a_triangle_on_bounds_has_the_closed_form_std() {
        // (a^2 + b^2 + c^2 - ab - ac - bc) / 18 (eq 31) for (0.85, 1.0, 1.15)
        let r = DistributionRequest {
            lower: Some(0.85),
            mode: Some(1.0),
            upper: Some(1.15),
            ..req(DistName::Triangular)
        };
        let d = r.distribution().unwrap();
        let (a, c, b) = (0.85f64, 1.0f64, 1.15f64);
        let var = (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0;
        assert!((d.std() - var.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn refusals_name_the_fields() {
        let e = |r: DistributionRequest| r.distribution().unwrap_err().to_string();
        assert_eq!(
            e(req(DistName::Normal)),
            "dist normal: give std S or width95 W"
        );
        assert_eq!(
            e(DistributionRequest {
                std: Some(0.1),
                width95: Some(0.2),
                ..req(DistName::Normal)
            }),
            "give one of std and width95"
        );
        assert_eq!(
            e(DistributionRequest {
                observed: true,
                ..req(DistName::Normal)
            }),
            "speeds_log / speed_unit apply to dist empirical only, not dist normal"
        );
        assert_eq!(
            e(DistributionRequest {
                lower: Some(0.8),
                upper: Some(1.1),
                ..req(DistName::Uniform)
            })
            .split(':')
            .next()
            .unwrap(),
            "dist uniform, lower = 0.8, upper = 1.1"
        );
        let v = DistributionRequest {
            std: Some(-1.0),
            ..req(DistName::Normal)
        }
        .distribution();
        assert!(matches!(v, Err(DistributionError::Value(_))));
    }

    #[test]
    fn empirical_speeds_replace_the_mean() {
        let r = DistributionRequest {
            observed: true,
            ..req(DistName::Empirical)
        };
        let c = r.empirical(&[18.0, 20.0, 22.0]).unwrap();
        assert_eq!(c.observed_mean_speed, Some(20.0));
        let mut m = crate::physical::table1_model();
        let before = m.mean_speed;
        let g = c.apply(DistName::Empirical, &mut m, 1.0, false).unwrap();
        assert_eq!((g.model_mean_speed, m.mean_speed), (Some(before), 20.0));
        let e = r.empirical(&[20.0, -3.0]).unwrap_err().to_string();
        assert!(e.starts_with("speeds[2] = -3"), "{e}");
    }
}
