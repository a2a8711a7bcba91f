//! Regression tests: the analytic solution (eq 14-29) on the pass sequences
//! of the paper's figs 2-6 (Table 1 model, wear accelerated 1000 times, so
//! K_b ~ 2e-4; normally distributed speeds; the 6 m track at dx = 0.2 mm).
//!
//! A pole grouping that joined every pass pole of the 298 Hz mode into one
//! wide confluent group (the "reach" rule of bd17047 followed by the growth
//! rule) made the expansion in powers of r t cancel by ~e^{r t} at
//! t = 6 m / V, and these cases were refused with `Error::Accuracy`. They
//! must be answered, and the answers must be right:
//!
//! * every case of the matrix below is answered within 1e-8 of max |z|;
//! * against the time-domain simulator (`multipass::simulate`, exact
//!   first-order-hold steps on the same grid: independent of the residues);
//! * against a contour integral of W(s) Z_0(s) e^{st} on a small circle
//!   around every pole, W formed straight from eq (8) in double-double (no
//!   residue formulas, no grouping): independent of the confluent algebra.
#![allow(clippy::needless_range_loop)]

use corrugation::ModalModel;
use corrugation::analytic::{AnalyticSolution, InitialProfile};
use corrugation::multipass::{SimulationOptions, sequence_speeds, simulate};
use corrugation::profile::{self, Grid};
use corrugation::speed::{Family, SpeedDistribution, Spread};

fn model() -> ModalModel {
    corrugation::physical::table1_model()
        .accelerated(1000.0)
        .unwrap()
}

/// The paper's sequence (seed 2007, sequence 0), first `n` passes.
fn speeds(std: f64, n: usize) -> Vec<f64> {
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(std)).unwrap();
    sequence_speeds(&dist, 2007, 0, 50)[..n].to_vec()
}

const SINE: InitialProfile = InitialProfile::Sine {
    amplitude: 1e-9,
    wavelength: 0.025,
};
const STEP: InitialProfile = InitialProfile::Step { height: 1e-7 };
const BUMP: InitialProfile = InitialProfile::Bump {
    length: 1e-3,
    height: 1e-6,
    position: 0.05,
};

