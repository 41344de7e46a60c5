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
    const NAME: &'static str = "soil_biaxial";
    const IN_CAMPAIGN: bool = true;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] =
        &["confining_kpa", "peak_deviator_kpa", "final_deviator_kpa", "phi_deg", "fit_r2"];
    const SWEEP_STRENGTH: Option<(&'static str, &'static str)> = Some(("peak_deviator_kpa", "peak deviator (kPa)"));
    type Config = BiaxialConfig;
    const EXPECTED_SECONDS: (f64, f64, f64) = (1850.0, 32.0, 4.4);
    const FIXED_KEYS: &'static [(&'static str, &'static str)] = &[("specimen.seed", "the top-level key seed sets it")];
    type Summary = BiaxialSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> BiaxialConfig {
        match preset {
            crate::lab::Preset::Paper => BiaxialConfig::paper(engine),
            crate::lab::Preset::Quick => BiaxialConfig::quick(engine),
        }
    }

    fn engine(cfg: &BiaxialConfig) -> EngineKind {
        cfg.engine
    }

    fn set_seed(cfg: &mut BiaxialConfig, seed: u64) -> std::result::Result<(), String> {
        cfg.specimen.seed = seed;
        Ok(())
    }

    fn warnings(cfg: &BiaxialConfig) -> Vec<(String, String)> {
        cfg.loading
            .rate_warning("loading.strain_rate")
            .map(|w| ("loading.strain_rate".to_string(), w))
            .into_iter()
            .collect()
    }

    fn check(cfg: &BiaxialConfig) -> Result<()> {
        cfg.validate()?;
        crate::lab::specimen::check_porosity_floor(cfg.specimen.porosity, "specimen.porosity")?;
        cfg.check_loading_speed()
    }

    /// The grading's checks name its fields under `grading.`; it is the specimen's.
    fn key_of(field: &str) -> String {
        match field.strip_prefix("grading.") {
            Some(rest) => format!("specimen.grading.{rest}"),
            None => field.to_string(),
        }
    }

    fn stability_advice() -> String {
        crate::lab::compression::stability_advice(Self::NAME)
    }

    fn export_scenes(cfg: &BiaxialConfig, quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        crate::export::scenes::soil_biaxial_scenes(cfg, quiet)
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
        )
        .legend(crate::plot::LegendPosition::Right);
        let curves = crate::lab::sweep::SweepCurves {
            prefix: "biaxial_",
            suffix: "kpa.csv",
            case_label: crate::lab::sweep::kpa_label,
            x: ("axial_strain", 1.0),
            y: "deviator_kpa",
            first_break: None,
        };
        curves.save(points, plot, dir, "sweep_deviator_curves.png")
    }
}
