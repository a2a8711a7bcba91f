//! Figure 14: where the linear model ends (docs/model.md, "The nonlinear
//! pass"). Not one of the paper's figures: the paper names its own
//! limitation ("limited to small amplitude corrugation growth"), and these
//! figures measure it on Table 1 and on a lumped ballasted track.
//!
//! **14a, growth against amplitude.** A sine z = a sin(k x) at the growth
//! peak's wavelength (k = 2 pi / lambda_peak) is passed once at the mean
//! speed, by the linear law and by the Hertz law ([`NonlinearPass`], real
//! passes, F = 1). The growth of one pass is measured on a window of whole
//! wavelengths at the end of the profile, after a lead-in in which the
//! start-up transient of the modes (at rest at x = 0) has decayed:
//!
//! ```text
//! Z = sum_j z_j e^{-i k x_j},  C = sum_j (z'_j - z_j) e^{-i k x_j}   (j in the window)
//! G = |1 + C / Z| - 1 = (2 Re w + |w|^2) / (|1 + w| + 1),   w = C / Z
//! ```
//!
//! (the growth of the amplitude of the fundamental per pass; the steady wear
//! of the Hertz pass is not in z'). For the linear law G is |A(i w; 1)| - 1
//! of eq (8) (tested). The amplitude at which the Hertz G differs from the
//! linear one by 10 % is found by bisection in ln a and put beside the
//! linear limit Z_lim ([`crate::growth::linear_limit_amplitude`]).
//!
//! **14c, on a realistic track.** The sweep of 14a on [`lumped_track`]
//! (the example 60E1 track's rail, pads, sleepers and ballast lumped
//! under the wheel) beside Table 1's, each growth over its closed form, and
//! each site's 10 % amplitude beside its own linear limit. (The Hertz pass
//! also runs on the fitted D(s) of a `[track]` table now,
//! [`NonlinearPass::on_track`]; this figure keeps the lumped stand-in,
//! whose CSVs are unchanged, until it is redone on the track.)
//!
//! **14b, a long run.** A random one-third-octave roughness of ~0.03 um
//! rms, many accelerated passes (F = 1000, as figs 2-7) at constant speed,
//! by both laws: the amplitude of the largest spectral line in the window
//! (250-350 Hz at mean speed, and over the whole band) after each pass.

use crate::numeric::par;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};
use crate::growth::{GrowthOptions, growth_rate, linear_limit_amplitude};
use crate::nonlinear::{ContactLaw, NonlinearPass};
use crate::pass::PassTransfer;
use crate::physical::lumped::{Layer, chain_modes};
use crate::physical::{PhysicalParameters, RailLayer};
use crate::profile::{self, Grid, RoughnessBand};
use crate::spectrum::{SpectrumAnalyser, SpectrumBin};
use crate::speed::SpeedDistribution;
use crate::track::Track;

use super::profile_figures::{ACCELERATION, PEAK_BAND};
use super::{Claim, PaperRun, PaperSettings};

/// The relative difference of the Hertz and the linear growth per pass at
/// which the linear model is said to end.
pub const DIFFERENCE_LIMIT: f64 = 0.1;

/// The amplitudes of fig 14a: 1e-9 m to 1e-4 m.
pub const AMPLITUDE_RANGE: (f64, f64) = (1e-9, 1e-4);

/// Grid of the sine passes of fig 14a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinePlan {
    /// Grid points per wavelength (dx = lambda / this).
    pub per_wavelength: usize,
    /// Whole wavelengths before the window (the lead-in).
    pub lead_in_wavelengths: usize,
    /// Whole wavelengths in the window.
    pub window_wavelengths: usize,
}

impl SinePlan {
    /// The plan of a run: 96 points per wavelength, a 600-wavelength
    /// (44.7 m at 74.5 mm) lead-in in which the start-up transient (decay
    /// length V / (zeta w) = 5.6 m on Table 1) falls to 3e-4, and a
    /// 107-wavelength window (one beat period of the 301 Hz mode against the
    /// 298 Hz forcing); quick: 48 points per wavelength, the same lengths.
    ///
    /// # Example
    ///
    /// 707 wavelengths of 96 points, 67,872 grid points in all.
    ///
    /// ```
    /// use corrugation::paper::PaperSettings;
    /// use corrugation::paper::limit_figures::SinePlan;
    /// let p = SinePlan::of(&PaperSettings::default());
    /// let points = (p.lead_in_wavelengths + p.window_wavelengths) * p.per_wavelength;
    /// assert_eq!(points, 67_872);
    /// let quick = PaperSettings { quick: true, ..PaperSettings::default() };
    /// assert_eq!(SinePlan::of(&quick).per_wavelength, 48);
    /// ```
    pub fn of(s: &PaperSettings) -> Self {
        SinePlan {
            per_wavelength: if s.quick { 48 } else { 96 },
            lead_in_wavelengths: 600,
            window_wavelengths: 107,
        }
    }
}

/// One pass over a sine, measured (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineGrowth {
    /// G = |1 + C / Z| - 1 per pass.
    pub growth: f64,
    /// max P / P0 of the pass.
    pub max_force_ratio: f64,
    /// Share of the grid points with P = 0.
    pub contact_loss_fraction: f64,
}

/// The passes of fig 14a: one site, one wavelength, one grid.
#[derive(Debug, Clone)]
pub struct SinePasses {
    pass: NonlinearPass,
    wavelength: f64,
    points: usize,
    window: usize,
    /// e^{-i k x_j} over the window (exact in turns).
    phase: Vec<Complex64>,
}

