//! `corrugation site`: a site assessment from measured data (issue 7):
//! growth under the observed speeds, the forecast one-third-octave
//! spectrum, the time to a limit, and the same under the optimal policy.
//!
//! The assessment is the library's ([`corrugation::site::assess`]); this
//! file reads the site TOML, the flags and the files into
//! [`SiteInputs`], and writes the JSON, the markdown report and the plot
//! from the [`SiteAssessment`].

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};
use clap::Args as ClapArgs;
use corrugation::formats::SpeedUnit;
use corrugation::site::{
    SiteAssessment, SiteError, SiteFile, SiteInputs, SiteKey, assess_with_progress, estimate_work,
    markdown,
};

use super::budget::BudgetArgs;
use super::common::{POLICY_FLAGS, emit, read_text, to_json, with_flags};
use super::optimize::{json_only, spinner};
use super::output::Outputs;
use super::response::TableFormat;
use corrugation_io::parse::parse_range;
use corrugation_io::report::site_progress;
use corrugation_io::work::{self, TRAIN_SITE_SECONDS};
use corrugation_render::{Arrangement, PlotFormat};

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
    /// to the modal model (Hertz contact, lumped modes, wear gain), or with
    /// a `[track]` table (examples/track-60e1-physical.toml: the pass
    /// transfer on receptances, contact filter as the file says); also sets
    /// the contact length to twice the Hertz semi-axis along the rail.
    #[arg(long)]
    pub physical: Option<PathBuf>,
    /// A train (TOML, docs/formats.md "Train file") on the --physical
    /// FILE's `[track]`: every growth rate is then per train pass, the speeds
    /// are the trains', and --passes-per-day counts train passes a day
    /// (the site TOML's `train`, relative to it; the flag overrides it). An
    /// assessment estimated above 5 minutes is refused without --allow-long.
    #[arg(long)]
    pub train: Option<PathBuf>,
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
    /// Wheel passes per day over the site (with --train or a site TOML's
    /// `train`: train passes per day).
    #[arg(long, allow_negative_numbers = true)]
    pub passes_per_day: Option<f64>,
    /// Limit: peak-to-peak depth (mm) of the depth band.
    #[arg(long, conflicts_with = "limit_spectrum", allow_negative_numbers = true)]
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
    #[arg(long, allow_negative_numbers = true)]
    pub contact_length_mm: Option<f64>,
    /// Forecast horizon, years (default 50).
    #[arg(long, allow_negative_numbers = true)]
    pub horizon_years: Option<f64>,
    /// Optimal policy: lowest speed ratio, in [0.2, 1) (default: the 0.5 %
    /// quantile of the kept speeds over their mean; rows farther than 5
    /// interquartile ranges from the median are left out).
    #[arg(long, allow_negative_numbers = true)]
    pub min_ratio: Option<f64>,
    /// Optimal policy: highest speed ratio, in (1, 5] (default: the 99.5 %
    /// quantile of the kept speeds over their mean).
    #[arg(long, allow_negative_numbers = true)]
    pub max_ratio: Option<f64>,
    /// Optimal policy: cap on the std of the speed ratio.
    #[arg(long, allow_negative_numbers = true)]
    pub max_std: Option<f64>,
    /// Optimal policy: speed-holding precision (std of the speed ratio).
    #[arg(long, allow_negative_numbers = true)]
    pub speed_precision: Option<f64>,
    /// Folder for report.md, site.json and site.png, created if missing
    /// (stdout then carries a short summary instead of the JSON).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Output format on stdout: json (the only one).
    #[arg(long, default_value = "json", value_parser = json_only)]
    pub format: TableFormat,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// The command line's flags for the site TOML's keys that the library's
/// messages name (`passes_per_day = 0: ...` -> `--passes-per-day = 0: ...`).
const SITE_FLAGS: &[(&str, &str)] = &[
    ("passes_per_day", "--passes-per-day"),
    ("horizon_years", "--horizon-years"),
    ("contact_length_mm", "--contact-length-mm"),
    ("limit_depth_mm", "--limit-depth-mm"),
    ("limit_spectrum", "--limit-spectrum"),
    ("roughness", "--roughness"),
];

