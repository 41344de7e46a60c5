//! The interface friction test of two bag layers (docs/MODEL.md §4.3, paper §3, Figs. 5-6).
//!
//! Two straight bonded strips, one resting on the other: the lower one (group
//! `bag_lower`) is clamped, the upper one (group `bag_upper`, shorter, its disks in the
//! valleys between the lower disks) carries a constant normal force Fn spread over its
//! disks and is pushed from its left end by a rigid wall moving at a slow constant speed.
//! Fs is the force on the pusher; its peak over the push, for several Fn, gives the
//! apparent interface friction coefficient `mu_eff = peak Fs / Fn`.
//!
//! Forces are per metre of thickness: Fn and Fs are in N/m (N for a 1 m thick slice).
//!
//! What sets the coefficient: the upper disks sit in the valleys of the lower layer, whose
//! contact normals lean by `asin(s / 4r)` from the vertical (14.5 deg for the overlapping
//! bag, 30 deg for the non-overlapping one), so a rigid upper layer starts to slide at
//! `Fs / Fn = tan(theta + atan(mu))`: 0.48 and 0.88 with mu = 0.2. Past the peak the
//! contact-bonded upper chain counter-rotates neighbour against neighbour (a gear mode that
//! contact bonds do not resist, and the frictionless contacts of disks two apart in one
//! layer do not either), so part of its disks roll and Fs falls below the rigid estimate.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::lab::bag::{add_chain, paper_bond, BagSpacing, Chain, ChainSpec};
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::math::vec2;
use crate::model::{BondParams, ContactParams, Fixity, Group, GroupId, Model, PairTable, Wall, WallControl};
use crate::output::{ensure_dir, fit_line, fit_through_origin, write_json};
use crate::paper;
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};

/// Size of `friction.png` (pixels).
const FIGURE_SIZE: (u32, u32) = (800, 600);
/// Size of `friction_curves.png`, larger for its legend of every run (pixels).
const CURVES_FIGURE_SIZE: (u32, u32) = (1000, 700);

/// Group of the clamped lower layer.
pub const LOWER: GroupId = GroupId(0);
/// Group of the pushed upper layer.
pub const UPPER: GroupId = GroupId(1);
/// Group of the pusher wall.
pub const PUSHER: GroupId = GroupId(2);

/// What friction tests to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionConfig {
    /// Radius of the bag disks (m).
    pub disk_radius: f64,
    /// Bonds of both strips.
    pub bond: BondParams,
    /// The bag types to test.
    pub bag_types: Vec<BagSpacing>,
    /// Normal forces on the upper layer (N/m), each a separate run.
    pub normal_forces: Vec<f64>,
    /// Friction between the two layers (disks of one layer have none).
    pub interface_mu: f64,
    /// Length of the upper strip in disk spacings.
    pub upper_spacings: usize,
    /// How many spacings the lower strip extends beyond each end of the upper one.
    pub margin_spacings: usize,
    /// Pusher speed (m/s).
    pub push_speed: f64,
    /// How far the pusher travels, in disk spacings (the peak comes before half a spacing:
    /// that is where the upper disks reach the tops of the lower ones).
    pub push_spacings: f64,
    /// Steps with the pusher at rest while the normal force seats the upper layer.
    pub settle_steps: u64,
    /// About this many points of each Fs curve are kept.
    pub curve_points: u64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Which engine runs it.
    pub engine: EngineKind,
}

