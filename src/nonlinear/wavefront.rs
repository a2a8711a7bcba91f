//! Several nonlinear passes at once: a wavefront over passes
//! ([`NonlinearPass::run_passes`]).
//!
//! A pass at grid point j needs the previous pass's output only at points
//! <= j (the wear does not feed back within a pass, and the hold's step to
//! x_j needs the input at x_j). So [`LANES`] passes run side by side, lane p
//! two grid points behind lane p - 1 (skew 2, `SKEW`): at wavefront step t
//! lane p is at j = t - 2p, and its input z_j is what lane p - 1 wrote at
//! step t - 2.
//! Every lane does the scalar pass's operations in the scalar pass's order
//! (the modal step, the Newton iteration of b = base + S n(b) with its
//! stopping test, the force and the wear of the instantaneous load), the
//! lanes side by side in SIMD registers ([`super::simd`]: a pack of the
//! [`LANES`] lanes as four AVX2 registers, two AVX-512F registers or an
//! array, chosen at run time, [`NonlinearPass::with_simd`]): a lane whose
//! Newton iteration has stopped keeps its root (a select on the lane mask)
//! while the others go on, and a lane where contact is lost takes the lost
//! branch's values by select. Only IEEE operations correctly rounded in
//! every lane (add, sub, mul, div, sqrt) and no fused multiply-add: the
//! wavefront gives the bits of [`NonlinearPass::run_pass`] pass after pass
//! on every instruction set (tested), and the step-doubling error estimate
//! of a pass ([`NonlinearPass::run_pass_with_error`]) holds for it
//! unchanged.
//!
//! The recursion in x of one pass is a chain of dependent operations (the
//! modal step, then Newton's square roots); side by side, sixteen
//! independent chains fill the pipeline that one leaves idle, each
//! operation issued for all the registers of a pack at once. (Measured on
//! a 2-core Zen 3: 1.4x faster than a variant stepping one register after
//! another, each with its own Newton loop, at skew 2; and 1.3-2x faster
//! than the Newton step's chain register after register under one Newton
//! loop: docs/architecture.md.) The skew of 2 puts
//! the input of step t + 1 there before step t ends, so that between two
//! Newton iterations the modes pass once: the hold's current-point terms
//! of step t and its previous-point terms of step t + 1 in one loop over
//! the modes, each mode's coordinates loaded and stored once a step
//! (`Block::correct_advance`; 8 % faster than the two loops, measured on
//! the same Zen 3 in CPU time and by llvm-mca: docs/architecture.md).

#[cfg(target_arch = "x86_64")]
use super::simd::{Avx2, Avx512};
use super::simd::{Bools, LANES, Lanes, Pack, Scalar};
use super::{ContactLaw, MAX_NEWTON, NonlinearPass, PassOutput};
use crate::error::{Error, Result};
use crate::multipass::Simd;
use crate::pass::time_domain::ModeStep;

/// Grid points between a lane and the lane before it: lane p is at
/// j = t - SKEW p at wavefront step t.
pub(super) const SKEW: usize = 2;
// The interior's next input is there one step early (`Block::interior`).
const _: () = assert!(SKEW >= 2);

/// The hold's coefficients of one mode, one lane per pass (speed ratio).
#[derive(Clone, Copy)]
struct Mode<P> {
    phi00: P,
    phi01: P,
    phi10: P,
    phi11: P,
    bp0: P,
    bp1: P,
    bc0: P,
    bc1: P,
    /// The output weight 1 - p_i (the same in every lane).
    weight: P,
}

/// The hold's coefficients of every mode, one lane per pass.
struct Coefficients<P> {
    modes: Vec<Mode<P>>,
    /// S = sum_i (1 - p_i) b_cur_i[0] per lane (the scalar pass's sum).
    direct: P,
    /// 2 |S| (the stopping test's factor).
    two_abs_direct: P,
}

