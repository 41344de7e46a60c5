//! The hand-written reference engine: a Verlet neighbour list on a cell grid and
//! central-difference (leapfrog) integration.

use std::sync::Arc;

use rayon::prelude::*;

use super::{Engine, EngineKind};
use crate::dynamics::{disk_load, PairSlots, World};
use crate::error::Result;
use crate::math::Vec2;
use crate::model::{Fixity, Model};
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

/// The reference engine.
#[derive(Clone)]
pub struct ReferenceEngine {
    world: World,
    list: VerletList,
    /// The list's disk-disk candidates with their shear history, for the force layer.
    slots: PairSlots,
    /// The threads of the parallel force loop and integration; `None` for one thread.
    pool: Option<Arc<rayon::ThreadPool>>,
    /// What the integration takes from the disks that does not change from step to step;
    /// `None` after the disks may have changed.
    statics: Option<Statics>,
}

/// The disks' constants of the integration, kept between steps.
#[derive(Clone, Debug)]
struct Statics {
    /// Whether every disk is free (no prescribed degree of freedom).
    all_free: bool,
    /// `1 / mass` of each disk, as Rapier keeps it (so the same bits as dividing each step).
    inv_mass: Vec<f64>,
    /// `1 / inertia` of each disk.
    inv_inertia: Vec<f64>,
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
            statics: None,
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
    /// The same pass adds the external forces and the local damping to the contact forces
    /// (`disk_load`, left in `World::force`), checks the disks and tracks their displacement for the
    /// neighbour list.
    fn integrate(&mut self) -> Result<()> {
        let dt = self.world.dt();
        let w = &mut self.world;
        let alpha = w.settings.local_damping;
        let p = &mut w.particles;
        let n = p.len();
        let (pos, vel, omega, rot) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.omega[..n], &mut p.rot[..n]);
        let external = &p.external_force[..n];
        let fixity = &p.fixity[..n];
        // Known until the disks may change.
        let statics = self.statics.get_or_insert_with(|| Statics {
            all_free: fixity.iter().all(Fixity::is_free),
            inv_mass: p.mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: p.inertia.iter().map(|i| 1.0 / i).collect(),
        });
        let (inv_mass, inv_inertia) = (&statics.inv_mass[..n], &statics.inv_inertia[..n]);
        let fixity = if statics.all_free { None } else { Some(fixity) };
        let (force, torque) = (&mut w.force[..n], &mut w.torque[..n]);
        let domain = w.settings.domain;
        // Empty when the list is missing or stale: a rebuild or recomputation is due anyway.
        let ref_pos = self.list.check.ref_pos(n);
        let track = !ref_pos.is_empty();
        let (max_disp2, all_ok) = match &self.pool {
            None => integrate_range(
                (dt, alpha, domain),
                (pos, vel, omega, rot, force, torque),
                (inv_mass, inv_inertia, fixity, external),
                ref_pos,
                self.list.check.max_disp2(),
            ),
            Some(pool) => pool.install(|| {
                // A few chunks per thread, so that none waits long for the last; each disk is
                // integrated alone, so the cut does not change the result.
                let chunk = n.div_ceil(4 * pool.current_num_threads()).max(256);
                (
                    pos.par_chunks_mut(chunk),
                    vel.par_chunks_mut(chunk),
                    omega.par_chunks_mut(chunk),
                    rot.par_chunks_mut(chunk),
                    force.par_chunks_mut(chunk),
                    torque.par_chunks_mut(chunk),
                )
                    .into_par_iter()
                    .enumerate()
                    .map(|(c, state)| {
                        let r = c * chunk..(c * chunk + state.0.len());
                        let ref_pos = if track { &ref_pos[r.clone()] } else { &[] };
                        let fixity = fixity.map(|f| &f[r.clone()]);
                        let consts = (&inv_mass[r.clone()], &inv_inertia[r.clone()], fixity, &external[r]);
                        integrate_range((dt, alpha, domain), state, consts, ref_pos, 0.0)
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

/// The disks' state an integration pass changes: positions, velocities, angular
/// velocities, rotations, and forces and torques (damped in place).
type State<'a> = (&'a mut [Vec2], &'a mut [Vec2], &'a mut [f64], &'a mut [f64], &'a mut [Vec2], &'a mut [f64]);

/// What it reads: inverse masses and inertias, fixities (`None` when every disk is free)
/// and external forces.
type Consts<'a> = (&'a [f64], &'a [f64], Option<&'a [Fixity]>, &'a [Vec2]);

/// The integration of [`ReferenceEngine::integrate`] over a range of disks, with the
/// external forces and local damping `alpha`: returns the largest squared displacement
/// from `ref_pos` (if tracked, i.e. not empty) with `max_disp2`, and whether every disk
/// passed the check.
#[inline]
pub(crate) fn integrate_range(
    params: (f64, f64, (Vec2, Vec2)),
    state: State<'_>,
    consts: Consts<'_>,
    ref_pos: &[Vec2],
    max_disp2: f64,
) -> (f64, bool) {
    let n = state.0.len();
    let tracked = !ref_pos.is_empty();
    // One loop per case, so that none tests anything loop-invariant.
    let damped = params.1 > 0.0;
    let fix = consts.2.map_or(&[][..], |f| &f[..n]);
    macro_rules! run {
        ($fixed:literal, $damped:literal, $track:literal) => {
            integrate_loop::<$fixed, $damped, $track>(params, state, consts, fix, ref_pos, max_disp2)
        };
    }
    match (consts.2.is_some(), damped, tracked) {
        (false, false, false) => run!(false, false, false),
        (false, false, true) => run!(false, false, true),
        (false, true, false) => run!(false, true, false),
        (false, true, true) => run!(false, true, true),
        (true, false, false) => run!(true, false, false),
        (true, false, true) => run!(true, false, true),
        (true, true, false) => run!(true, true, false),
        (true, true, true) => run!(true, true, true),
    }
}

/// The loop of [`integrate_range`]: `FIXED` when some degree of freedom may be prescribed
/// (`fixity` then holds every disk's), `DAMPED` when the local damping is on, `TRACK` when
/// displacements are tracked.
// `x - x` is meant: zero exactly when `x` is finite.
#[allow(clippy::eq_op)]
#[inline(always)]
fn integrate_loop<const FIXED: bool, const DAMPED: bool, const TRACK: bool>(
    (dt, alpha, (lo, hi)): (f64, f64, (Vec2, Vec2)),
    (pos, vel, omega, rot, force, torque): State<'_>,
    (inv_mass, inv_inertia, _, external): Consts<'_>,
    fixity: &[Fixity],
    ref_pos: &[Vec2],
    mut max_disp2: f64,
) -> (f64, bool) {
    let n = pos.len();
    let (vel, omega, rot, force, torque) =
        (&mut vel[..n], &mut omega[..n], &mut rot[..n], &mut force[..n], &mut torque[..n]);
    let (inv_mass, inv_inertia, external) = (&inv_mass[..n], &inv_inertia[..n], &external[..n]);
    let ref_pos = if TRACK { &ref_pos[..n] } else { &[] };
    let fixity = if FIXED { &fixity[..n] } else { &[] };
    // The check of `World::check_particle` without branches: `x - x` is zero for a finite
    // `x` and NaN otherwise, so `probe` stays zero while every value is finite; the
    // positions' bounds are compared with the domain at the end. The first failure is
    // reported by that check.
    let (mut probe, mut probe_w) = (Vec2::zeros(), 0.0);
    let (mut xmin, mut xmax) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
    for i in 0..n {
        let fix = if FIXED { fixity[i] } else { Fixity::FREE };
        let (v0, w0) = (vel[i], omega[i]);
        let (f, t) = disk_load::<DAMPED>(alpha, (force[i], external[i], torque[i]), (v0, w0), fix);
        force[i] = f;
        torque[i] = t;
        let (inv_m, inv_i) = (inv_mass[i], inv_inertia[i]);
        let vx = v0.x + f.x * inv_m * dt;
        let vy = v0.y + f.y * inv_m * dt;
        let w1 = w0 + inv_i * t * dt;
        let v = Vec2::new(if fix.x { v0.x } else { vx }, if fix.y { v0.y } else { vy });
        let w = if fix.rotation { w0 } else { w1 };
        vel[i] = v;
        omega[i] = w;
        let x = pos[i] + v * dt;
        pos[i] = x;
        rot[i] += w * dt;
        probe += (x - x) + (v - v);
        probe_w += w - w;
        xmin = Vec2::new(if x.x < xmin.x { x.x } else { xmin.x }, if x.y < xmin.y { x.y } else { xmin.y });
        xmax = Vec2::new(if xmax.x < x.x { x.x } else { xmax.x }, if xmax.y < x.y { x.y } else { xmax.y });
        if TRACK {
            // `f64::max` without its NaN handling: the displacement is never NaN here unless
            // the check failed, and a NaN is skipped either way.
            let d2 = (x - ref_pos[i]).norm_squared();
            if d2 > max_disp2 {
                max_disp2 = d2;
            }
        }
    }
    let finite = probe.x == 0.0 && probe.y == 0.0 && probe_w == 0.0;
    let inside = xmin.x >= lo.x && xmin.y >= lo.y && xmax.x <= hi.x && xmax.y <= hi.y;
    (max_disp2, finite && inside)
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
        self.statics = None;
        &mut self.world
    }

    fn step(&mut self) -> Result<()> {
        self.run(1)
    }

    fn run(&mut self, n: u64) -> Result<()> {
        let steps = |e: &mut Self| (0..n).try_for_each(|_| e.step_here());
        match self.pool.clone() {
            // The steps on the pool: the calling thread hands them over once, instead of
            // once per parallel part (each hand-over wakes a sleeping thread).
            Some(pool) => pool.install(|| steps(self)),
            None => steps(self),
        }
    }
}

impl ReferenceEngine {
    /// One step, on the calling thread or (inside the pool) on the pool.
    fn step_here(&mut self) -> Result<()> {
        let rebuilt = self.list.needs_rebuild(&self.world);
        if rebuilt {
            self.list.rebuild(&self.world);
        }
        let n = self.world.particles.len();
        if rebuilt || self.slots.needs_prepare(n) {
            let w = &self.world;
            let parallel = self.pool.is_some();
            self.slots.prepare(&self.list.pairs, &w.bonds, &self.list.wall_pairs, n, &w.contacts, parallel);
        }
        let pool = self.pool.as_deref();
        self.world.compute_forces_slots(&mut self.slots, &self.list.wall_pairs, pool)?;
        self.integrate()?;
        self.world.advance_walls_and_clock();
        Ok(())
    }
}
