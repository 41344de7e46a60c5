//! The soil biaxial test's `summary.json`: the strengths, the friction angle and the paper's.

use serde::{Deserialize, Serialize};

use super::result::{window_means, BiaxialCurve, BiaxialResult};
use super::StrainWindow;
use crate::dynamics::largest_balance_error;
use crate::fit::fit_through_origin;
use crate::paper;

/// The friction angle mobilised over one strain range: per pressure, and fitted through
/// the origin of the s-t plane as the test's own angle is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhiWindow {
    /// Start of the range (axial strain).
    pub from_strain: f64,
    /// End of the range (axial strain).
    pub to_strain: f64,
    /// Mean `t` over the range, per pressure (kPa).
    pub deviator_kpa: Vec<f64>,
    /// Mean `s` over the range, per pressure (kPa).
    pub mean_kpa: Vec<f64>,
    /// `asin(t/s)` of those means, per pressure (degrees).
    pub phi_deg: Vec<f64>,
    /// The angle of the fit through the origin (degrees).
    pub fit_phi_deg: f64,
    /// R² of that fit.
    pub fit_r2: f64,
}

impl PhiWindow {
    /// The window `from..=to` of `curves`; `None` if a curve has no record in it.
    pub fn of(curves: &[BiaxialCurve], StrainWindow { from, to }: StrainWindow) -> Option<PhiWindow> {
        let mut w = PhiWindow {
            from_strain: from,
            to_strain: to,
            deviator_kpa: Vec::new(),
            mean_kpa: Vec::new(),
            phi_deg: Vec::new(),
            fit_phi_deg: f64::NAN,
            fit_r2: f64::NAN,
        };
        for c in curves {
            let (t, s) = window_means(&c.records, from, to)?;
            w.deviator_kpa.push(t);
            w.mean_kpa.push(s);
            w.phi_deg.push((t / s).asin().to_degrees());
        }
        let points: Vec<(f64, f64)> = w.mean_kpa.iter().copied().zip(w.deviator_kpa.iter().copied()).collect();
        let (sin_phi, r2) = fit_through_origin(&points);
        (w.fit_phi_deg, w.fit_r2) = (sin_phi.asin().to_degrees(), r2);
        Some(w)
    }
}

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
    /// The friction angle over the configuration's `phi_windows` that the run reached.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phi_windows: Vec<PhiWindow>,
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
            phi_windows: self.phi_windows.iter().filter_map(|&w| PhiWindow::of(c, w)).collect(),
            dt_s: self.dt,
            wall_seconds: self.wall_seconds,
        }
    }
}
