//! The walkthrough: from "the ray and the triangle" to "β, γ, t and the verdict", one
//! operation at a time, tied to the real hit. Steps are data ([`Page`]s of [`Block`]s), so
//! the TUI, the Markdown and the LaTeX exports all show the same thing.
//!
//! Every number on a page is a [`Num`]: the f64 the solver computed and, when every input is
//! a small exact number and the exact replay takes the very same steps as the f64 elimination,
//! its exact fraction. Pages are built for one [`NumFmt`] (fractions or decimals, and the
//! decimal places) and rebuilt when it changes.

pub mod exact;
pub mod export;
pub mod figure;
pub mod handout;
mod pages;
pub mod quiz;
pub mod text;

use crate::geom::{Ray, Solution, Triangle};
use crate::render::Emphasis;
use crate::scene::Scene;
use crate::scene::bvh::Rules;
use exact::Q;
pub use pages::{Conventions, Cramer, conventions, cramer};
use quiz::{Question, Quiz, QuizMode};
pub use text::NumFmt;

/// A number shown two ways: its f64 value and, when the inputs are small exact numbers, the
/// exact fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num {
    /// The computed value.
    pub f: f64,
    /// The exact value, when known.
    pub q: Option<Q>,
}

impl Num {
    /// A value with its fraction, if known.
    pub fn new(f: f64, q: Option<Q>) -> Num {
        Num { f, q }
    }

    /// A value with no known fraction.
    pub fn approx(f: f64) -> Num {
        Num { f, q: None }
    }
}

impl std::ops::Neg for Num {
    type Output = Num;

    fn neg(self) -> Num {
        Num { f: -self.f, q: self.q.map(|q| -q) }
    }
}

/// How a matrix entry is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Nothing special.
    None,
    /// Changed by this step.
    Changed,
    /// The pivot.
    Pivot,
    /// Not filled in yet.
    Pending,
}

/// One piece of a page.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A sentence.
    Text(String),
    /// An equation: plain (Unicode) and LaTeX forms.
    Eq { plain: String, latex: String },
    /// A matrix with optional column labels and row labels, entries marked.
    Matrix {
        /// Column labels (e.g. a−b, a−c, d | b).
        cols: Vec<String>,
        /// Row labels (R1, R2, R3 by origin).
        rows: Vec<String>,
        /// Entries.
        cells: Vec<Vec<Num>>,
        /// Marks per entry.
        marks: Vec<Vec<Mark>>,
        /// Draw a bar before the last column (an augmented matrix).
        augmented: bool,
    },
    /// What now holds (an invariant of the elimination).
    Holds(String),
    /// One condition of the inside test.
    Check { label: String, value: Num, holds: bool, meaning: String },
    /// The verdict.
    Verdict { hit: bool, text: String },
    /// A diagram drawn in ASCII characters, one string a row (shown as it is, in a fixed-width
    /// font).
    Figure(Vec<String>),
}

impl Block {
    /// The kind of block as a word (`text`, `eq`, `matrix`, `holds`, `check`, `verdict`), for
    /// tests and tools that look at the page structure.
    pub fn kind(&self) -> &'static str {
        match self {
            Block::Text(_) => "text",
            Block::Eq { .. } => "eq",
            Block::Matrix { .. } => "matrix",
            Block::Holds(_) => "holds",
            Block::Check { .. } => "check",
            Block::Verdict { .. } => "verdict",
            Block::Figure(_) => "figure",
        }
    }

    /// The plain text of the block (equations in their plain form; matrices empty).
    pub fn plain(&self) -> String {
        match self {
            Block::Text(t) | Block::Holds(t) => t.clone(),
            Block::Eq { plain, .. } => plain.clone(),
            Block::Matrix { .. } => String::new(),
            Block::Check { label, meaning, .. } => format!("{label}: {meaning}"),
            Block::Verdict { text, .. } => text.clone(),
            Block::Figure(lines) => lines.join("\n"),
        }
    }
}

/// One step of the walkthrough.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// Short title.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
    /// What the viewport highlights.
    pub emphasis: Option<Emphasis>,
}

