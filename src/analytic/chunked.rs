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

use rayon::prelude::*;

use super::precision::{Cx, Real};
use super::residues::GroupPoly;
use super::{finish_point, point_response};

/// Positions per exponential of a simple pole: the length of a chunk.
pub const CHUNK: usize = 32;

/// The largest |d_m| / h of a chunk summed by the table (else directly).
const UNIFORM: f64 = 1e-9;

/// e^{c m h} and its modulus for m < [`CHUNK`], per simple group (`None`
/// for the others).
type Tables<T> = Vec<Option<Vec<(Cx<T>, f64)>>>;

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
    let tables: Tables<T> = polys
        .iter()
        .map(|g| {
            g.is_simple().then(|| {
                (0..CHUNK)
                    .map(|m| g.exponential(T::of(m as f64) * h))
                    .collect()
            })
        })
        .collect();
    x.par_chunks(CHUNK)
        .with_min_len(4)
        .flat_map_iter(|c| chunk_response(polys, &tables, c, shift, scale, v, h))
        .collect()
}

/// One chunk `xs` (at most [`CHUNK`] positions, m): by the tables where it
/// is uniform and at t >= 0, else point by point.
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
    let t: Vec<T> = xs
        .iter()
        .map(|&xi| (T::of(xi) - T::of(shift)) / v)
        .collect();
    // d_m = t_m - t_a - m h, the remainder (module docs).
    let d: Vec<T> = (0..len)
        .map(|m| (t[m] - t[0]) - T::of(m as f64) * h)
        .collect();
    let limit = UNIFORM * h.abs().to_f64();
    let zero = T::of(0.0);
    let tabled = t.iter().all(|&tm| tm >= zero) && d.iter().all(|dm| dm.abs().to_f64() <= limit);
    if !tabled {
        return xs
            .iter()
            .map(|&xi| point_response(polys, xi, shift, scale, v))
            .collect();
    }
    let mut sum = [zero; CHUNK];
    let mut mag = [0.0f64; CHUNK];
    let mut e = [0.0f64; CHUNK];
    // Group after group, as the direct sum adds them at each point.
    let mut add = |m: usize, (gv, ge): (T, f64)| {
        sum[m] = sum[m] + gv;
        mag[m] += gv.to_f64().abs();
        e[m] += ge;
    };
    for (g, table) in polys.iter().zip(tables) {
        match table {
            Some(tab) => {
                let anchor = g.exponential(t[0]);
                for m in 0..len {
                    add(m, g.eval_simple_from(anchor, tab[m], d[m], t[m]));
                }
            }
            None => {
                for (m, &tm) in t.iter().enumerate() {
                    add(m, g.eval(tm));
                }
            }
        }
    }
    (0..len)
        .map(|m| finish_point(sum[m], mag[m], e[m], polys.len(), scale))
        .collect()
}
