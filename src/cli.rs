//! The command line (SPEC §2): the clap types of the top level and the options every
//! subcommand shares, and [`Cli::run`], which hands each subcommand to its module in
//! [`crate::commands`] (where its own options are defined, beside what it does).

use clap::{CommandFactory, Parser, Subcommand};

use crate::commands;
use crate::error::Result;
use crate::scene::LoadOptions;

/// trisect: aim a ray at a glTF scene and see the 3×3 system that decides the hit.
#[derive(Debug, Parser)]
#[command(name = "trisect", version, about, subcommand_precedence_over_arg = true, after_help = EXAMPLES)]
pub struct Cli {
    /// A .gltf or .glb file to open in the interactive viewer; none opens the built-in
    /// assignment scene (@assignment).
    pub scene: Option<String>,
    /// Allow buffer URIs outside the scene's folder (absolute paths, `..`, symlinks).
    #[arg(long, global = true)]
    pub allow_outside_uris: bool,
    /// Show this scene of the file instead of its default.
    #[arg(long = "scene", value_name = "N", global = true)]
    pub scene_index: Option<usize>,
    /// The most world triangles a scene may expand to (default 20,000,000). Given at all,
    /// it also lifts the bound a file's size sets on what it may expand to (instancing).
    #[arg(long, value_name = "N", global = true)]
    pub max_triangles: Option<u64>,
    /// The viewer's colours for a dark or light terminal background (default: asked of the
    /// terminal with OSC 11, else TRISECT_THEME, else COLORFGBG, else dark).
    #[arg(long, value_enum, value_name = "THEME")]
    pub theme: Option<crate::render::color::Background>,
    /// The viewer's config file (default: $TRISECT_CONFIG, else
    /// $XDG_CONFIG_HOME/trisect/config.toml); `script` reads one only when given this.
    #[arg(long, value_name = "FILE", global = true)]
    pub config: Option<std::path::PathBuf>,
    /// Record the viewer session as a script to FILE (keys, clicks, resizes, ticks), which
    /// `trisect script SCENE --script FILE` replays to the same screen; replaces only an
    /// earlier recording.
    #[arg(long, value_name = "FILE")]
    pub record: Option<std::path::PathBuf>,
    /// Keep stderr to errors: no progress line, no "wrote …" or "ok" lines.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Option<Command>,
}

impl Cli {
    /// Parses the process arguments. A usage error is printed as one line on stderr
    /// (`trisect: invalid value 'yaml' for '--format <FORMAT>'; possible values: …`) and
    /// exits with code 2, as SPEC §2 asks of every error; `--help` and `--version` print
    /// clap's text and exit 0.
    pub fn parse_or_exit() -> Cli {
        match Cli::try_parse() {
            Ok(cli) => cli,
            Err(e) if !e.use_stderr() => e.exit(),
            Err(e) => {
                eprintln!("trisect: {}", crate::safe::safe_line(&one_line(&e.render().to_string())));
                std::process::exit(2);
            }
        }
    }
}

/// The subcommand `arg` is probably a typo of (`insepct` → `inspect`): it is no file, and
/// within two edits of a subcommand's name.
fn mistyped_subcommand(arg: &str) -> Option<String> {
    if arg.starts_with('@') || arg.contains(['/', '.']) || std::path::Path::new(arg).exists() {
        return None;
    }
    Cli::command()
        .get_subcommands()
        .flat_map(|c| {
            std::iter::once(c.get_name().to_string()).chain(c.get_all_aliases().map(str::to_string))
        })
        .map(|name| (edit_distance(arg, &name), name))
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, name)| name)
}

/// Levenshtein distance (insertions, deletions, substitutions; a swap of neighbours is two).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != b[j])).min(row[j] + 1).min(here + 1);
            prev = here;
        }
    }
    row[b.len()]
}

