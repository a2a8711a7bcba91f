//! Shared by the analytic tests: W(s) Z_0(s) straight from eq (8) and the
//! profile transforms, in double-double, as an independent reference.

use corrugation::ModalModel;
use corrugation::analytic::InitialProfile;
use corrugation::analytic::precision::{Cx, DoubleDouble, Real};

/// Double-double.
pub type D = DoubleDouble;
/// Complex double-double.
pub type C = Cx<D>;

/// A double as double-double.
pub fn d(x: f64) -> D {
    D::of(x)
}

/// W(s) Z_0(s) for a unit profile, straight from eq (8).
pub fn transform(model: &ModalModel, speeds: &[f64], prof: &InitialProfile, s: C) -> C {
    let kb = d(model.wear_gain);
    let alpha = d(1.0) + kb;
    let mut w = C::one();
    for &a in speeds {
        let a = d(a);
        let mut sum = C::zero();
        for m in &model.modes {
            let om = D::tau() * d(m.frequency_hz);
            let q = d(1.0) - d(m.wheel_participation);
            let kc = d(model.contact_stiffness) / d(m.modal_mass) * q * q;
            let den = (s * s).scale(a * a)
                + s.scale(d(2.0) * d(m.damping_ratio) * om * a)
                + C::real(om * om);
            sum += C::real(kc) / den;
        }
        w = w * (C::real(alpha) - sum.scale(kb));
    }
    let v = d(model.mean_speed);
    match *prof {
        InitialProfile::Impulse { area } => w.scale(d(area) / v),
        InitialProfile::Step { height } => w.scale(d(height)) / s,
        InitialProfile::Sine {
            amplitude,
            wavelength,
        } => {
            let b = D::tau() * v / d(wavelength);
            w.scale(d(amplitude) * b) / (s * s + C::real(b * b))
        }
        InitialProfile::Bump { .. } => unreachable!(),
    }
}
