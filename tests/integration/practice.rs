//! Students act: practice mode (the student picks each pivot, types each multiplier and
//! unknown, calls the verdict; wrong answers explained, retried, revealed, undone), predict
//! mode (each result said before it is shown, once, and scored), both driven by real keys;
//! typed triangles (`:tri a b c`) kept exact; and the "why partial pivoting" page.

use std::process::{Command, Stdio};

use glam::DVec3;
use trisect::app::action::{Action, AnswerKey};
use trisect::app::{App, AppOptions, keymap, update};
use trisect::geom::{Ray, Triangle, system};
use trisect::input::{ScriptItem, parse_script};
use trisect::scene::bvh::Rules;
use trisect::scene::{World, load};
use trisect::walkthrough::quiz::{Ask, QuizMode};
use trisect::walkthrough::{self, NumFmt, Walkthrough};

/// The system used throughout, worked by hand:
/// a = 0, b = (2,1,0), c = (1,3,1); r = (1,1,5), d = (1/10, 1/5, −1), so
/// `[A | b]` = [[−2, −1, 1/10 | −1], [−1, −3, 1/5 | −1], [0, −1, −1 | −5]].
/// Column 1: pivot R1 (|−2|); R2 ← R2 − (1/2)·R1 gives [0, −5/2, 3/20 | −1/2] (R3 is 0
/// already). Column 2: pivot R2 (|−5/2| > |−1|); R3 ← R3 − (2/5)·R2 gives
/// [0, 0, −53/50 | −24/5]. Back substitution: t = 240/53, γ = 25/53, β = 26/53; β + γ = 51/53
/// and t > 0: a hit.
const SETUP: &str = ":tri 0,0,0 2,1,0 1,3,1<Enter>:ray 1,1,5 1/10,1/5,-1<Enter>";

/// The right answers, in the order practice asks them.
const PRACTICE: [&str; 8] = ["1", "1/2", "2", "2/5", "240/53", "25/53", "26/53", "h"];

fn app() -> App {
    let scene = load("@assignment", &Default::default()).unwrap();
    App::new(World::new(scene), AppOptions::sized((140, 50)))
}

/// Presses keys (script notation) as the terminal would: each through the keymap, then
/// applied; commands' effects carried out.
fn press(app: &mut App, keys: &str) {
    for item in parse_script(keys).expect("a valid script") {
        let ScriptItem::Key(k) = item else { panic!("keys only") };
        if let Some(action) = keymap::action_for(app, &k)
            && let Some(effect) = update(app, action)
        {
            trisect::driver::perform(app, effect);
        }
    }
}

fn walk(app: &App) -> &Walkthrough {
    app.walk.as_ref().expect("the walkthrough is open")
}

fn title(app: &App) -> String {
    walk(app).page().map(|p| p.title.clone()).unwrap_or_default()
}

fn open_ask(app: &App) -> Option<Ask> {
    walk(app).open_question().map(|(_, q)| q.ask.clone())
}

fn score(app: &App) -> String {
    walk(app).score().expect("a quiz is on")
}

/// What the panel's last wrong try was told.
fn told(app: &App) -> String {
    walk(app).quiz.as_ref().and_then(|q| q.tries.as_ref()).map(|t| t.1.clone()).unwrap_or_default()
}

