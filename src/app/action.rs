//! Intents, not keys: everything the viewer can do, as data. Keys map to actions through the
//! keymap table; the command line parses into actions; `update` applies them.

use glam::DVec3;

use crate::render::{CellMode, ColorMode};
use crate::scene::TriangleOrigin;

/// A direction along one of the world axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// ±X.
    X,
    /// ±Y (glTF's up).
    Y,
    /// ±Z.
    Z,
}

/// A direction relative to the camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CamDir {
    /// Screen right.
    Right,
    /// Screen left.
    Left,
    /// Screen up.
    Up,
    /// Screen down.
    Down,
    /// Into the screen.
    Forward,
    /// Out of the screen.
    Back,
}

/// On/off settings, which a command sets (or toggles) by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// Assignment rules (true = t ≥ 0 ignored).
    AssignmentRules,
    /// The animation.
    Animation,
    /// Coarse steps.
    Coarse,
    /// The grid.
    Grid,
    /// The panel.
    Panel,
    /// View along the ray.
    ViewAlongRay,
    /// The walkthrough.
    Walkthrough,
    /// Exact fractions in the walkthrough.
    Fractions,
    /// The scene panel (node tree).
    ScenePanel,
    /// Cramer's rule instead of elimination in the walkthrough.
    Cramer,
    /// The rotation sweep in the panel.
    Sweep,
    /// The sign lines in the viewport.
    SignLines,
    /// Practice mode in the walkthrough (the student does the elimination).
    Practice,
    /// Predict mode in the walkthrough (the student says each result before it is shown).
    Predict,
    /// Rays pass where an alphaMode MASK material cuts its surface out (`:alpha`).
    Alpha,
}

/// A key on the quiz's answer line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnswerKey {
    /// A character of the answer.
    Char(char),
    /// Delete the last character.
    Backspace,
    /// Check the answer.
    Submit,
    /// Show the answer (counted as revealed).
    Reveal,
    /// Take back the last settled question.
    Undo,
}

