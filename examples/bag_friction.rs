//! The interface friction test of two bag layers (paper Figs. 5-6).
//!
//! `cargo run --release --example bag_friction -- [--engine reference|rapier]
//! [--preset paper|quick] [--out DIR]`

use soilbag::lab::bag_friction::{run_friction, write_friction_outputs, FrictionConfig};
use soilbag::EngineKind;

const USAGE: &str = "usage: bag_friction [--engine reference|rapier] [--preset paper|quick] [--out DIR]";

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}\n{USAGE}");
    std::process::exit(2)
}

fn main() {
    let (mut engine, mut preset, mut out) =
        (EngineKind::Reference, "paper".to_string(), "out/bag_friction".to_string());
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
        "paper" => FrictionConfig::paper(),
        "quick" => FrictionConfig::quick(),
        p => fail(&format!("unknown preset '{p}' (paper or quick)")),
    };
    cfg.engine = engine;
    let r = run_friction(&cfg).unwrap_or_else(|e| {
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
