//! The engine-independent running state of a model ([`World`]) and the force layer both
//! engines call each step: contact laws, bonds with breakage, wall contacts, damping, wall
//! control and the stability checks.

mod bonds;
mod disk_load;
mod energy;
mod forces;
mod parallel;
mod serial;
mod slots;
pub mod stages;
mod timestep;

pub use bonds::{BondBreak, BondSet};
pub(crate) use disk_load::{disk_energy, disk_load};
pub use energy::{largest_balance_error, EnergyBudget, EnergyColumns, EnergyLedger};
pub(crate) use energy::{BlockSum, BLOCK};
pub(crate) use slots::PairSlots;
pub use stages::StageTimes;
pub use timestep::{critical_step, dashpot_factor, scale_density, stiffness_sums, DensityScaling};

use serde::{Deserialize, Serialize};

use crate::contact::spring_energy;
use crate::contact::store::{split_key, ContactStore};
use crate::error::{Error, Result};
use crate::math::Vec2;
use crate::model::{Group, GroupId, Model, PairTable, ParticleSet, Settings, Span, TimeStep, Wall, WallControl};
use crate::neighbour::{wall_pairs_within, CellGrid};

/// What acted on one wall during the last step.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WallLoad {
    /// Total contact force the disks exert on the wall (N/m).
    pub force: Vec2,
    /// Number of disks touching it.
    pub contacts: usize,
    /// Sum of the normal stiffness of those contacts (N/m), for the servo gain.
    pub kn_sum: f64,
}

/// How the time step was chosen.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// The step used (s).
    pub dt: f64,
    /// The critical estimate `min sqrt(m/k)` with the model's masses (s).
    pub critical: f64,
    /// The disk that sets the estimate.
    pub critical_particle: usize,
    /// Density scaling, if it was used.
    pub density_scaling: Option<DensityScaling>,
}

/// One active contact, for outputs and pictures.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactRecord {
    /// First disk, or the wall for a wall contact.
    pub a: usize,
    /// Second disk.
    pub b: usize,
    /// True when `a` is a wall.
    pub wall: bool,
    /// Contact point (m).
    pub point: Vec2,
    /// Unit normal from `a` to `b`.
    pub normal: Vec2,
    /// Normal force (N/m, compression positive).
    pub normal_force: f64,
    /// Shear force (N/m).
    pub shear_force: f64,
}

/// The state of a running simulation, shared by both engines. Engines own how the disks
/// move (neighbour search and integration); everything else is here. It serializes whole
/// (checkpoints), but for the scratch stores a step refills.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    /// Groups of the model.
    pub groups: Vec<Group>,
    /// Pair parameters; may be changed between steps (e.g. friction on after packing).
    pub pairs: PairTable,
    /// Disks: positions at time `t`, velocities at `t - dt/2`.
    pub particles: ParticleSet,
    /// Bonds and their break log.
    pub bonds: BondSet,
    /// Walls at time `t`; their controls may be changed between steps.
    pub walls: Vec<Wall>,
    /// What acted on each wall in the last force computation.
    pub wall_loads: Vec<WallLoad>,
    /// Active disk-disk contacts (not bonded pairs).
    pub contacts: ContactStore,
    /// Active wall contacts, keyed `(wall << 32) | disk`.
    pub wall_contacts: ContactStore,
    /// Force on each disk from the last computation, damping included (N/m).
    pub force: Vec<Vec2>,
    /// Torque on each disk (N m / m).
    pub torque: Vec<f64>,
    /// Settings of the model.
    pub settings: Settings,
    /// The time step and how it was chosen.
    pub step_info: StepInfo,
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// The energy exchanged so far (docs/MODEL.md §3.6).
    #[serde(default)]
    pub energy: EnergyLedger,
    /// The force and torque the force loops add up on each disk this step: zero between
    /// steps (the pass over the disks that reads them zeroes them), so no separate pass clears
    /// them; empty until the first step.
    #[serde(skip)]
    pub(crate) acc_force: Vec<Vec2>,
    #[serde(skip)]
    pub(crate) acc_torque: Vec<f64>,
    /// Set while the accumulators may hold a step's sums: from the force loops until the
    /// pass over the disks has read them.
    #[serde(skip)]
    pub(crate) acc_dirty: bool,
    /// The contact stores the next step writes, swapped with the current ones.
    #[serde(skip)]
    pub(crate) next_contacts: ContactStore,
    #[serde(skip)]
    pub(crate) next_wall_contacts: ContactStore,
}

