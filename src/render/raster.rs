//! A small anti-aliased rasteriser of [`Prim`]itives into an RGB buffer; text goes through
//! the bundled font (DejaVu Sans).

use std::path::Path;

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

use super::{Anchor, Prim, Rgb};
use crate::error::{Error, Result};

/// An RGB image being drawn.
pub struct Canvas {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: u32, height: u32) -> Canvas {
        Canvas { width, height, rgb: vec![255; width as usize * height as usize * 3] }
    }

    /// Width (px).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height (px).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row by row, RGB.
    pub fn into_rgb(self) -> Vec<u8> {
        self.rgb
    }

    #[inline]
    fn blend(&mut self, x: i32, y: i32, c: Rgb, a: f32) {
        if a <= 0.0 || x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return;
        }
        let k = (y as usize * self.width as usize + x as usize) * 3;
        let a = a.min(1.0);
        for (ch, &v) in c.iter().enumerate() {
            let old = self.rgb[k + ch] as f32;
            self.rgb[k + ch] = (old + (v as f32 - old) * a).round() as u8;
        }
    }

    /// Pixel box `[x0, x1) x [y0, y1)` covering `lo..hi`, clipped to the image.
    fn span(&self, lo: (f32, f32), hi: (f32, f32)) -> (i32, i32, i32, i32) {
        let x0 = (lo.0.floor() as i32).max(0);
        let y0 = (lo.1.floor() as i32).max(0);
        let x1 = (hi.0.ceil() as i32 + 1).min(self.width as i32);
        let y1 = (hi.1.ceil() as i32 + 1).min(self.height as i32);
        (x0, x1, y0, y1)
    }

    /// Fills a rectangle (edges rounded to whole pixels).
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: Rgb) {
        let (x0, y0) = ((x.round() as i32).max(0), (y.round() as i32).max(0));
        let x1 = ((x + w).round() as i32).min(self.width as i32);
        let y1 = ((y + h).round() as i32).min(self.height as i32);
        for py in y0..y1 {
            for px in x0..x1 {
                let k = (py as usize * self.width as usize + px as usize) * 3;
                self.rgb[k..k + 3].copy_from_slice(&c);
            }
        }
    }

    /// Fills a disk.
    pub fn disk(&mut self, cx: f32, cy: f32, r: f32, c: Rgb) {
        let (x0, x1, y0, y1) = self.span((cx - r - 1.0, cy - r - 1.0), (cx + r + 1.0, cy + r + 1.0));
        for py in y0..y1 {
            for px in x0..x1 {
                let (dx, dy) = (px as f32 + 0.5 - cx, py as f32 + 0.5 - cy);
                let d = (dx * dx + dy * dy).sqrt();
                self.blend(px, py, c, (r + 0.5 - d).clamp(0.0, 1.0));
            }
        }
    }

    /// Draws a circle outline.
    pub fn ring(&mut self, cx: f32, cy: f32, r: f32, width: f32, c: Rgb) {
        let o = r + 0.5 * width + 1.0;
        let (x0, x1, y0, y1) = self.span((cx - o, cy - o), (cx + o, cy + o));
        for py in y0..y1 {
            for px in x0..x1 {
                let (dx, dy) = (px as f32 + 0.5 - cx, py as f32 + 0.5 - cy);
                let d = ((dx * dx + dy * dy).sqrt() - r).abs();
                self.blend(px, py, c, (0.5 * width + 0.5 - d).clamp(0.0, 1.0));
            }
        }
    }

    /// Draws a line with round caps.
    pub fn line(&mut self, a: (f32, f32), b: (f32, f32), width: f32, c: Rgb, alpha: f32) {
        let hw = 0.5 * width;
        let (x0, x1, y0, y1) = self.span(
            (a.0.min(b.0) - hw - 1.0, a.1.min(b.1) - hw - 1.0),
            (a.0.max(b.0) + hw + 1.0, a.1.max(b.1) + hw + 1.0),
        );
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for py in y0..y1 {
            for px in x0..x1 {
                let (qx, qy) = (px as f32 + 0.5 - a.0, py as f32 + 0.5 - a.1);
                let t = if len2 > 0.0 { ((qx * dx + qy * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                let (ex, ey) = (qx - t * dx, qy - t * dy);
                let d = (ex * ex + ey * ey).sqrt();
                self.blend(px, py, c, (hw + 0.5 - d).clamp(0.0, 1.0) * alpha);
            }
        }
    }

    /// Draws every primitive in order; text last, with the bundled font.
    pub fn draw_all(&mut self, prims: &[Prim]) {
        for p in prims {
            match *p {
                Prim::Rect { x, y, w, h, fill } => self.rect(x, y, w, h, fill),
                Prim::Disk { x, y, r, fill } => self.disk(x, y, r, fill),
                Prim::Ring { x, y, r, width, colour } => self.ring(x, y, r, width, colour),
                Prim::Line { a, b, width, colour, alpha } => self.line(a, b, width, colour, alpha),
                Prim::Text { .. } => {}
            }
        }
        self.text(prims);
    }

    fn text(&mut self, prims: &[Prim]) {
        let Some(font) = font() else { return };
        for p in prims {
            if let Prim::Text { x, y, size, anchor, vertical, colour, ref text } = *p {
                let sf = font.as_scaled(PxScale::from(size));
                let mut glyphs = Vec::new();
                let mut caret = 0.0f32;
                let mut prev = None;
                for ch in text.chars() {
                    let id = font.glyph_id(ch);
                    if let Some(q) = prev {
                        caret += sf.kern(q, id);
                    }
                    glyphs.push(id.with_scale_and_position(size, point(caret, 0.0)));
                    caret += sf.h_advance(id);
                    prev = Some(id);
                }
                let shift = match anchor {
                    Anchor::Start => 0.0,
                    Anchor::Middle => -0.5 * caret,
                    Anchor::End => -caret,
                };
                // Vertical text is centred on its baseline's normal, like SVG's "middle".
                let v_off = if vertical { 0.35 * size } else { 0.0 };
                for g in glyphs {
                    let Some(og) = font.outline_glyph(g) else { continue };
                    let bb = og.px_bounds();
                    og.draw(|gx, gy, cov| {
                        // (u, v): along the text and down from its baseline.
                        let u = bb.min.x + gx as f32 + shift;
                        let v = bb.min.y + gy as f32 + v_off;
                        let (px, py) = if vertical { (x + v, y - u) } else { (x + u, y + v) };
                        self.blend(px.floor() as i32, py.floor() as i32, colour, cov);
                    });
                }
            }
        }
    }
}

/// The bundled font, parsed once.
fn font() -> Option<&'static FontRef<'static>> {
    static F: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    F.get_or_init(|| FontRef::try_from_slice(crate::plot::FONT_BYTES).ok()).as_ref()
}

/// Writes an RGB buffer as a PNG file.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    let mut w = enc.write_header().map_err(|e| Error::io(path, e))?;
    w.write_image_data(rgb).map_err(|e| Error::io(path, e))?;
    w.finish().map_err(|e| Error::io(path, e))
}

/// Reads a PNG file as RGB: width, height, pixels (for checks of what was drawn).
pub fn read_png_rgb(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut r = dec.read_info().map_err(|e| Error::io(path, e))?;
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).map_err(|e| Error::io(path, e))?;
    buf.truncate(info.buffer_size());
    let ch = info.color_type.samples();
    let rgb = match ch {
        3 => buf,
        4 => buf.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        1 => buf.iter().flat_map(|&g| [g, g, g]).collect(),
        2 => buf.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0]]).collect(),
        _ => return Err(Error::io(path, format!("unexpected PNG layout ({ch} channels)"))),
    };
    Ok((info.width, info.height, rgb))
}

/// The number of distinct colours in an RGB buffer: a blank screen has one or two.
pub fn distinct_colours(rgb: &[u8]) -> usize {
    let mut seen: Vec<u32> = rgb.chunks_exact(3).map(|p| u32::from_be_bytes([0, p[0], p[1], p[2]])).collect();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}
