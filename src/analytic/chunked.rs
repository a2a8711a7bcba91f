//! The residue sums on (nearly) uniformly spaced positions
//! ([`super::AnalyticSolution::profile_at_uniform`]; docs/model.md, "The
//! residue sums on a grid").
//!
//! A simple pole contributes Q_0 e^{ct} w at every position; evaluated
//! directly that is an exponential, a sine and a cosine per pole and point.
//! On positions x_a + m dx (m = 0..[`CHUNK`]) of a grid, t_m = t_a + m h + d_m
//! with h = dx / V and d_m a remainder of the order of the positions'
//! round-off, so
//!
//! ```text
//! e^{c t_m} = e^{c t_a} e^{c m h} (1 + w + w^2 / 2 + O(w^3)),   w = c d_m
//! ```
//!
//! with e^{c m h} tabled once per pole and e^{c t_a} formed once per chunk:
//! one exponential per pole per [`CHUNK`] points instead of one per point.
//! The error bound of each term is that of the direct sum at t_m plus the
//! round-offs of the products and the truncation |w|^3
//! ([`GroupPoly::eval_simple_from`]). A chunk whose positions are not
//! uniform (|d_m| > 1e-9 h) or that reaches t < 0 is summed directly.

use crate::numeric::par;

use super::precision::{Cx, Real};
use super::residues::{CHAINED_ROUNDOFFS, GroupPoly, SimpleTerm};
use super::{finish_point, point_response};

/// Positions per exponential of a simple pole: the length of a chunk.
pub const CHUNK: usize = 32;

/// The largest |d_m| / h of a chunk summed by the table (else directly).
const UNIFORM: f64 = 1e-9;

/// e^{c m h} for m < [`CHUNK`] of one simple group, by parts (real,
/// imaginary, modulus as [`GroupPoly::exponential`] gives them), with the
/// group's term.
struct Steps<T> {
    term: SimpleTerm<T>,
    re: [T; CHUNK],
    im: [T; CHUNK],
    abs: [f64; CHUNK],
}

/// The [`Steps`] of each simple group (`None` for the others).
type Tables<T> = Vec<Option<Box<Steps<T>>>>;

/// The running sums of a chunk's points over the groups: the value, the
/// sum of the terms' moduli and of their error bounds.
struct Sums<T> {
    sum: [T; CHUNK],
    mag: [f64; CHUNK],
    e: [f64; CHUNK],
}

/// [`super::AnalyticSolution`]'s unit response (scale z_unit(t),
/// t = (x - shift) / V, with its error bound; 0 for t < 0) by chunks of
/// [`CHUNK`] positions (module docs).
pub(super) fn unit_response<T: Real>(
    polys: &[GroupPoly<T>],
    x: &[f64],
    shift: f64,
    scale: T,
    speed: f64,
) -> Vec<(f64, f64)> {
    let v = T::of(speed);
    let n = x.len();
    let dx = if n > 1 {
        (x[n - 1] - x[0]) / (n - 1) as f64
    } else {
        0.0
    };
    if !(dx.is_finite() && dx != 0.0) {
        return x
            .iter()
            .map(|&xi| point_response(polys, xi, shift, scale, v))
            .collect();
    }
    let h = T::of(dx) / v;
    let tables: Tables<T> = polys.iter().map(|g| steps(g, h)).collect();
    par::map_min(n.div_ceil(CHUNK), 4, &|k| {
        let c = &x[k * CHUNK..((k + 1) * CHUNK).min(n)];
        chunk_sums(polys, &tables, c, shift, scale, v, h)
    })
    .concat()
}

/// [`chunk_response`] compiled for AVX2 where the CPU has it (four points
/// per instruction in [`add_simple`]; the same operations, so the same
/// bits: no fused multiply-add is enabled), else as built.
fn chunk_sums<T: Real>(
    polys: &[GroupPoly<T>],
    tables: &Tables<T>,
    xs: &[f64],
    shift: f64,
    scale: T,
    v: T,
    h: T,
) -> Vec<(f64, f64)> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has avx2 (checked just above).
        return unsafe { chunk_response_avx2(polys, tables, xs, shift, scale, v, h) };
    }
    chunk_response(polys, tables, xs, shift, scale, v, h)
}

/// [`chunk_response`] with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn chunk_response_avx2<T: Real>(
    polys: &[GroupPoly<T>],
    tables: &Tables<T>,
    xs: &[f64],
    shift: f64,
    scale: T,
    v: T,
    h: T,
) -> Vec<(f64, f64)> {
    chunk_response(polys, tables, xs, shift, scale, v, h)
}

