//! `corrugation receptance`: the rail's vertical receptance of a track file
//! (modelled or measured) against frequency, with its plot and the track's
//! characteristic frequencies.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use corrugation::error::Message;
use corrugation::track::spec::{ContactPosition, TrackSpec};
use corrugation::track::summary::{TrackSummary, check_grid, frequency_grid, summarise};
use corrugation_io::documents::{ReceptanceRequest, ReceptanceTable, finite_receptances};
use corrugation_io::sources;

use super::budget::BudgetArgs;
use super::common::{checked, message_with_flags, to_json, with_flags};
use super::output::{Outputs, parse_count};
use super::response::TableFormat;
use corrugation_render::PlotFormat;
use corrugation_render::receptance::receptance_plot;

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

/// The command line's flags for the arguments of
/// [`corrugation::track::summary::check_grid`] and the summary's reasons.
const GRID_FLAGS: &[(&str, &str)] = &[
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
    ("points", "--points"),
    ("log", "--log"),
];

/// The command line's flags for the fields of a [`ReceptanceRequest`].
const TRACK_FLAGS: &[(&str, &str)] = &[
    ("position", "--position"),
    ("compare", "--compare"),
    ("distance", "--distance"),
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
    ("decay", "--decay"),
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

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    check_flags(&args)?;
    let mut outputs = Outputs::new();
    outputs.input("--track", &args.track);
    // The track and the measured CSV it names ([`sources::load_track`]).
    let path = &args.track;
    let (spec, _) = checked(path, |p| sources::load_track(path, &mut outputs, p))?;
    // The run's flags against the track: positions, distance, band.
    let request = ReceptanceRequest {
        position: args.position,
        compare: &args.compare,
        distance: args.distance,
        fmin: args.fmin,
        fmax: args.fmax,
        decay: args.decay,
    };
    request
        .check(&spec, path)
        .map_err(|e| with_flags(&e, TRACK_FLAGS))?;
    let out = outputs.optional("--out", args.out.as_deref())?;
    let plot = match &args.plot {
        Some(p) => Some((PlotFormat::of("--plot", p)?, outputs.file("--plot", p)?)),
        None => None,
    };
    let summary = outputs.optional("--summary", args.summary.as_deref())?;
    let curves = (summary.is_some(), args.decay);
    let compared = args.compare.len();
    corrugation_io::work::receptance(&spec, args.points, compared, curves, &args.budget)?;
    let freqs = frequency_grid(args.fmin, args.fmax, args.points, args.log);
    let g = finite_receptances(&spec, args.position, args.distance, &freqs)?;
    let position_m = spec.load_position(args.position)?;
    if let Some((format, slot)) = plot {
        let first = (args.position, g.as_slice());
        let (track, distance) = (&args.track, args.distance);
        let plot = receptance_plot(format, &spec, track, distance, &freqs, first, &args.compare)?;
        outputs.set(slot, plot);
    }
    if let Some(slot) = summary {
        let s = summary_of(&args, &spec, &freqs)?;
        outputs.set(slot, to_json(&s)?);
    }
    let table = ReceptanceTable::new(&spec, position_m, args.distance, args.log, &freqs, &g);
    let text = match args.format {
        TableFormat::Csv => table.csv(),
        TableFormat::Json => to_json(&table)?,
    };
    // The files first, then stdout (a closed pipe loses no file).
    outputs.deliver(out, text)
}

/// The summary ([`summarise`]), its reasons naming the flags.
fn summary_of(args: &Args, spec: &TrackSpec, freqs: &[f64]) -> Result<TrackSummary> {
    let mut s = summarise(spec, args.position, args.distance, freqs, args.decay)?;
    let flagged = |r: Option<Message>| r.map(|r| message_with_flags(&r, GRID_FLAGS).into());
    s.track_resonance_reason = flagged(s.track_resonance_reason);
    s.pinned_pinned_reason = flagged(s.pinned_pinned_reason);
    Ok(s)
}
