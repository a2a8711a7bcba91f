//! Memory and time of a run, estimated from its sizes before the work
//! starts: a run that cannot fit is refused with the figure it would need,
//! and one estimated past a day needs `--allow-long`. The estimates are
//! the library's ([`corrugation::estimate`]); this file compares them with
//! the flags.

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

/// The room left under the process's address-space limit (`ulimit -v`,
/// RLIMIT_AS), bytes: the soft limit of /proc/self/limits ("Max address
/// space") less the address space in use now (`VmSize` of
/// /proc/self/status); `None` where there is no limit or no /proc.
pub fn address_space_room() -> Option<f64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let soft = parse_address_space_limit(&limits)?;
    let used = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("VmSize:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb * 1024.0);
    Some((soft - used).max(0.0))
}

/// The soft limit of the "Max address space" line of a /proc/PID/limits
/// text, bytes; `None` where it is "unlimited" or absent.
fn parse_address_space_limit(limits: &str) -> Option<f64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse::<f64>()
        .ok()
}

/// The memory a run may use, bytes, and what sets it: `--max-memory`
/// (`max_memory`, GB) or the memory available now, whichever is given,
/// and never above the room under the address-space limit
/// ([`address_space_room`]), which an allocation past it would abort on.
pub fn memory_limit(max_memory: Option<f64>) -> (f64, &'static str) {
    let (limit, source) = match max_memory {
        Some(m) => (m * 1e9, "--max-memory"),
        None => (available_memory(), "the memory available now"),
    };
    match address_space_room() {
        Some(room) if room < limit => (
            room,
            "the room under this process's address-space limit (ulimit -v)",
        ),
        _ => (limit, source),
    }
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
        let (limit, source) = memory_limit(self.max_memory);
        if !(bytes.is_finite() && bytes <= limit) {
            bail!(
                "{what} would need about {:.3} GB of memory, more than {} ({:.3} GB); make it smaller{}",
                bytes / gb,
                source,
                limit / gb,
                if source.contains("ulimit") {
                    ", or raise the limit (ulimit -v)"
                } else if self.max_memory.is_some() {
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

/// The estimate (bytes, seconds) of a sweep of `points` on a track
/// ([`corrugation::estimate::track_sweep`]).
pub fn track_sweep_estimate(points: usize) -> (f64, f64) {
    let e = corrugation::estimate::track_sweep(points);
    (e.bytes, e.seconds)
}

/// One wheel's estimate (bytes, seconds) scaled to the train `tf` searched
/// over `band` ([`corrugation::estimate::train_factor`]).
pub fn train_estimate(
    (bytes, seconds): (f64, f64),
    tf: &corrugation::pass::train::TrainTransfer,
    band: &corrugation::growth::receptance::Band,
) -> (f64, f64) {
    let step = tf.grid_step(std::f64::consts::TAU * band.fmax_hz);
    let factor =
        corrugation::estimate::train_factor(tf.wheels().len(), tf.receptance_step() / step);
    (bytes, seconds * factor)
}

/// The estimate (bytes, seconds) of a sweep of `points` on a fitted model
/// of `sections` sections ([`corrugation::estimate::fitted_sweep`]).
pub fn fitted_sweep_estimate(points: usize, sections: usize) -> (f64, f64) {
    let e = corrugation::estimate::fitted_sweep(points, sections);
    (e.bytes, e.seconds)
}

/// The estimate (bytes, seconds) of the fit of D(s) on `samples` samples
/// up to order `max_order` ([`corrugation::estimate::fit`]).
pub fn fit_estimate(samples: usize, max_order: usize) -> (f64, f64) {
    let e = corrugation::estimate::fit(samples, max_order);
    (e.bytes, e.seconds)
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
    fn the_address_space_limit_is_read_from_proc_limits() {
        let limited = "Limit                     Soft Limit           Hard Limit           Units     \n\
                       Max cpu time              unlimited            unlimited            seconds   \n\
                       Max address space         8589934592           unlimited            bytes     \n";
        assert_eq!(parse_address_space_limit(limited), Some(8589934592.0));
        let free = limited.replace("8589934592          ", "unlimited           ");
        assert_eq!(parse_address_space_limit(&free), None);
        if let Some(room) = address_space_room() {
            assert!(room >= 0.0);
            assert!(memory_limit(None).0 <= room);
        }
    }

    #[test]
    fn available_memory_is_positive() {
        assert!(available_memory() > 0.0);
    }
}
