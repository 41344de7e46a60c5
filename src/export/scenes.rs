//! The scenes that `export lammps` writes and `tests/lammps.rs` cross-checks: each a state
//! of one of our worlds with the deck options that run it in LAMMPS as our engines run it.
//! Every case of every lab test has one (each test's `LabTest::export_scenes`, so any
//! experiment file exports, [`experiment_scenes`]);
//! the cross-checks' own scenes have names ([`SCENES`]).
//!
//! The compression tests (soil biaxial, soilbag) start where their compression starts: the
//! specimen built and consolidated on our reference engine, the platens moving together, the
//! side walls on their servo. The friction test starts after its settling, the stacked
//! shear after its loading, the pusher moving. LAMMPS cannot carry on our contacts' shear history, so each deck starts with none.

use std::path::PathBuf;

use crate::dynamics::World;
use crate::error::{Error, Result};
use crate::experiment::{point_dir, safe_name, Experiment};
use crate::export::lammps::{deck_from_world, Column, LammpsDeck, LammpsOptions};
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::{friction_model, FrictionConfig, LOWER};
use crate::lab::bag_tensile::{tensile_model, TensileConfig};
use crate::lab::compression::Consolidated;
use crate::lab::soil_biaxial::{consolidated_specimen, BiaxialConfig};
use crate::lab::soilbag::{consolidated_soilbag, contrast_of, SoilbagConfig};
use crate::lab::soilbag_wall::case_name as wall_case_name;
use crate::lab::soilbag_wall::{build_wall, SoilbagWallConfig};
use crate::lab::specimen::{pack, Specimen};
use crate::lab::stacked_shear::case_name;
use crate::lab::stacked_shear::{load_for_shear, StackedShearConfig, LOWER_BAG, LOWER_SOIL, UPPER_BAG, UPPER_SOIL};
use crate::lab::{dispatch, LabTest, TestVisitor};
use crate::math::vec2;
use crate::model::{ContactParams, TimeStep, WallControl};
use crate::scenes::{dense_box, SOIL, WALL};
use crate::EngineKind;

/// The names [`scene`] knows.
pub const SCENES: [&str; 5] = ["box", "bag_tensile", "bag_tensile_paper", "soilbag_quick", "soilbag_paper"];

/// A scene to export: the state to start from and how long to run it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The state, with the settings that LAMMPS can match (no local damping).
    pub world: World,
    /// The deck's options (name, steps, output, extra columns).
    pub options: LammpsOptions,
}

impl Scene {
    /// Writes its deck into `dir` (made if missing); returns the deck (its notes say what
    /// differs from our engines).
    pub fn write(&self, dir: &std::path::Path) -> Result<LammpsDeck> {
        let deck = deck_from_world(&self.world, &self.options)?;
        deck.write(dir)?;
        Ok(deck)
    }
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
    Ok(Scene { world: World::new(&m)?, options: o })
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
    let world = World::new(&model)?;
    let dt = world.dt();
    let strain_end = 0.45;
    let steps = (strain_end * l0 / (2.0 * cfg.pull_speed) / dt).ceil() as u64;
    let every = ((cfg.record_strain_interval / 20.0) * l0 / (2.0 * cfg.pull_speed) / dt).floor().max(1.0) as u64;
    let mut o = LammpsOptions::new(name, steps, every);
    o.halt_on_break = true;
    o.columns.push(Column::new("strain", &format!("(x[atom({b})]-x[atom({a})]-{l0:e})/{l0:e}")));
    o.columns.push(Column::new("tension_n_per_m", &format!("(fx[atom({a})]-fx[atom({b})])/2")));
    Ok(Scene { world, options: o })
}

