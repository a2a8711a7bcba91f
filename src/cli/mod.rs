//! The command-line edge: argument parsing, files, terminals. Each subcommand
//! lives in its own file with an `Args` struct and a `run` function; the
//! computation itself is in the library.

pub mod common;
pub mod optimize;
pub mod response;
pub mod site;
