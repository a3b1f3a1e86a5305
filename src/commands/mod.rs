//! The subcommands: each module defines its options (clap) and what it does.

pub mod cast;
pub mod check;
pub mod generate;
pub mod handout;
pub mod inspect;
mod progress;
pub mod schema;
pub mod script;
pub mod shell;

use std::io::Write;

use crate::error::{Error, Result};
use crate::scene::{self, LoadOptions, Progress, Timings, World};

/// What every subcommand is given besides its own options: how to read scenes, and
/// whether to keep stderr to errors alone.
#[derive(Debug, Clone, Default)]
pub struct Context {
    /// How scenes are read (the shared options `--scene`, `--allow-outside-uris`, …).
    pub load: LoadOptions,
    /// `--quiet`: no progress line and no "wrote …" or "ok" lines; errors and failures
    /// are still said.
    pub quiet: bool,
    /// `--config FILE`, when given (the viewer also looks in the default places; a script
    /// reads only this).
    pub config: Option<std::path::PathBuf>,
}

impl Context {
    /// Says `line` on stderr unless `--quiet` (a note for a person, not an error).
    pub fn note(&self, line: std::fmt::Arguments<'_>) {
        if !self.quiet {
            eprintln!("{line}");
        }
    }
}

/// A usage error naming the first option given that would do nothing here (or be ignored):
/// `given` pairs whether each was given with its name, `why` turns the name into the message.
pub fn refuse_given(given: &[(bool, &str)], why: impl FnOnce(&str) -> String) -> Result<()> {
    match given.iter().find(|(on, _)| *on) {
        Some((_, flag)) => Err(Error::Usage(why(flag))),
        None => Ok(()),
    }
}

/// Opens a scene with its BVH, showing progress on stderr when that takes longer than a
/// moment (a quarter of a second) and stderr is a terminal, unless `--quiet`.
pub fn open_with_progress(name: &str, ctx: &Context) -> Result<(World, Timings)> {
    let p = Progress::new();
    let line = progress::ProgressLine::start(name, &p, !ctx.quiet);
    let opened = scene::open(name, &ctx.load, &p);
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

/// A whole file, or standard input for `-`, as text.
pub(crate) fn read_text(name: &str) -> Result<String> {
    let bytes = if name == "-" {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut v).map_err(|e| Error::BadInput {
            location: "stdin".into(),
            message: format!("cannot read: {e}"),
        })?;
        v
    } else {
        crate::fsx::read_whole(std::path::Path::new(name)).map_err(|e| Error::BadInput {
            location: crate::safe::safe(name).to_string(),
            message: format!("cannot read: {e}"),
        })?
    };
    String::from_utf8(bytes).map_err(|e| Error::BadInput {
        location: crate::safe::safe(name).to_string(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}
