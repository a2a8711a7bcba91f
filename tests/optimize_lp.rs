use corrugation::ModalModel;
use corrugation::optimize::*;

fn model() -> ModalModel {
    ModalModel::from_toml_str(include_str!("../examples/site/model.toml")).unwrap()
}

#[test]
fn scratch() {
    let m = model();
    let limits = PolicyLimits {
        min_ratio: 0.9,
        max_ratio: 1.1,
        max_std: None,
        mean: MeanConstraint::MeanSpeed,
    };
    let t0 = std::time::Instant::now();
    let p = optimal_policy_with_progress(&m, &limits, &OptimizeSettings::default(), &mut |i, g| {
        eprintln!("it {i} gap {g:e} {:?}", t0.elapsed())
    })
    .unwrap();
    eprintln!(
        "{:?} {} {} {} rows {} atoms {} pts {}",
        t0.elapsed(),
        p.growth_rate,
        p.lp_log_growth,
        p.peak_frequency_hz,
        p.lp_rows,
        p.atoms,
        p.verified_grid_points
    );
    for (x, q) in p.speed_ratio.iter().zip(&p.probability) {
        eprintln!("{x:.4} {q:.4}");
    }
    let base = verify_mixture(
        &p.models,
        &SpeedMixture::atom(1.0),
        p.band_hz,
        p.relative_step,
    );
    eprintln!("base {:?}", base);
    for c in candidates(&limits, 0.5 * 0.0021 * 0.9).unwrap() {
        let v = verify_mixture(&p.models, &c.mixture, p.band_hz, p.relative_step);
        eprintln!("{} {:?} {}", c.name, v, v.log_growth / p.log_growth);
    }
}
