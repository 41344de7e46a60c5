//! The compression driver of the biaxial tests (docs/MODEL.md §4.1, §4.4): build a specimen
//! in four walls, consolidate it isotropically by servo-controlled walls, then move the
//! platens (top and bottom walls) together at a constant axial strain rate while the side
//! walls keep their servo, averaging the wall stresses between record points. It writes the
//! CSV log as it goes, shows every record to the observers, reports progress, saves
//! checkpoints at record points and resumes from them.
//!
//! [`Loading`] ([`loading`]) is how a specimen is loaded: servo, strain rate, damping, and
//! the isotropic consolidation by servo walls, which the tests of several bags share.
//!
//! A test plugs in through [`CompressionTest`]: what it builds, what a record holds, when it
//! records besides the regular strain interval and when it stops.

pub mod loading;

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use loading::{
    consolidate, stability_advice, Loading, CONSOLIDATION_CHECK_STEPS, SETTLED_CHECKS, SETTLED_RMS_SPEED,
};

use super::context::RunContext;
use super::observe::Frame;
use super::plan::{check_wall_speeds, CasePlan};
use crate::dynamics::{EnergyBudget, World};
use crate::engine::{Engine, EngineKind};
use crate::error::{Error, Result};
use crate::math::vec2;
use crate::model::{BoxWalls, Model, WallControl};
use crate::output::{CsvLog, Phase, Progress};

/// A specimen ready for consolidation, as a test builds it.
pub struct Specimen<B> {
    /// The model, with its run settings (local damping, time step).
    pub model: Model,
    /// Its four walls.
    pub walls: BoxWalls,
    /// The servo control every wall gets for the consolidation (the side walls keep it).
    pub servo: WallControl,
    /// The consolidation's target stress (Pa).
    pub target: f64,
    /// What else the test keeps of its build, for [`CompressionTest::start`].
    pub built: B,
}

/// The state of a compression at one step: what a record is made of.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Point {
    /// Compression step (0 at the consolidated state).
    pub step: u64,
    /// Axial strain since the start of compression, `(h0 - h) / h0`.
    pub strain: f64,
    /// Height at the start of compression (m): the distance between the platens.
    pub h0: f64,
    /// Mean of the platens' stresses (Pa), averaged over the steps since the last record
    /// (this step's at the consolidated state).
    pub sigma1: f64,
    /// Mean of the side walls' stresses (Pa), averaged the same way.
    pub sigma2: f64,
    /// The energy budget's change since the consolidated state (docs/MODEL.md §3.6); set at
    /// record points only.
    pub energy: EnergyBudget,
    /// Axial strain per step at the platens' present speed (the loading's rate, or its
    /// slowed rate after [`CompressionTest::slow_down`]).
    pub strain_per_step: f64,
}

/// Where the platens were slowed ([`CompressionTest::slow_down`]): from this compression
/// step on they move at the loading's speed over `divisor`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Slowed {
    /// The compression step of the record that slowed them.
    pub step: u64,
    /// The loading's rate over the slowed rate.
    pub divisor: u32,
}

impl Slowed {
    /// A step count of the full rate from the slowing on, at the slowed rate: `to` is a
    /// step of the full rate's schedule.
    fn stretch(&self, to: u64) -> u64 {
        self.step + to.saturating_sub(self.step) * self.divisor as u64
    }
}

/// How many steps the compression takes and how often it records.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// A record every this many steps.
    pub record_steps: u64,
    /// The compression ends after this many steps at the latest.
    pub max_steps: u64,
}

/// A biaxial test as the driver runs it.
pub trait CompressionTest {
    /// What the test keeps of its build until the consolidated state.
    type Built;
    /// The test's own driver state, checkpointed with the records.
    type State: Serialize + DeserializeOwned + Clone;
    /// One record.
    type Record: Serialize + DeserializeOwned + Copy;
    /// One row of the CSV log, its field names the columns.
    type Row: Serialize + Default;

