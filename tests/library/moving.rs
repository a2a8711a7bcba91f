//! The moving wheel (issue 23, docs/model.md "The moving wheel"): the
//! ring's track model against the infinite track's receptance (check 1),
//! the moving pass against the stationary one on a continuous support
//! (check 2) and over the sleepers (check 3), two wheels (check 4), the
//! bay map against the fixed-position model (check 3's setup) and the
//! energy of a pass (check 5).

use corrugation::pass::moving::{MovingPass, MovingWheel};
use corrugation::track::moving::{Ring, RingOptions};
use corrugation::track::{SupportKind, Track};
use num_complex::Complex64;

pub(super) const WHEEL: MovingWheel = MovingWheel {
    contact_stiffness: 1.25e9,
    mass: 350.0,
    load: 6.5e4,
    wear_gain: 1e-7,
};

/// The band of these checks and the ring that resolves it.
const BAND: [f64; 2] = [100.0, 1500.0];

fn ring_of(kind: SupportKind) -> (Track, Ring) {
    let track = Track {
        kind,
        ..Track::example()
    };
    let ring = Ring::new(&track, RingOptions::for_band(&track, BAND).unwrap()).unwrap();
    (track, ring)
}

pub(super) fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Check 1: the ring's finite elements with the hysteretic stiffness
/// against the infinite track's exact receptance (the periodic Floquet
/// solution, the continuous closed form), at a sleeper, at midspan and
/// between, over 50 Hz to 2.5 kHz (the band and beyond it): within 7 %
/// relative everywhere (measured: 6.5 % at the worst, at the anti-resonance
/// above a sleeper near the pinned-pinned frequency, 1.1 kHz, where |G| is
/// a tenth of its neighbours' and the finite elements' slightly shifted
/// pinned-pinned frequency shows) and within 2.5 % of the larger of |G|
/// and a tenth of the static flexibility; the static stiffness (the modes,
/// the residual and the elements' own flexibility) against the separate
/// static route to 1e-4.
#[test]
fn ring_matches_the_infinite_track() {
    for kind in [SupportKind::Discrete, SupportKind::Continuous] {
        let (track, ring) = ring_of(kind);
        for x in [0.0, 0.3, 0.15] {
            let k = 1.0 / ring.receptance(x, 0.0).re;
            let want = track.static_stiffness(x);
            assert!((k / want - 1.0).abs() < 1e-4, "{kind:?} x {x}: {k} {want}");
            let floor = 0.1 / want;
            let (mut worst, mut at, mut scaled) = (0.0f64, 0.0, 0.0f64);
            for f in log_grid(50.0, 2500.0, 25) {
                let g = track.receptance(x, 0.0, f);
                let h = ring.element_receptance(x, f);
                let e = (h - g).norm() / g.norm();
                if e > worst {
                    (worst, at) = (e, f);
                }
                scaled = scaled.max((h - g).norm() / g.norm().max(floor));
            }
            println!(
                "{kind:?} x {x}: finite elements against the track, worst {worst:.4} at {at:.0} Hz, \
                 scaled {scaled:.4}"
            );
            assert!(worst < 0.07, "{kind:?} x {x}: {worst}");
            assert!(scaled < 0.025, "{kind:?} x {x}: {scaled}");
        }
    }
}

