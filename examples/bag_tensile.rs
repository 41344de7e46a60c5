//! The bag tensile test (paper Fig. 4).
//!
//! `cargo run --release --example bag_tensile -- [--engine reference|rapier]
//! [--preset paper|quick] [--out DIR] [--vtk DIR] [--vtk-every N] [--animate FILE.gif]
//! [--animate-every N] [--snapshots DIR]`

use soilbag::cli::Args;
use soilbag::lab::bag_tensile::{run_tensile, write_tensile_outputs, TensileConfig};
use soilbag::lab::context::RunContext;
use soilbag::render::observers::PictureOptions;
use soilbag::EngineKind;

const USAGE: &str = "bag_tensile [--engine reference|rapier] [--preset paper|quick] [--out DIR] \
                     [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]";

fn main() {
    let args = Args::from_env(&[["engine", "preset", "out"].as_slice(), &PictureOptions::KEYS].concat(), &[], USAGE);
    let engine = args.engine(EngineKind::Reference);
    let preset = args.preset(&["paper", "quick"]).to_string();
    let out = args.get("out").unwrap_or("out/bag_tensile").to_string();
    let mut cfg = if preset == "paper" { TensileConfig::paper() } else { TensileConfig::quick() };
    cfg.engine = engine;
    let mut ctx = RunContext::default();
    let pictures = PictureOptions::from_args(&args).attach(&mut ctx.observers);
    let r = run_tensile(&cfg, &ctx).and_then(|r| pictures.finish().map(|_| r)).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    if let Err(e) = write_tensile_outputs(&r, &out) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    println!("bag tensile test, {} engine, preset {preset}", engine.name());
    println!("  strip: {} disks, spacing {:.3e} m, length {:.4} m", r.disks, r.spacing, r.initial_length);
    println!(
        "  pull {:.2e} m/s per end; wave crosses the strip {:.0} times per unit strain; dt = {:.3e} s, {} steps",
        cfg.pull_speed, r.wave_crossings_per_unit_strain, r.dt, r.steps
    );
    println!(
        "  stiffness {:.3} N/m (analytic {:.3} N/m, {:+.3e} relative), R^2 = {:.8}",
        r.stiffness,
        r.analytic_stiffness,
        (r.stiffness - r.analytic_stiffness) / r.analytic_stiffness,
        r.linearity_r2
    );
    println!(
        "  strength {:.3} N/m at strain {:.5}; {} bond(s) broken; premature: {}",
        r.strength, r.strain_at_break, r.bonds_broken, r.premature_break
    );
    println!("  reaction vs bond force: max mismatch {:.2e} of the strength", r.max_reaction_bond_mismatch);
    println!("  wall time {:.2} s; outputs in {out}", r.wall_seconds);
}
