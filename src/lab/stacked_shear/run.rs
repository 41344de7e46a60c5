//! Running the stacked-shear test: each bag type at each vertical stress loaded by the top
//! plate, then sheared; each curve's peak and residual `tau / sigma_v`, and the envelopes'
//! friction angles.

use std::ops::Range;
use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::build::StackedModel;
use super::load::{load_or_burst, StackLoading};
use super::measure::{mean_dx, read_stack};
use super::result::{
    case_name, residual_of, residual_window, LimitCheck, ShearCurve, ShearRecord, ShearSeries, StackBurst, StackTear,
    StackedShearResult,
};
use super::StackedShearConfig;
use crate::contact::store::split_key;
use crate::dynamics::World;
use crate::error::Result;
use crate::lab::bag::BagSpacing;
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::math::{cross, Vec2};
use crate::output::{Phase, Progress};

/// The centroid of disks `r` of `pos`.
fn centroid(pos: &[Vec2], r: std::ops::Range<usize>) -> Vec2 {
    let n = r.len() as f64;
    pos[r].iter().fold(Vec2::zeros(), |s, &x| s + x) / n
}

/// The peak of `records`: the largest ratio of mean `tau` to mean `sigma_v` over `window` of
/// travel, with those means and the travel at the window's end.
fn peak_of(records: &[ShearRecord], window: f64) -> (f64, f64, f64, f64) {
    let mut best = (f64::NAN, f64::NAN, f64::NAN, f64::NAN);
    let mut start = 1;
    for end in 1..records.len() {
        let d = records[end].shear_displacement_m;
        while start < end && records[start].shear_displacement_m <= d - window {
            start += 1;
        }
        let span = &records[start..=end];
        let (tau, sv) = span.iter().fold((0.0, 0.0), |(t, s), r| (t + r.tau_kpa, s + r.sigma_v_kpa));
        let n = span.len() as f64;
        if !(tau / sv <= best.0) {
            best = (tau / sv, tau / n, sv / n, d);
        }
    }
    best
}

/// Whether `records` end in steady sliding: the travel is at least `window`, and the
/// least-squares line of `tau / sigma_v` against travel over the last `window` changes
/// across it by at most `change` times its mean, with a standard error (from the records'
/// scatter about the line) no larger than that bound: flat, and resolved as flat, since the
/// records of a sheared stack swing by about a tenth of their mean.
pub(super) fn steady_of(records: &[ShearRecord], window: f64, change: f64) -> bool {
    let Some(last) = records.last() else { return false };
    if last.shear_displacement_m < window {
        return false;
    }
    let tail = residual_window(records, window);
    let n = tail.len() as f64;
    if n < 4.0 {
        return false;
    }
    let (mx, my) = tail.iter().fold((0.0, 0.0), |(x, y), r| (x + r.shear_displacement_m / n, y + r.tau_over_sigma / n));
    let (sxy, sxx) = tail.iter().fold((0.0, 0.0), |(sxy, sxx), r| {
        let dx = r.shear_displacement_m - mx;
        (sxy + dx * (r.tau_over_sigma - my), sxx + dx * dx)
    });
    let slope = sxy / sxx;
    let scatter =
        tail.iter().map(|r| (r.tau_over_sigma - my - slope * (r.shear_displacement_m - mx)).powi(2)).sum::<f64>()
            / (n - 2.0);
    let se = (scatter / sxx).sqrt() * window;
    let bound = change * my.abs();
    (slope * window).abs() <= bound && se <= bound
}

/// Whether the peak of `records` at travel `at_peak` was reached: the shear went on to
/// steady sliding, or fell after the peak by more than `change` of it over the last
/// `window` of travel, which starts after the peak.
fn peak_reached(records: &[ShearRecord], peak: f64, at_peak: f64, steady: bool, (window, change): (f64, f64)) -> bool {
    let Some(last) = records.last() else { return false };
    if steady {
        return true;
    }
    let (tail, _) = residual_of(records, window);
    at_peak <= last.shear_displacement_m - window && tail < (1.0 - change) * peak
}

/// The test's name in frames and checkpoints.
const TEST: &str = "stacked_shear";

