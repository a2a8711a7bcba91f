//! Several nonlinear passes at once: a wavefront over passes
//! ([`NonlinearPass::run_passes`]).
//!
//! A pass at grid point j needs the previous pass's output only at points
//! <= j (the wear does not feed back within a pass, and the hold's step to
//! x_j needs the input at x_j). So [`LANES`] passes run side by side, lane p
//! [`SKEW`] grid points behind lane p - 1: at wavefront step t lane p is at
//! j = t - SKEW p, and its input z_j is what lane p - 1 wrote at step
//! t - SKEW. Every lane does the scalar pass's operations in the scalar
//! pass's order (the modal step, the Newton iteration of b = base + S n(b)
//! with its stopping test, the force and the wear of the instantaneous
//! load), the lanes side by side in SIMD registers ([`super::simd`]:
//! AVX-512F, AVX2 or scalar, chosen at run time, [`NonlinearPass::with_simd`]):
//! a lane whose Newton iteration has stopped keeps its root (a select on
//! the lane mask) while the others go on, and a lane where contact is lost
//! takes the lost branch's values by select. Only IEEE operations that
//! are correctly rounded in every lane (add, sub, mul, div, sqrt) and no
//! fused multiply-add: the wavefront gives the bits of
//! [`NonlinearPass::run_pass`] pass after pass on every instruction set
//! (tested), and the step-doubling error estimate of a pass
//! ([`NonlinearPass::run_pass_with_error`]) holds for it unchanged.
//!
//! The recursion in x of one pass is a chain of dependent operations (the
//! modal step, then Newton's square roots); side by side, sixteen
//! independent chains fill the pipeline that one leaves idle. A step runs
//! pack after pack (a register of lanes each, [`super::simd::Pack`]): the
//! packs are independent within a step, so the processor overlaps their
//! chains, each pack's values fit the registers, and each pack's Newton
//! loop ends when its own lanes have stopped.

#[cfg(target_arch = "x86_64")]
use super::simd::{Avx2, Avx512};
use super::simd::{Pack, Scalar};
use super::{ContactLaw, MAX_NEWTON, NonlinearPass, PassOutput};
use crate::error::{Error, Result};
use crate::multipass::Simd;
use crate::pass::time_domain::ModeStep;

/// Passes side by side in one wavefront (lanes).
pub const LANES: usize = 16;
pub(super) type Lanes = [f64; LANES];
/// A mask of the lanes of a block.
type Bools = [bool; LANES];

/// Grid points between consecutive lanes: lane p's input at step t is
/// lane p - 1's output of step t - SKEW, so the wear of a step (a division,
/// a square root, a division) is off the chain of dependent operations
/// into the next step's Newton iteration.
const SKEW: usize = 2;

/// The hold's coefficients of every mode, one lane per pass (speed ratio),
/// pack g of mode i at [g m + i].
struct Coefficients<P> {
    phi00: Vec<P>,
    phi01: Vec<P>,
    phi10: Vec<P>,
    phi11: Vec<P>,
    bp0: Vec<P>,
    bp1: Vec<P>,
    bc0: Vec<P>,
    bc1: Vec<P>,
    /// The output weights 1 - p_i (the same in every lane), by mode.
    weights: Vec<P>,
    /// S = sum_i (1 - p_i) b_cur_i[0] per lane (the scalar pass's sum), by pack.
    direct: Vec<P>,
    /// 2 |S| (the stopping test's factor), by pack.
    two_abs_direct: Vec<P>,
}

