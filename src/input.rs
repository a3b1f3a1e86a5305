//! Our own key type with a text notation (`a`, `<Left>`, `<S-Up>`, `<C-c>`, `<Esc>`), and the
//! script language built on it (SPEC §5): keys, `<dump>`, `<tick>`/`<tick:N>`,
//! `<resize:COLSxROWS>`, the mouse (`<click:COL,ROW>`, `<wheel:up>`, `<wheel:down>`), `#`
//! comment lines. Parsing and printing round-trip.

use std::fmt;
use std::str::FromStr;

/// A key without modifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum KeyCode {
    /// A printable character (uppercase letters are their own characters, no Shift).
    Char(char),
    /// Enter / Return.
    Enter,
    /// Escape.
    Esc,
    /// Tab.
    Tab,
    /// Shift-Tab.
    BackTab,
    /// Backspace.
    Backspace,
    /// Delete.
    Delete,
    /// Insert.
    Insert,
    /// Cursor left.
    Left,
    /// Cursor right.
    Right,
    /// Cursor up.
    Up,
    /// Cursor down.
    Down,
    /// Home.
    Home,
    /// End.
    End,
    /// Page up.
    PageUp,
    /// Page down.
    PageDown,
    /// Function key F1…F24.
    F(u8),
}

/// Modifier keys held with a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Mods {
    /// Control.
    pub ctrl: bool,
    /// Alt / Meta.
    pub alt: bool,
    /// Shift (only for non-character keys; `A` is `Char('A')`).
    pub shift: bool,
}

/// A key press.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    /// Which key.
    pub code: KeyCode,
    /// Modifiers.
    pub mods: Mods,
}

impl Key {
    /// A key without modifiers.
    pub const fn plain(code: KeyCode) -> Key {
        Key { code, mods: Mods { ctrl: false, alt: false, shift: false } }
    }

    /// A character key without modifiers.
    pub const fn char(c: char) -> Key {
        Key::plain(KeyCode::Char(c))
    }

    /// The key with Control held.
    pub const fn ctrl(code: KeyCode) -> Key {
        Key { code, mods: Mods { ctrl: true, alt: false, shift: false } }
    }

    /// The key with Shift held.
    pub const fn shift(code: KeyCode) -> Key {
        Key { code, mods: Mods { ctrl: false, alt: false, shift: true } }
    }
}

const NAMED: &[(&str, KeyCode)] = &[
    ("Enter", KeyCode::Enter),
    ("Esc", KeyCode::Esc),
    ("Tab", KeyCode::Tab),
    ("BackTab", KeyCode::BackTab),
    ("Backspace", KeyCode::Backspace),
    ("Del", KeyCode::Delete),
    ("Ins", KeyCode::Insert),
    ("Left", KeyCode::Left),
    ("Right", KeyCode::Right),
    ("Up", KeyCode::Up),
    ("Down", KeyCode::Down),
    ("Home", KeyCode::Home),
    ("End", KeyCode::End),
    ("PageUp", KeyCode::PageUp),
    ("PageDown", KeyCode::PageDown),
    ("Space", KeyCode::Char(' ')),
    ("lt", KeyCode::Char('<')),
    ("gt", KeyCode::Char('>')),
    ("minus", KeyCode::Char('-')),
];

const ALIASES: &[(&str, KeyCode)] = &[
    ("Return", KeyCode::Enter),
    ("Escape", KeyCode::Esc),
    ("Delete", KeyCode::Delete),
    ("Insert", KeyCode::Insert),
    ("PgUp", KeyCode::PageUp),
    ("PgDn", KeyCode::PageDown),
    ("BS", KeyCode::Backspace),
    ("CR", KeyCode::Enter),
];

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = self.mods;
        let plain_char = match self.code {
            KeyCode::Char(c)
                if !m.ctrl && !m.alt && !m.shift && c != '<' && c != ' ' && !crate::safe::needs_escape(c) =>
            {
                Some(c)
            }
            _ => None,
        };
        if let Some(c) = plain_char {
            return write!(f, "{c}");
        }
        f.write_str("<")?;
        if m.ctrl {
            f.write_str("C-")?;
        }
        if m.alt {
            f.write_str("A-")?;
        }
        if m.shift {
            f.write_str("S-")?;
        }
        match self.code {
            KeyCode::F(n) => write!(f, "F{n}")?,
            KeyCode::Char(' ') => f.write_str("Space")?,
            KeyCode::Char('<') => f.write_str("lt")?,
            KeyCode::Char('>') => f.write_str("gt")?,
            KeyCode::Char('-') => f.write_str("minus")?,
            // A control character never appears raw in a script: `<U+001B>`.
            KeyCode::Char(c) if crate::safe::needs_escape(c) => write!(f, "U+{:04X}", c as u32)?,
            KeyCode::Char(c) => write!(f, "{c}")?,
            code => {
                let name = NAMED.iter().find(|(_, c)| *c == code).map(|(n, _)| *n).unwrap_or("?");
                f.write_str(name)?
            }
        }
        f.write_str(">")
    }
}

