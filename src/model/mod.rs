//! The engine-independent description of a simulation: disks, groups, the pair table,
//! bonds, walls and the run settings. Both engines start from one [`Model`].

mod bond;
mod pair_table;
mod particles;
mod wall;

pub use bond::{BondParams, BondSpec};
pub use pair_table::{ContactParams, PairTable};
pub use particles::{Fixity, ParticleSet};
pub use wall::{Servo, Span, Wall, WallControl};

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_non_negative, check_positive, Error, Result};
use crate::math::Vec2;

/// The four walls of a box made by [`Model::add_box_walls`]: their indices in
/// [`Model::walls`] (and in a `World`'s walls). The bottom and top walls are the platens of
/// a biaxial test, the left and right ones its sides.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoxWalls {
    /// The wall along the bottom, its normal pointing up (+y).
    pub bottom: usize,
    /// The wall along the top, its normal pointing down (-y).
    pub top: usize,
    /// The wall along the left side, its normal pointing right (+x).
    pub left: usize,
    /// The wall along the right side, its normal pointing left (-x).
    pub right: usize,
}

impl BoxWalls {
    /// The four indices in the order [`Model::add_box_walls`] makes them: bottom, top,
    /// left, right.
    pub fn all(self) -> [usize; 4] {
        [self.bottom, self.top, self.left, self.right]
    }
}

/// The index of a particle or wall group in the pair table.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct GroupId(pub u16);

impl GroupId {
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A named group of disks or walls sharing a density and pair-table rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Group {
    /// Name for outputs and errors ("soil", "bag", "wall", ...).
    pub name: String,
    /// Density of its disks (kg/m^3); unused for walls.
    pub density: f64,
}

/// How the time step is chosen.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TimeStep {
    /// `safety` times the critical estimate.
    Auto,
    /// A given step (s); an error if above the critical estimate, unless density scaling
    /// is on, in which case masses are scaled so that it is stable.
    Fixed(f64),
}

/// Run settings shared by both engines.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Time step choice.
    pub time_step: TimeStep,
    /// Safety factor on the critical time step (0 < s <= 0.8).
    pub safety: f64,
    /// Local (Cundall) damping coefficient alpha (0 = off; PFC legacy 0.7).
    pub local_damping: f64,
    /// Scale masses so that a [`TimeStep::Fixed`] step is stable (quasi-static runs only).
    pub density_scaling: bool,
    /// Verlet skin of the neighbour list (m); `None` = half the smallest radius.
    pub skin: Option<f64>,
    /// Disks leaving this box (lower-left, upper-right corners) make the run unstable.
    pub domain: (Vec2, Vec2),
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            time_step: TimeStep::Auto,
            safety: 0.8,
            local_damping: 0.0,
            density_scaling: false,
            skin: None,
            domain: (Vec2::new(-1e3, -1e3), Vec2::new(1e3, 1e3)),
        }
    }
}

/// A complete description of a simulation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    /// Groups, indexed by [`GroupId`].
    pub groups: Vec<Group>,
    /// Contact parameters of every pair of groups.
    pub pairs: PairTable,
    /// The disks.
    pub particles: ParticleSet,
    /// Bonds, created at the disks' initial positions.
    pub bonds: Vec<BondSpec>,
    /// Rigid walls.
    pub walls: Vec<Wall>,
    /// Run settings.
    pub settings: Settings,
}

impl Model {
    /// An empty model with the given groups and their pair table.
    pub fn new(groups: Vec<Group>, pairs: PairTable) -> Self {
        Model {
            groups,
            pairs,
            particles: ParticleSet::new(),
            bonds: Vec::new(),
            walls: Vec::new(),
            settings: Settings::default(),
        }
    }

    /// Adds a disk of group `g` (density from the group) and returns its index.
    pub fn add_disk(&mut self, pos: Vec2, r: f64, g: GroupId) -> usize {
        let rho = self.groups[g.index()].density;
        self.particles.add_disk(pos, r, rho, g)
    }

