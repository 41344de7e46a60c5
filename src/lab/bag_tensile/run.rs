//! The pull of the strip and what it records.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{tensile_model, TensileConfig, FIT_FRACTION_OF_STRENGTH, PREMATURE_FRACTION_OF_STRENGTH};
use crate::contact::store::pair_key;
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::fit::fit_line;
use crate::lab::context::RunContext;
use crate::lab::observe::Frame;
use crate::output::{Phase, Progress};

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
    progress.phase(Phase::Pulling);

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
