//! The bag tensile test (docs/MODEL.md §4.2, paper §2.2 and Fig. 4): a straight bonded
//! strip pulled apart at its two end disks at a slow constant rate until a bond breaks.
//!
//! The tension T (N per metre of thickness) is measured as the reaction on the pulled end
//! disks and checked against the bond forces; strain is the elongation over the initial
//! distance between the pulled disks.
//!
//! The strip starts with the velocity profile of a uniform stretch, so every bond carries
//! the same tension to rounding: all of them reach the strength in the same step and the
//! whole strip comes apart at once (`bonds_broken` = all bonds). That is the exact answer
//! for an ideal uniform strip; a real one fails at its weakest bond.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::contact::store::pair_key;
use crate::engine::EngineKind;
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::lab::bag::{add_chain, paper_bond, BagSpacing, ChainSpec};
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::math::vec2;
use crate::model::{BondParams, ContactParams, Fixity, Group, GroupId, Model, PairTable};
use crate::output::{ensure_dir, fit_line, write_json, Progress};
use crate::paper;
use crate::plot::LinePlot;

/// The group of the strip's disks.
const BAG: GroupId = GroupId(0);

/// The stiffness (and the linearity R²) is fitted to the curve below this fraction of the
/// strength, before the first break.
pub const FIT_FRACTION_OF_STRENGTH: f64 = 0.9;
/// A strip that broke below this fraction of the bonds' strength broke prematurely.
pub const PREMATURE_FRACTION_OF_STRENGTH: f64 = 0.99;
/// Size of `tensile.png` (pixels).
const FIGURE_SIZE: (u32, u32) = (800, 600);

/// What tensile test to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileConfig {
    /// Initial distance between the centres of the two pulled end disks (m).
    pub length: f64,
    /// Radius of the bag disks (m).
    pub disk_radius: f64,
    /// Spacing rule of the strip.
    pub spacing: BagSpacing,
    /// Bond parameters.
    pub bond: BondParams,
    /// Speed of each pulled end (m/s); the ends move apart at twice this.
    pub pull_speed: f64,
    /// A point of the curve is recorded every this much strain.
    pub record_strain_interval: f64,
    /// How much further to pull after the first break, to show the drop (strain).
    pub post_break_strain: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Which engine runs it.
    pub engine: EngineKind,
}

impl TensileConfig {
    /// The paper's strip: 0.2 mm disks at spacing = radius, bonds 1e7 N/m/m and 400 N/m,
    /// 20 mm long (201 disks; the paper does not give the length), pulled at 2.5 mm/s per
    /// end: the elastic wave crosses the strip about 7700 times per unit strain.
    pub fn paper() -> Self {
        TensileConfig {
            length: 0.02,
            disk_radius: 0.5 * paper::BAG_DIAMETER,
            spacing: BagSpacing::Overlapping,
            bond: paper_bond(),
            pull_speed: 2.5e-3,
            record_strain_interval: 0.002,
            post_break_strain: 0.01,
            local_damping: paper::LOCAL_DAMPING,
            engine: EngineKind::Reference,
        }
    }

    /// A short strip (4 mm, 41 disks) pulled at 10 mm/s per end, for tests: still about
    /// 1900 wave crossings per unit strain.
    pub fn quick() -> Self {
        TensileConfig { length: 0.004, pull_speed: 1e-2, record_strain_interval: 0.004, ..Self::paper() }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("tensile.length", self.length)?;
        check_positive("tensile.disk_radius", self.disk_radius)?;
        check_positive("tensile.pull_speed", self.pull_speed)?;
        check_positive("tensile.record_strain_interval", self.record_strain_interval)?;
        check_non_negative("tensile.post_break_strain", self.post_break_strain)?;
        self.bond.validate("tensile.bond")?;
        if self.length < 2.0 * self.spacing.distance(self.disk_radius) {
            return Err(Error::invalid("tensile.length", self.length, "at least two disk spacings"));
        }
        Ok(())
    }
}

