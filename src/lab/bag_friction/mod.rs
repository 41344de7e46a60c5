//! The interface friction test of two bag layers (docs/MODEL.md §4.3, paper §3, Figs. 5-6).
//!
//! Two straight bonded strips, one resting on the other: the lower one (group
//! `bag_lower`) is clamped, the upper one (group `bag_upper`, shorter, its disks in the
//! valleys between the lower disks) carries a constant normal force Fn spread over its
//! disks and is pushed from its left end by a rigid wall moving at a slow constant speed.
//! Fs is the force on the pusher; its peak over the push, for several Fn, gives the
//! apparent interface friction coefficient `mu_eff = peak Fs / Fn`.
//!
//! Forces are per metre of thickness: Fn and Fs are in N/m (N for a 1 m thick slice).
//!
//! What sets the coefficient: the upper disks sit in the valleys of the lower layer, whose
//! contact normals lean by `asin(s / 4r)` from the vertical (14.5 deg for the overlapping
//! bag, 30 deg for the non-overlapping one), so a rigid upper layer starts to slide at
//! `Fs / Fn = tan(theta + atan(mu))`: 0.48 and 0.88 with mu = 0.2. Past the peak the
//! contact-bonded upper chain counter-rotates neighbour against neighbour (a gear mode that
//! contact bonds do not resist, and the frictionless contacts of disks two apart in one
//! layer do not either), so part of its disks roll and Fs falls below the rigid estimate.
//!
//! The test in files of one job each: the configuration and presets here, the model in
//! [`build`], the runs and fitted lines in [`run`], the summary in [`summary`], the CSV files
//! and figures in [`figures`], and the test as the campaign and the experiments run it in
//! [`test`].

pub mod build;
pub mod figures;
pub mod run;
pub mod summary;
pub mod test;

pub use build::{friction_model, FrictionSetup};
pub use figures::write_friction_outputs;
pub use run::{run_friction, run_friction_case, FrictionPoint, FrictionResult, FrictionRun, FrictionSeries};
pub use summary::{FrictionBagSummary, FrictionSummary};
pub use test::BagFriction;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::lab::bag::{paper_bond, BagSpacing};
use crate::model::{BondParams, GroupId};
use crate::paper;

/// Group of the clamped lower layer.
pub const LOWER: GroupId = GroupId(0);
/// Group of the pushed upper layer.
pub const UPPER: GroupId = GroupId(1);
/// Group of the pusher wall.
pub const PUSHER: GroupId = GroupId(2);

/// What friction tests to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionConfig {
    /// Radius of the bag disks (m).
    pub disk_radius: f64,
    /// Bonds of both strips.
    pub bond: BondParams,
    /// The bag types to test.
    pub bag_types: Vec<BagSpacing>,
    /// Normal forces on the upper layer (N/m), each a separate run.
    pub normal_forces: Vec<f64>,
    /// Friction between the two layers (disks of one layer have none).
    pub interface_mu: f64,
    /// Length of the upper strip in disk spacings.
    pub upper_spacings: usize,
    /// How many spacings the lower strip extends beyond each end of the upper one.
    pub margin_spacings: usize,
    /// Pusher speed (m/s).
    pub push_speed: f64,
    /// How far the pusher travels, in disk spacings (the peak comes before half a spacing:
    /// that is where the upper disks reach the tops of the lower ones).
    pub push_spacings: f64,
    /// Steps with the pusher at rest while the normal force seats the upper layer.
    pub settle_steps: u64,
    /// About this many points of each Fs curve are kept.
    pub curve_points: u64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Which engine runs it.
    pub engine: EngineKind,
    /// Threads to run the pushes on (0: the machine's); a run setting, not part of what the
    /// results depend on, and left out of the JSON when 0.
    #[serde(default, skip_serializing_if = "no_threads")]
    pub threads: usize,
}

fn no_threads(n: &usize) -> bool {
    *n == 0
}

impl FrictionConfig {
    /// The paper's bags (0.2 mm disks, Table 1 stiffness, interface mu 0.2), both types,
    /// Fn = 1..10 N/m in eight steps, a 20-spacing upper strip pushed at 0.05 mm/s over
    /// 0.6 spacing (past the tops of the lower disks, to show the whole Fs curve).
    ///
    /// The speed: the peak carries a dynamic excess of about `sqrt(kn_wall m) v`
    /// (about 70 N s/m x v here, measured), 0.4 % of the smallest peak at 0.05 mm/s.
    pub fn paper() -> Self {
        FrictionConfig {
            disk_radius: 0.5 * paper::BAG_DIAMETER,
            bond: paper_bond(),
            bag_types: vec![BagSpacing::Overlapping, BagSpacing::NonOverlapping],
            normal_forces: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0],
            interface_mu: paper::BAG_INTERFACE_MU,
            upper_spacings: 20,
            margin_spacings: 4,
            push_speed: 5e-5,
            push_spacings: 0.6,
            settle_steps: 20_000,
            curve_points: 1000,
            local_damping: paper::LOCAL_DAMPING,
            engine: EngineKind::Reference,
            threads: 0,
        }
    }

    /// Five normal forces over a factor of five, a 10-spacing upper strip pushed at
    /// 0.1 mm/s over 0.05 spacing, just past the peak (which comes within 0.025 spacing),
    /// for tests.
    pub fn quick() -> Self {
        FrictionConfig {
            normal_forces: vec![2.0, 4.0, 6.0, 8.0, 10.0],
            upper_spacings: 10,
            margin_spacings: 3,
            push_speed: 1e-4,
            push_spacings: 0.05,
            settle_steps: 10_000,
            ..Self::paper()
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("disk_radius", self.disk_radius)?;
        self.bond.validate("bond")?;
        check_non_negative("interface_mu", self.interface_mu)?;
        check_positive("push_speed", self.push_speed)?;
        check_positive("push_spacings", self.push_spacings)?;
        check_non_negative("local_damping", self.local_damping)?;
        if self.bag_types.is_empty() {
            return Err(Error::invalid("bag_types", "[]", "at least one bag type"));
        }
        if self.normal_forces.len() < 2 {
            return Err(Error::invalid("normal_forces", self.normal_forces.len(), "at least two values"));
        }
        for (k, &f) in self.normal_forces.iter().enumerate() {
            check_positive(format!("normal_forces[{k}]"), f)?;
        }
        if self.upper_spacings < 2 {
            return Err(Error::invalid("upper_spacings", self.upper_spacings, ">= 2"));
        }
        // The upper strip must stay on the lower one: its right end moves by the push.
        if (self.margin_spacings as f64) < self.push_spacings + 1.0 {
            return Err(Error::invalid(
                "margin_spacings",
                self.margin_spacings,
                format!(
                    ">= push_spacings + 1 = {} so the upper strip stays on the lower one",
                    self.push_spacings + 1.0
                ),
            ));
        }
        if self.curve_points == 0 {
            return Err(Error::invalid("curve_points", 0, ">= 1"));
        }
        Ok(())
    }
}
