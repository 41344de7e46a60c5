//! The soil specimen and the biaxial test at reduced size (docs/MODEL.md §4.1).

use soilbag::lab::context::RunContext;
use soilbag::lab::soil_biaxial::{consolidated_specimen, run_biaxial, BiaxialConfig};
use soilbag::lab::specimen::{draw_diameters, pack, FractalGrading, SpecimenConfig};
use soilbag::rng::Rng;
use soilbag::{EngineKind, Error};

#[test]
fn drawn_diameters_follow_the_fractal_law() {
    let mut cfg = SpecimenConfig::paper();
    cfg.width = 0.3;
    cfg.height = 0.3;
    let d = draw_diameters(&cfg, &mut Rng::new(3));
    assert!(d.len() > 10_000, "{} disks", d.len());
    let g = FractalGrading::paper();
    assert!(d.iter().all(|&x| x >= g.dmin && x <= g.dmax));
    // Kolmogorov-Smirnov distance of the number fraction larger than d (1% critical value
    // for n > 10,000 is 0.016).
    let mut sorted = d.clone();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    let ks = sorted
        .iter()
        .enumerate()
        .map(|(k, &x)| ((1.0 - k as f64 / n) - g.fraction_larger(x)).abs())
        .fold(0.0, f64::max);
    assert!(ks < 0.016, "KS distance {ks}");
    // The law itself: the fraction larger than d scales as d^-D away from the upper cut.
    assert!((g.fraction_larger(g.dmin) - 1.0).abs() < 1e-12 && g.fraction_larger(g.dmax).abs() < 1e-12);
}

#[test]
fn packing_reaches_the_porosity_or_says_why_not() {
    let mut cfg = SpecimenConfig::paper();
    cfg.width = 0.05;
    cfg.height = 0.1;
    cfg.porosity = 0.17;
    let s = pack(&cfg).unwrap();
    assert!((s.porosity - 0.17).abs() < 0.005, "porosity {}", s.porosity);
    cfg.porosity = 0.10;
    match pack(&cfg) {
        Err(Error::NotReached { what, detail, setting }) => {
            assert!(what.contains("porosity 0.1"), "{what}");
            assert_eq!(setting, Some("specimen.porosity"));
            assert!(detail.contains("overlap"), "{detail}");
        }
        other => panic!("expected NotReached, got {:?}", other.map(|s| s.porosity)),
    }
}

#[test]
fn biaxial_test_holds_the_confining_stress_dilates_and_fits_a_friction_line() {
    let mut cfg = BiaxialConfig::quick(EngineKind::Reference);
    cfg.confining_kpa = vec![25.0, 50.0, 100.0];
    let r = run_biaxial(&cfg, &RunContext::quiet(), None).unwrap();
    for c in &r.curves {
        assert!(
            c.side_stress_error < 0.02,
            "{} kPa: side stress off by {:.2}%",
            c.confining_kpa,
            100.0 * c.side_stress_error
        );
        let last = c.records.last().unwrap();
        assert!(
            last.volumetric_strain < 0.0,
            "{} kPa: no dilation (volumetric strain {})",
            c.confining_kpa,
            last.volumetric_strain
        );
        assert!(c.peak_deviator_kpa > c.final_deviator_kpa, "{} kPa: no peak above the residual", c.confining_kpa);
        assert!(c.inertial_number < 1e-3, "not quasi-static: I = {}", c.inertial_number);
    }
    // Strength grows with the confining pressure, on a line through the origin.
    assert!(r.curves.windows(2).all(|w| w[1].final_deviator_kpa > w[0].final_deviator_kpa));
    assert!(r.fit_r2 >= 0.95, "R2 = {}", r.fit_r2);
    assert!(r.sin_phi > 0.1 && r.sin_phi < 0.6, "sin phi = {}", r.sin_phi);
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("soilbag_soil_biaxial_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_biaxial_test_starts_from_a_packing_file_as_from_its_own_packing() {
    let d = scratch("packing");
    let mut cfg = BiaxialConfig::quick(EngineKind::Reference);
    cfg.confining_kpa = vec![50.0];
    cfg.final_strain = 0.03;
    cfg.residual_window = 0.01;
    let own = run_biaxial(&cfg, &RunContext::quiet(), Some(&d.join("own"))).unwrap();
    // The run wrote its specimen as packed, every number as it is.
    let file = d.join("own/packing.csv");
    let disks = soilbag::packing::read_packing(&file).unwrap();
    let packed = pack(&cfg.specimen).unwrap().model.particles;
    assert_eq!(disks.len(), packed.len());
    for (k, disk) in disks.iter().enumerate() {
        assert_eq!((disk.x, disk.y, disk.r), (packed.pos[k].x, packed.pos[k].y, packed.radius[k]), "disk {k}");
    }
    // The same grains from the file, in walls at their bounding box.
    cfg.specimen.packing = Some(file.display().to_string());
    let read = run_biaxial(&cfg, &RunContext::quiet(), Some(&d.join("read"))).unwrap();
    assert_eq!(read.n_particles, own.n_particles);
    assert!((read.porosity - own.porosity).abs() < 0.01, "{} against {}", read.porosity, own.porosity);
    let (a, b) = (own.curves[0].peak_deviator_kpa, read.curves[0].peak_deviator_kpa);
    assert!((a - b).abs() < 0.1 * a, "peak t {b} kPa from the file against {a} kPa");
    assert!(read.curves[0].side_stress_error < 0.02);
}

#[test]
fn a_packing_with_overlapping_disks_is_refused_naming_their_rows() {
    let d = scratch("overlap");
    let file = d.join("overlap.csv");
    std::fs::write(&file, "id,r,x,y\n1,0.001,0.0,0.0\n2,0.001,0.01,0.0\n3,0.001,0.0119,0.0\n").unwrap();
    let mut cfg = SpecimenConfig::paper();
    cfg.packing = Some(file.display().to_string());
    match pack(&cfg) {
        Err(Error::InvalidInput { field, allowed, .. }) => {
            assert_eq!(field, "specimen.packing");
            assert!(allowed.contains("rows 3 and 4"), "{allowed}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// `loading.consolidation_local_damping` damps the build and the consolidation only: the
/// consolidated state is, bit for bit, that of a run damped throughout, and the
/// compression then starts with the loading's own local damping.
#[test]
fn the_consolidation_damping_applies_until_the_compression_starts() {
    let mut cfg = BiaxialConfig::quick(EngineKind::Reference);
    let alpha = cfg.loading.consolidation_damping();
    assert!(alpha > 0.0);
    cfg.loading.consolidation_local_damping = None;
    cfg.loading.local_damping = alpha;
    let specimen = pack(&cfg.specimen).unwrap();
    let damped = consolidated_specimen(&cfg, &specimen, 50.0, true).unwrap();
    cfg.loading.consolidation_local_damping = Some(alpha);
    cfg.loading.local_damping = 0.0;
    let undamped = consolidated_specimen(&cfg, &specimen, 50.0, true).unwrap();
    let (a, b) = (damped.engine.world(), undamped.engine.world());
    assert_eq!(a.settings.local_damping, alpha);
    assert_eq!(b.settings.local_damping, 0.0);
    assert_eq!(damped.consolidation_steps, undamped.consolidation_steps);
    assert_eq!(a.particles.pos, b.particles.pos);
    assert_eq!(a.particles.vel, b.particles.vel);
}
