//! The bag tests of the paper (docs/MODEL.md §4.2, §4.3) on their quick presets, run on
//! every engine.

mod common;

use common::{engines, rel};
use soilbag::lab::bag::BagSpacing;
use soilbag::lab::bag_friction::{run_friction, FrictionConfig, FrictionResult};
use soilbag::lab::bag_tensile::{run_tensile, TensileConfig, TensileResult};
use soilbag::lab::context::RunContext;
use soilbag::EngineKind;

fn tensile(kind: EngineKind) -> TensileResult {
    let cfg = TensileConfig { engine: kind, ..TensileConfig::quick() };
    run_tensile(&cfg, &RunContext::quiet()).unwrap()
}

fn friction(kind: EngineKind) -> FrictionResult {
    let cfg = FrictionConfig { engine: kind, ..FrictionConfig::quick() };
    run_friction(&cfg, &RunContext::quiet()).unwrap()
}

/// The strip is linear up to failure, breaks at its 400 N/m tensile strength, and its
/// stiffness is the closed-form `kn x spacing`.
#[test]
fn strip_is_linear_and_breaks_at_its_tensile_strength() {
    let results: Vec<TensileResult> = engines().into_iter().map(tensile).collect();
    for r in &results {
        let kind = r.config.engine;
        let strength = r.config.bond.tensile_strength;
        assert!(rel(r.strength, strength) < 0.01, "{kind:?}: strength {} N/m, expected {strength}", r.strength);
        assert!(!r.premature_break, "{kind:?}: a bond broke at T = {} N/m", r.strength);
        assert!(
            rel(r.stiffness, r.analytic_stiffness) < 0.01,
            "{kind:?}: stiffness {} N/m, closed form {} N/m",
            r.stiffness,
            r.analytic_stiffness
        );
        assert!(r.linearity_r2 > 0.9999, "{kind:?}: R² = {}", r.linearity_r2);
        let expected_strain = strength / r.analytic_stiffness;
        assert!(rel(r.strain_at_break, expected_strain) < 0.01, "{kind:?}: broke at strain {}", r.strain_at_break);
        // The reaction on the pulled disks is the force in the strip.
        assert!(r.max_reaction_bond_mismatch < 0.01, "{kind:?}: reaction vs bonds {}", r.max_reaction_bond_mismatch);
        // Quasi-static: the elastic wave crosses the strip many times per unit strain.
        assert!(r.wave_crossings_per_unit_strain > 500.0);
        assert!(r.bonds_broken >= 1);
        // After the break the strip carries nothing.
        assert!(r.curve.last().unwrap().tension.abs() < 0.01 * strength, "{kind:?}: T after break");
    }
    // The engines agree on strength and stiffness within 1%.
    for r in &results[1..] {
        assert!(rel(r.strength, results[0].strength) < 0.01, "strength {} vs {}", r.strength, results[0].strength);
        assert!(rel(r.stiffness, results[0].stiffness) < 0.01, "stiffness {} vs {}", r.stiffness, results[0].stiffness);
    }
}

/// Peak side thrust is linear in the normal force for both bag types, both apparent
/// coefficients exceed the input 0.2 and the smoother overlapping bag's is the lower.
#[test]
fn interface_friction_is_linear_and_rougher_without_overlap() {
    let results: Vec<FrictionResult> = engines().into_iter().map(friction).collect();
    for r in &results {
        let kind = r.config.engine;
        for s in &r.series {
            assert!(s.r2 >= 0.98, "{kind:?} {:?}: R² = {}", s.bag, s.r2);
            assert!(s.mu_eff > r.config.interface_mu, "{kind:?} {:?}: mu_eff = {}", s.bag, s.mu_eff);
            let max = s.fn_n.iter().cloned().fold(0.0, f64::max);
            let min = s.fn_n.iter().cloned().fold(f64::INFINITY, f64::min);
            assert!(s.fn_n.len() >= 5 && max >= 5.0 * min);
        }
        for run in &r.runs {
            assert_eq!(run.bonds_broken, 0, "{kind:?} {:?} Fn = {}: bonds broke", run.bag, run.fn_n);
            assert!(run.upper_stayed_on_lower, "{kind:?} {:?} Fn = {}", run.bag, run.fn_n);
        }
        let over = r.series_of(BagSpacing::Overlapping).unwrap().mu_eff;
        let non = r.series_of(BagSpacing::NonOverlapping).unwrap().mu_eff;
        assert!(over < non, "{kind:?}: overlapping mu {over} should be below non-overlapping {non}");
    }
    // The engines agree on both coefficients within 5%.
    for r in &results[1..] {
        for bag in [BagSpacing::Overlapping, BagSpacing::NonOverlapping] {
            let (a, b) = (r.series_of(bag).unwrap().mu_eff, results[0].series_of(bag).unwrap().mu_eff);
            assert!(rel(a, b) < 0.05, "{bag:?}: mu_eff {a} vs {b}");
        }
    }
}

/// The peak is quasi-static: halving the push speed changes it by under 1 % at the
/// smallest normal force, where a dynamic excess would show most. (A property of the test
/// set-up, checked on the reference engine.)
#[test]
fn friction_peak_does_not_depend_on_the_push_speed() {
    {
        let kind = EngineKind::Reference;
        let cfg = FrictionConfig { engine: kind, ..FrictionConfig::quick() };
        let fn_n = cfg.normal_forces[0];
        let ctx = RunContext::quiet();
        let fast = soilbag::lab::bag_friction::run_friction_case(&cfg, &ctx, BagSpacing::Overlapping, fn_n).unwrap();
        let slow_cfg = FrictionConfig { push_speed: 0.5 * cfg.push_speed, ..cfg };
        let slow =
            soilbag::lab::bag_friction::run_friction_case(&slow_cfg, &ctx, BagSpacing::Overlapping, fn_n).unwrap();
        assert!(
            rel(fast.fs_peak_n, slow.fs_peak_n) < 0.01,
            "{kind:?}: peak {} N/m at {} m/s, {} N/m at half speed",
            fast.fs_peak_n,
            cfg.push_speed,
            slow.fs_peak_n
        );
    }
}

/// Counts frames and remembers their strains.
#[derive(Default)]
struct Recorder(std::sync::Mutex<Vec<(String, f64, usize)>>);

impl soilbag::lab::observe::Observer for Recorder {
    fn observe(&self, f: &soilbag::lab::observe::Frame<'_>) -> soilbag::Result<()> {
        self.0.lock().unwrap().push((format!("{}/{}", f.test, f.case), f.strain, f.world.particles.len()));
        Ok(())
    }
}

#[test]
fn observers_see_every_record_point_of_a_run() {
    let rec = std::sync::Arc::new(Recorder::default());
    let cfg = TensileConfig::quick();
    let mut ctx = RunContext::quiet();
    ctx.observers.push(rec.clone());
    let r = run_tensile(&cfg, &ctx).unwrap();
    let frames = rec.0.lock().unwrap();
    assert!(frames.len() >= 10, "{} frames", frames.len());
    assert!(frames.iter().all(|(name, _, n)| name == "bag_tensile/strip" && *n == r.disks));
    assert!(frames.windows(2).all(|w| w[1].1 > w[0].1), "strain grows from frame to frame");
    // Observers are not part of the experiment: the result is the same without them.
    assert_eq!(run_tensile(&cfg, &RunContext::quiet()).unwrap().stiffness, r.stiffness);
}
