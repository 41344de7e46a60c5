//! The compression of a soilbag and what it records (docs/MODEL.md §4.4): consolidation of
//! the bag to the confining pressure, then compression at a constant axial strain rate
//! until the bag breaks, with records of everything the theory needs.

use std::ops::Range;
use std::path::Path;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::build::{build_soilbag, SoilbagModel};
use super::figures::write_soilbag_outputs;
use super::records::{SoilbagCurve, SoilbagRecord, SoilbagResult, TensionSnapshot};
use super::SoilbagConfig;
use crate::dynamics::World;
use crate::error::{Error, Result};
use crate::lab::bag::{centre_polygon, inner_area, Chain};
use crate::lab::compression::{
    compress, consolidated, plan_compression, CompressionTest, Consolidated, Drive, Point, Schedule, Specimen,
};
use crate::lab::context::RunContext;
use crate::lab::observe::{Frame, Observer};
use crate::lab::plan::CasePlan;
use crate::math::vec2;
use crate::model::BoxWalls;
use crate::output::ensure_dir;

/// After the first break the compression goes on until sigma1 has fallen this fraction
/// below its peak (or `post_break_strain` more).
pub const POST_BREAK_DROP: f64 = 0.1;

/// The unbagged contrast is compressed to this axial strain.
pub const CONTRAST_STRAIN: f64 = 0.15;

/// The strain over which the progress bar extrapolates the bag's largest tension to the
/// bond strength, to estimate where the first break (and so the end of the run) will be.
pub const EXPECTED_BREAK_BASE_STRAIN: f64 = 0.05;

/// Where the bag is in a model, and what the records measure it with.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Built {
    chain: Option<Chain>,
    n_soil: usize,
    n_left_out: usize,
    porosity: f64,
    mean_diameter: f64,
    /// Area of the soil grains (m²).
    soil_area: f64,
    /// Radius of the bag disks (m).
    bag_disk_radius: f64,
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
fn window_mean(records: &[SoilbagRecord], end: f64, window: f64) -> (f64, f64) {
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
struct BagState {
    built: Built,
    snapshots: Vec<TensionSnapshot>,
    break_step: Option<u64>,
    peak_sigma1: f64,
}

/// The compression of a soilbag at one pressure, as the driver runs it.
struct BagCompression<'a> {
    cfg: &'a SoilbagConfig,
    sigma2: f64,
}

impl BagCompression<'_> {
    /// Axial strain per step at the platen speed `v` of a specimen `h0` high.
    fn strain_per_step(h0: f64, v: f64, dt: f64) -> f64 {
        2.0 * v * dt / h0
    }

    /// Axial strain per step of the compression of a specimen `h0` high.
    fn strain_per_step_of(&self, h0: f64, dt: f64) -> f64 {
        Self::strain_per_step(h0, 0.5 * self.cfg.loading.strain_rate * h0, dt)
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
        let (k, strain) = (at.step, at.strain);
        let strain_per_step = self.strain_per_step_of(at.h0, w.dt());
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
            at_break + self.cfg.post_break_strain
        })
    }

    /// The first break where the bag's centre line, its height following the platens and
    /// the area it encloses kept, has stretched by the bonds' strength over the strip's
    /// stiffness; then [`SoilbagConfig::post_break_strain`] at most. An upper estimate: it
    /// leaves out the tension the consolidation leaves and the friction that makes the
    /// tension uneven (at the paper preset it says 0.45, where the bag broke at 0.35-0.42).
    fn planned_end_strain(&self, built: &SoilbagModel) -> Option<(f64, String)> {
        let chain = built.chain?;
        let pos = &built.model.particles.pos[chain.disks()];
        let (area, l0) = centre_polygon(pos);
        let (lo, hi) = pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.y), b.max(p.y)));
        // The centre line's height follows the platens, a disk radius inside each.
        let (hc, gap) = (hi - lo, hi - lo + 2.0 * self.cfg.bag_disk_radius);
        let stretch = self.cfg.bond.tensile_strength / chain.analytic_stiffness(&self.cfg.bond);
        let b = stretch_strain(area, l0, hc, gap, stretch, self.cfg.max_strain)?;
        Some((
            b + self.cfg.post_break_strain,
            format!(
                "to a first break near strain {b:.2}, where the bag stretched at constant area reaches {:.0}% (its \
                 strength over its stiffness), then at most {} more",
                100.0 * stretch,
                self.cfg.post_break_strain
            ),
        ))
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

