//! The serial force pass of a step on the [`World`]: the accumulators readied, the bonds and
//! the wall contacts added onto the disks by the loops of [`super::forces`] (the disk-disk
//! contacts go through [`super::slots`]), and the errors of overlaps too deep to go on.

use super::energy::{BlockSum, BLOCK};
use super::forces::{bond_loop, wall_loop, BondRange, Direct, Kin};
use super::World;
use crate::contact::store::ContactStore;
use crate::error::Result;
use crate::math::Vec2;

impl World {
    /// Readies the accumulators of the force loops (zero, one per disk) and the walls'
    /// loads (zero) for a step.
    #[inline(always)]
    pub(super) fn start_forces(&mut self) {
        let n = self.particles.len();
        if self.acc_dirty || self.acc_force.len() != n || self.acc_torque.len() != n {
            self.acc_force.clear();
            self.acc_force.resize(n, Vec2::zeros());
            self.acc_torque.clear();
            self.acc_torque.resize(n, 0.0);
        }
        self.acc_dirty = true;
        for l in self.wall_loads.iter_mut() {
            *l = Default::default();
        }
    }

    /// The bonds, in their order and block by block, onto the disks (`bond_dashpots`: some
    /// bond has a dashpot). Only for slots prepared for these bonds
    /// (`PairSlots::prepared_for`), which checked their disks.
    #[inline(always)]
    pub(super) fn bond_forces(&mut self, bond_dashpots: bool) {
        let (time, step, n) = (self.time, self.step, self.particles.len());
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let dashpots = kin.dashpots || bond_dashpots;
        let mut sink = Direct { force: &mut self.acc_force[..n], torque: &mut self.acc_torque[..n] };
        let first_break = self.bonds.breaks.len();
        let (mut bonds, breaks) = BondRange::of(&mut self.bonds);
        let (mut energy, mut b0) = (BlockSum::<2>::default(), 0);
        while bonds.len() > 0 {
            let k = BLOCK.min(bonds.len());
            let (block, rest) = bonds.split_at(k);
            let m = block.len();
            // SAFETY: every bond's disks are below n (the caller's slots were prepared for them).
            energy.add(unsafe {
                if dashpots {
                    bond_loop::<_, true>(&kin, (time, step), block, b0, &mut sink, breaks)
                } else {
                    bond_loop::<_, false>(&kin, (time, step), block, b0, &mut sink, breaks)
                }
            });
            energy.close();
            (bonds, b0) = (rest, b0 + m);
        }
        let [slip, dashpot] = energy.total();
        self.energy.slip += slip;
        self.energy.dashpot += dashpot;
        self.energy.broken += self.bonds.breaks[first_break..].iter().map(|b| b.energy).sum::<f64>();
    }

    /// The error of a disk pair overlapping too deeply.
    pub(super) fn too_deep_error(&self, i: usize, j: usize, overlap: f64) -> crate::Error {
        self.unstable(
            i,
            &format!("its overlap with particle {j} is {overlap:.3e} m, over half the smaller radius"),
            "the loading is too fast or the time step too large: lower the loading rate (the wall velocity or the servo's max_speed), raise the damping, or take a smaller time step",
        )
    }

    /// The disk-wall contacts of the candidates `wall_pairs` (sorted, so grouped by wall),
    /// onto the disks and the walls' loads.
    #[inline(always)]
    pub(super) fn wall_contact_forces(&mut self, wall_pairs: &[u64]) -> Result<()> {
        let mut next: ContactStore = std::mem::take(&mut self.next_wall_contacts);
        next.clear();
        let n = self.particles.len();
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let mut sink = Direct { force: &mut self.acc_force[..n], torque: &mut self.acc_torque[..n] };
        let stores = (&self.wall_contacts, &mut next);
        let mut energy = [0.0; 2];
        let (walls, loads, e) = (&self.walls[..], &mut self.wall_loads[..], &mut energy);
        let too_deep = if kin.dashpots {
            wall_loop::<_, true>(&kin, walls, wall_pairs, stores, loads, 0, &mut sink, e)
        } else {
            wall_loop::<_, false>(&kin, walls, wall_pairs, stores, loads, 0, &mut sink, e)
        };
        self.energy.slip += energy[0];
        self.energy.dashpot += energy[1];
        if let Some((i, w, overlap)) = too_deep {
            self.next_wall_contacts = next;
            return Err(self.wall_too_deep_error(i, w, overlap));
        }
        self.next_wall_contacts = std::mem::replace(&mut self.wall_contacts, next);
        Ok(())
    }

    /// The error of a disk overlapping a wall too deeply.
    pub(super) fn wall_too_deep_error(&self, i: usize, w: usize, overlap: f64) -> crate::Error {
        self.unstable(
            i,
            &format!("its overlap with wall '{}' is {overlap:.3e} m, over half its radius", self.walls[w].name),
            "the wall moves too fast or the time step is too large: lower the loading rate (the wall velocity or the servo's max_speed), or take a smaller time step",
        )
    }
}
