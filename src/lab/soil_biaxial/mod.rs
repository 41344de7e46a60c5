//! The soil biaxial test (docs/MODEL.md §4.1, paper §2.1, Figs. 1-3): isotropic
//! consolidation to the confining pressure by servo-controlled walls, then compression at a
//! constant axial strain rate with the side walls held at the confining pressure; the s-t
//! fit of the strengths at several pressures gives the friction angle.
//!
//! The test in files of one job each: the loading, the configuration and presets here, the
//! runs and the fit in [`run`], the summary in [`summary`], the CSV files and figures in
//! [`figures`], and the test as the campaign and the experiments run it in [`test`].

pub mod figures;
pub mod run;
pub mod summary;
pub mod test;

pub use figures::{write_biaxial_outputs, BiaxialRow};
pub use run::{
    consolidated_specimen, map_maybe_parallel, plan_biaxial, run_biaxial, run_pressure, BiaxialCurve, BiaxialRecord,
    BiaxialResult,
};
pub use summary::BiaxialSummary;
pub use test::SoilBiaxial;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{check_positive, Error, Result};
use crate::lab::specimen::SpecimenConfig;
use crate::model::{Servo, WallControl};
use crate::paper;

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
    /// Local damping while the specimen is built and consolidated, if not `local_damping`:
    /// a compression without local damping (contact dashpots only) starts from a specimen
    /// that could settle, since the bag's bonds have no dashpot. Left out of the JSON when
    /// `None`, so that configurations' fingerprints stay those of committed runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consolidation_local_damping: Option<f64>,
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
            consolidation_local_damping: None,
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
        if let Some(a) = self.consolidation_local_damping {
            if !(0.0..1.0).contains(&a) {
                return Err(Error::invalid("loading.consolidation_local_damping", a, "0 <= alpha < 1"));
            }
        }
        check_positive("loading.consolidation_tolerance", self.consolidation_tolerance)?;
        check_positive("loading.record_strain", self.record_strain)
    }

    /// The local damping of the build and the consolidation.
    pub fn consolidation_damping(&self) -> f64 {
        self.consolidation_local_damping.unwrap_or(self.local_damping)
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
            contact_damping: 0.0,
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
        if !(self.contact_damping >= 0.0 && self.contact_damping < 1.0) {
            return Err(Error::invalid("contact_damping", self.contact_damping, "0 <= ratio < 1"));
        }
        if !(self.residual_window > 0.0 && self.residual_window < self.final_strain) {
            return Err(Error::invalid("residual_window", self.residual_window, "0 < window < final_strain"));
        }
        Ok(())
    }
}
