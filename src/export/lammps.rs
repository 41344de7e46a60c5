//! A scene written out for LAMMPS (docs/LAMMPS.md): a data file (`atom_style hybrid sphere
//! bond`, one atom type per group) and an input script that runs the same test with
//! LAMMPS's granular package, for the Debian build of 29 Sep 2021 (`lmp`, MPI).
//!
//! The mapping, term by term (docs/MODEL.md sections in brackets):
//!
//! - units: SI, one metre of thickness. Forces are N/m, stiffnesses N/m/m, masses kg/m, as
//!   in the model (§1.1); LAMMPS does not know about the thickness, so the numbers carry over
//!   unchanged. Each disk's mass (density scaling included, §3.3) is written as a density
//!   `m / (4/3 pi r^3)`, since LAMMPS 2021 makes a 2-d sphere's mass from its volume; the
//!   disks are integrated with `fix nve/sphere disc`, whose inertia `m r^2 / 2` is the disk's.
//! - contacts (§2.1): `pair_style granular` with `hooke kn 0` (no dashpot) and
//!   `tangential linear_history ks 0 mu`, per pair of types from the pair table.
//! - bonds (§2.2): `bond_style harmonic` with `K = kn_b / 2` (LAMMPS's energy is
//!   `K (r - r0)^2`) at the reference distance `r0 = d0`, broken by `fix bond/break` at
//!   `r0 + T / kn_b`; `special_bonds lj/coul 0 1 1` keeps bonded pairs out of the contacts
//!   and leaves disks two apart in contact (§2.3).
//! - walls (§2.4): each wall is the plane through its segment (`fix wall/gran/region`, one
//!   per wall and particle type, with the pair table's parameters); fixed walls stand,
//!   velocity walls move with the region, servo walls by a discrete servo (below).
//! - time step: the model's, after density scaling.
//!
//! What LAMMPS 2021 does not do as we do is listed in [`LammpsDeck::notes`] and at the top
//! of the script.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::dynamics::World;
use crate::error::{Error, Result};
use crate::math::Vec2;
use crate::model::{ContactParams, Model, Span, WallControl};

/// One extra column of the history CSV: a name and a LAMMPS equal-style expression, which may
/// use `atom(K)` for the LAMMPS id of our disk `K` (e.g. `fx[atom(0)]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Column name, with its unit (`tension_n_per_m`).
    pub name: String,
    /// The expression.
    pub expr: String,
}

impl Column {
    /// A column.
    pub fn new(name: &str, expr: &str) -> Self {
        Column { name: name.into(), expr: expr.into() }
    }
}

/// What to write.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsOptions {
    /// File stem: `data.NAME` and `in.NAME`.
    pub name: String,
    /// Steps to run.
    pub steps: u64,
    /// A row of `history.csv` every this many steps.
    pub output_every: u64,
    /// Steps between updates of a servo wall's velocity (see docs/LAMMPS.md).
    pub servo_every: u64,
    /// Extra columns of the history.
    pub columns: Vec<Column>,
    /// Stop the run at the first broken bond (`history.csv` then ends there, and there is no
    /// `final.csv`).
    pub halt_on_break: bool,
}

impl LammpsOptions {
    /// `steps` steps, a row every `output_every`, servos updated every 10 steps.
    pub fn new(name: &str, steps: u64, output_every: u64) -> Self {
        LammpsOptions {
            name: name.into(),
            steps,
            output_every: output_every.max(1),
            servo_every: 10,
            columns: Vec::new(),
            halt_on_break: false,
        }
    }
}

/// A written-out scene: the two files' text, and what differs from our engines.
#[derive(Clone, Debug)]
pub struct LammpsDeck {
    /// File stem.
    pub name: String,
    /// The data file.
    pub data: String,
    /// The input script.
    pub input: String,
    /// The columns of `history.csv` and `final.csv`.
    pub columns: Vec<String>,
    /// Where the LAMMPS run will not be the same as ours, one sentence each.
    pub notes: Vec<String>,
}

impl LammpsDeck {
    /// The data file's name.
    pub fn data_file(&self) -> String {
        format!("data.{}", self.name)
    }

    /// The input script's name.
    pub fn input_file(&self) -> String {
        format!("in.{}", self.name)
    }

