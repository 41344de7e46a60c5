//! Reading back the `.vtp` and `.pvd` files written here (for the tests and checks).

use std::path::Path;

use super::decode_binary;
use crate::error::{Error, Result};

/// What [`read_vtp`] finds in a `.vtp` file written here: the counts of its piece and
/// every array, as numbers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtpContents {
    /// `NumberOfPoints`.
    pub points: usize,
    /// `NumberOfVerts`.
    pub verts: usize,
    /// `NumberOfLines`.
    pub lines: usize,
    /// Every `DataArray` by name (`Points`, `connectivity`, `offsets` included), in order.
    pub arrays: Vec<(String, usize, Vec<f64>)>,
}

impl VtpContents {
    /// The array `name` and its number of components.
    pub fn array(&self, name: &str) -> Option<(usize, &[f64])> {
        self.arrays.iter().find(|a| a.0 == name).map(|a| (a.1, a.2.as_slice()))
    }
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(tag[i..j].to_string())
}

/// Little-endian `Float64`, `Int32` or `Int64` numbers as `f64`s.
fn numbers(raw: &[u8], ty: &str) -> Option<Vec<f64>> {
    let word = |n: usize| (raw.len() % n == 0).then(|| raw.chunks_exact(n));
    Some(match ty {
        "Float64" => word(8)?.map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default())).collect(),
        "Int64" => word(8)?.map(|b| i64::from_le_bytes(b.try_into().unwrap_or_default()) as f64).collect(),
        "Int32" => word(4)?.map(|b| i32::from_le_bytes(b.try_into().unwrap_or_default()) as f64).collect(),
        _ => return None,
    })
}

/// Reads back a `.vtp` file (a plain scan of the XML this module writes, ASCII or binary).
pub fn read_vtp(path: &Path) -> Result<VtpContents> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let bad = |what: &str| Error::io(path, format!("not a PolyData file of this writer: {what}"));
    let file_tag = text.find("<VTKFile ").and_then(|i| text[i..].find('>').map(|j| &text[i..i + j]));
    let compressed = file_tag.and_then(|t| attr(t, "compressor")).as_deref() == Some("vtkZLibDataCompressor");
    let piece_at = text.find("<Piece ").ok_or_else(|| bad("no <Piece>"))?;
    let piece = &text[piece_at..piece_at + text[piece_at..].find('>').ok_or_else(|| bad("open <Piece"))?];
    let count = |n: &str| attr(piece, n).and_then(|v| v.parse::<usize>().ok()).ok_or_else(|| bad(n));
    let mut out = VtpContents {
        points: count("NumberOfPoints")?,
        verts: count("NumberOfVerts")?,
        lines: count("NumberOfLines")?,
        arrays: Vec::new(),
    };
    let mut rest = &text[piece_at..];
    while let Some(i) = rest.find("<DataArray ") {
        let open_end = rest[i..].find('>').ok_or_else(|| bad("open <DataArray"))? + i;
        let tag = &rest[i..open_end];
        let close = rest[open_end..].find("</DataArray>").ok_or_else(|| bad("unclosed <DataArray>"))? + open_end;
        let name = attr(tag, "Name").unwrap_or_default();
        let comps = attr(tag, "NumberOfComponents").and_then(|c| c.parse().ok()).unwrap_or(1);
        let body = &rest[open_end + 1..close];
        let values = match attr(tag, "format").as_deref() {
            Some("binary") => {
                if !compressed {
                    return Err(bad("binary arrays without vtkZLibDataCompressor"));
                }
                let raw = decode_binary(body).map_err(|e| bad(&format!("{name}: {e}")))?;
                numbers(&raw, attr(tag, "type").as_deref().unwrap_or_default())
                    .ok_or_else(|| bad(&format!("type of {name}")))?
            }
            _ => body
                .split_whitespace()
                .map(|v| v.parse::<f64>().map_err(|_| bad(&format!("number '{v}' in {name}"))))
                .collect::<Result<Vec<f64>>>()?,
        };
        out.arrays.push((name, comps, values));
        rest = &rest[close..];
    }
    Ok(out)
}

/// The `(time, part, file)` entries of a `.pvd` collection.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, usize, String)>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut out = Vec::new();
    for chunk in text.split("<DataSet ").skip(1) {
        let tag = &chunk[..chunk.find("/>").unwrap_or(chunk.len())];
        let t = attr(tag, "timestep").and_then(|v| v.parse().ok()).ok_or_else(|| Error::io(path, "timestep"))?;
        let part = attr(tag, "part").and_then(|v| v.parse().ok()).unwrap_or(0);
        out.push((t, part, attr(tag, "file").unwrap_or_default()));
    }
    Ok(out)
}
