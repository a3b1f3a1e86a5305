//! `update(&mut App, Action) -> Option<Effect>`: hands each action to the part of the app it
//! is about, then recomputes once what the change needs — the query (hit, focus, system),
//! the walkthrough, the viewport — and nothing for an action that changes none of them
//! (typing after `:` recomputes nothing).

use super::action::{AnswerKey, Setting};
use super::effect::Effect;
use super::{Action, App, Message, Mode, aim, cache, camera, command, nav, scenes};
use crate::walkthrough::Walkthrough;
use crate::walkthrough::quiz::QuizMode;

/// What an action changed, so what must be recomputed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Change {
    /// The ray, rules, focus or hidden nodes: the hit, the focus's system and everything
    /// after.
    pub query: bool,
    /// The walkthrough's pages (its settings).
    pub walk: bool,
    /// The viewport: camera, size, layout, cell or colour mode, the walkthrough's emphasis.
    pub view: bool,
}

impl Change {
    /// Nothing to recompute (the screen is still drawn).
    pub const NONE: Change = Change { query: false, walk: false, view: false };
    /// The query and everything after it.
    pub const QUERY: Change = Change { query: true, walk: true, view: true };
    /// The walkthrough's pages and the viewport's emphasis.
    pub const WALK: Change = Change { query: false, walk: true, view: true };
    /// The viewport only.
    pub const VIEW: Change = Change { query: false, walk: false, view: true };

    fn and(self, o: Change) -> Change {
        Change { query: self.query || o.query, walk: self.walk || o.walk, view: self.view || o.view }
    }
}

/// Applies one action, recomputes what it changed, and returns what the driver must do.
pub fn update(app: &mut App, action: Action) -> Option<Effect> {
    if !matches!(action, Action::Tick(_) | Action::Resize(..) | Action::Message(_)) {
        app.input.message = None;
    }
    let mut effect = None;
    let change = apply(app, action, &mut effect);
    refresh(app, change);
    effect
}

/// Applies one action without recomputing anything; says what it changed. An effect it
/// asks for goes in `effect`.
fn apply(app: &mut App, action: Action, effect: &mut Option<Effect>) -> Change {
    use Action as A;
    match action {
        A::Quit => *effect = Some(Effect::Quit),
        A::Suspend => *effect = Some(Effect::Suspend),
        A::Export { path, force } => *effect = Some(Effect::Export { path, force }),
        A::Record(r) => *effect = Some(Effect::Record(r)),
        A::Message(m) => info(app, &m),
        A::Yaw(_) | A::Pitch(_) | A::MoveWorld(..) | A::MoveCamera(_) | A::ToggleStep | A::ResetRay => {
            return aim::apply(app, action);
        }
        A::AimAtCentroid
        | A::CycleAlongRay(_)
        | A::FocusStep(_)
        | A::FocusTriangle(_)
        | A::FocusByOrigin(_) => {
            return aim::apply(app, action);
        }
        A::FollowHit | A::FocusInMesh(_) | A::ToggleAssignmentRules | A::ToggleAnimation | A::Tick(_) => {
            return aim::apply(app, action);
        }
        A::SweepJump(_) => return aim::apply(app, action),
        A::TypedTriangle(v) => match crate::scene::builtin::typed_triangle(v) {
            Ok(scene) => {
                app.install_typed(crate::scene::World::new(scene));
                return Change::QUERY;
            }
            Err(e) => error(app, &format!(":tri: {e}")),
        },
        A::ToggleSweep => {
            app.view.sweep = !app.view.sweep;
            return Change::QUERY;
        }
        A::ToggleSignLines => {
            app.view.sign_lines = !app.view.sign_lines;
            return Change::VIEW;
        }
        A::ToggleAlpha => {
            app.view.alpha = !app.view.alpha;
            let text = if app.view.alpha {
                "alpha cut-outs on: the hit test passes where a MASK material cuts its surface out"
            } else {
                "alpha cut-outs off: the hit test sees every triangle"
            };
            info(app, text);
            return Change::QUERY;
        }
        A::SetRay { .. } | A::SetOrigin(_) | A::SetDir(_) | A::AimThroughCell(..) => {
            return aim::apply(app, action);
        }
        A::Orbit(..) | A::Pan(..) | A::Zoom(_) | A::FrameAll | A::ResetCamera | A::ToggleViewAlongRay => {
            return camera::apply(app, action);
        }
        A::SetCamera { .. } | A::ViewCamera(_) | A::CycleCamera | A::ViewFree | A::RayFromCamera(_) => {
            return camera::apply(app, action);
        }
        A::CycleRenderMode
        | A::SetCellMode(_)
        | A::SetShading(_)
        | A::CycleColorMode
        | A::SetColorMode(_)
        | A::SetTheme(_) => {
            return display(app, action);
        }
        A::ToggleGrid | A::TogglePanel | A::Resize(..) => return display(app, action),
        A::ToggleHelp
        | A::ShowWarnings
        | A::Scroll(_)
        | A::OpenCommand
        | A::CommandCancel
        | A::CommandComplete(_) => keyboard(app, action),
        A::CommandInsert(_) | A::CommandBackspace | A::CommandDelete | A::CommandCursor(_) => {
            keyboard(app, action)
        }
        A::CommandHomeEnd(_) | A::CommandHistory(_) => keyboard(app, action),
        A::CommandSubmit => {
            app.input.mode = Mode::Normal;
            let remembered = app.input.line.history.len();
            let text = app.input.line.submit();
            if !text.trim().is_empty() {
                let change = run_command(app, &text, effect);
                if matches!(effect, Some(Effect::Record(_))) {
                    // A recording leaves out its own commands, and so does the history: a
                    // replay recalls with Up what the session recalled.
                    app.input.line.history.truncate(remembered);
                }
                return change;
            }
        }
        A::Run(text) => return run_command(app, &text, effect),
        A::Set(setting, value) => return set(app, setting, value, effect),
        A::ToggleWalkthrough | A::WalkStep(_) | A::WalkJump(_) | A::ToggleFractions | A::ToggleMethod => {
            return walk(app, action);
        }
        A::CyclePrecision | A::SetPrecision(_) => return walk(app, action),
        A::ToggleQuiz(_) | A::Answer(_) | A::AnswerText(_) => return walk(app, action),
        A::SwitchScene(_) | A::CycleScene(_) => {
            let (change, e) = scenes::apply(app, action);
            *effect = e;
            return change;
        }
        _ => return nav::apply(app, action),
    }
    Change::NONE
}

