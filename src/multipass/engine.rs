//! The one abstraction of a pass under the multi-pass executor: whatever
//! runs the passes of a profile, one per speed ratio, behind
//! [`PassEngine`]. The request's executor ([`super::PreparedSimulation::run`],
//! [`super::simulate_observed`]) drives every kind through the same loop
//! (observation stops, snapshots, band peaks, checkpoints, cancellation):
//!
//! * [`super::Simulator`]: the fixed-contact pass of eq (1) + eq (4) on a
//!   modal or fitted model (the wavefront kernels or the reference).
//! * [`MovingEngine`]: the wheels rolling over the ring of the track's
//!   supports, eq (MW7)-(MW10) ([`crate::pass::moving::MovingPass`]), one
//!   train pass at a time at the speed a_k V.
//!
//! A new kind of pass dynamics is one more implementation of the trait.

use std::sync::Mutex;

use super::{CancelFlag, SimulationState};
use crate::error::{Error, Result};
use crate::pass::moving::{MovingContact, MovingPass, MovingWheel};
use crate::track::Track;
use crate::track::moving::{Ring, RingOptions};

/// What runs the passes of a simulation.
pub trait PassEngine: std::fmt::Debug + Send + Sync {
    /// Runs the passes of `speed_ratios` (one per pass, in order) on
    /// `state`; with a set cancellation flag it stops with
    /// [`Error::Cancelled`], `state` holding exactly the passes done.
    fn advance(&self, state: &mut SimulationState, speed_ratios: &[f64]) -> Result<()>;
    /// The work of one pass per grid point, in mode-steps (for the
    /// executor's observation cadence).
    fn work_per_point(&self) -> usize;
    /// The name of the pass kernel (`simulate --summary`'s `kernel`).
    fn kernel_name(&self) -> String;
    /// The time step (s) of a pass at speed ratio `ratio` on this grid, if
    /// that pass cannot be computed (its step coefficients not finite);
    /// `None` where it can.
    fn uncomputable(&self, ratio: f64) -> Option<f64>;
}

impl PassEngine for super::Simulator {
    fn advance(&self, state: &mut SimulationState, speed_ratios: &[f64]) -> Result<()> {
        super::Simulator::advance(self, state, speed_ratios)
    }

    fn work_per_point(&self) -> usize {
        self.pass().mode_count().max(1)
    }

    fn kernel_name(&self) -> String {
        super::Simulator::kernel_name(self)
    }

    fn uncomputable(&self, ratio: f64) -> Option<f64> {
        let p = self.pass();
        p.coefficients(ratio)
            .is_err()
            .then(|| p.dx() / (ratio * p.mean_speed()))
    }
}

/// The highest frequency (Hz, at the pass speed) a moving run may resolve:
/// the top of the band over which the ring's receptance is checked against
/// the infinite periodic track (docs/model.md, "The moving wheel", check 1:
/// within 7 % over 50 Hz - 2.5 kHz; its static stiffness to 1e-4, so the
/// band reaches down to 0).
pub const MOVING_MAX_HZ: f64 = 2500.0;

/// The band [f_lo, f_hi] (Hz) the ring of a moving run must resolve: a
/// profile holding the wavelengths `wavelengths` = [l_min, l_max] (m; a
/// grid's [2 dx, N dx], a sine's [l, l]) passed at the speed ratios
/// `speeds` a_k at mean speed `mean_speed` V (m/s) holds the frequencies
/// f_lo = a_min V / l_max to f_hi = a_max V / l_min. The ring is sized on
/// [min(f_lo, f_hi / 2), f_hi] (a band, not one frequency). Refused where
/// f_hi exceeds [`MOVING_MAX_HZ`], with what would fit.
///
/// # Example
/// ```
/// use corrugation::multipass::moving_band;
/// let b = moving_band(20.0, [0.04, 0.04], &[0.9, 1.1]).unwrap();
/// assert_eq!(b, [275.0, 550.0]); // [f_hi / 2, 1.1 x 20 / 0.04]
/// assert!(moving_band(20.0, [2e-4, 6.0], &[1.0]).is_err()); // 50 kHz
/// ```
pub fn moving_band(mean_speed: f64, wavelengths: [f64; 2], speeds: &[f64]) -> Result<[f64; 2]> {
    crate::error::require_positive("mean_speed", mean_speed)?;
    let (a_lo, a_hi) = speeds
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &a| (l.min(a), h.max(a)));
    if speeds.is_empty() || !(a_lo > 0.0 && a_hi.is_finite()) {
        return Err(Error::invalid(
            "speed_ratio",
            a_lo,
            "a moving run needs passes at finite speed ratios > 0",
        ));
    }
    let [l_min, l_max] = wavelengths;
    let (f_lo, f_hi) = (a_lo * mean_speed / l_max, a_hi * mean_speed / l_min);
    if !(f_hi.is_finite() && f_hi <= MOVING_MAX_HZ) {
        return Err(Error::invalid(
            "band high (Hz)",
            f_hi,
            format!(
                "the profile's shortest wavelength {l_min} m at the fastest pass (speed ratio \
                 {a_hi}, V = {mean_speed} m/s) is this frequency, above the {MOVING_MAX_HZ} Hz \
                 to which the moving ring is checked against the infinite track (docs/model.md, \
                 \"The moving wheel\", check 1): the shortest wavelength must be at least {:.4e} m",
                a_hi * mean_speed / MOVING_MAX_HZ
            ),
        ));
    }
    Ok([f_lo.min(0.5 * f_hi), f_hi])
}