/// The [`Steps`] of group `g` for the step `h` (s), `None` unless it is
/// one simple pole.
fn steps<T: Real>(g: &GroupPoly<T>, h: T) -> Option<Box<Steps<T>>> {
    let term = g.simple_term()?;
    let zero = T::of(0.0);
    let mut st = Box::new(Steps {
        term,
        re: [zero; CHUNK],
        im: [zero; CHUNK],
        abs: [0.0; CHUNK],
    });
    for m in 0..CHUNK {
        let (e, a) = g.exponential(T::of(m as f64) * h);
        (st.re[m], st.im[m], st.abs[m]) = (e.re, e.im, a);
    }
    Some(st)
}

/// One chunk `xs` (at most [`CHUNK`] positions, m): by the tables where it
/// is uniform and at t >= 0, else point by point.
#[inline(always)]
fn chunk_response<T: Real>(
    polys: &[GroupPoly<T>],
    tables: &Tables<T>,
    xs: &[f64],
    shift: f64,
    scale: T,
    v: T,
    h: T,
) -> Vec<(f64, f64)> {
    let len = xs.len();
    let zero = T::of(0.0);
    let mut t = [zero; CHUNK];
    for (tm, &xi) in t.iter_mut().zip(xs) {
        *tm = (T::of(xi) - T::of(shift)) / v;
    }
    // d_m = t_m - t_a - m h, the remainder (module docs).
    let mut d = [zero; CHUNK];
    for m in 0..len {
        d[m] = (t[m] - t[0]) - T::of(m as f64) * h;
    }
    let limit = UNIFORM * h.abs().to_f64();
    let tabled = t[..len].iter().all(|&tm| tm >= zero)
        && d[..len].iter().all(|dm| dm.abs().to_f64() <= limit);
    if !tabled {
        return xs
            .iter()
            .map(|&xi| point_response(polys, xi, shift, scale, v))
            .collect();
    }
    let mut acc = Sums {
        sum: [zero; CHUNK],
        mag: [0.0f64; CHUNK],
        e: [0.0f64; CHUNK],
    };
    // Group after group, as the direct sum adds them at each point.
    for (g, table) in polys.iter().zip(tables) {
        match table {
            Some(steps) => add_simple(steps, g.exponential(t[0]), &d, &t, len, &mut acc),
            None => {
                for (m, &tm) in t[..len].iter().enumerate() {
                    let (gv, ge) = g.eval(tm);
                    acc.sum[m] = acc.sum[m] + gv;
                    acc.mag[m] += gv.to_f64().abs();
                    acc.e[m] += ge;
                }
            }
        }
    }
    (0..len)
        .map(|m| finish_point(acc.sum[m], acc.mag[m], acc.e[m], polys.len(), scale))
        .collect()
}

