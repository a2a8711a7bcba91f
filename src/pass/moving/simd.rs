//! The moving pass's sweeps over the modes that each wheel adds (eq
//! (MW8), (MW18)), written twice: in AVX2 registers (x86_64, where the
//! CPU has it) and as plain loops. Both do the same multiplications and
//! additions in the same order, with no fused multiply-add, so they give
//! the same bits. The pass takes the AVX2 form unless told not to
//! ([`super::MovingPass::with_vector_sweeps`]); the tests run both.
//!
//! Each sum over the modes runs in four interleaved partial sums (mode k
//! into sum k mod 4, in the order of k), then the remainder's modes in
//! order: ((s0 + s1) + (s2 + s3)) + tail. An AVX2 register holds the four
//! partial sums.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Whether this CPU has AVX2 (the vector sweeps' instruction set).
pub(super) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The real modes' values under one wheel and their free response there
/// (eq (MW8)): phi[k] = ((c0 N0 + c1 N1) + c2 N2) + c3 N3 for every mode
/// k (`c` the wheel's element coefficients c_kd, `nd` its shape functions
/// N_d), and returns sum_k phi[k] free[k]. `avx2`: the AVX2 form (the
/// caller checked [`available`]). Every slice has at least `free.len()`
/// values.
#[inline(always)]
pub(super) fn shapes_dot(
    avx2: bool,
    c: &[Vec<f64>; 4],
    nd: [f64; 4],
    free: &[f64],
    phi: &mut [f64],
) -> f64 {
    let n = free.len();
    let c = [&c[0][..n], &c[1][..n], &c[2][..n], &c[3][..n]];
    let phi = &mut phi[..n];
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: the caller checked that the CPU has AVX2; every slice
        // has n values (sliced just above).
        return unsafe { shapes_dot_avx2(c, nd, free, phi) };
    }
    let _ = avx2;
    let whole = n - n % 4;
    let value = |k: usize| c[0][k] * nd[0] + c[1][k] * nd[1] + c[2][k] * nd[2] + c[3][k] * nd[3];
    let mut acc = [0.0; 4];
    for k0 in (0..whole).step_by(4) {
        for i in 0..4 {
            let v = value(k0 + i);
            phi[k0 + i] = v;
            acc[i] += v * free[k0 + i];
        }
    }
    finish(acc, shapes_tail(c, nd, free, phi, whole))
}

/// The remainder of [`shapes_dot`]: modes `whole..`, summed in order.
#[inline(always)]
fn shapes_tail(c: [&[f64]; 4], nd: [f64; 4], free: &[f64], phi: &mut [f64], whole: usize) -> f64 {
    let mut tail = 0.0;
    for k in whole..free.len() {
        let v = c[0][k] * nd[0] + c[1][k] * nd[1] + c[2][k] * nd[2] + c[3][k] * nd[3];
        phi[k] = v;
        tail += v * free[k];
    }
    tail
}

/// ((s0 + s1) + (s2 + s3)) + tail.
#[inline(always)]
pub(super) fn finish(acc: [f64; 4], tail: f64) -> f64 {
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn shapes_dot_avx2(c: [&[f64]; 4], nd: [f64; 4], free: &[f64], phi: &mut [f64]) -> f64 {
    let n = free.len();
    let whole = n - n % 4;
    let w = nd.map(|v| _mm256_set1_pd(v));
    let mut acc = _mm256_setzero_pd();
    for k in (0..whole).step_by(4) {
        // SAFETY: k + 4 <= whole <= n, the length of every slice.
        unsafe {
            let v = _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_add_pd(
                        _mm256_mul_pd(_mm256_loadu_pd(c[0].as_ptr().add(k)), w[0]),
                        _mm256_mul_pd(_mm256_loadu_pd(c[1].as_ptr().add(k)), w[1]),
                    ),
                    _mm256_mul_pd(_mm256_loadu_pd(c[2].as_ptr().add(k)), w[2]),
                ),
                _mm256_mul_pd(_mm256_loadu_pd(c[3].as_ptr().add(k)), w[3]),
            );
            _mm256_storeu_pd(phi.as_mut_ptr().add(k), v);
            acc = _mm256_add_pd(acc, _mm256_mul_pd(v, _mm256_loadu_pd(free.as_ptr().add(k))));
        }
    }
    finish(lanes(acc), shapes_tail(c, nd, free, phi, whole))
}

