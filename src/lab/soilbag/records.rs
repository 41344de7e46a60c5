//! What the soilbag test records and gives: a point of the curve, the bag's tension at a
//! moment, the curve of one confining pressure, and the result of a campaign.

use serde::{Deserialize, Serialize};

use super::SoilbagConfig;
use crate::dynamics::EnergyColumns;

/// The columns of a [`SoilbagRecord`] that only the bag gives (its tensions, its broken
/// bonds and their energy): left out of the curves of the soil without its bag, where
/// they would be all zero.
pub const BAG_ONLY_COLUMNS: [&str; 9] = [
    "mean_tension_n_per_m",
    "min_tension_n_per_m",
    "max_tension_n_per_m",
    "tension_bottom_n_per_m",
    "tension_right_n_per_m",
    "tension_top_n_per_m",
    "tension_left_n_per_m",
    "bonds_broken",
    "energy_broken_j_per_m",
];

/// One recorded point. The stresses are averaged over the steps since the previous record
/// (the first record is the consolidated state at the start of compression); the geometry,
/// the tensions, the porosity and the unbalanced force are those of the record's own step.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SoilbagRecord {
    /// Compression step of the record.
    pub step: u64,
    /// Time since the start of compression (s).
    pub time_s: f64,
    /// Axial strain (compression positive) since the start of compression.
    pub axial_strain: f64,
    /// Major principal stress, the mean of the top and bottom walls (kPa).
    pub sigma1_kpa: f64,
    /// Minor principal stress, the mean of the side walls (kPa).
    pub sigma2_kpa: f64,
    /// `(sigma1 - sigma2) / 2` (kPa), the deviatoric stress as in the soil test.
    pub deviator_kpa: f64,
    /// Width of the specimen: the distance between the side walls (m), the bag's B.
    pub bag_b_m: f64,
    /// Height: the distance between the top and bottom walls (m), the bag's H.
    pub bag_h_m: f64,
    /// Porosity of the soil: grain area over the area inside the bag's inner surface
    /// (without a bag, between the walls).
    pub porosity: f64,
    /// Mean tension of the intact bonds (N/m).
    pub mean_tension_n_per_m: f64,
    /// Smallest tension of an intact bond (N/m; negative in compression).
    pub min_tension_n_per_m: f64,
    /// Largest bond tension (N/m).
    pub max_tension_n_per_m: f64,
    /// Tension of the bond at the middle of the bottom side (N/m).
    pub tension_bottom_n_per_m: f64,
    /// ... of the right side (N/m).
    pub tension_right_n_per_m: f64,
    /// ... of the top side (N/m).
    pub tension_top_n_per_m: f64,
    /// ... of the left side (N/m).
    pub tension_left_n_per_m: f64,
    /// The stress ratio the soil inside mobilises, from the equilibrium of the two halves
    /// cut at the bag's middle: `(sigma1 + (T_left + T_right)/B) / (sigma2 + (T_top +
    /// T_bottom)/H)`; at failure the theory sets it to Kp.
    pub mobilised_k: f64,
    /// [`World::unbalanced_force_ratio`] at the record.
    pub unbalanced_force_ratio: f64,
    /// Bonds broken so far.
    #[serde(alias = "broken_bonds")]
    pub bonds_broken: usize,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_wall_work_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_external_work_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_kinetic_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_elastic_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_slip_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_dashpot_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_damping_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_broken_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`]: since the start of compression.
    #[serde(default)]
    pub energy_balance_error: f64,
}

impl SoilbagRecord {
    /// Sets the energy columns.
    pub fn set_energy(&mut self, e: EnergyColumns) {
        self.energy_wall_work_j_per_m = e.energy_wall_work_j_per_m;
        self.energy_external_work_j_per_m = e.energy_external_work_j_per_m;
        self.energy_kinetic_j_per_m = e.energy_kinetic_j_per_m;
        self.energy_elastic_j_per_m = e.energy_elastic_j_per_m;
        self.energy_slip_j_per_m = e.energy_slip_j_per_m;
        self.energy_dashpot_j_per_m = e.energy_dashpot_j_per_m;
        self.energy_damping_j_per_m = e.energy_damping_j_per_m;
        self.energy_broken_j_per_m = e.energy_broken_j_per_m;
        self.energy_balance_error = e.energy_balance_error;
    }

    /// The energy columns.
    pub fn energy(&self) -> EnergyColumns {
        EnergyColumns {
            energy_wall_work_j_per_m: self.energy_wall_work_j_per_m,
            energy_external_work_j_per_m: self.energy_external_work_j_per_m,
            energy_kinetic_j_per_m: self.energy_kinetic_j_per_m,
            energy_elastic_j_per_m: self.energy_elastic_j_per_m,
            energy_slip_j_per_m: self.energy_slip_j_per_m,
            energy_dashpot_j_per_m: self.energy_dashpot_j_per_m,
            energy_damping_j_per_m: self.energy_damping_j_per_m,
            energy_broken_j_per_m: self.energy_broken_j_per_m,
            energy_balance_error: self.energy_balance_error,
        }
    }

    /// The friction angle (degrees) of the mobilised K: `sin phi = (K - 1)/(K + 1)`.
    pub fn mobilised_phi_deg(&self) -> f64 {
        ((self.mobilised_k - 1.0) / (self.mobilised_k + 1.0)).asin().to_degrees()
    }
}

/// The tension in every bond of the bag at one moment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensionSnapshot {
    /// Axial strain at the snapshot.
    pub axial_strain: f64,
    /// Tension of each bond (N/m; 0 if broken), in chain order.
    pub tension: Vec<f64>,
    /// Midpoint of each bond (m).
    pub midpoints: Vec<(f64, f64)>,
}

/// The compression at one confining pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagCurve {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// The curve.
    pub records: Vec<SoilbagRecord>,
    /// Why the run ended before its last step, if it became unstable after the first break.
    #[serde(default)]
    pub ended_early: Option<String>,
    /// True if a bond broke.
    pub broke: bool,
    /// Axial strain at the first break (at the end if none broke).
    pub axial_strain_at_break: f64,
    /// The record at the step of the first break (the last record if none broke).
    pub at_break: SoilbagRecord,
    /// The strength: sigma1 averaged over `strength_window` of strain just before the first
    /// break (kPa).
    pub sigma1_at_break_kpa: f64,
    /// sigma2 averaged over the same window (kPa).
    pub sigma2_at_break_kpa: f64,
    /// The peak of record-averaged sigma1 (kPa), at or after the first break.
    pub sigma1_peak_kpa: f64,
    /// Axial strain at the peak of sigma1.
    pub axial_strain_at_peak: f64,
    /// Largest relative deviation of record-averaged sigma2 from its target, from the start
    /// of compression to the first break.
    pub sigma2_max_deviation: f64,
    /// Largest tension carried by a bond at a record or at the first break (N/m).
    pub max_tension_n_per_m: f64,
    /// Tension around the bag, every `snapshot_strain` and at the first break (last).
    pub snapshots: Vec<TensionSnapshot>,
    /// Position of the first break (m).
    pub break_position: Option<(f64, f64)>,
    /// Porosity of the soil as built, before the bag's consolidation.
    pub porosity: f64,
    /// Grains left out at the bag's rounded corners.
    pub n_left_out: usize,
    /// Number of soil disks.
    pub n_soil: usize,
    /// Number of bag disks.
    pub n_bag: usize,
    /// Time step (s).
    pub dt: f64,
    /// Disks made heavier by density scaling, and the largest factor.
    pub density_scaling: Option<(usize, f64)>,
    /// Inertial number of the compression.
    pub inertial_number: f64,
    /// Steps of compression.
    pub steps: u64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

impl SoilbagCurve {
    /// The consolidated state at the start of compression.
    pub fn start(&self) -> SoilbagRecord {
        self.records.first().copied().unwrap_or_default()
    }
}

/// The result of a soilbag campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagResult {
    /// The configuration.
    pub config: SoilbagConfig,
    /// One curve per pressure.
    pub curves: Vec<SoilbagCurve>,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}