/// Recomputes what `change` says: the query, the walkthrough's pages, the viewport.
pub(crate) fn refresh(app: &mut App, change: Change) {
    if change.query {
        aim::recompute(app);
    }
    if change.query || change.walk {
        let q = &app.query;
        if let Some(w) = &mut app.walk {
            w.rebuild(app.world.scene(), q.focus, q.solution.as_ref(), &q.ray, q.rules);
        }
    }
    if change.query {
        app.sweep = if app.view.sweep { aim::sweep_of(app) } else { None };
    }
    if change.query || change.walk || change.view {
        cache::refresh(app);
    }
    nav::follow(app);
}

/// Runs a command line: its actions in order, recomputing once at the end. A command that
/// does not parse is an error message and changes nothing.
fn run_command(app: &mut App, text: &str, effect: &mut Option<Effect>) -> Change {
    match command::parse(text) {
        Ok(actions) => actions.into_iter().fold(Change::NONE, |c, a| c.and(apply(app, a, effect))),
        Err(e) => {
            error(app, &e);
            Change::NONE
        }
    }
}

/// Turns a setting on, off or over, as its key would.
fn set(app: &mut App, setting: Setting, value: Option<bool>, effect: &mut Option<Effect>) -> Change {
    let w = app.walk.as_ref();
    let quiz_mode = w.and_then(|w| w.quiz.as_ref()).map(|q| q.mode);
    let (current, toggle) = match setting {
        Setting::AssignmentRules => (app.query.rules.assignment, Action::ToggleAssignmentRules),
        Setting::Animation => (app.aim.animating, Action::ToggleAnimation),
        Setting::Coarse => (app.aim.coarse, Action::ToggleStep),
        Setting::Grid => (app.view.show_grid, Action::ToggleGrid),
        Setting::Panel => (app.view.panel, Action::TogglePanel),
        Setting::ViewAlongRay => (app.view.mode == super::ViewMode::AlongRay, Action::ToggleViewAlongRay),
        Setting::Walkthrough => (w.is_some(), Action::ToggleWalkthrough),
        Setting::Fractions => (w.is_some_and(|w| w.exact), Action::ToggleFractions),
        Setting::ScenePanel => (app.nav.show, Action::ToggleScenePanel),
        Setting::Cramer => (w.is_some_and(|w| w.cramer), Action::ToggleMethod),
        Setting::Sweep => (app.view.sweep, Action::ToggleSweep),
        Setting::SignLines => (app.view.sign_lines, Action::ToggleSignLines),
        Setting::Alpha => (app.view.alpha, Action::ToggleAlpha),
        Setting::Practice => (quiz_mode == Some(QuizMode::Practice), Action::ToggleQuiz(QuizMode::Practice)),
        Setting::Predict => (quiz_mode == Some(QuizMode::Predict), Action::ToggleQuiz(QuizMode::Predict)),
    };
    if value.unwrap_or(!current) != current { apply(app, toggle, effect) } else { Change::NONE }
}

