//! The scale factor of the simulation state: exact renormalisation by powers
//! of two.
//!
//! Growth over many passes can exceed what a double holds (ln 50,000-pass
//! growth ~ 745 > 709 for Table 1's coefficient taken as real). The state
//! carries the profile scaled by 2^-e (m) and the integer e
//! ([`super::SimulationState::log2_scale`]); the true profile is
//! `profile * 2^e`, its log scale factor e ln 2. Renormalising multiplies by a
//! power of two, which is exact, so a run that renormalises gives the same
//! bits as one that does not (where both fit in a double). How often it may
//! wait follows from the largest one-pass gain |A(i w; a)| of eq (8).

use super::SimulationState;
use super::kernel::W;
use crate::pass::time_domain::TimeDomainPass;

/// Passes that may run between renormalisations: the per-pass growth of the
/// profile is bounded by g = 1 + |K_b| (1 + sum_i K_ci / min_w |D_i(i w)|)
/// (the largest |A(i w)| of eq (8) over frequency and speed; K_ci in s^-2,
/// D_i in s^-2; for sections, sum_i max |D_i|, see
/// [`TimeDomainPass::dynamic_gain_bound`]), and the run may use at most a quarter of the exponent range
/// left above the renormalisation bound (a factor 4 of margin for transients
/// above the steady gain).
pub(super) fn safe_chunk(pass: &TimeDomainPass, bound: f64) -> usize {
    // |H| <= 1: the contact filter does not raise the bound.
    let ln_g = (pass.wear_gain().abs() * (1.0 + pass.dynamic_gain_bound())).ln_1p();
    let room = (f64::MAX.ln() - bound.ln()) / 4.0;
    ((room / ln_g).floor() as usize).clamp(1, 1024)
}

/// Rescales the profile by a power of two when max |z| leaves [1/bound, bound]
/// (exact; a zero profile is left alone).
pub(super) fn renormalise(state: &mut SimulationState, bound: f64) {
    let max = max_abs(&state.profile);
    if max == 0.0 || !max.is_finite() || (max <= bound && max >= 1.0 / bound) {
        return;
    }
    let e = max.log2().round() as i32;
    let factor = 2f64.powi(-e);
    for z in &mut state.profile {
        *z *= factor;
    }
    state.log2_scale += e as i64;
}

/// max |z| (NaN-free input), in a vectorisable form.
fn max_abs(z: &[f64]) -> f64 {
    let mut acc = [0.0f64; W];
    let mut chunks = z.chunks_exact(W);
    for ch in &mut chunks {
        for (a, v) in acc.iter_mut().zip(ch) {
            let v = v.abs();
            *a = if v > *a { v } else { *a };
        }
    }
    let tail = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    acc.iter().fold(tail, |m, &v| m.max(v))
}
