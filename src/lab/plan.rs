//! What a lab test will do, known before it runs: each case's scene as built, the steps it
//! is expected to take and the wall speeds it drives, and from these an estimate of its run
//! time on this machine (a short timed run of the very scene) and a refusal of loadings the
//! time step cannot follow. `soilbag check` and the long commands print it before they start.

use std::time::Instant;

use super::guard::MAX_WALL_STEP_FRACTION;
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::model::{GroupId, Model, PairTable};

/// Particle-steps of one round of the timing of a scene's rate, so that a small scene's
/// round is long enough for the clock.
pub const TIMED_PARTICLE_STEPS: u64 = 1_000_000;

/// The fewest and the most steps of one round.
pub const TIMED_STEPS: (u64, u64) = (200, 20_000);

/// Steps run before the timing starts (list building, first contacts).
pub const WARM_UP_STEPS: u64 = 20;

/// The least wall time of the timing (s): rounds are timed until it has passed, and the
/// fastest round gives the rate. A round of a small scene lasts a few milliseconds, and on a
/// shared machine any round may be slowed, never sped up (the paper's tensile strip read
/// 4.3e7 particle-steps/s over one round of 23 ms, 5.6e7 over its whole run); and a freshly
/// packed specimen's steps grow dearer while its overlaps relax, which the calm specimen a
/// compression spends its run on does not pay (the paper soilbag at the consolidation's
/// damping: 3.1e7 in its first round, 2.2e7 over 1,200 steps; about 3.2e7 over the run).
pub const TIMED_SECONDS: f64 = 0.5;

/// A setting that moves a wall, and how fast the wall then moves.
#[derive(Clone, Debug, PartialEq)]
pub struct WallSpeed {
    /// The configuration field (as the lab test's errors name it, e.g. `loading.strain_rate`).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The wall speed it gives (m/s), proportional to the value.
    pub speed: f64,
}

/// One case of a lab test (a pressure, a sweep point, a bag type and load), before it runs.
#[derive(Clone, Debug)]
pub struct CasePlan {
    /// What the case is, e.g. `soilbag 50 kPa`.
    pub label: String,
    /// The label of its progress lines when it runs, under which [`estimate`] leaves its
    /// expected time for the progress's time left ([`crate::output::progress::expect`]).
    pub progress_label: String,
    /// Its scene as built (before any consolidation or settling), with the settings of the
    /// phase it spends its steps in, where they differ (a compression: the loading's local
    /// damping), since [`estimate`] times this scene.
    pub model: Model,
    /// The steps it is expected to take.
    pub steps: u64,
    /// The most it may take (it gives up there).
    pub max_steps: u64,
    /// How `steps` was found, and what it leaves out.
    pub steps_note: String,
    /// The settings that move walls.
    pub speeds: Vec<WallSpeed>,
}

/// A [`CasePlan`] measured on this machine.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseEstimate {
    /// The case.
    pub label: String,
    /// Disks.
    pub disks: usize,
    /// Bonds.
    pub bonds: usize,
    /// Time step (s).
    pub dt: f64,
    /// Expected steps.
    pub steps: u64,
    /// The most steps it may take.
    pub max_steps: u64,
    /// How the steps were found.
    pub steps_note: String,
    /// Particle-steps per second of the scene, measured here.
    pub particle_steps_per_s: f64,
    /// Expected run time (s): the expected steps at the measured rate.
    pub seconds: f64,
    /// Peak resident memory of the process since the caller's last
    /// [`reset_peak_memory`] (MB), where the system tells: with a reset before planning,
    /// the building of the scene (a packing) and its stepping.
    pub peak_memory_mb: Option<f64>,
}

/// Checks that no wall moves more than [`MAX_WALL_STEP_FRACTION`] of the smallest disk
/// radius (of `radius`, the scene's disks) per step of `dt`: an error that names the setting,
/// its value and the largest value that would do. The plan of a case makes this check on its
/// scene as built, and the compression driver makes it again on the scene it builds, before
/// the consolidation.
pub fn check_wall_speeds(radius: &[f64], speeds: &[WallSpeed], dt: f64) -> Result<()> {
    let r_min = radius.iter().copied().fold(f64::INFINITY, f64::min);
    if !r_min.is_finite() {
        return Ok(());
    }
    refuse_faster_than(speeds, MAX_WALL_STEP_FRACTION * r_min / dt, |s| {
        format!(
            ": it moves a wall {:.3e} m per step (dt = {dt:.3e} s), more than {MAX_WALL_STEP_FRACTION} of the smallest \
             disk radius {r_min:.3e} m, so disks could pass through it",
            s.speed * dt
        )
    })
}

/// The first of `speeds` above `limit` (m/s) refused: the error names its setting and value,
/// the largest value that would do, and `why` it is too fast.
fn refuse_faster_than(speeds: &[WallSpeed], limit: f64, why: impl Fn(&WallSpeed) -> String) -> Result<()> {
    match speeds.iter().find(|s| s.speed > limit) {
        Some(s) => {
            Err(Error::invalid(s.field, s.value, format!("at most {:.3e}{}", s.value * limit / s.speed, why(s))))
        }
        None => Ok(()),
    }
}

