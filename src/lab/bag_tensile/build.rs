//! The strip model of the tensile test.

use super::{TensileConfig, BAG};
use crate::error::Result;
use crate::lab::bag::{add_chain, ChainSpec};
use crate::math::vec2;
use crate::model::{ContactParams, Fixity, Group, Model, PairTable};
use crate::paper;

/// Builds the strip model: one bag group, the chain along the x axis, the end disks
/// prescribed at `-v` and `+v` and the others given the linear velocity profile of a
/// uniform stretch, so the pull starts in its steady state and sends no wave down the strip.
pub fn tensile_model(cfg: &TensileConfig) -> Result<(Model, crate::lab::bag::Chain)> {
    cfg.validate()?;
    let mut pairs = PairTable::new(1);
    pairs.set(BAG, BAG, ContactParams::linear(paper::BAG_KN, paper::BAG_KN / paper::KN_OVER_KS, paper::BAG_MU));
    let mut m = Model::new(vec![Group { name: "bag".into(), density: paper::DENSITY }], pairs);
    m.settings.local_damping = cfg.local_damping;
    let spec = ChainSpec {
        points: vec![vec2(0.0, 0.0), vec2(cfg.length, 0.0)],
        closed: false,
        disk_radius: cfg.disk_radius,
        spacing: cfg.spacing,
        bond: cfg.bond,
        group: BAG,
    };
    let chain = add_chain(&mut m, &spec)?;
    let (first, last) = (chain.first, chain.first + chain.count - 1);
    for i in chain.disks() {
        let u = (m.particles.pos[i].x - m.particles.pos[first].x) / chain.length;
        m.particles.vel[i] = vec2(cfg.pull_speed * (2.0 * u - 1.0), 0.0);
    }
    m.particles.fixity[first] = Fixity::FIXED;
    m.particles.fixity[last] = Fixity::FIXED;
    m.particles.vel[first] = vec2(-cfg.pull_speed, 0.0);
    m.particles.vel[last] = vec2(cfg.pull_speed, 0.0);
    Ok((m, chain))
}
