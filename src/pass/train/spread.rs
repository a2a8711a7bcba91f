//! The speed average of a train's fast scan under a normal spread by one
//! convolution (docs/model.md, "The pass of a train", "The speed average
//! as a convolution").
//!
//! With u = ln x, the coarse average at the mean-speed frequency w is
//!
//! ```text
//! E_x[F(x w)] = int F(w e^u) p(e^u) e^u du      (F = M^{-1}, and the E|w|^2 bound's integrand)
//! ```
//!
//! a convolution in ln w. On the uniform grid ln f_i = ln f_0 + i h of the
//! rail table (h its step) the trapezoid rule in u at the same step takes
//! F at the grid's own frequencies: F is formed once per grid frequency
//! (one inversion each, the rail's entries the table's own values, not
//! interpolated) and every coarse node, placed on the grid, is the sum
//! E ~ sum_m c_m F_{i + m} with c_m = h e^{mh} p(e^{mh}) (halved at the two
//! ends of the support). The integrand is analytic in a strip of half-width
//! about eta / 2 in u (the least damped resonance), so the rule's error
//! falls as exp(-2 pi (eta / 2) / h) (e^-50 at h = eta / 16); the normal's
//! tails beyond the support are left out as the Gauss rule of the generic
//! scan leaves them. What is measured and stated is the distance from the
//! generic scan: the interpolation check of [`TrainTransfer::checked`]
//! compares the interpolated averages with the Gauss rule's at the
//! midpoints of every 8th coarse interval, so its relative error `eps`
//! holds the two rules' difference and the interpolation's together.

use num_complex::Complex64;

use super::TrainTransfer;
use super::scan::Coarse;
use crate::error::Result;
use crate::speed::SpeedDistribution;

/// The narrowest spread, in steps of the lattice, averaged by the
/// convolution ([`TrainTransfer::coarse_spread`]).
const MIN_STEPS_PER_STD: f64 = 3.0;

/// The frequencies F is formed at: ln f_i = `ln_f0` + i `step` (Hz).
struct Lattice {
    ln_f0: f64,
    step: f64,
}