/// Everything the viewer can do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Quit the viewer.
    Quit,
    /// Show the load's warnings (in the help overlay, at its top).
    ShowWarnings,
    /// Tab (+1) / Shift-Tab (−1) on the command line: complete the word typed.
    CommandComplete(i32),
    /// Suspend the viewer (Ctrl-Z): the terminal is restored, the shell's `fg` resumes it.
    Suspend,
    /// Rotate d about the world Y axis by one step (positive = counter-clockwise seen from +Y),
    /// keeping |d|.
    Yaw(f64),
    /// Tilt d up (positive) or down by one step, keeping |d| and its heading.
    Pitch(f64),
    /// Move r by one step along a world axis (sign gives the direction).
    MoveWorld(Axis, f64),
    /// Move r by one step along a camera axis.
    MoveCamera(CamDir),
    /// Switch between fine and coarse steps.
    ToggleStep,
    /// Put r and d back where they started.
    ResetRay,
    /// Point d at the focus triangle's centroid, keeping |d|.
    AimAtCentroid,
    /// Focus the next triangle along the ray (by t), wrapping around.
    CycleAlongRay(i32),
    /// Focus the triangle with the next (or previous) global index.
    FocusStep(i64),
    /// Focus triangle N (global index) and keep it while the ray moves.
    FocusTriangle(usize),
    /// Focus the triangle with this origin (node/mesh/primitive/local) and keep it.
    FocusByOrigin(TriangleOrigin),
    /// Replace the scene by one triangle with these vertices a, b, c (`:tri a b c`),
    /// keeping the ray.
    TypedTriangle([DVec3; 3]),
    /// Follow the closest hit again (the default focus).
    FollowHit,
    /// Ignore (or again require) t ≥ 0, as the assignment did.
    ToggleAssignmentRules,
    /// Start or stop the assignment's animation (d rotates about y at 90°/s).
    ToggleAnimation,
    /// Show or hide the rotation sweep (β, γ, t as d turns about y).
    ToggleSweep,
    /// Show or hide the focus triangle's edge lines across the plane.
    ToggleSignLines,
    /// Let the hit test pass cut-out (MASK) surfaces, or not.
    ToggleAlpha,
    /// Turn d to the next (+1) or previous (−1) transition of the rotation sweep.
    SweepJump(i32),
    /// Advance the animation clock by N ticks (30 ticks per second).
    Tick(u32),
    /// Orbit the camera around its target (yaw, pitch in degrees).
    Orbit(f64, f64),
    /// Pan the camera (fractions of the view height, right and up).
    Pan(f64, f64),
    /// Zoom by a factor (> 1 moves closer).
    Zoom(f64),
    /// Frame the whole scene.
    FrameAll,
    /// Put the camera back where it started.
    ResetCamera,
    /// Look from r along d (and back to the free camera).
    ToggleViewAlongRay,
    /// Cycle half-block → braille → ASCII.
    CycleRenderMode,
    /// Cycle true colour → 256 → 16 → monochrome.
    CycleColorMode,
    /// Render with this cell mode.
    SetCellMode(CellMode),
    /// Show surfaces this way (`None`: the next way).
    SetShading(Option<crate::render::Shading>),
    /// Render with this colour depth.
    SetColorMode(ColorMode),
    /// Choose the panels' colours for this terminal background.
    SetTheme(crate::render::color::Background),
    /// Turn a setting on (`Some(true)`), off, or over (`None`).
    Set(Setting, Option<bool>),
    /// Write the walkthrough shown to a file (`.md` or `.tex`; `force` overwrites).
    Export { path: String, force: bool },
    /// Start, stop or report the recording of the session (`:record`).
    Record(super::effect::RecordRequest),
    /// Show or hide the ground grid.
    ToggleGrid,
    /// Show or hide the system panel.
    TogglePanel,
    /// Open or close the help screen.
    ToggleHelp,
    /// Scroll the help screen or the walkthrough by N lines.
    Scroll(i32),
    /// Open the command line.
    OpenCommand,
    /// Type a character into the command line.
    CommandInsert(char),
    /// Delete the character before the cursor.
    CommandBackspace,
    /// Delete the character at the cursor.
    CommandDelete,
    /// Move the command-line cursor.
    CommandCursor(i32),
    /// Move the cursor to the start (false) or end (true).
    CommandHomeEnd(bool),
    /// Recall an older (−1) or newer (+1) command.
    CommandHistory(i32),
    /// Run the command line.
    CommandSubmit,
    /// Close the command line without running it.
    CommandCancel,
    /// Run a command given as text (what the command line does on Enter).
    Run(String),
    /// Set the ray exactly.
    SetRay { origin: DVec3, dir: DVec3 },
    /// Set the origin r exactly.
    SetOrigin(DVec3),
    /// Set the direction d exactly.
    SetDir(DVec3),
    /// Set the camera exactly (eye, target, vertical field of view in degrees).
    SetCamera { eye: DVec3, target: DVec3, fov: Option<f64> },
    /// Aim the ray from r through the viewport cell (column, row), e.g. a mouse click.
    AimThroughCell(u16, u16),
    /// The terminal has a new size.
    Resize(u16, u16),
    /// Enter or leave the walkthrough.
    ToggleWalkthrough,
    /// Walkthrough: next (+1) or previous (−1) step.
    WalkStep(i32),
    /// Walkthrough: jump to the first (false) or last (true) step.
    WalkJump(bool),
    /// Walkthrough: switch between decimals and exact fractions.
    ToggleFractions,
    /// Walkthrough: switch between elimination and Cramer's rule.
    ToggleMethod,
    /// Walkthrough: show decimals with the next number of places (2, 4, 6, … 15, wrapping).
    CyclePrecision,
    /// Walkthrough: show decimals with exactly N places (at most 17).
    SetPrecision(usize),
    /// Walkthrough: turn practice or predict mode on or off (opening the walkthrough).
    ToggleQuiz(crate::walkthrough::quiz::QuizMode),
    /// Walkthrough quiz: a key of the answer line.
    Answer(AnswerKey),
    /// Walkthrough quiz: answer the open question with this text (`:answer TEXT`).
    AnswerText(String),
    /// Show a message in the status line (e.g. an error).
    Message(String),
    /// Focus the next (or previous) triangle of the focus triangle's mesh instance (its
    /// node's primitives), wrapping around within it.
    FocusInMesh(i64),
    /// Show or hide the scene panel (the node tree of the scene shown).
    ToggleScenePanel,
    /// Give the keys to the scene panel (opening it) for selecting nodes, or back to the
    /// viewer.
    ToggleNodeKeys,
    /// Scene panel: move the selection by N rows.
    SelectStep(i64),
    /// Scene panel: select the first (false) or last (true) row.
    SelectEdge(bool),
    /// Select node N in the scene panel (opening its ancestors).
    SelectNode(usize),
    /// Select the node of the hit triangle.
    SelectHitNode,
    /// Scene panel: list the selected node's children (true) or fold them away (false);
    /// folding a folded node selects its parent, unfolding an open one its first child.
    ExpandSelected(bool),
    /// Scene panel: fold or unfold the selected node.
    ToggleExpand,
    /// Unfold (true) or fold every node, or only node N.
    ExpandAll(Option<usize>, bool),
    /// Frame node N (or the selected node) and everything below it in the viewport.
    FrameNode(Option<usize>),
    /// Hide node N (or the selected node) and the nodes below it: the ray passes through
    /// them and they are not drawn (true), or show them again (false).
    SetHidden(Option<usize>, bool),
    /// Hide the selected node and the nodes below it, or show them if it is hidden.
    ToggleHidden,
    /// Hide every node except node N (or the selected node) and those below it.
    Isolate(Option<usize>),
    /// Show every node again.
    ShowAll,
    /// Select the first node named NAME (else whose name contains it), frame it and open
    /// the scene panel.
    FindNode(String),
    /// Show scene N of the file (reloading it and rebuilding the BVH).
    SwitchScene(usize),
    /// Show the next (+1) or previous (−1) scene of the file.
    CycleScene(i32),
    /// Look through the file's camera N (`None` lists the cameras).
    ViewCamera(Option<usize>),
    /// Look through the file's next camera; after the last one, the free camera again.
    CycleCamera,
    /// Back to the free camera (from a glTF camera or the view along the ray).
    ViewFree,
    /// Put r at the file's camera N and d along its view (−Z), keeping |d| (`None` lists
    /// the cameras).
    RayFromCamera(Option<usize>),
}