    /// Writes both files into `dir` (made if missing); returns the input script's path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let data = dir.join(self.data_file());
        std::fs::write(&data, &self.data).map_err(|e| Error::io(&data, e))?;
        let input = dir.join(self.input_file());
        std::fs::write(&input, &self.input).map_err(|e| Error::io(&input, e))?;
        Ok(input)
    }
}

/// Atom types a bonded group's disks take in turn along an open chain.
const PHASES: usize = 4;

/// A number as LAMMPS reads it back exactly (shortest round-trip form).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The deck for a model: the running state is made first, so that the time step, density
/// scaling and bonds' reference distances are the ones our engines would use.
pub fn deck_from_model(model: &Model, opts: &LammpsOptions) -> Result<LammpsDeck> {
    deck_from_world(&World::new(model)?, opts)
}

/// The disks' prescribed motion and loads, as a class written into the molecule-ID column.
#[derive(Clone, Copy, PartialEq)]
struct Class {
    fix_x: bool,
    fix_y: bool,
    fix_rot: bool,
    vel: Vec2,
    force: Vec2,
}

/// The deck for a running state (any moment of a run: a consolidated specimen, say). Its
/// disks start with their current velocities (ours are at the half step, `t - dt/2`) and
/// the contacts without shear history.
pub fn deck_from_world(w: &World, opts: &LammpsOptions) -> Result<LammpsDeck> {
    let p = &w.particles;
    let n = p.len();
    if n == 0 {
        return Err(Error::invalid("particles", 0, "at least one disk to export"));
    }
    let dt = w.dt();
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
            "contact dashpots are mapped with damping mass_velocity at each pair of groups' mean effective mass; \
             ours use each contact's own mass and keep the normal force >= 0, and switch the shear dashpot off \
             while sliding, so damped runs differ"
                .into(),
        );
    }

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

    // Atom types. LAMMPS 2021's granular neighbour lists ignore special_bonds, so bonded pairs
    // are kept out of the contacts by type: the disks of a bonded group take PHASES types in
    // turn along their chains (a loop's last three disks three more), and the type pairs of
    // bonds are excluded from the neighbour list (disks two apart keep their contact). See
    // docs/LAMMPS.md.
    let mut nbrs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(_, i, j) in &bond_rows {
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
    let ntypes = type_group.len();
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

    // The box: disks and walls, with room to move.
    let (mut lo, mut hi) = (Vec2::new(f64::MAX, f64::MAX), Vec2::new(f64::MIN, f64::MIN));
    let rmax = p.radius.iter().cloned().fold(0.0, f64::max);
    let rmin = p.radius.iter().cloned().fold(f64::MAX, f64::min);
    for i in 0..n {
        let r = p.radius[i];
        lo = Vec2::new(lo.x.min(p.pos[i].x - r), lo.y.min(p.pos[i].y - r));
        hi = Vec2::new(hi.x.max(p.pos[i].x + r), hi.y.max(p.pos[i].y + r));
    }
    let pad = 0.05 * (hi - lo).max() + 2.0 * rmax;
    let (lo, hi) = (lo - Vec2::new(pad, pad), hi + Vec2::new(pad, pad));

    // The data file.
    let mut d = String::new();
    let _ = writeln!(d, "LAMMPS data file written by soilbag {}: {}\n", env!("CARGO_PKG_VERSION"), opts.name);
    let _ =
        writeln!(d, "{n} atoms\n{ntypes} atom types\n{} bonds\n{} bond types\n", bond_rows.len(), btypes.len().max(1));
    let _ = writeln!(
        d,
        "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n",
        num(lo.x),
        num(hi.x),
        num(lo.y),
        num(hi.y),
        num(-rmax),
        num(rmax)
    );
    let _ = writeln!(d, "Masses\n");
    for t in 0..ntypes {
        let _ = writeln!(d, "{} 1.0", t + 1);
    }
    let _ = writeln!(d, "\nAtoms # hybrid\n");
    for i in 0..n {
        let r = p.radius[i];
        let rho = p.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let _ = writeln!(
            d,
            "{} {} {} {} 0 {} {} {}",
            i + 1,
            type_of[i] + 1,
            num(p.pos[i].x),
            num(p.pos[i].y),
            num(2.0 * r),
            num(rho),
            class_of[i]
        );
    }
    let _ = writeln!(d, "\nVelocities\n");
    for i in 0..n {
        let _ = writeln!(d, "{} {} {} 0 0 0 {}", i + 1, num(p.vel[i].x), num(p.vel[i].y), num(p.omega[i]));
    }
    if !bond_rows.is_empty() {
        let _ = writeln!(d, "\nBonds\n");
        for (k, &(t, i, j)) in bond_rows.iter().enumerate() {
            let _ = writeln!(d, "{} {} {} {}", k + 1, t + 1, i + 1, j + 1);
        }
    }

    // The input script.
    let skin = w.settings.skin.unwrap_or(0.5 * rmin);
    let dmax_bond = btypes.iter().map(|b| b.1 + b.2 / b.0).fold(0.0, f64::max);
    let cutoff = (2.0 * rmax + skin).max(3.0 * dmax_bond + skin);
    let mut s = String::new();
    let _ = writeln!(s, "# {} -- written by soilbag {} (docs/LAMMPS.md)", opts.name, env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, "# For LAMMPS 29 Sep 2021 (Debian's lmp; packages GRANULAR, MOLECULE). Run:");
    let _ = writeln!(s, "#   lmp -in {0}    or    mpirun -np 2 lmp -in {0}", format_args!("in.{}", opts.name));
    let _ = writeln!(
        s,
        "# Output: history.csv (a row every {} steps), final.csv (the last step; none after a halt).",
        opts.output_every
    );
    let _ = writeln!(s, "#");
    let _ = writeln!(s, "# Mapping: SI units per metre of thickness (forces N/m, stiffnesses N/m/m, masses kg/m).");
    let _ = writeln!(s, "# Masses are the model's (density scaling included), written as the density m/(4/3 pi r^3),");
    let _ = writeln!(s, "# since LAMMPS makes a 2-d sphere's mass from its volume; fix nve/sphere disc gives the");
    let _ = writeln!(s, "# disk's inertia m r^2/2. Contacts: pair granular hooke kn 0 + tangential linear_history");
    let _ = writeln!(s, "# ks 0 mu (no dashpot), per pair of groups. Bonds: harmonic K = kn_b/2 at r0 = d0 (the");
    let _ = writeln!(s, "# distance at bonding), fix bond/break at r0 + T/kn_b; special_bonds 0 1 1 keeps bonded");
    let _ = writeln!(s, "# pairs out of the contacts. Walls: planes through their segments (fix wall/gran/region).");
    let _ = writeln!(s, "#");
    let _ = writeln!(s, "# Not the same as soilbag's engines (compare with the matching settings there):");
    let _ = writeln!(
        s,
        "#  - integration is velocity Verlet (ours leapfrog): same trajectory, velocities at t, not t-dt/2;"
    );
    let _ = writeln!(s, "#  - the contact point's lever arm for spin is r (ours r - overlap/2): differs by overlap/r;");
    let _ = writeln!(s, "#  - walls are infinite planes (ours segments), in contact with every disk of a type;");
    let _ = writeln!(s, "#  - no local (Cundall) damping: it is absent from this release;");
    let _ = writeln!(s, "#  - bonds have no shear spring and no shear strength;");
    let _ = writeln!(
        s,
        "#  - a servo wall's velocity is set every servo_every steps, its proportional gain divided by that"
    );
    let _ = writeln!(s, "#    number (ours: every step);");
    for note in &notes {
        let _ = writeln!(s, "#  - {note};");
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "dimension 2\nunits si\natom_style hybrid sphere bond\nboundary m m p");
    let _ = writeln!(s, "comm_modify vel yes cutoff {}", num(cutoff));
    let _ = writeln!(s, "read_data data.{}", opts.name);
    let _ = writeln!(s, "special_bonds lj/coul 0.0 1.0 1.0");
    let _ = writeln!(s, "neighbor {} bin\nneigh_modify delay 0 every 1 check yes", num(skin));
    let _ = writeln!(s, "timestep {}\n", num(dt));

    // Groups of types, for the walls' fixes.
    let mut present = vec![false; ntypes];
    for &t in &type_of {
        present[t] = true;
    }
    let _ = writeln!(s, "# groups: types (our groups) and classes of prescribed motion (molecule IDs)");
    for t in 0..ntypes {
        if present[t] {
            let _ = writeln!(s, "group t{} type {}   # {}", t + 1, t + 1, w.groups[type_group[t]].name);
        }
    }
    let mut integrated = vec!["0".to_string()];
    for (k, c) in classes.iter().enumerate() {
        let _ = writeln!(s, "group c{0} molecule == {0}", k + 1);
        if !(c.fix_x && c.fix_y) {
            integrated.push((k + 1).to_string());
        }
    }
    let _ = writeln!(s, "group integrated molecule {}", integrated.join(" "));

    // Pair table.
    let _ = writeln!(s, "\npair_style granular");
    let mean_mass = |t: usize| -> Option<f64> {
        let (sum, k) = (0..n).filter(|&i| p.group[i].index() == t).fold((0.0, 0), |(s, k), i| (s + p.mass[i], k + 1));
        (k > 0).then(|| sum / k as f64)
    };
    let granular = |c: &ContactParams, m_eff: Option<f64>| -> String {
        // Critical damping ratio beta -> mass_velocity eta0 = 2 beta sqrt(k / m_eff).
        let eta_n = match m_eff {
            Some(m) if c.normal_damping > 0.0 => 2.0 * c.normal_damping * (c.kn / m).sqrt(),
            _ => 0.0,
        };
        let xgt = if eta_n > 0.0 { c.shear_damping / c.normal_damping * (c.ks / c.kn).sqrt() } else { 0.0 };
        format!(
            "hooke {} {} tangential linear_history {} {} {} damping mass_velocity",
            num(c.kn),
            num(eta_n),
            num(c.ks),
            num(xgt),
            num(c.mu)
        )
    };
    for a in 0..ntypes {
        for b in a..ntypes {
            let (ga, gb) = (type_group[a], type_group[b]);
            let c = w.pairs.get(crate::model::GroupId(ga as u16), crate::model::GroupId(gb as u16));
            let m_eff = match (mean_mass(ga), mean_mass(gb)) {
                (Some(x), Some(y)) => Some(x * y / (x + y)),
                _ => None,
            };
            let _ = writeln!(s, "pair_coeff {} {} {}", a + 1, b + 1, granular(c, m_eff));
        }
    }
    for &(a, b) in &excluded {
        let _ = writeln!(s, "neigh_modify exclude type {} {}", a + 1, b + 1);
    }
    if !btypes.is_empty() {
        let _ = writeln!(s, "\nbond_style harmonic");
        for (t, &(kn, d0, _)) in btypes.iter().enumerate() {
            let _ = writeln!(s, "bond_coeff {} {} {}", t + 1, num(0.5 * kn), num(d0));
        }
    } else {
        let _ = writeln!(s, "\nbond_style zero\nbond_coeff *");
    }

    // Motion of the disks.
    let _ = writeln!(s, "\nfix integrate integrated nve/sphere disc");
    for (k, c) in classes.iter().enumerate() {
        let g = format!("c{}", k + 1);
        if c.fix_x && c.fix_y {
            let _ = writeln!(s, "fix move{} {g} move linear {} {} 0", k + 1, num(c.vel.x), num(c.vel.y));
        } else if c.fix_x || c.fix_y {
            let fx = if c.fix_x { "0".to_string() } else { "NULL".to_string() };
            let fy = if c.fix_y { "0".to_string() } else { "NULL".to_string() };
            let _ = writeln!(s, "fix hold{} {g} setforce {fx} {fy} NULL", k + 1);
        }
        if c.force != Vec2::zeros() && !(c.fix_x && c.fix_y) {
            let fx = if c.fix_x { 0.0 } else { c.force.x };
            let fy = if c.fix_y { 0.0 } else { c.force.y };
            let _ = writeln!(s, "fix load{} {g} addforce {} {} 0", k + 1, num(fx), num(fy));
        }
    }

    // Walls.
    let nw = w.walls.len();
    if nw > 0 {
        let _ = writeln!(s, "\n# walls: the plane through each segment, normal into the specimen");
    }
    for (k, wall) in w.walls.iter().enumerate() {
        let id = format!("w{k}");
        match wall.control {
            WallControl::Fixed => {
                let _ = writeln!(s, "variable {id}_dx equal 0\nvariable {id}_dy equal 0");
            }
            WallControl::Velocity(v) => {
                let _ = writeln!(
                    s,
                    "variable {id}_dx equal {}*step*dt\nvariable {id}_dy equal {}*step*dt",
                    num(v.x),
                    num(v.y)
                );
            }
            WallControl::Servo(_) => {
                // Position = base + velocity (step - s0) dt; base, velocity, s0 updated by the servo.
                let _ = writeln!(
                    s,
                    "variable {id}_bx equal 0\nvariable {id}_by equal 0\nvariable {id}_vx equal 0\n\
                     variable {id}_vy equal 0\nvariable {id}_s0 equal 0\nvariable {id}_I equal 0\n\
                     variable {id}_dx equal v_{id}_bx+v_{id}_vx*(step-v_{id}_s0)*dt\n\
                     variable {id}_dy equal v_{id}_by+v_{id}_vy*(step-v_{id}_s0)*dt"
                );
            }
        }
        let mv = match wall.control {
            WallControl::Fixed => String::new(),
            _ => format!(" move v_{id}_dx v_{id}_dy NULL"),
        };
        let _ = writeln!(
            s,
            "region {id} plane {} {} 0 {} {} 0 side in{mv} units box   # {}",
            num(wall.a.x),
            num(wall.a.y),
            num(wall.inward.x),
            num(wall.inward.y),
            wall.name
        );
        let mut fsum = (Vec::new(), Vec::new(), Vec::new());
        for t in 0..ntypes {
            if !present[t] {
                continue;
            }
            let c = w.pairs.get(wall.group, crate::model::GroupId(type_group[t] as u16));
            let _ = writeln!(
                s,
                "fix {id}_t{} t{} wall/gran/region granular {} region {id} contacts",
                t + 1,
                t + 1,
                granular(c, mean_mass(type_group[t]))
            );
            let _ =
                writeln!(s, "compute {id}_t{0} t{0} reduce sum f_{id}_t{0}[2] f_{id}_t{0}[3] f_{id}_t{0}[1]", t + 1);
            fsum.0.push(format!("c_{id}_t{}[1]", t + 1));
            fsum.1.push(format!("c_{id}_t{}[2]", t + 1));
            fsum.2.push(format!("{}*c_{id}_t{}[3]", num(c.kn), t + 1));
        }
        let or0 = |v: &Vec<String>| if v.is_empty() { "0".to_string() } else { v.join("+") };
        // The force the wall puts on the disks, and the summed kn of its contacts.
        let _ = writeln!(s, "variable {id}_fx equal {}", or0(&fsum.0));
        let _ = writeln!(s, "variable {id}_fy equal {}", or0(&fsum.1));
        let _ = writeln!(s, "variable {id}_kn equal {}", or0(&fsum.2));
    }
    // Spans and stresses (a second pass: a span may name later walls).
    for (k, wall) in w.walls.iter().enumerate() {
        let id = format!("w{k}");
        let span = match wall.span {
            Span::Own => num(wall.length()),
            Span::Fixed(l) => num(l),
            Span::Between(a, b) => {
                let (wa, wb) = (&w.walls[a], &w.walls[b]);
                let (ma, mb, na) = (wa.midpoint(), wb.midpoint(), wa.inward);
                format!(
                    "abs(({}+v_w{b}_dx-v_w{a}_dx)*{}+({}+v_w{b}_dy-v_w{a}_dy)*{})",
                    num(mb.x - ma.x),
                    num(na.x),
                    num(mb.y - ma.y),
                    num(na.y)
                )
            }
        };
        let _ = writeln!(s, "variable {id}_span equal {span}");
        // Ours: -(force of the disks on the wall) . inward / span = (force on the disks) . inward / span.
        let _ = writeln!(
            s,
            "variable {id}_stress equal (v_{id}_fx*{}+v_{id}_fy*{})/v_{id}_span",
            num(wall.inward.x),
            num(wall.inward.y)
        );
    }

    // Servo walls: every servo_every steps, v = G (e / servo_every + I/Ti) along -inward, capped
    // (held for servo_every steps, the proportional part would overshoot at the full gain; the
    // integral acts over Ti, long against the update interval, and keeps its full weight),
    // G = alpha span / (k dt) (docs/MODEL.md §4.1).
    let m = opts.servo_every.max(1);
    let mut servo_cmds: Vec<String> = Vec::new();
    for (k, wall) in w.walls.iter().enumerate() {
        let WallControl::Servo(sv) = wall.control else { continue };
        let id = format!("w{k}");
        let kexpr = match sv.stiffness_per_length {
            Some(kl) => format!("{}*v_{id}_span", num(kl)),
            None => format!("(v_{id}_kn+(v_{id}_kn==0)*{})", num(w.pairs.max_kn_of(wall.group))),
        };
        let integral = match sv.integral_time {
            Some(ti) => format!("+v_{id}_I/{}", num(ti)),
            None => String::new(),
        };
        let _ = writeln!(s, "variable {id}_e equal v_{id}_stress-{}", num(sv.target_stress));
        let _ =
            writeln!(s, "variable {id}_want equal {}*v_{id}_span/({kexpr}*dt)*(v_{id}_e/{m}{integral})", num(sv.alpha));
        // Capped without min/max or ternary, which this release lacks: (a>b) is 1 or 0.
        let _ = writeln!(
            s,
            "variable {id}_speed equal v_{id}_want+(v_{id}_want>{0})*({0}-v_{id}_want)+(v_{id}_want<-{0})*(-{0}-v_{id}_want)",
            num(sv.max_speed)
        );
        servo_cmds.push(format!("variable {id}_bx equal $(v_{id}_dx)"));
        servo_cmds.push(format!("variable {id}_by equal $(v_{id}_dy)"));
        servo_cmds.push(format!("variable {id}_s0 equal $(step)"));
        servo_cmds.push(format!("variable {id}_vx equal $(-v_{id}_speed*{})", num(wall.inward.x)));
        servo_cmds.push(format!("variable {id}_vy equal $(-v_{id}_speed*{})", num(wall.inward.y)));
        if sv.integral_time.is_some() {
            servo_cmds.push(format!("variable {id}_I equal $(v_{id}_I+(v_{id}_want==v_{id}_speed)*v_{id}_e*{m}*dt)"));
        }
    }

    // Bond breaks.
    if !btypes.is_empty() {
        let _ = writeln!(s, "\n# a bond breaks when its tension kn_b (r - r0) exceeds the tensile strength");
        for (t, &(kn, d0, ts)) in btypes.iter().enumerate() {
            let _ = writeln!(s, "fix break{} all bond/break 1 {} {}", t + 1, t + 1, num(d0 + ts / kn));
        }
    }
    let _ = writeln!(s, "\nfix plane all enforce2d");

    // Output.
    let mut cols: Vec<(String, String)> = vec![("step".into(), "step".into()), ("time_s".into(), "step*dt".into())];
    for (k, wall) in w.walls.iter().enumerate() {
        cols.push((format!("{}_stress_kpa", wall.name), format!("v_w{k}_stress/1000")));
        cols.push((format!("{}_span_m", wall.name), format!("v_w{k}_span")));
    }
    let bonds_col = cols.len();
    cols.push(("bonds_intact".into(), "bonds".into()));
    for c in &opts.columns {
        cols.push((c.name.clone(), substitute_atoms(&c.expr, n)?));
    }
    let _ = writeln!(s, "\n# outputs: one equal-style variable per column");
    let mut fmt = Vec::new();
    for (k, (name, expr)) in cols.iter().enumerate() {
        let _ = writeln!(s, "variable out{k} equal {expr}   # {name}");
        fmt.push(format!("${{out{k}}}"));
    }
    let header: Vec<String> = cols.iter().map(|c| c.0.clone()).collect();
    let _ = writeln!(
        s,
        "fix history all print {} \"{}\" file history.csv screen no title \"{}\"",
        opts.output_every,
        fmt.join(","),
        header.join(",")
    );
    // Thermo shows the history's columns.
    let thermo: Vec<String> = (2..cols.len()).map(|k| format!("v_out{k}")).collect();
    let _ = writeln!(s, "thermo {}\nthermo_style custom step {}", opts.output_every.max(1000), thermo.join(" "));
    if opts.halt_on_break && !bond_rows.is_empty() {
        let _ = writeln!(s, "fix halt all halt 1 v_out{bonds_col} < {} error soft", bond_rows.len());
    }
    let _ = writeln!(s);
    if servo_cmds.is_empty() {
        let _ = writeln!(s, "run {}", opts.steps);
    } else {
        let quoted: Vec<String> = servo_cmds.iter().map(|c| format!("\"{c}\"")).collect();
        let _ = writeln!(s, "run {} every {m} {}", opts.steps, quoted.join(" "));
    }
    // After a halt the walls' computes are stale (fix print did not run at that step) and
    // LAMMPS refuses to evaluate them between runs, even after `run 0` or `run 1`: a deck
    // that halts at the first break writes no final.csv; its history.csv ends there.
    if !opts.halt_on_break || bond_rows.is_empty() {
        let _ = writeln!(s, "\nprint \"{}\" file final.csv screen no", header.join(","));
        let _ = writeln!(s, "print \"{}\" append final.csv screen no", fmt.join(","));
    }
    Ok(LammpsDeck { name: opts.name.clone(), data: d, input: s, columns: header, notes })
}

