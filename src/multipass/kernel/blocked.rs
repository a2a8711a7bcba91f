//! The AVX2 wavefront of the modal kernel ([`super::Wavefront`], 1-4 modes)
//! past its ramp, chunk-major over blocks of steps: for a block of
//! [`BLOCK`] steps chunk 0 (lanes 0-7) runs every step, then chunk 1, and
//! so on, so that one chunk's state (y_i, v_i of eq (1) for its 8 lanes and
//! M modes: 4 M registers of 4 doubles) stays in registers over the whole
//! block instead of being loaded and stored at every step.
//!
//! Lane l of chunk c reads, at step t, lane l - 1's output of steps t - d
//! and t - d - 1 (m). Lanes 1-7 read their own chunk's outputs from the
//! ring (the chunk has run up to t - 1 there); lane 0 reads chunk c - 1's
//! lane 7, which ran the whole block already, so chunk c - 1 leaves those
//! values in a carry buffer (`K`): K_c at step t is chunk c - 1's lane 7 at
//! step t - d, and K_0 at step t is the block input u_t (0 past the track's
//! end). Every lane does the fused multiply-adds of eq (1) and eq (4) in
//! the order of [`super::step`] (and so of
//! [`crate::pass::time_domain::ModeStep::advance`]): the same bits, only
//! the order of independent lanes changes. At the end of a block the ring
//! holds each chunk's last 8 rows, as the step-by-step loop leaves it.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use super::{Lanes, RING, Row, W};

/// Steps per block: the carry buffers (2 x (BLOCK + 8) doubles) stay in
/// the L1 cache, and the state's load and store per block are negligible.
pub(super) const BLOCK: usize = 256;
/// Length of a carry buffer: index i holds step t0 - 1 + i of the block
/// starting at step t0 (written up to BLOCK + d, read up to BLOCK).
pub(super) const KLEN: usize = BLOCK + RING;

/// The constants and ring of one chunk during a block.
pub(super) struct Chunk<'a, const M: usize> {
    /// Lane-major coefficients of the chunk (see [`super::Wavefront`]).
    pub coef: &'a [[Lanes; 8]; M],
    /// The state (y, v) of the chunk's 8 lanes per mode (m).
    pub state: &'a mut [[Lanes; 2]; M],
    /// Output weights w_i (dimensionless).
    pub weights: &'a [f64; M],
    /// Wear gain K_b (dimensionless).
    pub kb: f64,
    /// Index of the chunk's first lane in a ring row (8 c).
    pub base: usize,
    /// Skew d (grid points).
    pub d: usize,
}

/// Where the last chunk writes the output profile: point t - lag of lane
/// `lane` (of the chunk), at `buf[t - lag - o0]`, for t >= lag.
pub(super) struct Out<'a> {
    pub buf: &'a mut [f64],
    pub lag: usize,
    pub o0: usize,
    pub lane: usize,
}

/// The carry buffer of chunk 0 for steps [t0, t1): u at steps t0 - 1 ..
/// t1 - 1 (`z0_prev`, then `input[t - i0]` for t < n, else 0; m).
pub(super) fn input_carry(
    input: &[f64],
    i0: usize,
    n: usize,
    t0: usize,
    t1: usize,
    z0_prev: f64,
) -> [f64; KLEN] {
    let mut k = [0.0; KLEN];
    k[0] = z0_prev;
    for (i, t) in (t0..t1).enumerate() {
        k[i + 1] = if t < n { input[t - i0] } else { 0.0 };
    }
    k
}

/// The carry buffer chunk `c + 1` reads, prefilled before chunk c runs the
/// block [t0, ..): entries 0..=d are chunk c's lane 7 at steps t0 - 1 - d
/// .. t0 - 1, still in the ring (t0 > d + 1 past the ramp).
pub(super) fn ring_carry(ring: &[Row; RING], lane7: usize, t0: usize, d: usize) -> [f64; KLEN] {
    let mut k = [0.0; KLEN];
    for (i, slot) in k.iter_mut().enumerate().take(d + 1) {
        *slot = ring[(t0 - 1 + i - d) & (RING - 1)].0[lane7];
    }
    k
}

/// Lanes (k, a_0 .. a_6) of the 8 lanes (lo = a_0..a_3, hi = a_4..a_7):
/// the chunk's outputs shifted up by one lane, `k` entering lane 0.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn shifted(lo: __m256d, hi: __m256d, k: f64) -> (__m256d, __m256d) {
    // (a3, a0, a1, a2) and (a7, a4, a5, a6).
    let tlo = _mm256_permute4x64_pd::<0x93>(lo);
    let thi = _mm256_permute4x64_pd::<0x93>(hi);
    (
        _mm256_blend_pd::<1>(tlo, _mm256_set1_pd(k)),
        _mm256_blend_pd::<1>(thi, tlo),
    )
}

