//! The disk-contact loop of both engines, which keep their candidate pairs between steps (a
//! Verlet list): each candidate is a *slot* with its own shear history, so no merge against
//! the previous step's contact store is needed, and bonded pairs are left out once per
//! rebuild instead of once per step.
//!
//! Which candidates an engine holds does not change the result, as long as every touching
//! pair is one: the pairs are filtered on the gap, taken in key order, and their shear
//! history comes from the contact store when the slots are made. The parallel variant adds
//! the forces to the disks in the serial loop's order, so its result is the same too. The
//! disks are cut into chunks of consecutive indices, and a chunk owns the slots whose first
//! disk it holds. Since slots are sorted by first disk, every contribution a disk receives
//! from an earlier chunk's slot comes, in the serial loop, before any from its own chunk.
//! So: first the slots that reach into a later chunk ("cross" slots, a few per cent) are
//! evaluated in parallel; then every chunk, in parallel, adds what its disks receive from
//! cross slots (in slot order) and runs the serial loop over its own slots, taking the cross
//! slots' results instead of evaluating them again and adding only their first disk's share.
//! The result does not depend on the number of threads.

use rayon::prelude::*;

use super::World;
use crate::contact::store::{split_key, ContactStore};
use crate::error::Result;
use crate::math::{cross, Vec2};

use super::forces::{apply_pair, DiskPair, Kin};

/// What one slot gives this step.
#[derive(Copy, Clone, Debug, Default)]
enum SlotResult {
    /// The disks do not touch.
    #[default]
    Apart,
    /// The overlap is too deep: the step fails.
    TooDeep(f64),
    /// A contact: the force on `j` (minus that on `i`), the torques of `apply_pair`, and the
    /// contact law's normal and elastic shear forces.
    Contact { f: Vec2, ti: f64, tj: f64, fn_: f64, fs: f64 },
}

/// Candidate pairs held between neighbour-list rebuilds, with their shear history.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairSlots {
    /// Sorted keys `(i << 32) | j` of the candidates, `i < j < n`, bonded pairs left out.
    keys: Vec<u64>,
    /// Each slot's shear history: its elastic shear force if it touched at the last step,
    /// else zero (what the contact store would give it).
    hist: Vec<f64>,
    /// The number of disks the slots were made for.
    n: usize,
    /// False until prepared, and after a failed step: the history must be taken from the
    /// contact store again.
    valid: bool,
    /// The parallel loop's plan, if it has one.
    plan: Option<Plan>,
}

/// How the parallel loop cuts the work.
#[derive(Clone, Debug, Default)]
struct Plan {
    /// Chunk `c` holds the disks `disk_start[c]..disk_start[c + 1]` and the slots
    /// `slot_start[c]..slot_start[c + 1]`.
    disk_start: Vec<usize>,
    slot_start: Vec<usize>,
    /// The cross slots in increasing order; chunk `c`'s are `cross[cross_start[c]..cross_start[c + 1]]`.
    cross: Vec<u32>,
    cross_start: Vec<usize>,
    /// What chunk `c`'s disks receive: positions in `cross`, in increasing order, at
    /// `incoming[incoming_start[c]..incoming_start[c + 1]]`.
    incoming: Vec<u32>,
    incoming_start: Vec<usize>,
    /// The cross slots' results of this step.
    cross_out: Vec<SlotResult>,
    /// The new contacts of each chunk, at its slots' positions; and how many it has.
    scratch_keys: Vec<u64>,
    scratch_fn: Vec<f64>,
    scratch_fs: Vec<f64>,
    count: Vec<usize>,
}

impl PairSlots {
    /// True when the slots must be prepared (again) before the next step.
    pub(crate) fn needs_prepare(&self, n: usize) -> bool {
        !self.valid || self.n != n
    }

