//! The eigen-decomposition of a general (non-Hermitian) complex square
//! matrix, A = V diag(lambda) W^H, for the causal ring's damped
//! first-order systems (`docs/model.md`, "The moving wheel"): each Bloch
//! wave's states x' = A x step in its complex modes, x = V z with
//! z_m' = lambda_m z_m, z = W^H x.
//!
//! The method, in five steps on a copy of A:
//!
//! 1. Scaling: A times a power of two that puts its largest entry in
//!    [1, 2) (exact; the eigenvalues are scaled back at the end), then
//!    balancing, a diagonal similarity D^-1 A D by powers of two (exact)
//!    that brings each row's and column's off-diagonal 1-norms together.
//!    A first-order oscillator [[0, I], [-K, -C]] with K spread over 12
//!    decades of w^2 becomes, in effect, one whose entries are of the
//!    order of w: the QR iteration's errors are of the order of
//!    eps ||D^-1 A D||, not of eps ||A||.
//! 2. Reduction to upper Hessenberg form H = Q0^H A Q0 by Householder
//!    reflections (Q0 accumulated).
//! 3. The complex single-shift QR iteration on H (implicit, by Givens
//!    rotations chasing the bulge), Wilkinson's shift (the eigenvalue of
//!    the trailing 2 x 2 block nearer its last diagonal entry), an
//!    exceptional shift after every 10 iterations without a deflation,
//!    and deflation where a subdiagonal entry is negligible (below eps
//!    times its two diagonal neighbours, and by the refinement of Ahues
//!    and Tisseur, which compares the product of the two off-diagonal
//!    entries with that of the diagonal ones). It gives the Schur form
//!    T = Q^H A Q (upper triangular, the eigenvalues on its diagonal);
//!    after 30 n iterations in all it is refused.
//! 4. Right eigenvectors by back-substitution on T - lambda_k I (a zero
//!    pivot replaced by eps ||T||_F, so a repeated eigenvalue gives a
//!    finite, nearly parallel vector instead of a division by zero),
//!    transformed by Q and D, normalised to |v_m|_2 = 1 with the largest
//!    entry real and positive.
//! 5. The left vectors from V^H W = I (Gaussian elimination with partial
//!    pivoting on V^H), so w_m^H v_k = delta_mk by construction.
//!
//! The result is then checked against the scaled A: the residual
//! ||A V - V Lambda||_F / ||A||_F, the biorthogonality ||W^H V - I||_F
//! and the reconstruction ||A - V Lambda W^H||_F / ||A||_F must each be at
//! most 1e-9 ([`RESIDUAL_BOUND`]). The reconstruction is the one that
//! sees an ill-conditioned V (its error grows as eps kappa(V)): a
//! defective or nearly defective matrix is refused, not returned. The
//! check measures the error, not kappa(V) itself: two eigenvalues 1e-6
//! apart in a random 6 x 6 basis (kappa(V) about 1e7) pass, 1e-7 apart
//! (about 1e8, the reconstruction 8e-9) are refused; an exactly
//! triangular input, decomposed without rounding, passes however close
//! its eigenvalues.
//!
//! Cost: O(n^3), some 25 n^3 complex multiply-adds: the reduction 10/3
//! n^3, the QR iteration about 3 sweeps per eigenvalue of 3 n w rotated
//! pairs each (w the active window; with Q), the vectors n^3 / 3 and n^3,
//! the three checks 3 n^3. Measured (the unit tests' profile, opt-level
//! 2, a shared 2-core machine under load): 0.3-0.5 ms for n = 20, 1.9-2.8
//! ms for n = 40 (a single-threaded test, 20 calls each), more than
//! half of it in the QR iteration.

// Index loops mirror the matrix algebra.
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;

use crate::{Error, Result};

type C = Complex64;

const ZERO: C = C::new(0.0, 0.0);
const ONE: C = C::new(1.0, 0.0);
const EPS: f64 = f64::EPSILON;

/// The most each of the three relative residuals may be (dimensionless).
pub(crate) const RESIDUAL_BOUND: f64 = 1e-9;
/// QR iterations allowed per row of the matrix, in all.
const ITERATIONS_PER_ROW: usize = 30;
/// Iterations without a deflation before an exceptional shift.
const EXCEPTIONAL_EVERY: usize = 10;
/// Balancing sweeps at most (each sweep O(n^2)).
const BALANCE_SWEEPS: usize = 100;
/// The balancing factors stay within 2^-LIMIT..2^LIMIT.
const BALANCE_LIMIT: i32 = 300;

/// The eigen-decomposition A = V diag(lambda) W^H of a general complex
/// n x n matrix.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Decomposition {
    /// lambda_m, in the order they stand on the diagonal of the Schur
    /// form (no sorting), in the units of A.
    pub values: Vec<Complex64>,
    /// right[m] = v_m: A v_m = lambda_m v_m, |v_m|_2 = 1, its entry of
    /// largest modulus real and positive.
    pub right: Vec<Vec<Complex64>>,
    /// left[m] = w_m: w_m^H A = lambda_m w_m^H and w_m^H v_k = delta_mk
    /// (W^H = V^-1).
    pub left: Vec<Vec<Complex64>>,
}

/// The eigenvalues and the biorthogonal right and left eigenvectors of the
/// n x n complex matrix `a`, row-major (`a[i * n + j]` = A_ij), by
/// balancing, Householder reduction to Hessenberg form and the shifted
/// complex QR iteration (the module's notes: method, cost, tolerances).
///
/// Refused (never a panic): n = 0 or `a.len() != n * n`, an entry not
/// finite ([`Error::InvalidParameter`] naming `matrix[i][j]`), a QR
/// iteration that does not converge in 30 n iterations, and a result whose
/// residual, biorthogonality or reconstruction exceeds [`RESIDUAL_BOUND`]
/// (a defective or nearly defective matrix) ([`Error::Accuracy`], with
/// the three values in its message).
pub(crate) fn decompose(a: &[Complex64], n: usize) -> Result<Decomposition> {
    decompose_with(a, n, true)
}

