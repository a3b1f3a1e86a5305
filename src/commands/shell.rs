//! `trisect completions SHELL` and `trisect man`: what a shell and `man` need, generated from
//! the same clap definition that parses the command line, so they can never disagree with it.

use std::path::PathBuf;

use clap_complete::Shell;

use crate::error::{Error, Result};

/// `trisect completions`.
#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// The shell to write a completion script for.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// `trisect man`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// Write trisect.1 and one page per subcommand (trisect-cast.1, …) into this folder
    /// instead of printing trisect.1 on stdout.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
}

/// Prints the completion script of the command line `cli` for `args.shell` on stdout.
pub fn completions(args: CompletionsArgs, mut cli: clap::Command) -> Result<()> {
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cli, "trisect", &mut script);
    super::print(&String::from_utf8_lossy(&script))
}

/// Prints the man page of the command line `cmd`, or writes all of them into `--out-dir`.
pub fn man(args: ManArgs, cmd: clap::Command, ctx: &super::Context) -> Result<()> {
    match args.out_dir {
        Some(dir) => {
            let shown = dir.display().to_string();
            if !dir.is_dir() {
                return Err(Error::Usage(format!(
                    "--out-dir: {}: no such folder",
                    crate::safe::safe(&shown)
                )));
            }
            let written = write_pages(cmd, &dir).map_err(|e| Error::io(&shown, e))?;
            ctx.note(format_args!("wrote {written} man pages into {}", crate::safe::safe(&shown)));
            Ok(())
        }
        None => {
            let mut page = Vec::new();
            clap_mangen::Man::new(cmd).render(&mut page).map_err(|e| Error::io("stdout", e))?;
            super::print(&String::from_utf8_lossy(&page))
        }
    }
}

/// Writes `cmd`'s page and its subcommands' pages (`trisect-cast.1`, …) into `dir`, each
/// atomically; returns how many.
fn write_pages(cmd: clap::Command, dir: &std::path::Path) -> std::io::Result<usize> {
    let mut cmd = cmd.disable_help_subcommand(true);
    // Building names each subcommand for its page (`trisect-cast`).
    cmd.build();
    let pages = std::iter::once(&cmd).chain(cmd.get_subcommands().filter(|s| !s.is_hide_set()));
    let mut written = 0;
    for page in pages {
        let man = clap_mangen::Man::new(page.clone());
        let mut text = Vec::new();
        man.render(&mut text)?;
        crate::fsx::write_atomic(&dir.join(man.get_filename()), &text, true)?;
        written += 1;
    }
    Ok(written)
}
