//! The hand-written reference engine: a Verlet neighbour list on a cell grid and
//! central-difference (leapfrog) integration.

use std::sync::Arc;

use rayon::prelude::*;

use super::{Engine, EngineKind};
use crate::dynamics::{PairSlots, World};
use crate::error::Result;
use crate::math::Vec2;
use crate::model::Model;
use crate::neighbour::{wall_pairs_within, CellGrid, SkinCheck};

/// Neighbour list with a skin: pairs closer than the skin, rebuilt when a pair outside it
/// could have come into contact.
#[derive(Clone, Debug, Default)]
struct VerletList {
    check: SkinCheck,
    grid: CellGrid,
    pairs: Vec<u64>,
    wall_pairs: Vec<u64>,
    rebuilds: u64,
}

impl VerletList {
    fn needs_rebuild(&mut self, w: &World) -> bool {
        self.check.needs_rebuild(&w.particles.pos, &w.particles.radius, &w.walls)
    }

    fn rebuild(&mut self, w: &World) {
        let p = &w.particles;
        let skin = self.check.skin();
        self.grid.pairs_within(&p.pos, &p.radius, skin, &mut self.pairs);
        wall_pairs_within(&w.walls, &p.pos, &p.radius, skin, &mut self.wall_pairs);
        self.check.reset(&p.pos, &p.radius, &w.walls);
        self.rebuilds += 1;
    }
}

/// Disks per chunk of the parallel loops over disks.
const CHUNK: usize = 4096;

/// The reference engine.
#[derive(Clone)]
pub struct ReferenceEngine {
    world: World,
    list: VerletList,
    /// The list's disk-disk candidates with their shear history, for the force layer.
    slots: PairSlots,
    /// The threads of the parallel force loop and integration; `None` for one thread.
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl std::fmt::Debug for ReferenceEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReferenceEngine").field("threads", &self.threads()).field("rebuilds", &self.rebuilds()).finish()
    }
}

impl ReferenceEngine {
    /// Builds the engine for `model` (validated here), on one thread.
    pub fn new(model: &Model) -> Result<Self> {
        Ok(Self::from_world(World::new(model)?))
    }

    /// Builds the engine for `model` with the force loop and the integration on `threads`
    /// threads (0 or 1: the calling thread only). The result is the same bit for bit for
    /// every number of threads.
    pub fn with_threads(model: &Model, threads: usize) -> Result<Self> {
        let mut e = Self::from_world(World::new(model)?);
        if threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|err| {
                crate::Error::invalid("threads", threads, format!("a number of threads this machine can start ({err})"))
            })?;
            e.pool = Some(Arc::new(pool));
        }
        Ok(e)
    }

    /// Continues the simulation `world` (e.g. restored from a checkpoint), on one thread.
    pub fn from_world(world: World) -> Self {
        let rmin = world.particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let skin = world.settings.skin.unwrap_or(if rmin.is_finite() { 0.5 * rmin } else { 1e-3 });
        ReferenceEngine {
            world,
            list: VerletList { check: SkinCheck::new(skin), ..Default::default() },
            slots: PairSlots::default(),
            pool: None,
        }
    }

    /// The number of threads the engine runs on.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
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
        let domain = w.settings.domain;
        // Empty when the list is missing or stale: a rebuild or recomputation is due anyway.
        let ref_pos = self.list.check.ref_pos(n);
        let track = !ref_pos.is_empty();
        let (max_disp2, all_ok) = match &self.pool {
            None => integrate_range(
                dt,
                domain,
                (pos, vel, omega, rot),
                (mass, inertia, fixity, force, torque),
                ref_pos,
                self.list.check.max_disp2(),
            ),
            Some(pool) => pool.install(|| {
                (
                    pos.par_chunks_mut(CHUNK),
                    vel.par_chunks_mut(CHUNK),
                    omega.par_chunks_mut(CHUNK),
                    rot.par_chunks_mut(CHUNK),
                )
                    .into_par_iter()
                    .enumerate()
                    .map(|(c, state)| {
                        let r = c * CHUNK..(c * CHUNK + state.0.len());
                        let ref_pos = if track { &ref_pos[r.clone()] } else { &[] };
                        let consts =
                            (&mass[r.clone()], &inertia[r.clone()], &fixity[r.clone()], &force[r.clone()], &torque[r]);
                        integrate_range(dt, domain, state, consts, ref_pos, 0.0)
                    })
                    .reduce(|| (self.list.check.max_disp2(), true), |a, b| (a.0.max(b.0), a.1 && b.1))
            }),
        };
        self.list.check.record(max_disp2);
        if !all_ok {
            // Report exactly what the per-disk check says, for the first disk that fails it.
            for i in 0..n {
                w.check_particle(i)?;
            }
        }
        Ok(())
    }
}

