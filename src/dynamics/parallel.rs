//! The force computation on several threads, with the serial loops' result to the bit.
//!
//! A disk's force is a sum, and a sum of floating-point numbers depends on its order. The
//! serial step adds onto each disk its bonds (in bond order), then its contacts (in slot
//! order), then its wall contacts (in key order). Here the same loops run over pieces of
//! those lists in parallel, each interaction recording what it adds to its two disks
//! ([`Share`]); then each disk, in parallel, sums its records in that same order, from a list
//! made when the slots are prepared ([`Gather`]). Nothing depends on how the disks are
//! numbered, so a bag's chain and a soil whose disks lie anywhere split equally well, and
//! the result does not depend on the number of threads.

use rayon::prelude::*;

use super::energy::{BlockSum, BLOCK};
use super::forces::{bond_loop, wall_loop, BondRange, Kin, Sink};
use super::slots::{contact_loop, overwrite, ContactOut, PairSlots, SlotsDone};
use super::{BondBreak, BondSet, WallLoad, World};
use crate::contact::store::{split_key, ContactStore};
use crate::error::Result;
use crate::math::Vec2;

/// What one interaction adds to one of its disks this step: a force and a torque. Interaction
/// `k` has two, at `2k` for its first disk (`-f`, as `x - f` is `x + (-f)` to the bit) and
/// `2k + 1` for its second (`f`; a wall contact's disk). One that adds nothing holds `-0.0`,
/// which leaves every sum as it is (`x + (-0.0)` is `x`, the sign of a zero included), so the
/// sums need no branch.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Share {
    f: Vec2,
    t: f64,
}

/// A share that adds nothing.
const NOTHING: Share = Share { f: Vec2::new(-0.0, -0.0), t: -0.0 };

/// The sink of the parallel loops: each interaction's shares at its index, less `base`, the
/// index of the first interaction of `out`.
struct Record<'a> {
    out: &'a mut [[Share; 2]],
    base: usize,
}

impl Sink for Record<'_> {
    #[inline(always)]
    fn pair(&mut self, k: usize, _: (usize, usize), f: Vec2, (ti, tj): (f64, f64)) {
        self.out[k - self.base] = [Share { f: -f, t: ti }, Share { f, t: tj }];
    }

    #[inline(always)]
    fn disk(&mut self, k: usize, _: usize, f: Vec2, t: f64) {
        self.out[k - self.base] = [NOTHING, Share { f, t }];
    }

    #[inline(always)]
    fn none(&mut self, k: usize) {
        self.out[k - self.base] = [NOTHING; 2];
    }
}

/// The plan of the parallel step for one set of slots, and its scratch.
#[derive(Clone, Debug, Default)]
pub(crate) struct Gather {
    /// Disk `d` receives the shares `entries[start[d]..start[d + 1]]`, in the serial loops'
    /// order; an entry is `2k + 1` when the disk is interaction `k`'s second (or a wall
    /// contact's disk) and `2k` when it is its first.
    start: Vec<u32>,
    entries: Vec<u32>,
    /// The shares of the step, two per interaction: bonds, then slots, then wall pairs.
    out: Vec<[Share; 2]>,
    /// How many of each the plan was made for.
    counts: (usize, usize, usize),
}