/// Runs one confining pressure; with `log`, the curve is written there as it goes. With
/// checkpoints in `ctx`, it starts from the last checkpoint of this pressure if there is one.
pub fn run_soilbag_pressure(
    cfg: &SoilbagConfig,
    ctx: &RunContext,
    confining_kpa: f64,
    log: Option<&Path>,
) -> Result<SoilbagCurve> {
    let clock = std::time::Instant::now();
    let sigma2 = confining_kpa * 1e3;
    let drive = Drive {
        test: "soilbag",
        case: format!("{}{confining_kpa}kpa", if cfg.with_bag { "" } else { "nobag_" }),
        label: format!(
            "{} soilbag {confining_kpa} kPa{}",
            cfg.engine.name(),
            if cfg.with_bag { "" } else { " (no bag)" }
        ),
        engine: cfg.engine,
        loading: &cfg.loading,
        log,
        ctx,
    };
    let done = compress(&BagCompression { cfg, sigma2 }, &drive)?;
    let ended_early = done.ended_early;
    let BagState { built, snapshots, break_step, .. } = done.state;
    let records = done.records;
    let w = done.engine.world();
    let dt = w.dt();
    let first = w.bonds.breaks.first().copied();
    let until_break: &[SoilbagRecord] = match break_step {
        Some(kb) => &records[..records.iter().position(|r| r.step == kb).map_or(records.len(), |i| i + 1)],
        None => &records,
    };
    let at_break = until_break.last().copied().unwrap_or_default();
    let (sigma1_at_break, sigma2_at_break) = window_mean(until_break, at_break.axial_strain, cfg.strength_window);
    let sigma2_max_deviation =
        until_break[1..].iter().map(|r| (r.sigma2_kpa - confining_kpa).abs() / confining_kpa).fold(0.0, f64::max);
    let peak = records.iter().max_by(|a, b| a.sigma1_kpa.total_cmp(&b.sigma1_kpa)).copied().unwrap_or_default();
    let max_tension = records
        .iter()
        .map(|r| r.max_tension_n_per_m)
        .chain(break_step.and(snapshots.last()).map(|s| s.tension.iter().copied().fold(0.0, f64::max)))
        .fold(0.0, f64::max);
    Ok(SoilbagCurve {
        confining_kpa,
        broke: break_step.is_some(),
        axial_strain_at_break: at_break.axial_strain,
        at_break,
        sigma1_at_break_kpa: sigma1_at_break,
        sigma2_at_break_kpa: sigma2_at_break,
        sigma1_peak_kpa: peak.sigma1_kpa,
        axial_strain_at_peak: peak.axial_strain,
        sigma2_max_deviation,
        max_tension_n_per_m: max_tension,
        snapshots,
        break_position: first.map(|b| (b.position.x, b.position.y)),
        porosity: built.porosity,
        n_left_out: built.n_left_out,
        n_soil: built.n_soil,
        n_bag: built.chain.map(|c| c.count).unwrap_or(0),
        dt,
        density_scaling: w.step_info.density_scaling.map(|d| (d.scaled_particles, d.max_factor)),
        inertial_number: cfg.loading.strain_rate * built.mean_diameter * (cfg.soil.density / sigma2).sqrt(),
        steps: w.step,
        wall_seconds: clock.elapsed().as_secs_f64(),
        ended_early,
        records,
    })
}

/// The soilbag of `cfg` (or its soil alone, without the bag) built and consolidated to
/// `confining_kpa` on `cfg.engine`, its platens set moving: where the compression at that
/// pressure starts (the LAMMPS export starts there).
pub fn consolidated_soilbag(
    cfg: &SoilbagConfig,
    confining_kpa: f64,
    quiet: bool,
) -> Result<Consolidated<SoilbagModel>> {
    let test = BagCompression { cfg, sigma2: confining_kpa * 1e3 };
    let mut progress = crate::output::Progress::new(format!("soilbag {confining_kpa} kPa"), quiet);
    consolidated(&test, cfg.engine, &cfg.loading, &mut progress)
}

