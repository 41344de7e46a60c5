//! What made a run folder: the version and commit of the code, when, the command line and
//! the engine (`run.json`), so that a folder found later explains itself.

use std::path::Path;
use std::time::SystemTime;

use serde::Serialize;

use crate::error::Result;

/// The provenance of a run, written as `run.json` into its folder when it starts.
#[derive(Clone, Debug, Serialize)]
pub struct Provenance {
    /// The crate's version.
    pub version: &'static str,
    /// The commit of the source tree the binary was built from, when it runs (`git
    /// rev-parse HEAD` there, `-dirty` with uncommitted changes), or `unknown` without git.
    pub commit: String,
    /// When the run started (UTC, RFC 3339).
    pub started_utc: String,
    /// The command line, program name first.
    pub command: Vec<String>,
    /// The engine that runs it.
    pub engine: String,
}

impl Provenance {
    /// The provenance of this process's run on `engine`.
    pub fn now(engine: &str) -> Self {
        Provenance {
            version: env!("CARGO_PKG_VERSION"),
            commit: commit(),
            started_utc: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
            command: std::env::args().collect(),
            engine: engine.to_string(),
        }
    }

    /// Writes it as `dir/run.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        super::write_json(dir.join("run.json"), self)
    }
}

fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(env!("CARGO_MANIFEST_DIR"))
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "HEAD"]) {
        Some(head) if !head.is_empty() => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{head}-dirty")
            } else {
                head
            }
        }
        _ => "unknown".into(),
    }
}
