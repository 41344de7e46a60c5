//! The stack: two bags filled as the soilbag test fills them, one laid on the other, and the
//! four plates around them.

use std::ops::Range;

use super::{StackedShearConfig, LOWER_BAG, LOWER_SOIL, PLATES, SIDES, UPPER_BAG, UPPER_SOIL};
use crate::contact::store::split_key;
use crate::error::Result;
use crate::lab::bag::BagSpacing;
use crate::lab::bags::{add_bag, box_of};
use crate::lab::soilbag::build_soilbag;
use crate::math::{vec2, Vec2};
use crate::model::{BondParams, BondSpec, Group, Model, Span, TimeStep, Wall};
use crate::neighbour::CellGrid;

/// The stack as built, and where its parts are.
#[derive(Clone, Debug)]
pub struct StackedModel {
    /// The model: the lower bag's soil and disks, the upper bag's, then the plates.
    pub model: Model,
    /// The lower bag's disks (soil, then skin).
    pub lower: Range<usize>,
    /// The lower bag's skin.
    pub lower_skin: Range<usize>,
    /// The upper bag's disks (soil, then skin).
    pub upper: Range<usize>,
    /// The upper bag's skin.
    pub upper_skin: Range<usize>,
    /// The fixed base under the lower bag.
    pub base: usize,
    /// The top plate on the upper bag, on its servo.
    pub top: usize,
    /// The stop at the lower bag's right side.
    pub stop: usize,
    /// The pusher at the upper bag's left side: the upper frame's left wall when framed.
    pub pusher: usize,
    /// The lower frame's left wall and the upper frame's right wall, when framed (the stop
    /// and the pusher are the frames' other side walls).
    pub lower_left: Option<usize>,
    /// See `lower_left`.
    pub upper_right: Option<usize>,
    /// The bags' width as built (m): the span of the plates' stresses.
    pub width: f64,
    /// The mean diameter of the soil grains (m), for the servo's gain.
    pub mean_diameter: f64,
}

/// Builds the stack of bag type `bag` for vertical stress `sigma_v` (Pa): two bags filled as
/// the soilbag test fills them (their soil consolidated at `sigma_v`; the upper one from the
/// next seed), the upper laid on the lower, a base under the lower and a top plate on the
/// upper, both reaching far beyond the bags. The stop and the pusher stand clear while the
/// top plate loads the stack (so that the bags flatten freely); [`place_side_plates`] then
/// brings them to the bags.
pub fn build_stack(cfg: &StackedShearConfig, bag: BagSpacing, sigma_v: f64) -> Result<StackedModel> {
    cfg.validate()?;
    let one = cfg.bag_config(bag, sigma_v);
    let lower = build_soilbag(&one, sigma_v)?;
    let mut other = one.clone();
    other.soil.seed = one.soil.seed.wrapping_add(1);
    let upper = build_soilbag(&other, sigma_v)?;
    let (x0, x1, y0, y1) = box_of(&lower);
    let (u0, _, v0, _) = box_of(&upper);
    // The upper bag's bottom on the lower bag's top, a tenth of a bag disk's radius apart.
    let gap = 0.1 * one.bag_disk_radius;
    let shift = vec2(x0 - u0, y1 - v0 + gap);
    let density = one.soil.density;
    let groups = [("lower_soil", density), ("lower_bag", density), ("upper_soil", density), ("upper_bag", density)]
        .into_iter()
        .map(|(name, density)| Group { name: name.into(), density })
        .chain([Group { name: "plates".into(), density: 0.0 }, Group { name: "sides".into(), density: 0.0 }])
        .collect();
    let mut m = Model::new(groups, cfg.pairs());
    // The soilbag test's settings: with its density scaling, the time step the soil allows
    // and the bag disks made heavy enough for it when the world is made.
    m.settings = lower.model.settings.clone();
    if let (TimeStep::Fixed(a), TimeStep::Fixed(b)) = (lower.model.settings.time_step, upper.model.settings.time_step) {
        m.settings.time_step = TimeStep::Fixed(a.min(b));
    }
    let (lower_range, lower_skin) = add_bag(&mut m, &lower, Vec2::zeros(), LOWER_SOIL, LOWER_BAG);
    let (upper_range, upper_skin) = add_bag(&mut m, &upper, shift, UPPER_SOIL, UPPER_BAG);
    let (h, width) = (y1 - y0, x1 - x0);
    let top_y = y1 + h + gap;
    let reach = 2.0 * width;
    let mut wall = |name: &str, a: Vec2, b: Vec2, inward: Vec2, span: f64, group| {
        let mut w = Wall::new(name, a, b, inward, group);
        w.span = Span::Fixed(span);
        m.add_wall(w)
    };
    let base = wall("base", vec2(x0 - reach, y0), vec2(x1 + reach, y0), vec2(0.0, 1.0), width, PLATES);
    let top = wall("top", vec2(x0 - reach, top_y), vec2(x1 + reach, top_y), vec2(0.0, -1.0), width, PLATES);
    let stop = wall("stop", vec2(x1 + reach, y0), vec2(x1 + reach, y0 + h), vec2(-1.0, 0.0), h, SIDES);
    let pusher = wall("pusher", vec2(x0 - reach, y1), vec2(x0 - reach, top_y), vec2(1.0, 0.0), h, SIDES);
    let (lower_left, upper_right) = if cfg.framed {
        (
            Some(wall("lower_left", vec2(x0 - reach, y0), vec2(x0 - reach, y1), vec2(1.0, 0.0), h, SIDES)),
            Some(wall("upper_right", vec2(x1 + reach, y1), vec2(x1 + reach, top_y), vec2(-1.0, 0.0), h, SIDES)),
        )
    } else {
        (None, None)
    };
    m.settings.domain = (vec2(x0 - 2.0 * reach, y0 - h), vec2(x1 + 2.0 * reach, top_y + h));
    m.validate()?;
    let mean_diameter = 0.5 * (lower.mean_diameter + upper.mean_diameter);
    Ok(StackedModel {
        model: m,
        lower: lower_range,
        lower_skin,
        upper: upper_range,
        upper_skin,
        base,
        top,
        stop,
        pusher,
        lower_left,
        upper_right,
        width,
        mean_diameter,
    })
}