/// A consolidated compression test as a deck called `name`: local damping off, the
/// schedule's steps, and the columns `axial_strain`, `sigma1_kpa`, `sigma2_kpa` (the walls'
/// mean stresses, instantaneous) and `volumetric_strain` (of the box the walls make).
fn compression_scene<B>(c: Consolidated<B>, name: &str, steps: u64) -> Scene {
    let mut world = c.engine.world().clone();
    world.settings.local_damping = 0.0;
    let w = c.walls;
    let (h0, b0) = (c.at.h0, world.wall_span(w.top));
    let mut o = LammpsOptions::new(name, steps, (steps / 400).max(1));
    o.columns.push(Column::new("axial_strain", &format!("1-v_w{}_span/{h0:e}", w.left)));
    o.columns.push(Column::new("volumetric_strain", &format!("1-v_w{}_span*v_w{}_span/{:e}", w.left, w.top, h0 * b0)));
    o.columns.push(Column::new("sigma1_kpa", &format!("(v_w{}_stress+v_w{}_stress)/2000", w.top, w.bottom)));
    o.columns.push(Column::new("sigma2_kpa", &format!("(v_w{}_stress+v_w{}_stress)/2000", w.left, w.right)));
    Scene { world, options: o }
}

/// The soil biaxial test of `cfg` at `confining_kpa` on `specimen` (packed from
/// `cfg.specimen`), consolidated on our reference engine, compressed to `cfg.final_strain`.
pub fn soil_biaxial_scene(
    cfg: &BiaxialConfig,
    specimen: &Specimen,
    confining_kpa: f64,
    name: &str,
    quiet: bool,
) -> Result<Scene> {
    let mut cfg = cfg.clone();
    cfg.engine = EngineKind::Reference;
    let c = consolidated_specimen(&cfg, specimen, confining_kpa, quiet)?;
    let steps = c.schedule.max_steps;
    Ok(compression_scene(c, name, steps))
}

/// The soilbag of `cfg` (or, with `cfg.with_bag` off, its soil alone) at `confining_kpa`,
/// built and consolidated on our reference engine (tens of seconds for the quick preset,
/// minutes for the paper's), compressed to `cfg.max_strain`; with a bag, LAMMPS stops at
/// the first break (the strength the test takes).
pub fn soilbag_scene(cfg: &SoilbagConfig, confining_kpa: f64, name: &str, quiet: bool) -> Result<Scene> {
    let mut cfg = cfg.clone();
    cfg.engine = EngineKind::Reference;
    let c = consolidated_soilbag(&cfg, confining_kpa, quiet)?;
    let steps = c.schedule.max_steps;
    let mut sc = compression_scene(c, name, steps);
    sc.options.halt_on_break = cfg.with_bag;
    Ok(sc)
}

/// One shear of the stacked-shear test of `cfg`: bag type `bag` at `sigma_v_kpa`, loaded on
/// our reference engine, then the pusher at `cfg.shear_speed` to
/// `cfg.max_shear_displacement`, undamped; columns `travel_m` (the pusher's), `tau_kpa` (the
/// horizontal force of the pusher and the top plate together) and `sigma_v_kpa` (the top
/// plate's normal force), over the bags' width as built.
pub fn stacked_scene(
    cfg: &StackedShearConfig,
    bag: BagSpacing,
    sigma_v_kpa: f64,
    name: &str,
    quiet: bool,
) -> Result<Scene> {
    let mut cfg = cfg.clone();
    cfg.engine = EngineKind::Reference;
    let label = format!("export {name}");
    let loaded = load_for_shear(&cfg, bag, sigma_v_kpa * 1e3, &crate::output::Progress::new(label, quiet))?;
    let s = &loaded.stack;
    let mut world = loaded.engine.world().clone();
    world.settings.local_damping = 0.0;
    let steps = (cfg.max_shear_displacement / (cfg.shear_speed * world.dt())).ceil() as u64;
    let every = (cfg.record_displacement / (cfg.shear_speed * world.dt())).round().max(1.0) as u64;
    let mut o = LammpsOptions::new(name, steps, every);
    // The side walls (the stop and the pusher, and framed the frames' other sides) are short
    // segments beside one bag each; as planes they would meet the other bag. (As planes they
    // also hold their own bag above or below the frames' gap.)
    for k in std::iter::once(s.stop).chain(s.lower_left) {
        for g in [UPPER_SOIL, UPPER_BAG] {
            o.wall_skips.push((k, g));
        }
    }
    for k in std::iter::once(s.pusher).chain(s.upper_right) {
        for g in [LOWER_SOIL, LOWER_BAG] {
            o.wall_skips.push((k, g));
        }
    }
    let (k, t, b) = (s.pusher, s.top, s.width);
    let right = s.upper_right.map_or(String::new(), |r| format!("+v_w{r}_fx"));
    o.columns.push(Column::new("travel_m", &format!("v_w{k}_dx")));
    o.columns.push(Column::new("tau_kpa", &format!("(v_w{k}_fx+v_w{t}_fx{right})/{:e}", 1e3 * b)));
    o.columns.push(Column::new("sigma_v_kpa", &format!("-v_w{t}_fy/{:e}", 1e3 * b)));
    Ok(Scene { world, options: o })
}

