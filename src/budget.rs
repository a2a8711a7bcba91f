//! The budget of a run: its work estimate (bytes of memory, seconds of
//! time; [`crate::estimate`]) against the memory this process may use and a
//! day of time, checked before any work by every front end (the command
//! line's `--max-memory` and `--allow-long`, Python's `max_memory` and
//! `allow_long`), so that a run that cannot fit is refused with the figure it
//! would need instead of aborting on an allocation, and a run past a day
//! only starts when asked for.
//!
//! What the machine says of its memory is given to the check
//! ([`MachineMemory`]: the memory available now, `MemAvailable` of
//! /proc/meminfo, and the room under the address-space limit, `ulimit -v`,
//! of /proc/self/limits and /proc/self/status): the I/O crate reads those
//! files (`corrugation_io::machine::memory`), the library only reads their
//! text ([`MachineMemory::from_proc`]) and does the arithmetic. It reads no
//! file.
//!
//! # Example
//!
//! ```
//! use corrugation::budget::{Budget, MachineMemory};
//! let machine = MachineMemory { available_bytes: Some(16e9), address_space_room: None };
//! let budget = Budget::new(Some(1.0), false).unwrap(); // 1 GB, a day at most
//! assert!(budget.check(&machine, "a small run", 1e6, 1.0).unwrap().is_none());
//! let e = budget.check(&machine, "a big run", 8e12, 1.0).unwrap_err().to_string();
//! assert!(e.contains("8000.000 GB") && e.contains("max_memory"), "{e}");
//! let e = budget.check(&machine, "a long run", 1e6, 1e6).unwrap_err().to_string();
//! assert!(e.contains("11.6 days") && e.contains("allow_long"), "{e}");
//! ```

use crate::error::{Error, Field, Result};
use crate::message;

/// Runs estimated above this many seconds (a day) are refused unless the
/// budget allows long runs.
pub const LONG_RUN_SECONDS: f64 = 24.0 * 3600.0;

/// Runs estimated above this many seconds are announced (their estimate
/// said at the start, [`Budget::check`]).
pub const ANNOUNCE_SECONDS: f64 = 10.0;

/// The memory a run may use, GB (the command line's `--max-memory`).
pub const MAX_MEMORY: Field = Field::named("max_memory");

/// Whether a run past a day may start (the command line's `--allow-long`).
pub const ALLOW_LONG: Field = Field::named("allow_long");

/// Where a run's memory limit comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemorySource {
    /// The budget's own limit ([`MAX_MEMORY`]).
    Given,
    /// The memory available now (`MemAvailable`, else 4 GiB).
    Available,
    /// The room under the process's address-space limit (`ulimit -v`).
    AddressSpace,
}

/// What the operating system says of this process's memory, bytes (the
/// I/O crate asks it, `corrugation_io::machine::memory`; a front end gives
/// it to [`Budget::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MachineMemory {
    /// The memory available now (`MemAvailable` of /proc/meminfo), bytes;
    /// `None` where the system does not say
    /// ([`MachineMemory::ASSUMED_AVAILABLE`] is then assumed).
    pub available_bytes: Option<f64>,
    /// The room left under the process's address-space limit (`ulimit -v`,
    /// RLIMIT_AS), bytes; `None` where there is no limit or no /proc.
    pub address_space_room: Option<f64>,
}

impl MachineMemory {
    /// The memory assumed available where the system does not say, bytes
    /// (4 GiB).
    pub const ASSUMED_AVAILABLE: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

    /// The memory available now, bytes: [`MachineMemory::available_bytes`],
    /// else [`MachineMemory::ASSUMED_AVAILABLE`].
    pub fn available(&self) -> f64 {
        self.available_bytes.unwrap_or(Self::ASSUMED_AVAILABLE)
    }