impl FrictionConfig {
    /// The paper's bags (0.2 mm disks, Table 1 stiffness, interface mu 0.2), both types,
    /// Fn = 1..10 N/m in eight steps, a 20-spacing upper strip pushed at 0.05 mm/s over
    /// 0.6 spacing (past the tops of the lower disks, to show the whole Fs curve).
    ///
    /// The speed: the peak carries a dynamic excess of about `sqrt(kn_wall m) v`
    /// (about 70 N s/m x v here, measured), 0.4 % of the smallest peak at 0.05 mm/s.
    pub fn paper() -> Self {
        FrictionConfig {
            disk_radius: 0.5 * paper::BAG_DIAMETER,
            bond: paper_bond(),
            bag_types: vec![BagSpacing::Overlapping, BagSpacing::NonOverlapping],
            normal_forces: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0],
            interface_mu: paper::BAG_INTERFACE_MU,
            upper_spacings: 20,
            margin_spacings: 4,
            push_speed: 5e-5,
            push_spacings: 0.6,
            settle_steps: 20_000,
            curve_points: 1000,
            local_damping: paper::LOCAL_DAMPING,
            engine: EngineKind::Reference,
        }
    }

    /// Five normal forces over a factor of five, a 10-spacing upper strip pushed at
    /// 0.1 mm/s over 0.05 spacing, just past the peak (which comes within 0.025 spacing),
    /// for tests.
    pub fn quick() -> Self {
        FrictionConfig {
            normal_forces: vec![2.0, 4.0, 6.0, 8.0, 10.0],
            upper_spacings: 10,
            margin_spacings: 3,
            push_speed: 1e-4,
            push_spacings: 0.05,
            settle_steps: 10_000,
            ..Self::paper()
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("friction.disk_radius", self.disk_radius)?;
        self.bond.validate("friction.bond")?;
        check_non_negative("friction.interface_mu", self.interface_mu)?;
        check_positive("friction.push_speed", self.push_speed)?;
        check_positive("friction.push_spacings", self.push_spacings)?;
        check_non_negative("friction.local_damping", self.local_damping)?;
        if self.bag_types.is_empty() {
            return Err(Error::invalid("friction.bag_types", "[]", "at least one bag type"));
        }
        if self.normal_forces.len() < 2 {
            return Err(Error::invalid("friction.normal_forces", self.normal_forces.len(), "at least two values"));
        }
        for (k, &f) in self.normal_forces.iter().enumerate() {
            check_positive(format!("friction.normal_forces[{k}]"), f)?;
        }
        if self.upper_spacings < 2 {
            return Err(Error::invalid("friction.upper_spacings", self.upper_spacings, ">= 2"));
        }
        // The upper strip must stay on the lower one: its right end moves by the push.
        if (self.margin_spacings as f64) < self.push_spacings + 1.0 {
            return Err(Error::invalid(
                "friction.margin_spacings",
                self.margin_spacings,
                format!(
                    ">= push_spacings + 1 = {} so the upper strip stays on the lower one",
                    self.push_spacings + 1.0
                ),
            ));
        }
        if self.curve_points == 0 {
            return Err(Error::invalid("friction.curve_points", 0, ">= 1"));
        }
        Ok(())
    }
}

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

/// The two layers and the pusher of one run, and where they are.
pub struct FrictionSetup {
    /// The model.
    pub model: Model,
    /// The clamped lower strip.
    pub lower: Chain,
    /// The pushed upper strip.
    pub upper: Chain,
    /// Index of the pusher wall.
    pub pusher: usize,
}

