//! A train on the track of a physical file: each wheel's contact
//! (k_c, the Hertz semi-axis, K_b) from its own load by the same Hertz and
//! wear chain as one wheel (eq 4-6), and the train's pass transfer
//! ([`crate::pass::train::TrainTransfer`]) on the track's transfer
//! receptances (docs/model.md, "The pass of a train").

use super::hertz::HertzContact;
use super::track::{TrackDerivation, contact_and_wear};
use super::wear::FrictionalWear;
use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result};
use crate::pass::receptance::{BayPosition, RailReceptance, WheelReceptance, measured_step};
use crate::pass::train::{TrainContact, TrainPosition, TrainTransfer};
use crate::train::Train;

/// A train on a track: its transfer and each wheel's contact and wear.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainDerivation {
    /// The train as read.
    pub train: Train,
    /// The pass of the train (not yet tabulated).
    pub transfer: TrainTransfer,
    /// Each wheel's Hertz contact at its load, front first.
    pub contacts: Vec<HertzContact>,
    /// Each wheel's wear chain per real pass.
    pub wears: Vec<FrictionalWear>,
    /// Each wheel's rigid mass (kg; `None`: the measured wheel of the file).
    pub masses: Vec<Option<f64>>,
}

/// The train `train` on the track of `d` (its mean speed, contact filter
/// on or off, F and wheel as `d.transfer` has them): refused where the
/// track has no transfer receptance (a measured point receptance), where a
/// wheel's mass is given for a measured wheel, or where two wheels overlap
/// (closer than a wheel's diameter).
///
/// # Example
/// A two-axle bogie on the example track: every wheel at the file's load
/// has the one wheel's k_c and K_b.
/// ```
/// use corrugation::physical::track::derive_track;
/// use corrugation::physical::train::derive_train;
/// use corrugation::train::Train;
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let t = derive_train(&d, &Train::at_offsets(&[0.0, 2.5])?)?;
/// let w = &t.transfer.wheels()[1];
/// assert_eq!((w.offset, w.contact_stiffness), (2.5, d.transfer.contact_stiffness()));
/// assert_eq!(w.wear_gain, d.transfer.wear_gain());
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn derive_train(d: &TrackDerivation, train: &Train) -> Result<TrainDerivation> {
    let (track, position) = match d.transfer.rail() {
        RailReceptance::Track { track, position } => (*track, *position),
        RailReceptance::Measured(_) => {
            return Err(Error::refused(
                "a train needs the rail's transfer receptance between its wheels, and a measured \
                 receptance holds one point only: give the track's parameters in [track] (a \
                 modelled continuous or discrete track) to analyse a train, or analyse one wheel \
                 on the measured receptance",
            ));
        }
        RailReceptance::Lumped(_) => {
            return Err(Error::refused(
                "a train needs the rail's transfer receptance between its wheels; lumped rail \
                 layers have none: give a physical file with a [track] table",
            ));
        }
    };
    let params = &d.parameters;
    let diameter = 2.0 * params.wheel_radius;
    let mut contacts = Vec::with_capacity(train.len());
    let mut built = Vec::with_capacity(train.len());
    for j in 0..train.len() {
        if j > 0 {
            let gap = train.spacing(j);
            if gap < diameter {
                return Err(train.spacing_refusal(
                    j,
                    format!(
                        "{gap} m behind the wheel before it: wheels of diameter {diameter} m \
                         (2 x wheel_radius) overlap closer than that"
                    ),
                ));
            }
        }
        let (c, contact, wear) = wheel_contact(d, train, j)?;
        built.push(c);
        contacts.push((contact, wear));
    }
    let masses = built
        .iter()
        .map(|c| match c.wheel {
            WheelReceptance::Rigid { mass } => Some(mass),
            WheelReceptance::Measured(_) => None,
        })
        .collect();
    let position = match position {
        BayPosition::At(x) => TrainPosition::At(x),
        BayPosition::Average => TrainPosition::Average,
    };
    let step = built
        .iter()
        .filter_map(|c| match &c.wheel {
            WheelReceptance::Measured(m) => Some(measured_step(m)),
            WheelReceptance::Rigid { .. } => None,
        })
        .fold(d.transfer.grid_step(), f64::min);
    let transfer = TrainTransfer::new(d.transfer.mean_speed(), built, track, position, step)?;
    let (contacts, wears) = contacts.into_iter().unzip();
    Ok(TrainDerivation {
        train: train.clone(),
        transfer,
        contacts,
        wears,
        masses,
    })
}

/// Wheel `j` (0-based) of `train` on the track of `d`: its contact at its
/// own load, its wheel (a rigid mass, its own measured receptance, or the
/// physical file's measured wheel) and its filter (the Hertz patch of its
/// contact where the filter is on). Fields are named in the train file's
/// terms ([`Train::field`]).
fn wheel_contact(
    d: &TrackDerivation,
    train: &Train,
    j: usize,
) -> Result<(TrainContact, HertzContact, FrictionalWear)> {
    let w = &train.wheels()[j];
    let load = w.load().unwrap_or(d.parameters.wheel_load);
    let (contact, wear) =
        contact_and_wear(&d.parameters, load).map_err(|e| in_wheel(e, train, j))?;
    let wheel = wheel_of(d, train, j)?;
    let filter = match d.transfer.filter() {
        ContactFilter::None => ContactFilter::None,
        ContactFilter::Hertz { .. } => ContactFilter::Hertz {
            semi_axis: contact.semi_axis_rolling,
        },
    };
    let c = TrainContact {
        offset: w.offset(),
        wear_gain: wear.wear_gain * d.wear_acceleration,
        contact_stiffness: contact.contact_stiffness,
        filter,
        wheel,
    };
    Ok((c, contact, wear))
}

/// The receptance of wheel `j` of `train`: its own measured one (the train
/// file's `wheel_receptance`, read), else the physical file's wheel (a
/// rigid mass, the train's `mass` where given, or a measured wheel).
fn wheel_of(d: &TrackDerivation, train: &Train, j: usize) -> Result<WheelReceptance> {
    let w = &train.wheels()[j];
    if let Some(m) = w.measured_receptance() {
        return Ok(WheelReceptance::Measured(m.clone()));
    }
    if let Some(path) = w.receptance_file() {
        return Err(Error::refused(format!(
            "{} {path:?}: the text of the measured wheel receptance was not supplied \
             (Train::with_wheel_receptances)",
            train.field(j, "wheel_receptance")
        )));
    }
    match (d.transfer.wheel(), w.mass()) {
        (WheelReceptance::Rigid { mass }, m) => Ok(WheelReceptance::Rigid {
            mass: m.unwrap_or(*mass),
        }),
        (WheelReceptance::Measured(_), Some(m)) => Err(Error::invalid(
            train.field(j, "mass"),
            m,
            "applies to a rigid wheel; the physical file's wheel is measured \
             (wheel_receptance)",
        )),
        (measured, None) => Ok(measured.clone()),
    }
}

/// `e` with its field under the wheel (`wheel[2].wheel_load`; in the short
/// form the field itself).
fn in_wheel(e: Error, train: &Train, j: usize) -> Error {
    match e {
        Error::InvalidParameter {
            field,
            value,
            reason,
        } => Error::invalid(train.field(j, &field), value, reason),
        other => other,
    }
}
