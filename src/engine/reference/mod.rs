//! The hand-written reference engine: a Verlet neighbour list on a cell grid and
//! central-difference (leapfrog) integration.

use std::sync::Arc;

use rayon::prelude::*;

use super::{Engine, EngineKind, Isa};
use crate::dynamics::stages::lap;
use crate::dynamics::{disk_energy, disk_load, BlockSum, PairSlots, StageTimes, World, BLOCK};
use crate::error::Result;
use crate::math::{from_lanes, lanes, Lanes, Vec2};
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
    /// The instruction set the steps run on.
    isa: Isa,
    /// The stages' times, when they are timed.
    stages: Option<StageTimes>,
}

/// The disks' constants of the integration, kept between steps.
#[derive(Clone, Debug)]
struct Statics {
    /// Whether some disk has a prescribed degree of freedom or an external force.
    general: bool,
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
        Self::from_world_with_threads(World::new(model)?, threads)
    }

    /// Continues the simulation `world` on `threads` threads ([`Self::with_threads`]).
    pub fn from_world_with_threads(world: World, threads: usize) -> Result<Self> {
        let mut e = Self::from_world(world);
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
            isa: Isa::detect(),
            stages: None,
        }
    }

    /// The number of threads the engine runs on.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// The instruction set the steps run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Runs the steps on `isa` (the baseline where this processor lacks it): every
    /// instruction set gives the same bits, which the tests check.
    pub fn set_isa(&mut self, isa: Isa) {
        self.isa = isa.or_baseline();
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
    #[inline(always)]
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
            general: !fixity.iter().all(Fixity::is_free) || external.iter().any(|f| *f != Vec2::zeros()),
            inv_mass: p.mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: p.inertia.iter().map(|i| 1.0 / i).collect(),
        });
        let (inv_mass, inv_inertia) = (&statics.inv_mass[..n], &statics.inv_inertia[..n]);
        let fixity = if statics.general { Some(fixity) } else { None };
        let (force, torque) = (&mut w.force[..n], &mut w.torque[..n]);
        let (acc_force, acc_torque) = (&mut w.acc_force[..n], &mut w.acc_torque[..n]);
        let domain = w.settings.domain;
        // Empty when the list is missing or stale: a rebuild or recomputation is due anyway.
        let ref_pos = self.list.check.ref_pos(n);
        let track = !ref_pos.is_empty();
        let max0 = self.list.check.max_disp2();
        // Block by block (each disk is integrated alone; the blocks fix the order of the
        // energy sums), on the pool's threads if there is one.
        let block = |b: usize, (pos, vel, omega, rot, force, torque): State<'_>, acc: Sums<'_>| {
            let r = b * BLOCK..(b * BLOCK + pos.len());
            let ref_pos = if track { &ref_pos[r.clone()] } else { &[] };
            let fixity = fixity.map(|f| &f[r.clone()]);
            let consts = (&inv_mass[r.clone()], &inv_inertia[r.clone()], fixity, &external[r]);
            integrate_range((dt, alpha, domain), (pos, vel, omega, rot, force, torque), acc, consts, ref_pos, max0)
        };
        let (mut max_disp2, mut all_ok, mut energy) = (max0, true, BlockSum::<2>::default());
        let mut join = |b: Integrated| {
            max_disp2 = max_disp2.max(b.max_disp2);
            all_ok &= b.ok;
            energy.add(b.energy);
            energy.close();
        };
        match &self.pool {
            None => {
                for b in 0..n.div_ceil(BLOCK) {
                    let r = b * BLOCK..((b + 1) * BLOCK).min(n);
                    let state = (&mut pos[r.clone()], &mut vel[r.clone()], &mut omega[r.clone()]);
                    let state =
                        (state.0, state.1, state.2, &mut rot[r.clone()], &mut force[r.clone()], &mut torque[r.clone()]);
                    join(block(b, state, (&mut acc_force[r.clone()], &mut acc_torque[r])));
                }
            }
            Some(pool) => pool
                .install(|| {
                    (
                        (pos.par_chunks_mut(BLOCK), vel.par_chunks_mut(BLOCK), omega.par_chunks_mut(BLOCK)),
                        (rot.par_chunks_mut(BLOCK), force.par_chunks_mut(BLOCK), torque.par_chunks_mut(BLOCK)),
                        (acc_force.par_chunks_mut(BLOCK), acc_torque.par_chunks_mut(BLOCK)),
                    )
                        .into_par_iter()
                        .enumerate()
                        .map(|(b, ((pos, vel, omega), (rot, force, torque), acc))| {
                            block(b, (pos, vel, omega, rot, force, torque), acc)
                        })
                        .collect::<Vec<_>>()
                })
                .into_iter()
                .for_each(join),
        }
        let [damping, input] = energy.total();
        w.energy.damping += 0.5 * dt * damping;
        w.energy.external_work += 0.5 * dt * input;
        w.acc_dirty = false;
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
/// velocities, rotations, and the forces and torques that moved them (damped).
type State<'a> = (&'a mut [Vec2], &'a mut [Vec2], &'a mut [f64], &'a mut [f64], &'a mut [Vec2], &'a mut [f64]);

