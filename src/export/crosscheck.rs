//! Cross-checks of our reference engine against LAMMPS on the exported scenes
//! (validation/lammps/README.md): each runs the scene on both and compares one quantity.
//! A finished LAMMPS run of the very same deck is kept ([`run_lmp_once`]), so that the
//! checks can be made again without running LAMMPS again.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::dynamics::World;
use crate::engine::{Engine, ReferenceEngine};
use crate::error::{Error, Result};
use crate::export::lammps::{column, deck_from_world, halt_step, read_csv, run_lmp_once};
use crate::export::scenes::{box_scene, friction_scene, soilbag_scene, tensile_scene};
use crate::fit::fit_line;
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::{run_friction_case, FrictionConfig};
use crate::lab::bag_tensile::{run_tensile, TensileConfig};
use crate::lab::context::RunContext;
use crate::lab::soilbag::SoilbagConfig;
use crate::math::Vec2;
use crate::model::BondParams;
use crate::rng::Rng;
use crate::EngineKind;

/// One compared quantity, as `validation/lammps/summary.json` lists them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The scene and its size.
    pub name: String,
    /// What is compared, with its unit.
    pub quantity: String,
    /// Our reference engine's value.
    pub ours: f64,
    /// LAMMPS's value.
    pub lammps: f64,
    /// `|lammps - ours| / |ours|`.
    pub rel_diff: f64,
    /// The largest `rel_diff` allowed.
    pub tolerance: f64,
    /// Where the values are means of ensembles of runs: their sizes and standard errors.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<Ensemble>,
}

/// The ensembles behind a [`Check`] of means: a mean compared is only as good as its
/// standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ensemble {
    /// Our runs.
    pub runs_ours: usize,
    /// LAMMPS's runs.
    pub runs_lammps: usize,
    /// The standard error of our mean, relative to it.
    pub se_ours: f64,
    /// The standard error of LAMMPS's mean, relative to it.
    pub se_lammps: f64,
    /// The largest standard error, relative, for which the check can pass.
    pub se_bound: f64,
}

impl Check {
    fn new(name: &str, quantity: &str, ours: f64, lammps: f64, tolerance: f64) -> Self {
        Check {
            name: name.into(),
            quantity: quantity.into(),
            ours,
            lammps,
            rel_diff: (lammps - ours).abs() / ours.abs(),
            tolerance,
            ensemble: None,
        }
    }

    /// True within the tolerance, and, for means of ensembles, with both standard errors
    /// within their bound (otherwise the means cannot tell a difference from the scatter).
    pub fn passed(&self) -> bool {
        self.rel_diff <= self.tolerance
            && self.ensemble.is_none_or(|e| e.se_ours <= e.se_bound && e.se_lammps <= e.se_bound)
    }
}

/// The dense box of `disks` compressed for `steps` steps: the bottom and top wall stresses
/// at the end, ours against LAMMPS on `ranks` MPI ranks (0.5%).
pub fn box_check(disks: usize, steps: u64, ranks: usize, dir: &Path) -> Result<Vec<Check>> {
    let sc = box_scene(disks, steps)?;
    let deck = deck_from_world(&sc.world, &sc.options)?;
    run_lmp_once(dir, &deck, ranks)?;
    let (h, rows) = read_csv(&dir.join("final.csv"))?;
    let mut e = ReferenceEngine::from_world(sc.world);
    // Our wall loads after k steps come from the positions of step k-1 (leapfrog), LAMMPS's
    // from those of step k (velocity Verlet): one step more on our side.
    e.run(steps + 1)?;
    let w = e.world();
    let name = format!("box_{}_disks_{steps}_steps_{}", w.particles.len(), rank_label(ranks));
    let mut out = Vec::new();
    for (k, wall) in [(0, "bottom"), (1, "top")] {
        let ours = w.wall_stress(k) / 1e3;
        let lmp = column(&h, &rows, &format!("{wall}_stress_kpa"))?[0];
        out.push(Check::new(&name, &format!("{wall}_stress_kpa"), ours, lmp, 0.005));
    }
    Ok(out)
}