/// clap's multi-line error as one line: the message, then its hints and the usage, joined
/// with "; " (the "For more information" pointer is dropped).
fn one_line(text: &str) -> String {
    let mut parts: Vec<String> = Vec::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with("For more information") {
            continue;
        }
        let line = line.strip_prefix("error: ").unwrap_or(line);
        let line = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')).unwrap_or(line);
        let line = match line.strip_prefix("Usage: ") {
            Some(usage) => format!("usage: {usage}"),
            None => line.to_string(),
        };
        match parts.last_mut() {
            // "the following required arguments were not provided:" lists them below.
            Some(last) if last.ends_with(':') => {
                last.push(' ');
                last.push_str(&line);
            }
            _ => parts.push(line),
        }
    }
    parts.join("; ")
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Cast one ray (--origin/--dir) or many (--rays FILE) and report the hit and its system.
    #[command(after_help = CAST_EXAMPLES)]
    Cast(commands::cast::CastArgs),
    /// Check a student's answers (β, γ, t, hit per ray, as CSV or JSON Lines) against
    /// trisect's: every wrong one said, the first explained; exit 1 on a wrong answer.
    #[command(after_help = CHECK_EXAMPLES)]
    Check(commands::check::CheckArgs),
    /// Write a handout: exercises on ray–triangle systems with an answer key and figures, as
    /// LaTeX or Markdown.
    #[command(after_help = HANDOUT_EXAMPLES)]
    Handout(commands::handout::HandoutArgs),
    /// Describe a scene: nodes, meshes, primitives, triangle count, bounds, warnings.
    #[command(after_help = INSPECT_EXAMPLES)]
    Inspect(commands::inspect::InspectArgs),
    /// Write a generated scene (.glb, or .gltf with an embedded buffer).
    #[command(after_help = GEN_EXAMPLES)]
    Gen(commands::generate::GenArgs),
    /// Run the viewer headless on a script of keys and print frames, or check and update
    /// snapshots of them.
    #[command(after_help = SCRIPT_EXAMPLES)]
    Script(commands::script::ScriptArgs),
    /// Print a completion script for a shell (see the README for where it goes).
    #[command(after_help = COMPLETIONS_EXAMPLES)]
    Completions(commands::shell::CompletionsArgs),
    /// Print the JSON Schema of a JSON output (cast, rays, inspect, script).
    #[command(after_help = SCHEMA_EXAMPLES)]
    Schema(commands::schema::SchemaArgs),
    /// Print the man page, or write one per subcommand into a folder.
    #[command(after_help = MAN_EXAMPLES)]
    Man(commands::shell::ManArgs),
}

// Examples for `--help` (the README is not installed with the binary). A test parses every
// line that starts with `trisect`.

/// `trisect --help`'s examples.
pub const EXAMPLES: &str = "Examples:
  trisect                                  the built-in assignment scene (animated)
  trisect model.glb                        a file; ? shows the keys, q quits
  trisect model.gltf --scene 1 --theme light
  trisect script --keys 'w<Space><dump>'   a frame without a terminal";

/// `trisect handout --help`'s examples.
pub const HANDOUT_EXAMPLES: &str = "Examples:
  trisect handout -o notes.tex                         the assignment triangle's eight canonical cases
  trisect handout model.glb --triangle 3 -o ex.md      Markdown, figures as ex-1.svg … beside it
  trisect handout --rays rays.txt -o ex.tex --answers key.tex --title 'Week 3' --author 'A. Teacher'";

/// `trisect check --help`'s examples.
pub const CHECK_EXAMPLES: &str = "Examples:
  trisect check answers.csv --assignment-rules        ox,oy,oz,dx,dy,dz,beta,gamma,t,hit per line
  python3 solve.py | trisect check - --assignment-rules
  trisect check answers.jsonl model.glb --tolerance 1e-6
  trisect check results.csv --rays rays.txt           answers without their rays, line by line";

/// `trisect cast --help`'s examples.
pub const CAST_EXAMPLES: &str = "Examples:
  trisect cast @assignment --origin 0,0,5 --dir 0,0,-1
  trisect cast model.glb --origin 0,1,5 --dir 0,0,-1 --format json
  trisect cast model.glb --rays rays.txt --format csv --threads 2
  trisect cast model.glb --rays - --format summary        (rays on stdin: ox oy oz dx dy dz a line)";

/// `trisect inspect --help`'s examples.
pub const INSPECT_EXAMPLES: &str = "Examples:
  trisect inspect model.glb
  trisect inspect model.gltf --format json
  trisect inspect model.gltf --scene 1 --format markdown";

/// `trisect gen --help`'s examples.
pub const GEN_EXAMPLES: &str = "Examples:
  trisect gen icosphere --subdivisions 8 --out ico.glb     1.3 million triangles
  trisect gen terrain --cells 500 --out terrain.gltf --separate-bin
  trisect gen soup --count 100000 --out soup.glb --force";

