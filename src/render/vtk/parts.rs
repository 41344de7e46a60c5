//! The four pieces of a saved state: disks, bonds, contacts and walls.

use super::{Array, PolyData};
use crate::dynamics::World;

/// The disks of `world`: a vertex per disk with `id`, `radius`, `velocity`, `rotation`,
/// `angular_velocity`, `group` and `force` (last computed, N/m).
pub fn disks(world: &World) -> PolyData {
    let p = &world.particles;
    let n = p.len();
    PolyData {
        points: p.pos.clone(),
        verts: true,
        lines: Vec::new(),
        point_data: vec![
            Array::ints("id", (0..n as i32).collect()),
            Array::scalars("radius", p.radius.clone()),
            Array::vectors("velocity", p.vel.iter().copied()),
            Array::scalars("rotation", p.rot.clone()),
            Array::scalars("angular_velocity", p.omega.clone()),
            Array::ints("group", p.group.iter().map(|g| g.0 as i32).collect()),
            Array::vectors("force", world.force.iter().copied()),
        ],
        cell_data: Vec::new(),
    }
}

/// The bonds of `world`: a line between the two disks' centres with `bond`,
/// `normal_force` (N/m, compression positive), `shear_force`, `tension` and `broken` (0/1).
pub fn bonds(world: &World) -> PolyData {
    let (p, b) = (&world.particles, &world.bonds);
    let n = b.len();
    PolyData {
        points: (0..n).flat_map(|k| [p.pos[b.i[k] as usize], p.pos[b.j[k] as usize]]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::ints("bond", (0..n as i32).collect()),
            Array::scalars("normal_force", (0..n).map(|k| if b.broken[k] { 0.0 } else { b.fn_[k] }).collect()),
            Array::scalars("shear_force", (0..n).map(|k| if b.broken[k] { 0.0 } else { b.fs[k] }).collect()),
            Array::scalars("tension", (0..n).map(|k| b.tension(k)).collect()),
            Array::ints("broken", b.broken.iter().map(|&x| x as i32).collect()),
        ],
    }
}

/// The active contacts of `world`: a line from the first disk's centre (or the contact
/// point on a wall) to the second's, with `normal_force`, `shear_force` (N/m), the unit
/// `normal`, the total `force` on the second body and `wall` (0/1).
pub fn contacts(world: &World) -> PolyData {
    let recs = world.contact_records();
    let p = &world.particles;
    let n = recs.len();
    let start = |c: &crate::dynamics::ContactRecord| if c.wall { c.point } else { p.pos[c.a] };
    PolyData {
        points: recs.iter().flat_map(|c| [start(c), p.pos[c.b]]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::scalars("normal_force", recs.iter().map(|c| c.normal_force).collect()),
            Array::scalars("shear_force", recs.iter().map(|c| c.shear_force).collect()),
            Array::vectors("normal", recs.iter().map(|c| c.normal)),
            Array::vectors(
                "force",
                recs.iter().map(|c| c.normal_force * c.normal + c.shear_force * crate::math::perp(c.normal)),
            ),
            Array::ints("wall", recs.iter().map(|c| c.wall as i32).collect()),
        ],
    }
}

/// The walls of `world`: a line each with `wall` and `stress` (Pa, compression positive).
pub fn walls(world: &World) -> PolyData {
    let n = world.walls.len();
    PolyData {
        points: world.walls.iter().flat_map(|w| [w.a, w.b]).collect(),
        verts: false,
        lines: (0..n).map(|k| (2 * k, 2 * k + 1)).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            Array::ints("wall", (0..n as i32).collect()),
            Array::scalars("stress", (0..n).map(|w| world.wall_stress(w)).collect()),
        ],
    }
}

/// The parts of every saved state, in the order of the `.pvd`'s `part` numbers.
pub const PARTS: [&str; 4] = ["disks", "bonds", "contacts", "walls"];
