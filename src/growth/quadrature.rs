//! Pole-aware adaptive Gauss-Kronrod quadrature for the speed average of
//! eq (12)-(13), E[f(x)] = int f(x) p(x) dx.
//!
//! ## Method
//!
//! The integrand ln|A(i w; x)| p(x) is analytic in x except near the
//! complex points where a mode resonates at speed ratio x: x_p = -i s_p / w
//! for each pole s_p of A(s; 1), i.e. x_p = (w_i / w)(+-sqrt(1 - zeta_i^2) +
//! i zeta_i) for an underdamped mode, a distance zeta_i w_i / w from the real
//! axis. ln|.| continues analytically as (1/2) ln((1 + w(x))(1 + w*(x))), whose
//! singularities are these points and their conjugates (and the zeros of 1 + w,
//! within a relative distance ~|K_b| of them). The pdf adds kinks (support
//! ends, the triangle's mode) and, for the normal, a length scale sigma.
//!
//! 1. **Initial mesh.** Breakpoints at the kinks; then, marching from left to
//!    right, each panel [x, x + h] is made as long as possible subject to
//!    (a) every singularity p lies at least `beta` half-lengths from the
//!    panel centre, |x + h/2 - p| >= beta h / 2, and (b) h <= sigma for the
//!    normal families. With `beta` = [`POLE_CLEARANCE`] = 3 every singularity
//!    lies outside the Bernstein ellipse of parameter rho = beta + sqrt(beta^2 - 1)
//!    = 5.83 of its panel, so the 7-point Gauss rule errs by O(rho^-14) ~ 2e-11
//!    and the 15-point Kronrod rule by O(rho^-23) ~ 1e-18 of the panel's
//!    integrand scale. Panels grow geometrically (ratio 2 for beta = 3) away from
//!    each resonance, so a resonance of width zeta inside a spread sigma costs
//!    about 2 log2(sigma / zeta) + 3 panels.
//! 2. **Adaptive refinement.** Each panel gets a G7-K15 pair; the Kronrod
//!    value is used and |K15 - G7| (the error of the *Gauss* rule, a
//!    conservative bound for the Kronrod value) is the panel's error
//!    estimate. While the summed estimate exceeds the tolerance, the panel
//!    with the largest estimate is bisected (at most [`MAX_PANELS`] panels).
//!
//! The stated error of a result is that summed |K15 - G7| bound. In the tests
//! the true error of the Kronrod sum is orders of magnitude below it.

use num_complex::Complex64;
use std::collections::BinaryHeap;

/// Clearance of every singularity from its panel, in panel half-lengths
/// (the `beta` of the module documentation).
pub const POLE_CLEARANCE: f64 = 3.0;

/// Most panels the adaptive refinement may create before it gives up.
pub const MAX_PANELS: usize = 4000;