/// A register's four values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn lanes(v: __m256d) -> [f64; 4] {
    let mut out = [0.0; 4];
    // SAFETY: `out` has four values.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
    out
}

/// out[k] = ((rows[0][k] f[0] + rows[1][k] f[1]) + ...) for every k < out.len():
/// the modes' force from the wheels' values and forces (eq (MW7)). Every
/// row has at least `out.len()` values, and there is one per force.
#[inline(always)]
pub(super) fn combine(avx2: bool, rows: &[Vec<f64>], f: &[f64], out: &mut [f64]) {
    let n = out.len();
    assert!(rows.len() == f.len() && rows.iter().all(|r| r.len() >= n) && !f.is_empty());
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: the caller checked that the CPU has AVX2; every row has
        // n values (asserted just above).
        return unsafe { combine_avx2(rows, f, out) };
    }
    let _ = avx2;
    for (k, o) in out.iter_mut().enumerate() {
        *o = rows[0][k] * f[0];
    }
    for (row, &fa) in rows[1..].iter().zip(&f[1..]) {
        for (o, &r) in out.iter_mut().zip(row) {
            *o += r * fa;
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn combine_avx2(rows: &[Vec<f64>], f: &[f64], out: &mut [f64]) {
    let n = out.len();
    let whole = n - n % 4;
    for k in (0..whole).step_by(4) {
        // SAFETY: k + 4 <= n, the least length of every row and of out.
        unsafe {
            let mut s = _mm256_mul_pd(
                _mm256_loadu_pd(rows[0].as_ptr().add(k)),
                _mm256_set1_pd(f[0]),
            );
            for (row, &fa) in rows[1..].iter().zip(&f[1..]) {
                let r = _mm256_loadu_pd(row.as_ptr().add(k));
                s = _mm256_add_pd(s, _mm256_mul_pd(r, _mm256_set1_pd(fa)));
            }
            _mm256_storeu_pd(out.as_mut_ptr().add(k), s);
        }
    }
    for k in whole..n {
        let mut s = rows[0][k] * f[0];
        for (row, &fa) in rows[1..].iter().zip(&f[1..]) {
            s += row[k] * fa;
        }
        out[k] = s;
    }
}

/// The most wheels [`end_and_free`] takes (one register of partial sums
/// each; a train with more runs `end` then `free`).
pub(super) const FUSED_WHEELS: usize = 8;

/// The modes of a chunk of [`end_and_free`] (a multiple of four): its
/// state, coefficients and values stay in the L1 cache between the
/// chunk's sweeps.
const CHUNK: usize = 32;

/// The real modes' step end and the next step's free response in one
/// sweep (eq (MW7), (MW8)), AVX2 only (the caller checked [`available`];
/// `f` has one force per wheel, at most [`FUSED_WHEELS`]): per mode k,
/// the end force fc = sum_a phi_a[k] F_a (as [`combine`]), y = free +
/// bc0 fc and v = vpart + bc1 fc (eq (MW7)'s end, `RealModes::modes_end`),
/// then the next step's free = (p00 y + p01 v) + bp0 fc and vpart =
/// (p10 y + p11 v) + bp1 fc (`RealModes::free_and_shapes`), each wheel's
/// new phi_a[k] and its sum u[a] = sum_k phi_a[k] free[k] (as
/// [`shapes_dot`]).
/// The operations and their order are those of the three, so the bits.
pub(super) fn end_and_free(
    c: &super::Columns,
    (free, vpart): (&mut [f64], &mut [f64]),
    local: &[super::LocalShapes],
    phi: &mut [Vec<f64>],
    f: &[f64],
    u: &mut [f64],
) {
    let n = free.len();
    assert!(vpart.len() == n && c.p00.len() >= n && c.bc1.len() >= n);
    assert!(local.len() == f.len() && phi.len() == f.len() && u.len() == f.len());
    assert!(phi.iter().all(|p| p.len() >= n));
    assert!((local.iter()).all(|l| l.coefficients.iter().all(|c| c.len() >= n)));
    // The interleaved blocks of the whole registers' modes (`Fused::run`).
    let whole = n - n % 4;
    assert!(c.blocks.len() >= BLOCK_FIELDS * whole);
    assert!(local.iter().all(|l| l.blocks.len() >= 4 * whole));
    assert!(available() && (1..=FUSED_WHEELS).contains(&f.len()));
    #[cfg(target_arch = "x86_64")]
    {
        let s = Fused {
            c,
            free,
            vpart,
            local,
            phi,
            f,
            u,
        };
        // SAFETY: the CPU has AVX2 and every slice has n values (asserted
        // above).
        unsafe {
            match f.len() {
                1 => s.run::<1>(),
                2 => s.run::<2>(),
                3 => s.run::<3>(),
                4 => s.run::<4>(),
                5 => s.run::<5>(),
                6 => s.run::<6>(),
                7 => s.run::<7>(),
                _ => s.run::<8>(),
            }
        }
    }
}

/// What [`end_and_free`] reads and writes.
#[cfg(target_arch = "x86_64")]
struct Fused<'a> {
    c: &'a super::Columns,
    free: &'a mut [f64],
    vpart: &'a mut [f64],
    local: &'a [super::LocalShapes],
    phi: &'a mut [Vec<f64>],
    f: &'a [f64],
    u: &'a mut [f64],
}

#[cfg(target_arch = "x86_64")]
impl Fused<'_> {
    /// [`end_and_free`] for `W` wheels. One wheel in one sweep over the
    /// modes; more in chunks of [`CHUNK`] modes, the modes' state of a
    /// chunk first, then each wheel's values and sum over it (its shape
    /// functions in registers across the chunk, which would spill in one
    /// sweep). Each wheel's partial sums take the modes in the same order
    /// either way, so the bits. Every pointer is a local here (none is
    /// reloaded from memory after the stores, which the compiler could
    /// not tell apart from them).
    #[target_feature(enable = "avx2")]
    fn run<const W: usize>(mut self) {
        let n = self.free.len();
        let whole = n - n % 4;
        let mut acc = [_mm256_setzero_pd(); W];
        let fa: [__m256d; W] = std::array::from_fn(|a| _mm256_set1_pd(self.f[a]));
        let wheels: [Wheel; W] =
            std::array::from_fn(|a| Wheel::of(&self.local[a], &mut self.phi[a]));
        let m = Modes {
            cols: self.c.blocks.as_ptr(),
            free: self.free.as_mut_ptr(),
            vpart: self.vpart.as_mut_ptr(),
        };
        let phi: [*const f64; W] = std::array::from_fn(|a| wheels[a].phi.cast_const());
        if W == 1 {
            let mut s = acc[0];
            for k in (0..whole).step_by(4) {
                // SAFETY: k + 4 <= whole <= n, the least length of every
                // slice (asserted by `end_and_free`; the blocks hold
                // whole / 4 blocks); the wheel's values and the free
                // response are distinct vectors.
                unsafe {
                    m.block(k, &phi, &fa);
                    wheels[0].block(k, m.free, &mut s);
                }
            }
            acc[0] = s;
        }
        for k0 in (0..whole).step_by(CHUNK).filter(|_| W > 1) {
            let k1 = (k0 + CHUNK).min(whole);
            for k in (k0..k1).step_by(4) {
                // SAFETY: as above.
                unsafe { m.block(k, &phi, &fa) };
            }
            for (w, acc) in wheels.iter().zip(&mut acc) {
                let mut s = *acc;
                for k in (k0..k1).step_by(4) {
                    // SAFETY: as above.
                    unsafe { w.block(k, m.free, &mut s) };
                }
                *acc = s;
            }
        }
        let tails = self.tail::<W>(whole);
        for a in 0..W {
            self.u[a] = finish(lanes(acc[a]), tails[a]);
        }
    }

    /// The modes `whole..` of [`Fused::run`], one at a time, then each
    /// wheel's sum over them ([`shapes_tail`], in order).
    #[inline(always)]
    fn tail<const W: usize>(&mut self, whole: usize) -> [f64; W] {
        let c = self.c;
        for k in whole..self.free.len() {
            let mut fc = self.phi[0][k] * self.f[0];
            for a in 1..W {
                fc += self.phi[a][k] * self.f[a];
            }
            let y = self.free[k] + c.bc0[k] * fc;
            let v = self.vpart[k] + c.bc1[k] * fc;
            self.free[k] = c.p00[k] * y + c.p01[k] * v + c.bp0[k] * fc;
            self.vpart[k] = c.p10[k] * y + c.p11[k] * v + c.bp1[k] * fc;
        }
        let n = self.free.len();
        std::array::from_fn(|a| {
            let (cf, nd) = (&self.local[a].coefficients, self.local[a].n);
            let cf = [&cf[0][..n], &cf[1][..n], &cf[2][..n], &cf[3][..n]];
            shapes_tail(cf, nd, self.free, &mut self.phi[a][..n], whole)
        })
    }
}