impl Gather {
    /// Plans for the bonds, the slots' `keys` and the sorted `wall_pairs` of `n` disks.
    pub(super) fn build(&mut self, bonds: &BondSet, keys: &[u64], wall_pairs: &[u64], n: usize) {
        let (nb, ns, nw) = (bonds.i.len(), keys.len(), wall_pairs.len());
        assert!(nb + ns + nw < (u32::MAX >> 1) as usize, "too many interactions for the parallel step");
        let each = |visit: &mut dyn FnMut(usize, u32)| {
            for (b, (&i, &j)) in bonds.i.iter().zip(&bonds.j).enumerate() {
                visit(i as usize, (b as u32) << 1);
                visit(j as usize, ((b as u32) << 1) | 1);
            }
            for (s, &key) in keys.iter().enumerate() {
                let (i, j) = split_key(key);
                let k = ((nb + s) as u32) << 1;
                visit(i, k);
                visit(j, k | 1);
            }
            for (w, &key) in wall_pairs.iter().enumerate() {
                visit(split_key(key).1, (((nb + ns + w) as u32) << 1) | 1);
            }
        };
        self.start.clear();
        self.start.resize(n + 1, 0);
        each(&mut |d, _| self.start[d + 1] += 1);
        for d in 0..n {
            self.start[d + 1] += self.start[d];
        }
        // Filled list by list, so each disk's records keep the serial order.
        let mut cursor = self.start.clone();
        self.entries.clear();
        self.entries.resize(self.start[n] as usize, 0);
        each(&mut |d, e| {
            self.entries[cursor[d] as usize] = e;
            cursor[d] += 1;
        });
        self.out.clear();
        self.out.resize(nb + ns + nw, [NOTHING; 2]);
        self.counts = (nb, ns, nw);
    }
}

