//! The Rapier engine: rapier2d-f64 holds the disks as rigid bodies and integrates them, and
//! its BVH broad phase detects the pairs that may touch; the shared force layer of [`World`]
//! supplies every force.
//!
//! - *Bodies*: each disk a dynamic rigid body with explicit disk mass properties (`m`,
//!   `m r^2 / 2`) and no collider, in a `RigidBodySet`. Each step Rapier's integrators move
//!   each body under the load we hand it (`RigidBodyForces::integrate`, then
//!   `RigidBodyVelocity::integrate`): the symplectic Euler step (`v += f * inv_m * dt`,
//!   `x += v * dt`) that `PhysicsPipeline::step` takes with one substep, zero gravity and no
//!   damping, and the reference engine's, bit for bit. The pipeline itself is not run on the
//!   bodies: for bodies without contacts or joints its islands, change tracking and solver
//!   set-up cost about 1,000 instructions per body and step and change nothing
//!   (docs/RAPIER.md; `tests/engine_agreement.rs` checks that the pipeline and this step give
//!   the same bits). Our walls move themselves.
//! - *Detection*: a Rapier world with a sensor collider per disk (ball) and per wall (thin
//!   cuboid), with no bodies, put at the current poses and stepped with `dt = 0` (detection
//!   only). The pairs of its intersection graph closer than the skin are the candidate
//!   pairs, kept until a disk has moved half the skin (or a disk and a wall together the
//!   skin): the criterion of the reference engine's Verlet list, so no pair touches before
//!   it is a candidate.
//!
//! [`detect`] is the detection world's part of a step, [`transfer`] the integration: the
//! loads handed to Rapier's integrators and the disks read back.

mod detect;
mod transfer;

use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::*;

use super::{Engine, EngineKind, Isa};
use crate::dynamics::stages::lap;
use crate::dynamics::{PairSlots, StageTimes, World};
use crate::error::Result;
use crate::math::{vec2, Vec2};
use crate::model::Model;
use crate::neighbour::SkinCheck;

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

/// The detection world: everything Rapier's pipeline needs to step.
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
    /// An empty world with room for `colliders` colliders: Rapier's arenas double when full
    /// and write every free entry, so an arena grown one insert at a time holds up to twice
    /// the memory it needs (21 MB more at 100,000 disks).
    fn new(params: IntegrationParameters, colliders: usize) -> Self {
        Physics {
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::with_capacity(colliders),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        }
    }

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
}

/// The disks' rigid bodies, which Rapier's integrators move.
struct Bodies {
    bodies: RigidBodySet,
    /// Empty: a body's mass properties are its additional ones, computed against no collider.
    colliders: ColliderSet,
}

impl Bodies {
    /// Computes body `h`'s mass properties (inverse mass and inertia) from its additional
    /// ones, as the pipeline does for a body inserted or changed.
    fn update_mass(&mut self, h: RigidBodyHandle) {
        self.bodies[h].recompute_mass_properties_from_colliders(&self.colliders);
    }
}

/// The Rapier-based engine.
pub struct RapierEngine {
    world: World,
    /// The disks' bodies; Rapier's integrators move them.
    dynamics: Bodies,
    /// The disks' and walls' colliders; Rapier detects their pairs.
    detection: Physics,
    disk_bodies: Vec<RigidBodyHandle>,
    disk_colliders: Vec<ColliderHandle>,
    wall_colliders: Vec<ColliderHandle>,
    /// The walls' lengths as their colliders have them, and the colliders' half thickness.
    wall_lengths: Vec<f64>,
    wall_thickness: f64,
    /// Collider arena index -> disk index, or `WALL_TAG | wall`.
    lut: Vec<u32>,
    /// When the candidates must be detected again: the reference engine's criterion.
    check: SkinCheck,
    pairs: Vec<u64>,
    wall_pairs: Vec<u64>,
    /// The candidates with their shear history, for the force layer.
    slots: PairSlots,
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
    /// Whether some disk has a prescribed degree of freedom or an external force.
    general: bool,
    detections: u64,
    /// The instruction set our part of the step runs on.
    isa: Isa,
    /// The stages' times, when they are timed.
    stages: Option<StageTimes>,
}

impl RapierEngine {
    /// Builds the engine for `model` (validated here): one rigid body per disk, one
    /// collider per disk and wall, and a first detection.
    pub fn new(model: &Model) -> Result<Self> {
        Ok(Self::from_world(World::new(model)?))
    }

