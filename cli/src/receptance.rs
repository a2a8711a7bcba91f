//! `corrugation receptance`: the rail's vertical receptance of a track file
//! (modelled or measured) against frequency, with its plot and the track's
//! characteristic frequencies.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::track::SupportKind;
use corrugation::track::spec::{ContactPosition, RailDynamics, TrackFile, TrackSpec};
use corrugation::track::summary::{TrackSummary, check_grid, frequency_grid, summarise};
use num_complex::Complex64;
use serde::Serialize;

use super::budget::BudgetArgs;
use super::common::{fmt_f64, message_with_flags, read_text, to_json, with_flags};
use super::output::{Outputs, parse_count};
use super::response::TableFormat;
use corrugation_render::{Arrangement, PlotFormat};

/// The plot's size, pixels: magnitude over phase.
const PLOT_SIZE: (u32, u32) = (1000, 900);

/// A position as the command line takes it.
fn parse_position(text: &str) -> std::result::Result<ContactPosition, String> {
    text.parse::<ContactPosition>().map_err(|e| e.to_string())
}

/// Arguments of `corrugation receptance`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Track file (TOML; docs/formats.md, "Track file"): a modelled track
    /// (continuous or discrete supports) or a measured receptance.
    #[arg(long)]
    pub track: PathBuf,
    /// Load position on a discrete track: sleeper, midspan or metres past a
    /// sleeper (0 <= x < L); default: the file's contact_position. Refused
    /// with a measured receptance.
    #[arg(long, value_parser = parse_position, allow_negative_numbers = true)]
    pub position: Option<ContactPosition>,
    /// Distance along the rail from the load to the response, m (either
    /// sign; 0: the driving-point receptance). Modelled tracks only.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub distance: f64,
    /// Lowest frequency, Hz (included), >= 0 (> 0 with --log).
    #[arg(long, allow_negative_numbers = true)]
    pub fmin: f64,
    /// Highest frequency, Hz (included), > --fmin (= --fmin with --points 1).
    #[arg(long, allow_negative_numbers = true)]
    pub fmax: f64,
    /// Number of frequencies from fmin to fmax (400, 1_000 or 1e3); at least
    /// 2, or 1 with --fmin = --fmax.
    #[arg(long, value_parser = parse_count, allow_negative_numbers = true)]
    pub points: usize,
    /// Log-spaced frequencies (default: linear).
    #[arg(long)]
    pub log: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Json)]
    pub format: TableFormat,
    /// Write to this file (atomically) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the magnitude (dB re 1 m/N) and phase against frequency on a
    /// log axis: FILE.png or FILE.svg.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Positions drawn on the plot beside --position (comma-separated, as
    /// --position takes them; a discrete modelled track only).
    #[arg(long, value_parser = parse_position, value_delimiter = ',', allow_negative_numbers = true)]
    pub compare: Vec<ContactPosition>,
    /// Write the track's characteristic frequencies (track resonance,
    /// pinned-pinned resonance) found on the computed receptance: FILE.json.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Add the decay rate of rail waves against frequency to the summary
    /// (modelled tracks only; needs --summary).
    #[arg(long)]
    pub decay: bool,
    /// Memory and time limits of the run.
    #[command(flatten)]
    pub budget: BudgetArgs,
}

#[derive(Serialize)]
struct ReceptanceOut {
    support: &'static str,
    position_m: Option<f64>,
    distance_m: f64,
    spacing: &'static str,
    frequency_hz: Vec<f64>,
    real: Vec<f64>,
    imag: Vec<f64>,
}

/// The command line's flags for the arguments of
/// [`corrugation::track::summary::check_grid`] and the summary's reasons.
const GRID_FLAGS: &[(&str, &str)] = &[
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
    ("points", "--points"),
    ("log", "--log"),
];

