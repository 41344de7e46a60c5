//! A series of saved states and its `.pvd` collections.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{bonds, contacts, disks, walls, VtkFormat, PARTS};
use crate::dynamics::World;
use crate::error::{Error, Result};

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
