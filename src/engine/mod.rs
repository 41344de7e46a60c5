//! Two engines, one trait: [`ReferenceEngine`] (hand-written) and [`RapierEngine`]
//! (rapier2d-f64). Both start from a [`Model`], keep their state in a [`World`] and
//! compute forces with the same force layer; they differ in neighbour search and
//! integration.

mod isa;
pub mod rapier;
mod reference;

pub use isa::Isa;
pub use rapier::RapierEngine;
pub use reference::ReferenceEngine;

use crate::dynamics::{StageTimes, World};
use crate::error::Result;
use crate::model::Model;

/// Which engine to run.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The hand-written reference solver.
    Reference,
    /// The Rapier-based engine.
    Rapier,
}

impl EngineKind {
    /// The engine every command and experiment file runs when none is named: the Rapier
    /// engine, the project's physics library (the reference engine gives the same bits,
    /// faster).
    pub const DEFAULT: EngineKind = EngineKind::Rapier;

    /// The name used on command lines and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Reference => "reference",
            EngineKind::Rapier => "rapier",
        }
    }

    /// Parses `reference` or `rapier`.
    pub fn parse(s: &str) -> Result<EngineKind> {
        match s {
            "reference" => Ok(EngineKind::Reference),
            "rapier" => Ok(EngineKind::Rapier),
            _ => Err(crate::Error::invalid("engine", s, "reference or rapier")),
        }
    }

    /// An engine of this kind that continues `world` (e.g. restored from a checkpoint); both
    /// engines select contacts by their gap and keep them sorted, so the run goes on with
    /// the same bits whatever neighbour lists the original engine had.
    pub fn resume(self, world: World) -> Box<dyn Engine> {
        match self {
            EngineKind::Reference => Box::new(ReferenceEngine::from_world(world)),
            EngineKind::Rapier => Box::new(RapierEngine::from_world(world)),
        }
    }

    /// Builds the engine of this kind for `model`.
    pub fn build(self, model: &Model) -> Result<Box<dyn Engine>> {
        Ok(match self {
            EngineKind::Reference => Box::new(ReferenceEngine::new(model)?),
            EngineKind::Rapier => Box::new(RapierEngine::new(model)?),
        })
    }
}

/// A solver of the model: advances the [`World`] step by step.
pub trait Engine: Send {
    /// Which engine this is.
    fn kind(&self) -> EngineKind;

    /// The current state.
    fn world(&self) -> &World;

    /// The state, to change wall controls, external forces, pair parameters, or disks'
    /// positions, velocities, radii and masses between steps; every engine takes the changes
    /// up before its next step.
    fn world_mut(&mut self) -> &mut World;

    /// Advances one time step.
    fn step(&mut self) -> Result<()>;

    /// Advances `n` steps.
    fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Starts (`true`, from zero) or stops timing the steps' stages.
    fn time_stages(&mut self, on: bool);

    /// The stages' times since timing started, if it is on.
    fn stage_times(&self) -> Option<&StageTimes>;
}
