//! Animated GIFs of a run: frames quantised to one fixed palette made for these pictures
//! (the tension colour scale, the disk, chain and wall colours with their anti-aliased
//! blends, greys, and a colour cube for anything else), and only the pixels that changed
//! since the previous frame stored.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::{colours, tension_colour, Rgb};
use crate::error::{Error, Result};

/// The palette index left for "unchanged since the previous frame".
const TRANSPARENT: u8 = 255;

/// The fixed palette, at most 255 colours (the last index is the transparent one).
fn palette() -> &'static [Rgb] {
    static P: OnceLock<Vec<Rgb>> = OnceLock::new();
    P.get_or_init(|| {
        let mut p: Vec<Rgb> = (0..64).map(|i| tension_colour(i as f64 / 63.0, 1.0)).collect();
        p.extend((0..24).map(|i| {
            let g = (i * 255 / 23) as u8;
            [g, g, g]
        }));
        let mix = |a: Rgb, b: Rgb, t: f32| -> Rgb {
            [0, 1, 2].map(|k| (a[k] as f32 + (b[k] as f32 - a[k] as f32) * t).round() as u8)
        };
        let white = colours::BACKGROUND;
        for (a, b, n) in [
            (colours::SOIL, white, 6),
            (colours::CHAIN, colours::SOIL, 8),
            (colours::CHAIN, white, 6),
            (colours::BROKEN, white, 6),
            (colours::BROKEN, colours::SOIL, 4),
            (colours::BAG, colours::SOIL, 4),
            (colours::WALL, white, 4),
        ] {
            p.extend((0..n).map(|i| mix(a, b, i as f32 / n as f32)));
        }
        for r in 0..5u32 {
            for g in 0..5u32 {
                for b in 0..5u32 {
                    p.push([(r * 255 / 4) as u8, (g * 255 / 4) as u8, (b * 255 / 4) as u8]);
                }
            }
        }
        assert!(p.len() <= 255);
        p
    })
}

/// The palette index of every colour at 5 bits a channel.
fn lookup() -> &'static [u8] {
    static L: OnceLock<Vec<u8>> = OnceLock::new();
    L.get_or_init(|| {
        let p = palette();
        let mut l = vec![0u8; 1 << 15];
        for (key, slot) in l.iter_mut().enumerate() {
            let c = [(key >> 10) & 31, (key >> 5) & 31, key & 31].map(|v| (v * 255 / 31) as i32);
            let mut best = (i32::MAX, 0usize);
            for (k, q) in p.iter().enumerate() {
                let (dr, dg, db) = (c[0] - q[0] as i32, c[1] - q[1] as i32, c[2] - q[2] as i32);
                let d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
                if d < best.0 {
                    best = (d, k);
                }
            }
            *slot = best.1 as u8;
        }
        l
    })
}

/// Maps RGB pixels to palette indices.
pub fn quantise(rgb: &[u8]) -> Vec<u8> {
    let l = lookup();
    rgb.chunks_exact(3)
        .map(|c| l[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)])
        .collect()
}

/// An animated GIF being written frame by frame. Each frame is held back until the next
/// one comes, so that the last can be shown longer.
pub struct GifWriter {
    path: PathBuf,
    enc: gif::Encoder<BufWriter<File>>,
    width: u16,
    height: u16,
    delay_cs: u16,
    previous: Option<Vec<u8>>,
    pending: Option<Vec<u8>>,
    frames: usize,
}

impl GifWriter {
    /// Creates `path` for frames of `width` x `height` shown `delay_cs` hundredths of a
    /// second each, looping.
    pub fn create(path: &Path, width: u32, height: u32, delay_cs: u16) -> Result<GifWriter> {
        let err = |e: &dyn std::fmt::Display| Error::io(path, e);
        if width > u16::MAX as u32 || height > u16::MAX as u32 {
            return Err(Error::invalid("gif size", format!("{width} x {height}"), "at most 65535 px a side"));
        }
        let file = File::create(path).map_err(|e| err(&e))?;
        let mut flat: Vec<u8> = palette().iter().flatten().copied().collect();
        flat.resize(256 * 3, 0);
        let mut enc =
            gif::Encoder::new(BufWriter::new(file), width as u16, height as u16, &flat).map_err(|e| err(&e))?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(|e| err(&e))?;
        Ok(GifWriter {
            path: path.to_path_buf(),
            enc,
            width: width as u16,
            height: height as u16,
            delay_cs,
            previous: None,
            pending: None,
            frames: 0,
        })
    }

    /// Frames so far.
    pub fn frames(&self) -> usize {
        self.frames + self.pending.is_some() as usize
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a frame of RGB pixels of the writer's size.
    pub fn push_rgb(&mut self, rgb: &[u8]) -> Result<()> {
        if rgb.len() != self.width as usize * self.height as usize * 3 {
            return Err(Error::invalid("gif frame", rgb.len() / 3, "width x height pixels"));
        }
        let idx = quantise(rgb);
        if let Some(p) = self.pending.replace(idx) {
            self.emit(p, self.delay_cs)?;
        }
        Ok(())
    }

    /// Writes the held-back frame, shown for `hold_cs`, and the file's trailer.
    pub fn finish(mut self, hold_cs: u16) -> Result<usize> {
        if let Some(p) = self.pending.take() {
            self.emit(p, hold_cs)?;
        }
        let n = self.frames;
        let path = self.path.clone();
        self.enc.into_inner().map_err(|e| Error::io(&path, e))?;
        Ok(n)
    }

    fn emit(&mut self, idx: Vec<u8>, delay: u16) -> Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        // Only the box of changed pixels is stored, unchanged ones inside it transparent.
        let mut frame = match &self.previous {
            None => gif::Frame::from_indexed_pixels(self.width, self.height, idx.clone(), None),
            Some(prev) => {
                let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
                for y in 0..h {
                    for x in 0..w {
                        if idx[y * w + x] != prev[y * w + x] {
                            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
                        }
                    }
                }
                if x1 == 0 {
                    (x0, y0, x1, y1) = (0, 0, 1, 1);
                }
                let mut buf = Vec::with_capacity((x1 - x0) * (y1 - y0));
                for y in y0..y1 {
                    for x in x0..x1 {
                        let k = y * w + x;
                        buf.push(if idx[k] == prev[k] { TRANSPARENT } else { idx[k] });
                    }
                }
                let mut f = gif::Frame::from_indexed_pixels((x1 - x0) as u16, (y1 - y0) as u16, buf, Some(TRANSPARENT));
                f.left = x0 as u16;
                f.top = y0 as u16;
                f
            }
        };
        frame.delay = delay;
        frame.dispose = gif::DisposalMethod::Keep;
        self.enc.write_frame(&frame).map_err(|e| Error::io(&self.path, e))?;
        self.previous = Some(idx);
        self.frames += 1;
        Ok(())
    }
}
