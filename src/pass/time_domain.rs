//! One pass in the time domain: eq (1) integrated along the rail, eq (4) applied.
//!
//! Each mode obeys, in the wheel's time tau = x / (a V) (a = speed ratio of the pass),
//!
//! ```text
//! y_i'' + 2 zeta_i w_i y_i' + w_i^2 y_i = (k_c / m_i)(p_i - 1) z(x)            eq (1)
//! z_k(x) = z_{k-1}(x) + K_b [ z_{k-1}(x) + sum_i (1 - p_i) y_i(x) ]             eq (4)
//! ```
//!
//! (eq 4 indexed without the transcription's off-by-one: y is the response to
//! z_{k-1} at this pass's speed).
//!
//! **Discretisation.** The profile is given on the grid x_j = j dx, j = 0..N-1,
//! is zero before x = 0 and linear between grid points. Every pass starts with
//! the modes at rest at x = 0: y_i(0) = y_i'(0) = 0 whatever z(0) is, so a
//! non-zero z(0) acts as a step of height z(0) at x = 0. Between grid points the
//! ODE is integrated *exactly* for the linear input (first-order hold): with
//! the scaled state q = (y, y' / w) and s = w tau, q' = A q + e2 r z with
//! A = [[0, 1], [-1, -2 zeta]], r = (k_c / m)(p - 1) / w^2 (m per m), and the
//! step theta = w dx / (a V),
//!
//! ```text
//! q_{j+1} = Phi q_j + r (J / theta) z_j + r (L / theta) z_{j+1}
//! Phi = e^{A theta},  J = int_0^theta sigma e^{A sigma} e2 dsigma,
//! L = int_0^theta (theta - sigma) e^{A sigma} e2 dsigma
//! ```
//!
//! Phi - I, J and L are computed by a Taylor series at theta / 2^s (norm <= 1/2)
//! and s exact doubling steps whose terms are all sums of like-signed parts, so
//! they keep their relative accuracy for small w h (no 1 - cos cancellation)
//! and for overdamped modes (no division by a vanishing sqrt(zeta^2 - 1)). The
//! only approximation of the whole simulation is the grid.

// Index loops mirror the equations (lanes, modes, matrix entries).
#![allow(clippy::needless_range_loop)]

use super::convolution::Convolver;
use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result, require_positive};
use crate::modal::ModalModel;
use crate::sections::Section;

/// The exact first-order-hold step of one mode at one speed ratio, in the
/// scaled state (y, v = y'/w):
///
/// ```text
/// y_{j+1} = phi[0][0] y + phi[0][1] v + b_prev[0] z_j + b_cur[0] z_{j+1}
/// ```
///
/// and the same with row 1 for v.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeStep {
    /// State transition e^{A theta} (dimensionless).
    pub phi: [[f64; 2]; 2],
    /// Weights of the input at the start of the step, z_j (m per m).
    pub b_prev: [f64; 2],
    /// Weights of the input at the end of the step, z_{j+1} (m per m).
    pub b_cur: [f64; 2],
}

impl ModeStep {
    /// Advances the scaled state one grid step. The operation order is part
    /// of the contract: the fast multi-pass kernel uses the same fused
    /// multiply-adds, so both give identical bits.
    #[inline(always)]
    pub fn advance(&self, y: f64, v: f64, z_prev: f64, z_cur: f64) -> (f64, f64) {
        let yn = self.phi[0][0].mul_add(
            y,
            self.phi[0][1].mul_add(v, self.b_prev[0].mul_add(z_prev, self.b_cur[0] * z_cur)),
        );
        let vn = self.phi[1][0].mul_add(
            y,
            self.phi[1][1].mul_add(v, self.b_prev[1].mul_add(z_prev, self.b_cur[1] * z_cur)),
        );
        (yn, vn)
    }
}

/// Phi - I, J and L of the module docs for a unit input (r = 1), with
/// dimensionless damping ratio `zeta` and step `theta` = w h (rad).
/// Returns (E = Phi - I, J, L).
pub fn foh_integrals(zeta: f64, theta: f64) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    // Scale down so that ||A theta0||_1 <= 1/2.
    let a_norm = (1.0 + 2.0 * zeta).max(2.0); // >= ||A||_1
    let mut doublings = 0u32;
    let mut th = theta;
    while th * a_norm > 0.5 {
        th *= 0.5;
        doublings += 1;
    }
    let nrm = th * a_norm;
    let a = [[0.0, th], [-th, -2.0 * zeta * th]]; // M = A th
    let (e, g1, ll, jj) = foh_series(&a, nrm);
    let gamma1 = [g1[0] * th, g1[1] * th];
    let l = [ll[0] * th * th, ll[1] * th * th];
    let j = [jj[0] * th * th, jj[1] * th * th];
    foh_doubled(e, gamma1, j, l, th, doublings)
}

/// The 2x2 matrix product p q.
fn mat_mul(p: &[[f64; 2]; 2], q: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [
        [
            p[0][0] * q[0][0] + p[0][1] * q[1][0],
            p[0][0] * q[0][1] + p[0][1] * q[1][1],
        ],
        [
            p[1][0] * q[0][0] + p[1][1] * q[1][0],
            p[1][0] * q[0][1] + p[1][1] * q[1][1],
        ],
    ]
}

/// The 2x2 matrix times a vector, p v.
fn mat_vec(p: &[[f64; 2]; 2], v: &[f64; 2]) -> [f64; 2] {
    [
        p[0][0] * v[0] + p[0][1] * v[1],
        p[1][0] * v[0] + p[1][1] * v[1],
    ]
}

