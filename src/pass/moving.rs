//! One pass of a wheel rolling over a modelled track in the time domain
//! (`docs/model.md`, "The moving wheel", eq (MW7)-(MW10)): the ring of
//! [`crate::track::moving`], its real modes stepped by the same exact
//! first-order hold as the fixed-contact pass ([`ModeStep`],
//! [`foh_integrals`]), the wheel a rigid mass on the linear contact spring,
//! the wheel at x(t) = x_j = j dx at t_j = x_j / (a V).
//!
//! Per mode n (M-orthonormal, natural frequency w_n, damping ratio zeta_n)
//! and for the wheel (mass m_w, up positive; the rail's displacement and
//! the force down positive):
//!
//! ```text
//! q_n'' + 2 zeta_n w_n q_n' + w_n^2 q_n = phi_n(x(t)) F(t)              (MW7)
//! u_r(t) = sum_n phi_n(x(t)) q_n(t) + R(x(t)) F(t)                        (MW8)
//! m_w u_w'' = F - P0,   F = P0 + k_c (z(x) - (u_r - d0) - u_w)            (MW9)
//! z'(x) = z(x) + K_b (F(x) - P0) / k_c                                     (MW10)
//! ```
//!
//! R the residual flexibility of the modes above the cutoff, d0 the static
//! deflection at x = 0 (the pass starts at rest in static equilibrium
//! above a sleeper: q_n = phi_n(0) P0 / w_n^2, u_w = u_w' = 0, so a
//! non-zero z(0) acts as a step, as in the fixed-contact pass). The force
//! on each mode, phi_n(x(t)) F(t), is taken linear over each step (the
//! first-order hold: exact for a fixed contact, second order in the step
//! for a moving one); the wheel's step is exact for a linear force. F at
//! each step solves the linear contact law at the step's end: one scalar
//! equation. Eq (MW10) is the wear law of the fixed-contact pass (eq 4 of
//! the time domain, eq 6 of the paper): the wear per pass is K_b times the
//! contact's compression change, (F - P0) / k_c; with a stationary contact
//! it gives A = 1 + K_b / (1 + k_c (G_w + G_r)) (docs/model.md, "The pass
//! transfer on receptances").

// Index loops mirror the equations.
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;

use super::time_domain::{ModeStep, foh_integrals};
use crate::error::{Error, Result, require_positive};
use crate::track::moving::Ring;

/// The wheel of a moving pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingWheel {
    /// The linearised contact stiffness k_c, N/m.
    pub contact_stiffness: f64,
    /// The rigid wheel's (unsprung) mass m_w, kg.
    pub mass: f64,
    /// The static wheel load P0, N.
    pub load: f64,
    /// The wear gain per pass K_b (dimensionless).
    pub wear_gain: f64,
}

impl MovingWheel {
    fn validate(&self) -> Result<()> {
        require_positive("contact_stiffness", self.contact_stiffness)?;
        require_positive("wheel_mass", self.mass)?;
        require_positive("wheel_load", self.load)?;
        crate::error::require_finite("wear_gain", self.wear_gain)
    }
}

/// One real mode: its natural frequency (rad/s) and damping ratio. A
/// Bloch mode of wave j = 0 or N / 2 gives one (its real part); a paired
/// wave two, in this order: sqrt(2) times its real part, then its
/// imaginary part.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RealMode {
    omega: f64,
    zeta: f64,
}

/// The moving pass on one ring with one wheel, on a profile grid of
/// spacing `dx`.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingPass {
    ring: Ring,
    wheel: MovingWheel,
    dx: f64,
    modes: Vec<RealMode>,
    /// Per element of the bay, per Bloch mode (in the order of `modes`):
    /// its rail DOFs, times 1 / sqrt(N) (contiguous for the step loop).
    shapes: Vec<Vec<[Complex64; 4]>>,
    /// Per Bloch mode: its wave j and whether it is paired.
    waves: Vec<(usize, bool)>,
}

/// What one pass gives: the contact force at every grid point and the
/// profile after the pass.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingPassResult {
    /// F(x_j), N (P0 at rest).
    pub force: Vec<f64>,
    /// z'(x_j) of eq (MW10), m.
    pub profile: Vec<f64>,
}

