//! What a front end asks of the analytic solution's initial profile and
//! positions, as its user gave it ([`ProfileRequest`], [`position_count`]):
//! the shape with only its own parameters, their defaults, and the
//! refusals with typed fields (the command line names them by its flags,
//! `bump_length` as `--bump-length`).

use super::InitialProfile;
use crate::error::{Error, Result};
use crate::message;

/// The fields of a [`ProfileRequest`] and of [`position_count`] as
/// messages name them.
pub mod fields {
    use crate::error::Field;

    /// [`super::ProfileRequest::shape`].
    pub const PROFILE: Field = Field::named("profile");
    /// [`super::ProfileRequest::amplitude`].
    pub const AMPLITUDE: Field = Field::named("amplitude");
    /// [`super::ProfileRequest::wavelength`].
    pub const WAVELENGTH: Field = Field::named("wavelength");
    /// [`super::ProfileRequest::bump_length`].
    pub const BUMP_LENGTH: Field = Field::named("bump_length");
    /// [`super::ProfileRequest::position`].
    pub const POSITION: Field = Field::named("position");
    /// The positions given one by one ([`super::position_count`]).
    pub const X: Field = Field::named("x");
    /// The length of the grid of positions.
    pub const LENGTH: Field = Field::named("length");
    /// The spacing of the grid of positions.
    pub const DX: Field = Field::named("dx");
}

use fields::*;

/// The shapes of an initial profile ([`InitialProfile`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileShape {
    /// z_0 = area delta(x).
    Impulse,
    /// z_0 = height for x >= 0.
    Step,
    /// z_0 = amplitude sin(2 pi x / wavelength) for x >= 0.
    Sine,
    /// A rectangular bump.
    Bump,
}

impl ProfileShape {
    /// The shape's name (`impulse`, `step`, `sine`, `bump`), as the
    /// documents give it.
    pub fn name(self) -> &'static str {
        match self {
            ProfileShape::Impulse => "impulse",
            ProfileShape::Step => "step",
            ProfileShape::Sine => "sine",
            ProfileShape::Bump => "bump",
        }
    }
}

/// An initial profile as a front end takes it: the shape and its
/// parameters, `None` where not given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileRequest {
    /// The shape.
    pub shape: ProfileShape,
    /// The impulse's area (m^2, default 1), the step's height (m, default
    /// 1e-7), the sine's amplitude (m, default 1e-9) or the bump's height
    /// (m, default 1e-6).
    pub amplitude: Option<f64>,
    /// The sine's wavelength, m (default 0.025).
    pub wavelength: Option<f64>,
    /// The bump's length along the rail, m (default 1e-3).
    pub bump_length: Option<f64>,
    /// The start of the bump, m (default 0).
    pub position: Option<f64>,
}

impl ProfileRequest {
    /// Refuses a parameter the shape would ignore (a wavelength but for a
    /// sine, a bump length or a position but for a bump).
    pub fn check_flags(&self) -> Result<()> {
        let given = [
            (WAVELENGTH, self.wavelength.is_some(), ProfileShape::Sine),
            (BUMP_LENGTH, self.bump_length.is_some(), ProfileShape::Bump),
            (POSITION, self.position.is_some(), ProfileShape::Bump),
        ];
        for (field, given, shape) in given {
            if given && self.shape != shape {
                return Err(Error::refused(message![
                    field,
                    " applies to ",
                    PROFILE,
                    format!(" {} only, not to ", shape.name()),
                    PROFILE,
                    format!(" {}", self.shape.name())
                ]));
            }
        }
        Ok(())
    }

    /// The initial profile, its parameters checked (finite; a wavelength
    /// and a bump length > 0) and the defaults applied.
    ///
    /// # Example
    /// ```
    /// use corrugation::analytic::InitialProfile;
    /// use corrugation::analytic::request::{ProfileRequest, ProfileShape};
    /// let bump = ProfileRequest { shape: ProfileShape::Bump, amplitude: None, wavelength: None, bump_length: Some(2e-3), position: None };
    /// assert_eq!(bump.initial_profile().unwrap(), InitialProfile::Bump { length: 2e-3, height: 1e-6, position: 0.0 });
    /// let sine = ProfileRequest { shape: ProfileShape::Sine, ..bump };
    /// assert_eq!(sine.check_flags().unwrap_err().to_string(), "bump_length applies to profile bump only, not to profile sine");
    /// let flat = ProfileRequest { wavelength: Some(0.0), ..sine };
    /// assert_eq!(flat.initial_profile().unwrap_err().to_string(), "wavelength = 0: must be a finite number of metres > 0");
    /// ```
    pub fn initial_profile(&self) -> Result<InitialProfile> {
        let amp = self.amplitude;
        if let Some(a) = amp
            && !a.is_finite()
        {
            return Err(Error::invalid(AMPLITUDE, a, "must be a finite number"));
        }
        let positive = "must be a finite number of metres > 0";
        let wavelength = self.wavelength.unwrap_or(0.025);
        if !(wavelength.is_finite() && wavelength > 0.0) {
            return Err(Error::invalid(WAVELENGTH, wavelength, positive));
        }
        let length = self.bump_length.unwrap_or(1e-3);
        if !(length.is_finite() && length > 0.0) {
            return Err(Error::invalid(BUMP_LENGTH, length, positive));
        }
        let position = self.position.unwrap_or(0.0);
        if !position.is_finite() {
            let reason = "must be a finite number of metres";
            return Err(Error::invalid(POSITION, position, reason));
        }
        Ok(match self.shape {
            ProfileShape::Impulse => InitialProfile::Impulse {
                area: amp.unwrap_or(1.0),
            },
            ProfileShape::Step => InitialProfile::Step {
                height: amp.unwrap_or(1e-7),
            },
            ProfileShape::Sine => InitialProfile::Sine {
                amplitude: amp.unwrap_or(1e-9),
                wavelength,
            },
            ProfileShape::Bump => InitialProfile::Bump {
                length,
                height: amp.unwrap_or(1e-6),
                position,
            },
        })
    }
}

/// Most positions of a grid ([`position_count`]).
pub const MAX_POSITIONS: f64 = 5e7;

/// The number of positions asked for: those of `x`, or the grid 0, dx,
/// ... <= `length` (m), at most [`MAX_POSITIONS`].
///
/// # Example
/// ```
/// use corrugation::analytic::request::position_count;
/// assert_eq!(position_count(Some(&[0.0, 0.5]), None, None).unwrap(), 2);
/// assert_eq!(position_count(None, Some(1.0), Some(0.25)).unwrap(), 5);
/// assert!(position_count(None, Some(1.0), None).is_err());
/// ```
pub fn position_count(x: Option<&[f64]>, length: Option<f64>, dx: Option<f64>) -> Result<usize> {
    match (x, length, dx) {
        (Some(x), _, _) => Ok(x.len()),
        (None, Some(len), Some(dx)) => {
            let positive = "must be a finite number of metres > 0";
            if !(len.is_finite() && len > 0.0) {
                return Err(Error::invalid(LENGTH, len, positive));
            }
            if !(dx.is_finite() && dx > 0.0) {
                return Err(Error::invalid(DX, dx, positive));
            }
            let n = (len / dx).floor() + 1.0;
            if n > MAX_POSITIONS {
                return Err(Error::refused(message![
                    LENGTH,
                    format!(" {len} / "),
                    DX,
                    format!(" {dx} = {n:e} positions: more than 5e7")
                ]));
            }
            Ok(n as usize)
        }
        _ => Err(Error::refused(message![
            "give ",
            X,
            " or both ",
            LENGTH,
            " and ",
            DX
        ])),
    }
}
