//! How a lab test runs, as opposed to what it computes: progress lines, threads, observers
//! and checkpoints. Passed beside a test's configuration to its run function, so that the
//! configuration holds only what shapes the results (and compares and fingerprints as such).

use std::path::Path;
use std::sync::Arc;

use super::checkpoint::{Checkpoints, FileStore};
use super::guard::WallSpeedGuard;
use super::observe::Observers;

/// The run context of a lab test. The default prints progress, runs the pressures of a
/// campaign in parallel threads, and has no observers and no checkpoints.
#[derive(Clone, Debug)]
pub struct RunContext {
    /// No progress lines.
    pub quiet: bool,
    /// Run the cases of a campaign (its confining pressures) in parallel threads; each case
    /// is deterministic, so the results do not depend on it.
    pub parallel: bool,
    /// Observers of the running test (pictures, VTK, guards).
    pub observers: Observers,
    /// Where the long tests checkpoint to and resume from.
    pub checkpoints: Checkpoints,
    /// Threads to run the cases on, if not the machine's (0); set, it holds even without
    /// [`RunContext::parallel`]. Each case is deterministic, so the results do not depend
    /// on it.
    pub threads: usize,
}

impl Default for RunContext {
    fn default() -> Self {
        RunContext {
            quiet: false,
            parallel: true,
            observers: Observers::none(),
            checkpoints: Checkpoints::none(),
            threads: 0,
        }
    }
}

impl RunContext {
    /// The default context without progress lines (tests).
    pub fn quiet() -> Self {
        RunContext { quiet: true, ..Self::default() }
    }

    /// The context of a long test's run: checkpoints as files in `dir` every `every`
    /// seconds of wall time (0: at every record point), resumed from there, and the
    /// wall-speed guard watching it. Every command that runs a long test runs it so.
    /// SIGINT and SIGTERM then save a last checkpoint and stop the run
    /// ([`crate::lab::checkpoint::stop_on_signals`]).
    pub fn checkpointed(mut self, dir: &Path, every: f64) -> Self {
        super::checkpoint::stop_on_signals();
        self.checkpoints = Checkpoints::new(Arc::new(FileStore::new(dir.to_path_buf(), every)));
        self.observers.push(Arc::new(WallSpeedGuard));
        self
    }

    /// The threads a test runs its cases on, as [`crate::lab::jobs::map`] takes them:
    /// [`RunContext::threads`] where given, else the machine's (0) when
    /// [`RunContext::parallel`], else one.
    pub fn case_threads(&self) -> usize {
        match (self.threads, self.parallel) {
            (0, true) => 0,
            (0, false) => 1,
            (n, _) => n,
        }
    }
}
