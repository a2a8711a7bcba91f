//! Checks of the optimal speed policy (issue 7) against independent
//! evaluations: brute-force fine grids, feasible candidates, constraints.

use corrugation::ModalModel;
use corrugation::optimize::*;
use corrugation::pass::PassTransfer;
use proptest::prelude::*;
use std::f64::consts::TAU;

fn model() -> ModalModel {
    ModalModel::from_toml_str(include_str!("../../examples/site/model.toml")).unwrap()
}

fn limits(lo: f64, hi: f64) -> PolicyLimits {
    PolicyLimits {
        min_ratio: lo,
        max_ratio: hi,
        max_std: None,
        mean: MeanConstraint::MeanSpeed,
    }
}

/// Brute force: max over a uniform linear frequency grid of step `df` Hz on
/// [f0, f1] of sum_k v_k ln|A|, written out independently of the library's
/// grid and refinement code.
fn brute_max(m: &ModalModel, mix: &SpeedMixture, f0: f64, f1: f64, df: f64) -> f64 {
    let tf = PassTransfer::new(m);
    let n = ((f1 - f0) / df) as usize;
    (0..=n)
        .map(|k| {
            let w = TAU * (f0 + df * k as f64);
            let mut s = 0.0;
            for (x, v) in mix.ratios.iter().zip(&mix.weights) {
                s += v * tf.log_gain(w, *x);
            }
            s
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Candidates' growth from the library's verifier.
fn candidate_growth(p: &OptimalPolicy, l: &PolicyLimits) -> Vec<(&'static str, bool, f64)> {
    candidates(l, 0.5 * 0.0021 * l.min_ratio)
        .unwrap()
        .into_iter()
        .map(|c| {
            let v = verify_mixture(&p.models, &c.mixture, p.band_hz, p.relative_step);
            (c.name, c.feasible, v.log_growth)
        })
        .collect()
}

#[test]
fn optimum_is_verified_feasible_and_beats_the_candidates() {
    let m = model();
    let l = limits(0.9, 1.1);
    let s = OptimizeSettings::default();
    let p = optimal_policy(&m, &l, &s).unwrap();
    // Constraints: probabilities sum to 1 and the mean ratio is 1 to the
    // LP solver's feasibility tolerance (1e-9 is generous for microlp's
    // ~1e-12 on O(1) rows); every atom inside the limits.
    let sum: f64 = p.probability.iter().sum();
    assert!((sum - 1.0).abs() < 1e-12);
    assert!(
        (p.realised.mean() - 1.0).abs() < 1e-9,
        "{}",
        p.realised.mean()
    );
    assert!(p.speed_ratio.iter().all(|&x| (0.9..=1.1).contains(&x)));
    assert_eq!(p.speed_ratio.len(), p.probability.len());
    // The loop's certificate: LP bound <= verified peak <= bound (1 + tol).
    assert!(p.lp_log_growth <= p.log_growth * (1.0 + 1e-9));
    assert!(p.log_growth <= p.lp_log_growth * (1.0 + s.tolerance) + 1e-18);
    // Brute-force check of the reported peak on a 0.002 Hz grid over the
    // whole resonance region (250-400 Hz, which holds w_1 / x for every x in
    // the limits with margin). The reported value includes golden-section
    // refinement, so the grid max cannot exceed it beyond rounding (1e-9
    // relative); the grid's step is 1/300 of the narrowest peak's half-width
    // (zeta f = 0.6 Hz), so it falls short by at most ~(1/300)^2 relative,
    // well inside 1e-4.
    let b = brute_max(&m, &p.realised, 250.0, 400.0, 0.002);
    assert!(b <= p.log_growth * (1.0 + 1e-9), "{b} > {}", p.log_growth);
    assert!(b >= p.log_growth * (1.0 - 1e-4), "{b} << {}", p.log_growth);
    // Outside the resonance region ln|A| is far below the optimum: a
    // coarser brute-force sweep 20 Hz - 20 kHz confirms no other peak.
    let wide = brute_max(&m, &p.realised, 20.0, 20000.0, 0.5);
    assert!(wide <= p.log_growth * (1.0 + 1e-9));
    // The optimum is no worse than any feasible candidate, within the LP's
    // tolerance; and the spread clearly helps against constant speed.
    for (name, feasible, g) in candidate_growth(&p, &l) {
        if feasible {
            assert!(
                p.log_growth <= g * (1.0 + s.tolerance),
                "{name}: {g} < {}",
                p.log_growth
            );
        }
    }
    let base = verify_mixture(
        &p.models,
        &SpeedMixture::atom(1.0),
        p.band_hz,
        p.relative_step,
    );
    assert!(base.log_growth > 10.0 * p.log_growth);
    // Baseline peak near the 297.5 Hz resonance (the contact mode).
    assert!(
        (base.peak_frequency_hz - 297.5).abs() < 2.0,
        "{}",
        base.peak_frequency_hz
    );
}

#[test]
fn spread_cap_and_timetable_constraints_hold() {
    let m = model();
    let s = OptimizeSettings::default();
    let mut l = limits(0.9, 1.1);
    l.max_std = Some(0.02);
    let p = optimal_policy(&m, &l, &s).unwrap();
    // The cap binds (more spread helps): std equals 0.02 to LP tolerance.
    assert!(
        p.realised.std() <= 0.02 * (1.0 + 1e-8),
        "{}",
        p.realised.std()
    );
    assert!(
        p.realised.std() >= 0.02 * (1.0 - 1e-3),
        "{}",
        p.realised.std()
    );
    for (name, feasible, g) in candidate_growth(&p, &l) {
        if feasible {
            assert!(
                p.log_growth <= g * (1.0 + s.tolerance),
                "{name}: {g} < {}",
                p.log_growth
            );
        }
    }
    // The uncapped optimum is at least as good as the capped one.
    let free = optimal_policy(&m, &limits(0.9, 1.1), &s).unwrap();
    assert!(free.log_growth <= p.log_growth * (1.0 + s.tolerance));

    let mut t = limits(0.9, 1.1);
    t.mean = MeanConstraint::RunningTime;
    let pt = optimal_policy(&m, &t, &s).unwrap();
    assert!((pt.realised.mean_inverse() - 1.0).abs() < 1e-9);
    for c in candidates(&t, 1e-3).unwrap() {
        if c.feasible {
            // Candidates were rescaled to keep the running time.
            assert!((c.mixture.mean_inverse() - 1.0).abs() < 1e-12, "{}", c.name);
            let (a, b) = c.mixture.range();
            assert!(a >= 0.9 - 1e-12 && b <= 1.1 + 1e-12, "{} {a} {b}", c.name);
            let v = verify_mixture(&pt.models, &c.mixture, pt.band_hz, pt.relative_step);
            assert!(
                pt.log_growth <= v.log_growth * (1.0 + s.tolerance),
                "{}",
                c.name
            );
        }
    }
}

#[test]
fn a_zero_cap_is_refused_and_a_tiny_one_gives_constant_speed() {
    let mut l = limits(0.95, 1.05);
    // The ratio 1 is always an atom, so a point mass at 1 is feasible under
    // any cap > 0; a zero cap is invalid input.
    l.max_std = Some(0.0);
    assert!(optimal_policy(&model(), &l, &OptimizeSettings::default()).is_err());
    // A cap far below the atom spacing (5e-4) forces (nearly) all mass onto
    // x = 1: the growth is then the constant-speed growth, within 1 %.
    l.max_std = Some(1e-5);
    let p = optimal_policy(&model(), &l, &OptimizeSettings::default()).unwrap();
    let base = verify_mixture(
        &p.models,
        &SpeedMixture::atom(1.0),
        p.band_hz,
        p.relative_step,
    );
    assert!(
        (p.log_growth / base.log_growth - 1.0).abs() < 0.01,
        "{} vs {}",
        p.log_growth,
        base.log_growth
    );
}

#[test]
fn smeared_policy_matches_independent_quadrature() {
    let m = model();
    let l = limits(0.9, 1.1);
    let s = OptimizeSettings {
        speed_precision: 0.01,
        ..OptimizeSettings::default()
    };
    let p = optimal_policy(&m, &l, &s).unwrap();
    // The realised policy is the atoms smeared by N(x_j, 0.01^2), cut at
    // 6 std and truncated to [0.9, 1.1]. Rebuild it
    // independently with a fine midpoint rule (cell 1e-5, 1/200 of the
    // resonance half-width zeta x ~ 2e-3) and compare E[ln|A|] at the peak
    // frequency: agreement to 1e-6 relative of the peak is expected from
    // the two quadratures' errors (both far below that).
    let tf = PassTransfer::new(&m);
    let w = TAU * p.peak_frequency_hz;
    let h = 1e-5;
    let mut e = 0.0;
    for (&xj, &qj) in p.speed_ratio.iter().zip(&p.probability) {
        let (mut acc, mut mass) = (0.0, 0.0);
        let n = (0.06 / h) as i64;
        for k in -n..n {
            let x = xj + (k as f64 + 0.5) * h;
            if !(0.9..=1.1).contains(&x) {
                continue; // truncated to the limits
            }
            let z = (x - xj) / 0.01;
            let d = (-0.5 * z * z).exp();
            acc += d * tf.log_gain(w, x);
            mass += d;
        }
        e += qj * acc / mass;
    }
    let lib = p.realised.expected_log_gain(&tf, w);
    assert!((e - lib).abs() <= 1e-6 * p.log_growth, "{e} vs {lib}");
    assert!((lib - p.log_growth).abs() <= 1e-9 * p.log_growth);
    // It stays inside the limits, keeps the mean, and is no worse than any
    // feasible candidate (it competes on equal terms).
    let (a, b) = p.realised.range();
    assert!(a >= 0.9 && b <= 1.1, "{a} {b}");
    assert!((p.realised.mean() - 1.0).abs() < 1e-9);
    for (name, feasible, g) in candidate_growth(&p, &l) {
        if feasible {
            assert!(
                p.log_growth <= g * (1.0 + s.tolerance),
                "{name}: {g} < {}",
                p.log_growth
            );
        }
    }
}

#[test]
fn robust_policy_minimises_the_worst_case() {
    let m = model();
    let l = limits(0.92, 1.08);
    let s = OptimizeSettings {
        robust: RobustRange {
            damping_scale: Some((0.5, 2.0)),
            frequency_scale: None,
        },
        ..OptimizeSettings::default()
    };
    let r = optimal_policy(&m, &l, &s).unwrap();
    assert_eq!(
        r.models.len(),
        5,
        "nominal (= scale 1 level) + 4 other levels"
    );
    let n = optimal_policy(&m, &l, &OptimizeSettings::default()).unwrap();
    // The nominal optimum, judged on the same models, is no better in the
    // worst case; the robust one is no better on the nominal model.
    let n_worst = verify_mixture(&r.models, &n.realised, r.band_hz, r.relative_step);
    assert!(r.log_growth <= n_worst.log_growth * (1.0 + s.tolerance));
    let r_nom = verify_mixture(&r.models[..1], &r.realised, r.band_hz, r.relative_step);
    assert!(n.log_growth <= r_nom.log_growth * (1.0 + s.tolerance));
    // Least damping is the worst case.
    assert!(r.models[r.peak_model].modes()[0].damping_ratio < 0.0021);
}

#[test]
fn robust_frequency_models_keep_the_static_force() {
    let m = model();
    let ms = robust_models(
        &m,
        &RobustRange {
            damping_scale: None,
            frequency_scale: Some((0.95, 1.05)),
        },
    )
    .unwrap();
    assert_eq!(ms.len(), 9, "3 levels per mode, 2 modes, nominal included");
    for x in &ms {
        assert!((x.static_force_fraction() - m.static_force_fraction()).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, .. ProptestConfig::default() })]
    /// For random limits the optimum is no worse than any feasible candidate.
    #[test]
    fn optimum_never_loses_to_a_candidate(lo in 0.85f64..0.97, hi in 1.03f64..1.15) {
        let m = model();
        let l = limits(lo, hi);
        let s = OptimizeSettings::default();
        let p = optimal_policy(&m, &l, &s).unwrap();
        for (name, feasible, g) in candidate_growth(&p, &l) {
            if feasible {
                prop_assert!(p.log_growth <= g * (1.0 + s.tolerance), "{}: {} < {}", name, g, p.log_growth);
            }
        }
    }
}

#[test]
fn candidate_growth_agrees_with_the_growth_analysis() {
    // Two independent quadratures of the same distributions: this module's
    // composite Gauss-Legendre rule + fine grid, and growth::growth_rate's
    // pole-aware adaptive Gauss-Kronrod + Brent. Both claim better than
    // 1e-8 relative; 1e-6 leaves room for the peak searches' differences.
    let m = model();
    for l in [limits(0.9, 1.1), {
        let mut t = limits(0.93, 1.12);
        t.mean = MeanConstraint::RunningTime;
        t
    }] {
        let models = vec![m.clone()];
        let band = default_band(&models, l.min_ratio, l.max_ratio);
        for c in candidates(&l, 0.5 * 0.0021 * l.min_ratio).unwrap() {
            let mine = verify_mixture(&models, &c.mixture, band, 0.0021 / 8.0);
            let w = worst_growth(&models, &c.as_driven()).unwrap();
            let (theirs, hz) = (w.log_growth, w.peak_frequency_hz);
            assert!(
                (mine.log_growth - theirs).abs() <= 1e-6 * theirs,
                "{}: {} vs {theirs}",
                c.name,
                mine.log_growth
            );
            assert!((mine.peak_frequency_hz - hz).abs() < 0.05, "{}", c.name);
        }
    }
}

/// The cutting-plane loop on the warm LP path (`optimal_policy`) and on
/// the from-scratch path (`LpPath::FromScratch`, the LP rebuilt and solved
/// anew at every solve) give one optimum within the loop's tolerance. Each
/// closes its gap, (peak - t) / |t| <= tolerance (the loop's exit), so
/// both verified peaks lie between the LP bound, at most the optimum over
/// the atoms, and that bound times 1 + tolerance: the two peaks, re-
/// verified by `verify_mixture` on the same models and grid, differ by at
/// most tolerance x |t| (t the larger bound). The constraints hold on both.
fn lp_paths_agree(l: &PolicyLimits, s: &OptimizeSettings) {
    let m = model();
    let warm = optimal_policy(&m, l, s).unwrap();
    let pass = ModalPolicyPass::new(&m, l, s).unwrap();
    let f = cutting_planes_with(&pass, l, s, LpPath::FromScratch, &mut |_, _| {}).unwrap();
    let tol = s.tolerance;
    let gap_w = (warm.log_growth - warm.lp_log_growth) / warm.lp_log_growth.abs();
    let gap_f = (f.top.value - f.lp_log_growth) / f.lp_log_growth.abs();
    assert!(gap_w <= tol && gap_f <= tol, "gaps {gap_w:e} {gap_f:e}");
    let check =
        |mix: &SpeedMixture| verify_mixture(&warm.models, mix, warm.band_hz, warm.relative_step);
    let (vw, vf) = (check(&warm.realised), check(&f.realised));
    let t = warm.lp_log_growth.abs().max(f.lp_log_growth.abs());
    assert!(
        (vw.log_growth - vf.log_growth).abs() <= tol * t,
        "warm {} vs from scratch {} (t {t})",
        vw.log_growth,
        vf.log_growth
    );
    let g_f = f.top.value.exp_m1();
    assert!(
        (warm.growth_rate / g_f - 1.0).abs() <= 2.0 * tol,
        "{} vs {g_f}",
        warm.growth_rate
    );
    // The constraints on the speeds as driven (the smeared atoms' nodes
    // and weights; the atoms themselves for exact speeds).
    for mix in [&warm.realised, &f.realised] {
        let (x, q) = (&mix.ratios, mix.weights.as_slice());
        let sum: f64 = q.iter().sum();
        assert!((sum - 1.0).abs() < 1e-9, "{sum}");
        let mean: f64 = match l.mean {
            MeanConstraint::MeanSpeed => x.iter().zip(q).map(|(x, q)| x * q).sum(),
            MeanConstraint::RunningTime => x.iter().zip(q).map(|(x, q)| q / x).sum(),
        };
        assert!((mean - 1.0).abs() < 1e-9, "{mean}");
        if let Some(cap) = l.max_std {
            let var: f64 = x
                .iter()
                .zip(q)
                .map(|(x, q)| q * (x - 1.0) * (x - 1.0))
                .sum();
            assert!(var <= cap * cap * (1.0 + 1e-9), "{} > {cap}", var.sqrt());
        }
    }
}

#[test]
fn warm_and_from_scratch_lp_agree_exact_atoms() {
    lp_paths_agree(&limits(0.9, 1.1), &OptimizeSettings::default());
}

#[test]
fn warm_and_from_scratch_lp_agree_smeared() {
    let s = OptimizeSettings {
        speed_precision: 0.01,
        ..OptimizeSettings::default()
    };
    lp_paths_agree(&limits(0.9, 1.1), &s);
}

#[test]
fn warm_and_from_scratch_lp_agree_spread_cap_and_timetable() {
    let capped = PolicyLimits {
        max_std: Some(0.03),
        ..limits(0.9, 1.1)
    };
    lp_paths_agree(&capped, &OptimizeSettings::default());
    let timetable = PolicyLimits {
        mean: MeanConstraint::RunningTime,
        ..limits(0.9, 1.1)
    };
    lp_paths_agree(&timetable, &OptimizeSettings::default());
}

#[test]
fn warm_and_from_scratch_lp_agree_robust() {
    let s = OptimizeSettings {
        robust: RobustRange {
            damping_scale: Some((0.5, 2.0)),
            frequency_scale: None,
        },
        ..OptimizeSettings::default()
    };
    lp_paths_agree(&limits(0.92, 1.08), &s);
}

/// The warm LP and the from-scratch LP on a track's policy pass
/// (`TrackPolicyPass`: the example track's receptance tabulated, 100-1500
/// Hz, within 0.9-1.1): each loop closes its gap, so each verified peak
/// lies between the optimum over the atoms (which no feasible policy beats
/// and no LP bound exceeds) and its bound times 1 + tolerance: the two
/// peaks differ by at most tolerance x the larger. The constraints hold on
/// both (probabilities sum to 1, mean speed ratio 1).
#[test]
fn warm_and_from_scratch_lp_agree_on_a_track() {
    use corrugation::growth::track_report::search_band;
    use corrugation::optimize::track::{TrackPolicyPass, policy_support};
    let d = corrugation::physical::track::derive_track(
        include_str!("../../examples/track-60e1-physical.toml"),
        None,
        None,
    )
    .unwrap();
    let (l, s) = (limits(0.9, 1.1), OptimizeSettings::default());
    let support = policy_support(&d, &l, &s).unwrap();
    let band = search_band(&d, Some(100.0), Some(1500.0), support).unwrap();
    let pass = TrackPolicyPass::new(&d, &l, &s, &band).unwrap();
    let run = |path| cutting_planes_with(&pass, &l, &s, path, &mut |_, _| {}).unwrap();
    let (w, f) = (run(LpPath::Warm), run(LpPath::FromScratch));
    let tol = s.tolerance;
    for o in [&w, &f] {
        let gap = (o.top.value - o.lp_log_growth) / o.lp_log_growth.abs();
        assert!(gap <= tol, "gap {gap:e}");
        let (x, q) = (&o.realised.ratios, o.realised.weights.as_slice());
        let sum: f64 = q.iter().sum();
        assert!((sum - 1.0).abs() < 1e-9, "{sum}");
        let mean: f64 = x.iter().zip(q).map(|(x, q)| x * q).sum();
        assert!((mean - 1.0).abs() < 1e-9, "{mean}");
    }
    // More than one solve: the warm path added cuts to a kept solver (on
    // this track 4 solves of 43 atoms; the peaks agree to about 1e-13).
    assert!(
        w.iterations > 1 && f.iterations > 1,
        "{} {}",
        w.iterations,
        f.iterations
    );
    let top = w.top.value.abs().max(f.top.value.abs());
    assert!(
        (w.top.value - f.top.value).abs() <= tol * top,
        "warm {} vs from scratch {}",
        w.top.value,
        f.top.value
    );
}