/// Two unequal disks meeting obliquely with contact dashpots (critical ratio `beta`, normal
/// and shear): the velocities after they part, ours against LAMMPS's `damping tsuji`, which
/// is our normal dashpot with each contact's own mass (each velocity within 0.05% of the
/// pair's approach speed). No friction cap is reached: the shear dashpot acts throughout on
/// both sides.
pub fn dashpot_check(beta: f64, dir: &Path) -> Result<Vec<Check>> {
    use crate::export::lammps::{Column, LammpsOptions};
    use crate::model::{ContactParams, TimeStep};
    use crate::scenes::{soil_model, SOIL};
    let (kn, r1, r2, speed) = (1e8, 1e-3, 0.6e-3, 0.02);
    let mut m = soil_model(kn, 0.5 * kn, 5.0, 2160.0);
    m.pairs.set(
        SOIL,
        SOIL,
        ContactParams { normal_damping: beta, shear_damping: beta, ..ContactParams::linear(kn, 0.5 * kn, 5.0) },
    );
    // Touching along a line 20 degrees off the x axis, moving along it: an oblique impact.
    let u = crate::math::vec2(20f64.to_radians().cos(), 20f64.to_radians().sin());
    let a = m.add_disk(crate::math::vec2(0.0, 0.0), r1, SOIL);
    let b = m.add_disk((r1 + r2 + 1e-8) * u, r2, SOIL);
    m.particles.vel[a] = crate::math::vec2(speed, 0.0);
    m.particles.vel[b] = crate::math::vec2(-speed, 0.0);
    let m_eff = m.particles.mass[a] * m.particles.mass[b] / (m.particles.mass[a] + m.particles.mass[b]);
    let period = std::f64::consts::PI * (m_eff / kn).sqrt();
    let dt = period / 4000.0;
    m.settings.time_step = TimeStep::Fixed(dt);
    let steps = (3.0 * period / dt) as u64;
    let mut o = LammpsOptions::new("dashpot", steps, steps);
    for (k, name) in [(a, "a"), (b, "b")] {
        o.columns.push(Column::new(&format!("vx_{name}"), &format!("vx[atom({k})]")));
        o.columns.push(Column::new(&format!("vy_{name}"), &format!("vy[atom({k})]")));
    }
    let world = World::new(&m)?;
    let deck = deck_from_world(&world, &o)?;
    run_lmp_once(dir, &deck, 1)?;
    let (h, rows) = read_csv(&dir.join("final.csv"))?;
    let mut e = ReferenceEngine::from_world(world);
    e.run(steps)?;
    let p = &e.world().particles;
    // The check means something only if the disks met and parted.
    if (p.vel[a].x - speed).abs() < 0.5 * speed || !e.world().contacts.is_empty() {
        return Err(Error::invalid("dashpot_check", p.vel[a].x, "disks that collide and part within the run"));
    }
    let mut out = Vec::new();
    for (k, name) in [(a, "a"), (b, "b")] {
        for (axis, ours) in [("vx", p.vel[k].x), ("vy", p.vel[k].y)] {
            let lmp = column(&h, &rows, &format!("{axis}_{name}"))?[0];
            // Relative to the approach speed: a component near zero has no scale of its own.
            let c = Check::new(&format!("dashpot_{beta}"), &format!("{axis} of disk {name} (m/s)"), ours, lmp, 5e-4);
            out.push(Check { rel_diff: (lmp - ours).abs() / speed, ..c });
        }
    }
    Ok(out)
}

/// The tensile strip of `cfg` (local damping off on both sides): stiffness and strength,
/// ours against LAMMPS (0.5%).
pub fn tensile_check(cfg: &TensileConfig, name: &str, dir: &Path) -> Result<Vec<Check>> {
    let sc = tensile_scene(cfg, name)?;
    let deck = deck_from_world(&sc.world, &sc.options)?;
    run_lmp_once(dir, &deck, 1)?;
    let (h, rows) = read_csv(&dir.join("history.csv"))?;
    let (strain, tension, bonds) =
        (column(&h, &rows, "strain")?, column(&h, &rows, "tension_n_per_m")?, column(&h, &rows, "bonds_intact")?);
    let all = bonds.iter().cloned().fold(0.0, f64::max);
    let intact: Vec<usize> = (0..rows.len()).filter(|&k| bonds[k] == all && k > 0).collect();
    if intact.is_empty() {
        return Err(Error::invalid("history.csv", "no rows", "rows with every bond intact"));
    }
    let strength = intact.iter().map(|&k| tension[k]).fold(f64::MIN, f64::max);
    let pts: Vec<(f64, f64)> =
        intact.iter().filter(|&&k| tension[k] <= 0.9 * strength).map(|&k| (strain[k], tension[k])).collect();
    let (_, stiffness, _) = fit_line(&pts);
    let mut ours_cfg = cfg.clone();
    ours_cfg.local_damping = 0.0;
    let r = run_tensile(&ours_cfg, &RunContext::quiet())?;
    Ok(vec![
        Check::new(name, "stiffness_n_per_m", r.stiffness, stiffness, 0.005),
        Check::new(name, "strength_n_per_m", r.strength, strength, 0.005),
    ])
}