/// Check 1, the modes: the kept modes (to twice the band's top) with the
/// residual and the same hysteretic loss coupled within each Bloch wave
/// against the finite elements solved directly, over the band: within 6 %
/// (the truncation's error, with the loss coupling between kept and
/// dropped modes that the residual does not carry; measured 5.3 % at the
/// worst, above a sleeper near 300 Hz where the ballast's loss factor of
/// 1 couples them, below 2.5 % above 400 Hz). The causal damping (each
/// mode viscous at its own frequency) against the hysteretic receptance is
/// printed: it is the time-domain model's stated departure from the
/// hysteretic track, not a discretisation error (docs/model.md).
///
/// Where that departure comes from: the same kept modes with the
/// hysteretic loss of each mode's own strain energy, uncoupled
/// ([`Ring::uncoupled_hysteretic_receptance`]), are still 16-30 % from the
/// hysteretic receptance (measured 0.295 above a sleeper, 0.156 at
/// midspan, 0.202 on the continuous support), against at most 5.3 % with
/// the loss coupled: the coupling of the modes by the non-proportional
/// loss, not the viscous law's frequency dependence, carries it. Asserted:
/// the uncoupled loss departs by more than 10 % and by over 2.5 times the
/// coupled one.
#[test]
fn kept_modes_carry_the_band() {
    for kind in [SupportKind::Discrete, SupportKind::Continuous] {
        let (_, ring) = ring_of(kind);
        for x in [0.0, 0.3] {
            let (mut truncation, mut causal, mut uncoupled) = (0.0f64, 0.0f64, 0.0f64);
            for f in log_grid(BAND[0], BAND[1], 15) {
                let h = ring.element_receptance(x, f);
                let off = |g: Complex64| (g - h).norm() / h.norm();
                truncation = truncation.max(off(ring.coupled_receptance(x, f, true)));
                causal = causal.max(off(ring.receptance(x, f)));
                uncoupled = uncoupled.max(off(ring.uncoupled_hysteretic_receptance(x, f)));
            }
            println!(
                "{kind:?} x {x}: truncation {truncation:.4}, causal damping {causal:.4}, \
                 uncoupled hysteretic {uncoupled:.4}"
            );
            assert!(truncation < 0.06, "{kind:?} x {x}: {truncation}");
            assert!(
                uncoupled > 0.1 && uncoupled > 2.5 * truncation,
                "{kind:?} x {x}: uncoupled {uncoupled}, coupled {truncation}"
            );
        }
    }
}

/// The complex compression per unit profile, (F - P0) / k_c over z, of a
/// sine profile of frequency f at speed v, projected on e^{ikx} over
/// [start, start + whole wavelengths] within `length` m, the smooth-rail
/// pass subtracted (the model is linear in z).
fn moving_compression(pass: &MovingPass, f: f64, v: f64, length: f64, start: f64) -> Complex64 {
    let k = std::f64::consts::TAU * f / v;
    let dx = pass.dx();
    let n = (length / dx).round() as usize;
    let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * j as f64 * dx).sin()).collect();
    let with = pass.run(v, &z).unwrap();
    let without = pass.run(v, &vec![0.0; n]).unwrap();
    let periods = ((length - start) * f / v).floor();
    let a = (start / dx).round() as usize;
    let b = ((start + periods * v / f) / dx).round() as usize;
    project(&with.force, &without.force, &z, k, dx, a, b)
}

pub(super) fn project(
    with: &[f64],
    without: &[f64],
    z: &[f64],
    k: f64,
    dx: f64,
    a: usize,
    b: usize,
) -> Complex64 {
    let mut num = Complex64::new(0.0, 0.0);
    let mut den = Complex64::new(0.0, 0.0);
    for j in a..b {
        let e = Complex64::from_polar(1.0, -k * j as f64 * dx);
        num += e * (with[j] - without[j]) / WHEEL.contact_stiffness;
        den += e * z[j];
    }
    num / den
}

/// 1 / (1 + k_c (G_w + G_r)), G_w = -1 / (m_w w^2): the stationary pass's
/// compression (A - 1 = K_b times it).
pub(super) fn stationary_compression(g: Complex64, f: f64) -> Complex64 {
    let w = std::f64::consts::TAU * f;
    let gw = -1.0 / (WHEEL.mass * w * w);
    1.0 / (1.0 + WHEEL.contact_stiffness * (g + gw))
}

/// The stationary compression of the ring's own modal receptance averaged
/// over an element (the moving wheel crosses every point of it; 16-point
/// midpoint rule), continuous support.
fn element_average(ring: &Ring, f: f64) -> Complex64 {
    let h = ring.track().sleeper_spacing / ring.options().elements_per_bay as f64;
    (0..16)
        .map(|i| stationary_compression(ring.receptance((i as f64 + 0.5) * h / 16.0, f), f))
        .sum::<Complex64>()
        / 16.0
}