/// The doubles a block of four real modes holds in
/// `Columns::blocks`: eight coefficients, four lanes each.
pub(super) const BLOCK_FIELDS: usize = 8;

/// The modes' pointers in [`Fused::run`]: their interleaved coefficients
/// and their free response and vpart.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Modes {
    cols: *const f64,
    free: *mut f64,
    vpart: *mut f64,
}

#[cfg(target_arch = "x86_64")]
impl Modes {
    /// Modes k..k + 4 at the step's end and their free response and vpart
    /// at the next step: fc = sum_a phi_a F_a, y = free + bc0 fc, v =
    /// vpart + bc1 fc, free = (p00 y + p01 v) + bp0 fc, vpart = (p10 y +
    /// p11 v) + bp1 fc. Safety: k + 4 <= every slice's length, k a
    /// multiple of 4 and block k / 4 among the interleaved ones.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn block<const W: usize>(self, k: usize, phi: &[*const f64; W], fa: &[__m256d; W]) {
        // SAFETY: the caller's.
        unsafe {
            let col = |i: usize| _mm256_loadu_pd(self.cols.add(BLOCK_FIELDS * k + 4 * i));
            let mut fc = _mm256_mul_pd(_mm256_loadu_pd(phi[0].add(k)), fa[0]);
            for a in 1..W {
                fc = _mm256_add_pd(fc, _mm256_mul_pd(_mm256_loadu_pd(phi[a].add(k)), fa[a]));
            }
            let y = _mm256_add_pd(_mm256_loadu_pd(self.free.add(k)), _mm256_mul_pd(col(0), fc));
            let v = _mm256_add_pd(
                _mm256_loadu_pd(self.vpart.add(k)),
                _mm256_mul_pd(col(1), fc),
            );
            let row = |a: __m256d, b: __m256d, f: __m256d| {
                _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(a, y), _mm256_mul_pd(b, v)),
                    _mm256_mul_pd(f, fc),
                )
            };
            _mm256_storeu_pd(self.vpart.add(k), row(col(5), col(6), col(7)));
            _mm256_storeu_pd(self.free.add(k), row(col(2), col(3), col(4)));
        }
    }
}

