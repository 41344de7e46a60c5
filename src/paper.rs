//! The micro-parameters of the paper (Table 1, docs/MODEL.md §1.3) in one place.

/// Soil-soil normal stiffness (N/m/m).
pub const SOIL_KN: f64 = 1e8;
/// Bag-bag normal stiffness, also the bond stiffness (N/m/m).
pub const BAG_KN: f64 = 1e7;
/// Bag-soil normal stiffness (N/m/m).
pub const BAG_SOIL_KN: f64 = 1e8;
/// Bag-wall normal stiffness (N/m/m).
pub const BAG_WALL_KN: f64 = 1e8;
/// Soil-wall normal stiffness (N/m/m).
pub const SOIL_WALL_KN: f64 = 1e8;
/// kn / ks for every pair.
pub const KN_OVER_KS: f64 = 1.0;
/// Soil-soil friction coefficient.
pub const SOIL_MU: f64 = 0.2;
/// Friction between disks of one bag, bag-soil and with the walls.
pub const BAG_MU: f64 = 0.0;
/// Friction between two bags in the interface test (the paper's "input parameter of 0.2").
pub const BAG_INTERFACE_MU: f64 = 0.2;
/// Density of soil and bag disks (kg/m^3).
pub const DENSITY: f64 = 2160.0;
/// Bag tensile strength (N/m).
pub const BAG_TENSILE_STRENGTH: f64 = 400.0;
/// Bag disk diameter (m).
pub const BAG_DIAMETER: f64 = 0.2e-3;
/// Smallest soil diameter (m).
pub const SOIL_DMIN: f64 = 1.6e-3;
/// Largest soil diameter (m).
pub const SOIL_DMAX: f64 = 4.0e-3;
/// Fractal dimension of the soil grading.
pub const FRACTAL_DIMENSION: f64 = 1.3;
/// Porosity of the soil specimen.
pub const POROSITY: f64 = 0.16;
/// The paper's friction angle of the soil (degrees).
pub const PHI_DEG: f64 = 15.84;
/// The paper's `sin(phi)` of the soil.
pub const SIN_PHI: f64 = 0.273;
/// Local damping of the quasi-static tests (PFC legacy default).
pub const LOCAL_DAMPING: f64 = 0.7;
