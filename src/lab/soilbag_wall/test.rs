//! The wall test as the experiments run it.

use std::path::Path;

use super::build::build_wall;
use super::figures::write_wall_outputs;
use super::run::run_wall;
use super::summary::SoilbagWallSummary;
use super::SoilbagWallConfig;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;
use crate::lab::plan::CasePlan;
use crate::lab::{LabTest, Preset, TestKind};

/// A wall of soilbags under vertical load, as a [`LabTest`].
pub struct SoilbagWall;

impl LabTest for SoilbagWall {
    const KIND: TestKind = TestKind::SoilbagWall;
    const NAME: &'static str = "soilbag_wall";
    const IN_CAMPAIGN: bool = false;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] = &["settled", "settlement_m", "particle_steps_per_second"];
    type Config = SoilbagWallConfig;
    type Summary = SoilbagWallSummary;

    fn preset(preset: Preset, engine: EngineKind) -> SoilbagWallConfig {
        match preset {
            Preset::Paper => SoilbagWallConfig::paper(engine),
            Preset::Quick => SoilbagWallConfig::quick(engine),
        }
    }

    /// One loading per vertical stress.
    fn plan(cfg: &SoilbagWallConfig) -> Result<Vec<CasePlan>> {
        cfg.validate()?;
        cfg.sigma_v_kpa
            .iter()
            .map(|&kpa| {
                let w = build_wall(cfg, kpa * 1e3)?;
                let budget = cfg.bag.loading.max_consolidation_steps;
                Ok(CasePlan {
                    label: format!("soilbag wall {kpa} kPa"),
                    model: w.model,
                    steps: budget,
                    max_steps: budget,
                    steps_note: "at most: the loading ends when the wall has settled or a bond breaks".into(),
                    speeds: Vec::new(),
                })
            })
            .collect()
    }

    fn run(cfg: &SoilbagWallConfig, ctx: &RunContext, dir: &Path) -> Result<SoilbagWallSummary> {
        let r = run_wall(cfg, ctx, Some(dir))?;
        write_wall_outputs(&r, dir)?;
        Ok(r.summary())
    }
}
