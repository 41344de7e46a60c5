//! Analytic and conservation checks of the contact laws, bonds and integration, run on
//! every engine.

mod common;

use common::{engines, rel};
use soilbag::model::{BondParams, BondSpec, ContactParams, Fixity, TimeStep, Wall};
use soilbag::scenes::{soil_model, SOIL, WALL};
use soilbag::{vec2, Engine, EngineKind, Model};

const R: f64 = 1e-3;
const KN: f64 = 1e8;
const RHO: f64 = 2160.0;

fn disk_mass(r: f64) -> f64 {
    RHO * std::f64::consts::PI * r * r
}

/// Two equal disks approaching head on at `v` each.
fn collision(kind: EngineKind) -> (f64, f64, f64) {
    let mut m = soil_model(KN, KN, 0.0, RHO);
    let v = 0.01;
    let a = m.add_disk(vec2(-R - 1e-6, 0.0), R, SOIL);
    let b = m.add_disk(vec2(R + 1e-6, 0.0), R, SOIL);
    m.particles.vel[a] = vec2(v, 0.0);
    m.particles.vel[b] = vec2(-v, 0.0);
    let m_eff = disk_mass(R) / 2.0;
    let period = std::f64::consts::PI * (m_eff / KN).sqrt();
    let dt = period / 2000.0;
    m.settings.time_step = TimeStep::Fixed(dt);
    let mut e = kind.build(&m).unwrap();
    let (mut steps_in_contact, mut max_steps) = (0u64, 20_000);
    while max_steps > 0 {
        e.step().unwrap();
        let touching = !e.world().contacts.is_empty();
        if touching {
            steps_in_contact += 1;
        } else if steps_in_contact > 0 {
            break;
        }
        max_steps -= 1;
    }
    let duration = steps_in_contact as f64 * dt;
    let rebound = e.world().particles.vel[b].x;
    (duration, period, rebound / -v)
}

#[test]
fn head_on_collision_lasts_half_a_period_and_rebounds_elastically() {
    for kind in engines() {
        let (duration, period, ratio) = collision(kind);
        assert!(rel(duration, period) < 0.01, "{kind:?}: contact lasted {duration:e} s, expected {period:e} s");
        assert!((ratio + 1.0).abs() < 1e-3, "{kind:?}: rebound/approach = {ratio}");
    }
}

/// The upper disk is moved sideways at a prescribed speed over a fixed lower disk, with a
/// prescribed overlap: the shear force grows at ks * speed and then slides at mu * fn.
#[test]
fn tangential_push_grows_with_ks_then_slides_at_coulomb() {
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
        let fn_expected = KN * overlap;
        let mut slid = false;
        for k in 0..400u64 {
            e.step().unwrap();
            let w = e.world();
            let fs = w.contacts.fs[0];
            let fn_ = w.contacts.fn_[0];
            // Sliding sideways by u changes the overlap by u^2 / 4R (< 1e-3 of it here).
            assert!(rel(fn_, fn_expected) < 1e-3, "{kind:?}: fn = {fn_}");
            // Velocities are at half steps: the initial one is v(-dt/2), so the force of step
            // k has seen k + 1 increments of speed * dt.
            let elastic = ks * speed * (k + 1) as f64 * dt;
            // The shear force on the moving disk opposes its motion.
            assert!(w.force[up].x < 0.0, "{kind:?}: shear force does not resist the push");
            if elastic < mu * fn_ * 0.999 {
                assert!(rel(fs.abs(), elastic) < 1e-3, "{kind:?}: step {k} fs = {fs}, ks*u = {elastic}");
            } else if elastic > mu * fn_ * 1.001 {
                slid = true;
                assert!(rel(fs.abs(), mu * fn_) < 1e-12, "{kind:?}: sliding fs = {fs}, mu fn = {}", mu * fn_);
            }
        }
        assert!(slid, "{kind:?}: never reached sliding");
    }
}

