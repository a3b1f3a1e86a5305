//! Students act: questions on the walkthrough's pages, answered before the page shows its
//! result. Two modes share them. In **practice** the student does the elimination — picks
//! each pivot row, types each multiplier, back-substitutes, calls the verdict — and may try
//! again after a wrong answer (which is explained) or reveal it; in **predict** the student
//! says each page's result before it is shown (the pivot, the next matrix entry, each
//! unknown, hit or miss), once, and sees a score at the end. Either can undo.
//!
//! The questions are data built beside the pages (see `pages::questions`); judging an answer
//! is a pure function of the question and the text typed, so it is tested without a screen.

use super::exact::Q;
use super::text::{self, NumFmt};
use super::{Block, Num};
use crate::geom::parse::parse_number;

/// Which questions are asked, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuizMode {
    /// The student does each operation; wrong answers are explained and may be tried again.
    Practice,
    /// The student predicts each page's result, once; then the page shows it.
    Predict,
}

impl QuizMode {
    /// The mode's name as the panel and the commands say it.
    pub fn name(self) -> &'static str {
        match self {
            QuizMode::Practice => "Practice",
            QuizMode::Predict => "Predict",
        }
    }
}

const ROWS: [&str; 3] = ["R1", "R2", "R3"];
const VARS: [&str; 3] = ["β", "γ", "t"];

/// What a question asks for. Rows are named by their labels (0 = R1, the x equation), as on
/// the pages.
#[derive(Debug, Clone, PartialEq)]
pub enum Ask {
    /// The row that holds the pivot of column `col`: `label`, among `candidates` (label and
    /// entry of each row at or below the diagonal, top to bottom).
    Pivot { col: usize, label: usize, candidates: Vec<(usize, Num)> },
    /// The multiplier m of `R_target ← R_target − m·R_pivot`, which clears `entry` using
    /// `pivot_value`.
    Multiplier { col: usize, target: usize, pivot: usize, entry: Num, pivot_value: Num, m: Num },
    /// Entry `col` (3 = the right-hand side) of row `row` after `R_row ← R_row − m·R_pivot`:
    /// `old − m·pivot_entry = new`.
    Entry { row: usize, pivot: usize, col: usize, old: Num, m: Num, pivot_entry: Num, new: Num },
    /// Unknown `var` (0 = β, 1 = γ, 2 = t) by back substitution: `numerator / pivot`.
    Unknown { var: usize, numerator: Num, pivot: Num, value: Num },
    /// Hit or miss, and why.
    Verdict { hit: bool, why: String },
    /// A determinant of Cramer's rule (`det A`, `det A_β`, …).
    Determinant { name: String, value: Num },
    /// On a miss, the condition that fails first (in the order β, γ, β + γ, t): its key
    /// (`b`, `g`, `s` or `t`) and why.
    Failing { key: char, inequality: &'static str, why: String },
}

/// One question on one page.
#[derive(Debug, Clone, PartialEq)]
pub struct Question {
    /// The page it is asked on.
    pub page: usize,
    /// What it asks.
    pub ask: Ask,
    /// The page's blocks (by index) hidden until it is answered.
    pub hide: Vec<usize>,
    /// Blocks shown in their place while it is open (e.g. the matrix the student works on).
    pub context: Vec<Block>,
}

/// An answer judged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Judgement {
    /// The answer is right.
    pub right: bool,
    /// The answer could not be read at all (it is not counted as a try).
    pub unreadable: bool,
    /// What to tell the student.
    pub text: String,
}

impl Judgement {
    fn right(text: String) -> Judgement {
        Judgement { right: true, unreadable: false, text }
    }

    fn wrong(text: String) -> Judgement {
        Judgement { right: false, unreadable: false, text }
    }

    fn unreadable(text: &str) -> Judgement {
        Judgement { right: false, unreadable: true, text: text.to_string() }
    }
}

