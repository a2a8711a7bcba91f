//! The modes of a causal ring in the moving pass (eq (MW17)-(MW18),
//! `docs/model.md`, "Damping in the time domain"): each Bloch wave's
//! complex first-order modes eta_m' = lambda_m eta_m + u_m(t), the modal
//! force u_m = sum_a i_m(x_a) F_a taken linear over each step (the
//! first-order hold of the real modes, exact for it):
//!
//! ```text
//! eta_m(t + h) = E_m eta_m(t) + g0_m u_m(t) + g1_m u_m(t + h),  E_m = e^{z},
//! g1_m = h (e^z - 1 - z) / z^2,  g0_m = h (e^z - 1) / z - g1_m,  z = lambda_m h   (MW18)
//! ```
//!
//! and the rail under wheel a, u_r = sum_m Re(o_m(x_a) eta_m) + R(x_a) F_a,
//! with o_m(x) = w_j psi(x)^T V_q,m (w_j = 2 for a paired wave, whose
//! conjugate wave N - j carries the conjugate state) and i_m(x) =
//! W^H_m,v conj(psi(x)), psi(x) the wave's kept Bloch modes at x with
//! their bay's phase. Per wheel, o_m and i_m are four coefficients on the
//! element's shape functions, formed when the wheel enters an element.

use num_complex::Complex64;

use super::{ModeSet, MovingPass, Placement, simd};
use crate::track::moving::{Ring, WaveModes};
use crate::{Error, Result};

type C = Complex64;

/// A causal ring's complex modes, whatever the speed.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ComplexSet {
    /// Per complex mode: lambda_m (rad/s).
    values: Vec<C>,
    /// Per complex mode: w_j V_q,m (its wave's c values) and W^H_m,v (c).
    output: Vec<Vec<C>>,
    input: Vec<Vec<C>>,
    /// Per wave: its Bloch index j, its kept modes' first index in the
    /// ring's modes and their count.
    waves: Vec<(usize, usize, usize)>,
    /// Per wave: its complex modes ([`WaveModes`], for the energy), their
    /// first index here and the wave's weight w_j.
    modes: Vec<(WaveModes, usize, f64)>,
}

impl ComplexSet {
    /// The complex modes of `ring` ([`Ring::wave_modes`]).
    pub(super) fn new(ring: &Ring) -> Result<ComplexSet> {
        let waves: Vec<WaveModes> = ring.wave_modes()?;
        let mut set = ComplexSet {
            values: Vec::new(),
            output: Vec::new(),
            input: Vec::new(),
            waves: Vec::new(),
            modes: Vec::new(),
        };
        for w in waves {
            let weight = if ring.modes()[w.first].paired {
                2.0
            } else {
                1.0
            };
            for (m, lambda) in w.values.iter().enumerate() {
                set.values.push(*lambda);
                set.output
                    .push((0..w.count).map(|i| weight * w.output[i][m]).collect());
                set.input.push(w.input[m].clone());
            }
            set.waves.push((w.wave, w.first, w.count));
            let first = set.values.len() - w.values.len();
            set.modes.push((w, first, weight));
        }
        Ok(set)
    }

    /// The number of complex modes.
    pub(super) fn len(&self) -> usize {
        self.values.len()
    }
}

/// The hold's coefficients of eq (MW18) at z = lambda h, for the step h:
/// (E, g0, g1). Below |z| = 1/2 by their Taylor series (e^z - 1) / z =
/// sum z^k / (k + 1)! and (e^z - 1 - z) / z^2 = sum z^k / (k + 2)!, to
/// 24 terms (a relative remainder below 1e-17), so that no difference of
/// nearly equal numbers is taken.
fn hold(lambda: C, h: f64) -> (C, C, C) {
    let z = lambda * h;
    let e = z.exp();
    let (first, second) = if z.norm() < 0.5 {
        let (mut a, mut b) = (C::new(0.0, 0.0), C::new(0.0, 0.0));
        let mut term = C::new(1.0, 0.0);
        for k in 0..24 {
            // term = z^k / (k + 1)!
            term /= (k + 1) as f64;
            a += term;
            b += term / (k + 2) as f64;
            term *= z;
        }
        (a, b)
    } else {
        ((e - 1.0) / z, (e - 1.0 - z) / (z * z))
    };
    let g1 = h * second;
    (e, h * first - g1, g1)
}

