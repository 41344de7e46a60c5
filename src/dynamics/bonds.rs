//! The running state of the bonds and their break log.

use serde::{Deserialize, Serialize};

use crate::contact::store::pair_key;
use crate::contact::BreakCause;
use crate::math::Vec2;
use crate::model::{BondParams, BondSpec};

/// One recorded bond break.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondBreak {
    /// Simulated time (s).
    pub time: f64,
    /// Step number.
    pub step: u64,
    /// Index of the bond.
    pub bond: usize,
    /// The two disks.
    pub pair: (usize, usize),
    /// Where it broke (the contact point, m).
    pub position: Vec2,
    /// Why.
    pub cause: BreakCause,
    /// Normal force it would have carried (N/m, negative = tension).
    pub normal_force: f64,
    /// Shear force it would have carried (N/m).
    pub shear_force: f64,
    /// The energy its springs held then, released by the break (J/m).
    #[serde(default)]
    pub energy: f64,
}

/// Bonds as a structure of arrays.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BondSet {
    /// First disk of each bond.
    pub i: Vec<u32>,
    /// Second disk of each bond.
    pub j: Vec<u32>,
    /// Centre distance at bonding (m): the reference state.
    pub d0: Vec<f64>,
    /// Normal force (N/m, compression positive; tension is negative).
    pub fn_: Vec<f64>,
    /// Shear force (N/m); after breaking, the shear history of the contact it became.
    pub fs: Vec<f64>,
    /// True once broken.
    pub broken: Vec<bool>,
    /// Parameters of each bond.
    pub params: Vec<BondParams>,
    /// Every break, in order.
    pub breaks: Vec<BondBreak>,
    /// Sorted pair keys of all bonds, to keep bonded pairs out of the contact loop.
    pub(crate) sorted_keys: Vec<u64>,
}

impl BondSet {
    /// Creates the bonds at the given positions.
    pub fn new(specs: &[BondSpec], pos: &[Vec2]) -> Self {
        let mut s = BondSet::default();
        for b in specs {
            let (i, j) = (b.i.min(b.j), b.i.max(b.j));
            s.i.push(i as u32);
            s.j.push(j as u32);
            s.d0.push((pos[j] - pos[i]).norm());
            s.fn_.push(0.0);
            s.fs.push(0.0);
            s.broken.push(false);
            s.params.push(b.params);
            s.sorted_keys.push(pair_key(i, j));
        }
        s.sorted_keys.sort_unstable();
        s.sorted_keys.dedup();
        s
    }

    /// The number of bonds.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// The number of intact bonds.
    pub fn intact(&self) -> usize {
        self.broken.iter().filter(|b| !**b).count()
    }

    /// The mean tension and the largest (N/m, positive in tension; the largest at least zero,
    /// both zero when none is intact) of the intact bonds among `bonds`, and how many of them
    /// broke.
    pub fn tensions(&self, bonds: std::ops::Range<usize>) -> (f64, f64, usize) {
        let (mut sum, mut max, mut n, mut broken) = (0.0, 0.0f64, 0usize, 0usize);
        for k in bonds {
            if self.broken[k] {
                broken += 1;
            } else {
                sum -= self.fn_[k];
                max = max.max(-self.fn_[k]);
                n += 1;
            }
        }
        (sum / n.max(1) as f64, max, broken)
    }

    /// The tension (N/m, positive in tension) of bond `b`; zero once broken.
    pub fn tension(&self, b: usize) -> f64 {
        if self.broken[b] {
            0.0
        } else {
            -self.fn_[b]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn tensions_count_the_intact_bonds_of_a_range_and_the_broken_ones() {
        let params = BondParams::new(1e7, 1e7, 400.0, 400.0);
        let pos: Vec<Vec2> = (0..5).map(|k| vec2(k as f64, 0.0)).collect();
        let specs: Vec<BondSpec> = (0..4).map(|k| BondSpec { i: k, j: k + 1, params }).collect();
        let mut b = BondSet::new(&specs, &pos);
        // Tension is a negative normal force; bond 1 in compression, bond 3 broken.
        b.fn_ = vec![-100.0, 20.0, -300.0, -999.0];
        b.broken[3] = true;
        assert_eq!(b.tensions(0..4), ((100.0 - 20.0 + 300.0) / 3.0, 300.0, 1));
        assert_eq!(b.tensions(1..2), (-20.0, 0.0, 0), "a bond in compression has negative tension");
        assert_eq!(b.tensions(3..4), (0.0, 0.0, 1), "none intact");
    }
}