/// A bond as near LAMMPS's harmonic bond, a central spring, as ours gets: its shear spring
/// 1e-6 of the normal one and its shear strength never reached.
fn central_bond(b: &mut BondParams) {
    b.ks = 1e-6 * b.kn;
    b.shear_strength = 1e12;
}

/// One push of the friction test of `cfg` (bag type `bag`, normal force `fn_n` N/m; local
/// damping off and central bonds ([`central_bond`]) on both sides, the settling included):
/// the largest pusher force among the curve's samples, which both sides take every
/// `push_steps / curve_points` steps, ours against LAMMPS (0.5%, though the deck starts the
/// push without the shear history the settling left in the contacts).
pub fn friction_check(cfg: &FrictionConfig, bag: BagSpacing, fn_n: f64, name: &str, dir: &Path) -> Result<Vec<Check>> {
    let mut cfg = cfg.clone();
    cfg.local_damping = 0.0;
    central_bond(&mut cfg.bond);
    let sc = friction_scene(&cfg, bag, fn_n, name)?;
    let deck = deck_from_world(&sc.world, &sc.options)?;
    run_lmp_once(dir, &deck, 1)?;
    let (h, rows) = read_csv(&dir.join("history.csv"))?;
    let lmp = column(&h, &rows, "fs_n_per_m")?.into_iter().fold(f64::MIN, f64::max);
    let r = run_friction_case(&cfg, &RunContext::quiet(), bag, fn_n)?;
    let ours = r.curve.iter().map(|p| p.fs).fold(f64::MIN, f64::max);
    Ok(vec![Check::new(name, "peak_fs_n_per_m", ours, lmp, 0.005)])
}

/// The mean of `y` over the rows whose `x` lies within `window` below `x_end` (and not past it).
fn window_mean(pts: &[(f64, f64)], x_end: f64, window: f64) -> f64 {
    let sel: Vec<f64> = pts.iter().filter(|p| p.0 > x_end - window && p.0 <= x_end).map(|p| p.1).collect();
    sel.iter().sum::<f64>() / sel.len() as f64
}

/// Where a soilbag run's bag first broke: the axial strain there, and sigma1 averaged over
/// the strength window before it (kPa).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirstBreak {
    /// Axial strain at the first break.
    pub axial_strain: f64,
    /// sigma1 averaged over the window before it (kPa).
    pub sigma1_kpa: f64,
}

/// The soilbag cross-check: each side's runs and the checks made from them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagCheck {
    /// Our runs: the first from the exported state, run `m` from it with every disk moved by
    /// up to [`SOILBAG_NUDGE`] (seed `m`).
    pub ours: Vec<FirstBreak>,
    /// LAMMPS's runs, of the very same states, one rank each.
    pub lammps: Vec<FirstBreak>,
    /// The means compared.
    pub checks: Vec<Check>,
}

/// How far each disk of the nudged soilbag runs is moved from the exported state, at most, in
/// x and in y (m): a few units in the last place of the coordinates, as a change of summation
/// order perturbs a run.
pub const SOILBAG_NUDGE: f64 = 1e-16;