/// The moving wheels on a ring of the track: what a moving simulation
/// runs (docs/model.md, "The moving wheel in the simulation").
#[derive(Debug, Clone, PartialEq)]
pub struct MovingModel {
    pass: MovingPass,
    mean_speed: f64,
    band_hz: [f64; 2],
}

impl MovingModel {
    /// The wheels `wheels` (offset behind the first, m; the first at 0) on
    /// a ring of `track` that resolves `band_hz` = [f_lo, f_hi] (Hz at the
    /// pass speeds; [`RingOptions::for_band`]: long enough that the least
    /// decaying wave of the band loses 40 dB going once round, so what a
    /// wheel sends round does not come back into the result, plus the
    /// train's length in whole bays, so a wave from one wheel reaches
    /// another the short way only; x = 0 above a sleeper), on the grid of spacing `dx` (m), at mean speed
    /// `mean_speed` V (m/s). Refused where f_hi exceeds [`MOVING_MAX_HZ`]
    /// or the ring cannot be built.
    pub fn new(
        track: &Track,
        wheels: &[(f64, MovingWheel)],
        mean_speed: f64,
        dx: f64,
        band_hz: [f64; 2],
    ) -> Result<MovingModel> {
        crate::error::require_positive("mean_speed", mean_speed)?;
        let [lo, hi] = band_hz;
        if !(hi.is_finite() && hi <= MOVING_MAX_HZ) {
            return Err(Error::invalid(
                "band high (Hz)",
                hi,
                format!(
                    "the moving ring is checked against the infinite track up to \
                     {MOVING_MAX_HZ} Hz (docs/model.md, \"The moving wheel\", check 1)"
                ),
            ));
        }
        let mut options = RingOptions::for_band(track, [lo, hi])?;
        // The train's length on top: a wave from one wheel reaches another
        // the short way only, and has decayed 40 dB the long way round.
        let train = wheels.iter().map(|w| w.0).fold(0.0f64, f64::max);
        if train.is_finite() && train > 0.0 {
            options.bays += (train / track.sleeper_spacing).ceil() as usize;
        }
        let ring = Ring::of_track(track, options, lo.min(hi / 2.0))?;
        let pass = MovingPass::with_wheels(ring, wheels, dx)?;
        Ok(MovingModel {
            pass,
            mean_speed,
            band_hz,
        })
    }

    /// A moving model of a prepared pass (its ring resolving `band_hz`,
    /// the caller's statement) at mean speed `mean_speed` (m/s).
    pub fn of_pass(pass: MovingPass, mean_speed: f64, band_hz: [f64; 2]) -> Result<MovingModel> {
        crate::error::require_positive("mean_speed", mean_speed)?;
        Ok(MovingModel {
            pass,
            mean_speed,
            band_hz,
        })
    }

    /// The pass.
    pub fn pass(&self) -> &MovingPass {
        &self.pass
    }

    /// V, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The band the ring resolves, Hz.
    pub fn band_hz(&self) -> [f64; 2] {
        self.band_hz
    }

    /// The same model with the contact law `contact` (linear by default;
    /// [`MovingContact::Hertz`]: eq (MW11), docs/model.md "The moving
    /// wheel").
    pub fn with_contact(mut self, contact: MovingContact) -> MovingModel {
        self.pass = self.pass.with_contact(contact);
        self
    }

    /// The same model through the contact filter `filter`
    /// ([`MovingPass::with_contact_filter`]).
    pub fn with_contact_filter(
        mut self,
        filter: crate::pass::ContactFilter,
    ) -> Result<MovingModel> {
        self.pass = self.pass.with_contact_filter(filter)?;
        Ok(self)
    }

