//! A scene written out for LAMMPS (docs/LAMMPS.md): a data file (`atom_style hybrid sphere
//! bond`, one atom type per group) and an input script that runs the same test with
//! LAMMPS's granular package, for the Debian build of 29 Sep 2021 (`lmp`, MPI).
//!
//! The mapping, term by term (docs/MODEL.md sections in brackets):
//!
//! - units: SI, one metre of thickness. Forces are N/m, stiffnesses N/m/m, masses kg/m, as
//!   in the model (§1.1); LAMMPS does not know about the thickness, so the numbers carry over
//!   unchanged. Each disk's mass (density scaling included, §3.3) is written as a density
//!   `m / (4/3 pi r^3)`, since LAMMPS 2021 makes a 2-d sphere's mass from its volume; the
//!   disks are integrated with `fix nve/sphere disc`, whose inertia `m r^2 / 2` is the disk's.
//! - contacts (§2.1): `pair_style granular` with `hooke kn 0` (no dashpot) and
//!   `tangential linear_history ks 0 mu`, per pair of types from the pair table.
//! - bonds (§2.2): `bond_style harmonic` with `K = kn_b / 2` (LAMMPS's energy is
//!   `K (r - r0)^2`) at the reference distance `r0 = d0`, broken by `fix bond/break` at
//!   `r0 + T / kn_b`; `special_bonds lj/coul 0 1 1` keeps bonded pairs out of the contacts
//!   and leaves disks two apart in contact (§2.3).
//! - walls (§2.4): each wall is the plane through its segment (`fix wall/gran/region`, one
//!   per wall and particle type, with the pair table's parameters); fixed walls stand,
//!   velocity walls move with the region, servo walls by a discrete servo (below).
//! - time step: the model's, after density scaling.
//!
//! What LAMMPS 2021 does not do as we do is listed in [`LammpsDeck::notes`] and at the top
//! of the script.

use std::path::{Path, PathBuf};

mod data;
mod mapping;
mod run;
mod script;

use crate::dynamics::World;
use crate::error::{Error, Result};
use crate::model::GroupId;
use mapping::Mapping;
pub use run::{column, halt_step, lmp_on_path, read_csv, run_lmp, run_lmp_once};

/// One extra column of the history CSV: a name and a LAMMPS equal-style expression, which may
/// use `atom(K)` for the LAMMPS id of our disk `K` (e.g. `fx[atom(0)]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Column name, with its unit (`tension_n_per_m`).
    pub name: String,
    /// The expression.
    pub expr: String,
}

impl Column {
    /// A column.
    pub fn new(name: &str, expr: &str) -> Self {
        Column { name: name.into(), expr: expr.into() }
    }
}

/// What to write.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsOptions {
    /// File stem: `data.NAME` and `in.NAME`.
    pub name: String,
    /// Steps to run.
    pub steps: u64,
    /// A row of `history.csv` every this many steps.
    pub output_every: u64,
    /// Steps between updates of a servo wall's velocity (see docs/LAMMPS.md).
    pub servo_every: u64,
    /// Extra columns of the history.
    pub columns: Vec<Column>,
    /// Stop the run at the first broken bond (`history.csv` then ends there, and there is no
    /// `final.csv`).
    pub halt_on_break: bool,
    /// Walls that do not touch a group's disks (wall index, group): LAMMPS's walls are
    /// infinite planes, where ours are segments that some groups never reach.
    pub wall_skips: Vec<(usize, GroupId)>,
}

impl LammpsOptions {
    /// `steps` steps, a row every `output_every`, servos updated every 10 steps.
    pub fn new(name: &str, steps: u64, output_every: u64) -> Self {
        LammpsOptions {
            name: name.into(),
            steps,
            output_every: output_every.max(1),
            servo_every: 10,
            columns: Vec::new(),
            halt_on_break: false,
            wall_skips: Vec::new(),
        }
    }
}

/// A written-out scene: the two files' text, and what differs from our engines.
#[derive(Clone, Debug)]
pub struct LammpsDeck {
    /// File stem.
    pub name: String,
    /// The data file.
    pub data: String,
    /// The input script.
    pub input: String,
    /// The columns of `history.csv` and `final.csv`.
    pub columns: Vec<String>,
    /// Where the LAMMPS run will not be the same as ours, one sentence each.
    pub notes: Vec<String>,
}

impl LammpsDeck {
    /// The data file's name.
    pub fn data_file(&self) -> String {
        format!("data.{}", self.name)
    }

    /// The input script's name.
    pub fn input_file(&self) -> String {
        format!("in.{}", self.name)
    }

    /// Writes both files into `dir` (made if missing); returns the input script's path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let data = dir.join(self.data_file());
        std::fs::write(&data, &self.data).map_err(|e| Error::io(&data, e))?;
        let input = dir.join(self.input_file());
        std::fs::write(&input, &self.input).map_err(|e| Error::io(&input, e))?;
        Ok(input)
    }
}

/// Atom types a bonded group's disks take in turn along an open chain.
const PHASES: usize = 4;

/// A number as LAMMPS reads it back exactly (shortest round-trip form).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The deck for a running state (any moment of a run: a consolidated specimen, say). Its
/// disks start with their current velocities (ours are at the half step, `t - dt/2`) and
/// the contacts without shear history.
pub fn deck_from_world(w: &World, opts: &LammpsOptions) -> Result<LammpsDeck> {
    if w.particles.is_empty() {
        return Err(Error::invalid("particles", 0, "at least one disk to export"));
    }
    let map = Mapping::new(w);
    let data = map.data_file(&opts.name);
    let (input, columns) = map.input_script(opts)?;
    Ok(LammpsDeck { name: opts.name.clone(), data, input, columns, notes: map.notes })
}

/// Replaces `atom(K)` in `expr` by the LAMMPS id of disk `K` (K + 1).
fn substitute_atoms(expr: &str, n: usize) -> Result<String> {
    let mut out = String::new();
    let mut rest = expr;
    while let Some(at) = rest.find("atom(") {
        out.push_str(&rest[..at]);
        let tail = &rest[at + 5..];
        let close = tail.find(')').ok_or_else(|| Error::invalid("column", expr, "atom(K) closed by ')'"))?;
        let k: usize =
            tail[..close].trim().parse().map_err(|_| Error::invalid("column", expr, "atom(K) with K a disk index"))?;
        if k >= n {
            return Err(Error::invalid("column", expr, format!("atom(K) with K < {n}")));
        }
        out.push_str(&(k + 1).to_string());
        rest = &tail[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}