/// The quick soilbag at 50 kPa ([`soilbag_scene`]) to its first break at the quick preset's
/// setting, which LAMMPS has natively: contact dashpots of 0.05 (`damping tsuji`), no local
/// damping, the ends at 1 /s, the sides on the servo at 50 kPa (ours every step, LAMMPS's
/// discrete one every 10 steps). On our side the bonds are central springs as LAMMPS's
/// harmonic bonds are (a shear spring of 1e-6 `kn_b`, a shear strength never reached) and
/// have no dashpots (LAMMPS 2021's have none), set after the time step and the density
/// scaling are chosen, so both sides have the same masses. sigma1 at the first break is taken
/// as the soilbag test takes it at the quick preset, the mean over the 0.02 of axial strain
/// before the break, of instantaneous values sampled every `output_every` steps on both sides.
///
/// One run's first break hangs on the most stretched of 1,171 bonds, and two runs that differ
/// in the last bits drift apart, so each side runs `runs` members, the exported state and
/// `runs - 1` copies nudged by [`SOILBAG_NUDGE`], the same states on both sides, `jobs` at a
/// time. The checks compare the ensembles' means: sigma1 at the first break (3%) and the
/// axial strain there (10%), each mean's standard error at most half the tolerance, so that
/// the means can tell a difference of the tolerance from the scatter. A few
/// minutes of CPU per LAMMPS run; a finished LAMMPS run of the same deck is kept
/// ([`run_lmp_once`]). Our first run's curve goes to `dir/ours_history.csv`, LAMMPS's runs to
/// `dir/lammps_run_M/`.
pub fn soilbag_check(dir: &Path, runs: usize, jobs: usize) -> Result<SoilbagCheck> {
    const WINDOW: f64 = 0.02;
    if runs < 2 {
        return Err(Error::invalid("soilbag check runs", runs, "at least 2 on each side, for a scatter"));
    }
    crate::output::ensure_dir(dir)?;
    let sc = soilbag_scene(&SoilbagConfig::quick(EngineKind::Reference), 50.0, "soilbag_quick", false)?;
    let mut base = sc.world.clone();
    for b in base.bonds.params.iter_mut() {
        central_bond(b);
        (b.normal_damping, b.shear_damping) = (0.0, 0.0);
    }
    let member = |m: usize| {
        let mut world = base.clone();
        if m > 0 {
            let mut rng = Rng::new(m as u64);
            for x in world.particles.pos.iter_mut() {
                *x += Vec2::new(rng.range(-SOILBAG_NUDGE, SOILBAG_NUDGE), rng.range(-SOILBAG_NUDGE, SOILBAG_NUDGE));
            }
        }
        world
    };
    let members: Vec<usize> = (0..runs).collect();
    let ours = crate::lab::jobs::map(jobs, &members, |&m| {
        let history = (m == 0).then(|| dir.join("ours_history.csv"));
        let b = ours_first_break(member(m), sc.options.steps, sc.options.output_every, WINDOW, history.as_deref())?;
        crate::errln!(
            "ours, run {} of {runs}: first break at axial strain {:.5}, sigma1 {:.3} kPa",
            m + 1,
            b.axial_strain,
            b.sigma1_kpa
        );
        Ok(b)
    })
    .into_iter()
    .collect::<Result<Vec<FirstBreak>>>()?;
    let lammps = crate::lab::jobs::map(jobs, &members, |&m| {
        let d = dir.join(lammps_run_dir(m));
        let deck = deck_from_world(&member(m), &sc.options)?;
        if !run_lmp_once(&d, &deck, 1)? {
            crate::errln!("kept LAMMPS's finished run of this deck in {}", d.display());
        }
        let b = lammps_first_break(&d, WINDOW, ours[m])?;
        crate::errln!(
            "LAMMPS, run {} of {runs}: first break at axial strain {:.5}, sigma1 {:.3} kPa",
            m + 1,
            b.axial_strain,
            b.sigma1_kpa
        );
        Ok(b)
    })
    .into_iter()
    .collect::<Result<Vec<FirstBreak>>>()?;
    let name = "soilbag_quick_50kpa_first_break";
    let compare = |quantity: &str, f: fn(&FirstBreak) -> f64, tolerance: f64| {
        let (o, l): (Vec<f64>, Vec<f64>) = (ours.iter().map(f).collect(), lammps.iter().map(f).collect());
        let ((mo, so), (ml, sl)) = (crate::fit::mean_and_sample_sd(&o), crate::fit::mean_and_sample_sd(&l));
        let n = runs as f64;
        let mut c = Check::new(name, &format!("{quantity}, mean of {runs} runs"), mo, ml, tolerance);
        c.ensemble = Some(Ensemble {
            runs_ours: runs,
            runs_lammps: runs,
            se_ours: so / n.sqrt() / mo.abs(),
            se_lammps: sl / n.sqrt() / ml.abs(),
            se_bound: 0.5 * tolerance,
        });
        c
    };
    let checks = vec![
        compare("sigma1_kpa_mean_0.02_before_break", |b| b.sigma1_kpa, 0.03),
        compare("axial_strain_at_break", |b| b.axial_strain, 0.10),
    ];
    Ok(SoilbagCheck { ours, lammps, checks })
}

