//! Soil specimens: the fractal grading of docs/MODEL.md §4.1 and packing to a porosity by
//! radius expansion with friction off.

use serde::{Deserialize, Serialize};

use crate::engine::{Engine, ReferenceEngine};
use crate::error::{check_positive, Error, Result};
use crate::math::vec2;
use crate::model::{BoxWalls, ContactParams, Group, GroupId, Model, PairTable};
use crate::paper;
use crate::rng::Rng;

/// The lowest porosity a packing of disks can have: the hexagonal packing of equal disks
/// (`1 - pi / (2 sqrt 3)`); graded disks at random get nowhere near it.
pub const POROSITY_FLOOR: f64 = 0.0931;

/// The largest confining stress a specimen of grain stiffness `kn` (N/m) takes, over `kn`:
/// a grain of diameter `d` under a stress `sigma` carries about `sigma d` per contact, an
/// overlap of `sigma d / kn`, so at this stress the overlaps reach a tenth of a radius,
/// where the linear law stops describing the grains.
pub const MOST_STRESS_OVER_KN: f64 = 0.05;

/// Refuses a confining stress `kpa` (kPa) that is not positive and finite or that grains
/// of stiffness `kn` cannot carry ([`MOST_STRESS_OVER_KN`]), naming `field`.
pub fn check_confining(field: impl Into<String>, kpa: f64, kn: f64) -> Result<()> {
    let field = field.into();
    check_positive(field.clone(), kpa)?;
    let most = MOST_STRESS_OVER_KN * kn / 1e3;
    if !(kpa <= most) {
        return Err(Error::invalid(
            field,
            kpa,
            format!(
                "at most {most} kPa, {MOST_STRESS_OVER_KN} x the soil's kn = {kn} N/m: beyond it the grains overlap \
                 by more than a tenth of their radius"
            ),
        ));
    }
    Ok(())
}

/// Refuses a target porosity below [`POROSITY_FLOOR`], naming `field`.
pub fn check_porosity_floor(porosity: f64, field: &str) -> Result<()> {
    if porosity < POROSITY_FLOOR {
        return Err(Error::invalid(
            field,
            porosity,
            format!(
                ">= {POROSITY_FLOOR} (the densest packing of disks); frictionless disks of this grading jam near 0.16, \
                 and small specimens need more"
            ),
        ));
    }
    Ok(())
}

/// A fractal (number-based) grading: the fraction of disks larger than `d` is proportional
/// to `d^-D`, truncated to `[dmin, dmax]`.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FractalGrading {
    /// Smallest diameter (m).
    pub dmin: f64,
    /// Largest diameter (m).
    pub dmax: f64,
    /// Fractal dimension `D`.
    pub dimension: f64,
}

impl FractalGrading {
    /// The paper's grading: 1.6-4.0 mm, D = 1.3.
    pub fn paper() -> Self {
        FractalGrading { dmin: paper::SOIL_DMIN, dmax: paper::SOIL_DMAX, dimension: paper::FRACTAL_DIMENSION }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("grading.dmin", self.dmin)?;
        check_positive("grading.dimension", self.dimension)?;
        if !(self.dmax > self.dmin) {
            return Err(Error::invalid("grading.dmax", self.dmax, format!("> dmin = {}", self.dmin)));
        }
        Ok(())
    }

    /// The diameter at the uniform quantile `u`: `[dmin^-D - u (dmin^-D - dmax^-D)]^(-1/D)`.
    pub fn diameter(&self, u: f64) -> f64 {
        let d = self.dimension;
        let (a, b) = (self.dmin.powf(-d), self.dmax.powf(-d));
        (a - u * (a - b)).powf(-1.0 / d)
    }

    /// The fraction of disks larger than `size` according to the law.
    pub fn fraction_larger(&self, size: f64) -> f64 {
        let d = self.dimension;
        let s = size.clamp(self.dmin, self.dmax);
        (s.powf(-d) - self.dmax.powf(-d)) / (self.dmin.powf(-d) - self.dmax.powf(-d))
    }
}

