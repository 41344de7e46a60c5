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
                        let reach = radius[i] + radius[j] + margin;
                        if (pos[j] - pos[i]).norm_squared() < reach * reach {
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
            let reach = r + margin;
            if (p - wall.closest_point(p)).norm_squared() < reach * reach {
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
            let reach = radius[i] + radius[j] + margin;
            if (pos[j] - pos[i]).norm_squared() < reach * reach {
                out.push(pair_key(i, j));
            }
        }
    }
    out
}