/// The wall of `cfg` as built, its top plate on its servo toward `sigma_v_kpa`, undamped, for
/// ten of its record intervals (LAMMPS has no local damping, so the wall does not settle
/// there: the deck times the scene and follows the first of its loading); columns
/// `settlement_m` and `sigma_v_kpa` (the top plate's), over the wall's width as built.
pub fn wall_scene(cfg: &SoilbagWallConfig, sigma_v_kpa: f64, name: &str) -> Result<Scene> {
    let mut cfg = cfg.clone();
    cfg.engine = EngineKind::Reference;
    let w = build_wall(&cfg, sigma_v_kpa * 1e3)?;
    let mut world = World::new(&w.model)?;
    world.settings.local_damping = 0.0;
    world.set_wall_control(w.top, cfg.bag.servo(sigma_v_kpa * 1e3, w.mean_diameter));
    let mut o = LammpsOptions::new(name, 10 * cfg.record_steps, cfg.record_steps / 10);
    let t = w.top;
    o.columns.push(Column::new("settlement_m", &format!("-v_w{t}_dy")));
    o.columns.push(Column::new("sigma_v_kpa", &format!("-v_w{t}_fy/{:e}", 1e3 * w.width)));
    Ok(Scene { world, options: o })
}

/// One push of the friction test of `cfg`: bag type `bag` at normal force `fn_n` (N/m),
/// seated for `cfg.settle_steps` on our reference engine, then the pusher at
/// `cfg.push_speed` for `cfg.push_spacings` spacings; columns `travel_m` (the pusher's) and
/// `fs_n_per_m` (the force it pushes with).
pub fn friction_scene(cfg: &FrictionConfig, bag: BagSpacing, fn_n: f64, name: &str) -> Result<Scene> {
    let setup = friction_model(cfg, bag, fn_n)?;
    let mut e = EngineKind::Reference.build(&setup.model)?;
    e.run(cfg.settle_steps)?;
    let mut world = e.world().clone();
    world.settings.local_damping = 0.0;
    let k = setup.pusher;
    world.set_wall_control(k, WallControl::Velocity(vec2(cfg.push_speed, 0.0)));
    let steps = (cfg.push_spacings * bag.distance(cfg.disk_radius) / (cfg.push_speed * world.dt())).ceil() as u64;
    let mut o = LammpsOptions::new(name, steps, (steps / cfg.curve_points.max(1)).max(1));
    // The pusher is a short segment above the lower strip; as a plane it would meet it.
    o.wall_skips.push((k, LOWER));
    let n = world.walls[k].inward;
    o.columns.push(Column::new("travel_m", &format!("v_w{k}_dx")));
    o.columns.push(Column::new("fs_n_per_m", &format!("v_w{k}_fx*{:e}+v_w{k}_fy*{:e}", n.x, n.y)));
    Ok(Scene { world, options: o })
}

/// The scene called `name` (one of [`SCENES`]); the soilbags at 50 kPa.
pub fn scene(name: &str) -> Result<Scene> {
    let quick = SoilbagConfig::quick(EngineKind::Reference);
    match name {
        "box" => box_scene(400, 2000),
        "bag_tensile" => tensile_scene(&TensileConfig::quick(), "bag_tensile"),
        "bag_tensile_paper" => tensile_scene(&TensileConfig::paper(), "bag_tensile_paper"),
        "soilbag_quick" => soilbag_scene(&quick, 50.0, "soilbag_quick", false),
        "soilbag_paper" => soilbag_scene(&SoilbagConfig::paper(EngineKind::Reference), 50.0, "soilbag_paper", false),
        _ => Err(Error::invalid("scene", name, format!("one of {}", SCENES.join(", ")))),
    }
}