impl<P: Pack> Coefficients<P> {
    /// Lane p from `lanes[p]`; lanes past `lanes.len()` repeat lane 0 (they
    /// are never active).
    #[inline(always)]
    fn new(lanes: &[Vec<ModeStep>], weights: &[f64]) -> Self {
        let m = weights.len();
        let lane = |p: usize| &lanes[if p < lanes.len() { p } else { 0 }];
        let packs = LANES / P::WIDTH;
        let pick = |f: &dyn Fn(&ModeStep) -> f64| -> Vec<P> {
            let mut out = Vec::with_capacity(packs * m);
            for g in 0..packs {
                for i in 0..m {
                    let a: Lanes = std::array::from_fn(|l| f(&lane(g * P::WIDTH + l)[i]));
                    out.push(P::load(&a));
                }
            }
            out
        };
        let direct: Lanes = std::array::from_fn(|p| {
            lane(p)
                .iter()
                .zip(weights)
                .map(|(s, w)| w * s.b_cur[0])
                .sum()
        });
        let two_abs = direct.map(|s| 2.0 * s.abs());
        let by_pack = |a: &Lanes| -> Vec<P> { a.chunks_exact(P::WIDTH).map(P::load).collect() };
        Coefficients {
            phi00: pick(&|s| s.phi[0][0]),
            phi01: pick(&|s| s.phi[0][1]),
            phi10: pick(&|s| s.phi[1][0]),
            phi11: pick(&|s| s.phi[1][1]),
            bp0: pick(&|s| s.b_prev[0]),
            bp1: pick(&|s| s.b_prev[1]),
            bc0: pick(&|s| s.b_cur[0]),
            bc1: pick(&|s| s.b_cur[1]),
            weights: weights.iter().map(|&w| P::splat(w)).collect(),
            direct: by_pack(&direct),
            two_abs_direct: by_pack(&two_abs),
        }
    }
}

/// The state of every lane: the modal coordinates (pack g of mode i at
/// [g m + i]), the last input u and the last two n by pack (as the scalar
/// pass's `Stepper`).
struct State<P> {
    y: Vec<P>,
    v: Vec<P>,
    u_prev: Vec<P>,
    n_prev: Vec<P>,
    n_prev2: Vec<P>,
}

/// The constants of the laws, splatted.
struct Laws<P> {
    approach: P,
    inv_approach: P,
    /// -(2/3) delta0, the remainder where contact is lost (less b).
    lost_remainder: P,
    /// delta0 / 3.
    third_approach: P,
    load: P,
    stiffness: P,
    minus_approach: P,
    wear_load: P,
    traction_ratio: P,
    reference_root: P,
    gross: P,
    minus_steady: P,
    wear_gain: P,
}

/// One block of passes: the coefficients, the laws and the state.
struct Block<'a, P> {
    pass: &'a NonlinearPass,
    c: Coefficients<P>,
    s: State<P>,
    k: Laws<P>,
    contact: ContactLaw,
    /// The lanes in use (passes of the block), <= [`LANES`].
    used: usize,
    /// The packs holding a lane in use.
    packs: usize,
}

/// What a block's run keeps of its lanes beside the last lane's profile
/// and force: called at every wavefront step `t` with every lane's output
/// profile and force and the mask of the lanes at a grid point (lane p at
/// j = t - [`SKEW`] p).
trait Sink {
    fn put(&mut self, t: usize, out: &Lanes, force: &Lanes, on: &Bools);
    /// Whether `put` is to be called.
    const WANTED: bool;
}

/// Keeps nothing more ([`NonlinearPass::run_passes`]).
struct LastOnly;

impl Sink for LastOnly {
    #[inline(always)]
    fn put(&mut self, _: usize, _: &Lanes, _: &Lanes, _: &Bools) {}
    const WANTED: bool = false;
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
    fn put(&mut self, t: usize, out: &Lanes, force: &Lanes, on: &Bools) {
        for (p, tail) in self.tails.iter_mut().enumerate() {
            if !on[p] {
                continue;
            }
            self.max[p] = self.max[p].max(force[p]);
            self.lost[p] += usize::from(force[p] <= 0.0);
            let j = t - SKEW * p;
            if j >= self.from {
                tail[j - self.from] = out[p];
            }
        }
    }
    const WANTED: bool = true;
}

/// The lanes `b` of pack g as its mask bits.
#[inline(always)]
fn bits_of(b: &Bools, g: usize, width: usize) -> u32 {
    (0..width).fold(0, |m, l| m | u32::from(b[g * width + l]) << l)
}