/// A disk spinning on a wall with a fixed centre: the torque is the shear force times the
/// lever arm, and while sliding it decelerates at mu fn a / I until it stops.
#[test]
fn spinning_disk_on_wall_gets_the_torque_of_its_shear_force() {
    for kind in engines() {
        let (mu, overlap, omega0) = (0.2, 1e-9, 5.0);
        let mut m = soil_model(KN, KN, mu, RHO);
        m.pairs.set(SOIL, WALL, ContactParams::linear(KN, KN, mu));
        m.add_wall(Wall::new("floor", vec2(-0.01, 0.0), vec2(0.01, 0.0), vec2(0.0, 1.0), WALL));
        let i = m.add_disk(vec2(0.0, R - overlap), R, SOIL);
        m.particles.fixity[i] = Fixity { x: true, y: true, rotation: false };
        m.particles.omega[i] = omega0;
        let mut e = kind.build(&m).unwrap();
        let dt = e.world().dt();
        let inertia = e.world().particles.inertia[i];
        let lever = R - 0.5 * overlap;
        let fn_ = KN * overlap;
        let stop_time = inertia * omega0 / (lever * mu * fn_);
        let mut t_stop = None;
        for _ in 0..((3.0 * stop_time / dt) as usize) {
            let w_before = e.world().particles.omega[i];
            e.step().unwrap();
            let w = e.world();
            let fs = w.wall_contacts.fs[0];
            let torque = w.torque[i];
            assert!(
                (torque - (-lever * fs)).abs() <= 1e-12 * lever * fn_,
                "{kind:?}: torque {torque} vs -a fs {}",
                -lever * fs
            );
            let dw = w.particles.omega[i] - w_before;
            assert!(
                (dw - torque / inertia * dt).abs() < 1e-9 * omega0,
                "{kind:?}: spin change does not follow the torque"
            );
            if t_stop.is_none() && w.particles.omega[i] <= 0.0 {
                t_stop = Some(w.time);
            }
        }
        let t_stop = t_stop.expect("disk never stopped");
        assert!(rel(t_stop, stop_time) < 0.02, "{kind:?}: stopped at {t_stop:e} s, expected {stop_time:e} s");
    }
}

fn bonded_pair(kind: EngineKind, along: bool) -> (Box<dyn Engine>, BondParams, f64) {
    let r = 1e-4;
    let params = BondParams::new(1e7, 1e7, 400.0, 400.0);
    let mut m = soil_model(1e7, 1e7, 0.0, RHO);
    let a = m.add_disk(vec2(0.0, 0.0), r, SOIL);
    let b = m.add_disk(vec2(r, 0.0), r, SOIL);
    m.bonds.push(BondSpec { i: a, j: b, params });
    let speed = 1e-3;
    m.particles.fixity[a] = Fixity::FIXED;
    m.particles.fixity[b] = Fixity::FIXED;
    m.particles.vel[a] = if along { vec2(-speed, 0.0) } else { vec2(0.0, -speed) };
    m.particles.vel[b] = if along { vec2(speed, 0.0) } else { vec2(0.0, speed) };
    (kind.build(&m).unwrap(), params, 2.0 * speed)
}

#[test]
fn bond_breaks_in_tension_in_the_first_step_above_strength() {
    for kind in engines() {
        let (mut e, p, rate) = bonded_pair(kind, true);
        let dt = e.world().dt();
        // The force of step k sees the stretch rate * k * dt.
        let first = (0u64..).find(|&k| p.kn * rate * k as f64 * dt > p.tensile_strength).unwrap();
        for k in 0..first {
            e.step().unwrap();
            let w = e.world();
            assert!(!w.bonds.broken[0], "{kind:?}: broke early at step {k}");
            assert!(rel(w.bonds.tension(0), p.kn * rate * k as f64 * dt) < 1e-6 || k == 0);
        }
        e.step().unwrap();
        let w = e.world();
        assert!(w.bonds.broken[0], "{kind:?}: did not break at step {first}");
        let brk = w.bonds.breaks[0];
        assert_eq!(brk.step, first);
        assert_eq!(brk.cause, soilbag::contact::BreakCause::Tension);
        assert!(
            -brk.normal_force > p.tensile_strength && -brk.normal_force < p.tensile_strength + p.kn * rate * dt * 1.001
        );
        for _ in 0..50 {
            e.step().unwrap();
            let w = e.world();
            assert_eq!(w.bonds.tension(0), 0.0);
            assert_eq!(w.force[0], vec2(0.0, 0.0), "{kind:?}: a broken bond still pulls");
        }
    }
}