/// The Taylor series of [`foh_integrals`] at the scaled step th, for
/// M = A th (`a`, dimensionless, ||M||_1 <= `nrm` <= 1/2), w_k = M^k e2:
/// (E = sum_{k>=1} M^k / k!, Gamma1 / th = sum_k w_k / (k+1)!,
/// L / th^2 = sum_k w_k / (k+2)!, J / th^2 = sum_k w_k / (k! (k+2))),
/// summed until the next term is below 1e-17 of the smallest leading one.
fn foh_series(a: &[[f64; 2]; 2], nrm: f64) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], [f64; 2]) {
    let mut e = [[0.0; 2]; 2];
    let mut term = *a; // M^k / k! for k = 1
    let mut g1 = [0.0; 2]; // Gamma1 / th = sum M^k e2 / (k+1)!
    let mut ll = [0.0; 2]; // L / th^2 = sum M^k e2 / (k+2)!
    let mut jj = [0.0; 2]; // J / th^2 = sum M^k e2 / (k! (k+2))
    let mut w = [0.0, 1.0];
    let mut fact = 1.0; // k!
    for k in 0..40u32 {
        let kf = k as f64;
        if k >= 1 {
            for r in 0..2 {
                for c in 0..2 {
                    e[r][c] += term[r][c];
                }
            }
        }
        let c1 = 1.0 / (fact * (kf + 1.0));
        let c2 = 1.0 / (fact * (kf + 1.0) * (kf + 2.0));
        let c3 = 1.0 / (fact * (kf + 2.0));
        for r in 0..2 {
            g1[r] += w[r] * c1;
            ll[r] += w[r] * c2;
            jj[r] += w[r] * c3;
        }
        // Bound of the next term, relative to the smallest leading term
        // (E[0][0] ~ -th^2 / 2, J[0] ~ th^3 / 3): nrm^(k+1) / (k+1)! < 1e-17 nrm^2 / 2.
        let next = nrm.powi(k as i32 + 1) / (fact * (kf + 1.0));
        if k >= 2 && next < 1e-17 * 0.5 * nrm * nrm {
            break;
        }
        w = mat_vec(a, &w);
        if k >= 1 {
            term = mat_mul(&term, a);
            for row in &mut term {
                for x in row.iter_mut() {
                    *x /= kf + 1.0;
                }
            }
        }
        fact *= kf + 1.0;
    }
    (e, g1, ll, jj)
}

/// (E = Phi - I, J, L) of [`foh_integrals`] at the step 2^`doublings` th
/// from those at th (and Gamma1 = int_0^th e^{A s} e2 ds) by exact
/// doubling, Phi(2 th) = Phi(th)^2: every update a sum of like-signed parts.
fn foh_doubled(
    mut e: [[f64; 2]; 2],
    mut gamma1: [f64; 2],
    mut j: [f64; 2],
    mut l: [f64; 2],
    mut th: f64,
    doublings: u32,
) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    for _ in 0..doublings {
        // Phi(2 th) = Phi^2; all updates are sums of like-signed parts.
        let eg = mat_vec(&e, &gamma1);
        let el = mat_vec(&e, &l);
        let ej = mat_vec(&e, &j);
        let ee = mat_mul(&e, &e);
        for r in 0..2 {
            j[r] = 2.0 * j[r] + ej[r] + th * gamma1[r] + th * eg[r];
            l[r] = th * gamma1[r] + 2.0 * l[r] + el[r];
            gamma1[r] = 2.0 * gamma1[r] + eg[r];
            for c in 0..2 {
                e[r][c] = 2.0 * e[r][c] + ee[r][c];
            }
        }
        th *= 2.0;
    }
    (e, j, l)
}

/// The dynamics of one mode (section) of the time-domain pass.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dynamics {
    /// A pole pair: y'' + 2 zeta w y' + w^2 y = w^2 r z, in the scaled
    /// state (y, y' / w); w in rad/s.
    Second { omega: f64, zeta: f64 },
    /// A real pole at -p (1/s): y' + p y = p r z, the state y alone (the
    /// second state entry stays zero).
    First { pole: f64 },
}

/// Per-mode constants of the time-domain pass.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModeConst {
    dynamics: Dynamics,
    /// r: the static deflection per unit profile (modal: (k_c / m_i)(p_i - 1) / w_i^2;
    /// a section: 1).
    input_gain: f64,
    /// The weight of y in the contact-force bracket of eq (4) (modal: 1 - p_i;
    /// a section: -b0 / a0, or -r / p for a real pole).
    output_weight: f64,
    /// The weight of v = y' / w in the bracket (a section's numerator: -b1 / w;
    /// zero for a modal mode, whose bracket then has no v term at all).
    velocity_weight: f64,
}

/// The discrete Hertz convolution of [`TimeDomainPass::with_contact_filter`]:
/// weights c_m, m = -half..=half, stored from m = -half.
#[derive(Debug, Clone, PartialEq)]
struct Convolution {
    filter: ContactFilter,
    weights: Vec<f64>,
}

/// One time-domain pass on a uniform grid: the exact first-order-hold
/// discretisation of eq (1) (modal modes, or the sections of a rational
/// D(s)) and the profile update of eq (4), optionally through the contact
/// filter.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainPass {
    modes: Vec<ModeConst>,
    wear_gain: f64,
    mean_speed: f64,
    dx: f64,
    /// sum_i max_w |D_i(i w)| (an upper bound), for the renormalisation period.
    gain_sum: f64,
    /// The contact filter's convolution (`None`: no filter).
    convolution: Option<Convolution>,
}

