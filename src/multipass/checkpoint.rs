//! Checkpoints: the simulation state with the fingerprint of the inputs that
//! produced it, saved to and loaded from bytes or a file, so that any front
//! end can stop a run and resume it with identical results.
//!
//! A checkpoint holds [`SimulationState`] exactly (the scaled profile z_j,
//! m, as f64 bits, and the exponent e of the scale factor 2^e of
//! [`super::scale`]), the [`BandPeak`] rows recorded so far (frequency at
//! mean speed, Hz; wavelength, m; ln amplitude, ln m) and a
//! [`Fingerprint`]: an FNV-1a 64 hash of the model (eq (1)-(4) parameters),
//! the grid spacing dx (m), the initial profile (m) and the speed ratio of
//! every pass. Continuing the state through the remaining passes gives the
//! same bits as an uninterrupted run (the renormalisation points are fixed
//! absolute pass numbers), so a resumed run writes identical output. A
//! checkpoint of other inputs is refused ([`CheckpointError::OtherRun`]).
//!
//! The bytes are a small JSON object (`version` 2) with every f64 stored as
//! its bit pattern; files are written atomically (a temporary file in the
//! same folder, synced, then renamed over the target).

use std::path::Path;

use super::{BandPeak, SimulationState};
use crate::modal::ModalModel;

/// The format version written by [`Checkpoint::to_bytes`].
const VERSION: u32 = 2;

/// FNV-1a 64 hash of the inputs that determine a simulation's output.
///
/// # Example
/// ```
/// use corrugation::ModalModel;
/// use corrugation::multipass::Fingerprint;
/// let m = ModalModel::example(1e-4);
/// let a = Fingerprint::of_simulation(&m, 2e-4, &[0.0, 1e-6], &[1.0, 1.05]);
/// let b = Fingerprint::of_simulation(&m, 2e-4, &[0.0, 1e-6], &[1.0, 1.06]);
/// assert_ne!(a, b); // another speed of one pass: another run
/// assert_eq!(a, Fingerprint::of_simulation(&m, 2e-4, &[0.0, 1e-6], &[1.0, 1.05]));
/// // Further inputs a front end adds (here an acceleration factor) change it.
/// assert_ne!(a.with_f64s(&[1000.0]), a);
/// assert_eq!(a.to_string().len(), 16); // 64 bits in hex
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Fingerprint(u64);

impl Fingerprint {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The fingerprint of a run of `model` on the grid of spacing `dx` (m)
    /// from the profile `initial` (m) through the passes `speed_ratios`.
    /// The simulation options are left out: they do not change the bits.
    pub fn of_simulation(
        model: &ModalModel,
        dx: f64,
        initial: &[f64],
        speed_ratios: &[f64],
    ) -> Self {
        Fingerprint(Self::OFFSET)
            .with_bytes(model.to_toml_string().as_bytes())
            .with_f64s(&[dx, initial.len() as f64])
            .with_f64s(initial)
            .with_f64s(&[speed_ratios.len() as f64])
            .with_f64s(speed_ratios)
    }

    /// The fingerprint extended by further bytes.
    pub fn with_bytes(self, bytes: &[u8]) -> Self {
        let mut h = self.0;
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(Self::PRIME);
        }
        Fingerprint(h)
    }

    /// The fingerprint extended by further numbers (their bits, little endian).
    pub fn with_f64s(self, values: &[f64]) -> Self {
        values
            .iter()
            .fold(self, |f, v| f.with_bytes(&v.to_bits().to_le_bytes()))
    }

    /// The hash.
    pub fn value(self) -> u64 {
        self.0
    }
}

impl std::fmt::Display for Fingerprint {
    /// 16 hexadecimal digits.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// Why a checkpoint could not be saved, loaded or used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// Reading, writing or removing the file failed.
    #[error("cannot {action} the checkpoint: {error}")]
    Io {
        /// "read", "write" or "remove".
        action: &'static str,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// The bytes are not a checkpoint of this format.
    #[error("not a simulate checkpoint: {reason}")]
    Format {
        /// What is wrong with them.
        reason: String,
    },
    /// The checkpoint belongs to a run of other inputs.
    #[error(
        "the checkpoint was written by a different run (other inputs: fingerprint {found}, \
         this run {expected}); delete it to start afresh"
    )]
    OtherRun {
        /// This run's fingerprint.
        expected: Fingerprint,
        /// The checkpoint's.
        found: Fingerprint,
    },
}

