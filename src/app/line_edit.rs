//! The `:` command line's editor: its text, a cursor (in characters) and the history of
//! commands run.

/// The most commands the history keeps.
const HISTORY_MAX: usize = 200;

/// A one-line editor with history.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LineEdit {
    /// The text typed after ':'.
    pub text: String,
    /// Cursor position in characters, `0..=len`.
    pub cursor: usize,
    /// Commands run, oldest first.
    pub history: Vec<String>,
    /// Position while browsing the history.
    recalled: Option<usize>,
    /// The completions Tab cycles through, while the text is what the last Tab left.
    completion: Option<Completion>,
}

/// A Tab completion in progress.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Completion {
    /// The text before the word completed.
    base: String,
    candidates: Vec<String>,
    /// The candidate shown; `None` while the text shows only what they all begin with.
    index: Option<usize>,
    /// The text the last Tab left (another edit ends the cycle).
    shown: String,
}

impl LineEdit {
    /// Starts a new line (the history stays).
    pub fn open(&mut self) {
        self.text.clear();
        self.cursor = 0;
        self.recalled = None;
        self.completion = None;
    }

    /// Tab (`step` 1) or Shift-Tab (−1) at the end of the line: completes the word being typed
    /// from `candidates(text)`, which gives the words that may stand there and where that
    /// word starts (a byte index). One candidate is taken with a space after it; several
    /// are gone through one per press. Returns how many there are.
    pub fn complete(&mut self, step: i32, candidates: impl Fn(&str) -> (usize, Vec<String>)) -> usize {
        if let Some(c) = &mut self.completion
            && c.shown == self.text
            && c.candidates.len() > 1
        {
            let n = c.candidates.len();
            let i = match c.index {
                Some(i) => (i as i64 + step as i64).rem_euclid(n as i64) as usize,
                None if step < 0 => n - 1,
                None => 0,
            };
            c.index = Some(i);
            self.text = format!("{}{}", c.base, c.candidates[i]);
            c.shown = self.text.clone();
            self.cursor = self.len();
            return n;
        }
        let (start, found) = candidates(&self.text);
        let base = self.text[..start.min(self.text.len())].to_string();
        match found.len() {
            0 => self.completion = None,
            1 => {
                self.text = format!("{base}{} ", found[0]);
                self.completion = None;
            }
            _ => {
                // First what they all begin with; the next Tab goes through them.
                let typed = self.text.len() - base.len();
                let common = found.iter().skip(1).fold(found[0].as_str(), |p, c| {
                    let n = p.char_indices().zip(c.chars()).take_while(|((_, a), b)| a == b).count();
                    &p[..p.char_indices().nth(n).map_or(p.len(), |(i, _)| i)]
                });
                let index = if common.len() > typed {
                    self.text = format!("{base}{common}");
                    None
                } else {
                    let i = if step < 0 { found.len() - 1 } else { 0 };
                    self.text = format!("{base}{}", found[i]);
                    Some(i)
                };
                self.completion =
                    Some(Completion { base, candidates: found.clone(), index, shown: self.text.clone() });
            }
        }
        self.cursor = self.len();
        found.len()
    }

    fn byte_at(&self, chars: usize) -> usize {
        self.text.char_indices().nth(chars).map(|(i, _)| i).unwrap_or(self.text.len())
    }

    fn len(&self) -> usize {
        self.text.chars().count()
    }

    /// Types `c` at the cursor.
    pub fn insert(&mut self, c: char) {
        let at = self.byte_at(self.cursor);
        self.text.insert(at, c);
        self.cursor += 1;
    }

    /// Deletes the character before the cursor.
    pub fn backspace(&mut self) {
        if self.cursor > 0 {
            let at = self.byte_at(self.cursor - 1);
            self.text.remove(at);
            self.cursor -= 1;
        }
    }

    /// Deletes the character at the cursor.
    pub fn delete(&mut self) {
        if self.cursor < self.len() {
            let at = self.byte_at(self.cursor);
            self.text.remove(at);
        }
    }

    /// Moves the cursor by `d` characters (clamped to the text).
    pub fn move_by(&mut self, d: i32) {
        self.cursor = (self.cursor as i64 + d as i64).clamp(0, self.len() as i64) as usize;
    }

    /// Moves the cursor to the start (false) or the end (true).
    pub fn home_end(&mut self, end: bool) {
        self.cursor = if end { self.len() } else { 0 };
    }

    /// Recalls an older (`d` < 0) or newer command; past the newest, an empty line.
    pub fn recall(&mut self, d: i32) {
        if self.history.is_empty() {
            return;
        }
        let n = self.history.len() as i64;
        let pos = match self.recalled {
            None if d < 0 => Some(n - 1),
            None => None,
            Some(p) => {
                let q = p as i64 + d as i64;
                if q >= n { None } else { Some(q.max(0)) }
            }
        };
        self.recalled = pos.map(|p| p as usize);
        self.text = self.recalled.map(|p| self.history[p].clone()).unwrap_or_default();
        self.cursor = self.len();
    }

    /// Takes the line to run it, remembering it in the history (once, if not blank).
    pub fn submit(&mut self) -> String {
        let text = std::mem::take(&mut self.text);
        self.cursor = 0;
        self.recalled = None;
        if !text.trim().is_empty() && self.history.last() != Some(&text) {
            self.history.push(text.clone());
            if self.history.len() > HISTORY_MAX {
                self.history.remove(0);
            }
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_and_history() {
        let mut l = LineEdit::default();
        for c in "rya 1".chars() {
            l.insert(c);
        }
        l.home_end(false);
        l.move_by(2);
        l.backspace();
        l.insert('a');
        l.move_by(1);
        l.backspace();
        l.insert('y');
        assert_eq!((l.text.as_str(), l.cursor), ("ray 1", 3));
        l.delete();
        assert_eq!(l.text, "ray1");
        assert_eq!(l.submit(), "ray1");
        l.open();
        l.insert('x');
        assert_eq!(l.submit(), "x");
        l.open();
        l.recall(-1);
        assert_eq!(l.text, "x");
        l.recall(-1);
        assert_eq!(l.text, "ray1");
        l.recall(-1);
        assert_eq!(l.text, "ray1", "the oldest stays");
        l.recall(1);
        l.recall(1);
        assert_eq!(l.text, "", "past the newest: an empty line");
        l.submit();
        assert_eq!(l.history, vec!["ray1", "x"], "a blank line is not remembered");
    }

    #[test]
    fn tab_takes_one_candidate_and_cycles_through_several() {
        let cands = |t: &str| {
            let start = t.rfind(' ').map_or(0, |i| i + 1);
            let all = ["collapse", "color", "colour"];
            (start, all.iter().filter(|c| c.starts_with(&t[start..])).map(|c| c.to_string()).collect())
        };
        let mut l = LineEdit::default();
        "co".chars().for_each(|c| l.insert(c));
        assert_eq!(l.complete(1, cands), 3);
        assert_eq!(l.text, "col", "first what they share");
        l.complete(1, cands);
        assert_eq!(l.text, "collapse");
        l.complete(1, cands);
        assert_eq!(l.text, "color");
        l.complete(-1, cands);
        assert_eq!(l.text, "collapse");
        l.insert('x');
        assert_eq!(l.complete(1, cands), 0, "an edit ends the cycle");
        let mut l = LineEdit::default();
        "colou".chars().for_each(|c| l.insert(c));
        assert_eq!(l.complete(1, cands), 1);
        assert_eq!((l.text.as_str(), l.cursor), ("colour ", 7));
    }
}