/// One wheel's pointers in [`Fused::run`]: its element's coefficients,
/// its shape functions (splatted) and its values of the modes.
#[cfg(target_arch = "x86_64")]
struct Wheel {
    coef: *const f64,
    nd: [__m256d; 4],
    phi: *mut f64,
}

#[cfg(target_arch = "x86_64")]
impl Wheel {
    #[target_feature(enable = "avx2")]
    #[inline]
    fn of(local: &super::LocalShapes, phi: &mut [f64]) -> Wheel {
        Wheel {
            coef: local.blocks.as_ptr(),
            nd: local.n.map(|v| _mm256_set1_pd(v)),
            phi: phi.as_mut_ptr(),
        }
    }

    /// The wheel's values of modes k..k + 4, phi = ((c0 N0 + c1 N1) + c2
    /// N2) + c3 N3, stored, and their products with the free response
    /// `free` added to the partial sums `acc`. Safety: k + 4 <= the
    /// length of every vector, k a multiple of 4 and block k / 4 among
    /// the interleaved coefficients.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn block(&self, k: usize, free: *const f64, acc: &mut __m256d) {
        // SAFETY: the caller's.
        unsafe {
            let cd =
                |d: usize| _mm256_mul_pd(_mm256_loadu_pd(self.coef.add(4 * k + 4 * d)), self.nd[d]);
            let p = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(cd(0), cd(1)), cd(2)), cd(3));
            _mm256_storeu_pd(self.phi.add(k), p);
            *acc = _mm256_add_pd(*acc, _mm256_mul_pd(p, _mm256_loadu_pd(free.add(k))));
        }
    }
}

