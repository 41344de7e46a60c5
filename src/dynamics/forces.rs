//! The force layer: every interaction of docs/MODEL.md §2 evaluated from the current
//! positions, in a fixed order, so both engines compute bit-identical forces from identical
//! states.

use super::energy::{BlockSum, BLOCK};
use super::{BondBreak, BondSet, WallLoad, World};
use crate::contact::store::{split_key, ContactStore};
use crate::contact::{
    contact_bond, effective_mass, linear_contact, local_damping, local_damping_lanes, spring_energy, BondForce,
    LinearForce,
};
use crate::error::Result;
use crate::math::{from_lanes, lanes, perp, Lanes, Vec2};
use crate::model::{BondParams, ContactParams, Fixity, GroupId, PairTable, ParticleSet, Wall};

/// Overlap beyond this fraction of the smaller radius means the run is unstable.
pub(super) const MAX_OVERLAP_FRACTION: f64 = 0.5;

/// What a disk-disk contact is computed from: the disks' arrays, cut to one length, the pair
/// table (dense, row by row) and the time step.
pub(super) struct Kin<'a> {
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub group: &'a [GroupId],
    pub params: &'a [ContactParams],
    pub groups: usize,
    pub dt: f64,
    /// Whether any pair or bond has a dashpot: the loops without skip their terms.
    pub dashpots: bool,
}

/// A disk pair evaluated by [`Kin::disk_pair`].
pub(super) enum DiskPair {
    /// The disks do not touch.
    Apart,
    /// The overlap (m) is too deep: the step fails.
    TooDeep(f64),
    /// In contact: the contact law's forces, the force on `j` (minus that on `i`) and the
    /// torques on `i` and `j`.
    Contact { lf: LinearForce, f: Vec2, torques: (f64, f64) },
}

/// Entry `i` of `a` without a bounds check.
///
/// # Safety
/// `i < a.len()`.
#[inline(always)]
pub(super) unsafe fn at<T: Copy>(a: &[T], i: usize) -> T {
    debug_assert!(i < a.len(), "index {i} of {}", a.len());
    // SAFETY: the caller's.
    unsafe { *a.get_unchecked(i) }
}

