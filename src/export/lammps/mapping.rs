//! How a world maps onto LAMMPS: classes of prescribed motion (molecule IDs), bond types,
//! atom types (a bonded group's disks take several in turn, so that bonded pairs can be kept
//! out of the contacts by type), and notes on what LAMMPS will do differently.

use super::PHASES;
use crate::dynamics::World;
use crate::math::Vec2;

/// The disks' prescribed motion and loads, as a class written into the molecule-ID column.
#[derive(Clone, Copy, PartialEq)]
pub(super) struct Class {
    /// x is prescribed.
    pub(super) fix_x: bool,
    /// y is prescribed.
    pub(super) fix_y: bool,
    /// The rotation is prescribed.
    pub(super) fix_rot: bool,
    /// The prescribed velocity (zero for a free disk).
    pub(super) vel: Vec2,
    /// The external force.
    pub(super) force: Vec2,
}

/// A bond type: the normal stiffness, the reference distance and the tensile strength.
pub(super) type BondType = (f64, f64, f64);

/// A world's disks, bonds and groups in LAMMPS's terms.
pub(super) struct Mapping<'a> {
    /// The state written out.
    pub(super) w: &'a World,
    /// Classes of prescribed motion or external force (molecule ID k + 1 is class k).
    pub(super) classes: Vec<Class>,
    /// Each disk's molecule ID: 0 for a free disk, else its class + 1.
    pub(super) class_of: Vec<usize>,
    /// The bond types.
    pub(super) btypes: Vec<BondType>,
    /// The intact bonds: (type, disk, disk).
    pub(super) bond_rows: Vec<(usize, usize, usize)>,
    /// The group of each atom type.
    pub(super) type_group: Vec<usize>,
    /// Each disk's atom type.
    pub(super) type_of: Vec<usize>,
    /// The type pairs left out of the neighbour lists (those of bonds), sorted.
    pub(super) excluded: Vec<(usize, usize)>,
    /// Where the LAMMPS run will not be the same as ours.
    pub(super) notes: Vec<String>,
}