/// The bonds that make each bag's soil of `s` a solid: every pair of one bag's soil grains,
/// and every grain and skin disk of one bag, whose surfaces are closer than a bag disk's
/// radius, bonded where they stand (at their distance, so unstressed) with the soil's
/// stiffness and a strength nothing in the test reaches. The skin keeps its own bonds.
/// Returns how many were added.
pub fn bond_soils(s: &mut StackedModel, cfg: &StackedShearConfig) -> usize {
    let m = &mut s.model;
    let margin = cfg.bag.bag_disk_radius;
    let kn = cfg.bag.soil.soil.kn;
    let params = BondParams::new(kn, kn, SOLID_STRENGTH, SOLID_STRENGTH);
    let mut keys = Vec::new();
    let before = m.bonds.len();
    for (bag, skin) in [(s.lower.clone(), s.lower_skin.clone()), (s.upper.clone(), s.upper_skin.clone())] {
        let p = &m.particles;
        CellGrid::default().pairs_within(&p.pos[bag.clone()], &p.radius[bag.clone()], margin, &mut keys);
        for &k in &keys {
            let (i, j) = split_key(k);
            let (i, j) = (bag.start + i, bag.start + j);
            if !(skin.contains(&i) && skin.contains(&j)) {
                m.bonds.push(BondSpec { i, j, params });
            }
        }
    }
    m.bonds.len() - before
}

/// The strength of the bonds of a solid soil (N/m): far beyond any force of the test.
const SOLID_STRENGTH: f64 = 1e12;

/// The extent of disks `r` of `w`: left, right, bottom, top (m).
fn extent(w: &crate::dynamics::World, r: Range<usize>) -> (f64, f64, f64, f64) {
    let p = &w.particles;
    r.fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |(x0, x1, y0, y1), i| {
        let (x, rad) = (p.pos[i], p.radius[i]);
        (x0.min(x.x - rad), x1.max(x.x + rad), y0.min(x.y - rad), y1.max(x.y + rad))
    })
}

/// Brings the stop to the lower bag's right side, from the base to three quarters of the
/// bag's height, and the pusher to the upper bag's left side, from a quarter of its height to
/// the top plate: each meets its own bag only, touching it.
pub fn place_side_plates(w: &mut crate::dynamics::World, s: &StackedModel) {
    let (_, lower_right, lower_bottom, lower_top) = extent(w, s.lower.clone());
    let (upper_left, _, upper_bottom, _) = extent(w, s.upper.clone());
    let top_y = w.walls[s.top].a.y;
    let stop = &mut w.walls[s.stop];
    stop.a = vec2(lower_right, lower_bottom);
    stop.b = vec2(lower_right, lower_bottom + 0.75 * (lower_top - lower_bottom));
    let pusher = &mut w.walls[s.pusher];
    pusher.a = vec2(upper_left, upper_bottom + 0.25 * (top_y - upper_bottom));
    pusher.b = vec2(upper_left, top_y);
}

/// Closes the frames of a framed stack `s` around its loaded bags: the lower frame's walls
/// touch the lower bag's widest points and reach from the base to half of `gap` below the
/// interface (the middle between the lower bag's top and the upper bag's bottom), the upper
/// frame's from half of `gap` above it to a quarter of a bag's height above the top plate,
/// so that the plate may rise in them. Does nothing to an unframed stack.
pub fn place_frames(w: &mut crate::dynamics::World, s: &StackedModel, gap: f64) {
    let (Some(lower_left), Some(upper_right)) = (s.lower_left, s.upper_right) else {
        return;
    };
    let (l0, l1, _, l_top) = extent(w, s.lower.clone());
    let (u0, u1, u_bottom, u_top) = extent(w, s.upper.clone());
    let interface = 0.5 * (l_top + u_bottom);
    let base_y = w.walls[s.base].a.y;
    let above = w.walls[s.top].a.y + 0.25 * (u_top - u_bottom);
    let (lower_end, upper_start) = (interface - 0.5 * gap, interface + 0.5 * gap);
    for (k, x, y0, y1) in [
        (lower_left, l0, base_y, lower_end),
        (s.stop, l1, base_y, lower_end),
        (s.pusher, u0, upper_start, above),
        (upper_right, u1, upper_start, above),
    ] {
        let wall = &mut w.walls[k];
        wall.a = vec2(x, y0);
        wall.b = vec2(x, y1);
    }
}
