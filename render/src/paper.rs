//! The paper's reproduction as files: its stages
//! ([`corrugation::paper::steps`]) run side by side, each kept in a cache
//! file for resuming ([`corrugation_io::stage`], `<out>/.partial/stepNN.json`)
//! and its figures drawn as it finishes ([`draw`]: `<stem>.png`, `.svg`,
//! `.csv` and a log companion's); then every file of the run with the
//! report ([`paper_files`]: report.md, report.html with the SVGs inline).
//!
//! A front end passes a [`StageObserver`] (its progress bar, its Ctrl-C):
//! this module only runs, keeps and draws.
//!
//! # Example
//!
//! ```
//! use corrugation::figures::{Curve, CurveStyle, Figure};
//! use corrugation_render::Chart;
//! use corrugation_render::paper::draw;
//! let mut fig = Figure::new("fig_x", "A line", "x (m)", "y (m)");
//! let line = Curve::new("y = 2x", vec![0.0, 1.0], vec![0.0, 2.0], CurveStyle::Line, 0);
//! fig.curves.push(line);
//! let d = draw(&Chart(&fig), "fig_x").unwrap();
//! let names: Vec<&str> = d.files.iter().map(|(n, _)| n.as_str()).collect();
//! assert_eq!(names, ["fig_x.png", "fig_x.svg", "fig_x.csv"]);
//! assert_eq!(d.files[2].1, fig.csv().unwrap().into_bytes());
//! ```

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Result, anyhow};
use corrugation::paper::{self, PaperRun, PaperSettings, Step};
use corrugation_io::stage::{load_stage, save_stage};
use rayon::prelude::*;

use crate::Chart;

/// The files of one drawn figure, (file name, bytes), and each of its
/// charts' (file stem, SVG), the figure's own first.
pub struct Drawn {
    /// (file name, bytes): `<stem>.png`, `.svg`, `.csv`, then the log
    /// companion's `<stem>_log.png`, `.svg` where the figure has one.
    pub files: Vec<(String, Vec<u8>)>,
    /// (file stem, SVG text) of each chart, for the HTML report.
    pub svgs: Vec<(String, String)>,
}

/// The files of one chart ([`Chart::png`], [`Chart::svg`] and the
/// figure's CSV: `<stem>.png`, `.svg`, `.csv`, and the log companion's
/// `<stem>_log.png`, `.svg`), to be declared to a run's outputs and
/// written at its commit.
pub fn draw(chart: &Chart, stem: &str) -> Result<Drawn> {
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

/// A finished stage: what it added to the run, and its figures drawn.
pub struct Done {
    /// The stage's figures, claims, settings and notes.
    pub run: PaperRun,
    /// Its figures drawn, in order.
    pub drawn: Vec<Drawn>,
}

/// Each figure of `run` drawn on its own (in parallel), in order.
pub fn draw_all(run: PaperRun) -> Result<Done> {
    let drawn = run
        .figures
        .par_iter()
        .map(|fig| draw(&Chart(fig), &fig.stem))
        .collect::<Result<_>>()?;
    Ok(Done { run, drawn })
}

/// What a front end is told of the stages, and asked before each starts.
pub trait StageObserver: Sync {
    /// Stage `name` starts; or, with `resumed` (its cache file), it is taken
    /// back from a run stopped before.
    fn started(&self, name: &str, resumed: Option<&Path>);
    /// A stage is finished (run and kept, or resumed).
    fn finished(&self);
    /// Whether no further stage is to start (Ctrl-C): those running finish
    /// and are kept.
    fn stopping(&self) -> bool;
}

/// A run stopped before every stage finished ([`Stages::run`] with
/// [`StageObserver::stopping`]): how many finished, which did not run, and
/// the folder that keeps the finished ones. Its text says how to resume.
#[derive(Debug)]
pub struct Stopped {
    /// Stages finished and kept.
    pub finished: usize,
    /// Stages in all.
    pub total: usize,
    /// The names of the stages not run, in order.
    pub missing: Vec<&'static str>,
    /// The folder of the kept stages (`<out>/.partial`).
    pub kept_in: PathBuf,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let not_run = if self.missing.is_empty() {
            "none".to_string()
        } else {
            self.missing.join(", ")
        };
        write!(
            f,
            "stopped with {} of {} stages finished (not run: {not_run}); the finished stages are \
             kept in {}: run the same command again to resume from there",
            self.finished,
            self.total,
            self.kept_in.display()
        )
    }
}

impl std::error::Error for Stopped {}

