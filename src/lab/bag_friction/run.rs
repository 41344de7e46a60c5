//! Running the friction test: one push per bag type and normal force, its Fs against the
//! pusher's travel and peak, and the line fitted through the peaks of each bag type.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::build::friction_model;
use super::FrictionConfig;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::fit::{fit_line, fit_through_origin};
use crate::lab::bag::BagSpacing;
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::math::vec2;
use crate::model::WallControl;

/// One recorded point of a push.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionPoint {
    /// Push step (0 at the first step of the push).
    #[serde(default)]
    pub step: u64,
    /// Time since the push started (s).
    #[serde(default)]
    pub time_s: f64,
    /// Pusher travel since the push started (m).
    pub travel: f64,
    /// Force on the pusher (N/m).
    pub fs: f64,
    /// Mean horizontal displacement of the upper disks since the push started (m).
    pub upper_dx: f64,
    /// Mean rise of the upper disks since the push started (m).
    pub upper_dy: f64,
}

/// One push at one normal force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionRun {
    /// The bag type.
    pub bag: BagSpacing,
    /// Normal force on the upper layer (N/m).
    pub fn_n: f64,
    /// Peak force on the pusher (N/m).
    pub fs_peak_n: f64,
    /// Pusher travel at the peak (m).
    pub travel_at_peak: f64,
    /// Bonds broken during the run (should be none).
    pub bonds_broken: usize,
    /// True if the upper strip stayed within the lower one's extent.
    pub upper_stayed_on_lower: bool,
    /// Disks in the lower and upper strips.
    pub disks: (usize, usize),
    /// The Fs curve.
    pub curve: Vec<FrictionPoint>,
    /// Time step (s).
    pub dt: f64,
    /// Steps run (settling and push).
    pub steps: u64,
    /// Wall-clock time (s).
    pub wall_seconds: f64,
}

/// The runs of one bag type and the fits of peak Fs against Fn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionSeries {
    /// The bag type.
    pub bag: BagSpacing,
    /// Normal forces (N/m).
    pub fn_n: Vec<f64>,
    /// Peak pusher forces (N/m).
    pub fs_peak_n: Vec<f64>,
    /// Slope of the line through the origin: the apparent friction coefficient.
    pub mu_eff: f64,
    /// Centred R² of that line.
    pub r2: f64,
    /// Intercept of the free line fit (N/m).
    pub line_intercept: f64,
    /// Slope of the free line fit.
    pub line_slope: f64,
    /// R² of the free line fit.
    pub line_r2: f64,
}

/// What the friction tests measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionResult {
    /// The engine that ran them.
    pub engine: EngineKind,
    /// The configuration.
    pub config: FrictionConfig,
    /// One series per bag type, in the order of `config.bag_types`.
    pub series: Vec<FrictionSeries>,
    /// Every run, bag type by bag type, Fn in the order given.
    pub runs: Vec<FrictionRun>,
    /// Wall-clock time of all runs (s).
    pub wall_seconds: f64,
}

impl FrictionResult {
    /// The series of bag type `bag`.
    pub fn series_of(&self, bag: BagSpacing) -> Option<&FrictionSeries> {
        self.series.iter().find(|s| s.bag == bag)
    }
}

