//! What every lab test is to the layers above it (the experiment runner and the campaign):
//! a configuration with presets, a run that writes its outputs into a folder, and a typed
//! summary it writes as `summary.json` and reads back. [`super::registry`] is the one list
//! of the tests, and its `dispatch` goes from a [`TestKind`] to the test's type: a new test
//! is a module that implements [`LabTest`] and one line there.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::context::RunContext;
use super::kind::{Preset, TestKind};
use super::plan::CasePlan;
use super::sweep::SweepPoint;
use crate::engine::EngineKind;
use crate::error::{Error, Result};

/// A lab test of the paper.
pub trait LabTest {
    /// Which test this is.
    const KIND: TestKind;
    /// Its name in files, folders and command lines (`soil_biaxial`): its section in an
    /// experiment file, its folder in a campaign.
    const NAME: &'static str;
    /// Whether the validation campaign runs it (the paper's four tests).
    const IN_CAMPAIGN: bool;
    /// Whether it is a long test (the compressions, the stacked shear), which checkpoints,
    /// resumes and is watched for a runaway wall; the short tests start again when
    /// interrupted.
    const CHECKPOINTED: bool;
    /// The summary keys an experiment's table shows, one column each.
    const HEADLINE: &'static [&'static str];
    /// Everything that shapes its results.
    type Config: Clone + std::fmt::Debug + Send + Sync;
    /// Its main results, written as `summary.json`.
    type Summary: Serialize + DeserializeOwned;

    /// The configuration of `preset` on `engine`.
    fn preset(preset: Preset, engine: EngineKind) -> Self::Config;

    /// The configuration the validation campaign runs at `preset` (by default the preset).
    fn campaign(preset: Preset, engine: EngineKind) -> Self::Config {
        Self::preset(preset, engine)
    }

    /// What each case of `cfg` will do, before it runs: its scene as built, its expected
    /// steps and its wall speeds, for `check` and the estimates printed before a long run.
    fn plan(cfg: &Self::Config) -> Result<Vec<CasePlan>>;

    /// Runs `cfg` and writes its outputs (CSVs, figures, `summary.json`) into `dir`.
    fn run(cfg: &Self::Config, ctx: &RunContext, dir: &Path) -> Result<Self::Summary>;

    /// Reads the `summary.json` a run wrote into `dir`; a missing or mistyped field is an
    /// error that names the file and the field.
    fn read_summary(dir: &Path) -> Result<Self::Summary> {
        read_json(&dir.join("summary.json"))
    }

    /// Figures that set the runs of a sweep side by side, written into the sweep's folder
    /// `dir` from the points' output folders; none unless the test draws them.
    fn sweep_figures(_points: &[SweepPoint], _dir: &Path) -> Result<()> {
        Ok(())
    }

    /// The summary as the experiment runner shows it: the summary itself, plus any flat
    /// keys [`LabTest::HEADLINE`] names that it nests.
    fn table_summary(summary: &Self::Summary) -> serde_json::Value {
        serde_json::to_value(summary).unwrap_or(serde_json::Value::Null)
    }
}

/// Reads a JSON file into `T`, refusing it (naming the file, and the field serde names)
/// if a field is missing or of the wrong type.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::io(path, e))
}

/// Something done with one lab test's type: what [`super::registry::dispatch`] calls.
pub trait TestVisitor {
    /// What it gives back.
    type Output;
    /// Does it with test `T`.
    fn visit<T: LabTest>(self) -> Self::Output;
}
