//! `corrugation optimize`: the speed policy with the least growth (minimax
//! LP, see `corrugation::optimize`), compared with the conventional
//! distributions of the same limits; optional PNG plot.
//!
//! The optimisation, which analysis a source gets and its report are the
//! library's ([`corrugation::optimize::request::PolicyRequest`]); this file
//! reads the flags and the files, drives the spinner and writes the JSON
//! and the plot.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::growth::build::{PassError, PassInput};
use corrugation::growth::source::{Source, SourceKind};
use corrugation::optimize::PolicyFlags;
use corrugation::optimize::request::{PolicyDocument, PolicyRequest};
use corrugation::train::Train;

use super::budget::BudgetArgs;
use super::common::{POLICY_FLAGS, flag_of, to_json};
use super::output::{Outputs, parse_count};
use super::response::TableFormat;
use super::track_growth::{self, FilterArg};
use corrugation_io::parse::parse_range;
use corrugation_io::report::policy_progress;
use corrugation_render::{Arrangement, PlotFormat};

/// `--format` of the commands that write JSON only: `json` is the one
/// value; another is refused with the reason.
pub(crate) fn json_only(text: &str) -> std::result::Result<TableFormat, String> {
    if text.trim().eq_ignore_ascii_case("json") {
        Ok(TableFormat::Json)
    } else {
        Err("this command writes json only (the one value of --format)".to_string())
    }
}

/// Arguments of `corrugation optimize`.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML.
    #[arg(long, required_unless_present = "physical")]
    pub model: Option<PathBuf>,
    /// Physical parameters TOML with a `[track]` table (see
    /// examples/track-60e1-physical.toml): the policy on the pass transfer
    /// on receptances, no modes (band --fmin/--fmax, defaults 20 and 3000
    /// Hz, or a measured receptance's band over the speed ratios); a file with `[rail]` layers is derived to its modal model.
    #[arg(long, conflicts_with = "model")]
    pub physical: Option<PathBuf>,
    /// Contact filter with a track: `hertz` (the default) or `none`.
    #[arg(long, value_enum)]
    pub contact_filter: Option<FilterArg>,
    /// A train (TOML, docs/formats.md "Train file"): the policy of train
    /// speeds for its wheels coupled through the rail; with --physical FILE
    /// with a [track] table.
    #[arg(long)]
    pub train: Option<PathBuf>,
    /// Lowest speed ratio allowed (pass speed / mean speed), in [0.2, 1).
    #[arg(long, allow_negative_numbers = true)]
    pub min_ratio: f64,
    /// Highest speed ratio allowed, in (1, 5].
    #[arg(long, allow_negative_numbers = true)]
    pub max_ratio: f64,
    /// Cap on the standard deviation of the speed ratio (with --timetable:
    /// on the root-mean-square deviation from 1).
    #[arg(long, allow_negative_numbers = true)]
    pub max_std: Option<f64>,
    /// Timetable form: keep the mean running time (E[1/x] = 1) instead of
    /// the mean speed (E[x] = 1).
    #[arg(long)]
    pub timetable: bool,
    /// Speed-holding precision (std of the speed ratio) by which each atom
    /// of the policy is smeared; 0 for exact speeds.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub speed_precision: f64,
    /// Be robust against every damping ratio scaled by a factor in LO,HI.
    #[arg(long, value_name = "LO,HI")]
    pub robust_damping: Option<String>,
    /// Be robust against each mode's frequency scaled by a factor in LO,HI.
    #[arg(long, value_name = "LO,HI")]
    pub robust_frequency: Option<String>,
    /// Number of atoms (speed ratios) in the LP, 3 to 5000 (1000, 1e3);
    /// 0 = automatic (spacing zeta_min / 2, 41 to 401).
    #[arg(long, default_value_t = 0, value_parser = parse_count, allow_negative_numbers = true)]
    pub atoms: usize,
    /// Lowest frequency of the search band, Hz (default: a quarter of the
    /// lowest resonance seen at the highest ratio).
    #[arg(long, allow_negative_numbers = true)]
    pub fmin: Option<f64>,
    /// Highest frequency of the search band, Hz (default: four times the
    /// highest resonance seen at the lowest ratio).
    #[arg(long, allow_negative_numbers = true)]
    pub fmax: Option<f64>,
    /// Relative tolerance between the LP bound and the verified peak.
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Output format: json (the only one).
    #[arg(long, default_value = "json", value_parser = json_only)]
    pub format: TableFormat,
    /// Write the JSON to this file (atomically) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write a plot of the policy and its growth spectrum: .png or
    /// .svg (the extension picks the format). Not offered with --physical
    /// FILE with a [track] table (the plot draws a modal model's spectrum;
    /// the JSON holds the policy and its growth).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// A progress spinner on stderr, hidden unless stderr is a terminal.
