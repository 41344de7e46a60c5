//! The tensile test's `summary.json`.

use serde::{Deserialize, Serialize};

use super::TensileResult;

/// The summary written as `summary.json` (fields in the order the file has them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileSummary {
    /// The closed-form stiffness `kn x spacing` (N/m).
    pub analytic_stiffness_n_per_m: f64,
    /// The bonds' tensile strength (N/m).
    pub bond_tensile_strength_n_per_m: f64,
    /// Bonds broken by the end of the run.
    pub bonds_broken: usize,
    /// Disks in the strip.
    pub disks: usize,
    /// Time step (s).
    pub dt_s: f64,
    /// Engine name.
    pub engine: String,
    /// Normal force the first broken bond would have carried (N/m).
    pub first_break_tension_n_per_m: f64,
    /// Initial distance between the pulled disks (m).
    pub initial_length_m: f64,
    /// R² of the T-strain line.
    pub linearity_r2: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Largest reaction - bond tension mismatch over the loading, over the strength.
    pub max_reaction_bond_mismatch_fraction_of_strength: f64,
    /// True if the strip broke below 99 % of the bond strength.
    pub premature_break: bool,
    /// Speed of each pulled end (m/s).
    pub pull_speed_per_end_m_per_s: f64,
    /// Simulated time (s).
    pub simulated_time_s: f64,
    /// Centre spacing (m).
    pub spacing_m: f64,
    /// Steps run.
    pub steps: u64,
    /// Intercept of that line (N/m).
    pub stiffness_intercept_n_per_m: f64,
    /// Slope of the fitted T-strain line (N/m).
    pub stiffness_n_per_m: f64,
    /// (fitted - closed form) / closed form.
    pub stiffness_relative_error: f64,
    /// Strain when the first bond broke.
    pub strain_at_break: f64,
    /// Largest tension before the first bond broke (N/m).
    pub strength_n_per_m: f64,
    /// The units of the forces.
    pub units: String,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
    /// Crossings of that wave per unit strain.
    pub wave_crossings_per_unit_strain: f64,
    /// Speed of an elastic wave along the strip (m/s).
    pub wave_speed_m_per_s: f64,
}
impl TensileResult {
    /// The summary of this result.
    pub fn summary(&self) -> TensileSummary {
        let strength = self.config.bond.tensile_strength;
        TensileSummary {
            engine: self.engine.name().into(),
            stiffness_n_per_m: self.stiffness,
            stiffness_intercept_n_per_m: self.stiffness_intercept,
            analytic_stiffness_n_per_m: self.analytic_stiffness,
            stiffness_relative_error: (self.stiffness - self.analytic_stiffness) / self.analytic_stiffness,
            strength_n_per_m: self.strength,
            bond_tensile_strength_n_per_m: strength,
            strain_at_break: self.strain_at_break,
            first_break_tension_n_per_m: self.first_break_tension,
            linearity_r2: self.linearity_r2,
            bonds_broken: self.bonds_broken,
            premature_break: self.premature_break,
            max_reaction_bond_mismatch_fraction_of_strength: self.max_reaction_bond_mismatch,
            disks: self.disks,
            spacing_m: self.spacing,
            initial_length_m: self.initial_length,
            pull_speed_per_end_m_per_s: self.config.pull_speed,
            wave_speed_m_per_s: self.wave_speed,
            wave_crossings_per_unit_strain: self.wave_crossings_per_unit_strain,
            local_damping: self.config.local_damping,
            dt_s: self.dt,
            steps: self.steps,
            simulated_time_s: self.simulated_time,
            wall_seconds: self.wall_seconds,
            units: "forces per metre of thickness (N/m)".into(),
        }
    }
}