/// A simulation's state with the fingerprint of its inputs (see the module
/// documentation).
///
/// # Example
/// The round trip through bytes is exact, and a checkpoint is refused by a
/// run of other inputs:
/// ```
/// use corrugation::ModalModel;
/// use corrugation::multipass::{Checkpoint, Fingerprint, SimulationOptions, simulate_observed};
/// use std::ops::ControlFlow;
/// let m = ModalModel::example(1e-4);
/// let (z0, speeds) = (vec![0.0, 1e-6, 0.0, 0.0], vec![1.0, 1.02, 0.98]);
/// let fp = Fingerprint::of_simulation(&m, 2e-4, &z0, &speeds);
/// let mut ck = Checkpoint::start(fp, &z0);
/// // Stop after the first pass.
/// simulate_observed(&m, 2e-4, &mut ck.state, &speeds, &SimulationOptions::default(), &[1],
///     |_| ControlFlow::Break(())).unwrap();
/// assert_eq!(ck.state.passes_done, 1);
/// let back = Checkpoint::from_bytes(&ck.to_bytes()).unwrap();
/// assert_eq!(back, ck);
/// back.check(fp).unwrap();
/// let other = Fingerprint::of_simulation(&m, 2e-4, &z0, &[1.0, 1.02, 0.97]);
/// assert!(back.check(other).unwrap_err().to_string().contains("different run"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The fingerprint of the run's inputs.
    pub fingerprint: Fingerprint,
    /// The state after `state.passes_done` passes.
    pub state: SimulationState,
    /// The band peaks recorded so far, in pass order (empty where the run
    /// records none).
    pub band_peaks: Vec<BandPeak>,
}

/// The stored form: every f64 as its bits, so the round trip is exact.
#[derive(serde::Serialize, serde::Deserialize)]
struct Wire {
    version: u32,
    fingerprint: String,
    passes_done: usize,
    log2_scale: i64,
    profile_bits: Vec<u64>,
    /// (pass, frequency, wavelength, ln amplitude) with f64s as bits.
    band_peaks: Vec<(usize, u64, u64, u64)>,
}

impl Checkpoint {
    /// The checkpoint before the first pass of the run `fingerprint` from
    /// the profile `initial` (m).
    pub fn start(fingerprint: Fingerprint, initial: &[f64]) -> Self {
        Checkpoint {
            fingerprint,
            state: SimulationState::initial(initial),
            band_peaks: Vec::new(),
        }
    }

    /// The checkpoint as bytes (see the module documentation).
    pub fn to_bytes(&self) -> Vec<u8> {
        let wire = Wire {
            version: VERSION,
            fingerprint: self.fingerprint.to_string(),
            passes_done: self.state.passes_done,
            log2_scale: self.state.log2_scale,
            profile_bits: self.state.profile.iter().map(|v| v.to_bits()).collect(),
            band_peaks: self
                .band_peaks
                .iter()
                .map(|r| {
                    let bits = |v: f64| v.to_bits();
                    (
                        r.pass,
                        bits(r.frequency_hz),
                        bits(r.wavelength_m),
                        bits(r.ln_amplitude),
                    )
                })
                .collect(),
        };
        serde_json::to_vec(&wire).expect("a checkpoint always serialises")
    }