impl SinePasses {
    /// The passes of `params` over a sine of `wavelength` (m) on `plan`.
    ///
    /// # Example
    ///
    /// Table 1 at its growth peak (74.51 mm) on a coarse grid (24 points
    /// per wavelength, the plan's lengths): the linear pass grows a 1 nm
    /// sine by eq (8)'s |A| - 1 = 2.3194e-5 per real pass (to 3 % at this
    /// grid), and the Hertz pass by the same to 1e-3 of it (the difference
    /// is of first order in the amplitude, ~1e-5 at 1 nm).
    ///
    /// ```
    /// use corrugation::nonlinear::ContactLaw;
    /// use corrugation::paper::limit_figures::{SinePasses, SinePlan};
    /// use corrugation::physical::PhysicalParameters;
    /// let plan = SinePlan { per_wavelength: 24, lead_in_wavelengths: 600, window_wavelengths: 107 };
    /// let passes = SinePasses::new(&PhysicalParameters::table1(), 0.07451, plan)?;
    /// let lin = passes.growth(1e-9, ContactLaw::Linear)?;
    /// let hz = passes.growth(1e-9, ContactLaw::Hertz)?;
    /// assert!((lin.growth / 2.3194e-5 - 1.0).abs() < 0.03, "{}", lin.growth);
    /// assert!((hz.growth / lin.growth - 1.0).abs() < 1e-3);
    /// assert_eq!(hz.contact_loss_fraction, 0.0);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn new(params: &PhysicalParameters, wavelength: f64, plan: SinePlan) -> Result<Self> {
        let dx = wavelength / plan.per_wavelength as f64;
        let pass = NonlinearPass::new(params, dx)?;
        let window = plan.window_wavelengths * plan.per_wavelength;
        let points = plan.lead_in_wavelengths * plan.per_wavelength + window;
        let phase = (points - window..points)
            .map(|j| {
                let turns = (j % plan.per_wavelength) as f64 / plan.per_wavelength as f64;
                Complex64::from_polar(1.0, -std::f64::consts::TAU * turns)
            })
            .collect();
        Ok(SinePasses {
            pass,
            wavelength,
            points,
            window,
            phase,
        })
    }

    /// The nonlinear pass (its model is the linear model of the site).
    pub fn pass(&self) -> &NonlinearPass {
        &self.pass
    }

    fn project(&self, v: impl Iterator<Item = f64>) -> Complex64 {
        v.skip(self.points - self.window)
            .zip(&self.phase)
            .map(|(x, p)| x * p)
            .sum()
    }

    /// One pass over a sine of amplitude `amplitude` (m) at speed ratio 1
    /// with `law`: its growth per pass (module docs).
    pub fn growth(&self, amplitude: f64, law: ContactLaw) -> Result<SineGrowth> {
        let grid = Grid {
            dx: self.pass.dx(),
            points: self.points,
        };
        let z = profile::sine(grid, amplitude, self.wavelength)?;
        let out = self.pass.run_pass(1.0, &z, law)?;
        let before = self.project(z.iter().copied());
        let change = self.project(out.profile.iter().zip(&z).map(|(a, b)| a - b));
        Ok(SineGrowth {
            growth: growth_of(change / before),
            max_force_ratio: out.max_force_ratio,
            contact_loss_fraction: out.contact_loss_fraction,
        })
    }
}

/// |1 + w| - 1 without cancellation: (2 Re w + |w|^2) / (|1 + w| + 1).
///
/// # Example
///
/// w = 3e-9 + 4e-9 i: |1 + w| - 1 = 3e-9 + |w|^2 / 2 - ... = 3.000000008e-9
/// to 1e-17 (a direct hypot would keep only about 8 digits).
///
/// ```
/// use corrugation::paper::limit_figures::growth_of;
/// use num_complex::Complex64;
/// let g = growth_of(Complex64::new(3e-9, 4e-9));
/// assert!((g - 3.000000008e-9).abs() < 1e-17, "{g}");
/// ```
pub fn growth_of(w: Complex64) -> f64 {
    (2.0 * w.re + w.norm_sqr()) / ((1.0 + w).norm() + 1.0)
}

/// Fig 14a's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSweep {
    /// The sine's wavelength (the constant-speed growth peak's), m.
    pub wavelength_m: f64,
    /// The growth peak's frequency at mean speed, Hz.
    pub frequency_hz: f64,
    /// The amplitudes a, m (log-spaced).
    pub amplitudes: Vec<f64>,
    /// The linear law's G at each amplitude.
    pub linear: Vec<SineGrowth>,
    /// The Hertz law's G at each amplitude.
    pub hertz: Vec<SineGrowth>,
    /// |A(i w; 1)| - 1 of eq (8), the closed form of the linear G.
    pub closed_form: f64,
    /// The linear limit Z_lim at constant speed, m.
    pub linear_limit_m: f64,
    /// The amplitude at which |G_hertz / G_linear - 1| first reaches
    /// [`DIFFERENCE_LIMIT`] (bisection in ln a to 1e-3), m; `None` if it
    /// never does in the range.
    pub ten_percent_m: Option<f64>,
    /// The smallest amplitude of the sweep at which the Hertz pass loses
    /// contact somewhere in its window, m.
    pub first_contact_loss_m: Option<f64>,
}

