//! Running the soil biaxial test: consolidation and compression at each confining
//! pressure, the records of each curve, and the s-t fit of their strengths.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::figures::BiaxialRow;
use super::BiaxialConfig;
use crate::dynamics::{EnergyColumns, World};
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::compression::{self, compress, CompressionTest, Consolidated, Drive, Point, Schedule};
use crate::lab::context::RunContext;
use crate::lab::specimen::{grading_curve, pack, FractalGrading, Specimen};
use crate::model::BoxWalls;
use crate::output::{ensure_dir, fit_through_origin};

/// One recorded point of a compression, averaged over the steps since the previous one.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialRecord {
    /// Compression step (0 at the consolidated state).
    #[serde(default)]
    pub step: u64,
    /// Time since the start of compression (s).
    #[serde(default)]
    pub time_s: f64,
    /// Axial strain (compression positive).
    pub axial_strain: f64,
    /// Volumetric (area) strain, compression positive: dilation is negative.
    pub volumetric_strain: f64,
    /// Major principal stress, the mean of top and bottom walls (kPa).
    pub sigma1_kpa: f64,
    /// Minor principal stress, the mean of the side walls (kPa).
    pub sigma2_kpa: f64,
    /// The energy budget since the start of compression.
    #[serde(default)]
    pub energy: EnergyColumns,
}

impl BiaxialRecord {
    /// `t = (sigma1 - sigma2) / 2` (kPa).
    pub fn deviator_kpa(&self) -> f64 {
        0.5 * (self.sigma1_kpa - self.sigma2_kpa)
    }

    /// `s = (sigma1 + sigma2) / 2` (kPa).
    pub fn mean_kpa(&self) -> f64 {
        0.5 * (self.sigma1_kpa + self.sigma2_kpa)
    }
}

/// The compression at one confining pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialCurve {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// The curve.
    pub records: Vec<BiaxialRecord>,
    /// Peak of `t` (kPa).
    pub peak_deviator_kpa: f64,
    /// Residual `t`: its mean over the last `residual_window` of strain (kPa).
    pub final_deviator_kpa: f64,
    /// `s` at the residual state (kPa).
    pub final_mean_kpa: f64,
    /// Porosity after consolidation.
    pub consolidated_porosity: f64,
    /// Largest relative deviation of the side stress from the target during compression.
    pub side_stress_error: f64,
    /// Inertial number `rate d_mean sqrt(rho / sigma2)` of the compression.
    pub inertial_number: f64,
    /// Steps of consolidation.
    pub consolidation_steps: u64,
    /// Steps of compression.
    pub compression_steps: u64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

/// The result of a soil biaxial campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialResult {
    /// Engine used.
    pub engine: EngineKind,
    /// Preset name.
    pub preset: String,
    /// Number of disks.
    pub n_particles: usize,
    /// Porosity of the packed specimen.
    pub porosity: f64,
    /// Mean contact overlap over mean radius after packing.
    pub packing_overlap_ratio: f64,
    /// Time step (s).
    pub dt: f64,
    /// The curves, one per pressure.
    pub curves: Vec<BiaxialCurve>,
    /// Slope of the line through the origin fitted to the (s, t) strength points.
    pub sin_phi: f64,
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// Centred R² of that fit.
    pub fit_r2: f64,
    /// Grading of the specimen: diameter (m), fraction larger by number, the law's fraction.
    pub grading: Vec<(f64, f64, f64)>,
    /// Wall-clock time of the whole campaign in this run (s); a run resumed from a checkpoint
    /// counts from the resume.
    pub wall_seconds: f64,
}

/// The soil test's own driver state: what the consolidation left.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct SoilState {
    w0: f64,
    consolidated_porosity: f64,
    consolidation_steps: u64,
}

/// The compression of a packed specimen at one pressure, as the driver runs it.
struct SoilCompression<'a> {
    cfg: &'a BiaxialConfig,
    specimen: &'a Specimen,
    sigma_c: f64,
}

