//! The wall servo against analytic results: a disk driven at a constant speed into a
//! servo-controlled wall. A proportional servo must retreat at the disk's speed, so it
//! settles with the stress error `v / G` (`G = alpha L / (k dt)`); an integral term removes
//! that lag; a stiffness given per length of wall replaces `kn Nc` in the gain.

mod common;

use common::engines;
use soilbag::model::{Fixity, Servo, Span, TimeStep, Wall, WallControl};
use soilbag::scenes::{soil_model, SOIL, WALL};
use soilbag::{vec2, EngineKind};

const KN: f64 = 1e8;
const R: f64 = 1e-3;
const SPAN: f64 = 0.01;
const DT: f64 = 1e-6;
const SPEED: f64 = 0.01;
const TARGET: f64 = 1e4;
const ALPHA: f64 = 0.5;

/// The wall's stress after `steps` steps with servo `servo`.
fn settled_stress(kind: EngineKind, servo: Servo, steps: u64) -> f64 {
    let mut m = soil_model(KN, KN, 0.0, 2160.0);
    // The disk starts pressed on the wall at the target stress and is driven into it.
    let overlap = TARGET * SPAN / KN;
    let d = m.add_disk(vec2(0.0, 0.0), R, SOIL);
    m.particles.vel[d] = vec2(SPEED, 0.0);
    m.particles.fixity[d] = Fixity { x: true, y: true, rotation: true };
    let x = R - overlap;
    let mut wall = Wall::new("right", vec2(x, -0.05), vec2(x, 0.05), vec2(-1.0, 0.0), WALL);
    wall.span = Span::Fixed(SPAN);
    wall.control = WallControl::Servo(servo);
    m.add_wall(wall);
    m.settings.time_step = TimeStep::Fixed(DT);
    m.settings.local_damping = 0.0;
    let mut e = kind.build(&m).unwrap();
    e.run(steps).unwrap();
    e.world().wall_stress(0)
}

#[test]
fn a_proportional_servo_lags_by_v_over_g() {
    for kind in engines() {
        let s = Servo::new(TARGET, ALPHA, 1.0);
        // One contact: k = kn, and the error shrinks by (1 - alpha) a step.
        let lag = SPEED * KN * DT / (ALPHA * SPAN);
        let stress = settled_stress(kind, s, 200);
        assert!((stress - TARGET - lag).abs() < 1e-6 * TARGET, "{kind:?}: {stress} Pa, expected {}", TARGET + lag);
        // A stiffness per length twice the contact's halves the gain: twice the lag.
        let mut stiff = s;
        stiff.stiffness_per_length = Some(2.0 * KN / SPAN);
        let stress = settled_stress(kind, stiff, 400);
        assert!((stress - TARGET - 2.0 * lag).abs() < 1e-6 * TARGET, "{kind:?}: {stress} Pa with k = 2 kn");
    }
}

#[test]
fn an_integral_term_removes_the_lag() {
    for kind in engines() {
        let mut s = Servo::new(TARGET, ALPHA, 1.0);
        s.integral_time = Some(200.0 * DT);
        let stress = settled_stress(kind, s, 20_000);
        assert!((stress - TARGET).abs() < 1e-6 * TARGET, "{kind:?}: {stress} Pa, target {TARGET}");
    }
}

#[test]
fn a_carried_servo_slides_along_itself_and_holds_its_stress_as_before() {
    for kind in engines() {
        let s = Servo::new(TARGET, ALPHA, 1.0);
        let mut carried = s;
        carried.carry_velocity = vec2(0.0, 0.02);
        // The contact is frictionless: sliding along the wall changes nothing in its normal.
        let (plain, moved) = (settled_stress(kind, s, 200), settled_stress(kind, carried, 200));
        assert_eq!(plain, moved, "{kind:?}");
        let mut m = soil_model(KN, KN, 0.0, 2160.0);
        let mut wall = Wall::new("plate", vec2(0.0, -0.05), vec2(0.0, 0.05), vec2(-1.0, 0.0), WALL);
        wall.control = WallControl::Servo(carried);
        m.add_wall(wall);
        m.add_disk(vec2(-0.5, 0.0), R, SOIL);
        m.settings.time_step = TimeStep::Fixed(DT);
        let mut e = kind.build(&m).unwrap();
        e.run(1000).unwrap();
        // No contact: the servo closes in at its top speed while it is carried.
        let w = &e.world().walls[0];
        assert!((w.a.y - (-0.05 + 0.02 * 1000.0 * DT)).abs() < 1e-12, "{kind:?}: {:?}", w.a);
        assert!((w.a.x + 1.0 * 1000.0 * DT).abs() < 1e-12, "{kind:?}: {:?}", w.a);
    }
}
