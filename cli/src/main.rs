//! The `corrugation` command: a thin layer over the library. Each subcommand
//! lives in its own file with an `Args` struct and a `run` function; the
//! computation itself is in the library. The command-line edge: argument
//! parsing, files, terminals.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod analytic;
mod budget;
mod common;
mod growth;
mod model;
mod moving;
mod nonlinear;
mod optimize;
mod output;
mod paper;
mod receptance;
mod response;
mod simulate;
mod simulate_args;
mod site;
mod track_growth;

/// Wear-type rail corrugation growth under variable pass speeds.
#[derive(Debug, Parser)]
#[command(name = "corrugation", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    plausible: common::PlausibleArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Reproduce every figure of the paper with a report (the main job).
    Paper(paper::Args),
    /// One-pass frequency response ln|A(i w; a)| of a modal model (eq 8).
    Response(response::Args),
    /// The speed policy with the least corrugation growth (minimax LP).
    Optimize(optimize::Args),
    /// Site assessment from observed speeds and a measured roughness profile.
    Site(site::Args),
    /// The modal model: from a preset, from physical parameters (Hertz
    /// contact, lumped modes, wear gain), or a modal-model file validated.
    Model(model::Args),
    /// Expected growth rate G_r under a speed distribution (eq 12-13, 33-34).
    Growth(growth::Args),
    /// G_r and the grind-interval factor against the spread of speeds (figs 9, 11-13).
    Sweep(growth::SweepArgs),
    /// Analytic profile after the passes: residues of W(s) Z_0(s) (eq 14-29).
    Analytic(analytic::Args),
    /// The rail's vertical receptance of a track (modelled or measured), m/N.
    Receptance(receptance::Args),
    /// Time-domain multi-pass simulation of the profile (eq 1 + eq 4 per pass).
    Simulate(Box<simulate_args::Args>),
}

fn main() -> ExitCode {
    let cli = Cli::parse_from(output::join_negative_numbers(std::env::args_os()));
    common::set_allow_implausible(cli.plausible);
    output::install_interrupt_handler();
    let result = match cli.command {
        Command::Paper(a) => paper::run(a),
        Command::Response(a) => response::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::Site(a) => site::run(a),
        Command::Model(a) => model::run(a),
        Command::Growth(a) => growth::run(a),
        Command::Sweep(a) => growth::run_sweep(a),
        Command::Analytic(a) => analytic::run(a),
        Command::Simulate(a) => simulate::run(*a),
        Command::Receptance(a) => receptance::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.downcast_ref::<output::Interrupted>() {
            Some(i) => {
                eprintln!("{i}");
                ExitCode::from(output::INTERRUPTED_EXIT)
            }
            None => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
    }
}
