//! The command line's edge of a run: its interrupts, and the parsers of
//! the counts and negative numbers users write. The outputs of a run
//! (declared, checked, locked, written together at the end) are the I/O
//! crate's ([`corrugation_io::outputs`], re-exported here).
//!
//! * [`interrupt`]: Ctrl-C (SIGINT) and SIGTERM set a flag the long commands
//!   poll; they save what can be resumed and exit with [`INTERRUPTED_EXIT`].
//!   Signals within [`COALESCE_SECONDS`] of the last one counted are one;
//!   a signal during [`Outputs::commit`] waits for it.

use std::sync::atomic::{AtomicBool, Ordering};

pub use corrugation_io::outputs::{Lock, Outputs, Slot, check_writable};

/// The exit status of an interrupted run (128 + SIGINT).
pub const INTERRUPTED_EXIT: u8 = 130;

/// A run stopped by Ctrl-C or SIGTERM after saving what it could: the
/// message says what was saved and how to resume. `main` exits with
/// [`INTERRUPTED_EXIT`] on it.
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "interrupted: {}", self.0)
    }
}

impl std::error::Error for Interrupted {}

static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// The interrupt flag set by Ctrl-C and SIGTERM (see [`install_interrupt_handler`]).
pub fn interrupt() -> &'static AtomicBool {
    &INTERRUPT
}

/// Whether Ctrl-C or SIGTERM has been received.
pub fn interrupted() -> bool {
    INTERRUPT.load(Ordering::Relaxed)
}

/// Set by a command whose long work polls [`interrupted`] (and saves a
/// checkpoint or the finished stages when it sees it).
static POLLED: AtomicBool = AtomicBool::new(false);

/// Declares that this run polls the interrupt flag: the first Ctrl-C then
/// asks it to save and stop at its next step. Commands that do not call it
/// (their work keeps nothing worth saving: every output is written only at
/// the end) stop at once on the first Ctrl-C.
pub fn poll_interrupts() {
    POLLED.store(true, Ordering::SeqCst);
}

/// Installs the handler. In a run that polls ([`poll_interrupts`]) the
/// first signal sets the flag (the run saves and stops at the next point it
/// polls) and a second one ends the process at once; any other run ends at
/// once on the first, with [`INTERRUPTED_EXIT`] and nothing written. During
/// the final commit of the outputs the signal is held until it is done.
/// Signals within [`COALESCE_SECONDS`] of the last one counted are one.
pub fn install_interrupt_handler() {
    clock_start();
    // A handler can be installed once per process; a second call (tests
    // running several commands in one process) keeps the first.
    let _ = ctrlc::set_handler(|| {
        if coalesced() {
            return;
        }
        let again = INTERRUPT.swap(true, Ordering::SeqCst);
        if corrugation_io::outputs::committing() {
            eprintln!("\ninterrupt received: finishing writing the outputs first");
            return;
        }
        if !POLLED.load(Ordering::SeqCst) {
            exit_interrupted(
                "\ninterrupted: stopped at once; this command writes its outputs only when it \
                 completes, so nothing was written",
            );
        }
        if again {
            exit_interrupted("\ninterrupted again: stopping now, without saving");
        }
        eprintln!(
            "\ninterrupt received: finishing the current step and saving (Ctrl-C again to stop at once)"
        );
    });
}

/// Signals that arrive within this many seconds of the last one counted are
/// one interrupt: `timeout -s INT` and a terminal's Ctrl-C signal the
/// process and its group, so that one keypress can arrive twice within
/// microseconds.
pub const COALESCE_SECONDS: f64 = 0.5;

/// The time of the last signal counted, nanoseconds since [`clock_start`]
/// plus one (0: none yet).
static LAST_SIGNAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The origin of the handler's monotonic clock.
fn clock_start() -> std::time::Instant {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    *START.get_or_init(std::time::Instant::now)
}

/// Whether a signal arriving now repeats the last one counted (within
/// [`COALESCE_SECONDS`]): such a signal is ignored. A signal counted is
/// recorded as the last one.
fn coalesced() -> bool {
    let now = u64::try_from(clock_start().elapsed().as_nanos())
        .unwrap_or(u64::MAX - 1)
        .saturating_add(1);
    let last = LAST_SIGNAL.load(Ordering::SeqCst);
    if last != 0 && now.saturating_sub(last) < (COALESCE_SECONDS * 1e9) as u64 {
        return true;
    }
    LAST_SIGNAL.store(now, Ordering::SeqCst);
    false
}

