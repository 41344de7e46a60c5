//! The hand-written reference engine: a Verlet neighbour list on a cell grid and
//! central-difference (leapfrog) integration.

use super::{Engine, EngineKind};
use crate::dynamics::World;
use crate::error::Result;
use crate::math::Vec2;
use crate::model::Model;
use crate::neighbour::{wall_pairs_within, CellGrid};

/// Neighbour list with a skin: pairs closer than the skin, rebuilt when a disk or wall has
/// moved far enough that a pair outside it could have come into contact.
#[derive(Clone, Debug, Default)]
struct VerletList {
    skin: f64,
    grid: CellGrid,
    pairs: Vec<u64>,
    wall_pairs: Vec<u64>,
    ref_pos: Vec<Vec2>,
    ref_walls: Vec<Vec2>,
    rebuilds: u64,
}

impl VerletList {
    fn needs_rebuild(&self, w: &World) -> bool {
        if self.ref_pos.len() != w.particles.len() {
            return true;
        }
        let max_disp2 =
            w.particles.pos.iter().zip(&self.ref_pos).map(|(a, b)| (a - b).norm_squared()).fold(0.0, f64::max);
        let max_wall2 = w.walls.iter().zip(&self.ref_walls).map(|(a, b)| (a.a - b).norm_squared()).fold(0.0, f64::max);
        let (d, dw) = (max_disp2.sqrt(), max_wall2.sqrt());
        2.0 * d >= self.skin || d + dw >= self.skin
    }

    fn rebuild(&mut self, w: &World) {
        let p = &w.particles;
        self.grid.pairs_within(&p.pos, &p.radius, self.skin, &mut self.pairs);
        wall_pairs_within(&w.walls, &p.pos, &p.radius, self.skin, &mut self.wall_pairs);
        self.ref_pos.clone_from(&p.pos);
        self.ref_walls.clear();
        self.ref_walls.extend(w.walls.iter().map(|wall| wall.a));
        self.rebuilds += 1;
    }
}

/// The reference engine.
#[derive(Clone, Debug)]
pub struct ReferenceEngine {
    world: World,
    list: VerletList,
}

impl ReferenceEngine {
    /// Builds the engine for `model` (validated here).
    pub fn new(model: &Model) -> Result<Self> {
        let world = World::new(model)?;
        let rmin = world.particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let skin = world.settings.skin.unwrap_or(if rmin.is_finite() { 0.5 * rmin } else { 1e-3 });
        Ok(ReferenceEngine { world, list: VerletList { skin, ..Default::default() } })
    }

    /// How many times the neighbour list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.list.rebuilds
    }

    /// Symplectic Euler with Rapier's exact operation order (its staged solver computes
    /// `force * inv_mass * dt` and `inv_inertia * torque * dt`, adds them to the velocities,
    /// then `x += v * dt`), so both engines produce the same bits from the same forces.
    fn integrate(&mut self) -> Result<()> {
        let dt = self.world.dt();
        let w = &mut self.world;
        let p = &mut w.particles;
        for i in 0..p.len() {
            let fix = p.fixity[i];
            let f = w.force[i];
            let inv_m = 1.0 / p.mass[i];
            if !fix.x {
                p.vel[i].x += f.x * inv_m * dt;
            }
            if !fix.y {
                p.vel[i].y += f.y * inv_m * dt;
            }
            if !fix.rotation {
                let inv_i = 1.0 / p.inertia[i];
                p.omega[i] += inv_i * w.torque[i] * dt;
            }
            let v = p.vel[i];
            p.pos[i] += v * dt;
            p.rot[i] += p.omega[i] * dt;
        }
        for i in 0..w.particles.len() {
            w.check_particle(i)?;
        }
        Ok(())
    }
}

impl Engine for ReferenceEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Reference
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    fn step(&mut self) -> Result<()> {
        if self.list.needs_rebuild(&self.world) {
            self.list.rebuild(&self.world);
        }
        self.world.compute_forces(&self.list.pairs, &self.list.wall_pairs)?;
        self.integrate()?;
        self.world.advance_walls_and_clock();
        Ok(())
    }
}