impl MovingPass {
    /// The pass of `wheel` over `ring` on a grid of spacing `dx` (m).
    ///
    /// # Example
    /// A smooth rail on a continuous support: the force stays at P0 to
    /// 1 % on this short, coarse ring (what remains: the wheel set down at
    /// rest in the static equilibrium, which at 20 m/s is not quite the
    /// moving one, and the elements' own ripple at the element-passing
    /// frequency: within an element on a continuous foundation the rail's
    /// stiffness varies slightly).
    /// ```
    /// use corrugation::pass::moving::{MovingPass, MovingWheel};
    /// use corrugation::track::{SupportKind, Track, moving::{Ring, RingOptions}};
    /// let track = Track { kind: SupportKind::Continuous, ..Track::example() };
    /// let ring = Ring::new(&track, RingOptions { bays: 8, elements_per_bay: 8, cutoff_hz: 3000.0 }).unwrap();
    /// let wheel = MovingWheel { contact_stiffness: 1.25e9, mass: 350.0, load: 6.5e4, wear_gain: 1e-7 };
    /// let pass = MovingPass::new(ring, wheel, 1e-3).unwrap();
    /// let r = pass.run(20.0, &vec![0.0; 500]).unwrap();
    /// let worst = r.force.iter().fold(0.0f64, |w, f| w.max((f / 6.5e4 - 1.0).abs()));
    /// assert!(worst < 1e-2, "{worst}");
    /// ```
    pub fn new(ring: Ring, wheel: MovingWheel, dx: f64) -> Result<MovingPass> {
        wheel.validate()?;
        require_positive("dx", dx)?;
        let mut modes = Vec::with_capacity(ring.real_mode_count());
        for m in ring.modes() {
            let omega = std::f64::consts::TAU * m.frequency_hz;
            let zeta = 0.5 * m.loss_factor;
            for _ in 0..1 + m.paired as usize {
                modes.push(RealMode { omega, zeta });
            }
        }
        if modes.iter().any(|m| m.omega.is_nan() || m.omega <= 0.0) {
            return Err(Error::invalid(
                "track",
                0.0,
                "the ring has a mode at 0 Hz (no support)",
            ));
        }
        let elements = ring.options().elements_per_bay;
        let shapes = (0..elements)
            .map(|e| {
                (0..ring.modes().len())
                    .map(|m| ring.element_shape(m, e))
                    .collect()
            })
            .collect();
        let waves = ring.modes().iter().map(|m| (m.wave, m.paired)).collect();
        Ok(MovingPass {
            ring,
            wheel,
            dx,
            modes,
            shapes,
            waves,
        })
    }

    /// The ring.
    pub fn ring(&self) -> &Ring {
        &self.ring
    }

    /// The wheel.
    pub fn wheel(&self) -> MovingWheel {
        self.wheel
    }

