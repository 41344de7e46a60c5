//! Filling the bag (docs/MODEL.md §4.4): the soil is packed and consolidated in a box the
//! size of the bag's inside, then the box walls give way to the bag, laid with its inner
//! surface on them, and four walls outside it.

use std::f64::consts::PI;

use super::{SoilbagConfig, BAG, SOIL, WALL};
use crate::engine::{Engine, ReferenceEngine};
use crate::error::Result;
use crate::lab::bag::{add_chain, inner_area, rounded_rectangle, Chain, ChainSpec};
use crate::lab::compression::consolidate;
use crate::lab::specimen::pack;
use crate::math::{vec2, Vec2};
use crate::model::{BoxWalls, Group, Model, ParticleSet, TimeStep};

/// The walls outside the bag reach this many bag widths beyond it on each side: the bag
/// may double its width before it breaks.
const WALL_EXTENSION_IN_BAG_WIDTHS: f64 = 2.0;

/// Whether a grain at `p` of radius `r` in the box centred at `c` with half sizes `half`
/// would cross the bag's rounded inner corners (radius `rc`): its centre lies in a corner's
/// square, where the surface is the arc, and it reaches past the arc. Elsewhere the bag's
/// inner surface is the box's flat wall, so a grain pressed against a box wall by the
/// consolidation stays and presses on the bag instead.
fn crosses_a_corner(p: Vec2, r: f64, c: Vec2, half: Vec2, rc: f64) -> bool {
    let d = p - c;
    let q = vec2(d.x.abs() - (half.x - rc), d.y.abs() - (half.y - rc));
    q.x > 0.0 && q.y > 0.0 && q.norm() + r > rc
}

/// A soilbag model ready for the test, and where its parts are.
#[derive(Clone, Debug)]
pub struct SoilbagModel {
    /// The model: soil disks, then the bag's disks, then walls bottom, top, left, right.
    pub model: Model,
    /// The model's four walls.
    pub walls: BoxWalls,
    /// The bag, if any.
    pub chain: Option<Chain>,
    /// Number of soil disks.
    pub n_soil: usize,
    /// Grains left out because they would cross the bag's rounded corners (the unbagged
    /// contrast leaves out the same ones).
    pub n_left_out: usize,
    /// Porosity of the soil as built: grain area over the area inside the bag's inner
    /// surface (without a bag, inside the walls).
    pub porosity: f64,
    /// Mean soil diameter (m).
    pub mean_diameter: f64,
}

