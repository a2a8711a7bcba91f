//! The pass transfer written on receptances, without modes (docs/model.md,
//! "The pass transfer on receptances"):
//!
//! ```text
//! A(i w; a) = 1 + K_b H(k)^2 / (1 + k_c (G_w + G_r)(i a w)),   k = w / V
//! ```
//!
//! G_w is the wheel's receptance at the contact (a rigid wheel:
//! 1 / (m_w s^2) = -1 / (m_w w^2); or measured), G_r the rail's (a track
//! model at a fixed position in the bay, the bay average, a measured
//! receptance, or a lumped chain), both in m/N with e^{i w t}; k_c the
//! contact stiffness, K_b the wear gain per pass and H the contact filter
//! ([`super::filter`]). It is eq (8), A = alpha - K_b sum_i K_ci / D_i, with
//! 1 - sum_i K_ci / D_i = 1 / (1 + k_c G): the contact compression per unit
//! profile height.
//!
//! ln|A| is formed from the increment w = A - 1 as 0.5 ln(1 + 2 Re w +
//! |w|^2) (no cancellation: |w| ~ K_b ~ 1e-7), ln(1 + z) by its series
//! where |z| < 1e-4.

use num_complex::Complex64;

use super::transfer::log_abs_one_plus;
use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result, require_positive};
use crate::layers::Layer;
use crate::track::Track;
use crate::track::measured::MeasuredReceptance;

