//! The finished stages of a long run kept in files, so that a run stopped
//! part way (Ctrl-C, a kill) resumes where it stopped (the command line's
//! `paper`, `<out>/.partial/stepNN.json`): each file is the stage's result
//! with a stamp of the program version and settings that made it, written
//! atomically ([`crate::files::write_atomic`]); a stage is taken back only
//! where its stamp is the run's. A run stopped after keeping what it
//! could ends in [`Interrupted`].
//!
//! # Example
//!
//! ```
//! use corrugation_io::stage::{load_stage, save_stage};
//! let dir = tempfile::tempdir().unwrap();
//! let p = dir.path().join("step00.json");
//! save_stage(&p, "0.1.0 quick", &vec![1.5, -0.0]).unwrap();
//! assert_eq!(load_stage::<Vec<f64>>(&p, "0.1.0 quick"), Some(vec![1.5, -0.0]));
//! assert_eq!(load_stage::<Vec<f64>>(&p, "0.1.0 full"), None); // other settings
//! let stop = corrugation_io::stage::Interrupted("1 of 2 stages kept".into());
//! assert_eq!(stop.to_string(), "interrupted: 1 of 2 stages kept");
//! ```

use std::path::Path;

use anyhow::Result;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// A run stopped by Ctrl-C or SIGTERM after saving what it could (its
/// finished stages, a checkpoint): the message says what was saved and
/// how to resume. A front end exits with its own status on it (the
/// command line: 130).
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "interrupted: {}", self.0)
    }
}

impl std::error::Error for Interrupted {}

/// A finished stage as its file holds it: `{"stamp": ..., "run": ...}`.
#[derive(Serialize, Deserialize)]
struct Stage<T> {
    stamp: String,
    run: T,
}

/// The stage kept at `path` if there is one, readable, of the same `stamp`
/// (program version and settings); `None` otherwise (the stage is run
/// again).
pub fn load_stage<T: DeserializeOwned>(path: &Path, stamp: &str) -> Option<T> {
    let text = crate::text::read_text(path).ok()?;
    let stage: Stage<T> = serde_json::from_str(&text).ok()?;
    (stage.stamp == stamp).then_some(stage.run)
}

/// Keeps the stage `run`, made under `stamp`, at `path` (atomically; its
/// folder created if missing).
pub fn save_stage<T: Serialize>(path: &Path, stamp: &str, run: &T) -> Result<()> {
    let stage = Stage {
        stamp: stamp.to_string(),
        run,
    };
    crate::text::write_atomic(path, serde_json::to_string(&stage)?.as_bytes())
}