impl TrainTransfer {
    /// [`TrainTransfer::fast_scan`] under a normal spread of the speed
    /// ratio of std `std` on `range` (the support the generic scan
    /// integrates over, [`crate::growth::receptance::speed_support`]), the
    /// coarse averages by the convolution of the module documentation;
    /// `nodes` the generic scan's (the check of the averages).
    pub fn fast_scan_spread(
        &self,
        std: f64,
        range: (f64, f64),
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Vec<(f64, f64)>> {
        let Some(c) = self.coarse_spread(std, range, nodes, grid, smooth_step)? else {
            return Ok(Vec::new());
        };
        Ok(self.values_of(&c, grid))
    }

    /// [`TrainTransfer::fast_scan_top`] with the coarse averages of
    /// [`TrainTransfer::fast_scan_spread`].
    pub fn fast_scan_top_spread(
        &self,
        std: f64,
        range: (f64, f64),
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Option<(usize, f64)>> {
        let Some(c) = self.coarse_spread(std, range, nodes, grid, smooth_step)? else {
            return Ok(None);
        };
        Ok(self.top_of(&c, grid))
    }

    /// The coarse averages over `grid` by the convolution (module
    /// documentation; the Gauss nodes' [`TrainTransfer::coarse`] for a
    /// spread narrower than [`MIN_STEPS_PER_STD`] steps): the coarse step the largest multiple of the
    /// lattice's step h at most `smooth_step` (and at least h), the first
    /// node on the lattice at or below grid[0] - one coarse step, the last
    /// at least two coarse steps above the grid's end; `None` for an empty
    /// grid.
    pub(super) fn coarse_spread(
        &self,
        std: f64,
        range: (f64, f64),
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Option<Coarse>> {
        use crate::numeric::par;
        let (lo, hi) = match (grid.first(), grid.last()) {
            (Some(&a), Some(&b)) if b >= a => (a, b),
            _ => return Ok(None),
        };
        let ln_tau = std::f64::consts::TAU.ln();
        let lattice = match &self.table {
            Some(t) => Lattice {
                ln_f0: t.ln_f0,
                step: t.step,
            },
            None => Lattice {
                ln_f0: lo - ln_tau,
                step: self.receptance_step,
            },
        };
        let h = lattice.step;
        // The trapezoid rule resolves the density itself where its width is
        // a few steps (error ~ exp(-2 pi^2 (std / h)^2), 1e-77 at 3 steps);
        // a narrower spread keeps the Gauss nodes.
        if std < MIN_STEPS_PER_STD * h {
            return self.coarse(nodes, grid, smooth_step);
        }
        let stride =
            ((self.receptance_step.max(smooth_step) / h * (1.0 + 1e-12)).floor() as i64).max(1);
        let step = stride as f64 * h;
        // Coarse node j at lattice index first + j stride.
        let first = ((lo - step - ln_tau - lattice.ln_f0) / h).floor() as i64;
        let nc = ((hi - (ln_tau + lattice.ln_f0 + h * first as f64)) / step).ceil() as usize + 3;
        let weights = normal_weights(std, range, h);
        let m_lo = weights.first().map_or(0, |w| w.0);
        let m_hi = weights.last().map_or(0, |w| w.0);
        let start = first + m_lo;
        let end = first + (nc as i64 - 1) * stride + m_hi;
        let (f, s) = self.inverses_on(&lattice, start, end);
        let nn = self.wheels.len() * self.wheels.len();
        let coarse: Vec<(Vec<Complex64>, f64)> = par::map(nc, &|j| {
            let base = (j as i64 * stride + first + m_lo - start) as usize;
            let mut acc = vec![0.0; 2 * nn];
            let mut bound = 0.0;
            for (k, &(_, c)) in weights.iter().enumerate() {
                let row = &f[(base + k) * 2 * nn..(base + k + 1) * 2 * nn];
                for (a, v) in acc.iter_mut().zip(row) {
                    *a += c * v;
                }
                bound += c * s[base + k];
            }
            let mean = acc
                .chunks_exact(2)
                .map(|p| Complex64::new(p[0], p[1]))
                .collect();
            (mean, bound)
        });
        let ln0 = ln_tau + lattice.ln_f0 + h * first as f64;
        self.checked(nodes, ln0, step, coarse).map(Some)
    }

    /// M^{-1} (row-major, re and im interleaved, 2 n^2 numbers per
    /// frequency) and (sum_jl |K_b,j| / k_c,j |(M^{-1})_jl|)^2 at the
    /// lattice's frequencies `start..=end`: the rail's entries the table's
    /// values at its own nodes, evaluated directly beyond it.
    fn inverses_on(&self, lattice: &Lattice, start: i64, end: i64) -> (Vec<f64>, Vec<f64>) {
        use crate::numeric::par;
        let n = self.wheels.len();
        let gain: Vec<f64> = self
            .wheels
            .iter()
            .map(|c| c.wear_gain.abs() / c.contact_stiffness)
            .collect();
        let count = usize::try_from(end - start + 1).unwrap_or(0);
        let rows: Vec<(Vec<f64>, f64)> = par::map_init(
            count,
            &|| {
                (
                    Vec::with_capacity(self.entries.len()),
                    Vec::with_capacity(n * n),
                    vec![Complex64::new(0.0, 0.0); n * n],
                )
            },
            &|(rail, m, inv), j| {
                let i = start + j as i64;
                let f = (lattice.ln_f0 + lattice.step * i as f64).exp();
                let tabled = self.table.as_ref().and_then(|t| {
                    usize::try_from(i)
                        .ok()
                        .and_then(|i| t.values.get(i))
                        .filter(|_| t.ln_f0 == lattice.ln_f0 && t.step == lattice.step)
                });
                match tabled {
                    Some(v) => {
                        rail.clear();
                        rail.extend_from_slice(v);
                    }
                    None => self.entries_at(f, rail),
                }
                self.fill_matrix(std::f64::consts::TAU * f, f, rail, m);
                super::invert_into(m, inv, n);
                let mut s = 0.0;
                let mut row = Vec::with_capacity(2 * n * n);
                for (e, v) in inv.iter().enumerate() {
                    row.push(v.re);
                    row.push(v.im);
                    s += gain[e / n] * v.norm_sqr().sqrt();
                }
                (row, s * s)
            },
        );
        let mut f = Vec::with_capacity(rows.len() * 2 * n * n);
        let mut s = Vec::with_capacity(rows.len());
        for (row, b) in rows {
            f.extend_from_slice(&row);
            s.push(b);
        }
        (f, s)
    }
}

/// The trapezoid rule in u = ln x at step `h` for a normal speed ratio of
/// std `std` on the support `range`: (m, h e^{mh} p(e^{mh})) for every m
/// with e^{mh} in the support, halved at the two ends, p the density the
/// generic scan integrates against (the normal's pdf at x plus at -x, its
/// tail below 0 folded onto x > 0).
fn normal_weights(std: f64, range: (f64, f64), h: f64) -> Vec<(i64, f64)> {
    let d = SpeedDistribution::Normal { std };
    let pdf = |x: f64| d.pdf(x).unwrap_or(0.0) + d.pdf(-x).unwrap_or(0.0);
    let m_lo = (range.0.ln() / h).ceil() as i64;
    let m_hi = (range.1.ln() / h).floor() as i64;
    (m_lo..=m_hi)
        .map(|m| {
            let x = (h * m as f64).exp();
            let end = if m == m_lo || m == m_hi { 0.5 } else { 1.0 };
            (m, end * h * x * pdf(x))
        })
        .collect()
}
