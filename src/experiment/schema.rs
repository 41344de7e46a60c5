//! The experiment file: what the TOML holds, and how it changes a lab test's preset. Every
//! key is optional but `test`; what is not given keeps the preset's value. Unknown keys are
//! errors (`deny_unknown_fields`), so a misspelt key never silently does nothing.

use serde::Deserialize;

use crate::engine::EngineKind;
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::FrictionConfig;
use crate::lab::bag_tensile::TensileConfig;
use crate::lab::soil_biaxial::{BiaxialConfig, Loading};
use crate::lab::soilbag::{SoilPhi, SoilbagConfig};
use crate::lab::soilbag_wall::SoilbagWallConfig;
use crate::lab::specimen::{FractalGrading, SpecimenConfig};
use crate::lab::stacked_shear::StackedShearConfig;
use crate::lab::{Preset, TestKind};
use crate::model::{BondParams, ContactParams};

/// The whole file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Which test.
    pub test: TestKind,
    /// The preset the keys below change (default `paper`).
    pub preset: Option<Preset>,
    /// Free text.
    pub description: Option<String>,
    /// `reference` or `rapier` (default: the preset's, `reference`).
    pub engine: Option<EngineKind>,
    /// Seed of the soil packing (soil tests only).
    pub seed: Option<u64>,
    /// Run the cases (pressures, sweep points) in parallel threads (default true).
    pub parallel: Option<bool>,
    /// Where and how results are written.
    pub output: Option<OutputSection>,
    /// Parameter sweeps: dotted keys of this file, each with a list of values; every
    /// combination is a run.
    pub sweep: Option<toml::Table>,
    /// Settings of the soil biaxial test.
    pub soil_biaxial: Option<BiaxialSection>,
    /// Settings of the bag tensile test.
    pub bag_tensile: Option<TensileSection>,
    /// Settings of the bag friction test.
    pub bag_friction: Option<FrictionSection>,
    /// Settings of the soilbag test.
    pub soilbag: Option<SoilbagSection>,
    /// Settings of the stacked-shear test.
    pub stacked_shear: Option<StackedShearSection>,
    /// Settings of the wall of soilbags.
    pub soilbag_wall: Option<SoilbagWallSection>,
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// The results folder (relative to the working directory); `--out` overrides it.
    pub dir: Option<String>,
    /// Seconds of wall time between checkpoints of a long test (default 60; 0 =
    /// at every record).
    pub checkpoint_seconds: Option<f64>,
}

/// Linear contact parameters.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    pub kn: Option<f64>,
    pub ks: Option<f64>,
    pub mu: Option<f64>,
    pub normal_damping: Option<f64>,
    pub shear_damping: Option<f64>,
}

/// Contact bond parameters.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondSection {
    pub kn: Option<f64>,
    pub ks: Option<f64>,
    pub tensile_strength: Option<f64>,
    pub shear_strength: Option<f64>,
}

/// The fractal grading.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradingSection {
    pub dmin: Option<f64>,
    pub dmax: Option<f64>,
    pub dimension: Option<f64>,
}

/// A soil specimen.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSection {
    pub width: Option<f64>,
    pub height: Option<f64>,
    pub porosity: Option<f64>,
    pub density: Option<f64>,
    /// The packing's random seed.
    pub seed: Option<u64>,
    /// A packing CSV to start from (path relative to the working directory).
    pub packing: Option<String>,
    pub grading: Option<GradingSection>,
    /// Soil-soil contacts.
    pub soil: Option<ContactSection>,
    /// Soil-wall contacts.
    pub wall: Option<ContactSection>,
}

/// Biaxial loading.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadingSection {
    pub strain_rate: Option<f64>,
    pub servo_alpha: Option<f64>,
    pub servo_max_speed: Option<f64>,
    /// Integral time of the servo (s); 0: proportional only.
    pub servo_integral_time: Option<f64>,
    pub local_damping: Option<f64>,
    pub consolidation_local_damping: Option<f64>,
    pub consolidation_tolerance: Option<f64>,
    pub max_consolidation_steps: Option<u64>,
    pub record_strain: Option<f64>,
}

