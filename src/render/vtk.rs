//! VTK output for ParaView: each saved state is four XML PolyData files (`.vtp`): disks
//! (points with radius, velocity, rotation, group ...), bonds (lines with their forces and
//! a broken flag), contacts (lines with normal and shear force) and walls, their arrays
//! zlib-compressed binary (the default) or ASCII. A `.pvd` collection per part lists its
//! files with their times, so that ParaView plays each part as its own source; one more
//! lists all four parts.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::dynamics::World;
use crate::error::{Error, Result};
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

/// The disks of `world`: a vertex per disk with `id`, `radius`, `velocity`, `rotation`,
/// `angular_velocity`, `group` and `force` (last computed, N/m).
pub fn disks(world: &World) -> PolyData {
    let p = &world.particles;
    let n = p.len();
    PolyData {
        points: p.pos.clone(),
        verts: true,
        lines: Vec::new(),
        point_data: vec![
            Array::ints("id", (0..n as i32).collect()),
            Array::scalars("radius", p.radius.clone()),
            Array::vectors("velocity", p.vel.iter().copied()),
            Array::scalars("rotation", p.rot.clone()),
            Array::scalars("angular_velocity", p.omega.clone()),
            Array::ints("group", p.group.iter().map(|g| g.0 as i32).collect()),
            Array::vectors("force", world.force.iter().copied()),
        ],
        cell_data: Vec::new(),
    }
}

/// The bonds of `world`: a line between the two disks' centres with `bond`,
/// `normal_force` (N/m, compression positive), `shear_force`, `tension` and `broken` (0/1).
pub fn bonds(world: &World) -> PolyData {
    let (p, b) = (&world.particles, &world.bonds);
    let n = b.len();
    PolyData {
        points: (0..n).flat_map(|k| [p.pos[b.i[k] as usize], p.pos[b.j[k] as usize]]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::ints("bond", (0..n as i32).collect()),
            Array::scalars("normal_force", (0..n).map(|k| if b.broken[k] { 0.0 } else { b.fn_[k] }).collect()),
            Array::scalars("shear_force", (0..n).map(|k| if b.broken[k] { 0.0 } else { b.fs[k] }).collect()),
            Array::scalars("tension", (0..n).map(|k| b.tension(k)).collect()),
            Array::ints("broken", b.broken.iter().map(|&x| x as i32).collect()),
        ],
    }
}

/// The active contacts of `world`: a line from the first disk's centre (or the contact
/// point on a wall) to the second's, with `normal_force`, `shear_force` (N/m), the unit
/// `normal`, the total `force` on the second body and `wall` (0/1).
pub fn contacts(world: &World) -> PolyData {
    let recs = world.contact_records();
    let p = &world.particles;
    let n = recs.len();
    let start = |c: &crate::dynamics::ContactRecord| if c.wall { c.point } else { p.pos[c.a] };
    PolyData {
        points: recs.iter().flat_map(|c| [start(c), p.pos[c.b]]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::scalars("normal_force", recs.iter().map(|c| c.normal_force).collect()),
            Array::scalars("shear_force", recs.iter().map(|c| c.shear_force).collect()),
            Array::vectors("normal", recs.iter().map(|c| c.normal)),
            Array::vectors(
                "force",
                recs.iter().map(|c| c.normal_force * c.normal + c.shear_force * crate::math::perp(c.normal)),
            ),
            Array::ints("wall", recs.iter().map(|c| c.wall as i32).collect()),
        ],
    }
}

/// The walls of `world`: a line each with `wall` and `stress` (Pa, compression positive).
pub fn walls(world: &World) -> PolyData {
    let n = world.walls.len();
    PolyData {
        points: world.walls.iter().flat_map(|w| [w.a, w.b]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::ints("wall", (0..n as i32).collect()),
            Array::scalars("stress", (0..n).map(|w| world.wall_stress(w)).collect()),
        ],
    }
}

/// The parts of every saved state, in the order of the `.pvd`'s `part` numbers.
pub const PARTS: [&str; 4] = ["disks", "bonds", "contacts", "walls"];

/// A series of saved states in a folder `DIR`: the states' files `DIR/NAME/PART_NNNNNN.vtp`,
/// a collection per part `DIR/NAME_PART.pvd` listing that part's files with their times
/// (ParaView opens each as a PolyData source), and `DIR/NAME.pvd` listing all four parts
/// (ParaView opens it as one multiblock dataset of four blocks).
pub struct VtkSeries {
    pvd: PathBuf,
    part_pvds: Vec<PathBuf>,
    dir: PathBuf,
    format: VtkFormat,
    entries: Vec<(f64, usize, String)>,
    saved: usize,
}

/// A `.pvd` collection of `(time, part, file)` entries, with the `part` attribute where
/// `parts` is true.
fn collection<'a>(entries: impl Iterator<Item = &'a (f64, usize, String)>, parts: bool) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, part, file) in entries {
        let part = if parts { format!(r#" part="{part}""#) } else { String::new() };
        let _ = writeln!(s, r#"<DataSet timestep="{t:e}" group=""{part} file="{file}"/>"#);
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// Writes `text` to `path` through a temporary file renamed over it, so that a reader (or
/// an interrupted run) never sees half a file.
fn write_whole(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("pvd.tmp");
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

impl VtkSeries {
    /// A series written to `dir/name.pvd`, `dir/name_PART.pvd` and `dir/name/`, its
    /// arrays in `format`.
    pub fn create(dir: &Path, name: &str, format: VtkFormat) -> Result<VtkSeries> {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).map_err(|e| Error::io(&sub, e))?;
        Ok(VtkSeries {
            pvd: dir.join(format!("{name}.pvd")),
            part_pvds: PARTS.iter().map(|p| dir.join(format!("{name}_{p}.pvd"))).collect(),
            dir: sub,
            format,
            entries: Vec::new(),
            saved: 0,
        })
    }

    /// The `.pvd` file of all four parts.
    pub fn pvd(&self) -> &Path {
        &self.pvd
    }

    /// The `.pvd` file of each part, in the order of [`PARTS`].
    pub fn part_pvds(&self) -> &[PathBuf] {
        &self.part_pvds
    }

    /// States saved so far.
    pub fn len(&self) -> usize {
        self.saved
    }

    /// True before the first state.
    pub fn is_empty(&self) -> bool {
        self.saved == 0
    }

    /// Saves the state of `world` and rewrites the `.pvd` files, so that an interrupted
    /// run leaves a readable series.
    pub fn save(&mut self, world: &World) -> Result<()> {
        let k = self.saved;
        let folder = self.dir.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        for (part, data) in [disks(world), bonds(world), contacts(world), walls(world)].into_iter().enumerate() {
            let file = format!("{}_{k:06}.vtp", PARTS[part]);
            let path = self.dir.join(&file);
            std::fs::write(&path, data.to_vtp(world.time, world.step, self.format)).map_err(|e| Error::io(&path, e))?;
            self.entries.push((world.time, part, format!("{folder}/{file}")));
        }
        self.saved += 1;
        for (part, pvd) in self.part_pvds.iter().enumerate() {
            write_whole(pvd, &collection(self.entries.iter().filter(|e| e.1 == part), false))?;
        }
        write_whole(&self.pvd, &collection(self.entries.iter(), true))
    }
}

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
