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
//!
//! With [`MovingContact::Hertz`] the contact law of eq (MW9) is the Hertz
//! law with contact loss, F = C_H max(0, delta0 + b)^(3/2) (MW11), solved
//! at each step by Newton's method over the wheels' coupled laws; with
//! [`MovingPass::with_contact_filter`] the profile is filtered through
//! H(k) before the pass and the wear after (docs/model.md, "The Hertz
//! moving contact", "The contact filter of the moving pass").

// Index loops mirror the equations.
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;

mod complex;
mod simd;

use super::convolution::Convolver;
use super::time_domain::{ModeStep, foh_integrals, hertz_weights};
use crate::contact_filter::ContactFilter;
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
    /// The moving wheel of a train's contact (`c`: its k_c, K_b and a
    /// rigid wheel's mass) at the static load `load` P0 (N); a measured
    /// wheel receptance is refused (the moving pass integrates a rigid
    /// wheel, eq (MW9)).
    pub fn from_contact(c: &crate::pass::train::TrainContact, load: f64) -> Result<MovingWheel> {
        let mass = match &c.wheel {
            crate::pass::receptance::WheelReceptance::Rigid { mass } => *mass,
            crate::pass::receptance::WheelReceptance::Measured(_) => {
                return Err(Error::refused(
                    "the moving pass integrates a rigid wheel (eq (MW9)); a measured wheel \
                     receptance has no time-domain model here: give wheel_mass instead",
                ));
            }
        };
        let wheel = MovingWheel {
            contact_stiffness: c.contact_stiffness,
            mass,
            load,
            wear_gain: c.wear_gain,
        };
        wheel.validate()?;
        Ok(wheel)
    }

    fn validate(&self) -> Result<()> {
        require_positive("contact_stiffness", self.contact_stiffness)?;
        require_positive("wheel_mass", self.mass)?;
        require_positive("wheel_load", self.load)?;
        crate::error::require_finite("wear_gain", self.wear_gain)
    }
}

/// The contact law of a moving pass (docs/model.md, "The moving wheel",
/// the Hertz moving contact).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MovingContact {
    /// F = P0 + k_c b (eq (MW9)), b the contact's compression change, m.
    #[default]
    Linear,
    /// F = C_H max(0, delta0 + b)^(3/2) (eq (MW11)), contact loss where
    /// delta0 + b <= 0: C_H and the static approach delta0 of each wheel
    /// from its P0 and k_c, the law's tangent at P0 (delta0 = 3 P0 / (2
    /// k_c), C_H = P0 / delta0^(3/2), as the fixed-contact nonlinear
    /// pass's law about its static point).
    Hertz,
}

/// The Hertz law of one wheel: (C_H in N/m^(3/2), delta0 in m) of
/// [`MovingContact::Hertz`].
fn hertz_of(w: &MovingWheel) -> (f64, f64) {
    let delta0 = 1.5 * w.load / w.contact_stiffness;
    (w.load / delta0.powf(1.5), delta0)
}

/// The Hertz force C_H max(0, delta0 + b)^(3/2) (N) and its derivative in
/// b (N/m), eq (MW11).
fn hertz_force(law: (f64, f64), b: f64) -> (f64, f64) {
    let d = (law.1 + b).max(0.0);
    let r = d.sqrt();
    (law.0 * d * r, 1.5 * law.0 * r)
}

/// The tolerance of the Hertz contact's Newton iteration: every wheel's
/// force step below this times its P0.
const NEWTON_TOLERANCE: f64 = 1e-12;

/// What one step of a causal ring's complex mode costs in real
/// mode-steps of the moving pass, rounded up (`cargo bench --bench
/// moving`, same run, the sweeps in AVX2 registers: one wheel over 30 m,
/// 150,000 steps, 646 complex modes in 376-385 ms against 246 real modes
/// in 77-81 ms: 3.9-4.0 ns against 2.1-2.2 ns a mode-step, 1.85 times).
pub const COMPLEX_MODE_STEP_COST: f64 = 2.0;

/// The most Newton iterations at one step before the pass is refused.
const NEWTON_ITERATIONS: usize = 60;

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
    wheels: Vec<Placed>,
    dx: f64,
    modes: Vec<RealMode>,
    /// Per element of the bay, per Bloch mode (in the order of `modes`):
    /// its rail DOFs, times 1 / sqrt(N) (contiguous for the step loop).
    shapes: Vec<Vec<[Complex64; 4]>>,
    /// Per Bloch mode: its wave j and whether it is paired.
    waves: Vec<(usize, bool)>,
    contact: MovingContact,
    /// The contact filter and its discrete weights ([`hertz_weights`]);
    /// `None`: H = 1 (boxed: the pass stays small in `PassModel`).
    filter: Option<Box<(ContactFilter, Vec<f64>)>>,
    /// Wheels with filters of their own ([`MovingPass::with_wheel_filters`],
    /// two or more different ones; `filter` is then `None`).
    wheel_filters: Option<Box<WheelFilters>>,
    /// A causal ring's complex modes (eq (MW17)), which the pass steps in
    /// place of `modes`; `None` on a hysteretic ring (shared by the passes
    /// of [`MovingPass::on_grid`]).
    complex: Option<std::sync::Arc<complex::ComplexSet>>,
    /// Whether the per-wheel sweeps over the modes run in AVX2 registers
    /// where the CPU has them ([`MovingPass::with_vector_sweeps`]).
    vector: bool,
}