/// The folder of LAMMPS's soilbag run of member `m` (0 the exported state), inside the
/// check's folder.
pub fn lammps_run_dir(m: usize) -> String {
    format!("lammps_run_{}", m + 1)
}

/// `1_rank`, `2_ranks`, ...: how the checks' names and folders say a rank count.
fn rank_label(ranks: usize) -> String {
    format!("{ranks}_rank{}", if ranks > 1 { "s" } else { "" })
}

/// Our reference engine on `world` to its first break (at most `steps` steps), sampling
/// every `every` steps; the curve into `history` if given.
fn ours_first_break(world: World, steps: u64, every: u64, window: f64, history: Option<&Path>) -> Result<FirstBreak> {
    let mut e = ReferenceEngine::from_world(world);
    let (bottom, top, left, right) = (0usize, 1usize, 2usize, 3usize);
    let h0 = e.world().wall_span(left);
    let mut curve: Vec<(f64, f64)> = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut strain_at_break = f64::NAN;
    for k in 1..=steps {
        e.step()?;
        let w = e.world();
        let strain = 1.0 - w.wall_span(left) / h0;
        if !w.bonds.breaks.is_empty() {
            strain_at_break = strain;
            break;
        }
        if k % every == 0 {
            let s1 = 0.5 * (w.wall_stress(bottom) + w.wall_stress(top)) / 1e3;
            let s2 = 0.5 * (w.wall_stress(left) + w.wall_stress(right)) / 1e3;
            curve.push((strain, s1));
            rows.push(vec![k as f64, strain, s1, s2]);
        }
    }
    if let Some(path) = history {
        crate::output::write_csv(path, &["step", "axial_strain", "sigma1_kpa", "sigma2_kpa"], &rows)?;
    }
    if strain_at_break.is_nan() {
        return Err(Error::NotReached {
            what: "a bond break in our quick soilbag".into(),
            detail: format!("none in {steps} steps"),
            setting: None,
        });
    }
    Ok(FirstBreak { axial_strain: strain_at_break, sigma1_kpa: window_mean(&curve, strain_at_break, window) })
}

/// The first break of LAMMPS's soilbag run in `dir` (`history.csv`, `log.lammps`); `ours` for
/// the message when it has none.
fn lammps_first_break(dir: &Path, window: f64, ours: FirstBreak) -> Result<FirstBreak> {
    let (h, rows) = read_csv(&dir.join("history.csv"))?;
    let (s1, eps, nb) =
        (column(&h, &rows, "sigma1_kpa")?, column(&h, &rows, "axial_strain")?, column(&h, &rows, "bonds_intact")?);
    let steps = column(&h, &rows, "step")?;
    let all = nb.first().copied().unwrap_or(0.0);
    let not_reached = |detail: String| Error::NotReached {
        what: "a bond break in LAMMPS's quick soilbag".into(),
        detail,
        setting: None,
    };
    // The deck halts at the first break, mostly between two rows: the log has its step, and
    // the platens' constant speed makes the strain linear in the step.
    let (last, at_break) = match (0..rows.len()).find(|&k| nb[k] < all) {
        Some(k) if k > 1 => (k - 1, 0.5 * (eps[k - 1] + eps[k])),
        Some(_) => return Err(not_reached("a bond was broken at the second row already".into())),
        None => {
            let Some(n) = halt_step(dir)? else {
                return Err(not_reached(format!(
                    "no bond broke by axial strain {:.4}; ours broke at {:.4} (sigma1 {:.2} kPa)",
                    eps.last().copied().unwrap_or(f64::NAN),
                    ours.axial_strain,
                    ours.sigma1_kpa
                )));
            };
            let k = rows.len() - 1;
            // A halt right after a row writes that row again: the slope needs two steps.
            let Some(j) = (1..k).rev().find(|&j| steps[j] < steps[k]) else {
                return Err(not_reached(format!("LAMMPS halted at step {n}, before two rows of history")));
            };
            let slope = (eps[k] - eps[j]) / (steps[k] - steps[j]);
            (j, eps[k] + slope * (n as f64 - steps[k]))
        }
    };
    let curve: Vec<(f64, f64)> = (1..=last).map(|k| (eps[k], s1[k])).collect();
    Ok(FirstBreak { axial_strain: at_break, sigma1_kpa: window_mean(&curve, at_break, window) })
}
