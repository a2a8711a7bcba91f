//! Stage I of figure 1 from physical data: the wheel on the contact spring on
//! a lumped rail, and its modes in the form eq (1)-(3) needs.
//!
//! Degrees of freedom, all vertical, positive up: x_0 the wheel (mass m_w),
//! x_1 the rail at the contact (mass m_1), x_2 ... x_N further rail or
//! support masses (sleeper, ballast). The wheel rests on the contact spring
//! k_c; layer j (mass m_j) rests on its own spring k_j, which joins it to
//! layer j + 1, the last one to the ground:
//!
//! ```text
//! m_w --k_c-- m_1 --k_1-- m_2 --k_2-- ... m_N --k_N-- ground
//! ```
//!
//! The wheel carries no spring of its own (a free wheel mass: the primary
//! suspension is far softer than k_c and is left out). With the rail profile
//! z (height, up) the contact compression is x_1 + z - x_0, so
//! M x'' + K x = k_c z d with d = e_0 - e_1. For a mode phi_i (K phi = w^2 M
//! phi) scaled to unit rail displacement at the contact (`phi_i[1] = 1`),
//! m_i = phi_i^T M phi_i and `p_i = phi_i[0]`, the modal equation is eq (1):
//! y_i'' + w_i^2 y_i = (k_c / m_i)(p_i - 1) z.
//!
//! The static identity sum_i K_ci / w_i^2 = 1 holds by construction: the
//! spectral form K^-1 = sum_i phi_i phi_i^T / (m_i w_i^2) gives
//! sum_i k_c (1 - p_i)^2 / (m_i w_i^2) = k_c d^T K^-1 d, and K e_0 = k_c d
//! (the wheel's column of K), so K^-1 d = e_0 / k_c and k_c d^T K^-1 d =
//! d^T e_0 = 1. The computed modes satisfy it to the eigen-solver's accuracy.
//!
//! The eigenproblem is solved as the symmetric standard problem
//! H = M^-1/2 K M^-1/2 (M is diagonal) by cyclic Jacobi rotations
//! ([`symmetric_eigen`]); the systems have a few degrees of freedom.

use crate::error::{Error, Result, require_positive};

pub use crate::layers::Layer;

/// One undamped mode of the wheel/rail chain, scaled to unit rail
/// displacement at the contact.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedMode {
    /// Natural angular frequency w_i, rad/s.
    pub angular_frequency: f64,
    /// Modal mass m_i = phi^T M phi, kg (eq 1).
    pub modal_mass: f64,
    /// Wheel participation p_i = wheel / rail displacement (eq 2).
    pub wheel_participation: f64,
    /// Share of the mode's kinetic energy in the wheel, m_w p_i^2 / m_i
    /// (in [0, 1]); the wheel-dominated "contact" mode has the largest.
    pub wheel_energy_fraction: f64,
    /// The whole shape phi (wheel first, then the layers), `phi[1] = 1`.
    pub shape: Vec<f64>,
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (`vectors[i]` belongs
/// to `values[i]`) of a real symmetric matrix, by cyclic Jacobi rotations.
///
/// The sweep stops when every off-diagonal entry satisfies
/// |h_pq| <= eps sqrt(|h_pp h_qq|) (the stopping rule of Demmel & Veselic
/// 1992, which for positive definite matrices gives eigenvalues to high
/// *relative* accuracy, the small ones included). Errors if the matrix is not
/// square, not symmetric, not finite, or if 100 sweeps do not converge
/// (Jacobi converges quadratically; a handful of sweeps is normal).
pub fn symmetric_eigen(matrix: &[Vec<f64>]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let n = matrix.len();
    if n == 0 || matrix.iter().any(|r| r.len() != n) {
        return Err(Error::invalid("matrix", n, "must be square and non-empty"));
    }
    let mut a: Vec<Vec<f64>> = matrix.to_vec();
    check_finite_symmetric(&a)?;
    let mut v = vec![vec![0.0; n]; n];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let mut converged = n == 1;
    for _sweep in 0..100 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                rotated |= jacobi_rotation(&mut a, &mut v, p, q);
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::Accuracy {
            reason: "the Jacobi eigen-solver did not converge in 100 sweeps".into(),
        });
    }
    Ok(sorted_eigenpairs(&a, &v))
}