/// Fig 14a's numbers on `params` with `count` amplitudes over
/// [`AMPLITUDE_RANGE`].
///
/// # Example
///
/// Table 1 on a coarse grid (16 points per wavelength) with the two ends
/// of the range: the growth peak at 74.51 mm (298.2 Hz), the linear limit
/// amplitude 0.319 um (P0 / (k_c |1 - D|) at the peak), and the 10 %
/// amplitude of the same order (between 0.2 and 5 times it).
///
/// ```
/// use corrugation::paper::limit_figures::{SinePlan, amplitude_sweep};
/// use corrugation::physical::PhysicalParameters;
/// let plan = SinePlan { per_wavelength: 16, lead_in_wavelengths: 600, window_wavelengths: 107 };
/// let sw = amplitude_sweep(&PhysicalParameters::table1(), plan, 2)?;
/// assert!((sw.wavelength_m - 0.07451).abs() < 1e-4, "{}", sw.wavelength_m);
/// assert!((sw.linear_limit_m / 0.319e-6 - 1.0).abs() < 2e-3, "{}", sw.linear_limit_m);
/// let r = sw.ten_percent_m.unwrap() / sw.linear_limit_m;
/// assert!((0.2..5.0).contains(&r), "{r}");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn amplitude_sweep(
    params: &PhysicalParameters,
    plan: SinePlan,
    count: usize,
) -> Result<AmplitudeSweep> {
    if count < 2 {
        return Err(Error::invalid("count", count, "need at least 2 amplitudes"));
    }
    let model = crate::physical::derive(params)?.model;
    let peak = growth_rate(
        &model,
        &SpeedDistribution::Constant,
        &GrowthOptions::default(),
    )?;
    let omega = std::f64::consts::TAU * peak.peak_frequency_hz;
    let limit = linear_limit_amplitude(&model, &SpeedDistribution::Constant, omega)?;
    let linear_limit_m = limit.amplitude_m.ok_or_else(|| Error::Accuracy {
        reason: limit.reason.unwrap_or_default(),
    })?;
    let closed_form = growth_of(PassTransfer::new(&model).increment_at(omega, 1.0));
    let passes = SinePasses::new(params, peak.peak_wavelength_m, plan)?;
    let (lo, hi) = (AMPLITUDE_RANGE.0.ln(), AMPLITUDE_RANGE.1.ln());
    let amplitudes: Vec<f64> = (0..count)
        .map(|k| (lo + (hi - lo) * k as f64 / (count - 1) as f64).exp())
        .collect();
    // Every amplitude's two passes are independent: in parallel.
    let (linear, hertz): (Vec<SineGrowth>, Vec<SineGrowth>) =
        par::try_map::<_, Error>(amplitudes.len(), &|i| {
            let a = amplitudes[i];
            Ok((
                passes.growth(a, ContactLaw::Linear)?,
                passes.growth(a, ContactLaw::Hertz)?,
            ))
        })?
        .into_iter()
        .unzip();
    let rel = |h: f64, l: f64| (h / l - 1.0).abs();
    let ten_percent_m =
        match (0..count).find(|&k| rel(hertz[k].growth, linear[k].growth) >= DIFFERENCE_LIMIT) {
            None => None,
            Some(0) => Some(amplitudes[0]),
            Some(k) => {
                let g = linear[k].growth;
                let (mut a, mut b) = (amplitudes[k - 1].ln(), amplitudes[k].ln());
                while b - a > 1e-3 {
                    let m = 0.5 * (a + b);
                    let h = passes.growth(m.exp(), ContactLaw::Hertz)?.growth;
                    if rel(h, g) >= DIFFERENCE_LIMIT {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                Some((0.5 * (a + b)).exp())
            }
        };
    let first_contact_loss_m = amplitudes
        .iter()
        .zip(&hertz)
        .find(|(_, h)| h.contact_loss_fraction > 0.0)
        .map(|(&a, _)| a);
    Ok(AmplitudeSweep {
        wavelength_m: peak.peak_wavelength_m,
        frequency_hz: peak.peak_frequency_hz,
        amplitudes,
        linear,
        hertz,
        closed_form,
        linear_limit_m,
        ten_percent_m,
        first_contact_loss_m,
    })
}

/// A realistic track for the Hertz pass: the rail, pads, sleepers and
/// ballast of the example track ([`Track::example`]: a 60E1-like rail,
/// EI = 6.4e6 N m^2 and 60 kg/m, on 0.6 m bays, pads of 3.5e8 N/m and loss
/// factor 0.25, 140 kg per rail seat, ballast 5e7 N/m and loss factor 1)
/// lumped under the wheel as two [`RailLayer`]s, with Table 1's wheel,
/// contact and wear. The lumping is the Winkler beam's: the pads spread
/// over the bay (s = k_pad / L, N/m^2) carry an infinite Euler beam whose
/// point stiffness is K = 8 EI beta^3 = s l_e with beta = (s / (4 EI))^(1/4)
/// and l_e = 2 / beta (0.915 m here); its receptance below the rail-on-pad
/// resonance w0 = sqrt(s / m') is (1 + (3/4) w^2 / w0^2) / K, which a mass
/// M on K matches with M = (3/4) m' l_e. So the rail layer is M = 41.2 kg on
/// K = 5.34e8 N/m. At low frequency the sleepers move with the rail over
/// the longer length l_s = 2 / beta_s of the beam on the pads and ballast
/// in series (s_s = 1 / (L / k_pad + L / k_ballast), beta_s = (s_s /
/// (4 EI))^(1/4)): the second layer is (l_s / L) 140 kg of sleepers on the
/// ballast spring that makes the chain's static stiffness the beam's,
/// 1 / K_b = 1 / (s_s l_s) - 1 / K (so that 1 / K + 1 / K_b = 1 / (s_s
/// l_s); 1.12e8 N/m, within 9 % of the track module's Timoshenko rail on
/// discrete supports, tested). The modes (66 Hz, the track with the wheel
/// on the ballast; 242 Hz, the wheel on the pads; 1.08 kHz, the rail
/// between contact and pads, where the track's receptance has its
/// pinned-pinned peak) are where a ballasted track has them, not Table 1's
/// stiff 5.1 kHz rail; the growth peak is at 1.12 kHz (19.8 mm at
/// 22.2 m/s), a typical short-pitch corrugation wavelength.
///
/// Damping by modal strain energy: zeta_i = (1/2) sum_s eta_s U_s,i /
/// sum_s U_s,i over the springs s (contact eta = 0, as the track example
/// leaves the contact undamped; pads 0.25; ballast 1.0), U_s,i the strain
/// energy of spring s in mode i's shape; the wheel-dominated mode's zeta
/// is the contact damping ratio, the others the rail's
/// `mode_damping_ratios`.
///
/// # Example
///
/// Rail layer 41.19 kg on 5.340e8 N/m; the contact mode is damped by the
/// pads and ballast far more than Table 1's 0.0021.
///
/// ```
/// use corrugation::paper::limit_figures::lumped_track;
/// let p = lumped_track()?;
/// let rail = p.rail.layers[0];
/// assert!((rail.mass / 41.19 - 1.0).abs() < 1e-3, "{}", rail.mass);
/// assert!((rail.stiffness / 5.340e8 - 1.0).abs() < 1e-3, "{}", rail.stiffness);
/// assert!(p.contact_damping_ratio > 0.01);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn lumped_track() -> Result<PhysicalParameters> {
    let track = Track::example();
    let (sup, l) = (track.support, track.sleeper_spacing);
    let ei = track.rail.bending_stiffness;
    let s = sup.pad_stiffness / l;
    let le = 2.0 / (s / (4.0 * ei)).powf(0.25);
    let ss = 1.0 / (l / sup.pad_stiffness + l / sup.ballast_stiffness);
    let ls = 2.0 / (ss / (4.0 * ei)).powf(0.25);
    let rail_k = s * le;
    let mut p = PhysicalParameters::table1();
    p.name = Some("lumped 60E1 track".into());
    let layers = vec![
        RailLayer {
            mass: 0.75 * track.rail.mass_per_length * le,
            stiffness: rail_k,
        },
        RailLayer {
            mass: ls / l * sup.sleeper_mass,
            stiffness: 1.0 / (1.0 / (ss * ls) - 1.0 / rail_k),
        },
    ];
    let k_c = p.contact_at(p.wheel_load)?.contact_stiffness;
    let chain: Vec<Layer> = layers
        .iter()
        .map(|r| Layer {
            mass: r.mass,
            stiffness: r.stiffness,
        })
        .collect();
    let modes = chain_modes(p.wheel_mass, k_c, &chain)?;
    let springs = [k_c, chain[0].stiffness, chain[1].stiffness];
    let eta = [0.0, sup.pad_loss_factor, sup.ballast_loss_factor];
    let zeta: Vec<f64> = modes
        .iter()
        .map(|m| strain_energy_damping(&m.shape, &springs, &eta))
        .collect();
    let contact = (0..modes.len())
        .max_by(|&a, &b| {
            modes[a]
                .wheel_energy_fraction
                .total_cmp(&modes[b].wheel_energy_fraction)
        })
        .unwrap_or(0);
    p.contact_damping_ratio = zeta[contact];
    p.rail.mode_damping_ratios = Some(
        zeta.iter()
            .enumerate()
            .filter(|&(i, _)| i != contact)
            .map(|(_, &z)| z)
            .collect(),
    );
    p.rail.layers = layers;
    p.validate()?;
    Ok(p)
}

/// zeta = (1/2) sum_s eta_s k_s d_s^2 / sum_s k_s d_s^2 for a chain shape
/// `shape` (wheel first; spring s joins dof s and s + 1, the last one the
/// ground), d_s the spring's stretch.
fn strain_energy_damping(shape: &[f64], springs: &[f64], eta: &[f64]) -> f64 {
    let (mut lossy, mut total) = (0.0, 0.0);
    for (j, (&k, &e)) in springs.iter().zip(eta).enumerate() {
        let d = shape[j] - shape.get(j + 1).copied().unwrap_or(0.0);
        let u = k * d * d;
        lossy += e * u;
        total += u;
    }
    0.5 * lossy / total
}

/// Grid and passes of the long run of fig 14b, in whole wavelengths of the
/// growth peak (so that the peak is a line of the track's and the
/// window's spectrum: the peak of growth is only about zeta = 0.2 % wide).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongRunPlan {
    /// Grid points per wavelength.
    pub per_wavelength: usize,
    /// Track length in wavelengths.
    pub length_wavelengths: usize,
    /// The window (the end of the track) in wavelengths.
    pub window_wavelengths: usize,
    /// Model passes (F = [`ACCELERATION`] real passes each).
    pub passes: usize,
}

