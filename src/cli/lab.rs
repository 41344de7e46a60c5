//! The lab tests as commands (`soilbag soil-biaxial`, ...), which the examples of the same
//! names run too, and the folder handling they share with the main job ([`super::soilbag`]):
//! the paper's four, and the stacked shear and the wall beyond them.

use std::path::{Path, PathBuf};

use clap::Parser;

use super::options::{parse_engine, parse_out_dir, parse_preset, parse_seconds, PictureArgs};
use super::{CliError, CliResult, Runnable};
use crate::engine::EngineKind;
use crate::lab::bag_friction::{run_friction, write_friction_outputs, BagFriction};
use crate::lab::bag_tensile::{run_tensile, write_tensile_outputs, BagTensile};
use crate::lab::checkpoint::DEFAULT_SECONDS;
use crate::lab::context::RunContext;
use crate::lab::soil_biaxial::{run_biaxial, write_biaxial_outputs, SoilBiaxial};
use crate::lab::soilbag_wall::{run_wall, write_wall_outputs, SoilbagWall};
use crate::lab::stacked_shear::{run_stacked, write_stacked_outputs, StackedShear};
use crate::lab::{LabTest, Preset};
use crate::output::write_json;

/// How an output folder stands for a command's run.
#[derive(Debug, PartialEq)]
pub(super) enum Claim {
    /// Run (anew, or on from its checkpoints).
    Run,
    /// The run there is finished: nothing to compute.
    Finished,
}

/// Makes `dir` ready for a run of `cfg`, which `config.json` there records: refuses earlier
/// results unless `force`, and unfinished checkpoints unless `resume` with the same
/// configuration; `resume` on a finished run (its `summary.json` and no checkpoints) is
/// [`Claim::Finished`]. A folder that holds only the record of a run that did not finish
/// (no results, no checkpoints) is run again, with a note.
pub(super) fn claim(dir: &Path, cfg: &impl serde::Serialize, force: bool, resume: bool) -> Result<Claim, CliError> {
    let (config_file, checkpoints, summary) =
        (dir.join("config.json"), dir.join("checkpoints"), dir.join("summary.json"));
    let cfg_text = serde_json::to_string_pretty(cfg).map_err(|e| CliError::file(e.to_string()))?;
    if resume {
        let held = std::fs::read_to_string(&config_file).map_err(|_| {
            CliError::input(format!("{}: nothing to resume (no config.json); run without --resume", dir.display()))
        })?;
        if held.trim_end() != cfg_text.trim_end() {
            return Err(CliError::input(format!(
                "{}: the run there had other settings ({}); resume it with the options it was started with, or \
                 start a new one with --force or --out DIR",
                dir.display(),
                config_file.display()
            )));
        }
        return Ok(if summary.exists() && !checkpoints.exists() { Claim::Finished } else { Claim::Run });
    }
    if summary.exists() && !force {
        return Err(CliError::input(format!(
            "{}: the output folder already holds results ({}); pass --force to overwrite them, --resume to see \
             them, or --out DIR for another folder",
            dir.display(),
            summary.display()
        )));
    }
    if checkpoints.exists() {
        if !force {
            return Err(CliError::input(format!(
                "{}: holds the checkpoints of an unfinished run; pass --resume to continue it, --force to start \
                 again, or --out DIR for another folder",
                dir.display()
            )));
        }
        std::fs::remove_dir_all(&checkpoints).map_err(|e| CliError::file(format!("{}: {e}", checkpoints.display())))?;
    } else if config_file.exists() && !summary.exists() {
        crate::errln!("{}: holds only the record of a run that did not finish; running again there", dir.display());
    }
    std::fs::create_dir_all(dir).map_err(|e| CliError::file(format!("{}: {e}", dir.display())))?;
    write_json(&config_file, cfg)?;
    Ok(Claim::Run)
}

/// The default output folder of a command's run: `out/NAME` for the paper preset and
/// `out/NAME_quick` for the quick one, so that a quick run never meets an unfinished paper
/// run's checkpoints.
pub(super) fn default_out(name: &str, preset: Preset) -> PathBuf {
    match preset {
        Preset::Paper => PathBuf::from("out").join(name),
        Preset::Quick => PathBuf::from("out").join(format!("{name}_quick")),
    }
}

