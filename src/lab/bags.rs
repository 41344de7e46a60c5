//! Scenes of several bags (the stacked shear, the wall): each bag filled as the soilbag test
//! fills one ([`crate::lab::soilbag::build_soilbag`]), copied into one model with its own
//! groups, the pair table of several bags, the checks they share, and how a load of bags is
//! damped.

use std::ops::Range;

use crate::error::{check_positive, Error, Result};
use crate::lab::soilbag::{SoilbagConfig, SoilbagModel, BAG, SOIL, WALL};
use crate::math::Vec2;
use crate::model::{BondSpec, ContactParams, GroupId, Model, PairTable};

/// Local damping of a stack of bags while it is loaded. Local damping acts against every disk's
/// unbalanced force in the direction of its velocity: it takes the kinetic energy out of the
/// loading, so that the loaded state does not depend on how fast the top plate came down.
/// Measured on the quick stack at 10 kPa (overlapping bags): at 0.1 it sank 15.10 mm with
/// the servo at up to 1 m/s and 14.99 mm capped at 0.05 m/s; at 0.02, 17.02 and 16.50 mm,
/// at 0.01 19.55 mm (skins at 105, 103, 139, 115 and 178 N/m); without local damping the
/// servo's overshoot burst the bags. At the soilbag test's 0.7 the stack did not settle (it
/// still sank 0.8 mm per 100,000 steps after 600,000).
pub const STACK_LOCAL_DAMPING: f64 = 0.1;

/// The box a bag was filled in: left, right, bottom, top (m).
pub fn box_of(b: &SoilbagModel) -> (f64, f64, f64, f64) {
    let w = &b.model.walls;
    (w[b.walls.left].a.x, w[b.walls.right].a.x, w[b.walls.bottom].a.y, w[b.walls.top].a.y)
}

/// Adds the disks and bonds of bag `part` (its soil, then its skin) to `m`, moved by `shift`,
/// its soil in group `soil` and its skin in `skin`; returns the range of its disks and of its
/// skin in `m`.
pub fn add_bag(
    m: &mut Model,
    part: &SoilbagModel,
    shift: Vec2,
    soil: GroupId,
    skin: GroupId,
) -> (Range<usize>, Range<usize>) {
    let start = m.particles.len();
    let p = &part.model.particles;
    for k in 0..p.len() {
        m.add_disk(p.pos[k] + shift, p.radius[k], if p.group[k] == BAG { skin } else { soil });
    }
    for b in &part.model.bonds {
        m.bonds.push(BondSpec { i: b.i + start, j: b.j + start, params: b.params });
    }
    (start..m.particles.len(), start + part.n_soil..m.particles.len())
}

/// Checks what the tests of many bags share: the bag (its fields named under `bag.`, and
/// with a bag), the vertical stresses and the friction coefficients.
pub fn validate_bags(bag: &SoilbagConfig, sigma_v_kpa: &[f64], interface_mu: f64, platen_mu: f64) -> Result<()> {
    bag.validate().map_err(|e| match e {
        Error::InvalidInput { field, value, allowed } => {
            Error::InvalidInput { field: format!("bag.{field}"), value, allowed }
        }
        e => e,
    })?;
    if !bag.with_bag {
        return Err(Error::invalid("bag.with_bag", false, "true: the test is of bags"));
    }
    if sigma_v_kpa.is_empty() {
        return Err(Error::invalid("sigma_v_kpa", "[]", "at least one vertical stress"));
    }
    for (k, v) in sigma_v_kpa.iter().enumerate() {
        check_positive(format!("sigma_v_kpa[{k}]"), *v)?;
    }
    for (field, mu) in [("interface_mu", interface_mu), ("platen_mu", platen_mu)] {
        if !(mu >= 0.0 && mu.is_finite()) {
            return Err(Error::invalid(field, mu, "a friction coefficient >= 0"));
        }
    }
    Ok(())
}

/// The pair table of `bags` bags, bag `k`'s soil in group `2k` and its skin in `2k + 1`, then
/// `wall_groups` groups of walls, the first of them the plates above and below: each bag's own
/// pairs as `one` (the soilbag test's table) has them, `interface_mu` between the disks of
/// different bags, `platen_mu` between the bags' skins and the plates above and below; the
/// other walls are the soilbag test's.
pub fn bags_pairs(one: &PairTable, bags: usize, wall_groups: usize, interface_mu: f64, platen_mu: f64) -> PairTable {
    let (plates, n) = (2 * bags, 2 * bags + wall_groups);
    let bag_of = |g: usize| (g < plates).then_some(g / 2);
    let of = |g: usize| match bag_of(g) {
        Some(_) if g % 2 == 0 => SOIL,
        Some(_) => BAG,
        None => WALL,
    };
    let mut t = PairTable::new(n);
    for a in 0..n {
        for b in 0..n {
            let mut c: ContactParams = *one.get(of(a), of(b));
            if let (Some(x), Some(y)) = (bag_of(a), bag_of(b)) {
                if x != y {
                    c.mu = interface_mu;
                }
            }
            let skin_plate = |s: usize, p: usize| bag_of(s).is_some() && s % 2 == 1 && p == plates;
            if skin_plate(a, b) || skin_plate(b, a) {
                c.mu = platen_mu;
            }
            t.set(GroupId(a as u16), GroupId(b as u16), c);
        }
    }
    t
}

/// The dotted path in a test of several bags of a field that a bag's own checks and runs
/// name as the soilbag test does (`loading.max_consolidation_steps`, `specimen.porosity`):
/// under its `bag`, the soil as `soil`.
pub fn bag_key(field: &str) -> String {
    let field = match field.split('.').next() {
        Some("specimen" | "grading" | "loading") => format!("bag.{field}"),
        _ => field.to_string(),
    };
    match field.strip_prefix("bag.") {
        Some(rest) => format!("bag.{}", crate::lab::soilbag::soil_key(rest)),
        None => field,
    }
}
