//! The growth analysis against a slow, independent, high-accuracy
//! reference: adaptive 20-point Gauss-Legendre bisection (nodes computed
//! here by Newton's method, no knowledge of where the resonances are)
//! started from a uniform split of the support, and a dense uniform
//! frequency grid refined by golden-section search. The issue's
//! requirement: G_r relative error <= 1e-6.

use corrugation::growth::{
    GrowthOptions, ModeCoupling, expected_log_gain, expected_log_gain_with, growth_rate,
};
use corrugation::pass::PassTransfer;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use corrugation::{ModalModel, Mode};
use std::f64::consts::TAU;

/// The issue-2 example model (Table-1-like) with K_b = 2e-7.
fn example(kb: f64) -> ModalModel {
    ModalModel {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: 1.254e9,
        wear_gain: kb,
        wear_acceleration: 1.0,
        modes: vec![
            Mode {
                frequency_hz: 297.53,
                damping_ratio: 0.0021,
                modal_mass: 580763.7,
                wheel_participation: 40.733,
            },
            Mode {
                frequency_hz: 5095.9,
                damping_ratio: 0.01,
                modal_mass: 50.004,
                wheel_participation: -0.003507,
            },
        ],
    }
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
const REF_TOL: f64 = 1.2e-10;

struct Reference {
    rule: Vec<(f64, f64)>,
}

impl Reference {
    fn new() -> Self {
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
    fn integrate<F: Fn(f64) -> f64>(&self, f: &F, lo: f64, hi: f64, tol: f64) -> f64 {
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
    fn log_gain(&self, tf: &PassTransfer, dist: &SpeedDistribution, omega: f64) -> f64 {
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
    fn peak(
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

fn dists() -> Vec<(&'static str, SpeedDistribution)> {
    vec![
        ("constant", SpeedDistribution::Constant),
        (
            "normal 2%",
            SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.02)).unwrap(),
        ),
        (
            "normal 0.1%",
            SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.001)).unwrap(),
        ),
        (
            "uniform 5%",
            SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.05)).unwrap(),
        ),
        (
            "triangular 4%",
            SpeedDistribution::symmetric(Family::Triangular, Spread::Std(0.04)).unwrap(),
        ),
        (
            "skewed triangle",
            SpeedDistribution::Triangular {
                lower: 0.9,
                mode: 1.05,
                upper: 1.1,
            },
        ),
        (
            "truncated normal",
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.06,
                lower: 0.92,
                upper: 1.2,
            },
        ),
    ]
}

#[test]
fn expected_log_gain_matches_reference_within_its_bound() {
    let model = example(2e-7);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let opts = GrowthOptions::default();
    // Frequencies around the 300 Hz resonance (the sharp features), one
    // near the second mode and two far away.
    let freqs = [
        50.0, 280.0, 297.53, 298.2, 305.0, 318.0, 340.0, 1500.0, 5095.9, 5200.0,
    ];
    for (name, d) in dists() {
        for &f in &freqs {
            let w = TAU * f;
            let est = expected_log_gain_with(&tf, &d, w, &opts).unwrap();
            let r = reference.log_gain(&tf, &d, w);
            // The reference is good to its tolerance REF_TOL |K_b|; the
            // stated bound must cover the difference up to that.
            let diff = (est.value - r).abs();
            assert!(
                diff <= est.error + REF_TOL * model.wear_gain,
                "{name} at {f} Hz: {} vs {r}: diff {diff:e} > bound {:e}",
                est.value,
                est.error
            );
            // The plain function gives the same value.
            assert_eq!(expected_log_gain(&tf, &d, w), est.value);
        }
    }
}

#[test]
fn growth_rate_relative_error_below_1e_6_against_reference() {
    let model = example(2e-7);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let opts = GrowthOptions::default();
    for (name, d) in dists() {
        let g = growth_rate(&model, &d, &opts).unwrap();
        // The peak is the 300 Hz mode's; search 250-420 Hz on a 0.05 Hz
        // grid (the narrowest peak, at constant speed, is ~1.2 Hz wide).
        let (f_ref, lg_ref) = reference.peak(&tf, &d, 250.0, 420.0, 3401);
        let gr_ref = lg_ref.exp_m1();
        let rel = (g.growth_rate - gr_ref).abs() / gr_ref;
        println!(
            "{name}: G_r {:.12e} ref {:.12e} rel {rel:.2e} (bound {:.1e}); peak {:.6} Hz ref {:.6}",
            g.growth_rate,
            gr_ref,
            g.error_estimate / g.growth_rate,
            g.peak_frequency_hz,
            f_ref
        );
        assert!(rel <= 1e-6, "{name}: relative error {rel:e}");
        // And the stated bound covers the difference, up to the reference's
        // own tolerance (ln g differs from G_r by a factor 1 + G_r ~ 1).
        assert!(
            (g.growth_rate - gr_ref).abs() <= g.error_estimate + 2.0 * REF_TOL * model.wear_gain,
            "{name}: bound {:e}",
            g.error_estimate
        );
        // The peak frequency agrees to the flatness of the top: 1e-4 of it.
        assert!(
            (g.peak_frequency_hz - f_ref).abs() < 1e-4 * f_ref,
            "{name}: {} vs {f_ref}",
            g.peak_frequency_hz
        );
        // G_r is exactly expm1 of the peak log gain.
        assert_eq!(g.growth_rate, g.log_gain_peak.exp_m1());
    }
}

#[test]
fn independent_mode_option_matches_reference_too() {
    let model = example(2e-6);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.03)).unwrap();
    let opts = GrowthOptions {
        coupling: ModeCoupling::Independent,
        ..GrowthOptions::default()
    };
    let w = TAU * 310.0;
    let est = expected_log_gain_with(&tf, &d, w, &opts).unwrap();
    let f = |x: f64| {
        let z = (x - 1.0) / 0.03;
        tf.log_gain_independent(w, x) * (-0.5 * z * z).exp() / (0.03 * TAU.sqrt())
    };
    let r = reference.integrate(&f, 1.0 - 0.27, 1.0 + 0.27, REF_TOL * 2e-6);
    assert!((est.value - r).abs() <= est.error + REF_TOL * 2e-6);
}