/// What a shear measures from, fixed when the pusher starts: the parts of the stack the
/// records read and where they stood.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ShearOrigin {
    /// The upper bag's disks and its skin, and the lower bag's skin.
    upper: Range<usize>,
    /// See `upper`.
    upper_skin: Range<usize>,
    /// See `upper`.
    lower_skin: Range<usize>,
    /// The top plate and the pusher.
    top: usize,
    /// See `top`.
    pusher: usize,
    /// The upper frame's right wall, when framed.
    #[serde(default)]
    upper_right: Option<usize>,
    /// The bags' width as built (m).
    width: f64,
    /// The upper bag's centroid, the pusher's x and the top plate's y when the shear started.
    c0: Vec2,
    /// See `c0`.
    x_push0: f64,
    /// See `c0`.
    y_top0: f64,
    /// The upper bag's skin about its centroid when the shear started.
    skin0: Vec<Vec2>,
    /// The lower bag's skin when the shear started.
    lower_skin0: Vec<Vec2>,
}

impl ShearOrigin {
    fn new(w: &World, s: &StackedModel) -> Self {
        let c0 = centroid(&w.particles.pos, s.upper.clone());
        ShearOrigin {
            upper: s.upper.clone(),
            upper_skin: s.upper_skin.clone(),
            lower_skin: s.lower_skin.clone(),
            top: s.top,
            pusher: s.pusher,
            upper_right: s.upper_right,
            width: s.width,
            c0,
            x_push0: w.walls[s.pusher].a.x,
            y_top0: w.walls[s.top].a.y,
            skin0: w.particles.pos[s.upper_skin.clone()].iter().map(|&x| x - c0).collect(),
            lower_skin0: w.particles.pos[s.lower_skin.clone()].to_vec(),
        }
    }

    /// The upper frame's horizontal force (the pusher, the top plate and, framed, the
    /// frame's right wall) and the top plate's normal force, on the disks.
    fn forces(&self, w: &World) -> (f64, f64) {
        let (push, top) = (&w.wall_loads[self.pusher], &w.wall_loads[self.top]);
        let mut fx = push.force.x + top.force.x;
        if let Some(k) = self.upper_right {
            fx += w.wall_loads[k].force.x;
        }
        (-fx, -top.force.dot(&w.walls[self.top].inward))
    }

    /// The record at shear step `step`, with the forces `(fx, fy)` averaged since the last.
    fn record(&self, w: &World, step: u64, (fx, fy): (f64, f64)) -> ShearRecord {
        let c = centroid(&w.particles.pos, self.upper.clone());
        let (mut sin, mut cos) = (0.0, 0.0);
        for (k, i) in self.upper_skin.clone().enumerate() {
            let r = w.particles.pos[i] - c;
            sin += cross(self.skin0[k], r);
            cos += self.skin0[k].dot(&r);
        }
        let stack = read_stack(w, [&self.lower_skin, &self.upper_skin]);
        let under_top: Vec<usize> = w
            .wall_contacts
            .keys
            .iter()
            .map(|&k| split_key(k))
            .filter(|&(wall, q)| wall == self.top && self.upper_skin.contains(&q))
            .map(|(_, q)| q)
            .collect();
        let pos = &w.particles.pos;
        let upper_dx = |which: &[usize]| mean_dx(pos, which, &self.skin0, self.upper_skin.start) - self.c0.x;
        ShearRecord {
            step,
            shear_displacement_m: w.walls[self.pusher].a.x - self.x_push0,
            tau_kpa: fx / self.width / 1e3,
            sigma_v_kpa: fy / self.width / 1e3,
            tau_over_sigma: fx / fy,
            upper_dx_m: c.x - self.c0.x,
            upper_dy_m: c.y - self.c0.y,
            upper_rotation_deg: sin.atan2(cos).to_degrees(),
            top_dy_m: w.walls[self.top].a.y - self.y_top0,
            bonds_broken: w.bonds.breaks.len(),
            upper_top_dx_m: upper_dx(&under_top),
            upper_bottom_dx_m: upper_dx(&stack.upper_contacts),
            lower_top_dx_m: mean_dx(pos, &stack.lower_contacts, &self.lower_skin0, self.lower_skin.start),
            interface_sliding_share: stack.sliding_share,
            interface_friction_part: stack.friction_part,
            interface_normal_part: stack.normal_part,
            upper_soil_phi_deg: stack.soil_phi_deg[1],
            lower_soil_phi_deg: stack.soil_phi_deg[0],
            interface_width_m: stack.width,
        }
    }
}