impl CompressionTest for SoilCompression<'_> {
    type Built = ();
    type State = SoilState;
    type Record = BiaxialRecord;
    type Row = BiaxialRow;

    fn build(&self) -> Result<compression::Specimen<()>> {
        let mut model = self.specimen.model.clone();
        model.settings.local_damping = self.cfg.loading.consolidation_damping();
        let d = self.cfg.contact_damping;
        if d > 0.0 {
            let soil = crate::lab::specimen::SOIL;
            let mut c = *model.pairs.get(soil, soil);
            (c.normal_damping, c.shear_damping) = (d, d);
            model.pairs.set(soil, soil, c);
        }
        Ok(compression::Specimen {
            model,
            walls: self.specimen.walls,
            servo: self.cfg.loading.servo(self.sigma_c),
            target: self.sigma_c,
            built: (),
        })
    }

    fn start(
        &self,
        _: (),
        w: &World,
        walls: BoxWalls,
        at: &Point,
        consolidation_steps: u64,
    ) -> (SoilState, BiaxialRecord) {
        let (h0, w0) = (at.h0, w.wall_span(walls.top));
        let consolidated_porosity = 1.0 - w.particles.area() / (h0 * w0);
        // The consolidated state starts the curve.
        let start = BiaxialRecord {
            step: 0,
            time_s: 0.0,
            axial_strain: 0.0,
            volumetric_strain: 0.0,
            sigma1_kpa: at.sigma1 / 1e3,
            sigma2_kpa: at.sigma2 / 1e3,
            energy: EnergyColumns::default(),
        };
        (SoilState { w0, consolidated_porosity, consolidation_steps }, start)
    }

    fn schedule(&self, h0: f64, v: f64, dt: f64) -> Schedule {
        let record_steps = ((self.cfg.loading.record_strain * h0 / (2.0 * v * dt)).round() as u64).max(1);
        // A whole number of records, so the last one averages as many steps as the others.
        let max_steps =
            (self.cfg.final_strain * h0 / (2.0 * v * dt) / record_steps as f64).ceil() as u64 * record_steps;
        Schedule { record_steps, max_steps }
    }

    fn record(&self, st: &SoilState, w: &World, walls: BoxWalls, at: &Point) -> BiaxialRecord {
        let (h, width) = (w.wall_span(walls.left), w.wall_span(walls.top));
        BiaxialRecord {
            step: at.step,
            time_s: at.step as f64 * w.dt(),
            axial_strain: at.strain,
            volumetric_strain: 1.0 - (h * width) / (at.h0 * st.w0),
            sigma1_kpa: at.sigma1 / 1e3,
            sigma2_kpa: at.sigma2 / 1e3,
            energy: (&at.energy).into(),
        }
    }

    fn row(&self, r: &BiaxialRecord) -> BiaxialRow {
        r.into()
    }

    fn stresses_kpa(&self, r: &BiaxialRecord) -> (f64, f64) {
        (r.sigma1_kpa, r.sigma2_kpa)
    }

    fn status(&self, r: &BiaxialRecord, _strain: f64) -> String {
        format!("strain {:.3}, t = {:.1} kPa", r.axial_strain, r.deviator_kpa())
    }
}