/// A finished run's checkpoints would only resume a finished run: they go.
pub(super) fn finished(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir.join("checkpoints"));
}

/// Prints the main results of test `T`'s finished run in `dir` (its headline keys).
fn print_finished<T: LabTest>(dir: &Path) -> CliResult {
    let s = T::table_summary(&T::read_summary(dir)?);
    crate::outln!("{}: the run there is finished, nothing to compute; its results:", dir.display());
    for key in T::HEADLINE {
        crate::outln!("  {key} = {}", s.get(*key).map_or_else(|| "-".to_string(), |v| v.to_string()));
    }
    Ok(())
}

/// The options every lab-test command shares.
#[derive(Debug, clap::Args)]
pub struct LabArgs {
    /// The engine (both give the same results bit for bit; the reference engine is about 3
    /// times faster).
    #[arg(long, default_value = EngineKind::DEFAULT.name(), value_parser = parse_engine)]
    pub engine: EngineKind,
    /// The paper's test, or a small quick one (seconds to minutes).
    #[arg(long, default_value = "paper", value_parser = parse_preset)]
    pub preset: Preset,
    /// Output folder [default: out/TEST for the paper preset, out/TEST_quick for the quick
    /// one; each command's help names its own].
    #[arg(long, value_name = "DIR", value_parser = parse_out_dir)]
    pub out: Option<PathBuf>,
    /// Overwrite the results (and checkpoints) of an earlier run in the output folder.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue an interrupted run in the output folder from its checkpoints (same options;
    /// the short bag tests start again); on a finished run, print its results.
    #[arg(long)]
    pub resume: bool,
    /// Wall time between checkpoints of a long test (s); 0 checkpoints at every record.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SECONDS, value_parser = parse_seconds, allow_negative_numbers = true)]
    pub checkpoint_seconds: f64,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Pictures while it runs.
    #[command(flatten)]
    pub pictures: PictureArgs,
}

impl LabArgs {
    /// `cfg` checked ([`LabTest::check`]), the output folder (`--out` or `out/TEST`) claimed for it and the run context of
    /// test `T` there (checkpoints and the wall-speed guard for a long test); `None` when
    /// `--resume` finds the run finished (its results printed).
    fn start<T: LabTest>(&self, cfg: &T::Config) -> Result<Option<(PathBuf, RunContext)>, CliError> {
        // What `check` refuses before building, refused here before the folder is claimed.
        T::check(cfg)?;
        let dir = self.out.clone().unwrap_or_else(|| default_out(T::NAME, self.preset));
        if claim(&dir, cfg, self.force, self.resume)? == Claim::Finished {
            print_finished::<T>(&dir)?;
            return Ok(None);
        }
        crate::output::log::open(&dir, self.resume)?;
        if !self.resume {
            crate::output::Provenance::now(self.engine.name()).write(&dir)?;
        }
        let mut ctx = RunContext { quiet: self.quiet, ..RunContext::default() };
        if T::CHECKPOINTED {
            ctx = ctx.checkpointed(&dir.join("checkpoints"), self.checkpoint_seconds);
        }
        Ok(Some((dir, ctx)))
    }
}

/// The soil biaxial test of the paper (§2.1, Figs. 1-3): four confining pressures, the s-t
/// fit and the friction angle.
#[derive(Debug, Parser)]
#[command(mut_arg("out", |a| a.help("Output folder [default: out/soil_biaxial, or out/soil_biaxial_quick with --preset quick]")))]
pub struct SoilBiaxialArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
    /// Start from this packing instead of packing one: a CSV with columns x, y, r (m) found
    /// by name, other columns ignored (every run writes its own as packing.csv); the box is
    /// the disks' bounding box.
    #[arg(long, value_name = "FILE.csv")]
    pub packing: Option<PathBuf>,
}