/// [`decompose`], with the balancing step or without it.
fn decompose_with(a: &[C], n: usize, balanced: bool) -> Result<Decomposition> {
    validate(a, n)?;
    let scale = power_of_two_scale(a);
    let scaled: Vec<C> = a.iter().map(|z| z * scale).collect();
    let mut t = scaled.clone();
    let d = if balanced {
        balance(&mut t, n)
    } else {
        vec![1.0; n]
    };
    let mut qt = hessenberg(&mut t, n);
    schur_form(&mut t, &mut qt, n)?;
    let lambda: Vec<C> = (0..n).map(|k| t[k * n + k]).collect();
    let right = right_vectors(&t, &qt, &d, n);
    let left = biorthogonal(&right, n)?;
    check(&scaled, n, &lambda, &right, &left)?;
    Ok(Decomposition {
        values: lambda.iter().map(|z| z / scale).collect(),
        right,
        left,
    })
}

/// n >= 1, n * n entries, each finite.
fn validate(a: &[C], n: usize) -> Result<()> {
    if n == 0 {
        return Err(Error::invalid("n", n, "the matrix needs at least one row"));
    }
    if n.checked_mul(n) != Some(a.len()) {
        return Err(Error::invalid(
            "matrix",
            format!("{} entries", a.len()),
            format!("an {n} x {n} matrix needs n * n entries, row-major"),
        ));
    }
    for (k, z) in a.iter().enumerate() {
        if !(z.re.is_finite() && z.im.is_finite()) {
            return Err(Error::invalid(
                format!("matrix[{}][{}]", k / n, k % n),
                z,
                "must be finite (both the real and the imaginary part)",
            ));
        }
    }
    Ok(())
}

/// The power of two that puts the largest |a_ij| in [1, 2) (1 for a zero
/// matrix; within 2^-1000..2^1000).
fn power_of_two_scale(a: &[C]) -> f64 {
    let max = a.iter().fold(0.0f64, |m, z| m.max(z.norm()));
    if max == 0.0 || !max.is_finite() {
        return 1.0;
    }
    let e = (max.log2().floor() as i32).clamp(-1000, 1000);
    2f64.powi(-e)
}

/// |re| + |im|, the cheap modulus of the convergence tests.
fn cabs1(z: C) -> f64 {
    z.re.abs() + z.im.abs()
}

/// p / q by Smith's method (the ratio of q's smaller part to its larger
/// first), which neither underflows nor overflows where |q|^2 would
/// (num-complex divides by |q|^2).
fn quotient(p: C, q: C) -> C {
    if q.re.abs() >= q.im.abs() {
        let r = q.im / q.re;
        let den = q.re + q.im * r;
        C::new((p.re + p.im * r) / den, (p.im - p.re * r) / den)
    } else {
        let r = q.re / q.im;
        let den = q.re * r + q.im;
        C::new((p.re * r + p.im) / den, (p.im * r - p.re) / den)
    }
}

/// ||a||_F.
fn frobenius(a: &[C]) -> f64 {
    a.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// Balances `t` in place, t <- D^-1 t D, D = diag(d) of powers of two
/// chosen so that each row's off-diagonal 1-norm r_i and column's c_i come
/// together (d_i by 2^round(log2(r_i / c_i) / 2), kept where it lowers
/// c_i + r_i by 5 % at least; the moduli as |re| + |im|); gives d.
fn balance(t: &mut [C], n: usize) -> Vec<f64> {
    let mut exponent = vec![0i32; n];
    for _ in 0..BALANCE_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += cabs1(t[j * n + i]);
                r += cabs1(t[i * n + j]);
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let k = (0.5 * (r / c).log2()).round();
            let room = f64::from(BALANCE_LIMIT);
            let k = k.clamp(
                -room - f64::from(exponent[i]),
                room - f64::from(exponent[i]),
            );
            if k == 0.0 {
                continue;
            }
            let f = 2f64.powi(k as i32);
            if c * f + r / f >= 0.95 * (c + r) {
                continue;
            }
            for j in 0..n {
                t[j * n + i] *= f;
                t[i * n + j] /= f;
            }
            exponent[i] += k as i32;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    exponent.iter().map(|&e| 2f64.powi(e)).collect()
}

/// Reduces `t` in place to upper Hessenberg form by Householder
/// reflections H_k = I - tau v v^H (tau = 2 / |v|^2), t <- H_k t H_k;
/// gives Q^T, Q = H_0 H_1 ... (t_in = Q t_out Q^H), stored transposed
/// (row j is Q's column j) so that every update of it runs along rows.
fn hessenberg(t: &mut [C], n: usize) -> Vec<C> {
    let mut qt = vec![ZERO; n * n];
    for i in 0..n {
        qt[i * n + i] = ONE;
    }
    let mut conj = vec![ZERO; n];
    let mut v = vec![ZERO; n];
    for k in 0..n.saturating_sub(2) {
        let v = &mut v[..n - k - 1];
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = t[(k + 1 + i) * n + k];
        }
        let tail: f64 = v[1..].iter().map(|z| z.norm_sqr()).sum();
        if tail == 0.0 {
            continue;
        }
        let x0 = v[0];
        let phase = if x0 == ZERO { ONE } else { x0 / x0.norm() };
        let alpha = -phase * (x0.norm_sqr() + tail).sqrt();
        v[0] -= alpha;
        let tau = 2.0 / v.iter().map(|z| z.norm_sqr()).sum::<f64>();
        // Rows k+1.. from the left (columns k..), then columns k+1.. from
        // the right (every row); Q <- Q H is Q^T <- conj(H) Q^T, conj(H) =
        // I - tau conj(v) conj(v)^H.
        reflect_rows(t, n, k + 1, k, v, tau);
        reflect_columns(t, n, k + 1, v, tau);
        let conj = &mut conj[..v.len()];
        for (c, z) in conj.iter_mut().zip(v.iter()) {
            *c = z.conj();
        }
        reflect_rows(&mut qt, n, k + 1, 0, conj, tau);
        t[(k + 1) * n + k] = alpha;
        for i in k + 2..n {
            t[i * n + k] = ZERO;
        }
    }
    qt
}