    /// Continues the simulation `world` (e.g. restored from a checkpoint): Rapier's bodies
    /// and colliders are built at its disks' and walls' current state.
    pub fn from_world(world: World) -> Self {
        let p = &world.particles;
        let n = p.len();
        let rmin = p.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let rmean = if n > 0 { p.radius.iter().sum::<f64>() / n as f64 } else { 1e-3 };
        let skin = world.settings.skin.unwrap_or(if rmin.is_finite() { 0.5 * rmin } else { 1e-3 });
        let mut dynamics = Bodies { bodies: RigidBodySet::with_capacity(n), colliders: ColliderSet::new() };
        let mut detection = Physics::new(
            IntegrationParameters {
                dt: 0.0,
                // Scales the BVH's fat margin (0.04 L): it must be the particle scale, or every
                // disk becomes a candidate of hundreds of others.
                length_unit: rmean,
                // Each collider's box is loosened by half of it: two disks closer than the skin
                // have overlapping boxes, so their pair is in the graph.
                normalized_prediction_distance: skin / rmean,
                ..IntegrationParameters::default()
            },
            n + world.walls.len(),
        );
        // A BVH leaf is refitted only when its disk leaves the leaf's margin: 12.5 % of the
        // disk's size instead of 0.04 L refits fewer leaves, for a few more candidates.
        detection.broad_phase.adaptive_change_detection_margin = true;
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
                .build();
            let h = dynamics.bodies.insert(rb);
            dynamics.update_mass(h);
            // An empty arena hands out its slots in order, and no body is ever removed: a
            // body's arena index is its disk's, which the passes over the arena use.
            assert_eq!(h.into_raw_parts().0 as usize, i, "Rapier's arena numbered a body out of order");
            disk_bodies.push(h);
            let ch = detection.colliders.insert(sensor(ColliderBuilder::ball(p.radius[i]), i as u32));
            register(&mut lut, ch, i as u32);
            disk_colliders.push(ch);
        }
        let thickness = 1e-3 * if rmin.is_finite() { rmin } else { 1e-3 };
        let mut wall_colliders = Vec::with_capacity(world.walls.len());
        for (k, wall) in world.walls.iter().enumerate() {
            let tag = WALL_TAG | k as u32;
            let ch = detection.colliders.insert(sensor(ColliderBuilder::cuboid(0.5 * wall.length(), thickness), tag));
            register(&mut lut, ch, tag);
            wall_colliders.push(ch);
        }
        let wall_lengths = world.walls.iter().map(|wall| wall.length()).collect();
        let p = &world.particles;
        let mut engine = RapierEngine {
            known_radius: p.radius.clone(),
            known_mass: p.mass.clone(),
            known_inertia: p.inertia.clone(),
            world,
            dynamics,
            detection,
            disk_bodies,
            disk_colliders,
            wall_lengths,
            wall_thickness: thickness,
            wall_colliders,
            lut,
            check: SkinCheck::new(skin),
            pairs: Vec::new(),
            wall_pairs: Vec::new(),
            slots: PairSlots::default(),
            unsorted: Vec::new(),
            bucket: Vec::new(),
            dirty: false,
            general: false,
            detections: 0,
            isa: Isa::detect(),
            stages: None,
        };
        engine.general = engine.world.particles.is_general();
        engine.detect();
        engine
    }

    /// The skin (m): pairs closer than this at the last detection are candidates.
    pub fn skin(&self) -> f64 {
        self.check.skin()
    }

    /// How many times Rapier's collision detection ran.
    pub fn detections(&self) -> u64 {
        self.detections
    }

    /// The number of candidate pairs (disk-disk, disk-wall) of the last detection.
    pub fn candidate_pairs(&self) -> (usize, usize) {
        (self.pairs.len(), self.wall_pairs.len())
    }
}

/// A sensor collider of ours with its lookup tag; sensors report pairs without ever
/// producing a response, and detection between colliders without bodies must be allowed.
fn sensor(builder: ColliderBuilder, tag: u32) -> Collider {
    builder.density(0.0).sensor(true).active_collision_types(ActiveCollisionTypes::all()).user_data(tag as u128).build()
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
        self.check.mark_stale();
        // The contact store, the bonds or the disks may change: take the slots anew.
        self.slots.invalidate();
        &mut self.world
    }

    fn time_stages(&mut self, on: bool) {
        self.stages = on.then(StageTimes::default);
    }

    fn stage_times(&self) -> Option<&StageTimes> {
        self.stages.as_ref()
    }

    fn step(&mut self) -> Result<()> {
        let isa = self.isa;
        isa.run(
            #[inline(always)]
            || self.step_here(),
        )
    }
}

impl RapierEngine {
    /// The instruction set our part of the step runs on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Runs our part of the steps on `isa` (the baseline where this processor lacks it).
    pub fn set_isa(&mut self, isa: Isa) {
        self.isa = isa.or_baseline();
    }

    /// One step.
    #[inline(always)]
    fn step_here(&mut self) -> Result<()> {
        if let Some(t) = self.stages.as_mut() {
            t.start();
        }
        if std::mem::take(&mut self.dirty) {
            self.push_changes();
            self.general = self.world.particles.is_general();
        }
        // Teleported or grown disks count as moved: the check recomputes after `world_mut`.
        let w = &self.world;
        let detected = self.check.needs_rebuild(&w.particles.pos, &w.particles.radius, &w.walls);
        if detected {
            self.detect();
        }
        lap!(self.stages, "detection (Rapier)");
        let w = &self.world;
        let n = w.particles.len();
        if detected || self.slots.needs_prepare(n) {
            self.slots.prepare(&self.pairs, &self.wall_pairs, w, false);
        }
        lap!(self.stages, "slots");
        self.world.compute_forces_slots(&mut self.slots, &self.wall_pairs, None, self.stages.as_mut())?;
        self.integrate()?;
        lap!(self.stages, "integration (Rapier's integrators)");
        self.world.advance_walls_and_clock();
        lap!(self.stages, "wall motion");
        if let Some(t) = self.stages.as_mut() {
            t.end_step();
        }
        Ok(())
    }
}