impl Runnable for SoilBiaxialArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let mut cfg = SoilBiaxial::preset(a.preset, a.engine);
        cfg.specimen.packing = self.packing.as_ref().map(|p| p.display().to_string());
        let Some((out, mut ctx)) = a.start::<SoilBiaxial>(&cfg)? else { return Ok(()) };
        let out = &out;
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        crate::errln!(
            "soil biaxial test, {} preset, {} engine, pressures {:?} kPa -> {}",
            cfg.preset,
            a.engine.name(),
            cfg.confining_kpa,
            out.display()
        );
        let r = run_biaxial(&cfg, &ctx, Some(out))?;
        pictures.finish()?;
        write_biaxial_outputs(&r, out)?;
        finished(out);
        crate::outln!("{} disks, porosity {:.4}, dt {:.3e} s", r.n_particles, r.porosity, r.dt);
        crate::outln!("{:>8} {:>10} {:>10} {:>10} {:>9}", "p (kPa)", "peak t", "final t", "final s", "I");
        for c in &r.curves {
            crate::outln!(
                "{:>8} {:>10.2} {:>10.2} {:>10.2} {:>9.1e}",
                c.confining_kpa,
                c.peak_deviator_kpa,
                c.final_deviator_kpa,
                c.final_mean_kpa,
                c.inertial_number
            );
        }
        crate::outln!(
            "sin(phi) = {:.4} (paper 0.273), phi = {:.2} deg (paper 15.84), R2 = {:.4}",
            r.sin_phi,
            r.phi_deg,
            r.fit_r2
        );
        crate::outln!("wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// The bag tensile test (Fig. 4): a strip of overlapping bonded disks pulled to failure; its
/// stiffness against the analytic one and its strength.
#[derive(Debug, Parser)]
#[command(mut_arg("out", |a| a.help("Output folder [default: out/bag_tensile, or out/bag_tensile_quick with --preset quick]")))]
pub struct BagTensileArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for BagTensileArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = BagTensile::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<BagTensile>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_tensile(&cfg, &ctx)?;
        pictures.finish()?;
        write_tensile_outputs(&r, &out)?;
        finished(&out);
        crate::outln!("bag tensile test, {} engine, preset {}", a.engine.name(), a.preset.name());
        crate::outln!("  strip: {} disks, spacing {:.3e} m, length {:.4} m", r.disks, r.spacing, r.initial_length);
        crate::outln!(
            "  pull {:.2e} m/s per end; wave crosses the strip {:.0} times per unit strain; dt = {:.3e} s, {} steps",
            cfg.pull_speed,
            r.wave_crossings_per_unit_strain,
            r.dt,
            r.steps
        );
        crate::outln!(
            "  stiffness {:.3} N/m (analytic {:.3} N/m, {:+.3e} relative), R^2 = {:.8}",
            r.stiffness,
            r.analytic_stiffness,
            (r.stiffness - r.analytic_stiffness) / r.analytic_stiffness,
            r.linearity_r2
        );
        crate::outln!(
            "  strength {:.3} N/m at strain {:.5}; {} bond(s) broken; premature: {}",
            r.strength,
            r.strain_at_break,
            r.bonds_broken,
            r.premature_break
        );
        crate::outln!("  reaction vs bond force: max mismatch {:.2e} of the strength", r.max_reaction_bond_mismatch);
        crate::outln!("  wall time {:.2} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// The interface friction test of two bag layers (Figs. 5-6): overlapping against
/// non-overlapping bag disks.
#[derive(Debug, Parser)]
#[command(mut_arg("out", |a| a.help("Output folder [default: out/bag_friction, or out/bag_friction_quick with --preset quick]")))]
pub struct BagFrictionArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for BagFrictionArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = BagFriction::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<BagFriction>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_friction(&cfg, &ctx)?;
        pictures.finish()?;
        write_friction_outputs(&r, &out)?;
        finished(&out);
        crate::outln!(
            "bag interface friction, {} engine, preset {} (forces in N per metre of thickness)",
            a.engine.name(),
            a.preset.name()
        );
        for s in &r.series {
            crate::outln!("  {:?}:", s.bag);
            for (f, p) in s.fn_n.iter().zip(&s.fs_peak_n) {
                crate::outln!("    Fn = {f:6.2} N/m  peak Fs = {p:8.4} N/m  Fs/Fn = {:.4}", p / f);
            }
            crate::outln!(
                "    mu_eff = {:.4} (through origin, R^2 = {:.5}); free line: Fs = {:.4} + {:.4} Fn (R^2 = {:.5})",
                s.mu_eff,
                s.r2,
                s.line_intercept,
                s.line_slope,
                s.line_r2
            );
        }
        let broken: usize = r.runs.iter().map(|x| x.bonds_broken).sum();
        let on = r.runs.iter().all(|x| x.upper_stayed_on_lower);
        crate::outln!("  bonds broken: {broken}; upper strip stayed on the lower one: {on}");
        crate::outln!("  wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// Beyond the paper: two stacked soilbags under a vertical stress, the upper one pushed over
/// the lower one; peak and residual interface friction of overlapping and non-overlapping
/// bags, and their envelopes.
#[derive(Debug, Parser)]
#[command(mut_arg("out", |a| a.help("Output folder [default: out/stacked_shear, or out/stacked_shear_quick with --preset quick]")))]
pub struct StackedShearArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for StackedShearArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = StackedShear::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<StackedShear>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_stacked(&cfg, &ctx, Some(&out))?;
        pictures.finish()?;
        write_stacked_outputs(&r, &out)?;
        finished(&out);
        crate::outln!(
            "stacked soilbags in shear, {} engine, preset {} (stresses over the bags' width as built)",
            a.engine.name(),
            a.preset.name()
        );
        for s in &r.series {
            crate::outln!("  {}:", s.bag.name());
            for c in r.curves.iter().filter(|c| c.bag == s.bag) {
                if let Some(b) = &c.burst {
                    crate::outln!(
                        "    sigma_v = {:6.2} kPa  burst while loaded: {}",
                        c.sigma_v_target_kpa,
                        b.describe()
                    );
                    continue;
                }
                crate::outln!(
                    "    sigma_v = {:6.2} kPa  peak tau/sigma_v = {:.4} at {:.2} mm  residual {:.4}  sank {:.2} mm",
                    c.sigma_v_target_kpa,
                    c.peak_tau_over_sigma,
                    1e3 * c.displacement_at_peak_m,
                    c.residual_tau_over_sigma,
                    1e3 * c.settlement_m
                );
            }
            crate::outln!(
                "    envelope: peak {:.2} deg (R^2 = {:.4}), residual {:.2} deg; peaks' line c = {:.3} kPa, phi = {:.2} \
                 deg (R^2 = {:.4})",
                s.friction_angle_deg,
                s.friction_r2,
                s.residual_friction_angle_deg,
                s.coulomb_cohesion_kpa,
                s.coulomb_friction_angle_deg,
                s.coulomb_r2
            );
        }
        crate::outln!(
            "  interface mu = {}; wall time {:.1} s; outputs in {}",
            cfg.interface_mu,
            r.wall_seconds,
            out.display()
        );
        Ok(())
    }
}

/// Beyond the paper: a wall of soilbags (three courses of three) loaded by a top plate;
/// how the load spreads through it, and what one machine takes to run it. For a run that
/// checkpoints, use `soilbag run soilbag_wall_paper`.
#[derive(Debug, Parser)]
#[command(mut_arg("out", |a| a.help("Output folder [default: out/soilbag_wall, or out/soilbag_wall_quick with --preset quick]")))]
pub struct SoilbagWallArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for SoilbagWallArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = SoilbagWall::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<SoilbagWall>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_wall(&cfg, &ctx, Some(&out))?;
        pictures.finish()?;
        write_wall_outputs(&r, &out)?;
        finished(&out);
        crate::outln!(
            "a {} x {} wall of soilbags, {} engine, preset {} (stresses over the wall's width as built)",
            cfg.rows,
            cfg.columns,
            a.engine.name(),
            a.preset.name()
        );
        for c in &r.cases {
            let state = match (c.settled, c.burst) {
                (_, Some((row, column))) => format!("a bag burst (course {row}, place {column})"),
                (true, _) => "settled".to_string(),
                _ => "not settled".to_string(),
            };
            crate::outln!(
                "  sigma_v = {:.2} kPa: {state} after {} steps, sank {:.2} mm; {} disks at {:.3e} particle-steps/s \
                 (build {:.0} s, loading {:.0} s)",
                c.sigma_v_target_kpa,
                c.loading_steps,
                1e3 * c.settlement_m,
                c.disks,
                c.particle_steps_per_second,
                c.build_seconds,
                c.loading_seconds
            );
            for row in (0..cfg.rows).rev() {
                let t: Vec<String> =
                    c.bags.iter().filter(|b| b.row == row).map(|b| format!("{:6.1}", b.mean_tension_n_per_m)).collect();
                crate::outln!("    course {row}: mean skin tension {} N/m", t.join(" "));
            }
        }
        crate::outln!("  wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}