impl Ask {
    /// The question as asked.
    pub fn prompt(&self, f: NumFmt) -> String {
        match self {
            Ask::Pivot { col, candidates, .. } => {
                let rows: Vec<&str> = candidates.iter().map(|(l, _)| ROWS[*l]).collect();
                format!(
                    "Which row holds the pivot of column {}? ({}; type its number. Partial pivoting takes the largest |entry|; a tie goes to the upper row, as LAPACK does.)",
                    col + 1,
                    rows.join(", ")
                )
            }
            Ask::Multiplier { col, target, pivot, .. } => format!(
                "R{t} ← R{t} − m·R{p} clears column {c} of R{t}. m = ? (a fraction like -1/2 or a decimal)",
                t = target + 1,
                p = pivot + 1,
                c = col + 1
            ),
            Ask::Entry { row, pivot, col, m, .. } => format!(
                "After R{r} ← R{r} − {}·R{p}, what is {} of R{r}?",
                text::num_factor(*m, f),
                entry_name(*col),
                r = row + 1,
                p = pivot + 1
            ),
            Ask::Unknown { var, .. } => format!("{} = ?", VARS[*var]),
            Ask::Verdict { .. } => "Hit or miss? (h / m)".into(),
            Ask::Determinant { name, .. } => format!("{name} = ? (expand along the first row: + − + signs)"),
            Ask::Failing { .. } => {
                "It is a miss: which condition fails first? (b: β ≥ 0, g: γ ≥ 0, s: β + γ ≤ 1, t: t ≥ 0)"
                    .into()
            }
        }
    }

    /// The answer, as shown when it is revealed.
    pub fn answer(&self, f: NumFmt) -> String {
        match self {
            Ask::Pivot { label, .. } => ROWS[*label].to_string(),
            Ask::Multiplier { m, .. } => format!("m = {}", text::num(*m, f)),
            Ask::Entry { new, .. } => text::num(*new, f),
            Ask::Unknown { var, value, .. } => format!("{} = {}", VARS[*var], text::num(*value, f)),
            Ask::Verdict { hit, .. } => if *hit { "hit" } else { "miss" }.to_string(),
            Ask::Determinant { name, value } => format!("{name} = {}", text::num(*value, f)),
            Ask::Failing { inequality, .. } => inequality.to_string(),
        }
    }

    /// A one-key answer (a row number, h or m) is complete as soon as it is typed.
    pub fn one_key(&self) -> bool {
        matches!(self, Ask::Pivot { .. } | Ask::Verdict { .. } | Ask::Failing { .. })
    }

