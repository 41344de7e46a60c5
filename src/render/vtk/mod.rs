//! VTK output for ParaView: each saved state is four XML PolyData files (`.vtp`): disks
//! (points with radius, velocity, rotation, group ...), bonds (lines with their forces and
//! a broken flag), contacts (lines with normal and shear force) and walls, their arrays
//! zlib-compressed binary (the default) or ASCII. A `.pvd` collection per part lists its
//! files with their times, so that ParaView plays each part as its own source; one more
//! lists all four parts.
//!
//! Here the format: the arrays, a PolyData piece and its encodings; [`parts`] makes the four
//! pieces of a state, [`series`] writes them with their collections, [`read`] reads them back.

mod parts;
mod read;
mod series;

pub use parts::{bonds, contacts, disks, walls, PARTS};
pub use read::{read_pvd, read_vtp, VtpContents};
pub use series::VtkSeries;

use std::fmt::Write as _;

use crate::math::Vec2;

/// How the arrays of a `.vtp` file are stored.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum VtkFormat {
    /// Numbers as text (`format="ascii"`): readable by eye, about twice the size.
    Ascii,
    /// Little-endian numbers, zlib-compressed and base64-encoded (`format="binary"`,
    /// `compressor="vtkZLibDataCompressor"`, `header_type="UInt64"`): exact and small.
    #[default]
    Binary,
}

/// The uncompressed size of the zlib blocks of binary arrays (VTK's own default).
pub const BLOCK_SIZE: usize = 1 << 15;

/// The data of one array.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `Float64` numbers.
    F64(Vec<f64>),
    /// `Int32` numbers.
    I32(Vec<i32>),
    /// `Int64` numbers (cell connectivity and offsets).
    I64(Vec<i64>),
}

impl Values {
    /// The VTK type name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I32(_) => "Int32",
            Values::I64(_) => "Int64",
        }
    }

    /// The numbers as little-endian bytes.
    pub fn to_le_bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// A named array of point or cell data.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// Its name in ParaView.
    pub name: &'static str,
    /// Components per tuple (1 scalar, 3 vector).
    pub components: usize,
    /// The numbers, tuple after tuple.
    pub values: Values,
}

impl Array {
    fn scalars(name: &'static str, v: Vec<f64>) -> Array {
        Array { name, components: 1, values: Values::F64(v) }
    }

    fn ints(name: &'static str, v: Vec<i32>) -> Array {
        Array { name, components: 1, values: Values::I32(v) }
    }

    fn longs(name: &'static str, v: Vec<i64>) -> Array {
        Array { name, components: 1, values: Values::I64(v) }
    }

    fn vectors(name: &'static str, v: impl Iterator<Item = Vec2>) -> Array {
        Array { name, components: 3, values: Values::F64(v.flat_map(|p| [p.x, p.y, 0.0]).collect()) }
    }
}

/// One PolyData piece: points, either a vertex per point or lines between point pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyData {
    /// The points (z = 0).
    pub points: Vec<Vec2>,
    /// One vertex cell per point.
    pub verts: bool,
    /// Line cells, by point index.
    pub lines: Vec<(usize, usize)>,
    /// Point data.
    pub point_data: Vec<Array>,
    /// Cell data (one tuple per vertex or per line).
    pub cell_data: Vec<Array>,
}

/// The body of a binary array: the base64 of the header (block count, block size, the last
/// block's uncompressed size, each block's compressed size, all `UInt64`) followed by the
/// base64 of the zlib-compressed blocks, as VTK's XML readers expect.
pub fn encode_binary(raw: &[u8]) -> String {
    use base64::Engine as _;
    use std::io::Write as _;
    let blocks: Vec<Vec<u8>> = raw
        .chunks(BLOCK_SIZE)
        .map(|chunk| {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            // Writing into a Vec cannot fail.
            z.write_all(chunk).and_then(|_| z.finish()).unwrap_or_default()
        })
        .collect();
    let last = raw.len() - BLOCK_SIZE * blocks.len().saturating_sub(1);
    let header: Vec<u8> = [blocks.len(), BLOCK_SIZE, if blocks.is_empty() { 0 } else { last }]
        .into_iter()
        .chain(blocks.iter().map(Vec::len))
        .flat_map(|n| (n as u64).to_le_bytes())
        .collect();
    let b64 = base64::engine::general_purpose::STANDARD;
    let mut s = b64.encode(header);
    s.push_str(&b64.encode(blocks.concat()));
    s
}

