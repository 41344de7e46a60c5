//! Biaxial compression of a soilbag (SPEC §4.4, paper §4, Figs. 8-10): a closed bag of
//! overlapping bonded disks filled with soil, between four frictionless walls; servo side
//! walls hold the confining pressure while the top and bottom walls compress the bag at a
//! constant rate until the bag breaks.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::bag::{add_chain, paper_bond, rounded_rectangle, BagSpacing, Chain, ChainSpec};
use super::soil_biaxial::{consolidate, map_maybe_parallel, Loading};
use super::specimen::{pack, SpecimenConfig};
use super::theory;
use crate::engine::{Engine, EngineKind, ReferenceEngine};
use crate::error::{check_positive, Error, Result};
use crate::lab::checkpoint::Checkpoints;
use crate::lab::observe::{Frame, Observers};
use crate::math::{vec2, Vec2};
use crate::model::{BondParams, ContactParams, Group, GroupId, Model, PairTable, Servo, TimeStep, WallControl};
use crate::output::{ensure_dir, fingerprint, write_csv, write_json, CsvLog, Progress};
use crate::paper;
use crate::plot::{LegendPosition, LinePlot, SegmentPlot};

/// Groups of a soilbag model.
pub const SOIL: GroupId = GroupId(0);
/// The bag's disks.
pub const BAG: GroupId = GroupId(1);
/// The walls.
pub const WALL: GroupId = GroupId(2);

const BOTTOM: usize = 0;
const TOP: usize = 1;
const LEFT: usize = 2;
const RIGHT: usize = 3;

/// A soilbag campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagConfig {
    /// Preset name, for outputs.
    pub preset: String,
    /// Bag width B (m), outside to outside.
    pub bag_b: f64,
    /// Bag height H (m).
    pub bag_h: f64,
    /// Radius of the bag's rounded corners (m).
    pub corner_radius: f64,
    /// Radius of the bag disks (m).
    pub bag_disk_radius: f64,
    /// Spacing of the bag disks.
    pub bag_spacing: BagSpacing,
    /// The bag's bonds.
    pub bond: BondParams,
    /// False runs the same soil without a bag, for contrast.
    pub with_bag: bool,
    /// The soil (its width and height are set from the bag).
    pub soil: SpecimenConfig,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Loading settings.
    pub loading: Loading,
    /// Give up if the bag has not broken by this axial strain (also the end without a bag).
    pub max_strain: f64,
    /// After the first break, compress until sigma1 has dropped by 10%, or at most this much
    /// more strain (the release travels round the bag at the bag's wave speed).
    pub post_break_strain: f64,
    /// Tension around the bag is saved every this much axial strain.
    pub snapshot_strain: f64,
    /// Scale the bag disks' masses so that the soil's time step is stable.
    pub density_scaling: bool,
    /// Friction angle used for the theory line (degrees).
    pub phi_deg: f64,
    /// Engine.
    pub engine: EngineKind,
    /// Run the pressures in parallel threads.
    pub parallel: bool,
    /// No progress lines.
    pub quiet: bool,
    /// Observers of the running test (pictures, VTK, checkpoints); not serialized.
    #[serde(skip)]
    pub observers: Observers,
    /// Where the compressions checkpoint to and resume from; not serialized.
    #[serde(skip)]
    pub checkpoints: Checkpoints,
}

impl SoilbagConfig {
    /// The paper's soilbag: B = 0.2 m, H = 0.1 m, 0.2 mm overlapping bag disks, 400 N/m,
    /// soil of SPEC §4.1 at porosity 0.16, at 50 kPa.
    pub fn paper(engine: EngineKind) -> Self {
        // The soil biaxial test's rate: at 0.5 /s the servo lags and the soil is stronger
        // (measured: sigma1 at breakage 173 kPa at 0.5 /s against 131 kPa at 0.1 /s, 50 kPa).
        let mut loading = Loading::standard();
        // The bag widens fast as it flattens: the side walls must be free to follow.
        loading.servo_max_speed = 1.0;
        loading.record_strain = 0.0025;
        SoilbagConfig {
            preset: "paper".into(),
            bag_b: 0.2,
            bag_h: 0.1,
            corner_radius: 3e-3,
            bag_disk_radius: 0.5 * paper::BAG_DIAMETER,
            bag_spacing: BagSpacing::Overlapping,
            bond: paper_bond(),
            with_bag: true,
            soil: SpecimenConfig::paper(),
            confining_kpa: vec![50.0],
            loading,
            max_strain: 0.6,
            post_break_strain: 0.1,
            snapshot_strain: 0.01,
            density_scaling: true,
            phi_deg: paper::PHI_DEG,
            engine,
            parallel: true,
            quiet: false,
            observers: Observers::none(),
            checkpoints: Checkpoints::none(),
        }
    }

