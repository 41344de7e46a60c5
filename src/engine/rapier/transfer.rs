//! The integration of the disks by Rapier: the shared force layer's sums turned into each
//! body's load, Rapier's symplectic Euler integrators applied to the body it holds, and the
//! integrated disk read back, checked and booked in the energy ledger, in one pass.

use rapier2d_f64::dynamics::RigidBodyForces;

use super::{from_rapier, to_rapier, RapierEngine};
use crate::dynamics::{disk_energy, disk_load, BlockSum, BLOCK};
use crate::error::Result;
use crate::math::{lanes, vec2, Vec2};

impl RapierEngine {
    /// Integrates every disk over one step with Rapier's integrators
    /// (`RigidBodyForces::integrate`, then `RigidBodyVelocity::integrate`: symplectic Euler,
    /// the step `PhysicsPipeline::step` takes for a body with no contacts and no joints,
    /// without its islands and solver set-up). The load is the contact forces plus the
    /// external forces, locally damped (`disk_load`, left in `World::force` as the reference
    /// engine leaves them); a prescribed degree of freedom gets none, so its velocity
    /// persists. Then the disk is read back, checked, its displacement since the last
    /// detection tracked, and the step's damping and external work added to the energy
    /// ledger (`disk_energy`, block by block as the reference engine does); the force loops'
    /// sums are zeroed for the next step.
    #[inline(always)]
    pub(super) fn integrate(&mut self) -> Result<()> {
        match (self.general, self.world.settings.local_damping > 0.0) {
            (false, false) => self.integrate_with::<false, false>(),
            (false, true) => self.integrate_with::<false, true>(),
            (true, false) => self.integrate_with::<true, false>(),
            (true, true) => self.integrate_with::<true, true>(),
        }
    }

    /// [`Self::integrate`], for disks with prescribed velocities or external forces
    /// (`GENERAL`) or not, and with the local damping on (`DAMPED`) or off.
    // `x - x` is meant: zero exactly when `x` is finite.
    #[allow(clippy::eq_op)]
    #[inline(always)]
    fn integrate_with<const GENERAL: bool, const DAMPED: bool>(&mut self) -> Result<()> {
        let w = &mut self.world;
        let dt = w.dt();
        let alpha = w.settings.local_damping;
        let (lo, hi) = w.settings.domain;
        let p = &mut w.particles;
        let n = p.len();
        // Empty when stale: the displacement is then recomputed before the next step.
        let ref_pos = self.check.ref_pos(n);
        let mut max_disp2 = self.check.max_disp2();
        let (force, torque) = (&mut w.force[..n], &mut w.torque[..n]);
        let (acc_force, acc_torque) = (&mut w.acc_force[..n], &mut w.acc_torque[..n]);
        let (external, fixity) = (&p.external_force[..n], &p.fixity[..n]);
        let (mut energy, mut block, mut left) = (BlockSum::<2>::default(), [0.0; 2], BLOCK);
        // The check of `World::check_particle` without branches, as the reference engine's:
        // a position outside the domain or not a number fails the comparisons, `w - w` is
        // zero for a finite spin; the first failure is reported by that check below.
        let (lo, hi) = (lanes(lo), lanes(hi));
        let (mut inside, mut probe_w) = (lo.simd_le(lo), 0.0);
        let (pos, vel, omega, rot) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.omega[..n], &mut p.rot[..n]);
        // In the arena's order, which needs no handle lookups; a body's arena index is its
        // disk's (asserted when the bodies were made, and none is ever removed), and counting
        // `i` in `0..n` lets the compiler drop the bounds checks of the slices above.
        for (i, (h, rb)) in (0..n).zip(self.dynamics.bodies.iter_mut()) {
            debug_assert_eq!(h.into_raw_parts().0 as usize, i);
            let fix = if GENERAL { fixity[i] } else { crate::model::Fixity::FREE };
            let ext = if GENERAL { external[i] } else { Vec2::zeros() };
            let sums = (acc_force[i], ext, acc_torque[i]);
            let (v0, w0) = (vel[i], omega[i]);
            let (f, t) = disk_load::<DAMPED>(alpha, sums, (v0, w0), fix);
            force[i] = f;
            torque[i] = t;
            let (fa, ta) = if GENERAL {
                (vec2(if fix.x { 0.0 } else { f.x }, if fix.y { 0.0 } else { f.y }), if fix.rotation { 0.0 } else { t })
            } else {
                (f, t)
            };
            let load = RigidBodyForces { force: to_rapier(fa), torque: ta, ..RigidBodyForces::default() };
            let mprops = rb.mass_properties();
            let vels = load.integrate(dt, rb.vels(), mprops);
            let pose = vels.integrate(dt, rb.position(), &mprops.local_mprops.local_com);
            rb.set_vels(vels, false);
            rb.set_position(pose, false);
            let (x, v, om) = (from_rapier(pose.translation), from_rapier(vels.linvel), vels.angvel);
            let [damping, input] = disk_energy::<GENERAL, DAMPED>(sums, (f, t), (v0, v), (w0, om), fix);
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
            pos[i] = x;
            vel[i] = v;
            omega[i] = om;
            rot[i] += om * dt;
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