/// One wheel's coefficients on its element: per complex mode m and DOF d,
/// o_m,d and i_m,d (real and imaginary parts apart, in the blocks of four
/// modes of [`simd::slot`]).
struct Local {
    bay: usize,
    element: usize,
    moved: bool,
    n: [f64; 4],
    phases: Vec<C>,
    coef: Vec<f64>,
    /// i_m(x) at the wheel's place (this step's end).
    iv_re: Vec<f64>,
    iv_im: Vec<f64>,
}

impl Local {
    /// In one pass over the modes: i_m(x) of the wheel's place into `iv`,
    /// and sum_m Re(o_m(x) s_m) returned ([`simd::complex_sweep`]: four
    /// interleaved partial sums, then the remainder; the order fixed).
    #[inline(always)]
    fn sweep(&mut self, avx2: bool, s_re: &[f64], s_im: &[f64]) -> f64 {
        let iv = (&mut self.iv_re[..], &mut self.iv_im[..]);
        simd::complex_sweep(avx2, &self.coef, self.n, (s_re, s_im), iv)
    }

    /// o_m,d (`field` 0) or i_m,d (`field` 1) of mode m.
    fn at(&self, field: usize, d: usize, m: usize) -> C {
        let base = 8 * field + d;
        C::new(
            self.coef[simd::slot(base, m)],
            self.coef[simd::slot(base + 4, m)],
        )
    }

    fn new(modes: usize, waves: usize) -> Local {
        Local {
            bay: usize::MAX,
            element: usize::MAX,
            moved: true,
            n: [0.0; 4],
            phases: vec![C::new(1.0, 0.0); waves],
            coef: vec![0.0; simd::BLOCK * modes.div_ceil(4)],
            iv_re: vec![0.0; modes],
            iv_im: vec![0.0; modes],
        }
    }
}

/// A causal ring's complex modes in a pass at one speed: the hold's
/// coefficients, the state eta and the modal force u at the last step's
/// end, each wheel's coefficients.
pub(super) struct ComplexModes<'a> {
    set: &'a ComplexSet,
    ring: &'a Ring,
    e_re: Vec<f64>,
    e_im: Vec<f64>,
    g0_re: Vec<f64>,
    g0_im: Vec<f64>,
    g1: Vec<C>,
    g1_re: Vec<f64>,
    g1_im: Vec<f64>,
    eta_re: Vec<f64>,
    eta_im: Vec<f64>,
    free_re: Vec<f64>,
    free_im: Vec<f64>,
    u_re: Vec<f64>,
    u_im: Vec<f64>,
    local: Vec<Local>,
    pairs: Vec<[[f64; 4]; 4]>,
    /// The wheels' sweeps in AVX2 registers ([`MovingPass::vector_sweeps`]).
    avx2: bool,
}

/// The modes of a chunk of [`ComplexModes::fused`] (a multiple of four):
/// the chunk's state and coefficients stay in the first-level cache
/// between its sweeps.
const FUSED_CHUNK: usize = 32;

