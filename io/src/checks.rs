//! What a front end does around the readers and the sized work of this
//! crate: the plausibility warnings of the files it reads ([`Warnings`]:
//! whether a value outside its plausible range is kept, and what is done
//! with the warning) and the budget of a piece of work estimated before it
//! starts ([`WorkBudget`]: memory in bytes, time in seconds). The command
//! line implements both with `--allow-implausible` and `--max-memory` /
//! `--allow-long`.
//!
//! # Example
//!
//! ```
//! use std::cell::RefCell;
//! use std::path::Path;
//! use corrugation::plausible::Plausibility;
//! use corrugation_io::checks::{Warnings, checked};
//!
//! /// Keeps every value with a warning, and counts the warnings kept.
//! struct Counting(RefCell<usize>);
//! impl Warnings for Counting {
//!     fn allows(&self) -> bool {
//!         true
//!     }
//!     fn keep(&self, _path: &Path, p: &Plausibility) {
//!         *self.0.borrow_mut() += p.warnings().len();
//!     }
//! }
//! let w = Counting(RefCell::new(0));
//! let read = |p: &mut Plausibility| -> anyhow::Result<f64> {
//!     // 10 MN: far above the plausible wheel loads, kept with a warning.
//!     p.check(&corrugation::plausible::WHEEL_LOAD, "wheel_load", 1e7)?;
//!     Ok(1e7)
//! };
//! assert_eq!(checked(&w, Path::new("p.toml"), read).unwrap(), 1e7);
//! assert_eq!(*w.0.borrow(), 1);
//! ```

use std::path::Path;

use anyhow::Result;
use corrugation::budget::Budget;
use corrugation::plausible::Plausibility;

/// The front end's handling of plausibility checks: whether an
/// implausible value is kept (with a warning) instead of refused, and the
/// warnings of a file read ([`checked`]).
pub trait Warnings {
    /// Whether a value outside its plausible range is kept with a warning
    /// ([`Plausibility::new`]).
    fn allows(&self) -> bool;
    /// Shows and keeps the warnings of `p`, raised reading `path`.
    fn keep(&self, path: &Path, p: &Plausibility);
}

/// The front end's budget of sized work: `what` (for example "the
/// simulation (30000 points x 1000 passes)"), estimated at `bytes` of
/// memory and `seconds` of time on this machine, refused (with the reason)
/// or allowed.
pub trait WorkBudget {
    /// Checks `what` against the budget.
    fn check_work(&self, what: &str, bytes: f64, seconds: f64) -> Result<()>;
}

/// `read` run under a fresh plausibility check as `warnings` allows, the
/// warnings kept naming `path` ([`Warnings::keep`]) where it succeeds (a
/// refused read keeps none).
pub fn checked<T>(
    warnings: &dyn Warnings,
    path: &Path,
    read: impl FnOnce(&mut Plausibility) -> Result<T>,
) -> Result<T> {
    let mut p = Plausibility::new(warnings.allows());
    let value = read(&mut p)?;
    warnings.keep(path, &p);
    Ok(value)
}

/// Checks `what`, estimated at `bytes` of memory and `seconds` of time,
/// against a front end's budget: `max_memory` GB (`None`: the memory
/// available now) and `allow_long` (a run estimated past a day), by the
/// library's [`Budget::check`] against this machine's memory
/// ([`crate::machine::memory`]); the budget's fields named in a refusal
/// as `names` says (the front end's flags or keywords,
/// [`crate::fields::render_error`]). Gives what to announce of a long run.
pub fn check_budget(
    (max_memory, allow_long): (Option<f64>, bool),
    names: &[(&str, &str)],
    what: &str,
    (bytes, seconds): (f64, f64),
) -> Result<Option<String>> {
    let named = |e| anyhow::anyhow!(crate::fields::render_error(&e, names));
    let budget = Budget::new(max_memory, allow_long).map_err(named)?;
    let machine = crate::machine::memory();
    budget.check(&machine, what, bytes, seconds).map_err(named)
}

