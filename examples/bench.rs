//! Throughput of the engines on standard scenes.
//!
//! `cargo run --release --example bench -- [--engine reference|rapier|both] [--scenes 1000,5000,20000]
//!  [--packing FILE.csv] [--steps N] [--json]`

use std::time::Instant;

use soilbag::cli::{fail, Args};
use soilbag::model::{ContactParams, TimeStep, WallControl};
use soilbag::scenes::{dense_box, soil_model, SOIL, WALL};
use soilbag::{vec2, EngineKind, Model};

/// Peak resident memory of this process (MB), from /proc.
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

/// Disks from a CSV with header `x,y,r` (m), compressed between four walls at their bounding
/// box: top and bottom moving in at 0.05 m/s each, kn = ks = 1e8, mu = 0.2, density 2160,
/// dt = 1e-6 s, no damping.
fn packing_scene(path: &str) -> Model {
    let mut rdr = csv::Reader::from_path(path).unwrap_or_else(|e| fail(&format!("--packing {path}: {e}")));
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    m.pairs.set(SOIL, WALL, ContactParams::linear(1e8, 1e8, 0.2));
    let (mut lo, mut hi) = (vec2(f64::MAX, f64::MAX), vec2(f64::MIN, f64::MIN));
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec.unwrap_or_else(|e| fail(&format!("--packing {path}: row {}: {e}", k + 2)));
        let num = |c: usize| -> f64 {
            rec.get(c)
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or_else(|| fail(&format!("--packing {path}: row {}: column {c} is not a number", k + 2)))
        };
        let (x, y, r) = (num(0), num(1), num(2));
        m.add_disk(vec2(x, y), r, SOIL);
        lo = vec2(lo.x.min(x - r), lo.y.min(y - r));
        hi = vec2(hi.x.max(x + r), hi.y.max(y + r));
    }
    let ext = 0.1 * (hi - lo).max();
    let w = m.add_box_walls(lo.x, hi.x, lo.y, hi.y, ext, WALL).unwrap_or_else(|e| fail(&e.to_string()));
    m.walls[w[0]].control = WallControl::Velocity(vec2(0.0, 0.05));
    m.walls[w[1]].control = WallControl::Velocity(vec2(0.0, -0.05));
    m.settings.time_step = TimeStep::Fixed(1e-6);
    m
}

fn main() {
    let args = Args::from_env(
        &["engine", "scenes", "packing", "steps", "threads"],
        &["json"],
        "bench [--engine reference|rapier|both] [--scenes 1000,5000] [--packing FILE.csv] [--steps N] [--json]",
    );
    let engines = match args.get("engine").unwrap_or("both") {
        "both" => vec![EngineKind::Reference, EngineKind::Rapier],
        s => vec![EngineKind::parse(s).unwrap_or_else(|e| fail(&e.to_string()))],
    };
    let steps: u64 =
        args.get("steps").map(|s| s.parse().unwrap_or_else(|_| fail("--steps takes a whole number"))).unwrap_or(1000);
    let mut scenes: Vec<(String, Model)> = Vec::new();
    if let Some(p) = args.get("packing") {
        scenes.push((format!("packing:{p}"), packing_scene(p)));
    } else {
        let sizes = args.get("scenes").unwrap_or("1000,5000,20000");
        for s in sizes.split(',') {
            let n: usize = s.trim().parse().unwrap_or_else(|_| fail(&format!("--scenes: '{s}' is not a count")));
            let (mut m, _) = dense_box(n, 1).unwrap_or_else(|e| fail(&e.to_string()));
            m.walls[1].control = WallControl::Velocity(vec2(0.0, -0.01));
            scenes.push((format!("dense_box_{n}"), m));
        }
    }
    let json = args.flag("json");
    if !json {
        println!(
            "{:<18} {:<10} {:>9} {:>8} {:>16} {:>12} {:>10} {:>10}",
            "scene", "engine", "particles", "steps", "particle-steps/s", "us/step", "contacts/p", "peak MB"
        );
    }
    for (name, model) in &scenes {
        for &kind in &engines {
            let mut e = kind.build(model).unwrap_or_else(|e| fail(&e.to_string()));
            e.run(100).unwrap_or_else(|e| fail(&e.to_string()));
            let t = Instant::now();
            e.run(steps).unwrap_or_else(|e| fail(&e.to_string()));
            let secs = t.elapsed().as_secs_f64();
            let w = e.world();
            let n = w.particles.len();
            let pss = n as f64 * steps as f64 / secs;
            let us = secs / steps as f64 * 1e6;
            let cpp = (w.contacts.len() + w.wall_contacts.len()) as f64 / n as f64;
            let rss = peak_rss_mb();
            if json {
                println!(
                    "{{\"scene\":\"{name}\",\"engine\":\"{}\",\"threads\":1,\"particles\":{n},\"steps\":{steps},\"particle_steps_per_s\":{pss:.4e},\"us_per_step\":{us:.3},\"contacts_per_particle\":{cpp:.3},\"peak_rss_mb\":{rss:.1}}}",
                    kind.name()
                );
            } else {
                println!(
                    "{name:<18} {:<10} {n:>9} {steps:>8} {pss:>16.3e} {us:>12.1} {cpp:>10.2} {rss:>10.1}",
                    kind.name()
                );
            }
            if name.starts_with("packing") {
                let s: Vec<String> = (0..w.walls.len())
                    .map(|k| format!("{} {:.1} kPa", w.walls[k].name, w.wall_stress(k) / 1e3))
                    .collect();
                println!("  wall stresses at the end: {}", s.join(", "));
            }
        }
    }
}
