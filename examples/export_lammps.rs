//! Writes one of soilbag's scenes as a LAMMPS deck (docs/LAMMPS.md).
//!
//! `cargo run --release --example export_lammps -- [--scene box|bag_tensile|bag_tensile_paper|soilbag_quick]
//!  [--out DIR] [--run] [--np N]`
//!
//! Writes `DIR/data.NAME` and `DIR/in.NAME` (default DIR: `out/lammps/NAME`) and prints what
//! LAMMPS does differently; with `--run`, runs `lmp` there (on N MPI ranks with `--np`), which
//! writes `history.csv` and `final.csv`.

use soilbag::cli::{fail, Args};
use soilbag::export::lammps::{deck_from_model, run_lmp};
use soilbag::export::scenes::{scene, SCENES};

fn main() {
    let usage = format!("export_lammps [--scene {}] [--out DIR] [--run] [--np N]", SCENES.join("|"));
    if std::env::args().any(|a| a == "--help" || a == "-h") {
        println!("usage: {usage}\n\nWrites DIR/data.NAME and DIR/in.NAME (default DIR: out/lammps/NAME); --run runs lmp there.");
        return;
    }
    let args = Args::from_env(&["scene", "out", "np"], &["run"], &usage);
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
