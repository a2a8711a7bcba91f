//! The minimax LP of the cutting-plane loop solved without starting over
//! at every solve: one microlp solver holds a working set of the rows and
//! is kept from solve to solve; each row its optimum violates is added to
//! it and the optimum restored by the dual simplex from the last basis
//! (microlp refactors the basis at every added row, so the rows are added
//! only while one is violated, the most violated first). Where the rows
//! near binding at the last optimum are under half of those the solver
//! holds, it is rebuilt from scratch on them and the new cuts (a smaller
//! basis makes every later addition cheaper). An optimum of a working set
//! that satisfies every other row is the optimum of the whole LP.
//!
//! The LP is that of the module documentation of [`super`]: minimise t
//! over (q, t) subject to sum_j q_j ln|A(i w_i; x_j)| / s - t <= 0 for
//! every frequency row i (s the rows' scale, so t is in units of s),
//! sum_j q_j = 1, sum_j q_j (m_j - 1) / d = 0 (the mean constraint, d its
//! largest |m_j - 1|), optionally sum_j q_j M2_j / cap^2 <= 1 (the spread
//! cap), 0 <= q_j <= 1. Its rows are written as in [`super::solve_lp`], the
//! from-scratch solve, so the two are one LP; only the path through the
//! simplex differs.

use microlp::{ComparisonOp, LinearExpr, OptimizationDirection, Problem, Solution, Variable};

use super::{check_finite, infeasible_limits, lp_failed, mean_row_scale, normalised};
use crate::error::{Error, Result};

/// The minimax LP solved on a working set of its frequency rows
/// ([`WarmLp::solve`]): the solver, its optimum and which rows are in it.
pub(crate) struct WarmLp {
    solution: Solution,
    q: Vec<Variable>,
    t: Variable,
    scale: f64,
    /// Indices (into the loop's rows) of the rows in the solver.
    in_solver: Vec<usize>,
}

/// Rows of the last optimum kept in the next working set: those within
/// this fraction of |t| of binding (sum_j q_j r_j / s >= t - BINDING |t|).
const BINDING: f64 = 1e-3;

/// The refusal of an LP the solver cannot solve: the limits' own error
/// where it is infeasible.
fn lp_error(e: microlp::Error) -> Error {
    match e {
        microlp::Error::Infeasible => infeasible_limits(),
        other => lp_failed(other),
    }
}

/// The solution of an outcome, or the refusal of an interrupted solve.
fn solved(outcome: std::result::Result<microlp::SolveOutcome, microlp::Error>) -> Result<Solution> {
    outcome
        .map_err(lp_error)?
        .into_solution()
        .map_err(|_| Error::Accuracy {
            reason: "the LP solver stopped before an optimum".to_string(),
        })
}

/// The row sum_j r_j / scale q_j - t of one frequency.
fn growth_row(r: &[f64], scale: f64, q: &[Variable], t: Variable) -> LinearExpr {
    let mut e = LinearExpr::empty();
    for (&c, &v) in r.iter().zip(q) {
        e.add(v, c / scale);
    }
    e.add(t, -1.0);
    e
}

impl WarmLp {
    /// The optimum on every row of `rows` (ln|A| per atom, unscaled; the
    /// loop's rows so far, those from `first_new` on new since the solve
    /// of `previous`). The first solve builds the solver on every row;
    /// later ones keep `previous`'s solver, or rebuild it from scratch on
    /// the rows within [`BINDING`] of binding at its optimum and the new
    /// ones where those are under half of the rows it holds. Then the rows
    /// out of the solver are added while its optimum violates one, the
    /// most violated first (its sum_j q_j r_j / s - t the largest above 0),
    /// each by the dual simplex from the last basis. `mean_coef` are the
    /// atoms' moments m_j of the mean constraint and `spread` their second
    /// moments about 1 with the cap squared.
    pub(crate) fn solve(
        rows: &[Vec<f64>],
        first_new: usize,
        previous: Option<WarmLp>,
        scale: f64,
        mean_coef: &[f64],
        spread: Option<(&[f64], f64)>,
    ) -> Result<Self> {
        check_finite(&rows[first_new..], scale, mean_coef, spread)?;
        let Some(lp) = previous else {
            let all = (0..rows.len()).collect();
            return Self::build(rows, all, scale, mean_coef, spread)?.add_violated(rows);
        };
        let t = lp.solution.var_value(lp.t);
        let near = |&&i: &&usize| lp.excess(&rows[i]) >= -BINDING * t.abs();
        let kept: Vec<usize> = lp.in_solver.iter().filter(near).copied().collect();
        if 2 * kept.len() < lp.in_solver.len() {
            let which = kept.into_iter().chain(first_new..rows.len()).collect();
            return Self::build(rows, which, scale, mean_coef, spread)?.add_violated(rows);
        }
        lp.add_violated(rows)
    }