#[test]
fn practice_walks_a_student_through_the_whole_elimination() {
    let mut a = app();
    press(&mut a, SETUP);
    press(&mut a, "wP");
    assert_eq!(walk(&a).quiz.as_ref().map(|q| q.mode), Some(QuizMode::Practice));
    assert!(walk(&a).exact_available, "typed fractions of 2 and 5 are kept exact");
    // End stops at the first open question: column 1's pivot.
    press(&mut a, "<End>");
    assert_eq!(title(&a), "Column 1: choose the pivot");
    assert!(matches!(open_ask(&a), Some(Ask::Pivot { col: 0, label: 0, .. })), "{:?}", open_ask(&a));
    let kinds = ["pivot", "multiplier", "pivot", "multiplier", "t", "γ", "β", "verdict"];
    for (i, (answer, kind)) in PRACTICE.iter().zip(kinds).enumerate() {
        let ask = open_ask(&a).unwrap_or_else(|| panic!("question {i} ({kind}) is open on {}", title(&a)));
        let what = match ask {
            Ask::Pivot { .. } => "pivot",
            Ask::Multiplier { .. } => "multiplier",
            Ask::Unknown { var, .. } => ["β", "γ", "t"][var],
            Ask::Verdict { .. } => "verdict",
            Ask::Entry { .. } => "entry",
            Ask::Determinant { .. } => "determinant",
            Ask::Failing { .. } => "failing",
        };
        assert_eq!(what, kind, "question {i}");
        let enter = if answer.len() > 1 || matches!(kind, "t" | "γ" | "β") { "<Enter>" } else { "" };
        press(&mut a, &format!("{answer}{enter}"));
        assert!(open_ask(&a).is_none(), "question {i}: {answer} is right: {}", told(&a));
        press(&mut a, "<End>");
    }
    assert_eq!(score(&a), "Practice done: 8 of 8 · 8 right first time · 0 wrong · 0 revealed");
    // After the verdict, practice ends on why pivoting matters.
    assert_eq!(title(&a), "Why partial pivoting");
    let text = walk(&a).page().unwrap().text();
    assert!(text.contains("naive, f32"), "{text}");
}

#[test]
fn wrong_answers_are_explained_retried_revealed_and_undone() {
    let mut a = app();
    press(&mut a, SETUP);
    press(&mut a, "wP<End>");
    // A smaller entry as pivot.
    press(&mut a, "2");
    assert!(told(&a).contains("is not the largest magnitude"), "{}", told(&a));
    assert!(open_ask(&a).is_some(), "practice lets the student try again");
    press(&mut a, "1<End>");
    // The multiplier with its sign flipped, then upside down.
    press(&mut a, "-1/2<Enter>");
    assert!(told(&a).starts_with("The sign"), "{}", told(&a));
    assert!(told(&a).contains("= -2: doubled, not cleared"), "{}", told(&a));
    press(&mut a, "2<Enter>");
    assert!(told(&a).starts_with("Upside down"), "{}", told(&a));
    // A letter that is not an answer is refused without counting as a try.
    press(&mut a, "h<Enter>");
    assert!(a.input.message.as_ref().is_some_and(|m| m.error && m.text.starts_with("Type a number")));
    // Reveal it.
    press(&mut a, "?");
    assert!(open_ask(&a).is_none());
    let revealed = walk(&a).settled_here();
    assert!(
        revealed.len() == 1 && revealed[0].revealed && revealed[0].text.contains("m = 1/2"),
        "{revealed:?}"
    );
    assert_eq!(score(&a), "Practice: 2 of 8 · 0 right first time · 3 wrong · 1 revealed");
    // Undo takes it back: the question is open again, on its page.
    press(&mut a, "<End>u");
    assert_eq!(title(&a), "Eliminate: clear column 1 of R2");
    assert!(matches!(open_ask(&a), Some(Ask::Multiplier { .. })));
    assert_eq!(score(&a), "Practice: 1 of 8 · 0 right first time · 1 wrong · 0 revealed");
    // While it is open, the page does not move on, and digits are answer keys.
    press(&mut a, " ");
    assert_eq!(title(&a), "Eliminate: clear column 1 of R2");
    let key = trisect::input::Key::char('m');
    assert_eq!(keymap::action_for(&a, &key), Some(Action::Answer(AnswerKey::Char('m'))));
    // The answer typed as a command, as a script might.
    press(&mut a, ":answer 0.5<Enter>");
    assert!(open_ask(&a).is_none(), "0.5 is 1/2: {}", told(&a));
}

