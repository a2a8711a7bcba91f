//! Pass-speed distributions, eq (30)-(32) and (37): the speed ratio x of a
//! pass (pass speed / mean speed V) as a random variable.
//!
//! Symmetric distributions about 1 can be set by their standard deviation
//! (to match variances, figs 8-9) or by the width of the central interval
//! holding 95 % of passes (figs 10-11):
//!
//! | distribution | variance | 95 % width |
//! |---|---|---|
//! | normal, std s | s^2 | 2 z_0.975 s = 3.920 s |
//! | uniform on [c1, c2] (eq 30) | (c2 - c1)^2 / 12 | 0.95 (c2 - c1) = 3.291 s |
//! | symmetric triangle, half-width h (eq 31) | h^2 / 6 | 2 h (1 - sqrt(0.05)) = 3.804 s |
//!
//! Sampling is by the inverse CDF from one uniform draw per pass, so a
//! seeded stream gives the same speeds on any machine and thread count.

use rand::Rng;
use rand::RngExt;
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

use crate::error::{Error, Result, require_finite, require_positive};

/// z_0.975, the standard normal quantile bounding the central 95 %.
pub const Z975: f64 = 1.959_963_984_540_054;

/// The largest normal standard deviation accepted: beyond it a normal speed
/// ratio is negative with probability > 3e-7 (use a truncated normal).
pub const MAX_NORMAL_STD: f64 = 0.2;

/// The smallest standard deviation of a normal (plain or truncated) speed
/// ratio: below it the growth quadrature cannot resolve the distribution
/// against the resonances, and a spread this small is constant speed
/// (std 0) to within 1e-8 relative in G_r (docs/hardening-growth.md).
pub const MIN_NORMAL_STD: f64 = 1e-8;

/// The largest standard deviation of a truncated normal against the width
/// of its bounds: beyond it the truncated normal is the uniform on its
/// bounds to about 1e-7 and its moments lose their digits.
pub const MAX_TRUNCATION_STD_RATIO: f64 = 1e3;

/// The least probability of the parent normal on the bounds of a truncated
/// normal: with less, its moments cannot be evaluated.
pub const MIN_TRUNCATION_MASS: f64 = 1e-9;

/// Relative tolerance of the mean speed ratio 1 in
/// [`SpeedDistribution::check_unit_mean`]: |mean - 1| <= 1e-9.
pub const MEAN_TOLERANCE: f64 = 1e-9;

/// A distribution of pass-speed ratios x (mean speed ratio 1 unless stated).
///
/// # Example
///
/// The uniform on [0.9, 1.1] of eq (30): mean 1, variance
/// (c2 - c1)^2 / 12 = 3.333e-3 (eq 37), 95 % of passes within a width 0.19.
///
/// ```
/// use corrugation::speed::SpeedDistribution;
///
/// let u = SpeedDistribution::Uniform { lower: 0.9, upper: 1.1 };
/// assert!((u.mean() - 1.0).abs() < 1e-15);
/// assert!((u.variance() - 0.2f64.powi(2) / 12.0).abs() < 1e-15);
/// assert!((u.width95() - 0.19).abs() < 1e-12);
/// assert!((u.pdf(1.05).unwrap() - 5.0).abs() < 1e-12);
/// assert!((u.cdf(0.95) - 0.25).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedDistribution {
    /// Every pass at the mean speed, x = 1 (the baseline).
    Constant,
    /// Normal with mean 1 and standard deviation `std`, eq (32).
    Normal {
        /// sigma, standard deviation of the speed ratio.
        std: f64,
    },
    /// Normal N(center, std^2) truncated to [lower, upper].
    TruncatedNormal {
        /// mu of the parent normal.
        center: f64,
        /// sigma of the parent normal.
        std: f64,
        /// Lower bound of the speed ratio.
        lower: f64,
        /// Upper bound of the speed ratio.
        upper: f64,
    },
    /// Uniform on [lower, upper], eq (30) with c1 = lower, c2 = upper.
    Uniform {
        /// c1.
        lower: f64,
        /// c2.
        upper: f64,
    },
    /// Triangular with lower bound a, mode c, upper bound b, eq (31).
    Triangular {
        /// a.
        lower: f64,
        /// c.
        mode: f64,
        /// b.
        upper: f64,
    },
    /// The observed speed ratios themselves, each with equal weight.
    Empirical {
        /// Observed speed ratios (> 0), normally scaled to mean 1.
        ratios: Vec<f64>,
    },
}

