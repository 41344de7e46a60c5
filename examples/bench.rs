//! Throughput of the engines on standard scenes.
//!
//! `cargo run --release --example bench -- [--engine reference|rapier|both] [--threads K]
//!  [--scenes 1000,5000,20000,100000,soil,soilbag] [--packing FILE.csv] [--steps N] [--json]
//!  [--cache DIR]`
//!
//! Scenes: a number is a dense box of that many soil disks (top wall moving in at
//! 0.01 m/s); `soil` is the paper's soil biaxial specimen (packed, then loaded as in the
//! test: ends at the strain rate 0.1 /s, sides on the 50 kPa servo); `soilbag` the paper's
//! soilbag specimen at 50 kPa, loaded the same way. Building the paper specimens packs them
//! first (tens of seconds); only the steps are timed. `--threads` is for the reference
//! engine (the Rapier engine runs on one). Timings are wall-clock: on a shared machine,
//! read them with its load in mind. With `--cache DIR`, each built scene is kept in
//! `DIR/<scene>.json` and read from there next time (the model round-trips exactly), so that
//! a run under callgrind need not pack the specimen: instructions per particle-step are the
//! difference of two runs with N and 2N steps over N times the particles. `--digest` prints,
//! after each run, a hash of the disks' state and forces, to tell whether a change of the
//! code changed any bit of the results.

use std::time::Instant;

use soilbag::cli::{fail, Args};
use soilbag::engine::Engine;
use soilbag::lab::soil_biaxial::Loading;
use soilbag::lab::soilbag::{build_soilbag, SoilbagConfig};
use soilbag::lab::specimen::{pack, SpecimenConfig};
use soilbag::model::{BoxWalls, ContactParams, Servo, TimeStep, WallControl};
use soilbag::scenes::{dense_box, soil_model, SOIL, WALL};
use soilbag::{vec2, EngineKind, Model, ReferenceEngine};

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

/// Resets the peak resident memory to the current one (Linux `clear_refs` 5), so that each
/// scene's peak is its own.
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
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
    m.walls[w.bottom].control = WallControl::Velocity(vec2(0.0, 0.05));
    m.walls[w.top].control = WallControl::Velocity(vec2(0.0, -0.05));
    m.settings.time_step = TimeStep::Fixed(1e-6);
    m
}

/// Loads a specimen as the biaxial tests do: ends moving in at the standard strain rate,
/// sides on the servo at 50 kPa (`servo_stiffness`: the soilbag test's gain override).
fn load_biaxial(m: &mut Model, walls: BoxWalls, servo_stiffness_per_length: Option<f64>) {
    let BoxWalls { bottom, top, left, right } = walls;
    let l = Loading::standard();
    m.settings.local_damping = l.local_damping;
    let h = m.walls[top].a.y - m.walls[bottom].a.y;
    let v = 0.5 * l.strain_rate * h;
    m.walls[top].control = WallControl::Velocity(vec2(0.0, -v));
    m.walls[bottom].control = WallControl::Velocity(vec2(0.0, v));
    for w in [left, right] {
        let mut s = Servo::new(50e3, l.servo_alpha, l.servo_max_speed);
        s.stiffness_per_length = servo_stiffness_per_length;
        m.walls[w].control = WallControl::Servo(s);
    }
}

/// The paper's soil biaxial specimen, loaded.
fn soil_scene() -> Model {
    let specimen = pack(&SpecimenConfig::paper()).unwrap_or_else(|e| fail(&e.to_string()));
    let mut m = specimen.model;
    load_biaxial(&mut m, specimen.walls, None);
    m
}

/// The paper's soilbag specimen at 50 kPa, loaded.
fn soilbag_scene() -> Model {
    let cfg = SoilbagConfig::paper(EngineKind::Reference);
    let built = build_soilbag(&cfg, 50e3).unwrap_or_else(|e| fail(&e.to_string()));
    let mut m = built.model;
    load_biaxial(&mut m, built.walls, Some(cfg.soil.wall.kn / built.mean_diameter));
    m
}

fn build(kind: EngineKind, model: &Model, threads: usize) -> Box<dyn Engine> {
    let e: soilbag::Result<Box<dyn Engine>> = match kind {
        EngineKind::Reference => ReferenceEngine::with_threads(model, threads).map(|e| Box::new(e) as Box<dyn Engine>),
        EngineKind::Rapier => kind.build(model),
    };
    e.unwrap_or_else(|e| fail(&e.to_string()))
}