/// Replaces `atom(K)` in `expr` by the LAMMPS id of disk `K` (K + 1).
fn substitute_atoms(expr: &str, n: usize) -> Result<String> {
    let mut out = String::new();
    let mut rest = expr;
    while let Some(at) = rest.find("atom(") {
        out.push_str(&rest[..at]);
        let tail = &rest[at + 5..];
        let close = tail.find(')').ok_or_else(|| Error::invalid("column", expr, "atom(K) closed by ')'"))?;
        let k: usize =
            tail[..close].trim().parse().map_err(|_| Error::invalid("column", expr, "atom(K) with K a disk index"))?;
        if k >= n {
            return Err(Error::invalid("column", expr, format!("atom(K) with K < {n}")));
        }
        out.push_str(&(k + 1).to_string());
        rest = &tail[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// A CSV written by the deck (`history.csv`, `final.csv`): its header and rows.
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut rdr = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
    let header: Vec<String> =
        rdr.headers().map_err(|e| Error::io(path, e))?.iter().map(|s| s.trim().to_string()).collect();
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| Error::io(path, e))?;
        rows.push(rec.iter().map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN)).collect());
    }
    Ok((header, rows))
}

/// The `lmp` binary on PATH, if any.
pub fn lmp_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join("lmp")).find(|p| p.is_file())
}