/// Builds the model of one run: bag type `bag`, normal force `fn_n` (N/m).
pub fn friction_model(cfg: &FrictionConfig, bag: BagSpacing, fn_n: f64) -> Result<FrictionSetup> {
    cfg.validate()?;
    let (r, s) = (cfg.disk_radius, bag.distance(cfg.disk_radius));
    let bag_kn = paper::BAG_KN;
    let bag_ks = bag_kn / paper::KN_OVER_KS;
    let wall_kn = paper::BAG_WALL_KN;
    let groups = vec![
        Group { name: "bag_lower".into(), density: paper::DENSITY },
        Group { name: "bag_upper".into(), density: paper::DENSITY },
        Group { name: "pusher".into(), density: 0.0 },
    ];
    let mut pairs = PairTable::new(3);
    pairs.set(LOWER, LOWER, ContactParams::linear(bag_kn, bag_ks, paper::BAG_MU));
    pairs.set(UPPER, UPPER, ContactParams::linear(bag_kn, bag_ks, paper::BAG_MU));
    pairs.set(LOWER, UPPER, ContactParams::linear(bag_kn, bag_ks, cfg.interface_mu));
    for g in [LOWER, UPPER, PUSHER] {
        pairs.set(g, PUSHER, ContactParams::linear(wall_kn, wall_kn / paper::KN_OVER_KS, paper::BAG_MU));
    }
    let mut m = Model::new(groups, pairs);
    m.settings.local_damping = cfg.local_damping;

    let n_low = cfg.upper_spacings + 2 * cfg.margin_spacings + 1;
    let lower = add_chain(
        &mut m,
        &ChainSpec {
            points: vec![vec2(0.0, 0.0), vec2(n_low as f64 * s, 0.0)],
            closed: false,
            disk_radius: r,
            spacing: bag,
            bond: cfg.bond,
            group: LOWER,
        },
    )?;
    for i in lower.disks() {
        m.particles.fixity[i] = Fixity::FIXED;
    }
    // The upper disks sit half a spacing off the lower ones, in the valleys, at the height
    // where each just touches its two lower neighbours (Fig. 5): the normal force then
    // seats them.
    let x0 = (cfg.margin_spacings as f64 + 0.5) * s;
    let y = ((2.0 * r).powi(2) - (0.5 * s).powi(2)).sqrt();
    let upper = add_chain(
        &mut m,
        &ChainSpec {
            points: vec![vec2(x0, y), vec2(x0 + cfg.upper_spacings as f64 * s, y)],
            closed: false,
            disk_radius: r,
            spacing: bag,
            bond: cfg.bond,
            group: UPPER,
        },
    )?;
    let per_disk = fn_n / upper.count as f64;
    for i in upper.disks() {
        m.particles.external_force[i] = vec2(0.0, -per_disk);
    }
    // A vertical pusher just touching the leftmost upper disk, its lower end above the top
    // of the lower layer so it only ever touches the upper strip.
    let xw = x0 - r;
    let pusher = m.add_wall(Wall::new("pusher", vec2(xw, y - 0.5 * r), vec2(xw, y + 1.5 * r), vec2(1.0, 0.0), PUSHER));
    Ok(FrictionSetup { model: m, lower, upper, pusher })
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
    let case = format!("{}_fn{fn_n}", bag_name(bag));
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
    let threads = ctx.threads().min(jobs.len());
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<FrictionRun>>>> = Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= jobs.len() {
                    break;
                }
                let (bag, fn_n) = jobs[k];
                let run = run_friction_case(cfg, ctx, bag, fn_n);
                if !ctx.quiet {
                    match &run {
                        Ok(r) => eprintln!(
                            "[friction {}] {:?} Fn = {} N/m: peak Fs = {:.4} N/m ({:.1} s)",
                            cfg.engine.name(),
                            bag,
                            fn_n,
                            r.fs_peak_n,
                            r.wall_seconds
                        ),
                        Err(e) => eprintln!("[friction] {bag:?} Fn = {fn_n} N/m failed: {e}"),
                    }
                }
                results.lock().unwrap()[k] = Some(run);
            });
        }
    });
    let runs: Vec<FrictionRun> =
        results.into_inner().unwrap().into_iter().map(|r| r.expect("every job ran")).collect::<Result<_>>()?;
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

/// The summary of one bag type in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionBagSummary {
    /// Bonds broken over all its runs (should be none).
    pub bonds_broken: usize,
    /// Disks in the lower and upper strips.
    pub disks_lower_upper: Option<(usize, usize)>,
    /// Time step (s).
    pub dt_s: Option<f64>,
    /// Normal forces (N/m).
    pub fn_n: Vec<f64>,
    /// Peak pusher forces (N/m).
    pub fs_peak_n: Vec<f64>,
    /// Intercept of the free line fit (N/m).
    pub line_intercept_n: f64,
    /// R² of the free line fit.
    pub line_r2: f64,
    /// Slope of the free line fit.
    pub line_slope: f64,
    /// Slope of the line through the origin: the apparent friction coefficient.
    pub mu_eff: f64,
    /// Centred R² of that line.
    pub r2: f64,
    /// Steps of each run (settling and push).
    pub steps_per_run: Option<u64>,
    /// Pusher travel at the peak, per normal force (m).
    pub travel_at_peak_m: Vec<f64>,
    /// True if the upper strip stayed on the lower one in every run.
    pub upper_stayed_on_lower: bool,
}

/// The summary written as `summary.json` (fields in the order the file has them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionSummary {
    /// Engine name.
    pub engine: String,
    /// The interface friction coefficient given.
    pub interface_mu_input: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// The non-overlapping bag, if it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub non_overlapping: Option<FrictionBagSummary>,
    /// The overlapping bag, if it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlapping: Option<FrictionBagSummary>,
    /// Pusher speed (m/s).
    pub push_speed_m_per_s: f64,
    /// The units of the forces.
    pub units: String,
    /// Length of the upper strip in disk spacings.
    pub upper_spacings: usize,
    /// Wall-clock time of all runs (s).
    pub wall_seconds: f64,
}

