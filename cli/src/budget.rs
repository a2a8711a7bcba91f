//! Memory and time of a run, estimated from its sizes before the work
//! starts: a run that cannot fit is refused with the figure it would need,
//! and one estimated past a day needs `--allow-long`. The estimates are
//! the library's ([`corrugation::estimate`]), and so is the check
//! ([`corrugation::budget::Budget`], run against this machine by
//! [`check_budget`], whose test names these flags); this file gives it
//! the flags.

use anyhow::Result;
use clap::Args as ClapArgs;
use corrugation_io::checks::check_budget;

/// The flags of the budget's fields.
const BUDGET_FLAGS: &[(&str, &str)] = &[
    ("max_memory", "--max-memory"),
    ("allow_long", "--allow-long"),
];

/// The budget flags every command with sized work takes.
#[derive(Debug, Clone, Copy, Default, ClapArgs)]
pub struct BudgetArgs {
    /// Memory this run may use, GB (default: the memory available now).
    #[arg(long, value_name = "GB", allow_negative_numbers = true)]
    pub max_memory: Option<f64>,
    /// Run even when the estimated time is above 24 hours.
    #[arg(long)]
    pub allow_long: bool,
}

impl BudgetArgs {
    /// Checks `what` (e.g. "the simulation (30000 points, 1e9 passes)"),
    /// estimated at `bytes` of memory and `seconds` of time on this machine
    /// ([`check_budget`]); prints the estimate of a long run on stderr.
    pub fn check(&self, what: &str, bytes: f64, seconds: f64) -> Result<()> {
        let limits = (self.max_memory, self.allow_long);
        if let Some(said) = check_budget(limits, BUDGET_FLAGS, what, (bytes, seconds))? {
            eprintln!("{said}");
        }
        Ok(())
    }
}

/// The budget flags as the I/O crate's budget of sized work.
impl corrugation_io::checks::WorkBudget for BudgetArgs {
    fn check_work(&self, what: &str, bytes: f64, seconds: f64) -> Result<()> {
        self.check(what, bytes, seconds)
    }
}
