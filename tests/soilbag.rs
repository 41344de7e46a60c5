//! The soilbag biaxial test at the quick preset (docs/MODEL.md §4.4).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use soilbag::lab::context::RunContext;
use soilbag::lab::observe::{Frame, Observer};
use soilbag::lab::soilbag::{run_soilbag, SoilbagConfig};
use soilbag::EngineKind;

#[test]
fn the_bag_breaks_at_its_strength_and_makes_the_soil_stronger() {
    let cfg = SoilbagConfig::quick(EngineKind::Reference);
    let plain = soilbag::lab::soilbag::run::contrast_of(&cfg);
    let ctx = RunContext::quiet();
    let (bagged, nobag) = std::thread::scope(|s| {
        let a = s.spawn(|| run_soilbag(&cfg, &ctx, None).unwrap());
        let b = s.spawn(|| run_soilbag(&plain, &ctx, None).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let c = &bagged.curves[0];
    let strength = cfg.bond.tensile_strength;
    assert!(c.broke, "the bag did not break by strain {}", cfg.max_strain);
    // The filling: only grains at the four rounded corners are left out, the soil in the bag
    // is at the preset's porosity when compression starts, and the unbagged contrast has the
    // very same grains.
    assert!(c.n_left_out <= 8, "{} grains left out", c.n_left_out);
    let in_bag = c.start().porosity;
    assert!((in_bag - cfg.soil.porosity).abs() < 0.005, "porosity in the bag {in_bag}, meant {}", cfg.soil.porosity);
    assert_eq!(nobag.curves[0].n_soil, c.n_soil);
    assert_eq!(nobag.curves[0].n_left_out, c.n_left_out);
    // The servo holds the side stress within 2% from the start of compression to the break.
    assert!(c.sigma2_max_deviation < 0.02, "sigma2 off its target by {}", c.sigma2_max_deviation);
    // No bond breaks before the tension reaches the strength.
    for r in c.records.iter().filter(|r| r.bonds_broken == 0) {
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
    // The record at the break has the same mean tension as the snapshot (but for the bond
    // that broke, counted at its breaking force in the snapshot).
    assert!((c.at_break.mean_tension_n_per_m - mean).abs() < 0.01 * mean);
    // The bag flattens: wider and lower than built at the break.
    assert!(c.at_break.bag_b_m > 1.1 * cfg.bag_b && c.at_break.bag_h_m < 0.9 * cfg.bag_h, "{:?}", c.at_break);
    // The strength is the mean over the window before the break: below the peak, above
    // the soil's own strength.
    assert!(c.sigma1_at_break_kpa <= c.sigma1_peak_kpa);
    // sigma1 drops after the break.
    let after = c.records.last().unwrap();
    assert!(
        after.bonds_broken > 0 && after.sigma1_kpa < 0.95 * c.sigma1_peak_kpa,
        "sigma1 {} after, {} at the peak",
        after.sigma1_kpa,
        c.sigma1_peak_kpa
    );
    // The bag adds strength: sigma1 at breakage beats the same soil's peak without a bag.
    let nobag_peak = nobag.curves[0].sigma1_peak_kpa;
    assert!(c.sigma1_at_break_kpa > nobag_peak, "bagged {} kPa, no bag {} kPa", c.sigma1_at_break_kpa, nobag_peak);
    // Equilibrium of the halves cut at the middle: with the bag's tension added, the soil
    // inside mobilises a stress ratio of a frictional soil (Kp of 10-35 degrees), not the
    // far larger sigma1/sigma2 of the bagged specimen seen from outside.
    let k = c.at_break.mobilised_k;
    let outside = c.at_break.sigma1_kpa / c.at_break.sigma2_kpa;
    let kp = |phi: f64| soilbag::lab::theory::kp(phi);
    assert!(k > kp(10.0) && k < kp(35.0) && k < outside, "mobilised K {k}, sigma1/sigma2 {outside}");
}

/// A campaign run one pressure at a time and merged gives the summary and the files of the
/// same campaign run at once; a pressure given twice or another configuration is refused.
#[test]
fn pressures_run_apart_merge_into_one_campaign() {
    use soilbag::lab::soilbag::{
        merge_soilbag_outputs, read_soilbag_summary, write_contrast_outputs, write_soilbag_outputs,
    };
    let root = std::env::temp_dir().join(format!("soilbag-merge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut cfg = SoilbagConfig::quick(EngineKind::Reference);
    // Small and short: the merge is checked, not the breakage.
    cfg.bag_b = 0.05;
    cfg.bag_h = 0.025;
    cfg.soil.porosity = 0.2;
    cfg.max_strain = 0.01;
    cfg.strength_window = 0.005;
    let run = |pressures: &[f64], name: &str| {
        let dir = root.join(name);
        let mut c = cfg.clone();
        c.confining_kpa = pressures.to_vec();
        let mut plain = c.clone();
        plain.with_bag = false;
        let bagged = run_soilbag(&c, &RunContext::quiet(), Some(&dir)).unwrap();
        let nobag = run_soilbag(&plain, &RunContext::quiet(), Some(&dir)).unwrap();
        write_soilbag_outputs(&bagged, &dir, None, Some(&nobag)).unwrap();
        write_contrast_outputs(&nobag, &dir.join("no_bag")).unwrap();
        dir
    };
    let (high, low, whole) = (run(&[50.0], "high"), run(&[25.0], "low"), run(&[25.0, 50.0], "whole"));
    let dest = root.join("merged");
    let merged = merge_soilbag_outputs(&[&high, &low], &dest, None, &[]).unwrap();
    let without_wall = |dir: &std::path::Path| {
        let mut v = serde_json::to_value(read_soilbag_summary(dir).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("wall_seconds");
        v
    };
    assert_eq!(merged.confining_kpa, vec![25.0, 50.0]);
    assert_eq!(without_wall(&dest), without_wall(&whole));
    assert_eq!(without_wall(&dest.join("no_bag")), without_wall(&whole.join("no_bag")));
    for p in [25, 50] {
        // Each curve once: the contrast's beside the bagged one, not again in no_bag/, and
        // without the bag's columns (all zero there).
        assert!(!whole.join(format!("no_bag/soilbag_{p}kpa.csv")).exists());
        assert!(!whole.join(format!("no_bag/nobag_{p}kpa.csv")).exists());
        let header = soilbag::output::CsvTable::read(&whole.join(format!("nobag_{p}kpa.csv"))).unwrap();
        assert!(header.headers().iter().any(|h| h == "sigma1_kpa"));
        for bag_only in ["mean_tension_n_per_m", "tension_top_n_per_m", "bonds_broken", "energy_broken_j_per_m"] {
            assert!(!header.headers().iter().any(|h| h == bag_only), "{bag_only} in the no-bag curve");
        }
        for f in [format!("soilbag_{p}kpa.csv"), format!("nobag_{p}kpa.csv")] {
            let read = |d: &std::path::Path| std::fs::read(d.join(&f)).unwrap();
            assert!(read(&dest) == read(&whole), "{f} differs from the run of both pressures");
        }
    }
    // The same files as the run of both pressures: every curve, table and figure.
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    };
    assert_eq!(names(&dest), names(&whole));
    assert_eq!(names(&dest.join("no_bag")), names(&whole.join("no_bag")));
    assert!(dest.join("fig9_strength.png").exists() && dest.join("no_bag/fig9_strength.png").exists());
    // Given a soil test's angles, the merge recomputes the lines (b)-(d) with them: those of
    // the run of both pressures given the same angles.
    use soilbag::lab::soilbag::SoilPhi;
    let soil_phi = [
        SoilPhi { confining_kpa: 25.0, residual_phi_deg: 18.0, peak_phi_deg: 24.0 },
        SoilPhi { confining_kpa: 50.0, residual_phi_deg: 17.0, peak_phi_deg: 22.0 },
    ];
    let with_phi = merge_soilbag_outputs(&[&high, &low], &root.join("with_phi"), None, &soil_phi).unwrap();
    let mut expected = read_soilbag_summary(&whole).unwrap();
    expected.apply_soil_phi(&soil_phi);
    assert_eq!((with_phi.phi_source.as_str(), &with_phi.phi_deg_per_pressure), ("soil test", &vec![18.0, 17.0]));
    assert_eq!(with_phi.theory_failure_geometry_kpa, expected.theory_failure_geometry_kpa);
    assert!(
        with_phi.theory_failure_geometry_kpa[0] > merged.theory_failure_geometry_kpa[0],
        "a larger phi, a larger line"
    );
    // A pressure twice.
    let e = merge_soilbag_outputs(&[&low, &whole], &root.join("twice"), None, &[]).unwrap_err().to_string();
    assert!(e.contains("confining_kpa") && e.contains("25"), "{e}");
    // Another bag.
    let other = root.join("other");
    std::fs::create_dir_all(&other).unwrap();
    let mut s = read_soilbag_summary(&low).unwrap();
    s.confining_kpa = vec![75.0];
    s.tensile_strength_n_per_m *= 2.0;
    std::fs::write(other.join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
    let e = merge_soilbag_outputs(&[&high, &other], &root.join("mixed"), None, &[]).unwrap_err().to_string();
    assert!(e.contains("tensile_strength_n_per_m"), "{e}");
    // Another loading, which the summary's fields do not show.
    let mut faster = cfg.clone();
    faster.loading.strain_rate *= 2.0;
    assert_ne!(faster.fingerprint(), cfg.fingerprint());
    let mut s = read_soilbag_summary(&low).unwrap();
    s.confining_kpa = vec![75.0];
    s.config_fingerprint = faster.fingerprint();
    std::fs::write(other.join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
    let e = merge_soilbag_outputs(&[&high, &other], &root.join("mixed"), None, &[]).unwrap_err().to_string();
    assert!(e.contains("config_fingerprint"), "{e}");
    std::fs::remove_dir_all(&root).unwrap();
}

/// Fails the unbagged contrast at its first record point (its case names start with
/// `nobag_`); the bagged specimen's first record point waits for that failure (at most a
/// minute), so that how far the bagged specimen goes on after it does not hang on how the
/// machine shares its cores between the two.
#[derive(Default)]
struct FailContrast {
    failed: AtomicBool,
    bagged_frames_after: AtomicUsize,
}

impl Observer for FailContrast {
    fn observe(&self, frame: &Frame<'_>) -> soilbag::Result<()> {
        if frame.case.starts_with("nobag_") {
            self.failed.store(true, Ordering::SeqCst);
            return Err(soilbag::Error::invalid("test.fail", frame.case, "the contrast fails on purpose"));
        }
        let start = std::time::Instant::now();
        while !self.failed.load(Ordering::SeqCst) && start.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        if self.failed.load(Ordering::SeqCst) {
            self.bagged_frames_after.fetch_add(1, Ordering::SeqCst);
        }
        Ok(())
    }
}

#[test]
fn when_the_contrast_fails_the_bagged_specimen_beside_it_stops_and_the_failure_is_reported() {
    let cfg = SoilbagConfig::quick(EngineKind::Reference);
    let fail = Arc::new(FailContrast::default());
    let mut ctx = RunContext::quiet();
    ctx.observers.push(fail.clone());
    let dir = std::env::temp_dir().join(format!("soilbag_fail_beside_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // The contrast fails at its first record point; the bagged specimen, beside it, stops at
    // the next record point at which it sees the failure (of about 60), and the contrast's
    // failure is the one returned. The frame in which the failure is first seen, and one or
    // two more while the failed run returns (microseconds of work, a third of a second of the
    // bagged specimen's per record point), may still pass.
    let err = soilbag::lab::soilbag::run_soilbag_with_contrast(&cfg, &ctx, &dir, None).unwrap_err();
    assert!(err.to_string().contains("the contrast fails on purpose"), "{err}");
    let frames = fail.bagged_frames_after.load(Ordering::SeqCst);
    assert!((1..=3).contains(&frames), "the bagged specimen went on for {frames} record points after the failure");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Slowed near the break (docs/MODEL.md §4.4): from the record where the largest tension
/// reaches 0.7 of the strength the platens move at a quarter of the rate, and the dashpots'
/// drag, viscous, follows: over the same strain, the energy they take is less than in the
/// run that kept its rate, which is the same run, bit for bit, until the slowing.
#[test]
fn slowed_near_the_break_the_dashpots_drag_falls_with_the_rate() {
    use soilbag::lab::soilbag::SlowNearBreak;
    let constant = SoilbagConfig::quick(EngineKind::Reference);
    let mut cfg = constant.clone();
    cfg.slow_near_break = Some(SlowNearBreak { at_tension_fraction: 0.7, rate_divisor: 4 });
    let ctx = RunContext::quiet();
    let (slowed, kept) = std::thread::scope(|s| {
        let a = s.spawn(|| run_soilbag(&cfg, &ctx, None).unwrap());
        let b = s.spawn(|| run_soilbag(&constant, &ctx, None).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let (c, k) = (&slowed.curves[0], &kept.curves[0]);
    assert!(c.broke && k.broke);
    let strength = cfg.bond.tensile_strength;
    let rec = &c.records;
    let from = rec.iter().position(|r| r.max_tension_n_per_m >= 0.7 * strength).unwrap();
    let brk = rec.iter().position(|r| r.bonds_broken > 0).unwrap();
    assert!(brk > from + 4, "slowed at record {from}, broke at {brk}");
    assert_eq!(&rec[..=from], &k.records[..=from], "the runs differ before the slowing");
    // The platens' rate, read from the records' strain and time: the loading's before the
    // slowing, a quarter of it after.
    let rate = |a: usize, b: usize| (rec[b].axial_strain - rec[a].axial_strain) / (rec[b].time_s - rec[a].time_s);
    let full = cfg.loading.strain_rate;
    assert!((rate(from - 4, from) / full - 1.0).abs() < 1e-6, "{} before", rate(from - 4, from));
    assert!((rate(from, brk - 1) / (0.25 * full) - 1.0).abs() < 1e-6, "{} after", rate(from, brk - 1));
    // Records stay every record_strain (to the whole steps between them: thousands here).
    let spacing = rec[from + 2].axial_strain - rec[from + 1].axial_strain;
    assert!((spacing / cfg.loading.record_strain - 1.0).abs() < 1e-3, "records {spacing} apart");
    // The dashpots' energy over the slowed strain to the break (its first record left
    // out: the drag settles there), in both runs: the same records, one step of strain.
    let (a, b) = (from + 1, brk - 1);
    let taken = |r: &[soilbag::lab::soilbag::SoilbagRecord]| r[b].energy_dashpot_j_per_m - r[a].energy_dashpot_j_per_m;
    assert!((k.records[b].axial_strain - rec[b].axial_strain).abs() < 1e-4);
    let ratio = taken(rec) / taken(&k.records);
    eprintln!(
        "dashpot energy from strain {:.3} to {:.3}: {:.4e} slowed, {:.4e} kept, ratio {ratio:.3}; sigma1 at break {:.2} slowed, {:.2} kept",
        rec[a].axial_strain,
        rec[b].axial_strain,
        taken(rec),
        taken(&k.records),
        c.sigma1_at_break_kpa,
        k.sigma1_at_break_kpa
    );
    // A drag all viscous gives 0.25, a dissipation that ignores the rate 1 (0.40 at the
    // quick preset's 1 /s: most of what the dashpots take there is drag).
    assert!(ratio < 0.6, "the dashpots took {ratio} of the kept rate's energy at a quarter of the rate");
    // The bond still breaks at its strength, and the energy balance closes.
    let max = c.snapshots.last().unwrap().tension.iter().cloned().fold(0.0, f64::max);
    assert!((max - strength).abs() / strength < 0.01, "max tension at break {max}");
    let last = rec.last().unwrap();
    assert!(last.energy_balance_error.abs() < 0.01, "energy balance off by {}", last.energy_balance_error);
}
