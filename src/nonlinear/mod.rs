//! A nonlinear pass: the Hertz contact law and the wear of the instantaneous
//! load instead of their linearisations (docs/model.md, "The nonlinear
//! pass").
//!
//! **Dynamics.** For a physical model (a wheel on the contact on a lumped
//! rail chain, [`crate::physical`]) the linear model's modes already hold
//! the linearised contact spring k_c. Split the contact force as
//!
//! ```text
//! P = P0 + k_c b + N(b),   b = delta - delta0 = z + sum_i (1 - p_i) y_i   (m)
//! ```
//!
//! (b the dynamic compression, the bracket of eq 4). The remainder N acts
//! between wheel and rail like the linear part, so its generalised force on
//! mode i is (p_i - 1) N and eq (1) becomes
//!
//! ```text
//! y_i'' + 2 zeta_i w_i y_i' + w_i^2 y_i = (k_c / m_i)(p_i - 1) (z + n),   n = N(b) / k_c.
//! ```
//!
//! The remainder enters as a correction n (m) to the profile. With the
//! Hertz law P = C_H delta^(3/2) (C_H = P0 / delta0^(3/2), so that
//! dP/d delta = 3 P0 / (2 delta0) = k_c at P0) and r = b / delta0,
//! s = sqrt(1 + r),
//!
//! ```text
//! n(b) = delta0 r^2 (2 s + 1) / (3 (1 + s)^2)     r > -1 (no cancellation)
//! n(b) = -(2/3) delta0 - b                        r <= -1: contact lost, P = 0
//! ```
//!
//! **Integration.** Between grid points the input u = z + n is taken linear
//! in time and integrated exactly (the first-order hold of
//! [`crate::pass::time_domain`]): the part in z is exact as in the linear
//! pass (z is piecewise linear by definition); n is sampled at the grid
//! points, and n_{j+1} depends on the state at x_{j+1}, so each step solves
//! the scalar equation b = base + S n(b) (S the hold's direct weight of
//! u_{j+1} in the bracket) by Newton's method to a few ulps. The hold errs
//! by O((w h)^2) in n only, which is of second order in the amplitude; the
//! error is estimated by step doubling ([`NonlinearPass::run_pass_with_error`]).
//! With n = 0 (the linear law) the step is the linear pass's.
//!
//! **Wear.** T gamma wear with Carter creepage at the fixed traction
//! T = q0 mu P0 ([`crate::physical::wear`]), evaluated at the instantaneous
//! load: the semi-axes a and b scale together (P^(1/3)) and cancel, so
//!
//! ```text
//! dz(P) = dz0 f(q) / f(q0),   q = T / (mu P),   f(q) = 1 - sqrt(1 - q)
//! dz(P) = dz0 / f(q0)           0 < P <= T / mu  (gross slip: the value at T = mu P, an assumption)
//! dz(P) = 0                     P = 0            (no contact, no wear)
//! ```
//!
//! per real pass (times F per model pass). Linearised at P0,
//! d dz / dP = c dz0 / P0 with c = -(1 + s0)/(2 s0), so the profile change
//! -F (dz(P) - dz0) becomes K_b b, eq (4) (tested). The steady wear F dz0 of
//! every pass lowers the rail uniformly; the profile returned leaves it out
//! (as the linear model does) and reports it apart.

use crate::error::{Error, Result, require_positive};
use crate::fit::RationalFit;
use crate::modal::{FilterKind, ModalModel};
use crate::multipass::Simd;
use crate::pass::ContactFilter;
use crate::pass::time_domain::{ModeStep, TimeDomainPass};
use crate::physical::track::TrackDerivation;
use crate::physical::{self, PhysicalParameters};

/// The contact law of a pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContactLaw {
    /// The linearised spring P = P0 + k_c b and the linearised wear K_b b
    /// (the linear model; the force may go negative).
    #[default]
    Linear,
    /// The Hertz law P = C_H delta^(3/2), contact loss at delta <= 0, and
    /// the wear of the instantaneous load.
    Hertz,
}

