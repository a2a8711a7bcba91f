//! The fast scan of a train's growth search ([`TrainTransfer::fast_scan`],
//! docs/model.md "The fast scan, pruned, and the shared rail matrix"): the speed
//! average of M^{-1} on a coarse grid in ln w, interpolated by cubics to
//! the fine grid where only the phases are formed; and its peak alone
//! ([`TrainTransfer::fast_scan_top`]), which visits only the coarse
//! intervals whose bound can reach the best value (or the largest error
//! bound) found so far.

use num_complex::Complex64;

use super::{TrainTransfer, cubic_weights};
use crate::contact_filter::{ContactFilter, FIRST_ZERO, hertz_line_filter};
use crate::error::{Error, Result};

/// The largest |w_i(x)| of the four cubic Lagrange weights (nodes -1, 0, 1,
/// 2) for x in [0, 1], the interval every fine point interpolates on:
/// x (1 - x) (2 - x) / 6 at x = 1 - 1/sqrt 3 for the outer two, 1 at the
/// ends for the inner two; raised by 1e-9 for rounding.
const WEIGHT_BOUND: [f64; 4] = [0.064_150_1, 1.0 + 1e-9, 1.0 + 1e-9, 0.064_150_1];

/// The largest sum of the two inner cubic Lagrange weights for x in [0, 1]:
/// (x + 1) (2 - x) / 2, 9/8 at x = 1/2; raised by 1e-9 for rounding.
const INNER: f64 = 1.125 + 1e-9;

/// A bound is taken this much above its value (rounding in the sums).
const MARGIN: f64 = 1.0 + 1e-9;

/// The coarse averages of the scan: E_x[M^{-1}] (row-major) and the E|w|^2
/// bound at nodes `ln0 + j step` (ln w), and the interpolation's measured
/// relative error `eps`.
pub(super) struct Coarse {
    pub(super) ln0: f64,
    pub(super) step: f64,
    pub(super) nodes: Vec<(Vec<Complex64>, f64)>,
    pub(super) eps: f64,
}

/// What one fine point needs, allocated once per thread.
pub(super) struct Point {
    e: Vec<Complex64>,
    phi: Vec<Complex64>,
    turn: Vec<(Complex64, f64)>,
}

impl Point {
    pub(super) fn new(n: usize) -> Point {
        Point {
            e: vec![Complex64::new(0.0, 0.0); n * n],
            phi: vec![Complex64::new(0.0, 0.0); n * n],
            turn: vec![(Complex64::new(1.0, 0.0), 1.0); n],
        }
    }
}

impl TrainTransfer {
    /// The scanned value Re sum_jl phi_jl(k) E[(M^{-1})_jl] at `nu` (ln w)
    /// and, with `bound`, its bound against the scan of ln|A| (module
    /// documentation of [`TrainTransfer::fast_scan`]; 0 without).
    pub(super) fn scan_point(&self, c: &Coarse, nu: f64, p: &mut Point, bound: bool) -> (f64, f64) {
        let omega = nu.exp();
        let b = interpolate_into(&c.nodes, c.ln0, c.step, omega, &mut p.e);
        self.phases_into(omega / self.mean_speed, &mut p.turn, &mut p.phi);
        let value: f64 = p.phi.iter().zip(&p.e).map(|(f, v)| (f * v).re).sum();
        if !bound {
            return (value, 0.0);
        }
        (value, self.bound_of(c, b, p))
    }

    /// The bound of [`TrainTransfer::scan_point`] alone at `nu` (ln w),
    /// without the phases: the same number, bit for bit.
    pub(super) fn scan_bound(&self, c: &Coarse, nu: f64, p: &mut Point) -> f64 {
        let omega = nu.exp();
        let b = interpolate_into(&c.nodes, c.ln0, c.step, omega, &mut p.e);
        self.filters_into(omega / self.mean_speed, &mut p.turn);
        self.bound_of(c, b, p)
    }

