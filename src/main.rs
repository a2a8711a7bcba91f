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
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One-pass frequency response ln|A(i w; a)| of a modal model (eq 8).
    Response(cli::response::Args),
    /// The speed policy with the least corrugation growth (minimax LP).
    Optimize(cli::optimize::Args),
    /// Site assessment from observed speeds and a measured roughness profile.
    Site(cli::site::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Response(a) => cli::response::run(a),
        Command::Optimize(a) => cli::optimize::run(a),
        Command::Site(a) => cli::site::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
