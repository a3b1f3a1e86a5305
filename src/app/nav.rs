//! Scene navigation: the scene panel's tree state (expansion, selection, scrolling), hidden
//! nodes, and finding nodes and triangles. `update` hands it the navigation actions;
//! `ui::tree` draws [`Nav`].

use glam::DVec3;

use super::camera::frame_camera;
use super::layout::PanelStyle;
use super::update::{Change, error, info};
use super::{Action, App, Focus, ViewMode};
use crate::scene::{Bounds, Hit, NodeTree, Scene, TriangleMask};

/// Trees with at most this many nodes open fully expanded; larger ones show their roots'
/// children, and the hit node's ancestors open as the ray finds it.
const EXPAND_ALL_UP_TO: usize = 200;

/// Lines above the node rows: scene, counts, hidden state, key hints, column heads.
pub const HEADER_LINES: usize = 5;
/// Lines below the node rows describing the selected node, when the panel is tall enough.
pub const DETAIL_LINES: usize = 8;
/// The panel must be at least this tall (inside) to show the details.
const DETAILS_FROM: usize = 18;

/// The scene panel's state and the hidden nodes.
#[derive(Debug, Clone, Default)]
pub struct Nav {
    /// The node tree of the scene shown.
    pub tree: NodeTree,
    /// The scene panel is shown.
    pub show: bool,
    /// The scene panel has the keys (selection mode) instead of the viewer.
    pub keys: bool,
    /// Per node: its children are listed.
    pub expanded: Vec<bool>,
    /// The rows listed, top to bottom: nodes whose ancestors are all expanded, in walk order.
    pub rows: Vec<usize>,
    /// The selected node.
    pub selected: Option<usize>,
    /// The first row shown.
    pub scroll: usize,
    /// Per node: its own triangles are hidden (not hit by the ray, not drawn).
    pub hidden: Vec<bool>,
    /// The triangles of hidden nodes; `None` when no hidden node has triangles.
    pub mask: Option<TriangleMask>,
    /// Bumped whenever `mask` changes (the cached render records the one it used).
    pub mask_generation: u64,
    /// The node of the closest hit.
    pub hit_node: Option<usize>,
    /// The nearest hidden triangle in front of the visible hit (or along a ray that hits
    /// nothing visible): the ray passes through a hidden node there.
    pub through_hidden: Option<Hit>,
    /// The hit node whose ancestors were last opened automatically.
    auto_opened: Option<usize>,
}

impl Nav {
    /// The navigation state for a freshly loaded scene.
    pub fn new(scene: &Scene) -> Nav {
        let tree = NodeTree::new(scene);
        let n = scene.document.nodes.len();
        let expanded = if tree.order.len() <= EXPAND_ALL_UP_TO {
            vec![true; n]
        } else {
            (0..n).map(|i| tree.pos[i].is_some() && tree.depth[i] == 0).collect()
        };
        let mut nav = Nav { tree, expanded, hidden: vec![false; n], ..Nav::default() };
        nav.rebuild_rows();
        nav.selected = nav.rows.first().copied();
        nav
    }

    /// Lists the rows again after the expansion changed: a walk over the pre-order that
    /// jumps over collapsed subtrees.
    pub fn rebuild_rows(&mut self) {
        self.rows.clear();
        let order = &self.tree.order;
        let mut i = 0;
        while i < order.len() {
            let n = order[i];
            self.rows.push(n);
            i = if self.expanded[n] { i + 1 } else { self.tree.end[n] };
        }
    }

    /// Opens `node`'s ancestors so that it is listed; true when something opened.
    fn reveal(&mut self, node: usize) -> bool {
        let mut changed = false;
        let ancestors: Vec<usize> = self.tree.ancestors(node).collect();
        for a in ancestors {
            changed |= !self.expanded[a];
            self.expanded[a] = true;
        }
        if changed {
            self.rebuild_rows();
        }
        changed
    }

    /// How many nodes are hidden.
    pub fn hidden_count(&self) -> usize {
        self.hidden.iter().filter(|h| **h).count()
    }

    /// The row of `node`, if listed.
    pub fn row_of(&self, node: usize) -> Option<usize> {
        self.rows.iter().position(|r| *r == node)
    }

    /// The node has children in the scene shown.
    pub fn has_children(&self, node: usize) -> bool {
        self.tree.pos[node].is_some_and(|p| self.tree.end[node] > p + 1)
    }
}