    /// A small, fast version for tests: B = 0.1 m, H = 0.05 m, bag disks of 0.5 mm (so a
    /// stiffer strip, kn x spacing = 2500 N/m, that breaks at 16% stretch), porosity 0.17.
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        c.bag_b = 0.1;
        c.bag_h = 0.05;
        c.bag_disk_radius = 0.25e-3;
        c.soil.porosity = 0.17;
        c.loading.strain_rate = 1.0;
        c.loading.record_strain = 0.005;
        c.snapshot_strain = 0.02;
        c
    }

    /// A fingerprint of everything that shapes the results but the pressures (64-bit FNV-1a
    /// of the configuration as JSON), so runs of one configuration at other pressures can be
    /// told from runs of another one.
    pub fn fingerprint(&self) -> String {
        let mut c = self.clone();
        c.confining_kpa.clear();
        c.parallel = true;
        c.quiet = false;
        fingerprint(&serde_json::to_string(&c).unwrap_or_default())
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("bag_b", self.bag_b)?;
        check_positive("bag_h", self.bag_h)?;
        check_positive("bag_disk_radius", self.bag_disk_radius)?;
        check_positive("corner_radius", self.corner_radius)?;
        if !(self.corner_radius < 0.5 * self.bag_h.min(self.bag_b)) {
            return Err(Error::invalid("corner_radius", self.corner_radius, "less than half the bag's smaller side"));
        }
        self.bond.validate("bond")?;
        self.loading.validate()?;
        if self.confining_kpa.is_empty() {
            return Err(Error::invalid("confining_kpa", "[]", "at least one pressure"));
        }
        for (k, p) in self.confining_kpa.iter().enumerate() {
            check_positive(format!("confining_kpa[{k}]"), *p)?;
        }
        if !(self.max_strain > 0.0 && self.max_strain < 0.9) {
            return Err(Error::invalid("max_strain", self.max_strain, "0 < strain < 0.9"));
        }
        check_positive("snapshot_strain", self.snapshot_strain)?;
        check_positive("phi_deg", self.phi_deg)
    }

    /// The pair table of Table 1 (soil, bag, wall).
    pub fn pairs(&self) -> PairTable {
        let mut t = PairTable::new(3);
        let lin = |kn: f64, mu: f64| ContactParams::linear(kn, kn / paper::KN_OVER_KS, mu);
        t.set(SOIL, SOIL, self.soil.soil);
        t.set(BAG, BAG, lin(paper::BAG_KN, paper::BAG_MU));
        t.set(BAG, SOIL, lin(paper::BAG_SOIL_KN, paper::BAG_MU));
        t.set(BAG, WALL, lin(paper::BAG_WALL_KN, 0.0));
        t.set(SOIL, WALL, self.soil.wall);
        t.set(WALL, WALL, self.soil.wall);
        t
    }
}

/// Signed distance of `p` to the rounded rectangle centred at `c` with half sizes `half`
/// and corner radius `rc` (negative inside).
fn rounded_rect_distance(p: Vec2, c: Vec2, half: Vec2, rc: f64) -> f64 {
    let d = p - c;
    let q = vec2(d.x.abs() - (half.x - rc), d.y.abs() - (half.y - rc));
    vec2(q.x.max(0.0), q.y.max(0.0)).norm() + q.x.max(q.y).min(0.0) - rc
}

/// A soilbag model ready for the test, and where its parts are.
#[derive(Clone, Debug)]
pub struct SoilbagModel {
    /// The model: soil disks, then the bag's disks, then walls bottom, top, left, right.
    pub model: Model,
    /// The bag, if any.
    pub chain: Option<Chain>,
    /// Number of soil disks.
    pub n_soil: usize,
    /// Porosity of the soil inside the bag (or the walls) as built.
    pub porosity: f64,
    /// Mean soil diameter (m).
    pub mean_diameter: f64,
}

/// Builds the soilbag for confining pressure `sigma2` (Pa): the soil is packed in a box the
/// size of the bag's inside and consolidated there to `sigma2` (so the bag starts with no
/// tension along its flat sides), then the box walls are replaced by the bag and four walls
/// outside it.
pub fn build_soilbag(cfg: &SoilbagConfig, sigma2: f64) -> Result<SoilbagModel> {
    cfg.validate()?;
    let rb = cfg.bag_disk_radius;
    let band = if cfg.with_bag { 4.0 * rb } else { 0.0 };
    let mut soil_cfg = cfg.soil.clone();
    soil_cfg.width = cfg.bag_b - band;
    soil_cfg.height = cfg.bag_h - band;
    let specimen = pack(&soil_cfg)?;
    let mut m = specimen.model.clone();
    m.settings.local_damping = cfg.loading.local_damping;
    let mut e = ReferenceEngine::new(&m)?;
    let servos = [BOTTOM, TOP, LEFT, RIGHT].map(|w| (w, cfg.loading.servo(sigma2)));
    consolidate(&mut e, &cfg.loading, sigma2, &servos)?;
    let w = e.world();
    let (x0, x1) = (w.walls[LEFT].a.x, w.walls[RIGHT].a.x);
    let (y0, y1) = (w.walls[BOTTOM].a.y, w.walls[TOP].a.y);
    let centre = vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let groups = vec![
        Group { name: "soil".into(), density: cfg.soil.density },
        Group { name: "bag".into(), density: cfg.soil.density },
        Group { name: "wall".into(), density: 0.0 },
    ];
    let mut out = Model::new(groups, cfg.pairs());
    out.settings = m.settings.clone();
    let half = vec2(0.5 * (x1 - x0) + rb, 0.5 * (y1 - y0) + rb);
    let p = &w.particles;
    let mut soil_area = 0.0;
    let mut diam = 0.0;
    for i in 0..p.len() {
        // Grains that would stick out through the rounded corners are left out.
        if cfg.with_bag && rounded_rect_distance(p.pos[i], centre, half, cfg.corner_radius) > -(p.radius[i] + rb) {
            continue;
        }
        out.add_disk(p.pos[i], p.radius[i], SOIL);
        soil_area += std::f64::consts::PI * p.radius[i] * p.radius[i];
        diam += 2.0 * p.radius[i];
    }
    let n_soil = out.particles.len();
    let chain = if cfg.with_bag {
        let spacing = cfg.bag_spacing.distance(rb);
        let arc_points = ((0.5 * std::f64::consts::PI * cfg.corner_radius / spacing).ceil() as usize).max(4);
        let poly = rounded_rectangle(centre, 2.0 * half.x, 2.0 * half.y, cfg.corner_radius, arc_points);
        let spec = ChainSpec {
            points: poly,
            closed: true,
            disk_radius: rb,
            spacing: cfg.bag_spacing,
            bond: cfg.bond,
            group: BAG,
        };
        Some(add_chain(&mut out, &spec)?)
    } else {
        None
    };
    let (ox, oy) = (half.x + if cfg.with_bag { rb } else { -rb }, half.y + if cfg.with_bag { rb } else { -rb });
    // Long walls: the bag may double its width before it breaks.
    let extend = 2.0 * cfg.bag_b;
    out.add_box_walls(centre.x - ox, centre.x + ox, centre.y - oy, centre.y + oy, extend, WALL)?;
    let inner_area = if cfg.with_bag {
        (2.0 * half.x - 2.0 * rb) * (2.0 * half.y - 2.0 * rb)
            - (4.0 - std::f64::consts::PI) * (cfg.corner_radius - rb).powi(2)
    } else {
        (x1 - x0) * (y1 - y0)
    };
    if cfg.density_scaling {
        // The step the soil alone allows; the bag's light disks are made heavy enough for it.
        let mut soil_only = out.clone();
        soil_only.bonds.clear();
        soil_only.particles = crate::model::ParticleSet::new();
        for i in 0..n_soil {
            soil_only.particles.add_disk(out.particles.pos[i], out.particles.radius[i], cfg.soil.density, SOIL);
        }
        let dt = crate::dynamics::World::new(&soil_only)?.dt();
        out.settings.time_step = TimeStep::Fixed(dt);
        out.settings.density_scaling = true;
    }
    Ok(SoilbagModel {
        model: out,
        chain,
        n_soil,
        porosity: 1.0 - soil_area / inner_area,
        mean_diameter: diam / n_soil.max(1) as f64,
    })
}

