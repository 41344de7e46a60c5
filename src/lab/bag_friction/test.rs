//! The bag friction test as the campaign and the experiments run it.

use std::path::Path;

use super::figures::write_friction_outputs;
use super::run::run_friction;
use super::summary::FrictionSummary;
use super::FrictionConfig;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;

/// The bag friction test as a [`LabTest`](crate::lab::LabTest).
pub struct BagFriction;

impl crate::lab::LabTest for BagFriction {
    const NAME: &'static str = "bag_friction";
    const IN_CAMPAIGN: bool = true;
    const CHECKPOINTED: bool = false;
    const HEADLINE: &'static [&'static str] = &["overlapping_mu_eff", "non_overlapping_mu_eff"];
    type Config = FrictionConfig;
    const EXPECTED_SECONDS: (f64, f64, f64) = (730.0, 6.4, 6.8);
    type Summary = FrictionSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> FrictionConfig {
        let mut c = match preset {
            crate::lab::Preset::Paper => FrictionConfig::paper(),
            crate::lab::Preset::Quick => FrictionConfig::quick(),
        };
        c.engine = engine;
        c
    }

    fn engine(cfg: &FrictionConfig) -> EngineKind {
        cfg.engine
    }

    fn check(cfg: &FrictionConfig) -> Result<()> {
        cfg.validate()
    }

    fn stability_advice() -> String {
        format!("lower {s}.push_speed, or raise {s}.local_damping (< 1)", s = Self::NAME)
    }

    fn threads(cfg: &FrictionConfig) -> usize {
        cfg.threads
    }

    fn export_scenes(cfg: &FrictionConfig, _quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        crate::export::scenes::friction_scenes(cfg)
    }

    /// Every push: each bag type at each normal force, settled then pushed.
    fn plan(cfg: &FrictionConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        cfg.validate()?;
        let mut cases = Vec::new();
        for &bag in &cfg.bag_types {
            for &fn_n in &cfg.normal_forces {
                let setup = super::build::friction_model(cfg, bag, fn_n)?;
                let dt = crate::dynamics::World::new(&setup.model)?.dt();
                let push = (cfg.push_spacings * bag.distance(cfg.disk_radius) / (cfg.push_speed * dt)).ceil() as u64;
                let steps = cfg.settle_steps + push;
                cases.push(crate::lab::plan::CasePlan {
                    label: format!("bag friction {} Fn = {fn_n} N/m", bag.name()),
                    progress_label: format!("bag friction {} Fn = {fn_n} N/m", bag.name()),
                    model: setup.model,
                    steps,
                    max_steps: steps,
                    steps_note: format!("{} to settle, then the push", cfg.settle_steps),
                    speeds: vec![crate::lab::plan::WallSpeed {
                        field: "push_speed",
                        value: cfg.push_speed,
                        speed: cfg.push_speed,
                    }],
                });
            }
        }
        Ok(cases)
    }

    fn run(cfg: &FrictionConfig, ctx: &RunContext, dir: &Path) -> Result<FrictionSummary> {
        let r = run_friction(cfg, ctx)?;
        write_friction_outputs(&r, dir)?;
        Ok(r.summary())
    }

    /// The summary with each bag type's `mu_eff` also as `<bag>_mu_eff`, for the table.
    fn table_summary(summary: &FrictionSummary) -> serde_json::Value {
        let mut v = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
        for bag in ["overlapping", "non_overlapping"] {
            if let Some(mu) = v.get(bag).and_then(|b| b.get("mu_eff")).cloned() {
                v[format!("{bag}_mu_eff")] = mu;
            }
        }
        v
    }
}
