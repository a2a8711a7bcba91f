//! The size of a site assessment, known before it runs (see
//! [`crate::optimize::estimate_work`] for the optimal policy, which is
//! most of it): the growth under the kept speeds, the policy, and with a
//! profile the growth of each spectral line and the search for the time to
//! the limit.

use crate::error::Result;
use crate::optimize::{self, WorkEstimate};

use super::assess::policy_settings;
use super::inputs::SiteInputs;
use super::observed::{screened_speeds, track_band};

/// Evaluations of the time-to-limit search per sample of a line's bin or
/// per FFT point: about 700 metric evaluations (the geometric scan of
/// passes and the bisection, under both speeds).
const CROSSING_EVALUATIONS: f64 = 700.0;

/// The size of a site assessment (see [`estimate_work`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteWorkEstimate {
    /// The optimal policy and its comparisons.
    pub policy: WorkEstimate,
    /// Distinct kept speeds (the nodes of the observed distribution).
    pub observed_nodes: usize,
    /// Samples of ln g over the bins of the profile's lines (0 without a
    /// profile).
    pub line_samples: usize,
    /// Evaluations of ln|A(i w; x)| and equivalent work in all, about.
    pub log_gain_evaluations: f64,
    /// Simplex work of the policy's LP.
    pub simplex_work: f64,
    /// Memory, bytes, about.
    pub bytes: f64,
}

/// Samples of ln g over the bins of lines 1 ..= N/2 of an N-sample profile
/// at a relative step zeta / 8 (at least 3 per line, as
/// [`super::LineGrowth::new`] takes them).
fn line_samples(samples: usize, zeta: f64) -> f64 {
    let step = zeta / 8.0;
    (1..=samples / 2)
        .map(|k| ((1.0 / k as f64) / step).ceil().max(3.0))
        .sum()
}

/// Estimates the work of [`super::assess`] on `inputs` without doing it;
/// the errors of the inputs (their checks, the speeds, the policy limits)
/// as the assessment gives them; refused on a track (no modes to size the
/// grids by).
///
/// # Example
///
/// Five speeds 78 to 82 km/h, no profile: a run of well under 1e9
/// evaluations, most of it the optimal policy.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::site::{SiteInputs, estimate_work};
/// let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0].iter().map(|v| v / 3.6).collect();
/// let e = estimate_work(&SiteInputs::new(ModalModel::example(2e-7), speeds, 1200.0)).unwrap();
/// assert_eq!((e.observed_nodes, e.line_samples), (5, 0));
/// assert!(e.log_gain_evaluations < 1e9);
/// assert!(e.policy.log_gain_evaluations > 0.5 * e.log_gain_evaluations);
/// ```
pub fn estimate_work(inputs: &SiteInputs) -> Result<SiteWorkEstimate> {
    inputs.validate()?;
    let screened = screened_speeds(inputs)?;
    let mean = screened.kept.iter().sum::<f64>() / screened.kept.len() as f64;
    let super::SiteDynamics::Modal(m) = &inputs.model else {
        return Err(crate::Error::Refused {
            message: "the work estimate is a modal model's (its modes set the grids); a track's assessment is not estimated".into(),
        });
    };
    let mut model = m.clone();
    model.mean_speed = mean;
    model.validate()?;
    let (limits, settings) = policy_settings(&inputs.policy, &screened, mean)?;
    let policy = optimize::estimate_work(&model, &limits, &settings)?;
    let mut distinct = screened.kept.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let nodes = distinct.len() as f64;
    let (xlo, xhi) = (distinct[0] / mean, distinct[distinct.len() - 1] / mean);
    let zeta = model.min_damping_ratio();
    let band = optimize::default_band(std::slice::from_ref(&model), xlo, xhi);
    // The growth analysis of the observed distribution: about twice a
    // verification of it.
    let observed = 2.0 * nodes * optimize::grid_points(&model, (xlo, xhi), band, zeta / 8.0);
    let (samples, lines) = match &inputs.profile {
        Some(pr) => {
            let n = pr.heights.len();
            (n as f64, line_samples(n, zeta))
        }
        None => (0.0, 0.0),
    };
    let fft = 5.0 * samples * samples.max(2.0).log2();
    let forecast = lines * (nodes + 50.0) + CROSSING_EVALUATIONS * (lines + fft);
    Ok(SiteWorkEstimate {
        policy,
        observed_nodes: distinct.len(),
        line_samples: lines as usize,
        log_gain_evaluations: policy.log_gain_evaluations + observed + forecast,
        simplex_work: policy.simplex_work,
        bytes: policy.bytes + 16.0 * (lines + 4.0 * samples) + 16.0 * nodes,
    })
}