/// Check 2: continuous support, one wheel, slow (2 m/s): the compression
/// of a sine per pass, so the growth ln|A| = ln|1 + K_b c|, equals the
/// stationary one of the same track model (its modal receptance) to 0.5 %
/// (the grid of lambda / 32; measured 0.2 %), at 300 Hz and 800 Hz; and
/// the growth rates themselves agree to the same relative error.
#[test]
fn slow_pass_on_a_continuous_support_is_the_stationary_one() {
    let (track, ring) = ring_of(SupportKind::Continuous);
    let v = 2.0;
    for f in [300.0, 800.0] {
        let lambda = v / f;
        let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
        let c = moving_compression(&pass, f, v, 0.3 + 60.0 * lambda, 0.3);
        let own = element_average(&ring, f);
        let rel = (c - own).norm() / own.norm();
        let growth = |c: Complex64| (Complex64::new(1.0, 0.0) + WHEEL.wear_gain * c).norm().ln();
        let infinite = stationary_compression(track.receptance(0.0, 0.0, f), f);
        println!(
            "f {f}: moving {c:.5} stationary {own:.5} (rel {rel:.2e}); hysteretic track {infinite:.5}"
        );
        assert!(rel < 5e-3, "f {f}: {rel}");
        // ln|A| ~ K_b Re c: its error against K_b |c|.
        let scale = WHEEL.wear_gain * own.norm();
        assert!((growth(c) - growth(own)).abs() < 5e-3 * scale);
    }
}

/// Check 2 at speed: the moving-load effect, |c(V) - c_stationary| at
/// 300 Hz, grows with the speed and vanishes as V -> 0 (below the grid's
/// 0.5 % at 2 m/s); the values against V are printed for the report.
#[test]
fn moving_load_effect_vanishes_as_the_speed_falls() {
    let (_, ring) = ring_of(SupportKind::Continuous);
    let f = 300.0;
    let own = element_average(&ring, f);
    let mut effect = Vec::new();
    for v in [2.0, 20.0, 80.0] {
        let lambda = v / f;
        let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
        let start = (0.3f64).max(10.0 * lambda);
        let c = moving_compression(&pass, f, v, start + 40.0 * lambda, start);
        let d = (c - own).norm() / own.norm();
        println!("V {v} m/s: compression {c:.5}, stationary {own:.5}, moving-load effect {d:.3e}");
        effect.push(d);
    }
    assert!(effect[0] < 5e-3, "{effect:?}");
    assert!(effect[0] < effect[1] && effect[1] < effect[2], "{effect:?}");
}

/// Check 3: discrete supports, one wheel, slow (2 m/s, 800 Hz, lambda
/// 2.5 mm): the local compression (demodulated over 4 wavelengths) at
/// nine places in a bay against the stationary one of the same model at
/// that place, within 1.5 % (measured below 0.9 %; the window's own
/// averaging of a receptance that varies along the bay); over a whole bay
/// the projection against the bay mean of the stationary compressions
/// (64 points) to 1 %, and the difference from "average" (the compression
/// of the bay-averaged receptance) printed.
#[test]
fn slow_pass_over_sleepers_follows_the_fixed_position_model() {
    let (track, ring) = ring_of(SupportKind::Discrete);
    let (f, v) = (800.0, 2.0);
    let lambda = v / f;
    let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
    let dx = pass.dx();
    let k = std::f64::consts::TAU * f / v;
    let n = (1.25 / dx).round() as usize;
    let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * j as f64 * dx).sin()).collect();
    let with = pass.run(v, &z).unwrap();
    let without = pass.run(v, &vec![0.0; n]).unwrap();
    let half = (2.0 * lambda / dx).round() as usize;
    for i in 0..=8 {
        let offset = 0.075 * i as f64;
        let c = ((0.6 + offset) / dx).round() as usize;
        let local = project(&with.force, &without.force, &z, k, dx, c - half, c + half);
        let own = stationary_compression(ring.receptance(offset, f), f);
        let rel = (local - own).norm() / own.norm();
        let infinite = stationary_compression(track.receptance(offset, 0.0, f), f);
        println!(
            "x {offset:.3}: moving {local:.4} stationary {own:.4} (rel {rel:.2e}) hysteretic {infinite:.4}"
        );
        assert!(rel < 0.015, "x {offset}: {rel}");
    }
    let (a, b) = ((0.6 / dx).round() as usize, (1.2 / dx).round() as usize);
    let bay = project(&with.force, &without.force, &z, k, dx, a, b);
    let mean = (0..64)
        .map(|i| stationary_compression(ring.receptance((i as f64 + 0.5) * 0.6 / 64.0, f), f))
        .sum::<Complex64>()
        / 64.0;
    let g_avg = (0..64)
        .map(|i| ring.receptance((i as f64 + 0.5) * 0.6 / 64.0, f))
        .sum::<Complex64>()
        / 64.0;
    let average = stationary_compression(g_avg, f);
    println!(
        "bay: moving {bay:.4}, mean of the stationary {mean:.4}, of the averaged receptance {average:.4}"
    );
    assert!((bay - mean).norm() / mean.norm() < 0.01);
}

