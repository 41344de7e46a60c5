//! How plots look: the embedded font, the series palette, the viridis colour map and the
//! size scale of fonts and strokes.

use std::sync::OnceLock;

use plotters::prelude::RGBColor;
use plotters::style::{register_font, FontStyle};

use super::PlotError;

/// The embedded font (DejaVu Sans, see `assets/DejaVuSans-LICENSE.txt`).
pub(crate) static FONT_BYTES: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/DejaVuSans.ttf"));

/// Font family name used for every text drawn by this module.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the embedded font with plotters exactly once.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            // plotters looks fonts up by family name and falls back to the
            // Normal style, so one registration per family covers bold etc.
            for family in ["sans-serif", "serif", "monospace"] {
                register_font(family, FontStyle::Normal, FONT_BYTES)
                    .map_err(|_| "embedded font DejaVuSans.ttf is invalid".to_string())?;
            }
            Ok(())
        })
        .clone()
        .map_err(PlotError::Font)
}

/// Okabe–Ito colour-blind-friendly palette (yellow moved last: it is faint on white).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (230, 159, 0),   // orange
    (204, 121, 167), // reddish purple
    (86, 180, 233),  // sky blue
    (0, 0, 0),       // black
    (240, 228, 66),  // yellow
];

/// Colour of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Colour {
    /// Palette entry chosen by the series' position in its plot.
    #[default]
    Auto,
    /// Entry of [`PALETTE`] (taken modulo its length).
    Palette(usize),
    /// Explicit red, green, blue.
    Rgb(u8, u8, u8),
}

impl Colour {
    pub(super) fn resolve(self, index: usize) -> RGBColor {
        let (r, g, b) = match self {
            Colour::Auto => PALETTE[index % PALETTE.len()],
            Colour::Palette(i) => PALETTE[i % PALETTE.len()],
            Colour::Rgb(r, g, b) => (r, g, b),
        };
        RGBColor(r, g, b)
    }
}

/// Viridis anchors at 0, 0.1, …, 1 (matplotlib).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
    (189, 223, 38),
    (253, 231, 37),
];

/// Viridis-like colour map: `t` in [0, 1] (clamped; NaN maps to 0) to RGB.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Font and stroke scale for a panel of `w` × `h` pixels (1 at about 600 × 450).
pub(super) fn scale(w: u32, h: u32) -> f64 {
    (f64::from(w) / 600.0).min(f64::from(h) / 450.0).clamp(0.5, 4.0)
}
