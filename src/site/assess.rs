//! The site assessment from typed inputs: growth under the observed
//! speeds, at constant speed and under the optimal policy within the
//! limits, then (with a measured profile) the spectrum forecast and the
//! time to the limit. See the module documentation of [`crate::site`] and
//! docs/model.md, "Site assessment".

use crate::error::{Error, Result};
use crate::growth::receptance::{Band, growth_rate_on};
use crate::growth::source::{GrowthRequest, PassModel};
use crate::growth::track_report::{
    TrackModelReport, TrainReport, measured_band, tabulated, train_measured_band,
};
use crate::growth::train::{TrainPass, train_report};
use crate::growth::{GrowthOptions, grind_interval_factor, growth_rate};
use crate::optimize::track::{TrackPolicyReport, optimal_track_policy, policy_on_band};
use crate::optimize::traffic::TrafficTransfer;
use crate::optimize::train::TrainPolicyPass;
use crate::optimize::{
    self, OptimizeSettings, PolicyFlags, PolicyLimits, SpeedMixture, settings_from,
};
use crate::pass::PassTransfer;
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;
use crate::speed::SpeedDistribution;

use super::LineGrowth;
use super::dynamics::{SiteDynamics, SiteTraffic, SiteTrain, SiteTransfer};
use super::en13231::{Lines, Speeds, en13231_bands};
use super::forecast::{Rates, forecast, report_mm};
use super::inputs::{SiteInputs, SitePolicy, in_context};
use super::observed::{SiteProgress, screened_speeds, track_band, within_measured};
use super::report::{
    ConstantSpeedGrowth, CurveState, En13231Band, Forecast, LimitsFrom, LinearModel,
    ObservedGrowth, OptimalGrowth, SiteAssessment, SitePolicyReport, TrafficGrowth, TrafficReport,
};
use super::screen::Screened;
use super::traffic::{TrafficState, as_train, observed_traffic, traffic_policy, traffic_reports};

/// A growth peak: G_r, ln g, its error bound, frequency and wavelength.
struct Peak {
    growth_rate: f64,
    log_gain_peak: f64,
    error_estimate: f64,
    peak_frequency_hz: f64,
    peak_wavelength_m: f64,
}

/// The site's [`Peak`] of a growth result (a modal search's, a band
/// search's or a pass's), which all carry these five fields.
macro_rules! peak_of {
    ($g:expr) => {
        Peak {
            growth_rate: $g.growth_rate,
            log_gain_peak: $g.log_gain_peak,
            error_estimate: $g.error_estimate,
            peak_frequency_hz: $g.peak_frequency_hz,
            peak_wavelength_m: $g.peak_wavelength_m,
        }
    };
}

/// The observed speeds and the growth under them.
struct Observed {
    /// The model at the observed mean speed (a track's transfer tabulated
    /// over the band the site needs).
    model: SiteDynamics,
    mean_speed: f64,
    mixture: SpeedMixture,
    growth: Peak,
    /// The screened log.
    screened: Screened,
    /// On a track: the searched band of mean-speed frequencies.
    band: Band,
    /// Rows of the speed logs read.
    log_rows: usize,
    /// A traffic of several types: its types and observed mix pass.
    traffic: Option<Box<TrafficState>>,
}

/// The model at the mean speed `v` and the growth under `dist`.
fn growth_at(
    inputs: &SiteInputs,
    v: f64,
    dist: &SpeedDistribution,
) -> Result<(SiteDynamics, Peak, Band)> {
    let labels = &inputs.labels;
    let context = || {
        format!(
            "{} with the mean of the kept speeds of {}",
            labels.model, labels.speeds_log
        )
    };
    let observed = |e| in_context(e, "growth under the observed speeds");
    match &inputs.model {
        SiteDynamics::Modal(m) => {
            let mut model = m.clone();
            model.mean_speed = v;
            model.validate().map_err(|e| in_context(e, &context()))?;
            let g = growth_rate(&model, dist, &GrowthOptions::default()).map_err(observed)?;
            let peak = peak_of!(g);
            Ok((SiteDynamics::Modal(model), peak, Band::default()))
        }
        SiteDynamics::Track(d) => {
            let band = within_measured(track_band(inputs, v), measured_band(d), dist)?;
            let tf = d
                .transfer
                .clone()
                .with_mean_speed(v)
                .map_err(|e| in_context(e, &context()))?;
            let (tf, _) = tabulated(&tf, &band, dist).map_err(observed)?;
            let g = growth_rate_on(&tf, v, dist, &band, tf.grid_step()).map_err(observed)?;
            let peak = peak_of!(g);
            let at = TrackDerivation {
                transfer: tf,
                ..(**d).clone()
            };
            Ok((SiteDynamics::from(at), peak, band))
        }
        SiteDynamics::Train(st) => {
            let band =
                within_measured(track_band(inputs, v), train_measured_band(&st.train), dist)?;
            let at = train_at(st, v).map_err(|e| in_context(e, &context()))?;
            let (at, peak) = train_growth(at, dist, &band).map_err(observed)?;
            Ok((at, peak, band))
        }
        SiteDynamics::Traffic(_) => Err(Error::refused(
            "a traffic's growth is formed type by type (observed_traffic), not at one mean speed",
        )),
    }
}