impl LongRunPlan {
    /// 540 wavelengths (40.2 m at 74.5 mm) at 75 points each (0.99 mm),
    /// the last 270 measured, 1,500 passes; quick: 270 wavelengths at 50
    /// points (1.49 mm), the last 135, 1,200 passes.
    ///
    /// # Example
    ///
    /// 40,500 grid points, 1,500 passes.
    ///
    /// ```
    /// use corrugation::paper::PaperSettings;
    /// use corrugation::paper::limit_figures::LongRunPlan;
    /// let p = LongRunPlan::of(&PaperSettings::default());
    /// assert_eq!(p.length_wavelengths * p.per_wavelength, 40_500);
    /// assert_eq!(p.passes, 1500);
    /// ```
    pub fn of(s: &PaperSettings) -> Self {
        if s.quick {
            LongRunPlan {
                per_wavelength: 50,
                length_wavelengths: 270,
                window_wavelengths: 135,
                passes: 1200,
            }
        } else {
            LongRunPlan {
                per_wavelength: 75,
                length_wavelengths: 540,
                window_wavelengths: 270,
                passes: 1500,
            }
        }
    }
}

/// The initial roughness of fig 14b: one-third-octave bands of centre
/// 200 mm / 2^(k/3), k = 0..9 (200 mm to 25 mm), each at -40 dB re 1 um
/// (0.01 um rms; 0.032 um rms in all).
///
/// # Example
///
/// Ten bands, their rms adding in squares to sqrt(10) 0.01 um = 0.0316 um.
///
/// ```
/// use corrugation::paper::limit_figures::initial_bands;
/// let bands = initial_bands();
/// assert_eq!(bands.len(), 10);
/// let ms: f64 = bands.iter().map(|b| 10f64.powf(b.level_db / 10.0)).sum();
/// assert!((ms.sqrt() - 0.0316).abs() < 1e-4);
/// assert!((bands[9].wavelength - 0.025).abs() < 1e-12);
/// ```
pub fn initial_bands() -> Vec<RoughnessBand> {
    (0..10)
        .map(|k| RoughnessBand {
            wavelength: 0.2 * 2f64.powf(-(k as f64) / 3.0),
            level_db: -40.0,
        })
        .collect()
}

/// One law's long run: after each pass (index 0: the initial profile).
#[derive(Debug, Clone, PartialEq)]
pub struct LongRun {
    /// Amplitude of the largest line of the window in [`PEAK_BAND`], m.
    pub peak_amplitude: Vec<f64>,
    /// Its wavelength, m.
    pub peak_wavelength: Vec<f64>,
    /// Wavelength of the largest line of the window at any frequency
    /// above 20 Hz, m.
    pub dominant_wavelength: Vec<f64>,
    /// rms of the window (its mean removed), m.
    pub rms: Vec<f64>,
    /// max P / P0 of each pass (index 0: none, NaN).
    pub max_force_ratio: Vec<f64>,
    /// Share of each pass's grid points with P = 0 (index 0: NaN).
    pub contact_loss_fraction: Vec<f64>,
}

/// The long run of `params` (F = [`ACCELERATION`]) with `law` from the
/// roughness of [`initial_bands`] (seed `seed`) at constant speed, on
/// `plan` in wavelengths of `wavelength` (m).
///
/// # Example
///
/// Ten passes of Table 1 (F = 1000) on 60 wavelengths of 74.51 mm at 20
/// points each: far below the linear limit, the Hertz run follows the
/// linear one to 1e-3 (1.1e-4 here) and the wheel never leaves the rail.
///
/// ```
/// use corrugation::nonlinear::ContactLaw;
/// use corrugation::paper::limit_figures::{LongRunPlan, long_run};
/// use corrugation::physical::PhysicalParameters;
/// let plan = LongRunPlan { per_wavelength: 20, length_wavelengths: 60, window_wavelengths: 30, passes: 10 };
/// let p = PhysicalParameters::table1();
/// let lin = long_run(&p, 0.07451, plan, ContactLaw::Linear, 7)?;
/// let hz = long_run(&p, 0.07451, plan, ContactLaw::Hertz, 7)?;
/// assert_eq!(hz.peak_amplitude.len(), 11);
/// let rel = hz.peak_amplitude[10] / lin.peak_amplitude[10] - 1.0;
/// assert!(rel.abs() < 1e-3, "{rel}");
/// assert!(hz.max_force_ratio[10] > 1.0 && hz.contact_loss_fraction[10] == 0.0);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn long_run(
    params: &PhysicalParameters,
    wavelength: f64,
    plan: LongRunPlan,
    law: ContactLaw,
    seed: u64,
) -> Result<LongRun> {
    let mut p = params.clone();
    p.wear_acceleration = ACCELERATION;
    let dx = wavelength / plan.per_wavelength as f64;
    let pass = NonlinearPass::new(&p, dx)?;
    let grid = Grid {
        dx,
        points: plan.length_wavelengths * plan.per_wavelength,
    };
    let z = profile::roughness(grid, &initial_bands(), seed)?;
    let window = plan.window_wavelengths * plan.per_wavelength;
    if window >= grid.points {
        return Err(Error::invalid(
            "window_wavelengths",
            plan.window_wavelengths,
            "the window must be shorter than the track",
        ));
    }
    let start = grid.points - window;
    let mut fft = SpectrumAnalyser::new(window, dx, p.mean_speed)?;
    let mut run = LongRun {
        peak_amplitude: Vec::new(),
        peak_wavelength: Vec::new(),
        dominant_wavelength: Vec::new(),
        rms: Vec::new(),
        max_force_ratio: vec![f64::NAN],
        contact_loss_fraction: vec![f64::NAN],
    };
    run.push(window_record(&mut fft, &z[start..], plan)?);
    // The passes on the wavefront (the bits of one pass after another);
    // each block's windows measured by a task of its own while the
    // wavefront goes on, the records kept in block order.
    let speeds = vec![1.0; plan.passes];
    let blocks = plan.passes.div_ceil(crate::nonlinear::LANES);
    let slots: Vec<std::sync::Mutex<Option<Result<Vec<WindowRecord>>>>> =
        (0..blocks).map(|_| std::sync::Mutex::new(None)).collect();
    let mut summaries = Vec::with_capacity(plan.passes);
    let passes = rayon::scope(|scope| {
        let mut k = 0;
        pass.run_passes_observed(&speeds, &z, law, start, |block| {
            summaries.extend(
                block
                    .iter()
                    .map(|o| (o.max_force_ratio, o.contact_loss_fraction)),
            );
            let (slot, mut fft) = (&slots[k], fft.clone());
            k += 1;
            scope.spawn(move |_| {
                let records = block
                    .iter()
                    .map(|o| window_record(&mut fft, &o.tail, plan))
                    .collect();
                *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(records);
            });
            Ok(())
        })
    });
    passes?;
    let mut records = Vec::with_capacity(plan.passes);
    for slot in slots {
        let done = slot.into_inner().unwrap_or_else(|e| e.into_inner());
        records.extend(done.ok_or_else(|| Error::refused("a window was not measured"))??);
    }
    for ((force, loss), r) in summaries.into_iter().zip(records) {
        run.max_force_ratio.push(force);
        run.contact_loss_fraction.push(loss);
        run.push(r);
    }
    Ok(run)
}

