//! What is worth drawing of a state: its disks, force chains, bonds, breaks and walls, with
//! a caption, and the part of the plane a picture shows.

use crate::dynamics::World;
use crate::lab::observe::Frame;
use crate::math::Vec2;

/// A disk of a scene.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SceneDisk {
    /// Centre (m).
    pub pos: Vec2,
    /// Radius (m).
    pub radius: f64,
    /// Index of its group.
    pub group: u16,
}

/// A bond of a scene.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SceneBond {
    /// Centre of the first disk (m).
    pub a: Vec2,
    /// Centre of the second disk (m).
    pub b: Vec2,
    /// Tension (N/m, positive in tension; 0 once broken).
    pub tension: f64,
    /// True once broken.
    pub broken: bool,
}

/// A compressive contact of a scene, as a segment of the force-chain network.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SceneContact {
    /// Centre of the first disk, or the contact point on a wall (m).
    pub a: Vec2,
    /// Centre of the second disk (m).
    pub b: Vec2,
    /// Normal force (N/m, compression positive).
    pub force: f64,
}

/// What a picture says about the moment it shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Caption {
    /// First line: the test and case.
    pub title: String,
    /// Simulated time (s).
    pub time: f64,
    /// Strain of the test (axial, tensile or wall travel), if it has one.
    pub strain: Option<f64>,
    /// Major principal stress (kPa), if the test has one.
    pub sigma1_kpa: Option<f64>,
    /// Minor principal stress (kPa), if the test has one.
    pub sigma2_kpa: Option<f64>,
}

/// What is worth drawing of a state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The disks.
    pub disks: Vec<SceneDisk>,
    /// Names of the groups, by index.
    pub group_names: Vec<String>,
    /// The bonds.
    pub bonds: Vec<SceneBond>,
    /// Where bonds broke (m).
    pub breaks: Vec<Vec2>,
    /// Compressive contacts, disk-disk and disk-wall.
    pub contacts: Vec<SceneContact>,
    /// Wall segments (m).
    pub walls: Vec<(Vec2, Vec2)>,
    /// The top of the tension colour scale (N/m): the largest tensile strength of the bonds.
    pub tension_scale: f64,
    /// The caption.
    pub caption: Caption,
}

impl Scene {
    /// The scene of `world`, captioned `title` and the world's time.
    pub fn from_world(world: &World, title: impl Into<String>) -> Scene {
        let p = &world.particles;
        let disks =
            (0..p.len()).map(|i| SceneDisk { pos: p.pos[i], radius: p.radius[i], group: p.group[i].0 }).collect();
        let b = &world.bonds;
        let bonds = (0..b.len())
            .map(|k| {
                let (i, j) = (b.i[k] as usize, b.j[k] as usize);
                SceneBond { a: p.pos[i], b: p.pos[j], tension: b.tension(k), broken: b.broken[k] }
            })
            .collect();
        let tension_scale = b.params.iter().map(|q| q.tensile_strength).fold(0.0, f64::max);
        let contacts = world
            .contact_records()
            .into_iter()
            .filter(|c| c.normal_force > 0.0)
            .map(|c| SceneContact {
                a: if c.wall { c.point } else { p.pos[c.a] },
                b: p.pos[c.b],
                force: c.normal_force,
            })
            .collect();
        Scene {
            disks,
            group_names: world.groups.iter().map(|g| g.name.clone()).collect(),
            bonds,
            breaks: b.breaks.iter().map(|x| x.position).collect(),
            contacts,
            walls: world.walls.iter().map(|w| (w.a, w.b)).collect(),
            tension_scale,
            caption: Caption { title: title.into(), time: world.time, ..Caption::default() },
        }
    }

    /// The scene of a lab test's frame, captioned with its test, case, strain and stresses.
    pub fn from_frame(frame: &Frame<'_>) -> Scene {
        let mut s = Scene::from_world(frame.world, format!("{} test, {}", frame.test.replace('_', " "), frame.case));
        s.caption.strain = Some(frame.strain);
        if frame.sigma1_kpa != 0.0 || frame.sigma2_kpa != 0.0 {
            s.caption.sigma1_kpa = Some(frame.sigma1_kpa);
            s.caption.sigma2_kpa = Some(frame.sigma2_kpa);
        }
        s
    }

    /// The box holding every disk (lower-left, upper-right corners, m); walls are left out
    /// (they are long). `None` without disks.
    pub fn extent(&self) -> Option<View> {
        let mut it = self.disks.iter();
        let d = it.next()?;
        let mut v = View { lo: d.pos.add_scalar(-d.radius), hi: d.pos.add_scalar(d.radius) };
        for d in it {
            v = v.union(&View { lo: d.pos.add_scalar(-d.radius), hi: d.pos.add_scalar(d.radius) });
        }
        Some(v)
    }

    /// Mean compressive contact force (N/m), 0 without contacts.
    pub fn mean_force(&self) -> f64 {
        if self.contacts.is_empty() {
            0.0
        } else {
            self.contacts.iter().map(|c| c.force).sum::<f64>() / self.contacts.len() as f64
        }
    }
}

/// The part of the plane a picture shows (m).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct View {
    /// Lower-left corner.
    pub lo: Vec2,
    /// Upper-right corner.
    pub hi: Vec2,
}

impl View {
    /// Width (m).
    pub fn width(&self) -> f64 {
        self.hi.x - self.lo.x
    }

    /// Height (m).
    pub fn height(&self) -> f64 {
        self.hi.y - self.lo.y
    }

    /// The smallest view holding both.
    pub fn union(&self, o: &View) -> View {
        View { lo: self.lo.inf(&o.lo), hi: self.hi.sup(&o.hi) }
    }

    /// The view grown by `fx` of its width on the left and right and `fy` of its height at
    /// the bottom and top.
    pub fn padded(&self, fx: f64, fy: f64) -> View {
        let d = Vec2::new(fx * self.width(), fy * self.height());
        View { lo: self.lo - d, hi: self.hi + d }
    }

    /// True if `o` lies inside.
    pub fn contains(&self, o: &View) -> bool {
        o.lo.x >= self.lo.x && o.lo.y >= self.lo.y && o.hi.x <= self.hi.x && o.hi.y <= self.hi.y
    }

    /// The view about the same centre with the width/height ratio `aspect`, grown (never
    /// shrunk) along one side.
    pub fn with_aspect(&self, aspect: f64) -> View {
        let c = 0.5 * (self.lo + self.hi);
        let (mut w, mut h) = (self.width(), self.height());
        if w / h < aspect {
            w = h * aspect;
        } else {
            h = w / aspect;
        }
        let d = Vec2::new(0.5 * w, 0.5 * h);
        View { lo: c - d, hi: c + d }
    }
}
