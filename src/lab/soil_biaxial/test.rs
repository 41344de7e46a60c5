//! The soil biaxial test as the campaign and the experiments run it.

use std::path::Path;

use super::figures::write_biaxial_outputs;
use super::run::run_biaxial;
use super::summary::BiaxialSummary;
use super::BiaxialConfig;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;

/// The soil biaxial test as a [`LabTest`](crate::lab::LabTest).
pub struct SoilBiaxial;

impl crate::lab::LabTest for SoilBiaxial {
    const KIND: crate::lab::TestKind = crate::lab::TestKind::SoilBiaxial;
    const NAME: &'static str = "soil_biaxial";
    const IN_CAMPAIGN: bool = true;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] =
        &["confining_kpa", "peak_deviator_kpa", "final_deviator_kpa", "phi_deg", "fit_r2"];
    type Config = BiaxialConfig;
    type Summary = BiaxialSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> BiaxialConfig {
        match preset {
            crate::lab::Preset::Paper => BiaxialConfig::paper(engine),
            crate::lab::Preset::Quick => BiaxialConfig::quick(engine),
        }
    }

    fn plan(cfg: &BiaxialConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        super::run::plan_biaxial(cfg)
    }

    fn run(cfg: &BiaxialConfig, ctx: &RunContext, dir: &Path) -> Result<BiaxialSummary> {
        let r = run_biaxial(cfg, ctx, Some(dir))?;
        write_biaxial_outputs(&r, dir)?;
        Ok(r.summary())
    }

    /// `sweep_deviator_curves.png`: every point's deviator stress against axial strain, at
    /// each confining pressure.
    fn sweep_figures(points: &[crate::lab::SweepPoint], dir: &Path) -> Result<()> {
        let plot = crate::plot::LinePlot::new(
            "Soil biaxial tests: the sweep's runs",
            "axial strain (-)",
            "deviator sigma1 - sigma2 (kPa)",
        );
        let curves = crate::lab::sweep::SweepCurves {
            prefix: "biaxial_",
            suffix: "kpa.csv",
            case_label: crate::lab::sweep::kpa_label,
            x: ("axial_strain", 1.0),
            y: "deviator_kpa",
        };
        curves.save(points, plot, dir, "sweep_deviator_curves.png")
    }
}