impl<'a, P: Pack> Block<'a, P> {
    /// The block of the passes of hold coefficients `steps` (one per pass,
    /// at most [`LANES`]) with the output weights `weights`, at rest.
    #[inline(always)]
    fn new(
        pass: &'a NonlinearPass,
        steps: &[Vec<ModeStep>],
        weights: &[f64],
        contact: ContactLaw,
    ) -> Self {
        let m = weights.len();
        let (law, wear) = (pass.law, pass.wear);
        let zero = P::splat(0.0);
        let packs = LANES / P::WIDTH;
        Block {
            pass,
            c: Coefficients::new(steps, weights),
            s: State {
                y: vec![zero; m * packs],
                v: vec![zero; m * packs],
                u_prev: vec![zero; packs],
                n_prev: vec![zero; packs],
                n_prev2: vec![zero; packs],
            },
            k: Laws {
                approach: P::splat(law.approach),
                inv_approach: P::splat(1.0 / law.approach),
                lost_remainder: P::splat(-(2.0 / 3.0) * law.approach),
                third_approach: P::splat(law.approach * (1.0 / 3.0)),
                load: P::splat(law.load),
                stiffness: P::splat(law.stiffness),
                minus_approach: P::splat(-law.approach),
                wear_load: P::splat(wear.load),
                traction_ratio: P::splat(wear.traction_ratio),
                reference_root: P::splat(wear.reference_root),
                gross: P::splat(1.0 / wear.reference),
                minus_steady: P::splat(-wear.steady_wear),
                wear_gain: P::splat(pass.model.wear_gain),
            },
            contact,
            used: steps.len(),
            packs: steps.len().div_ceil(P::WIDTH),
        }
    }

    /// One grid step of the lanes of pack g (the scalar `Stepper::step`):
    /// lanes not `active` take z = 0 and n = 0 and their Newton iteration
    /// is skipped. Returns b; leaves n in `n_prev`.
    #[inline(always)]
    fn step(&mut self, g: usize, z: P, active: P::Mask) -> Result<P> {
        let base = self.base(g, z);
        let n = match self.contact {
            ContactLaw::Linear => P::splat(0.0),
            ContactLaw::Hertz => self.solve(g, base, active)?,
        };
        Ok(self.finish(g, z, n))
    }

    /// The first half of a step of pack g to input z: the modes advanced
    /// by the hold's terms in the last input, and the bracket without the
    /// unknown n (`base`).
    #[inline(always)]
    fn base(&mut self, g: usize, z: P) -> P {
        let c = &self.c;
        let m = c.weights.len();
        let up = self.s.u_prev[g];
        let mut base = z;
        for i in 0..m {
            let at = g * m + i;
            let (y0, v0) = (self.s.y[at], self.s.v[at]);
            let y = (c.phi00[at].mul(y0).add(c.phi01[at].mul(v0))).add(c.bp0[at].mul(up));
            let v = (c.phi10[at].mul(y0).add(c.phi11[at].mul(v0))).add(c.bp1[at].mul(up));
            base = base.add(c.weights[i].mul(y));
            self.s.y[at] = y;
            self.s.v[at] = v;
        }
        base.add(c.direct[g].mul(z))
    }

    /// The second half: the input u = z + n of the step taken in, b.
    #[inline(always)]
    fn finish(&mut self, g: usize, z: P, n: P) -> P {
        let c = &self.c;
        let m = c.weights.len();
        let u = z.add(n);
        let mut b = z;
        for i in 0..m {
            let at = g * m + i;
            let y = self.s.y[at].add(c.bc0[at].mul(u));
            let v = self.s.v[at].add(c.bc1[at].mul(u));
            b = b.add(c.weights[i].mul(y));
            self.s.y[at] = y;
            self.s.v[at] = v;
        }
        let s = &mut self.s;
        s.u_prev[g] = u;
        s.n_prev2[g] = s.n_prev[g];
        s.n_prev[g] = n;
        b
    }

    /// The Newton iteration's guess for pack g: base + S (2 n_1 - n_2).
    #[inline(always)]
    fn guess(&self, g: usize, base: P) -> P {
        let two = P::splat(2.0);
        let guess = two.mul(self.s.n_prev[g]).sub(self.s.n_prev2[g]);
        base.add(self.c.direct[g].mul(guess))
    }

