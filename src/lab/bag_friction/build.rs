//! The model of one friction run: the clamped lower strip, the upper strip in its valleys
//! under the normal force, and the pusher wall.

use super::{FrictionConfig, LOWER, PUSHER, UPPER};
use crate::error::Result;
use crate::lab::bag::{add_chain, BagSpacing, Chain, ChainSpec};
use crate::math::vec2;
use crate::model::{ContactParams, Fixity, Group, Model, PairTable, Wall};
use crate::paper;

/// The two layers and the pusher of one run, and where they are.
pub struct FrictionSetup {
    /// The model.
    pub model: Model,
    /// The clamped lower strip.
    pub lower: Chain,
    /// The pushed upper strip.
    pub upper: Chain,
    /// Index of the pusher wall.
    pub pusher: usize,
}

/// Builds the model of one run: bag type `bag`, normal force `fn_n` (N/m).
pub fn friction_model(cfg: &FrictionConfig, bag: BagSpacing, fn_n: f64) -> Result<FrictionSetup> {
    cfg.validate()?;
    let (r, s) = (cfg.disk_radius, bag.distance(cfg.disk_radius));
    let bag_kn = paper::BAG_KN;
    let bag_ks = bag_kn / paper::KN_OVER_KS;
    let wall_kn = paper::BAG_WALL_KN;
    let groups = vec![
        Group { name: "bag_lower".into(), density: paper::DENSITY },
        Group { name: "bag_upper".into(), density: paper::DENSITY },
        Group { name: "pusher".into(), density: 0.0 },
    ];
    let mut pairs = PairTable::new(3);
    pairs.set(LOWER, LOWER, ContactParams::linear(bag_kn, bag_ks, paper::BAG_MU));
    pairs.set(UPPER, UPPER, ContactParams::linear(bag_kn, bag_ks, paper::BAG_MU));
    pairs.set(LOWER, UPPER, ContactParams::linear(bag_kn, bag_ks, cfg.interface_mu));
    for g in [LOWER, UPPER, PUSHER] {
        pairs.set(g, PUSHER, ContactParams::linear(wall_kn, wall_kn / paper::KN_OVER_KS, paper::BAG_MU));
    }
    let mut m = Model::new(groups, pairs);
    m.settings.local_damping = cfg.local_damping;

    let n_low = cfg.upper_spacings + 2 * cfg.margin_spacings + 1;
    let lower = add_chain(
        &mut m,
        &ChainSpec {
            points: vec![vec2(0.0, 0.0), vec2(n_low as f64 * s, 0.0)],
            closed: false,
            disk_radius: r,
            spacing: bag,
            bond: cfg.bond,
            group: LOWER,
        },
    )?;
    for i in lower.disks() {
        m.particles.fixity[i] = Fixity::FIXED;
    }
    // The upper disks sit half a spacing off the lower ones, in the valleys, at the height
    // where each just touches its two lower neighbours (Fig. 5): the normal force then
    // seats them.
    let x0 = (cfg.margin_spacings as f64 + 0.5) * s;
    let y = ((2.0 * r).powi(2) - (0.5 * s).powi(2)).sqrt();
    let upper = add_chain(
        &mut m,
        &ChainSpec {
            points: vec![vec2(x0, y), vec2(x0 + cfg.upper_spacings as f64 * s, y)],
            closed: false,
            disk_radius: r,
            spacing: bag,
            bond: cfg.bond,
            group: UPPER,
        },
    )?;
    let per_disk = fn_n / upper.count as f64;
    for i in upper.disks() {
        m.particles.external_force[i] = vec2(0.0, -per_disk);
    }
    // A vertical pusher just touching the leftmost upper disk, its lower end above the top
    // of the lower layer so it only ever touches the upper strip.
    let xw = x0 - r;
    let pusher = m.add_wall(Wall::new("pusher", vec2(xw, y - 0.5 * r), vec2(xw, y + 1.5 * r), vec2(1.0, 0.0), PUSHER));
    Ok(FrictionSetup { model: m, lower, upper, pusher })
}
