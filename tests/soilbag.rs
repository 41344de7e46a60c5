//! The soilbag biaxial test at the quick preset (SPEC §4.4).

use soilbag::lab::soilbag::{run_soilbag, SoilbagConfig};
use soilbag::EngineKind;

#[test]
fn the_bag_breaks_at_its_strength_and_makes_the_soil_stronger() {
    let mut cfg = SoilbagConfig::quick(EngineKind::Reference);
    cfg.quiet = true;
    let mut plain = cfg.clone();
    plain.with_bag = false;
    plain.max_strain = 0.15;
    let (bagged, nobag) = std::thread::scope(|s| {
        let a = s.spawn(|| run_soilbag(&cfg, None).unwrap());
        let b = s.spawn(|| run_soilbag(&plain, None).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let c = &bagged.curves[0];
    let strength = cfg.bond.tensile_strength;
    assert!(c.broke, "the bag did not break by strain {}", cfg.max_strain);
    // No bond breaks before the tension reaches the strength.
    for r in c.records.iter().filter(|r| r.broken_bonds == 0) {
        assert!(r.max_tension_n_per_m <= strength, "tension {} before any break", r.max_tension_n_per_m);
    }
    // At breakage the largest tension is the strength (the bond broke in the first step
    // above it), and the tension around the bag is far from uniform.
    let at_break = c.snapshots.last().unwrap();
    let max = at_break.tension.iter().cloned().fold(0.0, f64::max);
    assert!((max - strength).abs() / strength < 0.01, "max tension at break {max}");
    let mean = at_break.tension.iter().sum::<f64>() / at_break.tension.len() as f64;
    let min = at_break.tension.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(mean < 0.95 * max && min < 0.7 * max, "tension nearly uniform: min {min}, mean {mean}, max {max}");
    // sigma1 drops after the break.
    let after = c.records.last().unwrap();
    assert!(
        after.broken_bonds > 0 && after.sigma1_kpa < 0.95 * c.sigma1_at_break_kpa,
        "sigma1 {} after, {} at break",
        after.sigma1_kpa,
        c.sigma1_at_break_kpa
    );
    // The bag adds strength: sigma1 at breakage beats the same soil's peak without a bag.
    let nobag_peak = nobag.curves[0].records.iter().map(|r| r.sigma1_kpa).fold(0.0, f64::max);
    assert!(c.sigma1_at_break_kpa > nobag_peak, "bagged {} kPa, no bag {} kPa", c.sigma1_at_break_kpa, nobag_peak);
}