/// The coefficients of one pass at one speed ratio: one [`ModeStep`] per mode.
#[derive(Debug, Clone, PartialEq)]
pub struct PassCoefficients {
    /// The exact step of each mode.
    pub modes: Vec<ModeStep>,
}

impl TimeDomainPass {
    /// Prepares a (validated) model of either form on a grid of spacing
    /// `dx` (m), with the model's contact filter ([`ModalModel::filter`]):
    /// the mode form as eq (1), (4); a fitted model through its sections
    /// ([`TimeDomainPass::from_sections`] with [`ModalModel::sections`]).
    /// A mode-form model without filter gives the bits it always gave.
    ///
    /// # Example
    /// A fitted model whose sections are the example model's modes runs the
    /// modal pass to rounding (1e-12 of the profile):
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::pass::time_domain::TimeDomainPass;
    /// let example = ModalModel::example(1e-4);
    /// // A fitted model has D(0) = 1 (A(0) = 1): scale the example's modal
    /// // masses so that its static share sum K_ci / w_i^2 is 1.
    /// let d0 = example.static_force_fraction();
    /// let mut parts = example.into_parts();
    /// parts.modes.iter_mut().for_each(|mode| mode.modal_mass *= d0);
    /// let m = ModalModel::from_parts(parts).unwrap();
    /// let f = m.in_section_form([20.0, 3000.0]).unwrap();
    /// let z: Vec<f64> = (0..800).map(|j| 1e-6 * (0.2 * j as f64).sin()).collect();
    /// let (mut a, mut b) = (vec![0.0; 800], vec![0.0; 800]);
    /// TimeDomainPass::new(&m, 2e-4).unwrap().run_pass(1.03, &z, &mut a).unwrap();
    /// let fitted = TimeDomainPass::new(&f, 2e-4).unwrap();
    /// assert_eq!(fitted.mode_count(), 2);
    /// fitted.run_pass(1.03, &z, &mut b).unwrap();
    /// assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12 * 1e-6));
    /// ```
    pub fn new(model: &ModalModel, dx: f64) -> Result<Self> {
        model.validate()?;
        require_positive("dx", dx)?;
        let pass = if model.is_fitted() {
            Self::from_sections(&model.sections(), model.wear_gain, model.mean_speed, dx)?
        } else {
            Self::from_modes(model, dx)
        };
        pass.with_contact_filter(model.filter())
    }

    /// The mode form of eq (1), (4) (model validated, dx > 0).
    fn from_modes(model: &ModalModel, dx: f64) -> Self {
        let kc = model.contact_stiffness;
        let modes = model
            .modes
            .iter()
            .map(|m| {
                let omega = m.angular_frequency();
                ModeConst {
                    dynamics: Dynamics::Second {
                        omega,
                        zeta: m.damping_ratio,
                    },
                    input_gain: kc / m.modal_mass * (m.wheel_participation - 1.0) / (omega * omega),
                    output_weight: 1.0 - m.wheel_participation,
                    velocity_weight: 0.0,
                }
            })
            .collect();
        let gain_sum = model
            .modes
            .iter()
            .map(|m| {
                let w2 = m.angular_frequency().powi(2);
                m.force_gain(kc) / min_denominator(m.damping_ratio, w2)
            })
            .sum();
        TimeDomainPass {
            modes,
            wear_gain: model.wear_gain,
            mean_speed: model.mean_speed,
            dx,
            gain_sum,
            convolution: None,
        }
    }

    /// Prepares the pass A(s; a) = 1 + K_b (1 - D(a s)) of a rational dynamic
    /// part D(s) = sum of `sections` (s in rad/s of the wheel's time at speed
    /// ratio 1), with wear gain K_b = `wear_gain` (dimensionless), mean speed
    /// V = `mean_speed` (m/s), on a grid of spacing `dx` (m):
    ///
    /// ```text
    /// z_k = z_{k-1} + K_b (z_{k-1} - D z_{k-1})                         eq (4), sections
    /// (b1 s + b0) / (s^2 + a1 s + a0):  y'' + a1 y' + a0 y = a0 z,
    ///     D_i z = (b0 / a0) y + (b1 / w) v,  w = sqrt(a0), v = y' / w
    /// r / (s + p):                       y' + p y = p z,  D_i z = (r / p) y
    /// ```
    ///
    /// Each section is integrated exactly for the piecewise-linear profile
    /// (first-order hold, see the module docs); a section without numerator
    /// s-term (b1 = 0) has no v term in the bracket, as a modal mode.
    /// Refuses a section that is not stable (a1, a0, p > 0), a non-finite
    /// coefficient, V <= 0 or dx <= 0.
    ///
    /// # Example
    /// One pass over a flat profile c: far from the start each section sits
    /// at its static value D(0) = b0 / a0 + r / p, so z = c (1 + K_b (1 - D(0))).
    /// ```
    /// use corrugation::fit::Section;
    /// use corrugation::pass::time_domain::TimeDomainPass;
    /// let sections = [
    ///     Section::Second { b1: 300.0, b0: 4.0e6, a1: 2000.0, a0: 1.0e7 },
    ///     Section::First { r: 900.0, p: 1500.0 },
    /// ];
    /// let pass = TimeDomainPass::from_sections(&sections, 1e-3, 20.0, 2e-4).unwrap();
    /// let z = vec![1e-6; 4000];
    /// let mut out = vec![0.0; 4000];
    /// pass.run_pass(1.0, &z, &mut out).unwrap();
    /// let d0: f64 = 4.0e6 / 1.0e7 + 900.0 / 1500.0; // = 1: A(0) = 1
    /// assert!((d0 - 1.0).abs() < 1e-15);
    /// assert!((out[3999] / 1e-6 - (1.0 + 1e-3 * (1.0 - d0))).abs() < 1e-13);
    /// assert!(TimeDomainPass::from_sections(&[Section::First { r: 1.0, p: -1.0 }], 1e-3, 20.0, 2e-4).is_err());
    /// ```
    pub fn from_sections(
        sections: &[Section],
        wear_gain: f64,
        mean_speed: f64,
        dx: f64,
    ) -> Result<Self> {
        if !wear_gain.is_finite() {
            return Err(Error::invalid("wear_gain", wear_gain, "must be finite"));
        }
        require_positive("mean_speed", mean_speed)?;
        require_positive("dx", dx)?;
        let mut modes = Vec::with_capacity(sections.len());
        let mut gain_sum = 0.0;
        for (i, sec) in sections.iter().enumerate() {
            let (mode, gain) = section_mode(i, sec)?;
            modes.push(mode);
            gain_sum += gain;
        }
        Ok(TimeDomainPass {
            modes,
            wear_gain,
            mean_speed,
            dx,
            gain_sum,
            convolution: None,
        })
    }

