//! Loading the wall: the top plate's servo brings it to the vertical stress and holds it
//! there until the wall is in equilibrium ([`Equilibrium`]), a bag bursts, or the step
//! budget runs out; records on the way, each bag's state at the end, and what it cost.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::build::{build_wall, WallBag};
use super::result::{case_name, BagState, SoilbagWallResult, WallCase, WallRecord};
use super::SoilbagWallConfig;
use crate::dynamics::World;
use crate::error::Result;
use crate::lab::compression::{CONSOLIDATION_CHECK_STEPS, SETTLED_CHECKS};
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::math::Vec2;
use crate::output::{Phase, Progress};

/// The test's name in frames and checkpoints.
const TEST: &str = "soilbag_wall";

/// When the loaded wall is in equilibrium: at [`SETTLED_CHECKS`] settling checks in a row
/// (one every [`CONSOLIDATION_CHECK_STEPS`]) the top plate's stress is within
/// `bag.loading.consolidation_tolerance` of the target and the bounds below hold.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// The base's stress off the top plate's, over the top plate's: without gravity they
    /// are equal at rest, and any difference is carried by inertia or by the damping.
    pub balance: f64,
    /// The unbalanced-force ratio (docs/MODEL.md §3.5).
    pub unbalanced_force_ratio: f64,
    /// The top plate's speed over the wall's height (1/s): a wall still sinking is not
    /// loaded yet, whatever its forces say.
    pub plate_strain_rate: f64,
}

/// The bounds of the wall's equilibrium: stresses within 2% (as issue 45 asks), the
/// unbalanced force 1% of the mean contact force, and a plate that would sink less than
/// 1e-5 of the height in the 0.01 s of a few thousand steps.
pub const EQUILIBRIUM: Equilibrium =
    Equilibrium { balance: 0.02, unbalanced_force_ratio: 0.01, plate_strain_rate: 1e-3 };

impl Equilibrium {
    /// Whether record `r` is within these bounds.
    pub fn holds(&self, r: &WallRecord) -> bool {
        let balance = (r.base_kpa - r.sigma_v_kpa).abs() / r.sigma_v_kpa.abs().max(f64::MIN_POSITIVE);
        balance <= self.balance
            && r.unbalanced_force_ratio <= self.unbalanced_force_ratio
            && r.plate_strain_rate_per_s.abs() <= self.plate_strain_rate
    }
}

/// Where a loading stands at a record point: what its checkpoint keeps beside the world.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct WallState {
    bags: Vec<WallBag>,
    base: usize,
    top: usize,
    /// The world's step when the loading started.
    start_step: u64,
    /// The top plate's height when the loading started (m).
    y_top0: f64,
    /// The wall's height as built (m).
    height: f64,
    /// Each bag's centroid as built.
    centroids0: Vec<Vec2>,
    /// Settled checks in a row so far.
    settled_checks: u32,
    /// The top plate's height at the last settling check (m).
    #[serde(default)]
    y_top_last: f64,
    records: Vec<WallRecord>,
    build_seconds: f64,
    /// Loading time before this session (s).
    loading_seconds: f64,
}

/// The centroid of disks `r` of `pos`.
fn centroid(pos: &[Vec2], r: std::ops::Range<usize>) -> Vec2 {
    let n = r.len() as f64;
    pos[r].iter().fold(Vec2::zeros(), |s, &x| s + x) / n
}

impl WallState {
    /// The record of `w`, the plate's speed measured since the last check.
    fn record(&self, w: &World) -> WallRecord {
        let (mean, max, broken) = w.bonds.tensions(0..w.bonds.len());
        let sunk = self.y_top_last - w.walls[self.top].a.y;
        WallRecord {
            step: w.step - self.start_step,
            sigma_v_kpa: w.wall_stress(self.top) / 1e3,
            base_kpa: w.wall_stress(self.base) / 1e3,
            settlement_m: self.y_top0 - w.walls[self.top].a.y,
            mean_tension_n_per_m: mean,
            max_tension_n_per_m: max,
            rms_speed_m_per_s: w.rms_speed(),
            unbalanced_force_ratio: w.unbalanced_force_ratio(),
            plate_strain_rate_per_s: sunk / (CONSOLIDATION_CHECK_STEPS as f64 * w.dt()) / self.height,
            bonds_broken: broken,
        }
    }

