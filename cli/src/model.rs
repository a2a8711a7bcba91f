//! `corrugation model`: the modal model from a preset, from physical
//! parameters, or (validated and echoed) from a modal-model TOML.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::growth::source::SourceKind;
use corrugation::physical::{self, Derivation};
use serde::Serialize;

use super::common::{emit, fmt_f64, load_any_model, read_text, to_json};
use super::output::{Outputs, Slot, parse_count};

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

#[derive(Serialize)]
struct ModeJson {
    frequency_hz: f64,
    damping_ratio: f64,
    modal_mass: f64,
    wheel_participation: f64,
}

#[derive(Serialize)]
struct ContactJson {
    semi_axis_rolling_m: f64,
    semi_axis_lateral_m: f64,
    peak_pressure_pa: f64,
    approach_m: f64,
    eccentricity: f64,
    effective_modulus_pa: f64,
    wheel_load_n: f64,
}

#[derive(Serialize)]
struct ModelJson {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    mean_speed: f64,
    contact_stiffness: f64,
    wear_gain: f64,
    wear_acceleration: f64,
    modes: Vec<ModeJson>,
    /// sum_i K_ci / w_i^2; 1 for a physical model (A(0) = 1).
    static_force_fraction: f64,
    /// The derivation's quantities, at the top level.
    #[serde(flatten)]
    derivation: Option<DerivationJson>,
}

#[derive(Serialize)]
struct DerivationJson {
    contact: ContactJson,
    /// 0-based index into `modes` of the wheel-on-contact-spring mode.
    contact_mode: usize,
    traction_ratio: f64,
    traction_force_n: f64,
    creepage: f64,
    frictional_work_j_per_m: f64,
    steady_wear_per_pass_m: f64,
    load_sensitivity: f64,
    creep_coefficient: f64,
    wear_gain_per_real_pass: f64,
}

fn modes_json(model: &ModalModel) -> Vec<ModeJson> {
    model
        .modes
        .iter()
        .map(|m| ModeJson {
            frequency_hz: m.frequency_hz,
            damping_ratio: m.damping_ratio,
            modal_mass: m.modal_mass,
            wheel_participation: m.wheel_participation,
        })
        .collect()
}

/// The JSON document. The derivation's quantities sit at the top level
/// beside the model keys, so `contact`, `creep_coefficient`,
/// `steady_wear_per_pass_m`, `traction_ratio` are top-level keys.
fn json_of(model: &ModalModel, derivation: Option<&Derivation>) -> Result<String> {
    let doc = ModelJson {
        name: model.name.clone(),
        mean_speed: model.mean_speed,
        contact_stiffness: model.contact_stiffness,
        wear_gain: model.wear_gain,
        wear_acceleration: model.wear_acceleration,
        modes: modes_json(model),
        static_force_fraction: model.static_force_fraction(),
        derivation: derivation.map(|d| DerivationJson {
            contact: ContactJson {
                semi_axis_rolling_m: d.contact.semi_axis_rolling,
                semi_axis_lateral_m: d.contact.semi_axis_lateral,
                peak_pressure_pa: d.contact.peak_pressure,
                approach_m: d.contact.approach,
                eccentricity: d.contact.eccentricity,
                effective_modulus_pa: d.contact.effective_modulus,
                wheel_load_n: d.contact.load,
            },
            contact_mode: d.contact_mode,
            traction_ratio: d.wear.traction_ratio,
            traction_force_n: d.wear.traction_force,
            creepage: d.wear.creepage,
            frictional_work_j_per_m: d.wear.frictional_work,
            steady_wear_per_pass_m: d.wear.steady_wear_per_pass,
            load_sensitivity: d.wear.load_sensitivity,
            creep_coefficient: d.wear.creep_coefficient,
            wear_gain_per_real_pass: d.wear.wear_gain,
        }),
    };
    to_json(&doc)
}

