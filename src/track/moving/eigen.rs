//! Small dense eigenproblems of the ring's bays: the real symmetric
//! generalized problem K v = lambda M v (M positive definite) by Cholesky
//! and cyclic Jacobi rotations, and the Hermitian one through its real
//! double (`docs/model.md`, "The moving wheel").
//!
//! The bays' problems are small (13 to 40 unknowns), so the cyclic Jacobi
//! method, O(n^3) per sweep and accurate to rounding in every eigenpair,
//! costs microseconds and needs no tridiagonal reduction.

// Index loops mirror the matrix algebra.
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;

use crate::{Error, Result};

/// A dense square matrix, row-major.
pub(super) type Dense = Vec<Vec<f64>>;

/// The eigenvalues (ascending) and the M-orthonormal eigenvectors
/// (`vectors[m]` the m-th) of K v = lambda M v, K symmetric and M
/// symmetric positive definite, both n x n.
pub(super) fn generalized(k: &Dense, m: &Dense) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    generalized_flat(k.len(), &k.concat(), &m.concat())
}

/// [`generalized`] on flat row-major n x n matrices (element (i, j) at
/// `i * n + j`), the storage every step below works on.
fn generalized_flat(n: usize, k: &[f64], m: &[f64]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let l = cholesky(n, m)?;
    // A = L^-1 K L^-T, formed as L^-1 (L^-1 K)^T (K symmetric). Row j of
    // `b` is column j of L^-1 K.
    let mut b = vec![0.0; n * n];
    let mut col = vec![0.0; n];
    for (j, bj) in b.chunks_exact_mut(n.max(1)).enumerate() {
        for (c, kr) in col.iter_mut().zip(k.chunks_exact(n)) {
            *c = kr[j];
        }
        forward(n, &l, &col, bj);
    }
    // Row j of L^-1 K is column j of (L^-1 K)^T = K L^-T; its L^-1 is
    // column j of A, stored here as row j (`at` = A^T).
    let mut at = vec![0.0; n * n];
    for (j, aj) in at.chunks_exact_mut(n.max(1)).enumerate() {
        for (c, br) in col.iter_mut().zip(b.chunks_exact(n)) {
            *c = br[j];
        }
        forward(n, &l, &col, aj);
    }
    // Symmetrised: A_ij = A_ji = (A_ij + A_ji) / 2 (A_ij = at[j n + i]).
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (at[j * n + i] + at[i * n + j]);
            at[j * n + i] = s;
            at[i * n + j] = s;
        }
    }
    let (values, y) = jacobi(n, at);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&p, &q| values[p].total_cmp(&values[q]));
    let vals = order.iter().map(|&p| values[p]).collect();
    let lt = transpose(n, &l);
    let vecs = order
        .iter()
        .map(|&p| backward(n, &lt, &y[p * n..(p + 1) * n]))
        .collect();
    Ok((vals, vecs))
}

/// The eigenvalues (ascending) and M-orthonormal eigenvectors (u^H M u = 1)
/// of the Hermitian generalized problem K u = lambda M u (n x n, M positive
/// definite), from its real double [[Re, -Im], [Im, Re]] of size 2n, whose
/// eigenvalues are those of the Hermitian problem twice: each real
/// eigenvector (x, y) is the complex u = x + i y up to a unit factor, and
/// the second copy is dropped by M-orthogonalisation against the vectors
/// of the same eigenvalue kept before it (so true multiple eigenvalues keep
/// their whole eigenspace).
pub(super) fn hermitian(
    k: &[Vec<Complex64>],
    m: &[Vec<Complex64>],
) -> Result<(Vec<f64>, Vec<Vec<Complex64>>)> {
    let n = k.len();
    let w = 2 * n;
    let double = |a: &[Vec<Complex64>]| -> Vec<f64> {
        let mut d = vec![0.0; w * w];
        for i in 0..n {
            for j in 0..n {
                d[i * w + j] = a[i][j].re;
                d[(i + n) * w + j + n] = a[i][j].re;
                d[i * w + j + n] = -a[i][j].im;
                d[(i + n) * w + j] = a[i][j].im;
            }
        }
        d
    };
    let (values, vectors) = generalized_flat(w, &double(k), &double(m))?;
    let scale = values
        .iter()
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(1e-300);
    let mut kept_vals: Vec<f64> = Vec::with_capacity(n);
    let mut kept: Vec<Vec<Complex64>> = Vec::with_capacity(n);
    for (val, v) in values.iter().zip(&vectors) {
        let mut u: Vec<Complex64> = (0..n).map(|i| Complex64::new(v[i], v[i + n])).collect();
        for (w, wv) in kept_vals.iter().zip(&kept) {
            if (w - val).abs() > 1e-7 * scale {
                continue;
            }
            let c = m_dot(m, wv, &u);
            for i in 0..n {
                u[i] -= c * wv[i];
            }
        }
        let norm2 = m_dot(m, &u, &u).re;
        if norm2 > 0.5 {
            let s = 1.0 / norm2.sqrt();
            kept_vals.push(*val);
            kept.push(u.into_iter().map(|x| x * s).collect());
        }
        if kept.len() == n {
            break;
        }
    }
    if kept.len() != n {
        return Err(Error::invalid(
            "track",
            n,
            "the bay's Hermitian eigenproblem lost a mode (an ill-conditioned bay)",
        ));
    }
    Ok((kept_vals, kept))
}