/// The contact filters of wheels with different contact patches: each
/// different filter with its weights, and each wheel's (an index).
#[derive(Debug, Clone, PartialEq)]
struct WheelFilters {
    kinds: Vec<(ContactFilter, Vec<f64>)>,
    of_wheel: Vec<usize>,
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
        MovingPass::with_wheels(ring, &[(0.0, wheel)], dx)
    }

    /// The pass of a train: `wheels` (offset behind the first wheel, m,
    /// from 0, strictly increasing; each offset rounded to the grid, so
    /// within dx / 2 of the given one) over `ring` on a grid of spacing
    /// `dx` (m).
    pub fn with_wheels(ring: Ring, wheels: &[(f64, MovingWheel)], dx: f64) -> Result<MovingPass> {
        let complex = match ring.causal_damping() {
            Some(_) => Some(std::sync::Arc::new(complex::ComplexSet::new(&ring)?)),
            None => None,
        };
        MovingPass::with_modes(ring, wheels, dx, complex)
    }

    /// The pass of `wheels` on this pass's ring on a grid of spacing `dx`
    /// (m), as [`MovingPass::with_wheels`] makes it (the linear contact, no
    /// contact filter), sharing this pass's complex modes where the ring is
    /// causal instead of decomposing each Bloch wave again (eq (MW17)): the
    /// same pass, bit for bit, for many grids and trains on one ring.
    pub fn on_grid(&self, wheels: &[(f64, MovingWheel)], dx: f64) -> Result<MovingPass> {
        MovingPass::with_modes(self.ring.clone(), wheels, dx, self.complex.clone())
    }

    /// [`MovingPass::with_wheels`] with the ring's complex modes given.
    fn with_modes(
        ring: Ring,
        wheels: &[(f64, MovingWheel)],
        dx: f64,
        complex: Option<std::sync::Arc<complex::ComplexSet>>,
    ) -> Result<MovingPass> {
        require_positive("dx", dx)?;
        if wheels.is_empty() {
            return Err(Error::invalid(
                "wheels",
                0,
                "a pass needs at least one wheel",
            ));
        }
        let mut placed: Vec<Placed> = Vec::with_capacity(wheels.len());
        for (i, &(offset, wheel)) in wheels.iter().enumerate() {
            wheel.validate()?;
            crate::error::require_finite(&format!("wheel[{i}].offset"), offset)?;
            let shift = (offset / dx).round();
            let after = placed.last().map_or(-1.0, |p| p.shift as f64);
            if offset < 0.0 || shift <= after {
                return Err(Error::invalid(
                    format!("wheel[{i}].offset"),
                    offset,
                    "must be >= 0 for the first wheel and increase by at least one grid step",
                ));
            }
            placed.push(Placed {
                wheel,
                shift: shift as usize,
            });
        }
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
            wheels: placed,
            dx,
            modes,
            shapes,
            waves,
            contact: MovingContact::Linear,
            filter: None,
            wheel_filters: None,
            complex,
            vector: true,
        })
    }

    /// The same pass through the contact filter H(k) (docs/model.md, "The
    /// moving wheel", the filter): the profile the wheels see is the
    /// profile convolved with the Hertz line filter's weights
    /// ([`hertz_weights`], the fixed-contact pass's), and the wear they lay
    /// is convolved with them again before it is added, so a sine's wear
    /// gains H(k)^2 as in A = 1 + K_b H(k)^2 (1 - D). Refuses a semi-axis
    /// that is not finite and > 0; `ContactFilter::None` removes a filter.
    pub fn with_contact_filter(mut self, filter: ContactFilter) -> Result<MovingPass> {
        self.wheel_filters = None;
        self.filter = match filter {
            ContactFilter::None => None,
            ContactFilter::Hertz { semi_axis } => {
                require_positive("contact_semi_axis", semi_axis)?;
                Some(Box::new((filter, hertz_weights(semi_axis, self.dx))))
            }
        };
        Ok(self)
    }

    /// The contact filter of the pass (the front wheel's where the wheels
    /// have their own, [`MovingPass::wheel_filters`]).
    pub fn contact_filter(&self) -> ContactFilter {
        match &self.wheel_filters {
            Some(w) => w.kinds[w.of_wheel[0]].0,
            None => self.filter.as_ref().map_or(ContactFilter::None, |f| f.0),
        }
    }

    /// The same pass with each wheel's own contact filter (`filters`, one
    /// per wheel, front first: the Hertz filter of each wheel's contact
    /// patch, whose semi-axis grows with its load as P^(1/3)): wheel a sees
    /// H_a * z and lays its wear through H_a (docs/model.md, "The contact
    /// filter of the moving pass"). Equal filters are the one filter of
    /// [`MovingPass::with_contact_filter`], bit for bit. Refuses a count
    /// that is not the wheels', a semi-axis that is not finite and > 0, and
    /// a mix of wheels with and without a filter.
    pub fn with_wheel_filters(self, filters: &[ContactFilter]) -> Result<MovingPass> {
        if filters.len() != self.wheels.len() {
            return Err(Error::invalid(
                "filters",
                filters.len(),
                format!("give one per wheel ({})", self.wheels.len()),
            ));
        }
        if filters.iter().all(|f| *f == filters[0]) {
            return self.with_contact_filter(filters[0]);
        }
        let mut kinds: Vec<(ContactFilter, Vec<f64>)> = Vec::new();
        let mut of_wheel = Vec::with_capacity(filters.len());
        for f in filters {
            let ContactFilter::Hertz { semi_axis } = *f else {
                return Err(Error::refused(
                    "every wheel's contact filter is on or every one is off",
                ));
            };
            require_positive("contact_semi_axis", semi_axis)?;
            let k = match kinds.iter().position(|(g, _)| g == f) {
                Some(k) => k,
                None => {
                    kinds.push((*f, hertz_weights(semi_axis, self.dx)));
                    kinds.len() - 1
                }
            };
            of_wheel.push(k);
        }
        let mut pass = self.with_contact_filter(ContactFilter::None)?;
        pass.wheel_filters = Some(Box::new(WheelFilters { kinds, of_wheel }));
        Ok(pass)
    }

    /// Each wheel's contact filter, front first.
    pub fn wheel_filters(&self) -> Vec<ContactFilter> {
        match &self.wheel_filters {
            Some(w) => w.of_wheel.iter().map(|&k| w.kinds[k].0).collect(),
            None => vec![self.contact_filter(); self.wheels.len()],
        }
    }

    /// The same pass with its per-wheel sweeps over the modes in AVX2
    /// registers where the CPU has them (`true`, the default) or as plain
    /// loops (`false`): the same operations in the same order, so the
    /// same bits (`src/pass/moving/simd.rs`); `false` is the reference
    /// the tests hold the vector sweeps to.
    pub fn with_vector_sweeps(mut self, on: bool) -> MovingPass {
        self.vector = on;
        self
    }

    /// Whether the per-wheel sweeps run in AVX2 registers (asked for, and
    /// the CPU has them).
    pub fn vector_sweeps(&self) -> bool {
        self.vector && simd::available()
    }

    /// The same pass with the contact law `contact` (linear by default).
    pub fn with_contact(mut self, contact: MovingContact) -> MovingPass {
        self.contact = contact;
        self
    }

    /// The contact law.
    pub fn contact(&self) -> MovingContact {
        self.contact
    }

    /// The ring.
    pub fn ring(&self) -> &Ring {
        &self.ring
    }

    /// The first wheel.
    pub fn wheel(&self) -> MovingWheel {
        self.wheels[0].wheel
    }

    /// Every wheel with its offset behind the first as the pass has it
    /// (rounded to the grid: a whole number of dx), m.
    pub fn wheels(&self) -> Vec<(f64, MovingWheel)> {
        self.wheels
            .iter()
            .map(|p| (p.shift as f64 * self.dx, p.wheel))
            .collect()
    }

    /// The same pass with every wheel's wear gain K_b times `factor` (the
    /// accelerated wear F K_b of the multi-pass simulation).
    pub fn with_wear_scaled(&self, factor: f64) -> Result<MovingPass> {
        crate::error::require_finite("acceleration", factor)?;
        let mut pass = self.clone();
        for p in &mut pass.wheels {
            p.wheel.wear_gain *= factor;
        }
        Ok(pass)
    }

    /// Refuses a speed (m/s) at which the modes' exact step coefficients
    /// (time step dx / V) are not finite, or that is not a number > 0.
    pub fn check_speed(&self, speed: f64) -> Result<()> {
        self.steps(speed).map(|_| ())
    }

    /// The number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.wheels.len()
    }

    /// The grid spacing, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The number of complex first-order modes integrated (a causal
    /// ring's, eq (MW17); 0 on a hysteretic ring, whose real modes are).
    pub fn complex_mode_count(&self) -> usize {
        self.complex.as_ref().map_or(0, |c| c.len())
    }

    /// The work of a step in real mode-steps, for the time estimate: the
    /// real modes, or the complex modes at [`COMPLEX_MODE_STEP_COST`] each.
    pub fn step_work(&self) -> usize {
        match &self.complex {
            None => self.modes.len(),
            Some(c) => (c.len() as f64 * COMPLEX_MODE_STEP_COST).ceil() as usize,
        }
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
    /// `out`, and the residual flexibility R(x) (eq (MW5), (MW8)): per
    /// real mode n, phi_n(x) = sum_d c_nd N_d(xi) over the element's four
    /// DOFs ([`MovingPass::place`]).
    fn shapes_at(&self, x: f64, local: &mut LocalShapes, out: &mut [f64]) -> f64 {
        let r = self.place(x, local);
        let [c0, c1, c2, c3] = &local.coefficients;
        let n = local.n;
        for (k, o) in out.iter_mut().enumerate() {
            *o = c0[k] * n[0] + c1[k] * n[1] + c2[k] * n[2] + c3[k] * n[3];
        }
        r
    }

    /// Places a wheel at `x` (m along the ring): its element's mode
    /// coefficients c_nd (the Bloch shapes with their bay's phase,
    /// [`LocalShapes`], recomputed only when the wheel enters another
    /// element) and its shape functions N_d(xi) into `local`; returns the
    /// residual flexibility R(x) (eq (MW5), (MW8)).
    fn place(&self, x: f64, local: &mut LocalShapes) -> f64 {
        let at = self.placement(x);
        local.place(self, &at);
        at.residual
    }

    /// Where `x` (m along the ring) lies and what the modes need there
    /// (eq (MW5), (MW8)): [`Placement`].
    #[inline(always)]
    fn placement(&self, x: f64) -> Placement {
        let (bay, element, xi) = self.ring.locate(x);
        let n = self.ring.shape_functions(xi);
        Placement {
            bay,
            element,
            n,
            residual: self.ring.residual_at(element, &n, xi),
        }
    }

    /// One pass at `speed` (m/s) over `profile` (z at x_j = j dx, m; the
    /// wheel starts above a sleeper at x = 0 and runs on round the ring):
    /// eq (MW7)-(MW10). With several wheels ([`MovingPass::with_wheels`]),
    /// the first wheel's force and the profile after all of them.
    pub fn run(&self, speed: f64, profile: &[f64]) -> Result<MovingPassResult> {
        let mut train = self.run_train(speed, profile)?;
        Ok(MovingPassResult {
            force: train.forces.swap_remove(0),
            profile: train.profile,
        })
    }

    /// One pass of every wheel at `speed` (m/s) over `profile` (z at x_j =
    /// j dx, m): the front wheel starts above a sleeper at x = 0, each
    /// other s_w behind it (on the ring), and the pass runs until the last
    /// wheel has crossed the profile (z = 0 off it). Each wheel lays its
    /// wear where it is (eq (MW10) per wheel, summed: first order in K_b
    /// within one pass, as the frequency-domain train pass); its force is
    /// recorded at the profile's points.
    pub fn run_train(&self, speed: f64, profile: &[f64]) -> Result<MovingTrainResult> {
        if let Some(w) = &self.wheel_filters {
            return self.run_wheel_filters(w, speed, profile);
        }
        let Some(filter) = &self.filter else {
            return self.run_train_on(speed, profile);
        };
        let mut convolver = Convolver::new(&filter.1, profile.len());
        let seen = convolver.apply(profile);
        let mut r = self.run_train_on(speed, &seen)?;
        let wear: Vec<f64> = r.profile.iter().zip(&seen).map(|(a, b)| a - b).collect();
        let laid = convolver.apply(&wear);
        r.profile = profile.iter().zip(&laid).map(|(z, w)| z + w).collect();
        Ok(r)
    }

    /// [`MovingPass::run_train`] with each wheel's own filter: wheel a sees
    /// H_a * z, the wear of the wheels of each filter is summed apart and
    /// laid through it (H_a * w_a), and the profile gains the sum.
    fn run_wheel_filters(
        &self,
        w: &WheelFilters,
        speed: f64,
        profile: &[f64],
    ) -> Result<MovingTrainResult> {
        let mut convolvers: Vec<Convolver> = (w.kinds.iter())
            .map(|(_, weights)| Convolver::new(weights, profile.len()))
            .collect();
        let seen: Vec<Vec<f64>> = convolvers.iter_mut().map(|c| c.apply(profile)).collect();
        let of_wheel: Vec<&[f64]> = w.of_wheel.iter().map(|&k| seen[k].as_slice()).collect();
        let (forces, outs) = self.run_seen(speed, &of_wheel, &w.of_wheel, seen.clone())?;
        let mut after = profile.to_vec();
        for ((c, out), seen) in convolvers.iter_mut().zip(&outs).zip(&seen) {
            let wear: Vec<f64> = out.iter().zip(seen).map(|(a, b)| a - b).collect();
            for (z, laid) in after.iter_mut().zip(c.apply(&wear)) {
                *z += laid;
            }
        }
        Ok(MovingTrainResult {
            forces,
            profile: after,
        })
    }

    /// The profiles the wheels see: one per different filter (the profile
    /// itself without one; through the pass's own weights), and each
    /// wheel's (an index into them).
    fn seen_profiles(&self, profile: &[f64]) -> (Vec<Vec<f64>>, Vec<usize>) {
        let nw = self.wheels.len();
        let apply = |w: &[f64]| Convolver::new(w, profile.len()).apply(profile);
        match (&self.wheel_filters, &self.filter) {
            (Some(w), _) => (
                w.kinds.iter().map(|(_, k)| apply(k)).collect(),
                w.of_wheel.clone(),
            ),
            (None, Some(f)) => (vec![apply(&f.1)], vec![0; nw]),
            (None, None) => (vec![profile.to_vec()], vec![0; nw]),
        }
    }

    /// [`MovingPass::run_train`] without the contact filter.
    fn run_train_on(&self, speed: f64, profile: &[f64]) -> Result<MovingTrainResult> {
        let nw = self.wheels.len();
        let (forces, mut outs) = self.run_seen(
            speed,
            &vec![profile; nw],
            &vec![0; nw],
            vec![profile.to_vec()],
        )?;
        Ok(MovingTrainResult {
            forces,
            profile: outs.swap_remove(0),
        })
    }

    /// A pass in which wheel a sees `seen[a]` and adds its wear to
    /// `outs[group[a]]`: each wheel's forces and the `outs`.
    fn run_seen(
        &self,
        speed: f64,
        seen: &[&[f64]],
        group: &[usize],
        outs: Vec<Vec<f64>>,
    ) -> Result<ForcesAndOuts> {
        let n = seen[0].len();
        let last = n + self.wheels.iter().map(|w| w.shift).max().unwrap_or(0);
        let mut r = Laid {
            forces: vec![vec![0.0; n]; self.wheels.len()],
            outs,
            group,
        };
        match &self.complex {
            None => {
                let rest = RealModes::at_rest(self, Columns::new(&self.steps(speed)?));
                let mut st = TrainState::new(self, speed, seen, rest);
                self.sweep_fast(&mut st, seen, last, &mut r)?;
            }
            Some(modes) => {
                let rest = complex::ComplexModes::at_rest(self, modes, speed)?;
                let mut st = TrainState::new(self, speed, seen, rest);
                self.sweep_fast(&mut st, seen, last, &mut r)?;
            }
        }
        Ok((r.forces, r.outs))
    }

    /// [`MovingPass::sweep`], the mode sweeps compiled for AVX2 where the
    /// CPU has it (the same operations in the same order, no FMA: the same
    /// bits).
    fn sweep_fast<M: ModeSet>(
        &self,
        st: &mut TrainState<M>,
        seen: &[&[f64]],
        last: usize,
        r: &mut Laid,
    ) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has avx2 (checked just above).
            return unsafe { self.sweep_avx2(st, seen, last, r) };
        }
        self.sweep(st, seen, last, r)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sweep_avx2<M: ModeSet>(
        &self,
        st: &mut TrainState<M>,
        seen: &[&[f64]],
        last: usize,
        r: &mut Laid,
    ) -> Result<()> {
        self.sweep(st, seen, last, r)
    }

    /// The steps 0..`last` of a pass: each wheel's force recorded and its
    /// wear laid (eq (MW10)) at the profile's points it is over.
    #[inline(always)]
    fn sweep<M: ModeSet>(
        &self,
        st: &mut TrainState<M>,
        seen: &[&[f64]],
        last: usize,
        r: &mut Laid,
    ) -> Result<()> {
        let n = seen[0].len();
        if last > 1 {
            st.place_and_free(self, 1);
        }
        for j in 0..last {
            if j > 0 {
                // The step's end and the next step's free response in one
                // sweep over the modes ([`ModeSet::end_and_free`]).
                st.contact_forces(self, seen, j)?;
                st.advance(self, (j + 1 < last).then_some(j + 1));
            }
            for (a, w) in self.wheels.iter().enumerate() {
                if let Some(i) = j.checked_sub(w.shift).filter(|&i| i < n) {
                    let f = st.force[a];
                    r.forces[a][i] = f;
                    r.outs[r.group[a]][i] +=
                        w.wheel.wear_gain * (f - w.wheel.load) / w.wheel.contact_stiffness;
                }
            }
        }
        Ok(())
    }
}

