//! The keymap is data: one table maps keys to actions in each input mode, and the help screen
//! and the status line's key hints are generated from the same table, so they can never
//! disagree with what the keys do.

use super::action::{Action, AnswerKey, Axis, CamDir};
use crate::input::{Key, KeyCode};
use crate::walkthrough::quiz::QuizMode;

/// One key binding.
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    /// The key.
    pub key: Key,
    /// What it does.
    pub action: Action,
    /// The help line (bindings with the same text are listed together).
    pub help: &'static str,
    /// The help section.
    pub group: &'static str,
    /// Shown on the status line: (position, short label). Bindings with the same label are
    /// shown as one hint, their keys together (`←→↑↓ aim`).
    pub hint: Option<(u8, &'static str)>,
}

impl Binding {
    /// Flags the binding for the status line, at `position` (left to right), as `label`.
    fn hint(mut self, position: u8, label: &'static str) -> Binding {
        self.hint = Some((position, label));
        self
    }
}

fn b(key: Key, action: Action, group: &'static str, help: &'static str) -> Binding {
    Binding { key, action, help, group, hint: None }
}

/// The status line's hints from `tables`: one (keys, label) per label, left to right. Keys
/// of one label that are single glyphs with the same modifiers are written together (`hjkl`,
/// `S-←→↑↓`), others joined by `/` (`Home/End`).
pub fn hints(tables: &[&[Binding]]) -> Vec<(String, &'static str)> {
    let mut flagged: Vec<(u8, &'static str, &Key)> =
        tables.iter().flat_map(|t| t.iter()).filter_map(|b| b.hint.map(|(p, l)| (p, l, &b.key))).collect();
    flagged.sort_by_key(|(p, _, _)| *p); // stable: keys keep their table order
    let mut out: Vec<(&'static str, Vec<&Key>)> = Vec::new();
    for (_, label, key) in flagged {
        match out.iter_mut().find(|(l, _)| *l == label) {
            Some((_, keys)) => keys.push(key),
            None => out.push((label, vec![key])),
        }
    }
    out.into_iter().map(|(label, keys)| (keys_glyph(&keys), label)).collect()
}

/// What Esc says where there is nothing to close.
pub const ESC_AT_TOP: &str = "nothing to close: q or Ctrl-C quits";

/// The status line's hints in the app's state: the scene panel's keys, the walkthrough's, or
/// the viewer's; help (`?`) is in every one.
pub fn status_hints(node_keys: bool, walk: bool) -> Vec<(String, &'static str)> {
    Keymap::default().status_hints(node_keys, walk)
}

/// A key as the status line writes it: arrows as arrows, a few names shortened.
fn glyph(code: KeyCode) -> String {
    match code {
        KeyCode::Left => "←".into(),
        KeyCode::Right => "→".into(),
        KeyCode::Up => "↑".into(),
        KeyCode::Down => "↓".into(),
        KeyCode::Backspace => "Bksp".into(),
        KeyCode::PageUp => "PgUp".into(),
        KeyCode::PageDown => "PgDn".into(),
        code => {
            let k = Key::plain(code).to_string();
            k.strip_prefix('<').and_then(|k| k.strip_suffix('>')).map(str::to_string).unwrap_or(k)
        }
    }
}

fn keys_glyph(keys: &[&Key]) -> String {
    let prefix = |k: &Key| {
        let m = k.mods;
        format!(
            "{}{}{}",
            if m.ctrl { "C-" } else { "" },
            if m.alt { "A-" } else { "" },
            if m.shift { "S-" } else { "" }
        )
    };
    let glyphs: Vec<String> = keys.iter().map(|k| glyph(k.code)).collect();
    let same_mods = keys.iter().all(|k| k.mods == keys[0].mods);
    if same_mods && glyphs.iter().all(|g| g.chars().count() == 1) {
        format!("{}{}", prefix(keys[0]), glyphs.concat())
    } else {
        keys.iter().zip(&glyphs).map(|(k, g)| format!("{}{g}", prefix(k))).collect::<Vec<_>>().join("/")
    }
}

fn ch(c: char) -> Key {
    Key::char(c)
}

fn code(c: KeyCode) -> Key {
    Key::plain(c)
}

/// The normal-mode bindings, in help order.
pub fn normal() -> Vec<Binding> {
    use Action as A;
    use KeyCode as K;
    vec![
        b(code(K::Left), A::Yaw(1.0), "Aim the ray", "turn d left / right (about the y axis), keeping |d|")
            .hint(0, "aim"),
        b(code(K::Right), A::Yaw(-1.0), "Aim the ray", "turn d left / right (about the y axis), keeping |d|")
            .hint(0, "aim"),
        b(code(K::Up), A::Pitch(1.0), "Aim the ray", "tilt d up / down, keeping |d|").hint(0, "aim"),
        b(code(K::Down), A::Pitch(-1.0), "Aim the ray", "tilt d up / down, keeping |d|").hint(0, "aim"),
        b(Key::shift(K::Left), A::MoveCamera(CamDir::Left), "Aim the ray", "move r left / right on screen")
            .hint(1, "move r"),
        b(Key::shift(K::Right), A::MoveCamera(CamDir::Right), "Aim the ray", "move r left / right on screen")
            .hint(1, "move r"),
        b(Key::shift(K::Up), A::MoveCamera(CamDir::Up), "Aim the ray", "move r up / down on screen")
            .hint(1, "move r"),
        b(Key::shift(K::Down), A::MoveCamera(CamDir::Down), "Aim the ray", "move r up / down on screen")
            .hint(1, "move r"),
        b(code(K::PageUp), A::MoveCamera(CamDir::Forward), "Aim the ray", "move r into / out of the screen"),
        b(code(K::PageDown), A::MoveCamera(CamDir::Back), "Aim the ray", "move r into / out of the screen"),
        b(ch('x'), A::MoveWorld(Axis::X, 1.0), "Aim the ray", "move r along +x / −x"),
        b(ch('X'), A::MoveWorld(Axis::X, -1.0), "Aim the ray", "move r along +x / −x"),
        b(ch('y'), A::MoveWorld(Axis::Y, 1.0), "Aim the ray", "move r along +y / −y"),
        b(ch('Y'), A::MoveWorld(Axis::Y, -1.0), "Aim the ray", "move r along +y / −y"),
        b(ch('z'), A::MoveWorld(Axis::Z, 1.0), "Aim the ray", "move r along +z / −z"),
        b(ch('Z'), A::MoveWorld(Axis::Z, -1.0), "Aim the ray", "move r along +z / −z"),
        b(ch('f'), A::ToggleStep, "Aim the ray", "fine / coarse steps"),
        b(ch('r'), A::ResetRay, "Aim the ray", "reset the ray"),
        b(ch('c'), A::AimAtCentroid, "Aim the ray", "aim d at the focus triangle's centroid"),
        b(ch('a'), A::ToggleAnimation, "Aim the ray", "animation on / off: d rotates about y at 90°/s")
            .hint(6, "anim"),
        b(ch('t'), A::ToggleAssignmentRules, "Aim the ray", "assignment rules on / off (t ≥ 0 ignored)"),
        b(
            ch('d'),
            A::ToggleSweep,
            "Aim the ray",
            "rotation sweep: β, γ, t as d turns about y, with the transitions",
        ),
        b(ch('D'), A::SweepJump(1), "Aim the ray", "turn d to the sweep's next transition"),
        b(
            ch('b'),
            A::ToggleSignLines,
            "Aim the ray",
            "sign map: the focus triangle's edges extended (β = 0, γ = 0, β + γ = 1) and the six regions outside it shaded",
        ),
        b(code(K::Tab), A::CycleAlongRay(1), "Focus", "next / previous triangle along the ray")
            .hint(4, "focus"),
        b(code(K::BackTab), A::CycleAlongRay(-1), "Focus", "next / previous triangle along the ray"),
        b(ch(']'), A::FocusStep(1), "Focus", "next / previous triangle by index"),
        b(ch('['), A::FocusStep(-1), "Focus", "next / previous triangle by index"),
        b(ch('g'), A::FollowHit, "Focus", "follow the closest hit again"),
        b(ch('}'), A::FocusInMesh(1), "Focus", "next / previous triangle of the focus mesh instance"),
        b(ch('{'), A::FocusInMesh(-1), "Focus", "next / previous triangle of the focus mesh instance"),
        b(ch('h'), A::Orbit(-15.0, 0.0), "Camera", "orbit left / down / up / right").hint(2, "orbit"),
        b(ch('j'), A::Orbit(0.0, -10.0), "Camera", "orbit left / down / up / right").hint(2, "orbit"),
        b(ch('k'), A::Orbit(0.0, 10.0), "Camera", "orbit left / down / up / right").hint(2, "orbit"),
        b(ch('l'), A::Orbit(15.0, 0.0), "Camera", "orbit left / down / up / right").hint(2, "orbit"),
        b(ch('H'), A::Pan(-0.1, 0.0), "Camera", "pan left / down / up / right"),
        b(ch('J'), A::Pan(0.0, -0.1), "Camera", "pan left / down / up / right"),
        b(ch('K'), A::Pan(0.0, 0.1), "Camera", "pan left / down / up / right"),
        b(ch('L'), A::Pan(0.1, 0.0), "Camera", "pan left / down / up / right"),
        b(ch('+'), A::Zoom(1.25), "Camera", "zoom in / out").hint(3, "zoom"),
        b(ch('='), A::Zoom(1.25), "Camera", "zoom in / out"),
        b(ch('-'), A::Zoom(0.8), "Camera", "zoom in / out").hint(3, "zoom"),
        b(ch('F'), A::FrameAll, "Camera", "frame the whole scene"),
        b(ch('R'), A::ResetCamera, "Camera", "reset the camera"),
        b(ch('v'), A::ToggleViewAlongRay, "Camera", "view along the ray (from r looking along d)"),
        b(ch('V'), A::CycleCamera, "Camera", "look through the file's cameras in turn, then the free camera"),
        b(ch('s'), A::ToggleScenePanel, "Scene", "scene panel (node tree) on / off"),
        b(
            ch('n'),
            A::ToggleNodeKeys,
            "Scene",
            "select nodes: the scene panel takes the keys (Esc gives them back)",
        ),
        b(ch('S'), A::CycleScene(1), "Scene", "next scene of the file"),
        b(ch('w'), A::ToggleWalkthrough, "Walkthrough", "open / close the step-by-step walkthrough")
            .hint(5, "walk"),
        b(ch('m'), A::CycleRenderMode, "Display", "half-block / braille / ASCII"),
        b(ch('M'), A::CycleColorMode, "Display", "true colour / 256 / 16 colours / monochrome"),
        b(ch('G'), A::ToggleGrid, "Display", "ground grid on / off"),
        b(ch('p'), A::TogglePanel, "Display", "system panel on / off"),
        b(ch('?'), A::ToggleHelp, "Display", "this help").hint(8, "help"),
        b(ch(':'), A::OpenCommand, "Display", "command line (see Commands)").hint(7, "cmd"),
        b(ch('q'), A::Quit, "Display", "quit").hint(9, "quit"),
        b(Key::ctrl(K::Char('c')), A::Quit, "Display", "quit"),
        // Esc closes what is open (help, the walkthrough, the command line, the scene
        // panel's keys) and never quits, as in helix, gitui and htop.
        b(code(K::Esc), A::Message(ESC_AT_TOP.into()), "Display", "closes what is open; never quits"),
        b(Key::ctrl(K::Char('z')), A::Suspend, "Display", "suspend (the shell's fg resumes)"),
    ]
}

/// Bindings while the walkthrough is open (checked before the normal ones).
pub fn walkthrough() -> Vec<Binding> {
    use Action as A;
    use KeyCode as K;
    vec![
        b(code(K::Char(' ')), A::WalkStep(1), "Walkthrough", "next / previous step").hint(0, "next"),
        b(ch('.'), A::WalkStep(1), "Walkthrough", "next / previous step"),
        b(code(K::Backspace), A::WalkStep(-1), "Walkthrough", "next / previous step").hint(1, "back"),
        b(ch(','), A::WalkStep(-1), "Walkthrough", "next / previous step"),
        b(code(K::Home), A::WalkJump(false), "Walkthrough", "first / last step").hint(2, "ends"),
        b(code(K::End), A::WalkJump(true), "Walkthrough", "first / last step").hint(2, "ends"),
        b(ch('e'), A::ToggleFractions, "Walkthrough", "exact fractions / decimals").hint(3, "fractions"),
        b(ch('C'), A::ToggleMethod, "Walkthrough", "Gaussian elimination / Cramer's rule").hint(4, "Cramer"),
        b(
            ch('#'),
            A::CyclePrecision,
            "Walkthrough",
            "decimal places 2 / 4 / 6 / 8 / 10 / 12 / 15 (:precision N: 0 to 17)",
        ),
        b(
            ch('P'),
            A::ToggleQuiz(QuizMode::Practice),
            "Walkthrough",
            "practice: you pick each pivot, type each multiplier and unknown, call the verdict",
        )
        .hint(6, "practice"),
        b(
            ch('Q'),
            A::ToggleQuiz(QuizMode::Predict),
            "Walkthrough",
            "predict: say each step's result before it is shown; a score at the end",
        )
        .hint(7, "predict"),
        b(ch('}'), A::Scroll(3), "Walkthrough", "scroll a long page down / up"),
        b(ch('{'), A::Scroll(-3), "Walkthrough", "scroll a long page down / up"),
        b(code(K::Esc), A::ToggleWalkthrough, "Walkthrough", "close the walkthrough").hint(5, "close"),
    ]
}

/// Bindings while the scene panel has the keys (checked before the others; keys it does not
/// bind keep their normal meaning).
pub fn nodes() -> Vec<Binding> {
    use Action as A;
    use KeyCode as K;
    const G: &str = "Scene panel (after n)";
    vec![
        b(code(K::Up), A::SelectStep(-1), G, "select the previous / next node").hint(0, "select"),
        b(code(K::Down), A::SelectStep(1), G, "select the previous / next node").hint(0, "select"),
        b(ch('k'), A::SelectStep(-1), G, "select the previous / next node"),
        b(ch('j'), A::SelectStep(1), G, "select the previous / next node"),
        b(code(K::PageUp), A::SelectStep(-10), G, "up / down ten rows"),
        b(code(K::PageDown), A::SelectStep(10), G, "up / down ten rows"),
        b(code(K::Home), A::SelectEdge(false), G, "first / last row"),
        b(code(K::End), A::SelectEdge(true), G, "first / last row"),
        b(
            code(K::Left),
            A::ExpandSelected(false),
            G,
            "fold (or go to the parent) / unfold (or go to the first child)",
        )
        .hint(1, "fold"),
        b(
            code(K::Right),
            A::ExpandSelected(true),
            G,
            "fold (or go to the parent) / unfold (or go to the first child)",
        )
        .hint(1, "fold"),
        b(
            ch('h'),
            A::ExpandSelected(false),
            G,
            "fold (or go to the parent) / unfold (or go to the first child)",
        ),
        b(
            ch('l'),
            A::ExpandSelected(true),
            G,
            "fold (or go to the parent) / unfold (or go to the first child)",
        ),
        b(code(K::Char(' ')), A::ToggleExpand, G, "fold / unfold"),
        b(code(K::Enter), A::FrameNode(None), G, "frame the selected node in the viewport"),
        b(ch('F'), A::FrameNode(None), G, "frame the selected node in the viewport").hint(2, "frame"),
        b(ch('v'), A::ToggleHidden, G, "hide / show the selected node and those below it").hint(3, "hide"),
        b(ch('i'), A::Isolate(None), G, "isolate: hide every other node").hint(4, "isolate"),
        b(ch('u'), A::ShowAll, G, "show every node again").hint(5, "show all"),
        b(ch('g'), A::SelectHitNode, G, "select the hit triangle's node").hint(6, "hit node"),
        b(code(K::Esc), A::ToggleNodeKeys, G, "give the keys back to the viewer").hint(7, "back"),
        b(ch('n'), A::ToggleNodeKeys, G, "give the keys back to the viewer"),
    ]
}

/// The action a key triggers in normal mode (with the walkthrough open when `walk`), in the
/// default keymap.
pub fn lookup(key: &Key, walk: bool) -> Option<Action> {
    Keymap::default().lookup(key, walk)
}

/// The action a key triggers in the app's current mode, in the app's keymap.
pub fn action_for(app: &super::App, key: &Key) -> Option<Action> {
    match app.input.mode {
        super::Mode::Command => command_line(key),
        super::Mode::Help => help(key),
        super::Mode::Normal if app.nav.keys => {
            find(&app.keymap.nodes, key).or_else(|| app.keymap.lookup(key, app.walk.is_some()))
        }
        super::Mode::Normal => quiz_key(app, key).or_else(|| app.keymap.lookup(key, app.walk.is_some())),
    }
}

/// While a practice or predict question is open, the keys that type its answer (digits,
/// `. - + /`, `r`, the letters of hit and miss, and `b g s t` for a failing condition), Enter
/// (check), Backspace, `?` (reveal)
/// and `u` (undo, also once the question is settled). Every other key keeps its meaning.
fn quiz_key(app: &super::App, key: &Key) -> Option<Action> {
    let w = app.walk.as_ref()?;
    w.quiz.as_ref()?;
    let open = w.open_question().is_some();
    if key.mods.ctrl || key.mods.alt {
        return None;
    }
    let k = match key.code {
        KeyCode::Char('u') => AnswerKey::Undo,
        KeyCode::Char('?') if open => AnswerKey::Reveal,
        KeyCode::Enter if open => AnswerKey::Submit,
        KeyCode::Backspace if open => AnswerKey::Backspace,
        KeyCode::Char(c) if open && (c.is_ascii_digit() || ".-+/rRhitmsbgHITMSBG".contains(c)) => {
            AnswerKey::Char(c)
        }
        _ => return None,
    };
    Some(Action::Answer(k))
}

fn find(table: &[Binding], key: &Key) -> Option<Action> {
    table.iter().find(|b| b.key == *key).map(|b| b.action.clone())
}

/// The viewer's three tables (normal, walkthrough, scene panel), the defaults or remapped by
/// a config file; help and the status line's hints are drawn from them.
#[derive(Debug, Clone, PartialEq)]
pub struct Keymap {
    /// The normal-mode bindings.
    pub normal: Vec<Binding>,
    /// The walkthrough's (checked first while it is open).
    pub walkthrough: Vec<Binding>,
    /// The scene panel's (checked first while it has the keys).
    pub nodes: Vec<Binding>,
}

impl Default for Keymap {
    fn default() -> Keymap {
        Keymap { normal: normal(), walkthrough: walkthrough(), nodes: nodes() }
    }
}

/// Why a remapping cannot be applied: which move (its index in the list) and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemapError {
    /// The move at fault.
    pub index: usize,
    /// What is wrong, as a sentence.
    pub message: String,
}

impl Keymap {
    /// The default keymap with each `(new, old)` move applied: in every table, what `old`
    /// does is done by `new` instead, and `old` is free. The moves happen at once, so two
    /// keys can swap. A key that is no key of the viewer, a key moved twice, or a new key that
    /// would do two things in one table is an error naming the move.
    pub fn remapped(moves: &[(Key, Key)]) -> Result<Keymap, RemapError> {
        let mut map = Keymap::default();
        let err = |index, message| Err(RemapError { index, message });
        for (i, (new, old)) in moves.iter().enumerate() {
            if !map.tables().iter().any(|t| t.iter().any(|b| b.key == *old)) {
                return err(i, format!("{old} is no key of the viewer (see ? for the keys)"));
            }
            if let Some(j) = moves[..i].iter().position(|(_, o)| o == old) {
                return err(i, format!("{old} is moved twice (also to {})", moves[j].0));
            }
            if let Some(j) = moves[..i].iter().position(|(n, _)| n == new) {
                return err(i, format!("{new} is given two jobs (also {}'s)", moves[j].1));
            }
        }
        for table in [&mut map.normal, &mut map.walkthrough, &mut map.nodes] {
            for b in table.iter_mut() {
                if let Some((new, _)) = moves.iter().find(|(_, old)| *old == b.key) {
                    b.key = *new;
                } else if let Some((i, (new, old))) = moves.iter().enumerate().find(|(_, (n, _))| *n == b.key)
                {
                    // Bound here and not moved away: the new key would do two things.
                    return err(
                        i,
                        format!(
                            "{new} already does \"{}\" here: move it first (to take {old}'s job)",
                            b.help
                        ),
                    );
                }
            }
        }
        Ok(map)
    }

    fn tables(&self) -> [&[Binding]; 3] {
        [&self.normal, &self.walkthrough, &self.nodes]
    }

    /// The action `key` triggers in normal mode (with the walkthrough open when `walk`).
    pub fn lookup(&self, key: &Key, walk: bool) -> Option<Action> {
        let first = if walk { find(&self.walkthrough, key) } else { None };
        first.or_else(|| find(&self.normal, key))
    }

    /// The status line's hints: the scene panel's keys, the walkthrough's, or the viewer's;
    /// help (`?`) is in every one.
    pub fn status_hints(&self, node_keys: bool, walk: bool) -> Vec<(String, &'static str)> {
        let table = match (node_keys, walk) {
            (true, _) => &self.nodes,
            (false, true) => &self.walkthrough,
            (false, false) => return hints(&[&self.normal]),
        };
        let help: Vec<Binding> =
            self.normal.iter().filter(|b| b.action == Action::ToggleHelp).cloned().collect();
        hints(&[table, &help])
    }

    /// Every binding, in help order (normal, scene panel, walkthrough).
    pub fn all(&self) -> impl Iterator<Item = &Binding> {
        self.normal.iter().chain(&self.nodes).chain(&self.walkthrough)
    }
}

/// The action a key triggers while the command line is open.
pub fn command_line(key: &Key) -> Option<Action> {
    use Action as A;
    let m = key.mods;
    Some(match key.code {
        KeyCode::Char('c') | KeyCode::Char('g') if m.ctrl => A::CommandCancel,
        KeyCode::Char(c) if !m.ctrl && !m.alt => A::CommandInsert(c),
        KeyCode::Enter => A::CommandSubmit,
        KeyCode::Esc => A::CommandCancel,
        KeyCode::Tab => A::CommandComplete(1),
        KeyCode::BackTab => A::CommandComplete(-1),
        KeyCode::Backspace => A::CommandBackspace,
        KeyCode::Delete => A::CommandDelete,
        KeyCode::Left => A::CommandCursor(-1),
        KeyCode::Right => A::CommandCursor(1),
        KeyCode::Home => A::CommandHomeEnd(false),
        KeyCode::End => A::CommandHomeEnd(true),
        KeyCode::Up => A::CommandHistory(-1),
        KeyCode::Down => A::CommandHistory(1),
        _ => return None,
    })
}

/// The action a key triggers while help is open.
pub fn help(key: &Key) -> Option<Action> {
    use Action as A;
    Some(match key.code {
        KeyCode::Esc | KeyCode::Char('q') | KeyCode::Char('?') => A::ToggleHelp,
        KeyCode::Char('c') if key.mods.ctrl => A::Quit,
        KeyCode::Down | KeyCode::Char('j') => A::Scroll(1),
        KeyCode::Up | KeyCode::Char('k') => A::Scroll(-1),
        KeyCode::PageDown | KeyCode::Char(' ') => A::Scroll(10),
        KeyCode::PageUp => A::Scroll(-10),
        KeyCode::Home => A::Scroll(i32::MIN / 2),
        KeyCode::End => A::Scroll(i32::MAX / 2),
        _ => return None,
    })
}

/// The commands of the command line, for help: (syntax, meaning).
pub const COMMANDS: &[(&str, &str)] = &[
    (":ray ox,oy,oz dx,dy,dz", "set r and d exactly"),
    (":origin x,y,z", "set r"),
    (":dir x,y,z", "set d (kept as given, never normalised)"),
    (":tri N", "focus triangle N (global index) and keep it"),
    (":tri node/mesh/primitive/local", "focus a triangle by its origin"),
    (":tri next|prev", "next / previous triangle of the focus mesh instance"),
    (":tri A B C", "replace the scene by the triangle a, b, c (each X,Y,Z; fractions allowed)"),
    (":along next|prev", "next / previous triangle the ray crosses (Tab / S-Tab)"),
    (":hit", "follow the closest hit again"),
    (":aim", "aim d at the focus triangle's centroid"),
    (":cam ex,ey,ez tx,ty,tz [fov]", "place the camera (eye, target, vertical fov in degrees)"),
    (":frame", "frame the whole scene"),
    (":view ray|free", "look along the ray, or the free camera"),
    (":view camera N", "look through the file's camera N (no N: list them)"),
    (":view next", "the next camera of the file, then the free camera"),
    (":ray camera N", "r at camera N, d along its view (|d| kept)"),
    (":scene N|next|prev", "show another scene of the file"),
    (":tree [on|off|keys]", "the scene panel; keys: select nodes in it"),
    (":node N|hit", "select node N, or the hit triangle's node"),
    (":find node NAME", "select the node named NAME (or containing it) and frame it"),
    (":frame node [N]", "frame node N (or the selected one)"),
    (":hide [N]", "hide node N (or the selected one) and those below it"),
    (":show [N]|all", "show node N (or the selected one), or every node"),
    (":isolate [N]", "hide every node but N (or the selected one) and those below it"),
    (":expand [N|all]", "unfold the selected node, node N or every node"),
    (":collapse [N|all]", "fold the selected node, node N or every node"),
    (":reset ray|camera", "reset the ray or the camera"),
    (":rules assignment|standard", "ignore t ≥ 0 (assignment) or require it"),
    (":anim on|off", "the assignment's animation"),
    (":tick N", "advance the animation by N ticks (30 per second)"),
    (":step fine|coarse", "step size for aiming"),
    (":mode halfblock|braille|ascii", "render mode"),
    (":shade [material|flat|normals|triangle-id|depth]", "what surfaces show (alone: the next)"),
    (":alpha on|off", "the hit test passes MASK cut-outs (off: triangles only)"),
    (":color truecolor|256|16|mono", "colour depth"),
    (":theme dark|light", "the panels' colours for a dark or light terminal background"),
    (":warnings", "what the load skipped or approximated (also at the top of this help)"),
    (":grid on|off", "ground grid"),
    (":panel on|off", "system panel"),
    (":walk [on|off]", "the step-by-step walkthrough"),
    (":practice [on|off]", "walkthrough practice: you do the elimination"),
    (":predict [on|off]", "walkthrough predict: say each result first"),
    (":answer TEXT", "answer the open practice or predict question"),
    (":sweep [on|off|next|prev]", "the rotation sweep; next / prev turn d to a transition"),
    (":signs [on|off]", "the sign map across the plane: the edge lines and the regions"),
    (":fractions [on|off]", "walkthrough: exact fractions or decimals"),
    (":precision N", "walkthrough: decimals with N places (0 to 17)"),
    (":method elimination|cramer", "walkthrough: Gaussian elimination or Cramer's rule"),
    (":page next|prev|first|last", "walkthrough: move between its steps"),
    (":export FILE.md|FILE.tex", "write the walkthrough as Markdown or LaTeX (:export! overwrites)"),
    (
        ":record start|stop",
        "record the session as a script: start FILE (:record! overwrites), stop writes it",
    ),
    (":help", "this help"),
    (":q", "quit"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_is_bound_twice() {
        let n = normal();
        for (i, a) in n.iter().enumerate() {
            for b in &n[i + 1..] {
                assert_ne!(a.key, b.key, "{} bound to {:?} and {:?}", a.key, a.action, b.action);
            }
        }
    }

    #[test]
    fn node_keys_are_bound_once_and_fall_through() {
        let n = nodes();
        for (i, a) in n.iter().enumerate() {
            for b in &n[i + 1..] {
                assert_ne!(a.key, b.key, "{} bound to {:?} and {:?}", a.key, a.action, b.action);
            }
        }
        assert!(nodes().iter().all(|b| b.key != Key::char('q') && b.key != Key::char('s')));
    }

    #[test]
    fn status_hints_are_the_bindings_flagged() {
        let viewer = status_hints(false, false);
        let text: Vec<String> = viewer.iter().map(|(k, l)| format!("{k} {l}")).collect();
        assert_eq!(
            text,
            [
                "←→↑↓ aim",
                "S-←→↑↓ move r",
                "hjkl orbit",
                "+- zoom",
                "Tab focus",
                "w walk",
                "a anim",
                ": cmd",
                "? help",
                "q quit"
            ]
        );
        let walk: Vec<String> = status_hints(false, true).iter().map(|(k, l)| format!("{k} {l}")).collect();
        assert_eq!(
            walk,
            [
                "Space next",
                "Bksp back",
                "Home/End ends",
                "e fractions",
                "C Cramer",
                "Esc close",
                "P practice",
                "Q predict",
                "? help"
            ]
        );
        // Each hinted key does what its table says in that state (walkthrough keys first).
        for (table, walk) in [(normal(), false), (walkthrough(), true)] {
            for b in table.iter().filter(|b| b.hint.is_some()) {
                assert_eq!(lookup(&b.key, walk), Some(b.action.clone()), "{}", b.key);
            }
        }
        let nodes_hints = status_hints(true, false);
        assert_eq!(nodes_hints.first().map(|(k, _)| k.as_str()), Some("↑↓"));
        assert_eq!(nodes_hints.last().map(|(k, l)| (k.as_str(), *l)), Some(("?", "help")));
    }

    #[test]
    fn walkthrough_keys_take_precedence() {
        assert_eq!(lookup(&Key::plain(KeyCode::Esc), true), Some(Action::ToggleWalkthrough));
        assert_eq!(lookup(&Key::plain(KeyCode::Esc), false), Some(Action::Message(ESC_AT_TOP.into())));
        assert_eq!(lookup(&Key::char('x'), true), Some(Action::MoveWorld(Axis::X, 1.0)));
    }
}