/// u^H M v.
pub(super) fn m_dot(m: &[Vec<Complex64>], u: &[Complex64], v: &[Complex64]) -> Complex64 {
    conj_dot(u, &m_times(m, v))
}

/// M v (each row's sum in column order).
pub(super) fn m_times(m: &[Vec<Complex64>], v: &[Complex64]) -> Vec<Complex64> {
    m.iter()
        .take(v.len())
        .map(|row| {
            row.iter()
                .zip(v)
                .map(|(mij, vj)| mij * vj)
                .sum::<Complex64>()
        })
        .collect()
}

/// u^H w (summed in index order): with w = M v, `m_dot(m, u, v)`.
pub(super) fn conj_dot(u: &[Complex64], w: &[Complex64]) -> Complex64 {
    let mut s = Complex64::new(0.0, 0.0);
    for (ui, wi) in u.iter().zip(w) {
        s += ui.conj() * wi;
    }
    s
}

/// The lower Cholesky factor of a symmetric positive-definite matrix
/// (flat, row-major, n x n).
fn cholesky(n: usize, m: &[f64]) -> Result<Vec<f64>> {
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let lj = &l[j * n..j * n + j];
        let d = m[j * n + j] - lj.iter().map(|x| x * x).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return Err(Error::invalid(
                "track",
                d,
                "the bay's mass matrix is not positive definite",
            ));
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        let (top, below) = l.split_at_mut((j + 1) * n);
        let lj = &top[j * n..j * n + j];
        for (i, li) in (j + 1..n).zip(below.chunks_exact_mut(n)) {
            let s = m[i * n + j] - li[..j].iter().zip(lj).map(|(a, b)| a * b).sum::<f64>();
            li[j] = s / d;
        }
    }
    Ok(l)
}

/// y = L^-1 b (L lower triangular, flat n x n).
fn forward(n: usize, l: &[f64], b: &[f64], y: &mut [f64]) {
    for i in 0..n {
        let li = &l[i * n..i * n + i + 1];
        let s: f64 = li[..i].iter().zip(&y[..i]).map(|(a, b)| a * b).sum();
        y[i] = (b[i] - s) / li[i];
    }
}

/// L^-T b, from `lt` = L^T (flat n x n).
fn backward(n: usize, lt: &[f64], b: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let ri = &lt[i * n..(i + 1) * n];
        let s: f64 = ri[i + 1..]
            .iter()
            .zip(&x[i + 1..])
            .map(|(a, b)| a * b)
            .sum();
        x[i] = (b[i] - s) / ri[i];
    }
    x
}

/// The transpose of a flat n x n matrix.
fn transpose(n: usize, a: &[f64]) -> Vec<f64> {
    let mut t = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            t[j * n + i] = a[i * n + j];
        }
    }
    t
}

/// The eigenvalues and eigenvectors of a real symmetric matrix (flat n x n)
/// by cyclic Jacobi rotations, until every off-diagonal entry is below
/// 1e-15 of the largest diagonal one (at most 60 sweeps). The vectors come
/// as the rows of the second (V^T, flat).
fn jacobi(n: usize, mut a: Vec<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut vt = vec![0.0; n * n];
    for i in 0..n {
        vt[i * n + i] = 1.0;
    }
    for _ in 0..60 {
        let diag = (0..n).fold(0.0f64, |s, i| s.max(a[i * n + i].abs()));
        let off = (0..n).fold(0.0f64, |s, i| {
            a[i * n..i * n + i].iter().fold(s, |s, x| s.max(x.abs()))
        });
        if off <= 1e-15 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p * n + q].abs() <= 1e-300 {
                    continue;
                }
                rotate(n, &mut a, &mut vt, p, q);
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), vt)
}