impl FrictionSummary {
    /// The summary of bag type `bag`, if it was run.
    pub fn bag(&self, bag: BagSpacing) -> Option<&FrictionBagSummary> {
        match bag {
            BagSpacing::Overlapping => self.overlapping.as_ref(),
            BagSpacing::NonOverlapping => self.non_overlapping.as_ref(),
        }
    }
}

impl FrictionResult {
    /// The summary of this result.
    pub fn summary(&self) -> FrictionSummary {
        let mut summary = FrictionSummary {
            engine: self.engine.name().into(),
            interface_mu_input: self.config.interface_mu,
            local_damping: self.config.local_damping,
            non_overlapping: None,
            overlapping: None,
            push_speed_m_per_s: self.config.push_speed,
            units: "forces per metre of thickness: fn_n and fs_peak_n in N/m (N for a 1 m slice)".into(),
            upper_spacings: self.config.upper_spacings,
            wall_seconds: self.wall_seconds,
        };
        for s in &self.series {
            let runs: Vec<&FrictionRun> = self.runs.iter().filter(|x| x.bag == s.bag).collect();
            let b = FrictionBagSummary {
                bonds_broken: runs.iter().map(|x| x.bonds_broken).sum(),
                disks_lower_upper: runs.first().map(|x| x.disks),
                dt_s: runs.first().map(|x| x.dt),
                fn_n: s.fn_n.clone(),
                fs_peak_n: s.fs_peak_n.clone(),
                line_intercept_n: s.line_intercept,
                line_r2: s.line_r2,
                line_slope: s.line_slope,
                mu_eff: s.mu_eff,
                r2: s.r2,
                steps_per_run: runs.first().map(|x| x.steps),
                travel_at_peak_m: runs.iter().map(|x| x.travel_at_peak).collect(),
                upper_stayed_on_lower: runs.iter().all(|x| x.upper_stayed_on_lower),
            };
            match s.bag {
                BagSpacing::Overlapping => summary.overlapping = Some(b),
                BagSpacing::NonOverlapping => summary.non_overlapping = Some(b),
            }
        }
        summary
    }
}

/// The bag friction test as a [`LabTest`](crate::lab::LabTest).
pub struct BagFriction;

impl crate::lab::LabTest for BagFriction {
    const KIND: crate::lab::TestKind = crate::lab::TestKind::BagFriction;
    const CHECKPOINTED: bool = false;
    const HEADLINE: &'static [&'static str] = &["overlapping_mu_eff", "non_overlapping_mu_eff"];
    type Config = FrictionConfig;
    type Summary = FrictionSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> FrictionConfig {
        let mut c = match preset {
            crate::lab::Preset::Paper => FrictionConfig::paper(),
            crate::lab::Preset::Quick => FrictionConfig::quick(),
        };
        c.engine = engine;
        c
    }

    /// Every push: each bag type at each normal force, settled then pushed.
    fn plan(cfg: &FrictionConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        cfg.validate()?;
        let mut cases = Vec::new();
        for &bag in &cfg.bag_types {
            for &fn_n in &cfg.normal_forces {
                let setup = friction_model(cfg, bag, fn_n)?;
                let dt = crate::dynamics::World::new(&setup.model)?.dt();
                let push = (cfg.push_spacings * bag.distance(cfg.disk_radius) / (cfg.push_speed * dt)).ceil() as u64;
                let steps = cfg.settle_steps + push;
                cases.push(crate::lab::plan::CasePlan {
                    label: format!("bag friction {} Fn = {fn_n} N/m", bag_name(bag)),
                    model: setup.model,
                    steps,
                    max_steps: steps,
                    steps_note: format!("{} to settle, then the push", cfg.settle_steps),
                    speeds: vec![crate::lab::plan::WallSpeed {
                        field: "friction.push_speed",
                        value: cfg.push_speed,
                        speed: cfg.push_speed,
                    }],
                });
            }
        }
        Ok(cases)
    }

    fn run(cfg: &FrictionConfig, ctx: &RunContext, dir: &Path) -> Result<FrictionSummary> {
        let r = run_friction(cfg, ctx)?;
        write_friction_outputs(&r, dir)?;
        Ok(r.summary())
    }

    /// The summary with each bag type's `mu_eff` also as `<bag>_mu_eff`, for the table.
    fn table_summary(summary: &FrictionSummary) -> serde_json::Value {
        let mut v = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
        for bag in ["overlapping", "non_overlapping"] {
            if let Some(mu) = v.get(bag).and_then(|b| b.get("mu_eff")).cloned() {
                v[format!("{bag}_mu_eff")] = mu;
            }
        }
        v
    }
}

