//! The two engines run the same scenes and must agree: positions after 500 steps of a small
//! mixed scene, and the wall-stress curves of a short biaxial-style compression.

use soilbag::model::Fixity;
use soilbag::scenes::{biaxial_box, mixed_scene};
use soilbag::{vec2, Engine, EngineKind, Model, Vec2};

fn build(kind: EngineKind, m: &Model) -> Box<dyn Engine> {
    kind.build(m).unwrap()
}

fn max_position_difference(a: &dyn Engine, b: &dyn Engine) -> f64 {
    let (pa, pb) = (&a.world().particles.pos, &b.world().particles.pos);
    pa.iter().zip(pb).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

#[test]
fn small_mixed_scene_positions_agree_after_500_steps() {
    let m = mixed_scene(3).unwrap();
    let mut reference = build(EngineKind::Reference, &m);
    let mut rapier = build(EngineKind::Rapier, &m);
    let (mut contacts, mut wall_contacts) = (0, 0);
    for _ in 0..500 {
        reference.step().unwrap();
        rapier.step().unwrap();
        contacts += reference.world().contacts.len();
        wall_contacts += reference.world().wall_contacts.len();
    }
    let diff = max_position_difference(reference.as_ref(), rapier.as_ref());
    let (wr, wp) = (reference.world(), rapier.world());
    let omega_diff = wr.particles.omega.iter().zip(&wp.particles.omega).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let bond_diff = wr.bonds.fn_.iter().zip(&wp.bonds.fn_).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!(
        "mixed scene, 500 steps (dt = {:.3e} s): max position difference {diff:e} m, max spin difference {omega_diff:e} \
         rad/s, max bond normal-force difference {bond_diff:e} N/m; contact-steps {contacts}, wall contact-steps {wall_contacts}",
        wr.dt()
    );
    // The scene must exercise contacts, wall contacts and bonds, or the agreement says little.
    assert!(contacts > 0 && wall_contacts > 0, "no contacts: {contacts}, wall contacts: {wall_contacts}");
    assert!(wr.bonds.fn_.iter().any(|f| f.abs() > 0.0), "the chain carries no force");
    assert!(diff < 1e-9, "positions differ by {diff:e} m");
}

#[test]
fn biaxial_compression_wall_stresses_agree_within_two_percent() {
    let m = biaxial_box(20, 15, 7, 0.1, 2e5, false).unwrap();
    let mut engines = [build(EngineKind::Reference, &m), build(EngineKind::Rapier, &m)];
    let every = 50;
    let records = 80;
    let mut curves = [Vec::new(), Vec::new()];
    for _ in 0..records {
        for (e, curve) in engines.iter_mut().zip(&mut curves) {
            e.run(every).unwrap();
            let w = e.world();
            curve.push((0..4).map(|k| w.wall_stress(k)).collect::<Vec<f64>>());
        }
    }
    let dt = engines[0].world().dt();
    let mut worst = 0.0_f64;
    for k in 0..4 {
        let max = curves[0].iter().map(|s| s[k].abs()).fold(0.0, f64::max);
        println!("wall {k}: max stress {max:e} Pa, final {:e} Pa", curves[0].last().unwrap()[k]);
        assert!(max > 0.0, "wall {k} never carried a load");
        for (r, (a, b)) in curves[0].iter().zip(&curves[1]).enumerate() {
            let d = (a[k] - b[k]).abs() / max;
            worst = worst.max(d);
            assert!(d <= 0.02, "wall {k}, record {r}: stress {:e} Pa vs {:e} Pa (max {max:e})", a[k], b[k]);
        }
    }
    let top = curves[0].last().unwrap()[1];
    println!(
        "biaxial, 300 disks, {} steps (dt = {dt:.3e} s, top wall moved {:.3e} m): final top stress {top:.4e} Pa, \
         max wall-stress difference {worst:e} of each wall's max stress; max position difference {:e} m",
        every * records,
        0.1 * dt * (every * records) as f64,
        max_position_difference(engines[0].as_ref(), engines[1].as_ref())
    );
}

/// A disk fast enough to cover more than the skin per step (relative to a disk at rest)
/// still hits it on the same step as in the reference engine: the Rapier engine runs
/// Rapier's detection again whenever a disk has moved half the skin, here every step. The
/// skin is made small so that the collision stays gentle.
#[test]
fn a_disk_faster_than_the_skin_still_collides() {
    use soilbag::scenes::{soil_model, SOIL};
    use soilbag::{RapierEngine, ReferenceEngine};
    let r = 1e-3;
    let mut m = soil_model(1e8, 1e8, 0.0, 2160.0);
    let a = m.add_disk(vec2(0.0, 0.0), r, SOIL);
    m.add_disk(vec2(0.02, 0.0), r, SOIL);
    m.settings.skin = Some(0.02 * r);
    let dt = ReferenceEngine::new(&m).unwrap().world().dt();
    // 0.05 r per step: more than the skin of both engines.
    m.particles.vel[a] = vec2(0.05 * r / dt, 0.0);
    let mut reference = ReferenceEngine::new(&m).unwrap();
    let mut rapier = RapierEngine::new(&m).unwrap();
    let mut touched = 0;
    for _ in 0..600 {
        reference.step().unwrap();
        rapier.step().unwrap();
        touched += reference.world().contacts.len();
        assert_eq!(reference.world().contacts.len(), rapier.world().contacts.len());
    }
    assert!(touched > 0, "the disks never touched");
    assert!(rapier.detections() >= 600);
    assert!(reference.world().particles.vel[1].x > 0.0, "the struck disk did not move");
    let diff = max_position_difference(&reference, &rapier);
    assert!(diff < 1e-9, "positions differ by {diff:e} m");
}

/// Disks grown and pushed through `world_mut` (as the specimen packing does) are seen by the
/// Rapier engine too.
#[test]
fn changes_through_world_mut_reach_both_engines() {
    let m = mixed_scene(5).unwrap();
    let mut engines = [build(EngineKind::Reference, &m), build(EngineKind::Rapier, &m)];
    for e in engines.iter_mut() {
        e.run(100).unwrap();
        let w = e.world_mut();
        for k in 0..20 {
            w.particles.radius[k] *= 1.05;
            w.particles.vel[k].y += 0.1;
        }
        e.run(300).unwrap();
    }
    let diff = max_position_difference(engines[0].as_ref(), engines[1].as_ref());
    assert!(diff < 1e-9, "positions differ by {diff:e} m");
}

/// Local damping acts on the free degrees of freedom only: a prescribed one keeps its
/// reaction undamped and its velocity. One step of a scene with external forces and two
/// partly fixed disks, damped and undamped from the same state, on both engines (each adds
/// the damping in its own pass over the disks), which must give the same bits.
#[test]
fn damping_spares_prescribed_degrees_of_freedom_alike_on_both_engines() {
    let mut m = mixed_scene(3).unwrap();
    m.particles.external_force.iter_mut().for_each(|f| *f = vec2(1e-3, -1e-3));
    let (sx, sy) = (0, 1);
    m.particles.fixity[sx] = Fixity { x: true, y: false, rotation: false };
    m.particles.fixity[sy] = Fixity { x: false, y: true, rotation: true };
    assert!(m.particles.vel[sx].x != 0.0 && m.particles.vel[sy].y != 0.0, "damping would not show");
    let step = |kind: EngineKind, alpha: f64| {
        let mut m = m.clone();
        m.settings.local_damping = alpha;
        let mut e = build(kind, &m);
        e.step().unwrap();
        let w = e.world();
        (w.force.clone(), w.torque.clone(), w.particles.vel.clone(), w.particles.omega.clone())
    };
    let bits = |v: &[Vec2]| v.iter().map(|x| (x.x.to_bits(), x.y.to_bits())).collect::<Vec<_>>();
    let runs = [EngineKind::Reference, EngineKind::Rapier].map(|k| (step(k, 0.7), step(k, 0.0)));
    for (a, b) in [(&runs[0].0, &runs[1].0), (&runs[0].1, &runs[1].1)] {
        assert_eq!(bits(&a.0), bits(&b.0), "forces differ between the engines");
        assert_eq!(bits(&a.2), bits(&b.2), "velocities differ between the engines");
        assert!(a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits()), "torques differ");
        assert!(a.3.iter().zip(&b.3).all(|(x, y)| x.to_bits() == y.to_bits()), "spins differ");
    }
    for (damped, undamped) in &runs {
        // The prescribed components: the reaction, undamped; the velocity as prescribed.
        assert_eq!(damped.0[sx].x, undamped.0[sx].x);
        assert_eq!(damped.0[sy].y, undamped.0[sy].y);
        assert_eq!(damped.1[sy], undamped.1[sy]);
        assert_eq!(damped.2[sx].x, m.particles.vel[sx].x);
        assert_eq!(damped.2[sy].y, m.particles.vel[sy].y);
        assert_eq!(damped.3[sy], m.particles.omega[sy]);
        // The free ones are damped.
        assert_ne!(damped.0[sx].y, undamped.0[sx].y);
        assert_ne!(damped.0[sy].x, undamped.0[sy].x);
    }
}