    /// One Newton step of the scalar pass (`Stepper::solve`: its step and
    /// its stopping test, the branches as selects) in the lanes of pack g
    /// not `done`; a lane that stops puts its n into `res`.
    #[inline(always)]
    fn newton(&self, g: usize, base: P, b: &mut P, done: &mut P::Mask, res: &mut P) {
        let k = &self.k;
        let (d0, sv) = (k.approach, self.c.direct[g]);
        let (one, two) = (P::splat(1.0), P::splat(2.0));
        let bl = *b;
        let r = bl.mul(k.inv_approach);
        let lost = r.le(P::splat(-1.0));
        let sq = one.add(r).sqrt();
        let dn = P::select(lost, P::splat(-1.0), sq.sub(one));
        let attached = k.third_approach.mul(dn).mul(dn).mul(two.mul(sq).add(one));
        let n = P::select(lost, k.lost_remainder.sub(bl), attached);
        let root = P::select(lost, P::splat(f64::INFINITY), sq);
        let sdn = sv.mul(dn);
        let step = (bl.sub(base).sub(sv.mul(n))).mul(one.add(sdn));
        let bn = bl.sub(step);
        let tol = P::splat(4.0 * f64::EPSILON).mul(bn.abs().add(d0));
        let half_d2 = P::splat(0.5).mul(step).mul(step);
        let scale = tol.mul(d0).mul(root);
        let quasi = step.abs().mul(sdn).mul(sdn);
        let curved = self.c.two_abs_direct[g].mul(half_d2);
        let near = P::and(P::and(half_d2.le(scale), curved.le(scale)), quasi.le(tol));
        let stop = P::or(step.abs().le(tol), near);
        *res = P::select(P::and(P::not(*done), stop), n.sub(dn.mul(step)), *res);
        *b = P::select(*done, bl, bn);
        *done = P::or(*done, stop);
    }

    /// The scalar pass's Newton iteration in every active lane of pack g; a
    /// lane that has stopped keeps its root. n per lane (0 in lanes not
    /// active).
    #[inline(always)]
    fn solve(&self, g: usize, base: P, active: P::Mask) -> Result<P> {
        let mut b = self.guess(g, base);
        let mut done = P::not(active);
        let mut res = P::splat(0.0);
        for _ in 0..MAX_NEWTON {
            self.newton(g, base, &mut b, &mut done, &mut res);
            if P::all(done) {
                return Ok(res);
            }
        }
        Err(not_converged::<P>(b, done))
    }

    /// [`Block::solve`] for the first `self.packs` packs at once: each
    /// iteration steps every pack not yet done, their chains side by side
    /// (the bits of one pack after the other: the lanes are independent).
    #[inline(always)]
    fn solve_packs(&self, bases: &[P; LANES], active: &[P::Mask]) -> Result<[P; LANES]> {
        let packs = self.packs;
        let mut b = [P::splat(0.0); LANES];
        let mut done = [P::not(active[0]); LANES];
        let mut res = [P::splat(0.0); LANES];
        for g in 0..packs {
            b[g] = self.guess(g, bases[g]);
            done[g] = P::not(active[g]);
        }
        for _ in 0..MAX_NEWTON {
            let mut all = true;
            for g in 0..packs {
                if !P::all(done[g]) {
                    self.newton(g, bases[g], &mut b[g], &mut done[g], &mut res[g]);
                    all &= P::all(done[g]);
                }
            }
            if all {
                return Ok(res);
            }
        }
        let g = (0..packs).find(|&g| !P::all(done[g])).unwrap_or(0);
        Err(not_converged::<P>(b[g], done[g]))
    }

    /// x = 0 in lane p (the scalar `Stepper::start`): the modes at rest,
    /// b = z.
    #[inline(always)]
    fn start(&mut self, p: usize, z: f64) {
        let n = match self.contact {
            ContactLaw::Linear => 0.0,
            ContactLaw::Hertz => self.pass.law.remainder(z).0,
        };
        let (g, l) = (p / P::WIDTH, p % P::WIDTH);
        let set = |x: &mut P, value: f64| {
            let mut a = [0.0; 8];
            x.store(&mut a);
            a[l] = value;
            *x = P::load(&a);
        };
        let m = self.c.weights.len();
        let s = &mut self.s;
        for i in 0..m {
            set(&mut s.y[g * m + i], 0.0);
            set(&mut s.v[g * m + i], 0.0);
        }
        set(&mut s.u_prev[g], z + n);
        set(&mut s.n_prev[g], n);
        set(&mut s.n_prev2[g], n);
    }

    /// The contact force and the profile after the pass in the lanes of
    /// pack g from z, b and n (the scalar pass's `run_on`), branches as
    /// selects.
    #[inline(always)]
    fn outputs(&self, g: usize, z: P, b: P) -> (P, P) {
        let f = self.force(g, b);
        (f, self.profile(z, b, f))
    }

