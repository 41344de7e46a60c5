//! Small standard scenes shared by tests, benchmarks and examples.

use crate::error::Result;
use crate::math::vec2;
use crate::model::{ContactParams, Group, GroupId, Model, PairTable};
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

/// A dense box of about `n` soil disks (radii uniform in 0.8-2 mm) on a jittered square
/// lattice whose neighbours overlap slightly, inside four walls; paper soil parameters.
/// Returns the model and the box size (m).
pub fn dense_box(n: usize, seed: u64) -> Result<(Model, f64)> {
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    let mut rng = Rng::new(seed);
    let side = (n as f64).sqrt().ceil() as usize;
    let rmax = 2.0e-3;
    let pitch = 2.0 * rmax * 0.985;
    let size = side as f64 * pitch;
    let mut count = 0;
    'outer: for row in 0..side {
        for col in 0..side {
            if count == n {
                break 'outer;
            }
            let r = rng.range(0.8e-3, rmax);
            let jitter = (pitch - 2.0 * r).max(0.0) * 0.5;
            let x = (col as f64 + 0.5) * pitch + rng.range(-jitter, jitter);
            let y = (row as f64 + 0.5) * pitch + rng.range(-jitter, jitter);
            m.add_disk(vec2(x, y), r, SOIL);
            count += 1;
        }
    }
    let top = (count as f64 / side as f64).ceil() * pitch;
    m.add_box_walls(0.0, size, 0.0, top, 0.1 * size, WALL)?;
    Ok((m, size))
}