    /// Marks the slots for preparation before the next step.
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Makes the slots from the sorted candidate keys, leaving out the bonded pairs
    /// (`bonded`, sorted) and taking each one's shear history from `prev`, the contact
    /// store of the last step. With `chunks` > 0, also plans the parallel loop for that many
    /// chunks of disks.
    pub(crate) fn prepare(&mut self, candidates: &[u64], bonded: &[u64], n: usize, prev: &ContactStore, chunks: usize) {
        self.keys.clear();
        self.hist.clear();
        let (mut b, mut hist) = (0usize, 0usize);
        for (k, &key) in candidates.iter().enumerate() {
            while b < bonded.len() && bonded[b] < key {
                b += 1;
            }
            if b < bonded.len() && bonded[b] == key {
                continue;
            }
            let (i, j) = split_key(key);
            assert!(i < j && j < n, "pair ({i}, {j}) out of range");
            assert!(k == 0 || key > candidates[k - 1], "candidate pairs not sorted");
            self.keys.push(key);
            self.hist.push(prev.cursor_take(&mut hist, key));
        }
        self.n = n;
        self.valid = true;
        if chunks > 0 {
            let mut plan = self.plan.take().unwrap_or_default();
            plan.build(&self.keys, n, chunks);
            self.plan = Some(plan);
        } else {
            self.plan = None;
        }
    }
}

impl Plan {
    fn build(&mut self, keys: &[u64], n: usize, chunks: usize) {
        let chunks = chunks.clamp(1, n.max(1));
        let m = keys.len();
        self.disk_start.clear();
        self.disk_start.extend((0..=chunks).map(|c| n * c / chunks));
        self.slot_start.clear();
        self.slot_start.extend(self.disk_start.iter().map(|&p| keys.partition_point(|&k| split_key(k).0 < p)));
        let chunk_of = |p: usize, starts: &[usize]| starts.partition_point(|&s| s <= p) - 1;
        self.cross.clear();
        self.cross_start.clear();
        for c in 0..chunks {
            self.cross_start.push(self.cross.len());
            let end = self.disk_start[c + 1];
            for s in self.slot_start[c]..self.slot_start[c + 1] {
                if split_key(keys[s]).1 >= end {
                    self.cross.push(s as u32);
                }
            }
        }
        self.cross_start.push(self.cross.len());
        // Bucket the cross slots by the chunk of their second disk, keeping their order.
        let mut per_chunk = vec![0usize; chunks + 1];
        for &s in &self.cross {
            per_chunk[chunk_of(split_key(keys[s as usize]).1, &self.disk_start) + 1] += 1;
        }
        for c in 0..chunks {
            per_chunk[c + 1] += per_chunk[c];
        }
        self.incoming_start.clone_from(&per_chunk);
        self.incoming.clear();
        self.incoming.resize(self.cross.len(), 0);
        for (k, &s) in self.cross.iter().enumerate() {
            let c = chunk_of(split_key(keys[s as usize]).1, &self.disk_start);
            self.incoming[per_chunk[c]] = k as u32;
            per_chunk[c] += 1;
        }
        self.cross_out.clear();
        self.cross_out.resize(self.cross.len(), SlotResult::Apart);
        self.scratch_keys.resize(m, 0);
        self.scratch_fn.resize(m, 0.0);
        self.scratch_fs.resize(m, 0.0);
        self.count.clear();
        self.count.resize(chunks, 0);
    }
}

impl Kin<'_> {
    /// Slot `(i, j)` with shear history `fs_prev`: the serial loop's arithmetic, in its
    /// order; the contact point comes back with a contact.
    #[inline(always)]
    fn evaluate(&self, i: usize, j: usize, fs_prev: f64) -> (SlotResult, Vec2) {
        match self.disk_pair(i, j, fs_prev) {
            DiskPair::Apart => (SlotResult::Apart, Vec2::zeros()),
            DiskPair::TooDeep(overlap) => (SlotResult::TooDeep(overlap), Vec2::zeros()),
            DiskPair::Contact { lf, xc, f } => {
                let pos = self.pos;
                let (ti, tj) = (cross(xc - pos[i], -f), cross(xc - pos[j], f));
                (SlotResult::Contact { f, ti, tj, fn_: lf.fn_, fs: lf.fs }, xc)
            }
        }
    }
}

