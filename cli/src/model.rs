//! `corrugation model`: the modal model from a preset, from physical
//! parameters, or (validated and echoed) from a modal-model TOML.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::growth::source::SourceKind;
use corrugation::model_document::{ModelDocument, fitted_document, model_toml};
use corrugation::physical;
use corrugation_io::fit::{FitRequest, fit_within};

use super::common::{Cli, read_text, to_json};
use super::output::{Outputs, Slot, parse_count};
use corrugation_io::pass_source::{PassFile, described_model, described_preset};
use corrugation_io::text::file_name;

/// Output formats of `corrugation model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelFormat {
    /// JSON: the model keys plus the derivation's intermediate quantities.
    Json,
    /// The modal-model TOML that `--model` options load (derivation as
    /// comments).
    Toml,
}

/// Arguments of `corrugation model`.
///
/// Exactly one source: `--preset NAME`, `--physical FILE` (Table 1-style
/// physical parameters, see examples/table1-physical.toml) or `--model FILE`
/// (a modal-model TOML, validated and echoed). The TOML output is the
/// modal-model form that every `--model` option loads; the derivation's
/// intermediate quantities are written above it as `#` comments.
#[derive(Debug, ClapArgs)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["preset", "physical", "model"])))]
pub struct Args {
    /// A built-in physical preset: `table1` (the paper's Table 1 plus the
    /// assumptions in docs/model.md).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Physical-parameter TOML to derive the modal model from.
    #[arg(long, value_name = "FILE")]
    pub physical: Option<PathBuf>,
    /// Modal-model TOML to validate and echo.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ModelFormat::Json)]
    pub format: ModelFormat,
    /// Write to this file (atomically, checked writable before the work;
    /// not one of the input files) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// With `--physical` and a `[track]`: the lowest frequency of the fit,
    /// Hz (the wheel's temporal frequency; default 20, or a measured
    /// receptance's lowest frequency).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fmin: Option<f64>,
    /// With `--physical` and a `[track]`: the highest frequency of the fit,
    /// Hz (default 3000, or a measured receptance's highest frequency).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fmax: Option<f64>,
    /// With `--physical` and a `[track]`: the largest order (poles) tried
    /// (default 40).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_count)]
    pub max_order: Option<usize>,
    /// With `--physical` and a `[track]`: the fit error to meet,
    /// max |D_fit - D| / max |1 - D| (default 1e-3).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// With `--physical` and a `[track]`: samples of D, spaced
    /// logarithmically over the band (default 400; with a measured
    /// receptance spaced evenly in ln f, its own frequencies).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_count)]
    pub points: Option<usize>,
    /// Memory and time limits of the fit (`--physical` with a `[track]`).
    #[command(flatten)]
    pub budget: super::budget::BudgetArgs,
}

impl Args {
    /// Whether any of the fit's flags is given.
    fn fit_flags(&self) -> bool {
        self.fmin.is_some()
            || self.fmax.is_some()
            || self.max_order.is_some()
            || self.tolerance.is_some()
            || self.points.is_some()
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut outputs = Outputs::new();
    outputs.inputs([
        ("--physical", args.physical.as_deref()),
        ("--model", args.model.as_deref()),
    ]);
    let out = outputs.optional("--out", args.out.as_deref())?;
    let with_track = match &args.physical {
        Some(p) => SourceKind::of_physical(&read_text(p)?) == SourceKind::Track,
        None => false,
    };
    if args.fit_flags() && !with_track {
        bail!(
            "--fmin, --fmax, --max-order, --tolerance and --points apply to --physical with a \
             [track] table only (the fit of a real track)"
        );
    }
    let (model, derivation, source) = match (&args.preset, &args.physical, &args.model) {
        (Some(name), None, None) => described_preset(name).ok_or_else(|| {
            let known = physical::PRESET_NAMES.join(", ");
            anyhow!("--preset {name}: unknown preset (known: {known})")
        })??,
        (None, Some(path), None) if with_track => return run_fit(&args, path, outputs, out),
        (None, Some(path), None) => described_model(PassFile::Physical(path), &Cli)?,
        (None, None, Some(path)) => described_model(PassFile::Model(path), &Cli)?,
        _ => bail!("give exactly one of --preset, --physical, --model"),
    };
    let text = match args.format {
        ModelFormat::Toml => model_toml(&model, derivation.as_ref(), &source),
        ModelFormat::Json => to_json(&ModelDocument::new(&model, derivation.as_ref()))?,
    };
    outputs.deliver(out, text)
}

/// `model --physical FILE` with a `[track]`: the fitted model of D(s)
/// (docs/model.md, "The fitted model"), in the section form.
fn run_fit(args: &Args, path: &std::path::Path, outputs: Outputs, out: Option<Slot>) -> Result<()> {
    let d = corrugation_io::sources::track(path, None, &Cli)?;
    let request = FitRequest {
        fmin: args.fmin,
        fmax: args.fmax,
        points: args.points,
        tolerance: args.tolerance,
        max_order: args.max_order,
    };
    // The band and samples of the fit, a band's field named as its flag.
    let fitted = fit_within(&d, path, request, &args.budget, "--")?;
    let text = match args.format {
        ModelFormat::Toml => corrugation_io::fit::fitted_toml(&file_name(path), &d, &fitted),
        ModelFormat::Json => to_json(&fitted_document(&fitted.model, Some(fitted.seconds)))?,
    };
    outputs.deliver(out, text)
}
