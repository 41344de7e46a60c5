//! The wall: one bag filled as the soilbag test fills it, copied into `rows` courses of
//! `columns` bags, and the base and top plate.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::SoilbagWallConfig;
use crate::error::Result;
use crate::lab::bags::{add_bag, box_of};
use crate::lab::soilbag::build_soilbag;
use crate::math::vec2;
use crate::model::{Group, GroupId, Model, Span, Wall};

/// Where one bag of the wall is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallBag {
    /// Its course, from the base (0).
    pub row: usize,
    /// Its place in the course, from the left (0).
    pub column: usize,
    /// Its disks (soil, then skin).
    pub disks: Range<usize>,
    /// Its skin.
    pub skin: Range<usize>,
    /// Its skin's bonds.
    pub bonds: Range<usize>,
}

/// The wall as built, and where its parts are.
#[derive(Clone, Debug)]
pub struct WallModel {
    /// The model: the bags course by course from the base, each left to right, then the
    /// base and the top plate.
    pub model: Model,
    /// The bags, in the model's order.
    pub bags: Vec<WallBag>,
    /// The fixed base.
    pub base: usize,
    /// The top plate, on its servo.
    pub top: usize,
    /// The wall's width as built (m): the span of the plates' stresses.
    pub width: f64,
    /// Its height as built (m).
    pub height: f64,
    /// The mean diameter of the soil grains (m), for the servo's gain.
    pub mean_diameter: f64,
}

/// Builds the wall of `cfg` for vertical stress `sigma_v` (Pa): one bag filled as the soilbag
/// test fills it (its soil consolidated at `sigma_v`), copied course by course from the base,
/// neighbours a tenth of a bag disk's radius apart; a base under the lowest course and a top
/// plate on the highest, both reaching a wall's width beyond its faces, so that the outer
/// bags may spread.
pub fn build_wall(cfg: &SoilbagWallConfig, sigma_v: f64) -> Result<WallModel> {
    cfg.validate()?;
    let one = cfg.bag_config(sigma_v);
    let bag = build_soilbag(&one, sigma_v)?;
    let (x0, x1, y0, y1) = box_of(&bag);
    let (b, h) = (x1 - x0, y1 - y0);
    let gap = 0.1 * one.bag_disk_radius;
    let density = one.soil.density;
    let mut groups = Vec::with_capacity(2 * cfg.bags() + 1);
    for row in 0..cfg.rows {
        for column in 0..cfg.columns {
            for part in ["soil", "skin"] {
                groups.push(Group { name: format!("bag_{row}_{column}_{part}"), density });
            }
        }
    }
    groups.push(Group { name: "plates".into(), density: 0.0 });
    let mut m = Model::new(groups, cfg.pairs());
    // The soilbag test's settings: with its density scaling, the time step the soil allows
    // and the bag disks made heavy enough for it when the world is made.
    m.settings = bag.model.settings.clone();
    let mut bags = Vec::with_capacity(cfg.bags());
    for row in 0..cfg.rows {
        for column in 0..cfg.columns {
            let k = bags.len();
            let shift = vec2(column as f64 * (b + gap), row as f64 * (h + gap));
            let first_bond = m.bonds.len();
            let g = |n: usize| GroupId(n as u16);
            let (disks, skin) = add_bag(&mut m, &bag, shift, g(2 * k), g(2 * k + 1));
            bags.push(WallBag { row, column, disks, skin, bonds: first_bond..m.bonds.len() });
        }
    }
    let width = cfg.columns as f64 * b + (cfg.columns - 1) as f64 * gap;
    let height = cfg.rows as f64 * h + (cfg.rows - 1) as f64 * gap;
    let top_y = y0 + height + gap;
    let (left, right) = (x0 - width, x0 + 2.0 * width);
    let plates = GroupId(2 * cfg.bags() as u16);
    let mut wall = |name: &str, y: f64, inward| {
        let mut w = Wall::new(name, vec2(left, y), vec2(right, y), vec2(0.0, inward), plates);
        w.span = Span::Fixed(width);
        m.add_wall(w)
    };
    let base = wall("base", y0, 1.0);
    let top = wall("top", top_y, -1.0);
    m.settings.domain = (vec2(left - width, y0 - height), vec2(right + width, top_y + height));
    m.validate()?;
    Ok(WallModel { model: m, bags, base, top, width, height, mean_diameter: bag.mean_diameter })
}
