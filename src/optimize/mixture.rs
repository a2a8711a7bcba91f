//! Discrete speed mixtures: a distribution of speed ratios held as nodes and
//! probability masses, and the search for the growth peak of its
//! E[ln|A(i w; x)|] over frequency.
//!
//! A continuous distribution p(x) enters as a composite Gauss-Legendre rule:
//! E[f(x)] = sum_k v_k f(x_k) with v_k = p(x_k) * (quadrature weight). The
//! panels are narrower than the resonance's width in speed ratio
//! (zeta_i * x, see [`SpeedMixture::from_distribution`]), so the sharp
//! feature of ln|A| at x = w_i / w is resolved.

use crate::numeric::par;

use crate::error::{Error, Result};
use crate::growth::receptance::LogGain;
use crate::numeric::maximize::maximize;
#[cfg(doc)]
use crate::pass::PassTransfer;
use crate::speed::SpeedDistribution;

/// 4-point Gauss-Legendre nodes on [-1, 1] (exact for polynomials of degree 7).
const GL_NODES: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
/// The matching weights (sum 2).
const GL_WEIGHTS: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Half-width, in standard deviations, at which a normal is cut for
/// quadrature (mass outside: 1.2e-15 at 8 sigma).
pub const NORMAL_CUT_SIGMAS: f64 = 8.0;

/// A distribution of speed ratios x as nodes x_k with probability masses
/// v_k >= 0, sum v_k = 1.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedMixture {
    /// Speed ratios x_k (pass speed / mean speed), ascending.
    pub ratios: Vec<f64>,
    /// Probability masses v_k, summing to 1.
    pub weights: Vec<f64>,
}

/// Appends composite Gauss-Legendre nodes on [a, b] with panels no wider than
/// `panel`, weighting each node by `density(x)`.
pub(crate) fn push_composite_gl(
    a: f64,
    b: f64,
    panel: f64,
    density: &dyn Fn(f64) -> f64,
    nodes: &mut Vec<f64>,
    weights: &mut Vec<f64>,
) {
    if b <= a {
        return;
    }
    let panels = ((b - a) / panel).ceil().max(1.0) as usize;
    let h = (b - a) / panels as f64;
    for p in 0..panels {
        let lo = a + h * p as f64;
        let mid = lo + 0.5 * h;
        for (t, w) in GL_NODES.iter().zip(GL_WEIGHTS) {
            let x = mid + 0.5 * h * t;
            nodes.push(x);
            weights.push(density(x) * 0.5 * h * w);
        }
    }
}

impl SpeedMixture {
    /// A single atom: every pass at speed ratio `x`.
    pub fn atom(x: f64) -> Self {
        SpeedMixture {
            ratios: vec![x],
            weights: vec![1.0],
        }
    }

