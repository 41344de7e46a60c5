//! The disk-contact loop of both engines, which keep their candidate pairs between steps (a
//! Verlet list): each candidate is a *slot* with its own shear history, so no merge against
//! the previous step's contact store is needed, and bonded pairs are left out once per
//! rebuild instead of once per step.
//!
//! Which candidates an engine holds does not change the result, as long as every touching
//! pair is one: the pairs are filtered on the gap, taken in key order, and their shear
//! history comes from the contact store when the slots are made. The parallel step
//! ([`super::parallel`]) runs the same loop over ranges of slots and adds the forces to the
//! disks in this loop's order, so its result is the same too.

use super::energy::{BlockSum, BLOCK};
use super::forces::{Direct, DiskPair, Kin, Sink};
use super::parallel::Gather;
use super::stages::{lap, StageTimes};
use super::{BondSet, World};
use crate::contact::spring_energy;
use crate::contact::store::{split_key, ContactStore};
use crate::error::Result;
use std::mem::MaybeUninit;

/// Candidate pairs held between neighbour-list rebuilds, with their shear history.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairSlots {
    /// Sorted keys `(i << 32) | j` of the candidates, `i < j < n`, bonded pairs left out.
    pub(super) keys: Vec<u64>,
    /// Each slot's pair-table entry (`PairTable::dense`).
    pub(super) entry: Vec<u16>,
    /// Each slot's shear history: its elastic shear force if it touched at the last step,
    /// else zero (what the contact store would give it).
    pub(super) hist: Vec<f64>,
    /// The parallel step's new contacts (key, normal and elastic shear force), one place per
    /// slot, before they are copied into the contact store.
    pub(super) out_keys: Vec<u64>,
    pub(super) out_fn: Vec<f64>,
    pub(super) out_fs: Vec<f64>,
    /// The number of disks the slots were made for.
    n: usize,
    /// The number of bonds they were made for: every bond's disks are below `n`.
    pub(super) bonds: usize,
    /// Whether some bond has a dashpot.
    pub(super) bond_dashpots: bool,
    /// False until prepared, and after a failed step: the history must be taken from the
    /// contact store again.
    pub(super) valid: bool,
    /// The parallel step's plan, if it has one.
    pub(super) gather: Option<Gather>,
}

impl PairSlots {
    /// True when the slots must be prepared (again) before the next step.
    pub(crate) fn needs_prepare(&self, n: usize) -> bool {
        !self.valid || self.n != n
    }

    /// Whether the slots were prepared for these disks and bonds: the force loops' check
    /// before they read the disks without bounds checks.
    pub(super) fn prepared_for(&self, n: usize, bonds: &BondSet) -> bool {
        self.valid && self.n == n && self.bonds == bonds.len()
    }

    /// Marks the slots for preparation before the next step.
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Makes the slots for the world `w` from the sorted candidate keys, leaving out the
    /// bonded pairs and taking each one's shear history from the contact store of the last
    /// step. With `parallel`, also plans the parallel step for these slots, the bonds and
    /// the sorted wall candidates `wall_pairs`.
    pub(crate) fn prepare(&mut self, candidates: &[u64], wall_pairs: &[u64], w: &World, parallel: bool) {
        let (bonds, prev, n) = (&w.bonds, &w.contacts, w.particles.len());
        let (group, groups) = (&w.particles.group, w.pairs.n_groups());
        self.keys.clear();
        self.entry.clear();
        self.hist.clear();
        let bonded = &bonds.sorted_keys;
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
            // `Model::validate` checked the groups against the table.
            self.entry.push((group[i].index() * groups + group[j].index()) as u16);
            self.hist.push(prev.cursor_take(&mut hist, key));
        }
        // The force loops read the disks of the bonds and slots without bounds checks.
        assert!(bonds.i.iter().chain(&bonds.j).all(|&d| (d as usize) < n), "a bond names a disk beyond the {n} disks");
        self.bonds = bonds.len();
        self.bond_dashpots = bonds.params.iter().any(|p| p.has_dashpots());
        self.n = n;
        self.valid = true;
        if parallel {
            let m = self.keys.len();
            for out in [&mut self.out_fn, &mut self.out_fs] {
                out.resize(m, 0.0);
            }
            self.out_keys.resize(m, 0);
            let mut gather = self.gather.take().unwrap_or_default();
            gather.build(bonds, &self.keys, wall_pairs, n);
            self.gather = Some(gather);
        } else {
            self.gather = None;
        }
    }
}

