//! How a specimen is loaded: the loading law of the biaxial apparatus (servo, strain rate,
//! damping, records) and the isotropic consolidation by servo-controlled walls that every
//! test of a bag starts with.

use serde::{Deserialize, Serialize};

use crate::dynamics::World;
use crate::engine::Engine;
use crate::error::{check_positive, Error, Result};
use crate::lab::plan::WallSpeed;
use crate::model::{Servo, WallControl};
use crate::paper;

/// The strain rates (1/s) of the bundled experiment files' compressions, slowest and
/// fastest: the quasi-static study's 0.05 and the quick preset's 1.
pub const QUASI_STATIC_STRAIN_RATES: (f64, f64) = (0.05, 1.0);

/// A strain rate (1/s) ten times the fastest bundled one: above it a run is accepted (it may
/// be meant as a dynamic test) with a warning that it is not quasi-static.
pub const FAR_ABOVE_QUASI_STATIC: f64 = 10.0;

/// How to load a specimen in the biaxial apparatus (shared by the soil and soilbag tests, and the servo of the tests of several bags).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Loading {
    /// Axial strain rate of the compression (1/s); each platen moves at `rate H0 / 2`.
    pub strain_rate: f64,
    /// Servo gain factor `alpha_s` (0 < alpha <= 1).
    pub servo_alpha: f64,
    /// Largest servo wall speed (m/s).
    pub servo_max_speed: f64,
    /// Integral time of the servo (s), which removes a proportional servo's lag behind a
    /// wall that must keep moving; `None` (0 in an experiment file): proportional only, as
    /// in PFC.
    #[serde(default, deserialize_with = "zero_is_none")]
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

/// An optional time where 0 means none (an experiment file has no `None`).
fn zero_is_none<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<f64>, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.filter(|&t| t != 0.0))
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

    /// A warning when the strain rate is far above quasi-static loading (more than
    /// [`FAR_ABOVE_QUASI_STATIC`] /s), naming `key` (the field's dotted path in the file),
    /// the value and the quasi-static range; `None` otherwise.
    pub fn rate_warning(&self, key: &str) -> Option<String> {
        (self.strain_rate > FAR_ABOVE_QUASI_STATIC).then(|| {
            format!(
                "{key} = {} /s is far above quasi-static loading: the bundled files compress at {} to {} /s (docs/MODEL.md \
                 §4.4 tells how the strength depends on the rate), and above {FAR_ABOVE_QUASI_STATIC} /s inertia and the dashpots carry much of \
                 the stress; the results are not those of a quasi-static test",
                self.strain_rate, QUASI_STATIC_STRAIN_RATES.0, QUASI_STATIC_STRAIN_RATES.1
            )
        })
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

    /// The speed of each platen (m/s) of a specimen `h0` high: they close at the strain
    /// rate, so each moves at half of it.
    pub fn platen_speed(&self, h0: f64) -> f64 {
        0.5 * self.strain_rate * h0
    }

    /// The settings that move walls, with the speeds they give a specimen `h0` high: the
    /// platens' and the servo's most.
    pub fn wall_speeds(&self, h0: f64) -> Vec<WallSpeed> {
        vec![
            WallSpeed { field: "loading.strain_rate", value: self.strain_rate, speed: self.platen_speed(h0) },
            WallSpeed { field: "loading.servo_max_speed", value: self.servo_max_speed, speed: self.servo_max_speed },
        ]
    }
}

/// Consolidation checks the walls every this many steps.
pub const CONSOLIDATION_CHECK_STEPS: u64 = 200;

/// Consolidation is settled only while the disks' rms speed is below this (m/s).
pub const SETTLED_RMS_SPEED: f64 = 1e-3;

/// Consolidation ends after this many settled checks in a row.
pub const SETTLED_CHECKS: u32 = 5;

/// Consolidates `engine`'s specimen isotropically to `target` (Pa): gives each wall its
/// servo control and runs until every wall's stress is settled at the target: every wall
/// within `loading.consolidation_tolerance` and the disks slower than
/// [`SETTLED_RMS_SPEED`] on average, at [`SETTLED_CHECKS`] checks in a row, one every
/// [`CONSOLIDATION_CHECK_STEPS`] steps. `watch` sees the world and the steps so far at
/// every check, and stops the consolidation with its error (a test's own reason to give
/// up, or nothing: `&mut |_, _| Ok(())`). Returns the steps it took.
pub fn consolidate(
    engine: &mut dyn Engine,
    loading: &Loading,
    target: f64,
    servos: &[(usize, WallControl)],
    watch: &mut dyn FnMut(&World, u64) -> Result<()>,
) -> Result<u64> {
    for &(w, control) in servos {
        engine.world_mut().set_wall_control(w, control);
    }
    let walls: Vec<usize> = servos.iter().map(|s| s.0).collect();
    let start = engine.world().step;
    let mut settled_checks = 0;
    loop {
        engine.run(CONSOLIDATION_CHECK_STEPS)?;
        let w = engine.world();
        watch(w, w.step - start)?;
        let worst = walls.iter().map(|&k| (w.wall_stress(k) - target).abs() / target).fold(0.0, f64::max);
        let rms_speed = w.rms_speed();
        if worst <= loading.consolidation_tolerance && rms_speed < SETTLED_RMS_SPEED {
            settled_checks += 1;
            if settled_checks >= SETTLED_CHECKS {
                return Ok(w.step - start);
            }
        } else {
            settled_checks = 0;
        }
        if w.step - start > loading.max_consolidation_steps {
            return Err(Error::NotReached {
                what: format!("isotropic consolidation to {:.1} kPa", target / 1e3),
                detail: format!(
                    "after {} steps the worst wall is {:.2}% off the target and the disks move at {:.2e} m/s (rms); \
                     raise loading.max_consolidation_steps or loading.servo_max_speed",
                    loading.max_consolidation_steps,
                    100.0 * worst,
                    rms_speed
                ),
                setting: Some("loading.max_consolidation_steps"),
            });
        }
    }
}

/// What to change in the experiment file's section `section` when a compression becomes
/// unstable: its loading.
pub fn stability_advice(section: &str) -> String {
    format!(
        "lower {section}.loading.strain_rate or {section}.loading.servo_max_speed (walls must move much less than a \
         grain radius per step), or raise {section}.loading.local_damping (< 1)"
    )
}
