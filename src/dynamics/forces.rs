//! The force layer: every interaction of docs/MODEL.md §2 evaluated from the current
//! positions, in a fixed order, so both engines compute bit-identical forces from identical
//! states.

use super::{BondBreak, BondSet, World};
use crate::contact::store::{split_key, ContactStore};
use crate::contact::{contact_bond, effective_mass, linear_contact, local_damping, BondForce, LinearForce};
use crate::error::Result;
use crate::math::{cross, perp, spin_velocity, Vec2};
use crate::model::{Fixity, GroupId, PairTable};

/// Overlap beyond this fraction of the smaller radius means the run is unstable.
pub(super) const MAX_OVERLAP_FRACTION: f64 = 0.5;

/// What a disk-disk contact is computed from: the disks' arrays, cut to one length, the pair
/// table and the time step.
pub(super) struct Kin<'a> {
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub group: &'a [GroupId],
    pub table: &'a PairTable,
    pub dt: f64,
}

/// A disk pair evaluated by [`Kin::disk_pair`].
pub(super) enum DiskPair {
    /// The disks do not touch.
    Apart,
    /// The overlap (m) is too deep: the step fails.
    TooDeep(f64),
    /// In contact: the contact law's forces, the contact point, and the force on `j`
    /// (minus that on `i`).
    Contact { lf: LinearForce, xc: Vec2, f: Vec2 },
}

impl Kin<'_> {
    /// Disks `i < j` with shear history `fs_prev`: the linear contact law at their current
    /// overlap. Every contact loop of both engines calls this, so all compute the same bits.
    #[inline(always)]
    pub(super) fn disk_pair(&self, i: usize, j: usize, fs_prev: f64) -> DiskPair {
        let (pos, radius) = (self.pos, self.radius);
        let dvec = pos[j] - pos[i];
        let (ri, rj) = (radius[i], radius[j]);
        let d2 = dvec.norm_squared();
        if d2 >= (ri + rj) * (ri + rj) {
            return DiskPair::Apart;
        }
        let d = d2.sqrt();
        let overlap = ri + rj - d;
        if overlap > MAX_OVERLAP_FRACTION * ri.min(rj) {
            return DiskPair::TooDeep(overlap);
        }
        let nrm = dvec / d;
        let t = perp(nrm);
        let xc = pos[i] + (ri - 0.5 * overlap) * nrm;
        let vrel = relative_velocity(pos, self.vel, self.omega, i, j, xc);
        let c = self.table.get(self.group[i], self.group[j]);
        // The effective mass only enters the dashpots.
        let me = if c.normal_damping > 0.0 || c.shear_damping > 0.0 {
            effective_mass(self.mass[i], self.mass[j])
        } else {
            0.0
        };
        let lf = linear_contact(c, overlap, vrel.dot(&t) * self.dt, fs_prev, -vrel.dot(&nrm), vrel.dot(&t), me);
        DiskPair::Contact { lf, xc, f: lf.fn_ * nrm + lf.fs_total * t }
    }
}

impl World {
    pub(super) fn zero_forces(&mut self) {
        for f in self.force.iter_mut() {
            *f = Vec2::zeros();
        }
        for t in self.torque.iter_mut() {
            *t = 0.0;
        }
        for l in self.wall_loads.iter_mut() {
            *l = Default::default();
        }
    }