/// Node rows that fit a scene panel of `height` lines inside its border, and whether the
/// details of the selected node fit below them.
pub fn list_rows(height: usize) -> (usize, bool) {
    let details = height >= DETAILS_FROM;
    let fixed = HEADER_LINES + if details { DETAIL_LINES } else { 0 };
    (height.saturating_sub(fixed), details)
}

/// The scene panel's inside height for its rectangle and style (the panel below the
/// viewport has a top border).
pub fn inner_height(height: u16, style: PanelStyle) -> usize {
    match style {
        PanelStyle::Below => height.saturating_sub(1) as usize,
        _ => height as usize,
    }
}

/// Applies a navigation action.
pub(super) fn apply(app: &mut App, action: Action) -> Change {
    let change = match action {
        Action::ToggleScenePanel | Action::ToggleNodeKeys | Action::FrameNode(_) | Action::FindNode(_) => {
            Change::VIEW
        }
        Action::SetHidden(..) | Action::ToggleHidden | Action::Isolate(_) | Action::ShowAll => Change::QUERY,
        _ => Change::NONE,
    };
    match action {
        Action::ToggleScenePanel => toggle_panel(app),
        Action::ToggleNodeKeys => toggle_keys(app),
        Action::SelectStep(step) => select_step(app, step),
        Action::SelectEdge(end) => select_edge(app, end),
        Action::SelectNode(n) => select(app, n),
        Action::SelectHitNode => select_hit(app),
        Action::ExpandSelected(open) => expand(app, open),
        Action::ToggleExpand => toggle_expand(app),
        Action::ExpandAll(node, open) => expand_all(app, node, open),
        Action::FrameNode(node) => frame_node(app, node),
        Action::FindNode(name) => find_node(app, &name),
        Action::SetHidden(node, hide) => set_hidden(app, node, hide, false),
        Action::ToggleHidden => set_hidden(app, None, true, true),
        Action::Isolate(node) => isolate(app, node),
        Action::ShowAll => show_all(app),
        other => unreachable!("not a navigation action: {other:?}"),
    }
    change
}

/// After the hit changed: the hit node is highlighted, its ancestors and itself opened, and
/// (unless the panel has the keys) it becomes the selection; the list scrolls to what matters.
pub(super) fn after_hit(app: &mut App) {
    let nav = &mut app.nav;
    nav.hit_node = app.query.closest.map(|h| app.world.scene().origin(h.triangle).node);
    if nav.hit_node != nav.auto_opened {
        nav.auto_opened = nav.hit_node;
        if let Some(n) = nav.hit_node {
            let was_open = nav.expanded[n];
            nav.expanded[n] = true;
            if !nav.reveal(n) && !was_open {
                nav.rebuild_rows();
            }
            if !nav.keys {
                nav.selected = Some(n);
            }
        }
    }
}

/// Scrolls the list so that the selection (or, without one, the hit node) is in view.
pub(super) fn follow(app: &mut App) {
    let Some((rect, style)) = app.areas().tree else { return };
    let (rows, _) = list_rows(inner_height(rect.height, style));
    let nav = &mut app.nav;
    if rows == 0 {
        return;
    }
    if let Some(row) = nav.selected.or(nav.hit_node).and_then(|n| nav.row_of(n)) {
        if row < nav.scroll {
            nav.scroll = row;
        } else if row >= nav.scroll + rows {
            nav.scroll = row + 1 - rows;
        }
    }
    nav.scroll = nav.scroll.min(nav.rows.len().saturating_sub(rows));
}

/// The hidden triangles again, after `hidden` changed.
fn remask(app: &mut App) {
    let nav = &mut app.nav;
    let mask = TriangleMask::of_instances(app.world.scene(), |p| nav.hidden[p.node as usize]);
    nav.mask = (!mask.is_empty()).then_some(mask);
    nav.mask_generation += 1;
}

/// The node an action names, or the selection.
fn target(app: &mut App, node: Option<usize>, what: &str) -> Option<usize> {
    let n = match node.or(app.nav.selected) {
        Some(n) => n,
        None => {
            error(app, &format!("{what}: no node selected"));
            return None;
        }
    };
    if app.nav.tree.pos.get(n).copied().flatten().is_none() {
        let total = app.world.scene().document.nodes.len();
        error(
            app,
            &if n < total {
                format!("{what}: node {n} is not in the scene shown")
            } else {
                format!("{what}: node {n} does not exist (the file has {total} nodes)")
            },
        );
        return None;
    }
    Some(n)
}

fn label(app: &App, node: usize) -> String {
    match app.world.scene().document.nodes[node].name.as_deref() {
        Some(n) if !n.is_empty() => format!("node {node} \"{}\"", crate::safe::safe(n)),
        _ => format!("node {node}"),
    }
}

