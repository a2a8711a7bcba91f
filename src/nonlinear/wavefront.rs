//! Several nonlinear passes at once: a wavefront over passes
//! ([`NonlinearPass::run_passes`]).
//!
//! A pass at grid point j needs the previous pass's output only at points
//! <= j (the wear does not feed back within a pass, and the hold's step to
//! x_j needs the input at x_j). So [`LANES`] passes run side by side, lane p
//! one grid point behind lane p - 1 (skew 1): at wavefront step t lane p is
//! at j = t - p, and its input z_j is what lane p - 1 wrote at step t - 1.
//! Every lane does the scalar pass's operations in the scalar pass's order
//! (the modal step, the Newton iteration of b = base + S n(b) with its
//! stopping test, the force and the wear of the instantaneous load), the
//! lanes side by side in SIMD registers: a lane whose Newton iteration has
//! stopped keeps its root while the others go on. So the wavefront gives
//! the bits of [`NonlinearPass::run_pass`] pass after pass (tested), and
//! the step-doubling error estimate of a pass
//! ([`NonlinearPass::run_pass_with_error`]) holds for it unchanged.
//!
//! The recursion in x of one pass is a chain of dependent operations (the
//! modal step, then Newton's square roots); side by side, eight
//! independent chains fill the pipeline that one leaves idle.

use super::{ContactLaw, MAX_NEWTON, NonlinearPass, PassOutput};
use crate::error::{Error, Result};
use crate::pass::time_domain::ModeStep;

/// Passes side by side in one wavefront (lanes).
pub const LANES: usize = 8;
type Lanes = [f64; LANES];
type Mask = [bool; LANES];

/// The hold's coefficients of every mode, one lane per pass (speed ratio).
struct Coefficients {
    phi00: Vec<Lanes>,
    phi01: Vec<Lanes>,
    phi10: Vec<Lanes>,
    phi11: Vec<Lanes>,
    bp0: Vec<Lanes>,
    bp1: Vec<Lanes>,
    bc0: Vec<Lanes>,
    bc1: Vec<Lanes>,
    /// The output weights 1 - p_i (the same in every lane).
    weights: Vec<f64>,
    /// S = sum_i (1 - p_i) b_cur_i[0] per lane (the scalar pass's sum).
    direct: Lanes,
}

impl Coefficients {
    /// Lane p from `lanes[p]`; lanes past `lanes.len()` repeat lane 0 (they
    /// are never active).
    fn new(lanes: &[Vec<ModeStep>], weights: &[f64]) -> Self {
        let m = weights.len();
        let pick = |f: &dyn Fn(&ModeStep) -> f64| -> Vec<Lanes> {
            (0..m)
                .map(|i| std::array::from_fn(|p| f(&lanes[if p < lanes.len() { p } else { 0 }][i])))
                .collect()
        };
        let direct = std::array::from_fn(|p| {
            let steps = &lanes[if p < lanes.len() { p } else { 0 }];
            steps.iter().zip(weights).map(|(s, w)| w * s.b_cur[0]).sum()
        });
        Coefficients {
            phi00: pick(&|s| s.phi[0][0]),
            phi01: pick(&|s| s.phi[0][1]),
            phi10: pick(&|s| s.phi[1][0]),
            phi11: pick(&|s| s.phi[1][1]),
            bp0: pick(&|s| s.b_prev[0]),
            bp1: pick(&|s| s.b_prev[1]),
            bc0: pick(&|s| s.b_cur[0]),
            bc1: pick(&|s| s.b_cur[1]),
            weights: weights.to_vec(),
            direct,
        }
    }
}

/// The state of every lane: the modal coordinates, the last input u and
/// the last two n (as the scalar pass's `Stepper`).
struct State {
    y: Vec<Lanes>,
    v: Vec<Lanes>,
    u_prev: Lanes,
    n_prev: Lanes,
    n_prev2: Lanes,
}

/// One block of passes: the coefficients, the laws and the state.
struct Block<'a> {
    pass: &'a NonlinearPass,
    c: Coefficients,
    s: State,
    contact: ContactLaw,
    /// The lanes in use (passes of the block), <= [`LANES`].
    used: usize,
}

/// What a block's run keeps of its lanes beside the last lane's profile
/// and force: called at every wavefront step `t` with every lane's output
/// profile and force and the mask of the lanes at a grid point (lane p at
/// j = t - p).
trait Sink {
    fn put(&mut self, t: usize, out: &Lanes, force: &Lanes, on: &Mask);
}

