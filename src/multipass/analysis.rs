//! Analyses built on [`super::simulate_observed`]: the band-peak history of
//! figs 4-6 and the Monte Carlo growth rates of fig 7.
//!
//! Both observe the profile z (m) after chosen passes of the simulation
//! (eq (1) + eq (4) per pass) and take its amplitude spectrum |Z(f)| (m) at
//! frequencies f at mean speed (Hz). The Monte Carlo fits the growth rate as
//! the least-squares slope of ln|Z_k(f)| against pass number k, the
//! simulated counterpart of eq (13) and (35): ln|Z_n / Z_0| ~ n ln(1 + G_r).

use std::ops::ControlFlow;

use crate::numeric::par;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{SimulationOptions, SimulationState, simulate_observed};
use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::spectrum::{SingleFrequency, SpectrumAnalyser, fit_growth_rate};
use crate::speed::SpeedDistribution;

/// The largest spectral peak in a band after one pass (figs 4-6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BandPeak {
    /// Pass number (0: the initial profile).
    pub pass: usize,
    /// Frequency of the peak's bin at mean speed, Hz.
    pub frequency_hz: f64,
    /// Its wavelength, m.
    pub wavelength_m: f64,
    /// ln of the true peak amplitude (ln m), scale factor included.
    pub ln_amplitude: f64,
}

/// The height of the largest spectral peak in [f_low, f_high] (Hz at mean
/// speed) of the profile after every `every`-th pass, pass 0 included (the
/// paper's figs 4-6). One real FFT per observed pass (about 1 ms for 30,000
/// points), so 50 passes of the paper's track cost well under a second.
///
/// # Example
/// A sine at the frequency of DFT bin 5 of a 0.4 m track (277.75 Hz at
/// 22.22 m/s) is found at its own amplitude on the initial profile:
/// ```
/// use corrugation::ModalModel;
/// use corrugation::multipass::band_peak_history;
/// let (n, dx) = (2000, 2e-4);
/// let lambda = n as f64 * dx / 5.0;
/// let z0: Vec<f64> = (0..n)
///     .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * dx / lambda).sin())
///     .collect();
/// let m = ModalModel::example(1e-4);
/// let rows = band_peak_history(&m, dx, &z0, &[1.0, 1.0], (250.0, 350.0), 1).unwrap();
/// assert_eq!(rows.len(), 3); // passes 0, 1, 2
/// assert!((rows[0].frequency_hz - 277.75).abs() < 1e-9);
/// assert!((rows[0].ln_amplitude - 1e-6f64.ln()).abs() < 1e-12);
/// ```
pub fn band_peak_history(
    model: &ModalModel,
    dx: f64,
    initial: &[f64],
    speed_ratios: &[f64],
    band: (f64, f64),
    every: usize,
) -> Result<Vec<BandPeak>> {
    if every == 0 {
        return Err(Error::invalid("every", 0, "must be >= 1"));
    }
    let mut analyser = SpectrumAnalyser::new(initial.len(), dx, model.mean_speed)?;
    let observe: Vec<usize> = (0..=speed_ratios.len()).step_by(every).collect();
    let mut out = Vec::with_capacity(observe.len());
    let mut failure = None;
    let mut state = SimulationState::initial(initial);
    simulate_observed(
        model,
        dx,
        &mut state,
        speed_ratios,
        &SimulationOptions::default(),
        &observe,
        |st| {
            if !st.passes_done.is_multiple_of(every) {
                return ControlFlow::Continue(());
            }
            match analyser.peak_in_band(&st.profile, band.0, band.1) {
                Ok(Some(p)) => {
                    out.push(BandPeak {
                        pass: st.passes_done,
                        frequency_hz: p.frequency_hz,
                        wavelength_m: p.wavelength_m,
                        ln_amplitude: p.amplitude.ln() + st.log_scale(),
                    });
                    ControlFlow::Continue(())
                }
                Ok(None) => {
                    failure = Some(Error::invalid(
                        "band",
                        format!("{},{}", band.0, band.1),
                        "no DFT bin of this grid lies in the band",
                    ));
                    ControlFlow::Break(())
                }
                Err(e) => {
                    failure = Some(e);
                    ControlFlow::Break(())
                }
            }
        },
    )?;
    match failure {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// One fitted growth rate of [`monte_carlo`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowthSample {
    /// Fitted slope of ln|Z_k(f)| against model pass number k (per model pass).
    pub log_growth_per_pass: f64,
    /// The same per real pass: divided by the model's wear acceleration F.
    pub log_growth_per_real_pass: f64,
}

/// What [`monte_carlo`] runs and fits.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloSpec {
    /// Passes per sequence (model passes).
    pub passes: usize,
    /// Number of independent speed sequences.
    pub sequences: usize,
    /// Seed; sequence s draws from `ChaCha8Rng::seed_from_u64(seed)` on stream s.
    pub seed: u64,
    /// The fixed frequency at mean speed where ln amplitude is fitted (Hz),
    /// normally the theory's growth peak.
    pub frequency_hz: f64,
    /// First pass number included in the fit (0 includes the initial profile).
    pub fit_from_pass: usize,
    /// Passes between the observations fitted (1: every pass). Observing
    /// every 8th or 16th pass lets the wavefront kernel fill its SIMD lanes;
    /// the last pass is always observed.
    pub observe_every: usize,
}