/// One point of a grading curve.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GradingPoint {
    /// Diameter (m).
    pub diameter: f64,
    /// Fraction of disks (by number) larger than it, in the specimen.
    pub fraction_larger: f64,
    /// The same fraction by the fractal law.
    pub law: f64,
    /// Fraction of disk area finer than it ("percent passing"), in the specimen.
    pub area_finer: f64,
}

/// The grading curve of a set of diameters at `n` sizes between the extremes of `grading`.
pub fn grading_curve(diameters: &[f64], grading: &FractalGrading, n: usize) -> Vec<GradingPoint> {
    let total_area: f64 = diameters.iter().map(|d| d * d).sum();
    (0..n)
        .map(|k| {
            let d = grading.dmin + (grading.dmax - grading.dmin) * k as f64 / (n - 1) as f64;
            let larger = diameters.iter().filter(|&&x| x > d).count() as f64 / diameters.len() as f64;
            let finer: f64 = diameters.iter().filter(|&&x| x <= d).map(|x| x * x).sum::<f64>() / total_area;
            GradingPoint { diameter: d, fraction_larger: larger, law: grading.fraction_larger(d), area_finer: finer }
        })
        .collect()
}

/// What to pack.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecimenConfig {
    /// Width of the box (m).
    pub width: f64,
    /// Height of the box (m).
    pub height: f64,
    /// Size distribution.
    pub grading: FractalGrading,
    /// Target porosity (area based).
    pub porosity: f64,
    /// Random seed.
    pub seed: u64,
    /// Soil-soil contact parameters (friction is off while packing).
    pub soil: ContactParams,
    /// Soil-wall contact parameters.
    pub wall: ContactParams,
    /// Density of the disks (kg/m^3).
    pub density: f64,
    /// A packing CSV (columns `x`, `y`, `r` in m, found by name) to start from instead of
    /// packing: the box is the disks' bounding box, and width, height, porosity, grading
    /// and seed are not used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing: Option<String>,
}