/// One recorded point, averaged over the steps since the previous one.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagRecord {
    /// Axial strain (compression positive) since the start of compression.
    pub axial_strain: f64,
    /// Major principal stress (kPa).
    pub sigma1_kpa: f64,
    /// Minor principal stress (kPa).
    pub sigma2_kpa: f64,
    /// Largest bond tension in the bag (N/m), at the record.
    pub max_tension_n_per_m: f64,
    /// Bonds broken so far.
    pub broken_bonds: usize,
}

impl SoilbagRecord {
    /// `(sigma1 - sigma2) / 2` (kPa), the deviatoric stress as in the soil test.
    pub fn deviator_kpa(&self) -> f64 {
        0.5 * (self.sigma1_kpa - self.sigma2_kpa)
    }
}

/// The tension in every bond of the bag at one moment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensionSnapshot {
    /// Axial strain at the snapshot.
    pub axial_strain: f64,
    /// Tension of each bond (N/m; 0 if broken), in chain order.
    pub tension: Vec<f64>,
    /// Midpoint of each bond (m).
    pub midpoints: Vec<(f64, f64)>,
}

/// The compression at one confining pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagCurve {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// The curve.
    pub records: Vec<SoilbagRecord>,
    /// True if a bond broke.
    pub broke: bool,
    /// Axial strain at the first break.
    pub axial_strain_at_break: f64,
    /// Axial strain at the peak of sigma1.
    pub axial_strain_at_peak: f64,
    /// The strength: the peak of record-averaged sigma1 (kPa), reached at or just after the
    /// first break.
    pub sigma1_at_break_kpa: f64,
    /// The side stress measured at that peak (kPa): the proportional servo lags behind its
    /// target while the bag widens.
    pub sigma2_at_break_kpa: f64,
    /// Largest tension ever carried by a bond (N/m).
    pub max_tension_n_per_m: f64,
    /// Tension around the bag, every `snapshot_strain` and at the first break (last).
    pub snapshots: Vec<TensionSnapshot>,
    /// Position of the first break (m).
    pub break_position: Option<(f64, f64)>,
    /// Porosity of the soil as built.
    pub porosity: f64,
    /// Number of soil disks.
    pub n_soil: usize,
    /// Number of bag disks.
    pub n_bag: usize,
    /// Time step (s).
    pub dt: f64,
    /// Disks made heavier by density scaling, and the largest factor.
    pub density_scaling: Option<(usize, f64)>,
    /// Inertial number of the compression.
    pub inertial_number: f64,
    /// Steps of compression.
    pub steps: u64,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

/// What the compression keeps of the built soilbag.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Built {
    chain: Option<Chain>,
    n_soil: usize,
    porosity: f64,
    mean_diameter: f64,
}

/// The driver state of a compression at a record point, with which a checkpointed
/// compression continues.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct CompressionState {
    built: Built,
    h0: f64,
    records: Vec<SoilbagRecord>,
    snapshots: Vec<TensionSnapshot>,
    max_tension: f64,
    break_step: Option<u64>,
    stop_step: u64,
    peak_sigma1: f64,
    /// Compression steps done.
    k: u64,
}