    /// Builds a mixture from nodes and non-negative masses: drops zero
    /// masses, sorts by ratio, merges equal ratios and rescales the masses
    /// to sum 1.
    pub fn from_nodes(ratios: Vec<f64>, weights: Vec<f64>) -> Result<Self> {
        if ratios.len() != weights.len() {
            return Err(Error::invalid(
                "weights",
                weights.len(),
                format!("need one weight per ratio ({})", ratios.len()),
            ));
        }
        let mut pairs: Vec<(f64, f64)> = ratios
            .into_iter()
            .zip(weights)
            .filter(|&(_, w)| w > 0.0)
            .collect();
        for (k, &(x, w)) in pairs.iter().enumerate() {
            if !(x.is_finite() && x > 0.0 && w.is_finite()) {
                return Err(Error::invalid(
                    format!("ratios[{}]", k + 1),
                    x,
                    "speed ratios must be finite and > 0 with finite weights",
                ));
            }
        }
        if pairs.is_empty() {
            return Err(Error::invalid("weights", "[]", "no positive mass"));
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Equal ratios (a speed log's repeated readings) become one node
        // with their summed mass: exact, and far cheaper for long logs.
        let mut merged: Vec<(f64, f64)> = Vec::with_capacity(pairs.len());
        for (x, w) in pairs {
            match merged.last_mut() {
                Some(last) if last.0 == x => last.1 += w,
                _ => merged.push((x, w)),
            }
        }
        let pairs = merged;
        let total: f64 = pairs.iter().map(|p| p.1).sum();
        Ok(SpeedMixture {
            ratios: pairs.iter().map(|p| p.0).collect(),
            weights: pairs.iter().map(|p| p.1 / total).collect(),
        })
    }

    /// The quadrature form of a speed distribution: atoms stay atoms; a
    /// density becomes a composite 4-point Gauss-Legendre rule with panels
    /// no wider than `panel` (in speed ratio), broken at the triangle's mode
    /// (where the density has a kink); a normal is cut at
    /// [`NORMAL_CUT_SIGMAS`]. Masses are renormalised to sum 1 (the change is
    /// the quadrature's own error of the total mass, ~1e-15 here).
    pub fn from_distribution(dist: &SpeedDistribution, panel: f64) -> Result<Self> {
        dist.validate()?;
        if !(panel.is_finite() && panel > 0.0) {
            return Err(Error::invalid("panel", panel, "must be finite and > 0"));
        }
        let mut nodes = Vec::new();
        let mut weights = Vec::new();
        let pdf = |x: f64| dist.pdf(x).unwrap_or(0.0);
        match dist {
            SpeedDistribution::Constant => return Ok(Self::atom(1.0)),
            SpeedDistribution::Empirical { ratios } => {
                return Self::from_nodes(ratios.clone(), vec![1.0; ratios.len()]);
            }
            SpeedDistribution::Normal { std } => {
                let h = NORMAL_CUT_SIGMAS * std;
                push_composite_gl(1.0 - h, 1.0 + h, panel, &pdf, &mut nodes, &mut weights);
            }
            SpeedDistribution::Triangular { lower, mode, upper } => {
                push_composite_gl(*lower, *mode, panel, &pdf, &mut nodes, &mut weights);
                push_composite_gl(*mode, *upper, panel, &pdf, &mut nodes, &mut weights);
            }
            SpeedDistribution::Uniform { lower, upper }
            | SpeedDistribution::TruncatedNormal { lower, upper, .. } => {
                push_composite_gl(*lower, *upper, panel, &pdf, &mut nodes, &mut weights);
            }
        }
        Self::from_nodes(nodes, weights)
    }

    /// Every ratio multiplied by `factor` (a change of the reference speed).
    pub fn scaled(&self, factor: f64) -> Self {
        SpeedMixture {
            ratios: self.ratios.iter().map(|x| x * factor).collect(),
            weights: self.weights.clone(),
        }
    }

    /// E[f(x)].
    pub fn expect(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.ratios
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(x))
            .sum()
    }

    /// Mean speed ratio E(x).
    pub fn mean(&self) -> f64 {
        self.expect(|x| x)
    }

    /// E[1/x]: the mean running time over the running time at the reference
    /// speed (the timetable's constraint).
    pub fn mean_inverse(&self) -> f64 {
        self.expect(|x| 1.0 / x)
    }

    /// Standard deviation of the speed ratio.
    pub fn std(&self) -> f64 {
        let m = self.mean();
        self.expect(|x| (x - m) * (x - m)).max(0.0).sqrt()
    }

    /// Root-mean-square deviation from 1, sqrt(E[(x - 1)^2]).
    pub fn rms_deviation_from_one(&self) -> f64 {
        self.expect(|x| (x - 1.0) * (x - 1.0)).sqrt()
    }

    /// Smallest and largest ratio carrying mass.
    pub fn range(&self) -> (f64, f64) {
        (self.ratios[0], self.ratios[self.ratios.len() - 1])
    }

    /// E[ln|A(i omega; x)|] under this mixture: the log growth per pass at
    /// angular frequency `omega` (rad/s, at mean speed), eq (13) with the
    /// factor n restored (docs/readings.md, "Transcription errors"). Summed in node order.
    /// Any [`LogGain`]: the modal [`PassTransfer`] or the pass transfer on
    /// receptances.
    pub fn expected_log_gain<T: LogGain>(&self, tf: &T, omega: f64) -> f64 {
        self.ratios
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * tf.log_gain(omega, x))
            .sum()
    }
}

/// A local maximum of a function of angular frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalMax {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// The function's value there.
    pub value: f64,
}

