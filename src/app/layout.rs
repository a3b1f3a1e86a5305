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
    /// Two status lines at the bottom.
    pub status: Rect,
}

/// Side panel width when wide, and the minimum viewport width next to it.
const SIDE_WIDTH: u16 = 46;
const COMPACT_WIDTH: u16 = 38;
const BELOW_HEIGHT: u16 = 17;

/// Lays out a `cols × rows` screen. Wide screens get the panel beside the viewport, tall ones
/// below it, small ones a compact panel beside it.
pub fn layout(cols: u16, rows: u16, show_panel: bool) -> Areas {
    let status_h = 2.min(rows);
    let body_h = rows - status_h;
    let status = Rect::new(0, body_h, cols, status_h);
    let full = Rect::new(0, 0, cols, body_h);
    if !show_panel || cols < 20 || body_h < 4 {
        return Areas { viewport: full, panel: None, status };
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
    Areas { viewport, panel: Some(panel), status }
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
}
