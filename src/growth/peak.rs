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
//! modes), c = [`GRID_FRACTION`] = 1/4, over nu from
//! min_i ln(w_i / x_hi) - 3 to max_i ln(w_i / x_lo) + 3 (beyond, every D_i is
//! dominated by w_i^2 or by x^2 w^2 and ln g is monotone towards its limits
//! ln|1 + K_b (1 - sum K_ci / w_i^2)| at 0 and ln(1 + K_b) at infinity). A
//! resonant peak of half-width zeta sampled at spacing zeta / 4 has a grid
//! value within about 1 % of its top, so a peak missed by the grid would
//! have to be both narrower than the narrowest feature the model can make
//! and higher than every grid value. Every grid local maximum within
//! [`CANDIDATE_BAND`] of the best (relative to the grid's range of values),
//! and at least the [`MIN_CANDIDATES`] highest, is then refined by Brent's
//! method on its bracketing grid interval.

/// Grid step as a fraction of the local feature width.
pub const GRID_FRACTION: f64 = 0.25;
/// Refine every local maximum whose grid value is within this fraction of
/// (best - lowest grid value) below the best.
pub const CANDIDATE_BAND: f64 = 0.2;
/// Refine at least this many of the highest local maxima.
pub const MIN_CANDIDATES: usize = 3;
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
            step = step.min(GRID_FRACTION * width.max(d).max(self.floor));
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

/// Brent's minimisation of `f` on [a, b] to an absolute tolerance `tol` in
/// the argument (Brent 1973, `localmin`). Returns (argmin, f(argmin)).
pub fn brent_min<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, tol: f64) -> (f64, f64) {
    let golden = 0.5 * (3.0 - 5f64.sqrt());
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + golden * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let mut d: f64 = 0.0;
    let mut e: f64 = 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let tol1 = tol;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden_step = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if m >= x { tol1 } else { -tol1 };
                }
                golden_step = false;
            }
        }
        if golden_step {
            e = if x >= m { a - x } else { b - x };
            d = golden * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    (x, fx)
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
    let lowest = values.iter().copied().fold(f64::INFINITY, f64::min);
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
    fn brent_finds_a_parabola_vertex() {
        let (x, fx) = brent_min(|x| (x - 0.3).powi(2) + 2.0, 0.0, 1.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-8, "{x}");
        assert!((fx - 2.0).abs() < 1e-15);
        let (x, _) = brent_min(|x: f64| -(x.sin()), 0.0, 3.0, 1e-10);
        assert!((x - std::f64::consts::FRAC_PI_2).abs() < 1e-8);
    }

    #[test]
    fn grid_is_fine_near_special_points_and_coarse_elsewhere() {
        let g = SearchGeometry {
            modes: vec![(1000f64.ln(), 0.002)],
            special_ln_x: vec![0.0],
            floor: 0.0,
            ln_support: (0.0, 0.0),
        };
        // At the resonance the step is zeta / 4.
        assert!((g.step(1000f64.ln()) - 0.0005).abs() < 1e-15);
        // A decade away it is a quarter of the distance.
        assert!((g.step(100f64.ln()) - 0.25 * 10f64.ln()).abs() < 1e-12);
        let grid = g.grid();
        assert!(grid.len() < 200, "{}", grid.len());
        assert!(grid.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn candidates_include_the_best_few() {
        let v = [0.0, 1.0, 0.0, 3.0, 0.0, 2.9, 0.0, 0.5, 0.0];
        let c = candidates(&v);
        // The two within the band of the best, then the third highest.
        assert_eq!(c, vec![3, 5, 1]);
    }
}
