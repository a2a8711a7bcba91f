//! Memory and time of a run, estimated from its sizes before the work
//! starts: a run that cannot fit is refused with the figure it would need,
//! and one estimated past a day needs `--allow-long`. The estimates are
//! the library's ([`corrugation::estimate`]), and so is the check
//! ([`corrugation::budget::Budget`]); this file gives it the flags.

use anyhow::Result;
use clap::Args as ClapArgs;
use corrugation::budget::Budget;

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
    /// ([`Budget::check`]); prints the estimate of a long run on stderr.
    pub fn check(&self, what: &str, bytes: f64, seconds: f64) -> Result<()> {
        let flags = |e| super::common::with_flags(&e, BUDGET_FLAGS);
        let budget = Budget::new(self.max_memory, self.allow_long).map_err(flags)?;
        let machine = corrugation_io::machine::memory();
        if let Some(said) = budget
            .check(&machine, what, bytes, seconds)
            .map_err(flags)?
        {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_names_its_flags() {
        let b = BudgetArgs {
            max_memory: Some(1.0),
            allow_long: false,
        };
        assert!(b.check("small", 1e6, 1.0).is_ok());
        let e = b.check("big", 8e12, 1.0).unwrap_err().to_string();
        assert!(
            e.contains("8000.000 GB") && e.contains("--max-memory"),
            "{e}"
        );
        let e = b.check("long", 1e6, 1e6).unwrap_err().to_string();
        assert!(e.contains("11.6 days") && e.contains("--allow-long"), "{e}");
        let bad = BudgetArgs {
            max_memory: Some(-1.0),
            allow_long: false,
        };
        let e = bad.check("x", 1.0, 1.0).unwrap_err().to_string();
        assert!(
            e.starts_with("--max-memory = -1: must be a finite number of GB > 0"),
            "{e}"
        );
    }
}
