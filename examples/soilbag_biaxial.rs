//! The main job: biaxial compression of the paper's soilbag (§4, Figs. 8-10), its strength
//! at bag breakage beside the Matsuoka-Liu theory, and the same soil without a bag.
//!
//! The same command as `soilbag soilbag-biaxial`, with the same options:
//! `cargo run --release --example soilbag_biaxial -- --help` lists them with their defaults.

fn main() -> std::process::ExitCode {
    soilbag::cli::example_main::<soilbag::cli::soilbag::SoilbagArgs>("soilbag_biaxial")
}