/// The Rapier engine moves its bodies with Rapier's integrators rather than its pipeline;
/// that is the step the pipeline takes for bodies with no contacts or joints (one substep,
/// no gravity, no damping) only as long as Rapier keeps it so. Bodies of a range of masses,
/// spins and loads, stepped 200 times both ways, must keep the same bits.
#[test]
fn rapier_integrators_step_bodies_as_its_pipeline_does() {
    use rapier2d_f64::dynamics::RigidBodyForces;
    use rapier2d_f64::math::Vector;
    use rapier2d_f64::prelude::*;

    let dt = 1.7e-6;
    let mut piped = RigidBodySet::new();
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut loads = Vec::new();
    for _ in 0..50 {
        let (m, r) = (1e-3 + next().abs() * 1e-2, 1e-3 + next().abs() * 2e-3);
        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::new(next(), next()))
            .linvel(Vector::new(next(), next()))
            .angvel(100.0 * next())
            .additional_mass_properties(MassProperties::new(Vector::ZERO, m, 0.5 * m * r * r))
            .can_sleep(false)
            .ccd_enabled(false)
            .allow_fast_rotation(true)
            .build();
        piped.insert(rb);
        loads.push((Vector::new(next(), next()), 1e-3 * next()));
    }
    let params = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 1,
        num_internal_stabilization_iterations: 0,
        max_ccd_substeps: 0,
        normalized_max_linear_velocity: f64::MAX,
        length_unit: 1e-3,
        ..IntegrationParameters::default()
    };
    let (mut pipeline, mut islands, mut broad, mut narrow) =
        (PhysicsPipeline::new(), IslandManager::new(), BroadPhaseBvh::new(), NarrowPhase::new());
    let (mut colliders, mut joints, mut multibodies, mut soft, mut ccd) =
        (ColliderSet::new(), ImpulseJointSet::new(), MultibodyJointSet::new(), SoftBodySet::new(), CCDSolver::new());
    let mut stepped = piped.clone();
    for (_, rb) in stepped.iter_mut() {
        rb.recompute_mass_properties_from_colliders(&colliders);
    }
    for _ in 0..200 {
        for ((_, rb), (f, t)) in piped.iter_mut().zip(&loads) {
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(*f, false);
            rb.add_torque(*t, false);
        }
        pipeline.step(
            Vector::ZERO,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut piped,
            &mut colliders,
            &mut joints,
            &mut multibodies,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
        for ((_, rb), (f, t)) in stepped.iter_mut().zip(&loads) {
            let load = RigidBodyForces { force: *f, torque: *t, ..RigidBodyForces::default() };
            let vels = load.integrate(dt, rb.vels(), rb.mass_properties());
            let pose = vels.integrate(dt, rb.position(), &rb.mass_properties().local_mprops.local_com);
            rb.set_vels(vels, false);
            rb.set_position(pose, false);
        }
    }
    for ((_, a), (_, b)) in piped.iter().zip(stepped.iter()) {
        assert_eq!(a.translation(), b.translation(), "positions differ");
        assert_eq!(a.linvel(), b.linvel(), "velocities differ");
        assert_eq!(a.angvel(), b.angvel(), "spins differ");
    }
}
