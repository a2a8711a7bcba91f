//! The fast pass kernel: the wavefront step over a sub-block of passes, one
//! compiled copy per instruction set, chosen explicitly ([`Simd`], as rustfft
//! chooses its AVX or scalar planner).
//!
//! Each lane p of a sub-block is one pass. At wavefront step t lane p is at
//! grid point j = t - d p (d, the skew) and advances each mode i by the exact
//! first-order-hold step of eq (1) (see [`crate::pass::time_domain`]), in the
//! scaled state (y, v = y' / w, both m):
//!
//! ```text
//! y_j = phi00 y_{j-1} + phi01 v_{j-1} + bp0 u_{j-1} + bc0 u_j                 eq (1)
//! v_j = phi10 y_{j-1} + phi11 v_{j-1} + bp1 u_{j-1} + bc1 u_j
//! z_j = u_j + K_b (u_j + sum_i w_i y_i,j) = K_b s_j + u_j                     eq (4)
//! ```
//!
//! with u the lane's input profile (lane p - 1's output, m), w_i the output
//! weights (1 - p_i, dimensionless), K_b the wear gain per pass
//! (dimensionless) and z the lane's output profile (m). The fused
//! multiply-adds are those of [`crate::pass::time_domain::ModeStep::advance`]
//! in the same order, so every instruction set gives the reference's bits.

use std::str::FromStr;

use crate::error::{Error, Result};
use crate::pass::time_domain::{ModeStep, PassCoefficients, TimeDomainPass};

#[cfg(target_arch = "x86_64")]
mod blocked;

/// SIMD chunk width in f64 lanes.
pub(super) const W: usize = 8;
type Lanes = [f64; W];
/// Ring rows kept for the skew (a power of two > the largest skew).
const RING: usize = 8;
/// The largest skew d accepted (rows t - d and t - d - 1 must survive).
pub const MAX_SKEW: usize = RING - 2;

/// The instruction set of the fast kernel ([`super::Kernel::Fast`]). Every
/// choice gives the same bits; they differ only in speed. Asking for an
/// instruction set this CPU lacks is refused by [`super::Simulator::new`].
///
/// # Example
/// ```
/// use corrugation::multipass::Simd;
/// // `Auto` resolves to the best instruction set of this CPU, never to `Auto`.
/// let best = Simd::Auto.resolve().unwrap();
/// assert_ne!(best, Simd::Auto);
/// assert!(best.is_available());
/// // The scalar path exists everywhere, and the names parse back.
/// assert_eq!(Simd::Scalar.resolve().unwrap(), Simd::Scalar);
/// assert_eq!("avx2".parse::<Simd>().unwrap(), Simd::Avx2);
/// assert_eq!(Simd::ALL.len(), 4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Simd {
    /// The best this CPU offers: AVX-512, else AVX2, else scalar.
    #[default]
    Auto,
    /// AVX-512F + FMA (x86_64 only): 8 passes per instruction.
    Avx512,
    /// AVX2 + FMA (x86_64 only): 4 passes per instruction.
    Avx2,
    /// No SIMD: the passes run one after the other, as in the reference.
    Scalar,
}

impl Simd {
    /// Every choice, in the order of the command line's `--simd` values.
    pub const ALL: [Simd; 4] = [Simd::Auto, Simd::Avx512, Simd::Avx2, Simd::Scalar];

    /// The name used on the command line: `auto`, `avx512`, `avx2`, `scalar`.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Auto => "auto",
            Simd::Avx512 => "avx512",
            Simd::Avx2 => "avx2",
            Simd::Scalar => "scalar",
        }
    }

    /// Whether this CPU can run the choice (`Auto` and `Scalar` always can).
    pub fn is_available(self) -> bool {
        match self {
            Simd::Auto | Simd::Scalar => true,
            Simd::Avx512 => has_avx512(),
            Simd::Avx2 => has_avx2(),
        }
    }

    /// The concrete instruction set the choice runs on this CPU: `Auto`
    /// becomes the best available one; an unavailable one is an
    /// [`Error::InvalidParameter`] naming what the CPU lacks.
    pub fn resolve(self) -> Result<Simd> {
        match self {
            Simd::Auto if has_avx512() => Ok(Simd::Avx512),
            Simd::Auto if has_avx2() => Ok(Simd::Avx2),
            Simd::Auto => Ok(Simd::Scalar),
            s if s.is_available() => Ok(s),
            s => Err(Error::invalid(
                "simd",
                s.name(),
                format!(
                    "this CPU lacks {} (best available: {}); use auto or scalar",
                    match s {
                        Simd::Avx512 => "AVX-512F + FMA",
                        _ => "AVX2 + FMA",
                    },
                    Simd::Auto.resolve().map_or("scalar", Simd::name)
                ),
            )),
        }
    }
}

