//! Throughput of the engines on standard scenes.
//!
//! The same command as `soilbag bench`, with the same options:
//! `cargo run --release --example bench -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::bench::BenchArgs>("bench")
}
