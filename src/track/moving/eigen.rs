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
    let n = k.len();
    let l = cholesky(m)?;
    // A = L^-1 K L^-T, formed as L^-1 (L^-1 K)^T (K symmetric).
    let mut b = vec![vec![0.0; n]; n];
    for j in 0..n {
        let col: Vec<f64> = (0..n).map(|i| k[i][j]).collect();
        b[j] = forward(&l, &col);
    }
    let mut a = vec![vec![0.0; n]; n];
    for j in 0..n {
        // Row j of L^-1 K is column j of (L^-1 K)^T = K L^-T.
        let row: Vec<f64> = (0..n).map(|i| b[i][j]).collect();
        let y = forward(&l, &row);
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
    let (values, y) = jacobi(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&p, &q| values[p].total_cmp(&values[q]));
    let vals = order.iter().map(|&p| values[p]).collect();
    let vecs = order
        .iter()
        .map(|&p| {
            let col: Vec<f64> = (0..n).map(|i| y[i][p]).collect();
            backward(&l, &col)
        })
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
    let double = |a: &[Vec<Complex64>]| -> Dense {
        let mut d = vec![vec![0.0; 2 * n]; 2 * n];
        for i in 0..n {
            for j in 0..n {
                d[i][j] = a[i][j].re;
                d[i + n][j + n] = a[i][j].re;
                d[i][j + n] = -a[i][j].im;
                d[i + n][j] = a[i][j].im;
            }
        }
        d
    };
    let (values, vectors) = generalized(&double(k), &double(m))?;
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
    let mut s = Complex64::new(0.0, 0.0);
    for i in 0..u.len() {
        let mv: Complex64 = (0..v.len()).map(|j| m[i][j] * v[j]).sum();
        s += u[i].conj() * mv;
    }
    s
}

/// The lower Cholesky factor of a symmetric positive-definite matrix.
fn cholesky(m: &Dense) -> Result<Dense> {
    let n = m.len();
    let mut l = vec![vec![0.0; n]; n];
    for j in 0..n {
        let d = m[j][j] - (0..j).map(|p| l[j][p] * l[j][p]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return Err(Error::invalid(
                "track",
                d,
                "the bay's mass matrix is not positive definite",
            ));
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..n {
            let s = m[i][j] - (0..j).map(|p| l[i][p] * l[j][p]).sum::<f64>();
            l[i][j] = s / d;
        }
    }
    Ok(l)
}

/// L^-1 b (L lower triangular).
fn forward(l: &Dense, b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut y = vec![0.0; n];
    for i in 0..n {
        let s: f64 = (0..i).map(|p| l[i][p] * y[p]).sum();
        y[i] = (b[i] - s) / l[i][i];
    }
    y
}

/// L^-T b.
fn backward(l: &Dense, b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|p| l[p][i] * x[p]).sum();
        x[i] = (b[i] - s) / l[i][i];
    }
    x
}

/// The eigenvalues and eigenvectors (columns of the second) of a real
/// symmetric matrix by cyclic Jacobi rotations, until every off-diagonal
/// entry is below 1e-15 of the largest diagonal one (at most 60 sweeps).
fn jacobi(mut a: Dense) -> (Vec<f64>, Dense) {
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
                rotate(&mut a, &mut v, p, q);
            }
        }
    }
    ((0..n).map(|i| a[i][i]).collect(), v)
}

/// One Jacobi rotation zeroing a[p][q] (the stable form of Numerical
/// Recipes' `jacobi`: t = sgn(theta) / (|theta| + sqrt(theta^2 + 1))).
fn rotate(a: &mut Dense, v: &mut Dense, p: usize, q: usize) {
    let n = a.len();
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