/// The family of a symmetric distribution about 1 (the CLI's `--dist`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// No spread.
    Constant,
    /// Normal.
    Normal,
    /// Uniform.
    Uniform,
    /// Symmetric triangle.
    Triangular,
}

/// How the spread of a symmetric distribution is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// Standard deviation of the speed ratio (eq 37: sqrt of the variance).
    Std(f64),
    /// Width of the central interval holding 95 % of passes.
    Width95(f64),
}

/// Observed speeds as speed ratios about their mean (see
/// [`SpeedDistribution::empirical_from_speeds`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EmpiricalSpeeds {
    /// Each speed over the mean speed (their mean is 1).
    pub ratios: Vec<f64>,
    /// The mean speed, in the unit of the speeds given.
    pub mean_speed: f64,
}

impl EmpiricalSpeeds {
    /// The empirical distribution of the ratios,
    /// [`SpeedDistribution::Empirical`].
    pub fn distribution(&self) -> SpeedDistribution {
        SpeedDistribution::Empirical {
            ratios: self.ratios.clone(),
        }
    }
}

impl SpeedDistribution {
    /// A symmetric distribution about 1 of the given family and spread.
    /// A zero spread gives [`SpeedDistribution::Constant`].
    ///
    /// # Example
    ///
    /// A uniform of std 5 % is 1 -+ sqrt(3) 0.05; its 95 % width is 95 % of
    /// its full width.
    ///
    /// ```
    /// use corrugation::speed::{Family, SpeedDistribution, Spread};
    ///
    /// let u = SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.05))?;
    /// let half = 3f64.sqrt() * 0.05;
    /// assert_eq!(u, SpeedDistribution::Uniform { lower: 1.0 - half, upper: 1.0 + half });
    /// assert!((u.std() - 0.05).abs() < 1e-15);
    /// assert!((u.width95() - 0.95 * 2.0 * half).abs() < 1e-12);
    /// let c = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.0))?;
    /// assert_eq!(c, SpeedDistribution::Constant);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn symmetric(family: Family, spread: Spread) -> Result<Self> {
        let (name, v) = match spread {
            Spread::Std(s) => ("std", s),
            Spread::Width95(w) => ("width95", w),
        };
        require_finite(name, v)?;
        if v < 0.0 {
            return Err(Error::invalid(name, v, "must be >= 0"));
        }
        if v == 0.0 || family == Family::Constant {
            return Ok(SpeedDistribution::Constant);
        }
        let std = match (family, spread) {
            (_, Spread::Std(s)) => s,
            (Family::Normal, Spread::Width95(w)) => w / (2.0 * Z975),
            (Family::Uniform, Spread::Width95(w)) => w / 0.95 / 12f64.sqrt(),
            (Family::Triangular, Spread::Width95(w)) => {
                w / (2.0 * (1.0 - 0.05f64.sqrt())) / 6f64.sqrt()
            }
            (Family::Constant, _) => unreachable!("handled above"),
        };
        check_symmetric_spread(family, name, v, std)?;
        let d = match family {
            Family::Normal => SpeedDistribution::Normal { std },
            Family::Uniform => {
                let h = 3f64.sqrt() * std;
                SpeedDistribution::Uniform {
                    lower: 1.0 - h,
                    upper: 1.0 + h,
                }
            }
            Family::Triangular => {
                let h = 6f64.sqrt() * std;
                SpeedDistribution::Triangular {
                    lower: 1.0 - h,
                    mode: 1.0,
                    upper: 1.0 + h,
                }
            }
            Family::Constant => unreachable!("handled above"),
        };
        d.validate()?;
        Ok(d)
    }

    /// Empirical distribution of observed speeds (any unit), scaled by their
    /// mean so that the mean speed ratio is exactly 1: the ratios and the
    /// mean speed (in the input's unit). Every speed must be finite and > 0.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::speed::SpeedDistribution;
    /// let e = SpeedDistribution::empirical_from_speeds(&[70.0, 80.0, 90.0]).unwrap();
    /// assert_eq!(e.mean_speed, 80.0);
    /// assert_eq!(e.ratios, vec![0.875, 1.0, 1.125]);
    /// assert!((e.distribution().mean() - 1.0).abs() < 1e-15);
    /// ```
    pub fn empirical_from_speeds(speeds: &[f64]) -> Result<EmpiricalSpeeds> {
        if speeds.is_empty() {
            return Err(Error::invalid("speeds", "[]", "no observed speeds"));
        }
        for (k, &v) in speeds.iter().enumerate() {
            require_positive(&format!("speeds[{}]", k + 1), v)?;
        }
        let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
        let ratios = speeds.iter().map(|v| v / mean).collect();
        Ok(EmpiricalSpeeds {
            ratios,
            mean_speed: mean,
        })
    }

    /// Checks the parameters: bounds ordered, all speed ratios > 0.
    pub fn validate(&self) -> Result<()> {
        match self {
            SpeedDistribution::Constant => Ok(()),
            SpeedDistribution::Normal { std } => {
                require_positive("std", *std)?;
                require_resolvable_std(*std)?;
                if *std > MAX_NORMAL_STD {
                    return Err(Error::invalid(
                        "std",
                        std,
                        format!(
                            "a normal speed ratio with std > {MAX_NORMAL_STD} has non-negligible probability of a speed <= 0; use a truncated normal"
                        ),
                    ));
                }
                Ok(())
            }
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                require_positive("center", *center)?;
                require_positive("std", *std)?;
                require_resolvable_std(*std)?;
                require_positive("lower", *lower)?;
                require_finite("upper", *upper)?;
                if upper <= lower {
                    return Err(Error::invalid("upper", upper, "must be > lower"));
                }
                check_truncation(*center, *std, *lower, *upper)
            }
            SpeedDistribution::Uniform { lower, upper } => {
                require_positive("lower", *lower)?;
                require_finite("upper", *upper)?;
                if upper <= lower {
                    return Err(Error::invalid("upper", upper, "must be > lower"));
                }
                Ok(())
            }
            SpeedDistribution::Triangular { lower, mode, upper } => {
                require_positive("lower", *lower)?;
                require_finite("mode", *mode)?;
                require_finite("upper", *upper)?;
                if !(lower <= mode && mode <= upper && lower < upper) {
                    return Err(Error::invalid(
                        "mode",
                        mode,
                        format!(
                            "need lower <= mode <= upper and lower < upper (lower {lower}, upper {upper})"
                        ),
                    ));
                }
                Ok(())
            }
            SpeedDistribution::Empirical { ratios } => {
                if ratios.is_empty() {
                    return Err(Error::invalid("ratios", "[]", "no observed speeds"));
                }
                for (k, &v) in ratios.iter().enumerate() {
                    require_positive(&format!("ratios[{}]", k + 1), v)?;
                }
                Ok(())
            }
        }
    }

    /// Checks that the mean speed ratio is 1 within [`MEAN_TOLERANCE`]
    /// (relative): speed ratios are pass speed over mean speed, so their
    /// mean is 1 by definition. The constructors from a spread
    /// ([`SpeedDistribution::symmetric`]) and from observed speeds
    /// ([`SpeedDistribution::empirical_from_speeds`]) always give mean 1;
    /// this is the check for a distribution given by its bounds (the
    /// command line's `--lower`, `--mode`, `--upper`). The refusal names
    /// the mean it has and bounds that would give mean 1.
    ///
    /// It is not part of [`SpeedDistribution::validate`]: the library drives
    /// distributions of another mean on purpose (the timetable form of
    /// `optimize` rescales them so that E[1/x] = 1).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::speed::SpeedDistribution;
    ///
    /// let t = SpeedDistribution::Triangular { lower: 0.9, mode: 1.2, upper: 1.3 };
    /// let e = t.check_unit_mean().unwrap_err().to_string();
    /// assert!(e.contains("1.1333") && e.contains("shift"), "{e}");
    /// let ok = SpeedDistribution::Triangular { lower: 0.85, mode: 1.05, upper: 1.1 };
    /// assert!(ok.check_unit_mean().is_ok());
    /// ```
    pub fn check_unit_mean(&self) -> Result<()> {
        self.validate()?;
        let mean = match self {
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => truncated_mean(*center, *std, *lower, *upper),
            other => other.mean(),
        };
        if (mean - 1.0).abs() <= MEAN_TOLERANCE {
            return Ok(());
        }
        let (field, fixes) = match self {
            SpeedDistribution::Uniform { lower, upper } => (
                "mean speed ratio (lower + upper) / 2",
                uniform_fixes(*lower, *upper),
            ),
            SpeedDistribution::Triangular { lower, mode, upper } => (
                "mean speed ratio (lower + mode + upper) / 3",
                triangular_fixes(*lower, *mode, *upper, mean),
            ),
            SpeedDistribution::TruncatedNormal { lower, upper, .. } => (
                "mean speed ratio of the truncated normal",
                uniform_fixes(*lower, *upper),
            ),
            _ => ("mean speed ratio", Vec::new()),
        };
        let mut reason = format!(
            "speed ratios (pass speed / mean speed) have mean 1 by definition (within {MEAN_TOLERANCE:e})"
        );
        if let SpeedDistribution::Triangular { lower, upper, .. } = self {
            let c = 3.0 - lower - upper;
            if !(*lower..=*upper).contains(&c) {
                reason.push_str(&format!(
                    "; no mode between lower {lower} and upper {upper} gives mean 1 (it would be 3 - lower - upper = {})",
                    short(c)
                ));
            }
        }
        if !fixes.is_empty() {
            reason.push_str(&format!("; mean 1 with {}", fixes.join(", or ")));
        }
        Err(Error::invalid(field, short(mean), reason))
    }

    /// The support [lo, hi] (infinite for the normal).
    pub fn support(&self) -> (f64, f64) {
        match self {
            SpeedDistribution::Constant => (1.0, 1.0),
            SpeedDistribution::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            SpeedDistribution::TruncatedNormal { lower, upper, .. }
            | SpeedDistribution::Uniform { lower, upper }
            | SpeedDistribution::Triangular { lower, upper, .. } => (*lower, *upper),
            SpeedDistribution::Empirical { ratios } => ratios
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                }),
        }
    }

    /// Mean speed ratio `E[x]`.
    pub fn mean(&self) -> f64 {
        match self {
            SpeedDistribution::Constant | SpeedDistribution::Normal { .. } => 1.0,
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                let t = Truncation::new(*center, *std, *lower, *upper);
                center + std * (phi_pdf(t.alpha) - phi_pdf(t.beta)) / t.mass()
            }
            SpeedDistribution::Uniform { lower, upper } => 0.5 * (lower + upper),
            SpeedDistribution::Triangular { lower, mode, upper } => (lower + mode + upper) / 3.0,
            SpeedDistribution::Empirical { ratios } => {
                ratios.iter().sum::<f64>() / ratios.len() as f64
            }
        }
    }

    /// Variance of the speed ratio, eq (37).
    pub fn variance(&self) -> f64 {
        match self {
            SpeedDistribution::Constant => 0.0,
            SpeedDistribution::Normal { std } => std * std,
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                let t = Truncation::new(*center, *std, *lower, *upper);
                let (al, be, z) = (t.alpha, t.beta, t.mass());
                let (pa, pb) = (phi_pdf(al), phi_pdf(be));
                let t1 = (al * pa - be * pb) / z;
                let t2 = (pa - pb) / z;
                std * std * (1.0 + t1 - t2 * t2)
            }
            SpeedDistribution::Uniform { lower, upper } => (upper - lower).powi(2) / 12.0,
            SpeedDistribution::Triangular {
                lower: a,
                mode: c,
                upper: b,
            } => (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0,
            SpeedDistribution::Empirical { ratios } => {
                let m = self.mean();
                ratios.iter().map(|x| (x - m).powi(2)).sum::<f64>() / ratios.len() as f64
            }
        }
    }

    /// Standard deviation of the speed ratio.
    pub fn std(&self) -> f64 {
        self.variance().sqrt()
    }

    /// Width of the central interval holding 95 % of passes,
    /// quantile(0.975) - quantile(0.025) (exactly 0 at constant speed).
    pub fn width95(&self) -> f64 {
        self.quantile(0.975) - self.quantile(0.025)
    }

    /// Probability density p(x) (eq 30-32); `None` for the atomic
    /// distributions (constant, empirical).
    pub fn pdf(&self, x: f64) -> Option<f64> {
        Some(match self {
            SpeedDistribution::Constant | SpeedDistribution::Empirical { .. } => return None,
            SpeedDistribution::Normal { std } => phi_pdf((x - 1.0) / std) / std,
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                if x < *lower || x > *upper {
                    0.0
                } else {
                    let t = Truncation::new(*center, *std, *lower, *upper);
                    phi_pdf((x - center) / std) / (std * t.mass())
                }
            }
            SpeedDistribution::Uniform { lower, upper } => {
                if x < *lower || x > *upper {
                    0.0
                } else {
                    1.0 / (upper - lower)
                }
            }
            SpeedDistribution::Triangular {
                lower: a,
                mode: c,
                upper: b,
            } => {
                if x < *a || x > *b {
                    0.0
                } else if x <= *c {
                    if c == a {
                        2.0 / (b - a)
                    } else {
                        2.0 * (x - a) / ((b - a) * (c - a))
                    }
                } else if b == c {
                    2.0 / (b - a)
                } else {
                    2.0 * (b - x) / ((b - a) * (b - c))
                }
            }
        })
    }

    /// Cumulative distribution P(X <= x).
    pub fn cdf(&self, x: f64) -> f64 {
        match self {
            SpeedDistribution::Constant => {
                if x >= 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
            SpeedDistribution::Normal { std } => phi_cdf((x - 1.0) / std),
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                let t = Truncation::new(*center, *std, *lower, *upper);
                ((phi_cdf((x.clamp(*lower, *upper) - center) / std) - t.cdf_lower) / t.mass())
                    .clamp(0.0, 1.0)
            }
            SpeedDistribution::Uniform { lower, upper } => {
                ((x - lower) / (upper - lower)).clamp(0.0, 1.0)
            }
            SpeedDistribution::Triangular {
                lower: a,
                mode: c,
                upper: b,
            } => {
                if x <= *a {
                    0.0
                } else if x >= *b {
                    1.0
                } else if x <= *c {
                    (x - a).powi(2) / ((b - a) * (c - a))
                } else {
                    1.0 - (b - x).powi(2) / ((b - a) * (b - c))
                }
            }
            SpeedDistribution::Empirical { ratios } => {
                ratios.iter().filter(|&&r| r <= x).count() as f64 / ratios.len() as f64
            }
        }
    }

    /// Quantile function (inverse CDF) at probability `p` in (0, 1).
    pub fn quantile(&self, p: f64) -> f64 {
        let p = p.clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
        match self {
            SpeedDistribution::Constant => 1.0,
            SpeedDistribution::Normal { std } => 1.0 + std * phi_quantile(p),
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                let t = Truncation::new(*center, *std, *lower, *upper);
                (center + std * phi_quantile(t.cdf_lower + p * t.mass())).clamp(*lower, *upper)
            }
            SpeedDistribution::Uniform { lower, upper } => lower + p * (upper - lower),
            SpeedDistribution::Triangular {
                lower: a,
                mode: c,
                upper: b,
            } => {
                let fc = (c - a) / (b - a);
                if p <= fc {
                    a + (p * (b - a) * (c - a)).sqrt()
                } else {
                    b - ((1.0 - p) * (b - a) * (b - c)).sqrt()
                }
            }
            SpeedDistribution::Empirical { ratios } => {
                let mut v = ratios.clone();
                v.sort_by(f64::total_cmp);
                let k = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
                v[k - 1]
            }
        }
    }

    /// Draws one speed ratio from `rng` by the inverse CDF of one uniform
    /// in the open interval (0, 1); the empirical distribution draws one of
    /// the observed ratios with equal probability.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u = open_unit(rng);
        match self {
            SpeedDistribution::Empirical { ratios } => {
                let k = ((u * ratios.len() as f64) as usize).min(ratios.len() - 1);
                ratios[k]
            }
            _ => self.quantile(u),
        }
    }

    /// Draws `count` speed ratios in order.
    pub fn sample_n<R: Rng + ?Sized>(&self, rng: &mut R, count: usize) -> Vec<f64> {
        (0..count).map(|_| self.sample(rng)).collect()
    }
}