/// Each wheel's forces and the profiles the wheels added their wear to.
type ForcesAndOuts = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// What a sweep writes: each wheel's force, and the profiles the wheels
/// add their wear to (wheel a to `outs[group[a]]`).
struct Laid<'a> {
    forces: Vec<Vec<f64>>,
    outs: Vec<Vec<f64>>,
    group: &'a [usize],
}

/// The energy of one pass (check 5, docs/model.md "The moving wheel"):
/// the work of the contact forces on the ring's modes and on the wheels
/// against the energy they store and the modes dissipate, each integral by
/// the trapezoid rule on the pass's steps (J).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    /// int sum_n f_n q_n' dt: the contact forces' work on the modes
    /// (f_n = sum_a phi_n(x_a) F_a, down positive).
    pub work_on_track: f64,
    /// int sum_a (F_a - P0_a) u_w,a' dt: their work on the wheels (up
    /// positive), the static loads P0 balancing gravity.
    pub work_on_wheels: f64,
    /// The modes' energy at the end less at the start, sum_n (q_n'^2 +
    /// w_n^2 q_n^2) / 2 (unit modal mass).
    pub track_energy_change: f64,
    /// The wheels' kinetic energy at the end, sum_a m_a u_w,a'^2 / 2 (they
    /// start at rest).
    pub wheel_energy_change: f64,
    /// int sum_n 2 zeta_n w_n q_n'^2 dt: what the modes' damping dissipates.
    pub track_dissipated: f64,
}