fn shear_break(kind: EngineKind) {
    {
        let (mut e, p, rate) = bonded_pair(kind, false);
        let dt = e.world().dt();
        let mut prev_fs = 0.0_f64;
        for k in 0..100_000u64 {
            e.step().unwrap();
            let w = e.world();
            if w.bonds.broken[0] {
                let brk = w.bonds.breaks[0];
                assert_eq!(brk.cause, soilbag::contact::BreakCause::Shear, "{kind:?}");
                assert!(brk.shear_force.abs() > p.shear_strength);
                assert!(prev_fs.abs() <= p.shear_strength, "{kind:?}: the step before carried {prev_fs}");
                // The bond turns as the disk slides past: the tangential displacement is
                // d0 asinh(s / d0) for a sideways offset s.
                let d0 = 1e-4;
                let slip = rate * (k + 1) as f64 * dt;
                let expected = p.ks * d0 * (slip / d0).asinh();
                assert!(
                    rel(brk.shear_force.abs(), expected) < 0.01,
                    "{kind:?}: broke at {} N, ks d0 asinh(s/d0) = {expected}",
                    brk.shear_force
                );
                return;
            }
            prev_fs = w.bonds.fs[0];
        }
        panic!("{kind:?}: the bond never broke in shear");
    }
}

#[test]
fn bond_breaks_in_shear_in_the_first_step_above_strength() {
    for kind in engines() {
        shear_break(kind);
    }
}

#[test]
fn overlapping_bonded_chain_stays_at_rest() {
    for kind in engines() {
        let r = 1e-4;
        let params = BondParams::new(1e7, 1e7, 400.0, 400.0);
        let mut m = soil_model(1e7, 1e7, 0.0, RHO);
        for k in 0..60 {
            m.add_disk(vec2(k as f64 * r, 0.0), r, SOIL);
        }
        for k in 0..59 {
            m.bonds.push(BondSpec { i: k, j: k + 1, params });
        }
        let start = m.particles.pos.clone();
        let mut e = kind.build(&m).unwrap();
        e.run(2000).unwrap();
        let w = e.world();
        // Disks two apart touch exactly, up to the rounding of their positions (~1e-20 m).
        for (k, (a, b)) in w.particles.pos.iter().zip(&start).enumerate() {
            assert!((a - b).norm() < 1e-12 * r, "{kind:?}: disk {k} moved by {:e} m", (a - b).norm());
        }
        assert!(w.bonds.fn_.iter().all(|f| f.abs() < 1e-9), "{kind:?}: bond forces away from zero");
        assert_eq!(w.bonds.intact(), 59);
    }
}

/// 200 frictionless disks, slightly overlapping, with random velocities, no walls.
fn free_packing() -> Model {
    let mut m = soil_model(KN, KN, 0.0, RHO);
    let mut rng = soilbag::rng::Rng::new(11);
    for row in 0..10 {
        for col in 0..20 {
            let r = rng.range(0.8e-3, 1.2e-3);
            let i = m.add_disk(vec2(col as f64 * 2.1e-3, row as f64 * 2.1e-3), r, SOIL);
            m.particles.vel[i] = vec2(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05));
        }
    }
    m
}

