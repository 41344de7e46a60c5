//! The soilbag's compression as the driver runs it (docs/MODEL.md §4.4): what it builds,
//! what a record holds (the bag's geometry, tensions and mobilised stress ratio), the first
//! break and the end after it, and where the progress expects that end.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::build::{build_soilbag, SoilbagModel};
use super::records::{SoilbagRecord, TensionSnapshot};
use super::SoilbagConfig;
use crate::dynamics::World;
use crate::error::Result;
use crate::lab::bag::{centre_polygon, inner_area, Chain};
use crate::lab::compression::{CompressionTest, PlannedEnd, Point, Schedule, Specimen};
use crate::math::vec2;
use crate::model::BoxWalls;

/// After the first break the compression goes on until sigma1 has fallen this fraction
/// below its peak (or `post_break_strain` more).
pub const POST_BREAK_DROP: f64 = 0.1;

/// The strain a compression is expected to run after its first break, for estimates: with
/// the presets' dashpots sigma1 falls [`POST_BREAK_DROP`] below its peak 0 to 0.008 of
/// strain after the first break (the quasi-static study's runs), so the run seldom goes on to
/// its `post_break_strain` (0.1 at the presets).
pub const EXPECTED_POST_BREAK_STRAIN: f64 = 0.01;

/// The strain over which the progress bar extrapolates the bag's largest tension to the
/// bond strength, to estimate where the first break (and so the end of the run) will be.
pub const EXPECTED_BREAK_BASE_STRAIN: f64 = 0.05;

/// Where the bag is in a model, and what the records measure it with.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Built {
    pub(super) chain: Option<Chain>,
    pub(super) n_soil: usize,
    pub(super) n_left_out: usize,
    pub(super) porosity: f64,
    pub(super) mean_diameter: f64,
    /// Area of the soil grains (m²).
    pub(super) soil_area: f64,
    /// Radius of the bag disks (m).
    pub(super) bag_disk_radius: f64,
}

impl Built {
    fn bonds(&self) -> Range<usize> {
        self.chain.map(|c| c.bond_range()).unwrap_or(0..0)
    }

    /// The record of `w`'s present state with the stresses `sigma` (Pa) given.
    fn record(&self, w: &World, walls: BoxWalls, step: u64, strain: f64, sigma1: f64, sigma2: f64) -> SoilbagRecord {
        let (b, h) = (w.wall_span(walls.top), w.wall_span(walls.left));
        let mut r = SoilbagRecord {
            step,
            time_s: step as f64 * w.dt(),
            axial_strain: strain,
            sigma1_kpa: sigma1 / 1e3,
            sigma2_kpa: sigma2 / 1e3,
            deviator_kpa: 0.5 * (sigma1 - sigma2) / 1e3,
            bag_b_m: b,
            bag_h_m: h,
            porosity: 1.0 - self.soil_area / (b * h),
            mobilised_k: sigma1 / sigma2,
            unbalanced_force_ratio: w.unbalanced_force_ratio(),
            bonds_broken: w.bonds.breaks.len(),
            ..SoilbagRecord::default()
        };
        let Some(chain) = self.chain else { return r };
        let p = &w.particles;
        r.porosity = 1.0 - self.soil_area / inner_area(&p.pos[chain.disks()], self.bag_disk_radius);
        let centre = p.pos[chain.disks()].iter().fold(vec2(0.0, 0.0), |a, x| a + x) / chain.count as f64;
        let (mut sum, mut intact) = (0.0, 0usize);
        let (mut min, mut max) = (f64::INFINITY, 0.0f64);
        // The bond nearest the vertical (bottom, top) or horizontal (right, left) line through
        // the centre on each side: (distance off the line, tension).
        let mut mid = [(f64::INFINITY, 0.0); 4];
        for bond in self.bonds() {
            let t = w.bonds.tension(bond);
            max = max.max(t);
            if !w.bonds.broken[bond] {
                sum += t;
                intact += 1;
                min = min.min(t);
            }
            let m = 0.5 * (p.pos[w.bonds.i[bond] as usize] + p.pos[w.bonds.j[bond] as usize]) - centre;
            let (side, off) = if m.y.abs() * r.bag_b_m > m.x.abs() * r.bag_h_m {
                (if m.y < 0.0 { 0 } else { 2 }, m.x.abs())
            } else {
                (if m.x > 0.0 { 1 } else { 3 }, m.y.abs())
            };
            if off < mid[side].0 {
                mid[side] = (off, t);
            }
        }
        r.mean_tension_n_per_m = if intact > 0 { sum / intact as f64 } else { 0.0 };
        r.min_tension_n_per_m = if intact > 0 { min } else { 0.0 };
        r.max_tension_n_per_m = max;
        [r.tension_bottom_n_per_m, r.tension_right_n_per_m, r.tension_top_n_per_m, r.tension_left_n_per_m] =
            mid.map(|m| m.1);
        let soil_yy = sigma1 + (r.tension_left_n_per_m + r.tension_right_n_per_m) / b;
        let soil_xx = sigma2 + (r.tension_top_n_per_m + r.tension_bottom_n_per_m) / h;
        r.mobilised_k = soil_yy / soil_xx;
        r
    }

