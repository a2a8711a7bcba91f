//! A site's traffic of several train types (`[[traffic]]`; docs/model.md,
//! "Traffic of several train types"): each type's log screened on its own
//! and averaged over its own speed ratios at its own mean speed V_i, the
//! types summed with their passes a day into the growth of one mix pass
//! ([`TrafficTransfer`]), whose N = sum n_i passes a day make the per-day
//! growth the forecast grows the profile by; the policy one of common
//! speed ratios ([`TrafficPolicyPass`]).

use crate::error::Result;
use crate::growth::receptance::{Band, BandGrowth};
use crate::growth::track_report::train_measured_band;
use crate::optimize::track::{TrackPolicyReport, policy_on_band};
use crate::optimize::traffic::{TrafficMember, TrafficPolicyPass, TrafficTransfer, traffic_peak};
use crate::optimize::{self, OptimizeSettings, PolicyLimits, SpeedMixture};
use crate::speed::SpeedDistribution;

use super::dynamics::{SiteDynamics, SiteTraffic, SiteTrain};
use super::inputs::{SiteInputs, in_context};
use super::observed::{SiteProgress, screened_log, track_band, within_measured};
use super::report::{TrafficGrowth, TrafficReport};
use super::screen::{Screened, pooled};

/// One type of the observed traffic.
pub(super) struct TypeState {
    name: String,
    file: String,
    speeds_log: String,
    passes_per_day: f64,
    weight: f64,
    screened: Screened,
    log_rows: usize,
    mean_speed: f64,
    wheels: usize,
    peak: BandGrowth,
}

/// The observed traffic: its types and the mix pass with each type's
/// observed ratios as its spread.
pub(super) struct TrafficState {
    types: Vec<TypeState>,
    /// The mix pass of the observed speeds (common ratio 1).
    pub observed: TrafficTransfer,
}

/// What the observed traffic gives the site: the state, the pooled log,
/// the pooled ratios (each type's weighted by its share of the passes), the
/// reference speed, the band (Hz at it) and the mix's peak.
pub(super) struct ObservedTraffic {
    pub state: TrafficState,
    pub screened: Screened,
    pub mixture: SpeedMixture,
    pub reference_speed: f64,
    pub band: Band,
    pub peak: BandGrowth,
    pub log_rows: usize,
}

/// A traffic of one type as the train it is: the inputs of `train =`
/// with that type's train, speeds and passes a day (the same assessment,
/// number for number); `None` for any other model.
pub(super) fn as_train(inputs: &SiteInputs) -> Option<SiteInputs> {
    let SiteDynamics::Traffic(t) = &inputs.model else {
        return None;
    };
    let [one] = t.types.as_slice() else {
        return None;
    };
    let mut labels = inputs.labels.clone();
    labels.speeds_log = one.speeds_log.clone();
    Some(SiteInputs {
        model: SiteDynamics::Train(Box::new(SiteTrain {
            track: t.track.clone(),
            train: one.train.clone(),
            file: one.file.clone(),
        })),
        speeds: one.speeds.clone(),
        speed_rows: one.speed_rows.clone(),
        passes_per_day: one.passes_per_day,
        labels,
        ..inputs.clone()
    })
}

