//! The critical time step estimate and density scaling (docs/MODEL.md §3.2, §3.3).

use crate::contact::store::split_key;
use crate::model::{BondSpec, PairTable, ParticleSet};

use super::bonds::BondSet;

/// The coordination assumed at least for every disk: a dense 2D packing averages about four
/// contacts per disk.
pub const MIN_CONTACTS: f64 = 4.0;

/// The stiffness `sum (kn + ks)` that can act on each disk: its current contacts and bonds,
/// and at least [`MIN_CONTACTS`] contacts of the stiffest pair its group takes part in, so
/// that disks that are not yet touching, or that gain contacts later, stay stable.
pub fn stiffness_sums(
    p: &ParticleSet,
    pairs: &PairTable,
    bonds: &BondSet,
    touching: &[u64],
    wall_touching: &[(usize, crate::model::GroupId)],
) -> Vec<f64> {
    let mut k = vec![0.0; p.len()];
    for &key in touching {
        let (i, j) = split_key(key);
        let c = pairs.get(p.group[i], p.group[j]);
        k[i] += c.kn + c.ks;
        k[j] += c.kn + c.ks;
    }
    for &(i, g) in wall_touching {
        let c = pairs.get(p.group[i], g);
        k[i] += c.kn + c.ks;
    }
    for b in 0..bonds.len() {
        let s = bonds.params[b].kn + bonds.params[b].ks;
        k[bonds.i[b] as usize] += s;
        k[bonds.j[b] as usize] += s;
    }
    for (i, ki) in k.iter_mut().enumerate() {
        *ki = ki.max(MIN_CONTACTS * pairs.max_stiffness_of(p.group[i]));
    }
    k
}

/// The critical time step `min_i sqrt(m_i / k_i)` and the disk that sets it.
pub fn critical_step(mass: &[f64], k: &[f64]) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, (&m, &ki)) in mass.iter().zip(k).enumerate() {
        let dt = (m / ki).sqrt();
        if dt < best.0 {
            best = (dt, i);
        }
    }
    best
}

/// The factor dashpots take off the stable step (docs/MODEL.md §3.2): an explicit damped
/// oscillator of damping ratio `b` is stable for `omega dt < 2 (sqrt(1 + b^2) - b)` instead
/// of 2, with `b` sqrt(2) times the largest ratio of the pair table's and the bonds' dashpots
/// (0.66 at 0.3); exactly 1 without dashpots.
pub fn dashpot_factor(pairs: &PairTable, bonds: &[BondSpec]) -> f64 {
    let bond_ratio = bonds.iter().map(|b| b.params.normal_damping.max(b.params.shear_damping)).fold(0.0, f64::max);
    // A shear dashpot acts on the disks' spin too, where the pair's mass is halved (inertia
    // m r^2 / 2 at the rim): its ratio there is sqrt(2) times the nominal one.
    let beta = std::f64::consts::SQRT_2 * pairs.max_damping_ratio().max(bond_ratio);
    if beta > 0.0 {
        (1.0 + beta * beta).sqrt() - beta
    } else {
        1.0
    }
}

/// What density scaling did.
#[derive(Copy, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DensityScaling {
    /// How many disks were made heavier.
    pub scaled_particles: usize,
    /// The largest mass factor applied.
    pub max_factor: f64,
}

/// Makes every disk at least heavy enough that `dt <= safety sqrt(m / k)`; inertia is
/// scaled by the same factor.
pub fn scale_density(p: &mut ParticleSet, k: &[f64], dt: f64, safety: f64) -> DensityScaling {
    let mut out = DensityScaling { scaled_particles: 0, max_factor: 1.0 };
    let s = dt / safety;
    for i in 0..p.len() {
        let need = k[i] * s * s;
        if need > p.mass[i] {
            let f = need / p.mass[i];
            p.mass[i] = need;
            p.inertia[i] *= f;
            out.scaled_particles += 1;
            out.max_factor = out.max_factor.max(f);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::dashpot_factor;
    use crate::model::{ContactParams, GroupId, PairTable};

    #[test]
    fn dashpots_shorten_the_step_and_nothing_else_does() {
        let mut t = PairTable::new(2);
        t.set(GroupId(0), GroupId(0), ContactParams::linear(1e8, 1e8, 0.5));
        t.set(GroupId(0), GroupId(1), ContactParams::linear(1e7, 1e7, 0.0));
        assert_eq!(dashpot_factor(&t, &[]), 1.0);
        let mut c = *t.get(GroupId(0), GroupId(1));
        c.shear_damping = 0.3;
        t.set(GroupId(0), GroupId(1), c);
        let b = 0.3 * std::f64::consts::SQRT_2;
        assert_eq!(dashpot_factor(&t, &[]), (1.0 + b * b).sqrt() - b);
        assert!((dashpot_factor(&t, &[]) - 0.6620).abs() < 1e-4);
    }
}
