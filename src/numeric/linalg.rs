//! The small dense linear algebra vector fitting needs, in real arithmetic:
//! least squares by Householder QR with column pivoting, and the eigenvalues
//! of a general real matrix (balancing, Hessenberg reduction, Francis
//! double-shift QR).

use num_complex::Complex64;

/// A dense real matrix stored by columns: element (r, c) at `data[c * rows + r]`.
#[derive(Debug, Clone)]
pub(crate) struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Matrix {
    /// The zero matrix of `rows` x `cols`.
    pub fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Column `c`, mutably.
    pub fn col_mut(&mut self, c: usize) -> &mut [f64] {
        &mut self.data[c * self.rows..(c + 1) * self.rows]
    }

    /// Column `c`.
    pub fn col(&self, c: usize) -> &[f64] {
        &self.data[c * self.rows..(c + 1) * self.rows]
    }
}

/// Relative size of a diagonal of R below which a column is taken as
/// dependent on the columns before it (after scaling every column to unit
/// norm) and its unknown is set to zero (the basic least-squares solution).
const RANK_TOLERANCE: f64 = 1e-13;

/// min ||A x - b||_2 by Householder QR with column pivoting (Golub & Van
/// Loan, section 5.4.1), every column scaled to unit norm first. Columns
/// whose pivot falls below [`RANK_TOLERANCE`] of the first are dropped
/// (their unknowns are 0). `b` has `a.rows` entries; the result `a.cols`.
pub(crate) fn least_squares(mut a: Matrix, mut b: Vec<f64>) -> Vec<f64> {
    let (m, n) = (a.rows, a.cols);
    debug_assert_eq!(b.len(), m);
    let scale: Vec<f64> = (0..n)
        .map(|c| {
            let norm = norm2(a.col(c));
            if norm > 0.0 { 1.0 / norm } else { 1.0 }
        })
        .collect();
    for (c, &s) in scale.iter().enumerate() {
        a.col_mut(c).iter_mut().for_each(|x| *x *= s);
    }
    let mut perm: Vec<usize> = (0..n).collect();
    let steps = m.min(n);
    let mut diag: Vec<f64> = vec![0.0; steps];
    let mut rank = 0;
    for k in 0..steps {
        let (pivot, norm) = pivot_column(&a, k);
        if pivot != k {
            for r in 0..m {
                a.data.swap(k * m + r, pivot * m + r);
            }
            perm.swap(k, pivot);
        }
        // The pivot's norm2 is that of column k's rows k.. after the swap.
        let Some((v, tau, alpha)) = reflector(&a.col(k)[k..], norm) else {
            break;
        };
        if k > 0 && alpha.abs() <= RANK_TOLERANCE * diag[0].abs() {
            break;
        }
        diag[k] = alpha;
        rank = k + 1;
        reflect_columns(&v, tau, &mut a, k);
        reflect(&v, tau, &mut b[k..]);
        // Column k below the diagonal is now zero; R_kk = alpha.
    }
    // Back substitution on R[0..rank, 0..rank] y = (Q^T b)[0..rank].
    let mut y = vec![0.0; rank];
    for k in (0..rank).rev() {
        let mut acc = b[k];
        for (j, &yj) in y.iter().enumerate().skip(k + 1) {
            acc -= a.col(j)[k] * yj;
        }
        y[k] = acc / diag[k];
    }
    let mut x = vec![0.0; n];
    for (k, &yk) in y.iter().enumerate() {
        x[perm[k]] = yk * scale[perm[k]];
    }
    x
}

/// The column c in k.. of the largest norm2 of rows k.. (on a tie the last
/// such column, as `Iterator::max_by` picks with `f64::total_cmp`), each
/// norm computed once: `(c, norm)`; k itself (norm 0) where no column is
/// left.
fn pivot_column(a: &Matrix, k: usize) -> (usize, f64) {
    if k >= a.cols {
        return (k, 0.0);
    }
    let norms = column_norms(a, k);
    let (mut best, mut largest) = (k, norms[0]);
    for (c, &norm) in (k + 1..).zip(&norms[1..]) {
        if largest.total_cmp(&norm) != std::cmp::Ordering::Greater {
            (best, largest) = (c, norm);
        }
    }
    (best, largest)
}

