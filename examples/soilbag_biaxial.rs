//! The main job: biaxial compression of the paper's soilbag (§4, Figs. 8-10), its strength
//! at bag breakage beside the Matsuoka-Liu theory, and the same soil without a bag.
//!
//! `cargo run --release --example soilbag_biaxial -- [--engine rapier|reference|both]
//!  [--confining 25,50,75,100] [--preset paper|quick] [--out DIR] [--soil-summary FILE]
//!  [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]`

use soilbag::cli::{fail, Args};
use soilbag::lab::context::RunContext;
use soilbag::lab::soil_biaxial::BiaxialSummary;
use soilbag::lab::soilbag::{run_soilbag_with_contrast, SoilPhi, SoilbagConfig};
use soilbag::render::observers::PictureOptions;
use soilbag::EngineKind;

const USAGE: &str = "soilbag_biaxial [--engine rapier|reference|both] [--confining 25,50,75,100] \
                     [--preset paper|quick] [--out DIR] [--soil-summary FILE] \
                     [--vtk DIR] [--vtk-every N] [--animate FILE.gif] [--animate-every N] [--snapshots DIR]";

/// The paper campaign's soil test, whose friction angles the paper preset's theory lines take.
const COMMITTED_SOIL_SUMMARY: &str = "validation/paper/soil_biaxial/reference/summary.json";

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
    // The soil test's friction angles per pressure, for the theory lines (b)-(d): the file
    // given, or the paper campaign's committed soil test for the paper preset.
    let soil_summary = args.get("soil-summary").map(std::path::PathBuf::from).or_else(|| {
        let committed = std::path::Path::new(COMMITTED_SOIL_SUMMARY);
        (preset == "paper" && committed.exists()).then(|| committed.to_path_buf())
    });
    let soil = soil_summary.as_ref().map(|path| {
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| fail(&format!("--soil-summary {}: {e}", path.display())));
        let s: BiaxialSummary = serde_json::from_str(&text)
            .unwrap_or_else(|e| fail(&format!("--soil-summary {}: not a soil test summary: {e}", path.display())));
        eprintln!("soil friction angles from {} (phi = {:.2} deg over all pressures)", path.display(), s.phi_deg);
        s
    });
    let out_root = std::path::PathBuf::from(args.get("out").unwrap_or("out/soilbag_biaxial"));
    let several = engines.len() > 1;
    for engine in engines {
        let mut cfg = if preset == "paper" { SoilbagConfig::paper(engine) } else { SoilbagConfig::quick(engine) };
        cfg.confining_kpa = confining.clone();
        if let Some(s) = &soil {
            cfg.soil_phi = SoilPhi::from_biaxial(s);
        }
        let mut ctx = RunContext::default();
        let pics = if several { pictures.tagged(engine.name()) } else { pictures.clone() }.attach(&mut ctx.observers);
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
        let extra = soil.as_ref().map(|s| (s.phi_deg, "measured"));
        let (bagged, nobag) =
            run_soilbag_with_contrast(&cfg, &ctx, &out, extra).unwrap_or_else(|e| fail(&e.to_string()));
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
            "{:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9}",
            "s2 target", "s2", "s1", "s1 peak", "(a)", "(b)", "(c)", "(d)", "strain", "B x H", "mean T", "no bag s1"
        );
        for (k, c) in bagged.curves.iter().enumerate() {
            println!(
                "{:>9} {:>9.2} {:>9.2} {:>8.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>8.4} {:>8} {:>9.1} {:>9.2}{}",
                c.confining_kpa,
                c.sigma2_at_break_kpa,
                c.sigma1_at_break_kpa,
                c.sigma1_peak_kpa,
                s.theory_sigma1_at_measured_sigma2_kpa[k],
                s.theory_soil_phi_kpa[k],
                s.theory_failure_geometry_kpa[k],
                s.theory_measured_tension_kpa[k],
                c.axial_strain_at_break,
                format!("{:.3}x{:.3}", c.at_break.bag_b_m, c.at_break.bag_h_m),
                c.at_break.mean_tension_n_per_m,
                nobag.curves[k].sigma1_peak_kpa,
                if c.broke { "" } else { "  (bag did not break)" }
            );
        }
        println!(
            "stresses in kPa, B and H in m, T in N/m; s1 and s2 averaged over {} of axial strain before the \
             first bond break; theory (a) paper phi, B x H as built; (b) soil test phi at that pressure ({}); \
             (c) as (b), B x H at the break; (d) as (c), the mean tension for T",
            cfg.strength_window, s.phi_source
        );
        println!(
            "theory with phi = {} deg (Kp = {:.3}); wall time {:.1} s",
            s.phi_deg_used,
            s.kp,
            s.wall_seconds + nobag.wall_seconds
        );
    }
}
