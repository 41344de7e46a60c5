//! The soil biaxial test (docs/MODEL.md §4.1, paper §2.1, Figs. 1-3): isotropic
//! consolidation to the confining pressure by servo-controlled walls, then compression at a
//! constant axial strain rate with the side walls held at the confining pressure; the s-t
//! fit of the strengths at several pressures gives the friction angle.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::compression::{self, compress, CompressionTest, Drive, Point, Schedule};
use super::specimen::{grading_curve, pack, FractalGrading, Specimen, SpecimenConfig};
use crate::dynamics::World;
use crate::engine::EngineKind;
use crate::error::{check_positive, Error, Result};
use crate::lab::context::RunContext;
use crate::model::{BoxWalls, Servo, WallControl};
use crate::output::{ensure_dir, fit_through_origin, write_csv, write_json, write_rows};
use crate::paper;
use crate::plot::{LegendPosition, LinePlot};

/// Size of the test's figures (pixels).
const FIGURE_SIZE: (u32, u32) = (900, 650);

/// How to load a specimen in the biaxial apparatus (shared by the soil and soilbag tests).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Loading {
    /// Axial strain rate of the compression (1/s); each platen moves at `rate H0 / 2`.
    pub strain_rate: f64,
    /// Servo gain factor `alpha_s` (0 < alpha <= 1).
    pub servo_alpha: f64,
    /// Largest servo wall speed (m/s).
    pub servo_max_speed: f64,
    /// Integral time of the servo (s), which removes a proportional servo's lag behind a
    /// wall that must keep moving; `None`: proportional only, as in PFC.
    #[serde(default)]
    pub servo_integral_time: Option<f64>,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Consolidation ends when every wall stress is within this fraction of the target.
    pub consolidation_tolerance: f64,
    /// Consolidation fails after this many steps.
    pub max_consolidation_steps: u64,
    /// A record (averaged over the steps since the last one) every this much axial strain.
    pub record_strain: f64,
}

impl Loading {
    /// The settings of this project's biaxial runs: strain rate 0.1 /s (inertial number
    /// below 1e-4, quasi-static), alpha_s = 0.9, local damping 0.7. The servo is
    /// proportional, so a side wall that must keep moving out as the specimen dilates lags
    /// behind its target by `v / G`; the rate is chosen to keep that lag under 2% at 25 kPa.
    pub fn standard() -> Self {
        Loading {
            strain_rate: 0.1,
            servo_alpha: 0.9,
            servo_max_speed: 0.05,
            servo_integral_time: None,
            local_damping: paper::LOCAL_DAMPING,
            consolidation_tolerance: 0.01,
            max_consolidation_steps: 400_000,
            record_strain: 0.0025,
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("loading.strain_rate", self.strain_rate)?;
        if !(self.servo_alpha > 0.0 && self.servo_alpha <= 1.0) {
            return Err(Error::invalid("loading.servo_alpha", self.servo_alpha, "0 < alpha <= 1"));
        }
        check_positive("loading.servo_max_speed", self.servo_max_speed)?;
        if let Some(ti) = self.servo_integral_time {
            check_positive("loading.servo_integral_time", ti)?;
        }
        if !(self.local_damping >= 0.0 && self.local_damping < 1.0) {
            return Err(Error::invalid("loading.local_damping", self.local_damping, "0 <= alpha < 1"));
        }
        check_positive("loading.consolidation_tolerance", self.consolidation_tolerance)?;
        check_positive("loading.record_strain", self.record_strain)
    }

    /// Servo control holding `target` (Pa).
    pub fn servo(&self, target: f64) -> WallControl {
        let mut s = Servo::new(target, self.servo_alpha, self.servo_max_speed);
        s.integral_time = self.servo_integral_time;
        WallControl::Servo(s)
    }
}

/// A soil biaxial campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialConfig {
    /// Name of the preset, for outputs.
    pub preset: String,
    /// The specimen.
    pub specimen: SpecimenConfig,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Compression stops at this axial strain.
    pub final_strain: f64,
    /// The residual strength is the mean deviatoric stress over this last strain range.
    pub residual_window: f64,
    /// Loading settings.
    pub loading: Loading,
    /// Engine.
    pub engine: EngineKind,
}

impl BiaxialConfig {
    /// The paper's test: 0.1 x 0.2 m specimen, porosity 0.16, 25/50/75/100 kPa, 15% strain.
    pub fn paper(engine: EngineKind) -> Self {
        BiaxialConfig {
            preset: "paper".into(),
            specimen: SpecimenConfig::paper(),
            confining_kpa: vec![25.0, 50.0, 75.0, 100.0],
            final_strain: 0.15,
            residual_window: 0.02,
            loading: Loading::standard(),
            engine,
        }
    }

