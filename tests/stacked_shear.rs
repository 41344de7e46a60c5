//! The stacked-shear test: two quick soilbags under a top plate, one pushed over the other.

mod common;

use soilbag::lab::bag::BagSpacing;
use soilbag::lab::context::RunContext;
use soilbag::lab::stacked_shear::{
    build_stack, load_for_shear, read_stack, run_limit_shear, run_shear, LimitCheck, StackedShearConfig,
    LIMIT_CHECK_TOLERANCE, LOWER_BAG, LOWER_SOIL, PLATES, SIDES, UPPER_BAG, UPPER_SOIL,
};
use soilbag::output::Progress;
use soilbag::paper;
use soilbag::EngineKind;

#[test]
fn the_interface_between_bags_takes_the_friction_test_mu_and_each_bag_keeps_its_own() {
    let cfg = StackedShearConfig::quick(EngineKind::Reference);
    let (t, one) = (cfg.pairs(), cfg.bag.pairs());
    let mu = |a, b| t.get(a, b).mu;
    assert_eq!(mu(LOWER_BAG, UPPER_BAG), cfg.interface_mu);
    assert_eq!(mu(LOWER_SOIL, UPPER_BAG), cfg.interface_mu);
    assert_eq!(mu(UPPER_SOIL, LOWER_BAG), cfg.interface_mu);
    use soilbag::lab::soilbag::{BAG, SOIL, WALL};
    for (a, b, sa, sb) in
        [(LOWER_SOIL, LOWER_SOIL, SOIL, SOIL), (LOWER_BAG, LOWER_BAG, BAG, BAG), (UPPER_BAG, SIDES, BAG, WALL)]
    {
        assert_eq!(t.get(a, b), one.get(sa, sb), "{a:?}-{b:?}");
    }
    // Each bag's soil on its own skin: the geotextile's friction on sand, not the paper's 0.
    for (soil, skin) in [(LOWER_SOIL, LOWER_BAG), (UPPER_SOIL, UPPER_BAG)] {
        let mut c = *one.get(SOIL, BAG);
        assert_eq!(c.mu, 0.0);
        c.mu = cfg.bag_soil_mu;
        assert_eq!(*t.get(soil, skin), c);
    }
    assert!(cfg.bag_soil_mu > 0.0 && cfg.bag_soil_mu < paper::SOIL_MU);
    // The base and the top plate are rough, the stop and the pusher frictionless, as the
    // soilbag test's walls are.
    assert_eq!(mu(UPPER_BAG, PLATES), cfg.platen_mu);
    assert_eq!(mu(PLATES, LOWER_BAG), cfg.platen_mu);
    assert!(cfg.platen_mu > 2.0 * cfg.interface_mu);
    assert_eq!(mu(UPPER_BAG, SIDES), 0.0);
}

#[test]
fn the_upper_bag_is_built_on_the_lower_one_without_overlap() {
    let cfg = StackedShearConfig::quick(EngineKind::Reference);
    let s = build_stack(&cfg, BagSpacing::Overlapping, 5e3).unwrap();
    let p = &s.model.particles;
    let (lo, up) = (s.lower.clone(), s.upper.clone());
    assert_eq!(s.lower_skin.len(), s.upper_skin.len(), "two bags of one build");
    let top_of_lower = lo.clone().map(|i| p.pos[i].y + p.radius[i]).fold(f64::NEG_INFINITY, f64::max);
    let bottom_of_upper = up.clone().map(|i| p.pos[i].y - p.radius[i]).fold(f64::INFINITY, f64::min);
    assert!(bottom_of_upper > top_of_lower, "the bags overlap: {bottom_of_upper} <= {top_of_lower}");
    assert!(bottom_of_upper - top_of_lower < cfg.bag.bag_disk_radius, "a gap between the bags");
    // Each bag's skin is a closed bonded chain of its own disks.
    for skin in [s.lower_skin.clone(), s.upper_skin.clone()] {
        let bonds = s.model.bonds.iter().filter(|b| skin.contains(&b.i) && skin.contains(&b.j)).count();
        assert_eq!(bonds, skin.len(), "a closed chain has as many bonds as disks");
    }
}