/// The bay map (docs/model.md, "The bay map", eq (BM1)-(BM2)) against
/// check 3's fixed-position model: discrete supports, one wheel, slow (2
/// m/s, 800 Hz, lambda 2.5 mm, the grid lambda / 32), 8 bins of 75 mm
/// over 3 bays (the first left out): each bin's wear per unit profile c
/// against K_b times the mean of the stationary compressions over the bin
/// (16 points of `Ring::receptance`, the same track model), within 1.5 %
/// as check 3; its growth ln|1 + c| to the same share of |c|; each bin
/// holding whole wavelengths, so the leakage is that of a grid point at
/// its edges (below 2e-3).
#[test]
fn bay_map_follows_the_fixed_position_growth() {
    use corrugation::multipass::MovingModel;
    let (_, ring) = ring_of(SupportKind::Discrete);
    let (f, v) = (800.0, 2.0);
    let lambda = v / f;
    let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
    let model = MovingModel::of_pass(pass.clone(), v, BAND).unwrap();
    let dx = pass.dx();
    let n = (1.8 / dx).round() as usize;
    let k = std::f64::consts::TAU / lambda;
    let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * (j as f64 * dx)).sin()).collect();
    let after = pass.run(v, &z).unwrap().profile;
    let bins = 8;
    let cells = model.bay_map(&z, &after, 1.0, &[lambda], bins).unwrap();
    assert_eq!(cells.len(), bins);
    let width = 0.6 / bins as f64;
    let mut worst = 0.0f64;
    for c in &cells {
        let lo = c.bay_position_m - 0.5 * width;
        let mean = (0..16)
            .map(|i| {
                let x = lo + (i as f64 + 0.5) * width / 16.0;
                stationary_compression(ring.receptance(x, f), f)
            })
            .sum::<Complex64>()
            / 16.0;
        let expected = WHEEL.wear_gain * mean;
        let rel = (c.wear_per_profile - expected).norm() / expected.norm();
        let growth = 0.5 * (2.0 * expected.re + expected.norm_sqr()).ln_1p();
        println!(
            "x {:.4}: bay map {:.5e} fixed position {expected:.5e} (rel {rel:.2e}); growth {:.4e} \
             against {growth:.4e} Np/pass",
            c.bay_position_m, c.wear_per_profile, c.growth_per_pass
        );
        assert!(rel < 0.015, "x {}: {rel}", c.bay_position_m);
        assert!((c.growth_per_pass - growth).abs() < 0.015 * expected.norm());
        // Whole wavelengths in each bin but for its edge points.
        assert!(c.leakage < 2e-3, "{}", c.leakage);
        worst = worst.max(rel);
    }
    println!("worst {worst:.2e}");
    // Too short a profile is refused with the reason.
    let err = model.bay_map(&z[..1000], &after[..1000], 1.0, &[lambda], bins);
    assert!(err.unwrap_err().to_string().contains("second bay"));
}

/// Check 5, energy: over a pass of one wheel over the sleepers (20 m/s, a
/// sine of 800 Hz on grids of lambda / 32 and lambda / 64, discrete
/// supports), the work of the
/// contact forces on the ring's modes equals their energy change plus what
/// their damping dissipates, and the work on the wheel its kinetic energy,
/// to the trapezoid rule's error of the integrals (the steps themselves
/// are exact for the linear force of each step): the mismatch falls as
/// h^2 (to about a quarter, within 0.1-0.45, when dx halves) and is below
/// 5e-3 of the work on the finer grid.
#[test]
fn contact_work_is_the_energy_stored_and_dissipated() {
    let (_, ring) = ring_of(SupportKind::Discrete);
    check_energy_balance(&ring);
}