impl std::fmt::Display for Simd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Simd {
    type Err = Error;

    /// `auto`, `avx512`, `avx2` or `scalar` (`none` is read as `scalar`),
    /// any case.
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        Simd::ALL
            .into_iter()
            .find(|v| v.name() == t)
            .or((t == "none").then_some(Simd::Scalar))
            .ok_or_else(|| Error::invalid("simd", s, "must be auto, avx512, avx2 or scalar"))
    }
}

fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// A SIMD instruction set this CPU has been checked to support: the only
/// way to reach the `unsafe` `#[target_feature]` kernels. Built only by
/// [`Isa::for_choice`], after the run-time feature check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Isa(IsaKind);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum IsaKind {
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx512,
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx2,
}

impl Isa {
    /// Whether it is AVX-512.
    pub(super) fn is_avx512(self) -> bool {
        matches!(self.0, IsaKind::Avx512)
    }

    /// `avx512` or `avx2`.
    pub(super) fn name(self) -> &'static str {
        match self.0 {
            IsaKind::Avx512 => "avx512",
            IsaKind::Avx2 => "avx2",
        }
    }

    /// The SIMD instruction set of `choice` (`None`: the scalar path);
    /// refuses one this CPU lacks.
    pub(super) fn for_choice(choice: Simd) -> Result<Option<Isa>> {
        Ok(match choice.resolve()? {
            Simd::Avx512 => Some(Isa(IsaKind::Avx512)),
            Simd::Avx2 => Some(Isa(IsaKind::Avx2)),
            _ => None,
        })
    }
}

/// A resumable wavefront over one sub-block.
pub(super) trait WavefrontRun: Send {
    /// Steps in all: N + d (P - 1).
    fn t_end(&self) -> usize;
    /// d (P - 1): step t writes output point t - lag.
    fn lag(&self) -> usize;
    /// Runs steps [t0, t1): `input` holds the block input at points
    /// [min(t0, N), min(t1, N)), `output` receives points
    /// [t0 - lag, t1 - lag) clipped to [0, N).
    fn run(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]);
}

/// The wavefront over the passes `coefs` (at most 32) on `n` grid points,
/// run with the instruction set `isa`: compiled per mode count for at most
/// 4 modes without velocity weights (modal models), otherwise
/// [`WavefrontDyn`], looping over any number of modes and sections.
pub(super) fn make_wavefront(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    n: usize,
    isa: Isa,
) -> Box<dyn WavefrontRun> {
    fn mk<const M: usize, const C: usize>(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        skew: usize,
        n: usize,
        isa: Isa,
    ) -> Box<dyn WavefrontRun> {
        Box::new(Wavefront::<M, C>::new(pass, coefs, skew, n, isa))
    }
    fn dy<const C: usize>(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        skew: usize,
        n: usize,
        isa: Isa,
    ) -> Box<dyn WavefrontRun> {
        Box::new(WavefrontDyn::<C>::new(pass, coefs, skew, n, isa))
    }
    let chunks = coefs.len().div_ceil(W);
    let modal = pass.velocity_weights().iter().all(|&w| w == 0.0);
    if !modal || pass.mode_count() > 4 || pass.mode_count() == 0 {
        return match chunks {
            1 => dy::<1>(pass, coefs, skew, n, isa),
            2 => dy::<2>(pass, coefs, skew, n, isa),
            _ => dy::<4>(pass, coefs, skew, n, isa),
        };
    }
    match (pass.mode_count(), chunks) {
        (1, 1) => mk::<1, 1>(pass, coefs, skew, n, isa),
        (1, 2) => mk::<1, 2>(pass, coefs, skew, n, isa),
        (1, _) => mk::<1, 4>(pass, coefs, skew, n, isa),
        (2, 1) => mk::<2, 1>(pass, coefs, skew, n, isa),
        (2, 2) => mk::<2, 2>(pass, coefs, skew, n, isa),
        (2, _) => mk::<2, 4>(pass, coefs, skew, n, isa),
        (3, 1) => mk::<3, 1>(pass, coefs, skew, n, isa),
        (3, 2) => mk::<3, 2>(pass, coefs, skew, n, isa),
        (3, _) => mk::<3, 4>(pass, coefs, skew, n, isa),
        (4, 1) => mk::<4, 1>(pass, coefs, skew, n, isa),
        (4, 2) => mk::<4, 2>(pass, coefs, skew, n, isa),
        (4, _) => mk::<4, 4>(pass, coefs, skew, n, isa),
        _ => unreachable!("1 to 4 modes and at most 32 passes per sub-block"),
    }
}