    /// The machine's memory from the texts of /proc/meminfo, /proc/self/limits
    /// and /proc/self/status (`None` for a file that could not be read): the
    /// available memory is `MemAvailable` (kB); the room under the
    /// address-space limit is the soft limit of "Max address space" (bytes;
    /// none where "unlimited" or absent) less the address space in use,
    /// `VmSize` (kB; 0 where unknown), and never below 0.
    ///
    /// ```
    /// use corrugation::budget::MachineMemory;
    /// let meminfo = "MemTotal: 16000000 kB\nMemAvailable: 8000000 kB\n";
    /// let limits = "Limit  Soft Limit  Hard Limit  Units\n\
    ///               Max address space  4000000000  unlimited  bytes\n";
    /// let status = "Name:\tcorrugation\nVmSize:\t 1000000 kB\n";
    /// let m = MachineMemory::from_proc(Some(meminfo), Some(limits), Some(status));
    /// assert_eq!(m.available_bytes, Some(8000000.0 * 1024.0));
    /// assert_eq!(m.address_space_room, Some(4e9 - 1024e6));
    /// let none = MachineMemory::from_proc(None, Some("Max address space unlimited unlimited bytes\n"), None);
    /// assert_eq!(none, MachineMemory::default());
    /// assert_eq!(none.available(), 4.0 * 1024f64.powi(3));
    /// ```
    pub fn from_proc(meminfo: Option<&str>, limits: Option<&str>, status: Option<&str>) -> Self {
        let address_space_room = limits.and_then(parse_address_space_limit).map(|soft| {
            let used = status
                .and_then(|t| proc_kib(t, "VmSize:"))
                .map_or(0.0, |kb| kb * 1024.0);
            (soft - used).max(0.0)
        });
        MachineMemory {
            available_bytes: meminfo
                .and_then(|t| proc_kib(t, "MemAvailable:"))
                .map(|kb| kb * 1024.0),
            address_space_room,
        }
    }
}

/// The limits a run is checked against: the memory it may use and whether
/// it may run past a day ([`LONG_RUN_SECONDS`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Budget {
    max_memory_bytes: Option<f64>,
    allow_long: bool,
    /// Whether the caller can give [`MAX_MEMORY`] (named in the refusal).
    no_limit_field: bool,
}

impl Budget {
    /// The budget of `max_memory` GB (`None`: the memory available now) and
    /// `allow_long`; a limit that is not a finite number of GB > 0 is
    /// refused ([`MAX_MEMORY`]).
    pub fn new(max_memory: Option<f64>, allow_long: bool) -> Result<Budget> {
        if let Some(m) = max_memory
            && !(m.is_finite() && m > 0.0)
        {
            return Err(Error::invalid(
                MAX_MEMORY,
                m,
                "must be a finite number of GB > 0",
            ));
        }
        Ok(Budget {
            max_memory_bytes: max_memory.map(|m| m * 1e9),
            allow_long,
            no_limit_field: false,
        })
    }

    /// The budget of a caller with no limits of its own (Python's
    /// functions): the memory available now, any time (a session can
    /// interrupt); the refusal does not name [`MAX_MEMORY`].
    pub fn available_now() -> Budget {
        Budget {
            max_memory_bytes: None,
            allow_long: true,
            no_limit_field: true,
        }
    }

    /// The memory a run may use now on `machine`, bytes, and where the
    /// limit comes from: the budget's own or the memory available now, and
    /// never above the room under the address-space limit
    /// ([`MachineMemory::address_space_room`]), past which an allocation
    /// would abort.
    pub fn memory_limit(&self, machine: &MachineMemory) -> (f64, MemorySource) {
        let (limit, source) = match self.max_memory_bytes {
            Some(b) => (b, MemorySource::Given),
            None => (machine.available(), MemorySource::Available),
        };
        match machine.address_space_room {
            Some(room) if room < limit => (room, MemorySource::AddressSpace),
            _ => (limit, source),
        }
    }