/// The modal-model TOML, with the derivation as leading comments.
fn toml_of(model: &ModalModel, derivation: Option<&Derivation>, source: &str) -> String {
    let mut s = String::new();
    s.push_str(&format!("# Modal model (eq 1-9) from {source}.\n"));
    if let Some(d) = derivation {
        let c = &d.contact;
        let w = &d.wear;
        let lines = [
            ("Hertz semi-axis along the rail a, m", c.semi_axis_rolling),
            ("Hertz semi-axis across the rail b, m", c.semi_axis_lateral),
            ("peak pressure p0, Pa", c.peak_pressure),
            ("approach delta, m", c.approach),
            (
                "contact stiffness k_c = 3 P0 / (2 delta), N/m",
                c.contact_stiffness,
            ),
            ("traction ratio q = T / (mu P0)", w.traction_ratio),
            ("traction T, N", w.traction_force),
            ("Carter creepage xi", w.creepage),
            ("steady wear per real pass dz0, m", w.steady_wear_per_pass),
            (
                "load sensitivity c = d ln dz0 / d ln P at fixed T",
                w.load_sensitivity,
            ),
            ("creep coefficient C_xi = -c", w.creep_coefficient),
            (
                "wear gain per real pass K_b = C_xi k_c dz0 / P0",
                w.wear_gain,
            ),
        ];
        for (what, v) in lines {
            s.push_str(&format!("# {what}: {}\n", fmt_f64(v)));
        }
        s.push_str(&format!(
            "# mode {} is the wheel on the contact spring (contact damping ratio); the others \
             take the rail damping ratio.\n",
            d.contact_mode + 1
        ));
    }
    s.push_str(&format!(
        "# static force fraction sum_i K_ci / w_i^2 = {} (1 for a physical model: A(0) = 1)\n",
        fmt_f64(model.static_force_fraction())
    ));
    s.push_str(&model.to_toml_string());
    s
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut outputs = Outputs::new();
    for (flag, p) in [("--physical", &args.physical), ("--model", &args.model)] {
        if let Some(p) = p {
            outputs.input(flag, p);
        }
    }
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
        (Some(name), None, None) => {
            let params = physical::preset(name).ok_or_else(|| {
                anyhow!(
                    "--preset {name}: unknown preset (known: {})",
                    physical::PRESET_NAMES.join(", ")
                )
            })?;
            let d = physical::derive(&params).map_err(|e| anyhow!("preset {name}: {e}"))?;
            (d.model.clone(), Some(d), format!("preset {name}"))
        }
        (None, Some(path), None) => {
            let text = read_text(path)?;
            if SourceKind::of_physical(&text) == SourceKind::Track {
                return run_fit(&args, path, outputs, out);
            }
            let d = super::common::derive_physical(path, &text)?;
            // Name the file by its file name only, so that the output does
            // not depend on where the file was found.
            let file = path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            (
                d.model.clone(),
                Some(d),
                format!("physical parameters {file}"),
            )
        }
        (None, None, Some(path)) => {
            let m = load_any_model(path)?;
            let file = path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            (m, None, format!("modal model {file} (validated)"))
        }
        _ => bail!("give exactly one of --preset, --physical, --model"),
    };
    let text = match args.format {
        ModelFormat::Toml => toml_of(&model, derivation.as_ref(), &source),
        ModelFormat::Json => json_of(&model, derivation.as_ref())?,
    };
    match out {
        Some(slot) => {
            outputs.set(slot, text);
            outputs.commit()
        }
        None => emit(&text, None),
    }
}

/// `model --physical FILE` with a `[track]`: the fitted model of D(s)
/// (docs/model.md, "The fitted model"), in the section form.
fn run_fit(
    args: &Args,
    path: &std::path::Path,
    mut outputs: Outputs,
    out: Option<Slot>,
) -> Result<()> {
    use corrugation::fit::{FitOptions, fit_pass_dynamics};
    let d = super::track_growth::load(path, None)?;
    let (band, points) = super::track_growth::fit_band(&d, args.fmin, args.fmax, args.points)?;
    let defaults = FitOptions::default();
    let options = FitOptions {
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        max_order: args.max_order.unwrap_or(defaults.max_order),
        ..defaults
    };
    let (bytes, seconds) = super::budget::fit_estimate(points, options.max_order);
    args.budget.check(
        &format!(
            "the fit of D(s) on {points} samples up to order {}",
            options.max_order
        ),
        bytes,
        seconds,
    )?;
    let start = std::time::Instant::now();
    let fit = fit_pass_dynamics(&d.transfer, [band.fmin_hz, band.fmax_hz], points, &options)
        .map_err(|e| {
            anyhow!(
                "{}: the fit of D(s) over {} to {} Hz: {e}",
                path.display(),
                band.fmin_hz,
                band.fmax_hz
            )
        })?;
    let seconds = start.elapsed().as_secs_f64();
    let model = d
        .fitted_model(fit.clone())
        .map_err(|e| anyhow!("{}: the fitted model: {e}", path.display()))?;
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let text = match args.format {
        ModelFormat::Toml => format!(
            "# Fitted model of D(s) = k_c G / (1 + k_c G) (docs/model.md, \"The fitted model\")\n\
             # from physical parameters {file} (track at {}), by vector fitting with D(0) = 1:\n\
             # order {}, fit error max |D_fit - D| / max |1 - D| = {} on {} samples over \n\
             # fit_band_hz. A(s; a) = 1 + K_b H(k)^2 (1 - D(a s)).\n{}",
            d.contact_position,
            fit.order(),
            fmt_f64(fit.error),
            points,
            model.to_toml_string()
        ),
        ModelFormat::Json => fit_json(&model, fit.order(), seconds)?,
    };
    match out {
        Some(slot) => {
            outputs.set(slot, text);
            outputs.commit()
        }
        None => emit(&text, None),
    }
}

/// The JSON document of a fitted model: the TOML keys, `sections` (each
/// with b1, b0, a1, a0 or r, p), `order`, `fit_seconds` and
/// `static_force_fraction` (D(0)).
fn fit_json(model: &ModalModel, order: usize, seconds: f64) -> Result<String> {
    use corrugation::fit::Section;
    let sections: Vec<serde_json::Value> = model
        .fit_sections
        .iter()
        .map(|t| match *t {
            Section::Second { b1, b0, a1, a0 } => {
                serde_json::json!({"b1": b1, "b0": b0, "a1": a1, "a0": a0})
            }
            Section::First { r, p } => serde_json::json!({"r": r, "p": p}),
        })
        .collect();
    let doc = serde_json::json!({
        "name": model.name,
        "mean_speed": model.mean_speed,
        "contact_stiffness": model.contact_stiffness,
        "wheel_load": model.wheel_load,
        "wear_gain": model.wear_gain,
        "wear_acceleration": model.wear_acceleration,
        "contact_filter": model.filter().name(),
        "contact_semi_axis": model.contact_semi_axis,
        "fit_band_hz": model.fit_band_hz,
        "fit_error": model.fit_error,
        "order": order,
        "fit_seconds": seconds,
        "sections": sections,
        "static_force_fraction": model.static_force_fraction(),
    });
    to_json(&doc)
}