impl<'a> Mapping<'a> {
    /// The mapping of `w` (at least one disk).
    pub(super) fn new(w: &'a World) -> Mapping<'a> {
        let mut notes = solver_notes(w);
        let (classes, class_of) = motion_classes(w, &mut notes);
        let (btypes, bond_rows) = bond_types(w, &mut notes);
        let (type_group, type_of, excluded) = atom_types(w, &bond_rows, &mut notes);
        Mapping { w, classes, class_of, btypes, bond_rows, type_group, type_of, excluded, notes }
    }
}

/// Notes on the settings that LAMMPS 2021 cannot follow (local damping, dashpots).
fn solver_notes(w: &World) -> Vec<String> {
    let mut notes: Vec<String> = Vec::new();
    if w.settings.local_damping > 0.0 {
        notes.push(format!(
            "local (Cundall) damping alpha = {} is not exported: LAMMPS 29 Sep 2021 has none (fix viscous is a \
             viscous drag); compare with local_damping = 0 on our side",
            w.settings.local_damping
        ));
    }
    if w.pairs.has_dashpots() {
        notes.push(
            "contact dashpots are mapped to damping tsuji with limit_damping: the same normal dashpot with each \
             contact's own mass; LAMMPS keeps the shear dashpot while a contact slides (capping the total), ours \
             switches it off"
                .into(),
        );
    }
    if w.bonds.params.iter().any(|p| p.has_dashpots()) {
        notes.push(
            "the bonds' dashpots are not exported: LAMMPS 29 Sep 2021's harmonic bonds have none; compare with \
             bond dashpots off on our side"
                .into(),
        );
    }
    notes
}

/// The classes of prescribed motion or external force and each disk's molecule ID.
fn motion_classes(w: &World, notes: &mut Vec<String>) -> (Vec<Class>, Vec<usize>) {
    let p = &w.particles;
    let n = p.len();
    // Classes of prescribed motion or external force: molecule ID 0 is a free disk.
    let mut classes: Vec<Class> = Vec::new();
    let mut class_of = vec![0usize; n];
    for i in 0..n {
        let f = p.fixity[i];
        let c = Class {
            fix_x: f.x,
            fix_y: f.y,
            fix_rot: f.rotation,
            vel: if f.is_free() { Vec2::zeros() } else { p.vel[i] },
            force: p.external_force[i],
        };
        if f.is_free() && c.force == Vec2::zeros() {
            continue;
        }
        let k = match classes.iter().position(|d| *d == c) {
            Some(k) => k,
            None => {
                classes.push(c);
                classes.len() - 1
            }
        };
        class_of[i] = k + 1;
    }
    let rotation_only = classes.iter().any(|c| c.fix_rot && !(c.fix_x && c.fix_y));
    if rotation_only {
        notes.push(
            "a disk with a prescribed rotation but a free x or y has its rotation integrated in LAMMPS \
             (fix setforce cannot hold a torque)"
                .into(),
        );
    }
    let inertia_off = (0..n).any(|i| {
        let want = 0.5 * p.mass[i] * p.radius[i] * p.radius[i];
        (p.inertia[i] - want).abs() > 1e-9 * want
    });
    if inertia_off {
        notes.push("some disk's inertia is not m r^2 / 2; LAMMPS's fix nve/sphere disc uses m r^2 / 2".into());
    }
    (classes, class_of)
}

/// One LAMMPS bond type per (parameters, reference distance to 1e-9), and the intact bonds.
fn bond_types(w: &World, notes: &mut Vec<String>) -> (Vec<BondType>, Vec<(usize, usize, usize)>) {
    // Bonds: one LAMMPS type per (parameters, reference distance to 1e-9).
    let mut btypes: Vec<(f64, f64, f64)> = Vec::new(); // (kn, d0, tensile)
    let mut bond_rows: Vec<(usize, usize, usize)> = Vec::new();
    let mut broken = 0;
    let mut shear = false;
    for b in 0..w.bonds.len() {
        if w.bonds.broken[b] {
            broken += 1;
            continue;
        }
        let prm = w.bonds.params[b];
        shear |= prm.ks > 0.0;
        let d0 = w.bonds.d0[b];
        let t = match btypes
            .iter()
            .position(|&(kn, r0, ts)| kn == prm.kn && ts == prm.tensile_strength && (r0 - d0).abs() <= 1e-9 * d0)
        {
            Some(t) => t,
            None => {
                btypes.push((prm.kn, d0, prm.tensile_strength));
                btypes.len() - 1
            }
        };
        bond_rows.push((t, w.bonds.i[b] as usize, w.bonds.j[b] as usize));
    }
    if shear {
        notes.push(
            "the bonds' shear spring and shear strength are not exported: a harmonic bond is a central spring \
             only (the bag's bending then comes from the contacts of disks two apart alone)"
                .into(),
        );
    }
    if broken > 0 {
        notes.push(format!(
            "{broken} broken bond(s) are left out; LAMMPS treats their pairs as ordinary contacts touching at \
             r_i + r_j, ours touch at the bond's reference distance"
        ));
    }
    if !bond_rows.is_empty() {
        notes.push(
            "after fix bond/break the two disks of a broken bond stay out of each other's contacts in LAMMPS \
             (ours touch at the reference distance, docs/MODEL.md §2.2): compare up to the first break"
                .into(),
        );
    }
    (btypes, bond_rows)
}

/// The group of each atom type, each disk's type, and the type pairs to exclude.
fn atom_types(
    w: &World,
    bond_rows: &[(usize, usize, usize)],
    notes: &mut Vec<String>,
) -> (Vec<usize>, Vec<usize>, Vec<(usize, usize)>) {
    let p = &w.particles;
    let n = p.len();
    // Atom types. LAMMPS 2021's granular neighbour lists ignore special_bonds, so bonded pairs
    // are kept out of the contacts by type: the disks of a bonded group take PHASES types in
    // turn along their chains (a loop's last three disks three more), and the type pairs of
    // bonds are excluded from the neighbour list (disks two apart keep their contact). See
    // docs/LAMMPS.md.
    let mut nbrs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(_, i, j) in bond_rows {
        nbrs[i].push(j);
        nbrs[j].push(i);
    }
    let mut phase = vec![usize::MAX; n];
    let mut starts: Vec<usize> = (0..n).filter(|&i| nbrs[i].len() == 1).collect();
    starts.extend((0..n).filter(|&i| nbrs[i].len() > 1));
    for &s0 in &starts {
        if phase[s0] != usize::MAX {
            continue;
        }
        // Walk the chain from s0; a loop's length picks the period if it divides it.
        let mut order = vec![s0];
        phase[s0] = 0;
        let mut cur = s0;
        while let Some(&nb) = nbrs[cur].iter().find(|&&j| phase[j] == usize::MAX) {
            phase[nb] = 0;
            order.push(nb);
            cur = nb;
        }
        let closed = order.len() > 2 && nbrs[cur].contains(&s0);
        // A loop whose length 4 does not divide ends in three types of its own (4, 5, 6), so
        // that no type pair is both a bond's and that of two disks two apart.
        let len = order.len();
        let tail = if closed && len % PHASES != 0 && len >= 2 * PHASES { 3 } else { 0 };
        for (k, &i) in order.iter().enumerate() {
            phase[i] = if k + tail >= len { PHASES + (k + tail - len) } else { k % PHASES };
        }
    }
    let bonded_group: Vec<bool> =
        (0..w.groups.len()).map(|g| (0..n).any(|i| p.group[i].index() == g && !nbrs[i].is_empty())).collect();
    let mut type_group: Vec<usize> = Vec::new();
    let mut base = vec![0usize; w.groups.len()];
    for g in 0..w.groups.len() {
        base[g] = type_group.len();
        let k = if bonded_group[g] { PHASES + 3 } else { 1 };
        type_group.extend(std::iter::repeat_n(g, k));
    }
    let type_of: Vec<usize> = (0..n)
        .map(|i| {
            let g = p.group[i].index();
            base[g] + if bonded_group[g] && phase[i] != usize::MAX { phase[i] } else { 0 }
        })
        .collect();
    let tpair = |a: usize, b: usize| (type_of[a].min(type_of[b]), type_of[a].max(type_of[b]));
    let mut excluded: Vec<(usize, usize)> = bond_rows.iter().map(|&(_, i, j)| tpair(i, j)).collect();
    excluded.sort_unstable();
    excluded.dedup();
    // Pairs two bonds apart whose types a bond's exclusion catches (a loop whose length no
    // period from 4 to 12 divides, or branching bonds).
    let mut caught = 0;
    for i in 0..n {
        for &j in &nbrs[i] {
            for &k in &nbrs[j] {
                if k > i && !nbrs[i].contains(&k) && excluded.binary_search(&tpair(i, k)).is_ok() {
                    caught += 1;
                }
            }
        }
    }
    if !excluded.is_empty() {
        notes.push(
            "bonded pairs are kept out of the contacts by atom type (neigh_modify exclude type), since the 2021 \
             granular neighbour lists ignore special_bonds: disks of bonded groups take 4 types in turn along their \
             chains, so two bag disks of such a type pair far apart along the chain never touch either, nor \
             do the two disks of a broken bond"
                .into(),
        );
    }
    if caught > 0 {
        notes.push(format!("{caught} pair(s) of disks two bonds apart lose their contact to the exclusion by type"));
    }
    (type_group, type_of, excluded)
}