/// Where a shear stands at a record point: what its checkpoint keeps beside the world.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ShearState {
    origin: ShearOrigin,
    /// Steps of the loading.
    loading_steps: u64,
    /// How far the top plate sank while it loaded the stack (m).
    settlement_m: f64,
    /// The bags' mean bond tension when loaded (N/m).
    loaded_tension: f64,
    /// Shear steps between records.
    steps_per_record: u64,
    /// The records so far, from the loaded state.
    records: Vec<ShearRecord>,
    /// Wall-clock time spent on this shear up to the checkpoint (s).
    wall_seconds: f64,
    /// How the bags burst while loaded, if they did: the shear's outcome, no records.
    #[serde(default)]
    burst: Option<StackBurst>,
    /// How a bag's skin tore while sheared, if it did: the shear's outcome, its records
    /// ending at the record that saw it.
    #[serde(default)]
    torn: Option<StackTear>,
    /// Whether the shear ended (steady, or at the largest travel): a resumed run then does
    /// not shear it again.
    #[serde(default)]
    ended: bool,
}

/// Shears the stack of bag type `bag` at `sigma_v` (Pa): loads it ([`load_for_shear`]), then
/// moves the upper frame (the pusher) at `shear_speed` until the shear is steady
/// (`steady_window`, `steady_change`) or at `max_shear_displacement`, recording every
/// `record_displacement`. Bags that burst while they are loaded give a curve without records
/// that says how ([`ShearCurve::burst`]). With checkpoints in `ctx`, the shear saves its state
/// at record points when the store asks and once more when it ends or bursts, and starts
/// from the last saved state of this case if there is one (a shear interrupted while it was
/// loaded starts again).
pub fn run_shear(cfg: &StackedShearConfig, ctx: &RunContext, bag: BagSpacing, sigma_v: f64) -> Result<ShearCurve> {
    shear(cfg, ctx, bag, sigma_v, false)
}

/// The limit check's shear of bag type `bag` at `sigma_v` (Pa): [`run_shear`] with each
/// bag's soil a bonded solid, so that only the interface between the skins can give, pushed
/// at [`LIMIT_SPEED_FACTOR`] of `shear_speed` over [`LIMIT_SPACINGS`] of the bag disks'
/// spacing with [`LIMIT_RECORDS_PER_SPACING`] records in each: the strips' peak is the
/// thrust that lifts the upper skin's disks out of the lower one's grooves, once per
/// spacing, which coarser records would average with the descent that follows. Its
/// `largest_tau_over_sigma` is the check's.
pub fn run_limit_shear(
    cfg: &StackedShearConfig,
    ctx: &RunContext,
    bag: BagSpacing,
    sigma_v: f64,
) -> Result<ShearCurve> {
    shear(&limit_config(cfg, bag), ctx, bag, sigma_v, true)
}

/// The limit check's push as a fraction of the shear's speed.
pub const LIMIT_SPEED_FACTOR: f64 = 0.1;

/// The limit check's travel, in bag disk spacings.
pub const LIMIT_SPACINGS: f64 = 3.0;

/// The limit check's records per bag disk spacing.
pub const LIMIT_RECORDS_PER_SPACING: f64 = 50.0;

/// The configuration of the limit check's push of bag type `bag` (see [`run_limit_shear`]).
fn limit_config(cfg: &StackedShearConfig, bag: BagSpacing) -> StackedShearConfig {
    let spacing = bag.distance(cfg.bag.bag_disk_radius);
    let mut c = cfg.clone();
    c.shear_speed *= LIMIT_SPEED_FACTOR;
    c.record_displacement = spacing / LIMIT_RECORDS_PER_SPACING;
    c.max_shear_displacement = LIMIT_SPACINGS * spacing;
    // Not stopped as steady: the push is the travel.
    c.steady_window = c.max_shear_displacement;
    c.peak_window = c.record_displacement;
    c
}