/// norm2 of rows k.. of every column from k on, four columns at a time
/// ([`norm2_4`]).
fn column_norms(a: &Matrix, k: usize) -> Vec<f64> {
    let m = a.rows.max(1);
    let mut out = Vec::with_capacity(a.cols - k);
    let mut groups = a.data[k * m..].chunks_exact(4 * m);
    for four in groups.by_ref() {
        let col = |j: usize| &four[j * m + k..(j + 1) * m];
        out.extend(norm2_4([col(0), col(1), col(2), col(3)]));
    }
    for c in groups.remainder().chunks_exact(m) {
        out.push(norm2(&c[k..]));
    }
    out
}

/// [`norm2`] of four vectors of one length at once: the same operations
/// on each, in the same order (four independent sums instead of one chain
/// of dependent additions).
fn norm2_4(v: [&[f64]; 4]) -> [f64; 4] {
    let rows = || v[0].iter().zip(v[1]).zip(v[2]).zip(v[3]);
    let mut big = [0.0f64; 4];
    for (((a, b), c), e) in rows() {
        big[0] = big[0].max(a.abs());
        big[1] = big[1].max(b.abs());
        big[2] = big[2].max(c.abs());
        big[3] = big[3].max(e.abs());
    }
    // The start of `Iterator::sum` on f64 (what `norm2` folds from).
    let zero: f64 = std::iter::empty::<f64>().sum();
    let mut sum = [zero; 4];
    for (((a, b), c), e) in rows() {
        sum[0] += (a / big[0]).powi(2);
        sum[1] += (b / big[1]).powi(2);
        sum[2] += (c / big[2]).powi(2);
        sum[3] += (e / big[3]).powi(2);
    }
    std::array::from_fn(|l| {
        if big[l] == 0.0 || !big[l].is_finite() {
            big[l]
        } else {
            big[l] * sum[l].sqrt()
        }
    })
}

fn norm2(v: &[f64]) -> f64 {
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    big * v.iter().map(|x| (x / big).powi(2)).sum::<f64>().sqrt()
}

/// The Householder reflector P = I - tau v v^T with P x = alpha e_1:
/// `(v, tau, alpha)`, or `None` where x = 0.
fn householder(x: &[f64]) -> Option<(Vec<f64>, f64, f64)> {
    reflector(x, norm2(x))
}

/// [`householder`] given `norm` = norm2(x).
fn reflector(x: &[f64], norm: f64) -> Option<(Vec<f64>, f64, f64)> {
    if norm == 0.0 {
        return None;
    }
    let alpha = if x[0] > 0.0 { -norm } else { norm };
    let mut v = x.to_vec();
    v[0] -= alpha;
    let vv: f64 = v.iter().map(|t| t * t).sum();
    Some((v, 2.0 / vv, alpha))
}

/// y <- (I - tau v v^T) y.
fn reflect(v: &[f64], tau: f64, y: &mut [f64]) {
    let d: f64 = v.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
    let f = tau * d;
    for (yi, vi) in y.iter_mut().zip(v) {
        *yi -= f * vi;
    }
}

/// Rows k.. of every column after k of `a` <- (I - tau v v^T) themselves:
/// [`reflect`] on each column, four columns at a time with their dot
/// products interleaved (each still summed in row order from the same
/// start, so every value is the same to the bit; four independent sums
/// instead of one chain of dependent additions).
fn reflect_columns(v: &[f64], tau: f64, a: &mut Matrix, k: usize) {
    let m = a.rows;
    let mut rest = &mut a.data[(k + 1) * m..];
    while rest.len() >= 4 * m {
        let (four, tail) = rest.split_at_mut(4 * m);
        let (c0, r) = four.split_at_mut(m);
        let (c1, r) = r.split_at_mut(m);
        let (c2, c3) = r.split_at_mut(m);
        reflect4(
            v,
            tau,
            [&mut c0[k..], &mut c1[k..], &mut c2[k..], &mut c3[k..]],
        );
        rest = tail;
    }
    for c in rest.chunks_exact_mut(m.max(1)) {
        reflect(v, tau, &mut c[k..]);
    }
}