/// The geometry of a touching pair `i < j` at centre distance `d` along the unit normal `n`
/// (from `i` to `j`) with overlap `overlap`: the lever arms `(li, lj)` from each centre to the
/// contact point (midway through the overlap), and the relative velocity of `j` with
/// respect to `i` at that point, as `(vn, vt)`: the rate at which the overlap grows and the
/// tangential velocity along `t = perp(n)`.
///
/// For disks the contact point lies on the normal, so a spin adds only a tangential
/// velocity (`omega l` on each side) and a tangential force `fs` has the torque `-l fs` on
/// each disk: no contact point, no cross products.
#[inline(always)]
pub(super) fn pair_motion(
    n: Vec2,
    (ri, rj): (f64, f64),
    overlap: f64,
    (vi, vj): (Vec2, Vec2),
    (wi, wj): (f64, f64),
) -> ((f64, f64), f64, f64) {
    let (li, lj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
    let dv = vj - vi;
    let vn = -(dv.x * n.x + dv.y * n.y);
    let vt = (dv.y * n.x - dv.x * n.y) - (wi * li + wj * lj);
    ((li, lj), vn, vt)
}

/// The force on `j` (minus that on `i`) of a normal force `fn_` and a shear force `fs` along
/// `t = perp(n)`, and the torques they put on `i` and `j` with the lever arms `l`.
#[inline(always)]
pub(super) fn pair_force(n: Vec2, fn_: f64, fs: f64, (li, lj): (f64, f64)) -> (Vec2, (f64, f64)) {
    let f = Vec2::new(fn_ * n.x - fs * n.y, fn_ * n.y + fs * n.x);
    (f, (-li * fs, -lj * fs))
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
            params: table.dense(),
            groups: table.n_groups(),
            dt,
            dashpots: table.has_dashpots(),
        }
    }

    /// The pair-table entry `e` (`PairTable::dense`).
    #[inline(always)]
    pub(super) fn entry(&self, e: u16) -> &'a ContactParams {
        &self.params[e as usize]
    }

    /// The contact parameters of disks `i` and `j`.
    ///
    /// # Safety
    /// `i, j < self.pos.len()`.
    #[inline(always)]
    unsafe fn params(&self, i: usize, j: usize) -> &'a ContactParams {
        // SAFETY: the caller's; the groups are those of the validated model.
        let (gi, gj) = unsafe { (at(self.group, i).index(), at(self.group, j).index()) };
        &self.params[gi * self.groups + gj]
    }

    /// Disks `i < j` with contact parameters `c` and shear history `fs_prev`: the linear
    /// contact law at their current overlap. Every contact loop of both engines calls this,
    /// so all compute the same bits.
    ///
    /// # Safety
    /// `i, j < self.pos.len()`.
    #[inline(always)]
    pub(super) unsafe fn disk_pair<const DASHPOTS: bool>(
        &self,
        i: usize,
        j: usize,
        c: &ContactParams,
        fs_prev: f64,
    ) -> DiskPair {
        // SAFETY: the caller's.
        let (xi, xj, ri, rj) = unsafe { (at(self.pos, i), at(self.pos, j), at(self.radius, i), at(self.radius, j)) };
        let dvec = xj - xi;
        let d2 = dvec.x * dvec.x + dvec.y * dvec.y;
        let reach = ri + rj;
        if d2 >= reach * reach {
            return DiskPair::Apart;
        }
        let d = d2.sqrt();
        let overlap = reach - d;
        if overlap > MAX_OVERLAP_FRACTION * if ri < rj { ri } else { rj } {
            return DiskPair::TooDeep(overlap);
        }
        let n = dvec * (1.0 / d);
        // SAFETY: the caller's.
        let (v, w) = unsafe { ((at(self.vel, i), at(self.vel, j)), (at(self.omega, i), at(self.omega, j))) };
        let (levers, vn, vt) = pair_motion(n, (ri, rj), overlap, v, w);
        // The effective mass only enters the dashpots.
        // SAFETY: the caller's.
        let me = if DASHPOTS { unsafe { effective_mass(at(self.mass, i), at(self.mass, j)) } } else { 0.0 };
        let lf = linear_contact::<DASHPOTS>(c, overlap, fs_prev, (vn, vt), self.dt, me);
        let (f, torques) = pair_force(n, lf.fn_, lf.fs_total, levers);
        DiskPair::Contact { lf, f, torques }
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
/// (as interactions `b0..`), their breaks appended to `breaks` with `time` and `step` and the
/// energy they held; returns the energy slip and dashpots dissipated. The geometry is that
/// of a contact ([`pair_motion`], [`pair_force`]).
///
/// # Safety
/// Every bond's disks are below `kin.pos.len()`.
#[inline(always)]
pub(super) unsafe fn bond_loop<S: Sink, const DASHPOTS: bool>(
    kin: &Kin,
    (time, step): (f64, u64),
    bonds: BondRange<'_>,
    b0: usize,
    sink: &mut S,
    breaks: &mut Vec<BondBreak>,
) -> [f64; 2] {
    let (pos, vel, omega, radius, mass, dt) = (kin.pos, kin.vel, kin.omega, kin.radius, kin.mass, kin.dt);
    let m = bonds.len();
    let BondRange { i: bi, j: bj, d0, params, fn_: bfn, fs: bfs, broken } = bonds;
    let (bi, bj, d0, params) = (&bi[..m], &bj[..m], &d0[..m], &params[..m]);
    let (bfn, bfs, broken) = (&mut bfn[..m], &mut bfs[..m], &mut broken[..m]);
    let mut energy = [0.0; 2];
    for b in 0..m {
        let k = b0 + b;
        let (i, j) = (bi[b] as usize, bj[b] as usize);
        // SAFETY: the caller's.
        let (xi, xj, ri, rj) = unsafe { (at(pos, i), at(pos, j), at(radius, i), at(radius, j)) };
        let dvec = xj - xi;
        let d = (dvec.x * dvec.x + dvec.y * dvec.y).sqrt();
        let n = dvec * (1.0 / d);
        let overlap = ri + rj - d;
        // SAFETY: the caller's.
        let (v, w) = unsafe { ((at(vel, i), at(vel, j)), (at(omega, i), at(omega, j))) };
        let (levers, vn, vt) = pair_motion(n, (ri, rj), overlap, v, w);
        // SAFETY: the caller's.
        let me = if DASHPOTS { unsafe { effective_mass(at(mass, i), at(mass, j)) } } else { 0.0 };
        if !broken[b] {
            match contact_bond::<DASHPOTS>(&params[b], d, d0[b], bfs[b], (vn, vt), dt, me) {
                BondForce::Intact { fn_, fs, fn_total, fs_total, dashpot } => {
                    bfn[b] = fn_;
                    bfs[b] = fs;
                    if DASHPOTS {
                        energy[1] += dashpot;
                    }
                    let (f, torques) = pair_force(n, fn_total, fs_total, levers);
                    sink.pair(k, (i, j), f, torques);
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
                        position: xi + levers.0 * n,
                        cause,
                        normal_force: fn_,
                        shear_force: fs,
                        energy: spring_energy(params[b].kn, params[b].ks, fn_, fs),
                    });
                }
            }
        } else {
            // A broken bond is an ordinary linear contact whose touching point is the
            // bonded reference distance (PFC's reference gap), so an overlapping chain
            // that tore apart does not spring open.
            let gap_overlap = d0[b] - d;
            // SAFETY: the caller's.
            let c = unsafe { kin.params(i, j) };
            if gap_overlap > 0.0 {
                let lf = linear_contact::<DASHPOTS>(c, gap_overlap, bfs[b], (vn, vt), dt, me);
                bfn[b] = lf.fn_;
                bfs[b] = lf.fs;
                energy[0] += lf.slip;
                if DASHPOTS {
                    energy[1] += lf.dashpot;
                }
                let (f, torques) = pair_force(n, lf.fn_, lf.fs_total, levers);
                sink.pair(k, (i, j), f, torques);
            } else {
                energy[0] += spring_energy(c.kn, c.ks, 0.0, bfs[b]);
                bfn[b] = 0.0;
                bfs[b] = 0.0;
                sink.none(k);
            }
        }
    }
    energy
}

