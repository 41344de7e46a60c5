//! The top level of an experiment file: which test and preset, the engine, the seed, the
//! output and the sweep. Each test's own section is its configuration, whose field names
//! are the keys ([`super::configure`]).

use serde::Deserialize;

use crate::engine::EngineKind;
use crate::lab::{Preset, TestKind};

/// The keys of an experiment file beside the test's section. Every key is optional but
/// `test`; unknown keys are errors, so a misspelt key never silently does nothing.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Which test.
    pub test: TestKind,
    /// The preset the keys of the test's section change (default `paper`).
    pub preset: Option<Preset>,
    /// Free text.
    pub description: Option<String>,
    /// `reference` or `rapier` (default [`EngineKind::DEFAULT`], `rapier`).
    pub engine: Option<EngineKind>,
    /// Seed of the soil packing (soil tests only).
    pub seed: Option<u64>,
    /// Run the cases (pressures, sweep points) in parallel threads (default true).
    pub parallel: Option<bool>,
    /// Where and how results are written.
    pub output: Option<OutputSection>,
    /// Parameter sweeps: dotted keys of this file, each with a list of values; every
    /// combination is a run.
    pub sweep: Option<toml::Table>,
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// The results folder (relative to the working directory); `--out` overrides it.
    pub dir: Option<String>,
    /// Seconds of wall time between checkpoints of a long test (default 300; 0 = at every
    /// record).
    pub checkpoint_seconds: Option<f64>,
}
