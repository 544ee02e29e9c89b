//! The `shoal` command.

/// `println!` for the command's output, quiet when its reader has gone: piped into a program
/// that stops reading (`shoal calibrate | head`), the command ends with success, as Unix
/// tools do, where `println!` would panic. (Rust ignores SIGPIPE; restoring the default
/// would also let a closed ffmpeg pipe kill a film's render instead of giving its error.)
macro_rules! outln {
    () => { $crate::write_stdout(format_args!("\n")) };
    ($($t:tt)*) => { $crate::write_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` with `outln!`'s handling of a reader that has gone.
macro_rules! out {
    ($($t:tt)*) => { $crate::write_stdout(format_args!($($t)*)) };
}

mod bench;
mod calibrate;
mod check;
mod export;
mod film;
mod lineage;
mod plot;
mod run;
mod view;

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
    /// Run a scene headless: record it, summarize it, snapshot it.
    Run(run::RunArgs),
    /// Continue a run from a snapshot.
    Resume(run::ResumeArgs),
    /// What a recording holds.
    Info(run::InfoArgs),
    /// The run summary's events, school and health figures, from a recording alone.
    Metrics(run::MetricsArgs),
    /// Watch a scene live (or replay a recording) in the browser.
    View(view::Args),
    /// Export a recording as a glTF 2.0 binary (skinned fishes, plants, seabed, rocks, hook,
    /// the scene's camera) for Blender and other animation tools.
    Export(export::Args),
    /// Film a scene or a recording with the viewer's page in headless Chromium: an MP4
    /// (ffmpeg, H.264), or one still (PNG).
    Render(film::Args),
    /// The family tree and trait means per generation of a run with life (from its summary
    /// or a snapshot); `--json`, `--svg`.
    Lineage(lineage::Args),
    /// Validate scene files: `ok: …` or each error with file:line:column; exit 2 if invalid.
    Check(check::Args),
}

/// Writes the command's output to stdout; ends the process with success if the reader has
/// gone (a broken pipe), and with an error for any other failure to write.
fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write the output: {e}");
        std::process::exit(1);
    }
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Calibrate(a) => calibrate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Check(a) => check::run(a),
        Command::Run(a) => run::run(a),
        Command::Resume(a) => run::resume(a),
        Command::Info(a) => run::info(a),
        Command::Metrics(a) => run::metrics(a),
        Command::View(a) => view::run(a),
        Command::Export(a) => export::run(a),
        Command::Render(a) => film::run(a),
        Command::Lineage(a) => lineage::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            // Invalid input (a bad argument, scene, recording or snapshot) is exit code 2, as
            // clap's own usage errors are; anything else (a file that cannot be read or
            // written, an address that cannot be bound) is 1.
            if e.downcast_ref::<run::Invalid>().is_some() {
                std::process::ExitCode::from(2)
            } else {
                std::process::ExitCode::FAILURE
            }
        }
    }
}

/// The error and its causes, joined by `: `, each said once: a context that already quotes
/// its cause (`creating FILE: No such file…` over the i/o error itself) is not followed by it
/// again.
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if s.is_empty() || out.contains(&s) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&s);
    }
    out
}
