//! Checkpoints of the long lab tests: a compression or a shear resumed from any of its
//! checkpoints ends with the same bits as the uninterrupted one, on both engines.

mod common;

use std::sync::{Arc, Mutex};

use soilbag::lab::checkpoint::{CheckpointStore, Checkpoints};
use soilbag::lab::context::RunContext;
use soilbag::lab::soil_biaxial::{run_biaxial, BiaxialConfig};
use soilbag::lab::soilbag::{run_soilbag, SoilbagConfig};
use soilbag::lab::stacked_shear::run_shear;
use soilbag::{EngineKind, Result};

/// Keeps every checkpoint it is given; hands out the one chosen with `resume_from`.
#[derive(Default)]
struct Memory {
    saved: Mutex<Vec<(String, Vec<u8>)>>,
    resume_from: Mutex<Option<(String, Vec<u8>)>>,
}

impl CheckpointStore for Memory {
    fn due(&self, _: &str, _: &str) -> bool {
        true
    }
    fn save(&self, test: &str, case: &str, bytes: &[u8]) -> Result<()> {
        self.saved.lock().unwrap().push((format!("{test}/{case}"), bytes.to_vec()));
        Ok(())
    }
    fn load(&self, test: &str, case: &str) -> Result<Option<Vec<u8>>> {
        let key = format!("{test}/{case}");
        Ok(self.resume_from.lock().unwrap().as_ref().filter(|(k, _)| *k == key).map(|(_, b)| b.clone()))
    }
}

fn small_biaxial(engine: EngineKind) -> BiaxialConfig {
    let mut cfg = BiaxialConfig::quick(engine);
    cfg.specimen.width = 0.03;
    cfg.specimen.height = 0.06;
    cfg.specimen.porosity = 0.2;
    cfg.confining_kpa = vec![50.0];
    cfg.final_strain = 0.02;
    cfg.residual_window = 0.005;
    cfg.loading.record_strain = 0.004;
    cfg
}

fn biaxial_resumes_bit_identically(engine: EngineKind) {
    let cfg = small_biaxial(engine);
    let plain = run_biaxial(&cfg, &RunContext::quiet(), None).unwrap();
    let store = Arc::new(Memory::default());
    let ctx = RunContext { checkpoints: Checkpoints::new(store.clone()), ..RunContext::quiet() };
    let recorded = run_biaxial(&cfg, &ctx, None).unwrap();
    assert_eq!(plain.curves[0].records, recorded.curves[0].records, "checkpointing changed the run");
    let saved = store.saved.lock().unwrap().clone();
    assert!(saved.len() >= 3, "{} checkpoints", saved.len());
    for (key, bytes) in [&saved[0], &saved[saved.len() / 2], saved.last().unwrap()] {
        *store.resume_from.lock().unwrap() = Some((key.clone(), bytes.clone()));
        let resumed = run_biaxial(&cfg, &ctx, None).unwrap();
        let (a, b) = (&plain.curves[0], &resumed.curves[0]);
        assert_eq!(a.records, b.records);
        assert_eq!(a.peak_deviator_kpa.to_bits(), b.peak_deviator_kpa.to_bits());
        assert_eq!(a.final_deviator_kpa.to_bits(), b.final_deviator_kpa.to_bits());
        assert_eq!(a.side_stress_error.to_bits(), b.side_stress_error.to_bits());
        assert_eq!((a.consolidation_steps, a.compression_steps), (b.consolidation_steps, b.compression_steps));
        assert_eq!(plain.phi_deg.to_bits(), resumed.phi_deg.to_bits());
    }
}

#[test]
fn biaxial_resumes_bit_identically_reference() {
    biaxial_resumes_bit_identically(EngineKind::Reference);
}

#[test]
fn biaxial_resumes_bit_identically_rapier() {
    biaxial_resumes_bit_identically(EngineKind::Rapier);
}

#[test]
fn soilbag_resumes_bit_identically() {
    let mut cfg = SoilbagConfig::quick(EngineKind::Reference);
    common::small_bag(&mut cfg);
    cfg.max_strain = 0.05;
    cfg.loading.record_strain = 0.01;
    cfg.snapshot_strain = 0.01;
    let plain = run_soilbag(&cfg, &RunContext::quiet(), None).unwrap();
    let store = Arc::new(Memory::default());
    let ctx = RunContext { checkpoints: Checkpoints::new(store.clone()), ..RunContext::quiet() };
    let saved = {
        run_soilbag(&cfg, &ctx, None).unwrap();
        store.saved.lock().unwrap().clone()
    };
    assert!(saved.len() >= 2, "{} checkpoints", saved.len());
    let (key, bytes) = &saved[saved.len() / 2];
    *store.resume_from.lock().unwrap() = Some((key.clone(), bytes.clone()));
    let resumed = run_soilbag(&cfg, &ctx, None).unwrap();
    let (a, b) = (&plain.curves[0], &resumed.curves[0]);
    assert_eq!(a.records, b.records);
    assert_eq!(a.snapshots, b.snapshots);
    assert_eq!(a.max_tension_n_per_m.to_bits(), b.max_tension_n_per_m.to_bits());
    assert_eq!(a.steps, b.steps);
    let strip = |mut v: serde_json::Value| {
        v.as_object_mut().unwrap().remove("wall_seconds");
        v
    };
    assert_eq!(
        strip(serde_json::to_value(plain.summary()).unwrap()),
        strip(serde_json::to_value(resumed.summary()).unwrap())
    );
}