/// The scenes of every pressure of the soil biaxial test of `cfg`, on one packing as the
/// test packs it.
pub fn soil_biaxial_scenes(cfg: &BiaxialConfig, quiet: bool) -> Result<Vec<(String, Scene)>> {
    let specimen = pack(&cfg.specimen)?;
    cfg.confining_kpa
        .iter()
        .map(|&p| {
            let case = safe_name(&format!("soil_biaxial_{p}kpa"));
            soil_biaxial_scene(cfg, &specimen, p, &case, quiet).map(|s| (case, s))
        })
        .collect()
}

/// The scenes of each bag type and normal force of the friction test of `cfg`.
pub fn friction_scenes(cfg: &FrictionConfig) -> Result<Vec<(String, Scene)>> {
    let mut out = Vec::new();
    for &bag in &cfg.bag_types {
        for &f in &cfg.normal_forces {
            let case = safe_name(&format!("bag_friction_{}_fn{f}", bag.name()));
            out.push((case.clone(), friction_scene(cfg, bag, f, &case)?));
        }
    }
    Ok(out)
}

/// The scenes of every pressure of the soilbag test of `cfg`, and of its unbagged contrast
/// where it asks for one.
pub fn soilbag_scenes(cfg: &SoilbagConfig, quiet: bool) -> Result<Vec<(String, Scene)>> {
    let mut out = Vec::new();
    for &p in &cfg.confining_kpa {
        let case = safe_name(&format!("soilbag_{p}kpa"));
        out.push((case.clone(), soilbag_scene(cfg, p, &case, quiet)?));
        if cfg.contrast {
            let case = safe_name(&format!("soilbag_nobag_{p}kpa"));
            out.push((case.clone(), soilbag_scene(&contrast_of(cfg), p, &case, quiet)?));
        }
    }
    Ok(out)
}

/// The scenes of every vertical stress of the wall of `cfg`.
pub fn wall_scenes(cfg: &SoilbagWallConfig) -> Result<Vec<(String, Scene)>> {
    cfg.sigma_v_kpa
        .iter()
        .map(|&kpa| {
            let case = safe_name(&format!("soilbag_wall_{}", wall_case_name(kpa)));
            wall_scene(cfg, kpa, &case).map(|s| (case, s))
        })
        .collect()
}

/// The scenes of each bag type at each vertical stress of the stacked shear of `cfg`.
pub fn stacked_scenes(cfg: &StackedShearConfig, quiet: bool) -> Result<Vec<(String, Scene)>> {
    let mut out = Vec::new();
    for &bag in &cfg.bag_types {
        for &kpa in &cfg.sigma_v_kpa {
            let case = safe_name(&format!("stacked_shear_{}", case_name(bag, kpa)));
            out.push((case.clone(), stacked_scene(cfg, bag, kpa, &case, quiet)?));
        }
    }
    Ok(out)
}

/// Every case of every run of `exp` (each point of its sweep), each with the folder its deck
/// goes into, relative to the export's folder: `CASE/`, or `points/NN_key=value/CASE/` as
/// `soilbag run` names a sweep's points.
pub fn experiment_scenes(exp: &Experiment, quiet: bool) -> Result<Vec<(PathBuf, Scene)>> {
    struct Scenes<'a>(&'a Experiment, bool);
    impl TestVisitor for Scenes<'_> {
        type Output = Result<Vec<(PathBuf, Scene)>>;
        fn visit<T: LabTest>(self) -> Self::Output {
            let Scenes(exp, quiet) = self;
            let mut out = Vec::new();
            for (k, p) in exp.points.iter().enumerate() {
                let base = point_dir(std::path::Path::new(""), exp, k);
                for (case, sc) in T::export_scenes(&p.config::<T>()?, quiet)? {
                    out.push((base.join(case), sc));
                }
            }
            Ok(out)
        }
    }
    dispatch(exp.test(), Scenes(exp, quiet))
}
