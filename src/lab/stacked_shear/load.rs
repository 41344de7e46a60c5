//! Loading a stack of two bags by the top plate's servo until it settles (or its bags
//! burst), then setting it up for the shear: the stop and the pusher brought to the bags,
//! the pusher and the top plate moving.

use super::build::{bond_soils, build_stack, place_frames, place_side_plates, StackedModel};
use super::result::StackBurst;
use super::StackedShearConfig;
use crate::dynamics::World;
use crate::error::Result;
use crate::lab::bag::BagSpacing;
use crate::lab::compression::consolidate;
use crate::math::vec2;
use crate::model::WallControl;
use crate::output::Progress;

/// Steps between the loading's progress lines.
const LOADING_NOTE_STEPS: u64 = 50_000;

/// Loads the stack of `s` by the top plate's servo at `sigma_v` (Pa) until it settles, as
/// the soilbag test consolidates with one servo wall (`solid_soil`: its gain from the plate's
/// own contacts), with a line of progress every
/// [`LOADING_NOTE_STEPS`]: its steps, or how it burst if a bond broke (the loading stops
/// there).
fn load_stack(
    e: &mut dyn crate::engine::Engine,
    cfg: &StackedShearConfig,
    s: &StackedModel,
    sigma_v: f64,
    solid_soil: bool,
    progress: &Progress,
) -> Result<std::result::Result<u64, StackBurst>> {
    e.world_mut().settings.local_damping = cfg.bag.loading.local_damping;
    let mut servo = cfg.bag.servo(sigma_v, s.mean_diameter);
    if solid_soil {
        // Behind a skin on a solid the plate meets its own contacts' stiffness, not the
        // grains' that the bag's servo assumes (with it, the plate beat up and down).
        if let WallControl::Servo(servo) = &mut servo {
            servo.stiffness_per_length = None;
        }
    }
    let top0 = e.world().walls[s.top].a.y;
    let mut burst = None;
    let mut watch = |w: &World, steps: u64| {
        let sank = 1e3 * (top0 - w.walls[s.top].a.y);
        if let Some(b) = w.bonds.breaks.first() {
            let b = StackBurst {
                loading_steps: steps,
                cause: b.cause,
                tension_n_per_m: -b.normal_force,
                shear_n_per_m: b.shear_force.abs(),
                top_plate_kpa: w.wall_stress(s.top) / 1e3,
                sunk_m: top0 - w.walls[s.top].a.y,
                mean_tension_n_per_m: w.bonds.tensions(0..w.bonds.len()).0,
                bonds_broken: w.bonds.breaks.len(),
            };
            burst = Some(b);
            // Stops the loading; told apart from a failure below.
            return Err(b.error(sigma_v));
        }
        if steps % LOADING_NOTE_STEPS == 0 {
            progress.note(&format!(
                "loading: {steps} steps, top plate at {:.2} kPa, sunk {sank:.2} mm, largest bond tension {:.0} N/m",
                w.wall_stress(s.top) / 1e3,
                w.bonds.tensions(0..w.bonds.len()).1
            ));
        }
        Ok(())
    };
    let loaded = consolidate(e, &cfg.bag.loading, sigma_v, &[(s.top, servo)], &mut watch);
    match (loaded, burst) {
        (Err(_), Some(b)) => Ok(Err(b)),
        (loaded, _) => loaded.map(Ok),
    }
}

/// A stack loaded and ready to shear: the engine, the stack as built, and what the loading
/// did.
pub struct LoadedStack {
    /// The engine, its pusher set moving.
    pub engine: Box<dyn crate::engine::Engine>,
    /// The stack as built.
    pub stack: StackedModel,
    /// Steps of the loading.
    pub loading_steps: u64,
    /// How far the top plate sank (m).
    pub settlement_m: f64,
    /// The bags' mean bond tension when loaded (N/m).
    pub mean_tension_n_per_m: f64,
}

/// A stack under the top plate: loaded and ready to shear, or burst (the engine as the
/// burst left it).
pub(super) enum StackLoading {
    /// Loaded and ready to shear.
    Loaded(LoadedStack),
    /// Burst: the engine as the burst left it, the stack, and how.
    Burst(Box<dyn crate::engine::Engine>, StackedModel, StackBurst),
}

/// Builds the stack of bag type `bag` for `sigma_v` (Pa), loads it by the top plate's servo
/// until it settles, closes the frames around the bags (or, unframed, brings the stop and
/// the pusher to them) and sets the upper frame (the pusher) and the top plate moving at
/// `shear_speed`, with the shear's local damping. Bags that burst while
/// they are loaded are an error here (`Error::NotReached`, naming `sigma_v_kpa`).
pub fn load_for_shear(
    cfg: &StackedShearConfig,
    bag: BagSpacing,
    sigma_v: f64,
    progress: &Progress,
) -> Result<LoadedStack> {
    match load_or_burst(cfg, bag, sigma_v, false, progress)? {
        StackLoading::Loaded(l) => Ok(l),
        StackLoading::Burst(_, _, b) => Err(b.error(sigma_v)),
    }
}

/// [`load_for_shear`], a burst told as an outcome; with `solid_soil`, each bag's soil made a
/// bonded solid ([`bond_soils`]) before it is loaded.
pub(super) fn load_or_burst(
    cfg: &StackedShearConfig,
    bag: BagSpacing,
    sigma_v: f64,
    solid_soil: bool,
    progress: &Progress,
) -> Result<StackLoading> {
    progress.note("building the stack");
    let mut s = build_stack(cfg, bag, sigma_v)?;
    if solid_soil {
        let n = bond_soils(&mut s, cfg);
        progress.note(&format!("the bags' soil bonded into solids by {n} bonds"));
    }
    let mut e = cfg.engine.build(&s.model)?;
    let top0 = e.world().walls[s.top].a.y;
    progress.note(&format!(
        "loading {} disks to {} kPa (dt = {:.3e} s)",
        e.world().particles.len(),
        sigma_v / 1e3,
        e.world().dt()
    ));
    let loading_steps = match load_stack(e.as_mut(), cfg, &s, sigma_v, solid_soil, progress)? {
        Ok(steps) => steps,
        Err(b) => return Ok(StackLoading::Burst(e, s, b)),
    };
    let (settlement_m, mean_tension_n_per_m) =
        (top0 - e.world().walls[s.top].a.y, e.world().bonds.tensions(0..e.world().bonds.len()).0);
    progress.note(&format!(
        "loaded in {loading_steps} steps: sank {:.2} mm, mean bond tension {mean_tension_n_per_m:.1} N/m; shearing at {} m/s",
        1e3 * settlement_m,
        cfg.shear_speed
    ));
    e.world_mut().settings.local_damping = cfg.shear_local_damping;
    if cfg.framed {
        place_frames(e.world_mut(), &s, cfg.frame_gap);
    } else {
        place_side_plates(e.world_mut(), &s);
    }
    let carry = vec2(cfg.shear_speed, 0.0);
    for k in std::iter::once(s.pusher).chain(s.upper_right) {
        e.world_mut().set_wall_control(k, WallControl::Velocity(carry));
    }
    // The top plate goes with the pusher, holding its stress (its servo's integral kept).
    if let WallControl::Servo(servo) = &mut e.world_mut().walls[s.top].control {
        servo.carry_velocity = carry;
    }
    Ok(StackLoading::Loaded(LoadedStack { engine: e, stack: s, loading_steps, settlement_m, mean_tension_n_per_m }))
}
