//! The disk-contact loop for an engine that keeps its candidate pairs between steps (the
//! reference engine's Verlet list): each candidate is a *slot* with its own shear history,
//! so no merge against the previous step's contact store is needed, and bonded pairs are
//! left out once per rebuild instead of once per step.
//!
//! The result is the one of [`World::compute_forces`] bit for bit: the same pairs touch
//! (the test on the gap is the same), the contact law gets the same inputs, and the forces
//! are added to the disks in the same order. The parallel variant keeps that order too: it
//! computes every slot's force independently, then each disk sums its own contributions in
//! the order the serial loop adds them (slots where it is the second disk, by slot, then the
//! slots where it is the first), so its result does not depend on the number of threads.

use rayon::prelude::*;

use super::World;
use crate::contact::store::{pair_key, split_key, ContactStore};
use crate::contact::{effective_mass, linear_contact, local_damping};
use crate::error::Result;
use crate::math::{cross, perp, spin_velocity, Vec2};

use super::forces::MAX_OVERLAP_FRACTION;

/// What one slot gives in the parallel loop: the force on `j` (minus that on `i`), the
/// torques on both disks and the normal force, or nothing when the pair does not touch.
#[derive(Copy, Clone, Debug, Default)]
struct SlotForce {
    f: Vec2,
    ti: f64,
    tj: f64,
    fn_: f64,
    active: bool,
}

/// Candidate pairs held between neighbour-list rebuilds, with their shear history.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairSlots {
    /// The candidates by first disk: those of disk `i` are the slots
    /// `start[i]..start[i + 1]`, with the second disks `partner[..]` in increasing order
    /// (`i < partner < n`, bonded pairs left out): the sorted keys, as rows.
    start: Vec<u32>,
    partner: Vec<u32>,
    /// Each slot's shear history: its elastic shear force if it touched at the last step,
    /// else zero (what the contact store would give it).
    hist: Vec<f64>,
    /// The number of disks the slots were made for.
    n: usize,
    /// False until prepared, and after a failed step: the history must be taken from the
    /// contact store again.
    valid: bool,
    /// For the parallel loop: the slots whose second disk is `p` are
    /// `second_slots[second_start[p]..second_start[p + 1]]`, in increasing order.
    second_start: Vec<u32>,
    second_slots: Vec<u32>,
    /// Disk ranges of the parallel chunks (`chunk_start[c]..chunk_start[c + 1]`).
    chunk_start: Vec<usize>,
    out: Vec<SlotForce>,
    chunk_count: Vec<usize>,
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
    /// store of the last step. With `chunks` > 0, also builds the index of the parallel
    /// loop for that many chunks of disks.
    pub(crate) fn prepare(&mut self, candidates: &[u64], bonded: &[u64], n: usize, prev: &ContactStore, chunks: usize) {
        self.start.clear();
        self.start.resize(n + 1, 0);
        self.partner.clear();
        self.hist.clear();
        let (mut b, mut hist, mut last) = (0usize, 0usize, 0u64);
        for (k, &key) in candidates.iter().enumerate() {
            while b < bonded.len() && bonded[b] < key {
                b += 1;
            }
            if b < bonded.len() && bonded[b] == key {
                continue;
            }
            let (i, j) = split_key(key);
            assert!(i < j && j < n, "pair ({i}, {j}) out of range");
            assert!(k == 0 || key > last, "candidate pairs not sorted");
            last = key;
            self.start[i + 1] += 1;
            self.partner.push(j as u32);
            self.hist.push(prev.cursor_take(&mut hist, key));
        }
        for i in 0..n {
            self.start[i + 1] += self.start[i];
        }
        self.n = n;
        self.valid = true;
        if chunks > 0 {
            self.build_gather_index(chunks);
        }
    }

    fn build_gather_index(&mut self, chunks: usize) {
        let n = self.n;
        let m = self.partner.len();
        self.second_start.clear();
        self.second_start.resize(n + 1, 0);
        for &j in &self.partner {
            self.second_start[j as usize + 1] += 1;
        }
        for p in 0..n {
            self.second_start[p + 1] += self.second_start[p];
        }
        // Filled in slot order, so each disk's list is increasing.
        self.second_slots.clear();
        self.second_slots.resize(m, 0);
        let mut fill = self.second_start.clone();
        for (s, &j) in self.partner.iter().enumerate() {
            self.second_slots[fill[j as usize] as usize] = s as u32;
            fill[j as usize] += 1;
        }
        self.chunk_start.clear();
        let chunks = chunks.clamp(1, n.max(1));
        for c in 0..=chunks {
            self.chunk_start.push(n * c / chunks);
        }
        self.out.clear();
        self.out.resize(m, SlotForce::default());
        self.chunk_count.clear();
        self.chunk_count.resize(chunks, 0);
    }
}

