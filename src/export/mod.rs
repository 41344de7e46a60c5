//! Scenes handed to other programs: [`lammps`] writes a LAMMPS data file and input script
//! that run the same simulation (docs/LAMMPS.md).

pub mod crosscheck;
pub mod lammps;
pub mod scenes;
