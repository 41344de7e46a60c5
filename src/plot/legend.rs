//! Legends of line plots and the markers they share with the curves.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::error::{de, DrawResult};
use super::style::FONT;

/// Where the legend of a [`LinePlot`](super::LinePlot) goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Inside the plot, top left.
    UpperLeft,
    /// Inside the plot, top right.
    #[default]
    UpperRight,
    /// Inside the plot, bottom left.
    LowerLeft,
    /// Inside the plot, bottom right.
    LowerRight,
    /// Outside the plot, beside it on the right: never over a curve.
    Right,
    /// No legend.
    Hidden,
}

/// Marker shapes, cycled by series index so curves differ by more than colour.
#[derive(Clone, Copy)]
pub(super) enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
}

impl Marker {
    pub(super) fn for_index(i: usize) -> Self {
        [Marker::Circle, Marker::Square, Marker::Triangle, Marker::Cross][i % 4]
    }
}

/// One legend row.
pub(super) struct LegendEntry {
    pub(super) label: String,
    pub(super) colour: RGBColor,
    pub(super) line: bool,
    pub(super) dashed: bool,
    pub(super) marker: Option<Marker>,
}

/// Draws a legend box into `area` (pixel coordinates of the plotting area).
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    position: LegendPosition,
    s: f64,
) -> DrawResult {
    let px = |v: f64| (v * s).round().max(1.0) as i32;
    let font = TextStyle::from((FONT, px(14.0)).into_font()).color(&BLACK);
    let (aw, ah) = area.dim_in_pixel();
    let (aw, ah) = (aw as i32, ah as i32);
    let (lw, r) = (px(2.0) as u32, px(4.0));
    let half = px(15.0);
    let (pad, gap, row, m) = (px(7.0), px(8.0), px(20.0), px(10.0));
    let bw = legend_width(area, entries, s)? - 2 * m;
    let bh = 2 * pad + row * entries.len() as i32;
    let left = matches!(position, LegendPosition::UpperLeft | LegendPosition::LowerLeft);
    let upper = matches!(position, LegendPosition::UpperLeft | LegendPosition::UpperRight);
    let x0 = if left { m } else { aw - m - bw };
    let y0 = if upper { m } else { ah - m - bh };
    let rect = [(x0, y0), (x0 + bw, y0 + bh)];
    area.draw(&Rectangle::new(rect, WHITE.mix(0.85).filled())).map_err(de)?;
    area.draw(&Rectangle::new(rect, BLACK.mix(0.5).stroke_width(1))).map_err(de)?;
    for (k, e) in entries.iter().enumerate() {
        let cy = y0 + pad + row * k as i32 + row / 2;
        let cx = x0 + pad + half;
        let style = e.colour.stroke_width(lw);
        let ends = vec![(cx - half, cy), (cx + half, cy)];
        if e.line && e.dashed {
            area.draw(&DashedPathElement::new(ends, 2 * r + 1, r + 1, style)).map_err(de)?;
        } else if e.line {
            area.draw(&PathElement::new(ends, style)).map_err(de)?;
        }
        if let Some(marker) = e.marker {
            draw_marker(area, (cx, cy), marker, e.colour, lw, r)?;
        }
        let text_style = font.pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(e.label.clone(), (cx + half + gap, cy), text_style)).map_err(de)?;
    }
    Ok(())
}

/// The width in pixels of the legend of `entries` with its margins: the room
/// [`LegendPosition::Right`] takes beside the plot.
pub(super) fn legend_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    s: f64,
) -> Result<i32, String> {
    let px = |v: f64| (v * s).round().max(1.0) as i32;
    let font = TextStyle::from((FONT, px(14.0)).into_font()).color(&BLACK);
    let (half, pad, gap, m) = (px(15.0), px(7.0), px(8.0), px(10.0));
    let mut text_w = 0;
    for e in entries {
        let (w, _) = area.estimate_text_size(&e.label, &font).map_err(de)?;
        text_w = text_w.max(w as i32);
    }
    Ok(2 * m + 2 * pad + 2 * half + gap + text_w)
}

/// Draws one marker centred at pixel `c`.
pub(super) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    marker: Marker,
    colour: RGBColor,
    lw: u32,
    r: i32,
) -> DrawResult {
    let fill = colour.filled();
    match marker {
        Marker::Circle => area.draw(&Circle::new(c, r, fill)),
        Marker::Square => area.draw(&Rectangle::new([(c.0 - r + 1, c.1 - r + 1), (c.0 + r - 1, c.1 + r - 1)], fill)),
        Marker::Triangle => area.draw(&TriangleMarker::new(c, r + 1, fill)),
        Marker::Cross => area.draw(&Cross::new(c, r, colour.stroke_width(lw))),
    }
    .map_err(de)
}