    /// Adds a wall and returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.walls.len() - 1
    }

    /// Adds four walls around the box `[x0, x1] x [y0, y1]`, each `extend` longer at both
    /// ends, in the order bottom, top, left, right; returns their indices by name. Each side
    /// wall's stress is spread over the distance between bottom and top, and each end wall's
    /// over the distance between left and right.
    pub fn add_box_walls(&mut self, x0: f64, x1: f64, y0: f64, y1: f64, extend: f64, g: GroupId) -> Result<BoxWalls> {
        if !(x1 > x0) {
            return Err(Error::invalid("box.x1", x1, format!("> x0 = {x0} (the walls must enclose an area)")));
        }
        if !(y1 > y0) {
            return Err(Error::invalid("box.y1", y1, format!("> y0 = {y0} (the walls must enclose an area)")));
        }
        let n = self.walls.len();
        let (ex, ey) = (extend, extend);
        let v = Vec2::new;
        self.add_wall(Wall::new("bottom", v(x0 - ex, y0), v(x1 + ex, y0), v(0.0, 1.0), g));
        self.add_wall(Wall::new("top", v(x0 - ex, y1), v(x1 + ex, y1), v(0.0, -1.0), g));
        self.add_wall(Wall::new("left", v(x0, y0 - ey), v(x0, y1 + ey), v(1.0, 0.0), g));
        self.add_wall(Wall::new("right", v(x1, y0 - ey), v(x1, y1 + ey), v(-1.0, 0.0), g));
        self.walls[n].span = Span::Between(n + 2, n + 3);
        self.walls[n + 1].span = Span::Between(n + 2, n + 3);
        self.walls[n + 2].span = Span::Between(n, n + 1);
        self.walls[n + 3].span = Span::Between(n, n + 1);
        Ok(BoxWalls { bottom: n, top: n + 1, left: n + 2, right: n + 3 })
    }

    /// Looks a group up by name.
    pub fn group(&self, name: &str) -> Option<GroupId> {
        self.groups.iter().position(|g| g.name == name).map(|i| GroupId(i as u16))
    }

    /// Checks the whole model; every engine calls this before it starts.
    pub fn validate(&self) -> Result<()> {
        let names: Vec<String> = self.groups.iter().map(|g| g.name.clone()).collect();
        if self.pairs.n_groups() != self.groups.len() {
            return Err(Error::invalid(
                "pairs",
                format!("{} groups", self.pairs.n_groups()),
                format!("a table for the model's {} groups", self.groups.len()),
            ));
        }
        for (k, g) in self.groups.iter().enumerate() {
            check_non_negative(format!("groups[{k}].density"), g.density)?;
        }
        self.pairs.validate(&names)?;
        self.particles.validate(self.groups.len())?;
        let p = &self.particles;
        let n = p.len();
        for i in 0..n {
            let (lo, hi) = self.settings.domain;
            let x = p.pos[i];
            if x.x < lo.x || x.y < lo.y || x.x > hi.x || x.y > hi.y {
                return Err(Error::invalid(
                    format!("particles[{i}].pos"),
                    format!("({}, {})", x.x, x.y),
                    "inside settings.domain",
                ));
            }
        }
        for (k, b) in self.bonds.iter().enumerate() {
            if b.i >= n || b.j >= n {
                return Err(Error::invalid(
                    format!("bonds[{k}]"),
                    format!("({}, {})", b.i, b.j),
                    format!("indices of existing disks (< {n})"),
                ));
            }
            if b.i == b.j {
                return Err(Error::invalid(
                    format!("bonds[{k}]"),
                    format!("({}, {})", b.i, b.j),
                    "two different disks",
                ));
            }
            b.params.validate(&format!("bonds[{k}].params"))?;
        }
        for (k, w) in self.walls.iter().enumerate() {
            for (c, v) in [("a.x", w.a.x), ("a.y", w.a.y), ("b.x", w.b.x), ("b.y", w.b.y)] {
                check_finite(format!("walls[{k}].{c}"), v)?;
            }
            if !(w.length() > 0.0) {
                return Err(Error::invalid(format!("walls[{k}].length"), w.length(), "> 0 (a wall must be a segment)"));
            }
            if !(w.inward.norm() > 0.5) {
                return Err(Error::invalid(format!("walls[{k}].inward"), format!("{:?}", w.inward), "a unit vector"));
            }
            if w.group.index() >= self.groups.len() {
                return Err(Error::invalid(format!("walls[{k}].group"), w.group.0, format!("< {}", self.groups.len())));
            }
            match w.span {
                Span::Between(i, j) if i >= self.walls.len() || j >= self.walls.len() => {
                    return Err(Error::invalid(
                        format!("walls[{k}].span"),
                        format!("between {i} and {j}"),
                        "indices of existing walls",
                    ));
                }
                Span::Fixed(l) => check_positive(format!("walls[{k}].span"), l)?,
                _ => {}
            }
            if let WallControl::Servo(s) = w.control {
                check_non_negative(format!("walls[{k}].servo.target_stress"), s.target_stress)?;
                if !(s.alpha > 0.0 && s.alpha <= 1.0) {
                    return Err(Error::invalid(format!("walls[{k}].servo.alpha"), s.alpha, "0 < alpha <= 1"));
                }
                check_positive(format!("walls[{k}].servo.max_speed"), s.max_speed)?;
                if let Some(k_s) = s.stiffness_per_length {
                    check_positive(format!("walls[{k}].servo.stiffness_per_length"), k_s)?;
                }
                if let Some(ti) = s.integral_time {
                    check_positive(format!("walls[{k}].servo.integral_time"), ti)?;
                }
                if !(s.carry_velocity.x.is_finite() && s.carry_velocity.y.is_finite()) {
                    return Err(Error::invalid(
                        format!("walls[{k}].servo.carry_velocity"),
                        format!("({}, {})", s.carry_velocity.x, s.carry_velocity.y),
                        "a finite velocity",
                    ));
                }
            }
        }
        let s = &self.settings;
        if !(s.safety > 0.0 && s.safety <= 0.8) {
            return Err(Error::invalid("settings.safety", s.safety, "0 < safety <= 0.8"));
        }
        if !(s.local_damping >= 0.0 && s.local_damping < 1.0) {
            return Err(Error::invalid("settings.local_damping", s.local_damping, "0 <= alpha < 1"));
        }
        if let TimeStep::Fixed(dt) = s.time_step {
            check_positive("settings.time_step", dt)?;
        }
        if let Some(skin) = s.skin {
            check_positive("settings.skin", skin)?;
        }
        Ok(())
    }
}
