//! The `shoal` command.

mod bench;
mod calibrate;
mod check;
mod plot;

use clap::{Parser, Subcommand};

/// Shoal: artificial fishes that swim by their muscles (Tu & Terzopoulos 1994).
#[derive(Debug, Parser)]
#[command(name = "shoal", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the motor controllers on one fish in still water and report what they do.
    Calibrate(calibrate::Args),
    /// Measure simulation throughput.
    Bench(bench::Args),
    /// Validate scene files: `ok: …` or each error with file:line:column; exit 2 if invalid.
    Check(check::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Calibrate(a) => calibrate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Check(a) => check::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
