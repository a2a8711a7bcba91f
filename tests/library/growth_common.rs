//! A slow, independent reference for the growth analysis, shared by the
//! reference tests and the benchmark's baseline: adaptive 20-point
//! Gauss-Legendre bisection (nodes by Newton's method) from a uniform split
//! of the support, with no knowledge of where the resonances are, and a
//! dense uniform frequency grid refined by golden-section search.
#![allow(dead_code)]

use corrugation::ModalModel;
use corrugation::pass::PassTransfer;
use corrugation::speed::SpeedDistribution;
use std::f64::consts::TAU;

/// The issue-2 example model (Table-1-like) with K_b = 2e-7.
pub fn example(kb: f64) -> ModalModel {
    ModalModel::example(kb)
}

/// Gauss-Legendre nodes and weights on [-1, 1] by Newton on P_n.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// The reference's absolute tolerance in units of |K_b|: 1e-12 of the
/// resonant gain 120 |K_b|.
pub const REF_TOL: f64 = 1.2e-10;

pub struct Reference {
    rule: Vec<(f64, f64)>,
}

impl Reference {
    pub fn new() -> Self {
        Reference {
            rule: gauss_legendre(20),
        }
    }
    fn panel<F: Fn(f64) -> f64>(&self, f: &F, a: f64, b: f64) -> f64 {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        self.rule
            .iter()
            .map(|&(x, w)| w * f(c + h * x))
            .sum::<f64>()
            * h
    }
    fn adapt<F: Fn(f64) -> f64>(
        &self,
        f: &F,
        a: f64,
        b: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let m = 0.5 * (a + b);
        let (l, r) = (self.panel(f, a, m), self.panel(f, m, b));
        if (l + r - whole).abs() <= tol || depth > 30 {
            l + r
        } else {
            self.adapt(f, a, m, l, 0.5 * tol, depth + 1)
                + self.adapt(f, m, b, r, 0.5 * tol, depth + 1)
        }
    }
    /// int_lo^hi f, absolute tolerance `tol`, from 64 uniform panels.
    pub fn integrate<F: Fn(f64) -> f64>(&self, f: &F, lo: f64, hi: f64, tol: f64) -> f64 {
        let n = 64;
        let h = (hi - lo) / n as f64;
        (0..n)
            .map(|k| {
                let (a, b) = (lo + k as f64 * h, lo + (k + 1) as f64 * h);
                self.adapt(f, a, b, self.panel(f, a, b), tol / n as f64, 0)
            })
            .sum()
    }
    /// E[ln|A(i w; x)|] by brute force, to an absolute 1e-12 of the
    /// resonant one-pass gain |K_b| / (4 zeta) ~ 120 |K_b| (the rounding of
    /// the panel sums sits near 1e-15 of it, so this is reachable).
    pub fn log_gain(&self, tf: &PassTransfer, dist: &SpeedDistribution, omega: f64) -> f64 {
        let tol = REF_TOL * tf.wear_gain().abs();
        match dist {
            SpeedDistribution::Constant => tf.log_gain(omega, 1.0),
            SpeedDistribution::Normal { std } => {
                let f = |x: f64| {
                    let z = (x - 1.0) / std;
                    tf.log_gain(omega, x) * (-0.5 * z * z).exp() / (std * TAU.sqrt())
                };
                self.integrate(&f, 1.0 - 9.0 * std, 1.0 + 9.0 * std, tol)
            }
            d => {
                let (lo, hi) = d.support();
                let f = |x: f64| tf.log_gain(omega, x) * d.pdf(x).unwrap();
                self.integrate(&f, lo, hi, tol)
            }
        }
    }
    /// max over f in [f_lo, f_hi] Hz of the brute-force log gain: a uniform
    /// grid of `n` points, then golden-section search on the best cell.
    pub fn peak(
        &self,
        tf: &PassTransfer,
        dist: &SpeedDistribution,
        f_lo: f64,
        f_hi: f64,
        n: usize,
    ) -> (f64, f64) {
        let g = |f: f64| self.log_gain(tf, dist, TAU * f);
        let step = (f_hi - f_lo) / (n - 1) as f64;
        let (mut kbest, mut vbest) = (0, f64::NEG_INFINITY);
        for k in 0..n {
            let v = g(f_lo + k as f64 * step);
            if v > vbest {
                kbest = k;
                vbest = v;
            }
        }
        assert!(
            kbest > 0 && kbest + 1 < n,
            "reference peak at the grid edge"
        );
        let (mut a, mut b) = (
            f_lo + (kbest - 1) as f64 * step,
            f_lo + (kbest + 1) as f64 * step,
        );
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
        let (mut gc, mut gd) = (g(c), g(d));
        while b - a > 1e-9 * b {
            if gc > gd {
                b = d;
                d = c;
                gd = gc;
                c = b - r * (b - a);
                gc = g(c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + r * (b - a);
                gd = g(d);
            }
        }
        let f = 0.5 * (a + b);
        (f, g(f))
    }
}
