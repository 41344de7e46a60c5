//! What a shear record reads off the stack beside the plates' forces: how the interface
//! between the two bags carries the shear (by friction or by its contacts' tilted normals,
//! and how much of it slides), and how much of each bag's soil friction is mobilised. These
//! tell a stack whose bags slide on one another from one whose bags roll and distort while
//! their interface holds.

use std::ops::Range;

use super::{LOWER_BAG, LOWER_SOIL, UPPER_BAG, UPPER_SOIL};
use crate::contact::store::split_key;
use crate::dynamics::World;
use crate::lab::bag::inner_area;
use crate::math::{perp, Vec2};
use crate::model::GroupId;

/// The interface and the soils at one instant.
#[derive(Clone, Debug, Default)]
pub struct StackReading {
    /// The upper bag's skin disks that touch the lower bag, and the lower's that touch the
    /// upper.
    pub upper_contacts: Vec<usize>,
    /// See `upper_contacts`.
    pub lower_contacts: Vec<usize>,
    /// The share of the interface's normal force carried by contacts at the Coulomb limit.
    pub sliding_share: f64,
    /// The horizontal force the lower bag puts against the upper bag's motion through its
    /// contacts' friction, and through their normals, each over the vertical force the
    /// interface carries: their sum is the interface's `tau / sigma_v`.
    pub friction_part: f64,
    /// See `friction_part`.
    pub normal_part: f64,
    /// The vertical force the interface carries (N/m).
    pub vertical_force: f64,
    /// The horizontal extent of the interface (m): from the first to the last contact point
    /// between the bags, along x; NaN when they do not touch.
    pub width: f64,
    /// The mobilised friction angle of the lower and of the upper bag's soil (degrees).
    pub soil_phi_deg: [f64; 2],
}

/// 0 for the lower bag's disks, 1 for the upper's, `None` for anything else.
fn bag_of(g: GroupId) -> Option<usize> {
    match g {
        LOWER_SOIL | LOWER_BAG => Some(0),
        UPPER_SOIL | UPPER_BAG => Some(1),
        _ => None,
    }
}

/// The mobilised friction angle of a mean stress `s` (the sums of `f ⊗ l`, tension
/// positive; degrees): `asin` of the Mohr circle's radius over its centre, compression
/// positive; NaN when the soil carries no compression.
fn mobilised_phi_deg(s: [[f64; 2]; 2]) -> f64 {
    let (sxx, syy, sxy) = (-s[0][0], -s[1][1], -0.5 * (s[0][1] + s[1][0]));
    let centre = 0.5 * (sxx + syy);
    let radius = (0.5 * (syy - sxx)).hypot(sxy);
    if centre > 0.0 {
        (radius / centre).min(1.0).asin().to_degrees()
    } else {
        f64::NAN
    }
}

/// Reads the interface and the soils of the stack in `w`, whose bags' skins are `skins`
/// (lower, upper), from the contact forces of its last force computation. The soils'
/// stresses are the grains' contact forces times their arms (`sum f ⊗ (x_c - x)`) over the
/// area inside each skin's inner surface; their friction angle does not depend on that area.
pub fn read_stack(w: &World, skins: [&Range<usize>; 2]) -> StackReading {
    let (pos, radius, group) = (&w.particles.pos, &w.particles.radius, &w.particles.group);
    let soils = [LOWER_SOIL, UPPER_SOIL];
    let mut stress = [[[0.0; 2]; 2]; 2];
    let mut r = StackReading::default();
    let (mut normal_total, mut normal_sliding, mut fx_normal, mut fx_friction, mut fy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut x_first, mut x_last) = (f64::INFINITY, f64::NEG_INFINITY);
    let c = &w.contacts;
    for ((&key, &fn_), &fs) in c.keys.iter().zip(&c.fn_).zip(&c.fs) {
        let (i, j) = split_key(key);
        let (gi, gj) = (group[i], group[j]);
        let (bi, bj) = (bag_of(gi), bag_of(gj));
        let in_soil = |g: GroupId| soils.iter().position(|&s| s == g);
        let (si, sj) = (in_soil(gi), in_soil(gj));
        let crossing = matches!((bi, bj), (Some(a), Some(b)) if a != b);
        if !crossing && si.is_none() && sj.is_none() {
            continue;
        }
        let d = pos[j] - pos[i];
        let dist = d.norm();
        let (n, t) = (d / dist, perp(d / dist));
        // The force on j, as the contact law applies it.
        let (f_normal, f_friction) = (fn_ * n, fs * t);
        let f = f_normal + f_friction;
        let overlap = radius[i] + radius[j] - dist;
        let xc = pos[i] + (radius[i] - 0.5 * overlap) * n;
        if crossing {
            // On the upper bag's disk.
            let (sign, upper, lower) = if bj == Some(1) { (1.0, j, i) } else { (-1.0, i, j) };
            fx_normal -= sign * f_normal.x;
            fx_friction -= sign * f_friction.x;
            fy += sign * f.y;
            normal_total += fn_;
            if fs.abs() >= w.pairs.get(gi, gj).mu * fn_ {
                normal_sliding += fn_;
            }
            r.upper_contacts.push(upper);
            r.lower_contacts.push(lower);
            x_first = x_first.min(xc.x);
            x_last = x_last.max(xc.x);
        }
        for (k, q, fq) in [(si, i, -f), (sj, j, f)] {
            if let Some(k) = k {
                let arm = xc - pos[q];
                for (a, row) in stress[k].iter_mut().enumerate() {
                    for (b, s) in row.iter_mut().enumerate() {
                        *s += fq[a] * arm[b];
                    }
                }
            }
        }
    }
    let keep = |v: &mut Vec<usize>, skin: &Range<usize>| {
        v.retain(|q| skin.contains(q));
        v.sort_unstable();
        v.dedup();
    };
    keep(&mut r.upper_contacts, skins[1]);
    keep(&mut r.lower_contacts, skins[0]);
    r.sliding_share = normal_sliding / normal_total;
    r.friction_part = fx_friction / fy;
    r.normal_part = fx_normal / fy;
    r.vertical_force = fy;
    r.width = if x_last >= x_first { x_last - x_first } else { f64::NAN };
    for (k, skin) in skins.iter().enumerate() {
        let area = inner_area(&pos[(*skin).clone()], radius[skin.start]);
        r.soil_phi_deg[k] = mobilised_phi_deg(stress[k].map(|row| row.map(|s| s / area)));
    }
    r
}

/// The mean horizontal displacement of disks `which` from `origin` (their positions when
/// the shear started, indexed from `first`); NaN when there are none.
pub(super) fn mean_dx(pos: &[Vec2], which: &[usize], origin: &[Vec2], first: usize) -> f64 {
    which.iter().map(|&q| pos[q].x - origin[q - first].x).sum::<f64>() / which.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_isotropic_stress_mobilises_no_friction_and_a_deviator_its_mohr_angle() {
        assert_eq!(mobilised_phi_deg([[-3.0, 0.0], [0.0, -3.0]]), 0.0);
        // sigma1 = 3, sigma3 = 1: sin phi = 1 / 2.
        assert!((mobilised_phi_deg([[-1.0, 0.0], [0.0, -3.0]]) - 30.0).abs() < 1e-12);
        // The same circle turned by 45 degrees: centre 2, shear 1.
        assert!((mobilised_phi_deg([[-2.0, 1.0], [1.0, -2.0]]) - 30.0).abs() < 1e-12);
        assert!(mobilised_phi_deg([[1.0, 0.0], [0.0, 1.0]]).is_nan());
    }
}