/// [`run_shear`], with `solid_soil` the limit check's.
fn shear(
    cfg: &StackedShearConfig,
    ctx: &RunContext,
    bag: BagSpacing,
    sigma_v: f64,
    solid_soil: bool,
) -> Result<ShearCurve> {
    let start = Instant::now();
    let kpa = sigma_v / 1e3;
    let label = shear_label(cfg, bag, kpa);
    let mut progress = Progress::new(if solid_soil { format!("{label} (solid soil)") } else { label }, ctx.quiet);
    let case = if solid_soil { format!("limit_{}", case_name(bag, kpa)) } else { case_name(bag, kpa) };
    let observe = |w: &World, r: &ShearRecord, width: f64| {
        ctx.observers.observe(&Frame {
            test: TEST,
            case: &case,
            world: w,
            strain: r.shear_displacement_m / width,
            sigma1_kpa: r.sigma_v_kpa,
            sigma2_kpa: 0.0,
        })
    };
    let burst_note = |b: &StackBurst| format!("{}; that is this shear's outcome", b.describe());
    let (mut e, mut st) = match ctx.checkpoints.load::<ShearState>(TEST, &case)? {
        Some((world, mut st)) => {
            if let Some(b) = &st.burst {
                progress.note(&format!("from its checkpoint: {}", burst_note(b)));
                return Ok(st.curve(cfg, bag, kpa, &world, 0));
            }
            if st.torn.is_none() {
                if let Some(t) = StackTear::seen_in(&mut st.records, &world.bonds.breaks) {
                    progress.note(&format!("from its checkpoint: {}", t.describe()));
                    st.torn = Some(t);
                    st.ended = true;
                }
            }
            if st.ended {
                progress.note("ended before; read from its checkpoint");
                let steps = (st.records.len() as u64 - 1) * st.steps_per_record;
                return Ok(st.curve(cfg, bag, kpa, &world, steps));
            }
            progress.note(&format!("resumed from its checkpoint after {} records", st.records.len() - 1));
            (cfg.engine.resume(world), st)
        }
        None => match load_or_burst(cfg, bag, sigma_v, solid_soil, &progress)? {
            StackLoading::Loaded(loaded) => {
                let e = loaded.engine;
                let dt = e.world().dt();
                let origin = ShearOrigin::new(e.world(), &loaded.stack);
                let first = origin.record(e.world(), 0, origin.forces(e.world()));
                observe(e.world(), &first, origin.width)?;
                let st = ShearState {
                    origin,
                    loading_steps: loaded.loading_steps,
                    settlement_m: loaded.settlement_m,
                    loaded_tension: loaded.mean_tension_n_per_m,
                    steps_per_record: ((cfg.record_displacement / (cfg.shear_speed * dt)).round() as u64).max(1),
                    records: vec![first],
                    wall_seconds: 0.0,
                    burst: None,
                    torn: None,
                    ended: false,
                };
                (e, st)
            }
            StackLoading::Burst(e, stack, b) => {
                progress.note(&burst_note(&b));
                let st = ShearState {
                    origin: ShearOrigin::new(e.world(), &stack),
                    loading_steps: b.loading_steps,
                    settlement_m: b.sunk_m,
                    loaded_tension: b.mean_tension_n_per_m,
                    steps_per_record: 0,
                    records: Vec::new(),
                    wall_seconds: start.elapsed().as_secs_f64(),
                    burst: Some(b),
                    torn: None,
                    ended: true,
                };
                // A resumed campaign then knows this shear's outcome without loading it again.
                ctx.checkpoints.save(TEST, &case, e.world(), &st)?;
                return Ok(st.curve(cfg, bag, kpa, e.world(), 0));
            }
        },
    };
    let before = st.wall_seconds;
    let records_wanted = (cfg.max_shear_displacement / cfg.record_displacement).round() as u64;
    let steps_per_record = st.steps_per_record;
    let done = st.records.len() as u64 - 1;
    // Checkpoints from before `ended` was kept ended at the largest travel.
    st.ended |= done >= records_wanted;
    progress.starting_at(done as f64 / records_wanted as f64);
    progress.phase(Phase::Shearing);
    let mut k = done;
    while !st.ended {
        k += 1;
        let (mut fx, mut fy) = (0.0, 0.0);
        for _ in 0..steps_per_record {
            e.step()?;
            let f = st.origin.forces(e.world());
            fx += f.0;
            fy += f.1;
        }
        let n = steps_per_record as f64;
        let r = st.origin.record(e.world(), k * steps_per_record, (fx / n, fy / n));
        observe(e.world(), &r, st.origin.width)?;
        progress.update(k as f64 / records_wanted as f64, || {
            format!(
                "travel {:.2} mm, tau/sigma_v = {:.3}, sigma_v = {:.2} kPa, rotation {:.2} deg",
                1e3 * r.shear_displacement_m,
                r.tau_over_sigma,
                r.sigma_v_kpa,
                r.upper_rotation_deg
            )
        });
        st.records.push(r);
        let steady = steady_of(&st.records, cfg.steady_window, cfg.steady_change);
        // A torn skin lets the soil out: the shear no longer measures the bags' interface.
        st.torn = StackTear::seen_in(&mut st.records, &e.world().bonds.breaks);
        if let Some(t) = &st.torn {
            progress.note(&format!("{}; that is this shear's outcome", t.describe()));
        }
        st.ended = steady || st.torn.is_some() || k >= records_wanted;
        // The limit check's push is its travel, steady or not.
        if st.ended && st.torn.is_none() && !solid_soil {
            progress.note(&if steady {
                format!("steady sliding after {:.2} mm of travel", 1e3 * r.shear_displacement_m)
            } else {
                format!("not steady at the largest travel, {:.2} mm", 1e3 * r.shear_displacement_m)
            });
        }
        // The last record always: a resumed campaign then skips the shears that ended.
        if st.ended || ctx.checkpoints.due(TEST, &case) {
            st.wall_seconds = before + start.elapsed().as_secs_f64();
            ctx.checkpoints.save(TEST, &case, e.world(), &st)?;
        }
    }
    st.wall_seconds = before + start.elapsed().as_secs_f64();
    Ok(st.curve(cfg, bag, kpa, e.world(), k * steps_per_record))
}

