//! Neighbour search: a cell grid that lists every pair of disks whose surfaces are closer
//! than a margin, and every disk closer than the margin to a wall.

use crate::contact::store::pair_key;
use crate::math::Vec2;
use crate::model::Wall;

/// A uniform cell grid over the disks, reused between rebuilds to avoid allocation.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

impl CellGrid {
    /// Appends to `out` the sorted keys `(i << 32) | j`, `i < j`, of every pair whose surface
    /// gap `|x_i - x_j| - r_i - r_j` is below `margin`.
    pub fn pairs_within(&mut self, pos: &[Vec2], radius: &[f64], margin: f64, out: &mut Vec<u64>) {
        out.clear();
        let n = pos.len();
        if n < 2 {
            return;
        }
        let rmax = radius.iter().cloned().fold(0.0, f64::max);
        let cell = 2.0 * rmax + margin;
        let (mut lo, mut hi) = (pos[0], pos[0]);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Cap the cell count so that a few far-flung disks cannot exhaust memory.
        let span = (hi - lo).max();
        let cell = cell.max(span / 4096.0);
        let nx = ((hi.x - lo.x) / cell) as usize + 1;
        let ny = ((hi.y - lo.y) / cell) as usize + 1;
        let ncell = nx * ny;
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for p in pos {
            let cx = (((p.x - lo.x) / cell) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) / cell) as usize).min(ny - 1);
            let c = cy * nx + cx;
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..ncell]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[self.fill[c as usize] as usize] = i as u32;
            self.fill[c as usize] += 1;
        }
        // The keys come out grouped by `i` in increasing order, so sorting each disk's few
        // partners sorts the whole list.
        for i in 0..n {
            let first = out.len();
            let c = self.cell_of[i] as usize;
            let (cx, cy) = ((c % nx) as isize, (c / nx) as isize);
            for dy in -1..=1isize {
                let y = cy + dy;
                if y < 0 || y >= ny as isize {
                    continue;
                }
                for dx in -1..=1isize {
                    let x = cx + dx;
                    if x < 0 || x >= nx as isize {
                        continue;
                    }
                    let c2 = y as usize * nx + x as usize;
                    for &j in &self.sorted[self.cell_start[c2] as usize..self.cell_start[c2 + 1] as usize] {
                        let j = j as usize;
                        if j <= i {
                            continue;
                        }
                        if disks_within(pos[i], radius[i], pos[j], radius[j], margin) {
                            out.push(pair_key(i, j));
                        }
                    }
                }
            }
            out[first..].sort_unstable();
        }
    }
}

/// The sorted keys `(wall << 32) | i` of every disk whose surface is closer than `margin`
/// to a wall.
pub fn wall_pairs_within(walls: &[Wall], pos: &[Vec2], radius: &[f64], margin: f64, out: &mut Vec<u64>) {
    out.clear();
    for (w, wall) in walls.iter().enumerate() {
        for (i, (&p, &r)) in pos.iter().zip(radius).enumerate() {
            if disk_near_wall(wall, p, r, margin) {
                out.push(pair_key(w, i));
            }
        }
    }
}

/// Every pair within `margin` by checking all pairs: the check for [`CellGrid`].
pub fn brute_force_pairs(pos: &[Vec2], radius: &[f64], margin: f64) -> Vec<u64> {
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            if disks_within(pos[i], radius[i], pos[j], radius[j], margin) {
                out.push(pair_key(i, j));
            }
        }
    }
    out
}

/// Whether the surface gap of two disks is below `margin`.
#[inline]
pub fn disks_within(xi: Vec2, ri: f64, xj: Vec2, rj: f64, margin: f64) -> bool {
    let reach = ri + rj + margin;
    (xj - xi).norm_squared() < reach * reach
}

/// Whether a disk's surface is closer than `margin` to a wall.
#[inline]
pub fn disk_near_wall(wall: &Wall, x: Vec2, r: f64, margin: f64) -> bool {
    let reach = r + margin;
    (x - wall.closest_point(x)).norm_squared() < reach * reach
}

/// What a neighbour list with a skin keeps of the disks and walls as they were when it was
/// built, to tell when it must be built again: when a pair outside it could touch. A gap
/// closes by at most both disks' displacements and radius growths, or one disk's and a
/// wall's displacement (every point of a segment moves by at most the larger of its ends'
/// displacements, so a wall lengthened or turned counts too). Both engines use it for their
/// candidate pairs.
#[derive(Clone, Debug, Default)]
pub struct SkinCheck {
    skin: f64,
    ref_pos: Vec<Vec2>,
    ref_radius: Vec<f64>,
    ref_walls: Vec<[Vec2; 2]>,
    /// The largest growth of a radius since the build (radii change only between steps,
    /// e.g. while a specimen is packed by radius expansion).
    growth: f64,
    /// The largest squared displacement of a disk from the build, kept up to date by the
    /// integration ([`SkinCheck::record`]) so that no separate pass over the disks is needed.
    max_disp2: f64,
    /// Set when the disks may have been changed between steps: displacement and growth are
    /// then recomputed from the disks.
    stale: bool,
}

impl SkinCheck {
    /// A check for lists of pairs closer than `skin`; it asks for a build at once.
    pub fn new(skin: f64) -> Self {
        SkinCheck { skin, ..Default::default() }
    }

    /// The skin (m).
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Marks the disks as possibly changed between steps (moved, resized).
    pub fn mark_stale(&mut self) {
        self.stale = true;
    }

    /// The positions at the build, for the integration to measure displacements from; empty
    /// when they are missing or stale (a build is due anyway, or a recomputation).
    pub fn ref_pos(&self, n: usize) -> &[Vec2] {
        if self.ref_pos.len() == n && !self.stale {
            &self.ref_pos
        } else {
            &[]
        }
    }

    /// The largest squared displacement recorded since the build.
    pub fn max_disp2(&self) -> f64 {
        self.max_disp2
    }

    /// Records the largest squared displacement from [`SkinCheck::ref_pos`] since the build.
    pub fn record(&mut self, max_disp2: f64) {
        self.max_disp2 = max_disp2;
    }

    /// Whether a pair outside a list built at the recorded state could touch now.
    pub fn needs_rebuild(&mut self, pos: &[Vec2], radius: &[f64], walls: &[Wall]) -> bool {
        if self.ref_pos.len() != pos.len() || self.ref_walls.len() != walls.len() {
            return true;
        }
        if self.stale {
            self.max_disp2 = pos.iter().zip(&self.ref_pos).map(|(a, b)| (a - b).norm_squared()).fold(0.0, f64::max);
            self.growth = radius.iter().zip(&self.ref_radius).map(|(r, r0)| r - r0).fold(0.0, f64::max);
            self.stale = false;
        }
        let max_wall2 = walls
            .iter()
            .zip(&self.ref_walls)
            .map(|(w, [a, b])| (w.a - a).norm_squared().max((w.b - b).norm_squared()))
            .fold(0.0, f64::max);
        let (d, dw) = (self.max_disp2.sqrt() + self.growth, max_wall2.sqrt());
        2.0 * d >= self.skin || d + dw >= self.skin
    }

    /// Records the state a list is built at now.
    pub fn reset(&mut self, pos: &[Vec2], radius: &[f64], walls: &[Wall]) {
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(pos);
        self.ref_radius.clear();
        self.ref_radius.extend_from_slice(radius);
        self.ref_walls.clear();
        self.ref_walls.extend(walls.iter().map(|wall| [wall.a, wall.b]));
        self.growth = 0.0;
        self.max_disp2 = 0.0;
        self.stale = false;
    }
}
