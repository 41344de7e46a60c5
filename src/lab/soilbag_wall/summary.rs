//! The wall test's `summary.json`: per vertical stress, whether the wall reached equilibrium
//! or burst, the state it ended in (top and base stresses, unbalanced force, the plate's
//! speed), its settlement, its skins' tension and each bag's mean tension (only from a
//! wall in equilibrium: `null` otherwise), and what the loading cost.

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
    /// Whether the wall reached equilibrium under each: the bounds of
    /// [`super::run::EQUILIBRIUM`] held, with the top plate at its target, at
    /// [`crate::lab::compression::SETTLED_CHECKS`] checks in a row.
    pub settled: Vec<bool>,
    /// Whether a bond broke (the loading stopped there).
    pub burst: Vec<bool>,
    /// The top plate's stress at the end (kPa).
    pub final_sigma_v_kpa: Vec<f64>,
    /// The base's stress at the end (kPa): the top plate's in equilibrium.
    pub base_sigma_v_kpa: Vec<f64>,
    /// The unbalanced-force ratio at the end.
    pub unbalanced_force_ratio: Vec<f64>,
    /// The top plate's speed over the wall's height at the end (1/s).
    pub plate_strain_rate_per_s: Vec<f64>,
    /// How far the top plate sank (m); `null` where the wall did not reach equilibrium.
    pub settlement_m: Vec<Option<f64>>,
    /// The mean and the largest tension of the skins' intact bonds at the end (N/m); `null`
    /// where the wall did not reach equilibrium.
    pub mean_tension_n_per_m: Vec<Option<f64>>,
    /// See `mean_tension_n_per_m`.
    pub max_tension_n_per_m: Vec<Option<f64>>,
    /// Each bag's mean tension at the end (N/m), course by course from the base, each left
    /// to right; one list per vertical stress, empty where the wall did not reach
    /// equilibrium.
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
        // The wall's results only from an equilibrium.
        let settled = |f: &dyn Fn(usize) -> f64| {
            (0..cases.len()).map(|k| cases[k].settled.then(|| f(k))).collect::<Vec<Option<f64>>>()
        };
        SoilbagWallSummary {
            engine: self.engine.name().into(),
            preset: c.preset.clone(),
            rows: c.rows,
            columns: c.columns,
            sigma_v_kpa: c.sigma_v_kpa.clone(),
            settled: cases.iter().map(|x| x.settled).collect(),
            burst: cases.iter().map(|x| x.burst.is_some()).collect(),
            final_sigma_v_kpa: each(&|k| last(k).sigma_v_kpa),
            base_sigma_v_kpa: each(&|k| last(k).base_kpa),
            unbalanced_force_ratio: each(&|k| last(k).unbalanced_force_ratio),
            plate_strain_rate_per_s: each(&|k| last(k).plate_strain_rate_per_s),
            settlement_m: settled(&|k| cases[k].settlement_m),
            mean_tension_n_per_m: settled(&|k| last(k).mean_tension_n_per_m),
            max_tension_n_per_m: settled(&|k| last(k).max_tension_n_per_m),
            bag_mean_tension_n_per_m: cases
                .iter()
                .map(|x| x.bags.iter().filter(|_| x.settled).map(|b| b.mean_tension_n_per_m).collect())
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
