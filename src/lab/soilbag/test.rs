//! The soilbag test as a [`LabTest`]: what runs (the bagged campaign, and its unbagged
//! contrast if asked) and which preset the validation campaign takes.

use std::path::Path;

use super::run::{contrast_of, plan_soilbag};
use super::{run_soilbag, run_soilbag_with_contrast, write_soilbag_outputs, SoilbagConfig, SoilbagSummary};
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::context::RunContext;
use crate::lab::plan::CasePlan;
use crate::lab::sweep::{kpa_label, SweepCurves, SweepPoint};
use crate::lab::{LabTest, Preset, TestKind};
use crate::plot::{LegendPosition, LinePlot};

/// The pressures of the validation campaign's paper soilbag run (kPa), Fig. 9's points;
/// the paper preset alone runs 50 kPa.
pub const CAMPAIGN_PAPER_KPA: [f64; 4] = [25.0, 50.0, 75.0, 100.0];

/// What a soilbag run does: its configuration, and whether the same soil is also run
/// without a bag for Fig. 8's contrast.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilbagPlan {
    /// The bagged test.
    pub config: SoilbagConfig,
    /// Also run the unbagged contrast (only with a bag).
    pub contrast: bool,
}

/// The soilbag biaxial test.
pub struct Soilbag;

impl LabTest for Soilbag {
    const KIND: TestKind = TestKind::Soilbag;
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
    type Config = SoilbagPlan;
    type Summary = SoilbagSummary;

    fn preset(preset: Preset, engine: EngineKind) -> SoilbagPlan {
        let config = match preset {
            Preset::Paper => SoilbagConfig::paper(engine),
            Preset::Quick => SoilbagConfig::quick(engine),
        };
        SoilbagPlan { config, contrast: false }
    }

    /// The preset with its contrast, and at the paper preset all four pressures; the quick
    /// preset keeps its single 50 kPa, the costliest run of the quick campaign.
    fn campaign(preset: Preset, engine: EngineKind) -> SoilbagPlan {
        let mut plan = Self::preset(preset, engine);
        if preset == Preset::Paper {
            plan.config.confining_kpa = CAMPAIGN_PAPER_KPA.to_vec();
        }
        plan.contrast = true;
        plan
    }

    /// Each pressure, and with the contrast each again without the bag.
    fn plan(plan: &SoilbagPlan) -> Result<Vec<CasePlan>> {
        let mut cases = plan_soilbag(&plan.config)?;
        if plan.contrast && plan.config.with_bag {
            cases.extend(plan_soilbag(&contrast_of(&plan.config))?);
        }
        Ok(cases)
    }

    fn run(plan: &SoilbagPlan, ctx: &RunContext, dir: &Path) -> Result<SoilbagSummary> {
        let r = if plan.contrast && plan.config.with_bag {
            run_soilbag_with_contrast(&plan.config, ctx, dir, None)?.0
        } else {
            let r = run_soilbag(&plan.config, ctx, Some(dir))?;
            write_soilbag_outputs(&r, dir, None, None)?;
            r
        };
        Ok(r.summary())
    }

    /// `sweep_soilbag_curves.png`: every point's sigma1 against axial strain, at each
    /// confining pressure (the bagged runs).
    fn sweep_figures(points: &[SweepPoint], dir: &Path) -> Result<()> {
        let plot = LinePlot::new("Soilbag biaxial tests: the sweep's runs", "axial strain (-)", "sigma1 (kPa)")
            .legend(LegendPosition::LowerRight);
        let curves = SweepCurves {
            prefix: "soilbag_",
            suffix: "kpa.csv",
            case_label: kpa_label,
            x: ("axial_strain", 1.0),
            y: "sigma1_kpa",
        };
        curves.save(points, plot, dir, "sweep_soilbag_curves.png")
    }
}