/// `points_per_e`-dense logarithmic grid on [lo, hi] with relative step at
/// most `relative_step`, merged with `seeds` that fall inside, sorted.
pub fn log_grid_with_seeds(lo: f64, hi: f64, relative_step: f64, seeds: &[f64]) -> Vec<f64> {
    let n = ((hi / lo).ln() / relative_step.ln_1p()).ceil().max(1.0) as usize;
    let r = (hi / lo).ln() / n as f64;
    let mut g: Vec<f64> = (0..=n).map(|k| lo * (r * k as f64).exp()).collect();
    g[n] = hi;
    g.extend(seeds.iter().copied().filter(|&s| s > lo && s < hi));
    g.sort_by(f64::total_cmp);
    g.dedup();
    g
}

/// Brent's tolerance of [`refined_maxima`] in ln omega: the refined
/// maximiser is within 2 x 5e-11 = 1e-10 of the local maximum in ln omega,
/// the final bracket of the golden-section search this replaced.
const REFINE_TOLERANCE: f64 = 5e-11;

/// The maximum of `f` (a function of omega) on [a, b], searched in
/// ln omega by [`maximize`]; `start` (a grid point with its value) is kept
/// where nothing better is found.
fn refine_max(f: &(dyn Fn(f64) -> f64 + Sync), a: f64, b: f64, start: LocalMax) -> LocalMax {
    let m = maximize(|ln_w| f(ln_w.exp()), a.ln(), b.ln(), REFINE_TOLERANCE);
    if m.value > start.value {
        LocalMax {
            omega: m.x.exp(),
            value: m.value,
        }
    } else {
        start
    }
}

/// The local maxima of `f` over a grid (see [`log_grid_with_seeds`]), each
/// refined by Brent's method (the crate's one maximiser) between its grid
/// neighbours. Only maxima
/// whose grid value reaches `refine_above`, plus the largest `always` of
/// them, are refined and returned; sorted by value, largest first. Also
/// returns the number of grid points evaluated.
pub fn refined_maxima(
    f: &(dyn Fn(f64) -> f64 + Sync),
    grid: &[f64],
    refine_above: f64,
    always: usize,
) -> (Vec<LocalMax>, usize) {
    let values: Vec<f64> = par::map(grid.len(), &|i| f(grid[i]));
    refined_maxima_of(values, f, grid, refine_above, always)
}

/// [`refined_maxima`] with the grid's values given (`values[i]` at
/// `grid[i]`: a fast scan's, ranking the local maxima); each chosen maximum
/// starts from `f` itself at its grid point, so every value returned is
/// `f`'s.
pub fn refined_maxima_of(
    values: Vec<f64>,
    f: &(dyn Fn(f64) -> f64 + Sync),
    grid: &[f64],
    refine_above: f64,
    always: usize,
) -> (Vec<LocalMax>, usize) {
    let n = grid.len();
    let mut cands: Vec<usize> = (0..n)
        .filter(|&i| {
            let left = i == 0 || values[i] >= values[i - 1];
            let right = i + 1 == n || values[i] >= values[i + 1];
            left && right
        })
        .collect();
    cands.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let chosen: Vec<usize> = cands
        .iter()
        .enumerate()
        .filter(|&(rank, &i)| rank < always || values[i] >= refine_above)
        .map(|(_, &i)| i)
        .collect();
    let out = par::map(chosen.len(), &|k| {
        let i = chosen[k];
        refine_at(f, grid, i, f(grid[i]))
    });
    (sorted_by_value(out), n)
}

/// The maximum of `f` between the neighbours of `grid[i]`, starting from
/// `grid[i]` with its value `start` (`f`'s).
fn refine_at(f: &(dyn Fn(f64) -> f64 + Sync), grid: &[f64], i: usize, start: f64) -> LocalMax {
    let n = grid.len();
    let start = LocalMax {
        omega: grid[i],
        value: start,
    };
    let a = grid[i.saturating_sub(1)];
    let b = grid[(i + 1).min(n - 1)];
    if b > a {
        refine_max(f, a, b, start)
    } else {
        start
    }
}

/// `maxima` sorted by value, largest first (a stable sort).
fn sorted_by_value(mut maxima: Vec<LocalMax>) -> Vec<LocalMax> {
    maxima.sort_by(|a, b| b.value.total_cmp(&a.value));
    maxima
}