impl<'a> ComplexModes<'a> {
    /// At rest in the static equilibrium of the wheels' loads (eta_m =
    /// -u_m / lambda_m, u_m = sum_a i_m(x_a) P0_a), the front wheel above a
    /// sleeper at x = 0: the modes, each wheel's residual flexibility and
    /// static deflection d0. Refused where a hold coefficient is not finite.
    pub(super) fn at_rest(
        pass: &'a MovingPass,
        set: &'a ComplexSet,
        speed: f64,
    ) -> Result<(ComplexModes<'a>, Vec<f64>, Vec<f64>)> {
        crate::error::require_positive("speed", speed)?;
        let h = pass.dx / speed;
        let n = set.len();
        let coefficients: Vec<(C, C, C)> = set.values.iter().map(|l| hold(*l, h)).collect();
        let finite = |c: C| c.re.is_finite() && c.im.is_finite();
        if !coefficients
            .iter()
            .all(|(e, a, b)| finite(*e) && finite(*a) && finite(*b))
        {
            return Err(Error::invalid(
                "speed",
                speed,
                "the hold coefficients of the causal ring's modes are not finite at this step",
            ));
        }
        let part = |f: fn(&(C, C, C)) -> f64| coefficients.iter().map(f).collect::<Vec<f64>>();
        let nw = pass.wheels.len();
        let mut m = ComplexModes {
            set,
            ring: &pass.ring,
            e_re: part(|c| c.0.re),
            e_im: part(|c| c.0.im),
            g0_re: part(|c| c.1.re),
            g0_im: part(|c| c.1.im),
            g1: coefficients.iter().map(|c| c.2).collect(),
            g1_re: part(|c| c.2.re),
            g1_im: part(|c| c.2.im),
            eta_re: vec![0.0; n],
            eta_im: vec![0.0; n],
            free_re: vec![0.0; n],
            free_im: vec![0.0; n],
            u_re: vec![0.0; n],
            u_im: vec![0.0; n],
            local: (0..nw).map(|_| Local::new(n, set.waves.len())).collect(),
            pairs: vec![[[0.0; 4]; 4]; nw * nw],
            avx2: pass.vector_sweeps(),
        };
        let mut residual = vec![0.0; nw];
        for (a, w) in pass.wheels.iter().enumerate() {
            let at = pass.placement(-(w.shift as f64) * pass.dx);
            m.place(pass, a, &at);
            residual[a] = at.residual;
        }
        let loads: Vec<f64> = pass.wheels.iter().map(|w| w.wheel.load).collect();
        m.start(&loads);
        for k in 0..n {
            let eta = -C::new(m.u_re[k], m.u_im[k]) / set.values[k];
            (m.eta_re[k], m.eta_im[k]) = (eta.re, eta.im);
        }
        let d0 = (0..nw)
            .map(|a| m.local[a].sweep(m.avx2, &m.eta_re, &m.eta_im) + residual[a] * loads[a])
            .collect();
        Ok((m, residual, d0))
    }

    /// Wheel a's coefficients o_m,d and i_m,d on element `element` of bay
    /// `bay` (eq (MW18)'s o and i).
    fn coefficients(&mut self, a: usize, bay: usize, element: usize) {
        let (set, ring) = (self.set, self.ring);
        let l = &mut self.local[a];
        if bay != l.bay {
            for (g, &(j, _, _)) in set.waves.iter().enumerate() {
                l.phases[g] = C::from_polar(1.0, ring.wave_phase(j) * bay as f64);
            }
        }
        (l.bay, l.element, l.moved) = (bay, element, true);
        let mut psi: Vec<[C; 4]> = Vec::new();
        for (g, &(_, first, count)) in set.waves.iter().enumerate() {
            // The wave's kept Bloch modes on the element, with the bay's
            // phase: once per wave, for all of its complex modes.
            psi.clear();
            psi.extend((0..count).map(|c| {
                ring.element_shape(first + c, element)
                    .map(|v| v * l.phases[g])
            }));
            let (w, m0, _) = &set.modes[g];
            for k in *m0..m0 + w.values.len() {
                for d in 0..4 {
                    let (mut o, mut i) = (C::new(0.0, 0.0), C::new(0.0, 0.0));
                    for (c, p) in psi.iter().enumerate() {
                        o += p[d] * set.output[k][c];
                        i += set.input[k][c] * p[d].conj();
                    }
                    l.coef[simd::slot(d, k)] = o.re;
                    l.coef[simd::slot(4 + d, k)] = o.im;
                    l.coef[simd::slot(8 + d, k)] = i.re;
                    l.coef[simd::slot(12 + d, k)] = i.im;
                }
            }
        }
    }
}