/// m <- (I - tau u u^H) m on the rows r0..r0 + |u|, columns c0..: with s =
/// sum_i conj(u_i) row_i, row_i <- row_i - tau u_i s.
fn reflect_rows(m: &mut [C], n: usize, r0: usize, c0: usize, u: &[C], tau: f64) {
    let rows = &mut m[r0 * n..(r0 + u.len()) * n];
    let mut s = vec![ZERO; n - c0];
    for (row, ui) in rows.chunks_exact(n).zip(u) {
        let f = ui.conj();
        for (sj, x) in s.iter_mut().zip(&row[c0..]) {
            *sj += f * x;
        }
    }
    for (row, ui) in rows.chunks_exact_mut(n).zip(u) {
        let f = ui * tau;
        for (x, sj) in row[c0..].iter_mut().zip(&s) {
            *x -= f * sj;
        }
    }
}

/// m <- m (I - tau v v^H) on the columns c0..c0 + |v| of every row.
fn reflect_columns(m: &mut [C], n: usize, c0: usize, v: &[C], tau: f64) {
    for row in m.chunks_exact_mut(n) {
        let s: C = v.iter().zip(&row[c0..]).map(|(vj, x)| x * vj).sum();
        let s = s * tau;
        for (x, vj) in row[c0..].iter_mut().zip(v) {
            *x -= s * vj.conj();
        }
    }
}

/// The QR iteration: the Hessenberg `t` to its Schur form (upper
/// triangular) in place, every rotation also applied to `q` from the
/// right (`qt` = Q^T, so Q^T <- conj(G) Q^T), so that Q T Q^H stays the
/// balanced A.
fn schur_form(t: &mut [C], qt: &mut [C], n: usize) -> Result<()> {
    let norm = frobenius(t);
    let limit = ITERATIONS_PER_ROW * n;
    let (mut hi, mut total, mut stagnant) = (n - 1, 0, 0);
    while hi > 0 {
        let lo = (1..=hi)
            .rev()
            .find(|&l| negligible(t, n, l, norm))
            .unwrap_or(0);
        if lo > 0 {
            t[lo * n + lo - 1] = ZERO;
        }
        if lo == hi {
            hi -= 1;
            stagnant = 0;
            continue;
        }
        if total >= limit {
            return Err(Error::Accuracy {
                reason: format!(
                    "the complex QR iteration of an {n} x {n} matrix did not converge \
                     in {limit} iterations (rows {lo}..{hi} left)"
                ),
            });
        }
        total += 1;
        stagnant += 1;
        let shift = if stagnant % (2 * EXCEPTIONAL_EVERY) == EXCEPTIONAL_EVERY {
            // From the window's top, then (below) from its bottom: a shift
            // no cycle of Wilkinson shifts repeats.
            t[lo * n + lo] + 0.75 * t[(lo + 1) * n + lo].norm()
        } else if stagnant % (2 * EXCEPTIONAL_EVERY) == 0 {
            t[hi * n + hi] + 0.75 * t[hi * n + hi - 1].norm()
        } else {
            wilkinson_shift(t, n, hi)
        };
        qr_sweep(t, qt, n, lo, hi, shift);
    }
    Ok(())
}

/// Whether t[l][l-1] may be set to zero: below eps (|t[l-1][l-1]| +
/// |t[l][l]|) (eps ||T||_F where both are zero), and by the refinement
/// of Ahues and Tisseur: (the smaller off-diagonal) (the larger) <= eps
/// (the smaller of |t[l][l]|, |t[l-1][l-1] - t[l][l]|) (the larger),
/// each over their sum.
fn negligible(t: &[C], n: usize, l: usize, norm: f64) -> bool {
    let small = f64::MIN_POSITIVE * (n as f64 / EPS);
    let h = cabs1(t[l * n + l - 1]);
    if h <= small {
        return true;
    }
    let (a, b) = (t[(l - 1) * n + l - 1], t[l * n + l]);
    let mut s = cabs1(a) + cabs1(b);
    if s == 0.0 {
        s = norm;
    }
    if h > EPS * s {
        return false;
    }
    let u = cabs1(t[(l - 1) * n + l]);
    let (ab, ba) = (h.max(u), h.min(u));
    let (aa, bb) = (cabs1(b).max(cabs1(a - b)), cabs1(b).min(cabs1(a - b)));
    let s = aa + ab;
    ba * (ab / s) <= small.max(EPS * (bb * (aa / s)))
}

/// The eigenvalue of the 2 x 2 block ending at row `hi` nearer its last
/// diagonal entry d: d - b c / (delta +- sqrt(delta^2 + b c)), delta =
/// (a - d) / 2, the sign giving the larger denominator.
fn wilkinson_shift(t: &[C], n: usize, hi: usize) -> C {
    let a = t[(hi - 1) * n + hi - 1];
    let b = t[(hi - 1) * n + hi];
    let c = t[hi * n + hi - 1];
    let d = t[hi * n + hi];
    let delta = (a - d) * 0.5;
    let root = (delta * delta + b * c).sqrt();
    let (plus, minus) = (delta + root, delta - root);
    let big = if plus.norm() >= minus.norm() {
        plus
    } else {
        minus
    };
    if big == ZERO {
        d
    } else {
        d - quotient(b * c, big)
    }
}