/// The inputs given by flag, as a site file (paths relative to the
/// working folder).
fn flags_file(args: &Args) -> Result<SiteFile> {
    let depth_band_mm = match args.depth_band_mm.as_deref() {
        Some(s) => {
            let (lo, hi) = parse_range("--depth-band-mm", s)?;
            Some([lo, hi])
        }
        None => None,
    };
    Ok(SiteFile {
        model: args.model.clone(),
        physical: args.physical.clone(),
        speeds_log: args.speeds_log.clone(),
        speed_unit: args.speed_unit,
        roughness: args.roughness.clone(),
        passes_per_day: args.passes_per_day,
        limit_depth_mm: args.limit_depth_mm,
        limit_spectrum: args.limit_spectrum.clone(),
        depth_band_mm,
        contact_length_mm: args.contact_length_mm,
        horizon_years: args.horizon_years,
        min_ratio: args.min_ratio,
        max_ratio: args.max_ratio,
        max_std: args.max_std,
        speed_precision: args.speed_precision,
        train: args.train.clone(),
        ..SiteFile::default()
    })
}

/// The site TOML (or an empty one), its paths relative to its folder
/// ([`corrugation_io::sources::read_site_file`]).
fn site_file(args: &Args) -> Result<SiteFile> {
    args.site.as_deref().map_or(
        Ok(SiteFile::default()),
        corrugation_io::sources::read_site_file,
    )
}

/// `e` prefixed with the site TOML where one was given (the key it lacks,
/// or the model source it names, is there).
fn in_site_file(args: &Args, e: anyhow::Error) -> anyhow::Error {
    match &args.site {
        Some(p) => anyhow!("{}: {e}", p.display()),
        None => e,
    }
}

/// The command line's message of a refused site: missing inputs name the
/// flag and the key, values the flags.
fn site_error(args: &Args, e: SiteError<anyhow::Error>) -> anyhow::Error {
    let missing = |flags: &str, key: &str, k: SiteKey| {
        in_site_file(
            args,
            anyhow!("{flags}: {} (flag or {key})", k.requirement()),
        )
    };
    match e {
        SiteError::Read(e) => e,
        SiteError::Missing(k @ SiteKey::Model) => missing(
            "--model or --physical",
            "`model` / `physical` in the site TOML",
            k,
        ),
        SiteError::Missing(k @ SiteKey::SpeedsLog) => {
            missing("--speeds-log", "`speeds_log` in the site TOML", k)
        }
        SiteError::Missing(k @ SiteKey::PassesPerDay) => {
            missing("--passes-per-day", "`passes_per_day`", k)
        }
        // A [[traffic]] entry's keys (traffic[i].passes_per_day) are file
        // keys with no flag: told as the file names them.
        SiteError::Input(e) if is_traffic_message(&e.to_string()) => {
            in_site_file(args, anyhow!("{e}"))
        }
        SiteError::Input(e) => with_flags(&e, SITE_FLAGS),
        e @ SiteError::File { .. } => anyhow!("{e}"),
    }
}

/// Whether a refusal is of the site TOML's `[[traffic]]` entries.
fn is_traffic_message(m: &str) -> bool {
    m.contains("traffic[") || m.contains("[[traffic]]")
}

