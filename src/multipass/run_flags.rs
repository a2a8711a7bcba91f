//! What a front end asks of a run's passes and observations, as its user
//! gave it ([`RunFlags`]): the passes (a count with a speed ratio or a
//! distribution, under the accelerated-wear factor), the band whose peak
//! is recorded and how often, the snapshots and the checkpoint cadence.
//! Checked here once, before any file of the run is read, with typed
//! fields in every refusal (the command line names them by its flags,
//! `passes` as `--passes`); [`RunFlags::sequence`] chooses the speed
//! sequence of the library's [`super::SimulationRequest`].

use std::time::Duration;

use super::request::{PeakBand, SpeedSequence};
use crate::error::{Error, Result};
use crate::message;
use crate::speed::{Family, SpeedDistribution, Spread};

/// The fields of [`RunFlags`] as messages name them.
pub mod fields {
    use crate::error::Field;

    /// [`super::RunFlags::passes`].
    pub const PASSES: Field = Field::named("passes");
    /// [`super::RunFlags::acceleration`].
    pub const ACCELERATION: Field = Field::named("acceleration");
    /// [`super::RunFlags::speed_ratio`].
    pub const SPEED_RATIO: Field = Field::named("speed_ratio");
    /// [`super::RunFlags::dist`].
    pub const DIST: Field = Field::named("dist");
    /// [`super::RunFlags::std`].
    pub const STD: Field = Field::named("std");
    /// [`super::RunFlags::width95`].
    pub const WIDTH95: Field = Field::named("width95");
    /// The file of one speed ratio per pass, the alternative to `passes`.
    pub const SPEEDS_FILE: Field = Field::named("speeds_file");
    /// [`super::RunFlags::peak_band`].
    pub const PEAK_BAND: Field = Field::named("peak_band");
    /// [`super::RunFlags::peak_every`].
    pub const PEAK_EVERY: Field = Field::named("peak_every");
    /// [`super::RunFlags::checkpoint_seconds`].
    pub const CHECKPOINT_SECONDS: Field = Field::named("checkpoint_seconds");
    /// [`super::RunFlags::snapshots`].
    pub const SNAPSHOTS: Field = Field::named("snapshots");
}

use fields::*;

/// Default [`RunFlags::peak_every`]: the peak after every pass.
pub const DEFAULT_PEAK_EVERY: usize = 1;

/// Default [`RunFlags::checkpoint_seconds`], s.
pub const DEFAULT_CHECKPOINT_SECONDS: f64 = 5.0;

/// The passes and observations of a run as a front end takes them; `None`
/// is "not given" (the defaults are the documented ones).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunFlags {
    /// Real passes N, where the speeds are generated (not one per pass
    /// from a file).
    pub passes: Option<usize>,
    /// Accelerated-wear factor F >= 1 (eq 35): N / F model passes.
    pub acceleration: f64,
    /// Every pass at this speed ratio (pass speed / mean speed), > 0.
    pub speed_ratio: Option<f64>,
    /// The ratios drawn from this symmetric family, with `std` or
    /// `width95`.
    pub dist: Option<Family>,
    /// Standard deviation of the drawn speed ratio.
    pub std: Option<f64>,
    /// Width of the central interval holding 95 % of the drawn ratios.
    pub width95: Option<f64>,
    /// Seed of the draw (default 0).
    pub seed: Option<u64>,
    /// The band F1,F2 (Hz at mean speed) whose largest peak is recorded.
    pub peak_band: Option<Vec<f64>>,
    /// Record the peak after every this many passes (default
    /// [`DEFAULT_PEAK_EVERY`]).
    pub peak_every: Option<usize>,
    /// Seconds between two checkpoints (default
    /// [`DEFAULT_CHECKPOINT_SECONDS`]).
    pub checkpoint_seconds: Option<f64>,
    /// The passes after which the profile is kept.
    pub snapshots: Vec<usize>,
}

impl RunFlags {
    /// The peak's cadence, in passes.
    pub fn peak_every(&self) -> usize {
        self.peak_every.unwrap_or(DEFAULT_PEAK_EVERY)
    }

    /// The time between two checkpoints.
    pub fn checkpoint_every(&self) -> Duration {
        Duration::from_secs_f64(
            self.checkpoint_seconds
                .unwrap_or(DEFAULT_CHECKPOINT_SECONDS),
        )
    }

