//! Memory and time of a run, estimated from its sizes before the work
//! starts: a run that cannot fit is refused with the figure it would need,
//! and one estimated past a day needs `--allow-long`.

use anyhow::{Result, bail};
use clap::Args as ClapArgs;

/// Runs estimated above this many seconds are refused without `--allow-long`.
pub const LONG_RUN_SECONDS: f64 = 24.0 * 3600.0;

/// Runs estimated above this many seconds print the estimate at the start.
pub const ANNOUNCE_SECONDS: f64 = 10.0;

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

/// The memory available now, bytes: `MemAvailable` of /proc/meminfo where
/// there is one, else 4 GiB.
pub fn available_memory() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(4.0 * 1024f64.powi(3), |kb| kb * 1024.0)
}

/// Formats seconds for a person: s, min, h or days.
pub fn human_time(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.1} s")
    } else if seconds < 7200.0 {
        format!("{:.1} min", seconds / 60.0)
    } else if seconds < 3.0 * 86400.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else {
        format!("{:.1} days", seconds / 86400.0)
    }
}

impl BudgetArgs {
    /// Checks `what` (e.g. "the simulation (30000 points, 1e9 passes)"),
    /// estimated at `bytes` of memory and `seconds` of time on this machine:
    /// refuses what exceeds the memory limit, or a day without
    /// `--allow-long`; prints the estimate of a long run on stderr.
    pub fn check(&self, what: &str, bytes: f64, seconds: f64) -> Result<()> {
        let gb = 1e9;
        if let Some(m) = self.max_memory
            && !(m.is_finite() && m > 0.0)
        {
            bail!("--max-memory = {m}: must be a finite number of GB > 0");
        }
        let (limit, source) = match self.max_memory {
            Some(m) => (m * gb, "--max-memory"),
            None => (available_memory(), "the memory available now"),
        };
        if !(bytes.is_finite() && bytes <= limit) {
            bail!(
                "{what} would need about {:.3} GB of memory, more than {} ({:.3} GB); make it smaller{}",
                bytes / gb,
                source,
                limit / gb,
                if self.max_memory.is_some() {
                    ""
                } else {
                    ", or give --max-memory if more will be free"
                }
            );
        }
        let within_a_day = seconds.is_finite() && seconds <= LONG_RUN_SECONDS;
        if !within_a_day && !self.allow_long {
            bail!(
                "{what} is estimated at {} on this machine (more than 24 h); make it smaller, or give --allow-long to run it anyway",
                human_time(seconds)
            );
        }
        if seconds > ANNOUNCE_SECONDS {
            eprintln!(
                "{what}: estimated {} and {:.2} GB of memory",
                human_time(seconds),
                bytes / gb
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_much_memory_or_time_is_refused_with_the_figure() {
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
        let long = BudgetArgs {
            allow_long: true,
            ..b
        };
        assert!(long.check("long", 1e6, 1e6).is_ok());
        let bad = BudgetArgs {
            max_memory: Some(-1.0),
            allow_long: false,
        };
        assert!(bad.check("x", 1.0, 1.0).is_err());
    }

    #[test]
    fn available_memory_is_positive() {
        assert!(available_memory() > 0.0);
    }
}