    /// Builds the specimen (not yet consolidated).
    fn build(&self) -> Result<Specimen<Self::Built>>;
    /// The test's state and first record at the consolidated state (`at.step` 0), reached
    /// after `consolidation_steps`.
    fn start(
        &self,
        built: Self::Built,
        w: &World,
        walls: BoxWalls,
        at: &Point,
        consolidation_steps: u64,
    ) -> (Self::State, Self::Record);
    /// The schedule for a platen speed `v` (m/s each) and time step `dt` (s).
    fn schedule(&self, h0: f64, v: f64, dt: f64) -> Schedule;
    /// Called after every compression step, before the record decision (`at`'s stresses
    /// are not set); may move the last step `stop`. True asks for a record at this step.
    fn after_step(&self, _state: &mut Self::State, _w: &World, _at: &Point, _stop: &mut u64) -> bool {
        false
    }
    /// The record at `at`.
    fn record(&self, state: &Self::State, w: &World, walls: BoxWalls, at: &Point) -> Self::Record;
    /// Called after each record of the compression; may move the last step `stop`.
    fn recorded(&self, _state: &mut Self::State, _record: &Self::Record, _step: u64, _stop: &mut u64) {}
    /// Asked at each record until it answers: `Some(n)` slows the platens to the loading's
    /// rate over `n` from this record on (the soilbag's rate near its first break,
    /// docs/MODEL.md §4.4); records, the last step and [`Point::strain_per_step`] follow.
    fn slow_down(&self, _state: &Self::State, _record: &Self::Record) -> Option<u32> {
        None
    }
    /// The CSV row of a record.
    fn row(&self, record: &Self::Record) -> Self::Row;
    /// sigma1 and sigma2 (kPa) of a record, for the observers.
    fn stresses_kpa(&self, record: &Self::Record) -> (f64, f64);
    /// The status text of a progress line.
    fn status(&self, record: &Self::Record, strain: f64) -> String;
    /// Whether what the test measures is in (the soilbag's first break): a run that
    /// becomes unstable after that ends there with its records instead of failing.
    fn measured(&self, _state: &Self::State) -> bool {
        false
    }
    /// The columns of [`CompressionTest::Row`] that mean nothing for this case and are left
    /// out of its CSV (the bag's for the soil without its bag).
    fn omitted_columns(&self) -> &'static [&'static str] {
        &[]
    }
    /// The strain at which the compression is expected to end, estimated from the records
    /// so far, for the progress bar's 100%; `None`: at the last step of the schedule (or
    /// the one the test has moved it to).
    fn expected_end_strain(&self, _state: &Self::State, _records: &[Self::Record]) -> Option<f64> {
        None
    }
    /// The strain at which the compression is expected to end, estimated before it starts
    /// from what was built, with how it was found; `None`: at the schedule's last step.
    fn planned_end_strain(&self, _built: &Self::Built) -> Option<PlannedEnd> {
        None
    }
}

/// Where a compression is expected to end, estimated before it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedEnd {
    /// The axial strain at the end.
    pub strain: f64,
    /// The strain from which it is expected to run slowed, and the rate's divisor there
    /// ([`CompressionTest::slow_down`]).
    pub slowed_from: Option<(f64, u32)>,
    /// How it was found.
    pub how: String,
}

impl PlannedEnd {
    /// Steps to the end at `strain_per_step` of the full rate.
    pub fn steps(&self, strain_per_step: f64) -> u64 {
        let full = match self.slowed_from {
            Some((from, n)) if from < self.strain => from + (self.strain - from) * n as f64,
            _ => self.strain,
        };
        (full / strain_per_step).ceil() as u64
    }
}

/// What the compression of `test` will do, before it runs (see [`crate::lab::plan`]): the
/// specimen as built, and the steps from the schedule at the built height (consolidation,
/// which runs until the walls settle, is not counted).
pub fn plan_compression<T: CompressionTest>(
    test: &T,
    loading: &Loading,
    label: String,
    progress_label: String,
) -> Result<CasePlan> {
    let Specimen { mut model, walls, built, .. } = test.build()?;
    // Timed as compressed: the run spends most of its steps there, at the loading's local
    // damping (the consolidation's costs more, and lasts 3,800 steps of the paper soil's
    // 2.3 million, 24,000 of the quick soilbag's 157,000).
    model.settings.local_damping = loading.local_damping;
    let world = World::new(&model)?;
    let (dt, h0) = (world.dt(), world.wall_span(walls.left));
    let v = loading.platen_speed(h0);
    let Schedule { max_steps, .. } = test.schedule(h0, v, dt);
    let (steps, steps_note) = match test.planned_end_strain(&built) {
        Some(end) => {
            let steps = end.steps(loading.strain_rate * dt);
            let max = end.slowed_from.map_or(max_steps, |(from, n)| {
                Slowed { step: (from / (loading.strain_rate * dt)) as u64, divisor: n }.stretch(max_steps)
            });
            (steps.min(max), format!("{}; consolidation not counted", end.how))
        }
        None => (max_steps, "to the last strain; consolidation not counted".to_string()),
    };
    Ok(CasePlan { label, progress_label, model, steps, max_steps, steps_note, speeds: loading.wall_speeds(h0) })
}

