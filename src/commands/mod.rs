//! The subcommands: each module defines its options (clap) and what it does.

pub mod cast;
pub mod generate;
pub mod inspect;
mod progress;
pub mod script;

use std::io::Write;

use crate::error::{Error, Result};
use crate::scene::{self, LoadOptions, Progress, Timings, World};

/// Opens a scene with its BVH, showing progress on stderr when that takes longer than a
/// moment (a quarter of a second).
pub fn open_with_progress(name: &str, opts: &LoadOptions) -> Result<(World, Timings)> {
    let p = Progress::new();
    let line = progress::ProgressLine::start(name, &p);
    let opened = scene::open(name, opts, &p);
    line.finish();
    opened
}

/// Standard output, buffered.
fn stdout() -> std::io::BufWriter<std::io::StdoutLock<'static>> {
    std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock())
}

/// Writes `text` to standard output (a closed pipe is [`Error::is_broken_pipe`]).
fn print(text: &str) -> Result<()> {
    let mut out = stdout();
    out.write_all(text.as_bytes()).map_err(|e| Error::io("stdout", e))?;
    out.flush().map_err(|e| Error::io("stdout", e))
}