/// What [`long_run`] measures on the window of one profile.
struct WindowRecord {
    peak: SpectrumBin,
    dominant: SpectrumBin,
    rms: f64,
}

impl LongRun {
    fn push(&mut self, r: WindowRecord) {
        self.peak_amplitude.push(r.peak.amplitude);
        self.peak_wavelength.push(r.peak.wavelength_m);
        self.dominant_wavelength.push(r.dominant.wavelength_m);
        self.rms.push(r.rms);
    }
}

/// The largest line of the window `w` (m) in [`PEAK_BAND`] and above
/// 20 Hz (one transform), and its rms about its mean (m).
fn window_record(fft: &mut SpectrumAnalyser, w: &[f64], plan: LongRunPlan) -> Result<WindowRecord> {
    let bands = [PEAK_BAND, (20.0, f64::INFINITY)];
    let (Some(peak), Some(dominant)) = (match fft.peaks_in_bands(w, &bands)?[..] {
        [a, b] => (a, b),
        _ => (None, None),
    }) else {
        return Err(Error::invalid(
            "window_wavelengths",
            plan.window_wavelengths,
            "no spectral line of the window in the band",
        ));
    };
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let ms = w.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / w.len() as f64;
    Ok(WindowRecord {
        peak,
        dominant,
        rms: ms.sqrt(),
    })
}

/// ln amplitude per pass over passes [from, to] of `amp` (least squares).
fn slope(amp: &[f64], from: usize, to: usize) -> Result<f64> {
    let x: Vec<f64> = (from..=to).map(|k| k as f64).collect();
    let y: Vec<f64> = amp[from..=to].iter().map(|a| a.ln()).collect();
    crate::spectrum::fit_growth_rate(&x, &y)
}

fn sweep_figure(sw: &AmplitudeSweep, count: usize) -> Figure {
    let mut fig = Figure::new(
        "fig14a_growth_vs_amplitude",
        "Fig 14a: growth per pass of a sine at the growth peak against its amplitude",
        "log10 of the sine's amplitude a / (1 m)",
        "growth of the amplitude per real pass G = |1 + C/Z| - 1",
    );
    let x: Vec<f64> = sw.amplitudes.iter().map(|a| a.log10()).collect();
    let ys = |v: &[SineGrowth]| v.iter().map(|g| g.growth).collect::<Vec<_>>();
    fig.curves.push(Curve::new(
        "linear contact (time-domain pass)",
        x.clone(),
        ys(&sw.linear),
        CurveStyle::Line,
        0,
    ));
    fig.curves.push(Curve::new(
        "Hertz contact (nonlinear pass)",
        x.clone(),
        ys(&sw.hertz),
        CurveStyle::Line,
        1,
    ));
    fig.curves.push(Curve::new(
        "linear limit amplitude (force touches zero)",
        vec![sw.linear_limit_m.log10()],
        vec![sw.closed_form],
        CurveStyle::Points,
        2,
    ));
    if let Some(a) = sw.ten_percent_m {
        fig.curves.push(Curve::new(
            "Hertz 10 % below the linear growth",
            vec![a.log10()],
            vec![(1.0 - DIFFERENCE_LIMIT) * sw.closed_form],
            CurveStyle::Points,
            3,
        ));
    }
    fig.note = Some(format!(
        "table1 model, real passes, constant speed; a sine of {:.2} mm ({:.1} Hz) passed once; growth of its fundamental on a window of whole wavelengths after the start-up transient; {count} amplitudes",
        1e3 * sw.wavelength_m,
        sw.frequency_hz
    ));
    fig.y_from_zero = true;
    fig
}

fn long_run_figure(
    lin: &LongRun,
    hz: &LongRun,
    limit: f64,
    wavelength: f64,
    plan: LongRunPlan,
) -> Result<Figure> {
    let mut fig = Figure::new(
        "fig14b_long_run_amplitude",
        "Fig 14b: a long run from a small roughness, linear against Hertz contact",
        "model pass (F = 1000 real passes each)",
        "amplitude of the 250-350 Hz spectral peak, m",
    );
    let x: Vec<f64> = (0..=plan.passes).map(|k| k as f64).collect();
    let drawn = lin
        .peak_amplitude
        .iter()
        .position(|&a| a > LINEAR_DRAWN_TO)
        .map_or(x.len(), |k| k + 1);
    fig.curves.push(Curve::new(
        "linear contact (to 1 mm)",
        x[..drawn].to_vec(),
        lin.peak_amplitude[..drawn].to_vec(),
        CurveStyle::Line,
        0,
    ));
    fig.curves.push(Curve::new(
        "Hertz contact",
        x.clone(),
        hz.peak_amplitude.clone(),
        CurveStyle::Line,
        1,
    ));
    fig.curves.push(Curve::new(
        "linear limit amplitude",
        vec![0.0, plan.passes as f64],
        vec![limit, limit],
        CurveStyle::Dashed,
        2,
    ));
    let axis = LogAxis::fit(
        lin.peak_amplitude[..drawn]
            .iter()
            .chain(&hz.peak_amplitude)
            .copied()
            .chain([limit]),
    )
    .ok_or_else(|| Error::Accuracy {
        reason: "the long run has no positive amplitude".into(),
    })?;
    fig.y_scale = Scale::Log10(axis);
    fig.note = Some(format!(
        "table1 model, F = 1000, constant speed; random roughness of ten one-third-octave bands 25-200 mm at -40 dB re 1 um; {:.1} m at {:.2} mm, the spectrum of the last {:.1} m (whole wavelengths of the {:.2} mm peak)",
        wavelength * plan.length_wavelengths as f64,
        1e3 * wavelength / plan.per_wavelength as f64,
        wavelength * plan.window_wavelengths as f64,
        1e3 * wavelength
    ));
    Ok(fig)
}

fn sweep_claim(sw: &AmplitudeSweep) -> Claim {
    let small = sw.hertz[0].growth / sw.linear[0].growth - 1.0;
    let last = sw.hertz.len() - 1;
    let ratio = sw.ten_percent_m.map(|a| a / sw.linear_limit_m);
    let within = ratio.is_some_and(|r| (0.2..=5.0).contains(&r));
    let holds = small.abs() < 1e-3 && within;
    let um = |a: Option<f64>| {
        a.map_or("never in the range".into(), |a| {
            format!("{:.3} um", 1e6 * a)
        })
    };
    Claim {
        figure: "fig14a_growth_vs_amplitude".into(),
        paper_says: "the model is linear, limited to small amplitude corrugation growth".into(),
        we_find: format!(
            "at the growth peak ({:.2} mm, {:.1} Hz, constant speed) the Hertz pass grows the sine by {:.4e} per real pass at 1 nm ({:+.1e} relative to the linear {:.4e}; eq (8): {:.4e}); they differ by 10 % at {} ({} the linear limit amplitude {:.3} um); contact is first lost at {} of the sweep; at {:.0e} m the Hertz growth is {:.3e} per pass ({:.2} of the linear), max P / P0 {:.2}, contact lost on {:.0} % of the track",
            1e3 * sw.wavelength_m,
            sw.frequency_hz,
            sw.hertz[0].growth,
            small,
            sw.linear[0].growth,
            sw.closed_form,
            um(sw.ten_percent_m),
            ratio.map_or("-".into(), |r| format!("{r:.2} times")),
            1e6 * sw.linear_limit_m,
            um(sw.first_contact_loss_m),
            sw.amplitudes[last],
            sw.hertz[last].growth,
            sw.hertz[last].growth / sw.linear[last].growth,
            sw.hertz[last].max_force_ratio,
            100.0 * sw.hertz[last].contact_loss_fraction
        ),
        holds,
    }
}

