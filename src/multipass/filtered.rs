//! The fast filtered pass: the contact filter in the time domain
//! ([`TimeDomainPass::with_contact_filter`]) with the dynamics vectorised.
//!
//! A filtered pass is
//!
//! ```text
//! u = c * z_{k-1}                  the profile the dynamics see (c the Hertz weights)
//! s_j = u_j + sum_i (w_i y_i,j + w'_i v_i,j)        the bracket of eq (4), modes by eq (1)
//! z_k = z_{k-1} + K_b (c * s)      the wear laid through the patch
//! ```
//!
//! The convolutions need the input ahead of x (c reaches M grid points
//! either way), so the wavefront over passes would need a skew of 2 M + 1
//! points between lanes and the direct sum of 2 (2 M + 1) multiply-adds per
//! point (214 for a = 6 mm at 0.2 mm, more than the 22-section dynamics of
//! a fitted track), where the reference convolves by FFT at a fraction of
//! that. So the passes run one after the other, as in the reference, with
//! the reference's own convolutions ([`crate::pass::convolution`], the
//! same plan, the same bits), and only the bracket, where the reference
//! spends its time, is recomputed, with the modes lagged:
//!
//! * mode i runs i grid points behind the input, W modes (a group) to a
//!   register (four in AVX2, eight in AVX-512: `x86/reg.rs`): at step t
//!   lane l of group g (mode i = W g + l) stands at point t - i and
//!   advances its state by eq (1), the fused multiply-adds of
//!   [`crate::pass::time_domain::ModeStep::advance`] in its order;
//! * the same register position carries the partial sum of that point: it
//!   adds w_i y_i, then w'_i v_i where w'_i != 0 (a blend elsewhere), to
//!   the sum lane l - 1 held at step t - 1, so one rotation of the register
//!   moves every point's sum to its next mode and point p's sum s_p leaves
//!   the last mode at step p + m - 1 with the reference's terms in the
//!   reference's order (no transpose of states, no scalar sums);
//! * the groups run in bands of three over blocks of 256 steps (a band's
//!   state stays in registers; the next band reads the band's last sums
//!   from a carry buffer), each band's sweep compiled apart for the ramp,
//!   the first band and the band's velocity terms (all its groups with
//!   them, none, or blended per group), so that the steps hold no branch
//!   but the loop's.
//!
//! Every operation is the reference's in the reference's order, so the
//! result has its bits, signs of zeros included (tested against
//! [`super::Kernel::Reference`] on both widths). The AVX-512 registers
//! run where the kernel's instruction set is AVX-512 (the kernel name
//! `filtered-avx512`, else `filtered-avx2`); without AVX2 and FMA the
//! reference runs.
//!
//! Nothing is allocated per pass: the convolutions lend their own buffers
//! ([`Convolver::apply_with`], [`Convolver::apply_filled`]), the first one
//! copied reversed into the bracket's input, the bracket written straight
//! into the second's input, the wear added to the profile in place; the
//! FFT plans, the weights' spectrum, the reversed input and the carries
//! are made once per run. Where the time goes (perf cpu-clock samples, 22
//! sections, 30,000 points, a = 6 mm, 400 passes, `benches/filtered.rs`):
//! the bracket 0.54 of a pass (0.91 of the unfiltered kernel's time for
//! the same mode-steps), the four real FFTs of 31,104 points 0.34 (0.57),
//! the pass over the bins between each FFT pair (realfft's post- and
//! pre-processing and the spectra's product, fused in
//! [`crate::pass::convolution`]) 0.08 (0.14), the copies and the sum into
//! the profile 0.04 (0.06): 1.68-1.69x the unfiltered kernel per
//! mode-step in CPU time, 2.02-2.10x before these two changes (medians
//! of seven and six runs, some on a busier machine: 1.72x and 2.03x).
//!
//! On a 2-core Zen 4 with AVX-512 (2026-12-25, `benches/filtered.rs`,
//! fastest of 5, best of 4 rounds, the two builds alternating) the
//! unfiltered kernel runs its AVX-512 wavefront at 4.1-4.9e9 mode-steps/s
//! (1.8e9 on AVX2 on the same machine), so the AVX2 bracket left the
//! filtered pass at 0.88-0.90e9, 5.2x the unfiltered kernel. The bracket
//! in AVX-512 registers (eight modes to one, the rotation one `valignq`)
//! runs it at 1.42-1.44e9 (1.6x), 2.9-3.3x the unfiltered kernel: the
//! bracket is now 0.42 of a pass, the FFTs (realfft's AVX2 passes, which
//! the reference's bits keep) and the fused pass over the bins about
//! 0.5, so 2x is out of reach here without another convolution.

