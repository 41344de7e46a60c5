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

/// A dense box of `n` soil disks (radii 1.1-1.3 mm) on a hexagonal lattice whose
/// neighbours overlap slightly (about three contacts per disk), inside four walls; paper
/// soil parameters. Returns the model and the box width (m).
pub fn dense_box(n: usize, seed: u64) -> Result<(Model, f64)> {
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    let mut rng = Rng::new(seed);
    let cols = ((n as f64) * 2.0 / 3f64.sqrt()).sqrt().ceil() as usize;
    let pitch = 2.0 * 1.2e-3 * 0.995;
    let row_height = pitch * 3f64.sqrt() / 2.0;
    let mut count = 0;
    let mut row = 0;
    while count < n {
        for col in 0..cols {
            if count == n {
                break;
            }
            let shift = if row % 2 == 1 { 0.5 * pitch } else { 0.0 };
            let x = (col as f64 + 0.5) * pitch + shift;
            let y = (row as f64 + 0.5) * row_height + 0.5 * pitch - 0.5 * row_height;
            m.add_disk(vec2(x, y), rng.range(1.1e-3, 1.3e-3), SOIL);
            count += 1;
        }
        row += 1;
    }
    let width = (cols as f64 + 0.5) * pitch;
    let height = (row as f64 - 1.0) * row_height + pitch;
    m.add_box_walls(0.0, width, 0.0, height, 0.1 * width, WALL)?;
    Ok((m, width))
}