#[test]
fn a_stacked_shear_resumes_bit_identically_and_a_finished_one_is_not_run_again() {
    use soilbag::lab::bag::BagSpacing;
    let mut cfg = common::small_stack();
    cfg.max_shear_displacement = 2e-3;
    cfg.record_displacement = 5e-4;
    cfg.peak_window = 1e-3;
    // Steady, if at all, at the last record: the shear runs its whole travel.
    cfg.steady_window = 2e-3;
    // As JSON, whose nulls compare equal where the curve's NaN (a peak not reached) would not.
    let shear = |ctx: &RunContext| {
        let mut c = run_shear(&cfg, ctx, BagSpacing::Overlapping, 5e3).unwrap();
        c.wall_seconds = 0.0;
        serde_json::to_string(&c).unwrap()
    };
    let plain = shear(&RunContext::quiet());
    let store = Arc::new(Memory::default());
    let ctx = RunContext { checkpoints: Checkpoints::new(store.clone()), ..RunContext::quiet() };
    assert_eq!(shear(&ctx), plain, "checkpointing changed the shear");
    let saved = store.saved.lock().unwrap().clone();
    assert_eq!(saved.len(), 4, "one checkpoint per record when the store always asks");
    assert!(saved.iter().all(|(k, _)| k == "stacked_shear/overlapping_5kpa"));
    for (key, bytes) in [&saved[0], &saved[2], &saved[3]] {
        *store.resume_from.lock().unwrap() = Some((key.clone(), bytes.clone()));
        store.saved.lock().unwrap().clear();
        assert_eq!(shear(&ctx), plain);
    }
    // Resumed from the last record's checkpoint the shear had ended: nothing more was run
    // or saved.
    assert!(store.saved.lock().unwrap().is_empty());
}

#[test]
fn a_stack_that_burst_while_loaded_is_kept_as_the_outcome_and_not_loaded_again() {
    use soilbag::lab::bag::BagSpacing;
    let cfg = common::weak_stack();
    let store = Arc::new(Memory::default());
    let ctx = RunContext { checkpoints: Checkpoints::new(store.clone()), ..RunContext::quiet() };
    let burst = run_shear(&cfg, &ctx, BagSpacing::Overlapping, 5e3).unwrap();
    assert!(burst.burst.is_some());
    let saved = store.saved.lock().unwrap().clone();
    assert_eq!(saved.len(), 1, "one checkpoint, of the burst");
    *store.resume_from.lock().unwrap() = Some(saved[0].clone());
    store.saved.lock().unwrap().clear();
    // The same curve to the bit, its wall time the first run's: read, not loaded again.
    let again = run_shear(&cfg, &ctx, BagSpacing::Overlapping, 5e3).unwrap();
    assert_eq!(serde_json::to_string(&again).unwrap(), serde_json::to_string(&burst).unwrap());
    assert_eq!(again.wall_seconds.to_bits(), burst.wall_seconds.to_bits());
    assert!(store.saved.lock().unwrap().is_empty());
}

#[test]
fn a_wall_loading_resumes_bit_identically() {
    use soilbag::lab::soilbag_wall::{run_wall_case, SoilbagWallConfig};
    let mut cfg = SoilbagWallConfig::quick(EngineKind::Reference);
    (cfg.rows, cfg.columns) = (2, 2);
    common::small_bag(&mut cfg.bag);
    cfg.record_steps = 2000;
    // Three records' worth of loading: it ends unsettled, which is enough to compare.
    cfg.bag.loading.max_consolidation_steps = 6000;
    let load = |ctx: &RunContext| {
        let mut c = run_wall_case(&cfg, ctx, 10e3).unwrap();
        (c.build_seconds, c.loading_seconds, c.particle_steps_per_second) = (0.0, 0.0, 0.0);
        c
    };
    let plain = load(&RunContext::quiet());
    assert!(!plain.settled && plain.loading_steps == 6000, "{} steps", plain.loading_steps);
    let store = Arc::new(Memory::default());
    let ctx = RunContext { checkpoints: Checkpoints::new(store.clone()), ..RunContext::quiet() };
    assert_eq!(load(&ctx), plain, "checkpointing changed the loading");
    let saved = store.saved.lock().unwrap().clone();
    assert_eq!(saved.len(), 2, "a checkpoint at each record but the last");
    for (key, bytes) in &saved {
        *store.resume_from.lock().unwrap() = Some((key.clone(), bytes.clone()));
        assert_eq!(load(&ctx), plain);
    }
}
