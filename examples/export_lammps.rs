//! Writes one of soilbag's scenes as a LAMMPS deck (docs/LAMMPS.md), or runs the
//! cross-checks against LAMMPS (validation/lammps/).
//!
//! The same command as `soilbag export lammps`, with the same options:
//! `cargo run --release --example export_lammps -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::export::LammpsArgs>("export_lammps")
}