/// The most contacts the smallest disk of a scene can have: six, as many disks of its size
/// as fit around it; larger neighbours (a wall is one, of infinite radius) leave room for
/// fewer. Disks pressed into each other by a few percent of their radius (a packing keeps
/// less than [`crate::lab::specimen::MAX_MEAN_OVERLAP_RATIO`] on average, a packing file at
/// most [`crate::lab::specimen::PACKING_OVERLAP_TOLERANCE`] per pair) make room for no
/// seventh: that needs overlaps of a quarter of a radius.
pub const MOST_CONTACTS_OF_THE_SMALLEST: f64 = 6.0;

/// The largest `r_min / dt` (m/s) of a scene whose time step is chosen automatically from
/// its disks of density `density` (kg/m^3), by the pair table `pairs` with no bonds on them,
/// at `safety`, and whose smallest disk is one of them: known before the scene is built.
///
/// The step is `dt = safety f min_i sqrt(m_i / k_i)`, with `f` the dashpots' factor
/// ([`crate::dynamics::dashpot_factor`]), `m_i = rho pi r_i^2` and `k_i` the stiffness on
/// disk `i`: its contacts' `kn + ks`, each at most the stiffest pair of its group `k_max`,
/// and at least 4 `k_max` ([`crate::dynamics::stiffness_sums`]). A disk of radius
/// `r` among disks no smaller than `r_min` touches at most `N(r)` of them, six at `r_min`
/// ([`MOST_CONTACTS_OF_THE_SMALLEST`]) and `N(r) <= 6 r^2 / r_min^2` beyond, so every disk
/// has `sqrt(m_i / k_i) >= r_min sqrt(rho pi / (6 k_max))` and
///
/// `r_min / dt <= sqrt(6 k_max / (rho pi)) / (safety f)`,
///
/// within `sqrt(6 / 4)` of the truth: the smallest disk itself, at 4 `k_max` or more, has
/// `r_min / dt >= sqrt(4 k_max / (rho pi)) / (safety f)`.
pub fn most_radius_per_step(pairs: &PairTable, group: GroupId, density: f64, safety: f64) -> f64 {
    let k_max = pairs.max_stiffness_of(group);
    let f = crate::dynamics::dashpot_factor(pairs, &[]);
    (MOST_CONTACTS_OF_THE_SMALLEST * k_max / (density * std::f64::consts::PI)).sqrt() / (safety * f)
}

/// Refuses, before anything is built, a wall speed certainly too fast for the time step:
/// one of `speeds` (each the speed for the shortest the scene can be) that moves a wall more
/// than [`MAX_WALL_STEP_FRACTION`] of the smallest disk radius per step even at the largest
/// `r_min / dt` the scene can have, `radius_per_step` ([`most_radius_per_step`]). What
/// passes is checked again on the scene as built ([`check_wall_speeds`]).
pub fn refuse_certainly_too_fast(speeds: &[WallSpeed], radius_per_step: f64) -> Result<()> {
    refuse_faster_than(speeds, MAX_WALL_STEP_FRACTION * radius_per_step, |s| {
        format!(
            ", whatever the scene as built: it moves a wall at {:.3e} m/s or more, and the time step of these disks \
             is at least r_min / ({radius_per_step:.3e} m/s), r_min the smallest disk radius, so the wall would move \
             more than {MAX_WALL_STEP_FRACTION} of the smallest disk radius per step and disks could pass through it",
            s.speed
        )
    })
}

/// Builds `plan`'s scene on `engine`, refuses wall speeds it cannot follow, and times
/// rounds of about [`TIMED_PARTICLE_STEPS`] of it for at least [`TIMED_SECONDS`], the
/// fastest giving the expected run time, which then anchors the time left of the case's
/// progress lines if it runs in this process.
pub fn estimate(plan: &CasePlan, engine: EngineKind) -> Result<CaseEstimate> {
    let mut e = engine.build(&plan.model)?;
    let dt = e.world().dt();
    check_wall_speeds(&plan.model.particles.radius, &plan.speeds, dt)?;
    let disks = e.world().particles.len();
    let round = (TIMED_PARTICLE_STEPS / disks.max(1) as u64).clamp(TIMED_STEPS.0, TIMED_STEPS.1);
    e.run(WARM_UP_STEPS)?;
    let (clock, mut timed, mut fastest) = (Instant::now(), 0, f64::INFINITY);
    while timed == 0 || (clock.elapsed().as_secs_f64() < TIMED_SECONDS && timed < plan.max_steps) {
        let lap = Instant::now();
        e.run(round)?;
        fastest = fastest.min(lap.elapsed().as_secs_f64().max(1e-9));
        timed += round;
    }
    let w = e.world();
    let rate = (disks as f64 * round as f64) / fastest;
    let seconds = plan.steps as f64 * fastest / round as f64;
    crate::output::progress::expect(&plan.progress_label, seconds);
    Ok(CaseEstimate {
        label: plan.label.clone(),
        disks,
        bonds: w.bonds.len(),
        dt,
        steps: plan.steps,
        max_steps: plan.max_steps,
        steps_note: plan.steps_note.clone(),
        particle_steps_per_s: rate,
        seconds,
        peak_memory_mb: peak_memory_mb(),
    })
}