impl Page {
    /// All the page's text, blocks joined by newlines (for searching in tests).
    pub fn text(&self) -> String {
        let mut s = self.title.clone();
        for b in &self.blocks {
            s.push('\n');
            s.push_str(&b.plain());
        }
        s
    }

    /// The page's matrices.
    pub fn matrices(&self) -> impl Iterator<Item = &Block> {
        self.blocks.iter().filter(|b| matches!(b, Block::Matrix { .. }))
    }
}

/// The pages for one ray and triangle, and whether they show fractions.
#[derive(Debug, Clone, PartialEq)]
pub struct Built {
    /// The pages.
    pub pages: Vec<Page>,
    /// Why exact fractions cannot be shown for this system (`None`: they can).
    pub exact_unavailable: Option<String>,
    /// The questions of practice mode, by page.
    pub practice: Vec<Question>,
    /// The questions of predict mode, by page.
    pub predict: Vec<Question>,
}

/// Builds the walkthrough of `ray` against `tri`: elimination (or Cramer's rule when
/// `cramer`) with the numbers as `fmt` asks — fractions only where they are available.
pub fn build(tri: &Triangle, ray: &Ray, s: &Solution, rules: Rules, fmt: NumFmt, cramer: bool) -> Built {
    let ex = pages::exact_for(tri, ray, s);
    let exact_unavailable = ex.as_ref().err().cloned();
    let use_ex = if fmt.exact { ex.as_ref().ok() } else { None };
    let built = pages::build_pages(tri, ray, s, rules, use_ex, fmt, cramer);
    Built { pages: built.pages, exact_unavailable, practice: built.practice, predict: built.predict }
}

/// β, γ and t exactly, when every input is a small exact number (or a typed fraction) and
/// the exact replay takes the f64 elimination's steps.
pub fn exact_solution(tri: &Triangle, ray: &Ray, s: &Solution) -> Option<[Q; 3]> {
    pages::exact_x(tri, ray, s)
}

/// The walkthrough's state: the pages for the current ray and focus, and where the learner is.
#[derive(Debug, Clone, PartialEq)]
pub struct Walkthrough {
    /// Current page.
    pub index: usize,
    /// Show exact fractions (when available).
    pub exact: bool,
    /// Show Cramer's rule instead of elimination.
    pub cramer: bool,
    /// Decimal places for numbers shown as decimals.
    pub precision: usize,
    /// Scroll offset within the page.
    pub scroll: usize,
    /// The pages.
    pub pages: Vec<Page>,
    /// Exact fractions are available for this system.
    pub exact_available: bool,
    /// Why they are not, when they are not.
    pub exact_unavailable: Option<String>,
    /// Practice or predict mode, when on.
    pub quiz: Option<Quiz>,
    /// The questions of the quiz's mode, in page order.
    pub questions: Vec<Question>,
}

impl Default for Walkthrough {
    fn default() -> Walkthrough {
        Walkthrough::new()
    }
}

impl Walkthrough {
    /// An empty walkthrough showing fractions where it can; [`Walkthrough::rebuild`] fills it.
    pub fn new() -> Walkthrough {
        Walkthrough {
            index: 0,
            exact: true,
            cramer: false,
            precision: text::DECIMALS,
            scroll: 0,
            pages: Vec::new(),
            exact_available: false,
            exact_unavailable: None,
            quiz: None,
            questions: Vec::new(),
        }
    }

    /// How numbers are shown now.
    pub fn fmt(&self) -> NumFmt {
        NumFmt { exact: self.exact && self.exact_available, decimals: self.precision }
    }

    /// Sets the decimal places (at most [`text::MAX_DECIMALS`]); takes effect on the next
    /// rebuild.
    pub fn set_precision(&mut self, places: usize) {
        self.precision = places.min(text::MAX_DECIMALS);
    }

    /// Moves by `d` pages, staying in range; in a quiz, never past an open question.
    /// Returns whether an open question held it back.
    pub fn step_by(&mut self, d: i32) -> bool {
        let last = self.pages.len().saturating_sub(1) as i64;
        let want = (self.index as i64 + d as i64).clamp(0, last) as usize;
        self.go(want)
    }