    /// The bonds, in their order. Every array is cut to one length first, so that the loop
    /// reads contiguous data without reloading the vectors or checking their bounds more than
    /// once per disk; the arithmetic is that of the contact law, in its order.
    pub(super) fn bond_forces(&mut self) -> Result<()> {
        let (dt, time, step) = (self.dt(), self.time, self.step);
        let p = &self.particles;
        let n = p.len();
        let (pos, vel, omega, radius, mass, group) =
            (&p.pos[..n], &p.vel[..n], &p.omega[..n], &p.radius[..n], &p.mass[..n], &p.group[..n]);
        let (force, torque) = (&mut self.force[..n], &mut self.torque[..n]);
        let table = &self.pairs;
        let BondSet { i: bi, j: bj, d0, fn_: bfn, fs: bfs, broken, params, breaks, .. } = &mut self.bonds;
        let m = bi.len();
        let (bi, bj, d0, params) = (&bi[..m], &bj[..m], &d0[..m], &params[..m]);
        let (bfn, bfs, broken) = (&mut bfn[..m], &mut bfs[..m], &mut broken[..m]);
        for b in 0..m {
            let (i, j) = (bi[b] as usize, bj[b] as usize);
            let dvec = pos[j] - pos[i];
            let d = dvec.norm();
            let n = dvec / d;
            let t = perp(n);
            let overlap = radius[i] + radius[j] - d;
            let xc = pos[i] + (radius[i] - 0.5 * overlap) * n;
            let vrel = relative_velocity(pos, vel, omega, i, j, xc);
            let ds = vrel.dot(&t) * dt;
            if !broken[b] {
                match contact_bond(&params[b], d, d0[b], ds, bfs[b]) {
                    BondForce::Intact { fn_, fs } => {
                        bfn[b] = fn_;
                        bfs[b] = fs;
                        apply_pair(pos, force, torque, i, j, xc, fn_ * n + fs * t);
                    }
                    BondForce::Broken { cause, fn_, fs } => {
                        broken[b] = true;
                        bfn[b] = 0.0;
                        bfs[b] = 0.0;
                        breaks.push(BondBreak {
                            time,
                            step,
                            bond: b,
                            pair: (i, j),
                            position: xc,
                            cause,
                            normal_force: fn_,
                            shear_force: fs,
                        });
                    }
                }
            } else {
                // A broken bond is an ordinary linear contact whose touching point is the
                // bonded reference distance (PFC's reference gap), so an overlapping chain
                // that tore apart does not spring open.
                let gap_overlap = d0[b] - d;
                if gap_overlap > 0.0 {
                    let c = *table.get(group[i], group[j]);
                    let (vn, vt) = (-vrel.dot(&n), vrel.dot(&t));
                    let me = effective_mass(mass[i], mass[j]);
                    let lf = linear_contact(&c, gap_overlap, ds, bfs[b], vn, vt, me);
                    bfn[b] = lf.fn_;
                    bfs[b] = lf.fs;
                    apply_pair(pos, force, torque, i, j, xc, lf.fn_ * n + lf.fs_total * t);
                } else {
                    bfn[b] = 0.0;
                    bfs[b] = 0.0;
                }
            }
        }
        Ok(())
    }

    /// The error of a disk pair overlapping too deeply.
    pub(super) fn too_deep_error(&self, i: usize, j: usize, overlap: f64) -> crate::Error {
        self.unstable(
            i,
            &format!("its overlap with particle {j} is {overlap:.3e} m, over half the smaller radius"),
            "the loading is too fast or the time step too large: lower the wall velocity or servo max_speed, raise damping, or use TimeStep::Auto",
        )
    }