/// Seconds of one evaluation of ln|A| of a train on one thread, per
/// (1 + N / 2) for N wheels: measured on the example track (release build,
/// 2-core machine under a load of about 3.8) at about 1.1 us for the bogie
/// (2 wheels) and 1.7 us for the four-axle car, so 0.55 us, rounded up
/// (the forecast of the example profile: 31460 line samples under 200
/// speeds and atoms took 8 s (bogie) and 171900 took 66 s (car) on one
/// thread, against 7.5 s and 62 s so estimated).
pub const TRAIN_EVALUATION_SECONDS: f64 = 0.6e-6;

/// Evaluations per point of the search grid of the growth analyses and
/// the policy (their speed averages are taken on a coarser grid and
/// interpolated, the train's fast scan): calibrated on the example site
/// without a profile, 1.2 s (bogie, 85441 points) and 7.2 s (four-axle
/// car, 2.4e6 points) on one thread, so 1.7 to 12 a point: 3.
const TRAIN_SEARCH_EVALUATIONS: f64 = 3.0;

/// Atoms of the optimal policy the forecast averages over, at most (its
/// automatic atom grid).
const POLICY_ATOMS: f64 = 51.0;

/// The size of a site assessment of a train (see [`estimate_train_work`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainWorkEstimate {
    /// Wheels N of the train.
    pub wheels: usize,
    /// Distinct kept speeds (the nodes of the observed distribution).
    pub observed_nodes: usize,
    /// Points of the search grid of the growth and the policy (uniform in
    /// ln w over the band at the train's step at its top).
    pub search_points: usize,
    /// Samples of ln g over the bins of the profile's lines at the train's
    /// step (0 without a profile): 50 (s_N - s_1) / L a line, L the
    /// profile's length; without a profile, the points of the scans of the
    /// EN 13231-3 bands.
    pub line_samples: usize,
    /// Evaluations of ln|A_train| in all, about.
    pub log_gain_evaluations: f64,
    /// Seconds on one thread, about ([`TRAIN_EVALUATION_SECONDS`]).
    pub seconds_one_thread: f64,
    /// Memory of the line samples and the search grid, bytes, about.
    pub bytes: f64,
}

