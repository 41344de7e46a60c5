//! What every lab test is to the layers above it (the experiment runner and the campaign):
//! a configuration with presets, a run that writes its outputs into a folder, and a typed
//! summary it writes as `summary.json` and reads back. [`super::registry`] is the one list
//! of the tests, and its `dispatch` goes from a [`super::TestKind`] to the test's type: a new test
//! is a module that implements [`LabTest`] and one line there.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::context::RunContext;
use super::plan::CasePlan;
use super::preset::Preset;
use super::sweep::SweepPoint;
use crate::engine::EngineKind;
use crate::error::{Error, Result};

/// A lab test of the paper.
pub trait LabTest {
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
    /// The summary field a sweep plots against its swept value, and its axis label
    /// ([`crate::lab::sweep::save_strength_figure`]); `None`: no such figure.
    const SWEEP_STRENGTH: Option<(&'static str, &'static str)> = None;
    /// Everything that shapes its results; as an experiment file's section, its field names
    /// are the keys.
    type Config: Clone + std::fmt::Debug + Send + Sync + Serialize + DeserializeOwned;
    /// Its main results, written as `summary.json`.
    type Summary: Serialize + DeserializeOwned;

    /// Fields of the configuration an experiment file may not set, by their dotted path in
    /// it, each with why; `preset` and `engine`, which the file's top-level keys set, are
    /// refused for every test.
    const FIXED_KEYS: &'static [(&'static str, &'static str)] = &[];
    /// Keys an experiment file gives under another name than the field's: (the key, the
    /// field's dotted path).
    const RENAMED_KEYS: &'static [(&'static str, &'static str)] = &[];
    /// Rough wall time of one run of each preset on the reference engine (s), paper then
    /// quick, measured on the project's 2-core machine, and how many times longer the
    /// Rapier engine takes: what the campaign's time left is estimated from.
    const EXPECTED_SECONDS: (f64, f64, f64);

    /// The configuration of `preset` on `engine`.
    fn preset(preset: Preset, engine: EngineKind) -> Self::Config;

    /// The engine `cfg` runs on.
    fn engine(cfg: &Self::Config) -> EngineKind;

    /// Sets the seed of the soil packing of `cfg`; `Err` says why there is none to set.
    fn set_seed(_cfg: &mut Self::Config, _seed: u64) -> std::result::Result<(), String> {
        Err(format!("the {} test draws no random numbers", Self::NAME.replace('_', " ")))
    }

    /// Checks `cfg` as an experiment file's run would take it: every field in its range,
    /// before anything is built; an error names the field ([`LabTest::key_of`]).
    fn check(cfg: &Self::Config) -> Result<()>;

    /// What `cfg` accepts but should warn about (a strain rate far above quasi-static), as
    /// the dotted key of the field (its configuration path, as [`LabTest::check`] names it)
    /// and the message; none by default.
    fn warnings(_cfg: &Self::Config) -> Vec<(String, String)> {
        Vec::new()
    }

    /// The dotted path in the configuration of a field its checks and runs name, where
    /// shared code names it otherwise (the soil's `specimen.porosity` is the soilbag's
    /// `soil.porosity`); by default the field itself.
    fn key_of(field: &str) -> String {
        field.to_string()
    }

    /// What to change in an experiment file when a run becomes unstable.
    fn stability_advice() -> String;

    /// Every case of `cfg` as a scene for another code (a LAMMPS deck), each with its
    /// folder name: the state the case's loading starts from (built, and consolidated or
    /// settled where the test does so, on the reference engine).
    fn export_scenes(cfg: &Self::Config, quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>>;

    /// Threads the configuration asks its cases to run on (0: not given).
    fn threads(_cfg: &Self::Config) -> usize {
        0
    }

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

/// Rough wall time of a run of test `T` at `preset` on `engine` (s), from
/// [`LabTest::EXPECTED_SECONDS`].
pub fn expected_seconds<T: LabTest>(preset: Preset, engine: EngineKind) -> f64 {
    let (paper, quick, rapier) = T::EXPECTED_SECONDS;
    let reference = match preset {
        Preset::Paper => paper,
        Preset::Quick => quick,
    };
    match engine {
        EngineKind::Reference => reference,
        EngineKind::Rapier => reference * rapier,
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