/// The train (and its track) at the mean speed `v`.
fn train_at(st: &SiteTrain, v: f64) -> Result<SiteTrain> {
    let track = TrackDerivation {
        transfer: st.track.transfer.clone().with_mean_speed(v)?,
        ..st.track.clone()
    };
    let train = TrainDerivation {
        transfer: st.train.transfer.clone().with_mean_speed(v)?,
        ..st.train.clone()
    };
    Ok(SiteTrain {
        track,
        train,
        file: st.file.clone(),
    })
}

/// The growth of the train `st` under `dist` over `band` ([`TrainPass`],
/// as `growth --train` finds it, per train pass), and the train with its
/// rail tabulated for `dist`.
fn train_growth(
    st: SiteTrain,
    dist: &SpeedDistribution,
    band: &Band,
) -> Result<(SiteDynamics, Peak)> {
    let request = GrowthRequest::named("observed");
    let pass = TrainPass::new(&st.track, &st.train, band, dist, &request)?;
    let g = pass.peak(dist)?;
    let peak = peak_of!(g);
    let train = TrainDerivation {
        transfer: pass.transfer().clone(),
        ..st.train.clone()
    };
    let at = SiteTrain { train, ..st };
    Ok((SiteDynamics::Train(Box::new(at)), peak))
}

fn observed_growth(inputs: &SiteInputs) -> Result<Observed> {
    if let SiteDynamics::Traffic(t) = &inputs.model {
        let o = observed_traffic(inputs, t)?;
        let track = TrackDerivation {
            transfer: t
                .track
                .transfer
                .clone()
                .with_mean_speed(o.reference_speed)?,
            ..t.track.clone()
        };
        let model = SiteDynamics::Traffic(Box::new(SiteTraffic {
            track,
            types: t.types.clone(),
        }));
        let g = &o.peak;
        return Ok(Observed {
            model,
            mean_speed: o.reference_speed,
            mixture: o.mixture,
            growth: peak_of!(g),
            screened: o.screened,
            band: o.band,
            log_rows: o.log_rows,
            traffic: Some(Box::new(o.state)),
        });
    }
    let labels = &inputs.labels;
    let screened = screened_speeds(inputs)?;
    let empirical = SpeedDistribution::empirical_from_speeds(&screened.kept)
        .map_err(|e| in_context(e, &labels.speeds_log))?;
    let dist = empirical.distribution();
    let (model, growth, band) = growth_at(inputs, empirical.mean_speed, &dist)?;
    let n = empirical.ratios.len();
    let mixture = SpeedMixture::from_nodes(empirical.ratios, vec![1.0; n])?;
    Ok(Observed {
        model,
        mean_speed: empirical.mean_speed,
        mixture,
        growth,
        screened,
        band,
        log_rows: inputs.speeds.len(),
        traffic: None,
    })
}

/// The policy's [min_ratio, max_ratio]: given, or the tail quantiles of
/// the kept speeds over their mean `mean_speed` (m/s).
pub(super) fn policy_ratios(p: &SitePolicy, screened: &Screened, mean_speed: f64) -> (f64, f64) {
    let (qlo, qhi) = screened.quantiles;
    (
        p.min_ratio.unwrap_or(qlo / mean_speed),
        p.max_ratio.unwrap_or(qhi / mean_speed),
    )
}

/// The optimal policy's limits and settings: the ratios of [`policy_ratios`]
/// with the site's spread cap and speed precision.
pub(super) fn policy_settings(
    p: &SitePolicy,
    screened: &Screened,
    mean_speed: f64,
) -> Result<(PolicyLimits, OptimizeSettings)> {
    let (lo, hi) = policy_ratios(p, screened, mean_speed);
    let flags = PolicyFlags {
        max_std: p.max_std,
        speed_precision: p.speed_precision,
        ..PolicyFlags::within(lo, hi)
    };
    settings_from(&flags).map_err(|e| {
        in_context(
            e,
            "optimal policy limits (from the observed speed range unless given)",
        )
    })
}

/// The optimal policy, on a modal model or a track, as the site uses it.
struct Policy {
    /// ln g at constant speed (the mean), and its peak frequency, Hz.
    baseline_log_growth: f64,
    baseline_peak_hz: f64,
    /// The verified peak of the realised policy: ln g, G_r, frequency Hz.
    log_growth: f64,
    growth_rate: f64,
    peak_frequency_hz: f64,
    /// The policy as driven.
    realised: SpeedMixture,
    /// Its limits on the speed ratio.
    min_ratio: f64,
    max_ratio: f64,
    report: SitePolicyReport,
    /// On a traffic: the mix pass of common speed ratios the policy holds
    /// on (its rails tabulated over the policy's ratios).
    common: Option<TrafficTransfer>,
}

