//! The physical derivation against the modal model's invariants: the static
//! identity A(0) = 1 over random physical models (property tests), the mass
//! completeness identities of the lumped modes, and the side of the
//! resonance on which the wear gain's sign puts the growth peak.

use corrugation::physical::lumped::{Layer, chain_matrices, chain_modes};
use corrugation::physical::{self, PhysicalParameters, RailLayer, RailParameters};
use corrugation::{ModalModel, PassTransfer};
use num_complex::Complex64;
use proptest::prelude::*;

/// The frequency (Hz) of the largest ln|A(i w; 1)| on a grid of step `step`
/// over [lo, hi].
fn peak_frequency(tf: &PassTransfer, lo: f64, hi: f64, step: f64) -> f64 {
    let n = ((hi - lo) / step).round() as usize;
    let mut best = (f64::NEG_INFINITY, lo);
    for k in 0..=n {
        let f = lo + step * k as f64;
        let g = tf.log_gain(std::f64::consts::TAU * f, 1.0);
        if g > best.0 {
            best = (g, f);
        }
    }
    best.1
}

/// docs/model.md, "The sign of the wear gain": K_b > 0 puts the growth peak above
/// the resonance, K_b < 0 below it. For one mode near resonance
/// ln|A| ~ K_b (1 - K_c (w_i^2 - w^2) / |D|^2), whose maximum for K_b > 0 is
/// at w ~ w_i (1 + zeta) (298.2 Hz here) and for K_b < 0 at w_i (1 - zeta)
/// (296.95 Hz). The grid step 0.002 Hz resolves the 0.62 Hz offset; the peak
/// must also lie within 3 Hz (about 5 zeta f_i) of the mode.
#[test]
fn growth_peak_is_above_the_resonance_for_the_derived_sign() {
    let model = physical::table1_model();
    assert!(model.wear_gain() > 0.0);
    let f_mode = model.modes()[0].frequency_hz;
    assert!((f_mode - 297.57).abs() < 0.01);
    let peak = peak_frequency(&PassTransfer::new(&model), 280.0, 320.0, 0.002);
    assert!(
        peak > f_mode && peak < f_mode + 3.0,
        "peak {peak} vs mode {f_mode}"
    );
    let predicted = f_mode * (1.0 + model.modes()[0].damping_ratio);
    assert!(
        (peak - predicted).abs() < 0.05,
        "peak {peak} vs {predicted}"
    );

    let mut flipped = model.clone().into_parts();
    flipped.wear_gain = -model.wear_gain();
    let flipped = ModalModel::from_parts(flipped).unwrap();
    let peak = peak_frequency(&PassTransfer::new(&flipped), 280.0, 320.0, 0.002);
    assert!(
        peak < f_mode && peak > f_mode - 3.0,
        "flipped peak {peak} vs mode {f_mode}"
    );
}

/// A(0; a) = 1 for the preset: the increment A - 1 at s = 0 is
/// K_b (1 - sum K_ci / w_i^2), which must vanish to 1e-12 of K_b.
#[test]
fn preset_has_unit_static_gain() {
    let model = physical::table1_model();
    let tf = PassTransfer::new(&model);
    for a in [0.8, 1.0, 1.3] {
        let w = tf.increment(Complex64::new(0.0, 0.0), a);
        assert!(w.norm() < 1e-12 * model.wear_gain(), "a {a}: {w}");
    }
    // A(s -> inf) = alpha = 1 + K_b: at s = 1e9 i the modal sum is below
    // K_c / (1e9)^2 ~ 1e-11 of K_b.
    let big = tf.eval(Complex64::new(0.0, 1e9), 1.0);
    assert!((big - (1.0 + model.wear_gain())).norm() < 1e-12);
}

/// Log-uniform strategy over [lo, hi].
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn random_layers() -> impl Strategy<Value = Vec<Layer>> {
    prop::collection::vec(
        (log_uniform(1.0, 5000.0), log_uniform(1e6, 1e11))
            .prop_map(|(mass, stiffness)| Layer { mass, stiffness }),
        1..=5,
    )
}

