//! Shear of two stacked soilbags (beyond the paper: its closing "further DEM work"). Two bags
//! built as the soilbag test builds them ([`crate::lab::soilbag::build_soilbag`]) lie one on
//! the other between a fixed base and a top plate that holds a vertical stress by servo.
//! Once loaded, each bag is held on three sides by a rigid frame, as a laboratory's shear box
//! holds it (`framed`, the presets; [`build::place_frames`]): the lower frame (the base and
//! two side walls up to just below the interface) fixed, the upper frame (the top plate and
//! two side walls from just above it) pushed at a constant speed while the plate's servo
//! holds the stress, until the shear is steady ([`StackedShearConfig::steady_change`]).
//! Unframed (the first version), a stop holds the lower bag at its right side and a pusher
//! moves the upper bag from its left. Between the disks of different bags the friction is
//! the interface-friction test's (`interface_mu`); each bag's soil rests on its skin with
//! `bag_soil_mu`; the rest of one bag's pairs are the soilbag test's. The base and the top
//! plate are rough (`platen_mu`), the side walls frictionless. The shear stress is the upper
//! frame's horizontal force. The limit check ([`run_limit_shear`]) shears framed bags of
//! solid soil: the interface alone.
//!
//! Stresses are forces per metre of depth over the bags' width as built (`B`), so that
//! `tau / sigma_v` is the ratio of the frame's horizontal force to the top plate's, whatever
//! the flattened bags' real contact width.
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
pub use result::{
    case_name, LimitCheck, ShearCurve, ShearRecord, ShearSeries, StackBurst, StackTear, StackedShearResult,
    LIMIT_CHECK_TOLERANCE,
};
pub use run::{run_limit_shear, run_shear, run_stacked};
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
    /// Each bag held on three sides by a rigid frame, as a laboratory's shear box holds it
    /// (see [`build::place_frames`]); `false` is the unframed stack of the first version: a
    /// stop beside the lower bag and a pusher beside the upper one, whose soil then slides
    /// inside its own skin (docs/MODEL.md).
    #[serde(default)]
    pub framed: bool,
    /// The gap between the frames' ends at the interface (m): the lower frame stops half of
    /// it below the interface, the upper frame half of it above.
    #[serde(default = "default_frame_gap")]
    pub frame_gap: f64,
    /// Friction coefficient between each bag's soil and its own skin (the paper's 0 in its
    /// tests, Table 1).
    #[serde(default)]
    pub bag_soil_mu: f64,
    /// The travel over which the shear must be flat to be steady sliding (m).
    #[serde(default = "default_steady_window")]
    pub steady_window: f64,
    /// Steady sliding: the least-squares line of `tau / sigma_v` over the last
    /// `steady_window` of travel changes across it by at most this share of its mean. The
    /// shear stops there, or at `max_shear_displacement` unsteady.
    #[serde(default = "default_steady_change")]
    pub steady_change: f64,
    /// Also shear framed bags whose soil is a bonded solid at the first vertical stress:
    /// the interface alone, whose peak `tau / sigma_v` the interface-friction test's strips
    /// give (Fig. 6).
    #[serde(default)]
    pub limit_check: bool,
    /// Engine.
    pub engine: EngineKind,
}

fn default_frame_gap() -> f64 {
    FRAME_GAP_DIAMETERS * paper::SOIL_DMAX
}

fn default_steady_window() -> f64 {
    10e-3
}

fn default_steady_change() -> f64 {
    STEADY_CHANGE
}

/// The frames' gap at the interface in the largest soil grains' diameters: wide enough
/// that no grain wedges between the frames, small against the bags' height.
pub const FRAME_GAP_DIAMETERS: f64 = 1.0;

/// The paper preset's steady-sliding bound on the change of `tau / sigma_v` across
/// `steady_window` (and on its standard error), as a share of its mean.
pub const STEADY_CHANGE: f64 = 0.05;

/// The efficiency `tan(delta) / tan(phi)` of a woven geotextile on sand (Martin, Koerner
/// and Whitty, 1984, report 0.7 to 0.9 for woven geotextiles on sands; Koerner's
/// *Designing with Geosynthetics* tabulates the same range): 0.8, taken on the disks'
/// friction coefficient.
pub const GEOTEXTILE_SOIL_EFFICIENCY: f64 = 0.8;

/// The bag-soil friction coefficient of the shear presets: [`GEOTEXTILE_SOIL_EFFICIENCY`]
/// times the soil's, 0.8 x 0.2 (written out, so that experiment files give the same bits).
pub const GEOTEXTILE_SOIL_MU: f64 = 0.16;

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
    /// biaxial test), both bag types in frames at four vertical stresses, the bags' soil on
    /// their skin at [`GEOTEXTILE_SOIL_MU`], loaded at [`STACK_LOCAL_DAMPING`] and pushed at
    /// 25 mm/s and [`SHEAR_LOCAL_DAMPING`] until steady ([`STEADY_CHANGE`]) over 10 mm, at
    /// most 0.05 m (25% of B), with the limit check.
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
            max_shear_displacement: 0.05,
            record_displacement: 5e-4,
            peak_window: 2e-3,
            framed: true,
            frame_gap: default_frame_gap(),
            bag_soil_mu: GEOTEXTILE_SOIL_MU,
            steady_window: 10e-3,
            steady_change: STEADY_CHANGE,
            limit_check: true,
            engine,
        }
    }

    /// A small, fast version for tests and demonstrations: the quick soilbag's bags (B =
    /// 0.1 m, H = 0.05 m), both bag types at 5 and 10 kPa, pushed at 0.025 m/s until steady
    /// within 10% over 5 mm (its few grains swing by about 0.03 about a `tau / sigma_v` of
    /// 0.2), at most 0.025 m (25% of B).
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        c.bag = SoilbagConfig::quick(engine);
        stack_loading(&mut c.bag);
        c.sigma_v_kpa = vec![5.0, 10.0];
        c.max_shear_displacement = 0.025;
        c.record_displacement = 2.5e-4;
        c.peak_window = 1e-3;
        c.steady_window = 5e-3;
        c.steady_change = 0.1;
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
        check_positive("steady_window", self.steady_window)?;
        check_positive("steady_change", self.steady_change)?;
        if self.framed {
            check_positive("frame_gap", self.frame_gap)?;
            if self.frame_gap >= 0.5 * self.bag.bag_h {
                return Err(Error::invalid(
                    "frame_gap",
                    self.frame_gap,
                    format!("below half the bags' height, {}", 0.5 * self.bag.bag_h),
                ));
            }
        }
        if !(self.bag_soil_mu >= 0.0 && self.bag_soil_mu.is_finite()) {
            return Err(Error::invalid("bag_soil_mu", self.bag_soil_mu, "a friction coefficient >= 0"));
        }
        for (field, v) in [
            ("record_displacement", self.record_displacement),
            ("peak_window", self.peak_window),
            ("steady_window", self.steady_window),
        ] {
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

    /// The pair table of the stack: each bag's own pairs as the soilbag test has them but
    /// `bag_soil_mu` between its soil and its skin, `interface_mu` between the disks of
    /// different bags, `platen_mu` between the bags' disks and the base and top plate.
    pub fn pairs(&self) -> PairTable {
        let mut t = bags_pairs(&self.bag.pairs(), 2, 2, self.interface_mu, self.platen_mu);
        for (soil, skin) in [(LOWER_SOIL, LOWER_BAG), (UPPER_SOIL, UPPER_BAG)] {
            let mut c = *t.get(soil, skin);
            c.mu = self.bag_soil_mu;
            t.set(soil, skin, c);
        }
        t
    }
}