/// Runs one confining pressure; with `log`, the curve is written there as it goes. With
/// checkpoints in `cfg`, it starts from the last checkpoint of this pressure if there is one.
pub fn run_soilbag_pressure(cfg: &SoilbagConfig, confining_kpa: f64, log: Option<&Path>) -> Result<SoilbagCurve> {
    let clock = std::time::Instant::now();
    let sigma2 = confining_kpa * 1e3;
    let case = format!("{}{confining_kpa}kpa", if cfg.with_bag { "" } else { "nobag_" });
    let resumed = cfg.checkpoints.load::<CompressionState>("soilbag", &case)?;
    let fresh = resumed.is_none();
    let (mut e, st) = match resumed {
        Some((world, st)) => (cfg.engine.resume(world), st),
        None => {
            let built = build_soilbag(cfg, sigma2)?;
            let mut e = cfg.engine.build(&built.model)?;
            let walls = [BOTTOM, TOP, LEFT, RIGHT];
            // The walls meet a bag of many tiny disks whose contact stiffnesses add up to far
            // more than the soil behind it offers; the servo gain uses the soil's, about one
            // grain contact per grain diameter of wall.
            let servo = |target: f64, span: f64| {
                let mut s = Servo::new(target, cfg.loading.servo_alpha, cfg.loading.servo_max_speed);
                if cfg.with_bag {
                    s.stiffness = Some(cfg.soil.wall.kn * span / built.mean_diameter);
                }
                WallControl::Servo(s)
            };
            let servos = walls.map(|w| (w, servo(sigma2, e.world().wall_span(w))));
            consolidate(e.as_mut(), &cfg.loading, sigma2, &servos)?;
            let h0 = e.world().wall_span(LEFT);
            let v = 0.5 * cfg.loading.strain_rate * h0;
            e.world_mut().set_wall_control(TOP, WallControl::Velocity(vec2(0.0, -v)));
            e.world_mut().set_wall_control(BOTTOM, WallControl::Velocity(vec2(0.0, v)));
            let info = Built {
                chain: built.chain,
                n_soil: built.n_soil,
                porosity: built.porosity,
                mean_diameter: built.mean_diameter,
            };
            let st = CompressionState {
                built: info,
                h0,
                records: Vec::new(),
                snapshots: Vec::new(),
                max_tension: 0.0,
                break_step: None,
                stop_step: 0,
                peak_sigma1: 0.0,
                k: 0,
            };
            (e, st)
        }
    };
    let CompressionState {
        built,
        h0,
        mut records,
        mut snapshots,
        mut max_tension,
        mut break_step,
        mut stop_step,
        mut peak_sigma1,
        k: done,
    } = st;
    let v = 0.5 * cfg.loading.strain_rate * h0;
    let dt = e.world().dt();
    let strain_per_step = 2.0 * v * dt / h0;
    let record_steps = ((cfg.loading.record_strain / strain_per_step).round() as u64).max(1);
    let snapshot_steps = ((cfg.snapshot_strain / strain_per_step).round() as u64).max(1);
    let max_steps = (cfg.max_strain / strain_per_step).ceil() as u64;
    if fresh {
        stop_step = max_steps;
    }
    let mut csv = match log {
        Some(p) => Some(CsvLog::create(
            p,
            &["axial_strain", "sigma1_kpa", "sigma2_kpa", "deviator_kpa", "max_tension_n_per_m", "broken_bonds"],
        )?),
        None => None,
    };
    if let Some(c) = csv.as_mut() {
        for r in &records {
            let broken = r.broken_bonds as f64;
            c.row(&[r.axial_strain, r.sigma1_kpa, r.sigma2_kpa, r.deviator_kpa(), r.max_tension_n_per_m, broken])?;
        }
    }
    let label =
        format!("{} soilbag {confining_kpa} kPa{}", cfg.engine.name(), if cfg.with_bag { "" } else { " (no bag)" });
    let mut progress = Progress::new(label, cfg.quiet);
    progress.starting_at(records.last().map(|r| r.axial_strain / cfg.max_strain).unwrap_or(0.0));
    let chain = built.chain;
    let bonds = chain.map(|c| c.bond_range()).unwrap_or(0..0);
    let snapshot = |w: &crate::dynamics::World, strain: f64| TensionSnapshot {
        axial_strain: strain,
        tension: bonds.clone().map(|b| w.bonds.tension(b)).collect(),
        midpoints: bonds
            .clone()
            .map(|b| {
                let (i, j) = (w.bonds.i[b] as usize, w.bonds.j[b] as usize);
                let m = 0.5 * (w.particles.pos[i] + w.particles.pos[j]);
                (m.x, m.y)
            })
            .collect(),
    };
    if fresh {
        snapshots.push(snapshot(e.world(), 0.0));
        cfg.observers.observe(&Frame {
            test: "soilbag",
            case: &case,
            world: e.world(),
            strain: 0.0,
            sigma1_kpa: 0.5 * (e.world().wall_stress(TOP) + e.world().wall_stress(BOTTOM)) / 1e3,
            sigma2_kpa: 0.5 * (e.world().wall_stress(LEFT) + e.world().wall_stress(RIGHT)) / 1e3,
        })?;
    }
    let (mut s1, mut s2, mut n) = (0.0, 0.0, 0u64);
    for k in done + 1..=max_steps {
        e.step()?;
        let w = e.world();
        s1 += 0.5 * (w.wall_stress(TOP) + w.wall_stress(BOTTOM));
        s2 += 0.5 * (w.wall_stress(LEFT) + w.wall_stress(RIGHT));
        n += 1;
        let strain = (h0 - w.wall_span(LEFT)) / h0;
        if break_step.is_none() && !w.bonds.breaks.is_empty() {
            break_step = Some(k);
            stop_step = (k + (cfg.post_break_strain / strain_per_step).ceil() as u64).min(max_steps);
            // The tension at breakage: this step's forces, with the bonds that just broke at
            // the force that broke them.
            let mut at_break = snapshot(w, strain);
            for b in &w.bonds.breaks {
                if let Some(k) = bonds.clone().position(|x| x == b.bond) {
                    at_break.tension[k] = -b.normal_force;
                }
            }
            snapshots.push(at_break);
        }
        let tension_now = bonds.clone().map(|b| w.bonds.tension(b)).fold(0.0, f64::max);
        max_tension = max_tension.max(tension_now);
        let recorded = k % record_steps == 0 || k == stop_step;
        if recorded {
            let rec = SoilbagRecord {
                axial_strain: strain,
                sigma1_kpa: s1 / n as f64 / 1e3,
                sigma2_kpa: s2 / n as f64 / 1e3,
                max_tension_n_per_m: tension_now,
                broken_bonds: w.bonds.breaks.len(),
            };
            if let Some(c) = csv.as_mut() {
                c.row(&[
                    rec.axial_strain,
                    rec.sigma1_kpa,
                    rec.sigma2_kpa,
                    rec.deviator_kpa(),
                    rec.max_tension_n_per_m,
                    rec.broken_bonds as f64,
                ])?;
            }
            records.push(rec);
            (s1, s2, n) = (0.0, 0.0, 0);
            cfg.observers.observe(&Frame {
                test: "soilbag",
                case: &case,
                world: w,
                strain,
                sigma1_kpa: rec.sigma1_kpa,
                sigma2_kpa: rec.sigma2_kpa,
            })?;
            peak_sigma1 = peak_sigma1.max(rec.sigma1_kpa);
            if break_step.is_some() && rec.sigma1_kpa < 0.9 * peak_sigma1 {
                stop_step = k;
            }
            progress.update(strain / cfg.max_strain, || {
                format!("strain {:.3}, sigma1 = {:.1} kPa, max T = {:.0} N/m", strain, rec.sigma1_kpa, tension_now)
            });
        }
        if k % snapshot_steps == 0 && break_step.is_none() && !bonds.is_empty() {
            snapshots.push(snapshot(w, strain));
        }
        if k >= stop_step {
            break;
        }
        if recorded && cfg.checkpoints.due("soilbag", &case) {
            let st = CompressionState {
                built: built.clone(),
                h0,
                records: records.clone(),
                snapshots: snapshots.clone(),
                max_tension,
                break_step,
                stop_step,
                peak_sigma1,
                k,
            };
            cfg.checkpoints.save("soilbag", &case, w, &st)?;
        }
    }
    let broke = break_step.is_some();
    let w = e.world();
    let first = w.bonds.breaks.first().copied();
    let strain_at_break = match break_step {
        Some(k) => k as f64 * strain_per_step,
        None => records.last().map(|r| r.axial_strain).unwrap_or(0.0),
    };
    // The bag fails progressively: the first bond break comes at or just before the peak of
    // sigma1, and the run stops once sigma1 has fallen well below that peak. The strength is
    // that peak, as in the paper ("the deviatoric stresses at the bag broken points ... the
    // peak values").
    let best = records.iter().max_by(|a, b| a.sigma1_kpa.total_cmp(&b.sigma1_kpa)).copied();
    let (sigma1_at_break, sigma2_at_break, strain_at_peak) =
        best.map(|r| (r.sigma1_kpa, r.sigma2_kpa, r.axial_strain)).unwrap_or((0.0, 0.0, 0.0));
    Ok(SoilbagCurve {
        confining_kpa,
        records,
        broke,
        axial_strain_at_break: strain_at_break,
        axial_strain_at_peak: strain_at_peak,
        sigma1_at_break_kpa: sigma1_at_break,
        sigma2_at_break_kpa: sigma2_at_break,
        max_tension_n_per_m: max_tension,
        snapshots,
        break_position: first.map(|b| (b.position.x, b.position.y)),
        porosity: built.porosity,
        n_soil: built.n_soil,
        n_bag: chain.map(|c| c.count).unwrap_or(0),
        dt,
        density_scaling: w.step_info.density_scaling.map(|d| (d.scaled_particles, d.max_factor)),
        inertial_number: cfg.loading.strain_rate * built.mean_diameter * (cfg.soil.density / sigma2).sqrt(),
        steps: w.step,
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
}

/// The result of a soilbag campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagResult {
    /// The configuration.
    pub config: SoilbagConfig,
    /// One curve per pressure.
    pub curves: Vec<SoilbagCurve>,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
}

/// Runs every pressure of `cfg`; with `out_dir`, each curve is logged there as it goes.
pub fn run_soilbag(cfg: &SoilbagConfig, out_dir: Option<&Path>) -> Result<SoilbagResult> {
    cfg.validate()?;
    let clock = std::time::Instant::now();
    if let Some(d) = out_dir {
        ensure_dir(d)?;
    }
    let tag = if cfg.with_bag { "soilbag" } else { "nobag" };
    let curves = map_maybe_parallel(&cfg.confining_kpa, cfg.parallel, |p| {
        let log = out_dir.map(|d| d.join(format!("{tag}_{p}kpa.csv")));
        run_soilbag_pressure(cfg, *p, log.as_deref())
    });
    let curves = curves.into_iter().collect::<Result<Vec<_>>>()?;
    Ok(SoilbagResult { config: cfg.clone(), curves, wall_seconds: clock.elapsed().as_secs_f64() })
}

/// The summary written as `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SoilbagSummary {
    /// Engine name.
    pub engine: String,
    /// Preset.
    pub preset: String,
    /// With a bag?
    pub with_bag: bool,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Strength: the peak sigma1, which comes with the bag's breakage (kPa).
    pub sigma1_at_break_kpa: Vec<f64>,
    /// `(sigma1 - sigma2)/2` there (kPa).
    pub deviator_at_break_kpa: Vec<f64>,
    /// Axial strain at the first break.
    pub axial_strain_at_break: Vec<f64>,
    /// Whether the bag broke at each pressure.
    pub broke: Vec<bool>,
    /// Matsuoka-Liu sigma1 at failure with `phi_deg_used` at the target sigma2 (kPa).
    pub theory_sigma1_kpa: Vec<f64>,
    /// Side stress measured at the peak (kPa).
    pub sigma2_at_break_kpa: Vec<f64>,
    /// The theory at the measured side stress (kPa).
    pub theory_sigma1_at_measured_sigma2_kpa: Vec<f64>,
    /// Friction angle of the theory (degrees).
    pub phi_deg_used: f64,
    /// Its Kp.
    pub kp: f64,
    /// Apparent cohesion of the theory (kPa).
    pub apparent_cohesion_kpa: f64,
    /// Bag width (m).
    pub bag_b_m: f64,
    /// Bag height (m).
    pub bag_h_m: f64,
    /// Bag tensile strength (N/m).
    pub tensile_strength_n_per_m: f64,
    /// Largest tension carried per pressure (N/m).
    pub max_tension_n_per_m: Vec<f64>,
    /// Bag disks.
    pub n_bag_particles: usize,
    /// Soil disks.
    pub n_soil_particles: usize,
    /// Soil porosity as built.
    pub porosity: Vec<f64>,
    /// Time step (s).
    pub dt: f64,
    /// Density scaling used.
    pub density_scaling: bool,
    /// Inertial number per pressure.
    pub inertial_number: Vec<f64>,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
    /// [`SoilbagConfig::fingerprint`] of the run (empty in summaries written before it).
    #[serde(default)]
    pub config_fingerprint: String,
}