/// The stages of one reproduction into the folder `out`: the settings,
/// the stamp of its cache files (program version and settings: a cache of
/// another version or other settings is run again) and the observer.
pub struct Stages<'a> {
    settings: &'a PaperSettings,
    partial: PathBuf,
    stamp: String,
    observer: &'a dyn StageObserver,
}

impl<'a> Stages<'a> {
    /// The stages of a run into `out` with `settings`, made by the program
    /// of `version`, told to `observer`.
    pub fn new(
        out: &Path,
        settings: &'a PaperSettings,
        version: &str,
        observer: &'a dyn StageObserver,
    ) -> Self {
        Stages {
            settings,
            partial: out.join(".partial"),
            stamp: format!("{version} {settings:?}"),
            observer,
        }
    }

    /// The cache file of stage `index`: `<out>/.partial/stepNN.json`.
    pub fn cache(&self, index: usize) -> PathBuf {
        self.partial.join(format!("step{index:02}.json"))
    }

    /// Stage `index` resumed from its cache, or run and cached (with its
    /// time, s, in the settings as `time: <name>`); not drawn. A failure
    /// names the stage.
    pub fn stage(&self, index: usize, (name, step): Step) -> Result<PaperRun> {
        let cache = self.cache(index);
        if let Some(done) = load_stage::<PaperRun>(&cache, &self.stamp) {
            self.observer.started(name, Some(&cache));
            self.observer.finished();
            return Ok(done);
        }
        self.observer.started(name, None);
        let t = Instant::now();
        let mut run = PaperRun::default();
        step(self.settings, &mut run).map_err(|e| anyhow!("{name}: {e}"))?;
        run.settings.push((
            format!("time: {name}"),
            format!("{:.2} s", t.elapsed().as_secs_f64()),
        ));
        save_stage(&cache, &self.stamp, &run)?;
        self.observer.finished();
        Ok(run)
    }

    /// Runs `steps`, each figure drawn as its stage finishes, in `order`
    /// (e.g. [`paper::longest_first`]) side by side on the thread pool,
    /// their own parallel loops sharing the cores; the results in the
    /// stages' order (the same report and files as one after the other).
    /// Once the observer says stop no further stage starts, and the run
    /// ends in [`Stopped`] (an error of that type). The caller removes
    /// `<out>/.partial` once the run completes.
    pub fn run(&self, steps: &[Step], order: &[usize]) -> Result<Vec<Done>> {
        let slots: Vec<Mutex<Option<Result<Done>>>> =
            steps.iter().map(|_| Mutex::new(None)).collect();
        rayon::scope_fifo(|scope| {
            for &index in order {
                let (slot, step) = (&slots[index], steps[index]);
                scope.spawn_fifo(move |_| {
                    if self.observer.stopping() {
                        return;
                    }
                    let done = self.stage(index, step).and_then(draw_all);
                    *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(done);
                });
            }
        });
        self.collect(slots, steps)
    }

    /// The stages' results in order: the first failure in the stages'
    /// order, or after a stop the stages finished and kept, or every stage.
    fn collect(
        &self,
        slots: Vec<Mutex<Option<Result<Done>>>>,
        steps: &[Step],
    ) -> Result<Vec<Done>> {
        let mut done = Vec::with_capacity(steps.len());
        let mut missing = Vec::new();
        for (slot, (name, _)) in slots.into_iter().zip(steps) {
            match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
                Some(d) => done.push(d?),
                None => missing.push(*name),
            }
        }
        if !missing.is_empty() || self.observer.stopping() {
            return Err(Stopped {
                finished: done.len(),
                total: steps.len(),
                missing,
                kept_in: self.partial.clone(),
            }
            .into());
        }
        Ok(done)
    }
}