pub use crate::output::progress::human_duration;

impl CaseEstimate {
    /// The estimate as the commands print it, without the case's label.
    pub fn details(&self) -> String {
        let memory =
            self.peak_memory_mb.map_or(String::new(), |m| format!(", peak memory {m:.0} MB (building included)"));
        format!(
            "{} disks, {} bonds, dt = {:.3e} s, about {} steps ({}; at most {}), {:.2e} particle-steps/s here: \
             about {}{memory}",
            self.disks,
            self.bonds,
            self.dt,
            self.steps,
            self.steps_note,
            self.max_steps,
            self.particle_steps_per_s,
            human_duration(self.seconds)
        )
    }
}

/// The peak resident memory of this process since the last reset (MB); Linux only.
pub fn peak_memory_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<f64>().ok().map(|kb| kb / 1024.0)
}

/// Resets the peak resident memory to the current one (Linux `clear_refs` 5), so that each
/// case's peak is its own.
pub fn reset_peak_memory() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;
    use crate::model::{ContactParams, Group, GroupId, PairTable};

    fn plan(speed: f64) -> CasePlan {
        let mut pairs = PairTable::new(1);
        pairs.set(GroupId(0), GroupId(0), ContactParams::linear(1e8, 1e8, 0.5));
        let mut model = Model::new(vec![Group { name: "soil".into(), density: 2000.0 }], pairs);
        model.add_disk(vec2(0.0, 0.0), 1e-3, GroupId(0));
        CasePlan {
            label: "one disk".into(),
            progress_label: "one disk".into(),
            model,
            steps: 10,
            max_steps: 20,
            steps_note: "test".into(),
            speeds: vec![WallSpeed { field: "loading.strain_rate", value: 2.0 * speed, speed }],
        }
    }

    #[test]
    fn a_wall_faster_than_a_quarter_radius_per_step_is_refused_with_the_largest_value_that_would_do() {
        // r = 1 mm, dt = 1e-6 s: at most 250 m/s, i.e. strain_rate = 500.
        let ok = plan(240.0);
        assert!(check_wall_speeds(&ok.model.particles.radius, &ok.speeds, 1e-6).is_ok());
        let fast = plan(260.0);
        match check_wall_speeds(&fast.model.particles.radius, &fast.speeds, 1e-6) {
            Err(Error::InvalidInput { field, value, allowed }) => {
                assert_eq!(field, "loading.strain_rate");
                assert!(value.contains("520"), "{value}");
                assert!(allowed.starts_with("at most 5.000e2"), "{allowed}");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn the_bound_before_building_is_reached_by_a_disk_ringed_by_six() {
        // A disk with six of its size around it, touching: the most contacts it can have,
        // so its step is the shortest the bound allows; without the ring, four contacts'.
        let mut pairs = PairTable::new(1);
        pairs.set(GroupId(0), GroupId(0), ContactParams::linear(1e8, 5e7, 0.5));
        let (rho, r) = (2000.0, 1e-3);
        let bound = most_radius_per_step(&pairs, GroupId(0), rho, 0.8);
        let mut ring = Model::new(vec![Group { name: "soil".into(), density: rho }], pairs.clone());
        ring.add_disk(vec2(0.0, 0.0), r, GroupId(0));
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            // A hair closer than touching, so that every one counts as a contact.
            ring.add_disk((2.0 * r - 1e-12) * vec2(a.cos(), a.sin()), r, GroupId(0));
        }
        let dt = crate::dynamics::World::new(&ring).unwrap().dt();
        assert!((r / dt - bound).abs() < 1e-6 * bound, "r / dt = {}, bound {bound}", r / dt);
        let mut alone = Model::new(vec![Group { name: "soil".into(), density: rho }], pairs);
        alone.add_disk(vec2(0.0, 0.0), r, GroupId(0));
        let dt = crate::dynamics::World::new(&alone).unwrap().dt();
        assert!((r / dt - bound * (4.0f64 / 6.0).sqrt()).abs() < 1e-6 * bound);
        // Refused above the bound's speed only.
        let speeds = |speed| [WallSpeed { field: "loading.strain_rate", value: speed, speed }];
        assert!(refuse_certainly_too_fast(&speeds(0.25 * bound * 0.999), bound).is_ok());
        assert!(refuse_certainly_too_fast(&speeds(0.25 * bound * 1.001), bound).is_err());
    }
}
