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