/// Cell mode, colour depth, grid, panel, terminal size.
fn display(app: &mut App, action: Action) -> Change {
    let v = &mut app.view;
    match action {
        Action::CycleRenderMode | Action::SetCellMode(_) => {
            v.cells = if let Action::SetCellMode(m) = action { m } else { v.cells.next() };
            let text = format!("render mode: {}", v.cells.label());
            info(app, &text);
        }
        Action::SetShading(s) => {
            v.shading = s.unwrap_or(v.shading.next());
            let text = format!("shading: {}", v.shading.name());
            info(app, &text);
        }
        Action::CycleColorMode | Action::SetColorMode(_) => {
            v.color = if let Action::SetColorMode(c) = action { c } else { v.color.next() };
            let text = format!("colours: {}", v.color.label());
            info(app, &text);
        }
        Action::SetTheme(t) => {
            v.theme = t;
            info(app, &format!("theme: {} background", t.label()));
        }
        Action::ToggleGrid => v.show_grid = !v.show_grid,
        Action::TogglePanel => v.panel = !v.panel,
        Action::Resize(w, h) => v.size = (w, h),
        other => unreachable!("not a display action: {other:?}"),
    }
    Change::VIEW
}

/// Help, scrolling and the command line's editing.
fn keyboard(app: &mut App, action: Action) {
    let input = &mut app.input;
    match action {
        Action::ToggleHelp => {
            input.mode = if input.mode == Mode::Help { Mode::Normal } else { Mode::Help };
            input.help_scroll = 0;
        }
        Action::ShowWarnings => {
            input.mode = Mode::Help;
            input.help_scroll = 0;
        }
        Action::Scroll(n) if input.mode == Mode::Help => {
            input.help_scroll = (input.help_scroll as i64 + n as i64).clamp(0, 10_000) as usize;
        }
        Action::Scroll(n) => {
            if let Some(w) = &mut app.walk {
                w.scroll = (w.scroll as i64 + n as i64).clamp(0, 10_000) as usize;
            }
        }
        Action::OpenCommand => {
            input.mode = Mode::Command;
            input.line.open();
        }
        Action::CommandCancel => input.mode = Mode::Normal,
        Action::CommandBackspace if input.line.text.is_empty() => input.mode = Mode::Normal,
        Action::CommandBackspace => input.line.backspace(),
        Action::CommandInsert(c) => input.line.insert(c),
        Action::CommandDelete => input.line.delete(),
        Action::CommandCursor(d) => input.line.move_by(d),
        Action::CommandHomeEnd(end) => input.line.home_end(end),
        Action::CommandHistory(d) => input.line.recall(d),
        Action::CommandComplete(step) => {
            let scene = app.world.scene();
            let (scenes, cameras) = (scene.document.scenes.len(), scene.document.cameras.len());
            let nodes: Vec<String> = scene
                .document
                .nodes
                .iter()
                .filter_map(|n| n.name.as_deref().map(crate::safe::safe_text))
                .collect();
            let line = &mut app.input.line;
            line.complete(step, |text| super::command::completions(text, scenes, cameras, &nodes));
        }
        other => unreachable!("not a keyboard action: {other:?}"),
    }
}