/// How much the expected end of a compression may move before the progress says so.
const EXPECTED_END_NOTE_CHANGE: f64 = 0.1;

/// The least axial strain between two notes of the expected end (the fit of a noisy
/// tension moves it back and forth).
const EXPECTED_END_NOTE_STRAIN: f64 = 0.02;

/// What a compression runs with, beside the test.
pub struct Drive<'a> {
    /// Test name, for observers and checkpoints (`soil_biaxial`, `soilbag`).
    pub test: &'static str,
    /// The case within the test (`50kpa`), for observers and checkpoints.
    pub case: String,
    /// The label of progress lines.
    pub label: String,
    /// The engine.
    pub engine: EngineKind,
    /// The loading: servo, strain rate, consolidation.
    pub loading: &'a Loading,
    /// Where the CSV log goes, if anywhere.
    pub log: Option<&'a Path>,
    /// Progress, observers and checkpoints of the run.
    pub ctx: &'a RunContext,
}

/// The driver's state at a record point: what a checkpoint keeps beside the `World`.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct DriverState<S, R> {
    walls: BoxWalls,
    h0: f64,
    records: Vec<R>,
    /// The last step, as the test has moved it.
    stop_step: u64,
    /// Compression steps done.
    k: u64,
    test: S,
    /// The energy budget at the consolidated state.
    #[serde(default)]
    energy0: EnergyBudget,
    /// Where the platens were slowed, if they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slowed: Option<Slowed>,
}

/// A finished compression.
pub struct Compressed<T: CompressionTest> {
    /// The engine, at the last step.
    pub engine: Box<dyn Engine>,
    /// The specimen's walls.
    pub walls: BoxWalls,
    /// Height at the start of compression (m).
    pub h0: f64,
    /// The records, the consolidated state first.
    pub records: Vec<T::Record>,
    /// The test's state at the end.
    pub state: T::State,
    /// The schedule the compression ran on.
    pub schedule: Schedule,
    /// Why it ended before its last step, if it became unstable after its measurement
    /// ([`CompressionTest::measured`]).
    pub ended_early: Option<String>,
}

/// A specimen built, consolidated and with its platens set moving: where a compression
/// starts.
pub struct Consolidated<B> {
    /// The engine, at the consolidated state.
    pub engine: Box<dyn Engine>,
    /// The specimen's walls: the platens moving together, the sides on their servo.
    pub walls: BoxWalls,
    /// The consolidated state (`step` 0, the stresses of this step).
    pub at: Point,
    /// What the test kept of its build.
    pub built: B,
    /// Steps of consolidation.
    pub consolidation_steps: u64,
    /// The compression's schedule at the consolidated height.
    pub schedule: Schedule,
}