/// The threads this process may run on (at least 1), for the estimates of
/// the work that spreads over them.
pub fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The estimated seconds of `evaluations` ln|A| evaluations and `simplex`
/// simplex work on this machine's threads ([`threads`],
/// [`corrugation::estimate::evaluation_seconds`]).
pub fn evaluation_seconds(evaluations: f64, simplex: f64) -> f64 {
    corrugation::estimate::evaluation_seconds(evaluations, simplex, threads())
}

#[cfg(test)]
pub(crate) mod tests {
    use std::cell::RefCell;

    use super::*;

    /// A front end for tests: strict or allowing, its warnings and the
    /// work it was asked to check recorded, refusing work above
    /// `max_seconds`.
    pub(crate) struct Recording {
        pub allow: bool,
        pub warnings: RefCell<Vec<String>>,
        pub work: RefCell<Vec<String>>,
        pub max_seconds: f64,
    }

    impl Recording {
        pub(crate) fn new(allow: bool) -> Recording {
            Recording {
                allow,
                warnings: RefCell::new(Vec::new()),
                work: RefCell::new(Vec::new()),
                max_seconds: f64::INFINITY,
            }
        }
    }

    impl Warnings for Recording {
        fn allows(&self) -> bool {
            self.allow
        }
        fn keep(&self, path: &Path, p: &Plausibility) {
            let mut all = self.warnings.borrow_mut();
            all.extend(
                p.warnings()
                    .iter()
                    .map(|w| format!("{}: {w}", path.display())),
            );
        }
    }

    impl WorkBudget for Recording {
        fn check_work(&self, what: &str, _bytes: f64, seconds: f64) -> Result<()> {
            self.work.borrow_mut().push(what.to_string());
            anyhow::ensure!(seconds <= self.max_seconds, "{what}: too long");
            Ok(())
        }
    }

    #[test]
    fn a_refused_read_keeps_no_warning_and_a_strict_one_refuses() {
        let read = |fail: bool| {
            move |p: &mut Plausibility| -> Result<()> {
                p.check(&corrugation::plausible::WHEEL_LOAD, "wheel_load", 1e7)?;
                anyhow::ensure!(!fail, "later refusal");
                Ok(())
            }
        };
        let allowing = Recording::new(true);
        assert!(checked(&allowing, Path::new("a.toml"), read(true)).is_err());
        assert!(allowing.warnings.borrow().is_empty());
        checked(&allowing, Path::new("a.toml"), read(false)).unwrap();
        let w = allowing.warnings.borrow();
        assert_eq!(w.len(), 1);
        assert!(w[0].starts_with("a.toml: "), "{}", w[0]);
        let strict = Recording::new(false);
        assert!(checked(&strict, Path::new("a.toml"), read(false)).is_err());
        assert!(strict.warnings.borrow().is_empty());
    }

    #[test]
    fn the_budget_names_its_fields_as_the_front_end_does() {
        let flags = [
            ("max_memory", "--max-memory"),
            ("allow_long", "--allow-long"),
        ];
        let check = |limits, bytes, seconds| check_budget(limits, &flags, "x", (bytes, seconds));
        assert!(check((Some(1.0), false), 1e6, 1.0).unwrap().is_none());
        // 8e12 bytes is 8000 GB, above 1 GB.
        let e = check((Some(1.0), false), 8e12, 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("8000.000 GB") && e.contains("--max-memory"),
            "{e}"
        );
        // 1e6 s is 11.6 days, past a day.
        let e = check((Some(1.0), false), 1e6, 1e6).unwrap_err().to_string();
        assert!(e.contains("11.6 days") && e.contains("--allow-long"), "{e}");
        assert!(check((Some(1.0), true), 1e6, 1e6).unwrap().is_some());
        let e = check((Some(-1.0), false), 1.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--max-memory = -1: must be a finite number of GB > 0"),
            "{e}"
        );
    }

    #[test]
    fn the_evaluation_time_is_the_estimate_on_this_machines_threads() {
        let t = threads();
        assert!(t >= 1);
        let direct = corrugation::estimate::evaluation_seconds(1e9, 1e6, t);
        assert_eq!(evaluation_seconds(1e9, 1e6), direct);
        // More threads never make the estimate longer.
        let one = corrugation::estimate::evaluation_seconds(1e9, 1e6, 1);
        assert!(direct <= one);
    }
}