/// One ring row: the outputs of all lanes at one step, cache-line aligned so
/// that every chunk is read back by the same aligned load that stored it.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Row([f64; 4 * W]);

/// The wavefront over a sub-block of `active` (<= 8 C) passes with skew d: at
/// step t lane p is at grid point j = t - d p, reading lane p - 1's output of
/// step t - d (the same j) from a ring of rows; lane 0 reads the block input.
/// Coefficients are lane-major: for chunk c, mode i, entry k (phi00, phi01,
/// phi10, phi11, bp0, bp1, bc0, bc1), the 8 lanes (`coef` first, so
/// that every 8 lanes are cache-line aligned).
#[repr(C, align(64))]
struct Wavefront<const M: usize, const C: usize> {
    coef: [[[Lanes; 8]; M]; C],
    weights: [f64; M],
    kb: f64,
    d: usize,
    last: usize,
    n: usize,
    isa: Isa,
    ring: [Row; RING],
    state: [[[Lanes; 2]; M]; C],
    /// Lane 0's input at the previous step.
    z0_prev: f64,
}

impl<const M: usize, const C: usize> Wavefront<M, C> {
    fn new(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        skew: usize,
        n: usize,
        isa: Isa,
    ) -> Self {
        debug_assert!(C <= 4 && !coefs.is_empty() && coefs.len() <= C * W);
        let mut coef = [[[[0.0; W]; 8]; M]; C];
        for p in 0..C * W {
            // Padded lanes copy the last pass (finite, stable; never output).
            let pc = &coefs[p.min(coefs.len() - 1)];
            let (c, l) = (p / W, p % W);
            for (i, step) in pc.modes.iter().enumerate() {
                for (k, v) in lane_entries(step).into_iter().enumerate() {
                    coef[c][i][k][l] = v;
                }
            }
        }
        let mut weights = [0.0; M];
        weights.copy_from_slice(&pass.output_weights());
        Wavefront {
            coef,
            weights,
            kb: pass.wear_gain(),
            d: skew,
            last: coefs.len() - 1,
            n,
            isa,
            ring: [Row([0.0; 4 * W]); RING],
            state: [[[[0.0; W]; 2]; M]; C],
            z0_prev: 0.0,
        }
    }

    /// The loop over steps (see [`WavefrontRun::run`]). The state and the
    /// ring live in locals during the loop so that the state stays in
    /// registers.
    #[inline(always)]
    fn run_steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        let (n, d, lag, last) = (self.n, self.d, self.d * self.last, self.last);
        let i0 = t0.min(n);
        let o0 = t0.saturating_sub(lag).min(n);
        // Until every lane has passed j = 1, lanes at j <= 0 are held at rest.
        let ramp_end = d * (C * W - 1) + 1;
        let mut state = self.state;
        let mut ring = self.ring;
        let mut z0_prev = self.z0_prev;
        let (coef, weights, kb) = (&self.coef, &self.weights, self.kb);
        let mut t = t0;
        while t < t1 {
            let z0 = if t < n { input[t - i0] } else { 0.0 };
            if t < ramp_end {
                step::<M, C, true>(coef, weights, kb, &mut ring, &mut state, t, d, z0, z0_prev);
            } else {
                step::<M, C, false>(coef, weights, kb, &mut ring, &mut state, t, d, z0, z0_prev);
            }
            z0_prev = z0;
            if t >= lag {
                output[t - lag - o0] = ring[t & (RING - 1)].0[last];
            }
            t += 1;
        }
        self.state = state;
        self.ring = ring;
        self.z0_prev = z0_prev;
    }
}