/// What each pressure of `cfg` will do, before it runs (see [`crate::lab::plan`]).
pub fn plan_soilbag(cfg: &SoilbagConfig) -> Result<Vec<CasePlan>> {
    cfg.validate()?;
    let what = if cfg.with_bag { "soilbag" } else { "soilbag without its bag" };
    cfg.confining_kpa
        .iter()
        .map(|&p| plan_compression(&BagCompression { cfg, sigma2: p * 1e3 }, &cfg.loading, format!("{what} {p} kPa")))
        .collect()
}

/// Runs every pressure of `cfg`; with `out_dir`, each curve is logged there as it goes.
pub fn run_soilbag(cfg: &SoilbagConfig, ctx: &RunContext, out_dir: Option<&Path>) -> Result<SoilbagResult> {
    cfg.validate()?;
    let clock = std::time::Instant::now();
    if let Some(d) = out_dir {
        ensure_dir(d)?;
    }
    let tag = if cfg.with_bag { "soilbag" } else { "nobag" };
    let curves = crate::lab::jobs::map(ctx.case_threads(), &cfg.confining_kpa, |p| {
        let log = out_dir.map(|d| d.join(format!("{tag}_{p}kpa.csv")));
        run_soilbag_pressure(cfg, ctx, *p, log.as_deref())
    });
    let curves = curves.into_iter().collect::<Result<Vec<_>>>()?;
    Ok(SoilbagResult { config: cfg.clone(), curves, wall_seconds: clock.elapsed().as_secs_f64() })
}

/// The unbagged contrast of `cfg`: the very same grains without the bag, compressed to
/// [`CONTRAST_STRAIN`].
pub fn contrast_of(cfg: &SoilbagConfig) -> SoilbagConfig {
    let mut plain = cfg.clone();
    plain.with_bag = false;
    plain.contrast = false;
    plain.max_strain = CONTRAST_STRAIN;
    plain
}

/// Runs the soilbag campaign of `cfg` and its unbagged contrast, and writes both: the
/// bagged outputs into `dir`, the unbagged into `dir/no_bag` (their curves are logged as
/// `nobag_*.csv` in `dir` while they run). With `ctx.parallel` the contrast runs beside the
/// bagged specimen, on a core of its own, instead of after it (each case is deterministic,
/// so the results are the same); if one fails, the other stops at its next record point and
/// the first failure is returned. `extra_phi` adds a theory line with another friction angle
/// to Fig. 9.
pub fn run_soilbag_with_contrast(
    cfg: &SoilbagConfig,
    ctx: &RunContext,
    dir: &Path,
    extra_phi: Option<(f64, &str)>,
) -> Result<(SoilbagResult, SoilbagResult)> {
    let plain = contrast_of(cfg);
    let (bagged, nobag) = if ctx.parallel {
        let stop = Arc::new(StopOnFailure::default());
        let ctx = {
            let mut c = ctx.clone();
            c.observers.push(stop.clone());
            c
        };
        let run = |c: &SoilbagConfig, who: u8| {
            let r = run_soilbag(c, &ctx, Some(dir));
            if r.is_err() {
                // Only the first failure is recorded: the other's is the stop it caused.
                let _ = stop.first.compare_exchange(0, who, Ordering::SeqCst, Ordering::SeqCst);
            }
            r
        };
        let (bagged, nobag) = rayon::join(|| run(cfg, 1), || run(&plain, 2));
        match (stop.first.load(Ordering::SeqCst), bagged, nobag) {
            (2, _, Err(e)) => return Err(e),
            (_, bagged, nobag) => (bagged?, nobag?),
        }
    } else {
        (run_soilbag(cfg, ctx, Some(dir))?, run_soilbag(&plain, ctx, Some(dir))?)
    };
    write_soilbag_outputs(&bagged, dir, extra_phi, Some(&nobag))?;
    write_soilbag_outputs(&nobag, &dir.join("no_bag"), None, None)?;
    Ok((bagged, nobag))
}

/// Stops a case at its next record point once the case beside it has failed: `first` is 0
/// while both run, then 1 if the bagged specimen failed first, 2 if the contrast did.
#[derive(Default)]
struct StopOnFailure {
    first: AtomicU8,
}

impl Observer for StopOnFailure {
    fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        match self.first.load(Ordering::SeqCst) {
            0 => Ok(()),
            _ => Err(Error::NotReached {
                what: format!("the end of case {}", frame.case),
                detail: "stopped because the case beside it failed".into(),
                setting: None,
            }),
        }
    }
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
