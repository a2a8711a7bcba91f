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
//! * mode i runs i grid points behind the input, four modes (a group) to an
//!   AVX2 register: at step t lane l of group g (mode i = 4 g + l) stands at
//!   point t - i and advances its state by eq (1), the fused multiply-adds
//!   of [`crate::pass::time_domain::ModeStep::advance`] in its order;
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
//! [`super::Kernel::Reference`]). Without AVX2 and FMA the reference runs.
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

/// The filtered passes `coefs` one after the other on `profile` (m; the
/// result left in `profile`, `scratch` a buffer of its length): the bits of
/// [`TimeDomainPass::run_passes`], the bracket vectorised where the CPU has
/// AVX2 and FMA (module docs), else that reference itself.
pub(super) fn run_filtered(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    #[cfg(target_arch = "x86_64")]
    if available() && !profile.is_empty() {
        // SAFETY: the CPU has avx2 and fma (checked just above).
        unsafe { x86::run_avx2(pass, coefs, profile, scratch) };
        return;
    }
    pass.run_passes(coefs, profile, scratch);
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Convolver, PassCoefficients, TimeDomainPass};
    use std::arch::x86_64::*;

    /// The coefficients of four modes (one group), lane l for mode 4 g + l
    /// (zero past the last mode): phi00, phi01, bp0, bc0, phi10, phi11,
    /// bp1, bc1.
    type Group = [__m256d; 8];

    /// [`super::run_filtered`] on AVX2 and FMA: per pass one convolution
    /// into the bracket's reversed input, the bracket into the input of
    /// the second convolution (`scratch` without a filter), that one added
    /// to the profile in place; the buffers (the FFT's included) planned
    /// once for all the passes.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn run_avx2(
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
        let mut lagged = lagged::Lagged::new(&ow, &vw, n);
        for c in coefs {
            // u = c * z_{k-1} into the bracket's input; s = the bracket of u.
            match convolver.as_mut() {
                Some(conv) => conv.apply_with(profile, |u| lagged.load(u)),
                None => lagged.load(profile),
            }
            let groups = groups(c);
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
    /// the input, so that one register of four modes also carries the
    /// partial sums of four points, each a mode further along its chain.
    ///
    /// At step t, lane l of group g (mode i = 4 g + l) stands at point
    /// p = t - i: it advances its state (eq (1), the fused multiply-adds
    /// of [`ModeStep::advance`](crate::pass::time_domain::ModeStep::advance)
    /// from u_{p-1}, u_p; at p = 0 the state is (+0, +0), the rest of the
    /// reference) and adds w_i y_i, then w'_i v_i where w'_i != 0, to the
    /// partial sum of point p, which lane l - 1 (lane 3 of group g - 1 for
    /// l = 0, u_p itself for mode 0) held at step t - 1 with the modes
    /// before i added. Point p's sum leaves the last mode's lane at step
    /// p + m - 1: the reference's s_p, its terms in its order. Lanes at
    /// points outside [0, N) see u = 0 and their sums are dropped.
    mod lagged {
        use super::Group;
        use std::arch::x86_64::*;

        /// Groups swept together (their state, 3 registers a group, stays
        /// in registers over a block of steps).
        const BAND: usize = 3;
        /// Steps per block: a band's carry (its last group's partial sums,
        /// BLOCK + 1 registers) stays in the first-level cache.
        const BLOCK: usize = 256;

        /// The velocity terms a group adds, of its modes' (lanes past the
        /// last mode carry sums that are dropped).
        #[derive(Clone, Copy, PartialEq, Eq)]
        enum Velocity {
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
        struct Weights {
            /// w_i, lane l for mode 4 g + l (0 past the last).
            w: __m256d,
            /// w'_i likewise.
            wv: __m256d,
            /// All ones where w'_i != 0 (the reference adds that term).
            vmask: __m256d,
            velocity: Velocity,
        }

        /// A band's carry: its last group's partial sums at steps t0 - 1 ..
        /// t1 of a block.
        type Carry = [__m256d; BLOCK + 1];

        /// The lagged bracket of a fixed set of modes over grids of N
        /// points: the weights, the reversed input and the carries, made
        /// once for all the passes.
        pub(super) struct Lagged {
            weights: Vec<Weights>,
            /// Modes (m).
            m: usize,
            /// Grid points (N).
            n: usize,
            /// The reversed input: `rev[k]` = u_{Q-k} for Q = N + m, 0
            /// outside [0, N), over k in [0, Q + 4 G], so that the four
            /// doubles at Q - q are u_q, u_{q-1}, u_{q-2}, u_{q-3} (group 0
            /// to 3 lanes).
            rev: Vec<f64>,
            carry: Box<[Carry; 2]>,
        }

        /// The inputs of the sweeps: the reversed input and its Q.
        struct Input<'a> {
            rev: &'a [f64],
            q: usize,
            /// Modes (m).
            m: usize,
        }

        /// A band's place: its first group and the steps of its block.
        #[derive(Clone, Copy)]
        struct Span {
            g0: usize,
            t0: usize,
            t1: usize,
        }

        impl Lagged {
            /// The bracket's constants for the output weights `ow` and
            /// velocity weights `vw` (one per mode) over `n` points.
            #[target_feature(enable = "avx2,fma")]
            pub(super) fn new(ow: &[f64], vw: &[f64], n: usize) -> Lagged {
                let (m, zero) = (ow.len(), _mm256_setzero_pd());
                let ng = m.div_ceil(4);
                let lanes = |x: &[f64], g: usize| {
                    let l = |k: usize| if 4 * g + k < m { x[4 * g + k] } else { 0.0 };
                    _mm256_setr_pd(l(0), l(1), l(2), l(3))
                };
                let weights = (0..ng)
                    .map(|g| {
                        let wv = lanes(vw, g);
                        let with = vw[4 * g..m.min(4 * g + 4)].iter().map(|&w| w != 0.0);
                        let velocity = match with.clone().filter(|&x| x).count() {
                            0 => Velocity::None,
                            k if k == with.count() => Velocity::All,
                            _ => Velocity::Some,
                        };
                        Weights {
                            w: lanes(ow, g),
                            wv,
                            vmask: _mm256_cmp_pd::<_CMP_NEQ_UQ>(wv, zero),
                            velocity,
                        }
                    })
                    .collect();
                Lagged {
                    weights,
                    m,
                    n,
                    rev: vec![0.0; n + m + 4 * ng + 1],
                    carry: Box::new([[zero; BLOCK + 1]; 2]),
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
            #[target_feature(enable = "avx2,fma")]
            pub(super) fn bracket(&mut self, groups: &[Group], out: &mut [f64]) {
                let (m, n, ng) = (self.m, self.n, groups.len());
                let q = n + m;
                debug_assert_eq!(ng, m.div_ceil(4));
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
                let mut st = vec![[_mm256_setzero_pd(); 3]; ng];
                let [a, b] = &mut *self.carry;
                let (mut cin, mut cout) = (a, b);
                let (steps, lane) = (n + m - 1, (m - 1) % 4);
                let mut t0 = 0;
                while t0 < steps {
                    let t1 = (t0 + BLOCK).min(steps);
                    for g0 in (0..ng).step_by(BAND) {
                        let g1 = (g0 + BAND).min(ng);
                        let band = (&groups[g0..g1], &self.weights[g0..g1], &mut st[g0..g1]);
                        sweep_band(band, Span { g0, t0, t1 }, &inp, cin, cout);
                        std::mem::swap(&mut cin, &mut cout);
                    }
                    // The last band's sums, now in `cin`: point t + 1 - m at
                    // step t, lane (m - 1) mod 4 of `cin[t - t0 + 1]`.
                    let sums = cin.as_ptr().cast::<f64>();
                    let from = t0.max(m - 1);
                    for (t, o) in (from..t1).zip(&mut out[from + 1 - m..t1 + 1 - m]) {
                        // SAFETY: t - t0 + 1 <= BLOCK: within the carry.
                        *o = unsafe { *sums.add(4 * (t - t0 + 1) + lane) };
                    }
                    t0 = t1;
                }
            }
        }

        /// [`sweep`] for a band of 1 to [`BAND`] groups, compiled apart for
        /// the ramp (lanes at points <= 0, where the block starts before
        /// step m), the first band (lane 0 of its first group starts from
        /// u_t) and the band's velocity terms (every group's [`Velocity`]
        /// `All`, every one `None`, or a blend in each group), so that no
        /// branch but the loop's is left in the steps.
        #[target_feature(enable = "avx2,fma")]
        fn sweep_band(
            band: (&[Group], &[Weights], &mut [[__m256d; 3]]),
            at: Span,
            inp: &Input<'_>,
            cin: &Carry,
            cout: &mut Carry,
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
                        ALL => sweep::<$b, $ramp, $first, ALL>(band, at, inp, cin, cout),
                        NONE => sweep::<$b, $ramp, $first, NONE>(band, at, inp, cin, cout),
                        _ => sweep::<$b, $ramp, $first, BLEND>(band, at, inp, cin, cout),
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
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        fn sweep<const B: usize, const RAMP: bool, const FIRST: bool, const V: u8>(
            (coef, k, st): (&[Group], &[Weights], &mut [[__m256d; 3]]),
            Span { g0, t0, t1 }: Span,
            inp: &Input<'_>,
            carry_in: &Carry,
            carry_out: &mut Carry,
        ) {
            let coef: [Group; B] = std::array::from_fn(|g| coef[g]);
            let k: [Weights; B] = std::array::from_fn(|g| k[g]);
            let mut s: [[__m256d; 3]; B] = std::array::from_fn(|g| st[g]);
            let rev = inp.rev;
            // Every load below is at q - t + 4 g (+ 1) + 0..4 <= q + 4 G.
            assert!(rev.len() > inp.q + 4 * (g0 + B) && t1 <= inp.q && t1 - t0 <= BLOCK);
            assert!(FIRST == (g0 == 0));
            carry_out[0] = s[B - 1][2];
            let (cin, cout) = (&carry_in[..t1 - t0], &mut carry_out[1..=t1 - t0]);
            for ((t, &ci), co) in (t0..t1).zip(cin).zip(cout) {
                // Groups from the last: group g reads group g - 1's sums of step t - 1.
                for g in (0..B).rev() {
                    let gg = g0 + g;
                    let at = inp.q - t + 4 * gg;
                    // SAFETY: at + 4 < rev.len() (the assertion above).
                    let (uc, up) = unsafe {
                        let p = rev.as_ptr().add(at);
                        (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(1)))
                    };
                    let c = &coef[g];
                    let [y, v, a] = s[g];
                    let yi = _mm256_fmadd_pd(c[2], up, _mm256_mul_pd(c[3], uc));
                    let vi = _mm256_fmadd_pd(c[6], up, _mm256_mul_pd(c[7], uc));
                    let mut yn = _mm256_fmadd_pd(c[0], y, _mm256_fmadd_pd(c[1], v, yi));
                    let mut vn = _mm256_fmadd_pd(c[4], y, _mm256_fmadd_pd(c[5], v, vi));
                    if RAMP && t < inp.m {
                        // Lane l stands at p = t - 4 g - l: the state is +0 unless p >= 1.
                        let p = _mm256_set1_pd(t as f64 - 4.0 * gg as f64);
                        let ge1 =
                            _mm256_cmp_pd::<_CMP_GE_OQ>(p, _mm256_setr_pd(1.0, 2.0, 3.0, 4.0));
                        yn = _mm256_and_pd(yn, ge1);
                        vn = _mm256_and_pd(vn, ge1);
                    }
                    // Lane 3 of `first`: the sum that enters lane 0 (u_t for mode 0).
                    let first = match g {
                        // SAFETY: at < rev.len() (the assertion above).
                        0 if FIRST => unsafe { _mm256_broadcast_sd(&*rev.as_ptr().add(at)) },
                        0 => ci,
                        _ => s[g - 1][2],
                    };
                    // Lane l + 1 takes lane l's sum; lane 0 the entering one.
                    let before =
                        _mm256_permute4x64_pd::<0b10_01_00_11>(_mm256_blend_pd::<0b1000>(a, first));
                    let s1 = _mm256_fmadd_pd(k[g].w, yn, before);
                    let sum = match V {
                        NONE => s1,
                        ALL => _mm256_fmadd_pd(k[g].wv, vn, s1),
                        _ => {
                            let s2 = _mm256_fmadd_pd(k[g].wv, vn, s1);
                            _mm256_blendv_pd(s1, s2, k[g].vmask)
                        }
                    };
                    s[g] = [yn, vn, sum];
                }
                *co = s[B - 1][2];
            }
            st.copy_from_slice(&s);
        }
    }

    /// The groups of four modes of the pass coefficients `c`.
    #[target_feature(enable = "avx2,fma")]
    fn groups(c: &PassCoefficients) -> Vec<Group> {
        let m = c.modes.len();
        (0..m.div_ceil(4))
            .map(|g| {
                let pick = |f: &dyn Fn(usize) -> f64| {
                    let l = |k: usize| if 4 * g + k < m { f(4 * g + k) } else { 0.0 };
                    _mm256_setr_pd(l(0), l(1), l(2), l(3))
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