impl SoilbagResult {
    /// The theory's sigma1 at failure (kPa) for `sigma2` (kPa) with friction angle `phi`.
    pub fn theory_kpa(&self, phi_deg: f64, sigma2_kpa: f64) -> f64 {
        let c = &self.config;
        let t = if c.with_bag { c.bond.tensile_strength } else { 0.0 };
        theory::sigma1_at_failure(phi_deg, sigma2_kpa * 1e3, t, c.bag_b, c.bag_h) / 1e3
    }

    /// The summary of this result.
    pub fn summary(&self) -> SoilbagSummary {
        let c = &self.config;
        let cs = &self.curves;
        SoilbagSummary {
            engine: c.engine.name().into(),
            preset: c.preset.clone(),
            with_bag: c.with_bag,
            confining_kpa: cs.iter().map(|x| x.confining_kpa).collect(),
            sigma1_at_break_kpa: cs.iter().map(|x| x.sigma1_at_break_kpa).collect(),
            deviator_at_break_kpa: cs.iter().map(|x| 0.5 * (x.sigma1_at_break_kpa - x.sigma2_at_break_kpa)).collect(),
            sigma2_at_break_kpa: cs.iter().map(|x| x.sigma2_at_break_kpa).collect(),
            theory_sigma1_at_measured_sigma2_kpa: cs
                .iter()
                .map(|x| self.theory_kpa(c.phi_deg, x.sigma2_at_break_kpa))
                .collect(),
            axial_strain_at_break: cs.iter().map(|x| x.axial_strain_at_break).collect(),
            broke: cs.iter().map(|x| x.broke).collect(),
            theory_sigma1_kpa: cs.iter().map(|x| self.theory_kpa(c.phi_deg, x.confining_kpa)).collect(),
            phi_deg_used: c.phi_deg,
            kp: theory::kp(c.phi_deg),
            apparent_cohesion_kpa: if c.with_bag {
                theory::apparent_cohesion(c.phi_deg, c.bond.tensile_strength, c.bag_b, c.bag_h) / 1e3
            } else {
                0.0
            },
            bag_b_m: c.bag_b,
            bag_h_m: c.bag_h,
            tensile_strength_n_per_m: c.bond.tensile_strength,
            max_tension_n_per_m: cs.iter().map(|x| x.max_tension_n_per_m).collect(),
            n_bag_particles: cs.first().map(|x| x.n_bag).unwrap_or(0),
            n_soil_particles: cs.first().map(|x| x.n_soil).unwrap_or(0),
            porosity: cs.iter().map(|x| x.porosity).collect(),
            dt: cs.first().map(|x| x.dt).unwrap_or(0.0),
            density_scaling: cs.iter().any(|x| x.density_scaling.is_some()),
            inertial_number: cs.iter().map(|x| x.inertial_number).collect(),
            wall_seconds: self.wall_seconds,
            config_fingerprint: c.fingerprint(),
        }
    }
}

