//! Disks stored as a structure of arrays.

use crate::error::{check_finite, check_positive, Error, Result};
use crate::math::Vec2;
use serde::{Deserialize, Serialize};

use super::GroupId;

/// Which degrees of freedom of a disk are prescribed: a fixed degree of freedom keeps the
/// velocity it was given (zero for a clamped disk) and ignores forces.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fixity {
    /// x velocity prescribed.
    pub x: bool,
    /// y velocity prescribed.
    pub y: bool,
    /// angular velocity prescribed.
    pub rotation: bool,
}

impl Fixity {
    /// Every degree of freedom free.
    pub const FREE: Fixity = Fixity { x: false, y: false, rotation: false };
    /// Every degree of freedom prescribed.
    pub const FIXED: Fixity = Fixity { x: true, y: true, rotation: true };

    /// True when nothing is prescribed.
    pub fn is_free(&self) -> bool {
        !(self.x || self.y || self.rotation)
    }
}

/// The disks of a model or of a running world, one entry per disk in each array.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ParticleSet {
    /// Centre positions (m).
    pub pos: Vec<Vec2>,
    /// Velocities (m/s); in a running world, at the half step `t - dt/2`.
    pub vel: Vec<Vec2>,
    /// Rotation angles (rad).
    pub rot: Vec<f64>,
    /// Angular velocities (rad/s).
    pub omega: Vec<f64>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Masses (kg per metre of thickness); possibly scaled, see `density_scaling`.
    pub mass: Vec<f64>,
    /// Moments of inertia (kg m^2 per metre of thickness).
    pub inertia: Vec<f64>,
    /// Group of each disk, a key of the pair table.
    pub group: Vec<GroupId>,
    /// Prescribed degrees of freedom.
    pub fixity: Vec<Fixity>,
    /// Constant external force on each disk (N/m), e.g. a normal load.
    pub external_force: Vec<Vec2>,
}

impl ParticleSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The number of disks.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when some disk has a prescribed degree of freedom or an external force.
    pub fn is_general(&self) -> bool {
        self.fixity.iter().any(|f| !f.is_free()) || self.external_force.iter().any(|f| *f != Vec2::zeros())
    }

    /// True when there are no disks.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a disk at rest of radius `r` and density `rho` (a disk of unit thickness: mass
    /// `rho pi r^2`, inertia `m r^2 / 2`) and returns its index.
    pub fn add_disk(&mut self, pos: Vec2, r: f64, rho: f64, group: GroupId) -> usize {
        let m = rho * std::f64::consts::PI * r * r;
        self.pos.push(pos);
        self.vel.push(Vec2::zeros());
        self.rot.push(0.0);
        self.omega.push(0.0);
        self.radius.push(r);
        self.mass.push(m);
        self.inertia.push(0.5 * m * r * r);
        self.group.push(group);
        self.fixity.push(Fixity::FREE);
        self.external_force.push(Vec2::zeros());
        self.len() - 1
    }

    /// Sets the radius of disk `i`, keeping its density (mass and inertia follow).
    pub fn set_radius(&mut self, i: usize, r: f64) {
        let s = r / self.radius[i];
        self.radius[i] = r;
        self.mass[i] *= s * s;
        self.inertia[i] *= s * s * s * s;
    }

    /// Total area of the disks (m^2 per metre of thickness).
    pub fn area(&self) -> f64 {
        self.area_of(0..self.len())
    }

    /// Total area of disks `range` (m², per metre of thickness).
    pub fn area_of(&self, range: std::ops::Range<usize>) -> f64 {
        self.radius[range].iter().map(|r| std::f64::consts::PI * r * r).sum()
    }
}

impl ParticleSet {
    /// Checks the disks alone: one entry per disk in every array, positive radius, mass and
    /// inertia, finite positions, velocities, rotations and forces, and groups below
    /// `n_groups`. [`crate::model::Model::validate`] calls it, and so does a checkpoint when
    /// it is read.
    pub fn validate(&self, n_groups: usize) -> Result<()> {
        let p = self;
        let n = p.len();
        for (name, len) in [
            ("vel", p.vel.len()),
            ("rot", p.rot.len()),
            ("omega", p.omega.len()),
            ("radius", p.radius.len()),
            ("mass", p.mass.len()),
            ("inertia", p.inertia.len()),
            ("group", p.group.len()),
            ("fixity", p.fixity.len()),
            ("external_force", p.external_force.len()),
        ] {
            if len != n {
                return Err(Error::invalid(
                    format!("particles.{name}"),
                    format!("{len} entries"),
                    format!("{n} entries, one per disk"),
                ));
            }
        }
        for i in 0..n {
            check_positive(format!("particles[{i}].radius"), p.radius[i])?;
            check_positive(format!("particles[{i}].mass"), p.mass[i])?;
            check_positive(format!("particles[{i}].inertia"), p.inertia[i])?;
            for (c, v) in [
                ("pos.x", p.pos[i].x),
                ("pos.y", p.pos[i].y),
                ("vel.x", p.vel[i].x),
                ("vel.y", p.vel[i].y),
                ("rot", p.rot[i]),
                ("omega", p.omega[i]),
                ("external_force.x", p.external_force[i].x),
                ("external_force.y", p.external_force[i].y),
            ] {
                check_finite(format!("particles[{i}].{c}"), v)?;
            }
            if p.group[i].index() >= n_groups {
                return Err(Error::invalid(format!("particles[{i}].group"), p.group[i].0, format!("< {}", n_groups)));
            }
        }
        Ok(())
    }
}
