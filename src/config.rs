//! The viewer's config file: `--config FILE`, else `$TRISECT_CONFIG`, else
//! `$XDG_CONFIG_HOME/trisect/config.toml` (`~/.config/trisect/config.toml`). It holds the
//! user's habits — the theme, the colour depth, the cell mode, and keys moved to other keys —
//! and nothing that changes a number. `trisect script` reads none unless `--config` is given,
//! so that scripts and snapshots replay the same everywhere.
//!
//! ```toml
//! theme = "light"        # dark | light (default: asked of the terminal)
//! color = "256"          # truecolor | 256 | 16 | mono (default: from COLORTERM/TERM/NO_COLOR)
//! cells = "braille"      # halfblock | braille | ascii (default: halfblock; ascii in mono)
//!
//! [colors]               # the viewport's colours, #rrggbb (256/16 colours take the nearest)
//! triangle = "#2846e6"
//! hit = "#eb2828"
//!
//! [keys]                 # new key = the key whose job it takes (that key is then free)
//! "ö" = "h"
//! "<F2>" = "w"
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::ValueEnum;
use serde::Deserialize;
use toml::Spanned;

use crate::app::keymap::Keymap;
use crate::input::{self, Key, ScriptItem};
use crate::render::color::{Background, Rgb, SceneColors};
use crate::render::{CellMode, ColorMode};

/// The largest config file read (a config is a few lines; a huge file is a mistake).
const MAX_BYTES: u64 = 1 << 20;

/// What a config file sets; `None` leaves the default.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Config {
    /// The terminal's background.
    pub theme: Option<Background>,
    /// The colour depth.
    pub color: Option<ColorMode>,
    /// The cell mode.
    pub cells: Option<CellMode>,
    /// The viewport's colours (the defaults where the file says nothing).
    pub colors: SceneColors,
    /// The keymap, with the file's moves applied.
    pub keymap: Keymap,
}

/// A config that cannot be used: the file, the line and column, the key, and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{place}: {message}")]
pub struct ConfigError {
    /// `FILE:LINE:COL` (or the file alone when it cannot be read).
    pub place: String,
    /// What is wrong, naming the key.
    pub message: String,
}

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    theme: Option<Spanned<String>>,
    color: Option<Spanned<String>>,
    cells: Option<Spanned<String>>,
    #[serde(default)]
    colors: RawColors,
    #[serde(default)]
    keys: BTreeMap<Spanned<String>, Spanned<String>>,
}

/// `[colors]` as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawColors {
    triangle: Option<Spanned<String>>,
    hit: Option<Spanned<String>>,
    focus: Option<Spanned<String>>,
    ray: Option<Spanned<String>>,
    ray_hidden: Option<Spanned<String>>,
}

/// Where the config is looked for, and whether it must be there (`--config` and
/// `$TRISECT_CONFIG` name a file; the default place may hold none).
pub fn locate(explicit: Option<&Path>) -> Option<(PathBuf, bool)> {
    if let Some(p) = explicit {
        return Some((p.to_path_buf(), true));
    }
    if let Some(p) = std::env::var_os("TRISECT_CONFIG").filter(|p| !p.is_empty()) {
        return Some((PathBuf::from(p), true));
    }
    let base =
        std::env::var_os("XDG_CONFIG_HOME").filter(|p| !p.is_empty()).map(PathBuf::from).or_else(|| {
            std::env::var_os("HOME").filter(|p| !p.is_empty()).map(|h| PathBuf::from(h).join(".config"))
        })?;
    Some((base.join("trisect").join("config.toml"), false))
}

/// The viewer's config: the file [`locate`] finds, read and checked. No file at the default
/// place is the defaults.
pub fn for_viewer(explicit: Option<&Path>) -> Result<Config, ConfigError> {
    match locate(explicit) {
        None => Ok(Config::default()),
        Some((path, must_exist)) => {
            if !must_exist && !path.exists() {
                return Ok(Config::default());
            }
            load(&path)
        }
    }
}