/// `[soil_biaxial]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BiaxialSection {
    pub specimen: Option<SpecimenSection>,
    pub confining_kpa: Option<Vec<f64>>,
    pub final_strain: Option<f64>,
    pub residual_window: Option<f64>,
    pub contact_damping: Option<f64>,
    pub loading: Option<LoadingSection>,
}

/// `[bag_tensile]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensileSection {
    pub length: Option<f64>,
    pub disk_radius: Option<f64>,
    pub spacing: Option<BagSpacing>,
    pub bond: Option<BondSection>,
    pub pull_speed: Option<f64>,
    pub record_strain_interval: Option<f64>,
    pub post_break_strain: Option<f64>,
    pub local_damping: Option<f64>,
}

/// `[bag_friction]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSection {
    pub disk_radius: Option<f64>,
    pub bond: Option<BondSection>,
    pub bag_types: Option<Vec<BagSpacing>>,
    pub normal_forces: Option<Vec<f64>>,
    pub interface_mu: Option<f64>,
    pub upper_spacings: Option<usize>,
    pub margin_spacings: Option<usize>,
    pub push_speed: Option<f64>,
    pub push_spacings: Option<f64>,
    pub settle_steps: Option<u64>,
    pub curve_points: Option<u64>,
    pub local_damping: Option<f64>,
    /// Worker threads of its runs (0: the machine's); run context, not configuration.
    pub threads: Option<usize>,
}

/// `[soilbag]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilbagSection {
    pub bag_b: Option<f64>,
    pub bag_h: Option<f64>,
    pub corner_radius: Option<f64>,
    pub bag_disk_radius: Option<f64>,
    pub bag_spacing: Option<BagSpacing>,
    pub bond: Option<BondSection>,
    pub with_bag: Option<bool>,
    /// The soil; its width and height follow from the bag.
    pub soil: Option<SpecimenSection>,
    pub confining_kpa: Option<Vec<f64>>,
    pub loading: Option<LoadingSection>,
    pub max_strain: Option<f64>,
    pub post_break_strain: Option<f64>,
    pub strength_window: Option<f64>,
    pub snapshot_strain: Option<f64>,
    pub density_scaling: Option<bool>,
    /// Critical damping ratio of dashpots on every disk pair (0: none); walls stay elastic.
    pub contact_damping: Option<f64>,
    pub phi_deg: Option<f64>,
    /// The soil's friction angle per pressure, for the theory lines (b)-(d).
    pub soil_phi: Option<Vec<SoilPhi>>,
    /// Also run the same soil without a bag, to 15% strain, for Fig. 8's contrast.
    pub contrast: Option<bool>,
}

/// `[stacked_shear]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackedShearSection {
    /// Each bag, its soil and the loading's servo and damping.
    pub bag: Option<StackBagSection>,
    pub bag_types: Option<Vec<BagSpacing>>,
    pub sigma_v_kpa: Option<Vec<f64>>,
    pub interface_mu: Option<f64>,
    pub platen_mu: Option<f64>,
    pub shear_speed: Option<f64>,
    pub shear_local_damping: Option<f64>,
    pub max_shear_displacement: Option<f64>,
    pub record_displacement: Option<f64>,
    pub peak_window: Option<f64>,
}

/// `[soilbag_wall]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilbagWallSection {
    /// Each bag, its soil and the loading's servo and damping.
    pub bag: Option<StackBagSection>,
    pub bag_spacing: Option<BagSpacing>,
    pub rows: Option<usize>,
    pub columns: Option<usize>,
    pub sigma_v_kpa: Option<Vec<f64>>,
    pub interface_mu: Option<f64>,
    pub platen_mu: Option<f64>,
    pub record_steps: Option<u64>,
}

