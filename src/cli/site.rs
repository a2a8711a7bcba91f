//! `corrugation site`: a site assessment from measured data (issue 7):
//! growth under the observed speeds, the forecast one-third-octave
//! spectrum, the time to a limit, and the same under the optimal policy.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::formats::{
    SpeedUnit, parse_limit_spectrum, parse_roughness_profile, parse_speed_log,
};
use corrugation::growth::{GrowthOptions, growth_rate};
use corrugation::optimize::SpeedMixture;
use corrugation::pass::PassTransfer;
use corrugation::roughness::{LineSpectrum, ThirdOctaveBand, level_db};
use corrugation::site::{Crossing, LineGrowth, first_crossing};
use corrugation::speed::SpeedDistribution;
use serde::Deserialize;
use serde_json::{Value, json};

use super::common::{Format, emit, load_model, read_text, to_json, write_atomic};
use super::optimize::{PolicyFlags, assess, settings_from};
use super::plot::{Panel, Series, render_png};

/// Arguments of `corrugation site` (each may instead come from `--site`).
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Site TOML listing the inputs below (paths relative to it); flags
    /// given on the command line override it.
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Modal model TOML.
    #[arg(long, conflicts_with = "physical")]
    pub model: Option<PathBuf>,
    /// Physical parameters TOML (see examples/table1-physical.toml), derived
    /// to the modal model (Hertz contact, lumped modes, wear gain); also sets
    /// the contact length to twice the Hertz semi-axis along the rail.
    #[arg(long)]
    pub physical: Option<PathBuf>,
    /// Observed pass speeds: CSV with a header and a column speed,
    /// speed_kmh or speed_ms, or one number per line with --speed-unit
    /// (docs/formats.md).
    #[arg(long)]
    pub speeds_log: Option<PathBuf>,
    /// Unit of a column named `speed` (default km/h) or of bare numbers.
    #[arg(long, value_parser = super::growth::speed_unit_parser())]
    pub speed_unit: Option<SpeedUnit>,
    /// Measured roughness profile: CSV with x (x, x_m, x_mm) and z (z, z_m,
    /// z_mm, z_um), uniformly spaced.
    #[arg(long)]
    pub roughness: Option<PathBuf>,
    /// Wheel passes per day over the site.
    #[arg(long)]
    pub passes_per_day: Option<f64>,
    /// Limit: peak-to-peak depth (mm) of the depth band.
    #[arg(long, conflicts_with = "limit_spectrum")]
    pub limit_depth_mm: Option<f64>,
    /// Limit: spectrum CSV (wavelength_mm, level_db re 1 um) on standard
    /// one-third-octave bands.
    #[arg(long)]
    pub limit_spectrum: Option<PathBuf>,
    /// Wavelength band (mm) of the peak-to-peak depth, LO,HI (default 10,100).
    #[arg(long, value_name = "LO,HI")]
    pub depth_band_mm: Option<String>,
    /// Contact patch length (mm) below which the missing contact filter
    /// matters (default 12.5, twice Table 1's Hertz semi-axis of 6.24 mm).
    #[arg(long)]
    pub contact_length_mm: Option<f64>,
    /// Forecast horizon, years (default 50).
    #[arg(long)]
    pub horizon_years: Option<f64>,
    /// Optimal policy: lowest speed ratio (default: the observed minimum).
    #[arg(long)]
    pub min_ratio: Option<f64>,
    /// Optimal policy: highest speed ratio (default: the observed maximum).
    #[arg(long)]
    pub max_ratio: Option<f64>,
    /// Optimal policy: cap on the std of the speed ratio.
    #[arg(long)]
    pub max_std: Option<f64>,
    /// Optimal policy: speed-holding precision (std of the speed ratio).
    #[arg(long)]
    pub speed_precision: Option<f64>,
    /// Folder for report.md, site.json and site.png.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Output format on stdout (json only).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
}