/// Reads and checks the config file at `path`.
pub fn load(path: &Path) -> Result<Config, ConfigError> {
    let shown = crate::safe::safe(&path.display().to_string()).to_string();
    let cannot = |why: String| ConfigError { place: shown.clone(), message: why };
    let file = crate::fsx::open_regular(path).map_err(|e| cannot(format!("cannot read: {e}")))?;
    let mut text = String::new();
    use std::io::Read as _;
    file.take(MAX_BYTES + 1).read_to_string(&mut text).map_err(|e| cannot(format!("cannot read: {e}")))?;
    if text.len() as u64 > MAX_BYTES {
        return Err(cannot(format!("larger than {MAX_BYTES} bytes: not a config file")));
    }
    parse(&text, &shown)
}

/// Parses config text; `name` is the file as error messages write it.
pub fn parse(text: &str, name: &str) -> Result<Config, ConfigError> {
    let at = |span: Option<std::ops::Range<usize>>, message: String| {
        let (line, col) = span.map_or((1, 1), |s| line_col(text, s.start));
        ConfigError {
            place: format!("{name}:{line}:{col}"),
            message: crate::safe::safe(&message).to_string(),
        }
    };
    let raw: Raw = toml::from_str(text).map_err(|e| at(e.span(), e.message().trim().to_string()))?;
    fn value<T: ValueEnum>(
        field: &Option<Spanned<String>>,
        key: &str,
        at: &dyn Fn(Option<std::ops::Range<usize>>, String) -> ConfigError,
    ) -> Result<Option<T>, ConfigError> {
        let Some(v) = field else { return Ok(None) };
        T::from_str(v.get_ref(), true).map(Some).map_err(|_| {
            let names: Vec<String> = T::value_variants()
                .iter()
                .filter_map(|x| x.to_possible_value())
                .map(|p| p.get_name().to_string())
                .collect();
            at(Some(v.span()), format!("{key}: '{}' is not one of {}", v.get_ref(), names.join(", ")))
        })
    }
    let theme = value::<Background>(&raw.theme, "theme", &at)?;
    let color = value::<ColorMode>(&raw.color, "color", &at)?;
    let cells = value::<CellMode>(&raw.cells, "cells", &at)?;
    let mut colors = SceneColors::default();
    let c = &raw.colors;
    for (field, key, slot) in [
        (&c.triangle, "triangle", &mut colors.triangle),
        (&c.hit, "hit", &mut colors.hit),
        (&c.focus, "focus", &mut colors.focus),
        (&c.ray, "ray", &mut colors.ray),
        (&c.ray_hidden, "ray_hidden", &mut colors.ray_hidden),
    ] {
        if let Some(v) = field {
            *slot = Rgb::parse_hex(v.get_ref()).ok_or_else(|| {
                at(Some(v.span()), format!("colors.{key}: '{}' is not a colour #rrggbb", v.get_ref()))
            })?;
        }
    }
    // A custom ray colour, and no hidden one: the hidden part is the ray at 40 %.
    if c.ray.is_some() && c.ray_hidden.is_none() {
        colors.ray_hidden = colors.ray.scale(102);
    }
    let mut moves = Vec::new();
    for (new, old) in &raw.keys {
        let key = |s: &Spanned<String>| {
            one_key(s.get_ref())
                .map_err(|why| at(Some(s.span()), format!("keys.\"{}\": {why}", new.get_ref())))
        };
        moves.push((key(new)?, key(old)?));
    }
    let keymap = Keymap::remapped(&moves).map_err(|e| {
        // The moves are in the table's order: the one at fault is its `index`th key.
        let new = raw.keys.keys().nth(e.index).expect("one move per key");
        at(Some(new.span()), format!("keys.\"{}\": {}", new.get_ref(), e.message))
    })?;
    Ok(Config { theme, color, cells, colors, keymap })
}

