//! The paper's case: 6 m at 0.2 mm (30,000 points), 2 modes, 50,000 passes
//! (3e9 mode-steps). Throughput is reported in mode-steps (items) per second;
//! the fast kernel and the one-pass reference (fewer passes, same per-step
//! work) run in the same process.

use corrugation::modal::{ModalModel, Mode};
use corrugation::multipass::{Kernel, SimulationOptions, sequence_speeds, simulate};
use corrugation::profile::{Grid, bump};
use corrugation::speed::{Family, SpeedDistribution, Spread};
use divan::counter::ItemsCount;

const LENGTH: f64 = 6.0;
const DX: f64 = 2e-4;

fn paper_model() -> ModalModel {
    ModalModel {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: 1.254e9,
        wheel_load: None,
        wear_gain: 1e-7,
        wear_acceleration: 1.0,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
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

fn inputs(passes: usize) -> (ModalModel, Vec<f64>, Vec<f64>) {
    let grid = Grid::from_length(LENGTH, DX).unwrap();
    let z = bump(grid, 1e-6, 1e-3, 0.1).unwrap();
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
    let speeds = sequence_speeds(&dist, 1, 0, passes);
    (paper_model(), z, speeds)
}

fn run(bencher: divan::Bencher, passes: usize, options: SimulationOptions) {
    let (m, z, speeds) = inputs(passes);
    let steps = (z.len() * passes * m.modes.len()) as u64;
    bencher
        .counter(ItemsCount::new(steps))
        .bench(|| simulate(&m, DX, divan::black_box(&z), &speeds, &options).unwrap());
}

/// The contract: 50,000 passes with the fast kernel (default options).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn fast_paper_case_50000_passes(bencher: divan::Bencher) {
    run(bencher, 50_000, SimulationOptions::default());
}

/// The fast kernel on 2,000 passes: (sub-block passes, skew, threads).
#[divan::bench(sample_count = 5, sample_size = 1, args = [(16, 3, 1), (24, 3, 1), (32, 2, 1), (32, 3, 1), (16, 3, 2), (32, 3, 2)])]
fn fast_2000_passes_block_skew_threads(
    bencher: divan::Bencher,
    (block, skew, threads): (usize, usize, usize),
) {
    run(
        bencher,
        2_000,
        SimulationOptions {
            block_passes: block,
            skew,
            threads: Some(threads),
            ..SimulationOptions::default()
        },
    );
}

/// The straightforward one-pass-at-a-time reference, 500 passes.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn reference_500_passes(bencher: divan::Bencher) {
    run(
        bencher,
        500,
        SimulationOptions {
            kernel: Kernel::Reference,
            ..SimulationOptions::default()
        },
    );
}

/// The command line end to end on the paper's case: reading a 30,000-point
/// profile CSV and a 50,000-line speed file, simulating, writing the CSV.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn cli_end_to_end_50000_passes(bencher: divan::Bencher) {
    let (m, z, speeds) = inputs(50_000);
    let dir = std::env::temp_dir().join(format!("corrugation-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("m.toml");
    std::fs::write(&model, m.to_toml_string()).unwrap();
    let mut p = String::from("x,z\n");
    for (j, v) in z.iter().enumerate() {
        p.push_str(&format!("{:?},{:?}\n", j as f64 * DX, v));
    }
    std::fs::write(dir.join("p.csv"), p).unwrap();
    let s: String = speeds.iter().map(|a| format!("{a:?}\n")).collect();
    std::fs::write(dir.join("s.txt"), s).unwrap();
    let steps = (z.len() * speeds.len() * m.modes.len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_corrugation"))
            .args(["simulate", "--model"])
            .arg(&model)
            .arg("--profile-csv")
            .arg(dir.join("p.csv"))
            .arg("--speeds-file")
            .arg(dir.join("s.txt"))
            .arg("--out")
            .arg(dir.join("out.csv"))
            .status()
            .unwrap();
        assert!(st.success());
    });
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    divan::main();
}