/// The Hertz law P = C_H delta^(3/2) about its static point (P0, delta0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzLaw {
    /// Static load P0, N.
    pub load: f64,
    /// Static approach delta0, m.
    pub approach: f64,
    /// C_H = P0 / delta0^(3/2), N/m^(3/2).
    pub coefficient: f64,
    /// The tangent stiffness at P0, k_c = 3 P0 / (2 delta0), N/m.
    pub stiffness: f64,
}

impl HertzLaw {
    /// The law through (P0 = `load` N, delta0 = `approach` m).
    ///
    /// # Example
    ///
    /// Table 1's contact (P0 = 66 kN, delta0 = 78.927 um): k_c = 1.2543e9
    /// N/m, and half the compression carries 2^(-3/2) = 0.354 of the load.
    ///
    /// ```
    /// use corrugation::nonlinear::HertzLaw;
    /// let law = HertzLaw::new(66e3, 78.927e-6)?;
    /// assert!((law.stiffness / 1.2543e9 - 1.0).abs() < 1e-4);
    /// let half = law.force(-0.5 * law.approach);
    /// assert!((half / 66e3 - 0.5f64.powf(1.5)).abs() < 1e-14);
    /// assert_eq!(law.force(-2.0 * law.approach), 0.0);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn new(load: f64, approach: f64) -> Result<Self> {
        require_positive("wheel_load", load)?;
        require_positive("approach", approach)?;
        Ok(HertzLaw {
            load,
            approach,
            coefficient: load / approach.powf(1.5),
            stiffness: 1.5 * load / approach,
        })
    }

    /// The contact force P (N) at dynamic compression b (m): C_H (delta0 +
    /// b)^(3/2), 0 where delta0 + b <= 0.
    pub fn force(&self, b: f64) -> f64 {
        let r = b / self.approach;
        if r <= -1.0 {
            0.0
        } else {
            self.load * (1.0 + r) * (1.0 + r).sqrt()
        }
    }

    /// The remainder n = (P - P0 - k_c b) / k_c (m) and its slope dn/db
    /// (module docs; no cancellation at small b).
    ///
    /// # Example
    ///
    /// At small compression n = delta0 r^2 / 4 (r = b / delta0); where
    /// contact is lost P = 0, so n = -P0 / k_c - b = -(2/3) delta0 - b.
    ///
    /// ```
    /// use corrugation::nonlinear::HertzLaw;
    /// let law = HertzLaw::new(66e3, 78.927e-6)?;
    /// let (n, dn) = law.remainder(1e-4 * law.approach);
    /// assert!((n / (law.approach * 1e-8 / 4.0) - 1.0).abs() < 1e-4);
    /// assert!((dn / 0.5e-4 - 1.0).abs() < 1e-4);
    /// let b = -1.5 * law.approach;
    /// let (lost, slope) = law.remainder(b);
    /// assert!((lost - (-(2.0 / 3.0) * law.approach - b)).abs() < 1e-20);
    /// assert_eq!(slope, -1.0);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn remainder(&self, b: f64) -> (f64, f64) {
        let (n, dn, _) = self.remainder_with_curvature(b);
        (n, dn)
    }

    /// n, dn/db and d^2n/db^2 = 1 / (2 delta0 sqrt(1 + r)) (1/m; 0 where
    /// contact is lost, where n is linear in b).
    pub fn remainder_with_curvature(&self, b: f64) -> (f64, f64, f64) {
        let r = b / self.approach;
        if r <= -1.0 {
            return (-(2.0 / 3.0) * self.approach - b, -1.0, 0.0);
        }
        let s = (1.0 + r).sqrt();
        let inv = 1.0 / (1.0 + s);
        let dn = r * inv;
        (
            self.approach * (1.0 / 3.0) * dn * dn * (2.0 * s + 1.0),
            dn,
            0.5 / (self.approach * s),
        )
    }
}

/// T gamma wear with Carter creepage at the instantaneous load and a fixed
/// traction (module docs), per model pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WearLaw {
    /// Static load P0, N.
    pub load: f64,
    /// The traction ratio at P0, q0 = T / (mu P0).
    pub traction_ratio: f64,
    /// Steady wear per model pass, F dz0 (m).
    pub steady_wear: f64,
    /// f(q0) = 1 - sqrt(1 - q0).
    reference: f64,
    /// 1 + sqrt(1 - q0).
    reference_root: f64,
}

