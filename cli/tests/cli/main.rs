//! The command line's checks, one test binary: each module runs the built
//! `corrugation` program (`CARGO_BIN_EXE_corrugation`) and checks its
//! outputs, exit codes and messages; `bad_inputs` runs the bad-input
//! catalogue of `tests/bad_inputs/*.toml`. Run one module with
//! `cargo test --test cli <module>::`.

mod analytic_cli;
mod bad_inputs;
mod causal;
mod finite;
mod fitted_commands;
mod fitted_time_domain;
mod growth_cli;
mod interrupt_cli;
mod moving_cli;
mod nonlinear_cli;
mod optimize_cli;
mod output_units;
mod paper_quick;
mod paper_track;
mod parsers_cli;
mod physical_cli;
mod receptance_cli;
mod robust;
mod shared;
mod simulate_cli;
mod site_cli;
mod site_limit;
mod site_traffic;
mod site_train;
mod track_commands;
mod train_cli;
