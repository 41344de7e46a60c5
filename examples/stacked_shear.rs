//! Two stacked soilbags in shear, beyond the paper.
//!
//! The same command as `soilbag stacked-shear`, with the same options:
//! `cargo run --release --example stacked_shear -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::lab::StackedShearArgs>("stacked_shear")
}