    /// The same pass with the contact filter `filter`: the profile the
    /// dynamics see is the profile convolved along x with the normalised
    /// Hertz line load, and so is the wear laid (A = 1 + K_b H(k)^2 (1 - D)),
    /// see [`hertz_weights`] for the discretisation. Refuses a semi-axis that
    /// is not finite and > 0. `ContactFilter::None` removes a filter.
    ///
    /// # Example
    /// A sine of wavelength 10 a grows by K_b H(k)^2 per pass without dynamics
    /// (no sections: D = 0), H(k) = 3 (sin u - u cos u) / u^3 at u = k a:
    /// ```
    /// use corrugation::pass::ContactFilter;
    /// use corrugation::pass::filter::hertz_line_filter;
    /// use corrugation::pass::time_domain::TimeDomainPass;
    /// let (a, dx, kb) = (6e-3, 2e-4, 1e-3);
    /// let pass = TimeDomainPass::from_sections(&[], kb, 20.0, dx)
    ///     .unwrap()
    ///     .with_contact_filter(ContactFilter::Hertz { semi_axis: a })
    ///     .unwrap();
    /// let k = std::f64::consts::TAU / (10.0 * a);
    /// let z: Vec<f64> = (0..3000).map(|j| (k * j as f64 * dx).cos()).collect();
    /// let mut out = vec![0.0; 3000];
    /// pass.run_pass(1.0, &z, &mut out).unwrap();
    /// let j = 1500; // far from the ends; z(x_j) = cos(k x_j) = 1
    /// let h = hertz_line_filter(k * a);
    /// assert!(((out[j] - z[j]) / (kb * z[j]) - h * h).abs() < 1e-4);
    /// assert!((h * h - 0.923664).abs() < 1e-6);
    /// ```
    pub fn with_contact_filter(mut self, filter: ContactFilter) -> Result<Self> {
        self.convolution = match filter {
            ContactFilter::None => None,
            ContactFilter::Hertz { semi_axis } => {
                require_positive("contact_semi_axis", semi_axis)?;
                Some(Convolution {
                    filter,
                    weights: hertz_weights(semi_axis, self.dx),
                })
            }
        };
        Ok(self)
    }

    /// The contact filter of the pass.
    pub fn contact_filter(&self) -> ContactFilter {
        self.convolution
            .as_ref()
            .map_or(ContactFilter::None, |c| c.filter)
    }

    /// The discrete convolution weights c_m, m = -M..=M (dimensionless,
    /// summing to 1) of the contact filter; empty without a filter.
    pub fn filter_weights(&self) -> &[f64] {
        self.convolution.as_ref().map_or(&[], |c| &c.weights)
    }

    /// Grid spacing dx, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Mean speed V, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// K_b of the model.
    pub fn wear_gain(&self) -> f64 {
        self.wear_gain
    }