/// The two halves of a ring row's chunk at `base` (aligned loads: rows are
/// 64-byte aligned and `base` a multiple of 8).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn load_row(row: &Row, base: usize) -> (__m256d, __m256d) {
    let p = row.0[base..base + W].as_ptr();
    // SAFETY: p points at 8 doubles of the row, 32-byte aligned (row align
    // 64, base a multiple of 8).
    unsafe { (_mm256_load_pd(p), _mm256_load_pd(p.add(4))) }
}

/// Half `h` (lanes 4 h .. 4 h + 3) of a coefficient's 8 lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn half(q: &Lanes, h: usize) -> __m256d {
    let s = &q[4 * h..4 * h + 4];
    // SAFETY: s holds 4 doubles (unaligned load).
    unsafe { _mm256_loadu_pd(s.as_ptr()) }
}

/// Chunk `ch` runs steps [t0, t1) (all past the ramp): eq (1) for each mode
/// and eq (4), per lane, in the order of [`super::step`]. `kin` is its carry
/// buffer (index t - t0 + 1: lane 0's input at step t), `kout` the next
/// chunk's (chunk lane 7 at step t goes to index t - t0 + 1 + d), `out` the
/// output of the last chunk.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) fn run_chunk<const M: usize>(
    ch: Chunk<'_, M>,
    ring: &mut [Row; RING],
    (t0, t1): (usize, usize),
    kin: &[f64; KLEN],
    kout: &mut [f64; KLEN],
    mut out: Option<Out<'_>>,
) {
    let (base, d) = (ch.base, ch.d);
    let mut y = [[_mm256_setzero_pd(); 2]; M];
    let mut v = [[_mm256_setzero_pd(); 2]; M];
    for i in 0..M {
        for h in 0..2 {
            y[i][h] = half(&ch.state[i][0], h);
            v[i][h] = half(&ch.state[i][1], h);
        }
    }
    let kb = _mm256_set1_pd(ch.kb);
    let (lo, hi) = load_row(&ring[(t0 + RING - d - 1) & (RING - 1)], base);
    let mut up = shifted(lo, hi, kin[0]);
    for t in t0..t1 {
        let (lo, hi) = load_row(&ring[(t + RING - d) & (RING - 1)], base);
        let uc = shifted(lo, hi, kin[t - t0 + 1]);
        let (mut s0, mut s1) = uc;
        for i in 0..M {
            let q = &ch.coef[i];
            for h in 0..2 {
                let (u, p) = if h == 0 { (uc.0, up.0) } else { (uc.1, up.1) };
                let yi = _mm256_fmadd_pd(half(&q[4], h), p, _mm256_mul_pd(half(&q[6], h), u));
                let yi = _mm256_fmadd_pd(half(&q[1], h), v[i][h], yi);
                let yn = _mm256_fmadd_pd(half(&q[0], h), y[i][h], yi);
                let vi = _mm256_fmadd_pd(half(&q[5], h), p, _mm256_mul_pd(half(&q[7], h), u));
                let vi = _mm256_fmadd_pd(half(&q[3], h), v[i][h], vi);
                v[i][h] = _mm256_fmadd_pd(half(&q[2], h), y[i][h], vi);
                y[i][h] = yn;
            }
            let w = _mm256_set1_pd(ch.weights[i]);
            s0 = _mm256_fmadd_pd(w, y[i][0], s0);
            s1 = _mm256_fmadd_pd(w, y[i][1], s1);
        }
        let z0 = _mm256_fmadd_pd(kb, s0, uc.0);
        let z1 = _mm256_fmadd_pd(kb, s1, uc.1);
        let row = &mut ring[t & (RING - 1)].0[base..base + W];
        // SAFETY: row holds 8 doubles, 32-byte aligned (as in load_row).
        unsafe {
            _mm256_store_pd(row.as_mut_ptr(), z0);
            _mm256_store_pd(row.as_mut_ptr().add(4), z1);
        }
        kout[t - t0 + 1 + d] = row[W - 1];
        if let Some(o) = out.as_mut()
            && t >= o.lag
        {
            o.buf[t - o.lag - o.o0] = row[o.lane];
        }
        up = uc;
    }
    for i in 0..M {
        for h in 0..2 {
            // SAFETY: each half is 4 doubles of the state (unaligned store).
            unsafe {
                _mm256_storeu_pd(ch.state[i][0][4 * h..].as_mut_ptr(), y[i][h]);
                _mm256_storeu_pd(ch.state[i][1][4 * h..].as_mut_ptr(), v[i][h]);
            }
        }
    }
}