    /// The disk-wall contacts of the candidates `wall_pairs` (sorted, so grouped by wall):
    /// one run per wall with the wall's segment, velocity and load held in registers, and
    /// the disks' arrays cut to one length. The arithmetic is that of `Wall::closest_point`
    /// and the contact law, in their order; a wall's load sums its contacts in key order
    /// from zero, as before.
    pub(super) fn wall_contact_forces(&mut self, wall_pairs: &[u64]) -> Result<()> {
        let dt = self.dt();
        let mut next: ContactStore = std::mem::take(&mut self.next_wall_contacts);
        next.clear();
        let p = &self.particles;
        let n = p.len();
        let (pos, vel, omega, radius, mass, group) =
            (&p.pos[..n], &p.vel[..n], &p.omega[..n], &p.radius[..n], &p.mass[..n], &p.group[..n]);
        let (force, torque) = (&mut self.force[..n], &mut self.torque[..n]);
        let (prev, table) = (&self.wall_contacts, &self.pairs);
        let mut hist = 0usize;
        let mut too_deep = None;
        let mut rest = wall_pairs;
        'walls: while let Some(&first) = rest.first() {
            let w = split_key(first).0;
            let run = rest.partition_point(|&k| split_key(k).0 == w);
            let (keys, tail) = rest.split_at(run);
            rest = tail;
            let wall = &self.walls[w];
            let (a, ab, wv, wg) = (wall.a, wall.b - wall.a, wall.velocity, wall.group);
            let ab2 = ab.norm_squared();
            let mut load = self.wall_loads[w];
            for &key in keys {
                let i = split_key(key).1;
                let (x, r) = (pos[i], radius[i]);
                // `Wall::closest_point`.
                let q = a + ((x - a).dot(&ab) / ab2).clamp(0.0, 1.0) * ab;
                let dvec = x - q;
                let d2 = dvec.norm_squared();
                if d2 >= r * r {
                    continue;
                }
                let d = d2.sqrt();
                let overlap = r - d;
                if overlap > MAX_OVERLAP_FRACTION * r {
                    self.wall_loads[w] = load;
                    too_deep = Some((i, w, overlap));
                    break 'walls;
                }
                let nrm = dvec / d;
                let t = perp(nrm);
                let xc = x - (r - 0.5 * overlap) * nrm;
                let vrel = vel[i] + spin_velocity(omega[i], xc - x) - wv;
                let c = table.get(wg, group[i]);
                let fs_prev = prev.cursor_take(&mut hist, key);
                let lf = linear_contact(c, overlap, vrel.dot(&t) * dt, fs_prev, -vrel.dot(&nrm), vrel.dot(&t), mass[i]);
                let f = lf.fn_ * nrm + lf.fs_total * t;
                next.push(key, lf.fn_, lf.fs);
                force[i] += f;
                torque[i] += cross(xc - x, f);
                load.force -= f;
                load.contacts += 1;
                load.kn_sum += c.kn;
            }
            self.wall_loads[w] = load;
        }
        if let Some((i, w, overlap)) = too_deep {
            self.next_wall_contacts = next;
            return Err(self.unstable(
                i,
                &format!("its overlap with wall '{}' is {overlap:.3e} m, over half its radius", self.walls[w].name),
                "the wall moves too fast or the time step is too large: lower the wall velocity or servo max_speed, or use TimeStep::Auto",
            ));
        }
        self.next_wall_contacts = std::mem::replace(&mut self.wall_contacts, next);
        Ok(())
    }
}

/// What moves a disk this step: its contact force plus its external force, and its torque,
/// each free degree of freedom locally damped against the velocity `v`, `w` (`DAMPED`, with
/// `alpha`); a prescribed one is not damped, its force is the reaction. Both engines call
/// this in their pass over the disks after the forces, so both move them by the same bits.
#[inline(always)]
pub(crate) fn disk_load<const DAMPED: bool>(
    alpha: f64,
    (force, external, torque): (Vec2, Vec2, f64),
    (v, w): (Vec2, f64),
    fix: Fixity,
) -> (Vec2, f64) {
    let f = force + external;
    let f = Vec2::new(
        if DAMPED && !fix.x { local_damping(alpha, f.x, v.x) } else { f.x },
        if DAMPED && !fix.y { local_damping(alpha, f.y, v.y) } else { f.y },
    );
    let t = if DAMPED && !fix.rotation { local_damping(alpha, torque, w) } else { torque };
    (f, t)
}

/// Applies equal and opposite `f` (on `j`) at `xc`.
#[inline(always)]
pub(super) fn apply_pair(pos: &[Vec2], force: &mut [Vec2], torque: &mut [f64], i: usize, j: usize, xc: Vec2, f: Vec2) {
    let (ti, tj) = (cross(xc - pos[i], -f), cross(xc - pos[j], f));
    force[i] -= f;
    force[j] += f;
    torque[i] += ti;
    torque[j] += tj;
}

/// Relative velocity of `j` with respect to `i` at `xc`.
#[inline(always)]
pub(super) fn relative_velocity(pos: &[Vec2], vel: &[Vec2], omega: &[f64], i: usize, j: usize, xc: Vec2) -> Vec2 {
    (vel[j] + spin_velocity(omega[j], xc - pos[j])) - (vel[i] + spin_velocity(omega[i], xc - pos[i]))
}
