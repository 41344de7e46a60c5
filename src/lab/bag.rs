//! The bag: a chain of small disks bonded to their neighbours along a polyline, open (a
//! strip) or closed (a bag), overlapping (centre spacing = radius, the paper's model) or
//! not (spacing = diameter, zero reference gap); and the area a closed chain encloses.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, Error, Result};
use crate::math::{vec2, Vec2};
use crate::model::{BondParams, BondSpec, GroupId, Model};
use crate::paper;

/// Centre spacing of the bag disks.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BagSpacing {
    /// Spacing = radius: neighbours overlap by one radius (the paper's smoother bag).
    Overlapping,
    /// Spacing = diameter: neighbours just touch.
    NonOverlapping,
}

impl BagSpacing {
    /// The nominal centre spacing for disks of radius `r`.
    pub fn distance(self, r: f64) -> f64 {
        match self {
            BagSpacing::Overlapping => r,
            BagSpacing::NonOverlapping => 2.0 * r,
        }
    }

    /// Its name in files and folders: `overlapping`, `non_overlapping`.
    pub fn name(self) -> &'static str {
        match self {
            BagSpacing::Overlapping => "overlapping",
            BagSpacing::NonOverlapping => "non_overlapping",
        }
    }
}

/// What chain to build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainSpec {
    /// The polyline the disk centres follow (m).
    pub points: Vec<Vec2>,
    /// Closed loop (a bag) or open strip.
    pub closed: bool,
    /// Radius of the bag disks (m).
    pub disk_radius: f64,
    /// Spacing rule.
    pub spacing: BagSpacing,
    /// Bond parameters between neighbours.
    pub bond: BondParams,
    /// Group of the disks.
    pub group: GroupId,
}

impl ChainSpec {
    /// The paper's bag along `points`: 0.2 mm disks, overlapping, bonds kn = ks = 1e7 and
    /// strengths 400 N/m.
    pub fn paper(points: Vec<Vec2>, closed: bool, group: GroupId) -> Self {
        ChainSpec {
            points,
            closed,
            disk_radius: 0.5 * paper::BAG_DIAMETER,
            spacing: BagSpacing::Overlapping,
            bond: paper_bond(),
            group,
        }
    }
}

/// The paper's bag bond: kn = ks = 1e7 N/m/m, tensile and shear strength 400 N/m.
pub fn paper_bond() -> BondParams {
    BondParams::new(
        paper::BAG_KN,
        paper::BAG_KN / paper::KN_OVER_KS,
        paper::BAG_TENSILE_STRENGTH,
        paper::BAG_TENSILE_STRENGTH,
    )
}

/// A chain built into a model: disks `first .. first + count`, in order along the line.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// Index of the first disk.
    pub first: usize,
    /// Number of disks.
    pub count: usize,
    /// Actual centre spacing (m): the nominal one adjusted to fit the line's length.
    pub spacing: f64,
    /// Closed loop?
    pub closed: bool,
    /// Index of the first bond in the model.
    pub first_bond: usize,
    /// Number of bonds.
    pub bonds: usize,
    /// Length of the line (m).
    pub length: f64,
}

impl Chain {
    /// The disk indices in order.
    pub fn disks(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.count
    }

    /// The bond indices in order (bond k joins disk k and k + 1 of the chain).
    pub fn bond_range(&self) -> std::ops::Range<usize> {
        self.first_bond..self.first_bond + self.bonds
    }

    /// The stiffness of the strip in tension, `kn x spacing` (N/m): the bonds are springs in
    /// series, each carrying the whole tension over one spacing.
    pub fn analytic_stiffness(&self, bond: &BondParams) -> f64 {
        bond.kn * self.spacing
    }
}

/// Builds the chain of `spec` into `model` and returns where it is.
pub fn add_chain(model: &mut Model, spec: &ChainSpec) -> Result<Chain> {
    check_positive("bag.disk_radius", spec.disk_radius)?;
    spec.bond.validate("bag.bond")?;
    let min_points = if spec.closed { 3 } else { 2 };
    if spec.points.len() < min_points {
        return Err(Error::invalid("bag.points", spec.points.len(), format!("at least {min_points} points")));
    }
    let mut pts = spec.points.clone();
    if spec.closed {
        pts.push(spec.points[0]);
    }
    let seg_len: Vec<f64> = pts.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let length: f64 = seg_len.iter().sum();
    let nominal = spec.spacing.distance(spec.disk_radius);
    let intervals = (length / nominal).round().max(1.0) as usize;
    let spacing = length / intervals as f64;
    let count = if spec.closed { intervals } else { intervals + 1 };
    if spec.closed && count < 3 {
        return Err(Error::invalid("bag.points", format!("a loop {length} m long"), "a loop of at least three disks"));
    }
    let first = model.particles.len();
    let (mut seg, mut seg_start) = (0usize, 0.0f64);
    for k in 0..count {
        let s = k as f64 * spacing;
        while seg + 1 < seg_len.len() && s > seg_start + seg_len[seg] {
            seg_start += seg_len[seg];
            seg += 1;
        }
        let t = ((s - seg_start) / seg_len[seg]).clamp(0.0, 1.0);
        let p = pts[seg] + t * (pts[seg + 1] - pts[seg]);
        model.add_disk(p, spec.disk_radius, spec.group);
    }
    let first_bond = model.bonds.len();
    let n_bonds = if spec.closed { count } else { count - 1 };
    for k in 0..n_bonds {
        let (i, j) = (first + k, first + (k + 1) % count);
        model.bonds.push(BondSpec { i, j, params: spec.bond });
    }
    Ok(Chain { first, count, spacing, closed: spec.closed, first_bond, bonds: n_bonds, length })
}

