//! A wall of soilbags under vertical load, beyond the paper.
//!
//! The same command as `soilbag soilbag-wall`, with the same options:
//! `cargo run --release --example soilbag_wall -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::lab::SoilbagWallArgs>("soilbag_wall")
}