/// Reads the site file, the flags and the files into the inputs of the
/// assessment (a flag overrides the site file; the rules are the
/// library's, [`SiteFile::inputs`]), and the input files by flag.
fn inputs(args: &Args) -> Result<(SiteInputs, Vec<(&'static str, PathBuf)>)> {
    let flags = flags_file(args)?;
    let from_flags = flags.model.is_some() || flags.physical.is_some();
    let site = flags.or(site_file(args)?);
    let mut read = |p: &Path| read_text(p);
    let model = site.load_model(&mut read).map_err(|e| match e {
        e @ SiteError::Missing(_) => site_error(args, e),
        e if from_flags => site_error(args, e),
        SiteError::Input(e) => in_site_file(args, anyhow!("{e}")),
        e => in_site_file(args, site_error(args, e)),
    })?;
    let model_flag = if model.physical {
        "--physical"
    } else {
        "--model"
    };
    if args.train.is_some() && !model.model.is_track() {
        let refused = super::track_growth::refuse_train_on(model_flag, &model.path, model.physical);
        return Err(refused);
    }
    let mut files = vec![(model_flag, model.path.clone())];
    let inputs = site
        .inputs_with(model, args.site.as_deref(), read)
        .map_err(|e| site_error(args, e))?;
    // Each log's mean against its model's (a log in the wrong unit).
    corrugation_io::sources::check_observed_means(&inputs, &super::common::Cli)?;
    files.extend(site.train.clone().map(|p| ("--train", p)));
    // A [[traffic]] entry's train file and speed log, named by the site file.
    for e in site.traffic.iter().flatten() {
        files.extend(e.train.clone().map(|p| ("--site", p)));
        files.extend(e.speeds_log.clone().map(|p| ("--site", p)));
    }
    files.extend(site.speeds_log.clone().map(|p| ("--speeds-log", p)));
    files.extend(args.site.clone().map(|p| ("--site", p)));
    files.extend(site.roughness.clone().map(|p| ("--roughness", p)));
    files.extend(site.limit_spectrum.clone().map(|p| ("--limit-spectrum", p)));
    Ok((inputs, files))
}

/// Runs [`assess_with_progress`] behind a spinner.
fn assess_with_spinner(inputs: &SiteInputs) -> Result<SiteAssessment> {
    let bar = spinner("growth under the observed speeds");
    let assessment = assess_with_progress(inputs, &mut |stage| {
        bar.set_message(site_progress(stage));
        bar.tick();
    });
    bar.finish_and_clear();
    Ok(assessment?)
}

/// Runs the subcommand: the inputs read and checked, the outputs declared
/// (writable, not an input) and the work estimated before the assessment;
/// site.json, report.md and site.png written together at the end, with a
/// short summary on stdout (the JSON there without --out-dir).
pub fn run(args: Args) -> Result<()> {
    let (inputs, files) = inputs(&args)?;
    let mut outputs = Outputs::new();
    for (flag, path) in &files {
        outputs.input(flag, path);
    }
    let slots = match &args.out_dir {
        Some(dir) => Some([
            outputs.file("--out-dir", &dir.join("site.json"))?,
            outputs.file("--out-dir", &dir.join("report.md"))?,
            outputs.file("--out-dir", &dir.join("site.png"))?,
        ]),
        None => None,
    };
    // A track has no modes to size the work by: its assessment is not
    // estimated (the track's G_r is tens of ms; see docs/formats.md).
    if !inputs.model.is_track() {
        let e = estimate_work(&inputs).map_err(|e| with_flags(&e, POLICY_FLAGS))?;
        work::site(&e, &args.budget)?;
    }
    if inputs.model.is_train() || inputs.model.is_traffic() {
        train_budget(&args, &inputs)?;
    }
    let assessment = assess_with_spinner(&inputs)?;
    let text = to_json(&assessment.to_value())?;
    let Some([json, report, png]) = slots else {
        return emit(&text, None);
    };
    outputs.set(json, text);
    outputs.set(report, markdown(&assessment));
    let figures = assessment.plot_figures();
    outputs.set(
        png,
        PlotFormat::Png.render((1800, 560), &figures, Arrangement::Row)?,
    );
    outputs.commit()?;
    let dir = args.out_dir.as_deref().unwrap_or(Path::new("."));
    emit(
        &corrugation_io::report::site_summary(&assessment, dir),
        None,
    )
}

/// The work of the assessment of a train ([`work::site_train`]):
/// refused above [`TRAIN_SITE_SECONDS`] without --allow-long, with the
/// estimate and what to change; the memory and the announcement as every
/// sized run.
fn train_budget(args: &Args, inputs: &SiteInputs) -> Result<()> {
    let w = work::site_train(inputs).map_err(|e| with_flags(&e, POLICY_FLAGS))?;
    if w.seconds > TRAIN_SITE_SECONDS && !args.budget.allow_long {
        anyhow::bail!(
            "{} is estimated at {} on {} threads (more than {}): the wheels' phases need a step of about 1/50 of a wavelength over the train's length, so the work grows with the train's length over the profile's length times the lines; give a shorter roughness profile (or none), round the speed log to fewer distinct speeds, or a shorter train, or --allow-long to run it anyway",
            w.what,
            corrugation::budget::human_time(w.seconds),
            w.threads,
            corrugation::budget::human_time(TRAIN_SITE_SECONDS)
        );
    }
    args.budget.check(&w.what, w.bytes, w.seconds)
}