/// Arc length of each bond midpoint along the bag, from the first bond (m).
fn arc_positions(s: &TensionSnapshot) -> Vec<f64> {
    let mut out = Vec::with_capacity(s.midpoints.len());
    let mut acc = 0.0;
    for (k, p) in s.midpoints.iter().enumerate() {
        if k > 0 {
            let q = s.midpoints[k - 1];
            acc += ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
        }
        out.push(acc);
    }
    out
}

/// Writes `summary.json`, the curves and tensions as CSV, and the plots (Fig. 8: sigma1 and
/// deviatoric stress against axial strain; Fig. 10: tension around the bag and the bag
/// outline coloured by tension; Fig. 9 with several pressures) into `dir`. `extra_phi` adds
/// a theory line with another friction angle (e.g. this project's measured one).
pub fn write_soilbag_outputs(
    r: &SoilbagResult,
    dir: &Path,
    extra_phi: Option<(f64, &str)>,
    contrast: Option<&SoilbagResult>,
) -> Result<()> {
    ensure_dir(dir)?;
    write_json(dir.join("summary.json"), &r.summary())?;
    let png = |p: &LinePlot, name: &str| -> Result<()> {
        let path = dir.join(name);
        p.save_png(&path, 900, 650).map_err(|e| Error::io(&path, e))
    };
    let eng = r.config.engine.name();
    for c in &r.curves {
        let rows: Vec<Vec<f64>> = c
            .records
            .iter()
            .map(|x| {
                vec![
                    x.axial_strain,
                    x.sigma1_kpa,
                    x.sigma2_kpa,
                    x.deviator_kpa(),
                    x.max_tension_n_per_m,
                    x.broken_bonds as f64,
                ]
            })
            .collect();
        write_csv(
            dir.join(format!("soilbag_{}kpa.csv", c.confining_kpa)),
            &["axial_strain", "sigma1_kpa", "sigma2_kpa", "deviator_kpa", "max_tension_n_per_m", "broken_bonds"],
            &rows,
        )?;
        let mut fig8 = LinePlot::new(
            format!("Fig. 8: soilbag at {} kPa ({eng})", c.confining_kpa),
            "axial strain",
            "stress (kPa)",
        )
        .line("sigma1 (bag)", c.records.iter().map(|x| (x.axial_strain, x.sigma1_kpa)))
        .line("(sigma1 - sigma2)/2 (bag)", c.records.iter().map(|x| (x.axial_strain, x.deviator_kpa())));
        if let Some(nb) = contrast.and_then(|n| n.curves.iter().find(|x| x.confining_kpa == c.confining_kpa)) {
            fig8 = fig8.dashed("sigma1 (no bag)", nb.records.iter().map(|x| (x.axial_strain, x.sigma1_kpa)));
        }
        if c.broke {
            fig8 = fig8.markers("first bond break", [(c.axial_strain_at_break, c.sigma1_at_break_kpa)]);
        }
        fig8 = fig8.legend(LegendPosition::LowerRight);
        png(&fig8, &format!("fig8_soilbag_{}kpa.png", c.confining_kpa))?;
        if c.snapshots.is_empty() || c.snapshots[0].tension.is_empty() {
            continue;
        }
        // Fig. 10: four stages up to the break.
        let last = c.snapshots.last().unwrap();
        let stages: Vec<&TensionSnapshot> = [0.25, 0.5, 0.75]
            .iter()
            .filter_map(|f| {
                c.snapshots.iter().min_by(|a, b| {
                    (a.axial_strain - f * last.axial_strain)
                        .abs()
                        .total_cmp(&(b.axial_strain - f * last.axial_strain).abs())
                })
            })
            .chain(std::iter::once(last))
            .collect();
        let pos = arc_positions(&c.snapshots[0]);
        let mut cols: Vec<String> = vec!["position_m".into()];
        cols.extend(stages.iter().map(|s| format!("tension_n_per_m_at_strain_{:.3}", s.axial_strain)));
        let colrefs: Vec<&str> = cols.iter().map(|s| s.as_str()).collect();
        let rows: Vec<Vec<f64>> = (0..pos.len())
            .map(|k| std::iter::once(pos[k]).chain(stages.iter().map(|s| s.tension[k])).collect())
            .collect();
        write_csv(dir.join(format!("tension_{}kpa.csv", c.confining_kpa)), &colrefs, &rows)?;
        let mut fig10 = LinePlot::new(
            format!("Fig. 10: tension around the bag at {} kPa ({eng})", c.confining_kpa),
            "position along the bag from the bottom middle, anticlockwise (m)",
            "tension (N/m)",
        );
        for s in &stages {
            fig10 = fig10.line(
                format!("axial strain {:.3}", s.axial_strain),
                pos.iter().cloned().zip(s.tension.iter().cloned()),
            );
        }
        fig10 = fig10.dashed(
            "tensile strength",
            [(0.0, r.config.bond.tensile_strength), (*pos.last().unwrap(), r.config.bond.tensile_strength)],
        );
        png(&fig10, &format!("fig10_tension_{}kpa.png", c.confining_kpa))?;
        let n = last.midpoints.len();
        let outline = SegmentPlot::new(
            format!("Bag tension at the first break, {} kPa, strain {:.3} ({eng})", c.confining_kpa, last.axial_strain),
            "tension (N/m)",
        )
        .value_range(0.0, r.config.bond.tensile_strength)
        .segments((0..n).map(|k| (last.midpoints[k], last.midpoints[(k + 1) % n], last.tension[k])));
        let path = dir.join(format!("fig10_outline_{}kpa.png", c.confining_kpa));
        outline.save_png(&path, 1000, 600).map_err(|e| Error::io(&path, e))?;
    }
    if r.curves.len() > 1 {
        draw_fig9(&r.summary(), dir, extra_phi)?;
    }
    Ok(())
}

