//! Pictures of any state of any test, with no display: PNG and SVG stills, animated GIFs
//! of a run, and VTK PolyData series for ParaView.
//!
//! A [`Scene`] is what is worth drawing of a [`World`](crate::World) (disks by group,
//! compressive contact forces as a force-chain network, bonds with their tension, breaks,
//! walls, a caption).
//! [`draw`] lays it out into pixel-space [`Prim`]itives that every back end shares: the
//! anti-aliased rasteriser of [`raster`] (PNG, GIF frames), the SVG writer of [`svg`], and
//! the interactive demo's window. [`vtk`] writes the raw state for ParaView, and
//! [`observers`] hooks all of it into the lab tests (`--vtk`, `--animate`, `--snapshots`).

pub mod gif;
mod layout;
pub mod observers;
mod prim;
pub mod raster;
mod scene;
mod style;
pub mod svg;
pub mod vtk;

pub use layout::{draw, image_size};
pub use prim::{Anchor, Prim, Rgb};
pub use scene::{Caption, Scene, SceneBond, SceneContact, SceneDisk, View};
pub use style::{colours, group_colour, tension_colour, Style};

/// Renders `scene` to an RGB buffer; returns width, height and the pixels.
pub fn render_rgb(scene: &Scene, style: &Style) -> (u32, u32, Vec<u8>) {
    let (w, h, prims) = draw(scene, style);
    let mut c = raster::Canvas::new(w, h);
    c.draw_all(&prims);
    (w, h, c.into_rgb())
}

/// Writes `scene` as a PNG.
pub fn save_png(scene: &Scene, style: &Style, path: impl AsRef<std::path::Path>) -> crate::Result<()> {
    let (w, h, rgb) = render_rgb(scene, style);
    raster::write_png(path.as_ref(), w, h, &rgb)
}

/// Writes `scene` as an SVG.
pub fn save_svg(scene: &Scene, style: &Style, path: impl AsRef<std::path::Path>) -> crate::Result<()> {
    let (w, h, prims) = draw(scene, style);
    let path = path.as_ref();
    std::fs::write(path, svg::to_svg(w, h, &prims)).map_err(|e| crate::Error::io(path, e))
}