/// Fig 14c: the growth of figs 14a's sine over the closed form's, G /
/// (|A| - 1), on Table 1 and on the lumped track ([`lumped_track`]).
fn sites_figure(t1: &AmplitudeSweep, tr: &AmplitudeSweep, count: usize) -> Figure {
    let mut fig = Figure::new(
        "fig14c_growth_vs_amplitude_sites",
        "Fig 14c: growth per pass against amplitude on Table 1 and on a lumped 60E1 track",
        "log10 of the sine's amplitude a / (1 m)",
        "growth per pass over the linear closed form, G / (|A| - 1)",
    );
    let x: Vec<f64> = t1.amplitudes.iter().map(|a| a.log10()).collect();
    let sites = [(t1, "table1"), (tr, "lumped 60E1 track")];
    for (k, (sw, name)) in sites.iter().enumerate() {
        let ys = |v: &[SineGrowth]| {
            v.iter()
                .map(|g| g.growth / sw.closed_form)
                .collect::<Vec<_>>()
        };
        for (j, (law, v)) in [("linear", &sw.linear), ("Hertz", &sw.hertz)]
            .into_iter()
            .enumerate()
        {
            fig.curves.push(Curve::new(
                format!("{name}: {law} contact"),
                x.clone(),
                ys(v),
                if j == 0 {
                    CurveStyle::Dashed
                } else {
                    CurveStyle::Line
                },
                2 * k + j,
            ));
        }
        fig.curves.push(Curve::new(
            format!("{name}: linear limit amplitude"),
            vec![sw.linear_limit_m.log10()],
            vec![1.0],
            CurveStyle::Points,
            2 * k,
        ));
        if let Some(a) = sw.ten_percent_m {
            fig.curves.push(Curve::new(
                format!("{name}: Hertz 10 % off the linear growth"),
                vec![a.log10()],
                vec![1.0 - DIFFERENCE_LIMIT],
                CurveStyle::Points,
                2 * k + 1,
            ));
        }
    }
    fig.note = Some(format!(
        "real passes, constant speed, a sine at each site's growth peak (table1 {:.2} mm, {:.1} Hz; track {:.2} mm, {:.1} Hz) passed once; {count} amplitudes",
        1e3 * t1.wavelength_m,
        t1.frequency_hz,
        1e3 * tr.wavelength_m,
        tr.frequency_hz
    ));
    fig
}

fn sites_claim(t1: &AmplitudeSweep, tr: &AmplitudeSweep) -> Claim {
    let um = |a: Option<f64>| {
        a.map_or("never in the range".into(), |a| {
            format!("{:.3} um", 1e6 * a)
        })
    };
    let ratio = |sw: &AmplitudeSweep| sw.ten_percent_m.map(|a| a / sw.linear_limit_m);
    let fmt = |r: Option<f64>| r.map_or("-".into(), |r| format!("{r:.2} times"));
    let small = tr.hertz[0].growth / tr.linear[0].growth - 1.0;
    let within = ratio(tr).is_some_and(|r| (0.2..=5.0).contains(&r));
    Claim {
        figure: "fig14c_growth_vs_amplitude_sites".into(),
        paper_says: "the model is linear, limited to small amplitude corrugation growth".into(),
        we_find: format!(
            "on a lumped 60E1 track (the example track's rail, pads, sleepers and ballast under the Winkler length, Table 1's wheel and contact) the growth peak is at {:.2} mm ({:.1} Hz), {:.4e} per real pass (Hertz at 1 nm {:+.1e} relative to the linear); the Hertz and linear growth differ by 10 % at {} ({} its linear limit amplitude {:.3} um), against {} ({} the limit {:.3} um) on Table 1; contact is first lost at {}",
            1e3 * tr.wavelength_m,
            tr.frequency_hz,
            tr.linear[0].growth,
            small,
            um(tr.ten_percent_m),
            fmt(ratio(tr)),
            1e6 * tr.linear_limit_m,
            um(t1.ten_percent_m),
            fmt(ratio(t1)),
            1e6 * t1.linear_limit_m,
            um(tr.first_contact_loss_m),
        ),
        holds: small.abs() < 1e-3 && within,
    }
}

/// What the long run of the Hertz law does past the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PastTheLimit {
    /// The first pass after which the Hertz run's peak amplitude exceeds
    /// the linear limit.
    pub crossing_pass: Option<usize>,
    /// max |a_hertz / a_linear - 1| of the peak amplitudes over the passes
    /// up to half the crossing pass (where the amplitude is below about
    /// half the limit's logarithm): the two runs should agree there.
    pub early_difference: f64,
    /// ln amplitude per pass of the linear run over its second half.
    pub linear_rate: f64,
    /// ln amplitude per pass of the Hertz run over the last tenth.
    pub late_rate: f64,
}

/// The rates of the long runs (see [`PastTheLimit`]).
///
/// # Example
///
/// Runs growing by e^0.01 (linear) and e^0.002 (Hertz, from pass 50) per
/// pass from 1 nm, against a limit of 1.5 nm: the Hertz run crosses it
/// after pass 41 (e^0.41 = 1.51), agrees with the linear run exactly up to
/// pass 20, and its late rate is read back as 0.002.
///
/// ```
/// use corrugation::paper::limit_figures::{LongRun, past_the_limit};
/// let run = |rate: &dyn Fn(usize) -> f64| {
///     let a: Vec<f64> = (0..=100).map(|k| 1e-9 * rate(k).exp()).collect();
///     LongRun {
///         peak_wavelength: vec![0.07; a.len()],
///         dominant_wavelength: vec![0.07; a.len()],
///         rms: a.clone(),
///         max_force_ratio: vec![1.0; a.len()],
///         contact_loss_fraction: vec![0.0; a.len()],
///         peak_amplitude: a,
///     }
/// };
/// let lin = run(&|k| 0.01 * k as f64);
/// let hz = run(&|k| if k <= 50 { 0.01 * k as f64 } else { 0.5 + 0.002 * (k - 50) as f64 });
/// let r = past_the_limit(&lin, &hz, 1.5e-9)?;
/// assert_eq!(r.crossing_pass, Some(41));
/// assert_eq!(r.early_difference, 0.0);
/// assert!((r.linear_rate - 0.01).abs() < 1e-12 && (r.late_rate - 0.002).abs() < 1e-12);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn past_the_limit(lin: &LongRun, hz: &LongRun, limit: f64) -> Result<PastTheLimit> {
    let n = hz.peak_amplitude.len() - 1;
    let crossing_pass = hz.peak_amplitude.iter().position(|&a| a > limit);
    let early = crossing_pass.map_or(n, |c| c / 2);
    let early_difference = hz.peak_amplitude[..=early]
        .iter()
        .zip(&lin.peak_amplitude)
        .map(|(h, l)| (h / l - 1.0).abs())
        .fold(0.0, f64::max);
    Ok(PastTheLimit {
        crossing_pass,
        early_difference,
        linear_rate: slope(&lin.peak_amplitude, n / 2, n)?,
        late_rate: slope(&hz.peak_amplitude, n - n / 10, n)?,
    })
}