fn grid() -> Grid {
    // 6 m at 0.2 mm: x_j = j 2e-4, j = 0..30,000.
    Grid::from_length(6.0, 2e-4).unwrap()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

#[test]
fn paper_sequences_are_answered_on_the_6_m_grid() {
    let m = model();
    let g = grid();
    assert_eq!(g.points, 30_000);
    let x: Vec<f64> = (0..g.points).map(|j| g.x(j)).collect();
    for std in [0.025, 0.05, 0.10] {
        for n in [5, 10, 30, 50] {
            let a = speeds(std, n);
            for prof in [SINE, STEP, BUMP] {
                let p = AnalyticSolution::new(&m, &a, prof)
                    .unwrap()
                    .profile_at(&x)
                    .unwrap_or_else(|e| panic!("std {std} n {n} {prof:?}: {e}"));
                let zmax = max_abs(&p.z);
                // The accuracy promised (relative_tolerance 1e-8); measured
                // 1e-14 to 1e-12, all in double.
                assert!(
                    p.error_estimate <= 1e-8 * zmax,
                    "std {std} n {n} {prof:?}: estimate {:e} of {zmax:e}",
                    p.error_estimate
                );
                // A sine of amplitude 1e-9 grows by at most a few percent in
                // 50 passes at K_b ~ 2e-4 (|A| - 1 ~ 1e-4): a garbage sum
                // with an honest but ignored estimate would fail this.
                if prof == SINE {
                    assert!(zmax > 0.9e-9 && zmax < 1.2e-9, "{zmax:e}");
                }
            }
        }
    }
}

/// max |z_sim - z_analytic| / max |z| on the 6 m grid, leaving out x = 0
/// and the cells at a jump (where the grid's linear interpolation and the
/// exact jump differ by construction), as in `analytic_vs_simulator.rs`.
fn against_simulator(prof: InitialProfile, std: f64, n: usize) -> f64 {
    let m = model();
    let g = grid();
    let dx = g.dx;
    let sampled = match prof {
        InitialProfile::Sine {
            amplitude,
            wavelength,
        } => profile::sine(g, amplitude, wavelength),
        InitialProfile::Step { height } => profile::step(g, height, 0.0),
        InitialProfile::Bump {
            length,
            height,
            position,
        } => profile::bump(g, height, length, position),
        InitialProfile::Impulse { .. } => unreachable!(),
    }
    .unwrap();
    let a = speeds(std, n);
    let sim = simulate(&m, dx, &sampled, &a, &SimulationOptions::default()).unwrap();
    let scale = sim.log_scale.exp();
    let x: Vec<f64> = (0..g.points).map(|j| g.x(j)).collect();
    let an = AnalyticSolution::new(&m, &a, prof)
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let zmax = max_abs(&an.z);
    let mut worst = 0.0f64;
    for (j, (&xj, &za)) in x.iter().zip(&an.z).enumerate().skip(1) {
        let near_jump = match prof {
            InitialProfile::Bump {
                length, position, ..
            } => (xj - position).abs() < 1.5 * dx || (xj - position - length).abs() < 1.5 * dx,
            _ => j < 2,
        };
        if !near_jump {
            worst = worst.max((sim.profile[j] * scale - za).abs());
        }
    }
    eprintln!(
        "{prof:?} std {std} n {n}: simulator - analytic {:.2e} of max |z|",
        worst / zmax
    );
    worst / zmax
}

#[test]
fn paper_sequences_agree_with_the_simulator() {
    // The differences are the simulator's grid error (dx^2 for smooth
    // profiles, dx for a bump's edges; see docs/model.md, "Analytic solutions" 4.1: 9.7e-7 for
    // this sine at 2 m, 1.2e-8 for the step, 5e-5 for the bump at dx 2e-4).
    // Measured here (6 m): sine 5.8e-7 and 9.8e-7, step 5.6e-9, bump
    // 1.0e-5; the bounds are 3 to 5 times those.
    let d = against_simulator(SINE, 0.025, 30);
    assert!(d < 3e-6, "sine: {d:e}");
    let d = against_simulator(SINE, 0.10, 50);
    assert!(d < 3e-6, "sine: {d:e}");
    let d = against_simulator(STEP, 0.025, 30);
    assert!(d < 3e-8, "step: {d:e}");
    let d = against_simulator(BUMP, 0.05, 10);
    assert!(d < 5e-5, "bump: {d:e}");
}

use crate::analytic_reference;
use analytic_reference::{C, D, d, transform};

/// z_n(x) as the sum over the poles in the closed upper half plane of
/// (1 / 2 pi i) times the integral of W Z_0 e^{st} around a circle about
/// the pole (twice the real part for a pole off the real axis, whose mirror
/// has the conjugate integral), trapezoid rule with `nodes` nodes. Each
/// circle's radius is a quarter of the distance to the nearest other pole
/// (the sequences here have no repeated speed: every pole is simple), so
/// the rule converges like 4^-nodes (1e-19 at 32), and at most 2 / t_max, so that e^{st}
/// varies by at most e^2 round it (no cancellation).
fn per_pole_reference(
    model: &ModalModel,
    speeds: &[f64],
    prof: &InitialProfile,
    x: &[f64],
    nodes: usize,
) -> Vec<f64> {
    let mut poles: Vec<num_complex::Complex64> = Vec::new();
    for &a in speeds {
        for m in model.modes() {
            let w = m.angular_frequency();
            let z = m.damping_ratio;
            let q = num_complex::Complex64::new(-z * w, w * (1.0 - z * z).sqrt());
            poles.push(q / a);
            poles.push(q.conj() / a);
        }
    }
    match *prof {
        InitialProfile::Step { .. } => poles.push(0.0.into()),
        InitialProfile::Sine { wavelength, .. } => {
            let b = std::f64::consts::TAU * model.mean_speed() / wavelength;
            poles.push(num_complex::Complex64::new(0.0, b));
            poles.push(num_complex::Complex64::new(0.0, -b));
        }
        _ => unreachable!(),
    }
    let t_max = x.iter().fold(0.0f64, |a, &b| a.max(b)) / model.mean_speed();
    let mut acc = vec![d(0.0); x.len()];
    for (i, &p) in poles.iter().enumerate() {
        if p.im < 0.0 {
            continue;
        }
        let weight = if p.im > 0.0 { 2.0 } else { 1.0 };
        let dist = poles
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, q)| (q - p).norm())
            .fold(f64::INFINITY, f64::min);
        let rho = d((0.25 * dist).min(2.0 / t_max));
        let c = C::new(d(p.re), d(p.im));
        // The same at every node: 1 / nodes (a division is a product with
        // the reciprocal), and t = x / V at every position.
        let (inv_n, per_node) = (d(nodes as f64).recip(), d(1.0) / d(nodes as f64));
        let ts: Vec<D> = x.iter().map(|&xv| d(xv) / d(model.mean_speed())).collect();
        for k in 0..nodes {
            let th = D::tau() * d(k as f64) * inv_n;
            let (sn, cs) = th.sin_cos();
            let dz = C::new(rho * cs, rho * sn);
            let s = c + dz;
            // (1 / 2 pi i) ds = dz dtheta / 2 pi -> dz / nodes per node.
            let f = transform(model, speeds, prof, s) * dz.scale(per_node);
            for (xi, &t) in ts.iter().enumerate() {
                let e = C::new(s.re * t, s.im * t).exp();
                acc[xi] = acc[xi] + (f * e).re * d(weight);
            }
        }
    }
    acc.into_iter().map(|v| v.to_f64()).collect()
}