    /// A small, short version for tests: 0.05 x 0.1 m, porosity 0.17 (a specimen this small
    /// has relatively more wall-side voids, and 0.16 would need large overlaps), 10% strain.
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        c.specimen.width = 0.05;
        c.specimen.height = 0.1;
        c.specimen.porosity = 0.17;
        c.final_strain = 0.10;
        c.loading.strain_rate = 0.2;
        c.loading.record_strain = 0.005;
        c
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        self.specimen.validate()?;
        self.loading.validate()?;
        if self.confining_kpa.is_empty() {
            return Err(Error::invalid("confining_kpa", "[]", "at least one pressure"));
        }
        for (k, p) in self.confining_kpa.iter().enumerate() {
            check_positive(format!("confining_kpa[{k}]"), *p)?;
        }
        if !(self.final_strain > 0.0 && self.final_strain < 0.5) {
            return Err(Error::invalid("final_strain", self.final_strain, "0 < strain < 0.5"));
        }
        if !(self.residual_window > 0.0 && self.residual_window < self.final_strain) {
            return Err(Error::invalid("residual_window", self.residual_window, "0 < window < final_strain"));
        }
        Ok(())
    }
}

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

/// One row of a soil test's CSV log: a [`BiaxialRecord`] with its deviator, every number
/// in the exponent form (`5.0e-3`) the soil test's tables have always had.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize)]
pub struct BiaxialRow {
    /// Compression step (0 at the consolidated state).
    pub step: u64,
    /// Time since the start of compression (s).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub time_s: f64,
    /// Axial strain.
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub axial_strain: f64,
    /// Volumetric strain, compression positive.
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub volumetric_strain: f64,
    /// sigma1 (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub sigma1_kpa: f64,
    /// sigma2 (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub sigma2_kpa: f64,
    /// `(sigma1 - sigma2) / 2` (kPa).
    #[serde(serialize_with = "crate::output::exponent_form")]
    pub deviator_kpa: f64,
}