/// f(q) = 1 - sqrt(1 - q), formed as q / (1 + sqrt(1 - q)); 1 at q >= 1.
fn creep_factor(q: f64) -> f64 {
    if q >= 1.0 {
        1.0
    } else {
        q / (1.0 + (1.0 - q).sqrt())
    }
}

impl WearLaw {
    /// The law of a site (`params`): P0, q0 and F dz0 from
    /// [`FrictionalWear`](crate::physical::FrictionalWear) at the nominal
    /// contact.
    ///
    /// # Example
    ///
    /// Table 1 (q0 = 0.1): at P0 the depth is the steady wear and the
    /// variation zero; at half the load q = 0.2 and the depth is
    /// f(0.2) / f(0.1) = 2.0573 times it; no contact, no wear.
    ///
    /// ```
    /// use corrugation::nonlinear::WearLaw;
    /// use corrugation::physical::{PhysicalParameters, derive};
    /// let p = PhysicalParameters::table1();
    /// let w = WearLaw::of(&p, derive(&p)?.wear.steady_wear_per_pass);
    /// assert_eq!(w.variation(p.wheel_load), 0.0);
    /// let f = |q: f64| 1.0 - (1.0 - q).sqrt();
    /// let half = w.depth(0.5 * p.wheel_load) / w.steady_wear;
    /// assert!((half - f(0.2) / f(0.1)).abs() < 1e-12 && (half - 2.0573).abs() < 1e-4);
    /// assert_eq!(w.depth(0.0), 0.0);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn of(params: &PhysicalParameters, steady_wear_per_real_pass: f64) -> Self {
        let q0 = params.traction_ratio;
        WearLaw {
            load: params.wheel_load,
            traction_ratio: q0,
            steady_wear: steady_wear_per_real_pass * params.wear_acceleration,
            reference: creep_factor(q0),
            reference_root: 1.0 + (1.0 - q0).sqrt(),
        }
    }

    /// The wear depth of one model pass at load `p` (N): F dz(P), m.
    pub fn depth(&self, p: f64) -> f64 {
        self.steady_wear * (self.ratio(p))
    }

    /// dz(P) / dz0 = f(q) / f(q0) with q = q0 x, x = P0 / P: formed as
    /// x (1 + sqrt(1 - q0)) / (1 + sqrt(1 - q)) (one division, one root);
    /// 1 / f(q0) at q >= 1 (gross slip); 0 at P <= 0.
    fn ratio(&self, p: f64) -> f64 {
        if p <= 0.0 {
            return 0.0;
        }
        let x = self.load / p;
        let q = self.traction_ratio * x;
        if q >= 1.0 {
            1.0 / self.reference
        } else {
            x * self.reference_root / (1.0 + (1.0 - q).sqrt())
        }
    }

    /// The profile change of one model pass beyond the steady wear,
    /// -F (dz(P) - dz0) (m; positive where less than the steady depth is
    /// worn).
    pub fn variation(&self, p: f64) -> f64 {
        -self.steady_wear * (self.ratio(p) - 1.0)
    }
}

/// The result of one nonlinear pass.
#[derive(Debug, Clone, PartialEq)]
pub struct PassOutput {
    /// The profile after the pass, z_k = z_{k-1} - F (dz(P) - dz0) (Hertz)
    /// or z_{k-1} + K_b b (linear), m: the steady wear left out.
    pub profile: Vec<f64>,
    /// The contact force P at each grid point, N.
    pub force: Vec<f64>,
    /// The steady wear of the pass, F dz0 (m), left out of `profile`.
    pub steady_wear: f64,
    /// Share of the grid points with P = 0 (contact lost).
    pub contact_loss_fraction: f64,
    /// max P / P0.
    pub max_force_ratio: f64,
}

/// A pass with its step-doubling error estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatedPass {
    /// The pass on the grid.
    pub pass: PassOutput,
    /// 2 max_j |z_h(x_j) - z_{h/2}(x_j)| ([`DOUBLING_FACTOR`]): the estimated max-norm error
    /// of the profile from the hold of n (m).
    pub profile_error: f64,
    /// The same for the force, N.
    pub force_error: f64,
}