/// Fig. 9 from a summary: the DEM strength at each pressure and the theory line with the
/// paper's friction angle (and `extra_phi`'s), as `dir/fig9_strength.png`.
fn draw_fig9(s: &SoilbagSummary, dir: &Path, extra_phi: Option<(f64, &str)>) -> Result<()> {
    let t = if s.with_bag { s.tensile_strength_n_per_m } else { 0.0 };
    let smax = s.confining_kpa.iter().copied().fold(0.0, f64::max) * 1.1;
    let line = |phi: f64| {
        (0..=20)
            .map(move |k| k as f64 * smax / 20.0)
            .map(move |p| (p, theory::sigma1_at_failure(phi, p * 1e3, t, s.bag_b_m, s.bag_h_m) / 1e3))
    };
    let mut fig9 = LinePlot::new(
        format!("Fig. 9: soilbag strength against theory ({})", s.engine),
        "sigma2 (kPa)",
        "sigma1 at failure (kPa)",
    )
    .markers("DEM (sigma1 at bag breakage)", s.confining_kpa.iter().copied().zip(s.sigma1_at_break_kpa.iter().copied()))
    .line(format!("Matsuoka-Liu, paper phi = {} deg", paper::PHI_DEG), line(paper::PHI_DEG));
    if let Some((phi, label)) = extra_phi {
        fig9 = fig9.dashed(format!("Matsuoka-Liu, {label} phi = {phi:.2} deg"), line(phi));
    }
    let path = dir.join("fig9_strength.png");
    fig9.legend(LegendPosition::LowerRight).save_png(&path, 900, 650).map_err(|e| Error::io(&path, e))
}

/// Whether `name` is a file of pressure `p` (kPa) in a soilbag output folder: every curve,
/// tension table and figure of one pressure is named `..._<p>kpa.csv` or `..._<p>kpa.png`.
fn of_pressure(name: &str, p: f64) -> bool {
    let tag = format!("_{p}kpa");
    [".csv", ".png"].iter().any(|ext| name.strip_suffix(ext).is_some_and(|stem| stem.ends_with(&tag)))
}

/// Reads `dir/summary.json`.
pub fn read_soilbag_summary(dir: &Path) -> Result<SoilbagSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::io(&path, e))
}

