//! Cross-checks against LAMMPS (docs/LAMMPS.md, validation/lammps/README.md): each test runs
//! an exported scene in `lmp` and on our reference engine. Without `lmp` on PATH they print
//! `SKIP: lmp not found` and return.

use soilbag::export::crosscheck::{box_check, friction_check, soilbag_check, tensile_check, Check};
use soilbag::export::lammps::lmp_on_path;
use soilbag::lab::bag::BagSpacing;
use soilbag::lab::bag_friction::FrictionConfig;
use soilbag::lab::bag_tensile::TensileConfig;

fn lmp_found() -> bool {
    if lmp_on_path().is_none() {
        println!("SKIP: lmp not found");
        return false;
    }
    true
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("soilbag_lammps_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn assert_checks(checks: &[Check]) {
    for c in checks {
        println!(
            "{} {}: ours {:.6}, lammps {:.6}, rel diff {:.3e} (tolerance {})",
            c.name, c.quantity, c.ours, c.lammps, c.rel_diff, c.tolerance
        );
    }
    for c in checks {
        assert!(c.passed(), "{} {}: rel diff {:.3e} > {}", c.name, c.quantity, c.rel_diff, c.tolerance);
    }
}

#[test]
fn dense_box_wall_stresses_match_lammps() {
    if !lmp_found() {
        return;
    }
    assert_checks(&box_check(400, 2000, 1, &scratch("box")).unwrap());
}

#[test]
fn dense_box_on_two_mpi_ranks_matches_lammps() {
    if !lmp_found() {
        return;
    }
    let mpirun = std::process::Command::new("mpirun").arg("--version").output();
    if !mpirun.map(|o| o.status.success()).unwrap_or(false) {
        println!("SKIP: mpirun not found");
        return;
    }
    assert_checks(&box_check(400, 2000, 2, &scratch("box2")).unwrap());
}

#[test]
fn contact_dashpots_match_lammps_tsuji_damping() {
    if !lmp_found() {
        return;
    }
    for beta in [0.05, 0.3] {
        assert_checks(&soilbag::export::crosscheck::dashpot_check(beta, &scratch(&format!("dashpot_{beta}"))).unwrap());
    }
}

#[test]
fn bag_tensile_quick_matches_lammps() {
    if !lmp_found() {
        return;
    }
    assert_checks(&tensile_check(&TensileConfig::quick(), "bag_tensile_quick", &scratch("tensile")).unwrap());
}

// A minute of CPU per LAMMPS run (2012 disks to the first break), sixteen runs on each side:
// run it with --ignored. One run's break scatters by several percent, so the means of the
// two ensembles of the same nudged states are compared, each with its standard error.
#[test]
#[ignore = "half an hour of CPU: cargo test --release --test lammps -- --ignored"]
fn soilbag_quick_first_break_matches_lammps() {
    if !lmp_found() {
        return;
    }
    let c = soilbag_check(&scratch("soilbag"), 16, 2).unwrap();
    assert_eq!((c.ours.len(), c.lammps.len()), (16, 16));
    // The nudged runs are other runs: each ensemble has a scatter.
    assert!(c.ours.iter().any(|b| b.sigma1_kpa != c.ours[0].sigma1_kpa), "{:?}", c.ours);
    assert!(c.lammps.iter().any(|b| b.sigma1_kpa != c.lammps[0].sigma1_kpa), "{:?}", c.lammps);
    assert_checks(&c.checks);
}

/// The pusher's largest force in a deck's `history.csv`.
fn peak_fs(dir: &std::path::Path) -> f64 {
    let (h, rows) = soilbag::export::lammps::read_csv(&dir.join("history.csv")).unwrap();
    soilbag::export::lammps::column(&h, &rows, "fs_n_per_m").unwrap().into_iter().fold(f64::MIN, f64::max)
}

/// `export lammps FILE`: every case of every sweep point gets its own deck, in the folders
/// `soilbag run` would give them, and the `run_all.sh` beside them runs each in LAMMPS
/// (where `lmp` is found): its peak pushing force grows with the normal force, and is larger
/// for the bag of non-overlapping disks.
#[test]
fn an_experiment_exports_a_deck_per_case_that_run_all_runs() {
    let dir = scratch("experiment");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("friction_sweep.toml");
    std::fs::write(
        &file,
        r#"
test = "bag_friction"
preset = "quick"

[bag_friction]
bag_types = ["overlapping", "non_overlapping"]
normal_forces = [4.0, 8.0]
push_spacings = 0.02

[sweep]
"bag_friction.interface_mu" = [0.1, 0.3]
"#,
    )
    .unwrap();
    let out = dir.join("decks");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .args(["export", "lammps"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let points = ["00_interface_mu=0.1", "01_interface_mu=0.3"];
    let bags = ["overlapping", "non_overlapping"];
    let script = std::fs::read_to_string(out.join("run_all.sh")).unwrap();
    assert_eq!(script.matches("echo \"== ").count(), 8, "{script}");
    for p in points {
        for (b, f) in bags.iter().flat_map(|b| [4, 8].map(|f| (b, f))) {
            let case = format!("bag_friction_{b}_fn{f}");
            let d = out.join("points").join(p).join(&case);
            assert!(d.join(format!("data.{case}")).is_file(), "{}", d.display());
            let input = std::fs::read_to_string(d.join(format!("in.{case}"))).unwrap();
            assert!(input.contains("fix load"), "the normal force is applied: {}", d.display());
            assert!(script.contains(&format!("points/{p}/{case}")), "{script}");
        }
    }
    if !lmp_found() {
        return;
    }
    let st = std::process::Command::new("sh").arg(out.join("run_all.sh")).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    for p in points {
        let peak = |b: &str, f: u32| peak_fs(&out.join("points").join(p).join(format!("bag_friction_{b}_fn{f}")));
        let (o4, o8, n4, n8) =
            (peak("overlapping", 4), peak("overlapping", 8), peak("non_overlapping", 4), peak("non_overlapping", 8));
        println!("{p}: peak Fs overlapping {o4:.4} / {o8:.4}, non-overlapping {n4:.4} / {n8:.4} N/m at Fn = 4 / 8 N/m");
        // Coulomb-like: the peak grows in proportion to the normal force; and the bag of
        // overlapping disks is the smoother one (the paper's Fig. 6).
        for (a, b) in [(o4, o8), (n4, n8)] {
            assert!((b / a - 2.0).abs() < 0.1, "{p}: Fs {a} at Fn 4, {b} at Fn 8");
        }
        assert!(n4 > 1.5 * o4 && n8 > 1.5 * o8, "{p}: overlapping {o4} {o8}, non-overlapping {n4} {n8}");
    }
}

#[test]
fn bag_friction_quick_push_matches_lammps() {
    if !lmp_found() {
        return;
    }
    for bag in [BagSpacing::Overlapping, BagSpacing::NonOverlapping] {
        let name = format!("bag_friction_quick_{}_fn10", bag.name());
        assert_checks(&friction_check(&FrictionConfig::quick(), bag, 10.0, &name, &scratch(&name)).unwrap());
    }
}