impl MovingPass {
    /// One pass of every wheel as [`MovingPass::run_train`] with its
    /// energy balance ([`EnergyBalance`]): each mode is stepped exactly for
    /// its force taken linear over each step and each wheel exactly for its
    /// linear force, so the work equals the energy stored and dissipated
    /// up to the trapezoid rule's error in the integrals, O(h^2) (h = dx /
    /// V; check 5 measures it).
    pub fn run_energy(&self, speed: f64, profile: &[f64]) -> Result<EnergyBalance> {
        // Through the contact filters, each wheel sees its filtered profile.
        let (seen, of_wheel) = self.seen_profiles(profile);
        let of_wheel: Vec<&[f64]> = of_wheel.iter().map(|&k| seen[k].as_slice()).collect();
        let profile = &of_wheel[..];
        match &self.complex {
            None => {
                let rest = RealModes::at_rest(self, Columns::new(&self.steps(speed)?));
                self.energy_of(TrainState::new(self, speed, profile, rest), profile)
            }
            Some(modes) => {
                let rest = complex::ComplexModes::at_rest(self, modes, speed)?;
                self.energy_of(TrainState::new(self, speed, profile, rest), profile)
            }
        }
    }

    /// [`MovingPass::run_energy`] from the state `st` at rest.
    fn energy_of<M: ModeSet>(
        &self,
        mut st: TrainState<M>,
        profile: &[&[f64]],
    ) -> Result<EnergyBalance> {
        let last = profile[0].len() + self.wheels.iter().map(|w| w.shift).max().unwrap_or(0);
        // Per step end: the forces' power on the modes, the modes'
        // dissipation, sum_a (F - P0) u_w'.
        let rates = |st: &TrainState<M>| -> [f64; 3] {
            let [work, lost] = st.modes.rates(self, &st.force);
            let wheels = (self.wheels.iter().enumerate())
                .map(|(a, w)| (st.force[a] - w.wheel.load) * st.uw_dot[a])
                .sum();
            [work, lost, wheels]
        };
        let start = st.modes.energy(self);
        let (mut prev, mut sums) = ([0.0; 3], [0.0; 3]);
        for j in 1..last.max(1) {
            st.step(self, profile, j)?;
            let now = rates(&st);
            for i in 0..3 {
                sums[i] += 0.5 * st.h * (prev[i] + now[i]);
            }
            prev = now;
        }
        let kinetic = (self.wheels.iter().enumerate())
            .map(|(a, w)| 0.5 * w.wheel.mass * st.uw_dot[a] * st.uw_dot[a])
            .sum();
        Ok(EnergyBalance {
            work_on_track: sums[0],
            work_on_wheels: sums[2],
            track_energy_change: st.modes.energy(self) - start,
            wheel_energy_change: kinetic,
            track_dissipated: sums[1],
        })
    }
}

/// What one pass of several wheels gives.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingTrainResult {
    /// Per wheel (front first), F at each profile point x_j, N.
    pub forces: Vec<Vec<f64>>,
    /// The profile after every wheel, m.
    pub profile: Vec<f64>,
}

/// One wheel of a train on the ring: its wheel and how many grid steps it
/// runs behind the first (its offset over dx, rounded).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placed {
    wheel: MovingWheel,
    shift: usize,
}

/// What the wheels of a pass see of the track's modes (eq (MW7)-(MW8)):
/// the real modes of eq (MW4) ([`RealModes`]) or a causal ring's complex
/// modes ([`complex::ComplexModes`]). A step places the wheels, asks the
/// modes' free response at the step's end under each wheel, the
/// compliance of the forces at the step's end between each pair, and
/// then hands them the forces.
pub(super) trait ModeSet {
    /// Places wheel `a` where `at` says (its element and shape functions).
    fn place(&mut self, pass: &MovingPass, a: usize, at: &Placement);
    /// The modes' free response at the step's end and its value under
    /// each wheel (`u_free`).
    fn free(&mut self, u_free: &mut [f64]);
    /// Forms what [`ModeSet::compliance`] reads for the wheels placed.
    fn prepare(&mut self);
    /// S_ab: the modes' displacement under wheel a at the step's end per
    /// unit force of wheel b at the step's end.
    fn compliance(&self, a: usize, b: usize) -> f64;
    /// The step's end with the wheels' end forces `forces`.
    fn end(&mut self, forces: &[f64]);
    /// [`ModeSet::end`], then [`ModeSet::free`] at the next step (the
    /// wheels placed there): the same operations in the same order, in one
    /// sweep over the modes where a mode set can.
    #[inline(always)]
    fn end_and_free(&mut self, forces: &[f64], u_free: &mut [f64]) {
        self.end(forces);
        self.free(u_free);
    }
    /// The wheels' forces at the start (at rest, the wheels placed).
    fn start(&mut self, forces: &[f64]);
    /// The energy the modes store, J (unit modal mass: eq (MW4)'s
    /// oscillators or eq (MW17)'s springs and masses).
    fn energy(&self, pass: &MovingPass) -> f64;
    /// At the step's end with the wheels' forces `forces`: the forces'
    /// power on the modes and what the modes' damping dissipates, W.
    fn rates(&self, pass: &MovingPass, forces: &[f64]) -> [f64; 2];
}

