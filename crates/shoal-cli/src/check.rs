//! `shoal check SCENE…`: validate scene files without running them (issue 4).
//!
//! Prints `ok: N fishes of K species, …` with what each valid scene holds, or every problem as
//! `file:line:column: kind in `field`: expected …`. Exit codes: 0 when every scene is valid,
//! 2 when any is invalid, 1 when a file cannot be read (the path is named).

use std::io::Write;
use std::path::PathBuf;

use shoal::scene::{self, SceneError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene files (TOML) to check.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
}

/// Exit code for an invalid scene; 1 stays the code for unreadable files and other failures.
const INVALID: i32 = 2;

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut invalid = false;
    let mut unreadable = false;
    for path in &args.scenes {
        match scene::load(path) {
            Ok(s) => {
                outln!("ok: {} (dt = {:.4} s, seed = {}) in {}", s.contents(), s.dt, s.seed, path.display())
            }
            Err(e @ SceneError::Invalid(_)) => {
                eprintln!("{e}");
                invalid = true;
            }
            Err(e @ SceneError::Io { .. }) => {
                eprintln!("error: {e}");
                unreadable = true;
            }
        }
    }
    // An unreadable file is the more basic failure, so it decides the code when both occur.
    let code = if unreadable {
        1
    } else if invalid {
        INVALID
    } else {
        return Ok(());
    };
    std::io::stdout().flush().ok();
    std::io::stderr().flush().ok();
    std::process::exit(code);
}