/// Runs `lmp -in in.NAME` in `dir` (under `nice`, and `mpirun -np ranks` for more than one
/// rank), its screen output into `dir/screen.txt`.
pub fn run_lmp(dir: &Path, deck: &LammpsDeck, ranks: usize) -> Result<()> {
    let screen = std::fs::File::create(dir.join("screen.txt")).map_err(|e| Error::io(dir.join("screen.txt"), e))?;
    let mut cmd = std::process::Command::new("nice");
    if ranks > 1 {
        cmd.args(["mpirun", "--oversubscribe", "-np", &ranks.to_string()]);
        // Open MPI refuses root unless told twice; CI containers run as root.
        if running_as_root() {
            cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1").env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        }
    }
    cmd.args(["lmp", "-nocite", "-log", "log.lammps", "-in", &deck.input_file()]);
    cmd.current_dir(dir).stdout(screen.try_clone().map_err(|e| Error::io(dir, e))?).stderr(screen);
    let status = cmd.status().map_err(|e| Error::io("lmp", e))?;
    if !status.success() {
        return Err(Error::invalid("lmp", status, format!("a successful run (see {}/screen.txt)", dir.display())));
    }
    Ok(())
}

/// True when this process runs as root (uid 0, from /proc).
fn running_as_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("Uid:")).map(|l| l.split_whitespace().nth(1) == Some("0")))
        .unwrap_or(false)
}

/// The named column of a CSV read by [`read_csv`].
pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Result<Vec<f64>> {
    let k = header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| Error::invalid("column", name, format!("one of {header:?}")))?;
    Ok(rows.iter().map(|r| r[k]).collect())
}

/// Writes the deck of `model` into `dir`; returns the deck (its notes say what differs).
pub fn export_model(model: &Model, opts: &LammpsOptions, dir: &Path) -> Result<LammpsDeck> {
    let deck = deck_from_model(model, opts)?;
    deck.write(dir)?;
    Ok(deck)
}
