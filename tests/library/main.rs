//! The library's independent checks, one test binary (one harness with a
//! module per stage, as ripgrep does: one link of the crate instead of one
//! per file). Each module is one stage of figure 1 or one analysis: two
//! methods against each other, closed forms, published values, property
//! tests. Run one module with `cargo test --test library <module>::`.

mod analytic;
mod analytic_inverse;
mod analytic_paper_speeds;
mod analytic_reference;
mod analytic_sections;
mod analytic_uniform;
mod analytic_vs_simulator;
mod fit;
mod fitmodel;
mod formats;
mod growth;
mod growth_common;
mod growth_reference;
mod messages;
mod moving;
mod moving_causal;
mod moving_hertz;
mod moving_study;
mod nonlinear_track;
mod nonlinear_wavefront;
mod optimize_lp;
mod optimize_scan;
mod pass_build;
mod physical;
mod plausible;
mod requests;
mod simulate_filtered;
mod simulate_kernel;
mod simulate_kernel_avx2;
mod simulate_kernel_common;
mod simulate_kernel_none;
mod simulate_physics;
mod simulate_sections;
mod simulation_request;
mod site_forecast;
mod site_markdown;
mod site_track;
mod site_traffic;
mod site_train;
mod sources_agree;
mod track_common;
mod track_physics;
mod train;
mod train_fast;
