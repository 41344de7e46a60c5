//! The scenes that `export lammps` writes and `tests/lammps.rs` cross-checks, each a model
//! with the deck options that run it in LAMMPS as our engines run it.

use crate::error::{Error, Result};
use crate::export::lammps::{Column, LammpsOptions};
use crate::lab::bag_tensile::{tensile_model, TensileConfig};
use crate::lab::soilbag::{build_soilbag, SoilbagConfig};
use crate::math::vec2;
use crate::model::{ContactParams, Model, Servo, TimeStep, WallControl};
use crate::scenes::{dense_box, SOIL, WALL};
use crate::EngineKind;

/// The names [`scene`] knows.
pub const SCENES: [&str; 5] = ["box", "bag_tensile", "bag_tensile_paper", "soilbag_quick", "soilbag_paper"];

/// A scene to export: the model and how long to run it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The model, with the settings that LAMMPS can match (no local damping, no dashpots).
    pub model: Model,
    /// The deck's options (name, steps, output, extra columns).
    pub options: LammpsOptions,
}

/// The dense box compressed between walls (the `bench --packing` loading on
/// [`dense_box`]`(disks, 1)`): top and bottom walls moving in at 0.05 m/s each,
/// `kn = ks = 1e8`, `mu = 0.2` (soil-wall too), `dt = 1e-6` s, no damping, `steps` steps.
pub fn box_scene(disks: usize, steps: u64) -> Result<Scene> {
    let (mut m, _) = dense_box(disks, 1)?;
    m.pairs.set(SOIL, WALL, ContactParams::linear(1e8, 1e8, 0.2));
    m.walls[0].control = WallControl::Velocity(vec2(0.0, 0.05));
    m.walls[1].control = WallControl::Velocity(vec2(0.0, -0.05));
    m.settings.time_step = TimeStep::Fixed(1e-6);
    m.settings.local_damping = 0.0;
    let mut o = LammpsOptions::new("box", steps, (steps / 100).max(1));
    // The side walls' span is the distance between bottom and top.
    let h0 = m.walls[1].a.y - m.walls[0].a.y;
    o.columns.push(Column::new("axial_strain", &format!("1-v_w2_span/{h0:e}")));
    Ok(Scene { model: m, options: o })
}

/// The bag tensile strip of `cfg` (local damping off) pulled to 0.45 strain, or to its first
/// break: columns `strain` and `tension_n_per_m` (the mean reaction on the end disks), as
/// `lab::bag_tensile` measures them.
pub fn tensile_scene(cfg: &TensileConfig, name: &str) -> Result<Scene> {
    let mut cfg = cfg.clone();
    cfg.local_damping = 0.0;
    let (model, chain) = tensile_model(&cfg)?;
    let (a, b) = (chain.first, chain.first + chain.count - 1);
    let l0 = chain.length;
    let dt = crate::World::new(&model)?.dt();
    let strain_end = 0.45;
    let steps = (strain_end * l0 / (2.0 * cfg.pull_speed) / dt).ceil() as u64;
    let every = ((cfg.record_strain_interval / 20.0) * l0 / (2.0 * cfg.pull_speed) / dt).floor().max(1.0) as u64;
    let mut o = LammpsOptions::new(name, steps, every);
    o.halt_on_break = true;
    o.columns.push(Column::new("strain", &format!("(x[atom({b})]-x[atom({a})]-{l0:e})/{l0:e}")));
    o.columns.push(Column::new("tension_n_per_m", &format!("(fx[atom({a})]-fx[atom({b})])/2")));
    Ok(Scene { model, options: o })
}

/// The soilbag of `cfg` at 50 kPa, filled and consolidated (tens of seconds for the quick
/// preset, minutes for the paper's), loaded as the test loads it: ends at the preset's strain
/// rate, sides on its servo (soil stiffness per span, integral term), no local damping; run
/// to 0.4 axial strain or the first break; the deck is called `name`.
pub fn soilbag_scene(cfg: &SoilbagConfig, name: &str) -> Result<Scene> {
    let built = build_soilbag(cfg, 50e3)?;
    let mut m = built.model;
    m.settings.local_damping = 0.0;
    let w = built.walls;
    let h = m.walls[w.top].a.y - m.walls[w.bottom].a.y;
    let v = 0.5 * cfg.loading.strain_rate * h;
    m.walls[w.top].control = WallControl::Velocity(vec2(0.0, -v));
    m.walls[w.bottom].control = WallControl::Velocity(vec2(0.0, v));
    for s in [w.left, w.right] {
        let mut servo = Servo::new(50e3, cfg.loading.servo_alpha, cfg.loading.servo_max_speed);
        servo.stiffness_per_length = Some(cfg.soil.wall.kn / built.mean_diameter);
        servo.integral_time = cfg.loading.servo_integral_time;
        m.walls[s].control = WallControl::Servo(servo);
    }
    let dt = crate::World::new(&m)?.dt();
    let steps = (0.4 / cfg.loading.strain_rate / dt).ceil() as u64;
    let mut o = LammpsOptions::new(name, steps, (steps / 400).max(1));
    o.halt_on_break = true;
    o.columns.push(Column::new("axial_strain", &format!("1-v_w{}_span/{h:e}", w.left)));
    o.columns.push(Column::new("sigma1_kpa", &format!("(v_w{}_stress+v_w{}_stress)/2000", w.top, w.bottom)));
    o.columns.push(Column::new("sigma2_kpa", &format!("(v_w{}_stress+v_w{}_stress)/2000", w.left, w.right)));
    Ok(Scene { model: m, options: o })
}

/// The scene called `name` (one of [`SCENES`]).
pub fn scene(name: &str) -> Result<Scene> {
    match name {
        "box" => box_scene(400, 2000),
        "bag_tensile" => tensile_scene(&TensileConfig::quick(), "bag_tensile"),
        "bag_tensile_paper" => tensile_scene(&TensileConfig::paper(), "bag_tensile_paper"),
        "soilbag_quick" => soilbag_scene(&SoilbagConfig::quick(EngineKind::Reference), "soilbag_quick"),
        "soilbag_paper" => soilbag_scene(&SoilbagConfig::paper(EngineKind::Reference), "soilbag_paper"),
        _ => Err(Error::invalid("scene", name, format!("one of {}", SCENES.join(", ")))),
    }
}