/// `x` rounded to 12 significant digits, in its shortest form (0.85, not
/// 0.8500000000000001): close enough to copy into a command (12 digits are
/// far inside [`MEAN_TOLERANCE`]).
fn short(x: f64) -> String {
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    format!("{rounded:?}")
}

/// Refuses a symmetric spread whose distribution leaves the admissible
/// speed ratios, in terms of the spread as given (`name` = `v`; `std` is
/// its standard deviation): a uniform or a triangle reaching a speed <= 0,
/// a normal wider than [`MAX_NORMAL_STD`].
fn check_symmetric_spread(family: Family, name: &str, v: f64, std: f64) -> Result<()> {
    // Half-width per std: sqrt(3) (uniform), sqrt(6) (triangle); the spread
    // `name` per std (1 for std, the 95 % width per std otherwise).
    let per_std = v / std;
    let (label, limit_std, what) = match family {
        Family::Uniform => ("uniform", 1.0 / 3f64.sqrt(), "reaches down to"),
        Family::Triangular => ("triangle", 1.0 / 6f64.sqrt(), "reaches down to"),
        Family::Normal => ("normal", MAX_NORMAL_STD, ""),
        Family::Constant => return Ok(()),
    };
    let limit = limit_std * per_std;
    if family == Family::Normal {
        if std > MAX_NORMAL_STD {
            return Err(Error::invalid(
                name,
                format!("{v:?}"),
                format!(
                    "a normal speed ratio of {name} {v:?}{} is at or below standstill with probability {:.1e}; the largest {name} of a normal is {}; for more use a truncated normal or a uniform",
                    if name == "std" {
                        String::new()
                    } else {
                        format!(" (std {})", short(std))
                    },
                    phi_cdf(-1.0 / std),
                    short(limit)
                ),
            ));
        }
        return Ok(());
    }
    if std >= limit_std {
        let h = if family == Family::Uniform {
            3f64.sqrt() * std
        } else {
            6f64.sqrt() * std
        };
        return Err(Error::invalid(
            name,
            format!("{v:?}"),
            format!(
                "a {label} of {name} {v:?} about 1 {what} the speed ratio 1 - {} = {}, a speed <= 0; a {label} needs {name} < {}",
                short(h),
                short(1.0 - h),
                short(limit)
            ),
        ));
    }
    Ok(())
}

