//! The global maximum over frequency of eq (33): max_w ln g(w).
//!
//! ## Why no peak is missed
//!
//! Write nu = ln w and, for mode i, the resonance seen at speed ratio
//! x_i(nu) = w_i e^-nu. ln g(nu) = E[ln|A(i w; x)|] is the pdf convolved (in
//! ln x) with the one-pass response, whose sharpest feature has width
//! zeta_i in nu. The convolution is smooth except where x_i(nu) meets a
//! point where the pdf is not smooth (a support end, the triangle's mode,
//! an atom of an empirical or constant distribution); there its features
//! have width zeta_i, and at a distance d (in ln x) from every such point
//! they have width at least max(zeta_i, d, sigma_s), with sigma_s = sigma for
//! a normal pdf (whose only "special point" is its centre) and 0 otherwise.
//!
//! The search grid steps by `c max(zeta_i, d_i, sigma_s)` (minimised over
//! modes), c = [`GRID_FRACTION`] = 1/3, for d_i up to [`FAR_DISTANCE`] = 0.2
//! (22 % in frequency); farther out, where ln g is smooth on the scale d_i
//! itself, the step grows by half of the extra distance. It covers nu from
//! min_i ln(w_i / x_hi) - 3 to max_i ln(w_i / x_lo) + 3 (beyond, every D_i is
//! dominated by w_i^2 or by x^2 w^2 and ln g is monotone towards its limits
//! ln|1 + K_b (1 - sum K_ci / w_i^2)| at 0 and ln(1 + K_b) at infinity). A
//! resonant peak of half-width zeta sampled at spacing zeta / 3 has a grid
//! value within 1.6 % of its top (for the dispersive -d / (d^2 + zeta^2)), so a peak missed by the grid would
//! have to be both narrower than the narrowest feature the model can make
//! and higher than every grid value. Every grid local maximum within
//! [`CANDIDATE_BAND`] of the best (relative to the grid's range of values),
//! and at least the [`MIN_CANDIDATES`] highest, is then refined by Brent's
//! method ([`crate::numeric::maximize`]) on its bracketing grid interval.
//!
//! The grid and Brent's method use a cheaper value of ln g (the 7-point
//! Gauss rule on the quadrature's initial mesh, accurate to ~1e-11 of the
//! resonant gain); each refined maximum is then evaluated to full accuracy
//! and the best kept. If the scan value differs from the full one by e at
//! that point, the scan's maximiser is at most 2 e below the true maximum,
//! and 2 e is added to the error estimate.

/// Grid step as a fraction of the local feature width.
pub const GRID_FRACTION: f64 = 1.0 / 3.0;
/// Beyond this distance (in ln x) from every special point the grid step
/// grows by [`FAR_FRACTION`] of the extra distance.
pub const FAR_DISTANCE: f64 = 0.2;
/// Growth of the grid step with distance beyond [`FAR_DISTANCE`].
pub const FAR_FRACTION: f64 = 0.5;
/// Refine every local maximum whose grid value is within this fraction of
/// (best - lowest grid value) below the best.
pub const CANDIDATE_BAND: f64 = 0.2;
/// Refine at least this many of the highest local maxima.
pub const MIN_CANDIDATES: usize = 1;
/// Extra range, in nu = ln w, searched beyond the resonance bands.
pub const RANGE_MARGIN: f64 = 3.0;

/// The geometry of the search: the modes' resonances and the pdf's special
/// points.
#[derive(Debug, Clone)]
pub struct SearchGeometry {
    /// (ln w_i, feature width in nu: min(zeta_i, 1)) for each mode.
    pub modes: Vec<(f64, f64)>,
    /// ln x of the pdf's special points, sorted.
    pub special_ln_x: Vec<f64>,
    /// sigma_s, the smoothing floor (sigma of a normal pdf, else 0).
    pub floor: f64,
    /// ln of the support's ends (the normal's at 1 -+ 8.5 sigma).
    pub ln_support: (f64, f64),
}

