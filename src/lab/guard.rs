//! A check the engines cannot make: a wall fast enough to pass through a disk within one
//! step meets no overlap to report, and the run goes on with nonsense. Watching the walls at
//! the record points (the first comes right after consolidation, before compression starts)
//! catches an absurd loading rate before it does harm.

use crate::error::{Error, Result};
use crate::lab::observe::{Frame, Observer};
use crate::model::WallControl;

/// The largest wall travel per step, as a fraction of the smallest disk radius.
pub const MAX_WALL_STEP_FRACTION: f64 = 0.25;

/// Fails a run whose walls may move more than [`MAX_WALL_STEP_FRACTION`] of the smallest
/// disk radius in one step.
pub struct WallSpeedGuard;

impl Observer for WallSpeedGuard {
    fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        let w = frame.world;
        let dt = w.dt();
        let smallest = w.particles.radius.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1));
        let Some((particle, &r_min)) = smallest else { return Ok(()) };
        for wall in &w.walls {
            let (speed, what) = match wall.control {
                WallControl::Fixed => (0.0, "speed"),
                WallControl::Velocity(v) => (v.norm(), "speed"),
                WallControl::Servo(s) => (s.max_speed, "servo max speed"),
            };
            let travel = speed * dt;
            if travel > MAX_WALL_STEP_FRACTION * r_min {
                return Err(Error::Unstable {
                    particle,
                    step: w.step,
                    time: w.time,
                    what: format!(
                        "wall '{}' may move {travel:.3e} m per step ({what} {speed:.3e} m/s x dt {dt:.3e} s), more than \
                         {MAX_WALL_STEP_FRACTION} of the smallest disk radius {r_min:.3e} m (this particle): disks can \
                         pass through it unseen",
                        wall.name
                    ),
                    hint: format!(
                        "the loading is far too fast for the time step: lower the wall speed below {:.3e} m/s",
                        MAX_WALL_STEP_FRACTION * r_min / dt
                    ),
                });
            }
        }
        Ok(())
    }
}