/// Refuses a square matrix with an entry that is not finite, or with
/// |a_ij - a_ji| > 1e-14 max(|a_ij|, |a_ji|) (not symmetric); the error
/// names `matrix[i][j]` (0-based).
#[allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra
fn check_finite_symmetric(a: &[Vec<f64>]) -> Result<()> {
    let n = a.len();
    for i in 0..n {
        for j in 0..n {
            if !a[i][j].is_finite() {
                return Err(Error::invalid(
                    format!("matrix[{i}][{j}]"),
                    a[i][j],
                    "not finite",
                ));
            }
            let scale = a[i][j].abs().max(a[j][i].abs());
            if (a[i][j] - a[j][i]).abs() > 1e-14 * scale {
                return Err(Error::invalid(
                    format!("matrix[{i}][{j}]"),
                    a[i][j],
                    "not symmetric",
                ));
            }
        }
    }
    Ok(())
}

/// One Jacobi rotation in the (p, q) plane (p < q) of [`symmetric_eigen`]:
/// zeroes a_pq and a_qp, updating `a` (A <- J^T A J) and the accumulated
/// eigenvectors `v` (V <- V J). Returns false, without rotating (a_pq set to
/// zero), when |a_pq| <= eps sqrt(|a_pp a_qq|) already (Demmel & Veselic).
#[allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra
fn jacobi_rotation(a: &mut [Vec<f64>], v: &mut [Vec<f64>], p: usize, q: usize) -> bool {
    let n = a.len();
    let apq = a[p][q];
    let bound = f64::EPSILON * (a[p][p] * a[q][q]).abs().sqrt();
    if apq.abs() <= bound || apq == 0.0 {
        a[p][q] = 0.0;
        a[q][p] = 0.0;
        return false;
    }
    // Rutishauser's stable rotation: theta = (a_qq - a_pp) / (2 a_pq),
    // t = sign(theta) / (|theta| + sqrt(theta^2 + 1)).
    let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
    let t = if theta.is_infinite() {
        1.0 / (2.0 * theta)
    } else {
        theta.signum() / (theta.abs() + theta.hypot(1.0))
    };
    let c = 1.0 / t.hypot(1.0);
    let s = t * c;
    let tau = s / (1.0 + c);
    a[p][p] -= t * apq;
    a[q][q] += t * apq;
    a[p][q] = 0.0;
    a[q][p] = 0.0;
    for r in 0..n {
        if r != p && r != q {
            let arp = a[r][p];
            let arq = a[r][q];
            a[r][p] = arp - s * (arq + tau * arp);
            a[p][r] = a[r][p];
            a[r][q] = arq + s * (arp - tau * arq);
            a[q][r] = a[r][q];
        }
    }
    for row in v.iter_mut() {
        let vp = row[p];
        let vq = row[q];
        row[p] = vp - s * (vq + tau * vp);
        row[q] = vq + s * (vp - tau * vq);
    }
    true
}

/// The eigenvalues (the diagonal of the converged `a`), ascending, and
/// their eigenvectors (the matching columns of `v`).
fn sorted_eigenpairs(a: &[Vec<f64>], v: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let values = order.iter().map(|&i| a[i][i]).collect();
    // Column i of v is the eigenvector of a[i][i].
    let vectors = order
        .iter()
        .map(|&i| (0..n).map(|r| v[r][i]).collect())
        .collect();
    (values, vectors)
}

/// Largest admissible |p_i|: the rail at the contact must move at least 1e-8
/// as much as the wheel. A mode whose rail displacement at the contact is
/// (nearly) zero while the wheel moves (a node of the rail at the contact,
/// e.g. when sqrt(k_c / m_w) coincides with a mode of the chain below a
/// held rail) cannot be scaled to unit rail displacement: m_i and p_i grow
/// without bound and, at rounding level, carry no digits. The eigenvector's
/// components carry absolute errors of a few 1e-16 of its norm, so at
/// |p_i| <= 1e8 the rail component keeps about 8 good digits.
///
/// Modes in which wheel and rail both hardly move (a mass deep in the chain
/// vibrating alone) are *not* refused: their p_i follows from the wheel's
/// equation, p_i = k_c / (k_c - m_w w_i^2), their m_i is large and their
/// share of the contact force, K_ci / w_i^2, is correspondingly small.
pub const MAX_WHEEL_PARTICIPATION: f64 = 1e8;