    /// Judges `typed`; wrong answers say what is wrong with them.
    pub fn judge(&self, typed: &str, f: NumFmt) -> Judgement {
        let typed = typed.trim();
        if typed.is_empty() {
            return Judgement::unreadable("Type an answer first (Enter checks it, ? reveals it).");
        }
        match self {
            Ask::Pivot { col, label, candidates } => judge_pivot(*col, *label, candidates, typed, f),
            Ask::Multiplier { col, target, pivot, entry, pivot_value, m } => {
                let Some(x) = read(typed) else { return not_a_number() };
                if agrees(typed, *m) {
                    return Judgement::right(format!(
                        "Right: m = {} / {} = {}.",
                        text::fraction_factor(*entry, f),
                        text::num_factor(*pivot_value, f),
                        text::num(*m, f)
                    ));
                }
                let n = |v: f64| text::num(Num::approx(v), f);
                let (t, p, c) = (target + 1, pivot + 1, col + 1);
                if m.f != 0.0 && close(x, -m.f) {
                    return Judgement::wrong(format!(
                        "The sign: R{t} ← R{t} − m·R{p} subtracts m times the pivot row, so m = entry / pivot with both signs as they are. With m = {typed} the entry would become {} − {}·{} = {}: doubled, not cleared.",
                        text::num(*entry, f),
                        text::num_factor(-*m, f),
                        text::num_factor(*pivot_value, f),
                        text::num(Num::new(2.0 * entry.f, entry.q.and_then(|q| q.checked_add(q))), f)
                    ));
                }
                if entry.f != 0.0 && close(x, pivot_value.f / entry.f) {
                    return Judgement::wrong(
                        "Upside down: m is the entry to clear divided by the pivot, not the pivot divided by the entry.".into(),
                    );
                }
                Judgement::wrong(format!(
                    "With m = {typed}, column {c} of R{t} becomes {} − {}·{} = {}, not 0: m must be the entry to clear divided by the pivot.",
                    text::num(*entry, f),
                    text::num_factor(Num::approx(x), f),
                    text::num_factor(*pivot_value, f),
                    n(entry.f - x * pivot_value.f)
                ))
            }
            Ask::Entry { row, pivot, col, old, m, pivot_entry, new } => {
                let Some(x) = read(typed) else { return not_a_number() };
                let how = format!(
                    "{} − {}·{} = {}",
                    text::num(*old, f),
                    text::num_factor(*m, f),
                    text::num_factor(*pivot_entry, f),
                    text::num(*new, f)
                );
                if agrees(typed, *new) {
                    return Judgement::right(format!("Right: {how}."));
                }
                let what = format!("{} of R{}", entry_name(*col), row + 1);
                let plus = old.f + m.f * pivot_entry.f;
                let text = if close(x, plus) && !close(plus, new.f) {
                    format!("The sign: the row loses m times R{}'s entry, so {what} is {how}.", pivot + 1)
                } else if close(x, old.f) && !close(old.f, new.f) {
                    format!(
                        "That is {what} before the step; it changes by −m times R{}'s entry: {how}.",
                        pivot + 1
                    )
                } else {
                    format!("{what} is {how}.")
                };
                Judgement::wrong(text)
            }
            Ask::Unknown { var, numerator, pivot, value } => {
                let Some(x) = read(typed) else { return not_a_number() };
                let how = format!(
                    "{} = {} / {} = {}",
                    VARS[*var],
                    text::fraction_factor(*numerator, f),
                    text::num_factor(*pivot, f),
                    text::num(*value, f)
                );
                if agrees(typed, *value) {
                    return Judgement::right(format!("Right: {how}."));
                }
                let text = if value.f != 0.0 && close(x, -value.f) {
                    "The sign is wrong: move the known terms to the right (their signs flip), then divide by the pivot, sign included.".to_string()
                } else {
                    format!(
                        "Not {typed}: put the unknowns already found into the row, move them to the right and divide by the pivot. ({how})"
                    )
                };
                Judgement::wrong(text)
            }
            Ask::Determinant { name, value } => {
                let Some(x) = read(typed) else { return not_a_number() };
                if agrees(typed, *value) {
                    return Judgement::right(format!("Right: {name} = {}.", text::num(*value, f)));
                }
                Judgement::wrong(if value.f != 0.0 && close(x, -value.f) {
                    "The sign: check the cofactor signs (+ − + along the first row) and the sign of each 2×2 determinant (ad − bc).".to_string()
                } else {
                    format!(
                        "Not {typed}: each entry of the first row times the 2×2 determinant left when its row and column are struck out, with signs + − +."
                    )
                })
            }
            Ask::Failing { key, inequality, why } => {
                let Some(c) =
                    typed.chars().next().map(|c| c.to_ascii_lowercase()).filter(|c| "bgst".contains(*c))
                else {
                    return Judgement::unreadable("Type b (β ≥ 0), g (γ ≥ 0), s (β + γ ≤ 1) or t (t ≥ 0).");
                };
                if c == *key {
                    Judgement::right(format!("Right: {inequality}: {why}."))
                } else {
                    let named = match c {
                        'b' => "β ≥ 0",
                        'g' => "γ ≥ 0",
                        's' => "β + γ ≤ 1",
                        _ => "t ≥ 0",
                    };
                    Judgement::wrong(format!(
                        "{named} is not the first to fail: it is {inequality} ({why}); the conditions are checked in the order β, γ, β + γ, t."
                    ))
                }
            }
            Ask::Verdict { hit, why } => {
                let said = match typed.to_ascii_lowercase().as_str() {
                    "h" | "hit" => true,
                    "m" | "miss" => false,
                    _ => return Judgement::unreadable("Type h (hit) or m (miss)."),
                };
                let word = if *hit { "a hit" } else { "a miss" };
                if said == *hit {
                    Judgement::right(format!("Right: {word}. {why}"))
                } else {
                    Judgement::wrong(format!("It is {word}: {why}"))
                }
            }
        }
    }
}

/// `column j` of a row, or its right-hand side `b`.
fn entry_name(col: usize) -> String {
    if col == 3 { "the right-hand side b".into() } else { format!("column {}", col + 1) }
}

fn not_a_number() -> Judgement {
    Judgement::unreadable("Type a number: an integer, a decimal (0.25) or a fraction (-1/2).")
}