    /// The grid spacing, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The number of real modes integrated.
    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }

    /// The exact hold steps of the modes at the time step h = dx / V
    /// (`speed` V in m/s), for a unit modal force: y'' + 2 zeta w y' + w^2 y
    /// = f in the scaled state (y, y' / w), so the input weights are the
    /// unit-input ones over w^2.
    fn steps(&self, speed: f64) -> Result<Vec<ModeStep>> {
        require_positive("speed", speed)?;
        let h = self.dx / speed;
        let steps: Vec<ModeStep> = self
            .modes
            .iter()
            .map(|m| {
                let theta = m.omega * h;
                let (e, j, l) = foh_integrals(m.zeta, theta);
                let s = 1.0 / (theta * m.omega * m.omega);
                ModeStep {
                    phi: [[1.0 + e[0][0], e[0][1]], [e[1][0], 1.0 + e[1][1]]],
                    b_prev: [s * j[0], s * j[1]],
                    b_cur: [s * l[0], s * l[1]],
                }
            })
            .collect();
        let finite = steps.iter().all(|m| {
            m.phi
                .iter()
                .flatten()
                .chain(&m.b_prev)
                .chain(&m.b_cur)
                .all(|v| v.is_finite())
        });
        if !finite {
            return Err(Error::invalid(
                "speed",
                speed,
                "the exact step coefficients of the ring's modes are not finite at this step",
            ));
        }
        Ok(steps)
    }

    /// The real modes' values phi_n(x) at `x` (m along the ring) into
    /// `out`, and the residual flexibility R(x) (eq (MW5), (MW8)).
    fn shapes_at(&self, x: f64, phases: &mut Phases, out: &mut [f64]) -> f64 {
        let (bay, e, xi) = self.ring.locate(x);
        let n = self.ring.shape_functions(xi);
        phases.at_bay(&self.ring, bay);
        let mut k = 0;
        for (s, &(wave, paired)) in self.shapes[e].iter().zip(&self.waves) {
            let a = s[0] * n[0] + s[1] * n[1] + s[2] * n[2] + s[3] * n[3];
            let v = a * phases.values[wave];
            if paired {
                out[k] = std::f64::consts::SQRT_2 * v.re;
                out[k + 1] = std::f64::consts::SQRT_2 * v.im;
                k += 2;
            } else {
                out[k] = v.re;
                k += 1;
            }
        }
        self.ring.residual_at(e, &n, xi)
    }

    /// One pass at `speed` (m/s) over `profile` (z at x_j = j dx, m; the
    /// wheel starts above a sleeper at x = 0 and runs on round the ring):
    /// eq (MW7)-(MW10).
    pub fn run(&self, speed: f64, profile: &[f64]) -> Result<MovingPassResult> {
        let steps = self.steps(speed)?;
        let h = self.dx / speed;
        let w = self.wheel;
        let count = self.modes.len();
        let mut phases = Phases::new(&self.ring);
        let mut phi_prev = vec![0.0; count];
        let mut phi_cur = vec![0.0; count];
        let r0 = self.shapes_at(0.0, &mut phases, &mut phi_prev);
        // Static equilibrium under P0 at x = 0.
        let mut y: Vec<f64> = (0..count)
            .map(|k| phi_prev[k] * w.load / (self.modes[k].omega * self.modes[k].omega))
            .collect();
        let mut v = vec![0.0; count];
        let d0: f64 = (0..count).map(|k| phi_prev[k] * y[k]).sum::<f64>() + r0 * w.load;
        let (mut uw, mut uw_dot) = (0.0, 0.0);
        let mut force = Vec::with_capacity(profile.len());
        let mut out = Vec::with_capacity(profile.len());
        let Some(&z0) = profile.first() else {
            return Ok(MovingPassResult {
                force,
                profile: out,
            });
        };
        let mut f_prev = w.load + w.contact_stiffness * z0;
        force.push(f_prev);
        let kc = w.contact_stiffness;
        let hw = h * h / (6.0 * w.mass);
        let mut free = vec![0.0; count];
        for (j, &z) in profile.iter().enumerate().skip(1) {
            let x = j as f64 * self.dx;
            let r = self.shapes_at(x, &mut phases, &mut phi_cur);
            let mut u_free = 0.0;
            let mut s = r;
            for k in 0..count {
                let st = &steps[k];
                let fp = phi_prev[k] * f_prev;
                free[k] = st.phi[0][0].mul_add(y[k], st.phi[0][1].mul_add(v[k], st.b_prev[0] * fp));
                u_free += phi_cur[k] * free[k];
                s += phi_cur[k] * phi_cur[k] * st.b_cur[0];
            }
            let g_prev = f_prev - w.load;
            let w_free = uw + h * uw_dot + hw * (2.0 * g_prev - w.load);
            let f = (w.load + kc * (z - u_free + d0 - w_free)) / (1.0 + kc * s + kc * hw);
            for k in 0..count {
                let st = &steps[k];
                let fc = phi_cur[k] * f;
                let fp = phi_prev[k] * f_prev;
                let vn = st.phi[1][0].mul_add(
                    y[k],
                    st.phi[1][1].mul_add(v[k], st.b_prev[1].mul_add(fp, st.b_cur[1] * fc)),
                );
                y[k] = free[k] + st.b_cur[0] * fc;
                v[k] = vn;
            }
            let g = f - w.load;
            uw = w_free + hw * f;
            uw_dot += 0.5 * h * (g_prev + g) / w.mass;
            std::mem::swap(&mut phi_prev, &mut phi_cur);
            f_prev = f;
            force.push(f);
        }
        for (zj, fj) in profile.iter().zip(&force) {
            out.push(zj + w.wear_gain * (fj - w.load) / kc);
        }
        Ok(MovingPassResult {
            force,
            profile: out,
        })
    }
}

/// e^{i kappa_j n} for every Bloch wave j at the current bay n.
struct Phases {
    bay: usize,
    values: Vec<Complex64>,
}

impl Phases {
    fn new(ring: &Ring) -> Phases {
        let waves = ring.options().bays / 2 + 1;
        Phases {
            bay: usize::MAX,
            values: vec![Complex64::new(1.0, 0.0); waves],
        }
    }

    fn at_bay(&mut self, ring: &Ring, bay: usize) {
        if bay == self.bay {
            return;
        }
        self.bay = bay;
        for (j, v) in self.values.iter_mut().enumerate() {
            *v = Complex64::from_polar(1.0, ring.wave_phase(j) * bay as f64);
        }
    }
}