    /// The scanned value's bound 2 b + (eps + 8 eps_mach) max |e_jl| sum_jl
    /// |phi_jl| from the interpolated entries and the filters in `p` (b the
    /// largest E|w|^2 bound of the stencil; sum_jl |phi_jl| = sum_j |K_b,j
    /// H_j / k_c,j| sum_l |H_l|, |e^{i k s}| = 1; the rounding of the value,
    /// 8 eps_mach |value|, bounded by 8 eps_mach max |e| sum |phi|), without
    /// a hypot per entry.
    fn bound_of(&self, c: &Coarse, b: f64, p: &Point) -> f64 {
        let scale = p.e.iter().map(|v| v.norm_sqr()).fold(0.0, f64::max).sqrt();
        let (mut gains, mut filters) = (0.0, 0.0);
        for (c, (_, h)) in self.wheels.iter().zip(&p.turn) {
            gains += (c.wear_gain * h / c.contact_stiffness).abs();
            filters += h.abs();
        }
        let spread = gains * filters;
        2.0 * b + (c.eps + 8.0 * f64::EPSILON) * scale * spread
    }

    /// H_j(k) of every wheel into `turn` (the second of each pair), as
    /// [`TrainTransfer::phases_into`] forms them.
    fn filters_into(&self, k: f64, turn: &mut [(Complex64, f64)]) {
        let mut last: Option<(&ContactFilter, f64)> = None;
        for (t, c) in turn.iter_mut().zip(&self.wheels) {
            let h = match last {
                Some((f, h)) if *f == c.filter => h,
                _ => c.filter.gain(k),
            };
            last = Some((&c.filter, h));
            t.1 = h;
        }
    }

    /// phi_jl(k) = e^{i k (s_j - s_l)} K_b,j H_j H_l / k_c,j (row-major)
    /// into `out`, with e^{i k s_j} and H_j per wheel in `turn`: n sines and
    /// cosines, not n^2 (none at s_j = 0: exactly 1 + 0i), the filter once
    /// where a wheel's equals the previous one's.
    fn phases_into(&self, k: f64, turn: &mut [(Complex64, f64)], out: &mut [Complex64]) {
        let mut last: Option<(&ContactFilter, f64)> = None;
        for (t, c) in turn.iter_mut().zip(&self.wheels) {
            let e = if c.offset == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                Complex64::from_polar(1.0, k * c.offset)
            };
            let h = match last {
                Some((f, h)) if *f == c.filter => h,
                _ => c.filter.gain(k),
            };
            last = Some((&c.filter, h));
            *t = (e, h);
        }
        let mut o = out.iter_mut();
        for (cj, (ej, hj)) in self.wheels.iter().zip(turn.iter()) {
            let scale = cj.wear_gain * hj / cj.contact_stiffness;
            for (el, hl) in turn.iter() {
                *o.next().expect("n x n") = ej * el.conj() * (scale * hl);
            }
        }
    }
}

/// The coarse averages at `omega` by the cubic through the four nearest
/// nodes into `e`, returning the largest of the four nodes' bounds: the
/// arithmetic of [`super::interpolate`], without its allocation.
fn interpolate_into(
    coarse: &[(Vec<Complex64>, f64)],
    ln0: f64,
    step: f64,
    omega: f64,
    e: &mut [Complex64],
) -> f64 {
    let (k, w) = cubic_weights(ln0, step, coarse.len(), omega).unwrap_or_else(|| {
        let last = coarse.len().saturating_sub(4);
        (
            if omega.ln() < ln0 { 0 } else { last },
            [0.0, 1.0, 0.0, 0.0],
        )
    });
    let v = &coarse[k..k + 4];
    for (i, out) in e.iter_mut().enumerate() {
        *out = v[0].0[i] * w[0] + v[1].0[i] * w[1] + v[2].0[i] * w[2] + v[3].0[i] * w[3];
    }
    v.iter().map(|x| x.1).fold(0.0, f64::max)
}