    fn snapshot(&self, w: &World, strain: f64) -> TensionSnapshot {
        let p = &w.particles;
        TensionSnapshot {
            axial_strain: strain,
            tension: self.bonds().map(|b| w.bonds.tension(b)).collect(),
            midpoints: self
                .bonds()
                .map(|b| {
                    let m = 0.5 * (p.pos[w.bonds.i[b] as usize] + p.pos[w.bonds.j[b] as usize]);
                    (m.x, m.y)
                })
                .collect(),
        }
    }
}

/// sigma1 and sigma2 (kPa) averaged over the strain window `(end - window, end]` of the
/// records, each record standing for the strain since the one before it.
pub(super) fn window_mean(records: &[SoilbagRecord], end: f64, window: f64) -> (f64, f64) {
    let (mut s1, mut s2, mut weight) = (0.0, 0.0, 0.0);
    for pair in records.windows(2) {
        let (from, to) = (pair[0].axial_strain.max(end - window), pair[1].axial_strain.min(end));
        if to > from {
            s1 += pair[1].sigma1_kpa * (to - from);
            s2 += pair[1].sigma2_kpa * (to - from);
            weight += to - from;
        }
    }
    if weight > 0.0 {
        (s1 / weight, s2 / weight)
    } else {
        let r = records.last().copied().unwrap_or_default();
        (r.sigma1_kpa, r.sigma2_kpa)
    }
}

/// The soilbag test's own driver state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct BagState {
    pub(super) built: Built,
    pub(super) snapshots: Vec<TensionSnapshot>,
    pub(super) break_step: Option<u64>,
    pub(super) peak_sigma1: f64,
}

/// The compression of a soilbag at one pressure, as the driver runs it.
pub(super) struct BagCompression<'a> {
    pub(super) cfg: &'a SoilbagConfig,
    pub(super) sigma2: f64,
}

impl BagCompression<'_> {
    /// The strain the run is expected to go on after its first break.
    fn expected_post_break(&self) -> f64 {
        self.cfg.post_break_strain.min(EXPECTED_POST_BREAK_STRAIN)
    }

    /// Axial strain per step at the platen speed `v` of a specimen `h0` high.
    fn strain_per_step(h0: f64, v: f64, dt: f64) -> f64 {
        2.0 * v * dt / h0
    }
}

