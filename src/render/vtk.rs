//! VTK output for ParaView: each saved state is four ASCII XML PolyData files (`.vtp`):
//! disks (points with radius, velocity, rotation, group ...), bonds (lines with their
//! forces and a broken flag), contacts (lines with normal and shear force) and walls; a
//! `.pvd` collection lists them with their times, so ParaView plays the run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::dynamics::World;
use crate::error::{Error, Result};
use crate::math::Vec2;

/// The data of one array.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `Float64` numbers.
    F64(Vec<f64>),
    /// `Int32` numbers.
    I32(Vec<i32>),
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

fn write_array(s: &mut String, a: &Array) {
    let ty = match a.values {
        Values::F64(_) => "Float64",
        Values::I32(_) => "Int32",
    };
    let _ =
        write!(s, r#"<DataArray type="{ty}" Name="{}" NumberOfComponents="{}" format="ascii">"#, a.name, a.components);
    match &a.values {
        Values::F64(v) => v.iter().for_each(|x| {
            let _ = write!(s, "{x:e} ");
        }),
        Values::I32(v) => v.iter().for_each(|x| {
            let _ = write!(s, "{x} ");
        }),
    }
    s.push_str("</DataArray>\n");
}

impl PolyData {
    /// The `.vtp` document, with the time (s) and step as field data.
    pub fn to_vtp(&self, time: f64, step: u64) -> String {
        let n = self.points.len();
        let nv = if self.verts { n } else { 0 };
        let mut s = String::with_capacity(64 * n + 64 * self.lines.len() + 512);
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n");
        let _ = writeln!(
            s,
            "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray><DataArray type=\"Int32\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">{step}</DataArray></FieldData>"
        );
        let _ = writeln!(
            s,
            r#"<Piece NumberOfPoints="{n}" NumberOfVerts="{nv}" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="0">"#,
            self.lines.len()
        );
        s.push_str("<PointData>\n");
        self.point_data.iter().for_each(|a| write_array(&mut s, a));
        s.push_str("</PointData>\n<CellData>\n");
        self.cell_data.iter().for_each(|a| write_array(&mut s, a));
        s.push_str("</CellData>\n<Points>\n");
        write_array(&mut s, &Array::vectors("Points", self.points.iter().copied()));
        s.push_str("</Points>\n");
        let cells = |s: &mut String, tag: &str, conn: Vec<i64>, per: usize| {
            let _ = writeln!(s, "<{tag}>");
            let _ = write!(s, r#"<DataArray type="Int64" Name="connectivity" format="ascii">"#);
            conn.iter().for_each(|c| {
                let _ = write!(s, "{c} ");
            });
            s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">");
            (1..=conn.len() / per).for_each(|k| {
                let _ = write!(s, "{} ", k * per);
            });
            let _ = writeln!(s, "</DataArray>\n</{tag}>");
        };
        if self.verts {
            cells(&mut s, "Verts", (0..n as i64).collect(), 1);
        }
        if !self.lines.is_empty() {
            cells(&mut s, "Lines", self.lines.iter().flat_map(|&(a, b)| [a as i64, b as i64]).collect(), 2);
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

/// A series of saved states: `NAME.pvd` and the folder `NAME/` with `PART_NNNNNN.vtp`.
pub struct VtkSeries {
    pvd: PathBuf,
    dir: PathBuf,
    entries: Vec<(f64, usize, String)>,
    saved: usize,
}

impl VtkSeries {
    /// A series written to `dir/name.pvd` and `dir/name/`.
    pub fn create(dir: &Path, name: &str) -> Result<VtkSeries> {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).map_err(|e| Error::io(&sub, e))?;
        Ok(VtkSeries { pvd: dir.join(format!("{name}.pvd")), dir: sub, entries: Vec::new(), saved: 0 })
    }

    /// The `.pvd` file.
    pub fn pvd(&self) -> &Path {
        &self.pvd
    }

    /// States saved so far.
    pub fn len(&self) -> usize {
        self.saved
    }

    /// True before the first state.
    pub fn is_empty(&self) -> bool {
        self.saved == 0
    }

    /// Saves the state of `world` and rewrites the `.pvd`, so that an interrupted run
    /// leaves a readable series.
    pub fn save(&mut self, world: &World) -> Result<()> {
        let k = self.saved;
        let folder = self.dir.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        for (part, data) in [disks(world), bonds(world), contacts(world), walls(world)].into_iter().enumerate() {
            let file = format!("{}_{k:06}.vtp", PARTS[part]);
            let path = self.dir.join(&file);
            std::fs::write(&path, data.to_vtp(world.time, world.step)).map_err(|e| Error::io(&path, e))?;
            self.entries.push((world.time, part, format!("{folder}/{file}")));
        }
        self.saved += 1;
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, part, file) in &self.entries {
            let _ = writeln!(s, r#"<DataSet timestep="{t:e}" group="" part="{part}" file="{file}"/>"#);
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        std::fs::write(&self.pvd, s).map_err(|e| Error::io(&self.pvd, e))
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

/// Reads back a `.vtp` file (a plain scan of the ASCII XML this module writes).
pub fn read_vtp(path: &Path) -> Result<VtpContents> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let bad = |what: &str| Error::io(path, format!("not a PolyData file of this writer: {what}"));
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
        let values = rest[open_end + 1..close]
            .split_whitespace()
            .map(|v| v.parse::<f64>().map_err(|_| bad(&format!("number '{v}' in {name}"))))
            .collect::<Result<Vec<f64>>>()?;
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
