//! Contact parameters keyed by the pair of groups that touch (PFC's per-pair properties).

use serde::{Deserialize, Serialize};

use super::GroupId;
use crate::error::{check_non_negative, check_positive, Error, Result};

/// The parameters of the linear contact model between two groups.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Normal stiffness (N/m per metre of thickness).
    pub kn: f64,
    /// Shear stiffness (N/m per metre of thickness).
    pub ks: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Critical damping ratio of the normal dashpot (0 = off).
    pub normal_damping: f64,
    /// Critical damping ratio of the shear dashpot (0 = off).
    pub shear_damping: f64,
}

impl ContactParams {
    /// A linear contact with `kn`, `ks`, `mu` and no dashpots.
    pub fn linear(kn: f64, ks: f64, mu: f64) -> Self {
        ContactParams { kn, ks, mu, normal_damping: 0.0, shear_damping: 0.0 }
    }

    /// Checks every field, naming `field` in the error.
    pub fn validate(&self, field: &str) -> Result<()> {
        check_positive(format!("{field}.kn"), self.kn)?;
        check_positive(format!("{field}.ks"), self.ks)?;
        check_non_negative(format!("{field}.mu"), self.mu)?;
        check_non_negative(format!("{field}.normal_damping"), self.normal_damping)?;
        check_non_negative(format!("{field}.shear_damping"), self.shear_damping)?;
        Ok(())
    }
}

/// An immutable symmetric table of [`ContactParams`] for every pair of groups.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(from = "PairTableRepr", into = "PairTableRepr")]
pub struct PairTable {
    n: usize,
    entries: Vec<Option<ContactParams>>,
    /// `entries` with every missing pair as [`MISSING`], for the force loops: one load
    /// instead of a load and a test.
    dense: Vec<ContactParams>,
}

/// What a missing pair reads as in [`PairTable::dense`]: NaN, so a model that skipped
/// validation cannot compute a force from it unnoticed.
const MISSING: ContactParams =
    ContactParams { kn: f64::NAN, ks: f64::NAN, mu: f64::NAN, normal_damping: f64::NAN, shear_damping: f64::NAN };

/// How a [`PairTable`] is written: its size and its entries, `null` for a missing pair.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct PairTableRepr {
    n: usize,
    entries: Vec<Option<ContactParams>>,
}

impl From<PairTableRepr> for PairTable {
    fn from(r: PairTableRepr) -> Self {
        let dense = r.entries.iter().map(|e| e.unwrap_or(MISSING)).collect();
        PairTable { n: r.n, entries: r.entries, dense }
    }
}

impl From<PairTable> for PairTableRepr {
    fn from(t: PairTable) -> Self {
        PairTableRepr { n: t.n, entries: t.entries }
    }
}

impl PairTable {
    /// A table for `n_groups` groups with no entries yet.
    pub fn new(n_groups: usize) -> Self {
        PairTable { n: n_groups, entries: vec![None; n_groups * n_groups], dense: vec![MISSING; n_groups * n_groups] }
    }

    /// The number of groups.
    pub fn n_groups(&self) -> usize {
        self.n
    }

    /// Sets the parameters of the pair `(a, b)` (and `(b, a)`).
    pub fn set(&mut self, a: GroupId, b: GroupId, p: ContactParams) -> &mut Self {
        let (a, b) = (a.index(), b.index());
        assert!(a < self.n && b < self.n, "group out of the table");
        self.entries[a * self.n + b] = Some(p);
        self.entries[b * self.n + a] = Some(p);
        self.dense[a * self.n + b] = p;
        self.dense[b * self.n + a] = p;
        self
    }

    /// The parameters of the pair `(a, b)`.
    ///
    /// Panics if the pair was never set; [`PairTable::validate`] rules that out for a model.
    #[inline]
    pub fn get(&self, a: GroupId, b: GroupId) -> &ContactParams {
        self.entries[a.index() * self.n + b.index()]
            .as_ref()
            .expect("pair table entry missing (validate the model first)")
    }

    /// Every pair's parameters, row by row (`a * n_groups() + b`), a missing pair as NaN.
    #[inline]
    pub fn dense(&self) -> &[ContactParams] {
        &self.dense
    }

    /// The parameters of the pair `(a, b)`, if set.
    pub fn try_get(&self, a: GroupId, b: GroupId) -> Option<&ContactParams> {
        if a.index() < self.n && b.index() < self.n {
            self.entries[a.index() * self.n + b.index()].as_ref()
        } else {
            None
        }
    }

    /// The largest `kn + ks` over the pairs that group `a` takes part in.
    pub fn max_stiffness_of(&self, a: GroupId) -> f64 {
        (0..self.n)
            .filter_map(|b| self.entries[a.index() * self.n + b].as_ref())
            .map(|p| p.kn + p.ks)
            .fold(0.0, f64::max)
    }

    /// The largest damping ratio of any pair's dashpots (0 without dashpots).
    pub fn max_damping_ratio(&self) -> f64 {
        self.entries.iter().flatten().map(|c| c.normal_damping.max(c.shear_damping)).fold(0.0, f64::max)
    }

    /// True when some pair has a normal or shear dashpot.
    pub fn has_dashpots(&self) -> bool {
        self.entries.iter().flatten().any(|c| c.normal_damping > 0.0 || c.shear_damping > 0.0)
    }

    /// The largest normal stiffness over the pairs that group `a` takes part in.
    pub fn max_kn_of(&self, a: GroupId) -> f64 {
        (0..self.n).filter_map(|b| self.entries[a.index() * self.n + b].as_ref()).map(|p| p.kn).fold(0.0, f64::max)
    }

    /// Checks that every pair of the listed groups is set and valid.
    pub fn validate(&self, names: &[String]) -> Result<()> {
        for a in 0..self.n {
            for b in a..self.n {
                let field = format!("pairs[{}, {}]", names[a], names[b]);
                match &self.entries[a * self.n + b] {
                    Some(p) => p.validate(&field)?,
                    None => {
                        return Err(Error::invalid(field, "missing", "every pair of groups needs contact parameters"))
                    }
                }
            }
        }
        Ok(())
    }
}