impl CompressionTest for BagCompression<'_> {
    type Built = SoilbagModel;
    type State = BagState;
    type Record = SoilbagRecord;
    type Row = SoilbagRecord;

    fn build(&self) -> Result<Specimen<SoilbagModel>> {
        let built = build_soilbag(self.cfg, self.sigma2)?;
        Ok(Specimen {
            model: built.model.clone(),
            walls: built.walls,
            servo: self.cfg.servo(self.sigma2, built.mean_diameter),
            target: self.sigma2,
            built,
        })
    }

    fn start(&self, built: SoilbagModel, w: &World, walls: BoxWalls, at: &Point, _: u64) -> (BagState, SoilbagRecord) {
        let info = Built {
            chain: built.chain,
            n_soil: built.n_soil,
            n_left_out: built.n_left_out,
            porosity: built.porosity,
            mean_diameter: built.mean_diameter,
            soil_area: w.particles.area_of(0..built.n_soil),
            bag_disk_radius: self.cfg.bag_disk_radius,
        };
        let start = info.record(w, walls, 0, 0.0, at.sigma1, at.sigma2);
        let snapshots = vec![info.snapshot(w, 0.0)];
        (BagState { built: info, snapshots, break_step: None, peak_sigma1: 0.0 }, start)
    }

    fn schedule(&self, h0: f64, v: f64, dt: f64) -> Schedule {
        let strain_per_step = Self::strain_per_step(h0, v, dt);
        Schedule {
            record_steps: ((self.cfg.loading.record_strain / strain_per_step).round() as u64).max(1),
            max_steps: (self.cfg.max_strain / strain_per_step).ceil() as u64,
        }
    }

    /// The first break: a record there (so the strength's window ends on it), the tension
    /// at breakage, and the end [`SoilbagConfig::post_break_strain`] later; before it, the
    /// tension every [`SoilbagConfig::snapshot_strain`].
    fn after_step(&self, st: &mut BagState, w: &World, at: &Point, stop: &mut u64) -> bool {
        let (k, strain, strain_per_step) = (at.step, at.strain, at.strain_per_step);
        let first_break = st.break_step.is_none() && !w.bonds.breaks.is_empty();
        if first_break {
            st.break_step = Some(k);
            // Until the first break the last step is the schedule's.
            *stop = (k + (self.cfg.post_break_strain / strain_per_step).ceil() as u64).min(*stop);
            // The tension at breakage: this step's forces, with the bonds that just broke at
            // the force that broke them.
            let mut at_break = st.built.snapshot(w, strain);
            for b in &w.bonds.breaks {
                if let Some(k) = st.built.bonds().position(|x| x == b.bond) {
                    at_break.tension[k] = -b.normal_force;
                }
            }
            st.snapshots.push(at_break);
        }
        let snapshot_steps = ((self.cfg.snapshot_strain / strain_per_step).round() as u64).max(1);
        if k % snapshot_steps == 0 && st.break_step.is_none() && st.built.chain.is_some() {
            st.snapshots.push(st.built.snapshot(w, strain));
        }
        first_break
    }

    fn record(&self, st: &BagState, w: &World, walls: BoxWalls, at: &Point) -> SoilbagRecord {
        let mut r = st.built.record(w, walls, at.step, at.strain, at.sigma1, at.sigma2);
        r.set_energy((&at.energy).into());
        r
    }

    /// After the first break, the end once sigma1 has fallen [`POST_BREAK_DROP`] below its
    /// peak.
    fn recorded(&self, st: &mut BagState, rec: &SoilbagRecord, k: u64, stop: &mut u64) {
        st.peak_sigma1 = st.peak_sigma1.max(rec.sigma1_kpa);
        if st.break_step.is_some() && rec.sigma1_kpa < (1.0 - POST_BREAK_DROP) * st.peak_sigma1 {
            *stop = k;
        }
    }

    fn row(&self, r: &SoilbagRecord) -> SoilbagRecord {
        *r
    }

    fn omitted_columns(&self) -> &'static [&'static str] {
        if self.cfg.with_bag {
            &[]
        } else {
            &super::records::BAG_ONLY_COLUMNS
        }
    }

    /// Slowed by [`SlowNearBreak::rate_divisor`] once the largest tension reaches
    /// [`SlowNearBreak::at_tension_fraction`] of the strength, before the first break.
    ///
    /// [`SlowNearBreak::rate_divisor`]: super::SlowNearBreak::rate_divisor
    /// [`SlowNearBreak::at_tension_fraction`]: super::SlowNearBreak::at_tension_fraction
    fn slow_down(&self, st: &BagState, rec: &SoilbagRecord) -> Option<u32> {
        let s = self.cfg.slow_near_break?;
        (st.break_step.is_none() && rec.max_tension_n_per_m >= s.at_tension_fraction * self.cfg.bond.tensile_strength)
            .then_some(s.rate_divisor)
    }

    fn measured(&self, st: &BagState) -> bool {
        st.break_step.is_some()
    }

    fn stresses_kpa(&self, r: &SoilbagRecord) -> (f64, f64) {
        (r.sigma1_kpa, r.sigma2_kpa)
    }

    /// Before the first break: where the bag's largest tension, fitted by a line over its
    /// last [`EXPECTED_BREAK_BASE_STRAIN`] of strain (the largest of a thousand bonds is
    /// noisy), reaches the bond strength, plus the run after the break.
    fn expected_end_strain(&self, st: &BagState, records: &[SoilbagRecord]) -> Option<f64> {
        if st.break_step.is_some() || !self.cfg.with_bag {
            return None;
        }
        let last = records.last()?;
        let from = last.axial_strain - EXPECTED_BREAK_BASE_STRAIN;
        if records.first()?.axial_strain > from {
            return None;
        }
        let points: Vec<(f64, f64)> = records
            .iter()
            .rev()
            .take_while(|r| r.axial_strain >= from)
            .map(|r| (r.axial_strain, r.max_tension_n_per_m))
            .collect();
        let (intercept, slope, _) = crate::fit::fit_line(&points);
        let strength = self.cfg.bond.tensile_strength;
        (slope > 0.0).then(|| {
            // Not clamp: a short test may already be past its max_strain.
            let at_break = ((strength - intercept) / slope).min(self.cfg.max_strain).max(last.axial_strain);
            at_break + self.expected_post_break()
        })
    }

    /// The first break where the bag's centre line, its height following the platens and
    /// the area it encloses kept, has stretched by the bonds' strength over the strip's
    /// stiffness; then [`EXPECTED_POST_BREAK_STRAIN`] (or `post_break_strain`, if less). An
    /// upper estimate: it leaves out the tension the consolidation leaves and the friction
    /// that makes the tension uneven (at the paper preset it says 0.45, where the bag broke at
    /// 0.36-0.42).
    fn planned_end_strain(&self, built: &SoilbagModel) -> Option<PlannedEnd> {
        let chain = built.chain?;
        let pos = &built.model.particles.pos[chain.disks()];
        let (area, l0) = centre_polygon(pos);
        let (lo, hi) = pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.y), b.max(p.y)));
        // The centre line's height follows the platens, a disk radius inside each.
        let (hc, gap) = (hi - lo, hi - lo + 2.0 * self.cfg.bag_disk_radius);
        let stretch = self.cfg.bond.tensile_strength / chain.analytic_stiffness(&self.cfg.bond);
        let b = stretch_strain(area, l0, hc, gap, stretch, self.cfg.max_strain)?;
        // The slowing starts where the stretch is that fraction of the break's.
        let slowed_from = self.cfg.slow_near_break.and_then(|s| {
            let from = stretch_strain(area, l0, hc, gap, s.at_tension_fraction * stretch, self.cfg.max_strain)?;
            Some((from, s.rate_divisor))
        });
        let slowed = match slowed_from {
            Some((from, n)) => format!(", slowed {n} times from near strain {from:.2}"),
            None => String::new(),
        };
        Some(PlannedEnd {
            strain: b + self.expected_post_break(),
            slowed_from,
            how: format!(
                "to a first break near strain {b:.2}, where the bag stretched at constant area reaches {:.0}% (its \
                 strength over its stiffness){slowed}, then {} more (sigma1 falls a tenth within it; at most {})",
                100.0 * stretch,
                self.expected_post_break(),
                self.cfg.post_break_strain
            ),
        })
    }

    fn status(&self, r: &SoilbagRecord, strain: f64) -> String {
        format!(
            "strain {:.3}, sigma1 = {:.1} kPa, sigma2 = {:.1} kPa, max T = {:.0} N/m",
            strain, r.sigma1_kpa, r.sigma2_kpa, r.max_tension_n_per_m
        )
    }
}