    /// Refuses an acceleration that is not a finite number >= 1, a peak
    /// cadence of 0 and a checkpoint interval that is not > 0.
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::RunFlags;
    /// let ok = RunFlags { acceleration: 1000.0, ..RunFlags::default() };
    /// assert!(ok.check_cadence().is_ok());
    /// let slow = RunFlags { acceleration: 0.5, ..ok };
    /// assert_eq!(slow.check_cadence().unwrap_err().to_string(), "acceleration = 0.5: must be a finite number >= 1");
    /// ```
    pub fn check_cadence(&self) -> Result<()> {
        let f = self.acceleration;
        if !(f.is_finite() && f >= 1.0) {
            return Err(Error::invalid(
                ACCELERATION,
                f,
                "must be a finite number >= 1",
            ));
        }
        if self.peak_every() == 0 {
            return Err(Error::invalid(PEAK_EVERY, 0, "must be >= 1"));
        }
        let cs = self
            .checkpoint_seconds
            .unwrap_or(DEFAULT_CHECKPOINT_SECONDS);
        if !(cs.is_finite() && cs > 0.0) {
            return Err(Error::invalid(CHECKPOINT_SECONDS, cs, "must be > 0"));
        }
        Ok(())
    }

    /// The band whose peak is recorded, with its cadence: two finite
    /// frequencies F1 < F2 (Hz).
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::RunFlags;
    /// let f = RunFlags { peak_band: Some(vec![250.0, 350.0]), peak_every: Some(10), ..RunFlags::default() };
    /// let b = f.peak_band().unwrap().unwrap();
    /// assert_eq!((b.low_hz, b.high_hz, b.every), (250.0, 350.0, 10));
    /// let wrong = RunFlags { peak_band: Some(vec![350.0, 250.0]), ..f };
    /// assert!(wrong.peak_band().unwrap_err().to_string().starts_with("peak_band = [350.0, 250.0]"));
    /// ```
    pub fn peak_band(&self) -> Result<Option<PeakBand>> {
        match &self.peak_band {
            None => Ok(None),
            Some(v) if v.len() == 2 && v[0].is_finite() && v[1].is_finite() && v[1] > v[0] => {
                Ok(Some(PeakBand {
                    low_hz: v[0],
                    high_hz: v[1],
                    every: self.peak_every(),
                }))
            }
            Some(v) => Err(Error::invalid(
                PEAK_BAND,
                format!("{v:?}"),
                "give two frequencies F1,F2 (Hz) with F1 < F2",
            )),
        }
    }

    /// The rows of the peak's history over `passes` model passes (pass 0
    /// and every [`RunFlags::peak_every`]-th); 0 without a band.
    pub fn peak_rows(&self, passes: usize) -> usize {
        match self.peak_band {
            Some(_) => passes / self.peak_every().max(1) + 1,
            None => 0,
        }
    }

    /// Refuses a snapshot after the last of `passes` passes.
    pub fn check_snapshots(&self, passes: usize) -> Result<()> {
        match self.snapshots.iter().find(|&&k| k > passes) {
            Some(k) => Err(Error::refused(message![
                SNAPSHOTS,
                format!(": pass {k} is beyond the {passes} passes of the run")
            ])),
            None => Ok(()),
        }
    }

    /// The model passes n = N / F of generated speeds: `passes` given, a
    /// positive multiple of `acceleration`, a speed ratio (where given) a
    /// finite number > 0, a distribution with its spread.
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::RunFlags;
    /// let f = RunFlags { passes: Some(50_000), acceleration: 1000.0, ..RunFlags::default() };
    /// assert_eq!(f.model_passes().unwrap(), 50);
    /// let odd = RunFlags { passes: Some(50_001), ..f.clone() };
    /// assert_eq!(
    ///     odd.model_passes().unwrap_err().to_string(),
    ///     "passes = 50001 is not a positive multiple of acceleration = 1000"
    /// );
    /// ```
    pub fn model_passes(&self) -> Result<usize> {
        let Some(real) = self.passes else {
            return Err(Error::refused(message![
                "give ",
                SPEEDS_FILE,
                " FILE, or ",
                PASSES,
                " N (with ",
                SPEED_RATIO,
                " A or ",
                DIST,
                ")"
            ]));
        };
        if let Some(a) = self.speed_ratio
            && !(a.is_finite() && a > 0.0)
        {
            return Err(Error::invalid(
                SPEED_RATIO,
                a,
                "must be a finite number > 0",
            ));
        }
        if self.dist.is_some() && self.std.is_none() && self.width95.is_none() {
            return Err(self.needs_spread("one"));
        }
        let factor = self.acceleration;
        super::model_passes(real, factor).map_err(|_| {
            Error::refused(message![
                PASSES,
                format!(" = {real} is not a positive multiple of "),
                ACCELERATION,
                format!(" = {factor}")
            ])
        })
    }