impl SoilbagSummary {
    /// One summary of the pressures of all `parts` (named for the messages), in ascending
    /// order; they must be runs of one configuration at different pressures. The scalars
    /// that depend on the built specimen (disk counts, time step) are the lowest pressure's,
    /// as in a run of all the pressures listed in ascending order; the wall time is the sum.
    pub fn merge(parts: &[(String, SoilbagSummary)]) -> Result<SoilbagSummary> {
        let Some((first_name, first)) = parts.first() else {
            return Err(Error::invalid("soilbag runs to merge", "none", "at least one output folder"));
        };
        for (name, s) in &parts[1..] {
            let fields = [
                ("engine", first.engine.clone(), s.engine.clone()),
                ("preset", first.preset.clone(), s.preset.clone()),
                ("with_bag", first.with_bag.to_string(), s.with_bag.to_string()),
                ("phi_deg_used", first.phi_deg_used.to_string(), s.phi_deg_used.to_string()),
                ("bag_b_m", first.bag_b_m.to_string(), s.bag_b_m.to_string()),
                ("bag_h_m", first.bag_h_m.to_string(), s.bag_h_m.to_string()),
                (
                    "tensile_strength_n_per_m",
                    first.tensile_strength_n_per_m.to_string(),
                    s.tensile_strength_n_per_m.to_string(),
                ),
                ("density_scaling", first.density_scaling.to_string(), s.density_scaling.to_string()),
            ];
            // Older summaries have no fingerprint: their fields above are all there is to compare.
            let fingerprints = if first.config_fingerprint.is_empty() || s.config_fingerprint.is_empty() {
                None
            } else {
                Some(("config_fingerprint", first.config_fingerprint.clone(), s.config_fingerprint.clone()))
            };
            for (field, a, b) in fields.into_iter().chain(fingerprints) {
                if a != b {
                    return Err(Error::invalid(
                        format!("{name}/summary.json: {field}"),
                        b,
                        format!("{a}, as in {first_name}: only runs of one configuration merge"),
                    ));
                }
            }
        }
        let mut rows: Vec<(f64, usize, usize)> = parts
            .iter()
            .enumerate()
            .flat_map(|(i, (_, s))| s.confining_kpa.iter().enumerate().map(move |(k, &p)| (p, i, k)))
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(Error::invalid(
                format!("{}/summary.json: confining_kpa", parts[w[1].1].0),
                w[1].0,
                format!("a pressure not already in {}", parts[w[0].1].0),
            ));
        }
        let col = |f: fn(&SoilbagSummary) -> &Vec<f64>| -> Vec<f64> {
            rows.iter().map(|&(_, i, k)| f(&parts[i].1)[k]).collect()
        };
        let lowest = &parts[rows.first().map(|r| r.1).unwrap_or(0)].1;
        Ok(SoilbagSummary {
            confining_kpa: col(|s| &s.confining_kpa),
            sigma1_at_break_kpa: col(|s| &s.sigma1_at_break_kpa),
            deviator_at_break_kpa: col(|s| &s.deviator_at_break_kpa),
            axial_strain_at_break: col(|s| &s.axial_strain_at_break),
            broke: rows.iter().map(|&(_, i, k)| parts[i].1.broke[k]).collect(),
            theory_sigma1_kpa: col(|s| &s.theory_sigma1_kpa),
            sigma2_at_break_kpa: col(|s| &s.sigma2_at_break_kpa),
            theory_sigma1_at_measured_sigma2_kpa: col(|s| &s.theory_sigma1_at_measured_sigma2_kpa),
            max_tension_n_per_m: col(|s| &s.max_tension_n_per_m),
            porosity: col(|s| &s.porosity),
            inertial_number: col(|s| &s.inertial_number),
            wall_seconds: parts.iter().map(|(_, s)| s.wall_seconds).sum(),
            ..lowest.clone()
        })
    }
}

/// Merges soilbag output folders of one configuration at different pressures (e.g. a
/// campaign run one pressure at a time) into `dest`, which may be one of them: the files of
/// each pressure are copied, `summary.json` and Fig. 9 are made for all the pressures, and
/// the unbagged contrasts in `no_bag/` are merged the same way when every part has them.
pub fn merge_soilbag_outputs(parts: &[&Path], dest: &Path, extra_phi: Option<(f64, &str)>) -> Result<SoilbagSummary> {
    let named =
        parts.iter().map(|d| Ok((d.display().to_string(), read_soilbag_summary(d)?))).collect::<Result<Vec<_>>>()?;
    let merged = SoilbagSummary::merge(&named)?;
    ensure_dir(dest)?;
    let dest_canon = dest.canonicalize().map_err(|e| Error::io(dest, e))?;
    for (dir, (_, s)) in parts.iter().zip(&named) {
        if dir.canonicalize().map_err(|e| Error::io(dir, e))? == dest_canon {
            continue;
        }
        for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
            let src = entry.map_err(|e| Error::io(dir, e))?.path();
            let name = src.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            if src.is_file() && s.confining_kpa.iter().any(|&p| of_pressure(name, p)) {
                std::fs::copy(&src, dest.join(name)).map_err(|e| Error::io(&src, e))?;
            }
        }
    }
    if merged.confining_kpa.len() > 1 {
        draw_fig9(&merged, dest, extra_phi)?;
    }
    write_json(dest.join("summary.json"), &merged)?;
    let contrasts: Vec<std::path::PathBuf> = parts.iter().map(|d| d.join("no_bag")).collect();
    if contrasts.iter().all(|d| d.join("summary.json").exists()) {
        let refs: Vec<&Path> = contrasts.iter().map(|d| d.as_path()).collect();
        merge_soilbag_outputs(&refs, &dest.join("no_bag"), None)?;
    }
    Ok(merged)
}

/// Runs the soilbag campaign of `cfg` and the same soil without a bag (to 15% strain, for
/// contrast), and writes both: the bagged outputs into `dir`, the unbagged into
/// `dir/no_bag` (their curves are logged as `nobag_*.csv` in `dir` while they run).
/// `extra_phi` adds a theory line with another friction angle to Fig. 9.
pub fn run_soilbag_with_contrast(
    cfg: &SoilbagConfig,
    dir: &Path,
    extra_phi: Option<(f64, &str)>,
) -> Result<(SoilbagResult, SoilbagResult)> {
    let bagged = run_soilbag(cfg, Some(dir))?;
    let mut plain = cfg.clone();
    plain.with_bag = false;
    plain.max_strain = 0.15;
    let nobag = run_soilbag(&plain, Some(dir))?;
    write_soilbag_outputs(&bagged, dir, extra_phi, Some(&nobag))?;
    write_soilbag_outputs(&nobag, &dir.join("no_bag"), None, None)?;
    Ok((bagged, nobag))
}