/// Check 5 on `ring` (discrete supports): one wheel at 20 m/s over a sine
/// of 800 Hz on grids of lambda / 32 and lambda / 64, 1.5 m; the work of
/// the contact forces on the ring against its energy change and its
/// dissipation, on the wheel against its kinetic energy: below 5e-3 of
/// the work on the finer grid, falling as h^2 (0.1-0.45 when dx halves).
pub(super) fn check_energy_balance(ring: &Ring) {
    let (f, v) = (800.0, 20.0);
    let lambda = v / f;
    let mut mismatch = Vec::new();
    for cells in [32.0, 64.0] {
        let dx = lambda / cells;
        let pass = MovingPass::new(ring.clone(), WHEEL, dx).unwrap();
        let n = (1.5 / dx).round() as usize;
        let k = std::f64::consts::TAU / lambda;
        let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * (j as f64 * dx)).sin()).collect();
        let e = pass.run_energy(v, &z).unwrap();
        let track = e.work_on_track - e.track_energy_change - e.track_dissipated;
        let wheel = e.work_on_wheels - e.wheel_energy_change;
        println!(
            "dx {dx:.3e}: work on track {:.6e} J = change {:.6e} + dissipated {:.6e} (mismatch \
             {track:.3e}); on the wheel {:.6e} J = {:.6e} (mismatch {wheel:.3e})",
            e.work_on_track,
            e.track_energy_change,
            e.track_dissipated,
            e.work_on_wheels,
            e.wheel_energy_change
        );
        assert!(e.track_dissipated > 0.0 && e.work_on_track > 0.0);
        mismatch.push((
            track / e.work_on_track,
            wheel / e.wheel_energy_change.abs().max(1e-300),
        ));
    }
    let (coarse, fine) = (mismatch[0], mismatch[1]);
    println!("relative mismatch {coarse:?} -> {fine:?}");
    assert!(fine.0.abs() < 5e-3 && fine.1.abs() < 5e-3, "{fine:?}");
    for (c, f) in [(coarse.0, fine.0), (coarse.1, fine.1)] {
        let ratio = f / c;
        assert!(
            (0.1..0.45).contains(&ratio),
            "{c:e} -> {f:e}: ratio {ratio}"
        );
    }
}

/// The size: one wheel over 30 m of discrete track on a 0.2 mm
/// grid at 22 m/s (150,000 steps), the ring for 100 Hz to 1.5 kHz; prints
/// the time of building the ring and of one pass (no timing asserted; run
/// with `--ignored --nocapture`, the bench is `cargo bench --bench moving`).
#[test]
#[ignore = "timing, not a check: prints the cost of the issue's case"]
fn thirty_metres_on_a_fine_grid() {
    let t0 = std::time::Instant::now();
    let (_, ring) = ring_of(SupportKind::Discrete);
    let built = t0.elapsed();
    let modes = ring.real_mode_count();
    let pass = MovingPass::new(ring, WHEEL, 2e-4).unwrap();
    let z: Vec<f64> = (0..150_000)
        .map(|j| 1e-6 * (0.01 * j as f64).sin())
        .collect();
    let t1 = std::time::Instant::now();
    let r = pass.run(22.0, &z).unwrap();
    let one = t1.elapsed();
    let (_, ring) = ring_of(SupportKind::Discrete);
    let wheels = [(0.0, WHEEL), (2.5, WHEEL), (15.7, WHEEL), (18.2, WHEEL)];
    let train = MovingPass::with_wheels(ring, &wheels, 2e-4).unwrap();
    let t2 = std::time::Instant::now();
    let four = train.run_train(22.0, &z).unwrap();
    println!(
        "ring {built:?} ({modes} real modes), one wheel {one:?}, four wheels {:?}",
        t2.elapsed()
    );
    assert_eq!(r.force.len(), z.len());
    assert_eq!(four.forces.len(), 4);
}

