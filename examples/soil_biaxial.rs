//! The soil biaxial test of the paper (§2.1, Figs. 1-3).
//!
//! `cargo run --release --example soil_biaxial -- [--engine reference|rapier] [--preset paper|quick] [--out DIR]
//!  [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]`

use soilbag::cli::Args;
use soilbag::lab::context::RunContext;
use soilbag::lab::soil_biaxial::{run_biaxial, write_biaxial_outputs, BiaxialConfig};
use soilbag::render::observers::PictureOptions;
use soilbag::EngineKind;

fn main() {
    let args = Args::from_env(
        &[["engine", "preset", "out"].as_slice(), &PictureOptions::KEYS].concat(),
        &[],
        &format!(
            "soil_biaxial [--engine reference|rapier] [--preset paper|quick] [--out DIR] {}",
            PictureOptions::USAGE
        ),
    );
    let engine = args.engine(EngineKind::Reference);
    let cfg = match args.preset(&["paper", "quick"]) {
        "paper" => BiaxialConfig::paper(engine),
        _ => BiaxialConfig::quick(engine),
    };
    let mut ctx = RunContext::default();
    let pictures = PictureOptions::from_args(&args).attach(&mut ctx.observers);
    let out = std::path::PathBuf::from(args.get("out").unwrap_or("out/soil_biaxial"));
    eprintln!(
        "soil biaxial test, {} preset, {} engine, pressures {:?} kPa -> {}",
        cfg.preset,
        engine.name(),
        cfg.confining_kpa,
        out.display()
    );
    let result = run_biaxial(&cfg, &ctx, Some(&out))
        .and_then(|r| pictures.finish().map(|_| r))
        .and_then(|r| write_biaxial_outputs(&r, &out).map(|_| r));
    match result {
        Ok(r) => {
            println!("{} disks, porosity {:.4}, dt {:.3e} s", r.n_particles, r.porosity, r.dt);
            println!("{:>8} {:>10} {:>10} {:>10} {:>9}", "p (kPa)", "peak t", "final t", "final s", "I");
            for c in &r.curves {
                println!(
                    "{:>8} {:>10.2} {:>10.2} {:>10.2} {:>9.1e}",
                    c.confining_kpa, c.peak_deviator_kpa, c.final_deviator_kpa, c.final_mean_kpa, c.inertial_number
                );
            }
            println!(
                "sin(phi) = {:.4} (paper 0.273), phi = {:.2} deg (paper 15.84), R2 = {:.4}",
                r.sin_phi, r.phi_deg, r.fit_r2
            );
            println!("wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        }
        Err(e) => soilbag::cli::fail(&e.to_string()),
    }
}