/// Nodes (on [-1, 1]) and weights of the 7-point Gauss-Legendre rule of the
/// bay average. The driving-point receptance G(x, x) is symmetric about
/// midspan, G(x) = G(L - x), and smooth inside the bay but has a kink at
/// each sleeper (the point support), so a trapezoid rule over the period
/// converges only as 1/N^2; the Gauss rule on the half bay [0, L/2], whose
/// ends are the kink and the axis of symmetry, converges geometrically: 7
/// points agree with two 7-point panels to 1e-6 relative on the example
/// track from 20 Hz to 3 kHz (a test).
pub(crate) const BAY_GAUSS: [(f64, f64); 7] = [
    (-0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
    (-0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (-0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.0, 0.417_959_183_673_469_4),
    (0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
];

/// The bay average (1/L) int_0^L G(x, x) dx = (2/L) int_0^{L/2} G(x, x) dx
/// by the 7-point Gauss rule on `panels` equal panels of the half bay.
pub(crate) fn bay_average(track: &Track, frequency_hz: f64, panels: usize) -> Complex64 {
    let half = 0.5 * track.sleeper_spacing;
    let h = half / panels as f64;
    let mut sum = Complex64::new(0.0, 0.0);
    for p in 0..panels {
        let c = h * (p as f64 + 0.5);
        for (x, w) in BAY_GAUSS {
            sum += track.receptance(c + 0.5 * h * x, 0.0, frequency_hz) * w;
        }
    }
    // Each panel's rule integrates over length h with weights summing to 2.
    sum * (0.5 * h / half)
}

/// ln(1 + z): for |z| < 1e-4 the series z - z^2/2 + z^3/3 - z^4/4, whose
/// truncation error z^5/5 is below 2e-17 |z| (under half an ulp: the
/// increments here are ~K_b ~ 1e-7), else `ln_1p`.
pub(crate) fn ln_1p_small(z: f64) -> f64 {
    if z.abs() < 1e-4 {
        z * (1.0 + z * (-0.5 + z * (1.0 / 3.0 - 0.25 * z)))
    } else {
        z.ln_1p()
    }
}

/// Where along a discretely supported bay the wheel stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BayPosition {
    /// x metres past a sleeper, 0 <= x < L.
    At(f64),
    /// The receptance averaged over the bay, (1/L) int_0^L G(x, x) dx, by
    /// the 7-point Gauss rule on the half bay (symmetry about midspan).
    Average,
}

/// The rail's driving-point receptance at the contact.
#[derive(Debug, Clone, PartialEq)]
pub enum RailReceptance {
    /// A modelled track; on discrete supports at a position in the bay.
    Track {
        /// The track.
        track: Track,
        /// The wheel's position in the bay (unused on a continuous support).
        position: BayPosition,
    },
    /// A measured receptance (refused outside its band).
    Measured(MeasuredReceptance),
    /// An undamped lumped chain (the rail layers of a Table 1-style file):
    /// masses on springs, the first layer at the contact.
    Lumped(Vec<Layer>),
}

impl RailReceptance {
    /// G_r at `frequency_hz` (>= 0), m/N (e^{i w t}).
    ///
    /// # Example
    /// One lumped layer, m on k: G = 1 / (k - m w^2).
    /// ```
    /// use corrugation::pass::receptance::RailReceptance;
    /// use corrugation::physical::Layer;
    /// let r = RailReceptance::Lumped(vec![Layer { mass: 50.0, stiffness: 5e10 }]);
    /// let w = std::f64::consts::TAU * 1000.0;
    /// let g = r.at(1000.0).unwrap();
    /// assert!((g.re - 1.0 / (5e10 - 50.0 * w * w)).abs() < 1e-26 && g.im == 0.0);
    /// ```
    pub fn at(&self, frequency_hz: f64) -> Result<Complex64> {
        match self {
            RailReceptance::Track { track, position } => Ok(match position {
                BayPosition::At(x) => track.receptance(*x, 0.0, frequency_hz),
                BayPosition::Average => bay_average(track, frequency_hz, 1),
            }),
            RailReceptance::Measured(m) => m.at(frequency_hz),
            RailReceptance::Lumped(layers) => Ok(Complex64::new(
                lumped_receptance(layers, std::f64::consts::TAU * frequency_hz),
                0.0,
            )),
        }
    }
}

/// The driving-point receptance of an undamped chain at its top mass, m/N:
/// from the ground up, the dynamic stiffness below layer j is the spring
/// k_j in series with what hangs beneath it, s_N = k_N,
/// s_j = k_j T_(j+1) / (k_j + T_(j+1)), T_j = s_j - m_j w^2, G = 1 / T_1.
fn lumped_receptance(layers: &[Layer], omega: f64) -> f64 {
    let w2 = omega * omega;
    let mut below: Option<f64> = None;
    for l in layers.iter().rev() {
        let s = match below {
            None => l.stiffness,
            Some(t) => l.stiffness * t / (l.stiffness + t),
        };
        below = Some(s - l.mass * w2);
    }
    1.0 / below.unwrap_or(f64::INFINITY)
}

/// The wheel's receptance at the contact.
#[derive(Debug, Clone, PartialEq)]
pub enum WheelReceptance {
    /// A rigid wheel of mass m_w (kg): G_w = 1 / (m_w s^2) = -1 / (m_w w^2).
    Rigid {
        /// m_w, kg.
        mass: f64,
    },
    /// A measured wheel receptance (`wheel_receptance`), m/N.
    Measured(MeasuredReceptance),
}

/// A table of G_r on a uniform grid in ln f, interpolated by the cubic
/// through the four nearest nodes.
#[derive(Debug, Clone, PartialEq)]
struct Table {
    ln_f0: f64,
    step: f64,
    values: Vec<Complex64>,
}

/// The cubic through the four nearest of `n` nodes on a uniform grid in
/// ln f from `ln_f0` at `step`: the first of the four nodes and their
/// Lagrange weights at `frequency_hz`; `None` outside the grid.
pub(crate) fn cubic_weights(
    ln_f0: f64,
    step: f64,
    n: usize,
    frequency_hz: f64,
) -> Option<(usize, [f64; 4])> {
    let t = (frequency_hz.ln() - ln_f0) / step;
    if !(t >= 0.0 && t <= (n - 1) as f64) {
        return None;
    }
    let k = (t.floor() as usize).clamp(1, n - 3);
    let x = t - k as f64;
    // Lagrange weights on nodes k-1, k, k+1, k+2 at offset x from k.
    let w = [
        -x * (x - 1.0) * (x - 2.0) / 6.0,
        (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
        -(x + 1.0) * x * (x - 2.0) / 2.0,
        (x + 1.0) * x * (x - 1.0) / 6.0,
    ];
    Some((k - 1, w))
}

impl Table {
    fn at(&self, frequency_hz: f64) -> Option<Complex64> {
        let (k, w) = cubic_weights(self.ln_f0, self.step, self.values.len(), frequency_hz)?;
        let v = &self.values[k..k + 4];
        Some(v[0] * w[0] + v[1] * w[1] + v[2] * w[2] + v[3] * w[3])
    }
}

/// How the rail's receptance was tabulated ([`ReceptanceTransfer::tabulate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tabulation {
    /// Lowest and highest tabulated frequency, Hz.
    pub band_hz: (f64, f64),
    /// Step in ln f.
    pub step: f64,
    /// Nodes.
    pub points: usize,
    /// Largest |G_table - G| / |G| at the midpoints of every 8th interval
    /// (checked against direct evaluation).
    pub interpolation_error: f64,
}

/// The pass transfer A(i w; a) on receptances, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceptanceTransfer {
    wear_gain: f64,
    contact_stiffness: f64,
    mean_speed: f64,
    filter: ContactFilter,
    wheel: WheelReceptance,
    rail: RailReceptance,
    table: Option<Table>,
}

impl ReceptanceTransfer {
    /// The transfer of a wheel and a rail on a contact spring k_c (N/m)
    /// with wear gain K_b (per pass) at mean speed V (m/s), with a contact
    /// filter. k_c and V must be finite and > 0, K_b finite with |K_b| < 1,
    /// a Hertz semi-axis finite and > 0.
    pub fn new(
        wear_gain: f64,
        contact_stiffness: f64,
        mean_speed: f64,
        filter: ContactFilter,
        wheel: WheelReceptance,
        rail: RailReceptance,
    ) -> Result<Self> {
        require_positive("contact_stiffness", contact_stiffness)?;
        require_positive("mean_speed", mean_speed)?;
        if !(wear_gain.is_finite() && wear_gain.abs() < 1.0) {
            return Err(Error::invalid(
                "wear_gain",
                wear_gain,
                "must be finite with |K_b| < 1",
            ));
        }
        if let ContactFilter::Hertz { semi_axis } = filter {
            require_positive("contact semi-axis", semi_axis)?;
        }
        if let WheelReceptance::Rigid { mass } = wheel {
            require_positive("wheel_mass", mass)?;
        }
        Ok(ReceptanceTransfer {
            wear_gain,
            contact_stiffness,
            mean_speed,
            filter,
            wheel,
            rail,
            table: None,
        })
    }

    /// K_b, the wear gain per pass.
    pub fn wear_gain(&self) -> f64 {
        self.wear_gain
    }

    /// k_c, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.contact_stiffness
    }

    /// V, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The contact filter.
    pub fn filter(&self) -> ContactFilter {
        self.filter
    }

    /// The rail's receptance.
    pub fn rail(&self) -> &RailReceptance {
        &self.rail
    }

    /// The wheel's receptance.
    pub fn wheel(&self) -> &WheelReceptance {
        &self.wheel
    }

    /// The same transfer at another mean speed V (m/s, finite and > 0; an
    /// observed log's mean): the filter's wavenumber k = w / V moves, the
    /// receptances (and their table, in the wheel's frequency) do not.
    ///
    /// # Example
    /// Without a filter ln|A(i w; a)| depends on a w only, not on V.
    /// ```
    /// use corrugation::pass::filter::ContactFilter;
    /// use corrugation::pass::receptance::*;
    /// let rail = RailReceptance::Track { track: corrugation::track::Track::example(), position: BayPosition::At(0.3) };
    /// let tf = ReceptanceTransfer::new(1e-7, 1.25e9, 22.0, ContactFilter::None,
    ///     WheelReceptance::Rigid { mass: 350.0 }, rail).unwrap();
    /// let fast = tf.clone().with_mean_speed(30.0).unwrap();
    /// assert_eq!(fast.mean_speed(), 30.0);
    /// assert_eq!(fast.log_gain(2000.0, 1.0), tf.log_gain(2000.0, 1.0));
    /// assert!(tf.with_mean_speed(-1.0).is_err());
    /// ```
    pub fn with_mean_speed(mut self, mean_speed: f64) -> Result<Self> {
        require_positive("mean_speed", mean_speed)?;
        self.mean_speed = mean_speed;
        Ok(self)
    }

    /// The same transfer with another contact filter.
    pub fn with_filter(mut self, filter: ContactFilter) -> Self {
        self.filter = filter;
        self
    }

    /// The grid step in ln f that resolves the receptances' features
    /// (docs/model.md, "Evaluation"): a modelled track's smallest loss
    /// factor eta of rail, pad and ballast (raised to 1e-4) over 16; a
    /// measured receptance's (rail or wheel) smallest ln-spacing of its
    /// frequencies over 2; at most 1/400 (0.25 % in frequency).
    ///
    /// # Example
    /// The example track (rail loss factor 0.02): 0.02 / 16 = 1/800.
    /// ```
    /// use corrugation::pass::filter::ContactFilter;
    /// use corrugation::pass::receptance::*;
    /// let rail = RailReceptance::Track { track: corrugation::track::Track::example(), position: BayPosition::At(0.3) };
    /// let tf = ReceptanceTransfer::new(1e-7, 1.25e9, 22.0, ContactFilter::None,
    ///     WheelReceptance::Rigid { mass: 350.0 }, rail).unwrap();
    /// assert!((tf.grid_step() - 1.0 / 800.0).abs() < 1e-15);
    /// ```
    pub fn grid_step(&self) -> f64 {
        let spacing = measured_step;
        let mut step: f64 = 1.0 / 400.0;
        match &self.rail {
            RailReceptance::Track { track, .. } => {
                let eta = track
                    .rail_loss_factor
                    .min(track.support.pad_loss_factor)
                    .min(track.support.ballast_loss_factor)
                    .max(1e-4);
                step = step.min(eta / 16.0);
            }
            RailReceptance::Measured(m) => step = step.min(spacing(m)),
            RailReceptance::Lumped(_) => {}
        }
        if let WheelReceptance::Measured(m) = &self.wheel {
            step = step.min(spacing(m));
        }
        step
    }

    /// Tabulates a modelled track's G_r on [f_lo, f_hi] (Hz, 0 < f_lo <
    /// f_hi) at `step` in ln f (nodes computed in parallel), to be
    /// interpolated by local cubics; checks the table against direct
    /// values at the midpoints of every 8th interval. Measured and lumped
    /// receptances are left direct (cheap). Returns the tabulation's
    /// record (`None` where nothing was tabulated).
    pub fn tabulate(&mut self, f_lo: f64, f_hi: f64, step: f64) -> Result<Option<Tabulation>> {
        use crate::numeric::par;
        if !matches!(self.rail, RailReceptance::Track { .. }) {
            return Ok(None);
        }
        require_positive("f_lo", f_lo)?;
        require_positive("step", step)?;
        if !(f_hi > f_lo && f_hi.is_finite()) {
            return Err(Error::invalid(
                "f_hi",
                f_hi,
                format!("must exceed f_lo = {f_lo}"),
            ));
        }
        let n = (((f_hi / f_lo).ln() / step).ceil() as usize).max(3) + 1;
        // Widen by a node on each side so that every point of [f_lo, f_hi]
        // has four neighbours.
        let ln_f0 = f_lo.ln() - step;
        let n = n + 2;
        let rail = &self.rail;
        let values: Vec<Complex64> =
            par::try_map(n, &|j| rail.at((ln_f0 + step * j as f64).exp()))?;
        let table = Table {
            ln_f0,
            step,
            values,
        };
        let mut worst: f64 = 0.0;
        for j in (1..n - 2).step_by(8) {
            let f = (ln_f0 + step * (j as f64 + 0.5)).exp();
            let direct = rail.at(f)?;
            let interp = table.at(f).expect("inside the table");
            worst = worst.max((interp - direct).norm() / direct.norm());
        }
        self.table = Some(table);
        Ok(Some(Tabulation {
            band_hz: (f_lo, f_hi),
            step,
            points: n,
            interpolation_error: worst,
        }))
    }

    /// G_r at `frequency_hz`: the table where it covers the frequency,
    /// else direct. NaN where a measured receptance has no value.
    fn rail_at(&self, frequency_hz: f64) -> Complex64 {
        if let Some(v) = self.table.as_ref().and_then(|t| t.at(frequency_hz)) {
            return v;
        }
        self.rail
            .at(frequency_hz)
            .unwrap_or(Complex64::new(f64::NAN, f64::NAN))
    }

    /// 1 / (1 + k_c (G_w + G_r)(i w')) at the wheel's angular frequency
    /// w' = a w (rad/s): the contact compression per unit profile height
    /// (1 - D of eq 8). With a rigid wheel it is formed as
    /// m_w w'^2 / (m_w w'^2 (1 + k_c G_r) - k_c), finite down to w' = 0
    /// (where it is 0: A(0) = 1). NaN where a measured receptance has no
    /// value.
    pub fn compression(&self, wheel_omega: f64) -> Complex64 {
        let w = wheel_omega.abs();
        let f = w / std::f64::consts::TAU;
        let kc = self.contact_stiffness;
        match &self.wheel {
            WheelReceptance::Rigid { mass } => {
                if w == 0.0 {
                    return Complex64::new(0.0, 0.0);
                }
                let mw2 = mass * w * w;
                let g_r = self.rail_at(f);
                Complex64::new(mw2, 0.0) / (mw2 * (1.0 + kc * g_r) - kc)
            }
            WheelReceptance::Measured(m) => {
                let g_w = m.at(f).unwrap_or(Complex64::new(f64::NAN, f64::NAN));
                1.0 / (1.0 + kc * (g_w + self.rail_at(f)))
            }
        }
    }

    /// The increment w = A(i omega; a) - 1 = K_b H(omega / V)^2 / (1 + k_c
    /// G(i a omega)); `omega` the angular frequency at mean speed, rad/s.
    pub fn increment_at(&self, omega: f64, speed_ratio: f64) -> Complex64 {
        let h = self.filter.gain(omega / self.mean_speed);
        self.compression(speed_ratio * omega) * (self.wear_gain * h * h)
    }

    /// ln|A(i omega; a)| = 0.5 log1p(2 Re w + |w|^2) of the increment
    /// ([`ReceptanceTransfer::increment_at`]).
    ///
    /// # Example
    /// A rigid wheel (350 kg) on a rigid rail (G_r = 0, a stiff one-layer
    /// chain) is a free mass on the contact spring: A = 1 + K_b w^2 / (w^2 -
    /// k_c / m_w), here at 1.1 times the contact resonance.
    /// ```
    /// use corrugation::pass::filter::ContactFilter;
    /// use corrugation::pass::receptance::{RailReceptance, ReceptanceTransfer, WheelReceptance};
    /// use corrugation::physical::Layer;
    /// let (kb, kc, m) = (1e-7, 1.25e9, 350.0);
    /// let stiff = RailReceptance::Lumped(vec![Layer { mass: 1e-9, stiffness: 1e30 }]);
    /// let tf = ReceptanceTransfer::new(kb, kc, 22.0, ContactFilter::None,
    ///     WheelReceptance::Rigid { mass: m }, stiff).unwrap();
    /// let w = 1.1 * (kc / m).sqrt();
    /// let by_hand = (kb * w * w / (w * w - kc / m)).ln_1p();
    /// assert!((tf.log_gain(w, 1.0) / by_hand - 1.0).abs() < 1e-12);
    /// ```
    pub fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        self.log_gain_at(omega)(speed_ratio)
    }

    /// a -> ln|A(i omega; a)| at one `omega` (rad/s): K_b H(omega / V)^2
    /// formed once (the filter depends on the wavelength, not on the speed
    /// ratio), the same values as [`ReceptanceTransfer::log_gain`] bit for
    /// bit.
    ///
    /// # Example
    /// ```
    /// use corrugation::pass::filter::ContactFilter;
    /// use corrugation::pass::receptance::*;
    /// let rail = RailReceptance::Track { track: corrugation::track::Track::example(), position: BayPosition::At(0.3) };
    /// let tf = ReceptanceTransfer::new(1e-7, 1.25e9, 22.0, ContactFilter::Hertz { semi_axis: 0.006 },
    ///     WheelReceptance::Rigid { mass: 350.0 }, rail).unwrap();
    /// let at = tf.log_gain_at(6000.0);
    /// assert_eq!(at(0.97), tf.log_gain(6000.0, 0.97));
    /// ```
    pub fn log_gain_at(&self, omega: f64) -> impl Fn(f64) -> f64 + '_ {
        let h = self.filter.gain(omega / self.mean_speed);
        let scale = self.wear_gain * h * h;
        move |speed_ratio| self.scaled_log_gain(speed_ratio * omega, scale)
    }

    /// ln|1 + s C(i w')| with C the compression at the wheel's angular
    /// frequency w' ([`ReceptanceTransfer::compression`]) and s = K_b H^2.
    /// With a rigid wheel C = a / d, a = m_w w'^2 real and
    /// d = m_w w'^2 (1 + k_c G_r) - k_c, so 2 Re(s C) + |s C|^2 =
    /// s a (2 Re d + s a) / |d|^2: one real division, no complex one.
    fn scaled_log_gain(&self, wheel_omega: f64, scale: f64) -> f64 {
        match &self.wheel {
            WheelReceptance::Rigid { mass } => {
                let w = wheel_omega.abs();
                if w == 0.0 {
                    return 0.0;
                }
                let kc = self.contact_stiffness;
                let mw2 = mass * w * w;
                let g_r = self.rail_at(w / std::f64::consts::TAU);
                let d = Complex64::new(mw2 * (1.0 + kc * g_r.re) - kc, mw2 * (kc * g_r.im));
                let sa = scale * mw2;
                0.5 * ln_1p_small(sa * (2.0 * d.re + sa) / d.norm_sqr())
            }
            WheelReceptance::Measured(_) => log_abs_one_plus(self.compression(wheel_omega) * scale),
        }
    }
}

