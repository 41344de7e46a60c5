//! A hook into running lab tests: observers see the simulated state at every record point,
//! so pictures, VTK series, animations and checkpoints come from the same run without the
//! tests knowing what is done with it.

use std::sync::Arc;

use crate::dynamics::World;
use crate::error::Result;

/// The state of a running lab test at one of its record points.
pub struct Frame<'a> {
    /// Test name, its [`crate::lab::LabTest::NAME`]: `soil_biaxial`, `soilbag`, ...
    pub test: &'a str,
    /// Which case of the test: `50kpa`, `nobag_50kpa`, `strip`, `overlapping_fn5` ...
    pub case: &'a str,
    /// The simulated state.
    pub world: &'a World,
    /// Axial strain (tensile strain for the strip, wall travel over spacing for friction).
    pub strain: f64,
    /// Major principal (or axial) stress, kPa; 0 where the test has none.
    pub sigma1_kpa: f64,
    /// Minor principal (confining) stress, kPa; 0 where the test has none.
    pub sigma2_kpa: f64,
}

/// Something that watches lab tests run. Cases may run in parallel threads, so an observer
/// is shared and keeps any state behind its own lock.
pub trait Observer: Send + Sync {
    /// Called at every record point of every case; an error stops the test.
    fn observe(&self, frame: &Frame<'_>) -> Result<()>;
}

/// The observers of a test's run, in its [`crate::lab::context::RunContext`] (none by
/// default).
#[derive(Clone, Default)]
pub struct Observers(Vec<Arc<dyn Observer>>);

impl Observers {
    /// No observers.
    pub fn none() -> Self {
        Observers::default()
    }

    /// Adds an observer.
    pub fn push(&mut self, o: Arc<dyn Observer>) {
        self.0.push(o);
    }

    /// True if nothing observes.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Shows `frame` to every observer, in the order they were added.
    pub fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        for o in &self.0 {
            o.observe(frame)?;
        }
        Ok(())
    }
}

impl std::fmt::Debug for Observers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Observers({})", self.0.len())
    }
}