/// The rotation G = [[c, s], [-conj(s), c]] (c real) with G [x, y]^T =
/// [r, 0]^T; gives (c, s, r).
fn givens(x: C, y: C) -> (f64, C, C) {
    if y == ZERO {
        return (1.0, ZERO, x);
    }
    let (ax, ay) = (x.norm(), y.norm());
    let norm = ax.hypot(ay);
    if ax == 0.0 {
        return (0.0, y.conj() / ay, C::new(ay, 0.0));
    }
    let phase = x / ax;
    (ax / norm, phase * y.conj() / norm, phase * norm)
}

/// One implicit single-shift QR step on the window lo..=hi of the
/// Hessenberg `t`: the rotation that takes the first column of
/// t - shift I to a multiple of e_lo, then the rotations that chase its
/// bulge down the subdiagonal; each applied as t <- G t G^H to the
/// whole rows and columns (the full Schur form) and as Q <- Q G^H (`qt`
/// = Q^T <- conj(G) Q^T).
fn qr_sweep(t: &mut [C], qt: &mut [C], n: usize, lo: usize, hi: usize, shift: C) {
    for k in lo..hi {
        let (x, y) = if k == lo {
            (t[lo * n + lo] - shift, t[(lo + 1) * n + lo])
        } else {
            (t[k * n + k - 1], t[(k + 1) * n + k - 1])
        };
        let (c, s, r) = givens(x, y);
        if k > lo {
            t[k * n + k - 1] = r;
            t[(k + 1) * n + k - 1] = ZERO;
        }
        rotate_rows(t, n, k, c, s, k);
        rotate_columns(t, n, k, c, s, (k + 2).min(hi) + 1);
        rotate_rows(qt, n, k, c, s.conj(), 0);
    }
}

/// m <- G m on rows k and k + 1, columns c0..: row_k <- c row_k + s
/// row_k+1, row_k+1 <- c row_k+1 - conj(s) row_k.
fn rotate_rows(m: &mut [C], n: usize, k: usize, c: f64, s: C, c0: usize) {
    let (top, bottom) = m[k * n..(k + 2) * n].split_at_mut(n);
    for (u, w) in top[c0..].iter_mut().zip(&mut bottom[c0..]) {
        let (x, y) = (*u, *w);
        *u = c * x + s * y;
        *w = c * y - s.conj() * x;
    }
}

/// m <- m G^H on columns k and k + 1 of rows 0..rows: col_k <- c col_k +
/// conj(s) col_k+1, col_k+1 <- c col_k+1 - s col_k.
fn rotate_columns(m: &mut [C], n: usize, k: usize, c: f64, s: C, rows: usize) {
    for row in m.chunks_exact_mut(n).take(rows) {
        let (u, w) = (row[k], row[k + 1]);
        row[k] = c * u + s.conj() * w;
        row[k + 1] = c * w - s * u;
    }
}

/// The right eigenvectors v_k = D Q x_k (`qt` = Q^T), x_k from (T - t_kk
/// I) x_k = 0 with x_k[k] = 1 and x_k[i] = 0 below k, each normalised.
fn right_vectors(t: &[C], qt: &[C], d: &[f64], n: usize) -> Vec<Vec<C>> {
    let smin = (EPS * frobenius(t)).max(f64::MIN_POSITIVE);
    let mut x = vec![ZERO; n];
    (0..n)
        .map(|k| {
            triangular_vector(t, n, k, smin, &mut x[..=k]);
            let big = x[..=k].iter().fold(0.0f64, |m, z| m.max(z.norm()));
            let mut v = vec![ZERO; n];
            for (xj, column) in x[..=k].iter().zip(qt.chunks_exact(n)) {
                let f = xj / big;
                for (vi, qij) in v.iter_mut().zip(column) {
                    *vi += f * qij;
                }
            }
            for (vi, di) in v.iter_mut().zip(d) {
                *vi *= di;
            }
            normalise(&mut v);
            v
        })
        .collect()
}

/// x[..=k] with sum_j t_ij x_j = t_kk x_i for i <= k, x[k] = 1, by
/// back-substitution; a pivot t_ii - t_kk below `smin` (in |re| + |im|)
/// replaced by `smin`, and x rescaled where it grows past 1e100.
fn triangular_vector(t: &[C], n: usize, k: usize, smin: f64, x: &mut [C]) {
    let lambda = t[k * n + k];
    x.fill(ZERO);
    x[k] = ONE;
    for i in (0..k).rev() {
        let s: C = (i + 1..=k).map(|j| t[i * n + j] * x[j]).sum();
        let mut pivot = t[i * n + i] - lambda;
        if cabs1(pivot) < smin {
            pivot = C::new(smin, 0.0);
        }
        x[i] = -quotient(s, pivot);
        let size = x[i].norm();
        if size > 1e100 {
            for z in &mut x[i..=k] {
                *z /= size;
            }
        }
    }
}

/// v / |v|_2, times the phase that makes its largest entry real positive.
fn normalise(v: &mut [C]) {
    let (p, big) = v.iter().enumerate().fold((0, 0.0f64), |(p, m), (i, z)| {
        if z.norm() > m { (i, z.norm()) } else { (p, m) }
    });
    if big == 0.0 {
        return;
    }
    let norm = v.iter().map(|z| (z / big).norm_sqr()).sum::<f64>().sqrt() * big;
    let phase = v[p].conj() / v[p].norm();
    for z in v.iter_mut() {
        *z = *z * phase / norm;
    }
}