/// One recorded point of the tensile curve.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensilePoint {
    /// Step since the pull started.
    #[serde(default)]
    pub step: u64,
    /// Time since the pull started (s).
    #[serde(default)]
    pub time_s: f64,
    /// Elongation over the initial length between the pulled disks.
    pub strain: f64,
    /// Tension from the reactions on the pulled end disks (N/m).
    pub tension: f64,
    /// Mean tension of the intact bonds (N/m), as a check of the reaction.
    pub bond_tension: f64,
}

/// What the tensile test measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileResult {
    /// The engine that ran it.
    pub engine: EngineKind,
    /// The configuration.
    pub config: TensileConfig,
    /// The T-strain curve, up to a little after the break.
    pub curve: Vec<TensilePoint>,
    /// Number of disks in the strip.
    pub disks: usize,
    /// Actual centre spacing (m).
    pub spacing: f64,
    /// Initial distance between the pulled disks (m).
    pub initial_length: f64,
    /// Slope of a line fitted to T vs strain below 90 % of the strength (N/m).
    pub stiffness: f64,
    /// Intercept of that line (N/m); ideally zero.
    pub stiffness_intercept: f64,
    /// R² of that line.
    pub linearity_r2: f64,
    /// The closed-form stiffness `kn x spacing` (N/m).
    pub analytic_stiffness: f64,
    /// Largest tension before the first bond broke (N/m).
    pub strength: f64,
    /// Strain when the first bond broke.
    pub strain_at_break: f64,
    /// Normal force the first broken bond would have carried (N/m, tension positive).
    pub first_break_tension: f64,
    /// Bonds broken by the end of the run.
    pub bonds_broken: usize,
    /// True if the strip broke before its tension reached 99 % of the bond strength.
    pub premature_break: bool,
    /// Largest |reaction - bond tension| / strength over the loading (the two measures
    /// of T agree when the pull is quasi-static).
    pub max_reaction_bond_mismatch: f64,
    /// Speed of an elastic wave along the strip, `spacing sqrt(kn / m)` (m/s).
    pub wave_speed: f64,
    /// How many times that wave crosses the strip per unit strain, `c / (2 v)`.
    pub wave_crossings_per_unit_strain: f64,
    /// Time step (s).
    pub dt: f64,
    /// Steps run.
    pub steps: u64,
    /// Simulated time (s).
    pub simulated_time: f64,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
}

/// Builds the strip model: one bag group, the chain along the x axis, the end disks
/// prescribed at `-v` and `+v` and the others given the linear velocity profile of a
/// uniform stretch, so the pull starts in its steady state and sends no wave down the strip.
pub fn tensile_model(cfg: &TensileConfig) -> Result<(Model, crate::lab::bag::Chain)> {
    cfg.validate()?;
    let mut pairs = PairTable::new(1);
    pairs.set(BAG, BAG, ContactParams::linear(paper::BAG_KN, paper::BAG_KN / paper::KN_OVER_KS, paper::BAG_MU));
    let mut m = Model::new(vec![Group { name: "bag".into(), density: paper::DENSITY }], pairs);
    m.settings.local_damping = cfg.local_damping;
    let spec = ChainSpec {
        points: vec![vec2(0.0, 0.0), vec2(cfg.length, 0.0)],
        closed: false,
        disk_radius: cfg.disk_radius,
        spacing: cfg.spacing,
        bond: cfg.bond,
        group: BAG,
    };
    let chain = add_chain(&mut m, &spec)?;
    let (first, last) = (chain.first, chain.first + chain.count - 1);
    for i in chain.disks() {
        let u = (m.particles.pos[i].x - m.particles.pos[first].x) / chain.length;
        m.particles.vel[i] = vec2(cfg.pull_speed * (2.0 * u - 1.0), 0.0);
    }
    m.particles.fixity[first] = Fixity::FIXED;
    m.particles.fixity[last] = Fixity::FIXED;
    m.particles.vel[first] = vec2(-cfg.pull_speed, 0.0);
    m.particles.vel[last] = vec2(cfg.pull_speed, 0.0);
    Ok((m, chain))
}

