//! The dynamics a site is assessed on: a modal model (eq 8 by its modes)
//! or a physical file with a `[track]` table (the pass transfer on
//! receptances, A = 1 + K_b H(k)^2 / (1 + k_c (G_w + G_r)), no modes), and
//! the transfer of either at the observed mean speed behind the one seam
//! the growth machinery needs, [`LogGain`]; or a train of wheels on such a
//! track (`train` / `--train`: the pass of N wheels coupled through the
//! rail, eq TR1/TR2, per train pass).

use crate::error::Result;
use crate::growth::limit::linear_limit_on_track_over;
use crate::growth::receptance::LogGain;
use crate::modal::ModalModel;
use crate::optimize::traffic::TrafficTransfer;
use crate::pass::train::TrainTransfer;
use crate::pass::{ContactFilter, PassTransfer, ReceptanceTransfer};
use crate::physical::hertz::HertzContact;
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;

/// A train on the track of a physical file ([`crate::physical::train::derive_train`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SiteTrain {
    /// The track (its transfer is one wheel's: the filter, F, the load P0).
    pub track: TrackDerivation,
    /// The train on it: each wheel's contact and the pass transfer of the
    /// train.
    pub train: TrainDerivation,
    /// The train file's label (its path as given; empty where not known).
    pub file: String,
}

/// One train type of a site's traffic (`[[traffic]]`, docs/formats.md):
/// its train on the site's track, its passes a day and its own speed log.
#[derive(Debug, Clone, PartialEq)]
pub struct TrafficType {
    /// Its label (`name`, default the train file's name).
    pub name: String,
    /// The train file's label (its path as given).
    pub file: String,
    /// The train on the site's track.
    pub train: TrainDerivation,
    /// Its train passes a day, n_i (> 0).
    pub passes_per_day: f64,
    /// Its observed pass speeds, m/s, in log order.
    pub speeds: Vec<f64>,
    /// The row of each speed (empty: rows 1, 2, ...).
    pub speed_rows: Vec<usize>,
    /// The speed log's label.
    pub speeds_log: String,
}

/// A traffic of train types on a track (docs/model.md, "Traffic of
/// several train types"): the growth per day is the sum over the types.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteTraffic {
    /// The track (its filter, F and its contact position).
    pub track: TrackDerivation,
    /// The types, at least one, in the order given.
    pub types: Vec<TrafficType>,
}

impl SiteTraffic {
    /// N = sum n_i, train passes a day.
    pub fn passes_per_day(&self) -> f64 {
        self.types.iter().map(|t| t.passes_per_day).sum()
    }
}

/// What a site is assessed on.
#[derive(Debug, Clone, PartialEq)]
pub enum SiteDynamics {
    /// A modal model (the `[[mode]]` form, a fitted section form, or
    /// derived from physical parameters with `[rail]` layers).
    Modal(ModalModel),
    /// A physical file with a `[track]` table: the pass transfer on
    /// receptances, its contact filter, wheel load P0 = `contact.load`.
    Track(Box<TrackDerivation>),
    /// A train on a track: the pass of its wheels coupled through the
    /// rail (docs/model.md, "The pass of a train"); growth per train pass.
    Train(Box<SiteTrain>),
    /// A traffic of several train types on a track (`[[traffic]]`): growth
    /// per mix pass, `passes_per_day` N = sum n_i.
    Traffic(Box<SiteTraffic>),
}

impl From<ModalModel> for SiteDynamics {
    fn from(m: ModalModel) -> Self {
        SiteDynamics::Modal(m)
    }
}

impl From<TrackDerivation> for SiteDynamics {
    fn from(d: TrackDerivation) -> Self {
        SiteDynamics::Track(Box::new(d))
    }
}

