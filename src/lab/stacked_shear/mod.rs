//! Shear of two stacked soilbags (beyond the paper: its closing "further DEM work"). Two bags
//! built as the soilbag test builds them ([`crate::lab::soilbag::build_soilbag`]) lie one on
//! the other between a fixed base and a top plate that holds a vertical stress by servo; a
//! stop holds the lower bag at its right side while a plate pushes the upper bag from its
//! left at a constant speed. Between the disks of different bags the friction is the
//! interface-friction test's (`interface_mu`); within one bag the soilbag test's pair table
//! stays. The pusher and the top plate move together, as a shear box's upper frame and its
//! cap do: the base and the top plate are rough (`platen_mu`), the stop and the pusher
//! frictionless, so that the upper bag is carried by the frame and sheared against the lower
//! one rather than rolled over it (with a frictionless top plate at rest, in a first version,
//! the least-squares turn of the upper bag's skin reached 20 degrees over 30 mm of travel).
//! The shear stress is the frame's: the pusher's and the top plate's horizontal forces
//! together.
//!
//! Stresses are forces per metre of depth over the bags' width as built (`B`), so that
//! `tau / sigma_v` is the ratio of the pusher's force to the top plate's, whatever the
//! flattened bags' real contact width.
//!
//! Under the top plate the bags first flatten until their skins' tension holds the soil in
//! (the quick stack at 5 kPa sinks 12.3 mm, its skins then carry 61 N/m on average). Above
//! some vertical stress no tension the bond strength allows is enough, and the bags burst
//! while they are loaded: the run reports that instead of shearing them.
//!
//! The test in files of one job each: the configuration and presets here, the stack in
//! [`build`], what it records and gives in [`result`], the loading in [`load`], the shears
//! in [`run`], the summary in [`summary`], the CSV files and figures
//! in [`figures`], and the test as the experiments run it in [`test`].

pub mod build;
pub mod figures;
pub mod load;
pub mod measure;
pub mod result;
pub mod run;
pub mod summary;
pub mod test;

pub use build::{build_stack, StackedModel};
pub use figures::write_stacked_outputs;
pub use load::{load_for_shear, LoadedStack};
pub use measure::{read_stack, StackReading};
pub use result::{case_name, ShearCurve, ShearRecord, ShearSeries, StackBurst, StackedShearResult};
pub use run::{run_shear, run_stacked};
pub use summary::{ShearBagSummary, StackedShearSummary};
pub use test::StackedShear;

use serde::{Deserialize, Serialize};

use super::bag::BagSpacing;
use super::bags::{bags_pairs, validate_bags, STACK_LOCAL_DAMPING};
use super::soilbag::SoilbagConfig;
use crate::engine::EngineKind;
use crate::error::{check_positive, Error, Result};
use crate::model::{GroupId, PairTable};
use crate::paper;

/// The lower bag's soil.
pub const LOWER_SOIL: GroupId = GroupId(0);
/// The lower bag's disks.
pub const LOWER_BAG: GroupId = GroupId(1);
/// The upper bag's soil.
pub const UPPER_SOIL: GroupId = GroupId(2);
/// The upper bag's disks.
pub const UPPER_BAG: GroupId = GroupId(3);
/// The base and the top plate.
pub const PLATES: GroupId = GroupId(4);
/// The stop and the pusher.
pub const SIDES: GroupId = GroupId(5);

/// A stacked-shear campaign: every bag type at every vertical stress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackedShearConfig {
    /// Preset name, for outputs.
    pub preset: String,
    /// Each bag and its soil as the soilbag test takes them (each bag's soil consolidated at
    /// the vertical stress, with `loading.consolidation_local_damping`), the top plate's
    /// servo, and in `loading.local_damping` the damping of the stack while it is loaded;
    /// its `bag_spacing` is replaced by each of `bag_types`, its pressures and
    /// strain settings are not used.
    pub bag: SoilbagConfig,
    /// The bag types to shear.
    pub bag_types: Vec<BagSpacing>,
    /// Vertical stresses (kPa), one shear each.
    pub sigma_v_kpa: Vec<f64>,
    /// Friction coefficient between disks of different bags (the interface-friction test's).
    pub interface_mu: f64,
    /// Friction coefficient between the bags' disks and the base and top plate: rough, well
    /// above what the interface between the bags can take.
    pub platen_mu: f64,
    /// Speed of the pusher (m/s).
    pub shear_speed: f64,
    /// Local damping while the upper bag is pushed (the loading's is `bag.loading`'s).
    pub shear_local_damping: f64,
    /// The pusher's travel at the end (m).
    pub max_shear_displacement: f64,
    /// A record every this much travel (m); the plates' forces are averaged over it.
    pub record_displacement: f64,
    /// The peak is the largest mean of `tau / sigma_v` over this much travel (m): the force
    /// on the pusher swings as the bags' disks climb over one another.
    pub peak_window: f64,
    /// Engine.
    pub engine: EngineKind,
}

