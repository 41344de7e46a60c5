//! The neighbour search against brute force, and every bad-input and instability error.

mod common;

use common::engines;
use soilbag::model::{BondParams, BondSpec, ContactParams, Span, TimeStep, Wall, WallControl};
use soilbag::neighbour::{brute_force_pairs, CellGrid};
use soilbag::rng::Rng;
use soilbag::scenes::{soil_model, SOIL, WALL};
use soilbag::{vec2, Error, Model};

#[test]
fn cell_grid_finds_exactly_the_brute_force_pairs() {
    let mut grid = CellGrid::default();
    let mut out = Vec::new();
    for seed in 0..40u64 {
        let mut rng = Rng::new(seed);
        let n = 50 + (rng.next_u64() % 400) as usize;
        // Polydisperse: radii spread over a factor up to 20 (bag disks beside grains).
        let (rmin, rmax) = (1e-4, rng.range(2e-4, 2e-3));
        let side = rng.range(0.005, 0.05);
        let pos: Vec<_> = (0..n).map(|_| vec2(rng.range(0.0, side), rng.range(-side, 0.0))).collect();
        let radius: Vec<_> = (0..n).map(|_| rng.range(rmin, rmax)).collect();
        for margin in [0.0, 0.25 * rmin, 3.0 * rmax] {
            grid.pairs_within(&pos, &radius, margin, &mut out);
            assert_eq!(out, brute_force_pairs(&pos, &radius, margin), "seed {seed}, margin {margin}");
        }
    }
}

#[test]
fn cell_grid_with_two_sizes_finds_exactly_the_brute_force_pairs() {
    // A closed chain of bag disks among grains ten to twenty times their size, numbered in
    // a shuffled order: the grid then searches with one grid per size.
    let mut grid = CellGrid::default();
    let mut out = Vec::new();
    for seed in 0..12u64 {
        let mut rng = Rng::new(seed);
        let side = 0.03;
        let (mut pos, mut radius) = (Vec::new(), Vec::new());
        for _ in 0..100 + (rng.next_u64() % 200) as usize {
            pos.push(vec2(rng.range(0.0, side), rng.range(0.0, side)));
            radius.push(rng.range(1e-3, 2e-3));
        }
        let nbag = 300 + (rng.next_u64() % 600) as usize;
        for k in 0..nbag {
            let a = std::f64::consts::TAU * k as f64 / nbag as f64;
            let jitter = vec2(rng.range(-5e-5, 5e-5), rng.range(-5e-5, 5e-5));
            pos.push(vec2(0.5 * side, 0.5 * side) + 0.4 * side * vec2(a.cos(), a.sin()) + jitter);
            radius.push(1e-4);
        }
        for k in (1..pos.len()).rev() {
            let m = (rng.next_u64() % (k as u64 + 1)) as usize;
            pos.swap(k, m);
            radius.swap(k, m);
        }
        for margin in [0.0, 5e-5, 1e-3] {
            grid.pairs_within(&pos, &radius, margin, &mut out);
            assert_eq!(out, brute_force_pairs(&pos, &radius, margin), "seed {seed}, margin {margin}");
        }
    }
}

fn two_disks() -> Model {
    let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
    m.add_disk(vec2(0.0, 0.0), 1e-3, SOIL);
    m.add_disk(vec2(2.5e-3, 0.0), 1e-3, SOIL);
    m
}

fn field_of(e: Error) -> String {
    match e {
        Error::InvalidInput { field, .. } => field,
        other => panic!("expected InvalidInput, got {other}"),
    }
}

#[test]
fn bad_input_gets_an_error_naming_the_field() {
    for kind in engines() {
        let build = |m: &Model| kind.build(m).err().map(field_of);
        let mut m = two_disks();
        m.particles.radius[1] = -1.0;
        assert_eq!(build(&m).as_deref(), Some("particles[1].radius"));

        let mut m = two_disks();
        m.particles.mass[0] = 0.0;
        assert_eq!(build(&m).as_deref(), Some("particles[0].mass"));

        let mut m = two_disks();
        m.pairs.set(SOIL, SOIL, ContactParams::linear(0.0, 1e8, 0.2));
        assert_eq!(build(&m).as_deref(), Some("pairs[soil, soil].kn"));

        let mut m = two_disks();
        m.pairs.set(SOIL, WALL, ContactParams::linear(1e8, 1e8, -0.1));
        assert_eq!(build(&m).as_deref(), Some("pairs[soil, wall].mu"));

        let mut m = two_disks();
        m.settings.time_step = TimeStep::Fixed(1.0);
        let err = kind.build(&m).err().unwrap();
        assert!(err.to_string().contains("critical estimate"), "{err}");
        assert_eq!(field_of(err), "settings.time_step");

        let mut m = two_disks();
        let params = BondParams::new(1e7, 1e7, 400.0, 400.0);
        m.bonds.push(BondSpec { i: 0, j: 7, params });
        assert_eq!(build(&m).as_deref(), Some("bonds[0]"));

        let mut m = two_disks();
        m.bonds.push(BondSpec { i: 0, j: 1, params: BondParams { tensile_strength: 0.0, ..params } });
        assert_eq!(build(&m).as_deref(), Some("bonds[0].params.tensile_strength"));

        let mut m = two_disks();
        assert_eq!(m.add_box_walls(0.0, -1.0, 0.0, 1.0, 0.0, WALL).err().map(field_of).as_deref(), Some("box.x1"));
        m.add_wall(Wall::new("dot", vec2(0.0, 0.0), vec2(0.0, 0.0), vec2(0.0, 1.0), WALL));
        assert_eq!(build(&m).as_deref(), Some("walls[0].length"));

        let mut m = two_disks();
        m.particles.pos[1].y = f64::NAN;
        assert_eq!(build(&m).as_deref(), Some("particles[1].pos.y"));

        let mut m = two_disks();
        m.particles.vel[0].x = f64::INFINITY;
        assert_eq!(build(&m).as_deref(), Some("particles[0].vel.x"));

        let mut m = two_disks();
        m.settings.local_damping = 1.5;
        assert_eq!(build(&m).as_deref(), Some("settings.local_damping"));
    }
}

