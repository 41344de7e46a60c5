//! Writes one of soilbag's scenes as a LAMMPS deck (docs/LAMMPS.md).
//!
//! `cargo run --release --example export_lammps -- [--scene box|bag_tensile|bag_tensile_paper|soilbag_quick]
//!  [--out DIR] [--run] [--np N]`
//!
//! Writes `DIR/data.NAME` and `DIR/in.NAME` (default DIR: `out/lammps/NAME`) and prints what
//! LAMMPS does differently; with `--run`, runs `lmp` there (on N MPI ranks with `--np`), which
//! writes `history.csv` and `final.csv`.
//!
//! `--check DIR` runs the cross-checks instead (the dense box on 1 and 2 ranks, the quick
//! strip; `--soilbag` adds the quick soilbag, minutes of CPU; `--paper` the paper strip) in
//! scratch folders under DIR and writes `DIR/summary.json` (validation/lammps/); with
//! `--soilbag`, also the figure `DIR/soilbag_quick_50kpa.png` (`--plot DIR` draws it again from
//! the runs there).

use soilbag::cli::{fail, Args};
use soilbag::export::crosscheck::{box_check, soilbag_check, tensile_check, Check};
use soilbag::export::lammps::{deck_from_model, run_lmp};
use soilbag::export::scenes::{scene, SCENES};
use soilbag::lab::bag_tensile::TensileConfig;

/// Draws sigma1 and sigma2 against axial strain of the quick soilbag, ours and LAMMPS's, up to
/// the first break, from `dir/runs/soilbag_quick/` into `dir/soilbag_quick_50kpa.png`.
fn plot_soilbag(dir: &std::path::Path) {
    use soilbag::export::lammps::{column, read_csv};
    let runs = dir.join("runs/soilbag_quick");
    let read = |f: &str| read_csv(&runs.join(f)).unwrap_or_else(|e| fail(&e.to_string()));
    let col =
        |t: &(Vec<String>, Vec<Vec<f64>>), c: &str| column(&t.0, &t.1, c).unwrap_or_else(|e| fail(&e.to_string()));
    let (ours, theirs) = (read("ours_history.csv"), read("history.csv"));
    let intact = col(&theirs, "bonds_intact");
    let n = intact.iter().position(|&b| b < intact[0]).unwrap_or(intact.len());
    let pts = |t: &(Vec<String>, Vec<Vec<f64>>), y: &str, n: usize| -> Vec<(f64, f64)> {
        col(t, "axial_strain").into_iter().zip(col(t, y)).take(n).skip(1).collect()
    };
    let on = ours.1.len();
    let png = dir.join("soilbag_quick_50kpa.png");
    soilbag::plot::LinePlot::new(
        "Quick soilbag at 50 kPa to the first break, no damping",
        "axial strain (-)",
        "stress (kPa)",
    )
    .line("sigma1, reference engine", pts(&ours, "sigma1_kpa", on))
    .line("sigma1, LAMMPS 2021", pts(&theirs, "sigma1_kpa", n))
    .dashed("sigma2, reference engine", pts(&ours, "sigma2_kpa", on))
    .dashed("sigma2, LAMMPS 2021", pts(&theirs, "sigma2_kpa", n))
    .legend(soilbag::plot::LegendPosition::LowerRight)
    .save_png(&png, 900, 600)
    .unwrap_or_else(|e| fail(&e.to_string()));
    println!("wrote {}", png.display());
}

/// Runs the cross-checks into `dir` and writes `dir/summary.json`.
fn check(dir: &std::path::Path, soilbag: bool, paper: bool) {
    let mut errors: Vec<String> = Vec::new();
    let mut ok = |r: soilbag::Result<Vec<Check>>| match r {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            errors.push(e.to_string());
            Vec::new()
        }
    };
    let runs = dir.join("runs");
    let mut checks = Vec::new();
    checks.extend(ok(box_check(400, 2000, 1, &runs.join("box_1"))));
    checks.extend(ok(box_check(400, 2000, 2, &runs.join("box_2"))));
    checks.extend(ok(tensile_check(&TensileConfig::quick(), "bag_tensile_quick", &runs.join("tensile_quick"))));
    if paper {
        checks.extend(ok(tensile_check(&TensileConfig::paper(), "bag_tensile_paper", &runs.join("tensile_paper"))));
    }
    if soilbag {
        let c = ok(soilbag_check(&runs.join("soilbag_quick")));
        if !c.is_empty() {
            plot_soilbag(dir);
        }
        checks.extend(c);
    }
    for c in &checks {
        println!(
            "{:<36} {:<18} ours {:>14.6} lammps {:>14.6} rel diff {:.3e} (tolerance {}) {}",
            c.name,
            c.quantity,
            c.ours,
            c.lammps,
            c.rel_diff,
            c.tolerance,
            if c.passed() { "ok" } else { "OVER" }
        );
    }
    let json =
        serde_json::json!({ "lammps": "29 Sep 2021 - Update 2 (Debian lmp)", "checks": checks, "errors": errors });
    let path = dir.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap() + "\n")
        .unwrap_or_else(|e| fail(&format!("{}: {e}", path.display())));
    println!("wrote {}", path.display());
}

fn main() {
    let usage = format!(
        "export_lammps [--scene {}] [--out DIR] [--run] [--np N]\n       export_lammps --check DIR [--soilbag] [--paper] | --plot DIR",
        SCENES.join("|")
    );
    if std::env::args().any(|a| a == "--help" || a == "-h") {
        println!("usage: {usage}\n\nWrites DIR/data.NAME and DIR/in.NAME (default DIR: out/lammps/NAME); --run runs lmp there.");
        return;
    }
    let args = Args::from_env(&["scene", "out", "np", "check", "plot"], &["run", "soilbag", "paper"], &usage);
    if let Some(dir) = args.get("plot") {
        return plot_soilbag(std::path::Path::new(dir));
    }
    if let Some(dir) = args.get("check") {
        return check(std::path::Path::new(dir), args.flag("soilbag"), args.flag("paper"));
    }
    let name = args.get("scene").unwrap_or("box");
    let sc = scene(name).unwrap_or_else(|e| fail(&e.to_string()));
    let dir = std::path::PathBuf::from(args.get("out").map(str::to_string).unwrap_or(format!("out/lammps/{name}")));
    let deck = deck_from_model(&sc.model, &sc.options).unwrap_or_else(|e| fail(&e.to_string()));
    let input = deck.write(&dir).unwrap_or_else(|e| fail(&e.to_string()));
    println!("wrote {} and {}", dir.join(deck.data_file()).display(), input.display());
    for n in &deck.notes {
        println!("note: {n}");
    }
    println!(
        "run it with: cd {} && lmp -in {}   (or mpirun -np 2 lmp -in {})",
        dir.display(),
        deck.input_file(),
        deck.input_file()
    );
    if args.flag("run") {
        let np: usize =
            args.get("np").map(|s| s.parse().unwrap_or_else(|_| fail("--np takes a whole number"))).unwrap_or(1);
        run_lmp(&dir, &deck, np).unwrap_or_else(|e| fail(&e.to_string()));
        println!("done: {}", dir.join("final.csv").display());
    }
}