impl World {
    /// Validates `model`, chooses the time step and creates the bonds.
    pub fn new(model: &Model) -> Result<World> {
        model.validate()?;
        let mut particles = model.particles.clone();
        let bonds = BondSet::new(&model.bonds, &particles.pos);
        let mut touching = Vec::new();
        CellGrid::default().pairs_within(&particles.pos, &particles.radius, 0.0, &mut touching);
        let mut wall_keys = Vec::new();
        wall_pairs_within(&model.walls, &particles.pos, &particles.radius, 0.0, &mut wall_keys);
        let wall_touching: Vec<(usize, GroupId)> = wall_keys
            .iter()
            .map(|&k| {
                let (w, i) = split_key(k);
                (i, model.walls[w].group)
            })
            .collect();
        let k = stiffness_sums(&particles, &model.pairs, &bonds, &touching, &wall_touching);
        let (critical, critical_particle) = critical_step(&particles.mass, &k);
        let s = &model.settings;
        let safety = s.safety * dashpot_factor(&model.pairs, &model.bonds);
        let (dt, density_scaling) = match s.time_step {
            TimeStep::Auto => (safety * critical, None),
            TimeStep::Fixed(dt) if s.density_scaling => (dt, Some(scale_density(&mut particles, &k, dt, safety))),
            TimeStep::Fixed(dt) => {
                if dt > critical {
                    return Err(Error::invalid(
                        "settings.time_step",
                        dt,
                        format!(
                            "<= the critical estimate {critical:.4e} s set by particle {critical_particle} \
                             (recommended {:.4e} s = safety x estimate), or enable density scaling",
                            safety * critical
                        ),
                    ));
                }
                (dt, None)
            }
        };
        let n = particles.len();
        Ok(World {
            groups: model.groups.clone(),
            pairs: model.pairs.clone(),
            particles,
            bonds,
            walls: model.walls.clone(),
            wall_loads: vec![WallLoad::default(); model.walls.len()],
            contacts: ContactStore::default(),
            wall_contacts: ContactStore::default(),
            force: vec![Vec2::zeros(); n],
            torque: vec![0.0; n],
            settings: model.settings.clone(),
            step_info: StepInfo { dt, critical, critical_particle, density_scaling },
            time: 0.0,
            step: 0,
            energy: EnergyLedger::default(),
            acc_force: Vec::new(),
            acc_torque: Vec::new(),
            acc_dirty: false,
            next_contacts: ContactStore::default(),
            next_wall_contacts: ContactStore::default(),
        })
    }

    /// The time step (s).
    #[inline]
    pub fn dt(&self) -> f64 {
        self.step_info.dt
    }

    /// The length wall `w`'s force is spread over (m).
    pub fn wall_span(&self, w: usize) -> f64 {
        let wall = &self.walls[w];
        match wall.span {
            Span::Own => wall.length(),
            Span::Fixed(l) => l,
            Span::Between(a, b) => {
                let (wa, wb) = (&self.walls[a], &self.walls[b]);
                (wb.midpoint() - wa.midpoint()).dot(&wa.inward).abs()
            }
        }
    }

    /// The compressive stress on wall `w` (Pa): the disks' force along its outward normal
    /// over its span.
    pub fn wall_stress(&self, w: usize) -> f64 {
        -self.wall_loads[w].force.dot(&self.walls[w].inward) / self.wall_span(w)
    }

    /// Sets wall `w`'s control; a servo starts with no integral.
    pub fn set_wall_control(&mut self, w: usize, control: WallControl) {
        self.walls[w].control = control;
        self.walls[w].servo_integral = 0.0;
    }