/// The values a block of four complex modes holds per lane, in this order
/// (each four DOFs d = 0..4 of the wheel's element): Re o_d, Im o_d, Re
/// i_d, Im i_d ([`super::complex`]'s output and input coefficients).
pub(super) const FIELDS: usize = 16;

/// The doubles of one block: [`FIELDS`] times four lanes.
pub(super) const BLOCK: usize = 4 * FIELDS;

/// Where field `field` of complex mode `k` lies in a wheel's blocks.
#[inline(always)]
pub(super) fn slot(field: usize, k: usize) -> usize {
    BLOCK * (k / 4) + 4 * field + k % 4
}

/// One wheel's sweep over a causal ring's complex modes (eq (MW18)):
/// per mode k, o = sum_d o_kd N_d and i = sum_d i_kd N_d (each sum
/// ((d0 + d1) + d2) + d3, real and imaginary parts apart, `coef` in the
/// blocks of [`slot`]), i into (`iv_re`, `iv_im`), and returns sum_k
/// Re(o_k s_k), each term Re o Re s - Im o Im s.
#[inline(always)]
pub(super) fn complex_sweep(
    avx2: bool,
    coef: &[f64],
    nd: [f64; 4],
    s: (&[f64], &[f64]),
    iv: (&mut [f64], &mut [f64]),
) -> f64 {
    let n = s.0.len();
    assert!(s.1.len() == n && iv.0.len() >= n && iv.1.len() >= n);
    assert!(coef.len() >= BLOCK * n.div_ceil(4));
    let iv = (&mut iv.0[..n], &mut iv.1[..n]);
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: the caller checked that the CPU has AVX2; the lengths
        // are asserted just above.
        return unsafe { complex_sweep_avx2(coef, nd, s, iv) };
    }
    let _ = avx2;
    let whole = n - n % 4;
    let mut acc = [0.0; 4];
    for k0 in (0..whole).step_by(4) {
        for q in 0..4 {
            acc[q] += complex_mode(coef, nd, s, (&mut *iv.0, &mut *iv.1), k0 + q);
        }
    }
    finish(acc, complex_tail(coef, nd, s, iv, whole))
}