/// The left vectors W = V^-H: w_m the solution of V^H w_m = e_m, by LU
/// factors of V^H with partial pivoting (row m of V^H is conj(v_m)).
fn biorthogonal(right: &[Vec<C>], n: usize) -> Result<Vec<Vec<C>>> {
    let mut lu: Vec<C> = right.iter().flatten().map(|z| z.conj()).collect();
    let mut perm: Vec<usize> = (0..n).collect();
    for k in 0..n {
        let p = (k..n).fold(k, |p, i| {
            if lu[i * n + k].norm() > lu[p * n + k].norm() {
                i
            } else {
                p
            }
        });
        if lu[p * n + k] == ZERO {
            return Err(Error::Accuracy {
                reason: format!(
                    "the {n} x {n} matrix's eigenvectors are linearly dependent \
                     (a defective matrix): no biorthogonal left vectors"
                ),
            });
        }
        for j in 0..n {
            lu.swap(k * n + j, p * n + j);
        }
        perm.swap(k, p);
        for i in k + 1..n {
            let f = quotient(lu[i * n + k], lu[k * n + k]);
            lu[i * n + k] = f;
            for j in k + 1..n {
                let u = lu[k * n + j];
                lu[i * n + j] -= f * u;
            }
        }
    }
    let solve = |m: usize| {
        let mut w: Vec<C> = perm
            .iter()
            .map(|&p| if p == m { ONE } else { ZERO })
            .collect();
        for i in 0..n {
            let s: C = (0..i).map(|j| lu[i * n + j] * w[j]).sum();
            w[i] -= s;
        }
        for i in (0..n).rev() {
            let s: C = (i + 1..n).map(|j| lu[i * n + j] * w[j]).sum();
            w[i] = quotient(w[i] - s, lu[i * n + i]);
        }
        w
    };
    Ok((0..n).map(solve).collect())
}

/// ||A V - V Lambda||_F / ||A||_F, ||W^H V - I||_F and ||A - V Lambda
/// W^H||_F / ||A||_F (the norms of A taken as 1 for a zero matrix).
fn residuals(a: &[C], n: usize, lambda: &[C], right: &[Vec<C>], left: &[Vec<C>]) -> [f64; 3] {
    let norm = frobenius(a);
    let norm = if norm > 0.0 { norm } else { 1.0 };
    let (mut eigen, mut bi, mut whole) = (0.0, 0.0, 0.0);
    for (m, v) in right.iter().enumerate() {
        for i in 0..n {
            let av: C = (0..n).map(|j| a[i * n + j] * v[j]).sum();
            eigen += (av - lambda[m] * v[i]).norm_sqr();
        }
        for (k, vk) in right.iter().enumerate() {
            let dot: C = left[m].iter().zip(vk).map(|(w, v)| w.conj() * v).sum();
            bi += (dot - if k == m { ONE } else { ZERO }).norm_sqr();
        }
    }
    // A - (V Lambda) W^H, row by row: row i of V Lambda W^H is the sum
    // over m of lambda_m v_m[i] conj(w_m).
    let mut row = vec![ZERO; n];
    for i in 0..n {
        row.copy_from_slice(&a[i * n..(i + 1) * n]);
        for (m, w) in left.iter().enumerate() {
            let f = lambda[m] * right[m][i];
            for (x, wj) in row.iter_mut().zip(w) {
                *x -= f * wj.conj();
            }
        }
        whole += row.iter().map(|z| z.norm_sqr()).sum::<f64>();
    }
    [eigen.sqrt() / norm, bi.sqrt(), whole.sqrt() / norm]
}

