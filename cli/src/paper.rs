//! `corrugation paper`: every figure of the paper reproduced, with a report.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, anyhow};
use clap::Args as ClapArgs;
use corrugation::paper::{self, PaperSettings, Step};
use indicatif::{ProgressBar, ProgressStyle};

use super::output::{self, Interrupted, Lock, Outputs, parse_seed};
use corrugation_io::report::paper_summary;
use corrugation_render::paper::{StageObserver, Stages, Stopped, paper_files};

/// Arguments of `corrugation paper`.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Output folder for the figures (<stem>.png, .svg, .csv per figure)
    /// and report.md / report.html; checked writable and locked before the
    /// work, every file written together at the end. Finished stages are
    /// kept in <out>/.partial/ so that an interrupted run resumes.
    #[arg(
        long,
        visible_alias = "out-dir",
        value_name = "DIR",
        default_value = "out/paper"
    )]
    pub out: PathBuf,
    /// Coarser and faster (seconds), for CI: the same files, coarser data.
    #[arg(long)]
    pub quick: bool,
    /// Seed of the random speed sequences.
    #[arg(long, default_value_t = 2007, allow_negative_numbers = true, value_parser = parse_seed)]
    pub seed: u64,
}

/// Runs the subcommand: the stages run, kept and drawn by
/// [`corrugation_render::paper::Stages`] behind the progress bar (Ctrl-C
/// stops it between stages), every file written together at the end.
pub fn run(args: Args) -> Result<()> {
    // Its stages poll Ctrl-C and keep what is finished.
    output::poll_interrupts();
    // Before the work: the folder accepts files, and no other run uses it.
    output::check_writable("--out", &args.out.join("report.md"))?;
    let _lock = Lock::acquire(&args.out)?;
    let settings = PaperSettings {
        quick: args.quick,
        seed: args.seed,
    };
    let steps: Vec<Step> = paper::steps();
    let bar = progress_bar(steps.len() as u64 + 1)?;
    let started = Instant::now();
    let told = Told { bar: &bar, started };
    let stages = Stages::new(&args.out, &settings, env!("CARGO_PKG_VERSION"), &told);
    // Test hook: stop as if killed after this many stages (in order).
    if let Some(n) = std::env::var("CORRUGATION_PAPER_STOP_AFTER")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        for (index, &step) in steps.iter().enumerate().take(n) {
            stages.stage(index, step)?;
        }
        anyhow::bail!("stopped after stage {n} (CORRUGATION_PAPER_STOP_AFTER)");
    }
    let done =
        stages
            .run(&steps, &paper::longest_first())
            .map_err(|e| match e.downcast::<Stopped>() {
                Ok(stopped) => {
                    bar.finish_and_clear();
                    Interrupted(stopped.to_string()).into()
                }
                Err(e) => e,
            })?;
    bar.set_message("writing figures and report");
    let mut outputs = Outputs::new();
    let (run, files) = paper_files(done, started.elapsed().as_secs_f64());
    for (name, bytes) in files {
        let slot = outputs.file("--out", &args.out.join(name))?;
        outputs.set(slot, bytes);
    }
    outputs.commit()?;
    bar.finish_and_clear();
    std::fs::remove_dir_all(args.out.join(".partial")).ok();
    // The closing lines on stderr: what was written, and every claim that
    // does not hold.
    let seconds = started.elapsed().as_secs_f64();
    eprint!("{}", paper_summary(&run, &args.out, seconds));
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

/// The terminal's side of the stages: the bar (or, hidden, a line per
/// stage with the time since the start), and Ctrl-C.
struct Told<'a> {
    bar: &'a ProgressBar,
    started: Instant,
}

impl StageObserver for Told<'_> {
    fn started(&self, name: &str, resumed: Option<&Path>) {
        let hidden = self.bar.is_hidden();
        let at = self.started.elapsed().as_secs_f64();
        match resumed {
            Some(cache) if hidden => {
                eprintln!("[{at:6.1} s] {name} (resumed from {})", cache.display())
            }
            Some(_) => {}
            None => {
                if hidden {
                    eprintln!("[{at:6.1} s] {name}");
                }
                self.bar.set_message(name.to_string());
            }
        }
    }

    fn finished(&self) {
        self.bar.inc(1);
    }

    fn stopping(&self) -> bool {
        output::interrupted()
    }
}