fn main() {
    let args = Args::from_env(
        &["engine", "scenes", "packing", "steps", "threads", "cache"],
        &["json", "digest"],
        "bench [--engine reference|rapier|both] [--threads K] [--scenes 1000,5000,20000,100000,soil,soilbag] \
         [--packing FILE.csv] [--steps N] [--json] [--cache DIR] [--digest]",
    );
    let engines = match args.get("engine").unwrap_or("both") {
        "both" => vec![EngineKind::Reference, EngineKind::Rapier],
        s => vec![EngineKind::parse(s).unwrap_or_else(|e| fail(&e.to_string()))],
    };
    let steps: u64 =
        args.get("steps").map(|s| s.parse().unwrap_or_else(|_| fail("--steps takes a whole number"))).unwrap_or(1000);
    let threads: usize = args
        .get("threads")
        .map(|s| s.parse().ok().filter(|&k| k >= 1).unwrap_or_else(|| fail("--threads takes a whole number >= 1")))
        .unwrap_or(1);
    // Built one at a time, so each scene's peak memory is its own.
    let scenes: Vec<String> = match args.get("packing") {
        Some(p) => vec![format!("packing:{p}")],
        None => args
            .get("scenes")
            .unwrap_or("1000,5000,20000,100000,soil,soilbag")
            .split(',')
            .map(|s| s.trim().to_string())
            .collect(),
    };
    let build_scene = |s: &str| -> (String, Model) {
        if let Some(p) = s.strip_prefix("packing:") {
            return (s.to_string(), packing_scene(p));
        }
        match s {
            "soil" => ("paper_soil".into(), soil_scene()),
            "soilbag" => ("paper_soilbag".into(), soilbag_scene()),
            _ => {
                let n: usize = s
                    .parse()
                    .unwrap_or_else(|_| fail(&format!("--scenes: '{s}' is neither a count nor one of soil, soilbag")));
                let (mut m, _) = dense_box(n, 1).unwrap_or_else(|e| fail(&e.to_string()));
                m.walls[1].control = WallControl::Velocity(vec2(0.0, -0.01));
                (format!("dense_box_{n}"), m)
            }
        }
    };
    let cache = args.get("cache").map(std::path::PathBuf::from);
    let build_scene = |s: &str| -> (String, Model) {
        let Some(dir) = &cache else { return build_scene(s) };
        let file = dir.join(format!("{}.json", s.replace(['/', ':', '.'], "_")));
        if let Ok(text) = std::fs::read_to_string(&file) {
            if let Ok((name, m)) = serde_json::from_str::<(String, Model)>(&text) {
                return (name, m);
            }
        }
        let built = build_scene(s);
        let _ = std::fs::create_dir_all(dir);
        let text = serde_json::to_string(&built).unwrap_or_else(|e| fail(&format!("--cache: {e}")));
        std::fs::write(&file, text).unwrap_or_else(|e| fail(&format!("--cache {}: {e}", file.display())));
        built
    };
    let json = args.flag("json");
    if !json {
        println!(
            "{:<18} {:<10} {:>7} {:>9} {:>8} {:>16} {:>12} {:>10} {:>10}",
            "scene", "engine", "threads", "particles", "steps", "particle-steps/s", "us/step", "contacts/p", "peak MB"
        );
    }
    for scene in &scenes {
        let (name, model) = build_scene(scene);
        let model = &model;
        for &kind in &engines {
            reset_peak_rss();
            let k = if kind == EngineKind::Reference { threads } else { 1 };
            let mut e = build(kind, model, k);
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
            if args.flag("digest") {
                let p = &w.particles;
                let mut h: u64 = 0xcbf2_9ce4_8422_2325;
                let mut eat = |x: f64| {
                    h ^= x.to_bits();
                    h = h.wrapping_mul(0x0100_0000_01b3);
                };
                for i in 0..n {
                    for x in [p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.omega[i], p.rot[i]] {
                        eat(x);
                    }
                    for x in [w.force[i].x, w.force[i].y, w.torque[i]] {
                        eat(x);
                    }
                }
                eprintln!("digest {name} {}: {h:016x}", kind.name());
            }
            // A packing's wall stresses at the end (kPa), as the issue asks.
            let stresses: Vec<(String, f64)> = if name.starts_with("packing") {
                (0..w.walls.len()).map(|k| (w.walls[k].name.clone(), w.wall_stress(k) / 1e3)).collect()
            } else {
                Vec::new()
            };
            if json {
                let extra: String = if stresses.is_empty() {
                    String::new()
                } else {
                    let kv: Vec<String> = stresses.iter().map(|(n, s)| format!("\"{n}\":{s:.4e}")).collect();
                    format!(",\"wall_stress_kpa\":{{{}}}", kv.join(","))
                };
                println!(
                    "{{\"scene\":\"{name}\",\"engine\":\"{}\",\"threads\":{k},\"particles\":{n},\"steps\":{steps},\"particle_steps_per_s\":{pss:.4e},\"us_per_step\":{us:.3},\"contacts_per_particle\":{cpp:.3},\"peak_rss_mb\":{rss:.1}{extra}}}",
                    kind.name()
                );
            } else {
                println!(
                    "{name:<18} {:<10} {k:>7} {n:>9} {steps:>8} {pss:>16.3e} {us:>12.1} {cpp:>10.2} {rss:>10.1}",
                    kind.name()
                );
                if !stresses.is_empty() {
                    let s: Vec<String> = stresses.iter().map(|(n, s)| format!("{n} {s:.2} kPa")).collect();
                    println!("  wall stresses at the end: {}", s.join(", "));
                }
            }
        }
    }
}
