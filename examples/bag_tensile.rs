//! The bag tensile test (paper Fig. 4).
//!
//! `cargo run --release --example bag_tensile -- [--engine reference|rapier]
//! [--preset paper|quick] [--out DIR]`

use soilbag::lab::bag_tensile::{run_tensile, write_tensile_outputs, TensileConfig};
use soilbag::EngineKind;

const USAGE: &str = "usage: bag_tensile [--engine reference|rapier] [--preset paper|quick] [--out DIR]";

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}\n{USAGE}");
    std::process::exit(2)
}

fn main() {
    let (mut engine, mut preset, mut out) = (EngineKind::Reference, "paper".to_string(), "out/bag_tensile".to_string());
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().unwrap_or_else(|| fail(&format!("{a} needs a value")));
        match a.as_str() {
            "--engine" => engine = EngineKind::parse(&value()).unwrap_or_else(|e| fail(&e.to_string())),
            "--preset" => preset = value(),
            "--out" => out = value(),
            "-h" | "--help" => {
                println!("{USAGE}");
                return;
            }
            _ => fail(&format!("unknown argument '{a}'")),
        }
    }
    let mut cfg = match preset.as_str() {
        "paper" => TensileConfig::paper(),
        "quick" => TensileConfig::quick(),
        p => fail(&format!("unknown preset '{p}' (paper or quick)")),
    };
    cfg.engine = engine;
    let r = run_tensile(&cfg).unwrap_or_else(|e| {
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