impl World {
    /// [`World::compute_forces`] with the disk-disk candidates held in `slots` (prepared for
    /// the current disks, bonds and contact store); in parallel on `pool` when given.
    pub(crate) fn compute_forces_slots(
        &mut self,
        slots: &mut PairSlots,
        wall_pairs: &[u64],
        pool: Option<&rayon::ThreadPool>,
    ) -> Result<()> {
        assert!(!slots.needs_prepare(self.particles.len()), "pair slots not prepared for this world");
        match pool {
            None => {
                self.zero_forces();
                self.bond_forces()?;
                self.disk_contacts_serial(slots)?;
                self.wall_contact_forces(wall_pairs)?;
                self.external_and_damping();
            }
            Some(pool) => {
                pool.install(|| self.zero_forces_parallel());
                self.bond_forces()?;
                pool.install(|| self.disk_contacts_parallel(slots))?;
                self.wall_contact_forces(wall_pairs)?;
                pool.install(|| self.external_and_damping_parallel());
            }
        }
        Ok(())
    }

    fn too_deep_error(&self, i: usize, j: usize, overlap: f64) -> crate::Error {
        self.unstable(
            i,
            &format!("its overlap with particle {j} is {overlap:.3e} m, over half the smaller radius"),
            "the loading is too fast or the time step too large: lower the wall velocity or servo max_speed, raise damping, or use TimeStep::Auto",
        )
    }