/// Runs the tensile test.
pub fn run_tensile(cfg: &TensileConfig, ctx: &RunContext) -> Result<TensileResult> {
    let start = Instant::now();
    let (model, chain) = tensile_model(cfg)?;
    let mut engine = cfg.engine.build(&model)?;
    let (left, right) = (chain.first, chain.first + chain.count - 1);
    let l0 = chain.length;
    let dt = engine.world().dt();
    let mass = engine.world().particles.mass[left];
    let wave_speed = chain.spacing * (cfg.bond.kn / mass).sqrt();
    let crossings = wave_speed / (2.0 * cfg.pull_speed);
    // The end bonds, to compare the reaction with the force in the bond it comes from.
    let bond_index = |a: usize, b: usize| {
        let w = engine.world();
        (0..w.bonds.len()).find(|&k| pair_key(w.bonds.i[k] as usize, w.bonds.j[k] as usize) == pair_key(a, b))
    };
    let (left_bond, right_bond) = (bond_index(left, left + 1), bond_index(right - 1, right));
    let expected_break = cfg.bond.tensile_strength / chain.analytic_stiffness(&cfg.bond);
    let max_steps = (3.0 * expected_break * l0 / (2.0 * cfg.pull_speed) / dt).ceil() as u64 + 10;
    let mut progress = Progress::new(format!("tensile {}", cfg.engine.name()), ctx.quiet);

    let mut curve = Vec::new();
    let (mut strength, mut strain_at_break, mut first_break_tension) = (0.0f64, None::<f64>, 0.0);
    let (mut mismatch, mut next_record) = (0.0f64, 0.0f64);
    let mut last_intact: Option<TensilePoint> = None;
    let mut steps = 0u64;
    loop {
        // The forces of a step come from the positions at its start: pair them with that
        // strain.
        let strain = {
            let p = &engine.world().particles;
            (p.pos[right].x - p.pos[left].x) / l0 - 1.0
        };
        engine.step()?;
        steps += 1;
        let w = engine.world();
        // The reaction on the clamped end disks (not damped: their motion is prescribed).
        let t_left = w.force[left].x;
        let t_right = -w.force[right].x;
        let tension = 0.5 * (t_left + t_right);
        let broken = !w.bonds.breaks.is_empty();
        let intact = w.bonds.len() - w.bonds.breaks.len();
        let bond_tension = (0..w.bonds.len()).map(|b| w.bonds.tension(b)).sum::<f64>() / intact.max(1) as f64;
        let point = TensilePoint { step: steps, time_s: steps as f64 * dt, strain, tension, bond_tension };
        if !broken {
            strength = strength.max(tension);
            let ends: Vec<f64> = [left_bond, right_bond].iter().flatten().map(|&b| w.bonds.tension(b)).collect();
            let end_bonds = ends.iter().sum::<f64>() / ends.len().max(1) as f64;
            mismatch = mismatch.max((tension - end_bonds).abs() / cfg.bond.tensile_strength);
        } else if strain_at_break.is_none() {
            strain_at_break = Some(strain);
            first_break_tension = -w.bonds.breaks[0].normal_force;
            // Keep the last intact state, the top of the curve, as well as the break.
            curve.extend(last_intact.take());
            curve.push(point);
        }
        if strain >= next_record {
            curve.push(point);
            ctx.observers.observe(&Frame {
                test: "bag_tensile",
                case: "strip",
                world: w,
                strain,
                sigma1_kpa: 0.0,
                sigma2_kpa: 0.0,
            })?;
            next_record = strain + cfg.record_strain_interval;
        } else if !broken {
            last_intact = Some(point);
        }
        progress.update(strain / expected_break, || format!("strain {strain:.4}, T = {tension:.2} N/m"));
        if let Some(sb) = strain_at_break {
            if strain >= sb + cfg.post_break_strain {
                break;
            }
        }
        if steps >= max_steps {
            return Err(Error::NotReached {
                what: "a bond break in the tensile test".into(),
                detail: format!(
                    "no bond broke by strain {strain:.4} (expected near {expected_break:.4}); T = {tension:.3} N/m"
                ),
                setting: None,
            });
        }
    }
    let w = engine.world();
    let strain_at_break = strain_at_break.unwrap_or(f64::NAN);
    let fit_pts: Vec<(f64, f64)> = curve
        .iter()
        .filter(|q| q.strain < strain_at_break && q.tension <= FIT_FRACTION_OF_STRENGTH * strength)
        .map(|q| (q.strain, q.tension))
        .collect();
    let (intercept, stiffness, r2) = fit_line(&fit_pts);
    Ok(TensileResult {
        engine: cfg.engine,
        config: cfg.clone(),
        curve,
        disks: chain.count,
        spacing: chain.spacing,
        initial_length: l0,
        stiffness,
        stiffness_intercept: intercept,
        linearity_r2: r2,
        analytic_stiffness: chain.analytic_stiffness(&cfg.bond),
        strength,
        strain_at_break,
        first_break_tension,
        bonds_broken: w.bonds.breaks.len(),
        premature_break: strength < PREMATURE_FRACTION_OF_STRENGTH * cfg.bond.tensile_strength,
        max_reaction_bond_mismatch: mismatch,
        wave_speed,
        wave_crossings_per_unit_strain: crossings,
        dt,
        steps,
        simulated_time: w.time,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// The summary written as `summary.json` (fields in the order the file has them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileSummary {
    /// The closed-form stiffness `kn x spacing` (N/m).
    pub analytic_stiffness_n_per_m: f64,
    /// The bonds' tensile strength (N/m).
    pub bond_tensile_strength_n_per_m: f64,
    /// Bonds broken by the end of the run.
    pub bonds_broken: usize,
    /// Disks in the strip.
    pub disks: usize,
    /// Time step (s).
    pub dt_s: f64,
    /// Engine name.
    pub engine: String,
    /// Normal force the first broken bond would have carried (N/m).
    pub first_break_tension_n_per_m: f64,
    /// Initial distance between the pulled disks (m).
    pub initial_length_m: f64,
    /// R² of the T-strain line.
    pub linearity_r2: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Largest reaction - bond tension mismatch over the loading, over the strength.
    pub max_reaction_bond_mismatch_fraction_of_strength: f64,
    /// True if the strip broke below 99 % of the bond strength.
    pub premature_break: bool,
    /// Speed of each pulled end (m/s).
    pub pull_speed_per_end_m_per_s: f64,
    /// Simulated time (s).
    pub simulated_time_s: f64,
    /// Centre spacing (m).
    pub spacing_m: f64,
    /// Steps run.
    pub steps: u64,
    /// Intercept of that line (N/m).
    pub stiffness_intercept_n_per_m: f64,
    /// Slope of the fitted T-strain line (N/m).
    pub stiffness_n_per_m: f64,
    /// (fitted - closed form) / closed form.
    pub stiffness_relative_error: f64,
    /// Strain when the first bond broke.
    pub strain_at_break: f64,
    /// Largest tension before the first bond broke (N/m).
    pub strength_n_per_m: f64,
    /// The units of the forces.
    pub units: String,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
    /// Crossings of that wave per unit strain.
    pub wave_crossings_per_unit_strain: f64,
    /// Speed of an elastic wave along the strip (m/s).
    pub wave_speed_m_per_s: f64,
}
impl TensileResult {
    /// The summary of this result.
    pub fn summary(&self) -> TensileSummary {
        let strength = self.config.bond.tensile_strength;
        TensileSummary {
            engine: self.engine.name().into(),
            stiffness_n_per_m: self.stiffness,
            stiffness_intercept_n_per_m: self.stiffness_intercept,
            analytic_stiffness_n_per_m: self.analytic_stiffness,
            stiffness_relative_error: (self.stiffness - self.analytic_stiffness) / self.analytic_stiffness,
            strength_n_per_m: self.strength,
            bond_tensile_strength_n_per_m: strength,
            strain_at_break: self.strain_at_break,
            first_break_tension_n_per_m: self.first_break_tension,
            linearity_r2: self.linearity_r2,
            bonds_broken: self.bonds_broken,
            premature_break: self.premature_break,
            max_reaction_bond_mismatch_fraction_of_strength: self.max_reaction_bond_mismatch,
            disks: self.disks,
            spacing_m: self.spacing,
            initial_length_m: self.initial_length,
            pull_speed_per_end_m_per_s: self.config.pull_speed,
            wave_speed_m_per_s: self.wave_speed,
            wave_crossings_per_unit_strain: self.wave_crossings_per_unit_strain,
            local_damping: self.config.local_damping,
            dt_s: self.dt,
            steps: self.steps,
            simulated_time_s: self.simulated_time,
            wall_seconds: self.wall_seconds,
            units: "forces per metre of thickness (N/m)".into(),
        }
    }
}

/// The bag tensile test as a [`LabTest`](crate::lab::LabTest).
pub struct BagTensile;

impl crate::lab::LabTest for BagTensile {
    const KIND: crate::lab::TestKind = crate::lab::TestKind::BagTensile;
    const CHECKPOINTED: bool = false;
    const HEADLINE: &'static [&'static str] =
        &["strength_n_per_m", "stiffness_n_per_m", "strain_at_break", "bonds_broken"];
    type Config = TensileConfig;
    type Summary = TensileSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> TensileConfig {
        let mut c = match preset {
            crate::lab::Preset::Paper => TensileConfig::paper(),
            crate::lab::Preset::Quick => TensileConfig::quick(),
        };
        c.engine = engine;
        c
    }

    /// The strip, pulled to the break its stiffness and strength predict, and on to
    /// `post_break_strain`.
    fn plan(cfg: &TensileConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        cfg.validate()?;
        let (model, chain) = tensile_model(cfg)?;
        let dt = crate::dynamics::World::new(&model)?.dt();
        let expected_break = cfg.bond.tensile_strength / chain.analytic_stiffness(&cfg.bond);
        let steps_to = |strain: f64| (strain * chain.length / (2.0 * cfg.pull_speed) / dt).ceil() as u64;
        Ok(vec![crate::lab::plan::CasePlan {
            label: "bag tensile strip".into(),
            model,
            steps: steps_to(expected_break + cfg.post_break_strain),
            max_steps: steps_to(3.0 * expected_break) + 10,
            steps_note: format!(
                "to the break at strain {expected_break:.3} (strength over stiffness), then {} more",
                cfg.post_break_strain
            ),
            speeds: vec![crate::lab::plan::WallSpeed {
                field: "tensile.pull_speed",
                value: cfg.pull_speed,
                speed: cfg.pull_speed,
            }],
        }])
    }

    fn run(cfg: &TensileConfig, ctx: &RunContext, dir: &Path) -> Result<TensileSummary> {
        let r = run_tensile(cfg, ctx)?;
        write_tensile_outputs(&r, dir)?;
        Ok(r.summary())
    }
}

/// One row of `tensile.csv`.
#[derive(Copy, Clone, Debug, Default, Serialize)]
struct TensileRow {
    step: u64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    time_s: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    strain: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    tension_n_per_m: f64,
    #[serde(serialize_with = "crate::output::exponent_form")]
    mean_bond_tension_n_per_m: f64,
}

/// Writes `tensile.csv`, `tensile.png` (T vs strain with the strength dashed, like the
/// paper's Fig. 4) and `summary.json` into `dir`.
pub fn write_tensile_outputs(r: &TensileResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    let mut csv = crate::output::CsvLog::for_rows::<TensileRow>(dir.join("tensile.csv"))?;
    for q in &r.curve {
        csv.serialize(&TensileRow {
            step: q.step,
            time_s: q.time_s,
            strain: q.strain,
            tension_n_per_m: q.tension,
            mean_bond_tension_n_per_m: q.bond_tension,
        })?;
    }
    let xmax = r.curve.iter().map(|q| q.strain).fold(0.0, f64::max);
    let strength = r.config.bond.tensile_strength;
    let png = dir.join("tensile.png");
    LinePlot::new(format!("Bag tensile test ({} engine)", r.engine.name()), "strain (-)", "tension T (N/m)")
        .line("DEM strip", r.curve.iter().map(|q| (q.strain, q.tension)))
        .dashed(format!("tensile strength {strength} N/m"), [(0.0, strength), (xmax, strength)])
        .y_range(0.0, 1.15 * strength)
        .legend(crate::plot::LegendPosition::UpperLeft)
        .save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1)
        .map_err(|e| Error::io(&png, e))?;
    write_json(dir.join("summary.json"), &r.summary())
}