/// The disk-wall contacts of the candidates `wall_pairs` (sorted, so grouped by wall), the
/// first being interaction `k0`: one run per wall with the wall's segment, velocity and load
/// held in registers. A disk is tested first against the wall's line, whose distance is
/// never more than the segment's: most candidates end there. Where the disk's centre falls
/// beside the segment the normal is the line's; beyond an end it points from that end. A
/// wall's load sums its contacts in key order onto `loads` (zero at the start of the step).
/// The contacts go to `next` with their history from `prev`; the energy slip and dashpots
/// dissipated is added to `energy`. Stops at a contact too deep: `(disk, wall, overlap)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn wall_loop<S: Sink, const DASHPOTS: bool>(
    kin: &Kin,
    walls: &[Wall],
    wall_pairs: &[u64],
    (prev, next): (&ContactStore, &mut ContactStore),
    loads: &mut [WallLoad],
    k0: usize,
    sink: &mut S,
    energy: &mut [f64; 2],
) -> Option<(usize, usize, f64)> {
    let (pos, vel, omega, radius, mass, group, dt) =
        (kin.pos, kin.vel, kin.omega, kin.radius, kin.mass, kin.group, kin.dt);
    let mut hist = 0usize;
    let mut k = k0;
    let mut rest = wall_pairs;
    while let Some(&first) = rest.first() {
        let w = split_key(first).0;
        let run = rest.partition_point(|&k| split_key(k).0 == w);
        let (keys, tail) = rest.split_at(run);
        rest = tail;
        let wall = &walls[w];
        let (a, b, wv) = (wall.a, wall.b, wall.velocity);
        let ab = b - a;
        let len = ab.norm();
        let u = ab * (1.0 / len);
        let side = perp(u);
        let row = &kin.params[wall.group.index() * kin.groups..][..kin.groups];
        let mut load = loads[w];
        for &key in keys {
            let i = split_key(key).1;
            let (x, r) = (pos[i], radius[i]);
            let rel = x - a;
            let h = rel.x * side.x + rel.y * side.y;
            if h.abs() >= r {
                sink.none(k);
                k += 1;
                continue;
            }
            let along = rel.x * u.x + rel.y * u.y;
            let (nrm, d) = if along > 0.0 && along < len {
                (side * h.signum(), h.abs())
            } else {
                let dvec = if along <= 0.0 { rel } else { x - b };
                let d = dvec.norm();
                if d >= r {
                    sink.none(k);
                    k += 1;
                    continue;
                }
                (dvec * (1.0 / d), d)
            };
            let overlap = r - d;
            if overlap > MAX_OVERLAP_FRACTION * r {
                loads[w] = load;
                return Some((i, w, overlap));
            }
            let l = r - 0.5 * overlap;
            let vrel = vel[i] - wv;
            let vn = -(vrel.x * nrm.x + vrel.y * nrm.y);
            let vt = (vrel.y * nrm.x - vrel.x * nrm.y) - omega[i] * l;
            let c = &row[group[i].index()];
            let fs_prev = prev.cursor_take(&mut hist, key);
            let lf = linear_contact::<DASHPOTS>(c, overlap, fs_prev, (vn, vt), dt, mass[i]);
            energy[0] += lf.slip;
            if DASHPOTS {
                energy[1] += lf.dashpot;
            }
            let (f, (_, t)) = pair_force(nrm, lf.fn_, lf.fs_total, (0.0, l));
            next.push(key, lf.fn_, lf.fs);
            sink.disk(k, i, f, t);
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
    let f = lanes(force) + lanes(external);
    let f = if !DAMPED {
        f
    } else if fix.x || fix.y {
        let (damped, f) = (local_damping_lanes(alpha, f, lanes(v)).to_array(), f.to_array());
        Lanes::new([if fix.x { f[0] } else { damped[0] }, if fix.y { f[1] } else { damped[1] }])
    } else {
        local_damping_lanes(alpha, f, lanes(v))
    };
    let t = if DAMPED && !fix.rotation { local_damping(alpha, torque, w) } else { torque };
    (from_lanes(f), t)
}

/// One disk's share of a step's energy, as `[damping, external]` sums of force times
/// `v0 + v1` and torque times `w0 + w1` (the caller halves them and multiplies by the step,
/// block by block): what local damping took (the undamped load less what moved the disk)
/// and, with `GENERAL`, what external forces and prescribed velocities put in (a prescribed
/// degree of freedom's contact force is a reaction the prescription works against). `sums`
/// are the force loops' sums, `moved` what `disk_load` made of them; leapfrog's kinetic
/// energy changes by exactly what moved the disk times `(v0 + v1) / 2 dt`.
#[inline(always)]
pub(crate) fn disk_energy<const GENERAL: bool, const DAMPED: bool>(
    (sum_f, external, sum_t): (Vec2, Vec2, f64),
    (f, t): (Vec2, f64),
    (v0, v1): (Vec2, Vec2),
    (w0, w1): (f64, f64),
    fix: Fixity,
) -> [f64; 2] {
    let (vs, ws) = (lanes(v0) + lanes(v1), w0 + w1);
    let damping = if DAMPED {
        let [x, y] = ((lanes(sum_f) + lanes(external) - lanes(f)) * vs).to_array();
        x + y + (sum_t - t) * ws
    } else {
        0.0
    };
    let input = if GENERAL {
        let [vx, vy] = vs.to_array();
        let part = |fixed: bool, sum: f64, ext: f64, v: f64| if fixed { -sum * v } else { ext * v };
        part(fix.x, sum_f.x, external.x, vx)
            + part(fix.y, sum_f.y, external.y, vy)
            + if fix.rotation { -sum_t * ws } else { 0.0 }
    } else {
        0.0
    };
    [damping, input]
}
