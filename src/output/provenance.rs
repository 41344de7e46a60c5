//! What made a run folder: the version and commit of the code, when, the command line and
//! the engine (`run.json`), so that a folder found later explains itself; and the same in
//! every lab test's `summary.json` ([`write_summary`]), so that a summary copied out of its
//! folder does too.

use std::path::Path;
use std::sync::OnceLock;
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The provenance of a run, written as `run.json` into its folder when it starts, and as
/// the `provenance` object of its `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The crate's version.
    pub version: String,
    /// The commit of the source tree the binary was built from, when the program started
    /// its first run (`git rev-parse HEAD` there, `-dirty` with uncommitted changes), or
    /// `unknown` without git.
    pub commit: String,
    /// When the program started its first run (UTC, RFC 3339): the run's start, for a
    /// command that makes one.
    pub started_utc: String,
    /// The command line, program name first.
    pub command: Vec<String>,
    /// The engine that runs it.
    pub engine: String,
}

/// When the program started its first run, and the commit then: taken once, before the
/// run writes anything (its outputs may be tracked files, which would make the tree look
/// dirty to the next run's record).
static START: OnceLock<(SystemTime, String)> = OnceLock::new();

/// Takes the program's start time and commit now, if not taken yet: what every
/// [`Provenance`] of this program will say. The runners call it before their first run
/// writes anything; [`Provenance::now`] calls it too.
pub fn mark_start() {
    start();
}

/// The program's start time and commit, taken at the first call.
fn start() -> &'static (SystemTime, String) {
    START.get_or_init(|| (SystemTime::now(), commit()))
}

impl Provenance {
    /// The provenance of this program's run on `engine`.
    pub fn now(engine: &str) -> Self {
        let (started, commit) = start();
        Provenance {
            version: env!("CARGO_PKG_VERSION").to_string(),
            commit: commit.clone(),
            started_utc: humantime::format_rfc3339_seconds(*started).to_string(),
            command: std::env::args().collect(),
            engine: engine.to_string(),
        }
    }

    /// Writes it as `dir/run.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        super::write_json(dir.join("run.json"), self)
    }
}

/// A lab test's summary as `summary.json` holds it: the test's own fields, in their order,
/// then `provenance`. The tests' summaries read it as before (they ignore the key);
/// [`read_provenance`] reads the key.
#[derive(Serialize)]
pub struct Stamped<'a, S> {
    /// The test's summary.
    #[serde(flatten)]
    pub summary: &'a S,
    /// What made it.
    pub provenance: &'a Provenance,
}

/// Writes `summary` as `dir/summary.json`, with this program's provenance on `engine`.
pub fn write_summary<S: Serialize>(dir: &Path, summary: &S, engine: &str) -> Result<()> {
    write_summary_with(dir, summary, &Provenance::now(engine))
}

/// Writes `summary` as `dir/summary.json` with `provenance` (that of the run, when the
/// summary of an earlier run is written again).
pub fn write_summary_with<S: Serialize>(dir: &Path, summary: &S, provenance: &Provenance) -> Result<()> {
    super::write_json(dir.join("summary.json"), &Stamped { summary, provenance })
}

/// Writes `summary` over `dir/summary.json` (a run's results brought up to date), keeping
/// the provenance that file had: the run's, not the rewriting program's; none for a file
/// written before summaries carried one.
pub fn rewrite_summary<S: Serialize>(dir: &Path, summary: &S) -> Result<()> {
    match read_provenance(dir)? {
        Some(p) => write_summary_with(dir, summary, &p),
        None => super::write_json(dir.join("summary.json"), summary),
    }
}

/// The `provenance` of `dir/summary.json`; `None` for a summary written before summaries
/// carried one.
pub fn read_provenance(dir: &Path) -> Result<Option<Provenance>> {
    /// Only the key: every other one is the test's.
    #[derive(Deserialize)]
    struct Only {
        #[serde(default)]
        provenance: Option<Provenance>,
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let only: Only = serde_json::from_str(&text).map_err(|e| Error::io(&path, e))?;
    Ok(only.provenance)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct Summary {
        b: f64,
        a: Vec<f64>,
    }

    #[test]
    fn a_summary_keeps_its_fields_in_order_and_reads_back_with_or_without_provenance() {
        let dir = std::env::temp_dir().join(format!("soilbag_provenance_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // An older summary, without the key.
        let s = Summary { b: 0.1 + 0.2, a: vec![1e-300, 2.5] };
        super::super::write_json(dir.join("summary.json"), &s).unwrap();
        assert_eq!(read_provenance(&dir).unwrap(), None);
        write_summary(&dir, &s, "reference").unwrap();
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        let (b, a, p) =
            (text.find("\"b\"").unwrap(), text.find("\"a\"").unwrap(), text.find("\"provenance\"").unwrap());
        assert!(b < a && a < p, "{text}");
        let back: Summary = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        let p = read_provenance(&dir).unwrap().unwrap();
        assert_eq!((p.version.as_str(), p.engine.as_str()), (env!("CARGO_PKG_VERSION"), "reference"));
        assert_eq!(p, Provenance::now("reference"), "one start and commit per program");
        // Rewritten, the run's provenance stays.
        let earlier = Provenance { command: vec!["earlier".into()], ..p };
        write_summary_with(&dir, &s, &earlier).unwrap();
        rewrite_summary(&dir, &Summary { b: 1.0, a: vec![] }).unwrap();
        assert_eq!(read_provenance(&dir).unwrap(), Some(earlier));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