/// The linear run's amplitudes drawn: up to the first beyond 1 mm.
const LINEAR_DRAWN_TO: f64 = 1e-3;

fn long_run_claim(lin: &LongRun, hz: &LongRun, limit: f64, r: &PastTheLimit) -> Claim {
    let n = hz.peak_amplitude.len() - 1;
    let um = |a: f64| format!("{:.3} um", 1e6 * a);
    let mm = |w: f64| format!("{:.1} mm", 1e3 * w);
    let verdict = match r.crossing_pass {
        None => "never reaches the linear limit".to_string(),
        Some(_) if r.late_rate.abs() < 0.05 * r.linear_rate => "saturates".to_string(),
        Some(_) if r.late_rate > 0.0 => "keeps growing, more slowly".to_string(),
        Some(_) => "decays after its maximum".to_string(),
    };
    let max = hz.peak_amplitude.iter().copied().fold(0.0, f64::max);
    let lin_final = lin.peak_amplitude[n];
    Claim {
        figure: "fig14b_long_run_amplitude".into(),
        paper_says: "(not in the paper) what the amplitude does past the linear limit".into(),
        we_find: format!(
            "from {} at the 250-350 Hz peak ({} rms), the Hertz run follows the linear one (to {:.1e} relative up to half the crossing; linear growth {:.4} per model pass), crosses the linear limit {} after pass {}, then {}: {:.1e} per pass over the last tenth ({:.1} % of the linear rate); after {n} passes {} (max {}; the linear run {}), at {} (dominant line {}, initially {}); rms {}; last pass max P / P0 {:.2}, contact lost on {:.1} % of the track",
            um(hz.peak_amplitude[0]),
            um(hz.rms[0]),
            r.early_difference,
            r.linear_rate,
            um(limit),
            r.crossing_pass.map_or("-".into(), |c| c.to_string()),
            verdict,
            r.late_rate,
            100.0 * r.late_rate / r.linear_rate,
            um(hz.peak_amplitude[n]),
            um(max),
            if lin_final > LINEAR_DRAWN_TO {
                format!("{lin_final:.1e} m")
            } else {
                um(lin_final)
            },
            mm(hz.peak_wavelength[n]),
            mm(hz.dominant_wavelength[n]),
            mm(hz.dominant_wavelength[0]),
            um(hz.rms[n]),
            hz.max_force_ratio[n],
            100.0 * hz.contact_loss_fraction[n]
        ),
        holds: r.crossing_pass.is_some() && r.early_difference < 0.05,
    }
}