    /// `dist needs <how> of std S or width95 W`.
    fn needs_spread(&self, how: &str) -> Error {
        Error::refused(message![
            DIST,
            format!(" needs {how} of "),
            STD,
            " S or ",
            WIDTH95,
            " W"
        ])
    }

    /// The speed sequence of `passes` generated model passes: every pass at
    /// `speed_ratio`, or drawn from `dist` with its spread and `seed`
    /// ([`SpeedSequence::Drawn`]), else every pass at the mean speed.
    ///
    /// # Example
    /// A uniform of 95 % width 0.2 draws ratios inside 1 +- 0.1 / 0.95.
    /// ```
    /// use corrugation::multipass::{RunFlags, SpeedSequence};
    /// use corrugation::speed::Family;
    /// let f = RunFlags { dist: Some(Family::Uniform), width95: Some(0.2), acceleration: 1.0, ..RunFlags::default() };
    /// let s = f.sequence(100).unwrap();
    /// assert!(matches!(s, SpeedSequence::Drawn { seed: 0, passes: 100, .. }));
    /// assert!(s.ratios().iter().all(|a| (a - 1.0).abs() <= 0.1 / 0.95 + 1e-12));
    /// ```
    pub fn sequence(&self, passes: usize) -> Result<SpeedSequence> {
        if let Some(ratio) = self.speed_ratio {
            return Ok(SpeedSequence::Constant { ratio, passes });
        }
        let Some(family) = self.dist else {
            return Ok(SpeedSequence::Constant { ratio: 1.0, passes });
        };
        let (spread, field) = match (self.std, self.width95) {
            (Some(s), None) => (Spread::Std(s), STD),
            (None, Some(w)) => (Spread::Width95(w), WIDTH95),
            _ => return Err(self.needs_spread("exactly one")),
        };
        let distribution = SpeedDistribution::symmetric(family, spread)
            .map_err(|e| Error::refused(message![field, format!(": {e}")]))?;
        Ok(SpeedSequence::Drawn {
            distribution,
            seed: self.seed.unwrap_or(0),
            passes,
        })
    }
    /// The passes of the run before any speed is drawn: the ratios of a
    /// speeds file where `given`, else [`RunFlags::model_passes`].
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::RunFlags;
    /// use corrugation::multipass::run_flags::Passes;
    /// let f = RunFlags { passes: Some(100), acceleration: 10.0, ..RunFlags::default() };
    /// assert_eq!(f.passes(None).unwrap(), Passes::Generated(10));
    /// assert_eq!(f.passes(Some(vec![1.0, 0.9])).unwrap().count(), 2);
    /// ```
    pub fn passes(&self, given: Option<Vec<f64>>) -> Result<Passes> {
        match given {
            Some(ratios) => Ok(Passes::Given(ratios)),
            None => self.model_passes().map(Passes::Generated),
        }
    }
}

/// The model passes of a run before their speeds are drawn (so that the
/// budget is checked on the count first): one ratio per pass as given
/// (a speeds file), or a count whose speeds [`RunFlags::sequence`] makes.
#[derive(Debug, Clone, PartialEq)]
pub enum Passes {
    /// The speed ratios, one per model pass.
    Given(Vec<f64>),
    /// The number of model passes to generate.
    Generated(usize),
}

impl Passes {
    /// The number of model passes.
    pub fn count(&self) -> usize {
        match self {
            Passes::Given(v) => v.len(),
            Passes::Generated(n) => *n,
        }
    }

    /// The speed sequence: the given ratios, or `flags`'s
    /// ([`RunFlags::sequence`]) of the count.
    pub fn sequence(self, flags: &RunFlags) -> Result<SpeedSequence> {
        match self {
            Passes::Given(v) => Ok(SpeedSequence::Given(v)),
            Passes::Generated(n) => flags.sequence(n),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_are_the_file_or_the_model_passes() {
        let f = RunFlags {
            passes: Some(5000),
            acceleration: 100.0,
            speed_ratio: Some(0.9),
            ..RunFlags::default()
        };
        let generated = f.passes(None).unwrap();
        assert_eq!(generated.count(), f.model_passes().unwrap());
        assert_eq!(generated.sequence(&f).unwrap(), f.sequence(50).unwrap());
        let given = f.passes(Some(vec![1.0, 1.1, 0.9])).unwrap();
        assert_eq!(given.count(), 3);
        let s = given.sequence(&f).unwrap();
        assert_eq!(s, SpeedSequence::Given(vec![1.0, 1.1, 0.9]));
        assert!(RunFlags::default().passes(None).is_err());
    }
}
