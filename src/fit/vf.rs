//! The steps of relaxed vector fitting, on the normalised variable
//! s' = s / w0 (w0 the highest angular frequency of the data): the real
//! basis of eq (F2), pole relocation (F3)-(F4), residues (F5).

use num_complex::Complex64;

use crate::numeric::linalg::{Matrix, eigenvalues, least_squares};
use crate::sections::Section;
use crate::{Error, Result};

/// A pole of the normalised fit: real, or a pair a, conj(a) (Im a > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pole {
    Real(f64),
    Pair(Complex64),
}

/// The number of real unknowns (= poles) of a pole set.
pub(crate) fn columns(poles: &[Pole]) -> usize {
    poles
        .iter()
        .map(|p| match p {
            Pole::Real(_) => 1,
            Pole::Pair(_) => 2,
        })
        .sum()
}

/// The real-coefficient basis of eq (F2) at `s`, appended to `out`:
/// 1/(s - a) for a real pole; 1/(s - a) + 1/(s - a*) and
/// i/(s - a) - i/(s - a*) for a pair.
fn basis(poles: &[Pole], s: Complex64, out: &mut Vec<Complex64>) {
    let i = Complex64::new(0.0, 1.0);
    for p in poles {
        match *p {
            Pole::Real(a) => out.push(1.0 / (s - a)),
            Pole::Pair(a) => {
                let (u, v) = (1.0 / (s - a), 1.0 / (s - a.conj()));
                out.push(u + v);
                out.push(i * (u - v));
            }
        }
    }
}

/// The basis at every sample: `k * n + j` holds basis function j at s_k
/// (n = [`columns`]); what [`relocate`], [`residues`] and
/// [`evaluate_basis`] take.
pub(crate) fn basis_table(poles: &[Pole], s: &[Complex64]) -> Vec<Complex64> {
    let mut out = Vec::with_capacity(s.len() * columns(poles));
    for &sk in s {
        basis(poles, sk, &mut out);
    }
    out
}

/// Smallest |d~| of sigma's constant; a smaller one is clamped to it (with
/// its sign), as in Gustavsen (2006).
const MIN_SIGMA_CONSTANT: f64 = 1e-8;

/// One pole relocation (eq (F3)-(F4)): the relaxed linear problem
/// sigma f ~ sum c_n phi_n, sigma = sum c~_n phi_n + d~, with the
/// non-triviality row Re sum_k sigma(s_k) = K (weighted by ||f||_2 / K), and
/// the new poles as the zeros of sigma, eig(A - b c~^T / d~); unstable ones
/// are flipped into the left half-plane. `table` is the poles'
/// [`basis_table`] at the samples of `f`.
pub(crate) fn relocate(poles: &[Pole], table: &[Complex64], f: &[Complex64]) -> Result<Vec<Pole>> {
    let n = columns(poles);
    let k = f.len();
    let rows = 2 * k + 1;
    let mut a = Matrix::zeros(rows, 2 * n + 1);
    let weight = f.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt() / k as f64;
    let mut relax = vec![0.0; n];
    for (kk, (&fk, phi)) in f.iter().zip(table.chunks_exact(n)).enumerate() {
        for (j, &p) in phi.iter().enumerate() {
            let col = a.col_mut(j);
            col[2 * kk] = p.re;
            col[2 * kk + 1] = p.im;
            let q = -fk * p;
            let col = a.col_mut(n + j);
            col[2 * kk] = q.re;
            col[2 * kk + 1] = q.im;
            relax[j] += p.re;
        }
        let col = a.col_mut(2 * n);
        col[2 * kk] = -fk.re;
        col[2 * kk + 1] = -fk.im;
    }
    for (j, r) in relax.iter().enumerate() {
        a.col_mut(n + j)[2 * k] = weight * r;
    }
    a.col_mut(2 * n)[2 * k] = weight * k as f64;
    let mut rhs = vec![0.0; rows];
    rhs[2 * k] = weight * k as f64;
    let x = least_squares(a, rhs);
    let mut d = x[2 * n];
    if d.abs() < MIN_SIGMA_CONSTANT {
        d = MIN_SIGMA_CONSTANT.copysign(if d == 0.0 { 1.0 } else { d });
    }
    zeros_of_sigma(poles, &x[n..2 * n], d)
}