impl ModeSet for ComplexModes<'_> {
    fn place(&mut self, _: &MovingPass, a: usize, at: &Placement) {
        let (bay, e) = (at.bay, at.element);
        if (bay, e) != (self.local[a].bay, self.local[a].element) {
            self.coefficients(a, bay, e);
        }
        self.local[a].n = at.n;
    }

    #[inline(always)]
    fn free(&mut self, u_free: &mut [f64]) {
        let n = self.eta_re.len();
        let (er, ei) = (&self.e_re[..n], &self.e_im[..n]);
        let (gr, gi) = (&self.g0_re[..n], &self.g0_im[..n]);
        let (yr, yi) = (&self.eta_re[..n], &self.eta_im[..n]);
        let (ur, ui) = (&self.u_re[..n], &self.u_im[..n]);
        let (fr, fi) = (&mut self.free_re[..n], &mut self.free_im[..n]);
        for k in 0..n {
            fr[k] = er[k] * yr[k] - ei[k] * yi[k] + (gr[k] * ur[k] - gi[k] * ui[k]);
            fi[k] = er[k] * yi[k] + ei[k] * yr[k] + (gr[k] * ui[k] + gi[k] * ur[k]);
        }
        for (l, u) in self.local.iter_mut().zip(u_free.iter_mut()) {
            *u = l.sweep(self.avx2, &self.free_re[..n], &self.free_im[..n]);
        }
    }

    /// P_ab[d][e] = sum_m Re(o_a,m,d g1_m i_b,m,e) for the pairs with a
    /// wheel that moved: S_ab = N_a^T P_ab N_b.
    fn prepare(&mut self) {
        let nw = self.local.len();
        if self.local.iter().all(|l| !l.moved) {
            return;
        }
        for a in 0..nw {
            for b in 0..nw {
                if !(self.local[a].moved || self.local[b].moved) {
                    continue;
                }
                let (la, lb) = (&self.local[a], &self.local[b]);
                let mut p = [[0.0; 4]; 4];
                for (d, row) in p.iter_mut().enumerate() {
                    for (e, v) in row.iter_mut().enumerate() {
                        let mut s = 0.0;
                        for k in 0..self.g1.len() {
                            s += (la.at(0, d, k) * self.g1[k] * lb.at(1, e, k)).re;
                        }
                        *v = s;
                    }
                }
                self.pairs[a * nw + b] = p;
            }
        }
        for l in &mut self.local {
            l.moved = false;
        }
    }

    fn compliance(&self, a: usize, b: usize) -> f64 {
        let nw = self.local.len();
        super::pair_compliance(&self.local[a].n, &self.local[b].n, &self.pairs[a * nw + b])
    }

    #[inline(always)]
    fn end(&mut self, forces: &[f64]) {
        self.modal_force(forces);
        let n = self.eta_re.len();
        let (gr, gi) = (&self.g1_re[..n], &self.g1_im[..n]);
        let (ur, ui) = (&self.u_re[..n], &self.u_im[..n]);
        let (fr, fi) = (&self.free_re[..n], &self.free_im[..n]);
        let (yr, yi) = (&mut self.eta_re[..n], &mut self.eta_im[..n]);
        for k in 0..n {
            yr[k] = fr[k] + (gr[k] * ur[k] - gi[k] * ui[k]);
            yi[k] = fi[k] + (gr[k] * ui[k] + gi[k] * ur[k]);
        }
    }

    /// In one sweep over the modes where the CPU has AVX2 and there are at
    /// most [`simd::FUSED_WHEELS`] wheels ([`ComplexModes::fused`]). It
    /// leaves eta and u unformed (`free` carries the state), which only
    /// [`ModeSet::energy`] and [`ModeSet::rates`] read: the energy's steps
    /// are `TrainState::step`'s, one `end` then one `free`.
    #[inline(always)]
    fn end_and_free(&mut self, forces: &[f64], u_free: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 && forces.len() <= simd::FUSED_WHEELS {
            // SAFETY: `avx2` is set only where the CPU has AVX2
            // (`MovingPass::vector_sweeps`).
            unsafe { self.fused(forces, u_free) };
            return;
        }
        self.end(forces);
        self.free(u_free);
    }

    fn start(&mut self, forces: &[f64]) {
        for l in self.local.iter_mut() {
            let nd = l.n;
            for k in 0..l.iv_re.len() {
                l.iv_re[k] = (0..4).map(|d| l.at(1, d, k).re * nd[d]).sum();
                l.iv_im[k] = (0..4).map(|d| l.at(1, d, k).im * nd[d]).sum();
            }
        }
        self.modal_force(forces);
    }

    /// sum over the waves of w_j times each wave's stored energy
    /// ([`WaveModes::energy`]; wave N - j, the conjugate state, stores as
    /// much as wave j).
    fn energy(&self, _pass: &MovingPass) -> f64 {
        (self.set.modes.iter())
            .map(|(w, first, weight)| weight * w.energy(&w.state(&self.eta(*first, w))).0)
            .sum()
    }

    /// The forces' power, sum over the waves of w_j Re(f_j^H v_j) with
    /// f_j = sum_a conj(psi(x_a)) F_a, and the waves' dissipation.
    fn rates(&self, _pass: &MovingPass, forces: &[f64]) -> [f64; 2] {
        let mut r = [0.0; 2];
        for (g, (w, first, weight)) in self.set.modes.iter().enumerate() {
            let y = w.state(&self.eta(*first, w));
            let mut power = C::new(0.0, 0.0);
            for (l, &f) in self.local.iter().zip(forces) {
                for i in 0..w.count {
                    let s = self.ring.element_shape(w.first + i, l.element);
                    let psi: C = (0..4).map(|d| s[d] * l.n[d]).sum::<C>() * l.phases[g];
                    power += psi * f * y[w.count + i];
                }
            }
            r[0] += weight * power.re;
            r[1] += weight * w.energy(&y).1;
        }
        r
    }
}

