//! Checkpoints: the simulation state with the fingerprint of the inputs that
//! produced it, encoded as bytes (which the I/O crate writes to files), so
//! that any front end can stop a run and resume it with identical results.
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
//! The bytes are a small JSON object (`version` 3) with every f64 stored as
//! its bit pattern and a `checksum` of its content (FNV-1a 64 over the
//! fields in order). The library reads and writes no files: the I/O crate
//! (`corrugation_io::checkpoint`) saves them atomically (a temporary file in
//! the same folder, synced, then renamed over the target), loads and
//! removes them.
//!
//! Loading refuses a checkpoint whose checksum does not match its content
//! ([`CheckpointError::Damaged`]: edited or damaged) and one whose values
//! no run reaches ([`CheckpointError::Unusable`], [`Checkpoint::check_values`]):
//! a profile value that is not finite or above 2^640, a
//! scale exponent beyond what the renormalisations can have made, band
//! peaks out of order or not finite. Saving refuses the same values, so a
//! checkpoint is never written that its loader refuses. A checkpoint of
//! the previous format (`version` 2, written before the checksum) is read
//! when its values pass the same checks: it has no checksum to verify.

use super::{BandPeak, SimulationState};
use crate::modal::ModalModel;

/// The format version written by [`Checkpoint::to_bytes`].
const VERSION: u32 = 3;