    /// Jumps to the first or last page (in a quiz, the last is the first open question's).
    pub fn jump(&mut self, end: bool) -> bool {
        self.go(if end { self.pages.len().saturating_sub(1) } else { 0 })
    }

    fn go(&mut self, want: usize) -> bool {
        let stop = self.first_open().map(|q| self.questions[q].page).unwrap_or(usize::MAX);
        let held = want > stop;
        let to = want.min(stop.max(self.index.min(want)));
        if to != self.index {
            self.scroll = 0;
        }
        self.index = to;
        held
    }

    /// The first question not yet settled, in a quiz.
    pub fn first_open(&self) -> Option<usize> {
        let quiz = self.quiz.as_ref()?;
        (0..self.questions.len()).find(|q| quiz.settled(*q).is_none())
    }

    /// The question open on the current page, if any.
    pub fn open_question(&self) -> Option<(usize, &Question)> {
        let q = self.first_open()?;
        let question = &self.questions[q];
        (question.page == self.index).then_some((q, question))
    }

    /// The settled questions of the current page, with how they went.
    pub fn settled_here(&self) -> Vec<&quiz::Outcome> {
        let Some(quiz) = &self.quiz else { return Vec::new() };
        (0..self.questions.len())
            .filter(|q| self.questions[*q].page == self.index)
            .filter_map(|q| quiz.settled(q))
            .collect()
    }

    /// Turns practice or predict mode on (from the first page), or off (`None`).
    pub fn set_quiz(&mut self, mode: Option<QuizMode>) {
        self.quiz = mode.map(Quiz::new);
        if mode.is_some() {
            self.index = 0;
            self.scroll = 0;
        }
    }

    /// The score line of the quiz, if one is on.
    pub fn score(&self) -> Option<String> {
        self.quiz.as_ref().map(|q| q.score(self.questions.len()))
    }

    /// The current page.
    pub fn page(&self) -> Option<&Page> {
        self.pages.get(self.index)
    }

    /// What the viewport should highlight now.
    pub fn emphasis(&self) -> Option<Emphasis> {
        self.page().and_then(|p| p.emphasis)
    }

    /// Rebuilds the pages for the focus triangle and ray, keeping the position.
    pub fn rebuild(
        &mut self,
        scene: &Scene,
        focus: Option<usize>,
        solution: Option<&Solution>,
        ray: &Ray,
        rules: Rules,
    ) {
        match (focus, solution) {
            (Some(f), Some(s)) => {
                let fmt = NumFmt { exact: self.exact, decimals: self.precision };
                let built = build(&scene.triangle(f), ray, s, rules, fmt, self.cramer);
                self.exact_available = built.exact_unavailable.is_none();
                self.exact_unavailable = built.exact_unavailable;
                self.pages = built.pages;
                let key = (s.system.augmented(), self.cramer);
                self.questions = match self.quiz.as_ref().map(|q| q.mode) {
                    Some(QuizMode::Practice) => {
                        self.pages.push(pages::pivoting_page(s, self.fmt()));
                        built.practice
                    }
                    Some(QuizMode::Predict) => built.predict,
                    None => Vec::new(),
                };
                if let Some(quiz) = &mut self.quiz
                    && quiz.system != Some(key)
                {
                    if quiz.system.is_some() {
                        quiz.restart();
                        self.index = 0;
                    }
                    quiz.system = Some(key);
                }
            }
            _ => {
                self.questions.clear();
                self.exact_available = false;
                self.exact_unavailable = Some("there is no system to show".into());
                self.pages = vec![Page {
                    title: "No triangle".into(),
                    blocks: vec![Block::Text(
                        "The ray hits no triangle and none is focused: aim at the scene, or pick one with :tri N.".into(),
                    )],
                    emphasis: None,
                }];
            }
        }
        self.index = self.index.min(self.pages.len().saturating_sub(1));
    }
}
