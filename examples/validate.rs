//! The validation campaign: every test of the paper on both engines, and `REPORT.md` with
//! the engines side by side.
//!
//! The same command as `soilbag validate`, with the same options:
//! `cargo run --release --example validate -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::campaign::ValidateArgs>("validate")
}