/// Mode k of [`complex_sweep`]: its i into `iv`, Re(o_k s_k) returned.
#[inline(always)]
fn complex_mode(
    coef: &[f64],
    nd: [f64; 4],
    s: (&[f64], &[f64]),
    iv: (&mut [f64], &mut [f64]),
    k: usize,
) -> f64 {
    let sum = |field: usize| {
        let c = |d: usize| coef[slot(field + d, k)];
        c(0) * nd[0] + c(1) * nd[1] + c(2) * nd[2] + c(3) * nd[3]
    };
    let (or, oi) = (sum(0), sum(4));
    iv.0[k] = sum(8);
    iv.1[k] = sum(12);
    or * s.0[k] - oi * s.1[k]
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn complex_sweep_avx2(
    coef: &[f64],
    nd: [f64; 4],
    s: (&[f64], &[f64]),
    iv: (&mut [f64], &mut [f64]),
) -> f64 {
    let n = s.0.len();
    let whole = n - n % 4;
    let mut acc = _mm256_setzero_pd();
    // SAFETY: the blocks of all n modes lie within `coef` and every slice
    // has n values (asserted by `complex_sweep`).
    unsafe {
        complex_blocks(
            coef,
            nd,
            s,
            (iv.0.as_mut_ptr(), iv.1.as_mut_ptr()),
            0..whole,
            &mut acc,
        )
    };
    finish(lanes(acc), complex_tail(coef, nd, s, iv, whole))
}

/// The modes `k` (whole registers: a multiple of four, the blocks of
/// [`slot`]) of [`complex_sweep`], their products added to the partial
/// sums `acc`. Safety: the CPU has AVX2; the blocks of the modes lie
/// within `coef`, and `s` and `iv` hold k.end values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn complex_blocks(
    coef: &[f64],
    nd: [f64; 4],
    s: (&[f64], &[f64]),
    iv: (*mut f64, *mut f64),
    k: std::ops::Range<usize>,
    acc: &mut __m256d,
) {
    let w = nd.map(|v| _mm256_set1_pd(v));
    let mut a = *acc;
    for k in k.step_by(4) {
        // SAFETY: the caller's.
        unsafe {
            let b = coef.as_ptr().add(BLOCK * (k / 4));
            let sum = |field: usize| {
                let c = |d: usize| _mm256_loadu_pd(b.add(4 * (field + d)));
                _mm256_add_pd(
                    _mm256_add_pd(
                        _mm256_add_pd(_mm256_mul_pd(c(0), w[0]), _mm256_mul_pd(c(1), w[1])),
                        _mm256_mul_pd(c(2), w[2]),
                    ),
                    _mm256_mul_pd(c(3), w[3]),
                )
            };
            let (or, oi) = (sum(0), sum(4));
            _mm256_storeu_pd(iv.0.add(k), sum(8));
            _mm256_storeu_pd(iv.1.add(k), sum(12));
            let sr = _mm256_loadu_pd(s.0.as_ptr().add(k));
            let si = _mm256_loadu_pd(s.1.as_ptr().add(k));
            a = _mm256_add_pd(
                a,
                _mm256_sub_pd(_mm256_mul_pd(or, sr), _mm256_mul_pd(oi, si)),
            );
        }
    }
    *acc = a;
}