use crate::pass::convolution::Convolver;
use crate::pass::time_domain::{PassCoefficients, TimeDomainPass};

/// Whether this CPU runs the fast filtered pass (AVX2 and FMA).
pub(super) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether the bracket runs in AVX-512 registers (eight modes to one)
/// when asked to: the CPU has AVX-512F besides AVX2 and FMA.
pub(super) fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        available() && std::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The filtered passes `coefs` one after the other on `profile` (m; the
/// result left in `profile`, `scratch` a buffer of its length): the bits of
/// [`TimeDomainPass::run_passes`], the bracket vectorised where the CPU has
/// AVX2 and FMA (module docs; in AVX-512 registers with `wide` where it
/// has AVX-512F too), else that reference itself.
pub(super) fn run_filtered(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
    wide: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if available() && !profile.is_empty() {
        if wide && wide_available() {
            // SAFETY: the CPU has avx512f, avx2 and fma (checked just above).
            unsafe { x86::run_avx512(pass, coefs, profile, scratch) };
        } else {
            // SAFETY: the CPU has avx2 and fma (checked just above).
            unsafe { x86::run_avx2(pass, coefs, profile, scratch) };
        }
        return;
    }
    let _ = wide;
    pass.run_passes(coefs, profile, scratch);
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Convolver, PassCoefficients, TimeDomainPass};
    use std::arch::x86_64::*;

    mod reg;
    use reg::{Reg, Wide};

    /// The coefficients of W modes (one group), lane l for mode W g + l
    /// (zero past the last mode): phi00, phi01, bp0, bc0, phi10, phi11,
    /// bp1, bc1.
    type Group<R> = [R; 8];

    /// [`super::run_filtered`] on AVX2 and FMA (four modes to a register).
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn run_avx2(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        profile: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        run::<__m256d>(pass, coefs, profile, scratch)
    }

    /// [`super::run_filtered`] on AVX-512F (eight modes to a register; the
    /// same fused multiply-adds lane by lane, so the same bits).
    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn run_avx512(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        profile: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        run::<Wide>(pass, coefs, profile, scratch)
    }

    /// Per pass one convolution into the bracket's reversed input, the
    /// bracket into the input of the second convolution (`scratch`
    /// without a filter), that one added to the profile in place; the
    /// buffers (the FFT's included) planned once for all the passes.
    #[inline(always)]
    fn run<R: Reg>(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        profile: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        let n = profile.len();
        scratch.resize(n, 0.0);
        let weights = pass.filter_weights();
        let mut convolver = (!weights.is_empty()).then(|| Convolver::new(weights, n));
        let (ow, vw) = (pass.output_weights(), pass.velocity_weights());
        let kb = pass.wear_gain();
        let mut lagged = lagged::Lagged::<R>::new(&ow, &vw, n);
        for c in coefs {
            // u = c * z_{k-1} into the bracket's input; s = the bracket of u.
            match convolver.as_mut() {
                Some(conv) => conv.apply_with(profile, |u| lagged.load(u)),
                None => lagged.load(profile),
            }
            let groups = groups::<R>(c);
            // z_k = z_{k-1} + K_b (c * s), in place, s written straight
            // into the convolution's input.
            let mut lay = |laid: &[f64]| {
                for (z, &l) in profile.iter_mut().zip(laid) {
                    *z = kb.mul_add(l, *z);
                }
            };
            match convolver.as_mut() {
                Some(conv) => conv.apply_filled(|s| lagged.bracket(&groups, s), lay),
                None => {
                    lagged.bracket(&groups, scratch);
                    lay(scratch)
                }
            }
        }
    }

    /// The bracket with the modes lagged: mode i runs i grid points behind
    /// the input, so that one register of W modes (four in AVX2, eight in
    /// AVX-512) also carries the partial sums of W points, each a mode
    /// further along its chain.
    ///
    /// At step t, lane l of group g (mode i = W g + l) stands at point
    /// p = t - i: it advances its state (eq (1), the fused multiply-adds
    /// of [`ModeStep::advance`](crate::pass::time_domain::ModeStep::advance)
    /// from u_{p-1}, u_p; at p = 0 the state is (+0, +0), the rest of the
    /// reference) and adds w_i y_i, then w'_i v_i where w'_i != 0, to the
    /// partial sum of point p, which lane l - 1 (lane W - 1 of group g - 1
    /// for l = 0, u_p itself for mode 0) held at step t - 1 with the modes
    /// before i added. Point p's sum leaves the last mode's lane at step
    /// p + m - 1: the reference's s_p, its terms in its order. Lanes at
    /// points outside [0, N) see u = 0 and their sums are dropped.
    mod lagged {
        use super::Group;
        use super::reg::Reg;

        /// Groups swept together (their state, 3 registers a group, stays
        /// in registers over a block of steps).
        const BAND: usize = 3;
        /// Steps per block: a band's carry (its last group's partial sums,
        /// BLOCK + 1 registers) stays in the first-level cache.
        pub(super) const BLOCK: usize = 256;

        /// The velocity terms a group adds, of its modes' (lanes past the
        /// last mode carry sums that are dropped).
        #[derive(Clone, Copy, PartialEq, Eq)]
        pub(in super::super) enum Velocity {
            /// No mode has w'_i != 0: the sum is s + w_i y_i.
            None,
            /// Every mode has: then + w'_i v_i in every lane.
            All,
            /// Some have: + w'_i v_i where the mask is set.
            Some,
        }

        /// A band's velocity terms, as [`sweep`] adds them: every group
        /// `Velocity::All` (+ w'_i v_i in every lane), every group
        /// `Velocity::None` (no term), or the term blended in by each
        /// group's mask (all ones for `All`, none for `None`: the same bits
        /// as the group's own kind).
        const ALL: u8 = 0;
        const NONE: u8 = 1;
        const BLEND: u8 = 2;

        /// The constants of one group, the same in every pass.
        #[derive(Clone, Copy)]
        pub(in super::super) struct Weights<R: Reg> {
            /// w_i, lane l for mode W g + l (0 past the last).
            w: R,
            /// w'_i likewise.
            wv: R,
            /// Set where w'_i != 0 (the reference adds that term).
            vmask: R::Mask,
            velocity: Velocity,
        }

        /// A band's carry: its last group's partial sums at steps t0 - 1 ..
        /// t1 of a block.
        pub(in super::super) type Carry<R> = [R; BLOCK + 1];

        /// The lagged bracket of a fixed set of modes over grids of N
        /// points: the weights, the reversed input and the carries, made
        /// once for all the passes.
        pub(super) struct Lagged<R: Reg> {
            weights: Vec<Weights<R>>,
            /// Modes (m).
            m: usize,
            /// Grid points (N).
            n: usize,
            /// The reversed input: `rev[k]` = u_{Q-k} for Q = N + m, 0
            /// outside [0, N), over k in [0, Q + W G], so that the W
            /// doubles at Q - q are u_q, u_{q-1}, ..., u_{q-W+1} (group 0's
            /// lanes).
            rev: Vec<f64>,
            carry: Box<[Carry<R>; 2]>,
        }

        /// The inputs of the sweeps: the reversed input and its Q.
        pub(in super::super) struct Input<'a> {
            rev: &'a [f64],
            q: usize,
            /// Modes (m).
            m: usize,
        }

        /// A band's place: its first group and the steps of its block.
        #[derive(Clone, Copy)]
        pub(in super::super) struct Span {
            g0: usize,
            t0: usize,
            t1: usize,
        }

        impl<R: Reg> Lagged<R> {
            /// The bracket's constants for the output weights `ow` and
            /// velocity weights `vw` (one per mode) over `n` points.
            #[inline(always)]
            pub(super) fn new(ow: &[f64], vw: &[f64], n: usize) -> Lagged<R> {
                let (m, w) = (ow.len(), R::W);
                let ng = m.div_ceil(w);
                let lanes = |x: &[f64], g: usize| {
                    R::from_fn(|k| if w * g + k < m { x[w * g + k] } else { 0.0 })
                };
                let weights = (0..ng)
                    .map(|g| {
                        let wv = lanes(vw, g);
                        let with = vw[w * g..m.min(w * g + w)].iter().map(|&w| w != 0.0);
                        let velocity = match with.clone().filter(|&x| x).count() {
                            0 => Velocity::None,
                            k if k == with.count() => Velocity::All,
                            _ => Velocity::Some,
                        };
                        Weights {
                            w: lanes(ow, g),
                            wv,
                            vmask: R::nonzero(wv),
                            velocity,
                        }
                    })
                    .collect();
                Lagged {
                    weights,
                    m,
                    n,
                    rev: vec![0.0; n + m + w * ng + 1],
                    carry: Box::new([[R::zero(); BLOCK + 1]; 2]),
                }
            }

            /// Takes `u` (N points) as the input of the next bracket.
            pub(super) fn load(&mut self, u: &[f64]) {
                let (n, q) = (self.n, self.n + self.m);
                // k = Q - x: zeros for x in [N, Q], then u_{N-1} .. u_0, then zeros.
                for (r, &x) in self.rev[q + 1 - n..=q].iter_mut().zip(u.iter().rev()) {
                    *r = x;
                }
            }

            /// The bracket of the loaded input with the pass coefficients
            /// `groups` into `out` (module docs of `lagged`): blocks of
            /// [`BLOCK`] steps, in each the bands of [`BAND`] groups one
            /// after the other, band b reading the partial sums band b - 1
            /// left in its carry. No modes: s = u.
            #[inline(always)]
            pub(super) fn bracket(&mut self, groups: &[Group<R>], out: &mut [f64]) {
                let (m, n, ng, w) = (self.m, self.n, groups.len(), R::W);
                let q = n + m;
                debug_assert_eq!(ng, m.div_ceil(w));
                if ng == 0 {
                    for (p, o) in out.iter_mut().enumerate() {
                        *o = self.rev[q - p];
                    }
                    return;
                }
                let inp = Input {
                    rev: &self.rev,
                    q,
                    m,
                };
                let mut st = vec![[R::zero(); 3]; ng];
                let [a, b] = &mut *self.carry;
                let (mut cin, mut cout) = (a, b);
                let (steps, lane) = (n + m - 1, (m - 1) % w);
                let mut t0 = 0;
                while t0 < steps {
                    let t1 = (t0 + BLOCK).min(steps);
                    for g0 in (0..ng).step_by(BAND) {
                        let g1 = (g0 + BAND).min(ng);
                        let band = (&groups[g0..g1], &self.weights[g0..g1], &mut st[g0..g1]);
                        // SAFETY: the CPU has R's instruction set (R's
                        // values exist only in `run_avx2` / `run_avx512`).
                        unsafe { R::sweep_band(band, Span { g0, t0, t1 }, &inp, cin, cout) };
                        std::mem::swap(&mut cin, &mut cout);
                    }
                    // The last band's sums, now in `cin`: point t + 1 - m at
                    // step t, lane (m - 1) mod W of `cin[t - t0 + 1]`.
                    let sums = cin.as_ptr().cast::<f64>();
                    let from = t0.max(m - 1);
                    for (t, o) in (from..t1).zip(&mut out[from + 1 - m..t1 + 1 - m]) {
                        // SAFETY: t - t0 + 1 <= BLOCK: within the carry.
                        *o = unsafe { *sums.add(w * (t - t0 + 1) + lane) };
                    }
                    t0 = t1;
                }
            }
        }

        /// What a band's sweep takes: its groups' coefficients, weights and
        /// state.
        pub(in super::super) type Band<'a, R> =
            (&'a [Group<R>], &'a [Weights<R>], &'a mut [[R; 3]]);

        /// [`sweep`] for a band of 1 to [`BAND`] groups, compiled apart for
        /// the ramp (lanes at points <= 0, where the block starts before
        /// step m), the first band (lane 0 of its first group starts from
        /// u_t) and the band's velocity terms (every group's [`Velocity`]
        /// `All`, every one `None`, or a blend in each group), so that no
        /// branch but the loop's is left in the steps. Inlined into each
        /// instruction set's `Reg::sweep_band`.
        #[inline(always)]
        pub(in super::super) fn sweep_band<R: Reg>(
            band: Band<'_, R>,
            at: Span,
            inp: &Input<'_>,
            cin: &Carry<R>,
            cout: &mut Carry<R>,
        ) {
            let kinds = band.1.iter().map(|k| k.velocity);
            let v = if at.t0 < inp.m {
                BLEND
            } else if kinds.clone().all(|v| v == Velocity::All) {
                ALL
            } else if kinds.clone().all(|v| v == Velocity::None) {
                NONE
            } else {
                BLEND
            };
            macro_rules! by_velocity {
                ($b:literal, $ramp:literal, $first:literal) => {
                    match v {
                        ALL => sweep::<R, $b, $ramp, $first, ALL>(band, at, inp, cin, cout),
                        NONE => sweep::<R, $b, $ramp, $first, NONE>(band, at, inp, cin, cout),
                        _ => sweep::<R, $b, $ramp, $first, BLEND>(band, at, inp, cin, cout),
                    }
                };
            }
            macro_rules! by_first {
                ($b:literal, $ramp:literal) => {
                    if at.g0 == 0 {
                        by_velocity!($b, $ramp, true)
                    } else {
                        by_velocity!($b, $ramp, false)
                    }
                };
            }
            match (band.0.len(), at.t0 < inp.m) {
                (1, true) => by_first!(1, true),
                (2, true) => by_first!(2, true),
                (_, true) => by_first!(3, true),
                (1, false) => by_first!(1, false),
                (2, false) => by_first!(2, false),
                (_, false) => by_first!(3, false),
            }
        }

        /// Steps t0..t1 of the band of groups `g0`..`g0 + B`: `carry_in[i]`
        /// holds the previous band's last partial sums at step t0 - 1 + i
        /// (unused for the first band, whose lane 0 starts from u_t), and
        /// `carry_out[i]` receives the band's own. `RAMP`: some lane may
        /// stand at a point <= 0 (its state is set to +0). `FIRST`: the
        /// band of group 0 (`g0` = 0). `V`: the band's velocity terms
        /// ([`ALL`], [`NONE`] or [`BLEND`], see [`sweep_band`]).
        #[inline(always)]
        fn sweep<R: Reg, const B: usize, const RAMP: bool, const FIRST: bool, const V: u8>(
            (coef, k, st): Band<'_, R>,
            Span { g0, t0, t1 }: Span,
            inp: &Input<'_>,
            carry_in: &Carry<R>,
            carry_out: &mut Carry<R>,
        ) {
            let w = R::W;
            let coef: [Group<R>; B] = std::array::from_fn(|g| coef[g]);
            let k: [Weights<R>; B] = std::array::from_fn(|g| k[g]);
            let mut s: [[R; 3]; B] = std::array::from_fn(|g| st[g]);
            let rev = inp.rev;
            // Every load below is at q - t + W g (+ 1) + 0..W <= q + W G.
            assert!(rev.len() > inp.q + w * (g0 + B) && t1 <= inp.q && t1 - t0 <= BLOCK);
            assert!(FIRST == (g0 == 0));
            carry_out[0] = s[B - 1][2];
            let (cin, cout) = (&carry_in[..t1 - t0], &mut carry_out[1..=t1 - t0]);
            for ((t, &ci), co) in (t0..t1).zip(cin).zip(cout) {
                // Groups from the last: group g reads group g - 1's sums of step t - 1.
                for g in (0..B).rev() {
                    let gg = g0 + g;
                    let at = inp.q - t + w * gg;
                    // SAFETY: at + W < rev.len() (the assertion above).
                    let (uc, up) = unsafe {
                        let p = rev.as_ptr().add(at);
                        (R::load(p), R::load(p.add(1)))
                    };
                    let c = &coef[g];
                    let [y, v, a] = s[g];
                    let yi = R::fmadd(c[2], up, R::mul(c[3], uc));
                    let vi = R::fmadd(c[6], up, R::mul(c[7], uc));
                    let mut yn = R::fmadd(c[0], y, R::fmadd(c[1], v, yi));
                    let mut vn = R::fmadd(c[4], y, R::fmadd(c[5], v, vi));
                    if RAMP && t < inp.m {
                        // Lane l stands at p = t - W g - l: the state is +0 unless p >= 1.
                        let p = t as f64 - (w * gg) as f64;
                        (yn, vn) = (R::from_point(yn, p), R::from_point(vn, p));
                    }
                    // Lane W - 1 of `first`: the sum that enters lane 0 (u_t for mode 0).
                    let first = match g {
                        // SAFETY: at < rev.len() (the assertion above).
                        0 if FIRST => unsafe { R::broadcast(rev.as_ptr().add(at)) },
                        0 => ci,
                        _ => s[g - 1][2],
                    };
                    // Lane l + 1 takes lane l's sum; lane 0 the entering one.
                    let before = R::shift_in(a, first);
                    let s1 = R::fmadd(k[g].w, yn, before);
                    let sum = match V {
                        NONE => s1,
                        ALL => R::fmadd(k[g].wv, vn, s1),
                        _ => R::blend(k[g].vmask, s1, R::fmadd(k[g].wv, vn, s1)),
                    };
                    s[g] = [yn, vn, sum];
                }
                *co = s[B - 1][2];
            }
            st.copy_from_slice(&s);
        }
    }

    /// The groups of W modes of the pass coefficients `c`.
    #[inline(always)]
    fn groups<R: Reg>(c: &PassCoefficients) -> Vec<Group<R>> {
        let (m, w) = (c.modes.len(), R::W);
        (0..m.div_ceil(w))
            .map(|g| {
                let pick = |f: &dyn Fn(usize) -> f64| {
                    R::from_fn(|k| if w * g + k < m { f(w * g + k) } else { 0.0 })
                };
                let s = &c.modes;
                [
                    pick(&|i| s[i].phi[0][0]),
                    pick(&|i| s[i].phi[0][1]),
                    pick(&|i| s[i].b_prev[0]),
                    pick(&|i| s[i].b_cur[0]),
                    pick(&|i| s[i].phi[1][0]),
                    pick(&|i| s[i].phi[1][1]),
                    pick(&|i| s[i].b_prev[1]),
                    pick(&|i| s[i].b_cur[1]),
                ]
            })
            .collect()
    }
}