fn bag_name(b: BagSpacing) -> &'static str {
    match b {
        BagSpacing::Overlapping => "overlapping",
        BagSpacing::NonOverlapping => "non_overlapping",
    }
}

fn write_rows(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| Error::io(path, e))?;
    w.write_record(header).map_err(|e| Error::io(path, e))?;
    for row in rows {
        w.write_record(&row).map_err(|e| Error::io(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes `friction.csv` (one row per run), `friction_curves.csv` (Fs against pusher
/// travel), `friction.png` (peak Fs vs Fn with the fitted lines and mu = 0.2 dashed, like
/// the paper's Fig. 6), `friction_curves.png` and `summary.json` into `dir`.
pub fn write_friction_outputs(r: &FrictionResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    write_rows(
        &dir.join("friction.csv"),
        &["bag_type", "fn_n_per_m", "fs_peak_n_per_m", "fs_over_fn", "travel_at_peak_m", "bonds_broken"],
        r.runs.iter().map(|x| {
            vec![
                bag_name(x.bag).to_string(),
                format!("{:e}", x.fn_n),
                format!("{:e}", x.fs_peak_n),
                format!("{:e}", x.fs_peak_n / x.fn_n),
                format!("{:e}", x.travel_at_peak),
                x.bonds_broken.to_string(),
            ]
        }),
    )?;
    write_rows(
        &dir.join("friction_curves.csv"),
        &["bag_type", "fn_n_per_m", "step", "time_s", "travel_m", "fs_n_per_m", "upper_dx_m", "upper_dy_m"],
        r.runs.iter().flat_map(|x| {
            x.curve.iter().map(move |q| {
                vec![
                    bag_name(x.bag).to_string(),
                    format!("{:e}", x.fn_n),
                    q.step.to_string(),
                    format!("{:e}", q.time_s),
                    format!("{:e}", q.travel),
                    format!("{:e}", q.fs),
                    format!("{:e}", q.upper_dx),
                    format!("{:e}", q.upper_dy),
                ]
            })
        }),
    )?;

    let fmax = r.config.normal_forces.iter().cloned().fold(0.0, f64::max) * 1.05;
    let mut plot = LinePlot::new(
        format!("Bag interface friction ({} engine)", r.engine.name()),
        "normal force Fn (N/m)",
        "peak side thrust Fs (N/m)",
    )
    .legend(LegendPosition::UpperLeft)
    .x_range(0.0, fmax);
    for (k, s) in r.series.iter().enumerate() {
        let name = bag_name(s.bag).replace('_', "-");
        plot = plot
            .series(
                Series::new(
                    name.clone(),
                    s.fn_n.iter().cloned().zip(s.fs_peak_n.iter().cloned()),
                    SeriesStyle::Markers,
                )
                .colour(Colour::Palette(k)),
            )
            .series(
                Series::new(
                    format!("{name} fit: mu = {:.3}", s.mu_eff),
                    [(0.0, 0.0), (fmax, s.mu_eff * fmax)],
                    SeriesStyle::Line,
                )
                .colour(Colour::Palette(k)),
            );
    }
    let mu = r.config.interface_mu;
    plot = plot.series(
        Series::new(format!("input mu = {mu}"), [(0.0, 0.0), (fmax, mu * fmax)], SeriesStyle::Dashed)
            .colour(Colour::Rgb(90, 90, 90)),
    );
    let png = dir.join("friction.png");
    plot.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    let mut curves = LinePlot::new(
        format!("Side thrust against pusher travel ({} engine)", r.engine.name()),
        "pusher travel / disk spacing (-)",
        "Fs / Fn (-)",
    )
    .legend(LegendPosition::UpperRight);
    for x in &r.runs {
        let s = x.bag.distance(r.config.disk_radius);
        curves = curves.line(
            format!("{} Fn = {}", bag_name(x.bag).replace('_', "-"), x.fn_n),
            x.curve.iter().map(|q| (q.travel / s, q.fs / x.fn_n)),
        );
    }
    let png = dir.join("friction_curves.png");
    curves.save_png(&png, CURVES_FIGURE_SIZE.0, CURVES_FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    write_json(dir.join("summary.json"), &r.summary())
}