/// Check 4: two wheels 2.5 m apart on a continuous support at 10 m/s
/// (slow against the rail's waves: the moving-load effect there is 0.3 %):
/// the growth of a sine per train pass against the frequency-domain train
/// pass (docs/model.md "The pass of a train": [diag(1 / k_c + G_w) + G_r]
/// p = (e^{-i k s_j}), A - 1 = K_b / k_c sum_j p_j e^{i k s_j}) on the same
/// track model (the ring's transfer receptances, averaged over the front
/// wheel's place in an element), at 300 Hz (the wheels nearly independent:
/// twice the one wheel's) and 800 Hz (coupled through the rail: 3.7 times
/// it): within 2.5 % of |c| (measured 0.5 % and 1.95 %: the grid and,
/// at 800 Hz, the moving-load effect on the wave that runs between the
/// wheels, its phase over s shifted by the speed; not separated here). The
/// profile is long enough that both wheels
/// stand on it while the window's points are worn (2 s + 0.3 m + the
/// window), on a grid of lambda / 16.
#[test]
fn slow_pair_of_wheels_is_the_frequency_domain_train() {
    let (_, ring) = ring_of(SupportKind::Continuous);
    for f in [300.0, 800.0] {
        let (moving, train) = pair_against_train(&ring, f, None);
        let single = element_average(&ring, f);
        let rel = (moving - train).norm() / train.norm();
        println!(
            "f {f}: two wheels moving {moving:.5}, frequency-domain train {train:.5} (rel {rel:.2e}); one wheel {single:.5}"
        );
        assert!(rel < 0.025, "f {f}: {rel}");
        assert!((train - single).norm() > 5.0 * (moving - train).norm());
    }
}

/// Each wheel with its own contact filter (`with_wheel_filters`: the
/// front wheel's Hertz ellipse of semi-axis 5 mm, the rear's 7 mm, as for
/// two loads about 2.7 times apart): check 4's pair against the
/// frequency-domain train with wheel b seeing H_b z and wheel a laying its
/// wear through H_a (the right side H_b e^{-i k s_b}, A - 1 = K_b / k_c
/// sum_a H_a p_a e^{i k s_a}, H the closed form of the Hertz line filter),
/// within check 4's 2.5 % of |c|; and apart from both wheels with the
/// front wheel's filter by more than ten times that difference.
#[test]
fn slow_pair_with_their_own_filters_is_the_frequency_domain_train() {
    let (_, ring) = ring_of(SupportKind::Continuous);
    for f in [300.0, 800.0] {
        let (moving, train) = pair_against_train(&ring, f, Some([5e-3, 7e-3]));
        let (_, same) = pair_against_train(&ring, f, Some([5e-3, 5e-3]));
        let rel = (moving - train).norm() / train.norm();
        println!(
            "f {f}: own filters moving {moving:.5}, frequency-domain train {train:.5} (rel {rel:.2e}); both with the front's {same:.5}"
        );
        assert!(rel < 0.025, "f {f}: {rel}");
        assert!((same - train).norm() > 10.0 * (moving - train).norm());
    }
}

