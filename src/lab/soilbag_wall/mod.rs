//! A wall of soilbags under vertical load (beyond the paper): `rows` courses of `columns`
//! bags each, every bag filled as the soilbag test fills one, side by side and course on
//! course between a fixed base and a top plate that holds a vertical stress by servo. The
//! wall's faces are free. Between the disks of different bags the friction is the
//! interface-friction test's (`interface_mu`); within one bag the soilbag test's pair table
//! stays; the base and the top plate are rough (`platen_mu`), as in the stacked shear.
//!
//! The wall is the scene that shows where one machine ends: nine of the paper's bags are
//! about 85,000 disks. Its results are how the load spreads through the wall (each bag's
//! skin tension, squash and spread at the end; the middle column is held at its sides by its
//! neighbours, the outer ones are not) and what the loading cost: steps, wall-clock time
//! and particle-steps per second on the engine that ran it.
//!
//! All bags are copies of one bag as built (the same grains in each): filling a paper bag
//! consolidates its soil in a box, and nine different fillings would cost nine times that
//! for a scene whose bags then deform each under its own load.
//!
//! The test in files of one job each: the configuration and presets here, the wall in
//! [`build`], what it records and gives in [`result`], the loading in [`run`], the summary in [`summary`], the CSV files and figure in
//! [`figures`], and the test as the experiments run it in [`test`].

pub mod build;
pub mod figures;
pub mod result;
pub mod run;
pub mod summary;
pub mod test;

pub use build::{build_wall, WallBag, WallModel};
pub use figures::write_wall_outputs;
pub use result::{case_name, BagState, SoilbagWallResult, WallCase, WallRecord};
pub use run::{run_wall, run_wall_case};
pub use summary::SoilbagWallSummary;
pub use test::SoilbagWall;

use serde::{Deserialize, Serialize};

use super::bag::BagSpacing;
use super::bags::{bags_pairs, validate_bags, STACK_LOCAL_DAMPING};
use super::soilbag::SoilbagConfig;
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::compression::CONSOLIDATION_CHECK_STEPS;
use crate::model::PairTable;
use crate::paper;

/// The quick wall's budget of loading steps: it reached equilibrium ([`run::EQUILIBRIUM`])
/// in 934,200 at 10 kPa.
pub const QUICK_LOADING_STEPS: u64 = 1_500_000;

/// The paper wall's budget of loading steps: after 400,000 it had sunk 51 mm of its 300 and
/// still sank 0.6 mm per 10,000 steps, twice the quick wall's speed at that point; three
/// times the quick wall's budget, about 5 hours of one core.
pub const PAPER_LOADING_STEPS: u64 = 3_000_000;

/// A wall campaign: the wall loaded at each vertical stress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagWallConfig {
    /// Preset name, for outputs.
    pub preset: String,
    /// Each bag and its soil as the soilbag test takes them (the soil consolidated at the
    /// vertical stress, with `loading.consolidation_local_damping`), the top plate's servo,
    /// in `loading.local_damping` the damping of the wall while it is loaded, and in
    /// `loading.max_consolidation_steps` the most steps the loading may take; its pressures
    /// and strain settings are not used.
    pub bag: SoilbagConfig,
    /// Courses of bags, one on the other.
    pub rows: usize,
    /// Bags side by side in each course.
    pub columns: usize,
    /// Vertical stresses (kPa), one loading each.
    pub sigma_v_kpa: Vec<f64>,
    /// Friction coefficient between disks of different bags (the interface-friction test's).
    pub interface_mu: f64,
    /// Friction coefficient between the bags' skins and the base and top plate.
    pub platen_mu: f64,
    /// A record every this many steps (a multiple of the settling check's 200).
    pub record_steps: u64,
    /// Engine.
    pub engine: EngineKind,
}

impl SoilbagWallConfig {
    /// Three courses of three of the paper's bags (B = 0.2 m, H = 0.1 m, 0.2 mm overlapping
    /// disks, 400 N/m bonds, the soil of the biaxial test): about 85,000 disks, loaded to
    /// 10 kPa (the middle of the stacked shear's range, which two such bags carry).
    pub fn paper(engine: EngineKind) -> Self {
        let mut bag = SoilbagConfig::paper(engine);
        bag.loading.consolidation_local_damping = Some(bag.loading.consolidation_damping());
        bag.loading.local_damping = STACK_LOCAL_DAMPING;
        // The wall is damped locally, as it was run: not yet moved to the soilbag's dashpots.
        bag.contact_damping = 0.0;
        bag.bag_spacing = BagSpacing::Overlapping;
        bag.loading.max_consolidation_steps = PAPER_LOADING_STEPS;
        SoilbagWallConfig {
            preset: "paper".into(),
            bag,
            rows: 3,
            columns: 3,
            sigma_v_kpa: vec![10.0],
            interface_mu: paper::BAG_INTERFACE_MU,
            platen_mu: 1.0,
            record_steps: 10_000,
            engine,
        }
    }

    /// The same wall of the quick soilbag's bags (B = 0.1 m, H = 0.05 m, 0.5 mm disks).
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        let mut bag = SoilbagConfig::quick(engine);
        bag.loading.consolidation_local_damping = Some(bag.loading.consolidation_damping());
        bag.loading.local_damping = STACK_LOCAL_DAMPING;
        bag.contact_damping = 0.0;
        bag.bag_spacing = BagSpacing::Overlapping;
        bag.loading.max_consolidation_steps = QUICK_LOADING_STEPS;
        c.bag = bag;
        c
    }

    /// The soilbag configuration of one bag at vertical stress `sigma_v` (Pa).
    pub fn bag_config(&self, sigma_v: f64) -> SoilbagConfig {
        let mut c = self.bag.clone();
        c.confining_kpa = vec![sigma_v / 1e3];
        c.engine = self.engine;
        c
    }

    /// How many bags.
    pub fn bags(&self) -> usize {
        self.rows * self.columns
    }

    /// Checks the fields; a bag's field is named under `bag.`.
    pub fn validate(&self) -> Result<()> {
        validate_bags(&self.bag, &self.sigma_v_kpa, self.interface_mu, self.platen_mu)?;
        for (field, n) in [("rows", self.rows), ("columns", self.columns)] {
            if !(1..=10).contains(&n) {
                return Err(Error::invalid(field, n, "1 to 10"));
            }
        }
        if self.record_steps == 0 || self.record_steps % CONSOLIDATION_CHECK_STEPS != 0 {
            return Err(Error::invalid(
                "record_steps",
                self.record_steps,
                format!("a positive multiple of {CONSOLIDATION_CHECK_STEPS}"),
            ));
        }
        Ok(())
    }

    /// The pair table of the wall: each bag's own pairs as the soilbag test has them,
    /// `interface_mu` between the disks of different bags, `platen_mu` between the bags'
    /// skins and the base and top plate.
    pub fn pairs(&self) -> PairTable {
        bags_pairs(&self.bag.pairs(), self.bags(), 1, self.interface_mu, self.platen_mu)
    }
}