/// Each type screened, at its own mean speed, its rail tabulated for its
/// own ratios over the site's band moved to its frequencies (refused
/// where a measured receptance does not hold them); its own peak; and the
/// mix's peak at V_ref ([`traffic_peak`] at the common ratio 1).
pub(super) fn observed_traffic(inputs: &SiteInputs, t: &SiteTraffic) -> Result<ObservedTraffic> {
    let total = t.passes_per_day();
    let mut logs = Vec::new();
    for ty in &t.types {
        let s = screened_log(&ty.speeds, &ty.speed_rows, &ty.speeds_log)?;
        let e = SpeedDistribution::empirical_from_speeds(&s.kept)
            .map_err(|e| in_context(e, &ty.speeds_log))?;
        logs.push((s, e));
    }
    let v_ref: f64 = (t.types.iter().zip(&logs))
        .map(|(ty, (_, e))| ty.passes_per_day / total * e.mean_speed)
        .sum();
    let band = track_band(inputs, v_ref);
    let mut members = Vec::new();
    let mut types = Vec::new();
    for (ty, (s, e)) in t.types.iter().zip(logs) {
        let scale = e.mean_speed / v_ref;
        let own = Band {
            fmin_hz: band.fmin_hz * scale,
            fmax_hz: band.fmax_hz * scale,
        };
        let context = |err| in_context(err, &format!("traffic {}", ty.name));
        within_measured(own, train_measured_band(&ty.train), &e.distribution()).map_err(context)?;
        let tf = ty.train.transfer.clone().with_mean_speed(e.mean_speed)?;
        let n = e.ratios.len();
        let weight = ty.passes_per_day / total;
        let member = TrafficMember {
            spread: SpeedMixture::from_nodes(e.ratios, vec![1.0; n])?,
            ..TrafficMember::new(&ty.name, tf, ty.train.contacts.clone(), scale, weight)
        }
        .tabulated(&band, &SpeedDistribution::Constant)?;
        let alone = TrafficTransfer::new(
            vec![TrafficMember {
                weight: 1.0,
                ..member.clone()
            }],
            v_ref,
        )?;
        let mut peak =
            traffic_peak(&alone, &SpeedDistribution::Constant, &band).map_err(context)?;
        peak.peak_frequency_hz *= scale;
        types.push(TypeState {
            name: ty.name.clone(),
            file: ty.file.clone(),
            speeds_log: ty.speeds_log.clone(),
            passes_per_day: ty.passes_per_day,
            weight,
            log_rows: ty.speeds.len(),
            mean_speed: e.mean_speed,
            wheels: ty.train.transfer.wheels().len(),
            screened: s,
            peak,
        });
        members.push(member);
    }
    let observed = TrafficTransfer::new(members, v_ref)?;
    let peak = traffic_peak(&observed, &SpeedDistribution::Constant, &band)
        .map_err(|e| in_context(e, "growth under the observed speeds of the traffic"))?;
    let screens: Vec<Screened> = types.iter().map(|x| x.screened.clone()).collect();
    let means: Vec<f64> = types.iter().map(|x| x.mean_speed).collect();
    let (ratios, weights): (Vec<f64>, Vec<f64>) = (observed.members().iter())
        .flat_map(|m| {
            let s = &m.spread;
            (s.ratios.iter().zip(&s.weights)).map(move |(&x, &p)| (x, p * m.weight))
        })
        .unzip();
    Ok(ObservedTraffic {
        screened: pooled(&screens, &means, v_ref),
        mixture: SpeedMixture::from_nodes(ratios, weights)?,
        reference_speed: v_ref,
        band,
        peak,
        log_rows: types.iter().map(|x| x.log_rows).sum(),
        state: TrafficState { types, observed },
    })
}

/// The policy of common speed ratios on the traffic ([`TrafficPolicyPass`]
/// over the site's band), the growth at constant speeds (every type at its
/// own mean) over the same band, and the mix pass of common ratios the
/// policy was verified on (for the forecast).
pub(super) fn traffic_policy(
    state: &TrafficState,
    band: &Band,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(SiteProgress),
) -> Result<(TrackPolicyReport, BandGrowth, TrafficTransfer)> {
    let o = &state.observed;
    let pass =
        TrafficPolicyPass::new(o.members().to_vec(), o.mean_speed(), limits, settings, band)?;
    let r = policy_on_band(&pass, limits, settings, &mut |iteration, relative_gap| {
        progress(SiteProgress::Policy(optimize::Progress::LpSolve {
            iteration,
            relative_gap,
        }))
    })?;
    let c = traffic_peak(pass.transfer(), &SpeedDistribution::Constant, band)?;
    Ok((r, c, pass.transfer().clone()))
}

/// The traffic's report: each type's entry and the whole's growth, under
/// the observed speeds (peak ln g_mix `log_gain` at `omega`, rad/s at
/// V_ref) and the optimal policy (`optimal_log_gain`), per real pass
/// (wear acceleration `f_acc`).
pub(super) fn traffic_reports(
    state: &TrafficState,
    (log_gain, omega): (f64, f64),
    optimal_log_gain: f64,
    f_acc: f64,
) -> (Vec<TrafficReport>, TrafficGrowth) {
    let o = &state.observed;
    let total: f64 = state.types.iter().map(|t| t.passes_per_day).sum();
    let parts: Vec<f64> = (0..state.types.len())
        .map(|i| o.member_log_gain(i, omega, 1.0))
        .collect();
    let sum: f64 = parts.iter().sum();
    let v_ref = o.mean_speed();
    let entries = (state.types.iter().zip(&parts))
        .map(|(t, &part)| TrafficReport {
            name: t.name.clone(),
            train: t.file.clone(),
            passes_per_day: t.passes_per_day,
            share_of_passes: t.weight,
            speeds_log: t.speeds_log.clone(),
            passes: t.screened.kept.len(),
            excluded_rows: t.screened.excluded.len(),
            mean_speed_ms: t.mean_speed,
            mean_speed_kmh: t.mean_speed * 3.6,
            wheels: t.wheels,
            growth_rate: t.peak.growth_rate,
            error_estimate: t.peak.error_estimate,
            peak_wavelength_m: t.peak.peak_wavelength_m,
            peak_frequency_hz: t.peak.peak_frequency_hz,
            log_growth_per_day_at_peak: total * part / f_acc,
            share_of_peak_growth: part / sum,
        })
        .collect();
    let growth = TrafficGrowth {
        passes_per_day: total,
        reference_speed_ms: v_ref,
        log_growth_per_day: total * log_gain / f_acc,
        log_growth_per_mix_pass: log_gain / f_acc,
        peak_wavelength_m: std::f64::consts::TAU * v_ref / omega,
        optimal_log_growth_per_day: total * optimal_log_gain / f_acc,
    };
    (entries, growth)
}