fn optimal_policy(
    inputs: &SiteInputs,
    obs: &Observed,
    progress: &mut dyn FnMut(SiteProgress),
) -> Result<Policy> {
    let (limits, settings) = policy_settings(&inputs.policy, &obs.screened, obs.mean_speed)?;
    match &obs.model {
        SiteDynamics::Modal(m) => {
            let a = optimize::assess_with_progress(m, &limits, &settings, &mut |s| {
                progress(SiteProgress::Policy(s))
            })?;
            Ok(Policy {
                baseline_log_growth: a.baseline.log_growth,
                baseline_peak_hz: a.baseline.peak_frequency_hz,
                log_growth: a.policy.log_growth,
                growth_rate: a.policy.growth_rate,
                peak_frequency_hz: a.policy.peak_frequency_hz,
                realised: a.policy.realised.clone(),
                min_ratio: a.limits.min_ratio,
                max_ratio: a.limits.max_ratio,
                report: SitePolicyReport::Modal(Box::new(a.report())),
                common: None,
            })
        }
        SiteDynamics::Track(d) => track_policy(d, obs, &limits, &settings),
        SiteDynamics::Train(st) => train_policy(st, obs, &limits, &settings, progress),
        SiteDynamics::Traffic(_) => {
            refuse_precision(&settings)?;
            let state = obs
                .traffic
                .as_deref()
                .ok_or_else(|| Error::refused("a traffic's policy needs its observed types"))?;
            let (r, c, common) = traffic_policy(state, &obs.band, &limits, &settings, progress)?;
            let mut p = band_policy(r, c.log_gain_peak, c.peak_frequency_hz)?;
            p.common = Some(common);
            Ok(p)
        }
    }
}

/// Refuses a speed precision on dynamics without modes (a track, a train).
fn refuse_precision(settings: &OptimizeSettings) -> Result<()> {
    if settings.speed_precision > 0.0 {
        return Err(Error::invalid(
            "speed_precision",
            settings.speed_precision,
            "must be 0 on a track: the site forecasts the policy's atoms as driven, and the smeared policy of a track is not reported by the optimisation",
        ));
    }
    Ok(())
}

/// The policy of train speeds ([`TrainPolicyPass`], as `optimize --train`
/// finds it), its atoms as the policy driven; the constant-speed baseline by
/// the adaptive growth analysis over the same band.
fn train_policy(
    st: &SiteTrain,
    obs: &Observed,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(SiteProgress),
) -> Result<Policy> {
    refuse_precision(settings)?;
    let pass = TrainPolicyPass::new(&st.track, &st.train, limits, settings, &obs.band)?;
    let r = policy_on_band(&pass, limits, settings, &mut |iteration, relative_gap| {
        progress(SiteProgress::Policy(optimize::Progress::LpSolve {
            iteration,
            relative_gap,
        }))
    })?;
    let tf = &st.train.transfer;
    let c = growth_rate_on(
        tf,
        obs.mean_speed,
        &SpeedDistribution::Constant,
        &obs.band,
        tf.receptance_step(),
    )?;
    band_policy(r, c.log_gain_peak, c.peak_frequency_hz)
}

/// The site's policy of a band policy report `r` with the constant-speed
/// baseline ln g `base` at `base_hz`.
fn band_policy(r: TrackPolicyReport, base: f64, base_hz: f64) -> Result<Policy> {
    let realised = SpeedMixture::from_nodes(r.speed_ratio.clone(), r.probability.clone())?;
    Ok(Policy {
        baseline_log_growth: base,
        baseline_peak_hz: base_hz,
        log_growth: r.log_growth,
        growth_rate: r.growth_rate,
        peak_frequency_hz: r.peak_frequency_hz,
        realised,
        min_ratio: r.min_ratio,
        max_ratio: r.max_ratio,
        report: SitePolicyReport::Track(Box::new(r)),
        common: None,
    })
}