    /// The contact force in the lanes of pack g from b and n.
    #[inline(always)]
    fn force(&self, g: usize, b: P) -> P {
        let k = &self.k;
        match self.contact {
            ContactLaw::Linear => k.load.add(k.stiffness.mul(b)),
            ContactLaw::Hertz => {
                let zero = P::splat(0.0);
                let f = k
                    .load
                    .add(k.stiffness.mul(b.add(self.s.n_prev[g])))
                    .max(zero);
                P::select(b.le(k.minus_approach), zero, f)
            }
        }
    }

    /// The profile after the pass from z, b and the force f: z + K_b b, or
    /// z + the wear's variation at f (`WearLaw::ratio` as selects).
    #[inline(always)]
    fn profile(&self, z: P, b: P, f: P) -> P {
        let k = &self.k;
        match self.contact {
            ContactLaw::Linear => z.add(k.wear_gain.mul(b)),
            ContactLaw::Hertz => {
                let zero = P::splat(0.0);
                let one = P::splat(1.0);
                let x = k.wear_load.div(f);
                let q = k.traction_ratio.mul(x);
                let slip = x.mul(k.reference_root).div(one.add(one.sub(q).sqrt()));
                let ratio = P::select(q.ge(one), k.gross, slip);
                let ratio = P::select(f.le(zero), zero, ratio);
                z.add(k.minus_steady.mul(ratio.sub(one)))
            }
        }
    }

