//! What the wall test records and gives: a record of the loading, each bag at its end, the
//! loading at one vertical stress, and the result of a campaign.

use serde::{Deserialize, Serialize};

use super::SoilbagWallConfig;
use crate::engine::EngineKind;

/// One record of the loading, at its step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallRecord {
    /// Loading step.
    pub step: u64,
    /// The top plate's stress on the wall over its width as built (kPa).
    pub sigma_v_kpa: f64,
    /// The base's (kPa): the top plate's when the wall is at rest.
    pub base_kpa: f64,
    /// How far the top plate has sunk (m).
    pub settlement_m: f64,
    /// The mean and the largest tension of the skins' intact bonds (N/m).
    pub mean_tension_n_per_m: f64,
    /// See `mean_tension_n_per_m`.
    pub max_tension_n_per_m: f64,
    /// The disks' rms speed (m/s).
    pub rms_speed_m_per_s: f64,
    /// The unbalanced-force ratio (docs/MODEL.md §3.5).
    #[serde(default)]
    pub unbalanced_force_ratio: f64,
    /// The top plate's mean speed over the last settling check, over the wall's height as
    /// built (1/s).
    #[serde(default)]
    pub plate_strain_rate_per_s: f64,
    /// Bonds broken so far.
    pub bonds_broken: usize,
}

/// One bag at the end of the loading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BagState {
    /// Its course, from the base (0).
    pub row: usize,
    /// Its place in the course, from the left (0).
    pub column: usize,
    /// The mean and the largest tension of its skin's intact bonds (N/m).
    pub mean_tension_n_per_m: f64,
    /// See `mean_tension_n_per_m`.
    pub max_tension_n_per_m: f64,
    /// Its skin's width and height (the disks' extent, m).
    pub width_m: f64,
    /// See `width_m`.
    pub height_m: f64,
    /// How far its disks' centroid moved since it was built (m).
    pub dx_m: f64,
    /// See `dx_m`.
    pub dy_m: f64,
    /// Its bonds that broke.
    pub bonds_broken: usize,
}

/// The wall loaded at one vertical stress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallCase {
    /// Target vertical stress (kPa).
    pub sigma_v_target_kpa: f64,
    /// The records of the loading.
    pub records: Vec<WallRecord>,
    /// Every bag at the end, course by course from the base.
    pub bags: Vec<BagState>,
    /// Whether the wall settled: the top plate within the consolidation tolerance of its
    /// target and the disks at rest.
    pub settled: bool,
    /// The course and place of the bag whose bond broke first, if one did (the loading
    /// stops there).
    pub burst: Option<(usize, usize)>,
    /// Steps of the loading.
    pub loading_steps: u64,
    /// How far the top plate sank (m).
    pub settlement_m: f64,
    /// Disks and bonds of the wall.
    pub disks: usize,
    /// See `disks`.
    pub bonds: usize,
    /// Time step (s).
    pub dt_s: f64,
    /// Wall-clock time of the build (the bag filled and copied, the engine made; s).
    pub build_seconds: f64,
    /// Wall-clock time of the loading (s), over every session it ran in.
    pub loading_seconds: f64,
    /// Disks times loading steps over `loading_seconds`: the engine's speed on this scene.
    pub particle_steps_per_second: f64,
}

/// What the wall's loadings measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagWallResult {
    /// The engine that ran them.
    pub engine: EngineKind,
    /// The configuration.
    pub config: SoilbagWallConfig,
    /// One loading per vertical stress, in the order given.
    pub cases: Vec<WallCase>,
    /// Wall-clock time of all of them (s).
    pub wall_seconds: f64,
}

/// The case's name in files and frames: `10kpa`.
pub fn case_name(sigma_v_kpa: f64) -> String {
    format!("{sigma_v_kpa}kpa")
}
