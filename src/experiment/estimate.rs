//! What an experiment will do, measured before it runs: each run's cases with their disks,
//! time step, steps and expected time on this machine (see [`crate::lab::plan`]), or the
//! first setting that cannot run, located in the file.

use super::run::run_error;
use super::{Experiment, ExperimentError, Point};
use crate::engine::EngineKind;
use crate::lab::plan::{estimate, reset_peak_memory, CaseEstimate, CasePlan};
use crate::lab::{dispatch, LabTest, TestKind, TestVisitor};

/// One run of an experiment (a sweep point, or the whole file) and its cases' estimates.
#[derive(Clone, Debug)]
pub struct RunEstimate {
    /// The sweep point (`key=value,...`; empty without a sweep).
    pub label: String,
    /// The engine it runs on.
    pub engine: EngineKind,
    /// Its cases.
    pub cases: Vec<CaseEstimate>,
}

/// The cases of one run of an experiment of test `test`, and the engine they run on.
pub fn plan_point(test: TestKind, point: &Point) -> crate::Result<(EngineKind, Vec<CasePlan>)> {
    struct Plan<'a>(&'a Point);
    impl TestVisitor for Plan<'_> {
        type Output = crate::Result<(EngineKind, Vec<CasePlan>)>;
        fn visit<T: LabTest>(self) -> Self::Output {
            let cfg = self.0.config::<T>()?;
            Ok((T::engine(&cfg), T::plan(&cfg)?))
        }
    }
    dispatch(test, Plan(point))
}

/// Where [`estimate_experiment`] is, for a caller that shows it (building a scene can take
/// minutes).
#[derive(Clone, Copy, Debug)]
pub enum EstimateStep<'a> {
    /// Building the scenes of a run's cases (a packing may take a while).
    Building(&'a Point),
    /// Timing a case's scene for a few hundred steps.
    Timing(&'a Point, &'a CasePlan),
    /// A run's estimate, made.
    Done(&'a RunEstimate),
}

/// Builds every case of every run of `exp` and times a few steps of each; `each` sees
/// every step as it starts, and every run's estimate as soon as it is made.
pub fn estimate_experiment(
    exp: &Experiment,
    mut each: impl FnMut(EstimateStep<'_>),
) -> Result<Vec<RunEstimate>, ExperimentError> {
    let mut out = Vec::with_capacity(exp.points.len());
    for p in &exp.points {
        let fail = |e| run_error(exp, Some(p), e);
        reset_peak_memory();
        each(EstimateStep::Building(p));
        let (engine, plans) = plan_point(exp.test(), p).map_err(fail)?;
        let cases = plans
            .iter()
            .map(|c| {
                each(EstimateStep::Timing(p, c));
                estimate(c, engine)
            })
            .collect::<crate::Result<Vec<_>>>()
            .map_err(fail)?;
        let run = RunEstimate { label: p.label.clone(), engine, cases };
        each(EstimateStep::Done(&run));
        out.push(run);
    }
    Ok(out)
}
