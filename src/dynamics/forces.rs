//! The force layer: every interaction of docs/MODEL.md §2 evaluated from the current
//! positions, in a fixed order, so both engines compute bit-identical forces from identical
//! states.

use super::{BondBreak, BondSet, WallLoad, World};
use crate::contact::store::{split_key, ContactStore};
use crate::contact::{contact_bond, effective_mass, linear_contact, local_damping, BondForce, LinearForce};
use crate::error::Result;
use crate::math::{cross, perp, spin_velocity, Vec2};
use crate::model::{BondParams, Fixity, GroupId, PairTable, ParticleSet, Wall};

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

impl<'a> Kin<'a> {
    /// The arrays of `p`, cut to one length, with `table` and `dt`. Inlined, so that the
    /// loops keep the arrays in registers.
    #[inline(always)]
    pub(super) fn of(p: &'a ParticleSet, table: &'a PairTable, dt: f64) -> Self {
        let n = p.len();
        Kin {
            pos: &p.pos[..n],
            vel: &p.vel[..n],
            omega: &p.omega[..n],
            radius: &p.radius[..n],
            mass: &p.mass[..n],
            group: &p.group[..n],
            table,
            dt,
        }
    }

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

/// Where an interaction's forces go: straight onto its disks ([`Direct`], the serial loops),
/// or into a record per interaction that the parallel step adds to the disks afterwards, in
/// the serial loops' order. `k` is the interaction's index among those of the step (bonds,
/// then disk pairs, then wall pairs), which only the records use.
pub(super) trait Sink {
    /// Interaction `k` pushes `disks.1` by `f` and `disks.0` by `-f`, with their `torques`.
    fn pair(&mut self, k: usize, disks: (usize, usize), f: Vec2, torques: (f64, f64));
    /// Interaction `k`, a wall contact, pushes disk `i` by `f` with the torque `t`.
    fn disk(&mut self, k: usize, i: usize, f: Vec2, t: f64);
    /// Interaction `k` pushes nothing this step.
    fn none(&mut self, k: usize);
}

/// The sink of the serial loops: adds each force to the disks at once.
pub(super) struct Direct<'a> {
    pub force: &'a mut [Vec2],
    pub torque: &'a mut [f64],
}

impl Sink for Direct<'_> {
    #[inline(always)]
    fn pair(&mut self, _: usize, (i, j): (usize, usize), f: Vec2, (ti, tj): (f64, f64)) {
        self.force[i] -= f;
        self.force[j] += f;
        self.torque[i] += ti;
        self.torque[j] += tj;
    }

    #[inline(always)]
    fn disk(&mut self, _: usize, i: usize, f: Vec2, t: f64) {
        self.force[i] += f;
        self.torque[i] += t;
    }

    #[inline(always)]
    fn none(&mut self, _: usize) {}
}

/// A bond set's arrays for a range of bonds, each cut to the range's length.
pub(super) struct BondRange<'a> {
    pub i: &'a [u32],
    pub j: &'a [u32],
    pub d0: &'a [f64],
    pub params: &'a [BondParams],
    pub fn_: &'a mut [f64],
    pub fs: &'a mut [f64],
    pub broken: &'a mut [bool],
}

impl<'a> BondRange<'a> {
    /// All of `bonds`' arrays, and its break log.
    pub(super) fn of(bonds: &'a mut BondSet) -> (Self, &'a mut Vec<BondBreak>) {
        let BondSet { i, j, d0, fn_, fs, broken, params, breaks, .. } = bonds;
        let m = i.len();
        let range = BondRange {
            i: &i[..m],
            j: &j[..m],
            d0: &d0[..m],
            params: &params[..m],
            fn_: &mut fn_[..m],
            fs: &mut fs[..m],
            broken: &mut broken[..m],
        };
        (range, breaks)
    }

    /// Splits off the first `k` bonds.
    pub(super) fn split_at(self, k: usize) -> (Self, Self) {
        let (i, ir) = self.i.split_at(k);
        let (j, jr) = self.j.split_at(k);
        let (d0, d0r) = self.d0.split_at(k);
        let (params, pr) = self.params.split_at(k);
        let (fn_, fnr) = self.fn_.split_at_mut(k);
        let (fs, fsr) = self.fs.split_at_mut(k);
        let (broken, br) = self.broken.split_at_mut(k);
        (
            BondRange { i, j, d0, params, fn_, fs, broken },
            BondRange { i: ir, j: jr, d0: d0r, params: pr, fn_: fnr, fs: fsr, broken: br },
        )
    }

    /// The number of bonds.
    pub(super) fn len(&self) -> usize {
        self.i.len()
    }
}

/// The bonds of `bonds`, the first being bond `b0`, in their order: their forces into `sink`
/// (as interactions `b0..`), their breaks appended to `breaks` with `time` and `step`. The
/// arithmetic is that of the contact law, in its order.
#[inline(always)]
pub(super) fn bond_loop<S: Sink>(
    kin: &Kin,
    (time, step): (f64, u64),
    bonds: BondRange<'_>,
    b0: usize,
    sink: &mut S,
    breaks: &mut Vec<BondBreak>,
) {
    let (pos, vel, omega, radius, mass, group, table, dt) =
        (kin.pos, kin.vel, kin.omega, kin.radius, kin.mass, kin.group, kin.table, kin.dt);
    let m = bonds.len();
    let BondRange { i: bi, j: bj, d0, params, fn_: bfn, fs: bfs, broken } = bonds;
    let (bi, bj, d0, params) = (&bi[..m], &bj[..m], &d0[..m], &params[..m]);
    let (bfn, bfs, broken) = (&mut bfn[..m], &mut bfs[..m], &mut broken[..m]);
    for b in 0..m {
        let k = b0 + b;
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
                    let f = fn_ * n + fs * t;
                    sink.pair(k, (i, j), f, pair_torques(pos, i, j, xc, f));
                }
                BondForce::Broken { cause, fn_, fs } => {
                    broken[b] = true;
                    bfn[b] = 0.0;
                    bfs[b] = 0.0;
                    sink.none(k);
                    breaks.push(BondBreak {
                        time,
                        step,
                        bond: k,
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
                let f = lf.fn_ * n + lf.fs_total * t;
                sink.pair(k, (i, j), f, pair_torques(pos, i, j, xc, f));
            } else {
                bfn[b] = 0.0;
                bfs[b] = 0.0;
                sink.none(k);
            }
        }
    }
}

