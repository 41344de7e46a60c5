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

use super::forces::{pair_torques, Direct, DiskPair, Kin, Sink};
use super::parallel::Gather;
use super::{BondSet, World};
use crate::contact::store::{split_key, ContactStore};
use crate::error::Result;

/// Candidate pairs held between neighbour-list rebuilds, with their shear history.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairSlots {
    /// Sorted keys `(i << 32) | j` of the candidates, `i < j < n`, bonded pairs left out.
    pub(super) keys: Vec<u64>,
    /// Each slot's shear history: its elastic shear force if it touched at the last step,
    /// else zero (what the contact store would give it).
    pub(super) hist: Vec<f64>,
    /// The number of disks the slots were made for.
    n: usize,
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

    /// Marks the slots for preparation before the next step.
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Makes the slots from the sorted candidate keys, leaving out the pairs of `bonds`
    /// and taking each one's shear history from `prev`, the contact store of the last step.
    /// With `parallel`, also plans the parallel step for these slots, the bonds and the
    /// sorted wall candidates `wall_pairs`.
    pub(crate) fn prepare(
        &mut self,
        candidates: &[u64],
        bonds: &BondSet,
        wall_pairs: &[u64],
        n: usize,
        prev: &ContactStore,
        parallel: bool,
    ) {
        self.keys.clear();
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
            self.hist.push(prev.cursor_take(&mut hist, key));
        }
        self.n = n;
        self.valid = true;
        if parallel {
            let mut gather = self.gather.take().unwrap_or_default();
            gather.build(bonds, &self.keys, wall_pairs, n);
            self.gather = Some(gather);
        } else {
            self.gather = None;
        }
    }
}

/// The slots `keys` (with their history `hist`), the first being interaction `k0`, in their
/// order: their forces into `sink`, each contact's key, normal and elastic shear force into
/// `out` at the next free place; returns how many there are, and the first pair found too
/// deep `(i, j, overlap)`, where the loop stops.
#[inline(always)]
pub(super) fn contact_loop<S: Sink>(
    kin: &Kin,
    (keys, hist): (&[u64], &mut [f64]),
    (out_keys, out_fn, out_fs): (&mut [u64], &mut [f64], &mut [f64]),
    k0: usize,
    sink: &mut S,
) -> (usize, Option<(usize, usize, f64)>) {
    let m = keys.len();
    let (hist, out_keys, out_fn, out_fs) = (&mut hist[..m], &mut out_keys[..m], &mut out_fn[..m], &mut out_fs[..m]);
    let mut count = 0;
    for s in 0..m {
        let key = keys[s];
        // `prepare` checked `i < j < n`; the indexing checks `j < n` again.
        let (i, j) = split_key(key);
        match kin.disk_pair(i, j, hist[s]) {
            DiskPair::Apart => {
                hist[s] = 0.0;
                sink.none(k0 + s);
            }
            DiskPair::TooDeep(overlap) => return (count, Some((i, j, overlap))),
            DiskPair::Contact { lf, xc, f } => {
                hist[s] = lf.fs;
                out_keys[count] = key;
                out_fn[count] = lf.fn_;
                out_fs[count] = lf.fs;
                count += 1;
                sink.pair(k0 + s, (i, j), f, pair_torques(kin.pos, i, j, xc, f));
            }
        }
    }
    (count, None)
}

impl World {
    /// Computes the force and torque on every disk and the load on every wall, with the
    /// disk-disk candidates held in `slots` (prepared for the current disks, bonds and
    /// contact store) and `wall_pairs`, the sorted keys `(wall << 32) | i` of the disks that
    /// may touch a wall; in parallel on `pool` when given (the slots must then have been
    /// prepared for it, with these wall pairs). Bonded pairs are handled by the bond loop.
    /// The external forces and the local damping are left to each engine's pass over the
    /// disks ([`super::disk_load`]).
    pub(crate) fn compute_forces_slots(
        &mut self,
        slots: &mut PairSlots,
        wall_pairs: &[u64],
        pool: Option<&rayon::ThreadPool>,
    ) -> Result<()> {
        assert!(!slots.needs_prepare(self.particles.len()), "pair slots not prepared for this world");
        match pool {
            Some(pool) if slots.gather.is_some() => pool.install(|| self.forces_parallel(slots, wall_pairs)),
            _ => {
                self.zero_forces();
                self.bond_forces();
                self.disk_contacts_serial(slots)?;
                self.wall_contact_forces(wall_pairs)
            }
        }
    }

    /// The loop over the slots, onto the disks.
    fn disk_contacts_serial(&mut self, slots: &mut PairSlots) -> Result<()> {
        let mut next = std::mem::take(&mut self.next_contacts);
        let n = self.particles.len();
        let kin = Kin::of(&self.particles, &self.pairs, self.step_info.dt);
        let mut sink = Direct { force: &mut self.force[..n], torque: &mut self.torque[..n] };
        let m = slots.keys.len();
        if next.len() < m {
            next.keys.resize(m, 0);
            next.fn_.resize(m, 0.0);
            next.fs.resize(m, 0.0);
        }
        let out = (&mut next.keys[..m], &mut next.fn_[..m], &mut next.fs[..m]);
        let (count, too_deep) = contact_loop(&kin, (&slots.keys[..m], &mut slots.hist[..m]), out, 0, &mut sink);
        next.truncate(count);
        if let Some((i, j, overlap)) = too_deep {
            self.next_contacts = next;
            slots.valid = false;
            return Err(self.too_deep_error(i, j, overlap));
        }
        self.next_contacts = std::mem::replace(&mut self.contacts, next);
        Ok(())
    }
}
