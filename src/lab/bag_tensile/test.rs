//! The tensile test as a lab test.

use std::path::Path;

use super::{run_tensile, tensile_model, write_tensile_outputs, TensileConfig, TensileSummary};
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;

/// The bag tensile test as a [`LabTest`](crate::lab::LabTest).
pub struct BagTensile;

impl crate::lab::LabTest for BagTensile {
    const NAME: &'static str = "bag_tensile";
    const IN_CAMPAIGN: bool = true;
    const CHECKPOINTED: bool = false;
    const HEADLINE: &'static [&'static str] =
        &["strength_n_per_m", "stiffness_n_per_m", "strain_at_break", "bonds_broken"];
    const SWEEP_STRENGTH: Option<(&'static str, &'static str)> = Some(("strength_n_per_m", "strip strength (N/m)"));
    type Config = TensileConfig;
    const EXPECTED_SECONDS: (f64, f64, f64) = (64.0, 0.6, 3.0);
    type Summary = TensileSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> TensileConfig {
        let mut c = match preset {
            crate::lab::Preset::Paper => TensileConfig::paper(),
            crate::lab::Preset::Quick => TensileConfig::quick(),
        };
        c.engine = engine;
        c
    }

    fn engine(cfg: &TensileConfig) -> EngineKind {
        cfg.engine
    }

    fn check(cfg: &TensileConfig) -> Result<()> {
        cfg.validate()
    }

    fn stability_advice() -> String {
        format!("lower {s}.pull_speed, or raise {s}.local_damping (< 1)", s = Self::NAME)
    }

    fn export_scenes(cfg: &TensileConfig, _quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        Ok(vec![("bag_tensile".into(), crate::export::scenes::tensile_scene(cfg, "bag_tensile")?)])
    }

    /// The strip, pulled to the break its stiffness and strength predict, and on to
    /// `post_break_strain`.
    fn plan(cfg: &TensileConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        cfg.validate()?;
        let (model, chain) = tensile_model(cfg)?;
        let dt = crate::dynamics::World::new(&model)?.dt();
        let expected_break = cfg.bond.tensile_strength / chain.analytic_stiffness(&cfg.bond);
        let steps_to = |strain: f64| (strain * chain.length / (2.0 * cfg.pull_speed) / dt).ceil() as u64;
        Ok(vec![crate::lab::plan::CasePlan {
            label: "bag tensile strip".into(),
            progress_label: format!("tensile {}", cfg.engine.name()),
            model,
            steps: steps_to(expected_break + cfg.post_break_strain),
            max_steps: steps_to(3.0 * expected_break) + 10,
            steps_note: format!(
                "to the break at strain {expected_break:.3} (strength over stiffness), then {} more",
                cfg.post_break_strain
            ),
            speeds: vec![crate::lab::plan::WallSpeed {
                field: "pull_speed",
                value: cfg.pull_speed,
                speed: cfg.pull_speed,
            }],
        }])
    }

    fn run(cfg: &TensileConfig, ctx: &RunContext, dir: &Path) -> Result<TensileSummary> {
        let r = run_tensile(cfg, ctx)?;
        write_tensile_outputs(&r, dir)?;
        Ok(r.summary())
    }

    /// `sweep_tensile_curves.png`: every point's tension against strain.
    fn sweep_figures(points: &[crate::lab::SweepPoint], dir: &Path) -> Result<()> {
        let plot = crate::plot::LinePlot::new("Bag tensile tests: the sweep's runs", "strain (-)", "tension T (N/m)")
            .legend(crate::plot::LegendPosition::Right);
        let curves = crate::lab::sweep::SweepCurves {
            prefix: "tensile",
            suffix: ".csv",
            case_label: str::to_string,
            x: ("strain", 1.0),
            y: "tension_n_per_m",
            first_break: Some(("strain_at_break", "strength_n_per_m")),
        };
        curves.save(points, plot, dir, "sweep_tensile_curves.png")
    }
}