impl ShearState {
    /// The curve of this shear in `w` after `shear_steps`: its peak and residual from the
    /// records (NaN without them).
    fn curve(self, cfg: &StackedShearConfig, bag: BagSpacing, kpa: f64, w: &World, shear_steps: u64) -> ShearCurve {
        let (peak, peak_tau, peak_sv, at_peak) = peak_of(&self.records, cfg.peak_window);
        let steady = steady_of(&self.records, cfg.steady_window, cfg.steady_change);
        let reached = peak_reached(&self.records, peak, at_peak, steady, (cfg.steady_window, cfg.steady_change));
        let (residual, residual_corrected) =
            if steady { residual_of(&self.records, cfg.steady_window) } else { (f64::NAN, f64::NAN) };
        let (peak, peak_tau, peak_sv) =
            if reached { (peak, peak_tau, peak_sv) } else { (f64::NAN, f64::NAN, f64::NAN) };
        ShearCurve {
            bag,
            steady,
            peak_reached: reached,
            largest_tau_over_sigma: self.records.iter().skip(1).map(|r| r.tau_over_sigma).fold(f64::NAN, f64::max),
            sigma_v_target_kpa: kpa,
            peak_tau_over_sigma: peak,
            peak_tau_kpa: peak_tau,
            peak_sigma_v_kpa: peak_sv,
            displacement_at_peak_m: at_peak,
            residual_tau_over_sigma: residual,
            residual_energy_corrected: residual_corrected,
            records: self.records,
            settlement_m: self.settlement_m,
            loaded_mean_tension_n_per_m: self.loaded_tension,
            loading_steps: self.loading_steps,
            shear_steps,
            disks: w.particles.len(),
            bonds: w.bonds.i.len(),
            dt_s: w.dt(),
            wall_seconds: self.wall_seconds,
            burst: self.burst,
            torn: self.torn,
        }
    }
}

/// The progress lines' label of the shear of `bag` at `kpa`.
pub(super) fn shear_label(cfg: &StackedShearConfig, bag: BagSpacing, kpa: f64) -> String {
    format!("{} stacked shear {} {kpa} kPa", cfg.engine.name(), bag.name())
}