/// Adds a simple group's term at the chunk's first `len` points to `acc`:
/// [`GroupPoly::eval_simple_from`] with `anchor` = e^{c t_a}, the step
/// e^{c m h} of `steps`, d_m (`d`, s) and t_m (`t`, s), the same operations
/// in the same order point by point (so the same bits), written over the
/// points' arrays so that they run several points at a time.
#[inline(always)]
fn add_simple<T: Real>(
    steps: &Steps<T>,
    anchor: (Cx<T>, f64),
    d: &[T; CHUNK],
    t: &[T; CHUNK],
    len: usize,
    acc: &mut Sums<T>,
) {
    let k = &steps.term;
    let (a, a_abs) = anchor;
    let (one, zero, half) = (T::of(1.0), T::of(0.0), T::of(0.5));
    let weight = T::of(k.weight);
    let four_c = 4.0 * k.centre_abs;
    for m in 0..len.min(CHUNK) {
        let dm = d[m];
        // w = c d, the correction 1 + w + w^2 / 2.
        let (w_re, w_im) = (k.centre.re * dm, k.centre.im * dm);
        let (ww_re, ww_im) = (w_re * w_re - w_im * w_im, w_re * w_im + w_im * w_re);
        let (c_re, c_im) = ((one + w_re) + ww_re * half, (zero + w_im) + ww_im * half);
        // (anchor step) correction Q_0 w.
        let (s_re, s_im) = (steps.re[m], steps.im[m]);
        let (as_re, as_im) = (a.re * s_re - a.im * s_im, a.re * s_im + a.im * s_re);
        let (b_re, b_im) = (as_re * c_re - as_im * c_im, as_re * c_im + as_im * c_re);
        let val = (b_re * k.q.re - b_im * k.q.im) * weight;
        let wa = k.centre_abs * dm.abs().to_f64();
        let mag = a_abs * steps.abs[m] * (1.0 + wa + wa * wa);
        let round = k.q_err
            + T::UNIT_ROUNDOFF * (k.kappa + four_c * t[m].to_f64() + CHAINED_ROUNDOFFS) * k.q_abs;
        let truncation = wa * wa * wa * k.q_abs;
        acc.sum[m] = acc.sum[m] + val;
        acc.mag[m] += val.to_f64().abs();
        acc.e[m] += (round + k.tail + truncation) * mag * k.weight;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModalModel;
    use crate::analytic::precision::DoubleDouble;
    use crate::analytic::{AnalyticSolution, InitialProfile};
    use proptest::prelude::*;

    /// The polynomials of a 12-pass step solution on the example model.
    fn polys<T: Real>() -> Vec<GroupPoly<T>> {
        let speeds: Vec<f64> = (0..12).map(|k| 1.0 + 0.02 * (k as f64).sin()).collect();
        let sol = AnalyticSolution::new(
            &ModalModel::example(2e-4),
            &speeds,
            InitialProfile::Step { height: 1e-6 },
        )
        .unwrap();
        sol.build::<T>(&sol.groupings[0].groups).unwrap()
    }

    /// [`add_simple`] over a chunk against [`GroupPoly::eval_simple_from`]
    /// point by point: the same bits of value and bound (the points'
    /// sums, the moduli and the bounds), built as the build has it and with
    /// AVX2 (where the CPU has it).
    fn same_bits<T: Real>(t0: f64, h: f64, remainders: &[f64]) {
        let polys = polys::<T>();
        let (h, zero) = (T::of(h), T::of(0.0));
        let mut simple = 0;
        for g in &polys {
            let Some(st) = steps(g, h) else { continue };
            simple += 1;
            let mut t = [zero; CHUNK];
            let mut d = [zero; CHUNK];
            for m in 0..CHUNK {
                d[m] = T::of(remainders[m]);
                t[m] = T::of(t0) + T::of(m as f64) * h + d[m];
            }
            let anchor = g.exponential(t[0]);
            let fresh = || Sums {
                sum: [zero; CHUNK],
                mag: [0.0; CHUNK],
                e: [0.0; CHUNK],
            };
            let mut plain = fresh();
            add_simple(&st, anchor, &d, &t, CHUNK, &mut plain);
            let mut wide = fresh();
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has avx2 (checked just above).
                unsafe { add_simple_avx2(&st, anchor, &d, &t, &mut wide) };
            } else {
                add_simple(&st, anchor, &d, &t, CHUNK, &mut wide);
            }
            #[cfg(not(target_arch = "x86_64"))]
            add_simple(&st, anchor, &d, &t, CHUNK, &mut wide);
            for m in 0..CHUNK {
                let step = (Cx::new(st.re[m], st.im[m]), st.abs[m]);
                let (v, e) = g.eval_simple_from(anchor, step, d[m], t[m]);
                for acc in [&plain, &wide] {
                    assert!(
                        acc.sum[m] == zero + v,
                        "{m}: {:?} against {v:?}",
                        acc.sum[m]
                    );
                    assert_eq!(acc.mag[m].to_bits(), (0.0 + v.to_f64().abs()).to_bits());
                    assert_eq!(acc.e[m].to_bits(), (0.0 + e).to_bits());
                }
            }
        }
        assert!(simple > 10, "only {simple} simple groups");
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_simple_avx2<T: Real>(
        st: &Steps<T>,
        anchor: (Cx<T>, f64),
        d: &[T; CHUNK],
        t: &[T; CHUNK],
        acc: &mut Sums<T>,
    ) {
        add_simple(st, anchor, d, t, CHUNK, acc);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn add_simple_has_the_bits_of_eval_simple_from(
            t0 in 0.0f64..0.3,
            h in 1e-6f64..1e-4,
            remainders in prop::collection::vec(-1e-15f64..1e-15, CHUNK),
        ) {
            same_bits::<f64>(t0, h, &remainders);
            same_bits::<DoubleDouble>(t0, h, &remainders);
        }
    }
}