impl SpecimenConfig {
    /// The paper's specimen: 0.1 m x 0.2 m, 1.6-4 mm, D = 1.3, porosity 0.16.
    pub fn paper() -> Self {
        SpecimenConfig {
            width: 0.1,
            height: 0.2,
            grading: FractalGrading::paper(),
            porosity: paper::POROSITY,
            seed: 1,
            soil: ContactParams::linear(paper::SOIL_KN, paper::SOIL_KN / paper::KN_OVER_KS, paper::SOIL_MU),
            wall: ContactParams::linear(paper::SOIL_WALL_KN, paper::SOIL_WALL_KN / paper::KN_OVER_KS, 0.0),
            density: paper::DENSITY,
            packing: None,
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_positive("specimen.width", self.width)?;
        check_positive("specimen.height", self.height)?;
        self.grading.validate()?;
        if !(self.porosity > 0.0 && self.porosity < 1.0) {
            return Err(Error::invalid("specimen.porosity", self.porosity, "0 < porosity < 1"));
        }
        if !(self.grading.dmax < self.width.min(self.height)) {
            return Err(Error::invalid("grading.dmax", self.grading.dmax, "smaller than the box"));
        }
        self.soil.validate("specimen.soil")?;
        self.wall.validate("specimen.wall")?;
        check_positive("specimen.density", self.density)
    }
}

/// A packed specimen.
#[derive(Clone, Debug)]
pub struct Specimen {
    /// The model: soil disks at rest in four walls (bottom, top, left, right), friction on.
    pub model: Model,
    /// The model's four walls.
    pub walls: BoxWalls,
    /// Porosity reached (area based, with the walls' box).
    pub porosity: f64,
    /// Mean overlap of the contacts over the mean radius after packing.
    pub mean_overlap_ratio: f64,
    /// The diameters of the disks.
    pub diameters: Vec<f64>,
    /// Steps the packing took.
    pub steps: u64,
}

/// Group of the soil disks in a specimen.
pub const SOIL: GroupId = GroupId(0);
/// Group of the walls in a specimen.
pub const WALL: GroupId = GroupId(1);

/// Largest mean overlap (relative to the mean radius) a packing may keep: beyond it the
/// porosity was only reached by squeezing disks into each other.
pub const MAX_MEAN_OVERLAP_RATIO: f64 = 0.005;

/// The model skeleton of a soil specimen: groups soil and wall and their pair table.
pub fn soil_groups(cfg: &SpecimenConfig) -> Model {
    let groups = vec![Group { name: "soil".into(), density: cfg.density }, Group { name: "wall".into(), density: 0.0 }];
    let mut pairs = PairTable::new(2);
    pairs.set(SOIL, SOIL, cfg.soil);
    pairs.set(SOIL, WALL, cfg.wall);
    pairs.set(WALL, WALL, cfg.wall);
    Model::new(groups, pairs)
}

/// Draws diameters from the grading until their area fills `(1 - porosity)` of the box.
pub fn draw_diameters(cfg: &SpecimenConfig, rng: &mut Rng) -> Vec<f64> {
    let target = (1.0 - cfg.porosity) * cfg.width * cfg.height;
    let mut area = 0.0;
    let mut out = Vec::new();
    while area < target {
        let d = cfg.grading.diameter(rng.uniform());
        let a = 0.25 * std::f64::consts::PI * d * d;
        // Take the last disk only if it brings the area closer to the target.
        if area + a > target && (area + a - target) > (target - area) {
            break;
        }
        area += a;
        out.push(d);
    }
    out
}

/// Packs a specimen: disks drawn from the grading are placed at random at half size, then
/// grown to full size in stages with friction off and local damping on, and left to settle.
/// Fails with [`Error::NotReached`] if the porosity can only be had with large overlaps.
pub fn pack(cfg: &SpecimenConfig) -> Result<Specimen> {
    cfg.validate()?;
    if let Some(path) = &cfg.packing {
        return from_packing(cfg, path);
    }
    let mut rng = Rng::new(cfg.seed);
    let mut diameters = draw_diameters(cfg, &mut rng);
    // Big disks first makes random placement at half size easy.
    diameters.sort_by(|a, b| b.partial_cmp(a).unwrap());
    let mut m = soil_groups(cfg);
    m.pairs.set(SOIL, SOIL, ContactParams { mu: 0.0, ..cfg.soil });
    let start = 0.5;
    let mut placed: Vec<(f64, f64, f64)> = Vec::new();
    for &d in &diameters {
        let r = 0.5 * d * start;
        let mut tries = 0;
        loop {
            let x = rng.range(r, cfg.width - r);
            let y = rng.range(r, cfg.height - r);
            // Placement is rare enough (once per specimen) for a plain scan of the close ones.
            let clear = placed.iter().all(|&(px, py, pr)| (px - x).powi(2) + (py - y).powi(2) >= (pr + r).powi(2));
            if clear || tries > 2000 {
                placed.push((x, y, r));
                break;
            }
            tries += 1;
        }
    }
    for (&(x, y, _), &d) in placed.iter().zip(&diameters) {
        m.add_disk(vec2(x, y), 0.5 * d, SOIL);
    }
    // Walls long enough to keep touching each other while the specimen dilates.
    let walls = m.add_box_walls(0.0, cfg.width, 0.0, cfg.height, 0.3 * cfg.width.max(cfg.height), WALL)?;
    m.settings.local_damping = paper::LOCAL_DAMPING;
    let full: Vec<f64> = m.particles.radius.clone();
    let mut e = ReferenceEngine::new(&m)?;
    let stages = 20;
    let steps_per_stage = 400;
    for s in 1..=stages {
        let f = start + (1.0 - start) * s as f64 / stages as f64;
        let w = e.world_mut();
        for (r, &rf) in w.particles.radius.iter_mut().zip(&full) {
            *r = rf * f;
        }
        e.run(steps_per_stage)?;
    }
    // Settle: until the kinetic energy is tiny or a step budget is spent.
    let mut settle = 0;
    while settle < 200 {
        e.run(500)?;
        settle += 1;
        if e.world().rms_speed() < 1e-5 {
            break;
        }
    }
    let w = e.world();
    let p = &w.particles;
    let mean_r = p.radius.iter().sum::<f64>() / p.len() as f64;
    let overlaps: Vec<f64> = w
        .contacts
        .keys
        .iter()
        .map(|&k| {
            let (i, j) = crate::contact::store::split_key(k);
            p.radius[i] + p.radius[j] - (p.pos[j] - p.pos[i]).norm()
        })
        .collect();
    let mean_overlap_ratio =
        if overlaps.is_empty() { 0.0 } else { overlaps.iter().sum::<f64>() / overlaps.len() as f64 / mean_r };
    let porosity = 1.0 - p.area() / (cfg.width * cfg.height);
    if mean_overlap_ratio > MAX_MEAN_OVERLAP_RATIO {
        return Err(Error::NotReached {
            what: format!("porosity {}", cfg.porosity),
            detail: format!(
                "the disks only fit with a mean overlap of {:.2}% of their radius (at most {:.2}% allowed); \
                 raise specimen.porosity (frictionless disks of this grading jam near 0.16)",
                100.0 * mean_overlap_ratio,
                100.0 * MAX_MEAN_OVERLAP_RATIO
            ),
            setting: Some("specimen.porosity"),
        });
    }
    let mut model = w.to_model();
    model.pairs.set(SOIL, SOIL, cfg.soil);
    for v in model.particles.vel.iter_mut() {
        *v = vec2(0.0, 0.0);
    }
    model.particles.omega.iter_mut().for_each(|o| *o = 0.0);
    Ok(Specimen { model, walls, porosity, mean_overlap_ratio, diameters, steps: w.step })
}

/// Overlap, as a fraction of the smaller radius, that a packing read from a file may have
/// between two disks. A packing settled under load has some (this project's keep up to
/// about 0.3%); much more is a file in other units or with disks twice over, and would
/// start the run with energy that throws the disks apart.
pub const PACKING_OVERLAP_TOLERANCE: f64 = 0.05;

/// A specimen from the packing file `path`: its disks at rest in four walls at their
/// bounding box, with `cfg`'s contacts and density.
pub fn from_packing(cfg: &SpecimenConfig, path: &str) -> Result<Specimen> {
    let disks = crate::packing::read_packing(path)?;
    if let Some((i, j, overlap)) = crate::packing::first_overlap(&disks, PACKING_OVERLAP_TOLERANCE) {
        return Err(Error::invalid(
            "specimen.packing",
            path,
            format!(
                "a packing whose disks at most touch: those on rows {} and {} overlap by {overlap:.3e} m, more than \
                 {PACKING_OVERLAP_TOLERANCE} of the smaller radius",
                i + 2,
                j + 2
            ),
        ));
    }
    let (mut lo, mut hi) = (vec2(f64::INFINITY, f64::INFINITY), vec2(f64::NEG_INFINITY, f64::NEG_INFINITY));
    for d in &disks {
        lo = vec2(lo.x.min(d.x - d.r), lo.y.min(d.y - d.r));
        hi = vec2(hi.x.max(d.x + d.r), hi.y.max(d.y + d.r));
    }
    let mut model = soil_groups(cfg);
    for d in &disks {
        model.add_disk(vec2(d.x, d.y), d.r, SOIL);
    }
    let (w, h) = (hi.x - lo.x, hi.y - lo.y);
    let walls = model.add_box_walls(lo.x, hi.x, lo.y, hi.y, 0.3 * w.max(h), WALL)?;
    model.settings.local_damping = paper::LOCAL_DAMPING;
    let porosity = 1.0 - model.particles.area() / (w * h);
    let diameters = disks.iter().map(|d| 2.0 * d.r).collect();
    Ok(Specimen { model, walls, porosity, mean_overlap_ratio: 0.0, diameters, steps: 0 })
}