/// [`reflect`] on four vectors at once, the same operations on each.
fn reflect4(v: &[f64], tau: f64, [y0, y1, y2, y3]: [&mut [f64]; 4]) {
    // The start of `Iterator::sum` on f64 (what `reflect` folds from).
    let zero: f64 = std::iter::empty::<f64>().sum();
    let mut d = [zero; 4];
    let rows = v
        .iter()
        .zip(y0.iter())
        .zip(y1.iter())
        .zip(y2.iter())
        .zip(y3.iter());
    for ((((vi, a), b), c), e) in rows {
        d[0] += vi * a;
        d[1] += vi * b;
        d[2] += vi * c;
        d[3] += vi * e;
    }
    for (y, d) in [y0, y1, y2, y3].into_iter().zip(d) {
        let f = tau * d;
        for (yi, vi) in y.iter_mut().zip(v) {
            *yi -= f * vi;
        }
    }
}

/// The eigenvalues of the real `n` x `n` matrix `h` (row-major), complex
/// ones in exact conjugate pairs (from the 2 x 2 blocks of the real Schur
/// form); `None` if the QR iteration does not converge (60 iterations per
/// eigenvalue).
pub(crate) fn eigenvalues(mut h: Vec<f64>, n: usize) -> Option<Vec<Complex64>> {
    debug_assert_eq!(h.len(), n * n);
    balance(&mut h, n);
    hessenberg(&mut h, n);
    francis(&mut h, n)
}

/// Parlett-Reinsch balancing by powers of 2 (a similarity: the eigenvalues
/// are unchanged, their condition improved).
fn balance(h: &mut [f64], n: usize) {
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += h[j * n + i].abs();
                r += h[i * n + j].abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut f, s) = (1.0, c + r);
            let (mut cc, rr) = (c, r);
            while cc < rr / 2.0 {
                f *= 2.0;
                cc *= 4.0;
            }
            while cc > rr * 2.0 {
                f /= 2.0;
                cc /= 4.0;
            }
            if (c * f + r / f) < 0.95 * s {
                done = false;
                for j in 0..n {
                    h[i * n + j] /= f;
                    h[j * n + i] *= f;
                }
            }
        }
    }
}

/// Reduction to upper Hessenberg form by Householder similarities.
fn hessenberg(h: &mut [f64], n: usize) {
    for k in 0..n.saturating_sub(2) {
        let x: Vec<f64> = (k + 1..n).map(|r| h[r * n + k]).collect();
        let Some((v, tau, _)) = householder(&x) else {
            continue;
        };
        // Left: rows k+1.., all columns from k.
        for c in k..n {
            let d: f64 = (0..v.len()).map(|i| v[i] * h[(k + 1 + i) * n + c]).sum();
            for (i, vi) in v.iter().enumerate() {
                h[(k + 1 + i) * n + c] -= tau * d * vi;
            }
        }
        // Right: all rows, columns k+1...
        for r in 0..n {
            let d: f64 = (0..v.len()).map(|i| h[r * n + k + 1 + i] * v[i]).sum();
            for (i, vi) in v.iter().enumerate() {
                h[r * n + k + 1 + i] -= tau * d * vi;
            }
        }
        for r in k + 2..n {
            h[r * n + k] = 0.0;
        }
    }
}

