//! Running the soil biaxial test: consolidation and compression at each confining
//! pressure, the records of each curve, and the s-t fit of their strengths.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::result::{window_means, BiaxialCurve, BiaxialRecord, BiaxialResult, BiaxialRow};
use super::BiaxialConfig;
use crate::dynamics::{EnergyColumns, World};
use crate::error::Result;
use crate::fit::fit_through_origin;
use crate::lab::compression::{self, compress, CompressionTest, Consolidated, Drive, Point, Schedule};
use crate::lab::context::RunContext;
use crate::lab::specimen::{grading_curve, pack, FractalGrading, Specimen};
use crate::model::BoxWalls;
use crate::output::ensure_dir;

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
        self.cfg.damp_grain_pairs(&mut model.pairs);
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
    // The last record is in its own window, so there is always one.
    let (final_deviator, final_mean) =
        window_means(&records, last - cfg.residual_window, last).unwrap_or((f64::NAN, f64::NAN));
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
            let progress = format!("{} biaxial {p} kPa", cfg.engine.name());
            compression::plan_compression(&test, &cfg.loading, format!("soil biaxial {p} kPa"), progress)
        })
        .collect()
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
    let curves = crate::lab::jobs::map(ctx.case_threads(), &jobs, |(p, log)| {
        run_pressure(cfg, ctx, &specimen, *p, log.as_deref())
    });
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
        phi_windows: cfg.phi_windows.clone(),
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
}