/// Builds the soilbag for confining pressure `sigma2` (Pa). The soil is packed at the soil
/// test's porosity in a box the size of the bag's inside (B - 4 rb by H - 4 rb) and
/// consolidated there to `sigma2`, so the bag starts with no slack and no tension along its
/// flat sides; then the box walls give way to the bag, its inner surface where they were,
/// and four walls outside it. Only grains that would cross the bag's rounded corners are
/// left out. Without a bag (`with_bag = false`) the very same grains stay between walls
/// where the box walls were.
pub fn build_soilbag(cfg: &SoilbagConfig, sigma2: f64) -> Result<SoilbagModel> {
    cfg.validate()?;
    let rb = cfg.bag_disk_radius;
    let mut soil_cfg = cfg.soil.clone();
    soil_cfg.width = cfg.bag_b - 4.0 * rb;
    soil_cfg.height = cfg.bag_h - 4.0 * rb;
    let specimen = pack(&soil_cfg)?;
    let mut m = specimen.model.clone();
    m.settings.local_damping = cfg.loading.consolidation_damping();
    let mut e = ReferenceEngine::new(&m)?;
    let servos = specimen.walls.all().map(|w| (w, cfg.loading.servo(sigma2)));
    consolidate(&mut e, &cfg.loading, sigma2, &servos, &mut |_, _| Ok(()))?;
    let w = e.world();
    let BoxWalls { bottom, top, left, right } = specimen.walls;
    let (x0, x1) = (w.walls[left].a.x, w.walls[right].a.x);
    let (y0, y1) = (w.walls[bottom].a.y, w.walls[top].a.y);
    let centre = vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let inside = vec2(0.5 * (x1 - x0), 0.5 * (y1 - y0));
    let groups = vec![
        Group { name: "soil".into(), density: cfg.soil.density },
        Group { name: "bag".into(), density: cfg.soil.density },
        Group { name: "wall".into(), density: 0.0 },
    ];
    let mut out = Model::new(groups, cfg.pairs());
    out.settings = m.settings.clone();
    let inner_corner = cfg.corner_radius - rb;
    let p = &w.particles;
    let (mut soil_area, mut diam, mut left_out) = (0.0, 0.0, 0);
    for i in 0..p.len() {
        if crosses_a_corner(p.pos[i], p.radius[i], centre, inside, inner_corner) {
            left_out += 1;
            continue;
        }
        out.add_disk(p.pos[i], p.radius[i], SOIL);
        soil_area += PI * p.radius[i] * p.radius[i];
        diam += 2.0 * p.radius[i];
    }
    let n_soil = out.particles.len();
    let (chain, area, walls_half) = if cfg.with_bag {
        let spacing = cfg.bag_spacing.distance(rb);
        let arc_points = ((0.5 * PI * cfg.corner_radius / spacing).ceil() as usize).max(4);
        let line = inside + vec2(rb, rb);
        let poly = rounded_rectangle(centre, 2.0 * line.x, 2.0 * line.y, cfg.corner_radius, arc_points);
        let spec = ChainSpec {
            points: poly,
            closed: true,
            disk_radius: rb,
            spacing: cfg.bag_spacing,
            bond: cfg.bond_params(),
            group: BAG,
        };
        let chain = add_chain(&mut out, &spec)?;
        let area = inner_area(&out.particles.pos[chain.disks()], rb);
        (Some(chain), area, line + vec2(rb, rb))
    } else {
        (None, 4.0 * inside.x * inside.y, inside)
    };
    let extend = WALL_EXTENSION_IN_BAG_WIDTHS * cfg.bag_b;
    let (h, c) = (walls_half, centre);
    let walls = out.add_box_walls(c.x - h.x, c.x + h.x, c.y - h.y, c.y + h.y, extend, WALL)?;
    if cfg.density_scaling {
        // The step the soil alone allows; the bag's light disks are made heavy enough for it.
        let mut soil_only = out.clone();
        soil_only.bonds.clear();
        soil_only.particles = ParticleSet::new();
        for i in 0..n_soil {
            soil_only.particles.add_disk(out.particles.pos[i], out.particles.radius[i], cfg.soil.density, SOIL);
        }
        let dt = crate::dynamics::World::new(&soil_only)?.dt();
        out.settings.time_step = TimeStep::Fixed(dt);
        out.settings.density_scaling = true;
    }
    Ok(SoilbagModel {
        model: out,
        walls,
        chain,
        n_soil,
        n_left_out: left_out,
        porosity: 1.0 - soil_area / area,
        mean_diameter: diam / n_soil.max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_grains_at_the_rounded_corners_cross_them() {
        let (c, half, rc) = (vec2(0.0, 0.0), vec2(0.1, 0.05), 3e-3);
        // Pressed 1 µm into a flat side, anywhere along it up to the corner's start: stays.
        for x in [0.0, 0.05, 0.1 - rc] {
            assert!(!crosses_a_corner(vec2(x, -0.05 + 1e-3 - 1e-6), 1e-3, c, half, rc), "x = {x}");
        }
        // In the corner square and touching the arc: left out.
        let corner = vec2(0.1 - 1.2e-3, -0.05 + 1.2e-3);
        assert!(crosses_a_corner(corner, 1e-3, c, half, rc));
        // In the corner square but clear of the arc: stays.
        let clear = vec2(0.1 - rc, -0.05 + rc) + (rc - 1.1e-3) * vec2(1.0, -1.0).normalize();
        assert!(!crosses_a_corner(clear, 1e-3, c, half, rc));
    }
}