impl From<&BiaxialRecord> for BiaxialRow {
    fn from(r: &BiaxialRecord) -> Self {
        BiaxialRow {
            step: r.step,
            time_s: r.time_s,
            axial_strain: r.axial_strain,
            volumetric_strain: r.volumetric_strain,
            sigma1_kpa: r.sigma1_kpa,
            sigma2_kpa: r.sigma2_kpa,
            deviator_kpa: r.deviator_kpa(),
        }
    }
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
        model.settings.local_damping = self.cfg.loading.local_damping;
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

/// The summary written as `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BiaxialSummary {
    /// Engine name.
    pub engine: String,
    /// Preset name.
    pub preset: String,
    /// Number of disks.
    pub n_particles: usize,
    /// Packed porosity.
    pub porosity: f64,
    /// Porosity after consolidation, per pressure.
    pub consolidated_porosity: Vec<f64>,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Peak `t` per pressure (kPa).
    pub peak_deviator_kpa: Vec<f64>,
    /// Residual `t` per pressure (kPa).
    pub final_deviator_kpa: Vec<f64>,
    /// Residual `s` per pressure (kPa).
    pub final_mean_kpa: Vec<f64>,
    /// Fitted `sin(phi)`.
    pub sin_phi: f64,
    /// Friction angle (degrees).
    pub phi_deg: f64,
    /// R² of the fit.
    pub fit_r2: f64,
    /// The paper's `sin(phi)`.
    pub paper_sin_phi: f64,
    /// The paper's friction angle (degrees).
    pub paper_phi_deg: f64,
    /// Inertial number per pressure.
    pub inertial_number: Vec<f64>,
    /// Largest side-stress deviation from the target per pressure.
    pub side_stress_error: Vec<f64>,
    /// Time step (s).
    pub dt: f64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

impl BiaxialResult {
    /// The summary of this result.
    pub fn summary(&self) -> BiaxialSummary {
        let c = &self.curves;
        BiaxialSummary {
            engine: self.engine.name().into(),
            preset: self.preset.clone(),
            n_particles: self.n_particles,
            porosity: self.porosity,
            consolidated_porosity: c.iter().map(|c| c.consolidated_porosity).collect(),
            confining_kpa: c.iter().map(|c| c.confining_kpa).collect(),
            peak_deviator_kpa: c.iter().map(|c| c.peak_deviator_kpa).collect(),
            final_deviator_kpa: c.iter().map(|c| c.final_deviator_kpa).collect(),
            final_mean_kpa: c.iter().map(|c| c.final_mean_kpa).collect(),
            sin_phi: self.sin_phi,
            phi_deg: self.phi_deg,
            fit_r2: self.fit_r2,
            paper_sin_phi: paper::SIN_PHI,
            paper_phi_deg: paper::PHI_DEG,
            inertial_number: c.iter().map(|c| c.inertial_number).collect(),
            side_stress_error: c.iter().map(|c| c.side_stress_error).collect(),
            dt: self.dt,
            wall_seconds: self.wall_seconds,
        }
    }
}

/// Writes `summary.json`, the curves as CSV, the grading, and the plots like the paper's
/// Figs. 1-3 into `dir`.
pub fn write_biaxial_outputs(r: &BiaxialResult, dir: &Path) -> Result<()> {
    ensure_dir(dir)?;
    write_json(dir.join("summary.json"), &r.summary())?;
    for c in &r.curves {
        let rows: Vec<BiaxialRow> = c.records.iter().map(BiaxialRow::from).collect();
        write_rows(dir.join(format!("biaxial_{}kpa.csv", c.confining_kpa)), &rows)?;
    }
    let rows: Vec<Vec<f64>> = r.grading.iter().map(|g| vec![g.0 * 1e3, g.1, g.2]).collect();
    write_csv(dir.join("grading.csv"), &["diameter_mm", "fraction_larger", "fractal_law"], &rows)?;
    let png = |p: &LinePlot, name: &str| -> Result<()> {
        let path = dir.join(name);
        p.save_png(&path, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&path, e))
    };
    let mut fig1 = LinePlot::new(
        format!("Fig. 1: deviatoric stress, soil biaxial test ({})", r.engine.name()),
        "axial strain",
        "(sigma1 - sigma2)/2 (kPa)",
    );
    for c in &r.curves {
        fig1 =
            fig1.line(format!("{} kPa", c.confining_kpa), c.records.iter().map(|x| (x.axial_strain, x.deviator_kpa())));
    }
    png(&fig1, "fig1_deviator.png")?;
    let fifty =
        r.curves.iter().min_by(|a, b| (a.confining_kpa - 50.0).abs().total_cmp(&(b.confining_kpa - 50.0).abs()));
    if let Some(c) = fifty {
        let fig2 = LinePlot::new(
            format!("Fig. 2: volumetric strain at {} kPa ({}); dilation negative", c.confining_kpa, r.engine.name()),
            "axial strain",
            "volumetric strain (compression +)",
        )
        .line(format!("{} kPa", c.confining_kpa), c.records.iter().map(|x| (x.axial_strain, x.volumetric_strain)));
        png(&fig2, "fig2_volumetric.png")?;
    }
    let smax = r.curves.iter().map(|c| c.final_mean_kpa).fold(0.0, f64::max) * 1.1;
    let fig3 = LinePlot::new(format!("Fig. 3: s-t plot ({})", r.engine.name()), "s (kPa)", "t (kPa)")
        .markers("residual strength", r.curves.iter().map(|c| (c.final_mean_kpa, c.final_deviator_kpa)))
        .line(
            format!("fit: sin phi = {:.3}, phi = {:.2} deg", r.sin_phi, r.phi_deg),
            [(0.0, 0.0), (smax, r.sin_phi * smax)],
        )
        .dashed(format!("paper: sin phi = {}", paper::SIN_PHI), [(0.0, 0.0), (smax, paper::SIN_PHI * smax)])
        .legend(LegendPosition::LowerRight);
    png(&fig3, "fig3_s_t.png")?;
    let grading = LinePlot::new("Grading of the specimen", "diameter (mm)", "fraction larger (by number)")
        .markers("specimen", r.grading.iter().map(|g| (g.0 * 1e3, g.1)))
        .line("fractal law, D = 1.3", r.grading.iter().map(|g| (g.0 * 1e3, g.2)));
    png(&grading, "grading.png")?;
    Ok(())
}

/// The soil biaxial test as a [`LabTest`](crate::lab::LabTest).
pub struct SoilBiaxial;

impl crate::lab::LabTest for SoilBiaxial {
    const KIND: crate::lab::TestKind = crate::lab::TestKind::SoilBiaxial;
    const CHECKPOINTED: bool = true;
    const HEADLINE: &'static [&'static str] =
        &["confining_kpa", "peak_deviator_kpa", "final_deviator_kpa", "phi_deg", "fit_r2"];
    type Config = BiaxialConfig;
    type Summary = BiaxialSummary;

    fn preset(preset: crate::lab::Preset, engine: EngineKind) -> BiaxialConfig {
        match preset {
            crate::lab::Preset::Paper => BiaxialConfig::paper(engine),
            crate::lab::Preset::Quick => BiaxialConfig::quick(engine),
        }
    }

    fn plan(cfg: &BiaxialConfig) -> Result<Vec<crate::lab::plan::CasePlan>> {
        plan_biaxial(cfg)
    }

    fn run(cfg: &BiaxialConfig, ctx: &RunContext, dir: &Path) -> Result<BiaxialSummary> {
        let r = run_biaxial(cfg, ctx, Some(dir))?;
        write_biaxial_outputs(&r, dir)?;
        Ok(r.summary())
    }
}
