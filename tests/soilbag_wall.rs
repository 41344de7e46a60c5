//! The wall of soilbags: small bags, two courses of three, loaded by the top plate.

mod common;

use soilbag::lab::context::RunContext;
use soilbag::lab::soilbag_wall::{build_wall, run_wall_case, SoilbagWallConfig};
use soilbag::EngineKind;

/// Two courses of three bags of 0.04 x 0.02 m (the quick bag's disks and soil).
fn small(engine: EngineKind) -> SoilbagWallConfig {
    let mut cfg = SoilbagWallConfig::quick(engine);
    cfg.rows = 2;
    common::small_bag(&mut cfg.bag);
    cfg.record_steps = 2000;
    cfg
}

#[test]
fn the_wall_is_built_of_copies_of_one_bag_side_by_side_and_course_on_course() {
    let cfg = small(EngineKind::Reference);
    let w = build_wall(&cfg, 10e3).unwrap();
    let p = &w.model.particles;
    assert_eq!(w.bags.len(), 6);
    let extent = |r: std::ops::Range<usize>| {
        r.fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |e, i| {
            let (x, r) = (p.pos[i], p.radius[i]);
            (e.0.min(x.x - r), e.1.max(x.x + r), e.2.min(x.y - r), e.3.max(x.y + r))
        })
    };
    let first = &w.bags[0];
    for b in &w.bags {
        // The same bag: as many disks and bonds, each a closed chain of its own skin.
        assert_eq!((b.disks.len(), b.skin.len(), b.bonds.len()), (first.disks.len(), first.skin.len(), b.skin.len()));
        for k in b.bonds.clone() {
            let s = &w.model.bonds[k];
            assert!(b.skin.contains(&s.i) && b.skin.contains(&s.j), "bond {k} leaves its bag");
        }
    }
    // Neighbours touch nowhere: to the right in a course, above in the next.
    for a in &w.bags {
        for b in &w.bags {
            let (ea, eb) = (extent(a.disks.clone()), extent(b.disks.clone()));
            if b.row == a.row && b.column == a.column + 1 {
                assert!(eb.0 > ea.1 && eb.0 - ea.1 < cfg.bag.bag_disk_radius, "{a:?} and {b:?}");
            }
            if b.column == a.column && b.row == a.row + 1 {
                assert!(eb.2 > ea.3 && eb.2 - ea.3 < cfg.bag.bag_disk_radius, "{a:?} and {b:?}");
            }
        }
    }
    // Between bags the interface friction, within one its own table.
    let t = &w.model.pairs;
    let g = |k: usize| soilbag::model::GroupId(k as u16);
    assert_eq!(t.get(g(1), g(3)).mu, cfg.interface_mu);
    assert_eq!(t.get(g(0), g(11)).mu, cfg.interface_mu);
    assert_eq!(t.get(g(1), g(0)), cfg.bag.pairs().get(soilbag::lab::soilbag::BAG, soilbag::lab::soilbag::SOIL));
    assert_eq!(t.get(g(5), g(12)).mu, cfg.platen_mu, "skin on the plates");
}

#[test]
fn the_loaded_wall_settles_in_equilibrium_and_its_outer_bags_spread_outward() {
    let cfg = small(EngineKind::Reference);
    let c = run_wall_case(&cfg, &RunContext::quiet(), 10e3).unwrap();
    let last = c.records.last().unwrap();
    eprintln!("{} steps, last {last:?}", c.loading_steps);
    for b in &c.bags {
        eprintln!("{b:?}");
    }
    // The wall reaches equilibrium within its budget: no gravity, so at rest the base
    // carries what the top plate puts on (within 2%), the unbalanced force is small and the
    // plate has stopped (the bounds of EQUILIBRIUM, which `settled` means).
    assert!(c.settled && c.burst.is_none(), "settled {} burst {:?}", c.settled, c.burst);
    assert!(soilbag::lab::soilbag_wall::run::EQUILIBRIUM.holds(last), "{last:?}");
    // The bags flattened under the plate and their skins took the load.
    assert!(c.settlement_m > 0.0 && last.mean_tension_n_per_m > 0.0);
    for b in &c.bags {
        assert!(b.height_m < cfg.bag.bag_h + 2.0 * cfg.bag.bag_disk_radius, "{b:?}");
        assert!(b.mean_tension_n_per_m > 0.0 && b.bonds_broken == 0, "{b:?}");
    }
    // The outer columns spread outward, free at the faces, each course alike.
    for row in 0..cfg.rows {
        let dx = |column| c.bags.iter().find(|b| b.row == row && b.column == column).unwrap().dx_m;
        assert!(dx(0) < 0.0 && dx(2) > 0.0, "course {row}: {} {} {}", dx(0), dx(1), dx(2));
        assert!(dx(1).abs() < dx(0).abs().min(dx(2)), "course {row}: the middle bag moved most");
    }
}

#[test]
fn both_engines_load_the_wall_to_the_same_bits() {
    let states: Vec<_> = [EngineKind::Reference, EngineKind::Rapier]
        .into_iter()
        .map(|kind| {
            let cfg = small(kind);
            let w = build_wall(&cfg, 10e3).unwrap();
            let mut e = kind.build(&w.model).unwrap();
            e.world_mut().settings.local_damping = cfg.bag.loading.local_damping;
            e.world_mut().set_wall_control(w.top, cfg.bag.servo(10e3, w.mean_diameter));
            e.run(2000).unwrap();
            let w2 = e.world();
            (w2.particles.pos.clone(), w2.particles.omega.clone(), w2.walls[w.top].a, w2.bonds.fn_.clone())
        })
        .collect();
    assert!(states[0].3.iter().any(|&f| f < 0.0), "no skin in tension after 2000 steps");
    assert_eq!(states[0], states[1], "the engines differ");
}

#[test]
fn the_wall_exports_to_a_lammps_deck_within_its_32_groups() {
    // Six bags take 6 x 8 atom types (each skin's disks take 7 in turn along the chain);
    // LAMMPS allows 32 groups, so the walls' fixes group the types they meet alike.
    let cfg = small(EngineKind::Reference);
    let scene = soilbag::export::scenes::wall_scene(&cfg, 10.0, "wall").unwrap();
    let dir = std::env::temp_dir().join(format!("soilbag_wall_deck_{}", std::process::id()));
    scene.write(&dir).unwrap();
    let script = std::fs::read_to_string(dir.join("in.wall")).unwrap();
    let groups: Vec<&str> = script.lines().filter(|l| l.starts_with("group ")).collect();
    assert!(groups.len() < 32, "{} groups besides all: {groups:#?}", groups.len());
    // The soil of every bag in one group, every skin in another: the plates meet them alike.
    assert!(groups.iter().any(|g| g.contains("bag_0_0_soil, bag_0_1_soil")), "{groups:#?}");
    assert_eq!(script.lines().filter(|l| l.starts_with("fix w1_t")).count(), 2, "two fixes per plate");
    std::fs::remove_dir_all(&dir).unwrap();
}