/// Refuses a normal standard deviation below [`MIN_NORMAL_STD`].
fn require_resolvable_std(std: f64) -> Result<()> {
    if std < MIN_NORMAL_STD {
        return Err(Error::invalid(
            "std",
            format!("{std:?}"),
            format!(
                "below {MIN_NORMAL_STD:e} the growth quadrature cannot resolve a normal; a spread this small is constant speed (std 0)"
            ),
        ));
    }
    Ok(())
}

/// Refuses a truncated normal whose moments cannot be evaluated: too little
/// of the parent normal on the bounds, or a std so large against the bounds
/// that it is the uniform on them.
fn check_truncation(center: f64, std: f64, lower: f64, upper: f64) -> Result<()> {
    let width = upper - lower;
    if std > MAX_TRUNCATION_STD_RATIO * width {
        return Err(Error::invalid(
            "std",
            format!("{std:?}"),
            format!(
                "more than {MAX_TRUNCATION_STD_RATIO} times the width of [lower, upper] = [{lower}, {upper}]: the truncated normal is the uniform on its bounds; use the uniform"
            ),
        ));
    }
    let mass = Truncation::new(center, std, lower, upper).mass();
    if mass.is_nan() || mass < MIN_TRUNCATION_MASS {
        return Err(Error::invalid(
            "lower",
            lower,
            format!(
                "a normal of std {std:?} about {center:?} puts {mass:.1e} of its probability on [lower, upper] = [{lower}, {upper}], less than {MIN_TRUNCATION_MASS:e}: bounds that hold the speeds"
            ),
        ));
    }
    Ok(())
}