/// The real modes of eq (MW4) in a pass: their exact steps as columns,
/// their state (y, v) and each wheel's values of them.
struct RealModes {
    columns: Columns,
    /// Per wheel, its modes' coefficients on its element.
    local: Vec<LocalShapes>,
    y: Vec<f64>,
    v: Vec<f64>,
    free: Vec<f64>,
    /// The share of the start in v at the step's end, (Phi (y, v))_v +
    /// b_prev,v f_n(start) (eq (MW7) without this step's forces).
    vpart: Vec<f64>,
    fp: Vec<f64>,
    fc: Vec<f64>,
    /// A moving wheel's coefficients times the modes' weights, per DOF
    /// ([`RealModes::update_pairs`]).
    weighted: [Vec<f64>; 4],
    phi_prev: Vec<Vec<f64>>,
    phi_cur: Vec<Vec<f64>>,
    /// Per pair of wheels (row-major), P_ab ([`RealModes::update_pairs`]).
    pairs: Vec<[[f64; 4]; 4]>,
    /// The per-wheel sweeps in AVX2 registers ([`MovingPass::vector_sweeps`]).
    avx2: bool,
}

/// The state of a pass: the modes, each wheel's force, its displacement
/// and velocity, and its static deflection at the start.
struct TrainState<M> {
    modes: M,
    residual: Vec<f64>,
    /// Per wheel, the modes' free response under it.
    u_free: Vec<f64>,
    force: Vec<f64>,
    uw: Vec<f64>,
    uw_dot: Vec<f64>,
    d0: Vec<f64>,
    /// The contact laws' system (row-major, wheels x wheels) and its
    /// right-hand side, then the forces (reused at every step).
    system: Vec<f64>,
    rhs: Vec<f64>,
    /// The Hertz contact's G_ab and c_a ([`TrainState::solve_hertz`]) and
    /// its Newton system (row-major) and residual.
    compliance: Vec<f64>,
    reach: Vec<f64>,
    jacobian: Vec<f64>,
    residual_f: Vec<f64>,
    /// The places the front wheel passed, for the wheels behind it.
    placements: Placements,
    h: f64,
    /// Per wheel h^2 / (6 m_a) (eq (MW9)'s share of the force's change).
    hw: Vec<f64>,
}

impl RealModes {
    /// At rest in the static equilibrium of every wheel's load, the front
    /// wheel above a sleeper at x = 0 (eq (MW9)'s start): q_n = sum_a
    /// phi_n(x_a) P0_a / w_n^2. Returns the modes, each wheel's residual
    /// flexibility and its static deflection d0 (the loads' own share
    /// through the residual included).
    fn at_rest(pass: &MovingPass, columns: Columns) -> (RealModes, Vec<f64>, Vec<f64>) {
        let count = pass.modes.len();
        let nw = pass.wheels.len();
        let mut m = RealModes {
            columns,
            local: (0..nw).map(|_| LocalShapes::new(pass)).collect(),
            y: vec![0.0; count],
            v: vec![0.0; count],
            free: vec![0.0; count],
            vpart: vec![0.0; count],
            fp: vec![0.0; count],
            fc: vec![0.0; count],
            weighted: std::array::from_fn(|_| vec![0.0; count]),
            phi_prev: vec![vec![0.0; count]; nw],
            phi_cur: vec![vec![0.0; count]; nw],
            pairs: vec![[[0.0; 4]; 4]; nw * nw],
            avx2: pass.vector_sweeps(),
        };
        let mut residual = vec![0.0; nw];
        for (a, w) in pass.wheels.iter().enumerate() {
            let x = -(w.shift as f64) * pass.dx;
            residual[a] = pass.shapes_at(x, &mut m.local[a], &mut m.phi_prev[a]);
            for k in 0..count {
                let w2 = pass.modes[k].omega * pass.modes[k].omega;
                m.y[k] += m.phi_prev[a][k] * w.wheel.load / w2;
            }
        }
        let d0 = (pass.wheels.iter().enumerate())
            .map(|(a, w)| {
                let modal: f64 = (0..count).map(|k| m.phi_prev[a][k] * m.y[k]).sum();
                modal + residual[a] * w.wheel.load
            })
            .collect();
        (m, residual, d0)
    }
}

impl<M: ModeSet> TrainState<M> {
    /// The wheels at rest on `modes` (at rest too: [`RealModes::at_rest`]),
    /// each with its residual flexibility and static deflection d0, the
    /// front wheel's force from the profile's first point; returns the
    /// state and the wheels' start forces.
    fn new(
        pass: &MovingPass,
        speed: f64,
        seen: &[&[f64]],
        (modes, residual, d0): (M, Vec<f64>, Vec<f64>),
    ) -> TrainState<M> {
        let nw = pass.wheels.len();
        let h = pass.dx / speed;
        let mut st = TrainState {
            modes,
            residual,
            u_free: vec![0.0; nw],
            force: vec![0.0; nw],
            uw: vec![0.0; nw],
            uw_dot: vec![0.0; nw],
            d0,
            system: vec![0.0; nw * nw],
            rhs: vec![0.0; nw],
            compliance: vec![0.0; nw * nw],
            reach: vec![0.0; nw],
            jacobian: vec![0.0; nw * nw],
            residual_f: vec![0.0; nw],
            placements: Placements::new(pass),
            h,
            hw: (pass.wheels.iter())
                .map(|w| h * h / (6.0 * w.wheel.mass))
                .collect(),
        };
        for (a, w) in pass.wheels.iter().enumerate() {
            let z = if w.shift == 0 {
                seen[a].first().copied().unwrap_or(0.0)
            } else {
                0.0
            };
            st.force[a] = match pass.contact {
                MovingContact::Linear => w.wheel.load + w.wheel.contact_stiffness * z,
                MovingContact::Hertz => hertz_force(hertz_of(&w.wheel), z).0,
            };
        }
        st.modes.start(&st.force);
        st
    }

    /// The Hertz forces at step j (eq (MW11)): F_a = H_a(b_a), b_a = c_a -
    /// sum_b G_ab F_b the compression change at the step's end (the linear
    /// system's rows over k_c), by Newton's method from the linear forces in
    /// `rhs`: J_ab = delta_ab + H_a'(b_a) G_ab (a wheel out of contact,
    /// H_a' = 0, gets F_a = 0 exactly). For one wheel the residual F -
    /// H(c - G F) is increasing and concave, so Newton converges from any
    /// start; every wheel's step must fall below [`NEWTON_TOLERANCE`] P0
    /// within [`NEWTON_ITERATIONS`], else the pass is refused.
    fn solve_hertz(&mut self, pass: &MovingPass, j: usize) -> Result<()> {
        let nw = pass.wheels.len();
        for _ in 0..NEWTON_ITERATIONS {
            let f = &self.rhs;
            for (a, w) in pass.wheels.iter().enumerate() {
                let row = &self.compliance[a * nw..(a + 1) * nw];
                let b = self.reach[a] - row.iter().zip(f).map(|(g, f)| g * f).sum::<f64>();
                let (h, slope) = hertz_force(hertz_of(&w.wheel), b);
                self.residual_f[a] = f[a] - h;
                for c in 0..nw {
                    let delta = if a == c { 1.0 } else { 0.0 };
                    self.jacobian[a * nw + c] = delta + slope * row[c];
                }
            }
            if !solve_small(&mut self.jacobian, &mut self.residual_f) {
                break;
            }
            let mut done = true;
            for (a, w) in pass.wheels.iter().enumerate() {
                self.rhs[a] -= self.residual_f[a];
                done &= self.residual_f[a].abs() <= NEWTON_TOLERANCE * w.wheel.load;
            }
            if done {
                return Ok(());
            }
        }
        Err(Error::invalid(
            "step",
            j,
            "the Hertz contact's Newton iteration did not converge at this step",
        ))
    }

