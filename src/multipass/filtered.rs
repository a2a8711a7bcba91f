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
//! spends its time, is recomputed:
//!
//! * the modes advance four at a time in AVX2 registers (eq (1): the fused
//!   multiply-adds of [`crate::pass::time_domain::ModeStep::advance`] in
//!   its order, lane by lane), over a chunk of [`CHUNK`] grid points, their
//!   states kept;
//! * the bracket then sums the chunk's modes in the reference's order (a
//!   fused multiply-add per term, the velocity term only where its weight
//!   is not zero), [`ACCUMULATORS`] grid points side by side: the sum does
//!   not feed back into the recursion, so its chains of dependent
//!   multiply-adds overlap.
//!
//! Every operation is the reference's in the reference's order, so the
//! result has its bits (tested against [`super::Kernel::Reference`]).
//! Without AVX2 and FMA the reference runs.

use crate::pass::convolution::Convolver;
use crate::pass::time_domain::{PassCoefficients, TimeDomainPass};

/// Grid points per chunk of the modal recursion (its states, 2 x 8 bytes
/// per mode and point, stay in the first-level cache for a few groups).
pub(super) const CHUNK: usize = 128;

/// Grid points summed side by side in the bracket.
pub(super) const ACCUMULATORS: usize = 8;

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
    use super::{ACCUMULATORS, CHUNK, Convolver, PassCoefficients, TimeDomainPass};
    use std::arch::x86_64::*;

    /// The coefficients of four modes (one group), lane l for mode 4 g + l
    /// (zero past the last mode): phi00, phi01, bp0, bc0, phi10, phi11,
    /// bp1, bc1.
    type Group = [__m256d; 8];

    /// [`super::run_filtered`] on AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn run_avx2(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        profile: &mut Vec<f64>,
        scratch: &mut Vec<f64>,
    ) {
        let n = profile.len();
        scratch.resize(n, 0.0);
        let mut convolver = Convolver::new(pass.filter_weights(), n);
        let (ow, vw) = (pass.output_weights(), pass.velocity_weights());
        let kb = pass.wear_gain();
        let mut bracket = vec![0.0; n];
        for c in coefs {
            let seen = if pass.filter_weights().is_empty() {
                profile.clone()
            } else {
                convolver.apply(profile)
            };
            bracket_of(c, &ow, &vw, &seen, &mut bracket);
            let laid = if pass.filter_weights().is_empty() {
                bracket.clone()
            } else {
                convolver.apply(&bracket)
            };
            for j in 0..n {
                scratch[j] = kb.mul_add(laid[j], profile[j]);
            }
            std::mem::swap(profile, scratch);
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

        /// The per-pass constants of the lagged bracket (G groups).
        struct Weights<const G: usize> {
            /// w_i, lane l of group g for mode 4 g + l (0 past the last).
            w: [__m256d; G],
            /// w'_i likewise.
            wv: [__m256d; G],
            /// All ones where w'_i != 0 (the reference adds that term).
            vmask: [__m256d; G],
        }

        /// The reversed input: `rev[k]` = u_{Q-k} for Q = `q`, 0 outside
        /// [0, N), over k in [0, Q + 4 G], so that the four doubles at
        /// Q - q are u_q, u_{q-1}, u_{q-2}, u_{q-3} (group 0 to 3 lanes).
        fn reversed(input: &[f64], q: usize, groups: usize) -> Vec<f64> {
            (0..q + 4 * groups + 1)
                .map(|k| {
                    let x = q as isize - k as isize;
                    if x >= 0 && (x as usize) < input.len() {
                        input[x as usize]
                    } else {
                        0.0
                    }
                })
                .collect()
        }

        /// The bracket of `groups` (G of them, m = `ow.len()` modes) over
        /// `input` into `out` (module docs of `lagged`).
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn bracket<const G: usize>(
            groups: &[Group],
            ow: &[f64],
            vw: &[f64],
            input: &[f64],
            out: &mut [f64],
        ) {
            let (m, n) = (ow.len(), input.len());
            let coef: [Group; G] = std::array::from_fn(|g| groups[g]);
            let lanes = |x: &[f64], g: usize| {
                let l = |k: usize| if 4 * g + k < m { x[4 * g + k] } else { 0.0 };
                _mm256_setr_pd(l(0), l(1), l(2), l(3))
            };
            let zero = _mm256_setzero_pd();
            let wv: [__m256d; G] = std::array::from_fn(|g| lanes(vw, g));
            let k = Weights {
                w: std::array::from_fn(|g| lanes(ow, g)),
                wv,
                vmask: std::array::from_fn(|g| _mm256_cmp_pd::<_CMP_NEQ_UQ>(wv[g], zero)),
            };
            let q = n + m;
            let rev = reversed(input, q, G);
            let mut st = [[zero; 3]; G];
            let steps = n + m - 1;
            let ramp = m.min(steps);
            for t in 0..ramp {
                let s = step::<G>(&coef, &k, &rev, q, t, true, &mut st);
                if t + 1 >= m {
                    out[t + 1 - m] = s[(m - 1) % 4];
                }
            }
            for t in ramp..steps {
                let s = step::<G>(&coef, &k, &rev, q, t, false, &mut st);
                out[t + 1 - m] = s[(m - 1) % 4];
            }
        }

        /// One step t of every group: `st[g]` = (y, v, partial sums) of
        /// group g, from step t - 1 to step t; returns the last group's
        /// partial sums. `ramp`: some lane stands at a point <= 0 (its
        /// state is set to +0).
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        fn step<const G: usize>(
            coef: &[Group; G],
            k: &Weights<G>,
            rev: &[f64],
            q: usize,
            t: usize,
            ramp: bool,
            st: &mut [[__m256d; 3]; G],
        ) -> [f64; 4] {
            // Groups from the last: group g reads group g - 1's sums of step t - 1.
            for g in (0..G).rev() {
                let at = q - t + 4 * g;
                let (uc, up) = (&rev[at..at + 4], &rev[at + 1..at + 5]);
                // SAFETY: both slices hold four doubles.
                let (uc, up) =
                    unsafe { (_mm256_loadu_pd(uc.as_ptr()), _mm256_loadu_pd(up.as_ptr())) };
                let c = &coef[g];
                let [y, v, a] = st[g];
                let yi = _mm256_fmadd_pd(c[2], up, _mm256_mul_pd(c[3], uc));
                let vi = _mm256_fmadd_pd(c[6], up, _mm256_mul_pd(c[7], uc));
                let mut yn = _mm256_fmadd_pd(c[0], y, _mm256_fmadd_pd(c[1], v, yi));
                let mut vn = _mm256_fmadd_pd(c[4], y, _mm256_fmadd_pd(c[5], v, vi));
                if ramp {
                    // Lane l stands at p = t - 4 g - l: the state is +0 unless p >= 1.
                    let p = _mm256_set1_pd(t as f64 - 4.0 * g as f64);
                    let ge1 = _mm256_cmp_pd::<_CMP_GE_OQ>(p, _mm256_setr_pd(1.0, 2.0, 3.0, 4.0));
                    yn = _mm256_and_pd(yn, ge1);
                    vn = _mm256_and_pd(vn, ge1);
                }
                let rot = _mm256_permute4x64_pd::<0b10_01_00_11>(a);
                let first = if g == 0 {
                    uc
                } else {
                    _mm256_permute4x64_pd::<0b10_01_00_11>(st[g - 1][2])
                };
                let before = _mm256_blend_pd::<0b0001>(rot, first);
                let s1 = _mm256_fmadd_pd(k.w[g], yn, before);
                let s2 = _mm256_fmadd_pd(k.wv[g], vn, s1);
                st[g] = [yn, vn, _mm256_blendv_pd(s1, s2, k.vmask[g])];
            }
            let mut s = [0.0; 4];
            // SAFETY: four doubles.
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), st[G - 1][2]) };
            s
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

    /// The bracket s_j of the reference (`TimeDomainPass::bracket`) over
    /// `input` = u into `out`: the modes at rest at j = 0, advanced by
    /// [`ModeStep::advance`](crate::pass::time_domain::ModeStep::advance)'s
    /// fused multiply-adds four modes at a time, summed in mode order.
    #[target_feature(enable = "avx2,fma")]
    fn bracket_of(c: &PassCoefficients, ow: &[f64], vw: &[f64], input: &[f64], out: &mut [f64]) {
        let groups = groups(c);
        match groups.len() {
            1 => return lagged::bracket::<1>(&groups, ow, vw, input, out),
            2 => return lagged::bracket::<2>(&groups, ow, vw, input, out),
            3 => return lagged::bracket::<3>(&groups, ow, vw, input, out),
            4 => return lagged::bracket::<4>(&groups, ow, vw, input, out),
            5 => return lagged::bracket::<5>(&groups, ow, vw, input, out),
            6 => return lagged::bracket::<6>(&groups, ow, vw, input, out),
            7 => return lagged::bracket::<7>(&groups, ow, vw, input, out),
            8 => return lagged::bracket::<8>(&groups, ow, vw, input, out),
            _ => {}
        }
        chunked_bracket(&groups, ow, vw, input, out);
    }

    /// The bracket by chunks of [`CHUNK`] points (any number of modes):
    /// the groups advanced point by point, then the chunk's sums.
    #[target_feature(enable = "avx2,fma")]
    fn chunked_bracket(groups: &[Group], ow: &[f64], vw: &[f64], input: &[f64], out: &mut [f64]) {
        let g = groups.len();
        let mut y = vec![_mm256_setzero_pd(); g];
        let mut v = vec![_mm256_setzero_pd(); g];
        // The chunk's states: point q, group k at [q * g + k].
        let mut ys = vec![_mm256_setzero_pd(); CHUNK * g];
        let mut vs = vec![_mm256_setzero_pd(); CHUNK * g];
        let n = input.len();
        let mut j0 = 0;
        while j0 < n {
            let len = CHUNK.min(n - j0);
            for q in 0..len {
                let j = j0 + q;
                let (yr, vr) = (&mut ys[q * g..(q + 1) * g], &mut vs[q * g..(q + 1) * g]);
                if j > 0 {
                    advance_groups(groups, &mut y, &mut v, input[j - 1], input[j], yr, vr);
                } else {
                    yr.fill(_mm256_setzero_pd());
                    vr.fill(_mm256_setzero_pd());
                }
            }
            let (ys, vs) = (as_doubles(&ys[..len * g]), as_doubles(&vs[..len * g]));
            sum_chunk(
                ow,
                vw,
                ys,
                vs,
                4 * g,
                &input[j0..j0 + len],
                &mut out[j0..j0 + len],
            );
            j0 += len;
        }
    }

    /// One grid step of every group (eq (1), the reference's operations),
    /// the new states also written to `yr`, `vr`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn advance_groups(
        groups: &[Group],
        y: &mut [__m256d],
        v: &mut [__m256d],
        up: f64,
        uc: f64,
        yr: &mut [__m256d],
        vr: &mut [__m256d],
    ) {
        let (up, uc) = (_mm256_set1_pd(up), _mm256_set1_pd(uc));
        let rows = yr.iter_mut().zip(vr.iter_mut());
        for (((c, y), v), (yr, vr)) in groups.iter().zip(y.iter_mut()).zip(v.iter_mut()).zip(rows) {
            let yi = _mm256_fmadd_pd(c[2], up, _mm256_mul_pd(c[3], uc));
            let vi = _mm256_fmadd_pd(c[6], up, _mm256_mul_pd(c[7], uc));
            let yn = _mm256_fmadd_pd(c[0], *y, _mm256_fmadd_pd(c[1], *v, yi));
            let vn = _mm256_fmadd_pd(c[4], *y, _mm256_fmadd_pd(c[5], *v, vi));
            (*y, *v, *yr, *vr) = (yn, vn, yn, vn);
        }
    }

    /// The registers as their doubles in memory order (mode i of point q
    /// at [q * 4 g + i]).
    fn as_doubles(v: &[__m256d]) -> &[f64] {
        // SAFETY: __m256d is four f64 in memory order, with no padding; the
        // slice's alignment (32) is more than f64 needs.
        unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<f64>(), 4 * v.len()) }
    }

    /// The bracket over one chunk: s = u, then w_i y_i and w'_i v_i (where
    /// w'_i != 0) in mode order, each a fused multiply-add, for
    /// [`ACCUMULATORS`] points side by side; point q's states at
    /// [q * `row`..].
    #[target_feature(enable = "avx2,fma")]
    fn sum_chunk(
        ow: &[f64],
        vw: &[f64],
        ys: &[f64],
        vs: &[f64],
        row: usize,
        input: &[f64],
        out: &mut [f64],
    ) {
        let (len, m) = (input.len(), ow.len());
        let mut q0 = 0;
        while q0 + ACCUMULATORS <= len {
            let yr: [&[f64]; ACCUMULATORS] = std::array::from_fn(|a| &ys[(q0 + a) * row..][..m]);
            let vr: [&[f64]; ACCUMULATORS] = std::array::from_fn(|a| &vs[(q0 + a) * row..][..m]);
            let mut s: [f64; ACCUMULATORS] = std::array::from_fn(|a| input[q0 + a]);
            for i in 0..m {
                let w = ow[i];
                for a in 0..ACCUMULATORS {
                    s[a] = w.mul_add(yr[a][i], s[a]);
                }
                let w = vw[i];
                if w != 0.0 {
                    for a in 0..ACCUMULATORS {
                        s[a] = w.mul_add(vr[a][i], s[a]);
                    }
                }
            }
            out[q0..q0 + ACCUMULATORS].copy_from_slice(&s);
            q0 += ACCUMULATORS;
        }
        for q in q0..len {
            let (yr, vr) = (&ys[q * row..][..m], &vs[q * row..][..m]);
            let mut s = input[q];
            for i in 0..m {
                s = ow[i].mul_add(yr[i], s);
                if vw[i] != 0.0 {
                    s = vw[i].mul_add(vr[i], s);
                }
            }
            out[q] = s;
        }
    }
}