/// The mean of N(center, std^2) truncated to [lower, upper], with the
/// difference of the two densities formed without cancellation:
/// phi(alpha) - phi(beta) = phi(alpha) (1 - exp(-(beta - alpha)(beta + alpha) / 2)).
fn truncated_mean(center: f64, std: f64, lower: f64, upper: f64) -> f64 {
    let t = Truncation::new(center, std, lower, upper);
    let (a, b) = (t.alpha, t.beta);
    // Use the density nearer the centre as the factor for accuracy.
    let diff = if a.abs() <= b.abs() {
        -phi_pdf(a) * (-(b - a) * (b + a) / 2.0).exp_m1()
    } else {
        phi_pdf(b) * ((b - a) * (b + a) / 2.0).exp_m1()
    };
    center + std * diff / t.mass()
}

/// Bounds [lower, upper] that give mean 1 (midpoint 1), as text: keeping
/// one bound, or shifting both.
fn uniform_fixes(lower: f64, upper: f64) -> Vec<String> {
    let mut out = Vec::new();
    if lower < 1.0 {
        out.push(format!("upper = 2 - lower = {}", short(2.0 - lower)));
    }
    if upper > 1.0 && upper < 2.0 {
        out.push(format!("lower = 2 - upper = {}", short(2.0 - upper)));
    }
    let half = 0.5 * (upper - lower);
    if half < 1.0 {
        out.push(format!(
            "both shifted to lower = {}, upper = {}",
            short(1.0 - half),
            short(1.0 + half)
        ));
    }
    out
}