/// The largest |H(k)| of `filter` for k in [k_lo, k_hi] (rad/m, >= 0):
/// 1 without a filter; the Hertz line filter 3 j1(u) / u decreases from 1
/// at u = 0 while j2(u) > 0 (to u = 5.76, past its first zero FIRST_ZERO),
/// and beyond FIRST_ZERO |H| <= 3 sqrt(1 + u^2) / u^3 (|sin u - u cos u| <=
/// sqrt(1 + u^2)), which decreases with u.
pub(super) fn filter_bound(filter: &ContactFilter, k_lo: f64, k_hi: f64) -> f64 {
    match filter {
        ContactFilter::None => 1.0,
        ContactFilter::Hertz { semi_axis } => {
            let (lo, hi) = ((k_lo * semi_axis).abs(), (k_hi * semi_axis).abs());
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            let tail = |u: f64| 3.0 * (1.0 + u * u).sqrt() / (u * u * u);
            let head = if lo < FIRST_ZERO {
                hertz_line_filter(lo)
            } else {
                0.0
            };
            let rest = if hi > FIRST_ZERO {
                tail(lo.max(FIRST_ZERO))
            } else {
                0.0
            };
            head.max(rest).min(1.0) * MARGIN
        }
    }
}

/// The fine points of one coarse interval (indices `start..end` of the
/// grid) and upper bounds of their scanned values and error bounds.
struct Group {
    start: usize,
    end: usize,
    value: f64,
    bound: f64,
}

/// Bounds of the interpolated e_jl over the fine points of one stencil s
/// (nodes s..s+3; entries row-major): of |e_jl|, |Re e_jl|, |Im e_jl|, of
/// Re e_jl from above, and of |e_jl - e_lj| (M^{-1} is symmetric up to
/// rounding). The inner weights lie in [0, 1], the outer in [-0.0642, 0],
/// so w_q Re E_q <= WEIGHT_BOUND_q max(0, +-Re E_q); the inner two sum to
/// at most [`INNER`], so their share is also at most INNER times the larger
/// of their two terms (the smaller of the two bounds is taken); each bound
/// is raised by 1e-9 of the |e_jl| bound for the rounding of the
/// interpolation. Moduli as sqrt(|v|^2), no hypot (raised by [`MARGIN`]).
struct Stencil {
    abs: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
    re_up: Vec<f64>,
    asym: Vec<f64>,
}

fn stencil_bounds(c: &Coarse, n: usize) -> Vec<Stencil> {
    let nodes = &c.nodes;
    (0..nodes.len().saturating_sub(3))
        .map(|s| {
            let e = |q: usize, i: usize| nodes[s + q].0[i];
            let sum = |f: &dyn Fn(usize) -> f64| {
                let (a, b) = (f(1), f(2));
                WEIGHT_BOUND[0] * (f(0) + f(3)) + (WEIGHT_BOUND[1] * (a + b)).min(INNER * a.max(b))
            };
            let mut st = Stencil {
                abs: Vec::with_capacity(n * n),
                re: Vec::with_capacity(n * n),
                im: Vec::with_capacity(n * n),
                re_up: Vec::with_capacity(n * n),
                asym: Vec::with_capacity(n * n),
            };
            for i in 0..n * n {
                let (j, l) = (i / n, i % n);
                let abs = sum(&|q| e(q, i).norm_sqr().sqrt()) * MARGIN;
                let slack = 1e-9 * abs;
                st.abs.push(abs);
                st.re.push(sum(&|q| e(q, i).re.abs()) * MARGIN + slack);
                st.im.push(sum(&|q| e(q, i).im.abs()) * MARGIN + slack);
                let up = |q: usize| {
                    let r = e(q, i).re;
                    if q == 1 || q == 2 {
                        r.max(0.0)
                    } else {
                        (-r).max(0.0)
                    }
                };
                st.re_up.push(sum(&up) * MARGIN + slack);
                st.asym
                    .push(sum(&|q| (e(q, i) - e(q, l * n + j)).norm_sqr().sqrt()) * MARGIN + slack);
            }
            st
        })
        .collect()
}

