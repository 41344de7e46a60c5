//! The tensile test's CSV and figure.

use std::path::Path;

use serde::Serialize;

use super::{TensileResult, FIGURE_SIZE};
use crate::error::{Error, Result};
use crate::output::{ensure_dir, write_summary};
use crate::plot::LinePlot;

/// One row of `tensile.csv`.
#[derive(Copy, Clone, Debug, Default, Serialize)]
struct TensileRow {
    step: u64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    time_s: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    strain: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    tension_n_per_m: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    mean_bond_tension_n_per_m: f64,
}

/// Writes `tensile.csv`, `tensile.png` (T vs strain with the strength dashed, like the
/// paper's Fig. 4) and `summary.json` into `dir`.
pub fn write_tensile_outputs(r: &TensileResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    let mut csv = crate::output::CsvLog::for_rows::<TensileRow>(dir.join("tensile.csv"))?;
    for q in &r.curve {
        csv.serialize(&TensileRow {
            step: q.step,
            time_s: q.time_s,
            strain: q.strain,
            tension_n_per_m: q.tension,
            mean_bond_tension_n_per_m: q.bond_tension,
        })?;
    }
    let xmax = r.curve.iter().map(|q| q.strain).fold(0.0, f64::max);
    let strength = r.config.bond.tensile_strength;
    let png = dir.join("tensile.png");
    LinePlot::new(format!("Bag tensile test ({} engine)", r.engine.name()), "strain (-)", "tension T (N/m)")
        .line("DEM strip", r.curve.iter().map(|q| (q.strain, q.tension)))
        .dashed(format!("tensile strength {strength} N/m"), [(0.0, strength), (xmax, strength)])
        .y_range(0.0, 1.15 * strength)
        .legend(crate::plot::LegendPosition::Right)
        .save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1)
        .map_err(|e| Error::io(&png, e))?;
    write_summary(&dir, &r.summary(), r.engine.name())
}