#[test]
fn the_loaded_stack_is_in_vertical_equilibrium_and_its_skins_carry_the_load() {
    let mut cfg = StackedShearConfig::quick(EngineKind::Reference);
    // The paper's frictionless bag-soil contact: the skin holds its soil in by tension alone.
    // (With the presets' 0.16 the soil of one quick stack mobilised 16.2 degrees when loaded,
    // at the soil test's peak: the skin's friction takes part of the soil's shear.)
    cfg.bag_soil_mu = 0.0;
    let sigma_v = 5e3;
    let loaded = load_for_shear(&cfg, BagSpacing::Overlapping, sigma_v, &Progress::new("test", true)).unwrap();
    let (w, s) = (loaded.engine.world(), &loaded.stack);
    let (top, base) = (w.wall_stress(s.top), w.wall_stress(s.base));
    eprintln!(
        "loaded in {} steps: top {top:.1} Pa, base {base:.1} Pa, sank {:.2} mm, mean tension {:.1} N/m",
        loaded.loading_steps,
        1e3 * loaded.settlement_m,
        loaded.mean_tension_n_per_m
    );
    // The servo holds its target, and with no gravity the base carries what the top plate
    // puts on: the stack is at rest.
    assert!((top - sigma_v).abs() < cfg.bag.loading.consolidation_tolerance * sigma_v, "top plate at {top} Pa");
    assert!((base - top).abs() < 0.02 * top, "base {base} Pa against top {top} Pa");
    // With no side support, only the skins' tension holds the soil in: the bags flattened
    // until it did, and no bond broke.
    assert!(loaded.settlement_m > 0.1 * cfg.bag.bag_h, "sank only {} m", loaded.settlement_m);
    assert!(loaded.mean_tension_n_per_m > 0.05 * cfg.bag.bond.tensile_strength);
    assert!(w.bonds.breaks.is_empty());
    // The upper bag at rest: its interface with the lower one carries the top plate's load
    // and no horizontal force; neither soil is at failure under the skin's confinement (its
    // mobilised friction below the paper's 15.84 degrees, the soil test's peak 16.1).
    let r = read_stack(w, [&s.lower_skin, &s.upper_skin]);
    let top_force = top * s.width;
    eprintln!(
        "interface: {} N/m, friction {:.4} normal {:.4}, sliding share {:.3}, soils {:?} deg",
        r.vertical_force, r.friction_part, r.normal_part, r.sliding_share, r.soil_phi_deg
    );
    assert!((r.vertical_force - top_force).abs() < 0.02 * top_force, "{} N/m against {top_force}", r.vertical_force);
    // At rest, what the interface puts on the upper bag sideways the rough top plate takes
    // (the side plates stand clear): each a small part of the vertical force.
    let interface_x = (r.friction_part + r.normal_part) * r.vertical_force;
    let plate_x = w.wall_loads[s.top].force.x;
    eprintln!("sideways: interface {interface_x:.3} N/m, top plate {plate_x:.3} N/m");
    assert!((interface_x + plate_x).abs() < 0.005 * r.vertical_force, "interface {interface_x}, plate {plate_x}");
    assert!(interface_x.abs() < 0.05 * r.vertical_force, "{} + {}", r.friction_part, r.normal_part);
    assert!((0.0..=1.0).contains(&r.sliding_share), "{}", r.sliding_share);
    assert!(!r.upper_contacts.is_empty() && r.upper_contacts.iter().all(|q| s.upper_skin.contains(q)));
    assert!(!r.lower_contacts.is_empty() && r.lower_contacts.iter().all(|q| s.lower_skin.contains(q)));
    for phi in r.soil_phi_deg {
        assert!(phi > 0.0 && phi < paper::PHI_DEG, "mobilised {phi} degrees");
    }
    // The flattened upper bag rests on the lower one along most of its bottom: the
    // interface spans more than half the bags' width, and no more than the narrower skin.
    let extent = |skin: &std::ops::Range<usize>| {
        let x = || skin.clone().map(|q| w.particles.pos[q].x);
        x().fold(f64::NEG_INFINITY, f64::max) - x().fold(f64::INFINITY, f64::min)
    };
    let narrower = extent(&s.lower_skin).min(extent(&s.upper_skin));
    eprintln!("interface {:.4} m wide; skins {:.4} / {:.4} m", r.width, extent(&s.lower_skin), extent(&s.upper_skin));
    assert!(r.width > 0.5 * s.width && r.width < narrower, "interface {} m, skins {narrower} m", r.width);
    // Loaded at the loading's damping, handed over at the shear's (a drag on the moving bag).
    assert_ne!(cfg.shear_local_damping, cfg.bag.loading.local_damping);
    assert_eq!(w.settings.local_damping, cfg.shear_local_damping);
    // Framed: pushed for about a millimetre, each frame's walls touch their own bag only (no
    // wall reaches across the frames' gap), and the frames hold the bags, the upper frame's
    // left wall pushing, the lower frame's right wall holding back.
    let mut e = loaded.engine;
    e.run(20_000).unwrap();
    let w = e.world();
    let lower_frame = [s.base, s.lower_left.unwrap(), s.stop];
    let upper_frame = [s.top, s.pusher, s.upper_right.unwrap()];
    for (wall, disk) in w.wall_contacts.keys.iter().map(|&k| soilbag::contact::store::split_key(k)) {
        if lower_frame.contains(&wall) {
            assert!(s.lower.contains(&disk), "the lower frame's wall {wall} touches disk {disk}");
        } else if upper_frame.contains(&wall) {
            assert!(s.upper.contains(&disk), "the upper frame's wall {wall} touches disk {disk}");
        }
    }
    let (push, stop) = (w.wall_loads[s.pusher].force.x, w.wall_loads[s.stop].force.x);
    assert!(push < 0.0 && stop > 0.0, "pusher {push} N/m, stop {stop} N/m");
}

