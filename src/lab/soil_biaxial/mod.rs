//! The soil biaxial test (docs/MODEL.md §4.1, paper §2.1, Figs. 1-3): isotropic
//! consolidation to the confining pressure by servo-controlled walls, then compression at a
//! constant axial strain rate with the side walls held at the confining pressure; the s-t
//! fit of the strengths at several pressures gives the friction angle.
//!
//! The test in files of one job each: the configuration and presets here, what it records
//! and gives in [`result`], the runs and the fit in [`run`], the summary in [`summary`], the
//! figures in [`figures`], and the test as the campaign and the experiments run it in
//! [`test`].

pub mod figures;
pub mod result;
pub mod run;
pub mod summary;
pub mod test;

pub use figures::write_biaxial_outputs;
pub use result::{BiaxialCurve, BiaxialRecord, BiaxialResult, BiaxialRow};
pub use run::{consolidated_specimen, plan_biaxial, run_biaxial, run_pressure};
pub use summary::{BiaxialSummary, PhiWindow};
pub use test::SoilBiaxial;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::compression::Loading;
use crate::lab::plan::{most_radius_per_step, refuse_certainly_too_fast};
use crate::lab::specimen::{soil_groups, SpecimenConfig, SOIL};
use crate::model::{PairTable, Settings};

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
    /// Further strain ranges `[from, to]` over which the summary gives the mobilised
    /// friction angle at each pressure and its fit (`phi_windows` there): the soilbag's
    /// strain at its first break, say, beside the paper's end of test.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phi_windows: Vec<StrainWindow>,
    /// Loading settings.
    pub loading: Loading,
    /// Critical damping ratio of viscous dashpots on every grain pair, normal and shear (0:
    /// none, the paper's model), as the soilbag test's `contact_damping`; the walls'
    /// contacts stay elastic. Left out of the JSON when zero, so that configurations'
    /// fingerprints stay those of committed runs.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub contact_damping: f64,
    /// Engine.
    pub engine: EngineKind,
}

/// Whether a ratio is off.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A range of axial strain.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrainWindow {
    /// Its start.
    pub from: f64,
    /// Its end.
    pub to: f64,
}

/// The strain range of the paper's end of test (15%), where its friction angle is read.
pub const PAPER_WINDOW: StrainWindow = StrainWindow { from: 0.13, to: 0.15 };

/// The soilbag's axial strain at its first break in the quasi-static study (0.36-0.42 at
/// 25-100 kPa): the range whose friction angle the theory lines (b)-(d) take.
pub const BAG_BREAK_WINDOW: StrainWindow = StrainWindow { from: 0.35, to: 0.42 };

/// The last 0.02 of [`BAG_BREAK_WINDOW`], the width of the residual window: the window's
/// own effect on the angle.
pub const BAG_BREAK_TAIL: StrainWindow = StrainWindow { from: 0.40, to: 0.42 };

impl BiaxialConfig {
    /// The paper's test: 0.1 x 0.2 m specimen, porosity 0.16, 25/50/75/100 kPa, loaded as
    /// the paper soilbag is (its quasi-static setting: dashpots, no local damping, 0.125 /s)
    /// to 45% strain, past the bag's strain at its first break; the friction angle is read
    /// at the paper's 15%, over the bag's range, and over the last 2% of that range.
    pub fn paper(engine: EngineKind) -> Self {
        let mut loading = Loading::standard();
        loading.local_damping = 0.0;
        loading.consolidation_local_damping = Some(crate::paper::LOCAL_DAMPING);
        loading.strain_rate = crate::lab::soilbag::PAPER_STRAIN_RATE;
        // At 0.2 /s a proportional servo lagged the dilating specimen by up to 7.6% of 25 kPa;
        // the soilbag's integral term holds sigma2 within 2%.
        loading.servo_integral_time = Some(crate::lab::soilbag::SERVO_INTEGRAL_TIME);
        BiaxialConfig {
            preset: "paper".into(),
            specimen: SpecimenConfig::paper(),
            confining_kpa: vec![25.0, 50.0, 75.0, 100.0],
            final_strain: 0.45,
            residual_window: 0.02,
            phi_windows: vec![PAPER_WINDOW, BAG_BREAK_WINDOW, BAG_BREAK_TAIL],
            loading,
            contact_damping: crate::lab::soilbag::PAPER_CONTACT_DAMPING,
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
        c.phi_windows.clear();
        c.loading.strain_rate = 0.2;
        c.loading.record_strain = 0.005;
        c
    }
    /// Puts `contact_damping`'s dashpots on the grain pairs of `pairs`, the specimen's
    /// table; the walls' contacts stay elastic.
    pub fn damp_grain_pairs(&self, pairs: &mut PairTable) {
        let d = self.contact_damping;
        if d > 0.0 {
            let mut c = *pairs.get(SOIL, SOIL);
            (c.normal_damping, c.shear_damping) = (d, d);
            pairs.set(SOIL, SOIL, c);
        }
    }

    /// Refuses, from the configuration alone, a loading certainly too fast for the time
    /// step ([`crate::lab::plan::most_radius_per_step`]): the packed specimen stands
    /// `specimen.height` high between its platens, and its disks set the step. A packing
    /// file sets its own box, so its specimen is only checked as built.
    pub fn check_loading_speed(&self) -> Result<()> {
        if self.specimen.packing.is_some() {
            return Ok(());
        }
        let mut pairs = soil_groups(&self.specimen).pairs;
        self.damp_grain_pairs(&mut pairs);
        let safety = Settings::default().safety;
        let radius_per_step = most_radius_per_step(&pairs, SOIL, self.specimen.density, safety);
        refuse_certainly_too_fast(&self.loading.wall_speeds(self.specimen.height), radius_per_step)
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        self.specimen.validate()?;
        self.loading.validate()?;
        if self.confining_kpa.is_empty() {
            return Err(Error::invalid("confining_kpa", "[]", "at least one pressure"));
        }
        for (k, p) in self.confining_kpa.iter().enumerate() {
            crate::lab::specimen::check_confining(format!("confining_kpa[{k}]"), *p, self.specimen.soil.kn)?;
        }
        if !(self.final_strain > 0.0 && self.final_strain < 0.5) {
            return Err(Error::invalid("final_strain", self.final_strain, "0 < strain < 0.5"));
        }
        if !(self.contact_damping >= 0.0 && self.contact_damping < 1.0) {
            return Err(Error::invalid("contact_damping", self.contact_damping, "0 <= ratio < 1"));
        }
        if !(self.residual_window > 0.0 && self.residual_window < self.final_strain) {
            return Err(Error::invalid("residual_window", self.residual_window, "0 < window < final_strain"));
        }
        for (k, &StrainWindow { from, to }) in self.phi_windows.iter().enumerate() {
            if !(from >= 0.0 && from < to && to <= self.final_strain) {
                return Err(Error::invalid(
                    format!("phi_windows[{k}]"),
                    format!("[{from}, {to}]"),
                    "0 <= from < to <= final_strain",
                ));
            }
        }
        Ok(())
    }
}