    /// One step to time index j: the modes' free response, the wheels'
    /// forces from the contact laws at the step's end (one small linear
    /// system: S_ab from [`ModeSet::compliance`] plus R(x_a) delta_ab),
    /// then the forces' share (eq (MW7)-(MW9)).
    fn step(&mut self, pass: &MovingPass, seen: &[&[f64]], j: usize) -> Result<()> {
        self.place_and_free(pass, j);
        self.contact_forces(pass, seen, j)?;
        self.advance(pass, None);
        Ok(())
    }

    /// The wheels placed at step j's end and the modes' free response
    /// there under each ([`ModeSet::free`]).
    #[inline(always)]
    fn place_and_free(&mut self, pass: &MovingPass, j: usize) {
        self.place(pass, j);
        self.modes.free(&mut self.u_free);
    }

    /// Each wheel placed at step j's end: its residual flexibility R(x_a).
    #[inline(always)]
    fn place(&mut self, pass: &MovingPass, j: usize) {
        for (a, w) in pass.wheels.iter().enumerate() {
            let at = self.placements.at(pass, j, w.shift);
            self.modes.place(pass, a, &at);
            self.residual[a] = at.residual;
        }
    }

    /// The wheels' forces at step j's end into `rhs`, the wheels placed
    /// and the free response known ([`TrainState::place_and_free`]): one
    /// small linear system (S_ab from [`ModeSet::compliance`] plus R(x_a)
    /// delta_ab), then the Hertz contact's Newton iteration.
    #[inline(always)]
    fn contact_forces(&mut self, pass: &MovingPass, seen: &[&[f64]], j: usize) -> Result<()> {
        let nw = pass.wheels.len();
        let h = self.h;
        self.modes.prepare();
        let (m, rhs) = (&mut self.system, &mut self.rhs);
        for (a, w) in pass.wheels.iter().enumerate() {
            let (kc, wh) = (w.wheel.contact_stiffness, w.wheel);
            let u_free = self.u_free[a];
            for b in a..nw {
                let s = self.modes.compliance(a, b);
                m[a * nw + b] = kc * s;
                if b > a {
                    // S is symmetric: row b's k_c times it.
                    m[b * nw + a] = pass.wheels[b].wheel.contact_stiffness * s;
                }
            }
            let hw = self.hw[a];
            m[a * nw + a] += 1.0 + kc * (self.residual[a] + hw);
            let z = j
                .checked_sub(w.shift)
                .and_then(|i| seen[a].get(i))
                .copied()
                .unwrap_or(0.0);
            let g_prev = self.force[a] - wh.load;
            let w_free = self.uw[a] + h * self.uw_dot[a] + hw * (2.0 * g_prev - wh.load);
            rhs[a] = wh.load + kc * (z - u_free + self.d0[a] - w_free);
        }
        if pass.contact == MovingContact::Hertz {
            self.hertz_rows(pass);
        }
        if !solve_small(&mut self.system, &mut self.rhs) {
            return Err(Error::invalid(
                "wheels",
                nw,
                "the contact laws of the wheels are singular at a step",
            ));
        }
        if pass.contact == MovingContact::Hertz {
            self.solve_hertz(pass, j)?;
        }
        Ok(())
    }

    /// The linear contact system's rows over k_c, for the Hertz Newton
    /// iteration: b_a(F) = c_a - sum_b G_ab F_b (`compliance` G, `reach` c).
    fn hertz_rows(&mut self, pass: &MovingPass) {
        let nw = pass.wheels.len();
        for (a, w) in pass.wheels.iter().enumerate() {
            let kc = w.wheel.contact_stiffness;
            for b in 0..nw {
                let delta = if a == b { 1.0 } else { 0.0 };
                self.compliance[a * nw + b] = (self.system[a * nw + b] - delta) / kc;
            }
            self.reach[a] = (self.rhs[a] - w.wheel.load) / kc;
        }
    }

    /// The step's end once the contact forces (`rhs`) are known: the modes
    /// (eq MW7, the hold with the force at both ends) and the wheels (eq
    /// MW9, exact for a linear force), then the end values become the next
    /// step's start. With `next`, the wheels are placed at that step and
    /// the modes' free response there is formed in the same sweep
    /// ([`ModeSet::end_and_free`]; the operations of `end` then `free`).
    #[inline(always)]
    fn advance(&mut self, pass: &MovingPass, next: Option<usize>) {
        let h = self.h;
        match next {
            Some(j) => {
                self.place(pass, j);
                self.modes.end_and_free(&self.rhs, &mut self.u_free);
            }
            None => self.modes.end(&self.rhs),
        }
        let f = &self.rhs;
        for (a, w) in pass.wheels.iter().enumerate() {
            let wh = w.wheel;
            let hw = self.hw[a];
            let g_prev = self.force[a] - wh.load;
            self.uw[a] += h * self.uw_dot[a] + hw * (2.0 * g_prev + f[a] - wh.load);
            self.uw_dot[a] += 0.5 * h * (g_prev + f[a] - wh.load) / wh.mass;
        }
        self.force.copy_from_slice(f);
    }
}

impl ModeSet for RealModes {
    #[inline(always)]
    fn place(&mut self, pass: &MovingPass, a: usize, at: &Placement) {
        self.local[a].place(pass, at);
    }

    #[inline(always)]
    fn free(&mut self, u_free: &mut [f64]) {
        self.free_and_shapes(u_free);
    }

    #[inline(always)]
    fn prepare(&mut self) {
        self.update_pairs();
    }

    #[inline(always)]
    fn compliance(&self, a: usize, b: usize) -> f64 {
        let nw = self.local.len();
        pair_compliance(&self.local[a].n, &self.local[b].n, &self.pairs[a * nw + b])
    }

    #[inline(always)]
    fn end(&mut self, forces: &[f64]) {
        self.modes_end(forces);
        std::mem::swap(&mut self.phi_prev, &mut self.phi_cur);
        std::mem::swap(&mut self.fp, &mut self.fc);
    }

    /// In one sweep over the modes where the CPU has AVX2 and there are at
    /// most [`simd::FUSED_WHEELS`] wheels ([`simd::end_and_free`]): each
    /// mode's state, hold and values read once a step. It leaves y, v and
    /// the start force unformed (`free` and `vpart` carry them), which only
    /// [`ModeSet::energy`] and [`ModeSet::rates`] read: the energy's steps
    /// are [`TrainState::step`]'s, one `end` then one `free`.
    #[inline(always)]
    fn end_and_free(&mut self, forces: &[f64], u_free: &mut [f64]) {
        if !(self.avx2 && forces.len() <= simd::FUSED_WHEELS) {
            self.end(forces);
            self.free(u_free);
            return;
        }
        let (free, vpart) = (&mut self.free, &mut self.vpart);
        simd::end_and_free(
            &self.columns,
            (free, vpart),
            &self.local,
            &mut self.phi_cur,
            forces,
            u_free,
        );
    }

    /// The modes' force at the start, f_n = sum_a phi_n(x_a) F_a.
    fn start(&mut self, forces: &[f64]) {
        simd::combine(self.avx2, &self.phi_prev, forces, &mut self.fp);
    }

