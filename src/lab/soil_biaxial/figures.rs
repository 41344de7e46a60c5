//! The soil biaxial test's CSV files and figures (like the paper's Figs. 1-3) and its
//! `summary.json`.

use std::path::Path;

use serde::Serialize;

use super::run::{BiaxialRecord, BiaxialResult};
use crate::error::{Error, Result};
use crate::output::{ensure_dir, write_csv, write_json, write_rows};
use crate::paper;
use crate::plot::{LegendPosition, LinePlot};

/// Size of the test's figures (pixels).
const FIGURE_SIZE: (u32, u32) = (900, 650);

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

/// Writes `summary.json`, the curves as CSV, the grading, and the plots like the paper's
/// Figs. 1-3 into `dir`.
pub fn write_biaxial_outputs(r: &BiaxialResult, dir: &Path) -> Result<()> {
    ensure_dir(dir)?;
    write_json(dir.join("summary.json"), &r.summary())?;
    for c in &r.curves {
        let rows: Vec<BiaxialRow> = c.records.iter().map(BiaxialRow::from).collect();
        write_rows(dir.join(format!("biaxial_{}kpa.csv", c.confining_kpa)), &rows)?;
    }
    let rows: Vec<Vec<f64>> = r.grading.iter().map(|g| vec![g.0 * 1e3, g.1, g.2]).collect();
    write_csv(dir.join("grading.csv"), &["diameter_mm", "fraction_larger", "fractal_law"], &rows)?;
    let png = |p: &LinePlot, name: &str| -> Result<()> {
        let path = dir.join(name);
        p.save_png(&path, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&path, e))
    };
    let mut fig1 = LinePlot::new(
        format!("Fig. 1: deviatoric stress, soil biaxial test ({})", r.engine.name()),
        "axial strain",
        "(sigma1 - sigma2)/2 (kPa)",
    );
    for c in &r.curves {
        fig1 =
            fig1.line(format!("{} kPa", c.confining_kpa), c.records.iter().map(|x| (x.axial_strain, x.deviator_kpa())));
    }
    png(&fig1, "fig1_deviator.png")?;
    let fifty =
        r.curves.iter().min_by(|a, b| (a.confining_kpa - 50.0).abs().total_cmp(&(b.confining_kpa - 50.0).abs()));
    if let Some(c) = fifty {
        let fig2 = LinePlot::new(
            format!("Fig. 2: volumetric strain at {} kPa ({}); dilation negative", c.confining_kpa, r.engine.name()),
            "axial strain",
            "volumetric strain (compression +)",
        )
        .line(format!("{} kPa", c.confining_kpa), c.records.iter().map(|x| (x.axial_strain, x.volumetric_strain)));
        png(&fig2, "fig2_volumetric.png")?;
    }
    let smax = r.curves.iter().map(|c| c.final_mean_kpa).fold(0.0, f64::max) * 1.1;
    let fig3 = LinePlot::new(format!("Fig. 3: s-t plot ({})", r.engine.name()), "s (kPa)", "t (kPa)")
        .markers("residual strength", r.curves.iter().map(|c| (c.final_mean_kpa, c.final_deviator_kpa)))
        .line(
            format!("fit: sin phi = {:.3}, phi = {:.2} deg", r.sin_phi, r.phi_deg),
            [(0.0, 0.0), (smax, r.sin_phi * smax)],
        )
        .dashed(format!("paper: sin phi = {}", paper::SIN_PHI), [(0.0, 0.0), (smax, paper::SIN_PHI * smax)])
        .legend(LegendPosition::LowerRight);
    png(&fig3, "fig3_s_t.png")?;
    let grading = LinePlot::new("Grading of the specimen", "diameter (mm)", "fraction larger (by number)")
        .markers("specimen", r.grading.iter().map(|g| (g.0 * 1e3, g.1)))
        .line("fractal law, D = 1.3", r.grading.iter().map(|g| (g.0 * 1e3, g.2)));
    png(&grading, "grading.png")?;
    Ok(())
}