#[cfg(target_arch = "x86_64")]
impl<const M: usize, const C: usize> Wavefront<M, C> {
    /// [`Wavefront::run_steps`] on AVX2: the ramp step by step, then
    /// blocks of [`blocked::BLOCK`] steps chunk-major ([`blocked`]), the
    /// same output bits. Past the ramp the chunks after the last active
    /// lane's (only padding) are left as they are.
    #[target_feature(enable = "avx2,fma")]
    fn run_steps_avx2(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        let (n, lag) = (self.n, self.d * self.last);
        let ramp_end = self.d * (C * W - 1) + 1;
        let split = ramp_end.clamp(t0, t1);
        let i0 = t0.min(n);
        let o0 = t0.saturating_sub(lag).min(n);
        let (is, os) = (split.min(n) - i0, split.saturating_sub(lag).min(n) - o0);
        if split > t0 {
            self.run_steps(t0, split, &input[..is], &mut output[..os]);
        }
        let mut t = split;
        while t < t1 {
            let te = (t + blocked::BLOCK).min(t1);
            self.block_avx2(
                t,
                te,
                (&input[is..], split.min(n)),
                (&mut output[os..], split.saturating_sub(lag).min(n)),
            );
            t = te;
        }
    }

    /// Steps [t0, t1) (past the ramp, at most [`blocked::BLOCK`]) chunk by
    /// chunk; `input` starts at point i0, `output` at point o0.
    #[target_feature(enable = "avx2,fma")]
    fn block_avx2(
        &mut self,
        t0: usize,
        t1: usize,
        (input, i0): (&[f64], usize),
        (output, o0): (&mut [f64], usize),
    ) {
        let (d, lag, last) = (self.d, self.d * self.last, self.last);
        let mut kin = blocked::input_carry(input, i0, self.n, t0, t1, self.z0_prev);
        self.z0_prev = kin[t1 - t0];
        let mut output = Some(output);
        // The chunks past the last active lane's hold only padded lanes
        // (copies of the last pass, never output): not run.
        let chunks = last / W + 1;
        for c in 0..chunks {
            let mut kout = if c + 1 < chunks {
                blocked::ring_carry(&self.ring, c * W + W - 1, t0, d)
            } else {
                [0.0; blocked::KLEN]
            };
            let out = if c + 1 == chunks {
                output.take().map(|buf| blocked::Out {
                    buf,
                    lag,
                    o0,
                    lane: last - c * W,
                })
            } else {
                None
            };
            let ch = blocked::Chunk {
                coef: &self.coef[c],
                state: &mut self.state[c],
                weights: &self.weights,
                kb: self.kb,
                base: c * W,
                d,
            };
            blocked::run_chunk(ch, &mut self.ring, (t0, t1), &kin, &mut kout, out);
            kin = kout;
        }
    }
}

/// One wavefront step (eq (1) for every mode, then eq (4), per lane). Lane
/// l's inputs are lane l - 1's outputs of steps t - d (the current point)
/// and t - d - 1 (the previous one), read from the ring by aligned loads and
/// shifted by one lane; lane 0 of chunk 0 reads the block input z0 (and
/// z0_prev).
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn step<const M: usize, const C: usize, const RAMP: bool>(
    coef: &[[[Lanes; 8]; M]; C],
    weights: &[f64; M],
    kb: f64,
    ring: &mut [Row; RING],
    state: &mut [[[Lanes; 2]; M]; C],
    t: usize,
    d: usize,
    z0: f64,
    z0_prev: f64,
) {
    let rd = (t + RING - d) & (RING - 1);
    let rp = (t + RING - d - 1) & (RING - 1);
    let wr = t & (RING - 1);
    for c in 0..C {
        let uc = shifted_chunk(&ring[rd], c, z0);
        let up = shifted_chunk(&ring[rp], c, z0_prev);
        let mut s = uc;
        for i in 0..M {
            let k = &coef[c][i];
            let [y, v] = &mut state[c][i];
            advance_lanes::<RAMP>(k, y, v, &up, &uc, t as isize - (d * c * W) as isize, d);
            for l in 0..W {
                s[l] = weights[i].mul_add(y[l], s[l]);
            }
        }
        let row = &mut ring[wr].0[c * W..c * W + W];
        for l in 0..W {
            row[l] = kb.mul_add(s[l], uc[l]);
        }
    }
}