/// Runs every bag type at every vertical stress (on the run context's threads when it runs
/// cases in parallel; each shear is deterministic) and fits the envelopes. With `dir`, each
/// shear's records are written there as soon as it ends, so that an interrupted campaign
/// keeps the shears it finished.
pub fn run_stacked(cfg: &StackedShearConfig, ctx: &RunContext, dir: Option<&Path>) -> Result<StackedShearResult> {
    cfg.validate()?;
    let start = Instant::now();
    let jobs: Vec<(BagSpacing, f64)> =
        cfg.bag_types.iter().flat_map(|&b| cfg.sigma_v_kpa.iter().map(move |&s| (b, s))).collect();
    let curves: Vec<ShearCurve> = crate::lab::jobs::map(ctx.case_threads(), &jobs, |&(bag, kpa)| {
        // Said when it happens, not hours later when the other shears have run.
        let c = run_shear(cfg, ctx, bag, kpa * 1e3).inspect_err(|e| {
            let others = if jobs.len() > 1 { "; the other shears go on" } else { "" };
            Progress::new(shear_label(cfg, bag, kpa), ctx.quiet).note(&format!("failed: {e}{others}"));
        })?;
        if let Some(dir) = dir {
            super::figures::write_curve(&c, dir)?;
        }
        Ok(c)
    })
    .into_iter()
    .collect::<Result<_>>()?;
    let series = cfg.bag_types.iter().map(|&bag| ShearSeries::of(bag, &curves)).collect();
    let (limit_check, limit_curves) = if cfg.limit_check {
        let kpa = cfg.sigma_v_kpa[0];
        let curves: Vec<ShearCurve> =
            crate::lab::jobs::map(ctx.case_threads(), &cfg.bag_types, |&bag| run_limit_shear(cfg, ctx, bag, kpa * 1e3))
                .into_iter()
                .collect::<Result<_>>()?;
        if let Some(dir) = dir {
            for c in &curves {
                super::figures::write_curve_named(c, &format!("limit_{}", case_name(c.bag, kpa)), dir)?;
            }
        }
        (Some(LimitCheck::of(kpa, &curves)), curves)
    } else {
        (None, Vec::new())
    };
    Ok(StackedShearResult {
        engine: cfg.engine,
        config: cfg.clone(),
        series,
        curves,
        limit_check,
        limit_curves,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::super::result::mean_of;
    use super::*;

    fn records(ratios: &[f64]) -> Vec<ShearRecord> {
        let mut r: Vec<ShearRecord> = ratios
            .iter()
            .enumerate()
            .map(|(k, &q)| ShearRecord {
                step: k as u64,
                shear_displacement_m: 1e-3 * k as f64,
                tau_kpa: 10.0 * q,
                sigma_v_kpa: 10.0,
                tau_over_sigma: q,
                upper_dx_m: 0.0,
                upper_dy_m: 0.0,
                upper_rotation_deg: 0.0,
                top_dy_m: -1e-3 * k as f64 * 0.05,
                bonds_broken: 0,
                upper_top_dx_m: 0.0,
                upper_bottom_dx_m: 0.0,
                lower_top_dx_m: 0.0,
                interface_sliding_share: 0.0,
                interface_friction_part: 0.0,
                interface_normal_part: 0.0,
                upper_soil_phi_deg: 0.0,
                lower_soil_phi_deg: 0.0,
                interface_width_m: 0.0,
            })
            .collect();
        // The loaded state's record carries no averaged force.
        r[0].tau_kpa = 0.0;
        r
    }

    #[test]
    fn a_tear_ends_the_records_at_the_record_that_saw_it() {
        use crate::contact::BreakCause;
        use crate::dynamics::BondBreak;
        let mut r = records(&[0.0, 0.2, 0.3, 0.3, 0.25]);
        assert_eq!(StackTear::seen_in(&mut r, &[]), None, "no break, no tear");
        assert_eq!(r.len(), 5);
        (r[3].bonds_broken, r[4].bonds_broken) = (2, 5);
        let b = BondBreak {
            time: 1.0,
            step: 77,
            bond: 3,
            pair: (1, 2),
            position: crate::vec2(0.1, 0.2),
            cause: BreakCause::Tension,
            normal_force: -400.5,
            shear_force: -3.0,
            energy: 0.0,
        };
        let t = StackTear::seen_in(&mut r, &[b]).unwrap();
        assert_eq!(r.len(), 4, "the records end at the one that saw the break");
        assert_eq!((t.travel_m, t.step, t.tau_over_sigma), (3e-3, 77, 0.3));
        assert_eq!((t.tension_n_per_m, t.shear_n_per_m, t.x_m, t.y_m), (400.5, 3.0, 0.1, 0.2));
    }

    #[test]
    fn the_peak_is_the_largest_mean_over_the_window_not_one_spike() {
        let r = records(&[0.0, 0.2, 0.1, 0.9, 0.1, 0.6, 0.6, 0.6, 0.4, 0.4]);
        // One record: the spike.
        let (p, tau, sv, at) = peak_of(&r, 0.5e-3);
        assert_eq!((p, tau, sv, at), (0.9, 9.0, 10.0, 3e-3));
        // Three records: 0.6, 0.6, 0.6 beats 0.1, 0.9, 0.1 and 0.9, 0.1, 0.6.
        let (p, _, _, at) = peak_of(&r, 2.5e-3);
        assert!((p - 0.6).abs() < 1e-12 && (at - 7e-3).abs() < 1e-12, "{p} at {at}");
    }

    #[test]
    fn the_residual_is_the_mean_over_the_last_window_of_the_travel() {
        // Travel 0..8 mm: the last 2 mm are 6, 7, 8 mm.
        let r = records(&[0.0, 0.9, 0.9, 0.9, 0.9, 0.9, 0.3, 0.4, 0.5]);
        // The top plate sinks 0.05 mm per mm: the sliding dissipates 0.05 more than the ratio.
        let (ratio, corrected) = residual_of(&r, 2e-3);
        assert!((ratio - 0.4).abs() < 1e-12 && (corrected - 0.45).abs() < 1e-12, "{ratio} {corrected}");
    }

    #[test]
    fn steady_sliding_is_a_flat_line_over_the_window_and_a_rise_or_a_fall_is_not() {
        let flat = records(&[0.0, 0.1, 0.3, 0.5, 0.41, 0.39, 0.40, 0.41, 0.39, 0.40]);
        // The last 4 mm: 0.41, 0.39, 0.40, 0.41, 0.39: the line's change, -0.002, and its
        // standard error, 0.0128, both under 5% of 0.4.
        assert!(steady_of(&flat, 4e-3, 0.05));
        // As flat a line through records that swing more is not resolved as flat.
        let noisy = records(&[0.0, 0.1, 0.3, 0.5, 0.44, 0.36, 0.40, 0.44, 0.36, 0.40]);
        assert!(!steady_of(&noisy, 4e-3, 0.05) && steady_of(&noisy, 4e-3, 0.15));
        // Over 6 mm the window takes in the fall from the peak.
        assert!(!steady_of(&flat, 6e-3, 0.05));
        // A curve still rising by 0.01 per mm changes by 0.04 over 4 mm: 10% of 0.4.
        let rising = records(&[0.0, 0.33, 0.34, 0.35, 0.36, 0.37, 0.38, 0.39, 0.40, 0.41]);
        assert!(!steady_of(&rising, 4e-3, 0.05) && steady_of(&rising, 4e-3, 0.12));
        // Less travel than the window: not steady yet.
        assert!(!steady_of(&flat, 10e-3, 0.05));
        // A peak is reached once the curve is steady after it, or once it has fallen from it
        // by more than the bound over a window after it; a curve still rising has none.
        let (p, _, _, at) = peak_of(&flat, 1e-3);
        assert!(peak_reached(&flat, p, at, true, (4e-3, 0.05)));
        assert!(peak_reached(&flat, p, at, false, (4e-3, 0.05)));
        let (p, _, _, at) = peak_of(&rising, 1e-3);
        assert!(!peak_reached(&rising, p, at, false, (4e-3, 0.05)));
    }

    #[test]
    fn the_mean_is_over_the_whole_travel_without_the_start() {
        let r = records(&[0.7, 0.1, 0.2, 0.3]);
        assert!((mean_of(&r) - 0.2).abs() < 1e-12, "{}", mean_of(&r));
    }
}