    /// Applies the wall controls to the loads of this step and moves the walls by one step;
    /// then advances the clock. Both engines call this after integrating the disks.
    #[inline]
    pub fn advance_walls_and_clock(&mut self) {
        let dt = self.dt();
        for w in 0..self.walls.len() {
            let v = match self.walls[w].control {
                WallControl::Fixed => Vec2::zeros(),
                WallControl::Velocity(v) => v,
                WallControl::Servo(s) => {
                    let area = self.wall_span(w);
                    let load = self.wall_loads[w];
                    let k = match s.stiffness_per_length {
                        Some(k) => k * area,
                        None if load.contacts > 0 => load.kn_sum,
                        None => self.pairs.max_kn_of(self.walls[w].group),
                    };
                    let gain = s.alpha * area / (k * dt);
                    let error = self.wall_stress(w) - s.target_stress;
                    let wanted = match s.integral_time {
                        Some(ti) => gain * (error + self.walls[w].servo_integral / ti),
                        None => gain * error,
                    };
                    let speed = wanted.clamp(-s.max_speed, s.max_speed);
                    // The integral stops while the speed is capped, so it cannot wind up.
                    if s.integral_time.is_some() && speed == wanted {
                        self.walls[w].servo_integral += error * dt;
                    }
                    // Too much stress: move out, along -inward.
                    let v = -speed * self.walls[w].inward;
                    // Only when carried, so that a plain servo's bits (zeros' signs) stay.
                    if s.carry_velocity == Vec2::zeros() {
                        v
                    } else {
                        v + s.carry_velocity
                    }
                }
            };
            self.walls[w].velocity = v;
            // The disks push the wall with the load's force; the wall does the opposite
            // work on them as it moves.
            self.energy.wall_work -= self.wall_loads[w].force.dot(&v) * dt;
            self.walls[w].translate(v * dt);
        }
        self.time += dt;
        self.step += 1;
    }

    /// Checks disk `i` after integration: finite and inside the domain.
    #[inline]
    pub fn check_particle(&self, i: usize) -> Result<()> {
        let p = &self.particles;
        let (x, v) = (p.pos[i], p.vel[i]);
        let (lo, hi) = self.settings.domain;
        if !(x.x.is_finite() && x.y.is_finite() && v.x.is_finite() && v.y.is_finite() && p.omega[i].is_finite()) {
            return Err(self.unstable(
                i,
                "its position or velocity is not a number",
                "the time step is too large for the stiffness and mass (take a smaller one), or an input is not finite",
            ));
        }
        if x.x < lo.x || x.y < lo.y || x.x > hi.x || x.y > hi.y {
            return Err(self.unstable(
                i,
                &format!("it left the domain at ({:.4e}, {:.4e}) m", x.x, x.y),
                "it was ejected: reduce the time step or the loading rate, add damping, or enlarge settings.domain if it may travel that far",
            ));
        }
        Ok(())
    }

    pub(crate) fn unstable(&self, i: usize, what: &str, hint: &str) -> Error {
        Error::Unstable {
            particle: i,
            step: self.step,
            time: self.time,
            what: what.to_string(),
            hint: hint.to_string(),
        }
    }

