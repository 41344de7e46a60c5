//! Runs one scene on both engines side by side and shows how far they drift apart.
//!
//! The same command as `soilbag compare`, with the same options:
//! `cargo run --release --example compare_engines -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::compare::CompareArgs>("compare_engines")
}
