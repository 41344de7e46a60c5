//! What an experiment will do, measured before it runs: each run's cases with their disks,
//! time step, steps and expected time on this machine (see [`crate::lab::plan`]), or the
//! first setting that cannot run, located in the file.

use super::run::run_error;
use super::{Experiment, ExperimentError, TestConfig};
use crate::engine::EngineKind;
use crate::lab::bag_friction::BagFriction;
use crate::lab::bag_tensile::BagTensile;
use crate::lab::plan::{estimate, reset_peak_memory, CaseEstimate, CasePlan};
use crate::lab::soil_biaxial::SoilBiaxial;
use crate::lab::soilbag::{Soilbag, SoilbagPlan};
use crate::lab::soilbag_wall::SoilbagWall;
use crate::lab::stacked_shear::StackedShear;
use crate::lab::LabTest;

/// One run of an experiment (a sweep point, or the whole file) and its cases' estimates.
#[derive(Clone, Debug)]
pub struct RunEstimate {
    /// The sweep point (`key=value,...`; empty without a sweep).
    pub label: String,
    /// The engine it runs on.
    pub engine: EngineKind,
    /// Its cases.
    pub cases: Vec<CaseEstimate>,
}

/// The cases of a configuration, and the engine they run on.
pub fn plan_config(config: &TestConfig) -> crate::Result<(EngineKind, Vec<CasePlan>)> {
    Ok(match config {
        TestConfig::SoilBiaxial(c) => (c.engine, SoilBiaxial::plan(c)?),
        TestConfig::BagTensile(c) => (c.engine, BagTensile::plan(c)?),
        TestConfig::BagFriction(c) => (c.engine, BagFriction::plan(c)?),
        TestConfig::Soilbag(c, contrast) => {
            (c.engine, Soilbag::plan(&SoilbagPlan { config: c.clone(), contrast: *contrast })?)
        }
        TestConfig::StackedShear(c) => (c.engine, StackedShear::plan(c)?),
        TestConfig::SoilbagWall(c) => (c.engine, SoilbagWall::plan(c)?),
    })
}

/// Builds every case of every run of `exp` and times a few steps of each; `each` sees
/// every run's estimate as soon as it is made.
pub fn estimate_experiment(
    exp: &Experiment,
    mut each: impl FnMut(&RunEstimate),
) -> Result<Vec<RunEstimate>, ExperimentError> {
    let mut out = Vec::with_capacity(exp.points.len());
    for p in &exp.points {
        let fail = |e| run_error(exp, Some(p), e);
        reset_peak_memory();
        let (engine, plans) = plan_config(&p.config).map_err(fail)?;
        let cases = plans.iter().map(|c| estimate(c, engine)).collect::<crate::Result<Vec<_>>>().map_err(fail)?;
        let run = RunEstimate { label: p.label.clone(), engine, cases };
        each(&run);
        out.push(run);
    }
    Ok(out)
}
