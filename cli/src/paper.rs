//! `corrugation paper`: every figure of the paper reproduced, with a report.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, anyhow};
use clap::Args as ClapArgs;
use corrugation::paper::{self, PaperRun, PaperSettings};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::output::{self, Interrupted, Lock, Outputs, parse_seed};
use corrugation_io::report::paper_summary;
use corrugation_io::stage::{load_stage, save_stage};
use corrugation_render::Chart;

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

use corrugation::paper::Step;

/// Runs the subcommand.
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
    let done = run_stages(&args, &settings, steps, &bar, started)?;
    bar.set_message("writing figures and report");
    let mut outputs = Outputs::new();
    let mut svgs = Vec::new();
    let mut run = PaperRun::default();
    // Each stage's figures were drawn as it finished; declared in order.
    let mut drawn = Vec::new();
    for d in done {
        run.extend(d.run);
        drawn.extend(d.drawn);
    }
    for d in drawn {
        for (name, bytes) in d.files {
            let slot = outputs.file("--out", &args.out.join(name))?;
            outputs.set(slot, bytes);
        }
        svgs.extend(d.svgs);
    }
    run.settings.push((
        "time: total".into(),
        format!("{:.2} s", started.elapsed().as_secs_f64()),
    ));
    let md = outputs.file("--out", &args.out.join("report.md"))?;
    outputs.set(md, paper::report::markdown(&run));
    let html = outputs.file("--out", &args.out.join("report.html"))?;
    outputs.set(html, paper::report::html(&run, &svgs));
    outputs.commit()?;
    bar.finish_and_clear();
    std::fs::remove_dir_all(args.out.join(".partial")).ok();
    // The closing lines on stderr: what was written, and every claim that
    // does not hold.
    let seconds = started.elapsed().as_secs_f64();
    eprint!("{}", paper_summary(&run, &args.out, seconds));
    Ok(())
}

/// The files of one drawn figure, (file name, bytes), and each of its
/// charts' (file stem, SVG), the figure's own first.
struct Drawn {
    files: Vec<(String, Vec<u8>)>,
    svgs: Vec<(String, String)>,
}

/// The files of one chart, as `Chart::save` writes them (`<stem>.png`,
/// `.svg`, `.csv`, and the log companion's `<stem>_log.png`, `.svg`), to
/// be declared to the outputs and written at the commit.
fn draw(chart: &Chart, stem: &str) -> Result<Drawn> {
    let svg = chart.svg()?;
    let mut files = vec![
        (format!("{stem}.png"), chart.png()?),
        (format!("{stem}.svg"), svg.clone().into_bytes()),
        (format!("{stem}.csv"), chart.0.csv()?.into_bytes()),
    ];
    let mut svgs = vec![(stem.to_string(), svg)];
    if let Some(log) = chart.0.log_view() {
        let log_chart = Chart(&log);
        let log_stem = format!("{stem}_log");
        let log_svg = log_chart.svg()?;
        files.push((format!("{log_stem}.png"), log_chart.png()?));
        files.push((format!("{log_stem}.svg"), log_svg.clone().into_bytes()));
        svgs.push((log_stem, log_svg));
    }
    Ok(Drawn { files, svgs })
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

/// A finished stage: what it added to the run, and its figures drawn.
struct Done {
    run: PaperRun,
    drawn: Vec<Drawn>,
}

/// Each figure of `run` drawn on its own (in parallel), in order.
fn draw_all(run: PaperRun) -> Result<Done> {
    let drawn = run
        .figures
        .par_iter()
        .map(|fig| draw(&Chart(fig), &fig.stem))
        .collect::<Result<_>>()?;
    Ok(Done { run, drawn })
}

/// What every stage needs: the arguments, the settings, the bar, the
/// start of the run and the resume cache's stamp.
struct Context<'a> {
    args: &'a Args,
    settings: &'a PaperSettings,
    bar: &'a ProgressBar,
    started: Instant,
    stamp: String,
}