/// A mode, or a shift (or a scaling) of all three, that gives a triangle
/// mean 1, as text.
fn triangular_fixes(lower: f64, mode: f64, upper: f64, mean: f64) -> Vec<String> {
    let mut out = Vec::new();
    let c = 3.0 - lower - upper;
    if (lower..=upper).contains(&c) {
        out.push(format!("mode = 3 - lower - upper = {}", short(c)));
    }
    let d = 1.0 - mean;
    if lower + d > 0.0 {
        out.push(format!(
            "all three shifted by {}: lower = {}, mode = {}, upper = {}",
            short(d),
            short(lower + d),
            short(mode + d),
            short(upper + d)
        ));
    } else {
        out.push(format!(
            "all three divided by the mean {}: lower = {}, mode = {}, upper = {}",
            short(mean),
            short(lower / mean),
            short(mode / mean),
            short(upper / mean)
        ));
    }
    out
}

/// The truncation of N(center, std^2) to [lower, upper] in standard units:
/// alpha = (lower - center) / std, beta = (upper - center) / std, and the
/// standard normal CDF at both.
struct Truncation {
    alpha: f64,
    beta: f64,
    cdf_lower: f64,
    cdf_upper: f64,
}

impl Truncation {
    fn new(center: f64, std: f64, lower: f64, upper: f64) -> Self {
        let (alpha, beta) = ((lower - center) / std, (upper - center) / std);
        Truncation {
            alpha,
            beta,
            cdf_lower: phi_cdf(alpha),
            cdf_upper: phi_cdf(beta),
        }
    }

