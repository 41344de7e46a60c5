//! The soil biaxial test's CSV files and figures (like the paper's Figs. 1-3) and its
//! `summary.json`.

use std::path::Path;

use super::result::BiaxialResult;
use crate::error::{Error, Result};
use crate::output::{ensure_dir, write_csv, write_summary};
use crate::paper;
use crate::plot::{LegendPosition, LinePlot};

/// Size of the test's figures (pixels), a third wider for the legend beside the plot (as
/// the soilbag's).
const FIGURE_SIZE: (u32, u32) = (1200, 650);

/// Writes `summary.json`, the grading, and the plots like the paper's Figs. 1-3 into `dir`
/// (the curves are `biaxial_<p>kpa.csv`, which [`super::run_biaxial`] logs as they run).
pub fn write_biaxial_outputs(r: &BiaxialResult, dir: &Path) -> Result<()> {
    ensure_dir(dir)?;
    write_summary(dir, &r.summary(), r.engine.name())?;
    let rows: Vec<Vec<f64>> = r.grading.iter().map(|g| vec![g.0 * 1e3, g.1, g.2]).collect();
    write_csv(dir.join("grading.csv"), &["diameter_mm", "fraction_larger", "fractal_law"], &rows)?;
    // Every legend beside its plot, where it covers no curve.
    let png = |p: &LinePlot, name: &str| -> Result<()> {
        let path = dir.join(name);
        p.clone()
            .legend(LegendPosition::Right)
            .save_png(&path, FIGURE_SIZE.0, FIGURE_SIZE.1)
            .map_err(|e| Error::io(&path, e))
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
        .dashed(format!("paper: sin phi = {}", paper::SIN_PHI), [(0.0, 0.0), (smax, paper::SIN_PHI * smax)]);
    png(&fig3, "fig3_s_t.png")?;
    let grading = LinePlot::new("Grading of the specimen", "diameter (mm)", "fraction larger (by number)")
        .markers("specimen", r.grading.iter().map(|g| (g.0 * 1e3, g.1)))
        .line("fractal law, D = 1.3", r.grading.iter().map(|g| (g.0 * 1e3, g.2)));
    png(&grading, "grading.png")?;
    Ok(())
}