/// Shows or hides the scene panel.
fn toggle_panel(app: &mut App) {
    app.nav.show = !app.nav.show;
    if !app.nav.show {
        app.nav.keys = false;
    }
}

/// Gives the keys to the scene panel (opening it) or back to the viewer.
fn toggle_keys(app: &mut App) {
    if app.nav.show {
        app.nav.keys = !app.nav.keys;
    } else {
        app.nav.show = true;
        app.nav.keys = true;
    }
    if app.nav.keys && app.nav.selected.is_none() {
        app.nav.selected = app.nav.hit_node.or(app.nav.rows.first().copied());
    }
}

/// Moves the selection by `step` rows (clamped to the list).
fn select_step(app: &mut App, step: i64) {
    let nav = &mut app.nav;
    if nav.rows.is_empty() {
        return;
    }
    let cur = nav.selected.and_then(|n| nav.row_of(n)).unwrap_or(0) as i64;
    let row = (cur + step).clamp(0, nav.rows.len() as i64 - 1) as usize;
    nav.selected = Some(nav.rows[row]);
}

/// Selects the first (false) or last (true) row.
fn select_edge(app: &mut App, end: bool) {
    let nav = &mut app.nav;
    nav.selected = if end { nav.rows.last() } else { nav.rows.first() }.copied();
}

/// Selects `node` (opening its ancestors so it is listed).
fn select(app: &mut App, node: usize) {
    let Some(n) = target(app, Some(node), ":node") else { return };
    app.nav.reveal(n);
    app.nav.selected = Some(n);
    info(app, &format!("selected {}", label(app, n)));
}

/// Selects the hit triangle's node.
fn select_hit(app: &mut App) {
    match app.nav.hit_node {
        Some(n) => select(app, n),
        None => error(app, "the ray hits no visible triangle"),
    }
}

/// Expands (true) or collapses the selected node; collapsing a node that is closed (or
/// has no children) selects its parent, expanding an open one selects its first child.
fn expand(app: &mut App, open: bool) {
    let Some(n) = app.nav.selected else { return };
    let nav = &mut app.nav;
    if open {
        if !nav.has_children(n) {
            return;
        }
        if nav.expanded[n] {
            nav.selected = nav.tree.pos[n].map(|p| nav.tree.order[p + 1]);
        } else {
            nav.expanded[n] = true;
            nav.rebuild_rows();
        }
    } else if nav.expanded[n] && nav.has_children(n) {
        nav.expanded[n] = false;
        nav.rebuild_rows();
    } else if let Some(p) = nav.tree.parent[n] {
        nav.selected = Some(p);
    }
}

/// Opens or closes the selected node's children.
fn toggle_expand(app: &mut App) {
    let Some(n) = app.nav.selected else { return };
    if app.nav.has_children(n) {
        app.nav.expanded[n] = !app.nav.expanded[n];
        app.nav.rebuild_rows();
    }
}

/// Opens or closes every node (`node` None) or one node's children.
fn expand_all(app: &mut App, node: Option<usize>, open: bool) {
    match node {
        None => {
            app.nav.expanded.iter_mut().for_each(|e| *e = open);
            if let Some(s) = app.nav.selected.filter(|_| !open) {
                // Keep the selection listed: its root.
                let root = app.nav.tree.ancestors(s).last().unwrap_or(s);
                app.nav.selected = Some(root);
            }
        }
        Some(n) => {
            let what = if open { ":expand" } else { ":collapse" };
            let Some(n) = target(app, Some(n), what) else { return };
            app.nav.reveal(n);
            app.nav.expanded[n] = open;
            app.nav.selected = Some(n);
        }
    }
    app.nav.rebuild_rows();
}

/// Hides (or shows) `node` and every node below it.
fn set_hidden(app: &mut App, node: Option<usize>, hide: bool, toggle: bool) {
    let what = if hide { ":hide" } else { ":show" };
    let Some(n) = target(app, node, what) else { return };
    let hide = if toggle { !app.nav.hidden[n] } else { hide };
    let Nav { tree, hidden, .. } = &mut app.nav;
    let below = tree.subtree(n).len() - 1;
    for &i in tree.subtree(n) {
        hidden[i] = hide;
    }
    remask(app);
    let below = if below > 0 { format!(" and the {below} below it") } else { String::new() };
    let text = if hide {
        format!("{}{below} hidden: the ray passes through", label(app, n))
    } else {
        format!("{}{below} shown", label(app, n))
    };
    info(app, &text);
}

