//! The `corrugation` command: a thin layer over the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Wear-type rail corrugation growth under variable pass speeds.
#[derive(Debug, Parser)]
#[command(name = "corrugation", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    plausible: cli::common::PlausibleArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Reproduce every figure of the paper with a report (the main job).
    Paper(cli::paper::Args),
    /// One-pass frequency response ln|A(i w; a)| of a modal model (eq 8).
    Response(cli::response::Args),
    /// The speed policy with the least corrugation growth (minimax LP).
    Optimize(cli::optimize::Args),
    /// Site assessment from observed speeds and a measured roughness profile.
    Site(cli::site::Args),
    /// The modal model: from a preset, from physical parameters (Hertz
    /// contact, lumped modes, wear gain), or a modal-model file validated.
    Model(cli::model::Args),
    /// Expected growth rate G_r under a speed distribution (eq 12-13, 33-34).
    Growth(cli::growth::Args),
    /// G_r and the grind-interval factor against the spread of speeds (figs 9, 11-13).
    Sweep(cli::growth::SweepArgs),
    /// Analytic profile after the passes: residues of W(s) Z_0(s) (eq 14-29).
    Analytic(cli::analytic::Args),
    /// The rail's vertical receptance of a track (modelled or measured), m/N.
    Receptance(cli::receptance::Args),
    /// Time-domain multi-pass simulation of the profile (eq 1 + eq 4 per pass).
    Simulate(Box<cli::simulate::Args>),
}

fn main() -> ExitCode {
    let cli = Cli::parse_from(cli::output::join_negative_numbers(std::env::args_os()));
    cli::common::set_allow_implausible(cli.plausible);
    cli::output::install_interrupt_handler();
    let result = match cli.command {
        Command::Paper(a) => cli::paper::run(a),
        Command::Response(a) => cli::response::run(a),
        Command::Optimize(a) => cli::optimize::run(a),
        Command::Site(a) => cli::site::run(a),
        Command::Model(a) => cli::model::run(a),
        Command::Growth(a) => cli::growth::run(a),
        Command::Sweep(a) => cli::growth::run_sweep(a),
        Command::Analytic(a) => cli::analytic::run(a),
        Command::Simulate(a) => cli::simulate::run(*a),
        Command::Receptance(a) => cli::receptance::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.downcast_ref::<cli::output::Interrupted>() {
            Some(i) => {
                eprintln!("{i}");
                ExitCode::from(cli::output::INTERRUPTED_EXIT)
            }
            None => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
    }
}