/// `trisect script --help`'s examples.
pub const SCRIPT_EXAMPLES: &str = "Examples:
  trisect script --keys ':ray 0,0.5,5 0,0,-1<Enter><dump>' --size 100x30
  trisect script model.glb --keys 'hh<dump>' --format json
  trisect script --script session.keys --update snaps/start.snap
  trisect script --check snaps/                             exit 1 on a difference";

/// `trisect completions --help`'s examples.
pub const COMPLETIONS_EXAMPLES: &str = "Examples:
  trisect completions bash > ~/.local/share/bash-completion/completions/trisect
  trisect completions zsh > ~/.zfunc/_trisect              (with fpath+=~/.zfunc before compinit)
  trisect completions fish > ~/.config/fish/completions/trisect.fish";

/// `trisect schema --help`'s examples.
pub const SCHEMA_EXAMPLES: &str = "Examples:
  trisect schema cast > cast.schema.json
  trisect schema rays                                       one line of cast --rays --format jsonl";

/// `trisect man --help`'s examples.
pub const MAN_EXAMPLES: &str = "Examples:
  trisect man | man -l -
  trisect man --out-dir ~/.local/share/man/man1             then: man trisect-cast";

impl Cli {
    /// Runs the command line.
    pub fn run(self) -> Result<()> {
        let load = LoadOptions {
            allow_outside_uris: self.allow_outside_uris,
            scene: self.scene_index,
            describe: false,
            max_triangles: self.max_triangles,
            // The look is for what draws the viewport.
            appearance: matches!(self.command, None | Some(Command::Script(_))),
            draco_helper: None,
        };
        let ctx = commands::Context { load, quiet: self.quiet, config: self.config.clone() };
        match self.command {
            None => {
                let scene = self.scene.as_deref().unwrap_or("@assignment");
                if let Some(name) = mistyped_subcommand(scene) {
                    return Err(crate::error::Error::Usage(format!(
                        "{}: no such file; did you mean `trisect {name}`?",
                        crate::safe::safe(scene)
                    )));
                }
                crate::term::run_interactive(
                    scene,
                    &ctx.load,
                    self.theme,
                    ctx.config.as_deref(),
                    self.record.as_deref(),
                )
            }
            Some(_) if self.record.is_some() || self.theme.is_some() => {
                let flag = if self.record.is_some() { "--record" } else { "--theme" };
                Err(crate::error::Error::Usage(format!(
                    "{flag} is an option of the viewer (trisect [SCENE] {flag} …), not of a subcommand"
                )))
            }
            Some(Command::Cast(args)) => commands::cast::run(args, &ctx),
            Some(Command::Check(args)) => commands::check::run(args, &ctx),
            Some(Command::Handout(args)) => commands::handout::run(args, &ctx),
            Some(Command::Inspect(args)) => commands::inspect::run(args, &ctx),
            Some(Command::Completions(args)) => commands::shell::completions(args, Cli::command()),
            Some(Command::Schema(args)) => commands::schema::run(args),
            Some(Command::Man(args)) => commands::shell::man(args, Cli::command(), &ctx),
            Some(Command::Gen(args)) => {
                // gen writes a scene and reads none: the reading options would do nothing.
                let given = [
                    (self.scene_index.is_some(), "--scene"),
                    (self.allow_outside_uris, "--allow-outside-uris"),
                    (self.max_triangles.is_some(), "--max-triangles"),
                ];
                commands::refuse_given(&given, |flag| {
                    format!("gen: {flag} does nothing here (gen writes a scene, it reads none)")
                })?;
                commands::generate::run(args, &ctx)
            }
            Some(Command::Script(args)) => commands::script::run(args, &ctx),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usage_errors_are_one_line() {
        let e = Cli::try_parse_from(["trisect", "inspect", "x.glb", "--format", "yaml"]).unwrap_err();
        assert_eq!(
            one_line(&e.render().to_string()),
            "invalid value 'yaml' for '--format <FORMAT>'; possible values: text, json, markdown"
        );
        let e = Cli::try_parse_from(["trisect", "inspect"]).unwrap_err();
        assert_eq!(
            one_line(&e.render().to_string()),
            "the following required arguments were not provided: <SCENE>; usage: trisect inspect <SCENE>"
        );
    }

    #[test]
    fn the_cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