#[test]
fn a_framed_shear_of_the_quick_stack_slides_at_the_interface_until_it_is_steady() {
    let mut cfg = StackedShearConfig::quick(EngineKind::Reference);
    assert!(cfg.framed);
    cfg.max_shear_displacement = 0.15 * cfg.bag.bag_b;
    let c = run_shear(&cfg, &RunContext::quiet(), BagSpacing::Overlapping, 5e3).unwrap();
    let last = c.records.last().unwrap();
    let travel = last.shear_displacement_m;
    eprintln!("peak {:.3} residual {:.3}; last {last:?}", c.peak_tau_over_sigma, c.residual_tau_over_sigma);
    // The top plate holds its stress through the shear, the upper bag goes with its frame,
    // nothing breaks.
    assert!((last.sigma_v_kpa - 5.0).abs() < 0.25, "{last:?}");
    assert!(last.upper_dx_m > 0.3 * travel, "{last:?}");
    assert_eq!(last.bonds_broken, 0);
    // Sheared to steady sliding and stopped there, short of the largest travel: its peak
    // was reached, no larger than the largest record (a mean over the window) and no smaller
    // than the steady sliding after it.
    assert!(c.steady && c.peak_reached, "steady {} peak reached {}", c.steady, c.peak_reached);
    assert!(travel < cfg.max_shear_displacement - 0.5 * cfg.record_displacement, "went on to {travel} m");
    assert!(c.peak_tau_over_sigma <= c.largest_tau_over_sigma, "peak {}", c.peak_tau_over_sigma);
    assert!(c.residual_tau_over_sigma > 0.0 && c.residual_tau_over_sigma <= c.peak_tau_over_sigma);
    // The rough top plate carries the upper bag's top with the frame, the lower frame holds
    // the lower bag: the upper skin's bottom runs ahead of the lower's top, and the
    // interface slips by a good part of the travel (in the unframed stack, 2-6%).
    assert!(last.upper_top_dx_m > last.upper_bottom_dx_m, "{last:?}");
    assert!(last.upper_bottom_dx_m > last.lower_top_dx_m, "{last:?}");
    assert!(last.upper_bottom_dx_m - last.lower_top_dx_m > 0.1 * travel, "{last:?}");
    assert!(last.lower_top_dx_m > -1e-4, "{last:?}");
    assert!((0.0..=1.0).contains(&last.interface_sliding_share), "{last:?}");
    // The upper bag moves slowly: what the interface puts against it is what the frame
    // pushes with. The frame's force is averaged over the record's steps, the interface's
    // read at its last step, and neighbouring records differ by about 0.02.
    let interface = last.interface_friction_part + last.interface_normal_part;
    assert!((interface - last.tau_over_sigma).abs() < 0.02, "interface {interface} against {last:?}");
}