/// Runs one push: bag type `bag` at normal force `fn_n` (N/m).
pub fn run_friction_case(cfg: &FrictionConfig, ctx: &RunContext, bag: BagSpacing, fn_n: f64) -> Result<FrictionRun> {
    let start = Instant::now();
    let setup = friction_model(cfg, bag, fn_n)?;
    let s = bag.distance(cfg.disk_radius);
    let mut e = cfg.engine.build(&setup.model)?;
    e.run(cfg.settle_steps)?;
    let w0 = e.world();
    let mean = |w: &crate::World| {
        let p = &w.particles;
        let sum = setup.upper.disks().fold(vec2(0.0, 0.0), |acc, i| acc + p.pos[i]);
        sum / setup.upper.count as f64
    };
    let c0 = mean(w0);
    let xw0 = w0.walls[setup.pusher].a.x;
    let dt = w0.dt();
    e.world_mut().set_wall_control(setup.pusher, WallControl::Velocity(vec2(cfg.push_speed, 0.0)));
    let push_steps = (cfg.push_spacings * s / (cfg.push_speed * dt)).ceil() as u64;
    let (mut peak, mut travel_at_peak) = (0.0f64, 0.0);
    let every = (push_steps / cfg.curve_points).max(1);
    let case = format!("{}_fn{fn_n}", bag.name());
    let mut curve = Vec::with_capacity((push_steps / every + 2) as usize);
    for k in 0..push_steps {
        e.step()?;
        let w = e.world();
        // The load on the pusher comes from the positions at the start of this step, when
        // the wall had travelled k steps.
        let travel = w.walls[setup.pusher].a.x - xw0 - cfg.push_speed * dt;
        let fs = -w.wall_loads[setup.pusher].force.dot(&w.walls[setup.pusher].inward);
        if fs > peak {
            peak = fs;
            travel_at_peak = travel;
        }
        if k % every == 0 || k + 1 == push_steps {
            let c = mean(w);
            curve.push(FrictionPoint {
                step: k,
                time_s: k as f64 * dt,
                travel,
                fs,
                upper_dx: c.x - c0.x,
                upper_dy: c.y - c0.y,
            });
            ctx.observers.observe(&Frame {
                test: "bag_friction",
                case: &case,
                world: w,
                strain: travel / s,
                sigma1_kpa: 0.0,
                sigma2_kpa: 0.0,
            })?;
        }
    }
    let w = e.world();
    let p = &w.particles;
    let (lo, hi) = (p.pos[setup.lower.first].x, p.pos[setup.lower.first + setup.lower.count - 1].x);
    let on = setup.upper.disks().all(|i| p.pos[i].x > lo && p.pos[i].x < hi);
    Ok(FrictionRun {
        bag,
        fn_n,
        fs_peak_n: peak,
        travel_at_peak,
        bonds_broken: w.bonds.breaks.len(),
        upper_stayed_on_lower: on,
        disks: (setup.lower.count, setup.upper.count),
        curve,
        dt,
        steps: w.step,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Runs every bag type at every normal force (in parallel; each run is deterministic) and
/// fits peak Fs against Fn.
pub fn run_friction(cfg: &FrictionConfig, ctx: &RunContext) -> Result<FrictionResult> {
    cfg.validate()?;
    let start = Instant::now();
    let jobs: Vec<(BagSpacing, f64)> =
        cfg.bag_types.iter().flat_map(|&b| cfg.normal_forces.iter().map(move |&f| (b, f))).collect();
    let runs = crate::lab::jobs::map(ctx.case_threads(), &jobs, |&(bag, fn_n)| {
        let run = run_friction_case(cfg, ctx, bag, fn_n);
        if !ctx.quiet {
            match &run {
                Ok(r) => crate::errln!(
                    "[friction {}] {:?} Fn = {} N/m: peak Fs = {:.4} N/m ({:.1} s)",
                    cfg.engine.name(),
                    bag,
                    fn_n,
                    r.fs_peak_n,
                    r.wall_seconds
                ),
                Err(e) => crate::errln!("[friction] {bag:?} Fn = {fn_n} N/m failed: {e}"),
            }
        }
        run
    });
    let runs: Vec<FrictionRun> = runs.into_iter().collect::<Result<_>>()?;
    let series = cfg
        .bag_types
        .iter()
        .map(|&bag| {
            let rs: Vec<&FrictionRun> = runs.iter().filter(|r| r.bag == bag).collect();
            let pts: Vec<(f64, f64)> = rs.iter().map(|r| (r.fn_n, r.fs_peak_n)).collect();
            let (mu_eff, r2) = fit_through_origin(&pts);
            let (line_intercept, line_slope, line_r2) = fit_line(&pts);
            FrictionSeries {
                bag,
                fn_n: pts.iter().map(|p| p.0).collect(),
                fs_peak_n: pts.iter().map(|p| p.1).collect(),
                mu_eff,
                r2,
                line_intercept,
                line_slope,
                line_r2,
            }
        })
        .collect();
    Ok(FrictionResult {
        engine: cfg.engine,
        config: cfg.clone(),
        series,
        runs,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