/// Decodes the body of a binary array written by [`encode_binary`] back to its bytes.
pub fn decode_binary(text: &str) -> std::result::Result<Vec<u8>, String> {
    use base64::Engine as _;
    use std::io::Read as _;
    let b64 = base64::engine::general_purpose::STANDARD;
    let text = text.trim();
    let word = |b: &[u8], k: usize| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap_or_default()) as usize;
    // Three UInt64 words are 24 bytes: 32 base64 characters with no padding.
    let first = b64.decode(text.get(..32).ok_or("short header")?).map_err(|e| e.to_string())?;
    let blocks = word(&first, 0);
    let header_chars = (8 * (3 + blocks)).div_ceil(3) * 4;
    let header = b64.decode(text.get(..header_chars).ok_or("short header")?).map_err(|e| e.to_string())?;
    let data = b64.decode(&text[header_chars..]).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut at = 0;
    for k in 0..blocks {
        let size = word(&header, 3 + k);
        let block = data.get(at..at + size).ok_or("blocks shorter than the header says")?;
        flate2::read::ZlibDecoder::new(block).read_to_end(&mut out).map_err(|e| e.to_string())?;
        at += size;
    }
    let expected = if blocks == 0 { 0 } else { word(&header, 1) * (blocks - 1) + word(&header, 2) };
    if out.len() != expected {
        return Err(format!("{} bytes inflated, the header says {expected}", out.len()));
    }
    Ok(out)
}

fn write_array(s: &mut String, a: &Array, tuples: Option<usize>, format: VtkFormat) {
    let (ty, name, comps) = (a.values.type_name(), a.name, a.components);
    let _ = write!(s, r#"<DataArray type="{ty}" Name="{name}" NumberOfComponents="{comps}""#);
    if let Some(n) = tuples {
        let _ = write!(s, r#" NumberOfTuples="{n}""#);
    }
    match format {
        VtkFormat::Binary => {
            let _ = write!(s, r#" format="binary">{}"#, encode_binary(&a.values.to_le_bytes()));
        }
        VtkFormat::Ascii => {
            s.push_str(r#" format="ascii">"#);
            match &a.values {
                Values::F64(v) => v.iter().for_each(|x| {
                    let _ = write!(s, "{x:e} ");
                }),
                Values::I32(v) => v.iter().for_each(|x| {
                    let _ = write!(s, "{x} ");
                }),
                Values::I64(v) => v.iter().for_each(|x| {
                    let _ = write!(s, "{x} ");
                }),
            }
        }
    }
    s.push_str("</DataArray>\n");
}

impl PolyData {
    /// The `.vtp` document in `format`, with the time (s) and step as field data.
    pub fn to_vtp(&self, time: f64, step: u64, format: VtkFormat) -> String {
        let n = self.points.len();
        let nv = if self.verts { n } else { 0 };
        let mut s = String::with_capacity(64 * n + 64 * self.lines.len() + 512);
        let compressor = match format {
            VtkFormat::Binary => r#" compressor="vtkZLibDataCompressor""#,
            VtkFormat::Ascii => "",
        };
        let _ = writeln!(
            s,
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n<PolyData>\n<FieldData>"
        );
        write_array(&mut s, &Array::scalars("TimeValue", vec![time]), Some(1), format);
        write_array(&mut s, &Array::longs("Step", vec![step as i64]), Some(1), format);
        let _ = writeln!(
            s,
            r#"</FieldData>
<Piece NumberOfPoints="{n}" NumberOfVerts="{nv}" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="0">"#,
            self.lines.len()
        );
        s.push_str("<PointData>\n");
        self.point_data.iter().for_each(|a| write_array(&mut s, a, None, format));
        s.push_str("</PointData>\n<CellData>\n");
        self.cell_data.iter().for_each(|a| write_array(&mut s, a, None, format));
        s.push_str("</CellData>\n<Points>\n");
        write_array(&mut s, &Array::vectors("Points", self.points.iter().copied()), None, format);
        s.push_str("</Points>\n");
        let mut cells = |tag: &str, conn: Vec<i64>, per: usize| {
            let offsets = (1..=conn.len() / per).map(|k| (k * per) as i64).collect();
            let _ = writeln!(s, "<{tag}>");
            write_array(&mut s, &Array::longs("connectivity", conn), None, format);
            write_array(&mut s, &Array::longs("offsets", offsets), None, format);
            let _ = writeln!(s, "</{tag}>");
        };
        if self.verts {
            cells("Verts", (0..n as i64).collect(), 1);
        }
        if !self.lines.is_empty() {
            cells("Lines", self.lines.iter().flat_map(|&(a, b)| [a as i64, b as i64]).collect(), 2);
        }
        s.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
        s
    }
}