/// Estimates the work of [`super::assess`] on a train without doing it
/// (refused for other models): the line samples times the observed
/// speeds' nodes and the policy's atoms, and the search grid, where the
/// wheels' phases e^{-i k s} set the step
/// ([`crate::pass::train::TrainTransfer::grid_step`]).
///
/// # Example
/// The bogie (2.5 m) on the example track under five speeds about 80 km/h,
/// no profile: the search grid and the scans of the EN 13231-3 bands
/// (about 50 x 2.5 m x (1/10 mm - 1/1000 mm) = 12,400 points) count.
/// ```
/// use corrugation::physical::{track::derive_track, train::derive_train};
/// use corrugation::site::{SiteDynamics, SiteInputs, SiteTrain, estimate_train_work};
/// use corrugation::train::Train;
/// let track = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let train = derive_train(&track, &Train::at_offsets(&[0.0, 2.5])?)?;
/// let model = SiteDynamics::Train(Box::new(SiteTrain { track, train, file: String::new() }));
/// let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0].iter().map(|v| v / 3.6).collect();
/// let e = estimate_train_work(&SiteInputs::new(model, speeds, 100.0))?;
/// assert_eq!((e.wheels, e.observed_nodes), (2, 5));
/// assert!(e.line_samples > 12_000 && e.line_samples < 14_000);
/// assert!(e.search_points > 1000 && e.seconds_one_thread < 60.0);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn estimate_train_work(inputs: &SiteInputs) -> Result<TrainWorkEstimate> {
    inputs.validate()?;
    if let super::SiteDynamics::Traffic(t) = &inputs.model {
        return traffic_work(inputs, t);
    }
    let super::SiteDynamics::Train(st) = &inputs.model else {
        return Err(crate::Error::refused(
            "the train work estimate is of a site with a train",
        ));
    };
    let screened = screened_speeds(inputs)?;
    let mean = screened.kept.iter().sum::<f64>() / screened.kept.len() as f64;
    let tf = st.train.transfer.clone().with_mean_speed(mean)?;
    let mut distinct = screened.kept.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let nodes = distinct.len() as f64;
    let band = track_band(inputs, mean);
    let tau = std::f64::consts::TAU;
    let search = ((band.fmax_hz / band.fmin_hz).ln() / tf.grid_step(tau * band.fmax_hz)).ceil();
    let lines = match &inputs.profile {
        Some(p) => super::forecast::Plan::new(inputs, p)?.line_samples(mean, &|w| tf.grid_step(w)),
        None => 0.0,
    };
    // Without a profile the EN 13231-3 bands are scanned at the same step.
    let en: f64 = match &inputs.profile {
        Some(_) => 0.0,
        None => super::EN13231_BANDS_MM
            .iter()
            .map(|b| {
                super::en13231::scan_grid(mean, b[0] * 1e-3, b[1] * 1e-3, &|w| tf.grid_step(w))
                    .len() as f64
            })
            .sum(),
    };
    let n = tf.wheels().len();
    let evaluations = (lines + en) * (nodes + POLICY_ATOMS) + search * TRAIN_SEARCH_EVALUATIONS;
    Ok(TrainWorkEstimate {
        wheels: n,
        observed_nodes: distinct.len(),
        search_points: search as usize,
        line_samples: (lines + en) as usize,
        log_gain_evaluations: evaluations,
        seconds_one_thread: evaluations * TRAIN_EVALUATION_SECONDS * (1.0 + n as f64 / 2.0),
        bytes: 32.0 * (lines + en + search),
    })
}

/// The work of a traffic (`[[traffic]]`): [`estimate_train_work`] of each
/// type as the site of its own train (its speeds, its passes a day, the
/// site's profile), summed (the mix evaluates every type at every sample);
/// `wheels` is the longest train's.
fn traffic_work(inputs: &SiteInputs, t: &super::SiteTraffic) -> Result<TrainWorkEstimate> {
    let mut sum = TrainWorkEstimate {
        wheels: 0,
        observed_nodes: 0,
        search_points: 0,
        line_samples: 0,
        log_gain_evaluations: 0.0,
        seconds_one_thread: 0.0,
        bytes: 0.0,
    };
    for ty in &t.types {
        let one = SiteInputs {
            model: super::SiteDynamics::Train(Box::new(super::SiteTrain {
                track: t.track.clone(),
                train: ty.train.clone(),
                file: ty.file.clone(),
            })),
            speeds: ty.speeds.clone(),
            speed_rows: ty.speed_rows.clone(),
            passes_per_day: ty.passes_per_day,
            ..inputs.clone()
        };
        let e = estimate_train_work(&one)?;
        sum.wheels = sum.wheels.max(e.wheels);
        sum.observed_nodes += e.observed_nodes;
        sum.search_points += e.search_points;
        sum.line_samples += e.line_samples;
        sum.log_gain_evaluations += e.log_gain_evaluations;
        sum.seconds_one_thread += e.seconds_one_thread;
        sum.bytes += e.bytes;
    }
    Ok(sum)
}
