//! The wall test's `summary.json`: per vertical stress, whether the wall settled or burst,
//! its settlement, its skins' tension, each bag's mean tension, and what the loading cost.

use serde::{Deserialize, Serialize};

use super::result::SoilbagWallResult;

/// The summary written as `summary.json`; its lists follow `sigma_v_kpa`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagWallSummary {
    /// Engine name.
    pub engine: String,
    /// Preset name.
    pub preset: String,
    /// Courses and bags per course.
    pub rows: usize,
    /// See `rows`.
    pub columns: usize,
    /// The vertical stresses (kPa).
    pub sigma_v_kpa: Vec<f64>,
    /// Whether the wall settled under each.
    pub settled: Vec<bool>,
    /// Whether a bond broke (the loading stopped there).
    pub burst: Vec<bool>,
    /// How far the top plate sank (m).
    pub settlement_m: Vec<f64>,
    /// The top plate's stress at the end (kPa).
    pub final_sigma_v_kpa: Vec<f64>,
    /// The mean and the largest tension of the skins' intact bonds at the end (N/m).
    pub mean_tension_n_per_m: Vec<f64>,
    /// See `mean_tension_n_per_m`.
    pub max_tension_n_per_m: Vec<f64>,
    /// Each bag's mean tension at the end (N/m), course by course from the base, each left
    /// to right; one list per vertical stress.
    pub bag_mean_tension_n_per_m: Vec<Vec<f64>>,
    /// Disks and bonds of the wall.
    pub disks: usize,
    /// See `disks`.
    pub bonds: usize,
    /// Time step (s).
    pub dt_s: f64,
    /// Steps of each loading.
    pub loading_steps: Vec<u64>,
    /// Wall-clock time of each build and loading (s).
    pub build_seconds: Vec<f64>,
    /// See `build_seconds`.
    pub loading_seconds: Vec<f64>,
    /// The engine's speed on the wall: disks times steps per second of loading.
    pub particle_steps_per_second: Vec<f64>,
    /// Wall-clock time of the whole run (s).
    pub wall_seconds: f64,
}

impl SoilbagWallResult {
    /// The summary of the runs.
    pub fn summary(&self) -> SoilbagWallSummary {
        let c = &self.config;
        let cases = &self.cases;
        let last = |k: usize| cases[k].records.last().copied().unwrap_or_else(|| cases[k].records[0]);
        let each = |f: &dyn Fn(usize) -> f64| (0..cases.len()).map(f).collect::<Vec<f64>>();
        SoilbagWallSummary {
            engine: self.engine.name().into(),
            preset: c.preset.clone(),
            rows: c.rows,
            columns: c.columns,
            sigma_v_kpa: c.sigma_v_kpa.clone(),
            settled: cases.iter().map(|x| x.settled).collect(),
            burst: cases.iter().map(|x| x.burst.is_some()).collect(),
            settlement_m: each(&|k| cases[k].settlement_m),
            final_sigma_v_kpa: each(&|k| last(k).sigma_v_kpa),
            mean_tension_n_per_m: each(&|k| last(k).mean_tension_n_per_m),
            max_tension_n_per_m: each(&|k| last(k).max_tension_n_per_m),
            bag_mean_tension_n_per_m: cases
                .iter()
                .map(|x| x.bags.iter().map(|b| b.mean_tension_n_per_m).collect())
                .collect(),
            disks: cases.first().map_or(0, |x| x.disks),
            bonds: cases.first().map_or(0, |x| x.bonds),
            dt_s: cases.first().map_or(0.0, |x| x.dt_s),
            loading_steps: cases.iter().map(|x| x.loading_steps).collect(),
            build_seconds: each(&|k| cases[k].build_seconds),
            loading_seconds: each(&|k| cases[k].loading_seconds),
            particle_steps_per_second: each(&|k| cases[k].particle_steps_per_second),
            wall_seconds: self.wall_seconds,
        }
    }
}