#[test]
fn predict_asks_each_result_once_and_scores_it() {
    let mut a = app();
    press(&mut a, SETUP);
    press(&mut a, "wQ<End>");
    assert_eq!(walk(&a).quiz.as_ref().map(|q| q.mode), Some(QuizMode::Predict));
    // Predict asks for results: the pivot, then what the elimination makes of R2.
    press(&mut a, "1<End>");
    let Some(Ask::Entry { col, new, .. }) = open_ask(&a) else { panic!("{:?}", open_ask(&a)) };
    assert_eq!((col, new.q.map(|q| q.to_string())), (1, Some("-5/2".into())));
    // The new matrix is hidden until then; the operation is shown.
    let page = walk(&a).page().unwrap();
    let hidden = &walk(&a).open_question().unwrap().1.hide;
    assert!(hidden.iter().all(|i| matches!(
        page.blocks[*i],
        walkthrough::Block::Matrix { .. } | walkthrough::Block::Holds(_)
    )));
    // A wrong prediction is settled at once (no retry) and explained.
    press(&mut a, "-3<Enter>");
    assert!(open_ask(&a).is_none());
    let o = walk(&a).settled_here();
    assert!(!o[0].right && o[0].text.contains("before the step"), "{:?}", o[0]);
    // The rest right.
    for answer in ["2", "-53/50", "240/53", "25/53", "26/53", "h"] {
        press(&mut a, "<End>");
        assert!(open_ask(&a).is_some(), "a question for {answer} on {}", title(&a));
        let enter = if answer.len() > 1 { "<Enter>" } else { "" };
        press(&mut a, &format!("{answer}{enter}"));
        let o = walk(&a).settled_here();
        assert!(o.last().is_some_and(|o| o.right), "{answer}: {o:?}");
    }
    assert_eq!(score(&a), "Predict done: 7 of 8 right");
    // Predict mode adds no page of its own.
    press(&mut a, "<End>");
    assert_eq!(title(&a), "The four conditions and the verdict");
}

#[test]
fn a_new_ray_or_method_starts_the_quiz_afresh_and_off_turns_it_off() {
    let mut a = app();
    press(&mut a, SETUP);
    press(&mut a, "wP<End>1");
    assert!(score(&a).starts_with("Practice: 1 of 8"));
    press(&mut a, ":ray 1,1,5 1/10,1/4,-1<Enter>");
    assert!(score(&a).starts_with("Practice: 0 of"), "{}", score(&a));
    assert_eq!(walk(&a).index, 0);
    press(&mut a, ":practice off<Enter>");
    assert!(walk(&a).quiz.is_none() && walk(&a).open_question().is_none());
    assert_eq!(keymap::action_for(&a, &trisect::input::Key::char('u')), None);
    // Cramer's rule asks its four determinants (the expansion hidden, the matrix shown), then
    // the verdict. The system is the practice one with d = (1/10, 1/4, −1).
    press(&mut a, ":method cramer<Enter>:predict on<Enter>");
    let asks: Vec<Ask> = walk(&a).questions.iter().map(|q| q.ask.clone()).collect();
    assert_eq!(asks.len(), 5, "{asks:?}");
    assert!(matches!(asks[4], Ask::Verdict { .. }));
    press(&mut a, "<End>");
    assert_eq!(title(&a), "Cramer's rule: det A");
    let page = walk(&a).page().unwrap().clone();
    let (_, q) = walk(&a).open_question().unwrap();
    assert!(q.hide.iter().all(|i| !matches!(page.blocks[*i], trisect::walkthrough::Block::Matrix { .. })));
    assert!(q.hide.iter().any(|i| matches!(page.blocks[*i], trisect::walkthrough::Block::Eq { .. })));
    let Ask::Determinant { value, .. } = &asks[0] else { panic!("{:?}", asks[0]) };
    // det A by an independent formula: (a − b) × (a − c) · d.
    let tri = a.world.scene().triangle(0);
    let d = DVec3::new(0.1, 0.25, -1.0);
    let det = (tri.a - tri.b).cross(tri.a - tri.c).dot(d);
    assert!((value.f - det).abs() < 1e-12, "{} vs {det}", value.f);
    press(&mut a, &format!("{}<Enter>", -value.f));
    let o = walk(&a).settled_here();
    assert!(!o[0].right && o[0].text.starts_with("The sign"), "{o:?}");
}