impl World {
    /// Computes the force and torque on every disk and the load on every wall, with the
    /// disk-disk candidates held in `slots` (prepared for the current disks, bonds and
    /// contact store) and `wall_pairs`, the sorted keys `(wall << 32) | i` of the disks that
    /// may touch a wall; in parallel on `pool` when given (the slots must then have been
    /// prepared with chunks). Bonded pairs are handled by the bond loop. The external forces
    /// and the local damping are left to each engine's pass over the disks
    /// ([`super::disk_load`]).
    pub(crate) fn compute_forces_slots(
        &mut self,
        slots: &mut PairSlots,
        wall_pairs: &[u64],
        pool: Option<&rayon::ThreadPool>,
    ) -> Result<()> {
        assert!(!slots.needs_prepare(self.particles.len()), "pair slots not prepared for this world");
        match pool {
            Some(pool) if slots.plan.is_some() => {
                pool.install(|| self.zero_forces_parallel());
                self.bond_forces()?;
                pool.install(|| self.disk_contacts_parallel(slots))?;
                self.wall_contact_forces(wall_pairs)?;
            }
            _ => {
                self.zero_forces();
                self.bond_forces()?;
                self.disk_contacts_serial(slots)?;
                self.wall_contact_forces(wall_pairs)?;
            }
        }
        Ok(())
    }

    /// The loop of `disk_contacts` over slots (measured: fewer instructions than a loop by
    /// rows that keeps the first disk's state in registers).
    fn disk_contacts_serial(&mut self, slots: &mut PairSlots) -> Result<()> {
        let dt = self.dt();
        let mut next = std::mem::take(&mut self.next_contacts);
        let p = &self.particles;
        let n = p.len();
        let (pos, vel, omega) = (&p.pos[..n], &p.vel[..n], &p.omega[..n]);
        let (radius, mass, group) = (&p.radius[..n], &p.mass[..n], &p.group[..n]);
        let (force, torque) = (&mut self.force[..n], &mut self.torque[..n]);
        let table = &self.pairs;
        let kin = Kin { pos, vel, omega, radius, mass, group, table, dt };
        let m = slots.keys.len();
        if next.len() < m {
            next.keys.resize(m, 0);
            next.fn_.resize(m, 0.0);
            next.fs.resize(m, 0.0);
        }
        let (keys, hist) = (&slots.keys[..m], &mut slots.hist[..m]);
        let (next_keys, next_fn, next_fs) = (&mut next.keys[..m], &mut next.fn_[..m], &mut next.fs[..m]);
        let mut count = 0;
        let mut too_deep = None;
        for s in 0..m {
            let key = keys[s];
            // `prepare` checked `i < j < n`; the indexing checks `j < n` again.
            let (i, j) = split_key(key);
            match kin.disk_pair(i, j, hist[s]) {
                DiskPair::Apart => hist[s] = 0.0,
                DiskPair::TooDeep(overlap) => {
                    too_deep = Some((i, j, overlap));
                    break;
                }
                DiskPair::Contact { lf, xc, f } => {
                    hist[s] = lf.fs;
                    next_keys[count] = key;
                    next_fn[count] = lf.fn_;
                    next_fs[count] = lf.fs;
                    count += 1;
                    apply_pair(pos, force, torque, i, j, xc, f);
                }
            }
        }
        next.truncate(count);
        if let Some((i, j, overlap)) = too_deep {
            self.next_contacts = next;
            slots.valid = false;
            return Err(self.too_deep_error(i, j, overlap));
        }
        self.next_contacts = std::mem::replace(&mut self.contacts, next);
        Ok(())
    }