    /// The loop of `disk_contacts` over slots, row by row: the first disk's state and its
    /// force and torque sums stay in registers while its partners are visited.
    fn disk_contacts_serial(&mut self, slots: &mut PairSlots) -> Result<()> {
        let dt = self.dt();
        let mut next = std::mem::take(&mut self.next_contacts);
        let p = &self.particles;
        let n = p.len();
        let (pos, vel, omega) = (&p.pos[..n], &p.vel[..n], &p.omega[..n]);
        let (radius, mass, group) = (&p.radius[..n], &p.mass[..n], &p.group[..n]);
        let (force, torque) = (&mut self.force[..n], &mut self.torque[..n]);
        let table = &self.pairs;
        let m = slots.partner.len();
        if next.len() < m {
            next.keys.resize(m, 0);
            next.fn_.resize(m, 0.0);
            next.fs.resize(m, 0.0);
        }
        let (start, partner, hist) = (&slots.start[..n + 1], &slots.partner[..m], &mut slots.hist[..m]);
        let (next_keys, next_fn, next_fs) = (&mut next.keys[..m], &mut next.fn_[..m], &mut next.fs[..m]);
        let mut count = 0;
        let mut too_deep = None;
        'rows: for i in 0..n {
            let (s0, s1) = (start[i] as usize, start[i + 1] as usize);
            if s0 == s1 {
                continue;
            }
            let (xi, ri, vi, wi, mi, gi) = (pos[i], radius[i], vel[i], omega[i], mass[i], group[i]);
            let (mut fi, mut ti) = (force[i], torque[i]);
            for s in s0..s1 {
                let j = partner[s] as usize;
                let xj = pos[j];
                let dvec = xj - xi;
                let rj = radius[j];
                let d2 = dvec.norm_squared();
                if d2 >= (ri + rj) * (ri + rj) {
                    hist[s] = 0.0;
                    continue;
                }
                let d = d2.sqrt();
                let overlap = ri + rj - d;
                if overlap > MAX_OVERLAP_FRACTION * ri.min(rj) {
                    too_deep = Some((i, j, overlap));
                    force[i] = fi;
                    torque[i] = ti;
                    break 'rows;
                }
                let nrm = dvec / d;
                let t = perp(nrm);
                let xc = xi + (ri - 0.5 * overlap) * nrm;
                // `relative_velocity`.
                let vrel = (vel[j] + spin_velocity(omega[j], xc - xj)) - (vi + spin_velocity(wi, xc - xi));
                let c = table.get(gi, group[j]);
                // The effective mass only enters the dashpots.
                let me =
                    if c.normal_damping > 0.0 || c.shear_damping > 0.0 { effective_mass(mi, mass[j]) } else { 0.0 };
                let lf = linear_contact(c, overlap, vrel.dot(&t) * dt, hist[s], -vrel.dot(&nrm), vrel.dot(&t), me);
                hist[s] = lf.fs;
                next_keys[count] = pair_key(i, j);
                next_fn[count] = lf.fn_;
                next_fs[count] = lf.fs;
                count += 1;
                // `apply_pair`.
                let f = lf.fn_ * nrm + lf.fs_total * t;
                let (tqi, tqj) = (cross(xc - xi, -f), cross(xc - xj, f));
                fi -= f;
                force[j] += f;
                ti += tqi;
                torque[j] += tqj;
            }
            force[i] = fi;
            torque[i] = ti;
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

    /// The disk-contact loop in two parallel passes: every slot's force, then every disk's
    /// sum of its slots in the serial loop's order (and the new contact store).
    fn disk_contacts_parallel(&mut self, slots: &mut PairSlots) -> Result<()> {
        let dt = self.dt();
        let p = &self.particles;
        let n = p.len();
        let (pos, vel, omega) = (&p.pos[..n], &p.vel[..n], &p.omega[..n]);
        let (radius, mass, group) = (&p.radius[..n], &p.mass[..n], &p.group[..n]);
        let table = &self.pairs;
        let m = slots.partner.len();
        let PairSlots { start, partner, hist, second_start, second_slots, chunk_start, out, chunk_count, .. } =
            &mut *slots;
        let (start, partner) = (&start[..n + 1], &partner[..m]);
        // Pass 1, over the chunks' slot ranges: forces, history, and the first pair that is
        // too deep in each chunk.
        let mut outs: Vec<&mut [SlotForce]> = Vec::with_capacity(chunk_count.len());
        let mut hists: Vec<&mut [f64]> = Vec::with_capacity(chunk_count.len());
        {
            let (mut o, mut h) = (&mut out[..m], &mut hist[..m]);
            for c in 0..chunk_count.len() {
                let len = (start[chunk_start[c + 1]] - start[chunk_start[c]]) as usize;
                let (a, rest) = std::mem::take(&mut o).split_at_mut(len);
                outs.push(a);
                o = rest;
                let (a, rest) = std::mem::take(&mut h).split_at_mut(len);
                hists.push(a);
                h = rest;
            }
        }
        let too_deep = outs
            .par_iter_mut()
            .zip(hists.par_iter_mut())
            .zip(chunk_count.par_iter_mut())
            .enumerate()
            .map(|(c, ((out, hist), count))| {
                let base = start[chunk_start[c]] as usize;
                let mut active = 0;
                for i in chunk_start[c]..chunk_start[c + 1] {
                    let (xi, ri, vi, wi, mi, gi) = (pos[i], radius[i], vel[i], omega[i], mass[i], group[i]);
                    for s in start[i] as usize..start[i + 1] as usize {
                        let (o, h) = (&mut out[s - base], &mut hist[s - base]);
                        let j = partner[s] as usize;
                        let xj = pos[j];
                        let dvec = xj - xi;
                        let rj = radius[j];
                        let d2 = dvec.norm_squared();
                        if d2 >= (ri + rj) * (ri + rj) {
                            *h = 0.0;
                            o.active = false;
                            continue;
                        }
                        let d = d2.sqrt();
                        let overlap = ri + rj - d;
                        if overlap > MAX_OVERLAP_FRACTION * ri.min(rj) {
                            *count = active;
                            return Some((i, j, overlap));
                        }
                        let nrm = dvec / d;
                        let t = perp(nrm);
                        let xc = xi + (ri - 0.5 * overlap) * nrm;
                        let vrel = (vel[j] + spin_velocity(omega[j], xc - xj)) - (vi + spin_velocity(wi, xc - xi));
                        let cp = table.get(gi, group[j]);
                        let me = if cp.normal_damping > 0.0 || cp.shear_damping > 0.0 {
                            effective_mass(mi, mass[j])
                        } else {
                            0.0
                        };
                        let lf = linear_contact(cp, overlap, vrel.dot(&t) * dt, *h, -vrel.dot(&nrm), vrel.dot(&t), me);
                        *h = lf.fs;
                        let f = lf.fn_ * nrm + lf.fs_total * t;
                        // The torques of `apply_pair`.
                        let (ti, tj) = (cross(xc - xi, -f), cross(xc - xj, f));
                        *o = SlotForce { f, ti, tj, fn_: lf.fn_, active: true };
                        active += 1;
                    }
                }
                *count = active;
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
        // Pass 2, over the chunks' disk ranges: each disk's sum, and the chunk's part of
        // the new store (its slots are those whose first disk is in its range).
        let mut next = std::mem::take(&mut self.next_contacts);
        let total: usize = chunk_count.iter().sum();
        next.keys.resize(total, 0);
        next.fn_.resize(total, 0.0);
        next.fs.resize(total, 0.0);
        let out = &out[..m];
        let hist = &hist[..m];
        let (second_start, second_slots) = (&second_start[..], &second_slots[..]);
        let mut work = Vec::with_capacity(chunk_count.len());
        {
            let (mut f, mut t) = (&mut self.force[..n], &mut self.torque[..n]);
            let (mut k, mut fnv, mut fsv) = (&mut next.keys[..], &mut next.fn_[..], &mut next.fs[..]);
            for c in 0..chunk_count.len() {
                let len = chunk_start[c + 1] - chunk_start[c];
                let (fa, fr) = std::mem::take(&mut f).split_at_mut(len);
                let (ta, tr) = std::mem::take(&mut t).split_at_mut(len);
                (f, t) = (fr, tr);
                let cnt = chunk_count[c];
                let (ka, kr) = std::mem::take(&mut k).split_at_mut(cnt);
                let (na, nr) = std::mem::take(&mut fnv).split_at_mut(cnt);
                let (sa, sr) = std::mem::take(&mut fsv).split_at_mut(cnt);
                (k, fnv, fsv) = (kr, nr, sr);
                work.push((c, fa, ta, ka, na, sa));
            }
        }
        work.into_par_iter().for_each(|(c, force, torque, nk, nf, ns)| {
            let p0 = chunk_start[c];
            for (dp, (fp, tp)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                let q = p0 + dp;
                let (mut f, mut t) = (*fp, *tp);
                for &s in &second_slots[second_start[q] as usize..second_start[q + 1] as usize] {
                    let o = &out[s as usize];
                    if o.active {
                        f += o.f;
                        t += o.tj;
                    }
                }
                for o in &out[start[q] as usize..start[q + 1] as usize] {
                    if o.active {
                        f -= o.f;
                        t += o.ti;
                    }
                }
                *fp = f;
                *tp = t;
            }
            let mut w = 0;
            for i in p0..chunk_start[c + 1] {
                for s in start[i] as usize..start[i + 1] as usize {
                    let o = &out[s];
                    if o.active {
                        nk[w] = pair_key(i, partner[s] as usize);
                        nf[w] = o.fn_;
                        ns[w] = hist[s];
                        w += 1;
                    }
                }
            }
        });
        self.next_contacts = std::mem::replace(&mut self.contacts, next);
        Ok(())
    }

    fn external_and_damping_parallel(&mut self) {
        let alpha = self.settings.local_damping;
        let p = &self.particles;
        let chunk = 8192;
        self.force.par_chunks_mut(chunk).zip(self.torque.par_chunks_mut(chunk)).enumerate().for_each(
            |(c, (force, torque))| {
                let i0 = c * chunk;
                for (k, (fo, to)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                    let i = i0 + k;
                    let mut f = *fo + p.external_force[i];
                    let fix = p.fixity[i];
                    if alpha > 0.0 {
                        if !fix.x {
                            f.x = local_damping(alpha, f.x, p.vel[i].x);
                        }
                        if !fix.y {
                            f.y = local_damping(alpha, f.y, p.vel[i].y);
                        }
                        if !fix.rotation {
                            *to = local_damping(alpha, *to, p.omega[i]);
                        }
                    }
                    *fo = f;
                }
            },
        );
    }
}