/// Why a key name did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct KeyError(pub String);

impl FromStr for Key {
    type Err = KeyError;

    /// Parses `a`, `<Left>`, `<S-Up>`, `<C-c>`, `<A-x>`, `<F5>`, `<Space>`, `<lt>`.
    fn from_str(s: &str) -> Result<Key, KeyError> {
        let mut chars = s.chars();
        if let (Some(c), None) = (chars.next(), chars.next()) {
            return Ok(Key::char(c));
        }
        let inner = s
            .strip_prefix('<')
            .and_then(|r| r.strip_suffix('>'))
            .ok_or_else(|| KeyError(format!("'{s}' is not a key: write one character or <Name>")))?;
        parse_bracketed(inner)
    }
}

fn parse_bracketed(inner: &str) -> Result<Key, KeyError> {
    let mut mods = Mods::default();
    let mut rest = inner;
    while let Some((prefix, tail)) = rest.split_once('-') {
        if tail.is_empty() {
            break; // `<C-->` is Ctrl and '-'
        }
        match prefix {
            "C" => mods.ctrl = true,
            "A" | "M" => mods.alt = true,
            "S" => mods.shift = true,
            _ => break,
        }
        rest = tail;
    }
    if rest == "-" {
        return Ok(Key { code: KeyCode::Char('-'), mods });
    }
    let code = NAMED
        .iter()
        .chain(ALIASES)
        .find(|(name, _)| name.eq_ignore_ascii_case(rest))
        .map(|(_, c)| *c)
        .or_else(|| {
            let mut cs = rest.chars();
            match (cs.next(), cs.next()) {
                (Some(c), None) => Some(KeyCode::Char(c)),
                _ => None,
            }
        })
        .or_else(|| {
            let hex = rest.strip_prefix("U+").or_else(|| rest.strip_prefix("u+"))?;
            (hex.len() <= 6)
                .then(|| u32::from_str_radix(hex, 16).ok().and_then(char::from_u32))
                .flatten()
                .map(KeyCode::Char)
        })
        .or_else(|| {
            let n = rest.strip_prefix(['F', 'f'])?.parse::<u8>().ok()?;
            (1..=24).contains(&n).then_some(KeyCode::F(n))
        })
        .ok_or_else(|| KeyError(format!("unknown key <{inner}>")))?;
    // Shift+letter is the uppercase letter; BackTab is Shift+Tab.
    let (code, mods) = match code {
        KeyCode::Char(c) if mods.shift && !mods.ctrl && !mods.alt && c.is_alphabetic() => {
            (KeyCode::Char(c.to_uppercase().next().unwrap_or(c)), Mods { shift: false, ..mods })
        }
        KeyCode::Tab if mods.shift => (KeyCode::BackTab, Mods { shift: false, ..mods }),
        c => (c, mods),
    };
    Ok(Key { code, mods })
}

/// One item of a script.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScriptItem {
    /// A key press.
    Key(Key),
    /// Emit the current frame.
    Dump,
    /// Advance the animation clock by N ticks (frames).
    Tick(u32),
    /// Resize the headless terminal.
    Resize(u16, u16),
    /// A left click on the cell at (column, row), counted from 0 at the top left.
    Click(u16, u16),
    /// The mouse wheel: +1 up (zoom in), −1 down.
    Wheel(i8),
}