/// Ends the process at once with [`INTERRUPTED_EXIT`], removing the lock
/// files it holds (outputs are only written at the commit, which a signal
/// waits for, so there is nothing else to clean).
fn exit_interrupted(message: &str) -> ! {
    eprintln!("{message}");
    corrugation_io::outputs::remove_held_locks();
    std::process::exit(i32::from(INTERRUPTED_EXIT));
}

/// Parses a count as users write it: `1000`, `1_000`, `1e6`, `2.5e3`
/// (a whole number, at least `min`); for clap's `value_parser`.
pub fn parse_count(text: &str) -> std::result::Result<usize, String> {
    let t = text.trim().replace('_', "");
    let bad = || format!("{text:?} is not a whole number (write 1000, 1_000 or 1e3)");
    if let Ok(n) = t.parse::<usize>() {
        return Ok(n);
    }
    let v: f64 = t.parse().map_err(|_| bad())?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!("{text:?}: a count must be a whole number >= 0"));
    }
    if v.fract() != 0.0 {
        return Err(format!("{text:?} = {v}: not a whole number"));
    }
    if v > 9.007e15 {
        return Err(format!("{text:?} = {v:e}: too large a count"));
    }
    Ok(v as usize)
}

/// The command line with every negative number, or comma-separated list of
/// numbers that starts with one (`--peak-band -1,2`), that follows a long
/// flag joined to it (`--amplitude -1e-7` -> `--amplitude=-1e-7`), so that clap
/// reads it as the flag's value, whatever its form (clap's own test for a
/// negative number refuses a negative exponent): the value then meets the
/// flag's own check. A token that is not a number, or follows `--flag=x`,
/// `-x` or a bare `--`, is left as it is.
pub fn join_negative_numbers<I: IntoIterator<Item = std::ffi::OsString>>(
    args: I,
) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    let mut done = false;
    for a in args {
        let text = a.to_str().map(str::to_string);
        let prev = out.last().and_then(|p| p.to_str()).map(str::to_string);
        if let (false, Some(t), Some(p)) = (done, &text, &prev)
            && t.starts_with('-')
            && t.split(',')
                .all(|x| x.replace('_', "").parse::<f64>().is_ok())
            && p.starts_with("--")
            && p.len() > 2
            && !p.contains('=')
        {
            let last = out.len() - 1;
            out[last] = format!("{p}={t}").into();
            continue;
        }
        done |= text.as_deref() == Some("--");
        out.push(a);
    }
    out
}

/// Parses a random seed by the rules of [`parse_count`] (`7`, `1_000`,
/// `1e3`; whole and >= 0); for clap's `value_parser`.
pub fn parse_seed(text: &str) -> std::result::Result<u64, String> {
    parse_count(text)
        .map(|n| n as u64)
        .map_err(|e| e.replace("a count", "a seed"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_numbers_join_their_flag() {
        let v = |a: &[&str]| -> Vec<String> {
            join_negative_numbers(a.iter().map(std::ffi::OsString::from))
                .into_iter()
                .map(|s| s.into_string().unwrap())
                .collect()
        };
        assert_eq!(
            v(&[
                "c",
                "simulate",
                "--amplitude",
                "-1e-7",
                "--dx",
                "-1",
                "--x",
                "-1_000",
                "--peak-band",
                "-1,2"
            ]),
            [
                "c",
                "simulate",
                "--amplitude=-1e-7",
                "--dx=-1",
                "--x=-1_000",
                "--peak-band=-1,2"
            ]
        );
        assert_eq!(
            v(&["c", "--std", "--format", "json"]),
            ["c", "--std", "--format", "json"]
        );
        assert_eq!(v(&["c", "--a=1", "-2"]), ["c", "--a=1", "-2"]);
        assert_eq!(v(&["c", "--", "--a", "-2"]), ["c", "--", "--a", "-2"]);
        assert_eq!(v(&["c", "--a", "-inf"]), ["c", "--a=-inf"]);
    }

    #[test]
    fn counts_in_the_forms_users_write() {
        assert_eq!(parse_count("1000"), Ok(1000));
        assert_eq!(parse_count("1_000_000"), Ok(1_000_000));
        assert_eq!(parse_count("1e6"), Ok(1_000_000));
        assert_eq!(parse_count("2.5e3"), Ok(2500));
        assert!(
            parse_count("1.5")
                .unwrap_err()
                .contains("not a whole number")
        );
        assert!(parse_count("-3").is_err());
        assert!(parse_count("1e300").unwrap_err().contains("too large"));
        assert!(
            parse_count("ten")
                .unwrap_err()
                .contains("not a whole number")
        );
    }
}
