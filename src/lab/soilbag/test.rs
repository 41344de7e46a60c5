//! The soilbag test as a [`LabTest`]: what runs (the bagged campaign, and its unbagged
//! contrast if asked) and which preset the validation campaign takes.

use std::path::Path;

use super::run::{contrast_of, plan_soilbag};
use super::{run_soilbag, run_soilbag_with_contrast, soil_key, write_soilbag_outputs, SoilbagConfig, SoilbagSummary};
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;
use crate::lab::plan::CasePlan;
use crate::lab::sweep::{kpa_label, SweepCurves, SweepPoint};
use crate::lab::{LabTest, Preset};
use crate::plot::{LegendPosition, LinePlot};

/// The pressures of the validation campaign's paper soilbag run (kPa), Fig. 9's points;
/// the paper preset alone runs 50 kPa.
pub const CAMPAIGN_PAPER_KPA: [f64; 4] = [25.0, 50.0, 75.0, 100.0];

/// The soilbag biaxial test.
pub struct Soilbag;

impl LabTest for Soilbag {
    const NAME: &'static str = "soilbag";
    const IN_CAMPAIGN: bool = true;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] = &[
        "confining_kpa",
        "sigma1_at_break_kpa",
        "theory_sigma1_kpa",
        "axial_strain_at_break",
        "broke",
        "max_tension_n_per_m",
    ];
    const SWEEP_STRENGTH: Option<(&'static str, &'static str)> =
        Some(("sigma1_at_break_kpa", "sigma1 at the first bond break (kPa)"));
    type Config = SoilbagConfig;
    const EXPECTED_SECONDS: (f64, f64, f64) = (5000.0, 140.0, 1.7);
    const FIXED_KEYS: &'static [(&'static str, &'static str)] = &[
        ("soil.width", "the soil fills the bag, so its size follows from bag_b and bag_h"),
        ("soil.height", "the soil fills the bag, so its size follows from bag_b and bag_h"),
        ("soil.seed", "the top-level key seed sets it"),
    ];
    type Summary = SoilbagSummary;

    fn preset(preset: Preset, engine: EngineKind) -> SoilbagConfig {
        match preset {
            Preset::Paper => SoilbagConfig::paper(engine),
            Preset::Quick => SoilbagConfig::quick(engine),
        }
    }

    fn engine(cfg: &SoilbagConfig) -> EngineKind {
        cfg.engine
    }

    fn set_seed(cfg: &mut SoilbagConfig, seed: u64) -> std::result::Result<(), String> {
        cfg.soil.seed = seed;
        Ok(())
    }

    fn warnings(cfg: &SoilbagConfig) -> Vec<(String, String)> {
        cfg.loading
            .rate_warning("loading.strain_rate")
            .map(|w| ("loading.strain_rate".to_string(), w))
            .into_iter()
            .collect()
    }

    fn check(cfg: &SoilbagConfig) -> Result<()> {
        cfg.validate()?;
        cfg.check_soil_fits()?;
        crate::lab::specimen::check_porosity_floor(cfg.soil.porosity, "specimen.porosity")?;
        cfg.check_loading_speed()
    }

    /// The soil's checks name its fields under `specimen.` and `grading.`; it is `soil`.
    fn key_of(field: &str) -> String {
        soil_key(field)
    }

    fn stability_advice() -> String {
        crate::lab::compression::stability_advice(Self::NAME)
    }

    fn export_scenes(cfg: &SoilbagConfig, quiet: bool) -> Result<Vec<(String, crate::export::scenes::Scene)>> {
        crate::export::scenes::soilbag_scenes(cfg, quiet)
    }

    /// The preset with its contrast, and at the paper preset all four pressures; the quick
    /// preset keeps its single 50 kPa, the costliest run of the quick campaign.
    fn campaign(preset: Preset, engine: EngineKind) -> SoilbagConfig {
        let mut cfg = Self::preset(preset, engine);
        if preset == Preset::Paper {
            cfg.confining_kpa = CAMPAIGN_PAPER_KPA.to_vec();
        }
        cfg.contrast = true;
        cfg
    }

    /// Each pressure, and with the contrast each again without the bag.
    fn plan(cfg: &SoilbagConfig) -> Result<Vec<CasePlan>> {
        let mut cases = plan_soilbag(cfg)?;
        if cfg.contrast && cfg.with_bag {
            cases.extend(plan_soilbag(&contrast_of(cfg))?);
        }
        Ok(cases)
    }

    fn run(cfg: &SoilbagConfig, ctx: &RunContext, dir: &Path) -> Result<SoilbagSummary> {
        let r = if cfg.contrast && cfg.with_bag {
            run_soilbag_with_contrast(cfg, ctx, dir, None)?.0
        } else {
            let r = run_soilbag(cfg, ctx, Some(dir))?;
            write_soilbag_outputs(&r, dir, None, None)?;
            r
        };
        Ok(r.summary())
    }

    /// `sweep_soilbag_curves.png`: every point's sigma1 against axial strain, at each
    /// confining pressure (the bagged runs).
    fn sweep_figures(points: &[SweepPoint], dir: &Path) -> Result<()> {
        let plot = LinePlot::new("Soilbag biaxial tests: the sweep's runs", "axial strain (-)", "sigma1 (kPa)")
            .legend(LegendPosition::Right);
        let curves = SweepCurves {
            prefix: "soilbag_",
            suffix: "kpa.csv",
            case_label: kpa_label,
            x: ("axial_strain", 1.0),
            y: "sigma1_kpa",
            first_break: Some(("axial_strain_at_break", "sigma1_at_break_kpa")),
        };
        curves.save(points, plot, dir, "sweep_soilbag_curves.png")
    }
}
