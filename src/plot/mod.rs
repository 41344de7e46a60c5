//! Headless PNG and SVG plotting for soilbag studies.
//!
//! Pure Rust (plotters' bitmap backend with an embedded DejaVu Sans font), so
//! it needs no system font libraries and gives the same bytes for the same
//! input. Every figure is drawn once, generically over plotters' `DrawingBackend`, and
//! saved as PNG with the same drawing as SVG beside it ([`svg_beside`]). Two kinds of
//! figure are provided:
//!
//! * [`LinePlot`]: x–y curves (lines, markers, dashed theory lines) with a
//!   legend and automatic ranges; several can share one image through
//!   [`save_multi_png`].
//! * [`SegmentPlot`]: line segments coloured by a value (e.g. a bag outline
//!   coloured by tension) with a colour bar, at equal aspect by default.
//!
//! ```no_run
//! use soilbag::plot::LinePlot;
//! LinePlot::new("Compression", "axial strain (%)", "stress (kPa)")
//!     .line("50 kPa", vec![(0.0, 0.0), (1.0, 80.0), (2.0, 120.0)])
//!     .dashed("theory", vec![(0.0, 0.0), (2.0, 130.0)])
//!     .save_png("out/compression.png", 800, 600)
//!     .unwrap();
//! ```

mod axes;
mod canvas;
mod colour_bar;
mod error;
mod legend;
mod line;
mod multi;
mod segment;
mod style;

pub(crate) use axes::clip_segment;
pub use axes::AxisRange;
pub use canvas::svg_beside;
pub use error::PlotError;
pub use legend::LegendPosition;
pub use line::{LinePlot, Series, SeriesStyle};
pub use multi::{render_multi_rgb, render_multi_svg, save_multi_png};
pub use segment::{SegmentPlot, ValueSegment};
pub(crate) use style::FONT_BYTES;
pub use style::{viridis, Colour, PALETTE};
