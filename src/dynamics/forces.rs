//! The force layer: every interaction of docs/MODEL.md §2 evaluated from the current
//! positions, in a fixed order, so both engines compute bit-identical forces from identical
//! states. These are the loops; [`super::serial`] and [`super::parallel`] run them over a
//! step's lists, and [`super::disk_load`] turns the sums into what moves each disk.

use super::{BondBreak, BondSet, WallLoad};
use crate::contact::store::{split_key, ContactStore};
use crate::contact::{contact_bond, effective_mass, linear_contact, spring_energy, BondForce, LinearForce};
use crate::math::{perp, Vec2};
use crate::model::{BondParams, ContactParams, GroupId, PairTable, ParticleSet, Wall};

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