impl Context<'_> {
    /// The cache file of stage `index`.
    fn cache(&self, index: usize) -> PathBuf {
        self.args
            .out
            .join(".partial")
            .join(format!("step{index:02}.json"))
    }

    /// Stage `index` resumed from its cache, or run and cached (with its
    /// time in the settings); not drawn.
    fn stage(&self, index: usize, (name, step): Step) -> Result<PaperRun> {
        let cache = self.cache(index);
        let hidden = self.bar.is_hidden();
        let at = self.started.elapsed().as_secs_f64();
        if let Some(done) = load_stage::<PaperRun>(&cache, &self.stamp) {
            if hidden {
                eprintln!("[{at:6.1} s] {name} (resumed from {})", cache.display());
            }
            self.bar.inc(1);
            return Ok(done);
        }
        if hidden {
            eprintln!("[{at:6.1} s] {name}");
        }
        self.bar.set_message(name);
        let t = Instant::now();
        let mut run = PaperRun::default();
        step(self.settings, &mut run).map_err(|e| anyhow!("{name}: {e}"))?;
        run.settings.push((
            format!("time: {name}"),
            format!("{:.2} s", t.elapsed().as_secs_f64()),
        ));
        save_stage(&cache, &self.stamp, &run)?;
        self.bar.inc(1);
        Ok(run)
    }
}

/// Runs the stages, each figure drawn as its stage finishes. Finished
/// stages are kept in DIR/.partial/ so that an interrupted run resumes
/// where it stopped; the caller removes the folder once the run completes.
///
/// The stages run side by side on the thread pool, longest first
/// ([`paper::longest_first`]), their own parallel loops sharing the cores,
/// so that both cores stay busy to the end; the results are put together
/// in the stages' order (the same report and files as one after the
/// other). After Ctrl-C no further stage starts; those running finish and
/// are kept.
fn run_stages(
    args: &Args,
    settings: &PaperSettings,
    steps: Vec<Step>,
    bar: &ProgressBar,
    started: Instant,
) -> Result<Vec<Done>> {
    let cx = Context {
        args,
        settings,
        bar,
        started,
        stamp: format!("{} {settings:?}", env!("CARGO_PKG_VERSION")),
    };
    // Test hook: stop as if killed after this many stages (in order).
    if let Some(n) = std::env::var("CORRUGATION_PAPER_STOP_AFTER")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        for (index, &step) in steps.iter().enumerate().take(n) {
            cx.stage(index, step)?;
        }
        anyhow::bail!("stopped after stage {n} (CORRUGATION_PAPER_STOP_AFTER)");
    }
    let slots: Vec<std::sync::Mutex<Option<Result<Done>>>> =
        steps.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let order = paper::longest_first();
    rayon::scope_fifo(|scope| {
        for &index in &order {
            let (cx, slot, step) = (&cx, &slots[index], steps[index]);
            scope.spawn_fifo(move |_| {
                if output::interrupted() {
                    return;
                }
                let done = cx.stage(index, step).and_then(draw_all);
                *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(done);
            });
        }
    });
    collect_stages(slots, &steps, &cx)
}

/// The stages' results in order: the first failure in the stages' order,
/// or after Ctrl-C the stages finished and kept, or every stage.
fn collect_stages(
    slots: Vec<std::sync::Mutex<Option<Result<Done>>>>,
    steps: &[Step],
    cx: &Context,
) -> Result<Vec<Done>> {
    let total = steps.len();
    let mut done = Vec::with_capacity(total);
    let mut missing = Vec::new();
    for (slot, (name, _)) in slots.into_iter().zip(steps) {
        match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(d) => done.push(d?),
            None => missing.push(*name),
        }
    }
    if !missing.is_empty() || output::interrupted() {
        cx.bar.finish_and_clear();
        return Err(Interrupted(format!(
            "stopped with {} of {total} stages finished (not run: {}); the finished stages are \
             kept in {}: run the same command again to resume from there",
            done.len(),
            if missing.is_empty() {
                "none".to_string()
            } else {
                missing.join(", ")
            },
            cx.args.out.join(".partial").display()
        ))
        .into());
    }
    Ok(done)
}
