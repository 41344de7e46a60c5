//! Running the soilbag test (docs/MODEL.md §4.4): each confining pressure compressed by the
//! driver ([`super::compression`]) and its curve measured, the pressures side by side, and
//! the unbagged contrast beside the bagged specimen.

use std::path::Path;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

use super::build::SoilbagModel;
use super::compression::{window_mean, BagCompression, BagState};
use super::figures::{write_contrast_outputs, write_soilbag_outputs};
use super::records::{SoilbagCurve, SoilbagRecord, SoilbagResult};
use super::SoilbagConfig;
use crate::error::{Error, Result};
use crate::lab::compression::{compress, consolidated, plan_compression, Consolidated, Drive};
use crate::lab::context::RunContext;
use crate::lab::observe::{Frame, Observer};
use crate::lab::plan::CasePlan;
use crate::output::ensure_dir;

/// The unbagged contrast is compressed to this axial strain.
pub const CONTRAST_STRAIN: f64 = 0.15;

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
        label: progress_label(cfg, confining_kpa),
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

/// The label of the progress lines of `cfg`'s compression at `confining_kpa`.
fn progress_label(cfg: &SoilbagConfig, confining_kpa: f64) -> String {
    format!("{} soilbag {confining_kpa} kPa{}", cfg.engine.name(), if cfg.with_bag { "" } else { " (no bag)" })
}

/// What each pressure of `cfg` will do, before it runs (see [`crate::lab::plan`]).
pub fn plan_soilbag(cfg: &SoilbagConfig) -> Result<Vec<CasePlan>> {
    cfg.validate()?;
    let what = if cfg.with_bag { "soilbag" } else { "soilbag without its bag" };
    cfg.confining_kpa
        .iter()
        .map(|&p| {
            let test = BagCompression { cfg, sigma2: p * 1e3 };
            plan_compression(&test, &cfg.loading, format!("{what} {p} kPa"), progress_label(cfg, p))
        })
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
/// bagged outputs into `dir`, the unbagged into `dir/no_bag` but for their curves, logged as
/// `nobag_*.csv` in `dir` while they run (each file once). With `ctx.parallel` the contrast runs beside the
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
    // The contrast first: the bagged run's Fig. 9 draws its peaks.
    write_contrast_outputs(&nobag, &dir.join("no_bag"))?;
    write_soilbag_outputs(&bagged, dir, extra_phi, Some(&nobag))?;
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