/// The walkthrough: opening it, its pages, its number format and method, and its practice
/// and predict modes.
fn walk(app: &mut App, action: Action) -> Change {
    let Some(w) = &mut app.walk else {
        match action {
            Action::ToggleWalkthrough | Action::ToggleQuiz(_) => {
                // Hold the ray still while the learner steps through its system (`a` starts
                // the animation again).
                app.aim.animating = false;
                let mut w = Walkthrough::new();
                if let Action::ToggleQuiz(mode) = action {
                    w.set_quiz(Some(mode));
                    info(app, quiz_started(mode));
                }
                app.walk = Some(w);
                return Change::WALK;
            }
            Action::SetPrecision(_) => error(app, ":precision: open the walkthrough first (w)"),
            Action::Answer(_) | Action::AnswerText(_) => error(app, NO_QUESTION),
            _ => {}
        }
        return Change::NONE;
    };
    match action {
        Action::ToggleWalkthrough => {
            app.walk = None;
            return Change::VIEW;
        }
        Action::WalkStep(_) | Action::WalkJump(_) => {
            let held = match action {
                Action::WalkStep(d) => w.step_by(d),
                Action::WalkJump(end) => w.jump(end),
                _ => false,
            };
            if held {
                info(
                    app,
                    "answer the question first: Enter checks it, ? reveals it, u takes back the last one",
                );
            }
        }
        Action::ToggleFractions => w.exact = !w.exact,
        Action::ToggleMethod => w.cramer = !w.cramer,
        Action::CyclePrecision | Action::SetPrecision(_) => {
            let n = match action {
                Action::SetPrecision(n) => n,
                _ => crate::walkthrough::text::next_precision(w.precision),
            };
            w.set_precision(n);
            let text = format!("decimals with {} places", w.precision);
            info(app, &text);
        }
        Action::ToggleQuiz(mode) => {
            let on = w.quiz.as_ref().map(|q| q.mode) != Some(mode);
            w.set_quiz(on.then_some(mode));
            app.aim.animating = false;
            if on {
                info(app, quiz_started(mode));
            } else {
                info(app, &format!("{} mode off", mode.name().to_lowercase()));
            }
        }
        Action::Answer(key) => return answer(app, key, None),
        Action::AnswerText(text) => return answer(app, AnswerKey::Submit, Some(text)),
        other => unreachable!("not a walkthrough action: {other:?}"),
    }
    Change::WALK
}

const NO_QUESTION: &str = "no question is open: in the walkthrough, P starts practice and Q predict";

fn quiz_started(mode: QuizMode) -> &'static str {
    match mode {
        QuizMode::Practice => {
            "practice: you pick each pivot, type each multiplier and unknown, call the verdict (? reveals, u undoes, P ends)"
        }
        QuizMode::Predict => {
            "predict: say each step's result before it is shown (? reveals, u undoes, Q ends)"
        }
    }
}

/// A key of the quiz's answer line (or a whole answer typed with `:answer`).
fn answer(app: &mut App, key: AnswerKey, text: Option<String>) -> Change {
    let Some(w) = &mut app.walk else { return Change::NONE };
    let fmt = w.fmt();
    if key == AnswerKey::Undo {
        let taken = w.quiz.as_mut().and_then(|q| q.undo());
        match taken {
            Some(q) => {
                w.index = w.questions[q].page;
                w.scroll = 0;
                info(app, "took back the last answer");
            }
            None => info(app, "nothing to take back"),
        }
        return Change::WALK;
    }
    let open = w.open_question().map(|(i, q)| (i, q.ask.clone()));
    let (Some(quiz), Some((qi, ask))) = (&mut w.quiz, open) else {
        error(app, NO_QUESTION);
        return Change::NONE;
    };
    let submit = match key {
        AnswerKey::Char(c) => {
            quiz.input.push(c);
            ask.one_key()
        }
        AnswerKey::Backspace => {
            quiz.input.pop();
            false
        }
        AnswerKey::Submit => {
            if let Some(t) = text {
                quiz.input = t;
            }
            true
        }
        AnswerKey::Reveal => {
            quiz.reveal(qi, &ask, fmt);
            return Change::WALK;
        }
        AnswerKey::Undo => false,
    };
    if submit {
        let j = quiz.answer(qi, &ask, fmt);
        if j.unreadable {
            error(app, &j.text);
        } else if j.right {
            info(app, "right");
        } else {
            error(app, "not right: the panel says why");
        }
    }
    Change::WALK
}

pub(super) fn info(app: &mut App, text: &str) {
    app.input.message = Some(Message { text: text.to_string(), error: false });
}

pub(super) fn error(app: &mut App, text: &str) {
    app.input.message = Some(Message { text: text.to_string(), error: true });
}