/// The site TOML.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SiteFile {
    model: Option<PathBuf>,
    physical: Option<PathBuf>,
    speeds_log: Option<PathBuf>,
    speed_unit: Option<SpeedUnit>,
    roughness: Option<PathBuf>,
    passes_per_day: Option<f64>,
    limit_depth_mm: Option<f64>,
    limit_spectrum: Option<PathBuf>,
    depth_band_mm: Option<[f64; 2]>,
    contact_length_mm: Option<f64>,
    horizon_years: Option<f64>,
    min_ratio: Option<f64>,
    max_ratio: Option<f64>,
    max_std: Option<f64>,
    speed_precision: Option<f64>,
}

enum Limit {
    Depth(f64),
    Spectrum(PathBuf, Vec<(ThirdOctaveBand, f64)>),
}

fn positive(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        bail!("{name} = {v}: must be a finite number > 0")
    }
}

fn crossing_json(c: Crossing, passes_per_day: f64) -> Value {
    match c {
        Crossing::Already => {
            json!({"passes": 0.0, "days": 0.0, "note": "already at or beyond the limit"})
        }
        Crossing::After(n) => json!({"passes": n, "days": n / passes_per_day, "note": Value::Null}),
        Crossing::NotWithin(h) => json!({
            "passes": Value::Null,
            "days": Value::Null,
            "note": format!("not reached within the horizon ({h} passes, {:.1} years)", h / passes_per_day / 365.25)
        }),
    }
}