/// QUADPACK qk15 Kronrod nodes on [0, 1) (largest first; the last is 0).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// QUADPACK qk15 Kronrod weights for [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
/// 7-point Gauss weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One G7-K15 panel: (Kronrod value, |Kronrod - Gauss|).
pub fn gk15<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for j in 0..7 {
        let dx = h * XGK[j];
        let s = f(c - dx) + f(c + dx);
        k += WGK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// The 7-point Gauss rule alone on each panel (the nodes of [`gk15`] at
/// odd positions), summed in panel order: half the cost of [`integrate`],
/// with no error estimate. On the initial mesh its error is O(rho^-14) ~ 2e-11
/// of the integrand scale (module documentation); used to scan frequencies.
pub fn gauss7<F: Fn(f64) -> f64>(f: &F, panels: &[(f64, f64)]) -> f64 {
    neumaier_sum(panels.iter().map(|&(a, b)| {
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        let mut g = WG[3] * f(c);
        for j in [1, 3, 5] {
            let dx = h * XGK[j];
            g += WG[j / 2] * (f(c - dx) + f(c + dx));
        }
        g * h
    }))
}

/// The nodes and weights of [`gauss7`] on `panels`, in the order it visits
/// them: sum w_i f(x_i) is its value (up to the order of summation).
pub fn gauss7_nodes(panels: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(7 * panels.len());
    for &(a, b) in panels {
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        out.push((c, WG[3] * h));
        for j in [1, 3, 5] {
            let dx = h * XGK[j];
            out.push((c - dx, WG[j / 2] * h));
            out.push((c + dx, WG[j / 2] * h));
        }
    }
    out
}

/// Description of where an integrand is not smooth, for the initial mesh.
#[derive(Debug, Clone, Default)]
pub struct MeshHints {
    /// Points inside the interval where the integrand has a kink or jump.
    pub breakpoints: Vec<f64>,
    /// Complex singularities of the integrand near the real axis.
    pub singularities: Vec<Complex64>,
    /// Longest panel allowed anywhere (e.g. sigma of a normal pdf); infinite
    /// for none.
    pub max_panel: f64,
}

/// The longest h such that the panel [x, x + h] keeps the singularity `p`
/// at least `beta` half-lengths from its centre: the positive root of
/// (d + h/2)^2 + g^2 = beta^2 h^2 / 4, d = x - Re p, g = |Im p|.
fn clearance_length(x: f64, p: Complex64, beta: f64) -> f64 {
    let d = x - p.re;
    let g2 = p.im * p.im;
    let a = 0.25 * (beta * beta - 1.0);
    let r2 = d * d + g2;
    (d + (d * d + 4.0 * a * r2).sqrt()) / (2.0 * a)
}

/// The initial panels of [lo, hi] for `hints` (module documentation, step 1).
pub fn initial_mesh(lo: f64, hi: f64, hints: &MeshHints) -> Vec<(f64, f64)> {
    let mut stops: Vec<f64> = hints
        .breakpoints
        .iter()
        .copied()
        .filter(|&b| b > lo && b < hi)
        .collect();
    stops.push(hi);
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    let scale = (hi - lo).max(hi.abs()).max(f64::MIN_POSITIVE);
    let min_len = 1e-13 * scale;
    let mut panels = Vec::new();
    let mut x = lo;
    for &stop in &stops {
        while x < stop {
            let mut h = hints.max_panel.min(stop - x);
            for &p in &hints.singularities {
                h = h.min(clearance_length(x, p, POLE_CLEARANCE));
            }
            let h = h.max(min_len);
            let end = if x + h >= stop - 0.5 * min_len {
                stop
            } else {
                x + h
            };
            panels.push((x, end));
            x = end;
        }
    }
    panels
}

/// The result of one quadrature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The integral (sum of the Kronrod panel values).
    pub value: f64,
    /// Summed |K15 - G7| over the panels: a conservative error bound.
    pub error: f64,
    /// Integrand evaluations spent.
    pub evaluations: usize,
    /// Whether the error bound met the requested tolerance.
    pub converged: bool,
}

#[derive(Debug, Clone, Copy)]
struct Panel {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
}

impl PartialEq for Panel {
    fn eq(&self, other: &Self) -> bool {
        self.error.total_cmp(&other.error).is_eq()
    }
}
impl Eq for Panel {}
impl PartialOrd for Panel {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Panel {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.error.total_cmp(&other.error)
    }
}

/// Integrates `f` over the panels, bisecting the worst panel until the
/// summed error bound is at most `abs_tol` (module documentation, step 2).
/// Panel sums are formed in panel order (left to right), so the result does
/// not depend on the order in which panels were refined.
pub fn integrate<F: Fn(f64) -> f64>(f: &F, panels: &[(f64, f64)], abs_tol: f64) -> Estimate {
    let mut heap: BinaryHeap<Panel> = panels
        .iter()
        .map(|&(a, b)| {
            let (value, error) = gk15(f, a, b);
            Panel { a, b, value, error }
        })
        .collect();
    let mut evaluations = 15 * panels.len();
    let mut total_err: f64 = heap.iter().map(|p| p.error).sum();
    while total_err > abs_tol && heap.len() < MAX_PANELS {
        let worst = heap.pop().expect("at least one panel");
        let m = 0.5 * (worst.a + worst.b);
        if !(m > worst.a && m < worst.b) {
            // Cannot split further in double precision.
            heap.push(worst);
            break;
        }
        let (v1, e1) = gk15(f, worst.a, m);
        let (v2, e2) = gk15(f, m, worst.b);
        evaluations += 30;
        total_err += e1 + e2 - worst.error;
        heap.push(Panel {
            a: worst.a,
            b: m,
            value: v1,
            error: e1,
        });
        heap.push(Panel {
            a: m,
            b: worst.b,
            value: v2,
            error: e2,
        });
    }
    let mut done = heap.into_vec();
    done.sort_by(|p, q| p.a.total_cmp(&q.a));
    let value = neumaier_sum(done.iter().map(|p| p.value));
    let error: f64 = done.iter().map(|p| p.error).sum();
    Estimate {
        value,
        error,
        evaluations,
        converged: error <= abs_tol,
    }
}