impl TrainTransfer {
    /// The fine grid split by coarse interval, each with upper bounds of
    /// its points' values and error bounds: the interpolated |E_jl| at most
    /// the stencil bound (of its own stencil, and a neighbour's where an end
    /// point may round into it), |phi_jl| at most
    /// |K_b,j| / k_c,j times the filters' largest gains over the interval.
    fn groups(&self, c: &Coarse, grid: &[f64]) -> Vec<Group> {
        let n = self.wheels.len();
        let stencils = stencil_bounds(c, n);
        let last = stencils.len().saturating_sub(1);
        let of = |nu: f64| ((((nu - c.ln0) / c.step).floor().max(1.0) as usize) - 1).min(last);
        let mut groups = Vec::new();
        let mut start = 0;
        while start < grid.len() {
            let s = of(grid[start]);
            let mut end = start + 1;
            while end < grid.len() && of(grid[end]) == s {
                end += 1;
            }
            let (k_lo, k_hi) = (
                grid[start].exp() / self.mean_speed,
                grid[end - 1].exp() / self.mean_speed,
            );
            let h: Vec<f64> = self
                .wheels
                .iter()
                .map(|w| filter_bound(&w.filter, k_lo, k_hi))
                .collect();
            // A point within 1e-9 of an interval's end (in units of the
            // step) may round into the neighbouring stencil (ln e^nu is nu
            // to a few ulps, 1e-11 of the step): its neighbour's bound too.
            let frac = |nu: f64| {
                let t = (nu - c.ln0) / c.step;
                t - t.floor()
            };
            let below = usize::from(frac(grid[start]) < 1e-9);
            let above = usize::from(frac(grid[end - 1]) > 1.0 - 1e-9);
            let near = s.saturating_sub(below)..(s + 1 + above).min(last + 1);
            let (_, value, spread, scale) = self.group_value(&stencils, near.clone(), &h);
            let b = (near.start..(near.end + 3).min(c.nodes.len()))
                .map(|q| c.nodes[q].1)
                .fold(0.0, f64::max);
            // A NaN bound is never pruned.
            let value = nan_up(value);
            let bound = nan_up((2.0 * b + (c.eps + 8.0 * f64::EPSILON) * scale * spread) * MARGIN);
            groups.push(Group {
                start,
                end,
                value,
                bound,
            });
            start = end;
        }
        groups
    }

    /// Bounds over one group (its stencils `near`, the filters' largest
    /// gains `h`): (sum_jl |phi_jl| |e_jl|, the value's upper bound,
    /// sum_jl |phi_jl|, max |e_jl|). The value Re sum_jl phi_jl e_jl, with
    /// phi_jj = a_jj real and, for j < l, phi_jl = a_jl e^{i t},
    /// phi_lj = a_lj e^{-i t} (a_jl = K_b,j H_j H_l / k_c,j, t = k (s_j -
    /// s_l)): the diagonal a_jj Re e_jj, the pair
    /// (a_jl + a_lj) cos t Re e_jl - (a_jl - a_lj) sin t Im e_jl plus
    /// a_lj e^{-i t} (e_lj - e_jl). The value's bound is raised by 1e-12
    /// of the triangle bound for the rounding of the phases.
    fn group_value(
        &self,
        stencils: &[Stencil],
        near: std::ops::Range<usize>,
        h: &[f64],
    ) -> (f64, f64, f64, f64) {
        let n = self.wheels.len();
        let most =
            |f: &dyn Fn(&Stencil) -> f64| near.clone().map(|q| f(&stencils[q])).fold(0.0, f64::max);
        let gain: Vec<f64> = self
            .wheels
            .iter()
            .map(|w| w.wear_gain / w.contact_stiffness)
            .collect();
        let (mut triangle, mut value, mut spread, mut scale) = (0.0, 0.0, 0.0, 0.0f64);
        for j in 0..n {
            for l in 0..n {
                let i = j * n + l;
                let phi = gain[j].abs() * h[j] * h[l] * MARGIN;
                let e = most(&|s| s.abs[i]);
                triangle += phi * e;
                spread += phi;
                scale = scale.max(e);
                let hh = h[j] * h[l] * MARGIN;
                if j == l {
                    value += if gain[j] >= 0.0 {
                        phi * most(&|s| s.re_up[i])
                    } else {
                        phi * most(&|s| s.re[i])
                    };
                } else if j < l {
                    value += (gain[j] + gain[l]).abs() * hh * most(&|s| s.re[i])
                        + (gain[j] - gain[l]).abs() * hh * most(&|s| s.im[i])
                        + gain[l].abs() * hh * most(&|s| s.asym[i]);
                }
            }
        }
        let value = (value + 1e-12 * triangle) * MARGIN;
        (
            triangle * MARGIN,
            value.min(triangle * MARGIN),
            spread,
            scale,
        )
    }