    /// Number of modes.
    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }

    /// The weights of y in eq (4)'s bracket, in mode order (modal: 1 - p_i).
    pub fn output_weights(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.output_weight).collect()
    }

    /// The weights of v = y' / w in eq (4)'s bracket, in mode order (zero for
    /// modal modes and sections without an s-term in the numerator: no
    /// term at all is added for those).
    pub fn velocity_weights(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.velocity_weight).collect()
    }

    /// An upper bound of sum_i max_w |D_i(i w)| (dimensionless), the largest
    /// one-pass gain being at most 1 + |K_b| (1 + this).
    pub fn dynamic_gain_bound(&self) -> f64 {
        self.gain_sum
    }

    /// Checks a speed ratio a (> 0, finite).
    pub fn check_speed_ratio(speed_ratio: f64) -> Result<()> {
        if speed_ratio.is_finite() && speed_ratio > 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                "speed_ratio",
                speed_ratio,
                "must be a finite number > 0",
            ))
        }
    }

    /// The exact step coefficients at speed ratio a: the step in the wheel's
    /// time is h = dx / (a V), theta_i = w_i h (a real pole: x_i = p_i h).
    pub fn coefficients(&self, speed_ratio: f64) -> Result<PassCoefficients> {
        Self::check_speed_ratio(speed_ratio)?;
        let h = self.dx / (speed_ratio * self.mean_speed);
        let modes = self
            .modes
            .iter()
            .map(|m| match m.dynamics {
                Dynamics::Second { omega, zeta } => {
                    let theta = omega * h;
                    let (e, j, l) = foh_integrals(zeta, theta);
                    let s = m.input_gain / theta;
                    ModeStep {
                        phi: [[1.0 + e[0][0], e[0][1]], [e[1][0], 1.0 + e[1][1]]],
                        b_prev: [s * j[0], s * j[1]],
                        b_cur: [s * l[0], s * l[1]],
                    }
                }
                Dynamics::First { pole } => {
                    let (phi, bp, bc) = foh_first_order(pole * h);
                    ModeStep {
                        phi: [[phi, 0.0], [0.0, 0.0]],
                        b_prev: [m.input_gain * bp, 0.0],
                        b_cur: [m.input_gain * bc, 0.0],
                    }
                }
            })
            .collect::<Vec<ModeStep>>();
        let finite = |m: &ModeStep| {
            m.phi
                .iter()
                .flatten()
                .chain(&m.b_prev)
                .chain(&m.b_cur)
                .all(|v| v.is_finite())
        };
        if !(h.is_finite() && h > 0.0 && modes.iter().all(finite)) {
            return Err(Error::invalid(
                "speed_ratio",
                speed_ratio,
                format!(
                    "the pass cannot be computed at this speed ratio: the step dx / (a V) = {h:e} s \
                     or the exact step coefficients are not finite numbers"
                ),
            ));
        }
        Ok(PassCoefficients { modes })
    }

    /// The modal responses y_i(x_j) (m) of one pass at speed ratio a over the
    /// profile `input` (reference form, one mode at a time; without the
    /// contact filter).
    pub fn mode_responses(&self, speed_ratio: f64, input: &[f64]) -> Result<Vec<Vec<f64>>> {
        let c = self.coefficients(speed_ratio)?;
        Ok(c.modes
            .iter()
            .map(|step| {
                let mut out = vec![0.0; input.len()];
                let (mut y, mut v) = (0.0, 0.0);
                for j in 1..input.len() {
                    (y, v) = step.advance(y, v, input[j - 1], input[j]);
                    out[j] = y;
                }
                out
            })
            .collect())
    }

    /// One pass (the straightforward reference): `output` = z_k of eq (4)
    /// from `input` = z_{k-1}, at speed ratio a.
    pub fn run_pass(&self, speed_ratio: f64, input: &[f64], output: &mut [f64]) -> Result<()> {
        let c = self.coefficients(speed_ratio)?;
        self.run_pass_with(&c, input, output);
        Ok(())
    }

    /// [`TimeDomainPass::run_pass`] with precomputed coefficients. With the
    /// contact filter: u = c * z, s = u - D u (the bracket), z_k = z + K_b c * s.
    pub fn run_pass_with(&self, c: &PassCoefficients, input: &[f64], output: &mut [f64]) {
        assert_eq!(input.len(), output.len(), "input and output lengths differ");
        let mut profile = input.to_vec();
        let mut scratch = vec![0.0; input.len()];
        self.run_passes(std::slice::from_ref(c), &mut profile, &mut scratch);
        output.copy_from_slice(&profile);
    }

    /// The passes `coefs` one after the other on `profile` (m; the result
    /// left in `profile`, `scratch` of its length used between passes),
    /// each as [`TimeDomainPass::run_pass_with`]; the contact filter's
    /// convolution ([`super::convolution`]) is planned once for them all.
    ///
    /// Compiled twice: for x86_64 with AVX2 and FMA (chosen at run time
    /// where the CPU has them: `mul_add` is one instruction instead of a
    /// call to libm's `fma`, and the convolution vectorises) and for the
    /// baseline. Both round every operation the same way (a fused
    /// multiply-add is exactly rounded in either), so they give the same
    /// bits.
    pub fn run_passes(
        &self,
        coefs: &[PassCoefficients],
        profile: &mut Vec<f64>,
        scratch: &mut Vec<f64>,
    ) {
        scratch.resize(profile.len(), 0.0);
        let mut convolver = self
            .convolution
            .as_ref()
            .map(|conv| Convolver::new(&conv.weights, profile.len()));
        // The instruction set is chosen per pass (a cached flag): compiling
        // the whole loop for AVX2 instead measured 1.3-1.8x slower.
        for c in coefs {
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU has avx2 and fma (checked just above).
                unsafe { self.run_pass_avx2(c, convolver.as_mut(), profile, scratch) };
                std::mem::swap(profile, scratch);
                continue;
            }
            self.run_pass_body(c, convolver.as_mut(), profile, scratch);
            std::mem::swap(profile, scratch);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_pass_avx2(
        &self,
        c: &PassCoefficients,
        convolver: Option<&mut Convolver<'_>>,
        input: &[f64],
        output: &mut [f64],
    ) {
        self.run_pass_body(c, convolver, input, output)
    }

    #[inline(always)]
    fn run_pass_body(
        &self,
        c: &PassCoefficients,
        convolver: Option<&mut Convolver<'_>>,
        input: &[f64],
        output: &mut [f64],
    ) {
        let Some(convolver) = convolver else {
            return self.unfiltered_pass(c, input, output);
        };
        let seen = convolver.apply(input);
        let mut bracket = vec![0.0; input.len()];
        self.bracket(c, &seen, |j, s| bracket[j] = s);
        let laid = convolver.apply(&bracket);
        for j in 0..input.len() {
            output[j] = self.wear_gain.mul_add(laid[j], input[j]);
        }
    }

    #[inline(always)]
    fn unfiltered_pass(&self, c: &PassCoefficients, input: &[f64], output: &mut [f64]) {
        let kb = self.wear_gain;
        self.bracket(c, input, |j, s| output[j] = kb.mul_add(s, input[j]));
    }

    /// The force bracket s_j = u_j + sum_i (w_i y_i + w'_i v_i) of eq (4)
    /// over the profile `input` = u, modes in order (at j = 0 the modes are
    /// at rest), handed to `sink(j, s_j)`.
    #[inline(always)]
    fn bracket(&self, c: &PassCoefficients, input: &[f64], mut sink: impl FnMut(usize, f64)) {
        let m = self.modes.len();
        let mut y = vec![0.0; m];
        let mut v = vec![0.0; m];
        for j in 0..input.len() {
            let uc = input[j];
            let mut s = uc;
            if j > 0 {
                let up = input[j - 1];
                for i in 0..m {
                    let (yn, vn) = c.modes[i].advance(y[i], v[i], up, uc);
                    y[i] = yn;
                    v[i] = vn;
                }
            }
            for i in 0..m {
                let mc = &self.modes[i];
                s = mc.output_weight.mul_add(y[i], s);
                if mc.velocity_weight != 0.0 {
                    s = mc.velocity_weight.mul_add(v[i], s);
                }
            }
            sink(j, s);
        }
    }
}