pub(crate) fn spinner(message: &str) -> indicatif::ProgressBar {
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new_spinner()
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(message.to_string());
    bar
}

/// The policy flags of the command line.
fn flags(args: &Args) -> Result<PolicyFlags> {
    Ok(PolicyFlags {
        min_ratio: args.min_ratio,
        max_ratio: args.max_ratio,
        max_std: args.max_std,
        timetable: args.timetable,
        speed_precision: args.speed_precision,
        robust_damping: args
            .robust_damping
            .as_deref()
            .map(|s| parse_range("--robust-damping", s))
            .transpose()?,
        robust_frequency: args
            .robust_frequency
            .as_deref()
            .map(|s| parse_range("--robust-frequency", s))
            .transpose()?,
        // The flag's 0 means automatic.
        atoms: (args.atoms != 0).then_some(args.atoms),
        tolerance: args.tolerance,
        fmin: args.fmin,
        fmax: args.fmax,
    })
}

/// Runs the subcommand: the source parsed once and every input and output
/// checked before the optimisation, which the library chooses for the
/// source ([`PolicyRequest`]: a modal or fitted model's assessment, its
/// work estimated first; a track's band document, alone or under a train);
/// the JSON and the plot written together at the end.
pub fn run(args: Args) -> Result<()> {
    let plot_format = args
        .plot
        .as_deref()
        .map(|p| PlotFormat::of("--plot", p))
        .transpose()?;
    // --train is refused below, once the source is known.
    let (model, physical) = (args.model.as_deref(), args.physical.as_deref());
    let (flag, path, source) =
        track_growth::source_of(model, physical, args.contact_filter, false)?;
    let path = path.as_path();
    if args.train.is_some() && !matches!(source, Source::Track(_)) {
        return Err(track_growth::refuse_train_on(flag, path, false));
    }
    let named = |e| policy_error(e, &args, path);
    let request = PolicyRequest::new(source, &flags(&args)?).map_err(named)?;
    if args.plot.is_some() && !request.plots() {
        bail!(
            "--plot with a [track]: not offered (the plot draws a modal model's spectrum); the JSON holds the policy and its growth"
        );
    }
    let mut outputs = Outputs::new();
    outputs.inputs([(flag, Some(path)), ("--train", args.train.as_deref())]);
    let out = outputs.optional("--out", args.out.as_deref())?;
    let plot = outputs.optional("--plot", args.plot.as_deref())?;
    let train = args
        .train
        .as_deref()
        .map(track_growth::read_train)
        .transpose()?;
    if let Some(e) = request.estimate().map_err(named)? {
        corrugation_io::work::policy(&e, &args.budget)?;
    }
    let doc = run_with_spinner(&request, train.as_ref()).map_err(named)?;
    let text = to_json(&doc)?;
    if let (Some(slot), Some(format), Some(figures)) = (plot, plot_format, doc.plot_figures()) {
        outputs.set(
            slot,
            format.render((1400, 560), &figures, Arrangement::Row)?,
        );
    }
    outputs.deliver(out, text)
}

/// Runs [`PolicyRequest::run`] behind a spinner: each LP solve's gap on a
/// model, a tick on a track.
fn run_with_spinner(
    request: &PolicyRequest,
    train: Option<&Train>,
) -> std::result::Result<PolicyDocument, PassError> {
    let track = request.kind() == SourceKind::Track;
    let bar = spinner(if track {
        "optimising the speed policy on the track"
    } else {
        "optimising the speed policy"
    });
    let doc = request.run(train, &mut |p| {
        if !track {
            bar.set_message(policy_progress(p));
        }
        bar.tick();
    });
    bar.finish_and_clear();
    doc
}

/// A refusal of the policy in the command line's words: the fields as
/// flags, the file it is about named; a modal or fitted model's analysis
/// in the library's words.
fn policy_error(e: PassError, args: &Args, path: &Path) -> anyhow::Error {
    let PassError::At { input, error } = e else {
        return anyhow!("{e}");
    };
    let text = error.render(&|f| flag_of(POLICY_FLAGS, f));
    match (input, &args.train) {
        (PassInput::Analysis, _) => anyhow!("{error}"),
        (PassInput::Source, _) => anyhow!("{}: {text}", path.display()),
        (PassInput::Train, Some(t)) => anyhow!("{}: {text}", t.display()),
        _ => anyhow!("{text}"),
    }
}
