//! Where things go on screen, as a pure function of the terminal size — shared by `update`
//! (which renders the viewport at the right pixel size) and `draw`.

use ratatui::layout::Rect;

/// How much room the system panel gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanelStyle {
    /// Beside the viewport, full detail.
    Side,
    /// Below the viewport, full detail in two columns.
    Below,
    /// Beside the viewport, the essentials only (small terminals).
    Compact,
}

/// The screen's regions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Areas {
    /// The rendered scene.
    pub viewport: Rect,
    /// The system panel (or the walkthrough), if shown.
    pub panel: Option<(Rect, PanelStyle)>,
    /// The scene panel (the node tree), if shown.
    pub tree: Option<(Rect, PanelStyle)>,
    /// Two status lines at the bottom.
    pub status: Rect,
}

/// Side panel width when wide, and the minimum viewport width next to it.
const SIDE_WIDTH: u16 = 46;
const COMPACT_WIDTH: u16 = 38;
const BELOW_HEIGHT: u16 = 17;
/// The scene panel's width when it sits beside the system panel.
const TREE_WIDTH: u16 = 44;

/// Lays out a `cols × rows` screen. Wide screens get the panel beside the viewport, tall ones
/// below it, small ones a compact panel beside it.
pub fn layout(cols: u16, rows: u16, show_panel: bool) -> Areas {
    layout_with(cols, rows, Shown { panel: show_panel, ..Shown::default() })
}

/// What is open besides the viewport.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Shown {
    /// The system panel (`p`).
    pub panel: bool,
    /// The scene panel (`s`).
    pub tree: bool,
    /// The walkthrough (`w`), which is drawn in the system panel's place.
    pub walk: bool,
}

/// [`layout`] with the scene panel too: beside the system panel when the screen is wide
/// enough for both and a viewport, otherwise in the system panel's place. The walkthrough
/// always appears: in the panel's place (even with the panel switched off, and before the
/// scene panel), or in the viewport's when there is no room for a panel.
pub fn layout_with(cols: u16, rows: u16, shown: Shown) -> Areas {
    let (show_panel, show_tree) = (shown.panel || shown.walk, shown.tree);
    let mut a = panels(cols, rows, show_panel || show_tree);
    if shown.walk && a.panel.is_none() {
        a.panel = Some((a.viewport, PanelStyle::Compact));
        a.viewport.width = 0;
        return a;
    }
    if !show_tree {
        return a;
    }
    match a.panel {
        Some((_, PanelStyle::Side)) if show_panel && a.viewport.width >= TREE_WIDTH + 54 => {
            a.viewport.width -= TREE_WIDTH;
            a.tree =
                Some((Rect { x: a.viewport.right(), width: TREE_WIDTH, ..a.viewport }, PanelStyle::Side));
        }
        _ if shown.walk => {}
        panel => {
            a.tree = panel;
            a.panel = None;
        }
    }
    a
}

fn panels(cols: u16, rows: u16, show_panel: bool) -> Areas {
    let status_h = 2.min(rows);
    let body_h = rows - status_h;
    let status = Rect::new(0, body_h, cols, status_h);
    let full = Rect::new(0, 0, cols, body_h);
    if !show_panel || cols < 20 || body_h < 4 {
        return Areas { viewport: full, panel: None, tree: None, status };
    }
    let (viewport, panel) = if cols >= SIDE_WIDTH + 54 && body_h >= 20 {
        split_side(full, SIDE_WIDTH, PanelStyle::Side)
    } else if body_h >= BELOW_HEIGHT + 14 && cols >= 60 {
        let vh = body_h - BELOW_HEIGHT;
        (Rect::new(0, 0, cols, vh), (Rect::new(0, vh, cols, BELOW_HEIGHT), PanelStyle::Below))
    } else {
        let w = COMPACT_WIDTH.min(cols / 2);
        split_side(full, w, PanelStyle::Compact)
    };
    Areas { viewport, panel: Some(panel), tree: None, status }
}

fn split_side(full: Rect, width: u16, style: PanelStyle) -> (Rect, (Rect, PanelStyle)) {
    let vw = full.width - width;
    (Rect::new(0, 0, vw, full.height), (Rect::new(vw, 0, width, full.height), style))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adapts_to_the_size() {
        let a = layout(80, 24, true);
        assert_eq!(a.panel.unwrap().1, PanelStyle::Compact);
        assert_eq!(a.viewport.width + a.panel.unwrap().0.width, 80);
        assert_eq!(a.status, Rect::new(0, 22, 80, 2));
        assert_eq!(layout(160, 48, true).panel.unwrap().1, PanelStyle::Side);
        assert_eq!(layout(90, 60, true).panel.unwrap().1, PanelStyle::Below);
        assert_eq!(layout(80, 24, false).panel, None);
        for (w, h) in [(1, 1), (0, 0), (5, 3), (300, 2)] {
            let a = layout(w, h, true);
            assert!(a.viewport.bottom() <= h && a.status.bottom() <= h);
        }
    }

    #[test]
    fn the_scene_panel_sits_beside_the_system_panel_when_wide() {
        let both = Shown { panel: true, tree: true, walk: false };
        let a = layout_with(160, 48, both);
        let (tree, _) = a.tree.unwrap();
        let (panel, _) = a.panel.unwrap();
        assert_eq!((a.viewport.right(), tree.right()), (tree.x, panel.x));
        assert_eq!(panel.right(), 160);
        assert!(a.viewport.width >= 54);
        // Narrower: it takes the system panel's place.
        for (w, h) in [(100, 30), (80, 24), (90, 60)] {
            let a = layout_with(w, h, both);
            assert_eq!(a.panel, None);
            assert_eq!(a.tree, layout(w, h, true).panel, "{w}x{h}");
        }
        let tree = Shown { tree: true, ..Shown::default() };
        assert_eq!(layout_with(100, 30, tree).tree, layout(100, 30, true).panel);
        assert_eq!(layout_with(100, 30, Shown { panel: true, ..Shown::default() }), layout(100, 30, true));
    }

    #[test]
    fn the_walkthrough_always_has_a_place() {
        for (w, h) in [(80, 24), (100, 30), (120, 40), (143, 40), (160, 48), (90, 60), (30, 10), (19, 5)] {
            for (panel, tree) in [(false, false), (true, false), (false, true), (true, true)] {
                let a = layout_with(w, h, Shown { panel, tree, walk: true });
                let (rect, _) = a.panel.unwrap_or_else(|| panic!("{w}x{h} {panel} {tree}: no walkthrough"));
                assert!(rect.width > 0 && rect.height > 0, "{w}x{h}");
                if let Some((t, _)) = a.tree {
                    assert!(t.right() <= rect.x || rect.right() <= t.x, "{w}x{h}: the scene panel overlaps");
                }
                assert!(
                    a.viewport.width == 0 || a.viewport.right() <= rect.x || a.viewport.bottom() <= rect.y
                );
            }
        }
    }
}