/// The previous format version, without a checksum: read, after the value
/// checks only ([`Checkpoint::check_values`]).
const UNCHECKED_VERSION: u32 = 2;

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

    /// The fingerprint of a run of the moving wheels `model` (its
    /// [`super::MovingModel::identity`]: track, ring, wheels, grid, V and
    /// band) from the profile `initial` (m) through `speed_ratios`: never
    /// that of a fixed-contact run.
    pub fn of_moving(model: &super::MovingModel, initial: &[f64], speed_ratios: &[f64]) -> Self {
        Fingerprint(Self::OFFSET)
            .with_bytes(model.identity().as_bytes())
            .with_f64s(&[initial.len() as f64])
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
    /// The checksum stored in the checkpoint does not match its content:
    /// the file was edited or damaged.
    #[error("the checkpoint is damaged or was edited: {reason}; delete it to start afresh")]
    Damaged {
        /// What does not match.
        reason: String,
    },
    /// The checkpoint holds values no run reaches ([`Checkpoint::check_values`]).
    #[error("the checkpoint holds a state no run reaches: {reason}")]
    Unusable {
        /// Which value, and the rule.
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
    /// [`content_checksum`] in 16 hexadecimal digits (version 3; absent in
    /// version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checksum: Option<String>,
    passes_done: usize,
    log2_scale: i64,
    profile_bits: Vec<u64>,
    /// (pass, frequency, wavelength, ln amplitude) with f64s as bits.
    band_peaks: Vec<(usize, u64, u64, u64)>,
}

/// The checksum of a checkpoint's content: FNV-1a 64 (the hash of
/// [`Fingerprint`]) over, in order and little endian, the version (u32),
/// the fingerprint's 16 hexadecimal digits (as text), passes_done (u64),
/// log2_scale (i64), the number of profile values (u64) and each one's
/// bits (u64), the number of band peaks (u64) and each one's pass (u64),
/// frequency, wavelength and ln amplitude bits (u64 each).
fn content_checksum(w: &Wire) -> u64 {
    let u = |v: u64| v.to_le_bytes();
    let mut h = Fingerprint(Fingerprint::OFFSET)
        .with_bytes(&w.version.to_le_bytes())
        .with_bytes(w.fingerprint.as_bytes())
        .with_bytes(&u(w.passes_done as u64))
        .with_bytes(&w.log2_scale.to_le_bytes())
        .with_bytes(&u(w.profile_bits.len() as u64));
    for &b in &w.profile_bits {
        h = h.with_bytes(&u(b));
    }
    h = h.with_bytes(&u(w.band_peaks.len() as u64));
    for &(pass, f, l, a) in &w.band_peaks {
        h = h
            .with_bytes(&u(pass as u64))
            .with_bytes(&u(f))
            .with_bytes(&u(l))
            .with_bytes(&u(a));
    }
    h.value()
}

/// Refuses a version-3 checkpoint whose stored checksum is missing or does
/// not match [`content_checksum`] of its content.
fn verify_checksum(w: &Wire) -> Result<(), CheckpointError> {
    let computed = content_checksum(w);
    let damaged = |reason: String| CheckpointError::Damaged { reason };
    let Some(text) = &w.checksum else {
        return Err(damaged(format!(
            "no checksum (format version {VERSION} stores one; computed {computed:016x})"
        )));
    };
    match u64::from_str_radix(text, 16) {
        Ok(stored) if stored == computed => Ok(()),
        Ok(_) => Err(damaged(format!(
            "checksum {text} does not match its content (computed {computed:016x})"
        ))),
        Err(_) => Err(damaged(format!(
            "checksum {text:?} is not 16 hexadecimal digits"
        ))),
    }
}

impl Checkpoint {
    /// The largest |z_scaled| (m) a checkpoint may hold: 2^640 (about
    /// 4.6e192), sqrt(B f64::MAX) to rounding, with B = 2^256 the default
    /// renormalisation bound ([`super::SimulationOptions::renormalise_bound`]). Between
    /// renormalisations the simulator lets the scaled profile grow from at
    /// most B by at most (f64::MAX / B)^(1/4) at its largest one-pass gain,
    /// keeping a factor 4 in ln of margin for transients, so a run keeps
    /// |z_scaled| <= 2^448; this limit allows half of that margin, and a
    /// state above it could overflow before the next renormalisation.
    ///
    /// # Example
    /// ```
    /// use corrugation::multipass::{Checkpoint, SimulationOptions};
    /// let b = SimulationOptions::default().renormalise_bound;
    /// assert_eq!(Checkpoint::MAX_STATE_MAGNITUDE, 2f64.powi(640));
    /// assert_eq!(b, 2f64.powi(256));
    /// let sqrt_b_max = b.sqrt() * f64::MAX.sqrt();
    /// assert!((Checkpoint::MAX_STATE_MAGNITUDE / sqrt_b_max - 1.0).abs() < 1e-15);
    /// ```
    pub const MAX_STATE_MAGNITUDE: f64 = 4.562_440_617_622_195e192;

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
        let mut wire = Wire {
            version: VERSION,
            fingerprint: self.fingerprint.to_string(),
            checksum: None,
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
        wire.checksum = Some(format!("{:016x}", content_checksum(&wire)));
        serde_json::to_vec(&wire).expect("a checkpoint always serialises")
    }

    /// Reads the bytes written by [`Checkpoint::to_bytes`] (or by the
    /// previous format, version 2, without a checksum), refusing a checksum
    /// that does not match ([`CheckpointError::Damaged`]) and values no run
    /// reaches ([`Checkpoint::check_values`]).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        #[derive(serde::Deserialize)]
        struct Version {
            version: u32,
        }
        let format = |reason: String| CheckpointError::Format { reason };
        let v: Version = serde_json::from_slice(bytes).map_err(|e| format(e.to_string()))?;
        if v.version != VERSION && v.version != UNCHECKED_VERSION {
            return Err(format(format!(
                "format version {}, this program reads version {VERSION} (and \
                 {UNCHECKED_VERSION}, written before the checksum); delete it to start afresh",
                v.version
            )));
        }
        let w: Wire = serde_json::from_slice(bytes).map_err(|e| format(e.to_string()))?;
        if w.version == VERSION {
            verify_checksum(&w)?;
        }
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
        let ck = Checkpoint {
            fingerprint,
            state: SimulationState {
                passes_done: w.passes_done,
                profile: w.profile_bits.into_iter().map(f64::from_bits).collect(),
                log2_scale: w.log2_scale,
            },
            band_peaks,
        };
        ck.check_values().map_err(|e| match e {
            CheckpointError::Unusable { reason } => CheckpointError::Unusable {
                reason: format!("{reason}; delete it to start afresh"),
            },
            other => other,
        })?;
        Ok(ck)
    }

    /// Refuses values no run reaches ([`CheckpointError::Unusable`], the
    /// reason naming the value): a profile value that is not finite or
    /// whose magnitude exceeds [`Checkpoint::MAX_STATE_MAGNITUDE`]; a scale exponent
    /// |e| above 1075 per pass done (a renormalisation, at most one per
    /// pass, shifts e by log2 of the profile's largest magnitude, at most
    /// 1075 in a double); band peaks whose passes do not increase or exceed
    /// the passes done, whose frequency or wavelength is not a finite
    /// number > 0, or whose ln amplitude is NaN or +inf (-inf is an
    /// amplitude of exactly 0).
    pub fn check_values(&self) -> Result<(), CheckpointError> {
        let unusable = |reason: String| Err(CheckpointError::Unusable { reason });
        let limit = Self::MAX_STATE_MAGNITUDE;
        let st = &self.state;
        if let Some((j, z)) = st
            .profile
            .iter()
            .enumerate()
            .find(|(_, z)| !(z.is_finite() && z.abs() <= limit))
        {
            let rule = if z.is_finite() {
                format!("is above {limit:e}, the largest magnitude a run keeps (2^640)")
            } else {
                "is not a finite number".to_string()
            };
            return unusable(format!("profile value {} = {z:e} {rule}", j + 1));
        }
        if st.log2_scale.unsigned_abs() > 1075 * st.passes_done as u64 {
            return unusable(format!(
                "scale exponent log2_scale = {} after {} passes: the renormalisations shift it \
                 by at most 1075 a pass",
                st.log2_scale, st.passes_done
            ));
        }
        let mut last: Option<usize> = None;
        for r in &self.band_peaks {
            let positive = |v: f64| v.is_finite() && v > 0.0;
            let why = if r.pass > st.passes_done || last.is_some_and(|p| p >= r.pass) {
                Some("its pass is out of order or beyond the passes done")
            } else if !(positive(r.frequency_hz) && positive(r.wavelength_m)) {
                Some("its frequency and wavelength must be finite numbers > 0")
            } else if r.ln_amplitude.is_nan() || r.ln_amplitude == f64::INFINITY {
                Some("its ln amplitude is not a number or +inf")
            } else {
                None
            };
            if let Some(why) = why {
                return unusable(format!(
                    "band peak of pass {} ({} Hz, {} m, ln amplitude {}): {why}",
                    r.pass, r.frequency_hz, r.wavelength_m, r.ln_amplitude
                ));
            }
            last = Some(r.pass);
        }
        Ok(())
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

    /// The checkpoint a run resumes from: `loaded` (the one a front end
    /// read, `None` where there was none) if it belongs to the run
    /// `fingerprint` and holds `initial.len()` points (refused otherwise),
    /// else the start of the run [`Checkpoint::start`]. The file part (read,
    /// save, remove) is the I/O crate's (`corrugation_io::checkpoint`).
    pub fn resume_from(
        loaded: Option<Self>,
        fingerprint: Fingerprint,
        initial: &[f64],
    ) -> Result<Self, CheckpointError> {
        let Some(ck) = loaded else {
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
    fn bytes_round_trip_exactly_and_a_run_resumes_from_its_own() {
        let ck = sample();
        let back = Checkpoint::from_bytes(&ck.to_bytes()).unwrap();
        assert_eq!(back, ck);
        // -0.0 keeps its sign bit.
        assert_eq!(back.state.profile[1].to_bits(), (-0.0f64).to_bits());
        let again = Checkpoint::resume_from(Some(back), ck.fingerprint, &[0.0; 4]).unwrap();
        assert_eq!(again, ck);
        let fresh = Checkpoint::resume_from(None, ck.fingerprint, &[2.0; 3]).unwrap();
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
            .replace("\"version\":3", "\"version\":1")
            .replace("band_peaks", "peak_rows");
        let e = Checkpoint::from_bytes(old.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("version 1"), "{e}");
        let e = Checkpoint::from_bytes(b"{\"version\":2").unwrap_err();
        assert!(e.to_string().contains("not a simulate checkpoint"), "{e}");
        let e = Checkpoint::resume_from(Some(ck.clone()), ck.fingerprint, &[0.0; 5]).unwrap_err();
        assert!(e.to_string().contains("4 points"), "{e}");
        let e = Checkpoint::resume_from(Some(ck.clone()), other, &[0.0; 4]).unwrap_err();
        assert!(e.to_string().contains("different run"), "{e}");
    }
}