/// The axial strain at which a closed line enclosing `area` with length `l0`, `hc` high, has
/// stretched by `stretch` when its height shrinks by `gap` per unit strain and the area it
/// encloses is kept, its extra width the area over the height; `None` if not by `max_strain`.
/// Its length grows by twice the change of width plus height.
fn stretch_strain(area: f64, l0: f64, hc: f64, gap: f64, stretch: f64, max_strain: f64) -> Option<f64> {
    let excess = |e: f64| {
        let h = hc - e * gap;
        let l = l0 + 2.0 * ((area / h - area / hc) + (h - hc));
        l / l0 - 1.0 - stretch
    };
    let (mut a, mut b) = (0.0, max_strain);
    if excess(b) < 0.0 {
        return None;
    }
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if excess(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(strain: f64, s1: f64) -> SoilbagRecord {
        SoilbagRecord { axial_strain: strain, sigma1_kpa: s1, sigma2_kpa: 0.5 * s1, ..Default::default() }
    }

    #[test]
    fn a_rectangle_at_constant_area_stretches_by_twice_its_change_of_width_and_height() {
        // 0.2 x 0.1 m, perimeter 0.6 m, its height following the platens (gap = hc): at
        // strain e, h = 0.1 (1 - e), w = 0.02 / h, so 40% stretch is 0.2/x + 0.1 x = 0.42
        // with x = 1 - e: x = (0.42 - sqrt(0.42^2 - 0.08)) / 0.2.
        let e = stretch_strain(0.02, 0.6, 0.1, 0.1, 0.4, 0.9).unwrap();
        let x = (0.42 - (0.42f64 * 0.42 - 0.08).sqrt()) / 0.2;
        assert!((e - (1.0 - x)).abs() < 1e-12, "{e} against {}", 1.0 - x);
        // No stretch needs no strain; one it cannot reach by max_strain gives none.
        assert!(stretch_strain(0.02, 0.6, 0.1, 0.1, 0.0, 0.9).unwrap() < 1e-12);
        assert_eq!(stretch_strain(0.02, 0.6, 0.1, 0.1, 0.4, 0.3), None);
    }

    #[test]
    fn the_strength_window_weights_each_record_by_its_strain() {
        // Records every 0.01 of strain, the break record 0.004 after the last regular one.
        let r = [rec(0.0, 0.0), rec(0.01, 10.0), rec(0.02, 20.0), rec(0.03, 30.0), rec(0.034, 40.0)];
        // A window of 0.01 ends at 0.034: 0.004 of the break record, 0.006 of the one before.
        let (s1, s2) = window_mean(&r, 0.034, 0.01);
        assert!((s1 - (0.004 * 40.0 + 0.006 * 30.0) / 0.01).abs() < 1e-9, "{s1}");
        assert!((s2 - 0.5 * s1).abs() < 1e-9);
        // A window longer than the curve takes all of it.
        let (s1, _) = window_mean(&r, 0.034, 1.0);
        assert!((s1 - (0.01 * 10.0 + 0.01 * 20.0 + 0.01 * 30.0 + 0.004 * 40.0) / 0.034).abs() < 1e-9);
    }
}
