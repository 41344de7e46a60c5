//! The detection world's part of a step: disks changed through `world_mut` handed to
//! Rapier, the colliders put at the current poses, Rapier's detection run, and its
//! intersection graph read as the force layer's sorted candidate pairs.

use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::prelude::*;

use super::{from_rapier, to_rapier, RapierEngine, WALL_TAG};
use crate::neighbour::{disk_near_wall, disks_within};

impl RapierEngine {
    /// Hands disks changed through `world_mut` (teleported, resized, re-massed) to Rapier.
    pub(super) fn push_changes(&mut self) {
        let p = &self.world.particles;
        for i in 0..p.len() {
            let rb = &self.dynamics.bodies[self.disk_bodies[i]];
            let kinematics = p.pos[i] != from_rapier(rb.translation())
                || p.vel[i] != from_rapier(rb.linvel())
                || p.omega[i] != rb.angvel();
            let mass = p.mass[i] != self.known_mass[i] || p.inertia[i] != self.known_inertia[i];
            let radius = p.radius[i] != self.known_radius[i];
            if !(kinematics || mass || radius) {
                continue;
            }
            let rb = &mut self.dynamics.bodies[self.disk_bodies[i]];
            if kinematics {
                rb.set_translation(to_rapier(p.pos[i]), false);
                rb.set_linvel(to_rapier(p.vel[i]), false);
                rb.set_angvel(p.omega[i], false);
            }
            if mass {
                rb.set_additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass[i], p.inertia[i]), false);
                self.dynamics.update_mass(self.disk_bodies[i]);
                self.known_mass[i] = p.mass[i];
                self.known_inertia[i] = p.inertia[i];
            }
            if radius {
                self.detection.colliders[self.disk_colliders[i]].set_shape(SharedShape::ball(p.radius[i]));
                self.known_radius[i] = p.radius[i];
            }
        }
    }

    /// Puts the colliders at the current poses, runs Rapier's detection and takes the
    /// candidate pairs from it.
    pub(super) fn detect(&mut self) {
        let w = &self.world;
        let colliders = &mut self.detection.colliders;
        for (&ch, &x) in self.disk_colliders.iter().zip(&w.particles.pos) {
            colliders[ch].set_translation(to_rapier(x));
        }
        for ((&ch, wall), known) in self.wall_colliders.iter().zip(&w.walls).zip(&mut self.wall_lengths) {
            if wall.length() != *known {
                *known = wall.length();
                colliders[ch].set_shape(SharedShape::cuboid(0.5 * *known, self.wall_thickness));
            }
            let d = wall.b - wall.a;
            colliders[ch].set_position(Pose::new(to_rapier(wall.midpoint()), d.y.atan2(d.x)));
        }
        self.detection.step();
        self.collect_pairs();
        let w = &self.world;
        self.check.reset(&w.particles.pos, &w.particles.radius, &w.walls);
        self.detections += 1;
    }

    /// The pairs of Rapier's intersection graph closer than the skin, as sorted keys of the
    /// force layer. Rapier lists them in its graph's order; a bucket sort on the first disk
    /// (then a sort of each disk's few partners) is linear.
    fn collect_pairs(&mut self) {
        self.unsorted.clear();
        self.wall_pairs.clear();
        let (p, walls, skin) = (&self.world.particles, &self.world.walls, self.check.skin());
        let n = p.len();
        self.bucket.clear();
        self.bucket.resize(n + 1, 0);
        let lut = &self.lut;
        for (c1, c2, _) in self.detection.narrow_phase.intersection_pairs() {
            let a = lut[c1.into_raw_parts().0 as usize];
            let b = lut[c2.into_raw_parts().0 as usize];
            let disk_wall = |disk: u32, wall: u32| {
                let (x, r) = (p.pos[disk as usize], p.radius[disk as usize]);
                disk_near_wall(&walls[wall as usize], x, r, skin).then_some(((wall as u64) << 32) | disk as u64)
            };
            match (a & WALL_TAG != 0, b & WALL_TAG != 0) {
                (false, false) => {
                    let (i, j) = (a.min(b) as usize, a.max(b) as usize);
                    if disks_within(p.pos[i], p.radius[i], p.pos[j], p.radius[j], skin) {
                        self.bucket[i + 1] += 1;
                        self.unsorted.push(((i as u64) << 32) | j as u64);
                    }
                }
                (false, true) => self.wall_pairs.extend(disk_wall(a, b & !WALL_TAG)),
                (true, false) => self.wall_pairs.extend(disk_wall(b, a & !WALL_TAG)),
                (true, true) => {}
            }
        }
        for i in 0..n {
            self.bucket[i + 1] += self.bucket[i];
        }
        self.pairs.clear();
        self.pairs.resize(self.unsorted.len(), 0);
        // Scatter with `bucket[i]` as the fill cursor of disk i: afterwards it holds the end of
        // bucket i, which is the start of bucket i + 1.
        for &key in &self.unsorted {
            let slot = &mut self.bucket[(key >> 32) as usize];
            self.pairs[*slot as usize] = key;
            *slot += 1;
        }
        let mut start = 0;
        for i in 0..n {
            let end = self.bucket[i] as usize;
            if end - start > 1 {
                self.pairs[start..end].sort_unstable();
            }
            start = end;
        }
        self.wall_pairs.sort_unstable();
    }
}
