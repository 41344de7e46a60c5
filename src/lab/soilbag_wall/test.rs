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
use crate::lab::{LabTest, Preset};

/// A wall of soilbags under vertical load, as a [`LabTest`].
pub struct SoilbagWall;

impl LabTest for SoilbagWall {
    const NAME: &'static str = "soilbag_wall";
    const IN_CAMPAIGN: bool = false;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] = &["settled", "settlement_m", "particle_steps_per_second"];
    type Config = SoilbagWallConfig;
    // To equilibrium: the quick wall's 934,200 steps took 1,117 s beside two other jobs; the
    // paper wall's 400,000 steps took 2,370 s and it needs several times more; the Rapier
    // engine ran the paper wall at 0.12 of the reference's speed.
    const EXPECTED_SECONDS: (f64, f64, f64) = (18000.0, 1100.0, 8.0);
    const FIXED_KEYS: &'static [(&'static str, &'static str)] = &[
        ("bag.preset", "the top-level key preset sets it"),
        ("bag.engine", "the top-level key engine sets it"),
        ("bag.with_bag", "the test is of bags"),
        ("bag.contrast", "the test is of bags"),
        ("bag.confining_kpa", "sigma_v_kpa sets the stresses"),
        ("bag.max_strain", "the bags are not compressed to a break"),
        ("bag.post_break_strain", "the bags are not compressed to a break"),
        ("bag.strength_window", "the bags are not compressed to a break"),
        ("bag.snapshot_strain", "the bags are not compressed to a break"),
        ("bag.slow_near_break", "the bags are not compressed to a break"),
        ("bag.phi_deg", "the test draws no theory line"),
        ("bag.soil_phi", "the test draws no theory line"),
        ("bag.soil.width", "the soil fills the bag"),
        ("bag.soil.height", "the soil fills the bag"),
        ("bag.soil.seed", "the top-level key seed sets it"),
        ("bag.loading.strain_rate", "the top plate's servo loads the wall"),
        ("bag.loading.record_strain", "records follow record_steps"),
    ];
    const RENAMED_KEYS: &'static [(&'static str, &'static str)] = &[("bag_spacing", "bag.bag_spacing")];
    type Summary = SoilbagWallSummary;

    fn preset(preset: Preset, engine: EngineKind) -> SoilbagWallConfig {
        match preset {
            Preset::Paper => SoilbagWallConfig::paper(engine),
            Preset::Quick => SoilbagWallConfig::quick(engine),
        }
    }

    fn engine(cfg: &SoilbagWallConfig) -> EngineKind {
        cfg.engine
    }

    fn set_seed(cfg: &mut SoilbagWallConfig, seed: u64) -> std::result::Result<(), String> {
        cfg.bag.soil.seed = seed;
        Ok(())
    }

    fn check(cfg: &SoilbagWallConfig) -> Result<()> {
        cfg.validate()?;
        crate::lab::specimen::check_porosity_floor(cfg.bag.soil.porosity, "bag.specimen.porosity")
    }

    fn key_of(field: &str) -> String {
        crate::lab::bags::bag_key(field)
    }

    fn stability_advice() -> String {
        format!("lower {s}.bag.loading.servo_max_speed, or raise {s}.bag.loading.local_damping (< 1)", s = Self::NAME)
    }

    fn export_scenes(cfg: &SoilbagWallConfig, _quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        crate::export::scenes::wall_scenes(cfg)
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
                    progress_label: format!("{} soilbag wall {kpa} kPa", cfg.engine.name()),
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
