//! The profile CSV of the paper's grid (6 m at 0.2 mm: 30,000 points,
//! heights of a few micrometres with every digit of a double) written and
//! read back. Beside the library's writer
//! (`formats::write_profile_csv`), the writer it replaced (`format!("{:?}")`
//! per number, the same bytes) as the baseline in the same run; items are
//! points.

use corrugation::formats::{parse_profile, write_profile_csv};
use divan::counter::ItemsCount;

const POINTS: usize = 30_000;
const DX: f64 = 2e-4;

/// Heights of a corrugated profile after many passes: a 74.5 mm line of
/// 1 um and a little of everything else, full doubles.
fn heights() -> Vec<f64> {
    (0..POINTS)
        .map(|j| {
            let x = j as f64 * DX;
            1e-6 * (std::f64::consts::TAU * x / 0.0745).sin() + 3e-8 * (17.3 * x).cos()
        })
        .collect()
}

/// The library's writer.
#[divan::bench(sample_count = 20)]
fn write_30000_points(bencher: divan::Bencher) {
    let z = heights();
    bencher
        .counter(ItemsCount::new(POINTS))
        .bench(|| write_profile_csv(DX, divan::black_box(&z), "z"));
}

/// The baseline: a `format!("{:?}")` per number, as the command line wrote
/// the profile before (the same bytes).
#[divan::bench(sample_count = 20)]
fn write_30000_points_baseline_format(bencher: divan::Bencher) {
    let z = heights();
    bencher.counter(ItemsCount::new(POINTS)).bench(|| {
        let mut s = String::with_capacity(z.len() * 48);
        s.push_str("x,z\n");
        for (j, v) in divan::black_box(&z).iter().enumerate() {
            s.push_str(&format!("{:?}", j as f64 * DX));
            s.push(',');
            s.push_str(&format!("{v:?}"));
            s.push('\n');
        }
        s
    });
}

/// The parser, on the writer's file.
#[divan::bench(sample_count = 20)]
fn read_30000_points(bencher: divan::Bencher) {
    let text = write_profile_csv(DX, &heights(), "z");
    bencher
        .counter(ItemsCount::new(POINTS))
        .bench(|| parse_profile(divan::black_box(&text)).unwrap());
}

fn main() {
    divan::main();
}