impl SiteDynamics {
    /// The contact filter H(k) of the model (`None` for a modal model that
    /// does not ask for one).
    ///
    /// # Example
    /// The example track has the Hertz filter on by default; the example
    /// modal model has none.
    /// ```
    /// use corrugation::site::SiteDynamics;
    /// use corrugation::physical::track::derive_track;
    /// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
    /// assert_eq!(SiteDynamics::from(d).filter().name(), "hertz");
    /// let m = SiteDynamics::from(corrugation::ModalModel::example(2e-7));
    /// assert_eq!(m.filter().name(), "none");
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn filter(&self) -> ContactFilter {
        match self {
            SiteDynamics::Modal(m) => m.filter(),
            SiteDynamics::Track(d) => d.transfer.filter(),
            SiteDynamics::Train(t) => t.track.transfer.filter(),
            SiteDynamics::Traffic(t) => t.track.transfer.filter(),
        }
    }

    /// Real passes per model pass, F.
    pub fn wear_acceleration(&self) -> f64 {
        match self {
            SiteDynamics::Modal(m) => m.wear_acceleration,
            SiteDynamics::Track(d) => d.wear_acceleration,
            SiteDynamics::Train(t) => t.track.wear_acceleration,
            SiteDynamics::Traffic(t) => t.track.wear_acceleration,
        }
    }

    /// K_b per model pass (a train: the largest of its wheels'; a traffic:
    /// the largest of its trains').
    pub fn wear_gain(&self) -> f64 {
        match self {
            SiteDynamics::Modal(m) => m.wear_gain,
            SiteDynamics::Track(d) => d.transfer.wear_gain(),
            SiteDynamics::Train(t) => t.train.transfer.wear_gain(),
            SiteDynamics::Traffic(t) => (t.types.iter())
                .map(|x| x.train.transfer.wear_gain())
                .fold(0.0, f64::max),
        }
    }

    /// The static wheel load P0 (N), where the model has one (a train:
    /// the smallest of its wheels'; a traffic: of all its trains' wheels).
    pub fn wheel_load(&self) -> Option<f64> {
        match self {
            SiteDynamics::Modal(m) => m.wheel_load,
            SiteDynamics::Track(d) => Some(d.contact.load),
            SiteDynamics::Train(t) => t.train.contacts.iter().map(|c| c.load).reduce(f64::min),
            SiteDynamics::Traffic(t) => (t.types.iter())
                .flat_map(|x| x.train.contacts.iter().map(|c| c.load))
                .reduce(f64::min),
        }
    }

    /// The mean speed the model names, m/s.
    pub fn mean_speed(&self) -> f64 {
        match self {
            SiteDynamics::Modal(m) => m.mean_speed,
            SiteDynamics::Track(d) => d.transfer.mean_speed(),
            SiteDynamics::Train(t) => t.track.transfer.mean_speed(),
            SiteDynamics::Traffic(t) => t.track.transfer.mean_speed(),
        }
    }

    /// Whether this is on a track (receptances, no modes): one wheel, a
    /// train or a traffic of trains.
    pub fn is_track(&self) -> bool {
        matches!(
            self,
            SiteDynamics::Track(_) | SiteDynamics::Train(_) | SiteDynamics::Traffic(_)
        )
    }

    /// Whether this is a traffic of train types (`[[traffic]]`).
    pub fn is_traffic(&self) -> bool {
        matches!(self, SiteDynamics::Traffic(_))
    }

    /// Whether this is a train on a track.
    pub fn is_train(&self) -> bool {
        matches!(self, SiteDynamics::Train(_))
    }

    /// The wheels one pass stands for: a train's N, else 1.
    pub fn wheels(&self) -> usize {
        match self {
            SiteDynamics::Train(t) => t.train.transfer.wheels().len(),
            _ => 1,
        }
    }
}