/// The zeros of sigma(s) = d + c^T (sI - A)^{-1} b: eig(A - b c^T / d),
/// A block-diagonal with a for a real pole and [[Re a, Im a], [-Im a, Re a]]
/// for a pair (b = [2, 0] there, 1 for a real pole).
fn zeros_of_sigma(poles: &[Pole], c: &[f64], d: f64) -> Result<Vec<Pole>> {
    let n = c.len();
    let mut h = vec![0.0; n * n];
    let mut b = vec![0.0; n];
    let mut i = 0;
    for p in poles {
        match *p {
            Pole::Real(a) => {
                h[i * n + i] = a;
                b[i] = 1.0;
                i += 1;
            }
            Pole::Pair(a) => {
                h[i * n + i] = a.re;
                h[i * n + i + 1] = a.im;
                h[(i + 1) * n + i] = -a.im;
                h[(i + 1) * n + i + 1] = a.re;
                b[i] = 2.0;
                i += 2;
            }
        }
    }
    for r in 0..n {
        for (j, cj) in c.iter().enumerate() {
            h[r * n + j] -= b[r] * cj / d;
        }
    }
    let eig = eigenvalues(h, n).ok_or_else(|| Error::Accuracy {
        reason: "vector fit: the pole relocation's eigenvalue iteration did not converge".into(),
    })?;
    let mut out: Vec<Pole> = eig
        .into_iter()
        .filter(|e| e.im >= 0.0)
        .map(|e| {
            let re = stable_part(e.re, e.norm());
            if e.im > 0.0 {
                Pole::Pair(Complex64::new(re, e.im))
            } else {
                Pole::Real(re)
            }
        })
        .collect();
    out.sort_by(|x, y| key(x).total_cmp(&key(y)));
    Ok(out)
}

fn key(p: &Pole) -> f64 {
    match p {
        Pole::Real(a) => -a.abs(),
        Pole::Pair(a) => a.im,
    }
}

/// -|re|, kept off the imaginary axis (a pole on it is not stable).
fn stable_part(re: f64, modulus: f64) -> f64 {
    let floor = 1e-9 * modulus.max(1e-6);
    -re.abs().max(floor)
}

/// The residue coefficients for fixed poles (eq (F5)): linear least
/// squares on the real and imaginary rows, sample k's two rows multiplied
/// by `weights[k]` (none: all 1). With `unit_dc`, subject to
/// F(0) = sum_n c_n phi_n(0) = 1 (eq (F6)), by eliminating the unknown with
/// the largest |phi_n(0)|. `table` is the poles' [`basis_table`] at the
/// samples of `f`.
pub(crate) fn residues(
    poles: &[Pole],
    table: &[Complex64],
    f: &[Complex64],
    unit_dc: bool,
    weights: Option<&[f64]>,
) -> Vec<f64> {
    let n = columns(poles);
    let k = f.len();
    let mut a = Matrix::zeros(2 * k, n);
    let mut rhs = vec![0.0; 2 * k];
    for (kk, (&fk, phi)) in f.iter().zip(table.chunks_exact(n)).enumerate() {
        let wk = weights.map_or(1.0, |w| w[kk]);
        for (j, &p) in phi.iter().enumerate() {
            let col = a.col_mut(j);
            col[2 * kk] = wk * p.re;
            col[2 * kk + 1] = wk * p.im;
        }
        rhs[2 * kk] = wk * fk.re;
        rhs[2 * kk + 1] = wk * fk.im;
    }
    if !unit_dc {
        return least_squares(a, rhs);
    }
    let mut g = Vec::with_capacity(n);
    basis(poles, Complex64::new(0.0, 0.0), &mut g);
    let g: Vec<f64> = g.iter().map(|x| x.re).collect();
    let e = (0..n)
        .max_by(|&i, &j| g[i].abs().total_cmp(&g[j].abs()))
        .unwrap_or(0);
    // c_e = (1 - sum_{j != e} g_j c_j) / g_e.
    let ce: Vec<f64> = a.col(e).to_vec();
    for (r, x) in rhs.iter_mut().enumerate() {
        *x -= ce[r] / g[e];
    }
    let mut reduced = Matrix::zeros(2 * k, n - 1);
    for (jj, j) in (0..n).filter(|&j| j != e).enumerate() {
        let factor = g[j] / g[e];
        let src = a.col(j).to_vec();
        for (r, v) in reduced.col_mut(jj).iter_mut().enumerate() {
            *v = src[r] - ce[r] * factor;
        }
    }
    let y = least_squares(reduced, rhs);
    let mut c = Vec::with_capacity(n);
    let mut it = y.into_iter();
    for j in 0..n {
        c.push(if j == e {
            0.0
        } else {
            it.next().unwrap_or(0.0)
        });
    }
    let rest: f64 = (0..n).filter(|&j| j != e).map(|j| g[j] * c[j]).sum();
    c[e] = (1.0 - rest) / g[e];
    c
}