/// The eigenvalues of a 2 x 2 block [[a, b], [c, d]].
fn eig2(a: f64, b: f64, c: f64, d: f64) -> [Complex64; 2] {
    let p = 0.5 * (a + d);
    let q = 0.5 * (a - d);
    let disc = q * q + b * c;
    if disc >= 0.0 {
        let root = disc.sqrt();
        let l1 = if p >= 0.0 { p + root } else { p - root };
        let det = a * d - b * c;
        let l2 = if l1 != 0.0 { det / l1 } else { p - (l1 - p) };
        [Complex64::new(l1, 0.0), Complex64::new(l2, 0.0)]
    } else {
        let im = (-disc).sqrt();
        [Complex64::new(p, im), Complex64::new(p, -im)]
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix (eigenvalues only:
/// each step works on the active unreduced block alone).
fn francis(h: &mut [f64], n: usize) -> Option<Vec<Complex64>> {
    let at = |r: usize, c: usize| r * n + c;
    let norm: f64 = h
        .iter()
        .map(|x| x.abs())
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    let mut eig = Vec::with_capacity(n);
    let mut hi = n as isize - 1;
    let mut iterations = 0;
    while hi >= 0 {
        let m = hi as usize;
        // The start of the unreduced block ending at m.
        let mut l = m;
        while l > 0 {
            let s = h[at(l - 1, l - 1)].abs() + h[at(l, l)].abs();
            let s = if s == 0.0 { norm } else { s };
            if h[at(l, l - 1)].abs() <= f64::EPSILON * s {
                h[at(l, l - 1)] = 0.0;
                break;
            }
            l -= 1;
        }
        if l == m {
            eig.push(Complex64::new(h[at(m, m)], 0.0));
            hi -= 1;
            iterations = 0;
            continue;
        }
        if l + 1 == m {
            let e = eig2(
                h[at(m - 1, m - 1)],
                h[at(m - 1, m)],
                h[at(m, m - 1)],
                h[at(m, m)],
            );
            eig.extend(e);
            hi -= 2;
            iterations = 0;
            continue;
        }
        iterations += 1;
        if iterations > 60 {
            return None;
        }
        francis_step(h, n, l, m, iterations);
    }
    Some(eig)
}

/// One implicit double-shift step on the block rows/columns l..=m (m >= l + 2).
fn francis_step(h: &mut [f64], n: usize, l: usize, m: usize, iteration: usize) {
    let at = |r: usize, c: usize| r * n + c;
    let (s, t) = if iteration.is_multiple_of(10) {
        // An exceptional shift breaks a cycle.
        let x = h[at(m, m - 1)].abs() + h[at(m - 1, m - 2)].abs();
        (1.5 * x, x * x)
    } else {
        let (a, b) = (h[at(m - 1, m - 1)], h[at(m - 1, m)]);
        let (c, d) = (h[at(m, m - 1)], h[at(m, m)]);
        (a + d, a * d - b * c)
    };
    // First column of (H - k1)(H - k2) = H^2 - s H + t.
    let (h00, h01, h10, h11, h21) = (
        h[at(l, l)],
        h[at(l, l + 1)],
        h[at(l + 1, l)],
        h[at(l + 1, l + 1)],
        h[at(l + 2, l + 1)],
    );
    let mut x = h00 * h00 + h01 * h10 - s * h00 + t;
    let mut y = h10 * (h00 + h11 - s);
    let mut z = h10 * h21;
    for k in l..=m - 2 {
        if let Some((v, tau, _)) = householder(&[x, y, z]) {
            apply_similarity(h, n, (l, m), k, &v, tau);
        }
        x = h[at(k + 1, k)];
        y = h[at(k + 2, k)];
        if k + 3 <= m {
            z = h[at(k + 3, k)];
        }
    }
    // The last, 2 x 2 reflector on rows m-1, m.
    if let Some((v, tau, _)) = householder(&[x, y]) {
        apply_similarity(h, n, (l, m), m - 1, &v, tau);
    }
}

/// H <- P H P on the block (l, m), P the reflector acting on rows/columns
/// k..k+v.len().
fn apply_similarity(
    h: &mut [f64],
    n: usize,
    (l, m): (usize, usize),
    k: usize,
    v: &[f64],
    tau: f64,
) {
    let at = |r: usize, c: usize| r * n + c;
    let len = v.len();
    let first = if k > l { k - 1 } else { l };
    for c in first..=m {
        let d: f64 = (0..len).map(|i| v[i] * h[at(k + i, c)]).sum();
        for (i, vi) in v.iter().enumerate() {
            h[at(k + i, c)] -= tau * d * vi;
        }
    }
    let last = (k + len).min(m);
    for r in l..=last {
        let d: f64 = (0..len).map(|i| h[at(r, k + i)] * v[i]).sum();
        for (i, vi) in v.iter().enumerate() {
            h[at(r, k + i)] -= tau * d * vi;
        }
    }
    if k > l {
        for i in 1..len {
            h[at(k + i, k - 1)] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The companion matrix of prod (x - r_i) has the r_i as eigenvalues.
    fn companion(roots: &[Complex64]) -> Vec<f64> {
        let mut poly = vec![Complex64::new(1.0, 0.0)];
        for r in roots {
            let mut next = vec![Complex64::new(0.0, 0.0); poly.len() + 1];
            for (i, c) in poly.iter().enumerate() {
                next[i] += *c;
                next[i + 1] -= *c * r;
            }
            poly = next;
        }
        let n = roots.len();
        let mut h = vec![0.0; n * n];
        for j in 0..n {
            h[j] = -poly[j + 1].re;
        }
        for i in 1..n {
            h[i * n + i - 1] = 1.0;
        }
        h
    }

    #[test]
    fn eigenvalues_of_a_companion_matrix_are_its_roots() {
        let roots = [
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
            Complex64::new(-0.5, 0.0),
            Complex64::new(0.3, 0.7),
            Complex64::new(0.3, -0.7),
            Complex64::new(2.5, 0.0),
        ];
        let mut eig = eigenvalues(companion(&roots), roots.len()).unwrap();
        assert_eq!(eig.len(), roots.len());
        for r in roots {
            let (i, d) = eig
                .iter()
                .enumerate()
                .map(|(i, e)| (i, (e - r).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            // A companion matrix of degree 6 with roots of order 1: 1e-12 is
            // far above its condition times the unit round-off.
            assert!(d < 1e-12, "{r}: {d}");
            eig.remove(i);
        }
    }

    /// Trace and determinant of a pseudo-random 12 x 12 matrix: the sum and
    /// product of its eigenvalues; complex ones come in exact conjugate pairs.
    #[test]
    fn eigenvalues_keep_trace_and_determinant() {
        let n = 12;
        let mut state = 7u64;
        let h: Vec<f64> = (0..n * n)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let eig = eigenvalues(h.clone(), n).unwrap();
        let trace: f64 = (0..n).map(|i| h[i * n + i]).sum();
        let sum: Complex64 = eig.iter().sum();
        assert!((sum.re - trace).abs() < 1e-12 && sum.im.abs() < 1e-12);
        let product: Complex64 = eig.iter().product();
        let det = determinant(h, n);
        assert!(
            (product.re - det).abs() < 1e-12 * det.abs().max(1.0),
            "{product} {det}"
        );
        for e in eig.iter().filter(|e| e.im > 0.0) {
            assert!(eig.iter().any(|f| *f == e.conj()));
        }
    }

    fn determinant(mut a: Vec<f64>, n: usize) -> f64 {
        let mut det = 1.0;
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
                .unwrap();
            if p != k {
                for c in 0..n {
                    a.swap(k * n + c, p * n + c);
                }
                det = -det;
            }
            det *= a[k * n + k];
            for r in k + 1..n {
                let f = a[r * n + k] / a[k * n + k];
                for c in k..n {
                    a[r * n + c] -= f * a[k * n + c];
                }
            }
        }
        det
    }

    /// The pivot is the column `max_by` over the norms picks (the last of
    /// equal ones), on columns with ties, zeros, signed zeros and a NaN.
    #[test]
    fn pivot_column_is_the_last_largest_norm() {
        let cols: [[f64; 3]; 7] = [
            [9.0, 1.0, 0.0],
            [0.0, 3.0, 4.0],
            [9.0, 0.0, -0.0],
            [0.0, -4.0, 3.0],
            [9.0, 2.0, 1.0],
            [0.0, 0.0, 0.0],
            [0.0, 2.0, 1.0],
        ];
        let mut a = Matrix::zeros(3, cols.len());
        for (c, v) in cols.iter().enumerate() {
            a.col_mut(c).copy_from_slice(v);
        }
        let by_max = |a: &Matrix, k: usize| {
            (k..a.cols)
                .max_by(|&i, &j| norm2(&a.col(i)[k..]).total_cmp(&norm2(&a.col(j)[k..])))
                .unwrap()
        };
        for k in 0..3 {
            let (c, norm) = pivot_column(&a, k);
            assert_eq!(c, by_max(&a, k), "k = {k}");
            assert_eq!(norm.to_bits(), norm2(&a.col(c)[k..]).to_bits());
        }
        // Rows 1..: norms 5 at columns 1 and 3 (the last, 3, wins).
        assert_eq!(pivot_column(&a, 1), (3, 5.0));
        a.col_mut(2)[2] = f64::NAN;
        for k in 0..3 {
            assert_eq!(pivot_column(&a, k).0, by_max(&a, k), "NaN, k = {k}");
        }
        assert_eq!(pivot_column(&a, 7), (7, 0.0));
        // The grouped norms are norm2's, bit for bit (NaN, zeros, a group
        // of four and a remainder).
        for k in 0..3 {
            let got: Vec<u64> = column_norms(&a, k).iter().map(|x| x.to_bits()).collect();
            let want: Vec<u64> = (k..a.cols)
                .map(|c| norm2(&a.col(c)[k..]).to_bits())
                .collect();
            assert_eq!(got, want, "k = {k}");
        }
    }

    /// The grouped reflection gives every bit of the one-by-one
    /// [`reflect`], signed zeros and column counts not a multiple of 4
    /// included.
    #[test]
    fn reflect_columns_is_reflect_on_each_column() {
        let (m, n) = (9, 12);
        let mut state = 3u64;
        let mut a = Matrix::zeros(m, n);
        for x in a.data.iter_mut() {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            *x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        }
        // A column of signed zeros: its dot product and update keep their
        // signs only if the sums start where `reflect`'s do.
        a.col_mut(6).iter_mut().for_each(|x| *x = -0.0);
        for k in 0..4 {
            let (v, tau, _) = householder(&a.col(k)[k..]).unwrap();
            let mut want = a.clone();
            for c in k + 1..n {
                reflect(&v, tau, &mut want.col_mut(c)[k..]);
            }
            let mut got = a.clone();
            reflect_columns(&v, tau, &mut got, k);
            let bits = |x: &Matrix| x.data.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "k = {k}");
            a = want;
        }
    }

    /// An overdetermined consistent system is solved exactly; a rank-deficient
    /// one gives a solution with the same (least) residual.
    #[test]
    fn least_squares_solves_consistent_and_deficient_systems() {
        let (m, n) = (20, 5);
        let mut a = Matrix::zeros(m, n);
        for r in 0..m {
            for c in 0..n {
                a.col_mut(c)[r] = ((r + 1) as f64 * (0.37 + 0.21 * c as f64) + c as f64).sin()
                    * 10f64.powi(c as i32);
            }
        }
        let x_true = [1.0, -2.0, 0.5, 3.0, -1.0];
        let b: Vec<f64> = (0..m)
            .map(|r| (0..n).map(|c| a.col(c)[r] * x_true[c]).sum())
            .collect();
        let x = least_squares(a.clone(), b.clone());
        for (xi, ti) in x.iter().zip(x_true) {
            assert!((xi - ti).abs() < 1e-10 * ti.abs(), "{xi} {ti}");
        }
        // Duplicate a column: the fitted values stay exact.
        let mut d = Matrix::zeros(m, n + 1);
        d.data[..m * n].copy_from_slice(&a.data);
        let c0 = a.col(0).to_vec();
        d.col_mut(n).copy_from_slice(&c0);
        let y = least_squares(d.clone(), b.clone());
        for (r, br) in b.iter().enumerate() {
            let fit: f64 = (0..=n).map(|c| d.col(c)[r] * y[c]).sum();
            assert!((fit - br).abs() < 1e-9 * br.abs().max(1.0));
        }
    }
}
