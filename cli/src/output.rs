//! The command line's edge of a run: its interrupts. The outputs of a run
//! (declared, checked, locked, written together at the end) and the
//! parsers of counts, seeds and negative numbers are the I/O crate's
//! ([`corrugation_io::outputs`], [`corrugation_io::parse`], re-exported
//! here).
//!
//! * [`interrupt`]: Ctrl-C (SIGINT) and SIGTERM set a flag the long commands
//!   poll; they save what can be resumed and exit with [`INTERRUPTED_EXIT`].
//!   Signals within [`COALESCE_SECONDS`](corrugation_io::signals::COALESCE_SECONDS) of the last one counted are one;
//!   a signal during [`Outputs::commit`] waits for it.

use std::sync::atomic::{AtomicBool, Ordering};

pub use corrugation_io::outputs::{Lock, Outputs, Slot, check_writable};
pub use corrugation_io::parse::{join_negative_numbers, parse_count, parse_seed};
use corrugation_io::signals::{Coalescer, start_clock};
pub use corrugation_io::stage::Interrupted;

/// The exit status of an interrupted run (128 + SIGINT), of an
/// [`Interrupted`] error.
pub const INTERRUPTED_EXIT: u8 = 130;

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
/// Signals within [`COALESCE_SECONDS`](corrugation_io::signals::COALESCE_SECONDS) of the last one counted are one.
pub fn install_interrupt_handler() {
    start_clock();
    // A handler can be installed once per process; a second call (tests
    // running several commands in one process) keeps the first.
    let _ = ctrlc::set_handler(|| {
        if SIGNALS.repeats() {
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

/// The signals counted ([`Coalescer`]: those within [`COALESCE_SECONDS`](corrugation_io::signals::COALESCE_SECONDS)
/// of the last one counted are one).
static SIGNALS: Coalescer = Coalescer::new();

/// Ends the process at once with [`INTERRUPTED_EXIT`], removing the lock
/// files it holds (outputs are only written at the commit, which a signal
/// waits for, so there is nothing else to clean).
fn exit_interrupted(message: &str) -> ! {
    eprintln!("{message}");
    corrugation_io::outputs::remove_held_locks();
    std::process::exit(i32::from(INTERRUPTED_EXIT));
}