fn crossing_passes(c: Crossing) -> Option<f64> {
    match c {
        Crossing::Already => Some(0.0),
        Crossing::After(n) => Some(n),
        Crossing::NotWithin(_) => None,
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if args.format != Format::Json {
        bail!("--format {:?}: site writes json only", args.format);
    }
    let (file, base) = match &args.site {
        Some(p) => {
            let text = read_text(p)?;
            let f: SiteFile =
                toml::from_str(&text).map_err(|e| anyhow!("{}: {}", p.display(), e))?;
            let base = p.parent().map(Path::to_path_buf).unwrap_or_default();
            (f, base)
        }
        None => (SiteFile::default(), PathBuf::new()),
    };
    let rel = |p: Option<PathBuf>| p.map(|p| if p.is_absolute() { p } else { base.join(p) });
    // The model: from --model / --physical (a flag replaces the file's).
    let (model_flag, physical_flag) = if args.model.is_some() || args.physical.is_some() {
        (args.model.clone(), args.physical.clone())
    } else {
        (rel(file.model), rel(file.physical))
    };
    let (model_path, model0, hertz_contact_mm) = match (model_flag, physical_flag) {
        (Some(_), Some(_)) => bail!("model and physical: give one model source, not both"),
        (Some(p), None) => {
            let m = load_model(&p)?;
            (p, m, None)
        }
        (None, Some(p)) => {
            let params = corrugation::physical::PhysicalParameters::from_toml_str(&read_text(&p)?)
                .map_err(|e| anyhow!("{}: {e}", p.display()))?;
            let d = corrugation::physical::derive(&params)
                .map_err(|e| anyhow!("{}: {e}", p.display()))?;
            (p, d.model, Some(2e3 * d.contact.semi_axis_rolling))
        }
        (None, None) => bail!(
            "--model or --physical: a modal model TOML or physical parameters are required (flag or `model` / `physical` in the site TOML)"
        ),
    };
    let speeds_path = args
        .speeds_log
        .clone()
        .or(rel(file.speeds_log))
        .ok_or_else(|| {
            anyhow!(
                "--speeds-log: a speed log CSV is required (flag or `speeds_log` in the site TOML)"
            )
        })?;
    let roughness_path = args.roughness.clone().or(rel(file.roughness));
    let passes_per_day = positive(
        "--passes-per-day",
        args.passes_per_day.or(file.passes_per_day).ok_or_else(|| {
            anyhow!("--passes-per-day: the traffic is required (flag or `passes_per_day`)")
        })?,
    )?;
    let unit = args.speed_unit.or(file.speed_unit);
    let depth_band = match (&args.depth_band_mm, file.depth_band_mm) {
        (Some(s), _) => super::optimize::parse_range("--depth-band-mm", s)?,
        (None, Some([a, b])) => {
            if !(a > 0.0 && b > a && b.is_finite()) {
                bail!("depth_band_mm = [{a}, {b}]: need 0 < LO < HI");
            }
            (a, b)
        }
        (None, None) => (10.0, 100.0),
    };
    let contact_mm = positive(
        "--contact-length-mm",
        args.contact_length_mm
            .or(file.contact_length_mm)
            .or(hertz_contact_mm)
            .unwrap_or(12.5),
    )?;
    let horizon_years = positive(
        "--horizon-years",
        args.horizon_years.or(file.horizon_years).unwrap_or(50.0),
    )?;
    // A limit given by flag replaces the site file's limit (of either kind).
    let (depth_lim, spectrum_lim) =
        if args.limit_depth_mm.is_some() || args.limit_spectrum.is_some() {
            (args.limit_depth_mm, args.limit_spectrum.clone())
        } else {
            (file.limit_depth_mm, rel(file.limit_spectrum))
        };
    let limit = match (depth_lim, spectrum_lim) {
        (Some(_), Some(_)) => {
            bail!("--limit-depth-mm and --limit-spectrum: give one limit, not both")
        }
        (Some(d), None) => Some(Limit::Depth(positive("--limit-depth-mm", d)?)),
        (None, Some(p)) => {
            let bands = parse_limit_spectrum(&read_text(&p)?)
                .map_err(|e| anyhow!("{}: {e}", p.display()))?;
            Some(Limit::Spectrum(p, bands))
        }
        (None, None) => None,
    };

    // Observed speeds.
    let speeds = parse_speed_log(&read_text(&speeds_path)?, unit)
        .map_err(|e| anyhow!("{}: {e}", speeds_path.display()))?;
    let (dist, mean_speed) = SpeedDistribution::empirical_from_speeds(&speeds)
        .map_err(|e| anyhow!("{}: {e}", speeds_path.display()))?;
    let ratios = match &dist {
        SpeedDistribution::Empirical { ratios } => ratios.clone(),
        _ => unreachable!("empirical_from_speeds gives an empirical distribution"),
    };
    let mut model = model0.clone();
    model.mean_speed = mean_speed;
    model
        .validate()
        .map_err(|e| anyhow!("{}: {e}", model_path.display()))?;
    let f_acc = model.wear_acceleration;
    let observed = growth_rate(&model, &dist, &GrowthOptions::default())
        .map_err(|e| anyhow!("growth under the observed speeds: {e}"))?;
    let obs_mix = SpeedMixture::from_nodes(ratios.clone(), vec![1.0; ratios.len()])?;
    let (obs_lo, obs_hi) = obs_mix.range();

    // Optimal policy within the observed range (or the flags).
    let min_ratio = args.min_ratio.or(file.min_ratio).unwrap_or(obs_lo);
    let max_ratio = args.max_ratio.or(file.max_ratio).unwrap_or(obs_hi);
    let (limits, settings) = settings_from(&PolicyFlags {
        min_ratio,
        max_ratio,
        max_std: args.max_std.or(file.max_std),
        timetable: false,
        speed_precision: args.speed_precision.or(file.speed_precision).unwrap_or(0.0),
        robust_damping: None,
        robust_frequency: None,
        atoms: 0,
        tolerance: 1e-4,
    })
    .context("optimal policy limits (from the observed speed range unless given)")?;
    let opt = assess(&model, &limits, &settings)?;
    let opt_value = opt.to_value(&model, &limits, &settings);
    let p = &opt.policy;

    let tf = PassTransfer::new(&model);
    let zeta = model.min_damping_ratio();
    let db_per_np = 20.0 / std::f64::consts::LN_10; // 20 log10(e)
    let per_pass = |lg: f64| lg / f_acc;
    let obs_lg = per_pass(observed.log_gain_peak);
    let opt_lg = per_pass(p.log_growth);
    let base_lg = per_pass(opt.baseline_log_growth);
    let mut notes: Vec<String> = vec![
        format!(
            "observed speeds: {} passes, mean {:.3} m/s ({:.2} km/h) used as the mean speed V (the model says {} m/s); growth averages ln|A| over the observed speed ratios themselves (empirical distribution)",
            speeds.len(),
            mean_speed,
            mean_speed * 3.6,
            model0.mean_speed
        ),
        format!(
            "the model has no contact filter: A -> alpha = 1 + K_b at short wavelengths, so wavelengths shorter than the contact patch (~{contact_mm:.2} mm) grow at K_b = {:e} per pass ({:.3e} dB per 1000 passes) in this forecast; the real contact attenuates them, so bands flagged contact_filter_warning are overstated",
            model.wear_gain / f_acc,
            db_per_np * 1000.0 * model.wear_gain / f_acc
        ),
        "the wear gain K_b is taken as independent of speed; only the dynamics see the speed"
            .to_string(),
        "the model is linear (small-amplitude growth, the paper's own limitation): forecasts far past the limit, where deep corrugation makes the contact nonlinear or lose contact, are extrapolations of the exponential growth, not predictions"
            .to_string(),
    ];
    if f_acc != 1.0 {
        notes.push(format!(
            "the model is accelerated (wear_acceleration F = {f_acc}): rates are divided by F to give per real pass"
        ));
    }

    let mut forecast = Value::Null;
    let mut limit_json = Value::Null;
    let mut plot_panels: Vec<Panel> = Vec::new();
    let horizon = horizon_years * 365.25 * passes_per_day;
    if let Some(rp) = &roughness_path {
        let profile = parse_roughness_profile(&read_text(rp)?)
            .map_err(|e| anyhow!("{}: {e}", rp.display()))?;
        let spec = LineSpectrum::of(&profile);
        let bands = spec.resolvable_bands();
        if bands.is_empty() {
            bail!(
                "{}: the profile ({} samples at {} m) resolves no one-third-octave band",
                rp.display(),
                profile.heights.len(),
                profile.spacing
            );
        }
        let dlo = depth_band.0 * 1e-3;
        let dhi = depth_band.1 * 1e-3;
        if dlo < 4.0 * profile.spacing || dhi > spec.length() / 3.0 {
            bail!(
                "depth band {}-{} mm: outside what the profile resolves ({:.1} to {:.1} mm)",
                depth_band.0,
                depth_band.1,
                4.0 * profile.spacing * 1e3,
                spec.length() / 3.0 * 1e3
            );
        }
        let shortest = bands.last().map_or(dlo, |b| b.lower_m).min(dlo);
        let step = zeta / 8.0;
        let obs_rate = |w: f64| obs_mix.expected_log_gain(&tf, w) / f_acc;
        let opt_rate = |w: f64| p.realised.expected_log_gain(&tf, w) / f_acc;
        let obs_g = LineGrowth::new(&spec, shortest, mean_speed, step, &obs_rate);
        let opt_g = LineGrowth::new(&spec, shortest, mean_speed, step, &opt_rate);

        // Time to the limit.
        let (obs_c, opt_c, limit_desc, worst_band) = match &limit {
            Some(Limit::Depth(d)) => {
                let lim = d * 1e-3;
                let oc = first_crossing(&|n| obs_g.depth(dlo, dhi, n), lim, horizon);
                let pc = first_crossing(&|n| opt_g.depth(dlo, dhi, n), lim, horizon);
                (
                    Some(oc),
                    Some(pc),
                    json!({"kind": "depth", "peak_to_peak_mm": d, "band_mm": [depth_band.0, depth_band.1]}),
                    Value::Null,
                )
            }
            Some(Limit::Spectrum(path, lb)) => {
                let mut used = Vec::new();
                let mut skipped = Vec::new();
                for (b, l) in lb {
                    if bands.iter().any(|x| x.index == b.index) {
                        used.push((*b, *l));
                    } else {
                        skipped.push(b.nominal_mm);
                    }
                }
                if used.is_empty() {
                    bail!(
                        "{}: none of its bands is resolved by the profile",
                        path.display()
                    );
                }
                if !skipped.is_empty() {
                    notes.push(format!(
                        "limit bands not resolved by the profile, ignored: {skipped:?} mm"
                    ));
                }
                let first = |g: &LineGrowth| -> (Crossing, Option<f64>) {
                    let mut best: (Crossing, Option<f64>) =
                        (Crossing::NotWithin(horizon.ceil()), None);
                    for (b, l) in &used {
                        let c = first_crossing(&|n| g.band_level(b, n), *l, horizon);
                        let better = match (crossing_passes(c), crossing_passes(best.0)) {
                            (Some(a), Some(bb)) => a < bb,
                            (Some(_), None) => true,
                            _ => false,
                        };
                        if better {
                            best = (c, Some(b.nominal_mm));
                        }
                    }
                    best
                };
                let (oc, ob) = first(&obs_g);
                let (pc, pb) = first(&opt_g);
                (
                    Some(oc),
                    Some(pc),
                    json!({"kind": "spectrum", "file": path.display().to_string(),
                        "bands": used.iter().map(|(b, l)| json!({"nominal_mm": b.nominal_mm, "level_db": l})).collect::<Vec<_>>()}),
                    json!({"observed_nominal_mm": ob, "optimal_nominal_mm": pb}),
                )
            }
            None => (None, None, Value::Null, Value::Null),
        };
        let obs_days = obs_c.and_then(crossing_passes).map(|n| n / passes_per_day);
        if let (Some(oc), Some(pc)) = (obs_c, opt_c) {
            limit_json = json!({
                "limit": limit_desc,
                "first_band": worst_band,
                "observed": crossing_json(oc, passes_per_day),
                "optimal": crossing_json(pc, passes_per_day),
                "horizon_years": horizon_years,
            });
        }

        // Spectrum over time.
        let mut days: Vec<f64> = vec![0.0, 365.25, 2.0 * 365.25, 5.0 * 365.25, 10.0 * 365.25];
        if let Some(d) = obs_days
            && d > 0.0
            && !days.contains(&d)
        {
            days.push(d);
            days.sort_by(f64::total_cmp);
        }
        let levels = |g: &LineGrowth| -> Vec<Vec<f64>> {
            days.iter()
                .map(|d| {
                    bands
                        .iter()
                        .map(|b| g.band_level(b, d * passes_per_day))
                        .collect()
                })
                .collect()
        };
        let obs_levels = levels(&obs_g);
        let opt_levels = levels(&opt_g);
        let band_rows: Vec<Value> = bands
            .iter()
            .map(|b| {
                let wc = std::f64::consts::TAU * mean_speed / b.centre_m;
                json!({
                    "nominal_mm": b.nominal_mm,
                    "centre_m": b.centre_m,
                    "lower_m": b.lower_m,
                    "upper_m": b.upper_m,
                    "lines": spec.lines_in(b).len(),
                    "initial_db": level_db(spec.band_mean_square(b)),
                    "centre_frequency_hz": mean_speed / b.centre_m,
                    "observed_db_per_1000_passes_at_centre": db_per_np * 1000.0 * obs_rate(wc),
                    "observed_db_per_1000_passes_peak": db_per_np * 1000.0 * obs_g.peak_rate_in(b),
                    "optimal_db_per_1000_passes_at_centre": db_per_np * 1000.0 * opt_rate(wc),
                    "optimal_db_per_1000_passes_peak": db_per_np * 1000.0 * opt_g.peak_rate_in(b),
                    "contact_filter_warning": b.centre_m < contact_mm * 1e-3 * 2.0,
                })
            })
            .collect();
        let depth_now = obs_g.depth(dlo, dhi, 0.0);
        forecast = json!({
            "profile": {
                "file": rp.display().to_string(),
                "samples": profile.heights.len(),
                "spacing_m": profile.spacing,
                "length_m": spec.length(),
                "depth_band_mm": [depth_band.0, depth_band.1],
                "peak_to_peak_mm_now": depth_now * 1e3,
            },
            "bands": band_rows,
            "times_days": days,
            "observed_db": obs_levels,
            "optimal_db": opt_levels,
            "observed_peak_to_peak_mm": days.iter().map(|d| obs_g.depth(dlo, dhi, d * passes_per_day) * 1e3).collect::<Vec<_>>(),
            "optimal_peak_to_peak_mm": days.iter().map(|d| opt_g.depth(dlo, dhi, d * passes_per_day) * 1e3).collect::<Vec<_>>(),
            "method": "line spectrum of the end-matched profile (no window); each line's mean square grows by the power mean over its bin of exp(2 n ln g) (ln g sampled at relative step zeta/8); bands sum their lines; depth is the peak-to-peak of the band-limited profile rebuilt with grown amplitudes and unchanged phases",
        });
        if bands.iter().any(|b| b.centre_m < 2.0 * contact_mm * 1e-3) {
            notes.push(format!(
                "bands shorter than {} mm are within reach of the contact patch: their forecast growth (K_b per pass) ignores the contact filter the model lacks",
                2.0 * contact_mm
            ));
        }

        // Plot panels.
        let xs: Vec<f64> = bands.iter().map(|b| (b.centre_m * 1e3).log10()).collect();
        let t_last = days.len() - 1;
        let line = |label: String, v: &[f64], color| Series {
            label,
            points: xs.iter().copied().zip(v.iter().copied()).collect(),
            color,
        };
        plot_panels.push(Panel {
            title: "roughness spectrum, one-third octaves".into(),
            x_label: "log10 wavelength, mm".into(),
            y_label: "level, dB re 1 um".into(),
            series: vec![
                line("measured now".into(), &obs_levels[0], (0, 0, 0)),
                line(
                    format!("observed speeds, {:.0} days", days[t_last]),
                    &obs_levels[t_last],
                    (200, 30, 30),
                ),
                line(
                    format!("optimal policy, {:.0} days", days[t_last]),
                    &opt_levels[t_last],
                    (30, 90, 200),
                ),
            ],
            bars: vec![],
            y_range: None,
        });
        let dd: Vec<f64> = (0..=60)
            .map(|k| days[t_last] * 1.5 * k as f64 / 60.0)
            .collect();
        let mut depth_series = vec![
            Series {
                label: "observed speeds".into(),
                points: dd
                    .iter()
                    .map(|&d| (d, obs_g.depth(dlo, dhi, d * passes_per_day) * 1e3))
                    .collect(),
                color: (200, 30, 30),
            },
            Series {
                label: "optimal policy".into(),
                points: dd
                    .iter()
                    .map(|&d| (d, opt_g.depth(dlo, dhi, d * passes_per_day) * 1e3))
                    .collect(),
                color: (30, 90, 200),
            },
        ];
        if let Some(Limit::Depth(d)) = &limit {
            depth_series.push(Series {
                label: format!("limit {d} mm"),
                points: vec![(0.0, *d), (dd[dd.len() - 1], *d)],
                color: (0, 0, 0),
            });
        }
        plot_panels.push(Panel {
            title: format!(
                "peak-to-peak depth, {}-{} mm band",
                depth_band.0, depth_band.1
            ),
            x_label: "days".into(),
            y_label: "depth, mm".into(),
            series: depth_series,
            bars: vec![],
            y_range: None,
        });
    } else {
        notes.push("no roughness profile: the spectrum forecast and the time to a limit need one (--roughness)".into());
        if limit.is_some() {
            bail!(
                "a limit (--limit-depth-mm or --limit-spectrum) needs a measured profile (--roughness) to start from"
            );
        }
    }

    // Growth per pass against wavelength.
    {
        let lam: Vec<f64> = (0..=600)
            .map(|k| 0.02 * (10f64).powf(k as f64 / 600.0))
            .collect();
        let curve = |m: &SpeedMixture| -> Vec<(f64, f64)> {
            lam.iter()
                .map(|&l| {
                    let w = std::f64::consts::TAU * mean_speed / l;
                    (
                        l * 1e3,
                        db_per_np * 1000.0 * m.expected_log_gain(&tf, w) / f_acc,
                    )
                })
                .collect()
        };
        let obs_curve = curve(&obs_mix);
        let ymax = obs_curve.iter().map(|p| p.1).fold(0.0, f64::max) * 1.2;
        plot_panels.insert(
            0,
            Panel {
                title: "growth per 1000 passes".into(),
                x_label: "wavelength, mm".into(),
                y_label: "dB per 1000 passes".into(),
                series: vec![
                    Series {
                        label: format!("observed (G_r {:.3e})", observed.growth_rate),
                        points: obs_curve,
                        color: (200, 30, 30),
                    },
                    Series {
                        label: format!("optimal (G_r {:.3e})", p.growth_rate),
                        points: curve(&p.realised),
                        color: (30, 90, 200),
                    },
                ],
                bars: vec![],
                y_range: Some((-ymax, ymax)),
            },
        );
    }

    let efold = |lg: f64| {
        if lg > 0.0 {
            json!(1.0 / lg)
        } else {
            Value::Null
        }
    };
    let value = json!({
        "site": args.site.as_ref().map(|p| p.display().to_string()),
        "model": model_path.display().to_string(),
        "speeds_log": speeds_path.display().to_string(),
        "passes_per_day": passes_per_day,
        "observed": {
            "passes": speeds.len(),
            "mean_speed_ms": mean_speed,
            "mean_speed_kmh": mean_speed * 3.6,
            "speed_ratio_std": obs_mix.std(),
            "speed_ratio_range": [obs_lo, obs_hi],
            "growth_rate": observed.growth_rate,
            "growth_rate_per_real_pass": obs_lg.exp_m1(),
            "error_estimate": observed.error_estimate,
            "dominant_frequency_hz": observed.peak_frequency_hz,
            "dominant_wavelength_m": observed.peak_wavelength_m,
            "passes_per_neper": efold(obs_lg),
            "days_per_neper": efold(obs_lg).as_f64().map(|n| n / passes_per_day),
            "grind_interval_factor": if obs_lg > 0.0 && base_lg > 0.0 { json!(base_lg / obs_lg) } else { Value::Null },
        },
        "constant_speed": {
            "growth_rate": opt.baseline_log_growth.exp_m1(),
            "dominant_frequency_hz": opt.baseline_peak_hz,
            "dominant_wavelength_m": mean_speed / opt.baseline_peak_hz,
        },
        "optimal": {
            "growth_rate": p.growth_rate,
            "growth_rate_per_real_pass": opt_lg.exp_m1(),
            "dominant_frequency_hz": p.peak_frequency_hz,
            "dominant_wavelength_m": mean_speed / p.peak_frequency_hz,
            "passes_per_neper": efold(opt_lg),
            "improvement_over_observed": if opt_lg > 0.0 { json!(obs_lg / opt_lg) } else { Value::Null },
            "policy": opt_value,
        },
        "forecast": forecast,
        "time_to_limit": limit_json,
        "notes": notes,
    });
    let text = to_json(&value)?;
    if let Some(dir) = &args.out_dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create folder", dir.display()))?;
        write_atomic(&dir.join("site.json"), text.as_bytes())?;
        write_atomic(&dir.join("report.md"), report_md(&value).as_bytes())?;
        write_atomic(&dir.join("site.png"), &render_png(1800, 560, &plot_panels)?)?;
    }
    emit(&text, None)
}

