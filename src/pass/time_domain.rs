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

use crate::error::{Error, Result, require_positive};
use crate::modal::ModalModel;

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
    let mul = |p: &[[f64; 2]; 2], q: &[[f64; 2]; 2]| -> [[f64; 2]; 2] {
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
    };
    let mv = |p: &[[f64; 2]; 2], v: &[f64; 2]| -> [f64; 2] {
        [
            p[0][0] * v[0] + p[0][1] * v[1],
            p[1][0] * v[0] + p[1][1] * v[1],
        ]
    };
    // E = sum_{k>=1} M^k / k!; w_k = M^k e2.
    let mut e = [[0.0; 2]; 2];
    let mut term = a; // M^k / k! for k = 1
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
        w = mv(&a, &w);
        if k >= 1 {
            term = mul(&term, &a);
            for row in &mut term {
                for x in row.iter_mut() {
                    *x /= kf + 1.0;
                }
            }
        }
        fact *= kf + 1.0;
    }
    let mut gamma1 = [g1[0] * th, g1[1] * th];
    let mut l = [ll[0] * th * th, ll[1] * th * th];
    let mut j = [jj[0] * th * th, jj[1] * th * th];
    for _ in 0..doublings {
        // Phi(2 th) = Phi^2; all updates are sums of like-signed parts.
        let eg = mv(&e, &gamma1);
        let el = mv(&e, &l);
        let ej = mv(&e, &j);
        let ee = mul(&e, &e);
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

/// Per-mode constants of the time-domain pass.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModeConst {
    /// w_i, rad/s.
    omega: f64,
    /// zeta_i.
    zeta: f64,
    /// r_i = (k_c / m_i)(p_i - 1) / w_i^2, static modal displacement per unit profile.
    input_gain: f64,
    /// 1 - p_i, the mode's weight in the contact-force bracket of eq (4).
    output_weight: f64,
}

/// One time-domain pass of a modal model on a uniform grid: the exact
/// first-order-hold discretisation of eq (1) and the profile update of eq (4).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainPass {
    modes: Vec<ModeConst>,
    wear_gain: f64,
    mean_speed: f64,
    dx: f64,
}

/// The coefficients of one pass at one speed ratio: one [`ModeStep`] per mode.
#[derive(Debug, Clone, PartialEq)]
pub struct PassCoefficients {
    /// The exact step of each mode.
    pub modes: Vec<ModeStep>,
}

impl TimeDomainPass {
    /// Prepares a (validated) model on a grid of spacing `dx` (m).
    pub fn new(model: &ModalModel, dx: f64) -> Result<Self> {
        model.validate()?;
        require_positive("dx", dx)?;
        let modes = model
            .modes
            .iter()
            .map(|m| {
                let omega = m.angular_frequency();
                ModeConst {
                    omega,
                    zeta: m.damping_ratio,
                    input_gain: model.contact_stiffness / m.modal_mass
                        * (m.wheel_participation - 1.0)
                        / (omega * omega),
                    output_weight: 1.0 - m.wheel_participation,
                }
            })
            .collect();
        Ok(TimeDomainPass {
            modes,
            wear_gain: model.wear_gain,
            mean_speed: model.mean_speed,
            dx,
        })
    }

    /// Grid spacing dx, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// K_b of the model.
    pub fn wear_gain(&self) -> f64 {
        self.wear_gain
    }

    /// Number of modes.
    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }

    /// The weights 1 - p_i of eq (4)'s bracket, in mode order.
    pub fn output_weights(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.output_weight).collect()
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
    /// time is h = dx / (a V), theta_i = w_i h.
    pub fn coefficients(&self, speed_ratio: f64) -> Result<PassCoefficients> {
        Self::check_speed_ratio(speed_ratio)?;
        let h = self.dx / (speed_ratio * self.mean_speed);
        let modes = self
            .modes
            .iter()
            .map(|m| {
                let theta = m.omega * h;
                let (e, j, l) = foh_integrals(m.zeta, theta);
                let s = m.input_gain / theta;
                ModeStep {
                    phi: [[1.0 + e[0][0], e[0][1]], [e[1][0], 1.0 + e[1][1]]],
                    b_prev: [s * j[0], s * j[1]],
                    b_cur: [s * l[0], s * l[1]],
                }
            })
            .collect();
        Ok(PassCoefficients { modes })
    }

    /// The modal responses y_i(x_j) (m) of one pass at speed ratio a over the
    /// profile `input` (reference form, one mode at a time).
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

    /// [`TimeDomainPass::run_pass`] with precomputed coefficients.
    pub fn run_pass_with(&self, c: &PassCoefficients, input: &[f64], output: &mut [f64]) {
        assert_eq!(input.len(), output.len(), "input and output lengths differ");
        let m = self.modes.len();
        let mut y = vec![0.0; m];
        let mut v = vec![0.0; m];
        let kb = self.wear_gain;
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
            // The force bracket z + sum (1 - p_i) y_i, modes in order (at
            // j = 0 the modes are at rest: y = 0).
            for i in 0..m {
                s = self.modes[i].output_weight.mul_add(y[i], s);
            }
            output[j] = kb.mul_add(s, uc);
        }
    }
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
}
