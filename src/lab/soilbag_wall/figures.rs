//! The wall test's CSV files and figure: `wall_<sigma>kpa.csv` (each loading's records),
//! `wall_bags.csv` (every bag at the end of every loading), `wall_settlement.png` (the top
//! plate's settlement and the skins' mean tension against the loading's steps), and
//! `summary.json`.

use std::path::Path;

use serde::Serialize;

use super::result::{case_name, SoilbagWallResult, WallCase};
use crate::error::{Error, Result};
use crate::output::{ensure_dir, write_csv, write_rows, write_summary};
use crate::plot::{LegendPosition, LinePlot};

/// Size of the figure (pixels), a third wider for the legend beside the plot.
const FIGURE_SIZE: (u32, u32) = (1333, 700);

/// The columns of each loading's records.
const RECORD_COLUMNS: [&str; 10] = [
    "step",
    "sigma_v_kpa",
    "base_kpa",
    "settlement_m",
    "mean_tension_n_per_m",
    "max_tension_n_per_m",
    "rms_speed_m_per_s",
    "unbalanced_force_ratio",
    "plate_strain_rate_per_s",
    "bonds_broken",
];

/// One row of `wall_bags.csv`.
#[derive(Clone, Debug, Default, Serialize)]
struct BagRow {
    sigma_v_kpa: f64,
    row: usize,
    column: usize,
    mean_tension_n_per_m: f64,
    max_tension_n_per_m: f64,
    width_m: f64,
    height_m: f64,
    dx_m: f64,
    dy_m: f64,
    bonds_broken: usize,
}

/// Writes the records of one loading as `wall_<sigma>kpa.csv` into `dir` (made if missing).
pub fn write_case(c: &WallCase, dir: &Path) -> Result<()> {
    let table: Vec<Vec<f64>> = c
        .records
        .iter()
        .map(|q| {
            vec![
                q.step as f64,
                q.sigma_v_kpa,
                q.base_kpa,
                q.settlement_m,
                q.mean_tension_n_per_m,
                q.max_tension_n_per_m,
                q.rms_speed_m_per_s,
                q.unbalanced_force_ratio,
                q.plate_strain_rate_per_s,
                q.bonds_broken as f64,
            ]
        })
        .collect();
    let dir = ensure_dir(dir)?;
    write_csv(dir.join(format!("wall_{}.csv", case_name(c.sigma_v_target_kpa))), &RECORD_COLUMNS, &table)
}

/// Writes the bags' table, the figure and `summary.json` of `r` into `dir` (each loading's
/// records are written by [`super::run_wall`] as it ends, [`write_case`]).
pub fn write_wall_outputs(r: &SoilbagWallResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    let mut rows = Vec::new();
    for c in &r.cases {
        rows.extend(c.bags.iter().map(|b| BagRow {
            sigma_v_kpa: c.sigma_v_target_kpa,
            row: b.row,
            column: b.column,
            mean_tension_n_per_m: b.mean_tension_n_per_m,
            max_tension_n_per_m: b.max_tension_n_per_m,
            width_m: b.width_m,
            height_m: b.height_m,
            dx_m: b.dx_m,
            dy_m: b.dy_m,
            bonds_broken: b.bonds_broken,
        }));
    }
    write_rows(dir.join("wall_bags.csv"), &rows)?;

    let c = &r.config;
    let mut plot = LinePlot::new(
        format!("A {} x {} wall of soilbags under load ({} engine)", c.rows, c.columns, r.engine.name()),
        "loading step (thousands)",
        "settlement (mm); mean skin tension (N/m / 10)",
    )
    .legend(LegendPosition::Right);
    for case in &r.cases {
        let kpa = case.sigma_v_target_kpa;
        let at = |q: &super::WallRecord| 1e-3 * q.step as f64;
        plot = plot
            .line(format!("settlement, {kpa} kPa"), case.records.iter().map(|q| (at(q), 1e3 * q.settlement_m)))
            .line(
                format!("tension / 10, {kpa} kPa"),
                case.records.iter().map(|q| (at(q), 0.1 * q.mean_tension_n_per_m)),
            );
    }
    let png = dir.join("wall_settlement.png");
    plot.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    write_summary(&dir, &r.summary(), r.engine.name())
}
