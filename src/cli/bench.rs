//! `bench`: throughput and memory of the engines on standard scenes, as a table or as JSON
//! lines.
//!
//! Scenes: a number is a dense box of that many soil disks (top wall moving in at
//! 0.01 m/s); `soil` is the paper's soil biaxial specimen (packed, then loaded as in the
//! test: ends at the strain rate 0.1 /s, sides on the 50 kPa servo); `soilbag` the paper's
//! soilbag specimen at 50 kPa, loaded the same way. Building the paper specimens packs them
//! first (tens of seconds); only the steps are timed. `--packing` steps disks read from a
//! CSV, `--checkpoint` the world a run saved (the step of a real run where it stood).
//! Timings are wall-clock: on a shared machine, read them with its load in mind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use serde::Serialize;

use super::options::{parse_count, Engines};
use super::{CliError, CliResult, Runnable};
use crate::engine::Engine;
use crate::lab::compression::Loading;
use crate::lab::plan::{peak_memory_mb, reset_peak_memory};
use crate::lab::soilbag::{build_soilbag, SoilbagConfig};
use crate::lab::specimen::{pack, SpecimenConfig};
use crate::model::{BoxWalls, ContactParams, Servo, TimeStep, WallControl};
use crate::packing::{first_overlap, read_packing};
use crate::scenes::{dense_box, soil_model, SOIL, WALL};
use crate::{vec2, EngineKind, Model, ReferenceEngine};

/// Throughput and memory of the engines on standard scenes.
#[derive(Debug, Parser)]
#[command(after_help = "Instructions per particle-step (callgrind) do not move with the machine's load: \
                        run twice with --cache DIR and N and 2N steps, and divide the difference by N \
                        times the particles.")]
pub struct BenchArgs {
    /// The engines.
    #[arg(long, value_enum, default_value = "both")]
    pub engine: Engines,
    /// Threads of the reference engine (the Rapier engine runs on one).
    #[arg(long, value_name = "K", default_value = "1", value_parser = parse_count, allow_negative_numbers = true)]
    pub threads: usize,
    /// Scenes, comma-separated: a number of disks in a dense box, `soil` or `soilbag`.
    #[arg(long, value_delimiter = ',', default_value = "1000,5000,20000,100000,soil,soilbag")]
    pub scenes: Vec<String>,
    /// Instead of the scenes: disks from a CSV with columns x, y, r (m; any order, other
    /// columns ignored), compressed between four walls at their bounding box (top and bottom
    /// moving in at 0.05 m/s each, kn = ks = 1e8 N/m, mu = 0.2, density 2160 kg/m^3,
    /// dt = 1e-6 s, no damping); prints the end wall stresses.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "checkpoint")]
    pub packing: Option<PathBuf>,
    /// Instead of the scenes: the world a run saved in a checkpoint (`checkpoints/*.json` in
    /// its output folder), continued with its walls' controls and settings as saved: the
    /// step of a real run at that point (the run's own driver, e.g. the soilbag's slowing
    /// near the break, does not act).
    #[arg(long, value_name = "FILE.json")]
    pub checkpoint: Option<PathBuf>,
    /// Timed steps per scene and engine (after 100 untimed ones).
    #[arg(long, value_name = "N", default_value = "1000")]
    pub steps: u64,
    /// One JSON object per line instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Keep each built scene in DIR/<scene>.json and read it from there next time.
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    /// Print a hash of the disks' state and forces after each run (tells whether a change of
    /// the code changed any bit of the results).
    #[arg(long)]
    pub digest: bool,
    /// Also run each scene on LAMMPS (`lmp` on PATH, one rank, no `nice`): the same model as
    /// `export lammps` writes it, the same steps after the same 100, timed by LAMMPS's own
    /// loop time; prints its rate and ours over it. The decks go to DIR/<scene>/.
    #[arg(long, value_name = "DIR", conflicts_with = "checkpoint")]
    pub lammps: Option<PathBuf>,
    /// Time each stage of the timed steps (neighbour list, slots, bonds, disk and wall
    /// contacts, integration, ...) and print where a step's time goes (each stage's end
    /// reads the clock, which the total includes).
    #[arg(long)]
    pub stages: bool,
}