/// Every file of a finished reproduction, in the order to declare them:
/// each stage's drawn figures ([`Done::drawn`]), then `report.md` and
/// `report.html` ([`paper::report`], the SVGs inline), with the run put
/// together in the stages' order and its total time, `seconds`, in its
/// settings (`time: total`). Returns the run (for the closing summary)
/// and the files as (name in the output folder, bytes).
pub fn paper_files(done: Vec<Done>, seconds: f64) -> (PaperRun, Vec<(String, Vec<u8>)>) {
    let mut run = PaperRun::default();
    let mut files = Vec::new();
    let mut svgs = Vec::new();
    for d in done {
        run.extend(d.run);
        for drawn in d.drawn {
            files.extend(drawn.files);
            svgs.extend(drawn.svgs);
        }
    }
    run.settings
        .push(("time: total".into(), format!("{seconds:.2} s")));
    files.push((
        "report.md".into(),
        paper::report::markdown(&run).into_bytes(),
    ));
    files.push((
        "report.html".into(),
        paper::report::html(&run, &svgs).into_bytes(),
    ));
    (run, files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::figures::{Curve, CurveStyle, Figure};
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

    /// Counts what it is told; stops when asked to.
    #[derive(Default)]
    struct Count {
        started: AtomicUsize,
        resumed: AtomicUsize,
        finished: AtomicUsize,
        stop: AtomicBool,
    }

    impl StageObserver for Count {
        fn started(&self, _: &str, resumed: Option<&Path>) {
            let c = if resumed.is_some() {
                &self.resumed
            } else {
                &self.started
            };
            c.fetch_add(1, Ordering::SeqCst);
        }
        fn finished(&self) {
            self.finished.fetch_add(1, Ordering::SeqCst);
        }
        fn stopping(&self) -> bool {
            self.stop.load(Ordering::SeqCst)
        }
    }

    fn line(_: &PaperSettings, run: &mut PaperRun) -> corrugation::Result<()> {
        let mut fig = Figure::new("fig_line", "A line", "x", "y");
        let c = Curve::new("y = x", vec![0.0, 1.0], vec![0.0, 1.0], CurveStyle::Line, 0);
        fig.curves.push(c);
        run.figures.push(fig);
        run.notes.push("line".into());
        Ok(())
    }

    fn note(_: &PaperSettings, run: &mut PaperRun) -> corrugation::Result<()> {
        run.notes.push("note".into());
        Ok(())
    }

    fn fails(_: &PaperSettings, _: &mut PaperRun) -> corrugation::Result<()> {
        Err(corrugation::Error::invalid(
            "quick",
            1,
            "a stage that fails",
        ))
    }

    const SETTINGS: PaperSettings = PaperSettings {
        quick: true,
        seed: 7,
    };

    #[test]
    fn stages_are_kept_resumed_and_put_together_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let count = Count::default();
        let stages = Stages::new(dir.path(), &SETTINGS, "0.1.0", &count);
        let steps: Vec<Step> = vec![("line", line), ("note", note)];
        // Run in the reverse order: the results still come in the stages'.
        let done = stages.run(&steps, &[1, 0]).unwrap();
        assert_eq!(count.started.load(Ordering::SeqCst), 2);
        assert!(stages.cache(0).ends_with(".partial/step00.json"));
        assert!(stages.cache(1).is_file());
        let (run, files) = paper_files(done, 1.5);
        assert_eq!(run.notes, ["line", "note"]);
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "fig_line.png",
                "fig_line.svg",
                "fig_line.csv",
                "report.md",
                "report.html"
            ]
        );
        assert_eq!(run.settings.last().unwrap().1, "1.50 s");
        // A second run takes both stages back from their files: a stage
        // that would now fail is not run again.
        let again: Vec<Step> = vec![("line", fails), ("note", fails)];
        let done = stages.run(&again, &[0, 1]).unwrap();
        assert_eq!(count.resumed.load(Ordering::SeqCst), 2);
        assert_eq!(count.finished.load(Ordering::SeqCst), 4);
        assert_eq!(done[1].run.notes, ["note"]);
        // Other settings do not match the stamp: run again, and the
        // failure names its stage.
        let other = PaperSettings {
            seed: 8,
            ..SETTINGS
        };
        let e = Stages::new(dir.path(), &other, "0.1.0", &count)
            .run(&again, &[0, 1])
            .err()
            .expect("a failing stage");
        assert_eq!(e.to_string(), "line: quick = 1: a stage that fails");
    }

    #[test]
    fn a_stopped_run_names_the_stages_not_run() {
        let dir = tempfile::tempdir().unwrap();
        let count = Count::default();
        count.stop.store(true, Ordering::SeqCst);
        let stages = Stages::new(dir.path(), &SETTINGS, "0.1.0", &count);
        let steps: Vec<Step> = vec![("line", line), ("note", note)];
        let e = stages.run(&steps, &[0, 1]).err().expect("stopped");
        let s = e.downcast_ref::<Stopped>().unwrap();
        assert_eq!((s.finished, s.total), (0, 2));
        assert_eq!(s.missing, ["line", "note"]);
        assert_eq!(
            s.to_string(),
            format!(
                "stopped with 0 of 2 stages finished (not run: line, note); the finished \
                 stages are kept in {}: run the same command again to resume from there",
                dir.path().join(".partial").display()
            )
        );
        assert_eq!(count.started.load(Ordering::SeqCst), 0);
    }
}
