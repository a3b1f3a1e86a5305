//! Foreign strings made safe to show.
//!
//! Every string that comes from outside the program — a name, URI, generator or extension
//! from a glTF file, a field of a rays file, a token of a script, a path, a snapshot's body —
//! can carry terminal control sequences: a node named `ESC ] 0 ; … BEL` sets the window title,
//! `ESC [ 2 J` clears the screen, OSC 52 writes the clipboard. Human-readable output passes
//! such a string through [`safe`] (one string inside a line), [`safe_text`] (a body of lines)
//! or an [`Error`](crate::Error)'s display, which all use [`escape_char`]: C0 and C1 controls,
//! DEL and the bidirectional overrides and isolates are written visibly, as `\u{1b}`, so what
//! the file holds is still readable but nothing reaches the terminal as a control. JSON output
//! does not need this (serde_json escapes control characters), and the viewer draws through
//! ratatui, which drops them; the viewer still shows names through [`safe`] so that bidi
//! overrides are visible there too.

use std::fmt::{self, Write as _};

/// The most characters of one foreign string shown in a line; a longer one is cut with an
/// ellipsis and its length (`nodes_0123…(1,048,576 characters)`).
pub const SHOWN_MAX: usize = 120;

/// The most characters of a foreign string kept at load (names, generator, extension names):
/// a 10 MB name costs nothing afterwards, on every keypress or output.
pub const KEPT_MAX: usize = 1024;

/// The most characters of an error line.
pub const LINE_MAX: usize = 1000;

/// Whether `c` is shown escaped: C0 controls (tab and line feed included: inside a foreign
/// string they would start a fake line), DEL, C1 controls, the bidirectional embeddings,
/// overrides and isolates (U+202A–U+202E, U+2066–U+2069), the marks U+200E, U+200F and
/// U+061C, and the line and paragraph separators U+2028 and U+2029.
pub fn needs_escape(c: char) -> bool {
    matches!(c,
        '\u{0}'..='\u{1f}'
        | '\u{7f}'..='\u{9f}'
        | '\u{202a}'..='\u{202e}'
        | '\u{2066}'..='\u{2069}'
        | '\u{200e}' | '\u{200f}' | '\u{61c}'
        | '\u{2028}' | '\u{2029}')
}

/// Writes `c`, escaped as `\u{…}` when [`needs_escape`] says so.
pub fn escape_char(out: &mut impl fmt::Write, c: char) -> fmt::Result {
    if needs_escape(c) { write!(out, "\\u{{{:x}}}", c as u32) } else { out.write_char(c) }
}

/// A foreign string for one line of output: escaped, and cut to `max` characters.
#[derive(Debug, Clone, Copy)]
pub struct Safe<'a> {
    s: &'a str,
    max: usize,
}

/// `s` made safe to show inside a line (see the module docs), at most [`SHOWN_MAX`]
/// characters of it.
pub fn safe(s: &str) -> Safe<'_> {
    Safe { s, max: SHOWN_MAX }
}

/// `s` made safe to show inside a line, at most `max` characters of it.
pub fn safe_max(s: &str, max: usize) -> Safe<'_> {
    Safe { s, max: max.max(8) }
}

impl fmt::Display for Safe<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The limit is on what is shown (an escape counts its characters); the length given
        // for a cut string is that of the string itself.
        let shown_width = |c: char| if needs_escape(c) { 4 + format!("{:x}", c as u32).len() } else { 1 };
        let mut width = 0;
        let fits = self.s.chars().all(|c| {
            width += shown_width(c);
            width <= self.max
        });
        if fits {
            return self.s.chars().try_for_each(|c| escape_char(f, c));
        }
        let keep = self.max.saturating_sub(24).max(8);
        let mut width = 0;
        for c in self.s.chars() {
            width += shown_width(c);
            if width > keep {
                break;
            }
            escape_char(f, c)?;
        }
        write!(f, "…({} characters)", group_thousands(self.s.chars().count()))
    }
}

/// A body of lines from outside (a snapshot's stored frame, a diff of it): every control
/// character but the line feed escaped. Nothing is cut.
pub fn safe_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c == '\n' {
            out.push('\n');
        } else {
            let _ = escape_char(&mut out, c);
        }
    }
    out
}

/// One line of an error or status message that may hold foreign text: escaped (line breaks
/// too, so it stays one line) and cut to [`LINE_MAX`] characters.
pub fn safe_line(s: &str) -> String {
    safe_max(s, LINE_MAX).to_string()
}

/// A foreign string as kept at load: at most [`KEPT_MAX`] characters, a longer one cut with
/// an ellipsis and its length (not escaped: that is for output, and JSON keeps it raw).
pub fn kept(s: String) -> String {
    if s.len() <= KEPT_MAX {
        return s; // bytes ≥ characters
    }
    let n = s.chars().count();
    if n <= KEPT_MAX {
        return s;
    }
    let mut out: String = s.chars().take(KEPT_MAX - 32).collect();
    let _ = write!(out, "…({} characters)", group_thousands(n));
    out
}

