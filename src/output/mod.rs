//! Writing results, one job per file: folders and fingerprints here, JSON in [`json`], CSV
//! tables in [`csv`], progress lines on long runs in [`progress`], what made a run folder in
//! [`provenance`], what it printed in [`log`]. (Least-squares fits of
//! results are in [`crate::fit`].)

pub mod csv;
pub mod json;
pub mod log;
pub mod progress;
pub mod provenance;

use std::path::{Path, PathBuf};

pub use self::csv::{exponent_form, write_csv, write_rows, write_rows_without, CsvLog, CsvTable};
use crate::error::{Error, Result};
pub use json::{nan, write_json};
pub use progress::{Phase, Progress, PLAIN_PROGRESS_SECONDS};
pub use provenance::{read_provenance, rewrite_summary, write_summary, write_summary_with, Provenance};

/// Creates `dir` (and parents) and returns it.
pub fn ensure_dir(dir: impl AsRef<Path>) -> Result<PathBuf> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    Ok(dir.to_path_buf())
}

/// A 64-bit FNV-1a fingerprint of `text`, as 16 hex digits: tells an edited input or
/// another configuration (not a cryptographic hash).
pub fn fingerprint(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    format!("{h:016x}")
}
