//! What the soil biaxial test records and gives: a record of a compression and its CSV
//! row, the curve of one confining pressure, and the result of a campaign.

use serde::{Deserialize, Serialize};

use crate::dynamics::EnergyColumns;
use crate::engine::EngineKind;

/// One recorded point of a compression, averaged over the steps since the previous one.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialRecord {
    /// Compression step (0 at the consolidated state).
    #[serde(default)]
    pub step: u64,
    /// Time since the start of compression (s).
    #[serde(default)]
    pub time_s: f64,
    /// Axial strain (compression positive).
    pub axial_strain: f64,
    /// Volumetric (area) strain, compression positive: dilation is negative.
    pub volumetric_strain: f64,
    /// Major principal stress, the mean of top and bottom walls (kPa).
    pub sigma1_kpa: f64,
    /// Minor principal stress, the mean of the side walls (kPa).
    pub sigma2_kpa: f64,
    /// The energy budget since the start of compression.
    #[serde(default)]
    pub energy: EnergyColumns,
}

impl BiaxialRecord {
    /// `t = (sigma1 - sigma2) / 2` (kPa).
    pub fn deviator_kpa(&self) -> f64 {
        0.5 * (self.sigma1_kpa - self.sigma2_kpa)
    }

    /// `s = (sigma1 + sigma2) / 2` (kPa).
    pub fn mean_kpa(&self) -> f64 {
        0.5 * (self.sigma1_kpa + self.sigma2_kpa)
    }
}

/// The means of `t` and `s` (kPa) over the records with axial strain in `from..=to`; `None`
/// if there is none.
pub fn window_means(records: &[BiaxialRecord], from: f64, to: f64) -> Option<(f64, f64)> {
    let inside: Vec<&BiaxialRecord> =
        records.iter().filter(|r| r.axial_strain >= from && r.axial_strain <= to).collect();
    if inside.is_empty() {
        return None;
    }
    let n = inside.len() as f64;
    Some((
        inside.iter().map(|r| r.deviator_kpa()).sum::<f64>() / n,
        inside.iter().map(|r| r.mean_kpa()).sum::<f64>() / n,
    ))
}

/// The compression at one confining pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialCurve {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// The curve.
    pub records: Vec<BiaxialRecord>,
    /// Peak of `t` (kPa).
    pub peak_deviator_kpa: f64,
    /// Residual `t`: its mean over the last `residual_window` of strain (kPa).
    pub final_deviator_kpa: f64,
    /// `s` at the residual state (kPa).
    pub final_mean_kpa: f64,
    /// Porosity after consolidation.
    pub consolidated_porosity: f64,
    /// Largest relative deviation of the side stress from the target during compression.
    pub side_stress_error: f64,
    /// Inertial number `rate d_mean sqrt(rho / sigma2)` of the compression.
    pub inertial_number: f64,
    /// Steps of consolidation.
    pub consolidation_steps: u64,
    /// Steps of compression.
    pub compression_steps: u64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

/// The result of a soil biaxial campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialResult {
    /// Engine used.
    pub engine: EngineKind,
    /// Preset name.
    pub preset: String,
    /// Number of disks.
    pub n_particles: usize,
    /// Porosity of the packed specimen.
    pub porosity: f64,
    /// Mean contact overlap over mean radius after packing.
    pub packing_overlap_ratio: f64,
    /// Time step (s).
    pub dt: f64,
    /// The curves, one per pressure.
    pub curves: Vec<BiaxialCurve>,
    /// Slope of the line through the origin fitted to the (s, t) strength points.
    pub sin_phi: f64,
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// Centred R² of that fit.
    pub fit_r2: f64,
    /// Grading of the specimen: diameter (m), fraction larger by number, the law's fraction.
    pub grading: Vec<(f64, f64, f64)>,
    /// The configuration's strain ranges for the friction angle
    /// ([`super::BiaxialConfig::phi_windows`]).
    #[serde(default)]
    pub phi_windows: Vec<super::StrainWindow>,
    /// Wall-clock time of the whole campaign in this run (s); a run resumed from a checkpoint
    /// counts from the resume.
    pub wall_seconds: f64,
}

/// One row of a soil test's CSV log: a [`BiaxialRecord`] with its deviator, every number
/// in the exponent form (`5.0e-3`) the soil test's tables have always had.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize)]
pub struct BiaxialRow {
    /// Compression step (0 at the consolidated state).
    pub step: u64,
    /// Time since the start of compression (s).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub time_s: f64,
    /// Axial strain.
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub axial_strain: f64,
    /// Volumetric strain, compression positive.
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub volumetric_strain: f64,
    /// sigma1 (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub sigma1_kpa: f64,
    /// sigma2 (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub sigma2_kpa: f64,
    /// `(sigma1 - sigma2) / 2` (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub deviator_kpa: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_wall_work_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_external_work_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_kinetic_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_elastic_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_slip_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_dashpot_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_damping_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_broken_j_per_m: f64,
    /// See [`crate::dynamics::EnergyColumns`].
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub energy_balance_error: f64,
}

impl From<&BiaxialRecord> for BiaxialRow {
    fn from(r: &BiaxialRecord) -> Self {
        let e = &r.energy;
        BiaxialRow {
            step: r.step,
            time_s: r.time_s,
            axial_strain: r.axial_strain,
            volumetric_strain: r.volumetric_strain,
            sigma1_kpa: r.sigma1_kpa,
            sigma2_kpa: r.sigma2_kpa,
            deviator_kpa: r.deviator_kpa(),
            energy_wall_work_j_per_m: e.energy_wall_work_j_per_m,
            energy_external_work_j_per_m: e.energy_external_work_j_per_m,
            energy_kinetic_j_per_m: e.energy_kinetic_j_per_m,
            energy_elastic_j_per_m: e.energy_elastic_j_per_m,
            energy_slip_j_per_m: e.energy_slip_j_per_m,
            energy_dashpot_j_per_m: e.energy_dashpot_j_per_m,
            energy_damping_j_per_m: e.energy_damping_j_per_m,
            energy_broken_j_per_m: e.energy_broken_j_per_m,
            energy_balance_error: e.energy_balance_error,
        }
    }
}