/// Refuses the decomposition where a residual of [`residuals`] exceeds
/// [`RESIDUAL_BOUND`] (or is not a number).
fn check(a: &[C], n: usize, lambda: &[C], right: &[Vec<C>], left: &[Vec<C>]) -> Result<()> {
    let [eigen, bi, whole] = residuals(a, n, lambda, right, left);
    if eigen <= RESIDUAL_BOUND && bi <= RESIDUAL_BOUND && whole <= RESIDUAL_BOUND {
        return Ok(());
    }
    let size_w = left
        .iter()
        .flatten()
        .map(|z| z.norm_sqr())
        .sum::<f64>()
        .sqrt();
    Err(Error::Accuracy {
        reason: format!(
            "the {n} x {n} complex eigen-decomposition is not to be trusted: \
             ||A V - V Lambda||_F / ||A||_F = {eigen:.3e}, ||W^H V - I||_F = {bi:.3e}, \
             ||A - V Lambda W^H||_F / ||A||_F = {whole:.3e} (each must be <= \
             {RESIDUAL_BOUND:e}); the eigenvector matrix's condition number \
             ||V||_F ||W||_F = {:.3e} (a defective or nearly defective matrix)",
            (n as f64).sqrt() * size_w
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn c(re: f64, im: f64) -> C {
        C::new(re, im)
    }

    /// The n x n product a b (row-major).
    fn product(a: &[C], b: &[C], n: usize) -> Vec<C> {
        let mut p = vec![ZERO; n * n];
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    p[i * n + j] += a[i * n + k] * b[k * n + j];
                }
            }
        }
        p
    }

    /// The matrix whose column m is vs[m].
    fn columns(vs: &[Vec<C>], n: usize) -> Vec<C> {
        let mut m = vec![ZERO; n * n];
        for (j, v) in vs.iter().enumerate() {
            for i in 0..n {
                m[i * n + j] = v[i];
            }
        }
        m
    }

    fn adjoint(a: &[C], n: usize) -> Vec<C> {
        let mut h = vec![ZERO; n * n];
        for i in 0..n {
            for j in 0..n {
                h[j * n + i] = a[i * n + j].conj();
            }
        }
        h
    }

    fn fro(a: &[C]) -> f64 {
        a.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
    }

    /// The test's own measures, by whole-matrix products: ||A V - V
    /// Lambda||_F / ||A||_F, ||W^H V - I||_F, ||W^H A - Lambda W^H||_F /
    /// (||A||_F ||W||_F), and max_m | |v_m|_2 - 1 |.
    fn measured(a: &[C], n: usize, d: &Decomposition) -> [f64; 4] {
        let v = columns(&d.right, n);
        let wh = adjoint(&columns(&d.left, n), n);
        let (av, wha, whv) = (product(a, &v, n), product(&wh, a, n), product(&wh, &v, n));
        let (mut right, mut left, mut bi) = (0.0, 0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                right += (av[i * n + j] - v[i * n + j] * d.values[j]).norm_sqr();
                left += (wha[i * n + j] - d.values[i] * wh[i * n + j]).norm_sqr();
                let id = if i == j { ONE } else { ZERO };
                bi += (whv[i * n + j] - id).norm_sqr();
            }
        }
        let unit = d.right.iter().fold(0.0f64, |m, v| {
            let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            m.max((norm - 1.0).abs())
        });
        let (na, nw) = (fro(a), fro(&wh));
        [right.sqrt() / na, bi.sqrt(), left.sqrt() / (na * nw), unit]
    }

    fn sci(x: &[f64]) -> String {
        let parts: Vec<String> = x.iter().map(|v| format!("{v:.2e}")).collect();
        format!("[{}]", parts.join(", "))
    }

    fn random(rng: &mut ChaCha8Rng, n: usize) -> Vec<C> {
        (0..n * n)
            .map(|_| c(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
            .collect()
    }

    /// Gauss-Jordan inverse with partial pivoting (the test's own).
    fn inverse(a: &[C], n: usize) -> Vec<C> {
        let mut m = a.to_vec();
        let mut inv = vec![ZERO; n * n];
        for i in 0..n {
            inv[i * n + i] = ONE;
        }
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| m[i * n + k].norm().total_cmp(&m[j * n + k].norm()))
                .unwrap();
            for j in 0..n {
                m.swap(k * n + j, p * n + j);
                inv.swap(k * n + j, p * n + j);
            }
            let pivot = m[k * n + k];
            for j in 0..n {
                m[k * n + j] /= pivot;
                inv[k * n + j] /= pivot;
            }
            for i in (0..n).filter(|&i| i != k) {
                let f = m[i * n + k];
                for j in 0..n {
                    let (mk, ik) = (m[k * n + j], inv[k * n + j]);
                    m[i * n + j] -= f * mk;
                    inv[i * n + j] -= f * ik;
                }
            }
        }
        inv
    }

    /// The largest distance, relative to |d|, from each wanted value to a
    /// computed one, each computed value used once (nearest first, the
    /// wanted values in order of modulus).
    fn worst_match(wanted: &[C], got: &[C]) -> f64 {
        let mut wanted = wanted.to_vec();
        wanted.sort_by(|p, q| {
            p.norm()
                .total_cmp(&q.norm())
                .then(p.arg().total_cmp(&q.arg()))
        });
        let mut used = vec![false; got.len()];
        let mut worst = 0.0f64;
        for d in &wanted {
            let (k, dist) = (0..got.len())
                .filter(|&k| !used[k])
                .map(|k| (k, (got[k] - d).norm()))
                .min_by(|p, q| p.1.total_cmp(&q.1))
                .unwrap();
            used[k] = true;
            worst = worst.max(dist / d.norm());
        }
        worst
    }

    #[test]
    fn schur_random_matrices_have_small_residuals() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let mut worst = [0.0f64; 4];
        for n in [1, 2, 3, 5, 10, 20, 40, 64] {
            for _ in 0..3 {
                let a = random(&mut rng, n);
                let d = decompose(&a, n).unwrap();
                let r = measured(&a, n, &d);
                assert!(
                    r[0] < 1e-12 && r[1] < 1e-12 && r[2] < 1e-12,
                    "n = {n}: {r:?}"
                );
                assert!(r[3] < 1e-14, "n = {n}: {r:?}");
                for (w, x) in worst.iter_mut().zip(r) {
                    *w = w.max(x);
                }
            }
        }
        println!(
            "random n = 1..64: worst [AV - VL, W^H V - I, W^H A - L W^H, |v| - 1] = {}",
            sci(&worst)
        );
    }

    #[test]
    fn schur_time_of_decompose() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in [20, 40] {
            let a = random(&mut rng, n);
            let reps = 20;
            let start = std::time::Instant::now();
            let mut values = ZERO;
            for _ in 0..reps {
                values += decompose(&a, n).unwrap().values.iter().sum::<C>();
            }
            let each = start.elapsed().as_secs_f64() / reps as f64;
            // The eigenvalues' sum is the trace.
            let trace: C = (0..n).map(|i| a[i * n + i]).sum();
            assert!((values / reps as f64 - trace).norm() < 1e-12 * n as f64);
            println!("decompose n = {n}: {:.3} ms", each * 1e3);
        }
    }

    #[test]
    fn schur_recovers_a_known_spectrum() {
        // Equal moduli (3, -3, 3i, -3i; 2 +- 2i and -2 + 2i), conjugate
        // pairs, a small one.
        let spectrum = [
            c(3.0, 0.0),
            c(-3.0, 0.0),
            c(0.0, 3.0),
            c(0.0, -3.0),
            c(1.0, 2.0),
            c(1.0, -2.0),
            c(2.0, 2.0),
            c(2.0, -2.0),
            c(-2.0, 2.0),
            c(-0.5, 0.5),
            c(0.05, 0.0),
            c(5.0, -1.0),
            c(-4.0, 0.25),
        ];
        let n = spectrum.len();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..4 {
            let mut s = random(&mut rng, n);
            for (k, z) in s.iter_mut().enumerate() {
                *z *= 0.5 / (n as f64).sqrt();
                if k % (n + 1) == 0 {
                    *z += ONE;
                }
            }
            let mut sd = s.clone();
            for i in 0..n {
                for j in 0..n {
                    sd[i * n + j] *= spectrum[j];
                }
            }
            let a = product(&sd, &inverse(&s, n), n);
            let d = decompose(&a, n).unwrap();
            let err = worst_match(&spectrum, &d.values);
            assert!(err < 1e-11, "{err:e}: {:?}", d.values);
            let r = measured(&a, n, &d);
            assert!(r[0] < 1e-12 && r[1] < 1e-12, "{r:?}");
        }
    }

    #[test]
    fn schur_triangular_diagonal_and_one_by_one() {
        // Diagonal: the values are the entries, the vectors unit vectors.
        let diag = [c(2.0, -1.0), c(0.0, 0.0), c(-7.5, 3.0), c(1e-3, 1e3)];
        let n = diag.len();
        let mut a = vec![ZERO; n * n];
        for (k, z) in diag.iter().enumerate() {
            a[k * n + k] = *z;
        }
        let d = decompose(&a, n).unwrap();
        assert_eq!(d.values, diag);
        for m in 0..n {
            for i in 0..n {
                let e = if i == m { ONE } else { ZERO };
                assert_eq!((d.right[m][i], d.left[m][i]), (e, e));
            }
        }
        // Upper triangular: the values are the diagonal, in order.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 8;
        let mut a = random(&mut rng, n);
        for i in 0..n {
            for j in 0..i {
                a[i * n + j] = ZERO;
            }
            a[i * n + i] = c(i as f64 - 3.5, 0.5 * i as f64);
        }
        let d = decompose(&a, n).unwrap();
        for (k, z) in d.values.iter().enumerate() {
            assert!((z - a[k * n + k]).norm() < 1e-14, "{k}: {z}");
        }
        let r = measured(&a, n, &d);
        assert!(r[0] < 1e-13 && r[1] < 1e-13 && r[2] < 1e-13, "{r:?}");
        // 1 x 1.
        let d = decompose(&[c(2.0, -3.0)], 1).unwrap();
        assert_eq!(
            (d.values[0], d.right[0][0], d.left[0][0]),
            (c(2.0, -3.0), ONE, ONE)
        );
    }

    /// The largest distance from conj(lambda) to the nearest computed
    /// value, relative to the largest |lambda|.
    fn conjugate_pairing(values: &[C]) -> f64 {
        let size = values.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        let gap = |z: &C| {
            values
                .iter()
                .map(|w| (w - z.conj()).norm())
                .fold(f64::INFINITY, f64::min)
        };
        values.iter().map(gap).fold(0.0, f64::max) / size
    }

    #[test]
    fn schur_real_matrices_give_conjugate_pairs() {
        let a = [ZERO, c(-3.0, 0.0), c(3.0, 0.0), ZERO];
        let d = decompose(&a, 2).unwrap();
        assert!(worst_match(&[c(0.0, 3.0), c(0.0, -3.0)], &d.values) < 1e-15);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 7;
        let a: Vec<C> = (0..n * n)
            .map(|_| c(rng.random_range(-1.0..1.0), 0.0))
            .collect();
        let d = decompose(&a, n).unwrap();
        let pairing = conjugate_pairing(&d.values);
        assert!(pairing < 1e-12, "{pairing:e}: {:?}", d.values);
        // Not a trivial case: some of them complex.
        let complex = d.values.iter().filter(|z| z.im.abs() > 0.1).count();
        assert!(complex >= 2, "{:?}", d.values);
        println!("real 7 x 7: conjugate pairing {pairing:.2e}, {complex} complex values");
    }

    /// [[0, I], [-K, -C]] (2 m x 2 m), K = diag(w^2), w from 1e1 to 1e7
    /// rad/s (log-spaced); C = G G^T (G random, entries below 0.3) plus the
    /// rank-one damper 5e3 u u^T, u = e_2 + 0.5 e_(m-3) (dense, positive
    /// semi-definite, one large entry: mode 2 overdamped). Gives the
    /// matrix, the w and C.
    fn oscillator(m: usize, seed: u64) -> (Vec<C>, Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let w: Vec<f64> = (0..m)
            .map(|j| 10f64.powf(1.0 + 6.0 * j as f64 / (m - 1) as f64))
            .collect();
        let g: Vec<f64> = (0..m * m).map(|_| rng.random_range(-0.3..0.3)).collect();
        let mut damping = vec![0.0; m * m];
        let mut u = vec![0.0; m];
        u[2] = 1.0;
        u[m - 3] = 0.5;
        for i in 0..m {
            for j in 0..m {
                let gg: f64 = (0..m).map(|k| g[i * m + k] * g[j * m + k]).sum();
                damping[i * m + j] = gg + 5e3 * u[i] * u[j];
            }
        }
        let n = 2 * m;
        let mut a = vec![ZERO; n * n];
        for i in 0..m {
            a[i * n + m + i] = ONE;
            a[(m + i) * n + i] = c(-w[i] * w[i], 0.0);
            for j in 0..m {
                a[(m + i) * n + m + j] = c(-damping[i * m + j], 0.0);
            }
        }
        (a, w, damping)
    }

    #[test]
    fn schur_damped_oscillator_over_six_decades() {
        for (m, seed) in [(10, 1), (20, 2)] {
            let n = 2 * m;
            let (a, w, damping) = oscillator(m, seed);
            for balanced in [true, false] {
                let d = decompose_with(&a, n, balanced).unwrap();
                let r = measured(&a, n, &d);
                // Identities: sum lambda = trace A = -trace C, prod lambda =
                // det A = det K = prod w^2 (as sums of logarithms).
                let trace: f64 = (0..m).map(|i| damping[i * m + i]).sum();
                let sum: C = d.values.iter().sum();
                let trace_err = (sum + trace).norm() / trace;
                let logs: f64 = d.values.iter().map(|z| z.norm().ln()).sum();
                let det_err = (logs - w.iter().map(|x| 2.0 * x.ln()).sum::<f64>()).abs();
                println!(
                    "oscillator n = {n}, balanced {balanced}: {}, trace {trace_err:.2e}, \
                     log det {det_err:.2e}",
                    sci(&r)
                );
                if balanced {
                    assert!(r[0] < 1e-10 && r[1] < 1e-10 && r[3] < 1e-14, "{r:?}");
                    assert!(
                        trace_err < 1e-10 && det_err < 1e-10,
                        "{trace_err:e} {det_err:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn schur_refuses_bad_input_and_defective_matrices() {
        let nan = [ONE, c(f64::NAN, 0.0), ZERO, ONE];
        match decompose(&nan, 2) {
            Err(Error::InvalidParameter { field, .. }) => assert_eq!(field, "matrix[0][1]"),
            other => panic!("{other:?}"),
        }
        let inf = [ONE, ZERO, c(0.0, f64::INFINITY), ONE];
        match decompose(&inf, 2) {
            Err(Error::InvalidParameter { field, .. }) => assert_eq!(field, "matrix[1][0]"),
            other => panic!("{other:?}"),
        }
        assert!(decompose(&[ONE; 3], 2).is_err());
        assert!(decompose(&[], 0).is_err());
        // The Jordan block: two equal eigenvalues, one eigenvector. Its
        // residual (2e-16) and biorthogonality (0) pass; V Lambda W^H = I
        // != A (the reconstruction 0.58, kappa(V) 5e15) refuses it.
        let jordan = [ONE, ONE, ZERO, ONE];
        match decompose(&jordan, 2) {
            Err(Error::Accuracy { reason }) => {
                println!("Jordan block: {reason}");
                assert!(reason.contains("||A - V Lambda W^H||_F"), "{reason}")
            }
            other => panic!("{other:?}"),
        }
        // A 3 x 3 Jordan block in a random basis (the QR iteration splits
        // the triple eigenvalue by about eps^(1/3)).
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let s = random(&mut rng, 3);
        let j3 = [
            c(2.0, 1.0),
            ONE,
            ZERO,
            ZERO,
            c(2.0, 1.0),
            ONE,
            ZERO,
            ZERO,
            c(2.0, 1.0),
        ];
        let a = product(&product(&s, &j3, 3), &inverse(&s, 3), 3);
        assert!(matches!(decompose(&a, 3), Err(Error::Accuracy { .. })));
    }

    #[test]
    fn schur_accepts_close_and_repeated_non_defective_eigenvalues() {
        // Close but distinct: kappa(V) about 2e3.
        let close = [ONE, ONE, ZERO, c(1.0 + 1e-3, 0.0)];
        let d = decompose(&close, 2).unwrap();
        assert!(worst_match(&[ONE, c(1.0 + 1e-3, 0.0)], &d.values) < 1e-15);
        // A triple eigenvalue with three eigenvectors: U diag U^H, U a
        // random Householder reflection.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let n = 5;
        let u: Vec<C> = (0..n).map(|_| random(&mut rng, 1)[0]).collect();
        let uu: f64 = u.iter().map(|z| z.norm_sqr()).sum();
        let mut h = vec![ZERO; n * n];
        for i in 0..n {
            for j in 0..n {
                let id = if i == j { ONE } else { ZERO };
                h[i * n + j] = id - u[i] * u[j].conj() * (2.0 / uu);
            }
        }
        let spectrum = [
            c(1.0, 1.0),
            c(1.0, 1.0),
            c(1.0, 1.0),
            c(-2.0, 0.0),
            c(0.5, 0.0),
        ];
        let mut hd = h.clone();
        for i in 0..n {
            for j in 0..n {
                hd[i * n + j] *= spectrum[j];
            }
        }
        let a = product(&hd, &adjoint(&h, n), n);
        let d = decompose(&a, n).unwrap();
        assert!(worst_match(&spectrum, &d.values) < 1e-14, "{:?}", d.values);
        let r = measured(&a, n, &d);
        assert!(r[0] < 1e-13 && r[1] < 1e-12, "{r:?}");
    }

    #[test]
    fn schur_cyclic_shift_needs_the_exceptional_shifts() {
        // The cyclic permutation: already Hessenberg and balanced, its
        // Wilkinson shifts are 0 and the plain iteration only permutes
        // it; the eigenvalues are the n-th roots of unity.
        for n in [2, 3, 8, 17] {
            let mut a = vec![ZERO; n * n];
            for i in 1..n {
                a[i * n + i - 1] = ONE;
            }
            a[n - 1] = ONE;
            let roots: Vec<C> = (0..n)
                .map(|k| C::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / n as f64))
                .collect();
            let d = decompose(&a, n).unwrap();
            assert!(
                worst_match(&roots, &d.values) < 1e-13,
                "{n}: {:?}",
                d.values
            );
            let r = measured(&a, n, &d);
            assert!(r[0] < 1e-13 && r[1] < 1e-13, "{n}: {r:?}");
        }
    }

    #[test]
    fn schur_zero_and_extreme_scales() {
        let d = decompose(&[ZERO; 9], 3).unwrap();
        assert_eq!(d.values, [ZERO; 3]);
        assert!(measured(&[ONE; 9], 3, &d)[1] == 0.0);
        // A matrix times 1e150 and 1e-150: the eigenvalues scale with it.
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let n = 6;
        let a = random(&mut rng, n);
        let base = decompose(&a, n).unwrap().values;
        for f in [1e150, 1e-150, 1e300] {
            let scaled: Vec<C> = a.iter().map(|z| z * f).collect();
            let d = decompose(&scaled, n).unwrap();
            let back: Vec<C> = d.values.iter().map(|z| z / f).collect();
            assert!(worst_match(&base, &back) < 1e-13, "{f:e}: {back:?}");
        }
    }
}