impl fmt::Display for ScriptItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScriptItem::Key(k) => write!(f, "{k}"),
            ScriptItem::Dump => f.write_str("<dump>"),
            ScriptItem::Tick(1) => f.write_str("<tick>"),
            ScriptItem::Tick(n) => write!(f, "<tick:{n}>"),
            ScriptItem::Resize(w, h) => write!(f, "<resize:{w}x{h}>"),
            ScriptItem::Click(c, r) => write!(f, "<click:{c},{r}>"),
            ScriptItem::Wheel(d) => f.write_str(if *d > 0 { "<wheel:up>" } else { "<wheel:down>" }),
        }
    }
}

/// A script error with its position (1-based line and column, in characters).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct ScriptError {
    /// Line.
    pub line: usize,
    /// Column.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// The most ticks one directive may ask for (an hour at 30 frames per second).
pub const MAX_TICKS: u32 = 108_000;

/// Parses a script. Line breaks separate nothing and are not keys (write `<Enter>`); a line
/// whose first non-blank character is `#` is a comment. Everything else is keys and
/// directives, spaces included.
pub fn parse_script(text: &str) -> Result<Vec<ScriptItem>, ScriptError> {
    let mut items = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        if line.trim_start().starts_with('#') {
            continue;
        }
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            let err = |col: usize, message: String| ScriptError { line: ln + 1, column: col + 1, message };
            if c == '<' {
                let close = chars[i..].iter().position(|&x| x == '>').map(|p| p + i).ok_or_else(|| {
                    err(i, "'<' without a closing '>' (write <lt> for a literal '<')".into())
                })?;
                // `<C->>` style: a '>' right after a '-' prefix belongs to the key.
                let close = if close + 1 < chars.len() && chars[close + 1] == '>' && chars[close - 1] == '-' {
                    close + 1
                } else {
                    close
                };
                let inner: String = chars[i + 1..close].iter().collect();
                items.push(parse_directive(&inner).map_err(|m| err(i, m))?);
                i = close + 1;
            } else {
                items.push(ScriptItem::Key(Key::char(c)));
                i += 1;
            }
        }
    }
    Ok(items)
}

fn parse_directive(inner: &str) -> Result<ScriptItem, String> {
    match inner {
        "dump" => return Ok(ScriptItem::Dump),
        "tick" => return Ok(ScriptItem::Tick(1)),
        _ => {}
    }
    if let Some(n) = inner.strip_prefix("tick:") {
        let digits = n.trim();
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(format!("<tick:{n}>: N must be a whole number"));
        }
        return match digits.parse::<u64>() {
            Ok(v) if v <= MAX_TICKS as u64 => Ok(ScriptItem::Tick(v as u32)),
            _ => Err(format!("<tick:{n}>: N is too large (at most {MAX_TICKS} ticks at once)")),
        };
    }
    if let Some(size) = inner.strip_prefix("resize:") {
        let (w, h) = parse_size(size).map_err(|e| format!("<resize:{size}>: {e}"))?;
        return Ok(ScriptItem::Resize(w, h));
    }
    if let Some(at) = inner.strip_prefix("click:") {
        let cell = |v: &str| v.trim().parse::<u16>().ok().filter(|n| *n < 1000);
        return match at.split_once(',').map(|(c, r)| (cell(c), cell(r))) {
            Some((Some(c), Some(r))) => Ok(ScriptItem::Click(c, r)),
            _ => Err(format!("<click:{at}>: expected <click:COL,ROW>, each a whole number below 1000")),
        };
    }
    match inner {
        "wheel:up" => return Ok(ScriptItem::Wheel(1)),
        "wheel:down" => return Ok(ScriptItem::Wheel(-1)),
        w if w.starts_with("wheel:") => return Err(format!("<{w}>: expected <wheel:up> or <wheel:down>")),
        _ => {}
    }
    parse_bracketed(inner).map(ScriptItem::Key).map_err(|e| e.0)
}

/// Parses `COLSxROWS` (e.g. `100x30`), each between 1 and 1000.
pub fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or("expected COLSxROWS, e.g. 100x30")?;
    let side = |v: &str, what: &str| -> Result<u16, String> {
        let v = v.trim();
        if v.is_empty() || !v.bytes().all(|b| b.is_ascii_digit()) {
            return Err(format!("{what} must be a whole number"));
        }
        match v.parse::<u64>() {
            Ok(n @ 1..=1000) => Ok(n as u16),
            Ok(0) => Err(format!("{what} must be at least 1")),
            _ => Err(format!("{what} {v} is too large (at most 1000)")),
        }
    };
    Ok((side(w, "COLS")?, side(h, "ROWS")?))
}