/// min_w |w0^2 - w^2 + 2 i zeta w0 w| for w0^2 = `w2` (1/s^2).
fn min_denominator(zeta: f64, w2: f64) -> f64 {
    if zeta < std::f64::consts::FRAC_1_SQRT_2 {
        w2 * 2.0 * zeta * (1.0 - zeta * zeta).sqrt()
    } else {
        w2
    }
}

/// The constants of section `i` and its gain bound max_w |D_i(i w)| <=
/// |b0| / min |den| + |b1| / a1 (|den| >= a1 w), or |r| / p.
fn section_mode(i: usize, sec: &Section) -> Result<(ModeConst, f64)> {
    let field = |name: &str| format!("sections[{i}].{name}");
    let finite = |name: &str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Error::invalid(field(name), v, "must be finite"))
        }
    };
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                field(name),
                v,
                "must be finite and > 0 (a stable section)",
            ))
        }
    };
    Ok(match *sec {
        Section::Second { b1, b0, a1, a0 } => {
            finite("b1", b1)?;
            finite("b0", b0)?;
            positive("a1", a1)?;
            positive("a0", a0)?;
            let omega = a0.sqrt();
            let zeta = a1 / (2.0 * omega);
            let mode = ModeConst {
                dynamics: Dynamics::Second { omega, zeta },
                input_gain: 1.0,
                output_weight: -b0 / a0,
                velocity_weight: -b1 / omega,
            };
            (mode, b0.abs() / min_denominator(zeta, a0) + b1.abs() / a1)
        }
        Section::First { r, p } => {
            finite("r", r)?;
            positive("p", p)?;
            let mode = ModeConst {
                dynamics: Dynamics::First { pole: p },
                input_gain: 1.0,
                output_weight: -r / p,
                velocity_weight: 0.0,
            };
            (mode, r.abs() / p)
        }
    })
}

/// The exact first-order-hold step of a real pole, y' = -p y + p z, over
/// one step h of the wheel's time, x = p h (dimensionless), z linear over
/// the step:
///
/// ```text
/// y_{j+1} = e^{-x} y_j + beta_prev z_j + beta_cur z_{j+1}
/// beta_prev = (1 - e^{-x} (1 + x)) / x = sum_{m>=2} (-1)^m (m - 1) x^(m-1) / m!
/// beta_cur  = (x - 1 + e^{-x}) / x     = sum_{m>=2} (-1)^m x^(m-1) / m!
/// ```
///
/// Returns (e^{-x}, beta_prev, beta_cur). For x < 1 the series (terms
/// falling at least 3x, so no more than a rounding or two of loss against
/// the leading x / 2); for x >= 1 the closed forms with expm1, whose
/// cancellation is at most a factor 1 / (1 - 2/e) ~ 3.8.
///
/// # Example
/// At a tiny x both weights are x / 2 (no cancellation), and at any x they
/// sum to 1 - e^{-x} (a constant profile is followed exactly):
/// ```
/// use corrugation::pass::time_domain::foh_first_order;
/// let (phi, bp, bc) = foh_first_order(1e-9);
/// assert!((bp / 5e-10 - 1.0).abs() < 1e-8 && (bc / 5e-10 - 1.0).abs() < 1e-8);
/// assert_eq!(phi, (-1e-9f64).exp());
/// let (phi, bp, bc) = foh_first_order(2.0);
/// assert!((bp + bc - (1.0 - phi)).abs() < 1e-15);
/// assert!((bp - (1.0 - 3.0 * (-2f64).exp()) / 2.0).abs() < 1e-15); // 0.2969...
/// ```
pub fn foh_first_order(x: f64) -> (f64, f64, f64) {
    let phi = (-x).exp();
    if x >= 1.0 {
        let one_minus = -(-x).exp_m1(); // 1 - e^{-x}
        return (phi, (one_minus - x * phi) / x, (x - one_minus) / x);
    }
    // term_m = (-1)^m x^(m-1) / m!, m = 2, 3, ...
    let mut term = x / 2.0;
    let (mut bp, mut bc) = (0.0, 0.0);
    let mut m = 2.0;
    while m < 40.0 {
        bp += (m - 1.0) * term;
        bc += term;
        if term.abs() < 1e-18 * x {
            break;
        }
        term *= -x / (m + 1.0);
        m += 1.0;
    }
    (phi, bp, bc)
}

