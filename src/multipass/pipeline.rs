//! The wavefront across passes and its two-thread pipeline: how a block of
//! passes is cut into sub-blocks for the [`super::kernel`] and run over one
//! or two threads.
//!
//! One mode's recursion along the track (eq (1)) is a serial chain, but
//! pass k + 1 at x_j needs pass k (eq (4), its output profile z, m) only up
//! to x_j. A sub-block of P <= 32 passes therefore runs in a skewed order: at
//! step t, pass p of the sub-block is at grid point j = t - d p, so the P
//! recursions are independent at every step and run side by side in SIMD
//! lanes. Consecutive sub-blocks are chained through two profile buffers;
//! with two threads sub-block k + 1 follows sub-block k along the track in
//! segments of [`SEGMENT`] steps. Every pass performs exactly the operations
//! of the one-pass reference
//! ([`crate::pass::time_domain::TimeDomainPass::run_pass_with`]) in the same
//! order, so the result has the same bits for any sub-block size, skew,
//! thread count and instruction set.

use super::kernel::{Isa, W, make_wavefront};
use crate::pass::time_domain::{PassCoefficients, TimeDomainPass};

/// The largest wavefront sub-block (four SIMD chunks of 8 lanes).
const SUB_BLOCK: usize = 4 * W;
/// Steps per pipeline segment between progress hand-offs.
const SEGMENT: usize = 1024;
/// How long a waiting pipeline thread spins before it parks (`wait_for`).
const SPIN: std::time::Duration = std::time::Duration::from_micros(50);

/// How the fast kernel runs a block of passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Plan {
    /// Skew d, grid points between consecutive passes of a sub-block.
    pub skew: usize,
    /// Passes per sub-block (clamped to 1..=32).
    pub sub_block: usize,
    /// Threads (two or more: the two-thread pipeline).
    pub threads: usize,
    /// The SIMD instruction set; `None` runs the reference.
    pub isa: Option<Isa>,
}

/// Runs the passes `coefs` (in order) on `profile` (z at the grid points, m;
/// the result is left in `profile`; `scratch` is a buffer of the same
/// length). Uses the SIMD wavefront with `plan.isa`, pipelined over two
/// threads when `plan.threads >= 2`; without an instruction set the
/// reference one pass after the other. Same bits in every case.
pub(super) fn run_block(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    plan: Plan,
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    let isa = match plan.isa {
        Some(isa) => isa,
        _ => {
            run_reference(pass, coefs, profile, scratch);
            return;
        }
    };
    let blocks: Vec<&[PassCoefficients]> =
        coefs.chunks(plan.sub_block.clamp(1, SUB_BLOCK)).collect();
    let (n, skew) = (profile.len(), plan.skew);
    if plan.threads >= 2 && blocks.len() >= 2 {
        pipelined(pass, &blocks, skew, isa, profile, scratch);
    } else {
        for b in &blocks {
            let mut wf = make_wavefront(pass, b, skew, n, isa);
            let t_end = wf.t_end();
            wf.run(0, t_end, profile, scratch);
            std::mem::swap(profile, scratch);
        }
    }
}

/// The one-pass reference: the passes `coefs` one after the other on
/// `profile` (m; result left in `profile`).
pub(super) fn run_reference(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    pass.run_passes(coefs, profile, scratch);
}

/// A raw buffer pointer handed to the pipeline's threads.
#[derive(Clone, Copy)]
struct SharedBuf(*mut f64);
// SAFETY: the pipeline's progress counters order every access (see `pipelined`).
unsafe impl Send for SharedBuf {}
unsafe impl Sync for SharedBuf {}

/// Two threads: even sub-blocks on one, odd on the other. Sub-block k reads
/// buffer k % 2 and writes buffer (k + 1) % 2 in segments of steps, publishing
/// how many output points it has written (Release); sub-block k + 1 waits
/// (Acquire) until the points its next segment reads are published. Sub-block
/// k writes point j only after sub-block k - 1 has published j, i.e. after
/// k - 1 has read its input past j, so no point is read and written at once.
fn pipelined(
    pass: &TimeDomainPass,
    blocks: &[&[PassCoefficients]],
    skew: usize,
    isa: Isa,
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = profile.len();
    let bufs = [
        SharedBuf(profile.as_mut_ptr()),
        SharedBuf(scratch.as_mut_ptr()),
    ];
    let progress: Vec<AtomicUsize> = blocks.iter().map(|_| AtomicUsize::new(0)).collect();
    // Each worker wakes the other after publishing: `partner` is the thread
    // that runs the next sub-block, parked in `wait_for` if it got ahead.
    let worker = |parity: usize, partner: &std::thread::Thread| {
        for k in (parity..blocks.len()).step_by(2) {
            let mut wf = make_wavefront(pass, blocks[k], skew, n, isa);
            let (t_end, lag) = (wf.t_end(), wf.lag());
            let (src, dst) = (bufs[k % 2], bufs[(k + 1) % 2]);
            let mut t = 0;
            while t < t_end {
                let t1 = (t + SEGMENT).min(t_end);
                let need = t1.min(n);
                if k > 0 {
                    wait_for(&progress[k - 1], need);
                }
                let (i0, i1) = (t.min(n), need);
                let (o0, o1) = (t.saturating_sub(lag).min(n), t1.saturating_sub(lag).min(n));
                // SAFETY: [i0, i1) of `src` is published by sub-block k - 1 (or
                // is the initial profile) and is written by nobody now: the only
                // writer of `src`, sub-block k + 1, writes below our published
                // count o0 <= i0. [o0, o1) of `dst` is read by nobody now:
                // sub-block k - 1, its other user, reads at or above need >= o1.
                let (input, output) = unsafe {
                    (
                        std::slice::from_raw_parts(src.0.add(i0), i1 - i0),
                        std::slice::from_raw_parts_mut(dst.0.add(o0), o1 - o0),
                    )
                };
                wf.run(t, t1, input, output);
                progress[k].store(o1, Ordering::Release);
                partner.unpark();
                t = t1;
            }
        }
    };
    let first = std::thread::current();
    std::thread::scope(|s| {
        let h = s.spawn(|| worker(1, &first));
        worker(0, h.thread());
        h.join().expect("pipeline thread panicked");
    });
    if blocks.len() % 2 == 1 {
        std::mem::swap(profile, scratch);
    }
}

/// Spins for up to [`SPIN`], then parks, until `published` (Acquire)
/// reaches `need` points. The publishing thread unparks this one after
/// every store, and a park after that unpark returns at once (its token),
/// so no wake-up is lost. Parking rather than yielding matters where the
/// machine is busier than its cores: with `sched_yield` the waiting thread
/// stayed runnable, and beside three busy processes on 2 cores a 2-thread
/// run took 14 s for 0.7 s of CPU (parking: 1.4-3.3 s). The spin covers
/// the waits of an idle machine, shorter than a segment's 40 us, without
/// a wake-up's latency.
fn wait_for(published: &std::sync::atomic::AtomicUsize, need: usize) {
    let ready = || published.load(std::sync::atomic::Ordering::Acquire) >= need;
    let start = std::time::Instant::now();
    while !ready() {
        for _ in 0..64 {
            std::hint::spin_loop();
        }
        if start.elapsed() > SPIN {
            while !ready() {
                std::thread::park();
            }
            return;
        }
    }
}
