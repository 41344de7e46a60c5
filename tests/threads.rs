//! The reference engine on several threads gives the one-thread result bit for bit, and so
//! do the Rapier engine (the shared force layer's loops and the two integrations agree) and
//! both engines' steps compiled for the baseline instruction set instead of AVX2.

use soilbag::engine::{Isa, RapierEngine};
use soilbag::scenes::{biaxial_box, dense_box, mixed_scene};
use soilbag::{vec2, Engine, EngineKind, Model, ReferenceEngine, World};

/// Every number of the state that a later step depends on, as bits.
fn fingerprint(w: &World) -> Vec<u64> {
    let p = &w.particles;
    let mut out = Vec::new();
    let push_vec = |v: &[soilbag::Vec2], out: &mut Vec<u64>| {
        for x in v {
            out.push(x.x.to_bits());
            out.push(x.y.to_bits());
        }
    };
    push_vec(&p.pos, &mut out);
    push_vec(&p.vel, &mut out);
    push_vec(&w.force, &mut out);
    let scalars = [&p.omega, &p.rot, &w.torque, &w.contacts.fn_, &w.contacts.fs, &w.bonds.fn_, &w.bonds.fs];
    for s in scalars {
        out.extend(s.iter().map(|x| x.to_bits()));
    }
    out.extend(&w.contacts.keys);
    out.extend(&w.wall_contacts.keys);
    out.extend(w.wall_contacts.fs.iter().map(|x| x.to_bits()));
    for l in &w.wall_loads {
        out.extend([l.force.x.to_bits(), l.force.y.to_bits(), l.contacts as u64, l.kn_sum.to_bits()]);
    }
    for wall in &w.walls {
        out.extend([wall.a.x.to_bits(), wall.a.y.to_bits()]);
    }
    out.push(w.bonds.breaks.len() as u64);
    out.extend(w.bonds.breaks.iter().flat_map(|b| [b.step, b.bond as u64, b.normal_force.to_bits()]));
    let e = &w.energy;
    out.extend([e.wall_work, e.external_work, e.slip, e.dashpot, e.damping, e.broken].map(f64::to_bits));
    out
}

fn run(mut e: Box<dyn Engine>, steps: u64, every: u64) -> Vec<Vec<u64>> {
    let mut prints = Vec::new();
    for _ in 0..steps / every {
        e.run(every).unwrap();
        prints.push(fingerprint(e.world()));
    }
    prints
}

fn check(m: &Model, steps: u64, every: u64) {
    let one = run(Box::new(ReferenceEngine::new(m).unwrap()), steps, every);
    assert!(one.iter().all(|p| !p.is_empty()));
    for threads in [2, 3] {
        let many = run(Box::new(ReferenceEngine::with_threads(m, threads).unwrap()), steps, every);
        for (k, (a, b)) in one.iter().zip(&many).enumerate() {
            assert!(a == b, "{threads} threads differ from one after {} steps", (k as u64 + 1) * every);
        }
    }
    let rapier = run(EngineKind::Rapier.build(m).unwrap(), steps, every);
    for (k, (a, b)) in one.iter().zip(&rapier).enumerate() {
        assert!(a == b, "the Rapier engine differs from the reference after {} steps", (k as u64 + 1) * every);
    }
    if Isa::detect() != Isa::Baseline {
        let mut reference = ReferenceEngine::new(m).unwrap();
        reference.set_isa(Isa::Baseline);
        let mut rapier = RapierEngine::new(m).unwrap();
        rapier.set_isa(Isa::Baseline);
        for (name, e) in [("reference", Box::new(reference) as Box<dyn Engine>), ("Rapier", Box::new(rapier))] {
            let baseline = run(e, steps, every);
            for (k, (a, b)) in one.iter().zip(&baseline).enumerate() {
                let after = (k as u64 + 1) * every;
                assert!(a == b, "the {name} engine on the baseline instruction set differs after {after} steps");
            }
        }
    }
}

#[test]
fn mixed_scene_with_bonds_is_identical_on_every_thread_count() {
    check(&mixed_scene(3).unwrap(), 600, 50);
}

#[test]
fn biaxial_box_with_chain_is_identical_on_every_thread_count() {
    // Damping, servos, a bonded chain and enough interactions for several parallel pieces.
    check(&biaxial_box(40, 30, 7, 0.5, 2e5, true).unwrap(), 400, 100);
}

#[test]
fn dense_box_is_identical_on_every_thread_count() {
    let (mut m, _) = dense_box(12_000, 2).unwrap();
    m.walls[1].control = soilbag::model::WallControl::Velocity(vec2(0.0, -0.5));
    check(&m, 200, 100);
}

#[test]
fn changes_between_steps_are_taken_up_on_every_thread_count() {
    // Radii, velocities and friction changed through `world_mut` mid-run.
    let m = biaxial_box(30, 20, 5, 0.2, 1e5, true).unwrap();
    let drive = |mut e: Box<dyn Engine>| {
        let mut prints = Vec::new();
        for round in 0..4 {
            e.run(60).unwrap();
            let w = e.world_mut();
            for r in w.particles.radius.iter_mut().step_by(7) {
                *r *= 1.001;
            }
            w.particles.vel[round] = vec2(0.01, -0.02);
            let mut c = *w.pairs.get(soilbag::scenes::SOIL, soilbag::scenes::SOIL);
            c.mu = 0.1 * round as f64;
            w.pairs.set(soilbag::scenes::SOIL, soilbag::scenes::SOIL, c);
            prints.push(fingerprint(e.world()));
        }
        prints
    };
    let one = drive(Box::new(ReferenceEngine::new(&m).unwrap()));
    assert_eq!(one, drive(Box::new(ReferenceEngine::with_threads(&m, 2).unwrap())));
    assert_eq!(one, drive(EngineKind::Rapier.build(&m).unwrap()));
}