/// Runs one pressure on a packed specimen; with checkpoints in `ctx`, it starts from the
/// last checkpoint of this pressure if there is one.
pub fn run_pressure(
    cfg: &BiaxialConfig,
    ctx: &RunContext,
    specimen: &Specimen,
    confining_kpa: f64,
    log: Option<&Path>,
) -> Result<BiaxialCurve> {
    let clock = std::time::Instant::now();
    let sigma_c = confining_kpa * 1e3;
    let drive = Drive {
        test: "soil_biaxial",
        case: format!("{confining_kpa}kpa"),
        label: format!("{} biaxial {confining_kpa} kPa", cfg.engine.name()),
        engine: cfg.engine,
        loading: &cfg.loading,
        log,
        ctx,
    };
    let done = compress(&SoilCompression { cfg, specimen, sigma_c }, &drive)?;
    let SoilState { consolidated_porosity, consolidation_steps, .. } = done.state;
    let records = done.records;
    let side_error =
        records[1..].iter().fold(0.0, |m: f64, r| m.max((r.sigma2_kpa - confining_kpa).abs() / confining_kpa));
    let peak = records.iter().map(|r| r.deviator_kpa()).fold(f64::MIN, f64::max);
    let last = records.last().map(|r| r.axial_strain).unwrap_or(0.0);
    let tail: Vec<&BiaxialRecord> = records.iter().filter(|r| r.axial_strain >= last - cfg.residual_window).collect();
    let final_deviator = tail.iter().map(|r| r.deviator_kpa()).sum::<f64>() / tail.len() as f64;
    let final_mean = tail.iter().map(|r| r.mean_kpa()).sum::<f64>() / tail.len() as f64;
    let p = &done.engine.world().particles;
    let d_mean = 2.0 * p.radius.iter().sum::<f64>() / p.len() as f64;
    let inertial_number = cfg.loading.strain_rate * d_mean * (cfg.specimen.density / sigma_c).sqrt();
    Ok(BiaxialCurve {
        confining_kpa,
        records,
        peak_deviator_kpa: peak,
        final_deviator_kpa: final_deviator,
        final_mean_kpa: final_mean,
        consolidated_porosity,
        side_stress_error: side_error,
        inertial_number,
        consolidation_steps,
        compression_steps: done.schedule.max_steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
}

/// The packed `specimen` consolidated to `confining_kpa` on `cfg.engine`, its platens set
/// moving: where the compression at that pressure starts (the LAMMPS export starts there).
pub fn consolidated_specimen(
    cfg: &BiaxialConfig,
    specimen: &Specimen,
    confining_kpa: f64,
    quiet: bool,
) -> Result<Consolidated<()>> {
    let test = SoilCompression { cfg, specimen, sigma_c: confining_kpa * 1e3 };
    let mut progress = crate::output::Progress::new(format!("soil biaxial {confining_kpa} kPa"), quiet);
    compression::consolidated(&test, cfg.engine, &cfg.loading, &mut progress)
}

/// What each pressure of `cfg` will do, before it runs (see [`crate::lab::plan`]); packs
/// the specimen.
pub fn plan_biaxial(cfg: &BiaxialConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
    cfg.validate()?;
    let specimen = pack(&cfg.specimen)?;
    cfg.confining_kpa
        .iter()
        .map(|&p| {
            let test = SoilCompression { cfg, specimen: &specimen, sigma_c: p * 1e3 };
            compression::plan_compression(&test, &cfg.loading, format!("soil biaxial {p} kPa"))
        })
        .collect()
}

/// Runs `f` on every item, in parallel threads when asked; results keep the input order.
pub fn map_maybe_parallel<T: Sync, R: Send>(items: &[T], parallel: bool, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    if !parallel || items.len() < 2 {
        return items.iter().map(&f).collect();
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = items.iter().map(|it| s.spawn(|| f(it))).collect();
        handles.into_iter().map(|h| h.join().expect("a worker thread panicked")).collect()
    })
}

/// Packs the specimen and runs every pressure; with `out_dir`, each curve is written to
/// `biaxial_<p>kpa.csv` there as it is computed.
pub fn run_biaxial(cfg: &BiaxialConfig, ctx: &RunContext, out_dir: Option<&Path>) -> Result<BiaxialResult> {
    cfg.validate()?;
    let clock = std::time::Instant::now();
    let specimen: Specimen = pack(&cfg.specimen)?;
    let dir: Option<PathBuf> = out_dir.map(ensure_dir).transpose()?;
    if let Some(d) = &dir {
        // The specimen as packed, for another tool or another run's specimen.packing.
        crate::packing::write_packing(d.join("packing.csv"), &specimen.model)?;
    }
    let logs: Vec<Option<PathBuf>> =
        cfg.confining_kpa.iter().map(|p| dir.as_ref().map(|d| d.join(format!("biaxial_{p}kpa.csv")))).collect();
    let jobs: Vec<(f64, Option<PathBuf>)> = cfg.confining_kpa.iter().cloned().zip(logs).collect();
    let curves =
        map_maybe_parallel(&jobs, ctx.parallel, |(p, log)| run_pressure(cfg, ctx, &specimen, *p, log.as_deref()));
    let curves: Vec<BiaxialCurve> = curves.into_iter().collect::<Result<_>>()?;
    let points: Vec<(f64, f64)> = curves.iter().map(|c| (c.final_mean_kpa, c.final_deviator_kpa)).collect();
    let (sin_phi, fit_r2) = fit_through_origin(&points);
    // The step the engines will choose, without building an engine to find out.
    let dt = crate::dynamics::World::new(&specimen.model)?.dt();
    let grading: &FractalGrading = &cfg.specimen.grading;
    Ok(BiaxialResult {
        engine: cfg.engine,
        preset: cfg.preset.clone(),
        n_particles: specimen.model.particles.len(),
        porosity: specimen.porosity,
        packing_overlap_ratio: specimen.mean_overlap_ratio,
        dt,
        curves,
        sin_phi,
        phi_deg: sin_phi.asin().to_degrees(),
        fit_r2,
        grading: grading_curve(&specimen.diameters, grading, 25)
            .iter()
            .map(|g| (g.diameter, g.fraction_larger, g.law))
            .collect(),
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
}
