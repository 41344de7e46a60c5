//! Neighbour search: a cell grid that lists every pair of disks whose surfaces are closer
//! than a margin, and every disk closer than the margin to a wall.

use crate::contact::store::pair_key;
use crate::math::Vec2;
use crate::model::Wall;

/// A uniform cell grid over the disks, reused between rebuilds to avoid allocation.
///
/// When the radii fall in two classes far apart (a soilbag: bag disks a tenth of the grains'
/// size), one grid sized for the largest disks puts dozens of small disks in every cell, and
/// each small disk is checked against all of them. The grid then uses two: one of small
/// cells over the small disks, for small-small pairs, and one of large cells over the large
/// disks, for the pairs with a large disk (a small disk looks for its large partners in it).
/// The pairs found are the same; they are sorted at the end.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
    small: Cells,
    large: Cells,
    members: Vec<u32>,
    unsorted: Vec<u64>,
    bucket: Vec<u32>,
}

/// A cell grid over some of the disks.
#[derive(Clone, Debug, Default)]
struct Cells {
    lo: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
}

impl Cells {
    /// Builds the grid over the disks `members` (not empty) with cells of at least `cell`.
    fn build(&mut self, pos: &[Vec2], members: &[u32], cell: f64) {
        let (mut lo, mut hi) = (pos[members[0] as usize], pos[members[0] as usize]);
        for &i in members {
            lo = lo.inf(&pos[i as usize]);
            hi = hi.sup(&pos[i as usize]);
        }
        // Cap the cell count so that a few far-flung disks cannot exhaust memory, and at 16
        // cells a member: small disks strung along a bag's outline leave most of a fine grid
        // empty, and clearing and summing those cells would cost more than the search.
        let (span, ext) = ((hi - lo).max(), hi - lo);
        let sparse = (ext.x * ext.y / (16.0 * members.len() as f64)).sqrt();
        self.cell = cell.max(span / 4096.0).max(sparse);
        self.lo = lo;
        self.nx = ((hi.x - lo.x) / self.cell) as usize + 1;
        self.ny = ((hi.y - lo.y) / self.cell) as usize + 1;
        let ncell = self.nx * self.ny;
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        for &i in members {
            let c = self.cell_index(pos[i as usize]);
            self.start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..ncell]);
        self.items.clear();
        self.items.resize(members.len(), 0);
        for &i in members {
            let c = self.cell_index(pos[i as usize]);
            self.items[self.fill[c] as usize] = i;
            self.fill[c] += 1;
        }
    }

    /// The cell of `p`, clamped to the grid (a point outside it is given the nearest cell,
    /// whose neighbours hold every member closer than a cell to it).
    #[inline]
    fn coords(&self, p: Vec2) -> (usize, usize) {
        let cx = (((p.x - self.lo.x) / self.cell) as usize).min(self.nx - 1);
        let cy = (((p.y - self.lo.y) / self.cell) as usize).min(self.ny - 1);
        (cx, cy)
    }

    #[inline]
    fn cell_index(&self, p: Vec2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.nx + cx
    }

    /// Calls `f` with every member in the 3 x 3 cells around `p`'s.
    #[inline]
    fn near(&self, p: Vec2, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.coords(p);
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.nx - 1));
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            let row = y * self.nx;
            let (a, b) = (self.start[row + x0] as usize, self.start[row + x1 + 1] as usize);
            for &j in &self.items[a..b] {
                f(j as usize);
            }
        }
    }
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
        let rmin = radius.iter().cloned().fold(f64::INFINITY, f64::min);
        // Two classes, split at the geometric mean of the extreme radii, when the small
        // disks are at most a third of the largest.
        let split = (rmin * rmax).sqrt();
        let small_max = radius.iter().cloned().filter(|&r| r <= split).fold(0.0, f64::max);
        if small_max > 0.0 && 3.0 * small_max < rmax {
            self.pairs_two_grids(pos, radius, margin, split, (small_max, rmax), out);
            return;
        }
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

    /// [`CellGrid::pairs_within`] with a grid for the disks of radius up to `split` (the
    /// largest of them `small_max`) and one for the others (up to `rmax`).
    fn pairs_two_grids(
        &mut self,
        pos: &[Vec2],
        radius: &[f64],
        margin: f64,
        split: f64,
        (small_max, rmax): (f64, f64),
        out: &mut Vec<u64>,
    ) {
        let n = pos.len();
        self.members.clear();
        self.members.extend((0..n as u32).filter(|&i| radius[i as usize] <= split));
        self.small.build(pos, &self.members, 2.0 * small_max + margin);
        self.members.clear();
        self.members.extend((0..n as u32).filter(|&i| radius[i as usize] > split));
        // A cell of the large grid spans any pair with a large disk in it.
        self.large.build(pos, &self.members, 2.0 * rmax + margin);
        let (small, large, unsorted) = (&self.small, &self.large, &mut self.unsorted);
        unsorted.clear();
        for i in 0..n {
            let (xi, ri) = (pos[i], radius[i]);
            if ri <= split {
                small.near(xi, |j| {
                    if j > i && disks_within(xi, ri, pos[j], radius[j], margin) {
                        unsorted.push(pair_key(i, j));
                    }
                });
                // Every pair of a small and a large disk is found here, from the small one.
                large.near(xi, |j| {
                    if disks_within(xi, ri, pos[j], radius[j], margin) {
                        unsorted.push(pair_key(i.min(j), i.max(j)));
                    }
                });
            } else {
                large.near(xi, |j| {
                    if j > i && disks_within(xi, ri, pos[j], radius[j], margin) {
                        unsorted.push(pair_key(i, j));
                    }
                });
            }
        }
        // Sort: a bucket per first disk (linear), then each disk's few partners.
        self.bucket.clear();
        self.bucket.resize(n + 1, 0);
        for &key in unsorted.iter() {
            self.bucket[(key >> 32) as usize + 1] += 1;
        }
        for i in 0..n {
            self.bucket[i + 1] += self.bucket[i];
        }
        out.resize(unsorted.len(), 0);
        for &key in unsorted.iter() {
            let slot = &mut self.bucket[(key >> 32) as usize];
            out[*slot as usize] = key;
            *slot += 1;
        }
        // `bucket[i]` is now the end of disk i's partners.
        let mut start = 0;
        for i in 0..n {
            let end = self.bucket[i] as usize;
            if end - start > 1 {
                out[start..end].sort_unstable();
            }
            start = end;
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