    /// Checks `what` (e.g. "the simulation (30000 points x 1e9 passes)"),
    /// estimated at `bytes` of memory and `seconds` of time on `machine`:
    /// refuses what exceeds the memory limit ([`Budget::memory_limit`]), or
    /// a day unless
    /// long runs are allowed, naming the figure and what would let it run.
    /// Gives the announcement of a run estimated past
    /// [`ANNOUNCE_SECONDS`] (for a front end to print), else `None`.
    pub fn check(
        &self,
        machine: &MachineMemory,
        what: &str,
        bytes: f64,
        seconds: f64,
    ) -> Result<Option<String>> {
        let gb = 1e9;
        let (limit, source) = self.memory_limit(machine);
        if !(bytes.is_finite() && bytes <= limit) {
            let need = format!(
                "{what} would need about {:.3} GB of memory, more than ",
                bytes / gb
            );
            let room = format!(" ({:.3} GB); make it smaller", limit / gb);
            return Err(Error::refused(match source {
                MemorySource::AddressSpace => message![
                    need,
                    "the room under this process's address-space limit (ulimit -v)",
                    room,
                    ", or raise the limit (ulimit -v)"
                ],
                MemorySource::Given => message![need, MAX_MEMORY, room],
                MemorySource::Available if self.no_limit_field => {
                    message![need, "the memory available now", room]
                }
                MemorySource::Available => message![
                    need,
                    "the memory available now",
                    room,
                    ", or give ",
                    MAX_MEMORY,
                    " if more will be free"
                ],
            }));
        }
        let within_a_day = seconds.is_finite() && seconds <= LONG_RUN_SECONDS;
        if !within_a_day && !self.allow_long {
            return Err(Error::refused(message![
                format!(
                    "{what} is estimated at {} on this machine (more than 24 h); make it \
                     smaller, or give ",
                    human_time(seconds)
                ),
                ALLOW_LONG,
                " to run it anyway"
            ]));
        }
        Ok((seconds > ANNOUNCE_SECONDS).then(|| {
            format!(
                "{what}: estimated {} and {:.2} GB of memory",
                human_time(seconds),
                bytes / gb
            )
        }))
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

/// The number (kB) of the line of a /proc text that starts with `key`.
fn proc_kib(text: &str, key: &str) -> Option<f64> {
    text.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_much_memory_or_time_is_refused_with_the_figure() {
        // A machine with 16 GB available and no address-space limit.
        let m = &MachineMemory {
            available_bytes: Some(16e9),
            address_space_room: None,
        };
        let b = Budget::new(Some(1.0), false).unwrap();
        assert_eq!(b.check(m, "small", 1e6, 1.0).unwrap(), None);
        let e = b.check(m, "big", 8e12, 1.0).unwrap_err();
        let flags = e.render(&|f| Some(format!("--{}", f.as_str().replace('_', "-"))));
        assert!(
            flags.contains("8000.000 GB") && flags.contains("--max-memory"),
            "{flags}"
        );
        let e = b.check(m, "long", 1e6, 1e6).unwrap_err().to_string();
        assert!(e.contains("11.6 days") && e.contains("allow_long"), "{e}");
        let long = Budget::new(Some(1.0), true).unwrap();
        let said = long.check(m, "long", 1e6, 1e6).unwrap().unwrap();
        assert!(said.contains("11.6 days"), "{said}");
        for bad in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
            let e = Budget::new(Some(bad), false).unwrap_err().to_string();
            assert!(e.starts_with("max_memory = "), "{e}");
        }
        let free = Budget::default().check(m, "big", 1e30, 1.0).unwrap_err();
        assert!(free.to_string().contains("make it smaller"), "{free}");
        let now = Budget::available_now();
        assert!(now.check(m, "long", 1e6, 1e9).unwrap().is_some());
        let e = now.check(m, "big", 1e30, 1.0).unwrap_err().to_string();
        assert!(
            e.ends_with("the memory available now (16.000 GB); make it smaller"),
            "{e}"
        );
        // Under an address-space limit, the room there bounds every limit.
        let tight = &MachineMemory {
            available_bytes: Some(16e9),
            address_space_room: Some(2e9),
        };
        assert_eq!(b.memory_limit(tight), (1e9, MemorySource::Given));
        let e = now.check(tight, "mid", 3e9, 1.0).unwrap_err().to_string();
        assert!(e.contains("(2.000 GB)") && e.contains("ulimit -v"), "{e}");
        assert!(Budget::default().check(m, "nan", f64::NAN, 1.0).is_err());
    }

    #[test]
    fn the_address_space_limit_is_read_from_proc_limits() {
        let limited = "Limit                     Soft Limit           Hard Limit           Units     \n\
                       Max cpu time              unlimited            unlimited            seconds   \n\
                       Max address space         8589934592           unlimited            bytes     \n";
        assert_eq!(parse_address_space_limit(limited), Some(8589934592.0));
        let free = limited.replace("8589934592          ", "unlimited           ");
        assert_eq!(parse_address_space_limit(&free), None);
        // More in use than the limit: no room, never a negative one.
        let m = MachineMemory::from_proc(None, Some(limited), Some("VmSize:\t9000000 kB\n"));
        assert_eq!(m.address_space_room, Some(0.0));
        assert_eq!(m.available(), MachineMemory::ASSUMED_AVAILABLE);
    }
}