/// Refuses flags that cannot mean a frequency grid.
fn check_flags(args: &Args) -> Result<()> {
    check_grid(args.fmin, args.fmax, args.points, args.log)
        .map_err(|e| with_flags(&e, GRID_FLAGS))?;
    if !args.distance.is_finite() {
        bail!(
            "--distance = {}: must be a finite number of metres",
            args.distance
        );
    }
    if args.decay && args.summary.is_none() {
        bail!("--decay: the decay rates go into the summary; give --summary FILE.json");
    }
    if !args.compare.is_empty() && args.plot.is_none() {
        bail!("--compare: the compared positions are drawn on the plot; give --plot FILE.png");
    }
    Ok(())
}

/// Loads the track file, and the measured CSV it names (relative to the
/// track file's folder); errors name the file.
fn load_track(path: &Path, outputs: &mut Outputs) -> Result<(TrackSpec, Option<PathBuf>)> {
    let text = read_text(path)?;
    let file = TrackFile::from_toml_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let csv_path = match (file.support.as_str(), file.measured_path()) {
        ("measured", Some(p)) => {
            let folder = path.parent().unwrap_or(Path::new(""));
            Some(folder.join(p))
        }
        _ => None,
    };
    let csv = match &csv_path {
        Some(p) => {
            outputs.input("measured", p);
            let raw = file.measured_path().unwrap_or_default();
            let text = read_text(p)
                .map_err(|e| anyhow!("{}: measured = {raw:?}: {e:#}", path.display()))?;
            Some(text)
        }
        None => None,
    };
    let mut plausibility = super::common::plausibility();
    let spec = file
        .into_spec_with(csv.as_deref(), &mut plausibility)
        .map_err(|e| match &csv_path {
            Some(p)
                if matches!(
                    e,
                    corrugation::Error::Line { .. } | corrugation::Error::Parse { .. }
                ) =>
            {
                anyhow!("{}: {e}", p.display())
            }
            _ => anyhow!("{}: {e}", path.display()),
        })?;
    super::common::keep_warnings(path, &plausibility);
    Ok((spec, csv_path))
}