    /// Reads the bytes written by [`Checkpoint::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        #[derive(serde::Deserialize)]
        struct Version {
            version: u32,
        }
        let format = |reason: String| CheckpointError::Format { reason };
        let v: Version = serde_json::from_slice(bytes).map_err(|e| format(e.to_string()))?;
        if v.version != VERSION {
            return Err(format(format!(
                "format version {}, this program reads version {VERSION}; delete it to start afresh",
                v.version
            )));
        }
        let w: Wire = serde_json::from_slice(bytes).map_err(|e| format(e.to_string()))?;
        let fingerprint = u64::from_str_radix(&w.fingerprint, 16)
            .map(Fingerprint)
            .map_err(|_| {
                format(format!(
                    "fingerprint {:?} is not hexadecimal",
                    w.fingerprint
                ))
            })?;
        let band_peaks = w
            .band_peaks
            .into_iter()
            .map(|(pass, f, l, a)| BandPeak {
                pass,
                frequency_hz: f64::from_bits(f),
                wavelength_m: f64::from_bits(l),
                ln_amplitude: f64::from_bits(a),
            })
            .collect();
        Ok(Checkpoint {
            fingerprint,
            state: SimulationState {
                passes_done: w.passes_done,
                profile: w.profile_bits.into_iter().map(f64::from_bits).collect(),
                log2_scale: w.log2_scale,
            },
            band_peaks,
        })
    }

    /// Refuses a checkpoint of a run other than `fingerprint`.
    pub fn check(&self, fingerprint: Fingerprint) -> Result<(), CheckpointError> {
        if self.fingerprint == fingerprint {
            Ok(())
        } else {
            Err(CheckpointError::OtherRun {
                expected: fingerprint,
                found: self.fingerprint,
            })
        }
    }

    /// Writes the checkpoint to `path` atomically: to a temporary file in
    /// the same folder (created if missing), synced, then renamed over
    /// `path`, so `path` always holds a complete checkpoint.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        crate::files::write_atomic(path, &self.to_bytes()).map_err(|error| CheckpointError::Io {
            action: "write",
            error,
        })
    }

    /// Reads the checkpoint at `path`; `None` where there is no file.
    pub fn load(path: &Path) -> Result<Option<Self>, CheckpointError> {
        match crate::files::read_input(path) {
            Ok(bytes) => Self::from_bytes(&bytes).map(Some),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(error) => Err(CheckpointError::Io {
                action: "read",
                error,
            }),
        }
    }

    /// The checkpoint at `path` if there is one (refused if it belongs to
    /// another run, or does not hold `initial.len()` points), else the
    /// start of the run [`Checkpoint::start`].
    pub fn resume_or_start(
        path: &Path,
        fingerprint: Fingerprint,
        initial: &[f64],
    ) -> Result<Self, CheckpointError> {
        let Some(ck) = Self::load(path)? else {
            return Ok(Self::start(fingerprint, initial));
        };
        ck.check(fingerprint)?;
        if ck.state.profile.len() != initial.len() {
            return Err(CheckpointError::Format {
                reason: format!(
                    "it holds {} points, the run {}",
                    ck.state.profile.len(),
                    initial.len()
                ),
            });
        }
        Ok(ck)
    }

    /// Removes the checkpoint file at `path` (a finished run's); no file is
    /// not an error.
    pub fn remove(path: &Path) -> Result<(), CheckpointError> {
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

    fn sample() -> Checkpoint {
        let fp = Fingerprint::of_simulation(&ModalModel::example(1e-4), 2e-4, &[1e-6, 0.0], &[1.0]);
        Checkpoint {
            fingerprint: fp,
            state: SimulationState {
                passes_done: 7,
                profile: vec![1e-6, -0.0, f64::MIN_POSITIVE, 3.5e300],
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
    fn bytes_and_files_round_trip_exactly() {
        let ck = sample();
        let back = Checkpoint::from_bytes(&ck.to_bytes()).unwrap();
        assert_eq!(back, ck);
        // -0.0 keeps its sign bit.
        assert_eq!(back.state.profile[1].to_bits(), (-0.0f64).to_bits());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("ck.json");
        assert_eq!(Checkpoint::load(&path).unwrap(), None);
        ck.save(&path).unwrap();
        assert_eq!(Checkpoint::load(&path).unwrap(), Some(ck.clone()));
        // No temporary file is left beside it.
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
        let again = Checkpoint::resume_or_start(&path, ck.fingerprint, &[0.0; 4]).unwrap();
        assert_eq!(again, ck);
        Checkpoint::remove(&path).unwrap();
        Checkpoint::remove(&path).unwrap(); // no file: not an error
        let fresh = Checkpoint::resume_or_start(&path, ck.fingerprint, &[2.0; 3]).unwrap();
        assert_eq!(fresh.state, SimulationState::initial(&[2.0; 3]));
    }

    #[test]
    fn other_runs_other_versions_and_garbage_are_refused() {
        let ck = sample();
        let other = ck.fingerprint.with_f64s(&[1.0]);
        let e = ck.check(other).unwrap_err();
        assert!(matches!(e, CheckpointError::OtherRun { .. }));
        assert!(e.to_string().contains("different run"), "{e}");
        let old = String::from_utf8(ck.to_bytes())
            .unwrap()
            .replace("\"version\":2", "\"version\":1")
            .replace("band_peaks", "peak_rows");
        let e = Checkpoint::from_bytes(old.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("version 1"), "{e}");
        let e = Checkpoint::from_bytes(b"{\"version\":2").unwrap_err();
        assert!(e.to_string().contains("not a simulate checkpoint"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ck.json");
        ck.save(&path).unwrap();
        let e = Checkpoint::resume_or_start(&path, ck.fingerprint, &[0.0; 5]).unwrap_err();
        assert!(e.to_string().contains("4 points"), "{e}");
        let e = Checkpoint::resume_or_start(&path, other, &[0.0; 4]).unwrap_err();
        assert!(e.to_string().contains("different run"), "{e}");
    }
}