/// The ln-f step that resolves a measured receptance: the smallest
/// ln-spacing of its (positive) frequencies over 2
/// ([`ReceptanceTransfer::grid_step`]).
pub fn measured_step(m: &MeasuredReceptance) -> f64 {
    m.frequencies()
        .windows(2)
        .filter(|w| w[0] > 0.0)
        .map(|w| (w[1] / w[0]).ln() / 2.0)
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::{ModalModel, Mode};
    use crate::pass::PassTransfer;
    use crate::pass::transfer::linear_grid;
    use crate::physical::lumped::chain_modes;
    use std::f64::consts::TAU;

    /// An undamped lumped chain both ways: the modal PassTransfer of its
    /// modes and the receptance form with G computed directly from the
    /// chain. Equal to 1e-12 of max |A - 1| over 1 Hz to 8 kHz, away
    /// (1e-3 relative) from the modes.
    #[test]
    fn lumped_chain_gives_the_same_a_both_ways() {
        for layers in [
            vec![Layer {
                mass: 50.0,
                stiffness: 5e10,
            }],
            vec![
                Layer {
                    mass: 60.0,
                    stiffness: 3.5e8,
                },
                Layer {
                    mass: 140.0,
                    stiffness: 5e7,
                },
            ],
            vec![
                Layer {
                    mass: 30.0,
                    stiffness: 1e9,
                },
                Layer {
                    mass: 120.0,
                    stiffness: 2e8,
                },
                Layer {
                    mass: 400.0,
                    stiffness: 8e7,
                },
            ],
        ] {
            assert_same_a_both_ways(&layers);
        }
    }

    /// The check of `lumped_chain_gives_the_same_a_both_ways` on one chain
    /// (wheel 350 kg, k_c = 1.25e9 N/m, K_b = 1e-5, V = 22 m/s): the modal
    /// A of its undamped modes against the receptance A, over 1 Hz to 8 kHz
    /// and a = 0.9, 1, 1.1, away (1e-3 relative) from the modes; A(0) = 1.
    fn assert_same_a_both_ways(layers: &[Layer]) {
        let (mw, kc, kb) = (350.0, 1.25e9, 1e-5);
        let modes = chain_modes(mw, kc, layers).unwrap();
        let modal = PassTransfer::new(&undamped_modal_model(kc, kb, &modes));
        let rec = ReceptanceTransfer::new(
            kb,
            kc,
            22.0,
            ContactFilter::None,
            WheelReceptance::Rigid { mass: mw },
            RailReceptance::Lumped(layers.to_vec()),
        )
        .unwrap();
        let (mut max_w, mut max_err): (f64, f64) = (0.0, 0.0);
        for f in linear_grid(1.0, 8000.0, 7993) {
            for a in [0.9, 1.0, 1.1] {
                // Within 1e-3 of a mode the comparison measures the
                // eigen-solver's error in w_i (~1e-16 relative) times the
                // 1 / detuning of the resonance, not the two forms.
                if modes
                    .iter()
                    .any(|m| (TAU * a * f / m.angular_frequency - 1.0).abs() < 1e-3)
                {
                    continue;
                }
                let m = modal.increment_at(TAU * f, a);
                let r = rec.increment_at(TAU * f, a);
                max_w = max_w.max(m.norm());
                max_err = max_err.max((m - r).norm());
            }
        }
        assert!(
            max_err <= 1e-12 * max_w,
            "{} layers: {max_err:e} vs max |A-1| {max_w:e}",
            layers.len()
        );
        // A(0) = 1 both ways (the free wheel carries no static force).
        assert_eq!(rec.increment_at(0.0, 1.0), Complex64::new(0.0, 0.0));
    }

    /// The modal model (V = 22 m/s, k_c in N/m, K_b) of the chain's lumped
    /// modes, undamped (zeta_i = 0), f_i = w_i / 2 pi.
    fn undamped_modal_model(kc: f64, kb: f64, modes: &[crate::physical::LumpedMode]) -> ModalModel {
        ModalModel {
            name: None,
            mean_speed: 22.0,
            contact_stiffness: kc,
            wheel_load: None,
            wear_gain: kb,
            wear_acceleration: 1.0,
            contact_filter: None,
            contact_semi_axis: None,
            fit_band_hz: None,
            fit_error: None,
            fit_sections: Vec::new(),
            modes: modes
                .iter()
                .map(|m| Mode {
                    frequency_hz: m.angular_frequency / TAU,
                    damping_ratio: 0.0,
                    modal_mass: m.modal_mass,
                    wheel_participation: m.wheel_participation,
                })
                .collect(),
        }
    }

    /// The table interpolates the example track's midspan receptance to
    /// better than 1e-4 (its loss factors, rail 0.02, at a step of 1/800 in
    /// ln f), and the transfer agrees with the direct one to the same order.
    #[test]
    fn tabulated_track_matches_direct() {
        let track = Track::example();
        let rail = RailReceptance::Track {
            track,
            position: BayPosition::At(0.3),
        };
        let direct = ReceptanceTransfer::new(
            1e-7,
            1.25e9,
            22.0,
            ContactFilter::None,
            WheelReceptance::Rigid { mass: 350.0 },
            rail,
        )
        .unwrap();
        let mut tab = direct.clone();
        let t = tab.tabulate(50.0, 3000.0, 1.0 / 800.0).unwrap().unwrap();
        assert!(t.interpolation_error < 1e-4, "{}", t.interpolation_error);
        for f in [55.0, 317.0, 1009.0, 1080.0, 2999.0] {
            let (d, v) = (direct.log_gain(TAU * f, 1.0), tab.log_gain(TAU * f, 1.0));
            assert!((d - v).abs() < 1e-4 * d.abs().max(1e-8), "{f}: {d} {v}");
        }
    }

    /// The series ln(1 + z) agrees with `ln_1p` to 2 ulp over |z| < 1e-4
    /// and both sides of the switch, and the rigid wheel's one-division
    /// ln|A| with log|1 + w| of the complex increment to 1e-13 relative.
    #[test]
    fn fast_log_gain_agrees_with_the_complex_form() {
        for k in -400..=400 {
            let z = 1.2e-4 * k as f64 / 400.0;
            let (a, b) = (ln_1p_small(z), z.ln_1p());
            assert!((a - b).abs() <= 4.5e-16 * b.abs(), "{z}: {a} {b}");
        }
        let rail = RailReceptance::Track {
            track: Track::example(),
            position: BayPosition::At(0.3),
        };
        let tf = ReceptanceTransfer::new(
            1e-7,
            1.25e9,
            22.0,
            ContactFilter::Hertz { semi_axis: 0.006 },
            WheelReceptance::Rigid { mass: 350.0 },
            rail,
        )
        .unwrap();
        for f in [0.5, 20.0, 281.7, 1067.0, 1900.0, 2999.0] {
            for a in [0.6, 1.0, 1.4] {
                let w = tf.increment_at(TAU * f, a);
                let complex = 0.5 * (2.0 * w.re + w.norm_sqr()).ln_1p();
                let fast = tf.log_gain(TAU * f, a);
                assert!(
                    (fast - complex).abs() <= 1e-13 * complex.abs(),
                    "{f} {a}: {fast} {complex}"
                );
            }
        }
    }

    /// The bay average by one Gauss panel agrees with two to 1e-6 relative
    /// and with a 400-point midpoint rule over the bay (error O(1/N^2) ~
    /// 1e-5) to 1e-4, and lies between the sleeper and midspan values at
    /// low frequency.
    #[test]
    fn bay_average_converges() {
        let track = Track::example();
        let avg = RailReceptance::Track {
            track,
            position: BayPosition::Average,
        };
        for f in [20.0, 300.0, 1000.0, 1080.0, 2000.0, 3000.0] {
            let g1 = avg.at(f).unwrap();
            let g2 = bay_average(&track, f, 2);
            assert!((g1 - g2).norm() < 1e-6 * g2.norm(), "{f}: {g1} {g2}");
            let mid: Complex64 = (0..400)
                .map(|j| track.receptance(0.6 * (j as f64 + 0.5) / 400.0, 0.0, f))
                .sum::<Complex64>()
                / 400.0;
            assert!((g1 - mid).norm() < 1e-4 * mid.norm(), "{f}: {g1} {mid}");
        }
        let (s, m) = (
            track.receptance(0.0, 0.0, 20.0).re,
            track.receptance(0.3, 0.0, 20.0).re,
        );
        let a = avg.at(20.0).unwrap().re;
        assert!(a > s && a < m, "{s} {a} {m}");
    }
}