/// Prints a script so that [`parse_script`] reads it back as the same items.
pub fn format_script(items: &[ScriptItem]) -> String {
    let mut out: String = items.iter().map(|i| i.to_string()).collect();
    // A line that starts (after blanks) with `#` would read back as a comment: spell the first
    // key in brackets (`<#>`, `<\u{2003}>`) when it is `#` or a blank.
    if let Some(ScriptItem::Key(k)) = items.first()
        && out.trim_start().starts_with('#')
        && let KeyCode::Char(c) = k.code
    {
        out.replace_range(..c.len_utf8(), &format!("<{c}>"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip() {
        for s in [
            "a",
            "A",
            ":",
            "<Left>",
            "<S-Up>",
            "<C-c>",
            "<Esc>",
            "<Enter>",
            "<Space>",
            "<Tab>",
            "<BackTab>",
            "<A-x>",
            "<F5>",
            "<lt>",
            "<C-minus>",
            ">",
            "-",
            "<C-A-Del>",
        ] {
            let k: Key = s.parse().unwrap();
            assert_eq!(k.to_string().parse::<Key>().unwrap(), k, "{s} → {k}");
        }
        assert_eq!("<S-a>".parse::<Key>().unwrap(), Key::char('A'));
        assert_eq!("<S-Tab>".parse::<Key>().unwrap(), Key::plain(KeyCode::BackTab));
        assert_eq!(Key::char(' ').to_string(), "<Space>");
        assert_eq!(Key::char('<').to_string(), "<lt>");
        // Control characters and bidi overrides never appear raw in a script.
        for c in ['\u{1b}', '\u{7}', '\u{9b}', '\u{202e}', '\u{2066}'] {
            let k = Key::char(c);
            let shown = k.to_string();
            assert!(crate::safe::is_terminal_safe(&shown) && shown.starts_with("<U+"), "{shown:?}");
            assert_eq!(shown.parse::<Key>().unwrap(), k);
        }
    }

    #[test]
    fn bad_keys_say_why() {
        assert_eq!("<Foo>".parse::<Key>().unwrap_err().0, "unknown key <Foo>");
        assert!("ab".parse::<Key>().is_err());
    }

    #[test]
    fn scripts_parse_with_positions() {
        let items = parse_script(
            "# comment\n:ray 0,0,5 0,0,-1<Enter><dump>\n<tick:3><resize:80x24>a<click:4,7><wheel:up><wheel:down>",
        )
        .unwrap();
        assert_eq!(items[0], ScriptItem::Key(Key::char(':')));
        assert_eq!(items[4], ScriptItem::Key(Key::char(' ')));
        assert!(items.contains(&ScriptItem::Dump));
        assert!(items.contains(&ScriptItem::Tick(3)));
        assert!(items.contains(&ScriptItem::Resize(80, 24)));
        assert_eq!(
            format_script(&items),
            ":ray<Space>0,0,5<Space>0,0,-1<Enter><dump><tick:3><resize:80x24>a<click:4,7><wheel:up><wheel:down>"
        );
        assert_eq!(items[items.len() - 3], ScriptItem::Click(4, 7));
        for bad in ["<click:4>", "<click:a,1>", "<click:1000,1>", "<wheel:left>"] {
            assert!(parse_script(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_script(&format_script(&items)).unwrap(), items);
        let e = parse_script("ab\ncd<Nope>").unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        assert_eq!(e.to_string(), "2:3: unknown key <Nope>");
        let e = parse_script("x<tick").unwrap_err();
        assert_eq!((e.line, e.column), (1, 2));
        assert!(parse_script("<resize:0x5>").is_err());
        // A leading `#` key (or a blank before one) must not print as a comment line.
        for text in ["<#>", "<#>a#", "\u{2003}<#>", "\u{3000}\u{2003}<#>"] {
            let items = parse_script(text).unwrap();
            assert!(!items.is_empty(), "{text:?}");
            assert_eq!(parse_script(&format_script(&items)).unwrap(), items, "{text:?}");
        }
        assert!(parse_script("<tick:9999999>").is_err());
    }
}