/// LAMMPS's particle-steps per second on `model` for `steps` steps after 100, on one rank,
/// from the loop time of its log (the deck written to `dir`).
fn lammps_rate(model: &Model, steps: u64, dir: &Path) -> Result<f64, CliError> {
    use crate::export::lammps::{deck_from_world, LammpsOptions};
    let file = |e: std::io::Error| CliError::file(format!("--lammps {}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(file)?;
    let opts = LammpsOptions::new("bench", 100 + steps, 100 + steps);
    let mut deck = deck_from_world(&crate::World::new(model)?, &opts)?;
    // The 100 untimed steps ours takes too, then the timed ones: LAMMPS times each run.
    let run = format!("run {}", 100 + steps);
    if !deck.input.contains(&run) {
        return Err(CliError::input(format!("--lammps: the deck has no '{run}' line to split")));
    }
    deck.input = deck.input.replacen(&run, &format!("run 100\nrun {steps}"), 1);
    deck.write(dir)?;
    let status = std::process::Command::new("lmp")
        .args(["-nocite", "-log", "log.lammps", "-screen", "none", "-in", &deck.input_file()])
        .current_dir(dir)
        .status()
        .map_err(|e| CliError::file(format!("--lammps: could not start lmp: {e}")))?;
    if !status.success() {
        return Err(CliError::file(format!("--lammps: lmp failed ({status}); see {}/log.lammps", dir.display())));
    }
    let log = std::fs::read_to_string(dir.join("log.lammps")).map_err(file)?;
    // "Loop time of 1.234 on 1 procs for 1000 steps with 418 atoms": the last run's.
    let line = log.lines().rev().find(|l| l.starts_with("Loop time of"));
    let parsed = line.and_then(|l| {
        let w: Vec<&str> = l.split_whitespace().collect();
        Some((w.get(3)?.parse::<f64>().ok()?, w.get(8)?.parse::<f64>().ok()?, w.get(11)?.parse::<f64>().ok()?))
    });
    let (secs, n_steps, atoms) =
        parsed.ok_or_else(|| CliError::file(format!("--lammps: no loop time in {}/log.lammps", dir.display())))?;
    Ok(atoms * n_steps / secs)
}

/// One line of the bench, as `--json` prints it.
#[derive(Debug, Serialize)]
pub struct BenchLine {
    /// Scene name.
    pub scene: String,
    /// Engine name.
    pub engine: &'static str,
    /// Threads used.
    pub threads: usize,
    /// Disks.
    pub particles: usize,
    /// Timed steps.
    pub steps: u64,
    /// Particle-steps per second of wall time.
    pub particle_steps_per_s: f64,
    /// Microseconds of wall time per step.
    pub us_per_step: f64,
    /// Contacts (disk-disk and disk-wall) per disk at the end.
    pub contacts_per_particle: f64,
    /// Peak resident memory of the process during this scene (MB); absent where unknown.
    pub peak_rss_mb: Option<f64>,
    /// The wall stresses at the end (kPa), for a packing.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub wall_stress_kpa: BTreeMap<String, f64>,
}

/// The packing scene of `--packing`.
pub fn packing_scene(path: &Path) -> Result<Model, CliError> {
    let disks = read_packing(path)?;
    if let Some((i, j, overlap)) = first_overlap(&disks, crate::lab::specimen::PACKING_OVERLAP_TOLERANCE) {
        return Err(CliError::input(format!(
            "{}: disks on rows {} and {} overlap by {overlap:.3e} m; a packing should have its disks at most \
             touching (overlaps store energy that throws them apart)",
            path.display(),
            i + 2,
            j + 2
        )));
    }
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    m.pairs.set(SOIL, WALL, ContactParams::linear(1e8, 1e8, 0.2));
    let (mut lo, mut hi) = (vec2(f64::MAX, f64::MAX), vec2(f64::MIN, f64::MIN));
    for d in &disks {
        m.add_disk(vec2(d.x, d.y), d.r, SOIL);
        lo = vec2(lo.x.min(d.x - d.r), lo.y.min(d.y - d.r));
        hi = vec2(hi.x.max(d.x + d.r), hi.y.max(d.y + d.r));
    }
    let ext = 0.1 * (hi - lo).max();
    let w = m.add_box_walls(lo.x, hi.x, lo.y, hi.y, ext, WALL)?;
    m.walls[w.bottom].control = WallControl::Velocity(vec2(0.0, 0.05));
    m.walls[w.top].control = WallControl::Velocity(vec2(0.0, -0.05));
    m.settings.time_step = TimeStep::Fixed(1e-6);
    Ok(m)
}

/// Loads a specimen as the biaxial tests do: ends moving in at the standard strain rate,
/// sides on the servo at 50 kPa (`servo_stiffness_per_length`: the soilbag test's gain).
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

/// Builds the scene `s`: its name and model.
fn build_scene(s: &str) -> Result<(String, Model), CliError> {
    Ok(match s {
        "soil" => {
            let specimen = pack(&SpecimenConfig::paper())?;
            let mut m = specimen.model;
            load_biaxial(&mut m, specimen.walls, None);
            ("paper_soil".into(), m)
        }
        "soilbag" => {
            let cfg = SoilbagConfig::paper(EngineKind::Reference);
            let built = build_soilbag(&cfg, 50e3)?;
            let mut m = built.model;
            load_biaxial(&mut m, built.walls, Some(cfg.soil.wall.kn / built.mean_diameter));
            ("paper_soilbag".into(), m)
        }
        _ => {
            let n: usize = s.parse().ok().filter(|&n| n >= 2).ok_or_else(|| {
                CliError::input(format!("--scenes: '{s}': allowed a number of disks >= 2, soil or soilbag"))
            })?;
            let (mut m, _) = dense_box(n, 1)?;
            m.walls[1].control = WallControl::Velocity(vec2(0.0, -0.01));
            (format!("dense_box_{n}"), m)
        }
    })
}

/// `build_scene` through the `--cache` folder.
fn cached_scene(s: &str, cache: Option<&Path>) -> Result<(String, Model), CliError> {
    let Some(dir) = cache else { return build_scene(s) };
    let file = dir.join(format!("{}.json", s.replace(['/', ':', '.'], "_")));
    if let Ok(text) = std::fs::read_to_string(&file) {
        if let Ok(built) = serde_json::from_str::<(String, Model)>(&text) {
            return Ok(built);
        }
    }
    let built = build_scene(s)?;
    std::fs::create_dir_all(dir).map_err(|e| CliError::file(format!("--cache {}: {e}", dir.display())))?;
    let text = serde_json::to_string(&built).map_err(|e| CliError::file(format!("--cache: {e}")))?;
    std::fs::write(&file, text).map_err(|e| CliError::file(format!("--cache {}: {e}", file.display())))?;
    Ok(built)
}

/// What a bench line steps: a model built anew, or a saved world continued.
enum Source {
    Model(Box<Model>),
    World(Box<crate::World>),
}

fn build_engine(kind: EngineKind, source: &Source, threads: usize) -> crate::Result<Box<dyn Engine>> {
    Ok(match (kind, source) {
        (EngineKind::Reference, Source::Model(m)) => Box::new(ReferenceEngine::with_threads(m, threads)?),
        (EngineKind::Reference, Source::World(w)) => {
            Box::new(ReferenceEngine::from_world_with_threads(w.as_ref().clone(), threads)?)
        }
        (EngineKind::Rapier, Source::Model(m)) => kind.build(m)?,
        (EngineKind::Rapier, Source::World(w)) => kind.resume(w.as_ref().clone()),
    })
}

/// FNV-1a over the bits of every disk's state and force.
fn digest(w: &crate::World) -> u64 {
    let p = &w.particles;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        h ^= x.to_bits();
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    for i in 0..p.len() {
        for x in [p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.omega[i], p.rot[i]] {
            eat(x);
        }
        for x in [w.force[i].x, w.force[i].y, w.torque[i]] {
            eat(x);
        }
    }
    h
}

impl Runnable for BenchArgs {
    fn run(self) -> CliResult {
        if self.steps == 0 {
            return Err(CliError::input("--steps 0: allowed a whole number >= 1"));
        }
        let engines = self.engine.list();
        // Built one at a time, so each scene's peak memory is its own.
        let scenes: Vec<Option<&str>> = match (&self.packing, &self.checkpoint) {
            (None, None) => self.scenes.iter().map(|s| Some(s.trim())).collect(),
            _ => vec![None],
        };
        if !self.json {
            crate::outln!(
                "{:<18} {:<10} {:>7} {:>9} {:>8} {:>16} {:>12} {:>10} {:>10}",
                "scene",
                "engine",
                "threads",
                "particles",
                "steps",
                "particle-steps/s",
                "us/step",
                "contacts/p",
                "peak MB"
            );
        }
        for scene in scenes {
            let (name, source) = match (scene, &self.packing, &self.checkpoint) {
                (Some(s), _, _) => {
                    let (name, model) = cached_scene(s, self.cache.as_deref())?;
                    (name, Source::Model(Box::new(model)))
                }
                (None, Some(p), _) => (format!("packing:{}", p.display()), Source::Model(Box::new(packing_scene(p)?))),
                (None, None, Some(c)) => {
                    let name = c.file_stem().map_or("checkpoint".into(), |s| s.to_string_lossy().into_owned());
                    (name, Source::World(Box::new(crate::lab::checkpoint::read_world(c)?)))
                }
                (None, None, None) => unreachable!("a scene, a packing or a checkpoint"),
            };
            let mut rates = Vec::new();
            for &kind in &engines {
                reset_peak_memory();
                let k = if kind == EngineKind::Reference { self.threads } else { 1 };
                let mut e = build_engine(kind, &source, k)?;
                e.run(100)?;
                e.time_stages(self.stages);
                let t = Instant::now();
                e.run(self.steps)?;
                let secs = t.elapsed().as_secs_f64();
                if let Some(times) = e.stage_times() {
                    let total: f64 = times.per_step().iter().map(|s| s.1).sum();
                    for (stage, t) in times.per_step() {
                        crate::errln!("  {:<26} {:>9.1} us/step {:>5.1}%", stage, t * 1e6, 100.0 * t / total);
                    }
                }
                let w = e.world();
                let n = w.particles.len();
                rates.push((kind, n as f64 * self.steps as f64 / secs));
                if self.digest {
                    crate::errln!("digest {name} {}: {:016x}", kind.name(), digest(w));
                }
                let line = BenchLine {
                    scene: name.clone(),
                    engine: kind.name(),
                    threads: k,
                    particles: n,
                    steps: self.steps,
                    particle_steps_per_s: n as f64 * self.steps as f64 / secs,
                    us_per_step: secs / self.steps as f64 * 1e6,
                    contacts_per_particle: (w.contacts.len() + w.wall_contacts.len()) as f64 / n.max(1) as f64,
                    peak_rss_mb: peak_memory_mb(),
                    wall_stress_kpa: if self.packing.is_some() {
                        (0..w.walls.len()).map(|k| (w.walls[k].name.clone(), w.wall_stress(k) / 1e3)).collect()
                    } else {
                        BTreeMap::new()
                    },
                };
                print_line(&line, self.json)?;
            }
            if let (Some(dir), Source::Model(model)) = (&self.lammps, &source) {
                let ours = rates.iter().find(|(k, _)| *k == EngineKind::Reference).map(|r| r.1);
                let folder: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
                let lmp = lammps_rate(model, self.steps, &dir.join(folder))?;
                let ratio = ours.map_or(String::new(), |o| format!("; the reference engine {:.2}x", o / lmp));
                crate::outln!("{name:<18} lammps     1 rank  {lmp:>25.3e} particle-steps/s{ratio}");
            }
        }
        Ok(())
    }
}

fn print_line(l: &BenchLine, json: bool) -> CliResult {
    if json {
        let text = serde_json::to_string(l).map_err(|e| CliError::file(e.to_string()))?;
        crate::outln!("{text}");
        return Ok(());
    }
    crate::outln!(
        "{:<18} {:<10} {:>7} {:>9} {:>8} {:>16.3e} {:>12.1} {:>10.2} {:>10.1}",
        l.scene,
        l.engine,
        l.threads,
        l.particles,
        l.steps,
        l.particle_steps_per_s,
        l.us_per_step,
        l.contacts_per_particle,
        l.peak_rss_mb.unwrap_or(f64::NAN)
    );
    if !l.wall_stress_kpa.is_empty() {
        let s: Vec<String> = l.wall_stress_kpa.iter().map(|(n, s)| format!("{n} {s:.2} kPa")).collect();
        crate::outln!("  wall stresses at the end: {}", s.join(", "));
    }
    Ok(())
}