/// The policy on a track ([`optimal_track_policy`]), its atoms as the
/// policy driven; the constant-speed baseline by the adaptive growth
/// analysis over the same band.
fn track_policy(
    d: &TrackDerivation,
    obs: &Observed,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<Policy> {
    refuse_precision(settings)?;
    let r = optimal_track_policy(d, limits, settings, &obs.band)?;
    let tf = &d.transfer;
    let c = growth_rate_on(
        tf,
        obs.mean_speed,
        &SpeedDistribution::Constant,
        &obs.band,
        tf.grid_step(),
    )?;
    band_policy(r, c.log_gain_peak, c.peak_frequency_hz)
}

/// The notes that hold for every site.
fn general_notes(inputs: &SiteInputs, obs: &Observed) -> Vec<String> {
    let model = &obs.model;
    let f_acc = model.wear_acceleration();
    let mut notes = vec![
        format!(
            "observed speeds: {} passes, mean {:.3} m/s ({:.2} km/h) used as the mean speed V (the model says {} m/s); growth averages ln|A| over the observed speed ratios themselves (empirical distribution)",
            obs.screened.kept.len(),
            obs.mean_speed,
            obs.mean_speed * 3.6,
            inputs.model.mean_speed()
        ),
        filter_note(inputs, model),
        "the wear gain K_b is taken as independent of speed; only the dynamics see the speed"
            .to_string(),
        "the model is linear (small-amplitude growth, the paper's own limitation): forecasts far past the limit, where deep corrugation makes the contact nonlinear or lose contact, are extrapolations of the exponential growth, not predictions"
            .to_string(),
    ];
    if let SiteDynamics::Track(d) = model {
        notes.push(format!(
            "the model is a track (receptances, no modes): A = 1 + K_b H(k)^2 / (1 + k_c (G_w + G_r)) with the rail's receptance at one fixed position along the bay ({}), the coupling of neighbouring wheels through the rail left out; the contact spring is undamped, the damping is the track's loss factors",
            d.contact_position
        ));
    }
    if let SiteDynamics::Train(st) = model {
        notes.push(train_note(st));
    }
    if let SiteDynamics::Traffic(t) = model {
        notes.push(traffic_note(t, obs.mean_speed));
    }
    if f_acc != 1.0 {
        notes.push(format!(
            "the model is accelerated (wear_acceleration F = {f_acc}): rates are divided by F to give per real pass"
        ));
    }
    notes
}

/// The note on a train: what a pass and `passes_per_day` count.
fn train_note(st: &SiteTrain) -> String {
    let tf = &st.train.transfer;
    format!(
        "the model is a train of {} wheel{} ({}, {:.3} m from the first wheel to the last) on the track, coupled through the rail's transfer receptance at one fixed position of the first wheel ({}): a pass is a train pass (one speed per train), every growth rate is per train pass (growth_rate_per_wheel = expm1(ln(1 + G_r) / N)), passes_per_day counts train passes a day, and the linear limit of a band is the smallest wheel's; the forecast samples ln g over each line's bin at the train's wavelength step (1/8 rad of the phase k (s_N - s_1), not zeta/8)",
        tf.wheels().len(),
        if tf.wheels().len() == 1 { "" } else { "s" },
        if st.file.is_empty() {
            st.train.train.name().unwrap_or("train").to_string()
        } else {
            st.file.clone()
        },
        tf.length(),
        st.track.contact_position
    )
}

/// The note on a traffic: what a pass, the mean speed and `passes_per_day`
/// are.
fn traffic_note(t: &SiteTraffic, v_ref: f64) -> String {
    let names: Vec<String> = (t.types.iter())
        .map(|x| format!("{} ({} passes a day)", x.name, x.passes_per_day))
        .collect();
    format!(
        "the traffic is {} train types on the track, {}: each type runs at its own mean speed V_i from its own speed log and is averaged over its own speed ratios; a pass is one mix pass (the types weighted by their shares of the passes), every growth rate is per mix pass, passes_per_day counts the N = {} train passes a day of all types (the forecast grows the profile by the per-day growth N ln g_mix), and frequencies are at the reference speed V_ref = {:.3} m/s (the pass-weighted mean of the types' mean speeds); the policy is one distribution of speed ratios common to every type (each at a V_i), and a band's linear limit is the smallest over the types' wheels (see traffic and traffic_growth)",
        t.types.len(),
        names.join(", "),
        t.passes_per_day(),
        v_ref
    )
}

/// The note on the contact filter: what the model has, and what follows
/// for short wavelengths.
fn filter_note(inputs: &SiteInputs, model: &SiteDynamics) -> String {
    let f_acc = model.wear_acceleration();
    let db_per_np = 20.0 / std::f64::consts::LN_10; // 20 log10(e)
    if model.filter().name() == "none" {
        format!(
            "the model has no contact filter: A -> alpha = 1 + K_b at short wavelengths, so wavelengths shorter than the contact patch (~{:.2} mm) grow at K_b = {:e} per pass ({:.3e} dB per 1000 passes) in this forecast; the real contact attenuates them, so bands flagged contact_filter_warning are overstated",
            report_mm(inputs.contact_length_m),
            model.wear_gain() / f_acc,
            db_per_np * 1000.0 * model.wear_gain() / f_acc
        )
    } else {
        format!(
            "the model applies the Hertz contact filter H(k) = 3 j1(k a) / (k a) twice (the profile seen, the wear laid, weighted by the pressure): A -> 1 at wavelengths much shorter than the contact patch (~{:.2} mm), so no band is flagged contact_filter_warning",
            report_mm(inputs.contact_length_m)
        )
    }
}

/// 1 / ln g where ln g > 0 (passes per neper), else `None`.
fn passes_per_neper(log_growth_per_pass: f64) -> Option<f64> {
    (log_growth_per_pass > 0.0).then(|| 1.0 / log_growth_per_pass)
}

/// Where the policy limits of `opt` come from.
fn limits_from(inputs: &SiteInputs, obs: &Observed, l: &Policy) -> LimitsFrom {
    let from = |given: bool, q: &str| {
        if given {
            "given".to_string()
        } else {
            format!("{q} quantile of the kept speeds")
        }
    };
    let v = obs.mean_speed;
    let (lo, hi) = (l.min_ratio * v, l.max_ratio * v);
    LimitsFrom {
        min_ratio: l.min_ratio,
        max_ratio: l.max_ratio,
        min_from: from(inputs.policy.min_ratio.is_some(), "0.5 %"),
        max_from: from(inputs.policy.max_ratio.is_some(), "99.5 %"),
        speed_range_kmh: [lo * 3.6, hi * 3.6],
        passes_below: obs.screened.kept.iter().filter(|&&s| s < lo).count(),
        passes_above: obs.screened.kept.iter().filter(|&&s| s > hi).count(),
    }
}

fn observed_report(inputs: &SiteInputs, obs: &Observed, opt: &Policy) -> ObservedGrowth {
    let f_acc = obs.model.wear_acceleration();
    let lg = obs.growth.log_gain_peak / f_acc;
    let base = opt.baseline_log_growth / f_acc;
    let (lo, hi) = obs.mixture.range();
    ObservedGrowth {
        passes: obs.screened.kept.len(),
        log_rows: obs.log_rows,
        excluded_rows: obs.screened.excluded.clone(),
        outlier_rule: obs.screened.rule.clone(),
        limits_from: limits_from(inputs, obs, opt),
        mean_speed_ms: obs.mean_speed,
        mean_speed_kmh: obs.mean_speed * 3.6,
        speed_ratio_std: obs.mixture.std(),
        speed_ratio_range: [lo, hi],
        growth_rate: obs.growth.growth_rate,
        growth_rate_per_real_pass: lg.exp_m1(),
        error_estimate: obs.growth.error_estimate,
        dominant_frequency_hz: obs.growth.peak_frequency_hz,
        dominant_wavelength_m: obs.growth.peak_wavelength_m,
        passes_per_neper: passes_per_neper(lg),
        days_per_neper: passes_per_neper(lg).map(|n| n / inputs.passes_per_day),
        grind_interval_factor: grind_interval_factor(base, lg).factor,
        growth_rate_per_wheel: per_wheel(&obs.model, obs.growth.log_gain_peak),
    }
}

/// A train's G_r per wheel of ln g per model pass `log_gain`:
/// expm1(ln g / N); `None` without a train.
fn per_wheel(model: &SiteDynamics, log_gain: f64) -> Option<f64> {
    model
        .is_train()
        .then(|| (log_gain / model.wheels() as f64).exp_m1())
}

/// The notes on the rows left out and on the policy limits.
fn screening_notes(obs: &Observed, limits: &LimitsFrom) -> Vec<String> {
    let s = &obs.screened;
    let r = &s.rule;
    let mut notes = Vec::new();
    if !s.excluded.is_empty() {
        let listed: Vec<String> = s
            .excluded
            .iter()
            .take(20)
            .map(|e| format!("row {} ({:.1} km/h)", e.row, e.speed_kmh))
            .collect();
        let more = s.excluded.len().saturating_sub(listed.len());
        notes.push(format!(
            "{} of {} rows of the speed log left out of every result as outliers, farther than {} interquartile ranges ({:.2} km/h) from the median {:.2} km/h (kept {:.1} to {:.1} km/h): {}{}",
            s.excluded.len(),
            s.excluded.len() + s.kept.len(),
            r.iqr_multiple,
            r.iqr_kmh,
            r.median_kmh,
            r.kept_range_kmh[0],
            r.kept_range_kmh[1],
            listed.join(", "),
            if more > 0 {
                format!(" and {more} more (all in observed.excluded_rows)")
            } else {
                String::new()
            }
        ));
    }
    notes.push(format!(
        "optimal policy limits: speed ratios {:.4} ({}) to {:.4} ({}), {:.1} to {:.1} km/h; kept passes slower: {}, faster: {}",
        limits.min_ratio,
        limits.min_from,
        limits.max_ratio,
        limits.max_from,
        limits.speed_range_kmh[0],
        limits.speed_range_kmh[1],
        limits.passes_below,
        limits.passes_above
    ));
    notes
}

fn optimal_report(obs: &Observed, p: Policy) -> OptimalGrowth {
    let f_acc = obs.model.wear_acceleration();
    let lg = p.log_growth / f_acc;
    let obs_lg = obs.growth.log_gain_peak / f_acc;
    OptimalGrowth {
        growth_rate: p.growth_rate,
        growth_rate_per_real_pass: lg.exp_m1(),
        dominant_frequency_hz: p.peak_frequency_hz,
        dominant_wavelength_m: obs.mean_speed / p.peak_frequency_hz,
        passes_per_neper: passes_per_neper(lg),
        improvement_over_observed: (lg > 0.0).then(|| obs_lg / lg),
        growth_rate_per_wheel: per_wheel(&obs.model, p.log_growth),
        policy: p.report,
    }
}

/// [`assess_with_progress`] without a progress display.
///
/// # Example
///
/// The example model under five observed speeds, 78 to 82 km/h, 1200
/// passes a day, no profile. At constant speed G_r = 2.337e-5 at 298.15 Hz
/// (docs/model.md, "Results on the Table-1-like example model"); the
/// observed spread lowers it to 7.62e-6, a grind interval 3.07 times as
/// long, and the optimal policy within the observed range to 4.77e-6.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::site::{SiteInputs, assess};
/// let kmh = [78.0, 79.0, 80.0, 81.0, 82.0];
/// let speeds: Vec<f64> = kmh.iter().map(|v| v / 3.6).collect();
/// let inputs = SiteInputs::new(ModalModel::example(2e-7), speeds, 1200.0);
/// let a = assess(&inputs).unwrap();
/// assert!((a.observed.mean_speed_kmh - 80.0).abs() < 1e-12);
/// let c = &a.constant_speed;
/// assert!((c.growth_rate / 2.337e-5 - 1.0).abs() < 1e-3);
/// assert!((c.dominant_frequency_hz - 298.15).abs() < 0.01);
/// assert!((a.observed.growth_rate / 7.62e-6 - 1.0).abs() < 1e-3);
/// assert!((a.observed.grind_interval_factor.unwrap() / 3.067 - 1.0).abs() < 1e-3);
/// assert!((a.optimal.growth_rate / 4.77e-6 - 1.0).abs() < 1e-2);
/// assert!(a.forecast.is_none() && a.time_to_limit.is_none());
/// ```
pub fn assess(inputs: &SiteInputs) -> Result<SiteAssessment> {
    assess_with_progress(inputs, &mut |_| {})
}

/// The site assessment: growth under the observed speeds (their empirical
/// distribution, eq 13, their mean the mean speed V), at constant speed,
/// and under the optimal policy within [`SiteInputs::policy`]
/// ([`crate::optimize::assess`]); with a profile, the spectrum forecast of
/// [`LineGrowth`](super::LineGrowth) and the time to the limit
/// ([`first_crossing`](super::first_crossing)). `progress` is told each
/// stage.
///
/// # Example
///
/// The speeds of [`assess`]'s example over a synthetic profile: 1 m at
/// 2 mm spacing holding a 1 um rms sinusoid of 71.4 mm wavelength (14
/// periods, 311 Hz at 80 km/h, near the observed growth peak of 305.8 Hz),
/// and a depth limit of 0.01 mm in the 10-100 mm band. Now the 80 mm band
/// is at 0 dB re 1 um and the depth is 2 sqrt(2) um; the observed speeds
/// reach the limit after 326128 passes (271.8 days), the optimal policy
/// (whose growth peak is lower but wider) after 300.2 days. The growth
/// curve at the observed peak is 20 log10(e) 1000 ln(1 + G_r) dB per 1000
/// passes.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::roughness::Profile;
/// use corrugation::site::{Limit, SiteInputs, SiteProgress, assess_with_progress};
/// let speeds: Vec<f64> = [78.0, 79.0, 80.0, 81.0, 82.0].iter().map(|v| v / 3.6).collect();
/// let (n, dx, periods, amp) = (500, 2e-3, 14.0, 2f64.sqrt() * 1e-6);
/// let x: Vec<f64> = (0..n).map(|j| j as f64 * dx).collect();
/// let z: Vec<f64> = (0..n)
///     .map(|j| amp * (std::f64::consts::TAU * periods * (j as f64 + 0.5) / n as f64).cos())
///     .collect();
/// let mut inputs = SiteInputs::new(ModalModel::example(2e-7), speeds, 1200.0);
/// inputs.profile = Some(Profile::from_samples(&x, &z).unwrap());
/// inputs.limit = Some(Limit::Depth(0.01e-3));
/// let mut forecasting = false;
/// let a = assess_with_progress(&inputs, &mut |s| forecasting |= s == SiteProgress::Forecast)
///     .unwrap();
/// assert!(forecasting);
/// let f = a.forecast.as_ref().unwrap();
/// let b80 = f.bands.iter().find(|b| b.nominal_mm == 80.0).unwrap();
/// assert!(b80.initial_db.abs() < 1e-9);
/// assert!((f.profile.peak_to_peak_mm_now / 2.828e-3 - 1.0).abs() < 1e-3);
/// let t = a.time_to_limit.as_ref().unwrap();
/// assert_eq!(t.observed.passes, Some(326128.0));
/// assert!((t.observed.days.unwrap() - 271.77).abs() < 0.01);
/// assert!((t.optimal.days.unwrap() - 300.18).abs() < 0.01);
/// // The curves of the plots: the depth now, and the growth at the peak.
/// assert_eq!(a.depth_mm(&[0.0]).unwrap().observed_mm[0], f.profile.peak_to_peak_mm_now);
/// let g = a.growth_db_per_1000_passes(&[a.observed.dominant_wavelength_m]);
/// let at_peak = 20.0 * std::f64::consts::LOG10_E * 1000.0 * a.observed.growth_rate.ln_1p();
/// assert!((g.observed_db[0] / at_peak - 1.0).abs() < 1e-9);
/// // The JSON of `corrugation site`.
/// assert_eq!(a.to_value()["time_to_limit"]["observed"]["passes"], 326128.0);
/// ```
///
/// Errors: invalid inputs (a limit without a profile, a profile that
/// resolves no band or not the depth band, a limit spectrum with no band
/// the profile resolves), an observed range that does not hold the mean
/// ratio 1 (equal speeds), and the errors of the growth analysis and the
/// optimisation.
pub fn assess_with_progress(
    inputs: &SiteInputs,
    progress: &mut dyn FnMut(SiteProgress),
) -> Result<SiteAssessment> {
    inputs.validate()?;
    if let Some(one) = as_train(inputs) {
        return one_type(inputs, &one, progress);
    }
    let plan = inputs
        .profile
        .as_ref()
        .map(|p| super::forecast::Plan::new(inputs, p))
        .transpose()?;
    progress(SiteProgress::ObservedGrowth);
    let obs = observed_growth(inputs)?;
    let opt = optimal_policy(inputs, &obs, progress)?;
    progress(SiteProgress::Forecast);
    let mut notes = general_notes(inputs, &obs);
    let observed = observed_report(inputs, &obs, &opt);
    notes.extend(screening_notes(&obs, &observed.limits_from));
    let (transfer, observed_transfer, observed_mixture) = site_transfers(&obs, &opt);
    let wear_acceleration = obs.model.wear_acceleration();
    let rates = Rates {
        transfer: &transfer,
        observed_transfer: &observed_transfer,
        observed: &observed_mixture,
        optimal: &opt.realised,
        wear_acceleration,
        mean_speed: obs.mean_speed,
        has_wheel_load: obs.model.wheel_load().is_some(),
        filtered: obs.model.filter().name() != "none",
    };
    let unknown = (LinearModel::Unknown, LinearModel::Unknown);
    let (forecast, time_to_limit, lines, ends) = match &plan {
        Some(plan) => {
            let f = forecast(inputs, plan, &rates, &mut notes);
            (Some(f.forecast), f.time_to_limit, Some(f.lines), f.ends)
        }
        None => {
            notes.push("no roughness profile: the spectrum forecast and the time to a limit need one (--roughness)".into());
            (None, None, None, unknown)
        }
    };
    let en13231_bands = en_bands(inputs, &rates, lines.as_ref(), forecast.as_ref(), ends);
    let (track, train, train_file) = model_reports(&obs);
    let constant_speed = constant_speed_of(&obs, &opt);
    let realised = opt.realised.clone();
    let (traffic, traffic_growth) = traffic_of(inputs, &obs, &opt);
    Ok(SiteAssessment {
        site: inputs.labels.site.clone(),
        model: inputs.labels.model.clone(),
        speeds_log: inputs.labels.speeds_log.clone(),
        passes_per_day: inputs.passes_per_day,
        observed,
        constant_speed,
        optimal: optimal_report(&obs, opt),
        forecast,
        time_to_limit,
        track,
        wheels: obs.model.is_train().then(|| obs.model.wheels()),
        train,
        train_file,
        traffic,
        traffic_growth,
        en13231_bands,
        notes,
        curves: CurveState {
            transfer,
            observed_transfer,
            optimal: realised,
            observed: observed_mixture,
            mean_speed: obs.mean_speed,
            wear_acceleration,
            lines,
            passes_per_day: inputs.passes_per_day,
            ends,
            horizon_days: inputs.horizon_years * 365.25,
        },
    })
}

/// A traffic of one type (`inputs`) assessed as its train (`one`, the
/// inputs of `train =`), its `traffic` entry named as the type.
fn one_type(
    inputs: &SiteInputs,
    one: &SiteInputs,
    progress: &mut dyn FnMut(SiteProgress),
) -> Result<SiteAssessment> {
    let mut a = assess_with_progress(one, progress)?;
    if let (SiteDynamics::Traffic(t), Some(entries)) = (&inputs.model, a.traffic.as_mut()) {
        entries[0].name = t.types[0].name.clone();
    }
    Ok(a)
}

/// The growth at constant speed: the policy's baseline.
fn constant_speed_of(obs: &Observed, opt: &Policy) -> ConstantSpeedGrowth {
    ConstantSpeedGrowth {
        growth_rate: opt.baseline_log_growth.exp_m1(),
        dominant_frequency_hz: opt.baseline_peak_hz,
        dominant_wavelength_m: obs.mean_speed / opt.baseline_peak_hz,
        growth_rate_per_wheel: per_wheel(&obs.model, opt.baseline_log_growth),
    }
}

/// The pass transfers of the site at the observed mean speed, that of
/// the optimal policy and that of the observed speeds, and the mixture
/// the observed one is averaged over: one transfer and the observed
/// ratios; on a traffic the mix pass of common ratios (as the policy
/// verified it) and the observed mix pass, whose types carry their own
/// ratios, at the common ratio 1.
fn site_transfers(obs: &Observed, opt: &Policy) -> (SiteTransfer, SiteTransfer, SpeedMixture) {
    if let (Some(state), Some(common)) = (&obs.traffic, &opt.common) {
        return (
            SiteTransfer::Traffic(Box::new(common.clone())),
            SiteTransfer::Traffic(Box::new(state.observed.clone())),
            SpeedMixture::atom(1.0),
        );
    }
    let t = site_transfer(&obs.model);
    (t.clone(), t, obs.mixture.clone())
}

/// The `traffic` and `traffic_growth` of the report: a traffic's types, or
/// the one entry of a train (`train =`: the site's own figures, share 1);
/// none without a train.
fn traffic_of(
    inputs: &SiteInputs,
    obs: &Observed,
    opt: &Policy,
) -> (Option<Vec<TrafficReport>>, Option<TrafficGrowth>) {
    let f_acc = obs.model.wear_acceleration();
    let g = &obs.growth;
    let omega = std::f64::consts::TAU * g.peak_frequency_hz;
    if let Some(state) = &obs.traffic {
        let (e, t) = traffic_reports(state, (g.log_gain_peak, omega), opt.log_growth, f_acc);
        return (Some(e), Some(t));
    }
    let SiteDynamics::Train(st) = &obs.model else {
        return (None, None);
    };
    let n = inputs.passes_per_day;
    let v = obs.mean_speed;
    let entry = TrafficReport {
        name: (st.train.train.name().map(str::to_string)).unwrap_or_else(|| st.file.clone()),
        train: st.file.clone(),
        passes_per_day: n,
        share_of_passes: 1.0,
        speeds_log: inputs.labels.speeds_log.clone(),
        passes: obs.screened.kept.len(),
        excluded_rows: obs.screened.excluded.len(),
        mean_speed_ms: v,
        mean_speed_kmh: v * 3.6,
        wheels: st.train.transfer.wheels().len(),
        growth_rate: g.growth_rate,
        error_estimate: g.error_estimate,
        peak_wavelength_m: g.peak_wavelength_m,
        peak_frequency_hz: g.peak_frequency_hz,
        log_growth_per_day_at_peak: n * g.log_gain_peak / f_acc,
        share_of_peak_growth: 1.0,
    };
    let growth = TrafficGrowth {
        passes_per_day: n,
        reference_speed_ms: v,
        log_growth_per_day: n * g.log_gain_peak / f_acc,
        log_growth_per_mix_pass: g.log_gain_peak / f_acc,
        peak_wavelength_m: g.peak_wavelength_m,
        optimal_log_growth_per_day: n * opt.log_growth / f_acc,
    };
    (Some(vec![entry]), Some(growth))
}

/// The pass transfer of the site's model at the observed mean speed.
fn site_transfer(model: &SiteDynamics) -> SiteTransfer {
    match model {
        SiteDynamics::Modal(m) => SiteTransfer::Modal(PassTransfer::new(m), Box::new(m.clone())),
        SiteDynamics::Track(d) => SiteTransfer::Track(Box::new(d.transfer.clone()), d.contact.load),
        SiteDynamics::Train(st) => SiteTransfer::Train(
            Box::new(st.train.transfer.clone()),
            st.train.contacts.clone(),
        ),
        SiteDynamics::Traffic(t) => {
            SiteTransfer::Track(Box::new(t.track.transfer.clone()), t.track.contact.load)
        }
    }
}

/// The EN 13231-3 bands ([`super::en13231`]) under the observed speeds and
/// the optimal policy of `rates`, with the forecast's line growth where
/// there is a profile.
fn en_bands(
    inputs: &SiteInputs,
    rates: &Rates,
    lines: Option<&(LineGrowth, LineGrowth, (f64, f64))>,
    forecast: Option<&Forecast>,
    ends: (LinearModel, LinearModel),
) -> Vec<En13231Band> {
    let speeds = |transfer, mixture| Speeds {
        transfer,
        mixture,
        wear_acceleration: rates.wear_acceleration,
    };
    let ppd = inputs.passes_per_day;
    let lines = lines.zip(forecast).map(|((o, p, _), f)| Lines {
        observed: o,
        optimal: p,
        times_days: &f.times_days,
        passes_per_day: ppd,
        horizon_passes: inputs.horizon_years * 365.25 * ppd,
        ends,
    });
    en13231_bands(
        &speeds(rates.observed_transfer, rates.observed),
        &speeds(rates.transfer, rates.optimal),
        rates.mean_speed,
        lines.as_ref(),
        inputs.en13231_limits_m,
    )
}

/// The site's `track`, `train` and `train_file` of its model at the
/// observed mean speed.
fn model_reports(
    obs: &Observed,
) -> (
    Option<TrackModelReport>,
    Option<TrainReport>,
    Option<String>,
) {
    match &obs.model {
        SiteDynamics::Track(d) => (
            Some(TrackModelReport::of(d, &d.transfer, None, &obs.band)),
            None,
            None,
        ),
        SiteDynamics::Train(st) => (
            Some(TrackModelReport::of(
                &st.track,
                &st.track.transfer,
                None,
                &obs.band,
            )),
            Some(train_report(&st.train, &st.train.transfer, &obs.band)),
            Some(st.file.clone()),
        ),
        SiteDynamics::Traffic(t) => (
            Some(TrackModelReport::of(
                &t.track,
                &t.track.transfer,
                None,
                &obs.band,
            )),
            None,
            None,
        ),
        SiteDynamics::Modal(_) => (None, None, None),
    }
}