/// Checks the run's flags against the track: positions, distance, band.
fn check_against_track(args: &Args, spec: &TrackSpec, path: &Path) -> Result<()> {
    let flag = |e: corrugation::Error| anyhow!("--{e}");
    spec.load_position(args.position).map_err(flag)?;
    for p in &args.compare {
        spec.load_position(Some(*p))
            .map_err(|e| anyhow!("--compare: {e}"))?;
    }
    match &spec.dynamics {
        RailDynamics::Measured(m) => {
            let (lo, hi) = m.band();
            if args.fmin < lo || args.fmax > hi {
                bail!(
                    "--fmin {} to --fmax {} Hz: outside the band of the measured receptance of {}, {lo} to {hi} Hz (a measured receptance is not extrapolated)",
                    args.fmin,
                    args.fmax,
                    path.display()
                );
            }
            if args.distance != 0.0 {
                bail!(
                    "--distance = {}: a measured receptance is a driving-point receptance (distance 0); a transfer receptance needs a modelled track",
                    args.distance
                );
            }
            if args.decay {
                bail!(
                    "--decay: the decay rate of rail waves needs a modelled track ({} holds a measured receptance)",
                    path.display()
                );
            }
        }
        RailDynamics::Modelled(t) => {
            if !args.compare.is_empty() && t.kind != SupportKind::Discrete {
                bail!(
                    "--compare: a continuous support is the same at every position; compare positions on a discrete track"
                );
            }
        }
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    check_flags(&args)?;
    let mut outputs = Outputs::new();
    outputs.input("--track", &args.track);
    let (spec, _) = load_track(&args.track, &mut outputs)?;
    check_against_track(&args, &spec, &args.track)?;
    let out = outputs.optional("--out", args.out.as_deref())?;
    let plot = match &args.plot {
        Some(p) => Some((PlotFormat::of("--plot", p)?, outputs.file("--plot", p)?)),
        None => None,
    };
    let summary = outputs.optional("--summary", args.summary.as_deref())?;
    let curves =
        1 + args.compare.len() + if summary.is_some() { 2 } else { 0 } + usize::from(args.decay);
    let modelled = matches!(spec.dynamics, RailDynamics::Modelled(_));
    let work = corrugation::estimate::receptance(args.points, curves, modelled);
    args.budget.check(
        &format!("the receptance at {} frequencies", args.points),
        work.bytes,
        work.seconds,
    )?;
    let freqs = frequency_grid(args.fmin, args.fmax, args.points, args.log);
    let g = spec.receptances(args.position, args.distance, &freqs)?;
    if let Some(k) = g
        .iter()
        .position(|g| !(g.re.is_finite() && g.im.is_finite()))
    {
        bail!("the receptance at {} Hz is not a finite number", freqs[k]);
    }
    let position_m = spec.load_position(args.position)?;
    if let Some((format, slot)) = plot {
        let bytes = plot_bytes(format, &args, &spec, &freqs, &g)?;
        outputs.set(slot, bytes);
    }
    if let Some(slot) = summary {
        let s = summary_of(&args, &spec, &freqs)?;
        outputs.set(slot, to_json(&s)?);
    }
    let text = match args.format {
        TableFormat::Csv => {
            let mut s = String::from("frequency_hz,real,imag\n");
            for (f, g) in freqs.iter().zip(&g) {
                s.push_str(&format!(
                    "{},{},{}\n",
                    fmt_f64(*f),
                    fmt_f64(g.re),
                    fmt_f64(g.im)
                ));
            }
            s
        }
        TableFormat::Json => to_json(&ReceptanceOut {
            support: spec.support_name(),
            position_m,
            distance_m: args.distance,
            spacing: if args.log { "log" } else { "linear" },
            frequency_hz: freqs.clone(),
            real: g.iter().map(|g| g.re).collect(),
            imag: g.iter().map(|g| g.im).collect(),
        })?,
    };
    // The files first, then stdout (a closed pipe loses no file).
    outputs.deliver(out, text)
}

/// The label of a plotted position.
fn position_label(spec: &TrackSpec, p: Option<ContactPosition>, distance: f64) -> String {
    let at = match (&spec.dynamics, p.unwrap_or(spec.contact_position)) {
        (RailDynamics::Measured(_), _) => "measured".to_string(),
        (RailDynamics::Modelled(t), _) if t.kind == SupportKind::Continuous => {
            "continuous support".to_string()
        }
        (_, ContactPosition::Sleeper) => "above a sleeper".to_string(),
        (_, ContactPosition::Midspan) => "midspan".to_string(),
        (_, ContactPosition::Offset(x)) => format!("{x} m past a sleeper"),
    };
    if distance == 0.0 {
        at
    } else {
        format!("{at}, response {distance} m along")
    }
}

/// The plot: magnitude in dB re 1 m/N over the phase in degrees, against
/// frequency on a log axis; --position and each --compare position.
fn plot_bytes(
    format: PlotFormat,
    args: &Args,
    spec: &TrackSpec,
    freqs: &[f64],
    g: &[Complex64],
) -> Result<Vec<u8>> {
    let mut curves = vec![(
        position_label(spec, args.position, args.distance),
        g.to_vec(),
    )];
    for p in &args.compare {
        let v = spec.receptances(Some(*p), args.distance, freqs)?;
        curves.push((position_label(spec, Some(*p), args.distance), v));
    }
    let title = format!(
        "Rail receptance, {} ({})",
        spec.support_name(),
        args.track.display()
    );
    let figures = corrugation::track::receptance_figures(&title, freqs, &curves);
    format.render(PLOT_SIZE, &figures, Arrangement::Column)
}

/// The summary ([`summarise`]), its reasons naming the flags.
fn summary_of(args: &Args, spec: &TrackSpec, freqs: &[f64]) -> Result<TrackSummary> {
    let mut s = summarise(spec, args.position, args.distance, freqs, args.decay)?;
    s.track_resonance_reason = s
        .track_resonance_reason
        .map(|r| message_with_flags(&r, GRID_FLAGS).into());
    s.pinned_pinned_reason = s
        .pinned_pinned_reason
        .map(|r| message_with_flags(&r, GRID_FLAGS).into());
    Ok(s)
}