    /// The index of the largest scanned value on `grid` (the last of
    /// equal ones, as `max_by` ranks them) and the largest error bound of
    /// the scan, exactly as [`TrainTransfer::fast_scan`] gives them, from
    /// the coarse intervals that can hold them: the intervals in order of
    /// their value bound until it falls below the best value found, then
    /// those whose error-bound bound exceeds the largest bound found.
    /// `None` for an empty grid.
    pub fn fast_scan_top(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Option<(usize, f64)>> {
        let Some(c) = self.coarse(nodes, grid, smooth_step)? else {
            return Ok(None);
        };
        Ok(self.top_of(&c, grid))
    }

    /// The peak of the scan over `grid` from the coarse averages `c`
    /// ([`TrainTransfer::fast_scan_top`]); `None` for an empty grid.
    pub(super) fn top_of(&self, c: &Coarse, grid: &[f64]) -> Option<(usize, f64)> {
        use crate::numeric::par;
        const BATCH: usize = 8;
        let mut groups = self.groups(c, grid);
        groups.sort_by(|a, b| b.value.total_cmp(&a.value));
        let n = self.wheels.len();
        let eval = |g: &Group| {
            let mut p = Point::new(n);
            let mut best: Option<(usize, f64)> = None;
            for (i, &nu) in grid.iter().enumerate().take(g.end).skip(g.start) {
                let (v, _) = self.scan_point(c, nu, &mut p, false);
                if best.is_none_or(|(_, bv)| v.total_cmp(&bv).is_ge()) {
                    best = Some((i, v));
                }
            }
            best
        };
        let bound_of = |g: &Group| {
            let mut p = Point::new(n);
            grid[g.start..g.end]
                .iter()
                .map(|&nu| self.scan_bound(c, nu, &mut p))
                .fold(0.0f64, f64::max)
        };
        // The values, in order of their groups' bounds, until the bound
        // falls below the best value found.
        let mut best: Option<(usize, f64)> = None;
        let mut next = 0;
        while next < groups.len() {
            if best.is_some_and(|(_, v)| groups[next].value < v) {
                break;
            }
            let to = (next + BATCH).min(groups.len());
            let found = par::map(to - next, &|i| eval(&groups[next + i]));
            for (i, v) in found.into_iter().flatten() {
                if best.is_none_or(|(bi, bv)| v.total_cmp(&bv).then(i.cmp(&bi)).is_gt()) {
                    best = Some((i, v));
                }
            }
            next = to;
        }
        // The error bounds, in order of their groups' bounds, until the
        // bound falls to the largest found.
        groups.sort_by(|a, b| b.bound.total_cmp(&a.bound));
        let mut bound = 0.0f64;
        for chunk in groups.chunks(BATCH) {
            if chunk[0].bound <= bound {
                break;
            }
            let found: Vec<f64> = par::map(chunk.len(), &|i| bound_of(&chunk[i]));
            bound = found.into_iter().fold(bound, f64::max);
        }
        best.map(|(i, _)| (i, bound))
    }

    /// The coarse averages of the scan over `grid` (module documentation
    /// of [`TrainTransfer::fast_scan`]); `None` for an empty grid.
    pub(super) fn coarse(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Option<Coarse>> {
        use crate::numeric::par;
        let (lo, hi) = match (grid.first(), grid.last()) {
            (Some(&a), Some(&b)) if b >= a => (a, b),
            _ => return Ok(None),
        };
        let step = self.receptance_step.max(smooth_step);
        let nc = ((hi - lo) / step).ceil() as usize + 4;
        let ln0 = lo - step;
        let coarse: Vec<(Vec<Complex64>, f64)> = par::map(nc, &|j| {
            self.mean_inverse(nodes, (ln0 + step * j as f64).exp())
        });
        self.checked(nodes, ln0, step, coarse).map(Some)
    }

    /// The coarse averages `coarse` at `ln0 + j step` (ln w) with their
    /// interpolation's relative error measured against the speed average
    /// at `nodes` ([`TrainTransfer::mean_inverse`]) at the midpoints of
    /// every 8th interval; refused where it is not finite.
    pub(super) fn checked(
        &self,
        nodes: &[(f64, f64)],
        ln0: f64,
        step: f64,
        coarse: Vec<(Vec<Complex64>, f64)>,
    ) -> Result<Coarse> {
        use crate::numeric::par;
        let nc = coarse.len();
        let checked: Vec<usize> = (1..nc - 2).step_by(8).collect();
        // The largest gap, folded in order (max: the same in any order).
        let eps = par::map(checked.len(), &|i| {
            let j = checked[i];
            let omega = (ln0 + step * (j as f64 + 0.5)).exp();
            let (direct, _) = self.mean_inverse(nodes, omega);
            let (interp, _) = super::interpolate(&coarse, ln0, step, omega);
            super::relative_gap(&interp, &direct)
        })
        .into_iter()
        .fold(0.0, f64::max);
        if !eps.is_finite() {
            return Err(not_finite());
        }
        Ok(Coarse {
            ln0,
            step,
            nodes: coarse,
            eps,
        })
    }
}

/// x, or +inf for a NaN.
fn nan_up(x: f64) -> f64 {
    if x.is_nan() { f64::INFINITY } else { x }
}

/// The refusal of a scan whose speed average is not finite.
fn not_finite() -> Error {
    Error::Accuracy {
        reason: "the train's speed average is not a finite number on the search band".into(),
    }
}

#[cfg(test)]
mod tests {
    use crate::growth::receptance::{Band, scan_nodes, speed_support};
    use crate::growth::report::GrowthRequest;
    use crate::growth::train::TrainPass;
    use crate::physical::{track::derive_track, train::derive_train};
    use crate::speed::SpeedDistribution;
    use crate::train::Train;
    use std::f64::consts::TAU;

    /// Every coarse interval's bounds (of the value and of the error bound,
    /// [`TrainTransfer::groups`], with the inner weights' 9/8) hold at every
    /// one of its fine points, as the full scan forms them: the four-axle
    /// car on the discrete example track over 150-1600 Hz at constant speed
    /// (Gauss nodes) and under a 5 % normal spread (the convolution), on the
    /// search's own fine grid. The tightest interval is printed: a bound
    /// that a point reaches to within 1e-3 would show the bound as tight as
    /// it can be, one far above every point as loose.
    #[test]
    fn interval_bounds_hold_at_every_point() {
        let d = derive_track(
            include_str!("../../../examples/track-60e1-physical.toml"),
            None,
            None,
        )
        .unwrap();
        let t = derive_train(&d, &Train::at_offsets(&[0.0, 2.5, 12.6, 15.1]).unwrap()).unwrap();
        let band = Band {
            fmin_hz: 150.0,
            fmax_hz: 1600.0,
        };
        for dist in [
            SpeedDistribution::Constant,
            SpeedDistribution::Normal { std: 0.05 },
        ] {
            let request = GrowthRequest::named("x");
            let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
            let tf = pass.transfer();
            let (lo, hi) = ((TAU * 150.0).ln(), (TAU * 1600.0).ln());
            let n = ((hi - lo) / tf.grid_step(TAU * 1600.0)).ceil() as usize + 1;
            let grid: Vec<f64> = (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                .collect();
            let nodes = scan_nodes(&dist);
            let c = match dist {
                SpeedDistribution::Normal { std } => tf
                    .coarse_spread(
                        std,
                        speed_support(&dist),
                        &nodes,
                        &grid,
                        tf.receptance_step().max(std / 6.0),
                    )
                    .unwrap(),
                _ => tf.coarse(&nodes, &grid, tf.receptance_step()).unwrap(),
            }
            .unwrap();
            let values = tf.values_of(&c, &grid);
            let mut tightest: f64 = f64::INFINITY;
            for g in tf.groups(&c, &grid) {
                let top = values[g.start..g.end]
                    .iter()
                    .fold((f64::MIN, 0.0f64), |a, v| (a.0.max(v.0), a.1.max(v.1)));
                assert!(
                    top.0 <= g.value,
                    "{dist:?} {}: value {} > {}",
                    g.start,
                    top.0,
                    g.value
                );
                assert!(
                    top.1 <= g.bound,
                    "{dist:?} {}: bound {} > {}",
                    g.start,
                    top.1,
                    g.bound
                );
                if top.0 > 0.0 {
                    tightest = tightest.min(g.value / top.0 - 1.0);
                }
            }
            eprintln!("{dist:?}: tightest value bound {tightest:.1e} above its best point");
        }
    }
}