fn group_thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Escapes Markdown's punctuation in running text (CommonMark allows a backslash before any
/// ASCII punctuation), so `x_j`, `|d|` and `γ < 0` stay literal and a `|` cannot end a table
/// cell. For trisect's own text; a foreign string goes through [`md`].
pub fn md_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if matches!(c, '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '#' | '|' | '$' | '~') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// A foreign string for Markdown: made [`safe`] (one line, no controls), then its
/// punctuation escaped.
pub fn md(s: &str) -> String {
    md_escape(&safe(s).to_string())
}

/// JSON text (pretty-printed, two-space indent) whose strings are safe for a terminal:
/// serde_json escapes C0 controls itself; DEL, C1 controls and the bidi characters of
/// [`needs_escape`] are written as `\u00XX` / `\uXXXX` escapes too. The value read back is the
/// same.
pub fn json_pretty(v: &serde_json::Value) -> String {
    json_with(v, serde_json::ser::PrettyFormatter::new())
}

/// [`json_pretty`] on one line, without spaces (JSON Lines).
pub fn json_compact(v: &serde_json::Value) -> String {
    json_with(v, serde_json::ser::CompactFormatter)
}

fn json_with<F: serde_json::ser::Formatter>(v: &serde_json::Value, formatter: F) -> String {
    let mut out = Vec::with_capacity(256);
    let mut ser = serde_json::Serializer::with_formatter(&mut out, SafeJson(formatter));
    serde::Serialize::serialize(v, &mut ser).expect("JSON values serialise");
    String::from_utf8(out).expect("serde_json writes UTF-8")
}

/// A serde_json formatter that escapes what [`needs_escape`] names, around another one
/// (pretty or compact) that does the layout.
struct SafeJson<F>(F);

impl<F: serde_json::ser::Formatter> serde_json::ser::Formatter for SafeJson<F> {
    fn write_string_fragment<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        fragment: &str,
    ) -> std::io::Result<()> {
        let mut start = 0;
        for (i, c) in fragment.char_indices() {
            if needs_escape(c) {
                w.write_all(&fragment.as_bytes()[start..i])?;
                write!(w, "\\u{:04x}", c as u32)?;
                start = i + c.len_utf8();
            }
        }
        w.write_all(&fragment.as_bytes()[start..])
    }
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_array(w)
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array(w)
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_array_value(w, first)
    }
    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array_value(w)
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object(w)
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object(w)
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_object_key(w, first)
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object_value(w)
    }
    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object_value(w)
    }
}

/// True when `s` holds no control character that [`needs_escape`] names other than `\n`
/// and `\t`: what every human-readable output of trisect satisfies, whatever the input.
pub fn is_terminal_safe(s: &str) -> bool {
    s.chars().all(|c| c == '\n' || c == '\t' || !needs_escape(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_shown_not_sent() {
        let evil = "a\u{1b}]0;owned\u{7}b\u{9b}2J\u{202e}c\nd\te\u{7f}";
        let shown = safe(evil).to_string();
        assert_eq!(shown, "a\\u{1b}]0;owned\\u{7}b\\u{9b}2J\\u{202e}c\\u{a}d\\u{9}e\\u{7f}");
        assert!(is_terminal_safe(&shown));
        assert_eq!(safe("Größe · 三角形").to_string(), "Größe · 三角形");
        assert_eq!(safe_text("x\u{1b}[2J\ny\n"), "x\\u{1b}[2J\ny\n");
    }

    #[test]
    fn every_control_is_escaped() {
        let all: String = (0u32..0x200).chain(0x2000..0x2100).filter_map(char::from_u32).collect();
        for out in [safe_max(&all, 100_000).to_string(), safe_line(&all), safe_text(&all)] {
            assert!(is_terminal_safe(&out), "{out:?}");
        }
        assert!(!is_terminal_safe("\u{1b}") && !is_terminal_safe("\u{85}") && !is_terminal_safe("\u{2067}"));
    }

    #[test]
    fn json_escapes_c1_and_bidi_and_reads_back_the_same() {
        let v = serde_json::json!({"name": "a\u{1b}b\u{85}c\u{202e}d\u{7f}é", "n": [1, 2.5]});
        let text = json_pretty(&v);
        assert!(is_terminal_safe(&text), "{text}");
        assert!(text.contains("\\u0085") && text.contains("\\u202e") && text.contains("é"), "{text}");
        assert_eq!(serde_json::from_str::<serde_json::Value>(&text).unwrap(), v);
        assert_eq!(
            json_pretty(&serde_json::json!({"a": 1})),
            serde_json::to_string_pretty(&serde_json::json!({"a": 1})).unwrap()
        );
    }

    #[test]
    fn long_strings_are_cut_with_their_length() {
        let long = "x".repeat(5000);
        let shown = safe(&long).to_string();
        assert!(shown.chars().count() <= SHOWN_MAX, "{}", shown.chars().count());
        let escapes = safe(&"\u{1b}".repeat(500)).to_string();
        assert!(escapes.chars().count() <= SHOWN_MAX && escapes.ends_with("…(500 characters)"), "{escapes}");
        assert!(shown.ends_with("…(5,000 characters)"), "{shown}");
        assert_eq!(safe(&"y".repeat(SHOWN_MAX)).to_string(), "y".repeat(SHOWN_MAX));
        let k = kept("é".repeat(3000));
        assert!(k.chars().count() <= KEPT_MAX && k.ends_with("…(3,000 characters)"), "{k}");
        assert_eq!(kept("short".into()), "short");
        assert_eq!(group_thousands(1_048_576), "1,048,576");
    }
}