    /// sum_n (q_n'^2 + w_n^2 q_n^2) / 2 in the scaled state (y, y' / w).
    fn energy(&self, pass: &MovingPass) -> f64 {
        (0..self.y.len())
            .map(|k| {
                let w = pass.modes[k].omega;
                0.5 * w * w * (self.y[k] * self.y[k] + self.v[k] * self.v[k])
            })
            .sum()
    }

    /// sum_n f_n q_n' and sum_n 2 zeta_n w_n q_n'^2 (after a step, `fp`
    /// holds the modes' force at its end: the step swaps it in as the next
    /// step's start force).
    fn rates(&self, pass: &MovingPass, _forces: &[f64]) -> [f64; 2] {
        let mut r = [0.0; 2];
        for (k, m) in pass.modes.iter().enumerate() {
            let qd = m.omega * self.v[k];
            r[0] += self.fp[k] * qd;
            r[1] += 2.0 * m.zeta * m.omega * qd * qd;
        }
        r
    }
}

impl RealModes {
    /// The pair matrices P_ab[d][e] = sum_n c_a,nd b_n c_b,ne (b_n the
    /// modes' `b_cur` weights on y) of every pair of wheels one of which
    /// entered another element since they were formed: S_ab of
    /// [`ModeSet::compliance`] is N_a^T P_ab N_b, 16 products a step instead
    /// of a sum over the modes.
    ///
    /// Each pair is formed once, from the later of its wheels that moved
    /// (a, in the wheels' order: P_ab = sum_n (c_a,nd b_n) c_b,ne, P_ba its
    /// transpose, P_aa transposed too), the weighted coefficients c_a,nd
    /// b_n of a formed once for all its pairs.
    fn update_pairs(&mut self) {
        let nw = self.local.len();
        for a in (0..nw).filter(|&a| self.local[a].moved) {
            for (w, c) in self.weighted.iter_mut().zip(&self.local[a].coefficients) {
                for (g, (&x, &b)) in w.iter_mut().zip(c.iter().zip(&self.columns.bc0)) {
                    *g = x * b;
                }
            }
            // The pairs of a whose other wheel b is not a later moved one.
            for b in (0..nw).filter(|&b| b <= a || !self.local[b].moved) {
                let cb = &self.local[b].coefficients;
                let p: [[f64; 4]; 4] = std::array::from_fn(|d| {
                    std::array::from_fn(|e| dot(&self.weighted[d], &cb[e]))
                });
                self.pairs[a * nw + b] = p;
                self.pairs[b * nw + a] = std::array::from_fn(|d| std::array::from_fn(|e| p[e][d]));
            }
        }
        for l in &mut self.local {
            l.moved = false;
        }
    }

    /// The modes' free response at the step's end, free_n = Phi (y, v)_n +
    /// b_prev,n f_n(start) (eq (MW7) without this step's forces), and the
    /// start's share in v_n, vpart_n (summed as eq (MW7)'s v row, so that
    /// the end adds b_cur,v f_n(end) to the same bits); then per
    /// wheel a its modes' values phi_n(x_a) = sum_d c_a,nd N_a,d (eq
    /// (MW8); the wheel placed by [`MovingPass::place`]) and u_free,a =
    /// sum_n phi_n(x_a) free_n in one sweep over the modes
    /// ([`simd::shapes_dot`]: four interleaved partial sums, then the
    /// remainder; the order fixed, the result deterministic).
    #[inline(always)]
    fn free_and_shapes(&mut self, u_free: &mut [f64]) {
        let c = &self.columns;
        let n = self.y.len();
        let (y, v, fp) = (&self.y[..n], &self.v[..n], &self.fp[..n]);
        let (p00, p01, bp0) = (&c.p00[..n], &c.p01[..n], &c.bp0[..n]);
        let (p10, p11, bp1) = (&c.p10[..n], &c.p11[..n], &c.bp1[..n]);
        let (free, vpart) = (&mut self.free[..n], &mut self.vpart[..n]);
        for k in 0..n {
            free[k] = p00[k] * y[k] + p01[k] * v[k] + bp0[k] * fp[k];
            vpart[k] = p10[k] * y[k] + p11[k] * v[k] + bp1[k] * fp[k];
        }
        let free = &self.free[..n];
        for ((l, phi), u) in (self.local.iter())
            .zip(&mut self.phi_cur)
            .zip(u_free.iter_mut())
        {
            *u = simd::shapes_dot(self.avx2, &l.coefficients, l.n, free, phi);
        }
    }

    /// The modes at the step's end (eq (MW7), the hold with the force at
    /// both ends), the end force f_n = sum_a phi_n(x_a) F_a (the wheels'
    /// forces `f`, summed in the wheels' order: [`simd::combine`]) into
    /// `fc`, then the modes' state.
    #[inline(always)]
    fn modes_end(&mut self, f: &[f64]) {
        let c = &self.columns;
        let n = self.y.len();
        simd::combine(self.avx2, &self.phi_cur, f, &mut self.fc[..n]);
        let (vpart, free, fc) = (&self.vpart[..n], &self.free[..n], &self.fc[..n]);
        let (bc0, bc1) = (&c.bc0[..n], &c.bc1[..n]);
        let (y, v) = (&mut self.y[..n], &mut self.v[..n]);
        for k in 0..n {
            y[k] = free[k] + bc0[k] * fc[k];
            v[k] = vpart[k] + bc1[k] * fc[k];
        }
    }
}

/// S_ab = N_a^T P_ab N_b: the compliance of a pair of wheels from their
/// shape functions `na`, `nb` and their pair matrix `pair` (the modes'
/// share formed when a wheel entered an element: [`ModeSet::prepare`]).
#[inline(always)]
fn pair_compliance(na: &[f64; 4], nb: &[f64; 4], pair: &[[f64; 4]; 4]) -> f64 {
    (0..4)
        .map(|d| na[d] * (0..4).map(|e| pair[d][e] * nb[e]).sum::<f64>())
        .sum()
}

/// The modes' exact steps ([`ModeStep`]) as columns, one vector per
/// coefficient (the step loops read them in order and vectorise).
struct Columns {
    p00: Vec<f64>,
    p01: Vec<f64>,
    p10: Vec<f64>,
    p11: Vec<f64>,
    bp0: Vec<f64>,
    bp1: Vec<f64>,
    bc0: Vec<f64>,
    bc1: Vec<f64>,
    /// The same coefficients of the whole blocks of four modes
    /// interleaved for the fused sweep ([`simd::BLOCK_FIELDS`]): block b
    /// holds bc0, bc1, p00, p01, bp0, p10, p11, bp1 of modes 4 b..4 b + 4,
    /// four lanes each, so that one pointer reaches them all.
    blocks: Vec<f64>,
}

impl Columns {
    fn new(steps: &[ModeStep]) -> Columns {
        let col = |f: fn(&ModeStep) -> f64| steps.iter().map(f).collect();
        let field = |s: &ModeStep, i: usize| match i {
            0 => s.b_cur[0],
            1 => s.b_cur[1],
            2 => s.phi[0][0],
            3 => s.phi[0][1],
            4 => s.b_prev[0],
            5 => s.phi[1][0],
            6 => s.phi[1][1],
            _ => s.b_prev[1],
        };
        let blocks = (steps.chunks_exact(4))
            .flat_map(|b| {
                (0..simd::BLOCK_FIELDS).flat_map(move |i| b.iter().map(move |s| field(s, i)))
            })
            .collect();
        Columns {
            blocks,
            p00: col(|s| s.phi[0][0]),
            p01: col(|s| s.phi[0][1]),
            p10: col(|s| s.phi[1][0]),
            p11: col(|s| s.phi[1][1]),
            bp0: col(|s| s.b_prev[0]),
            bp1: col(|s| s.b_prev[1]),
            bc0: col(|s| s.b_cur[0]),
            bc1: col(|s| s.b_cur[1]),
        }
    }
}

