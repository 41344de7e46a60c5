//! The loads to Rapier and the disks back: the shared force layer's sums turned into each
//! body's force and torque before Rapier integrates, and the integrated disks read back,
//! checked and booked in the energy ledger after.

use super::{from_rapier, to_rapier, RapierEngine};
use crate::dynamics::{disk_energy, disk_load, BlockSum, BLOCK};
use crate::error::Result;
use crate::math::{lanes, vec2, Vec2};

impl RapierEngine {
    /// Adds the external forces and the local damping to the contact forces (`disk_load`,
    /// left in `World::force` as the reference engine leaves them) and replaces every disk's
    /// user force and torque by the result, in one pass; prescribed degrees of freedom get
    /// none, so their velocity persists. `iter_mut` marks every body modified at once, which
    /// is cheaper than one lookup (and one modified-list check) per disk; a body's arena
    /// index is its disk's (read from the handle rather than the body's `user_data`: 1-3%
    /// faster on the bench scenes).
    pub(super) fn write_forces(&mut self) {
        match (self.general, self.world.settings.local_damping > 0.0) {
            (false, false) => self.write_forces_with::<false, false>(),
            (false, true) => self.write_forces_with::<false, true>(),
            (true, false) => self.write_forces_with::<true, false>(),
            (true, true) => self.write_forces_with::<true, true>(),
        }
    }

    /// [`Self::write_forces`], for disks with prescribed velocities or external forces
    /// (`GENERAL`) or not, and with the local damping on (`DAMPED`) or off.
    fn write_forces_with<const GENERAL: bool, const DAMPED: bool>(&mut self) {
        let w = &mut self.world;
        let alpha = w.settings.local_damping;
        let p = &w.particles;
        let n = p.len();
        let (vel, omega, external, fixity) = (&p.vel[..n], &p.omega[..n], &p.external_force[..n], &p.fixity[..n]);
        let (force, torque) = (&mut w.force[..n], &mut w.torque[..n]);
        let (acc_force, acc_torque) = (&w.acc_force[..n], &w.acc_torque[..n]);
        for (h, rb) in self.dynamics.bodies.iter_mut() {
            let i = h.into_raw_parts().0 as usize;
            let fix = if GENERAL { fixity[i] } else { crate::model::Fixity::FREE };
            let ext = if GENERAL { external[i] } else { Vec2::zeros() };
            let (f, t) = disk_load::<DAMPED>(alpha, (acc_force[i], ext, acc_torque[i]), (vel[i], omega[i]), fix);
            force[i] = f;
            torque[i] = t;
            // A prescribed degree of freedom gets no force, so its velocity persists.
            let (f, t) = if GENERAL {
                (vec2(if fix.x { 0.0 } else { f.x }, if fix.y { 0.0 } else { f.y }), if fix.rotation { 0.0 } else { t })
            } else {
                (f, t)
            };
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(to_rapier(f), false);
            rb.add_torque(t, false);
        }
    }

    /// Reads the integrated disks back, checks them, tracks their displacement since the
    /// last detection, and adds the step's damping and external work to the energy ledger
    /// (`disk_energy`, block by block as the reference engine does); zeroes the force loops'
    /// sums for the next step.
    pub(super) fn read_back(&mut self) -> Result<()> {
        match (self.general, self.world.settings.local_damping > 0.0) {
            (false, false) => self.read_back_with::<false, false>(),
            (false, true) => self.read_back_with::<false, true>(),
            (true, false) => self.read_back_with::<true, false>(),
            (true, true) => self.read_back_with::<true, true>(),
        }
    }

    /// [`Self::read_back`], for disks with prescribed velocities or external forces
    /// (`GENERAL`) or not, and with the local damping on (`DAMPED`) or off.
    // `x - x` is meant: zero exactly when `x` is finite.
    #[allow(clippy::eq_op)]
    fn read_back_with<const GENERAL: bool, const DAMPED: bool>(&mut self) -> Result<()> {
        let w = &mut self.world;
        let dt = w.dt();
        let (lo, hi) = w.settings.domain;
        let p = &mut w.particles;
        let n = p.len();
        // Empty when stale: the displacement is then recomputed before the next step.
        let ref_pos = self.check.ref_pos(n);
        let mut max_disp2 = self.check.max_disp2();
        let (force, torque) = (&w.force[..n], &w.torque[..n]);
        let (acc_force, acc_torque) = (&mut w.acc_force[..n], &mut w.acc_torque[..n]);
        let (external, fixity) = (&p.external_force[..n], &p.fixity[..n]);
        let (mut energy, mut block, mut left) = (BlockSum::<2>::default(), [0.0; 2], BLOCK);
        // The check of `World::check_particle` without branches, as the reference engine's:
        // a position outside the domain or not a number fails the comparisons, `w - w` is
        // zero for a finite spin; the first failure is reported by that check below.
        let (lo, hi) = (lanes(lo), lanes(hi));
        let (mut inside, mut probe_w) = (lo.simd_le(lo), 0.0);
        // In the arena's order, which needs no handle lookups; a body's index is its disk's.
        for (h, rb) in self.dynamics.bodies.iter() {
            let i = h.into_raw_parts().0 as usize;
            let (x, v, om) = (from_rapier(rb.translation()), from_rapier(rb.linvel()), rb.angvel());
            let ext = if GENERAL { external[i] } else { Vec2::zeros() };
            let sums = (acc_force[i], ext, acc_torque[i]);
            let moved = (force[i], torque[i]);
            let fix = if GENERAL { fixity[i] } else { crate::model::Fixity::FREE };
            let [damping, input] = disk_energy::<GENERAL, DAMPED>(sums, moved, (p.vel[i], v), (p.omega[i], om), fix);
            block[0] += damping;
            block[1] += input;
            left -= 1;
            if left == 0 {
                energy.add(std::mem::take(&mut block));
                energy.close();
                left = BLOCK;
            }
            acc_force[i] = Vec2::zeros();
            acc_torque[i] = 0.0;
            p.pos[i] = x;
            p.vel[i] = v;
            p.omega[i] = om;
            p.rot[i] += om * dt;
            let xl = lanes(x);
            inside = inside & xl.simd_ge(lo) & xl.simd_le(hi);
            probe_w += om - om;
            if let Some(&x0) = ref_pos.get(i) {
                let [dx, dy] = (xl - lanes(x0)).to_array();
                let d2 = dx * dx + dy * dy;
                if d2 > max_disp2 {
                    max_disp2 = d2;
                }
            }
        }
        if left != BLOCK {
            energy.add(block);
            energy.close();
        }
        let all_ok = inside.all() && probe_w == 0.0;
        w.acc_dirty = false;
        let [damping, input] = energy.total();
        w.energy.damping += 0.5 * dt * damping;
        w.energy.external_work += 0.5 * dt * input;
        self.check.record(max_disp2);
        if !all_ok {
            // Report exactly what the per-disk check says, for the first disk that fails it.
            for i in 0..n {
                self.world.check_particle(i)?;
            }
        }
        Ok(())
    }
}