/// [`refined_maxima`] with the grid ranked by a bounded scan: `scan[i]` is
/// (s_i, b_i) with |s_i - f(w_i)| <= b_i (w_i = `grid[i]`) (a transfer's
/// [`LogGain::mixture_scan`]). The result is [`refined_maxima`]'s, bit
/// for bit, with `f` evaluated on the grid only where the scan cannot
/// decide what the exact values would: which points are local maxima,
/// which reach `refine_above`, and which is the largest (`always` is 0 or
/// 1; larger, or a NaN in the scan or in `refine_above`, takes
/// [`refined_maxima`] itself). A comparison of two values is decided by
/// the scan where they are more than b_i + b_j apart, a threshold where
/// s_i is more than b_i from it; else both are evaluated by `f`. Points
/// whose s_i + b_i is below both `refine_above` and max_j (s_j - b_j) (a
/// lower bound of the largest local maximum) cannot be chosen. Every
/// maximum chosen is then evaluated, ordered and refined as in
/// [`refined_maxima`], so every value returned is `f`'s.
///
/// # Example
/// ```
/// use corrugation::optimize::mixture::{log_grid_with_seeds, refined_maxima, scanned_maxima};
/// let f = |w: f64| (3.0 * w).sin() / w;
/// let grid = log_grid_with_seeds(1.0, 20.0, 0.01, &[]);
/// // A scan within its bound 2e-9 of f (here f itself, shifted by 1e-9).
/// let scan: Vec<(f64, f64)> = grid.iter().map(|&w| (f(w) + 1e-9, 2e-9)).collect();
/// let exact = refined_maxima(&f, &grid, 0.0, 1);
/// assert_eq!(scanned_maxima(&scan, &f, &grid, 0.0, 1), exact);
/// ```
pub fn scanned_maxima(
    scan: &[(f64, f64)],
    f: &(dyn Fn(f64) -> f64 + Sync),
    grid: &[f64],
    refine_above: f64,
    always: usize,
) -> (Vec<LocalMax>, usize) {
    let n = grid.len();
    let bad = |&(s, b): &(f64, f64)| s.is_nan() || b.is_nan() || b < 0.0;
    if always > 1 || scan.len() != n || refine_above.is_nan() || scan.iter().any(bad) {
        return refined_maxima(f, grid, refine_above, always);
    }
    let mut ranks = Ranking::new(scan);
    let lowest_top = scan
        .iter()
        .map(|&(s, b)| s - b)
        .fold(f64::NEG_INFINITY, f64::max);
    let floor = refine_above.min(lowest_top);
    let relevant: Vec<usize> = (0..n).filter(|&i| scan[i].0 + scan[i].1 >= floor).collect();
    // What the scan leaves undecided, evaluated by f at once.
    let mut undecided = Vec::new();
    for &i in &relevant {
        for j in [i.wrapping_sub(1), i + 1] {
            if j < n && ranks.at_least(i, j).is_none() {
                undecided.extend([i, j]);
            }
        }
        if ranks.reaches(i, refine_above).is_none() {
            undecided.push(i);
        }
    }
    ranks.evaluate(&undecided, f, grid);
    let is_max = |r: &Ranking, i: usize| {
        let left = i == 0 || r.at_least(i, i - 1).expect("decided");
        left && (i + 1 == n || r.at_least(i, i + 1).expect("decided"))
    };
    let maxima: Vec<usize> = relevant
        .into_iter()
        .filter(|&i| is_max(&ranks, i))
        .collect();
    let mut chosen: Vec<usize> = maxima
        .iter()
        .copied()
        .filter(|&i| ranks.reaches(i, refine_above).expect("decided"))
        .collect();
    if always == 1
        && let Some(top) = ranks.largest(&maxima, f, grid)
        && !chosen.contains(&top)
    {
        chosen.push(top);
    }
    // The order of refined_maxima: by f's value at the grid point, largest
    // first, equal values in grid order.
    chosen.sort_unstable();
    // A start already evaluated by f is taken as it is, not evaluated again.
    let start = |i: usize| match ranks.exact[i] {
        true => ranks.value[i],
        false => f(grid[i]),
    };
    let mut starts: Vec<(usize, f64)> = par::map(chosen.len(), &|k| (chosen[k], start(chosen[k])));
    starts.sort_by(|a, b| b.1.total_cmp(&a.1));
    let out = par::map(starts.len(), &|k| {
        refine_at(f, grid, starts[k].0, starts[k].1)
    });
    (sorted_by_value(out), n)
}

/// The grid's values as [`scanned_maxima`] knows them: the scan's with
/// their bounds, or `f`'s (bound 0) where evaluated.
struct Ranking {
    value: Vec<f64>,
    bound: Vec<f64>,
    exact: Vec<bool>,
}