/// The error of the pass on the grid per unit difference from the pass on
/// the half grid. The hold errs by O(h^2) where n is smooth (Richardson:
/// 4/3 of the difference), but at contact loss and regain n has a kink and
/// the order drops locally; the first-order factor 2 covers both (tested
/// against a reference on dx / 16).
pub const DOUBLING_FACTOR: f64 = 2.0;

/// The most Newton steps of one grid step.
const MAX_NEWTON: usize = 30;

/// A nonlinear pass of a physical model on a uniform grid (module docs).
/// Plain multiplies and adds (no `f64::mul_add`, which is a library call
/// without the FMA target feature).
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearPass {
    model: ModalModel,
    modal: TimeDomainPass,
    half: TimeDomainPass,
    law: HertzLaw,
    wear: WearLaw,
    dx: f64,
    /// The instruction set of the wavefront ([`NonlinearPass::run_passes`]),
    /// resolved: never `Auto`.
    simd: Simd,
}

impl NonlinearPass {
    /// Derives the model from `params` ([`physical::derive`]) and prepares
    /// the pass on a grid of spacing `dx` (m).
    ///
    /// # Example
    ///
    /// Table 1: the Hertz law's tangent at P0 is the modal model's contact
    /// stiffness, 1.25432e9 N/m.
    ///
    /// ```
    /// use corrugation::nonlinear::NonlinearPass;
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// assert!((pass.law().stiffness / 1.25432e9 - 1.0).abs() < 5e-6);
    /// assert!((pass.law().stiffness / pass.model().contact_stiffness() - 1.0).abs() < 1e-12);
    /// assert_eq!(pass.dx(), 2e-4);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn new(params: &PhysicalParameters, dx: f64) -> Result<Self> {
        let d = physical::derive(params)?;
        let law = HertzLaw::new(params.wheel_load, d.contact.approach)?;
        let wear = WearLaw::of(params, d.wear.steady_wear_per_pass);
        NonlinearPass::from_model(d.model, law, wear, dx)
    }

    /// The Hertz pass of a linear model `model` of the pass dynamics whose
    /// contact spring is the tangent of `law` at P0: a physical model's
    /// modes, or a fitted model of a track's closed-loop D(s) = k_c G / (1 +
    /// k_c G) ([`NonlinearPass::on_track`]). The remainder trick of the
    /// module docs needs only that the model's input be the profile seen by
    /// the linear contact spring, which both are (docs/model.md, "The Hertz
    /// pass on a track"). Refuses a model with a contact filter (the Hertz
    /// pass has none), a contact stiffness that is not the law's tangent (to
    /// 1e-9), and a wear law whose nominal load is not the law's.
    ///
    /// # Example
    ///
    /// Table 1's own parts ([`NonlinearPass::new`] builds its pass so): a
    /// 1 um sine stays in contact, its largest force a little above P0.
    ///
    /// ```
    /// use corrugation::nonlinear::{ContactLaw, HertzLaw, NonlinearPass, WearLaw};
    /// use corrugation::physical::{PhysicalParameters, derive};
    /// let p = PhysicalParameters::table1();
    /// let d = derive(&p)?;
    /// let law = HertzLaw::new(p.wheel_load, d.contact.approach)?;
    /// let wear = WearLaw::of(&p, d.wear.steady_wear_per_pass);
    /// let pass = NonlinearPass::from_model(d.model, law, wear, 2e-4)?;
    /// let z: Vec<f64> = (0..800).map(|j| 1e-6 * (0.17 * j as f64).sin()).collect();
    /// let out = pass.run_pass(1.0, &z, ContactLaw::Hertz)?;
    /// assert_eq!(out.contact_loss_fraction, 0.0);
    /// assert!(out.max_force_ratio > 1.0 && out.max_force_ratio < 1.1, "{}", out.max_force_ratio);
    /// // A contact stiffness that is not the law's tangent is refused.
    /// let off = HertzLaw::new(p.wheel_load, 1.1 * d.contact.approach)?;
    /// assert!(NonlinearPass::from_model(pass.model().clone(), off, wear, 2e-4).is_err());
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn from_model(model: ModalModel, law: HertzLaw, wear: WearLaw, dx: f64) -> Result<Self> {
        if !matches!(model.contact_filter_kind(), None | Some(FilterKind::None)) {
            return Err(Error::refused(
                "the Hertz pass has no contact filter: give a model without one (contact_filter                  = \"none\")",
            ));
        }
        let k = model.contact_stiffness();
        if (k / law.stiffness - 1.0).abs() > 1e-9 {
            return Err(Error::invalid(
                "contact_stiffness",
                k,
                format!(
                    "is not the Hertz law's tangent 3 P0 / (2 delta0) = {} N/m",
                    law.stiffness
                ),
            ));
        }
        if wear.load != law.load {
            return Err(Error::invalid(
                "wheel_load",
                wear.load,
                format!(
                    "the wear law's load is not the Hertz law's P0 = {} N",
                    law.load
                ),
            ));
        }
        let modal = TimeDomainPass::new(&model, dx)?;
        let half = TimeDomainPass::new(&model, 0.5 * dx)?;
        let simd = Simd::Auto.resolve()?;
        Ok(NonlinearPass {
            model,
            modal,
            half,
            law,
            wear,
            dx,
            simd,
        })
    }

    /// The Hertz pass on a track (`d`, a physical file with a `[track]`):
    /// the fitted model of its pass dynamics `fit`
    /// ([`TrackDerivation::fitted_model`], the closed-loop D(s) with the
    /// linear contact spring in it), the Hertz law of its nominal contact
    /// and the wear law of its wheel, contact and wear keys. Refuses a file
    /// with the contact filter on (the Hertz pass has none: give
    /// `contact_filter = "none"`).
    pub fn on_track(d: &TrackDerivation, fit: RationalFit, dx: f64) -> Result<Self> {
        if d.transfer.filter() != ContactFilter::None {
            return Err(Error::refused(
                "the Hertz pass has no contact filter: set contact_filter = \"none\" in the \
                 physical file",
            ));
        }
        let law = HertzLaw::new(d.contact.load, d.contact.approach)?;
        let wear = WearLaw::of(&d.parameters, d.wear.steady_wear_per_pass);
        NonlinearPass::from_model(d.fitted_model(fit)?, law, wear, dx)
    }

    /// The same pass with its wavefront ([`NonlinearPass::run_passes`]) on
    /// the instruction set `simd` (default: the best of this CPU). Every
    /// choice gives the same bits; refuses one this CPU lacks.
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::Simd;
    /// use corrugation::nonlinear::{ContactLaw, NonlinearPass};
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// let z0: Vec<f64> = (0..500).map(|j| 1e-7 * (0.17 * j as f64).sin()).collect();
    /// let fast = pass.run_passes(&[1.0; 3], &z0, ContactLaw::Hertz)?;
    /// let scalar = pass.clone().with_simd(Simd::Scalar)?;
    /// assert_eq!(scalar.simd(), Simd::Scalar);
    /// assert_eq!(scalar.run_passes(&[1.0; 3], &z0, ContactLaw::Hertz)?, fast);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn with_simd(mut self, simd: Simd) -> Result<Self> {
        self.simd = simd.resolve()?;
        Ok(self)
    }

    /// The instruction set of the wavefront (resolved: never `Auto`).
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// The modal model (the linear model of the same site).
    pub fn model(&self) -> &ModalModel {
        &self.model
    }

    /// The Hertz law about P0.
    pub fn law(&self) -> &HertzLaw {
        &self.law
    }

    /// The wear law.
    pub fn wear(&self) -> &WearLaw {
        &self.wear
    }

    /// Grid spacing, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// One pass at speed ratio `speed_ratio` over `input` = z_{k-1} (m, on
    /// the grid, the modes at rest at x = 0) with the contact law `law`.
    ///
    /// # Example
    ///
    /// Table 1 on a 10 nm sine at 74.5 mm over 1.2 m: the dynamic
    /// compression builds up to about 44 times the amplitude, so the contact
    /// force of the Hertz pass peaks at 1.0084 P0 and never leaves the rail
    /// (P0 / k_c = 52.6 um is far away).
    ///
    /// ```
    /// use corrugation::nonlinear::{ContactLaw, NonlinearPass};
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// let z: Vec<f64> = (0..6000)
    ///     .map(|j| 1e-8 * (std::f64::consts::TAU * j as f64 * 2e-4 / 0.0745).sin())
    ///     .collect();
    /// let out = pass.run_pass(1.0, &z, ContactLaw::Hertz)?;
    /// assert_eq!(out.contact_loss_fraction, 0.0);
    /// assert!((out.max_force_ratio - 1.0084).abs() < 1e-4, "{}", out.max_force_ratio);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn run_pass(&self, speed_ratio: f64, input: &[f64], law: ContactLaw) -> Result<PassOutput> {
        self.run_on(&self.modal, speed_ratio, input, law)
    }

    /// [`NonlinearPass::run_pass`] and the same pass on the grid of dx / 2
    /// (the profile interpolated linearly, which is the same profile): the
    /// error of the pass on the grid is estimated as [`DOUBLING_FACTOR`]
    /// times the difference at the common points.
    ///
    /// # Example
    ///
    /// A 1 um sine over 0.6 m: the estimate is a small share of the
    /// profile change (the hold's error is of second order in w dx / V).
    ///
    /// ```
    /// use corrugation::nonlinear::{ContactLaw, NonlinearPass};
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// let z: Vec<f64> = (0..3000)
    ///     .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * 2e-4 / 0.0745).sin())
    ///     .collect();
    /// let e = pass.run_pass_with_error(1.0, &z, ContactLaw::Hertz)?;
    /// let change = e.pass.profile.iter().zip(&z).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    /// assert!(e.profile_error > 0.0 && e.profile_error < 1e-2 * change, "{} {change}", e.profile_error);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn run_pass_with_error(
        &self,
        speed_ratio: f64,
        input: &[f64],
        law: ContactLaw,
    ) -> Result<EstimatedPass> {
        let pass = self.run_on(&self.modal, speed_ratio, input, law)?;
        let fine = refine(input);
        let half = self.run_on(&self.half, speed_ratio, &fine, law)?;
        let diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .enumerate()
                .map(|(j, x)| (x - b[2 * j]).abs())
                .fold(0.0, f64::max)
                * DOUBLING_FACTOR
        };
        Ok(EstimatedPass {
            profile_error: diff(&pass.profile, &half.profile),
            force_error: diff(&pass.force, &half.force),
            pass,
        })
    }

    fn run_on(
        &self,
        modal: &TimeDomainPass,
        speed_ratio: f64,
        input: &[f64],
        law: ContactLaw,
    ) -> Result<PassOutput> {
        if input.is_empty() {
            return Err(Error::invalid(
                "profile",
                "[]",
                "at least one grid point is needed",
            ));
        }
        let c = modal.coefficients(speed_ratio)?;
        let weights = modal.output_weights();
        let velocity = modal.velocity_weights();
        let mut stepper = Stepper::new(&c.modes, [&weights, &velocity], &self.law, law);
        let mut profile = Vec::with_capacity(input.len());
        let mut force = Vec::with_capacity(input.len());
        for (j, &z) in input.iter().enumerate() {
            let b = if j == 0 {
                stepper.start(z)
            } else {
                stepper.step(z)?
            };
            let p = match law {
                ContactLaw::Linear => self.law.load + self.law.stiffness * b,
                // P0 + k_c (b + n(b)) = C_H (delta0 + b)^(3/2) (tested), with
                // the n of the step: no second square root.
                ContactLaw::Hertz if b <= -self.law.approach => 0.0,
                ContactLaw::Hertz => {
                    (self.law.load + self.law.stiffness * (b + stepper.n_prev)).max(0.0)
                }
            };
            if law == ContactLaw::Linear {
                profile.push(z + self.model.wear_gain * b);
            }
            force.push(p);
        }
        // The wear does not feed back: its root and divisions run in a loop
        // of their own, off the latency of the recursion above.
        if law == ContactLaw::Hertz {
            profile.extend(
                input
                    .iter()
                    .zip(&force)
                    .map(|(&z, &p)| z + self.wear.variation(p)),
            );
        }
        Ok(self.summarise(profile, force, law))
    }

    /// The output of a pass from its profile and force.
    fn summarise(&self, profile: Vec<f64>, force: Vec<f64>, law: ContactLaw) -> PassOutput {
        let lost = force.iter().filter(|&&p| p <= 0.0).count();
        let max = force.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let points = force.len() as f64;
        PassOutput {
            profile,
            force,
            steady_wear: match law {
                ContactLaw::Linear => 0.0,
                ContactLaw::Hertz => self.wear.steady_wear,
            },
            contact_loss_fraction: lost as f64 / points,
            max_force_ratio: max / self.law.load,
        }
    }
}