/// The polyline of a rectangle `b` wide and `h` high centred at `centre`, with corners
/// rounded to `corner_radius` (each corner arc split into `arc_points` pieces), walked
/// anticlockwise from the middle of the bottom side. Rounded corners keep disks two apart
/// in the chain from being pressed into each other at a sharp corner.
pub fn rounded_rectangle(centre: Vec2, b: f64, h: f64, corner_radius: f64, arc_points: usize) -> Vec<Vec2> {
    let rc = corner_radius.min(0.5 * b).min(0.5 * h);
    let (hx, hy) = (0.5 * b - rc, 0.5 * h - rc);
    let corners = [(hx, -hy, -0.5), (hx, hy, 0.0), (-hx, hy, 0.5), (-hx, -hy, 1.0)];
    let mut out = vec![centre + vec2(0.0, -0.5 * h)];
    for (cx, cy, start) in corners {
        for k in 0..=arc_points {
            let a = std::f64::consts::PI * (start + 0.5 * k as f64 / arc_points as f64);
            out.push(centre + vec2(cx + rc * a.cos(), cy + rc * a.sin()));
        }
    }
    out
}

/// The area inside the inner surface of a closed chain of disks of radius `rb` whose
/// centres are `pos` (m²): the centre polygon's area less a band `rb` wide along it
/// (Steiner's formula for a convex curve, `A - L rb + pi rb²`). The scallops between
/// neighbouring disks (13 µm deep for the paper's overlapping bag) are not counted.
pub fn inner_area(pos: &[Vec2], rb: f64) -> f64 {
    let (area, perimeter) = centre_polygon(pos);
    area - perimeter * rb + PI * rb * rb
}

/// The area (m²) and perimeter (m) of the closed polygon through the centres `pos`.
pub fn centre_polygon(pos: &[Vec2]) -> (f64, f64) {
    let n = pos.len();
    let (mut twice_area, mut perimeter) = (0.0, 0.0);
    for k in 0..n {
        let (a, b) = (pos[k], pos[(k + 1) % n]);
        twice_area += a.x * b.y - b.x * a.y;
        perimeter += (b - a).norm();
    }
    (0.5 * twice_area.abs(), perimeter)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{soil_model, SOIL};

    #[test]
    fn strip_has_the_spacing_asked_for() {
        let mut m = soil_model(1e7, 1e7, 0.0, 2160.0);
        let spec = ChainSpec::paper(vec![vec2(0.0, 0.0), vec2(0.01, 0.0)], false, SOIL);
        let c = add_chain(&mut m, &spec).unwrap();
        assert_eq!(c.count, 101);
        assert_eq!(c.bonds, 100);
        assert!((c.spacing - 1e-4).abs() < 1e-15);
        assert!((m.particles.pos[100].x - 0.01).abs() < 1e-15);
        assert!((c.analytic_stiffness(&spec.bond) - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn closed_bag_wraps_around_and_rounds_its_corners() {
        let mut m = soil_model(1e7, 1e7, 0.0, 2160.0);
        let poly = rounded_rectangle(vec2(0.0, 0.0), 0.2, 0.1, 0.01, 8);
        let c = add_chain(&mut m, &ChainSpec::paper(poly, true, SOIL)).unwrap();
        assert_eq!(c.bonds, c.count);
        let expected = 2.0 * (0.2 + 0.1) - 8.0 * 0.01 + 2.0 * std::f64::consts::PI * 0.01;
        assert!((c.length - expected).abs() / expected < 1e-3, "{} vs {expected}", c.length);
        let last = m.bonds.last().unwrap();
        assert_eq!((last.i, last.j), (c.first + c.count - 1, c.first));
    }

    #[test]
    fn inner_area_of_a_chain_round_a_circle() {
        // Disks of radius rb centred on a circle of radius R: the inner surface is the
        // circle of radius R - rb (up to the polygon's chords).
        let (big, rb) = (0.05, 1e-4);
        let pos: Vec<Vec2> = (0..4000)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / 4000.0;
                vec2(big * a.cos(), big * a.sin())
            })
            .collect();
        let exact = PI * (big - rb).powi(2);
        assert!((inner_area(&pos, rb) - exact).abs() / exact < 1e-6);
    }
}
