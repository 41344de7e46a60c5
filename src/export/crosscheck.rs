//! Cross-checks of our reference engine against LAMMPS on the exported scenes
//! (validation/lammps/README.md): each runs the scene on both and compares one quantity.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::engine::{Engine, ReferenceEngine};
use crate::error::{Error, Result};
use crate::export::lammps::{column, halt_step, read_csv, run_lmp};
use crate::export::scenes::{box_scene, friction_scene, soilbag_scene, tensile_scene};
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::{run_friction_case, FrictionConfig};
use crate::lab::bag_tensile::{run_tensile, TensileConfig};
use crate::lab::context::RunContext;
use crate::lab::soilbag::SoilbagConfig;
use crate::model::BondParams;
use crate::output::fit_line;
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
        }
    }

    /// True within the tolerance.
    pub fn passed(&self) -> bool {
        self.rel_diff <= self.tolerance
    }
}

/// The dense box of `disks` compressed for `steps` steps: the bottom and top wall stresses
/// at the end, ours against LAMMPS on `ranks` MPI ranks (0.5%).
pub fn box_check(disks: usize, steps: u64, ranks: usize, dir: &Path) -> Result<Vec<Check>> {
    let sc = box_scene(disks, steps)?;
    let deck = sc.write(dir)?;
    run_lmp(dir, &deck, ranks)?;
    let (h, rows) = read_csv(&dir.join("final.csv"))?;
    let mut e = ReferenceEngine::from_world(sc.world);
    // Our wall loads after k steps come from the positions of step k-1 (leapfrog), LAMMPS's
    // from those of step k (velocity Verlet): one step more on our side.
    e.run(steps + 1)?;
    let w = e.world();
    let name =
        format!("box_{}_disks_{steps}_steps_{ranks}_rank{}", w.particles.len(), if ranks > 1 { "s" } else { "" });
    let mut out = Vec::new();
    for (k, wall) in [(0, "bottom"), (1, "top")] {
        let ours = w.wall_stress(k) / 1e3;
        let lmp = column(&h, &rows, &format!("{wall}_stress_kpa"))?[0];
        out.push(Check::new(&name, &format!("{wall}_stress_kpa"), ours, lmp, 0.005));
    }
    Ok(out)
}

/// The tensile strip of `cfg` (local damping off on both sides): stiffness and strength,
/// ours against LAMMPS (0.5%).
pub fn tensile_check(cfg: &TensileConfig, name: &str, dir: &Path) -> Result<Vec<Check>> {
    let sc = tensile_scene(cfg, name)?;
    let deck = sc.write(dir)?;
    run_lmp(dir, &deck, 1)?;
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
    let deck = sc.write(dir)?;
    run_lmp(dir, &deck, 1)?;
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

/// The quick soilbag at 50 kPa ([`soilbag_scene`]) to its first break, with
/// the matched settings: no local damping on either side, and on ours a bond shear spring of
/// 1e-6 kn_b and a shear strength never reached (set after the time step and the density
/// scaling are chosen, so both sides have the same masses). Compares sigma1 at the first
/// break (5%), as the soilbag test defines it at the quick preset: the mean over the 0.02 of
/// axial strain before the break, of instantaneous values sampled every
/// `output_every` steps on both sides; and the axial strain at the break (10%). LAMMPS's
/// servo is the discrete one of docs/LAMMPS.md. Minutes of CPU on each side; our curve is
/// written to `dir/ours_history.csv` beside LAMMPS's `history.csv`.
pub fn soilbag_check(dir: &Path) -> Result<Vec<Check>> {
    const WINDOW: f64 = 0.02;
    let sc = soilbag_scene(&SoilbagConfig::quick(EngineKind::Reference), 50.0, "soilbag_quick", false)?;
    let deck = sc.write(dir)?;
    let mut e = ReferenceEngine::from_world(sc.world.clone());
    {
        let w = e.world_mut();
        w.bonds.params.iter_mut().for_each(central_bond);
    }
    let (bottom, top, left, right) = (0usize, 1usize, 2usize, 3usize);
    let h0 = e.world().wall_span(left);
    let every = sc.options.output_every;
    let mut ours: Vec<(f64, f64)> = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut strain_at_break = f64::NAN;
    for k in 1..=sc.options.steps {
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
            ours.push((strain, s1));
            rows.push(vec![k as f64, strain, s1, s2]);
        }
    }
    crate::output::write_csv(
        dir.join("ours_history.csv"),
        &["step", "axial_strain", "sigma1_kpa", "sigma2_kpa"],
        &rows,
    )?;
    let ours_s1 = window_mean(&ours, strain_at_break, WINDOW);
    eprintln!("ours: first break at axial strain {strain_at_break:.5}, sigma1 {ours_s1:.3} kPa; now LAMMPS");
    run_lmp(dir, &deck, 1)?;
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
    let (last, lmp_break) = match (0..rows.len()).find(|&k| nb[k] < all) {
        Some(k) if k > 1 => (k - 1, 0.5 * (eps[k - 1] + eps[k])),
        Some(_) => return Err(not_reached("a bond was broken at the second row already".into())),
        None => {
            let Some(n) = halt_step(dir)? else {
                return Err(not_reached(format!(
                    "no bond broke by axial strain {:.4}; ours broke at {strain_at_break:.4} (sigma1 {ours_s1:.2} kPa)",
                    eps.last().copied().unwrap_or(f64::NAN)
                )));
            };
            let k = rows.len() - 1;
            if k < 2 {
                return Err(not_reached(format!("LAMMPS halted at step {n}, before two rows of history")));
            }
            let slope = (eps[k] - eps[k - 1]) / (steps[k] - steps[k - 1]);
            (k, eps[k] + slope * (n as f64 - steps[k]))
        }
    };
    let theirs: Vec<(f64, f64)> = (1..=last).map(|k| (eps[k], s1[k])).collect();
    let lmp_s1 = window_mean(&theirs, lmp_break, WINDOW);
    let name = "soilbag_quick_50kpa_first_break";
    Ok(vec![
        Check::new(name, "sigma1_kpa_mean_0.02_before_break", ours_s1, lmp_s1, 0.05),
        Check::new(name, "axial_strain_at_break", strain_at_break, lmp_break, 0.10),
    ])
}