fn judge_pivot(col: usize, label: usize, candidates: &[(usize, Num)], typed: &str, f: NumFmt) -> Judgement {
    let digits = typed.trim_start_matches(['r', 'R']);
    let Some(chosen) = digits.parse::<usize>().ok().filter(|n| (1..=3).contains(n)).map(|n| n - 1) else {
        return Judgement::unreadable("Type the row's number: 1, 2 or 3 (for R1, R2, R3).");
    };
    let mag = |v: Num| if v.f < 0.0 { -v } else { v };
    let best = candidates.iter().find(|(l, _)| *l == label).map(|(_, v)| *v).unwrap_or(Num::approx(0.0));
    let list: Vec<String> = candidates
        .iter()
        .map(|(l, v)| format!("|{}| = {} in {}", text::num(*v, f), text::num(mag(*v), f), ROWS[*l]))
        .collect();
    if chosen == label {
        return Judgement::right(format!("Right: {}; the largest is in {}.", list.join(", "), ROWS[label]));
    }
    let Some((_, v)) = candidates.iter().find(|(l, _)| *l == chosen) else {
        let rows: Vec<&str> = candidates.iter().map(|(l, _)| ROWS[*l]).collect();
        return Judgement::wrong(format!(
            "{} already holds the pivot of an earlier column; the pivot of column {} comes from the rows at or below the diagonal: {}.",
            ROWS[chosen],
            col + 1,
            rows.join(", ")
        ));
    };
    if v.f.abs() == best.f.abs() {
        return Judgement::wrong(format!(
            "{} ties with the row above it at |{}| = {}: a tie goes to the upper row, as LAPACK's pivot search does.",
            ROWS[chosen],
            text::num(*v, f),
            text::num(mag(*v), f)
        ));
    }
    let largest_signed = candidates.iter().all(|(_, o)| o.f <= v.f);
    let signed = if largest_signed && v.f.abs() < best.f.abs() {
        " Signs do not count: it is the magnitude that keeps the multipliers at most 1."
    } else {
        ""
    };
    Judgement::wrong(format!(
        "|{}| = {} in {} is not the largest magnitude at or below the diagonal of column {}.{signed}",
        text::num(*v, f),
        text::num(mag(*v), f),
        ROWS[chosen],
        col + 1
    ))
}