#[test]
fn framed_bags_of_solid_soil_slide_on_each_other_with_the_strips_effective_friction() {
    let cfg = StackedShearConfig::quick(EngineKind::Reference);
    let curves: Vec<_> = [BagSpacing::Overlapping, BagSpacing::NonOverlapping]
        .into_iter()
        .map(|bag| run_limit_shear(&cfg, &RunContext::quiet(), bag, 5e3).unwrap())
        .collect();
    let check = LimitCheck::of(5.0, &curves);
    eprintln!("{check:?}");
    // Lifting the upper skin's disks out of the lower skin's grooves takes the thrust the
    // interface-friction test's strips need (Fig. 6): the bags' interface alone.
    for (mu, strips) in [
        (check.overlapping_mu, check.strips_overlapping_mu),
        (check.non_overlapping_mu, check.strips_non_overlapping_mu),
    ] {
        assert!((mu - strips).abs() <= LIMIT_CHECK_TOLERANCE * strips, "{mu} against the strips' {strips}");
    }
    assert!(check.passes);
    // Over a whole groove the upper skin climbs and descends: the mean thrust is the disks'
    // friction and a little more, well below the climb's.
    for (mean, peak) in
        [(check.overlapping_residual, check.overlapping_mu), (check.non_overlapping_residual, check.non_overlapping_mu)]
    {
        assert!(mean > 0.95 * cfg.interface_mu && mean < 0.6 * peak, "mean {mean}, peak {peak}");
    }
    // Nothing broke, the solids held: no slip inside a bag.
    for c in &curves {
        let last = c.records.last().unwrap();
        assert_eq!(last.bonds_broken, 0);
        assert!((last.upper_top_dx_m - last.shear_displacement_m).abs() < 0.02 * last.shear_displacement_m, "{last:?}");
        assert!(last.lower_top_dx_m.abs() < 0.02 * last.shear_displacement_m, "{last:?}");
    }
}

#[test]
fn both_engines_load_and_shear_the_framed_stack_to_the_same_bits() {
    use soilbag::lab::stacked_shear::build::place_frames;
    use soilbag::math::vec2;
    use soilbag::model::WallControl;
    let cfg = StackedShearConfig::quick(EngineKind::Reference);
    let s = build_stack(&cfg, BagSpacing::NonOverlapping, 5e3).unwrap();
    let states: Vec<_> = [EngineKind::Reference, EngineKind::Rapier]
        .into_iter()
        .map(|kind| {
            let mut e = kind.build(&s.model).unwrap();
            e.world_mut().settings.local_damping = cfg.bag.loading.local_damping;
            e.world_mut().set_wall_control(s.top, cfg.bag.servo(5e3, s.mean_diameter));
            e.run(1500).unwrap();
            e.world_mut().settings.local_damping = cfg.shear_local_damping;
            place_frames(e.world_mut(), &s, cfg.frame_gap);
            for k in [s.pusher, s.upper_right.unwrap()] {
                e.world_mut().set_wall_control(k, WallControl::Velocity(vec2(cfg.shear_speed, 0.0)));
            }
            e.run(500).unwrap();
            let w = e.world();
            (w.particles.pos.clone(), w.particles.omega.clone(), w.walls[s.top].a, w.wall_loads[s.pusher].force)
        })
        .collect();
    assert!(states[0].3.x.abs() > 0.0, "the pusher does not touch the bag");
    assert_eq!(states[0], states[1], "the engines differ");
}

#[test]
fn bags_too_weak_for_the_vertical_stress_burst_while_loaded_and_that_is_the_outcome() {
    let cfg = common::weak_stack();
    let c = run_shear(&cfg, &RunContext::quiet(), BagSpacing::Overlapping, 5e3).unwrap();
    let b = c.burst.expect("the bags held");
    assert!(b.bonds_broken >= 1 && b.loading_steps > 0 && b.loading_steps == c.loading_steps, "{b:?}");
    // The first bond broke in tension, beyond the strength.
    assert_eq!(b.cause, soilbag::contact::BreakCause::Tension);
    assert!(b.tension_n_per_m >= 5.0 && b.top_plate_kpa.is_finite() && b.sunk_m.is_finite(), "{b:?}");
    assert!(c.records.is_empty() && c.shear_steps == 0);
    assert!(c.peak_tau_over_sigma.is_nan() && c.residual_tau_over_sigma.is_nan() && c.peak_tau_kpa.is_nan());
    // Whoever needs the stack loaded (the LAMMPS export) is told why it is not.
    match load_for_shear(&cfg, BagSpacing::Overlapping, 5e3, &Progress::new("test", true)) {
        Err(e @ soilbag::Error::NotReached { setting: Some("sigma_v_kpa"), .. }) => {
            assert!(e.to_string().contains("the bags burst before they were sheared"), "{e}");
            assert!(e.to_string().contains(&format!("after {} steps of loading", b.loading_steps)), "{e}");
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("loaded"),
    }
}