fn random_physical() -> impl Strategy<Value = PhysicalParameters> {
    (
        (
            log_uniform(50.0, 3000.0), // wheel mass
            log_uniform(0.05, 1.0),    // wheel radius
            log_uniform(0.05, 1.0),    // rail crown radius
            log_uniform(1e3, 2e5),     // load
            log_uniform(5e10, 3e11),   // E
            -0.5..0.49f64,             // nu
            0.05..1.0f64,              // mu
            0.01..0.95f64,             // traction ratio
            log_uniform(1e-12, 1e-8),  // wear coefficient
            log_uniform(1e-4, 0.2),    // contact damping
        ),
        log_uniform(1e-4, 0.2), // rail damping
        random_layers(),
    )
        .prop_map(
            |((mw, rw, rr, p, e, nu, mu, q, kw, zc), zr, layers)| PhysicalParameters {
                name: None,
                mean_speed: 20.0,
                wheel_mass: mw,
                wheel_radius: rw,
                rail_crown_radius: rr,
                wheel_load: p,
                youngs_modulus: e,
                poisson_ratio: nu,
                friction_coefficient: mu,
                rail_density: 7800.0,
                contact_damping_ratio: zc,
                traction_ratio: q,
                wear_coefficient: kw,
                wear_acceleration: 1.0,
                rail: RailParameters {
                    damping_ratio: zr,
                    mode_damping_ratios: None,
                    layers: layers
                        .iter()
                        .map(|l| RailLayer {
                            mass: l.mass,
                            stiffness: l.stiffness,
                        })
                        .collect(),
                },
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// sum_i K_ci / w_i^2 = 1 (A(0) = 1) over random physical models: random
    /// geometry, materials, masses, stiffnesses and chain lengths 1-5. The
    /// identity is exact algebra (docs/model.md); the eigen-solver's relative
    /// accuracy leaves rounding of order 1e-14 * (stiffness ratios), so
    /// 1e-10 is a wide margin that still catches any wrong scaling.
    #[test]
    fn static_identity_over_random_physical_models(p in random_physical()) {
        let d = physical::derive(&p).unwrap();
        let sum = d.model.static_force_fraction();
        prop_assert!((sum - 1.0).abs() < 1e-10, "sum {sum}");
        // Exactly one contact-damped mode; the wear gain is positive (c < 0).
        for (i, m) in d.model.modes().iter().enumerate() {
            let want = if i == d.contact_mode { p.contact_damping_ratio } else { p.rail.damping_ratio };
            prop_assert_eq!(m.damping_ratio, want);
        }
        let share = |i: usize| d.modes[i].wheel_energy_fraction;
        prop_assert!((0..d.modes.len()).all(|i| share(i) <= share(d.contact_mode)));
        prop_assert!(d.model.wear_gain() > 0.0 && d.wear.creep_coefficient >= 1.0);
        // Frequencies ascending and positive.
        for w in d.model.modes().windows(2) {
            prop_assert!(w[0].frequency_hz <= w[1].frequency_hz);
        }
    }

    /// The lumped modes against identities they were not built from: each
    /// shape satisfies K phi = w^2 M phi (residual 1e-12 of ||K phi||), and the
    /// mass completeness sum_i phi_i phi_i^T / m_i = M^-1 gives, with unit
    /// rail displacement, sum 1/m_i = 1/m_1, sum p_i/m_i = 0 and
    /// sum p_i^2/m_i = 1/m_w (each to 1e-10 of the sum of |terms|).
    #[test]
    fn lumped_modes_are_complete(mw in log_uniform(50.0, 3000.0),
                                 kc in log_uniform(1e8, 1e10),
                                 layers in random_layers()) {
        let modes = chain_modes(mw, kc, &layers).unwrap();
        let (mass, k) = chain_matrices(mw, kc, &layers);
        let n = mass.len();
        prop_assert_eq!(modes.len(), n);
        for m in &modes {
            let w2 = m.angular_frequency * m.angular_frequency;
            let kphi: Vec<f64> = (0..n).map(|r| (0..n).map(|c| k[r][c] * m.shape[c]).sum()).collect();
            let scale = (0..n).map(|r| (k[r][r] * m.shape[r]).abs()).fold(0.0, f64::max);
            for r in 0..n {
                prop_assert!((kphi[r] - w2 * mass[r] * m.shape[r]).abs() < 1e-12 * scale,
                    "residual row {} {}", r, kphi[r] - w2 * mass[r] * m.shape[r]);
            }
            let mm: f64 = (0..n).map(|r| mass[r] * m.shape[r] * m.shape[r]).sum();
            prop_assert!((mm - m.modal_mass).abs() < 1e-12 * mm);
        }
        let s1: f64 = modes.iter().map(|m| 1.0 / m.modal_mass).sum();
        let sp: f64 = modes.iter().map(|m| m.wheel_participation / m.modal_mass).sum();
        let sp_abs: f64 = modes.iter().map(|m| (m.wheel_participation / m.modal_mass).abs()).sum();
        let spp: f64 = modes.iter().map(|m| m.wheel_participation.powi(2) / m.modal_mass).sum();
        prop_assert!((s1 * layers[0].mass - 1.0).abs() < 1e-10, "sum 1/m {}", s1 * layers[0].mass);
        prop_assert!(sp.abs() < 1e-10 * sp_abs, "sum p/m {sp} of {sp_abs}");
        prop_assert!((spp * mw - 1.0).abs() < 1e-10, "sum p^2/m {}", spp * mw);
        let kc_sum: f64 = modes.iter()
            .map(|m| kc * (1.0 - m.wheel_participation).powi(2) / (m.modal_mass * m.angular_frequency.powi(2)))
            .sum();
        prop_assert!((kc_sum - 1.0).abs() < 1e-10, "static sum {kc_sum}");
    }

    /// No panic on any finite positive input, however extreme (1e-300 ..
    /// 1e300): `derive` returns a model or an error, and a returned model
    /// passes validation and has a finite static sum.
    #[test]
    fn derive_never_panics(
        vals in prop::collection::vec(log_uniform(1e-300, 1e300), 13),
        nu in -0.999..0.499f64,
        q in 1e-12..0.999_999f64,
        n_layers in 1usize..4,
    ) {
        let p = PhysicalParameters {
            name: None,
            mean_speed: vals[0],
            wheel_mass: vals[1],
            wheel_radius: vals[2],
            rail_crown_radius: vals[3],
            wheel_load: vals[4],
            youngs_modulus: vals[5],
            poisson_ratio: nu,
            friction_coefficient: vals[6],
            rail_density: vals[7],
            contact_damping_ratio: vals[8],
            traction_ratio: q,
            wear_coefficient: vals[9],
            wear_acceleration: 1.0,
            rail: RailParameters {
                damping_ratio: vals[10],
                mode_damping_ratios: None,
                layers: (0..n_layers)
                    .map(|j| RailLayer { mass: vals[11] * (j + 1) as f64, stiffness: vals[12] / (j + 1) as f64 })
                    .collect(),
            },
        };
        if let Ok(d) = physical::derive(&p) {
            prop_assert!(d.model.validate().is_ok());
            let sum = d.model.static_force_fraction();
            prop_assert!((sum - 1.0).abs() <= physical::STATIC_IDENTITY_TOLERANCE, "{sum}");
        }
    }
}
