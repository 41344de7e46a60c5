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
    /// The largest squared displacement of a disk from `ref_pos`, kept up to date by the
    /// integration so that no separate pass over the disks is needed.
    max_disp2: f64,
    /// Set when the disks may have been changed behind the integration's back (through
    /// `world_mut`): `max_disp2` is then recomputed from the positions.
    stale: bool,
    rebuilds: u64,
}

impl VerletList {
    fn needs_rebuild(&mut self, w: &World) -> bool {
        if self.ref_pos.len() != w.particles.len() {
            return true;
        }
        if self.stale {
            self.max_disp2 =
                w.particles.pos.iter().zip(&self.ref_pos).map(|(a, b)| (a - b).norm_squared()).fold(0.0, f64::max);
            self.stale = false;
        }
        let max_wall2 = w.walls.iter().zip(&self.ref_walls).map(|(a, b)| (a.a - b).norm_squared()).fold(0.0, f64::max);
        let (d, dw) = (self.max_disp2.sqrt(), max_wall2.sqrt());
        2.0 * d >= self.skin || d + dw >= self.skin
    }

    fn rebuild(&mut self, w: &World) {
        let p = &w.particles;
        self.grid.pairs_within(&p.pos, &p.radius, self.skin, &mut self.pairs);
        wall_pairs_within(&w.walls, &p.pos, &p.radius, self.skin, &mut self.wall_pairs);
        self.ref_pos.clone_from(&p.pos);
        self.ref_walls.clear();
        self.ref_walls.extend(w.walls.iter().map(|wall| wall.a));
        self.max_disp2 = 0.0;
        self.stale = false;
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
        Ok(Self::from_world(World::new(model)?))
    }

    /// Continues the simulation `world` (e.g. restored from a checkpoint).
    pub fn from_world(world: World) -> Self {
        let rmin = world.particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let skin = world.settings.skin.unwrap_or(if rmin.is_finite() { 0.5 * rmin } else { 1e-3 });
        ReferenceEngine { world, list: VerletList { skin, ..Default::default() } }
    }

    /// How many times the neighbour list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.list.rebuilds
    }

    /// Symplectic Euler with Rapier's exact operation order (its staged solver computes
    /// `force * inv_mass * dt` and `inv_inertia * torque * dt`, adds them to the velocities,
    /// then `x += v * dt`), so both engines produce the same bits from the same forces.
    /// The same pass checks the disks and tracks their displacement for the neighbour list.
    fn integrate(&mut self) -> Result<()> {
        let dt = self.world.dt();
        let w = &mut self.world;
        let p = &mut w.particles;
        let n = p.len();
        let (pos, vel, omega, rot) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.omega[..n], &mut p.rot[..n]);
        let (mass, inertia, fixity) = (&p.mass[..n], &p.inertia[..n], &p.fixity[..n]);
        let (force, torque) = (&w.force[..n], &w.torque[..n]);
        let (lo, hi) = w.settings.domain;
        // A rebuild is due before the next step anyway when the list is missing or stale.
        let track = self.list.ref_pos.len() == n && !self.list.stale;
        let ref_pos = if track { &self.list.ref_pos[..n] } else { &[] };
        let mut max_disp2 = self.list.max_disp2;
        let mut all_ok = true;
        for i in 0..n {
            let fix = fixity[i];
            let f = force[i];
            let inv_m = 1.0 / mass[i];
            if !fix.x {
                vel[i].x += f.x * inv_m * dt;
            }
            if !fix.y {
                vel[i].y += f.y * inv_m * dt;
            }
            if !fix.rotation {
                let inv_i = 1.0 / inertia[i];
                omega[i] += inv_i * torque[i] * dt;
            }
            let v = vel[i];
            let x = pos[i] + v * dt;
            pos[i] = x;
            rot[i] += omega[i] * dt;
            // The check of `World::check_particle`, without branches; the first failure is
            // reported by that check below.
            all_ok &= x.x >= lo.x && x.y >= lo.y && x.x <= hi.x && x.y <= hi.y;
            all_ok &= x.x.is_finite() && x.y.is_finite() && v.x.is_finite() && v.y.is_finite();
            all_ok &= omega[i].is_finite();
            if track {
                max_disp2 = max_disp2.max((x - ref_pos[i]).norm_squared());
            }
        }
        self.list.max_disp2 = max_disp2;
        if !all_ok {
            // Report exactly what the per-disk check says, for the first disk that fails it.
            for i in 0..n {
                w.check_particle(i)?;
            }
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
        self.list.stale = true;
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