/// Local damping of the stack while it is sheared. On bodies in steady motion local damping
/// is a drag that grows with their speed. Measured on the quick stack at 10 kPa (overlapping
/// bags loaded at [`STACK_LOCAL_DAMPING`], the mean `tau / sigma_v` over 20 mm of travel):
/// sheared at 0.1 it fell from 0.203 to 0.168, 0.154, 0.146 and 0.1445 as the pusher slowed
/// from 0.05 to 0.025, 0.0125, 0.00625 and 0.003125 m/s; at 0.02 it was 0.151 at 0.025 m/s and
/// 0.146 at 0.0125; at 0.01, 0.1441 and 0.1430: within 1% of the slowest run at 0.1.
pub const SHEAR_LOCAL_DAMPING: f64 = 0.01;

/// The most steps the top plate may take to load the stack: the paper's stack at 25 kPa,
/// two bags flattening by 70 mm together until their skins hold the soil, settled in
/// 577,600 steps, beyond the soilbag test's 400,000 for a consolidation.
pub const STACK_LOADING_STEPS: u64 = 1_000_000;

/// The bags' soil consolidated as the soilbag test does it, the stack damped at
/// [`STACK_LOCAL_DAMPING`] and loaded within [`STACK_LOADING_STEPS`].
fn stack_loading(bag: &mut SoilbagConfig) {
    bag.loading.consolidation_local_damping = Some(bag.loading.consolidation_damping());
    bag.loading.local_damping = STACK_LOCAL_DAMPING;
    // The stack is damped locally, as it was run: not yet moved to the soilbag's dashpots.
    bag.contact_damping = 0.0;
    bag.loading.max_consolidation_steps = STACK_LOADING_STEPS;
}

impl StackedShearConfig {
    /// The paper's bags (B = 0.2 m, H = 0.1 m, 0.2 mm disks, 400 N/m bonds, the soil of the
    /// biaxial test), both bag types, loaded at [`STACK_LOCAL_DAMPING`] and pushed at 25 mm/s
    /// and [`SHEAR_LOCAL_DAMPING`] to 0.03 m (15% of B).
    pub fn paper(engine: EngineKind) -> Self {
        let mut bag = SoilbagConfig::paper(engine);
        stack_loading(&mut bag);
        StackedShearConfig {
            preset: "paper".into(),
            bag,
            bag_types: vec![BagSpacing::Overlapping, BagSpacing::NonOverlapping],
            sigma_v_kpa: vec![5.0, 10.0, 15.0, 20.0],
            interface_mu: paper::BAG_INTERFACE_MU,
            platen_mu: 1.0,
            shear_speed: 0.025,
            shear_local_damping: SHEAR_LOCAL_DAMPING,
            max_shear_displacement: 0.03,
            record_displacement: 5e-4,
            peak_window: 2e-3,
            engine,
        }
    }

    /// A small, fast version for tests and demonstrations: the quick soilbag's bags (B =
    /// 0.1 m, H = 0.05 m), both bag types at 5 and 10 kPa, pushed at 0.025 m/s to 0.02 m
    /// (20% of B).
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        c.bag = SoilbagConfig::quick(engine);
        stack_loading(&mut c.bag);
        c.sigma_v_kpa = vec![5.0, 10.0];
        c.max_shear_displacement = 0.02;
        c.record_displacement = 2.5e-4;
        c.peak_window = 1e-3;
        c
    }

    /// The soilbag configuration of one bag of type `bag` at vertical stress `sigma_v` (Pa).
    pub fn bag_config(&self, bag: BagSpacing, sigma_v: f64) -> SoilbagConfig {
        let mut c = self.bag.clone();
        c.bag_spacing = bag;
        c.confining_kpa = vec![sigma_v / 1e3];
        c.engine = self.engine;
        c
    }

    /// Checks the fields; a bag's field is named under `bag.`.
    pub fn validate(&self) -> Result<()> {
        validate_bags(&self.bag, &self.sigma_v_kpa, self.interface_mu, self.platen_mu)?;
        if self.bag_types.is_empty() {
            return Err(Error::invalid("bag_types", "[]", "at least one of overlapping, non_overlapping"));
        }
        check_positive("shear_speed", self.shear_speed)?;
        if !(0.0..1.0).contains(&self.shear_local_damping) {
            return Err(Error::invalid("shear_local_damping", self.shear_local_damping, "0 <= alpha < 1"));
        }
        check_positive("max_shear_displacement", self.max_shear_displacement)?;
        check_positive("record_displacement", self.record_displacement)?;
        check_positive("peak_window", self.peak_window)?;
        for (field, v) in [("record_displacement", self.record_displacement), ("peak_window", self.peak_window)] {
            if v > self.max_shear_displacement {
                return Err(Error::invalid(
                    field,
                    v,
                    format!("at most max_shear_displacement = {}", self.max_shear_displacement),
                ));
            }
        }
        Ok(())
    }

    /// The pair table of the stack: each bag's own pairs as the soilbag test has them,
    /// `interface_mu` between the disks of different bags, `platen_mu` between the bags'
    /// disks and the base and top plate.
    pub fn pairs(&self) -> PairTable {
        bags_pairs(&self.bag.pairs(), 2, 2, self.interface_mu, self.platen_mu)
    }
}
