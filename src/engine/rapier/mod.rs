//! The Rapier engine: rapier2d-f64 finds the candidate pairs (its BVH broad phase); the
//! shared force layer of [`World`] supplies every force.
//!
//! Each disk is a dynamic rigid body with a ball collider and explicit disk mass properties
//! (`m`, `m r^2 / 2`, collider density 0); each wall a kinematic velocity-based body with a
//! thin cuboid collider over its segment, kept at our wall's pose. Every collider is a
//! sensor, so Rapier never responds to a contact (sensors are the cheapest way: one boolean
//! intersection test per pair, no manifolds, no solver contacts). With one substep, zero
//! gravity, no damping and no velocity caps, Rapier's step is exactly the symplectic Euler
//! step of the reference engine (`v += f * inv_m * dt`, `x += v * dt`).
//!
//! Rapier's pair set after a step describes the poses before it. The prediction distance
//! (half the smallest radius, or `settings.skin`) covers every pair that touches at the new
//! poses as long as no pair's relative displacement in a step exceeds it; this is checked
//! every step, and when it does not hold a detection-only (`dt = 0`) step refreshes the pair
//! set at the current poses, so no contact is ever missed.

use rapier2d_f64::math::{Real, Vector};
use rapier2d_f64::prelude::*;

use super::{Engine, EngineKind};
use crate::dynamics::World;
use crate::error::Result;
use crate::math::{vec2, Vec2};
use crate::model::Model;

/// Tag bit of a wall in the collider lookup table.
const WALL_TAG: u32 = 1 << 31;
/// No collider of ours.
const NONE: u32 = u32::MAX;

#[inline]
fn to_rapier(v: Vec2) -> Vector {
    Vector::new(v.x, v.y)
}

#[inline]
fn from_rapier(v: Vector) -> Vec2 {
    vec2(v.x, v.y)
}

/// Everything Rapier needs to step.
struct Physics {
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
}

impl Physics {
    fn step(&mut self) {
        self.pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// A detection-only step: fills the pair set for the current poses; nothing moves.
    fn refresh(&mut self) {
        let dt = self.params.dt;
        self.params.dt = 0.0;
        self.step();
        self.params.dt = dt;
    }
}

/// The Rapier-based engine.
pub struct RapierEngine {
    world: World,
    physics: Physics,
    disk_bodies: Vec<RigidBodyHandle>,
    disk_colliders: Vec<ColliderHandle>,
    wall_bodies: Vec<RigidBodyHandle>,
    /// Collider arena index -> disk index, or `WALL_TAG | wall`.
    lut: Vec<u32>,
    pairs: Vec<u64>,
    wall_pairs: Vec<u64>,
    /// Scratch of the bucket sort of `pairs`: the unsorted keys and the bucket starts.
    unsorted: Vec<u64>,
    bucket: Vec<u32>,
    /// Set by `world_mut`: the disks may differ from Rapier's bodies, so the next step
    /// compares them (without it, nothing can have changed and the comparison is skipped).
    dirty: bool,
    /// The radii and mass properties as last handed to Rapier (positions and velocities
    /// are compared with Rapier's bodies themselves).
    known_radius: Vec<f64>,
    known_mass: Vec<f64>,
    known_inertia: Vec<f64>,
    refreshes: u64,
}

impl RapierEngine {
    /// Builds the engine for `model` (validated here): one rigid body per disk and wall,
    /// then a detection-only step so the first force evaluation has its pairs.
    pub fn new(model: &Model) -> Result<Self> {
        Ok(Self::from_world(World::new(model)?))
    }