impl SearchGeometry {
    /// The searched range of nu = ln w.
    pub fn range(&self) -> (f64, f64) {
        let lo = self
            .modes
            .iter()
            .map(|m| m.0 - self.ln_support.1)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .modes
            .iter()
            .map(|m| m.0 - self.ln_support.0)
            .fold(f64::NEG_INFINITY, f64::max);
        (lo - RANGE_MARGIN, hi + RANGE_MARGIN)
    }

    /// Grid step at nu (module documentation).
    pub fn step(&self, nu: f64) -> f64 {
        let mut step = f64::INFINITY;
        for &(ln_w, width) in &self.modes {
            let ln_x0 = ln_w - nu;
            let d = distance_to_sorted(&self.special_ln_x, ln_x0);
            let near = GRID_FRACTION * width.max(d.min(FAR_DISTANCE)).max(self.floor);
            step = step.min(near + FAR_FRACTION * (d - FAR_DISTANCE).max(0.0));
        }
        step
    }

    /// The search grid over [`SearchGeometry::range`].
    pub fn grid(&self) -> Vec<f64> {
        let (lo, hi) = self.range();
        let mut out = vec![lo];
        let mut nu = lo;
        while nu < hi {
            nu = (nu + self.step(nu)).min(hi);
            out.push(nu);
        }
        out
    }
}

fn distance_to_sorted(sorted: &[f64], v: f64) -> f64 {
    if sorted.is_empty() {
        return f64::INFINITY;
    }
    let k = sorted.partition_point(|&s| s < v);
    let mut d = f64::INFINITY;
    if k < sorted.len() {
        d = d.min((sorted[k] - v).abs());
    }
    if k > 0 {
        d = d.min((v - sorted[k - 1]).abs());
    }
    d
}

/// Indices of the grid's local maxima to refine, best first (module
/// documentation).
pub fn candidates(values: &[f64]) -> Vec<usize> {
    let n = values.len();
    let mut local: Vec<usize> = (0..n)
        .filter(|&k| {
            let left = k == 0 || values[k] >= values[k - 1];
            let right = k + 1 == n || values[k] >= values[k + 1];
            left && right
        })
        .collect();
    local.sort_by(|&p, &q| values[q].total_cmp(&values[p]));
    let best = values[local[0]];
    // Skipped grid points are -infinity; the band uses the scanned ones.
    let lowest = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let band = CANDIDATE_BAND * (best - lowest);
    let mut out = Vec::new();
    for (rank, &k) in local.iter().enumerate() {
        if rank < MIN_CANDIDATES || values[k] >= best - band {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_fine_near_special_points_and_coarse_elsewhere() {
        let g = SearchGeometry {
            modes: vec![(1000f64.ln(), 0.002)],
            special_ln_x: vec![0.0],
            floor: 0.0,
            ln_support: (0.0, 0.0),
        };
        // At the resonance the step is zeta / 3.
        assert!((g.step(1000f64.ln()) - 0.002 / 3.0).abs() < 1e-15);
        // Close by it is a third of the distance; a decade away it grows
        // by half of the distance beyond FAR_DISTANCE.
        assert!((g.step(1000f64.ln() - 0.1) - 0.1 / 3.0).abs() < 1e-12);
        let far = 0.2 / 3.0 + 0.5 * (10f64.ln() - 0.2);
        assert!((g.step(100f64.ln()) - far).abs() < 1e-12);
        let grid = g.grid();
        assert!(grid.len() < 200, "{}", grid.len());
        assert!(grid.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn candidates_include_the_best_few() {
        let v = [0.0, 1.0, 0.0, 3.0, 0.0, 2.9, 0.0, 0.5, 0.0];
        let c = candidates(&v);
        // The two within the band (20 % of the range 3) of the best; the
        // lower local maxima at 1 and 7 cannot be the global maximum.
        assert_eq!(c, vec![3, 5]);
        // A lone maximum is always refined.
        assert_eq!(candidates(&[0.0, 1.0, 0.5]), vec![1]);
    }
}
