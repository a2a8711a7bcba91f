//! The work of each command, estimated before it runs
//! ([`corrugation::estimate`], one set of calibrated constants), said in
//! words and checked against the front end's budget ([`WorkBudget`]: the
//! memory in bytes, the time in seconds on this machine). A front end calls
//! the check of its command with its sizes; the refusal (or a long run's
//! announcement) is the budget's.
//!
//! # Example
//!
//! ```
//! use corrugation_io::checks::WorkBudget;
//!
//! /// Records what it is asked, and refuses above a gigabyte.
//! struct Gigabyte(std::cell::RefCell<Vec<String>>);
//! impl WorkBudget for Gigabyte {
//!     fn check_work(&self, what: &str, bytes: f64, _: f64) -> anyhow::Result<()> {
//!         self.0.borrow_mut().push(what.to_string());
//!         anyhow::ensure!(bytes <= 1e9, "{what}: {bytes} bytes");
//!         Ok(())
//!     }
//! }
//! let budget = Gigabyte(Default::default());
//! let model = corrugation::physical::table1_model();
//! corrugation_io::work::analytic(&model, &[1.0; 10], 400, None, &budget).unwrap();
//! assert_eq!(budget.0.borrow()[0], "the analytic solution (10 passes, 400 positions)");
//! ```

use anyhow::Result;
use corrugation::ModalModel;
use corrugation::analytic::Precision;
use corrugation::estimate::{self, SimulationSize};
use corrugation::growth::build::PreparedPass;
use corrugation::growth::source::Source;
use corrugation::multipass::Simd;
use corrugation::physical::train::TrainDerivation;
use corrugation::site::{SiteInputs, SiteWorkEstimate, estimate_train_work};
use corrugation::track::spec::{RailDynamics, TrackSpec};

use crate::checks::{WorkBudget, evaluation_seconds, threads};
use crate::report::{describe_policy_work, site_train_work};

/// The time-domain simulation of `model` on a grid of spacing `dx` (m) of
/// `size` ([`estimate::simulation`]: its points, passes, snapshots, peak
/// rows and threads, on the kernel `simd`).
pub fn simulation(
    model: &ModalModel,
    dx: f64,
    simd: Simd,
    size: &SimulationSize,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let work = estimate::simulation(model, dx, simd, size);
    let what = format!(
        "the simulation ({} points x {} passes)",
        size.points, size.passes
    );
    budget.check_work(&what, work.bytes, work.seconds)
}

/// The analytic solution on `model` after the passes `speeds` at `points`
/// positions in `precision` (`None`: auto; [`estimate::analytic`]).
pub fn analytic(
    model: &ModalModel,
    speeds: &[f64],
    points: usize,
    precision: Option<Precision>,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let work = estimate::analytic(model.sections().len(), speeds, points, precision);
    let what = format!(
        "the analytic solution ({} passes, {points} positions)",
        speeds.len()
    );
    budget.check_work(&what, work.bytes, work.seconds)
}

/// The receptances of the track `spec` (modelled or measured) at
/// `points` frequencies: the position asked, `compared` positions beside
/// it, with a `summary` its two characteristic curves and with `decay`
/// the decay rate ([`estimate::receptance`]).
pub fn receptance(
    spec: &TrackSpec,
    points: usize,
    compared: usize,
    (summary, decay): (bool, bool),
    budget: &dyn WorkBudget,
) -> Result<()> {
    let curves = 1 + compared + if summary { 2 } else { 0 } + usize::from(decay);
    let modelled = matches!(spec.dynamics, RailDynamics::Modelled(_));
    let work = estimate::receptance(points, curves, modelled);
    let what = format!("the receptance at {points} frequencies");
    budget.check_work(&what, work.bytes, work.seconds)
}

/// The response of `source` (alone or under `train`) at `points`
/// frequencies ([`estimate::response_of`]).
pub fn response(
    source: &Source,
    train: Option<&TrainDerivation>,
    points: usize,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let work = estimate::response_of(source, train, points);
    let what = format!("the response at {points} frequencies");
    budget.check_work(&what, work.bytes, work.seconds)
}

