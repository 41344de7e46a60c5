//! The image itself: size checks, rendering a [`Figure`] into a white RGB buffer or into SVG
//! text (the same drawing on either backend), and writing PNG files with their SVG beside.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{de, DrawResult};
use super::style::ensure_font;
use super::PlotError;

/// Smallest accepted image side, in pixels.
pub(super) const MIN_SIDE: u32 = 64;
/// Largest accepted image side, in pixels.
pub(super) const MAX_SIDE: u32 = 16_384;
/// Smallest accepted panel size (width, height), in pixels.
pub(super) const MIN_PANEL: (u32, u32) = (120, 100);

/// Checks that both sides are within `MIN_SIDE..=MAX_SIDE` pixels.
pub(super) fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
    for (name, v) in [("width", width), ("height", height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(PlotError::InvalidInput(format!("image {name} {v} px is outside {MIN_SIDE}..={MAX_SIDE}")));
        }
    }
    Ok(())
}

/// Checks that `path` ends in `.png`.
pub(super) fn check_png_path(path: &Path) -> Result<(), PlotError> {
    let ok = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if ok {
        Ok(())
    } else {
        Err(PlotError::InvalidInput(format!("{} does not end in .png", path.display())))
    }
}

/// Something drawn on any plotters backend: the PNG and the SVG of a figure come from the
/// same drawing.
pub(super) trait Figure {
    /// Draws the figure on `root`, the whole image.
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Renders `figure` into a white RGB buffer.
pub(super) fn render<F: Figure>(width: u32, height: u32, figure: &F) -> Result<Vec<u8>, PlotError> {
    check_size(width, height)?;
    ensure_font()?;
    let draw_err = |message: String| PlotError::Draw { path: PathBuf::from("<memory>"), message };
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(de(e)))?;
        figure.draw_on(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(de(e)))?;
    }
    Ok(buf)
}

/// Renders `figure` as SVG text on a white ground (`width` by `height` user units).
pub(super) fn render_svg<F: Figure>(width: u32, height: u32, figure: &F) -> Result<String, PlotError> {
    check_size(width, height)?;
    ensure_font()?;
    let draw_err = |message: String| PlotError::Draw { path: PathBuf::from("<memory>"), message };
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(de(e)))?;
        figure.draw_on(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(de(e)))?;
    }
    Ok(text)
}

/// The SVG beside the PNG `png`: the same name ending in `.svg`.
pub fn svg_beside(png: &Path) -> PathBuf {
    png.with_extension("svg")
}

/// Writes `figure` as the PNG `path` and as SVG beside it ([`svg_beside`]); the files are
/// only touched once drawing succeeded.
pub(super) fn save_figure<F: Figure>(path: &Path, width: u32, height: u32, figure: &F) -> Result<(), PlotError> {
    check_png_path(path)?;
    let rgb = render(width, height, figure).map_err(|e| relabel(e, path))?;
    let svg_path = svg_beside(path);
    let svg = render_svg(width, height, figure).map_err(|e| relabel(e, &svg_path))?;
    write_png(path, width, height, &rgb)?;
    std::fs::write(&svg_path, svg).map_err(|e| PlotError::Draw { path: svg_path.clone(), message: e.to_string() })
}

/// Writes an RGB buffer as PNG; the file is only touched once drawing succeeded.
pub(super) fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), PlotError> {
    let err = |message: String| PlotError::Draw { path: path.to_path_buf(), message };
    let mut backend = BitMapBackend::new(path, (width, height));
    backend.blit_bitmap((0, 0), (width, height), rgb).map_err(|e| err(e.to_string()))?;
    backend.present().map_err(|e| err(e.to_string()))
}

/// Puts the real path into a drawing error raised on the in-memory buffer.
pub(super) fn relabel(e: PlotError, path: &Path) -> PlotError {
    match e {
        PlotError::Draw { message, .. } => PlotError::Draw { path: path.to_path_buf(), message },
        other => other,
    }
}