/// `[stacked_shear.bag]` and `[soilbag_wall.bag]`: the keys of `[soilbag]` that shape one bag
/// of the stack or the wall.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackBagSection {
    pub bag_b: Option<f64>,
    pub bag_h: Option<f64>,
    pub corner_radius: Option<f64>,
    pub bag_disk_radius: Option<f64>,
    pub bond: Option<BondSection>,
    /// The soil; its width and height follow from the bag.
    pub soil: Option<SpecimenSection>,
    pub loading: Option<LoadingSection>,
    pub density_scaling: Option<bool>,
    /// Critical damping ratio of dashpots on every disk pair (0: none); walls stay elastic.
    pub contact_damping: Option<f64>,
}

/// Sets `$dst` to the value of `$src` if it is given.
macro_rules! set {
    ($dst:expr, $src:expr) => {
        if let Some(v) = $src.clone() {
            $dst = v;
        }
    };
}

impl ContactSection {
    fn apply(&self, c: &mut ContactParams) {
        set!(c.kn, self.kn);
        set!(c.ks, self.ks);
        set!(c.mu, self.mu);
        set!(c.normal_damping, self.normal_damping);
        set!(c.shear_damping, self.shear_damping);
    }
}

impl BondSection {
    fn apply(&self, b: &mut BondParams) {
        set!(b.kn, self.kn);
        set!(b.ks, self.ks);
        set!(b.tensile_strength, self.tensile_strength);
        set!(b.shear_strength, self.shear_strength);
    }
}

impl GradingSection {
    fn apply(&self, g: &mut FractalGrading) {
        set!(g.dmin, self.dmin);
        set!(g.dmax, self.dmax);
        set!(g.dimension, self.dimension);
    }
}

impl SpecimenSection {
    fn apply(&self, s: &mut SpecimenConfig) {
        set!(s.width, self.width);
        set!(s.height, self.height);
        set!(s.porosity, self.porosity);
        set!(s.density, self.density);
        set!(s.seed, self.seed);
        if let Some(p) = &self.packing {
            s.packing = Some(p.clone());
        }
        if let Some(g) = &self.grading {
            g.apply(&mut s.grading);
        }
        if let Some(c) = &self.soil {
            c.apply(&mut s.soil);
        }
        if let Some(c) = &self.wall {
            c.apply(&mut s.wall);
        }
    }
}

impl LoadingSection {
    fn apply(&self, l: &mut Loading) {
        set!(l.strain_rate, self.strain_rate);
        set!(l.servo_alpha, self.servo_alpha);
        set!(l.servo_max_speed, self.servo_max_speed);
        if let Some(ti) = self.servo_integral_time {
            l.servo_integral_time = (ti != 0.0).then_some(ti);
        }
        set!(l.local_damping, self.local_damping);
        if let Some(a) = self.consolidation_local_damping {
            l.consolidation_local_damping = Some(a);
        }
        set!(l.consolidation_tolerance, self.consolidation_tolerance);
        set!(l.max_consolidation_steps, self.max_consolidation_steps);
        set!(l.record_strain, self.record_strain);
    }
}

impl BiaxialSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut BiaxialConfig) {
        if let Some(s) = &self.specimen {
            s.apply(&mut c.specimen);
        }
        set!(c.confining_kpa, self.confining_kpa);
        set!(c.final_strain, self.final_strain);
        set!(c.residual_window, self.residual_window);
        set!(c.contact_damping, self.contact_damping);
        if let Some(l) = &self.loading {
            l.apply(&mut c.loading);
        }
    }
}

impl TensileSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut TensileConfig) {
        set!(c.length, self.length);
        set!(c.disk_radius, self.disk_radius);
        set!(c.spacing, self.spacing);
        if let Some(b) = &self.bond {
            b.apply(&mut c.bond);
        }
        set!(c.pull_speed, self.pull_speed);
        set!(c.record_strain_interval, self.record_strain_interval);
        set!(c.post_break_strain, self.post_break_strain);
        set!(c.local_damping, self.local_damping);
    }
}

