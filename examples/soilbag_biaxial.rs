//! The main job: biaxial compression of the paper's soilbag (§4, Figs. 8-10), its strength
//! at bag breakage beside the Matsuoka-Liu theory, and the same soil without a bag.
//!
//! `cargo run --release --example soilbag_biaxial -- [--engine rapier|reference|both]
//!  [--confining 25,50,75,100] [--preset paper|quick] [--out DIR] [--soil-summary FILE]
//!  [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]`

use soilbag::cli::{fail, Args};
use soilbag::lab::soilbag::{run_soilbag_with_contrast, SoilbagConfig};
use soilbag::render::observers::PictureOptions;
use soilbag::EngineKind;

const USAGE: &str = "soilbag_biaxial [--engine rapier|reference|both] [--confining 25,50,75,100] \
                     [--preset paper|quick] [--out DIR] [--soil-summary FILE] \
                     [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]";

fn main() {
    let keys = [["engine", "confining", "preset", "out", "soil-summary"].as_slice(), &PictureOptions::KEYS].concat();
    let args = Args::from_env(&keys, &[], USAGE);
    let pictures = PictureOptions::from_args(&args);
    let engines = match args.get("engine").unwrap_or("rapier") {
        "both" => vec![EngineKind::Reference, EngineKind::Rapier],
        s => vec![EngineKind::parse(s).unwrap_or_else(|e| fail(&format!("{e} (or both)")))],
    };
    let preset = args.preset(&["paper", "quick"]).to_string();
    let confining: Vec<f64> = match args.get("confining") {
        None => vec![50.0],
        Some(s) => s
            .split(',')
            .map(|x| {
                x.trim().parse::<f64>().unwrap_or_else(|_| fail(&format!("--confining: '{x}' is not a number (kPa)")))
            })
            .collect(),
    };
    let measured_phi = args.get("soil-summary").map(|path| {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(&format!("--soil-summary {path}: {e}")));
        let v: serde_json::Value =
            serde_json::from_str(&text).unwrap_or_else(|e| fail(&format!("--soil-summary {path}: {e}")));
        v.get("phi_deg")
            .and_then(|p| p.as_f64())
            .unwrap_or_else(|| fail(&format!("--soil-summary {path}: no number 'phi_deg'")))
    });
    let out_root = std::path::PathBuf::from(args.get("out").unwrap_or("out/soilbag_biaxial"));
    let several = engines.len() > 1;
    for engine in engines {
        let mut cfg = if preset == "paper" { SoilbagConfig::paper(engine) } else { SoilbagConfig::quick(engine) };
        cfg.confining_kpa = confining.clone();
        let pics = if several { pictures.tagged(engine.name()) } else { pictures.clone() }.attach(&mut cfg.observers);
        let out = out_root.join(engine.name());
        eprintln!(
            "soilbag biaxial test: {} preset, {} engine, B = {} m, H = {} m, sigma2 = {:?} kPa; outputs in {}",
            cfg.preset,
            engine.name(),
            cfg.bag_b,
            cfg.bag_h,
            cfg.confining_kpa,
            out.display()
        );
        let extra = measured_phi.map(|p| (p, "measured"));
        let (bagged, nobag) = run_soilbag_with_contrast(&cfg, &out, extra).unwrap_or_else(|e| fail(&e.to_string()));
        pics.finish().unwrap_or_else(|e| fail(&e.to_string()));
        let s = bagged.summary();
        println!(
            "\n{} engine, {} preset: {} soil disks, {} bag disks, dt = {:.3e} s{}",
            engine.name(),
            cfg.preset,
            s.n_soil_particles,
            s.n_bag_particles,
            s.dt,
            if s.density_scaling { " (bag density scaled)" } else { "" }
        );
        println!(
            "{:>9} {:>10} {:>13} {:>12} {:>12} {:>12} {:>12} {:>11}",
            "s2 target", "s2 (kPa)", "s1 peak", "theory", "at meas. s2", "break strain", "no bag s1", "max T (N/m)"
        );
        for (k, c) in bagged.curves.iter().enumerate() {
            let peak_nobag = nobag.curves[k].records.iter().map(|r| r.sigma1_kpa).fold(0.0, f64::max);
            println!(
                "{:>9} {:>10.2} {:>13.2} {:>12.2} {:>12.2} {:>12.4} {:>12.2} {:>11.1}{}",
                c.confining_kpa,
                c.sigma2_at_break_kpa,
                c.sigma1_at_break_kpa,
                s.theory_sigma1_kpa[k],
                s.theory_sigma1_at_measured_sigma2_kpa[k],
                c.axial_strain_at_break,
                peak_nobag,
                c.max_tension_n_per_m,
                if c.broke { "" } else { "  (bag did not break)" }
            );
        }
        println!("stresses in kPa; s1 peak is the strength (the peak that comes with the bag's breakage)");
        println!(
            "theory with phi = {} deg (Kp = {:.3}); wall time {:.1} s",
            s.phi_deg_used,
            s.kp,
            s.wall_seconds + nobag.wall_seconds
        );
    }
}
