//! # corrugation
//!
//! Predicts how wear-type rail corrugation grows when the speed of each wheel
//! pass varies, after the feedback model of the paper
//! "Investigation into the effect of speed variation on the growth of
//! wear-type rail corrugation" (its figure 1):
//!
//! | stage of figure 1, or the analysis built on it | module |
//! |---|---|
//! | I: modal wheel/rail dynamics, eq (1)-(3) | [`modal`] |
//! | II-III: contact mechanics and wear, eq (4)-(6); Table 1 to the modal model | [`physical`] |
//! | one pass: transfer function eq (7)-(11), and the exact time-domain pass | [`pass`] |
//! | IV: the multi-pass feedback, simulated in the time domain, eq (1) + (4) per pass | [`multipass`] |
//! | initial profiles and input files of the simulation | [`profile`] |
//! | amplitude spectra and the growth-rate fit (figs 3-7) | [`spectrum`] |
//! | speed distributions, eq (30)-(32), (37) | [`speed`] |
//! | expected growth under speed distributions, eq (12)-(13), (33)-(37) | [`growth`] |
//! | analytic n-pass profiles: residues of W(s) Z_0(s), eq (14)-(29) | [`analytic`] |
//! | the paper's figures and claims, and the report | [`paper`], [`figures`] |
//! | beyond the paper: the best speed policy (minimax LP) | [`optimize`] |
//! | one-third-octave roughness levels (EN 15610 convention) | [`roughness`] |
//! | site assessment: observed speeds, spectrum forecast, time to a limit | [`site`] |
//! | input files: speed ratios, speed logs, profiles, one-third-octave spectra (docs/formats.md) | [`formats`] |
//!
//! ## Conventions
//!
//! * SI units throughout: metres, seconds, kilograms, newtons, Hz for
//!   frequencies named `*_hz`, rad/s for angular frequencies `omega`.
//! * x is the distance along the rail, t = x / V the "mean-speed time"; a
//!   frequency f at mean speed is a wavelength V / f.
//! * z is rail height (up). The speed ratio a of a pass is its speed over the
//!   mean speed V.
//! * Growth is carried as logarithms (ln|A|), never as |A| - 1.
#![warn(missing_docs)]

pub mod analytic;
pub mod error;
pub mod figures;
pub mod formats;
pub mod growth;
pub mod modal;
pub mod multipass;
mod numeric;
pub mod optimize;
pub mod paper;
pub mod pass;
pub mod physical;
pub mod profile;
pub mod roughness;
pub mod site;
pub mod spectrum;
pub mod speed;

pub use error::{Error, Result};
pub use modal::{ModalModel, Mode};
pub use pass::PassTransfer;