/// The wavefront of [`Wavefront`] for any number of modes M (sections
/// with a numerator, real poles, or more than 4 modal modes): the same
/// operations in the same order, the mode loop bound at run time. The
/// coefficients and the state live in memory (chunk-major, then mode:
/// index c M + i); with C = 2 and M = 24 they take 30 KiB, within a core's
/// L1 data cache. Past the ramp it takes [`group_size`] steps at once,
/// reading each mode's coefficients and state once per group instead of
/// once per step: with many modes there is work enough in one group to
/// hide the longer chain of a mode's G steps, and the loads it saves were
/// the bottleneck (on a fitted track of 20 sections 1.75x faster than one
/// step at a time). With 1-4 modes [`Wavefront`] is faster ungrouped (its
/// state in registers; grouped, the few chains serialise: 1.37x slower on
/// `table1`), so it steps one point at a time.
struct WavefrontDyn<const C: usize> {
    coef: Vec<[Lanes; 8]>,
    weights: Vec<f64>,
    vweights: Vec<f64>,
    kb: f64,
    d: usize,
    last: usize,
    n: usize,
    isa: Isa,
    ring: [Row; RING],
    state: Vec<[Lanes; 2]>,
    z0_prev: f64,
}

impl<const C: usize> WavefrontDyn<C> {
    fn new(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        skew: usize,
        n: usize,
        isa: Isa,
    ) -> Self {
        debug_assert!(C <= 4 && !coefs.is_empty() && coefs.len() <= C * W);
        let m = pass.mode_count();
        let mut coef = vec![[[0.0; W]; 8]; C * m];
        for p in 0..C * W {
            let pc = &coefs[p.min(coefs.len() - 1)];
            let (c, l) = (p / W, p % W);
            for (i, step) in pc.modes.iter().enumerate() {
                for (k, v) in lane_entries(step).into_iter().enumerate() {
                    coef[c * m + i][k][l] = v;
                }
            }
        }
        WavefrontDyn {
            coef,
            weights: pass.output_weights(),
            vweights: pass.velocity_weights(),
            kb: pass.wear_gain(),
            d: skew,
            last: coefs.len() - 1,
            n,
            isa,
            ring: [Row([0.0; 4 * W]); RING],
            state: vec![[[0.0; W]; 2]; C * m],
            z0_prev: 0.0,
        }
    }

    /// The loop over steps (see [`WavefrontRun::run`]): past the ramp, in
    /// groups of [`group_size`] steps that share one read of each mode's
    /// coefficients and state.
    #[inline(always)]
    fn run_steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        match group_size(self.d) {
            3 => self.run_grouped::<3>(t0, t1, input, output),
            2 => self.run_grouped::<2>(t0, t1, input, output),
            _ => self.run_grouped::<1>(t0, t1, input, output),
        }
    }

    #[inline(always)]
    fn run_grouped<const G: usize>(
        &mut self,
        t0: usize,
        t1: usize,
        input: &[f64],
        output: &mut [f64],
    ) {
        let (n, d, lag, last) = (self.n, self.d, self.d * self.last, self.last);
        let i0 = t0.min(n);
        let o0 = t0.saturating_sub(lag).min(n);
        let ramp_end = d * (C * W - 1) + 1;
        let mut ring = self.ring;
        let mut z0_prev = self.z0_prev;
        let k = Consts {
            coef: &self.coef,
            weights: &self.weights,
            vweights: &self.vweights,
            kb: self.kb,
        };
        let state = &mut self.state;
        let z_at = |t: usize| if t < n { input[t - i0] } else { 0.0 };
        let mut t = t0;
        while t < t1 {
            let grouped = t >= ramp_end && t + G <= t1;
            let g = if grouped { G } else { 1 };
            if grouped {
                let z: [f64; G] = std::array::from_fn(|i| z_at(t + i));
                step_dyn::<C, G, false>(&k, &mut ring, state, t, d, z, z0_prev);
                z0_prev = z[G - 1];
            } else {
                let z = [z_at(t)];
                if t < ramp_end {
                    step_dyn::<C, 1, true>(&k, &mut ring, state, t, d, z, z0_prev);
                } else {
                    step_dyn::<C, 1, false>(&k, &mut ring, state, t, d, z, z0_prev);
                }
                z0_prev = z[0];
            }
            for s in t..t + g {
                if s >= lag {
                    output[s - lag - o0] = ring[s & (RING - 1)].0[last];
                }
            }
            t += g;
        }
        self.ring = ring;
        self.z0_prev = z0_prev;
    }
}

