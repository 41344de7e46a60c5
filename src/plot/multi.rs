//! Several line plots in a grid on one image.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{check_size, render, render_svg, save_figure, Figure, MIN_PANEL};
use super::error::DrawResult;
use super::{LinePlot, PlotError};

/// Line plots in a grid of `rows` by `cols`, row by row.
struct Grid<'a> {
    panels: &'a [LinePlot],
    rows: usize,
    cols: usize,
}

impl Figure for Grid<'_> {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        for (p, area) in self.panels.iter().zip(root.split_evenly((self.rows, self.cols))) {
            p.draw(&area)?;
        }
        Ok(())
    }
}

/// `panels` in a grid of `cols` columns on an image of `width` by `height`, checked.
fn grid(panels: &[LinePlot], cols: usize, width: u32, height: u32) -> Result<Grid<'_>, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty("no panels".into()));
    }
    if cols == 0 {
        return Err(PlotError::InvalidInput("cols must be at least 1".into()));
    }
    let cols = cols.min(panels.len());
    let rows = panels.len().div_ceil(cols);
    let (pw, ph) = (width / cols as u32, height / rows as u32);
    if pw < MIN_PANEL.0 || ph < MIN_PANEL.1 {
        check_size(width, height)?;
        return Err(PlotError::InvalidInput(format!(
            "panels of {pw}×{ph} px are smaller than {}×{} px",
            MIN_PANEL.0, MIN_PANEL.1
        )));
    }
    // Validate everything before drawing anything.
    for p in panels {
        p.ranges()?;
    }
    Ok(Grid { panels, rows, cols })
}

/// Renders `panels` in a grid of `cols` columns to an RGB buffer.
pub fn render_multi_rgb(panels: &[LinePlot], cols: usize, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    render(width, height, &grid(panels, cols, width, height)?)
}

/// Renders `panels` in a grid of `cols` columns as SVG text: the drawing of
/// [`render_multi_rgb`], on `width` by `height` user units.
pub fn render_multi_svg(panels: &[LinePlot], cols: usize, width: u32, height: u32) -> Result<String, PlotError> {
    render_svg(width, height, &grid(panels, cols, width, height)?)
}

/// Writes `panels` in a grid of `cols` columns (rows as needed) to one PNG, and the same
/// figure as SVG beside it (the name ending in `.svg`).
pub fn save_multi_png(
    panels: &[LinePlot],
    cols: usize,
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let g = grid(panels, cols, width, height).map_err(|e| super::canvas::relabel(e, path))?;
    save_figure(path, width, height, &g)
}