impl Ranking {
    fn new(scan: &[(f64, f64)]) -> Self {
        Ranking {
            value: scan.iter().map(|s| s.0).collect(),
            bound: scan.iter().map(|s| s.1).collect(),
            exact: vec![false; scan.len()],
        }
    }

    /// Evaluates `f` at the grid points `at` not yet evaluated.
    fn evaluate(&mut self, at: &[usize], f: &(dyn Fn(f64) -> f64 + Sync), grid: &[f64]) {
        let mut todo: Vec<usize> = at.iter().copied().filter(|&i| !self.exact[i]).collect();
        todo.sort_unstable();
        todo.dedup();
        let values: Vec<f64> = par::map(todo.len(), &|k| f(grid[todo[k]]));
        for (i, v) in todo.into_iter().zip(values) {
            self.value[i] = v;
            self.bound[i] = 0.0;
            self.exact[i] = true;
        }
    }

    /// Whether f(grid[i]) >= f(grid[j]), where decided.
    fn at_least(&self, i: usize, j: usize) -> Option<bool> {
        if self.exact[i] && self.exact[j] {
            return Some(self.value[i] >= self.value[j]);
        }
        let gap = self.value[i] - self.value[j];
        let bound = self.bound[i] + self.bound[j];
        if gap > bound {
            Some(true)
        } else if gap < -bound {
            Some(false)
        } else {
            None
        }
    }

    /// Whether f(grid[i]) >= `level`, where decided.
    fn reaches(&self, i: usize, level: f64) -> Option<bool> {
        if self.exact[i] {
            Some(self.value[i] >= level)
        } else if self.value[i] - self.bound[i] >= level {
            Some(true)
        } else if self.value[i] + self.bound[i] < level {
            Some(false)
        } else {
            None
        }
    }

    /// The largest of the local maxima `maxima` by `f`'s values (the first
    /// in grid order of equal ones), evaluating every one that may be it.
    fn largest(
        &mut self,
        maxima: &[usize],
        f: &(dyn Fn(f64) -> f64 + Sync),
        grid: &[f64],
    ) -> Option<usize> {
        let low = maxima
            .iter()
            .map(|&i| self.value[i] - self.bound[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let may: Vec<usize> = maxima
            .iter()
            .copied()
            .filter(|&i| self.value[i] + self.bound[i] >= low)
            .collect();
        self.evaluate(&may, f, grid);
        may.into_iter()
            .rev()
            .max_by(|&a, &b| self.value[a].total_cmp(&self.value[b]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrature_reproduces_moments() {
        // A 4-point Gauss-Legendre panel integrates cubics exactly, so the
        // uniform's and triangle's mean and variance are exact to rounding
        // (tolerance 1e-13); the normal's, cut at 8 sigma, to ~1e-15.
        let ds = [
            SpeedDistribution::Uniform {
                lower: 0.9,
                upper: 1.1,
            },
            SpeedDistribution::Triangular {
                lower: 0.85,
                mode: 1.0,
                upper: 1.15,
            },
            SpeedDistribution::Normal { std: 0.03 },
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.05,
                lower: 0.9,
                upper: 1.1,
            },
        ];
        for d in ds {
            let m = SpeedMixture::from_distribution(&d, 1e-3).unwrap();
            assert!((m.mean() - d.mean()).abs() < 1e-13, "{d:?}");
            assert!((m.std() - d.std()).abs() < 1e-12, "{d:?}");
        }
    }

    #[test]
    fn equal_ratios_merge() {
        let m = SpeedMixture::from_nodes(vec![1.1, 0.9, 1.1, 1.0], vec![1.0; 4]).unwrap();
        assert_eq!(m.ratios, vec![0.9, 1.0, 1.1]);
        assert_eq!(m.weights, vec![0.25, 0.25, 0.5]);
    }

    #[test]
    fn refinement_finds_a_parabola_peak() {
        let f = |w: f64| -(w - 3.3).powi(2);
        let grid = log_grid_with_seeds(1.0, 10.0, 0.1, &[]);
        let (m, _) = refined_maxima(&f, &grid, f64::NEG_INFINITY, 1);
        assert!((m[0].omega - 3.3).abs() < 1e-6, "{:?}", m[0]);
    }
}