/// The steps [`WavefrontDyn`] takes together at skew d: step t + g reads
/// ring rows t + g - d and t + g - d - 1, so a group of G steps may read
/// only rows written before it (G <= d), and no row it writes may share a
/// ring slot with one it reads (t + g and t + g' - d - 1 differ mod RING
/// for g, g' < G: d + G < RING). At most 3: past that the saved loads no
/// longer pay for the registers.
fn group_size(d: usize) -> usize {
    d.min(3).min(RING - 1 - d).max(1)
}

/// The per-pass constants [`step_dyn`] reads.
struct Consts<'a> {
    coef: &'a [[Lanes; 8]],
    weights: &'a [f64],
    vweights: &'a [f64],
    kb: f64,
}

/// The 8 entries of a step in the kernel's lane-major order (phi00, phi01,
/// phi10, phi11, bp0, bp1, bc0, bc1).
fn lane_entries(step: &ModeStep) -> [f64; 8] {
    [
        step.phi[0][0],
        step.phi[0][1],
        step.phi[1][0],
        step.phi[1][1],
        step.b_prev[0],
        step.b_prev[1],
        step.b_cur[0],
        step.b_cur[1],
    ]
}

/// One mode's step of eq (1) in every lane of a chunk: the fused
/// multiply-adds of [`ModeStep::advance`] in its order, on the lanes'
/// inputs `up` (previous point) and `uc` (current point). `j0` is the
/// grid point of the chunk's lane 0 (lane l is at j0 - d l); with `RAMP`
/// the lanes at points j < 1 are held at rest.
#[inline(always)]
fn advance_lanes<const RAMP: bool>(
    q: &[Lanes; 8],
    y: &mut Lanes,
    v: &mut Lanes,
    up: &Lanes,
    uc: &Lanes,
    j0: isize,
    d: usize,
) {
    for l in 0..W {
        let yn = q[0][l].mul_add(
            y[l],
            q[1][l].mul_add(v[l], q[4][l].mul_add(up[l], q[6][l] * uc[l])),
        );
        let vn = q[2][l].mul_add(
            y[l],
            q[3][l].mul_add(v[l], q[5][l].mul_add(up[l], q[7][l] * uc[l])),
        );
        let (yn, vn) = if RAMP && (j0 - (d * l) as isize) < 1 {
            (0.0, 0.0)
        } else {
            (yn, vn)
        };
        y[l] = yn;
        v[l] = vn;
    }
}

/// The lanes of chunk `c` of a ring row shifted by one lane (lane 0 gets
/// the previous chunk's last lane, or `lane0` for chunk 0).
#[inline(always)]
fn shifted_chunk(row: &Row, c: usize, lane0: f64) -> Lanes {
    let mut src = [0.0; W];
    src.copy_from_slice(&row.0[c * W..c * W + W]);
    let carry = if c == 0 { lane0 } else { row.0[c * W - 1] };
    std::array::from_fn(|l| if l == 0 { carry } else { src[l - 1] })
}