    /// The same model with each wheel's own contact filter
    /// ([`MovingPass::with_wheel_filters`]).
    pub fn with_wheel_filters(
        mut self,
        filters: &[crate::pass::ContactFilter],
    ) -> Result<MovingModel> {
        self.pass = self.pass.with_wheel_filters(filters)?;
        Ok(self)
    }

    /// The same model with every wheel's K_b times `factor`.
    pub fn accelerated(&self, factor: f64) -> Result<MovingModel> {
        Ok(MovingModel {
            pass: self.pass.with_wear_scaled(factor)?,
            ..self.clone()
        })
    }

    /// The text that identifies the model in a checkpoint's fingerprint:
    /// the track, the ring's options, the wheels, the grid, V and the band
    /// (every number to its bits: `{:?}` of a double round-trips).
    pub fn identity(&self) -> String {
        let ring = self.pass.ring();
        let id = format!(
            "moving {:?} {:?} {:?} {:?} {:?} {:?}",
            ring.track(),
            ring.options(),
            self.pass.wheels(),
            self.pass.dx(),
            self.mean_speed,
            self.band_hz
        );
        // The linear contact's identity as before the Hertz contact came.
        let id = match self.pass.contact() {
            MovingContact::Linear => id,
            MovingContact::Hertz => format!("{id} hertz"),
        };
        let filters = self.pass.wheel_filters();
        if filters.iter().any(|f| *f != filters[0]) {
            return format!("{id} filters {filters:?}");
        }
        match self.pass.contact_filter() {
            crate::pass::ContactFilter::None => id,
            f => format!("{id} filter {f:?}"),
        }
    }
}

/// The moving pass as a [`PassEngine`]: pass k runs [`MovingPass::run_train`]
/// at the speed a_k V on the true profile (the state's scale stays 2^0:
/// the pass is affine in z, F - P0 holding the sleeper-passing force of a
/// smooth rail, so the profile is not renormalised; a profile beyond a
/// double is refused by the executor's finiteness check). The last pass's
/// input and forces are kept ([`MovingEngine::last_pass`]).
#[derive(Debug)]
pub struct MovingEngine {
    model: MovingModel,
    cancel: Option<CancelFlag>,
    last: Mutex<Option<LastPass>>,
}

/// The last pass a [`MovingEngine`] ran.
#[derive(Debug, Clone, PartialEq)]
pub struct LastPass {
    /// Its number, from 1.
    pub pass: usize,
    /// Its speed ratio.
    pub speed_ratio: f64,
    /// The profile before it, m.
    pub before: Vec<f64>,
    /// Each wheel's contact force over it, N at every profile point,
    /// front wheel first.
    pub forces: Vec<Vec<f64>>,
}

impl MovingEngine {
    /// The engine of `model`, polling `cancel` between passes.
    pub fn new(model: MovingModel, cancel: Option<CancelFlag>) -> MovingEngine {
        MovingEngine {
            model,
            cancel,
            last: Mutex::new(None),
        }
    }

    /// The model.
    pub fn model(&self) -> &MovingModel {
        &self.model
    }

    /// The last pass run by this engine (`None` before any pass).
    pub fn last_pass(&self) -> Option<LastPass> {
        self.last.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl PassEngine for MovingEngine {
    fn advance(&self, state: &mut SimulationState, speed_ratios: &[f64]) -> Result<()> {
        if state.log2_scale != 0 {
            return Err(Error::invalid(
                "log2_scale",
                state.log2_scale,
                "the moving pass runs on the true profile (scale 2^0)",
            ));
        }
        for &a in speed_ratios {
            if let Some(flag) = &self.cancel
                && flag.is_cancelled()
            {
                return Err(Error::Cancelled {
                    passes_done: state.passes_done,
                });
            }
            let speed = a * self.model.mean_speed;
            let r = self.model.pass.run_train(speed, &state.profile)?;
            let before = std::mem::replace(&mut state.profile, r.profile);
            state.passes_done += 1;
            *self.last.lock().unwrap_or_else(|e| e.into_inner()) = Some(LastPass {
                pass: state.passes_done,
                speed_ratio: a,
                before,
                forces: r.forces,
            });
        }
        Ok(())
    }

    fn work_per_point(&self) -> usize {
        self.model.pass.mode_count().max(1) * self.model.pass.wheel_count()
    }

    fn kernel_name(&self) -> String {
        "moving".to_string()
    }

    fn uncomputable(&self, ratio: f64) -> Option<f64> {
        let speed = ratio * self.model.mean_speed;
        self.model
            .pass
            .check_speed(speed)
            .is_err()
            .then(|| self.model.pass.dx() / speed)
    }
}
