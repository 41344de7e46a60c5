//! Cross-checks against LAMMPS (docs/LAMMPS.md, validation/lammps/README.md): each test runs
//! an exported scene in `lmp` and on our reference engine. Without `lmp` on PATH they print
//! `SKIP: lmp not found` and return.

use soilbag::export::crosscheck::{box_check, soilbag_check, tensile_check, Check};
use soilbag::export::lammps::lmp_on_path;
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
fn bag_tensile_quick_matches_lammps() {
    if !lmp_found() {
        return;
    }
    assert_checks(&tensile_check(&TensileConfig::quick(), "bag_tensile_quick", &scratch("tensile")).unwrap());
}

// Minutes of CPU on each side (2012 disks to the first break): run it with --ignored.
#[test]
#[ignore = "minutes of CPU: cargo test --release --test lammps -- --ignored"]
fn soilbag_quick_first_break_matches_lammps() {
    if !lmp_found() {
        return;
    }
    assert_checks(&soilbag_check(&scratch("soilbag")).unwrap());
}