#[test]
fn frictionless_packing_conserves_energy_and_momentum() {
    for kind in engines() {
        let mut m = free_packing();
        let mut e0 = kind.build(&m).unwrap();
        let dt = e0.world().dt() * 0.25;
        m.settings.time_step = TimeStep::Fixed(dt);
        drop(e0.step());
        let mut e = kind.build(&m).unwrap();
        let p0 = e.world().momentum();
        // Energy with the velocity at t taken as the mean of the two half steps.
        let energy = |e: &dyn Engine, v_prev: &[soilbag::Vec2]| -> f64 {
            let w = e.world();
            let p = &w.particles;
            let ke: f64 = (0..p.len()).map(|i| 0.5 * p.mass[i] * (0.5 * (p.vel[i] + v_prev[i])).norm_squared()).sum();
            ke + w.elastic_energy()
        };
        let mut series = Vec::new();
        for _ in 0..10_000 {
            let v_prev = e.world().particles.vel.clone();
            e.step().unwrap();
            series.push(energy(e.as_ref(), &v_prev));
        }
        let head: f64 = series[..1000].iter().sum::<f64>() / 1000.0;
        let tail: f64 = series[9000..].iter().sum::<f64>() / 1000.0;
        let drift = (tail - head).abs() / head;
        assert!(drift < 1e-4, "{kind:?}: energy drift {drift:e}");
        let p1 = e.world().momentum();
        let scale = e.world().particles.mass.iter().sum::<f64>() * 0.05;
        assert!((p1 - p0).norm() < 1e-12 * scale, "{kind:?}: momentum changed by {:e}", (p1 - p0).norm());
        assert!(!e.world().contacts.is_empty() || e.world().step > 0);
    }
}

#[test]
fn same_input_gives_bitwise_identical_runs() {
    for kind in engines() {
        let (m, _) = soilbag::scenes::dense_box(300, 5).unwrap();
        let run = || {
            let mut mm = m.clone();
            mm.walls[1].control = soilbag::model::WallControl::Velocity(vec2(0.0, -0.05));
            let mut e = kind.build(&mm).unwrap();
            e.run(500).unwrap();
            let w = e.world();
            (w.particles.pos.clone(), w.particles.omega.clone(), w.wall_loads.clone())
        };
        let (a, b) = (run(), run());
        assert!(a.0.iter().zip(&b.0).all(|(x, y)| x.x.to_bits() == y.x.to_bits() && x.y.to_bits() == y.y.to_bits()));
        assert!(a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(a.2, b.2);
    }
}

#[test]
fn local_damping_brings_a_loaded_packing_to_rest() {
    for kind in engines() {
        let mut m = free_packing();
        m.particles.vel.iter_mut().for_each(|v| *v = vec2(0.0, 0.0));
        m.add_box_walls(-1.3e-3, 41.3e-3, -1.3e-3, 25e-3, 1e-3, WALL).unwrap();
        m.settings.local_damping = 0.7;
        // Load it: every disk pushed down, as by a body force.
        for f in m.particles.external_force.iter_mut() {
            *f = vec2(0.0, -1.0);
        }
        let mut e = kind.build(&m).unwrap();
        e.run(2000).unwrap();
        let ke_early = e.world().kinetic_energy();
        // Frictionless disks rearrange for a while before they jam (about 0.45 s here).
        let steps = (0.6 / e.world().dt()) as u64;
        e.run(steps).unwrap();
        let ke = e.world().kinetic_energy();
        assert!(ke_early > 0.0);
        assert!(ke < 1e-6 * ke_early, "{kind:?}: kinetic energy {ke:e} from {ke_early:e}");
        // At rest, the floor carries the total load.
        let load: f64 = e.world().particles.external_force.iter().map(|f| -f.y).sum();
        let floor = -e.world().wall_loads[0].force.y;
        assert!(
            rel(-floor, load) < 1e-3 || rel(floor.abs(), load) < 1e-3,
            "{kind:?}: floor carries {floor}, load {load}"
        );
    }
}