/// Mass matrix diagonal and stiffness matrix of the chain (wheel first).
pub fn chain_matrices(
    wheel_mass: f64,
    contact_stiffness: f64,
    layers: &[Layer],
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = layers.len() + 1;
    let mut mass = vec![wheel_mass];
    mass.extend(layers.iter().map(|l| l.mass));
    let mut k = vec![vec![0.0; n]; n];
    // Springs: between dof j and j+1 with stiffness s_j; s_0 = k_c, s_j =
    // layers[j-1].stiffness; the last layer's spring goes to the ground.
    let mut springs = vec![contact_stiffness];
    springs.extend(layers.iter().map(|l| l.stiffness));
    for (j, &s) in springs.iter().enumerate() {
        k[j][j] += s;
        if j + 1 < n {
            k[j + 1][j + 1] += s;
            k[j][j + 1] -= s;
            k[j + 1][j] -= s;
        }
    }
    (mass, k)
}

/// An error of [`symmetric_eigen`] on the chain's matrix
/// H = M^(-1/2) K M^(-1/2) (named `matrix[i][j]`, 0-based) told in the
/// file's keys: degree of freedom 0 is the wheel (`wheel_mass` on the
/// contact spring k_c), i >= 1 the rail layer `rail.layer[i]`. Other
/// errors pass unchanged.
fn in_chain_terms(e: Error, wheel_mass: f64, contact_stiffness: f64, layers: &[Layer]) -> Error {
    let Error::InvalidParameter {
        field,
        value,
        reason,
    } = &e
    else {
        return e;
    };
    let Some(i) = field
        .strip_prefix("matrix[")
        .and_then(|t| t.split(']').next())
        .and_then(|t| t.parse::<usize>().ok())
    else {
        return e;
    };
    let keys = match i.checked_sub(1).and_then(|j| layers.get(j).map(|l| (j, l))) {
        None => format!(
            "wheel_mass = {wheel_mass:e} kg on the contact stiffness k_c = {contact_stiffness:e} N/m"
        ),
        Some((j, l)) => format!(
            "rail.layer[{n}].mass = {:e} kg, rail.layer[{n}].stiffness = {:e} N/m",
            l.mass,
            l.stiffness,
            n = j + 1
        ),
    };
    Error::refused(format!(
        "the stiffness over mass of the chain at {keys} is {value} ({reason}): these masses and \
         stiffnesses are outside double precision (check their units: kg and N/m)"
    ))
}

/// The modes of the wheel/rail chain, ascending in frequency, scaled to unit
/// rail displacement at the contact. Field paths in errors use
/// `rail.layer[j]` (1-based). Refuses ([`Error::Accuracy`]) a mode whose
/// rail displacement at the contact is nearly zero while the wheel moves (see
/// [`MAX_WHEEL_PARTICIPATION`]): eq (1)-(3) cannot represent it with finite
/// m_i, p_i.
pub fn chain_modes(
    wheel_mass: f64,
    contact_stiffness: f64,
    layers: &[Layer],
) -> Result<Vec<LumpedMode>> {
    check_chain(wheel_mass, contact_stiffness, layers)?;
    let (mass, k) = chain_matrices(wheel_mass, contact_stiffness, layers);
    let n = mass.len();
    let inv_sqrt: Vec<f64> = mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let h: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| k[i][j] * inv_sqrt[i] * inv_sqrt[j])
                .collect()
        })
        .collect();
    let (values, vectors) = symmetric_eigen(&h)
        .map_err(|e| in_chain_terms(e, wheel_mass, contact_stiffness, layers))?;
    let mut modes = Vec::with_capacity(n);
    for (i, (lambda, v)) in values.iter().zip(&vectors).enumerate() {
        modes.push(chain_mode(i, *lambda, v, &inv_sqrt, wheel_mass)?);
    }
    Ok(modes)
}