/// The dot product in four interleaved partial sums (so that it
/// vectorises; the order of the sum is fixed, the result deterministic).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Solves m x = b (a few unknowns; m row-major, n x n with n = b's
/// length) in place by Gaussian elimination with partial pivoting: x in
/// `b`; `false` where a pivot vanishes. The sizes of a bogie and a car
/// are compiled apart (the same operations, unrolled).
fn solve_small(m: &mut [f64], b: &mut [f64]) -> bool {
    match b.len() {
        1 => eliminate(m, b, 1),
        2 => eliminate(m, b, 2),
        3 => eliminate(m, b, 3),
        4 => eliminate(m, b, 4),
        n => eliminate(m, b, n),
    }
}

/// [`solve_small`] for n unknowns.
#[inline(always)]
fn eliminate(m: &mut [f64], b: &mut [f64], n: usize) -> bool {
    let (m, b) = (&mut m[..n * n], &mut b[..n]);
    for k in 0..n {
        let Some(p) = (k..n).max_by(|&i, &j| m[i * n + k].abs().total_cmp(&m[j * n + k].abs()))
        else {
            return false;
        };
        if p != k {
            for c in 0..n {
                m.swap(k * n + c, p * n + c);
            }
            b.swap(k, p);
        }
        let pivot = m[k * n + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        for i in k + 1..n {
            let f = m[i * n + k] / pivot;
            for c in k..n {
                m[i * n + c] -= f * m[k * n + c];
            }
            b[i] -= f * b[k];
        }
    }
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|c| m[k * n + c] * b[c]).sum();
        b[k] = (b[k] - s) / m[k * n + k];
    }
    true
}

/// Where a wheel is on the ring ([`Ring::locate`]) and what the modes
/// need there: its bay and element, the element's shape functions N_d(xi)
/// and the residual flexibility R(x) (m/N, eq (MW5)).
#[derive(Debug, Clone, Copy)]
pub(super) struct Placement {
    bay: usize,
    element: usize,
    n: [f64; 4],
    residual: f64,
}

/// The places of step i = j - shift: every wheel passes the places the
/// front wheel passed (x = (j - shift) dx, the same value for the same i),
/// so a wheel behind it reads what the front wheel's step computed
/// (`MovingPass::placement`: a remainder, two divisions for the cell, five
/// for the residual) instead of computing it again. A ring of slots, one
/// per step of the train's length; none for one wheel or where they would
/// pass [`PLACEMENT_CACHE_BYTES`].
struct Placements {
    slots: Vec<(usize, Placement)>,
}

/// The most memory the places of [`Placements`] take (32 MB: a train of
/// 100 m on a 0.2 mm grid).
const PLACEMENT_CACHE_BYTES: usize = 32 << 20;

impl Placements {
    fn new(pass: &MovingPass) -> Placements {
        let span = pass.wheels.iter().map(|w| w.shift).max().unwrap_or(0) + 1;
        let fits = span * std::mem::size_of::<(usize, Placement)>() <= PLACEMENT_CACHE_BYTES;
        let empty = Placement {
            bay: 0,
            element: 0,
            n: [0.0; 4],
            residual: 0.0,
        };
        let count = if pass.wheels.len() > 1 && fits {
            span
        } else {
            0
        };
        Placements {
            slots: vec![(usize::MAX, empty); count],
        }
    }

    /// The placement at step j of a wheel `shift` steps behind the front
    /// (x = (j - shift) dx, the pass's formula): from its slot where a
    /// wheel passed it last, else computed (and kept where x >= 0).
    #[inline(always)]
    fn at(&mut self, pass: &MovingPass, j: usize, shift: usize) -> Placement {
        let x = (j as f64 - shift as f64) * pass.dx;
        let Some(i) = j.checked_sub(shift).filter(|_| !self.slots.is_empty()) else {
            return pass.placement(x);
        };
        let len = self.slots.len();
        let slot = &mut self.slots[i % len];
        if slot.0 != i {
            *slot = (i, pass.placement(x));
        }
        slot.1
    }
}

/// One wheel's mode coefficients on its current element: per DOF d of
/// the element (w, psi at each end) and real mode n, c_nd such that
/// phi_n(x) = sum_d c_nd N_d(xi) (eq (MW1), (MW8)): the Bloch shape's DOF
/// times e^{i kappa_j b} at the wheel's bay b, its real part (times
/// sqrt(2) and then its imaginary part for a paired wave).
struct LocalShapes {
    bay: usize,
    element: usize,
    /// Whether the coefficients changed since the pair matrices were
    /// formed ([`TrainState::pairs`]).
    moved: bool,
    /// The shape functions N_d(xi) at the wheel's place.
    n: [f64; 4],
    /// e^{i kappa_j b} for every Bloch wave j at the current bay b.
    phases: Vec<Complex64>,
    coefficients: [Vec<f64>; 4],
    /// The same coefficients of the whole blocks of four modes
    /// interleaved for the fused sweep: block b holds c_nd of modes
    /// 4 b..4 b + 4 for d = 0..4, four lanes each.
    blocks: Vec<f64>,
}

impl LocalShapes {
    /// The wheel's coefficients and shape functions where `at` says.
    #[inline(always)]
    fn place(&mut self, pass: &MovingPass, at: &Placement) {
        self.at(pass, at.bay, at.element);
        self.n = at.n;
    }

    fn new(pass: &MovingPass) -> LocalShapes {
        let waves = pass.ring.options().bays / 2 + 1;
        let count = pass.modes.len();
        LocalShapes {
            bay: usize::MAX,
            element: usize::MAX,
            moved: true,
            n: [0.0; 4],
            phases: vec![Complex64::new(1.0, 0.0); waves],
            coefficients: std::array::from_fn(|_| vec![0.0; count]),
            blocks: vec![0.0; 4 * (count - count % 4)],
        }
    }

    /// The coefficients on element `element` of bay `bay` (recomputed only
    /// where either changed).
    fn at(&mut self, pass: &MovingPass, bay: usize, element: usize) {
        if (bay, element) == (self.bay, self.element) {
            return;
        }
        if bay != self.bay {
            for (j, v) in self.phases.iter_mut().enumerate() {
                *v = Complex64::from_polar(1.0, pass.ring.wave_phase(j) * bay as f64);
            }
        }
        (self.bay, self.element) = (bay, element);
        self.moved = true;
        let mut k = 0;
        for (s, &(wave, paired)) in pass.shapes[element].iter().zip(&pass.waves) {
            let phase = self.phases[wave];
            for (d, c) in self.coefficients.iter_mut().enumerate() {
                let v = s[d] * phase;
                if paired {
                    c[k] = std::f64::consts::SQRT_2 * v.re;
                    c[k + 1] = std::f64::consts::SQRT_2 * v.im;
                } else {
                    c[k] = v.re;
                }
            }
            k += 1 + paired as usize;
        }
        for (b, block) in self.blocks.chunks_exact_mut(16).enumerate() {
            for (d, c) in self.coefficients.iter().enumerate() {
                block[4 * d..4 * d + 4].copy_from_slice(&c[4 * b..4 * b + 4]);
            }
        }
    }
}