/// The normalised fit sum_n c_n phi_n(s) from the basis `phi` at s (one
/// sample's row of [`basis_table`]).
pub(crate) fn evaluate_basis(phi: &[Complex64], c: &[f64]) -> Complex64 {
    phi.iter().zip(c).map(|(p, c)| p * c).sum()
}

/// The normalised fit as real sections in s = w0 s' (eq (F1)): for a pair
/// a = alpha + i beta with coefficients (c1, c2), b1 = 2 c1 w0,
/// b0 = -2 (c1 alpha + c2 beta) w0^2, a1 = -2 alpha w0, a0 = |a|^2 w0^2; for
/// a real pole a with coefficient c, r = c w0, p = -a w0.
pub(crate) fn to_sections(poles: &[Pole], c: &[f64], w0: f64) -> Vec<Section> {
    let mut pairs = Vec::new();
    let mut reals = Vec::new();
    let mut j = 0;
    for p in poles {
        match *p {
            Pole::Real(a) => {
                reals.push(Section::First {
                    r: c[j] * w0,
                    p: -a * w0,
                });
                j += 1;
            }
            Pole::Pair(a) => {
                let (c1, c2) = (c[j], c[j + 1]);
                pairs.push(Section::Second {
                    b1: 2.0 * c1 * w0,
                    b0: -2.0 * (c1 * a.re + c2 * a.im) * w0 * w0,
                    a1: -2.0 * a.re * w0,
                    a0: a.norm_sqr() * w0 * w0,
                });
                j += 2;
            }
        }
    }
    pairs.extend(reals);
    pairs
}

/// `count` real poles spaced logarithmically from `lo / 10` to `10 hi`
/// (normalised frequencies; `lo` raised to 1e-4 hi): the fixed comb of
/// step 7 of the module documentation, one decade beyond each band edge.
pub(crate) fn real_comb(count: usize, lo: f64, hi: f64) -> Vec<Pole> {
    let a = 0.1 * lo.max(1e-4 * hi);
    let b = 10.0 * hi;
    (0..count)
        .map(|j| {
            let t = if count == 1 {
                0.5
            } else {
                j as f64 / (count - 1) as f64
            };
            Pole::Real(-a * (b / a).powf(t))
        })
        .collect()
}

/// Starting poles (Gustavsen & Semlyen 1999): `order / 2` lightly damped
/// pairs a = (-0.01 + i) beta, beta spaced logarithmically over the band
/// [lo, hi] of the normalised frequencies (linearly where lo = 0), and a
/// real pole at -sqrt(lo hi) (or -hi / 2) for an odd order.
pub(crate) fn starting_poles(order: usize, lo: f64, hi: f64) -> Vec<Pole> {
    let pairs = order / 2;
    let log = lo > 0.0;
    let at = |t: f64| {
        if log {
            lo * (hi / lo).powf(t)
        } else {
            lo + (hi - lo) * t
        }
    };
    let mut poles: Vec<Pole> = (0..pairs)
        .map(|j| {
            let t = if pairs == 1 {
                0.5
            } else {
                j as f64 / (pairs - 1) as f64
            };
            let beta = at(t).max(1e-3 * hi);
            Pole::Pair(Complex64::new(-0.01 * beta, beta))
        })
        .collect();
    if order % 2 == 1 {
        poles.push(Pole::Real(-at(0.5).max(1e-3 * hi)));
    }
    poles
}