/// The remainder of [`complex_sweep`]: modes `whole..`, summed in order.
#[inline(always)]
pub(super) fn complex_tail(
    coef: &[f64],
    nd: [f64; 4],
    s: (&[f64], &[f64]),
    iv: (&mut [f64], &mut [f64]),
    whole: usize,
) -> f64 {
    let mut tail = 0.0;
    for k in whole..s.0.len() {
        tail += complex_mode(coef, nd, s, (&mut *iv.0, &mut *iv.1), k);
    }
    tail
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of every size and sign (a fixed sequence).
    fn values(n: usize, seed: u64) -> Vec<f64> {
        let mut x = seed;
        (0..n)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                u * 10f64.powi(((x >> 3) % 9) as i32 - 4)
            })
            .collect()
    }

    #[test]
    fn vector_and_plain_sweeps_give_the_same_bits() {
        if !available() {
            return;
        }
        let nd = [0.3, -0.7, 0.55, 0.125];
        for n in [1, 3, 4, 5, 8, 13, 246, 647] {
            let c: [Vec<f64>; 4] = std::array::from_fn(|d| values(n, 10 + d as u64));
            let free = values(n, 3);
            let (mut p1, mut p2) = (vec![0.0; n], vec![0.0; n]);
            let a = shapes_dot(true, &c, nd, &free, &mut p1);
            let b = shapes_dot(false, &c, nd, &free, &mut p2);
            assert_eq!(a.to_bits(), b.to_bits(), "n = {n}");
            assert!(p1.iter().zip(&p2).all(|(x, y)| x.to_bits() == y.to_bits()));
            let rows: Vec<Vec<f64>> = (0..3).map(|a| values(n, 20 + a)).collect();
            let f = [6.5e4, -1.5e3, 2.25e4];
            let (mut o1, mut o2) = (vec![0.0; n], vec![0.0; n]);
            combine(true, &rows, &f, &mut o1);
            combine(false, &rows, &f, &mut o2);
            assert!(o1.iter().zip(&o2).all(|(x, y)| x.to_bits() == y.to_bits()));
            let coef = values(BLOCK * n.div_ceil(4), 7);
            let (sr, si) = (values(n, 8), values(n, 9));
            let (mut r1, mut i1, mut r2, mut i2) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let a = complex_sweep(true, &coef, nd, (&sr, &si), (&mut r1, &mut i1));
            let b = complex_sweep(false, &coef, nd, (&sr, &si), (&mut r2, &mut i2));
            assert_eq!(a.to_bits(), b.to_bits(), "n = {n}");
            assert!(r1.iter().zip(&r2).all(|(x, y)| x.to_bits() == y.to_bits()));
            assert!(i1.iter().zip(&i2).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }

    #[test]
    fn the_sweeps_compute_their_sums() {
        let nd = [1.0, 2.0, -1.0, 0.5];
        let n = 6;
        let c: [Vec<f64>; 4] = std::array::from_fn(|d| (0..n).map(|k| (k + d) as f64).collect());
        let free: Vec<f64> = (0..n).map(|k| 1.0 + k as f64).collect();
        let mut phi = vec![0.0; n];
        let s = shapes_dot(available(), &c, nd, &free, &mut phi);
        // phi_k = k + 2 (k + 1) - (k + 2) + (k + 3) / 2 = 2.5 k + 1.5.
        for (k, p) in phi.iter().enumerate() {
            assert_eq!(*p, 2.5 * k as f64 + 1.5);
        }
        let expect: f64 = (0..n)
            .map(|k| (2.5 * k as f64 + 1.5) * (1.0 + k as f64))
            .sum();
        assert_eq!(s, expect);
        let mut coef = vec![0.0; BLOCK * 2];
        for k in 0..n {
            for d in 0..4 {
                coef[slot(d, k)] = 1.0; // Re o = sum N = 2.5
                coef[slot(4 + d, k)] = -(d as f64); // Im o = 0 - 2 + 2 - 1.5 = -1.5
                coef[slot(8 + d, k)] = k as f64; // Re i = 2.5 k
                coef[slot(12 + d, k)] = 0.0;
            }
        }
        let (sr, si) = (vec![1.0; n], vec![2.0; n]);
        let (mut vr, mut vi) = (vec![9.0; n], vec![9.0; n]);
        let r = complex_sweep(available(), &coef, nd, (&sr, &si), (&mut vr, &mut vi));
        // Re(o s) = 2.5 * 1 - (-1.5) * 2 = 5.5 per mode.
        assert_eq!(r, 5.5 * n as f64);
        assert!((0..n).all(|k| vr[k] == 2.5 * k as f64 && vi[k] == 0.0));
    }
}