    /// The probability mass the parent normal has on [lower, upper].
    fn mass(&self) -> f64 {
        self.cdf_upper - self.cdf_lower
    }
}

/// A uniform draw in the open interval (0, 1) with 53 random bits.
fn open_unit<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    ((rng.random::<u64>() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

fn std_normal() -> Normal {
    Normal::standard()
}

/// Standard normal density.
pub fn phi_pdf(z: f64) -> f64 {
    std_normal().pdf(z)
}

/// Standard normal CDF.
pub fn phi_cdf(z: f64) -> f64 {
    std_normal().cdf(z)
}

/// Standard normal quantile.
pub fn phi_quantile(p: f64) -> f64 {
    std_normal().inverse_cdf(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Constant speed: no spread at all, exactly (the reports print it).
    #[test]
    fn constant_speed_has_zero_width_and_std() {
        assert_eq!(SpeedDistribution::Constant.width95(), 0.0);
        assert_eq!(SpeedDistribution::Constant.std(), 0.0);
    }

    #[test]
    fn matched_variance_and_width_follow_the_table() {
        for family in [Family::Normal, Family::Uniform, Family::Triangular] {
            let d = SpeedDistribution::symmetric(family, Spread::Std(0.05)).unwrap();
            assert!((d.mean() - 1.0).abs() < 1e-15);
            assert!((d.std() - 0.05).abs() < 1e-14, "{family:?} {}", d.std());
            let w = SpeedDistribution::symmetric(family, Spread::Width95(0.1)).unwrap();
            assert!(
                (w.width95() - 0.1).abs() < 1e-9,
                "{family:?} {}",
                w.width95()
            );
        }
        // Ratios of 95 % width to std from the closed forms.
        let n = SpeedDistribution::symmetric(Family::Normal, Spread::Std(1e-2)).unwrap();
        let u = SpeedDistribution::symmetric(Family::Uniform, Spread::Std(1e-2)).unwrap();
        let t = SpeedDistribution::symmetric(Family::Triangular, Spread::Std(1e-2)).unwrap();
        assert!((n.width95() / 1e-2 - 3.920).abs() < 1e-3);
        assert!((u.width95() / 1e-2 - 3.291).abs() < 1e-3);
        assert!((t.width95() / 1e-2 - 3.804).abs() < 1e-3);
    }

    #[test]
    fn pdf_integrates_to_cdf_and_moments() {
        let ds = [
            SpeedDistribution::Normal { std: 0.04 },
            SpeedDistribution::Uniform {
                lower: 0.9,
                upper: 1.2,
            },
            SpeedDistribution::Triangular {
                lower: 0.8,
                mode: 1.1,
                upper: 1.15,
            },
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.1,
                lower: 0.85,
                upper: 1.3,
            },
        ];
        for d in ds {
            // Midpoint rule with 200k cells over a wide range: error ~1e-9.
            let (lo, hi) = (0.5, 1.5);
            let n = 200_000;
            let h = (hi - lo) / n as f64;
            let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
            for k in 0..n {
                let x = lo + (k as f64 + 0.5) * h;
                let p = d.pdf(x).unwrap() * h;
                m0 += p;
                m1 += p * x;
                m2 += p * x * x;
            }
            assert!((m0 - 1.0).abs() < 1e-6, "{d:?} {m0}");
            assert!((m1 - d.mean()).abs() < 1e-6, "{d:?} {m1}");
            assert!((m2 - m1 * m1 - d.variance()).abs() < 1e-6, "{d:?}");
            for p in [0.01, 0.3, 0.5, 0.9, 0.99] {
                assert!((d.cdf(d.quantile(p)) - p).abs() < 1e-9, "{d:?} {p}");
            }
        }
    }

    #[test]
    fn sampling_is_seeded_and_matches_moments() {
        let d = SpeedDistribution::symmetric(Family::Triangular, Spread::Std(0.05)).unwrap();
        let a = d.sample_n(&mut ChaCha8Rng::seed_from_u64(7), 200_000);
        let b = d.sample_n(&mut ChaCha8Rng::seed_from_u64(7), 200_000);
        assert_eq!(a, b);
        let m = a.iter().sum::<f64>() / a.len() as f64;
        let v = a.iter().map(|x| (x - m).powi(2)).sum::<f64>() / a.len() as f64;
        // Standard error of the mean: 0.05 / sqrt(2e5) = 1.1e-4; allow 5 sigma.
        assert!((m - 1.0).abs() < 6e-4, "{m}");
        assert!((v.sqrt() - 0.05).abs() < 1e-3, "{}", v.sqrt());
    }

    #[test]
    fn bounds_must_give_mean_one_and_the_refusal_says_how() {
        let ok = [
            SpeedDistribution::Uniform {
                lower: 0.9,
                upper: 1.1,
            },
            SpeedDistribution::Triangular {
                lower: 0.85,
                mode: 1.05,
                upper: 1.1,
            },
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.05,
                lower: 0.9,
                upper: 1.1,
            },
            // Bounds far out in the tails: the mean is 1 to double precision.
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.01,
                lower: 0.5,
                upper: 1.2,
            },
            SpeedDistribution::symmetric(Family::Triangular, Spread::Std(0.1)).unwrap(),
        ];
        for d in ok {
            assert!(d.check_unit_mean().is_ok(), "{d:?}");
        }
        let t = SpeedDistribution::Triangular {
            lower: 0.8,
            mode: 1.2,
            upper: 1.3,
        };
        let e = t.check_unit_mean().unwrap_err().to_string();
        assert!(e.contains("mode = 3 - lower - upper = 0.9"), "{e}");
        let u = SpeedDistribution::Uniform {
            lower: 0.9,
            upper: 1.3,
        };
        let e = u.check_unit_mean().unwrap_err().to_string();
        assert!(
            e.contains("= 1.1:") && e.contains("upper = 2 - lower = 1.1"),
            "{e}"
        );
        // Every fix it names has mean 1.
        let fixed = SpeedDistribution::Uniform {
            lower: 0.8,
            upper: 1.2,
        };
        assert!(fixed.check_unit_mean().is_ok());
        let tn = SpeedDistribution::TruncatedNormal {
            center: 1.0,
            std: 0.05,
            lower: 0.9,
            upper: 1.2,
        };
        let e = tn.check_unit_mean().unwrap_err().to_string();
        assert!(e.contains("1.00275563515"), "{e}");
        // The robust mean agrees with the closed form where both are good.
        assert!((truncated_mean(1.0, 0.05, 0.9, 1.2) - tn.mean()).abs() < 1e-14);
    }

    #[test]
    fn spreads_out_of_range_are_refused_in_the_terms_given() {
        let e = SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.6))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("std = 0.6: a uniform"), "{e}");
        assert!(!e.contains("lower"), "{e}");
        let e = SpeedDistribution::symmetric(Family::Normal, Spread::Width95(1.0))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("width95 = 1.0: a normal"), "{e}");
        let e = SpeedDistribution::Normal { std: 1e-300 }
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("below 1e-8"), "{e}");
        let far = SpeedDistribution::TruncatedNormal {
            center: 1.0,
            std: 0.01,
            lower: 1.5,
            upper: 1.6,
        };
        assert!(far.validate().unwrap_err().to_string().contains("1e-9"));
        let wide = SpeedDistribution::TruncatedNormal {
            center: 1.0,
            std: 1e300,
            lower: 0.5,
            upper: 1.5,
        };
        assert!(wide.validate().unwrap_err().to_string().contains("uniform"));
        // Just inside the limits is accepted.
        assert!(SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.577)).is_ok());
        assert!(SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.2)).is_ok());
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(SpeedDistribution::symmetric(Family::Normal, Spread::Std(-0.1)).is_err());
        assert!(SpeedDistribution::symmetric(Family::Normal, Spread::Std(f64::NAN)).is_err());
        assert!(SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.5)).is_err());
        assert!(SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.7)).is_err());
        assert!(SpeedDistribution::empirical_from_speeds(&[80.0, 0.0]).is_err());
        let e = SpeedDistribution::empirical_from_speeds(&[70.0, 80.0, 90.0]).unwrap();
        assert_eq!(e.mean_speed, 80.0);
        assert!((e.distribution().mean() - 1.0).abs() < 1e-15);
    }
}
