//! # corrugation-io
//!
//! The files of the `corrugation` library, between the core (which reads
//! and writes none: typed inputs in, typed results out, bytes for a
//! checkpoint) and its front ends (the command line, the Python extension):
//!
//! | what | module |
//! |---|---|
//! | the rules of the files a run touches: the checked reader (regular files, 256 MiB cap), outputs to regular files only, atomic writes | [`files`] |
//! | a text read, a model loaded, an output written or printed, with the file named in every error | [`text`] |
//! | the file part of a simulation checkpoint (save, load, resume, remove) | [`checkpoint`] |
//! | the declared outputs of a run, their same-file checks, locks and commit | [`outputs`] |
//! | the summaries a front end prints beside the files it wrote (a site assessment, the paper) | [`report`] |
//! | a simulation's files: its inputs read, its outputs declared, its checkpoint resumed, its run committed | [`simulation`] |
//! | the finished stages of a long run kept in files for resuming | [`stage`] |
//! | interrupt signals counted, those in quick succession as one | [`signals`] |
//! | the memory of this process as the operating system says it (/proc), for the budget | [`machine`] |
//! | the sources of an analysis read from their files (a physical file, a train, a track file, speeds logs), the files they name read beside them | [`sources`] |
//! | the forms users write counts, seeds and ranges in | [`parse`] |
//! | the documents of a receptance and an analytic profile (JSON values, CSV) | [`documents`] |
//! | the fitted model of a real track and its TOML, its work checked against the budget | [`fit`] |
//! | what a front end does around a reader and sized work: plausibility warnings, the budget | [`checks`] |
//! | the pass model of a simulation read from its files (modal, Hertz, moving) | [`pass_source`] |
//! | the work of each command estimated, said in words and checked against the budget | [`work`] |
//! | the library's typed fields named as a front end names them (flags, keywords) | [`fields`] |
//!
//! It has no command-line dependency (no clap, indicatif, ctrlc or
//! plotters): interrupts and progress bars are the command line's, so the
//! Python extension builds without them.

pub mod checkpoint;
pub mod checks;
pub mod documents;
pub mod fields;
pub mod files;
pub mod fit;
pub mod machine;
pub mod outputs;
pub mod parse;
pub mod pass_source;
pub mod report;
pub mod signals;
pub mod simulation;
pub mod sources;
pub mod stage;
pub mod text;
pub mod work;