impl ComplexModes<'_> {
    /// The complex coordinates of wave `w`'s modes, from `first`.
    fn eta(&self, first: usize, w: &WaveModes) -> Vec<C> {
        (first..first + w.values.len())
            .map(|k| C::new(self.eta_re[k], self.eta_im[k]))
            .collect()
    }

    /// [`ModeSet::end`] then [`ModeSet::free`] in chunks of
    /// [`FUSED_CHUNK`] modes (at most [`simd::FUSED_WHEELS`] wheels): per
    /// mode u = sum_a i_a F_a (as `modal_force`), eta = free + g1 u (as
    /// `end`) and the next free = e eta + g0 u (as `free`), then each
    /// wheel's sweep over the chunk ([`simd::complex_blocks`]), its
    /// partial sums carried from chunk to chunk in the modes' order: the
    /// operations and their order of the three, so their bits. Safety: the
    /// CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fused(&mut self, forces: &[f64], u_free: &mut [f64]) {
        use std::arch::x86_64::{__m256d, _mm256_setzero_pd};
        let (n, nw) = (self.free_re.len(), forces.len());
        let whole = n - n % 4;
        assert!(nw <= simd::FUSED_WHEELS && u_free.len() == nw && self.local.len() == nw);
        let mut acc: [__m256d; simd::FUSED_WHEELS] = [_mm256_setzero_pd(); simd::FUSED_WHEELS];
        for k0 in (0..whole).step_by(FUSED_CHUNK) {
            let k1 = (k0 + FUSED_CHUNK).min(whole);
            for k in (k0..k1).step_by(4) {
                // SAFETY: k + 4 <= whole <= n, every vector's length.
                unsafe { self.fused_block(k, forces) };
            }
            let s = (&self.free_re[..n], &self.free_im[..n]);
            for (l, acc) in self.local.iter_mut().zip(&mut acc) {
                let iv = (l.iv_re.as_mut_ptr(), l.iv_im.as_mut_ptr());
                // SAFETY: the wheel's blocks hold every mode's (`Local`), its
                // iv and the free response n values; they are distinct.
                unsafe { simd::complex_blocks(&l.coef, l.n, s, iv, k0..k1, acc) };
            }
        }
        for k in whole..n {
            self.fused_mode(k, forces);
        }
        let s = (&self.free_re[..n], &self.free_im[..n]);
        for ((l, acc), u) in self.local.iter_mut().zip(&acc).zip(u_free.iter_mut()) {
            let iv = (&mut l.iv_re[..n], &mut l.iv_im[..n]);
            let tail = simd::complex_tail(&l.coef, l.n, s, iv, whole);
            *u = simd::finish(simd::lanes(*acc), tail);
        }
    }

    /// Modes k..k + 4 of [`ComplexModes::fused`]: u, eta and the next free
    /// response, in registers. Safety: the CPU has AVX2; k + 4 <= n.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn fused_block(&mut self, k: usize, forces: &[f64]) {
        use std::arch::x86_64::*;
        // SAFETY: the caller's.
        unsafe {
            let ld = |v: &[f64]| _mm256_loadu_pd(v.as_ptr().add(k));
            let (mul, add, sub) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd);
            let f0 = _mm256_set1_pd(forces[0]);
            let (mut ur, mut ui) = (
                mul(ld(&self.local[0].iv_re), f0),
                mul(ld(&self.local[0].iv_im), f0),
            );
            for (l, &f) in self.local[1..].iter().zip(&forces[1..]) {
                let f = _mm256_set1_pd(f);
                ur = add(ur, mul(ld(&l.iv_re), f));
                ui = add(ui, mul(ld(&l.iv_im), f));
            }
            let (g1r, g1i) = (ld(&self.g1_re), ld(&self.g1_im));
            let yr = add(ld(&self.free_re), sub(mul(g1r, ur), mul(g1i, ui)));
            let yi = add(ld(&self.free_im), add(mul(g1r, ui), mul(g1i, ur)));
            let (er, ei, gr, gi) = (
                ld(&self.e_re),
                ld(&self.e_im),
                ld(&self.g0_re),
                ld(&self.g0_im),
            );
            let fr = add(sub(mul(er, yr), mul(ei, yi)), sub(mul(gr, ur), mul(gi, ui)));
            let fi = add(add(mul(er, yi), mul(ei, yr)), add(mul(gr, ui), mul(gi, ur)));
            _mm256_storeu_pd(self.free_re.as_mut_ptr().add(k), fr);
            _mm256_storeu_pd(self.free_im.as_mut_ptr().add(k), fi);
        }
    }

    /// Mode k of [`ComplexModes::fused`] (the remainder's), one at a time.
    fn fused_mode(&mut self, k: usize, forces: &[f64]) {
        let (mut ur, mut ui) = (
            self.local[0].iv_re[k] * forces[0],
            self.local[0].iv_im[k] * forces[0],
        );
        for (l, &f) in self.local[1..].iter().zip(&forces[1..]) {
            ur += l.iv_re[k] * f;
            ui += l.iv_im[k] * f;
        }
        let (g1r, g1i) = (self.g1_re[k], self.g1_im[k]);
        let yr = self.free_re[k] + (g1r * ur - g1i * ui);
        let yi = self.free_im[k] + (g1r * ui + g1i * ur);
        let (er, ei, gr, gi) = (self.e_re[k], self.e_im[k], self.g0_re[k], self.g0_im[k]);
        self.free_re[k] = er * yr - ei * yi + (gr * ur - gi * ui);
        self.free_im[k] = er * yi + ei * yr + (gr * ui + gi * ur);
    }

    /// u_m = sum_a i_m(x_a) F_a at the wheels' places.
    #[inline(always)]
    fn modal_force(&mut self, forces: &[f64]) {
        let n = self.u_re.len();
        let (ur, ui) = (&mut self.u_re[..n], &mut self.u_im[..n]);
        let (first, rest) = self.local.split_first().expect("a pass has a wheel");
        let (f0, vr, vi) = (forces[0], &first.iv_re[..n], &first.iv_im[..n]);
        for k in 0..n {
            ur[k] = vr[k] * f0;
            ui[k] = vi[k] * f0;
        }
        for (l, &f) in rest.iter().zip(&forces[1..]) {
            let (vr, vi) = (&l.iv_re[..n], &l.iv_im[..n]);
            for k in 0..n {
                ur[k] += vr[k] * f;
                ui[k] += vi[k] * f;
            }
        }
    }
}
