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
//! | initial profiles of the simulation (sine, step, bump, one-third-octave roughness) | [`profile`] |
//! | amplitude spectra and the growth-rate fit (figs 3-7) | [`spectrum`] |
//! | speed distributions, eq (30)-(32), (37) | [`speed`] |
//! | expected growth under speed distributions, eq (12)-(13), (33)-(37) | [`growth`] |
//! | analytic n-pass profiles: residues of W(s) Z_0(s), eq (14)-(29) | [`analytic`] |
//! | the paper's figures and claims, and the report | [`paper`], [`figures`] |
//! | beyond the paper: the best speed policy (minimax LP) | [`optimize`] |
//! | one-third-octave roughness levels (EN 15610 convention) | [`roughness`] |
//! | site assessment: observed speeds, spectrum forecast, time to a limit | [`site`] |
//! | rational fits of a frequency response (vector fitting), for the time domain | [`fit`] |
//! | input files: speed ratios, speed logs, profiles, one-third-octave spectra (docs/formats.md) | [`formats`] |
//! | the data of the dynamics, below everything that computes with them: rational sections, the contact filter, lumped layers | [`sections`], [`contact_filter`], [`layers`] |
//!
//! ## User guide
//!
//! Every command of the `corrugation` program is a thin layer over the
//! functions below; each takes typed inputs and returns a typed result (no
//! files, no terminal). Numbers in the examples are the crate's documented
//! results for the paper's Table 1 (`docs/model.md`).
//!
//! ### A model
//!
//! The preset `table1` is the paper's Table 1 read as `docs/readings.md`
//! says: Hertz contact, a lumped wheel/rail chain and the frictional-work
//! wear gain, derived by [`physical::derive`]. Its contact mode is at
//! 297.57 Hz with damping ratio 0.0021, and K_b = 1.985e-7 per real pass.
//!
//! ```
//! let model = corrugation::physical::table1_model();
//! assert!((model.modes()[0].frequency_hz - 297.572).abs() < 1e-3);
//! assert_eq!(model.min_damping_ratio(), 0.0021);
//! assert!((model.wear_gain() / 1.98497e-7 - 1.0).abs() < 1e-5);
//! // The same model as the TOML file every command reads:
//! let text = model.to_toml_string();
//! assert_eq!(corrugation::ModalModel::from_toml_str(&text).unwrap(), model);
//! ```
//!
//! ### Its response to one pass
//!
//! ln|A(i w; a)| of eq (8), exact in all modes and formed without the
//! cancellation of |A| - 1 ([`PassTransfer::log_gain`]). At constant speed
//! it peaks at 298.196 Hz with 2.3194e-5 per pass.
//!
//! ```
//! use corrugation::PassTransfer;
//! let model = corrugation::physical::table1_model();
//! let tf = PassTransfer::new(&model);
//! let w = std::f64::consts::TAU * 298.196;
//! assert!((tf.log_gain(w, 1.0) / 2.31936e-5 - 1.0).abs() < 1e-4);
//! // Speed scaling, A(i w; a) = A(i a w; 1):
//! assert!((tf.log_gain(w, 1.05) - tf.log_gain(1.05 * w, 1.0)).abs() < 1e-18);
//! ```
//!
//! ### Growth under a speed distribution
//!
//! G_r = max_w exp(E[ln|A(i w; x)|]) - 1 (eq 13, 33-34 with the factor n
//! restored), by [`growth::growth_rate`]. A normal spread of 5 % lowers G_r
//! from 2.3194e-5 to 1.4836e-6 per pass and moves the peak from 298.2 Hz
//! (74.5 mm at 22.22 m/s) to 317.8 Hz: the grind interval is 15.6 times
//! as long ([`growth::grind_interval_factor`]).
//!
//! ```
//! use corrugation::growth::{GrowthOptions, grind_interval_factor, growth_rate};
//! use corrugation::speed::SpeedDistribution;
//! let model = corrugation::physical::table1_model();
//! let opts = GrowthOptions::default();
//! let constant = growth_rate(&model, &SpeedDistribution::Constant, &opts).unwrap();
//! let spread = growth_rate(&model, &SpeedDistribution::Normal { std: 0.05 }, &opts).unwrap();
//! assert!((constant.growth_rate / 2.31939e-5 - 1.0).abs() < 1e-4);
//! assert!((constant.peak_wavelength_m - 0.07451).abs() < 1e-4);
//! assert!((spread.growth_rate / 1.48355e-6 - 1.0).abs() < 1e-4);
//! assert!((spread.peak_frequency_hz - 317.85).abs() < 0.01);
//! let f = grind_interval_factor(constant.log_gain_peak, spread.log_gain_peak);
//! assert!((f.factor.unwrap() - 15.63).abs() < 0.01);
//! ```
//!
//! ### A simulation and the analytic profile
//!
//! The time-domain multi-pass simulation ([`multipass::simulate`], eq (1)
//! and (4) per pass) and the analytic solution by residues
//! ([`analytic::AnalyticSolution`], eq (14)-(29)) are independent methods:
//! for a 1 um sine of 74.5 mm after five passes at different speeds on the
//! accelerated model (F = 1000) they agree to about 1e-6 of the amplitude,
//! the simulator's grid error at dx = 0.2 mm.
//!
//! ```
//! use corrugation::analytic::{AnalyticSolution, InitialProfile};
//! use corrugation::multipass::{SimulationOptions, simulate};
//! let model = corrugation::physical::table1_model().accelerated(1000.0).unwrap();
//! let (dx, n, wavelength) = (2e-4, 5000, 0.0745);
//! let z0: Vec<f64> = (0..n)
//!     .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * dx / wavelength).sin())
//!     .collect();
//! let speeds = [1.0, 1.05, 0.97, 1.02, 0.99];
//! let sim = simulate(&model, dx, &z0, &speeds, &SimulationOptions::default()).unwrap();
//! let profile = InitialProfile::Sine { amplitude: 1e-6, wavelength };
//! let exact = AnalyticSolution::new(&model, &speeds, profile).unwrap();
//! let x: Vec<f64> = (0..n).step_by(250).map(|j| j as f64 * dx).collect();
//! let z = exact.profile_at(&x).unwrap();
//! for (k, j) in (0..n).step_by(250).enumerate() {
//!     let simulated = sim.profile[j] * sim.log_scale.exp();
//!     assert!((simulated - z.z[k]).abs() < 2e-12, "x = {}", x[k]);
//! }
//! assert!(z.error_estimate < 1e-15);
//! ```
//!
//! ### The best speed policy
//!
//! [`optimize::assess`] finds the distribution of speed ratios within
//! limits with the least peak growth (a minimax linear program, verified on
//! a fine grid) and compares it with the conventional distributions: see
//! its example. [`optimize::optimal_policy`] gives the policy alone.
//!
//! ### A site assessment
//!
//! [`site::assess`] takes observed speeds (m/s), optionally a measured
//! roughness profile and a limit, and gives the growth under the observed,
//! constant and optimal speeds, the one-third-octave forecast and the time
//! to the limit: see its example. The file formats of measured data are
//! read by [`formats`] (one parser per format, `docs/formats.md`):
//!
//! ```
//! use corrugation::formats::{SpeedUnit, parse_speed_log};
//! let speeds = parse_speed_log("pass,speed_kmh\n1,72\n2,90\n", None).unwrap();
//! assert_eq!(speeds, vec![20.0, 25.0]);
//! let bare = parse_speed_log("20\n25\n", Some(SpeedUnit::Ms)).unwrap();
//! assert_eq!(bare, speeds);
//! ```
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
pub mod budget;
pub mod contact_filter;
pub mod error;
pub mod estimate;
pub mod figures;
pub mod fit;
pub mod formats;
pub mod growth;
pub mod layers;
pub mod modal;
pub mod model_document;
pub mod multipass;
pub mod nonlinear;
mod numeric;
pub mod optimize;
pub mod paper;
pub mod pass;
pub mod physical;
pub mod plausible;
pub mod profile;
pub mod roughness;
pub mod sections;
pub mod site;
pub mod spectrum;
pub mod speed;
pub mod tables;
pub mod toml_kind;
pub mod track;
pub mod train;

pub use error::{Error, Result};
pub use modal::{ModalModel, ModalModelParts, Mode};
pub use pass::PassTransfer;