impl FrictionSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut FrictionConfig) {
        set!(c.disk_radius, self.disk_radius);
        if let Some(b) = &self.bond {
            b.apply(&mut c.bond);
        }
        set!(c.bag_types, self.bag_types);
        set!(c.normal_forces, self.normal_forces);
        set!(c.interface_mu, self.interface_mu);
        set!(c.upper_spacings, self.upper_spacings);
        set!(c.margin_spacings, self.margin_spacings);
        set!(c.push_speed, self.push_speed);
        set!(c.push_spacings, self.push_spacings);
        set!(c.settle_steps, self.settle_steps);
        set!(c.curve_points, self.curve_points);
        set!(c.local_damping, self.local_damping);
    }
}

impl StackedShearSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut StackedShearConfig) {
        if let Some(b) = &self.bag {
            b.apply(&mut c.bag);
        }
        set!(c.bag_types, self.bag_types);
        set!(c.sigma_v_kpa, self.sigma_v_kpa);
        set!(c.interface_mu, self.interface_mu);
        set!(c.platen_mu, self.platen_mu);
        set!(c.shear_speed, self.shear_speed);
        set!(c.shear_local_damping, self.shear_local_damping);
        set!(c.max_shear_displacement, self.max_shear_displacement);
        set!(c.record_displacement, self.record_displacement);
        set!(c.peak_window, self.peak_window);
    }
}

impl SoilbagWallSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut SoilbagWallConfig) {
        if let Some(b) = &self.bag {
            b.apply(&mut c.bag);
        }
        set!(c.bag.bag_spacing, self.bag_spacing);
        set!(c.rows, self.rows);
        set!(c.columns, self.columns);
        set!(c.sigma_v_kpa, self.sigma_v_kpa);
        set!(c.interface_mu, self.interface_mu);
        set!(c.platen_mu, self.platen_mu);
        set!(c.record_steps, self.record_steps);
    }
}

impl StackBagSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut SoilbagConfig) {
        set!(c.bag_b, self.bag_b);
        set!(c.bag_h, self.bag_h);
        set!(c.corner_radius, self.corner_radius);
        set!(c.bag_disk_radius, self.bag_disk_radius);
        if let Some(b) = &self.bond {
            b.apply(&mut c.bond);
        }
        if let Some(s) = &self.soil {
            s.apply(&mut c.soil);
        }
        if let Some(l) = &self.loading {
            l.apply(&mut c.loading);
        }
        set!(c.density_scaling, self.density_scaling);
        set!(c.contact_damping, self.contact_damping);
    }
}

impl SoilbagSection {
    /// Changes `c` by the keys given.
    pub fn apply(&self, c: &mut SoilbagConfig) {
        set!(c.bag_b, self.bag_b);
        set!(c.bag_h, self.bag_h);
        set!(c.corner_radius, self.corner_radius);
        set!(c.bag_disk_radius, self.bag_disk_radius);
        set!(c.bag_spacing, self.bag_spacing);
        if let Some(b) = &self.bond {
            b.apply(&mut c.bond);
        }
        set!(c.with_bag, self.with_bag);
        if let Some(s) = &self.soil {
            s.apply(&mut c.soil);
        }
        set!(c.confining_kpa, self.confining_kpa);
        if let Some(l) = &self.loading {
            l.apply(&mut c.loading);
        }
        set!(c.max_strain, self.max_strain);
        set!(c.post_break_strain, self.post_break_strain);
        set!(c.strength_window, self.strength_window);
        set!(c.snapshot_strain, self.snapshot_strain);
        set!(c.density_scaling, self.density_scaling);
        set!(c.contact_damping, self.contact_damping);
        set!(c.phi_deg, self.phi_deg);
        set!(c.soil_phi, self.soil_phi);
    }
}