/// Where a run of slots writes its contacts (key, normal and elastic shear force): places
/// that need not hold anything yet, so the contact store's arrays are written without being
/// cleared first.
pub(super) type ContactOut<'a> = (&'a mut [MaybeUninit<u64>], &'a mut [MaybeUninit<f64>], &'a mut [MaybeUninit<f64>]);

/// The places of `keys`, `fn_` and `fs`, as [`ContactOut`], to be overwritten.
pub(super) fn overwrite<'a>(keys: &'a mut [u64], fn_: &'a mut [f64], fs: &'a mut [f64]) -> ContactOut<'a> {
    // SAFETY: a `MaybeUninit<T>` has the layout of a `T`, and the loops only write values
    // into these places, so they stay initialised.
    unsafe {
        (
            &mut *(keys as *mut [u64] as *mut [MaybeUninit<u64>]),
            &mut *(fn_ as *mut [f64] as *mut [MaybeUninit<f64>]),
            &mut *(fs as *mut [f64] as *mut [MaybeUninit<f64>]),
        )
    }
}

/// What a run of slots reports: how many contacts it wrote, the first pair found too deep
/// `(i, j, overlap)` (where it stopped), and the energy its slip and dashpots dissipated.
pub(super) struct SlotsDone {
    pub count: usize,
    pub too_deep: Option<(usize, usize, f64)>,
    pub energy: [f64; 2],
}

/// The slots `keys` (with their pair-table entries and history), the first being
/// interaction `k0`, in their order: their forces into `sink`, each contact's key, normal and
/// elastic shear force into `out` at the next free place. A slot that stops touching gives
/// up the shear energy it held, counted as slip.
///
/// # Safety
/// Every key's disks are below `kin.pos.len()` (as [`PairSlots::prepare`] checks).
#[inline(always)]
pub(super) unsafe fn contact_loop<S: Sink, const DASHPOTS: bool>(
    kin: &Kin,
    (keys, entry, hist): (&[u64], &[u16], &mut [f64]),
    (out_keys, out_fn, out_fs): ContactOut<'_>,
    k0: usize,
    sink: &mut S,
) -> SlotsDone {
    let m = keys.len();
    let (entry, hist) = (&entry[..m], &mut hist[..m]);
    let (out_keys, out_fn, out_fs) = (&mut out_keys[..m], &mut out_fn[..m], &mut out_fs[..m]);
    let (mut count, mut energy) = (0, [0.0; 2]);
    for s in 0..m {
        let key = keys[s];
        let (i, j) = split_key(key);
        let c = kin.entry(entry[s]);
        // SAFETY: the caller's.
        match unsafe { kin.disk_pair::<DASHPOTS>(i, j, c, hist[s]) } {
            DiskPair::Apart => {
                if hist[s] != 0.0 {
                    energy[0] += spring_energy(c.kn, c.ks, 0.0, hist[s]);
                    hist[s] = 0.0;
                }
                sink.none(k0 + s);
            }
            DiskPair::TooDeep(overlap) => return SlotsDone { count, too_deep: Some((i, j, overlap)), energy },
            DiskPair::Contact { lf, f, torques } => {
                hist[s] = lf.fs;
                out_keys[count].write(key);
                out_fn[count].write(lf.fn_);
                out_fs[count].write(lf.fs);
                count += 1;
                energy[0] += lf.slip;
                if DASHPOTS {
                    energy[1] += lf.dashpot;
                }
                sink.pair(k0 + s, (i, j), f, torques);
            }
        }
    }
    SlotsDone { count, too_deep: None, energy }
}

