//! Where a step's time goes, stage by stage: what `soilbag bench --stages` prints, as
//! Rapier's counters do. Off unless an engine is asked to time its stages
//! (`Engine::time_stages`); then each stage's end reads the clock once.

use std::time::{Duration, Instant};

/// The time each stage of the steps took, in the order the stages first ran.
#[derive(Clone, Debug, Default)]
pub struct StageTimes {
    stages: Vec<(&'static str, Duration)>,
    /// Steps timed.
    pub steps: u64,
    last: Option<Instant>,
}

impl StageTimes {
    /// Starts a step's clock.
    #[inline]
    pub(crate) fn start(&mut self) {
        self.last = Some(Instant::now());
    }

    /// Ends the stage `name`: the time since the last stage's end (or the step's start) is
    /// its.
    #[inline]
    pub(crate) fn lap(&mut self, name: &'static str) {
        let now = Instant::now();
        let took = self.last.map_or(Duration::ZERO, |t| now - t);
        self.last = Some(now);
        match self.stages.iter_mut().find(|s| s.0 == name) {
            Some(s) => s.1 += took,
            None => self.stages.push((name, took)),
        }
    }

    /// Ends a step.
    #[inline]
    pub(crate) fn end_step(&mut self) {
        self.steps += 1;
    }

    /// Each stage's mean time per step (s), in the order the stages first ran.
    pub fn per_step(&self) -> Vec<(&'static str, f64)> {
        let n = self.steps.max(1) as f64;
        self.stages.iter().map(|(name, d)| (*name, d.as_secs_f64() / n)).collect()
    }
}

/// Ends stage `$name` of `$t` (an `Option<&mut StageTimes>` or `Option<StageTimes>`), if
/// stages are timed.
macro_rules! lap {
    ($t:expr, $name:expr) => {
        if let Some(t) = $t.as_mut() {
            t.lap($name);
        }
    };
}
pub(crate) use lap;