impl<P: Pack> Coefficients<P> {
    /// Lane p from `lanes[p]`; lanes past `lanes.len()` repeat lane 0 (they
    /// are never active).
    #[inline(always)]
    fn new(lanes: &[Vec<ModeStep>], weights: &[f64]) -> Self {
        let lane = |p: usize| &lanes[if p < lanes.len() { p } else { 0 }];
        let pick = |i: usize, f: &dyn Fn(&ModeStep) -> f64| -> P {
            P::load(&std::array::from_fn(|p| f(&lane(p)[i])))
        };
        let direct: Lanes = std::array::from_fn(|p| {
            lane(p)
                .iter()
                .zip(weights)
                .map(|(s, w)| w * s.b_cur[0])
                .sum()
        });
        let modes = (weights.iter().enumerate())
            .map(|(i, &w)| Mode {
                phi00: pick(i, &|s| s.phi[0][0]),
                phi01: pick(i, &|s| s.phi[0][1]),
                phi10: pick(i, &|s| s.phi[1][0]),
                phi11: pick(i, &|s| s.phi[1][1]),
                bp0: pick(i, &|s| s.b_prev[0]),
                bp1: pick(i, &|s| s.b_prev[1]),
                bc0: pick(i, &|s| s.b_cur[0]),
                bc1: pick(i, &|s| s.b_cur[1]),
                weight: P::splat(w),
            })
            .collect();
        Coefficients {
            modes,
            direct: P::load(&direct),
            two_abs_direct: P::load(&direct.map(|s| 2.0 * s.abs())),
        }
    }
}

