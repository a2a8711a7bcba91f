//! Prints the cost of issue 23's case (no assertion: a measurement):
//! one wheel over 30 m of the example discrete track on a 0.2 mm grid at
//! 22 m/s (150,000 steps; the ring for 100 Hz - 1.5 kHz), and a
//! four-wheel train (0, 2.5, 15.7, 18.2 m) over the same profile, best of
//! three runs each, in the same process. Run with
//! `cargo run --release --example moving_cost`.

use std::time::{Duration, Instant};

use corrugation::pass::moving::{MovingPass, MovingWheel};
use corrugation::track::Track;
use corrugation::track::moving::{Ring, RingOptions};

const WHEEL: MovingWheel = MovingWheel {
    contact_stiffness: 1.25e9,
    mass: 350.0,
    load: 6.5e4,
    wear_gain: 1e-7,
};

/// This process's CPU time (user + system) from /proc/self/stat, s
/// (Linux; NaN elsewhere): on a machine shared with other work the wall
/// time counts their share too.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // The fields after the command's closing parenthesis; utime and stime
    // are fields 14 and 15 (11 and 12 after it), in clock ticks of 1/100 s.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|v| v.parse().unwrap_or(f64::NAN))
        .collect();
    (f.get(11).copied().unwrap_or(f64::NAN) + f.get(12).copied().unwrap_or(f64::NAN)) / 100.0
}

/// The best of three runs: (wall, CPU seconds, the run's value).
fn best(mut f: impl FnMut() -> f64) -> (Duration, f64, f64) {
    let mut out = (Duration::MAX, f64::INFINITY, 0.0);
    for _ in 0..3 {
        let (t, c) = (Instant::now(), cpu_seconds());
        let v = f();
        out = (out.0.min(t.elapsed()), out.1.min(cpu_seconds() - c), v);
    }
    out
}

fn main() -> corrugation::Result<()> {
    let track = Track::example();
    let t = Instant::now();
    let ring = Ring::new(&track, RingOptions::for_band(&track, [100.0, 1500.0])?)?;
    let built = t.elapsed();
    let modes = ring.real_mode_count();
    let z: Vec<f64> = (0..150_000)
        .map(|j| 1e-6 * (0.01 * j as f64).sin())
        .collect();
    let one = MovingPass::new(ring.clone(), WHEEL, 2e-4)?;
    let wheels = [(0.0, WHEEL), (2.5, WHEEL), (15.7, WHEEL), (18.2, WHEEL)];
    let four = MovingPass::with_wheels(ring, &wheels, 2e-4)?;
    let (t1, c1, s1) = best(|| one.run(22.0, &z).map_or(f64::NAN, |r| r.force.iter().sum()));
    let (t4, c4, s4) = best(|| {
        four.run_train(22.0, &z)
            .map_or(f64::NAN, |r| r.profile.iter().sum())
    });
    println!(
        "ring {built:.2?} ({modes} real modes); one wheel {t1:.3?} wall, {c1:.2} s CPU (sum of F \
         {s1:.6e}); four wheels {t4:.3?} wall, {c4:.2} s CPU (sum of z' {s4:.9e}); ratio {:.2} \
         wall, {:.2} CPU",
        t4.as_secs_f64() / t1.as_secs_f64(),
        c4 / c1
    );
    Ok(())
}