/// The profile on the grid of half the spacing: the grid points and the
/// midpoints of the linear interpolation.
fn refine(z: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * z.len());
    for (j, &v) in z.iter().enumerate() {
        out.push(v);
        if let Some(&next) = z.get(j + 1) {
            out.push(0.5 * (v + next));
        }
    }
    out
}

/// The state of one pass along the grid: the modal coordinates and the
/// last input u = z + n.
struct Stepper<'a> {
    steps: &'a [ModeStep],
    weights: &'a [f64],
    /// The weights w'_i of v_i in the bracket (a fitted model's sections;
    /// zero for modes, whose terms are then left out, not added as 0).
    velocity: &'a [f64],
    /// Whether any w'_i is not zero.
    has_velocity: bool,
    law: &'a HertzLaw,
    contact: ContactLaw,
    /// S = sum_i (1 - p_i) b_cur_i[0].
    direct: f64,
    y: Vec<f64>,
    v: Vec<f64>,
    u_prev: f64,
    n_prev: f64,
    /// n two grid points back (the guess extrapolates n linearly).
    n_prev2: f64,
    /// 1 / delta0, 1/m.
    inv_approach: f64,
}

impl<'a> Stepper<'a> {
    fn new(
        steps: &'a [ModeStep],
        [weights, velocity]: [&'a [f64]; 2],
        law: &'a HertzLaw,
        contact: ContactLaw,
    ) -> Self {
        let mut direct: f64 = steps.iter().zip(weights).map(|(s, w)| w * s.b_cur[0]).sum();
        let has_velocity = velocity.iter().any(|&w| w != 0.0);
        if has_velocity {
            direct += steps
                .iter()
                .zip(velocity)
                .map(|(s, w)| w * s.b_cur[1])
                .sum::<f64>();
        }
        Stepper {
            steps,
            weights,
            velocity,
            has_velocity,
            law,
            contact,
            direct,
            y: vec![0.0; steps.len()],
            v: vec![0.0; steps.len()],
            u_prev: 0.0,
            n_prev: 0.0,
            n_prev2: 0.0,
            inv_approach: 1.0 / law.approach,
        }
    }

    /// n(b) and dn/db of the contact law.
    fn remainder(&self, b: f64) -> (f64, f64) {
        match self.contact {
            ContactLaw::Linear => (0.0, 0.0),
            ContactLaw::Hertz => self.law.remainder(b),
        }
    }

    /// x = 0: the modes at rest, b = z.
    fn start(&mut self, z: f64) -> f64 {
        let (n, _) = self.remainder(z);
        self.u_prev = z + n;
        self.n_prev = n;
        self.n_prev2 = n;
        z
    }

    /// One grid step to input z: solves b = base + S n(b), advances the
    /// modes with u = z + n(b), returns b. The velocity terms are compiled
    /// in only where the model has them (a fitted model's sections), so
    /// that the modes' step has no branch per mode.
    fn step(&mut self, z: f64) -> Result<f64> {
        if self.has_velocity {
            self.step_with::<true>(z)
        } else {
            self.step_with::<false>(z)
        }
    }

    /// sum_i w'_i v_i over the sections with a velocity term.
    fn velocity_sum(&self) -> f64 {
        (self.v.iter().zip(self.velocity))
            .filter(|(_, w)| **w != 0.0)
            .map(|(v, w)| w * v)
            .sum()
    }

    /// [`Stepper::step`], with the velocity terms where `VELOCITY`.
    #[inline(always)]
    fn step_with<const VELOCITY: bool>(&mut self, z: f64) -> Result<f64> {
        let up = self.u_prev;
        let mut base = z;
        for (((s, y), v), w) in self
            .steps
            .iter()
            .zip(self.y.iter_mut())
            .zip(self.v.iter_mut())
            .zip(self.weights)
        {
            let (y0, v0) = (*y, *v);
            *y = s.phi[0][0] * y0 + s.phi[0][1] * v0 + s.b_prev[0] * up;
            *v = s.phi[1][0] * y0 + s.phi[1][1] * v0 + s.b_prev[1] * up;
            base += w * *y;
        }
        if VELOCITY {
            base += self.velocity_sum();
        }
        base += self.direct * z;
        let n = self.solve(base)?;
        let u = z + n;
        let mut b = z;
        for (((s, y), v), w) in self
            .steps
            .iter()
            .zip(self.y.iter_mut())
            .zip(self.v.iter_mut())
            .zip(self.weights)
        {
            *y += s.b_cur[0] * u;
            *v += s.b_cur[1] * u;
            b += w * *y;
        }
        if VELOCITY {
            b += self.velocity_sum();
        }
        self.u_prev = u;
        self.n_prev2 = self.n_prev;
        self.n_prev = n;
        Ok(b)
    }

    /// Newton's method on g(b) = b - base - S n(b), from n extrapolated
    /// linearly from the last two grid points; returns n(b) at the root (0
    /// for the linear law).
    ///
    /// Each step takes one square root and no division: with
    /// s = sqrt(1 + b / delta0) (1 / delta0 precomputed), n' = s - 1 (=
    /// r / (1 + s); its rounding, an ulp of s, puts an error of an ulp of b
    /// into n, below the rounding of b itself) and n = delta0 n'^2 (2 s + 1)
    /// / 3; the Newton division by g' = 1 - S n' is replaced by the
    /// multiplication by 1 + S n', which leaves a relative error (S n')^2
    /// in the step (|S| is of order (w h)^2, ~1e-4; the stopping test counts
    /// it).
    ///
    /// Stopping: after a step d, Newton's error is at most
    /// |g''| d^2 / (2 |g'|) with g'' = -S n'' and |g'| = |1 - S n'| >= 1/2,
    /// n'' = 1 / (2 delta0 s); the iteration stops when that bound (and
    /// n'' d^2 / 2, the error of n taken at the root to first order in the
    /// last step) plus |d| (S n')^2 is below 4 ulps of |b| + delta0, or the
    /// step itself is. The bounds are compared as products (no division).
    fn solve(&self, base: f64) -> Result<f64> {
        if self.contact == ContactLaw::Linear {
            return Ok(0.0);
        }
        let (s, d0) = (self.direct, self.law.approach);
        let mut b = base + s * (2.0 * self.n_prev - self.n_prev2);
        for _ in 0..MAX_NEWTON {
            let r = b * self.inv_approach;
            let (n, dn, root) = if r <= -1.0 {
                (-(2.0 / 3.0) * d0 - b, -1.0, f64::INFINITY)
            } else {
                let root = (1.0 + r).sqrt();
                let dn = root - 1.0;
                (d0 * (1.0 / 3.0) * dn * dn * (2.0 * root + 1.0), dn, root)
            };
            let sdn = s * dn;
            let step = (b - base - s * n) * (1.0 + sdn);
            b -= step;
            let tol = 4.0 * f64::EPSILON * (b.abs() + d0);
            // n'' d^2 / 2 <= tol and |S| n'' d^2 <= tol, times 2 delta0 s.
            let half_d2 = 0.5 * step * step;
            let scale = tol * d0 * root;
            let quasi = step.abs() * sdn * sdn;
            if step.abs() <= tol
                || (half_d2 <= scale && 2.0 * s.abs() * half_d2 <= scale && quasi <= tol)
            {
                return Ok(n - dn * step);
            }
        }
        Err(Error::Accuracy {
            reason: format!(
                "the contact compression did not converge in {MAX_NEWTON} Newton steps at \
                 b = {b} m (the grid is too coarse for the contact: refine dx)"
            ),
        })
    }
}

mod protocol;
mod simd;
mod wavefront;
pub use protocol::HertzSummary;
pub use simd::LANES;
pub use wavefront::ObservedPass;

#[cfg(test)]
mod tests;
