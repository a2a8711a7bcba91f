//! The counting of interrupt signals (Ctrl-C, SIGTERM) a front end
//! receives: signals within [`COALESCE_SECONDS`] of the last one counted
//! are one ([`Coalescer`]), on a monotonic clock started once per process
//! ([`start_clock`]). What a signal does (stop, save, exit) is the front
//! end's.
//!
//! # Example
//!
//! ```
//! use corrugation_io::signals::Coalescer;
//! let signals = Coalescer::new();
//! assert!(!signals.repeats_at(1_000)); // the first is counted
//! assert!(signals.repeats_at(1_000 + 100_000_000)); // 0.1 s later: the same one
//! assert!(!signals.repeats_at(1_000 + 600_000_000)); // 0.6 s later: another
//! ```

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Signals that arrive within this many seconds of the last one counted are
/// one interrupt: `timeout -s INT` and a terminal's Ctrl-C signal the
/// process and its group, so that one keypress can arrive twice within
/// microseconds.
pub const COALESCE_SECONDS: f64 = 0.5;

/// The origin of the process's monotonic clock for signals, fixed by the
/// first call (a front end calls it when it installs its handler).
pub fn start_clock() -> Instant {
    static START: OnceLock<Instant> = OnceLock::new();
    *START.get_or_init(Instant::now)
}

/// The signals counted: the time of the last one, nanoseconds since the
/// clock's origin plus one (0: none yet).
#[derive(Debug, Default)]
pub struct Coalescer {
    last: AtomicU64,
}

impl Coalescer {
    /// No signal counted yet.
    pub const fn new() -> Coalescer {
        Coalescer {
            last: AtomicU64::new(0),
        }
    }

    /// Whether a signal at `now` (nanoseconds since the clock's origin plus
    /// one, > 0) repeats the last one counted, within [`COALESCE_SECONDS`]:
    /// such a signal is ignored; one counted is recorded as the last.
    pub fn repeats_at(&self, now: u64) -> bool {
        let last = self.last.load(Ordering::SeqCst);
        if last != 0 && now.saturating_sub(last) < (COALESCE_SECONDS * 1e9) as u64 {
            return true;
        }
        self.last.store(now, Ordering::SeqCst);
        false
    }

    /// [`Coalescer::repeats_at`] now, on the clock of [`start_clock`].
    pub fn repeats(&self) -> bool {
        let now = u64::try_from(start_clock().elapsed().as_nanos())
            .unwrap_or(u64::MAX - 1)
            .saturating_add(1);
        self.repeats_at(now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_within_the_window_of_the_last_counted_are_one() {
        let s = Coalescer::new();
        let second = 1_000_000_000;
        assert!(!s.repeats_at(1));
        assert!(s.repeats_at(1 + second / 4));
        // 0.45 s after the first counted (not after the ignored one): still one.
        assert!(s.repeats_at(1 + second * 45 / 100));
        assert!(!s.repeats_at(1 + second / 2));
        assert!(s.repeats_at(1 + second * 3 / 4));
        // On the process clock, two calls at once are one signal.
        let now = Coalescer::new();
        assert!(!now.repeats());
        assert!(now.repeats());
    }
}