#[test]
fn an_ejected_particle_is_reported_with_its_index() {
    for kind in engines() {
        let mut m = two_disks();
        m.settings.domain = (vec2(-0.01, -0.01), vec2(0.01, 0.01));
        m.particles.vel[1] = vec2(1000.0, 0.0);
        let mut e = kind.build(&m).unwrap();
        match e.run(1000) {
            Err(Error::Unstable { particle, what, .. }) => {
                assert_eq!(particle, 1);
                assert!(what.contains("left the domain"), "{what}");
            }
            other => panic!("{kind:?}: expected an instability, got {other:?}"),
        }
    }
}

#[test]
fn a_crushing_wall_is_reported_as_excessive_overlap() {
    for kind in engines() {
        let mut m = two_disks();
        m.add_wall(Wall::new("floor", vec2(-0.01, -1.0e-3), vec2(0.01, -1.0e-3), vec2(0.0, 1.0), WALL));
        let w = m.add_wall(Wall::new("ram", vec2(-0.01, 1.2e-3), vec2(0.01, 1.2e-3), vec2(0.0, -1.0), WALL));
        m.walls[w].control = WallControl::Velocity(vec2(0.0, -50.0));
        let mut e = kind.build(&m).unwrap();
        match e.run(100_000) {
            Err(Error::Unstable { what, hint, .. }) => {
                assert!(what.contains("overlap"), "{what}");
                assert!(hint.contains("velocity"), "{hint}");
            }
            other => panic!("{kind:?}: expected an instability, got {other:?}"),
        }
    }
}

#[test]
fn a_nan_force_is_reported_as_not_a_number() {
    for kind in engines() {
        let mut m = two_disks();
        m.particles.external_force[0] = vec2(1e300, 0.0);
        let mut e = kind.build(&m).unwrap();
        match e.run(100) {
            Err(Error::Unstable { particle, what, .. }) => {
                assert_eq!(particle, 0);
                assert!(what.contains("not a number") || what.contains("left the domain"), "{what}");
            }
            other => panic!("{kind:?}: expected an instability, got {other:?}"),
        }
    }
}

#[test]
fn disks_grown_into_contact_through_world_mut_touch_at_once() {
    for kind in engines() {
        // Gap 0.6 mm, beyond the default skin (half the smallest radius, 0.5 mm).
        let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
        m.add_disk(vec2(0.0, 0.0), 1e-3, SOIL);
        m.add_disk(vec2(2.6e-3, 0.0), 1e-3, SOIL);
        let mut e = kind.build(&m).unwrap();
        e.run(3).unwrap();
        assert_eq!(e.world().contacts.len(), 0, "{kind:?}");
        // Grown without moving: the disks now overlap by 0.2 mm.
        e.world_mut().particles.radius.iter_mut().for_each(|r| *r = 1.4e-3);
        e.step().unwrap();
        assert_eq!(e.world().contacts.len(), 1, "{kind:?}: the grown pair must be a contact");
        let f = e.world().force[0].x;
        assert!((f + 1e8 * 0.2e-3).abs() < 1e-6 * 1e8 * 0.2e-3, "{kind:?}: normal force {f}");
    }
}

#[test]
fn a_wall_lengthened_through_world_mut_touches_at_once() {
    for kind in engines() {
        // The disk sits beyond the wall's far end, 4 mm from it: no candidate.
        let mut m = soil_model(1e8, 1e8, 0.2, 2160.0);
        m.add_disk(vec2(0.01, 0.8e-3), 1e-3, SOIL);
        let w = m.add_wall(Wall::new("floor", vec2(-0.01, 0.0), vec2(0.005, 0.0), vec2(0.0, 1.0), WALL));
        let mut e = kind.build(&m).unwrap();
        e.run(3).unwrap();
        assert_eq!(e.world().force[0].y, 0.0, "{kind:?}");
        // Only the far end moves: the wall now runs under the disk, 0.2 mm into it.
        e.world_mut().walls[w].b = vec2(0.02, 0.0);
        e.step().unwrap();
        let f = e.world().force[0].y;
        assert!((f - 1e8 * 0.2e-3).abs() < 1e-6 * 1e8 * 0.2e-3, "{kind:?}: normal force {f}");
    }
}

#[test]
fn box_walls_are_named_by_their_side() {
    let mut m = two_disks();
    let before = m.walls.len();
    let b = m.add_box_walls(0.0, 2.0, 0.0, 1.0, 0.1, WALL).unwrap();
    assert_eq!(b.all(), [before, before + 1, before + 2, before + 3]);
    for (k, name) in [(b.bottom, "bottom"), (b.top, "top"), (b.left, "left"), (b.right, "right")] {
        assert_eq!(m.walls[k].name, name);
    }
    // The ends' stress is spread over the distance between the sides, and the reverse.
    assert_eq!(m.walls[b.bottom].span, Span::Between(b.left, b.right));
    assert_eq!(m.walls[b.left].span, Span::Between(b.bottom, b.top));
}
