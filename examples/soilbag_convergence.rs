//! The soilbag's convergence study: runs the study's cases (or those named), each at one
//! pressure, `--jobs` at a time, checkpointing as they go so that an interrupted study
//! resumes where it stopped; then rewrites the study's `summary.json` and rate figure.
//!
//! The same command as `soilbag convergence`, with the same options:
//! `cargo run --release --example soilbag_convergence -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::campaign::ConvergenceArgs>("soilbag_convergence")
}