/// The inputs of [`chain_modes`] checked: m_w (kg) and k_c (N/m) > 0, at
/// least one layer, each layer's mass (kg) and stiffness (N/m) > 0 (named
/// `rail.layer[j]`, 1-based).
fn check_chain(wheel_mass: f64, contact_stiffness: f64, layers: &[Layer]) -> Result<()> {
    require_positive("wheel_mass", wheel_mass)?;
    require_positive("contact_stiffness", contact_stiffness)?;
    if layers.is_empty() {
        return Err(Error::invalid(
            "rail.layer",
            "[]",
            "at least one rail layer (the rail at the contact) is required",
        ));
    }
    for (j, l) in layers.iter().enumerate() {
        require_positive(&format!("rail.layer[{}].mass", j + 1), l.mass)?;
        require_positive(&format!("rail.layer[{}].stiffness", j + 1), l.stiffness)?;
    }
    Ok(())
}

/// Mode `i` (0-based) of the chain from the eigenpair (`lambda` = w_i^2,
/// rad^2/s^2; `v` of unit norm) of H = M^-1/2 K M^-1/2, `inv_sqrt` the
/// diagonal of M^-1/2 (kg^-1/2): phi = M^-1/2 v scaled to phi[1] = 1, the
/// modal mass m_i = |v|^2 / phi_rail^2 (kg, eq 1), p_i = phi[0] (eq 2).
/// Refuses ([`Error::Accuracy`]) a non-positive eigenvalue, a rail
/// displacement at the contact below 1 / [`MAX_WHEEL_PARTICIPATION`] of the
/// wheel's, and a modal mass that overflows.
fn chain_mode(
    i: usize,
    lambda: f64,
    v: &[f64],
    inv_sqrt: &[f64],
    wheel_mass: f64,
) -> Result<LumpedMode> {
    let n = v.len();
    if lambda.is_nan() || lambda <= 0.0 {
        return Err(Error::Accuracy {
            reason: format!(
                "mode {} has a non-positive eigenvalue {lambda:e}: the stiffness matrix is \
                 too ill-conditioned for these masses and stiffnesses",
                i + 1
            ),
        });
    }
    let phi_wheel = v[0] * inv_sqrt[0];
    let phi_rail = v[1] * inv_sqrt[1];
    let representable = phi_rail != 0.0
        && phi_rail
            .abs()
            .partial_cmp(&(phi_wheel.abs() / MAX_WHEEL_PARTICIPATION))
            == Some(std::cmp::Ordering::Greater);
    if !representable {
        return Err(Error::Accuracy {
            reason: format!(
                "mode {} ({:.6} Hz) has (almost) no rail displacement at the contact while \
                 the wheel moves (rail / wheel displacement {:e}): its modal mass and wheel \
                 participation, scaled to unit rail displacement, would be meaningless; \
                 change a rail layer's mass or stiffness slightly",
                i + 1,
                lambda.sqrt() / std::f64::consts::TAU,
                phi_rail / phi_wheel
            ),
        });
    }
    // phi = M^-1/2 v, scaled so that phi[1] = 1.
    let shape: Vec<f64> = (0..n).map(|r| v[r] * inv_sqrt[r] / phi_rail).collect();
    // m_i = phi^T M phi = |v|^2 / phi_rail^2 = 1 / phi_rail^2 (v has unit norm;
    // use the computed norm to stay consistent to rounding).
    let vnorm2: f64 = v.iter().map(|x| x * x).sum();
    let modal_mass = vnorm2 / (phi_rail * phi_rail);
    if !modal_mass.is_finite() {
        return Err(Error::Accuracy {
            reason: format!(
                "mode {} ({:.6} Hz): its modal mass scaled to unit rail displacement \
                 overflows (the rail at the contact hardly moves in it)",
                i + 1,
                lambda.sqrt() / std::f64::consts::TAU
            ),
        });
    }
    let p = shape[0];
    Ok(LumpedMode {
        angular_frequency: lambda.sqrt(),
        modal_mass,
        wheel_participation: p,
        wheel_energy_fraction: wheel_mass * p * p / modal_mass,
        shape,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn residual_check(a: &[Vec<f64>], values: &[f64], vectors: &[Vec<f64>], tol: f64) {
        let n = a.len();
        let norm: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
        for (lam, v) in values.iter().zip(vectors) {
            for r in 0..n {
                let av: f64 = (0..n).map(|c| a[r][c] * v[c]).sum();
                assert!(
                    (av - lam * v[r]).abs() < tol * norm,
                    "residual {}",
                    av - lam * v[r]
                );
            }
        }
        for i in 0..n {
            for j in 0..n {
                let d: f64 = (0..n).map(|r| vectors[i][r] * vectors[j][r]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((d - want).abs() < tol, "orthogonality {i} {j}: {d}");
            }
        }
    }

    /// The tridiagonal Toeplitz matrix (2 on the diagonal, -1 beside it) has
    /// eigenvalues 2 - 2 cos(k pi / (n + 1)), k = 1..n (a closed form).
    /// Jacobi is backward stable: errors of a few ulps of ||A|| (1e-14).
    #[test]
    fn jacobi_matches_the_toeplitz_closed_form() {
        for n in [1usize, 2, 3, 5, 8] {
            let a: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| match i.abs_diff(j) {
                            0 => 2.0,
                            1 => -1.0,
                            _ => 0.0,
                        })
                        .collect()
                })
                .collect();
            let (values, vectors) = symmetric_eigen(&a).unwrap();
            for (k, lam) in values.iter().enumerate() {
                let exact = 2.0 - 2.0 * ((k + 1) as f64 * PI / (n + 1) as f64).cos();
                assert!((lam - exact).abs() < 1e-14, "n {n} k {k}: {lam} vs {exact}");
            }
            residual_check(&a, &values, &vectors, 1e-14);
        }
    }

    /// A dense symmetric matrix with a repeated eigenvalue: Q diag(1,1,3,7) Q^T
    /// for a Householder Q. Eigenvalues to 1e-14, residuals to 1e-14 ||A||.
    #[test]
    fn an_overflowing_chain_is_told_in_the_file_keys() {
        let layers = [
            Layer {
                mass: 50.0,
                stiffness: 1e308,
            },
            Layer {
                mass: 50.0,
                stiffness: 1e308,
            },
        ];
        let e = chain_modes(350.0, 1.254e9, &layers)
            .unwrap_err()
            .to_string();
        assert!(!e.contains("matrix["), "{e}");
        assert!(
            e.contains("rail.layer[2].mass = 5e1 kg, rail.layer[2].stiffness = 1e308 N/m is inf"),
            "{e}"
        );
        let tiny = [Layer {
            mass: 1e-300,
            stiffness: 5e10,
        }];
        let e = chain_modes(350.0, 1.254e9, &tiny).unwrap_err().to_string();
        assert!(e.contains("rail.layer[1].mass = 1e-300 kg"), "{e}");
    }

    #[test]
    fn jacobi_dense_with_repeated_eigenvalue() {
        let u = [0.5_f64, -0.5, 0.5, 0.5];
        let d = [3.0, 1.0, 7.0, 1.0];
        let a: Vec<Vec<f64>> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        // Q = I - 2 u u^T (|u| = 1); A = Q D Q.
                        (0..4)
                            .map(|k| {
                                let qik = if i == k { 1.0 } else { 0.0 } - 2.0 * u[i] * u[k];
                                let qkj = if k == j { 1.0 } else { 0.0 } - 2.0 * u[k] * u[j];
                                qik * d[k] * qkj
                            })
                            .sum()
                    })
                    .collect()
            })
            .collect();
        let (values, vectors) = symmetric_eigen(&a).unwrap();
        for (lam, want) in values.iter().zip([1.0, 1.0, 3.0, 7.0]) {
            assert!((lam - want).abs() < 1e-14, "{lam} vs {want}");
        }
        residual_check(&a, &values, &vectors, 1e-14);
    }

    #[test]
    fn jacobi_refuses_bad_matrices() {
        assert!(symmetric_eigen(&[]).is_err());
        assert!(symmetric_eigen(&[vec![1.0, 2.0], vec![3.0, 1.0]]).is_err());
        assert!(symmetric_eigen(&[vec![f64::NAN]]).is_err());
        assert!(symmetric_eigen(&[vec![1.0, 2.0]]).is_err());
    }

    /// The two-degree-of-freedom chain in closed form (docs/model.md, "Lumped wheel/rail modes"):
    /// w^2 are the roots of m_w m_r w^4 - (m_w (k_c + k_t) + m_r k_c) w^2 +
    /// k_c k_t = 0; p = k_c / (k_c - m_w w^2) (wheel equation);
    /// m = m_w p^2 + m_r. Tolerance 1e-12 relative: the quadratic is solved
    /// in its stable form, the eigen-solver to a few ulps, and the only
    /// amplification is (w_2/w_1)^2 ~ 300 in the small root.
    #[test]
    fn two_dof_closed_form() {
        let (mw, kc, mr, kt) = (350.0, 1.254e9, 50.0, 5.0e10);
        let modes = chain_modes(
            mw,
            kc,
            &[Layer {
                mass: mr,
                stiffness: kt,
            }],
        )
        .unwrap();
        let b = mw * (kc + kt) + mr * kc;
        let disc = (b * b - 4.0 * mw * mr * kc * kt).sqrt();
        let big = (b + disc) / (2.0 * mw * mr);
        let small = kc * kt / (mw * mr * big);
        for (m, w2) in modes.iter().zip([small, big]) {
            let w = w2.sqrt();
            assert!((m.angular_frequency - w).abs() < 1e-12 * w);
            let p = kc / (kc - mw * w2);
            assert!((m.wheel_participation - p).abs() < 1e-10 * p.abs());
            let mm = mw * p * p + mr;
            assert!((m.modal_mass - mm).abs() < 1e-10 * mm);
        }
        // The issue's example numbers for the preset rail.
        assert!((modes[0].angular_frequency / (2.0 * PI) - 297.53).abs() < 0.01);
        assert!((modes[1].angular_frequency / (2.0 * PI) - 5095.9).abs() < 0.1);
    }

    /// A chain with a mode that leaves the rail at the contact still: with
    /// x_1 = 0 the wheel row gives w^2 = k_c / m_w, the rail row
    /// x_2 = -k_c x_0 / k_1, and the third row w^2 = (k_1 + k_2) / m_2. With
    /// m_w = k_c = m_2 = 1 and k_1 = k_2 = 0.5, x = (1, 0, -2) is an exact mode
    /// at w = 1, which eq (1)-(3) cannot represent: it must be refused.
    #[test]
    fn refuses_a_mode_without_rail_motion() {
        let layers = [
            Layer {
                mass: 1.0,
                stiffness: 0.5,
            },
            Layer {
                mass: 1.0,
                stiffness: 0.5,
            },
        ];
        match chain_modes(1.0, 1.0, &layers) {
            Err(Error::Accuracy { reason }) => assert!(reason.contains("rail"), "{reason}"),
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    /// Just off that node (k_2 = 0.5 (1 + 1e-3)) the rail moves a little in
    /// that mode, |p| is large but representable, and the modes are accepted
    /// with the static identity intact (1e-12: the identity is exact algebra,
    /// the rest is rounding amplified by |p| ~ 1e3).
    #[test]
    fn accepts_a_mode_near_the_node() {
        let layers = [
            Layer {
                mass: 1.0,
                stiffness: 0.5,
            },
            Layer {
                mass: 1.0,
                stiffness: 0.5 * (1.0 + 1e-3),
            },
        ];
        let modes = chain_modes(1.0, 1.0, &layers).unwrap();
        let pmax = modes
            .iter()
            .map(|m| m.wheel_participation.abs())
            .fold(0.0, f64::max);
        assert!(pmax > 100.0, "{pmax}");
        let s: f64 = modes
            .iter()
            .map(|m| {
                (1.0 - m.wheel_participation).powi(2) / (m.modal_mass * m.angular_frequency.powi(2))
            })
            .sum();
        assert!((s - 1.0).abs() < 1e-12, "{s}");
    }
}