/// Builds `test`'s specimen on `engine`, consolidates it to its target (at
/// `loading.consolidation_damping()`, which the test's build sets) and sets the platens
/// moving together at `loading.strain_rate` with `loading.local_damping` (the side walls
/// keep their servo); `progress` shows each phase.
pub fn consolidated<T: CompressionTest>(
    test: &T,
    engine: EngineKind,
    loading: &Loading,
    progress: &mut Progress,
) -> Result<Consolidated<T::Built>> {
    progress.phase(Phase::Building);
    progress.note("building the specimen");
    let Specimen { model, walls, servo, target, built } = test.build()?;
    let mut e = engine.build(&model)?;
    // The plan's refusal, on the very scene: before the consolidation, which would run for
    // nothing.
    let w = e.world();
    check_wall_speeds(&w.particles.radius, &loading.wall_speeds(w.wall_span(walls.left)), w.dt())?;
    progress.note(&format!(
        "consolidating {} disks to {:.1} kPa (dt = {:.3e} s)",
        e.world().particles.len(),
        target / 1e3,
        e.world().dt()
    ));
    let servos = walls.all().map(|w| (w, servo));
    progress.phase(Phase::Consolidating);
    let consolidation_steps = consolidate(e.as_mut(), loading, target, &servos, &mut |_, _| Ok(()))?;
    if e.world().settings.local_damping != loading.local_damping {
        e.world_mut().settings.local_damping = loading.local_damping;
    }
    progress.note(&format!("consolidated in {consolidation_steps} steps; compressing at {} /s", loading.strain_rate));
    let w = e.world();
    let h0 = w.wall_span(walls.left);
    let at = Point {
        step: 0,
        strain: 0.0,
        h0,
        sigma1: 0.5 * (w.wall_stress(walls.top) + w.wall_stress(walls.bottom)),
        sigma2: 0.5 * (w.wall_stress(walls.left) + w.wall_stress(walls.right)),
        energy: EnergyBudget::default(),
        strain_per_step: loading.strain_rate * w.dt(),
    };
    let v = loading.platen_speed(h0);
    let schedule = test.schedule(h0, v, w.dt());
    e.world_mut().set_wall_control(walls.top, WallControl::Velocity(vec2(0.0, -v)));
    e.world_mut().set_wall_control(walls.bottom, WallControl::Velocity(vec2(0.0, v)));
    Ok(Consolidated { engine: e, walls, at, built, consolidation_steps, schedule })
}