/// The pass transfer of the site's model at the observed mean speed.
#[derive(Debug, Clone)]
pub(super) enum SiteTransfer {
    /// Eq 8 by the modes, with the model (for the linear limit).
    Modal(PassTransfer, Box<ModalModel>),
    /// On receptances (tabulated over the band the site needs), with P0.
    Track(Box<ReceptanceTransfer>, f64),
    /// A train's pass (tabulated over the band the site needs), with each
    /// wheel's contact (its load P0,j and k_c,j).
    Train(Box<TrainTransfer>, Vec<HertzContact>),
    /// A traffic's mix pass (each type tabulated, with its contacts).
    Traffic(Box<TrafficTransfer>),
}

impl LogGain for SiteTransfer {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        match self {
            SiteTransfer::Modal(t, _) => t.log_gain(omega, speed_ratio),
            SiteTransfer::Track(t, _) => t.log_gain(omega, speed_ratio),
            SiteTransfer::Train(t, _) => t.log_gain(omega, speed_ratio),
            SiteTransfer::Traffic(t) => t.log_gain(omega, speed_ratio),
        }
    }
    fn wear_gain(&self) -> f64 {
        match self {
            SiteTransfer::Modal(t, _) => t.wear_gain(),
            SiteTransfer::Track(t, _) => t.wear_gain(),
            SiteTransfer::Train(t, _) => t.wear_gain(),
            SiteTransfer::Traffic(t) => t.wear_gain(),
        }
    }
    fn wavelength_step(&self, omega_max: f64) -> Option<f64> {
        match self {
            SiteTransfer::Train(t, _) => LogGain::wavelength_step(&**t, omega_max),
            SiteTransfer::Traffic(t) => LogGain::wavelength_step(&**t, omega_max),
            _ => None,
        }
    }
}

impl SiteTransfer {
    /// The relative step in w at which ln g is sampled over a line's bin
    /// near `omega` (rad/s at mean speed): zeta_min / 8 for modes
    /// (resonances of relative width ~ zeta), the receptance's grid step
    /// (eta / 16) on a track; for a train [`LogGain::wavelength_step`] at
    /// `omega`, which resolves the wheels' phases e^{-i k s_j} (1/8 rad of
    /// k (s_N - s_1) per step, about lambda / (50 (s_N - s_1))), never above
    /// the receptance's step.
    pub(super) fn relative_step_at(&self, omega: f64) -> f64 {
        match self {
            SiteTransfer::Modal(_, m) => m.min_damping_ratio() / 8.0,
            SiteTransfer::Track(t, _) => t.grid_step(),
            SiteTransfer::Train(t, _) => t.grid_step(omega),
            SiteTransfer::Traffic(t) => t.grid_step(omega),
        }
    }

    /// The linear limit amplitude (m) at angular frequency `w` (rad/s, at
    /// mean speed) over speed ratios `range`: min_a P0 / (k_c |H(k) (1 -
    /// D(i a w))|), with 1 - D = 1 / (1 + k_c G) on a track; `None` without
    /// a wheel load or where the limit cannot be formed; a train's the
    /// smallest over its wheels.
    /// On a traffic, also the name of the type that sets it (the smallest
    /// over the types' trains, each over its own ratios, the mix's
    /// [`TrafficTransfer::linear_limit`]); `None` for any other model.
    pub(super) fn linear_limit_by(
        &self,
        range: (f64, f64),
        w: f64,
    ) -> Result<(Option<f64>, Option<String>)> {
        if let SiteTransfer::Traffic(t) = self {
            let (l, i) = t.linear_limit(range, w)?;
            return Ok((l.amplitude_m, Some(t.members()[i].name.clone())));
        }
        let z = match self {
            SiteTransfer::Modal(_, m) => {
                crate::growth::limit::linear_limit_over(m, range, w)?.amplitude_m
            }
            SiteTransfer::Track(t, p0) => {
                linear_limit_on_track_over(t, *p0, range, w, t.grid_step())?.amplitude_m
            }
            SiteTransfer::Train(t, contacts) => {
                crate::growth::train::train_linear_limit_of(t, contacts, range, w)?.amplitude_m
            }
            SiteTransfer::Traffic(_) => None,
        };
        Ok((z, None))
    }
}