/// The integration of [`ReferenceEngine::integrate`] over a range of disks: returns the
/// largest squared displacement from `ref_pos` (if tracked, i.e. not empty) with `max_disp2`,
/// and whether every disk passed the check.
#[allow(clippy::type_complexity)]
#[inline]
pub(crate) fn integrate_range(
    dt: f64,
    (lo, hi): (Vec2, Vec2),
    (pos, vel, omega, rot): (&mut [Vec2], &mut [Vec2], &mut [f64], &mut [f64]),
    (mass, inertia, fixity, force, torque): (&[f64], &[f64], &[crate::model::Fixity], &[Vec2], &[f64]),
    ref_pos: &[Vec2],
    mut max_disp2: f64,
) -> (f64, bool) {
    let n = pos.len();
    let (vel, omega, rot) = (&mut vel[..n], &mut omega[..n], &mut rot[..n]);
    let (mass, inertia, fixity, force, torque) = (&mass[..n], &inertia[..n], &fixity[..n], &force[..n], &torque[..n]);
    let track = !ref_pos.is_empty();
    let ref_pos = if track { &ref_pos[..n] } else { &[] };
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
        // The check of `World::check_particle`, without branches (`|a| <= MAX` is
        // `a.is_finite()`); the first failure is reported by that check.
        let fin = |a: f64| a.abs() <= f64::MAX;
        all_ok &= (x.x >= lo.x) & (x.y >= lo.y) & (x.x <= hi.x) & (x.y <= hi.y);
        all_ok &= fin(x.x) & fin(x.y) & fin(v.x) & fin(v.y) & fin(omega[i]);
        if track {
            // `f64::max` without its NaN handling: the displacement is never NaN here unless
            // the check above failed, and a NaN is skipped either way.
            let d2 = (x - ref_pos[i]).norm_squared();
            if d2 > max_disp2 {
                max_disp2 = d2;
            }
        }
    }
    (max_disp2, all_ok)
}

impl Engine for ReferenceEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Reference
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn world_mut(&mut self) -> &mut World {
        self.list.check.mark_stale();
        // The contact store, the bonds or the disks may change: take the slots anew.
        self.slots.invalidate();
        &mut self.world
    }

    fn step(&mut self) -> Result<()> {
        let rebuilt = self.list.needs_rebuild(&self.world);
        if rebuilt {
            self.list.rebuild(&self.world);
        }
        let n = self.world.particles.len();
        if rebuilt || self.slots.needs_prepare(n) {
            let chunks = self.pool.as_ref().map_or(0, |p| (4 * p.current_num_threads()).max(n / CHUNK));
            let w = &self.world;
            self.slots.prepare(&self.list.pairs, &w.bonds.sorted_keys, n, &w.contacts, chunks);
        }
        let pool = self.pool.as_deref();
        self.world.compute_forces_slots(&mut self.slots, &self.list.wall_pairs, pool)?;
        self.integrate()?;
        self.world.advance_walls_and_clock();
        Ok(())
    }
}