/// The stage: figs 14a and 14b with their claims.
pub fn stage(s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let params = PhysicalParameters::table1();
    let count = if s.quick { 11 } else { 26 };
    let plan = LongRunPlan::of(s);
    // Table 1's sweep and long runs beside the lumped track's sweep, the
    // two long runs beside each other: independent computations.
    let (table1, track) = par::join(
        || {
            let sw = amplitude_sweep(&params, SinePlan::of(s), count)?;
            let w = sw.wavelength_m;
            let (lin, hz) = par::join(
                || long_run(&params, w, plan, ContactLaw::Linear, s.seed),
                || long_run(&params, w, plan, ContactLaw::Hertz, s.seed),
            );
            Ok::<_, Error>((sw, lin?, hz?))
        },
        || amplitude_sweep(&lumped_track()?, SinePlan::of(s), count),
    );
    let ((sw, lin, hz), track) = (table1?, track?);
    let w = sw.wavelength_m;
    run.claims.push(sweep_claim(&sw));
    run.figures.push(sweep_figure(&sw, count));
    let r = past_the_limit(&lin, &hz, sw.linear_limit_m)?;
    run.claims
        .push(long_run_claim(&lin, &hz, sw.linear_limit_m, &r));
    run.figures
        .push(long_run_figure(&lin, &hz, sw.linear_limit_m, w, plan)?);
    run.claims.push(sites_claim(&sw, &track));
    run.figures.push(sites_figure(&sw, &track, count));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Modal strain-energy damping: one spring gives eta / 2; two springs
    /// with equal strain energy the mean of their eta / 2.
    #[test]
    fn strain_energy_damping_weights_the_springs() {
        assert_eq!(strain_energy_damping(&[2.0], &[5.0], &[0.3]), 0.15);
        // Shape (1, 0): spring 0 stretched by 1, spring 1 not.
        assert_eq!(
            strain_energy_damping(&[1.0, 0.0], &[4.0, 9.0], &[0.2, 1.0]),
            0.1
        );
        // Shape (2, 1): stretches 1 and 1, energies 4 and 4.
        let z = strain_energy_damping(&[2.0, 1.0], &[4.0, 4.0], &[0.2, 1.0]);
        assert!((z - 0.3).abs() < 1e-15);
    }

    /// The lumped track against the track module (a Timoshenko rail on
    /// discrete supports, an independent model): its static stiffness
    /// (the layers in series) within 10 % of the track's at midspan and
    /// above a sleeper; its damping ratios between the pads' and the
    /// ballast's eta / 2 bounds (0 to 0.5); the rail mode near the track's
    /// 1 kHz.
    #[test]
    fn lumped_track_stands_for_the_example_track() {
        let p = lumped_track().unwrap();
        let chain = 1.0 / p.rail.layers.iter().map(|l| 1.0 / l.stiffness).sum::<f64>();
        let track = Track::example();
        for x in [0.0, 0.3] {
            let k = track.static_stiffness(x);
            eprintln!("x {x}: lumped {chain:.4e}, track {k:.4e}");
            assert!((chain / k - 1.0).abs() < 0.1, "x = {x}: {chain} {k}");
        }
        let d = crate::physical::derive(&p).unwrap();
        for m in &d.model.modes {
            eprintln!("{} Hz zeta {}", m.frequency_hz, m.damping_ratio);
            assert!(m.damping_ratio > 0.0 && m.damping_ratio < 0.5);
        }
        let top = d
            .model
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .fold(0.0, f64::max);
        assert!((700.0..1500.0).contains(&top), "{top}");
    }

    /// The track's sweep on a coarse grid: the Hertz pass agrees with the
    /// linear one to 1e-3 at 1 nm and parts by 10 % within a factor 5 of
    /// the track's own linear limit amplitude.
    #[test]
    fn lumped_track_parts_near_its_linear_limit() {
        let sw = amplitude_sweep(&lumped_track().unwrap(), plan(24), 6).unwrap();
        let small = sw.hertz[0].growth / sw.linear[0].growth - 1.0;
        eprintln!("{sw:?}");
        assert!(small.abs() < 1e-3, "{small}");
        let r = sw.ten_percent_m.unwrap() / sw.linear_limit_m;
        assert!((0.2..5.0).contains(&r), "{r}");
    }

    fn plan(per_wavelength: usize) -> SinePlan {
        SinePlan {
            per_wavelength,
            lead_in_wavelengths: 600,
            window_wavelengths: 107,
        }
    }

    fn peak() -> (PhysicalParameters, f64, f64) {
        let params = PhysicalParameters::table1();
        let model = crate::physical::derive(&params).unwrap().model;
        let g = growth_rate(
            &model,
            &SpeedDistribution::Constant,
            &GrowthOptions::default(),
        )
        .unwrap();
        let omega = std::f64::consts::TAU * g.peak_frequency_hz;
        let closed = growth_of(PassTransfer::new(&model).increment_at(omega, 1.0));
        (params, g.peak_wavelength_m, closed)
    }

    /// The linear curve is eq (8)'s |A| - 1 (a closed form, independent of
    /// the time stepping): the first-order hold samples the sine with an
    /// error of second order in k dx, (2 pi / 48)^2 / 12 = 1.4e-3 at 48
    /// points per wavelength; measured within 3e-3 at 48 and a quarter of
    /// that (within 30 %) at 96, and the same at every amplitude to 1e-9.
    #[test]
    fn linear_growth_is_the_closed_form_to_second_order_in_dx() {
        let (params, wavelength, closed) = peak();
        let coarse = SinePasses::new(&params, wavelength, plan(48)).unwrap();
        let fine = SinePasses::new(&params, wavelength, plan(96)).unwrap();
        let e48 = coarse.growth(1e-9, ContactLaw::Linear).unwrap().growth / closed - 1.0;
        let e96 = fine.growth(1e-9, ContactLaw::Linear).unwrap().growth / closed - 1.0;
        assert!(e48.abs() < 3e-3, "{e48}");
        assert!((e48 / e96 / 4.0 - 1.0).abs() < 0.3, "{e48} {e96}");
        let big = coarse.growth(1e-4, ContactLaw::Linear).unwrap().growth;
        let small = coarse.growth(1e-9, ContactLaw::Linear).unwrap().growth;
        assert!((big / small - 1.0).abs() < 1e-9);
    }

    /// The Hertz pass's growth of the fundamental departs from the linear
    /// one at second order in the amplitude (the first-order term, the
    /// second harmonic, does not project on the fundamental): at 1 nm by
    /// less than 1e-5, and doubling the amplitude multiplies the departure
    /// by 4 (within 5 %).
    #[test]
    fn hertz_growth_departs_at_second_order_in_the_amplitude() {
        let (params, wavelength, _) = peak();
        let p = SinePasses::new(&params, wavelength, plan(48)).unwrap();
        let lin = p.growth(1e-9, ContactLaw::Linear).unwrap().growth;
        let d1 = p.growth(1e-9, ContactLaw::Hertz).unwrap().growth / lin - 1.0;
        let d2 = p.growth(2e-9, ContactLaw::Hertz).unwrap().growth / lin - 1.0;
        assert!(d1.abs() < 1e-5, "{d1}");
        assert!((d2 / d1 / 4.0 - 1.0).abs() < 0.05, "{d1} {d2}");
    }

    /// The sweep's 10 % amplitude: checked again by passes 1 % either side
    /// of it (below 10 % under, at least 10 % over), and within a factor of
    /// 5 of the linear limit (0.319 um on Table 1, `linear_limit_amplitude`).
    #[test]
    fn ten_percent_amplitude_is_where_the_laws_part() {
        let (params, wavelength, _) = peak();
        let sw = amplitude_sweep(&params, plan(48), 11).unwrap();
        assert!((sw.linear_limit_m / 0.319e-6 - 1.0).abs() < 2e-3);
        let a = sw.ten_percent_m.unwrap();
        let r = a / sw.linear_limit_m;
        assert!((0.2..=5.0).contains(&r), "{r}");
        let p = SinePasses::new(&params, wavelength, plan(48)).unwrap();
        let lin = sw.linear[0].growth;
        let rel = |a: f64| (p.growth(a, ContactLaw::Hertz).unwrap().growth / lin - 1.0).abs();
        assert!(rel(0.99 * a) < DIFFERENCE_LIMIT, "{}", rel(0.99 * a));
        assert!(rel(1.01 * a) >= DIFFERENCE_LIMIT, "{}", rel(1.01 * a));
        // Far past the limit the contact is lost somewhere and growth has
        // all but stopped.
        let last = sw.hertz.last().unwrap();
        assert!(last.contact_loss_fraction > 0.0);
        assert!(last.growth.abs() < 0.01 * lin);
    }

    /// The long run's analysis on series of known rates: ln a grows by 0.02
    /// per pass to pass 100, then by 0.001; the limit is crossed where the
    /// amplitude passes it, and the rates are the slopes.
    #[test]
    fn past_the_limit_reads_known_rates() {
        let amp: Vec<f64> = (0..=200)
            .map(|k| {
                let k = k as f64;
                1e-9 * (0.02 * k.min(100.0) + 0.001 * (k - 100.0).max(0.0)).exp()
            })
            .collect();
        let lin: Vec<f64> = (0..=200).map(|k| 1e-9 * (0.02 * k as f64).exp()).collect();
        let run = |a: Vec<f64>| LongRun {
            peak_amplitude: a,
            peak_wavelength: vec![],
            dominant_wavelength: vec![],
            rms: vec![],
            max_force_ratio: vec![],
            contact_loss_fraction: vec![],
        };
        let limit = 1e-9 * 1.5f64.exp(); // crossed after pass 75
        let r = past_the_limit(&run(lin), &run(amp), limit).unwrap();
        assert_eq!(r.crossing_pass, Some(76));
        assert!(r.early_difference < 1e-14);
        assert!((r.linear_rate - 0.02).abs() < 1e-12);
        assert!((r.late_rate - 0.001).abs() < 1e-12);
    }

    /// Far below the limit the Hertz long run is the linear one: 100
    /// accelerated passes of the initial roughness (peak ~5 nm, 60 times
    /// below the limit) agree at the peak to 1e-3.
    #[test]
    fn long_runs_agree_below_the_limit() {
        let (params, wavelength, _) = peak();
        let plan = LongRunPlan {
            per_wavelength: 40,
            length_wavelengths: 200,
            window_wavelengths: 100,
            passes: 100,
        };
        let lin = long_run(&params, wavelength, plan, ContactLaw::Linear, 7).unwrap();
        let hz = long_run(&params, wavelength, plan, ContactLaw::Hertz, 7).unwrap();
        assert_eq!(lin.peak_amplitude.len(), 101);
        for (h, l) in hz.peak_amplitude.iter().zip(&lin.peak_amplitude) {
            assert!((h / l - 1.0).abs() < 1e-3, "{h} {l}");
        }
        assert!(lin.peak_amplitude[100] > lin.peak_amplitude[0]);
        assert_eq!(hz.contact_loss_fraction[100], 0.0);
    }
}