fn num(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) => format!("{x:.4e}"),
        Some(x) if x.fract() == 0.0 => format!("{x:.0}"),
        Some(x) => format!("{x:.4}"),
        None => "n/a".into(),
    }
}

/// The short markdown report.
fn report_md(v: &Value) -> String {
    let o = &v["observed"];
    let p = &v["optimal"];
    let c = &v["constant_speed"];
    let mut s = String::new();
    s.push_str("# Corrugation site assessment\n\n");
    s.push_str(&format!(
        "Model `{}`, speed log `{}` ({} passes, mean {} km/h), {} passes per day.\n\n",
        v["model"].as_str().unwrap_or(""),
        v["speeds_log"].as_str().unwrap_or(""),
        o["passes"],
        num(&o["mean_speed_kmh"]),
        num(&v["passes_per_day"])
    ));
    s.push_str("## Growth rate\n\n| speeds | G_r per pass | dominant wavelength (mm) | frequency (Hz) |\n|---|---|---|---|\n");
    for (name, x) in [
        ("constant (mean speed)", c),
        ("observed", o),
        ("optimal policy", p),
    ] {
        s.push_str(&format!(
            "| {name} | {} | {:.1} | {:.1} |\n",
            num(&x["growth_rate"]),
            x["dominant_wavelength_m"].as_f64().unwrap_or(f64::NAN) * 1e3,
            x["dominant_frequency_hz"].as_f64().unwrap_or(f64::NAN)
        ));
    }
    s.push_str(&format!(
        "\nThe optimal policy (speed ratios {} to {}, mean kept) has a growth peak {}x lower than the observed speeds. It minimises the peak of g(w) (minimax), which flattens g(w) across a band of wavelengths; the time to a limit depends also on where the measured roughness lies in that band, so it can improve by less than this ratio.\n\n",
        num(&p["policy"]["limits"]["min_ratio"]),
        num(&p["policy"]["limits"]["max_ratio"]),
        num(&p["improvement_over_observed"])
    ));
    if let Some(cmp) = p["policy"]["comparisons"].as_array() {
        s.push_str("Conventional distributions within the same limits:\n\n| distribution | G_r | grind-interval factor |\n|---|---|---|\n");
        s.push_str(&format!(
            "| optimum | {} | {} |\n",
            num(&p["policy"]["growth_rate"]),
            num(&p["policy"]["grind_interval_factor"])
        ));
        for x in cmp {
            s.push_str(&format!(
                "| {}{} | {} | {} |\n",
                x["name"].as_str().unwrap_or(""),
                if x["feasible"].as_bool() == Some(false) {
                    " (outside the limits)"
                } else {
                    ""
                },
                num(&x["growth_rate"]),
                num(&x["grind_interval_factor"])
            ));
        }
        s.push('\n');
    }
    let t = &v["time_to_limit"];
    if !t.is_null() {
        s.push_str("## Time to the limit\n\n");
        s.push_str(&format!(
            "Limit: `{}`\n\n| speeds | passes | days | note |\n|---|---|---|---|\n",
            t["limit"]
        ));
        for name in ["observed", "optimal"] {
            s.push_str(&format!(
                "| {name} | {} | {} | {} |\n",
                num(&t[name]["passes"]),
                num(&t[name]["days"]),
                t[name]["note"].as_str().unwrap_or("")
            ));
        }
        s.push('\n');
    }
    let f = &v["forecast"];
    if let (Some(bands), Some(days)) = (f["bands"].as_array(), f["times_days"].as_array()) {
        s.push_str("## Roughness spectrum forecast (dB re 1 um, one-third octaves)\n\n");
        s.push_str("| band (mm) | now |");
        for d in days.iter().skip(1) {
            s.push_str(&format!(
                " observed {:.0} d | optimal {:.0} d |",
                d.as_f64().unwrap_or(0.0),
                d.as_f64().unwrap_or(0.0)
            ));
        }
        s.push_str(" contact filter? |\n|---|---|");
        for _ in days.iter().skip(1) {
            s.push_str("---|---|");
        }
        s.push_str("---|\n");
        for (i, b) in bands.iter().enumerate() {
            s.push_str(&format!(
                "| {} | {:.1} |",
                b["nominal_mm"],
                b["initial_db"].as_f64().unwrap_or(f64::NAN)
            ));
            for t in 1..days.len() {
                s.push_str(&format!(
                    " {:.1} | {:.1} |",
                    f["observed_db"][t][i].as_f64().unwrap_or(f64::NAN),
                    f["optimal_db"][t][i].as_f64().unwrap_or(f64::NAN)
                ));
            }
            s.push_str(if b["contact_filter_warning"].as_bool() == Some(true) {
                " shorter than twice the contact patch: overstated |\n"
            } else {
                " |\n"
            });
        }
        s.push('\n');
    }
    s.push_str("## Notes\n\n");
    for n in v["notes"].as_array().into_iter().flatten() {
        s.push_str(&format!("* {}\n", n.as_str().unwrap_or("")));
    }
    s.push_str("\nFiles: `site.json` (all numbers), `site.png` (growth per pass, spectrum, depth over time).\n");
    s
}
