//! The bag tensile test (paper Fig. 4).
//!
//! The same command as `soilbag bag-tensile`, with the same options:
//! `cargo run --release --example bag_tensile -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::lab::BagTensileArgs>("bag_tensile")
}