#[test]
fn paper_sequences_agree_with_per_pole_contour_integrals() {
    let m = model();
    // 25 positions over the whole 6 m track (t up to 0.27 s, where the
    // wide grouping failed); x = 0 left out (the step's limit from x > 0).
    let x: Vec<f64> = (1..=25).map(|k| 0.24 * k as f64).collect();
    for (prof, std, n) in [
        (SINE, 0.025, 30),
        (SINE, 0.10, 50),
        (STEP, 0.025, 30),
        (STEP, 0.05, 10),
    ] {
        let a = speeds(std, n);
        let p = AnalyticSolution::new(&m, &a, prof)
            .unwrap()
            .profile_at(&x)
            .unwrap();
        let r1 = per_pole_reference(&m, &a, &prof, &x, 32);
        let r2 = per_pole_reference(&m, &a, &prof, &x, 64);
        let scale = max_abs(&r2);
        // The reference converged: doubling its nodes changes it by < 1e-14.
        let conv = r1
            .iter()
            .zip(&r2)
            .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
        assert!(conv <= 1e-14 * scale, "{prof:?}: not converged {conv:e}");
        let mut worst = 0.0f64;
        for i in 0..x.len() {
            let diff = (p.z[i] - r2[i]).abs();
            worst = worst.max(diff);
            // The estimate covers the actual error (plus the reference's
            // own, bounded by its convergence, and its final rounding).
            assert!(
                diff <= p.point_error[i] + 2.0 * conv + 1e-15 * scale,
                "{prof:?} x {}: diff {diff:e} > estimate {:e}",
                x[i],
                p.point_error[i]
            );
        }
        // The promised 1e-8 of max |z|.
        assert!(worst <= 1e-8 * scale, "{prof:?}: {worst:e} of {scale:e}");
        eprintln!(
            "{prof:?} std {std} n {n}: max diff {:.2e} of max|z| {scale:.2e} (estimate {:.2e}, {})",
            worst,
            p.error_estimate,
            p.precision_used.name()
        );
    }
}