impl World {
    /// Computes the force and torque on every disk and the load on every wall, with the
    /// disk-disk candidates held in `slots` (prepared for the current disks, bonds and
    /// contact store) and `wall_pairs`, the sorted keys `(wall << 32) | i` of the disks that
    /// may touch a wall; in parallel on `pool` when given (the slots must then have been
    /// prepared for it, with these wall pairs). Bonded pairs are handled by the bond loop.
    /// The external forces and the local damping are left to each engine's pass over the
    /// disks ([`super::disk_load`]).
    #[inline(always)]
    pub(crate) fn compute_forces_slots(
        &mut self,
        slots: &mut PairSlots,
        wall_pairs: &[u64],
        pool: Option<&rayon::ThreadPool>,
        mut stages: Option<&mut StageTimes>,
    ) -> Result<()> {
        assert!(slots.prepared_for(self.particles.len(), &self.bonds), "pair slots not prepared for this world");
        match pool {
            Some(pool) if slots.gather.is_some() => {
                self.start_forces();
                let done = pool.install(|| self.forces_parallel(slots, wall_pairs));
                lap!(stages, "forces (parallel)");
                done
            }
            _ => {
                self.start_forces();
                self.bond_forces(slots.bond_dashpots);
                lap!(stages, "bonds");
                self.disk_contacts_serial(slots)?;
                lap!(stages, "disk contacts");
                let done = self.wall_contact_forces(wall_pairs);
                lap!(stages, "wall contacts");
                done
            }
        }
    }

    /// The loop over the slots, onto the disks, block by block; the new contacts into the
    /// contact store.
    #[inline(always)]
    fn disk_contacts_serial(&mut self, slots: &mut PairSlots) -> Result<()> {
        let n = self.particles.len();
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let mut sink = Direct { force: &mut self.acc_force[..n], torque: &mut self.acc_torque[..n] };
        let m = slots.keys.len();
        let (keys, entry, hist) = (&slots.keys[..m], &slots.entry[..m], &mut slots.hist[..m]);
        let mut next = std::mem::take(&mut self.next_contacts);
        next.clear();
        let ContactStore { keys: next_keys, fn_: next_fn, fs: next_fs } = &mut next;
        next_keys.reserve(m);
        next_fn.reserve(m);
        next_fs.reserve(m);
        let (out_keys, out_fn, out_fs) = (
            &mut next_keys.spare_capacity_mut()[..m],
            &mut next_fn.spare_capacity_mut()[..m],
            &mut next_fs.spare_capacity_mut()[..m],
        );
        let (mut count, mut energy, mut too_deep) = (0, BlockSum::<2>::default(), None);
        for start in (0..m).step_by(BLOCK) {
            let r = start..(start + BLOCK).min(m);
            let out = (&mut out_keys[count..], &mut out_fn[count..], &mut out_fs[count..]);
            let block = (&keys[r.clone()], &entry[r.clone()], &mut hist[r]);
            // SAFETY: the slots were prepared for these disks (`compute_forces_slots`).
            let done = unsafe {
                if kin.dashpots {
                    contact_loop::<_, true>(&kin, block, out, start, &mut sink)
                } else {
                    contact_loop::<_, false>(&kin, block, out, start, &mut sink)
                }
            };
            count += done.count;
            energy.add(done.energy);
            energy.close();
            if done.too_deep.is_some() {
                too_deep = done.too_deep;
                break;
            }
        }
        // SAFETY: the loops wrote the first `count` places of each array.
        unsafe {
            next_keys.set_len(count);
            next_fn.set_len(count);
            next_fs.set_len(count);
        }
        if let Some((i, j, overlap)) = too_deep {
            self.next_contacts = next;
            slots.valid = false;
            return Err(self.too_deep_error(i, j, overlap));
        }
        self.next_contacts = std::mem::replace(&mut self.contacts, next);
        let [slip, dashpot] = energy.total();
        self.energy.slip += slip;
        self.energy.dashpot += dashpot;
        Ok(())
    }
}
