//! The energy budget (docs/MODEL.md §3.6): analytic dissipation of Coulomb slip and of a
//! bond's dashpot, and the balance of a compressed box closing, on every engine.

mod common;

use common::{engines, rel};
use soilbag::model::{BondParams, BondSpec, Fixity, TimeStep};
use soilbag::scenes::{biaxial_box, soil_model, SOIL};
use soilbag::{vec2, Engine, EngineKind};

const R: f64 = 1e-3;
const KN: f64 = 1e8;
const RHO: f64 = 2160.0;

/// The budget of `e` now.
fn budget(e: &dyn Engine) -> soilbag::dynamics::EnergyBudget {
    e.world().energy_budget()
}

/// A disk dragged over a fixed one at a prescribed speed, at a fixed overlap: once sliding,
/// the slip dissipates mu fn per metre of travel, and the prescription puts in what the
/// springs store and the slip takes.
#[test]
fn coulomb_slip_dissipates_mu_fn_per_metre_of_sliding() {
    for kind in engines() {
        let (ks, mu, overlap, speed) = (5e7, 0.3, 1e-6, 1e-3);
        let mut m = soil_model(KN, ks, mu, RHO);
        let low = m.add_disk(vec2(0.0, 0.0), R, SOIL);
        let up = m.add_disk(vec2(0.0, 2.0 * R - overlap), R, SOIL);
        m.particles.fixity[low] = Fixity::FIXED;
        m.particles.fixity[up] = Fixity::FIXED;
        m.particles.vel[up] = vec2(speed, 0.0);
        let mut e = kind.build(&m).unwrap();
        let dt = e.world().dt();
        let fn_ = KN * overlap;
        // Up to sliding: about (mu fn / ks) / (speed dt) steps.
        let to_slide = (mu * fn_ / ks / (speed * dt)).ceil() as u64;
        e.run(to_slide + 10).unwrap();
        let before = budget(e.as_ref());
        let steps = 500;
        e.run(steps).unwrap();
        let change = budget(e.as_ref()).since(&before);
        let travel = speed * dt * steps as f64;
        // Sliding sideways by u changes the overlap by u^2 / 4R, which the tolerance covers.
        let slip = change.ledger.slip;
        assert!(rel(slip, mu * fn_ * travel) < 2e-3, "{kind:?}: slip {slip:e} J/m, mu fn u = {:e}", mu * fn_ * travel);
        assert!(change.balance_error().abs() < 1e-3, "{kind:?}: balance off by {:e}", change.balance_error());
    }
}

/// A bonded pair set oscillating, with dashpots beside the bond: the oscillation decays and
/// what the pair held ends in the dashpots, as the budget tells. The dashpot's work is
/// counted with the velocities the force loop sees, half a step behind the ones its force
/// acts through: an error of the order of `omega dt`, which halves with the step.
#[test]
fn a_bond_dashpot_takes_the_energy_of_an_oscillation() {
    for kind in engines() {
        let error = |steps_per_radian: f64| {
            let mut m = soil_model(KN, KN, 0.3, RHO);
            let a = m.add_disk(vec2(0.0, 0.0), R, SOIL);
            let b = m.add_disk(vec2(1.5 * R, 0.0), R, SOIL);
            let (kn, ratio) = (1e7, 0.2);
            let params =
                BondParams { normal_damping: ratio, shear_damping: ratio, ..BondParams::new(kn, kn, 1e6, 1e6) };
            m.bonds.push(BondSpec { i: a, j: b, params });
            m.particles.vel[a] = vec2(-0.01, 0.0);
            m.particles.vel[b] = vec2(0.01, 0.0);
            let m_eff = 0.5 * RHO * std::f64::consts::PI * R * R;
            let omega = (kn / m_eff).sqrt();
            m.settings.time_step = TimeStep::Fixed(1.0 / (omega * steps_per_radian));
            let mut e = kind.build(&m).unwrap();
            let start = budget(e.as_ref());
            // Twenty periods of a 0.2-damped oscillator leave nothing to speak of.
            e.run((20.0 * 2.0 * std::f64::consts::PI * steps_per_radian) as u64).unwrap();
            let end = budget(e.as_ref());
            assert!(end.kinetic + end.elastic < 1e-9 * start.kinetic, "{kind:?}: energy left {end:?}");
            rel(end.since(&start).ledger.dashpot, start.kinetic)
        };
        let (coarse, fine) = (error(50.0), error(100.0));
        assert!(fine < 0.005, "{kind:?}: dashpots took {fine:.2e} too much at omega dt = 0.01");
        assert!((coarse / fine - 2.0).abs() < 0.2, "{kind:?}: error {coarse:.2e} then {fine:.2e}: not first order");
    }
}

/// A box of disks compressed by its top wall against servo-held sides, with local damping
/// and a bonded chain: the walls' work is what the disks hold plus what slip and damping took,
/// within 1%.
#[test]
fn the_balance_of_a_compressed_box_closes() {
    for kind in engines() {
        let m = biaxial_box(30, 20, 5, 0.2, 1e5, true).unwrap();
        let mut e: Box<dyn Engine> = kind.build(&m).unwrap();
        e.run(500).unwrap();
        let start = budget(e.as_ref());
        e.run(4000).unwrap();
        let change = budget(e.as_ref()).since(&start);
        let l = change.ledger;
        assert!(change.input() > 0.0 && l.damping > 0.0 && l.slip > 0.0, "{kind:?}: {change:?}");
        let error = change.balance_error();
        assert!(error.abs() < 0.01, "{kind:?}: balance off by {:.3}% of the walls' work: {change:?}", 100.0 * error);
    }
}

#[test]
fn every_engine_keeps_the_same_ledger() {
    let m = biaxial_box(30, 20, 5, 0.2, 1e5, true).unwrap();
    let ledgers: Vec<_> = [EngineKind::Reference, EngineKind::Rapier]
        .into_iter()
        .map(|kind| {
            let mut e = kind.build(&m).unwrap();
            e.run(1500).unwrap();
            e.world().energy
        })
        .collect();
    assert_eq!(ledgers[0], ledgers[1]);
}