    /// Kinetic energy (J/m) with the stored (half-step) velocities.
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| 0.5 * p.mass[i] * p.vel[i].norm_squared() + 0.5 * p.inertia[i] * p.omega[i] * p.omega[i])
            .sum()
    }

    /// Root-mean-square translational speed of the disks (m/s), weighted by mass: a measure
    /// of rest that a free rattler spinning in its pore does not spoil.
    pub fn rms_speed(&self) -> f64 {
        let p = &self.particles;
        let (mut mv2, mut m) = (0.0, 0.0);
        for i in 0..p.len() {
            mv2 += p.mass[i] * p.vel[i].norm_squared();
            m += p.mass[i];
        }
        if m > 0.0 {
            (mv2 / m).sqrt()
        } else {
            0.0
        }
    }

    /// Elastic energy stored in the springs (J/m): contacts, wall contacts, intact bonds, and
    /// broken bonds pressed together as contacts. A dashpot's share of a normal force is not
    /// the spring's, but at the moment of a record it is small and the normal force is
    /// taken whole.
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.particles;
        let mut e = 0.0;
        for (k, &key) in self.contacts.keys.iter().enumerate() {
            let (i, j) = split_key(key);
            let c = self.pairs.get(p.group[i], p.group[j]);
            e += spring_energy(c.kn, c.ks, self.contacts.fn_[k], self.contacts.fs[k]);
        }
        for (k, &key) in self.wall_contacts.keys.iter().enumerate() {
            let (w, i) = split_key(key);
            let c = self.pairs.get(p.group[i], self.walls[w].group);
            e += spring_energy(c.kn, c.ks, self.wall_contacts.fn_[k], self.wall_contacts.fs[k]);
        }
        let b = &self.bonds;
        for k in 0..b.len() {
            let (kn, ks) = if b.broken[k] {
                let c = self.pairs.get(p.group[b.i[k] as usize], p.group[b.j[k] as usize]);
                (c.kn, c.ks)
            } else {
                (b.params[k].kn, b.params[k].ks)
            };
            e += spring_energy(kn, ks, b.fn_[k], b.fs[k]);
        }
        e
    }

    /// The energy budget now: the ledger with the kinetic and elastic energy.
    pub fn energy_budget(&self) -> EnergyBudget {
        EnergyBudget { ledger: self.energy, kinetic: self.kinetic_energy(), elastic: self.elastic_energy() }
    }

    /// The unbalanced-force ratio: the mean size of the disks' net force without damping
    /// over the mean size of the contact forces (disk-disk and disk-wall), after a step; zero
    /// without contacts. Near zero at equilibrium, it tells a quasi-static state. The net
    /// force is the stored damped force with the damping undone, at the velocity the damping
    /// saw (`v - f dt / m`); prescribed degrees of freedom carry reactions and are left out.
    pub fn unbalanced_force_ratio(&self) -> f64 {
        let p = &self.particles;
        let (alpha, dt) = (self.settings.local_damping, self.dt());
        let net: f64 = (0..p.len())
            .map(|i| {
                let (f, fix) = (self.force[i], p.fixity[i]);
                let before = p.vel[i] - f * (dt / p.mass[i]);
                let fx = if fix.x { 0.0 } else { crate::contact::undamped(alpha, f.x, before.x) };
                let fy = if fix.y { 0.0 } else { crate::contact::undamped(alpha, f.y, before.y) };
                fx.hypot(fy)
            })
            .sum();
        let stores = [&self.contacts, &self.wall_contacts];
        let contacts: usize = stores.iter().map(|s| s.len()).sum();
        let force: f64 = stores.iter().flat_map(|s| s.fn_.iter().zip(&s.fs)).map(|(n, t)| n.hypot(*t)).sum();
        if contacts == 0 || force == 0.0 {
            return 0.0;
        }
        (net / p.len() as f64) / (force / contacts as f64)
    }

    /// Total linear momentum (kg m/s per metre).
    pub fn momentum(&self) -> Vec2 {
        let p = &self.particles;
        (0..p.len()).fold(Vec2::zeros(), |acc, i| acc + p.mass[i] * p.vel[i])
    }

    /// Every active contact with its geometry, for outputs and pictures.
    pub fn contact_records(&self) -> Vec<ContactRecord> {
        let p = &self.particles;
        let mut out = Vec::with_capacity(self.contacts.len() + self.wall_contacts.len());
        for (k, &key) in self.contacts.keys.iter().enumerate() {
            let (i, j) = split_key(key);
            let d = p.pos[j] - p.pos[i];
            let dist = d.norm();
            let n = d / dist;
            let overlap = p.radius[i] + p.radius[j] - dist;
            out.push(ContactRecord {
                a: i,
                b: j,
                wall: false,
                point: p.pos[i] + (p.radius[i] - 0.5 * overlap) * n,
                normal: n,
                normal_force: self.contacts.fn_[k],
                shear_force: self.contacts.fs[k],
            });
        }
        for (k, &key) in self.wall_contacts.keys.iter().enumerate() {
            let (w, i) = split_key(key);
            let q = self.walls[w].closest_point(p.pos[i]);
            let d = p.pos[i] - q;
            out.push(ContactRecord {
                a: w,
                b: i,
                wall: true,
                point: q,
                normal: d / d.norm(),
                normal_force: self.wall_contacts.fn_[k],
                shear_force: self.wall_contacts.fs[k],
            });
        }
        out
    }

    /// The current disks and walls as a model (e.g. a packed specimen to start another run
    /// from), with velocities; bonds and contact history are not carried over, and masses are
    /// the ones in use (scaled, if density scaling was on).
    pub fn to_model(&self) -> Model {
        let mut m = Model::new(self.groups.clone(), self.pairs.clone());
        m.particles = self.particles.clone();
        m.walls = self.walls.clone();
        m.settings = self.settings.clone();
        m
    }
}