    /// Runs the block's passes over `input`: `output` gets the last lane's
    /// profile and `force` its contact force; `sink` sees every lane. Lane p
    /// is at grid point j = t - [`SKEW`] p at step t; its input there is
    /// what lane p - 1 gave [`SKEW`] steps before. Pack after pack: the
    /// packs of a step are independent (their chains overlap).
    #[inline(always)]
    fn run<S: Sink>(
        &mut self,
        input: &[f64],
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<()> {
        let (n, k, w) = (input.len(), self.used, P::WIDTH);
        let lag = SKEW * (k - 1);
        // The outputs of the last SKEW steps, step t at [t % SKEW].
        let mut history = [[0.0; LANES]; SKEW];
        let in_use: Bools = std::array::from_fn(|p| p < k);
        let use_masks: Vec<P::Mask> = (0..self.packs)
            .map(|g| P::mask(bits_of(&in_use, g, w)))
            .collect();
        let zero = P::splat(0.0);
        let (last_pack, last_lane) = ((k - 1) / w, (k - 1) % w);
        let mut forces = [0.0; LANES];
        for t in 0..n + lag {
            let back = history[t % SKEW];
            if t > lag && t < n {
                // Every lane in use is past its start and before its end.
                let mut out = [0.0; LANES];
                let (mut zs, mut bs, mut fs) = ([zero; LANES], [zero; LANES], [zero; LANES]);
                for g in 0..self.packs {
                    let first = if g == 0 { input[t] } else { back[g * w - 1] };
                    let shifted = P::load(&back[g * w..]).shift_in(first);
                    zs[g] = P::select(use_masks[g], shifted, zero);
                    bs[g] = self.base(g, zs[g]);
                }
                // The packs' Newton iterations side by side.
                let ns = match self.contact {
                    ContactLaw::Linear => [zero; LANES],
                    ContactLaw::Hertz => self.solve_packs(&bs, &use_masks)?,
                };
                for g in 0..self.packs {
                    bs[g] = self.finish(g, zs[g], ns[g]);
                    fs[g] = self.force(g, bs[g]);
                }
                // The wear of every pack after all the steps: its divisions
                // and roots side by side.
                for g in 0..self.packs {
                    self.profile(zs[g], bs[g], fs[g]).store(&mut out[g * w..]);
                    if S::WANTED || g == last_pack {
                        fs[g].store(&mut forces[g * w..]);
                    }
                }
                sink.put(t, &out, &forces, &in_use);
                output[t - lag] = out[last_pack * w + last_lane];
                force[t - lag] = forces[last_pack * w + last_lane];
                history[t % SKEW] = out;
                continue;
            }
            history[t % SKEW] = self.edge_step(t, input, &back, output, force, sink)?;
        }
        Ok(())
    }

    /// A wavefront step `t` where a lane starts or has ended (`run`), from
    /// the outputs `back` of step t - [`SKEW`]; returns the outputs of `t`.
    #[inline(always)]
    fn edge_step<S: Sink>(
        &mut self,
        t: usize,
        input: &[f64],
        back: &Lanes,
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<Lanes> {
        let (n, k, w) = (input.len(), self.used, P::WIDTH);
        let on: Bools = std::array::from_fn(|p| p < k && t >= SKEW * p && t - SKEW * p < n);
        let mut z = [0.0; LANES];
        for p in 0..k {
            if on[p] {
                z[p] = if p == 0 { input[t] } else { back[p - 1] };
            }
        }
        let moving: Bools = std::array::from_fn(|p| on[p] && t > SKEW * p);
        let zs: Lanes = std::array::from_fn(|p| if moving[p] { z[p] } else { 0.0 });
        let mut b = [0.0; LANES];
        for g in 0..self.packs {
            let active = P::mask(bits_of(&moving, g, w));
            let bg = self.step(g, P::load(&zs[g * w..]), active)?;
            bg.store(&mut b[g * w..]);
        }
        if t.is_multiple_of(SKEW) && t / SKEW < k {
            let p = t / SKEW;
            self.start(p, z[p]);
            b[p] = z[p];
        }
        let (mut out, mut f) = ([0.0; LANES], [0.0; LANES]);
        for g in 0..self.packs {
            let (fg, og) = self.outputs(g, P::load(&z[g * w..]), P::load(&b[g * w..]));
            fg.store(&mut f[g * w..]);
            og.store(&mut out[g * w..]);
        }
        sink.put(t, &out, &f, &on);
        if on[k - 1] {
            let lag = SKEW * (k - 1);
            output[t - lag] = out[k - 1];
            force[t - lag] = f[k - 1];
        }
        Ok(out)
    }
}

/// The refusal of a Newton iteration that has not converged, at the b of
/// its first lane not done.
#[inline(always)]
fn not_converged<P: Pack>(b: P, done: P::Mask) -> Error {
    let l = (0..P::WIDTH)
        .find(|&l| P::bits(done) >> l & 1 == 0)
        .unwrap_or(0);
    Error::Accuracy {
        reason: format!(
            "the contact compression did not converge in {MAX_NEWTON} Newton steps at \
             b = {} m (the grid is too coarse for the contact: refine dx)",
            b.lane(l)
        ),
    }
}

/// A block's arguments: the pass, the hold coefficients of its passes, the
/// output weights and the contact law.
struct BlockSpec<'a> {
    pass: &'a NonlinearPass,
    steps: &'a [Vec<ModeStep>],
    weights: &'a [f64],
    contact: ContactLaw,
}

/// Builds the block on packs `P` and runs it (inlined into the copy of
/// each instruction set).
#[inline(always)]
fn run_on_packs<P: Pack, S: Sink>(
    spec: &BlockSpec<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    let mut block = Block::<P>::new(spec.pass, spec.steps, spec.weights, spec.contact);
    block.run(input, output, force, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
fn run_avx512<S: Sink>(
    spec: &BlockSpec<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    run_on_packs::<Avx512, S>(spec, input, output, force, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<S: Sink>(
    spec: &BlockSpec<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    run_on_packs::<Avx2, S>(spec, input, output, force, sink)
}

/// Runs a block on the pass's instruction set ([`NonlinearPass::with_simd`];
/// the same bits on every one: plain multiplies, adds, divisions and
/// square roots, no fused ones).
fn run_block<S: Sink>(
    spec: &BlockSpec<'_>,
    input: &[f64],
    output: &mut [f64],
    force: &mut [f64],
    sink: &mut S,
) -> Result<()> {
    match spec.pass.simd {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `simd` is Avx512 only after `Simd::resolve` checked the
        // CPU for avx512f (`NonlinearPass::new`, `with_simd`).
        Simd::Avx512 => unsafe { run_avx512(spec, input, output, force, sink) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, for avx2.
        Simd::Avx2 => unsafe { run_avx2(spec, input, output, force, sink) },
        _ => run_on_packs::<Scalar, S>(spec, input, output, force, sink),
    }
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
            let spec = BlockSpec {
                pass: self,
                steps: &steps,
                weights: &weights,
                contact: law,
            };
            let mut lanes = sink(chunk.len());
            run_block(&spec, &z, &mut out, &mut force, &mut lanes)?;
            done(lanes)?;
            std::mem::swap(&mut z, &mut out);
        }
        Ok(self.summarise(z, force, law))
    }
}
