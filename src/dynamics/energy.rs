//! The energy budget of a run (docs/MODEL.md §3.6): what the walls and the external loads put
//! in, what the disks hold as motion and in their springs, and what slip, dashpots, local
//! damping and breaking bonds took out. The force layer and the pass over the disks add
//! each step's dissipation in a fixed order of blocks ([`BLOCK`] interactions or disks each,
//! summed within a block, then block after block), so the totals have the same bits on
//! either engine and on any number of threads.

use serde::{Deserialize, Serialize};

/// Interactions or disks per block of the energy sums, and per piece of the parallel step.
pub(crate) const BLOCK: usize = 2048;

/// The energy exchanged since the world was made (J per metre of thickness), cumulative.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    /// Work the walls did on the disks (their contact forces times their displacement).
    pub wall_work: f64,
    /// Work of the external forces and of the reactions at prescribed velocities.
    pub external_work: f64,
    /// Dissipated by Coulomb slip, with the shear energy a contact held when it opened.
    pub slip: f64,
    /// Dissipated by the contact and bond dashpots.
    pub dashpot: f64,
    /// Dissipated by local damping.
    pub damping: f64,
    /// Held by bonds when they broke.
    pub broken: f64,
}

/// The ledger with what the disks hold at one moment: the terms of the balance.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyBudget {
    /// The cumulative terms.
    #[serde(flatten)]
    pub ledger: EnergyLedger,
    /// Kinetic energy of the disks (with the half-step velocities).
    pub kinetic: f64,
    /// Elastic energy in the contacts' and intact bonds' springs.
    pub elastic: f64,
}

impl EnergyBudget {
    /// What went in: the walls' and the external work.
    pub fn input(&self) -> f64 {
        self.ledger.wall_work + self.ledger.external_work
    }

    /// What was taken out: slip, dashpots, damping and broken bonds.
    pub fn dissipated(&self) -> f64 {
        let l = &self.ledger;
        l.slip + l.dashpot + l.damping + l.broken
    }

    /// The change of every term from `start` to `self`.
    pub fn since(&self, start: &EnergyBudget) -> EnergyBudget {
        let (a, b) = (&self.ledger, &start.ledger);
        EnergyBudget {
            ledger: EnergyLedger {
                wall_work: a.wall_work - b.wall_work,
                external_work: a.external_work - b.external_work,
                slip: a.slip - b.slip,
                dashpot: a.dashpot - b.dashpot,
                damping: a.damping - b.damping,
                broken: a.broken - b.broken,
            },
            kinetic: self.kinetic - start.kinetic,
            elastic: self.elastic - start.elastic,
        }
    }

    /// For a change (`since`): what the balance misses, input less what is held and taken
    /// out, as a fraction of the input (0 when nothing went in).
    pub fn balance_error(&self) -> f64 {
        let input = self.input();
        if input == 0.0 {
            return 0.0;
        }
        (input - self.kinetic - self.elastic - self.dissipated()) / input.abs()
    }
}

/// A running sum in blocks: add each item's share with [`BlockSum::add`], close each block
/// with [`BlockSum::close`] (its sum joins the total), read the total with
/// [`BlockSum::total`].
#[derive(Copy, Clone, Debug)]
pub(crate) struct BlockSum<const K: usize> {
    block: [f64; K],
    total: [f64; K],
}

impl<const K: usize> Default for BlockSum<K> {
    fn default() -> Self {
        BlockSum { block: [0.0; K], total: [0.0; K] }
    }
}

impl<const K: usize> BlockSum<K> {
    /// Adds `x` to the open block.
    #[inline(always)]
    pub fn add(&mut self, x: [f64; K]) {
        for (b, x) in self.block.iter_mut().zip(x) {
            *b += x;
        }
    }

    /// Closes the open block.
    #[inline(always)]
    pub fn close(&mut self) {
        for (t, b) in self.total.iter_mut().zip(&mut self.block) {
            *t += *b;
            *b = 0.0;
        }
    }

    /// The sum of the closed blocks.
    pub fn total(&self) -> [f64; K] {
        self.total
    }
}

/// A budget's change as the flat columns of a records CSV (J per metre of thickness, and the
/// balance error as a fraction of the work put in), named with their units.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyColumns {
    /// [`EnergyLedger::wall_work`].
    pub energy_wall_work_j_per_m: f64,
    /// [`EnergyLedger::external_work`].
    pub energy_external_work_j_per_m: f64,
    /// [`EnergyBudget::kinetic`].
    pub energy_kinetic_j_per_m: f64,
    /// [`EnergyBudget::elastic`].
    pub energy_elastic_j_per_m: f64,
    /// [`EnergyLedger::slip`].
    pub energy_slip_j_per_m: f64,
    /// [`EnergyLedger::dashpot`].
    pub energy_dashpot_j_per_m: f64,
    /// [`EnergyLedger::damping`].
    pub energy_damping_j_per_m: f64,
    /// [`EnergyLedger::broken`].
    pub energy_broken_j_per_m: f64,
    /// [`EnergyBudget::balance_error`].
    pub energy_balance_error: f64,
}

impl From<&EnergyBudget> for EnergyColumns {
    fn from(b: &EnergyBudget) -> Self {
        let l = &b.ledger;
        EnergyColumns {
            energy_wall_work_j_per_m: l.wall_work,
            energy_external_work_j_per_m: l.external_work,
            energy_kinetic_j_per_m: b.kinetic,
            energy_elastic_j_per_m: b.elastic,
            energy_slip_j_per_m: l.slip,
            energy_dashpot_j_per_m: l.dashpot,
            energy_damping_j_per_m: l.damping,
            energy_broken_j_per_m: l.broken,
            energy_balance_error: b.balance_error(),
        }
    }
}

impl EnergyColumns {
    /// The share of the walls' work that the numerical damping took: local damping and
    /// dashpots, which the model has for stability, not as physics (slip is the physics).
    pub fn damping_share(&self) -> f64 {
        if self.energy_wall_work_j_per_m > 0.0 {
            (self.energy_damping_j_per_m + self.energy_dashpot_j_per_m) / self.energy_wall_work_j_per_m
        } else {
            0.0
        }
    }
}

/// The balance's largest error over a run's records (`EnergyColumns` since its start), each
/// record's residual (input less what is held and taken out) over the work put in by then,
/// that work taken as at least a hundredth of the run's last: the first records, with hardly
/// any work in, would otherwise weigh a rounding as a failure.
pub fn largest_balance_error(records: &[EnergyColumns]) -> f64 {
    let input = |c: &EnergyColumns| c.energy_wall_work_j_per_m + c.energy_external_work_j_per_m;
    let floor = 0.01 * records.last().map(|c| input(c).abs()).unwrap_or(0.0);
    records
        .iter()
        .map(|c| {
            let scale = input(c).abs().max(floor);
            if scale > 0.0 {
                (c.energy_balance_error * input(c).abs() / scale).abs()
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}
