//! The pixel-space primitives every back end draws: the rasteriser, the SVG writer and the
//! demo's window.

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Where text is anchored horizontally.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// At its left end.
    Start,
    /// At its middle.
    Middle,
    /// At its right end.
    End,
}

/// A drawing primitive in pixels (origin top left, y down). Lines have round caps.
#[derive(Clone, Debug, PartialEq)]
pub enum Prim {
    /// A filled rectangle.
    Rect {
        /// Left edge.
        x: f32,
        /// Top edge.
        y: f32,
        /// Width.
        w: f32,
        /// Height.
        h: f32,
        /// Fill.
        fill: Rgb,
    },
    /// A filled disk.
    Disk {
        /// Centre x.
        x: f32,
        /// Centre y.
        y: f32,
        /// Radius.
        r: f32,
        /// Fill.
        fill: Rgb,
    },
    /// A circle outline.
    Ring {
        /// Centre x.
        x: f32,
        /// Centre y.
        y: f32,
        /// Radius.
        r: f32,
        /// Line width.
        width: f32,
        /// Colour.
        colour: Rgb,
    },
    /// A straight line.
    Line {
        /// Start.
        a: (f32, f32),
        /// End.
        b: (f32, f32),
        /// Width.
        width: f32,
        /// Colour.
        colour: Rgb,
        /// Opacity, 0 to 1.
        alpha: f32,
    },
    /// Text with its baseline at `y`.
    Text {
        /// Anchor x.
        x: f32,
        /// Baseline y.
        y: f32,
        /// Font size (px).
        size: f32,
        /// Horizontal anchor.
        anchor: Anchor,
        /// Turned a quarter turn anticlockwise (reads bottom to top).
        vertical: bool,
        /// Colour.
        colour: Rgb,
        /// The text.
        text: String,
    },
}