/// A piece of the first pass: a block of bonds, a block of slots, or every wall pair (one
/// piece, since a wall's load sums its contacts in order).
enum Piece<'a> {
    Bonds { b0: usize, bonds: BondRange<'a>, out: &'a mut [[Share; 2]] },
    Slots { s0: usize, slots: (&'a [u64], &'a [u16], &'a mut [f64]), new: ContactOut<'a>, out: &'a mut [[Share; 2]] },
    Walls { out: &'a mut [[Share; 2]], next: &'a mut ContactStore, loads: &'a mut [WallLoad] },
}

/// What a piece of the first pass reports, with the energy its slip and dashpots
/// dissipated.
enum Done {
    Breaks(Vec<BondBreak>, [f64; 2]),
    /// A slot block's contacts.
    Contacts(SlotsDone),
    /// The first wall contact too deep: `(disk, wall, overlap)`.
    Walls(Option<(usize, usize, f64)>, [f64; 2]),
}

/// A piece of the second pass: some disks' sums, or a slot block's contacts copied into the
/// contact store.
enum Sum<'a> {
    Disks { d0: usize, force: &'a mut [Vec2], torque: &'a mut [f64] },
    Copy { from: usize, keys: &'a mut [u64], fn_: &'a mut [f64], fs: &'a mut [f64] },
}

impl World {
    /// [`World::compute_forces_slots`] on the current thread pool: the serial result.
    pub(super) fn forces_parallel(&mut self, slots: &mut PairSlots, wall_pairs: &[u64]) -> Result<()> {
        let n = self.particles.len();
        let (time, step) = (self.time, self.step);
        let bond_dashpots = slots.bond_dashpots;
        let PairSlots { keys, entry, hist, out_keys, out_fn, out_fs, gather, valid, .. } = &mut *slots;
        let gather = gather.as_mut().expect("parallel step without a plan");
        let (nb, ns, nw) = (self.bonds.i.len(), keys.len(), wall_pairs.len());
        assert!(gather.counts == (nb, ns, nw), "parallel plan made for other interactions");
        let Gather { start, entries, out, .. } = gather;
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let (dashpots, bond_dashpots) = (kin.dashpots, kin.dashpots || bond_dashpots);
        let mut next_walls = std::mem::take(&mut self.next_wall_contacts);
        next_walls.clear();

        // First pass: every interaction's record.
        let (bond_out, rest) = out.split_at_mut(nb);
        let (slot_out, wall_out) = rest.split_at_mut(ns);
        let mut pieces = vec![Piece::Walls { out: wall_out, next: &mut next_walls, loads: &mut self.wall_loads[..] }];
        let first_break = self.bonds.breaks.len();
        let (mut bonds, breaks) = BondRange::of(&mut self.bonds);
        let mut bond_out = bond_out;
        let mut b0 = 0;
        while bonds.len() > 0 {
            let k = BLOCK.min(bonds.len());
            let (piece, rest) = bonds.split_at(k);
            let (o, o_rest) = std::mem::take(&mut bond_out).split_at_mut(k);
            pieces.push(Piece::Bonds { b0, bonds: piece, out: o });
            (bonds, bond_out, b0) = (rest, o_rest, b0 + k);
        }
        let (mut keys, mut entry, mut hist, mut slot_out) = (&keys[..ns], &entry[..ns], &mut hist[..ns], slot_out);
        let (mut sk, mut sn, mut ss) = (&mut out_keys[..ns], &mut out_fn[..ns], &mut out_fs[..ns]);
        let mut s0 = 0;
        while !keys.is_empty() {
            let k = BLOCK.min(keys.len());
            let (kp, kr) = keys.split_at(k);
            let (ep, er) = entry.split_at(k);
            let (hp, hr) = std::mem::take(&mut hist).split_at_mut(k);
            let (op, or) = std::mem::take(&mut slot_out).split_at_mut(k);
            let (skp, skr) = std::mem::take(&mut sk).split_at_mut(k);
            let (snp, snr) = std::mem::take(&mut sn).split_at_mut(k);
            let (ssp, ssr) = std::mem::take(&mut ss).split_at_mut(k);
            pieces.push(Piece::Slots { s0, slots: (kp, ep, hp), new: overwrite(skp, snp, ssp), out: op });
            (keys, entry, hist, slot_out, sk, sn, ss, s0) = (kr, er, hr, or, skr, snr, ssr, s0 + k);
        }
        let (walls, prev_walls) = (&self.walls[..], &self.wall_contacts);
        let done: Vec<Done> = pieces
            .into_par_iter()
            .map(|piece| match piece {
                Piece::Bonds { b0, bonds, out } => {
                    let mut sink = Record { out, base: b0 };
                    let mut found = Vec::new();
                    // SAFETY: the slots were prepared for these disks and bonds.
                    let energy = unsafe {
                        if bond_dashpots {
                            bond_loop::<_, true>(&kin, (time, step), bonds, b0, &mut sink, &mut found)
                        } else {
                            bond_loop::<_, false>(&kin, (time, step), bonds, b0, &mut sink, &mut found)
                        }
                    };
                    Done::Breaks(found, energy)
                }
                Piece::Slots { s0, slots, new, out } => {
                    let k0 = nb + s0;
                    let mut sink = Record { out, base: k0 };
                    // SAFETY: the slots were prepared for these disks.
                    Done::Contacts(unsafe {
                        if dashpots {
                            contact_loop::<_, true>(&kin, slots, new, k0, &mut sink)
                        } else {
                            contact_loop::<_, false>(&kin, slots, new, k0, &mut sink)
                        }
                    })
                }
                Piece::Walls { out, next, loads } => {
                    let k0 = nb + ns;
                    let mut sink = Record { out, base: k0 };
                    let mut energy = [0.0; 2];
                    let stores = (prev_walls, next);
                    let e = &mut energy;
                    let too_deep = if dashpots {
                        wall_loop::<_, true>(&kin, walls, wall_pairs, stores, loads, k0, &mut sink, e)
                    } else {
                        wall_loop::<_, false>(&kin, walls, wall_pairs, stores, loads, k0, &mut sink, e)
                    };
                    Done::Walls(too_deep, energy)
                }
            })
            .collect();
        // The serial step's order: bonds block by block, slots block by block, walls.
        let (mut counts, mut contact_error, mut wall_error) = (Vec::new(), None, None);
        let (mut bond_energy, mut slot_energy, mut wall_energy) =
            (BlockSum::<2>::default(), BlockSum::<2>::default(), [0.0; 2]);
        for d in done {
            match d {
                Done::Breaks(found, energy) => {
                    breaks.extend(found);
                    bond_energy.add(energy);
                    bond_energy.close();
                }
                Done::Contacts(slots_done) => {
                    counts.push(slots_done.count);
                    slot_energy.add(slots_done.energy);
                    slot_energy.close();
                    contact_error = contact_error.or(slots_done.too_deep);
                }
                Done::Walls(too_deep, energy) => (wall_error, wall_energy) = (too_deep, energy),
            }
        }
        let [slip, dashpot] = bond_energy.total();
        self.energy.slip += slip;
        self.energy.dashpot += dashpot;
        self.energy.broken += self.bonds.breaks[first_break..].iter().map(|b| b.energy).sum::<f64>();
        // The serial step fails at a disk pair before it reaches the walls.
        if let Some((i, j, overlap)) = contact_error {
            self.next_wall_contacts = next_walls;
            *valid = false;
            return Err(self.too_deep_error(i, j, overlap));
        }
        let [slip, dashpot] = slot_energy.total();
        self.energy.slip += slip;
        self.energy.dashpot += dashpot;

        // Second pass: each disk's sum, and the new contact store put together.
        let next = &mut self.contacts;
        let total: usize = counts.iter().sum();
        next.keys.resize(total, 0);
        next.fn_.resize(total, 0.0);
        next.fs.resize(total, 0.0);
        let mut sums = Vec::new();
        {
            let (mut k, mut f, mut s) = (&mut next.keys[..], &mut next.fn_[..], &mut next.fs[..]);
            for (c, &count) in counts.iter().enumerate() {
                let (ka, kr) = std::mem::take(&mut k).split_at_mut(count);
                let (fa, fr) = std::mem::take(&mut f).split_at_mut(count);
                let (sa, sr) = std::mem::take(&mut s).split_at_mut(count);
                sums.push(Sum::Copy { from: c * BLOCK, keys: ka, fn_: fa, fs: sa });
                (k, f, s) = (kr, fr, sr);
            }
            let (mut force, mut torque) = (&mut self.acc_force[..n], &mut self.acc_torque[..n]);
            let mut d0 = 0;
            while !force.is_empty() {
                let k = BLOCK.min(force.len());
                let (fa, fr) = std::mem::take(&mut force).split_at_mut(k);
                let (ta, tr) = std::mem::take(&mut torque).split_at_mut(k);
                sums.push(Sum::Disks { d0, force: fa, torque: ta });
                (force, torque, d0) = (fr, tr, d0 + k);
            }
        }
        let (shares, start, entries) = (out.as_flattened(), &start[..], &entries[..]);
        let (scratch_keys, scratch_fn, scratch_fs) = (&out_keys[..], &out_fn[..], &out_fs[..]);
        sums.into_par_iter().for_each(|sum| match sum {
            Sum::Disks { d0, force, torque } => {
                for (l, (f_out, t_out)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                    let d = d0 + l;
                    let (mut f, mut t) = (Vec2::zeros(), 0.0);
                    for &e in &entries[start[d] as usize..start[d + 1] as usize] {
                        let share = &shares[e as usize];
                        f += share.f;
                        t += share.t;
                    }
                    *f_out = f;
                    *t_out = t;
                }
            }
            Sum::Copy { from, keys, fn_, fs } => {
                let r = from..from + keys.len();
                keys.copy_from_slice(&scratch_keys[r.clone()]);
                fn_.copy_from_slice(&scratch_fn[r.clone()]);
                fs.copy_from_slice(&scratch_fs[r]);
            }
        });
        if let Some((i, w, overlap)) = wall_error {
            self.next_wall_contacts = next_walls;
            return Err(self.wall_too_deep_error(i, w, overlap));
        }
        self.energy.slip += wall_energy[0];
        self.energy.dashpot += wall_energy[1];
        self.next_wall_contacts = std::mem::replace(&mut self.wall_contacts, next_walls);
        Ok(())
    }
}