/// The number of weights [`hertz_weights`] gives for semi-axis a and grid
/// spacing dx (both m): 2 (ceil(a / dx) + T) + 1 with the window's tail
/// T = max(8, 2e4 (dx / a)^2) (at most 4096) points past a.
///
/// # Example
/// ```
/// use corrugation::pass::time_domain::{hertz_weight_count, hertz_weights};
/// assert_eq!(hertz_weight_count(6e-3, 2e-4), 107);
/// assert_eq!(hertz_weight_count(6e-3, 5e-3), hertz_weights(6e-3, 5e-3).len());
/// ```
pub fn hertz_weight_count(semi_axis: f64, dx: f64) -> usize {
    let r = dx / semi_axis;
    let tail = (2e4 * r * r).clamp(8.0, 4096.0).ceil() as usize;
    2 * ((semi_axis / dx).ceil() as usize + tail) + 1
}

/// The discrete convolution weights of the Hertz line load
/// w(x) = (3 / (4 a)) (1 - x^2 / a^2) on |x| <= a, for a profile sampled
/// at spacing dx: c_m = int w(xi) sinc((xi - m dx) / dx) dxi, the load
/// integrated against the band-limited (sinc) interpolant of the samples.
/// Their discrete transform sum_m c_m e^{-i k m dx} is then H(k a) exactly
/// for |k| < pi / dx, but for the truncation of the window to |m dx| <=
/// a + T dx, whose error decays as (dx / a)^2 / (2 pi^3 T) (the tail of
/// c_m, alternating): T = max(8, 2e4 (dx / a)^2) keeps it below 1e-5. The
/// integrals are composite 5-point Gauss-Legendre on panels of dx / 4
/// (error far below 1e-12); the weights are then scaled to sum to 1 (H(0) = 1,
/// a flat profile is not changed).
///
/// # Example
/// a = 6 mm on a 0.2 mm grid: 2 (30 + 23) + 1 = 107 symmetric weights, whose
/// transform at k = 2 pi / (10 a) is H(0.2 pi) = 0.961074 (to 1e-5):
/// ```
/// use corrugation::pass::time_domain::hertz_weights;
/// let (a, dx) = (6e-3, 2e-4);
/// let w = hertz_weights(a, dx);
/// assert_eq!(w.len(), 107);
/// assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
/// assert!((w[10] - w[96]).abs() < 1e-15);
/// let k = std::f64::consts::TAU / (10.0 * a);
/// let t: f64 = w.iter().enumerate().map(|(i, c)| c * (k * (i as f64 - 53.0) * dx).cos()).sum();
/// assert!((t - 0.961074).abs() < 1e-5);
/// ```
pub fn hertz_weights(semi_axis: f64, dx: f64) -> Vec<f64> {
    const X: [f64; 5] = [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683_1,
        0.0,
        0.538_469_310_105_683_1,
        0.906_179_845_938_664,
    ];
    const WT: [f64; 5] = [
        0.236_926_885_056_189_1,
        0.478_628_670_499_366_5,
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
    ];
    let a = semi_axis;
    let half = hertz_weight_count(a, dx) / 2;
    let panels = ((8.0 * a / dx).ceil() as usize).max(16);
    let width = 2.0 * a / panels as f64;
    let sinc = |t: f64| {
        if t.abs() < 1e-8 {
            1.0
        } else {
            (std::f64::consts::PI * t).sin() / (std::f64::consts::PI * t)
        }
    };
    let mut weights: Vec<f64> = (0..=2 * half)
        .map(|idx| {
            let xm = (idx as f64 - half as f64) * dx;
            let mut sum = 0.0;
            for p in 0..panels {
                let mid = -a + (p as f64 + 0.5) * width;
                for (x, wt) in X.iter().zip(WT) {
                    let xi = mid + 0.5 * width * x;
                    let load = 0.75 / a * (1.0 - (xi / a) * (xi / a));
                    sum += wt * 0.5 * width * load * sinc((xi - xm) / dx);
                }
            }
            sum
        })
        .collect();
    let total: f64 = weights.iter().sum();
    for w in &mut weights {
        *w /= total;
    }
    weights
}

#[cfg(test)]
mod tests {
    use super::*;
    use twofloat::TwoFloat;