/// The disk-wall contacts of the candidates `wall_pairs` (sorted, so grouped by wall), the
/// first being interaction `k0`: one run per wall with the wall's segment, velocity and load
/// held in registers. The arithmetic is that of `Wall::closest_point` and the contact law,
/// in their order; a wall's load sums its contacts in key order onto `loads` (zero at the
/// start of the step). The contacts go to `next` with their history from `prev`. Stops at a
/// contact too deep: `(disk, wall, overlap)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn wall_loop<S: Sink>(
    kin: &Kin,
    walls: &[Wall],
    wall_pairs: &[u64],
    (prev, next): (&ContactStore, &mut ContactStore),
    loads: &mut [WallLoad],
    k0: usize,
    sink: &mut S,
) -> Option<(usize, usize, f64)> {
    let (pos, vel, omega, radius, mass, group, table, dt) =
        (kin.pos, kin.vel, kin.omega, kin.radius, kin.mass, kin.group, kin.table, kin.dt);
    let mut hist = 0usize;
    let mut k = k0;
    let mut rest = wall_pairs;
    while let Some(&first) = rest.first() {
        let w = split_key(first).0;
        let run = rest.partition_point(|&k| split_key(k).0 == w);
        let (keys, tail) = rest.split_at(run);
        rest = tail;
        let wall = &walls[w];
        let (a, ab, wv, wg) = (wall.a, wall.b - wall.a, wall.velocity, wall.group);
        let ab2 = ab.norm_squared();
        let mut load = loads[w];
        for &key in keys {
            let i = split_key(key).1;
            let (x, r) = (pos[i], radius[i]);
            // `Wall::closest_point`.
            let q = a + ((x - a).dot(&ab) / ab2).clamp(0.0, 1.0) * ab;
            let dvec = x - q;
            let d2 = dvec.norm_squared();
            if d2 >= r * r {
                sink.none(k);
                k += 1;
                continue;
            }
            let d = d2.sqrt();
            let overlap = r - d;
            if overlap > MAX_OVERLAP_FRACTION * r {
                loads[w] = load;
                return Some((i, w, overlap));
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
            sink.disk(k, i, f, cross(xc - x, f));
            k += 1;
            load.force -= f;
            load.contacts += 1;
            load.kn_sum += c.kn;
        }
        loads[w] = load;
    }
    None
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

    /// The bonds, in their order, onto the disks.
    pub(super) fn bond_forces(&mut self) {
        let (time, step, n) = (self.time, self.step, self.particles.len());
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let mut sink = Direct { force: &mut self.force[..n], torque: &mut self.torque[..n] };
        let (bonds, breaks) = BondRange::of(&mut self.bonds);
        bond_loop(&kin, (time, step), bonds, 0, &mut sink, breaks);
    }

    /// The error of a disk pair overlapping too deeply.
    pub(super) fn too_deep_error(&self, i: usize, j: usize, overlap: f64) -> crate::Error {
        self.unstable(
            i,
            &format!("its overlap with particle {j} is {overlap:.3e} m, over half the smaller radius"),
            "the loading is too fast or the time step too large: lower the wall velocity or servo max_speed, raise damping, or use TimeStep::Auto",
        )
    }

    /// The disk-wall contacts of the candidates `wall_pairs` (sorted, so grouped by wall),
    /// onto the disks and the walls' loads.
    pub(super) fn wall_contact_forces(&mut self, wall_pairs: &[u64]) -> Result<()> {
        let mut next: ContactStore = std::mem::take(&mut self.next_wall_contacts);
        next.clear();
        let n = self.particles.len();
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let mut sink = Direct { force: &mut self.force[..n], torque: &mut self.torque[..n] };
        let stores = (&self.wall_contacts, &mut next);
        let too_deep = wall_loop(&kin, &self.walls, wall_pairs, stores, &mut self.wall_loads, 0, &mut sink);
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
            "the wall moves too fast or the time step is too large: lower the wall velocity or servo max_speed, or use TimeStep::Auto",
        )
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

/// The torques on `i` and `j` of equal and opposite `f` (on `j`) at `xc`.
#[inline(always)]
pub(super) fn pair_torques(pos: &[Vec2], i: usize, j: usize, xc: Vec2, f: Vec2) -> (f64, f64) {
    (cross(xc - pos[i], -f), cross(xc - pos[j], f))
}

/// Relative velocity of `j` with respect to `i` at `xc`.
#[inline(always)]
pub(super) fn relative_velocity(pos: &[Vec2], vel: &[Vec2], omega: &[f64], i: usize, j: usize, xc: Vec2) -> Vec2 {
    (vel[j] + spin_velocity(omega[j], xc - pos[j])) - (vel[i] + spin_velocity(omega[i], xc - pos[i]))
}