/// Compensated (Neumaier) summation.
pub fn neumaier_sum<I: IntoIterator<Item = f64>>(values: I) -> f64 {
    let mut sum = 0.0f64;
    let mut comp = 0.0f64;
    for v in values {
        let t = sum + v;
        if sum.abs() >= v.abs() {
            comp += (sum - t) + v;
        } else {
            comp += (v - t) + sum;
        }
        sum = t;
    }
    sum + comp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronrod_and_gauss_degrees_are_exact() {
        // K15 integrates x^k exactly for k <= 22, G7 for k <= 13: the
        // tabulated constants are checked against int_{-1}^{1} x^k dx.
        for k in 0..=22 {
            let f = |x: f64| x.powi(k);
            let (kv, err) = gk15(&f, -1.0, 1.0);
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            assert!((kv - exact).abs() < 1e-15, "k={k}: {kv} vs {exact}");
            if k <= 13 {
                // |K - G| is then rounding only.
                assert!(err < 1e-15, "k={k}: {err}");
            }
        }
        // Degree 14 is the first the Gauss rule misses.
        let (_, err) = gk15(&|x: f64| x.powi(14), -1.0, 1.0);
        assert!(err > 1e-6);
    }

    #[test]
    fn lorentzian_resolved_by_pole_mesh() {
        // int_{0}^{2} g / ((x-1)^2 + g^2) dx = 2 atan(1/g); g = 1e-3.
        let g = 1e-3;
        let f = |x: f64| g / ((x - 1.0) * (x - 1.0) + g * g);
        let hints = MeshHints {
            breakpoints: vec![],
            singularities: vec![Complex64::new(1.0, g)],
            max_panel: f64::INFINITY,
        };
        let mesh = initial_mesh(0.0, 2.0, &hints);
        // Geometric grading: a few dozen panels, not thousands.
        assert!(mesh.len() < 40, "{}", mesh.len());
        let est = integrate(&f, &mesh, 1e-12);
        let exact = 2.0 * (1.0 / g).atan();
        assert!(est.converged);
        assert!((est.value - exact).abs() < 1e-12, "{} {}", est.value, exact);
        // The stated bound holds.
        assert!((est.value - exact).abs() <= est.error.max(1e-14));
        // With no refinement allowed beyond the initial mesh, the mesh alone
        // already meets 1e-10 (the clearance argument of the module docs).
        let raw = integrate(&f, &mesh, f64::INFINITY);
        assert!((raw.value - exact).abs() < 1e-10 * exact);
    }

    #[test]
    fn mesh_respects_breakpoints_and_max_panel() {
        let hints = MeshHints {
            breakpoints: vec![0.3, 0.7, 5.0],
            singularities: vec![],
            max_panel: 0.15,
        };
        let mesh = initial_mesh(0.0, 1.0, &hints);
        assert_eq!(mesh.first().unwrap().0, 0.0);
        assert_eq!(mesh.last().unwrap().1, 1.0);
        for w in mesh.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }
        assert!(mesh.iter().all(|&(a, b)| b - a <= 0.15 + 1e-15));
        assert!(mesh.iter().any(|&(_, b)| b == 0.3));
        assert!(mesh.iter().any(|&(_, b)| b == 0.7));
    }

    #[test]
    fn gauss7_equals_the_embedded_gauss_rule() {
        let f = |x: f64| (3.0 * x).sin() + x * x;
        let panels = [(0.0, 0.5), (0.5, 1.25)];
        let g: f64 = panels
            .iter()
            .map(|&(a, b)| {
                let (k, e) = gk15(&f, a, b);
                let _ = e;
                k
            })
            .sum();
        // Both are accurate to ~1e-12 here; they must agree to that.
        assert!((gauss7(&f, &panels) - g).abs() < 1e-10);
    }

    #[test]
    fn neumaier_recovers_cancellation() {
        let s = neumaier_sum([1.0, 1e100, 1.0, -1e100]);
        assert_eq!(s, 2.0);
    }
}
