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
    const KIND: crate::lab::TestKind = crate::lab::TestKind::BagFriction;
    const CHECKPOINTED: bool = false;
    const HEADLINE: &'static [&'static str] = &["overlapping_mu_eff", "non_overlapping_mu_eff"];
    type Config = FrictionConfig;
    type Summary = FrictionSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> FrictionConfig {
        let mut c = match preset {
            crate::lab::Preset::Paper => FrictionConfig::paper(),
            crate::lab::Preset::Quick => FrictionConfig::quick(),
        };
        c.engine = engine;
        c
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