/// Hides every node except `node` and those below it.
fn isolate(app: &mut App, node: Option<usize>) {
    let Some(n) = target(app, node, ":isolate") else { return };
    let mut others = 0;
    for &i in &app.nav.tree.order {
        let hide = !app.nav.tree.contains(n, i);
        app.nav.hidden[i] = hide;
        others += hide as usize;
    }
    remask(app);
    info(app, &format!("isolated {}: {others} other nodes hidden (u shows all)", label(app, n)));
}

/// Shows every node.
fn show_all(app: &mut App) {
    app.nav.hidden.iter_mut().for_each(|h| *h = false);
    remask(app);
    info(app, "every node shown");
}

/// The world bounds of the triangles of `node` and its descendants.
fn subtree_bounds(app: &App, node: usize) -> Option<Bounds> {
    let mut b: Option<Bounds> = None;
    for &n in app.nav.tree.subtree(node) {
        for i in app.nav.tree.triangles[n].clone() {
            for &v in &app.world.scene().triangles[i] {
                let p = app.world.scene().vertices[v as usize];
                b = Some(b.map_or(Bounds::point(p), |b| b.union(&Bounds::point(p))));
            }
        }
    }
    b
}

/// Frames `node` (or the selection) and everything below it in the viewport, keeping the
/// direction the camera looks from.
fn frame_node(app: &mut App, node: Option<usize>) {
    let Some(n) = target(app, node, ":frame node") else { return };
    let (center, diag) = match subtree_bounds(app, n) {
        Some(b) => (b.center(), b.diagonal()),
        None => (app.world.scene().document.nodes[n].world.w_axis.truncate(), 0.0),
    };
    let diag = if diag > 0.0 { diag } else { app.view.scale * 0.1 };
    let cam = app.view_camera();
    let from = cam.eye - cam.target;
    let from = if from.length() > 0.0 { from } else { DVec3::new(0.35, 0.3, 1.0) };
    let mut framed = frame_camera(center, diag, from, 45.0);
    framed.up = cam.up;
    app.view.mode = ViewMode::Free;
    app.view.camera = framed;
    info(app, &format!("framed {}", label(app, n)));
}

/// `:find node NAME`: the first node of the scene shown (walk order) named exactly `name`,
/// else the first whose name contains it (ignoring case); it is selected and framed and
/// the scene panel opens.
fn find_node(app: &mut App, name: &str) {
    let nodes = &app.world.scene().document.nodes;
    let named = |n: &usize| nodes[*n].name.as_deref();
    let exact: Vec<usize> = app.nav.tree.order.iter().copied().filter(|n| named(n) == Some(name)).collect();
    let found = if exact.is_empty() {
        let lower = name.to_lowercase();
        app.nav
            .tree
            .order
            .iter()
            .copied()
            .filter(|n| named(n).is_some_and(|s| s.to_lowercase().contains(&lower)))
            .collect()
    } else {
        exact
    };
    let Some(&n) = found.first() else {
        error(app, &format!(":find node {name}: no node of the scene shown has that name"));
        return;
    };
    app.nav.show = true;
    app.nav.reveal(n);
    app.nav.selected = Some(n);
    frame_node(app, Some(n));
    let more = if found.len() > 1 { format!(" (first of {} matches)", found.len()) } else { String::new() };
    info(app, &format!("found {}{more}: selected and framed", label(app, n)));
}

/// Focuses the next (or previous) triangle of the focus triangle's mesh instance (the
/// node's primitives), wrapping around within it.
pub(super) fn focus_in_mesh(app: &mut App, step: i64) {
    let Some(f) = app.query.focus else {
        error(app, "no focus triangle: aim at the scene or pick one with :tri N");
        return;
    };
    let node = app.world.scene().origin(f).node;
    let r = app.nav.tree.triangles[node].clone();
    if r.is_empty() {
        return;
    }
    let len = r.len() as i64;
    let next = r.start + ((f - r.start) as i64 + step).rem_euclid(len) as usize;
    app.aim.focus = Focus::Pinned(next);
    info(app, &format!("triangle {} of {len} in {}'s mesh", next - r.start + 1, label(app, node)));
}

/// The nearest hidden triangle in front of the visible hit — the closest hit over all
/// triangles, when it is a hidden one — for the panel and the status line.
pub(super) fn through_hidden(app: &App) -> Option<Hit> {
    let mask = app.nav.mask.as_ref()?;
    let all = app.world.closest_hit(&app.query.ray, app.query.rules, None)?;
    mask.contains(all.triangle).then_some(all)
}
