//! The file part of a simulation checkpoint
//! ([`corrugation::multipass::Checkpoint`], whose bytes, fingerprint and
//! value checks are the core's): saved atomically ([`crate::files::write_atomic`]:
//! a temporary file in the same folder, created if missing, synced, then
//! renamed over the target, so the path always holds a complete
//! checkpoint), loaded by the checked reader ([`crate::files::read_input`]),
//! removed when a run has finished.
//!
//! # Example
//!
//! ```
//! use corrugation::ModalModel;
//! use corrugation::multipass::{Checkpoint, Fingerprint};
//! use corrugation_io::checkpoint::CheckpointFile;
//! let fp = Fingerprint::of_simulation(&ModalModel::example(1e-4), 2e-4, &[0.0; 3], &[1.0]);
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("run.ckpt");
//! assert_eq!(Checkpoint::load(&path).unwrap(), None); // no file yet
//! let ck = Checkpoint::resume_or_start(&path, fp, &[0.0; 3]).unwrap();
//! ck.save(&path).unwrap();
//! assert_eq!(Checkpoint::load(&path).unwrap(), Some(ck));
//! Checkpoint::remove(&path).unwrap();
//! ```

use std::path::Path;

use corrugation::multipass::{Checkpoint, CheckpointError, Fingerprint};

/// Saving, loading and removing a [`Checkpoint`] file.
pub trait CheckpointFile: Sized {
    /// Writes the checkpoint to `path` atomically (module documentation).
    /// Values no run reaches are refused and nothing is written
    /// ([`Checkpoint::check_values`]).
    fn save(&self, path: &Path) -> Result<(), CheckpointError>;

    /// Reads the checkpoint at `path`; `None` where there is no file.
    fn load(path: &Path) -> Result<Option<Self>, CheckpointError>;

    /// The checkpoint at `path` if there is one (refused if it belongs to
    /// another run, or does not hold `initial.len()` points), else the
    /// start of the run ([`Checkpoint::resume_from`]).
    fn resume_or_start(
        path: &Path,
        fingerprint: Fingerprint,
        initial: &[f64],
    ) -> Result<Self, CheckpointError>;

    /// Removes the checkpoint file at `path` (a finished run's); no file is
    /// not an error.
    fn remove(path: &Path) -> Result<(), CheckpointError>;
}

impl CheckpointFile for Checkpoint {
    fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        self.check_values()?;
        crate::files::write_atomic(path, &self.to_bytes()).map_err(|error| CheckpointError::Io {
            action: "write",
            error,
        })
    }

    fn load(path: &Path) -> Result<Option<Self>, CheckpointError> {
        match crate::files::read_input(path) {
            Ok(bytes) => Self::from_bytes(&bytes).map(Some),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(error) => Err(CheckpointError::Io {
                action: "read",
                error,
            }),
        }
    }

    fn resume_or_start(
        path: &Path,
        fingerprint: Fingerprint,
        initial: &[f64],
    ) -> Result<Self, CheckpointError> {
        Checkpoint::resume_from(Self::load(path)?, fingerprint, initial)
    }

    fn remove(path: &Path) -> Result<(), CheckpointError> {
        match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CheckpointError::Io {
                action: "remove",
                error: e,
            }),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::ModalModel;
    use corrugation::multipass::{BandPeak, SimulationState};

    fn sample() -> Checkpoint {
        let fp = Fingerprint::of_simulation(&ModalModel::example(1e-4), 2e-4, &[1e-6, 0.0], &[1.0]);
        Checkpoint {
            fingerprint: fp,
            state: SimulationState {
                passes_done: 7,
                profile: vec![1e-6, -0.0, f64::MIN_POSITIVE, 3.5e190],
                log2_scale: -1077,
            },
            band_peaks: vec![BandPeak {
                pass: 4,
                frequency_hz: 296.27,
                wavelength_m: 0.075,
                ln_amplitude: -13.8,
            }],
        }
    }

    #[test]
    fn files_round_trip_exactly_and_leave_no_temporary() {
        let ck = sample();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("ck.json");
        assert_eq!(Checkpoint::load(&path).unwrap(), None);
        ck.save(&path).unwrap();
        let back = Checkpoint::load(&path).unwrap().unwrap();
        assert_eq!(back, ck);
        // -0.0 keeps its sign bit through the file.
        assert_eq!(back.state.profile[1].to_bits(), (-0.0f64).to_bits());
        // No temporary file is left beside it.
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
        let again = Checkpoint::resume_or_start(&path, ck.fingerprint, &[0.0; 4]).unwrap();
        assert_eq!(again, ck);
        let e = Checkpoint::resume_or_start(&path, ck.fingerprint, &[0.0; 5]).unwrap_err();
        assert!(e.to_string().contains("4 points"), "{e}");
        let other = ck.fingerprint.with_f64s(&[1.0]);
        let e = Checkpoint::resume_or_start(&path, other, &[0.0; 4]).unwrap_err();
        assert!(e.to_string().contains("different run"), "{e}");
        Checkpoint::remove(&path).unwrap();
        Checkpoint::remove(&path).unwrap(); // no file: not an error
        let fresh = Checkpoint::resume_or_start(&path, ck.fingerprint, &[2.0; 3]).unwrap();
        assert_eq!(fresh.state, SimulationState::initial(&[2.0; 3]));
    }

    #[test]
    fn unusable_values_are_not_written_and_a_folder_is_not_read() {
        let mut ck = sample();
        ck.state.profile[0] = f64::NAN;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ck.json");
        let e = ck.save(&path).unwrap_err();
        assert!(matches!(e, CheckpointError::Unusable { .. }), "{e}");
        assert!(!path.exists(), "nothing written");
        let e = Checkpoint::load(dir.path()).unwrap_err();
        assert!(e.to_string().contains("cannot read the checkpoint"), "{e}");
    }
}