/// Rows p and q (p < q) of a flat matrix with rows of n.
fn two_rows(a: &mut [f64], n: usize, p: usize, q: usize) -> (&mut [f64], &mut [f64]) {
    let (top, rest) = a.split_at_mut(q * n);
    (&mut top[p * n..(p + 1) * n], &mut rest[..n])
}

/// x <- c x - s y, y <- s x + c y, element by element.
fn turn(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (xk, yk) in x.iter_mut().zip(y.iter_mut()) {
        let (u, w) = (*xk, *yk);
        *xk = c * u - s * w;
        *yk = s * u + c * w;
    }
}

/// One Jacobi rotation zeroing a[p][q] (the stable form of Numerical
/// Recipes' `jacobi`: t = sgn(theta) / (|theta| + sqrt(theta^2 + 1))):
/// columns p and q of A, then its rows p and q (from the updated columns),
/// then rows p and q of V^T.
fn rotate(n: usize, a: &mut [f64], vt: &mut [f64], p: usize, q: usize) {
    let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * a[p * n + q]);
    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
    let c = 1.0 / (t * t + 1.0).sqrt();
    let s = t * c;
    for row in a.chunks_exact_mut(n) {
        let (akp, akq) = (row[p], row[q]);
        row[p] = c * akp - s * akq;
        row[q] = s * akp + c * akq;
    }
    let (ap, aq) = two_rows(a, n, p, q);
    turn(ap, aq, c, s);
    let (vp, vq) = two_rows(vt, n, p, q);
    turn(vp, vq, c, s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generalized_eigenpairs_satisfy_the_equation() {
        let k = vec![
            vec![4.0, -1.0, 0.5],
            vec![-1.0, 3.0, -0.2],
            vec![0.5, -0.2, 2.0],
        ];
        let m = vec![
            vec![2.0, 0.3, 0.0],
            vec![0.3, 1.0, 0.1],
            vec![0.0, 0.1, 1.5],
        ];
        let (vals, vecs) = generalized(&k, &m).unwrap();
        for (l, v) in vals.iter().zip(&vecs) {
            for i in 0..3 {
                let kv: f64 = (0..3).map(|j| k[i][j] * v[j]).sum();
                let mv: f64 = (0..3).map(|j| m[i][j] * v[j]).sum();
                assert!((kv - l * mv).abs() < 1e-13, "{kv} {}", l * mv);
            }
            let mvv: f64 = (0..3)
                .map(|i| v[i] * (0..3).map(|j| m[i][j] * v[j]).sum::<f64>())
                .sum();
            assert!((mvv - 1.0).abs() < 1e-13);
        }
        assert!(vals.windows(2).all(|w| w[0] <= w[1]));
    }

    /// A pseudo-random symmetric n x n matrix (rows), entries in [-0.5, 0.5)
    /// plus `shift` on the diagonal.
    fn symmetric(n: usize, seed: u64, shift: f64) -> Dense {
        let mut state = seed;
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..=i {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                a[i][j] = x;
                a[j][i] = x;
            }
            a[i][i] += shift;
        }
        a
    }

    /// The flat Jacobi: A v_p = lambda_p v_p and V^T V = I to rounding.
    #[test]
    fn jacobi_eigenpairs_are_orthonormal_and_satisfy_the_equation() {
        let n = 14;
        let a = symmetric(n, 11, 0.0);
        let (values, vt) = jacobi(n, a.concat());
        for p in 0..n {
            let v = &vt[p * n..(p + 1) * n];
            for i in 0..n {
                let av: f64 = (0..n).map(|j| a[i][j] * v[j]).sum();
                assert!((av - values[p] * v[i]).abs() < 1e-13, "{p} {i}");
            }
            for q in 0..n {
                let dot: f64 = (0..n).map(|k| v[k] * vt[q * n + k]).sum();
                let want = if p == q { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-13, "{p} {q}: {dot}");
            }
        }
    }

    /// The row-of-vectors form the flat code replaced, kept as the oracle:
    /// Cholesky, L^-1 K L^-T, Jacobi and L^-T on `Vec<Vec<f64>>` with the
    /// same expressions in the same order.
    fn generalized_rows(k: &Dense, m: &Dense) -> (Vec<f64>, Vec<Vec<f64>>) {
        let n = k.len();
        let mut l = vec![vec![0.0; n]; n];
        for j in 0..n {
            let d = m[j][j] - (0..j).map(|p| l[j][p] * l[j][p]).sum::<f64>();
            let d = d.sqrt();
            l[j][j] = d;
            for i in j + 1..n {
                let s = m[i][j] - (0..j).map(|p| l[i][p] * l[j][p]).sum::<f64>();
                l[i][j] = s / d;
            }
        }
        let forward = |b: &[f64]| {
            let mut y = vec![0.0; n];
            for i in 0..n {
                let s: f64 = (0..i).map(|p| l[i][p] * y[p]).sum();
                y[i] = (b[i] - s) / l[i][i];
            }
            y
        };
        let b: Dense = (0..n)
            .map(|j| forward(&(0..n).map(|i| k[i][j]).collect::<Vec<_>>()))
            .collect();
        let mut a = vec![vec![0.0; n]; n];
        for j in 0..n {
            let y = forward(&(0..n).map(|i| b[i][j]).collect::<Vec<_>>());
            for i in 0..n {
                a[i][j] = y[i];
            }
        }
        for i in 0..n {
            for j in 0..i {
                let s = 0.5 * (a[i][j] + a[j][i]);
                a[i][j] = s;
                a[j][i] = s;
            }
        }
        let (values, v) = jacobi_rows(a);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&p, &q| values[p].total_cmp(&values[q]));
        let vecs = order
            .iter()
            .map(|&p| {
                let mut x = vec![0.0; n];
                for i in (0..n).rev() {
                    let s: f64 = (i + 1..n).map(|r| l[r][i] * x[r]).sum();
                    x[i] = (v[i][p] - s) / l[i][i];
                }
                x
            })
            .collect();
        (order.iter().map(|&p| values[p]).collect(), vecs)
    }

    /// The oracle's Jacobi on rows: eigenvalues and V (vectors as columns).
    fn jacobi_rows(mut a: Dense) -> (Vec<f64>, Dense) {
        let n = a.len();
        let mut v = vec![vec![0.0; n]; n];
        for i in 0..n {
            v[i][i] = 1.0;
        }
        for _ in 0..60 {
            let diag = (0..n).fold(0.0f64, |s, i| s.max(a[i][i].abs()));
            let off = (0..n)
                .flat_map(|i| (0..i).map(move |j| (i, j)))
                .fold(0.0f64, |s, (i, j)| s.max(a[i][j].abs()));
            if off <= 1e-15 * diag || off == 0.0 {
                break;
            }
            for p in 0..n {
                for q in p + 1..n {
                    if a[p][q].abs() <= 1e-300 {
                        continue;
                    }
                    let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for k in 0..n {
                        let (akp, akq) = (a[k][p], a[k][q]);
                        a[k][p] = c * akp - s * akq;
                        a[k][q] = s * akp + c * akq;
                    }
                    for k in 0..n {
                        let (apk, aqk) = (a[p][k], a[q][k]);
                        a[p][k] = c * apk - s * aqk;
                        a[q][k] = s * apk + c * aqk;
                    }
                    for k in 0..n {
                        let (vkp, vkq) = (v[k][p], v[k][q]);
                        v[k][p] = c * vkp - s * vkq;
                        v[k][q] = s * vkp + c * vkq;
                    }
                }
            }
        }
        ((0..n).map(|i| a[i][i]).collect(), v)
    }

    /// The flat storage changes no bit of any eigenpair.
    #[test]
    fn flat_generalized_is_bit_identical_to_the_rows_form() {
        for (n, seed) in [(3, 1), (13, 2), (26, 3), (40, 4)] {
            let k = symmetric(n, seed, 0.0);
            let m = symmetric(n, seed + 100, n as f64);
            let (vals, vecs) = generalized(&k, &m).unwrap();
            let (want_vals, want_vecs) = generalized_rows(&k, &m);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&vals), bits(&want_vals), "n = {n}");
            for (v, w) in vecs.iter().zip(&want_vecs) {
                assert_eq!(bits(v), bits(w), "n = {n}");
            }
        }
    }

    #[test]
    fn hermitian_keeps_each_eigenvalue_once() {
        let c = |re, im| Complex64::new(re, im);
        let k = vec![
            vec![c(3.0, 0.0), c(1.0, -1.0)],
            vec![c(1.0, 1.0), c(2.0, 0.0)],
        ];
        let m = vec![
            vec![c(1.0, 0.0), c(0.0, 0.0)],
            vec![c(0.0, 0.0), c(1.0, 0.0)],
        ];
        let (vals, vecs) = hermitian(&k, &m).unwrap();
        // Eigenvalues of [[3, 1-i], [1+i, 2]]: (5 -+ sqrt(9)) / 2 = 1, 4.
        assert!((vals[0] - 1.0).abs() < 1e-13 && (vals[1] - 4.0).abs() < 1e-13);
        let cross = m_dot(&m, &vecs[0], &vecs[1]);
        assert!(cross.norm() < 1e-13);
    }
}
