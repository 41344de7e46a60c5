//! Several line plots in a grid on one image.

use std::path::Path;

use super::canvas::{check_png_path, check_size, relabel, render, write_png, MIN_PANEL};
use super::{LinePlot, PlotError};

/// Renders `panels` in a grid of `cols` columns to an RGB buffer.
pub fn render_multi_rgb(panels: &[LinePlot], cols: usize, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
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
    render(width, height, |root| {
        for (p, area) in panels.iter().zip(root.split_evenly((rows, cols))) {
            p.draw(&area)?;
        }
        Ok(())
    })
}

/// Writes `panels` in a grid of `cols` columns (rows as needed) to one PNG.
pub fn save_multi_png(
    panels: &[LinePlot],
    cols: usize,
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let path = path.as_ref();
    check_png_path(path)?;
    let rgb = render_multi_rgb(panels, cols, width, height).map_err(|e| relabel(e, path))?;
    write_png(path, width, height, &rgb)
}
