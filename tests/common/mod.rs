//! Helpers shared by the integration tests: every physics test body runs on each engine.
#![allow(dead_code)]

use soilbag::EngineKind;

/// The engines every physics test runs on.
pub fn engines() -> Vec<EngineKind> {
    vec![EngineKind::Reference, EngineKind::Rapier]
}

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Makes `bag` the small bag of the tests: 0.04 x 0.02 m with 2 mm corners, the quick bag's
/// disks, its soil packed to porosity 0.2.
pub fn small_bag(bag: &mut soilbag::lab::soilbag::SoilbagConfig) {
    bag.bag_b = 0.04;
    bag.bag_h = 0.02;
    bag.corner_radius = 2e-3;
    bag.soil.porosity = 0.2;
}

/// The quick stacked shear of two small bags ([`small_bag`]) on the reference engine.
pub fn small_stack() -> soilbag::lab::stacked_shear::StackedShearConfig {
    let mut cfg = soilbag::lab::stacked_shear::StackedShearConfig::quick(EngineKind::Reference);
    small_bag(&mut cfg.bag);
    cfg
}

/// [`small_stack`] with a skin that holds 5 N/m in tension: at 5 kPa the flattened bags of
/// docs/MODEL.md §4.5's estimate need tens of N/m (these reach 30 when their skin holds),
/// so they burst while they are loaded.
pub fn weak_stack() -> soilbag::lab::stacked_shear::StackedShearConfig {
    let mut cfg = small_stack();
    cfg.bag.bond.tensile_strength = 5.0;
    cfg
}
