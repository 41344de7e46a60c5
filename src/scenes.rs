//! Small standard scenes shared by tests, benchmarks and examples.

use crate::error::Result;
use crate::math::{vec2, Vec2};
use crate::model::{BondParams, BondSpec, ContactParams, Group, GroupId, Model, PairTable, Servo, WallControl};
use crate::rng::Rng;

/// Group of the soil disks in [`soil_model`].
pub const SOIL: GroupId = GroupId(0);
/// Group of the walls in [`soil_model`].
pub const WALL: GroupId = GroupId(1);

/// An empty model with a soil group and a wall group, with the given soil-soil parameters
/// and frictionless soil-wall contacts of the same stiffness.
pub fn soil_model(kn: f64, ks: f64, mu: f64, density: f64) -> Model {
    let groups = vec![Group { name: "soil".into(), density }, Group { name: "wall".into(), density: 0.0 }];
    let mut pairs = PairTable::new(2);
    pairs.set(SOIL, SOIL, ContactParams::linear(kn, ks, mu));
    pairs.set(SOIL, WALL, ContactParams::linear(kn, ks, 0.0));
    pairs.set(WALL, WALL, ContactParams::linear(kn, ks, 0.0));
    Model::new(groups, pairs)
}

/// A dense box of about `n` soil disks: [`hex_box`] with as many columns as rows are high.
/// Returns the model and the box width (m).
pub fn dense_box(n: usize, seed: u64) -> Result<(Model, f64)> {
    let cols = ((n as f64) * 3f64.sqrt() / 2.0).sqrt().ceil() as usize;
    let rows = n.div_ceil(cols);
    let m = hex_box(cols, rows, seed)?;
    let width = m.walls[3].a.x - m.walls[2].a.x;
    Ok((m, width))
}

/// Adds a straight chain of `n` disks of radius `r` from `start` along `dir`, each one
/// radius from the next (overlapping by half) and bonded to it with `params`, like a bag
/// skin; returns the index of the first disk.
pub fn add_bonded_chain(
    m: &mut Model,
    start: Vec2,
    dir: Vec2,
    n: usize,
    r: f64,
    g: GroupId,
    params: BondParams,
) -> usize {
    let step = dir.normalize() * r;
    let first = m.particles.len();
    for k in 0..n {
        m.add_disk(start + step * k as f64, r, g);
    }
    for k in 1..n {
        m.bonds.push(BondSpec { i: first + k - 1, j: first + k, params });
    }
    first
}

/// The bond of [`add_bonded_chain`] in the comparison scenes: stiff and strong enough not
/// to break under these loads.
pub const CHAIN_BOND: BondParams = BondParams::new(1e8, 1e8, 1e5, 1e5);

/// A dense box of `cols` x `rows` soil disks on a hexagonal lattice of pitch 2.4 mm,
/// radii 1.2 mm +- 1 % (so neighbours touch or overlap by at most 12 um), inside four
/// walls that touch the outermost disks; paper soil parameters; it carries load from the
/// first step. Walls are bottom, top, left, right (0-3).
pub fn hex_box(cols: usize, rows: usize, seed: u64) -> Result<Model> {
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    let mut rng = Rng::new(seed);
    let big = 1.2e-3;
    let pitch = 2.0 * big;
    let row_pitch = pitch * 3f64.sqrt() / 2.0;
    for row in 0..rows {
        let shift = if row % 2 == 1 { 0.5 * pitch } else { 0.0 };
        for col in 0..cols {
            let r = big * rng.range(0.99, 1.01);
            m.add_disk(vec2(col as f64 * pitch + shift, row as f64 * row_pitch), r, SOIL);
        }
    }
    let p = &m.particles;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, &r) in p.pos.iter().zip(&p.radius) {
        (x0, x1, y0, y1) = (x0.min(x.x - r), x1.max(x.x + r), y0.min(x.y - r), y1.max(x.y + r));
    }
    m.add_box_walls(x0, x1, y0, y1, 0.1 * (x1 - x0), WALL)?;
    Ok(m)
}

/// A biaxial-style compression of [`hex_box`]`(cols, rows, seed)`: local damping 0.7, the
/// top wall moving down at `top_speed` (m/s), the side walls servo-controlled to
/// `side_stress` (Pa); with `chain`, a bonded chain of small disks (r = 0.4 mm) lies on the
/// packing under the top wall, which is raised by 1 mm to make room for it. Walls are
/// bottom, top, left, right (0-3).
pub fn biaxial_box(
    cols: usize,
    rows: usize,
    seed: u64,
    top_speed: f64,
    side_stress: f64,
    chain: bool,
) -> Result<Model> {
    let mut m = hex_box(cols, rows, seed)?;
    m.settings.local_damping = 0.7;
    if chain {
        let (top, left, right) = (m.walls[1].a.y, m.walls[2].a.x, m.walls[3].a.x);
        let r = 0.4e-3;
        let count = ((right - left - 2.0 * r) / r) as usize;
        add_bonded_chain(&mut m, vec2(left + r, top + 0.5e-3), vec2(1.0, 0.0), count, r, SOIL, CHAIN_BOND);
        m.walls[1].translate(vec2(0.0, 1.0e-3));
    }
    m.walls[1].control = WallControl::Velocity(vec2(0.0, -top_speed));
    let servo = Servo::new(side_stress, 0.5, 0.05);
    m.walls[2].control = WallControl::Servo(servo);
    m.walls[3].control = WallControl::Servo(servo);
    Ok(m)
}

/// A small mixed scene for comparing engines: 42 soil disks with random velocities and
/// spins in a 27 mm x 22 mm box, a bonded chain of 40 small disks (r = 0.5 mm) near the top,
/// and the top wall, just above the chain, moving down at 0.2 m/s. Walls are bottom, top, left, right (0-3).
pub fn mixed_scene(seed: u64) -> Result<Model> {
    let mut m = soil_model(1e8, 1e8, 0.3, 2160.0);
    m.pairs.set(SOIL, WALL, ContactParams::linear(1e8, 1e8, 0.2));
    let mut rng = Rng::new(seed);
    for row in 0..6 {
        for col in 0..7 {
            let r = rng.range(1.0e-3, 1.5e-3);
            let x = 2.5e-3 + col as f64 * 3.4e-3 + rng.range(-0.2e-3, 0.2e-3);
            let y = 2.0e-3 + row as f64 * 3.4e-3 + rng.range(-0.2e-3, 0.2e-3);
            let i = m.add_disk(vec2(x, y), r, SOIL);
            m.particles.vel[i] = vec2(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
            m.particles.omega[i] = rng.range(-50.0, 50.0);
        }
    }
    add_bonded_chain(&mut m, vec2(2.0e-3, 21.5e-3), vec2(1.0, 0.0), 40, 0.5e-3, SOIL, CHAIN_BOND);
    // The top wall starts just above the chain.
    m.add_box_walls(0.0, 27.0e-3, 0.0, 22.05e-3, 2e-3, WALL)?;
    m.walls[1].control = WallControl::Velocity(vec2(0.0, -0.2));
    Ok(m)
}
