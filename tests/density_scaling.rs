//! Density scaling (docs/MODEL.md §3.3): making the small disks heavier so that a larger
//! time step is stable leaves a quasi-static result unchanged.

use soilbag::model::TimeStep;
use soilbag::scenes::biaxial_box;
use soilbag::EngineKind;

/// Mean top-wall stress over the last fifth of a slow compression of a packing with a
/// bonded chain of small disks (which set the time step) under the top wall; with
/// `scaled`, the step is four times the stable one and density scaling makes it stable.
fn compression(seed: u64, scaled: bool) -> (f64, usize) {
    let mut m = biaxial_box(16, 12, seed, 0.0025, 5e4, true).unwrap();
    let auto = EngineKind::Reference.build(&m).unwrap().world().dt();
    if scaled {
        m.settings.time_step = TimeStep::Fixed(4.0 * auto);
        m.settings.density_scaling = true;
    }
    let mut e = EngineKind::Reference.build(&m).unwrap();
    let dt = e.world().dt();
    let scaled_disks = e.world().step_info.density_scaling.map(|d| d.scaled_particles).unwrap_or(0);
    // 0.16 s of loading at 2.5 mm/s: 0.4 mm of travel, about 1.5% axial strain.
    let steps = (0.16 / dt) as u64;
    let (mut sum, mut n) = (0.0, 0);
    for k in 0..steps {
        e.step().unwrap();
        if k >= steps * 4 / 5 {
            sum += e.world().wall_stress(1);
            n += 1;
        }
    }
    (sum / n as f64, scaled_disks)
}

/// A single packing's stress moves by up to 2% when only the time step is halved (granular
/// paths are chaotic), so the comparison is between the means of three packings.
#[test]
fn density_scaling_does_not_change_a_quasi_static_result() {
    let (mut plain, mut scaled) = (0.0, 0.0);
    for seed in [3, 4, 5] {
        let (p, none) = compression(seed, false);
        let (s, some) = compression(seed, true);
        assert_eq!(none, 0);
        assert!(some > 0, "nothing was scaled");
        assert!(p > 1e4, "the packing carried no load: {p} Pa");
        plain += p / 3.0;
        scaled += s / 3.0;
    }
    let rel = (scaled - plain).abs() / plain;
    assert!(
        rel < 0.05,
        "mean top stress {plain:.0} Pa plain, {scaled:.0} Pa with density scaling ({:.1}%)",
        100.0 * rel
    );
}