/// The value typed, as an f64.
fn read(typed: &str) -> Option<f64> {
    parse_number(typed)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Whether `typed` is `expected`: exactly (a fraction equal to the exact value, or a value
/// within 1e-9 of the f64), or as a decimal rounded to the places typed with at least three
/// significant digits (0.333 for 1/3; 0.3 is too rough).
pub fn agrees(typed: &str, expected: Num) -> bool {
    if let (Some(q), Some(t)) = (expected.q, Q::parse(typed))
        && q == t
    {
        return true;
    }
    let Some(x) = read(typed) else { return false };
    if close(x, expected.f) {
        return true;
    }
    let t = typed.trim().trim_start_matches(['-', '+']);
    if t.contains(['/', 'e', 'E']) {
        return false;
    }
    let places = t.split_once('.').map(|(_, frac)| frac.len()).unwrap_or(0);
    let significant = t.trim_start_matches(['0', '.']).chars().filter(char::is_ascii_digit).count();
    significant >= 3 && (x - expected.f).abs() <= 0.5 * 10f64.powi(-(places as i32)) * (1.0 + 1e-9)
}

/// How one question went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    /// The question (its index in the walkthrough's list).
    pub question: usize,
    /// Wrong tries before it was settled.
    pub wrong: u32,
    /// It was revealed, not answered.
    pub revealed: bool,
    /// The last answer was right.
    pub right: bool,
    /// What the student was told.
    pub text: String,
}

/// A quiz in progress over the walkthrough's questions.
#[derive(Debug, Clone, PartialEq)]
pub struct Quiz {
    /// Practice or predict.
    pub mode: QuizMode,
    /// The answer being typed.
    pub input: String,
    /// The questions settled, in the order they were.
    pub done: Vec<Outcome>,
    /// Wrong tries on the open question, and what the last one was told.
    pub tries: Option<(u32, String)>,
    /// The system the answers are about (`[A | b]`, and Cramer's rule or not), so a new ray
    /// or method starts afresh.
    pub system: Option<([[f64; 4]; 3], bool)>,
}

impl Quiz {
    /// A fresh quiz.
    pub fn new(mode: QuizMode) -> Quiz {
        Quiz { mode, input: String::new(), done: Vec::new(), tries: None, system: None }
    }

    /// Whether question `q` is settled.
    pub fn settled(&self, q: usize) -> Option<&Outcome> {
        self.done.iter().find(|o| o.question == q)
    }

    /// Forgets every answer (a new system, or the method changed).
    pub fn restart(&mut self) {
        self.done.clear();
        self.tries = None;
        self.input.clear();
    }

    /// Takes an answer to question `q`: settles it when right (or, in predict mode, always)
    /// and returns the judgement.
    pub fn answer(&mut self, q: usize, ask: &Ask, f: NumFmt) -> Judgement {
        let typed = std::mem::take(&mut self.input);
        let j = ask.judge(&typed, f);
        if j.unreadable {
            self.input = if ask.one_key() { String::new() } else { typed };
            return j;
        }
        let wrong = self.tries.as_ref().map(|t| t.0).unwrap_or(0);
        if j.right || self.mode == QuizMode::Predict {
            let text = if j.right { j.text.clone() } else { format!("{} (You said {typed}.)", j.text) };
            self.done.push(Outcome {
                question: q,
                wrong: wrong + u32::from(!j.right),
                revealed: false,
                right: j.right,
                text,
            });
            self.tries = None;
        } else {
            self.tries = Some((wrong + 1, j.text.clone()));
        }
        j
    }

    /// Shows question `q`'s answer (counted as revealed).
    pub fn reveal(&mut self, q: usize, ask: &Ask, f: NumFmt) {
        let wrong = self.tries.take().map(|t| t.0).unwrap_or(0);
        self.input.clear();
        let text = match ask {
            Ask::Verdict { why, .. } => format!("Revealed: {}. {why}", ask.answer(f)),
            _ => format!("Revealed: {}.", ask.answer(f)),
        };
        self.done.push(Outcome { question: q, wrong, revealed: true, right: false, text });
    }

    /// Takes back the last settled question; returns it.
    pub fn undo(&mut self) -> Option<usize> {
        self.tries = None;
        self.input.clear();
        self.done.pop().map(|o| o.question)
    }

    /// The score so far: "3 of 9 answered · 2 right first time · 1 wrong try · 0 revealed".
    pub fn score(&self, total: usize) -> String {
        let first = self.done.iter().filter(|o| o.right && o.wrong == 0 && !o.revealed).count();
        let wrong: u32 =
            self.done.iter().map(|o| o.wrong).sum::<u32>() + self.tries.as_ref().map(|t| t.0).unwrap_or(0);
        let revealed = self.done.iter().filter(|o| o.revealed).count();
        match self.mode {
            QuizMode::Predict if self.done.len() == total => {
                format!("Predict done: {first} of {total} right")
            }
            QuizMode::Predict => format!("Predict: {} of {total} answered, {first} right", self.done.len()),
            QuizMode::Practice => format!(
                "Practice{}: {} of {total} · {first} right first time · {wrong} wrong · {revealed} revealed",
                if self.done.len() == total { " done" } else { "" },
                self.done.len(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i128, d: i128) -> Num {
        Num::new(n as f64 / d as f64, Q::new(n, d))
    }

    const F: NumFmt = NumFmt { exact: true, decimals: 4 };

    #[test]
    fn answers_agree_exactly_or_to_the_places_typed() {
        let third = q(1, 3);
        assert!(agrees("1/3", third));
        assert!(agrees("2/6", third));
        assert!(agrees("0.333", third));
        assert!(agrees("0.3333333", third));
        assert!(!agrees("0.33", third), "two significant digits are too rough");
        assert!(!agrees("0.334", third));
        assert!(!agrees("-1/3", third));
        assert!(agrees("-0.5", q(-1, 2)));
        assert!(agrees("-1/2", q(-1, 2)));
        assert!(agrees("0", q(0, 1)));
        assert!(!agrees("x", q(0, 1)));
        // Without a fraction, the f64 decides.
        assert!(agrees("0.1", Num::approx(0.1)));
        assert!(agrees("1.41421", Num::approx(2f64.sqrt())));
        assert!(agrees("2.71", Num::approx(2.7132)));
        assert!(!agrees("2.72", Num::approx(2.7132)));
    }

    #[test]
    fn a_wrong_multiplier_says_what_is_wrong_with_it() {
        let ask = Ask::Multiplier {
            col: 0,
            target: 1,
            pivot: 0,
            entry: q(2, 1),
            pivot_value: q(-4, 1),
            m: q(-1, 2),
        };
        assert!(ask.judge("-1/2", F).right);
        assert!(ask.judge("-0.5", F).right);
        let sign = ask.judge("1/2", F);
        assert!(!sign.right && sign.text.starts_with("The sign"), "{}", sign.text);
        let upside = ask.judge("-2", F);
        assert!(!upside.right && upside.text.starts_with("Upside down"), "{}", upside.text);
        let other = ask.judge("3", F);
        assert!(!other.right && other.text.contains("2 − 3·(-4) = 14, not 0"), "{}", other.text);
        assert!(ask.judge("abc", F).unreadable);
    }

    #[test]
    fn a_wrong_pivot_states_the_rule_it_breaks() {
        let ask =
            Ask::Pivot { col: 0, label: 2, candidates: vec![(0, q(2, 1)), (1, q(1, 1)), (2, q(-4, 1))] };
        assert!(ask.judge("3", F).right);
        assert!(ask.judge("R3", F).right);
        let signs = ask.judge("1", F);
        assert!(!signs.right && signs.text.contains("Signs do not count"), "{}", signs.text);
        let smaller = ask.judge("2", F);
        assert!(!smaller.right && !smaller.text.contains("Signs"), "{}", smaller.text);
        assert!(ask.judge("4", F).unreadable);
        let tie = Ask::Pivot { col: 1, label: 1, candidates: vec![(1, q(-3, 1)), (2, q(3, 1))] };
        let t = tie.judge("3", F);
        assert!(!t.right && t.text.contains("tie goes to the upper row"), "{}", t.text);
        let used = tie.judge("1", F);
        assert!(!used.right && used.text.contains("already holds the pivot"), "{}", used.text);
    }

    #[test]
    fn practice_retries_and_predict_settles_at_once() {
        let ask = Ask::Unknown { var: 2, numerator: q(-4, 1), pivot: q(-2, 1), value: q(2, 1) };
        let mut p = Quiz::new(QuizMode::Practice);
        p.input = "-2".into();
        let j = p.answer(0, &ask, F);
        assert!(!j.right && j.text.starts_with("The sign"));
        assert!(p.settled(0).is_none(), "practice lets the student try again");
        p.input = "2".into();
        assert!(p.answer(0, &ask, F).right);
        assert_eq!(p.settled(0).map(|o| o.wrong), Some(1));
        assert_eq!(p.score(2), "Practice: 1 of 2 · 0 right first time · 1 wrong · 0 revealed");
        assert_eq!(p.undo(), Some(0));
        assert!(p.settled(0).is_none());

        let mut r = Quiz::new(QuizMode::Predict);
        r.input = "3".into();
        assert!(!r.answer(0, &ask, F).right);
        assert!(r.settled(0).is_some_and(|o| !o.right), "predict settles a wrong answer too");
        assert_eq!(r.score(1), "Predict done: 0 of 1 right");
    }

    #[test]
    fn the_failing_condition_is_one_key() {
        let ask =
            Ask::Failing { key: 'g', inequality: "γ < 0", why: "the ray passes outside edge ab".into() };
        assert!(ask.one_key());
        assert!(ask.judge("g", F).right);
        let wrong = ask.judge("b", F);
        assert!(
            !wrong.right && wrong.text.contains("β ≥ 0 is not the first to fail: it is γ < 0"),
            "{}",
            wrong.text
        );
        assert!(ask.judge("x", F).unreadable);
    }

    #[test]
    fn a_determinant_names_a_sign_slip() {
        let ask = Ask::Determinant { name: "det A_γ".into(), value: q(-20, 1) };
        assert!(ask.judge("-20", F).right);
        assert!(ask.judge("20", F).text.starts_with("The sign"));
        assert!(ask.judge("16", F).text.starts_with("Not 16"));
        assert_eq!(ask.answer(F), "det A_γ = -20");
    }

    #[test]
    fn an_entry_names_the_sign_slip_and_the_untouched_value() {
        // R2 ← R2 − (1/2)·R1 with b: old 1, pivot row's b 4: new 1 − 2 = −1.
        let ask = Ask::Entry {
            row: 1,
            pivot: 0,
            col: 3,
            old: q(1, 1),
            m: q(1, 2),
            pivot_entry: q(4, 1),
            new: q(-1, 1),
        };
        assert!(ask.judge("-1", F).right);
        assert!(ask.judge("3", F).text.starts_with("The sign"));
        assert!(ask.judge("1", F).text.contains("before the step"));
        assert_eq!(ask.prompt(F), "After R2 ← R2 − (1/2)·R1, what is the right-hand side b of R2?");
    }
}