    /// The LP on the rows `which` of `rows`, solved from scratch.
    fn build(
        rows: &[Vec<f64>],
        which: Vec<usize>,
        scale: f64,
        mean_coef: &[f64],
        spread: Option<(&[f64], f64)>,
    ) -> Result<Self> {
        let n = mean_coef.len();
        let mut p = Problem::new(OptimizationDirection::Minimize);
        let q: Vec<Variable> = (0..n).map(|_| p.add_var(0.0, (0.0, 1.0))).collect();
        let t = p.add_var(1.0, (f64::NEG_INFINITY, f64::INFINITY));
        for &i in &which {
            p.add_constraint(growth_row(&rows[i], scale, &q, t), ComparisonOp::Le, 0.0);
        }
        let dev_scale = mean_row_scale(mean_coef);
        let mut sum = LinearExpr::empty();
        let mut mean = LinearExpr::empty();
        for (j, &v) in q.iter().enumerate() {
            sum.add(v, 1.0);
            mean.add(v, (mean_coef[j] - 1.0) / dev_scale);
        }
        p.add_constraint(sum, ComparisonOp::Eq, 1.0);
        p.add_constraint(mean, ComparisonOp::Eq, 0.0);
        if let Some((m2, cap2)) = spread {
            let mut e = LinearExpr::empty();
            for (&m, &v) in m2.iter().zip(&q) {
                e.add(v, m / cap2);
            }
            p.add_constraint(e, ComparisonOp::Le, 1.0);
        }
        let solution = solved(p.solve())?;
        Ok(WarmLp {
            solution,
            q,
            t,
            scale,
            in_solver: which,
        })
    }

    /// sum_j q_j r_j / s - t at the current optimum (scaled units): above
    /// 0 where it violates row `r` (unscaled).
    fn excess(&self, r: &[f64]) -> f64 {
        let s: f64 = r
            .iter()
            .zip(&self.q)
            .map(|(c, &v)| c / self.scale * self.solution.var_value(v))
            .sum();
        s - self.solution.var_value(self.t)
    }

    /// The rows of `rows` out of the solver added, the most violated
    /// first, until the optimum violates none ([`WarmLp::solve`]).
    fn add_violated(mut self, rows: &[Vec<f64>]) -> Result<Self> {
        let mut out = vec![true; rows.len()];
        for &i in &self.in_solver {
            out[i] = false;
        }
        loop {
            let worst = (0..rows.len())
                .filter(|&i| out[i])
                .map(|i| (i, self.excess(&rows[i])))
                .filter(|&(_, e)| e > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let Some((i, _)) = worst else {
                return Ok(self);
            };
            let e = growth_row(&rows[i], self.scale, &self.q, self.t);
            self.solution = solved(self.solution.add_constraint(e, ComparisonOp::Le, 0.0))?;
            self.in_solver.push(i);
            out[i] = false;
        }
    }

    /// The optimum (t, q): t unscaled, q clipped at 0 and normalised to
    /// sum 1, as [`super::solve_lp`] gives them.
    pub(crate) fn optimum(&self) -> (f64, Vec<f64>) {
        let qv = normalised(self.q.iter().map(|&v| self.solution.var_value(v)));
        (self.solution.var_value(self.t) * self.scale, qv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::solve_lp;

    /// Rows of a minimax LP like the loop's: over atoms x_j on [0.9, 1.1],
    /// row i is a resonance peak of height 1 + a_i at the ratio c_i,
    /// ln(1 + 1 / (((x - c_i) / 0.01)^2 + 0.1)) (a_i, c_i from a fixed
    /// linear congruential sequence).
    fn rows(n: usize, count: usize, seed: &mut u64) -> Vec<Vec<f64>> {
        let mut next = || {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*seed >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..count)
            .map(|_| {
                let (a, c) = (next(), 0.88 + 0.24 * next());
                (0..n)
                    .map(|j| {
                        let x = 0.9 + 0.2 * j as f64 / (n - 1) as f64;
                        (1.0 + a) * (1.0 + 1.0 / (((x - c) / 0.01).powi(2) + 0.1)).ln()
                    })
                    .collect()
            })
            .collect()
    }

    /// The working-set LP, kept from solve to solve with rows added as a
    /// cutting-plane loop adds them, has at every solve the optimum t of
    /// the LP built and solved from scratch on all the rows (good_lp), to
    /// 1e-9 relative (two simplex paths to one optimum; t is unique even
    /// where q is not), with and without a spread cap; its solver holds
    /// fewer rows than the LP once it has been rebuilt.
    #[test]
    fn the_working_set_gives_the_optimum_of_all_rows() {
        let n = 41;
        let atoms: Vec<f64> = (0..n).map(|j| 0.9 + 0.2 * j as f64 / 40.0).collect();
        let m2: Vec<f64> = atoms.iter().map(|x| (x - 1.0) * (x - 1.0)).collect();
        for spread in [None, Some((m2.as_slice(), 0.05f64 * 0.05))] {
            let mut seed = 7u64;
            let mut all = rows(n, 60, &mut seed);
            let mut lp: Option<WarmLp> = None;
            let mut seen = 0;
            let mut rebuilt = false;
            for _ in 0..6 {
                let warm = WarmLp::solve(&all, seen, lp.take(), 1.0, &atoms, spread).unwrap();
                let (t, q) = warm.optimum();
                let (t_ref, _) = solve_lp(&all, 1.0, &atoms, spread).unwrap();
                assert!((t - t_ref).abs() <= 1e-9 * t_ref.abs(), "{t} vs {t_ref}");
                let mean: f64 = q.iter().zip(&atoms).map(|(q, x)| q * x).sum();
                assert!((mean - 1.0).abs() < 1e-9, "{mean}");
                rebuilt |= warm.in_solver.len() < all.len();
                seen = all.len();
                lp = Some(warm);
                all.extend(rows(n, 15, &mut seed));
            }
            assert!(rebuilt, "the solver was never rebuilt on a working set");
        }
    }
}
