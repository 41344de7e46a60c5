//! Packings in and out: disks as CSV with the columns `x`, `y`, `r` (m), found by their
//! header names in any order, other columns ignored, so that a packing made by another tool
//! (or written by [`write_packing`]) can be read back.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::contact::store::split_key;
use crate::error::{Error, Result};
use crate::math::vec2;
use crate::model::Model;
use crate::neighbour::CellGrid;

/// One disk of a packing.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackedDisk {
    /// Centre, x (m).
    pub x: f64,
    /// Centre, y (m).
    pub y: f64,
    /// Radius (m).
    pub r: f64,
}

/// Reads a packing. Errors name the file, the row and the column as a person counts them
/// (the header is row 1, the first column is column 1).
pub fn read_packing(path: impl AsRef<Path>) -> Result<Vec<PackedDisk>> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_path(path).map_err(|e| Error::io(path, e))?;
    let headers = rdr.headers().map_err(|e| Error::io(path, e))?.clone();
    let column = |name: &str| -> Result<usize> {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            Error::invalid(
                format!("{file}: header"),
                headers.iter().collect::<Vec<_>>().join(","),
                "columns named x, y and r (m), in any order; other columns are ignored",
            )
        })
    };
    let cols = [column("x")?, column("y")?, column("r")?];
    let mut disks = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let row = k + 2;
        let rec = rec.map_err(|e| Error::io(path, format!("row {row}: {e}")))?;
        let mut v = [0.0; 3];
        for (j, &c) in cols.iter().enumerate() {
            let text = rec.get(c).unwrap_or("");
            v[j] = text.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                Error::invalid(
                    format!("{file}: row {row}, column {} ({})", c + 1, &headers[c]),
                    text,
                    "a finite number",
                )
            })?;
        }
        if v[2] <= 0.0 {
            return Err(Error::invalid(format!("{file}: row {row}, column {} (r)", cols[2] + 1), v[2], "> 0"));
        }
        disks.push(PackedDisk { x: v[0], y: v[1], r: v[2] });
    }
    if disks.is_empty() {
        return Err(Error::invalid(format!("{file}: rows"), "none", "at least one disk under the header"));
    }
    Ok(disks)
}

/// The first pair of disks that overlap by more than `tolerance` of the smaller radius, if
/// any: a packing to start a test from should not store energy in its contacts.
pub fn first_overlap(disks: &[PackedDisk], tolerance: f64) -> Option<(usize, usize, f64)> {
    let pos: Vec<_> = disks.iter().map(|d| vec2(d.x, d.y)).collect();
    let radius: Vec<f64> = disks.iter().map(|d| d.r).collect();
    let mut keys = Vec::new();
    CellGrid::default().pairs_within(&pos, &radius, 0.0, &mut keys);
    keys.into_iter().map(split_key).find_map(|(i, j)| {
        let overlap = radius[i] + radius[j] - (pos[i] - pos[j]).norm();
        (overlap > tolerance * radius[i].min(radius[j])).then_some((i, j, overlap))
    })
}

/// Writes the disks of `model` (all of them, with their group) as a packing CSV.
pub fn write_packing(path: impl AsRef<Path>, model: &Model) -> Result<()> {
    #[derive(Serialize)]
    struct Row<'a> {
        x: f64,
        y: f64,
        r: f64,
        group: &'a str,
    }
    let path = path.as_ref();
    let mut w = csv::Writer::from_path(path).map_err(|e| Error::io(path, e))?;
    let p = &model.particles;
    for i in 0..p.len() {
        let group = &model.groups[p.group[i].index()].name;
        w.serialize(Row { x: p.pos[i].x, y: p.pos[i].y, r: p.radius[i], group }).map_err(|e| Error::io(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}
