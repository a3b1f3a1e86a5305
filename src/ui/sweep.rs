//! The rotation sweep in the panel (`d`): β, γ, β + γ and t over the angle d turns about y
//! (a chart with the transitions as dotted lines and the current angle as a cursor), the
//! values at the cursor, and the transitions with the verdict on either side.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph};

use super::theme::Theme;
use crate::app::App;
use crate::geom::sweep::Sweep;

/// The chart's vertical range: β, γ, β + γ and t are drawn where they fall inside it.
const Y: [f64; 2] = [-2.0, 2.0];
/// Samples per degree.
const PER_DEGREE: usize = 2;

/// Draws the sweep into `area`.
pub fn draw(frame: &mut Frame, app: &App, th: &Theme, area: Rect) {
    let Some(sweep) = &app.sweep else {
        let text = "Rotation sweep: there is no focus triangle — aim at the scene, or pick one with :tri N.";
        frame.render_widget(
            Paragraph::new(Line::from(Span::styled(text, th.text))).wrap(Default::default()),
            area,
        );
        return;
    };
    let angle = app.aim.angle;
    let styles = [th.key, th.changed, th.pivot, th.heading];
    let n = |x: f64| crate::walkthrough::text::decimal(x, 3);
    let mut head = vec![
        Line::from(Span::styled("Rotation sweep: d turning about y through r", th.heading)),
        Line::from(match sweep.at(angle) {
            Some(v) => vec![
                Span::styled(format!("θ {:.2}°  ", angle), th.text),
                Span::styled(format!("β {}  ", n(v.beta)), styles[0]),
                Span::styled(format!("γ {}  ", n(v.gamma)), styles[1]),
                Span::styled(format!("β+γ {}  ", n(v.beta + v.gamma)), styles[2]),
                Span::styled(format!("t {}", n(v.t)), styles[3]),
            ],
            None => vec![Span::styled(format!("θ {:.2}°  d ∥ plane: no single point", angle), th.text)],
        }),
    ];
    head.push(Line::from(vec![
        Span::styled("β ", styles[0]),
        Span::styled("γ ", styles[1]),
        Span::styled("β+γ ", styles[2]),
        Span::styled("t", styles[3]),
        Span::styled("  ┆ transition  │ now  (y: −2…2)", th.dim),
    ]));
    let transitions: Vec<Line> = sweep
        .transitions
        .iter()
        .map(|t| {
            let verdict = |hit: bool| if hit { "HIT" } else { "MISS" };
            let flips = t.hit.0 != t.hit.1;
            Line::from(vec![
                Span::styled(format!("{:>7.2}° ", t.angle), th.text),
                Span::styled(format!("{:<13}", t.crossing.short()), th.dim),
                Span::styled(
                    format!("{}→{}", verdict(t.hit.0), verdict(t.hit.1)),
                    if flips { if t.hit.1 { th.good } else { th.bad } } else { th.dim },
                ),
            ])
        })
        .collect();
    let hint = Line::from(vec![
        Span::styled("D", th.key),
        Span::styled(" next transition  ", th.dim),
        Span::styled(":sweep prev", th.key),
        Span::styled("  ", th.dim),
        Span::styled("d", th.key),
        Span::styled(" close", th.dim),
    ]);
    let list_rows = (transitions.len() as u16 + 1).min(area.height.saturating_sub(head.len() as u16 + 6));
    let chart_rows = area.height.saturating_sub(head.len() as u16 + list_rows);
    let head_area = Rect { height: (head.len() as u16).min(area.height), ..area };
    frame.render_widget(Paragraph::new(head), head_area);
    if chart_rows >= 4 {
        let chart_area = Rect { y: head_area.bottom(), height: chart_rows, ..area };
        draw_chart(frame, sweep, angle, th, &styles, chart_area);
    }
    let mut list: Vec<Line> = Vec::new();
    if transitions.is_empty() {
        list.push(Line::from(Span::styled("No condition changes sign as d turns.", th.dim)));
    }
    list.extend(transitions);
    list.truncate(list_rows.saturating_sub(1) as usize);
    list.push(hint);
    let list_area =
        Rect { y: area.bottom().saturating_sub(list.len() as u16), height: list.len() as u16, ..area };
    frame.render_widget(Paragraph::new(list), list_area);
}

fn draw_chart(frame: &mut Frame, sweep: &Sweep, angle: f64, th: &Theme, styles: &[Style; 4], area: Rect) {
    let mut curves: [Vec<(f64, f64)>; 4] = Default::default();
    for i in 0..=360 * PER_DEGREE {
        let deg = i as f64 / PER_DEGREE as f64;
        let Some(v) = sweep.at(deg) else { continue };
        for (k, y) in [v.beta, v.gamma, v.beta + v.gamma, v.t].into_iter().enumerate() {
            if (Y[0]..=Y[1]).contains(&y) {
                curves[k].push((deg, y));
            }
        }
    }
    let steps = 40;
    let column = |x: f64| -> Vec<(f64, f64)> {
        (0..=steps).map(|i| (x, Y[0] + (Y[1] - Y[0]) * i as f64 / steps as f64)).collect()
    };
    let dotted: Vec<(f64, f64)> = sweep.transitions.iter().flat_map(|t| column(t.angle)).step_by(2).collect();
    let levels: Vec<(f64, f64)> =
        (0..=180).flat_map(|i| [(i as f64 * 2.0, 0.0), (i as f64 * 2.0, 1.0)]).collect();
    let cursor = [(angle, Y[0]), (angle, Y[1])];
    let mut sets = vec![
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Scatter).style(th.dim).data(&levels),
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Scatter).style(th.dim).data(&dotted),
    ];
    for (k, c) in curves.iter().enumerate() {
        sets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Scatter)
                .style(styles[k])
                .data(c),
        );
    }
    sets.push(
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(th.bad).data(&cursor),
    );
    let chart = Chart::new(sets)
        .x_axis(
            Axis::default().bounds([0.0, 360.0]).style(th.dim).labels(["0°", "90°", "180°", "270°", "360°"]),
        )
        .y_axis(Axis::default().bounds(Y).style(th.dim).labels(["-2", "0", "2"]))
        .legend_position(None);
    frame.render_widget(chart, area);
}
