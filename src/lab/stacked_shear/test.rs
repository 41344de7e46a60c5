//! The stacked-shear test as the experiments run it.

use std::path::Path;

use super::build::build_stack;
use super::figures::{write_stacked_outputs, write_sweep_curves};
use super::run::run_stacked;
use super::summary::StackedShearSummary;
use super::StackedShearConfig;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;
use crate::lab::plan::{refuse_certainly_too_fast, CasePlan, WallSpeed};
use crate::lab::{LabTest, Preset, SweepPoint};

/// Two stacked soilbags in shear, as a [`LabTest`].
pub struct StackedShear;

impl LabTest for StackedShear {
    const NAME: &'static str = "stacked_shear";
    const IN_CAMPAIGN: bool = false;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] = &["overlapping_friction_angle_deg", "non_overlapping_friction_angle_deg"];
    type Config = StackedShearConfig;
    const EXPECTED_SECONDS: (f64, f64, f64) = (40000.0, 800.0, 3.0);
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
        ("bag.bag_spacing", "bag_types sets it"),
        ("bag.loading.strain_rate", "the pusher's speed is shear_speed"),
        ("bag.loading.record_strain", "records follow record_displacement"),
    ];
    type Summary = StackedShearSummary;

    fn preset(preset: Preset, engine: EngineKind) -> StackedShearConfig {
        match preset {
            Preset::Paper => StackedShearConfig::paper(engine),
            Preset::Quick => StackedShearConfig::quick(engine),
        }
    }

    fn engine(cfg: &StackedShearConfig) -> EngineKind {
        cfg.engine
    }

    fn set_seed(cfg: &mut StackedShearConfig, seed: u64) -> std::result::Result<(), String> {
        cfg.bag.soil.seed = seed;
        Ok(())
    }

    /// Besides the fields, a shear certainly too fast for the time step of the bags'
    /// disks ([`crate::lab::soilbag::SoilbagConfig::most_radius_per_step`]), before they
    /// are built.
    fn check(cfg: &StackedShearConfig) -> Result<()> {
        cfg.validate()?;
        crate::lab::specimen::check_porosity_floor(cfg.bag.soil.porosity, "bag.specimen.porosity")?;
        let shear = [WallSpeed { field: "shear_speed", value: cfg.shear_speed, speed: cfg.shear_speed }];
        for &bag in &cfg.bag_types {
            for &kpa in &cfg.sigma_v_kpa {
                if let Some(radius_per_step) = cfg.bag_config(bag, kpa * 1e3).most_radius_per_step() {
                    refuse_certainly_too_fast(&shear, radius_per_step)?;
                }
            }
        }
        Ok(())
    }

    fn key_of(field: &str) -> String {
        crate::lab::bags::bag_key(field)
    }

    fn stability_advice() -> String {
        format!(
            "lower {s}.shear_speed or {s}.bag.loading.servo_max_speed, or raise {s}.bag.loading.local_damping (< 1)",
            s = Self::NAME
        )
    }

    fn export_scenes(cfg: &StackedShearConfig, quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        crate::export::scenes::stacked_scenes(cfg, quiet)
    }

    /// Every shear: each bag type at each vertical stress, loaded then pushed (the most
    /// travel: a shear stops once steady), and the limit check's pushes.
    fn plan(cfg: &StackedShearConfig) -> Result<Vec<CasePlan>> {
        cfg.validate()?;
        let mut cases = Vec::new();
        for &bag in &cfg.bag_types {
            for &kpa in &cfg.sigma_v_kpa {
                let s = build_stack(cfg, bag, kpa * 1e3)?;
                let dt = crate::dynamics::World::new(&s.model)?.dt();
                let shear = (cfg.max_shear_displacement / (cfg.shear_speed * dt)).ceil() as u64;
                cases.push(CasePlan {
                    label: format!("stacked shear {} {kpa} kPa", bag.name()),
                    progress_label: super::run::shear_label(cfg, bag, kpa),
                    model: s.model,
                    steps: shear,
                    max_steps: shear + cfg.bag.loading.max_consolidation_steps,
                    steps_note: "the shear; the loading adds the steps the bags take to settle under the top plate \
                                 (176,000 for the quick stack at 5 kPa, 577,600 for the paper stack at 25 kPa)"
                        .into(),
                    speeds: vec![WallSpeed { field: "shear_speed", value: cfg.shear_speed, speed: cfg.shear_speed }],
                });
            }
        }
        if cfg.limit_check {
            let kpa = cfg.sigma_v_kpa[0];
            for &bag in &cfg.bag_types {
                let mut s = build_stack(cfg, bag, kpa * 1e3)?;
                super::build::bond_soils(&mut s, cfg);
                let dt = crate::dynamics::World::new(&s.model)?.dt();
                let speed = cfg.shear_speed * super::run::LIMIT_SPEED_FACTOR;
                let travel = super::run::LIMIT_SPACINGS * bag.distance(cfg.bag.bag_disk_radius);
                let push = (travel / (speed * dt)).ceil() as u64;
                cases.push(CasePlan {
                    label: format!("limit check {} {kpa} kPa", bag.name()),
                    progress_label: format!("{} (solid soil)", super::run::shear_label(cfg, bag, kpa)),
                    model: s.model,
                    steps: push,
                    max_steps: push + cfg.bag.loading.max_consolidation_steps,
                    steps_note: "the push; the solid bags settle under the top plate in a few thousand steps".into(),
                    speeds: vec![WallSpeed { field: "shear_speed", value: cfg.shear_speed, speed }],
                });
            }
        }
        Ok(cases)
    }

    fn run(cfg: &StackedShearConfig, ctx: &RunContext, dir: &Path) -> Result<StackedShearSummary> {
        let r = run_stacked(cfg, ctx, Some(dir))?;
        write_stacked_outputs(&r, dir)?;
        Ok(r.summary())
    }

    /// `sweep_shear_curves.png`: every point's shear curves in one figure.
    fn sweep_figures(points: &[SweepPoint], dir: &Path) -> Result<()> {
        write_sweep_curves(points, dir)
    }

    /// The summary with each bag type's envelope angle also as `<bag>_friction_angle_deg`.
    fn table_summary(summary: &StackedShearSummary) -> serde_json::Value {
        let mut v = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
        for bag in ["overlapping", "non_overlapping"] {
            if let Some(a) = v.get(bag).and_then(|b| b.get("friction_angle_deg")).cloned() {
                v[format!("{bag}_friction_angle_deg")] = a;
            }
        }
        v
    }
}
