//! The bag tensile test (docs/MODEL.md §4.2, paper §2.2 and Fig. 4): a straight bonded
//! strip pulled apart at its two end disks at a slow constant rate until a bond breaks.
//!
//! The tension T (N per metre of thickness) is measured as the reaction on the pulled end
//! disks and checked against the bond forces; strain is the elongation over the initial
//! distance between the pulled disks.
//!
//! The strip starts with the velocity profile of a uniform stretch, so every bond carries
//! the same tension to rounding: all of them reach the strength in the same step and the
//! whole strip comes apart at once (`bonds_broken` = all bonds). That is the exact answer
//! for an ideal uniform strip; a real one fails at its weakest bond.

mod build;
mod figures;
mod run;
mod summary;
mod test;

pub use build::tensile_model;
pub use figures::write_tensile_outputs;
pub use run::{run_tensile, TensilePoint, TensileResult};
pub use summary::TensileSummary;
pub use test::BagTensile;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::lab::bag::{paper_bond, BagSpacing};
use crate::model::{BondParams, GroupId};
use crate::paper;

/// The group of the strip's disks.
const BAG: GroupId = GroupId(0);

/// The stiffness (and the linearity R²) is fitted to the curve below this fraction of the
/// strength, before the first break.
pub const FIT_FRACTION_OF_STRENGTH: f64 = 0.9;
/// A strip that broke below this fraction of the bonds' strength broke prematurely.
pub const PREMATURE_FRACTION_OF_STRENGTH: f64 = 0.99;
/// Size of `tensile.png` (pixels), a third wider for the legend beside the plot.
const FIGURE_SIZE: (u32, u32) = (1067, 600);

/// What tensile test to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileConfig {
    /// Initial distance between the centres of the two pulled end disks (m).
    pub length: f64,
    /// Radius of the bag disks (m).
    pub disk_radius: f64,
    /// Spacing rule of the strip.
    pub spacing: BagSpacing,
    /// Bond parameters.
    pub bond: BondParams,
    /// Speed of each pulled end (m/s); the ends move apart at twice this.
    pub pull_speed: f64,
    /// A point of the curve is recorded every this much strain.
    pub record_strain_interval: f64,
    /// How much further to pull after the first break, to show the drop (strain).
    pub post_break_strain: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Which engine runs it.
    pub engine: EngineKind,
}

impl TensileConfig {
    /// The paper's strip: 0.2 mm disks at spacing = radius, bonds 1e7 N/m/m and 400 N/m,
    /// 20 mm long (201 disks; the paper does not give the length), pulled at 2.5 mm/s per
    /// end: the elastic wave crosses the strip about 7700 times per unit strain.
    pub fn paper() -> Self {
        TensileConfig {
            length: 0.02,
            disk_radius: 0.5 * paper::BAG_DIAMETER,
            spacing: BagSpacing::Overlapping,
            bond: paper_bond(),
            pull_speed: 2.5e-3,
            record_strain_interval: 0.002,
            post_break_strain: 0.01,
            local_damping: paper::LOCAL_DAMPING,
            engine: EngineKind::Reference,
        }
    }

    /// A short strip (4 mm, 41 disks) pulled at 10 mm/s per end, for tests: still about
    /// 1900 wave crossings per unit strain.
    pub fn quick() -> Self {
        TensileConfig { length: 0.004, pull_speed: 1e-2, record_strain_interval: 0.004, ..Self::paper() }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("length", self.length)?;
        check_positive("disk_radius", self.disk_radius)?;
        check_positive("pull_speed", self.pull_speed)?;
        check_positive("record_strain_interval", self.record_strain_interval)?;
        check_non_negative("post_break_strain", self.post_break_strain)?;
        self.bond.validate("bond")?;
        if self.length < 2.0 * self.spacing.distance(self.disk_radius) {
            return Err(Error::invalid("length", self.length, "at least two disk spacings"));
        }
        Ok(())
    }
}
