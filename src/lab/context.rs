//! How a lab test runs, as opposed to what it computes: progress lines, threads, observers
//! and checkpoints. Passed beside a test's configuration to its run function, so that the
//! configuration holds only what shapes the results (and compares and fingerprints as such).

use super::checkpoint::Checkpoints;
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
    /// Worker threads of a test that runs its cases on threads of its own (the friction
    /// test); 0: the machine's parallelism. Each case is deterministic, so the results do
    /// not depend on it.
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

    /// The worker threads to use: [`RunContext::threads`], or the machine's parallelism
    /// for 0.
    pub fn threads(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            n => n,
        }
    }
}
