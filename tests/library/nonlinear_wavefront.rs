//! The Hertz wavefront (`NonlinearPass::run_passes`, explicit SIMD packs)
//! against the reference pass one after another (`NonlinearPass::run_pass`),
//! bit for bit, on every instruction set this CPU has: with and without
//! contact loss, several speeds (different in every lane), blocks below, at
//! and past the lane count, profiles shorter than the skew of a block.

use corrugation::multipass::Simd;
use corrugation::nonlinear::{ContactLaw, LANES, NonlinearPass, PassOutput};
use corrugation::physical::PhysicalParameters;

const DX: f64 = 2e-4;

/// A sine of amplitude `amp` at the Table 1 growth peak (74.51 mm) with a
/// second harmonic.
fn sine(amp: f64, points: usize) -> Vec<f64> {
    (0..points)
        .map(|j| {
            let x = std::f64::consts::TAU * j as f64 * DX / 0.07451;
            amp * (x.sin() + 0.2 * (2.0 * x).cos())
        })
        .collect()
}

fn pass_by_pass(pass: &NonlinearPass, speeds: &[f64], z0: &[f64], law: ContactLaw) -> PassOutput {
    let mut z = z0.to_vec();
    let mut last = None;
    for &a in speeds {
        let out = pass.run_pass(a, &z, law).unwrap();
        z = out.profile.clone();
        last = Some(out);
    }
    last.unwrap()
}

/// Every instruction set this CPU runs.
fn instruction_sets() -> Vec<Simd> {
    [Simd::Avx512, Simd::Avx2, Simd::Scalar]
        .into_iter()
        .filter(|s| s.is_available())
        .collect()
}

#[test]
fn hertz_wavefront_is_the_reference_on_every_instruction_set() {
    let base = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    assert_ne!(base.simd(), Simd::Auto);
    for simd in instruction_sets() {
        let pass = base.clone().with_simd(simd).unwrap();
        let mut lost_contact = false;
        // 20 nm: in contact throughout; 6 um: contact lost on part of the
        // track (the force reaches zero).
        for (amp, points) in [(2e-8, 3000), (6e-6, 3000), (1e-7, 2), (1e-7, 31)] {
            let z0 = sine(amp, points);
            for (count, spread) in [(3, 0.05), (LANES, 0.1), (LANES + 5, 0.02)] {
                let speeds: Vec<f64> = (0..count)
                    .map(|k| 1.0 + spread * (1.3 * k as f64).sin())
                    .collect();
                for law in [ContactLaw::Hertz, ContactLaw::Linear] {
                    let fast = pass.run_passes(&speeds, &z0, law).unwrap();
                    let slow = pass_by_pass(&pass, &speeds, &z0, law);
                    let what = format!("{simd}, {amp} m, {points} points, {count} passes, {law:?}");
                    assert_eq!(fast, slow, "{what}");
                    if law == ContactLaw::Hertz && amp > 1e-6 {
                        lost_contact |= fast.contact_loss_fraction > 0.0;
                    } else if law == ContactLaw::Hertz {
                        assert_eq!(fast.contact_loss_fraction, 0.0, "{what}");
                    }
                }
            }
        }
        assert!(lost_contact, "{simd}: no case lost contact");
    }
}

/// The observed passes (every lane's tail and summary) are the reference
/// passes on every instruction set, contact lost or not.
#[test]
fn observed_hertz_wavefront_is_every_reference_pass() {
    let base = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    for simd in instruction_sets() {
        let pass = base.clone().with_simd(simd).unwrap();
        for amp in [3e-8, 5e-6] {
            let z0 = sine(amp, 2000);
            let speeds: Vec<f64> = (0..LANES + 2).map(|k| 0.9 + 0.01 * k as f64).collect();
            let mut seen = Vec::new();
            pass.run_passes_observed(&speeds, &z0, ContactLaw::Hertz, 1500, |block| {
                seen.extend(block);
                Ok(())
            })
            .unwrap();
            let mut z = z0.clone();
            for (k, (o, &a)) in seen.iter().zip(&speeds).enumerate() {
                let single = pass.run_pass(a, &z, ContactLaw::Hertz).unwrap();
                assert_eq!(o.tail, single.profile[1500..], "{simd} {amp} pass {k}");
                assert_eq!(o.max_force_ratio, single.max_force_ratio);
                assert_eq!(o.contact_loss_fraction, single.contact_loss_fraction);
                z = single.profile;
            }
            assert_eq!(seen.len(), speeds.len());
        }
    }
}

/// An instruction set this CPU lacks is refused, not run.
#[test]
fn missing_instruction_set_is_refused() {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    for simd in [Simd::Avx512, Simd::Avx2] {
        let r = pass.clone().with_simd(simd);
        assert_eq!(r.is_ok(), simd.is_available(), "{simd}");
    }
    assert_eq!(
        pass.with_simd(Simd::Auto).unwrap().simd(),
        Simd::Auto.resolve().unwrap()
    );
}
