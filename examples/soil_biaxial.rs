//! The soil biaxial test of the paper (§2.1, Figs. 1-3).
//!
//! The same command as `soilbag soil-biaxial`, with the same options:
//! `cargo run --release --example soil_biaxial -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::lab::SoilBiaxialArgs>("soil_biaxial")
}