/// Check 4's setup: two wheels 2.5 m apart at 10 m/s on `ring`, a sine at
/// `f` Hz; with `semi_axes` each wheel's Hertz filter. The growth per
/// train pass of the moving pass and of the frequency-domain train on the
/// ring's transfer receptances (averaged over the front wheel's place in
/// an element), both per unit K_b / k_c.
fn pair_against_train(ring: &Ring, f: f64, semi_axes: Option<[f64; 2]>) -> (Complex64, Complex64) {
    use corrugation::pass::ContactFilter;
    let (v, s) = (10.0, 2.5);
    let h = ring.track().sleeper_spacing / ring.options().elements_per_bay as f64;
    let lambda = v / f;
    let k = std::f64::consts::TAU * f / v;
    let dx = lambda / 16.0;
    let mut pass = MovingPass::with_wheels(ring.clone(), &[(0.0, WHEEL), (s, WHEEL)], dx).unwrap();
    let gains = match semi_axes {
        None => [1.0; 2],
        Some(a) => {
            let filters = a.map(|semi_axis| ContactFilter::Hertz { semi_axis });
            pass = pass.with_wheel_filters(&filters).unwrap();
            assert_eq!(pass.wheel_filters(), filters);
            a.map(|a| corrugation::pass::filter::hertz_line_filter(k * a))
        }
    };
    let window = 20.0 * lambda;
    let n = ((2.0 * s + 0.3 + window + lambda) / dx).round() as usize;
    let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * j as f64 * dx).sin()).collect();
    let with = pass.run_train(v, &z).unwrap();
    let without = pass.run_train(v, &vec![0.0; n]).unwrap();
    let wear: Vec<f64> = (0..n)
        .map(|j| {
            (with.profile[j] - z[j] - without.profile[j]) * WHEEL.contact_stiffness
                / WHEEL.wear_gain
        })
        .collect();
    let a = ((s + 0.3) / dx).round() as usize;
    let b = a + 20 * 16;
    let zero = vec![0.0; n];
    let moving = project(&wear, &zero, &z, k, dx, a, b);
    let w = std::f64::consts::TAU * f;
    let gw = Complex64::new(-1.0 / (WHEEL.mass * w * w), 0.0);
    let train = (0..8)
        .map(|i| {
            let x1 = (i as f64 + 0.5) * h / 8.0;
            let x = [x1, x1 - s];
            let g = |r: usize, l: usize| ring.transfer_receptance(x[r], x[l], f);
            let d = 1.0 / WHEEL.contact_stiffness + gw;
            let m = [[d + g(0, 0), g(0, 1)], [g(1, 0), d + g(1, 1)]];
            let rhs = [
                Complex64::new(gains[0], 0.0),
                Complex64::from_polar(gains[1], -k * s),
            ];
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            let p0 = (rhs[0] * m[1][1] - m[0][1] * rhs[1]) / det;
            let p1 = (m[0][0] * rhs[1] - m[1][0] * rhs[0]) / det;
            (gains[0] * p0 + gains[1] * p1 * Complex64::from_polar(1.0, k * s))
                / WHEEL.contact_stiffness
        })
        .sum::<Complex64>()
        / 8.0;
    (moving, train)
}

/// Refusals, each naming the field and the reason: a causal track's ring
/// by `Ring::new` (it is `Ring::causal`'s, with the band its law is
/// fitted over), a ring of one bay, no elements, a train
/// whose offsets do not increase by a grid step, an empty train, a wheel
/// without mass, a band upside down.
#[test]
fn bad_inputs_are_refused_with_the_reason() {
    use corrugation::track::DampingLaw;
    let options = RingOptions {
        bays: 8,
        elements_per_bay: 4,
        cutoff_hz: 3000.0,
    };
    let causal = Track {
        damping: DampingLaw::Causal {
            reference_hz: 100.0,
        },
        ..Track::example()
    };
    let e = Ring::new(&causal, options).unwrap_err().to_string();
    assert!(
        e.contains("track.damping") && e.contains("Ring::causal"),
        "{e}"
    );
    let e = Ring::new(&Track::example(), RingOptions { bays: 1, ..options })
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("bays = 1"), "{e}");
    let e = Ring::new(
        &Track::example(),
        RingOptions {
            elements_per_bay: 0,
            ..options
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("elements_per_bay = 0"), "{e}");
    let e = RingOptions::for_band(&Track::example(), [1500.0, 100.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("band high") && e.contains("exceed"), "{e}");
    let ring = Ring::new(&Track::example(), options).unwrap();
    let e = MovingPass::with_wheels(ring.clone(), &[(0.0, WHEEL), (0.0, WHEEL)], 1e-3)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("wheel[1].offset = 0") && e.contains("increase"),
        "{e}"
    );
    let e = MovingPass::with_wheels(ring.clone(), &[], 1e-3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("at least one wheel"), "{e}");
    let massless = MovingWheel { mass: 0.0, ..WHEEL };
    let e = MovingPass::new(ring.clone(), massless, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("wheel_mass = 0"), "{e}");
    let pass = MovingPass::new(ring, WHEEL, 1e-3).unwrap();
    let e = pass.run(-1.0, &[0.0; 4]).unwrap_err().to_string();
    assert!(e.starts_with("speed = -1"), "{e}");
}
