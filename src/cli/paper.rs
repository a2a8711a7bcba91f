//! `corrugation paper`: every figure of the paper reproduced, with a report.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, anyhow};
use clap::Args as ClapArgs;
use corrugation::paper::{self, PaperRun, PaperSettings};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use super::common::write_atomic;
use super::plot::Chart;

/// Arguments of `corrugation paper`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Output folder for the figures (PNG, SVG, CSV) and the report.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
    /// Coarser and faster (seconds), for CI: the same files, coarser data.
    #[arg(long)]
    pub quick: bool,
    /// Seed of the random speed sequences.
    #[arg(long, default_value_t = 2007)]
    pub seed: u64,
}

use corrugation::paper::Step;

/// A finished stage, saved for resuming.
#[derive(Serialize, Deserialize)]
struct Stage {
    stamp: String,
    run: PaperRun,
}

/// A stage saved by an interrupted run with the same version and settings.
fn load_stage(path: &std::path::Path, stamp: &str) -> Option<PaperRun> {
    let text = std::fs::read_to_string(path).ok()?;
    let stage: Stage = serde_json::from_str(&text).ok()?;
    (stage.stamp == stamp).then_some(stage.run)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let settings = PaperSettings {
        quick: args.quick,
        seed: args.seed,
    };
    let steps: Vec<Step> = paper::steps();
    let bar = progress_bar(steps.len() as u64 + 1)?;
    let started = Instant::now();
    let mut run = run_stages(&args, &settings, steps, &bar, started)?;
    bar.set_message("rendering figures and report");
    let mut svgs = Vec::new();
    for fig in &run.figures {
        svgs.extend(Chart(fig).save(&args.out, &fig.stem)?);
    }
    run.settings.push((
        "time: total".into(),
        format!("{:.2} s", started.elapsed().as_secs_f64()),
    ));
    write_atomic(
        &args.out.join("report.md"),
        paper::report::markdown(&run).as_bytes(),
    )?;
    write_atomic(
        &args.out.join("report.html"),
        paper::report::html(&run, &svgs).as_bytes(),
    )?;
    bar.finish_and_clear();
    std::fs::remove_dir_all(args.out.join(".partial")).ok();
    summarise(&run, &args, started);
    Ok(())
}

/// A progress bar on a terminal, a hidden one otherwise (stages are then
/// logged line by line).
fn progress_bar(len: u64) -> Result<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return Ok(ProgressBar::hidden());
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .map_err(|e| anyhow!("{e}"))?
            .progress_chars("=> "),
    );
    Ok(b)
}

/// Runs the stages in order. Finished stages are kept in DIR/.partial/ so
/// that an interrupted run resumes where it stopped; the caller removes the
/// folder once the run completes.
fn run_stages(
    args: &Args,
    settings: &PaperSettings,
    steps: Vec<Step>,
    bar: &ProgressBar,
    started: Instant,
) -> Result<PaperRun> {
    let partial = args.out.join(".partial");
    let stamp = format!("{} {settings:?}", env!("CARGO_PKG_VERSION"));
    let mut run = PaperRun::default();
    for (index, (name, step)) in steps.into_iter().enumerate() {
        bar.set_message(name);
        let cache = partial.join(format!("step{index:02}.json"));
        if let Some(done) = load_stage(&cache, &stamp) {
            if bar.is_hidden() {
                eprintln!(
                    "[{:6.1} s] {name} (resumed from {})",
                    started.elapsed().as_secs_f64(),
                    cache.display()
                );
            }
            run.extend(done);
            bar.inc(1);
            continue;
        }
        if bar.is_hidden() {
            eprintln!("[{:6.1} s] {name}", started.elapsed().as_secs_f64());
        }
        let t = Instant::now();
        let before = run.lengths();
        step(settings, &mut run).map_err(|e| anyhow!("{name}: {e}"))?;
        run.settings.push((
            format!("time: {name}"),
            format!("{:.2} s", t.elapsed().as_secs_f64()),
        ));
        let stage = Stage {
            stamp: stamp.clone(),
            run: run.delta(before),
        };
        write_atomic(&cache, serde_json::to_string(&stage)?.as_bytes())?;
        bar.inc(1);
        // Test hook: stop as if killed after this many stages.
        if std::env::var("CORRUGATION_PAPER_STOP_AFTER")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
            == Some(index + 1)
        {
            anyhow::bail!(
                "stopped after stage {} (CORRUGATION_PAPER_STOP_AFTER)",
                index + 1
            );
        }
    }
    Ok(run)
}

/// The closing lines on stderr: what was written, and every claim that
/// does not hold.
fn summarise(run: &PaperRun, args: &Args, started: Instant) {
    let failed: Vec<_> = run.claims.iter().filter(|c| !c.holds).collect();
    eprintln!(
        "wrote {} figures and report.md/report.html to {} in {:.1} s; {} of {} claims hold",
        run.figures.len(),
        args.out.display(),
        started.elapsed().as_secs_f64(),
        run.claims.len() - failed.len(),
        run.claims.len()
    );
    for c in failed {
        eprintln!(
            "  claim not reproduced ({}): {} — we find {}",
            c.figure, c.paper_says, c.we_find
        );
    }
}