    fn bag_states(&self, w: &World) -> Vec<BagState> {
        let p = &w.particles;
        self.bags
            .iter()
            .zip(&self.centroids0)
            .map(|(b, &c0)| {
                let (mean, max, broken) = w.bonds.tensions(b.bonds.clone());
                let (lo, hi) = b.skin.clone().fold(
                    (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
                    |(lo, hi), i| {
                        let r = Vec2::repeat(p.radius[i]);
                        ((p.pos[i] - r).inf(&lo), (p.pos[i] + r).sup(&hi))
                    },
                );
                let c = centroid(&p.pos, b.disks.clone());
                BagState {
                    row: b.row,
                    column: b.column,
                    mean_tension_n_per_m: mean,
                    max_tension_n_per_m: max,
                    width_m: hi.x - lo.x,
                    height_m: hi.y - lo.y,
                    dx_m: c.x - c0.x,
                    dy_m: c.y - c0.y,
                    bonds_broken: broken,
                }
            })
            .collect()
    }
}

/// Loads the wall of `cfg` at `sigma_v` (Pa): builds it, sets the top plate's servo and runs
/// until the wall is in [`EQUILIBRIUM`], a bond breaks or `bag.loading.max_consolidation_steps` have
/// run, recording every `record_steps`. With checkpoints in `ctx`, it saves its state at
/// record points when the store asks, and starts from the last saved state of this case if
/// there is one.
pub fn run_wall_case(cfg: &SoilbagWallConfig, ctx: &RunContext, sigma_v: f64) -> Result<WallCase> {
    let kpa = sigma_v / 1e3;
    let case = case_name(kpa);
    let mut progress = Progress::new(format!("{} soilbag wall {kpa} kPa", cfg.engine.name()), ctx.quiet);
    let (mut e, mut st) = match ctx.checkpoints.load::<WallState>(TEST, &case)? {
        Some((world, st)) => {
            progress.note(&format!("resumed from its checkpoint after {} loading steps", world.step - st.start_step));
            (cfg.engine.resume(world), st)
        }
        None => {
            let clock = Instant::now();
            progress.note(&format!("building a wall of {} x {} bags", cfg.rows, cfg.columns));
            let wall = build_wall(cfg, sigma_v)?;
            let mut e = cfg.engine.build(&wall.model)?;
            let w = e.world_mut();
            w.settings.local_damping = cfg.bag.loading.local_damping;
            w.set_wall_control(wall.top, cfg.bag.servo(sigma_v, wall.mean_diameter));
            let w = e.world();
            progress.note(&format!(
                "loading {} disks and {} bonds to {kpa} kPa (dt = {:.3e} s)",
                w.particles.len(),
                w.bonds.fn_.len(),
                w.dt()
            ));
            let st = WallState {
                centroids0: wall.bags.iter().map(|b| centroid(&w.particles.pos, b.disks.clone())).collect(),
                bags: wall.bags,
                base: wall.base,
                top: wall.top,
                start_step: w.step,
                y_top0: w.walls[wall.top].a.y,
                y_top_last: w.walls[wall.top].a.y,
                height: wall.height,
                settled_checks: 0,
                records: Vec::new(),
                build_seconds: clock.elapsed().as_secs_f64(),
                loading_seconds: 0.0,
            };
            (e, st)
        }
    };
    let height = st.height;
    let observe = |w: &World, r: &WallRecord| {
        ctx.observers.observe(&Frame {
            test: TEST,
            case: &case,
            world: w,
            strain: r.settlement_m / height,
            sigma1_kpa: r.sigma_v_kpa,
            sigma2_kpa: 0.0,
        })
    };
    if st.y_top_last == 0.0 {
        // A checkpoint of before the plate's speed was kept: the last record's height.
        st.y_top_last = st.y_top0 - st.records.last().map_or(0.0, |r| r.settlement_m);
    }
    if st.records.is_empty() {
        let first = st.record(e.world());
        observe(e.world(), &first)?;
        st.records.push(first);
    }
    let clock = Instant::now();
    let loading = &cfg.bag.loading;
    let budget = loading.max_consolidation_steps;
    progress.starting_at((e.world().step - st.start_step) as f64 / budget as f64);
    progress.phase(Phase::Loading);
    let (settled, burst) = loop {
        e.run(CONSOLIDATION_CHECK_STEPS)?;
        let w = e.world();
        let steps = w.step - st.start_step;
        let r = st.record(w);
        st.y_top_last = w.walls[st.top].a.y;
        let off = (w.wall_stress(st.top) - sigma_v).abs() / sigma_v;
        if off <= loading.consolidation_tolerance && EQUILIBRIUM.holds(&r) {
            st.settled_checks += 1;
        } else {
            st.settled_checks = 0;
        }
        let settled = st.settled_checks >= SETTLED_CHECKS;
        let burst = w.bonds.breaks.first().map(|b| b.bond);
        let end = settled || burst.is_some() || steps >= budget;
        if steps % cfg.record_steps == 0 || end {
            observe(w, &r)?;
            progress.update(steps as f64 / budget as f64, || {
                format!(
                    "step {steps}: sigma_v {:.2} kPa (base {:.2}), sank {:.2} mm at {:.1e} /s, unbalanced {:.1e}, tension mean {:.0} max {:.0} N/m",
                    r.sigma_v_kpa,
                    r.base_kpa,
                    1e3 * r.settlement_m,
                    r.plate_strain_rate_per_s,
                    r.unbalanced_force_ratio,
                    r.mean_tension_n_per_m,
                    r.max_tension_n_per_m,
                )
            });
            st.records.push(r);
            if !end && ctx.checkpoints.due(TEST, &case) {
                let mut saved = st.clone();
                saved.loading_seconds += clock.elapsed().as_secs_f64();
                ctx.checkpoints.save(TEST, &case, w, &saved)?;
            }
        }
        if end {
            break (settled, burst);
        }
    };
    let w = e.world();
    let burst = burst.and_then(|k| st.bags.iter().find(|b| b.bonds.contains(&k)).map(|b| (b.row, b.column)));
    match (settled, burst) {
        (_, Some((row, column))) => progress.note(&format!("a bond of the bag in course {row}, place {column} broke")),
        (true, _) => progress.note("in equilibrium"),
        _ => {
            let r = st.records.last().copied().unwrap_or_else(|| st.record(w));
            let e = EQUILIBRIUM;
            progress.note(&format!(
                "not in equilibrium after {budget} steps (bag.loading.max_consolidation_steps): base {:.2} against top \
                 {:.2} kPa (within {:.0}% wanted), unbalanced-force ratio {:.1e} (at most {:.0e}), plate {:.1e} /s (at \
                 most {:.0e}); its settlement and tensions are left out of the summary",
                r.base_kpa,
                r.sigma_v_kpa,
                100.0 * e.balance,
                r.unbalanced_force_ratio,
                e.unbalanced_force_ratio,
                r.plate_strain_rate_per_s,
                e.plate_strain_rate
            ))
        }
    }
    let loading_steps = w.step - st.start_step;
    let loading_seconds = st.loading_seconds + clock.elapsed().as_secs_f64();
    Ok(WallCase {
        sigma_v_target_kpa: kpa,
        bags: st.bag_states(w),
        settled,
        burst,
        loading_steps,
        settlement_m: st.y_top0 - w.walls[st.top].a.y,
        disks: w.particles.len(),
        bonds: w.bonds.fn_.len(),
        dt_s: w.dt(),
        build_seconds: st.build_seconds,
        loading_seconds,
        particle_steps_per_second: w.particles.len() as f64 * loading_steps as f64 / loading_seconds,
        records: st.records,
    })
}

/// Loads the wall at every vertical stress of `cfg` (on the run context's threads when it
/// runs cases in parallel; each loading is deterministic). With `dir`, each loading's
/// records are written there as soon as it ends.
pub fn run_wall(cfg: &SoilbagWallConfig, ctx: &RunContext, dir: Option<&Path>) -> Result<SoilbagWallResult> {
    cfg.validate()?;
    let start = Instant::now();
    let cases = crate::lab::jobs::map(ctx.case_threads(), &cfg.sigma_v_kpa, |&kpa| {
        let c = run_wall_case(cfg, ctx, kpa * 1e3)?;
        if let Some(dir) = dir {
            super::figures::write_case(&c, dir)?;
        }
        Ok(c)
    })
    .into_iter()
    .collect::<Result<_>>()?;
    Ok(SoilbagWallResult {
        engine: cfg.engine,
        config: cfg.clone(),
        cases,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
