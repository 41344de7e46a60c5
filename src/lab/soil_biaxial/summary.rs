//! The soil biaxial test's `summary.json`: the strengths, the friction angle and the paper's.

use serde::{Deserialize, Serialize};

use super::result::BiaxialResult;
use crate::dynamics::largest_balance_error;
use crate::paper;

/// The summary written as `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BiaxialSummary {
    /// Engine name.
    pub engine: String,
    /// Preset name.
    pub preset: String,
    /// Number of disks.
    pub n_particles: usize,
    /// Packed porosity.
    pub porosity: f64,
    /// Porosity after consolidation, per pressure.
    pub consolidated_porosity: Vec<f64>,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Peak `t` per pressure (kPa).
    pub peak_deviator_kpa: Vec<f64>,
    /// Residual `t` per pressure (kPa).
    pub final_deviator_kpa: Vec<f64>,
    /// Residual `s` per pressure (kPa).
    pub final_mean_kpa: Vec<f64>,
    /// Fitted `sin(phi)`.
    pub sin_phi: f64,
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// R² of the fit.
    pub fit_r2: f64,
    /// The paper's `sin(phi)`.
    pub paper_sin_phi: f64,
    /// The paper's friction angle (degrees).
    pub paper_phi_deg: f64,
    /// Inertial number per pressure.
    pub inertial_number: Vec<f64>,
    /// Largest side-stress deviation from the target per pressure.
    pub side_stress_error: Vec<f64>,
    /// The share of the walls' work that local damping and dashpots took, per pressure, to
    /// the end.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub damping_energy_share: Vec<f64>,
    /// The energy balance's largest relative error over each pressure's run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub energy_balance_error: Vec<f64>,
    /// Time step (s).
    #[serde(alias = "dt")]
    pub dt_s: f64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

impl BiaxialResult {
    /// The summary of this result.
    pub fn summary(&self) -> BiaxialSummary {
        let c = &self.curves;
        BiaxialSummary {
            engine: self.engine.name().into(),
            preset: self.preset.clone(),
            n_particles: self.n_particles,
            porosity: self.porosity,
            consolidated_porosity: c.iter().map(|c| c.consolidated_porosity).collect(),
            confining_kpa: c.iter().map(|c| c.confining_kpa).collect(),
            peak_deviator_kpa: c.iter().map(|c| c.peak_deviator_kpa).collect(),
            final_deviator_kpa: c.iter().map(|c| c.final_deviator_kpa).collect(),
            final_mean_kpa: c.iter().map(|c| c.final_mean_kpa).collect(),
            sin_phi: self.sin_phi,
            phi_deg: self.phi_deg,
            fit_r2: self.fit_r2,
            paper_sin_phi: paper::SIN_PHI,
            paper_phi_deg: paper::PHI_DEG,
            inertial_number: c.iter().map(|c| c.inertial_number).collect(),
            side_stress_error: c.iter().map(|c| c.side_stress_error).collect(),
            damping_energy_share: c
                .iter()
                .map(|c| c.records.last().map_or(0.0, |r| r.energy.damping_share()))
                .collect(),
            energy_balance_error: c
                .iter()
                .map(|c| largest_balance_error(&c.records.iter().map(|r| r.energy).collect::<Vec<_>>()))
                .collect(),
            dt_s: self.dt,
            wall_seconds: self.wall_seconds,
        }
    }
}