/// G consecutive wavefront steps t .. t + G of [`WavefrontDyn`]: [`step`]
/// with the mode loop bound at run time, the velocity term w'_i v_i added
/// after w_i y_i where w'_i != 0 (as the reference's bracket), and each
/// mode's coefficients and state read once for the G steps. Every lane
/// does the operations of one step after the other in the reference's
/// order, so the grouping changes no bit. `z` holds the block input at
/// steps t .. t + G, `z0_prev` at step t - 1.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn step_dyn<const C: usize, const G: usize, const RAMP: bool>(
    k: &Consts<'_>,
    ring: &mut [Row; RING],
    state: &mut [[Lanes; 2]],
    t: usize,
    d: usize,
    z: [f64; G],
    z0_prev: f64,
) {
    let row = |s: usize| (s + RING - d) & (RING - 1);
    let m = k.weights.len();
    for c in 0..C {
        let uc: [Lanes; G] = std::array::from_fn(|g| shifted_chunk(&ring[row(t + g)], c, z[g]));
        let u0 = shifted_chunk(&ring[(t + RING - d - 1) & (RING - 1)], c, z0_prev);
        let up: [Lanes; G] = std::array::from_fn(|g| if g == 0 { u0 } else { uc[g - 1] });
        let mut s = uc;
        let coef = &k.coef[c * m..c * m + m];
        let st = &mut state[c * m..c * m + m];
        for i in 0..m {
            let q = &coef[i];
            let [y0, v0] = st[i];
            let (mut y, mut v) = (y0, v0);
            for g in 0..G {
                let j0 = (t + g) as isize - (d * c * W) as isize;
                advance_lanes::<RAMP>(q, &mut y, &mut v, &up[g], &uc[g], j0, d);
                for l in 0..W {
                    s[g][l] = k.weights[i].mul_add(y[l], s[g][l]);
                }
                let wv = k.vweights[i];
                if wv != 0.0 {
                    for l in 0..W {
                        s[g][l] = wv.mul_add(v[l], s[g][l]);
                    }
                }
            }
            st[i] = [y, v];
        }
        for g in 0..G {
            let out = &mut ring[(t + g) & (RING - 1)].0[c * W..c * W + W];
            for l in 0..W {
                out[l] = k.kb.mul_add(s[g][l], uc[g][l]);
            }
        }
    }
}

/// What the two wavefronts ([`Wavefront`], [`WavefrontDyn`]) give the
/// dispatch: their sizes and instruction set, and their loop over steps.
trait Steps: Send {
    /// (N grid points, skew d, index of the last active lane).
    fn shape(&self) -> (usize, usize, usize);
    fn isa(&self) -> Isa;
    /// The loop over steps (see [`WavefrontRun::run`]), inlined into the
    /// copy compiled for each instruction set.
    fn steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]);
    /// [`Steps::steps`] on AVX2 (inlined into [`run_avx2`]); by default
    /// the same loop.
    #[inline(always)]
    fn steps_avx2(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        self.steps(t0, t1, input, output)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn run_avx512<S: Steps>(wf: &mut S, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
    wf.steps(t0, t1, input, output)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<S: Steps>(wf: &mut S, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
    wf.steps_avx2(t0, t1, input, output)
}

impl<S: Steps> WavefrontRun for S {
    fn t_end(&self) -> usize {
        let (n, d, last) = self.shape();
        n + d * last
    }

    fn lag(&self) -> usize {
        let (_, d, last) = self.shape();
        d * last
    }

    fn run(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        match self.isa().0 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: an `Isa` is built only after the run-time check that
            // the CPU supports avx512f and fma (`Isa::for_choice`).
            IsaKind::Avx512 => unsafe { run_avx512(self, t0, t1, input, output) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, for avx2 and fma.
            IsaKind::Avx2 => unsafe { run_avx2(self, t0, t1, input, output) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("no SIMD instruction set is available off x86_64"),
        }
    }
}

impl<const M: usize, const C: usize> Steps for Wavefront<M, C> {
    fn shape(&self) -> (usize, usize, usize) {
        (self.n, self.d, self.last)
    }

    fn isa(&self) -> Isa {
        self.isa
    }

    #[inline(always)]
    fn steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        self.run_steps(t0, t1, input, output)
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn steps_avx2(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        // SAFETY: called only from `run_avx2`, reached only with an `Isa`
        // checked for avx2 and fma.
        unsafe { self.run_steps_avx2(t0, t1, input, output) }
    }
}

impl<const C: usize> Steps for WavefrontDyn<C> {
    fn shape(&self) -> (usize, usize, usize) {
        (self.n, self.d, self.last)
    }

    fn isa(&self) -> Isa {
        self.isa
    }

    #[inline(always)]
    fn steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        self.run_steps(t0, t1, input, output)
    }
}
