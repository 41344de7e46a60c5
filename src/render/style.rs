//! How scenes are drawn: picture size and view, and the colours of disks, bonds and text.

use crate::plot::viridis;

use super::{Rgb, View};

/// How a scene is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Image width (px).
    pub width: u32,
    /// The part of the plane shown; `None` fits the disks.
    pub view: Option<View>,
    /// The contact force drawn at the widest line (N/m); `None` uses 4 times the scene's
    /// mean. Fix it across the frames of an animation so that widths compare.
    pub force_scale: Option<f64>,
    /// Draw the force chains.
    pub contacts: bool,
    /// Fixed image height (px); `None` follows the view's aspect. The view is widened to fit.
    pub height: Option<u32>,
}

impl Default for Style {
    fn default() -> Self {
        Style { width: 640, view: None, force_scale: None, contacts: true, height: None }
    }
}

/// Colours of the pictures.
pub mod colours {
    use super::Rgb;
    /// Background.
    pub const BACKGROUND: Rgb = [255, 255, 255];
    /// Soil disks (and any group without its own colour).
    pub const SOIL: Rgb = [226, 212, 178];
    /// Bag disks.
    pub const BAG: Rgb = [120, 120, 128];
    /// Further groups.
    pub const OTHER: [Rgb; 3] = [[170, 200, 225], [200, 225, 170], [225, 180, 200]];
    /// The force-chain network.
    pub const CHAIN: Rgb = [150, 25, 25];
    /// Walls.
    pub const WALL: Rgb = [55, 55, 60];
    /// Broken bonds.
    pub const BROKEN: Rgb = [235, 30, 30];
    /// Text.
    pub const TEXT: Rgb = [20, 20, 20];
}

/// The fill of the disks of group `g` named `name`.
pub fn group_colour(g: u16, name: &str) -> Rgb {
    match name {
        "soil" => colours::SOIL,
        "bag" => colours::BAG,
        _ if g == 0 => colours::SOIL,
        _ => colours::OTHER[(g as usize - 1) % colours::OTHER.len()],
    }
}

/// The colour of a bond of tension `t` on a scale topping at `scale`.
pub fn tension_colour(t: f64, scale: f64) -> Rgb {
    let (r, g, b) = viridis(if scale > 0.0 { (t / scale).clamp(0.0, 1.0) } else { 0.0 });
    [r, g, b]
}