/// Keeps nothing more ([`NonlinearPass::run_passes`]).
struct LastOnly;

impl Sink for LastOnly {
    #[inline(always)]
    fn put(&mut self, _: usize, _: &Lanes, _: &Lanes, _: &Mask) {}
}

/// Keeps every lane's profile from grid point `from` on, its largest force
/// and its count of points with P <= 0 (the reductions of the scalar
/// pass's summary, in its order: j = 0, 1, ...).
struct Tails {
    from: usize,
    tails: Vec<Vec<f64>>,
    max: Lanes,
    lost: [usize; LANES],
}

impl Tails {
    fn new(used: usize, from: usize, points: usize) -> Self {
        Tails {
            from,
            tails: vec![vec![0.0; points - from]; used],
            max: [f64::NEG_INFINITY; LANES],
            lost: [0; LANES],
        }
    }
}

impl Sink for Tails {
    #[inline(always)]
    fn put(&mut self, t: usize, out: &Lanes, force: &Lanes, on: &Mask) {
        for (p, tail) in self.tails.iter_mut().enumerate() {
            if !on[p] {
                continue;
            }
            self.max[p] = self.max[p].max(force[p]);
            self.lost[p] += usize::from(force[p] <= 0.0);
            let j = t - p;
            if j >= self.from {
                tail[j - self.from] = out[p];
            }
        }
    }
}

