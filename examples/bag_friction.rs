//! The interface friction test of two bag layers (paper Figs. 5-6).
//!
//! The same command as `soilbag bag-friction`, with the same options:
//! `cargo run --release --example bag_friction -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::lab::BagFrictionArgs>("bag_friction")
}