/// Runs `test`'s compression: from `drive`'s last checkpoint of this case if there is
/// one, else built and consolidated anew; records every `record_steps`, at the test's
/// extra points and at the last step.
pub fn compress<T: CompressionTest>(test: &T, drive: &Drive) -> Result<Compressed<T>> {
    let resumed = drive.ctx.checkpoints.load::<DriverState<T::State, T::Record>>(drive.test, &drive.case)?;
    let fresh = resumed.is_none();
    // Every phase is shown: building and consolidating take a while before the first record.
    let mut progress = Progress::new(drive.label.clone(), drive.ctx.quiet);
    let (mut e, st) = match resumed {
        Some((world, st)) => {
            progress.note(&format!("resumed from its checkpoint after {} compression steps", st.k));
            (drive.engine.resume(world), st)
        }
        None => {
            let c = consolidated(test, drive.engine, drive.loading, &mut progress)?;
            let (state, start) = test.start(c.built, c.engine.world(), c.walls, &c.at, c.consolidation_steps);
            let energy0 = c.engine.world().energy_budget();
            let st = DriverState {
                walls: c.walls,
                h0: c.at.h0,
                records: vec![start],
                stop_step: 0,
                k: 0,
                test: state,
                energy0,
                slowed: None,
            };
            (c.engine, st)
        }
    };
    let DriverState { walls, h0, mut records, mut stop_step, k: done, test: mut state, energy0, mut slowed } = st;
    let v = drive.loading.platen_speed(h0);
    let dt = e.world().dt();
    let schedule = test.schedule(h0, v, dt);
    let Schedule { record_steps, max_steps } = schedule;
    if fresh {
        stop_step = max_steps;
    }
    // The schedule's steps at the full rate, stretched from the slowing on.
    let mut last_step = slowed.map_or(max_steps, |s| s.stretch(max_steps));
    let mut csv = match drive.log {
        Some(p) => Some(CsvLog::for_rows_without::<T::Row>(p, test.omitted_columns())?),
        None => None,
    };
    if let Some(c) = csv.as_mut() {
        for r in &records {
            c.serialize(&test.row(r))?;
        }
    }
    // The pace is measured from the first record on: building and consolidating are not
    // compression.
    progress.starting_at(done as f64 / last_step as f64);
    progress.phase(if test.measured(&state) { Phase::AfterTheBreak } else { Phase::Compressing });
    let frame = |world: &World, strain: f64, r: &T::Record| {
        let (sigma1_kpa, sigma2_kpa) = test.stresses_kpa(r);
        drive.ctx.observers.observe(&Frame {
            test: drive.test,
            case: &drive.case,
            world,
            strain,
            sigma1_kpa,
            sigma2_kpa,
        })
    };
    if fresh {
        frame(e.world(), 0.0, &records[0])?;
    }
    let (mut s1, mut s2, mut n) = (0.0, 0.0, 0u64);
    // The last expected end announced, and the strain when it was.
    let mut announced: Option<(f64, f64)> = None;
    let mut ended_early = None;
    let mut k = done;
    while k < last_step {
        k += 1;
        if let Err(err) = e.step() {
            match err {
                Error::Unstable { .. } if test.measured(&state) => {
                    progress.note(&format!("ended after its measurement: {err}"));
                    ended_early = Some(err.to_string());
                    break;
                }
                err => return Err(err),
            }
        }
        let w = e.world();
        s1 += 0.5 * (w.wall_stress(walls.top) + w.wall_stress(walls.bottom));
        s2 += 0.5 * (w.wall_stress(walls.left) + w.wall_stress(walls.right));
        n += 1;
        let strain = (h0 - w.wall_span(walls.left)) / h0;
        let divisor = slowed.map_or(1, |s| s.divisor);
        let strain_per_step = drive.loading.strain_rate * dt / divisor as f64;
        let mut at =
            Point { step: k, strain, h0, sigma1: 0.0, sigma2: 0.0, energy: EnergyBudget::default(), strain_per_step };
        let extra = test.after_step(&mut state, w, &at, &mut stop_step);
        let regular = match slowed {
            Some(s) => (k - s.step) % (record_steps * s.divisor as u64) == 0,
            None => k % record_steps == 0,
        };
        let recorded = regular || k == stop_step || extra;
        if recorded {
            (at.sigma1, at.sigma2) = (s1 / n as f64, s2 / n as f64);
            at.energy = w.energy_budget().since(&energy0);
            let rec = test.record(&state, w, walls, &at);
            if let Some(c) = csv.as_mut() {
                c.serialize(&test.row(&rec))?;
            }
            records.push(rec);
            (s1, s2, n) = (0.0, 0.0, 0);
            frame(w, strain, &rec)?;
            test.recorded(&mut state, &rec, k, &mut stop_step);
            if let (None, Some(divisor)) = (slowed, test.slow_down(&state, &rec)) {
                let s = Slowed { step: k, divisor: divisor.max(1) };
                let slow = v / s.divisor as f64;
                progress.note(&format!(
                    "slowed to {} /s at strain {strain:.3}",
                    drive.loading.strain_rate / s.divisor as f64
                ));
                stop_step = s.stretch(stop_step);
                last_step = s.stretch(max_steps);
                slowed = Some(s);
                let w = e.world_mut();
                w.set_wall_control(walls.top, WallControl::Velocity(vec2(0.0, -slow)));
                w.set_wall_control(walls.bottom, WallControl::Velocity(vec2(0.0, slow)));
            }
            let fraction = match test.expected_end_strain(&state, &records) {
                Some(end) if end > strain => {
                    let moved = |(a, at): (f64, f64)| {
                        (end - a).abs() > EXPECTED_END_NOTE_CHANGE * a && strain - at >= EXPECTED_END_NOTE_STRAIN
                    };
                    if announced.is_none_or(moved) {
                        progress.note(&format!("the run is expected to end near strain {end:.3}"));
                        announced = Some((end, strain));
                    }
                    strain / end
                }
                _ => k as f64 / stop_step as f64,
            };
            if test.measured(&state) {
                progress.phase(Phase::AfterTheBreak);
            }
            progress.update(fraction, || test.status(&rec, strain));
        }
        if k >= stop_step {
            break;
        }
        if recorded && drive.ctx.checkpoints.due(drive.test, &drive.case) {
            let st =
                DriverState { walls, h0, records: records.clone(), stop_step, k, test: state.clone(), energy0, slowed };
            let w = e.world();
            drive.ctx.checkpoints.save(drive.test, &drive.case, w, &st)?;
        }
    }
    Ok(Compressed { engine: e, walls, h0, records, state, schedule, ended_early })
}
