//! The analytic residue solution (eq 14-29) against the time-domain
//! simulator (eq 1, 4 on a grid) under the paper's conditions: Table 1 model
//! with accelerated wear (F = 1000), 50 passes at normally distributed
//! speeds (std 5 %), sine, step and bump initial profiles.
//!
//! The two are independent: residues of W(s) Z_0(s) versus an exact
//! first-order-hold integration on a grid. Their difference is the grid's:
//! the smooth profiles converge as dx^2 (measured 3.9e-6 of max |z| for the
//! 25 mm sine at dx = 0.4 mm, 6.1e-8 at 0.05 mm), a bump as dx, because a
//! grid places its edges only to within dx.

use corrugation::analytic::{AnalyticSolution, InitialProfile};
use corrugation::multipass::{SimulationOptions, sequence_speeds, simulate};
use corrugation::profile::{self, Grid};
use corrugation::speed::{Family, SpeedDistribution, Spread};

fn compare(init: InitialProfile, sampled: &[f64], grid: Grid, dx: f64) -> f64 {
    let model = corrugation::physical::table1_model()
        .accelerated(1000.0)
        .unwrap();
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
    let speeds = sequence_speeds(&dist, 42, 0, 50);
    let sim = simulate(&model, dx, sampled, &speeds, &SimulationOptions::default()).unwrap();
    let scale = sim.log_scale.exp();
    let x: Vec<f64> = (0..grid.points).map(|j| grid.x(j)).collect();
    let an = AnalyticSolution::new(&model, &speeds, init)
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let zmax = an.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    // Skip x = 0 and the grid cells at a jump, where the grid's linear
    // interpolation and the exact jump differ by construction.
    let mut worst: f64 = 0.0;
    for (j, (&xj, &za)) in x.iter().zip(&an.z).enumerate().skip(1) {
        let near_jump = match init {
            InitialProfile::Bump {
                length, position, ..
            } => (xj - position).abs() < 1.5 * dx || (xj - position - length).abs() < 1.5 * dx,
            _ => j < 2,
        };
        if !near_jump {
            worst = worst.max((sim.profile[j] * scale - za).abs());
        }
    }
    worst / zmax
}

#[test]
fn analytic_equals_simulation_within_the_grid_error() {
    let dx = 2e-4;
    let grid = Grid::from_length(2.0, dx).unwrap();
    let sine = InitialProfile::Sine {
        amplitude: 1e-9,
        wavelength: 0.025,
    };
    let d = compare(sine, &profile::sine(grid, 1e-9, 0.025).unwrap(), grid, dx);
    // dx^2 scaling from 3.9e-6 at 0.4 mm: ~1e-6 here; allow 1e-5.
    assert!(d < 1e-5, "sine: {d:e}");
    let step = InitialProfile::Step { height: 1e-7 };
    let d = compare(step, &profile::step(grid, 1e-7, 0.0).unwrap(), grid, dx);
    assert!(d < 1e-6, "step: {d:e}");
    let bump = InitialProfile::Bump {
        length: 1e-3,
        height: 1e-6,
        position: 0.05,
    };
    let d = compare(
        bump,
        &profile::bump(grid, 1e-6, 1e-3, 0.05).unwrap(),
        grid,
        dx,
    );
    // First order in dx: 2e-4 of max |z| at 0.4 mm; allow 3e-4 here.
    assert!(d < 3e-4, "bump: {d:e}");
}