    /// Continues the simulation `world` (e.g. restored from a checkpoint): Rapier's bodies
    /// are built at its disks' and walls' current state.
    pub fn from_world(world: World) -> Self {
        let p = &world.particles;
        let n = p.len();
        let rmin = p.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let rmean = if n > 0 { p.radius.iter().sum::<f64>() / n as f64 } else { 1e-3 };
        let prediction = world.settings.skin.unwrap_or(if rmin.is_finite() { 0.5 * rmin } else { 1e-3 });
        let params = IntegrationParameters {
            dt: world.dt(),
            // Scales the BVH's fat margin (0.04 L): it must be the particle scale, or every
            // disk becomes a candidate of hundreds of others.
            length_unit: rmean,
            normalized_prediction_distance: prediction / rmean,
            // The number of substeps: one makes the step exactly symplectic Euler at dt.
            num_solver_iterations: 1,
            num_internal_pgs_iterations: 1,
            max_ccd_substeps: 0,
            // The default caps the speed at 400 L m/s, silently.
            normalized_max_linear_velocity: Real::MAX,
            ..IntegrationParameters::default()
        };

        let mut physics = Physics {
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        };
        // A BVH leaf is refitted only when its disk leaves the leaf's margin: 12.5 % of the
        // disk's size instead of 0.04 L refits far fewer leaves as the disks jiggle, for a
        // few more candidate pairs (measured: about 9 % fewer instructions per step).
        physics.broad_phase.adaptive_change_detection_margin = true;
        let mut lut = Vec::new();
        let register = |lut: &mut Vec<u32>, ch: ColliderHandle, tag: u32| {
            let k = ch.into_raw_parts().0 as usize;
            if lut.len() <= k {
                lut.resize(k + 1, NONE);
            }
            lut[k] = tag;
        };
        let (mut disk_bodies, mut disk_colliders) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let rb = RigidBodyBuilder::dynamic()
                .translation(to_rapier(p.pos[i]))
                .linvel(to_rapier(p.vel[i]))
                .angvel(p.omega[i])
                .additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass[i], p.inertia[i]))
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0)
                .ccd_enabled(false)
                // Otherwise |omega| is clamped to (pi/4)/dt.
                .allow_fast_rotation(true)
                .user_data(i as u128)
                .build();
            let h = physics.bodies.insert(rb);
            let co = ColliderBuilder::ball(p.radius[i])
                .density(0.0)
                .friction(0.0)
                .restitution(0.0)
                .sensor(true)
                .user_data(i as u128)
                .build();
            let ch = physics.colliders.insert_with_parent(co, h, &mut physics.bodies);
            register(&mut lut, ch, i as u32);
            disk_bodies.push(h);
            disk_colliders.push(ch);
        }
        let thickness = 1e-3 * if rmin.is_finite() { rmin } else { 1e-3 };
        let mut wall_bodies = Vec::with_capacity(world.walls.len());
        for (k, wall) in world.walls.iter().enumerate() {
            let d = wall.b - wall.a;
            let rb = RigidBodyBuilder::kinematic_velocity_based()
                .translation(to_rapier(wall.midpoint()))
                .rotation(d.y.atan2(d.x))
                .linvel(to_rapier(wall.velocity))
                .can_sleep(false)
                .user_data(WALL_TAG as u128 | k as u128)
                .build();
            let h = physics.bodies.insert(rb);
            let co = ColliderBuilder::cuboid(0.5 * d.norm(), thickness)
                .density(0.0)
                .sensor(true)
                .user_data(WALL_TAG as u128 | k as u128)
                .build();
            let ch = physics.colliders.insert_with_parent(co, h, &mut physics.bodies);
            register(&mut lut, ch, WALL_TAG | k as u32);
            wall_bodies.push(h);
        }
        physics.refresh();
        let p = &world.particles;
        RapierEngine {
            known_radius: p.radius.clone(),
            known_mass: p.mass.clone(),
            known_inertia: p.inertia.clone(),
            world,
            physics,
            disk_bodies,
            disk_colliders,
            wall_bodies,
            lut,
            pairs: Vec::new(),
            wall_pairs: Vec::new(),
            unsorted: Vec::new(),
            bucket: Vec::new(),
            dirty: false,
            refreshes: 0,
        }
    }

    /// Rapier's prediction distance (m): pairs closer than this at the poses of the last
    /// detection are candidates.
    pub fn prediction_distance(&self) -> f64 {
        self.physics.params.prediction_distance()
    }

    /// How many detection-only steps were run: those needed because a pair moved more than the prediction distance in one
    /// step (or the disks were changed through `world_mut`).
    pub fn refreshes(&self) -> u64 {
        self.refreshes
    }

    /// The number of candidate pairs (disk-disk, disk-wall) of the last step.
    pub fn candidate_pairs(&self) -> (usize, usize) {
        (self.pairs.len(), self.wall_pairs.len())
    }

    /// Hands disks changed through `world_mut` (teleported, resized, re-massed) to Rapier;
    /// returns true if any was.
    fn push_changes(&mut self) -> bool {
        let p = &self.world.particles;
        let mut changed = false;
        for i in 0..p.len() {
            let rb = &self.physics.bodies[self.disk_bodies[i]];
            let kinematics = p.pos[i] != from_rapier(rb.translation())
                || p.vel[i] != from_rapier(rb.linvel())
                || p.omega[i] != rb.angvel();
            let mass = p.mass[i] != self.known_mass[i] || p.inertia[i] != self.known_inertia[i];
            let radius = p.radius[i] != self.known_radius[i];
            if !(kinematics || mass || radius) {
                continue;
            }
            changed = true;
            let rb = &mut self.physics.bodies[self.disk_bodies[i]];
            if kinematics {
                rb.set_translation(to_rapier(p.pos[i]), false);
                rb.set_linvel(to_rapier(p.vel[i]), false);
                rb.set_angvel(p.omega[i], false);
            }
            if mass {
                rb.set_additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass[i], p.inertia[i]), false);
                self.known_mass[i] = p.mass[i];
                self.known_inertia[i] = p.inertia[i];
            }
            if radius {
                self.physics.colliders[self.disk_colliders[i]].set_shape(SharedShape::ball(p.radius[i]));
                self.known_radius[i] = p.radius[i];
            }
        }
        changed
    }

    /// The candidate pairs of the last detection, as sorted keys of the force layer.
    /// Rapier lists them in its graph's order; a bucket sort on the first disk (then a
    /// sort of each disk's few partners) is linear, where a comparison sort of every key
    /// cost as much as the force computation.
    fn collect_pairs(&mut self) {
        self.unsorted.clear();
        self.wall_pairs.clear();
        let n = self.world.particles.len();
        self.bucket.clear();
        self.bucket.resize(n + 1, 0);
        let lut = &self.lut;
        for (c1, c2, _) in self.physics.narrow_phase.intersection_pairs() {
            let a = lut[c1.into_raw_parts().0 as usize];
            let b = lut[c2.into_raw_parts().0 as usize];
            match (a & WALL_TAG != 0, b & WALL_TAG != 0) {
                (false, false) => {
                    let (i, j) = (a.min(b), a.max(b));
                    self.bucket[i as usize + 1] += 1;
                    self.unsorted.push(((i as u64) << 32) | j as u64);
                }
                (false, true) => self.wall_pairs.push((((b & !WALL_TAG) as u64) << 32) | a as u64),
                (true, false) => self.wall_pairs.push((((a & !WALL_TAG) as u64) << 32) | b as u64),
                (true, true) => {}
            }
        }
        for i in 0..n {
            self.bucket[i + 1] += self.bucket[i];
        }
        self.pairs.clear();
        self.pairs.resize(self.unsorted.len(), 0);
        // Scatter with `bucket[i]` as the fill cursor of disk i: afterwards it holds the end of
        // bucket i, which is the start of bucket i + 1.
        for &key in &self.unsorted {
            let slot = &mut self.bucket[(key >> 32) as usize];
            self.pairs[*slot as usize] = key;
            *slot += 1;
        }
        let mut start = 0;
        for i in 0..n {
            let end = self.bucket[i] as usize;
            if end - start > 1 {
                self.pairs[start..end].sort_unstable();
            }
            start = end;
        }
        self.wall_pairs.sort_unstable();
    }

    /// Replaces every disk's user force and torque by ours; prescribed degrees of freedom
    /// get none, so their velocity persists. `iter_mut` marks every body modified at once,
    /// which is cheaper than one lookup (and one modified-list check) per disk.
    fn write_forces(&mut self) {
        let w = &self.world;
        let p = &w.particles;
        for (_, rb) in self.physics.bodies.iter_mut() {
            let tag = rb.user_data as u32;
            if tag & WALL_TAG != 0 {
                continue;
            }
            let i = tag as usize;
            let fix = p.fixity[i];
            let mut f = w.force[i];
            if fix.x {
                f.x = 0.0;
            }
            if fix.y {
                f.y = 0.0;
            }
            let t = if fix.rotation { 0.0 } else { w.torque[i] };
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(to_rapier(f), false);
            rb.add_torque(t, false);
        }
    }

    /// Reads the integrated disks back and checks them; returns the largest disk speed.
    fn read_back(&mut self) -> Result<f64> {
        let dt = self.world.dt();
        let (lo, hi) = self.world.settings.domain;
        let p = &mut self.world.particles;
        let mut vmax2 = 0.0_f64;
        let mut all_ok = true;
        for i in 0..p.len() {
            let rb = &self.physics.bodies[self.disk_bodies[i]];
            let (x, v, w) = (from_rapier(rb.translation()), from_rapier(rb.linvel()), rb.angvel());
            p.pos[i] = x;
            p.vel[i] = v;
            p.omega[i] = w;
            p.rot[i] += w * dt;
            vmax2 = vmax2.max(v.norm_squared());
            // The check of `World::check_particle`, without branches; the first failure is
            // reported by that check below.
            all_ok &= x.x >= lo.x && x.y >= lo.y && x.x <= hi.x && x.y <= hi.y;
            all_ok &= x.x.is_finite() && x.y.is_finite() && v.x.is_finite() && v.y.is_finite();
            all_ok &= w.is_finite();
        }
        if !all_ok {
            // Report exactly what the per-disk check says, for the first disk that fails it.
            for i in 0..self.world.particles.len() {
                self.world.check_particle(i)?;
            }
        }
        Ok(vmax2.sqrt())
    }

    /// Puts Rapier's wall bodies at our walls' poses, moving at their velocities.
    fn sync_walls(&mut self) -> f64 {
        let mut vmax = 0.0_f64;
        for (wall, &h) in self.world.walls.iter().zip(&self.wall_bodies) {
            let rb = &mut self.physics.bodies[h];
            rb.set_translation(to_rapier(wall.midpoint()), false);
            rb.set_linvel(to_rapier(wall.velocity), false);
            vmax = vmax.max(wall.velocity.norm());
        }
        vmax
    }
}

impl Engine for RapierEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Rapier
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn world_mut(&mut self) -> &mut World {
        self.dirty = true;
        &mut self.world
    }

    fn step(&mut self) -> Result<()> {
        if std::mem::take(&mut self.dirty) && self.push_changes() {
            self.sync_walls();
            self.physics.refresh();
            self.refreshes += 1;
        }
        self.collect_pairs();
        self.world.compute_forces(&self.pairs, &self.wall_pairs)?;
        self.write_forces();
        self.physics.step();
        let v_disk = self.read_back()?;
        self.world.advance_walls_and_clock();
        let v_wall = self.sync_walls();
        // The pair set describes the poses before this step: it holds every pair touching
        // now only if no pair moved more than the prediction distance relative to each other.
        let dt = self.world.dt();
        if (2.0 * v_disk).max(v_disk + v_wall) * dt > self.physics.params.prediction_distance() {
            self.physics.refresh();
            self.refreshes += 1;
        }
        Ok(())
    }
}