/// The speed ratios of Monte Carlo sequence `index`: `passes` draws of `dist`
/// from `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(index)`.
///
/// # Example
/// ```
/// use corrugation::multipass::sequence_speeds;
/// use corrugation::speed::{Family, SpeedDistribution, Spread};
/// let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
/// let a = sequence_speeds(&d, 1, 0, 10_000);
/// assert_eq!(a, sequence_speeds(&d, 1, 0, 10_000)); // reproducible
/// assert_ne!(a, sequence_speeds(&d, 1, 1, 10_000)); // another stream
/// let mean = a.iter().sum::<f64>() / a.len() as f64;
/// assert!((mean - 1.0).abs() < 0.003); // 6 standard errors
/// ```
pub fn sequence_speeds(dist: &SpeedDistribution, seed: u64, index: u64, passes: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    dist.sample_n(&mut rng, passes)
}

/// The Monte Carlo of fig 7: `spec.sequences` independent speed sequences
/// (each its own ChaCha8 stream), each simulated for `spec.passes` passes
/// from `initial`, with the growth rate fitted as the least-squares slope of
/// ln|Z_k(f)| against pass number k at the fixed frequency `spec.frequency_hz`.
/// Runs sequences in parallel (rayon); the result, in sequence order, is the
/// same for any number of threads (no floating-point reduction across threads);
/// a failure is that of the first failing sequence.
///
/// # Example
/// At constant speed every pass multiplies Z(f) by A(i w; 1), so the fitted
/// slope is ln|A(i w; 1)| of eq (8) (up to the grid's (w h)^2 / 12 and the
/// transients, 1e-4 here):
/// ```
/// use corrugation::{ModalModel, Mode, PassTransfer};
/// use corrugation::multipass::{MonteCarloSpec, monte_carlo};
/// use corrugation::speed::SpeedDistribution;
/// let mut parts = ModalModel::example(1e-3).into_parts();
/// parts.modes.truncate(1);
/// parts.modes[0].damping_ratio = 0.05; // transients die within 0.3 m
/// let m = ModalModel::from_parts(parts).unwrap();
/// let dx = 2e-4;
/// let z0: Vec<f64> = (0..20_000).map(|j| if j == 1000 { 1e-6 } else { 0.0 }).collect();
/// let spec = MonteCarloSpec {
///     passes: 32,
///     sequences: 2,
///     seed: 1,
///     frequency_hz: 300.0,
///     fit_from_pass: 0,
///     observe_every: 8,
/// };
/// let g = monte_carlo(&m, dx, &z0, &SpeedDistribution::Constant, &spec).unwrap();
/// let want = PassTransfer::new(&m).log_gain(std::f64::consts::TAU * 300.0, 1.0);
/// assert!((g[0].log_growth_per_pass / want - 1.0).abs() < 1e-3, "{} {want}", g[0].log_growth_per_pass);
/// assert_eq!(g[0], g[1]);
/// ```
pub fn monte_carlo(
    model: &ModalModel,
    dx: f64,
    initial: &[f64],
    dist: &SpeedDistribution,
    spec: &MonteCarloSpec,
) -> Result<Vec<GrowthSample>> {
    dist.validate()?;
    if spec.passes < spec.fit_from_pass + 2 {
        return Err(Error::invalid(
            "passes",
            spec.passes,
            "need at least two passes after fit_from_pass to fit a slope",
        ));
    }
    let probe = SingleFrequency::new(initial.len(), dx, model.mean_speed, spec.frequency_hz)?;
    let factor = model.wear_acceleration;
    if spec.observe_every == 0 {
        return Err(Error::invalid("observe_every", 0, "must be >= 1"));
    }
    // `observe_every` passes between observations run as one wavefront
    // block (same bits as the reference); sequences run in parallel.
    let options = SimulationOptions {
        block_passes: spec.observe_every.min(32),
        threads: Some(1),
        ..SimulationOptions::default()
    };
    let mut observe: Vec<usize> = (spec.fit_from_pass..=spec.passes)
        .step_by(spec.observe_every)
        .collect();
    if observe.last() != Some(&spec.passes) {
        observe.push(spec.passes);
    }
    if observe.len() < 2 {
        return Err(Error::invalid(
            "observe_every",
            spec.observe_every,
            "leaves fewer than two observations to fit a slope",
        ));
    }
    par::try_map(spec.sequences, &|i| {
        let s = i as u64;
        let speeds = sequence_speeds(dist, spec.seed, s, spec.passes);
        let mut state = SimulationState::initial(initial);
        let mut logs = Vec::with_capacity(observe.len());
        simulate_observed(model, dx, &mut state, &speeds, &options, &observe, |st| {
            logs.push(probe.log_amplitude(&st.profile) + st.log_scale());
            ControlFlow::Continue(())
        })?;
        let passes: Vec<f64> = observe.iter().map(|&k| k as f64).collect();
        let slope = fit_growth_rate(&passes, &logs)?;
        Ok(GrowthSample {
            log_growth_per_pass: slope,
            log_growth_per_real_pass: slope / factor,
        })
    })
}