/// The force loops' sums on each disk (force, torque), read and zeroed by the pass.
type Sums<'a> = (&'a mut [Vec2], &'a mut [f64]);

/// What it reads: inverse masses and inertias, fixities (`None` when every disk is free)
/// and external forces.
type Consts<'a> = (&'a [f64], &'a [f64], Option<&'a [Fixity]>, &'a [Vec2]);

/// What the integration of one block of disks found: the largest squared displacement from
/// the neighbour list's positions (at least the one it started with), whether every disk
/// passed the check, and its `[damping, external]` energy sums (`disk_energy`).
struct Integrated {
    max_disp2: f64,
    ok: bool,
    energy: [f64; 2],
}

/// The integration of [`ReferenceEngine::integrate`] over one block of disks, with the
/// external forces and local damping `alpha`; `ref_pos` empty when displacements are not
/// tracked. `fixity` is `None` when every disk is free and none has an external force.
#[inline(always)]
fn integrate_range(
    params: (f64, f64, (Vec2, Vec2)),
    state: State<'_>,
    sums: Sums<'_>,
    consts: Consts<'_>,
    ref_pos: &[Vec2],
    max_disp2: f64,
) -> Integrated {
    let n = state.0.len();
    let tracked = !ref_pos.is_empty();
    // One loop per case, so that none tests anything loop-invariant.
    let damped = params.1 > 0.0;
    let fix = consts.2.map_or(&[][..], |f| &f[..n]);
    macro_rules! run {
        ($general:literal, $damped:literal, $track:literal) => {
            integrate_loop::<$general, $damped, $track>(params, state, sums, consts, fix, ref_pos, max_disp2)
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

/// The loop of [`integrate_range`]: `GENERAL` when some degree of freedom may be prescribed
/// or loaded from outside (`fixity` then holds every disk's), `DAMPED` when the local damping
/// is on, `TRACK` when displacements are tracked.
// `x - x` is meant: zero exactly when `x` is finite.
#[allow(clippy::eq_op)]
#[inline(always)]
fn integrate_loop<const GENERAL: bool, const DAMPED: bool, const TRACK: bool>(
    (dt, alpha, (lo, hi)): (f64, f64, (Vec2, Vec2)),
    (pos, vel, omega, rot, force, torque): State<'_>,
    (acc_force, acc_torque): Sums<'_>,
    (inv_mass, inv_inertia, _, external): Consts<'_>,
    fixity: &[Fixity],
    ref_pos: &[Vec2],
    mut max_disp2: f64,
) -> Integrated {
    let n = pos.len();
    let (vel, omega, rot, force, torque) =
        (&mut vel[..n], &mut omega[..n], &mut rot[..n], &mut force[..n], &mut torque[..n]);
    let (acc_force, acc_torque) = (&mut acc_force[..n], &mut acc_torque[..n]);
    let (inv_mass, inv_inertia, external) = (&inv_mass[..n], &inv_inertia[..n], &external[..n]);
    let ref_pos = if TRACK { &ref_pos[..n] } else { &[] };
    let fixity = if GENERAL { &fixity[..n] } else { &[] };
    // The check of `World::check_particle` without branches: a position outside the domain
    // or not a number (a velocity that is not makes the position not one) fails the
    // comparisons, and `w - w` is zero for a finite angular velocity and NaN otherwise. The
    // first failure is reported by that check.
    let (lo, hi, step) = (lanes(lo), lanes(hi), Lanes::splat(dt));
    let (mut inside, mut probe_w) = (lo.simd_le(lo), 0.0);
    let mut energy = [0.0; 2];
    for i in 0..n {
        let fix = if GENERAL { fixity[i] } else { Fixity::FREE };
        let (v0, w0) = (vel[i], omega[i]);
        let ext = if GENERAL { external[i] } else { Vec2::zeros() };
        let sums = (acc_force[i], ext, acc_torque[i]);
        acc_force[i] = Vec2::zeros();
        acc_torque[i] = 0.0;
        let (f, t) = disk_load::<DAMPED>(alpha, sums, (v0, w0), fix);
        force[i] = f;
        torque[i] = t;
        let (inv_m, inv_i) = (inv_mass[i], inv_inertia[i]);
        let v1 = lanes(v0) + lanes(f) * Lanes::splat(inv_m) * step;
        let w1 = w0 + inv_i * t * dt;
        let v = if GENERAL {
            let (v0, v1) = (lanes(v0).to_array(), v1.to_array());
            Lanes::new([if fix.x { v0[0] } else { v1[0] }, if fix.y { v0[1] } else { v1[1] }])
        } else {
            v1
        };
        let w = if fix.rotation { w0 } else { w1 };
        let v = from_lanes(v);
        vel[i] = v;
        omega[i] = w;
        let [damping, input] = disk_energy::<GENERAL, DAMPED>(sums, (f, t), (v0, v), (w0, w), fix);
        energy[0] += damping;
        energy[1] += input;
        let x = lanes(pos[i]) + lanes(v) * step;
        pos[i] = from_lanes(x);
        rot[i] += w * dt;
        inside = inside & x.simd_ge(lo) & x.simd_le(hi);
        probe_w += w - w;
        if TRACK {
            // `f64::max` without its NaN handling: the displacement is never NaN here unless
            // the check failed, and a NaN is skipped either way.
            let [dx, dy] = (x - lanes(ref_pos[i])).to_array();
            let d2 = dx * dx + dy * dy;
            if d2 > max_disp2 {
                max_disp2 = d2;
            }
        }
    }
    Integrated { max_disp2, ok: inside.all() && probe_w == 0.0, energy }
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

    fn time_stages(&mut self, on: bool) {
        self.stages = on.then(StageTimes::default);
    }

    fn stage_times(&self) -> Option<&StageTimes> {
        self.stages.as_ref()
    }

    fn run(&mut self, n: u64) -> Result<()> {
        let steps = |e: &mut Self| {
            let isa = e.isa;
            isa.run(
                #[inline(always)]
                || {
                    for _ in 0..n {
                        e.step_here()?;
                    }
                    Ok(())
                },
            )
        };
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
    #[inline(always)]
    fn step_here(&mut self) -> Result<()> {
        if let Some(t) = self.stages.as_mut() {
            t.start();
        }
        let rebuilt = self.list.needs_rebuild(&self.world);
        if rebuilt {
            self.list.rebuild(&self.world);
        }
        lap!(self.stages, "neighbour list");
        let n = self.world.particles.len();
        if rebuilt || self.slots.needs_prepare(n) {
            let w = &self.world;
            let parallel = self.pool.is_some();
            self.slots.prepare(&self.list.pairs, &self.list.wall_pairs, w, parallel);
        }
        lap!(self.stages, "slots");
        let pool = self.pool.as_deref();
        self.world.compute_forces_slots(&mut self.slots, &self.list.wall_pairs, pool, self.stages.as_mut())?;
        self.integrate()?;
        lap!(self.stages, "integration and damping");
        self.world.advance_walls_and_clock();
        lap!(self.stages, "wall motion");
        if let Some(t) = self.stages.as_mut() {
            t.end_step();
        }
        Ok(())
    }
}