/// The state of every lane: the modal coordinates, the last input u and
/// the last two n (as the scalar pass's `Stepper`).
struct State<P> {
    /// (y, v) of every mode.
    yv: Vec<(P, P)>,
    u_prev: P,
    n_prev: P,
    n_prev2: P,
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

/// The Newton iteration in every lane: the iterate b, the lanes that have
/// stopped and their roots n.
#[derive(Clone, Copy)]
struct Iterate<P: Pack> {
    b: P,
    done: P::Mask,
    res: P,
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
}

/// What a block's run keeps of its lanes beside the last lane's profile
/// and force: called at every wavefront step `t` with every lane's output
/// profile and force and the mask of the lanes at a grid point (lane p at
/// j = t - `SKEW` p).
trait Sink {
    fn put<P: Pack>(&mut self, t: usize, out: P, force: P, on: &Bools);
}

/// Keeps nothing more ([`NonlinearPass::run_passes`]).
struct LastOnly;

impl Sink for LastOnly {
    #[inline(always)]
    fn put<P: Pack>(&mut self, _: usize, _: P, _: P, _: &Bools) {}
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
    fn put<P: Pack>(&mut self, t: usize, out: P, force: P, on: &Bools) {
        let (out, force) = (out.to_array(), force.to_array());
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
        Block {
            pass,
            c: Coefficients::new(steps, weights),
            s: State {
                yv: vec![(zero, zero); m],
                u_prev: zero,
                n_prev: zero,
                n_prev2: zero,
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
        }
    }

    /// One grid step of every lane (the scalar `Stepper::step`): lanes not
    /// `active` take z = 0 and n = 0 and their Newton iteration is skipped.
    /// Returns b; leaves n in `n_prev`.
    #[inline(always)]
    fn step(&mut self, z: P, active: P::Mask) -> Result<P> {
        let base = self.advance(z);
        let n = self.remainder(base, active)?;
        Ok(self.correct(z, n))
    }

    /// The first half of a grid step to input z: the modes advanced with
    /// the last input u (the hold's previous-point terms); returns the base
    /// of b = base + S n(b).
    #[inline(always)]
    fn advance(&mut self, z: P) -> P {
        let up = self.s.u_prev;
        let mut base = z;
        for (c, (y, v)) in self.c.modes.iter().zip(self.s.yv.iter_mut()) {
            let (y0, v0) = (*y, *v);
            *y = (c.phi00.mul(y0).add(c.phi01.mul(v0))).add(c.bp0.mul(up));
            *v = (c.phi10.mul(y0).add(c.phi11.mul(v0))).add(c.bp1.mul(up));
            base = base.add(c.weight.mul(*y));
        }
        base.add(self.c.direct.mul(z))
    }

    /// n(b) at the root of b = base + S n(b): 0 for the linear law.
    #[inline(always)]
    fn remainder(&self, base: P, active: P::Mask) -> Result<P> {
        match self.contact {
            ContactLaw::Linear => Ok(P::splat(0.0)),
            ContactLaw::Hertz => self.solve(base, active),
        }
    }

    /// The second half of the grid step: the modes take the current input
    /// u = z + n (the hold's current-point terms); returns b and leaves n
    /// in `n_prev`.
    #[inline(always)]
    fn correct(&mut self, z: P, n: P) -> P {
        let u = z.add(n);
        let mut b = z;
        for (c, (y, v)) in self.c.modes.iter().zip(self.s.yv.iter_mut()) {
            *y = y.add(c.bc0.mul(u));
            *v = v.add(c.bc1.mul(u));
            b = b.add(c.weight.mul(*y));
        }
        let s = &mut self.s;
        s.u_prev = u;
        s.n_prev2 = s.n_prev;
        s.n_prev = n;
        b
    }

    /// `correct` of a step to input z with n, then `advance` of the next
    /// step to input `next` in the same pass over the modes (each mode's
    /// coordinates loaded and stored once): returns b of the step and the
    /// base of the next. The operations of `correct` and `advance`, in
    /// their order.
    #[inline(always)]
    fn correct_advance(&mut self, z: P, n: P, next: P) -> (P, P) {
        let u = z.add(n);
        let (mut b, mut base) = (z, next);
        for (c, (y, v)) in self.c.modes.iter().zip(self.s.yv.iter_mut()) {
            let yc = y.add(c.bc0.mul(u));
            let vc = v.add(c.bc1.mul(u));
            b = b.add(c.weight.mul(yc));
            *y = (c.phi00.mul(yc).add(c.phi01.mul(vc))).add(c.bp0.mul(u));
            *v = (c.phi10.mul(yc).add(c.phi11.mul(vc))).add(c.bp1.mul(u));
            base = base.add(c.weight.mul(*y));
        }
        let s = &mut self.s;
        s.u_prev = u;
        s.n_prev2 = s.n_prev;
        s.n_prev = n;
        (b, base.add(self.c.direct.mul(next)))
    }

    /// The scalar pass's Newton iteration (`Stepper::solve`, its guess, its
    /// steps and its stopping test, with the branches as selects) in every
    /// active lane; a lane that has stopped keeps its root. n per lane (0
    /// in lanes not active).
    #[inline(always)]
    fn solve(&self, base: P, active: P::Mask) -> Result<P> {
        let mut it = self.guess(base, active);
        let (lost, sq) = self.newton_root(it.b);
        let root = self.newton_finish(&mut it, base, lost, sq);
        if P::all(it.done) {
            // Every active lane stopped at its first step: `it.res` is
            // `root` there and 0 elsewhere, taken without the stopping
            // test's mask (off the latency chain of the recursion).
            return Ok(P::select(active, root, P::splat(0.0)));
        }
        self.finish_solve(it, base)
    }

    /// The iteration before its first step: b from n extrapolated linearly
    /// (the scalar guess), the lanes not `active` stopped.
    #[inline(always)]
    fn guess(&self, base: P, active: P::Mask) -> Iterate<P> {
        let guess = P::splat(2.0).mul(self.s.n_prev).sub(self.s.n_prev2);
        Iterate {
            b: base.add(self.c.direct.mul(guess)),
            done: P::not(active),
            res: P::splat(0.0),
        }
    }

    /// The first half of a Newton step at b: where contact is lost
    /// (b / delta0 <= -1) and s = sqrt(1 + b / delta0).
    #[inline(always)]
    fn newton_root(&self, b: P) -> (P::Mask, P) {
        let r = b.mul(self.k.inv_approach);
        (r.le(P::splat(-1.0)), P::splat(1.0).add(r).sqrt())
    }

    /// The second half of the Newton step from `newton_root`'s (lost, s):
    /// the step, the stopping test and the root of the lanes that stop.
    /// Returns the root n - n' d of the step in every lane (taken where a
    /// lane stops).
    #[inline(always)]
    fn newton_finish(&self, it: &mut Iterate<P>, base: P, lost: P::Mask, sq: P) -> P {
        let k = &self.k;
        let (d0, sv, b) = (k.approach, self.c.direct, it.b);
        let (one, two) = (P::splat(1.0), P::splat(2.0));
        let dn = P::select(lost, P::splat(-1.0), sq.sub(one));
        let attached = k.third_approach.mul(dn).mul(dn).mul(two.mul(sq).add(one));
        let n = P::select(lost, k.lost_remainder.sub(b), attached);
        let root = P::select(lost, P::splat(f64::INFINITY), sq);
        let sdn = sv.mul(dn);
        let step = (b.sub(base).sub(sv.mul(n))).mul(one.add(sdn));
        let bn = b.sub(step);
        let tol = P::splat(4.0 * f64::EPSILON).mul(bn.abs().add(d0));
        let half_d2 = P::splat(0.5).mul(step).mul(step);
        let scale = tol.mul(d0).mul(root);
        let quasi = step.abs().mul(sdn).mul(sdn);
        let near = P::and(
            P::and(
                half_d2.le(scale),
                self.c.two_abs_direct.mul(half_d2).le(scale),
            ),
            quasi.le(tol),
        );
        let stop = P::or(step.abs().le(tol), near);
        let value = n.sub(dn.mul(step));
        it.res = P::select(P::and(P::not(it.done), stop), value, it.res);
        it.b = P::select(it.done, b, bn);
        it.done = P::or(it.done, stop);
        value
    }

    /// The Newton steps after the first until every lane has stopped: n
    /// per lane, or the refusal after [`MAX_NEWTON`] steps in all.
    #[inline(always)]
    fn finish_solve(&self, mut it: Iterate<P>, base: P) -> Result<P> {
        for _ in 1..MAX_NEWTON {
            let (lost, sq) = self.newton_root(it.b);
            let _ = self.newton_finish(&mut it, base, lost, sq);
            if P::all(it.done) {
                return Ok(it.res);
            }
        }
        let p = (0..LANES).find(|&p| !P::bools(it.done)[p]).unwrap_or(0);
        Err(Error::Accuracy {
            reason: format!(
                "the contact compression did not converge in {MAX_NEWTON} Newton steps at \
                 b = {} m (the grid is too coarse for the contact: refine dx)",
                it.b.lane(p)
            ),
        })
    }

    /// x = 0 in lane p (the scalar `Stepper::start`): the modes at rest,
    /// b = z.
    #[inline(always)]
    fn start(&mut self, p: usize, z: f64) {
        let n = match self.contact {
            ContactLaw::Linear => 0.0,
            ContactLaw::Hertz => self.pass.law.remainder(z).0,
        };
        let set = |x: &mut P, value: f64| {
            let mut a = x.to_array();
            a[p] = value;
            *x = P::load(&a);
        };
        let s = &mut self.s;
        for (y, v) in s.yv.iter_mut() {
            set(y, 0.0);
            set(v, 0.0);
        }
        set(&mut s.u_prev, z + n);
        set(&mut s.n_prev, n);
        set(&mut s.n_prev2, n);
    }

    /// The contact force and the profile after the pass in every lane from
    /// z, b and n (the scalar pass's `run_on`), branches as selects.
    #[inline(always)]
    fn outputs(&self, z: P, b: P, n: P) -> (P, P) {
        let k = &self.k;
        match self.contact {
            ContactLaw::Linear => (k.load.add(k.stiffness.mul(b)), z.add(k.wear_gain.mul(b))),
            ContactLaw::Hertz => {
                let w = self.wear_start(b, n);
                let (q, rq) = self.wear_root(w.1);
                (w.0, self.wear_end(z, w, q, rq))
            }
        }
    }

    /// The Hertz force P = max(P0 + k_c (b + n), 0) (0 where b <= -delta0)
    /// and x = P0 / P (the first division of `WearLaw::ratio`).
    #[inline(always)]
    fn wear_start(&self, b: P, n: P) -> (P, P) {
        let (k, zero) = (&self.k, P::splat(0.0));
        let f = k.load.add(k.stiffness.mul(b.add(n))).max(zero);
        let f = P::select(b.le(k.minus_approach), zero, f);
        (f, k.wear_load.div(f))
    }

    /// q = q0 x and sqrt(1 - q) (`WearLaw::ratio`'s root).
    #[inline(always)]
    fn wear_root(&self, x: P) -> (P, P) {
        let q = self.k.traction_ratio.mul(x);
        (q, P::splat(1.0).sub(q).sqrt())
    }

    /// The profile after the pass, z - F (ratio - 1), from the force and x
    /// (`wear_start`), q and its root (`wear_root`): `WearLaw::ratio` and
    /// `WearLaw::variation` as selects.
    #[inline(always)]
    fn wear_end(&self, z: P, (f, x): (P, P), q: P, rq: P) -> P {
        let (k, zero, one) = (&self.k, P::splat(0.0), P::splat(1.0));
        let slip = x.mul(k.reference_root).div(one.add(rq));
        let ratio = P::select(q.ge(one), k.gross, slip);
        let ratio = P::select(f.le(zero), zero, ratio);
        z.add(k.minus_steady.mul(ratio.sub(one)))
    }

    /// Runs the block's passes over `input`: `output` gets the last lane's
    /// profile and `force` its contact force; `sink` sees every lane.
    /// Lane p is at j = t - `SKEW` p at wavefront step t; its input is
    /// what lane p - 1 wrote `SKEW` steps before (`hist[t % SKEW]`).
    #[inline(always)]
    fn run<S: Sink>(
        &mut self,
        input: &[f64],
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<()> {
        let (n, k) = (input.len(), self.used);
        let span = SKEW * (k - 1);
        let mut hist = [P::splat(0.0); SKEW];
        // The last lane starts (j = 0) at step `span`: an edge step.
        for t in 0..=span {
            self.edge_step(t, input, &mut hist[t % SKEW], output, force, sink)?;
        }
        if span + 1 < n {
            self.interior(span + 1..n, input, &mut hist, output, force, sink)?;
        }
        for t in n.max(span + 1)..n + span {
            self.edge_step(t, input, &mut hist[t % SKEW], output, force, sink)?;
        }
        Ok(())
    }

    /// The wavefront steps `steps` where every lane in use is past its
    /// start and before its end: the Newton iteration of step t, then the
    /// modes corrected for t and advanced for t + 1 in one pass
    /// (`correct_advance`, the input of t + 1 being the output of t - 1),
    /// then the outputs of t.
    #[inline(always)]
    fn interior<S: Sink>(
        &mut self,
        steps: std::ops::Range<usize>,
        input: &[f64],
        hist: &mut [P; SKEW],
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<()> {
        let k = self.used;
        let span = SKEW * (k - 1);
        let in_use: Bools = std::array::from_fn(|p| p < k);
        let use_mask = P::mask(&in_use);
        let zero = P::splat(0.0);
        let end = steps.end;
        let mut z = P::select(
            use_mask,
            hist[steps.start % SKEW].shift_in(input[steps.start]),
            zero,
        );
        let mut base = self.advance(z);
        for t in steps {
            let n = self.remainder(base, use_mask)?;
            let zt = z;
            let b = if t + 1 < end {
                // The input of step t + 1 is the output of step t + 1 - SKEW,
                // there already.
                z = P::select(use_mask, hist[(t + 1) % SKEW].shift_in(input[t + 1]), zero);
                let (b, next_base) = self.correct_advance(zt, n, z);
                base = next_base;
                b
            } else {
                self.correct(zt, n)
            };
            let (f, out) = self.outputs(zt, b, n);
            sink.put(t, out, f, &in_use);
            hist[t % SKEW] = out;
            (output[t - span], force[t - span]) = (out.lane(k - 1), f.lane(k - 1));
        }
        Ok(())
    }

    /// A wavefront step `t` where a lane starts or has ended (`run`);
    /// `prev` holds the lanes' outputs of step t - `SKEW`.
    #[inline(always)]
    fn edge_step<S: Sink>(
        &mut self,
        t: usize,
        input: &[f64],
        prev: &mut P,
        output: &mut [f64],
        force: &mut [f64],
        sink: &mut S,
    ) -> Result<()> {
        let (n, k) = (input.len(), self.used);
        let at = |p: usize| t.checked_sub(SKEW * p).filter(|&j| j < n);
        let on: Bools = std::array::from_fn(|p| p < k && at(p).is_some());
        let last = prev.to_array();
        let mut z = [0.0; LANES];
        for p in 0..k {
            if on[p] {
                z[p] = if p == 0 { input[t] } else { last[p - 1] };
            }
        }
        let moving: Bools = std::array::from_fn(|p| on[p] && at(p) != Some(0));
        let zs: Lanes = std::array::from_fn(|p| if moving[p] { z[p] } else { 0.0 });
        let mut b = self.step(P::load(&zs), P::mask(&moving))?.to_array();
        if t.is_multiple_of(SKEW) && t / SKEW < k {
            let p = t / SKEW;
            self.start(p, z[p]);
            b[p] = z[p];
        }
        let (f, out) = self.outputs(P::load(&z), P::load(&b), self.s.n_prev);
        sink.put(t, out, f, &on);
        let (out, f) = (out.to_array(), f.to_array());
        let mut kept = last;
        for p in 0..k {
            if on[p] {
                kept[p] = out[p];
            }
        }
        *prev = P::load(&kept);
        if let (true, Some(j)) = (on[k - 1], at(k - 1)) {
            output[j] = out[k - 1];
            force[j] = f[k - 1];
        }
        Ok(())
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
        if self.has_velocity_terms() {
            return self.run_one_by_one(speeds, input, law, |_| Ok(()));
        }
        self.run_blocks(speeds, input, law, |_| LastOnly, |_| Ok(()))
    }

    /// Whether the bracket has velocity terms w'_i v_i (a fitted model's
    /// sections with an s-term in the numerator), which the wavefront does
    /// not carry: then [`NonlinearPass::run_passes`] and
    /// [`NonlinearPass::run_passes_observed`] run the passes one after
    /// another through [`NonlinearPass::run_pass`].
    pub fn has_velocity_terms(&self) -> bool {
        self.modal.velocity_weights().iter().any(|&w| w != 0.0)
    }

    /// The passes one after another through [`NonlinearPass::run_pass`],
    /// each handed to `each`; the last one returned.
    fn run_one_by_one(
        &self,
        speeds: &[f64],
        input: &[f64],
        law: ContactLaw,
        mut each: impl FnMut(&PassOutput) -> Result<()>,
    ) -> Result<PassOutput> {
        let (&last, rest) = speeds
            .split_last()
            .ok_or_else(|| Error::invalid("speeds", "[]", "at least one pass is needed"))?;
        let mut z = input.to_vec();
        for &a in rest {
            let o = self.run_pass(a, &z, law)?;
            each(&o)?;
            z = o.profile;
        }
        let o = self.run_pass(last, &z, law)?;
        each(&o)?;
        Ok(o)
    }

    /// [`NonlinearPass::run_passes_observed`] one pass after another, in
    /// blocks of [`LANES`] passes as the wavefront hands them over.
    fn observed_one_by_one(
        &self,
        speeds: &[f64],
        input: &[f64],
        law: ContactLaw,
        tail_from: usize,
        mut observe: impl FnMut(Vec<ObservedPass>) -> Result<()>,
    ) -> Result<PassOutput> {
        let mut block = Vec::with_capacity(LANES);
        let out = self.run_one_by_one(speeds, input, law, |o| {
            block.push(ObservedPass {
                tail: o.profile[tail_from..].to_vec(),
                contact_loss_fraction: o.contact_loss_fraction,
                max_force_ratio: o.max_force_ratio,
            });
            if block.len() == LANES {
                observe(std::mem::take(&mut block))?;
            }
            Ok(())
        })?;
        if !block.is_empty() {
            observe(block)?;
        }
        Ok(out)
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
        if self.has_velocity_terms() {
            return self.observed_one_by_one(speeds, input, law, tail_from, observe);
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