impl Block<'_> {
    /// One grid step of every lane (the scalar `Stepper::step`): lanes not
    /// `active` take z = 0 and n = 0 and their Newton iteration is skipped.
    /// Returns b; leaves n in `n_prev`.
    #[inline(always)]
    fn step(&mut self, z: &Lanes, active: &Mask) -> Result<Lanes> {
        // Each mode's lanes are copied into locals, computed, and stored
        // back: with no stores between the loads the lanes vectorise.
        let c = &self.c;
        let up = self.s.u_prev;
        let mut base = *z;
        for i in 0..c.weights.len() {
            let w = c.weights[i];
            let (y0, v0) = (self.s.y[i], self.s.v[i]);
            let (a00, a01, a10, a11) = (c.phi00[i], c.phi01[i], c.phi10[i], c.phi11[i]);
            let (p0, p1) = (c.bp0[i], c.bp1[i]);
            let mut y = [0.0; LANES];
            let mut v = [0.0; LANES];
            for p in 0..LANES {
                y[p] = a00[p] * y0[p] + a01[p] * v0[p] + p0[p] * up[p];
                v[p] = a10[p] * y0[p] + a11[p] * v0[p] + p1[p] * up[p];
                base[p] += w * y[p];
            }
            self.s.y[i] = y;
            self.s.v[i] = v;
        }
        let direct = c.direct;
        for p in 0..LANES {
            base[p] += direct[p] * z[p];
        }
        let n = match self.contact {
            ContactLaw::Linear => [0.0; LANES],
            ContactLaw::Hertz => self.solve(&base, active)?,
        };
        let c = &self.c;
        let mut u = [0.0; LANES];
        for p in 0..LANES {
            u[p] = z[p] + n[p];
        }
        let mut b = *z;
        for i in 0..c.weights.len() {
            let w = c.weights[i];
            let (mut y, mut v) = (self.s.y[i], self.s.v[i]);
            let (c0, c1) = (c.bc0[i], c.bc1[i]);
            for p in 0..LANES {
                y[p] += c0[p] * u[p];
                v[p] += c1[p] * u[p];
                b[p] += w * y[p];
            }
            self.s.y[i] = y;
            self.s.v[i] = v;
        }
        let s = &mut self.s;
        s.u_prev = u;
        s.n_prev2 = s.n_prev;
        s.n_prev = n;
        Ok(b)
    }

    /// The scalar pass's Newton iteration (`Stepper::solve`, its guess, its
    /// steps and its stopping test, with the branches as selects) in every
    /// active lane; a lane that has stopped keeps its root. n per lane (0
    /// in lanes not active).
    #[inline(always)]
    fn solve(&self, base: &Lanes, active: &Mask) -> Result<Lanes> {
        let law = &self.pass.law;
        let (d0, inv) = (law.approach, 1.0 / law.approach);
        let (n1, n2) = (self.s.n_prev, self.s.n_prev2);
        let sv = self.c.direct;
        let mut b = [0.0; LANES];
        let mut done = [false; LANES];
        for p in 0..LANES {
            b[p] = base[p] + sv[p] * (2.0 * n1[p] - n2[p]);
            done[p] = !active[p];
        }
        let mut res = [0.0; LANES];
        for _ in 0..MAX_NEWTON {
            for p in 0..LANES {
                let (bl, s) = (b[p], sv[p]);
                let r = bl * inv;
                let lost = r <= -1.0;
                let sq = (1.0 + r).sqrt();
                let dn = if lost { -1.0 } else { sq - 1.0 };
                let n = if lost {
                    -(2.0 / 3.0) * d0 - bl
                } else {
                    d0 * (1.0 / 3.0) * dn * dn * (2.0 * sq + 1.0)
                };
                let root = if lost { f64::INFINITY } else { sq };
                let sdn = s * dn;
                let step = (bl - base[p] - s * n) * (1.0 + sdn);
                let bn = bl - step;
                let tol = 4.0 * f64::EPSILON * (bn.abs() + d0);
                let half_d2 = 0.5 * step * step;
                let scale = tol * d0 * root;
                let quasi = step.abs() * sdn * sdn;
                let stop = (step.abs() <= tol)
                    | ((half_d2 <= scale) & (2.0 * s.abs() * half_d2 <= scale) & (quasi <= tol));
                let was = done[p];
                b[p] = if was { bl } else { bn };
                res[p] = if !was & stop { n - dn * step } else { res[p] };
                done[p] = was | stop;
            }
            if done.iter().all(|&d| d) {
                return Ok(res);
            }
        }
        let p = (0..LANES).find(|&p| !done[p]).unwrap_or(0);
        Err(Error::Accuracy {
            reason: format!(
                "the contact compression did not converge in {MAX_NEWTON} Newton steps at \
                 b = {} m (the grid is too coarse for the contact: refine dx)",
                b[p]
            ),
        })
    }

    /// x = 0 in lane p (the scalar `Stepper::start`): the modes at rest,
    /// b = z.
    fn start(&mut self, p: usize, z: f64) {
        let n = match self.contact {
            ContactLaw::Linear => 0.0,
            ContactLaw::Hertz => self.pass.law.remainder(z).0,
        };
        let s = &mut self.s;
        for i in 0..s.y.len() {
            s.y[i][p] = 0.0;
            s.v[i][p] = 0.0;
        }
        s.u_prev[p] = z + n;
        s.n_prev[p] = n;
        s.n_prev2[p] = n;
    }

    /// The contact force and the profile after the pass in every lane from
    /// z, b and n (the scalar pass's `run_on`), branches as selects.
    #[inline(always)]
    fn outputs(&self, z: &Lanes, b: &Lanes) -> (Lanes, Lanes) {
        let (law, wear) = (self.pass.law, self.pass.wear);
        let n = self.s.n_prev;
        let mut force = [0.0; LANES];
        let mut profile = [0.0; LANES];
        let gross = 1.0 / wear.reference;
        match self.contact {
            ContactLaw::Linear => {
                let kb = self.pass.model.wear_gain;
                for p in 0..LANES {
                    force[p] = law.load + law.stiffness * b[p];
                    profile[p] = z[p] + kb * b[p];
                }
            }
            ContactLaw::Hertz => {
                for p in 0..LANES {
                    let f = (law.load + law.stiffness * (b[p] + n[p])).max(0.0);
                    let f = if b[p] <= -law.approach { 0.0 } else { f };
                    // WearLaw::ratio, as selects.
                    let x = wear.load / f;
                    let q = wear.traction_ratio * x;
                    let slip = x * wear.reference_root / (1.0 + (1.0 - q).sqrt());
                    let ratio = if q >= 1.0 { gross } else { slip };
                    let ratio = if f <= 0.0 { 0.0 } else { ratio };
                    force[p] = f;
                    profile[p] = z[p] + -wear.steady_wear * (ratio - 1.0);
                }
            }
        }
        (force, profile)
    }

    /// Runs the block's passes over `input`: `output` gets the last lane's
    /// profile and `force` its contact force; `sink` sees every lane.
    #[inline(always)]
    fn run<S: Sink>(
        &mut self,
        input: &[f64],
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<()> {
        let (n, k) = (input.len(), self.used);
        let mut prev = [0.0; LANES];
        let in_use: Mask = std::array::from_fn(|p| p < k);
        for t in 0..n + k - 1 {
            let mut z = [0.0; LANES];
            if (k..n).contains(&t) {
                // Every lane in use is past its start and before its end.
                z[0] = input[t];
                for p in 1..LANES {
                    z[p] = if in_use[p] { prev[p - 1] } else { 0.0 };
                }
                let b = self.step(&z, &in_use)?;
                let (f, out) = self.outputs(&z, &b);
                sink.put(t, &out, &f, &in_use);
                prev = out;
                output[t + 1 - k] = out[k - 1];
                force[t + 1 - k] = f[k - 1];
                continue;
            }
            let on: Mask = std::array::from_fn(|p| p < k && t >= p && t - p < n);
            for p in 0..k {
                if on[p] {
                    z[p] = if p == 0 { input[t] } else { prev[p - 1] };
                }
            }
            let moving: Mask = std::array::from_fn(|p| on[p] && t > p);
            let zs: Lanes = std::array::from_fn(|p| if moving[p] { z[p] } else { 0.0 });
            let mut b = self.step(&zs, &moving)?;
            if t < k {
                self.start(t, z[t]);
                b[t] = z[t];
            }
            let (f, out) = self.outputs(&z, &b);
            sink.put(t, &out, &f, &on);
            for p in 0..k {
                if on[p] {
                    prev[p] = out[p];
                }
            }
            if on[k - 1] {
                output[t + 1 - k] = out[k - 1];
                force[t + 1 - k] = f[k - 1];
            }
        }
        Ok(())
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
fn run_avx512<S: Sink>(
    block: &mut Block<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    block.run(input, output, force, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<S: Sink>(
    block: &mut Block<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    block.run(input, output, force, sink)
}

/// Runs a block with the widest vectors this CPU has (the same bits on
/// every one: plain multiplies and adds, no fused ones).
fn run_block<S: Sink>(
    block: &mut Block<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU was just checked for avx512f (and so avx2).
            return unsafe { run_avx512(block, input, output, force, sink) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU was just checked for avx2.
            return unsafe { run_avx2(block, input, output, force, sink) };
        }
    }
    block.run(input, output, force, sink)
}

/// One pass of [`NonlinearPass::run_passes_observed`]: the tail of its
/// profile and its summary (those of [`NonlinearPass::run_pass`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedPass {
    /// The profile after the pass from the requested grid point on, m.
    pub tail: Vec<f64>,
    /// Share of the grid points with P = 0 (contact lost).
    pub contact_loss_fraction: f64,
    /// max P / P0.
    pub max_force_ratio: f64,
}

impl NonlinearPass {
    /// Passes at the speed ratios `speeds` one after another over `input`
    /// = z_0 (m, on the grid) with the contact law `law`, [`LANES`] at a
    /// time in a wavefront (module docs): the last pass's output, with the
    /// bits of [`NonlinearPass::run_pass`] applied pass after pass.
    ///
    /// # Example
    ///
    /// Twenty Table 1 passes over a 10 nm sine at 74.5 mm (as in
    /// [`NonlinearPass::run_pass`]'s example): the same profile as twenty
    /// single passes, bit for bit; over these 0.6 m the force of the last
    /// pass peaks at 1.0044 P0 (the resonant build-up is shorter than in
    /// that example's 1.2 m).
    ///
    /// ```
    /// use corrugation::nonlinear::{ContactLaw, NonlinearPass};
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// let z0: Vec<f64> = (0..3000)
    ///     .map(|j| 1e-8 * (std::f64::consts::TAU * j as f64 * 2e-4 / 0.0745).sin())
    ///     .collect();
    /// let speeds = vec![1.0; 20];
    /// let fast = pass.run_passes(&speeds, &z0, ContactLaw::Hertz)?;
    /// let mut z = z0.clone();
    /// for &a in &speeds {
    ///     z = pass.run_pass(a, &z, ContactLaw::Hertz)?.profile;
    /// }
    /// assert_eq!(fast.profile, z);
    /// assert!((fast.max_force_ratio - 1.0044).abs() < 1e-4, "{}", fast.max_force_ratio);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn run_passes(&self, speeds: &[f64], input: &[f64], law: ContactLaw) -> Result<PassOutput> {
        self.run_blocks(speeds, input, law, |_| LastOnly, |_| Ok(()))
    }

    /// [`NonlinearPass::run_passes`], and every pass observed: after each
    /// block of [`LANES`] passes `observe` gets the block's passes in order,
    /// each with its profile from grid point `tail_from` on and its summary,
    /// the bits of [`NonlinearPass::run_pass`] applied pass after pass
    /// (tested). Refuses `tail_from` past the last grid point.
    ///
    /// # Example
    ///
    /// Ten Table 1 passes over a 10 nm sine: the observed passes are the
    /// single passes, bit for bit.
    ///
    /// ```
    /// use corrugation::nonlinear::{ContactLaw, NonlinearPass};
    /// use corrugation::physical::PhysicalParameters;
    /// let pass = NonlinearPass::new(&PhysicalParameters::table1(), 2e-4)?;
    /// let z0: Vec<f64> = (0..3000)
    ///     .map(|j| 1e-8 * (std::f64::consts::TAU * j as f64 * 2e-4 / 0.0745).sin())
    ///     .collect();
    /// let mut seen = Vec::new();
    /// pass.run_passes_observed(&[1.0; 10], &z0, ContactLaw::Hertz, 2000, |block| {
    ///     seen.extend(block);
    ///     Ok(())
    /// })?;
    /// let mut z = z0.clone();
    /// for o in &seen {
    ///     let single = pass.run_pass(1.0, &z, ContactLaw::Hertz)?;
    ///     assert_eq!(o.tail, single.profile[2000..]);
    ///     assert_eq!(o.max_force_ratio, single.max_force_ratio);
    ///     z = single.profile;
    /// }
    /// assert_eq!(seen.len(), 10);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn run_passes_observed(
        &self,
        speeds: &[f64],
        input: &[f64],
        law: ContactLaw,
        tail_from: usize,
        mut observe: impl FnMut(Vec<ObservedPass>) -> Result<()>,
    ) -> Result<PassOutput> {
        if !input.is_empty() && tail_from >= input.len() {
            return Err(Error::invalid(
                "tail_from",
                tail_from,
                format!("past the last of the {} grid points", input.len()),
            ));
        }
        let (n, load) = (input.len() as f64, self.law.load);
        self.run_blocks(
            speeds,
            input,
            law,
            |used| Tails::new(used, tail_from, input.len()),
            |sink: Tails| {
                let passes = (sink.tails.into_iter().enumerate())
                    .map(|(p, tail)| ObservedPass {
                        tail,
                        contact_loss_fraction: sink.lost[p] as f64 / n,
                        max_force_ratio: sink.max[p] / load,
                    })
                    .collect();
                observe(passes)
            },
        )
    }

    /// The blocks of [`LANES`] passes one after another, each with a sink
    /// from `sink(lanes used)` handed to `done` after its block.
    fn run_blocks<S: Sink>(
        &self,
        speeds: &[f64],
        input: &[f64],
        law: ContactLaw,
        sink: impl Fn(usize) -> S,
        mut done: impl FnMut(S) -> Result<()>,
    ) -> Result<PassOutput> {
        if input.is_empty() {
            return Err(Error::invalid(
                "profile",
                "[]",
                "at least one grid point is needed",
            ));
        }
        if speeds.is_empty() {
            return Err(Error::invalid(
                "speeds",
                "[]",
                "at least one pass is needed",
            ));
        }
        let weights = self.modal.output_weights();
        let mut z = input.to_vec();
        let mut out = vec![0.0; input.len()];
        let mut force = vec![0.0; input.len()];
        for chunk in speeds.chunks(LANES) {
            let steps = chunk
                .iter()
                .map(|&a| Ok(self.modal.coefficients(a)?.modes))
                .collect::<Result<Vec<_>>>()?;
            let m = weights.len();
            let mut block = Block {
                pass: self,
                c: Coefficients::new(&steps, &weights),
                s: State {
                    y: vec![[0.0; LANES]; m],
                    v: vec![[0.0; LANES]; m],
                    u_prev: [0.0; LANES],
                    n_prev: [0.0; LANES],
                    n_prev2: [0.0; LANES],
                },
                contact: law,
                used: chunk.len(),
            };
            let mut lanes = sink(chunk.len());
            run_block(&mut block, &z, &mut out, &mut force, &mut lanes)?;
            done(lanes)?;
            std::mem::swap(&mut z, &mut out);
        }
        Ok(self.summarise(z, force, law))
    }
}