#[test]
fn a_too_deep_overlap_is_reported_alike_on_every_thread_count() {
    let (mut m, _) = dense_box(6_000, 3).unwrap();
    // Two pairs pushed into each other, in different pieces: the first in key order is reported.
    for k in [4_000, 1_500] {
        let x = m.particles.pos[k + 1];
        m.particles.pos[k] = x + vec2(0.3 * m.particles.radius[k], 0.0);
    }
    let message = |mut e: Box<dyn Engine>| e.run(5).unwrap_err().to_string();
    let one = message(Box::new(ReferenceEngine::new(&m).unwrap()));
    assert!(one.contains("particle 1501") || one.contains("particle 1500"), "{one}");
    for threads in [2, 3] {
        assert_eq!(one, message(Box::new(ReferenceEngine::with_threads(&m, threads).unwrap())));
    }
    assert_eq!(one, message(EngineKind::Rapier.build(&m).unwrap()));
}

#[test]
fn a_disk_too_deep_in_a_wall_is_reported_alike_on_every_thread_count() {
    let (mut m, _) = dense_box(6_000, 3).unwrap();
    // The bottom wall's lowest disk pushed into it, past half its radius.
    let wall = &m.walls[0];
    let y = wall.a.y.max(wall.b.y);
    let k = (0..m.particles.len()).min_by(|&a, &b| m.particles.pos[a].y.total_cmp(&m.particles.pos[b].y)).unwrap();
    m.particles.pos[k].y = y + 0.3 * m.particles.radius[k];
    let message = |mut e: Box<dyn Engine>| e.run(5).unwrap_err().to_string();
    let one = message(Box::new(ReferenceEngine::new(&m).unwrap()));
    assert!(one.contains(&format!("particle {k}")) && one.contains("wall"), "{one}");
    for threads in [2, 3] {
        assert_eq!(one, message(Box::new(ReferenceEngine::with_threads(&m, threads).unwrap())));
    }
    assert_eq!(one, message(EngineKind::Rapier.build(&m).unwrap()));
}

#[test]
fn dashpots_are_identical_on_every_thread_count() {
    // The contact loops have a variant for tables without dashpots; this one has them.
    let mut m = mixed_scene(4).unwrap();
    let mut c = *m.pairs.get(soilbag::scenes::SOIL, soilbag::scenes::SOIL);
    c.normal_damping = 0.3;
    c.shear_damping = 0.2;
    m.pairs.set(soilbag::scenes::SOIL, soilbag::scenes::SOIL, c);
    check(&m, 400, 50);
}

#[test]
fn bond_dashpots_are_identical_on_every_thread_count() {
    // The bond loop has a variant for bonds with dashpots; the mixed scene's chain gets them.
    let mut m = mixed_scene(5).unwrap();
    for b in &mut m.bonds {
        (b.params.normal_damping, b.params.shear_damping) = (0.2, 0.1);
    }
    check(&m, 400, 50);
}

#[test]
fn breaking_chains_are_identical_on_every_thread_count() {
    // Long bonded chains stretched apart, with a jitter that makes their bonds break at
    // different steps, some pressed against a wall: the parallel bond and wall loops (over
    // many chunks) commit in order, so the forces and the break log are the serial ones.
    use soilbag::model::BondParams;
    use soilbag::scenes::{add_bonded_chain, soil_model, SOIL, WALL};
    let mut m = soil_model(1e8, 1e8, 0.3, 2650.0);
    let weak = BondParams::new(1e8, 1e8, 500.0, 1e3);
    let r = 1e-3;
    for c in 0..4 {
        add_bonded_chain(&mut m, vec2(0.01, 0.01 + 0.01 * c as f64), vec2(1.0, 0.0), 800, r, SOIL, weak);
    }
    let mut jitter = 1u64;
    for (k, v) in m.particles.vel.iter_mut().enumerate() {
        jitter = jitter.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let wobble = (jitter >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let x = m.particles.pos[k].x;
        *v = vec2(20.0 * (x - 0.41) + 0.05 * wobble, 0.3 * wobble);
    }
    // The bottom wall touches the lowest chain's disks and pushes them off.
    m.add_box_walls(0.0, 0.83, 0.01 - 0.99 * r, 0.06, 2e-3, WALL).unwrap();
    m.walls[0].control = soilbag::model::WallControl::Velocity(vec2(0.0, 0.05));
    let mut probe = ReferenceEngine::new(&m).unwrap();
    probe.run(2).unwrap();
    let contacts = probe.world().wall_contacts.len();
    assert!(contacts > 300, "{contacts} wall contacts");
    probe.run(298).unwrap();
    let w = probe.world();
    let steps: std::collections::BTreeSet<u64> = w.bonds.breaks.iter().map(|b| b.step).collect();
    assert!(w.bonds.breaks.len() > 100 && steps.len() > 20, "{} breaks at {} steps", w.bonds.breaks.len(), steps.len());
    check(&m, 300, 50);
}
