//! The colour bar beside a segment plot: the viridis scale with its ticks and caption.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use super::axes::tick_formatter;
use super::error::{de, DrawResult};
use super::style::{viridis, FONT};

/// Draws the viridis bar for values `v0..v1` with its ticks and the caption `label`
/// into `bar`, its margins matching the plot beside it.
pub(super) fn draw_colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    (v0, v1): (f64, f64),
    label: &str,
    margin: u32,
    top: u32,
    x_area: u32,
    s: f64,
) -> DrawResult {
    let px = |v: f64| (v * s).round().max(1.0) as u32;
    let (bw, _) = bar.dim_in_pixel();
    let strip = px(18.0).min(bw / 4).max(1);
    let desc_w = px(30.0).min(bw / 4);
    let right = bw.saturating_sub(strip + px(4.0) + desc_w);
    let mut chart: ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>> = ChartBuilder::on(bar)
        .margin_top(top)
        .margin_bottom(margin)
        .margin_left(px(4.0))
        .margin_right(desc_w)
        .x_label_area_size(x_area)
        .right_y_label_area_size(right)
        .build_cartesian_2d(0.0..1.0, v0..v1)
        .map_err(de)?;
    let fv = tick_formatter(v0, v1);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_labels(7)
        .y_label_formatter(&fv)
        .label_style((FONT, px(14.0)))
        .draw()
        .map_err(de)?;
    // The caption is drawn by hand: plotters puts a right-hand axis caption
    // on the very edge of the area, half clipped.
    if !label.is_empty() {
        let (_, y_mid) = chart.plotting_area().map_coordinate(&(0.5, 0.5 * (v0 + v1)));
        let (_, by) = bar.get_base_pixel();
        let style = TextStyle::from((FONT, px(16.0)).into_font())
            .color(&BLACK)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let x = bw as i32 - (desc_w / 2) as i32;
        bar.draw(&Text::new(label.to_string(), (x, y_mid - by), style)).map_err(de)?;
    }
    const STEPS: usize = 256;
    chart
        .draw_series((0..STEPS).map(|i| {
            let a = v0 + (v1 - v0) * i as f64 / STEPS as f64;
            let b = v0 + (v1 - v0) * (i + 1) as f64 / STEPS as f64;
            let (r, g, bl) = viridis((i as f64 + 0.5) / STEPS as f64);
            Rectangle::new([(0.0, a), (1.0, b)], RGBColor(r, g, bl).filled())
        }))
        .map_err(de)?;
    chart.plotting_area().draw(&Rectangle::new([(0.0, v0), (1.0, v1)], BLACK.stroke_width(1))).map_err(de)?;
    Ok(())
}