/// One key in the script notation (`a`, `<F2>`, `<C-x>`, `<Space>`).
fn one_key(s: &str) -> Result<Key, String> {
    match input::parse_script(s).map_err(|e| e.message.clone())?.as_slice() {
        [ScriptItem::Key(k)] => Ok(*k),
        _ => Err(format!("'{s}' is not one key (write a key as in scripts: a, <F2>, <C-x>, <Space>)")),
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::action::Action;

    #[test]
    fn a_config_sets_theme_colour_cells_and_moves_keys() {
        let c = parse("theme = \"light\"\ncolor = \"256\"\ncells = \"braille\"\n[keys]\n\"ö\" = \"h\"\n\"<F2>\" = \"w\"\n", "c.toml")
            .unwrap();
        assert_eq!(
            (c.theme, c.color, c.cells),
            (Some(Background::Light), Some(ColorMode::Ansi256), Some(CellMode::Braille))
        );
        assert_eq!(c.keymap.lookup(&Key::char('ö'), false), Some(Action::Orbit(-15.0, 0.0)));
        assert_eq!(c.keymap.lookup(&Key::char('h'), false), None, "the old key is free");
        assert_eq!(c.keymap.lookup(&one_key("<F2>").unwrap(), false), Some(Action::ToggleWalkthrough));
        // In the scene panel, h (fold) moved to ö too.
        assert!(c.keymap.nodes.iter().any(|b| b.key == Key::char('ö')));
        assert_eq!(parse("", "c.toml").unwrap().keymap, Keymap::default());
        assert_eq!(parse("", "c.toml").unwrap().colors, SceneColors::default());
    }

    #[test]
    fn colours_are_hex_and_a_custom_ray_dims_behind_surfaces() {
        let c = parse("[colors]\ntriangle = \"#00ff00\"\nray = \"ff00ff\"\n", "c.toml").unwrap();
        assert_eq!(c.colors.triangle, Rgb(0, 255, 0));
        assert_eq!((c.colors.ray, c.colors.ray_hidden), (Rgb(255, 0, 255), Rgb(102, 0, 102)));
        assert_eq!(c.colors.hit, SceneColors::default().hit);
        let e = parse("[colors]\nhit = \"red\"\n", "c.toml").unwrap_err().to_string();
        assert_eq!(e, "c.toml:2:7: colors.hit: 'red' is not a colour #rrggbb");
        let e = parse("[colors]\nsky = \"#000000\"\n", "c.toml").unwrap_err().to_string();
        assert!(e.starts_with("c.toml:2:1: unknown field `sky`"), "{e}");
    }

    #[test]
    fn two_keys_can_swap() {
        let c = parse("[keys]\nh = \"l\"\nl = \"h\"\n", "c.toml").unwrap();
        assert_eq!(c.keymap.lookup(&Key::char('h'), false), Some(Action::Orbit(15.0, 0.0)));
        assert_eq!(c.keymap.lookup(&Key::char('l'), false), Some(Action::Orbit(-15.0, 0.0)));
    }

    #[test]
    fn a_bad_config_names_the_key_and_its_place() {
        let cases = [
            ("theme = \"pink\"\n", "c.toml:1:9: theme: 'pink' is not one of dark, light"),
            (
                "\n\ncolour = \"256\"\n",
                "c.toml:3:1: unknown field `colour`, expected one of `theme`, `color`, `cells`, `colors`, `keys`",
            ),
            (
                "[keys]\nq = \"h\"\n",
                "c.toml:2:1: keys.\"q\": q already does \"quit\" here: move it first (to take h's job)",
            ),
            (
                "[keys]\nx1 = \"h\"\n",
                "c.toml:2:1: keys.\"x1\": 'x1' is not one key (write a key as in scripts: a, <F2>, <C-x>, <Space>)",
            ),
            (
                "[keys]\n\"ö\" = \"ü\"\n",
                "c.toml:2:1: keys.\"ö\": ü is no key of the viewer (see ? for the keys)",
            ),
            ("theme = \n", "c.toml:1:9: string values must be quoted, expected literal string"),
        ];
        for (text, want) in cases {
            let got = parse(text, "c.toml").unwrap_err().to_string();
            assert!(got.starts_with(want.split(": ").next().unwrap()), "{text:?}: {got}");
            assert!(!got.contains('\n'), "one line: {got}");
            if !want.contains("string values") {
                assert_eq!(got, want, "{text:?}");
            }
        }
    }

    #[test]
    fn the_default_keymap_binds_each_key_once_per_table() {
        let map = Keymap::default();
        for table in [&map.normal, &map.walkthrough, &map.nodes] {
            for (i, b) in table.iter().enumerate() {
                assert!(!table[..i].iter().any(|o| o.key == b.key), "{} is bound twice", b.key);
            }
        }
    }
}