    /// Independent reference: Phi, J, L by a long Taylor series in
    /// double-double at the full step (no scaling), valid for norms up to ~3.
    fn reference(zeta: f64, theta: f64) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
        let t = TwoFloat::from(theta);
        let z2 = TwoFloat::from(2.0 * zeta);
        let zero = TwoFloat::from(0.0);
        let one = TwoFloat::from(1.0);
        let a = [[zero, t], [-t, -(z2 * t)]];
        let mut e = [[zero; 2]; 2];
        let mut term = [[one, zero], [zero, one]];
        let mut w = [zero, one];
        let mut j = [zero; 2];
        let mut l = [zero; 2];
        let mut fact = one;
        for k in 0..120 {
            let kf = TwoFloat::from(k as f64);
            if k >= 1 {
                for r in 0..2 {
                    for c in 0..2 {
                        e[r][c] += term[r][c];
                    }
                }
            }
            for r in 0..2 {
                j[r] += w[r] * t * t / (fact * (kf + 2.0));
                l[r] += w[r] * t * t / (fact * (kf + 1.0) * (kf + 2.0));
            }
            let nw = [
                a[0][0] * w[0] + a[0][1] * w[1],
                a[1][0] * w[0] + a[1][1] * w[1],
            ];
            w = nw;
            let mut nt = [[zero; 2]; 2];
            for r in 0..2 {
                for c in 0..2 {
                    nt[r][c] = (term[r][0] * a[0][c] + term[r][1] * a[1][c]) / (kf + 1.0);
                }
            }
            term = nt;
            fact *= kf + 1.0;
        }
        let f = |x: TwoFloat| f64::from(x);
        (
            [[f(e[0][0]), f(e[0][1])], [f(e[1][0]), f(e[1][1])]],
            [f(j[0]), f(j[1])],
            [f(l[0]), f(l[1])],
        )
    }

    /// A speed ratio so large that the step dx / (a V) underflows (1e308:
    /// 9e-314 s, the coefficients overflow) is refused by the library, not
    /// run to NaN; 1e3 (an absurd but computable ratio) gives finite ones.
    #[test]
    fn a_ratio_whose_step_coefficients_overflow_is_refused() {
        let pass = TimeDomainPass::new(&crate::physical::table1_model(), 2e-4).unwrap();
        let e = pass.coefficients(1e308).unwrap_err().to_string();
        assert!(
            e.contains("speed_ratio") && e.contains("cannot be computed"),
            "{e}"
        );
        let mut out = vec![0.0; 4];
        assert!(
            pass.run_pass(1e308, &[0.0, 1e-6, 0.0, 0.0], &mut out)
                .is_err()
        );
        assert!(pass.coefficients(1e3).is_ok());
    }

    #[test]
    fn foh_integrals_match_double_double_series() {
        // Relative accuracy per entry against the largest entry of the same
        // object; 1e-14 allows the ~10 roundings of the series and doublings.
        for zeta in [0.0021, 0.01, 0.3, 0.999, 1.0, 1.001, 3.0] {
            for theta in [1e-6, 1e-3, 0.017, 0.29, 1.0, 2.5] {
                if theta * (1.0 + 2.0 * zeta) > 6.0 {
                    continue; // the reference series would lose digits
                }
                let (e, j, l) = foh_integrals(zeta, theta);
                let (re, rj, rl) = reference(zeta, theta);
                let emax = re.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                for r in 0..2 {
                    for c in 0..2 {
                        assert!(
                            (e[r][c] - re[r][c]).abs() <= 1e-14 * emax,
                            "E zeta={zeta} theta={theta}"
                        );
                    }
                    // J and L entries are each relatively accurate (no cancellation).
                    assert!(
                        (j[r] - rj[r]).abs() <= 1e-14 * rj[r].abs(),
                        "J zeta={zeta} theta={theta}: {} {}",
                        j[r],
                        rj[r]
                    );
                    assert!(
                        (l[r] - rl[r]).abs() <= 1e-14 * rl[r].abs(),
                        "L zeta={zeta} theta={theta}"
                    );
                }
                // Small entries of E too: E[0][0] ~ -theta^2/2 must be relatively accurate.
                assert!((e[0][0] - re[0][0]).abs() <= 1e-14 * re[0][0].abs());
            }
        }
    }

    #[test]
    fn foh_closed_form_for_underdamped_large_step() {
        // theta large: compare Phi with the closed form e^{-zeta th}(cos + ...).
        let (zeta, th) = (0.05, 7.3);
        let (e, _, _) = foh_integrals(zeta, th);
        let nu = (1.0 - zeta * zeta).sqrt();
        let ex = (-zeta * th).exp();
        let (s, c) = (nu * th).sin_cos();
        let phi11 = ex * (c + zeta * s / nu);
        let phi12 = ex * s / nu;
        let phi22 = ex * (c - zeta * s / nu);
        assert!((1.0 + e[0][0] - phi11).abs() < 1e-14);
        assert!((e[0][1] - phi12).abs() < 1e-14);
        assert!((e[1][0] + phi12).abs() < 1e-14);
        assert!((1.0 + e[1][1] - phi22).abs() < 1e-14);
    }

    /// The real pole's step: the series (x < 1) and the closed forms
    /// (x >= 1) agree to 2e-15 relative on [0.25, 4] where both are good
    /// (the closed form loses at most ~2 digits at x = 0.25); the static
    /// identity beta_prev + beta_cur = 1 - e^{-x} holds to 4 roundings at every
    /// x; the small-x limits are the series' leading terms x/2 - x^2/3 and
    /// x/2 - x^2/6 (to x^3); and the step of y' = -p y + p z on the ramp
    /// z = t from its steady state y = t - 1/p (p = 1) is exact:
    /// y(t + h) = t + h - 1.
    #[test]
    fn first_order_step_series_closed_form_and_identities() {
        let closed = |x: f64| {
            let om = -(-x).exp_m1();
            ((om - x * (-x).exp()) / x, (x - om) / x)
        };
        let mut x = 0.25;
        while x < 4.0 {
            let (_, bp, bc) = foh_first_order(x);
            let (rp, rc) = closed(x);
            if x < 1.0 {
                assert!((bp - rp).abs() <= 2e-15 * rp.abs() / x.min(1.0), "{x}");
                assert!((bc - rc).abs() <= 2e-15 * rc.abs() / x.min(1.0), "{x}");
            }
            x *= 1.1;
        }
        for x in [
            1e-12, 1e-6, 1e-3, 0.1, 0.5, 0.999, 1.0, 1.5, 7.0, 60.0, 800.0,
        ] {
            let (phi, bp, bc) = foh_first_order(x);
            let om = -(-x).exp_m1();
            assert!((bp + bc - om).abs() <= 4.0 * f64::EPSILON * om, "{x}");
            assert!((phi - (-x).exp()).abs() <= f64::EPSILON * phi);
            // Ramp from its steady state: y_j = t_j - 1 (p = 1, h = x).
            let t = 3.0;
            let y1 = phi * (t - 1.0) + bp * t + bc * (t + x);
            assert!((y1 - (t + x - 1.0)).abs() <= 1e-14 * (t + x), "{x}");
        }
        let x = 1e-5;
        let (_, bp, bc) = foh_first_order(x);
        assert!((bp - (x / 2.0 - x * x / 3.0)).abs() <= x.powi(3));
        assert!((bc - (x / 2.0 - x * x / 6.0)).abs() <= x.powi(3));
    }
}