/// A sweep of `points` spreads on the pass `prepared` over `threads`
/// threads ([`estimate::sweep_of`]); `track` says it is on a track.
pub fn sweep(
    prepared: &PreparedPass,
    points: usize,
    threads: usize,
    track: bool,
    budget: &dyn WorkBudget,
) -> Result<()> {
    let e = estimate::sweep_of(prepared, points, threads);
    let on = if track { " on the track" } else { "" };
    let what = format!("the sweep of {points} points{on}");
    budget.check_work(&what, e.bytes, e.seconds)
}

/// The optimisation of a speed policy of the work `e`
/// ([`describe_policy_work`]; its time from its evaluations and simplex
/// work on this machine's threads, [`evaluation_seconds`]).
pub fn policy(e: &corrugation::optimize::WorkEstimate, budget: &dyn WorkBudget) -> Result<()> {
    let seconds = evaluation_seconds(e.log_gain_evaluations, e.simplex_work);
    budget.check_work(&describe_policy_work(e), e.bytes, seconds)
}

/// The site assessment of the work `e` (its optimal policy and the
/// observed distribution; [`evaluation_seconds`]).
pub fn site(e: &SiteWorkEstimate, budget: &dyn WorkBudget) -> Result<()> {
    let what = format!(
        "the site assessment, with {}",
        describe_policy_work(&e.policy)
    );
    let seconds = evaluation_seconds(e.log_gain_evaluations, e.simplex_work);
    budget.check_work(&what, e.bytes, seconds)
}

/// The longest a site assessment of a train runs without the front end's
/// leave for long runs, seconds (a few minutes: the work grows with the
/// train's length, the profile's lines and the distinct speeds).
pub const TRAIN_SITE_SECONDS: f64 = 300.0;

/// The work of the site assessment of a train (or a traffic of train
/// types): what it is in words ([`site_train_work`]), its memory (bytes),
/// and its time (s) over this machine's threads ([`threads`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSiteWork {
    /// What the assessment is, for the budget's messages.
    pub what: String,
    /// Memory, bytes, about.
    pub bytes: f64,
    /// Time on `threads` threads, s.
    pub seconds: f64,
    /// The threads it runs on.
    pub threads: usize,
}

/// The work of the site assessment of the train of `inputs`
/// ([`estimate_train_work`]: its time on one thread, spread over this
/// machine's threads); a front end refuses one above
/// [`TRAIN_SITE_SECONDS`] unless long runs are allowed.
pub fn site_train(inputs: &SiteInputs) -> corrugation::Result<TrainSiteWork> {
    let e = estimate_train_work(inputs)?;
    let threads = threads();
    Ok(TrainSiteWork {
        what: site_train_work(inputs, &e),
        bytes: e.bytes,
        seconds: e.seconds_one_thread / threads as f64,
        threads,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks::tests::Recording;

    #[test]
    fn each_check_is_the_librarys_estimate_and_a_refusal_is_the_budgets() {
        let model = corrugation::physical::table1_model();
        let size = SimulationSize {
            points: 1000,
            passes: 50,
            snapshots: 0,
            peak_rows: 0,
            threads: 1,
        };
        let front = Recording::new(false);
        simulation(&model, 1e-3, Simd::Scalar, &size, &front).unwrap();
        analytic(&model, &[1.0, 1.1], 7, None, &front).unwrap();
        assert_eq!(
            front.work.borrow().as_slice(),
            [
                "the simulation (1000 points x 50 passes)",
                "the analytic solution (2 passes, 7 positions)"
            ]
        );
        // A budget of no time refuses what the library estimates above 0 s.
        let none = Recording {
            max_seconds: 0.0,
            ..Recording::new(false)
        };
        let seconds = estimate::simulation(&model, 1e-3, Simd::Scalar, &size).seconds;
        assert!(seconds > 0.0);
        assert!(simulation(&model, 1e-3, Simd::Scalar, &size, &none).is_err());
        // A receptance's curves: the position, 2 compared, no summary, decay.
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/track-60e1-discrete.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let track = TrackSpec::from_toml_str(&text, |_| unreachable!("modelled")).unwrap();
        let r = estimate::receptance(400, 4, true);
        let refused = receptance(&track, 400, 2, (false, true), &none).is_err();
        assert_eq!(refused, r.seconds > 0.0);
    }
}
