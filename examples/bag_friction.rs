//! The interface friction test of two bag layers (paper Figs. 5-6).
//!
//! `cargo run --release --example bag_friction -- [--engine reference|rapier]
//! [--preset paper|quick] [--out DIR] [--vtk DIR] [--vtk-every N] [--animate FILE.gif]
//! [--animate-every N] [--snapshots DIR]`

use soilbag::cli::Args;
use soilbag::lab::bag_friction::{run_friction, write_friction_outputs, FrictionConfig};
use soilbag::lab::context::RunContext;
use soilbag::render::observers::PictureOptions;
use soilbag::EngineKind;

const USAGE: &str = "bag_friction [--engine reference|rapier] [--preset paper|quick] [--out DIR] \
                     [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]";

fn main() {
    let args = Args::from_env(&[["engine", "preset", "out"].as_slice(), &PictureOptions::KEYS].concat(), &[], USAGE);
    let engine = args.engine(EngineKind::Reference);
    let preset = args.preset(&["paper", "quick"]).to_string();
    let out = args.get("out").unwrap_or("out/bag_friction").to_string();
    let mut cfg = if preset == "paper" { FrictionConfig::paper() } else { FrictionConfig::quick() };
    cfg.engine = engine;
    let mut ctx = RunContext::default();
    let pictures = PictureOptions::from_args(&args).attach(&mut ctx.observers);
    let r = run_friction(&cfg, &ctx).and_then(|r| pictures.finish().map(|_| r)).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    if let Err(e) = write_friction_outputs(&r, &out) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    println!("bag interface friction, {} engine, preset {preset} (forces in N per metre of thickness)", engine.name());
    for s in &r.series {
        println!("  {:?}:", s.bag);
        for (f, p) in s.fn_n.iter().zip(&s.fs_peak_n) {
            println!("    Fn = {f:6.2} N/m  peak Fs = {p:8.4} N/m  Fs/Fn = {:.4}", p / f);
        }
        println!(
            "    mu_eff = {:.4} (through origin, R^2 = {:.5}); free line: Fs = {:.4} + {:.4} Fn (R^2 = {:.5})",
            s.mu_eff, s.r2, s.line_intercept, s.line_slope, s.line_r2
        );
    }
    let broken: usize = r.runs.iter().map(|x| x.bonds_broken).sum();
    let on = r.runs.iter().all(|x| x.upper_stayed_on_lower);
    println!("  bonds broken: {broken}; upper strip stayed on the lower one: {on}");
    println!("  wall time {:.1} s; outputs in {out}", r.wall_seconds);
}