    fn zero_forces_parallel(&mut self) {
        let chunk = 8192;
        self.force.par_chunks_mut(chunk).for_each(|f| f.fill(Vec2::zeros()));
        self.torque.par_chunks_mut(chunk).for_each(|t| t.fill(0.0));
        for l in self.wall_loads.iter_mut() {
            *l = Default::default();
        }
    }

    /// The disk-contact loop by chunks of disks (see the module documentation).
    fn disk_contacts_parallel(&mut self, slots: &mut PairSlots) -> Result<()> {
        let p = &self.particles;
        let n = p.len();
        let kin = Kin {
            pos: &p.pos[..n],
            vel: &p.vel[..n],
            omega: &p.omega[..n],
            radius: &p.radius[..n],
            mass: &p.mass[..n],
            group: &p.group[..n],
            table: &self.pairs,
            dt: self.dt(),
        };
        let PairSlots { keys, hist, plan, .. } = &mut *slots;
        let plan = plan.as_mut().expect("parallel loop without a plan");
        let (keys, hist) = (&keys[..], &mut hist[..]);
        let chunks = plan.count.len();
        // The cross slots, from the history of the last step (their owners write it below).
        {
            let (cross, hist) = (&plan.cross[..], &*hist);
            plan.cross_out.par_iter_mut().enumerate().with_min_len(256).for_each(|(k, out)| {
                let s = cross[k] as usize;
                let (i, j) = split_key(keys[s]);
                *out = kin.evaluate(i, j, hist[s]).0;
            });
        }
        // Each chunk: what its disks receive from cross slots, then its own slots.
        let Plan {
            disk_start,
            slot_start,
            cross,
            cross_start,
            incoming,
            incoming_start,
            cross_out,
            scratch_keys,
            scratch_fn,
            scratch_fs,
            count,
        } = plan;
        let cross_out = &cross_out[..];
        let mut work = Vec::with_capacity(chunks);
        {
            let (mut f, mut t) = (&mut self.force[..n], &mut self.torque[..n]);
            let (mut h, mut sk, mut sn, mut ss) =
                (&mut hist[..], &mut scratch_keys[..], &mut scratch_fn[..], &mut scratch_fs[..]);
            let mut cnt = &mut count[..];
            for c in 0..chunks {
                let (disks, slots) = (disk_start[c + 1] - disk_start[c], slot_start[c + 1] - slot_start[c]);
                let (fa, fr) = std::mem::take(&mut f).split_at_mut(disks);
                let (ta, tr) = std::mem::take(&mut t).split_at_mut(disks);
                let (ha, hr) = std::mem::take(&mut h).split_at_mut(slots);
                let (ka, kr) = std::mem::take(&mut sk).split_at_mut(slots);
                let (na, nr) = std::mem::take(&mut sn).split_at_mut(slots);
                let (sa, sr) = std::mem::take(&mut ss).split_at_mut(slots);
                let (ca, cr) = std::mem::take(&mut cnt).split_at_mut(1);
                (f, t, h, sk, sn, ss, cnt) = (fr, tr, hr, kr, nr, sr, cr);
                work.push((c, fa, ta, ha, ka, na, sa, ca));
            }
        }
        let too_deep = work
            .into_par_iter()
            .map(|(c, force, torque, hist, out_keys, out_fn, out_fs, count)| {
                let (p0, s0) = (disk_start[c], slot_start[c]);
                for &k in &incoming[incoming_start[c]..incoming_start[c + 1]] {
                    if let SlotResult::Contact { f, tj, .. } = cross_out[k as usize] {
                        let j = split_key(keys[cross[k as usize] as usize]).1 - p0;
                        force[j] += f;
                        torque[j] += tj;
                    }
                }
                let (pos, nd) = (&kin.pos[..n], force.len());
                let (mut next_cross, cross_end) = (cross_start[c], cross_start[c + 1]);
                let mut cross_slot = if next_cross < cross_end { cross[next_cross] as usize } else { usize::MAX };
                let mut w = 0;
                // Cut to one length, so that the compiler drops the bounds checks.
                let own = &keys[s0..slot_start[c + 1]];
                let ns = own.len();
                let (hist, out_keys, out_fn, out_fs) =
                    (&mut hist[..ns], &mut out_keys[..ns], &mut out_fn[..ns], &mut out_fs[..ns]);
                let (force, torque) = (&mut force[..nd], &mut torque[..nd]);
                for h in 0..ns {
                    let key = own[h];
                    let (i, j) = split_key(key);
                    if h + s0 == cross_slot {
                        // Evaluated before: the first disk's share only.
                        match cross_out[next_cross] {
                            SlotResult::Apart => hist[h] = 0.0,
                            SlotResult::TooDeep(overlap) => {
                                count[0] = w;
                                return Some((i, j, overlap));
                            }
                            SlotResult::Contact { f, ti, fn_, fs, .. } => {
                                hist[h] = fs;
                                out_keys[w] = key;
                                out_fn[w] = fn_;
                                out_fs[w] = fs;
                                w += 1;
                                force[i - p0] -= f;
                                torque[i - p0] += ti;
                            }
                        }
                        next_cross += 1;
                        cross_slot = if next_cross < cross_end { cross[next_cross] as usize } else { usize::MAX };
                        continue;
                    }
                    // The serial loop's body, with this chunk's disks and slots.
                    assert!(i < j && j < n, "pair ({i}, {j}) out of range");
                    let (li, lj) = (i - p0, j - p0);
                    assert!(li < lj && lj < nd);
                    match kin.disk_pair(i, j, hist[h]) {
                        DiskPair::Apart => hist[h] = 0.0,
                        DiskPair::TooDeep(overlap) => {
                            count[0] = w;
                            return Some((i, j, overlap));
                        }
                        DiskPair::Contact { lf, xc, f } => {
                            hist[h] = lf.fs;
                            out_keys[w] = key;
                            out_fn[w] = lf.fn_;
                            out_fs[w] = lf.fs;
                            w += 1;
                            let (ti, tj) = (crate::math::cross(xc - pos[i], -f), crate::math::cross(xc - pos[j], f));
                            force[li] -= f;
                            force[lj] += f;
                            torque[li] += ti;
                            torque[lj] += tj;
                        }
                    }
                }
                count[0] = w;
                None
            })
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .next();
        if let Some((i, j, overlap)) = too_deep {
            slots.valid = false;
            return Err(self.too_deep_error(i, j, overlap));
        }
        // The new store: each chunk's contacts after the earlier chunks'.
        let mut next = std::mem::take(&mut self.next_contacts);
        let total: usize = count.iter().sum();
        next.keys.resize(total, 0);
        next.fn_.resize(total, 0.0);
        next.fs.resize(total, 0.0);
        let mut segments = Vec::with_capacity(chunks);
        {
            let (mut k, mut fnv, mut fsv) = (&mut next.keys[..], &mut next.fn_[..], &mut next.fs[..]);
            for c in 0..chunks {
                let (ka, kr) = std::mem::take(&mut k).split_at_mut(count[c]);
                let (na, nr) = std::mem::take(&mut fnv).split_at_mut(count[c]);
                let (sa, sr) = std::mem::take(&mut fsv).split_at_mut(count[c]);
                (k, fnv, fsv) = (kr, nr, sr);
                segments.push((c, ka, na, sa));
            }
        }
        let (scratch_keys, scratch_fn, scratch_fs) = (&scratch_keys[..], &scratch_fn[..], &scratch_fs[..]);
        segments.into_par_iter().for_each(|(c, k, f, s)| {
            let (a, b) = (slot_start[c], slot_start[c] + count[c]);
            k.copy_from_slice(&scratch_keys[a..b]);
            f.copy_from_slice(&scratch_fn[a..b]);
            s.copy_from_slice(&scratch_fs[a..b]);
        });
        self.next_contacts = std::mem::replace(&mut self.contacts, next);
        Ok(())
    }
}