#[test]
fn typed_triangles_keep_decimals_exact_and_files_say_why_they_cannot() {
    let mut a = app();
    assert!(a.aim.animating, "the assignment scene starts turning");
    press(&mut a, ":tri 0.1,0,0 1,0,0 0,1,0.5<Enter>");
    assert!(!a.aim.animating, "a typed triangle holds the ray still");
    press(&mut a, ":ray 0.25,0.25,3 0,0,-1<Enter>w<End>");
    assert_eq!(a.world.scene().len(), 1);
    assert_eq!(a.world.scene().triangle(0).a, DVec3::new(0.1, 0.0, 0.0), "kept in f64 as typed");
    assert!(walk(&a).exact_available, "{:?}", walk(&a).exact_unavailable);
    assert!(walk(&a).pages[1].text().contains("1/10"), "{}", walk(&a).pages[1].text());
    // Typed thirds come back as thirds.
    press(&mut a, ":tri 0,0,0 1/3,0,0 0,2/3,0<Enter>:ray 1/9,1/9,1 0,0,-1<Enter>");
    assert!(walk(&a).exact_available, "{:?}", walk(&a).exact_unavailable);
    press(&mut a, "<End>");
    let verdict = walk(&a).page().unwrap().text();
    assert!(verdict.contains("β = 1/3;  γ = 1/6;  t = 1"), "{verdict}");
    // The same triangle as a glTF file would hold it: f32.
    let f32_tri = Triangle::new(DVec3::new(0.1f32 as f64, 0.0, 0.0), DVec3::X, DVec3::new(0.0, 1.0, 0.5));
    let r = Ray::new(DVec3::new(0.25, 0.25, 3.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
    let s = system::solve(&f32_tri, &r);
    let built = walkthrough::build(&f32_tri, &r, &s, Rules::default(), NumFmt::default(), false);
    let why = built.exact_unavailable.expect("decimals");
    assert!(
        why.contains("vertex a has 0.1, stored as an f32") && why.contains("0.10000000149011612"),
        "{why}"
    );
    // Bad typed triangles are one clear error each.
    press(&mut a, ":tri 1,2 0,0,0 1,1,1<Enter>");
    let m = a.input.message.clone().unwrap();
    assert!(m.error && m.text.contains(":tri a"), "{m:?}");
    press(&mut a, ":tri 1e200,0,0 0,0,0 1,1,1<Enter>");
    let m = a.input.message.clone().unwrap();
    assert!(m.error && m.text.contains("within ±1e100"), "{m:?}");
    // A degenerate triangle is allowed: it is a case worth seeing.
    press(&mut a, ":tri 0,0,0 1,1,1 2,2,2<Enter>");
    assert!(!a.input.message.clone().unwrap().error);
}

#[test]
fn predict_runs_in_a_script_so_an_exercise_can_be_tested() {
    let keys = format!(
        "{SETUP}wQ<End>1<End>-5/2<Enter><End>2<End>-53/50<Enter><End>240/53<Enter><End>0<Enter><End>26/53<Enter><End>m<dump>"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", "--size", "140x50", "--keys", &keys])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("Predict done: 6 of 8 right"), "{stdout}");
    assert!(stdout.contains("✗ It is a hit"), "the wrong verdict is explained: {stdout}");
}

#[test]
fn predict_asks_which_condition_fails_on_a_miss() {
    let mut a = app();
    // The assignment's own ray: β = 1/8, γ = −5/4, t = −1 — γ < 0 fails first.
    press(&mut a, ":ray 0,-3,2 4,4,1<Enter>wQ");
    let asks: Vec<Ask> = walk(&a).questions.iter().map(|q| q.ask.clone()).collect();
    assert!(matches!(asks.last(), Some(Ask::Failing { key: 'g', .. })), "{asks:?}");
    // Answer everything by revealing up to the verdict, then say it.
    for _ in 0..10 {
        press(&mut a, "<End>");
        if matches!(open_ask(&a), Some(Ask::Verdict { .. })) {
            break;
        }
        press(&mut a, "?");
    }
    assert!(matches!(open_ask(&a), Some(Ask::Verdict { .. })), "{:?} on {}", open_ask(&a), title(&a));
    press(&mut a, "m<End>");
    assert!(matches!(open_ask(&a), Some(Ask::Failing { .. })));
    assert_eq!(title(&a), "The four conditions and the verdict");
    press(&mut a, "b");
    let o = walk(&a).settled_here();
    let last = o.last().unwrap();
    assert!(!last.right && last.text.contains("β ≥ 0 is not the first to fail: it is γ < 0"), "{last:?}");
    assert!(score(&a).starts_with("Predict done:"), "{}", score(&a));
    // Practice does not ask it: its verdict question is the last.
    press(&mut a, "P");
    assert!(!walk(&a).questions.iter().any(|q| matches!(q.ask, Ask::Failing { .. })));
}
